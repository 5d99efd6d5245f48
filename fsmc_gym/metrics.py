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


def run_episode(agent, env, seed: int | None = None, deterministic: bool = True,
                options: dict | None = None, cutoff_hz: float = 10.0) -> EpisodeRecord:
    """Run ``agent`` (anything with stable-baselines3's ``predict``) for one episode of ``env``.

    Returns the recorded arrays with ``metrics`` filled in by :func:`episode_metrics`.
    """
    base = env.unwrapped
    obs, info = env.reset(seed=seed, options=options)
    rows = {k: [info[k]] for k in ("q", "x", "x_ref", "torque")}
    ts, actions, rewards, tracking, chattering, saturated = [info["t"]], [np.zeros(2)], [0.0], [0.0], [0.0], [False]
    state, episode_start = None, np.ones((1,), dtype=bool)
    predict_seconds, reason, terminated = 0.0, None, False
    limit = base.torque_limit
    while True:
        start = time.perf_counter()
        action, state = agent.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        predict_seconds += time.perf_counter() - start
        episode_start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        for k in rows:
            rows[k].append(info[k])
        ts.append(info["t"])
        actions.append(np.asarray(action, dtype=float).reshape(2))
        rewards.append(float(reward))
        tracking.append(info["reward_terms"]["tracking"])
        chattering.append(info["reward_terms"]["chattering"])
        saturated.append(bool(np.any(np.abs(info["torque"]) >= limit * (1 - 1e-9))))
        if terminated or truncated:
            reason = info.get("termination_reason")
            break
    rec = EpisodeRecord(t=np.asarray(ts), q=np.asarray(rows["q"]), x=np.asarray(rows["x"]),
                        x_ref=np.asarray(rows["x_ref"]), torque=np.asarray(rows["torque"]),
                        action=np.asarray(actions), reward=np.asarray(rewards),
                        tracking=np.asarray(tracking), chattering=np.asarray(chattering),
                        saturated=np.asarray(saturated), terminated=bool(terminated),
                        termination_reason=reason, predict_seconds=predict_seconds)
    rec.metrics = episode_metrics(rec, base.dt, base.scenario.settle_time, cutoff_hz=cutoff_hz)
    return rec


__all__ = ["EpisodeRecord", "episode_metrics", "high_frequency_power_share", "reward_terms", "run_episode",
           "settling_time"]
