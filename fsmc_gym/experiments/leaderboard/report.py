"""The leaderboard's outputs: ``leaderboard.md``, ``.csv`` and ``.json``, stamped with the package
version and a hash of every config the board read, each written atomically; the columns and paragraphs
that ``leaderboard.html`` (:mod:`.webpage`) shows too."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import fsmc_gym
from fsmc_gym.experiments.leaderboard.ablations import ABLATIONS_INTRO, ablation_entries, ablation_table, ranked_rows
from fsmc_gym.experiments.leaderboard.cells import agent_key, atomic_write_bytes, stable_hash
from fsmc_gym.experiments.leaderboard.columns import BoardColumn, finite
from fsmc_gym.experiments.leaderboard.config import LeaderboardConfig
from fsmc_gym.experiments.leaderboard.crossings import crossing_sentence, crossing_table, crossing_weights
from fsmc_gym.experiments.leaderboard.intervals import BOOTSTRAP_REPS
from fsmc_gym.experiments.leaderboard.multiplicity import COMPARISONS_INTRO, board_comparisons, comparisons_sentence, \
    comparisons_table
from fsmc_gym.experiments.leaderboard.ranking import INTERVAL_KEYS, RANKED_METRICS, SCORED, WEIGHT_GRID, \
    ranks_by_weight
from fsmc_gym.experiments.leaderboard.redundancy import participation, participation_sentence
from fsmc_gym.experiments.leaderboard.score import REFERENCE_ERROR, resolution_floor
from fsmc_gym.experiments.leaderboard.seeds import RUN_KINDS, runs_markdown, runs_sections
from fsmc_gym.experiments.leaderboard.classes import CLASSES_INTRO, class_fronts, fronts_sentence, fronts_table
from fsmc_gym.experiments.leaderboard.sensing import SENSING_INTRO, sensing_entries, sensing_sentence, sensing_table
from fsmc_gym.experiments.leaderboard.sensitivity import SENSITIVITY_INTRO, dependence_sentence, \
    first_rank_dependence, sensitivity_table
from fsmc_gym.util.files import json_default
from fsmc_gym.evaluation.metrics import METRICS
from fsmc_gym.sim.scenario import resolve_scenario_path
from fsmc_gym.util.tables import format_value, markdown_table

__all__ = ["BOARD_COLUMNS", "RANKING_RULE", "TABLE_METRICS", "WEIGHT_TABLE_INTRO", "board_columns", "board_stamp",
           "config_hash", "introduction", "markdown", "table_title", "weight_columns", "weight_entries",
           "weight_table", "write_outputs"]

TABLE_METRICS = ("rmse", "max_abs_error", "hf_torque_rms", "torque_tv_rate_1", "torque_tv_rate_2",
                 "hf_power_share_1", "hf_power_share_2", "saturated_share", "predict_us")
"""The registered metrics in the markdown tables after the score, in this order (labels and scales from
the registry): tracking, the chattering measure in N m (primary), then TV rate and HF share (secondary)."""
CSV_KEYS = ("scenario", "rank", "agent", "episodes", "terminated", "dominated_by", "pareto_in", "chatters",
            "chatters_in", "hf_floor", *INTERVAL_KEYS)
RANKING_RULE = ("Ranking: by score, highest first -- the mean over the {split} split's scenarios of each scenario's "
                "mean (over its seeds) episode score, every scenario weighted equally. An episode's score is "
                "**tracking - chattering**, both in decades of tracking error: tracking = -log10(RMSE / {ref:g} mm) "
                "(the RMSE column: 2 = 10 µm, 1 = 100 µm, 0 = 1 mm); chattering = {w:g} x HF torque / torque limit "
                "(the HF torque column, floored at the resolution, over the {limit:g} N m limit). So an HF torque of "
                "{tenth:g} N m (10 % of the limit) costs {tenth_cost:g} decade(s) of tracking -- the same as tracking "
                "{factor:g} times worse --, {hundredth:g} N m costs {hundredth_cost:g} and a value below resolution "
                "nothing that tells agents apart. A terminated episode's missing steps count at the termination "
                "bound ({bound:g} m) in its RMSE. Ties by name. No flag or threshold decides a rank; whether a rank "
                "is resolved is what the intervals say (\"to next\").")


def config_hash(cfg: LeaderboardConfig) -> str:
    """A hash of the leaderboard config and every scenario and agent config it names."""
    parts: dict[str, Any] = {"leaderboard": {k: v for k, v in cfg.as_dict().items() if k != "source"}}
    for s in cfg.scenarios:
        parts[f"scenario:{s}"] = resolve_scenario_path(s).read_text()
    for a in cfg.agents:
        parts[f"agent:{a}"] = agent_key(a, cfg.agent_gains.get(a))
    return stable_hash(parts)


def _mean_cell(entry: dict, name: str) -> str:
    """``mean ± half-width`` in the metric's display unit (``n/a`` when there is no value; the HF
    torque below the resolution floor reads ``below resolution``)."""
    v, ci = entry[name], entry[name + "_ci"]
    if not math.isfinite(v):
        return "n/a"
    if name == "hf_torque_rms" and v < entry["hf_floor"]:
        return "below resolution"
    k = METRICS[name].scale()
    return f"{format_value(v, k, 4)} ± {format_value(ci, k, 2)}" if ci else format_value(v, k, 4)


def _score_cell(entry: dict, name: str = "score") -> str:
    v, ci = entry[name], entry[name + "_ci"]
    if not math.isfinite(v):
        return "n/a"
    return f"{v:.3f} ± {ci:.2g}" if ci else f"{v:.3f}"


def _has_intervals(entry: dict) -> bool:
    return entry.get("ci_low") is not None


def _ci_cell(entry: dict) -> str:
    """The overall row's ``95 % CI`` of the score (:mod:`.intervals`)."""
    return f"[{entry['ci_low']:.3f}, {entry['ci_high']:.3f}]" if _has_intervals(entry) else "n/a"


