# Validation: 2 ms sampling (500 Hz) on the validation hardware base. For tuning and selection only.
# On the validation split's hardware base (validation_hardware.yaml: 1.5x the test noise, a 4 ms lag).
name: val_control_period_2ms
base: validation_hardware
control_period: 0.002
