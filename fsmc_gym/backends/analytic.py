"""The analytic backend: the exact joint-space dynamics (paper eq. 1-4) integrated by RK4.

One integrator, :func:`rk4_advance`, for one arm on plain floats (:class:`AnalyticBackend`, the
single env's) and for ``n`` arms on numpy arrays (:class:`BatchedAnalyticBackend`, the vector
env's): it runs :func:`fsmc_gym.model.forward_dynamics` with the ``xp`` namespace of
:mod:`fsmc_gym.elementwise`, so each sub-env of the batch follows the single env bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from fsmc_gym.backends.base import DisturbanceFn, JointState
from fsmc_gym.elementwise import ARRAYS, FLOATS
from fsmc_gym.inline import inline
from fsmc_gym.model import ArmParams, dynamics_constants, forward_dynamics


def _check_substeps(substeps) -> int:
    if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
        raise ValueError(f"analytic backend: substeps must be a positive integer, got {substeps!r}")
    return int(substeps)


class AnalyticBackend:
    """Classic fourth-order Runge-Kutta on ``M q'' + V q' + G + J^T T_dx = u``.

    The torque is held over the control period (zero-order hold); the disturbance is evaluated
    at each Runge-Kutta stage's time and configuration. One step per 1 ms period is accurate to
    about 1e-13 rad in the paper scenario (DESIGN section 2), so ``substeps`` defaults to 1.
    """

    name = "analytic"

    def __init__(self, substeps: int = 1, lag: float = 0.0) -> None:
        self.substeps = _check_substeps(substeps)
        self._dc: tuple = ()
        self._state: JointState = (0.0, 0.0, 0.0, 0.0)
        self.force_at_end: tuple | None = None
        self.lag = _check_lag(lag)
        self._u0 = (0.0, 0.0)
        self._weights = _LagWeights(self.lag, self.substeps)
        if self.lag:  # chosen once: the held-torque advance stays the default's
            self.advance = self._advance_lagged

    def reset(self, params: ArmParams, state: JointState, torque: tuple = (0.0, 0.0)) -> None:
        """Put the arm ``params`` at ``state``; ``torque`` is the applied torque now (the lag's start)."""
        self._dc = dynamics_constants(params.floats())
        self.force_at_end = None
        self._state = tuple(float(v) for v in state)
        self._u0 = (float(torque[0]), float(torque[1]))

    def _advance_lagged(self, torque: tuple, t: float, dt: float, disturbance: DisturbanceFn,
                        force_at_start: tuple | None = None, t_end: float | None = None) -> JointState:
        """:meth:`advance` with a first-order torque lag: ``torque`` is the applied torque at the
        period's end, reached from the last period's along the lag's exponential (:func:`lag_weights`),
        which every Runge-Kutta stage evaluates at its own time."""
        u1, u2 = float(torque[0]), float(torque[1])
        p1, p2 = self._u0
        self._state, self.force_at_end = rk4_advance(self._dc, self._state, u1, u2, t, dt, self.substeps, disturbance,
                                                     FLOATS, force_at_start=force_at_start, t_end=t_end,
                                                     lag=(p1, p2, self._weights(dt)))
        self._u0 = (u1, u2)
        return self._state

    @property
    def state(self) -> JointState:
        return self._state

    def advance(self, torque: tuple, t: float, dt: float, disturbance: DisturbanceFn,
                force_at_start: tuple | None = None, t_end: float | None = None) -> JointState:
        """See :class:`~fsmc_gym.backends.base.Backend`; ``force_at_start``, if the caller has it,
        is ``disturbance(t)`` (saves one evaluation); :attr:`force_at_end` is ``disturbance(t_end)``
        (``t_end`` default ``t + dt``), evaluated by the last Runge-Kutta stage."""
        u1, u2 = torque
        if type(u1) is not float or type(u2) is not float:
            u1, u2 = float(u1), float(u2)
        self._state, self.force_at_end = rk4_advance(self._dc, self._state, u1, u2, t, dt, self.substeps, disturbance,
                                                     FLOATS, None, force_at_start, t_end)
        return self._state


def _check_lag(lag) -> float:
    if isinstance(lag, bool) or not (isinstance(lag, (int, float)) and math.isfinite(lag) and lag >= 0):
        raise ValueError(f"analytic backend: the torque lag must be a finite time constant >= 0 s, got {lag!r}")
    return float(lag)


class _LagWeights:
    """:func:`lag_weights` of one lag and substep count, kept per control period."""

    def __init__(self, lag: float, substeps: int) -> None:
        self.lag, self.substeps, self._cache = lag, substeps, {}

    def __call__(self, dt: float) -> tuple:
        weights = self._cache.get(dt)
        if weights is None:
            weights = self._cache[dt] = lag_weights(self.lag, dt, self.substeps)
        return weights


class TrigCache:
    """An ``xp`` namespace (numpy's) whose ``cos``/``sin`` know ``q1`` and ``q2`` of one state.

    The state at the end of a step is needed by the observation (kinematics), the singularity check
    and the next step's first Runge-Kutta stage; each asks for ``cos``/``sin`` of the same row
    arrays. An argument that *is* one of those arrays gets the stored value (their owner drops the
    cache when it changes them), any other is computed, so the results are always numpy's.
    """

    def __init__(self, q1: np.ndarray, q2: np.ndarray) -> None:
        self._q1, self._q2 = q1, q2
        self._cos = (np.cos(q1), np.cos(q2))
        self._sin = (np.sin(q1), np.sin(q2))

    def cos(self, x):
        return self._cos[0] if x is self._q1 else (self._cos[1] if x is self._q2 else np.cos(x))

    def sin(self, x):
        return self._sin[0] if x is self._q1 else (self._sin[1] if x is self._q2 else np.sin(x))

    def __getattr__(self, name):  # every other elementwise function is numpy's
        return getattr(ARRAYS, name)


@inline(forward_dynamics)
def rk4_step(dc, q1, q2, w1, w2, u1, u2, h, f0x, f0y, fmx, fmy, f1x, f1y, xp, start_xp,
             um1, um2, ue1, ue2):
    """One classic RK4 step of ``h`` from ``(q1, q2, w1, w2)`` with the joint torque ``u`` at its start,
    ``um`` at its middle and ``ue`` at its end (all three the same torque under a zero-order hold) and
    the disturbance force ``f0`` at its start, ``fm`` at its middle and ``f1`` at its end;
    ``start_xp`` serves the first stage's angles. Run as a flat copy (:mod:`fsmc_gym.inline`)."""
    a1, b1 = forward_dynamics(dc, q1, q2, w1, w2, u1, u2, f0x, f0y, start_xp)
    qa1 = q1 + 0.5 * h * w1
    qa2 = q2 + 0.5 * h * w2
    wa1 = w1 + 0.5 * h * a1
    wa2 = w2 + 0.5 * h * b1
    a2, b2 = forward_dynamics(dc, qa1, qa2, wa1, wa2, um1, um2, fmx, fmy, xp)
    qb1 = q1 + 0.5 * h * wa1
    qb2 = q2 + 0.5 * h * wa2
    wb1 = w1 + 0.5 * h * a2
    wb2 = w2 + 0.5 * h * b2
    a3, b3 = forward_dynamics(dc, qb1, qb2, wb1, wb2, um1, um2, fmx, fmy, xp)
    qc1 = q1 + h * wb1
    qc2 = q2 + h * wb2
    wc1 = w1 + h * a3
    wc2 = w2 + h * b3
    a4, b4 = forward_dynamics(dc, qc1, qc2, wc1, wc2, ue1, ue2, f1x, f1y, xp)
    step = h / 6.0
    return (q1 + step * (w1 + 2.0 * wa1 + 2.0 * wb1 + wc1), q2 + step * (w2 + 2.0 * wa2 + 2.0 * wb2 + wc2),
            w1 + step * (a1 + 2.0 * a2 + 2.0 * a3 + a4), w2 + step * (b1 + 2.0 * b2 + 2.0 * b3 + b4))


@inline(rk4_step)
def rk4_substep(dc, q1, q2, w1, w2, u1, u2, um1, um2, ue1, ue2, t0, h, t1, f0, disturbance, xp, start_xp):
    """``(q1, q2, w1, w2, f1)``: one RK4 substep (:func:`rk4_step`) from ``t0`` to ``t1 = t0 + h`` (as the
    caller counts it), the disturbance force ``f0`` at its start given, at its middle and its end
    evaluated (``f1`` is returned: the next substep's ``f0``). Run as a flat copy (:mod:`fsmc_gym.inline`)."""
    fm = disturbance(t0 + 0.5 * h)
    f1 = disturbance(t1)
    n1, n2, n3, n4 = rk4_step(dc, q1, q2, w1, w2, u1, u2, h, f0[0], f0[1], fm[0], fm[1], f1[0], f1[1], xp, start_xp,
                              um1, um2, ue1, ue2)
    return n1, n2, n3, n4, f1


def rk4_advance(dc, state, u1, u2, t, dt: float, substeps: int, disturbance, xp=ARRAYS,
                start_xp=None, force_at_start: tuple | None = None, t_end=None, lag=None) -> tuple:
    """Classic RK4 over ``substeps`` steps of ``dt / substeps`` (:func:`rk4_substep`) with the torques
    ``(u1, u2)`` held; returns ``((q1, q2, dq1, dq2), force_at_end)``.

    ``dc`` is :func:`~fsmc_gym.model.dynamics_constants` of the arm(s); ``state`` is
    ``(q1, q2, dq1, dq2)``. With ``xp = FLOATS`` everything is a plain float (one arm); with
    ``ARRAYS`` the entries are arrays of shape ``(N,)`` and ``t`` may be one (``dc`` floats for one
    arm shared by all, or arrays), and each row equals the float step bitwise (tested).
    ``disturbance(t)`` returns ``(fx, fy)``, evaluated at each stage's time; ``force_at_start`` is
    ``disturbance(t)`` when the caller has it; ``t_end`` (default ``t + dt``) is the end time as the
    caller counts it (``k dt``), where the last stage's force is evaluated and returned as
    ``force_at_end``; ``start_xp`` (a :class:`TrigCache` of ``state``) serves the first stage's angles.

    ``lag = (u0_1, u0_2, weights)``: the torque is not held but follows a first-order lag from
    ``u0`` (the torque at ``t``) to ``(u1, u2)`` (the torque at ``t + dt``): ``u(t + s) = u0 + (u_end
    - u0) g(s)``, with ``weights`` the values of ``g`` at every stage time (:func:`lag_weights`).
    """
    q1, q2, w1, w2 = state
    f = disturbance(t) if force_at_start is None else force_at_start
    sxp = xp if start_xp is None else start_xp
    if substeps == 1 and lag is None:  # the default: one held substep (the loop's k = 0, without the loop)
        q1, q2, w1, w2, f = rk4_substep(dc, q1, q2, w1, w2, u1, u2, u1, u2, u1, u2, t, dt,
                                        t + dt if t_end is None else t_end, f, disturbance, xp, sxp)
        return (q1, q2, w1, w2), f
    h = dt / substeps
    last = substeps - 1
    for k in range(substeps):
        t0 = t + k * h
        t1 = t_end if k == last and t_end is not None else t0 + h
        if lag is None:  # held: the same torque at every stage
            q1, q2, w1, w2, f = rk4_substep(dc, q1, q2, w1, w2, u1, u2, u1, u2, u1, u2, t0, h, t1, f, disturbance, xp,
                                            sxp)
        else:  # the lag's torque at the substep's start, middle and end
            p1, p2, weights = lag
            g0, gm, g1 = weights[k]
            q1, q2, w1, w2, f = rk4_substep(dc, q1, q2, w1, w2, p1 + (u1 - p1) * g0, p2 + (u2 - p2) * g0,
                                            p1 + (u1 - p1) * gm, p2 + (u2 - p2) * gm, p1 + (u1 - p1) * g1,
                                            p2 + (u2 - p2) * g1, t0, h, t1, f, disturbance, xp, sxp)
        sxp = xp
    return (q1, q2, w1, w2), f


def lag_weights(lag: float, dt: float, substeps: int) -> tuple:
    """``g(s) = (1 - exp(-s / lag)) / (1 - exp(-dt / lag))`` at each RK4 substep's start, middle and
    end (``s = k h, k h + h/2, (k + 1) h``): the fraction of the way from the period's first torque to
    its last that a first-order lag ``lag u' = u_cmd - u`` under a held command ``u_cmd`` has made by
    ``s`` (``u(s) = u_cmd + (u_0 - u_cmd) exp(-s / lag)``, rewritten in its end value). ``g(0) = 0``,
    ``g(dt) = 1`` exactly."""
    h = dt / substeps
    full = -math.expm1(-dt / lag)

    def g(s: float) -> float:
        return -math.expm1(-s / lag) / full

    return tuple((0.0 if k == 0 else g(k * h), g(k * h + 0.5 * h), 1.0 if k == substeps - 1 else g((k + 1) * h))
                 for k in range(substeps))


class BatchedAnalyticBackend:
    """The analytic backend for ``n`` arms at once (the vector env's): state and parameters as arrays.

    ``state`` is a ``(4, n)`` array (rows ``q1, q2, dq1, dq2``); the arms' parameters are a
    ``(9, n)`` array in :meth:`ArmParams.floats` order, given to the dynamics as plain floats while
    every sub-env has the same arm (cheaper), as rows once they differ.
    """

    name = "analytic"

    def __init__(self, n: int, params: ArmParams, substeps: int = 1, lag: float = 0.0) -> None:
        self.n = int(n)
        self.substeps = _check_substeps(substeps)
        self.lag = _check_lag(lag)
        self._weights = _LagWeights(self.lag, self.substeps)
        self._u0 = (np.zeros(self.n), np.zeros(self.n))  # the applied torque at the period's start (lag)
        floats = params.floats()
        self.params = np.repeat(np.asarray(floats)[:, None], self.n, axis=1)
        self._uniform: tuple | None = floats
        self._dc = dynamics_constants(floats)
        self._set_state(np.zeros((4, self.n)))

    def _set_state(self, state: np.ndarray) -> None:
        self.state = state
        self.rows = tuple(state)  # the same row arrays for every user of this state (TrigCache)
        self._trig: TrigCache | None = None

    def trig(self) -> TrigCache:
        """The ``xp`` of the current state's angles (cos/sin computed once per state); the next
        :meth:`advance` takes its first Runge-Kutta stage's from it."""
        if self._trig is None:
            self._trig = TrigCache(self.rows[0], self.rows[1])
        return self._trig

    @property
    def dc(self) -> tuple:
        """:func:`~fsmc_gym.model.dynamics_constants` of the arms: floats if shared, else rows ``(n,)``."""
        return self._dc

    def dc_at(self, index) -> tuple:
        """:attr:`dc` for the sub-envs ``index`` (an index array or a slice)."""
        return self._dc if self._uniform is not None else dynamics_constants(tuple(self.params[:, index]))

    @property
    def arm_params(self) -> ArmParams:
        """The ``n`` arms as one :class:`ArmParams` whose fields are arrays of shape ``(n,)`` (for the
        batched functions of :mod:`fsmc_gym.model`; ``lc1``, ``lc2`` given explicitly)."""
        L1, L2, m1, m2, g, I1, I2, r1, r2 = (row.copy() for row in self.params)
        return ArmParams(L1, L2, m1, m2, g, I1, I2, lc1=r1, lc2=r2)

    def reset(self, index, params: list, states) -> None:
        """Put the arms ``params`` (one :class:`ArmParams` per entry of ``index``) at ``states``."""
        for i, p in zip(index, params):
            floats = p.floats()
            if self._uniform is not None and floats != self._uniform:
                self._uniform = None
            self.params[:, i] = floats
        self._dc = dynamics_constants(self._uniform if self._uniform is not None else tuple(self.params))
        self.state[:, index] = np.asarray(states, dtype=float).reshape(-1, 4).T
        self._trig = None
        self._u0[0][index] = 0.0
        self._u0[1][index] = 0.0

    def restore(self, mask: np.ndarray, state: np.ndarray) -> None:
        """Put the sub-envs of ``mask`` back to their rows of ``state`` (after a blow-up)."""
        self.state[:, mask] = state[:, mask]
        self._trig = None

    def advance(self, u1, u2, t, dt: float, disturbance, t_end=None) -> np.ndarray:
        """Hold the torques ``(u1, u2)`` (arrays ``(n,)``) over ``[t, t + dt]``; returns the new state
        (and keeps ``force_at_end = disturbance(t_end)``, as :class:`AnalyticBackend`)."""
        if self.lag:  # u1, u2: the applied torques at the period's end, reached along the lag (AnalyticBackend)
            lag = (self._u0[0], self._u0[1], self._weights(dt))
            # copies: reset() writes into them, and the arrays are the caller's
            self._u0 = (np.array(u1, dtype=float), np.array(u2, dtype=float))
        else:
            lag = None
        new, self.force_at_end = rk4_advance(self._dc, self.rows, u1, u2, t, dt, self.substeps, disturbance, ARRAYS,
                                             start_xp=self._trig, t_end=t_end, lag=lag)
        out = np.empty((4, self.n))
        out[0], out[1], out[2], out[3] = new
        self._set_state(out)
        return self.state
