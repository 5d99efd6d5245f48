"""``TaskSpaceTwoLink-v0``: task-space tracking with an uncertain two-link planar arm."""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from math import isfinite
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import EnvSpec
from gymnasium.error import ResetNeeded

from fsmc_gym.sim.backends import make_backend
from fsmc_gym.sim.episode import RESET_OPTIONS, EpisodeRules, action_array
from fsmc_gym.sim.functional import (INFO_FIELDS, ROW_SIZE, TERMINATION_REASONS, Core, JointState, begin, conclude,
                                 transition)
from fsmc_gym.sim.observation import OBS_SIZE
from fsmc_gym.envs.rendering import ArmRenderer, render_rate, steps_per_frame
from fsmc_gym.sim.scenario import Scenario, load_scenario

__all__ = ["INFO_FIELDS", "RESET_OPTIONS", "TaskSpaceTwoLinkEnv"]

_NO_DRAWS = np.zeros(0)


class TaskSpaceTwoLinkEnv(gym.Env):
    r"""Track a reference path with the end effector of an uncertain two-link planar arm.

    ## Description

    The arm of the paper (Table 1): two links with point masses at their distal ends, joint
    torques as inputs, a task-space disturbance ``T_dx = [4 sin t, 4 sin t]`` N (docs/design.md, erratum E6), and a
    nominal model that differs from the true one (lengths +10 % / +12.5 %, masses -5 % / -6.25 %).
    The agent must make the end effector ``X`` follow ``X_d(t)`` (a 0.2 m circle at 1 rad/s in the
    paper scenario) with small error and without chattering torques. The true arm is simulated by the
    ``analytic`` backend (exact dynamics, RK4, paper eq. 1-4) or by ``pymunk``.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: normalized joint torques; the commanded torque is
    ``u_i = clip(a_i, -1, 1) * torque_limit_i`` [N m], held over the control period (zero-order
    hold). Actions outside ``[-1, 1]`` are clipped and counted in ``info["action_clipped"]``.
    With the scenario's ``actuators`` the command then goes, in this order, through a torque-rate
    limit (its change per period at most ``rate_limit * control_period`` per joint) and a first-order
    lag (``lag u' = u_cmd - u``), which both backends integrate within the period (the analytic one
    at every Runge-Kutta stage's time, exactly; pymunk at every substep); the observation's and
    info's ``torque`` and the reward's torque change are then the applied torque at the period's end.

    ## Observation Space

    ``Box(low, high, (21,), float64)`` whose bounds come from the scenario and always contain the
    observation (:mod:`fsmc_gym.sim.episode`): ``q`` and ``dq`` the state bound (``|q'_i| <=
    max_joint_speed``, 100 rad/s), ``x``, ``dx``, ``e``, ``de`` twice the largest arm's reach, the
    velocities it gives and the noise (limited to 8 standard deviations), the reference's entries their
    largest values at the control instants of the horizon, torque the torque limit, t ``[0, horizon]``;
    unpack it by name with
    :func:`fsmc_gym.unpack`:

    | index | name      | unit   | meaning                                         |
    |-------|-----------|--------|-------------------------------------------------|
    | 0-1   | q         | rad    | joint angles (q2 relative to link 1)            |
    | 2-3   | dq        | rad/s  | joint velocities                                |
    | 4-5   | x         | m      | measured end-effector position X                |
    | 6-7   | dx        | m/s    | measured end-effector velocity X'               |
    | 8-9   | e         | m      | tracking error e = X - X_d                      |
    | 10-11 | de        | m/s    | e' = X' - X_d'                                  |
    | 12-13 | x_ref     | m      | X_d(t)                                          |
    | 14-15 | dx_ref    | m/s    | X_d'(t)                                         |
    | 16-17 | ddx_ref   | m/s^2  | X_d''(t)                                        |
    | 18-19 | torque    | N m    | torque applied over the previous period         |
    | 20    | t         | s      | time since reset                                |

    ``q``, ``dq``, ``x``, ``dx`` are what the sensors measure (the scenario's ``sensors``): exact by
    default; with noise, each channel gets Gaussian noise of its own standard deviation (limited to 8
    of them), drawn from ``env.np_random`` at every observation (``q``, ``dq`` first, then a camera's
    ``x``, ``dx``); ``task_space: from_joints`` measures ``x = FK(q_m)``, ``dx = J(q_m) dq_m`` from the
    measured joints with the true arm's kinematics (a calibrated kinematic model); with ``delay: k``
    the observation at step ``n`` shows the measurement of step ``n - k`` (the first one repeated
    until then). ``e = x - x_ref`` and ``de = dx - dx_ref`` are computed from the measured ``x``,
    ``dx`` and the current reference. With ``sensors: {encoder_counts: n}`` the measured angles are
    rounded to the encoders' counts (``2 pi / n``); with ``sensors: {velocity_cutoff: f}`` no velocity is
    measured: each is the backward difference of its measured position through a first-order low-pass
    at ``f`` Hz, with the filter's lag and the positions' noise. ``torque`` is the torque applied at the end of the previous
    period: the command itself, or with ``actuators`` the actuator's state (see Action Space).
    ``info`` holds the noise-free values.

    ## Info

    Every key, at reset and at every step (the vector env batches them with ``_key`` masks):

    * ``t`` [s]: time since reset;
    * ``q`` [rad], ``dq`` [rad/s]: the true joint state (not the measured one);
    * ``x`` [m], ``dx`` [m/s]: the true end-effector position and velocity (``FK(q)``, ``J(q) q'``);
    * ``x_ref``, ``dx_ref``, ``ddx_ref`` [m, m/s, m/s^2]: the reference now;
    * ``torque`` [N m]: the torque applied at the end of the last period (as the observation);
    * ``disturbance`` [N]: the task-space disturbance force ``T_dx`` now;
    * ``reward_terms``: ``{"tracking", "chattering"}``, the reward's terms of the step (0 at reset);
    * ``action_clipped`` (bool): the step's action was outside ``[-1, 1]``; ``clip_count``: how many
      steps of the episode were;
    * ``termination_reason`` (only when terminated): see Episode End.

    ## Rewards

    With ``e`` the true tracking error and ``du = u_k - u_{k-1}`` the change of the applied torque
    (the observation's ``torque``) over the step::

        tracking   = exp(-|e| / error_scale)                    in (0, 1]
        chattering = tanh(|du| / torque_rate_scale)             in [0, 1)
        reward     = tracking_weight * tracking - chattering_weight * chattering
                     - termination_penalty * [terminated]

    Defaults (``scenario.reward``): weights 1 and 0.1, ``error_scale`` 1 mm, ``torque_rate_scale``
    300 N m per step, ``termination_penalty`` 10. Both terms are in ``info["reward_terms"]``.

    ## Starting State

    End effector at ``X_d(0) + initial_offset`` (paper: +1 cm, -1 cm) by inverse kinematics of the
    true arm with ``q2`` in ``(0, pi)`` (``elbow_up``); zero joint velocity; previous torque (and
    command) zero. Drawn from ``env.np_random`` at each reset, in this order: the true arm (with
    ``randomize``), the reference (``reference: {type: random, ...}``; ``env.reference`` is the
    episode's), the disturbance's random parts.

    ## Episode End

    Terminated, with ``info["termination_reason"]``, checked in this order: the new state is not
    finite (``"state_not_finite"``) or outside the state bound, ``|q'_i| > max_joint_speed`` or
    ``|q_i| > 2 pi + max_joint_speed * horizon`` (``"state_bound"``; in both cases the observation keeps
    the last state inside the bound), ``|sin q2|`` falls below ``termination.min_abs_sin_q2``
    (``"near_singularity"``), the end effector is more than ``termination.max_error`` from the
    reference (``"left_workspace"``). Truncated at the horizon: ``max_episode_steps = horizon /
    control_period`` (10 000 in the paper scenario). The env truncates by itself, so the registered spec
    carries no step limit and ``gym.make`` adds no ``TimeLimit`` (a longer horizon is never cut short);
    the env's ``spec.max_episode_steps`` reports its scenario's limit, for wrappers that read it.

    ## Arguments

    ``gym.make("TaskSpaceTwoLink-v0", scenario=None, backend="analytic", render_mode=None, **overrides)``

    * ``scenario``: a :class:`~fsmc_gym.Scenario`, a YAML path, a name in ``configs/scenarios`` or a
      dict; default the paper scenario. Keyword ``overrides`` replace top-level scenario keys.
    * ``backend``: ``"analytic"`` or ``"pymunk"``.
    * ``render_mode``: ``"rgb_array"``, ``"rgb_array_list"`` or ``"human"`` (needs pygame); see Rendering.

    ``reset(seed=..., options={"true_arm": ArmParams})`` may pin the true arm of one episode.

    ## Rendering

    Real time by a documented frame skip (:mod:`fsmc_gym.envs.rendering`): the env draws a frame at reset
    and at every ``render_every``-th step (20 at the 1 ms step) and declares
    ``metadata["render_fps"] = 1 / (render_every * dt)`` (50; ``1 / dt`` in ``"rgb_array"`` mode), so
    ``frames / render_fps`` is the simulated time.

    * ``"rgb_array_list"``: ``render()`` returns the frames drawn since the last call (or reset).
      ``RecordVideo(gym.make(..., render_mode="rgb_array_list"), folder)`` writes a 10 s video of a 10 s
      episode from 501 frames (the 19 steps between frames give an empty list, which RecordVideo
      skips with a one-time warning).
    * ``"human"``: the window is updated at those frames, paced at ``render_fps``: real time.
    * ``"rgb_array"``: ``render()`` draws the current state whenever called. ``RecordVideo`` calls it
      after every step, so this mode declares ``render_fps = 1 / dt`` (1000): a 1 s episode is a 1 s
      video of 1001 frames. ``"rgb_array_list"`` gives the same video from 51 frames.

    The frame: the reference path and the trace, the arm, a legend, the time, ``|e|`` and a magnified
    error inset; set ``env.unwrapped.agent_name = "fsmc"`` to show an agent's name.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array", "rgb_array_list"], "render_fps": 50}
    _spec: EnvSpec | None = None

    def __init__(self, scenario: Scenario | str | dict | None = None, backend: str = "analytic",
                 render_mode: str | None = None, **overrides: Any) -> None:
        self.scenario = sc = load_scenario(scenario, **overrides)
        act = sc.actuators
        self.backend = make_backend(backend, sc.substeps, lag=act.lag,
                                    friction=act.friction if act.frictional else None)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.rules = rules = EpisodeRules(sc)
        self.core = Core(rules, 1)
        self.reference, self.true_arm = rules.reference, sc.true_arm
        self.dt, self.max_episode_steps, self.torque_limit = rules.dt, rules.max_episode_steps, rules.torque_limit
        self.action_space, self.observation_space = rules.action_space, rules.observation_space
        self._ready = False  # a reset has succeeded
        self._row = np.zeros(ROW_SIZE)
        self._renderer = None
        self._trace: deque = deque(maxlen=4000)
        #: the real-time frame rule: one frame every render_every steps, at metadata["render_fps"]
        self.render_every = steps_per_frame(self.dt)
        self.metadata = {**type(self).metadata, "render_fps": render_rate(self.dt, self.render_every, render_mode)}
        self._frames: list = []  # "rgb_array_list": the frames drawn since the last render()
        #: shown in the rendered frame when set, e.g. env.unwrapped.agent_name = "fsmc"
        self.agent_name: str | None = None

    @property
    def disturbance(self):
        """The scenario's disturbance process, with the random parts of the current episode."""
        return self.core.disturbance

    @property
    def spec(self) -> EnvSpec | None:
        """The registered spec with this scenario's own step limit (``horizon / control_period``)."""
        spec = self._spec
        if spec is not None and spec.max_episode_steps != self.max_episode_steps:
            spec = self._spec = dataclasses.replace(spec, max_episode_steps=self.max_episode_steps)
        return spec

    @spec.setter
    def spec(self, value: EnvSpec | None) -> None:
        self._spec = value

    # ---------------------------------------------------------------- episode
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode (see Starting State). Atomic: a bad option or a true arm that cannot start
        raises :class:`~fsmc_gym.sim.episode.ResetError` and leaves the env, its generator included,
        exactly as it was (the previous episode goes on)."""
        rules, core = self.rules, self.core
        pinned = rules.reset_arm(options)  # bad options fail here, before anything changes
        saved = (self._np_random, self._np_random_seed,
                 None if self._np_random is None else self._np_random.bit_generator.state)
        super().reset(seed=seed)
        try:
            arm, reference, q = rules.draw_episode(self.np_random, pinned)
        except BaseException:  # put the generator back as it was
            self._np_random, self._np_random_seed = saved[0], saved[1]
            if saved[2] is not None:
                saved[0].bit_generator.state = saved[2]
            raise
        core.set_episode(0, arm, reference, self.np_random)
        row = self._row = np.empty(ROW_SIZE)
        core.start(0, q, self._draws(), row)
        self.true_arm, self.reference = arm, reference
        if rules.random_reference and self._renderer is not None:  # another path: draw it anew
            self.close()
        if not self.backend.compiled:  # the arm as the first step sees it: a payload taken at time 0 is on
            self.backend.reset(self.scenario.payload.arm_at(arm, 0.0), (q[0], q[1], 0.0, 0.0))
        self._ready = True
        self._trace.clear()
        self._frames = []
        return self._outputs(row, 0.0, 0.0, False, 0)

    def step(self, action):
        if not self._ready:
            raise ResetNeeded("call reset() (successfully) before step()")
        if type(action) is np.ndarray and action.shape == (2,) and action.dtype.kind == "f":
            a0, a1 = action.tolist()
        else:
            a0, a1 = action_array(action, (2,)).tolist()
        if not (isfinite(a0) and isfinite(a1)):
            raise ValueError(f"action {[a0, a1]} is not finite; the env's state is unchanged")
        core, row = self.core, np.empty(ROW_SIZE)
        if self.backend.compiled:
            reward, tracking, chattering, code, truncated, clipped = transition(
                core.config_array, core.params, core.omega, core.phase, core.state, 0, a0, a1, self._draws(), core.lines[0],
                row)
        else:
            reward, tracking, chattering, code, truncated, clipped = self._step_backend(a0, a1, row)
        self._row = row
        obs, info = self._outputs(row, tracking, chattering, clipped, code)
        return obs, float(reward), code != 0, bool(truncated), info  # plain types when the kernels run as Python

    # -------------------------------------------------------------- internals
    def _draws(self) -> np.ndarray:
        """This observation's standard normal draws from ``np_random`` (``noise_width`` of them)."""
        width = self.rules.noise_width
        return self.np_random.normal(size=width) if width else _NO_DRAWS

    def _step_backend(self, a0: float, a1: float, row: np.ndarray) -> tuple:
        """A step on a backend of its own (pymunk): the compiled rules before and after its ``advance``."""
        core, backend = self.core, self.backend
        s = core.state[0]
        u1, u2, clipped = begin(core.config_array, core.state, 0, a0, a1)
        t, t_end = float(s["t"]), (int(s["steps"]) + 1) * self.dt
        disturbance = self.core.disturbance
        try:
            x = JointState(*backend.advance((u1, u2), t, self.dt, disturbance, tuple(s["force"]), t_end))
        except (ArithmeticError, ValueError):  # math.cos(inf) and the like: the state blew up
            x = JointState(math.nan, math.nan, math.nan, math.nan)
        outcome = conclude(core.config_array, core.params, core.state, 0, x, disturbance(t_end), u1, u2, self._draws(),
                           core.lines[0], row)
        payload = self.scenario.payload
        picked_up = payload.carried_at(t_end) and not payload.carried_at(t)
        if outcome[5] or picked_up:  # the state is not the backend's (kept, stopped) or the arm changed
            backend.reset(payload.arm_at(self.true_arm, t_end), (*s["q"], *s["dq"]), (u1, u2))
        return (*outcome[:5], clipped)

    def _outputs(self, row: np.ndarray, tracking: float, chattering: float, clipped: bool, code: int) -> tuple:
        """``(observation, info)`` of the step's row: views of one new array, none shared with an
        earlier step's."""
        q, dq, x, dx, x_ref, dx_ref, ddx_ref, torque, disturbance = row[OBS_SIZE:].reshape(len(INFO_FIELDS), 2)
        info = {"t": row[OBS_SIZE - 1], "q": q, "dq": dq, "x": x, "dx": dx, "x_ref": x_ref, "dx_ref": dx_ref,
                "ddx_ref": ddx_ref, "torque": torque, "disturbance": disturbance,
                "reward_terms": {"tracking": tracking, "chattering": chattering},
                "action_clipped": clipped, "clip_count": int(self.core.state["clip_count"][0])}
        if code:
            info["termination_reason"] = TERMINATION_REASONS[int(code)]
        if self.render_mode is not None:
            self._trace.append((x[0], x[1]))
            self._render_frame_if_due()
        return row[:OBS_SIZE], info

    # -------------------------------------------------------------- rendering
    def render(self):  # pragma: no mutate block (drawing: see tests/MUTANTS.md)
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self.render_mode == "rgb_array_list":
            frames, self._frames = self._frames, []
            return frames
        return self._draw()

    def _render_frame_if_due(self) -> None:  # pragma: no mutate block (drawing: see tests/MUTANTS.md)
        """The real-time frame rule: at reset and every ``render_every``-th step, ``"human"`` shows a
        frame and ``"rgb_array_list"`` keeps one (``"rgb_array"`` draws only when asked)."""
        if self.render_mode in ("human", "rgb_array_list") and self.core.state[0]["steps"] % self.render_every == 0:
            frame = self._draw()
            if self.render_mode == "rgb_array_list":
                self._frames.append(frame)

    def _draw(self):  # pragma: no mutate block (drawing: see tests/MUTANTS.md)
        if self._renderer is None:  # pygame is imported here, by the renderer (the optional render extra)
            t = np.linspace(0.0, self.scenario.horizon, 1000)
            path = self.reference.evaluate(t)[0]
            mode = "human" if self.render_mode == "human" else "rgb_array"
            self._renderer = ArmRenderer(mode, float(self.true_arm.L1), float(self.true_arm.L2), path,
                                         fps=self.metadata["render_fps"])
        trace = np.asarray(self._trace) if self._trace else np.zeros((0, 2))
        row = self._row
        true_x, x_ref = row[OBS_SIZE + 4:OBS_SIZE + 6], row[OBS_SIZE + 8:OBS_SIZE + 10]
        error = tuple(true_x - x_ref) if self._ready else None  # before the first reset: no error shown
        return self._renderer.draw(row[0:2], trace, row[12:14], t=float(row[OBS_SIZE - 1]), error=error,
                                   agent_name=self.agent_name)

    def close(self) -> None:  # pragma: no mutate block (drawing: see tests/MUTANTS.md)
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
