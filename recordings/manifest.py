"""A folder's ``manifest.json``: the recordings a campaign is made of, each with its SHA-256.

The virtual rig and the import write one; identification and validation check it before they
read a recording, so a folder written part-way, or mixed from two campaigns, is refused in one
line instead of being used as though it were one campaign. A folder without a manifest (a lab's
own, or one a user assembled) is read as it is.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from recordings.format import RecordingError

MANIFEST = "manifest.json"


def sha256(path: Path) -> str:
    """The SHA-256 of a file's bytes (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def write(folder: Path, hashes: dict[str, str], **about: object) -> Path:
    """Write ``folder/manifest.json`` (replacing it whole, never in part): ``about`` (what made the
    campaign) and ``sha256``, each recording's name and hash."""
    path = Path(folder) / MANIFEST
    tmp = path.with_name(f".{MANIFEST}.partial")
    tmp.write_text(json.dumps(about | {"sha256": dict(sorted(hashes.items()))}, indent=1), encoding="utf-8")
    os.replace(tmp, path)
    return path


def add(folder: Path, *paths: Path) -> None:
    """List ``paths`` (recordings now in ``folder``) in its manifest, where it has one."""
    have = read(folder)
    if have is not None:
        hashes = have.pop("sha256") | {Path(p).name: sha256(Path(p)) for p in paths}
        write(folder, hashes, **have)


def read(folder: Path) -> dict | None:
    """The folder's manifest, or None when it has none; a manifest that cannot be read is an error."""
    path = Path(folder) / MANIFEST
    if not path.exists():
        return None
    try:
        have = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RecordingError(f"{path}: not a readable manifest ({exc})") from None
    if not isinstance(have, dict) or not isinstance(have.get("sha256"), dict):
        raise RecordingError(f"{path}: not a manifest (no table of sha256 by file)")
    return have


def problems(folder: Path) -> list[str]:
    """How the folder's recordings differ from its manifest: each listed one missing or changed,
    each recording not listed (empty when they agree, or when there is no manifest)."""
    folder = Path(folder)
    have = read(folder)
    if have is None:
        return []
    listed: dict[str, str] = have["sha256"]
    present = {p.name for p in folder.glob("*.mcap")}
    out = [f"{name} is listed but missing" for name in sorted(set(listed) - present)]
    out += [f"{name} is not listed" for name in sorted(present - set(listed))]
    out += [f"{name} has changed since the manifest was written" for name in sorted(set(listed) & present)
            if sha256(folder / name) != listed[name]]
    return out


def check(folder: Path) -> None:
    """Refuse, in one line, a folder whose recordings are not the ones its manifest lists."""
    found = problems(folder)
    if found:
        more = f" (and {len(found) - 1} more)" if len(found) > 1 else ""
        raise RecordingError(f"{folder}: not the campaign its {MANIFEST} lists: {found[0]}{more}; a campaign "
                             f"written part-way, or edited (remove {MANIFEST} to use the folder as it is)")
