"""Test inputs: band-limited Gaussian platform accelerations, made from a seed.

The EM3-like signal follows the ISO 7096 EM3 class as ``../shared/standards.md`` §3 gives it
(4th-order Butterworth high-pass 1.5 Hz and low-pass 3 Hz, 1.73 m/s² r.m.s.); the project's own
excitation generator comes with the recordings issue, and these tests do not depend on it.
"""

from __future__ import annotations

import numpy as np
from scipy import signal


def band_limited(duration: float, fs: float, low: float, high: float, rms: float, seed: int,
                 order: int = 4) -> np.ndarray:
    """Gaussian noise through Butterworth high-pass ``low`` and low-pass ``high`` [Hz], scaled to ``rms``."""
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(round(duration * fs))
    hp = signal.butter(order, low, "highpass", fs=fs, output="sos")
    lp = signal.butter(order, high, "lowpass", fs=fs, output="sos")
    y = signal.sosfiltfilt(lp, signal.sosfiltfilt(hp, x))
    taper = np.ones_like(y)
    n = int(0.5 * fs)  # 0.5 s cosine taper at both ends, as HVLab does
    taper[:n] = taper[-n:][::-1] = 0.5 * (1 - np.cos(np.pi * np.arange(n) / n))
    y *= taper
    return y * (rms / np.sqrt(np.mean(y**2)))


def em3_like(duration: float, fs: float, seed: int) -> np.ndarray:
    """EM3-like platform acceleration [m/s²]: 1.5-3 Hz, 1.73 m/s² r.m.s."""
    return band_limited(duration, fs, 1.5, 3.0, 1.73, seed)
