"""Scenarios: the paper defaults, YAML loading, and errors that name the key and the file."""

import numpy as np
import pytest
import yaml

import gymnasium as gym
import fsmc_gym  # noqa: F401
from fsmc_gym.disturbances import BandLimitedNoise, Impulse, Sinusoid, Step, make_disturbance
from fsmc_gym.scenario import CONFIG_DIR, Scenario, ScenarioError
from fsmc_gym.trajectories import Circle, FigureEight, QuinticPointToPoint, check_reachable
from fsmc_gym.model import ArmParams


def test_paper_yaml_is_the_default_scenario():
    assert Scenario.from_yaml(CONFIG_DIR / "paper.yaml") == Scenario()


def test_paper_scenario_values_of_design_section_2():
    sc = Scenario()
    assert (sc.true_arm.L1, sc.true_arm.m1, sc.true_arm.L2, sc.true_arm.m2, sc.true_arm.g) == (1.0, 10.0, 0.8, 8.0, 9.8)
    assert (sc.nominal_arm.L1, sc.nominal_arm.m1, sc.nominal_arm.L2, sc.nominal_arm.m2) == (1.1, 9.5, 0.9, 7.5)
    assert sc.control_period == 0.001 and sc.horizon == 10.0 and sc.max_episode_steps == 10_000
    assert sc.initial_offset == (0.01, -0.01) and sc.settle_time == 1.0


@pytest.mark.parametrize("name", sorted(p.stem for p in CONFIG_DIR.glob("*.yaml")))
def test_every_shipped_scenario_loads_and_runs(name):
    env = gym.make("TaskSpaceTwoLink-v0", scenario=name)
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(np.zeros(2, np.float32))
    assert np.all(np.isfinite(obs))


def write(tmp_path, data):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return path


@pytest.mark.parametrize("data, key", [
    ({"horizn": 5.0}, "horizn"),
    ({"true_arm": {"L3": 1.0}}, "L3"),
    ({"true_arm": {"m1": -2.0}}, "m1"),
    ({"control_period": 0}, "control_period"),
    ({"control_period": "fast"}, "control_period"),
    ({"torque_limit": [100, -1]}, "torque_limit"),
    ({"torque_limit": [1, 2, 3]}, "torque_limit"),
    ({"reward": {"tracking_wieght": 1}}, "tracking_wieght"),
    ({"reference": {"type": "spiral"}}, "spiral"),
    ({"reference": {"radius": -0.1}}, "radius"),
    ({"reference": {"center": [3.0, 3.0]}}, "outside the arm's reach"),
    ({"reference": {"center": [1.7, 0.0], "radius": 0.099}, "initial_offset": [-0.01, 0]}, "singularity"),
    ({"disturbance": {"type": "sinusoid", "amplitud": 3}}, "amplitud"),
    ({"randomize": {"mass": 0.1}}, "randomize.mass"),
    ({"randomize": {"m1": 1.5}}, "randomize.m1"),
    ({"observation_noise": {"q": 0.1}}, "observation_noise"),
    ({"elbow_up": "yes"}, "elbow_up"),
])
def test_bad_scenario_file_names_key_and_file(tmp_path, data, key):
    path = write(tmp_path, data)
    with pytest.raises(ScenarioError) as err:
        Scenario.from_yaml(path)
    assert key in str(err.value) and str(path) in str(err.value)


def test_bad_yaml_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="not valid YAML"):
        Scenario.from_yaml(write(tmp_path, "a: [1, 2"))
    with pytest.raises(ScenarioError, match="neither a file nor a name"):
        Scenario.from_yaml("no_such_scenario")


def test_keyword_overrides_through_gym_make():
    env = gym.make("TaskSpaceTwoLink-v0", horizon=2.0, true_arm={"m2": 9.0})
    sc = env.unwrapped.scenario
    assert sc.horizon == 2.0 and sc.true_arm.m2 == 9.0 and sc.true_arm.m1 == 10.0
    with pytest.raises(ScenarioError, match="horizn"):
        gym.make("TaskSpaceTwoLink-v0", horizn=2.0)


@pytest.mark.parametrize("ref", [Circle(), FigureEight(), QuinticPointToPoint()])
def test_references_have_consistent_analytic_derivatives(ref):
    t = np.linspace(0.0, 3.0, 3001)
    x, dx, ddx = ref.evaluate(t)
    h = t[1] - t[0]
    assert np.allclose(np.gradient(x, h, axis=0)[1:-1], dx[1:-1], atol=1e-5)
    assert np.allclose(np.gradient(dx, h, axis=0)[1:-1], ddx[1:-1], atol=2e-3)
    for k in (0, 1234, 3000):
        assert np.allclose(ref.at(t[k]), np.concatenate([x[k], dx[k], ddx[k]]))