def _rank_interval_cell(entry: dict) -> str:
    """The overall row's ``rank 90 %``: the 5th-95th percentile of its bootstrap rank."""
    return f"[{entry['rank_low']}, {entry['rank_high']}]" if _has_intervals(entry) else "n/a"


def _to_next_cell(entry: dict) -> str:
    """The overall row's ``to next``: the difference to the agent ranked next below, ``tie`` when its
    95 % interval includes 0."""
    if not _has_intervals(entry):
        return "n/a"
    if entry.get("next") is None:
        return "(last)"
    diff = f"{entry['diff']:+.3f} [{entry['diff_low']:+.3f}, {entry['diff_high']:+.3f}]"
    return f"tie with {entry['next']} ({diff})" if entry["tie"] else f"above {entry['next']} ({diff})"


def _chatter_cell(entry: dict) -> str:
    if entry["scenario"] != "all":
        return "yes" if entry["chatters"] else "no"
    return str(len(entry["chatters_in"]))


def _pareto_cell(entry: dict) -> str:
    if entry["scenario"] == "all":
        return f"front in {len(entry['pareto_in'])}/{entry['scenarios']}"
    return ", ".join(entry["dominated_by"]) if entry["dominated_by"] else "front"


def _agent_cell(entry: dict) -> str:
    return entry["agent"] + (f" ({entry['terminated']} terminated)" if entry["terminated"] else "")


def _metric_column(name: str) -> BoardColumn:
    metric = METRICS[name]
    return BoardColumn(metric.label, lambda e: _mean_cell(e, name), lambda e: finite(e[name]), metric.display_unit)


