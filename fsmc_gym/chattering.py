"""Chattering in physical units: the RMS of a joint torque's content above a cut-off [N m].

The paper judges chattering by eye on torque plots (section 6, Figs. 5-11). A ratio such as the
share of the torque's power above the cut-off is tied to the task's own slow torque (the same
chatter reads small beside a large gravity torque and large beside a small one); this measure is
the high-frequency torque itself, in N m, so that it compares controllers across tasks.

Estimate: a cubic trend is removed (least squares), the signal is tapered with the cube of a Hann
window (``w = sin^6(pi n / N)``: side lobes fall as ``1/f^7``, main lobe about 4 bins wide each side),
and the one-sided power spectrum above ``cutoff_hz`` is summed with the window's power normalization
(Parseval):

    hf_rms^2 = sum_{f_k > f_c} |X_k|^2 / (N sum_n w_n^2)     X = rfft(w (x - trend)), one-sided

Why this window: with a plain Hann window (``1/f^3``) the smooth torque of the paper's 1 rad/s
circle, about 100 N m, leaks 2e-5 N m past a 10 Hz cut-off over the 9 s board window, so every smooth
controller read the same 2.0e-5 N m. With ``Hann^3`` and the cubic trend removed the floor falls
below 1e-11 N m, and the paper scenario's smooth controllers read what they really hold (ctc 4e-12,
bl-smc-wide 1e-11, bl-smc-mid 5e-11, fsmc 1.6e-7, ppo 8e-6 N m on joint 1; the estimate no longer
moves with ``Hann^4``).

For ``x = a sin(2 pi f t)`` with ``f`` well above ``f_c`` (a few bins) this is ``a / sqrt(2)``; for
white noise of standard deviation ``sigma`` it is ``sigma sqrt(1 - f_c / f_Nyquist)``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["high_frequency_rms"]

MIN_SAMPLES = 16
"""Below this many samples the estimate is not defined (``nan``)."""
TREND_DEGREE = 3
"""Degree of the least-squares polynomial removed before the window (module docstring)."""


def high_frequency_rms(signal, dt: float, cutoff_hz: float) -> float:
    """RMS [unit of ``signal``] of ``signal``'s content above ``cutoff_hz``, sampled every ``dt`` s
    (module docstring: detrended, Hann-windowed periodogram, power-normalized)."""
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"high_frequency_rms: signal must be 1-D, got shape {x.shape}")
    if not (dt > 0 and math.isfinite(dt)) or not (cutoff_hz >= 0 and math.isfinite(cutoff_hz)):
        raise ValueError(f"high_frequency_rms: dt must be positive and cutoff_hz non-negative, got {dt!r}, {cutoff_hz!r}")
    n = x.size
    if n < MIN_SAMPLES:
        return float("nan")
    k = np.linspace(-1.0, 1.0, n)
    x = x - np.polyval(np.polyfit(k, x, TREND_DEGREE), k)
    w = np.hanning(n) ** 3
    spectrum = np.abs(np.fft.rfft(w * x)) ** 2
    spectrum[1:] *= 2.0                      # one-sided: every bin but DC stands for two ...
    if n % 2 == 0:
        spectrum[-1] /= 2.0                  # ... except Nyquist, which has no twin
    freqs = np.fft.rfftfreq(n, dt)
    return float(math.sqrt(spectrum[freqs > cutoff_hz].sum() / (n * float(np.dot(w, w)))))
