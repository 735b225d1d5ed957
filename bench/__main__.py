"""``make bench``: the simulator's speed and its ratio against the solve_ivp reference; then
recording reads, Rerun logging, identification, validation and optimisation speed, and the
simulator's accuracy.

Each timing is the median of several runs after one warm-up (which also loads numba's cache).
The reference's settings are fixed here: LSODA, rtol 1e-6, absolute tolerances rtol x each
state's typical magnitude (tests/reference.py), max_step = the input's sample interval.
"""

from __future__ import annotations

import time

import seat
from bench import (
    accuracy,
    identification_speed,
    optimisation_speed,
    recordings_io,
    rerun_speed,
    validation_speed,
)
from bench.timing import median_time
from tests.reference import simulate_reference
from tests.signals import band_limited

FS = 1000.0
LONG_S, SHORT_S = 600.0, 30.0
TARGET_REALTIME, TARGET_RATIO = 5000.0, 300.0


def main() -> int:
    long_input = band_limited(LONG_S, FS, 1.0, 12.5, 2.0, seed=101)
    short_input = long_input[: int(SHORT_S * FS)]
    print(f"simulator: {LONG_S:.0f} s of {FS:.0f} Hz platform acceleration (WNP-like, 2 m/s² r.m.s.), "
          "median of 5, one core")
    for p in (seat.conventional(), seat.modified()):
        wall = median_time(lambda p=p: seat.simulate(p, long_input, FS, 100.0), repeats=5)
        print(f"  {p.name:12s} {wall * 1e3:8.1f} ms   {LONG_S / wall:8.0f} simulated s per wall s"
              + (f"   (target >= {TARGET_REALTIME:.0f})" if p.reservoir else ""))
    print(f"reference: solve_ivp LSODA rtol 1e-6, max_step 1/fs, plain Python right-hand side, "
          f"{SHORT_S:.0f} s input, same run")
    for p in (seat.conventional(), seat.modified()):
        ours = median_time(lambda p=p: seat.simulate(p, short_input, FS, 100.0), repeats=9)
        t0 = time.perf_counter()
        simulate_reference(p, short_input, FS, 100.0, method="LSODA", rtol=1e-6, max_step=1.0 / FS)
        ref = time.perf_counter() - t0
        print(f"  {p.name:12s} reference {ref:6.2f} s   simulator {ours * 1e3:6.2f} ms   "
              f"ratio {ref / ours:6.0f}x   (target >= {TARGET_RATIO:.0f})")
    recordings_io.main()
    rerun_speed.main()
    identification_speed.main()
    validation_speed.main()
    optimisation_speed.main()
    accuracy.main()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
