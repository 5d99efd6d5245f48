"""The functional core of ``TaskSpaceTwoLink-v0``: a named state and pure, compiled rules.

In the pattern of Gymnasium's ``FuncEnv``, gymnax and Brax, an episode is data and functions:

* :data:`CONFIG` (one record): the scenario's constants, built by
  :meth:`fsmc_gym.sim.episode.EpisodeRules.config`;
* :data:`PARAMS` (one record per env) and the disturbance's sinusoid arrays ``omega``, ``phase``
  ``(N, 2, K)``: what an episode's reset drew (the true arm's constants, the reference, the
  disturbance); :class:`Episode` bundles them;
* :data:`STATE` (one record per env): the joint state, time, step count, the actuators' command
  and applied torque, the disturbance force now, the clip count; with the sensors' delay line
  ``(N, delay + 2, 8)`` (its last row the velocity filter's memory).

Every array has a leading batch axis, so one definition serves one arm (``N = 1``, the single env)
and ``N`` arms (the vector env). The rules, each written once and compiled by numba
(:data:`fsmc_gym.util.jit.kernel`):

==================  ==========================================================================
rule                kernel
==================  ==========================================================================
actuators           :func:`actuate`: clip, scale (action space), rate limit, lag (end torque)
integration         :func:`advance`: classic RK4 (paper eq. 1-4) over the control period, the
                    lag's torque and the disturbance at every stage's time
state bound         :func:`in_bounds`
sensors             :func:`measure` (noise, the task-space source) and the delay line in
                    :func:`observe`; velocities by :func:`filtered_difference`
observation, info   :func:`observe` (the layout of :mod:`fsmc_gym.sim.observation`, :data:`INFO_FIELDS`)
reward, terminal    :func:`outcome` (the termination order of :data:`TERMINATION_REASONS`, the
                    reward's terms, the penalty, truncation at the horizon)
transition          :func:`step_env` (one env: :func:`begun`, :func:`advance`, :func:`settle`;
                    returns the new :class:`State`), :func:`transition` (it on env ``i``'s
                    records) and :func:`transition_all` (a compiled loop of it over the batch)
==================  ==========================================================================

Every rule is compiled with ``inline="always"`` and reads an env's numbers from the named tuples
:class:`State` and :class:`Params` (:func:`state_of`, :func:`params_of` read them out of the
records, :func:`put` writes a new state back), so one source serves the records' loop and the vector
env's batch driver over plain tables (:mod:`fsmc_gym.sim.batch`), bit for bit.

``initial`` (a reset) draws from each env's generator in Python
(:meth:`fsmc_gym.sim.episode.EpisodeRules.draw_episode`) and writes the rows with :func:`start`.
:class:`Core` holds the arrays and is what both envs adapt.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from fsmc_gym.sim.disturbances import disturbance_at
from fsmc_gym.util.jit import kernel
from fsmc_gym.sim.model import ArmConstants, task_state, forward_dynamics
from fsmc_gym.sim.observation import OBS_SIZE
from fsmc_gym.sim.trajectories import REFERENCE_WIDTH, reference_at

__all__ = ["CONFIG", "Core", "Episode", "INFO_FIELDS", "INFO_SIZE", "NOISE_CLIP", "OUTCOME", "PARAMS", "STATE",
           "TERMINATION_REASONS", "JointState", "Params", "State", "advance", "actuate", "begun", "filtered_difference",
           "in_bounds",
           "measure", "observe", "outcome", "params_of", "put", "settle", "state_of", "step_env", "transition",
           "transition_all"]

TERMINATION_REASONS = (None, "state_not_finite", "state_bound", "near_singularity", "left_workspace")
"""``info["termination_reason"]`` by code, in the order the checks take precedence (0: not terminated)."""
NOT_TERMINATED, STATE_NOT_FINITE, STATE_BOUND, NEAR_SINGULARITY, LEFT_WORKSPACE = range(5)

NOISE_CLIP = 8.0
"""Observation noise draws are limited to +-8 standard deviations (a draw beyond has probability
1e-15), so that the noisy channels stay inside their declared bounds."""

INFO_FIELDS = ("q", "dq", "x", "dx", "x_ref", "dx_ref", "ddx_ref", "torque", "disturbance")
"""The info's arrays of two entries, in their order in a row of the info block ``(N, 18)``."""
INFO_SIZE = 2 * len(INFO_FIELDS)

_F8, _I8, _B1 = np.float64, np.int64, np.bool_

