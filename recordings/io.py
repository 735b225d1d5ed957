"""Read and write recordings (the format of :mod:`recordings.format`).

``read(path)`` returns a :class:`Recording`: its metadata, a DataFrame indexed by time [s] with
one column per channel (``data.attrs["units"]`` gives each unit), and the attachments.
``write(path, meta, data, units)`` is its inverse. Writing goes to a hidden temporary file that
is renamed when complete, and refuses to replace an existing recording unless asked.
"""

from __future__ import annotations

import io
import math
import os
import zlib
from collections.abc import Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd
import zstandard
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Attachment, Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import MAGIC_SIZE, CRCValidationError
from mcap.writer import MCAP0_MAGIC, CompressionType, Writer

from recordings import catalogue, integrity
from recordings.format import (
    BLOCK,
    FORMAT_VERSION,
    LIBRARY,
    METADATA_NAME,
    PROFILE,
    SCHEMA_NAME,
    TOPIC_PREFIX,
    RecordingError,
    TestMeta,
    decode_block,
    message_class,
    schema_bytes,
)
from recordings.integrity import Integrity

_MEDIA_TYPES = {".toml": "application/toml", ".json": "application/json", ".csv": "text/csv",
                ".txt": "text/plain", ".md": "text/markdown"}


@dataclass(frozen=True)
class Recording:
    """One test run: metadata, samples (index t [s], a column per channel), attachments."""

    meta: TestMeta
    data: pd.DataFrame
    attachments: dict[str, bytes] = field(default_factory=dict)
    integrity: Integrity = field(default_factory=Integrity, compare=False)  # which checks the read applied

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
    writer = Writer(stream, compression=CompressionType.ZSTD, enable_crcs=True, enable_data_crcs=True)
    writer.start(profile=PROFILE, library=LIBRARY)
    schema_id = writer.register_schema(name=SCHEMA_NAME, encoding="protobuf", data=schema_bytes())
    channels, digests = {}, {}
    dt = 1.0 / meta.sample_rate
    t_start = float(data.index[0]) if len(data.index) else 0.0
    values = {name: np.ascontiguousarray(data[name].to_numpy(dtype=float)) for name in data.columns}
    for name in data.columns:
        md = {"unit": units[name]}
        if descriptions.get(name):
            md["description"] = descriptions[name]
        channels[name] = writer.register_channel(topic=TOPIC_PREFIX + name, message_encoding="protobuf",
                                                 schema_id=schema_id, metadata=md)
        digests[name] = integrity.channel_digest(name, md, t_start, dt, values[name])
    for start in range(0, len(data), BLOCK):
        t0 = t_start + start * dt
        log_time = max(0, round(t0 * 1e9))
        for seq, name in enumerate(data.columns):
            msg = Block(t0=t0, dt=dt, samples=values[name][start:start + BLOCK])
            writer.add_message(channels[name], log_time=log_time, data=msg.SerializeToString(),
                               publish_time=log_time, sequence=seq)
    record = replace(meta, format_version=FORMAT_VERSION).to_record()  # the format this writer writes
    blobs = {name: bytes(blob) for name, blob in attachments.items()}
    writer.add_metadata(METADATA_NAME, record)
    writer.add_metadata(integrity.INTEGRITY_NAME, integrity.seal(record, digests, blobs))
    for name, blob in blobs.items():
        media = _MEDIA_TYPES.get(Path(name).suffix, "application/octet-stream")
        writer.add_attachment(create_time=0, log_time=0, name=name, media_type=media, data=blob)
    writer.finish()


