"""``make view``: one Rerun .rrd per recording under ``out/rerun/``, opened in the viewer when
there is a display (see :mod:`pipeline.rerun_log` for what each file holds)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import seat
from pipeline.rerun_log import write_rrd


def write_all(paths: list[Path], out_dir: Path, p: seat.SeatParameters | None, progress: bool = False) -> list[Path]:
    """An .rrd in ``out_dir`` for each recording in ``paths`` (same stem); returns the files."""
    from tqdm import tqdm

    return [write_rrd(path, out_dir / f"{path.stem}.rrd", p)
            for path in tqdm(paths, desc="rerun", unit="run", disable=not progress)]


def has_display() -> bool:
    """Whether a viewer window can open here (macOS and Windows always; elsewhere X11 or Wayland)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def viewer_command(files: list[Path]) -> list[str]:
    """The command that opens ``files`` in the Rerun viewer (the one rerun-sdk installs)."""
    rerun = shutil.which("rerun", path=str(Path(sys.executable).parent)) or "rerun"
    return [rerun, *map(str, files)]


def open_viewer(files: list[Path]) -> None:
    subprocess.Popen(viewer_command(files), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                     start_new_session=True)
