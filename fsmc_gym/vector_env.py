"""``TaskSpaceTwoLink-v0`` as a native, numpy-batched :class:`gymnasium.vector.VectorEnv`.

``gym.make_vec("TaskSpaceTwoLink-v0", num_envs=N)`` builds :class:`TaskSpaceTwoLinkVectorEnv`:
``N`` arms simulated at once by the analytic backend (batched RK4, one numpy expression per
term for all sub-envs), with the single env's physics, rewards, termination and info, and
Gymnasium's ``NEXT_STEP`` autoreset. It is a drop-in for
``gym.make_vec(..., vectorization_mode="sync")`` (a :class:`~gymnasium.vector.SyncVectorEnv` of
single envs, which the pymunk backend needs): seeded alike (``reset(seed=s)`` seeds sub-env ``i``
with ``s + i``), each sub-env gives the single env's episode (states and observations bitwise;
rewards to the rounding of numpy's ``exp``/``tanh`` and of the norms, about 1e-16), and ``infos``
is the same dict of arrays with ``_key`` masks. The batches returned (observations and the
``(N, k)`` info arrays) are transposes of row-major blocks, so Fortran-ordered.

How each part stays one definition with the single env:

* the episode's rules (actions, clipping, state bound, termination and its order, reward, penalty,
  truncation, initial state, observation layout and noise): :class:`fsmc_gym.episode.EpisodeRules`,
  the single env's own, run on arrays (``xp = ARRAYS``);
* dynamics and kinematics: :func:`fsmc_gym.model.forward_dynamics` (through
  :func:`fsmc_gym.backends.analytic.rk4_advance`) and :func:`fsmc_gym.model.task_state` on arrays;
* disturbance: :class:`fsmc_gym.disturbances.DisturbanceBatch`, each sub-env's random parts drawn by
  the process's own ``reset`` with the sub-env's generator;
* reset: per reset sub-env (a loop over those only), ``scenario.sample_true_arm(rng_i)``, the
  initial state of :meth:`~fsmc_gym.episode.EpisodeRules.initial_state` and the disturbance's reset
  with ``rng_i``, in the single env's order; each sub-env has its own ``np.random.Generator`` made
  as the single env's ``np_random`` is (:func:`gymnasium.utils.seeding.np_random`); atomic;
* observation noise drawn from each sub-env's generator in the single env's order (see
  :class:`_NoiseStreams`), measured by :meth:`~fsmc_gym.episode.EpisodeRules.measure` on arrays; the
  sensors' delay as a ring of ``delay + 1`` measurements per sub-env (row ``steps % (delay + 1)``);
  ``info``'s ``q``, ``dq`` from the true state;
* actuators: :meth:`~fsmc_gym.episode.EpisodeRules.actuate` on arrays, the lag inside the batched RK4
  (the single env's backend's);
* a random reference: each sub-env's draw in the single env's order, evaluated by
  :class:`fsmc_gym.trajectories.ReferenceBatch` (the reference classes' own ``at`` on arrays).

Besides ``reset(seed=..., options=...)`` with the single env's ``{"true_arm": ArmParams}``,
``options={"reset_mask": mask}`` resets only the sub-envs where the boolean ``mask`` is True (as
:class:`~gymnasium.vector.SyncVectorEnv` does); :meth:`TaskSpaceTwoLinkVectorEnv.reset_done`
does so for the sub-envs that finished on the last step (what the stable-baselines3 adapter,
:mod:`fsmc_gym.sb3`, needs for its same-step reset).

Speed (``benchmarks/bench_env.py``): a step costs 16 numpy ``cos``/``sin`` over the batch (four
in each of RK4's last three stages; the first stage reuses the end state's four, cached by
:class:`~fsmc_gym.backends.analytic.TrigCache` for the observation and the singularity check too)
and some 300 array operations; while every sub-env is at the same step (``lockstep``: all reset
together, as after ``reset()`` or a common horizon), the reference and the disturbance's
time-only terms are evaluated once, as floats.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from fsmc_gym.backends import BACKENDS
from fsmc_gym.backends.analytic import BatchedAnalyticBackend
from fsmc_gym.disturbances import DisturbanceBatch
from fsmc_gym.elementwise import ARRAYS
from fsmc_gym.env import TaskSpaceTwoLinkEnv
from fsmc_gym.episode import NOT_TERMINATED, TERMINATION_REASONS, EpisodeRules, action_array
from fsmc_gym.model import task_state
from fsmc_gym.observation import OBS_SIZE, OBS_SLICES
from fsmc_gym.trajectories import ReferenceBatch

__all__ = ["TaskSpaceTwoLinkVectorEnv", "TERMINATION_REASONS"]

_ALL = slice(None)


class _NoiseStreams:
    """Each sub-env's observation noise, ``rng_i.normal(size=width)`` per observation as in the single env.

    The draws are fetched from each sub-env's generator in blocks of up to ``block`` observations
    (``rng.normal(size=(k, 4))`` gives the numbers of ``k`` calls of ``rng.normal(size=4)``), so a
    step makes no Python loop over sub-envs; a block never reaches past the episode's horizon, and
    :meth:`rewind` gives back the draws an episode that ended early did not use (the generator
    state saved before the block is restored and the used draws are drawn again), so the next
    reset draws from the generator exactly where the single env's would be.
    """

    def __init__(self, n: int, block: int = 256, width: int = 4) -> None:
        self.block = int(block)
        self.width = int(width)
        self.buf = np.zeros((n, self.block, self.width))
        self.pos = np.zeros(n, dtype=np.int64)
        self.avail = np.zeros(n, dtype=np.int64)
        self.left = np.zeros(n, dtype=np.int64)
        self.saved: list = [None] * n

    def forget(self, i: int) -> None:
        """Sub-env ``i`` got a new generator: nothing fetched from the old one matters."""
        self.pos[i] = self.avail[i] = 0
        self.saved[i] = None

    def rewind(self, i: int, rng: np.random.Generator) -> None:
        """Rewind ``rng`` to just after the draws sub-env ``i`` used (then :meth:`forget` them when
        the new episode starts)."""
        if self.avail[i] > self.pos[i]:
            rng.bit_generator.state = self.saved[i]
            if self.pos[i]:
                rng.normal(size=(int(self.pos[i]), self.width))

    def start_episode(self, i: int, n_observations: int) -> None:
        self.left[i] = n_observations

    def draw(self, index: np.ndarray, rngs: list) -> np.ndarray:
        """The next ``(len(index), width)`` standard normal draws of the sub-envs ``index``."""
        empty = index[self.pos[index] >= self.avail[index]]
        for j in empty.tolist():
            rng = rngs[j]
            self.saved[j] = rng.bit_generator.state
            k = int(min(self.block, self.left[j])) or self.block
            self.buf[j, :k] = rng.normal(size=(k, self.width))
            self.avail[j], self.pos[j] = k, 0
            self.left[j] = max(self.left[j] - k, 0)
        out = self.buf[index, self.pos[index]]
        self.pos[index] += 1
        return out


class TaskSpaceTwoLinkVectorEnv(VectorEnv):
    r"""``num_envs`` copies of :class:`~fsmc_gym.env.TaskSpaceTwoLinkEnv` stepped as numpy arrays.

    Spaces, rewards, episode end and ``info`` keys are the single env's (its docstring); the
    observation is ``(num_envs, 21)``, the action ``(num_envs, 2)``. Autoreset is Gymnasium's
    ``NEXT_STEP``: the step after a sub-env terminated or was truncated returns its reset
    observation and reset info, reward 0 and ``terminated = truncated = False``, and ignores its
    action.

    Arguments: ``num_envs`` and the single env's ``scenario``, ``backend`` (``"analytic"`` only),
    ``**overrides``; ``max_episode_steps`` (optional) truncates earlier, as a ``TimeLimit`` would.
    ``render_mode`` must be None.

    Attributes: ``scenario``, ``reference``, ``dt``, ``torque_limit``, ``max_episode_steps``,
    ``true_arms`` (each sub-env's :class:`~fsmc_gym.ArmParams` of the current episode) and
    ``np_randoms`` (each sub-env's generator; the vector env fetches observation noise from them
    ahead of time, so draw nothing from them yourself).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
    PER_SUB_ENV_ATTRIBUTES = {"true_arm": "true_arms", "np_random": "np_randoms",
                              "np_random_seed": "np_random_seeds"}
    """Single-env attribute names and the per-sub-env lists that hold them (for the SB3 adapter)."""

    def __init__(self, num_envs: int = 1, scenario: Any = None, backend: str = "analytic",
                 render_mode: str | None = None, max_episode_steps: int | None = None,
                 **overrides: Any) -> None:
        if backend != "analytic":
            if backend in BACKENDS:
                raise ValueError(f"the native vector env of TaskSpaceTwoLink-v0 simulates the analytic backend "
                                 f"only; for backend={backend!r} use gym.make_vec('TaskSpaceTwoLink-v0', "
                                 f"num_envs=N, vectorization_mode='sync', backend={backend!r})")
            raise ValueError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
        if render_mode is not None:
            raise ValueError(f"the native vector env does not render (render_mode={render_mode!r}); use "
                             "gym.make_vec('TaskSpaceTwoLink-v0', num_envs=N, vectorization_mode='sync', "
                             "render_mode=...) for frames")
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        n = self.num_envs = int(num_envs)
        template = TaskSpaceTwoLinkEnv(scenario, backend="analytic", **overrides)  # spaces, scenario, reference
        self.scenario = sc = template.scenario
        self.single_observation_space = template.observation_space
        self.single_action_space = template.action_space
        self.observation_space = batch_space(self.single_observation_space, n)
        self.action_space = batch_space(self.single_action_space, n)
        self.render_mode = None
        self.reference = template.reference
        self.dt = template.dt
        self.torque_limit = template.torque_limit
        self.rules = template.rules
        self._time_limit = None if max_episode_steps is None else int(max_episode_steps)
        self.max_episode_steps = min(sc.max_episode_steps, self._time_limit or sc.max_episode_steps)
        rules = self.rules
        self._measuring = rules.measuring
        self._noisy = bool(rules.noise_width)
        self._streams = _NoiseStreams(n, width=rules.noise_width) if self._noisy else None
        self._line = np.zeros((rules.delay + 1, 8, n)) if rules.delay else None  # the delay's measurements
        self._refs = ReferenceBatch(n) if rules.random_reference else None
        self._cmd = (np.zeros(n), np.zeros(n))  # the actuators' last command (after the rate limit)

        self.disturbance = DisturbanceBatch(sc.make_disturbance(), n)
        self.backend = BatchedAnalyticBackend(n, sc.true_arm, template.backend.substeps, lag=sc.actuators.lag)
        self.true_arms: list = [sc.true_arm] * n
        self.np_randoms: list = [None] * n
        self.np_random_seeds: list = [None] * n
        self._steps = np.zeros(n, dtype=np.int64)
        self._t = np.zeros(n)
        self._u = (np.zeros(n), np.zeros(n))
        self._clip_count = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)
        self._obs_t = np.zeros((OBS_SIZE, n))  # observation rows (the returned batch is its transpose)
        self._true = np.zeros((4, n))  # noise-free x, y, x', y'
        self._force = np.zeros((2, n))
        self._tracking = np.zeros(n)
        self._chattering = np.zeros(n)
        self._clipped = np.zeros(n, dtype=bool)
        self._reason = np.zeros(n, dtype=np.int64)  # termination codes of fsmc_gym.episode
        self._index = np.arange(n)
        self._lockstep = True  # every sub-env at the same step: time-only terms are computed once
        self._ready = False
        self.closed = False

    # ---------------------------------------------------------------- episode
    def reset(self, *, seed: int | list | None = None, options: dict | None = None):
        """Reset every sub-env, or those of ``options["reset_mask"]``; ``seed`` as SyncVectorEnv's.

        Atomic, as the single env's: a bad option or a true arm that cannot start raises
        :class:`~fsmc_gym.episode.ResetError` and leaves every sub-env (generators included) as it was."""
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"If seeds are passed as a list the length must match num_envs={n} "
                                 f"but got length={len(seeds)}.")
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        pinned = self.rules.reset_arm(options)
        if mask is None:
            index = self._index
        else:
            if not isinstance(mask, np.ndarray):
                raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
            if mask.shape != (n,):
                raise ValueError(f"`options['reset_mask']` must have shape `({n},)`, got {mask.shape}")
            if mask.dtype != np.bool_:
                raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got {mask.dtype}")
            if not mask.any():
                raise ValueError(f"`options['reset_mask']` must contain a boolean array with at least one True "
                                 f"value, got reset_mask={mask}")
            index = np.flatnonzero(mask)
        episodes = self._new_episodes(index, seeds, pinned)  # raises before anything changed
        # the rows of the sub-envs not reset stay; the batch returned last must not change
        self._obs_t = self._obs_t.copy()
        self._force = self._force.copy()
        self._start(index, *episodes)
        self._ready = self._ready or all(rng is not None for rng in self.np_randoms)
        return self._obs_t.T, self._infos(None if mask is None else mask)

    def reset_done(self):
        """Reset now the sub-envs that terminated or were truncated on the last step (instead of on
        the next one); returns ``(observations, infos)`` as ``reset`` with that mask, or ``None`` if
        no sub-env is done."""
        if not self._autoreset.any():
            return None
        return self.reset(options={"reset_mask": self._autoreset.copy()})

    def step(self, actions):
        if not self._ready:
            raise RuntimeError("call reset() (of every sub-env) before step()")
        n, rules = self.num_envs, self.rules
        active = ~self._autoreset
        all_active = bool(active.all())
        a = self._validate_actions(actions, active)
        u1, u2, clipped = rules.torques(a[:, 0], a[:, 1], ARRAYS)
        if rules.actuated:  # the torque applied at the period's end (the single env's _actuate)
            self._cmd, (u1, u2) = rules.actuate(self._cmd, self._u, u1, u2, ARRAYS)
        self._clip_count += clipped
        pu1, pu2 = self._u
        prev = self.backend.state
        lock = self._lockstep
        with np.errstate(all="ignore"):
            # in lockstep every sub-env's time is one float that broadcasts: the same numbers
            steps = self._steps + 1
            t = steps * self.dt
            state = self.backend.advance(u1, u2, float(self._t[0]) if lock else self._t, self.dt,
                                         self.disturbance, float(t[0]) if lock else t)
            self._steps, self._t = steps, t
            self._u = (u1, u2)
            bounded = rules.in_bounds(*self.backend.rows)
            finite = True
            if not bounded.all():  # those sub-envs end with their last state inside the bound
                finite = np.isfinite(state).all(0)
                self.backend.restore(~bounded, prev)
            self._obs_t = np.empty((OBS_SIZE, n))
            self._observe(_ALL, None if all_active else np.flatnonzero(active), lock)
            err = _norm(*self._true_error)
            code, tracking, chattering, reward, truncated = rules.outcome(
                bounded, finite, self._sin_q2, err, _norm(u1 - pu1, u2 - pu2), self._steps, ARRAYS)
        terminated = code != NOT_TERMINATED
        if self._time_limit is not None:
            truncated |= self._steps >= self._time_limit
        self._tracking, self._chattering, self._clipped, self._reason = tracking, chattering, clipped, code
        fx, fy = self.backend.force_at_end  # the disturbance now, evaluated by RK4's last stage
        self._force = np.empty((2, n))
        self._force[0], self._force[1] = fx, fy
        if not all_active:  # NEXT_STEP autoreset of the sub-envs that were done
            index = np.flatnonzero(~active)
            self._start(index, *self._new_episodes(index, [None] * n, None))
            reward[index] = 0.0
            terminated[index] = truncated[index] = False
            self._reason[index] = NOT_TERMINATED
        self._autoreset = terminated | truncated
        return self._obs_t.T, reward, terminated, truncated, self._infos(None)

    def close_extras(self, **kwargs: Any) -> None:
        self.closed = True

    # -------------------------------------------------------------- internals
    def _validate_actions(self, actions, active: np.ndarray) -> np.ndarray:
        """The actions as a ``(num_envs, 2)`` float64 array, finite in the rows of the ``active``
        sub-envs (the others are autoreset: their actions are ignored, zeroed), or ``ValueError``
        before any state changes."""
        a = action_array(actions, (self.num_envs, 2), "actions")
        lo, hi = float(a.min()), float(a.max())  # nan if any is: one pass checks both
        if not (math.isfinite(lo) and math.isfinite(hi)):
            bad = ~np.isfinite(a).all(1)
            if (bad & active).any():
                raise ValueError(f"actions of sub-env(s) {np.flatnonzero(bad & active).tolist()} are not "
                                 "finite; the env's state is unchanged")
            a = np.where(bad[:, None], 0.0, a)
        return a

    def _new_episodes(self, index: np.ndarray, seeds: list, pinned) -> tuple:
        """The single env's reset draws for each sub-env of ``index``: ``(generators, seeds, arms,
        initial states)``. Nothing of the env changes; a failure restores the generators it used."""
        rngs, rng_seeds, arms, states, refs = [], [], [], [], []
        touched = []  # (generator, its state before) of the generators reused, to undo on failure
        last = state = None
        try:
            for i in index.tolist():
                if seeds[i] is not None or self.np_randoms[i] is None:
                    rng, rng_seed = seeding.np_random(seeds[i])
                else:
                    rng, rng_seed = self.np_randoms[i], self.np_random_seeds[i]
                    touched.append((rng, rng.bit_generator.state))
                    if self._noisy:
                        self._streams.rewind(i, rng)
                arm = pinned or self.scenario.sample_true_arm(rng)
                ref = self.rules.episode_reference(rng)
                if (arm, ref) != last:  # the same arm on the same path starts from the same angles: solve once
                    last, state = (arm, ref), self.rules.initial_state(arm, ref)
                rngs.append(rng)
                rng_seeds.append(rng_seed)
                arms.append(arm)
                states.append(state)
                refs.append(ref)
        except BaseException:
            for rng, before in touched:
                rng.bit_generator.state = before
            raise
        return rngs, rng_seeds, arms, states, refs

    def _start(self, index: np.ndarray, rngs: list, rng_seeds: list, arms: list, states: list, refs: list) -> None:
        """Start the episodes drawn by :meth:`_new_episodes` in the sub-envs ``index``."""
        for i, rng, rng_seed, arm, ref in zip(index.tolist(), rngs, rng_seeds, arms, refs):
            if self._refs is not None:
                self._refs.set(i, ref)
            if self._noisy:
                self._streams.forget(i)
            self.np_randoms[i], self.np_random_seeds[i] = rng, rng_seed
            self.true_arms[i] = arm
            self.disturbance.reset_one(i, rng)
            if self._noisy:
                self._streams.start_episode(i, 1 + self.rules.max_episode_steps)
        self.backend.reset(index, arms, states)
        self._steps[index] = 0
        self._t[index] = 0.0
        self._u[0][index] = 0.0
        self._u[1][index] = 0.0
        self._cmd[0][index] = 0.0
        self._cmd[1][index] = 0.0
        self._clip_count[index] = 0
        self._autoreset[index] = False
        fx, fy = self.disturbance(0.0)  # the force at the episode's start, as the single env reports it
        self._force[0, index] = np.broadcast_to(fx, (self.num_envs,))[index]
        self._force[1, index] = np.broadcast_to(fy, (self.num_envs,))[index]
        self._tracking[index] = 0.0
        self._chattering[index] = 0.0
        self._clipped[index] = False
        self._reason[index] = NOT_TERMINATED
        self._lockstep = index.size == self.num_envs or bool(self._steps.min() == self._steps.max())
        self._observe(index, index)

    def _observe(self, sel, noisy_index, lockstep: bool = False) -> None:
        """Observations (and the noise-free task state) of the sub-envs ``sel`` into their rows.

        ``noisy_index`` are the sub-envs (within ``sel``) that draw their observation noise now
        (None: all); with ``lockstep`` (all sub-envs at one time) the reference is evaluated once.
        In a step ``sel`` is ``_ALL``: the backend's own row arrays and cos/sin cache are used.
        """
        if sel is _ALL:
            q1, q2, w1, w2 = self.backend.rows
            xp = self.backend.trig()
        else:
            q1, q2, w1, w2 = self.backend.state[:, sel]
            xp = ARRAYS
        t = self._t[sel]
        dc = self.backend.dc_at(sel)
        x, y, vx, vy, sin_q2 = task_state(dc, q1, q2, w1, w2, xp)
        if self._refs is not None:  # one reference per sub-env
            ref = self._refs.rows(float(t[0]) if lockstep else t, None if sel is _ALL else sel)
        elif lockstep:  # the single env's own scalar reference, once for all
            ref = self.reference.at(float(t[0]))
        else:
            (rx, ry), (rvx, rvy), (rax, ray) = (v.T for v in self.reference.evaluate(t))
            ref = (rx, ry, rvx, rvy, rax, ray)
        true = self._true
        true[0, sel], true[1, sel], true[2, sel], true[3, sel] = x, y, vx, vy
        if sel is _ALL:
            self._true_error = (x - ref[0], y - ref[1])
            self._sin_q2 = sin_q2
        measured = (q1, q2, w1, w2, x, y, vx, vy)
        if self._measuring:
            measured = self._measure(sel, noisy_index, measured, dc, t.size)
        values = EpisodeRules.observation(*measured, ref, self._u[0][sel], self._u[1][sel], t)
        rows = self._obs_t if sel is _ALL else np.empty((OBS_SIZE, t.size))
        for j, column in enumerate(values):
            rows[j] = column
        if sel is not _ALL:
            self._obs_t[:, sel] = rows

    def _measure(self, sel, noisy_index, true: tuple, dc, size: int) -> tuple:
        """The sensors' measurement of the sub-envs ``sel`` (the single env's ``_observe_measured``):
        noise from each sub-env's stream, then the delay line (rows ``steps % (delay + 1)``; a sub-env
        at its step 0 fills its whole line)."""
        rules = self.rules
        draws = ()
        if self._noisy:
            index = self._index if noisy_index is None else noisy_index
            draws = np.zeros((rules.noise_width, size))
            where = index if sel is _ALL else np.arange(size)
            draws[:, where] = self._streams.draw(index, self.np_randoms).T
        measured = rules.measure(*true, draws, dc, ARRAYS)
        if self._line is None:
            return measured
        line, cols = self._line, (self._index if sel is _ALL else sel)
        steps = self._steps[cols]
        value = np.empty((8, size))
        for j, row in enumerate(measured):
            value[j] = row
        line[steps % line.shape[0], :, cols] = value.T
        fresh = steps == 0
        if fresh.any():
            line[:, :, cols[fresh]] = value[None, :, fresh]
        return tuple(line[(steps + 1) % line.shape[0], :, cols].T)

    def _infos(self, mask) -> dict:
        """The single env's info of every sub-env as SyncVectorEnv batches it (``mask``: only those).

        The ``(N, k)`` arrays are transposed views of private copies (Fortran-ordered), like the
        observation batch.
        """
        rows = self._obs_t[_INFO_ROWS]  # a copy (fancy indexing)
        true = self._true.copy()
        force = self._force.copy()
        values = {"t": rows[0]}
        for name, (start, stop) in _INFO_SLICES.items():
            values[name] = rows[start:stop].T
            if name == "dq":
                values["x"], values["dx"] = true[0:2].T, true[2:4].T
        if self._measuring:  # the observation's q, q' are measured; info keeps the true joint state
            joints = self.backend.state.copy()
            values["q"], values["dq"] = joints[0:2].T, joints[2:4].T
        values.update({
            "disturbance": force.T,
            "reward_terms": {"tracking": self._tracking.copy(), "chattering": self._chattering.copy()},
            "action_clipped": self._clipped.copy(),
            "clip_count": self._clip_count.copy(),
        })
        infos = _with_masks(values, mask, self.num_envs)
        terminated = self._reason != 0
        if mask is None and terminated.any():
            reasons = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(terminated).tolist():
                reasons[i] = TERMINATION_REASONS[int(self._reason[i])]
            infos["termination_reason"], infos["_termination_reason"] = reasons, terminated
        return infos


