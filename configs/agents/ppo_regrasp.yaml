# PPO on the analytic Regrasp task (sequential decisions: keep, move or lift). About 75 s for
# 600k steps on one core. It learns the best never-regrasp behaviour (lift at once) but not yet
# the early regrasp the optimum makes: see docs/results.md.
algorithm: ppo
env: visco_gym/RegraspAnalytic-v0
timesteps: 600000
seeds: [0, 1]
n_envs: 16
normalize: {observation: false, reward: false}
hyperparameters:
  learning_rate: 0.001
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 1.0
  gae_lambda: 0.9
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128]}
evaluation: {every: 100000, episodes: 200, seed: 1000000}
checkpoint_every: 200000
