# Test suite: a rest-to-rest quintic move of 0.57 m in 2 s (peak 0.53 m/s, 1.6 m/s^2), held 2 s,
# and back to the start in 2 s, then held. Tests transients and set-point holding, not a cycle.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: point_to_point
base: hardware
reference:
  type: quintic
  start: [1.2, 0.7]
  goal: [0.8, 1.1]
  duration: 2.0
  back: true
  hold: 2.0
