"""The coverage of identification's standard errors on seats unlike Appendix A.

``python -m bench.seat_coverage [SEEDS] [FIRST] [--seats N] [--json FILE]`` makes six seats (:func:`seats`: every
determined parameter of Appendix A moved by 5-25 % in directions drawn once, with a fixed seed,
before any result; β/γ from 0.5 to 2), records every characterisation test of each on the
virtual rig with sensor noise only (seeds FIRST..FIRST+SEEDS-1), once with the rig's own
transducers and once with the friction test at a lab's grade (0.05 mm at 200 Hz), identifies
them from Appendix A, and measures:

- per parameter, the share of cases whose ±1.96 σ covers the truth, which must lie in 90-99 %;
- per case, Σz² over the parameters it determined, against that sum's own 99th percentile (the
  z are correlated within a stage: the percentile is that of Σ of the correlated squares, from
  the stages' correlation matrices by Monte Carlo); under it in at least 98 % of cases.

The limits were fixed before the first run. Exits 1 naming each miss. About 30 s a
case on one core; the cases run on two processes.
"""

from __future__ import annotations

import json
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import seat
from identification import stages
from identification.common import RecordingSet, covariance
from pipeline.identify import run_stages
from recordings.virtual_rig import RigConfig, Truth, record_runs

COVER = (0.90, 0.99)  # the share of ±1.96 σ intervals covering the truth, per parameter
SUM_Z2_SHARE = 0.98  # of cases whose Σz² stays under its 99th percentile
RATIOS = (0.5, 0.7, 1.4, 2.0, 0.6, 1.7)  # β/γ of the six seats
SEAT_SEEDS = 100  # seat k's noise seeds start at 100 k
LAB_SEEDS = 1000  # the lab-grade cases' noise seeds start 1000 further on


def seats(n: int = 6) -> list[seat.SeatParameters]:
    """Appendix A's modified seat with every determined parameter moved by 5-25 % up or down
    (drawn with seed 20261221, fixed before any result), β/γ from :data:`RATIOS`."""
    a, rng = seat.modified(), np.random.default_rng(20261221)
    out = []
    for k in range(n):
        moves = {name: 1 + rng.choice((-1, 1)) * rng.uniform(0.05, 0.25) for name in stages.determined()}
        p = a.replace(**{name: getattr(a, name) * f for name, f in moves.items()}, name=f"coverage seat {k + 1}")
        s, r = p.beta + p.gamma, RATIOS[k % len(RATIOS)]
        out.append(p.replace(beta=s * r / (1 + r), gamma=s / (1 + r)))
    return out


def sum_z2_percentile(corr: np.ndarray, q: float = 0.99, draws: int = 200_000) -> float:
    """The q-quantile of Σ z_i² for z ~ N(0, corr) (Monte Carlo, seeded)."""
    w = np.clip(np.linalg.eigvalsh(corr), 0.0, None)
    x = np.random.default_rng(7).standard_normal((draws, w.size)) ** 2
    return float(np.quantile(x @ w, q))


def case(args: tuple[int, int, bool]) -> dict:
    """One seat, seed and grade: each determined parameter's standard score, Σz² and its percentile."""
    k, seed, lab = args
    truth = seats()[k]
    with tempfile.TemporaryDirectory() as tmp:
        # each seat and grade on noise seeds of its own: the same seed on two seats would draw the same
        # noise, and their errors would not be independent cases
        config = RigConfig.noise_only(seed=seed + SEAT_SEEDS * k + LAB_SEEDS * lab, lab_grade_friction=lab)
        folder = record_runs(tmp, Truth.from_modified(truth), config)
        _, results = run_stages(RecordingSet(folder), seat.modified())
    z, blocks = {}, []
    for r in results:
        names, cov = covariance(r)
        if not names:
            continue
        err = np.sqrt(np.diag(cov))
        blocks.append(cov / np.outer(err, err))
        for n in names:
            z[n] = (r.values[n] - getattr(truth, n)) / r.stderr[n]
    corr = np.zeros((len(z), len(z)))
    i = 0
    for b in blocks:
        corr[i:i + len(b), i:i + len(b)] = b
        i += len(b)
    return {"seat": k, "seed": seed, "lab": lab, "z": z, "sum_z2": float(sum(v * v for v in z.values())),
            "p99": sum_z2_percentile(corr)}


def main(seeds: int = 20, first: int = 0, n_seats: int = 6, keep: str | None = None) -> int:
    jobs = [(k, s, lab) for lab in (False, True) for k in range(n_seats) for s in range(first, first + seeds)]
    with ProcessPoolExecutor(2) as pool:
        done = list(pool.map(case, jobs))
    if keep:  # every case's standard scores, for a closer look
        Path(keep).write_text(json.dumps(done, indent=1), encoding="utf-8")
    misses = []
    print(f"{n_seats} seats x {seeds} seeds x 2 friction grades = {len(done)} cases, noise only")
    print(f"{'parameter':10s} {'cases':>5s} {'rig grade':>9s} {'lab grade':>9s} {'all':>6s}  mean z  spread z")
    for name in stages.determined():
        zs = {lab: np.array([d["z"][name] for d in done if d["lab"] == lab and name in d["z"]]) for lab in (0, 1)}
        every = np.concatenate(list(zs.values()))
        if not every.size:
            print(f"{name:10s}   not determined in any case")
            continue
        cover = {lab: (np.mean(np.abs(v) <= 1.96) if v.size else float("nan")) for lab, v in zs.items()}
        total = float(np.mean(np.abs(every) <= 1.96))
        print(f"{name:10s} {every.size:5d} {cover[0]:9.3f} {cover[1]:9.3f} {total:6.3f}  {every.mean():+.2f}  "
              f"{every.std():.2f}")
        if not COVER[0] <= total <= COVER[1]:
            misses.append(f"{name}: coverage {total:.3f} outside {COVER[0]:.2f}-{COVER[1]:.2f}")
    under = np.mean([d["sum_z2"] <= d["p99"] for d in done])
    worst = max(done, key=lambda d: d["sum_z2"] / d["p99"])
    print(f"Σz² under its 99th percentile in {under:.3f} of cases (limit {SUM_Z2_SHARE}); largest "
          f"{worst['sum_z2']:.1f} against {worst['p99']:.1f} (seat {worst['seat'] + 1}, seed {worst['seed']}, "
          f"{'lab' if worst['lab'] else 'rig'} grade)")
    if under < SUM_Z2_SHARE:
        misses.append(f"Σz² under its 99th percentile in {under:.3f} of cases < {SUM_Z2_SHARE}")
    for m in misses:
        print(f"MISS {m}")
    return 1 if misses else 0


if __name__ == "__main__":
    args = sys.argv[1:]
    options = {k: args[args.index(k) + 1] for k in ("--seats", "--json") if k in args}
    numbers = [int(a) for k, a in enumerate(args) if not a.startswith("--") and (k == 0 or args[k - 1] not in options)]
    sys.exit(main(*numbers[:2], n_seats=int(options.get("--seats", 6)), keep=options.get("--json")))