CONFIG = np.dtype([
    ("dt", _F8), ("substeps", _I8), ("max_steps", _I8), ("time_limit", _I8),
    ("umax", _F8, (2,)), ("torque_step", _F8), ("rate_limited", _B1), ("rate_step", _F8, (2,)), ("lag", _F8), ("lag_decay", _F8),
    ("max_joint_speed", _F8), ("max_joint_angle", _F8), ("limited", _B1), ("q_min", _F8, (2,)), ("q_max", _F8, (2,)), ("min_abs_sin_q2", _F8), ("max_error", _F8),
    ("tracking_weight", _F8), ("chattering_weight", _F8), ("error_scale", _F8), ("torque_rate_scale", _F8),
    ("penalty", _F8), ("frictional", _B1), ("coulomb", _F8, (2,)), ("viscous", _F8, (2,)), ("friction_speed", _F8),
    ("stiction", _F8, (2,)), ("stribeck_speed", _F8),
    ("joint_noise", _B1), ("noise_q", _F8), ("noise_dq", _F8), ("camera_noise", _B1), ("noise_x", _F8),
    ("noise_dx", _F8), ("from_joints", _B1), ("delay", _I8), ("encoder_step", _F8),
    ("velocity_alpha", _F8),
])
"""The scenario's constants (one record): time step and horizon, actuators, state bound, termination,
reward, sensors."""

PARAMS = np.dtype([
    ("L1", _F8), ("L2", _F8), ("a", _F8), ("m22", _F8), ("m11_0", _F8), ("g1", _F8), ("g2", _F8),
    ("payload_time", _F8), ("loaded", _F8, (7,)),
    ("ref_kind", _I8), ("ref", _F8, (REFERENCE_WIDTH,)),
    ("scale", _F8, (2,)), ("window", _F8, (2,)), ("t_on", _F8), ("t_off", _F8),
])
"""One episode's draws per env: the true arm's :class:`~fsmc_gym.sim.model.ArmConstants` (and, from
``payload_time`` on, those of the arm carrying the payload, ``loaded``), the reference
(:func:`~fsmc_gym.sim.trajectories.reference_at`), the disturbance's form without its sinusoid arrays
(:class:`~fsmc_gym.sim.disturbances.DisturbanceForm`)."""

STATE = np.dtype([
    ("q", _F8, (2,)), ("dq", _F8, (2,)), ("t", _F8), ("steps", _I8),
    ("torque", _F8, (2,)), ("command", _F8, (2,)), ("force", _F8, (2,)), ("clip_count", _I8),
])
"""Each env's state: joints [rad, rad/s], time [s], steps, the torque applied at the end of the
last period [N m], the actuators' command after the rate limit [N m], the disturbance now [N]."""

OUTCOME = np.dtype([("reward", _F8), ("tracking", _F8), ("chattering", _F8), ("code", _I8),
                    ("truncated", _B1), ("clipped", _B1)])
"""A step's result per env."""


class JointState(NamedTuple):
    """``(q1, q2, q1', q2')`` [rad, rad/s]."""

    q1: float
    q2: float
    dq1: float
    dq2: float


class State(NamedTuple):
    """One env's :data:`STATE` as values, field for field (pairs as tuples): what the batch driver
    (:mod:`fsmc_gym.sim.batch`) reads out of its columns and what :func:`step_env` returns. The rules
    read a state by attribute (``s.q[0]``), so a :data:`STATE` record and a :class:`State` are read alike."""

    q: tuple
    dq: tuple
    t: float
    steps: int
    torque: tuple
    command: tuple
    force: tuple
    clip_count: int


class Params(NamedTuple):
    """One env's :data:`PARAMS` as values, field for field (arrays as tuples), read alike by the rules."""

    L1: float
    L2: float
    a: float
    m22: float
    m11_0: float
    g1: float
    g2: float
    payload_time: float
    loaded: tuple
    ref_kind: int
    ref: tuple
    scale: tuple
    window: tuple
    t_on: float
    t_off: float


class Episode(NamedTuple):
    """An episode's draws for ``N`` envs: :data:`PARAMS` rows and the disturbance's sinusoids."""

    params: np.ndarray
    omega: np.ndarray
    phase: np.ndarray


# ------------------------------------------------------------------------------------------ rules
@kernel(inline="always")
def _clip(x, lo, hi):
    """``x`` limited to ``[lo, hi]`` (NaN stays NaN)."""
    return lo if x < lo else (hi if x > hi else x)


@kernel(inline="always")
def quantize(x, step):
    """``x`` rounded to the nearest multiple of ``step`` (an encoder's count, a DAC's step); halves
    round to even, as ``numpy.round`` does."""
    return np.round(x / step) * step


@kernel(inline="always")
def dac(x, step, limit):
    """The DAC's output for the command ``x`` within ``[-limit, limit]`` [N m]: ``x`` rounded to the
    nearest multiple of ``step`` (:func:`quantize`), and held at the largest multiple of ``step`` inside
    the limit where the rounding would cross it (a DAC has no code beyond its range)."""
    top = math.floor(limit / step) * step
    if top > limit:  # floor of a ratio rounded up to an integer
        top -= step
    return _clip(quantize(x, step), -top, top)


