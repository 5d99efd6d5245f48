"""A classical agent's episode as one compiled loop: the env's step rule and the agent's law, composed.

:func:`fsmc_gym.evaluation.run_episode` steps an env through Gymnasium's wrappers and calls the agent's
``predict`` once a step, in Python: for the paper's 10 s episodes that is 10,000 round trips through
about ten Python frames each, where the work itself (one law, one RK4 period) takes about a
microsecond. :func:`closed_loop` runs the same episode inside one compiled call. It writes no rule of
its own: each step it calls the agent's law exactly as the agent's ``predict`` does
(:func:`~fsmc_gym.agents.law.observed`, :func:`~fsmc_gym.agents.law.readable`,
:func:`~fsmc_gym.agents.law.law`, :func:`~fsmc_gym.agents.law.store`: the body of
:func:`~fsmc_gym.agents.law.control_one`) and then the env's step exactly as the env's ``step`` does
(:func:`fsmc_gym.sim.functional.transition` on its records), so the numbers are the same operations on
the same numbers as through the env, bit for bit (no ``fastmath``;
``tests/test_reproduction_speedpath.py`` checks the records of every paper controller against
:func:`~fsmc_gym.evaluation.run_episode`'s).

:func:`record_compiled` runs an episode so and returns what :func:`~fsmc_gym.evaluation.run_episode`
returns (an :class:`~fsmc_gym.evaluation.metrics.EpisodeRecord` with its metrics), with the
observations the agent saw and its diagnostics at each of them. It applies (:func:`applies`) to an
agent whose ``predict`` is :class:`~fsmc_gym.agents.base.TaskSpaceAgent`'s (every classical controller of
the paper arm, with or without a law state) on a ``TaskSpaceTwoLink-v0`` env of the analytic backend
without rendering, wrapped by nothing but ``gym.make``'s own checks (``PassiveEnvChecker``,
``OrderEnforcing``), which read nothing of a step; anything else goes through
:func:`~fsmc_gym.evaluation.run_episode`.

The noise of a noisy sensor is drawn from the env's generator for all steps at once after the reset
(the same numbers, in the same order, as one draw a step). An episode's ``predict_us`` is measured apart,
on one ``predict`` of each of up to :data:`TIMED_PREDICTS` of its observations (the law runs inside
the loop, where nothing times it).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from gymnasium.wrappers import OrderEnforcing, PassiveEnvChecker

from fsmc_gym.agents.base import TaskSpaceAgent
from fsmc_gym.agents.law import DIAGNOSTIC_KEYS, FUZZY_FALLBACK, SATURATED, Gains, law, observed, readable, store
from fsmc_gym.agents.state import IntegralState
from fsmc_gym.envs.two_link_env import TaskSpaceTwoLinkEnv
from fsmc_gym.evaluation import metrics as _metrics
from fsmc_gym.evaluation import recording as _recording
from fsmc_gym.sim.functional import INFO_FIELDS, OUTCOME, ROW_SIZE, TERMINATION_REASONS, transition
from fsmc_gym.sim.model import ArmConstants
from fsmc_gym.sim.observation import OBS_SIZE
from fsmc_gym.util.jit import kernel

__all__ = ["ENDED", "TIMED_PREDICTS", "applies", "closed_loop", "record_compiled"]

ENDED, NOT_READABLE, NOT_FINITE, NOT_ENDED = range(4)
""":func:`closed_loop`'s status: the episode ended (terminated or truncated); the observation of the
last step has an entry the law reads not finite; the law's action is not finite; the arrays filled up."""
TIMED_PREDICTS = 64
"""How many of an episode's observations one ``predict`` each is timed on, for ``predict_us``."""
_QUIET_WRAPPERS = (PassiveEnvChecker, OrderEnforcing)
"""The wrappers ``gym.make`` adds, which check the first calls and their order and change nothing."""


