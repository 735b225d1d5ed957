"""Ride-comfort and suspension metrics of the validation (``../shared/standards.md`` §§1-2, 4).

Accelerations in m/s², displacements in m, sample rates in Hz. Spectral settings (Welch): Hann
window, 50 % overlap, segments of :data:`SEGMENT_S` seconds (Δf = 1/16 Hz, standards §4), mean
removed from each segment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from recordings.spectra import spectra
from validation.weighting import WK, Weighting, weight


def rms(x: np.ndarray) -> float:
    """r.m.s. of ``x`` (mean not removed)."""
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x)))


def weighted_rms(acc: np.ndarray, fs: float, weighting: Weighting = WK) -> float:
    """Frequency-weighted r.m.s. acceleration a_w [m/s²] (ISO 2631-1 eq. 1)."""
    return rms(weight(acc, fs, weighting))


def seat_factor(platform_acc: np.ndarray, seat_acc: np.ndarray, fs: float) -> float:
    """SEAT = a_wS / a_wP, Wk-weighted r.m.s. on the seat over that on the platform (time domain)."""
    a_wp = weighted_rms(platform_acc, fs)
    if a_wp == 0:
        raise ValueError("platform acceleration is zero: SEAT is undefined")
    return weighted_rms(seat_acc, fs) / a_wp


def vdv(acc: np.ndarray, fs: float, weighting: Weighting = WK) -> float:
    """Vibration dose value (∫ a_w⁴ dt)^¼ [m/s^1.75] (ISO 2631-1 eq. 8)."""
    a_w = weight(acc, fs, weighting)
    return float(np.sum(a_w**4) / fs) ** 0.25


def peak_to_peak(x: np.ndarray) -> float:
    """Peak-to-peak value (the paper's "maximum relative displacement", eq. 23; DESIGN §Physics 9)."""
    return float(np.ptp(np.asarray(x, dtype=float)))


def psd(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided Welch PSD (f [Hz], G [unit²/Hz]) with the module's settings."""
    t = spectra(fs, x)
    return t.f, t.density(0)


def seat_factor_spectral(platform_acc: np.ndarray, seat_acc: np.ndarray, fs: float) -> float:
    """SEAT from spectra: √(∫ G_SS |Wk|² df / ∫ G_PP |Wk|² df), a cross-check of :func:`seat_factor`."""
    f, g_p = psd(platform_acc, fs)
    _, g_s = psd(seat_acc, fs)
    return spectral_seat_factor(f, g_p, g_s)


def spectral_seat_factor(f: np.ndarray, g_platform: np.ndarray, g_seat: np.ndarray) -> float:
    """SEAT from the platform's and the seat's PSDs at frequencies ``f`` [Hz]."""
    w2 = np.abs(WK.response(f)) ** 2
    return float(np.sqrt(np.trapezoid(g_seat * w2, f) / np.trapezoid(g_platform * w2, f)))


def magnitude_random_error(coherence, averages: int):
    """Normalised random error of a Welch transfer-function magnitude, √(1 − γ²)/(|γ| √(2 n_d)), at
    coherence γ² with n_d averages (Bendat & Piersol, Random Data, ch. 9)."""
    g2 = np.clip(coherence, 1e-12, 1.0)
    return np.sqrt(1 - g2) / (np.sqrt(g2) * np.sqrt(2 * averages))


@dataclass(frozen=True)
class Transmissibility:
    """Transmissibility of platform → seat at frequencies ``f`` [Hz]."""

    f: np.ndarray
    G_xx: np.ndarray  # platform PSD [(m/s²)²/Hz]
    G_yy: np.ndarray  # seat PSD [(m/s²)²/Hz]
    G_xy: np.ndarray  # cross-spectrum [(m/s²)²/Hz]
    averages: int = 1  # Welch segments behind the spectra (summed over the runs when pooled)

    @property
    def H1(self) -> np.ndarray:
        """G_xy / G_xx, complex (unbiased for output noise; gives the phase)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.G_xy / self.G_xx

    @property
    def H2(self) -> np.ndarray:
        """G_yy / G_yx, complex (unbiased for input noise; |H1| ≤ |H2|, equal at coherence 1)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.G_yy / np.conj(self.G_xy)

    @property
    def Ha(self) -> np.ndarray:
        """√(G_yy / G_xx), the r.m.s. ratio (what SEAT integrates)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.sqrt(self.G_yy / self.G_xx)

    @property
    def coherence(self) -> np.ndarray:
        """|G_xy|² / (G_xx G_yy)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(self.G_xy) ** 2 / (self.G_xx * self.G_yy)

    def band(self, lo: float, hi: float) -> np.ndarray:
        """Mask of the frequencies in [lo, hi] Hz."""
        return (self.f >= lo) & (self.f <= hi)

    def random_error(self) -> np.ndarray:
        """Normalised random error of |H1| at each frequency, √(1 − γ²)/(|γ| √(2 n_d)) with n_d
        the averages (Bendat & Piersol, Random Data, ch. 9): its 95 % band is |H1|·(1 ± 2ε)."""
        return magnitude_random_error(self.coherence, self.averages)


EDGE_BINS = 3  # a resonance needs this many coherent bins on each side (the edge of a coherent stretch is none)


def coherent_peak(t: Transmissibility, band: tuple[float, float], coherence_min: float) -> tuple[float, float] | None:
    """(frequency [Hz], Ha) of the seat's resonance in ``band``: the highest peak of Ha among the
    frequencies where the coherence is at least ``coherence_min`` that amplifies (Ha > 1), has
    EDGE_BINS coherent bins on either side, and rises above its surroundings (its prominence) by
    more than the whole width of |H1|'s 95 % random-error band there, 4ε·Ha, so that the ripple
    of the estimate is not taken for one; None when there is no such peak."""
    ha = t.Ha
    ok = (t.coherence >= coherence_min) & np.isfinite(ha)  # the neighbours may lie outside the band
    inner = ok.copy()
    for k in range(1, EDGE_BINS + 1):
        inner[k:] &= ok[:-k]
        inner[:-k] &= ok[k:]
        inner[:k] = inner[-k:] = False
    from scipy.signal import find_peaks  # here: scipy.signal takes 0.7 s to import, which the CLI's other paths skip

    peaks, props = find_peaks(np.where(ok, ha, 0.0), prominence=0.0)
    eps = t.random_error()
    found = [(ha[k], k) for k, prominence in zip(peaks, props["prominences"], strict=True)
             if inner[k] and band[0] <= t.f[k] <= band[1] and ha[k] > 1.0 and prominence > 4 * eps[k] * ha[k]]
    if not found:
        return None
    _, k = max(found)
    return float(t.f[k]), float(ha[k])


def pooled(parts: list[Transmissibility]) -> Transmissibility:
    """The transmissibility of several runs of one condition from their pooled spectra: each
    run's auto- and cross-spectra averaged with its number of segments as weight (one Welch
    estimate over every run's segments), so that coherence and H1 are those of all the averages,
    not means of each run's ratios."""
    if not parts:
        raise ValueError("no runs to pool")
    f = parts[0].f
    if any(p.f.shape != f.shape or not np.array_equal(p.f, f) for p in parts):
        raise ValueError("runs of different Welch frequencies cannot be pooled")
    n = np.array([p.averages for p in parts], dtype=float)
    w = n / n.sum()
    return Transmissibility(f, sum(wi * p.G_xx for wi, p in zip(w, parts, strict=True)),
                            sum(wi * p.G_yy for wi, p in zip(w, parts, strict=True)),
                            sum(wi * p.G_xy for wi, p in zip(w, parts, strict=True)), int(n.sum()))


def transmissibility(platform_acc: np.ndarray, seat_acc: np.ndarray, fs: float) -> Transmissibility:
    """H1, Ha and coherence from Welch spectra with the module's settings (standards §4)."""
    t = spectra(fs, platform_acc, seat_acc)
    return Transmissibility(t.f, t.density(0), t.density(1), t.density(0, 1), t.X[0].shape[0])


def band_transmissibility(platform_acc: np.ndarray, seat_acc: np.ndarray, fs: float,
                          band: tuple[float, float]) -> float:
    """r.m.s. ratio seat/platform of the acceleration within ``band`` [Hz] (from the PSDs)."""
    f, g_p = psd(platform_acc, fs)
    _, g_s = psd(seat_acc, fs)
    m = (f >= band[0]) & (f <= band[1])
    return float(np.sqrt(np.trapezoid(g_s[m], f[m]) / np.trapezoid(g_p[m], f[m])))


def resonance(platform_acc: np.ndarray, seat_acc: np.ndarray, fs: float,
              band: tuple[float, float] = (0.5, 4.0)) -> tuple[float, float]:
    """(frequency [Hz], |H1|) of the transmissibility's peak within ``band`` (the damping test)."""
    t = transmissibility(platform_acc, seat_acc, fs)
    m = t.band(*band) & np.isfinite(t.H1)
    k = int(np.argmax(np.abs(t.H1[m])))
    return float(t.f[m][k]), float(np.abs(t.H1[m][k]))


@dataclass(frozen=True)
class RunMean:
    """ISO 10326-1: a value as the mean of consecutive runs, each to lie within ±5 % of it."""

    mean: float
    values: tuple[float, ...]

    @property
    def spread(self) -> float:
        """Largest relative deviation of a run from the mean."""
        return float(max(abs(v - self.mean) for v in self.values) / abs(self.mean)) if self.mean else 0.0

    @property
    def consistent(self) -> bool:
        return self.spread <= 0.05


def run_mean(values: list[float] | tuple[float, ...]) -> RunMean:
    """Mean of the runs' values (ISO 10326-1 asks for three), with their spread."""
    v = tuple(float(x) for x in values)
    return RunMean(float(np.mean(v)), v)


def corrected_seat_acceleration(seat: float, intended_platform_a_w: float) -> float:
    """ISO 10326-1's correction to the intended input: a*_wS = SEAT · a*_wP [m/s²]."""
    return seat * intended_platform_a_w
