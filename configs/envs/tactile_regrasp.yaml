# Default configuration of the tactile_regrasp task.
# Generated from the task schema by `visco-gym config tactile_regrasp`.

# nominal material of fingertip 1's pad (preset, moduli or YAML file; a list: drawn per episode)
material: {preset: VHB 4910}
# Young's modulus of the elastic fingertips 2-3 (default E(0) of VHB 4910) [Pa]; admissible 1 .. 1e+12
others_modulus: 359344.0
# creep-modulus definition; one of exact, paper
creep: exact
# radius of curvature of the pads, R_f [m]; admissible 0.001 .. 10
fingertip_radius: 0.1
hidden:
  # hidden: the pads' moduli relative to the material's, per episode (batch, cure, temperature); number or [low, high], log-uniform; admissible 0.001 .. 1000
  stiffness_scale: [0.5, 2.0]
  # hidden: the pads' creep time scale gamma (Eq. 11), a time-temperature shift, per episode; number or [low, high], log-uniform; admissible 0.001 .. 1000
  time_scale: [0.25, 4.0]
# grasp force F of fingertips 2-3 [N]; number or [low, high], uniform; admissible 0.001 .. 10000
force: [3.0, 10.0]
object:
  # sphere radius (also the contacts' R_b) [m]; number or [low, high], uniform; admissible 0.001 .. 1
  radius: [0.03, 0.05]
  # sphere mass [kg]; number or [low, high], uniform; admissible 0.001 .. 100
  mass: [0.05, 0.3]
  # pad-object friction coefficient; number or [low, high], uniform; admissible 0.01 .. 5
  friction: [0.5, 1.0]
theta:
  # the first grasp: a grid angle in this range, uniform (wherever the object could be reached) [rad]; number or [low, high], uniform; admissible 0.01 .. 3.1
  initial: [0.6, 1.3]
  # theta reachable by a regrasp [rad]; number or [low, high], uniform; admissible 0.01 .. 3.1
  range: [0.6, 1.3]
  # number of reachable angles, evenly spaced over the range; admissible 2 .. 1000
  grid: 15
regrasp:
  # time a regrasp takes (a whole number of decisions) [s]; admissible 0 .. 100
  duration: 0.5
  # force fraction of fingertips 2-3 while they move (> 0); admissible > 0 .. 1
  hold_fraction: 0.3
insertion:
  # nominal press force P of the insertion (a press fit) [N]; number or [low, high], uniform; admissible 0.001 .. 10000
  press: [5.0, 15.0]
  # the realized press is uniform on [(1 - spread), 1] times P; admissible > 0 .. 1
  spread: 0.5
  # direction of the press on the object in the grasp plane (0: +x, toward fingertip 1) [rad]; number or [low, high], uniform; admissible -3.14159 .. 3.14159
  axis: [-3.141592653589793, 3.141592653589793]
  # transport time T to the fixture (the line's motion) [s]; number or [low, high], uniform; admissible 0 .. 1000
  transport: [0.5, 2.0]
placement:
  # fixture clearance: largest displacement in the hand, per axis [m]; admissible 1e-06 .. 1
  translation: 0.00015
  # fixture clearance: largest rotation in the hand [rad]; admissible 1e-06 .. 3
  rotation: 0.05
sensor:
  indentation:
    # standard deviation of the indentation reading [m]; admissible 0 .. 1
    noise: 1.0e-05
    # quantum of the indentation reading (0: continuous) [m]; admissible 0 .. 1
    resolution: 1.0e-06
  radius:
    # standard deviation of the contact radius reading [m]; admissible 0 .. 1
    noise: 5.0e-05
    # quantum of the contact radius reading (0: continuous) [m]; admissible 0 .. 1
    resolution: 3.0e-05
  shear:
    # standard deviation of the shear displacement reading [m]; admissible 0 .. 1
    noise: 1.0e-05
    # quantum of the shear displacement reading (0: continuous) [m]; admissible 0 .. 1
    resolution: 1.0e-06
  force:
    # standard deviation of the grasp force reading [N]; admissible 0 .. 1000
    noise: 0.05
    # quantum of the grasp force reading (0: continuous) [N]; admissible 0 .. 1000
    resolution: 0.01
  # readings kept in the observation, newest first; admissible 1 .. 64
  history: 4
action:
  # placement correction per axis (x, z): the fixture pose moved by the predicted displacement [m]; number or [low, high], uniform; admissible -1 .. 1
  correction: [-0.003, 0.003]
timing:
  # time between decisions (and readings), Δ [s]; admissible 0.001 .. 100
  control_interval: 0.25
  # the lift is forced after this preload [s]; admissible 0 .. 10000
  max_preload: 5.0
  # the insertion is forced after this hold in the air [s]; admissible 0 .. 10000
  max_hold: 2.0
  # physics time step (simulated environments) [s]; admissible 1e-05 .. 0.1
  physics_dt: 0.001
  # advance holds analytically (simulated environments)
  fast_forward: true
reward:
  # w_s, reward of a successful insertion; admissible 0 .. 1000
  success: 1.0
  # c_t, cost per second of preload, hold and transport [1/s]; admissible 0 .. 1000
  time_cost: 0.05
  # c_r, cost per regrasp; admissible 0 .. 1000
  regrasp_cost: 0.02
