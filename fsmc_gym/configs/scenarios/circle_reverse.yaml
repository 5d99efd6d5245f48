# Test suite: the paper circle run backwards (omega -1 rad/s, clockwise). Tests whether an agent
# learned the reference's direction (or used its phase as a clock) rather than the tracking law.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: circle_reverse
base: hardware
reference:
  type: circle
  center: [1.0, 0.8]
  radius: 0.2
  omega: -1.0
