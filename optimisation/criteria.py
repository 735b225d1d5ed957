"""The two criteria of §5.1 for designs on one excitation: the seat's effective (r.m.s.)
acceleration, eq. 22, and its peak-to-peak relative displacement, eq. 23 ("maximum relative
displacement", DESIGN §Physics 9); with the Wk-weighted r.m.s. and SEAT for the exposure
constraint and Table 2, and the r.m.s. travel for the LQ limit's axes (eq. 1's E[z²])."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import signal

import seat
from optimisation.design import apply
from seat.simulate import STATISTICS
from validation.weighting import WK

COLUMNS = ("rms_acc", "travel", "a_w", "seat", "rms_travel")  # m/s², m, m/s², -, m
BATCH = 64  # designs per call of the batched kernel: progress after each, a few ms of Python per call


def criteria(stats: np.ndarray, samples: int, a_w_platform: float) -> np.ndarray:
    """:data:`COLUMNS` from the batched kernel's running statistics (:data:`seat.simulate.STATISTICS`,
    k × 8) of records of ``samples`` samples: (k, 5). The r.m.s. acceleration and travel are
    about their means; a_w is the Wk-weighted r.m.s. (mean kept, as ISO 2631-1 forms it), SEAT its
    ratio to the platform's ``a_w_platform`` (the same filter's)."""
    col = {name: stats[:, k] for k, name in enumerate(STATISTICS)}
    x_mean, z_mean = col["x_ddot_sum"] / samples, col["z_sum"] / samples
    a_w = np.sqrt(col["x_w_sq"] / samples)
    return np.column_stack([np.sqrt(col["x_ddot_sq"] / samples - x_mean ** 2), col["z_max"] - col["z_min"], a_w,
                            a_w / a_w_platform, np.sqrt(col["z_sq"] / samples - z_mean ** 2)])


def platform_a_w(acc: np.ndarray, fs: float) -> float:
    """The platform's Wk-weighted r.m.s. [m/s²] through the sweep's digital Wk (SEAT's denominator)."""
    return float(np.sqrt(np.mean(signal.sosfilt(WK.digital(fs), acc) ** 2)))


def evaluate_batch(designs: np.ndarray, base: seat.SeatParameters, acc: np.ndarray, fs: float,
                   load: float, threads: int | None = None, advance: Callable[[int], None] | None = None
                   ) -> np.ndarray:
    """:data:`COLUMNS` for each row (V_add, C, δ_d) of ``designs`` (k, 3) on the modified seat
    ``base`` driven by the platform acceleration ``acc`` [m/s²] at ``fs`` [Hz]: (k, 5).

    The designs go :data:`BATCH` at a time through the batched kernel (:func:`seat.simulate_batch`)
    on ``threads`` threads (default: every core), Wk as the digital filter of
    :meth:`~validation.weighting.Weighting.digital` (its a_w within the test's 0.53 % of the exact analogue
    weighting's: tests/test_optimisation.py). A design's row does not depend on the others, the
    batch or the threads (bit for bit). ``advance(k)`` is called after each batch of k (progress).
    """
    designs = np.atleast_2d(designs)
    sos = WK.digital(fs)
    a_wp = platform_a_w(acc, fs)
    out = np.empty((len(designs), len(COLUMNS)))
    for k in range(0, len(designs), BATCH):
        chunk = designs[k:k + BATCH]
        stats = seat.simulate_batch([apply(base, x) for x in chunk], acc, fs, load, weighting=sos, threads=threads)
        out[k:k + len(chunk)] = criteria(stats, len(acc), a_wp)
        if advance is not None:
            advance(len(chunk))
    return out
