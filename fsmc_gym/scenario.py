"""The :class:`Scenario`: everything that defines one experiment, loaded and validated from YAML.

The defaults are DESIGN.md section 2's paper scenario, also written out in
``configs/scenarios/paper.yaml``. A scenario keeps the true arm (what the backends simulate) apart
from the nominal arm (the paper's Table 1 estimates, what controllers may know).

Every bad key or value raises :class:`ScenarioError` naming the key and the file it came from.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fsmc_gym.disturbances import make_disturbance
from fsmc_gym.model import ArmParams
from fsmc_gym.trajectories import check_reachable, make_reference
from fsmc_gym.files import read_mapping
from fsmc_gym.resources import SCENARIO_DIR

CONFIG_DIR = SCENARIO_DIR
ARM_KEYS = ("L1", "L2", "m1", "m2", "g", "I1", "I2", "lc1", "lc2")


class ScenarioError(ValueError):
    """A scenario key or value is invalid; the message names the key and the source."""


def _disc(m: float, radius: float = 0.02) -> float:
    return 0.5 * m * radius**2


@dataclass(frozen=True)
class RewardConfig:
    """Reward weights and the scales that make its terms unit-free (see the env's docstring)."""

    tracking_weight: float = 1.0
    chattering_weight: float = 0.1
    error_scale: float = 0.005  # m: |e| at which the tracking term falls to 1/e
    torque_rate_scale: float = 10.0  # N m per step: |du| at which tanh(|du|/scale) = 0.76
    termination_penalty: float = 10.0


@dataclass(frozen=True)
class TerminationConfig:
    """When an episode ends early (see the env's docstring)."""

    min_abs_sin_q2: float = 0.05
    max_error: float = 0.25  # m


@dataclass(frozen=True)
class Scenario:
    """One experiment. Units: m, kg, s, rad, N, N m.

    ``randomize`` maps arm parameter names to relative half-widths: each episode draws the true
    value uniformly in ``nominal_true * (1 +- width)`` from ``env.np_random``.
    ``observation_noise`` adds Gaussian noise of the given standard deviation to the measured
    ``x`` [m] and ``dx`` [m/s] (and so to ``e``, ``e'``) in the observation only.
    """

    name: str = "paper"
    true_arm: ArmParams = field(default_factory=lambda: ArmParams(1.0, 0.8, 10.0, 8.0, 9.8,
                                                                  I1=_disc(10.0), I2=_disc(8.0)))
    nominal_arm: ArmParams = field(default_factory=lambda: ArmParams(1.1, 0.9, 9.5, 7.5, 9.8))
    randomize: dict = field(default_factory=dict)
    reference: dict = field(default_factory=lambda: {"type": "circle", "center": (1.0, 0.8),
                                                     "radius": 0.2, "omega": 1.0})
    disturbance: dict = field(default_factory=lambda: {"type": "sinusoid", "amplitude": (4.0, 4.0),
                                                       "omega": 1.0})
    initial_offset: tuple = (0.01, -0.01)
    elbow_up: bool = True
    control_period: float = 0.001
    horizon: float = 10.0
    substeps: int | None = None
    torque_limit: tuple = (1500.0, 1500.0)
    force_bound: tuple = (3000.0, 3000.0)
    observation_noise: dict = field(default_factory=lambda: {"x": 0.0, "dx": 0.0})
    reward: RewardConfig = field(default_factory=RewardConfig)
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    settle_time: float = 1.0
    source: str = field(default="<defaults>", compare=False)

    def __post_init__(self) -> None:
        self._validate()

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
        path = resolve_scenario_path(path)
        data = read_mapping(path, ScenarioError, "scenario keys")
        for key, value in overrides.items():
            data[key] = _merged(key, data.get(key), value)
        return cls.from_dict(data, source=str(path))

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
        for key, value in data.items():
            if key in ("true_arm", "nominal_arm"):
                value = _arm(value, getattr(defaults, key), f"{source}: {key}")
            elif key == "reward":
                value = _sub(RewardConfig, value, defaults.reward, f"{source}: reward")
            elif key == "termination":
                value = _sub(TerminationConfig, value, defaults.termination, f"{source}: termination")
            elif key in ("initial_offset", "torque_limit", "force_bound"):
                value = _pair(value, f"{source}: {key}")
            elif key in ("reference", "disturbance", "randomize", "observation_noise"):
                if value is None:
                    value = {}
                if not isinstance(value, dict):
                    raise ScenarioError(f"{source}: {key} must be a mapping, got {value!r}")
                value = _merged(key, getattr(defaults, key), value)
                value = {k: tuple(v) if isinstance(v, list) else v for k, v in value.items()}
            kwargs[key] = value
        try:
            return cls(**kwargs)
        except ScenarioError:
            raise
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"{source}: {exc}") from None

    def replace(self, **overrides: Any) -> "Scenario":
        """A copy with keys replaced as :meth:`from_dict` does over this scenario."""
        return Scenario.from_dict(overrides, source=f"{self.source} with overrides {sorted(overrides)}", base=self)

    # --------------------------------------------------------------- validation
    def _validate(self) -> None:
        src = self.source

        def number(name: str, value: Any, low: float = 0.0, strict: bool = True, high: float = math.inf) -> None:
            """A finite real number (not a bool) in ``(low, high)`` (``[low, high)`` when not strict)."""
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            ok = ok and (value > low if strict else value >= low) and value < high
            if not ok:
                what = f"> {low}" if strict else f">= {low}"
                raise ScenarioError(f"{src}: {name} must be a finite number {what}"
                                    f"{f' and < {high}' if high < math.inf else ''}, got {value!r}")

        number("control_period", self.control_period)
        number("horizon", self.horizon)
        if self.horizon < self.control_period:
            raise ScenarioError(f"{src}: horizon {self.horizon} is shorter than control_period")
        number("settle_time", self.settle_time, strict=False)
        if self.substeps is not None and (not isinstance(self.substeps, int) or isinstance(self.substeps, bool)
                                          or self.substeps < 1):
            raise ScenarioError(f"{src}: substeps must be a positive integer or null, got {self.substeps!r}")
        if not isinstance(self.elbow_up, bool):
            raise ScenarioError(f"{src}: elbow_up must be true or false, got {self.elbow_up!r}")
        for name in ("torque_limit", "force_bound"):
            for v in getattr(self, name):
                number(name, v)
        for name, value in dataclasses.asdict(self.reward).items():
            number(f"reward.{name}", value, strict=name in ("error_scale", "torque_rate_scale"))
        number("termination.max_error", self.termination.max_error)
        number("termination.min_abs_sin_q2", self.termination.min_abs_sin_q2, strict=False, high=1.0)
        for key, width in self.randomize.items():
            if key not in ARM_KEYS:
                raise ScenarioError(f"{src}: randomize.{key} is not an arm parameter; known: {list(ARM_KEYS)}")
            number(f"randomize.{key} (a relative width)", width, strict=False, high=1.0)
        unknown = set(self.observation_noise) - {"x", "dx"}
        if unknown:
            raise ScenarioError(f"{src}: observation_noise has unknown key(s) {sorted(unknown)}; known: ['dx', 'x']")
        for key, std in self.observation_noise.items():
            number(f"observation_noise.{key}", std, strict=False)
        try:
            ref = self.make_reference()
            self.make_disturbance()
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"{src}: {exc}") from None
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
                raise ScenarioError(f"{src}: reference: {exc}") from None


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


