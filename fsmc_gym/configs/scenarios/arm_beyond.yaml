# Test suite: true arms drawn per episode beyond the training range (masses +-35 %, lengths +-15 %
# around Table 1's actual values; training draws +-20 %, +-10 %). Tests robustness to model error
# larger than any arm seen in training (the nominal arm, what controllers know, stays Table 1's).
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: arm_beyond
base: hardware
randomize:
  m1: 0.35
  m2: 0.35
  L1: 0.15
  L2: 0.15
