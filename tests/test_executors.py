"""The executors (fsmc_gym/experiments/executors.py): Ray tasks give the leaderboard the same cells
as the local process pool, and the same resume from the cells on disk."""

from __future__ import annotations

import json

import pytest

from fsmc_gym.experiments.executors import LocalExecutor, make_executor
from fsmc_gym.experiments.leaderboard import run_leaderboard

TIMING = ("predict_us", "wall_seconds")


def _suite(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text("agents: [ctc, bl-smc]\nscenarios: [paper, measurement_noise]\nseeds: [2000, 2001]\n"
                    "horizon: 1.5\n")
    return path


def _cells(result) -> dict:
    return {r["key"]: {k: v for k, v in r.items() if k not in TIMING} for r in result["rows"]}


def _square(x):
    return x * x


def test_local_executor_map_keeps_order_in_process_and_in_a_pool():
    for workers in (1, 2):
        assert LocalExecutor(workers).map(_square, [(i,) for i in range(5)]) == [0, 1, 4, 9, 16]


def test_ray_address_without_ray_executor_is_refused():
    with pytest.raises(ValueError, match="--ray-address"):
        make_executor("local", address="auto")
    with pytest.raises(ValueError, match="--executor 'dask'"):
        make_executor("dask")


def test_ray_executor_gives_the_local_pools_cells_and_resumes(tmp_path):
    ray = pytest.importorskip("ray")
    config = _suite(tmp_path)
    local = run_leaderboard(config, tmp_path / "local", workers=2, progress=False)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        with make_executor("ray") as executor:  # joins the Ray the test started, leaves it running
            remote = run_leaderboard(config, tmp_path / "ray", progress=False, executor=executor)
            assert remote["computed"] == len(local["rows"]) == 6  # paper is deterministic: one seed
            assert _cells(remote) == _cells(local)  # bit for bit apart from the timing columns
            # resume the same way: a cell removed from disk is the only one recomputed
            victim = next((tmp_path / "ray" / "cells").rglob("*.json"))
            victim.unlink()
            again = run_leaderboard(config, tmp_path / "ray", progress=False, executor=executor)
            assert (again["computed"], again["reused"]) == (1, 5)
            assert _cells(again) == _cells(local)
        assert ray.is_initialized()
    finally:
        ray.shutdown()
    table_local = json.loads((tmp_path / "local" / "leaderboard.json").read_text())["table"]
    table_ray = json.loads((tmp_path / "ray" / "leaderboard.json").read_text())["table"]
    assert [(e["agent"], e["scenario"], e["rank"], e["score"]) for e in table_local] == \
           [(e["agent"], e["scenario"], e["rank"], e["score"]) for e in table_ray]
