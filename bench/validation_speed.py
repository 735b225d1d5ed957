"""Validation speed: ``make validate``'s work after identification, on the virtual rig's default
recordings (seed 1): the refinement on its 3 training runs, 54 shaker runs of 180 s against the
component and the refined set, 40 parameter draws on Table 1's 9 runs, the damping tests, the
outputs and figures. The baseline measured in the same run is the time to
only read the same 56 recordings."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import recordings
from pipeline.identify import identify
from pipeline.validate import run, write
from recordings import catalogue
from recordings.virtual_rig import record_all

LIMIT_S = 60.0


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "rec"
        for _ in record_all(rec):
            pass
        identify(rec, Path(tmp) / "ident", figures=False)
        parameters = Path(tmp) / "ident" / "parameters.toml"
        t0 = time.perf_counter()
        v = run(rec, parameters)
        write(v, rec, parameters, Path(tmp) / "val")
        total = time.perf_counter() - t0
        validation_kinds = catalogue.kinds_for(catalogue.VALIDATION)
        paths = [p for p in sorted(rec.glob("*.mcap")) if recordings.read_meta(p).test_kind in validation_kinds]
        t0 = time.perf_counter()
        for p in paths:
            recordings.read(p)
        reading = time.perf_counter() - t0
    print(f"validation: after identification, {len(v.runs)} shaker runs, outputs and figures, {total:.1f} s "
          f"(limit {LIMIT_S:.0f} s; {total / LIMIT_S:.2f} of it); {total / reading:.1f}x the time to only read "
          f"its {len(paths)} recordings ({reading:.1f} s)")
    print("  " + ", ".join(f"{k} {s:.1f} s" for k, s in v.seconds.items()) + ", writing and figures "
          f"{total - sum(v.seconds.values()):.1f} s")


if __name__ == "__main__":
    main()
