# Validation: a circle reaching towards the stretched-arm singularity (centre (1.0, 1.0) m, radius
# 0.33 m: 1.74 m of the 1.8 m reach); the test split's near_singularity has other values.
# On the validation split's hardware base (validation_hardware.yaml: 1.5x the test noise, a 4 ms lag).
name: val_near_singularity
base: validation_hardware
reference:
  type: circle
  center: [1.0, 1.0]
  radius: 0.33
  omega: -1.0
