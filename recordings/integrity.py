"""End-to-end integrity of a recording: what the writer seals, what the reader verifies.

MCAP's CRCs guard the bytes only where a writer computed them, and a CRC field of 0 means "not
computed", so a damaged file can pass them. The project's writer therefore computes every CRC
(chunks, data section, summary) and seals the content itself: a BLAKE2b digest of each channel (its
name, unit, description, time base and samples), of the ``seatrig.test`` record and of each
attachment, kept in a ``seatrig.integrity`` metadata record that the data-section CRC covers.
The reader recomputes the digests from what it decoded, so a change anywhere that reaches the
numbers is found whichever record it hit. Files from other writers carry no seal and are read
with whatever CRCs they have; :class:`Integrity` says which checks applied.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

INTEGRITY_NAME = "seatrig.integrity"
ALGORITHM = "blake2b-256"  # BLAKE2b with a 32-byte digest (RFC 7693): 1.8x SHA-256's speed here


def _hash(data: bytes = b""):
    return hashlib.blake2b(data, digest_size=32)


def channel_digest(name: str, metadata: Mapping[str, str], t0: float, dt: float, samples: np.ndarray) -> str:
    """The digest of one channel: its samples (as little-endian float64), then its name, channel
    metadata, first sample time t0 [s] and sample interval dt [s]."""
    h = _hash()
    h.update(memoryview(np.ascontiguousarray(samples, dtype="<f8")))
    return _close(h, name, metadata, t0, dt)


def _close(h, name: str, metadata: Mapping[str, str], t0: float, dt: float) -> str:
    h.update(json.dumps([name, sorted(metadata.items()), repr(float(t0)), repr(float(dt))]).encode())
    return h.hexdigest()


def channel_digests(channels: Mapping[str, tuple[Mapping[str, str], float, float, np.ndarray]]) -> dict[str, str]:
    """:func:`channel_digest` of each ``name: (metadata, t0, dt, samples)``, on threads (hashlib
    lets go of the GIL while it hashes, so the channels hash side by side on the machine's cores)."""
    with ThreadPoolExecutor(max_workers=min(len(channels), os.cpu_count() or 1) or 1) as pool:
        futures = {name: pool.submit(channel_digest, name, *args) for name, args in channels.items()}
        return {name: future.result() for name, future in futures.items()}


def record_digest(record: Mapping[str, str]) -> str:
    """The digest of a metadata record (its items in key order)."""
    return _hash(json.dumps(sorted(record.items())).encode()).hexdigest()


def blob_digest(blob: bytes) -> str:
    """The digest of an attachment's bytes."""
    return _hash(blob).hexdigest()


def seal(test_record: Mapping[str, str], channels: Mapping[str, str],
         attachments: Mapping[str, bytes]) -> dict[str, str]:
    """The ``seatrig.integrity`` record: ``channels`` maps each channel's name to its
    :func:`channel_digest`; the test record and each attachment are digested here."""
    out = {"algorithm": ALGORITHM, "metadata:seatrig.test": record_digest(test_record)}
    out.update({f"channel:{name}": digest for name, digest in channels.items()})
    out.update({f"attachment:{name}": blob_digest(blob) for name, blob in attachments.items()})
    return out


def unsealed(stored: Mapping[str, str], test_record: Mapping[str, str], channels: Mapping[str, str],
             attachments: Mapping[str, bytes]) -> list[str]:
    """What does not match the seal ``stored``: each record whose digest differs, is missing from
    the seal or from the file (empty when everything matches)."""
    if stored.get("algorithm") != ALGORITHM:
        return [f"the {INTEGRITY_NAME} record names algorithm {stored.get('algorithm')!r}, not {ALGORITHM!r}"]
    found = seal(test_record, channels, attachments)
    problems = []
    for key in sorted(set(found) | set(stored)):
        what = key.replace(":", " ", 1)
        if key not in stored:
            problems.append(f"{what} is not in the seal")
        elif key not in found:
            problems.append(f"{what} is sealed but not in the file")
        elif found[key] != stored[key]:
            problems.append(f"{what} does not match its {ALGORITHM}")
    return problems


@dataclass
class Integrity:
    """Which checks a read applied, what a file lacked, and (when salvaged) what was given up."""

    applied: list[str] = field(default_factory=list)
    absent: list[str] = field(default_factory=list)
    salvaged: list[str] = field(default_factory=list)

    def summary(self) -> str:
        """One line for ``check``."""
        text = "verified: " + (", ".join(self.applied) or "nothing")
        if self.absent:
            text += "; not available: " + ", ".join(self.absent)
        if self.salvaged:
            text += "; SALVAGED: " + "; ".join(self.salvaged)
        return text
