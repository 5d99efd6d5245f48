"""Two kinds of interval on the board's adjacent orders, and Holm's correction over them (issue 24 item 5).

The overall row's intervals (:mod:`.intervals`) resample the scenarios and, within each, the seeds:
they ask whether an order would hold on *another suite like this one*. That reading treats the 19
scenarios as a random sample of the questions one could ask, which they are not (they were written
by hand, and many are near duplicates, :mod:`.redundancy`). A reviewer also wants the other reading:
whether the order holds *on this suite*, given that each stochastic scenario ran a few seeds. The two
kinds of interval, side by side, for every pair of agents adjacent in the board's order:

* **across-suite**: the overall row's two-stage paired bootstrap (scenarios, then seeds within
  each); the board's own "to next" interval;
* **on-suite**: the seeds resampled within each scenario, the scenarios fixed (a stratified
  bootstrap, :func:`.intervals.bootstrap_seeds_only`). A deterministic scenario has one episode and
  adds no spread.

The board reads its 16 adjacent intervals together, so each kind gets **Holm's step-down correction**
over them (family-wise error 5 %). A comparison's two-sided bootstrap p-value is
``p = min(1, 2 min(#(d <= 0) + 1, #(d >= 0) + 1) / (B + 1))`` over the ``B`` resampled differences
``d``. Sorted ascending, the ``i``-th of ``K`` gets ``p_holm(i) = max_{j <= i} min(1, (K - j + 1) p(j))``.
An order is **resolved** under a kind where its Holm-adjusted p-value is below 0.05. The smallest
p-value of ``B = 2000`` resamples is 1/2001, so ``K = 16`` comparisons can all be resolved.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from fsmc_gym.experiments.leaderboard.ablations import ranked_rows
from fsmc_gym.experiments.leaderboard.columns import BoardColumn
from fsmc_gym.experiments.leaderboard.config import LeaderboardConfig
from fsmc_gym.experiments.leaderboard.intervals import CONFIDENCE, bootstrap_overall, bootstrap_seeds_only, \
    paired_scores
from fsmc_gym.experiments.leaderboard.score import CHATTERING_WEIGHT, DAC_BITS
from fsmc_gym.util.tables import markdown_table

__all__ = ["ALPHA", "CLAIMED_ORDERS", "COMPARISON_COLUMNS", "COMPARISONS_INTRO", "KINDS", "adjacent_comparisons",
           "board_comparisons", "board_order", "bootstrap_p_value", "claims_sentence", "comparisons",
           "comparisons_sentence", "comparisons_table", "holm"]

ALPHA = 0.05
"""The family-wise error rate of Holm's correction over the adjacent comparisons."""
KINDS = ("across", "on")
"""The two kinds of interval: across-suite (scenarios and seeds resampled), on-suite (seeds only)."""
CLAIMED_ORDERS = (("ismc-tuned", "fsmc-tuned"), ("sta-smc-tuned", "fsmc-tuned"), ("sta-smc", "fsmc"), ("fsmc", "smc"),
                  ("fsmc", "bl-smc-wide"), ("bl-smc-matched", "fsmc"), ("ppo-residual", "fsmc"), ("ismc-tuned", "pi-s"),
                  ("ismc", "ppo"), ("fsmc", "ctc"), ("ismc", "ctc-tuned"))
"""The orders the README states in words (one family for Holm's correction): the shipped results carry
their comparisons (``claims``), and the docs build fails when one of them no longer holds under both
kinds of interval (:func:`.results_page.readme_mismatches`)."""
COMPARISONS_INTRO = (
    "**Two kinds of interval, Holm-corrected.** For each pair of agents adjacent in the board's order: the "
    "difference with its 95 % interval *across suites* (scenarios and seeds resampled: the overall row's) and "
    "*on this suite* (seeds resampled within each scenario, scenarios fixed), and each kind's Holm-adjusted "
    "p-value over all the adjacent pairs (family-wise 5 %). \"Both\" = the order holds under both kinds.")


