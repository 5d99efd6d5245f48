# sta-smc with gains tuned on the validation split (fsmc_gym/experiments/tuning.py): Optuna TPE,
# 40 trials in study 'sta-smc'; best validation score 0.966900 (trial 32).
# Validation suite ['validation', 'randomized'], seeds [1000, 1001, 1002], horizon 3.0 s; hash 847fc4cbbb085859.
# 2026-12-14: fsmc-gym tune sta-smc --trials 40 --horizon 3 --episodes 3
# Each gain = the base file's (paper) value times a factor in [0.1, 10]: lam x1.1 (paper [50.0, 100.0]), A x6.78 (paper [90.0, 100.0]), k1 x1.14 (paper [18.0, 27.0]), k2 x2.46 (paper [40.0, 40.0]).
agent: sta-smc
extends: sta-smc
lam: [54.9395, 109.879]
A: [610.535, 678.372]
k1: [20.5859, 30.8788]
k2: [98.5341, 98.5341]
