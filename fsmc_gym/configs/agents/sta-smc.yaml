# Super-twisting sliding-mode control (Levant 1993), "paper-style hand gains": agents/super_twisting.py.
#   F = F_hat - A s - k1 |s|^(1/2) sgn(s) + v,   v' = -k2 sgn(s)   per task axis, s = e' + lam e.
# lam [1/s] and A [N s/m] are Table 2's (from table2; its K and gamma are not used by this kind).
#
# k1 [N/(m/s)^(1/2)], k2 [N/s] from the perturbation-rate argument of Moreno & Osorio (2012):
# - The perturbation the switching term must cancel is Delta = (F_hat - Mx x_r'' - Hx) + T_d (model
#   mismatch of Table 1 plus the disturbance 4 sin t), per axis in N. Its rate: |T_d'| <= 4 N/s, and
#   along the paper circle under ctc (w = 0) the whole Delta = Mx_hat s' + A s measured after the first
#   0.2 s has |Delta'| <= (4.8, 3.9) N/s. We take L_F = 10 N/s per axis (about 2x margin).
# - The axis plant is s_i' ~ (w_i + Delta_i) / m_i with the nominal task-space mass m_i: the diagonal of
#   Mx_hat along the circle is at most (8.2, 17.9) kg. In unit-gain form (k_hat = k / m, L_hat = L_F / m)
#   Moreno-Osorio's sufficient condition k_hat2 > 3 L_hat + 2 L_hat^2 / k_hat1^2 reads
#   k2 > 3 L_F + 2 m L_F^2 / k1^2.
# - k1 = 2 (m L_F)^(1/2) = (18.1, 26.8) -> (18, 27); then the condition asks k2 > (35.1, 34.9) N/s and
#   we take k2 = 40 N/s on both axes (14 % margin). (Levant's classical k1 = 1.5 L^(1/2), k2 = 1.1 L
#   would give k2 = 11 N/s, which the quadratic Lyapunov function does not certify.)
# The integral v is integrated with the scenario's control_period (override: control_period=...).
agent: sta-smc
extends: table2
k1: [18.0, 27.0]
k2: [40.0, 40.0]
