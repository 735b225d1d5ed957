"""The honesty of identification's standard errors over noise seeds, for the stages fast enough for
the suite (geometry, damper, throttle). The air spring's, the friction's and the buffers' coverage
takes minutes a seed set: `make coverage` measures and checks it (docs/identification.md)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

import recordings
import seat
from identification import damper, geometry, throttle
from identification.common import RecordingSet
from recordings.sensors import SensorEffects
from recordings.virtual_rig import RigConfig, Truth, plan, record
from tests.bands import COVERAGE_MIN

SEEDS = 40


def test_standard_errors_are_honest_over_noise_seeds(tmp_path):
    """Sensor noise only: over 40 seeds each parameter's ±1.96·stderr interval covers the truth in
    at least 90 % of the runs (the issue's criterion, on at least 20 seeds)."""
    truth = seat.modified()
    hits: dict[str, list[bool]] = {}
    for seed in range(SEEDS):
        config = replace(RigConfig.ideal(seed=seed), sensors=SensorEffects(False, False, True, False))
        folder = tmp_path / f"seed{seed}"
        folder.mkdir()
        for run in plan(config):
            if run.kind in ("geometry", "damper", "throttle"):
                meta, data = record(run, Truth.from_modified(truth), config)
                recordings.write(folder / f"{run.name}.mcap", meta, data)
        recs = RecordingSet(folder)
        for r in (geometry.identify(recs), damper.identify(recs), throttle.identify(recs, truth)):
            for name, value in r.values.items():
                hits.setdefault(name, []).append(abs(value - getattr(truth, name)) <= 1.96 * r.stderr[name])
    coverage = {name: float(np.mean(h)) for name, h in hits.items()}
    assert set(coverage) == {"delta_as", "h0", "delta_d", "d1", "d2", "d3", "C", "b"}
    assert all(c >= COVERAGE_MIN for c in coverage.values()), coverage
