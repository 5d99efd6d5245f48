"""Aggregate statistics over training runs, as rliable defines them (Agarwal et al., *Deep
Reinforcement Learning at the Edge of the Statistical Precipice*, NeurIPS 2021).

The ``rliable`` package is a source archive with heavy dependencies (arch, seaborn, ...), so its two
measures the board uses are written here from the paper's definitions, matching its code
(``rliable.metrics.aggregate_iqm``, ``rliable.library.get_interval_estimates``):

- **interquartile mean (IQM)**: the mean of the middle 50 % of all scores pooled over runs and
  tasks, ``scipy.stats.trim_mean(scores, 0.25, axis=None)``: sort the ``n`` scores, drop
  ``floor(n / 4)`` from each end, average the rest. Robust to a few outlying runs, yet less
  variable than the median.
- **stratified bootstrap confidence interval**: resample the runs *within each task*
  (with replacement, as many as the task has), recompute the aggregate, repeat; the interval is the
  percentile interval of the bootstrap aggregates (rliable: ``arch``'s ``StratifiedBootstrap``,
  ``method="percentile"``). Stratifying keeps every task's weight fixed: a bootstrap sample never
  swaps one scenario's runs for another's.

``scores`` is an array ``(runs, tasks)``: one row per training seed, one column per scenario.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

__all__ = ["interquartile_mean", "stratified_bootstrap_ci"]


def _matrix(scores) -> np.ndarray:
    a = np.asarray(scores, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.size == 0:
        raise ValueError(f"scores must be a non-empty (runs, tasks) array, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("scores must be finite")
    return a


def interquartile_mean(scores) -> float:
    """The IQM of all ``scores`` pooled (module docstring): ``floor(n/4)`` dropped at each end."""
    x = np.sort(_matrix(scores), axis=None)
    cut = int(0.25 * x.size)
    return float(x[cut:x.size - cut].mean())


def stratified_bootstrap_ci(scores, aggregate: Callable[[np.ndarray], float] = interquartile_mean,
                            reps: int = 2000, confidence: float = 0.95, seed: int = 0) -> tuple[float, float]:
    """The percentile interval of ``aggregate`` over ``reps`` stratified bootstrap resamples of
    ``scores`` ``(runs, tasks)``: each task's runs resampled with replacement on their own."""
    a = _matrix(scores)
    if not (isinstance(reps, int) and reps >= 1):
        raise ValueError(f"reps must be a positive integer, got {reps!r}")
    if not (0 < confidence < 1 and math.isfinite(confidence)):
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
    rng = np.random.default_rng(seed)
    runs, tasks = a.shape
    columns = np.arange(tasks)
    stats = np.empty(reps)
    for r in range(reps):
        rows = rng.integers(0, runs, size=(runs, tasks))
        stats[r] = aggregate(a[rows, columns])
    tail = 100 * (1 - confidence) / 2
    lo, hi = np.percentile(stats, [tail, 100 - tail])
    return float(lo), float(hi)
