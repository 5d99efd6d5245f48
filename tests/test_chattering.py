"""The chattering measure in N m (fsmc_gym.chattering) against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fsmc_gym.chattering import high_frequency_rms

DT = 1e-3
T = np.arange(9000) * DT          # the paper board's 9 s after the settle window


@pytest.mark.parametrize("freq, amplitude", [(37.0, 3.0), (120.0, 0.5), (480.0, 20.0)])
def test_a_sinusoid_above_the_cutoff_reads_its_rms(freq, amplitude):
    u = amplitude * np.sin(2 * np.pi * freq * T + 0.3)
    assert high_frequency_rms(u, DT, 10.0) == pytest.approx(amplitude / math.sqrt(2), rel=2e-3)


def test_a_sinusoid_below_the_cutoff_reads_about_zero():
    u = 40.0 * np.sin(2 * np.pi * 3.0 * T)
    assert high_frequency_rms(u, DT, 10.0) < 1e-8


def test_the_smooth_reference_torque_leaks_nothing():
    """A paper-like slow torque: offset, drift and 1 rad/s harmonics of 100 N m, over 1.4 periods."""
    u = 150.0 + 3.0 * T + 100.0 * np.sin(T + 0.4) + 30.0 * np.cos(2 * T)
    assert high_frequency_rms(u, DT, 10.0) < 1e-8


def test_a_sum_reads_only_its_high_part_between_cutoff_and_twice_it():
    """Components below, between fc and 2 fc, and far above: the RMS counts the last two only, so a
    cut-off doubled inside the measure would lose the 15 Hz part."""
    low, mid, high = 50.0, 2.0, 1.5
    u = low * np.sin(2 * np.pi * 0.5 * T) + mid * np.sin(2 * np.pi * 15.0 * T) + high * np.cos(2 * np.pi * 90.0 * T)
    expected = math.sqrt(mid ** 2 / 2 + high ** 2 / 2)
    assert high_frequency_rms(u, DT, 10.0) == pytest.approx(expected, rel=3e-3)
    assert high_frequency_rms(u, DT, 20.0) == pytest.approx(high / math.sqrt(2), rel=3e-3)


def test_white_noise_reads_its_share_of_the_band():
    sigma = 2.0
    u = np.random.default_rng(0).normal(0.0, sigma, T.size)
    expected = sigma * math.sqrt(1 - 10.0 / 500.0)
    assert high_frequency_rms(u, DT, 10.0) == pytest.approx(expected, rel=0.03)


def test_scales_linearly_with_the_chatter_and_not_with_the_slow_torque():
    chatter = np.sign(np.sin(2 * np.pi * 60.0 * T))        # a square wave: harmonics far above
    slow = 200.0 * np.sin(T)
    a = high_frequency_rms(slow + chatter, DT, 10.0)
    assert high_frequency_rms(slow + 3 * chatter, DT, 10.0) == pytest.approx(3 * a, rel=1e-3)
    assert high_frequency_rms(5 * slow + chatter, DT, 10.0) == pytest.approx(a, rel=1e-3)
    assert a == pytest.approx(1.0, rel=0.02)               # a unit square wave has RMS 1, all of it HF


def test_bad_input_is_named():
    assert math.isnan(high_frequency_rms(np.ones(15), DT, 10.0))
    with pytest.raises(ValueError, match="1-D"):
        high_frequency_rms(np.ones((4, 4)), DT, 10.0)
    with pytest.raises(ValueError, match="dt"):
        high_frequency_rms(np.ones(100), 0.0, 10.0)


def test_a_cubic_drift_over_a_short_window_is_removed_before_the_window():
    """Over 0.3 s the window's main lobe (about 4 bins of 3.3 Hz each side) reaches past 10 Hz, so a
    trend left in the signal would leak; the cubic fit removes a drift up to degree 3 exactly."""
    t = np.arange(300) * DT
    k = np.linspace(-1.0, 1.0, t.size)
    drift = 80.0 + 50.0 * k + 30.0 * k ** 2 + 40.0 * k ** 3
    tone = np.sin(2 * np.pi * 150.0 * t)
    assert high_frequency_rms(drift + tone, DT, 10.0) == pytest.approx(1 / math.sqrt(2), rel=1e-2)


def test_a_nyquist_tone_is_counted_once():
    """``(-1)^n`` (the Nyquist frequency, 500 Hz at 1 ms) has RMS 1; its bin has no negative twin."""
    u = np.cos(np.pi * np.arange(4000))
    assert high_frequency_rms(u, DT, 10.0) == pytest.approx(1.0, rel=1e-3)


def test_content_exactly_at_the_cutoff_is_not_counted():
    """A tone centred on the cut-off's bin spreads symmetrically over the window's main lobe: the
    bins strictly above hold less than half of its power (the centre bin is left out)."""
    n = 4000
    fc = 25 / (n * DT)                  # exactly bin 25
    u = np.sin(2 * np.pi * fc * np.arange(n) * DT)
    share = high_frequency_rms(u, DT, fc) ** 2 / 0.5
    assert 0.2 < share < 0.5


def test_the_cutoff_may_be_zero_and_must_be_finite_and_non_negative():
    """``cutoff_hz = 0`` counts every bin but DC: white noise then reads its whole std; a negative,
    infinite or nan cut-off is refused by name."""
    u = np.random.default_rng(1).normal(0.0, 2.0, T.size)
    assert high_frequency_rms(u, DT, 0.0) == pytest.approx(2.0, rel=0.03)
    assert high_frequency_rms(u, DT, 0.5) == pytest.approx(2.0, rel=0.03)   # a cut-off below 1 Hz is valid
    for bad in (-1.0, float("inf"), float("nan")):
        with pytest.raises(ValueError, match="cutoff_hz"):
            high_frequency_rms(u, DT, bad)


def test_the_shortest_signal_with_an_estimate():
    """``MIN_SAMPLES`` (16) samples give a number; one fewer gives nan."""
    u = np.sin(2 * np.pi * 250.0 * np.arange(16) * DT)
    assert math.isfinite(high_frequency_rms(u, DT, 10.0))
    assert math.isnan(high_frequency_rms(u[:15], DT, 10.0))
