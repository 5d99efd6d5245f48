"""The hardware effects of a scenario (``actuators``: friction, the DAC's resolution; ``sensors``: the
encoders' counts) against closed forms and an energy balance, on both backends and the vector env."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsmc_gym.env import TaskSpaceTwoLinkEnv
from fsmc_gym.functional import friction, quantize
from fsmc_gym.model import total_energy
from fsmc_gym.vector_env import TaskSpaceTwoLinkVectorEnv

FRICTION = {"coulomb": [4.0, 2.0], "viscous": [3.0, 1.5], "friction_speed": 0.05}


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


def test_encoders_measure_whole_counts_within_half_a_count():
    counts = 2048
    env = TaskSpaceTwoLinkEnv(horizon=0.2, sensors={"encoder_counts": counts})
    count = 2 * math.pi / counts
    for obs, info in _run(env, np.full((100, 2), 0.05)):
        q_m, q = obs[0:2], info["q"]
        assert np.allclose(q_m / count, np.round(q_m / count), atol=1e-6)
        assert np.all(np.abs(q_m - q) <= count / 2 + 1e-12)
        assert np.array_equal(obs[2:4], info["dq"])  # velocities are not quantized


@pytest.mark.parametrize("backend", ["analytic", "pymunk"])
def test_friction_dissipates_exactly_the_power_it_takes(backend):
    """No gravity, no disturbance, no torque: the arm coasts, and its energy falls by the work of the
    friction torques, sum_i tau_f,i q_i' dt (trapezoid on the 1 ms grid), an independent oracle."""
    arm = {"L1": 1.0, "L2": 0.8, "m1": 10.0, "m2": 8.0, "g": 0.0, "I1": 0.002, "I2": 0.0016}
    env = TaskSpaceTwoLinkEnv(backend=backend, horizon=0.3, true_arm=arm, nominal_arm=arm, disturbance=None,
                              actuators=FRICTION, termination={"max_error": 10.0})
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


def test_friction_on_pymunk_follows_the_analytic_backend():
    actions = np.tile([0.02, -0.01], (200, 1))
    runs = [_run(TaskSpaceTwoLinkEnv(backend=b, horizon=0.2, actuators=FRICTION), actions) for b in ("analytic", "pymunk")]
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
