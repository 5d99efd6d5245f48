"""The board's score: the env's own per-step tracking and chattering reward terms, averaged.

Per cell (one episode) over the metric window (steps with ``t_k >= settle_time``, :func:`fsmc_gym.metrics.settle_window`)
of a full episode, ``N`` steps:

    tracking_term   = (1/N) sum_k exp(-|e_k| / error_scale)                 (the env's tracking term)
    chattering_term = (1/N) sum_k tanh(|u_k - u_k-1| / torque_rate_scale)   (the env's chattering term)
    penalty_term    = termination_penalty / N   if the episode terminated, else 0
    score           = tracking_weight * tracking_term - chattering_weight * chattering_term - penalty_term

The terms are those the env computed and returned at every step (``EpisodeRecord.tracking`` and
``.chattering``), with the scenario's ``reward`` weights and scales, so an agent is scored on exactly
what a learned agent is rewarded for. **A terminated episode** is penalized through the score, not by
a separate rule: the window steps it did not live are scored as the worst step there is (tracking
term 0, chattering term 1, i.e. ``-chattering_weight`` each) and the env's termination penalty is
added once, spread over the ``N`` steps.

**The scales** (``RewardConfig`` defaults in :mod:`fsmc_gym.scenario`, ``configs/scenarios/paper.yaml``)
were calibrated on the board's agents (ctc ... ppo-residual, 10 s episodes on paper, measurement_noise,
heavy_disturbance, figure_eight and randomized; ``/tmp`` script described in the leaderboard README
section). The agents span ``|e|`` from 9 µm (ppo, paper) to 6 mm (ctc, heavy_disturbance) and the
per-step torque change ``|du|`` from 0.02-0.05 N m (every smooth agent: the reference torque's own
change), through 2.5-50 N m (noise-driven: ctc 2.5, fsmc 11, ppo 44, bl-smc-mid 50, medians) to
340-800 N m (discontinuous SMC, at most ``2 u_max``).

* ``error_scale = 1 mm`` (was 5 mm). ``exp(-x/s)`` resolves best (its slope per decade, ``(x/s) e^{-x/s}``,
  peaks) at ``x = s``: 1 mm lies inside the span, 10 µm and 100 µm now differ by 0.085 (0.018 at 5 mm),
  1 mm reads 0.37 and the worst agent of the suite (6 mm) 0.0025 -- the only reading near the floor,
  of an agent 80x worse than the best on that scenario.
* ``torque_rate_scale = 300 N m`` (was 10 N m, where ``tanh`` reads 0.76 at 10 N m and every
  noise-driven agent sat near 1 with the bang-bang ones). At 300 N m the term reads 1e-4 for smooth
  agents, 0.008 for ctc under noise, 0.04 for fsmc, 0.15 for ppo and bl-smc-mid and 0.86 at smc's
  median switching step: the noise-driven range (2.5-50 N m) is in the linear part of ``tanh`` and
  only a full ``2 u_max`` switch (800 N m, 0.99) approaches 1.

The weights stay the env's (tracking 1, chattering 0.1); :func:`cell_score` takes a factor on the
chattering weight for the board's sensitivity line (halved and doubled).
"""

from __future__ import annotations

import math

import numpy as np

from fsmc_gym.metrics import EpisodeRecord, settle_window
from fsmc_gym.scenario import Scenario

__all__ = ["SCORE_TERMS", "cell_score", "full_window_steps", "score_terms"]

SCORE_TERMS = ("score", "tracking_term", "chattering_term", "penalty_term", "tracking_weight", "chattering_weight")
"""The keys :func:`score_terms` adds to a cell's row."""


def full_window_steps(sc: Scenario) -> int:
    """``N``: the number of window steps of an episode that runs to the horizon."""
    n = int(round(sc.horizon / sc.control_period))
    return int(settle_window(np.arange(n + 1) * sc.control_period, sc.settle_time).sum())


def score_terms(rec: EpisodeRecord, sc: Scenario) -> dict:
    """The module docstring's terms and score of one recorded episode of scenario ``sc``."""
    window = settle_window(rec.t, sc.settle_time)
    n_full = max(full_window_steps(sc), 1)
    lived = int(window.sum())
    missing = max(n_full - lived, 0) if rec.terminated else 0
    tracking = math.fsum(np.asarray(rec.tracking, dtype=float)[window]) / n_full
    chattering = (math.fsum(np.asarray(rec.chattering, dtype=float)[window]) + missing) / n_full
    penalty = float(sc.reward.termination_penalty) / n_full if rec.terminated else 0.0
    terms = {"tracking_term": tracking, "chattering_term": chattering, "penalty_term": penalty,
             "tracking_weight": float(sc.reward.tracking_weight),
             "chattering_weight": float(sc.reward.chattering_weight)}
    return {"score": cell_score(terms), **terms}


def cell_score(row: dict, chattering_factor: float = 1.0) -> float:
    """``w_t T - f w_c C - P`` of a row holding :data:`SCORE_TERMS` (``f``: ``chattering_factor``)."""
    return (row["tracking_weight"] * row["tracking_term"]
            - chattering_factor * row["chattering_weight"] * row["chattering_term"] - row["penalty_term"])
