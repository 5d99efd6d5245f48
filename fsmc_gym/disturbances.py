"""Task-space disturbance processes ``T_dx(t)`` [N] (paper eq. 12, Table 1; DESIGN erratum E6).

Each process is a deterministic function of time once :meth:`reset` has drawn its random parts
from the env's generator, so it is coherent in time (one phase per episode) and can be evaluated
at any Runge-Kutta stage time. ``__call__(t)`` returns ``(fx, fy)`` as plain floats (the single env's
hot path); :meth:`evaluate` is the batched form over an array of times.
"""

from __future__ import annotations

import math

import numpy as np

from fsmc_gym.config import At, flag, integer, mapping, nonnegative, pair, positive, real


class Sinusoid:
    """``T_dx = amplitude * sin(omega t + phase)`` per axis: the paper's ``4 sin t`` (Table 1).

    ``random_phase=True`` draws one phase per axis per episode, uniform on ``[0, 2 pi)``. ``omega``
    may be a range ``(low, high)`` and each axis of ``amplitude`` may be one too: drawn uniformly per
    episode. :meth:`reset` draws in this order: the phases (x, y), then omega, then the amplitudes
    (x, y), each only if random (so a process with nothing random draws nothing).
    """

    def __init__(self, amplitude=(4.0, 4.0), omega=1.0, phase=(0.0, 0.0),
                 random_phase: bool = False) -> None:
        self.amplitude_range = tuple(_as_range(a) for a in amplitude)
        self.omega_range = _as_range(omega)
        self.base_phase = tuple(float(p) for p in phase)
        self.random_phase = bool(random_phase)
        self._random_omega = self.omega_range[0] != self.omega_range[1]
        self._random_amplitude = any(lo != hi for lo, hi in self.amplitude_range)
        self.phase = self.base_phase
        self.omega = self.omega_range[0]
        self.amplitude = tuple(lo for lo, _ in self.amplitude_range)

    def reset(self, rng: np.random.Generator) -> None:
        self.phase = tuple(rng.uniform(0, 2 * np.pi, 2)) if self.random_phase else self.base_phase
        if self._random_omega:
            self.omega = float(rng.uniform(*self.omega_range))
        if self._random_amplitude:
            self.amplitude = tuple(lo if lo == hi else float(rng.uniform(lo, hi)) for lo, hi in self.amplitude_range)

    def __call__(self, t: float):
        (a0, a1), (p0, p1), wt = self.amplitude, self.phase, self.omega * t
        return a0 * math.sin(wt + p0), a1 * math.sin(wt + p1)

    def evaluate(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)[..., None]
        return np.asarray(self.amplitude) * np.sin(self.omega * t + np.asarray(self.phase))

    def random_parts(self) -> dict:
        """The random parts drawn by the last :meth:`reset` (none unless something is random)."""
        parts = {"phase": np.asarray(self.phase)} if self.random_phase else {}
        if self._random_omega:
            parts["omega"] = self.omega
        if self._random_amplitude:
            parts["amplitude"] = np.asarray(self.amplitude)
        return parts

    def evaluate_batch(self, t, parts: dict):
        """``(fx, fy)`` for ``N`` sub-envs at times ``t`` (shape ``(N,)``), each with its row of ``parts``."""
        w = parts.get("omega", self.omega)
        phase = parts.get("phase")
        amplitude = parts.get("amplitude")
        p0, p1 = self.base_phase if phase is None else (phase[:, 0], phase[:, 1])
        a0, a1 = self.amplitude if amplitude is None else (amplitude[:, 0], amplitude[:, 1])
        wt = w * t
        return a0 * np.sin(wt + p0), a1 * np.sin(wt + p1)

    def largest(self) -> tuple:
        """The largest ``|T_dx|`` per axis any draw can give [N]."""
        return tuple(max(abs(lo), abs(hi)) for lo, hi in self.amplitude_range)


def _as_range(value) -> tuple:
    if isinstance(value, (tuple, list)):
        return (float(value[0]), float(value[1]))
    return (float(value), float(value))


