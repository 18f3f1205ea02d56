"""Stable-Baselines3 baselines for the visco-gym tasks (training, heuristics, evaluation).

This package uses :mod:`visco_gym`, never the reverse. Its contents arrive with the
environments; see the README for the state of the project.
"""
