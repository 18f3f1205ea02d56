# PPO on the analytic Regrasp task, trained on the expected survival at the test (the same
# expected return, much less noise: agents/wrappers.py); evaluated on the environment's reward.
# About 11 min for 4M steps on one core.
algorithm: ppo
env: visco_gym/RegraspAnalytic-v0
timesteps: 4000000
seeds: [0]
n_envs: 16
training_reward: expected
hyperparameters:
  learning_rate: 0.0005
  n_steps: 512
  batch_size: 1024
  n_epochs: 10
  gamma: 1.0
  gae_lambda: 0.9
  ent_coef: 0.002
  policy_kwargs: {net_arch: [128, 128]}
evaluation: {every: 500000, episodes: 200, seed: 1000000}
checkpoint_every: 1000000
