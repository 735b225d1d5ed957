"""Where the friction's k_ff error comes from on a seat unlike Appendix A: the displacement's noise
on each run.

``python -m bench.friction_reversals [SEAT] [SEEDS...]`` records the friction runs of coverage
seat SEAT (1-based, :func:`bench.seat_coverage.seats`; default 3) at the rig's transducer with the
displacement's noise alone (load cell and pressure noise-free; the earlier stages exact) for each
noise seed of bench.seat_coverage (default 0 1 3 4), and fits k_ff with:

- the recording as it is;
- the same noise negated (an error linear in the noise changes sign);
- the slow run's noise drawn afresh (seeded), the 1 Hz run's kept.

Prints k_ff's relative error for each. About 10 s a seed.
"""

from __future__ import annotations

import sys
import tempfile
from dataclasses import replace

import numpy as np

from bench.seat_coverage import SEAT_SEEDS, seats
from identification import friction
from identification.common import RecordingSet
from identification.stage import Prior
from recordings import sensors
from recordings.virtual_rig import RigConfig, Truth, record_runs


def _runs(truth, config: RigConfig) -> RecordingSet:
    return RecordingSet(record_runs(tempfile.mkdtemp(), Truth.from_modified(truth), config, ("friction",)))


def k_ff_error(truth, ideal_z: list[np.ndarray], noise: list[np.ndarray]) -> float:
    """k_ff's relative error fitted on the ideal runs with ``noise`` [m] added to each run's z."""
    recs = _runs(truth, RigConfig.ideal())
    for rec, z, n in zip(recs.find("friction", friction.NAME), ideal_z, noise, strict=True):
        rec.data["z"] = z + n
    return friction.identify(recs, Prior(truth)).values["k_ff"] / truth.k_ff - 1


def main(seat_number: int = 3, noise_seeds: tuple[int, ...] = (0, 1, 3, 4)) -> None:
    for name in ("p_as", "F"):  # the displacement's noise alone
        sensors.SENSORS[name] = replace(sensors.SENSORS[name], noise_rms=0.0)
    k = seat_number - 1
    truth = seats()[k]
    ideal_z = [r.data["z"].to_numpy().copy() for r in _runs(truth, RigConfig.ideal()).find("friction", friction.NAME)]
    print(f"coverage seat {seat_number} (β/γ {truth.beta / truth.gamma:.2g}), k_ff's relative error [%]")
    print(f"{'seed':>4s} {'as recorded':>12s} {'negated':>8s} {'slow run afresh':>16s}")
    for seed in noise_seeds:
        recorded = _runs(truth, RigConfig.noise_only(seed=seed + SEAT_SEEDS * k)).find("friction", friction.NAME)
        noise = [r.data["z"].to_numpy() - z for r, z in zip(recorded, ideal_z, strict=True)]
        fresh = [noise[0], np.random.default_rng(seed).normal(0.0, float(np.std(noise[1])), noise[1].size)]
        errors = [k_ff_error(truth, ideal_z, n) for n in (noise, [-x for x in noise], fresh)]
        print(f"{seed:4d} " + " ".join(f"{100 * e:+{w}.3f}" for e, w in zip(errors, (12, 8, 16), strict=True)),
              flush=True)


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:]]
    main(*args[:1], **({"noise_seeds": tuple(args[1:])} if len(args) > 1 else {}))
