"""The leaderboard's ranking and aggregation rules on hand-built tables whose order is known (issues 10, 16).

The rule (printed in ``leaderboard.md``, :mod:`fsmc_gym.experiments.leaderboard.ranking`): agents rank
by score, highest first -- the mean over scenarios of each scenario's mean (over seeds) cell score
``tracking_decades - w max(hf, floor) / u_max`` (:mod:`.score`), scenarios weighted equally; ties by
name. Beside it, per scenario, the Pareto front of (RMSE, floored HF torque).
Confidence intervals are checked against Student-t quantiles in closed form (1 and 2 degrees of freedom).
"""

import math

import numpy as np
import pytest

from fsmc_gym.experiments.leaderboard.ranking import aggregate, mean_ci, ranks_by_weight, student_t_cdf, \
    t_quantile, t_quantile_975

CFG = {"scenarios": ["s1", "s2"], "chatter_share": 0.5}
LIMIT = 1000.0          # N m: with w = 10, chattering_decades = hf / 100
FLOOR = 2 * LIMIT / 2 ** 16   # 0.0305 N m


def cell(agent, scenario, tracking, hf, rmse=1e-4, share=0.1, terminated=False, **extra):
    """A row with the score's inputs (tracking decades, HF torque, torque limit) and the Pareto axes."""
    return {"agent": agent, "scenario": scenario, "seed": 0, "tracking_decades": tracking, "hf_torque_rms": hf,
            "torque_limit": LIMIT, "rmse": rmse, "hf_power_share_1": share, "hf_power_share_2": share,
            "terminated": terminated, **extra}


# scores by hand (w = 10): s1 A 1.0 - 0.01 = 0.99, B 1.2 - 0.5 = 0.70, C 0.8 - FLOOR / 100, D 0.5 - 0.02 = 0.48;
# s2 A 0.99, B 1.3 - 0.1 = 1.20, C 0.85 - FLOOR / 100, D 1.4 - FLOOR / 100 (its 0 N m floored);
# over both (equal weights): A 0.99, B 0.95, C 0.825 - FLOOR / 100, D 0.94 - FLOOR / 200
ROWS = [
    cell("A", "s1", 1.0, 1.0, rmse=1e-4), cell("A", "s2", 1.0, 1.0),
    cell("B", "s1", 1.2, 50.0, rmse=5e-5, share=0.9), cell("B", "s2", 1.3, 10.0),
    cell("C", "s1", 0.8, 1e-9, rmse=3e-4), cell("C", "s2", 0.85, 1e-9),
    cell("D", "s1", 0.5, 2.0, rmse=2e-4, terminated=True), cell("D", "s2", 1.4, 0.0),
]


def order(table, scenario):
    entries = [e for e in table if e["scenario"] == scenario]
    assert [e["rank"] for e in entries] == list(range(1, len(entries) + 1))
    return [e["agent"] for e in entries]


def by(table, scenario, agent):
    (entry,) = [e for e in table if e["scenario"] == scenario and e["agent"] == agent]
    return entry


def test_ranking_over_all_scenarios():
    table = aggregate(ROWS, CFG)
    assert order(table, "all") == ["A", "B", "D", "C"]
    assert [by(table, "all", a)["score"] for a in "ABCD"] == pytest.approx(
        [0.99, 0.95, 0.825 - FLOOR / 100, 0.94 - FLOOR / 200], rel=1e-12)
    assert [by(table, "all", a)["tracking_decades"] for a in "ABCD"] == pytest.approx([1.0, 1.25, 0.825, 0.95])
    assert by(table, "all", "B")["chattering_decades"] == pytest.approx(0.3)   # (0.5 + 0.1) / 2: the column's terms
    assert [e["scenario"] for e in table] == ["all"] * 4 + ["s1"] * 4 + ["s2"] * 4


def test_ranking_per_scenario():
    table = aggregate(ROWS, CFG)
    assert order(table, "s1") == ["A", "C", "B", "D"]
    assert order(table, "s2") == ["D", "B", "A", "C"]  # D did not terminate in s2


