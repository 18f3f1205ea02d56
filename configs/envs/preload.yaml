# Default configuration of the preload task.
# Generated from the task schema by `visco-gym config preload`.

# fingertip material (preset, moduli or YAML file; a list: drawn per episode)
material: {preset: VHB 4910}
# creep-modulus definition; one of exact, paper
creep: exact
# radius of curvature of the pads, R_f [m]; admissible 0.001 .. 10
fingertip_radius: 0.1
# viscosity coefficient of the pads per episode (Eq. 11); number or [low, high], log-uniform; admissible 0.001 .. 1000
gamma: [0.25, 4.0]
# hold after the lift, before the perturbation [s]; number or [low, high], uniform; admissible 0 .. 10000
hold_time: [0.5, 3.0]
object:
  # half the object's width between the pads [m]; number or [low, high], uniform; admissible 0.001 .. 1
  half_width: [0.02, 0.04]
  # object mass [kg]; number or [low, high], uniform; admissible 0.001 .. 100
  mass: [0.1, 0.5]
  # pad-object friction coefficient; number or [low, high], uniform; admissible 0.01 .. 5
  friction: [0.5, 1.0]
  # side curvature 1/R_b (> 0 convex, 0 flat, < 0 concave) [1/m]; number or [low, high], uniform; admissible -9 .. 1000
  curvature: [0.0, 10.0]
  # grasp force beyond which the object is damaged [N]; number or [low, high], uniform; admissible 0.01 .. 10000
  crush_force: [6.0, 15.0]
perturbation:
  # P_max, the largest magnitude, drawn per episode [N]; number or [low, high], uniform; admissible 0 .. 10000
  max_force: [1.0, 5.0]
  # the magnitude is uniform on [(1 - spread) P_max, P_max]; admissible 0 .. 1
  spread: 1.0
  # number of equally spaced force directions; admissible 1 .. 360
  directions: 8
  # how long the force acts (simulated environments) [s]; admissible 0.001 .. 10
  duration: 0.2
tolerance:
  # largest perturbation displacement survived [m]; admissible 1e-06 .. 1
  translation: 0.0002
  # largest perturbation rotation survived [rad]; admissible 1e-06 .. 3
  rotation: 0.05
action:
  # preload duration t_p [s]; number or [low, high], uniform; admissible 0 .. 10000
  preload: [0.0, 10.0]
  # contact offset X from the centre of mass [m]; number or [low, high], uniform; admissible -1 .. 1
  offset: [-0.02, 0.02]
  # grasp force F_n per finger [N]; number or [low, high], uniform; admissible 0.001 .. 10000
  force: [1.0, 15.0]
reward:
  # w_1..w_3 of G1..G3 / reference; admissible 0 .. 1000
  metric_weights: [0.3, 0.3, 0.05]
  # w_s, reward for surviving the perturbation; admissible 0 .. 1000
  survival: 1.0
  # c_t, cost per second of preload [1/s]; admissible 0 .. 1000
  time_cost: 0.015
  # c_c, cost of (F_n / F_crush - 1)^2 beyond the limit; admissible 0 .. 1e+06
  crush_cost: 2.0
  reference:
    # reference grasp: force [N]; admissible 0.001 .. 10000
    force: 5.0
    # reference grasp: offset [m]; admissible -1 .. 1
    offset: 0.01
    # reference grasp: half width [m]; admissible 0.001 .. 1
    half_width: 0.03
timing:
  # physics time step (simulated environments) [s]; admissible 1e-05 .. 0.1
  physics_dt: 0.001
  # advance holds analytically (simulated environments)
  fast_forward: true