BOARD_COLUMNS: tuple[BoardColumn, ...] = (
    BoardColumn("rank", lambda e: str(e["rank"]), lambda e: e["rank"]),
    BoardColumn("agent", _agent_cell, lambda e: e["agent"]),
    BoardColumn("n", lambda e: str(e["episodes"]), lambda e: e["episodes"]),
    BoardColumn("score", _score_cell, lambda e: finite(e["score"])),
    BoardColumn("95 % CI", _ci_cell, lambda e: finite(e.get("ci_low")), overall_only=True),
    BoardColumn("rank 90 %", _rank_interval_cell, lambda e: finite(e.get("rank_low")), overall_only=True),
    BoardColumn("to next", _to_next_cell, lambda e: finite(e.get("diff")), overall_only=True),
    BoardColumn("tracking [dec]", lambda e: _score_cell(e, "tracking_decades"),
                lambda e: finite(e["tracking_decades"])),
    BoardColumn("chattering [dec]", lambda e: _score_cell(e, "chattering_decades"),
                lambda e: finite(e["chattering_decades"])),
    *(_metric_column(m) for m in TABLE_METRICS),
    BoardColumn("Pareto", _pareto_cell,  # scenario: how many dominate it; all: in how many fronts
                lambda e: len(e["pareto_in"]) if e["scenario"] == "all" else len(e["dominated_by"])),
    BoardColumn("HF flag", _chatter_cell,
                lambda e: len(e["chatters_in"]) if e["scenario"] == "all" else int(bool(e["chatters"]))),
)
"""The columns of every table of the board (``leaderboard.md`` and ``leaderboard.html``), in order; the
``overall_only`` ones on the overall table alone (:func:`board_columns`)."""


def board_columns(scenario: str) -> tuple[BoardColumn, ...]:
    """The columns of the table of ``scenario`` (``"all"``: the overall table, with its intervals)."""
    return tuple(c for c in BOARD_COLUMNS if scenario == "all" or not c.overall_only)


def board_stamp(cfg: LeaderboardConfig) -> dict:
    """The package version and the hash of every config the board read (:func:`config_hash`)."""
    return {"version": fsmc_gym.__version__, "config_hash": config_hash(cfg)}


def table_title(cfg: LeaderboardConfig, scenario: str) -> str:
    """The heading of a scenario's table (``all``: the mean over the split's scenarios)."""
    return f"All {cfg.split} scenarios (the mean of the scenario means)" if scenario == "all" else scenario


WEIGHT_TABLE_INTRO = ("Rank against the chattering weight w (decades of tracking error per torque limit of HF torque; "
                      "figure `rank_vs_chattering_weight.png`):")


def weight_entries(rows: list[dict], cfg: LeaderboardConfig, weights=WEIGHT_GRID) -> list[dict]:
    """Per agent (in the board's order), its overall rank at each chattering weight of ``weights``
    (``{"agent", "ranks": {w: rank}}``; the board's ``rank_vs_chattering_weight.png`` draws the same numbers)."""
    table = ranks_by_weight(rows, weights, cfg.dac_bits)
    base = ranks_by_weight(rows, [cfg.chattering_weight], cfg.dac_bits)[float(cfg.chattering_weight)]
    return [{"agent": agent, "ranks": {w: table[w][agent] for w in table}} for agent in sorted(base, key=base.get)]


def weight_columns(cfg: LeaderboardConfig, weights=WEIGHT_GRID) -> tuple[BoardColumn, ...]:
    """The columns of the rank-against-weight table (md and html): the agent, then one per weight."""
    def rank_at(w: float) -> BoardColumn:
        return BoardColumn(f"w = {w:g}" + (" (board)" if w == cfg.chattering_weight else ""),
                           lambda e: str(e["ranks"][w]), lambda e: e["ranks"][w])
    return (BoardColumn("agent", lambda e: e["agent"], lambda e: e["agent"]),
            *(rank_at(float(w)) for w in weights))


def weight_table(rows: list[dict], cfg: LeaderboardConfig, weights=WEIGHT_GRID) -> str:
    """The overall rank of each agent against the chattering weight (a markdown table)."""
    columns = weight_columns(cfg, weights)
    return markdown_table([c.header for c in columns],
                          [[c.text(e) for c in columns] for e in weight_entries(rows, cfg, weights)])


def _score_rule(cfg: LeaderboardConfig) -> dict:
    """The numbers the ranking rule states, for the suite's first scenario (every shipped scenario has
    the same torque limit and termination bound)."""
    sc = cfg.scenario(cfg.scenarios[0])
    limit, w = float(max(sc.torque_limit)), cfg.chattering_weight
    return {"ref": 1e3 * REFERENCE_ERROR, "w": w, "limit": limit, "tenth": 0.1 * limit, "tenth_cost": 0.1 * w,
            "factor": 10 ** (0.1 * w), "hundredth": 0.01 * limit, "hundredth_cost": 0.01 * w,
            "bound": sc.termination.max_error}


