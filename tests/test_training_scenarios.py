"""The training split on hardware-like sensors and drives (issue 16 item 8): the training scenarios
(configs/scenarios/training_*.yaml) carry every hardware effect of the test split at values of their
own, and the PPO configs train on their mixture (fsmc_gym.agents.ppo.vec_env.MixtureVecEnv)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from fsmc_gym.agents.ppo.config import load_config  # noqa: E402
from fsmc_gym.agents.ppo.vec_env import MixtureVecEnv, make_sb3_vec_env  # noqa: E402
from fsmc_gym.util.resources import AGENT_CONFIG_DIR  # noqa: E402
from fsmc_gym.sim.scenario import Scenario  # noqa: E402
from fsmc_gym.evaluation.splits import load_splits  # noqa: E402

MIXTURE = ("training_hardware", "training_friction", "training_payload", "training_lag")
TRAINS_ON = {"ppo": MIXTURE, "ppo-residual": ("training_hardware", "training_payload")}
CONFIGS = {"ppo": AGENT_CONFIG_DIR / "ppo.yaml", "ppo-residual": AGENT_CONFIG_DIR / "ppo_residual.yaml"}
SPLITS = load_splits()
HELD_OUT = {split: [Scenario.from_yaml(name) for name in SPLITS[split].scenarios] for split in ("validation", "test")}


def hardware_values(sc: Scenario) -> dict:
    """Each hardware effect's value in ``sc`` (None where it is off)."""
    s, a, p = sc.sensors, sc.actuators, sc.payload
    return {"noise": (s.q, s.dq, s.x, s.dx) if s.active else None, "encoder": s.encoder_counts or None,
            "dac": a.torque_resolution or None, "lag": a.lag or None,
            "friction": a.friction if a.frictional else None,
            "payload": (p.mass, p.time) if p.mass else None}


@pytest.fixture(scope="module")
def mixture():
    return {name: Scenario.from_yaml(name) for name in MIXTURE}


@pytest.mark.parametrize("algo", sorted(CONFIGS))
def test_the_ppo_configs_train_on_the_hardware_mixture(algo):
    cfg = load_config(algo, CONFIGS[algo])
    assert cfg.scenarios == TRAINS_ON[algo] and cfg.n_envs % len(cfg.scenarios) == 0


def test_the_mixture_carries_every_hardware_effect(mixture):
    seen = {key for sc in mixture.values() for key, value in hardware_values(sc).items() if value is not None}
    assert seen == {"noise", "encoder", "dac", "lag", "friction", "payload"}
    for sc in mixture.values():   # each builds on the base: noise, quantization and a lag everywhere
        values = hardware_values(sc)
        assert all(values[k] is not None for k in ("noise", "encoder", "dac", "lag")), sc.name
        assert sc.randomize and sc.reference["type"] == "random"      # training.yaml's per-episode draws


def test_no_hardware_value_is_a_validation_or_test_value(mixture):
    for split, scenarios in HELD_OUT.items():
        for key in ("noise", "encoder", "dac", "lag", "friction", "payload"):
            held = {hardware_values(sc)[key] for sc in scenarios} - {None}
            assert held, f"the {split} split has no {key}: nothing to be disjoint from"
            for sc in mixture.values():
                value = hardware_values(sc)[key]
                assert value is None or value not in held, f"{sc.name}: {key} {value} is a {split} value"


def test_no_training_scenario_is_held_out():
    names = set(MIXTURE) | set(SPLITS["training"].scenarios)
    for split in ("validation", "test"):
        assert not names & set(SPLITS[split].scenarios), split
        assert not names & {sc.name for sc in HELD_OUT[split]}, split


def test_every_draw_of_the_mixture_starts(mixture):
    """Each scenario's arm and reference draws are reachable (checked at load) and an episode of each
    starts and steps, on every group of a training env's first seeds."""
    for sc in mixture.values():
        venv = make_sb3_vec_env(4, seed=0, scenario=sc.replace(horizon=0.05), monitor=False)
        obs = venv.reset()
        for _ in range(10):
            obs, rewards, dones, _ = venv.step(np.zeros((4, 2), dtype=np.float32))
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(rewards)), sc.name
        venv.close()


def _rollout(venv, actions: np.ndarray) -> tuple:
    obs = [venv.reset()]
    rewards, dones, terminal = [], [], []
    for a in actions:
        o, r, d, infos = venv.step(a)
        obs.append(o), rewards.append(r), dones.append(d)
        terminal.append([info.get("terminal_observation") for info in infos])
    return np.array(obs), np.array(rewards), np.array(dones), terminal


def test_a_mixture_steps_as_its_groups_do_on_their_own():
    """Oracle: the groups stepped separately with the same seeds and actions. Short episodes, so that
    the groups reset (at different steps: after 30 and 40 steps) within the rollout."""
    scenarios = [Scenario.from_yaml("training_friction", horizon=0.03),
                 Scenario.from_yaml("training_lag", horizon=0.04)]
    actions = np.random.default_rng(0).uniform(-0.02, 0.02, size=(70, 5, 2)).astype(np.float32)
    mixed = MixtureVecEnv([make_sb3_vec_env(n, monitor=False, scenario=sc) for n, sc in zip((2, 3), scenarios)])
    mixed.seed(7)
    got = _rollout(mixed, actions)
    alone = []
    for (n, lo), sc in zip(((2, 0), (3, 2)), scenarios):
        venv = make_sb3_vec_env(n, seed=7 + lo, monitor=False, scenario=sc)
        alone.append(_rollout(venv, actions[:, lo:lo + n]))
    np.testing.assert_array_equal(got[0], np.concatenate([a[0] for a in alone], axis=1))
    np.testing.assert_array_equal(got[1], np.concatenate([a[1] for a in alone], axis=1))
    np.testing.assert_array_equal(got[2], np.concatenate([a[2] for a in alone], axis=1))
    assert got[2][:, :2].any() and got[2][:, 2:].any() and not np.array_equal(got[2][:, 0], got[2][:, 2])
    for step, row in enumerate(got[3]):
        joined = alone[0][3][step] + alone[1][3][step]
        for mine, theirs in zip(row, joined):
            assert (mine is None) == (theirs is None) and (mine is None or np.array_equal(mine, theirs))
    assert mixed.get_attr("dt", [1, 4]) == [0.001, 0.001]   # index 4 is group 1's last sub-env
    mixed.close()


def test_a_mixture_refuses_groups_of_other_shapes():
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    other = DummyVecEnv([lambda: gym.make("Pendulum-v1")])
    with pytest.raises(ValueError, match="group 1"):
        MixtureVecEnv([make_sb3_vec_env(1, monitor=False), other])
