"""Sensors and actuators (issue 10 item 3): the lag against its closed form and an independent
integration of the augmented ODE, the rate limit, the noise statistics per channel, the delay of
exactly k steps, info noise-free, q/dq noise present, the vector env equal to single envs with all
of it on (bitwise, with autoreset). The compiled rules' closed forms (``actuate``, ``measure``) are in
``test_functional.py``, the lag's fraction at the stage times in ``test_oracles_backends.py``."""

import math

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.utils import seeding

import fsmc_gym  # noqa: F401
from fsmc_gym.sim.backends.analytic import AnalyticBackend
from fsmc_gym.sim.backends.pymunk_backend import PymunkBackend
from fsmc_gym.sim.disturbances import NoDisturbance
from fsmc_gym.sim.episode import EpisodeRules
from fsmc_gym.sim.functional import Core, force_at, params_of
from fsmc_gym.sim.model import ArmParams, forward_dynamics, task_state
from fsmc_gym.sim.observation import OBS_SLICES, unpack
from fsmc_gym.sim.scenario import Scenario, ScenarioError
from fsmc_gym.envs.vector_env import TaskSpaceTwoLinkVectorEnv

NO_GRAVITY = {"g": 0.0}
CHANNELS = ("q", "dq", "x", "dx")


def make(**kw):
    return gym.make("TaskSpaceTwoLink-v0", **kw).unwrapped


def joints(env) -> tuple:
    """The env's true joint state ``(q1, q2, q1', q2')`` (the functional core's state row)."""
    s = env.core.state[0]
    return (*s["q"].tolist(), *s["dq"].tolist())


def measured_and_true(obs, info):
    o = unpack(obs)
    return (np.concatenate([o[c] for c in CHANNELS]), np.concatenate([info[c] for c in CHANNELS]))


# ------------------------------------------------------------------------------------------ actuators
@pytest.mark.parametrize("backend", ["analytic", "pymunk"])
def test_lag_step_response_is_the_closed_form_at_the_period_boundaries(backend):
    tau = 0.007
    env = make(backend=backend, actuators={"lag": tau}, torque_limit=[1.0, 2.0], true_arm=NO_GRAVITY,
               horizon=0.1)
    env.reset(seed=0)
    for n in range(1, 101):
        obs, _, terminated, _, info = env.step(np.array([1.0, 1.0]))
        assert not terminated
        expected = np.array([1.0, 2.0]) * (1.0 - math.exp(-n * env.dt / tau))
        assert np.abs(unpack(obs)["torque"] - expected).max() < 1e-12, n
        assert np.array_equal(info["torque"], unpack(obs)["torque"])  # the torque applied at the period's end


def augmented_rk4(arm, state, commands, tau, dt, fine=200):
    """An independent oracle: the 6-state ODE (q, q', u) with tau u' = u_cmd - u, integrated by a
    fine RK4 of its own (no closed form of the lag), zero disturbance."""
    dc = arm.constants()
    y = np.array([*state, 0.0, 0.0])

    def f(y, c):
        a1, a2 = forward_dynamics(dc, y[0], y[1], y[2], y[3], y[4], y[5], 0.0, 0.0)
        return np.array([y[2], y[3], a1, a2, (c[0] - y[4]) / tau, (c[1] - y[5]) / tau])

    h = dt / fine
    out = []
    for c in commands:
        for _ in range(fine):
            k1 = f(y, c)
            k2 = f(y + 0.5 * h * k1, c)
            k3 = f(y + 0.5 * h * k2, c)
            k4 = f(y + h * k3, c)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y.copy())
    return np.array(out)