def read(path: Path | str, *, strict: bool = True, salvage: bool = False) -> Recording:
    """Read one recording; any damage or unknown version raises a one-line :class:`RecordingError`.

    With ``strict`` (the default) a recording that lacks a channel its test kind requires, or
    carries one in a wrong unit, is refused too (recordings.catalogue). A file this project wrote
    must verify end to end (every CRC computed and matching, its summary present, every digest of
    its seal matching); ``salvage`` reads one that does not as far as it is whole: the samples
    before the first damage, and ``Recording.integrity.salvaged`` says what was given up.
    """
    path = Path(path)
    if path.is_dir():
        raise RecordingError(f"{path}: is a folder, not a recording")
    if not path.is_file():
        raise RecordingError(f"{path}: no such recording")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise RecordingError(f"{path}: cannot be read ({exc.strerror})") from None
    if not raw:
        raise RecordingError(f"{path}: empty file")
    try:
        rec = _read(raw, str(path), salvage)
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
    """Only the ``seatrig.test`` metadata of a recording (fast: the samples are not read), checked
    against the file's seal when it has one."""
    path = Path(path)
    if not path.is_file() or path.stat().st_size == 0:
        raise RecordingError(f"{path}: no such recording, or empty")
    try:
        with open(path, "rb") as stream:
            reader = make_reader(stream)
            if reader.get_header().profile != PROFILE:
                raise RecordingError(f"{path}: not a {PROFILE} recording")
            records = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    except RecordingError:
        raise
    except Exception as exc:
        raise RecordingError(f"{path}: not a readable recording ({type(exc).__name__})") from None
    if METADATA_NAME not in records:
        raise RecordingError(f"{path}: no {METADATA_NAME!r} metadata record")
    sealed = records.get(integrity.INTEGRITY_NAME)
    if sealed is not None and sealed.get("metadata:seatrig.test") != integrity.record_digest(records[METADATA_NAME]):
        raise RecordingError(f"{path}: damaged: the {METADATA_NAME} record does not match its seal")
    return TestMeta.from_record(records[METADATA_NAME], str(path))


@dataclass
class _Parts:
    """What a linear pass over a file found."""

    header: Header | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    blocks: dict[str, list[tuple[float, float, np.ndarray]]] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    whole: int = 0  # records read whole (a chunk counts one)
    attachments_checked: int = 0  # attachments whose CRC was computed
    damaged_attachments: list[str] = field(default_factory=list)  # their CRC does not match: left out
    chunks: int = 0
    chunks_unchecked: int = 0
    data_end: DataEnd | None = None
    footer: Footer | None = None
    damage: str = ""  # what stopped the pass, when something did


MAGIC_LENGTH = MAGIC_SIZE


def frames(raw: bytes) -> list[tuple[int, int, int]]:
    """(opcode, start, end) of each record of an MCAP file in ``raw``, as far as its framing
    (opcode, then the body's length as uint64) holds."""
    out, pos = [], MAGIC_LENGTH
    while pos + 9 <= len(raw) - MAGIC_LENGTH:
        opcode, length = raw[pos], int.from_bytes(raw[pos + 1:pos + 9], "little")
        end = pos + 9 + length
        if end > len(raw):
            break
        out.append((opcode, pos, end))
        pos = end
    return out


def _where(found: list[tuple[int, int, int]], k: int) -> str:
    """Which record the damage is in: the ``k``-th (0-based) of the file's framing ``found``, by
    kind and byte offset."""
    if k >= len(found):
        return f"the file is cut short, or its framing damaged, after record {k}"
    opcode, start, _ = found[k]
    kind = Opcode(opcode).name.lower().replace("_", " ") if opcode in Opcode._value2member_map_ else f"opcode {opcode}"
    return f"record {k + 1} ({kind}, at byte {start}) is damaged"


def _scan(raw: bytes) -> _Parts:
    """Every record of the file in order, every CRC checked where computed; stops at the first
    damage and says what it was.

    A matching data-section CRC covers every chunk's bytes, so the first pass leaves the chunks'
    own CRCs alone and computes the data section's on a second thread beside it; only when that
    does not match, or was not computed, is the file walked again checking each chunk's CRC, which
    says which chunk is damaged.
    """
    found = frames(raw)
    with ThreadPoolExecutor(max_workers=1) as pool:
        crc = pool.submit(_data_section_crc, raw, found)
        parts = _walk(raw, found, check_crcs=False)
        stored, computed = crc.result()
    if stored and stored == computed:
        return parts
    parts = _walk(raw, found, check_crcs=True)
    if stored and not parts.damage:
        parts.damage = "the data section is damaged (its CRC does not match)"
    return parts


# the records read from the data section (mcap.records); indexes and statistics are not needed
_READ = {Opcode.HEADER: Header, Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.MESSAGE: Message,
         Opcode.CHUNK: Chunk, Opcode.METADATA: Metadata, Opcode.ATTACHMENT: Attachment,
         Opcode.DATA_END: DataEnd, Opcode.FOOTER: Footer}


