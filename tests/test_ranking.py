"""Properties of the leaderboard's score ranking (issue 10 item 2): invariant to the order of agents
and of seeds, monotone in each term, and terminated episodes scored through the score itself."""

import random
from types import SimpleNamespace

import numpy as np
import pytest

from fsmc_gym.experiments.leaderboard.ranking import aggregate
from fsmc_gym.experiments.leaderboard.score import cell_score, full_window_steps, score_terms
from fsmc_gym.scenario import load_scenario

SCENARIOS = ["s1", "s2", "s3"]
CFG = {"scenarios": SCENARIOS, "chatter_share": 0.5}


def random_rows(rng: random.Random, agents=8, seeds=3):
    rows = []
    for a in range(agents):
        for s in SCENARIOS:
            for seed in range(seeds):
                t, c = rng.uniform(0.2, 1.0), rng.uniform(0.0, 1.0)
                rows.append({"agent": f"a{a}", "scenario": s, "seed": seed, "tracking_term": t, "chattering_term": c,
                             "penalty_term": 0.0, "tracking_weight": 1.0, "chattering_weight": 0.1,
                             "score": t - 0.1 * c, "rmse": rng.uniform(1e-5, 1e-3),
                             "hf_torque_rms": rng.uniform(0, 10), "terminated": False})
    return rows


def ranks(table):
    return {(e["scenario"], e["agent"]): e["rank"] for e in table}


@pytest.mark.parametrize("seed", range(5))
def test_ranking_is_invariant_to_the_order_of_agents_and_seeds(seed):
    rng = random.Random(seed)
    rows = random_rows(rng)
    base = aggregate(rows, CFG)
    shuffled = rows[:]
    rng.shuffle(shuffled)
    again = aggregate(shuffled, CFG)
    assert ranks(again) == ranks(base)
    assert [(e["scenario"], e["agent"], e["score"]) for e in again] == [(e["scenario"], e["agent"], e["score"])
                                                                         for e in base]
    assert {k: e["dominated_by"] for e in again for k in [(e["scenario"], e["agent"])] if e["scenario"] != "all"} == \
        {k: e["dominated_by"] for e in base for k in [(e["scenario"], e["agent"])] if e["scenario"] != "all"}


@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("term", ["tracking_term", "chattering_term"])
def test_an_agent_made_better_on_one_term_never_drops(seed, term):
    rng = random.Random(100 + seed)
    rows = random_rows(rng)
    before = ranks(aggregate(rows, CFG))
    agent, scenario = f"a{rng.randrange(8)}", rng.choice(SCENARIOS)
    for r in rows:
        if r["agent"] == agent and r["scenario"] == scenario:
            r[term] += 0.05 if term == "tracking_term" else -min(0.05, r[term])
            r["score"] = cell_score(r)
    after = ranks(aggregate(rows, CFG))
    assert after[("all", agent)] <= before[("all", agent)]
    assert after[(scenario, agent)] <= before[(scenario, agent)]


def record(n_lived, n_total, dt, terminated):
    t = np.arange(n_lived + 1) * dt
    return SimpleNamespace(t=t, tracking=np.ones(n_lived + 1), chattering=np.zeros(n_lived + 1), terminated=terminated)


def test_a_terminated_episode_scores_its_missing_steps_as_the_worst_and_pays_the_penalty():
    sc = load_scenario("paper", horizon=2.0)  # dt 1 ms, settle 1 s: window k = 1000 .. 2000
    n = full_window_steps(sc)
    assert n == 1001
    full = score_terms(record(2000, 2000, sc.control_period, False), sc)
    assert full["tracking_term"] == pytest.approx(1.0) and full["chattering_term"] == 0.0 and full["penalty_term"] == 0.0
    cut = score_terms(record(1500, 2000, sc.control_period, True), sc)  # lived k = 1000 .. 1500: 501 window steps
    w_c, p = sc.reward.chattering_weight, sc.reward.termination_penalty
    assert cut["tracking_term"] == pytest.approx(501 / n)
    assert cut["chattering_term"] == pytest.approx(500 / n)
    assert cut["penalty_term"] == pytest.approx(p / n)
    assert cut["score"] == pytest.approx(501 / n - w_c * 500 / n - p / n)
    assert cut["score"] < full["score"]
