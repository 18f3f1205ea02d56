"""Pieces of the tactile tasks: hidden pad materials, a GelSight-type sensor, reading histories.

In the tactile tasks the pads' material is not observed. Each episode draws it from a family
around the configured material (:func:`hidden_material_schema`):

- a **stiffness scale** ``s``: every modulus times ``s`` (pads of one nominal grade differ by
  batch, cure and temperature). A contact's radius scales as ``s^(-1/3)`` (Eq. 15), its normal
  and tangential stiffness as ``s^(2/3)``, its torsional stiffness not at all
  (``K_m ~ a^3 S``);
- a **creep time scale** ``gamma`` (Eq. 11): every relaxation time times ``gamma``, the
  time-temperature shift of the elastomer (warmer pads creep faster).

What the robot has instead is touch (:func:`sensor_schema`): per pad and per control tick a
GelSight-type sensor reads the pad's indentation (the normal deflection of the contact spring,
``F / K_n``), the contact radius ``a`` and the object's shear displacement in the hand
(``load / sum K_t``, after the lift), and the gripper reads its force. Each reading carries
Gaussian noise and is quantized to the sensor's resolution; noise is drawn from a counter-based
stream keyed per episode (:func:`~visco_gym.tasks.rng.normals_scalar`), so the vector and the
single environments read the same numbers. The observation holds the last ``sensor.history``
readings (layout: :func:`reading_fields`).
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..model.backend import NUMPY, SCALAR
from ..model.contact import contact_radius_from_g, stiffness_from_contact_radius
from .config import Param
from .rng import normals_columns, normals_scalar

QUANTITIES = ("indentation", "radius", "shear", "force")


def reading_fields(pads: int = 2) -> tuple[str, ...]:
    """Return the fields of one reading in observation order: each quantity per pad, the time."""
    return (*(f"{q}_{pad}" for q in QUANTITIES for pad in range(1, pads + 1)), "time")


READING_FIELDS = reading_fields(2)  # a two-finger gripper's (pad 1, pad 2)
NOISE_PER_READING = len(READING_FIELDS) - 1
# The readings of an episode whose noise a single environment prepares when it draws the
# episode (Sensor.prepare): random actions end an episode within 5-7 readings, a policy that
# waits for the creep takes more; later readings draw theirs when they come.
PREPARED_READINGS = 16


def hidden_material_schema() -> dict:
    """Return the schema of the hidden per-episode material family (stiffness, time scale)."""
    return {
        "stiffness_scale": Param(
            "range",
            [0.5, 2.0],
            "hidden: the pads' moduli relative to the material's, per episode (batch, cure, "
            "temperature)",
            "",
            1e-3,
            1e3,
            log=True,
        ),
        "time_scale": Param(
            "range",
            [0.25, 4.0],
            "hidden: the pads' creep time scale gamma (Eq. 11), a time-temperature shift, per "
            "episode",
            "",
            1e-3,
            1e3,
            log=True,
        ),
    }


def sensor_schema() -> dict:
    """Return the schema of the tactile sensor and the gripper's force reading."""

    def quantity(doc, noise, resolution, unit):
        return {
            "noise": Param(
                "float", noise, f"standard deviation of the {doc} reading", unit, 0.0, 1.0
            ),
            "resolution": Param(
                "float", resolution, f"quantum of the {doc} reading (0: continuous)", unit, 0.0, 1.0
            ),
        }

    return {
        "indentation": quantity("indentation", 1e-5, 1e-6, "m"),
        "radius": quantity("contact radius", 5e-5, 3e-5, "m"),
        "shear": quantity("shear displacement", 1e-5, 1e-6, "m"),
        "force": {
            "noise": Param(
                "float", 0.05, "standard deviation of the grasp force reading", "N", 0.0, 1e3
            ),
            "resolution": Param(
                "float", 0.01, "quantum of the grasp force reading (0: continuous)", "N", 0.0, 1e3
            ),
        },
        "history": Param("int", 4, "readings kept in the observation, newest first", "", 1, 64),
    }


def ideal_sensor() -> dict:
    """Config overrides of a noiseless, continuous sensor (``**ideal_sensor()``)."""
    return {f"sensor.{q}.{k}": 0.0 for q in QUANTITIES for k in ("noise", "resolution")}


