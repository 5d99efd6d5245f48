"""Episode metrics: their registry, the per-step reward terms and the metrics of one episode.

The metrics answer the paper's two questions, tracking and chattering (paper section 6), on the
part of the episode after the settle window (docs/design.md section 3; :func:`settle_window`, the one place
it is computed):

=========================  ==========================================================================
metric                     definition (``k`` over steps with ``t_k >= settle_time``, ``T`` their span)
=========================  ==========================================================================
``max_abs_error_{x,y}``    ``max_k |e_k|`` per task axis [m]; ``max_abs_error`` of the norm ``|e_k|``
``rmse_{x,y}``             ``sqrt(mean_k e_k^2)`` per axis [m]; ``rmse`` is the norm over both axes
``settling_time``          first time after which ``|e|`` stays below ``settle_band`` (default 1 mm) [s]
``torque_tv_rate_{1,2}``   torque total-variation rate ``sum_k |u_k - u_{k-1}| / T`` per joint [N m/s]
``hf_torque_rms_{1,2}``    chattering in N m: RMS of the joint torque's content above ``cutoff_hz``
                           (:func:`fsmc_gym.evaluation.chattering.high_frequency_rms`); ``hf_torque_rms`` is the
                           norm over both joints ``sqrt(hf_1^2 + hf_2^2)`` (the board's chattering measure)
``hf_power_share_{1,2}``   share of the torque's (mean-removed) power above ``cutoff_hz`` [0, 1]
``peak_torque_{1,2}``      ``max_k |u_k|`` [N m]
``saturated_share``        share of steps whose action reached the torque limit on some joint
``episode_return``         sum of rewards over the whole episode
``episode_length``         number of steps; ``terminated`` and ``termination_reason`` say why it ended
``predict_us``             compute time of one ``predict`` [µs]
=========================  ==========================================================================

:data:`METRICS` is the registry of these names (unit, display unit and scale, lower-is-better,
description) that every table reads: the CLI's ``evaluate``, the leaderboard, the reproduction and
training. A new metric is one entry there plus its line in :func:`episode_metrics`.

The loop that runs an agent through episodes, and fills these metrics in, is :mod:`fsmc_gym.evaluation`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from fsmc_gym.evaluation.chattering import high_frequency_rms
from fsmc_gym.util.tables import Column

# ----------------------------------------------------------------------------- the registry
UNIT_SCALES: Mapping[str, Mapping[str, float]] = MappingProxyType({
    "m": MappingProxyType({"m": 1.0, "mm": 1e3, "µm": 1e6}),
    "s": MappingProxyType({"s": 1.0, "ms": 1e3}),
})
"""Display units reachable from an SI unit, with their scale (a value in ``m`` times 1e3 is in ``mm``)."""


@dataclass(frozen=True)
class Metric:
    """One episode metric: its name (the key in :attr:`EpisodeRecord.metrics`), SI ``unit`` (``""``:
    dimensionless), the ``display`` unit tables show it in, whether lower is better (``None``: not a
    score), a short ``label`` for table headers and a one-line ``description``."""

    name: str
    unit: str
    label: str
    description: str
    lower_is_better: bool | None = True
    display: str | None = None

    @property
    def display_unit(self) -> str:
        return self.unit if self.display is None else self.display

    def scale(self, unit: str | None = None) -> float:
        """The factor from :attr:`unit` to ``unit`` (default :attr:`display_unit`)."""
        unit = self.display_unit if unit is None else unit
        if unit == self.unit:
            return 1.0
        try:
            return UNIT_SCALES[self.unit][unit]
        except KeyError:
            raise ValueError(f"metric {self.name!r} is in {self.unit!r}; it cannot be shown in {unit!r}") from None

    def header(self, unit: str | None = None) -> str:
        """``label [unit]`` (the label alone for a dimensionless metric)."""
        unit = self.display_unit if unit is None else unit
        return f"{self.label} [{unit}]" if unit else self.label

    def column(self, unit: str | None = None, header: str | None = None, digits: int = 4) -> Column:
        """A :class:`~fsmc_gym.util.tables.Column` of this metric shown in ``unit`` (default its display unit)."""
        return Column(self.name, self.header(unit) if header is None else header, scale=self.scale(unit),
                      digits=digits)


def _axes(name: str, unit: str, label: str, description: str, keys: str, **kw) -> list[Metric]:
    """One metric per task axis (``keys = "xy"``) or joint (``"12"``); ``label`` has a ``{}`` for the key."""
    return [Metric(f"{name}_{k}", unit, label.format(k), f"{description} ({'axis' if k in 'xy' else 'joint'} {k})",
                   **kw) for k in keys]


_REGISTRY = [
    Metric("max_abs_error", "m", "max error", "max over the window of the tracking error's norm |e|", display="mm"),
    *_axes("max_abs_error", "m", "max abs e_{}", "max over the window of |e| on one task axis", "xy", display="mm"),
    Metric("rmse", "m", "RMSE", "root mean square of the tracking error's norm over the window", display="mm"),
    *_axes("rmse", "m", "RMSE e_{}", "root mean square of the tracking error on one task axis", "xy", display="mm"),
    Metric("settling_time", "s", "settling time", "first time after which |e| stays below the settle band"),
    Metric("hf_torque_rms", "N m", "HF torque", "norm over both joints of the torque's RMS above the cut-off"),
    *_axes("hf_torque_rms", "N m", "HF u{}", "RMS of the torque's content above the cut-off frequency", "12"),
    *_axes("torque_tv_rate", "N m/s", "TV {}", "torque total-variation rate sum |u_k - u_k-1| / T", "12"),
    *_axes("hf_power_share", "", "HF {}", "share of the torque's power above the cut-off frequency", "12"),
    *_axes("peak_torque", "N m", "peak u{}", "max over the window of |u|", "12"),
    Metric("saturated_share", "", "saturated", "share of the window's steps with a torque at its limit"),
    Metric("episode_return", "", "return", "sum of the rewards over the whole episode", lower_is_better=False),
    Metric("episode_length", "steps", "steps", "number of steps of the episode", lower_is_better=None),
    Metric("predict_us", "µs", "µs/action", "compute time of one predict on one observation"),
]
METRICS: Mapping[str, Metric] = MappingProxyType({m.name: m for m in _REGISTRY})
"""Every episode metric by name, in the order tables show them."""


def metric(name: str) -> Metric:
    """The registered :class:`Metric` called ``name``; a ``KeyError`` naming it and the known ones."""
    try:
        return METRICS[name]
    except KeyError:
        raise KeyError(f"no metric {name!r}; registered: {sorted(METRICS)}") from None


# ----------------------------------------------------------------------------- the settle window
WINDOW_TOLERANCE = 1e-12
"""Slack [s] on ``t >= settle_time``, so that a step landing on the settle time by rounding counts."""


def settle_window(t: np.ndarray, settle_time: float) -> np.ndarray:
    """The steps whose metrics count: ``t_k >= settle_time``, without row 0 (the reset, before any
    torque was applied). The one definition of the window (docs/design.md section 3)."""
    window = np.asarray(t) >= settle_time - WINDOW_TOLERANCE
    if window.size:
        window[0] = False
    return window


def require_metric_window(horizon: float, settle_time: float, where: str = "the scenario") -> None:
    """A ``ValueError`` naming ``where`` when ``horizon`` leaves no step after the settle window."""
    if not horizon > settle_time:
        raise ValueError(f"{where}: horizon {horizon:g} s leaves no time after the settle window "
                         f"(settle_time {settle_time:g} s) for the metrics; use a horizon above {settle_time:g} s")


# ----------------------------------------------------------------------------- per-step terms
@dataclass
class EpisodeRecord:
    """Arrays of one episode, index ``k`` for the state after step ``k`` (``k = 0`` is the reset)."""

    t: np.ndarray
    q: np.ndarray
    x: np.ndarray
    x_ref: np.ndarray
    torque: np.ndarray  # torque applied over step k (row 0 is the reset's zero)
    action: np.ndarray
    reward: np.ndarray
    tracking: np.ndarray
    chattering: np.ndarray
    saturated: np.ndarray
    terminated: bool
    termination_reason: str | None
    predict_seconds: float
    metrics: dict = field(default_factory=dict)

    @property
    def error(self) -> np.ndarray:
        return self.x - self.x_ref


def high_frequency_power_share(signal: np.ndarray, dt: float, cutoff_hz: float) -> float:
    """Share of the mean-removed ``signal``'s power (periodogram) at frequencies above ``cutoff_hz``."""
    signal = np.asarray(signal, dtype=float)
    if signal.size < 4:
        return float("nan")
    spectrum = np.abs(np.fft.rfft(signal - signal.mean())) ** 2
    freqs = np.fft.rfftfreq(signal.size, dt)
    total = spectrum.sum()
    return float(spectrum[freqs > cutoff_hz].sum() / total) if total > 0 else 0.0


