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
its own calls for a new task (``docs/custom_task.md``).
"""

from .registration import TASKS, env_ids, register_task, spec_of
from .tasks import BUILTIN

__version__ = "0.2.0"

for _spec in BUILTIN:
    register_task(_spec)

# The tables before 0.2, derived from the records: id -> class names in visco_gym.envs.
ENVIRONMENTS = {
    spec.analytic_id.split("/")[1]: (f"{spec.title}AnalyticEnv", f"{spec.title}AnalyticVectorEnv")
    for spec in BUILTIN
}
SIMULATED = {spec.simulated_id.split("/")[1]: f"{spec.title}Env" for spec in BUILTIN if spec.scene}

__all__ = ["TASKS", "env_ids", "register_task", "spec_of"]