class Sensor:
    """The tactile sensor of a task: readings, their noise, and the history in the observation.

    Parameters
    ----------
    config : dict
        The task's ``sensor`` config (:func:`sensor_schema`).
    largest : dict
        The largest noiseless value of each quantity the task admits; the sensor's full scale
        is half again as much (:func:`reading_scales`), and a reading beyond saturates.
    time_span : float
        The latest reading time (s); reading times map ``[-interval, time_span] -> [-1, 1]``,
        so that a reading at t = 0 reads above -1 and an empty slot reads -1.
    interval : float
        The control interval (s).
    pads : int
        The sensorized pads (2: a two-finger gripper's; 1: one sensorized fingertip).

    The state holds the history already normalized under one key, ``"history"``: a list of
    ``(4 pads + 1) k`` floats for one episode, an array of as many columns for a batch (newest
    reading first, :attr:`fields` each), so an observation is a plain copy of it; the physical
    readings go to ``info``.
    """

    def __init__(
        self, config: dict, largest: dict, time_span: float, interval: float, pads: int = 2
    ):
        self.config = config
        self.history = config["history"]
        self.fields = reading_fields(pads)
        self.deviates_per_reading = len(self.fields) - 1
        if self.deviates_per_reading % 2:  # Box-Muller pairs: one spare deviate, unused
            self.deviates_per_reading += 1
        self.width = len(self.fields) * self.history
        self.scales = reading_scales(largest)
        self.time_span, self.interval = time_span, interval
        self._noise = [
            (config[q]["noise"], config[q]["resolution"]) for q in QUANTITIES for _ in range(pads)
        ]
        noise = np.array([n for n, _ in self._noise])[:, None]
        quantum = np.array([q for _, q in self._noise])[:, None]
        self._noise_columns = (noise, quantum)
        self._safe_quantum = np.where(quantum > 0, quantum, 1.0)
        self._noisy = bool((noise > 0).any())
        self._noisy_all = bool((noise > 0).all())
        self._quantized_all, self._quantized_any = bool((quantum > 0).all()), bool(quantum.any())
        # obs = value * gain - 1 per field (full scale -> 1), the time with its offset
        self._gain = [2.0 / self.scales[q] for q in QUANTITIES for _ in range(pads)]
        self._gain_column = np.array(self._gain)[:, None]
        self._time_gain = 2.0 / (time_span + interval)
        self._gains = (*self._gain, self._time_gain)  # the time's too, after the readings'
        self._prepared: dict = {}  # noise key -> the deviates of its first readings (prepare)

    def empty(self, like) -> dict:
        """Return the state entry of no reading: every entry -1.

        A batch's history is float32: it holds observation entries, each the float32 its
        normalization shows in the observation (the single environment's floats cast the same),
        and a step copies it twice (the push, the observation) at half the bytes.
        """
        if isinstance(like, float):
            return {"history": [-1.0] * self.width}
        return {"history": np.full((np.size(like), self.width), -1.0, dtype=np.float32)}

    def read(self, true: list, params: dict, tick, xp=NUMPY):
        """Return the readings of the true values (:attr:`fields` order but the time).

        Each value plus its noise times a standard normal deviate of the episode's stream at
        reading ``tick``, quantized to the resolution. A list of floats for one episode (its
        deviates :meth:`prepare`-d if they were); for a batch one array, a row per field.
        A ``true`` of another length is a ``ValueError`` (the history's layout is the fields').
        """
        if len(true) != len(self._noise):
            raise ValueError(
                f"true must hold a value per reading field {self.fields[:-1]}, got {len(true)}"
            )
        count = self.deviates_per_reading
        if xp is SCALAR:
            if not self._noisy:  # no deviate enters a reading
                z = (0.0,) * count
            elif (prepared := self._prepared.get(params["noise_key"])) is not None and (
                0 <= (start := int(tick * count)) <= len(prepared) - count
            ):
                z = prepared[start : start + count]
            else:
                z = deviates(params, tick, xp, count)
            if self._noisy_all and self._quantized_all:  # the default sensor: one comprehension
                # (z may hold one spare deviate of a Box-Muller pair: zip stops at the fields.
                # No strict= in a step's zips, their lengths checked above or fixed by the
                # fields: on Python 3.11 a keyword sends zip through its slow constructor,
                # ~0.3 us a call; four of them were 4 % of a single step, measured.)
                return [
                    quantum * round((value + noise * deviate) / quantum)
                    for value, (noise, quantum), deviate in zip(true, self._noise, z)  # noqa: B905
                ]
            out = []
            for value, (noise, quantum), deviate in zip(
                true, self._noise, z[: len(true)], strict=True
            ):
                if noise > 0:
                    value = value + noise * deviate
                if quantum > 0:
                    value = quantum * round(value / quantum)
                out.append(value)
            return out
        first = true[0]
        if type(first) is np.ndarray and all(
            type(v) is np.ndarray and v.shape == first.shape for v in true
        ):
            values = np.array(true, dtype=float)  # one block, a row each, in one call
        else:
            shape = max((np.shape(value) for value in true), key=len)  # rows broadcast to it
            values = np.empty((len(true), *shape))
            for row, value in zip(values, true, strict=True):
                row[...] = value
        noise, quantum = self._noise_columns
        if self._noisy:  # value + noise * deviate, the product written over the deviates
            z = deviates(params, tick, xp, count)[: len(true)]
            values += np.multiply(z, noise, out=z)
        if self._quantized_all:  # the same operations as the scalar path, in place
            values /= quantum
            np.rint(values, out=values)  # np.round's ufunc (half to even, as round()), direct
            values *= quantum
        elif self._quantized_any:
            values = np.where(quantum > 0, quantum * np.round(values / self._safe_quantum), values)
        return values

    def prepare(self, noise_keys: list) -> None:
        """Compute the noise of the first readings of episodes about to start, in one pass.

        ``noise_keys``: the episodes' ``params["noise_key"]``. A single environment draws its
        episodes in blocks (:meth:`~visco_gym.envs.analytic.TaskEnv.next_episode`) and hands
        their keys here through :meth:`~visco_gym.tasks.base.Task.prepare_episodes`: the
        deviates of their first :data:`PREPARED_READINGS` readings in one numpy pass, where
        each reading otherwise costs ~8 us of Python (Box-Muller on Python ints). The deviates
        are a pure function of the key and the reading, so a prepared one is the one
        :func:`deviates` computes (:func:`~visco_gym.tasks.rng.normals_columns`: bitwise where
        numpy's ``log`` and ``cos`` are the C library's, within an ulp elsewhere), whoever
        prepared it; a later reading is computed when it comes. Forgets the block before.
        """
        if not self._noisy or not noise_keys:
            self._prepared = {}
            return
        # the block as one batch's readings 0 .. PREPARED_READINGS - 1, a row per episode
        block = {"noise_key": np.asarray(noise_keys, dtype=np.float64)}
        columns = deviates(block, 0.0, NUMPY, self.deviates_per_reading * PREPARED_READINGS)
        self._prepared = dict(zip(noise_keys, columns.T.tolist(), strict=True))

    def normalized(self, reading: list, t, xp=NUMPY):
        """Return the observation entries of a reading (values then time ``t``), saturated.

        A list of floats for one episode; for a batch an array, a row per environment.
        """
        if xp is SCALAR:  # saturated by comparisons (the builtins min and max cost more)
            out = []
            for v, g in zip((*reading, t + self.interval), self._gains):  # noqa: B905 (see read)
                x = v * g - 1.0
                out.append(x if -1.0 <= x <= 1.0 else (-1.0 if x < -1.0 else 1.0))
            return out
        # a batch: one block (environments x fields), the push copies it whole
        rows = len(self.fields)
        block = np.empty((rows, np.size(t)))
        np.multiply(reading, self._gain_column, out=block[:-1])
        block[:-1] -= 1.0
        block[-1] = (t + self.interval) * self._time_gain - 1.0
        np.minimum(np.maximum(block, -1.0, out=block), 1.0, out=block)
        return block.T

    def push(self, state: dict, entries: list, xp=NUMPY) -> None:
        """Put a reading's observation entries into ``state``'s history as the newest."""
        width = len(self.fields)
        keep = self.width - width
        if xp is SCALAR:
            state["history"] = entries + state["history"][:keep]
            return
        old = state["history"]
        new = np.empty_like(old)
        new[:, :width] = entries
        new[:, width:] = old[:, :keep]
        state["history"] = new

    def record(self, state: dict, measured: dict, xp=NUMPY) -> dict:
        """Push a measurement's reading into ``state``'s history; return its ``info`` part.

        ``measured`` holds the reading (``"reading"``, :attr:`fields` but the time) and its
        time (``"time"``); the returned dict is ``measured`` with the reading spread into its
        fields, as the tasks report it.
        """
        reading = measured["reading"]
        self.push(state, self.normalized(reading, measured["time"], xp), xp)
        info = dict(measured)
        del info["reading"]
        info.update(zip(self.fields[:-1], reading))  # noqa: B905 (see read)
        return info

    def observe(self, state: dict, xp=NUMPY) -> list:
        """Return the history's observation entries (newest first): floats, or one block."""
        return state["history"] if xp is SCALAR else [state["history"]]

    def entry(self, state: dict, field: str, reading: int = 0):
        """Return the normalized entry of ``field`` of the ``reading``-th newest reading."""
        return state["history"][reading * len(self.fields) + self.fields.index(field)]

    def physical(self, entry, field: str):
        """Return the physical value (m, N or s) of one observation entry of ``field``."""
        if field == "time":
            return (entry + 1.0) / self._time_gain - self.interval
        return 0.5 * (entry + 1.0) * self.scales[field.rsplit("_", 1)[0]]

    def decode(self, observation, offset: int) -> list:
        """Return the physical readings (newest first) of an observation's history.

        The inverse of the normalization below saturation, from entry ``offset`` on; slots
        without a reading are left out.
        """
        obs = np.asarray(observation, dtype=np.float64)
        if obs.ndim != 1 or obs.size < offset + self.width:
            raise ValueError(
                f"observation must be one environment's (1-D, its reading history at entries "
                f"{offset}..{offset + self.width - 1}), got shape {obs.shape}"
            )
        if not np.all(np.isfinite(obs)):
            raise ValueError(f"observation must be finite, got {observation!r}")
        width = len(self.fields)
        out = []
        for j in range(self.history):
            block = obs[offset + j * width : offset + (j + 1) * width]
            if block[-1] <= -1.0:
                continue
            out.append(
                {
                    field: float(self.physical(value, field))
                    for field, value in zip(self.fields, block, strict=True)
                }
            )
        return out


