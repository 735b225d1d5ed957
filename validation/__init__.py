"""Validation: Wk weighting, SEAT, PSDs, transmissibility and exposure; simulated against measured."""

from validation.exposure import a8, time_to_reach
from validation.metrics import (
    peak_to_peak,
    psd,
    seat_factor,
    seat_factor_spectral,
    transmissibility,
    vdv,
    weighted_rms,
)
from validation.weighting import weight, wk

__all__ = ["a8", "peak_to_peak", "psd", "seat_factor", "seat_factor_spectral", "time_to_reach",
           "transmissibility", "vdv", "weight", "weighted_rms", "wk"]
