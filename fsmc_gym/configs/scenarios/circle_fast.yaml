# Test suite: a fast circle (omega 3 rad/s, radius 0.15 m: 0.45 m/s, 1.35 m/s^2 against the paper's
# 0.2 m/s, 0.2 m/s^2; its 0.48 Hz is above every reference the training split draws, 2 rad/s at most).
# Tests tracking at higher speed and acceleration than the paper's and than training's.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: circle_fast
base: hardware
reference:
  type: circle
  center: [1.0, 0.8]
  radius: 0.15
  omega: 3.0
