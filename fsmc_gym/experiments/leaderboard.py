"""The leaderboard: every agent over a suite of scenarios times a fixed list of seeds.

``run_leaderboard(config, out)`` evaluates each (agent, scenario, seed) *cell* and writes it to
``out/cells/`` as soon as it is done, under a key that hashes everything the cell depends on, so
an interrupted run resumes without recomputing finished cells. The seeds of one (agent, scenario)
run at once in the native vector env with batched predictions
(:func:`fsmc_gym.metrics.run_episodes`); ``workers`` processes run such jobs in parallel. Then it aggregates the cells into ``leaderboard.md``, ``.csv`` and ``.json``
(stamped with the package version and a hash of the configs) and draws the plots.

Ranking (the rule is printed in ``leaderboard.md``): agents with terminated episodes rank last;
then an agent whose torques chatter (more than ``chatter_share`` of a joint torque's power above
the cut-off frequency) ranks after every agent that does not -- over all scenarios, by the number
of scenarios in which it chatters; within each group agents rank by mean RMSE. The "all scenarios"
means are over cells, so a scenario run with five seeds weighs five times a deterministic one. Scenarios without any
randomness (no randomized arm, no random phase, no noise) are run with the first seed only, since
every seed would give the identical episode.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

import agents
import fsmc_gym
from fsmc_gym.metrics import run_episode, run_episodes
from fsmc_gym.scenario import Scenario, load_scenario, resolve_scenario_path
from fsmc_gym.files import json_default, read_mapping
from fsmc_gym.resources import LEADERBOARD_CONFIG, model_dir

DEFAULT_CONFIG = LEADERBOARD_CONFIG
LEADERBOARD_KEYS = {"agents", "scenarios", "seeds", "backend", "horizon", "cutoff_hz", "chatter_share", "quick"}
QUICK_KEYS = {"horizon", "seeds", "scenarios", "agents"}
METRICS = ("max_abs_error", "max_abs_error_x", "max_abs_error_y", "rmse", "torque_tv_rate_1", "torque_tv_rate_2",
           "hf_power_share_1", "hf_power_share_2", "saturated_share", "episode_return", "predict_us")
TABLE_METRICS = ("max_abs_error", "rmse", "torque_tv_rate_1", "torque_tv_rate_2", "hf_power_share_1",
                 "hf_power_share_2", "saturated_share", "episode_return", "predict_us")
UNITS = {"max_abs_error": "mm", "rmse": "mm", "torque_tv_rate_1": "N m/s", "torque_tv_rate_2": "N m/s",
         "hf_power_share_1": "", "hf_power_share_2": "", "saturated_share": "", "episode_return": "",
         "predict_us": "µs"}
SCALE = {"max_abs_error": 1e3, "rmse": 1e3}


class LeaderboardError(ValueError):
    """A bad leaderboard config: the message names the key and the file."""


# ----------------------------------------------------------------------------- configuration
def load_config(path: str | Path, quick: bool = False) -> dict:
    """The leaderboard config at ``path``, validated, with its ``quick`` section applied if asked."""
    path = Path(path)
    if not path.is_file():
        raise LeaderboardError(f"leaderboard config {str(path)!r} does not exist")
    data = read_mapping(path, LeaderboardError, "leaderboard keys")
    unknown = sorted(set(data) - LEADERBOARD_KEYS)
    if unknown:
        raise LeaderboardError(f"{path}: unknown key(s) {unknown}; known: {sorted(LEADERBOARD_KEYS)}")
    quick_part = data.pop("quick", {}) or {}
    bad = sorted(set(quick_part) - QUICK_KEYS)
    if bad:
        raise LeaderboardError(f"{path}: unknown key(s) quick.{bad}; known: {sorted(QUICK_KEYS)}")
    if quick:
        data.update(quick_part)
    cfg = {"agents": data.get("agents"), "scenarios": data.get("scenarios"), "seeds": data.get("seeds", [0]),
           "backend": data.get("backend", "analytic"), "horizon": data.get("horizon"),
           "cutoff_hz": data.get("cutoff_hz", 10.0), "chatter_share": data.get("chatter_share", 0.5),
           "source": str(path), "quick": bool(quick)}
    for key in ("agents", "scenarios", "seeds"):
        if not isinstance(cfg[key], list) or not cfg[key]:
            raise LeaderboardError(f"{path}: {key} must be a non-empty list, got {cfg[key]!r}")
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in cfg["seeds"]):
        raise LeaderboardError(f"{path}: seeds must be integers, got {cfg['seeds']!r}")
    if cfg["backend"] not in ("analytic", "pymunk"):
        raise LeaderboardError(f"{path}: backend must be analytic or pymunk, got {cfg['backend']!r}")
    def finite(value) -> bool:
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)

    if cfg["horizon"] is not None and not (finite(cfg["horizon"]) and cfg["horizon"] > 0):
        raise LeaderboardError(f"{path}: horizon must be a positive number or null, got {cfg['horizon']!r}")
    if not (finite(cfg["cutoff_hz"]) and cfg["cutoff_hz"] > 0):
        raise LeaderboardError(f"{path}: cutoff_hz must be a positive number, got {cfg['cutoff_hz']!r}")
    if not (finite(cfg["chatter_share"]) and 0 < cfg["chatter_share"] <= 1):
        raise LeaderboardError(f"{path}: chatter_share must lie in (0, 1], got {cfg['chatter_share']!r}")
    for name in cfg["scenarios"]:
        try:
            sc = _scenario(cfg, name)
        except ValueError as exc:
            raise LeaderboardError(f"{path}: scenarios: {exc}") from None
        if sc.settle_time >= sc.horizon:
            raise LeaderboardError(f"{path}: scenario {name!r} with horizon {sc.horizon} s leaves no time after its "
                                   f"settle_time {sc.settle_time} s for the metrics")

    known = set(agents.available())
    missing = [a for a in cfg["agents"] if a not in known]
    if missing:
        raise LeaderboardError(f"{path}: agents {missing} are not registered; available: {sorted(known)}")
    return cfg


def is_stochastic(sc: Scenario) -> bool:
    """Whether a scenario's episodes differ between seeds."""
    noise = any(v > 0 for v in sc.observation_noise.values())
    dist = sc.disturbance.get("type") == "band_limited_noise" or bool(sc.disturbance.get("random_phase"))
    return bool(sc.randomize) or noise or dist


