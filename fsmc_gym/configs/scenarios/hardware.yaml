# The test split's shared base (issue 16 item 2): the paper arm on hardware-like sensors and drives.
# Every test scenario but `paper` (kept as the paper's clean case) builds on it with `base: hardware`
# and lays its own change on top:
# - sensors: noise on every channel an agent observes (the measurement_noise values of issue 10):
#   q 1e-4 rad (a 16-bit absolute encoder, step 9.6e-5 rad, with electrical noise), dq 1e-2 rad/s (a
#   filtered velocity estimate), x 0.1 mm and dx 1 cm/s per axis (a camera / laser tracker);
# - sensors.encoder_counts: 65536 counts per revolution (a 16-bit absolute encoder, step 9.6e-5 rad);
# - actuators: a 3 ms first-order torque lag (a current loop and the motor's electrical time constant)
#   and a 16-bit DAC over +-1500 N m (torque_resolution 3000 / 65536 = 0.0458 N m).
# Friction, a payload step and joint limits are test scenarios of their own (friction.yaml, payload.yaml).
name: hardware
sensors:
  q: 0.0001
  dq: 0.01
  task_space: camera
  x: 0.0001
  dx: 0.01
  encoder_counts: 65536
actuators:
  lag: 0.003
  torque_resolution: 0.0458
