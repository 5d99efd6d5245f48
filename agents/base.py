"""The agent interface (stable-baselines3's ``predict``) and the common part of the paper's
task-space controllers, written once (paper eq. 9, 14-20; DESIGN errata E2, E6).

For one observation every controller computes, with the measured ``X``, ``X'`` of the observation
and the **nominal** arm only (never the true one)::

    e = X - X_d,  s = e' + lam e                          (eq. 14 with n = 2; E2)
    x_r'' = x_d'' - lam e'                                (eq. 16-17; E2)
    F_hat = Mx_hat(q) x_r'' + Hx_hat(q, q')               (eq. 20; Hx_hat without disturbance)
    F = F_hat - A s + w(s, F_hat - A s)                   (eq. 19, 34, 36-43: w is the switching term)
    u = J_hat(q)^T F                                      (eq. 9)
    action = clip(u / torque_limit, -1, 1)

Subclasses supply only the switching term per task axis (:meth:`TaskSpaceAgent._axis_force`).
The code of :meth:`TaskSpaceAgent._control` runs twice over: on plain Python floats for one
observation (no numpy, ~µs) and on numpy arrays for a batch ``(N, 21)`` (no Python loop over the
batch); the two differ only in the elementwise functions they are handed (:data:`SCALAR_OPS`,
:data:`ARRAY_OPS`) and are tested equal.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from agents.nominal import feedforward
from fsmc_gym.observation import OBS_SIZE, OBS_SLICES
from fsmc_gym.scenario import Scenario

__all__ = ["ARRAY_OPS", "SCALAR_OPS", "DIAGNOSTIC_KEYS", "TaskSpaceAgent", "gain_pair", "scenario_of", "smooth_sign"]

_Q, _DQ = OBS_SLICES["q"].start, OBS_SLICES["dq"].start
_E, _DE = OBS_SLICES["e"].start, OBS_SLICES["de"].start
_DDXR = OBS_SLICES["ddx_ref"].start

DIAGNOSTIC_KEYS = ("s", "xr_ddot", "F_hat", "switching", "F", "u", "saturated", "fuzzy_fallback")
"""Per-axis (``s`` ... ``F``) or per-joint (``u``, ``saturated``) values of the last ``predict``."""


class _ScalarOps:
    """Elementwise functions on Python floats (the single-observation fast path)."""

    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    abs = staticmethod(abs)
    any = staticmethod(bool)

    @staticmethod
    def sign(x: float) -> float:
        """``sgn`` with ``sgn(0) = 0`` (E7)."""
        return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)

    @staticmethod
    def clip(x: float, lo: float, hi: float) -> float:
        return lo if x < lo else (hi if x > hi else x)

    @staticmethod
    def where(cond: bool, a: float, b: float) -> float:
        return a if cond else b


class _ArrayOps:
    """The same functions on numpy arrays (the batch path)."""

    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    abs = staticmethod(np.abs)
    any = staticmethod(np.any)
    sign = staticmethod(np.sign)
    clip = staticmethod(np.clip)
    where = staticmethod(np.where)


SCALAR_OPS = _ScalarOps()
ARRAY_OPS = _ArrayOps()


def smooth_sign(s, gamma: float, xp=SCALAR_OPS):
    """``phi(s) = smf(s) - zmf(s)`` on ``[-gamma, gamma]`` in closed form (DESIGN erratum E4).

    ``phi = 2 s / gamma - s |s| / gamma^2`` for ``|s| <= gamma`` and ``sign(s)`` beyond, written as
    ``z (2 - |z|)`` with ``z = clip(s / gamma, -1, 1)``: odd, C1, slope ``2 / gamma`` at 0.
    """
    z = xp.clip(s / gamma, -1.0, 1.0)
    return z * (2.0 - xp.abs(z))


def scenario_of(env: Any) -> Scenario:
    """The :class:`~fsmc_gym.Scenario` of an env (wrapped or not), or ``env`` if it is one."""
    if isinstance(env, Scenario):
        return env
    scenario = getattr(getattr(env, "unwrapped", env), "scenario", None)
    if not isinstance(scenario, Scenario):
        raise TypeError(f"expected a TaskSpaceTwoLink env or a Scenario, got {type(env).__name__}")
    return scenario


def gain_pair(value: Any, name: str, positive: bool = False, nonnegative: bool = False) -> tuple:
    """Two floats per task axis (or joint) from one number or a pair, validated."""
    try:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (2,))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be one number or two, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be two finite numbers, got {value!r}")
    if positive and np.any(arr <= 0):
        raise ValueError(f"{name} must be positive, got {value!r}")
    if nonnegative and np.any(arr < 0):
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return tuple(float(v) for v in arr)


def _gain_matrix(value: Any, name: str) -> np.ndarray:
    """A 2x2 gain: two numbers mean a diagonal matrix (Table 2), a nested pair a full one (eq. 19)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be two numbers (a diagonal) or a 2x2 matrix, got {value!r}") from None
    if arr.shape in ((), (2,)):
        arr = np.diag(np.broadcast_to(arr, (2,)))
    if arr.shape != (2, 2) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be two numbers (a diagonal) or a finite 2x2 matrix, got {value!r}")
    return arr


