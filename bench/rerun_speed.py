"""Rerun logging speed: a recording of 4 channels × 1 kHz × 600 s to an .rrd (``send_columns``),
against writing the same samples as MCAP, measured in the same run."""

from __future__ import annotations

import tempfile
from pathlib import Path

import recordings
from bench.recordings_io import synthetic_recording
from bench.timing import median_time
from pipeline.rerun_log import write_rrd

LIMIT_S = 2.0


def main() -> None:
    meta, data, units = synthetic_recording()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mcap"
        recordings.write(path, meta, data, units)
        t_rrd = median_time(lambda: write_rrd(path, Path(tmp) / "bench.rrd"), repeats=3)
        size = (Path(tmp) / "bench.rrd").stat().st_size / 1e6

        def mcap_write() -> None:
            recordings.write(Path(tmp) / "again.mcap", meta, data, units, overwrite=True)

        t_mcap = median_time(mcap_write, repeats=3)
    print(f"rerun: 4 channels x 1 kHz x 600 s to .rrd ({size:.0f} MB), spectra and loop included, no simulation")
    print(f"  {t_rrd * 1e3:6.0f} ms   (limit {LIMIT_S * 1e3:.0f} ms)   {t_rrd / t_mcap:4.1f}x the time of writing "
          f"the same samples as MCAP ({t_mcap * 1e3:.0f} ms)")


if __name__ == "__main__":
    main()
