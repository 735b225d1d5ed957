"""Frequency weighting Wk (vertical, seated) of ISO 2631-1:1997 Annex A / ISO 8041-1:2017 Table 3.

H(s) = Hh·Hl·Ht·Hs with s = j2πf (``../shared/standards.md`` §1): a band-limiting high-pass
(0.4 Hz) and low-pass (100 Hz), the acceleration-velocity transition (12.5 Hz) and the upward
step (2.37 / 3.35 Hz). The weighting is applied in the frequency domain with the exact analogue
response, so no bilinear-transform error enters at any sample rate.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import fft


@dataclass(frozen=True)
class Weighting:
    """Corner frequencies [Hz] and quality factors of one ISO 2631-1 weighting (inf: stage off)."""

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    Q4: float
    f5: float
    Q5: float
    f6: float
    Q6: float
    K: float = 1.0

    def response(self, f: np.ndarray | float) -> np.ndarray:
        """Complex response H(j2πf) at frequencies f [Hz] (0 at f = 0)."""
        f = np.asarray(f, dtype=float)
        s = 2j * np.pi * f
        w = {k: 2 * np.pi * getattr(self, k) for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
        q1 = q2 = 1 / np.sqrt(2)
        with np.errstate(divide="ignore", invalid="ignore"):
            h = 1 / (1 + w["f1"] / (q1 * s) + (w["f1"] / s) ** 2)  # high-pass
            h = h / (1 + s / (q2 * w["f2"]) + (s / w["f2"]) ** 2)  # low-pass
            h = h * self.K * (1 + s / w["f3"]) / (1 + s / (self.Q4 * w["f4"]) + (s / w["f4"]) ** 2)
            if np.isfinite(self.f5):
                h = h * ((1 + s / (self.Q5 * w["f5"]) + (s / w["f5"]) ** 2)
                         / (1 + s / (self.Q6 * w["f6"]) + (s / w["f6"]) ** 2) * (w["f5"] / w["f6"]) ** 2)
        return np.where(f == 0, 0.0, h)

    def digital(self, fs: float) -> np.ndarray:
        """The weighting as a digital filter at ``fs`` [Hz], scipy's ``sos`` layout (sections × 6):
        each stage of :meth:`sections` by the bilinear transform, prewarped at its own corner
        (f1, f2, f4, f6), so that each stage is exact there. Elsewhere a stage prewarped at f_c
        sees the frequency f moved by (x² − x_c²)/3 in relative terms, x = πf/fs, x_c = πf_c/fs:
        the 100 Hz stage by −3.3 % at low frequencies at 1 kHz, where its magnitude hardly moves
        (the bound and the measured error: tests/test_validation_metrics.py). Needs fs above
        twice the highest corner."""
        if not fs > 2 * max(f for f in (self.f1, self.f2, self.f4, self.f6) if np.isfinite(f)):
            raise ValueError(f"fs: {fs} Hz is not above twice the weighting's highest corner")
        from scipy import signal

        corners = (self.f1, self.f2, self.f4, self.f6)
        rows = []
        for (num, den), f_c in zip(self.sections(), corners, strict=False):
            x = np.pi * f_c / fs
            b, a = signal.bilinear(num, den, fs * x / np.tan(x))  # |H| exact at f_c
            b = np.concatenate([np.zeros(3 - b.size), b]) if b.size < 3 else b
            rows.append(np.concatenate([b / a[0], a / a[0]]))
        return np.array(rows)

    def sections(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(numerator, denominator) in s, highest power first, of each stage of the same H(s): the
        band limits, the transition and the step, for a state-space filter of one section after
        another (the LQ limit's weighted acceleration, optimisation.lq_limit)."""
        w = {k: 2 * np.pi * getattr(self, k) for k in ("f1", "f2", "f3", "f4", "f5", "f6")}
        q = 1 / np.sqrt(2)
        out = [(np.array([1.0, 0.0, 0.0]), np.array([1.0, w["f1"] / q, w["f1"] ** 2])),
               (np.array([w["f2"] ** 2]), np.array([1.0, w["f2"] / q, w["f2"] ** 2])),
               (self.K * w["f4"] ** 2 / w["f3"] * np.array([1.0, w["f3"]]), np.array([1.0, w["f4"] / self.Q4,
                                                                                      w["f4"] ** 2]))]
        if np.isfinite(self.f5):
            out.append((np.array([1.0, w["f5"] / self.Q5, w["f5"] ** 2]), np.array([1.0, w["f6"] / self.Q6,
                                                                                      w["f6"] ** 2])))
        return out


WK = Weighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91)
WD = Weighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, np.inf, 1.0, np.inf, 1.0)


def wk(f: np.ndarray | float) -> np.ndarray:
    """Complex Wk response at frequencies ``f`` [Hz] (ISO 2631-1 Annex A; |wk(4)| ≈ 0.967)."""
    return WK.response(f)


def weight(x: np.ndarray, fs: float, weighting: Weighting = WK, workers: int | None = None) -> np.ndarray:
    """The signal ``x`` (sampled at ``fs`` Hz; each row of a 2-D array is one) through the
    weighting, applied as its exact analogue response on the FFT of the record, zero-padded to
    twice its length so that the filter's memory does not wrap around the record's ends; the
    rows' transforms on ``workers`` threads (scipy.fft)."""
    x = np.asarray(x, dtype=float)
    size = x.shape[-1]
    n = fft.next_fast_len(2 * size, real=True)
    spectrum = fft.rfft(x, n, axis=-1, workers=workers) * _response_on_grid(weighting, n, float(fs))
    return fft.irfft(spectrum, n, axis=-1, workers=workers)[..., :size]


@lru_cache(maxsize=8)
def _response_on_grid(weighting: Weighting, n: int, fs: float) -> np.ndarray:
    """The weighting on the rfft grid of ``n`` samples at ``fs`` (runs of one length share it)."""
    h = weighting.response(fft.rfftfreq(n, 1.0 / fs))
    h.flags.writeable = False
    return h
