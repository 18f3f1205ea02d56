"""The task interface: what every environment, backend and tool asks of a task.

A task is pure logic over the contact model, in the spirit of Gymnasium's ``FuncEnv``: it holds
no episode and calls no simulator. Its methods take a backend ``xp``
(:data:`~visco_gym.model.backend.SCALAR` for one episode on Python floats,
:data:`~visco_gym.model.backend.NUMPY` for a batch on arrays), so one definition drives the
single environments, the native vector environments, the PyBullet scenes and the analytic
optima.

One step of any environment is the same three calls:

1. :meth:`Task.decide`: what the action does to the task's state (pure bookkeeping: the new
   state, the timeline's events, the decision's costs);
2. a *measurement* of the grasp the decision leaves: analytic (:meth:`Task.measure`, the model's
   closed form) or simulated (a scene's ``play``, :class:`~visco_gym.sim.scene.Scene`);
3. :meth:`Task.score`: reward, termination and ``info`` from the decision and what was measured.

:meth:`Task.transition` chains the three for the analytic case. A task's records (episode
parameters, state, decision, measurement) are plain mappings of floats or arrays, typed by the
task module's ``TypedDict`` classes, so a batch is the same record with array values.

:class:`TaskSpec` is the registry record of a task: the task, its scene, the schematic renderer,
the analytic reference (optimum), the heuristic baselines and what evaluation plots. The
environment classes and the Gymnasium ids are generated from these records
(:func:`visco_gym.registration.register_task`); a new task is a task module, a scene module and
one record (``docs/custom_task.md``).
"""

from __future__ import annotations

import abc
import importlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

import numpy as np
from gymnasium import spaces

from ..model.backend import NUMPY
from .config import materials_of, resolve


class StiffnessLaw(Protocol):
    """A task's contact law for one episode: pad stiffness from forces and contact ages.

    ``law(forces, t_n, t_t) -> (K_n, K_t, K_m)``: ``forces`` (N) has shape ``(n, pads)``, the
    normal and tangential load ages ``t_n`` and ``t_t`` (s) shape ``(n, 1)`` (they broadcast);
    each result (N/m, N/m, N m/rad) has the shape of ``forces``. The torsional age is the
    tangential one wherever a task loads torsion.
    """

    def __call__(self, forces: np.ndarray, t_n: np.ndarray, t_t: np.ndarray) -> tuple:
        """Return ``(K_n, K_t, K_m)`` at the forces and ages."""


# One step's result: (state, reward, terminated, truncated, info).
StepResult = tuple[dict, Any, Any, Any, dict]


def _pick(index: np.ndarray, values: list):
    """Return, element by element, ``values[index]`` of equally shaped values (or tuples)."""
    first = values[0]
    if isinstance(first, tuple | list):
        return type(first)(_pick(index, [v[i] for v in values]) for i in range(len(first)))
    out = np.asarray(first, dtype=float)
    for k, value in enumerate(values[1:], start=1):
        out = np.where(index == k, value, out)
    return out


# A single environment's largest block of episodes drawn on numpy (Task.batch_starts): per
# episode, Tactile Regrasp's draw cost 9.9 us at 64, 7.0 at 128, 5.9 at 256 (22-27 one by one),
# Preload's 4.4, 2.9 and 2.3 (6.5); a block of 256 takes ~2 ms once every 256 episodes.
BATCH_BLOCK = 256


