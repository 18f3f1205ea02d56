# SAC on the analytic Preload task (off-policy; slower per step than PPO on one core).
algorithm: sac
env: visco_gym/PreloadAnalytic-v0
timesteps: 30000
seeds: [0, 1]
n_envs: 8
hyperparameters:
  learning_rate: 0.001
  batch_size: 256
  gamma: 0.0
  learning_starts: 2000
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
evaluation: {every: 10000, episodes: 100, seed: 1000000}
checkpoint_every: 10000
