# The paper scenario with a disturbance ten times the paper's (40 sin t N) and a random phase per axis.
name: heavy_disturbance
disturbance:
  type: sinusoid
  amplitude: [40.0, 40.0]
  omega: 1.0
  random_phase: true