def test_lagged_integration_matches_the_augmented_ode_and_pymunk():
    tau, dt = 0.007, 0.001
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.2, 0.2, (60, 2))  # +-300 N m steps: the arm reaches ~1 rad/s
    errors, oracle = {}, None
    for substeps in (1, 4):
        env = make(actuators={"lag": tau}, disturbance=None, substeps=substeps)
        env.reset(seed=0)
        states, torques = [joints(env)], []
        for a in actions:
            obs, *_ = env.step(a)
            states.append(joints(env))
            torques.append(unpack(obs)["torque"].copy())
        if oracle is None:
            oracle = augmented_rk4(env.true_arm, states[0], actions * 1500.0, tau, dt)
        errors[substeps] = np.abs(np.array(states[1:]) - oracle[:, :4]).max()
        assert np.abs(np.array(torques) - oracle[:, 4:]).max() < 1e-9  # the applied torque: exact
        # the AnalyticBackend, given the applied torques at the periods' ends, is the env's integrator
        backend = AnalyticBackend(substeps=substeps, lag=tau)
        backend.reset(env.true_arm, states[0])
        for k, u in enumerate(torques):
            assert backend.advance(tuple(u), k * dt, dt, NoDisturbance(), t_end=(k + 1) * dt) == states[k + 1], k
    # RK4 with the lag's torque at each stage's time converges at fourth order to the augmented ODE
    assert errors[1] < 2e-7 and errors[4] < 1e-9 and errors[1] / errors[4] > 150
    # pymunk (second order, its own lag per kick) follows the same arm
    p = make(actuators={"lag": tau}, disturbance=None, backend="pymunk")
    p.reset(seed=0)
    for a in actions:
        p.step(a)
    assert np.abs(np.array(joints(p)) - oracle[-1, :4]).max() < 1e-4
    assert joints(p) == p.backend.state
    # and without the lag the arm moves measurably otherwise
    plain = make(disturbance=None)
    plain.reset(seed=0)
    for a in actions:
        plain.step(a)
    assert np.abs(np.array(joints(plain)) - oracle[-1, :4]).max() > 1e-3


def test_rate_limit_bounds_the_change_per_period_after_the_clip():
    rate = 1e5  # N m/s: 100 N m per 1 ms period
    env = make(actuators={"rate_limit": rate}, true_arm=NO_GRAVITY, horizon=0.2)
    env.reset(seed=0)
    obs, *_ = env.step(np.array([2.0, -2.0]))  # clipped to +-1500 first, then limited
    assert unpack(obs)["torque"].tolist() == [100.0, -100.0]
    rng = np.random.default_rng(1)
    prev = unpack(obs)["torque"].copy()
    limited = 0
    for _ in range(150):
        a = rng.uniform(-0.2, 0.2, 2)
        obs, _, terminated, _, _ = env.step(a)
        u = unpack(obs)["torque"]
        expected = prev + np.clip(np.clip(a, -1, 1) * 1500.0 - prev, -rate * env.dt, rate * env.dt)
        assert np.array_equal(u, expected)
        assert np.all(np.abs(u - prev) <= rate * env.dt * (1 + 1e-15))
        limited += int(np.any(np.abs(u - prev) >= rate * env.dt * (1 - 1e-12)))
        prev = u.copy()
        assert not terminated
    assert limited > 10  # the limit did act


def test_rate_limit_then_lag_in_that_order():
    env = make(actuators={"rate_limit": 1e5, "lag": 0.004}, true_arm=NO_GRAVITY, horizon=0.05)
    env.reset(seed=0)
    decay = math.exp(-env.dt / 0.004)
    command, applied = 0.0, 0.0
    for n in range(20):
        obs, *_ = env.step(np.array([1.0, 1.0]))
        command = min(command + 100.0, 1500.0)
        applied = command + (applied - command) * decay
        assert unpack(obs)["torque"][0] == pytest.approx(applied, rel=1e-13)


# ------------------------------------------------------------------------------------------ sensors
def test_noise_statistics_per_channel_and_channels_independent():
    sc = Scenario.from_yaml("measurement_noise", horizon=0.02)
    vec = TaskSpaceTwoLinkVectorEnv(1000, scenario=sc)
    obs, info = vec.reset(seed=0)
    noise = []
    for _ in range(20):
        noise.append(np.concatenate([obs[:, OBS_SLICES[c]] - info[c] for c in CHANNELS], 1))
        obs, _, _, _, info = vec.step(np.zeros((1000, 2)))
    noise = np.concatenate(noise)  # (20000, 8)
    std = np.array([sc.sensors.q] * 2 + [sc.sensors.dq] * 2 + [sc.sensors.x] * 2 + [sc.sensors.dx] * 2)
    z = noise / std
    n = len(z)
    assert np.all(np.abs(z.mean(0)) < 4.0 / math.sqrt(n))
    assert np.all(np.abs(z.std(0) - 1.0) < 0.03)
    corr = np.corrcoef(z.T)
    assert np.all(np.abs(corr - np.eye(8)) < 0.04)


