"""Where numba keeps the compiled force laws and kernels: a folder named by their source hash.

numba's own cache checks only the stamp of the file that defines a function, so the kernels in
kernel.py would keep running stale copies of force laws edited in forces.py. Keying the folder on
the sources of forces.py, kernel.py and layout.py, and on the layout itself (which follows the
fields of SeatParameters), makes any edit recompile. NUMBA_CACHE_DIR, when set, still wins.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_HERE = Path(__file__).resolve().parent
_SOURCES = ("forces.py", "kernel.py", "layout.py")


def configure() -> None:
    """Point numba's cache at ``seat/__pycache__/numba-<hash>`` unless the user chose a folder, and
    choose the threading layer of the batched kernel (:func:`seat.kernel.run_shaker_batch`):
    numba's own workqueue unless NUMBA_THREADING_LAYER says otherwise. It is always there and
    survives a fork (the figures are drawn in forked processes; GNU OpenMP does not), and it runs
    one parallel kernel at a time, which :func:`seat.simulate.simulate_batch` guarantees."""
    if not os.environ.get("NUMBA_THREADING_LAYER"):
        numba.config.THREADING_LAYER = "workqueue"
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    from seat import layout  # the parameter vector follows SeatParameters' fields: part of the key

    key = repr((layout.PARAMETERS, layout.STATE, layout.COLUMNS)).encode()
    digest = hashlib.sha256(b"".join((_HERE / name).read_bytes() for name in _SOURCES) + key).hexdigest()
    numba.config.CACHE_DIR = str(_HERE / "__pycache__" / f"numba-{digest[:16]}")
