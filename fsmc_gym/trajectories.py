"""Reference trajectories with analytic ``X_d``, ``X_d'`` and ``X_d''`` (the paper's ``x_d``, eq. 14).

The paper gives no reference (DESIGN erratum E8); the paper scenario uses a circle. Each reference
has a scalar :meth:`at` (plain floats, for one env's hot path) and a batched :meth:`evaluate` over
an array of times, tested equal. :func:`check_reachable` verifies, before an episode, that the whole
path lies in the arm's workspace away from the singularity ``sin q2 = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fsmc_gym.model import ArmParams


@dataclass(frozen=True)
class Circle:
    """``X_d = c + r [cos(w t + p), sin(w t + p)]``: the paper scenario's reference (DESIGN section 2)."""

    center: tuple = (1.0, 0.8)
    radius: float = 0.2
    omega: float = 1.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        r, w = self.radius, self.omega
        object.__setattr__(self, "_k", (self.center[0], self.center[1], r, r * w, r * w * w, w, self.phase))

    def at(self, t: float):
        """``(x, y, x', y', x'', y'')`` at time ``t`` as plain floats."""
        cx, cy, r, rw, rww, w, p = self._k
        a = w * t + p
        c, s = math.cos(a), math.sin(a)
        return (cx + r * c, cy + r * s, -rw * s, rw * c, -rww * c, -rww * s)

    def evaluate(self, t):
        """``(X_d, X_d', X_d'')`` at times ``t`` (any shape), each of shape ``t.shape + (2,)``."""
        a = self.omega * np.asarray(t, dtype=float) + self.phase
        c, s = np.cos(a), np.sin(a)
        r, w = self.radius, self.omega
        x = np.stack([self.center[0] + r * c, self.center[1] + r * s], -1)
        dx = np.stack([-r * w * s, r * w * c], -1)
        return x, dx, np.stack([-r * w * w * c, -r * w * w * s], -1)


@dataclass(frozen=True)
class FigureEight:
    """Lissajous figure eight ``X_d = c + [a sin(w t), b sin(2 w t) / 2]``."""

    center: tuple = (1.0, 0.8)
    width: float = 0.2
    height: float = 0.2
    omega: float = 1.0

    def at(self, t: float):
        a, b, w = self.width, self.height, self.omega
        s1, c1 = math.sin(w * t), math.cos(w * t)
        s2, c2 = math.sin(2 * w * t), math.cos(2 * w * t)
        return (self.center[0] + a * s1, self.center[1] + 0.5 * b * s2,
                a * w * c1, b * w * c2, -a * w * w * s1, -2.0 * b * w * w * s2)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        a, b, w = self.width, self.height, self.omega
        s1, c1 = np.sin(w * t), np.cos(w * t)
        s2, c2 = np.sin(2 * w * t), np.cos(2 * w * t)
        x = np.stack([self.center[0] + a * s1, self.center[1] + 0.5 * b * s2], -1)
        dx = np.stack([a * w * c1, b * w * c2], -1)
        return x, dx, np.stack([-a * w * w * s1, -2.0 * b * w * w * s2], -1)


@dataclass(frozen=True)
class QuinticPointToPoint:
    """Rest-to-rest move from ``start`` to ``goal`` in ``duration`` s along a quintic time law,
    ``X_d = start + (goal - start) (10 tau^3 - 15 tau^4 + 6 tau^5)``, then holding ``goal``."""

    start: tuple = (1.2, 0.8)
    goal: tuple = (0.9, 1.0)
    duration: float = 2.0

    def at(self, t: float):
        tau = min(max(t / self.duration, 0.0), 1.0)
        p = tau**3 * (10 - 15 * tau + 6 * tau * tau)
        dp = 30 * tau * tau * (1 - tau) ** 2 / self.duration
        ddp = 60 * tau * (1 - tau) * (1 - 2 * tau) / self.duration**2
        dx, dy = self.goal[0] - self.start[0], self.goal[1] - self.start[1]
        return (self.start[0] + dx * p, self.start[1] + dy * p, dx * dp, dy * dp, dx * ddp, dy * ddp)

    def evaluate(self, t):
        tau = np.clip(np.asarray(t, dtype=float) / self.duration, 0.0, 1.0)
        p = tau**3 * (10 - 15 * tau + 6 * tau * tau)
        dp = 30 * tau * tau * (1 - tau) ** 2 / self.duration
        ddp = 60 * tau * (1 - tau) * (1 - 2 * tau) / self.duration**2
        d = np.subtract(self.goal, self.start)
        return (np.asarray(self.start) + p[..., None] * d, dp[..., None] * d, ddp[..., None] * d)


REFERENCES = {"circle": Circle, "figure_eight": FigureEight, "quintic": QuinticPointToPoint}

Reference = Circle | FigureEight | QuinticPointToPoint


def make_reference(spec: dict) -> Reference:
    """Build a reference from ``{"type": name, **fields}``; unknown names or fields raise ValueError."""
    spec = dict(spec)
    kind = spec.pop("type", "circle")
    if kind not in REFERENCES:
        raise ValueError(f"reference.type {kind!r} is unknown; choose one of {', '.join(REFERENCES)}")
    cls = REFERENCES[kind]
    known = set(cls.__dataclass_fields__)
    unknown = set(spec) - known
    if unknown:
        raise ValueError(f"reference ({kind}) has unknown key(s) {sorted(unknown)}; known: {sorted(known)}")
    for key, value in spec.items():
        if key in ("center", "start", "goal"):
            if not isinstance(value, (list, tuple)) or len(value) != 2 or not all(_finite(v) for v in value):
                raise ValueError(f"reference.{key} must be two finite numbers [x, y], got {value!r}")
            spec[key] = tuple(float(v) for v in value)
        elif not _finite(value):
            raise ValueError(f"reference.{key} must be a finite number, got {value!r}")
        elif key in ("radius", "width", "height", "duration") and not value > 0:
            raise ValueError(f"reference.{key} must be positive, got {value!r}")
    return cls(**spec)


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def check_reachable(ref: Reference, params: ArmParams, horizon: float, offset=(0.0, 0.0),
                    min_abs_sin_q2: float = 0.1, samples: int = 2001) -> None:
    """Raise ValueError unless the path over ``[0, horizon]`` (and its start shifted by ``offset``)
    lies inside the arm's reach with ``|sin q2| >= min_abs_sin_q2`` everywhere."""
    t = np.linspace(0.0, horizon, samples)
    x, _, _ = ref.evaluate(t)
    x = np.concatenate([x, x[:1] + np.asarray(offset, dtype=float)])
    c2 = (np.sum(x**2, -1) - params.L1**2 - params.L2**2) / (2.0 * params.L1 * params.L2)
    worst = int(np.argmax(np.abs(c2)))
    if np.abs(c2[worst]) > 1.0:
        raise ValueError(f"reference point {x[worst].round(4).tolist()} is outside the arm's reach "
                         f"(L1={params.L1}, L2={params.L2})")
    sin_q2 = np.sqrt(1.0 - c2[worst] ** 2)
    if sin_q2 < min_abs_sin_q2:
        raise ValueError(f"reference point {x[worst].round(4).tolist()} is too near the singularity: "
                         f"|sin q2| = {sin_q2:.3g} < {min_abs_sin_q2}")
