"""How much the board's order rests on any one scenario: the overall ranking recomputed with each
scenario left out in turn (a jackknife over the suite's scenarios).

The overall score is the mean over the scenarios of each scenario's mean cell score (:mod:`.ranking`),
so leaving scenario ``s`` out is exact from the per-scenario means alone: no episode is re-run and no
interval is needed to read it. It answers the reviewer's question the intervals do not: *does the
first rank hang on one cell?* A noise-free scenario where one agent tracks to nanometres can add a
whole decade to its mean (issue 24: the paper scenario carried sta-smc-tuned's lead); the board and
the README say so instead of leaving it to be found.

:func:`leave_one_out` gives the ranks without each scenario, :func:`first_rank_dependence` what it means
for the first rank (and every agent's range of ranks), :func:`dependence_sentence` the one sentence the
board, the results page and the README print, and :func:`sensitivity_table` the table beside it.
"""

from __future__ import annotations

import math
from typing import Collection, Mapping, Sequence

from fsmc_gym.experiments.leaderboard.columns import BoardColumn
from fsmc_gym.experiments.leaderboard.ranking import rank_agents
from fsmc_gym.util.tables import markdown_table

__all__ = ["SENSITIVITY_COLUMNS", "SENSITIVITY_INTRO", "dependence_sentence", "first_rank_dependence",
           "leave_one_out", "overall_ranks", "per_scenario_scores", "sensitivity_entries", "sensitivity_table"]


def per_scenario_scores(table: Sequence[dict]) -> dict[str, dict[str, float]]:
    """``{agent: {scenario: score}}`` from the board's aggregated entries (the overall ``"all"`` rows left
    aside): the scenario means the overall score averages."""
    out: dict[str, dict[str, float]] = {}
    for e in table:
        if e["scenario"] != "all":
            out.setdefault(e["agent"], {})[e["scenario"]] = float(e["score"])
    return out


def overall_ranks(per_scenario: Mapping[str, Mapping[str, float]], without: Collection[str] = ()) -> dict[str, int]:
    """``{agent: rank}`` of the overall score (the mean of the scenario means) over the scenarios not in
    ``without`` (:func:`~.ranking.rank_agents`, ties by name)."""
    means = {}
    for agent, scores in per_scenario.items():
        kept = sorted(v for s, v in scores.items() if s not in without)
        means[agent] = math.fsum(kept) / len(kept) if kept else math.nan
    return rank_agents(means)


def leave_one_out(per_scenario: Mapping[str, Mapping[str, float]]) -> dict[str, dict[str, int]]:
    """``{scenario: {agent: overall rank without that scenario}}`` for every scenario of the board
    (sorted by name); the ranks of :func:`~.ranking.rank_agents` (ties by name)."""
    scenarios = sorted({s for scores in per_scenario.values() for s in scores})
    if len(scenarios) < 2:
        raise ValueError(f"leaving one scenario out needs at least two scenarios, the board has {scenarios}")
    return {s: overall_ranks(per_scenario, without=(s,)) for s in scenarios}


def first_rank_dependence(table: Sequence[dict]) -> dict | None:
    """What leaving one scenario out does to the board of ``table`` (its aggregated entries):
    ``first`` (the full board's first), ``hangs_on`` (the scenarios without which another agent ranks
    first, sorted), ``first_without`` (``{scenario: first agent without it}``), ``full`` (the full
    board's ranks), ``without`` (:func:`leave_one_out`'s ranks) and ``rank_range`` (``{agent: (best,
    worst)}`` over the left-out boards). ``None`` for a board of fewer than two scenarios."""
    per = per_scenario_scores(table)
    if len({s for scores in per.values() for s in scores}) < 2:
        return None
    full = overall_ranks(per)
    first = min(full, key=full.get)
    without = leave_one_out(per)
    first_without = {s: min(r, key=r.get) for s, r in without.items()}
    ranges = {a: (min(r[a] for r in without.values()), max(r[a] for r in without.values())) for a in full}
    return {"first": first, "hangs_on": sorted(s for s, a in first_without.items() if a != first),
            "first_without": first_without, "full": full, "without": without, "rank_range": ranges}


def dependence_sentence(dependence: Mapping) -> str:
    """The one sentence on the first rank's dependence (markdown), e.g. "The first rank (a) holds when
    any one of the 19 scenarios is left out." or "... hangs on `paper`: without it, b ranks first."."""
    first, hangs = dependence["first"], dependence["hangs_on"]
    n = len(dependence["first_without"])
    if not hangs:
        return f"The first rank ({first}) holds when any one of the {n} scenarios is left out."
    others = "; ".join(f"without `{s}`, {dependence['first_without'][s]} ranks first" for s in hangs)
    noun = "scenario" if len(hangs) == 1 else "scenarios"
    return (f"The first rank ({first}) hangs on {len(hangs)} {noun} of {n}: {others} "
            "(leaving one scenario out, the scenario means kept).")


SENSITIVITY_INTRO = ("Leaving one scenario out: the overall ranking recomputed without each scenario in turn "
                     "(the mean of the other scenarios' means; exact, nothing re-run). An agent whose range is wide "
                     "owes its place to one scenario.")
"""The paragraph above :func:`sensitivity_table` (the board's md and html)."""

SENSITIVITY_COLUMNS = (
    BoardColumn("rank", lambda e: str(e["rank"]), lambda e: e["rank"]),
    BoardColumn("agent", lambda e: e["agent"], lambda e: e["agent"]),
    BoardColumn("rank with one scenario left out", lambda e: f"[{e['best']}, {e['worst']}]", lambda e: e["worst"]),
    BoardColumn("moved most by leaving out", lambda e: e["furthest"], lambda e: e["furthest"]),
)
"""The columns of the leave-one-scenario-out table (md and html)."""


def sensitivity_entries(dependence: Mapping) -> list[dict]:
    """One entry per agent in the full board's order: its ``rank``, its ``best`` and ``worst`` rank with
    one scenario left out, and the scenario whose removal moves it furthest (``furthest``)."""
    full, ranges = dependence["full"], dependence["rank_range"]
    return [{"rank": full[a], "agent": a, "best": ranges[a][0], "worst": ranges[a][1],
             "furthest": _furthest(dependence, a)} for a in sorted(full, key=full.get)]


def sensitivity_table(dependence: Mapping) -> str:
    """:data:`SENSITIVITY_COLUMNS` of :func:`sensitivity_entries` (markdown)."""
    return markdown_table([c.header for c in SENSITIVITY_COLUMNS],
                          [[c.text(e) for c in SENSITIVITY_COLUMNS] for e in sensitivity_entries(dependence)])


def _furthest(dependence: Mapping, agent: str) -> str:
    """The scenario (the first two by name where several tie) whose removal moves ``agent``'s rank
    furthest, with the rank it then has; "-" when no removal moves it."""
    full = dependence["full"][agent]
    moves = {s: r[agent] for s, r in dependence["without"].items()}
    furthest = max(abs(r - full) for r in moves.values())
    if furthest == 0:
        return "-"
    named = [f"`{s}` (rank {r})" for s, r in sorted(moves.items()) if abs(r - full) == furthest]
    return ", ".join(named[:2]) + (f" and {len(named) - 2} more" if len(named) > 2 else "")