@kernel(inline="always")
def friction(cfg, dq1, dq2):
    """The joints' friction torques [N m] at the joint speeds ``(dq1, dq2)``: ``(coulomb_i + stiction_i
    exp(-(q_i' / stribeck_speed)^2)) tanh(q_i' / friction_speed) + viscous_i q_i'``, a smooth Coulomb
    model with a Stribeck peak (``fsmc_gym.sim.scenario.ActuatorConfig``; no stiction: the Coulomb
    level exactly, ``c + 0 exp(.) = c``)."""
    v, s = cfg["friction_speed"], cfg["stribeck_speed"]
    c1 = cfg["coulomb"][0] + cfg["stiction"][0] * math.exp(-(dq1 / s) ** 2)
    c2 = cfg["coulomb"][1] + cfg["stiction"][1] * math.exp(-(dq2 / s) ** 2)
    return c1 * math.tanh(dq1 / v) + cfg["viscous"][0] * dq1, c2 * math.tanh(dq2 / v) + cfg["viscous"][1] * dq2


@kernel(inline="always")
def arm_of(p, t) -> ArmConstants:
    """The true arm's :class:`~fsmc_gym.sim.model.ArmConstants` at time ``t`` of a :data:`PARAMS` record:
    carrying the payload from ``payload_time`` on."""
    if t >= p.payload_time:
        k = p.loaded
        return ArmConstants(k[0], k[1], k[2], k[3], k[4], k[5], k[6])
    return ArmConstants(p.L1, p.L2, p.a, p.m22, p.m11_0, p.g1, p.g2)


@kernel(inline="always")
def stop_at_limits(cfg, x):
    """``(x, stopped)``: ``x`` held at the joint limits (hard stops): a joint past its limit is put on it
    at rest (a perfectly plastic stop, at the control instant); ``stopped``: a joint was."""
    if not cfg["limited"]:
        return x, False
    q1, q2, w1, w2 = x
    stopped = False
    if q1 < cfg["q_min"][0] or q1 > cfg["q_max"][0]:
        q1, w1, stopped = _clip(q1, cfg["q_min"][0], cfg["q_max"][0]), 0.0, True
    if q2 < cfg["q_min"][1] or q2 > cfg["q_max"][1]:
        q2, w2, stopped = _clip(q2, cfg["q_min"][1], cfg["q_max"][1]), 0.0, True
    return JointState(q1, q2, w1, w2), stopped


@kernel(inline="always")
def force_at(p, omega, phase, t):
    """The disturbance ``T_dx(t)`` [N] of the episode with :data:`PARAMS` record ``p``."""
    return disturbance_at(p.scale, omega, phase, p.window, p.t_on, p.t_off, t)


@kernel(inline="always")
def actuate(cfg, s, a1, a2):
    """``(u1, u2, c1, c2, clipped)`` for the action ``(a1, a2)`` in state ``s``: ``u`` is the torque applied
    at the period's end [N m], ``c`` the actuators' new command.

    In order: ``u_cmd = clip(a, -1, 1) * torque_limit`` (``clipped``: an action outside ``[-1, 1]``),
    rounded to the DAC's ``torque_resolution`` if it has one (:func:`dac`, within the limit); the command's change is limited to ``rate_limit * dt`` per joint, ``c = c_prev + clip(u_cmd -
    c_prev, -r dt, r dt)``; the lag ``lag u' = c - u`` takes the torque from the last period's towards
    ``c``, ``u = c + (u_prev - c) exp(-dt / lag)`` (without a lag ``u = c``)."""
    clipped = abs(a1) > 1.0 or abs(a2) > 1.0
    c1 = _clip(a1, -1.0, 1.0) * cfg["umax"][0]
    c2 = _clip(a2, -1.0, 1.0) * cfg["umax"][1]
    if cfg["torque_step"] > 0.0:  # the DAC's resolution
        c1, c2 = dac(c1, cfg["torque_step"], cfg["umax"][0]), dac(c2, cfg["torque_step"], cfg["umax"][1])
    if cfg["rate_limited"]:
        p1, p2 = s.command[0], s.command[1]
        r1, r2 = cfg["rate_step"][0], cfg["rate_step"][1]
        c1, c2 = p1 + _clip(c1 - p1, -r1, r1), p2 + _clip(c2 - p2, -r2, r2)
    if cfg["lag"] > 0.0:
        decay = cfg["lag_decay"]
        return c1 + (s.torque[0] - c1) * decay, c2 + (s.torque[1] - c2) * decay, c1, c2, clipped
    return c1, c2, c1, c2, clipped


@kernel(inline="always")
def lag_fraction(lag, dt, s):
    """``g(s) = (1 - exp(-s / lag)) / (1 - exp(-dt / lag))``: how far a first-order lag under a held
    command has moved from the period's first torque to its last by ``s`` [s] into the period
    (``u(s) = u_0 + (u_end - u_0) g(s)``; ``g(0) = 0``, ``g(dt) = 1``)."""
    return -math.expm1(-s / lag) / -math.expm1(-dt / lag)


