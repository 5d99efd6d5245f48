"""The held-out protocol (issue 10 item 4): disjoint seed ranges per split, the board on the test
split, and model selection handed validation scenarios and seeds only (a spy on the selection loop)."""

from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

import fsmc_gym.agents.ppo.callbacks as callbacks
from fsmc_gym.agents.ppo.config import load_config as load_train_config
from fsmc_gym.util.config import At, ConfigError
from fsmc_gym.experiments.leaderboard import cells_of
from fsmc_gym.experiments.leaderboard.config import DEFAULT_CONFIG, LeaderboardError, load_config
from fsmc_gym.util.resources import AGENT_CONFIG_DIR
from fsmc_gym.evaluation.splits import HeldOutError, load_splits, parse_splits, validation_only

SHIPPED_PPO = {"ppo": AGENT_CONFIG_DIR / "ppo.yaml", "ppo-residual": AGENT_CONFIG_DIR / "ppo_residual.yaml"}


def test_shipped_splits_have_the_decided_disjoint_ranges():
    splits = load_splits()
    assert [(s.first_seed, s.last_seed) for s in splits.values()] == [(0, 999), (1000, 1999), (2000, 2999)]
    assert "paper" in splits["test"].scenarios and len(splits["test"].scenarios) >= 12


@pytest.mark.parametrize("quick", [False, True])
def test_the_board_reports_the_test_split_and_validation_on_request(quick):
    splits = load_splits()
    test = load_config(DEFAULT_CONFIG, quick=quick)
    assert test.split == "test" and set(test.scenarios) <= set(splits["test"].scenarios)
    assert all(splits["test"].holds_seed(c.seed) for c in cells_of(test, code="x"))
    val = load_config(DEFAULT_CONFIG, quick=quick, split="validation")
    assert val.split == "validation" and set(val.scenarios) <= set(splits["validation"].scenarios)
    assert all(splits["validation"].holds_seed(c.seed) for c in cells_of(val, code="x"))


def write_board(tmp_path, **ranges):
    seeds = {"training": [0, 999], "validation": [1000, 1999], "test": [2000, 2999], **ranges}
    data = {"agents": ["fsmc"], "splits": {name: {"scenarios": ["paper"], "seeds": seeds[name]} for name in seeds}}
    path = tmp_path / "board.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("ranges, pair", [
    ({"validation": [900, 1999]}, ("training", "validation")),
    ({"test": [1999, 2999]}, ("validation", "test")),
    ({"test": [0, 0]}, ("training", "test")),
])
def test_overlapping_seed_ranges_are_refused(tmp_path, ranges, pair):
    path = write_board(tmp_path, **ranges)
    with pytest.raises(LeaderboardError) as err:
        load_config(path)
    assert all(name in str(err.value) for name in pair) and "overlap" in str(err.value) and str(path) in str(err.value)


def test_a_board_cannot_report_the_training_split(tmp_path):
    with pytest.raises(LeaderboardError, match="training"):
        load_config(write_board(tmp_path), split="training")


class Spy:
    """Stands in for the selection loop's episode runner and env factory, recording what they get."""

    def __init__(self):
        self.episodes, self.envs = [], []

    def make(self, env_id, scenario, **kwargs):
        self.envs.append(scenario)
        return SimpleNamespace(scenario=scenario)

    def run_episode(self, agent, env, seed=None, deterministic=True):
        self.episodes.append((env.scenario, seed))
        return SimpleNamespace(metrics={"rmse": 1e-4, "max_abs_error": 2e-4, "terminated": False,
                                        "hf_power_share_1": 0.0, "hf_power_share_2": 0.0,
                                        "torque_tv_rate_1": 1.0, "torque_tv_rate_2": 1.0})


class Logger:
    def record(self, *args):
        pass


@pytest.mark.parametrize("algo", sorted(SHIPPED_PPO))
def test_model_selection_is_handed_validation_episodes_only(algo, tmp_path, monkeypatch):
    cfg = load_train_config(algo, SHIPPED_PPO[algo])
    spy = Spy()
    monkeypatch.setattr(callbacks.gym, "make", spy.make)
    monkeypatch.setattr(callbacks, "run_episode", spy.run_episode)
    monkeypatch.setattr(callbacks, "in_memory_agent", lambda *a, **k: None)
    monkeypatch.setattr(callbacks, "make_base_controller", lambda *a, **k: None)
    monkeypatch.setattr(callbacks, "save_agent", lambda *a, **k: None)
    cb = callbacks.EvalMetricsCallback(cfg, tmp_path, meta_fn=lambda steps: {}, t0=0.0,
                                       reference={"episodes": {s: {seed: spy.run_episode(None, SimpleNamespace(
                                           scenario=s), seed).metrics for seed in cfg.eval.seeds[s]}
                                           for s in cfg.eval.scenarios}})
    spy.episodes.clear()
    cb.model = SimpleNamespace(logger=Logger(), get_vec_normalize_env=lambda: None)
    cb.evaluate()
    validation = load_splits()["validation"]
    assert spy.episodes and spy.envs
    assert all(s in validation.scenarios for s in spy.envs)
    assert all(s in validation.scenarios and validation.holds_seed(seed) for s, seed in spy.episodes)


