"""Reference trajectories with analytic ``X_d``, ``X_d'`` and ``X_d''`` (the paper's ``x_d``, eq. 14).

The paper gives no reference (DESIGN erratum E8); the paper scenario uses a circle. Each reference
has a scalar :meth:`at` (plain floats, for one env's hot path) and a batched :meth:`evaluate` over
an array of times, tested equal. :func:`check_reachable` verifies, before an episode, that the whole
path lies in the arm's workspace away from the singularity ``sin q2 = 0``.

Reachability depends on the distance ``rho = |X_d|`` from the base only: with ``c2 = cos q2 =
(rho^2 - L1^2 - L2^2) / (2 L1 L2)`` (the law of cosines), the path is reachable with ``|sin q2| >=
s_min`` iff ``rho^2`` stays in ``[L1^2 + L2^2 - 2 L1 L2 c_max, L1^2 + L2^2 + 2 L1 L2 c_max]``,
``c_max = sqrt(1 - s_min^2)``. Each reference gives the range of ``rho^2`` over ``[0, horizon]``
by :meth:`radius_squared_range`: in closed form for the circle (the nearest and farthest points of
the swept arc from the base) and the quintic (a straight segment), and by sampling one period of
the figure eight densely enough that a bound on ``d^2 rho^2 / d theta^2`` caps the error. None of
them depends on the horizon's length (a long horizon costs nothing and misses nothing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from fsmc_gym.config import At, check_fields, checked, flag, nonnegative, pair, positive, real
from fsmc_gym.model import ArmParams

_POINT = checked(pair(real(), scalar=False))
_LENGTH = checked(positive())
_REAL = checked(real())
SAMPLING_TOLERANCE = 1e-10  # m^2: the most a sampled rho^2 range may miss an extremum by


class RadiusRange(NamedTuple):
    """The range of ``rho^2 = |X_d|^2`` [m^2] over a time interval, with the points attaining
    (or, when sampled, nearest to) each end; a sampled range is widened by its error bound."""

    low: float
    low_point: tuple
    high: float
    high_point: tuple


def _rho2(point) -> float:
    return float(point[0]) ** 2 + float(point[1]) ** 2


@dataclass(frozen=True)
class Circle:
    """``X_d = c + r [cos(w t + p), sin(w t + p)]``: the paper scenario's reference (DESIGN section 2)."""

    center: tuple = field(default=(1.0, 0.8), metadata=_POINT)
    radius: float = field(default=0.2, metadata=_LENGTH)
    omega: float = field(default=1.0, metadata=_REAL)
    phase: float = field(default=0.0, metadata=_REAL)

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

    def radius_squared_range(self, horizon: float) -> RadiusRange:
        """Exact: the arc swept over ``[0, horizon]`` is nearest to and farthest from the base at
        its ends or where it crosses the line through the base and the centre."""
        cx, cy = self.center
        a0, a1 = sorted((self.phase, self.phase + self.omega * horizon))
        angles = [a0, a1]
        toward = math.atan2(cy, cx)  # farthest point; toward + pi is the nearest
        for target in (toward, toward + math.pi):
            k = math.ceil((a0 - target) / (2 * math.pi))
            if target + 2 * math.pi * k <= a1:
                angles.append(target + 2 * math.pi * k)
        points = [(cx + self.radius * math.cos(a), cy + self.radius * math.sin(a)) for a in angles]
        low = min(points, key=_rho2)
        high = max(points, key=_rho2)
        return RadiusRange(_rho2(low), low, _rho2(high), high)


