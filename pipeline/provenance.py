"""Where a result came from: the inputs' SHA-256, the package's version, the git commit of the
checkout (where there is one), the date and the command line. Every output folder records it
(``summary.json``, the report's provenance table).

``SOURCE_DATE_EPOCH`` (the reproducible-builds convention) fixes the date, so that the same
inputs give byte-identical outputs when that is wanted.
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path

from recordings.manifest import sha256

PACKAGE = "seat-rig"
ROOT = Path(__file__).resolve().parents[1]  # the checkout (or the installed package's parent)


@dataclass(frozen=True)
class Input:
    file: str  # the path as given
    sha256: str


@dataclass(frozen=True)
class Provenance:
    """What produced an output."""

    package: str  # "seat-rig 0.x.y"
    commit: str | None  # the checkout's git commit, "+dirty" when it has uncommitted changes; None outside git
    date: str  # UTC, ISO 8601
    command: str  # the command line, shell-quoted
    inputs: tuple[Input, ...]

    def to_dict(self) -> dict:
        return asdict(self) | {"inputs": [asdict(i) for i in self.inputs]}

    @classmethod
    def from_dict(cls, d: dict) -> Provenance:
        return cls(d["package"], d["commit"], d["date"], d["command"], tuple(Input(**i) for i in d["inputs"]))


def version() -> str:
    """The package's version (``pipeline.__version__``, which pyproject.toml's metadata reads)."""
    from pipeline import __version__

    return __version__


def commit(root: Path = ROOT) -> str | None:
    """The git commit of ``root``'s checkout ("+dirty" with uncommitted changes), None without git."""
    if not (root / ".git").exists():
        return None
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return head + ("+dirty" if dirty else "")


def now() -> str:
    """UTC now (or ``SOURCE_DATE_EPOCH``), ISO 8601 to the second."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    t = datetime.fromtimestamp(int(epoch), UTC) if epoch and epoch.isdigit() else datetime.now(UTC)
    return t.replace(microsecond=0).isoformat().replace("+00:00", "Z")


def collect(inputs: list[Path], argv: list[str] | None = None) -> Provenance:
    """The provenance of an output made from ``inputs`` by the command ``argv`` (default: this
    process's)."""
    argv = list(sys.argv) if argv is None else argv
    if argv and argv[0].endswith("__main__.py"):
        argv = ["python -m pipeline", *argv[1:]]
    command = " ".join([argv[0], *(shlex.quote(a) for a in argv[1:])]) if argv else ""
    return Provenance(f"{PACKAGE} {version()}", commit(), now(), command,
                      tuple(Input(str(p), sha256(p)) for p in sorted(inputs)))
