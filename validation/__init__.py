"""Validation: Wk weighting, SEAT, PSD, transmissibility, Table 1 regression (issue 5)."""
