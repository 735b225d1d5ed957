"""Check a recording: what it is, and every problem found in it."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from recordings import catalogue, excitation
from recordings.format import RecordingError
from recordings.io import Recording, write


@dataclass(frozen=True)
class Report:
    """What ``seat-rig inspect`` prints for one file."""

    path: str
    recording: Recording
    problems: tuple[str, ...]
    excitation: excitation.Conformance | None = None

    def lines(self) -> list[str]:
        m = self.recording.meta
        what = [f"seat {m.seat}", f"load {m.load_mass:g} kg"]
        if m.excitation:
            what.append(f"excitation {m.excitation}")
        what.append(f"run {m.run}")
        out = [self.path,
               f"  test {m.test_kind} ({', '.join(what)}), {self.recording.duration:.1f} s at "
               f"{m.sample_rate:g} Hz, format {m.format_version}",
               "  channels: " + ", ".join(f"{c} [{u}]" for c, u in self.recording.units.items())]
        out.append(f"  integrity: {self.recording.integrity.summary()}")
        if self.recording.attachments:
            out.append("  attachments: " + ", ".join(self.recording.attachments))
        if m.notes:
            out.append(f"  notes: {m.notes}")
        if self.excitation is not None:
            c = self.excitation
            out.append(f"  excitation {m.excitation}: r.m.s. {c.rms:.3f} m/s² ({c.rms_error:+.2%} of target), "
                       f"PSD within {c.worst_psd_deviation:.1%} of the target's peak "
                       f"(worst at {c.worst_at_hz:.2f} Hz), "
                       f"platform stroke {c.stroke * 1e3:.1f} mm peak to peak")
        if self.problems:
            out += [f"  problem: {p}" for p in self.problems]
        else:
            out.append("  problems: none")
        return out


def salvage(rec: Recording, source: str | Path, folder: Path) -> Path:
    """Write what was whole of the damaged recording ``rec`` (read from ``source``) to ``folder``
    under its own name, sealed anew, with a ``salvage.txt`` attachment saying what was given up.
    Never replaces a file."""
    source = Path(source)
    target = Path(folder) / source.name
    if target.resolve() == source.resolve():
        raise RecordingError(f"{source}: salvage into another folder than the damaged file's")
    if target.exists():
        raise RecordingError(f"{target}: exists already; salvage writes only new files")
    note = (f"salvaged from {source} ({len(rec.data)} samples, {rec.duration:.6g} s kept): "
            + "; ".join(rec.integrity.salvaged))
    blobs = {**rec.attachments, "salvage.txt": note.encode()}
    meta = replace(rec.meta, notes=(rec.meta.notes + " | " if rec.meta.notes else "") + "salvaged (salvage.txt)")
    try:
        return write(target, meta, rec.data, attachments=blobs)
    except OSError as exc:
        raise RecordingError(f"{target}: cannot be written ({exc.strerror})") from None


def _ranges(rec: Recording) -> dict[str, tuple[float, float]]:
    """Converter ranges from a ``calibration.toml`` attachment, where the rig supplies one."""
    blob = rec.attachments.get("calibration.toml")
    if not blob:
        return {}
    try:
        table = tomllib.loads(blob.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError):
        return {}
    out = {}
    for k, v in table.items():
        r = v.get("range") if isinstance(v, dict) else None
        if isinstance(r, list) and len(r) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                       for x in r):
            out[k] = (float(r[0]), float(r[1]))  # a malformed range is no range: the clipping check is skipped
    return out


def _excitation(rec: Recording, classes: dict[str, excitation.InputClass] | None = None
                ) -> tuple[excitation.Conformance | None, list[str]]:
    """The shaker input's conformance to its class (ISO 7096's and WNP, or ``classes``, a
    campaign's), and what is wrong with it."""
    m = rec.meta
    classes = excitation.CLASSES if classes is None else classes
    if m.test_kind != catalogue.SHAKER or "a_platform" not in rec.data:
        return None, []
    if m.excitation not in classes:
        return None, [f"excitation {m.excitation!r} is not a known class ({', '.join(classes)}); "
                      "its input was not checked (a campaign's own excitation: check --campaign FILE)"]
    try:
        c = excitation.conformance(rec.data["a_platform"].to_numpy(), m.sample_rate, classes[m.excitation])
    except ValueError as exc:
        return None, [f"excitation {m.excitation}: {exc}"]
    return c, [f"excitation {m.excitation}: {p}" for p in c.problems]


def _channel_problems(rec: Recording) -> list[str]:
    found = catalogue.channel_problems(rec.meta.test_kind, rec.units)
    ranges = _ranges(rec)
    for name in rec.data.columns:
        x = rec.data[name].to_numpy()
        bad = np.count_nonzero(~np.isfinite(x))
        if bad:
            found.append(f"channel {name!r}: {bad} samples not finite")
            continue
        found += catalogue.physical_problems(name, x)
        if x.size > 1 and np.ptp(x) == 0:
            found.append(f"channel {name!r} is constant ({x[0]!r}): sensor disconnected?")
        if name in ranges:
            lo, hi = ranges[name]
            clipped = np.count_nonzero((x <= lo) | (x >= hi))
            if clipped:
                found.append(f"channel {name!r}: {clipped} samples at the converter's limits "
                             f"[{lo:g}, {hi:g}] (clipped)")
    return found


def problems(rec: Recording, classes: dict[str, excitation.InputClass] | None = None) -> list[str]:
    """Every problem found in a readable recording."""
    return _channel_problems(rec) + _excitation(rec, classes)[1]


def check(rec: Recording, path: str, classes: dict[str, excitation.InputClass] | None = None) -> Report:
    """The report for one recording read from ``path`` (``classes``: a campaign's excitations)."""
    conformance, excitation_problems = _excitation(rec, classes)
    return Report(path, rec, tuple(_channel_problems(rec) + excitation_problems), conformance)
