# Test suite: the paper circle under a disturbance of another frequency and amplitude (8 sin 2.5 t N,
# twice the paper's amplitude) with a random phase per axis per episode. Tests robustness to a shift
# of the disturbance away from the paper's 4 sin t, which an agent may have learned as a function of t.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: disturbance_shift
base: hardware
disturbance:
  type: sinusoid
  amplitude: [8.0, 8.0]
  omega: 2.5
  random_phase: true