@dataclass(frozen=True)
class FigureEight:
    """Lissajous figure eight ``X_d = c + [a sin(w t), b sin(2 w t) / 2]``."""

    center: tuple = field(default=(1.0, 0.8), metadata=_POINT)
    width: float = field(default=0.2, metadata=_LENGTH)
    height: float = field(default=0.2, metadata=_LENGTH)
    omega: float = field(default=1.0, metadata=_REAL)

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

    def radius_squared_range(self, horizon: float, tolerance: float = SAMPLING_TOLERANCE) -> RadiusRange:
        """Sampled over one period of ``theta = omega t`` at most (the path is ``2 pi``-periodic in
        ``theta``), at a spacing ``h`` with ``K h^2 / 8 <= tolerance``, ``K`` a bound on
        ``|d^2 rho^2 / d theta^2|``; the range is widened by ``K h^2 / 8``, so it holds the true one."""
        (cx, cy), a, b = self.center, abs(self.width), abs(self.height)
        span = min(abs(self.omega) * horizon, 2 * math.pi)
        # rho^2 = g1^2 + g2^2, g1 = cx + a sin th, g2 = cy + b/2 sin 2th:
        # (rho^2)'' = 2 (g1'^2 + g1 g1'' + g2'^2 + g2 g2''), |g1'|,|g1''| <= a, |g2'| <= b, |g2''| <= 2b
        curvature = 2 * (a * a + (abs(cx) + a) * a + b * b + (abs(cy) + b / 2) * 2 * b)
        n = int(min(2_000_000, max(2, math.ceil(span * math.sqrt(curvature / (8 * tolerance))) + 1)))
        theta = np.linspace(0.0, span, n) * (1.0 if self.omega >= 0 else -1.0)
        x = np.stack([cx + self.width * np.sin(theta), cy + 0.5 * self.height * np.sin(2 * theta)], -1)
        rho2 = np.sum(x * x, -1)
        h = span / (n - 1)
        margin = curvature * h * h / 8
        lo, hi = int(np.argmin(rho2)), int(np.argmax(rho2))
        return RadiusRange(float(rho2[lo]) - margin, tuple(x[lo].tolist()),
                           float(rho2[hi]) + margin, tuple(x[hi].tolist()))


@dataclass(frozen=True)
class QuinticPointToPoint:
    """Rest-to-rest move from ``start`` to ``goal`` in ``duration`` s along a quintic time law,
    ``X_d = start + (goal - start) (10 tau^3 - 15 tau^4 + 6 tau^5)``, then holding ``goal``.

    With ``back: true`` the path returns: after holding ``goal`` for ``hold`` s it moves back to
    ``start`` along the same quintic law (``X_d = goal + (start - goal) p(tau)``, ``tau`` counted from
    ``duration + hold``) and holds ``start``."""

    start: tuple = field(default=(1.2, 0.8), metadata=_POINT)
    goal: tuple = field(default=(0.9, 1.0), metadata=_POINT)
    duration: float = field(default=2.0, metadata=_LENGTH)
    back: bool = field(default=False, metadata=checked(flag()))
    hold: float = field(default=1.0, metadata=checked(nonnegative()))

    def _leg(self, t: float):
        """``(origin, target, time into the leg)`` of the leg that holds ``t``."""
        if self.back and t > self.duration + self.hold:
            return self.goal, self.start, t - (self.duration + self.hold)
        return self.start, self.goal, t

    def at(self, t: float):
        origin, target, t = self._leg(t)
        tau = min(max(t / self.duration, 0.0), 1.0)
        p = tau**3 * (10 - 15 * tau + 6 * tau * tau)
        dp = 30 * tau * tau * (1 - tau) ** 2 / self.duration
        ddp = 60 * tau * (1 - tau) * (1 - 2 * tau) / self.duration**2
        dx, dy = target[0] - origin[0], target[1] - origin[1]
        return (origin[0] + dx * p, origin[1] + dy * p, dx * dp, dy * dp, dx * ddp, dy * ddp)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        origin = np.broadcast_to(np.asarray(self.start, dtype=float), t.shape + (2,))
        d = np.broadcast_to(np.subtract(self.goal, self.start), t.shape + (2,))
        if self.back:
            second = t > self.duration + self.hold
            t = np.where(second, t - (self.duration + self.hold), t)
            origin = np.where(second[..., None], np.asarray(self.goal, dtype=float), origin)
            d = np.where(second[..., None], np.subtract(self.start, self.goal), d)
        tau = np.clip(t / self.duration, 0.0, 1.0)
        p = tau**3 * (10 - 15 * tau + 6 * tau * tau)
        dp = 30 * tau * tau * (1 - tau) ** 2 / self.duration
        ddp = 60 * tau * (1 - tau) * (1 - 2 * tau) / self.duration**2
        return (origin + p[..., None] * d, dp[..., None] * d, ddp[..., None] * d)

    def radius_squared_range(self, horizon: float) -> RadiusRange:
        """Exact: the path over ``[0, horizon]`` is the segment from ``start`` to ``X_d(min(horizon,
        duration))`` (the time law is monotone; the way back runs along the same segment), nearest to
        the base at the clamped projection of the base, farthest at an end."""
        x_end = self.at(min(horizon, self.duration))[:2]
        (sx, sy), (ex, ey) = self.start, x_end
        dx, dy = ex - sx, ey - sy
        length2 = dx * dx + dy * dy
        u = 0.0 if length2 == 0.0 else min(max(-(sx * dx + sy * dy) / length2, 0.0), 1.0)
        low = (sx + u * dx, sy + u * dy)
        high = max(((sx, sy), (ex, ey)), key=_rho2)
        return RadiusRange(_rho2(low), low, _rho2(high), high)


