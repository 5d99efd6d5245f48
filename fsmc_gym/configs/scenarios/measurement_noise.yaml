# Test suite: the paper scenario with Gaussian noise on every channel an agent observes, so that no
# channel gives the exact state (issue 10: with exact q an agent could rebuild X = FK(q)):
# - q: 1e-4 rad per joint, a 16-bit absolute encoder (step 9.6e-5 rad) with some electrical noise;
# - dq: 1e-2 rad/s, a filtered velocity estimate (a raw 1 ms difference of such an encoder would be
#   ~0.14 rad/s; a ~10x low-pass is what a drive delivers);
# - x, dx: an independent task-space measurement (a camera / laser tracker), 0.1 mm and 1 cm/s per
#   axis (its velocity is a filtered difference too). 1e-4 rad on q alone moves FK(q) by ~0.2 mm.
name: measurement_noise
sensors:
  q: 0.0001
  dq: 0.01
  task_space: camera
  x: 0.0001
  dx: 0.01
