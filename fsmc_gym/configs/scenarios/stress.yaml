# Test suite: the combined stress case -- everything at once, each within what a real arm sees:
# three times the base's sensor noise, a 5 ms torque lag, 2 ms sampling, a band-limited random force
# (8 N per axis up to 5 Hz), a faster circle (omega 2 rad/s) and true arms drawn per episode (masses
# +-20 %, lengths +-10 %). Issue 16: fsmc-tuned terminated in 2 of 3 episodes with noise, lag and 2 ms
# sampling combined.
# On the test split's hardware base (hardware.yaml), its noise and lag replaced.
name: stress
base: hardware
sensors:
  q: 0.0003
  dq: 0.03
  task_space: camera
  x: 0.0003
  dx: 0.03
actuators:
  lag: 0.005
control_period: 0.002
disturbance:
  type: band_limited_noise
  std: [8.0, 8.0]
  cutoff_hz: 5.0
  n_components: 32
reference:
  type: circle
  center: [1.0, 0.8]
  radius: 0.2
  omega: 2.0
randomize:
  m1: 0.2
  m2: 0.2
  L1: 0.1
  L2: 0.1
