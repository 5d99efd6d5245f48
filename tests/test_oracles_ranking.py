"""The leaderboard's ranking and aggregation rules on hand-built tables whose order is known (issue 12).

The rule (printed in ``leaderboard.md``): agents with terminated episodes rank last; then an agent
that chatters (HF share above ``chatter_share`` on a joint) ranks after every agent that does not --
over all scenarios by the number of scenarios in which it chatters; within a group by mean RMSE.
The HF shares here lie between the threshold and twice the threshold (a share cannot exceed 1, so a
doubled threshold of 0.5 would let nobody chatter), and on it exactly (not above: no chattering).
Confidence intervals are checked against Student-t quantiles in closed form (1 and 2 degrees of freedom).
"""

import math

import numpy as np
import pytest

from fsmc_gym.experiments.leaderboard.ranking import aggregate, mean_ci, student_t_cdf, t_quantile, t_quantile_975

CFG = {"scenarios": ["s1", "s2"], "chatter_share": 0.5}


def cell(agent, scenario, rmse, hf1=0.1, hf2=0.1, terminated=False, **extra):
    return {"agent": agent, "scenario": scenario, "rmse": rmse, "hf_power_share_1": hf1,
            "hf_power_share_2": hf2, "terminated": terminated, **extra}


# A ranks first everywhere it can; B tracks better but chatters in s1 (share 0.7 on joint 2); C is
# clean and worse than A; D chatters in both scenarios; E tracks best but terminated once in s1;
# F chatters in s2 only (0.6 on joint 1) and tracks worst.
ROWS = [
    cell("A", "s1", 1.0e-3), cell("A", "s2", 1.0e-3),
    cell("B", "s1", 0.5e-3, hf2=0.7), cell("B", "s2", 0.5e-3),
    cell("C", "s1", 2.0e-3), cell("C", "s2", 2.0e-3),
    cell("D", "s1", 0.1e-3, hf1=0.9), cell("D", "s2", 0.1e-3, hf1=0.9),
    cell("E", "s1", 0.01e-3, terminated=True), cell("E", "s2", 0.01e-3),
    cell("F", "s1", 3.0e-3), cell("F", "s2", 3.0e-3, hf1=0.6),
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
    # clean by RMSE; then one chattering scenario (B before F by RMSE); then two (D); terminated last
    assert order(table, "all") == ["A", "C", "B", "F", "D", "E"]
    assert [e["scenario"] for e in table] == ["all"] * 6 + ["s1"] * 6 + ["s2"] * 6


def test_ranking_per_scenario():
    table = aggregate(ROWS, CFG)
    assert order(table, "s1") == ["A", "C", "F", "D", "B", "E"]  # chatterers D, B by RMSE; E terminated
    assert order(table, "s2") == ["E", "B", "A", "C", "D", "F"]  # E did not terminate in s2


def test_chattering_is_counted_per_scenario():
    table = aggregate(ROWS, CFG)
    assert by(table, "all", "D")["chatters_in"] == ["s1", "s2"]
    assert by(table, "all", "B")["chatters_in"] == ["s1"] and by(table, "all", "B")["chatters"]
    assert by(table, "all", "F")["chatters_in"] == ["s2"]
    assert not by(table, "all", "A")["chatters"] and by(table, "all", "A")["chatters_in"] == []
    assert by(table, "s1", "B")["chatters"] and not by(table, "s2", "B")["chatters"]
    assert by(table, "all", "E")["terminated"] == 1 and by(table, "s2", "E")["terminated"] == 0


def test_a_share_at_the_threshold_does_not_chatter_and_the_threshold_is_the_configs():
    rows = [cell("P", "s1", 2e-3, hf1=0.5), cell("Q", "s1", 1e-3, hf2=0.55)]
    table = aggregate(rows, {"scenarios": ["s1"], "chatter_share": 0.5})
    assert order(table, "s1") == ["P", "Q"]
    assert not by(table, "s1", "P")["chatters"] and by(table, "s1", "Q")["chatters"]
    table = aggregate(rows, {"scenarios": ["s1"], "chatter_share": 0.6})
    assert order(table, "s1") == ["Q", "P"]  # nobody chatters: by RMSE


def test_an_agent_without_a_finite_rmse_ranks_after_the_finite_ones():
    rows = [cell("N", "s1", float("nan")), cell("M", "s1", 5e-3)]
    assert order(aggregate(rows, {"scenarios": ["s1"], "chatter_share": 0.5}), "s1") == ["M", "N"]


def test_all_scenario_means_are_over_cells():
    """Three seeds in s1 weigh three times the one seed of s2: the mean over cells, not over scenarios."""
    rows = [cell("A", "s1", r) for r in (1.0, 2.0, 3.0)] + [cell("A", "s2", 10.0)]
    table = aggregate(rows, CFG)
    assert by(table, "all", "A")["rmse"] == pytest.approx(4.0)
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

    rows = [cell("ctc", "paper", 1e-3, hf1=0.55), cell("fsmc", "paper", 2e-3)]
    typed = LeaderboardConfig(agents=("ctc", "fsmc"), scenarios=("paper",), chatter_share=0.5)
    assert order(aggregate(rows, typed), "paper") == ["fsmc", "ctc"]
    typed = LeaderboardConfig(agents=("ctc", "fsmc"), scenarios=("paper",), chatter_share=0.6)
    assert order(aggregate(rows, typed), "paper") == ["ctc", "fsmc"]


@pytest.mark.parametrize("dof", [1, 3, 30])
def test_student_t_cdf_at_the_ends_and_the_centre(dof):
    assert student_t_cdf(math.inf, dof) == 1.0 and student_t_cdf(-math.inf, dof) == 0.0
    assert student_t_cdf(0.0, dof) == 0.5
