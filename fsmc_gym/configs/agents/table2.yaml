# The paper's Table 2 gains, shared by the task-space controllers (not an agent itself: no `agent:` key).
# lam [1/s] (eq. 14), K [N] (eq. 19), A [N s/m] (eq. 19; two numbers = a diagonal matrix),
# gamma [m/s] (eq. 38-39; per task axis, DESIGN E3).
lam: [50.0, 100.0]
K: [100.0, 200.0]
A: [90.0, 100.0]
gamma: [0.5, 0.5]