def introduction(cfg: LeaderboardConfig, stamp: dict, rows: list[dict]) -> list[str]:
    """The paragraphs (markdown) above the tables: the stamp, the split, what the columns mean, the ranking
    rule, what the overall row's intervals mean; ``leaderboard.md`` and ``leaderboard.html`` both print them."""
    unit = {name: METRICS[name].display_unit for name in ("rmse", "torque_tv_rate_1", "predict_us")}
    floor = resolution_floor(float(max(cfg.scenario(cfg.scenarios[0]).torque_limit)), cfg.dac_bits)
    paragraphs = [
        f"fsmc-gym {stamp['version']}, configs hash `{stamp['config_hash']}`, backend `{cfg.backend}`, "
        f"horizon {cfg.horizon or 'per scenario'} s, seeds {list(cfg.seeds)}{' (quick)' if cfg.quick else ''}.",
        f"**Split: {cfg.split}.** " + (
            "The board reports the held-out test split: its scenarios and seeds (from 2000) are read by no "
            "training, model selection, early stopping or tuning (those use the training and validation splits, "
            "configs/leaderboard.yaml)." if cfg.split == "test" else
            "The validation split: for model selection and tuning; the reported board is the test split."
            if cfg.split == "validation" else "An ad-hoc suite (no splits declared)."),
        "Metrics after each scenario's settle window (1 s): mean ± half-width of the 95 % interval "
        f"(Student t) over episodes; the All scenarios table holds the mean of the scenario means. Max error and "
        f"RMSE in {unit['rmse']}; HF torque = chattering in N m, the norm over both joints of each joint torque's "
        f"RMS above {cfg.cutoff_hz} Hz (zero-phase 4th-order Butterworth high-pass, forward and backward: every sample of the window weighted alike); secondary: torque total-variation rate (TV) in "
        f"{unit['torque_tv_rate_1']} and HF share = share of a joint torque's power above {cfg.cutoff_hz} Hz; "
        f"HF torque below {floor:.3g} N m reads \"below resolution\": one step of a {cfg.dac_bits}-bit DAC over the "
        "torque range, the finest torque a drive is commanded and a torque sensor of that range resolves; the score "
        "and the Pareto fronts use max(HF torque, that floor), so nothing is ranked below it. "
        f"{unit['predict_us']}/action = median compute "
        "time of one predict on one observation (timed on the machine that ran the board, which may be shared). "
        "Pareto = the agents that dominate this one on (RMSE, floored HF torque), or `front`. "
        f"HF flag (display only) = a joint's HF share above {cfg.chatter_share} (in how many scenarios).",
        RANKING_RULE.format(split=cfg.split, **_score_rule(cfg)) + "\n"
        "Deterministic scenarios run one seed (every seed gives the identical episode).",
        f"Intervals on the overall row: a paired bootstrap ({BOOTSTRAP_REPS} resamples) over scenarios and, within "
        "each, over its seeds -- every agent on the same resampled episodes. 95 % CI = of the overall score; rank "
        "90 % = the 5th-95th percentile of the rank; to next = the difference to the agent ranked next below and "
        "its 95 % interval: **tie** where that interval includes 0 (the order between the two is not resolved).",
    ]
    if cfg.quick:
        paragraphs += [f"**Quick run** ({cfg.horizon} s episodes, seeds {list(cfg.seeds)}): a smoke test of the "
                       "pipeline. Its short metric windows make the HF share and the ranking unreliable, and it "
                       "leaves out the learned agents' training-seed section; read the full board "
                       "(`fsmc-gym leaderboard`) for conclusions."]
    return paragraphs