def episodes_ahead_of(num_envs: int, in_all: int = 4096, least: int = 4) -> int:
    """Return about ``in_all`` episodes spread over ``num_envs``, ``least`` to 64 each.

    The rule of :meth:`Task.episodes_ahead` (a native vector environment's restart queue, a
    single environment's largest block).
    """
    return max(least, min(64, in_all // num_envs))


class Task(abc.ABC):
    """A time-aware grasping task: configuration, sampling, observation, decisions, scoring.

    Parameters
    ----------
    config : str, pathlib.Path, mapping or None
        A YAML file or mapping of config keys (the task's :attr:`schema`); None for defaults.
    **overrides
        Config values by top-level or dotted key (``**{"object.mass": 0.2}``).

    Attributes
    ----------
    name : str
        The task's config name (``visco-gym config NAME``).
    schema : dict
        The config schema (:class:`~visco_gym.tasks.config.Param` leaves).
    random_slots : int
        How many uniforms :meth:`sample` takes per episode.
    batch_starts : bool
        Whether a single environment may start its large blocks of episodes on numpy (the
        batch path gives one episode's numbers and types); False by default.
    config : dict
        The resolved, validated config.
    observation_space, action_space : gymnasium.spaces.Box
        The normalized spaces (every entry in [-1, 1]).
    reference : tuple of float
        G1-G3 of the task's reference grasp, which normalizes the metric reward.
    """

    name: ClassVar[str]
    schema: ClassVar[dict]
    random_slots: ClassVar[int]
    #: Whether a single environment may draw a large block of episodes on numpy, as a native
    #: vector environment draws them (:func:`~visco_gym.envs.analytic.block_starts`): true
    #: where :meth:`sample`, :meth:`initial_state` and :meth:`observe_episode` give the same
    #: numbers on a batch as one episode at a time (the built-in tasks, tested), False by
    #: default (a new task's two paths may differ; its single environments then draw one by one).
    batch_starts: ClassVar[bool] = False
    observation_space: spaces.Box
    action_space: spaces.Box
    reference: tuple

    def __init__(self, config=None, **overrides):
        self.config = resolve(self.schema, config, **overrides)
        if "material" in self.config:
            self.materials, self._material_cdf = materials_of(self.config["material"])
            # the nominal material: the reference grasp's, the sensor's full scale's
            self.material = self.materials[0]
            if len(self.materials) > 1:  # one uniform more per episode draws its material
                self.random_slots = type(self).random_slots + 1

    # --- episodes drawn ahead (a vector environment's restarts, a single one's blocks) ----------
    def episodes_ahead(self, num_envs: int) -> int:
        """Return the episodes per environment an environment draws ahead.

        A native vector environment's restarts take their episodes from a queue refilled in
        one batch draw every few steps (:class:`~visco_gym.envs.analytic.AnalyticVectorEnv`);
        a single environment (``num_envs`` 1) draws its episodes in blocks that double from
        one after a seed up to this many (:meth:`~visco_gym.envs.analytic.TaskEnv.next_episode`).
        A performance setting only, since an episode is the same whenever it is drawn. By
        default about 4096 episodes in all, between 4 and 64 each: a draw's fixed cost is
        spread over several steps, and a draw stays small enough for the CPU's cache
        (measured: 16k episodes of Tactile Preload at once cost 4x as much per episode as
        4000). A task whose draw is cheap to start may keep fewer (Tactile Preload). A single
        environment of a task with :attr:`batch_starts` draws blocks of up to
        :data:`BATCH_BLOCK` on numpy (its draw's ~100 calls spread over more episodes).
        """
        if num_envs == 1 and self.batch_starts:
            return BATCH_BLOCK
        return episodes_ahead_of(num_envs)

    def prepare_episodes(self, episodes: list[dict]) -> None:
        """Prepare episodes a single environment has drawn ahead, before the first starts.

        ``episodes``: their parameters (:meth:`sample`), in order. A hook for per-episode work
        that costs less in one batch than episode by episode (the tactile tasks compute their
        readings' noise here, :meth:`~visco_gym.tasks.tactile.Sensor.prepare`); it must not
        change what an episode is, and an episode may start without it (a block of one, after
        a seed). By default nothing.
        """
        return None  # (a hook with a default, not an abstract method)

    # --- materials drawn per episode ------------------------------------------------------------
    def draw_material(self, params: dict, u) -> None:
        """Put the episode's material in ``params`` (``material_index``), from the last uniform.

        Nothing for a task of one material (its uniforms, and so its episodes, as before).
        The index is the first material whose cumulative weight exceeds the uniform.
        """
        if len(getattr(self, "materials", ())) <= 1:
            return
        last = u[-1]
        cdf = self._material_cdf
        if isinstance(last, float):
            params["material_index"] = float(next(i for i, c in enumerate(cdf) if last < c))
        else:
            index = np.searchsorted(np.asarray(cdf), np.asarray(last), side="right")
            params["material_index"] = np.minimum(index, len(cdf) - 1).astype(float)

    def require_one_material(self, what: str) -> None:
        """Raise a ValueError naming ``what`` when the episodes draw from a list of materials.

        For the references that marginalize over the hidden material by the task's family
        around one nominal material (a tactile task's blind optimum and its estimate): with
        a list their prior would leave the list out, so they refuse it instead.
        """
        if len(getattr(self, "materials", ())) > 1:
            raise ValueError(
                f"{what} assumes one nominal material; the config's 'material' is a list of "
                f"{len(self.materials)}: give one material for it"
            )

    def by_material(self, params: dict, compute):
        """Return ``compute(material)`` for each episode's material (:meth:`draw_material`).

        One material, or one episode (a scalar index): ``compute`` of that material; parameters
        without an index (the reference grasp's) take the nominal (first) material. A batch of
        episodes (an index array) evaluates ``compute`` for every material and picks each
        episode's, value by value (tuples of arrays alike).
        """
        materials = getattr(self, "materials", ())
        index = params.get("material_index") if len(materials) > 1 else None
        if index is None or np.ndim(index) == 0:  # one material, or one episode's
            return compute(self.episode_material(params))
        return _pick(np.asarray(index), [compute(m) for m in materials])

    def episode_material(self, params: dict):
        """Return one episode's material (:meth:`draw_material`): a single environment's.

        The nominal (first) material for a task of one material and for parameters without an
        index (the reference grasp's). A scalar step's kernels call it directly, where
        :meth:`by_material` would build a closure per call (~1 us of a ~50 us step).
        """
        materials = getattr(self, "materials", ())
        if len(materials) > 1 and (index := params.get("material_index")) is not None:
            return materials[int(index)]
        return self.material

    # --- episodes -------------------------------------------------------------------------------
    @abc.abstractmethod
    def sample(self, u) -> dict:
        """Draw an episode's parameters from :attr:`random_slots` uniforms in [0, 1).

        ``u`` is a sequence of floats (one episode) or of equal-length arrays (a batch).
        """

    @abc.abstractmethod
    def initial_state(self, params: dict, xp=NUMPY) -> dict:
        """Return the state at the episode's start (a mapping of floats or arrays)."""

    def observe_state(self, state: dict, xp=NUMPY) -> list:
        """Return the observation entries that change within an episode (none by default)."""
        return []

    @abc.abstractmethod
    def observe_episode(self, params: dict, xp=NUMPY) -> list:
        """Return the observation entries that are constant over an episode, in [-1, 1]."""

    def observe(self, params: dict, state: dict, xp=NUMPY) -> list:
        """Return the whole observation: progress entries, then episode entries."""
        return self.observe_state(state, xp) + self.observe_episode(params, xp)

    # --- one step -------------------------------------------------------------------------------
    @abc.abstractmethod
    def decide(self, params: dict, state: dict, unit_action, xp=NUMPY) -> dict:
        """Return what an action (in [-1, 1]^d, checked and clipped) does: the decision record.

        The record holds the new ``state`` and whatever a measurement and :meth:`score` need
        (events of the timeline, costs). It is what a scene plays. An entry the decision
        changes is a new array (or float), never one kept elsewhere or a view of an input: a
        native vector environment writes its restarted episodes into the arrays of the state
        a step returns that no ``info`` holds.
        """

    @abc.abstractmethod
    def measure(self, params: dict, decision: dict, xp=NUMPY) -> dict:
        """Return the analytic measurement of the grasp a decision leaves (the model's twin).

        At least ``G1``-``G3``, ``dropped`` and ``survived``; a scene's ``play`` returns the
        same keys from the simulation, and may add its own (they reach ``info``).
        """

    @abc.abstractmethod
    def score(self, params: dict, decision: dict, measured: dict, xp=NUMPY) -> StepResult:
        """Return ``(state, reward, terminated, truncated, info)`` of a measured decision.

        The one reward path of every environment: ``info`` carries every reward term, and
        measured quantities the task does not compute itself pass through to it. Like
        :meth:`decide`, a state entry it changes is a new array.
        """

    def transition(self, params: dict, state: dict, unit_action, xp=NUMPY) -> StepResult:
        """Return one analytic step: :meth:`decide`, :meth:`measure`, then :meth:`score`."""
        decision = self.decide(params, state, unit_action, xp)
        return self.score(params, decision, self.measure(params, decision, xp), xp)

    # --- physics --------------------------------------------------------------------------------
    @abc.abstractmethod
    def contact_law(self, params: dict) -> StiffnessLaw:
        """Return the episode's contact law for the simulated pads (see :class:`StiffnessLaw`)."""


def resolve_reference(reference):
    """Return the object a ``"module:attribute"`` string names, or ``reference`` itself.

    Records name their parts by strings so that a record imports nothing heavy (PyBullet, the
    optima) until the part is used, as Gymnasium's entry points do.
    """
    if not isinstance(reference, str):
        return reference
    module, _, attribute = reference.partition(":")
    if not attribute:
        raise ValueError(f"a reference must read 'module:attribute', got {reference!r}")
    target: Any = importlib.import_module(module)
    for part in attribute.split("."):
        target = getattr(target, part)
    return target


@dataclass(frozen=True)
class TaskSpec:
    """The registry record of a task: everything environments and tools look up about it.

    Parts given as ``"module:attribute"`` strings are imported when first used
    (:func:`resolve_reference`).

    Parameters
    ----------
    name : str
        Config name of the task (``visco-gym config NAME``), lower case.
    title : str
        Prefix of the generated class names and ids: ``{title}AnalyticEnv``,
        ``{title}AnalyticVectorEnv``, ``{title}Env``; ids ``{namespace}/{title}Analytic-v{version}``
        and ``{namespace}/{title}-v{version}``.
    task : type or str
        The :class:`Task` subclass.
    module : str
        The module that registers the record; ``gym.make("MODULE:ID")`` in a fresh process
        (a worker) imports it first.
    scene : type, str or None
        The scene class of the simulated environment (None: analytic only).
    frame : callable, str or None
        Schematic renderer of the analytic environment, ``frame(task, params, state, info)``
        returning an RGB array (None: no ``rgb_array`` rendering).
    reference : callable or str
        The analytic optimum, ``reference(task, params)`` returning a plan: a callable from an
        observation to the optimal action.
    baselines : callable or str
        ``baselines(task, seed)``: the heuristic policies (:class:`~visco_gym.policies.Policy`).
    references : callable, str or None
        For a task with hidden quantities: ``references(task)`` returning the reference
        policies ``{"clairvoyant", "blind", "estimate_then_act"}`` that ``visco-gym
        references`` compares (None: the task hides nothing).
    best_heuristic : str
        Name of the baseline a learned policy must beat (reported as the margin).
    plot_actions : callable, str or None
        ``plot_actions(results, out)``: an evaluation's plot of learned against optimal actions.
    episode_keys : tuple of str
        ``info`` keys an evaluation keeps of each episode's last step.
    trace_keys : mapping
        ``{name: info key}``: what an evaluation keeps of every step, as lists under ``name``.
    training_rewards : mapping
        Named training-time reward wrappers (``training_reward`` of an agent config), each a
        ``gymnasium.Wrapper`` class or reference; they apply to the analytic environment.
    teacher : callable, str or None
        For a task with hidden quantities: ``teacher(task, params, state)`` returning the action
        a policy told them takes and the weight of imitating each action entry: the labels of
        imitation training (``algorithm: dagger``; None: no teacher).
    evaluation_episodes : int
        Held-out tasks of a results evaluation.
    description, observation, action, rewards, episode_end, version_history : str
        The sections of the generated environments' docstrings.
    version : int
        The ids' version number; a changed task gets a new one.
    namespace : str
        The ids' namespace.
    """

    name: str
    title: str
    task: Any
    module: str
    reference: Any
    baselines: Any
    scene: Any = None
    frame: Any = None
    references: Any = None
    best_heuristic: str = "random"
    plot_actions: Any = None
    episode_keys: tuple = ()
    trace_keys: Mapping[str, str] = field(default_factory=dict)
    training_rewards: Mapping[str, Any] = field(default_factory=dict)
    teacher: Any = None
    evaluation_episodes: int = 200
    description: str = ""
    observation: str = ""
    action: str = ""
    rewards: str = ""
    episode_end: str = ""
    version_history: str = ""
    version: int = 0
    namespace: str = "visco_gym"

    def __post_init__(self):
        """Validate the record's names."""
        if not (self.name and self.name == self.name.lower() and self.name.isidentifier()):
            raise ValueError(f"TaskSpec name must be a lower-case identifier, got {self.name!r}")
        if not (self.title and self.title[0].isupper() and self.title.isidentifier()):
            raise ValueError(f"TaskSpec title must be a capitalized identifier, got {self.title!r}")

    # --- ids and parts --------------------------------------------------------------------------
    @property
    def analytic_id(self) -> str:
        """Gymnasium id of the analytic environment (with a native vector entry point)."""
        return f"{self.namespace}/{self.title}Analytic-v{self.version}"

    @property
    def simulated_id(self) -> str | None:
        """Gymnasium id of the simulated environment, None for an analytic-only task."""
        if self.scene is None:
            return None
        return f"{self.namespace}/{self.title}-v{self.version}"

    @property
    def env_ids(self) -> tuple[str, ...]:
        """Every id the record registers."""
        return tuple(i for i in (self.analytic_id, self.simulated_id) if i is not None)

    def part(self, name: str):
        """Return the record's part ``name`` with any ``"module:attribute"`` string imported."""
        return resolve_reference(getattr(self, name))

    @property
    def task_class(self) -> type[Task]:
        """The task class."""
        return resolve_reference(self.task)

    def make_task(self, config=None, **overrides) -> Task:
        """Return a task of this record from a config and overrides."""
        return self.task_class(config, **overrides)

    def docstring(self, kind: str) -> str:
        """Return the docstring of a generated environment class (Gymnasium's sections)."""
        env_id = self.simulated_id if kind == "simulated" else self.analytic_id
        backend = {
            "analytic": "computed analytically with the contact model (one episode)",
            "vector": "computed analytically, N episodes stepped together with numpy",
            "simulated": "played out in PyBullet, the pads' stiffness from the creep model",
        }[kind]
        sections = [
            f"``{env_id}``: the {self.title} task, {backend}.",
            "",
            self.description.strip(),
            "",
            "Observation space",
            "-----------------",
            self.observation.strip(),
            "",
            "Action space",
            "------------",
            self.action.strip(),
            "",
            "Rewards",
            "-------",
            self.rewards.strip(),
            "",
            "Episode end",
            "-----------",
            self.episode_end.strip(),
            "",
            "Version history",
            "---------------",
            self.version_history.strip(),
        ]
        return "\n".join(sections) + "\n"
