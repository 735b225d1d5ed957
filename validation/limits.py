"""The laboratory's acceptance limits for the test sheet, from a TOML file the user writes.

ISO 7096 states the input classes but the limits a seat must meet are the laboratory's or its
customer's to set (standards.md §3: "keep it as configuration without an invented default"), so
none is assumed: a limit left out is reported as not set. The file::

    source = "our acceptance procedure QA-17, rev. 3"   # where the limits come from (printed)
    coherence_min = 0.8     # γ² below which transmissibility is greyed in the figures (default 0.8)

    [seat]                  # SEAT limit per input class: met when the measured mean SEAT ≤ it
    EM3 = 1.0
    EM6 = 0.7

    [damping]
    peak = 2.0              # the damping test's |H1| at resonance must not exceed it

``make validate LIMITS=file.toml`` (``--limits`` on the command line) reads it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from recordings.format import RecordingError, read_toml

COHERENCE_MIN = 0.8  # γ² below which a transmissibility value is greyed (issue 15; configurable)


class LimitsError(ValueError):
    """A limits file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Limits:
    """Acceptance limits of the test sheet (none unless the user set them)."""

    seat: dict[str, float] = field(default_factory=dict)  # input class -> SEAT limit [-]
    damping_peak: float | None = None  # |H1| at the damping test's resonance [-]
    coherence_min: float = COHERENCE_MIN  # γ² [-]
    source: str = ""  # where the user's limits come from
    path: str = ""  # the file they were read from

    def seat_limit(self, excitation: str) -> float | None:
        return self.seat.get(excitation)


def _positive(origin: str, key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
        raise LimitsError(f"{origin}: {key} must be a positive number, got {value!r}")
    return float(value)


def load(path: Path | str) -> Limits:
    """The limits of the TOML file ``path`` (errors name the file and the key)."""
    path = Path(path)
    try:
        table = read_toml(path, "limits")
    except RecordingError as exc:
        raise LimitsError(str(exc)) from None
    unknown = set(table) - {"source", "coherence_min", "seat", "damping"}
    if unknown:
        raise LimitsError(f"{path}: unknown key {sorted(unknown)[0]!r} (source, coherence_min, [seat], [damping])")
    source = table.get("source", "")
    if not isinstance(source, str):
        raise LimitsError(f"{path}: source must be a text, got {source!r}")
    seat = table.get("seat", {})
    if not isinstance(seat, dict):
        raise LimitsError(f"{path}: [seat] must be a table of input class = SEAT limit")
    seat_limits = {str(k): _positive(str(path), f"[seat] {k}", v) for k, v in seat.items()}
    damping = table.get("damping", {})
    if not isinstance(damping, dict) or set(damping) - {"peak"}:
        raise LimitsError(f"{path}: [damping] takes one key, peak (the |H1| at resonance)")
    peak = _positive(str(path), "[damping] peak", damping["peak"]) if "peak" in damping else None
    coherence = table.get("coherence_min", COHERENCE_MIN)
    if isinstance(coherence, bool) or not isinstance(coherence, int | float) or not 0 < coherence < 1:
        raise LimitsError(f"{path}: coherence_min must be a number between 0 and 1, got {coherence!r}")
    return Limits(seat_limits, peak, float(coherence), source, str(path))