class Step:
    """``T_dx = magnitude`` for ``t >= time``, zero before."""

    def __init__(self, magnitude=(20.0, 20.0), time: float = 5.0) -> None:
        self.magnitude = tuple(float(m) for m in magnitude)
        self.time = float(time)

    def reset(self, rng: np.random.Generator) -> None:
        pass

    def __call__(self, t: float):
        return self.magnitude if t >= self.time else (0.0, 0.0)

    def evaluate(self, t) -> np.ndarray:
        on = (np.asarray(t, dtype=float) >= self.time)[..., None]
        return on * np.asarray(self.magnitude)

    def random_parts(self) -> dict:
        return {}

    def evaluate_batch(self, t, parts: dict):
        on = t >= self.time
        return np.where(on, self.magnitude[0], 0.0), np.where(on, self.magnitude[1], 0.0)


class Impulse:
    """A rectangular pulse of ``magnitude`` over ``[time, time + width)``."""

    def __init__(self, magnitude=(200.0, 200.0), time: float = 5.0, width: float = 0.01) -> None:
        self.magnitude = tuple(float(m) for m in magnitude)
        self.time = float(time)
        self.width = float(width)
        if self.width <= 0:
            raise ValueError(f"impulse width must be positive, got {width!r}")

    def reset(self, rng: np.random.Generator) -> None:
        pass

    def __call__(self, t: float):
        return self.magnitude if self.time <= t < self.time + self.width else (0.0, 0.0)

    def evaluate(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        on = ((t >= self.time) & (t < self.time + self.width))[..., None]
        return on * np.asarray(self.magnitude)

    def random_parts(self) -> dict:
        return {}

    def evaluate_batch(self, t, parts: dict):
        on = (t >= self.time) & (t < self.time + self.width)
        return np.where(on, self.magnitude[0], 0.0), np.where(on, self.magnitude[1], 0.0)


class BandLimitedNoise:
    """Band-limited noise: a sum of ``n_components`` sinusoids per axis with frequencies drawn
    uniformly in ``(0, cutoff_hz]`` and random phases, scaled to standard deviation ``std`` [N]."""

    def __init__(self, std=(4.0, 4.0), cutoff_hz: float = 5.0, n_components: int = 16) -> None:
        self.std = tuple(float(s) for s in std)
        self.cutoff_hz = float(cutoff_hz)
        self.n_components = int(n_components)
        if self.cutoff_hz <= 0 or self.n_components < 1:
            raise ValueError("band-limited noise needs cutoff_hz > 0 and n_components >= 1")
        self._omega = np.zeros((2, self.n_components))
        self._phase = np.zeros((2, self.n_components))
        self._amp = np.zeros((2, 1))
        self._lists: tuple = ()

    def reset(self, rng: np.random.Generator) -> None:
        self._omega = 2 * np.pi * rng.uniform(0, self.cutoff_hz, (2, self.n_components))
        self._phase = rng.uniform(0, 2 * np.pi, (2, self.n_components))
        # sum of n unit sinusoids has variance n / 2
        self._amp = np.asarray(self.std)[:, None] * math.sqrt(2.0 / self.n_components)
        self._lists = tuple((self._omega[i].tolist(), self._phase[i].tolist(), float(self._amp[i, 0]))
                            for i in range(2))

    def __call__(self, t: float):
        out = []
        for omega, phase, amp in self._lists:
            out.append(amp * sum(math.sin(w * t + p) for w, p in zip(omega, phase)))
        return out[0], out[1]

    def evaluate(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)[..., None, None]
        return np.sum(self._amp * np.sin(self._omega * t + self._phase), -1)

    def random_parts(self) -> dict:
        return {"omega": self._omega.copy(), "phase": self._phase.copy(), "amp": self._amp[:, 0].copy()}

    def evaluate_batch(self, t, parts: dict):
        """Summed component by component in :meth:`__call__`'s order, so each row equals it bitwise."""
        omega, phase, amp = parts["omega"], parts["phase"], parts["amp"]
        out = []
        for i in range(2):
            acc = 0
            for k in range(self.n_components):
                acc = acc + np.sin(omega[:, i, k] * t + phase[:, i, k])
            out.append(amp[:, i] * acc)
        return out[0], out[1]


class NoDisturbance:
    """``T_dx = 0``."""

    def reset(self, rng: np.random.Generator) -> None:
        pass

    def __call__(self, t: float):
        return (0.0, 0.0)

    def evaluate(self, t) -> np.ndarray:
        return np.zeros(np.shape(t) + (2,))

    def random_parts(self) -> dict:
        return {}

    def evaluate_batch(self, t, parts: dict):
        zero = np.zeros(np.shape(t))
        return zero, zero


DISTURBANCES = {"sinusoid": Sinusoid, "step": Step, "impulse": Impulse,
                "band_limited_noise": BandLimitedNoise, "none": NoDisturbance}


class DisturbanceBatch:
    """``n`` independent copies of one disturbance process, for the vector env.

    Sub-env ``i`` draws its random parts with its own generator through the process's own
    :meth:`reset` (so exactly as a single env would) and keeps them in row ``i`` of :attr:`parts`;
    calling the batch with times ``t`` of shape ``(n,)`` evaluates every sub-env at once with the
    process's ``evaluate_batch``, which equals its scalar ``__call__`` row by row.
    """

    def __init__(self, process, n: int) -> None:
        self.process = process
        self.n = int(n)
        self.parts: dict[str, np.ndarray] = {}

    def reset_one(self, i: int, rng: np.random.Generator) -> None:
        """Draw sub-env ``i``'s random parts from ``rng`` (the process's own ``reset``)."""
        self.process.reset(rng)
        for key, value in self.process.random_parts().items():
            if key not in self.parts:
                self.parts[key] = np.zeros((self.n,) + np.shape(value))
            self.parts[key][i] = value

    def __call__(self, t):
        """``(fx, fy)``, arrays of shape ``(n,)``, at the sub-envs' times ``t``."""
        return self.process.evaluate_batch(t, self.parts)


MAX_COMPONENTS = 1024  # band-limited noise: sinusoids per axis (each costs a sin per RK4 stage)

_PAIR = pair(real(), scalar=False)


def _number_or_range(value, at: At):
    """A number, or a range ``[low, high]`` drawn uniformly per episode -> ``float`` or ``(low, high)``."""
    if isinstance(value, (list, tuple)):
        if len(value) != 2:
            at.fail("must be a number or a range [low, high]", value)
        low, high = real()(value[0], at), real()(value[1], at)
        if low > high:
            at.fail("must be a range [low, high] with low <= high", value)
        return (low, high)
    return real()(value, at)


def _pair_or_ranges(value, at: At) -> tuple:
    """``[x, y]`` with each a number or a range ``[low, high]``."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    what = "must be two numbers [x, y] (each may be a range [low, high])"
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        at.fail(what, value)
    try:
        return tuple(_number_or_range(v, at / axis) for axis, v in zip("xy", value))
    except at.error:
        at.fail(what, value)


FIELDS = {  # the checked arguments of each kind, as written in a scenario's ``disturbance:``
    "sinusoid": {"amplitude": _pair_or_ranges, "omega": _number_or_range, "phase": _PAIR, "random_phase": flag()},
    "step": {"magnitude": _PAIR, "time": real()},
    "impulse": {"magnitude": _PAIR, "time": real(), "width": positive()},
    "band_limited_noise": {"std": pair(nonnegative(), scalar=False), "cutoff_hz": positive(),
                           "n_components": integer(1, MAX_COMPONENTS)},
    "none": {},
}


def check_disturbance(spec: dict | None, at: At | None = None) -> dict:
    """``spec`` (``{"type": name, **arguments}``; ``None`` means ``{"type": "none"}``) checked and
    normalized: pairs are two finite numbers ``[x, y]``, flags true or false, a noise ``std``
    >= 0, ``n_components`` at most :data:`MAX_COMPONENTS`; ``at.error`` (default ValueError)
    names ``disturbance.<key>``."""
    at = at or At("<disturbance>", ("disturbance",), ValueError)
    if spec is None:
        return {"type": "none"}
    spec = mapping()(spec, at)
    kind = spec.pop("type", "sinusoid")
    if kind not in DISTURBANCES:
        (at / "type").fail(f"is unknown; choose one of {', '.join(DISTURBANCES)}", kind)
    unknown = sorted(set(spec) - set(FIELDS[kind]))
    if unknown:
        at.fail(f"has unknown key(s) {unknown} for type {kind}; known: {sorted(FIELDS[kind])}")
    return {"type": kind, **{key: FIELDS[kind][key](value, at / key) for key, value in spec.items()}}


def make_disturbance(spec: dict | None, at: At | None = None):
    """Build a disturbance from ``{"type": name, **arguments}`` (checked as :func:`check_disturbance`)."""
    spec = check_disturbance(spec, at)
    return DISTURBANCES[spec.pop("type")](**spec)
