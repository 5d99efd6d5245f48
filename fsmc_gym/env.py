"""``TaskSpaceTwoLink-v0``: task-space tracking with an uncertain two-link planar arm."""

from __future__ import annotations

import math
from collections import deque
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from fsmc_gym.backends import make_backend
from fsmc_gym.metrics import reward_terms
from fsmc_gym.model import ArmParams, inverse_kinematics, kinematics_scalar
from fsmc_gym.observation import OBS_SIZE, OBS_SLICES
from fsmc_gym.rendering import ArmRenderer, frame_rate, steps_per_frame
from fsmc_gym.scenario import Scenario, load_scenario

RESET_OPTIONS = frozenset({"true_arm"})


class TaskSpaceTwoLinkEnv(gym.Env):
    r"""Track a reference path with the end effector of an uncertain two-link planar arm.

    ## Description

    The arm of the paper (Table 1): two links with point masses at their distal ends, joint
    torques as inputs, a task-space disturbance ``T_dx = [4 sin t, 4 sin t]`` N (DESIGN E6), and a
    nominal model that differs from the true one (lengths +10 % / +12.5 %, masses -5 % / -6.25 %).
    The agent must make the end effector ``X`` follow ``X_d(t)`` (a 0.2 m circle at 1 rad/s in the
    paper scenario) with small error and without chattering torques. The true arm is simulated by the
    ``analytic`` backend (exact dynamics, RK4, paper eq. 1-4) or by ``pymunk``.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: normalized joint torques; the applied torque is
    ``u_i = clip(a_i, -1, 1) * torque_limit_i`` [N m], held over the control period (zero-order
    hold). Actions outside ``[-1, 1]`` are clipped and counted in ``info["action_clipped"]``.

    ## Observation Space

    ``Box(low, high, (21,), float64)`` with finite bounds wide enough for any state reached before the
    episode ends (torque: the torque limit; t: [0, horizon]); unpack it by name with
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

    ``x`` and ``dx`` (and so ``e``, ``de``) carry the scenario's ``observation_noise``; ``info``
    holds the noise-free values.

    ## Rewards

    With ``e`` the true tracking error and ``du = u_k - u_{k-1}`` the torque change of the step::

        tracking   = exp(-|e| / error_scale)                    in (0, 1]
        chattering = tanh(|du| / torque_rate_scale)             in [0, 1)
        reward     = tracking_weight * tracking - chattering_weight * chattering
                     - termination_penalty * [terminated]

    Defaults (``scenario.reward``): weights 1 and 0.1, ``error_scale`` 5 mm, ``torque_rate_scale``
    10 N m per step, ``termination_penalty`` 10. Both terms are in ``info["reward_terms"]``.

    ## Starting State

    End effector at ``X_d(0) + initial_offset`` (paper: +1 cm, -1 cm) by inverse kinematics of the
    true arm with ``q2`` in ``(0, pi)`` (``elbow_up``); zero joint velocity; previous torque zero.
    With ``randomize`` set, the true arm is drawn from ``env.np_random`` at each reset.

    ## Episode End

    Terminated, with ``info["termination_reason"]``, when the state stops being finite
    (``"state_not_finite"``; the observation keeps the last finite state), when ``|sin q2|`` falls
    below ``termination.min_abs_sin_q2`` (``"near_singularity"``) or when the end effector is more
    than ``termination.max_error`` from the reference (``"left_workspace"``). Truncated at the
    horizon: ``max_episode_steps = horizon / control_period`` (10 000 in the paper scenario).

    ## Arguments

    ``gym.make("TaskSpaceTwoLink-v0", scenario=None, backend="analytic", render_mode=None, **overrides)``

    * ``scenario``: a :class:`~fsmc_gym.Scenario`, a YAML path, a name in ``configs/scenarios`` or a
      dict; default the paper scenario. Keyword ``overrides`` replace top-level scenario keys.
    * ``backend``: ``"analytic"`` or ``"pymunk"``.
    * ``render_mode``: ``"rgb_array"``, ``"rgb_array_list"`` or ``"human"`` (needs pygame); see Rendering.

    ``reset(seed=..., options={"true_arm": ArmParams})`` may pin the true arm of one episode.

    ## Rendering

    Real time by a documented frame skip (:mod:`fsmc_gym.rendering`): the env draws a frame at reset
    and at every ``render_every``-th step (20 at the 1 ms step) and declares
    ``metadata["render_fps"] = 1 / (render_every * dt)`` (50), so ``frames / render_fps`` is the
    simulated time.

    * ``"rgb_array_list"``: ``render()`` returns the frames drawn since the last call (or reset).
      ``RecordVideo(gym.make(..., render_mode="rgb_array_list"), folder)`` writes a 10 s video of a 10 s
      episode from 501 frames (the 19 steps between frames give an empty list, which RecordVideo
      skips with a one-time warning).
    * ``"human"``: the window is updated at those frames, paced at ``render_fps``: real time.
    * ``"rgb_array"``: ``render()`` draws the current state whenever called. Called after every step
      (as ``RecordVideo`` does in this mode) it gives 1000 frames per second, 20x slow motion at
      ``render_fps``; call it every ``render_every`` steps, or use ``"rgb_array_list"``.

    The frame: the reference path and the trace, the arm, a legend, the time, ``|e|`` and a magnified
    error inset; set ``env.unwrapped.agent_name = "fsmc"`` to show an agent's name.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array", "rgb_array_list"], "render_fps": 50}

    def __init__(self, scenario: Scenario | str | dict | None = None, backend: str = "analytic",
                 render_mode: str | None = None, **overrides: Any) -> None:
        self.scenario = load_scenario(scenario, **overrides)
        sc = self.scenario
        self.backend = make_backend(backend, sc.substeps)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.reference = sc.make_reference()
        self.disturbance = sc.make_disturbance()
        self.dt = float(sc.control_period)
        self.max_episode_steps = sc.max_episode_steps
        self.torque_limit = np.asarray(sc.torque_limit, dtype=float)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = self._observation_space()
        self._umax = tuple(float(v) for v in sc.torque_limit)
        self._reward = sc.reward
        term = sc.termination
        self._term_consts = (term.min_abs_sin_q2, term.max_error)
        self._noise = (float(sc.observation_noise.get("x", 0.0)), float(sc.observation_noise.get("dx", 0.0)))
        self.true_arm = sc.true_arm
        self._pf = self.true_arm.floats()
        self._t = 0.0
        self._steps = 0
        self._u = (0.0, 0.0)
        self._clip_count = 0
        self._obs = np.zeros(OBS_SIZE)
        self._renderer = None
        self._trace: deque = deque(maxlen=4000)
        #: the real-time frame rule: one frame every render_every steps, at metadata["render_fps"]
        self.render_every = steps_per_frame(self.dt)
        self.metadata = {**type(self).metadata, "render_fps": frame_rate(self.dt, self.render_every)}
        self._frames: list = []  # "rgb_array_list": the frames drawn since the last render()
        #: shown in the rendered frame when set, e.g. env.unwrapped.agent_name = "fsmc"
        self.agent_name: str | None = None

    def _observation_space(self) -> spaces.Box:
        """Finite bounds wide enough for any state the episode can reach before it ends."""
        sc = self.scenario
        reach = 2.0 * float(np.max(sc.true_arm.L1) + np.max(sc.true_arm.L2)) * (1 + max(sc.randomize.values(), default=0))
        bounds = {"q": 1e4, "dq": 1e4, "x": reach, "dx": 1e4, "e": 2 * reach, "de": 1e4,
                  "x_ref": reach, "dx_ref": 1e4, "ddx_ref": 1e4}
        high = np.empty(OBS_SIZE)
        for name, bound in bounds.items():
            high[OBS_SLICES[name]] = bound
        high[OBS_SLICES["torque"]] = self.torque_limit
        high[OBS_SLICES["t"]] = sc.horizon + sc.control_period
        low = -high
        low[OBS_SLICES["t"]] = 0.0
        return spaces.Box(low, high, dtype=np.float64)

    # ---------------------------------------------------------------- episode
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - RESET_OPTIONS
        if unknown:
            raise ValueError(f"reset: unknown option(s) {sorted(unknown)}; known: {sorted(RESET_OPTIONS)}")
        sc = self.scenario
        pinned = options.get("true_arm")
        if pinned is not None and not isinstance(pinned, ArmParams):
            raise ValueError(f"reset: options['true_arm'] must be an ArmParams, got {type(pinned).__name__} "
                             f"{pinned!r}; e.g. fsmc_gym.ArmParams(L1=1.0, L2=0.8, m1=10.0, m2=8.0, I1=0.002, I2=0.0016)")
        self.true_arm = pinned or sc.sample_true_arm(self.np_random)
        self._pf = self.true_arm.floats()
        self.disturbance.reset(self.np_random)
        x0 = np.asarray(self.reference.at(0.0)[:2]) + np.asarray(sc.initial_offset)
        q0 = inverse_kinematics(self.true_arm, x0, elbow_up=sc.elbow_up)
        self.backend.reset(self.true_arm, (float(q0[0]), float(q0[1]), 0.0, 0.0))
        self._t, self._steps, self._u, self._clip_count = 0.0, 0, (0.0, 0.0), 0
        self._trace.clear()
        if self._renderer is not None:  # a randomized arm is drawn with its own lengths
            self._renderer.L1, self._renderer.L2 = float(self.true_arm.L1), float(self.true_arm.L2)
        obs = self._observe(self.backend.state)
        info = self._info(0.0, 0.0, False, (0.0, 0.0))
        self._frames = []
        if self.render_mode is not None:
            self._render_frame_if_due()
        return obs, info

    def step(self, action):
        a0, a1 = self._validate_action(action)
        clipped = not (-1.0 <= a0 <= 1.0 and -1.0 <= a1 <= 1.0)
        if clipped:
            self._clip_count += 1
            a0, a1 = min(max(a0, -1.0), 1.0), min(max(a1, -1.0), 1.0)
        u = (a0 * self._umax[0], a1 * self._umax[1])
        prev_state, prev_u = self.backend.state, self._u
        try:
            state = self.backend.advance(u, self._t, self.dt, self.disturbance, self._last_force)
        except (ArithmeticError, ValueError):  # math.cos(inf) and the like: the state blew up
            state = (math.nan,) * 4
        self._t = (self._steps + 1) * self.dt
        self._steps += 1
        self._u = u
        reason = None
        isfinite = math.isfinite
        if not (isfinite(state[0]) and isfinite(state[1]) and isfinite(state[2]) and isfinite(state[3])):
            reason, state = "state_not_finite", prev_state
            self.backend.reset(self.true_arm, prev_state)
        obs = self._observe(state)
        ex, ey = self._true_error
        err = math.hypot(ex, ey)
        if reason is None:
            if abs(math.sin(state[1])) < self._term_consts[0]:
                reason = "near_singularity"
            elif err > self._term_consts[1]:
                reason = "left_workspace"
        tracking, chattering, reward = reward_terms(err, math.hypot(u[0] - prev_u[0], u[1] - prev_u[1]),
                                                    self._reward)
        terminated = reason is not None
        if terminated:
            reward -= self._reward.termination_penalty
        truncated = self._steps >= self.max_episode_steps and not terminated
        info = self._info(tracking, chattering, clipped, self._last_force)
        if terminated:
            info["termination_reason"] = reason
        if self.render_mode is not None:
            self._render_frame_if_due()
        return obs, reward, terminated, truncated, info

    # -------------------------------------------------------------- internals
    def _validate_action(self, action) -> tuple[float, float]:
        """Two finite numbers, or ``ValueError`` before any state changes (bad input loses nothing)."""
        if isinstance(action, np.ndarray) and action.shape == (2,) and action.dtype.kind == "f":
            a0, a1 = action.tolist()
        else:
            try:
                arr = np.asarray(action)
            except Exception as exc:  # ragged sequences and the like
                raise ValueError(f"action {action!r} is not a numeric array of shape (2,): {exc}") from None
            if arr.dtype.kind not in "fiu" or arr.dtype == object:
                raise ValueError(f"action {action!r} is not numeric (dtype {arr.dtype}); expected 2 floats in [-1, 1]")
            if arr.shape != (2,):
                raise ValueError(f"action has shape {arr.shape}, expected (2,)")
            a0, a1 = float(arr[0]), float(arr[1])
        if not (math.isfinite(a0) and math.isfinite(a1)):
            raise ValueError(f"action {[a0, a1]} is not finite; the env's state is unchanged")
        return a0, a1

    def _observe(self, state) -> np.ndarray:
        q1, q2, dq1, dq2 = state
        x, y, vx, vy = kinematics_scalar(self._pf, q1, q2, dq1, dq2)
        rx, ry, rvx, rvy, rax, ray = self.reference.at(self._t)
        self._true_error = (x - rx, y - ry)
        self._true_task = (x, y, vx, vy)
        self._last_force = self.disturbance(self._t)
        nx, ndx = self._noise
        if nx or ndx:
            n = self.np_random.normal(size=4)
            x, y, vx, vy = x + nx * n[0], y + nx * n[1], vx + ndx * n[2], vy + ndx * n[3]
        if self.render_mode is not None:
            self._trace.append(self._true_task[:2])
        self._values = values = (q1, q2, dq1, dq2, x, y, vx, vy, x - rx, y - ry, vx - rvx, vy - rvy,
                                 rx, ry, rvx, rvy, rax, ray, self._u[0], self._u[1], self._t)
        # a new array each step, never written to after it is returned (kept for render)
        self._obs = np.array(values)
        return self._obs

    def _info(self, tracking: float, chattering: float, clipped: bool, force) -> dict:
        """The step's info; its arrays are views of one new array, shared with nothing returned before."""
        x, y, vx, vy = self._true_task
        o = self._values  # the observation's entries as floats (indexing the array is slower)
        v = np.array((o[0], o[1], o[2], o[3], x, y, vx, vy, o[12], o[13], o[14], o[15], o[16], o[17],
                      o[18], o[19], force[0], force[1]))
        return {
            "t": self._t,
            "q": v[0:2],
            "dq": v[2:4],
            "x": v[4:6],
            "dx": v[6:8],
            "x_ref": v[8:10],
            "dx_ref": v[10:12],
            "ddx_ref": v[12:14],
            "torque": v[14:16],
            "disturbance": v[16:18],
            "reward_terms": {"tracking": tracking, "chattering": chattering},
            "action_clipped": clipped,
            "clip_count": self._clip_count,
        }

    # -------------------------------------------------------------- rendering
    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self.render_mode == "rgb_array_list":
            frames, self._frames = self._frames, []
            return frames
        return self._draw()

    def _render_frame_if_due(self) -> None:
        """The real-time frame rule: at reset and every ``render_every``-th step, ``"human"`` shows a
        frame and ``"rgb_array_list"`` keeps one (``"rgb_array"`` draws only when asked)."""
        if self.render_mode in ("human", "rgb_array_list") and self._steps % self.render_every == 0:
            frame = self._draw()
            if self.render_mode == "rgb_array_list":
                self._frames.append(frame)

    def _draw(self):
        if self._renderer is None:  # pygame is imported here, by the renderer (the optional render extra)
            t = np.linspace(0.0, self.scenario.horizon, 1000)
            path = self.reference.evaluate(t)[0]
            mode = "human" if self.render_mode == "human" else "rgb_array"
            self._renderer = ArmRenderer(mode, float(self.true_arm.L1), float(self.true_arm.L2), path,
                                         fps=self.metadata["render_fps"])
        trace = np.asarray(self._trace) if self._trace else np.zeros((0, 2))
        error = getattr(self, "_true_error", None)  # None before the first reset: no error shown
        return self._renderer.draw(self._obs[0:2], trace, self._obs[12:14], t=self._t, error=error,
                                   agent_name=self.agent_name)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