def test_pareto_front_and_dominated_by():
    table = aggregate(ROWS, CFG)
    # s1 (RMSE, floored HF): A (1e-4, 1), B (5e-5, 50), C (3e-4, floor), D (2e-4, 2): A dominates D only
    assert {a: by(table, "s1", a)["dominated_by"] for a in "ABCD"} == {"A": [], "B": [], "C": [], "D": ["A"]}
    # s2, all at RMSE 1e-4: C (1e-9 N m) and D (0 N m) are both at the floor: equal, neither dominates
    # the other (unfloored, D would dominate C); both dominate A (1 N m) and B (10 N m)
    assert {a: by(table, "s2", a)["dominated_by"] for a in "ABCD"} == {"A": ["C", "D"], "B": ["A", "C", "D"],
                                                                        "C": [], "D": []}
    assert by(table, "all", "D")["pareto_in"] == ["s2"] and by(table, "all", "A")["pareto_in"] == ["s1"]
    assert by(table, "s2", "C")["hf_scored"] == by(table, "s2", "D")["hf_scored"] == pytest.approx(FLOOR)


def test_the_chattering_flag_is_display_only():
    table = aggregate(ROWS, CFG)
    assert by(table, "s1", "B")["chatters"] and by(table, "all", "B")["chatters_in"] == ["s1"]
    assert by(table, "all", "B")["rank"] == 2  # flagged and still above C and D: the flag decides no rank
    flagless = aggregate(ROWS, {**CFG, "chatter_share": 1.0})
    assert order(flagless, "all") == order(table, "all")


def test_ranks_against_the_chattering_weight_by_hand():
    """w = 0 ranks by tracking alone (B 1.25, A 1.0, D 0.95, C 0.825); w = 100: A 0.9, D 0.3 / 1.4
    (0.848), C 0.822, B -1.75 (its 50 N m and 10 N m cost 5 and 1 decades)."""
    got = ranks_by_weight(ROWS, [0.0, 10.0, 100.0])
    assert got == {0.0: {"B": 1, "A": 2, "D": 3, "C": 4}, 10.0: {"A": 1, "B": 2, "D": 3, "C": 4},
                   100.0: {"A": 1, "D": 2, "C": 3, "B": 4}}
    assert aggregate(ROWS, {**CFG, "chattering_weight": 100.0})[0]["agent"] == "A"
    assert [e["agent"] for e in aggregate(ROWS, {**CFG, "chattering_weight": 0.0}) if e["scenario"] == "all"] == \
        ["B", "A", "D", "C"]


def test_an_agent_without_a_finite_score_ranks_last():
    rows = [cell("N", "s1", float("nan"), 0.0), cell("M", "s1", 0.1, 0.0)]
    assert order(aggregate(rows, {"scenarios": ["s1"], "chatter_share": 0.5}), "s1") == ["M", "N"]


def test_all_scenario_means_weigh_every_scenario_equally():
    """Three seeds in s1 weigh as much as the one seed of s2: the mean of the scenario means."""
    rows = [cell("A", "s1", t, 0.0, rmse=r) for t, r in ((0.1, 1.0), (0.2, 2.0), (0.3, 3.0))] + \
        [cell("A", "s2", 0.8, 0.0, rmse=10.0)]
    table = aggregate(rows, CFG)
    assert by(table, "all", "A")["score"] == pytest.approx(0.5 - FLOOR / 100, rel=1e-12)
    assert by(table, "all", "A")["rmse"] == pytest.approx(6.0)
    assert by(table, "all", "A")["episodes"] == 4 and by(table, "s1", "A")["episodes"] == 3
    assert by(table, "s1", "A")["rmse"] == pytest.approx(2.0)
    assert by(table, "s1", "A")["rmse_ci"] == pytest.approx(4.302652729911275 / math.sqrt(3), rel=1e-9)


def t975_closed_form(dof):
    """Student-t 97.5 % quantiles in closed form: Cauchy for 1 dof, ``(2p - 1) / sqrt(2 p (1 - p))`` for 2."""
    p = 0.975
    return {1: math.tan(math.pi * (p - 0.5)), 2: (2 * p - 1) / math.sqrt(2 * p * (1 - p))}[dof]


@pytest.mark.parametrize("dof", [1, 2])
def test_t_quantile_against_its_closed_form(dof):
    assert t_quantile_975(dof) == pytest.approx(t975_closed_form(dof), rel=1e-9)


T_CDF = {1: lambda t: 0.5 + math.atan(t) / math.pi, 2: lambda t: 0.5 + t / (2 * math.sqrt(2 + t * t)),
         4: lambda t: 0.5 + (t / math.sqrt(4 + t * t)) * (3 / 4) * (1 - t * t / (3 * (4 + t * t)))}
