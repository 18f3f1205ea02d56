# RecurrentPPO (sb3-contrib) on the analytic TactileRegrasp task: an LSTM over the observations, so
# the policy may remember readings older than the observation's history. Trained on the
# expected success (a training signal only); evaluated on the environment's own reward.
algorithm: recurrent_ppo
env: visco_gym/TactileRegraspAnalytic-v0
timesteps: 1000000
seeds: [0, 1, 2]
n_envs: 16
training_reward: expected
normalize: {observation: true, reward: false}
hyperparameters:
  learning_rate: 0.0003
  n_steps: 128
  batch_size: 512
  n_epochs: 10
  gamma: 1.0
  gae_lambda: 0.95
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64], lstm_hidden_size: 64}
evaluation: {every: 250000, episodes: 200, seed: 1000000}
checkpoint_every: 500000
