"""Training-time wrappers: :class:`ExpectedSurvival` lives in :mod:`visco_gym.wrappers`.

The tasks' records name their training rewards (``TaskSpec.training_rewards``); this module
keeps the name agents used before 0.2.
"""

from visco_gym.wrappers import ExpectedSurvival

__all__ = ["ExpectedSurvival"]
