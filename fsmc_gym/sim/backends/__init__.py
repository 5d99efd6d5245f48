"""Simulation backends of the true arm, all keeping the contract of :mod:`fsmc_gym.sim.backends.base`."""

from __future__ import annotations

from fsmc_gym.sim.backends.analytic import AnalyticBackend
from fsmc_gym.sim.backends.base import Backend
from fsmc_gym.sim.backends.pymunk_backend import PymunkBackend

BACKENDS = ("analytic", "pymunk")


def make_backend(name: str, substeps: int | None = None, lag: float = 0.0, friction: tuple | None = None) -> Backend:
    """Build the backend called ``name`` (``"analytic"`` or ``"pymunk"``); ``lag`` [s] > 0 makes the
    joint torque follow a first-order lag within each period (:mod:`fsmc_gym.sim.backends.base`);
    ``friction`` (:attr:`fsmc_gym.sim.scenario.ActuatorConfig.friction`) is pymunk's (the analytic backend's integrator
    reads the scenario's friction from the step's constants)."""
    if name == "analytic":
        return AnalyticBackend(substeps=1 if substeps is None else substeps, lag=lag)
    if name == "pymunk":
        extra = {} if substeps is None else {"substeps": substeps}
        return PymunkBackend(lag=lag, friction=friction, **extra)
    raise ValueError(f"unknown backend {name!r}; choose one of {', '.join(BACKENDS)}")


__all__ = ["AnalyticBackend", "Backend", "BACKENDS", "make_backend"]
