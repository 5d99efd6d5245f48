"""The simulation backends against closed forms and against each other (issue 12).

Oracles: a rigid spin without gravity, held by the torque ``u = V(q, q') q'`` (paper eq. 1), is the
exact solution ``q1(t) = q1 + w t``, ``q2`` fixed, which RK4 integrates to rounding; the torque lag's
weights at the period's ends (``g(0) = 0``, ``g(dt) = 1`` exactly) and a lag whose start equals the
command being the held torque; the pymunk backend (no equation of :mod:`fsmc_gym.model`) against the
analytic one on short horizons, with a lag that starts from ``reset``'s torque, with a disturbance on
one axis only, with several substeps; the contract's types (plain floats out whatever numbers come
in), the number of disturbance evaluations ``force_at_start`` saves, the batched backend's shared
constants (floats while every arm is the same); the refusals of bad ``substeps``, ``iterations`` and
``lag`` values, naming the value; :func:`fsmc_gym.backends.make_backend`'s defaults and refusal.
Every test runs a few dozen control periods at most.
"""

import math
import re

import numpy as np
import pytest

from fsmc_gym.backends import BACKENDS, make_backend
from fsmc_gym.backends.analytic import AnalyticBackend, BatchedAnalyticBackend, TrigCache, lag_weights
from fsmc_gym.backends.pymunk_backend import DEFAULT_ITERATIONS, DEFAULT_SUBSTEPS, PymunkBackend
from fsmc_gym.model import ArmParams

RHO = 0.02  # point masses as discs of this radius: pymunk needs I > 0, both backends get the same arm
ARM = ArmParams(1.0, 0.8, 10.0, 8.0, 9.8, I1=10.0 * RHO**2 / 2, I2=8.0 * RHO**2 / 2)
START = (0.4, 1.3, 0.8, -1.1)
DT = 1e-3


def zero(t):
    return (0.0, 0.0)


def run(backend, torques, disturbance=zero, state=START, arm=ARM, torque0=(0.0, 0.0), dt=DT):
    """Reset ``backend`` (lag from ``torque0``) and return its states after each period, ``(n, 4)``."""
    backend.reset(arm, state, torque=torque0)
    return np.array([backend.advance(u, k * dt, dt, disturbance) for k, u in enumerate(torques)])


# ----------------------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("substeps", [1, 3])
def test_a_rigid_spin_held_by_the_velocity_torque_is_uniform_rotation(substeps):
    """``g = 0``, ``q2' = 0``: ``V q' = (0, m2 L1 r2 sin q2 w^2)``; that torque gives ``q'' = 0``, so
    ``q1 = q1(0) + w t`` exactly and RK4 (exact on a linear solution) follows it to rounding."""
    arm = ARM.replace(g=0.0)
    q1, q2, w = 0.3, 1.1, 2.5
    u = (0.0, arm.m2 * arm.L1 * arm.r2 * math.sin(q2) * w * w)
    states = run(AnalyticBackend(substeps=substeps), [u] * 20, state=(q1, q2, w, 0.0), arm=arm)
    t = DT * np.arange(1, 21)
    np.testing.assert_allclose(states[:, 0], q1 + w * t, rtol=0, atol=1e-13)
    np.testing.assert_allclose(states[:, 1:], np.tile([q2, w, 0.0], (20, 1)), rtol=0, atol=1e-12)


def test_the_lag_weights_end_exactly_at_the_periods_ends():
    """``g(0) = 0`` and ``g(dt) = 1`` exactly, also where ``substeps * (dt / substeps) != dt``
    (0.013 s in 26 substeps with a 0.1 s lag: the exponential there rounds to 1 + 2.2e-16)."""
    weights = lag_weights(0.1, 0.013, 26)
    assert len(weights) == 26
    assert weights[0][0] == 0.0 and weights[-1][2] == 1.0
    h = 0.013 / 26
    for k, (g0, gm, g1) in enumerate(weights[1:-1], start=1):
        for s, g in ((k * h, g0), ((k + 0.5) * h, gm), ((k + 1) * h, g1)):
            assert g == pytest.approx(math.expm1(-s / 0.1) / math.expm1(-0.013 / 0.1), rel=1e-13)


@pytest.mark.parametrize("substeps", [1, 2])
def test_a_lag_that_starts_at_the_command_holds_the_torque(substeps):
    """``u(t + s) = u_cmd + (u_0 - u_cmd) exp(-s / lag)`` is ``u_cmd`` when ``u_0 = u_cmd``: bitwise the
    held torque's run; started from ``reset``'s other torque the arm moves otherwise."""
    u = (180.0, -50.0)
    held = run(AnalyticBackend(substeps=substeps), [u] * 10)
    lagged = run(AnalyticBackend(substeps=substeps, lag=0.004), [u] * 10, torque0=u)
    assert np.array_equal(held, lagged)
    from_zero = run(AnalyticBackend(substeps=substeps, lag=0.004), [u] * 10)
    assert np.abs(from_zero - held).max() > 1e-4