class Sensed:
    """A task with a tactile :class:`Sensor` (``self.sensor``): what the tactile tasks share.

    A mixin before :class:`~visco_gym.tasks.base.Task` in a task's bases; the task sets
    ``sensor`` and its creep definition ``creep``.
    """

    sensor: Sensor
    creep: str

    def prepare_episodes(self, episodes: list[dict]) -> None:
        """Compute the noise of the episodes' first readings at once (:meth:`Sensor.prepare`)."""
        self.sensor.prepare([params["noise_key"] for params in episodes])

    def hidden_pad(self, params: dict, force, t_n, t_t, radius, xp=NUMPY) -> tuple:
        """Return ``(a, K_n, K_t, K_m)`` of the episode's sensed pad at ages ``t_n``, ``t_t`` (s).

        The effect function at the ages over the episode's time scale (Eq. 11; ``g(0) = 1``),
        the moduli times its stiffness scale (:func:`pad_contact`); ``force`` (N) and the
        effective ``radius`` (m) as the task has them. One episode takes its material at once
        (:meth:`~visco_gym.tasks.base.Task.episode_material`: no closure, ~1 us of a ~50 us
        step); a batch evaluates each material of a list and picks each episode's.
        """
        creep, gamma, scale = self.creep, params["time_scale"], params["stiffness_scale"]
        if xp is SCALAR:
            m = self.episode_material(params)
            g_n = 1.0 if t_n == 0 else m.g_kernel(t_n / gamma, creep, xp)
            g_t = 1.0 if t_t == 0 else m.g_kernel(t_t / gamma, creep, xp)
            return pad_contact(m, creep, force, radius, g_n, g_t, scale, xp)
        ages = reduced_ages(t_n, t_t, gamma)  # both ages in one pass

        def law(m):
            g_n, g_t = m.g_kernel(ages, creep, xp)
            return pad_contact(m, creep, force, radius, g_n, g_t, scale, xp)

        return self.by_material(params, law)


