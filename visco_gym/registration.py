"""Task records to environment classes and Gymnasium ids, by one loop.

:func:`register_task` takes a :class:`~visco_gym.tasks.base.TaskSpec` and generates its
environment classes, an analytic single environment, its native vector version and, when the
record names a scene, the simulated environment, each a thin subclass of the generic
:class:`~visco_gym.envs.analytic.AnalyticEnv`, :class:`~visco_gym.envs.analytic.AnalyticVectorEnv`
or :class:`~visco_gym.envs.simulated.SimulatedEnv` that carries the record. The classes are
published in :mod:`visco_gym.envs` (so that environments pickle) and registered with Gymnasium.
``import visco_gym`` registers the built-in tasks; a package of its own registers its task the
same way (``docs/custom_task.md``).
"""

from __future__ import annotations

import importlib

from gymnasium.envs.registration import register, registry

from .tasks.base import TaskSpec

TASKS: dict[str, TaskSpec] = {}  # name -> record, in registration order
_CLASSES: dict[str, dict[str, type]] = {}  # name -> the record's generated classes


def environment_classes(spec: TaskSpec) -> dict[str, type]:
    """Return the environment classes of a record, by class name (not yet published)."""
    from .envs.analytic import AnalyticEnv, AnalyticVectorEnv
    from .envs.simulated import SimulatedEnv

    def make(name: str, base: type, kind: str, **extra) -> type:
        namespace = {
            "task_spec": spec,
            "__doc__": spec.docstring(kind),
            "__module__": "visco_gym.envs",
            "__qualname__": name,
            **extra,
        }
        return type(name, (base,), namespace)

    analytic_modes = ["rgb_array"] if spec.frame is not None else []
    classes = {
        f"{spec.title}AnalyticEnv": make(
            f"{spec.title}AnalyticEnv",
            AnalyticEnv,
            "analytic",
            metadata={"render_modes": analytic_modes, "render_fps": 4},
        ),
        f"{spec.title}AnalyticVectorEnv": make(
            f"{spec.title}AnalyticVectorEnv", AnalyticVectorEnv, "vector"
        ),
    }
    if spec.scene is not None:
        classes[f"{spec.title}Env"] = make(f"{spec.title}Env", SimulatedEnv, "simulated")
    return classes


def register_task(spec: TaskSpec) -> dict[str, type]:
    """Register a task: generate its environment classes and register its Gymnasium ids.

    Parameters
    ----------
    spec : TaskSpec
        The task's record.

    Returns
    -------
    dict
        The environment classes by name (also attributes of :mod:`visco_gym.envs`).

    Raises
    ------
    ValueError
        If another record already holds the task's name or one of its ids.
    """
    if not isinstance(spec, TaskSpec):
        raise ValueError(f"register_task needs a TaskSpec, got {type(spec).__name__}")
    known = TASKS.get(spec.name)
    envs = importlib.import_module("visco_gym.envs")
    if known is not None:
        if known == spec:  # the same record again (a module imported twice): nothing to do
            return dict(_CLASSES[spec.name])
        raise ValueError(f"a task named {spec.name!r} is registered already")
    for env_id in spec.env_ids:
        if env_id in registry:
            raise ValueError(f"the id {env_id!r} is registered already")
    classes = environment_classes(spec)
    for name, cls in classes.items():
        if hasattr(envs, name):
            raise ValueError(f"visco_gym.envs has a {name!r} already")
        setattr(envs, name, cls)
    TASKS[spec.name], _CLASSES[spec.name] = spec, classes
    register(
        id=spec.analytic_id,
        entry_point=f"visco_gym.envs:{spec.title}AnalyticEnv",
        vector_entry_point=f"visco_gym.envs:{spec.title}AnalyticVectorEnv",
    )
    if spec.simulated_id is not None:
        register(id=spec.simulated_id, entry_point=f"visco_gym.envs:{spec.title}Env")
    return classes


def spec_of(env_or_id) -> TaskSpec:
    """Return the record of a registered id (``"visco_gym/PreloadAnalytic-v0"``) or environment.

    Raises
    ------
    ValueError
        If the id belongs to no registered task.
    """
    if not isinstance(env_or_id, str):
        return env_or_id.unwrapped.task_spec
    env_id = env_or_id.split(":")[-1]  # "module:id" as gym.make takes it
    for spec in TASKS.values():
        if env_id in spec.env_ids:
            return spec
    raise ValueError(f"{env_or_id!r} is not an id of a registered task; known: {env_ids()}")


def env_ids() -> list[str]:
    """Return every registered task's ids."""
    return [env_id for spec in TASKS.values() for env_id in spec.env_ids]
