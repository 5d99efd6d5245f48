# The paper scenario (docs/design.md section 3): the default of TaskSpaceTwoLink-v0.
# Units: m, kg, s, rad, N, N m.
name: paper
true_arm:            # Table 1, actual values; point masses at the distal ends
  L1: 1.0
  m1: 10.0
  L2: 0.8
  m2: 8.0
  g: 9.8
  I1: 0.002          # each mass a disc of 2 cm radius (0.5 m r^2): pymunk needs a positive moment,
  I2: 0.0016         # and both backends simulate the same arm; 2e-4 of m L^2
nominal_arm:         # Table 1, estimates: what controllers know (point masses, no inertia)
  L1: 1.1
  m1: 9.5
  L2: 0.9
  m2: 7.5
  g: 9.8
  I1: 0.0
  I2: 0.0
randomize: {}
reference:           # not given by the paper (E8): a circle at 1 rad/s
  type: circle
  center: [1.0, 0.8]
  radius: 0.2
  omega: 1.0
disturbance:         # Table 1, T_dx = T_dy = 4 sin t, a task-space force (E6)
  type: sinusoid
  amplitude: [4.0, 4.0]
  omega: 1.0
initial_offset: [0.01, -0.01]
elbow_up: true
control_period: 0.001
horizon: 10.0
substeps: null       # backend default: 1 RK4 step per period (analytic)
torque_limit: [1500.0, 1500.0]
force_bound: [3000.0, 3000.0]
sensors:             # exact measurement of every channel (measurement_noise.yaml: a noisy one)
  q: 0.0             # rad, std per joint angle (encoder)
  dq: 0.0            # rad/s, std per joint velocity estimate
  task_space: camera # X, X' measured on their own (camera), or from_joints: FK(q_m), J(q_m) dq_m
  x: 0.0             # m, std per axis (camera)
  dx: 0.0            # m/s, std per axis (camera)
  delay: 0           # control periods between a measurement and its observation
actuators:           # ideal drives (actuator_lag.yaml: a lagged, rate-limited one)
  lag: 0.0           # s, first-order torque lag time constant (0: none)
  rate_limit: null   # N m/s per joint (null: none)
reward:
  tracking_weight: 1.0
  chattering_weight: 0.1
  error_scale: 0.001        # 1 mm, calibrated on the board agents (fsmc_gym/experiments/leaderboard/score.py)
  torque_rate_scale: 300.0  # N m per step, calibrated likewise
  termination_penalty: 10.0
termination:
  min_abs_sin_q2: 0.05
  max_error: 0.25
settle_time: 1.0
