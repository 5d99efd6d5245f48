"""The hardware effects of a scenario (``actuators``: friction, the DAC's resolution; ``sensors``: the
encoders' counts) against closed forms and an energy balance, on both backends and the vector env."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsmc_gym.envs.two_link_env import TaskSpaceTwoLinkEnv
from fsmc_gym.sim.episode import EpisodeRules
from fsmc_gym.sim.functional import friction, quantize
from fsmc_gym.sim.scenario import load_scenario
from fsmc_gym.sim.model import total_energy
from fsmc_gym.envs.vector_env import TaskSpaceTwoLinkVectorEnv

FRICTION = {"coulomb": [4.0, 2.0], "viscous": [3.0, 1.5], "friction_speed": 0.05}
STRIBECK = {**FRICTION, "stiction": [3.0, 1.5], "stribeck_speed": 0.5}  # breakaway 7 / 3.5 N m near rest


def _run(env, actions):
    obs, info = env.reset(seed=0)
    out = [(obs, info)]
    for a in actions:
        obs, _, term, trunc, info = env.step(a)
        out.append((obs, info))
        if term or trunc:
            break
    return out


def test_quantize_rounds_to_the_nearest_step():
    assert quantize(0.26, 0.1) == pytest.approx(0.3)
    assert quantize(-0.26, 0.1) == pytest.approx(-0.3)
    assert quantize(0.04, 0.1) == 0.0
    x = np.random.default_rng(0).uniform(-7, 7, 200)
    q = np.array([quantize(v, 0.013) for v in x])
    assert np.all(np.abs(q - x) <= 0.0065 + 1e-12)
    assert np.allclose(q / 0.013, np.round(q / 0.013), atol=1e-9)


def test_the_dac_applies_torques_on_its_grid():
    step = 0.5
    env = TaskSpaceTwoLinkEnv(horizon=0.2, actuators={"torque_resolution": step})
    rng = np.random.default_rng(1)
    actions = rng.uniform(-0.2, 0.2, (100, 2))
    limit = env.torque_limit
    for a, (_, info) in zip(actions, _run(env, actions)[1:]):
        u = info["torque"]
        assert np.allclose(u / step, np.round(u / step), atol=1e-9), u  # on the DAC's grid
        assert np.all(np.abs(u - a * limit) <= step / 2 + 1e-9)          # the nearest step


@pytest.mark.parametrize("step, lag", [(1000.0, 0.0), (0.046, 0.0), (0.046, 0.003), (0.7, 0.0)])
def test_the_dac_never_exceeds_the_torque_limit(step, lag):
    """A step that does not divide the limit: full commands give the largest code inside it (1000 N m
    once gave 2000 N m, 0.046 N m gave 1500.014 N m, past the limit and the observation space)."""
    env = TaskSpaceTwoLinkEnv(horizon=0.05, actuators={"torque_resolution": step, "lag": lag})
    limit = env.torque_limit
    top = np.floor(limit / step) * step
    steps = _run(env, np.tile([1.0, -1.0], (50, 1)))
    for obs, info in steps:
        assert np.all(np.abs(info["torque"]) <= limit), info["torque"]
        assert env.observation_space.contains(obs)
    if lag == 0.0:
        assert np.array_equal(steps[-1][1]["torque"], [top[0], -top[1]])


def test_encoders_measure_whole_counts_within_half_a_count():
    counts = 2048
    env = TaskSpaceTwoLinkEnv(horizon=0.2, sensors={"encoder_counts": counts})
    count = 2 * math.pi / counts
    for obs, info in _run(env, np.full((100, 2), 0.05)):
        q_m, q = obs[0:2], info["q"]
        assert np.allclose(q_m / count, np.round(q_m / count), atol=1e-6)
        assert np.all(np.abs(q_m - q) <= count / 2 + 1e-12)
        assert np.array_equal(obs[2:4], info["dq"])  # velocities are not quantized


@pytest.mark.parametrize("actuators", [FRICTION, STRIBECK], ids=["coulomb", "stribeck"])
@pytest.mark.parametrize("backend", ["analytic", "pymunk"])
def test_friction_dissipates_exactly_the_power_it_takes(backend, actuators):
    """No gravity, no disturbance, no torque: the arm coasts, and its energy falls by the work of the
    friction torques, sum_i tau_f,i q_i' dt (trapezoid on the 1 ms grid), an independent oracle."""
    arm = {"L1": 1.0, "L2": 0.8, "m1": 10.0, "m2": 8.0, "g": 0.0, "I1": 0.002, "I2": 0.0016}
    env = TaskSpaceTwoLinkEnv(backend=backend, horizon=0.3, true_arm=arm, nominal_arm=arm, disturbance=None,
                              actuators=actuators, termination={"max_error": 10.0})
    env.reset(seed=0)
    env.core.state["dq"][0] = (2.0, -3.0)  # a push: then coast
    if not env.backend.compiled:
        env.backend.reset(env.true_arm, (*env.core.state["q"][0], 2.0, -3.0))
    steps = [(env.core.state["q"][0].copy(), env.core.state["dq"][0].copy())]
    for _ in range(300):
        _, _, term, trunc, info = env.step(np.zeros(2))
        steps.append((info["q"].copy(), info["dq"].copy()))
    params = env.true_arm
    energy = np.array([total_energy(params, q, dq) for q, dq in steps])
    cfg = env.core.config
    power = np.array([sum(np.multiply(friction(cfg, dq[0], dq[1]), dq)) for _, dq in steps])
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * env.dt)])
    assert energy[-1] < 0.8 * energy[0]  # it does dissipate
    assert np.allclose(energy[0] - energy, work, rtol=0, atol=2e-3 * energy[0])