def deviates(params: dict, tick, xp=NUMPY, count: int = NOISE_PER_READING):
    """Return the ``count`` (even) normal deviates of reading ``tick`` of an episode.

    A list of floats for one episode; for a batch an array, a row per deviate.
    """
    start = tick * count
    if xp is SCALAR:
        return normals_scalar(int(params["noise_key"]), int(start), count)
    keys = np.asarray(params["noise_key"]).astype(np.uint64)
    return normals_columns(keys, np.asarray(start).astype(np.uint64), count)


def reduced_ages(t_n, t_t, gamma) -> np.ndarray:
    """Return the ages over the time scale, ``(t_n / gamma, t_t / gamma)``, as two rows.

    For the effect function of both ages in one pass (``Material.g_kernel``). Broadcasts the
    three (a grid of plans over materials); a batch's arrays of one shape go straight into one
    block (``np.broadcast_arrays`` and ``np.stack`` cost ~14 us a step).
    """
    if (
        type(t_n) is np.ndarray
        and type(t_t) is np.ndarray
        and t_n.shape == t_t.shape == np.shape(gamma)
    ):
        return np.array((t_n, t_t)) / gamma
    t_n, t_t, gamma = np.broadcast_arrays(t_n, t_t, gamma)
    return np.stack((t_n, t_t)) / gamma


