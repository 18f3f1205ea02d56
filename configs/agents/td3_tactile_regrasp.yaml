# TD3 on the analytic TactileRegrasp task: a deterministic policy over the observation (the
# last sensor.history readings), trained on the shaped insertion reward (agents/wrappers.py:
# the expected success for the episode's true material, less 1 per mm of the correction's
# distance from the best one; a training signal only) and evaluated on the environment's own
# reward. Why not PPO: the insertion needs the correction within 0.15 mm of the drift out of
# +-3 mm, a regression that PPO's score-function gradient learns too coarsely (0.14-0.2 mm
# median error after 1.5-2M steps, and it never waits to read the creep); TD3 follows its
# critic's gradient in the action. The exploration noise is wide on the command and the angle
# (so that keeping, regrasping and holding are tried from every state) and fine on the
# corrections. Not yet the recipe that learns the task: it waits one interval and reaches 0.54
# on its evaluation tasks at 200-250k steps (clairvoyant 0.686, blind 0.513), then drifts.
algorithm: td3
env: visco_gym/TactileRegraspAnalytic-v0
timesteps: 350000
seeds: [0, 1, 2]
n_envs: 8
training_reward: shaped
normalize: {observation: true, reward: false}
hyperparameters:
  learning_rate: 0.0003
  batch_size: 256
  gamma: 0.99
  buffer_size: 350000
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 2
  action_noise: {sigma: [1.0, 1.0, 0.03, 0.03]}
  policy_kwargs: {net_arch: [256, 256]}
evaluation: {every: 50000, episodes: 200, seed: 1000000}
checkpoint_every: 50000
