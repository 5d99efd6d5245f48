# The paper scenario with Gaussian measurement noise on the task-space feedback X (0.1 mm) and X' (1 mm/s).
name: measurement_noise
observation_noise:
  x: 0.0001
  dx: 0.001