@pytest.mark.parametrize("actuators", [FRICTION, STRIBECK], ids=["coulomb", "stribeck"])
def test_friction_on_pymunk_follows_the_analytic_backend(actuators):
    actions = np.tile([0.02, -0.01], (200, 1))
    runs = [_run(TaskSpaceTwoLinkEnv(backend=b, horizon=0.2, actuators=actuators), actions) for b in ("analytic", "pymunk")]
    qa = np.array([i["q"] for _, i in runs[0]])
    qp = np.array([i["q"] for _, i in runs[1]])
    assert len(qa) == len(qp) == 201
    assert np.max(np.abs(qa - qp)) < 1e-4
    frictionless = np.array([i["q"] for _, i in _run(TaskSpaceTwoLinkEnv(horizon=0.2), actions)])
    assert np.max(np.abs(qa - frictionless)) > 1e-3  # the friction matters at this scale


def test_the_vector_env_has_the_same_hardware():
    kw = dict(horizon=0.1, actuators={**FRICTION, "torque_resolution": 0.25}, sensors={"encoder_counts": 4096})
    vec = TaskSpaceTwoLinkVectorEnv(2, **kw)
    obs, _ = vec.reset(seed=3)
    singles = [TaskSpaceTwoLinkEnv(**kw) for _ in range(2)]
    firsts = [e.reset(seed=3 + i)[0] for i, e in enumerate(singles)]
    assert np.array_equal(obs, np.array(firsts))
    rng = np.random.default_rng(0)
    for _ in range(60):
        a = rng.uniform(-0.1, 0.1, (2, 2))
        obs, *_ = vec.step(a)
        assert np.array_equal(obs, np.array([e.step(a[i])[0] for i, e in enumerate(singles)]))


def test_a_payload_combines_with_link_two_by_the_parallel_axis_theorem():
    from fsmc_gym.sim.model import ArmParams
    from fsmc_gym.sim.scenario import PayloadConfig

    point = PayloadConfig(mass=2.0).carrying(ArmParams())  # the paper's point masses: stays a point mass
    assert (point.m2, point.r2, point.I2) == (10.0, 0.8, 0.0)
    arm = ArmParams(m2=8.0, lc2=0.5, I2=0.3)
    loaded = PayloadConfig(mass=2.0).carrying(arm)
    assert loaded.m2 == 10.0 and loaded.r2 == pytest.approx((8.0 * 0.5 + 2.0 * 0.8) / 10.0)
    # the inertia about joint 2 and the first moment are the two bodies' sums
    assert loaded.m2 * loaded.r2 ** 2 + loaded.I2 == pytest.approx(8.0 * 0.5 ** 2 + 0.3 + 2.0 * 0.8 ** 2)
    assert loaded.m2 * loaded.r2 == pytest.approx(8.0 * 0.5 + 2.0 * 0.8)


def test_a_payload_from_the_start_is_the_arm_that_carries_it():
    """The env picks the payload up at ``time``: from t = 0 its episode is bitwise the episode of an env
    whose true arm is the carrying one; picked up later, it is the plain arm's episode until then."""
    from fsmc_gym.sim.scenario import PayloadConfig, load_scenario

    actions = np.tile([0.05, 0.02], (150, 1))
    base = load_scenario(None, horizon=0.15)
    carrying = PayloadConfig(mass=3.0).carrying(base.true_arm)
    at_start = _run(TaskSpaceTwoLinkEnv(horizon=0.15, payload={"mass": 3.0, "time": 0.0}), actions)
    heavy = _run(TaskSpaceTwoLinkEnv(horizon=0.15, true_arm=dict(carrying.__dict__)), actions)
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(at_start, heavy, strict=True))
    later = _run(TaskSpaceTwoLinkEnv(horizon=0.15, payload={"mass": 3.0, "time": 0.05}), actions)
    plain = _run(TaskSpaceTwoLinkEnv(horizon=0.15), actions)
    k = 50  # the step that starts at t = 0.05 s is the first with the payload
    assert all(np.array_equal(a[0], b[0]) for a, b in zip(later[:k + 1], plain[:k + 1]))
    assert not np.array_equal(later[k + 1][0], plain[k + 1][0])
    assert np.max(np.abs(later[-1][1]["q"] - plain[-1][1]["q"])) > 1e-4