def test_joint_noise_is_really_there_fk_of_the_observed_q_is_not_x():
    env = make(scenario="measurement_noise")
    obs, info = env.reset(seed=0)
    gaps = []
    for _ in range(200):
        o = unpack(obs)
        x, y, *_ = task_state(env.true_arm.constants(), *o["q"], *o["dq"])
        gaps.append(math.hypot(x - info["x"][0], y - info["x"][1]))
        assert not np.array_equal(o["q"], info["q"]) and not np.array_equal(o["dq"], info["dq"])
        obs, _, _, _, info = env.step(np.zeros(2))
    assert np.median(gaps) > 3e-5  # 1e-4 rad on each joint of a 1.8 m arm: ~0.1 mm


def test_from_joints_measures_fk_and_jacobian_of_the_measured_joints():
    env = make(sensors={"q": 1e-4, "dq": 1e-2, "task_space": "from_joints"})
    obs, info = env.reset(seed=1)
    for _ in range(50):
        o = unpack(obs)
        x, y, vx, vy, _ = task_state(env.true_arm.constants(), *o["q"], *o["dq"])
        assert (x, y, vx, vy) == tuple(o["x"]) + tuple(o["dx"])
        assert np.array_equal(o["e"], o["x"] - o["x_ref"]) and np.array_equal(o["de"], o["dx"] - o["dx_ref"])
        obs, _, _, _, info = env.step(np.zeros(2))


def test_info_is_noise_free_and_the_dynamics_ignore_the_noise():
    actions = np.random.default_rng(2).uniform(-0.1, 0.1, (100, 2))
    runs = []
    for kw in ({}, {"scenario": "measurement_noise", "sensors": {"delay": 2}}):
        env = make(**kw)
        _, info = env.reset(seed=4)
        infos = [info]
        for a in actions:
            infos.append(env.step(a)[4])
        runs.append(infos)
    for a, b in zip(*runs):
        for key in ("q", "dq", "x", "dx", "x_ref", "torque", "disturbance"):
            assert np.array_equal(a[key], b[key]), key


@pytest.mark.parametrize("k", [1, 3])
def test_delay_of_exactly_k_steps(k):
    actions = np.random.default_rng(3).uniform(-0.1, 0.1, (40, 2))
    # without noise: the observation at n shows the true measurement of n - k (the first one repeated)
    env = make(sensors={"delay": k})
    obs, info = env.reset(seed=0)
    trues, observed = [measured_and_true(obs, info)[1]], [obs]
    for a in actions:
        obs, _, _, _, info = env.step(a)
        trues.append(measured_and_true(obs, info)[1])
        observed.append(obs)
    for n, obs in enumerate(observed):
        got = measured_and_true(obs, {c: np.zeros(2) for c in CHANNELS})[0]
        assert np.array_equal(got, trues[max(n - k, 0)]), n
        o = unpack(obs)
        assert np.array_equal(o["e"], o["x"] - o["x_ref"])  # the stale X against the current X_d
        assert o["t"][0] == pytest.approx(n * env.dt)
    # with noise: the delayed observation is the undelayed env's observation of n - k, noise included
    noisy = [make(scenario="measurement_noise", sensors={"delay": d}) for d in (0, k)]
    outs = [[e.reset(seed=7)[0]] for e in noisy]
    for a in actions:
        for e, out in zip(noisy, outs):
            out.append(e.step(a)[0])
    for n in range(len(actions) + 1):
        assert np.array_equal(outs[1][n][:8], outs[0][max(n - k, 0)][:8])


# ------------------------------------------------------------------------------------- vector env
ALL_ON = {"scenario": "training", "horizon": 0.08,
          "sensors": {"delay": 2}, "actuators": {"lag": 0.007, "rate_limit": 2e5}}


@pytest.mark.parametrize("kwargs", [ALL_ON, {**ALL_ON, "scenario": "randomized",
                                              "sensors": {"q": 1e-4, "dq": 1e-2, "task_space": "from_joints",
                                                          "delay": 1}},
                                    {**ALL_ON, "scenario": "filtered_velocity"}],
                         ids=["training-camera", "from-joints", "filtered-velocity-delayed"])
