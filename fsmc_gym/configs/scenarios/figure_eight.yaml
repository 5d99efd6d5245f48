# The paper arm tracking a figure eight (a Lissajous 1:2 curve) instead of the circle.
name: figure_eight
reference:
  type: figure_eight
  center: [1.0, 0.8]
  width: 0.2
  height: 0.2
  omega: 1.0
initial_offset: [0.01, -0.01]