REFERENCES = {"circle": Circle, "figure_eight": FigureEight, "quintic": QuinticPointToPoint}

Reference = Circle | FigureEight | QuinticPointToPoint


def check_reference(spec: dict, at: At | None = None) -> dict:
    """``spec`` (``{"type": name, **fields}``) checked field by field, values normalized (pairs as
    tuples of floats); unknown names, keys or bad values raise ``at.error`` (default ValueError)
    naming ``reference.<key>``."""
    at = at or At("<reference>", ("reference",), ValueError)
    spec = dict(spec)
    kind = spec.pop("type", "circle")
    if kind not in REFERENCES:
        (at / "type").fail(f"is unknown; choose one of {', '.join(REFERENCES)}", kind)
    ref = check_fields(REFERENCES[kind], spec, at)
    return {"type": kind, **{key: getattr(ref, key) for key in spec}}


def make_reference(spec: dict, at: At | None = None) -> Reference:
    """Build a reference from ``{"type": name, **fields}`` (checked as :func:`check_reference`)."""
    spec = check_reference(spec, at)
    return REFERENCES[spec.pop("type")](**spec)


def check_reachable(ref: Reference, params: ArmParams, horizon: float, offset=(0.0, 0.0),
                    min_abs_sin_q2: float = 0.1) -> None:
    """Raise ValueError unless the path over ``[0, horizon]`` (and its start shifted by ``offset``)
    lies inside the arm's reach with ``|sin q2| >= min_abs_sin_q2`` everywhere (module docstring:
    exact or error-bounded for every reference, whatever the horizon)."""
    L1, L2 = float(params.L1), float(params.L2)
    c_max = math.sqrt(max(0.0, 1.0 - min_abs_sin_q2**2))
    rng = ref.radius_squared_range(horizon)
    x0, y0 = ref.at(0.0)[:2]
    start = (x0 + float(offset[0]), y0 + float(offset[1]))
    for rho2, point in ((rng.low, rng.low_point), (rng.high, rng.high_point), (_rho2(start), start)):
        c2 = (rho2 - L1 * L1 - L2 * L2) / (2.0 * L1 * L2)
        shown = [round(float(v), 4) for v in point]
        if abs(c2) > 1.0:
            raise ValueError(f"reference point {shown} is outside the arm's reach (L1={L1}, L2={L2}): "
                             f"its distance from the base is {math.sqrt(max(rho2, 0.0)):.4g} m, the reach "
                             f"is [{abs(L1 - L2):.4g}, {L1 + L2:.4g}] m")
        if abs(c2) > c_max:
            raise ValueError(f"reference point {shown} is too near the singularity: "
                             f"|sin q2| = {math.sqrt(1.0 - c2 * c2):.3g} < {min_abs_sin_q2}")