def _scenario(cfg: dict, name: str) -> Scenario:
    return load_scenario(name, **({"horizon": cfg["horizon"]} if cfg["horizon"] else {}))


def _hash(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _agent_fingerprint(agent: str) -> Any:
    """What an agent's behaviour depends on: its gain file (merged) or, for a learned agent, every
    file of its model folder and the fuzzy SMC's gains it may build on."""

    try:
        return agents.load_config(agent)
    except ValueError:
        pass

    root = model_dir(agent)
    files = sorted(f for f in root.rglob("*") if f.is_file() and f.suffix in (".zip", ".pkl", ".json")) \
        if root.is_dir() else []
    return {"files": {str(f.relative_to(root)): hashlib.sha256(f.read_bytes()).hexdigest()[:16] for f in files},
            "fsmc": agents.load_config("fsmc")}


def code_fingerprint() -> str:
    """A hash of the source of ``fsmc_gym`` and ``agents``: a cell computed by other code is stale."""
    digest = hashlib.sha256()
    for package in (fsmc_gym, agents):
        root = Path(package.__file__).resolve().parent
        for f in sorted(root.rglob("*.py")):
            digest.update(f"{package.__name__}/{f.relative_to(root)}".encode())
            digest.update(f.read_bytes())
    return digest.hexdigest()[:16]


def cells_of(cfg: dict) -> list[dict]:
    """Every (agent, scenario, seed) cell of the config, each with the key of what it depends on."""
    cells = []
    code = code_fingerprint()
    agent_keys = {agent: _hash(_agent_fingerprint(agent)) for agent in cfg["agents"]}  # reads model files once
    for scenario_name in cfg["scenarios"]:
        sc = _scenario(cfg, scenario_name)
        seeds = cfg["seeds"] if is_stochastic(sc) else cfg["seeds"][:1]
        sc_key = _hash(asdict(sc))
        for agent in cfg["agents"]:
            for seed in seeds:
                key = _hash([fsmc_gym.__version__, code, agent, agent_keys[agent], scenario_name, sc_key, seed,
                             cfg["backend"], cfg["cutoff_hz"]])
                cells.append({"agent": agent, "scenario": scenario_name, "seed": seed, "key": key})
    return cells


# ----------------------------------------------------------------------------- one job
LATENCY_STEPS = 500
"""Steps of a single-env episode on which an agent's compute time per action (one observation) is timed."""


def jobs_of(cells: list[dict]) -> list[dict]:
    """Cells grouped by (agent, scenario): the seeds of a group run at once in one vector env."""
    jobs: dict[tuple, dict] = {}
    for c in cells:
        jobs.setdefault((c["agent"], c["scenario"]), {"agent": c["agent"], "scenario": c["scenario"],
                                                      "cells": []})["cells"].append(c)
    return list(jobs.values())


class _Timed:
    """An agent whose every ``predict`` call is timed."""

    def __init__(self, agent) -> None:
        self.agent, self.seconds = agent, []

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        start = time.perf_counter()
        out = self.agent.predict(observation, state=state, episode_start=episode_start, deterministic=deterministic)
        self.seconds.append(time.perf_counter() - start)
        return out


def predict_latency_us(agent_name: str, sc: Scenario, seed: int) -> float:
    """Median time [µs] of one ``predict`` on one observation, over a short single-env episode."""
    import gymnasium as gym


    env = gym.make("TaskSpaceTwoLink-v0", scenario=sc.replace(horizon=LATENCY_STEPS * sc.control_period))
    timed = _Timed(agents.make(agent_name, env))
    run_episode(timed, env, seed=seed)
    return 1e6 * float(np.median(timed.seconds))


def run_job(job: dict, cfg: dict, cells_dir: str) -> list[dict]:
    """Evaluate the cells of one (agent, scenario) job and write each (atomically) to ``cells_dir``.

    With the analytic backend all seeds run at once in the native vector env with batched
    predictions (:func:`fsmc_gym.metrics.run_episodes`); with pymunk, one env per seed. The agent's
    compute time per action is timed on one observation at a time, in a short single-env episode.
    """
    import gymnasium as gym


    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:
        pass
    sc = _scenario(cfg, job["scenario"])
    seeds = [c["seed"] for c in job["cells"]]
    start = time.perf_counter()
    if cfg["backend"] == "analytic":
        vec = gym.make_vec("TaskSpaceTwoLink-v0", num_envs=len(seeds), scenario=sc)
        policy = agents.make(job["agent"], gym.make("TaskSpaceTwoLink-v0", scenario=sc))  # built from one env
        records = run_episodes(policy, vec, seeds, cutoff_hz=cfg["cutoff_hz"])
        vec.close()
    else:
        env = gym.make("TaskSpaceTwoLink-v0", scenario=sc, backend=cfg["backend"])
        policy = agents.make(job["agent"], env)
        records = [run_episode(policy, env, seed=seed, cutoff_hz=cfg["cutoff_hz"]) for seed in seeds]
    wall = (time.perf_counter() - start) / len(seeds)
    latency = predict_latency_us(job["agent"], sc, seeds[0])
    directory = Path(cells_dir)
    rows = []
    for cell, rec in zip(job["cells"], records):
        row = {**{k: cell[k] for k in ("agent", "scenario", "seed", "key")}, **rec.metrics,
               "predict_us": latency, "wall_seconds": wall}
        if cell["seed"] == cfg["seeds"][0]:  # traces of the first seed, for the plots
            np.savez_compressed(directory / f"{cell['key']}.npz", t=rec.t, error=rec.error, torque=rec.torque)
        tmp = directory / f".{cell['key']}.json.tmp"
        tmp.write_text(json.dumps(row, default=json_default))
        os.replace(tmp, directory / f"{cell['key']}.json")
        rows.append(row)
    return rows


# ----------------------------------------------------------------------------- the run
def run_leaderboard(config: str | Path, out: str | Path, quick: bool = False, workers: int = 1,
                    progress: bool = True) -> dict:
    """Evaluate every cell not yet in ``out/cells`` and write the leaderboard; returns a summary
    ``{"computed": n, "reused": m, "rows": [...], "table": [...]}``."""
    cfg = load_config(config, quick=quick)
    out = Path(out)
    cells_dir = out / "cells"
    cells_dir.mkdir(parents=True, exist_ok=True)
    cells = cells_of(cfg)
    done = {c["key"]: json.loads((cells_dir / f"{c['key']}.json").read_text())
            for c in cells if (cells_dir / f"{c['key']}.json").is_file()}
    todo = [c for c in cells if c["key"] not in done]
    bar = _progress(len(cells), len(done), progress)
    computed = 0
    for job_rows in _run_jobs(jobs_of(todo), cfg, str(cells_dir), workers):
        for row in job_rows:
            done[row["key"]] = row
            computed += 1
            bar.update(1)
    bar.close()
    rows = [done[c["key"]] for c in cells]
    table = aggregate(rows, cfg)
    write_outputs(out, cfg, rows, table)
    return {"computed": computed, "reused": len(cells) - computed, "rows": rows, "table": table}


def _run_jobs(jobs: list[dict], cfg: dict, cells_dir: str, workers: int):
    """The rows of each job as it finishes, in ``workers`` spawned processes or in this one."""
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            futures = [pool.submit(run_job, job, cfg, cells_dir) for job in jobs]
            for fut in as_completed(futures):
                yield fut.result()
    else:
        for job in jobs:
            yield run_job(job, cfg, cells_dir)


def _progress(total: int, initial: int, enabled: bool):
    try:
        from tqdm.auto import tqdm

        return tqdm(total=total, initial=initial, desc="leaderboard cells", unit="cell", disable=not enabled)
    except ImportError:  # pragma: no cover - tqdm comes with the rl extra
        class _Null:
            def update(self, n): ...
            def close(self): ...
        return _Null()


# ----------------------------------------------------------------------------- aggregation
_T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
         12: 2.179, 15: 2.131, 20: 2.086, 25: 2.060, 30: 2.042}


