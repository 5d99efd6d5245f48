# Boundary-layer SMC (eq. 34), Table 3 setting 3.
agent: bl-smc
extends: table2
phi: [0.003, 0.001]
