"""The episode's rules of ``TaskSpaceTwoLink-v0``, written once for the single and the vector env.

In the style of Gymnasium's functional envs (``gymnasium/envs/phys2d/pendulum.py``): the rules are
pure functions of the state, run on plain floats by :class:`~fsmc_gym.env.TaskSpaceTwoLinkEnv` (one
arm) and elementwise on numpy arrays by :class:`~fsmc_gym.vector_env.TaskSpaceTwoLinkVectorEnv`
(``N`` arms), through the ``xp`` namespace of :mod:`fsmc_gym.elementwise`. The two envs are thin
adapters: they hold the state, call a backend and these rules, and shape ``info``.

=================  ===========================================================================
rule               :class:`EpisodeRules` method
=================  ===========================================================================
reset              :meth:`~EpisodeRules.reset_arm` (options), :meth:`~EpisodeRules.initial_state`
                   (inverse kinematics of the true arm; :class:`ResetError` before any change)
action             :func:`action_array` (structure), :meth:`~EpisodeRules.torques` (clip, scale)
state bound        :meth:`~EpisodeRules.in_bounds` (finite, ``|q| <= q_max``, ``|q'| <= max_joint_speed``)
step outcome       :meth:`~EpisodeRules.outcome`: termination (order and codes of
                   :data:`TERMINATION_REASONS`), reward (terms of :func:`fsmc_gym.metrics.reward_terms`,
                   penalty), truncation (the scenario's horizon)
observation        :meth:`~EpisodeRules.observation` (the layout of :mod:`fsmc_gym.observation`),
                   :meth:`~EpisodeRules.measure` (the scenario's ``sensors``: noise on every channel,
                   the task-space source), :attr:`~EpisodeRules.delay`, :attr:`~EpisodeRules.observation_space`
actuators          :meth:`~EpisodeRules.actuate` (the scenario's ``actuators``: rate limit, then the
                   torque at the period's end through the lag)
reference          :meth:`~EpisodeRules.episode_reference` (a random reference's draw per episode)
=================  ===========================================================================

The declared observation space always contains the observation: its bounds come from the scenario
(the largest arm it can draw, the reference's values at every control instant, the torque limit,
the horizon, the noise, which is limited to :data:`NOISE_CLIP` standard deviations) and from the
state bound, and a step whose new state would leave the bound ends the episode
(``"state_bound"``, or ``"state_not_finite"``) with the last state inside it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from fsmc_gym.elementwise import FLOATS
from fsmc_gym.inline import inline
from fsmc_gym.metrics import reward_terms
from fsmc_gym.model import ArmParams, inverse_kinematics, task_state
from fsmc_gym.observation import OBS_SIZE, OBS_SLICES
from fsmc_gym.scenario import Scenario
from fsmc_gym.trajectories import RandomReference

__all__ = ["EpisodeRules", "LEFT_WORKSPACE", "MAX_JOINT_SPEED", "NEAR_SINGULARITY", "NOISE_CLIP", "NOT_TERMINATED",
           "RESET_OPTIONS", "ResetError", "STATE_BOUND", "STATE_NOT_FINITE", "TERMINATION_REASONS", "action_array"]

TERMINATION_REASONS = (None, "state_not_finite", "state_bound", "near_singularity", "left_workspace")
"""``info["termination_reason"]`` by code, in the order the checks take precedence (0: not terminated)."""
NOT_TERMINATED, STATE_NOT_FINITE, STATE_BOUND, NEAR_SINGULARITY, LEFT_WORKSPACE = range(5)

MAX_JOINT_SPEED = 100.0
"""rad/s: the declared bound of ``|q'_i|`` (about 950 rpm; the paper's task needs ~1 rad/s). A step
that would exceed it ends the episode (``"state_bound"``). It is not a scenario key."""

NOISE_CLIP = 8.0
"""Observation noise draws are limited to +-8 standard deviations (a draw beyond has probability
1e-15), so that the noisy channels stay inside their declared bounds."""

RESET_OPTIONS = frozenset({"true_arm"})


class ResetError(ValueError):
    """A reset cannot start the episode asked for; the env is left exactly as it was."""


def action_array(action: Any, shape: tuple, what: str = "action") -> np.ndarray:
    """``action`` as a float64 array of ``shape``, or ``ValueError`` before any state changes.

    Finiteness and the range ``[-1, 1]`` are :meth:`EpisodeRules.torques`' business."""
    if not (isinstance(action, np.ndarray) and action.dtype.kind == "f"):
        try:
            arr = np.asarray(action)
        except Exception as exc:  # ragged sequences and the like
            raise ValueError(f"{what} {action!r} is not a numeric array of shape {shape}: {exc}") from None
        if arr.dtype.kind not in "fiu":
            raise ValueError(f"{what} {action!r} is not numeric (dtype {arr.dtype}); expected {shape} floats in [-1, 1]")
        action = arr
    if action.shape != shape:
        raise ValueError(f"{what} has shape {action.shape}, expected {shape}")
    return action.astype(np.float64, copy=False)