def settling_time(t: np.ndarray, error_norm: np.ndarray, band: float) -> float:
    """First time after which ``error_norm`` stays below ``band`` to the end; ``inf`` if never."""
    outside = np.nonzero(error_norm >= band)[0]
    if outside.size == 0:
        return float(t[0])
    last = outside[-1]
    return float(t[last + 1]) if last + 1 < t.size else float("inf")


WINDOW_METRICS = ("max_abs_error_x", "max_abs_error_y", "rmse_x", "rmse_y", "rmse", "max_abs_error",
                  "torque_tv_rate_1", "hf_power_share_1", "hf_torque_rms_1", "peak_torque_1",
                  "torque_tv_rate_2", "hf_power_share_2", "hf_torque_rms_2", "peak_torque_2", "hf_torque_rms",
                  "saturated_share")
"""The metrics over the window after the settle time: NaN when it holds fewer than two steps (an
episode that terminated before it), so every key is always there."""


def episode_metrics(rec: EpisodeRecord, dt: float, settle_time: float, cutoff_hz: float = 10.0,
                    settle_band: float = 1e-3) -> dict:
    """The metrics of the module docstring's table for one recorded episode; those of
    :data:`WINDOW_METRICS` are NaN when the window holds fewer than two steps."""
    window = settle_window(rec.t, settle_time)
    e = rec.error
    out: dict = {"episode_return": float(rec.reward[1:].sum()), "episode_length": int(rec.t.size - 1),
                 "terminated": bool(rec.terminated), "termination_reason": rec.termination_reason,
                 "settling_time": settling_time(rec.t[1:], np.linalg.norm(e[1:], axis=-1), settle_band),
                 "predict_us": 1e6 * rec.predict_seconds / max(rec.t.size - 1, 1)}
    out.update(dict.fromkeys(WINDOW_METRICS, math.nan))
    if window.sum() < 2:
        return out
    ew, uw = e[window], rec.torque[window]
    span = float(rec.t[window][-1] - rec.t[window][0]) or dt
    for i, axis in enumerate("xy"):
        out[f"max_abs_error_{axis}"] = float(np.max(np.abs(ew[:, i])))
        out[f"rmse_{axis}"] = float(np.sqrt(np.mean(ew[:, i] ** 2)))
    out["rmse"] = float(np.sqrt(np.mean(np.sum(ew**2, -1))))
    out["max_abs_error"] = float(np.max(np.linalg.norm(ew, axis=-1)))
    for j in range(2):
        out[f"torque_tv_rate_{j + 1}"] = float(np.abs(np.diff(uw[:, j])).sum() / span)
        out[f"hf_power_share_{j + 1}"] = high_frequency_power_share(uw[:, j], dt, cutoff_hz)
        out[f"hf_torque_rms_{j + 1}"] = high_frequency_rms(uw[:, j], dt, cutoff_hz)
        out[f"peak_torque_{j + 1}"] = float(np.max(np.abs(uw[:, j])))
    out["hf_torque_rms"] = float(math.hypot(out["hf_torque_rms_1"], out["hf_torque_rms_2"]))
    out["saturated_share"] = float(np.mean(rec.saturated[window]))
    return out


