"""``make view``'s files on the virtual rig's 66 default recordings (seed 1), the identified seat
simulated on the shaker runs: their size in all and the time to write them, against the targets of
issue 17 (≤ 600 MB of .rrd, ≤ 15 s). The baseline measured in the same run is the time to only read
the 66 recordings."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import recordings
from pipeline.identify import identify
from pipeline.view import write_all
from recordings.virtual_rig import record_all

LIMIT_MB, LIMIT_S = 600.0, 15.0


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "rec"
        for _ in record_all(rec):
            pass
        p, _, _ = identify(rec, Path(tmp) / "ident", figures=False)
        paths = sorted(rec.glob("*.mcap"))
        t0 = time.perf_counter()
        for path in paths:
            recordings.read(path)
        reading = time.perf_counter() - t0
        t0 = time.perf_counter()
        files = write_all(paths, Path(tmp) / "rrd", p)
        total = time.perf_counter() - t0
        sizes = {f.name: f.stat().st_size / 1e6 for f in files}
    size = sum(sizes.values())
    print(f"rerun: {len(paths)} recordings to {', '.join(f'{k} {v:.0f} MB' for k, v in sizes.items())}")
    print(f"  {size:6.0f} MB in all (limit {LIMIT_MB:.0f} MB)   {total:5.1f} s (limit {LIMIT_S:.0f} s)   "
          f"{total / reading:4.1f}x the time to only read them ({reading:.1f} s)")


if __name__ == "__main__":
    main()
