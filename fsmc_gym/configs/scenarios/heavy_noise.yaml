# Test suite: the hardware base with three times its sensor noise on every channel (issue 16; the
# sensors-only measurement_noise scenario of issue 10 stays shipped, out of the splits):
# - q: 3e-4 rad per joint (a 14-bit encoder's step, 3.8e-4 rad, or a noisy 16-bit one);
# - dq: 3e-2 rad/s, a lightly filtered velocity estimate;
# - x, dx: a task-space measurement of 0.3 mm and 3 cm/s per axis; 3e-4 rad on q alone moves FK(q) by ~0.6 mm.
# On the test split's hardware base (hardware.yaml: its 3 ms torque lag).
name: heavy_noise
base: hardware
sensors:
  q: 0.0003
  dq: 0.03
  task_space: camera
  x: 0.0003
  dx: 0.03
