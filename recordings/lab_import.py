"""A laboratory's whole campaign in one command: every export of a folder, read through its
layout (:mod:`recordings.layout`), checked and written as recordings, all or nothing.

``python -m pipeline import LAYOUT.toml EXPORTS_DIR --out DIR`` prints one line per file. Every
file is read and checked before any is written: a failure leaves ``DIR`` as it was. A file no
rule matches is listed as skipped; an existing recording is not replaced unless ``overwrite``.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

import seat
from recordings import catalogue, manifest
from recordings.csv_import import numeric_column, sniff_delimiter, uniform_rate
from recordings.format import RecordingError, TestMeta
from recordings.io import write
from recordings.layout import LOAD_ON_SEAT, MOVING_MASS, SUSPENSION_MASS, Column, Layout, Match, Reading, to_channels
from seat import units
from seat.progress import phase

SUFFIXES = (".csv", ".txt", ".dat", ".mat")
LOAD_TOLERANCE = 0.03  # the stated load against the one a friction recording implies (issue 12: 3 %)
LOAD_CHECK_KIND = "friction"  # the test whose load cell carries the load at ride height (±2 mm about it)


@dataclass(frozen=True)
class Imported:
    """One export and what became of it."""

    source: Path
    target: Path | None  # None: skipped
    line: str


def _read_csv(path: Path, columns: tuple[Column, ...], reading: Reading) -> tuple[dict[str, np.ndarray], float]:
    skip = list(range(reading.skip_rows)) + ([reading.skip_rows + 1] if reading.units_row else [])
    sep = reading.delimiter or sniff_delimiter(path, reading.encoding, reading.skip_rows)
    try:
        raw = pd.read_csv(path, sep=sep, decimal=reading.decimal, skiprows=skip, comment="#", skipinitialspace=True,
                          encoding=reading.encoding)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError, ValueError) as exc:
        raise RecordingError(f"{path}: not a readable CSV ({' '.join(str(exc).split())[:120]})") from None
    raw.columns = [str(c).strip() for c in raw.columns]
    wanted = [c.source for c in columns] + ([reading.timing.column] if reading.timing.column else [])
    for name in wanted:
        if name not in raw.columns:
            raise RecordingError(f"{path}: no column {name!r} (columns: {', '.join(raw.columns)})")
    values = {c.source: numeric_column(raw[c.source], path, c.source, reading.decimal) for c in columns}
    return values, _rate(path, reading, lambda: numeric_column(raw[reading.timing.column], path,
                                                               reading.timing.column, reading.decimal))


def _read_mat(path: Path, columns: tuple[Column, ...], reading: Reading) -> tuple[dict[str, np.ndarray], float]:
    from scipy.io import loadmat

    try:
        mat = loadmat(path, squeeze_me=True)
    except (ValueError, NotImplementedError, OSError) as exc:
        hint = " (a v7.3 file: save it with -v7 or export CSV)" if "HDF" in str(exc) or "7.3" in str(exc) else ""
        raise RecordingError(f"{path}: not a readable MATLAB file ({' '.join(str(exc).split())[:100]}){hint}") from None
    names = sorted(k for k in mat if not k.startswith("__"))

    def variable(name: str) -> np.ndarray:
        if name not in mat:
            raise RecordingError(f"{path}: no variable {name!r} (variables: {', '.join(names)})")
        try:
            x = np.asarray(mat[name], dtype=float).ravel()
        except (TypeError, ValueError):
            raise RecordingError(f"{path}: variable {name!r} is not numeric") from None
        bad = np.flatnonzero(~np.isfinite(x))
        if x.size == 0 or bad.size:
            raise RecordingError(f"{path}: variable {name!r} is empty or has {bad.size} values not finite")
        return x

    values = {c.source: variable(c.source) for c in columns}
    return values, _rate(path, reading, lambda: variable(reading.timing.column))


def _rate(path: Path, reading: Reading, time_readings) -> float:
    if reading.timing.rate is not None:
        return reading.timing.rate
    t = units.array_to_si(time_readings(), reading.timing.unit, "s", 0.0)
    return uniform_rate(t, path, reading.tolerance)


def read_export(m: Match) -> tuple[TestMeta, pd.DataFrame, str]:
    """The recording a matched export becomes: metadata, channels in SI, and its provenance."""
    rule, path = m.rule, m.path
    reader = _read_mat if path.suffix.lower() == ".mat" else _read_csv
    values, fs = reader(path, rule.columns, rule.reading)
    lengths = {c.source: values[c.source].size for c in rule.columns}
    if len(set(lengths.values())) > 1:
        sizes = ", ".join(f"{k} {v}" for k, v in lengths.items())
        raise RecordingError(f"{path}: columns of different lengths ({sizes})")
    channels = to_channels(values, rule.columns, rule.reading.p0, str(path))
    n = next(iter(lengths.values()))
    data = pd.DataFrame(channels, index=pd.Index(np.arange(n) / fs, name="t"))
    data.attrs["units"] = {ch: catalogue.CHANNELS[ch].unit for ch in data.columns}
    catalogue.require(rule.kind, data.attrs["units"], str(path))
    for channel in data.columns:
        for problem in catalogue.physical_problems(channel, data[channel].to_numpy()):
            raise RecordingError(f"{path}: {problem}")
    _check_load(m, data)
    timing = rule.reading.timing
    lines = [f"source = {path.name}", f"layout = {m.rule.pattern.pattern}",
             f"time = {timing.column} [{timing.unit}]" if timing.column else f"rate = {fs!r} Hz (stated)",
             f"load = {m.load_stated}", *(c.describe() for c in rule.columns)]
    if any(units.UNITS[units.normalise(c.unit)].gauge for c in rule.columns):
        lines.append(f"gauge pressures made absolute with p0 = {rule.reading.p0!r} Pa")
    meta = TestMeta(test_kind=rule.kind, seat=m.seat, load_mass=m.load_mass, sample_rate=fs, run=m.run,
                    excitation=m.excitation, notes=f"imported from {path.name}",
                    extra={"source_file": path.name, "load_stated": m.load_stated,
                           **{k: repr(v) for k, v in m.figures.items()},
                           **{catalogue.frame_key(c.channel): catalogue.CHANGE for c in rule.columns
                              if c.frame == "change"}})
    return meta, data, "\n".join(lines) + "\n"


def _check_load(m: Match, data: pd.DataFrame) -> None:
    """A friction test's load cell carries the load and the suspension's m_s at ride height: the
    stated load must agree with the median force within LOAD_TOLERANCE."""
    if m.rule.kind != LOAD_CHECK_KIND or "F" not in data or not m.load_mass > 0:
        return
    g = seat.conventional().g  # the model's g (Appendix A), with which the air spring carries the load
    implied = float(np.median(data["F"].to_numpy())) / g
    stated = m.load_mass + SUSPENSION_MASS
    if abs(implied - stated) > LOAD_TOLERANCE * stated:
        moving = m.rule.fields.get("load_is", LOAD_ON_SEAT) == MOVING_MASS
        hint = ("load_is = \"seat\" if it is the mass placed on the seat" if moving else
                "load_is = \"moving\" if it is the rig's moving mass")
        raise RecordingError(
            f"{m.path}: the stated load, {m.load_stated}, and m_s = {SUSPENSION_MASS:g} kg make {stated:.1f} kg, but "
            f"the load cell's median force, {implied * g:.1f} N, carries {implied:.1f} kg "
            f"({implied / stated - 1:+.1%}, limit ±{LOAD_TOLERANCE:.0%}); write {hint}")


def import_campaign(layout: Layout, exports: Path | str, out: Path | str, *,
                    overwrite: bool = False) -> list[Imported]:
    """Import every export of the folder ``exports`` into ``out``, all or nothing."""
    exports, out = Path(exports), Path(out)
    if not exports.is_dir():
        raise RecordingError(f"{exports}: not a folder of exports")
    files = sorted(p for p in exports.iterdir() if p.is_file() and p.suffix.lower() in SUFFIXES)
    if not files:
        raise RecordingError(f"{exports}: no exports ({', '.join(SUFFIXES)}) in the folder")
    planned: list[tuple[Match | None, Path]] = []
    for path in files:
        m = layout.match(path)
        planned.append((m, out / f"{path.stem}.mcap"))
    targets = [t for m, t in planned if m is not None]
    if not targets:
        raise RecordingError(f"{exports}: no file matches a [[files]] rule of {layout.origin}")
    twice = sorted({t.name for t in targets if targets.count(t) > 1})
    if twice:
        raise RecordingError(f"{exports}: two exports would both become {twice[0]} (same name, other suffix)")
    if not overwrite:
        existing = [t for t in targets if t.exists()]
        if existing:
            raise RecordingError(f"{existing[0]}: exists already (pass --overwrite to replace it)")
    if out.is_dir():
        manifest.check(out)  # a campaign folder as its manifest lists it, or none
    done: list[Imported] = []
    with tempfile.TemporaryDirectory(prefix=".import-", dir=out.parent if out.parent.exists() else None) as tmp:
        staged = Path(tmp)
        with phase("exports", total=len(files)) as step:
            for (m, target), path in zip(planned, files, strict=True):
                step.advance()
                if m is None:
                    done.append(Imported(path, None, f"{path.name}: skipped (no [[files]] rule matches its name)"))
                    continue
                meta, data, provenance = read_export(m)
                write(staged / target.name, meta, data, attachments={"import.txt": provenance.encode()},
                      descriptions={c: catalogue.CHANNELS[c].text for c in data.columns})
                done.append(Imported(path, target, f"{path.name} -> {target.name}: {meta.test_kind}, {meta.seat}, "
                                                   f"{m.load_stated}, run {meta.run}"
                                                   + (f", {meta.excitation}" if meta.excitation else "")
                                                   + f", {len(data)} samples at {meta.sample_rate:g} Hz"))
        out.mkdir(parents=True, exist_ok=True)
        # the manifest first, listing the folder as it will be: an import killed while moving
        # leaves a folder that the consumers refuse, never one that looks whole
        hashes = {p.name: manifest.sha256(p) for p in out.glob("*.mcap")}
        hashes |= {item.target.name: manifest.sha256(staged / item.target.name) for item in done if item.target}
        manifest.write(out, hashes, imported_with=layout.name, exports=str(exports))
        for item in done:
            if item.target is not None:
                shutil.move(staged / item.target.name, item.target)
    return done