@kernel(inline="always")
def joint_acceleration(cfg, dc, q1, q2, w1, w2, u, f):
    """``q''`` under the joint torques ``u`` less the joints' friction (:func:`friction`, if the scenario
    has any) and the disturbance force ``f`` (:func:`~fsmc_gym.sim.model.forward_dynamics`, paper eq. 4)."""
    if cfg["frictional"]:
        r1, r2 = friction(cfg, w1, w2)
        return forward_dynamics(dc, q1, q2, w1, w2, u[0] - r1, u[1] - r2, f[0], f[1])
    return forward_dynamics(dc, q1, q2, w1, w2, u[0], u[1], f[0], f[1])


@kernel(inline="always")
def rk4_step(cfg, dc, x, u0, um, u1, f0, fm, f1, h):
    """One classic RK4 step of ``h`` from ``x`` (:class:`JointState`) with the torques ``u0``, ``um``,
    ``u1`` (pairs [N m]) and the disturbance forces ``f0``, ``fm``, ``f1`` (pairs [N]) at its start,
    middle and end (:func:`joint_acceleration`)."""
    q1, q2, w1, w2 = x
    a1, b1 = joint_acceleration(cfg, dc, q1, q2, w1, w2, u0, f0)
    qa1 = q1 + 0.5 * h * w1
    qa2 = q2 + 0.5 * h * w2
    wa1 = w1 + 0.5 * h * a1
    wa2 = w2 + 0.5 * h * b1
    a2, b2 = joint_acceleration(cfg, dc, qa1, qa2, wa1, wa2, um, fm)
    qb1 = q1 + 0.5 * h * wa1
    qb2 = q2 + 0.5 * h * wa2
    wb1 = w1 + 0.5 * h * a2
    wb2 = w2 + 0.5 * h * b2
    a3, b3 = joint_acceleration(cfg, dc, qb1, qb2, wb1, wb2, um, fm)
    qc1 = q1 + h * wb1
    qc2 = q2 + h * wb2
    wc1 = w1 + h * a3
    wc2 = w2 + h * b3
    a4, b4 = joint_acceleration(cfg, dc, qc1, qc2, wc1, wc2, u1, f1)
    step = h / 6.0
    return JointState(q1 + step * (w1 + 2.0 * wa1 + 2.0 * wb1 + wc1), q2 + step * (w2 + 2.0 * wa2 + 2.0 * wb2 + wc2),
                      w1 + step * (a1 + 2.0 * a2 + 2.0 * a3 + a4), w2 + step * (b1 + 2.0 * b2 + 2.0 * b3 + b4))


@kernel(inline="always")
def _stage_torque(cfg, start, end, s):
    """The applied torque ``s`` [s] into the period: held (``end``) or along the lag from ``start``."""
    if cfg["lag"] == 0.0:
        return end
    g = lag_fraction(cfg["lag"], cfg["dt"], s)
    return (start[0] + (end[0] - start[0]) * g, start[1] + (end[1] - start[1]) * g)


@kernel(inline="always")
def advance(cfg, p, omega, phase, x, torque_start, torque_end, t, t_end, force_start):
    """``(x, force_end)``: the joint state ``x`` advanced over the control period ``[t, t_end]`` by
    ``substeps`` classic RK4 steps (:func:`rk4_step`), with the torque held at ``torque_end`` (or,
    with a lag, following it from ``torque_start``: :func:`lag_fraction`) and the disturbance at every
    stage's time; ``force_start`` is the disturbance at ``t``, ``force_end`` the one at ``t_end``."""
    dc = arm_of(p, t)
    n = cfg["substeps"]
    h = cfg["dt"] / n
    f0 = force_start
    for k in range(n):
        t0 = t + k * h
        t1 = t_end if k == n - 1 else t0 + h
        fm = force_at(p, omega, phase, t0 + 0.5 * h)
        f1 = force_at(p, omega, phase, t1)
        u0 = _stage_torque(cfg, torque_start, torque_end, k * h)  # at k = 0: the start torque (g(0) = 0)
        um = _stage_torque(cfg, torque_start, torque_end, k * h + 0.5 * h)
        u1 = torque_end if k == n - 1 else _stage_torque(cfg, torque_start, torque_end, (k + 1) * h)
        x = rk4_step(cfg, dc, x, u0, um, u1, f0, fm, f1, h)
        f0 = f1
    return x, f0


@kernel(inline="always")
def in_bounds(cfg, x):
    """Whether ``x`` is finite and inside the declared bound (``|q_i| <= max_joint_angle``,
    ``|q'_i| <= max_joint_speed``); NaN is outside."""
    w, a = cfg["max_joint_speed"], cfg["max_joint_angle"]
    return abs(x.dq1) <= w and abs(x.dq2) <= w and abs(x.q1) <= a and abs(x.q2) <= a


