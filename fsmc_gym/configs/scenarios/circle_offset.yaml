# Test suite: a circle elsewhere in the workspace (centre (0.7, 1.0) m, radius 0.1 m), so other joint
# angles and another inertia. Tests an agent that fitted the paper circle's place and size.
name: circle_offset
reference:
  type: circle
  center: [0.7, 1.0]
  radius: 0.1
  omega: 1.0
