"""The friction stage alone over noise seeds: its standard scores and the coverage of ±1.96 σ.

``python -m bench.friction_coverage [SEEDS] [FIRST]`` records both friction runs on the virtual rig
(Appendix A truth, sensor noise only) for seeds FIRST..FIRST+SEEDS-1 and identifies them with the
earlier stages' values exact (the truth), so that only the friction stage's own errors show.
About 2.5 s a seed on this machine.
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


def standard_scores(seed: int, truth: seat.SeatParameters) -> np.ndarray:
    """(value - truth) / stderr of k_ff, β, γ for one noise seed."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = record_runs(tmp, Truth.from_modified(truth), RigConfig.noise_only(seed=seed), ("friction",))
        r = friction.identify(RecordingSet(folder), Prior(truth))
    return np.array([(r.values[k] - getattr(truth, k)) / r.stderr[k] for k in friction.NAMES])


def main(seeds: int = 40, first: int = 0) -> None:
    truth = seat.modified()
    z = np.array([standard_scores(s, truth) for s in range(first, first + seeds)])
    print(f"friction stage alone, seeds {first}-{first + seeds - 1}, noise only:")
    for n, name in enumerate(friction.NAMES):
        print(f"  {name:6s} coverage {np.mean(np.abs(z[:, n]) <= 1.96):5.3f}  "
              f"standard score mean {z[:, n].mean():+.2f} spread {z[:, n].std():.2f}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
