# PPO on the analytic Preload task: the default agent (a one-decision contextual bandit, so
# gamma = 0 and no bootstrapping). Since 0.13: 32 environments of the task's native vector
# environment, rollouts of 1,024 steps in minibatches of 512 and a learning rate falling
# linearly from 2e-3 to 0, which reach a 5 % gap on the held-out tasks in a quarter of the
# training time of 0.12's 8 DummyVecEnv environments (benchmarks/bench_time_to_policy.py;
# that config is benchmarks/configs/ppo_preload_0.12.yaml). About 45 s for 200k steps on one
# CPU core.
algorithm: ppo
env: visco_gym/PreloadAnalytic-v0
env_config: {}
timesteps: 200000
seeds: [0, 1, 2]
n_envs: 32
vec_env: native
normalize: {observation: false, reward: false}
policy: MlpPolicy
hyperparameters:
  learning_rate: lin_0.002
  n_steps: 32
  batch_size: 512
  n_epochs: 10
  gamma: 0.0
  gae_lambda: 0.0
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128]}
evaluation: {every: 20000, episodes: 100, seed: 1000000}
checkpoint_every: 50000
torch_threads: 1
