"""Issue 16 item 8's targets, read off a board's results (reporting only: nothing here selects a model)::

    fsmc-gym leaderboard --config fsmc_gym/models/learned_board.yaml --workers 1 --out BOARD
    python -m fsmc_gym.experiments.training.paired BOARD [--json out.json]

Per test scenario and learned agent, the **paired** difference of the board's episode score
(:mod:`fsmc_gym.experiments.leaderboard.score`: decades of tracking minus the HF-torque term) to the
fuzzy SMC's on the same episodes (the same seed: the same arm, disturbance and noise for both), its
mean over the scenario's episodes and a 95 % Student t interval (``n - 1`` degrees of freedom; a
deterministic scenario has one episode and no interval: its one difference is exact). The verdict:
``better`` where the interval lies above 0, ``worse`` where it lies below, ``tie`` where it includes 0
(one episode: ``better`` / ``worse`` / ``tie`` by the sign of the exact difference). The board's
default models are its cells; each training seed's model comes from the board's training-seed section
(``BOARD/seeds/<agent>/seed-<k>/<scenario>.json``, one score per episode in the board's seed order).

The targets (issue 16 item 8): ``ppo-residual`` no worse than fsmc on every test scenario (no
``worse`` verdict), ``ppo`` terminated nowhere.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from fsmc_gym.experiments.leaderboard.cells import checksum
from fsmc_gym.experiments.leaderboard.ranking import t_quantile_975
from fsmc_gym.util.tables import markdown_table

__all__ = ["REFERENCE", "paired_difference", "board_verdicts"]

REFERENCE = "fsmc"


def paired_difference(agent: Sequence[float], reference: Sequence[float]) -> dict:
    """``{n, diff, low, high, verdict}``: the mean of ``agent[k] - reference[k]`` and its 95 % t interval
    (``low = high = diff`` for one pair), ``verdict`` as the module docstring says."""
    if len(agent) != len(reference) or not len(agent):
        raise ValueError(f"paired difference: {len(agent)} agent scores against {len(reference)} reference "
                         "scores; they must be the same non-empty episodes")
    d = np.asarray(agent, dtype=float) - np.asarray(reference, dtype=float)
    mean = float(d.mean())
    half = float(t_quantile_975(d.size - 1) * d.std(ddof=1) / math.sqrt(d.size)) if d.size > 1 else 0.0
    low, high = mean - half, mean + half
    verdict = "better" if low > 0 else "worse" if high < 0 else "tie"
    return {"n": int(d.size), "diff": mean, "low": low, "high": high, "verdict": verdict}


def _by_seed(cells: list[dict], agent: str, scenario: str) -> dict[int, dict]:
    return {c["seed"]: c for c in cells if c["agent"] == agent and c["scenario"] == scenario}


def _seed_scores(board: Path, agent: str, scenario: str) -> dict[int, list[float]]:
    """Each training seed's episode scores on ``scenario`` from the board's training-seed section (each
    file ``{"schema", "result", "sha256"}``, :mod:`fsmc_gym.experiments.leaderboard.seeds`; one whose
    checksum does not match its result is refused, naming it)."""
    out = {}
    for path in sorted((board / "seeds" / agent).glob(f"seed-*/{scenario}.json")):
        record = json.loads(path.read_text())
        result = record.get("result") if isinstance(record, dict) else None
        if not isinstance(result, dict) or record.get("sha256") != checksum({"result": result}):
            raise ValueError(f"{path}: not a whole stored run result (its checksum does not match); run the board "
                             f"again into {board}")
        out[int(path.parent.name.split("-", 1)[1])] = [float(s) for s in result["scores"]]
    return out


def board_verdicts(board: str | Path) -> dict:
    """``{"rows": [...], "targets": {...}}`` for every learned agent of the board at ``board`` (a folder
    with ``leaderboard.json``): per scenario and model (``agent`` the default, ``agent[k]`` seed k) the
    paired difference to fsmc, its terminated episodes, and the two targets' verdicts."""
    board = Path(board)
    data = json.loads((board / "leaderboard.json").read_text())
    cells, agents, scenarios = data["cells"], data["config"]["agents"], data["config"]["scenarios"]
    if REFERENCE not in agents:
        raise ValueError(f"{board}: the board has no {REFERENCE!r} cells to pair with (agents {agents})")
    rows = []
    for scenario in scenarios:
        ref = _by_seed(cells, REFERENCE, scenario)
        seeds = sorted(ref)
        for agent in (a for a in agents if a != REFERENCE and a.startswith("ppo")):
            mine = _by_seed(cells, agent, scenario)
            models = {agent: ([mine[s]["score"] for s in seeds], sum(bool(mine[s]["terminated"]) for s in seeds))}
            for k, scores in _seed_scores(board, agent, scenario).items():
                models[f"{agent}[{k}]"] = (scores, None)
            for label, (scores, terminated) in models.items():
                rows.append({"scenario": scenario, "model": label, "terminated": terminated,
                             **paired_difference(scores, [ref[s]["score"] for s in seeds])})
    return {"rows": rows, "targets": _targets(rows)}


def _targets(rows: list[dict]) -> dict:
    out = {}
    for model in dict.fromkeys(r["model"] for r in rows):
        mine = [r for r in rows if r["model"] == model]
        worse = [r["scenario"] for r in mine if r["verdict"] == "worse"]
        entry = {"better": sum(r["verdict"] == "better" for r in mine), "tie": sum(r["verdict"] == "tie" for r in mine),
                 "worse": worse}
        if model.startswith("ppo-residual"):
            entry["met"] = not worse
        elif mine[0]["terminated"] is not None:
            terminated = {r["scenario"]: r["terminated"] for r in mine if r["terminated"]}
            entry.update(terminated_in=terminated, met=not terminated)
        out[model] = entry
    return out


def verdict_table(rows: list[dict]) -> str:
    body = [[r["scenario"], r["model"], r["n"], f"{r['diff']:+.3f}",
             f"[{r['low']:+.3f}, {r['high']:+.3f}]" if r["n"] > 1 else "(one episode)", r["verdict"],
             "" if r["terminated"] is None else f"{r['terminated']}/{r['n']}"] for r in rows]
    return markdown_table(["scenario", "model", "n", "score - fsmc's", "95 % CI", "verdict", "terminated"], body)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("board", help="a board's output folder (with leaderboard.json)")
    p.add_argument("--json", default=None, help="write the rows and the targets here")
    args = p.parse_args(argv)
    result = board_verdicts(args.board)
    print(verdict_table(result["rows"]))
    print(json.dumps(result["targets"], indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
