# DAgger on the analytic TactileRegrasp task (agents/imitation.py): a feed-forward policy over
# the observation (the last sensor.history readings) fitted by weighted least squares to the
# actions of a privileged teacher, estimate-then-act told the true material
# (visco_gym.policies.tactile_regrasp.teacher), in the states the student itself visits. The
# teacher's labels are a training signal only: the policy sees only its observations, and
# evaluations use the environment's own reward. Why imitation rather than the reward: the
# insertion's correction must land within 0.15 mm out of +-3 mm, a regression the reward
# teaches too coarsely (docs/envs.md, agents/imitation.py). The command and angle have one
# actor network, the correction another (action_groups): the command's label depends on the
# hidden material, and its irreducible error, shared, drowns the correction's. 20 iterations of
# 8 x 1024 steps, 5,000 gradient steps after each, the step size falling from 1e-3 to 1e-4.
algorithm: dagger
env: visco_gym/TactileRegraspAnalytic-v0
timesteps: 163840
seeds: [0, 1, 2]
n_envs: 8
normalize: {observation: true, reward: false}
hyperparameters:
  learning_rate: 0.001
  final_learning_rate: 0.0001
  n_steps: 1024
  batch_size: 256
  gradient_steps: 5000
  beta: 0.7
  policy_kwargs: {net_arch: [256, 256], action_groups: [[0, 1], [2, 3]]}
evaluation: {every: 40960, episodes: 200, seed: 1000000}
checkpoint_every: 40960
