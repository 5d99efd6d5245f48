# A payload step on the hardware base (issue 16 item 2): at t = 4 s the arm picks up a 3 kg point mass
# at its tip (link 2's mass 8 -> 11 kg), which the nominal model does not know.
name: payload
base: hardware
payload:
  mass: 3.0
  time: 4.0