def markdown(cfg: LeaderboardConfig, table: list[dict], stamp: dict, rows: list[dict]) -> str:
    """``leaderboard.md``: the stamp, what the columns mean, the ranking rule, the rank against the
    chattering weight with the crossing weights (:mod:`.crossings`), the rank with one scenario left out
    (:mod:`.sensitivity`), who keeps its rank with the sensing scenarios (:mod:`.sensing`), the Pareto front per scenario
    class (:mod:`.classes`), the suite's
    participation ratio (:mod:`.redundancy`) and the adjacent orders
    under both kinds of interval (:mod:`.multiplicity`) on a full board, the ablations
    (:mod:`.ablations`), one table per scenario (the overall one with its intervals)."""
    lines = ["# fsmc-gym leaderboard"]
    for paragraph in introduction(cfg, stamp, rows):
        lines += ["", paragraph]
    lines += ["", WEIGHT_TABLE_INTRO, "", weight_table(ranked_rows(rows, cfg), cfg)]
    if cfg.chattering_weight > 0:
        crossings = crossing_weights(table, cfg.chattering_weight)
        lines += ["", crossing_sentence(crossings, cfg.chattering_weight), "", crossing_table(crossings)]
    dependence = first_rank_dependence(table)
    if dependence is not None:
        lines += ["", f"{SENSITIVITY_INTRO} {dependence_sentence(dependence)}", "", sensitivity_table(dependence)]
    sensing = sensing_entries(table, cfg.sensing)
    if sensing:
        lines += ["", f"{SENSING_INTRO} {sensing_sentence(sensing)}", "", sensing_table(sensing)]
    fronts = class_fronts(table, cfg.classes, cfg.chattering_weight)
    if fronts:
        lines += ["", f"{CLASSES_INTRO} {fronts_sentence(fronts)}", "", fronts_table(fronts)]
    if not cfg.quick:  # three scenarios of 2 s say nothing of the suite
        lines += ["", participation_sentence(participation(table))]
        found = board_comparisons(cfg, rows, table)
        if found:
            lines += ["", f"{COMPARISONS_INTRO} {comparisons_sentence(found)}", "", comparisons_table(found)]
    ablations = ablation_entries(rows, cfg, table)
    if ablations:
        lines += ["", ABLATIONS_INTRO, "", ablation_table(ablations)]
    for scenario in ["all", *cfg.scenarios]:
        columns = board_columns(scenario)
        body = [[c.text(e) for c in columns] for e in table if e["scenario"] == scenario]
        lines += ["", f"## {table_title(cfg, scenario)}", "", markdown_table([c.header for c in columns], body)]
    return "\n".join(lines) + "\n"


def write_outputs(out: Path, cfg: LeaderboardConfig, rows: list[dict], table: list[dict],
                  runs: Mapping[str, Sequence[dict]] | None = None) -> dict:
    """Write ``leaderboard.md``, ``.json`` and ``.csv`` into ``out`` (plots: :mod:`.plots`, the page:
    :mod:`.webpage`); ``runs``: ``{kind: table}`` of the runs of agents (:mod:`.seeds`: the learned agents
    over their training seeds, the tuned agents over their tuning studies), a section each of the md and
    the json. Returns the stamp (:func:`board_stamp`)."""
    runs = runs or {}
    stamp = board_stamp(cfg)
    sections = [line for kind, entries in runs_sections(runs) for line in runs_markdown(kind, entries, cfg.split)]
    text_md = markdown(cfg, table, stamp, rows) + "\n".join(sections) + ("\n" if sections else "")
    atomic_write_bytes(out / "leaderboard.md", text_md.encode())
    atomic_write_bytes(out / "leaderboard.json", json.dumps(
        {**stamp, "config": cfg.as_dict(), "table": table, "ablations": ablation_entries(rows, cfg, table), "cells": rows,
         **{kind.json_key: list(runs.get(name, [])) for name, kind in RUN_KINDS.items()}}, indent=1,
        default=json_default).encode())
    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=[*CSV_KEYS, *(f for m in (*SCORED, *RANKED_METRICS) for f in (m, m + "_ci"))],
                            extrasaction="ignore")
    writer.writeheader()
    writer.writerows([{**e, **{k: ";".join(e.get(k, [])) for k in ("dominated_by", "pareto_in", "chatters_in")}}
                      for e in table])
    atomic_write_bytes(out / "leaderboard.csv", text.getvalue().encode())
    return stamp
