"""The two-link planar arm's mathematics: the one source of truth.

Joint space (paper eq. 1-3), ``q1`` measured from the base x axis, ``q2`` relative to link 1,
gravity along -y::

    M(q) q'' + V(q, q') q' + G(q) + T_d = u

Task space (paper eq. 5-13, base frame; DESIGN.md section 1, erratum E1)::

    X = FK(q),  X' = J q',  X'' = J q'' + J' q'
    Mx = J^-T M J^-1,  Hx = J^-T (V q' + G + T_d) - Mx J' q',  Mx X'' + Hx = F,  u = J^T F

Each link is a body of mass ``m_i`` whose centre of mass lies ``lc_i`` from its proximal joint
(default ``lc_i = L_i``: the paper's point mass at the distal end) with moment of inertia ``I_i``
about that centre of mass (default 0: the paper's point mass).

Every function is pure and batched over leading axes: ``q`` and ``dq`` have shape ``(..., 2)``;
parameters are scalars or arrays that broadcast against ``q[..., 0]`` (so a batch of randomized
arms is a :class:`ArmParams` whose fields are arrays of shape ``(N,)``). Matrices come back with
shape ``(..., 2, 2)``. :func:`joint_acceleration_scalar` is the plain-float fast path for one arm,
tested equal to the batched :func:`joint_acceleration`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

__all__ = [
    "ArmParams",
    "mass_matrix",
    "coriolis_matrix",
    "velocity_terms",
    "gravity_terms",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot_qdot",
    "task_mass_matrix",
    "task_bias",
    "joint_acceleration",
    "joint_acceleration_scalar",
    "dynamics_constants",
    "total_energy",
    "kinematics_scalar",
]


@dataclass(frozen=True)
class ArmParams:
    """Physical parameters of the two-link arm (SI units).

    Attributes:
        L1, L2: link lengths [m].
        m1, m2: link masses [kg].
        g: gravitational acceleration along -y [m/s^2].
        I1, I2: moments of inertia of the links about their centres of mass [kg m^2].
        lc1, lc2: distances from the proximal joint to the link's centre of mass [m];
            ``None`` means the distal end (the paper's point mass, ``lc_i = L_i``).
    """

    L1: Any = 1.0
    L2: Any = 0.8
    m1: Any = 10.0
    m2: Any = 8.0
    g: Any = 9.8
    I1: Any = 0.0
    I2: Any = 0.0
    lc1: Any = None
    lc2: Any = None

    def __post_init__(self) -> None:
        for name in ("L1", "L2", "m1", "m2"):
            value = np.asarray(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(value)) or np.any(value <= 0):
                raise ValueError(f"ArmParams.{name} must be finite and positive, got {value!r}")
        for name in ("I1", "I2", "g"):
            value = np.asarray(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(value)) or np.any(value < 0):
                raise ValueError(f"ArmParams.{name} must be finite and >= 0, got {value!r}")
        for name, length in (("lc1", "L1"), ("lc2", "L2")):
            value = getattr(self, name)
            if value is None:
                continue
            value = np.asarray(value, dtype=float)
            if not np.all(np.isfinite(value)) or np.any(value <= 0):
                raise ValueError(f"ArmParams.{name} must be finite and positive, got {value!r}")

    @property
    def r1(self):
        """Centre-of-mass distance of link 1 [m] (``lc1`` or ``L1``)."""
        return self.L1 if self.lc1 is None else self.lc1

    @property
    def r2(self):
        """Centre-of-mass distance of link 2 [m] (``lc2`` or ``L2``)."""
        return self.L2 if self.lc2 is None else self.lc2

    def replace(self, **changes) -> "ArmParams":
        return replace(self, **changes)

    def floats(self) -> tuple[float, ...]:
        """``(L1, L2, m1, m2, g, I1, I2, r1, r2)`` as plain floats, for the scalar fast path."""
        return tuple(float(v) for v in (self.L1, self.L2, self.m1, self.m2, self.g,
                                        self.I1, self.I2, self.r1, self.r2))


def _split(q: np.ndarray):
    q = np.asarray(q, dtype=float)
    return q[..., 0], q[..., 1]


def _stack2x2(a11, a12, a21, a22) -> np.ndarray:
    a11, a12, a21, a22 = np.broadcast_arrays(a11, a12, a21, a22)
    return np.stack([np.stack([a11, a12], -1), np.stack([a21, a22], -1)], -2)


def mass_matrix(p: ArmParams, q) -> np.ndarray:
    """Joint-space inertia matrix ``M(q)`` (paper eq. 1; DESIGN section 1), shape ``(..., 2, 2)``."""
    _, q2 = _split(q)
    c2 = np.cos(q2)
    m22 = p.m2 * p.r2**2 + p.I2
    m12 = m22 + p.m2 * p.L1 * p.r2 * c2
    m11 = p.m1 * p.r1**2 + p.I1 + p.m2 * p.L1**2 + m22 + 2.0 * p.m2 * p.L1 * p.r2 * c2
    return _stack2x2(m11, m12, m12, m22)


def coriolis_matrix(p: ArmParams, q, dq) -> np.ndarray:
    """Christoffel-form Coriolis matrix ``C(q, q')`` with ``C q' = V q'`` and ``M' - 2C`` skew."""
    _, q2 = _split(q)
    dq1, dq2 = _split(dq)
    h = p.m2 * p.L1 * p.r2 * np.sin(q2)
    return _stack2x2(-h * dq2, -h * (dq1 + dq2), h * dq1, np.zeros_like(h * dq1))


def velocity_terms(p: ArmParams, q, dq) -> np.ndarray:
    """Centrifugal and Coriolis torques ``V(q, q') q'`` (paper eq. 1), shape ``(..., 2)``."""
    _, q2 = _split(q)
    dq1, dq2 = _split(dq)
    h = p.m2 * p.L1 * p.r2 * np.sin(q2)
    return np.stack(np.broadcast_arrays(-h * (2.0 * dq1 * dq2 + dq2**2), h * dq1**2), -1)


def gravity_terms(p: ArmParams, q) -> np.ndarray:
    """Gravity torques ``G(q)`` (paper eq. 1), shape ``(..., 2)``."""
    q1, q2 = _split(q)
    c1, c12 = np.cos(q1), np.cos(q1 + q2)
    g2 = p.m2 * p.g * p.r2 * c12
    g1 = (p.m1 * p.r1 + p.m2 * p.L1) * p.g * c1 + g2
    return np.stack(np.broadcast_arrays(g1, g2), -1)


def forward_kinematics(p: ArmParams, q) -> np.ndarray:
    """End-effector position ``X = FK(q)`` in the base frame [m], shape ``(..., 2)``."""
    q1, q2 = _split(q)
    x = p.L1 * np.cos(q1) + p.L2 * np.cos(q1 + q2)
    y = p.L1 * np.sin(q1) + p.L2 * np.sin(q1 + q2)
    return np.stack(np.broadcast_arrays(x, y), -1)


def inverse_kinematics(p: ArmParams, x, elbow_up: bool = True) -> np.ndarray:
    """Joint angles that put the end effector at ``x``.

    ``elbow_up=True`` takes ``q2`` in ``(0, pi)`` (the paper scenario's elbow), ``False`` takes
    ``q2`` in ``(-pi, 0)``. Raises ``ValueError`` when ``x`` lies outside the annulus the arm reaches.
    """
    x = np.asarray(x, dtype=float)
    px, py = x[..., 0], x[..., 1]
    c2 = (px**2 + py**2 - p.L1**2 - p.L2**2) / (2.0 * p.L1 * p.L2)
    if np.any(np.abs(c2) > 1.0):
        raise ValueError(f"inverse_kinematics: target {x.tolist()} is outside the reachable annulus")
    s2 = np.sqrt(1.0 - c2**2) * (1.0 if elbow_up else -1.0)
    q2 = np.arctan2(s2, c2)
    q1 = np.arctan2(py, px) - np.arctan2(p.L2 * s2, p.L1 + p.L2 * c2)
    return np.stack(np.broadcast_arrays(q1, q2), -1)


def jacobian(p: ArmParams, q) -> np.ndarray:
    """Base-frame Jacobian ``J(q) = dX/dq`` (paper eq. 5), shape ``(..., 2, 2)``."""
    q1, q2 = _split(q)
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    return _stack2x2(-p.L1 * s1 - p.L2 * s12, -p.L2 * s12, p.L1 * c1 + p.L2 * c12, p.L2 * c12)


def jacobian_dot_qdot(p: ArmParams, q, dq) -> np.ndarray:
    """``J'(q, q') q'``, the velocity-product part of ``X''`` (paper eq. 6), shape ``(..., 2)``."""
    q1, q2 = _split(q)
    dq1, dq2 = _split(dq)
    w12 = dq1 + dq2
    x = -p.L1 * np.cos(q1) * dq1**2 - p.L2 * np.cos(q1 + q2) * w12**2
    y = -p.L1 * np.sin(q1) * dq1**2 - p.L2 * np.sin(q1 + q2) * w12**2
    return np.stack(np.broadcast_arrays(x, y), -1)


def _matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...ij,...j->...i", a, v)


def task_mass_matrix(p: ArmParams, q) -> np.ndarray:
    """Cartesian mass matrix ``Mx = J^-T M J^-1`` (paper eq. 11), shape ``(..., 2, 2)``."""
    j_inv = np.linalg.inv(jacobian(p, q))
    return np.swapaxes(j_inv, -1, -2) @ mass_matrix(p, q) @ j_inv


def task_bias(p: ArmParams, q, dq, disturbance=None) -> np.ndarray:
    """Task-space bias ``Hx = J^-T (V q' + G) - Mx J' q' + T_dx`` (paper eq. 11-12; E6).

    ``disturbance`` is the task-space force ``T_dx`` [N] (DESIGN erratum E6), default none.
    """
    j = jacobian(p, q)
    j_inv_t = np.swapaxes(np.linalg.inv(j), -1, -2)
    hx = _matvec(j_inv_t, velocity_terms(p, q, dq) + gravity_terms(p, q))
    hx = hx - _matvec(task_mass_matrix(p, q), jacobian_dot_qdot(p, q, dq))
    if disturbance is not None:
        hx = hx + np.asarray(disturbance, dtype=float)
    return hx


def joint_acceleration(p: ArmParams, q, dq, u, disturbance=None) -> np.ndarray:
    """``q'' = M^-1 (u - V q' - G - J^T T_dx)`` (paper eq. 4, E6), batched, shape ``(..., 2)``."""
    rhs = np.asarray(u, dtype=float) - velocity_terms(p, q, dq) - gravity_terms(p, q)
    if disturbance is not None:
        rhs = rhs - _matvec(np.swapaxes(jacobian(p, q), -1, -2), np.asarray(disturbance, dtype=float))
    return np.linalg.solve(mass_matrix(p, q), rhs[..., None])[..., 0]


def dynamics_constants(pf: tuple) -> tuple:
    """The parameter-only products of ``M``, ``V q'``, ``G`` and ``J``, from ``pf = ArmParams.floats()``
    (floats, or arrays for a batch of arms): what :func:`joint_acceleration_scalar` takes, computed
    once per arm instead of at every evaluation.

    ``(L1, L2, a, m22, m11_0, g1, g2)`` with ``a = m2 L1 r2``, ``m22 = m2 r2^2 + I2``,
    ``m11_0 = m1 r1^2 + I1 + m2 L1^2 + m22``, ``g1 = (m1 r1 + m2 L1) g``, ``g2 = m2 g r2``.
    """
    L1, L2, m1, m2, g, I1, I2, r1, r2 = pf
    m22 = m2 * r2 * r2 + I2
    return (L1, L2, m2 * L1 * r2, m22, m1 * r1 * r1 + I1 + m2 * L1 * L1 + m22, (m1 * r1 + m2 * L1) * g,
            m2 * g * r2)


def joint_acceleration_scalar(dc: tuple, q1: float, q2: float, dq1: float, dq2: float,
                              u1: float, u2: float, fx: float = 0.0, fy: float = 0.0,
                              cos=math.cos, sin=math.sin):
    """Plain-float ``q''`` for one arm, ``dc = dynamics_constants(ArmParams.floats())``; equal to
    :func:`joint_acceleration`.

    ``(fx, fy)`` is the task-space disturbance ``T_dx`` [N], mapped by the true ``J^T`` (E6).
    With ``cos=np.cos, sin=np.sin`` the same expressions run elementwise on arrays of shape ``(N,)``
    (``dc`` entries floats or arrays): the vector env's batched path, bitwise equal per element.
    """
    L1, L2, a, m22, m11_0, g1, g2c = dc
    c1, s1 = cos(q1), sin(q1)
    c2, s2 = cos(q2), sin(q2)
    c12, s12 = c1 * c2 - s1 * s2, s1 * c2 + c1 * s2  # angle sums: 4 cos/sin calls, not 6
    ac2 = a * c2
    m12 = m22 + ac2
    m11 = m11_0 + 2.0 * ac2
    h = a * s2
    g2 = g2c * c12
    # u - V q' - G - J^T T_dx
    b1 = u1 + h * (2.0 * dq1 * dq2 + dq2 * dq2) - g1 * c1 - g2
    b2 = u2 - h * dq1 * dq1 - g2
    if cos is not math.cos or fx or fy:  # arrays have no truth value: always subtract
        b1 -= (-L1 * s1 - L2 * s12) * fx + (L1 * c1 + L2 * c12) * fy
        b2 -= -L2 * s12 * fx + L2 * c12 * fy
    det = m11 * m22 - m12 * m12
    return (m22 * b1 - m12 * b2) / det, (m11 * b2 - m12 * b1) / det


def total_energy(p: ArmParams, q, dq) -> np.ndarray:
    """Kinetic plus potential energy [J] (zero potential at y = 0), shape ``(...)``."""
    dq = np.asarray(dq, dtype=float)
    kinetic = 0.5 * np.einsum("...i,...ij,...j->...", dq, mass_matrix(p, q), dq)
    q1, q2 = _split(q)
    y1 = p.r1 * np.sin(q1)
    y2 = p.L1 * np.sin(q1) + p.r2 * np.sin(q1 + q2)
    return kinetic + p.g * (p.m1 * y1 + p.m2 * y2)


def kinematics_scalar(pf: tuple, q1: float, q2: float, dq1: float, dq2: float, cos=math.cos, sin=math.sin):
    """Plain-float ``(x, y, x', y')`` of the end effector, ``pf = ArmParams.floats()``
    (elementwise on arrays with ``cos=np.cos, sin=np.sin``, as :func:`joint_acceleration_scalar`)."""
    L1, L2 = pf[0], pf[1]
    c1, s1 = cos(q1), sin(q1)
    c2, s2 = cos(q2), sin(q2)
    c12, s12 = c1 * c2 - s1 * s2, s1 * c2 + c1 * s2  # as joint_acceleration_scalar
    w12 = dq1 + dq2
    return (L1 * c1 + L2 * c12, L1 * s1 + L2 * s12,
            -L1 * s1 * dq1 - L2 * s12 * w12, L1 * c1 * dq1 + L2 * c12 * w12)
