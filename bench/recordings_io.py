"""Recording read speed: 4 channels × 1 kHz × 600 s, against reading the same samples from .npy."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

import recordings
from bench.timing import median_time
from recordings import TestMeta

LIMIT_S = 0.2


def synthetic_recording() -> tuple[TestMeta, pd.DataFrame, dict[str, str]]:
    """(meta, data, units) of a 4-channel, 1 kHz, 600 s shaker recording of random samples."""
    fs, n = 1000.0, 600_000
    rng = np.random.default_rng(0)
    names = ["a_platform", "x_platform", "a_seat", "z"]
    data = pd.DataFrame({c: rng.normal(size=n) for c in names}, index=pd.Index(np.arange(n) / fs, name="t"))
    units = {"a_platform": "m/s^2", "x_platform": "m", "a_seat": "m/s^2", "z": "m"}
    return TestMeta(test_kind="shaker", seat="bench", load_mass=100.0, sample_rate=fs, excitation="EM3"), data, units


def main() -> None:
    meta, data, units = synthetic_recording()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mcap"
        t0 = time.perf_counter()
        recordings.write(path, meta, data, units)
        t_write = time.perf_counter() - t0
        raw = Path(tmp) / "bench.npy"
        np.save(raw, data.to_numpy())
        t_read = median_time(lambda: recordings.read(path))
        t_raw = median_time(lambda: np.load(raw))
        size = path.stat().st_size / 1e6
    print(f"recordings: 4 channels x 1 kHz x 600 s ({size:.1f} MB MCAP, zstd)")
    print(f"  read  {t_read * 1e3:6.1f} ms   (limit {LIMIT_S * 1e3:.0f} ms)   "
          f"{t_read / t_raw:4.1f}x the time of np.load of the same samples ({t_raw * 1e3:.1f} ms)")
    print(f"  write {t_write * 1e3:6.1f} ms")
