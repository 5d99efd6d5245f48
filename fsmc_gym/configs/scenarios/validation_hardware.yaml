# The validation split's shared base (issue 16 item 2): the same kinds of hardware effects as the test
# split's base (hardware.yaml) with other values, so that tuning and model selection see noise and lag
# without seeing the test values: noise 1.5x the test base's on every channel, a 4 ms torque lag.
name: validation_hardware
sensors:
  q: 0.00015
  dq: 0.015
  task_space: camera
  x: 0.00015
  dx: 0.015
  encoder_counts: 32768
actuators:
  lag: 0.004
  torque_resolution: 0.0916
