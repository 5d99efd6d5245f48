# Validation: a band-limited random force (6 N per axis up to 4 Hz); the test split's band_disturbance
# has other values. For tuning and selection only.
# On the validation split's hardware base (validation_hardware.yaml: 1.5x the test noise, a 4 ms lag).
name: val_band_disturbance
base: validation_hardware
disturbance:
  type: band_limited_noise
  std: [6.0, 6.0]
  cutoff_hz: 4.0
  n_components: 32
