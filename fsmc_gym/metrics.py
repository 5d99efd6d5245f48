"""Episode metrics, and the one loop that runs any agent with a ``predict`` through an episode.

The metrics answer the paper's two questions, tracking and chattering (paper section 6), on the
part of the episode after the settle window (DESIGN section 2):

=========================  ==========================================================================
metric                     definition (``k`` over steps with ``t_k >= settle_time``, ``T`` their span)
=========================  ==========================================================================
``max_abs_error_{x,y}``    ``max_k |e_k|`` per task axis [m]
``rmse_{x,y}``             ``sqrt(mean_k e_k^2)`` per axis [m]; ``rmse`` is the norm over both axes
``settling_time``          first time after which ``|e|`` stays below ``settle_band`` (default 1 mm) [s]
``torque_tv_rate_{1,2}``   torque total-variation rate ``sum_k |u_k - u_{k-1}| / T`` per joint [N m/s]
``hf_power_share_{1,2}``   share of the torque's (mean-removed) power above ``cutoff_hz`` [0, 1]
``peak_torque_{1,2}``      ``max_k |u_k|`` [N m]
``saturated_share``        share of steps whose action reached the torque limit on some joint
``episode_return``         sum of rewards over the whole episode
``episode_length``         number of steps; ``terminated`` and ``termination_reason`` say why it ended
=========================  ==========================================================================
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np



def reward_terms(error_norm, torque_change_norm, reward, exp=math.exp, tanh=math.tanh):
    """The per-step reward terms of the env's docstring, for floats (``math``) or arrays (``np``).

    ``tracking = exp(-|e| / error_scale)``, ``chattering = tanh(|du| / torque_rate_scale)``;
    returns ``(tracking, chattering, weighted sum)`` without the termination penalty.
    """
    tracking = exp(-error_norm / reward.error_scale)
    chattering = tanh(torque_change_norm / reward.torque_rate_scale)
    return tracking, chattering, reward.tracking_weight * tracking - reward.chattering_weight * chattering


@dataclass
class EpisodeRecord:
    """Arrays of one episode, index ``k`` for the state after step ``k`` (``k = 0`` is the reset)."""

    t: np.ndarray
    q: np.ndarray
    x: np.ndarray
    x_ref: np.ndarray
    torque: np.ndarray  # torque applied over step k (row 0 is the reset's zero)
    action: np.ndarray
    reward: np.ndarray
    tracking: np.ndarray
    chattering: np.ndarray
    saturated: np.ndarray
    terminated: bool
    termination_reason: str | None
    predict_seconds: float
    metrics: dict = field(default_factory=dict)

    @property
    def error(self) -> np.ndarray:
        return self.x - self.x_ref


def high_frequency_power_share(signal: np.ndarray, dt: float, cutoff_hz: float) -> float:
    """Share of the mean-removed ``signal``'s power (periodogram) at frequencies above ``cutoff_hz``."""
    signal = np.asarray(signal, dtype=float)
    if signal.size < 4:
        return float("nan")
    spectrum = np.abs(np.fft.rfft(signal - signal.mean())) ** 2
    freqs = np.fft.rfftfreq(signal.size, dt)
    total = spectrum.sum()
    return float(spectrum[freqs > cutoff_hz].sum() / total) if total > 0 else 0.0


def settling_time(t: np.ndarray, error_norm: np.ndarray, band: float) -> float:
    """First time after which ``error_norm`` stays below ``band`` to the end; ``inf`` if never."""
    outside = np.nonzero(error_norm >= band)[0]
    if outside.size == 0:
        return float(t[0])
    last = outside[-1]
    return float(t[last + 1]) if last + 1 < t.size else float("inf")


def episode_metrics(rec: EpisodeRecord, dt: float, settle_time: float, cutoff_hz: float = 10.0,
                    settle_band: float = 1e-3) -> dict:
    """The metrics of the module docstring's table for one recorded episode."""
    window = rec.t >= settle_time - 1e-12
    window[0] = False  # row 0 is the reset: no torque was applied yet
    e = rec.error
    out: dict = {"episode_return": float(rec.reward[1:].sum()), "episode_length": int(rec.t.size - 1),
                 "terminated": bool(rec.terminated), "termination_reason": rec.termination_reason,
                 "settling_time": settling_time(rec.t[1:], np.linalg.norm(e[1:], axis=-1), settle_band),
                 "predict_us": 1e6 * rec.predict_seconds / max(rec.t.size - 1, 1)}
    if window.sum() < 2:
        return out
    ew, uw = e[window], rec.torque[window]
    span = float(rec.t[window][-1] - rec.t[window][0]) or dt
    for i, axis in enumerate("xy"):
        out[f"max_abs_error_{axis}"] = float(np.max(np.abs(ew[:, i])))
        out[f"rmse_{axis}"] = float(np.sqrt(np.mean(ew[:, i] ** 2)))
    out["rmse"] = float(np.sqrt(np.mean(np.sum(ew**2, -1))))
    out["max_abs_error"] = float(np.max(np.linalg.norm(ew, axis=-1)))
    for j in range(2):
        out[f"torque_tv_rate_{j + 1}"] = float(np.abs(np.diff(uw[:, j])).sum() / span)
        out[f"hf_power_share_{j + 1}"] = high_frequency_power_share(uw[:, j], dt, cutoff_hz)
        out[f"peak_torque_{j + 1}"] = float(np.max(np.abs(uw[:, j])))
    out["saturated_share"] = float(np.mean(rec.saturated[window]))
    return out


