"""visco-gym: time-aware robotic grasping with viscoelastic fingertips.

``import visco_gym`` registers the environments with Gymnasium::

    import gymnasium as gym
    import visco_gym

    env = gym.make("visco_gym/PreloadAnalytic-v0")
    vec = gym.make_vec(
        "visco_gym/PreloadAnalytic-v0", num_envs=1024, vectorization_mode="vector_entry_point"
    )
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

# id: (single-environment class, native vector class), both in visco_gym.envs
ENVIRONMENTS = {
    "PreloadAnalytic-v0": ("PreloadAnalyticEnv", "PreloadAnalyticVectorEnv"),
    "RegraspAnalytic-v0": ("RegraspAnalyticEnv", "RegraspAnalyticVectorEnv"),
}

# PyBullet ids: single environments (vectorize them with make_vec's "sync"/"async" modes).
SIMULATED = {"Preload-v0": "PreloadEnv", "Regrasp-v0": "RegraspEnv"}

for _name, (_single, _vector) in ENVIRONMENTS.items():
    if f"visco_gym/{_name}" not in registry:
        register(
            id=f"visco_gym/{_name}",
            entry_point=f"visco_gym.envs:{_single}",
            vector_entry_point=f"visco_gym.envs:{_vector}",
        )
for _name, _single in SIMULATED.items():
    if f"visco_gym/{_name}" not in registry:
        register(id=f"visco_gym/{_name}", entry_point=f"visco_gym.envs:{_single}")
