"""The analytic backend: the exact joint-space dynamics (paper eq. 1-4) integrated by classic RK4.

Its integrator is compiled into the step itself (:func:`fsmc_gym.functional.advance`, over
:func:`fsmc_gym.model.forward_dynamics`): this class only names the backend and checks its
settings. One RK4 step per 1 ms control period is accurate to about 1e-13 rad in the paper scenario
(``docs/design.md``), so ``substeps`` defaults to 1. With an actuator lag the torque follows the
lag's exponential, which every Runge-Kutta stage evaluates at its own time (exact).
"""

from __future__ import annotations

import math


class AnalyticBackend:
    """The compiled RK4 of :mod:`fsmc_gym.functional` (``compiled = True``: the envs' step integrates)."""

    name = "analytic"
    compiled = True

    def __init__(self, substeps: int = 1, lag: float = 0.0) -> None:
        if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
            raise ValueError(f"analytic backend: substeps must be a positive integer, got {substeps!r}")
        if isinstance(lag, bool) or not (isinstance(lag, (int, float)) and math.isfinite(lag) and lag >= 0):
            raise ValueError(f"analytic backend: the torque lag must be a finite time constant >= 0 s, got {lag!r}")
        self.substeps, self.lag = int(substeps), float(lag)
