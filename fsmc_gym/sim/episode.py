"""The scenario's episode rules that run in Python: spaces, the reset's draws and checks, the constants.

The compiled rules of a step live in :mod:`fsmc_gym.sim.functional`; :class:`EpisodeRules` gives them
their constants (:meth:`EpisodeRules.config`, a :data:`~fsmc_gym.sim.functional.CONFIG` record) and does
what a reset needs before any state changes: it validates the options
(:meth:`~EpisodeRules.reset_arm`), draws an episode from a generator (:meth:`~EpisodeRules.draw_episode`:
the true arm, the reference, the initial joint angles by inverse kinematics; :class:`ResetError`
before anything changed) and declares the spaces.

The declared observation space always contains the observation: its bounds come from the scenario
(the largest arm it can draw, the reference's largest values, the torque limit, the horizon, the
noise, which is limited to :data:`~fsmc_gym.sim.functional.NOISE_CLIP` standard deviations) and from the
state bound, and a step whose new state would leave the bound ends the episode (``"state_bound"``,
or ``"state_not_finite"``) with the last state inside it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from fsmc_gym.sim.functional import CONFIG, NOISE_CLIP
from fsmc_gym.sim.model import ArmParams, inverse_kinematics
from fsmc_gym.sim.observation import OBS_SIZE, OBS_SLICES
from fsmc_gym.sim.scenario import Scenario, ScenarioError
from fsmc_gym.sim.trajectories import RandomReference

__all__ = ["EpisodeRules", "MAX_JOINT_SPEED", "RESET_OPTIONS", "ResetError", "action_array"]

MAX_JOINT_SPEED = 100.0
"""rad/s: the declared bound of ``|q'_i|`` (about 950 rpm; the paper's task needs ~1 rad/s). A step
that would exceed it ends the episode (``"state_bound"``). It is not a scenario key."""

RESET_OPTIONS = frozenset({"true_arm"})


class ResetError(ValueError):
    """A reset cannot start the episode asked for; the env is left exactly as it was."""


def action_array(action: Any, shape: tuple, what: str = "action") -> np.ndarray:
    """``action`` as a float64 array of ``shape``, or ``ValueError`` before any state changes.

    Finiteness is the caller's check, the range ``[-1, 1]`` the actuators' (:func:`fsmc_gym.sim.functional.actuate`)."""
    if isinstance(action, np.ma.MaskedArray):
        raise ValueError(f"{what} is a masked array; give a plain array of {shape} numbers (a masked entry has no "
                         "torque to apply)")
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
        self.reward_config = sc.reward
        self.penalty = float(sc.reward.termination_penalty)
        term = sc.termination
        self.min_abs_sin_q2, self.max_error = float(term.min_abs_sin_q2), float(term.max_error)
        self.max_joint_speed = MAX_JOINT_SPEED
        self.max_joint_angle = 2.0 * math.pi + self.max_joint_speed * (sc.horizon + self.dt)
        sensors = self.sensors = sc.sensors
        self.noise = (sensors.x, sensors.dx)  # the task-space channels' standard deviations [m, m/s]
        self.from_joints = sensors.task_space == "from_joints"
        self.noise_width = 4 * sensors.joint_noise + 4 * sensors.camera_noise
        """Standard normal draws per observation: (q1, q2, q1', q2') if the joints are noisy, then
        (x, y, x', y') if a camera is noisy."""
        self.delay = sensors.delay
        cutoff = sensors.velocity_cutoff
        self.velocity_alpha = 1.0 - math.exp(-2.0 * math.pi * cutoff * self.dt) if cutoff else 0.0
        """The velocity filter's gain per period (0: velocities measured directly; SensorConfig)."""
        actuators = sc.actuators
        self.lag_decay = math.exp(-self.dt / actuators.lag) if actuators.lag else None
        self.rate_step = None if actuators.rate_limit is None else tuple(r * self.dt for r in actuators.rate_limit)
        self.random_reference = isinstance(self.reference, RandomReference)
        self._offset = np.asarray(sc.initial_offset, dtype=float)
        self.x0 = None if self.random_reference else self.start_point(self.reference)
        if self.x0 is not None and not sc.randomize:  # one start for every episode: refuse it now
            outside = self._outside_limits(self.initial_state(sc.true_arm, check_limits=False))
            if outside:
                raise ScenarioError(f"{sc.source}: joint_limits {outside}")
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
        (:meth:`fsmc_gym.sim.trajectories.RandomReference.draw`; nothing is drawn otherwise)."""
        return self.reference.draw(rng) if self.random_reference else self.reference

    def _outside_limits(self, state: tuple) -> str | None:
        """Why the start ``state`` lies outside the scenario's ``joint_limits`` (None: inside, or none):
        the env would jump the joint onto its stop in the first step."""
        limits = self.scenario.joint_limits
        for k, (lo, hi) in enumerate(limits or ()):
            if not lo <= state[k] <= hi:
                return (f"exclude the start: q{k + 1} = {state[k]:.6g} rad (the end effector at the reference's "
                        f"start, by inverse kinematics) is outside [{lo:g}, {hi:g}]")
        return None

    def initial_state(self, arm: ArmParams, reference=None, check_limits: bool = True) -> tuple:
        """``(q1, q2, 0, 0)``: the end effector at ``x0`` (the start of ``reference``, default the
        scenario's) by inverse kinematics of ``arm`` with the scenario's elbow, at rest;
        :class:`ResetError` if ``arm`` cannot reach it or (``check_limits``) the start lies outside the
        joint limits."""
        x0 = self.x0 if reference is None or reference is self.reference else self.start_point(reference)
        try:
            q = inverse_kinematics(arm, x0, elbow_up=self.scenario.elbow_up)
        except ValueError as exc:
            raise ResetError(f"reset: the true arm {arm} cannot put its end effector at the initial point "
                             f"{x0.tolist()} m ({exc}); the env is unchanged") from None
        state = float(q[0]), float(q[1]), 0.0, 0.0
        outside = self._outside_limits(state) if check_limits else None
        if outside:
            raise ResetError(f"reset: the scenario's joint_limits {outside}; the env is unchanged")
        return state

    # ------------------------------------------------------------- constants
    def config(self) -> np.record:
        """The :data:`~fsmc_gym.sim.functional.CONFIG` record of the scenario (what the compiled step reads)."""
        sc, sensors = self.scenario, self.sensors
        c = np.zeros(1, CONFIG)[0]
        c["dt"], c["substeps"], c["max_steps"] = self.dt, sc.substeps or 1, self.max_episode_steps
        c["time_limit"] = np.iinfo(np.int64).max
        c["umax"] = self.torque_limit
        c["rate_limited"] = self.rate_step is not None
        c["rate_step"] = self.rate_step if self.rate_step is not None else (math.inf, math.inf)
        c["lag"], c["lag_decay"] = sc.actuators.lag, self.lag_decay or 0.0
        c["max_joint_speed"], c["max_joint_angle"] = self.max_joint_speed, self.max_joint_angle
        c["min_abs_sin_q2"], c["max_error"] = self.min_abs_sin_q2, self.max_error
        r = self.reward_config
        c["tracking_weight"], c["chattering_weight"] = r.tracking_weight, r.chattering_weight
        c["error_scale"], c["torque_rate_scale"], c["penalty"] = r.error_scale, r.torque_rate_scale, self.penalty
        c["joint_noise"], c["noise_q"], c["noise_dq"] = sensors.joint_noise, sensors.q, sensors.dq
        c["camera_noise"], c["noise_x"], c["noise_dx"] = sensors.camera_noise, sensors.x, sensors.dx
        c["from_joints"], c["delay"] = self.from_joints, self.delay
        c["encoder_step"] = 2.0 * math.pi / sensors.encoder_counts if sensors.encoder_counts else 0.0
        c["velocity_alpha"] = self.velocity_alpha
        act = sc.actuators
        c["torque_step"] = act.torque_resolution
        c["frictional"], c["coulomb"], c["viscous"] = act.frictional, act.coulomb, act.viscous
        c["friction_speed"] = act.friction_speed
        c["stiction"], c["stribeck_speed"] = act.stiction, act.stribeck_speed
        c["limited"] = sc.joint_limits is not None
        if sc.joint_limits is not None:
            (lo1, hi1), (lo2, hi2) = sc.joint_limits
            c["q_min"], c["q_max"] = (lo1, lo2), (hi1, hi2)
        return c

    def draw_episode(self, rng: np.random.Generator, pinned: ArmParams | None) -> tuple:
        """``(arm, reference, q)``: an episode drawn from ``rng`` in this order: the true arm (``pinned``,
        or the scenario's with ``randomize``), the reference (if random), then the initial joint angles
        (:meth:`initial_state`); :class:`ResetError` if the arm cannot start there."""
        arm = pinned or self.scenario.sample_true_arm(rng)
        reference = self.episode_reference(rng)
        return arm, reference, self.initial_state(arm, reference)[:2]

    @staticmethod
    def _largest_reach(sc: Scenario) -> float:
        """``max (L1 + L2)`` over the true arms the scenario can draw [m]."""
        arm, width = sc.true_arm, sc.randomize
        return (float(np.max(arm.L1)) * (1.0 + width.get("L1", 0.0))
                + float(np.max(arm.L2)) * (1.0 + width.get("L2", 0.0)))

    def reference_bounds(self) -> np.ndarray:
        """``max |X_d|``, ``|X_d'|``, ``|X_d''|`` per axis at any time, shape ``(6,)``, in closed form
        (:meth:`~fsmc_gym.sim.trajectories.Circle.bounds`, or a random reference's bounds of every draw),
        with a relative margin of 1e-9 for rounding: the cost does not grow with the horizon."""
        return self.reference.bounds() * (1.0 + 1e-9) + 1e-12

    def _observation_space(self) -> spaces.Box:
        r, w = self.max_reach, self.max_joint_speed
        nx, ndx = (NOISE_CLIP * s for s in self.noise)
        nq, ndq = (NOISE_CLIP * s for s in (self.sensors.q, self.sensors.dq))
        if self.velocity_alpha:  # a filtered difference is a convex mix of differences of noisy, rounded positions
            step = 2.0 * math.pi / self.sensors.encoder_counts if self.sensors.encoder_counts else 0.0
            ndq, ndx = (2.0 * nq + step) / self.dt, 2.0 * nx / self.dt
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
