"""The two criteria of §5.1 for one design on one excitation: the seat's effective (r.m.s.)
acceleration, eq. 22, and its peak-to-peak relative displacement, eq. 23 ("maximum relative
displacement", DESIGN §Physics 9); with the Wk-weighted r.m.s. and SEAT for the exposure
constraint and Table 2."""

from __future__ import annotations

import numpy as np

import seat
from optimisation.design import apply
from validation.metrics import peak_to_peak, rms
from validation.weighting import weight

COLUMNS = ("rms_acc", "travel", "a_w", "seat")  # m/s², m, m/s², -


def evaluate(p: seat.SeatParameters, acc: np.ndarray, fs: float, load: float,
             a_w_platform: float | None = None) -> np.ndarray:
    """(x_ddot r.m.s. [m/s²], travel [m], a_w [m/s²], SEAT) of seat ``p`` on platform ``acc``
    (``a_w_platform``, the platform's Wk r.m.s., when known)."""
    out = seat.simulate(p, acc, fs, load)
    x_ddot = out["x_ddot"].to_numpy()
    a_w = rms(weight(x_ddot, fs))
    a_wp = rms(weight(acc, fs)) if a_w_platform is None else a_w_platform
    return np.array([rms(x_ddot - x_ddot.mean()), peak_to_peak(out["z"]), a_w, a_w / a_wp])


def evaluate_batch(designs: np.ndarray, base: seat.SeatParameters, acc: np.ndarray, fs: float,
                   load: float) -> np.ndarray:
    """:func:`evaluate` for each row of ``designs`` (k, 3) on the modified seat ``base``: (k, 4)."""
    a_wp = rms(weight(acc, fs))
    return np.array([evaluate(apply(base, x), acc, fs, load, a_wp) for x in np.atleast_2d(designs)])
