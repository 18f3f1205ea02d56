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
readings (:func:`history_keys`, layout in :data:`READING_FIELDS`).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.backend import NUMPY, SCALAR
from ..model.contact import contact_radius_from_g, stiffness_from_contact_radius
from .config import Param
from .rng import normals_array, normals_scalar

# What one reading holds, per pad for the first four (pad 1, pad 2), in observation order.
QUANTITIES = ("indentation", "radius", "shear", "force")
READING_FIELDS = (*(f"{q}_{pad}" for q in QUANTITIES for pad in (1, 2)), "time")
NOISE_PER_READING = 2 * len(QUANTITIES)
NO_READING = -1e9  # the time of a history slot that holds no reading yet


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


def history_keys(history: int) -> list[str]:
    """State keys of a reading history: ``f"{field}@{j}"``, reading j = 0 the newest."""
    return [f"{field}@{j}" for j in range(history) for field in READING_FIELDS]


def empty_history(history: int, like) -> dict:
    """Return a history without readings: zeros, and the time :data:`NO_READING`."""
    zero = 0.0 * like
    out = {key: zero for key in history_keys(history)}
    for j in range(history):
        out[f"time@{j}"] = zero + NO_READING
    return out


def push_reading(state: dict, reading: dict, history: int, where=None, xp=NUMPY) -> dict:
    """Return ``state``'s history with ``reading`` as the newest (where ``where`` holds).

    ``reading`` maps every :data:`READING_FIELDS` name to a value; the oldest falls out.
    """
    out = {}
    for j in range(history - 1, 0, -1):
        for field in READING_FIELDS:
            out[f"{field}@{j}"] = state[f"{field}@{j - 1}"]
    for field in READING_FIELDS:
        out[f"{field}@0"] = reading[field]
    if where is None:
        return out
    if xp is SCALAR:
        return out if where else {key: state[key] for key in out}
    return {key: np.where(where > 0, value, state[key]) for key, value in out.items()}


def sensed(value, noise: float, resolution: float, deviate):
    """Return a reading of ``value``: plus ``noise`` times a standard normal deviate, quantized."""
    out = value + noise * deviate if noise > 0 else value
    if resolution > 0:
        return (
            resolution * np.round(out / resolution)
            if not isinstance(out, float)
            else (resolution * round(out / resolution))
        )
    return out


def deviates(params: dict, tick, xp=NUMPY):
    """Return the :data:`NOISE_PER_READING` normal deviates of reading ``tick`` of an episode."""
    start = tick * NOISE_PER_READING
    if xp is SCALAR:
        return normals_scalar(int(params["noise_key"]), int(start), NOISE_PER_READING)
    keys = np.asarray(params["noise_key"]).astype(np.uint64)
    return list(normals_array(keys, np.asarray(start).astype(np.uint64), NOISE_PER_READING).T)


def read(true: dict, params: dict, tick, sensor: dict, t, xp=NUMPY) -> dict:
    """Sensor readings of the true ``{quantity_pad: value}`` at reading ``tick``, time ``t``."""
    z = deviates(params, tick, xp)
    out = {}
    i = 0
    for q in QUANTITIES:
        cfg = sensor[q]
        for pad in (1, 2):
            out[f"{q}_{pad}"] = sensed(true[f"{q}_{pad}"], cfg["noise"], cfg["resolution"], z[i])
            i += 1
    out["time"] = t
    return out


def pad_contact(material, creep, force, radius, g_n, g_t, scale, xp=NUMPY):
    """Return ``(a, K_n, K_t, K_m)`` of a pad whose moduli are ``scale`` times the material's.

    ``g_n``, ``g_t``: the effect function at the normal and tangential ages over the episode's
    time scale; ``radius`` the effective radius (m). The torsional age is the tangential one.
    """
    cbrt = xp.cbrt(scale)
    a = contact_radius_from_g(material, creep, force, radius, g_n, xp) / cbrt
    k_n, k_t, k_m = stiffness_from_contact_radius(material, creep, a, g_n, g_t, g_t)
    return a, k_n * scale, k_t * scale, k_m * scale


def reading_scales(task_bounds: dict) -> dict:
    """Full-scale values of the sensor (its range): a reading maps ``[0, full] -> [-1, 1]``.

    ``task_bounds`` gives the largest noiseless value of each quantity the config admits; the
    range adds half again for noise, and a reading beyond saturates, as a sensor's does.
    """
    return {q: 1.5 * value for q, value in task_bounds.items()}


def observe_history(
    state: dict, history: int, scales: dict, time_scale: float, interval: float, xp=NUMPY
) -> list:
    """Return the normalized observation entries of a reading history (newest first).

    Readings map ``[0, full scale] -> [-1, 1]`` and saturate beyond; the reading's time ``t``
    maps ``[-interval, time_scale] -> [-1, 1]``, so a reading at ``t = 0`` reads above -1 and
    a slot without a reading reads -1 (zeros elsewhere, which map to -1 too).
    """
    out = []
    clip = (lambda v: min(max(v, -1.0), 1.0)) if xp is SCALAR else (lambda v: np.clip(v, -1.0, 1.0))
    for j in range(history):
        for q in QUANTITIES:
            full = scales[q]
            for pad in (1, 2):
                out.append(clip(2.0 * state[f"{q}_{pad}@{j}"] / full - 1.0))
        t = state[f"time@{j}"]
        out.append(clip(2.0 * (t + interval) / (time_scale + interval) - 1.0))
    return out


def decode_history(
    observation, history: int, scales: dict, time_scale: float, interval: float, offset: int
) -> list:
    """Return the physical readings (newest first) of an observation's history.

    The inverse of :func:`observe_history` below saturation, from entry ``offset`` on; slots
    without a reading are left out.
    """
    obs = np.asarray(observation, dtype=np.float64)
    width = len(READING_FIELDS)
    out = []
    for j in range(history):
        block = obs[offset + j * width : offset + (j + 1) * width]
        if block[-1] <= -1.0:
            continue
        t = 0.5 * (block[-1] + 1.0) * (time_scale + interval) - interval
        reading = {"time": t}
        i = 0
        for q in QUANTITIES:
            for pad in (1, 2):
                reading[f"{q}_{pad}"] = 0.5 * (block[i] + 1.0) * scales[q]
                i += 1
        out.append(reading)
    return out


def log_uniform_nodes(bounds, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights (summing to 1) of a log-uniform prior on ``bounds``."""
    low, high = bounds
    if high == low or count == 1:
        return np.array([math.sqrt(low * high)]), np.ones(1)
    x, w = np.polynomial.legendre.leggauss(count)
    log_low, log_high = math.log(low), math.log(high)
    return np.exp(log_low + 0.5 * (x + 1.0) * (log_high - log_low)), 0.5 * w