@kernel
def closed_loop(config, params, omega, phase, state, line, arm, gains, tables, draws, rows, out, actions, v,
                outcomes):
    """One episode of env 0 of the records (``config`` ... ``state``, the delay ``line``; as the env's
    ``step`` passes them to :func:`~fsmc_gym.sim.functional.transition`) under the law of the nominal
    ``arm``, ``gains`` and ``tables`` (as the agent's ``predict`` passes them to
    :func:`~fsmc_gym.agents.law.control_one`), from its first observation in ``rows[0]``.

    Step ``k`` reads the observation ``rows[k, :21]``, writes the law's terms into ``out[k]``,
    ``actions[k]`` and its state into ``v[k]`` (the law at step ``k`` reads ``v[k - 1]``, zeros at
    ``k = 0``), steps the env with the noise ``draws[k]`` and writes the new row into ``rows[k + 1]``
    and the outcome into ``outcomes[k]`` (:data:`~fsmc_gym.sim.functional.OUTCOME`). Returns
    ``(steps, status)``: the steps taken and :data:`ENDED` (or why it stopped before: the other
    codes)."""
    dc, g = ArmConstants(*arm), Gains(*gains)
    table_x, table_y = tables[0], tables[1]
    v_x, v_y = 0.0, 0.0
    for k in range(rows.shape[0] - 1):
        x = observed(rows, k)
        if not readable(x):
            return k, NOT_READABLE
        store(law(dc, g, table_x, table_y, x, v_x, v_y), k, out, actions, v)
        v_x, v_y = v[k, 0], v[k, 1]
        a1, a2 = actions[k, 0], actions[k, 1]
        if not (math.isfinite(a1) and math.isfinite(a2)):
            return k, NOT_FINITE
        r = transition(config, params, omega, phase, state, 0, a1, a2, draws[k], line, rows[k + 1])
        o = outcomes[k]
        o["reward"], o["tracking"], o["chattering"], o["code"], o["truncated"], o["clipped"] = r
        if r[3] != 0 or r[4]:
            return k + 1, ENDED
    return rows.shape[0] - 1, NOT_ENDED


def applies(agent: Any, env: Any) -> bool:
    """Whether :func:`record_compiled` runs ``agent`` on ``env`` (module docstring): a
    :class:`~fsmc_gym.agents.base.TaskSpaceAgent` whose ``predict`` and law state are the base's (or
    :class:`~fsmc_gym.agents.state.IntegralState`'s), on the analytic backend of ``TaskSpaceTwoLink-v0``
    without rendering, wrapped only by ``gym.make``'s checks."""
    cls = type(agent)
    if not (isinstance(agent, TaskSpaceAgent) and cls.predict is TaskSpaceAgent.predict
            and cls._predict_one is TaskSpaceAgent._predict_one
            and cls._integral_one in (TaskSpaceAgent._integral_one, IntegralState._integral_one)
            and cls._keep_integral in (TaskSpaceAgent._keep_integral, IntegralState._keep_integral)):
        return False
    layer = env
    while layer is not getattr(layer, "unwrapped", layer):
        if not isinstance(layer, _QUIET_WRAPPERS):
            return False
        layer = layer.env
    return type(layer) is TaskSpaceTwoLinkEnv and layer.backend.compiled and layer.render_mode is None


def _diagnostics(out: np.ndarray) -> dict:
    """The diagnostics by key of the law's rows ``out`` ``(T, keys, 2)``, as an agent's ``diagnostics``
    gives them after a batch (the flags as booleans)."""
    return {key: (out[:, n, :] != 0.0) if n in (SATURATED, FUZZY_FALLBACK) else out[:, n, :].copy()
            for n, key in enumerate(DIAGNOSTIC_KEYS)}


