"""Derived series at the viewer's rate: a linear-phase anti-alias FIR, then every q-th sample.

What a rig measured goes into the Rerun files at its own rate; what the pipeline derives from it
(the simulation's states and forces) is decimated to :data:`RATE_HZ`. The filter is a Kaiser-window
FIR (``scipy.signal.kaiserord`` and ``firwin``) for :data:`ATTENUATION_DB` of attenuation, applied
with ``scipy.signal.resample_poly`` (zero delay, the ends extended by lines). Its stated error, which
tests/test_view.py checks on the simulation of a shaker run:

- up to :data:`PASS_HZ` (above the 0.5-20 Hz in which the validation reads its spectra) the gain
  is 1 within ±:data:`RIPPLE`;
- from :data:`STOP_HZ` (the new Nyquist frequency) up, content is attenuated to at most
  :data:`RIPPLE` of its amplitude before it folds (a Kaiser design has the same δ in both bands);
- between the two the gain falls from 1 to :data:`RIPPLE`: content there is partly kept.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from scipy import signal

RATE_HZ = 100.0  # derived series' rate [Hz]
PASS_HZ = 30.0  # passband edge [Hz]
STOP_HZ = RATE_HZ / 2  # stopband edge [Hz]: nothing above the new Nyquist frequency folds back unattenuated
ATTENUATION_DB = 60.0
RIPPLE = 10 ** (-ATTENUATION_DB / 20)  # δ: passband gain 1 ± δ, stopband gain ≤ δ
DESIGN_MARGIN_DB = 6.0


def factor(fs: float) -> int:
    """The decimation factor from ``fs`` [Hz] to :data:`RATE_HZ` (1: kept as it is)."""
    q = fs / RATE_HZ
    if q < 2 or abs(q - round(q)) > 1e-9:
        return 1  # at or below the rate already, or no whole factor: kept at full rate
    return round(q)


@cache
def fir(fs: float) -> np.ndarray:
    """The anti-alias filter's taps at the input rate ``fs`` [Hz] (odd length, linear phase)."""
    # Kaiser's formulas are approximations (designed for 60 dB the passband misses δ by a third):
    # designed DESIGN_MARGIN_DB beyond the stated attenuation, which tests/test_view.py checks
    taps, beta = signal.kaiserord(ATTENUATION_DB + DESIGN_MARGIN_DB, (STOP_HZ - PASS_HZ) / (fs / 2))
    taps += 1 - taps % 2  # odd: the output samples fall on input samples
    h = signal.firwin(taps, (PASS_HZ + STOP_HZ) / 2, window=("kaiser", beta), fs=fs)
    h.setflags(write=False)
    return h


def decimate(x: np.ndarray, fs: float) -> tuple[np.ndarray, float]:
    """``x`` (samples along axis 0) at :data:`RATE_HZ` and that rate; unchanged where :func:`factor` is 1.
    Output sample k is at the time of input sample k·q."""
    q = factor(fs)
    if q == 1:
        return np.asarray(x, dtype=float), fs
    y = signal.resample_poly(np.asarray(x, dtype=float), 1, q, axis=0, window=fir(fs), padtype="line")
    return y, fs / q