class TaskSpaceAgent:
    """Base of the paper's task-space controllers: ``predict`` and the common law (module doc).

    Built from an env (or its :class:`~fsmc_gym.Scenario`), of which it keeps only the nominal
    arm, the torque limit and the task-space force bound; the true arm is never read.

    Args:
        env: a ``TaskSpaceTwoLink`` env (wrapped or not) or a Scenario.
        lam: sliding-surface slopes ``lam = diag(lam_x, lam_y)`` [1/s] (eq. 14).
        A: the linear gain ``A`` [N s/m], two numbers for a diagonal or a 2x2 matrix (eq. 19).
    """

    kind: ClassVar[str] = ""
    parameters: ClassVar[tuple[str, ...]] = ("lam", "A")

    def __init__(self, env: Any, *, lam, A) -> None:
        scenario = scenario_of(env)
        self.nominal_arm = scenario.nominal_arm
        self.torque_limit = gain_pair(scenario.torque_limit, "torque_limit", positive=True)
        self.force_bound = gain_pair(scenario.force_bound, "force_bound", positive=True)
        self.lam = gain_pair(lam, "lam", positive=True)
        self.A = _gain_matrix(A, "A")
        self.config_name: str | None = None
        self._pf = self.nominal_arm.floats()
        self._A4 = tuple(float(v) for v in self.A.ravel())
        self._raw: tuple | None = None
        self._batch: int | None = None

    # ------------------------------------------------------------------ interface
    @property
    def gains(self) -> dict:
        """The controller's gains by the paper's names (``lam``, ``K``, ``A``, ``phi``, ``gamma``)."""
        return {name: np.array(getattr(self, name)) for name in self.parameters}

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = False):
        """Actions for one observation ``(21,)`` or a batch ``(N, 21)``, as in stable-baselines3.

        Returns ``(action, state)``: ``action`` has shape ``(2,)`` or ``(N, 2)`` in ``[-1, 1]``
        (``u / torque_limit``, clipped; float64), ``state`` is passed through (the controllers are
        stateless). ``episode_start`` and ``deterministic`` are accepted and ignored.
        """
        if type(observation) is np.ndarray and observation.shape == (OBS_SIZE,):
            out = self._control(observation.tolist(), SCALAR_OPS)
            self._raw, self._batch = out, None
            return np.array((out[0], out[1])), state
        obs = np.asarray(observation, dtype=float)
        if obs.shape == (OBS_SIZE,):
            return self.predict(obs, state, episode_start, deterministic)
        if obs.ndim != 2 or obs.shape[1] != OBS_SIZE:
            raise ValueError(f"observation has shape {obs.shape}; expected ({OBS_SIZE},) or (N, {OBS_SIZE})")
        out = self._control(np.ascontiguousarray(obs.T), ARRAY_OPS)
        self._raw, self._batch = out, obs.shape[0]
        return np.stack((out[0], out[1]), -1), state

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        """The terms of the last ``predict`` by :data:`DIAGNOSTIC_KEYS`, each of shape ``(2,)``
        (one observation) or ``(N, 2)`` (a batch): ``s``, ``x_r''``, ``F_hat``, the switching term
        ``F - (F_hat - A s)``, ``F``, ``u``, the saturation flag ``|u| > torque_limit`` per joint
        and, per axis, whether the fuzzy SMC's fallback was used (always False for the others)."""
        if self._raw is None:
            return {}
        shape = () if self._batch is None else (self._batch,)
        out = {}
        for n, key in enumerate(DIAGNOSTIC_KEYS):
            a, b = self._raw[2 + 2 * n], self._raw[3 + 2 * n]
            dtype = bool if key in ("saturated", "fuzzy_fallback") else float
            out[key] = np.stack([np.broadcast_to(np.asarray(a, dtype=dtype), shape),
                                 np.broadcast_to(np.asarray(b, dtype=dtype), shape)], -1)
        return out

    def __repr__(self) -> str:
        gains = ", ".join(f"{k}={np.array2string(v, separator=', ')}" for k, v in self.gains.items())
        return f"{type(self).__name__}({gains})"

    # ---------------------------------------------------------------- the law
    def _axis_force(self, i: int, s, f_eq, xp):
        """``(F_i, fallback_used)`` of task axis ``i`` from ``s_i`` and ``f_eq = (F_hat - A s)_i``."""
        raise NotImplementedError

    def _control(self, o, xp) -> tuple:
        """The common law of the module docstring on the columns ``o[k]`` of the observation.

        Returns ``(a1, a2)`` followed by the pairs of :data:`DIAGNOSTIC_KEYS`.
        """
        l1, l2 = self.lam
        e1, e2, de1, de2 = o[_E], o[_E + 1], o[_DE], o[_DE + 1]
        q1, q2 = o[_Q], o[_Q + 1]
        s1 = de1 + l1 * e1                            # eq. 14, E2
        s2 = de2 + l2 * e2
        xr1 = o[_DDXR] - l1 * de1                     # eq. 17, E2
        xr2 = o[_DDXR + 1] - l2 * de2
        q12 = q1 + q2
        fh1, fh2, j11, j12, j21, j22 = feedforward(self._pf, xp.cos(q1), xp.sin(q1), xp.cos(q12), xp.sin(q12),
                                                   o[_DQ], o[_DQ + 1], xr1, xr2)  # eq. 20
        a11, a12, a21, a22 = self._A4
        fe1 = fh1 - (a11 * s1 + a12 * s2)
        fe2 = fh2 - (a21 * s1 + a22 * s2)
        f1, fb1 = self._axis_force(0, s1, fe1, xp)
        f2, fb2 = self._axis_force(1, s2, fe2, xp)
        u1 = j11 * f1 + j21 * f2                      # eq. 9, u = J_hat^T F
        u2 = j12 * f1 + j22 * f2
        lim1, lim2 = self.torque_limit
        v1, v2 = u1 / lim1, u2 / lim2
        return (xp.clip(v1, -1.0, 1.0), xp.clip(v2, -1.0, 1.0),
                s1, s2, xr1, xr2, fh1, fh2, f1 - fe1, f2 - fe2, f1, f2, u1, u2,
                xp.abs(v1) > 1.0, xp.abs(v2) > 1.0, fb1, fb2)