def t_quantile_975(dof: int) -> float:
    """Student's t 97.5 % quantile (two-sided 95 %) for ``dof`` degrees of freedom."""
    if dof in _T975:
        return _T975[dof]
    larger = [k for k in _T975 if k > dof]
    return _T975[min(larger)] if larger else 1.96


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and the half-width of its 95 % confidence interval (0 for one value)."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return float("nan"), float("nan")
    if v.size == 1:
        return float(v[0]), 0.0
    return float(v.mean()), float(t_quantile_975(v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))


def aggregate(rows: list[dict], cfg: dict) -> list[dict]:
    """One entry per (scenario, agent) and per agent over all scenarios (scenario ``"all"``), ranked."""
    table = []
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["agent"]), []).append(r)
        groups.setdefault(("all", r["agent"]), []).append(r)
    for (scenario, agent), rs in groups.items():
        entry = {"scenario": scenario, "agent": agent, "episodes": len(rs),
                 "terminated": sum(bool(r.get("terminated")) for r in rs)}
        for m in METRICS:
            entry[m], entry[m + "_ci"] = mean_ci([r.get(m) for r in rs])
        hf = max(entry["hf_power_share_1"], entry["hf_power_share_2"])
        entry["chatters"] = bool(hf > cfg["chatter_share"])
        entry["chatters_in"] = [scenario] if entry["chatters"] else []
        table.append(entry)
    for e in table:  # over all scenarios: chattering counts in each scenario, not on the average
        if e["scenario"] == "all":
            e["chatters_in"] = [s["scenario"] for s in table
                                if s["agent"] == e["agent"] and s["scenario"] != "all" and s["chatters"]]
            e["chatters"] = bool(e["chatters_in"])
    order = {name: i for i, name in enumerate(["all", *cfg["scenarios"]])}
    table.sort(key=lambda e: (order[e["scenario"]], e["terminated"] > 0, len(e["chatters_in"]),
                              e["rmse"] if math.isfinite(e["rmse"]) else math.inf))
    rank = {}
    for e in table:
        rank[e["scenario"]] = rank.get(e["scenario"], 0) + 1
        e["rank"] = rank[e["scenario"]]
    return table


