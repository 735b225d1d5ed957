"""What the test files share: the command-line helper."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

import pipeline  # noqa: F401  before numpy loads: it sets OPENBLAS_NUM_THREADS, as the command does

ROOT = Path(__file__).resolve().parents[1]


def run_pipeline(*args: str | Path, env: Mapping[str, str] | None = None, timeout: float | None = None,
                 quiet: bool = True) -> subprocess.CompletedProcess[str]:
    """``python -m pipeline ARGS`` from the checkout, as a user runs it; output captured, never raises.
    ``quiet``: with --quiet, so that stderr holds only what the command says of its result (the
    progress lines are tested on their own, tests/test_progress.py)."""
    quiet_flag = ["--quiet"] if quiet else []
    return subprocess.run([sys.executable, "-m", "pipeline", *quiet_flag, *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, check=False, env=None if env is None else dict(env),
                          timeout=timeout)
