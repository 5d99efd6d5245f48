"""The shipped scenario files of issue 10 (ISSUE10_SUITE.md): every file loads, says what it tests,
its reference is reachable by every arm it can draw, and the paper's fuzzy SMC runs it without
terminating; the new reference features (the quintic's way back) against their closed forms."""

import dataclasses
import math

import numpy as np
import pytest

import agents
import gymnasium as gym
import fsmc_gym  # noqa: F401
from fsmc_gym.scenario import CONFIG_DIR, Scenario
from fsmc_gym.trajectories import QuinticPointToPoint, check_reachable

SUITE = ("paper", "circle_reverse", "circle_fast", "circle_offset", "figure_eight", "point_to_point",
         "disturbance_shift", "no_disturbance", "heavy_disturbance", "arm_beyond", "control_period_2ms",
         "measurement_noise", "actuator_lag", "training", "validation")
SHIPPED = sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))


def test_the_suite_of_issue_10_is_shipped():
    assert set(SUITE) <= set(SHIPPED), sorted(set(SUITE) - set(SHIPPED))


@pytest.mark.parametrize("name", SHIPPED)
def test_every_file_has_a_header_its_name_and_loads(name):
    text = (CONFIG_DIR / f"{name}.yaml").read_text()
    assert text.startswith("# "), f"{name}.yaml has no comment header saying what it tests"
    sc = Scenario.from_yaml(name)  # validation includes reachability for every arm it can draw
    assert sc.name == name


@pytest.mark.parametrize("name", SHIPPED)
def test_every_file_runs_half_a_second_of_fsmc_without_terminating(name):
    env = gym.make("TaskSpaceTwoLink-v0", scenario=name)
    agent = agents.make("fsmc", env)
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        for _ in range(int(round(0.5 / env.unwrapped.dt))):
            action, _ = agent.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            assert not terminated, (name, seed, info.get("termination_reason"))
            assert env.observation_space.contains(obs)


def test_circle_reverse_runs_backwards():
    sc = Scenario.from_yaml("circle_reverse")
    x, dx, _ = sc.make_reference().evaluate(np.array([0.0]))
    assert sc.reference["omega"] == -1.0 and dx[0, 1] < 0.0  # clockwise from the circle's right point


def quintic_oracle(t, start, goal, duration, hold):
    """The way out and back written from the formula, leg by leg."""
    start, goal = np.asarray(start), np.asarray(goal)
    if t <= duration + hold:
        origin, d, s = start, goal - start, t
    else:
        origin, d, s = goal, start - goal, t - duration - hold
    tau = min(max(s / duration, 0.0), 1.0)
    return origin + d * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)


def test_quintic_round_trip_against_its_formula_and_batched_equal_scalar():
    ref = QuinticPointToPoint(start=(1.2, 0.7), goal=(0.8, 1.1), duration=2.0, back=True, hold=2.0)
    t = np.linspace(0.0, 10.0, 10_001)
    x, dx, ddx = ref.evaluate(t)
    for k in range(t.size):
        assert np.allclose(x[k], quintic_oracle(t[k], ref.start, ref.goal, 2.0, 2.0), atol=1e-14)
        assert tuple(np.concatenate([x[k], dx[k], ddx[k]]).tolist()) == ref.at(float(t[k]))  # bitwise
    assert np.allclose(x[t >= 6.0], ref.start) and np.allclose(x[(t >= 2.0) & (t <= 4.0)], ref.goal)
    # velocity by finite differences of the position, both legs
    assert np.allclose(np.gradient(x[:, 0], t), dx[:, 0], atol=2e-5)
    assert abs(dx).max() == pytest.approx(1.875 * 0.4 / 2.0, rel=1e-6)  # 15/8 |d| / T at tau = 1/2


def test_quintic_without_back_is_unchanged():
    ref = QuinticPointToPoint()
    for t in (0.0, 0.7, 2.0, 5.0):
        tau = min(t / 2.0, 1.0)
        p = tau**3 * (10 - 15 * tau + 6 * tau * tau)
        assert ref.at(t)[:2] == (1.2 + (0.9 - 1.2) * p, 0.8 + (1.0 - 0.8) * p)
    assert not math.isnan(ref.radius_squared_range(10.0).low)


def test_validation_is_the_training_distribution_under_another_name():
    training, validation = Scenario.from_yaml("training"), Scenario.from_yaml("validation")
    assert validation.name == "validation"
    assert dataclasses.replace(validation, name="training") == training
    assert training.reference["type"] == "random" and training.randomize and training.sensors.q > 0


@pytest.mark.slow
def test_every_draw_of_the_training_distribution_is_reachable_and_starts():
    """Over many seeds every drawn episode starts (inverse kinematics of the drawn arm at the drawn
    reference's start) and its drawn reference lies inside the reach bound the scenario checked."""
    sc = Scenario.from_yaml("training", horizon=0.01)
    env = gym.make("TaskSpaceTwoLink-v0", scenario=sc).unwrapped
    near, far = env.rules.reference.radius_bounds(sc.initial_offset)
    kinds = set()
    t = np.linspace(0.0, 10.0, 2001)
    for seed in range(200):
        env.reset(seed=seed)
        ref = env.reference
        kinds.add(type(ref).__name__)
        rho = np.linalg.norm(ref.evaluate(t)[0], axis=-1)
        assert near <= rho.min() and rho.max() <= far
        check_reachable(ref, env.true_arm, 10.0, sc.initial_offset, min_abs_sin_q2=0.1)
    assert kinds == {"Circle", "FigureEight", "QuinticPointToPoint"}


def test_the_training_reference_and_disturbance_are_drawn_per_episode_and_repeat_with_the_seed():
    env = gym.make("TaskSpaceTwoLink-v0", scenario="training").unwrapped
    env.reset(seed=5)
    first = (env.reference, env.disturbance.omega, env.disturbance.amplitude, env.true_arm)
    env.reset(seed=6)
    assert (env.reference, env.disturbance.omega) != first[:2]
    env.reset(seed=5)
    assert (env.reference, env.disturbance.omega, env.disturbance.amplitude, env.true_arm) == first
    assert 0.5 <= env.disturbance.omega <= 3.0 and all(0.0 <= a <= 8.0 for a in env.disturbance.amplitude)


def test_random_reference_bounds_hold_every_draw():
    sc = Scenario.from_yaml("training")
    ref = sc.make_reference()
    bounds = ref.bounds()
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 10.0, 4001)
    for _ in range(300):
        x, dx, ddx = ref.draw(rng).evaluate(t)
        got = np.abs(np.concatenate([x, dx, ddx], -1)).max(0)
        assert np.all(got <= bounds * (1 + 1e-12)), (got, bounds)
