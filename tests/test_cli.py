"""The fsmc-gym command line: every sub-command runs, bad arguments are named."""

import json

import pytest

from fsmc_gym.experiments.cli import build_parser, main


def test_every_subcommand_has_help(capsys):
    for cmd in ("evaluate", "reproduce", "train", "leaderboard", "render"):
        with pytest.raises(SystemExit) as exit_:
            main([cmd, "--help"])
        assert exit_.value.code == 0
        assert "usage: fsmc-gym " + cmd in capsys.readouterr().out


def test_evaluate_prints_metrics_as_json(capsys):
    assert main(["evaluate", "fsmc", "--horizon", "1.2", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows[0]["agent"] == "fsmc" and rows[0]["rmse"] < 1e-3


def test_evaluate_several_randomized_episodes(capsys):
    assert main(["evaluate", "bl-smc-wide", "--scenario", "randomized", "--episodes", "2", "--horizon", "1.1"]) == 0
    out = capsys.readouterr().out
    assert out.count("| bl-smc-wide | randomized |") == 2


@pytest.mark.parametrize("argv, needle", [
    (["evaluate", "no-such-agent", "--horizon", "1"], "no-such-agent"),
    (["evaluate", "fsmc", "--scenario", "nowhere"], "nowhere"),
    (["render", "fsmc", "--out", "x.mp4"], "x.mp4"),
    (["train", "ppo", "--config", "missing.yaml"], "missing.yaml"),
])
def test_bad_arguments_give_an_error_naming_them(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "error" in err


@pytest.mark.parametrize("argv", [["evaluate", "fsmc", "--episodes", "0"], ["evaluate", "fsmc", "--horizon", "-1"],
                                  ["evaluate", "fsmc", "--backend", "bullet"]])
def test_argparse_rejects_bad_values(argv, capsys):
    with pytest.raises(SystemExit) as exit_:
        build_parser().parse_args(argv)
    assert exit_.value.code == 2
    assert argv[-1] in capsys.readouterr().err


def test_render_writes_a_gif(tmp_path):
    pytest.importorskip("pygame")
    out = tmp_path / "fsmc.gif"
    assert main(["render", "fsmc", "--out", str(out), "--horizon", "0.3"]) == 0
    from PIL import Image

    with Image.open(out) as gif:
        assert gif.n_frames >= 5


def test_reproduce_writes_figures_and_table(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--horizon", "1.3"]) == 0
    assert "step 3 | fsmc" in (tmp_path / "table.md").read_text()
    assert all((tmp_path / f).is_file() for f in ("path.png", "errors.png", "torques.png", "spectra.png"))