# ----------------------------------------------------------------------------- outputs
def config_hash(cfg: dict) -> str:
    """A hash of the leaderboard config and every scenario and agent config it names."""

    parts = {"leaderboard": {k: v for k, v in cfg.items() if k != "source"}}
    for s in cfg["scenarios"]:
        parts[f"scenario:{s}"] = resolve_scenario_path(s).read_text()
    for a in cfg["agents"]:
        parts[f"agent:{a}"] = _agent_fingerprint(a)
    return _hash(parts)


def _fmt(entry: dict, m: str) -> str:
    v, ci = entry[m], entry[m + "_ci"]
    if not math.isfinite(v):
        return "n/a"
    k = SCALE.get(m, 1.0)
    return f"{v * k:.4g} ± {ci * k:.2g}" if ci else f"{v * k:.4g}"


def markdown(cfg: dict, table: list[dict], stamp: dict) -> str:
    lines = [
        "# fsmc-gym leaderboard",
        "",
        f"fsmc-gym {stamp['version']}, configs hash `{stamp['config_hash']}`, backend `{cfg['backend']}`, "
        f"horizon {cfg['horizon'] or 'per scenario'} s, seeds {cfg['seeds']}{' (quick)' if cfg['quick'] else ''}.",
        "",
        "Metrics after each scenario's settle window (1 s): mean ± half-width of the 95 % interval "
        "(Student t) over episodes. Max error and RMSE in mm; torque total-variation rate (TV) in N m/s; "
        f"HF share = share of a joint torque's power above {cfg['cutoff_hz']} Hz; µs/action = median compute "
        "time of one predict on one observation (timed on the machine that ran the board, which may be shared).",
        "",
        f"Ranking: agents whose episodes terminated rank last; then an agent that chatters (HF share above "
        f"{cfg['chatter_share']} on a joint) ranks after every agent that does not -- over all scenarios, by the "
        "number of scenarios in which it chatters; within a group, by mean RMSE. "
        "Deterministic scenarios run one seed (every seed gives the identical episode).",
    ]
    if cfg["quick"]:
        lines += ["", f"**Quick run** ({cfg['horizon']} s episodes, seeds {cfg['seeds']}): a smoke test of the "
                  "pipeline. Its short metric windows make the HF share and the ranking unreliable; read the "
                  "full board (`fsmc-gym leaderboard`) for conclusions."]
    headers = ["rank", "agent", "n", "max error", "RMSE", "TV 1", "TV 2", "HF 1", "HF 2", "saturated", "return",
               "µs/action", "chatters (in)"]
    for scenario in ["all", *cfg["scenarios"]]:
        lines += ["", f"## {'All scenarios' if scenario == 'all' else scenario}", "",
                  "| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
        for e in (e for e in table if e["scenario"] == scenario):
            cells = [str(e["rank"]), e["agent"], str(e["episodes"]),
                     *(_fmt(e, m) for m in TABLE_METRICS), _chatter_cell(e)]
            if e["terminated"]:
                cells[1] += f" ({e['terminated']} terminated)"
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _chatter_cell(entry: dict) -> str:
    if entry["scenario"] != "all":
        return "yes" if entry["chatters"] else "no"
    return ", ".join(entry["chatters_in"]) if entry["chatters_in"] else "no"


def write_outputs(out: Path, cfg: dict, rows: list[dict], table: list[dict]) -> None:
    stamp = {"version": fsmc_gym.__version__, "config_hash": config_hash(cfg)}
    (out / "leaderboard.md").write_text(markdown(cfg, table, stamp))
    (out / "leaderboard.json").write_text(json.dumps({**stamp, "config": cfg, "table": table, "cells": rows},
                                                     indent=1, default=json_default))
    fields = ["scenario", "rank", "agent", "episodes", "terminated", "chatters", "chatters_in"]
    fields += [f for m in METRICS for f in (m, m + "_ci")]
    with open(out / "leaderboard.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(table)
    try:
        # Deferred on purpose: the plots import matplotlib (the optional plots extra).
        from fsmc_gym.experiments.leaderboard_plots import plot_leaderboard
    except ImportError:  # matplotlib missing: tables only
        return
    plot_leaderboard(out, cfg, rows, table)