"""Student's t CDF in closed form for 1, 2 and 4 degrees of freedom."""


@pytest.mark.parametrize("dof", [1, 2, 4])
@pytest.mark.parametrize("t", [-30.0, -2.5, -0.4, 0.0, 0.3, 1.0, 4.0, 60.0])
def test_student_t_cdf_against_closed_forms(dof, t):
    assert student_t_cdf(t, dof) == pytest.approx(T_CDF[dof](t), rel=1e-10, abs=1e-13)


@pytest.mark.parametrize("dof", [1, 2, 4])
@pytest.mark.parametrize("p", [0.01, 0.2, 0.5, 0.9, 0.975, 0.999])
def test_t_quantile_inverts_the_closed_form_cdf(dof, p):
    q = t_quantile(p, dof)
    assert T_CDF[dof](q) == pytest.approx(p, rel=1e-9, abs=1e-12)


def test_t_quantile_refuses_bad_arguments():
    for p in (0.0, 1.0, -0.1, 1.5):
        with pytest.raises(ValueError, match="p must lie"):
            t_quantile(p, 3)
    with pytest.raises(ValueError, match="dof"):
        student_t_cdf(1.0, 0)


def test_t_quantiles_fall_towards_the_normal_one():
    quantiles = [t_quantile_975(d) for d in (1, 2, 3, 5, 10, 30, 1000)]
    assert all(a > b for a, b in zip(quantiles, quantiles[1:]))
    assert t_quantile_975(1000) == pytest.approx(1.962339, rel=1e-5)  # tables: 1.9623 (normal: 1.95996)
    assert t_quantile_975(4) == pytest.approx(2.776445, rel=1e-6) and t_quantile_975(9) == pytest.approx(2.262157, rel=1e-6)
    assert t_quantile_975(11) == pytest.approx(2.200985, rel=1e-6)  # between the tabulated 10 and 12


def test_mean_ci_by_hand():
    """Two values 1 and 3: mean 2, sample sd sqrt 2, half-width t(1) sqrt 2 / sqrt 2 = t(1) = 12.706."""
    mean, half = mean_ci([1.0, 3.0])
    assert mean == 2.0 and half == pytest.approx(t975_closed_form(1), rel=1e-9)
    values = [2.0, 4.0, 9.0]  # mean 5, sd = sqrt(((-3)^2 + (-1)^2 + 4^2) / 2) = sqrt 13
    mean, half = mean_ci(values)
    assert mean == pytest.approx(5.0)
    assert half == pytest.approx(t975_closed_form(2) * math.sqrt(13.0) / math.sqrt(3.0), rel=1e-9)


def test_mean_ci_ignores_missing_values_and_reports_degenerate_cases():
    assert mean_ci([1.0, None, float("nan"), 3.0, float("inf")]) == mean_ci([1.0, 3.0])
    assert mean_ci([7.0]) == (7.0, 0.0)
    mean, half = mean_ci([None, float("nan")])
    assert math.isnan(mean) and math.isnan(half)
    assert mean_ci(np.full(5, 2.5).tolist()) == (2.5, 0.0)


def test_aggregate_reads_a_typed_config_like_a_mapping():
    from fsmc_gym.experiments.leaderboard.config import LeaderboardConfig

    rows = [cell("ctc", "paper", 0.5, 0.0, share=0.55), cell("fsmc", "paper", 0.9, 0.0)]
    typed = LeaderboardConfig(agents=("ctc", "fsmc"), scenarios=("paper",), chatter_share=0.5)
    assert order(aggregate(rows, typed), "paper") == ["fsmc", "ctc"] and by(aggregate(rows, typed), "paper", "ctc")["chatters"]
    typed = LeaderboardConfig(agents=("ctc", "fsmc"), scenarios=("paper",), chatter_share=0.6)
    assert order(aggregate(rows, typed), "paper") == ["fsmc", "ctc"]  # the flag moves nothing


@pytest.mark.parametrize("dof", [1, 3, 30])
def test_student_t_cdf_at_the_ends_and_the_centre(dof):
    assert student_t_cdf(math.inf, dof) == 1.0 and student_t_cdf(-math.inf, dof) == 0.0
    assert student_t_cdf(0.0, dof) == 0.5


