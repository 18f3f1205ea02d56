# PPO on the analytic Regrasp task (sequential decisions: keep, move or lift).
algorithm: ppo
env: visco_gym/RegraspAnalytic-v0
timesteps: 1000000
seeds: [0, 1, 2]
n_envs: 8
normalize: {observation: false, reward: false}
hyperparameters:
  learning_rate: 0.0003
  n_steps: 512
  batch_size: 512
  n_epochs: 10
  gamma: 1.0
  gae_lambda: 0.95
  ent_coef: 0.005
  policy_kwargs: {net_arch: [128, 128]}
evaluation: {every: 50000, episodes: 100, seed: 1000000}
checkpoint_every: 100000
