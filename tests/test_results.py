"""The shipped results of the full test board (fsmc_gym/results/board.json) and what is written from them: the
docs' results page and its figure, the README's table, the arm's animation (issue 26 item 14)."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest

from fsmc_gym.experiments.leaderboard.colours import PALETTE, agent_colours, place_labels
from fsmc_gym.experiments.leaderboard.results import RESULTS_FILE, ResultsError, load_results, overall
from fsmc_gym.experiments.leaderboard.results_page import readme_mismatches, results_markdown
from fsmc_gym.experiments.leaderboard.sensitivity import dependence_sentence, first_rank_dependence

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def results() -> dict:
    return load_results()


def test_the_shipped_results_are_a_full_test_board_and_an_edited_copy_is_refused(results, tmp_path):
    cfg = results["config"]
    assert cfg["split"] == "test" and not cfg["quick"] and len(cfg["scenarios"]) == 22
    agents = [e["agent"] for e in overall(results)]
    assert len(agents) == 17 and {"fsmc", "smc", "ppo", "sta-smc-tuned", "pi-s", "bl-smc-matched"} <= set(agents)
    assert "fsmc-literal" not in agents and [e["agent"] for e in results["ablations"]] == ["fsmc-literal"]
    assert {e["scenario"] for e in results["table"]} == {"all", *cfg["scenarios"]}
    edited = json.loads(RESULTS_FILE.read_text())
    edited["table"][0]["score"] = 99.0
    (tmp_path / "board.json").write_text(json.dumps(edited))
    with pytest.raises(ResultsError, match=r"board\.json: its checksum does not match"):
        load_results(tmp_path / "board.json")


def test_the_readme_table_is_the_shipped_results_and_a_changed_row_is_named(results):
    readme = (ROOT / "README.md").read_text()
    assert readme_mismatches(readme, results) == []
    row = next(line for line in readme.splitlines() if re.match(r"\| \d+ \| fsmc \| 0\.", line))
    wrong = readme_mismatches(readme.replace(row, row.replace(" | fsmc | 0.", " | fsmc | 9.")), results)
    assert len(wrong) == 1 and "fsmc" in wrong[0]


def test_the_results_page_holds_every_agent_and_every_scenario(results):
    text = results_markdown(results, "assets/board.svg", ["fsmc", "new-agent"])
    for e in overall(results):
        assert f"| {e['rank']} | {e['agent']} | {e['score']:.3f} [" in text
    for scenario in results["config"]["scenarios"]:
        assert f"| `{scenario}` |" in text
    assert "`new-agent` joined" in text and "![" in text and "(assets/board.svg)" in text


def test_every_agent_has_its_own_colour_and_labels_never_overlap():
    assert len(set(agent_colours([f"a{i}" for i in range(20)]).values())) == 20 == len(PALETTE)
    rng = np.random.default_rng(0)
    points = [tuple(p) for p in rng.uniform(0, 200, (40, 2))]
    spots = place_labels(points, [(40.0, 10.0)] * 40, (0.0, 0.0, 200.0, 200.0))
    boxes = [(x, y, x + 40.0, y + 10.0) for x, y in (s for s in spots if s is not None)]
    assert len(boxes) > 10
    assert not [pair for pair in combinations(boxes, 2) if pair[0][0] < pair[1][2] and pair[1][0] < pair[0][2]
                and pair[0][1] < pair[1][3] and pair[1][1] < pair[0][3]]


def test_the_paper_figure_is_vector_graphics_one_colour_per_agent_labels_apart(results, tmp_path):
    pytest.importorskip("matplotlib")
    from fsmc_gym.experiments.leaderboard.plots import paper_figure

    boxes = paper_figure(results, tmp_path / "board.svg")
    svg = (tmp_path / "board.svg").read_text()
    assert "<image" not in svg and svg.count("<path") > 50  # drawn, not a bitmap
    assert set(boxes) == {"ismc-tuned", "sta-smc", "ismc", "fsmc", "smc", "ppo"}  # the first three, fsmc, smc, ppo
    for (a, p), (b, q) in combinations(boxes.items(), 2):
        assert not (p[0] < q[2] and q[0] < p[2] and p[1] < q[3] and q[1] < p[3]), (a, b)  # measured, no overlap
    agents = [e["agent"] for e in overall(results)]
    fills = set(re.findall(r"fill: (#[0-9a-f]{6})", svg)) & set(PALETTE)
    assert len(fills) == len(agents) == len(set(agent_colours(agents).values()))  # 17 agents, 17 colours


def test_the_arm_animation_moves_the_links_of_a_real_episode():
    from fsmc_gym.experiments.arm_svg import arm_animation, episode_frames

    frames = episode_frames("fsmc", "paper", horizon=0.5, fps=20)
    assert len(frames["t"]) == 11 and frames["t"][-1] == pytest.approx(0.5)
    np.testing.assert_allclose(np.linalg.norm(frames["tip"] - frames["elbow"], axis=1), frames["L2"], rtol=1e-12)
    assert np.abs(frames["tip"] - frames["target"]).max() < 0.02  # it tracks the target it is drawn with
    svg = ET.fromstring(arm_animation(frames))
    ns = {"s": "http://www.w3.org/2000/svg"}
    link2 = svg.find("s:line[@class='link2']", ns)
    x2 = next(a for a in link2.findall("s:animate", ns) if a.get("attributeName") == "x2")
    assert x2.get("dur") == "0.500s" and len(x2.get("values").split(";")) == 11
    assert len(set(x2.get("values").split(";"))) > 1  # it moves


def test_the_readme_must_say_what_the_shipped_comparisons_say_and_claim_only_what_holds():
    readme = (ROOT / "README.md").read_text()
    results = load_results()
    assert readme_mismatches(readme, results) == []
    assert all(e["both"] for e in results["claims"])
    broken = {**results, "claims": [{**results["claims"][0], "both": False}, *results["claims"][1:]]}
    wrong = readme_mismatches(readme, broken)
    first = results["claims"][0]
    assert any(f"README.md states {first['agent']} > {first['next']}, which does not hold" in w for w in wrong)


def test_the_readme_must_say_what_the_shipped_board_says_of_its_first_rank():
    readme, results = (ROOT / "README.md").read_text(), load_results()
    sentence = dependence_sentence(first_rank_dependence(results["table"]))
    assert sentence in readme and readme_mismatches(readme, results) == []
    wrong = readme_mismatches(readme.replace(sentence, sentence.replace("hangs on", "rests on")), results)
    assert len(wrong) == 1 and "first rank with one scenario left out" in wrong[0]
