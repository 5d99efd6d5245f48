"""The shipped scenario files of issue 10: every file loads, says what it tests,
its reference is reachable by every arm it can draw, and the paper's fuzzy SMC runs it without
terminating; the new reference features (the quintic's way back) against their closed forms."""

import dataclasses
import math

import numpy as np
import pytest
import yaml

from fsmc_gym import agents
import gymnasium as gym
import fsmc_gym  # noqa: F401
from fsmc_gym.sim.scenario import CONFIG_DIR, Scenario, ScenarioError
from fsmc_gym.evaluation.splits import load_splits
from fsmc_gym.sim.trajectories import QuinticPointToPoint, check_reachable

SUITE = ("paper", "circle_reverse", "circle_fast", "circle_offset", "figure_eight", "point_to_point",
         "disturbance_shift", "no_disturbance", "heavy_disturbance", "arm_beyond", "control_period_2ms",
         "measurement_noise", "actuator_lag", "training", "validation", "hardware", "step_disturbance",
         "band_disturbance", "near_singularity", "stress", "validation_hardware", "heavy_noise")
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


# ------------------------------------------------------------------ issue 16 item 2: a split like hardware
SPLITS = load_splits()
TEST = [n for n in SPLITS["test"].scenarios if n != "paper"]
VALIDATION_HW = [n for n in SPLITS["validation"].scenarios if n.startswith("val_")]


def kinds(names):
    """The kinds of variation a list of scenarios covers (issue 16 item 2's list)."""
    found = set()
    for name in names:
        sc = Scenario.from_yaml(name)
        kind = sc.disturbance.get("type")
        found |= {"step"} if kind == "step" else {"band"} if kind == "band_limited_noise" else set()
        found |= {"fast"} if abs(sc.reference.get("omega", 0.0)) >= 3.0 else set()
        found |= {"2 ms"} if sc.control_period == 0.002 else set()
        if sc.reference.get("type") == "circle":
            far = math.hypot(*sc.reference["center"]) + sc.reference["radius"]
            reach = float(sc.true_arm.L1 + sc.true_arm.L2)
            found |= {"near singularity"} if far > 0.96 * reach else set()
        stress = sc.control_period == 0.002 and kind == "band_limited_noise" and bool(sc.randomize)
        found |= {"stress"} if stress else set()
    return found


def _bases(name: str) -> list[str]:
    """The chain of ``base:`` keys from the scenario file ``name`` down (its own name first)."""
    chain = [name]
    while True:
        base = yaml.safe_load((CONFIG_DIR / f"{chain[-1]}.yaml").read_text()).get("base")
        if base is None:
            return chain
        chain.append(base)


@pytest.mark.parametrize("name", TEST)
def test_every_test_scenario_but_the_papers_carries_noise_and_a_few_ms_of_lag(name):
    """On the hardware base (directly, or through another test scenario: stiction on friction,
    torque_limited on heavy_disturbance): noise on every position channel, and on every velocity one,
    or velocities by a filtered difference of the noisy positions (filtered_velocity)."""
    sc = Scenario.from_yaml(name)
    assert sc.sensors.q > 0 and sc.sensors.x > 0, name
    assert (sc.sensors.dq > 0 and sc.sensors.dx > 0) or sc.sensors.velocity_cutoff > 0, name
    assert 0.002 <= sc.actuators.lag <= 0.008, name
    assert _bases(name)[-1] == "hardware", _bases(name)


def test_the_paper_scenario_stays_on_the_board_as_the_clean_case():
    assert "paper" in SPLITS["test"].scenarios
    sc = Scenario.from_yaml("paper")
    assert not sc.sensors.active and not sc.actuators.active and sc == Scenario(source=sc.source)


def test_the_test_split_has_every_kind_and_validation_the_same_kinds_with_other_values():
    wanted = {"step", "band", "fast", "2 ms", "near singularity", "stress"}
    assert kinds(TEST) >= wanted and kinds(VALIDATION_HW) >= wanted
    test_values = [dataclasses.replace(Scenario.from_yaml(n), name="x") for n in TEST]
    for name in VALIDATION_HW:
        sc = Scenario.from_yaml(name)
        assert sc.sensors.q > 0 and sc.actuators.lag > 0, name
        assert dataclasses.replace(sc, name="x") not in test_values, name   # other values than every test case
    assert Scenario.from_yaml("validation_hardware").sensors != Scenario.from_yaml("hardware").sensors


def test_a_scenario_file_builds_on_its_base_and_a_cycle_is_named(tmp_path):
    (tmp_path / "a.yaml").write_text("name: a\nbase: hardware\nactuators: {rate_limit: 1000.0}\nsensors: {q: 0.002}\n")
    a = Scenario.from_yaml(tmp_path / "a.yaml")
    hw = Scenario.from_yaml("hardware")
    assert a.actuators.lag == hw.actuators.lag and a.actuators.rate_limit == (1000.0, 1000.0)   # merged, not replaced
    assert a.sensors.q == 0.002 and a.sensors.dx == hw.sensors.dx and a.name == "a"
    (tmp_path / "b.yaml").write_text("name: b\nbase: a.yaml\ncontrol_period: 0.002\n")      # relative to the file
    b = Scenario.from_yaml(tmp_path / "b.yaml", horizon=2.0)
    assert b.control_period == 0.002 and b.sensors.q == 0.002 and b.horizon == 2.0
    (tmp_path / "c.yaml").write_text("name: c\nbase: d.yaml\n")
    (tmp_path / "d.yaml").write_text("name: d\nbase: c.yaml\n")
    with pytest.raises(ScenarioError, match=r"c\.yaml: base: .*cycle .*d\.yaml -> .*c\.yaml"):
        Scenario.from_yaml(tmp_path / "c.yaml")
    (tmp_path / "e.yaml").write_text("name: e\nbase: 3\n")
    with pytest.raises(ScenarioError, match="e.yaml: base: must be a scenario name"):
        Scenario.from_yaml(tmp_path / "e.yaml")
