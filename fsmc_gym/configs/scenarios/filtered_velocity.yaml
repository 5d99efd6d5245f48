# Test suite (issue 24 item 1): the hardware base with no velocity sensor: every velocity is estimated as
# a drive does, by the backward difference of its measured position through a first-order low-pass at
# 100 Hz (the cut-off of the low-pass in the Panda's 1 kHz control interface, libfranka's
# kDefaultCutoffFrequency): the joints' from the noisy 16-bit encoders, the end effector's from the
# camera's noisy point. Differencing 0.1 mm of noise at 1 kHz gives 14 cm/s; the filter brings it to
# 5.3 cm/s (sigma alpha sqrt(2 / (2 - alpha)) / T, alpha = 0.467) with a lag of 1.6 ms, in place of
# hardware.yaml's 1 cm/s of lag-free velocity noise. docs/board.md derives these figures.
# On the test split's hardware base (hardware.yaml: position noise, encoder counts, 3 ms torque lag).
name: filtered_velocity
base: hardware
sensors:
  dq: 0.0
  dx: 0.0
  velocity_cutoff: 100.0
