# The paper scenario with the true arm drawn per episode from env.np_random:
# masses +-20 %, lengths +-10 % around Table 1's actual values.
name: randomized
randomize:
  m1: 0.2
  m2: 0.2
  L1: 0.1
  L2: 0.1
