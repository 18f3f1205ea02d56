# Default configuration of the regrasp task.
# Generated from the task schema by `visco-gym config regrasp`.

# fingertip 1 material (preset, moduli or YAML file; a list: drawn per episode)
material: {preset: VHB 4910}
# Young's modulus of the elastic fingertips 2-3 (default E(0) of VHB 4910) [Pa]; admissible 1 .. 1e+12
others_modulus: 359344.0
# creep-modulus definition; one of exact, paper
creep: exact
# radius of curvature of the pads, R_f [m]; admissible 0.001 .. 10
fingertip_radius: 0.1
# viscosity coefficient of fingertip 1 (Eq. 11); number or [low, high], log-uniform; admissible 0.001 .. 1000
gamma: [0.25, 4.0]
# grasp force F of fingertips 2-3 [N]; number or [low, high], uniform; admissible 0.001 .. 10000
force: [3.0, 8.0]
object:
  # sphere radius (also the contacts' R_b) [m]; number or [low, high], uniform; admissible 0.001 .. 1
  radius: [0.03, 0.05]
  # sphere mass [kg]; number or [low, high], uniform; admissible 0.001 .. 100
  mass: [0.05, 0.3]
  # pad-object friction coefficient; number or [low, high], uniform; admissible 0.01 .. 5
  friction: [0.5, 1.0]
theta:
  # theta of the first grasp (snapped to the grid) [rad]; admissible 0.01 .. 3.1
  initial: 1.0471975511965976
  # theta reachable by a regrasp [rad]; number or [low, high], uniform; admissible 0.01 .. 3.1
  range: [0.6, 1.3]
  # number of reachable angles, evenly spaced over the range; admissible 2 .. 1000
  grid: 15
regrasp:
  # time a regrasp takes (a whole number of decisions) [s]; admissible 0 .. 100
  duration: 0.5
  # force fraction of fingertips 2-3 while they move (> 0); admissible > 0 .. 1
  hold_fraction: 0.3
perturbation:
  # P_max, the largest magnitude, drawn per episode [N]; number or [low, high], uniform; admissible 0 .. 10000
  max_force: [2.0, 6.0]
  # the magnitude is uniform on [(1 - spread) P_max, P_max]; admissible 0 .. 1
  spread: 0.1
  # number of equally spaced force directions; admissible 1 .. 360
  directions: 8
  # time from the lift to the perturbation (uniform on decisions) [s]; number or [low, high], uniform; admissible 0 .. 10000
  delay: [0.5, 4.0]
  # how long the force acts (simulated environments) [s]; admissible 0.001 .. 10
  duration: 0.2
tolerance:
  # largest perturbation displacement survived [m]; admissible 1e-06 .. 1
  translation: 0.0002
  # largest perturbation rotation survived [rad]; admissible 1e-06 .. 3
  rotation: 0.05
timing:
  # time between decisions, Δ [s]; admissible 0.001 .. 100
  decision_interval: 0.25
  # the lift is forced after this time [s]; admissible 0 .. 10000
  max_preload: 5.0
  # physics time step (simulated environments) [s]; admissible 1e-05 .. 0.1
  physics_dt: 0.001
  # advance holds analytically (simulated environments)
  fast_forward: true
reward:
  # w_1..w_3 of G1..G3 / reference; admissible 0 .. 1000
  metric_weights: [0.3, 0.3, 0.05]
  # w_s, reward for surviving the perturbation; admissible 0 .. 1000
  survival: 1.0
  # c_t, cost per second of preload [1/s]; admissible 0 .. 1000
  time_cost: 0.015
  # c_r, cost per regrasp; admissible 0 .. 1000
  regrasp_cost: 0.02
  reference:
    # reference grasp: force [N]; admissible 0.001 .. 10000
    force: 5.0
    # reference grasp: sphere radius [m]; admissible 0.001 .. 1
    radius: 0.04
