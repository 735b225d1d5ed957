"""Screenshots of the Rerun files as a user sees them: Rerun's own web viewer in headless Chromium
(software WebGL), one of the 100 kg shaker file on its first tab and one each of a friction and a buffers
run in the characterisation file. ``make rerun-screenshots`` (after ``make recordings``) writes
docs/rerun_shaker.png, docs/rerun_friction.png and docs/rerun_buffers.png; look at them.
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import seat
from pipeline.view import CHARACTERISATION, shaker_file, write_all
from tests.browser import Browser

ROOT = Path(__file__).resolve().parents[1]
RECORDINGS = ROOT / "data" / "recordings"
IDENTIFIED = ROOT / "out" / "identification" / "parameters.toml"
SIZE = (1600, 1000)  # px
SETTLE_S = {"shaker": 150.0, CHARACTERISATION: 60.0}  # software WebGL draws slowly: at 20 s a tab was still empty


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def shoot(rrd: Path, png: Path, settle_s: float) -> None:
    """Serve ``rrd`` to Rerun's web viewer, open it in Chromium, and save the screen as ``png``."""
    web, grpc = _free_port(), _free_port()
    server = subprocess.Popen([str(Path(sys.executable).parent / "rerun"), str(rrd), "--web-viewer",
                               "--web-viewer-port", str(web), "--port", str(grpc)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        for line in server.stdout:
            if re.search(r"Hosting a web-viewer", line) or time.monotonic() > deadline:
                break
        url = f"http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A{grpc}%2Fproxy"
        with Browser(width=SIZE[0], height=SIZE[1], timeout=settle_s + 120, webgl=True) as browser:
            browser.navigate(url, settle_s=settle_s)
            browser.screenshot(png)
    finally:  # the rerun script starts the viewer's binary as its child: the whole group
        os.killpg(server.pid, signal.SIGTERM)
        server.wait(timeout=30)
    print(f"{png}: {rrd.name} in the web viewer")


def main() -> int:
    paths = sorted(RECORDINGS.glob("*.mcap"))
    if not paths:
        print(f"error: {RECORDINGS}: no recordings (make recordings)", file=sys.stderr)
        return 2
    p = seat.load(IDENTIFIED) if IDENTIFIED.exists() else seat.modified()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        write_all(paths, out, p, open_on="friction_1Hz")
        shoot(out / shaker_file(100.0)[0], ROOT / "docs" / "rerun_shaker.png", SETTLE_S["shaker"])
        shoot(out / CHARACTERISATION, ROOT / "docs" / "rerun_friction.png", SETTLE_S[CHARACTERISATION])
        characterisation = [path for path in paths if not path.stem.startswith(("shaker", "damping"))]
        write_all(characterisation, out, p, open_on="buffers_80mm")
        shoot(out / CHARACTERISATION, ROOT / "docs" / "rerun_buffers.png", SETTLE_S[CHARACTERISATION])
    return 0


if __name__ == "__main__":
    sys.exit(main())
