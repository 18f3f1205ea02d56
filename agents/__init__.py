"""Stable-Baselines3 baselines for the visco-gym tasks: training, heuristics, evaluation.

- :mod:`agents.config`: agent configs (``configs/agents/*.yaml``), validated before training;
- :mod:`agents.train`: SB3 training into resumable run folders;
- :mod:`agents.policies`: heuristic baselines and the analytic optimum as policies;
- :mod:`agents.evaluate`: a learned policy against them on the same held-out seeded tasks;
- :mod:`agents.sweep`: hyperparameter sweeps on Ray Tune, each trial :mod:`agents.train`.

This package uses :mod:`visco_gym`, never the reverse (``visco-gym train`` and ``evaluate``
import it only when called).
"""
