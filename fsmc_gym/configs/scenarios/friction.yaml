# Joint friction on the hardware base (issue 16 item 2): smooth Coulomb plus viscous friction in both
# joints, which the nominal model the controllers use does not know: Coulomb 8 / 4 N m (within
# 0.01 rad/s of rest it acts viscously: no stick-slip), viscous 2 / 1 N m s.
name: friction
base: hardware
actuators:
  lag: 0.003
  torque_resolution: 0.0458
  coulomb: [8.0, 4.0]
  viscous: [2.0, 1.0]
  friction_speed: 0.01
