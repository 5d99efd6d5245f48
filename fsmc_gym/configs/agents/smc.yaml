# Classic sliding-mode control F = F_hat - K sgn(s) - A s (eq. 19; sgn(0) = 0, DESIGN E7).
agent: smc
extends: table2