def _saturated(torque: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """Whether a step's applied torque reached the limit on some joint (``torque``: ``(..., 2)``)."""
    return np.any(np.abs(torque) >= np.asarray(limit) * (1 - 1e-9), axis=-1)


def _record(steps: dict, terminated: bool, reason: str | None, predict_seconds: float, dt: float,
            settle_time: float, cutoff_hz: float, limit) -> EpisodeRecord:
    """An :class:`EpisodeRecord` from per-step arrays (row 0: the reset), with its metrics."""
    torque = np.asarray(steps["torque"], dtype=float)
    rec = EpisodeRecord(t=np.asarray(steps["t"], dtype=float), q=np.asarray(steps["q"]), x=np.asarray(steps["x"]),
                        x_ref=np.asarray(steps["x_ref"]), torque=torque, action=np.asarray(steps["action"]),
                        reward=np.asarray(steps["reward"]), tracking=np.asarray(steps["tracking"]),
                        chattering=np.asarray(steps["chattering"]), saturated=_saturated(torque, limit),
                        terminated=bool(terminated), termination_reason=reason, predict_seconds=predict_seconds)
    rec.saturated[0] = False
    rec.metrics = episode_metrics(rec, dt, settle_time, cutoff_hz=cutoff_hz)
    return rec


_INFO_KEYS = ("t", "q", "x", "x_ref", "torque")


def run_episode(agent, env, seed: int | None = None, deterministic: bool = True,
                options: dict | None = None, cutoff_hz: float = 10.0) -> EpisodeRecord:
    """Run ``agent`` (anything with stable-baselines3's ``predict``) for one episode of ``env``.

    Returns the recorded arrays with ``metrics`` filled in by :func:`episode_metrics`.
    """
    base = env.unwrapped
    obs, info = env.reset(seed=seed, options=options)
    steps = {k: [info[k]] for k in _INFO_KEYS}
    steps.update(action=[np.zeros(2)], reward=[0.0], tracking=[0.0], chattering=[0.0])
    state, episode_start = None, np.ones((1,), dtype=bool)
    predict_seconds = 0.0
    while True:
        start = time.perf_counter()
        action, state = agent.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        predict_seconds += time.perf_counter() - start
        episode_start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        for k in _INFO_KEYS:
            steps[k].append(info[k])
        steps["action"].append(np.asarray(action, dtype=float).reshape(2))
        steps["reward"].append(float(reward))
        steps["tracking"].append(info["reward_terms"]["tracking"])
        steps["chattering"].append(info["reward_terms"]["chattering"])
        if terminated or truncated:
            break
    return _record(steps, terminated, info.get("termination_reason"), predict_seconds, base.dt,
                   base.scenario.settle_time, cutoff_hz, base.torque_limit)


def run_episodes(agent, vec_env, seeds, deterministic: bool = True, cutoff_hz: float = 10.0) -> list[EpisodeRecord]:
    """One episode per seed, all at once in the native vector env ``vec_env`` (``num_envs == len(seeds)``)
    with one batched ``predict`` per step: the records :func:`run_episode` would give for each seed.

    Sub-env ``i`` is reset with ``seeds[i]``; its record ends at its first episode end (what the
    vector env does after that, its autoreset, is not recorded). ``predict_seconds`` of each record
    is the batch's predict time divided by the number of sub-envs.
    """
    base = vec_env.unwrapped
    n = vec_env.num_envs
    if len(seeds) != n:
        raise ValueError(f"run_episodes: {len(seeds)} seeds for a vector env of {n} sub-envs")
    obs, info = vec_env.reset(seed=[int(s) for s in seeds])
    rows = {k: [np.array(info[k], copy=True)] for k in _INFO_KEYS}
    rows.update(action=[np.zeros((n, 2))], reward=[np.zeros(n)], tracking=[np.zeros(n)], chattering=[np.zeros(n)])
    length = np.zeros(n, dtype=np.int64)
    terminated_at = np.zeros(n, dtype=bool)
    reasons: list = [None] * n
    alive = np.ones(n, dtype=bool)
    state, episode_start, predict_seconds, k = None, np.ones(n, dtype=bool), 0.0, 0
    while alive.any():
        start = time.perf_counter()
        action, state = agent.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        predict_seconds += time.perf_counter() - start
        episode_start = np.zeros(n, dtype=bool)
        obs, reward, terminated, truncated, info = vec_env.step(action)
        k += 1
        for key in _INFO_KEYS:
            rows[key].append(np.array(info[key], copy=True))
        rows["action"].append(np.asarray(action, dtype=float).reshape(n, 2))
        rows["reward"].append(np.asarray(reward, dtype=float))
        rows["tracking"].append(np.array(info["reward_terms"]["tracking"], copy=True))
        rows["chattering"].append(np.array(info["reward_terms"]["chattering"], copy=True))
        done = (np.asarray(terminated) | np.asarray(truncated)) & alive
        for i in np.flatnonzero(done).tolist():
            length[i], terminated_at[i] = k, bool(terminated[i])
            if terminated[i]:
                reasons[i] = info["termination_reason"][i]
        alive &= ~done
    stacked = {key: np.stack(v) for key, v in rows.items()}
    return [_record({key: v[: length[i] + 1, i] for key, v in stacked.items()}, terminated_at[i], reasons[i],
                    predict_seconds / n, base.dt, base.scenario.settle_time, cutoff_hz, base.torque_limit)
            for i in range(n)]


__all__ = ["EpisodeRecord", "episode_metrics", "high_frequency_power_share", "reward_terms", "run_episode",
           "run_episodes", "settling_time"]
