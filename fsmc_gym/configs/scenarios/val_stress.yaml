# Validation: the combined stress case with other values than the test split's stress: 2x the
# validation base's noise, a 6 ms lag, 2 ms sampling, a band-limited force (6 N up to 4 Hz), a
# 1.5 rad/s circle and true arms drawn per episode (masses +-15 %, lengths +-8 %).
# On the validation split's hardware base (validation_hardware.yaml: 1.5x the test noise, a 4 ms lag).
name: val_stress
base: validation_hardware
sensors:
  q: 0.0003
  dq: 0.03
  task_space: camera
  x: 0.0003
  dx: 0.03
actuators:
  lag: 0.006
control_period: 0.002
disturbance:
  type: band_limited_noise
  std: [6.0, 6.0]
  cutoff_hz: 4.0
  n_components: 32
reference:
  type: circle
  center: [0.95, 0.85]
  radius: 0.18
  omega: 1.5
randomize:
  m1: 0.15
  m2: 0.15
  L1: 0.08
  L2: 0.08
