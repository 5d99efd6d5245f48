# Test suite: a circle elsewhere in the workspace (centre (0.7, 1.0) m, radius 0.1 m), so other joint
# angles and another inertia. Tests an agent that fitted the paper circle's place and size.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: circle_offset
base: hardware
reference:
  type: circle
  center: [0.7, 1.0]
  radius: 0.1
  omega: 1.0
