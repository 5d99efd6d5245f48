"""The notebooks execute (the reproduction on a shorter horizon, the leaderboard on a small run)."""

from pathlib import Path

import nbformat
import pytest
import yaml
from nbclient import NotebookClient

from fsmc_gym.experiments.leaderboard import run_leaderboard

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"


def execute(name: str, monkeypatch, **env) -> nbformat.NotebookNode:
    for key, value in env.items():
        monkeypatch.setenv(key, str(value))
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    return nb


def outputs(nb) -> str:
    return "\n".join(str(o.get("text", "")) + str(o.get("data", {}).get("text/markdown", ""))
                     for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))


def test_paper_reproduction_notebook_executes(tmp_path, monkeypatch):
    nb = execute("paper_reproduction.ipynb", monkeypatch, FSMC_NOTEBOOK_HORIZON=1.5, FSMC_NOTEBOOK_OUT=tmp_path)
    text = outputs(nb)
    assert "bl-smc-narrow" in text and "holds" in text
    assert "hf_torque_rms_1" in text and "moving-average HF RMS u1" in text  # the chattering-in-N-m evidence
    for png in ("path.png", "errors.png", "torques.png", "spectra.png", "chattering_noise.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_leaderboard_notebook_executes(tmp_path, monkeypatch):
    config = tmp_path / "lb.yaml"
    config.write_text(yaml.safe_dump({"agents": ["ctc", "fsmc"], "scenarios": ["paper"], "seeds": [0],
                                      "horizon": 1.2}))
    run_leaderboard(config, tmp_path / "lb", progress=False)
    nb = execute("leaderboard.ipynb", monkeypatch, FSMC_LEADERBOARD=tmp_path / "lb")
    text = outputs(nb)
    assert "fsmc" in text and "Ranking: by score" in text and "Intervals on the overall row" in text
    assert (tmp_path / "lb" / "pareto_paper.png").is_file()
