"""Issue 16 item 8's target verdicts off a board (fsmc_gym/experiments/training/paired.py)."""

import json
import math

import pytest

from fsmc_gym.experiments.leaderboard.cells import checksum
from fsmc_gym.experiments.leaderboard.seeds import RUN_SCHEMA
from fsmc_gym.experiments.training.paired import board_verdicts, paired_difference


def test_the_paired_interval_is_the_t_interval_of_the_differences():
    """By hand: differences 0.1, 0.2, 0.3 have mean 0.2, sd 0.1, t_0.975(2) = 4.302653, half 0.248414."""
    got = paired_difference([1.1, 2.2, 3.3], [1.0, 2.0, 3.0])
    assert got["n"] == 3 and got["diff"] == pytest.approx(0.2)
    assert got["high"] - got["diff"] == pytest.approx(4.302653 * 0.1 / math.sqrt(3), rel=1e-6)
    assert got["verdict"] == "tie"                       # the interval [-0.048, 0.448] includes 0
    assert paired_difference([1.1, 2.1, 3.1], [1.0, 2.0, 3.0])["verdict"] == "better"   # constant +0.1: no spread
    assert paired_difference([0.9, 1.85], [1.0, 2.0])["verdict"] == "tie"     # t(1) = 12.7: wide
    assert paired_difference([0.5], [0.7]) == {"n": 1, "diff": pytest.approx(-0.2), "low": pytest.approx(-0.2),
                                               "high": pytest.approx(-0.2), "verdict": "worse"}
    with pytest.raises(ValueError, match="same non-empty episodes"):
        paired_difference([1.0, 2.0], [1.0])


def _cell(agent, scenario, seed, score, terminated=False):
    return {"agent": agent, "scenario": scenario, "seed": seed, "score": score, "terminated": terminated}


def _stored(scores: list[float]) -> str:
    """A training seed's stored run result as the board writes it (schema, result, checksum)."""
    result = {"scores": scores}
    return json.dumps({"schema": RUN_SCHEMA, "result": result, "sha256": checksum({"result": result})})


def test_board_verdicts_pair_each_model_with_fsmc_on_the_same_seeds(tmp_path):
    cells = [_cell("fsmc", "a", s, v) for s, v in ((2000, 1.0), (2001, 1.2), (2002, 0.8))]
    cells += [_cell("ppo-residual", "a", s, v) for s, v in ((2002, 0.7), (2000, 0.9), (2001, 1.1))]   # order: by seed
    cells += [_cell("ppo", "a", s, 2.0, terminated=s == 2001) for s in (2000, 2001, 2002)]
    cells += [_cell("fsmc", "b", 2000, 1.0), _cell("ppo-residual", "b", 2000, 1.0), _cell("ppo", "b", 2000, 0.0)]
    (tmp_path / "leaderboard.json").write_text(json.dumps(
        {"config": {"agents": ["fsmc", "ppo", "ppo-residual"], "scenarios": ["a", "b"]}, "cells": cells}))
    seed_dir = tmp_path / "seeds" / "ppo-residual" / "seed-1"
    seed_dir.mkdir(parents=True)
    (seed_dir / "a.json").write_text(_stored([1.5, 1.7, 1.3]))     # +0.5 on each episode
    (seed_dir / "b.json").write_text(_stored([1.0]))
    result = board_verdicts(tmp_path)
    rows = {(r["scenario"], r["model"]): r for r in result["rows"]}
    assert rows["a", "ppo-residual"]["diff"] == pytest.approx(-0.1) and rows["a", "ppo-residual"]["verdict"] == "worse"
    assert rows["a", "ppo-residual[1]"]["verdict"] == "better" and rows["b", "ppo-residual"]["verdict"] == "tie"
    assert rows["a", "ppo"]["terminated"] == 1 and rows["b", "ppo"]["verdict"] == "worse"
    targets = result["targets"]
    assert targets["ppo-residual"] == {"better": 0, "tie": 1, "worse": ["a"], "met": False}
    assert targets["ppo-residual[1]"]["met"] and targets["ppo-residual[1]"]["better"] == 1
    assert targets["ppo"]["terminated_in"] == {"a": 1} and not targets["ppo"]["met"]


def test_a_stored_seed_result_whose_checksum_does_not_match_is_refused_naming_it(tmp_path):
    (tmp_path / "leaderboard.json").write_text(json.dumps(
        {"config": {"agents": ["fsmc", "ppo-residual"], "scenarios": ["a"]},
         "cells": [_cell("fsmc", "a", 2000, 1.0), _cell("ppo-residual", "a", 2000, 1.0)]}))
    seed_dir = tmp_path / "seeds" / "ppo-residual" / "seed-0"
    seed_dir.mkdir(parents=True)
    edited = json.loads(_stored([1.0]))
    edited["result"]["scores"] = [9.0]  # a score changed by hand
    (seed_dir / "a.json").write_text(json.dumps(edited))
    with pytest.raises(ValueError, match=r"seed-0/a.json: not a whole stored run result"):
        board_verdicts(tmp_path)
