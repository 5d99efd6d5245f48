"""The docs' results page and the README's table, written from the shipped results (:mod:`.results`).

:func:`results_markdown` is the page ``results.md`` of the documentation site (``tools/docs_hooks.py``
writes it at every build, with the figure of :func:`.plots.paper_figure`); :func:`ranking_row` is one
row of the overall table, the README's rows included: :func:`readme_mismatches` lists the README rows
that differ from the shipped results (and a missing or stale sentence on the first rank with one scenario
left out, :mod:`.sensitivity`), and the docs build fails on any.
"""

from __future__ import annotations

import re
from typing import Sequence

from fsmc_gym.evaluation.metrics import METRICS
from fsmc_gym.experiments.leaderboard.ablations import ABLATIONS_INTRO, ablation_table
from fsmc_gym.experiments.leaderboard.crossings import crossing_sentence, crossing_table, crossing_weights
from fsmc_gym.experiments.leaderboard.multiplicity import COMPARISONS_INTRO, claims_sentence, comparisons_sentence, \
    comparisons_table
from fsmc_gym.experiments.leaderboard.redundancy import participation, participation_sentence
from fsmc_gym.experiments.leaderboard.results import overall
from fsmc_gym.experiments.leaderboard.classes import CLASSES_INTRO, class_fronts, fronts_sentence, fronts_table
from fsmc_gym.experiments.leaderboard.sensing import SENSING_INTRO, sensing_entries, sensing_of, sensing_sentence, \
    sensing_table
from fsmc_gym.experiments.leaderboard.sensitivity import SENSITIVITY_INTRO, dependence_sentence, \
    first_rank_dependence, sensitivity_table

__all__ = ["RANKING_HEADER", "readme_mismatches", "ranking_row", "results_markdown", "scenario_table"]

RANKING_HEADER = ("| rank | agent | score [95 % CI] | rank 90 % | to the next | RMSE [mm] | HF torque [N m] |\n"
                  "|---|---|---|---|---|---|---|")
FOLLOWED = ("fsmc", "smc", "ppo")
"""The agents the per-scenario table follows beside each scenario's first three: the paper's fuzzy SMC, its
classic SMC and the learned PPO."""


def ranking_row(e: dict) -> str:
    """One overall entry as a row of :data:`RANKING_HEADER`."""
    if e.get("next") is None:
        to_next = "(last)"
    else:
        diff = f"{e['diff']:+.3f} [{e['diff_low']:+.3f}, {e['diff_high']:+.3f}]"
        to_next = f"{'tie with' if e['tie'] else 'above'} {e['next']}, {diff}"
    rmse = e["rmse"] * METRICS["rmse"].scale()
    return (f"| {e['rank']} | {e['agent']} | {e['score']:.3f} [{e['ci_low']:.3f}, {e['ci_high']:.3f}] | "
            f"[{e['rank_low']}, {e['rank_high']}] | {to_next} | {rmse:.3f} | {e['hf_torque_rms']:.1f} |")


def _cell(e: dict | None) -> str:
    return "-" if e is None else f"{e['agent']} ({e['score']:.2f})"


def scenario_table(results: dict, followed: Sequence[str] = FOLLOWED) -> str:
    """Per test scenario: its first three agents with their scores, then the rank and score of each of
    ``followed`` (markdown)."""
    by: dict[str, list[dict]] = {}
    for e in results["table"]:
        by.setdefault(e["scenario"], []).append(e)
    lines = ["| scenario | 1st | 2nd | 3rd | " + " | ".join(followed) + " |",
             "|---|---|---|---|" + "---|" * len(followed)]
    for scenario in results["config"]["scenarios"]:
        ranked = sorted(by.get(scenario, []), key=lambda e: e["rank"])
        top = [ranked[i] if i < len(ranked) else None for i in range(3)]
        mine = {e["agent"]: e for e in ranked}
        follow = [f"#{mine[a]['rank']} ({mine[a]['score']:.2f})" if a in mine else "-" for a in followed]
        lines.append(f"| `{scenario}` | " + " | ".join(_cell(e) for e in top) + " | " + " | ".join(follow) + " |")
    return "\n".join(lines)


