# A sweep of PPO on the analytic Preload task: Optuna's TPE over the learning rate, the
# gradient epochs per rollout and the minibatch size, ASHA stopping trials behind from 40k
# steps on; the metric is the gap to the optimum on the held-out tasks of every evaluation.
# On this repository's 2-core machine about 16 trials x ~45 s / 2 (docs/scale.md).
#   visco-gym sweep --config configs/sweeps/ppo_preload.yaml
agent: ../agents/ppo_preload.yaml
overrides: {timesteps: 200000}
space:
  hyperparameters.learning_rate: {loguniform: [1.0e-4, 3.0e-3]}
  hyperparameters.n_epochs: {choice: [2, 5, 10]}
  hyperparameters.batch_size: {choice: [128, 256, 512]}
seeds: [0]
metric: gap
search: {algorithm: optuna, trials: 16, seed: 0}
scheduler: {name: asha, grace_period: 40000, reduction_factor: 2}
resources: {cpus_per_trial: 1, max_concurrent: 0}
