"""Identification speed: every stage on the virtual rig's characterisation recordings (seed 1)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import seat
from pipeline.identify import identify
from recordings.virtual_rig import RigConfig, Truth, record_runs

LIMIT_S = 60.0


def main() -> None:
    config, truth = RigConfig(seed=1), Truth.from_modified(seat.modified())
    with tempfile.TemporaryDirectory() as tmp:
        record_runs(Path(tmp) / "rec", truth, config)
        identify(Path(tmp) / "rec", Path(tmp) / "warm", figures=False)  # numba's compile, once
        _, results, _ = identify(Path(tmp) / "rec", Path(tmp) / "out")
    total = sum(r.seconds for r in results)
    print(f"identification: every stage on the virtual rig's characterisation recordings, {total:.1f} s "
          f"(limit {LIMIT_S:.0f} s; {total / LIMIT_S:.2f} of it)")
    print("  " + ", ".join(f"{r.stage} {r.seconds:.2f} s" for r in results))
