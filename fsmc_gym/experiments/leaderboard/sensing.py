"""Which agents keep their rank when the suite senses as hardware does (issue 24 item 1): the overall
rank without the config's ``sensing`` scenarios, the board's rank with them, and each agent's rank on
each of them alone.

The shipped ``sensing`` scenarios are ``measurement_delay`` (every measurement 5 ms late) and
``filtered_velocity`` (no velocity sensor: each velocity the 100 Hz low-passed difference of its
measured position, with that filter's lag and the positions' noise). A law tuned to the lag-free
velocity of the other scenarios, high gain and a narrow boundary layer, can meet its phase margin
there; the rank without them is the answer the suite gave before it had them.

Like :mod:`.sensitivity` this is exact from the per-scenario means alone (nothing is re-run): the
overall score is the mean of the scenario means, so leaving scenarios out only changes which means
are averaged. :func:`sensing_entries` gives the rows, :func:`sensing_sentence` the sentence the board,
its page, the results page and the README print, :func:`sensing_table` the table beside it.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from fsmc_gym.experiments.leaderboard.columns import BoardColumn
from fsmc_gym.experiments.leaderboard.ranking import rank_agents
from fsmc_gym.experiments.leaderboard.sensitivity import overall_ranks, per_scenario_scores
from fsmc_gym.util.tables import markdown_table

__all__ = ["SENSING_INTRO", "sensing_columns", "sensing_entries", "sensing_of", "sensing_sentence", "sensing_table"]

SENSING_INTRO = ("Sensing as hardware does: the overall rank without the sensing scenarios (the suite's answer "
                 "with lag-free velocity sensors and no measurement delay), the rank with them, and the rank on each "
                 "alone (exact from the scenario means; nothing re-run).")
"""The paragraph above :func:`sensing_table` (the board's md and html, the results page)."""


def sensing_entries(table: Sequence[dict], sensing: Sequence[str]) -> list[dict]:
    """One entry per agent in the board's order: its ``rank`` (with every scenario), ``rank_without`` (the
    ``sensing`` scenarios left out), ``keeps`` (the two equal) and ``rank_on`` (``{scenario: rank on
    that scenario alone}``, the board's sensing scenarios in ``sensing``'s order). ``[]`` when the board
    of ``table`` (its aggregated entries) has none of them, or nothing else."""
    per = per_scenario_scores(table)
    scenarios = {s for scores in per.values() for s in scores}
    present = [s for s in sensing if s in scenarios]
    if not present or scenarios <= set(present):
        return []
    full, without = overall_ranks(per), overall_ranks(per, without=present)
    alone = {s: rank_agents({a: scores[s] for a, scores in per.items()}) for s in present}
    return [{"rank": full[a], "agent": a, "rank_without": without[a], "keeps": full[a] == without[a],
             "rank_on": {s: alone[s][a] for s in present}} for a in sorted(full, key=full.get)]


def sensing_sentence(entries: Sequence[dict]) -> str:
    """The one sentence (markdown): how many agents keep their rank with the sensing scenarios in the
    suite, which do, which move (from, to), and the first on each sensing scenario alone."""
    scenarios = list(entries[0]["rank_on"])
    keep = [e["agent"] for e in entries if e["keeps"]]
    moved = [f"{e['agent']} ({e['rank_without']} to {e['rank']})" for e in entries if not e["keeps"]]
    named = " and ".join(f"`{s}`" for s in scenarios)
    firsts = "; ".join(f"on `{s}` alone {min(entries, key=lambda e: e['rank_on'][s])['agent']} ranks first"
                       for s in scenarios)
    kept = f"{len(keep)} of {len(entries)} agents keep their overall rank ({', '.join(keep) or 'none'})"
    moves = f"; {', '.join(moved)} move" if moved else ""
    return f"With {named} in the suite, {kept}{moves}; {firsts}."


def sensing_columns(scenarios: Sequence[str]) -> tuple[BoardColumn, ...]:
    """The table's columns: the rank, the agent, the rank without the sensing ``scenarios``, whether it
    keeps its rank, then the rank on each of them alone (md and html)."""
    def on(s: str) -> BoardColumn:
        return BoardColumn(f"rank on `{s}`", lambda e: str(e["rank_on"][s]), lambda e: e["rank_on"][s])
    return (BoardColumn("rank", lambda e: str(e["rank"]), lambda e: e["rank"]),
            BoardColumn("agent", lambda e: e["agent"], lambda e: e["agent"]),
            BoardColumn("rank without them", lambda e: str(e["rank_without"]), lambda e: e["rank_without"]),
            BoardColumn("keeps its rank", lambda e: "yes" if e["keeps"] else "no", lambda e: int(e["keeps"])),
            *(on(s) for s in scenarios))


def sensing_table(entries: Sequence[dict]) -> str:
    """:func:`sensing_columns` of ``entries`` (markdown)."""
    columns = sensing_columns(list(entries[0]["rank_on"]))
    return markdown_table([c.header for c in columns], [[c.text(e) for c in columns] for e in entries])


def sensing_of(config: Mapping) -> list[str]:
    """The ``sensing`` scenarios of a board's stored config (none in results written before it had them)."""
    return list(config.get("sensing", []))
