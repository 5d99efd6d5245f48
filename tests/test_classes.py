"""The Pareto verdict per scenario class (fsmc_gym/experiments/leaderboard/classes.py) on boards whose
fronts are known by construction, and the config key's checks."""

from __future__ import annotations

import pytest
import yaml

from fsmc_gym.experiments.leaderboard.classes import class_fronts, fronts_sentence, fronts_table
from fsmc_gym.experiments.leaderboard.config import DEFAULT_CONFIG, LeaderboardError, load_config

W = 10.0


def _table(points: dict[str, dict[str, tuple[float, float]]]) -> list[dict]:
    """Entries of ``{agent: {scenario: (tracking decades, chattering term)}}`` as the board aggregates them."""
    rows = [{"scenario": s, "agent": a, "tracking_decades": t, "chattering_decades": W * c}
            for a, by in points.items() for s, (t, c) in by.items()]
    return rows + [{"scenario": "all", "agent": a, "tracking_decades": 9.0, "chattering_decades": 0.0} for a in points]


def test_each_class_has_its_own_front_from_the_means_over_its_scenarios():
    # class q: `tight` tracks best (2 decades) but chatters (0.1); `smooth` tracks 1 decade at 0.001;
    # `worse` is behind `smooth` on both: dominated. Class r: only `smooth` is on the front.
    table = _table({"tight": {"q1": (2.5, 0.1), "q2": (1.5, 0.1), "r1": (0.0, 0.2)},
                    "smooth": {"q1": (1.0, 0.001), "q2": (1.0, 0.001), "r1": (1.0, 0.001)},
                    "worse": {"q1": (0.5, 0.01), "q2": (0.7, 0.002), "r1": (0.9, 0.001)}})
    fronts = class_fronts(table, {"q": ["q1", "q2"], "r": ["r1", "off_board"], "none": ["off_board"]}, W)
    assert [(f["class"], f["scenarios"], f["front"]) for f in fronts] == [("q", ["q1", "q2"], ["tight", "smooth"]),
                                                                          ("r", ["r1"], ["smooth"])]
    assert fronts[0]["points"]["tight"] == pytest.approx((2.0, 0.1))
    assert fronts[0]["points"]["worse"] == pytest.approx((0.6, 0.006))
    assert fronts_sentence(fronts) == ("On the front of all 2 scenario classes: smooth. The fronts, best tracking "
                                       "first: q: tight, smooth; r: smooth.")
    assert "tight (2.00, 0.1)" in fronts_table(fronts)
    assert class_fronts(table, {"q": ["q1"]}, 0.0) == []  # with w = 0 the chattering term is not in the entries


def test_no_agent_on_every_front_is_said_so():
    table = _table({"a": {"s": (2.0, 0.0), "t": (0.0, 0.0)}, "b": {"s": (1.0, 0.0), "t": (1.0, 0.0)}})
    fronts = class_fronts(table, {"S": ["s"], "T": ["t"]}, W)
    assert fronts_sentence(fronts).startswith("No agent is on the front of all 2 scenario classes.")


def test_the_shipped_classes_cover_the_test_split_but_paper_and_a_stray_scenario_is_an_error(tmp_path):
    cfg = load_config(DEFAULT_CONFIG)
    classed = [s for members in cfg.classes.values() for s in members]
    assert sorted(classed) == sorted(set(cfg.scenarios) - {"paper"})  # each once, the reproduction case apart
    data = yaml.safe_load(DEFAULT_CONFIG.read_text())
    data["classes"]["sensing"].append("no_such_scenario")
    bad = tmp_path / "board.yaml"
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(LeaderboardError, match=r"classes.sensing.3.*no_such_scenario"):
        load_config(bad)
