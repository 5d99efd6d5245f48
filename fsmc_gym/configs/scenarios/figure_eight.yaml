# The paper arm tracking a figure eight (a Lissajous 1:2 curve) instead of the circle.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: figure_eight
base: hardware
reference:
  type: figure_eight
  center: [1.0, 0.8]
  width: 0.2
  height: 0.2
  omega: 1.0
initial_offset: [0.01, -0.01]
