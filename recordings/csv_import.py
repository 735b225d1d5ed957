"""CSV import of one file (``import-csv``) and what every CSV reader shares.

A column mapping names which CSV column holds which catalogue channel and in which unit
(``"Disp [mm]=z:mm"``, any unit of :data:`seat.units.UNITS`). The file is then described by a
one-file layout (:func:`one_file_layout`) and read by the campaign import's own code
(:mod:`recordings.lab_import`), so it takes the layout file's options: scale, offset, polarity,
frame (a change from ride height) and origin per channel; a time column or a stated rate; the
delimiter, decimal mark, header lines and a units row; the load on the seat or the rig's moving
mass. The time column must increase uniformly (within a tolerance); the result must carry every
channel its test kind requires.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from recordings import catalogue, layout, manifest
from recordings.format import RecordingError
from recordings.io import write
from recordings.layout import Layout
from seat import units


@dataclass(frozen=True)
class ColumnMap:
    """CSV column ``source`` holds catalogue channel ``channel`` in ``unit``."""

    source: str
    channel: str
    unit: str

    @classmethod
    def parse(cls, text: str) -> ColumnMap:
        """``SOURCE=CHANNEL`` or ``SOURCE=CHANNEL:UNIT`` (the unit defaults to the channel's SI unit)."""
        if "=" not in text:
            raise RecordingError(f"column mapping {text!r}: write SOURCE=CHANNEL[:UNIT]")
        source, target = text.rsplit("=", 1)
        channel, _, unit = target.partition(":")
        channel, unit = channel.strip(), unit.strip()
        if channel not in catalogue.CHANNELS:
            raise RecordingError(f"column mapping {text!r}: unknown channel {channel!r} "
                                 f"(known: {', '.join(catalogue.CHANNELS)})")
        si = catalogue.CHANNELS[channel].unit
        unit = unit or si
        try:
            units.lookup(unit, si)
        except units.UnitError as exc:
            raise RecordingError(f"column mapping {text!r}: {exc} ({channel})") from None
        return cls(source.strip(), channel, unit)


def sniff_delimiter(path: Path, encoding: str = "utf-8-sig", skip_rows: int = 0) -> str:
    """The field separator (``,``, ``;`` or tab) of a CSV's first 20 lines after ``skip_rows``."""
    try:
        with open(path, newline="", encoding=encoding) as fh:
            lines = [ln for ln in fh.read(65536).splitlines()[skip_rows:] if not ln.startswith("#")][:20]
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{path}: not {encoding} text ({exc.reason} at byte {exc.start}); "
                             "give its encoding (e.g. latin-1)") from None
    try:
        return csv.Sniffer().sniff("\n".join(lines), delimiters=",;\t").delimiter
    except csv.Error:
        return ","


def numeric_column(col: pd.Series, path: Path, name: str, decimal: str = ".") -> np.ndarray:
    """A column's values as floats; a column that pandas kept as text (one bad cell among decimal
    commas) is read value by value, so that the bad cell is the one named."""
    if not pd.api.types.is_numeric_dtype(col) and decimal != ".":
        col = col.astype(str).str.strip().str.replace(decimal, ".", regex=False)
    x = pd.to_numeric(col, errors="coerce").to_numpy(dtype=float)
    if x.size == 0 or np.all(np.isnan(x)):
        raise RecordingError(f"{path}: column {name!r} is empty")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise RecordingError(f"{path}: column {name!r} has {bad.size} empty, NaN or non-numeric values "
                             f"(first at data row {bad[0] + 1}: {col.iloc[bad[0]]!r})")
    return x


def uniform_rate(t: np.ndarray, path: Path, tolerance: float) -> float:
    """The sample rate [Hz] of the time stamps ``t`` [s], refusing ones that repeat, go back, or
    step unevenly by more than ``tolerance`` of the median step."""
    if t.size < 2:
        raise RecordingError(f"{path}: time column has fewer than 2 samples")
    steps = np.diff(t)
    if np.any(steps == 0):
        i = int(np.flatnonzero(steps == 0)[0])
        raise RecordingError(f"{path}: time {float(t[i]):g} s appears twice (data rows {i + 1} and {i + 2})")
    if np.any(steps < 0):
        i = int(np.flatnonzero(steps < 0)[0])
        raise RecordingError(f"{path}: time decreases from {float(t[i]):g} s to {float(t[i + 1]):g} s "
                             f"(data row {i + 2})")
    dt = float(np.median(steps))
    worst = int(np.argmax(np.abs(steps - dt)))
    if abs(steps[worst] - dt) > tolerance * dt:
        raise RecordingError(f"{path}: sampling not uniform: step {float(steps[worst]):g} s at data row "
                             f"{worst + 2} against a median of {dt:g} s "
                             f"(tolerance {tolerance:.0%})")
    return 1.0 / dt


