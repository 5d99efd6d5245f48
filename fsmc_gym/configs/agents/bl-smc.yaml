# Boundary-layer SMC (eq. 34); default phi is Table 3 setting 1 (`bl-smc-wide`).
# Override with agents.make("bl-smc", env, phi=(phi_x, phi_y)).
extends: bl-smc-wide
