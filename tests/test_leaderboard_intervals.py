"""The overall row's intervals (issue 16 item 5): a paired two-stage bootstrap over scenarios and seeds,
90 % rank intervals, and a tie wherever the difference's interval includes 0."""

import numpy as np
import pytest

from fsmc_gym.experiments.leaderboard.intervals import bootstrap_overall, overall_intervals, paired_scores
from fsmc_gym.experiments.leaderboard.ranking import aggregate


def rows_of(scores):
    """``scores[agent][scenario] = [per-seed tracking decades]`` as board rows (0 N m: the floored term)."""
    return [{"agent": a, "scenario": s, "seed": k, "tracking_decades": v, "hf_torque_rms": 0.0, "torque_limit": 1500.0,
             "rmse": 1e-4, "terminated": False, "hf_power_share_1": 0.1, "hf_power_share_2": 0.1}
            for a, per in scores.items() for s, values in per.items() for k, v in enumerate(values)]


def test_a_constant_lead_on_wildly_varying_episodes_is_resolved_only_because_the_resampling_is_paired():
    """B is A plus 0.01 on every episode, and episodes vary by +-1 decade: the two overall intervals
    overlap almost wholly, but the paired difference is 0.01 in every resample, never 0."""
    rng = np.random.default_rng(0)
    base = {s: rng.normal(1.0, 1.0, 5).tolist() for s in ("s1", "s2", "s3", "s4")}
    scores = {"A": base, "B": {s: [v + 0.01 for v in vs] for s, vs in base.items()}}
    got = overall_intervals(rows_of(scores))
    a, b = got["A"], got["B"]
    assert b["rank"] == 1 and b["next"] == "A" and not b["tie"]
    assert b["diff_low"] == pytest.approx(0.01) and b["diff_high"] == pytest.approx(0.01)
    assert a["ci_low"] < b["ci_low"] < a["ci_high"]   # the unpaired intervals overlap
    assert (b["rank_low"], b["rank_high"]) == (1, 1) and "next" not in a


def test_two_agents_within_noise_are_a_tie():
    rng = np.random.default_rng(1)
    scores = {a: {s: rng.normal(1.0, 0.3, 5).tolist() for s in ("s1", "s2", "s3")} for a in ("A", "B")}
    first = min(("A", "B"), key=lambda a: -np.mean([np.mean(v) for v in scores[a].values()]))
    got = overall_intervals(rows_of(scores))
    assert got[first]["tie"] and got[first]["diff_low"] < 0 < got[first]["diff_high"]
    assert (got["A"]["rank_low"], got["A"]["rank_high"]) == (1, 2)


def test_the_point_estimate_and_rank_are_the_boards_and_the_interval_holds_them():
    rng = np.random.default_rng(2)
    scores = {a: {s: (rng.normal(0.3 * i, 0.2, 3)).tolist() for s in ("s1", "s2", "s3")} for i, a in enumerate("PQRS")}
    rows = rows_of(scores)
    table = [e for e in aggregate(rows, {"scenarios": ["s1", "s2", "s3"], "chatter_share": 0.5}) if e["scenario"] == "all"]
    got = overall_intervals(rows)
    for e in table:
        g = got[e["agent"]]
        assert g["score"] == pytest.approx(e["score"], rel=1e-12) and g["rank"] == e["rank"]
        assert g["ci_low"] <= g["score"] <= g["ci_high"] and g["rank_low"] <= g["rank"] <= g["rank_high"]
        assert (e["ci_low"], e["tie"]) == (g["ci_low"], g.get("tie"))   # attached to the board's overall row


def test_the_bootstrap_resamples_scenarios_and_then_seeds():
    """One agent, two scenarios of constant scores 0 and 1 (no seed noise): a resample's overall score
    is the share of scenario 2 among the two drawn, so only 0, 0.5 and 1 occur, a quarter, half and a
    quarter of the time; seeds of equal scores add nothing."""
    matrices = [np.zeros((1, 4)), np.ones((1, 3))]
    boot = bootstrap_overall(matrices, reps=20000)[:, 0]
    values, counts = np.unique(boot, return_counts=True)
    assert values.tolist() == [0.0, 0.5, 1.0]
    assert counts / counts.sum() == pytest.approx([0.25, 0.5, 0.25], abs=0.015)
    one = bootstrap_overall([np.array([[0.0, 1.0]])], reps=20000)[:, 0]   # one scenario, seeds 0 and 1
    values, counts = np.unique(one, return_counts=True)
    assert values.tolist() == [0.0, 0.5, 1.0] and counts / counts.sum() == pytest.approx([0.25, 0.5, 0.25], abs=0.015)


def test_the_bootstrap_is_reproducible():
    rng = np.random.default_rng(3)
    scores = {a: {s: rng.normal(1.0, 0.3, 5).tolist() for s in ("s1", "s2")} for a in ("A", "B", "C")}
    assert overall_intervals(rows_of(scores)) == overall_intervals(rows_of(scores))


def test_agents_on_different_episodes_are_refused_by_name():
    rows = rows_of({"A": {"s1": [1.0, 2.0]}, "B": {"s1": [1.0]}})
    with pytest.raises(ValueError, match=r"agent 'B' has seeds \[0\] on scenario 's1'.*same episodes"):
        paired_scores(rows)
