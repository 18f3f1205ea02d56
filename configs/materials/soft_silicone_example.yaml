# An example user-defined fingertip: Young's moduli (Pa), relaxation times (s), optional gamma.
name: soft silicone (example)
nu: 0.45
e_inf: 60.0e+3
e: [90.0e+3, 30.0e+3]
tau: [0.3, 8.0]
gamma: 1.0