def _norm(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``|(x, y)|``, the single env's ``math.hypot`` to an ulp or so (``np.hypot`` is 5x slower here)."""
    return np.sqrt(x * x + y * y)


def _info_rows():
    names = ("q", "dq", "x_ref", "dx_ref", "ddx_ref", "torque")
    rows, slices = [OBS_SLICES["t"].start], {}
    for name in names:
        sl = OBS_SLICES[name]
        slices[name] = (len(rows), len(rows) + sl.stop - sl.start)
        rows.extend(range(sl.start, sl.stop))
    return np.array(rows), slices


_INFO_ROWS, _INFO_SLICES = _info_rows()


def _with_masks(values: dict, mask, n: int) -> dict:
    """``{key: array, "_key": mask}`` (one level of nesting), as SyncVectorEnv batches infos; with a
    ``mask``, the other sub-envs' rows are zeroed and their masks False."""
    count = len(values) + sum(len(v) for v in values.values() if isinstance(v, dict))
    masks = iter(np.ones((count, n), dtype=bool) if mask is None else np.repeat(mask[None], count, 0))
    out = {}
    for key, value in values.items():
        if type(value) is dict:
            sub = {}
            for k, v in value.items():
                if mask is not None:
                    v[~mask] = 0
                sub[k] = v
                sub[f"_{k}"] = next(masks)
            value = sub
        elif mask is not None:
            value[~mask] = 0
        out[key] = value
        out[f"_{key}"] = next(masks)
    return out
