"""The learned agents' model folders (issue 9 items 11, 14): unknown keywords, corrupt files named,
normalization statistics without pickles, and the stock-SB3 recipe of models/README.md."""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import warnings
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import fsmc_gym  # noqa: F401,E402
from fsmc_gym import agents  # noqa: E402
from fsmc_gym.agents.ppo import ModelFolderError, PPOAgent  # noqa: E402
from fsmc_gym.agents.ppo.normalization import ObservationNormalization, convert_pickle, read_statistics  # noqa: E402
from fsmc_gym.agents.registry import AgentConfigError  # noqa: E402
from fsmc_gym.util.resources import model_dir  # noqa: E402
from fsmc_gym.envs.scaling import ObservationScaler  # noqa: E402
from fsmc_gym.envs.wrappers import ScaledObservation  # noqa: E402

ENV = "TaskSpaceTwoLink-v0"


@pytest.fixture()
def folder(tmp_path) -> Path:
    """A copy of the shipped ppo folder, to break."""
    return Path(shutil.copytree(model_dir("ppo"), tmp_path / "ppo"))


def episode_observations(n: int = 300, scenario: str = "randomized", seed: int = 4) -> np.ndarray:
    """Observations along a real episode of the fuzzy SMC."""
    env = gym.make(ENV, scenario=scenario)
    fsmc = agents.make("fsmc", env)
    obs, _ = env.reset(seed=seed)
    rows = []
    for _ in range(n):
        rows.append(obs)
        obs, *_ = env.step(fsmc.predict(obs, deterministic=True)[0])
    return np.asarray(rows)


# ------------------------------------------------------------------------------- keywords
@pytest.mark.parametrize("name", ["ppo", "ppo-residual"])
def test_an_unknown_keyword_is_named(name):
    with pytest.raises(AgentConfigError, match="foo"):
        agents.make(name, gym.make(ENV), foo=1)
    assert issubclass(AgentConfigError, ValueError)
    agents.make(name, gym.make(ENV), device="cpu")  # the known ones still work


# ------------------------------------------------------------------------------- corrupt folders
def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


@pytest.mark.parametrize("damage, culprit", [
    (lambda f: _truncate(f / "model.zip"), "model.zip"),
    (lambda f: (f / "model.zip").write_bytes(b""), "model.zip"),
    (lambda f: (f / "model.zip").write_bytes(b"PK\x03\x04 not a zip"), "model.zip"),
    (lambda f: (f / "agent.json").write_text("{garbage"), "agent.json"),
    (lambda f: (f / "agent.json").write_text("[1, 2]"), "agent.json"),
    (lambda f: (f / "agent.json").unlink(), "agent.json"),
    (lambda f: (f / "vecnormalize.npz").unlink(), "vecnormalize.npz"),
    (lambda f: _truncate(f / "vecnormalize.npz"), "vecnormalize.npz"),
    (lambda f: (f / "vecnormalize.npz").write_bytes(b"garbage"), "vecnormalize.npz"),
    (lambda f: np.savez(f / "vecnormalize.npz", norm_obs=True), "vecnormalize.npz"),
    (lambda f: _edit_meta(f, normalization="vecnormalize.pkl"), "agent.json"),
    (lambda f: _edit_meta(f, observation_scaling={"spec": {"e": {"scale": -1}}, "clip": 100}), "agent.json"),
    (lambda f: _edit_meta(f, observation_scaling={"spec": {"t": {"drop": False}}, "clip": 100}), "model.zip"),
])
def test_a_corrupt_folder_fails_naming_the_file(folder, damage, culprit):
    damage(folder)
    with pytest.raises((ModelFolderError, FileNotFoundError)) as err:
        agents.make("ppo", gym.make(ENV), path=folder)
    assert str(folder / culprit) in str(err.value)


def _edit_meta(folder: Path, **entries) -> None:
    meta = json.loads((folder / "agent.json").read_text())
    meta.update(entries)
    (folder / "agent.json").write_text(json.dumps(meta))


def test_a_residual_folder_without_its_fraction_is_named(tmp_path):
    folder = Path(shutil.copytree(model_dir("ppo-residual"), tmp_path / "res"))
    _edit_meta(folder, residual={"fraction": "0.05"})
    with pytest.raises(ModelFolderError, match="residual.fraction") as err:
        agents.make("ppo-residual", gym.make(ENV), path=folder)
    assert str(folder / "agent.json") in str(err.value)


class _Payload:
    """Unpickling it writes a marker file: proof that a pickle was executed."""

    marker: Path

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (Path.write_text, (self.marker, "executed"))


def test_a_missing_npz_is_an_error_and_a_pickle_beside_it_is_never_loaded(folder, tmp_path):
    marker = tmp_path / "executed"
    (folder / "vecnormalize.npz").unlink()
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Payload(marker)))
    with pytest.raises(ModelFolderError, match="convert_pickle") as err:
        agents.make("ppo", gym.make(ENV), path=folder)
    assert str(folder / "vecnormalize.npz") in str(err.value) and "never unpickle" in str(err.value)
    assert not marker.exists()