def test_vector_env_equals_single_envs_with_everything_on(kwargs):
    n = 5
    vec = TaskSpaceTwoLinkVectorEnv(n, **kwargs)
    singles = [make(**kwargs) for _ in range(n)]
    obs_v, info_v = vec.reset(seed=11)
    firsts = [e.reset(seed=11 + i) for i, e in enumerate(singles)]
    for i, (o, info) in enumerate(firsts):
        assert np.array_equal(obs_v[i], o) and np.array_equal(info_v["q"][i], info["q"])
    rng = np.random.default_rng(5)
    done = [False] * n
    resets = 0
    for _ in range(250):  # three episodes each: NEXT_STEP autoresets
        a = rng.uniform(-0.05, 0.05, (n, 2))
        obs_v, rew_v, term_v, trunc_v, info_v = vec.step(a)
        for i, e in enumerate(singles):
            if done[i]:
                o, info = e.reset()
                r, term, trunc = 0.0, False, False
                resets += 1
            else:
                o, r, term, trunc, info = e.step(a[i])
            assert np.array_equal(obs_v[i], o)
            assert rew_v[i] == pytest.approx(r, abs=1e-12) and term_v[i] == term and trunc_v[i] == trunc
            for key in ("q", "dq", "x", "dx", "x_ref", "torque", "disturbance"):
                assert np.array_equal(info_v[key][i], info[key]), key
            done[i] = term or trunc
    assert resets >= 2 * n


def test_camera_noise_is_one_normal_draw_of_four_per_observation():
    """sensors {x, dx}: one np_random.normal(size=4) per observation for (x, y, x', y'), joints exact."""
    env = make(sensors={"x": 1e-4, "dx": 1e-3})
    assert env.rules.noise_width == 4
    rng, _ = seeding.np_random(3)
    for _ in range(1):
        obs, info = env.reset(seed=3)
        d = rng.normal(size=4)
        o = unpack(obs)
        assert o["x"].tolist() == [info["x"][0] + 1e-4 * d[0], info["x"][1] + 1e-4 * d[1]]
        assert o["dx"].tolist() == [info["dx"][0] + 1e-3 * d[2], info["dx"][1] + 1e-3 * d[3]]
        assert np.array_equal(o["q"], info["q"])  # joints exact, as before


def test_pymunk_backend_lag_is_chosen_once_too():
    assert PymunkBackend(lag=0.005).lag == 0.005 and PymunkBackend().lag == 0.0
    with pytest.raises(ValueError, match="lag"):
        AnalyticBackend(lag=-1.0)


