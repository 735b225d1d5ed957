"""The honesty of identification's standard errors over noise seeds, for the stages fast enough for
the suite (geometry, damper, throttle). The air spring's, the friction's and the buffers' coverage
takes minutes a seed set: `make coverage` measures and checks it (docs/identification.md)."""

from __future__ import annotations

import numpy as np

import seat
from identification import damper, geometry, throttle
from identification.common import RecordingSet
from identification.stage import Prior
from recordings.virtual_rig import RigConfig, Truth, record_runs
from tests.bands import COVERAGE_MIN

SEEDS = 40


def test_standard_errors_are_honest_over_noise_seeds(tmp_path):
    """Sensor noise only: over 40 seeds each parameter's ±1.96·stderr interval covers the truth in
    at least 90 % of the runs (the issue's criterion, on at least 20 seeds)."""
    truth = seat.modified()
    hits: dict[str, list[bool]] = {}
    for seed in range(SEEDS):
        recs = RecordingSet(record_runs(tmp_path / f"seed{seed}", Truth.from_modified(truth),
                                        RigConfig.noise_only(seed=seed), ("geometry", "damper", "throttle")))
        for stage in (geometry.STAGE, damper.STAGE, throttle.STAGE):
            r = stage.identify(recs, Prior(truth))
            for name, value in r.values.items():
                hits.setdefault(name, []).append(abs(value - getattr(truth, name)) <= 1.96 * r.stderr[name])
    coverage = {name: float(np.mean(h)) for name, h in hits.items()}
    assert set(coverage) == {"delta_as", "h0", "delta_d", "d1", "d2", "d3", "C", "b"}
    assert all(c >= COVERAGE_MIN for c in coverage.values()), coverage
