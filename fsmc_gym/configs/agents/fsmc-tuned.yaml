# fsmc with gains tuned on the validation split (fsmc_gym/experiments/tuning.py): Optuna TPE,
# 40 trials in study 'fsmc'; best validation score 0.946048 (trial 32).
# Validation suite ['validation', 'randomized'], seeds [1000, 1001, 1002], horizon 3.0 s; hash 847fc4cbbb085859.
# 2026-12-14: fsmc-gym tune fsmc --trials 40 --horizon 3 --episodes 3
# Each gain = the base file's (paper) value times a factor in [0.1, 10]: lam x2.98 (paper [50.0, 100.0]), K x9.49 (paper [100.0, 200.0]), A x6.65 (paper [90.0, 100.0]), gamma x2.89 (paper [0.5, 0.5]).
agent: fsmc
extends: fsmc
lam: [149.036, 298.073]
K: [948.693, 1897.39]
A: [598.102, 664.558]
gamma: [1.44435, 1.44435]