# ----------------------------------------------------------------------------- pymunk vs analytic
STEPS = [(200.0, -60.0)] * 15 + [(-150.0, 90.0)] * 15  # one jump of the command mid-run


@pytest.mark.parametrize("torque0", [(0.0, 0.0), (120.0, 40.0), (-30.0, 70.0)])
def test_pymunk_lag_follows_the_analytic_lag_from_resets_torque(torque0):
    """The lag's start is ``reset``'s ``torque`` on both joints, and pymunk's per-kick lag follows the
    analytic backend's per-stage lag: within 2e-6 rad over 30 periods (pymunk's own second-order
    error at 4 substeps is 6e-7 to 1e-6 rad here), while a lag started 20 N m away on either joint is
    2e-5 rad away or more, and no lag 2e-4."""
    lag = 0.003
    ref = run(AnalyticBackend(substeps=2, lag=lag), STEPS, torque0=torque0)
    got = run(PymunkBackend(substeps=4, lag=lag), STEPS, torque0=torque0)
    assert np.abs(got[:, :2] - ref[:, :2]).max() < 2e-6
    for other in ((torque0[0] + 20.0, torque0[1]), (torque0[0], torque0[1] + 20.0)):
        assert np.abs(run(PymunkBackend(substeps=4, lag=lag), STEPS, torque0=other)[:, :2]
                      - got[:, :2]).max() > 1e-5
    assert np.abs(run(PymunkBackend(substeps=4), STEPS)[:, :2] - got[:, :2]).max() > 1e-4


@pytest.mark.parametrize("substeps", [1, 3])
def test_pymunk_lag_is_the_held_torque_of_the_lags_closed_form_at_each_kick(substeps):
    """``substeps`` lagged pymunk steps of a period ``dt`` are ``substeps`` held periods of ``h = dt /
    substeps`` (one pymunk step each: the same drift-kick sequence) whose torque is the closed form
    ``u0 + (u_end - u0) (1 - exp(-s / lag)) / (1 - exp(-dt / lag))`` at the kick, ``s = (k + 1/2) h``;
    the period changes mid-run (the kicks' weights are per period)."""
    lag = 0.002
    lagged, held = PymunkBackend(substeps=substeps, lag=lag), PymunkBackend(substeps=1)
    u0 = (50.0, 10.0)
    lagged.reset(ARM, START, torque=u0)
    held.reset(ARM, START)
    t = 0.0
    for u, dt in zip(STEPS, [DT] * 10 + [2 * DT] * 10 + [DT] * 10):
        h = dt / substeps
        for k in range(substeps):
            g = math.expm1(-(k + 0.5) * h / lag) / math.expm1(-dt / lag)
            inner = held.advance((u0[0] + (u[0] - u0[0]) * g, u0[1] + (u[1] - u0[1]) * g), t + k * h, h, zero)
        np.testing.assert_allclose(lagged.advance(u, t, dt, zero), inner, rtol=0, atol=1e-12)
        t, u0 = t + dt, u


@pytest.mark.parametrize("force", [(0.0, 40.0), (40.0, 0.0)])
def test_pymunk_disturbance_on_one_axis_only(force):
    """A task-space force with one zero component still acts (``-T_dx`` at the end effector)."""
    disturbance = lambda t: force  # noqa: E731
    u = [(100.0, 30.0)] * 20
    ref = run(AnalyticBackend(), u, disturbance)
    got = run(PymunkBackend(), u, disturbance)
    free = run(AnalyticBackend(), u)
    gap = np.abs(got[:, :2] - ref[:, :2]).max()
    assert gap < 1e-6 and np.abs(free[:, :2] - got[:, :2]).max() > 100 * gap


# ---------------------------------------------------------------------------------- the contract
@pytest.mark.parametrize("lag", [0.0, 0.004])
@pytest.mark.parametrize("torque", [(np.float64(100.0), 20.0), (100.0, np.float64(20.0)), (100, 20)])
def test_states_are_plain_floats_whatever_numbers_the_torque_holds(lag, torque):
    """The state is ``(q1, q2, dq1, dq2)`` as plain floats (base contract), for numpy or int torques,
    held or lagged; the values are those of the float torque."""
    ref = AnalyticBackend(lag=lag)
    ref.reset(ARM, START)
    expected = ref.advance((100.0, 20.0), 0.0, DT, zero)
    b = AnalyticBackend(lag=lag)
    b.reset(ARM, START)
    state = b.advance(torque, 0.0, DT, zero)
    assert [type(v) for v in state] == [float] * 4 and state == b.state
    np.testing.assert_allclose(state, expected, rtol=1e-15, atol=0)


