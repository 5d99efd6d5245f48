# Test suite: a step disturbance instead of the paper's sinusoid: 60 N on x and -40 N on y from t = 4 s
# (a payload set down on the end effector, a contact). Tests the rejection of a constant force that a
# controller without integral action holds as a steady error.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: step_disturbance
base: hardware
disturbance:
  type: step
  magnitude: [60.0, -40.0]
  time: 4.0
