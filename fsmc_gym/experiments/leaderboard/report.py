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
from fsmc_gym.experiments.leaderboard.ranking import RANKED_METRICS
from fsmc_gym.files import json_default
from fsmc_gym.metrics import METRICS
from fsmc_gym.scenario import resolve_scenario_path
from fsmc_gym.tables import format_value, markdown_table

__all__ = ["TABLE_METRICS", "config_hash", "markdown", "write_outputs"]

TABLE_METRICS = ("max_abs_error", "rmse", "torque_tv_rate_1", "torque_tv_rate_2", "hf_power_share_1",
                 "hf_power_share_2", "saturated_share", "episode_return", "predict_us")
"""The registered metrics in the markdown tables, in this order (labels and scales from the registry)."""
CSV_KEYS = ("scenario", "rank", "agent", "episodes", "terminated", "chatters", "chatters_in")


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


def _chatter_cell(entry: dict) -> str:
    if entry["scenario"] != "all":
        return "yes" if entry["chatters"] else "no"
    return ", ".join(entry["chatters_in"]) if entry["chatters_in"] else "no"


def markdown(cfg: LeaderboardConfig, table: list[dict], stamp: dict) -> str:
    """``leaderboard.md``: the stamp, what the columns mean, the ranking rule, one table per scenario."""
    unit = {name: METRICS[name].display_unit for name in ("rmse", "torque_tv_rate_1", "predict_us")}
    lines = [
        "# fsmc-gym leaderboard",
        "",
        f"fsmc-gym {stamp['version']}, configs hash `{stamp['config_hash']}`, backend `{cfg.backend}`, "
        f"horizon {cfg.horizon or 'per scenario'} s, seeds {list(cfg.seeds)}{' (quick)' if cfg.quick else ''}.",
        "",
        "Metrics after each scenario's settle window (1 s): mean ± half-width of the 95 % interval "
        f"(Student t) over episodes. Max error and RMSE in {unit['rmse']}; torque total-variation rate (TV) in "
        f"{unit['torque_tv_rate_1']}; HF share = share of a joint torque's power above {cfg.cutoff_hz} Hz; "
        f"{unit['predict_us']}/action = median compute "
        "time of one predict on one observation (timed on the machine that ran the board, which may be shared).",
        "",
        f"Ranking: agents whose episodes terminated rank last; then an agent that chatters (HF share above "
        f"{cfg.chatter_share} on a joint) ranks after every agent that does not -- over all scenarios, by the "
        "number of scenarios in which it chatters; within a group, by mean RMSE. "
        "Deterministic scenarios run one seed (every seed gives the identical episode).",
    ]
    if cfg.quick:
        lines += ["", f"**Quick run** ({cfg.horizon} s episodes, seeds {list(cfg.seeds)}): a smoke test of the "
                  "pipeline. Its short metric windows make the HF share and the ranking unreliable; read the "
                  "full board (`fsmc-gym leaderboard`) for conclusions."]
    headers = ["rank", "agent", "n", *(METRICS[m].label for m in TABLE_METRICS), "chatters (in)"]
    for scenario in ["all", *cfg.scenarios]:
        rows = []
        for e in (e for e in table if e["scenario"] == scenario):
            agent = e["agent"] + (f" ({e['terminated']} terminated)" if e["terminated"] else "")
            rows.append([e["rank"], agent, e["episodes"], *(_mean_cell(e, m) for m in TABLE_METRICS),
                         _chatter_cell(e)])
        lines += ["", f"## {'All scenarios' if scenario == 'all' else scenario}", "", markdown_table(headers, rows)]
    return "\n".join(lines) + "\n"


def write_outputs(out: Path, cfg: LeaderboardConfig, rows: list[dict], table: list[dict]) -> None:
    """Write ``leaderboard.md``, ``.json`` and ``.csv`` into ``out`` (plots: :mod:`.plots`)."""
    stamp = {"version": fsmc_gym.__version__, "config_hash": config_hash(cfg)}
    atomic_write_bytes(out / "leaderboard.md", markdown(cfg, table, stamp).encode())
    atomic_write_bytes(out / "leaderboard.json", json.dumps(
        {**stamp, "config": cfg.as_dict(), "table": table, "cells": rows}, indent=1, default=json_default).encode())
    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=[*CSV_KEYS, *(f for m in RANKED_METRICS for f in (m, m + "_ci"))],
                            extrasaction="ignore")
    writer.writeheader()
    writer.writerows(table)
    atomic_write_bytes(out / "leaderboard.csv", text.getvalue().encode())
