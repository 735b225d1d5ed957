"""The damping test (ISO 10326-1, referenced by ISO 7096): transmissibility at resonance under a
sine sweep, measured and simulated."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import recordings
import seat
from recordings import catalogue
from validation.metrics import resonance
from validation.shaker import STAGE, ValidationError, readable, seat_for, simulate_run


@dataclass(frozen=True)
class Resonance:
    path: Path
    seat: str
    load: float
    f_measured: float  # Hz
    H_measured: float  # |H1| at the peak
    f_simulated: float
    H_simulated: float


def damping_test(path: Path, p: seat.SeatParameters) -> Resonance:
    try:
        rec = recordings.read(path)
    except recordings.RecordingError as exc:
        raise ValidationError(STAGE, str(exc)) from None
    for c in catalogue.KINDS[catalogue.DAMPING].required:
        if c not in rec.data.columns:
            raise ValidationError(STAGE, f"{path}: damping recording lacks channel {c}")
    readable(rec, path)
    fs, a_p = rec.meta.sample_rate, rec.data["a_platform"].to_numpy()
    a_sim, _ = simulate_run(seat_for(p, rec.meta), a_p, fs, rec.meta.load_mass)
    # within the sweep's range: outside it the platform carries no motion to divide by
    band = (float(rec.meta.extra.get("f_start_hz", 0.5)), float(rec.meta.extra.get("f_end_hz", 4.0)))
    f_m, h_m = resonance(a_p, rec.data["a_seat"].to_numpy(), fs, band)
    f_s, h_s = resonance(a_p, a_sim, fs, band)
    return Resonance(path, rec.meta.seat, rec.meta.load_mass, f_m, h_m, f_s, h_s)
