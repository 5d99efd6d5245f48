# Test suite: a circle that reaches out towards the stretched-arm singularity: centre (1.1, 0.9) m,
# radius 0.35 m, so the hand reaches 1.77 m of the arm's 1.8 m (|sin q2| falls to about 0.33 at the far
# point; the paper circle keeps it above 0.9). The Jacobian's conditioning worsens tenfold along the
# path: tests a controller that inverts the nominal Jacobian (nominal lengths 1.1 and 0.9 m).
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: near_singularity
base: hardware
reference:
  type: circle
  center: [1.1, 0.9]
  radius: 0.35
  omega: 1.0
