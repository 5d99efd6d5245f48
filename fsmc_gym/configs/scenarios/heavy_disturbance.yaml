# The paper scenario with a disturbance ten times the paper's (40 sin t N) and a random phase per axis.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: heavy_disturbance
base: hardware
disturbance:
  type: sinusoid
  amplitude: [40.0, 40.0]
  omega: 1.0
  random_phase: true
