# The default PPO Preload agent config as it was in visco-gym 0.12 (8 single environments in
# SB3's DummyVecEnv): the reference of benchmarks/bench_time_to_policy.py. Kept as it was.
algorithm: ppo
env: visco_gym/PreloadAnalytic-v0
env_config: {}
timesteps: 200000
seeds: [0, 1, 2]
n_envs: 8
vec_env: dummy
normalize: {observation: false, reward: false}
policy: MlpPolicy
hyperparameters:
  learning_rate: 0.001
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.0
  gae_lambda: 0.0
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128]}
evaluation: {every: 20000, episodes: 100, seed: 1000000}
checkpoint_every: 50000
torch_threads: 1