@pytest.mark.parametrize("time", [0.0, 0.05, 0.0505])
def test_a_payload_on_pymunk_follows_the_analytic_backend(time):
    """At every pick-up time, the default 0 included (pymunk once kept the plain arm then), pymunk's
    joints follow the analytic backend's, and both differ from the arm without the payload."""
    actions = np.tile([0.03, 0.01], (150, 1))
    kw = dict(horizon=0.15, payload={"mass": 30.0, "time": time})
    qa = np.array([i["q"] for _, i in _run(TaskSpaceTwoLinkEnv(**kw), actions)])
    qp = np.array([i["q"] for _, i in _run(TaskSpaceTwoLinkEnv(backend="pymunk", **kw), actions)])
    plain = np.array([i["q"] for _, i in _run(TaskSpaceTwoLinkEnv(backend="pymunk", horizon=0.15), actions)])
    assert np.max(np.abs(qa - qp)) < 1e-5
    assert np.max(np.abs(qp - plain)) > 1e-3


@pytest.mark.parametrize("backend", ["analytic", "pymunk"])
def test_joint_limits_stop_the_joint_at_rest(backend):
    env = TaskSpaceTwoLinkEnv(backend=backend, horizon=0.3, joint_limits=[[-3.0, 3.0], [1.0, 1.35]],
                              termination={"max_error": 10.0})
    steps = _run(env, np.tile([0.0, 0.3], (300, 1)))  # drive the elbow into its upper stop
    q2 = np.array([i["q"][1] for _, i in steps])
    dq2 = np.array([i["dq"][1] for _, i in steps])
    assert np.all(q2 <= 1.35) and np.all(q2 >= 1.0)
    hit = np.flatnonzero(q2 == 1.35)
    assert hit.size > 100, "the joint reaches its stop and stays there"
    assert np.all(dq2[hit] == 0.0)
    assert np.all(np.diff(q2[:hit[0]]) > 0)  # it moved freely until the stop


@pytest.mark.parametrize("backend", ["analytic", "pymunk"])
def test_joint_limits_that_exclude_the_start_are_refused(backend):
    """Limits the start violates once jumped the arm 1.98 rad onto its stop in the first 1 ms step."""
    import gymnasium as gym

    from fsmc_gym.sim.episode import ResetError
    from fsmc_gym.sim.scenario import ScenarioError

    with pytest.raises(ScenarioError, match=r"joint_limits exclude the start: q1 = .* outside \[2, 3\]"):
        TaskSpaceTwoLinkEnv(backend=backend, joint_limits=[[2.0, 3.0], [2.5, 3.0]])
    env = TaskSpaceTwoLinkEnv(backend=backend, scenario="randomized", joint_limits=[[2.0, 3.0], [2.5, 3.0]])
    with pytest.raises(ResetError, match="joint_limits exclude the start"):  # a start drawn per episode
        env.reset(seed=0)
    vec = gym.make_vec("TaskSpaceTwoLink-v0", num_envs=2, scenario="randomized", joint_limits=[[2.0, 3.0], [2.5, 3.0]])
    with pytest.raises(ResetError, match="joint_limits exclude the start"):
        vec.reset(seed=0)


def test_joint_limits_are_checked():
    from fsmc_gym.sim.scenario import ScenarioError, load_scenario

    with pytest.raises(ScenarioError, match=r"joint_limits.*q2.*min < max"):
        load_scenario(None, joint_limits=[[-3.0, 3.0], [1.0, 0.5]])


def test_the_stribeck_peak_breaks_away_above_the_coulomb_level_and_falls_back_to_it():
    """The friction curve of `stiction` (Coulomb 8 N m, stiction 6 N m over 0.05 rad/s, tanh width
    0.01 rad/s, viscous 2 N m s) at speeds written out by hand: odd in the speed, its peak 12.7 N m
    at 0.021 rad/s (the tanh's rise meets the Stribeck fall, under the 14 N m breakaway level), the
    Coulomb level plus the viscous term far from rest, and the friction scenario's curve (no stiction)
    unchanged."""
    cfg = EpisodeRules(load_scenario("stiction")).config()
    plain = EpisodeRules(load_scenario("friction")).config()
    for v in (0.03, 0.05, 0.2, 1.0):
        expected = (8.0 + 6.0 * math.exp(-(v / 0.05) ** 2)) * math.tanh(v / 0.01) + 2.0 * v
        assert friction(cfg, v, -v)[0] == pytest.approx(expected, rel=1e-15)
        assert friction(cfg, -v, v)[0] == -friction(cfg, v, -v)[0]
        assert friction(plain, v, 0.0)[0] == 8.0 * math.tanh(v / 0.01) + 2.0 * v
    peak = max(np.linspace(0.0, 0.2, 2001), key=lambda v: friction(cfg, v, 0.0)[0])
    assert peak == pytest.approx(0.0208, abs=1e-4) and friction(cfg, peak, 0.0)[0] == pytest.approx(12.69, abs=0.01)
    assert friction(cfg, 1.0, 0.0)[0] == pytest.approx(10.0, rel=1e-12)  # Coulomb 8 + viscous 2, the peak gone
    assert friction(cfg, 0.0, 0.0) == (0.0, 0.0)
