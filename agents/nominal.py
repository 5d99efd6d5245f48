"""The nominal-model feed-forward of the task-space controllers, in closed form (paper eq. 5-12, 20).

:func:`feedforward` computes ``F_hat = Mx_hat(q) x_r'' + Hx_hat(q, q')`` (paper eq. 20, with the
nominal parameters and no disturbance) and the nominal Jacobian ``J_hat(q)`` (eq. 5) that maps the
task force to joint torques, ``u = J_hat^T F`` (eq. 9). It never forms ``Mx_hat`` itself::

    F_hat = J^-T [ M J^-1 (x_r'' - J' q') + V q' + G ]
          = J^-T M J^-1 x_r'' + J^-T (V q' + G) - Mx J' q'  =  Mx x_r'' + Hx     (eq. 11-12)

with the closed-form inverse of the 2x2 Jacobian (``det J = L1 L2 sin q2``).

The body is plain arithmetic (``+ - * /``) on its arguments, so the same code runs on Python
floats (one observation: no numpy at all) and on numpy arrays (a batch, elementwise); only the
trigonometric functions are supplied by the caller (``math`` or ``numpy``). It is tested equal to
:func:`fsmc_gym.model.task_mass_matrix` and :func:`fsmc_gym.model.task_bias`.
"""

from __future__ import annotations

__all__ = ["feedforward"]


def feedforward(pf: tuple, c1, s1, c12, s12, dq1, dq2, xr1, xr2):
    """``(F_hat_x, F_hat_y, J11, J12, J21, J22)`` of the arm ``pf = ArmParams.floats()``.

    Arguments are ``cos q1, sin q1, cos(q1 + q2), sin(q1 + q2)``, the joint velocities and the
    reference acceleration ``x_r''`` (paper eq. 17, E2), each a float or an array (all of one kind).
    """
    L1, L2, m1, m2, g, I1, I2, r1, r2 = pf
    s2 = s12 * c1 - c12 * s1  # sin q2, cos q2 from the angle-difference identities
    c2 = c12 * c1 + s12 * s1
    # nominal Jacobian J (eq. 5) and det J = L1 L2 sin q2
    j11 = -L1 * s1 - L2 * s12
    j12 = -L2 * s12
    j21 = L1 * c1 + L2 * c12
    j22 = L2 * c12
    det = L1 * L2 * s2
    # b = x_r'' - J' q' (eq. 6), then the joint acceleration qdd_r = J^-1 b
    w1 = dq1 * dq1
    w12 = (dq1 + dq2) * (dq1 + dq2)
    b1 = xr1 + L1 * c1 * w1 + L2 * c12 * w12
    b2 = xr2 + L1 * s1 * w1 + L2 * s12 * w12
    a1 = (j22 * b1 - j12 * b2) / det
    a2 = (j11 * b2 - j21 * b1) / det
    # computed torque tau = M qdd_r + V q' + G (eq. 1)
    k = m2 * L1 * r2
    m22 = m2 * r2 * r2 + I2
    m12 = m22 + k * c2
    m11 = m1 * r1 * r1 + I1 + m2 * L1 * L1 + m22 + 2.0 * k * c2
    h = k * s2
    g2 = m2 * g * r2 * c12
    t1 = m11 * a1 + m12 * a2 - h * (2.0 * dq1 * dq2 + dq2 * dq2) + (m1 * r1 + m2 * L1) * g * c1 + g2
    t2 = m12 * a1 + m22 * a2 + h * dq1 * dq1 + g2
    # F_hat = J^-T tau
    return (j22 * t1 - j21 * t2) / det, (j11 * t2 - j12 * t1) / det, j11, j12, j21, j22
