# Training distribution (issue 10 item 5; seeds 0-999): what learned agents may train on, and nothing
# else. Per episode, drawn from env.np_random: the true arm (masses +-20 %, lengths +-10 %), the
# reference (a circle of random centre, radius, speed, direction and phase; a figure eight; or a
# quintic point-to-point move and back), the disturbance's phase, frequency and amplitude; noise on
# every measured channel (the measurement_noise scenario's sensors). Every draw is reachable by every
# arm (checked over the whole ranges at load). validation.yaml is the same distribution.
name: training
randomize:
  m1: 0.2
  m2: 0.2
  L1: 0.1
  L2: 0.1
reference:
  type: random
  choices:
    - type: circle
      center: [[0.8, 1.05], [0.6, 0.85]]
      radius: [0.05, 0.2]
      omega: [0.5, 2.0]
      direction: [-1, 1]
      phase: [0.0, 6.2832]
    - type: figure_eight
      center: [[0.9, 1.05], [0.7, 0.85]]
      width: [0.1, 0.2]
      height: [0.1, 0.2]
      omega: [0.5, 1.5]
      direction: [-1, 1]
    - type: quintic
      start: [[1.0, 1.25], [0.5, 0.75]]
      goal: [[0.7, 0.95], [0.9, 1.1]]
      duration: [1.0, 3.0]
      back: true
      hold: [1.0, 3.0]
disturbance:
  type: sinusoid
  amplitude: [[0.0, 8.0], [0.0, 8.0]]
  omega: [0.5, 3.0]
  random_phase: true
sensors:
  q: 0.0001
  dq: 0.01
  task_space: camera
  x: 0.0001
  dx: 0.01
