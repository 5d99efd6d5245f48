# Test suite: a faster, smaller circle (omega 2 rad/s, radius 0.15 m: 0.3 m/s, 0.6 m/s^2 against the
# paper's 0.2 m/s, 0.2 m/s^2). Tests tracking at higher speed and acceleration than the paper's.
name: circle_fast
reference:
  type: circle
  center: [1.0, 0.8]
  radius: 0.15
  omega: 2.0