def bootstrap_p_value(diffs: np.ndarray) -> float:
    """The two-sided bootstrap p-value of "the difference is 0" from resampled differences (module docstring)."""
    diffs = np.asarray(diffs, dtype=float)
    below, above = int(np.sum(diffs <= 0.0)), int(np.sum(diffs >= 0.0))
    return float(min(1.0, 2.0 * (min(below, above) + 1) / (diffs.size + 1)))


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values, in the order given (module docstring)."""
    p = np.asarray(p_values, dtype=float)
    k = p.size
    order = np.argsort(p, kind="stable")
    adjusted = np.empty(k)
    running = 0.0
    for i, j in enumerate(order):
        running = max(running, min(1.0, (k - i) * p[j]))
        adjusted[j] = running
    return adjusted.tolist()


def comparisons(rows: Sequence[dict], pairs: Sequence[tuple[str, str]], weight: float = CHATTERING_WEIGHT,
                bits: int = DAC_BITS) -> list[dict]:
    """One entry per ``(agent, next)`` of ``pairs``, Holm-corrected over ``pairs`` as one family:
    ``agent``, ``next``, ``diff`` (the agent's score minus the next's), per kind of :data:`KINDS` the
    95 % interval (``<kind>_low``/``<kind>_high``), the p-value (``<kind>_p``), the Holm-adjusted one
    (``<kind>_holm``) and ``<kind>_resolved``; and ``both`` (resolved under both kinds)."""
    named = {a for pair in pairs for a in pair}
    agents, _, matrices = paired_scores([r for r in rows if r["agent"] in named], weight, bits)
    point = np.mean([m.mean(axis=1) for m in matrices], axis=0)
    boots = {"across": bootstrap_overall(matrices), "on": bootstrap_seeds_only(matrices)}
    tail = 100 * (1 - CONFIDENCE) / 2
    entries = []
    for a, b in pairs:
        i, j = agents.index(a), agents.index(b)
        entry = {"agent": a, "next": b, "diff": float(point[i] - point[j])}
        for kind, boot in boots.items():
            d = boot[:, i] - boot[:, j]
            lo, hi = np.percentile(d, [tail, 100 - tail])
            entry.update({f"{kind}_low": float(lo), f"{kind}_high": float(hi), f"{kind}_p": bootstrap_p_value(d)})
        entries.append(entry)
    for kind in KINDS:
        for entry, adjusted in zip(entries, holm([e[f"{kind}_p"] for e in entries])):
            entry[f"{kind}_holm"] = adjusted
            entry[f"{kind}_resolved"] = adjusted < ALPHA
    for entry in entries:
        entry["both"] = entry["across_resolved"] and entry["on_resolved"]
    return entries


def adjacent_comparisons(rows: Sequence[dict], order: Sequence[str], weight: float = CHATTERING_WEIGHT,
                         bits: int = DAC_BITS) -> list[dict]:
    """:func:`comparisons` of every pair adjacent in ``order`` (the board's agents by rank), one family."""
    return comparisons(rows, list(zip(order, order[1:])), weight, bits)


def board_order(table: Sequence[dict]) -> list[str]:
    """The ranked agents of the board's aggregated ``table``, by their overall rank."""
    return [e["agent"] for e in sorted((e for e in table if e["scenario"] == "all"), key=lambda e: e["rank"])]


def board_comparisons(cfg: LeaderboardConfig, rows: Sequence[dict], table: Sequence[dict]) -> list[dict]:
    """The adjacent orders of a board (its config, every cell, its aggregated table) under both kinds of
    interval: none where fewer than two agents rank or the grid is not paired (the overall row says why)."""
    order = board_order(table)
    if len(order) < 2:
        return []
    try:
        return adjacent_comparisons(ranked_rows(rows, cfg), order, cfg.chattering_weight, cfg.dac_bits)
    except ValueError:
        return []


def _interval(kind: str):
    def text(e: dict) -> str:
        mark = "" if e[f"{kind}_resolved"] else " (tie)"
        return f"[{e[f'{kind}_low']:+.3f}, {e[f'{kind}_high']:+.3f}], p_Holm {e[f'{kind}_holm']:.3g}{mark}"
    return text


def _verdict(e: dict) -> str:
    if e["both"]:
        return "both"
    if e["across_resolved"] or e["on_resolved"]:
        return "across-suite only" if e["across_resolved"] else "on-suite only"
    return "neither"


COMPARISON_COLUMNS = (
    BoardColumn("order", lambda e: f"{e['agent']} > {e['next']}", lambda e: e["agent"]),
    BoardColumn("difference", lambda e: f"{e['diff']:+.3f}", lambda e: e["diff"]),
    BoardColumn("across suites [95 %]", _interval("across"), lambda e: e["across_holm"]),
    BoardColumn("on this suite [95 %]", _interval("on"), lambda e: e["on_holm"]),
    BoardColumn("holds under", _verdict, _verdict),
)
"""The comparisons' table (md and html)."""


def comparisons_table(entries: Sequence[dict]) -> str:
    """The adjacent comparisons as a markdown table (:data:`COMPARISON_COLUMNS`)."""
    return markdown_table([c.header for c in COMPARISON_COLUMNS],
                          [[c.text(e) for c in COMPARISON_COLUMNS] for e in entries])


def claims_sentence(entries: Sequence[dict]) -> str:
    """What the README's claimed orders (:data:`CLAIMED_ORDERS`) do under both kinds of interval."""
    held = [e for e in entries if e["both"]]
    text = (f"{len(held)} of the {len(entries)} orders this README states hold under both kinds of interval, "
            f"Holm-corrected over the {len(entries)}")
    failed = [f"{e['agent']} > {e['next']}" for e in entries if not e["both"]]
    return text + (f"; not: {', '.join(failed)}." if failed else ".")


def comparisons_sentence(entries: Sequence[dict]) -> str:
    """How many adjacent orders hold under each kind of interval, Holm-corrected: the one sentence the
    board, the results page and the README print."""
    k = len(entries)
    both = [e for e in entries if e["both"]]
    on_only = [e for e in entries if e["on_resolved"] and not e["across_resolved"]]
    across_only = [e for e in entries if e["across_resolved"] and not e["on_resolved"]]
    text = (f"Of the {k} adjacent orders, {len(both)} hold under both kinds of interval, Holm-corrected over the "
            f"{k} (family-wise {ALPHA:.0%}): " + (", ".join(f"{e['agent']} > {e['next']}" for e in both) or "none"))
    text += f"; {len(on_only)} more hold on this suite only (seeds resampled, scenarios fixed)"
    if across_only:
        text += f" and {len(across_only)} across suites only"
    return text + "."
