# PPO on the analytic TactileRegrasp task: a feed-forward policy over the observation, which holds the
# last sensor.history readings. Trained on the expected success at the end of the episode
# (the realized outcome's draw averaged out for the episode's material: a training signal
# only, agents/wrappers.py); evaluated on the environment's own reward.
algorithm: ppo
env: visco_gym/TactileRegraspAnalytic-v0
timesteps: 3000000
seeds: [0, 1, 2]
n_envs: 16
training_reward: expected
normalize: {observation: true, reward: false}
hyperparameters:
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 1.0
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128]}
evaluation: {every: 250000, episodes: 200, seed: 1000000}
checkpoint_every: 500000