def _walk(raw: bytes, found: list[tuple[int, int, int]], check_crcs: bool) -> _Parts:
    """One pass of :func:`_scan` over the file's records ``found`` (:func:`frames`), with or
    without checking the chunks' CRCs; ``parts.damage`` says where it stopped."""
    parts = _Parts()
    if raw[:MAGIC_LENGTH] != MCAP0_MAGIC:
        parts.damage = "not an MCAP file (its opening magic bytes are wrong)"
        return parts
    try:
        for opcode, start, end in found:
            if opcode == Opcode.DATA_END and parts.data_end is not None:
                raise RecordingError("a second DataEnd record")
            if opcode not in _READ or (parts.data_end is not None and opcode != Opcode.FOOTER):
                parts.whole += 1  # an index, statistics, or the summary's repeated schemas and channels
                continue
            body = raw[start + 9:end]
            stream = ReadDataStream(io.BytesIO(body))
            record = _READ[opcode].read(stream, len(body)) if opcode == Opcode.MESSAGE else _READ[opcode].read(stream)
            if opcode == Opcode.ATTACHMENT and not _attachment_crc_matches(body, parts):
                parts.damaged_attachments.append(record.name)  # left out; the read goes on
            elif opcode == Opcode.CHUNK:
                parts.chunks += 1
                parts.chunks_unchecked += record.uncompressed_crc == 0
                try:
                    _take_chunk(parts, record, check_crcs)
                except CRCValidationError:
                    parts.damage = f"chunk {parts.chunks} is damaged (its CRC does not match)"
                    return parts
                except Exception as exc:  # its compressed data or its records
                    parts.damage = f"chunk {parts.chunks} is damaged ({type(exc).__name__}: {_text(exc)})"
                    return parts
            elif opcode == Opcode.FOOTER:
                parts.footer = record
            else:
                _take(parts, record)
            parts.whole += 1
    except Exception as exc:  # a record whose fields run past its length, undecodable text
        parts.damage = f"{_where(found, parts.whole)} ({type(exc).__name__}: {_text(exc)})"
        return parts
    closing = found[-1][2] if found else MAGIC_LENGTH
    if parts.footer is None or closing != len(raw) - MAGIC_LENGTH:
        parts.damage = _where(found, len(found))
    elif raw[-MAGIC_LENGTH:] != MCAP0_MAGIC:
        parts.damage = "the closing magic bytes are wrong"
    return parts


def _data_section_crc(raw: bytes, found: list[tuple[int, int, int]]) -> tuple[int, int]:
    """The data-section CRC stored in the DataEnd record (of the framing ``found``) and the one
    computed over the bytes before it (the magic included); (0, 0) without one DataEnd record."""
    ends = [start for opcode, start, _ in found if opcode == Opcode.DATA_END]
    if len(ends) != 1 or ends[0] + 13 > len(raw):
        return 0, 0
    return int.from_bytes(raw[ends[0] + 9:ends[0] + 13], "little"), zlib.crc32(raw[:ends[0]])


def _text(exc: Exception) -> str:
    """An exception's message on one line, shortened."""
    return " ".join(str(exc).split())[:120] or type(exc).__name__


def _take_chunk(parts: _Parts, chunk: Chunk, check_crc: bool) -> None:
    """File the records of one chunk: decompressed, its CRC checked (``check_crc``, where
    computed), walked record by record; messages are sliced out directly (mcap's own record
    parser reads them field by field, 40 % of a read's time)."""
    if chunk.compression == "zstd":
        data = zstandard.decompress(chunk.data, chunk.uncompressed_size)
    elif chunk.compression == "":
        data = bytes(chunk.data)
    else:
        raise RecordingError(f"chunk compression {chunk.compression!r} is not read here (zstd or none)")
    if len(data) != chunk.uncompressed_size:
        raise RecordingError(f"{len(data)} bytes decompressed, the chunk says {chunk.uncompressed_size}")
    if check_crc and chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise CRCValidationError(expected=chunk.uncompressed_crc, actual=zlib.crc32(data), record=chunk)
    view, pos, end = memoryview(data), 0, len(data)
    while pos < end:
        if pos + 9 > end:
            raise RecordingError("a record's framing runs past its chunk's end")
        opcode, length = data[pos], int.from_bytes(data[pos + 1:pos + 9], "little")
        body, pos = pos + 9, pos + 9 + length
        if pos > end:
            raise RecordingError(f"a record of {length} bytes runs past its chunk's end")
        if opcode == Opcode.MESSAGE:
            if length < 22:  # channel id, sequence, log and publish times
                raise RecordingError(f"a message record of {length} bytes")
            _take_message(parts, int.from_bytes(data[body:body + 2], "little"), view[body + 22:pos])
        elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
            stream = ReadDataStream(io.BytesIO(data[body:pos]))
            _take(parts, (Schema if opcode == Opcode.SCHEMA else Channel).read(stream))