def test_no_normalization_when_agent_json_says_none(folder):
    (folder / "vecnormalize.npz").unlink()
    _edit_meta(folder, normalization=None)
    obs = episode_observations(20)
    ours = agents.make("ppo", gym.make(ENV), path=folder).predict(obs, deterministic=True)[0]
    shipped = agents.make("ppo", gym.make(ENV)).predict(obs, deterministic=True)[0]
    np.testing.assert_array_equal(ours, shipped)  # the shipped statistics have norm_obs off


def _inject(model_zip: Path, key: str, obj) -> None:
    """Put a pickled object under ``key`` in the zip's data JSON, as SB3 stores objects."""
    with zipfile.ZipFile(model_zip) as z:
        members = [(info, z.read(info.filename)) for info in z.infolist()]
    data = json.loads(dict((i.filename, b) for i, b in members)["data"])
    data[key] = {":type:": "<class 'object'>", ":serialized:": base64.b64encode(pickle.dumps(obj)).decode()}
    with zipfile.ZipFile(model_zip, "w") as z:
        for info, raw in members:
            z.writestr(info, json.dumps(data).encode() if info.filename == "data" else raw)


@pytest.mark.parametrize("key", ["lr_schedule", "observation_space", "policy_class", "extra_object"])
def test_pickles_inside_model_zip_are_never_executed(folder, tmp_path, key):
    marker = tmp_path / "executed"
    _inject(folder / "model.zip", key, _Payload(marker))
    env = gym.make(ENV)
    if key in ("extra_object", "policy_class"):
        with pytest.raises(ModelFolderError) as err:
            agents.make("ppo", env, path=folder)
        assert str(folder / "model.zip") in str(err.value)
    else:  # replaced by a known value, never deserialized
        obs = episode_observations(10)
        np.testing.assert_array_equal(agents.make("ppo", env, path=folder).predict(obs, deterministic=True)[0],
                                      agents.make("ppo", env).predict(obs, deterministic=True)[0])
    assert not marker.exists()


@pytest.mark.parametrize("name", ["ppo", "ppo-residual"])
def test_shipped_models_load_without_any_unpickling(monkeypatch, name):
    import cloudpickle

    def refuse(*args, **kwargs):
        raise AssertionError("an agent unpickled something")

    # numba loads its own compiled kernels from its cache with pickle: load the residual's fsmc law first
    agents.make("fsmc", gym.make(ENV)).predict(episode_observations(5), deterministic=True)
    for module, attr in ((pickle, "load"), (pickle, "loads"), (cloudpickle, "load"), (cloudpickle, "loads")):
        monkeypatch.setattr(module, attr, refuse)
    agent = agents.make(name, gym.make(ENV))
    assert agent.predict(episode_observations(5), deterministic=True)[0].shape == (5, 2)
    assert not list(model_dir(name).glob("*.pkl"))


