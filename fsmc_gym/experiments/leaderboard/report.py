"""The leaderboard's outputs: ``leaderboard.md``, ``.csv`` and ``.json``, stamped with the package
version and a hash of every config the board read, each written atomically."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import fsmc_gym
from fsmc_gym.experiments.leaderboard.cells import agent_fingerprint, atomic_write_bytes, stable_hash
from fsmc_gym.experiments.leaderboard.config import LeaderboardConfig
from fsmc_gym.experiments.leaderboard.ranking import RANKED_METRICS, SCORED, sensitivity
from fsmc_gym.experiments.leaderboard.seeds import seeds_markdown
from fsmc_gym.files import json_default
from fsmc_gym.metrics import METRICS
from fsmc_gym.scenario import resolve_scenario_path
from fsmc_gym.tables import format_value, markdown_table

__all__ = ["TABLE_METRICS", "config_hash", "markdown", "write_outputs"]

TABLE_METRICS = ("rmse", "max_abs_error", "hf_torque_rms", "torque_tv_rate_1", "torque_tv_rate_2",
                 "hf_power_share_1", "hf_power_share_2", "saturated_share", "predict_us")
"""The registered metrics in the markdown tables after the score, in this order (labels and scales from
the registry): tracking, the chattering measure in N m (primary), then TV rate and HF share (secondary)."""
CSV_KEYS = ("scenario", "rank", "agent", "episodes", "terminated", "dominated_by", "pareto_in", "chatters",
            "chatters_in")
RANKING_RULE = ("Ranking: by score, highest first -- the mean over the {split} split's scenarios of each scenario's "
                "mean (over its seeds) per-step score, every scenario weighted equally; the per-step score is the "
                "env's reward without shaping: tracking term exp(-|e|/{error_scale:g} mm) minus {w_c:g} x the "
                "chattering term tanh(|du|/{rate_scale:g} N m); a terminated episode scores its missing steps as the "
                "worst step (-{w_c:g}) and pays the env's termination penalty ({penalty:g}) spread over the window. "
                "Ties by name. No flag or threshold decides a rank.")


def config_hash(cfg: LeaderboardConfig) -> str:
    """A hash of the leaderboard config and every scenario and agent config it names."""
    parts = {"leaderboard": {k: v for k, v in cfg.as_dict().items() if k != "source"}}
    for s in cfg.scenarios:
        parts[f"scenario:{s}"] = resolve_scenario_path(s).read_text()
    for a in cfg.agents:
        parts[f"agent:{a}"] = agent_fingerprint(a)
    return stable_hash(parts)


def _mean_cell(entry: dict, name: str) -> str:
    """``mean ± half-width`` in the metric's display unit (``n/a`` when there is no value)."""
    v, ci = entry[name], entry[name + "_ci"]
    if not math.isfinite(v):
        return "n/a"
    k = METRICS[name].scale()
    return f"{format_value(v, k, 4)} ± {format_value(ci, k, 2)}" if ci else format_value(v, k, 4)


def _score_cell(entry: dict) -> str:
    v, ci = entry["score"], entry["score_ci"]
    if not math.isfinite(v):
        return "n/a"
    return f"{v:.4f} ± {ci:.2g}" if ci else f"{v:.4f}"


def _chatter_cell(entry: dict) -> str:
    if entry["scenario"] != "all":
        return "yes" if entry["chatters"] else "no"
    return str(len(entry["chatters_in"]))


def _pareto_cell(entry: dict) -> str:
    if entry["scenario"] == "all":
        return f"front in {len(entry['pareto_in'])}/{entry['scenarios']}"
    return ", ".join(entry["dominated_by"]) if entry["dominated_by"] else "front"


def sensitivity_line(rows: list[dict]) -> str:
    """One sentence: which overall ranks change when the chattering weight is halved or doubled."""
    parts = []
    for s in sensitivity(rows):
        moved = ", ".join(f"{a} {r0} -> {r1}" for a, (r0, r1) in s["changes"].items())
        parts.append(f"x{s['factor']:g}: {moved or 'no rank changes'}")
    return "Sensitivity (chattering weight halved / doubled): " + "; ".join(parts) + "."


def _reward_of(cfg: LeaderboardConfig) -> dict:
    """The reward scales of the suite's first scenario (the board states them; every shipped scenario
    uses the defaults)."""
    rw = cfg.scenario(cfg.scenarios[0]).reward
    return {"error_scale": 1e3 * rw.error_scale, "rate_scale": rw.torque_rate_scale, "w_c": rw.chattering_weight,
            "penalty": rw.termination_penalty}


