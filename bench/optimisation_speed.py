"""Optimisation sweep speed on 120 s of WNP, every rate measured in the same run.

The baseline is one core's simulation rate: the plain compiled kernel (:func:`seat.kernel.run_shaker`,
every output row written) on one design, in seconds simulated per second. From it the ideal for
the sweep on this machine's cores: designs × 120 s / (cores × that rate). Measured against it:

- the sweep in this process (the batched kernel, numba's parallel loop over designs, one thread
  per core; target within 1.3× of the ideal, issue 18);
- the same batched path on one thread (what one worker does), and on a dask LocalCluster of 2
  single-threaded workers, against that one-thread time over 2 (target within 1.3×).
"""

from __future__ import annotations

import time

import numpy as np

import seat
from optimisation import cluster, sweep
from optimisation.design import apply, grid
from recordings import excitation
from seat import kernel, layout
from seat.equilibrium import initial_state
from seat.parallel import workers
from seat.simulate import _state_vector, parameter_vector

DESIGNS = 10  # per axis: the default grid's 1000 designs
DURATION_S, FS, LOAD = 120.0, 1000.0, 100.0


def _best(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def kernel_rate(base: seat.SeatParameters, acc: np.ndarray) -> float:
    """One core's rate [s simulated per s] of the plain kernel on the middle design."""
    p = apply(base, grid(3)[13])
    P, y0 = parameter_vector(p, LOAD), _state_vector(initial_state(p, LOAD))
    out = np.empty((acc.size, len(layout.COLUMNS)))
    kernel.run_shaker(P, acc, FS, 1, y0, out)  # compiled or loaded from the cache
    return DURATION_S / _best(lambda: kernel.run_shaker(P, acc, FS, 1, y0, out), 5)


def main() -> None:
    acc = excitation.synthesise("WNP", DURATION_S, FS, 1)
    base = seat.modified()
    designs = grid(DESIGNS)
    rate = kernel_rate(base, acc)
    cores = workers()
    sweep.local(designs[:2], base, acc, FS, LOAD)  # numba's cache, once
    t_local = _best(lambda: sweep.local(designs, base, acc, FS, LOAD), 2)
    ideal = len(designs) * DURATION_S / (cores * rate)
    t_one = _best(lambda: sweep.local(designs, base, acc, FS, LOAD, threads=1), 1)
    client = cluster.connect(workers=2)
    try:
        t_warm = sweep.warm(client, base, acc, FS, LOAD)  # each worker's first import and cached compile
        t_cluster = _best(lambda: sweep.on_cluster(designs, base, acc, FS, LOAD, client), 2)
    finally:
        client.close()
    print(f"optimisation sweep: designs of {DURATION_S:g} s WNP on {cores} cores; one core's kernel "
          f"simulates {rate:,.0f} s/s (the baseline)")
    print(f"  {len(designs)} designs in this process: {t_local:.2f} s; ideal {ideal:.2f} s; "
          f"{t_local / ideal:.2f}x the ideal (target 1.3x)")
    print(f"  {len(designs)} designs, batched on 1 thread {t_one:.2f} s; on 2 dask workers {t_cluster:.2f} s: "
          f"{t_cluster / (t_one / 2):.2f}x serial-per-worker (target 1.3x); workers' start-up {t_warm:.1f} s")


if __name__ == "__main__":
    main()
