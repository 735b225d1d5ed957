"""The friction stage alone over noise seeds: its standard scores and the coverage of ±1.96 σ.

``python -m bench.friction_coverage [SEEDS] [FIRST] [--lab]`` records both friction runs on the
virtual rig (sensor noise only) for seeds FIRST..FIRST+SEEDS-1 and identifies them with the earlier
stages' values exact (the truth), so that only the friction stage's own errors show. About 2.5 s a
seed on this machine.

- By default: Appendix A's truth, the friction test's own short-stroke transducer (5 µm, 1 kHz);
  the coverage of k_ff, β, γ.
- ``--lab``: a lab-grade transducer (the rig's long-stroke one, 0.05 mm, at 200 Hz) on a seat whose
  friction is not Appendix A's (k_ff x 1.2, β x 1.25, γ x 0.8), started from Appendix A. The stage
  must say that k_ff, β, γ are not determined; the check is the saturation force k_ff/(β+γ)
  within 2 % (the issue's limit) and the coverage of its ±1.96 σ. Exits 1 naming a miss.
"""

from __future__ import annotations

import sys
import tempfile

import numpy as np

import seat
from identification import friction
from identification.common import RecordingSet
from identification.stage import Prior
from recordings.virtual_rig import RigConfig, Truth, record_runs
from tests.bands import COVERAGE_MIN

F_SAT_WITHIN = 0.02  # the limit on k_ff/(β+γ) at a lab's noise


def lab_seat() -> seat.SeatParameters:
    """Appendix A's modified seat with its friction moved (β ≠ γ)."""
    a = seat.modified()
    return a.replace(k_ff=1.2 * a.k_ff, beta=1.25 * a.beta, gamma=0.8 * a.gamma)


def identify_seed(seed: int, truth: seat.SeatParameters, lab: bool):
    """The friction stage's result on one seed (earlier stages exact; friction started from Appendix A)."""
    config = RigConfig.noise_only(seed=seed, lab_grade_friction=lab)
    start = truth.replace(**{k: getattr(seat.modified(), k) for k in friction.NAMES})
    with tempfile.TemporaryDirectory() as tmp:
        folder = record_runs(tmp, Truth.from_modified(truth), config, ("friction",))
        return friction.identify(RecordingSet(folder), Prior(start))


def saturation(result) -> tuple[float, float]:
    """k_ff/(β+γ) [N] and its standard error, from the stage's replicates."""
    v = {k: result.values.get(k, result.not_determined.get(k, (np.nan,))[0]) for k in friction.NAMES}
    reps = result.samples
    return (v["k_ff"] / (v["beta"] + v["gamma"]),
            float(np.std(reps["k_ff"] / (reps["beta"] + reps["gamma"]), ddof=1)))


def main(seeds: int = 40, first: int = 0, lab: bool = False) -> int:
    truth = lab_seat() if lab else seat.modified()
    results = [identify_seed(s, truth, lab) for s in range(first, first + seeds)]
    print(f"friction stage alone, seeds {first}-{first + seeds - 1}, noise only, "
          f"{'lab-grade transducer (0.05 mm, 200 Hz)' if lab else 'the test own transducer (5 µm, 1 kHz)'}:")
    misses = []
    for name in friction.NAMES:
        reported = [r for r in results if name in r.values]
        if not reported:
            print(f"  {name:6s} not determined in every run")
            continue
        z = np.array([(r.values[name] - getattr(truth, name)) / r.stderr[name] for r in reported])
        cover = float(np.mean(np.abs(z) <= 1.96))
        print(f"  {name:6s} reported in {len(reported)} runs, coverage {cover:5.3f}  "
              f"standard score mean {z.mean():+.2f} spread {z.std():.2f}")
        if cover < COVERAGE_MIN:
            misses.append(f"{name}: coverage {cover:.3f} < {COVERAGE_MIN}")
    F, dF = np.array([saturation(r) for r in results]).T
    rel = F / truth.friction_saturation - 1
    cover = float(np.mean(np.abs(F - truth.friction_saturation) <= 1.96 * dF))
    print(f"  F_sat  largest error {np.max(np.abs(rel)):.2%} (mean {rel.mean():+.2%}), coverage of ±1.96 σ {cover:.3f}")
    if lab and any(set(friction.NAMES) - set(r.not_determined) for r in results):
        misses.append("k_ff, β, γ not said to be not determined in every run")
    if np.max(np.abs(rel)) > F_SAT_WITHIN:
        misses.append(f"F_sat off by {np.max(np.abs(rel)):.2%} > {F_SAT_WITHIN:.0%}")
    if cover < COVERAGE_MIN:
        misses.append(f"F_sat: coverage {cover:.3f} < {COVERAGE_MIN}")
    for m in misses:
        print(f"MISS {m}")
    return 1 if misses else 0


if __name__ == "__main__":
    numbers = [int(a) for a in sys.argv[1:] if not a.startswith("--")]
    sys.exit(main(*numbers[:2], lab="--lab" in sys.argv))