def pad_contact(material, creep, force, radius, g_n, g_t, scale, xp=NUMPY):
    """Return ``(a, K_n, K_t, K_m)`` of a pad whose moduli are ``scale`` times the material's.

    ``g_n``, ``g_t``: the effect function at the normal and tangential ages over the episode's
    time scale; ``radius`` the effective radius (m). The torsional age is the tangential one.
    """
    # moduli x scale: the radius (Eq. 14, a^3 ~ F / E) of the material's pad under F / scale,
    # one cube root where the radius over cbrt(scale) took two
    a = contact_radius_from_g(material, creep, force / scale, radius, g_n, xp)
    k_n, k_t, k_m = stiffness_from_contact_radius(material, creep, a, g_n, g_t, g_t)
    return a, k_n * scale, k_t * scale, k_m * scale


def full_scale(materials, largest_of) -> dict:
    """Return the largest noiseless readings over every material an episode may draw.

    ``largest_of(material)`` gives one material's largest readings the config admits; the
    sensor's full scale takes each quantity's largest over them (a list's materials alike).
    """
    each = [largest_of(m) for m in materials]
    return {key: max(r[key] for r in each) for key in each[0]}


def reading_scales(task_bounds: dict) -> dict:
    """Full-scale values of the sensor (its range): a reading maps ``[0, full] -> [-1, 1]``.

    ``task_bounds`` gives the largest noiseless value of each quantity the config admits; the
    range adds half again for noise, and a reading beyond saturates, as a sensor's does.
    """
    return {q: 1.5 * value for q, value in task_bounds.items()}


def log_uniform_nodes(bounds, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights (summing to 1) of a log-uniform prior on ``bounds``."""
    low, high = bounds
    if high == low or count == 1:
        return np.array([math.sqrt(low * high)]), np.ones(1)
    x, w = np.polynomial.legendre.leggauss(count)
    log_low, log_high = math.log(low), math.log(high)
    return np.exp(log_low + 0.5 * (x + 1.0) * (log_high - log_low)), 0.5 * w


PRIOR_NODES = (7, 5)  # quadrature nodes of the stiffness scale and of the time scale


def prior_nodes(task, nodes=PRIOR_NODES) -> tuple:
    """Return the quadrature ``(stiffness scales, time scales, weights)`` of a task's prior.

    A tensor Gauss-Legendre rule in the logs of the two hidden scales (``task.config["hidden"]``),
    flattened: one node per material.
    """
    hidden = task.config["hidden"]
    s_nodes, s_w = log_uniform_nodes(hidden["stiffness_scale"], nodes[0])
    g_nodes, g_w = log_uniform_nodes(hidden["time_scale"], nodes[1])
    s, g = np.meshgrid(s_nodes, g_nodes, indexing="ij")
    return s.ravel(), g.ravel(), np.outer(s_w, g_w).ravel()


PRIOR_CACHE_SIZE = 4096  # entries kept per cache (the oldest go first)


def prior_cached(cache: dict, task, observed: dict, nodes, compute):
    """Return ``compute()`` cached per task config, observed quantities and prior nodes.

    What the prior alone decides for an episode (a blind plan) depends on these only: the
    sensor is left out of the key, so tasks that differ in their sensor (a noise sweep, the
    default and the ideal sensor) share the entries. ``cache`` is the caller's dict.
    """
    config = {k: v for k, v in task.config.items() if k != "sensor"}
    key = (
        json.dumps(config, sort_keys=True, default=str),
        tuple(sorted(observed.items())),
        tuple(nodes),
    )
    if key not in cache:
        if len(cache) >= PRIOR_CACHE_SIZE:
            cache.pop(next(iter(cache)))
        cache[key] = compute()
    return cache[key]


def reading_sigma(config: dict, scale: float) -> float:
    """Return a reading's standard deviation: noise and quantization (floored when ideal).

    ``config`` is one quantity's sensor config (``noise``, ``resolution``), ``scale`` its full
    scale: the floor, ``1e-9`` of it, keeps the likelihood of an ideal sensor finite.
    """
    sigma = math.sqrt(config["noise"] ** 2 + config["resolution"] ** 2 / 12.0)
    return max(sigma, 1e-9 * scale)


def time_identified(readings: list) -> bool:
    """Return whether readings identify the time scale: some reading after the close."""
    return any(r["time"] > 0 for r in readings)
