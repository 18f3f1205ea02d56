# Default configuration of the tactile_preload task.
# Generated from the task schema by `visco-gym config tactile_preload`.

# nominal pad material (preset, moduli or YAML file; a list: drawn per episode)
material: {preset: VHB 4910}
# creep-modulus definition; one of exact, paper
creep: exact
# radius of curvature of the pads, R_f [m]; admissible 0.001 .. 10
fingertip_radius: 0.1
hidden:
  # hidden: the pads' moduli relative to the material's, per episode (batch, cure, temperature); number or [low, high], log-uniform; admissible 0.001 .. 1000
  stiffness_scale: [0.5, 2.0]
  # hidden: the pads' creep time scale gamma (Eq. 11), a time-temperature shift, per episode; number or [low, high], log-uniform; admissible 0.001 .. 1000
  time_scale: [0.25, 4.0]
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
transport:
  # distance D carried to the fixture [m]; number or [low, high], uniform; admissible 0.001 .. 100
  distance: [0.2, 0.6]
  # direction of the placement's inertial load in the grasp plane (-pi/2: down) [rad]; number or [low, high], uniform; admissible -3.14159 .. 3.14159
  direction: [-2.356, -0.785]
  # the realized load is uniform on [(1 - spread), 1] times the planned peak; admissible 0 .. 1
  spread: 0.5
placement:
  # fixture clearance: largest displacement in the hand, per axis [m]; admissible 1e-06 .. 1
  translation: 0.0002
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
  # transport time T of the move to the fixture [s]; number or [low, high], uniform; admissible 0.001 .. 1000
  transport_time: [0.3, 3.0]
  # placement correction c: the fixture pose lowered by the predicted sag [m]; number or [low, high], uniform; admissible -1 .. 1
  correction: [0.0, 0.003]
  # contact offset X from the centre of mass [m]; number or [low, high], uniform; admissible -1 .. 1
  offset: [-0.02, 0.02]
  # grasp force F_n per finger [N]; number or [low, high], uniform; admissible 0.001 .. 10000
  force: [1.0, 15.0]
timing:
  # time between decisions (and readings), Δ [s]; admissible 0.001 .. 100
  control_interval: 0.25
  # the lift is forced after this preload [s]; admissible 0 .. 10000
  max_preload: 10.0
  # the carry is forced after this hold in the air [s]; admissible 0 .. 10000
  max_hold: 2.0
  # physics time step (simulated environments) [s]; admissible 1e-05 .. 0.1
  physics_dt: 0.001
  # advance holds analytically (simulated environments)
  fast_forward: true
reward:
  # w_s, reward of a successful placement; admissible 0 .. 1000
  success: 1.0
  # c_t, cost per second of the cycle (preload and transport) [1/s]; admissible 0 .. 1000
  time_cost: 0.05
  # c_c, cost of (F_n / F_crush - 1)^2 beyond the limit; admissible 0 .. 1e+06
  crush_cost: 20.0
