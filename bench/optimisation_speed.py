"""Optimisation sweep speed: designs per second on 120 s of WNP, serial in this process and on a
2-worker dask LocalCluster, measured in the same run (the serial rate is the baseline)."""

from __future__ import annotations

import time

import seat
from optimisation import sweep
from optimisation.design import grid
from recordings import excitation

DESIGNS = 4  # per axis: 64 designs
DURATION_S, FS, LOAD = 120.0, 1000.0, 100.0


def main() -> None:
    acc = excitation.synthesise("WNP", DURATION_S, FS, 1)
    designs = grid(DESIGNS)
    base = seat.modified()
    sweep.serial(designs[:2], base, acc, FS, LOAD)  # numba's cache, once
    t0 = time.perf_counter()
    sweep.serial(designs, base, acc, FS, LOAD)
    t_serial = time.perf_counter() - t0
    client = sweep.connect(workers=2)
    try:
        t_warm = sweep.warm(client, base, acc, FS, LOAD)  # each worker's first import and cached compile
        t0 = time.perf_counter()
        sweep.on_cluster(designs, base, acc, FS, LOAD, client)
        t_cluster = time.perf_counter() - t0
    finally:
        client.close()
    n = len(designs)
    print(f"optimisation sweep: {n} designs of {DURATION_S:g} s WNP")
    print(f"  serial        {n / t_serial:6.1f} designs/s")
    print(f"  2 dask workers {n / t_cluster:5.1f} designs/s   ({t_serial / t_cluster:.2f}x serial); "
          f"a 10x10x10 grid would take {1000 / (n / t_cluster):.0f} s (limit 60 s); workers' start-up "
          f"{t_warm:.1f} s")


if __name__ == "__main__":
    main()
