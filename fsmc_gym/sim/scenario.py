"""The :class:`Scenario`: everything that defines one experiment, loaded and validated from YAML.

The defaults are docs/design.md section 3's paper scenario, also written out in
``configs/scenarios/paper.yaml``. A scenario keeps the true arm (what the backends simulate) apart
from the nominal arm (the paper's Table 1 estimates, what controllers may know).

Every key is checked by the shared validator (:mod:`fsmc_gym.util.config`): a bad key or value raises
:class:`ScenarioError` naming the key and the file it came from. Numbers may be Python or numpy
scalars of any real dtype (stored as ``float``); strings and bools are never numbers. The rules
beyond each key's type:

- ``horizon`` is a whole number of ``control_period`` s (within a thousandth of a period);
- ``substeps`` is at most :data:`MAX_SUBSTEPS`, a band-limited noise's ``n_components`` at most
  :data:`fsmc_gym.sim.disturbances.MAX_COMPONENTS`;
- a ``settle_time`` other than the default 1 s must be shorter than ``horizon`` (the default window
  is not checked, so that short smoke episodes stay possible; code that scores the window refuses
  an empty one);
- ``disturbance: null`` means no disturbance (``{type: none}``); ``randomize: null`` means no
  randomization; ``reference: null`` is refused;
- ``name`` is 1 to 64 letters, digits or ``_ . + -``;
- ``base`` (YAML files only): the name of a shipped scenario or a file path (relative to the file's
  folder) that this file builds on: its keys are laid over the base as :meth:`Scenario.replace` lays
  overrides (nested mappings merged); a base may have a base of its own, a cycle is an error naming
  the chain;
- the reference is reachable over the whole horizon by the true arm (and every corner of its
  randomized lengths), exactly or with a bounded error (:func:`fsmc_gym.sim.trajectories.check_reachable`);
  a ``random`` reference by every draw of its ranges (:class:`fsmc_gym.sim.trajectories.RandomReference`);
- ``sensors`` (:class:`SensorConfig`): noise stds >= 0, ``task_space`` ``camera`` or
  ``from_joints`` (then ``x``, ``dx`` must be 0), ``delay`` an integer in ``[0, MAX_DELAY]``,
  ``velocity_cutoff`` >= 0 Hz up to ``1 / (2 control_period)`` (then ``dq``, ``dx`` must be 0);
  ``sensors: null`` means exact sensors;
- ``actuators`` (:class:`ActuatorConfig`): ``lag`` >= 0 s (0: none), ``rate_limit`` null or one or
  two positive N m/s; ``actuators: null`` means ideal drives;
- ranges ``[low, high]`` (``low <= high``) are drawn uniformly per episode from ``env.np_random``:
  in a random reference's choices and a sinusoid disturbance's ``omega`` and ``amplitude`` axes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fsmc_gym.util.config import (At, ConfigError, check_fields, check_instance, checked, choice, flag, integer,
                             mapping, nonnegative, optional, pair, positive, read_yaml, real)
from fsmc_gym.util.config import name as identifier
from fsmc_gym.sim.disturbances import check_disturbance, make_disturbance
from fsmc_gym.sim.model import ArmParams
from fsmc_gym.sim.trajectories import check_reachable, check_reference, make_reference
from fsmc_gym.util.resources import SCENARIO_DIR

CONFIG_DIR = SCENARIO_DIR
ARM_KEYS = ("L1", "L2", "m1", "m2", "g", "I1", "I2", "lc1", "lc2")
MAX_ENCODER_COUNTS = 2**32  # counts per revolution (a 32-bit encoder)
MIN_ENCODER_COUNTS = 64  # counts per revolution (5.6 degrees): coarser, the measured elbow lands on 0 or pi
MAX_DAC_CODES = 2**31  # codes from 0 to the torque limit (a 32-bit DAC)
MAX_SUBSTEPS = 1000  # integrator steps per control period (1 us steps at the paper's 1 ms)
DEFAULT_SETTLE_TIME = 1.0  # s (docs/design.md section 3's metrics window)
MAX_REFERENCE_VALUE = 1e6  # m, m/s, m/s^2: the largest |X_d|, |X_d'|, |X_d''| of a path (a 1 km/s arm is no arm)
MAX_EPISODE_STEPS = 10**9  # steps of one episode (about 2 h of a single env's compute; 11.6 days at 1 ms)
PERIOD_TOLERANCE = 1e-3  # how far horizon / control_period may be from a whole number (float32 periods pass)

_ARM_CHECKS = {"L1": positive(), "L2": positive(), "m1": positive(), "m2": positive(), "g": nonnegative(),
               "I1": nonnegative(), "I2": nonnegative(), "lc1": optional(positive()), "lc2": optional(positive())}


class ScenarioError(ConfigError):
    """A scenario key or value is invalid; the message names the key and the source."""


def _disc(m: float, radius: float = 0.02) -> float:
    return 0.5 * m * radius**2


@dataclass(frozen=True)
class RewardConfig:
    """Reward weights and the scales that make its terms unit-free (see the env's docstring)."""

    tracking_weight: float = field(default=1.0, metadata=checked(nonnegative()))
    chattering_weight: float = field(default=0.1, metadata=checked(nonnegative()))
    error_scale: float = field(default=0.001, metadata=checked(positive()))  # m: |e| at which the tracking term falls to 1/e (calibrated: fsmc_gym/experiments/leaderboard/score.py)
    torque_rate_scale: float = field(default=300.0, metadata=checked(positive()))  # N m per step: tanh(|du|/scale) = 0.76 at |du| = scale (calibrated: leaderboard/score.py)
    termination_penalty: float = field(default=10.0, metadata=checked(nonnegative()))


@dataclass(frozen=True)
class TerminationConfig:
    """When an episode ends early (see the env's docstring)."""

    min_abs_sin_q2: float = field(default=0.05, metadata=checked(real(0.0, 1.0, high_open=True)))
    max_error: float = field(default=0.25, metadata=checked(positive()))  # m


TASK_SPACE_SOURCES = ("camera", "from_joints")
MAX_DELAY = 1000  # control periods


def _encoder_counts(value: Any, at: At) -> int:
    """0 (exact angles) or counts per revolution from :data:`MIN_ENCODER_COUNTS` to
    :data:`MAX_ENCODER_COUNTS`: with 1 or 2 counts every measured angle is 0 or pi, the Jacobian
    the agents invert is singular and every shipped agent returned NaN at step 0."""
    counts = integer(0, MAX_ENCODER_COUNTS)(value, at)
    if 0 < counts < MIN_ENCODER_COUNTS:
        at.fail(f"must be 0 (exact) or from {MIN_ENCODER_COUNTS} to {MAX_ENCODER_COUNTS} counts per revolution "
                f"(coarser, the measured angles sit on the arm's singularity)", value)
    return counts


_encoder_counts.what = f"0 or an integer from {MIN_ENCODER_COUNTS} to {MAX_ENCODER_COUNTS}"  # type: ignore[attr-defined]


@dataclass(frozen=True)
class SensorConfig:
    """What the agent measures (``sensors:``): Gaussian noise standard deviations per channel, where
    the task-space measurement comes from, and a measurement delay.

    * ``q`` [rad], ``dq`` [rad/s]: each joint angle (the encoder) and each joint velocity estimate;
    * ``task_space``: ``camera`` (``X``, ``X'`` measured independently, with noise ``x`` [m] and
      ``dx`` [m/s] per axis) or ``from_joints`` (``X = FK(q_m)``, ``X' = J(q_m) dq_m`` from the
      measured joints with the true arm's kinematics: a calibrated kinematic model; ``x``, ``dx``
      must then be 0);
    * ``delay``: the observation at step ``n`` shows the measurement taken at step ``n - delay``
      (control periods; the first measurement is repeated until there is one that old);
    * ``encoder_counts``: the joint encoders' resolution, counts per revolution (0: exact): a
      measured angle is rounded to the nearest multiple of ``2 pi / encoder_counts`` (after the
      angle noise, if any), and ``task_space: from_joints`` is computed from the rounded angles;
    * ``velocity_cutoff`` [Hz] (0: velocities measured directly, with the noise ``dq``, ``dx``): every
      velocity is estimated as hardware does, by the backward difference of its measured position
      (the noisy, rounded joint angles; a camera's noisy end-effector point) through a first-order
      low-pass filter with this cut-off, ``v_n = v_(n-1) + alpha ((p_n - p_(n-1)) / T - v_(n-1))``,
      ``alpha = 1 - exp(-2 pi f_c T)`` (the pole matched at the control period ``T``; the filter starts
      settled on the true velocity). Its noise comes from the positions' (``dq``, ``dx`` must be 0);
      ``from_joints`` computes ``X' = J(q_m) q_m'`` from the estimated joint velocities. At most the
      Nyquist frequency ``1 / (2 T)``. At low frequencies the
      estimate lags by ``(1 - alpha) T / alpha + T / 2`` (about ``1 / (2 pi f_c)``); white position
      noise ``sigma`` becomes velocity noise ``sigma alpha sqrt(2 / (2 - alpha)) / T``.
    """

    q: float = field(default=0.0, metadata=checked(nonnegative()))
    dq: float = field(default=0.0, metadata=checked(nonnegative()))
    task_space: str = field(default="camera", metadata=checked(choice(TASK_SPACE_SOURCES)))
    x: float = field(default=0.0, metadata=checked(nonnegative()))
    dx: float = field(default=0.0, metadata=checked(nonnegative()))
    delay: int = field(default=0, metadata=checked(integer(0, MAX_DELAY)))
    encoder_counts: int = field(default=0, metadata=checked(_encoder_counts))  # counts per revolution of each joint encoder (0: exact angles)
    velocity_cutoff: float = field(default=0.0, metadata=checked(nonnegative()))  # Hz: every velocity the backward difference of its measured position through a first-order low-pass of this cut-off, dq and dx then 0 (0: velocities measured)

    @property
    def joint_noise(self) -> bool:
        return bool(self.q or self.dq)

    @property
    def camera_noise(self) -> bool:
        return self.task_space == "camera" and bool(self.x or self.dx)

    @property
    def active(self) -> bool:
        """Anything to do beyond the exact measurement (a branch taken once, at construction)."""
        return (self.joint_noise or self.camera_noise or self.delay > 0 or self.task_space != "camera"
                or self.encoder_counts > 0 or self.velocity_cutoff > 0.0)


@dataclass(frozen=True)
class ActuatorConfig:
    """The joint drives (``actuators:``), applied in this order each control period: the command is
    clipped to ``torque_limit``, then its change from the previous command is limited to
    ``rate_limit * control_period`` per joint (``rate_limit`` [N m/s], null: none), then the applied
    torque follows it through a first-order lag ``lag u' = u_cmd - u`` (``lag`` [s], 0: none), which
    the integrators follow exactly (``u(t) = u_cmd + (u_0 - u_cmd) exp(-t / lag)`` over the period).

    ``torque_resolution`` [N m] (0: exact) rounds the clipped command to the DAC's step, before the
    rate limit. Joint friction opposes each joint's motion inside the dynamics, at every integration
    stage: ``tau_f,i = (coulomb_i + stiction_i exp(-(q_i' / stribeck_speed)^2)) tanh(q_i' /
    friction_speed) + viscous_i q_i'``, subtracted from the joint torque ``u_i``: a smooth Coulomb model
    (within ``friction_speed`` of rest it is viscous-like, so the arm never sticks exactly) with a
    Stribeck peak, the breakaway torque ``coulomb_i + stiction_i`` near rest falling to the Coulomb level
    over ``stribeck_speed`` (geared drives break away at 1.2-2 times their Coulomb level)."""

    lag: float = field(default=0.0, metadata=checked(nonnegative()))
    rate_limit: tuple | None = field(default=None, metadata=checked(optional(pair(positive()))))
    torque_resolution: float = field(default=0.0, metadata=checked(nonnegative()))  # N m: the DAC's step (0: exact)
    coulomb: tuple = field(default=(0.0, 0.0), metadata=checked(pair(nonnegative())))  # N m: Coulomb friction per joint
    viscous: tuple = field(default=(0.0, 0.0), metadata=checked(pair(nonnegative())))  # N m s: viscous friction per joint
    friction_speed: float = field(default=0.01, metadata=checked(positive()))  # rad/s: the Coulomb term's tanh width
    stiction: tuple = field(default=(0.0, 0.0), metadata=checked(pair(nonnegative())))  # N m: the breakaway torque above the Coulomb level, per joint
    stribeck_speed: float = field(default=0.05, metadata=checked(positive()))  # rad/s: the speed over which the stiction falls to the Coulomb level

    @property
    def active(self) -> bool:
        return self.lag > 0.0 or self.rate_limit is not None or self.torque_resolution > 0.0 or self.frictional

    @property
    def frictional(self) -> bool:
        return any(self.coulomb) or any(self.viscous) or any(self.stiction)

    @property
    def friction(self) -> tuple:
        """``(coulomb, viscous, friction_speed, stiction, stribeck_speed)``: the friction model's values,
        as the pymunk backend takes them."""
        return self.coulomb, self.viscous, self.friction_speed, self.stiction, self.stribeck_speed


@dataclass(frozen=True)
class PayloadConfig:
    """An end-effector payload (``payload:``): a point ``mass`` [kg] at the tip of link 2 from ``time``
    [s] on (0 kg: none), as when the arm picks up a part. From the first control instant at or after
    ``time`` the true arm is :meth:`carrying` it (the nominal arm, what the agents know, is not)."""

    mass: float = field(default=0.0, metadata=checked(nonnegative()))  # kg: the point mass at the tip of link 2 (0: none)
    time: float = field(default=0.0, metadata=checked(nonnegative()))  # s: when the arm picks it up

    def carrying(self, arm: ArmParams) -> ArmParams:
        """``arm`` with the payload: link 2's mass, centre of mass and inertia about it combined with a
        point ``mass`` at ``L2`` (``m2' = m2 + m``, ``r2' = (m2 r2 + m L2) / m2'``, ``I2' = I2 + m2 (r2 -
        r2')^2 + m (L2 - r2')^2``)."""
        m, m2, r2, L2 = self.mass, float(arm.m2), float(arm.r2), float(arm.L2)
        total = m2 + m
        r = (m2 * r2 + m * L2) / total
        return arm.replace(m2=total, lc2=r, I2=float(arm.I2) + m2 * (r2 - r) ** 2 + m * (L2 - r) ** 2)

    def carried_at(self, t: float) -> bool:
        """Whether the arm carries the payload at time ``t`` [s]: from ``time`` on (at ``t = 0`` already
        for the default ``time: 0``); the compiled rule is :func:`fsmc_gym.sim.functional.arm_of`."""
        return self.mass > 0.0 and t >= self.time

    def arm_at(self, arm: ArmParams, t: float) -> ArmParams:
        """The true ``arm`` as it is at time ``t``: :meth:`carrying` the payload once :meth:`carried_at`."""
        return self.carrying(arm) if self.carried_at(t) else arm


def _joint_limits(value: Any, at: At):
    """``[[q1_min, q1_max], [q2_min, q2_max]]`` [rad], each ``min < max``, or null: no limits."""
    if value is None:
        return None
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        at.fail("must be [[q1_min, q1_max], [q2_min, q2_max]] (radians) or null", value)
    limits = []
    for k, joint in enumerate(value):
        lo, hi = pair(real(), scalar=False)(joint, at / f"q{k + 1}")
        if not lo < hi:
            (at / f"q{k + 1}").fail(f"must be [min, max] with min < max, got [{lo:g}, {hi:g}]")
        limits.append((lo, hi))
    return tuple(limits)


def _arm(value: Any, at: At) -> ArmParams:
    """An :class:`ArmParams` with every parameter a checked scalar (stored as ``float``)."""
    if not isinstance(value, ArmParams):
        at.fail(f"must be an arm (a mapping of {list(ARM_KEYS)})", value)
    changes = {key: check(getattr(value, key), at / key) for key, check in _ARM_CHECKS.items()}
    if all(type(getattr(value, k)) is type(v) for k, v in changes.items()):
        return value
    return value.replace(**changes)


def _sub(cls):
    def check(value: Any, at: At):
        if not isinstance(value, cls):
            at.fail(f"must be a mapping of {[f.name for f in dataclasses.fields(cls)]}", value)
        check_instance(value, at)
        return value
    return check


def _randomize(value: Any, at: At) -> dict:
    value = mapping()(value, at)
    for key in value:
        if key not in ARM_KEYS:
            (at / key).fail(f"is not an arm parameter; known: {list(ARM_KEYS)}")
    return {key: real(0.0, 1.0, high_open=True)(w, at / f"{key} (a relative width)") for key, w in value.items()}


def _reference(value: Any, at: At) -> dict:
    return check_reference(mapping()(value, at), at)


def _disturbance(value: Any, at: At) -> dict:
    return check_disturbance(value, at)


@dataclass(frozen=True)
class Scenario:
    """One experiment. Units: m, kg, s, rad, N, N m.

    ``randomize`` maps arm parameter names to relative half-widths: each episode draws the true
    value uniformly in ``nominal_true * (1 +- width)`` from ``env.np_random``.
    ``sensors`` (:class:`SensorConfig`) says what the observation measures: Gaussian noise per
    channel (``q``, ``dq``, and the task space from a ``camera`` or ``from_joints``) and a delay;
    ``actuators`` (:class:`ActuatorConfig`): a torque-rate limit and a first-order torque lag.
    ``reference: {type: random, choices: [...]}`` draws the reference per episode.
    The rules every key obeys are in the module docstring.
    """

    name: str = field(default="paper", metadata=checked(identifier()))
    true_arm: ArmParams = field(default_factory=lambda: ArmParams(1.0, 0.8, 10.0, 8.0, 9.8,
                                                                  I1=_disc(10.0), I2=_disc(8.0)),
                                metadata=checked(_arm))
    nominal_arm: ArmParams = field(default_factory=lambda: ArmParams(1.1, 0.9, 9.5, 7.5, 9.8),
                                   metadata=checked(_arm))
    randomize: dict = field(default_factory=dict, metadata=checked(_randomize))
    reference: dict = field(default_factory=lambda: {"type": "circle", "center": (1.0, 0.8),
                                                     "radius": 0.2, "omega": 1.0},
                            metadata=checked(_reference))
    disturbance: dict = field(default_factory=lambda: {"type": "sinusoid", "amplitude": (4.0, 4.0),
                                                       "omega": 1.0},
                              metadata=checked(_disturbance))
    initial_offset: tuple = field(default=(0.01, -0.01), metadata=checked(pair()))
    elbow_up: bool = field(default=True, metadata=checked(flag()))
    control_period: float = field(default=0.001, metadata=checked(positive()))
    horizon: float = field(default=10.0, metadata=checked(positive()))
    substeps: int | None = field(default=None, metadata=checked(optional(integer(1, MAX_SUBSTEPS))))
    torque_limit: tuple = field(default=(1500.0, 1500.0), metadata=checked(pair(positive())))
    force_bound: tuple = field(default=(3000.0, 3000.0), metadata=checked(pair(positive())))
    sensors: SensorConfig = field(default_factory=SensorConfig, metadata=checked(_sub(SensorConfig)))
    payload: PayloadConfig = field(default_factory=PayloadConfig, metadata=checked(_sub(PayloadConfig)))
    joint_limits: tuple | None = field(default=None, metadata=checked(_joint_limits))  # [[q1_min, q1_max], [q2_min, q2_max]] rad: hard stops (null: none)
    actuators: ActuatorConfig = field(default_factory=ActuatorConfig, metadata=checked(_sub(ActuatorConfig)))
    reward: RewardConfig = field(default_factory=RewardConfig, metadata=checked(_sub(RewardConfig)))
    termination: TerminationConfig = field(default_factory=TerminationConfig,
                                           metadata=checked(_sub(TerminationConfig)))
    settle_time: float = field(default=DEFAULT_SETTLE_TIME, metadata=checked(nonnegative()))
    source: str = field(default="<defaults>", compare=False)

    def __post_init__(self) -> None:
        at = At(str(self.source), (), ScenarioError)
        check_instance(self, at)
        self._check_sensors(at)
        self._check_dac(at)
        self._validate()

    def _check_sensors(self, at: At) -> None:
        """``task_space: from_joints`` computes the task space from the joints: no camera noise with it.
        Velocities by a filtered difference (``velocity_cutoff``) take their noise from the positions:
        no velocity noise of their own, and a cut-off at most the control period's Nyquist frequency."""
        sensors = self.sensors
        if sensors.task_space == "from_joints" and (sensors.x or sensors.dx):
            (at / "sensors" / "task_space").fail("is from_joints: the task-space measurement comes from the "
                                                 "measured joints, so sensors.x and sensors.dx must be 0",
                                                 sensors.task_space)
        if sensors.velocity_cutoff > 0.0:
            for key in ("dq", "dx"):
                if getattr(sensors, key):
                    (at / "sensors" / key).fail(f"must be 0 with sensors.velocity_cutoff = {sensors.velocity_cutoff:g} "
                                                "Hz: velocities are then estimated from the measured positions, "
                                                "whose noise they carry", getattr(sensors, key))
            nyquist = 0.5 / self.control_period
            if sensors.velocity_cutoff > nyquist:
                (at / "sensors" / "velocity_cutoff").fail(f"must be at most the Nyquist frequency of the control "
                                                          f"period, {nyquist:g} Hz", sensors.velocity_cutoff)

    def _check_dac(self, at: At) -> None:
        """A DAC step ``actuators.torque_resolution`` has at least one code beside 0 inside each joint's
        ``torque_limit`` and at most :data:`MAX_DAC_CODES` (a 32-bit DAC) from 0 to the limit: a step
        beyond the limit outputs only 0, a vanishing one overflows the rounding (``limit / step = inf``)."""
        step = self.actuators.torque_resolution
        if step == 0.0:
            return
        low, high = min(self.torque_limit), max(self.torque_limit)
        if step > low:
            (at / "actuators" / "torque_resolution").fail(f"must be at most the smallest torque_limit ({low} N m), "
                                                         "or the DAC has no code but 0", step)
        if high / step > MAX_DAC_CODES:
            (at / "actuators" / "torque_resolution").fail(f"must be at least torque_limit / {MAX_DAC_CODES} "
                                                         f"({high / MAX_DAC_CODES:.3g} N m: a 32-bit DAC)", step)

    @property
    def max_episode_steps(self) -> int:
        return int(round(self.horizon / self.control_period))

    def make_reference(self):
        return make_reference(self.reference)

    def make_disturbance(self):
        return make_disturbance(self.disturbance)

    def sample_true_arm(self, rng: np.random.Generator) -> ArmParams:
        """The true arm of one episode: ``true_arm``, or a draw around it when ``randomize`` is set."""
        if not self.randomize:
            return self.true_arm
        changes = {}
        for key in sorted(self.randomize):
            base = {"lc1": self.true_arm.r1, "lc2": self.true_arm.r2}.get(key, getattr(self.true_arm, key))
            width = self.randomize[key]
            changes[key] = float(base) * (1.0 + rng.uniform(-width, width))
        return self.true_arm.replace(**changes)

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_yaml(cls, path: str | Path, **overrides: Any) -> "Scenario":
        """Load ``path`` (or a name in ``configs/scenarios``) and apply keyword ``overrides``,
        nested mappings merged into the file's (``reference={"omega": 2}`` keeps its other keys)."""
        return cls._from_file(path, overrides, ())

    @classmethod
    def _from_file(cls, path: str | Path, overrides: dict, chain: tuple[Path, ...]) -> "Scenario":
        """:meth:`from_yaml` with the ``base`` files already being read in ``chain`` (a cycle guard)."""
        path = resolve_scenario_path(path)
        if path.resolve() in chain:
            names = " -> ".join(str(p) for p in (*chain, path.resolve()))
            raise ScenarioError(f"{path}: base: the scenario files build on one another in a cycle ({names})")
        data = read_yaml(path, ScenarioError, "scenario keys")
        base = None
        if "base" in data:
            name = data.pop("base")
            if not isinstance(name, str) or not name:
                raise ScenarioError(f"{path}: base: must be a scenario name or file path, got {name!r}")
            local = path.parent / name
            base = cls._from_file(local if local.is_file() else name, {}, (*chain, path.resolve()))
        for key, value in overrides.items():
            data[key] = _merged(key, data.get(key), value)
        return cls.from_dict(data, source=str(path), base=base)

    @classmethod
    def from_dict(cls, data: dict, source: str = "<dict>", base: "Scenario | None" = None) -> "Scenario":
        """Build from a plain mapping (YAML's shape) over ``base`` (default: the paper scenario):
        keys not given keep ``base``'s values and nested mappings are merged into ``base``'s
        (``randomize`` replaces; ``reference``/``disturbance`` of another ``type`` replace)."""
        known = {f.name for f in dataclasses.fields(cls)} - {"source"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ScenarioError(f"{source}: unknown scenario key(s) {unknown}; known keys: {sorted(known)}")
        defaults = cls() if base is None else base
        kwargs: dict[str, Any] = {f: getattr(defaults, f) for f in known} if base is not None else {}
        kwargs["source"] = source
        at = At(str(source), (), ScenarioError)
        for key, value in data.items():
            if key in ("true_arm", "nominal_arm"):
                value = _arm_from(value, getattr(defaults, key), at / key)
            elif key in ("reward", "termination", "sensors", "actuators", "payload"):
                base_value = getattr(defaults, key)
                if value is None and key in ("sensors", "actuators", "payload"):  # null: exact sensors, ideal drives, no payload
                    value, base_value = {}, type(base_value)()
                value = check_fields(type(base_value), value, at / key, base=base_value)
            elif key == "reference" and value is None:
                (at / key).fail("must be a mapping with a type (circle, figure_eight, quintic); null has no meaning")
            elif key in ("disturbance", "randomize") and value is None:
                value = {"disturbance": {"type": "none"}, "randomize": {}}[key]
            elif key in ("reference", "disturbance", "randomize"):
                value = _merged(key, getattr(defaults, key), mapping()(value, at / key))
            kwargs[key] = value
        return cls(**kwargs)

    def replace(self, **overrides: Any) -> "Scenario":
        """A copy with keys replaced as :meth:`from_dict` does over this scenario."""
        return Scenario.from_dict(overrides, source=f"{self.source} with overrides {sorted(overrides)}", base=self)

    # --------------------------------------------------------------- validation
    def _validate(self) -> None:
        """The rules across keys (module docstring); each key's own type was checked already."""
        at = At(str(self.source), (), ScenarioError)
        steps = self.horizon / self.control_period
        if steps < 1.0 - PERIOD_TOLERANCE:
            (at / "horizon").fail(f"is shorter than control_period ({self.control_period:g} s)", self.horizon)
        if steps > MAX_EPISODE_STEPS:
            (at / "horizon").fail(f"is {steps:.3g} control periods of {self.control_period:g} s; at most "
                                  f"{MAX_EPISODE_STEPS:.0e} steps make an episode (a longer horizon or a shorter "
                                  "period would take days)", self.horizon)
        if abs(steps - round(steps)) > PERIOD_TOLERANCE:
            (at / "horizon").fail(f"must be a whole number of control periods ({self.control_period:g} s); "
                                  f"it is {steps:.6g} periods", self.horizon)
        if self.settle_time != DEFAULT_SETTLE_TIME and self.settle_time >= self.horizon:
            (at / "settle_time").fail(f"must be shorter than the horizon ({self.horizon:g} s), or no step "
                                      f"is scored", self.settle_time)
        ref = self.make_reference()
        bounds = ref.bounds()
        if not np.all(np.isfinite(bounds)) or np.max(bounds) > MAX_REFERENCE_VALUE:
            (at / "reference").fail(f"gives a path whose position, speed or acceleration is not finite or beyond "
                                    f"{MAX_REFERENCE_VALUE:g} (m, m/s, m/s^2): bounds {bounds.tolist()}",
                                    self.reference)
        self.make_disturbance()
        arms = [self.true_arm]
        widths = {k: w for k, w in self.randomize.items() if k in ("L1", "L2")}
        if widths:  # all four corners of the randomized lengths must reach the path too
            for s1 in (-1.0, 1.0):
                for s2 in (-1.0, 1.0):
                    signs = {"L1": s1, "L2": s2}
                    arms.append(self.true_arm.replace(**{k: float(getattr(self.true_arm, k)) * (1 + signs[k] * w)
                                                         for k, w in widths.items()}))
        for arm in arms:
            try:
                check_reachable(ref, arm, self.horizon, self.initial_offset,
                                min_abs_sin_q2=max(2 * self.termination.min_abs_sin_q2, 0.1))
            except ValueError as exc:
                (at / "reference").fail(f"is not reachable: {exc}")


def resolve_scenario_path(path: str | Path) -> Path:
    """A file path, or the name of a file in ``configs/scenarios`` (``"paper"``, ``"randomized"``)."""
    p = Path(path)
    if p.is_file():
        return p
    named = CONFIG_DIR / f"{path}.yaml"
    if named.is_file():
        return named
    names = sorted(f.stem for f in CONFIG_DIR.glob("*.yaml")) if CONFIG_DIR.is_dir() else []
    raise ScenarioError(f"scenario {str(path)!r} is neither a file nor a name in {CONFIG_DIR} ({names})")


def load_scenario(scenario: "Scenario | str | Path | dict | None" = None, **overrides: Any) -> Scenario:
    """Whatever the env's ``scenario=`` argument was, as a validated :class:`Scenario`."""
    if scenario is None:
        base = Scenario()
    elif isinstance(scenario, Scenario):
        base = scenario
    elif isinstance(scenario, dict):
        base = Scenario.from_dict(scenario, source="<dict>")
    elif isinstance(scenario, (str, Path)):
        return Scenario.from_yaml(scenario, **overrides)
    else:
        raise ScenarioError(f"scenario must be a Scenario, a YAML path, a name or a dict, got {type(scenario)}")
    return base.replace(**overrides) if overrides else base


def _merged(key: str, base: Any, override: Any) -> Any:
    """``override`` merged into ``base`` where both are mappings of the same kind, else ``override``.

    ``randomize`` is always replaced (``{}`` turns randomization off); a ``reference`` or
    ``disturbance`` of another ``type`` replaces the old one whole."""
    if not (isinstance(base, dict) and isinstance(override, dict)) or key == "randomize":
        return override
    if key in ("reference", "disturbance") and override.get("type", base.get("type")) != base.get("type"):
        return override
    return {**base, **override}


def _arm_from(value: Any, default: ArmParams, at: At) -> ArmParams:
    """An arm from a mapping of :data:`ARM_KEYS` over ``default`` (each value checked)."""
    if isinstance(value, ArmParams):
        return value
    value = mapping(ARM_KEYS)(value, at)
    changes = {key: _ARM_CHECKS[key](v, at / key) for key, v in value.items()}
    try:
        return default.replace(**changes)
    except ValueError as exc:
        at.fail(f"is not a valid arm: {exc}")
