# Boundary-layer SMC F = F_hat - K sat(s / phi) - A s (eq. 34), Table 3 setting 1.
agent: bl-smc
extends: table2
phi: [0.75, 0.25]