def results_markdown(results: dict, figure: str, current_agents: Sequence[str] = ()) -> str:
    """The results page: where the numbers come from, the overall ranking, the figure (``figure``: its
    path relative to the page), the per-scenario table; ``current_agents``: the shipped config's agents
    now, those not in the results named (the board has not been run with them yet)."""
    cfg, stamp = results["config"], results["stamp"]
    entries = overall(results)
    agents = [e["agent"] for e in entries]
    lines = [
        "# Results", "",
        f"The full test board: {len(agents)} agents on the {len(cfg['scenarios'])} scenarios of the test split, "
        f"{results['episodes']} episodes of 10 s (5 seeds each for the stochastic scenarios, from seed "
        f"{cfg['seeds'][0]}), backend `{cfg['backend']}`; fsmc-gym {stamp['version']}, configs hash "
        f"`{stamp['config_hash']}`. The numbers are the package's `fsmc_gym/results/board.json`, written from a "
        "full `fsmc-gym leaderboard` run by `python -m fsmc_gym.experiments.leaderboard.results OUT`; this page "
        "is written from that file at every docs build, which fails when the file's checksum does not match or "
        "the README's table differs from it. How to read the columns: [The board](board.md).", ""]
    dependence = first_rank_dependence(results["table"])
    sensing = sensing_entries(results["table"], sensing_of(cfg))
    weight = cfg["chattering_weight"]
    fronts = class_fronts(results["table"], cfg.get("classes", {}), weight)
    crossings = crossing_weights(results["table"], weight)
    ablations = [e["agent"] for e in results.get("ablations", [])]  # on the board, apart from the ranking
    absent = [a for a in current_agents if a not in agents and a not in ablations]
    if absent:
        lines += [f"!!! note \"Not on this board yet\"\n    {', '.join(f'`{a}`' for a in absent)} joined the shipped "
                  "board's agents after this run; run the full board and ship its results to rank them.", ""]
    lines += ["## The ranking", "",
              "Score in decades of tracking error (`-log10(RMSE / 1 mm) - 10 x HF torque / torque limit`), the mean "
              "over the scenarios; its paired bootstrap 95 % interval, the 5th-95th percentile of the rank, and the "
              "difference to the next agent with its interval (**tie** where it includes 0).", "",
              RANKING_HEADER, *(ranking_row(e) for e in entries), "",
              "## Leaving one scenario out", "", SENSITIVITY_INTRO, "", dependence_sentence(dependence), "",
              sensitivity_table(dependence), "",
              *(["## Sensing as hardware does", "", SENSING_INTRO, "", sensing_sentence(sensing), "",
                 sensing_table(sensing), ""] if sensing else []),
              *(["## The Pareto front per scenario class", "", CLASSES_INTRO, "", fronts_sentence(fronts), "",
                 fronts_table(fronts), ""] if fronts else []),
              *(["## Two kinds of interval, Holm-corrected", "", COMPARISONS_INTRO, "",
                 comparisons_sentence(results["comparisons"]), "", comparisons_table(results["comparisons"]), "",
                 "The orders the README states in words, one family for Holm's correction: "
                 + claims_sentence(results["claims"]), "", comparisons_table(results["claims"]), ""]
                if results.get("comparisons") else []),
              "## Where the weight swaps two agents", "",
              crossing_sentence(crossings, weight), "", crossing_table(crossings), "",
              "## How many questions the suite asks", "", participation_sentence(participation(results["table"])),
              "(The participation ratio of the scenario-correlation matrix over the agents' scenario scores, "
              "`fsmc_gym.experiments.leaderboard.redundancy`: near-duplicate scenarios make the scenario bootstrap's "
              "intervals wider than the suite's distinct questions justify.)", "",
              *(["## Ablations", "", ABLATIONS_INTRO, "", ablation_table(results["ablations"]), ""]
                if results.get("ablations") else []),
              "## Tracking against chattering", "",
              f"![The overall RMSE against the floored HF torque of every agent]({figure})", "",
              "Every agent in its own colour (the legend, by rank); the first three and fsmc, smc and ppo labelled, "
              "each label where it covers no other label and no point. Vector graphics (SVG), fit for a paper.",
              "", "## Per scenario", "",
              "Each test scenario's first three agents (score), and the rank (score) there of the paper's fuzzy SMC, "
              "its classic SMC and PPO.", "", scenario_table(results), ""]
    return "\n".join(lines)


_ROW = re.compile(r"^\| (\d+) \| ([^|]+?) \|.*\|$")


def _required_sentences(results: dict) -> list[tuple[str, str]]:
    """``(what it says, the sentence)`` for each reading of the shipped results the README must carry
    word for word: the first rank with one scenario left out, the pairs the weight orders, the
    participation ratio, who keeps its rank with the sensing scenarios and the Pareto front per scenario
    class (where the results have them) and, where the results hold them, the orders under both kinds of interval."""
    table, weight = results["table"], results["config"]["chattering_weight"]
    found = [("what the shipped results say of the first rank with one scenario left out",
              dependence_sentence(first_rank_dependence(table))),
             ("which adjacent pairs the weight orders", crossing_sentence(crossing_weights(table, weight), weight)),
             ("the shipped results' participation ratio", participation_sentence(participation(table)))]
    sensing = sensing_entries(table, sensing_of(results["config"]))
    if sensing:
        found.append(("which agents keep their rank with the sensing scenarios", sensing_sentence(sensing)))
    fronts = class_fronts(table, results["config"].get("classes", {}), weight)
    if fronts:
        found.append(("the Pareto front per scenario class", fronts_sentence(fronts)))
    if results.get("comparisons"):
        what = "what the shipped results say of its orders under both kinds of interval"
        found += [(what, comparisons_sentence(results["comparisons"])), (what, claims_sentence(results["claims"]))]
    return found


def readme_mismatches(readme: str, results: dict) -> list[str]:
    """The rows of the README's board table (after its :data:`RANKING_HEADER`) that are not the shipped
    results' rows for their agents, the header when it is missing, each of the shipped results' sentences
    the README must carry (:func:`_required_sentences`) that it does not, and each claimed order that does
    not hold under both kinds of interval: ``[]`` when the README is true."""
    if RANKING_HEADER not in readme:
        return ["README.md has no board table (its header: " + RANKING_HEADER.splitlines()[0] + ")"]
    wrong = [f"README.md does not say {what}: {sentence!r}" for what, sentence in _required_sentences(results)
             if sentence not in readme]
    wrong += [f"README.md states {e['agent']} > {e['next']}, which does not hold under both kinds of interval, "
              "Holm-corrected" for e in results.get("claims", []) if not e["both"]]
    rows = readme.split(RANKING_HEADER, 1)[1].strip("\n").split("\n\n", 1)[0].splitlines()
    expected = {e["agent"]: ranking_row(e) for e in overall(results)}
    for row in rows:
        match = _ROW.match(row.strip())
        agent = match.group(2).strip() if match else None
        if agent not in expected:
            wrong.append(f"{row.strip()!r}: no agent of the shipped results")
        elif row.strip() != expected[agent]:
            wrong.append(f"{row.strip()!r}: the shipped results say {expected[agent]!r}")
    return wrong