@pytest.mark.parametrize("lag", [0.0, 0.004])
@pytest.mark.parametrize("substeps", [1, 3])
def test_force_at_start_saves_one_disturbance_evaluation_and_force_at_end_is_the_last(lag, substeps):
    """Each RK4 substep ``k`` evaluates ``T_dx`` at its middle ``t + (k + 1/2) h`` and its end
    ``t + (k + 1) h``, the last one at the caller's ``t_end``; the start is the caller's
    ``force_at_start`` when given (one evaluation fewer); ``force_at_end`` is ``T_dx(t_end)``."""
    calls = []

    def disturbance(t):
        calls.append(t)
        return (3.0 * t, -2.0 * t)

    t, t_end = 0.7, 0.7 + DT + 1e-12  # the caller's end time differs from t + dt: it is where the last is
    h = DT / substeps
    stages = [s for k in range(substeps) for s in (t + k * h + 0.5 * h, t + k * h + h)]
    stages[-1] = t_end
    for given in (None, (0.0, 0.0)):
        b = AnalyticBackend(substeps=substeps, lag=lag)
        b.reset(ARM, START)
        calls.clear()
        b.advance((10.0, 5.0), t, DT, disturbance, force_at_start=given, t_end=t_end)
        assert calls == ([t] if given is None else []) + stages
        assert b.force_at_end == (3.0 * t_end, -2.0 * t_end)
    b.advance((10.0, 5.0), t, DT, disturbance)  # no t_end: the last stage at t + dt
    assert calls[-1] == t + DT


def test_trig_cache_serves_its_two_angles_and_computes_any_other():
    q1, q2, other = np.array([0.1, 0.2]), np.array([1.0, 1.5]), np.array([2.0, -0.5])
    cache = TrigCache(q1, q2)
    for fn in ("cos", "sin"):
        for x in (q1, q2, other, other.copy()):
            assert np.array_equal(getattr(cache, fn)(x), getattr(np, fn)(x))
    assert np.array_equal(cache.sqrt(other * other), np.abs(other))  # every other function is numpy's


def test_batched_backend_keeps_float_constants_while_every_arm_is_the_same():
    """:attr:`dc` is floats while the arms are shared (the cheap path), rows once one differs; the
    values are the same either way."""
    b = BatchedAnalyticBackend(3, ARM)
    assert all(type(v) is float for v in b.dc) and all(type(v) is float for v in b.dc_at([0, 2]))
    b.reset([0, 1, 2], [ARM] * 3, [START] * 3)
    assert all(type(v) is float for v in b.dc)
    shared = b.dc
    b.reset([1], [ARM.replace(m2=9.0)], [START])
    assert all(np.shape(v) == (3,) for v in b.dc)
    assert [float(v[0]) for v in b.dc] == list(shared)
    assert [float(v[0]) for v in b.dc_at(np.array([1]))] == list(ARM.replace(m2=9.0).constants())


def test_batched_reset_restarts_the_lag_of_both_joints_from_zero():
    """After ``reset`` a sub-env's lag starts from zero torque on both joints, as a fresh backend's."""
    lag, u = 0.004, (np.full(2, 150.0), np.full(2, -80.0))
    used = BatchedAnalyticBackend(2, ARM, lag=lag)
    used.reset([0, 1], [ARM] * 2, [START] * 2)
    used.advance(u[0].copy(), u[1].copy(), 0.0, DT, lambda t: (0.0, 0.0))
    used.reset([0, 1], [ARM] * 2, [START] * 2)
    fresh = BatchedAnalyticBackend(2, ARM, lag=lag)
    fresh.reset([0, 1], [ARM] * 2, [START] * 2)
    for b in (used, fresh):
        b.advance(np.full(2, 40.0), np.full(2, 30.0), 0.0, DT, lambda t: (0.0, 0.0))
    assert np.array_equal(used.state, fresh.state)


def test_batched_lagged_backend_leaves_the_callers_torque_arrays_alone():
    """The lag keeps the period's torques for the next period; a later ``reset`` must not write into
    the arrays the caller passed (it once zeroed them in place)."""
    u1, u2 = np.full(2, 150.0), np.full(2, -80.0)
    b = BatchedAnalyticBackend(2, ARM, lag=0.004)
    b.reset([0, 1], [ARM] * 2, [START] * 2)
    b.advance(u1, u2, 0.0, DT, lambda t: (0.0, 0.0))
    b.reset([0], [ARM], [START])
    assert u1.tolist() == [150.0, 150.0] and u2.tolist() == [-80.0, -80.0]