def _pair(value: Any, where: str) -> tuple:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = (value, value)
    try:
        pair = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ScenarioError(f"{where} must be two numbers, got {value!r}") from None
    if len(pair) != 2 or not all(math.isfinite(v) for v in pair):
        raise ScenarioError(f"{where} must be two finite numbers, got {value!r}")
    return pair


def _arm(value: Any, default: ArmParams, where: str) -> ArmParams:
    if isinstance(value, ArmParams):
        return value
    if not isinstance(value, dict):
        raise ScenarioError(f"{where} must be a mapping of {list(ARM_KEYS)}, got {value!r}")
    unknown = sorted(set(value) - set(ARM_KEYS))
    if unknown:
        raise ScenarioError(f"{where}: unknown arm parameter(s) {unknown}; known: {list(ARM_KEYS)}")
    for key, v in value.items():
        if v is not None and (not isinstance(v, (int, float)) or isinstance(v, bool)):
            raise ScenarioError(f"{where}.{key} must be a number, got {v!r}")
    try:
        return default.replace(**value)
    except ValueError as exc:
        raise ScenarioError(f"{where}: {exc}") from None


def _sub(cls, value: Any, default, where: str):
    if isinstance(value, cls):
        return value
    if not isinstance(value, dict):
        raise ScenarioError(f"{where} must be a mapping, got {value!r}")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(value) - known)
    if unknown:
        raise ScenarioError(f"{where}: unknown key(s) {unknown}; known: {sorted(known)}")
    return dataclasses.replace(default, **value)
