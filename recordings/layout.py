"""A laboratory's export layout: how its files map to the project's tests and channels.

One TOML file (docs/recordings.md, "Importing a laboratory's campaign") says, for every file of a
campaign, which test kind, seat, load, run and excitation it is (``[[files]]``: a regular
expression on the file name whose named groups may fill those in), and for each column the
channel, unit, scale, offset, polarity and frame (``[columns.<set>]``); how time is given (a time
column or a sample rate); the delimiter and decimal mark; the protocol figures. CSV/TXT and
MATLAB .mat (v5, scipy.io) exports go through the same layout.

Each column's reading r becomes, in SI: x = to_SI(polarity · (scale · r + offset)) + origin, the
origin being 0 for an absolute reading, the channel's nominal value at ride height
(:data:`NOMINAL_ORIGIN`, or the column's ``origin``) for a change from ride height, and the nominal
lower stop (:data:`NOMINAL_LOWER_STOP`, or ``origin``) for z given as a height above the lower stop.
"""

from __future__ import annotations

import codecs
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import seat
from recordings import catalogue
from recordings.format import RecordingError, read_toml
from seat import units

LOAD_ON_SEAT, MOVING_MASS = "seat", "moving"  # what a stated load is: on the seat, or the rig's moving mass
# a reading from its own zero, a change from ride height, or (z only) a height above the lower stop
FRAMES = ("absolute", "change", "above_lower_stop")
ABOVE_STOP_CHANNELS = ("z",)
# a change from ride height passes ride height: a column declared so whose every sample lies further
# than this from zero [m] is a height from another zero (a choice written before any result)
CHANGE_NEAR_ZERO = 1e-3
LENGTHS = ("z", "h_as", "s_d", "x_platform")  # the displacement channels, in m


def _appendix_a_origins() -> dict[str, float]:
    p = seat.conventional()
    return {"z": p.ride_height, "h_as": p.h0 + p.ride_height / p.delta_as, "s_d": 0.0, "x_platform": 0.0}


# the suspension's mass carried with the load (Appendix A): a rig's moving mass less it is the load on the seat
SUSPENSION_MASS = seat.conventional().m_s

# a displacement given as a change from ride height is placed at Appendix A's value there; the
# identification does not depend on this choice (d_d, d_u and h0 move with it, docs/identification.md)
NOMINAL_ORIGIN: dict[str, float] = _appendix_a_origins()
# a z given as a height above the lower stop is placed at Appendix A's d_d there (the buffers stage
# then finds the seat's own contact points in that frame)
NOMINAL_LOWER_STOP: float = seat.conventional().d_d


@dataclass(frozen=True)
class Column:
    """One column of a lab's file and how it becomes a channel."""

    source: str  # column name (CSV header) or variable name (.mat)
    channel: str
    unit: str
    scale: float = 1.0  # the reading times this, in the column's unit (a calibration factor)
    offset: float = 0.0  # added after scaling, in the column's unit
    polarity: int = 1  # -1: the transducer reads the other way round
    frame: str = "absolute"
    origin: float | None = None  # SI value at a zero reading when frame = "change" (default NOMINAL_ORIGIN)
    reference_density: float | None = None  # kg/m³, for a normal volume flow (Nl/min)

    def origin_si(self) -> float:
        if self.frame == "absolute":
            return 0.0
        if self.frame == "above_lower_stop":
            return NOMINAL_LOWER_STOP if self.origin is None else self.origin
        return NOMINAL_ORIGIN.get(self.channel, 0.0) if self.origin is None else self.origin

    def describe(self) -> str:
        text = f"{self.channel} <- {self.source} [{self.unit}]"
        if self.scale != 1.0 or self.offset != 0.0:
            text += f" x {self.scale!r} + {self.offset!r}"
        if self.polarity < 0:
            text += " inverted"
        if self.frame == "change":
            unit = catalogue.CHANNELS[self.channel].unit
            text += f", a change from ride height placed at {self.origin_si()!r} {unit}"
        if self.frame == "above_lower_stop":
            text += f", a height above the lower stop placed at {self.origin_si()!r} m"
        return text


@dataclass(frozen=True)
class Timing:
    """A time column (name and unit) or a stated sample rate [Hz]."""

    column: str | None = None
    unit: str = "s"
    rate: float | None = None


