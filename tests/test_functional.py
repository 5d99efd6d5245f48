"""The functional core's compiled rules (:mod:`fsmc_gym.sim.functional`) against their definitions.

Oracles: the actuators' closed forms (clip and scale with the flag only beyond one, the rate limit,
the lag's exponential, each without the other); the state bound (``<=`` at the bound itself, NaN
outside); the sensors with given draws (each draw with its sign, limited to ``NOISE_CLIP``, the
task space from the measured joints); the observation and info layout of one state written out by
hand; the outcome's termination order, reward terms and truncation; the compiled batch loop's rows
against the one-env transition on a core of one, row by row, bitwise; and the compiled step against
the same source run as Python (``NUMBA_DISABLE_JIT=1`` in a child process), bitwise.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from fsmc_gym.sim.episode import EpisodeRules
from fsmc_gym.sim.functional import (NOISE_CLIP, OUTCOME, ROW_SIZE, STATE, TERMINATION_REASONS, Core, JointState,
                                 actuate, in_bounds, measure, observe, outcome, params_of, state_of, transition)
from fsmc_gym.sim.model import ArmParams, forward_kinematics, jacobian, task_state
from fsmc_gym.sim.observation import OBS_SIZE, unpack
from fsmc_gym.sim.scenario import Scenario


def rules(**keys) -> EpisodeRules:
    return EpisodeRules(Scenario.from_dict({"horizon": 0.5, **keys}))


def state(command=(0.0, 0.0), torque=(0.0, 0.0)) -> np.record:
    s = np.zeros(1, STATE).view(np.recarray)[0]  # read by attribute, compiled or as Python
    s["command"], s["torque"] = command, torque
    return s


# ---------------------------------------------------------------------------------- actuators
def test_actuate_clips_and_scales_and_flags_only_actions_beyond_one():
    cfg = rules(torque_limit=(100.0, 200.0)).config()
    s = state()
    for (a1, a2), expected in (((1.0, -1.0), (100.0, -200.0, False)),  # the bound itself is not clipped
                               ((0.25, -0.5), (25.0, -100.0, False)),
                               ((1.5, 0.0), (100.0, 0.0, True)), ((0.0, 1.5), (0.0, 200.0, True)),
                               ((0.0, -1.5), (0.0, -200.0, True)), ((-3.0, 0.2), (-100.0, 40.0, True)),
                               ((0.5, 1.0 + 1e-12), (50.0, 200.0, True))):
        u1, u2, c1, c2, clipped = actuate(cfg, s, a1, a2)
        assert (u1, u2, clipped) == expected and (c1, c2) == (u1, u2), (a1, a2)


UMAX = 512.0  # a power of two: an action u / UMAX scales back to u exactly


def test_actuate_rate_limit_then_lag_closed_form():
    dt, lag = 0.001, 0.01
    r = rules(torque_limit=(UMAX, UMAX), actuators={"lag": lag, "rate_limit": (1000.0, 2000.0)})
    cfg = r.config()
    assert tuple(cfg["rate_step"]) == pytest.approx((1.0, 2.0), rel=1e-15) and cfg["rate_limited"]
    decay = math.exp(-dt / lag)
    assert cfg["lag_decay"] == decay
    u1, u2, c1, c2, _ = actuate(cfg, state((10.0, -10.0), (4.0, -6.0)), 500.0 / UMAX, -500.0 / UMAX)
    assert (c1, c2) == pytest.approx((11.0, -12.0), rel=1e-15)  # each command moves by at most r dt
    assert (u1, u2) == pytest.approx((11.0 + (4.0 - 11.0) * decay, -12.0 + (-6.0 + 12.0) * decay), rel=1e-14)
    _, _, c1, c2, _ = actuate(cfg, state((10.0, -10.0)), 10.5 / UMAX, -11.5 / UMAX)  # within the rate: the command
    assert (c1, c2) == (10.5, -11.5)
    _, _, c1, c2, _ = actuate(cfg, state((10.0, -10.0)), -500.0 / UMAX, 500.0 / UMAX)
    assert (c1, c2) == (9.0, -8.0)


def test_actuate_without_lag_applies_the_rate_limited_command_and_without_rate_the_lagged_one():
    r = rules(torque_limit=(UMAX, UMAX), actuators={"rate_limit": (1000.0, 1000.0)})
    assert r.lag_decay is None and r.config()["lag"] == 0.0
    assert actuate(r.config(), state(torque=(7.0, 7.0)), 5.0 / UMAX, -5.0 / UMAX) == (1.0, -1.0, 1.0, -1.0, False)
    r = rules(torque_limit=(UMAX, UMAX), actuators={"lag": 0.002})
    assert r.rate_step is None and not r.config()["rate_limited"]
    d = math.exp(-0.5)
    u1, u2, c1, c2, _ = actuate(r.config(), state(torque=(2.0, -4.0)), 100.0 / UMAX, -100.0 / UMAX)
    assert (c1, c2) == (100.0, -100.0)
    assert (u1, u2) == pytest.approx((100.0 + (2.0 - 100.0) * d, -100.0 + (-4.0 + 100.0) * d), rel=1e-14)


# ---------------------------------------------------------------------------------- state bound
def test_state_bound_includes_the_bound_itself():
    r = rules()
    cfg = r.config()
    w, a = r.max_joint_speed, r.max_joint_angle
    assert (cfg["max_joint_speed"], cfg["max_joint_angle"]) == (w, a)
    assert in_bounds(cfg, JointState(a, -a, w, -w))
    for x in ((0.0, 0.0, w * (1 + 1e-12), 0.0), (0.0, 0.0, 0.0, -w * (1 + 1e-12)),
              (a * (1 + 1e-12), 0.0, 0.0, 0.0), (0.0, -a * (1 + 1e-12), 0.0, 0.0),
              (math.nan, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, math.nan)):
        assert not in_bounds(cfg, JointState(*x)), x


# ---------------------------------------------------------------------------------- sensors
def test_measure_adds_each_draw_with_its_sign_and_clips_at_noise_clip():
    sq, sdq, sx, sdx = 0.01, 0.1, 0.001, 0.02
    r = rules(sensors={"q": sq, "dq": sdq, "x": sx, "dx": sdx})
    assert r.noise_width == 8
    arm = Scenario().true_arm
    x, task = JointState(0.3, 1.2, -0.4, 0.5), (1.1, 0.7, -0.2, 0.3)
    draws = np.array([0.5, -1.5, 2.0, -3.0, 0.25, -0.75, 1.25, -9.0])
    m = measure(r.config(), arm.constants(), x, task, draws, np.zeros((1, 8)), 0, True)
    expected = (0.3 + sq * 0.5, 1.2 - sq * 1.5, -0.4 + sdq * 2.0, 0.5 - sdq * 3.0,
                1.1 + sx * 0.25, 0.7 - sx * 0.75, -0.2 + sdx * 1.25, 0.3 - sdx * NOISE_CLIP)
    assert m == pytest.approx(expected, rel=1e-15, abs=1e-15)
    r = rules(sensors={"q": sq, "dq": sdq, "task_space": "from_joints"})
    assert r.noise_width == 4
    m = measure(r.config(), arm.constants(), x, task, np.array([1.0, -1.0, 1.0, -1.0]), np.zeros((1, 8)), 0, True)
    q, dq = np.array([0.3 + sq, 1.2 - sq]), np.array([-0.4 + sdq, 0.5 - sdq])
    assert m[:4] == pytest.approx((*q, *dq), rel=1e-15)
    assert m[4:6] == pytest.approx(tuple(forward_kinematics(arm, q)), rel=1e-12)  # X = FK(q_m) of the true arm
    assert m[6:8] == pytest.approx(tuple(jacobian(arm, q) @ dq), rel=1e-12)  # X' = J(q_m) q_m'
    exact = measure(rules().config(), arm.constants(), x, task, np.zeros(0), np.zeros((1, 8)), 0, True)
    assert exact == (*x, *task)


# ---------------------------------------------------------------------------------- observation
def test_observe_writes_the_observation_and_the_true_info_in_their_layout():
    core = Core(rules(), 1)
    sc = core.rules.scenario
    arm, reference = sc.true_arm, core.rules.reference
    core.set_episode(0, arm, reference, np.random.default_rng(0))
    s = core.state[0]
    s["q"], s["dq"], s["t"], s["torque"], s["force"] = (0.3, 1.2), (-0.4, 0.5), 0.25, (7.0, 8.0), (1.5, -2.5)
    row = np.full(ROW_SIZE, np.nan)
    sin_q2, ex, ey = observe(core.config, params_of(core.params[0]), state_of(s), np.zeros(0), core.lines[0], row)
    px, py, vx, vy, _ = task_state(arm.constants(), 0.3, 1.2, -0.4, 0.5)
    ref = reference.at(0.25)
    o = unpack(row[:OBS_SIZE])
    np.testing.assert_array_equal(o["q"], [0.3, 1.2])
    np.testing.assert_array_equal(o["dq"], [-0.4, 0.5])
    np.testing.assert_array_equal(o["x"], [px, py])
    np.testing.assert_array_equal(o["dx"], [vx, vy])
    np.testing.assert_array_equal(o["e"], [px - ref[0], py - ref[1]])
    np.testing.assert_array_equal(o["de"], [vx - ref[2], vy - ref[3]])
    np.testing.assert_array_equal(o["x_ref"], ref[0:2])
    np.testing.assert_array_equal(o["dx_ref"], ref[2:4])
    np.testing.assert_array_equal(o["ddx_ref"], ref[4:6])
    np.testing.assert_array_equal(o["torque"], [7.0, 8.0])
    assert o["t"][0] == 0.25
    info = row[OBS_SIZE:]  # q, dq, x, dx, x_ref, dx_ref, ddx_ref, torque, disturbance
    np.testing.assert_array_equal(info, [0.3, 1.2, -0.4, 0.5, px, py, vx, vy, *ref, 7.0, 8.0, 1.5, -2.5])
    assert (sin_q2, ex, ey) == (math.sin(1.2), px - ref[0], py - ref[1])


# ---------------------------------------------------------------------------------- outcome
def test_outcome_termination_order_reward_terms_and_truncation():
    r = rules(reward={"tracking_weight": 2.0, "chattering_weight": 0.5, "error_scale": 0.004,
                      "torque_rate_scale": 8.0, "termination_penalty": 10.0},
              termination={"min_abs_sin_q2": 0.05, "max_error": 0.1})
    cfg = r.config()
    ok = dict(bounded=True, finite=True, sin_q2=0.5, error_norm=0.002, torque_change_norm=4.0, steps=3)

    def run(**changes):
        args = {**ok, **changes}
        return outcome(cfg, args["bounded"], args["finite"], args["sin_q2"], args["error_norm"],
                       args["torque_change_norm"], args["steps"])

    code, tracking, chattering, reward, truncated = run()
    assert code == 0 and not truncated
    assert tracking == pytest.approx(math.exp(-0.5), rel=1e-15)
    assert chattering == pytest.approx(math.tanh(0.5), rel=1e-15)
    assert reward == pytest.approx(2.0 * math.exp(-0.5) - 0.5 * math.tanh(0.5), rel=1e-15)
    # each check, and each one taking precedence over all those after it
    worst = dict(sin_q2=0.01, error_norm=0.2)
    for changes, reason in ((dict(bounded=False, finite=False, **worst), "state_not_finite"),
                            (dict(bounded=False, **worst), "state_bound"),
                            (dict(worst), "near_singularity"), (dict(sin_q2=-0.049), "near_singularity"),
                            (dict(error_norm=0.2), "left_workspace")):
        code, tracking, chattering, penalized, truncated = run(steps=r.max_episode_steps, **changes)
        assert TERMINATION_REASONS[code] == reason and not truncated, changes  # terminated: not truncated
        assert penalized == pytest.approx(2.0 * tracking - 0.5 * chattering - 10.0, rel=1e-15)
    assert run(sin_q2=0.05)[0] == 0 and run(error_norm=0.1)[0] == 0  # the thresholds themselves pass
    assert not run(steps=r.max_episode_steps - 1)[4] and run(steps=r.max_episode_steps)[4]
    cfg["time_limit"] = 5  # a TimeLimit's step count truncates a terminated step too
    assert run(steps=5)[4] and not run(steps=4)[4] and run(steps=5, error_norm=0.2)[4]


# ---------------------------------------------------------------------------------- the batch
BUSY = {"horizon": 0.03, "sensors": {"q": 1e-3, "dq": 1e-2, "x": 1e-3, "dx": 1e-2, "delay": 2},
        "actuators": {"lag": 0.004, "rate_limit": 2e5}, "disturbance": {"type": "sinusoid", "random_phase": True}}


def test_the_batch_loops_rows_are_the_one_env_transition_of_each_row_bitwise():
    """:meth:`Core.step` (:func:`transition_all`, parallel) on three envs with different arms, draws
    and actions, one of them inactive, against :func:`transition` on a core of one per row."""
    r = EpisodeRules(Scenario.from_dict(BUSY))
    n = 3
    arms = [r.scenario.true_arm, r.scenario.true_arm.replace(m2=9.0), ArmParams(1.05, 0.75, 11.0, 7.0, 9.8)]
    batch, ones = Core(r, n), [Core(r, 1) for _ in range(n)]
    rng = np.random.default_rng(7)
    for i, arm in enumerate(arms):
        q = r.initial_state(arm)[:2]
        draws = rng.normal(size=r.noise_width)
        batch.set_episode(i, arm, r.reference, np.random.default_rng(i))
        ones[i].set_episode(0, arm, r.reference, np.random.default_rng(i))
        batch.start(i, q, draws, np.empty(ROW_SIZE))
        ones[i].start(0, q, draws, np.empty(ROW_SIZE))
    for k in range(20):
        actions = rng.uniform(-1.2, 1.2, (n, 2))
        draws = rng.normal(size=(n, r.noise_width))
        active = np.array([True, k % 3 != 1, True])
        rows, out = batch.step(actions, active, draws)
        for i, one in enumerate(ones):
            if not active[i]:
                continue
            row = np.empty(ROW_SIZE)
            got = transition(one.config_array, one.params, one.omega, one.phase, one.state, 0, actions[i, 0],
                             actions[i, 1], draws[i], one.lines[0], row)
            assert np.array_equal(rows[i], row), (k, i)
            expected = np.zeros(1, OUTCOME)[0]
            expected["reward"], expected["tracking"], expected["chattering"], expected["code"], \
                expected["truncated"], expected["clipped"] = got
            assert out[i].tobytes() == expected.tobytes(), (k, i)
            assert batch.state[i].tobytes() == one.state[0].tobytes() and np.array_equal(batch.lines[i], one.lines[0])
    assert len({batch.state[i]["steps"] for i in range(n)}) == 2  # the inactive row stayed behind


# ---------------------------------------------------------------------------------- compiled vs Python
EPISODE = """
import json, sys
import numpy as np
from fsmc_gym.envs.two_link_env import TaskSpaceTwoLinkEnv
env = TaskSpaceTwoLinkEnv(json.loads(sys.argv[1]))
obs, _ = env.reset(seed=3)
rng = np.random.default_rng(4)
out = [obs.tobytes().hex()]
for _ in range(int(sys.argv[2])):
    obs, reward, terminated, truncated, info = env.step(rng.uniform(-1.1, 1.1, 2))
    out.append(obs.tobytes().hex() + np.float64(reward).tobytes().hex())
    if terminated or truncated:
        break
print(json.dumps(out))
"""


def _episode(steps: int, disable_jit: bool) -> list:
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1" if disable_jit else "0"}
    done = subprocess.run([sys.executable, "-c", EPISODE, json.dumps(BUSY), str(steps)], env=env,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout)


@pytest.mark.slow
def test_the_compiled_step_equals_the_same_source_run_as_python_bitwise():
    """A short noisy, delayed, lagged and rate-limited episode: the observations and rewards of the
    compiled kernels equal those of the same functions run by the interpreter, to the last bit."""
    python, compiled = _episode(25, disable_jit=True), _episode(25, disable_jit=False)
    assert len(python) == 26
    for k, (a, b) in enumerate(zip(python, compiled)):
        assert a == b, (k, np.frombuffer(bytes.fromhex(a[:2 * 8 * OBS_SIZE])) - np.frombuffer(bytes.fromhex(b[:2 * 8 * OBS_SIZE])))