def _saturated(action: np.ndarray) -> np.ndarray:
    """Whether a step's command reached the torque limit on some joint: its action at or beyond
    ``+-1`` (the env clips it there; ``action``: ``(..., n)``). Not the applied torque: behind a
    first-order lag it approaches the clipped command and never reaches it, so a share read off it
    was 0 on every scenario with a lag, however often the command was clipped."""
    return np.any(np.abs(action) >= 1.0, axis=-1)


def record_episode(steps: dict, terminated: bool, reason: str | None, predict_seconds: float, dt: float,
                   settle_time: float, cutoff_hz: float) -> EpisodeRecord:
    """An :class:`EpisodeRecord` from per-step arrays (row 0: the reset), with its metrics filled in."""
    torque = np.asarray(steps["torque"], dtype=float)
    rec = EpisodeRecord(t=np.asarray(steps["t"], dtype=float), q=np.asarray(steps["q"]), x=np.asarray(steps["x"]),
                        x_ref=np.asarray(steps["x_ref"]), torque=torque, action=np.asarray(steps["action"]),
                        reward=np.asarray(steps["reward"]), tracking=np.asarray(steps["tracking"]),
                        chattering=np.asarray(steps["chattering"]), saturated=_saturated(np.asarray(steps["action"])),
                        terminated=bool(terminated), termination_reason=reason, predict_seconds=predict_seconds)
    rec.saturated[0] = False
    rec.metrics = episode_metrics(rec, dt, settle_time, cutoff_hz=cutoff_hz)
    return rec


__all__ = ["EpisodeRecord", "METRICS", "Metric", "UNIT_SCALES", "WINDOW_METRICS", "WINDOW_TOLERANCE", "episode_metrics",
           "high_frequency_power_share", "metric", "record_episode", "require_metric_window",
           "settle_window", "settling_time"]
