"""Identification's accuracy and the honesty of its standard errors, over noise seeds.

``python -m bench.identification_coverage [SEEDS]`` plays the characterisation tests on the
virtual rig (Appendix A truth) for each seed and identifies them, twice: with sensor noise only
(every other effect off: the coverage of the ±1.96·stderr intervals), and with every effect on
(the accuracy band of docs/identification.md). About 40 s a seed on this machine (25 minutes for
40). ``make coverage`` runs it on 40 seeds as a check: it exits 1, naming each miss, when a
coverage falls below 90 %, a value leaves its stated band or an informative window's NRMSE
reaches 10 % (tests/bands.py).
"""

from __future__ import annotations

import sys
import tempfile

import numpy as np

import seat
from identification.common import RecordingSet
from pipeline.identify import run_stages
from recordings.virtual_rig import RigConfig, Truth, record_runs
from tests.bands import COVERAGE_MIN, INFORMATIVE, NRMSE_MAX, band


def identify_seed(config: RigConfig, truth: Truth, goodness: dict[str, list[float]] | None = None
                  ) -> dict[str, tuple[float, float]]:
    with tempfile.TemporaryDirectory() as tmp:
        p, results = run_stages(RecordingSet(record_runs(tmp, truth, config)), seat.modified())
    out = {k: (v, r.stderr[k]) for r in results for k, v in r.values.items()}
    for r in results if goodness is not None else ():
        for k, v in r.goodness.items():
            goodness.setdefault(f"{r.stage} {k}", []).append(v)
    out["F_sat"] = (p.friction_saturation, float("nan"))
    return out


def main(seeds: int = 20) -> int:
    truth = Truth.from_modified(seat.modified())
    t = truth.modified.as_dict() | {"F_sat": truth.modified.friction_saturation}
    noise_only = [identify_seed(RigConfig.noise_only(seed=s),
                                truth) for s in range(seeds)]
    goodness: dict[str, list[float]] = {}
    everything = [identify_seed(RigConfig(seed=s), truth, goodness) for s in range(seeds)]
    print(f"{seeds} seeds; noise only: coverage of ±1.96 stderr, relative bias and spread, mean relative stderr; "
          "all effects on: largest relative error")
    misses: list[str] = []
    for name in noise_only[0]:
        rel = np.array([(r[name][0] - t[name]) / t[name] for r in noise_only])
        se = np.array([r[name][1] / abs(t[name]) for r in noise_only])
        inside = np.abs(rel) <= 1.96 * se
        cover = np.mean(inside) if np.all(np.isfinite(se)) else float("nan")
        first = np.mean(inside[:20]) if np.all(np.isfinite(se)) else float("nan")
        worst = max(abs((r[name][0] - t[name]) / t[name]) for r in everything)
        if cover < COVERAGE_MIN:  # NaN (no stderr, F_sat) compares False
            misses.append(f"{name}: coverage {cover:.2f} < {COVERAGE_MIN:.2f}")
        if worst > band(name):
            misses.append(f"{name}: largest error with every effect on {worst:.1e} > band {band(name):.1e}")
        print(f"  {name:9s} coverage {cover:4.2f} (first 20 seeds {first:4.2f})  bias {rel.mean():+.1e}  "
              f"spread {rel.std():.1e}  stderr {se.mean():.1e}   all effects: {worst:.1e}")
    print("goodness of fit with every effect on, largest NRMSE over the seeds:")
    for key, values in goodness.items():
        print(f"  {key:45s} {max(values):.4f}")
    for stage, window in INFORMATIVE.items():
        worst_fit = max(goodness[f"{stage} {window}"])
        if worst_fit >= NRMSE_MAX:
            misses.append(f"{stage}: {window} {worst_fit:.3f} >= {NRMSE_MAX}")
    for miss in misses:
        print(f"MISS {miss}")
    print(f"{len(misses)} misses")
    return 1 if misses else 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 20))