@dataclass(frozen=True)
class Reading:
    """How a file is read."""

    delimiter: str | None = None  # sniffed when None (CSV)
    decimal: str = "."
    encoding: str = "utf-8-sig"
    skip_rows: int = 0  # lines before the header row (a block of key-value lines)
    units_row: bool = False  # a row of units below the header, skipped
    p0: float = 1e5  # Pa, ambient pressure for gauge units
    tolerance: float = 0.01  # allowed deviation of a time step from the median, relative
    timing: Timing = field(default_factory=lambda: Timing(column="t"))


@dataclass(frozen=True)
class FileRule:
    """Files whose names match ``pattern`` and what they are."""

    pattern: re.Pattern[str]
    kind: str
    columns: tuple[Column, ...]
    reading: Reading
    fields: dict[str, Any]  # seat, load_kg, load_is, run, excitation (values may be templates)
    figures: dict[str, Any]


@dataclass(frozen=True)
class Match:
    """One file as the layout describes it."""

    path: Path
    rule: FileRule
    seat: str
    load_mass: float  # kg on the seat (converted from a moving mass where stated so)
    load_stated: str  # what the layout said, in its words
    run: int
    excitation: str
    figures: dict[str, float]


@dataclass(frozen=True)
class Layout:
    name: str
    rules: tuple[FileRule, ...]
    origin: str  # the layout file

    def match(self, path: Path) -> Match | None:
        """What ``path`` is, or None when no rule matches its name; two matching rules are an error."""
        found = [(r, m) for r in self.rules if (m := r.pattern.fullmatch(path.name))]
        if not found:
            return None
        if len(found) > 1:
            raise RecordingError(f"{path.name}: matches {len(found)} [[files]] rules of {self.origin}; "
                                 "make the patterns exclusive")
        rule, m = found[0]
        groups = {k: v for k, v in m.groupdict().items() if v is not None}
        where = f"{self.origin}: file {path.name}"

        def fill(value: Any, what: str) -> Any:
            if not isinstance(value, str):
                return value
            try:
                return value.format(**groups)
            except (IndexError, ValueError) as exc:
                raise RecordingError(f"{where}: {what} = {value!r} is not a template of named groups "
                                     f"({exc}); write e.g. \"{{run}}\"") from None
            except KeyError as exc:
                raise RecordingError(f"{where}: {what} = {value!r} names group {exc}, which the pattern "
                                     "does not have") from None

        def number(value: Any, what: str) -> float:
            value = fill(value, what)
            try:
                x = float(str(value).replace(",", ".")) if isinstance(value, str) else float(value)
            except (TypeError, ValueError):
                raise RecordingError(f"{where}: {what} = {value!r} is not a number") from None
            if not math.isfinite(x):
                raise RecordingError(f"{where}: {what} = {value!r} is not a finite number")
            return x

        f = rule.fields
        load = number(f.get("load_kg", 0.0), "load_kg")
        if load < 0:
            raise RecordingError(f"{where}: load_kg = {load:g} is negative")
        load_is = f.get("load_is", LOAD_ON_SEAT)
        m_s = SUSPENSION_MASS
        if load_is == MOVING_MASS:
            stated = f"{load:g} kg, the rig's moving mass (load + m_s = {m_s:g} kg, Appendix A)"
            if not load > m_s:
                raise RecordingError(f"{where}: load_kg {load:g} kg as the moving mass must exceed m_s = {m_s:g} kg")
            load -= m_s
        else:
            stated = f"{load:g} kg on the seat" if load > 0 else "no load"
        excitation = str(fill(f.get("excitation", ""), "excitation"))
        if rule.kind == catalogue.SHAKER and not excitation:
            raise RecordingError(f"{where}: a shaker run needs its excitation (excitation = \"EM3\", or a group of "
                                 "the pattern, e.g. \"{exc}\")")
        run = number(f.get("run", 1), "run")
        if run != int(run) or run < 1:
            raise RecordingError(f"{where}: run {run:g} is not a whole number >= 1")
        figures = {k: number(v, f"figures.{k}") for k, v in rule.figures.items()}
        return Match(path, rule, str(fill(f.get("seat", "unknown"), "seat")), load, stated, int(run), excitation,
                     figures)


# --- the TOML file ---------------------------------------------------------------------------------

_LAYOUT_KEYS = {"name", "delimiter", "decimal", "encoding", "skip_rows", "units_row", "p0_pa", "tolerance", "time",
                "rate_hz"}
_FILE_KEYS = {"match", "kind", "columns", "seat", "load_kg", "load_is", "run", "excitation", "figures"} | (
    _LAYOUT_KEYS - {"name"})
_COLUMN_KEYS = {"channel", "unit", "scale", "offset", "polarity", "frame", "origin", "reference_density"}


