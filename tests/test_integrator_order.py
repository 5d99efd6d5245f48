"""The integrators' order of accuracy (issue 12, item 2), measured against a much finer reference.

A fixed sequence of control periods with a time-varying torque (held over each period: zero-order
hold) and a time-varying task-space disturbance ``T_dx(t)``. Halving the integration step
``h = period / substeps`` must divide the error at the end by ~16 for RK4 (fourth order) on the single
analytic backend and on the batched (vector env) path, and by ~4 for the pymunk backend (position
Verlet, second order, as its docstring says). An RK4 that evaluates the forcing of its middle stages
at the wrong time is of lower order whenever the forcing varies in time; this test sees it.
"""

import math

import numpy as np
import pytest

from fsmc_gym.backends.analytic import AnalyticBackend, BatchedAnalyticBackend
from fsmc_gym.backends.pymunk_backend import PymunkBackend
from fsmc_gym.model import ArmParams

ARM = ArmParams(1.0, 0.8, 10.0, 8.0, 9.8, I1=10.0 * 0.02**2 / 2, I2=8.0 * 0.02**2 / 2)
# links with their centres of mass inside (not the paper's point masses at the ends): the disturbance
# then acts at the end effector with a lever arm about link 2's centre of mass
SOLID_ARM = ArmParams(1.0, 0.8, 10.0, 8.0, 9.8, I1=0.9, I2=0.45, lc1=0.55, lc2=0.35)
START = (0.3, 1.2, 1.5, -2.0)  # q1, q2 [rad], dq1, dq2 [rad/s]: far from the singularity, moving fast
PERIOD = 0.02  # control period [s]
PERIODS = 10


def torque(t):
    """The torque held over the period that starts at ``t`` [N m]: varies from period to period."""
    return 150.0 + 120.0 * math.sin(7.0 * t), 60.0 * math.cos(11.0 * t)


def disturbance(t):
    """``T_dx(t)`` [N]: fast enough that a mistimed evaluation shows (a float or an array ``t``)."""
    return 300.0 * np.sin(40.0 * t + 0.2), 250.0 * np.cos(55.0 * t)


def scalar_disturbance(t):
    fx, fy = disturbance(t)
    return float(fx), float(fy)


def run_single(backend, arm=ARM):
    backend.reset(arm, START)
    for k in range(PERIODS):
        t = k * PERIOD
        state = backend.advance(torque(t), t, PERIOD, scalar_disturbance)
    return np.array(state)


def run_batched(substeps, n=3):
    """``n`` identical arms on the vector env's path (arrays of shape ``(n,)``), row 0 returned."""
    backend = BatchedAnalyticBackend(n, ARM, substeps=substeps)
    backend.reset(list(range(n)), [ARM] * n, [START] * n)
    for k in range(PERIODS):
        t = k * PERIOD
        u1, u2 = torque(t)
        state = backend.advance(np.full(n, u1), np.full(n, u2), t, PERIOD, disturbance)
    assert np.all(state == state[:, :1])  # the rows are the same arm
    return state[:, 0].copy()


def error_ratios(final_state, substeps, reference):
    errors = [float(np.max(np.abs(final_state(s) - reference))) for s in substeps]
    return errors, [a / b for a, b in zip(errors, errors[1:])]


REFERENCE = None


def reference():
    """RK4 with 2 ** 9 steps per period: its own error is ~1e-9 of the coarsest one compared here."""
    global REFERENCE
    if REFERENCE is None:
        REFERENCE = run_single(AnalyticBackend(substeps=512))
    return REFERENCE


def test_rk4_single_backend_is_fourth_order_with_time_varying_forcing():
    errors, ratios = error_ratios(lambda s: run_single(AnalyticBackend(substeps=s)), (2, 4, 8), reference())
    assert errors[0] > 1e-7, errors  # far above round-off: the ratios measure the method
    for r in ratios:
        assert 13.0 < r < 19.0, (errors, ratios)


def test_rk4_batched_path_is_fourth_order_with_time_varying_forcing():
    errors, ratios = error_ratios(run_batched, (2, 4, 8), reference())
    assert errors[0] > 1e-7, errors
    for r in ratios:
        assert 13.0 < r < 19.0, (errors, ratios)


def test_the_disturbance_is_what_moves_the_error_here():
    """Without the disturbance the same runs are far more accurate: the test above measures the
    disturbance's timing inside the step, not only the arm's own dynamics."""
    def quiet(t):
        return 0.0, 0.0

    def run(backend):
        backend.reset(ARM, START)
        for k in range(PERIODS):
            state = backend.advance(torque(k * PERIOD), k * PERIOD, PERIOD, quiet)
        return np.array(state)

    noisy = float(np.max(np.abs(run_single(AnalyticBackend(substeps=2)) - reference())))
    still = float(np.max(np.abs(run(AnalyticBackend(substeps=2)) - run(AnalyticBackend(substeps=512)))))
    assert still < noisy / 3, (still, noisy)


@pytest.mark.parametrize("arm", [ARM, SOLID_ARM], ids=["point-masses", "solid-links"])
def test_pymunk_backend_is_second_order(arm):
    """pymunk converges to the analytic RK4 reference (an independent model of the same arm) as h^2."""
    ref = run_single(AnalyticBackend(substeps=512), arm)
    errors, ratios = error_ratios(lambda s: run_single(PymunkBackend(substeps=s), arm), (4, 8, 16), ref)
    assert errors[-1] < 1e-3, errors
    for r in ratios:
        assert 3.0 < r < 5.0, (errors, ratios)


def test_one_pymunk_substep_and_one_solver_pass_are_allowed():
    backend = PymunkBackend(substeps=1, iterations=1)
    assert (backend.substeps, backend.iterations) == (1, 1)
    assert np.all(np.isfinite(run_single(backend)))
