# Test suite (issue 24 item 1): the friction scenario's joints with a Stribeck peak: near rest each joint
# breaks away at 14 / 7 N m, 1.75 times its Coulomb level of 8 / 4 N m, falling to it over 0.05 rad/s
# (geared drives break away at 1.2-2 times their Coulomb friction). Every velocity reversal of the circle
# crosses the peak; an integral action that winds up against it and then slips is the classic limit cycle
# (hunting) of a controller on a real joint.
# On the friction scenario (hardware.yaml's sensors and drives, its Coulomb and viscous friction).
name: stiction
base: friction
actuators:
  stiction: [6.0, 3.0]
  stribeck_speed: 0.05