def train_config(tmp_path, algo, **eval_changes):
    data = yaml.safe_load(Path(SHIPPED_PPO[algo]).read_text())
    section = data["TaskSpaceTwoLink-v0"]["eval"]
    for key, value in eval_changes.items():
        if value is None:
            section.pop(key, None)
        else:
            section[key] = value
    path = tmp_path / "ppo.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("changes, needle", [
    ({"split": None, "scenarios": ["circle_reverse"], "seeds": [1000]}, "circle_reverse"),   # a test scenario
    ({"split": None, "scenarios": ["randomized"], "seeds": [2000]}, "2000"),                     # a test seed
    ({"scenarios": ["randomized"], "seeds": [2003]}, "2003"),
    ({"scenarios": ["randomized"], "seeds": [0]}, "0"),                # a training seed, with split: validation
    ({"scenarios": ["figure_eight"], "seeds": [1000]}, "figure_eight"),
    ({"scenarios": ["paper"], "seeds": [1000]}, "paper"),         # a test scenario under a validation seed
])
def test_an_eval_config_reading_held_out_episodes_is_refused(tmp_path, changes, needle):
    path = train_config(tmp_path, "ppo", **changes)
    with pytest.raises(ConfigError) as err:
        load_train_config("ppo", path)
    assert needle in str(err.value) and "eval" in str(err.value)


def test_split_validation_alone_takes_the_validation_split(tmp_path):
    cfg = load_train_config("ppo", train_config(tmp_path, "ppo", scenarios=None, seeds=None, episodes=2))
    validation = load_splits()["validation"]
    assert cfg.eval.scenarios == validation.scenarios
    assert cfg.eval.seeds == {s: [1000, 1001] for s in validation.scenarios}


def test_the_guard_names_what_it_refuses():
    with pytest.raises(HeldOutError, match="circle_fast"):
        validation_only(["circle_fast"], {"circle_fast": [1000]}, "tuning")
    with pytest.raises(HeldOutError, match=r"\[2500\]"):
        validation_only(["randomized"], {"randomized": [1000, 2500]}, "tuning")
    with pytest.raises(HeldOutError, match="paper"):
        validation_only(["paper"], {"paper": [1000]}, "tuning")     # deterministic: the test episode itself
    validation_only(["validation", "randomized"], {"validation": [1000], "randomized": [1999]}, "tuning")


def test_a_test_scenario_in_another_split_is_refused_whatever_its_seeds(tmp_path):
    """Disjoint seeds are not enough: the paper scenario is deterministic, so its validation episode
    (seed 1000) is its test episode (seed 2000); a test scenario may sit in no other split."""
    for other in ("training", "validation"):
        splits = {"training": {"scenarios": ["training"], "seeds": [0, 999]},
                  "validation": {"scenarios": ["validation"], "seeds": [1000, 1999]},
                  "test": {"scenarios": ["paper", "figure_eight"], "seeds": [2000, 2999]}}
        splits[other]["scenarios"].append("paper")
        with pytest.raises(ConfigError, match=rf"{other} and test splits share scenario\(s\) \['paper'\]"):
            parse_splits(splits, At("lb.yaml", error=ConfigError) / "splits")
    shipped = load_splits()
    assert not set(shipped["test"].scenarios) & (set(shipped["validation"].scenarios) | set(shipped["training"].scenarios))


def training_config(tmp_path, scenario, n_envs=64):
    data = yaml.safe_load(SHIPPED_PPO["ppo"].read_text())
    data["TaskSpaceTwoLink-v0"].update(scenario=scenario, n_envs=n_envs)
    path = tmp_path / "ppo.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("scenario, split", [
    ("val_friction", "validation"), ("validation", "validation"), ("stiction", "test"), ("paper", "test"),
    (["training_hardware", "payload"], "test"), (["training_lag", "val_stress"], "validation"),
])
def test_training_on_a_held_out_scenario_is_refused(tmp_path, scenario, split):
    """The training side of the guarantee: no training env (of a mixture's groups either) runs a
    validation or a test scenario, whatever its seeds."""
    path = training_config(tmp_path, scenario)
    bad = scenario if isinstance(scenario, str) else scenario[-1]
    with pytest.raises(ConfigError) as err:
        load_train_config("ppo", path)
    assert f"{bad!r} is a {split} scenario" in str(err.value) and "scenario" in str(err.value) and str(path) in str(err.value)


def test_the_shipped_configs_train_on_training_scenarios_only():
    splits = load_splits()
    held_out = set(splits["validation"].scenarios) | set(splits["test"].scenarios)
    for algo, path in SHIPPED_PPO.items():
        cfg = load_train_config(algo, path)
        assert cfg.scenarios and not set(cfg.scenarios) & held_out
        assert all(name.startswith("training") for name in cfg.scenarios)


def test_a_mixture_must_split_the_envs_evenly(tmp_path):
    path = training_config(tmp_path, ["training_hardware", "training_friction", "training_lag"], n_envs=64)
    with pytest.raises(ConfigError, match=r"n_envs.*multiple of the 3 scenarios"):
        load_train_config("ppo", path)
