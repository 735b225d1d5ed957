"""Sweeps of designs: in this process on every core, or on dask.distributed.

In this process the designs go through the batched compiled kernel (:func:`seat.simulate_batch`:
numba's parallel loop over designs, one thread per core, the excitation shared, nothing pickled).
On a cluster the excitation is scattered to every worker once, and the designs go out in
batches that each run for at least :data:`MIN_TASK_S` (a design's simulation takes tens of
milliseconds, so single-design tasks would spend more on the scheduler than on the seat). The
results do not depend on how the designs are split: each design's simulation is deterministic.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

import seat
from optimisation.criteria import COLUMNS, evaluate_batch
from optimisation.design import DISPLAY, NAMES
from seat.parallel import workers
from seat.progress import phase

MIN_TASK_S = 0.1


def frame(designs: np.ndarray, values: np.ndarray) -> pd.DataFrame:
    """Designs and their criteria as a table (SI columns, plus display-unit columns of the designs)."""
    df = pd.DataFrame(designs, columns=list(NAMES))
    for k, c in enumerate(COLUMNS):
        df[c] = values[:, k]
    for n in NAMES:
        unit, factor = DISPLAY[n]
        if unit != "-":
            df[f"{n}_{unit.replace('/', '_per_').replace(' ', '_').replace('(', '').replace(')', '')}"] = df[n] * factor
    return df


def local(designs: np.ndarray, base: seat.SeatParameters, acc: np.ndarray, fs: float, load: float,
          threads: int | None = None) -> np.ndarray:
    """Every design in this process, through the batched kernel on ``threads`` threads (default:
    every core the process may use), the record shared (a progress step, :mod:`seat.progress`)."""
    with phase("designs", total=len(designs)) as step:
        return evaluate_batch(designs, base, acc, fs, load, threads or workers(), step.advance)


def serial(designs: np.ndarray, base: seat.SeatParameters, acc: np.ndarray, fs: float, load: float) -> np.ndarray:
    """:func:`local` on one thread."""
    return local(designs, base, acc, fs, load, threads=1)


def batch_size(n_designs: int, n_workers: int, seconds_per_design: float) -> int:
    """Designs per task: enough for MIN_TASK_S, and about four tasks per worker for balance."""
    at_least = math.ceil(MIN_TASK_S / max(seconds_per_design, 1e-6))
    balanced = math.ceil(n_designs / (4 * max(n_workers, 1)))
    return max(1, at_least, balanced)


def on_cluster(designs: np.ndarray, base: seat.SeatParameters, acc: np.ndarray, fs: float, load: float,
               client) -> np.ndarray:
    """The same as :func:`serial`, on the dask client's workers (a progress step, :mod:`seat.progress`)."""
    from distributed import as_completed

    t0 = time.perf_counter()
    first = evaluate_batch(designs[:1], base, acc, fs, load, threads=1)  # also the time of one design
    per_design = time.perf_counter() - t0
    info = client.scheduler_info(n_workers=-1)["workers"]
    n_workers = max(1, len(info))
    threads = min((w.get("nthreads", 1) for w in info.values()), default=1)  # each worker's batch on its threads
    size = batch_size(len(designs) - 1, n_workers, per_design)
    acc_future = client.scatter(acc, broadcast=True, hash=False)  # a key of its own: no race with an earlier release
    chunks = [(k, designs[k:k + size]) for k in range(1, len(designs), size)]
    futures = {client.submit(evaluate_batch, chunk, base, acc_future, fs, load, threads, pure=False): k
               for k, chunk in chunks}
    out = np.empty((len(designs), len(COLUMNS)))
    out[0] = first[0]
    with phase("designs", total=len(designs)) as step:
        step.advance()
        for future in as_completed(futures):
            k = futures[future]
            values = future.result()
            out[k:k + len(values)] = values
            step.advance(len(values))
    return out


def warm(client, base: seat.SeatParameters, acc: np.ndarray, fs: float, load: float) -> float:
    """Load the compiled simulator on every worker (one short design each); returns the seconds."""
    t0 = time.perf_counter()
    client.run(evaluate_batch, np.array([[1e-3, 1e-8, 3.0]]), base, acc[: round(2 * fs)], fs, load, 1)
    return time.perf_counter() - t0