# ------------------------------------------------------------------------------- normalization npz
def test_npz_statistics_equal_vecnormalize(tmp_path):
    """VecNormalize (SB3) as the oracle: its pickle converted to the npz normalizes identically."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: ScaledObservation(gym.make(ENV, horizon=0.1))]), norm_obs=True,
                        clip_obs=5.0)
    venv.seed(0)
    venv.reset()
    for _ in range(60):
        venv.step(np.array([[0.2, -0.1]], np.float32))
    venv.save(str(tmp_path / "vecnormalize.pkl"))
    convert_pickle(tmp_path, remove=True)
    assert not (tmp_path / "vecnormalize.pkl").exists()
    norm = read_statistics(tmp_path / "vecnormalize.npz", 20)
    z = ObservationScaler()(episode_observations(50))
    np.testing.assert_allclose(norm(z), venv.normalize_obs(z), rtol=1e-6, atol=1e-6)  # SB3 returns float32
    assert ObservationNormalization.of(venv) is not None and np.array_equal(ObservationNormalization.of(venv).mean,
                                                                             norm.mean)
    with pytest.raises(ModelFolderError, match="shape"):
        read_statistics(tmp_path / "vecnormalize.npz", 21)


# ------------------------------------------------------------------------------- the public wrapper
def test_scaled_observation_is_a_checked_gymnasium_wrapper():
    from gymnasium.utils.env_checker import check_env

    env = ScaledObservation(gym.make(ENV, horizon=0.05))
    check_env(env.unwrapped)  # the env itself
    check_env(env, skip_render_check=True)
    raw = gym.make(ENV, horizon=0.05)
    obs, _ = env.reset(seed=1)
    raw_obs, _ = raw.reset(seed=1)
    assert env.observation_space.shape == (20,) and env.observation_space.contains(obs)
    np.testing.assert_array_equal(obs, ObservationScaler()(raw_obs))
    np.testing.assert_allclose(obs[8:10], raw_obs[8:10] * 1e3)  # the error in mm
    custom = ScaledObservation(gym.make(ENV), spec={"e": {"scale": 1e-4, "symlog": True}, "t": {"drop": False}})
    assert custom.observation_space.shape == (21,)
    with pytest.raises(ValueError, match="ScaledObservation: unknown observation slice"):
        ScaledObservation(gym.make(ENV), spec={"force": {"scale": 1.0}})


def test_stock_sb3_recipe_gives_the_agents_actions():
    """models/README.md's recipe: the public wrapper plus stock ``PPO.load`` acts as ``agents.make("ppo")``
    over 300 steps of a real episode driven by the stock model itself."""
    from stable_baselines3 import PPO

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the shipped zip deserializes cleanly with stock SB3
        model = PPO.load(model_dir("ppo") / "model.zip", device="cpu")
    meta = json.loads((model_dir("ppo") / "agent.json").read_text())
    env = ScaledObservation(gym.make(ENV, scenario="randomized"), **meta["observation_scaling"])
    raw_env = gym.make(ENV, scenario="randomized")
    agent = agents.make("ppo", raw_env)
    obs, _ = env.reset(seed=7)
    raw, _ = raw_env.reset(seed=7)
    for _ in range(300):
        action, _ = model.predict(obs, deterministic=True)
        np.testing.assert_allclose(np.clip(action, -1, 1), agent.predict(raw, deterministic=True)[0], rtol=0, atol=1e-5)
        obs, _, terminated, truncated, _ = env.step(action)
        raw, *_ = raw_env.step(action)
        assert not (terminated or truncated)
    assert np.max(np.abs(raw[8:10])) < 1e-3  # it tracked: the stock path drove the arm itself


def test_in_memory_agent_rejects_a_mismatched_model():
    from stable_baselines3 import PPO

    model = PPO.load(model_dir("ppo") / "model.zip", device="cpu")
    with pytest.raises(ValueError, match="shape"):
        PPOAgent(gym.make(ENV), model=model, meta={})  # no scaling: 21 inputs, the policy takes 20


@pytest.mark.parametrize("name", ["ppo", "ppo-residual"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_observations_are_refused_not_answered_with_nan(name, bad):
    agent = agents.make(name, gym.make(ENV))
    obs = episode_observations(4)
    broken = obs.copy()
    broken[2, 9] = bad  # e_y
    with pytest.raises(ValueError, match=r"e\[1\]"):
        agent.predict(broken, deterministic=True)
    with pytest.raises(ValueError, match="not finite"):
        agent.predict(broken[2], deterministic=True)
    timed = obs.copy()
    timed[:, 20] = np.nan  # the time, which the policy does not read
    if name == "ppo":
        np.testing.assert_array_equal(agent.predict(timed, deterministic=True)[0],
                                      agent.predict(obs, deterministic=True)[0])


def test_learned_agents_return_the_float64_actions_they_compute():
    """The deterministic policy runs in float64, and so does the residual's fsmc base: their actions are
    float64, not rounded to float32 (which would be torque steps of ~1e-4 N m that no controller made)."""
    env = gym.make(ENV)
    obs = episode_observations(5)
    for name in ("ppo", "ppo-residual"):
        action, _ = agents.make(name, env).predict(obs, deterministic=True)
        assert action.dtype == np.float64, name
        assert not np.array_equal(action, action.astype(np.float32).astype(np.float64)), name


@pytest.mark.parametrize("name", ["ppo", "ppo-residual"])
def test_on_weaker_drives_the_learned_agents_command_the_torques_they_learned_clipped(name):
    """A model trained at 1500 N m on the scenario `torque_limited` (300 / 80 N m): its torque commands
    ``a u_trained`` are kept and clipped to the env's limit; the residual's base acts for the env's own
    limit and its correction stays a fraction of the trained one."""
    strong = gym.make("TaskSpaceTwoLink-v0", scenario="heavy_disturbance")
    weak = gym.make("TaskSpaceTwoLink-v0", scenario="torque_limited")
    on_strong, on_weak = agents.make(name, env=strong), agents.make(name, env=weak)
    assert on_strong.torque_gain is None and on_weak.torque_gain.tolist() == [1500.0 / 300.0, 1500.0 / 80.0]
    obs, _ = weak.reset(seed=3)
    limit = np.array([300.0, 80.0])
    torques_weak = on_weak.predict(obs, deterministic=True)[0] * limit
    if name == "ppo":
        wanted = np.clip(on_strong.predict(obs, deterministic=True)[0] * 1500.0, -limit, limit)
    else:
        base = on_weak.controller.predict(obs, deterministic=True)[0] * limit
        wanted = np.clip(base + on_weak.fraction * 1500.0 * on_weak.policy_action(obs), -limit, limit)
    np.testing.assert_allclose(torques_weak, wanted, rtol=1e-12, atol=1e-9)
