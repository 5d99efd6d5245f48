# Boundary-layer SMC (eq. 34), Table 3 setting 2.
agent: bl-smc
extends: table2
phi: [0.15, 0.05]