def markdown(cfg: LeaderboardConfig, table: list[dict], stamp: dict, rows: list[dict]) -> str:
    """``leaderboard.md``: the stamp, what the columns mean, the ranking rule, one table per scenario."""
    unit = {name: METRICS[name].display_unit for name in ("rmse", "torque_tv_rate_1", "predict_us")}
    lines = [
        "# fsmc-gym leaderboard",
        "",
        f"fsmc-gym {stamp['version']}, configs hash `{stamp['config_hash']}`, backend `{cfg.backend}`, "
        f"horizon {cfg.horizon or 'per scenario'} s, seeds {list(cfg.seeds)}{' (quick)' if cfg.quick else ''}.",
        "",
        f"**Split: {cfg.split}.** " + (
            "The board reports the held-out test split: its scenarios and seeds (from 2000) are read by no "
            "training, model selection, early stopping or tuning (those use the training and validation splits, "
            "configs/leaderboard.yaml)." if cfg.split == "test" else
            "The validation split: for model selection and tuning; the reported board is the test split."
            if cfg.split == "validation" else "An ad-hoc suite (no splits declared)."),
        "",
        "Metrics after each scenario's settle window (1 s): mean ± half-width of the 95 % interval "
        f"(Student t) over episodes; the All scenarios table holds the mean of the scenario means. Max error and "
        f"RMSE in {unit['rmse']}; HF torque = chattering in N m, the norm over both joints of each joint torque's "
        f"RMS above {cfg.cutoff_hz} Hz (zero-phase 4th-order Butterworth high-pass, forward and backward: every sample of the window weighted alike); secondary: torque total-variation rate (TV) in "
        f"{unit['torque_tv_rate_1']} and HF share = share of a joint torque's power above {cfg.cutoff_hz} Hz; "
        f"{unit['predict_us']}/action = median compute "
        "time of one predict on one observation (timed on the machine that ran the board, which may be shared). "
        "Pareto = the agents that dominate this one on (RMSE, HF torque), or `front`. "
        f"HF flag (display only) = a joint's HF share above {cfg.chatter_share} (in how many scenarios).",
        "",
        RANKING_RULE.format(split=cfg.split, **_reward_of(cfg)),
        "Deterministic scenarios run one seed (every seed gives the identical episode).",
        "",
        sensitivity_line(rows),
    ]
    if cfg.quick:
        lines += ["", f"**Quick run** ({cfg.horizon} s episodes, seeds {list(cfg.seeds)}): a smoke test of the "
                  "pipeline. Its short metric windows make the HF share and the ranking unreliable; read the "
                  "full board (`fsmc-gym leaderboard`) for conclusions."]
    headers = ["rank", "agent", "n", "score", *(METRICS[m].label for m in TABLE_METRICS), "Pareto", "HF flag"]
    for scenario in ["all", *cfg.scenarios]:
        body = []
        for e in (e for e in table if e["scenario"] == scenario):
            agent = e["agent"] + (f" ({e['terminated']} terminated)" if e["terminated"] else "")
            body.append([e["rank"], agent, e["episodes"], _score_cell(e), *(_mean_cell(e, m) for m in TABLE_METRICS),
                         _pareto_cell(e), _chatter_cell(e)])
        title = f"All {cfg.split} scenarios (the mean of the scenario means)" if scenario == "all" else scenario
        lines += ["", f"## {title}", "", markdown_table(headers, body)]
    return "\n".join(lines) + "\n"


def write_outputs(out: Path, cfg: LeaderboardConfig, rows: list[dict], table: list[dict],
                  seeds: list[dict] | None = None) -> None:
    """Write ``leaderboard.md``, ``.json`` and ``.csv`` into ``out`` (plots: :mod:`.plots`); ``seeds``:
    the learned agents over their training seeds (:mod:`.seeds`), a section of the md and json."""
    stamp = {"version": fsmc_gym.__version__, "config_hash": config_hash(cfg)}
    text_md = markdown(cfg, table, stamp, rows) + "\n".join(seeds_markdown(seeds or [], cfg.split)) + ("\n" if seeds else "")
    atomic_write_bytes(out / "leaderboard.md", text_md.encode())
    atomic_write_bytes(out / "leaderboard.json", json.dumps(
        {**stamp, "config": cfg.as_dict(), "table": table, "cells": rows, "learned_seeds": seeds or []}, indent=1,
        default=json_default).encode())
    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=[*CSV_KEYS, *(f for m in (*SCORED, *RANKED_METRICS) for f in (m, m + "_ci"))],
                            extrasaction="ignore")
    writer.writeheader()
    writer.writerows([{**e, **{k: ";".join(e.get(k, [])) for k in ("dominated_by", "pareto_in", "chatters_in")}}
                      for e in table])
    atomic_write_bytes(out / "leaderboard.csv", text.getvalue().encode())
