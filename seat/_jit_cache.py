"""Where numba keeps the compiled force laws and kernels: a folder named by their source hash.

numba's own cache checks only the stamp of the file that defines a function, so the kernels in
kernel.py would keep running stale copies of force laws edited in forces.py. Keying the folder on
the sources of both makes any edit recompile. NUMBA_CACHE_DIR, when set, still wins.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba

_HERE = Path(__file__).resolve().parent
_SOURCES = ("forces.py", "kernel.py")


def configure() -> None:
    """Point numba's cache at ``seat/__pycache__/numba-<hash>`` unless the user chose a folder."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    digest = hashlib.sha256(b"".join((_HERE / name).read_bytes() for name in _SOURCES)).hexdigest()
    numba.config.CACHE_DIR = str(_HERE / "__pycache__" / f"numba-{digest[:16]}")
