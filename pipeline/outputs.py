"""How every stage writes its output folder: under ``<out>.partial``, renamed when complete, with
an earlier result kept as ``<out>.previous``, so an interrupted run never leaves a folder that
looks whole and nothing is silently lost."""

from __future__ import annotations

import shutil
from pathlib import Path


def staging(out: Path) -> Path:
    """An empty ``<out>.partial`` to write into."""
    tmp = out.with_name(out.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    return tmp


def keep_previous(out: Path) -> None:
    """Move an earlier result aside to ``<out>.previous`` (replacing an older one there)."""
    if out.exists():
        previous = out.with_name(out.name + ".previous")
        shutil.rmtree(previous, ignore_errors=True)
        out.rename(previous)


def publish(tmp: Path, out: Path) -> Path:
    """``tmp`` becomes ``out``; an earlier ``out`` becomes ``<out>.previous``."""
    keep_previous(out)
    tmp.rename(out)
    return out
