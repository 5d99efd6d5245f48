"""The Pareto verdict per scenario class (issue 24 item 4): tracking against chattering, with no weight.

The score weighs decades of tracking error against HF torque with one weight ``w``. The Pareto front
needs none: an agent is on a class's front when no other agent tracks at least as well *and* chatters
at most as much over the class, and strictly better on one of the two. The config's ``classes:`` groups
the test scenarios by what they vary (the reference, the disturbance, the sensing, the drives and the
model). ``paper``, the reproduction case, is in none. Over a class, an agent's point is its mean
tracking decades ``-log10(RMSE / 1 mm)`` and its mean chattering term ``max(HF torque, floor) /
torque limit`` over the class's scenarios. Both are means of the scenario means, so a class of several
scenarios weighs them alike, as the overall score does. The term is per each scenario's torque limit,
so ``torque_limited``'s 220 N m counts as the drive it has. Exact from the scenario entries: nothing
is re-run.

:func:`class_fronts` gives the fronts, :func:`fronts_sentence` the sentence the board, its page and
the results page print, :func:`fronts_table` the table beside it.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

from fsmc_gym.experiments.leaderboard.columns import BoardColumn
from fsmc_gym.experiments.leaderboard.ranking import dominated_by
from fsmc_gym.util.tables import markdown_table

__all__ = ["CLASSES_INTRO", "FRONT_COLUMNS", "class_fronts", "fronts_sentence", "fronts_table"]

CLASSES_INTRO = ("The Pareto front per scenario class: over each class's scenarios, an agent's mean tracking decades "
                 "against its mean chattering term (HF torque, floored, per torque limit). An agent is on the front when "
                 "no other agent is at least as good on both and better on one: no weight decides it.")
"""The paragraph above :func:`fronts_table` (the board's md and html, the results page)."""


def _mean(values: Sequence[float]) -> float:
    kept = sorted(v for v in values if math.isfinite(v))
    return math.fsum(kept) / len(kept) if kept else math.nan


def class_fronts(table: Sequence[dict], classes: Mapping[str, Sequence[str]], weight: float) -> list[dict]:
    """One entry per class of ``classes`` with scenarios on the board of ``table`` (its aggregated
    entries): ``class``, ``scenarios`` (those on the board), ``front`` (the agents on its Pareto front,
    best tracking first) and ``points`` (``{agent: (tracking decades, chattering term)}``). The
    chattering term is read off the entries' ``chattering_decades / weight``, so ``weight`` (the
    board's) must be positive; ``[]`` otherwise."""
    if not weight > 0:
        return []
    by = {(e["scenario"], e["agent"]): e for e in table if e["scenario"] != "all"}
    agents = sorted({a for _, a in by})
    out = []
    for name, members in classes.items():
        present = [s for s in members if any((s, a) in by for a in agents)]
        if not present:
            continue
        points = {a: (_mean([by[s, a]["tracking_decades"] for s in present if (s, a) in by]),
                      _mean([by[s, a]["chattering_decades"] / weight for s in present if (s, a) in by]))
                  for a in agents}
        dominated = dominated_by([{"agent": a, "lack": -t if math.isfinite(t) else math.inf, "chatter": c}
                                  for a, (t, c) in points.items()], axes=("lack", "chatter"))
        front = sorted((a for a in agents if not dominated[a]), key=lambda a: -points[a][0])
        out.append({"class": name, "scenarios": present, "front": front, "points": points})
    return out


def fronts_sentence(fronts: Sequence[dict]) -> str:
    """The one sentence (markdown): the agents on the front of every class, and each class's front."""
    every = sorted(set.intersection(*(set(f["front"]) for f in fronts))) if fronts else []
    each = "; ".join(f"{f['class']}: {', '.join(f['front'])}" for f in fronts)
    lead = (f"On the front of all {len(fronts)} scenario classes: {', '.join(every)}." if every
            else f"No agent is on the front of all {len(fronts)} scenario classes.")
    return f"{lead} The fronts, best tracking first: {each}."


FRONT_COLUMNS = (
    BoardColumn("class", lambda f: f["class"], lambda f: f["class"]),
    BoardColumn("scenarios", lambda f: ", ".join(f"`{s}`" for s in f["scenarios"]), lambda f: len(f["scenarios"])),
    BoardColumn("Pareto front (tracking decades, chattering term)", lambda f: ", ".join(
        f"{a} ({f['points'][a][0]:.2f}, {f['points'][a][1]:.2g})" for a in f["front"]), lambda f: len(f["front"])),
)
"""The columns of the per-class fronts' table (md and html)."""


def fronts_table(fronts: Sequence[dict]) -> str:
    """:data:`FRONT_COLUMNS` of ``fronts`` (markdown)."""
    return markdown_table([c.header for c in FRONT_COLUMNS], [[c.text(f) for c in FRONT_COLUMNS] for f in fronts])