@kernel(inline="always")
def filtered_difference(alpha, dt, memory, r, k, a, b, va, vb, first):
    """The velocity estimates of the two positions ``a``, ``b`` measured now: their backward differences
    over the period ``dt`` through a first-order low-pass, ``v = v + alpha ((p - p_last) / dt - v)``
    (:class:`~fsmc_gym.sim.scenario.SensorConfig` ``velocity_cutoff``). ``memory[r, k:k + 2]`` holds the
    last positions, ``memory[r, k + 2:k + 4]`` the estimates (indexed in place: a row view per call
    costs the batch driver its reference counts); at the ``first`` measurement they start at ``a``,
    ``b`` and the true velocities ``va``, ``vb`` (the filter settled)."""
    if first:
        memory[r, k], memory[r, k + 1], memory[r, k + 2], memory[r, k + 3] = a, b, va, vb
        return va, vb
    v1 = memory[r, k + 2] + alpha * ((a - memory[r, k]) / dt - memory[r, k + 2])
    v2 = memory[r, k + 3] + alpha * ((b - memory[r, k + 1]) / dt - memory[r, k + 3])
    memory[r, k], memory[r, k + 1], memory[r, k + 2], memory[r, k + 3] = a, b, v1, v2
    return v1, v2


@kernel(inline="always")
def measure(cfg, dc, x, task, draws, memory, r, first):
    """The measured ``(q1, q2, q1', q2', x, y, x', y')`` of the true joint state ``x`` and end-effector
    state ``task = (x, y, x', y')``, with the scenario's sensors: ``draws`` are standard normal draws
    (limited to :data:`NOISE_CLIP`), four for the joints first if they are noisy, then four for a noisy
    camera; the angles are then rounded to the encoders' counts (:func:`quantize`), if given; with a
    velocity filter (``velocity_alpha > 0``) every velocity is the :func:`filtered_difference` of its
    measured position (its state in row ``r`` of ``memory``, 8 numbers: the joints', then the camera's;
    ``first``: the episode's first measurement); ``from_joints`` measures ``X = FK(q_m)``, ``X' = J(q_m) q_m'``
    with the true arm's kinematics ``dc`` (a calibrated kinematic model)."""
    c = NOISE_CLIP
    q1, q2, dq1, dq2 = x
    px, py, vx, vy = task
    k = 0
    if cfg["joint_noise"]:
        sq, sdq = cfg["noise_q"], cfg["noise_dq"]
        q1, q2 = q1 + sq * _clip(draws[0], -c, c), q2 + sq * _clip(draws[1], -c, c)
        dq1, dq2 = dq1 + sdq * _clip(draws[2], -c, c), dq2 + sdq * _clip(draws[3], -c, c)
        k = 4
    if cfg["encoder_step"] > 0.0:  # the encoders' counts
        q1, q2 = quantize(q1, cfg["encoder_step"]), quantize(q2, cfg["encoder_step"])
    filtered = cfg["velocity_alpha"] > 0.0
    if filtered:
        dq1, dq2 = filtered_difference(cfg["velocity_alpha"], cfg["dt"], memory, r, 0, q1, q2, x.dq1, x.dq2, first)
    if cfg["from_joints"]:
        px, py, vx, vy, _ = task_state(dc, q1, q2, dq1, dq2)
    else:
        if cfg["camera_noise"]:
            sx, sdx = cfg["noise_x"], cfg["noise_dx"]
            px, py = px + sx * _clip(draws[k], -c, c), py + sx * _clip(draws[k + 1], -c, c)
            vx, vy = vx + sdx * _clip(draws[k + 2], -c, c), vy + sdx * _clip(draws[k + 3], -c, c)
        if filtered:
            vx, vy = filtered_difference(cfg["velocity_alpha"], cfg["dt"], memory, r, 4, px, py, task[2], task[3],
                                         first)
    return q1, q2, dq1, dq2, px, py, vx, vy


@kernel(inline="always")
def observe(cfg, p, s, draws, line, row):
    """Write the observation of the state ``s`` into ``row[:21]`` and its info into ``row[21:]``
    (:data:`INFO_FIELDS`); returns ``(sin q2, e_x, e_y)`` of the true state, for :func:`outcome`.

    The observation (:mod:`fsmc_gym.sim.observation`): the measured joints and end effector
    (:func:`measure`), seen ``delay`` steps late through the delay ``line`` ``(delay + 2, 8)``: rows
    ``0 .. delay`` the measurements (at step 0 the first fills them), row ``delay + 1`` the velocity
    filter's memory; the errors ``e = X_m - X_d``, ``e' = X_m' - X_d'`` (paper
    eq. 14), the reference now, the applied torque, the time. The info holds the true values."""
    dc = arm_of(p, s.t)
    x = JointState(s.q[0], s.q[1], s.dq[0], s.dq[1])
    px, py, vx, vy, sin_q2 = task_state(dc, x.q1, x.q2, x.dq1, x.dq2)
    rx, ry, rvx, rvy, rax, ray = reference_at(p.ref_kind, p.ref, s.t)
    rows = cfg["delay"] + 1
    m = measure(cfg, dc, x, (px, py, vx, vy), draws, line, rows, s.steps == 0)
    if cfg["delay"] > 0:
        for j in range(8):
            line[s.steps % rows, j] = m[j]
        if s.steps == 0:
            for k in range(rows):
                for j in range(8):
                    line[k, j] = m[j]
        old = line[(s.steps + 1) % rows]
        m = (old[0], old[1], old[2], old[3], old[4], old[5], old[6], old[7])
    u1, u2 = s.torque[0], s.torque[1]
    values = (m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[4] - rx, m[5] - ry, m[6] - rvx, m[7] - rvy,
              rx, ry, rvx, rvy, rax, ray, u1, u2, s.t)
    for j in range(OBS_SIZE):
        row[j] = values[j]
    true = (x.q1, x.q2, x.dq1, x.dq2, px, py, vx, vy, rx, ry, rvx, rvy, rax, ray, u1, u2, s.force[0], s.force[1])
    for j in range(INFO_SIZE):
        row[OBS_SIZE + j] = true[j]
    return sin_q2, px - rx, py - ry


