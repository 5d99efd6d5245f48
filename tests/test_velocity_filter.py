"""Velocities by a filtered difference (issue 24 item 1, ``sensors.velocity_cutoff``) against closed
forms of the first-order filter: the noise that a white position noise becomes and the lag at low
frequency; the filter's start and its memory across autoresets are in test_sensors_actuators' vector-env
test, the keys' checks in its table of bad keys."""

import math

import gymnasium as gym
import numpy as np
import pytest

import fsmc_gym  # noqa: F401
from fsmc_gym.agents import make as make_agent
from fsmc_gym.sim.observation import unpack

CUTOFF, T = 100.0, 0.001
ALPHA = 1.0 - math.exp(-2.0 * math.pi * CUTOFF * T)


def episode(steps: int, **kwargs):
    """``(measured, true)`` ``(steps + 1, 4)`` arrays of ``(q1', q2', x', y')`` under the paper's fsmc."""
    env = gym.make("TaskSpaceTwoLink-v0", **kwargs)
    agent = make_agent("fsmc", env=env)
    obs, info = env.reset(seed=0)
    measured, true = [], []
    for k in range(steps + 1):
        o = unpack(obs)
        measured.append(np.concatenate([o["dq"], o["dx"]]))
        true.append(np.concatenate([info["dq"], info["dx"]]))
        if k < steps:
            obs, _, term, trunc, info = env.step(agent.predict(obs, deterministic=True)[0])
            assert not (term or trunc)
    return np.array(measured), np.array(true)


def test_white_position_noise_becomes_the_filters_closed_form_velocity_noise():
    """A camera's white point noise ``sigma`` differenced over ``T`` and low-passed: the impulse response
    of ``alpha (1 - z^-1) / (1 - (1 - alpha) z^-1)`` has the squared sum ``2 alpha^2 / (2 - alpha)``, so
    the estimate's noise is ``sigma alpha sqrt(2 / (2 - alpha)) / T``: 5.3 cm/s for 0.1 mm at 1 kHz and
    100 Hz, against the raw difference's 14 cm/s."""
    sigma = 1e-4
    measured, true = episode(8000, sensors={"x": sigma, "velocity_cutoff": CUTOFF})
    error = (measured - true)[1000:, 2:]
    expected = sigma * ALPHA * math.sqrt(2.0 / (2.0 - ALPHA)) / T
    assert expected == pytest.approx(0.0533, abs=5e-4)
    assert np.std(error, axis=0) == pytest.approx([expected, expected], rel=0.06)
    assert np.abs(np.mean(error, axis=0)).max() < 0.1 * expected  # no bias: the lag's share is small here


def test_exact_positions_give_the_true_velocity_late_by_the_filters_group_delay():
    """Without noise the estimate is the true velocity seen ``(1 - alpha) T / alpha + T / 2`` late (the
    filter's group delay at low frequency plus the backward difference's half period; 1.64 ms here,
    about ``1 / (2 pi f_c)``): of the truth shifted by 0 to 3 ms in quarter periods, that shift fits
    best, and it leaves under a fifth of the unshifted error. The episode's first estimate is the true
    velocity (the filter starts settled)."""
    measured, true = episode(3000, sensors={"task_space": "from_joints", "velocity_cutoff": CUTOFF})
    assert np.array_equal(measured[0], true[0])
    lag = (1.0 - ALPHA) * T / ALPHA + T / 2
    assert lag == pytest.approx(1.64e-3, abs=1e-5)
    times = np.arange(len(true)) * T

    def error_against(shift: float) -> float:
        late = np.column_stack([np.interp(times - shift, times, true[:, j]) for j in range(4)])
        return float(np.sqrt(np.mean(np.square(measured - late)[1000:])))

    shifts = lag + T * np.arange(-6, 6) / 4  # 0.14 ... 2.9 ms
    errors = [error_against(s) for s in shifts]
    assert int(np.argmin(errors)) == 6, dict(zip(shifts.round(5).tolist(), errors))
    assert error_against(lag) < 0.2 * error_against(0.0)
