"""The exact weights where adjacent agents swap (fsmc_gym/experiments/leaderboard/crossings.py)."""

from __future__ import annotations

import math

import pytest

from fsmc_gym.experiments.leaderboard.crossings import crossing_sentence, crossing_weights
from fsmc_gym.experiments.leaderboard.ranking import rank_agents
from fsmc_gym.experiments.leaderboard.results import load_results

W = 10.0
TERMS = {"a": (1.0, 0.05), "b": (0.9, 0.02), "c": (0.5, 0.03), "d": (0.1, 0.04)}
"""(mean tracking decades T, mean chattering term c) per agent: the score is T - w c."""


def table(weight: float = W) -> list[dict]:
    scores = {a: t - weight * c for a, (t, c) in TERMS.items()}
    ranks = rank_agents(scores)
    return [{"scenario": "all", "agent": a, "rank": ranks[a], "score": scores[a], "tracking_decades": t,
             "chattering_decades": weight * c} for a, (t, c) in TERMS.items()]


def test_the_crossing_is_where_the_two_scores_meet_and_the_order_flips_past_it():
    found = crossing_weights(table(), W)
    assert [(e["agent"], e["next"]) for e in found] == [("b", "a"), ("a", "c"), ("c", "d")]
    b_a = found[0]
    assert b_a["crossing"] == pytest.approx((0.9 - 1.0) / (0.02 - 0.05))  # 3.33: a leads below it
    assert b_a["leads_above"] == "b" and not b_a["near"]  # 3.33 < 10 / 2
    for e in found:
        if e["crossing"] is None:
            continue
        for w in (e["crossing"] * 0.99, e["crossing"] * 1.01):
            ranks = rank_agents({a: t - w * c for a, (t, c) in TERMS.items()})
            leader = min((e["agent"], e["next"]), key=ranks.get)
            assert (leader == e["leads_above"]) == (w > e["crossing"])
    assert found[2]["crossing"] is None  # c tracks better and chatters less than d: they never cross


def test_a_crossing_near_the_boards_weight_is_named():
    terms = {"x": (1.0, 0.02), "y": (1.1, 0.03)}  # cross at w = 10
    rows = [{"scenario": "all", "agent": a, "rank": i + 1, "tracking_decades": t, "chattering_decades": 12 * c}
            for i, (a, (t, c)) in enumerate(sorted(terms.items(), key=lambda kv: -(kv[1][0] - 12 * kv[1][1])))]
    (e,) = crossing_weights(rows, 12.0)
    assert math.isclose(e["crossing"], 10.0) and e["near"]
    assert "x / y at w = 10" in crossing_sentence([e], 12.0) or "y / x at w = 10" in crossing_sentence([e], 12.0)
    with pytest.raises(ValueError, match="chattering weight > 0"):
        crossing_weights(rows, 0.0)


def test_the_shipped_board_sits_on_break_even_points_computed_by_hand():
    """Issue 24: adjacent agents that swap near the board's w = 10. On the shipped board ppo and
    bl-smc-matched cross at w = 10.7, from their overall tracking and chattering decades by hand:
    ``w* = (T_a - T_b) / (c_a - c_b)`` with ``c = chattering decades / w``."""
    results = load_results()
    found = {(e["agent"], e["next"]): e for e in crossing_weights(results["table"], W)}
    overall_rows = {e["agent"]: e for e in results["table"] if e["scenario"] == "all"}
    a, b = overall_rows["ppo"], overall_rows["bl-smc-matched"]
    by_hand = (a["tracking_decades"] - b["tracking_decades"]) / ((a["chattering_decades"] - b["chattering_decades"]) / W)
    pair = found[("ppo", "bl-smc-matched")]
    assert pair["crossing"] == pytest.approx(by_hand, rel=1e-9) and pair["crossing"] == pytest.approx(10.7, abs=0.05)
    assert pair["near"] and pair["leads_above"] == "bl-smc-matched"  # above w*, the smoother agent leads
