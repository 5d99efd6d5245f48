"""The fsmc-gym command line: every sub-command runs, bad arguments are named."""

import json
from pathlib import Path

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


# ----------------------------------------------------------------------------- expected errors (issue 9, item 12)
def one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("command", [["leaderboard", "--quick"], ["reproduce", "--horizon", "1.2"]])
def test_an_out_that_is_a_file_is_named(tmp_path, capsys, command):
    target = tmp_path / "a-file"
    target.write_text("not a folder")
    assert main([*command, "--out", str(target)]) == 2
    line = one_line_error(capsys)
    assert str(target) in line and "--out" in line


@pytest.mark.parametrize("command", [["leaderboard", "--quick"], ["reproduce", "--horizon", "1.2"]])
def test_an_out_below_a_file_is_named(tmp_path, capsys, command):
    target = tmp_path / "a-file"
    target.write_text("not a folder")
    assert main([*command, "--out", str(target / "sub")]) == 2
    assert str(target / "sub") in one_line_error(capsys)


@pytest.mark.skipif(not Path("/sys").is_dir(), reason="needs a read-only file system (/sys)")
@pytest.mark.parametrize("command", [["leaderboard", "--quick"], ["reproduce", "--horizon", "1.2"],
                                     ["render", "fsmc", "--horizon", "0.1"]])
def test_an_unwritable_out_is_named(capsys, command):
    target = "/sys/fsmc-gym-out/x.gif" if command[0] == "render" else "/sys/fsmc-gym-out"
    assert main([*command, "--out", target]) == 2
    assert "/sys/fsmc-gym-out" in one_line_error(capsys)


@pytest.mark.parametrize("command", [["evaluate", "fsmc"], ["render", "fsmc", "--out", "x.gif"],
                                     ["train", "ppo", "--config", "x.yaml"]])
def test_a_negative_seed_is_refused(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([*command, "--seed", "-1"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "'-1' must be an integer >= 0" in err and "Traceback" not in err


def test_a_nested_list_in_a_leaderboard_config_is_named(tmp_path, capsys):
    config = tmp_path / "lb.yaml"
    config.write_text("agents: [[ctc, fsmc]]\nscenarios: [paper]\n")
    assert main(["leaderboard", "--config", str(config), "--out", str(tmp_path / "out")]) == 2
    line = one_line_error(capsys)
    assert str(config) in line and "agents.0" in line and "['ctc', 'fsmc']" in line


@pytest.mark.parametrize("horizon", ["1", "0.5"])
def test_evaluate_refuses_a_horizon_within_the_settle_window(horizon, capsys):
    assert main(["evaluate", "fsmc", "--horizon", horizon]) == 2
    line = one_line_error(capsys)
    assert f"--horizon {horizon}" in line and "settle" in line


def test_evaluate_table_headers_come_from_the_metric_registry(capsys):
    assert main(["evaluate", "ctc", "--horizon", "1.1"]) == 0
    header = capsys.readouterr().out.splitlines()[0]
    assert "RMSE [mm]" in header and "TV 1 [N m/s]" in header and "max abs e_x [mm]" in header
    assert "HF u1 [N m]" in header and "HF u2 [N m]" in header  # the chattering measure in N m