# ------------------------------------------------------------------------------------------ config
@pytest.mark.parametrize("data, key", [
    ({"sensors": {"q": -1e-4}}, "sensors.q"),
    ({"sensors": {"dq": "0.01"}}, "sensors.dq"),
    ({"sensors": {"task_space": "lidar"}}, "sensors.task_space"),
    ({"sensors": {"delay": 1.5}}, "sensors.delay"),
    ({"sensors": {"delay": -1}}, "sensors.delay"),
    ({"sensors": {"gyro": 1}}, "gyro"),
    ({"sensors": {"task_space": "from_joints", "x": 1e-4}}, "sensors.task_space"),
    ({"sensors": {"encoder_counts": -1}}, "sensors.encoder_counts"),
    ({"sensors": {"encoder_counts": 2}}, "sensors.encoder_counts must be 0 (exact) or from 64"),
    ({"sensors": {"velocity_cutoff": -1.0}}, "sensors.velocity_cutoff"),
    ({"sensors": {"velocity_cutoff": 600.0}}, "sensors.velocity_cutoff must be at most the Nyquist frequency of the "
                                              "control period, 500 Hz"),
    ({"sensors": {"velocity_cutoff": 100.0, "dq": 0.01}}, "sensors.dq must be 0 with sensors.velocity_cutoff = 100 Hz"),
    ({"sensors": {"velocity_cutoff": 100.0, "dx": 0.01}}, "sensors.dx must be 0 with sensors.velocity_cutoff"),
    ({"actuators": {"torque_resolution": -0.1}}, "actuators.torque_resolution"),
    ({"actuators": {"torque_resolution": 2000.0}}, "actuators.torque_resolution must be at most"),
    ({"actuators": {"torque_resolution": 1e-306}}, "actuators.torque_resolution must be at least"),
    ({"actuators": {"coulomb": [1.0, -1.0]}}, "actuators.coulomb"),
    ({"payload": {"mass": -1.0}}, "payload.mass"),
    ({"actuators": {"lag": -0.001}}, "actuators.lag"),
    ({"actuators": {"rate_limit": [1e5, 0]}}, "actuators.rate_limit"),
    ({"actuators": {"rate_limit": True}}, "actuators.rate_limit"),
    ({"actuators": {"deadband": 1}}, "deadband"),
    ({"reference": {"type": "random", "choices": []}}, "reference.choices"),
    ({"reference": {"type": "random", "choices": [{"type": "circle", "radius": [0.3, 0.1]}]}},
     "reference.choices.0.radius"),
    ({"reference": {"type": "random", "choices": [{"type": "circle", "direction": [2]}]}},
     "reference.choices.0.direction"),
    ({"reference": {"type": "random", "choices": [{"type": "spiral"}]}}, "reference.choices.0.type"),
    ({"reference": {"type": "random", "choices": [{"type": "circle", "center": [[1.0, 1.6], 0.8]}]}},
     "not reachable"),
    ({"disturbance": {"omega": [3.0, 1.0]}}, "disturbance.omega"),
    ({"disturbance": {"amplitude": [[1.0, 2.0, 3.0], 4.0]}}, "disturbance.amplitude"),
])
def test_bad_sensor_actuator_and_random_keys_name_the_key_and_the_file(tmp_path, data, key):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError) as err:
        Scenario.from_yaml(path)
    assert key in str(err.value) and str(path) in str(err.value)


def test_observation_space_holds_every_channel_under_noise_and_random_references():
    for name, sensors in (("training", {"q": 1e-3, "dq": 1.0}), ("measurement_noise", {"q": 1e-3, "dq": 1.0}),
                          ("filtered_velocity", {"q": 1e-3, "x": 1e-3})):
        env = make(scenario=name, sensors=sensors, horizon=0.05)
        for seed in range(10):
            obs, _ = env.reset(seed=seed)
            assert env.observation_space.contains(obs)
            for _ in range(50):
                obs, *_ = env.step(np.zeros(2))
                assert env.observation_space.contains(obs)


def test_null_sensors_and_actuators_mean_exact_and_ideal():
    sc = Scenario.from_dict({"sensors": None, "actuators": None})
    assert not sc.sensors.active and not sc.actuators.active
    assert Scenario.from_yaml("actuator_lag").replace(actuators=None).actuators == Scenario().actuators


def test_sinusoid_ranges_are_drawn_after_the_phases_and_the_cores_rows_equal_the_process():
    """The draw order (two phases, omega, then the amplitude of x; y is fixed), and each env's row of
    the core (:meth:`Core.set_episode`, read by the compiled ``force_at``) gives the process's force."""
    from fsmc_gym.sim.disturbances import make_disturbance
    spec = {"type": "sinusoid", "amplitude": [[1.0, 8.0], 4.0], "omega": [0.5, 3.0], "random_phase": True}
    process = make_disturbance(spec)
    sc = Scenario.from_dict({"horizon": 0.5, "disturbance": spec})
    core = Core(EpisodeRules(sc), 6)
    t = np.linspace(0.0, 3.0, 6)
    for i in range(6):
        core.set_episode(i, sc.true_arm, core.rules.reference, np.random.default_rng(i))
        process.reset(np.random.default_rng(i))
        check = np.random.default_rng(i)
        phase = tuple(check.uniform(0, 2 * np.pi, 2))
        assert (process.phase, process.omega, process.amplitude) == (
            phase, float(check.uniform(0.5, 3.0)), (float(check.uniform(1.0, 8.0)), 4.0))
        fx, fy = force_at(params_of(core.params[i]), core.omega[i], core.phase[i], t[i])
        assert (fx, fy) == process(float(t[i]))
        assert (fx, fy) == pytest.approx((process.amplitude[0] * math.sin(process.omega * t[i] + phase[0]),
                                          4.0 * math.sin(process.omega * t[i] + phase[1])), rel=1e-15, abs=1e-15)
