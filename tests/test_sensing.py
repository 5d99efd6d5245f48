"""Who keeps its rank with the sensing scenarios (fsmc_gym/experiments/leaderboard/sensing.py), on boards
whose answer is known by construction, and the config key's checks."""

from __future__ import annotations

import pytest
import yaml

from fsmc_gym.experiments.leaderboard.config import DEFAULT_CONFIG, LeaderboardError, load_config
from fsmc_gym.experiments.leaderboard.sensing import sensing_entries, sensing_sentence, sensing_table


def _table(scores: dict[str, dict[str, float]]) -> list[dict]:
    rows = [{"scenario": s, "agent": a, "score": v} for a, by in scores.items() for s, v in by.items()]
    return rows + [{"scenario": "all", "agent": a, "score": 0.0} for a in scores]  # the overall rows are ignored


def test_a_high_gain_lead_lost_to_the_delay_is_named_and_the_others_keep_their_rank():
    # `fast` leads the lag-free scenarios (3 against 2 and 1) but falls apart with the delay (-6), so the
    # board's means are fast (3 + 3 - 6) / 3 = 0, calm (2 + 2 + 1.5) / 3 = 1.83, slow (1 + 1 + 1) / 3 = 1
    table = _table({"fast": {"s1": 3.0, "s2": 3.0, "delay": -6.0}, "calm": {"s1": 2.0, "s2": 2.0, "delay": 1.5},
                    "slow": {"s1": 1.0, "s2": 1.0, "delay": 1.0}})
    entries = {e["agent"]: e for e in sensing_entries(table, ["delay", "not_on_this_board"])}
    assert [(a, e["rank"], e["rank_without"], e["keeps"]) for a, e in entries.items()] == [
        ("calm", 1, 2, False), ("slow", 2, 3, False), ("fast", 3, 1, False)]
    assert entries["calm"]["rank_on"] == {"delay": 1} and entries["fast"]["rank_on"] == {"delay": 3}
    sentence = sensing_sentence(list(entries.values()))
    assert sentence == ("With `delay` in the suite, 0 of 3 agents keep their overall rank (none); calm (2 to 1), "
                        "slow (3 to 2), fast (1 to 3) move; on `delay` alone calm ranks first.")
    header = sensing_table(list(entries.values())).splitlines()[0]
    assert header == "| rank | agent | rank without them | keeps its rank | rank on `delay` |"


def test_agents_that_keep_their_rank_are_listed_and_a_board_without_the_scenarios_has_no_reading():
    table = _table({"a": {"s1": 2.0, "d": 2.0, "f": 0.0}, "b": {"s1": 1.0, "d": 0.5, "f": 1.0}})
    entries = sensing_entries(table, ["d", "f"])
    assert [(e["agent"], e["keeps"], e["rank_on"]) for e in entries] == [("a", True, {"d": 1, "f": 2}),
                                                                         ("b", True, {"d": 2, "f": 1})]
    assert sensing_sentence(entries) == ("With `d` and `f` in the suite, 2 of 2 agents keep their overall rank "
                                         "(a, b); on `d` alone a ranks first; on `f` alone b ranks first.")
    assert sensing_entries(table, ["elsewhere"]) == []
    assert sensing_entries(_table({"a": {"d": 1.0}, "b": {"d": 0.0}}), ["d"]) == []  # nothing else to compare with


def test_the_shipped_config_names_its_sensing_scenarios_and_a_stray_one_is_an_error(tmp_path):
    cfg = load_config(DEFAULT_CONFIG)
    assert cfg.sensing == ("measurement_delay", "filtered_velocity") and set(cfg.sensing) <= set(cfg.scenarios)
    assert load_config(DEFAULT_CONFIG, quick=True).sensing == ()  # the quick run's three scenarios have none
    assert load_config(DEFAULT_CONFIG, split="validation").sensing == ()
    data = yaml.safe_load(DEFAULT_CONFIG.read_text())
    data["sensing"] = ["measurement_delay", "no_such_scenario"]
    bad = tmp_path / "board.yaml"
    bad.write_text(yaml.safe_dump(data))
    with pytest.raises(LeaderboardError, match=r"board.yaml.*sensing.1.*no_such_scenario"):
        load_config(bad)
