# Validation: a fast circle (omega 3.5 rad/s, radius 0.1 m, centre (0.9, 0.9) m); the test split's
# circle_fast has other values. For tuning and selection only.
# On the validation split's hardware base (validation_hardware.yaml: 1.5x the test noise, a 4 ms lag).
name: val_circle_fast
base: validation_hardware
reference:
  type: circle
  center: [0.9, 0.9]
  radius: 0.1
  omega: 3.5
