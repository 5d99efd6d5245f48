"""The leaderboard's aggregation and ranking rule, and the Student t interval it reports.

Ranking (printed in ``leaderboard.md``): agents with terminated episodes rank last; then an agent
whose torques chatter (more than ``chatter_share`` of a joint torque's power above the cut-off
frequency) ranks after every agent that does not -- over all scenarios, by the number of scenarios
in which it chatters; within each group agents rank by mean RMSE. The "all scenarios" means are over
cells, so a scenario run with five seeds weighs five times a deterministic one.

The 95 % interval of a mean is ``t_{0.975, n-1} s / sqrt(n)``; :func:`t_quantile` computes Student's
t quantile from its distribution function, written with the regularized incomplete beta function
(Abramowitz and Stegun 26.7.1 and 26.5.8; the continued fraction by the modified Lentz method), so
no table and no scipy are needed.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from fsmc_gym.experiments.leaderboard.config import LeaderboardConfig

__all__ = ["RANKED_METRICS", "aggregate", "mean_ci", "student_t_cdf", "t_quantile", "t_quantile_975"]

RANKED_METRICS = ("max_abs_error", "max_abs_error_x", "max_abs_error_y", "rmse", "torque_tv_rate_1",
                  "torque_tv_rate_2", "hf_power_share_1", "hf_power_share_2", "saturated_share", "episode_return",
                  "predict_us")
"""The registered metrics (:data:`fsmc_gym.metrics.METRICS`) the board averages per (scenario, agent)."""


# ----------------------------------------------------------------------------- Student t
def _beta_continued_fraction(a: float, b: float, x: float) -> float:
    """The continued fraction of the incomplete beta function (A&S 26.5.8), modified Lentz."""
    tiny, eps = 1e-300, 1e-15
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 10_000):
        m2 = 2 * m
        even = m * (b - m) * x / ((qam + m2) * (a + m2))
        odd = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        for numerator in (even, odd):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < eps:
            return h
    raise ArithmeticError(f"incomplete beta continued fraction did not converge (a={a}, b={b}, x={x})")


def _regularized_beta(a: float, b: float, x: float) -> float:
    """``I_x(a, b)``, the regularized incomplete beta function, for ``0 <= x <= 1``."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    log_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(log_front) * _beta_continued_fraction(a, b, x) / a
    return 1.0 - math.exp(log_front) * _beta_continued_fraction(b, a, 1.0 - x) / b


def student_t_cdf(t: float, dof: float) -> float:
    """``P(T <= t)`` for Student's t with ``dof`` degrees of freedom (A&S 26.7.1)."""
    if dof <= 0:
        raise ValueError(f"Student t: dof must be positive, got {dof!r}")
    tail = 0.5 * _regularized_beta(dof / 2.0, 0.5, dof / (dof + t * t))
    return 1.0 - tail if t >= 0 else tail


def t_quantile(p: float, dof: float) -> float:
    """The ``p`` quantile of Student's t with ``dof`` degrees of freedom (bisection on the CDF)."""
    if not 0.0 < p < 1.0:
        raise ValueError(f"Student t: p must lie in (0, 1), got {p!r}")
    if p < 0.5:
        return -t_quantile(1.0 - p, dof)
    lo, hi = 0.0, 1.0
    while student_t_cdf(hi, dof) < p:
        lo, hi = hi, 2.0 * hi
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if student_t_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * hi:
            break
    return 0.5 * (lo + hi)


def t_quantile_975(dof: int) -> float:
    """Student's t 97.5 % quantile (two-sided 95 %) for ``dof`` degrees of freedom."""
    return t_quantile(0.975, dof)


def mean_ci(values: Sequence[float | None]) -> tuple[float, float]:
    """Mean and the half-width of its 95 % confidence interval (0 for one value; NaN for none)."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return float("nan"), float("nan")
    if v.size == 1:
        return float(v[0]), 0.0
    return float(v.mean()), float(t_quantile_975(v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))


# ----------------------------------------------------------------------------- the table
def aggregate(rows: list[dict], cfg: LeaderboardConfig | Mapping[str, Any]) -> list[dict]:
    """One entry per (scenario, agent) and per agent over all scenarios (scenario ``"all"``), ranked.

    Of ``cfg`` (a :class:`~.config.LeaderboardConfig`, or a mapping with these keys) it reads only
    ``scenarios`` (the order of the tables) and ``chatter_share``."""
    scenarios, chatter_share = (cfg["scenarios"], cfg["chatter_share"]) if isinstance(cfg, Mapping) \
        else (cfg.scenarios, cfg.chatter_share)
    table = []
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["agent"]), []).append(r)
        groups.setdefault(("all", r["agent"]), []).append(r)
    for (scenario, agent), rs in groups.items():
        entry = {"scenario": scenario, "agent": agent, "episodes": len(rs),
                 "terminated": sum(bool(r.get("terminated")) for r in rs)}
        for m in RANKED_METRICS:
            entry[m], entry[m + "_ci"] = mean_ci([r.get(m) for r in rs])
        hf = max(entry["hf_power_share_1"], entry["hf_power_share_2"])
        entry["chatters"] = bool(hf > chatter_share)
        entry["chatters_in"] = [scenario] if entry["chatters"] else []
        table.append(entry)
    for e in table:  # over all scenarios: chattering counts in each scenario, not on the average
        if e["scenario"] == "all":
            e["chatters_in"] = [s["scenario"] for s in table
                                if s["agent"] == e["agent"] and s["scenario"] != "all" and s["chatters"]]
            e["chatters"] = bool(e["chatters_in"])
    order = {name: i for i, name in enumerate(["all", *scenarios])}
    table.sort(key=lambda e: (order[e["scenario"]], e["terminated"] > 0, len(e["chatters_in"]),
                              e["rmse"] if math.isfinite(e["rmse"]) else math.inf))
    rank: dict[str, int] = {}
    for e in table:
        rank[e["scenario"]] = rank.get(e["scenario"], 0) + 1
        e["rank"] = rank[e["scenario"]]
    return table