# ---------------------------------------------------------------------------------- the refusals
BAD_LAGS = [-0.001, float("inf"), float("nan"), True, "0.01", None]


@pytest.mark.parametrize("backend", [AnalyticBackend, PymunkBackend])
@pytest.mark.parametrize("bad", BAD_LAGS)
def test_bad_lag_is_refused_naming_it(backend, bad):
    with pytest.raises(ValueError, match=r"lag must be a finite time constant >= 0 s, got " + re.escape(repr(bad))):
        backend(lag=bad)


@pytest.mark.parametrize("bad", BAD_LAGS)
def test_batched_backend_refuses_a_bad_lag(bad):
    with pytest.raises(ValueError, match=r"lag.*" + re.escape(repr(bad))):
        BatchedAnalyticBackend(2, ARM, lag=bad)


@pytest.mark.parametrize("bad", [0, -2, 1.5, True])
def test_analytic_refuses_bad_substeps_naming_them(bad):
    with pytest.raises(ValueError, match=r"analytic backend: substeps must be a positive integer, got "
                       + re.escape(repr(bad))):
        AnalyticBackend(substeps=bad)


@pytest.mark.parametrize("field", ["substeps", "iterations"])
@pytest.mark.parametrize("bad", [0, -1, 2.5, "3", None, False])
def test_pymunk_refuses_bad_substeps_and_iterations_naming_them(field, bad):
    with pytest.raises(ValueError, match=rf"pymunk backend: {field} must be a positive integer, got "
                       + re.escape(repr(bad))):
        PymunkBackend(**{field: bad})


def test_good_values_are_kept_as_numbers_of_their_kind():
    b = PymunkBackend(substeps=3.0, iterations=4, lag=1)
    assert (b.substeps, b.iterations, b.lag) == (3, 4, 1.0) and type(b.substeps) is int and type(b.lag) is float
    a = AnalyticBackend(substeps=2.0, lag=0)
    assert (a.substeps, a.lag) == (2, 0.0) and type(a.substeps) is int and type(a.lag) is float


def test_pymunk_advance_before_reset_is_refused():
    with pytest.raises(RuntimeError, match="reset"):
        PymunkBackend().advance((0.0, 0.0), 0.0, DT, zero)


# ---------------------------------------------------------------------------------- make_backend
def test_make_backend_defaults_and_arguments():
    a = make_backend("analytic")
    assert isinstance(a, AnalyticBackend) and (a.substeps, a.lag) == (1, 0.0)
    a = make_backend("analytic", substeps=4, lag=0.01)
    assert isinstance(a, AnalyticBackend) and (a.substeps, a.lag) == (4, 0.01)
    p = make_backend("pymunk")
    assert isinstance(p, PymunkBackend) and (p.substeps, p.iterations, p.lag) == (DEFAULT_SUBSTEPS,
                                                                                  DEFAULT_ITERATIONS, 0.0)
    p = make_backend("pymunk", substeps=5, lag=0.02)
    assert isinstance(p, PymunkBackend) and (p.substeps, p.lag) == (5, 0.02)
    p = make_backend("pymunk", lag=0.03)
    assert (p.substeps, p.lag) == (DEFAULT_SUBSTEPS, 0.03)
    assert BACKENDS == ("analytic", "pymunk") and DEFAULT_SUBSTEPS != 1


@pytest.mark.parametrize("bad", ["Analytic", "PYMUNK", "mujoco", ""])
def test_make_backend_refuses_an_unknown_name_naming_it_and_the_choices(bad):
    with pytest.raises(ValueError, match=re.escape(f"unknown backend {bad!r}; choose one of analytic, pymunk")):
        make_backend(bad)


def test_batched_backend_defaults_to_the_single_backends_one_substep_and_follows_it_bitwise():
    single = AnalyticBackend()
    batched = BatchedAnalyticBackend(2, ARM)
    assert batched.substeps == single.substeps == 1 and batched.lag == 0.0
    single.reset(ARM, START)
    batched.reset([0, 1], [ARM] * 2, [START] * 2)
    for k in range(3):
        s = single.advance((120.0, -30.0), k * DT, DT, zero)
        b = batched.advance(np.full(2, 120.0), np.full(2, -30.0), k * DT, DT, lambda t: (0.0, 0.0))
    assert b[:, 0].tolist() == list(s) == b[:, 1].tolist()