def test_quintic_is_rest_to_rest():
    ref = QuinticPointToPoint(start=(1.2, 0.8), goal=(0.9, 1.0), duration=2.0)
    x, dx, ddx = ref.evaluate(np.array([0.0, 2.0, 3.0]))
    assert np.allclose(x[0], [1.2, 0.8]) and np.allclose(x[1:], [0.9, 1.0])
    assert np.allclose(dx, 0) and np.allclose(ddx, 0)


def test_reachability_check():
    check_reachable(Circle(), ArmParams(), 10.0)
    with pytest.raises(ValueError, match="reach"):
        check_reachable(Circle(center=(1.7, 0.0), radius=0.2), ArmParams(), 10.0)


@pytest.mark.parametrize("dist", [Sinusoid(random_phase=True), Step(), Impulse(time=0.5, width=0.1),
                                  BandLimitedNoise()])
def test_disturbances_scalar_equals_batched_and_are_seeded(dist):
    dist.reset(np.random.default_rng(1))
    t = np.linspace(0, 2, 201)
    batch = dist.evaluate(t)
    assert np.allclose([dist(tk) for tk in t], batch)
    dist.reset(np.random.default_rng(1))
    assert np.allclose(dist.evaluate(t), batch)


def test_paper_disturbance_is_4_sin_t():
    d = make_disturbance({"type": "sinusoid", "amplitude": [4, 4], "omega": 1.0})
    d.reset(np.random.default_rng(0))
    assert np.allclose(d(1.0), (4 * np.sin(1.0),) * 2)


def test_band_limited_noise_statistics():
    d = BandLimitedNoise(std=(3.0, 1.0), cutoff_hz=5.0, n_components=64)
    d.reset(np.random.default_rng(0))
    f = d.evaluate(np.arange(0, 200, 0.001))
    assert np.allclose(f.std(0), [3.0, 1.0], rtol=0.25)
    spectrum = np.abs(np.fft.rfft(f[:, 0] * np.hanning(f.shape[0]))) ** 2
    freqs = np.fft.rfftfreq(f.shape[0], 0.001)
    assert spectrum[freqs > 5.5].sum() < 1e-6 * spectrum.sum()  # band-limited
    assert spectrum[freqs < 2.5].sum() > 0.2 * spectrum.sum()  # and spread over the band


@pytest.mark.parametrize("data, key", [
    ({"disturbance": {"type": "sinusoid", "random_phase": "no"}}, "random_phase"),
    ({"disturbance": {"type": "sinusoid", "omega": float("nan")}}, "omega"),
    ({"disturbance": {"type": "sinusoid", "amplitude": 4}}, "amplitude"),
    ({"disturbance": {"type": "band_limited_noise", "n_components": 2.5}}, "n_components"),
    ({"reference": {"omega": float("nan")}}, "omega"),
    ({"reference": {"center": "ab"}}, "center"),
    ({"settle_time": float("nan")}, "settle_time"),
    ({"observation_noise": {"x": True}}, "observation_noise.x"),
    ({"reward": {"tracking_weight": True}}, "reward.tracking_weight"),
    ({"substeps": True}, "substeps"),
])
def test_bad_values_are_named(tmp_path, data, key):
    path = write(tmp_path, data)
    with pytest.raises(ScenarioError) as err:
        Scenario.from_yaml(path)
    assert key in str(err.value) and str(path) in str(err.value)


def test_keyword_overrides_merge_into_a_named_scenario():
    """An override of one nested key keeps the file's others (not the paper's defaults)."""
    from fsmc_gym.scenario import load_scenario

    ref = load_scenario("figure_eight", reference={"omega": 2.0}).reference
    assert ref["type"] == "figure_eight" and ref["omega"] == 2.0 and ref["width"] == 0.2
    dist = load_scenario("heavy_disturbance", disturbance={"omega": 2.0}).disturbance
    assert dist["amplitude"] == (40.0, 40.0) and dist["random_phase"] is True and dist["omega"] == 2.0
    assert load_scenario("measurement_noise", observation_noise={"x": 0.0}).observation_noise == {"x": 0.0, "dx": 0.001}
    assert load_scenario("randomized", true_arm={"m1": 11.0}).randomize["L2"] == 0.1
    assert load_scenario("randomized", randomize={}).randomize == {}  # randomize replaces
    replaced = load_scenario("figure_eight").replace(reference={"omega": 3.0}, horizon=2.0)
    assert replaced.reference["type"] == "figure_eight" and replaced.horizon == 2.0 and replaced.name == "figure_eight"
    assert load_scenario("heavy_disturbance", disturbance={"type": "step"}).disturbance == {"type": "step"}


def test_mixed_corners_of_randomized_lengths_are_checked(tmp_path):
    """A path reachable by the both-short and both-long arms but not by a long L1 with a short L2."""
    path = write(tmp_path, {"reference": {"center": [0.45, 0.0], "radius": 0.05}, "initial_offset": [0.0, 0.0],
                            "randomize": {"L1": 0.3, "L2": 0.3}})
    with pytest.raises(ScenarioError, match="reference"):
        Scenario.from_yaml(path)