def _unknown(table: dict[str, Any], known: set[str], where: str) -> None:
    extra = sorted(set(table) - known)
    if extra:
        raise RecordingError(f"{where}: unknown key {extra[0]!r} (known: {', '.join(sorted(known))})")


def _reading(table: dict[str, Any], base: Reading, where: str) -> Reading:
    changes: dict[str, Any] = {}
    for key, attr, kind in (("delimiter", "delimiter", str), ("decimal", "decimal", str), ("encoding", "encoding", str),
                            ("skip_rows", "skip_rows", int), ("units_row", "units_row", bool),
                            ("p0_pa", "p0", float), ("tolerance", "tolerance", float)):
        if key in table:
            value = table[key]
            ok = isinstance(value, bool) if kind is bool else (
                isinstance(value, (int, float)) and not isinstance(value, bool) if kind is float else
                isinstance(value, kind) and not isinstance(value, bool))
            if not ok or (kind in (int, float) and not (math.isfinite(value) and value >= 0)):
                raise RecordingError(f"{where}: {key} = {value!r} is not a valid {kind.__name__}")
            if key in ("delimiter", "decimal") and len(value) != 1:
                raise RecordingError(f"{where}: {key} = {value!r} must be one character")
            changes[attr] = float(value) if kind is float else value
    if "encoding" in changes:
        try:
            codecs.lookup(changes["encoding"])
        except LookupError:
            raise RecordingError(f"{where}: encoding {changes['encoding']!r} is not a known text encoding "
                                 "(e.g. \"utf-8\", \"latin-1\")") from None
    if "time" in table and "rate_hz" in table:
        raise RecordingError(f"{where}: give either time (a column) or rate_hz, not both")
    if "time" in table:
        t = table["time"]
        if not isinstance(t, dict) or "column" not in t or set(t) - {"column", "unit"}:
            raise RecordingError(f"{where}: time = {{ column = \"...\", unit = \"s\" or \"ms\" }}")
        try:
            units.lookup(str(t.get("unit", "s")), "s")
        except units.UnitError as exc:
            raise RecordingError(f"{where}: time: {exc}") from None
        changes["timing"] = Timing(column=str(t["column"]), unit=str(t.get("unit", "s")))
    if "rate_hz" in table:
        rate = table["rate_hz"]
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not rate > 0:
            raise RecordingError(f"{where}: rate_hz = {rate!r} must be a positive number")
        changes["timing"] = Timing(rate=float(rate))
    return Reading(**{**base.__dict__, **changes})