def _predict_seconds(agent: Any, obs: np.ndarray) -> float:
    """The episode's predict time: the mean of one ``predict`` on each of up to :data:`TIMED_PREDICTS`
    of the observations ``obs``, times their number."""
    sample = obs[np.unique(np.linspace(0, obs.shape[0] - 1, min(TIMED_PREDICTS, obs.shape[0])).astype(int))]
    predict, seconds = agent.predict, 0.0
    for o in sample:
        o = o.copy()
        start = time.perf_counter()
        predict(o, deterministic=True)
        seconds += time.perf_counter() - start
    return seconds / max(len(sample), 1) * obs.shape[0]


def record_compiled(agent: TaskSpaceAgent, env: Any, seed: int | None = None, options: dict | None = None,
                    cutoff_hz: float = 10.0) -> tuple:
    """``(record, obs, diagnostics)`` of one episode of ``agent`` on ``env`` (:func:`applies` must hold)
    run by :func:`closed_loop`: the :class:`~fsmc_gym.evaluation.metrics.EpisodeRecord`
    :func:`~fsmc_gym.evaluation.run_episode` gives, the observations the agent acted on ``(T, 21)``
    and its diagnostics at each of them (``(T, 2)`` per key of :data:`~fsmc_gym.agents.law.DIAGNOSTIC_KEYS`).

    A ``ValueError`` as ``predict`` or the env's ``step`` raise it when an observation the law reads or
    the action it gives is not finite."""
    base = env.unwrapped
    capacity = _recording.capacity_of(env)
    sc = base.scenario
    _recording.require_record_memory(capacity - 1, 1, f"scenario {sc.name!r}: horizon {sc.horizon:g} s at "
                                                      f"control_period {sc.control_period:g} s")
    obs0, info = env.reset(seed=seed, options=options)
    core, width = base.core, base.rules.noise_width
    steps = capacity - 1
    draws = base.np_random.normal(size=(steps, width)) if width else np.zeros((steps, 0))
    rows = np.empty((capacity, ROW_SIZE))
    rows[0, :OBS_SIZE] = obs0
    rows[0, OBS_SIZE:] = np.concatenate([info[name] for name in INFO_FIELDS])
    out, actions = np.zeros((steps, len(DIAGNOSTIC_KEYS), 2)), np.zeros((steps, 2))
    v, outcomes = np.zeros((steps, 2)), np.zeros(steps, OUTCOME)
    arm = tuple(float(c) for c in agent.nominal.constants)
    n, status = closed_loop(core.config_array, core.params, core.omega, core.phase, core.state, core.lines[0], arm,
                            tuple(agent.law_gains()), agent._tables, draws, rows, out, actions, v, outcomes)
    if status == NOT_READABLE or status == NOT_FINITE:
        obs = rows[n, :OBS_SIZE].copy()
        agent.predict(obs, deterministic=True)  # the agent's own refusal, naming the entries
        env.unwrapped.step(actions[n])  # the env's, naming the action
        raise AssertionError(f"closed_loop stopped at step {n} (status {status}) where predict and step did not")
    if status == NOT_ENDED:
        raise AssertionError(f"closed_loop: the episode did not end within its {steps} steps")
    obs = rows[:n, :OBS_SIZE].copy()
    last = outcomes[n - 1]
    code = int(last["code"])
    record = {"t": rows[:n + 1, OBS_SIZE - 1]}
    for name in ("q", "x", "x_ref", "torque"):
        j = OBS_SIZE + 2 * INFO_FIELDS.index(name)
        record[name] = rows[:n + 1, j:j + 2]
    record["action"] = np.concatenate([np.zeros((1, 2)), actions[:n]])
    for name in ("reward", "tracking", "chattering"):
        record[name] = np.concatenate([[0.0], outcomes[name][:n]])
    episode = _metrics.record_episode(record, code != 0, TERMINATION_REASONS[code], _predict_seconds(agent, obs),
                                      base.dt, sc.settle_time, cutoff_hz)
    return episode, obs, _diagnostics(out[:n])
