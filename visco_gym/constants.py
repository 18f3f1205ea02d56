"""Physical constants shared by the tasks and the simulation backends."""

GRAVITY = 9.81  # m/s^2, standard gravity: the weight every task and backend applies
