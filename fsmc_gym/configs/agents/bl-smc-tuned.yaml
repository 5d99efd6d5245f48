# bl-smc with gains tuned on the validation split (fsmc_gym/experiments/tuning.py): Optuna TPE,
# 40 trials in study 'bl-smc'; best validation score 0.944755 (trial 34).
# Validation suite ['validation', 'randomized'], seeds [1000, 1001, 1002], horizon 3.0 s; hash 847fc4cbbb085859.
# 2026-12-14: fsmc-gym tune bl-smc --trials 40 --horizon 3 --episodes 3
# Each gain = the base file's (paper) value times a factor in [0.1, 10]: lam x4.29 (paper [50.0, 100.0]), K x0.268 (paper [100.0, 200.0]), A x8.43 (paper [90.0, 100.0]), phi x0.187 (paper [0.75, 0.25]).
agent: bl-smc
extends: bl-smc
lam: [214.338, 428.676]
K: [26.7956, 53.5913]
A: [758.54, 842.822]
phi: [0.140539, 0.0468464]
