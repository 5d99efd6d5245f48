"""The episode's measurement noise against its definition (issue 12): Gaussian, of the scenario's
standard deviation, independent per channel, zero mean, on the observation only (``info`` is true)."""

import gymnasium as gym
import numpy as np

import fsmc_gym  # noqa: F401  (registers the env)
from fsmc_gym.observation import unpack


def test_observation_noise_per_channel():
    nx, ndx = 1e-3, 2e-2
    env = gym.make("TaskSpaceTwoLink-v0", horizon=0.5, observation_noise={"x": nx, "dx": ndx})
    obs, info = env.reset(seed=3)
    noise = []
    for _ in range(400):
        o = unpack(obs)
        noise.append(np.concatenate([o["x"] - info["x"], o["dx"] - info["dx"], o["e"] - (info["x"] - info["x_ref"])]))
        obs, _, terminated, truncated, info = env.step(np.zeros(2))
        if terminated or truncated:
            break
    noise = np.array(noise)
    std = noise.std(axis=0)
    assert np.allclose(std[:2], nx, rtol=0.2) and np.allclose(std[2:4], ndx, rtol=0.2), std
    assert np.all(np.abs(noise.mean(axis=0)[:4]) < 0.25 * np.array([nx, nx, ndx, ndx]))
    corr = np.corrcoef(noise[:, :4].T)
    assert np.all(np.abs(corr[np.triu_indices(4, 1)]) < 0.25), corr  # independent channels
    np.testing.assert_allclose(noise[:, 4:6], noise[:, :2], rtol=0, atol=1e-12)  # e = X_measured - X_d