class EpisodeRules:
    """The rules of one scenario's episodes (module docstring); every method is pure.

    Attributes: ``scenario``, ``reference``, ``dt`` [s], ``max_episode_steps``, ``torque_limit``
    [N m], ``max_joint_speed`` [rad/s], ``max_joint_angle`` [rad], ``x0`` (the initial end-effector
    point [m]), ``action_space``, ``observation_space``.
    """

    def __init__(self, scenario: Scenario) -> None:
        sc = self.scenario = scenario
        self.reference = sc.make_reference()
        self.dt = float(sc.control_period)
        self.max_episode_steps = int(sc.max_episode_steps)
        self.torque_limit = np.asarray(sc.torque_limit, dtype=float)
        self.umax = tuple(float(v) for v in sc.torque_limit)
        self.reward_config = sc.reward
        self.penalty = float(sc.reward.termination_penalty)
        term = sc.termination
        self.min_abs_sin_q2, self.max_error = float(term.min_abs_sin_q2), float(term.max_error)
        self.max_joint_speed = MAX_JOINT_SPEED
        self.max_joint_angle = 2.0 * math.pi + self.max_joint_speed * (sc.horizon + self.dt)
        sensors = self.sensors = sc.sensors
        self.noise = (sensors.x, sensors.dx)  # the task-space channels' standard deviations [m, m/s]
        self.measuring = sensors.active  # anything but the exact state in the observation
        self._joint_noise = (sensors.q, sensors.dq) if sensors.joint_noise else None
        self._camera_noise = self.noise if sensors.camera_noise else None
        self.from_joints = sensors.task_space == "from_joints"
        self.noise_width = 4 * (self._joint_noise is not None) + 4 * (self._camera_noise is not None)
        """Standard normal draws per observation: (q1, q2, q1', q2') if the joints are noisy, then
        (x, y, x', y') if a camera is noisy."""
        self.delay = sensors.delay
        actuators = sc.actuators
        self.actuated = actuators.active
        self.lag_decay = math.exp(-self.dt / actuators.lag) if actuators.lag else None
        self.rate_step = None if actuators.rate_limit is None else tuple(r * self.dt for r in actuators.rate_limit)
        self.random_reference = isinstance(self.reference, RandomReference)
        self._offset = np.asarray(sc.initial_offset, dtype=float)
        self.x0 = None if self.random_reference else self.start_point(self.reference)
        self.max_reach = 2.0 * self._largest_reach(sc)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = self._observation_space()

    # ------------------------------------------------------------------ reset
    def reset_arm(self, options: dict | None) -> ArmParams | None:
        """The pinned true arm of ``options`` (``{"true_arm": ArmParams}``), None if not pinned, or
        :class:`ResetError` for an unknown option, a wrong type or an arm the episode cannot start."""
        options = options or {}
        unknown = set(options) - RESET_OPTIONS
        if unknown:
            raise ResetError(f"reset: unknown option(s) {sorted(unknown)}; known: {sorted(RESET_OPTIONS)}")
        pinned = options.get("true_arm")
        if pinned is None:
            return None
        if not isinstance(pinned, ArmParams):
            raise ResetError(f"reset: options['true_arm'] must be an ArmParams, got {type(pinned).__name__} "
                             f"{pinned!r}; e.g. fsmc_gym.ArmParams(L1=1.0, L2=0.8, m1=10.0, m2=8.0, I1=0.002, I2=0.0016)")
        reach = float(pinned.L1) + float(pinned.L2)
        if reach > self.max_reach:
            raise ResetError(f"reset: options['true_arm'] reaches {reach:g} m, beyond the observation space's "
                             f"bound of {self.max_reach:g} m for this scenario; the env is unchanged")
        if not self.random_reference:  # (a random reference's start is drawn later, in the env's try)
            self.initial_state(pinned)  # fails now, before anything changed, if the arm cannot start
        return pinned

    def start_point(self, reference) -> np.ndarray:
        """``X_d(0) + initial_offset`` [m]: where the end effector starts."""
        return np.asarray(reference.at(0.0)[:2], dtype=float) + self._offset

    def episode_reference(self, rng: np.random.Generator):
        """The reference of one episode: the scenario's, or a draw from ``rng`` if it is random
        (:meth:`fsmc_gym.trajectories.RandomReference.draw`; nothing is drawn otherwise)."""
        return self.reference.draw(rng) if self.random_reference else self.reference

    def initial_state(self, arm: ArmParams, reference=None) -> tuple:
        """``(q1, q2, 0, 0)``: the end effector at ``x0`` (the start of ``reference``, default the
        scenario's) by inverse kinematics of ``arm`` with the scenario's elbow, at rest;
        :class:`ResetError` if ``arm`` cannot reach it."""
        x0 = self.x0 if reference is None or reference is self.reference else self.start_point(reference)
        try:
            q = inverse_kinematics(arm, x0, elbow_up=self.scenario.elbow_up)
        except ValueError as exc:
            raise ResetError(f"reset: the true arm {arm} cannot put its end effector at the initial point "
                             f"{x0.tolist()} m ({exc}); the env is unchanged") from None
        return float(q[0]), float(q[1]), 0.0, 0.0

    # ------------------------------------------------------------------ step
    def torques(self, a0, a1, xp=FLOATS) -> tuple:
        """``(u1, u2, clipped)``: ``u_i = clip(a_i, -1, 1) * torque_limit_i`` [N m] and whether an
        action was outside ``[-1, 1]`` (the caller has checked that the actions are finite)."""
        clipped = (abs(a0) > 1.0) | (abs(a1) > 1.0)
        return xp.clip(a0, -1.0, 1.0) * self.umax[0], xp.clip(a1, -1.0, 1.0) * self.umax[1], clipped

    def in_bounds(self, q1, q2, dq1, dq2):
        """Whether the state is finite and inside the declared bound (``|q_i| <= max_joint_angle``,
        ``|q'_i| <= max_joint_speed``); NaN is outside."""
        w, a = self.max_joint_speed, self.max_joint_angle
        return (abs(dq1) <= w) & (abs(dq2) <= w) & (abs(q1) <= a) & (abs(q2) <= a)

    @inline(reward_terms)
    def outcome(self, bounded, finite, sin_q2, error_norm, torque_change_norm, steps, xp=FLOATS) -> tuple:
        """``(code, tracking, chattering, reward, truncated)`` of a step.

        * termination ``code`` (:data:`TERMINATION_REASONS`), checks in this order: the new state not
          ``finite``, not ``bounded`` (:meth:`in_bounds`), ``|sin q2| < min_abs_sin_q2``,
          ``|e| > max_error``;
        * the reward terms of the env's docstring (:func:`fsmc_gym.metrics.reward_terms`) and the
          reward, the termination penalty included if ``code``;
        * ``truncated``: at the horizon (``steps >= max_episode_steps``) and not terminated.

        Run as a flat copy (:mod:`fsmc_gym.inline`: the reward terms without a call).
        """
        # the first check that fails gives the code; selections by 0/1 products of the checks (booleans
        # or boolean arrays), which cost no call on floats
        singular = abs(sin_q2) < self.min_abs_sin_q2
        inside = NEAR_SINGULARITY * singular + LEFT_WORKSPACE * (error_norm > self.max_error) * (1 - singular)
        code = inside * bounded + (STATE_NOT_FINITE + (STATE_BOUND - STATE_NOT_FINITE) * finite) * (1 - bounded)
        tracking, chattering, reward = reward_terms(error_norm, torque_change_norm, self.reward_config, xp.exp, xp.tanh)
        return (code, tracking, chattering, reward - self.penalty * (code != NOT_TERMINATED),
                (steps >= self.max_episode_steps) & (code == NOT_TERMINATED))

    def actuate(self, command, applied, u1, u2, xp=FLOATS) -> tuple:
        """``((c1, c2), (e1, e2))``: the actuators' command and the torque applied at the period's end
        for the clipped torques ``(u1, u2)`` (:meth:`torques`), given the last period's ``command`` and
        ``applied`` torque. In order: the change of the command is limited to ``rate_limit *
        control_period`` per joint, ``c = c_prev + clip(u - c_prev, -r dt, r dt)``; then the lag
        ``lag u' = c - u`` takes the torque from ``applied`` towards ``c``, ``e = c + (applied - c)
        exp(-dt / lag)`` (without a lag ``e = c``)."""
        c1, c2 = u1, u2
        if self.rate_step is not None:
            (p1, p2), (r1, r2) = command, self.rate_step
            c1, c2 = p1 + xp.clip(u1 - p1, -r1, r1), p2 + xp.clip(u2 - p2, -r2, r2)
        if self.lag_decay is None:
            return (c1, c2), (c1, c2)
        a1, a2 = applied
        decay = self.lag_decay
        return (c1, c2), (c1 + (a1 - c1) * decay, c2 + (a2 - c2) * decay)

    # ------------------------------------------------------------ observation
    def measure(self, q1, q2, dq1, dq2, x, y, vx, vy, draws, dc, xp=FLOATS) -> tuple:
        """The measured ``(q1, q2, q1', q2', x, y, x', y')`` of the true ones, with the scenario's
        ``sensors``: ``draws`` are :attr:`noise_width` standard normal draws (limited to
        :data:`NOISE_CLIP`), joint channels first; ``task_space: from_joints`` measures ``X = FK(q_m)``,
        ``X' = J(q_m) q_m'`` with the true arm's kinematics ``dc`` (a calibrated kinematic model;
        the nominal arm's would put a constant 10 cm error in ``X``), ``camera`` adds its own noise."""
        c = NOISE_CLIP
        k = 0
        if self._joint_noise is not None:
            sq, sdq = self._joint_noise
            q1, q2 = q1 + sq * xp.clip(draws[0], -c, c), q2 + sq * xp.clip(draws[1], -c, c)
            dq1, dq2 = dq1 + sdq * xp.clip(draws[2], -c, c), dq2 + sdq * xp.clip(draws[3], -c, c)
            k = 4
        if self.from_joints:
            x, y, vx, vy, _ = task_state(dc, q1, q2, dq1, dq2, xp)
        elif self._camera_noise is not None:
            sx, sdx = self._camera_noise
            x, y = x + sx * xp.clip(draws[k], -c, c), y + sx * xp.clip(draws[k + 1], -c, c)
            vx, vy = vx + sdx * xp.clip(draws[k + 2], -c, c), vy + sdx * xp.clip(draws[k + 3], -c, c)
        return q1, q2, dq1, dq2, x, y, vx, vy

    @staticmethod
    def observation(q1, q2, dq1, dq2, x, y, vx, vy, ref, u1, u2, t) -> tuple:
        """The observation's entries in :data:`~fsmc_gym.observation.OBS_FIELDS` order: the joint
        state, the measured ``X``, ``X'``, the errors ``e = X - X_d``, ``e' = X' - X_d'`` (paper
        eq. 14), the reference ``ref = (x_d, y_d, x_d', y_d', x_d'', y_d'')``, the torque, the time."""
        rx, ry, rvx, rvy, rax, ray = ref
        return (q1, q2, dq1, dq2, x, y, vx, vy, x - rx, y - ry, vx - rvx, vy - rvy,
                rx, ry, rvx, rvy, rax, ray, u1, u2, t)

    @staticmethod
    def _largest_reach(sc: Scenario) -> float:
        """``max (L1 + L2)`` over the true arms the scenario can draw [m]."""
        arm, width = sc.true_arm, sc.randomize
        return (float(np.max(arm.L1)) * (1.0 + width.get("L1", 0.0))
                + float(np.max(arm.L2)) * (1.0 + width.get("L2", 0.0)))

    def reference_bounds(self) -> np.ndarray:
        """``max_k |X_d(t_k)|``, ``|X_d'(t_k)|``, ``|X_d''(t_k)|`` per axis over every control instant
        ``t_k = k dt`` of the horizon (the only times observed), shape ``(6,)``, with a relative margin
        of 1e-9 for the rounding of the scalar and the batched evaluations (a random reference: the
        bounds of every draw at any time, :meth:`~fsmc_gym.trajectories.RandomReference.bounds`)."""
        if self.random_reference:
            return self.reference.bounds() * (1.0 + 1e-9) + 1e-12
        out = np.zeros(6)
        n = self.max_episode_steps + 1
        for start in range(0, n, 100_000):
            t = np.arange(start, min(n, start + 100_000)) * self.dt
            x, dx, ddx = self.reference.evaluate(t)
            out = np.maximum(out, np.abs(np.concatenate([x, dx, ddx], -1)).max(0))
        return out * (1.0 + 1e-9) + 1e-12

    def _observation_space(self) -> spaces.Box:
        r, w = self.max_reach, self.max_joint_speed
        nx, ndx = (NOISE_CLIP * s for s in self.noise)
        nq, ndq = (NOISE_CLIP * s for s in (self.sensors.q, self.sensors.dq))
        ref = self.reference_bounds()
        x_ref, dx_ref, ddx_ref = ref[0:2], ref[2:4], ref[4:6]
        v = 2.0 * r * (w + ndq)  # |X'| <= L1 |q1'| + L2 |q1' + q2'| <= 2 (L1 + L2) max |q_i'| (measured ones too)
        high = np.empty(OBS_SIZE)
        for name, bound in {"q": self.max_joint_angle + nq, "dq": w + ndq, "x": r + nx, "dx": v + ndx,
                            "e": r + nx + x_ref,
                            "de": v + ndx + dx_ref, "x_ref": x_ref, "dx_ref": dx_ref, "ddx_ref": ddx_ref,
                            "torque": self.torque_limit}.items():
            high[OBS_SLICES[name]] = bound
        high[OBS_SLICES["t"]] = self.max_episode_steps * self.dt * (1.0 + 1e-12)
        low = -high
        low[OBS_SLICES["t"]] = 0.0
        return spaces.Box(low, high, dtype=np.float64)
