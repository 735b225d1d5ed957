"""CSV import for real rigs: a data-acquisition export becomes a checked recording.

A column mapping names which CSV column holds which catalogue channel and in which unit
(``"Disp [mm]=z:mm"``, any unit of :data:`seat.units.UNITS`); units are converted once to SI, a
channel's polarity can be inverted, and gauge pressures (``barg``, ``kPag``) become absolute by
adding the stated atmospheric pressure. The time column must increase uniformly (within a
tolerance); the result must carry every channel its test kind requires.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from recordings import catalogue
from recordings.format import RecordingError, TestMeta
from recordings.io import write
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


@dataclass(frozen=True)
class CsvLayout:
    """How the CSV is written."""

    time_column: str = "t"
    time_unit: str = "s"
    delimiter: str | None = None  # sniffed when None
    decimal: str = "."
    uniform_tolerance: float = 0.01  # allowed deviation of any time step from the median, relative
    p0: float = 1e5  # Pa, added to gauge pressures
    invert: tuple[str, ...] = field(default_factory=tuple)  # channels whose polarity is reversed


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


def load_csv(path: Path | str, columns: Iterable[ColumnMap], layout: CsvLayout = CsvLayout()) -> tuple[
        pd.DataFrame, float]:
    """The mapped channels in SI, indexed by time from 0 [s], and the sample rate [Hz]."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such CSV file")
    try:
        units.lookup(layout.time_unit, "s")
    except units.UnitError as exc:
        raise RecordingError(f"{path}: time column: {exc}") from None
    columns = list(columns)
    if not columns:
        raise RecordingError(f"{path}: no column mapping given")
    try:
        raw = pd.read_csv(path, sep=layout.delimiter or sniff_delimiter(path), decimal=layout.decimal,
                          comment="#", skipinitialspace=True, encoding="utf-8-sig")
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path}: not a readable CSV ({' '.join(str(exc).split())[:120]})") from None
    raw.columns = [str(c).strip() for c in raw.columns]
    for name in [layout.time_column] + [c.source for c in columns]:
        if name not in raw.columns:
            raise RecordingError(f"{path}: no column {name!r} (columns: {', '.join(raw.columns)})")
    t = units.array_to_si(numeric_column(raw[layout.time_column], path, layout.time_column), layout.time_unit, "s", 0.0)
    fs = _sample_rate(t, path, layout)
    out = {}
    for c in columns:
        if c.channel in out:
            raise RecordingError(f"{path}: channel {c.channel!r} mapped twice")
        x = numeric_column(raw[c.source], path, c.source, layout.decimal)
        if c.channel in layout.invert:  # the reading's polarity, before a gauge pressure's p0 is added
            x = -x
        try:
            out[c.channel] = units.array_to_si(x, c.unit, catalogue.CHANNELS[c.channel].unit, layout.p0)
        except units.UnitError as exc:
            raise RecordingError(f"{path}: column {c.source!r}: {exc} (use the layout file of "
                                 "`python -m pipeline import` for a normal volume flow)") from None
    unknown = set(layout.invert) - set(out)
    if unknown:
        raise RecordingError(f"{path}: --invert names channel {sorted(unknown)[0]!r}, which is not mapped")
    data = pd.DataFrame(out, index=pd.Index(np.arange(t.size) / fs, name="t"))
    data.attrs["units"] = {ch: catalogue.CHANNELS[ch].unit for ch in data.columns}
    return data, fs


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


def _sample_rate(t: np.ndarray, path: Path, layout: CsvLayout) -> float:
    return uniform_rate(t, path, layout.uniform_tolerance)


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


def import_csv(path: Path | str, out: Path | str, test_kind: str, columns: Iterable[ColumnMap],
               meta: Mapping[str, object], layout: CsvLayout = CsvLayout(), *,
               overwrite: bool = False) -> Path:
    """Import ``path`` as a recording of ``test_kind`` written to ``out`` (MCAP), checked."""
    catalogue.kind(test_kind)
    data, fs = load_csv(path, columns, layout)
    catalogue.require(test_kind, data.attrs["units"], str(path))
    notes = str(meta.get("notes", "")) or f"imported from {Path(path).name}"
    test = TestMeta(test_kind=test_kind, seat=str(meta.get("seat", "unknown")),
                    load_mass=float(meta.get("load_mass", 0.0)), sample_rate=fs,
                    run=int(meta.get("run", 1)), excitation=str(meta.get("excitation", "")), notes=notes,
                    extra={"source_csv": Path(path).name, **dict(meta.get("figures", {}) or {})})
    return write(out, test, data, attachments={"import.txt": _provenance(path, columns, layout).encode()},
                 overwrite=overwrite)


def _provenance(path: Path | str, columns: Iterable[ColumnMap], layout: CsvLayout) -> str:
    lines = [f"source = {Path(path).name}", f"time = {layout.time_column} [{layout.time_unit}]"]
    lines += [f"{c.channel} <- {c.source} [{c.unit}]" + (" inverted" if c.channel in layout.invert else "")
              for c in columns]
    if any(units.UNITS[units.normalise(c.unit)].gauge for c in columns):
        lines.append(f"gauge pressures made absolute with p0 = {layout.p0!r} Pa")
    return "\n".join(lines) + "\n"