@kernel(inline="always")
def outcome(cfg, bounded, finite, sin_q2, error_norm, torque_change_norm, steps):
    """``(code, tracking, chattering, reward, truncated)`` of a step.

    * termination ``code`` (:data:`TERMINATION_REASONS`), checks in this order: the new state not
      ``finite``, not ``bounded`` (:func:`in_bounds`), ``|sin q2| < min_abs_sin_q2``, ``|e| > max_error``;
    * ``tracking = exp(-|e| / error_scale)``, ``chattering = tanh(|du| / torque_rate_scale)``, ``reward
      = tracking_weight tracking - chattering_weight chattering - penalty [terminated]``;
    * ``truncated``: at the horizon (``steps >= max_steps``) and not terminated, or at the time limit.
    """
    if not bounded:
        code = STATE_BOUND if finite else STATE_NOT_FINITE
    elif abs(sin_q2) < cfg["min_abs_sin_q2"]:
        code = NEAR_SINGULARITY
    elif error_norm > cfg["max_error"]:
        code = LEFT_WORKSPACE
    else:
        code = NOT_TERMINATED
    tracking = math.exp(-error_norm / cfg["error_scale"])
    chattering = math.tanh(torque_change_norm / cfg["torque_rate_scale"])
    reward = cfg["tracking_weight"] * tracking - cfg["chattering_weight"] * chattering
    if code != NOT_TERMINATED:
        reward -= cfg["penalty"]
    truncated = (steps >= cfg["max_steps"] and code == NOT_TERMINATED) or steps >= cfg["time_limit"]
    return code, tracking, chattering, reward, truncated


@kernel(inline="always")
def settle(cfg, p, s, x_new, force, u1, u2, draws, line, row):
    """The second half of a step of the env in state ``s`` (a :data:`STATE` record or a :class:`State`,
    only read), after the backend moved the arm to ``x_new`` with the disturbance ``force`` at the
    period's end [N] and the torque ``(u1, u2)``: the joint limits (:func:`stop_at_limits`), the state
    bound (an env that would leave it ends with its last state inside), the observation and info into
    ``row`` (:func:`observe`), the outcome. Returns ``(new, reward, tracking, chattering, code,
    truncated, restored)``: ``new`` the :class:`State` after the step; ``restored``: its joints are not
    the backend's (kept, or stopped at a limit: a backend with a state of its own must be put to it)."""
    du1, du2 = u1 - s.torque[0], u2 - s.torque[1]
    steps = s.steps + 1
    x_new, stopped = stop_at_limits(cfg, x_new)
    bounded = in_bounds(cfg, x_new)
    finite = True
    q, dq = (s.q[0], s.q[1]), (s.dq[0], s.dq[1])
    if bounded:
        q, dq = (x_new.q1, x_new.q2), (x_new.dq1, x_new.dq2)
    else:
        finite = (math.isfinite(x_new.q1) and math.isfinite(x_new.q2) and math.isfinite(x_new.dq1)
                  and math.isfinite(x_new.dq2))
    new = State(q, dq, steps * cfg["dt"], steps, (u1, u2), (s.command[0], s.command[1]), (force[0], force[1]),
                s.clip_count)
    sin_q2, ex, ey = observe(cfg, p, new, draws, line, row)
    code, tracking, chattering, reward, truncated = outcome(cfg, bounded, finite, sin_q2, math.hypot(ex, ey),
                                                           math.hypot(du1, du2), steps)
    return new, reward, tracking, chattering, code, truncated, (not bounded) or stopped


@kernel(inline="always")
def begun(cfg, s, a1, a2):
    """The first half of a step of the env in state ``s`` (only read): the actuators (:func:`actuate`)
    give the command and the clip count. Returns ``(new, u1, u2, clipped)``: ``new`` the :class:`State`
    with them, ``(u1, u2)`` the torque applied at the period's end."""
    u1, u2, c1, c2, clipped = actuate(cfg, s, a1, a2)
    new = State((s.q[0], s.q[1]), (s.dq[0], s.dq[1]), s.t, s.steps, (s.torque[0], s.torque[1]), (c1, c2),
                (s.force[0], s.force[1]), s.clip_count + 1 if clipped else s.clip_count)
    return new, u1, u2, clipped


