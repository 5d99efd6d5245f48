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
The code of :meth:`TaskSpaceAgent._control` runs on plain Python floats for one observation (no
numpy, ~µs) and on numpy arrays for a batch ``(N, 21)`` (no Python loop over the batch); the two
differ only in the ``xp`` namespace they are handed (:data:`fsmc_gym.elementwise.FLOATS`,
:data:`~fsmc_gym.elementwise.ARRAYS`: the project's one convention) and are tested equal. The
feed-forward is the model's :func:`fsmc_gym.model.computed_task_force` with the nominal arm.

Bad input: an observation with a non-finite entry that the law reads raises ``ValueError`` naming
the entries (never a NaN action); gains must be numbers (no strings, no booleans) and ``A`` must be
positive definite (``s^T A s > 0`` for ``s != 0``: the ``-A s`` term damps the sliding variable).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from agents.nominal import NominalSpec, gain_pair
from fsmc_gym.elementwise import ARRAYS, FLOATS
from fsmc_gym.model import computed_task_force
from fsmc_gym.observation import OBS_FIELDS, OBS_SIZE, OBS_SLICES

__all__ = ["DIAGNOSTIC_KEYS", "NominalSpec", "TaskSpaceAgent", "gain_pair", "smooth_sign"]

_Q, _DQ = OBS_SLICES["q"].start, OBS_SLICES["dq"].start
_E, _DE = OBS_SLICES["e"].start, OBS_SLICES["de"].start
_DDXR = OBS_SLICES["ddx_ref"].start
_READ = np.array([j for name in ("q", "dq", "e", "de", "ddx_ref") for j in range(OBS_SLICES[name].start,
                                                                                 OBS_SLICES[name].stop)])
"""The observation entries the law reads."""

DIAGNOSTIC_KEYS = ("s", "xr_ddot", "F_hat", "switching", "F", "u", "saturated", "fuzzy_fallback")
"""Per-axis (``s`` ... ``F``) or per-joint (``u``, ``saturated``) values of the last ``predict``."""


def _entry_names(index) -> str:
    names = [f"{name}[{j - OBS_SLICES[name].start}]" for name, _ in OBS_FIELDS
             for j in range(OBS_SLICES[name].start, OBS_SLICES[name].stop) if j in set(index)]
    return ", ".join(names)


def smooth_sign(s, gamma: float, xp=FLOATS):
    """``phi(s) = smf(s) - zmf(s)`` on ``[-gamma, gamma]`` in closed form (DESIGN erratum E4).

    ``phi = 2 s / gamma - s |s| / gamma^2`` for ``|s| <= gamma`` and ``sign(s)`` beyond, written as
    ``z (2 - |z|)`` with ``z = clip(s / gamma, -1, 1)``: odd, C1, slope ``2 / gamma`` at 0.
    """
    z = xp.clip(s / gamma, -1.0, 1.0)
    return z * (2.0 - xp.abs(z))


def _gain_matrix(value: Any, name: str) -> np.ndarray:
    """A 2x2 positive definite gain: two numbers mean a diagonal matrix (Table 2), a nested pair a
    full one (eq. 19); positive definite means ``s^T A s > 0`` for every ``s != 0``."""
    if isinstance(value, np.ndarray) and value.ndim == 2:
        value = value.tolist()  # a 2x2 array as the nested pair (its strings and booleans refused below)
    try:
        gain_pair(1.0 if isinstance(value, (list, tuple)) and value and isinstance(value[0], (list, tuple))
                  else value, name)  # strings and booleans are refused here, by name
        if isinstance(value, (list, tuple)):
            for row in value:
                if isinstance(row, (list, tuple)):
                    gain_pair(row, name)
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be two numbers (a diagonal) or a 2x2 matrix, got {value!r}: {exc}") from None
    if arr.shape in ((), (2,)):
        arr = np.diag(np.broadcast_to(arr, (2,)))
    if arr.shape != (2, 2) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be two numbers (a diagonal) or a finite 2x2 matrix, got {value!r}")
    if not np.all(np.linalg.eigvalsh(0.5 * (arr + arr.T)) > 0):
        raise ValueError(f"{name} = {arr.tolist()} is not positive definite (s^T {name} s <= 0 for some s); "
                         f"the -{name} s term of eq. 19 must damp the sliding variable")
    return arr


class TaskSpaceAgent:
    """Base of the paper's task-space controllers: ``predict`` and the common law (module doc).

    It reads only a :class:`~agents.nominal.NominalSpec` (the nominal arm, the torque limit and the
    task-space force bound), built from an env or its :class:`~fsmc_gym.Scenario`; the true arm is
    never read.

    Args:
        env: a ``TaskSpaceTwoLink`` env (single or vector, wrapped or not), a Scenario or a NominalSpec.
        lam: sliding-surface slopes ``lam = diag(lam_x, lam_y)`` [1/s] (eq. 14).
        A: the linear gain ``A`` [N s/m], two numbers for a diagonal or a 2x2 matrix (eq. 19).
    """

    kind: ClassVar[str] = ""
    parameters: ClassVar[tuple[str, ...]] = ("lam", "A")

    def __init__(self, env: Any, *, lam, A) -> None:
        self.nominal = spec = NominalSpec.of(env)
        self.nominal_arm = spec.nominal_arm
        self.torque_limit = spec.torque_limit
        self.force_bound = spec.force_bound
        self.lam = gain_pair(lam, "lam", positive=True)
        self.A = _gain_matrix(A, "A")
        self.config_name: str | None = None
        self._dc = spec.constants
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
        ``ValueError`` if an entry the law reads (``q``, ``dq``, ``e``, ``de``, ``ddx_ref``) is not finite.
        """
        if type(observation) is np.ndarray and observation.shape == (OBS_SIZE,):
            out = self._control(observation.tolist(), FLOATS)
            self._raw, self._batch = out, None
            return np.array((out[0], out[1])), state
        obs = np.asarray(observation, dtype=float)
        if obs.shape == (OBS_SIZE,):
            return self.predict(obs, state, episode_start, deterministic)
        if obs.ndim != 2 or obs.shape[1] != OBS_SIZE:
            raise ValueError(f"observation has shape {obs.shape}; expected ({OBS_SIZE},) or (N, {OBS_SIZE})")
        out = self._control(np.ascontiguousarray(obs.T), ARRAYS)
        self._raw, self._batch = out, obs.shape[0]
        return np.stack((out[0], out[1]), -1), state

    @staticmethod
    def _check_finite(obs: np.ndarray) -> None:
        """``ValueError`` naming the non-finite entries the law reads (rows of a batch too)."""
        bad = ~np.isfinite(obs[:, _READ])
        if bad.any():
            rows = np.flatnonzero(bad.any(1))
            where = "" if obs.shape[0] == 1 else f" in row(s) {rows[:10].tolist()} of the batch"
            raise ValueError(f"observation entries {_entry_names(_READ[bad.any(0)])} are not finite{where}; "
                             "a controller cannot act on them (reset the env)")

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
        # every entry the law reads is finite iff their sum is (or the sum overflowed: checked one by one)
        if not xp.all(xp.isfinite(e1 + e2 + de1 + de2 + q1 + q2 + o[_DQ] + o[_DQ + 1] + o[_DDXR] + o[_DDXR + 1])):
            self._check_finite(np.atleast_2d(np.asarray(o, dtype=float).T))
        s1 = de1 + l1 * e1                            # eq. 14, E2
        s2 = de2 + l2 * e2
        xr1 = o[_DDXR] - l1 * de1                     # eq. 17, E2
        xr2 = o[_DDXR + 1] - l2 * de2
        fh1, fh2, j11, j12, j21, j22 = computed_task_force(self._dc, q1, q2, o[_DQ], o[_DQ + 1], xr1,
                                                           xr2)  # eq. 20, nominal arm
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