def _attachment_crc_matches(body: bytes, parts: _Parts) -> bool:
    """Whether an attachment record's CRC (its last 4 bytes, over the rest of its body) matches,
    or was not computed (mcap's reader skips it)."""
    stored = int.from_bytes(body[-4:], "little")
    parts.attachments_checked += bool(stored)
    return not stored or zlib.crc32(body[:-4]) == stored


def _take_message(parts: _Parts, channel_id: int, payload) -> None:
    """File one message: a sample block when its channel carries the project's schema."""
    channel = parts.channels.get(channel_id)
    if channel is None:
        raise RecordingError(f"a message names channel {channel_id}, which the file does not define")
    schema = parts.schemas.get(channel.schema_id)
    if schema is None or schema.name != SCHEMA_NAME or schema.encoding != "protobuf":
        return  # other channels may coexist; only sample blocks are data
    t0, dt, samples = decode_block(payload, bytes(schema.data))
    name = channel.topic.removeprefix(TOPIC_PREFIX)
    if not (math.isfinite(t0) and math.isfinite(dt)):
        raise RecordingError(f"a sample block of channel {name!r} has t0 = {t0!r} s, dt = {dt!r} s")
    parts.blocks.setdefault(name, []).append((t0, dt, samples))


def _take(parts: _Parts, record) -> None:
    """File one record of the data section."""
    if isinstance(record, Message):  # outside chunks, in a file of another writer
        _take_message(parts, record.channel_id, record.data)
    elif isinstance(record, Header):
        parts.header = record
    elif isinstance(record, Schema):
        parts.schemas[record.id] = record
    elif isinstance(record, Channel):
        parts.channels[record.id] = record
    elif isinstance(record, Metadata):
        if record.name in parts.metadata:
            raise RecordingError(f"two {record.name!r} metadata records")
        parts.metadata[record.name] = dict(record.metadata)
    elif isinstance(record, Attachment):
        if record.name in parts.attachments:
            raise RecordingError(f"two attachments named {record.name!r}")
        parts.attachments[record.name] = bytes(record.data)
    elif isinstance(record, DataEnd):
        parts.data_end = record


def _summary_crc_matches(raw: bytes, footer: Footer) -> bool:
    """Whether the footer's summary CRC matches the summary section and the footer's fields."""
    end = len(raw) - 8 - 4  # the magic, then the CRC field
    if not 0 < footer.summary_start <= end:
        return False
    return zlib.crc32(raw[footer.summary_start:end]) == footer.summary_crc


