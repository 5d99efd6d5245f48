"""The one evaluation loop: any :class:`Predictor` through episodes of the env or the vector env.

A :class:`Predictor` has the shape of stable-baselines3's ``PolicyPredictor``
(``common/type_aliases.py``): ``predict(observation, state=None, episode_start=None,
deterministic=False) -> (action, state)``. Classical agents, learned agents and SB3 policies all
have it. :func:`run_episode` runs one episode of a single env, :func:`run_episodes` one episode per
seed in the native vector env with one batched ``predict`` per step; both return
:class:`~fsmc_gym.evaluation.metrics.EpisodeRecord`\\ s with their metrics (:func:`~fsmc_gym.evaluation.metrics.episode_metrics`)
filled in.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any, Protocol, Sequence, runtime_checkable

import numpy as np

from fsmc_gym.evaluation import metrics as _metrics
from fsmc_gym.evaluation import recording as _recording
if TYPE_CHECKING:
    from fsmc_gym.evaluation.metrics import EpisodeRecord

__all__ = ["Predictor", "run_episode", "run_episodes"]


@runtime_checkable
class Predictor(Protocol):
    """Anything that maps an observation (one, or a batch) to an action: SB3's ``PolicyPredictor``."""

    def predict(self, observation: np.ndarray, state: tuple[np.ndarray, ...] | None = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = False) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]: ...


_INFO_KEYS = ("t", "q", "x", "x_ref", "torque")


def _where(base: Any) -> str:
    """The env's horizon, as a record's refusal names it."""
    sc = base.scenario
    return f"scenario {sc.name!r}: horizon {sc.horizon:g} s at control_period {sc.control_period:g} s"


_NAMES = (*_INFO_KEYS, "action", "reward", "tracking", "chattering")


def _row(info: dict, action, reward) -> tuple:
    """One step's values in the order of :data:`_NAMES`."""
    terms = info["reward_terms"]
    return (info["t"], info["q"], info["x"], info["x_ref"], info["torque"], action, reward, terms["tracking"],
            terms["chattering"])


def run_episode(agent: Predictor, env: Any, seed: int | None = None, deterministic: bool = True,
                options: dict | None = None, cutoff_hz: float = 10.0) -> EpisodeRecord:
    """Run ``agent`` for one episode of ``env`` (a ``TaskSpaceTwoLink-v0``, wrapped or not).

    Returns the recorded arrays with ``metrics`` filled in by :func:`~fsmc_gym.evaluation.metrics.episode_metrics`.
    The record is allocated for the env's horizon; an episode whose record would not fit in memory is
    refused before it starts (:func:`~fsmc_gym.evaluation.recording.require_record_memory`).
    """
    base = env.unwrapped
    capacity = _recording.capacity_of(env)
    _recording.require_record_memory(capacity - 1, 1, _where(base))
    obs, info = env.reset(seed=seed, options=options)
    record = _recording.Recorder(_NAMES, _row(info, np.zeros(2), 0.0), capacity)
    state, episode_start = None, np.ones((1,), dtype=bool)
    predict_seconds = 0.0
    while True:
        start = time.perf_counter()
        action, state = agent.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        predict_seconds += time.perf_counter() - start
        episode_start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        record.append(*_row(info, np.reshape(action, 2), reward))
        if terminated or truncated:
            break
    return _metrics.record_episode(record.episode(0), terminated, info.get("termination_reason"), predict_seconds,
                                   base.dt, base.scenario.settle_time, cutoff_hz)


def run_episodes(agent: Predictor, vec_env: Any, seeds: Sequence[int], deterministic: bool = True,
                 cutoff_hz: float = 10.0) -> list[EpisodeRecord]:
    """One episode per seed, all at once in the native vector env ``vec_env`` (``num_envs == len(seeds)``)
    with one batched ``predict`` per step: the records :func:`run_episode` would give for each seed.

    Sub-env ``i`` is reset with ``seeds[i]``; its record ends at its first episode end (what the
    vector env does after that, its autoreset, is not recorded). ``predict_seconds`` of each record
    is the batch's predict time divided by the number of sub-envs. The batch's records are refused
    up front when they would not fit in memory, as :func:`run_episode`'s.
    """
    base = vec_env.unwrapped
    n = vec_env.num_envs
    if len(seeds) != n:
        raise ValueError(f"run_episodes: {len(seeds)} seeds for a vector env of {n} sub-envs")
    capacity = _recording.capacity_of(vec_env)
    _recording.require_record_memory(capacity - 1, n, _where(base))
    obs, info = vec_env.reset(seed=[int(s) for s in seeds])
    record = _recording.Recorder(_NAMES, _row(info, np.zeros((n, 2)), np.zeros(n)), capacity, batched=True)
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
        record.append(*_row(info, np.reshape(action, (n, 2)), reward))
        done = (np.asarray(terminated) | np.asarray(truncated)) & alive
        for i in np.flatnonzero(done).tolist():
            length[i], terminated_at[i] = k, bool(terminated[i])
            if terminated[i]:
                reasons[i] = info["termination_reason"][i]
        alive &= ~done
    return [_metrics.record_episode(record.episode(i, int(length[i])), terminated_at[i], reasons[i],
                                    predict_seconds / n, base.dt, base.scenario.settle_time, cutoff_hz)
            for i in range(n)]