@kernel(inline="always")
def step_env(cfg, p, omega, phase, s, a1, a2, draws, line, row):
    """One step of one env on the analytic backend with the action ``(a1, a2)`` (finite): :func:`begun`,
    :func:`advance`, :func:`settle`. ``p`` and ``s``: its :data:`PARAMS` and :data:`STATE` as records or
    as :class:`Params` and :class:`State` (only read). Returns ``(new, (reward, tracking, chattering,
    code, truncated, clipped))`` and writes the observation and info into ``row``."""
    s, u1, u2, clipped = begun(cfg, s, a1, a2)
    x_new, force = advance(cfg, p, omega, phase, JointState(s.q[0], s.q[1], s.dq[0], s.dq[1]), s.torque, (u1, u2),
                           s.t, (s.steps + 1) * cfg["dt"], s.force)
    new, reward, tracking, chattering, code, truncated, _ = settle(cfg, p, s, x_new, force, u1, u2, draws, line, row)
    return new, (reward, tracking, chattering, code, truncated, clipped)


@kernel(inline="always")
def params_of(p):
    """The :class:`Params` of the :data:`PARAMS` record ``p``."""
    k, r = p["loaded"], p["ref"]
    return Params(p["L1"], p["L2"], p["a"], p["m22"], p["m11_0"], p["g1"], p["g2"], p["payload_time"],
                  (k[0], k[1], k[2], k[3], k[4], k[5], k[6]), p["ref_kind"],
                  (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]), (p["scale"][0], p["scale"][1]),
                  (p["window"][0], p["window"][1]), p["t_on"], p["t_off"])


@kernel(inline="always")
def state_of(s):
    """The :class:`State` of the :data:`STATE` record ``s``."""
    return State((s["q"][0], s["q"][1]), (s["dq"][0], s["dq"][1]), s["t"], s["steps"],
                 (s["torque"][0], s["torque"][1]), (s["command"][0], s["command"][1]), (s["force"][0], s["force"][1]),
                 s["clip_count"])


@kernel(inline="always")
def put(state, i, new):
    """Write the :class:`State` ``new`` into the :data:`STATE` record ``state[i]``."""
    s = state[i]
    s["q"][0], s["q"][1], s["dq"][0], s["dq"][1] = new.q[0], new.q[1], new.dq[0], new.dq[1]
    s["t"], s["steps"], s["clip_count"] = new.t, new.steps, new.clip_count
    s["torque"][0], s["torque"][1], s["command"][0], s["command"][1] = new.torque[0], new.torque[1], new.command[0], \
        new.command[1]
    s["force"][0], s["force"][1] = new.force[0], new.force[1]


@kernel
def conclude(config, params, state, i, x_new, force, u1, u2, draws, line, row):
    """:func:`settle` of env ``i``, its new state written into ``state[i]``. Returns ``(reward, tracking,
    chattering, code, truncated, restored)``. ``config``: the :data:`CONFIG` record as an array of one,
    and env ``i``'s rows of ``params`` and ``state`` (numba reads an array's type much faster than a
    record's)."""
    new, reward, tracking, chattering, code, truncated, restored = settle(config[0], params_of(params[i]),
                                                                          state_of(state[i]), x_new, force, u1, u2,
                                                                          draws, line, row)
    put(state, i, new)
    return reward, tracking, chattering, code, truncated, restored


@kernel
def begin(config, state, i, a1, a2):
    """:func:`begun` of env ``i``, its command and clip count written into ``state[i]``; returns
    ``(u1, u2, clipped)``, the torque applied at the period's end."""
    new, u1, u2, clipped = begun(config[0], state_of(state[i]), a1, a2)
    put(state, i, new)
    return u1, u2, clipped


@kernel(inline="always")
def transition(config, params, omega, phase, state, i, a1, a2, draws, line, row):
    """One step of env ``i`` with the action ``(a1, a2)`` (finite), on the analytic backend
    (:func:`step_env` on its records). Returns ``(reward, tracking, chattering, code, truncated,
    clipped)`` and writes the observation and info into ``row``."""
    new, r = step_env(config[0], params_of(params[i]), omega[i], phase[i], state_of(state[i]), a1, a2, draws, line,
                      row)
    put(state, i, new)
    return r


@kernel
def transition_all(config, params, omega, phase, state, actions, active, draws, lines, rows, out):
    """:func:`transition` of every ``active`` env, a compiled loop over the batch of records; the
    outcomes into ``out`` (:data:`OUTCOME` rows). ``config`` is the :data:`CONFIG` record as an array of
    one, as for every kernel called from Python. The vector env steps the same rules over columns
    instead (:mod:`fsmc_gym.sim.batch`); this loop is the single env's path over ``N`` records, and
    the reference the batch driver is tested against."""
    for i in range(state.shape[0]):
        if active[i]:
            r = transition(config, params, omega, phase, state, i, actions[i, 0], actions[i, 1], draws[i], lines[i],
                           rows[i])
            o = out[i]
            o["reward"], o["tracking"], o["chattering"], o["code"], o["truncated"], o["clipped"] = r


