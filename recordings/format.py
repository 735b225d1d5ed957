"""The recording format: one test run per MCAP file (specified in docs/recordings.md).

- Each signal is an MCAP channel on topic ``/rig/<name>``, message encoding ``protobuf``, with
  channel metadata ``unit`` (and optionally ``description``).
- Its samples travel in ``seatrig.SampleBlock`` messages: ``t0`` [s], ``dt`` [s] and a packed
  ``repeated double samples``; ``BLOCK`` samples a message. The schema is stored in the file as
  a serialized ``FileDescriptorSet``, so any MCAP + protobuf reader can decode it.
- One metadata record ``seatrig.test`` describes the run (:class:`TestMeta`).
- Rig configuration and sensor calibration travel as attachments.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from functools import cache

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

FORMAT_VERSION = "1.1"  # 1.1: every CRC computed, and the content sealed (recordings.integrity)
SUPPORTED_MAJOR = "1"
PROFILE = "seatrig"
LIBRARY = "seatrig"  # the header's library: files this project wrote
SCHEMA_NAME = "seatrig.SampleBlock"
METADATA_NAME = "seatrig.test"
TOPIC_PREFIX = "/rig/"
BLOCK = 1000  # samples per message

_RESERVED = ("format_version", "test_kind", "seat", "load_mass_kg", "excitation", "sample_rate_hz",
             "run", "notes")


class RecordingError(ValueError):
    """A recording that cannot be read or written; the message names the file."""


def read_toml(path, what: str) -> dict:
    """The TOML file ``path`` (a ``what``: "campaign", "layout"), or a one-line error naming it."""
    import tomllib

    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise RecordingError(f"{path}: no such {what} file") from None
    except OSError as exc:
        raise RecordingError(f"{path}: cannot read the {what} file ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path}: not valid TOML ({exc})") from None


@dataclass(frozen=True)
class TestMeta:
    """What a recording is: the ``seatrig.test`` metadata record."""

    __test__ = False  # not a pytest class

    test_kind: str  # a name from recordings.catalogue
    seat: str  # the seat tested (a name or a laboratory's identifier)
    load_mass: float  # kg on the seat (0 where the test has none)
    sample_rate: float  # Hz
    run: int = 1  # run number within its condition
    excitation: str = ""  # excitation signal (shaker runs), e.g. "EM3"
    notes: str = ""  # free-text rig notes
    format_version: str = FORMAT_VERSION
    extra: dict[str, str] = field(default_factory=dict)  # protocol figures, e.g. amplitude_m

    def to_record(self) -> dict[str, str]:
        """The MCAP metadata map (strings only)."""
        bad = sorted(set(self.extra) & set(_RESERVED))
        if bad:
            raise RecordingError(f"metadata: extra key {bad[0]!r} is reserved")
        return {"format_version": self.format_version, "test_kind": self.test_kind, "seat": self.seat,
                "load_mass_kg": repr(float(self.load_mass)), "excitation": self.excitation,
                "sample_rate_hz": repr(float(self.sample_rate)), "run": str(int(self.run)),
                "notes": self.notes, **{k: str(v) for k, v in self.extra.items()}}

    @classmethod
    def from_record(cls, record: dict[str, str], origin: str) -> TestMeta:
        """Parse the metadata map; ``origin`` names the file in errors."""
        missing = [k for k in _RESERVED if k not in record]
        if missing:
            raise RecordingError(f"{origin}: metadata {METADATA_NAME!r} lacks {missing[0]!r}")
        version = record["format_version"]
        if version.split(".")[0] != SUPPORTED_MAJOR:
            raise RecordingError(f"{origin}: format version {version!r} is not supported "
                                 f"(this reader reads version {SUPPORTED_MAJOR}.x)")
        try:
            load, fs, run = float(record["load_mass_kg"]), float(record["sample_rate_hz"]), int(record["run"])
        except ValueError as exc:
            raise RecordingError(f"{origin}: metadata value not a number ({exc})") from None
        if not (math.isfinite(fs) and fs > 0):
            raise RecordingError(f"{origin}: metadata sample_rate_hz = {record['sample_rate_hz']!r} is not a "
                                 "positive number")
        if not (math.isfinite(load) and load >= 0):
            raise RecordingError(f"{origin}: metadata load_mass_kg = {record['load_mass_kg']!r} is not a number >= 0")
        extra = {k: v for k, v in record.items() if k not in _RESERVED}
        return cls(test_kind=record["test_kind"], seat=record["seat"], load_mass=load, sample_rate=fs,
                   run=run, excitation=record["excitation"], notes=record["notes"],
                   format_version=version, extra=extra)


@cache
def schema_bytes() -> bytes:
    """The ``FileDescriptorSet`` of ``seatrig.SampleBlock``, as stored in every file."""
    proto = descriptor_pb2.FileDescriptorProto(name="seatrig/sample_block.proto", package="seatrig",
                                               syntax="proto3")
    msg = proto.message_type.add(name="SampleBlock")
    double = descriptor_pb2.FieldDescriptorProto.TYPE_DOUBLE
    single = descriptor_pb2.FieldDescriptorProto.LABEL_OPTIONAL
    repeated = descriptor_pb2.FieldDescriptorProto.LABEL_REPEATED
    msg.field.add(name="t0", number=1, type=double, label=single)
    msg.field.add(name="dt", number=2, type=double, label=single)
    msg.field.add(name="samples", number=3, type=double, label=repeated)  # packed in proto3
    return descriptor_pb2.FileDescriptorSet(file=[proto]).SerializeToString()


_T0, _DT, _SAMPLES = 0x09, 0x11, 0x1A  # the wire tags of fields 1 and 2 (64-bit) and 3 (length-delimited)


def decode_block(data: bytes, schema: bytes) -> tuple[float, float, np.ndarray]:
    """t0 [s], dt [s] and the samples of one serialized ``SampleBlock``.

    The packed layout this writer produces (fields 1-3, each at most once) is read straight into
    an array; anything else (other field order is fine, unknown fields or repeated packed runs are
    not) goes through protobuf with the file's own ``schema``. 3x faster than protobuf alone on
    1000-sample blocks, and exact: a sealed file's digests are computed from what this returns.
    """
    end = len(data)
    if schema != schema_bytes():  # another writer's schema of the same name: protobuf decides
        msg = message_class(schema).FromString(data)
        return msg.t0, msg.dt, np.asarray(msg.samples, dtype=float)
    if end >= 20 and data[0] == _T0 and data[9] == _DT and data[18] == _SAMPLES:  # the writer's own layout
        n, pos = _varint(data, 19)
        if n >= 0 and n % 8 == 0 and pos + n == end:
            t0, dt = struct.unpack_from("<dd", data, 1)[0], struct.unpack_from("<d", data, 10)[0]
            return t0, dt, np.frombuffer(data, dtype="<f8", count=n // 8, offset=pos)
    t0 = dt = 0.0
    samples = None
    pos = 0
    while pos < end:
        tag = data[pos]
        if tag in (_T0, _DT) and pos + 9 <= end:
            value = struct.unpack_from("<d", data, pos + 1)[0]
            t0, dt = (value, dt) if tag == _T0 else (t0, value)
            pos += 9
        elif tag == _SAMPLES and samples is None:
            n, pos = _varint(data, pos + 1)
            if n < 0 or n % 8 or pos + n > end:
                break
            samples = np.frombuffer(data, dtype="<f8", count=n // 8, offset=pos)
            pos += n
        else:
            break
    else:
        return t0, dt, np.empty(0) if samples is None else samples
    msg = message_class(schema).FromString(data)
    return msg.t0, msg.dt, np.asarray(msg.samples, dtype=float)


def _varint(data: bytes, pos: int) -> tuple[int, int]:
    """A protobuf varint at ``pos``: (value, position after it), value -1 when it runs off the end
    or beyond 10 bytes."""
    value = shift = 0
    for i in range(pos, min(pos + 10, len(data))):
        value |= (data[i] & 0x7F) << shift
        if data[i] < 0x80:
            return value, i + 1
        shift += 7
    return -1, len(data)


@cache
def message_class(schema: bytes, name: str = SCHEMA_NAME) -> type:
    """A protobuf message class built from a serialized FileDescriptorSet (no generated code)."""
    fds = descriptor_pb2.FileDescriptorSet.FromString(schema)
    pool = descriptor_pool.DescriptorPool()
    for proto in fds.file:
        pool.Add(proto)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(name))
