"""The suite's participation ratio (fsmc_gym/experiments/leaderboard/redundancy.py) against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsmc_gym.experiments.leaderboard.redundancy import participation, participation_sentence
from fsmc_gym.experiments.leaderboard.results import load_results

HELMERT = np.array([[1, -1, 0, 0], [1, 1, -2, 0], [1, 1, 1, -3]], dtype=float).T
"""Four agents' scores on three scenarios: centred, mutually orthogonal columns (uncorrelated)."""


def table(columns: np.ndarray, names=None) -> list[dict]:
    names = names or [f"s{j}" for j in range(columns.shape[1])]
    entries = [{"agent": f"a{i}", "scenario": s, "score": float(columns[i, j])}
               for i in range(columns.shape[0]) for j, s in enumerate(names)]
    return entries + [{"agent": f"a{i}", "scenario": "all", "score": 0.0} for i in range(columns.shape[0])]


def test_uncorrelated_scenarios_count_each():
    found = participation(table(HELMERT + 5.0))
    assert math.isclose(found["ratio"], 3.0, rel_tol=1e-12) and found["duplicates"] == []


def test_scenarios_that_order_and_space_the_agents_alike_count_once():
    base = HELMERT[:, :1]
    found = participation(table(np.hstack([base, 3 * base - 2, 0.5 * base + 7])))
    assert math.isclose(found["ratio"], 1.0, rel_tol=1e-12)
    assert [(a, b) for a, b, _ in found["duplicates"]] == [("s0", "s1"), ("s0", "s2"), ("s1", "s2")]


def test_a_duplicated_scenario_beside_an_independent_one():
    # C = [[1, 1, 0], [1, 1, 0], [0, 0, 1]]: tr(C)^2 / tr(C^2) = 9 / 5
    cols = np.hstack([HELMERT[:, :1], 2 * HELMERT[:, :1], HELMERT[:, 1:2]])
    found = participation(table(cols, ["paper", "twin", "other"]))
    assert math.isclose(found["ratio"], 9 / 5, rel_tol=1e-12)
    assert [(a, b) for a, b, _ in found["duplicates"]] == [("paper", "twin")]
    assert "1.8 of 3 scenarios (below half" not in participation_sentence(found)  # 1.8 > 1.5: above
    assert "1.8 of 3 scenarios (above half" in participation_sentence(found) and "paper and twin" in \
        participation_sentence(found)


def test_a_scenario_where_every_agent_scores_the_same_is_left_out_and_named():
    cols = np.hstack([HELMERT, np.full((4, 1), 2.0)])
    found = participation(table(cols))
    assert found["constant"] == ["s3"] and found["scenarios"] == ["s0", "s1", "s2"]
    assert math.isclose(found["ratio"], 3.0, rel_tol=1e-12)
    assert "left out (every agent scores the same): s3" in participation_sentence(found)


@pytest.mark.parametrize("cols", [HELMERT[:, :1], HELMERT[:2, :]])
def test_too_small_a_board_has_no_ratio(cols):
    assert participation(table(cols)) is None
    assert "needs at least two scenarios and three agents" in participation_sentence(None)


def test_the_shipped_board_is_what_the_issue_measured():
    """Issue 24 measured 1.2 of 19 on the board then shipped (1.5 with the matched baselines and the ablation
    apart; 1.7 of 22 with the hardware-like sensing and drives): the suite asks far fewer questions than it
    has scenarios."""
    found = participation(load_results()["table"])
    assert len(found["scenarios"]) == 22 and found["ratio"] < 22 / 2