@kernel
def start(config, params, omega, phase, state, i, q1, q2, draws, line, row):
    """Start env ``i``'s episode (its :data:`PARAMS` row written) at rest at ``(q1, q2)``: time and torques
    zero, the disturbance at ``t = 0``; writes the first observation and info into ``row``."""
    cfg, p, s = config[0], params_of(params[i]), state[i]
    s["q"][0], s["q"][1], s["dq"][0], s["dq"][1] = q1, q2, 0.0, 0.0
    s["t"], s["steps"], s["clip_count"] = 0.0, 0, 0
    s["torque"][0], s["torque"][1], s["command"][0], s["command"][1] = 0.0, 0.0, 0.0, 0.0
    s["force"][0], s["force"][1] = force_at(p, omega[i], phase[i], 0.0)
    observe(cfg, p, state_of(s), draws, line, row)


# ------------------------------------------------------------------------------------ the arrays
ROW_SIZE = OBS_SIZE + INFO_SIZE
"""A step's row per env: the observation, then the info's pairs (:data:`INFO_FIELDS`)."""


class Core:
    """The arrays of ``n`` envs of one scenario and the entry points both envs adapt.

    ``rules`` is the scenario's :class:`~fsmc_gym.sim.episode.EpisodeRules`. Attributes: ``config``
    (the :data:`CONFIG` record), ``params``, ``omega``, ``phase`` (the :class:`Episode` arrays),
    ``state`` (:data:`STATE` rows), ``lines`` (the sensors' delay lines), ``true_arms`` and
    ``references`` (each env's episode, as objects), ``disturbance`` (the scenario's process, whose
    ``reset`` draws each episode's random parts).
    """

    def __init__(self, rules, n: int) -> None:
        self.rules, self.n = rules, int(n)
        self.config_array = np.array([rules.config()], dtype=CONFIG)
        """The :data:`CONFIG` record as an array of one, as the compiled entry points take it."""
        self.config = self.config_array[0]  # a view: a change (the vector env's time limit) is seen by both
        self.disturbance = rules.scenario.make_disturbance()
        k = self.disturbance.form().omega.shape[1]
        self.params = np.zeros(self.n, PARAMS)
        self.omega, self.phase = np.zeros((self.n, 2, k)), np.zeros((self.n, 2, k))
        self.state = np.zeros(self.n, STATE)
        self.lines = np.zeros((self.n, rules.delay + 2, 8))
        self.true_arms = [rules.scenario.true_arm] * self.n
        self.references = [rules.reference] * self.n

    @property
    def episode(self) -> Episode:
        return Episode(self.params, self.omega, self.phase)

    def set_episode(self, i: int, arm, reference, rng: np.random.Generator) -> None:
        """Env ``i``'s episode: the true ``arm`` on ``reference``, the disturbance's random parts drawn
        from ``rng``; :meth:`start` begins it."""
        self.disturbance.reset(rng)
        form = self.disturbance.form()
        p = self.params[i]
        p["L1"], p["L2"], p["a"], p["m22"], p["m11_0"], p["g1"], p["g2"] = arm.constants()
        payload = self.rules.scenario.payload
        p["payload_time"] = payload.time if payload.mass > 0.0 else math.inf
        p["loaded"] = payload.carrying(arm).constants() if payload.mass > 0.0 else arm.constants()
        p["ref_kind"], p["ref"] = reference.kind, reference.params()
        p["scale"], p["window"], p["t_on"], p["t_off"] = form.scale, form.window, form.t_on, form.t_off
        self.omega[i], self.phase[i] = form.omega, form.phase
        self.true_arms[i], self.references[i] = arm, reference

    def start(self, i: int, q: tuple, draws: np.ndarray, row: np.ndarray) -> None:
        """Begin env ``i``'s episode at rest at the joint angles ``q`` (:func:`start`): its first
        observation (noise ``draws``) and info into ``row``."""
        start(self.config_array, self.params, self.omega, self.phase, self.state, i, float(q[0]), float(q[1]), draws,
              self.lines[i], row)

    def step(self, actions: np.ndarray, active: np.ndarray, draws: np.ndarray) -> tuple:
        """:func:`transition_all`: ``(rows, outcomes)`` of a new ``(n, ROW_SIZE)`` block and :data:`OUTCOME`."""
        rows = np.empty((self.n, ROW_SIZE))
        out = np.zeros(self.n, OUTCOME)
        transition_all(self.config_array, self.params, self.omega, self.phase, self.state, actions, active, draws,
                       self.lines, rows, out)
        return rows, out
