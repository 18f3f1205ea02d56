"""visco-gym: time-aware robotic grasping with viscoelastic fingertips.

``import visco_gym`` registers the environments of the built-in tasks with Gymnasium::

    import gymnasium as gym
    import visco_gym

    env = gym.make("visco_gym/PreloadAnalytic-v0")
    vec = gym.make_vec(
        "visco_gym/PreloadAnalytic-v0", num_envs=1024, vectorization_mode="vector_entry_point"
    )

Each task is one record (:class:`~visco_gym.tasks.base.TaskSpec`); its environment classes and
ids are generated from it by :func:`~visco_gym.registration.register_task`, which a package of
its own calls for a new task (``docs/custom_task.md``). Such a package that declares its module
under the entry-point group ``visco_gym.tasks`` is imported here too, so its ids work wherever
visco-gym's do (the ``visco-gym`` command, worker processes).
"""

import warnings
from importlib.metadata import entry_points

from .registration import TASKS, env_ids, register_task, spec_of
from .tasks import BUILTIN

__version__ = "0.13.17"

for _spec in BUILTIN:
    register_task(_spec)

# The tables before 0.2, derived from the records: id -> class names in visco_gym.envs.
ENVIRONMENTS = {
    spec.analytic_id.split("/")[1]: (f"{spec.title}AnalyticEnv", f"{spec.title}AnalyticVectorEnv")
    for spec in BUILTIN
}
SIMULATED = {spec.simulated_id.split("/")[1]: f"{spec.title}Env" for spec in BUILTIN if spec.scene}


def _load_task_plugins() -> None:
    """Import the modules of the entry-point group ``visco_gym.tasks`` (they register tasks)."""
    for entry in entry_points(group="visco_gym.tasks"):
        try:
            entry.load()
        except Exception as error:  # a broken plugin must not break visco_gym: say so
            warnings.warn(
                f"visco_gym: the task plugin {entry.name!r} ({entry.value}) failed to load: "
                f"{error!r}",
                RuntimeWarning,
                stacklevel=2,
            )


_load_task_plugins()

__all__ = ["TASKS", "env_ids", "register_task", "spec_of"]
