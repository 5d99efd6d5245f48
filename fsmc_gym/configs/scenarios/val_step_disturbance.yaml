# Validation: a step disturbance (40 N on x, 30 N on y from t = 3 s); the test split's step_disturbance
# has other values. For tuning and selection only.
# On the validation split's hardware base (validation_hardware.yaml: 1.5x the test noise, a 4 ms lag).
name: val_step_disturbance
base: validation_hardware
disturbance:
  type: step
  magnitude: [40.0, 30.0]
  time: 3.0
