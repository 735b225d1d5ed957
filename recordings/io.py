"""Read and write recordings (the format of :mod:`recordings.format`).

``read(path)`` returns a :class:`Recording`: its metadata, a DataFrame indexed by time [s] with
one column per channel (``data.attrs["units"]`` gives each unit), and the attachments.
``write(path, meta, data, units)`` is its inverse. Writing goes to a hidden temporary file that
is renamed when complete, and refuses to replace an existing recording unless asked.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from recordings import catalogue
from recordings.format import (
    BLOCK,
    METADATA_NAME,
    PROFILE,
    SCHEMA_NAME,
    TOPIC_PREFIX,
    RecordingError,
    TestMeta,
    message_class,
    schema_bytes,
)

_MEDIA_TYPES = {".toml": "application/toml", ".json": "application/json", ".csv": "text/csv",
                ".txt": "text/plain", ".md": "text/markdown"}


@dataclass(frozen=True)
class Recording:
    """One test run: metadata, samples (index t [s], a column per channel), attachments."""

    meta: TestMeta
    data: pd.DataFrame
    attachments: dict[str, bytes] = field(default_factory=dict)

    @property
    def units(self) -> dict[str, str]:
        """Unit of each channel."""
        return dict(self.data.attrs["units"])

    @property
    def duration(self) -> float:
        """Length of the run [s] (samples × sample interval)."""
        return len(self.data) / self.meta.sample_rate

    def __iter__(self):  # meta, data = recordings.read(path)
        return iter((self.meta, self.data))


def write(path: Path | str, meta: TestMeta, data: pd.DataFrame, units: Mapping[str, str] | None = None,
          *, attachments: Mapping[str, bytes] | None = None, overwrite: bool = False,
          descriptions: Mapping[str, str] | None = None) -> Path:
    """Write one test run to ``path`` as MCAP.

    ``data`` holds one column per channel, sampled uniformly at ``meta.sample_rate`` from time
    ``data.index[0]``; ``units`` (default ``data.attrs["units"]``) names each channel's unit.
    """
    path = Path(path)
    units = dict(data.attrs.get("units", {}) if units is None else units)
    _check_writable(path, meta, data, units, overwrite)
    tmp = path.with_name(f".{path.name}.partial")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with open(tmp, "wb") as stream:
            _write_stream(stream, meta, data, units, attachments or {}, descriptions or {})
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _check_writable(path: Path, meta: TestMeta, data: pd.DataFrame, units: Mapping[str, str],
                    overwrite: bool) -> None:
    if path.exists() and not overwrite:
        raise RecordingError(f"{path}: exists already (pass overwrite=True to replace it)")
    if len(data) == 0 or data.shape[1] == 0:
        raise RecordingError(f"{path}: nothing to write (no samples or no channels)")
    if not (math.isfinite(meta.sample_rate) and meta.sample_rate > 0):
        raise RecordingError(f"{path}: sample rate must be positive, got {meta.sample_rate!r}")
    for name in data.columns:
        if not isinstance(name, str) or not name or "/" in name:
            raise RecordingError(f"{path}: channel name {name!r} must be a non-empty string without '/'")
        if not units.get(name):
            raise RecordingError(f"{path}: channel {name!r} has no unit")


def _write_stream(stream, meta: TestMeta, data: pd.DataFrame, units: Mapping[str, str],
                  attachments: Mapping[str, bytes], descriptions: Mapping[str, str]) -> None:
    Block = message_class(schema_bytes())
    writer = Writer(stream, compression=CompressionType.ZSTD)
    writer.start(profile=PROFILE, library="seatrig")
    schema_id = writer.register_schema(name=SCHEMA_NAME, encoding="protobuf", data=schema_bytes())
    channels = {}
    for name in data.columns:
        md = {"unit": units[name]}
        if descriptions.get(name):
            md["description"] = descriptions[name]
        channels[name] = writer.register_channel(topic=TOPIC_PREFIX + name, message_encoding="protobuf",
                                                 schema_id=schema_id, metadata=md)
    dt = 1.0 / meta.sample_rate
    t_start = float(data.index[0]) if len(data.index) else 0.0
    values = {name: np.ascontiguousarray(data[name].to_numpy(dtype=float)) for name in data.columns}
    for start in range(0, len(data), BLOCK):
        t0 = t_start + start * dt
        log_time = max(0, round(t0 * 1e9))
        for seq, name in enumerate(data.columns):
            msg = Block(t0=t0, dt=dt, samples=values[name][start:start + BLOCK])
            writer.add_message(channels[name], log_time=log_time, data=msg.SerializeToString(),
                               publish_time=log_time, sequence=seq)
    writer.add_metadata(METADATA_NAME, meta.to_record())
    for name, blob in attachments.items():
        media = _MEDIA_TYPES.get(Path(name).suffix, "application/octet-stream")
        writer.add_attachment(create_time=0, log_time=0, name=name, media_type=media, data=bytes(blob))
    writer.finish()


def read(path: Path | str, *, strict: bool = True) -> Recording:
    """Read one recording; any damage or unknown version raises a one-line :class:`RecordingError`.

    With ``strict`` (the default) a recording that lacks a channel its test kind requires, or
    carries one in a wrong unit, is refused too (recordings.catalogue).
    """
    path = Path(path)
    if path.is_dir():
        raise RecordingError(f"{path}: is a folder, not a recording")
    if not path.is_file():
        raise RecordingError(f"{path}: no such recording")
    if path.stat().st_size == 0:
        raise RecordingError(f"{path}: empty file")
    try:
        rec = _read(path)
    except RecordingError:
        raise
    except Exception as exc:  # the mcap, zstd and protobuf readers raise many kinds on damaged files
        text = " ".join(str(exc).split()) or type(exc).__name__
        why = f"{type(exc).__name__}: {text[:160]}"
        raise RecordingError(f"{path}: not a readable recording ({why})") from None
    if strict:
        catalogue.require(rec.meta.test_kind, rec.units, str(path))
    return rec


def read_meta(path: Path | str) -> TestMeta:
    """Only the ``seatrig.test`` metadata of a recording (fast: the samples are not read)."""
    path = Path(path)
    if not path.is_file() or path.stat().st_size == 0:
        raise RecordingError(f"{path}: no such recording, or empty")
    try:
        with open(path, "rb") as stream:
            reader = make_reader(stream)
            if reader.get_header().profile != PROFILE:
                raise RecordingError(f"{path}: not a {PROFILE} recording")
            records = [m for m in reader.iter_metadata() if m.name == METADATA_NAME]
    except RecordingError:
        raise
    except Exception as exc:
        raise RecordingError(f"{path}: not a readable recording ({type(exc).__name__})") from None
    if not records:
        raise RecordingError(f"{path}: no {METADATA_NAME!r} metadata record")
    return TestMeta.from_record(dict(records[0].metadata), str(path))


def _read(path: Path) -> Recording:
    origin = str(path)
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        header = reader.get_header()
        if header.profile != PROFILE:
            raise RecordingError(f"{origin}: MCAP profile {header.profile!r}, not a {PROFILE} recording")
        records = [m for m in reader.iter_metadata() if m.name == METADATA_NAME]
        if not records:
            raise RecordingError(f"{origin}: no {METADATA_NAME!r} metadata record")
        meta = TestMeta.from_record(dict(records[0].metadata), origin)
        blocks: dict[str, list[tuple[float, np.ndarray]]] = {}
        units: dict[str, str] = {}
        dt_seen: set[float] = set()
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if schema is None or schema.name != SCHEMA_NAME or schema.encoding != "protobuf":
                continue  # other channels may coexist; only sample blocks are data
            name = channel.topic.removeprefix(TOPIC_PREFIX)
            units[name] = channel.metadata.get("unit", "")
            msg = message_class(bytes(schema.data)).FromString(message.data)
            dt_seen.add(msg.dt)
            blocks.setdefault(name, []).append((msg.t0, np.asarray(msg.samples, dtype=float)))
        attachments = {a.name: bytes(a.data) for a in reader.iter_attachments()}
    if not blocks:
        raise RecordingError(f"{origin}: no sample blocks")
    off = [dt for dt in dt_seen if abs(dt * meta.sample_rate - 1.0) > 1e-9]
    if off:
        raise RecordingError(f"{origin}: sample interval {off[0]!r} s in the blocks does not match "
                             f"the sample rate {meta.sample_rate!r} Hz of the metadata")
    data = _assemble(blocks, meta, origin)
    data.attrs["units"] = {name: units[name] for name in data.columns}
    return Recording(meta=meta, data=data, attachments=attachments)


def _assemble(blocks: dict[str, list[tuple[float, np.ndarray]]], meta: TestMeta, origin: str) -> pd.DataFrame:
    """Join each channel's blocks in time order; refuse gaps, overlaps and unequal lengths."""
    dt = 1.0 / meta.sample_rate
    columns: dict[str, np.ndarray] = {}
    t_first: float | None = None
    for name, parts in blocks.items():
        parts.sort(key=lambda part: part[0])
        expected = parts[0][0]
        for t0, samples in parts:
            if abs(t0 - expected) > 0.5 * dt:
                raise RecordingError(f"{origin}: channel {name!r} has a gap or overlap "
                                     f"at t = {expected:.6g} s")
            expected = t0 + samples.size * dt
        columns[name] = np.concatenate([samples for _, samples in parts])
        t_first = parts[0][0] if t_first is None else t_first
    lengths = {name: col.size for name, col in columns.items()}
    if len(set(lengths.values())) != 1:
        short = min(lengths, key=lengths.get)
        raise RecordingError(f"{origin}: channel {short!r} has {lengths[short]} samples, "
                             f"others {max(lengths.values())}")
    n = next(iter(lengths.values()))
    index = pd.Index(t_first + np.arange(n) * dt, name="t")
    return pd.DataFrame(columns, index=index)