def _read(raw: bytes, origin: str, salvage: bool) -> Recording:
    parts = _scan(raw)
    if parts.header is None:
        raise RecordingError(f"{origin}: not a readable recording ({parts.damage or 'no MCAP header'})")
    if parts.header.profile != PROFILE:
        raise RecordingError(f"{origin}: MCAP profile {parts.header.profile!r}, not a {PROFILE} recording")
    if METADATA_NAME not in parts.metadata:
        raise RecordingError(f"{origin}: {parts.damage or f'no {METADATA_NAME!r} metadata record'}")
    meta = TestMeta.from_record(parts.metadata[METADATA_NAME], origin)
    # the project's own: sealed, or written by this library in a sealed format version (not 1.0)
    ours = integrity.INTEGRITY_NAME in parts.metadata or (
        parts.header.library == LIBRARY and meta.format_version not in ("1", "1.0"))
    report = Integrity()
    faults = _faults(raw, parts, ours, report)
    blocks = {name: [(t0, x) for t0, _, x in b] for name, b in parts.blocks.items()}
    if not blocks:
        raise RecordingError(f"{origin}: " + (faults[0] if faults else "no sample blocks"))
    dts = {dt for b in parts.blocks.values() for _, dt, _ in b}
    off = [dt for dt in dts if abs(dt * meta.sample_rate - 1.0) > 1e-9]
    if off:
        raise RecordingError(f"{origin}: sample interval {off[0]!r} s in the blocks does not match "
                             f"the sample rate {meta.sample_rate!r} Hz of the metadata")
    if faults and not salvage:
        raise RecordingError(f"{origin}: {faults[0]}" + ("" if not ours else "; pass --salvage to read what is whole"))
    if faults:
        report.salvaged += faults
        if ours:
            _salvage_against_seal(parts, origin, report)
        data = _assemble_whole(blocks, meta)
    else:
        data = _assemble(blocks, meta, origin)
    units = {ch.topic.removeprefix(TOPIC_PREFIX): ch.metadata.get("unit", "") for ch in parts.channels.values()}
    data.attrs["units"] = {name: units[name] for name in data.columns}
    if ours and not faults:
        _verify_seal(parts, data, meta, origin, report)
    return Recording(meta=meta, data=data, attachments=parts.attachments, integrity=report)


def _faults(raw: bytes, parts: _Parts, ours: bool, report: Integrity) -> list[str]:
    """What keeps the file from verifying: damage always; for the project's own files also a CRC
    not computed or a summary missing. Fills ``report`` with the checks that applied."""
    faults = [parts.damage] if parts.damage else []
    checked = parts.chunks - parts.chunks_unchecked
    if parts.chunks:
        (report.applied if checked else report.absent).append(f"chunk CRCs ({checked} of {parts.chunks} computed)")
    if parts.chunks_unchecked and ours:
        faults.append(f"{parts.chunks_unchecked} of {parts.chunks} chunks have no CRC (field 0: not computed)")
    faults += [f"attachment {name} is damaged (its CRC does not match)" for name in parts.damaged_attachments]
    found = len(parts.attachments) + len(parts.damaged_attachments)
    if found:
        checked = parts.attachments_checked
        (report.applied if checked else report.absent).append(f"attachment CRCs ({checked} of {found} computed)")
    if parts.data_end is None and not parts.damage:
        report.absent.append("data-section CRC (no DataEnd record)")
        if ours:
            faults.append("no DataEnd record: the data section's end and its CRC are missing")
    if parts.data_end is not None:
        if parts.data_end.data_section_crc:
            report.applied.append("data-section CRC")
        else:
            report.absent.append("data-section CRC")
            if ours:
                faults.append("the data section's CRC was not computed (field 0)")
    if parts.footer is not None:
        if not parts.footer.summary_start:
            report.absent.append("summary")
            if ours:
                faults.append("the footer says the file has no summary")
        elif not parts.footer.summary_crc:
            report.absent.append("summary CRC")
            if ours:
                faults.append("the summary's CRC was not computed (field 0)")
        elif _summary_crc_matches(raw, parts.footer):
            report.applied.append("summary CRC")
        else:
            faults.append("the summary or the footer is damaged (its CRC does not match)")
    elif not parts.damage:
        faults.append("no footer: the file is cut short")
    if not ours:
        report.absent.append(f"content digests (written by {parts.header.library!r}, not sealed)")
    return faults


def _verify_seal(parts: _Parts, data: pd.DataFrame, meta: TestMeta, origin: str,
                 report: Integrity) -> None:
    """Compare every digest of the file's seal with what was decoded; refuse on any difference."""
    stored = parts.metadata.get(integrity.INTEGRITY_NAME)
    if stored is None:
        raise RecordingError(f"{origin}: damaged: no {integrity.INTEGRITY_NAME!r} record (the seal)")
    dt = 1.0 / meta.sample_rate
    t0 = float(data.index[0])
    md = {ch.topic.removeprefix(TOPIC_PREFIX): dict(ch.metadata) for ch in parts.channels.values()}
    digests = integrity.channel_digests({name: (md[name], t0, dt, data[name].to_numpy()) for name in data.columns})
    problems = integrity.unsealed(stored, parts.metadata[METADATA_NAME], digests, parts.attachments)
    if problems:
        raise RecordingError(f"{origin}: damaged: {problems[0]}")
    report.applied.append(f"{integrity.ALGORITHM} of {len(digests)} channels, the test record and "
                          f"{len(parts.attachments)} attachments")


