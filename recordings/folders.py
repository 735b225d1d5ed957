"""How every stage writes its output folder.

- **Claimed first** (:func:`claimed`): before any computing, the folder's place is checked (it
  can be written, its disk has room) and locked, so a second run into the same folder refuses at
  once in one line instead of mixing its files with the first's.
- **Written aside** (:func:`staged`): under ``<out>.partial``, renamed when complete; a run that
  fails or is killed leaves no folder that looks whole.
- **Nothing good displaced**: an earlier complete result becomes ``<out>.previous``; a failed
  run's folder (one holding ``failed.txt``) is never kept as ``.previous``, so however many runs
  fail in a row the last good result survives.
"""

from __future__ import annotations

import fcntl
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

FAILED = "failed.txt"  # what a failed run leaves in its folder

# free space a run needs on the output's disk [bytes]: about twice what it writes for the paper's
# campaign here, at least 10 MB (`du -sb` after `make validate`: identification 0.33 MB,
# validation 1.10 MB, the virtual rig's 66 recordings 105.95 MB; `optimise --grid 3` 1.05 MB)
NEEDS = {"identification": 10e6, "validation": 10e6, "optimisation": 10e6, "recordings": 215e6}


class OutputError(OSError):
    """An output folder that cannot be used; the message names it and says why (one line)."""


def _lock_path(out: Path) -> Path:
    return out.with_name(f".{out.name}.lock")


@contextmanager
def claimed(out: Path | str, needs: float = 10e6) -> Iterator[Path]:
    """Hold the output folder ``out`` for one run: refuse at once, naming it, when its place
    cannot be written, its disk has less than ``needs`` bytes free, it is a file, or another run
    holds it. The lock (``flock`` on ``.<name>.lock`` beside it) goes with the process, so a
    killed run leaves none behind."""
    out = Path(out).resolve()
    here = Path.cwd().resolve()
    if out == here or out in here.parents:
        raise OutputError(f"{out}: the current folder or one above it; an output needs a folder of its own "
                          "(it is replaced as a whole)")
    if out.exists() and not out.is_dir():
        raise OutputError(f"{out}: exists and is not a folder")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        probe = out.with_name(f".{out.name}.probe")
        probe.write_bytes(b"x")
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"{out}: cannot be written there ({exc.strerror})") from None
    free = shutil.disk_usage(out.parent).free
    if free < needs:
        raise OutputError(f"{out}: {free / 1e6:.1f} MB free on its disk; this run writes up to "
                          f"{needs / 1e6:.0f} MB")
    fd = os.open(_lock_path(out), os.O_CREAT | os.O_RDWR, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise OutputError(f"{out}: another run (process {holder}) is writing it; wait for it to end, "
                              "or choose another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        yield out
    finally:
        os.close(fd)  # releases the lock


def staging(out: Path) -> Path:
    """An empty ``<out>.partial`` to write into."""
    tmp = out.with_name(out.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    return tmp


@contextmanager
def staged(out: Path) -> Iterator[Path]:
    """Write into the ``<out>.partial`` this yields; it becomes ``out`` when the block ends
    without an error (:func:`publish`) and is removed when it does not."""
    out = Path(out).resolve()
    tmp = staging(out)
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    publish(tmp, out)


def is_failure(folder: Path) -> bool:
    """Whether ``folder`` is what a failed run left (it holds ``failed.txt``)."""
    return (folder / FAILED).exists()


def keep_previous(out: Path) -> None:
    """Clear the way for a new ``out``: an earlier complete result moves to ``<out>.previous``
    (replacing an older one there); a failed run's folder is removed, leaving ``.previous`` as it
    is."""
    if not out.exists():
        return
    if is_failure(out):
        shutil.rmtree(out)
        return
    previous = out.with_name(out.name + ".previous")
    shutil.rmtree(previous, ignore_errors=True)
    out.rename(previous)


def publish(tmp: Path, out: Path) -> Path:
    """``tmp`` becomes ``out`` (:func:`keep_previous` first)."""
    keep_previous(out)
    tmp.rename(out)
    return out
