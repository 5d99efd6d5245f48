# Test suite: a band-limited random force instead of the paper's sinusoid: 10 N standard deviation per
# axis, flat up to 5 Hz (31 rad/s; every disturbance of the issue 10 suite was a sinusoid at 2.5 rad/s
# or slower), a new draw per episode. Tests the rejection of a broadband disturbance.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: band_disturbance
base: hardware
disturbance:
  type: band_limited_noise
  std: [10.0, 10.0]
  cutoff_hz: 5.0
  n_components: 32