def _salvage_against_seal(parts: _Parts, origin: str, report: Integrity) -> None:
    """What salvage still verifies of a damaged project file: its test record against the seal
    (refused when it differs), each attachment (one that differs is left out and named); the
    channels' digests cover the whole of each channel and cannot vouch for a part of one."""
    stored = parts.metadata.get(integrity.INTEGRITY_NAME)
    if stored is None:
        report.salvaged.append("the seal is missing: neither the test record nor the attachments could be verified")
        return
    if stored.get("metadata:seatrig.test") != integrity.record_digest(parts.metadata[METADATA_NAME]):
        raise RecordingError(f"{origin}: damaged beyond salvage: the {METADATA_NAME} record does not match its seal")
    for name in list(parts.attachments):
        if stored.get(f"attachment:{name}") != integrity.blob_digest(parts.attachments[name]):
            del parts.attachments[name]
            report.salvaged.append(f"attachment {name} left out: it does not match its seal")
    report.salvaged.append("the test record verified against the seal; the samples only by the CRCs of the "
                           "chunks they came in")


def _assemble_whole(blocks: dict[str, list[tuple[float, np.ndarray]]], meta: TestMeta) -> pd.DataFrame:
    """Salvage: each channel's blocks up to its first gap, cut to the length all channels reach."""
    dt = 1.0 / meta.sample_rate
    whole = {}
    for name, part in blocks.items():
        part = sorted(part, key=lambda p: p[0])
        keep, expected = [], part[0][0]
        for t0, samples in part:
            if abs(t0 - expected) > 0.5 * dt:
                break
            keep.append((t0, samples))
            expected = t0 + samples.size * dt
        whole[name] = keep
    t_first = min(p[0][0] for p in whole.values())
    n = min(sum(s.size for _, s in p) for p in whole.values())
    columns = {name: np.concatenate([s for _, s in p])[:n] for name, p in whole.items()}
    if any(abs(p[0][0] - t_first) > 0.5 * dt for p in whole.values()):
        raise RecordingError("the channels' first blocks start at different times")
    return pd.DataFrame(columns, index=pd.Index(t_first + np.arange(n) * dt, name="t"))


def _assemble(blocks: dict[str, list[tuple[float, np.ndarray]]], meta: TestMeta, origin: str) -> pd.DataFrame:
    """Join each channel's blocks in time order; refuse gaps, overlaps and unequal lengths. The
    channels are joined straight into one array (a channel to a row), which the frame keeps."""
    dt = 1.0 / meta.sample_rate
    lengths: dict[str, int] = {}
    t_first: float | None = None
    for name, parts in blocks.items():
        parts.sort(key=lambda part: part[0])
        expected = parts[0][0]
        for t0, samples in parts:
            if abs(t0 - expected) > 0.5 * dt:
                raise RecordingError(f"{origin}: channel {name!r} has a gap or overlap "
                                     f"at t = {expected:.6g} s")
            expected = t0 + samples.size * dt
        lengths[name] = sum(samples.size for _, samples in parts)
        t_first = parts[0][0] if t_first is None else t_first
        if abs(parts[0][0] - t_first) > 0.5 * dt:
            raise RecordingError(f"{origin}: channel {name!r} starts at t = {parts[0][0]:.6g} s, the first at "
                                 f"{t_first:.6g} s")
    if len(set(lengths.values())) != 1:
        short = min(lengths, key=lengths.get)
        raise RecordingError(f"{origin}: channel {short!r} has {lengths[short]} samples, "
                             f"others {max(lengths.values())}")
    n = next(iter(lengths.values()))
    joined = np.empty((len(blocks), n))
    for row, parts in zip(joined, blocks.values(), strict=True):
        np.concatenate([samples for _, samples in parts], out=row)
    index = pd.Index(t_first + np.arange(n) * dt, name="t")
    return pd.DataFrame(joined.T, index=index, columns=list(blocks), copy=False)
