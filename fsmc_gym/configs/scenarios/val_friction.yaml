# Validation's friction case (other values than the test split's friction.yaml): Coulomb 5 / 6 N m,
# viscous 3 / 0.5 N m s, on the validation hardware base.
name: val_friction
base: validation_hardware
actuators:
  lag: 0.004
  torque_resolution: 0.0916
  coulomb: [5.0, 6.0]
  viscous: [3.0, 0.5]
  friction_speed: 0.02
