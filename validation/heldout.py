"""The held-out comparison: the model against every run the refinement did not fit.

The refinement fits run 1 of each excitation at the reference condition (its training split,
:func:`identification.refinement.training_runs`); every other run, load and seat is held out.
A *held-out condition* is a seat, load and excitation none of whose runs was fitted; the
issue-14 targets are judged on those alone (docs/validation.md, "Held out: the targets").
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from identification.refinement import COHERENCE_MIN, MIN_SEGMENTS, band_mean, bands, segments
from validation.shaker import RunComparison
from validation.table1 import Condition


@dataclass(frozen=True)
class Errors:
    """One condition's model errors over its held-out runs (simulated/measured - 1)."""

    seat: str
    load: float
    excitation: str
    runs: int  # held-out runs behind the figures
    held_out: bool  # no run of the condition was fitted
    seat_error: float  # of the mean SEAT over the held-out runs
    seat_difference: float  # simulated - measured mean SEAT (absolute)
    seat_meas_se: float  # standard error of the measured mean SEAT over the runs (NaN for one run)
    travel_error: float  # of the mean peak-to-peak travel
    ha_errors: np.ndarray  # |Ha| per 1/3-octave band (NaN where the coherence is below COHERENCE_MIN)
    segments: int  # Welch segments of the shortest held-out run

    @property
    def level(self) -> bool:
        """The SEAT error is within the standard error of the measured mean SEAT: the measurement
        does not resolve its sign (never, with one run)."""
        return bool(abs(self.seat_difference) < self.seat_meas_se)

    @property
    def label(self) -> str:
        return f"{self.seat} {self.load:g} kg {self.excitation}"

    @property
    def worst_ha(self) -> float:
        """The largest |Ha| error over the coherent bands (NaN when none is coherent)."""
        finite = self.ha_errors[np.isfinite(self.ha_errors)]
        return float(finite[np.argmax(np.abs(finite))]) if finite.size else float("nan")


def _ha_ratio(r: RunComparison) -> tuple[np.ndarray, np.ndarray]:
    """(simulated/measured |Ha| per band, measured coherence per band) of one run, from the
    spectra the comparison computed (the refinement's bands and Welch settings): the platform is
    common, so |Ha_sim/Ha_meas| is the ratio of the seat accelerations' band r.m.s."""
    edges, t = bands(), r.measured.transmissibility
    ratio = np.sqrt(band_mean(t.f, r.simulated.psd_seat, edges) / band_mean(t.f, r.measured.psd_seat, edges))
    return ratio, band_mean(t.f, t.coherence, edges)


def errors(conds: list[Condition], training: set[Path]) -> list[Errors]:
    """Each condition's errors over its runs not in ``training`` (a condition whose every run was
    fitted has none and is left out)."""
    out = []
    for c in conds:
        held = [r for r in c.runs if r.path not in training]
        if not held:
            continue
        s_sim, s_meas = (np.mean([getattr(r, w).seat for r in held]) for w in ("simulated", "measured"))
        measured = [r.measured.seat for r in held]
        se = float(np.std(measured, ddof=1) / np.sqrt(len(measured))) if len(measured) > 1 else float("nan")
        d_sim, d_meas = (np.mean([getattr(r, w).travel for r in held]) for w in ("simulated", "measured"))
        ratios, coherences = zip(*(_ha_ratio(r) for r in held), strict=True)
        enough = all(segments(r.t.size, r.meta.sample_rate) >= MIN_SEGMENTS for r in held)
        coherent = (np.min(coherences, axis=0) >= COHERENCE_MIN) & enough  # too few segments: no coherence
        ha = np.where(coherent, np.mean(ratios, axis=0) - 1, np.nan)
        out.append(Errors(c.seat, c.load, c.excitation, len(held), len(held) == len(c.runs),
                          float(s_sim / s_meas - 1), float(s_sim - s_meas), se, float(d_sim / d_meas - 1), ha,
                          min(segments(r.t.size, r.meta.sample_rate) for r in held)))
    return out


def band_centres() -> np.ndarray:
    """Hz, the centres of the |Ha| bands."""
    return np.sqrt(bands().prod(axis=1))
