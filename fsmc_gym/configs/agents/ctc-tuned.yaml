# ctc with gains tuned on the validation split (fsmc_gym/experiments/tuning.py): Optuna TPE,
# 40 trials in study 'ctc'; best validation score 0.942743 (trial 35).
# Validation suite ['validation', 'randomized'], seeds [1000, 1001, 1002], horizon 3.0 s; hash 847fc4cbbb085859.
# 2026-12-14: fsmc-gym tune ctc --trials 40 --horizon 3 --episodes 3
# Each gain = the base file's (paper) value times a factor in [0.1, 10]: lam x4.02 (paper [50.0, 100.0]), A x9.65 (paper [90.0, 100.0]).
agent: ctc
extends: ctc
lam: [200.802, 401.604]
A: [868.2, 964.667]