def one_file_layout(path: Path | str, test_kind: str, columns: Iterable[ColumnMap], options: CsvOptions) -> Layout:
    """The layout (:mod:`recordings.layout`) that describes the one file ``path``: ``import-csv``
    reads through the same code as a campaign's import, so it takes the same options."""
    columns = list(columns)
    if not columns:
        raise RecordingError(f"{path}: no column mapping given (--column SOURCE=CHANNEL[:UNIT])")
    if test_kind == catalogue.SHAKER and not options.excitation:
        raise RecordingError(f"{path}: a shaker run needs its excitation (--excitation EM3, or a campaign's own)")
    mapped = [c.channel for c in columns]
    for flag, names in (("--invert", options.invert), ("--change", options.change),
                        ("--scale", options.scale), ("--offset", options.offset), ("--origin", options.origin)):
        unknown = sorted(set(names) - set(mapped))
        if unknown:
            raise RecordingError(f"{path}: {flag} names channel {unknown[0]!r}, which is not mapped")
    spec = {}
    for c in columns:
        if c.source in spec:
            raise RecordingError(f"{path}: column {c.source!r} mapped twice")
        entry: dict[str, Any] = {"channel": c.channel, "unit": c.unit}
        if c.channel in options.invert:
            entry["polarity"] = -1
        if c.channel in options.change:
            entry["frame"] = "change"
        for key, table in (("scale", options.scale), ("offset", options.offset), ("origin", options.origin)):
            if c.channel in table:
                entry[key] = table[c.channel]
        spec[c.source] = entry
    head: dict[str, Any] = {"name": "import-csv", "decimal": options.decimal, "p0_pa": options.p0,
                            "tolerance": options.tolerance, "skip_rows": options.skip_rows,
                            "units_row": options.units_row}
    if options.delimiter:
        head["delimiter"] = options.delimiter
    rule: dict[str, Any] = {"match": re.escape(Path(path).name), "kind": test_kind, "columns": "options",
                            "seat": options.seat, "load_kg": options.load, "load_is": options.load_is,
                            "run": options.run, "excitation": options.excitation, "figures": dict(options.figures)}
    if options.rate is not None:
        rule["rate_hz"] = options.rate
    else:
        rule["time"] = {"column": options.time, "unit": options.time_unit}
    return layout.parse({"layout": head, "columns": {"options": spec}, "files": [rule]}, "import-csv")


@dataclass(frozen=True)
class CsvOptions:
    """What ``import-csv`` is told about the file (the layout file's options, for one file)."""

    time: str = "t"
    time_unit: str = "s"
    rate: float | None = None  # Hz, when the file has no time column
    delimiter: str | None = None  # sniffed when None
    decimal: str = "."
    skip_rows: int = 0
    units_row: bool = False
    tolerance: float = 0.01
    p0: float = 1e5  # Pa, added to gauge pressures
    invert: tuple[str, ...] = ()  # channels whose polarity is reversed
    change: tuple[str, ...] = ()  # channels given as a change from ride height
    scale: dict[str, float] = field(default_factory=dict)
    offset: dict[str, float] = field(default_factory=dict)
    origin: dict[str, float] = field(default_factory=dict)  # SI value at a zero change
    seat: str = "unknown"
    load: float = 0.0  # kg
    load_is: str = "seat"  # or "moving": the rig's moving mass
    run: int = 1
    excitation: str = ""
    figures: dict[str, float] = field(default_factory=dict)


def import_file(path: Path | str, out: Path | str, test_kind: str, columns: Iterable[ColumnMap],
                options: CsvOptions = CsvOptions(), notes: str = "", *, overwrite: bool = False) -> Path:
    """Import the CSV ``path`` as a recording of ``test_kind`` written to ``out`` (MCAP), checked."""
    from recordings.lab_import import read_export

    path, out = Path(path), Path(out)
    if not path.is_file():
        raise RecordingError(f"{path}: no such CSV file")
    if out.is_dir():
        raise RecordingError(f"{out}: is a folder; --out names the recording (.mcap) to write")
    if out.suffix != ".mcap":
        raise RecordingError(f"{out}: a recording's name ends in .mcap")
    if out.exists() and not overwrite:
        raise RecordingError(f"{out}: exists already (pass --overwrite to replace it)")
    match = one_file_layout(path, test_kind, columns, options).match(path)
    meta, data, provenance = read_export(match)
    if notes:
        meta = replace(meta, notes=notes)
    if out.parent.is_dir():
        manifest.check(out.parent)  # a campaign folder as its manifest lists it, or none
    written = write(out, meta, data, attachments={"import.txt": provenance.encode()}, overwrite=overwrite,
                    descriptions={c: catalogue.CHANNELS[c].text for c in data.columns})
    manifest.add(out.parent, written)  # after the file: killed between, the folder is refused, not mixed
    return written
