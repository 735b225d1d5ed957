"""Welch spectra with the project's settings, auto and cross from one FFT of each signal.

Hann window, segments of :data:`SEGMENT_S` seconds with 50 % overlap, each segment's mean removed,
one-sided densities (standards.md §4; the same as ``scipy.signal.welch`` and ``csd`` with these
settings, tested to 1e-12). :func:`spectra` transforms each signal once where ``scipy.signal``'s
``welch`` and ``csd`` transform each again for every spectrum they return.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import fft

SEGMENT_S = 16.0  # s, Welch segment: Δf = 0.0625 Hz


def segment_length(fs: float, n: int) -> int:
    """Samples per Welch segment at ``fs`` [Hz] for a record of ``n`` samples."""
    return min(n, round(SEGMENT_S * fs))


def _transforms(x: np.ndarray, nperseg: int, window: np.ndarray) -> np.ndarray:
    step = nperseg - nperseg // 2
    segments = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::step]
    return fft.rfft((segments - segments.mean(axis=1, keepdims=True)) * window, axis=1, workers=1)


@dataclass(frozen=True)
class Transforms:
    """The segments' windowed, scaled FFTs of one or more signals of equal length."""

    f: np.ndarray  # Hz
    X: list[np.ndarray]  # per signal, (segments, bins)
    even: bool  # an even segment length: the last bin is the Nyquist frequency's

    def density(self, i: int, j: int | None = None) -> np.ndarray:
        """One-sided (cross-)spectral density of signals i and j (auto when j is None): the mean
        over segments of conj(X_i)·X_j, doubled except at 0 Hz and the Nyquist bin."""
        Xi = self.X[i]
        G = np.mean(np.conj(Xi) * (Xi if j is None else self.X[j]), axis=0)
        G = G.real.copy() if j is None else G
        G[1:-1 if self.even else None] *= 2
        return G


def spectra(fs: float, *signals: np.ndarray) -> Transforms:
    """The Welch transforms of ``signals`` at ``fs`` [Hz], for :meth:`Transforms.density`."""
    arrays = [np.asarray(s, dtype=float) for s in signals]
    nperseg = segment_length(fs, arrays[0].size)
    from scipy import signal  # here: 0.7 s to import, which the CLI's other paths skip

    window = signal.get_window("hann", nperseg)
    scale = np.sqrt(1.0 / (fs * float(np.sum(window**2))))
    f = fft.rfftfreq(nperseg, 1 / fs)
    return Transforms(f, [_transforms(x, nperseg, window) * scale for x in arrays], nperseg % 2 == 0)


def psd(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD (f [Hz], G [unit²/Hz])."""
    t = spectra(fs, x)
    return t.f, t.density(0)