# ------------------------------------------------------------------------------------ added for mutation testing
# A in s1 only (one seed, 0.9 decades, 0 N m); B in s1 (two seeds, both terminated) and s2 (one seed),
# 0.95 - w 0.008 in every cell (8 N m of 1000): 0.87 at w = 10, 0.91 at w = 5, 0.79 at w = 20. Overall
# A 0.9 - w FLOOR / 1000 > B 0.87 at w = 10; w = 5 puts B (0.91) above A, w = 20 moves nothing.
UNEVEN = [cell("A", "s1", 0.90, 0.0, share=0.1),
          cell("B", "s1", 0.95, 8.0, share=0.9, terminated=True, seed=1),
          cell("B", "s1", 0.95, 8.0, share=0.9, terminated=True, seed=2), cell("B", "s2", 0.95, 8.0, share=0.1)]


def test_ranks_by_weight_mean_over_seeds_then_over_scenarios():
    """An agent's score is the mean of its scenario means whatever the number of scenarios and seeds:
    a sum (or a mean times the count) would lift B, seen in two scenarios and three cells, above A."""
    assert ranks_by_weight(UNEVEN, [5.0, 10.0, 20.0]) == {5.0: {"B": 1, "A": 2}, 10.0: {"A": 1, "B": 2},
                                                          20.0: {"A": 1, "B": 2}}


def test_overall_entry_counts_scenarios_terminations_and_chattering():
    table = aggregate(UNEVEN, CFG)
    assert order(table, "all") == ["A", "B"]
    assert [by(table, "all", a)["score"] for a in "AB"] == pytest.approx([0.9 - FLOOR / 100, 0.87], rel=1e-12)
    a, b = by(table, "all", "A"), by(table, "all", "B")
    assert (a["scenarios"], b["scenarios"]) == (1, 2) and (a["episodes"], b["episodes"]) == (1, 3)
    assert by(table, "s1", "B")["terminated"] == 2 and by(table, "s2", "B")["terminated"] == 0
    assert (a["terminated"], b["terminated"]) == (0, 2)
    assert b["chatters"] is True and b["chatters_in"] == ["s1"] and a["chatters"] is False
    # the overall entry is a mean of scenario means: no t interval is claimed for it, and A and B ran
    # different episodes, so no paired bootstrap either (the reason is kept)
    assert all(e[m + "_ci"] == 0.0 for e in (a, b) for m in ("score", "rmse", "hf_torque_rms"))
    assert a["ci_low"] is None and a["tie"] is None and "same episodes" in a["intervals_error"]


def test_the_chattering_flag_needs_a_share_strictly_above_the_threshold():
    rows = [cell("A", "s1", 0.9, 0.0, share=0.5), cell("B", "s1", 0.9, 0.0, share=0.5000001)]
    table = aggregate(rows, {"scenarios": ["s1"], "chatter_share": 0.5})
    assert by(table, "s1", "A")["chatters"] is False and by(table, "s1", "B")["chatters"] is True


def test_dominated_by_with_a_tie_on_one_axis_and_a_missing_value():
    """Q ties P's RMSE with a larger HF torque: dominated by P. R has no RMSE (NaN counts as the worst):
    dominated by P and Q, both better on HF as well. S equals P: neither dominates the other."""
    from fsmc_gym.experiments.leaderboard.ranking import dominated_by

    entries = [{"agent": "P", "rmse": 1e-4, "hf_scored": 1.0}, {"agent": "Q", "rmse": 1e-4, "hf_scored": 3.0},
               {"agent": "R", "rmse": float("nan"), "hf_scored": 5.0},
               {"agent": "S", "rmse": 1e-4, "hf_scored": 1.0}]
    assert dominated_by(entries) == {"P": [], "Q": ["P", "S"], "R": ["P", "Q", "S"], "S": []}


def test_a_missing_score_ranks_last_whatever_its_name():
    from fsmc_gym.experiments.leaderboard.ranking import rank_agents

    assert rank_agents({"A": float("nan"), "B": 0.1, "C": -5.0}) == {"B": 1, "C": 2, "A": 3}
    assert rank_agents({"A": 0.2, "B": 0.2, "C": 0.3}) == {"C": 1, "A": 2, "B": 3}  # a tie: by name


@pytest.mark.parametrize("p", [0.0, 1.0])
def test_t_quantile_refuses_the_ends_naming_the_value(p):
    with pytest.raises(ValueError, match=rf"p must lie in \(0, 1\), got {p!r}$"):
        t_quantile(p, 3)