def _column(source: str, spec: Any, where: str) -> Column:
    here = f"{where} column {source!r}"
    if not isinstance(spec, dict):
        raise RecordingError(f"{here}: write {{ channel = \"...\", unit = \"...\" }}")
    _unknown(spec, _COLUMN_KEYS, here)
    channel = spec.get("channel")
    if channel not in catalogue.CHANNELS:
        raise RecordingError(f"{here}: unknown channel {channel!r} (known: {', '.join(catalogue.CHANNELS)})")
    si = catalogue.CHANNELS[channel].unit
    unit = str(spec.get("unit", si))
    try:
        u = units.lookup(unit, si)
    except units.UnitError as exc:
        raise RecordingError(f"{here}: {exc} ({channel})") from None
    density = spec.get("reference_density")
    if u.normal_volume and not (isinstance(density, (int, float)) and density > 0):
        raise RecordingError(f"{here}: unit {unit!r} is a normal volume flow: give reference_density [kg/m³] "
                             "(1.293 at 0 °C and 1.01325 bar, DIN 1343; 1.185 ANR, ISO 6358)")
    frame = spec.get("frame", "absolute")
    if frame not in FRAMES:
        raise RecordingError(f"{here}: frame {frame!r} (known: {', '.join(FRAMES)}: a reading from its own zero, "
                             "a change from ride height, or a height above the lower stop)")
    if frame == "above_lower_stop" and channel not in ABOVE_STOP_CHANNELS:
        raise RecordingError(f"{here}: frame \"above_lower_stop\" is a height of the suspension (z), not of "
                             f"{channel}")
    polarity = spec.get("polarity", 1)
    if polarity not in (1, -1):
        raise RecordingError(f"{here}: polarity {polarity!r} must be 1 or -1")
    numbers = {}
    for key in ("scale", "offset", "origin"):
        if key in spec:
            value = spec[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise RecordingError(f"{here}: {key} = {value!r} is not a number")
            numbers[key] = float(value)
    if "origin" in numbers and frame == "absolute":
        raise RecordingError(f"{here}: origin is the value at a zero reading of a change from ride height or a "
                             "height above the lower stop (frame = \"change\" or \"above_lower_stop\")")
    return Column(source, channel, unit, numbers.get("scale", 1.0), numbers.get("offset", 0.0), int(polarity),
                  frame, numbers.get("origin"), None if density is None else float(density))


def parse(table: dict[str, Any], origin: str) -> Layout:
    """A layout from its TOML tables; every mistake is one line naming the entry."""
    _unknown(table, {"layout", "columns", "files"}, origin)
    head = table.get("layout", {})
    _unknown(head, _LAYOUT_KEYS, f"{origin} [layout]")
    base = _reading(head, Reading(), f"{origin} [layout]")
    sets: dict[str, tuple[Column, ...]] = {}
    for name, cols in table.get("columns", {}).items():
        if not isinstance(cols, dict) or not cols:
            raise RecordingError(f"{origin} [columns.{name}]: give one entry per column")
        made = tuple(_column(src, spec, f"{origin} [columns.{name}]") for src, spec in cols.items())
        channels = [c.channel for c in made]
        twice = sorted({c for c in channels if channels.count(c) > 1})
        if twice:
            raise RecordingError(f"{origin} [columns.{name}]: channel {twice[0]!r} mapped twice")
        sets[name] = made
    files = table.get("files", [])
    if not isinstance(files, list) or not files:
        raise RecordingError(f"{origin}: no [[files]] rules")
    rules = []
    for n, f in enumerate(files, 1):
        where = f"{origin} [[files]] #{n}"
        _unknown(f, _FILE_KEYS, where)
        try:
            pattern = re.compile(str(f["match"]))
        except KeyError:
            raise RecordingError(f"{where}: match (a regular expression on the file name) is missing") from None
        except re.error as exc:
            raise RecordingError(f"{where}: match {f['match']!r} is not a regular expression ({exc})") from None
        kind = f.get("kind")
        if kind not in catalogue.KINDS:
            raise RecordingError(f"{where}: unknown test kind {kind!r} (known: {', '.join(catalogue.KINDS)})")
        cols = f.get("columns")
        if cols not in sets:
            raise RecordingError(f"{where}: columns = {cols!r} names no [columns.<set>] (known: {', '.join(sets)})")
        if f.get("load_is", LOAD_ON_SEAT) not in (LOAD_ON_SEAT, MOVING_MASS):
            raise RecordingError(f"{where}: load_is {f['load_is']!r}: \"{LOAD_ON_SEAT}\" (the mass placed on the "
                                 f"seat) or \"{MOVING_MASS}\" (the rig's moving mass, load + m_s)")
        figures = f.get("figures", {})
        if not isinstance(figures, dict):
            raise RecordingError(f"{where}: figures = {{ name = number, ... }}")
        fields_ = {k: f[k] for k in ("seat", "load_kg", "load_is", "run", "excitation") if k in f}
        rules.append(FileRule(pattern, kind, sets[cols], _reading(f, base, where), fields_, figures))
    return Layout(str(head.get("name", Path(origin).stem)), tuple(rules), origin)


def load(path: Path | str) -> Layout:
    """The layout file at ``path``."""
    return parse(read_toml(path, "layout"), str(path))


# --- converting a file's readings --------------------------------------------------------------------


def to_channels(readings: dict[str, np.ndarray], columns: tuple[Column, ...], p0: float,
                origin: str) -> dict[str, np.ndarray]:
    """The columns' readings as channels in SI (see the module docstring)."""
    out = {}
    for c in columns:
        x = c.polarity * (c.scale * readings[c.source] + c.offset)
        try:
            x = units.array_to_si(x, c.unit, catalogue.CHANNELS[c.channel].unit, p0, c.reference_density)
        except units.UnitError as exc:
            raise RecordingError(f"{origin}: column {c.source!r}: {exc}") from None
        if (c.frame == "change" and c.channel in LENGTHS and x.size
                and float(np.min(np.abs(x))) > CHANGE_NEAR_ZERO):
            raise RecordingError(f"{origin}: column {c.source!r} is declared a change from ride height but never "
                                 f"comes within {CHANGE_NEAR_ZERO * 1e3:g} mm of zero (median "
                                 f"{float(np.median(x)) * 1e3:.1f} mm, nearest {float(np.min(np.abs(x))) * 1e3:.1f} "
                                 "mm): is it a height from its own zero (frame = \"absolute\") or above the lower "
                                 "stop (frame = \"above_lower_stop\")?")
        out[c.channel] = x + c.origin_si()
    return out
