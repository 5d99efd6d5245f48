"""The analytic backend: the exact joint-space dynamics (paper eq. 1-4) integrated by RK4."""

from __future__ import annotations

from fsmc_gym.backends.base import DisturbanceFn, JointState
from fsmc_gym.model import ArmParams, joint_acceleration_scalar


class AnalyticBackend:
    """Classic fourth-order Runge-Kutta on ``M q'' + V q' + G + J^T T_dx = u``.

    The torque is held over the control period (zero-order hold); the disturbance is evaluated
    at each Runge-Kutta stage's time and configuration. One step per 1 ms period is accurate to
    about 1e-13 rad in the paper scenario (DESIGN section 2), so ``substeps`` defaults to 1.
    """

    name = "analytic"

    def __init__(self, substeps: int = 1) -> None:
        if int(substeps) != substeps or substeps < 1:
            raise ValueError(f"analytic backend: substeps must be a positive integer, got {substeps!r}")
        self.substeps = int(substeps)
        self._pf: tuple = ()
        self._state: JointState = (0.0, 0.0, 0.0, 0.0)

    def reset(self, params: ArmParams, state: JointState) -> None:
        self._pf = params.floats()
        self._state = tuple(float(v) for v in state)

    @property
    def state(self) -> JointState:
        return self._state

    def advance(self, torque: tuple, t: float, dt: float, disturbance: DisturbanceFn) -> JointState:
        pf, acc = self._pf, joint_acceleration_scalar
        u1, u2 = float(torque[0]), float(torque[1])
        q1, q2, w1, w2 = self._state
        h = dt / self.substeps
        for k in range(self.substeps):
            t0 = t + k * h
            f0 = disturbance(t0)
            fm = disturbance(t0 + 0.5 * h)
            f1 = disturbance(t0 + h)
            a1, b1 = acc(pf, q1, q2, w1, w2, u1, u2, f0[0], f0[1])
            qa1, qa2, wa1, wa2 = q1 + 0.5 * h * w1, q2 + 0.5 * h * w2, w1 + 0.5 * h * a1, w2 + 0.5 * h * b1
            a2, b2 = acc(pf, qa1, qa2, wa1, wa2, u1, u2, fm[0], fm[1])
            qb1, qb2, wb1, wb2 = q1 + 0.5 * h * wa1, q2 + 0.5 * h * wa2, w1 + 0.5 * h * a2, w2 + 0.5 * h * b2
            a3, b3 = acc(pf, qb1, qb2, wb1, wb2, u1, u2, fm[0], fm[1])
            qc1, qc2, wc1, wc2 = q1 + h * wb1, q2 + h * wb2, w1 + h * a3, w2 + h * b3
            a4, b4 = acc(pf, qc1, qc2, wc1, wc2, u1, u2, f1[0], f1[1])
            s = h / 6.0
            q1 += s * (w1 + 2.0 * wa1 + 2.0 * wb1 + wc1)
            q2 += s * (w2 + 2.0 * wa2 + 2.0 * wb2 + wc2)
            w1 += s * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            w2 += s * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
        self._state = (q1, q2, w1, w2)
        return self._state
