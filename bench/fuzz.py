"""Damaged recordings against the reader: mutate files the project wrote, classify each outcome.

``python -m bench.fuzz N [SEED [N_CSV]]`` (``make fuzz``: 6,000 and 1,000) mutates recordings of
every test kind N times in all and prints a table of outcomes by mutation: refused (a one-line RecordingError),
identical (read, and every sample, the metadata and every attachment as written), CHANGED (read,
with something else than was written), CRASH (another exception) and HANG (no answer within
``HANG_S``). Then it mutates the documented CSV export N_CSV times (default N/6) through the
import: refused, accepted (an export has no seal to tell a change by), CRASH, HANG. Exit 1 on
CHANGED, CRASH or HANG of a file the project wrote, or a CRASH or HANG of the import.
"""

from __future__ import annotations

import signal
import sys
import tempfile
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

import recordings
from recordings import RecordingError, TestMeta, catalogue
from recordings.io import frames

HANG_S = 10.0  # a read of these files takes milliseconds
OUTCOMES = ("refused", "identical", "CHANGED", "CRASH", "HANG")
BAD = ("CHANGED", "CRASH", "HANG")
# MCAP opcodes (mcap.opcode)
CHUNK, METADATA, ATTACHMENT, DATA_END, FOOTER = 0x06, 0x0C, 0x09, 0x0F, 0x02

# a reading of each unit, for samples that look like a rig's
_TYPICAL = {"m": 0.13, "N": 900.0, "Pa": 5.0e5, "kg/s": 1e-3, "m/s": 0.05, "m/s^2": 0.0}


def fixture(folder: Path, kind: str, samples: int = 2500, seed: int = 0) -> Path:
    """A small recording of ``kind`` as the project writes it: every channel of the kind, a test
    record with protocol figures and two attachments."""
    rng = np.random.default_rng(seed)
    channels = catalogue.KINDS[kind].channels
    fs = 1000.0
    t = np.arange(samples) / fs
    cols = {}
    for name in channels:
        unit = catalogue.CHANNELS[name].unit
        base = _TYPICAL.get(unit, 1.0)
        cols[name] = base + (abs(base) or 1.0) * (0.1 * np.sin(2 * np.pi * t) + 0.01 * rng.normal(size=samples))
    data = pd.DataFrame(cols, index=pd.Index(t, name="t"))
    data.attrs["units"] = {name: catalogue.CHANNELS[name].unit for name in channels}
    meta = TestMeta(test_kind=kind, seat="fuzz seat", load_mass=100.0, sample_rate=fs, run=3,
                    excitation="EM3" if kind == catalogue.SHAKER else "", notes="fuzz fixture",
                    extra={"frequency_hz": "1.0"})
    blobs = {"calibration.toml": b'[z]\nnoise = 5e-05\nrange = [0.0, 0.3]\n',
             "rig.toml": b"seed = 1\nshear_inertia = true\n"}
    return recordings.write(folder / f"{kind}.mcap", meta, data, attachments=blobs)


def _inside(raw: bytes, rng, opcode: int) -> int | None:
    """A random byte position inside the body of a random record with ``opcode``."""
    found = [(s, e) for op, s, e in frames(raw) if op == opcode and e > s + 9]
    if not found:
        return None
    s, e = found[rng.integers(len(found))]
    return int(rng.integers(s + 9, e))


def _set(raw: bytes, pos: int, value: bytes) -> bytes:
    return raw[:pos] + value + raw[pos + len(value):]


def _flip(raw: bytes, pos: int, rng) -> bytes:
    return _set(raw, pos, bytes([raw[pos] ^ int(rng.integers(1, 256))]))


def _in_record(opcode: int) -> Callable:
    def mutate(raw, rng):
        pos = _inside(raw, rng, opcode)
        return None if pos is None else _flip(raw, pos, rng)
    return mutate


def _chunk_crc_zero_and_byte(raw, rng):
    """A chunk's CRC field set to 0 ("not computed") and a byte of its data changed."""
    chunks = [(s, e) for op, s, e in frames(raw) if op == CHUNK]
    s, e = chunks[rng.integers(len(chunks))]
    crc_at = s + 9 + 24  # after message start and end times and the uncompressed size
    raw = _set(raw, crc_at, b"\0\0\0\0")
    return _flip(raw, int(rng.integers(crc_at + 4, e)), rng)


def _no_summary_and_byte(raw, rng):
    """The footer's summary start set to 0 (no summary) and a byte of a chunk changed."""
    footer = [s for op, s, _ in frames(raw) if op == FOOTER][-1]
    raw = _set(raw, footer + 9, b"\0" * 8)
    return _flip(raw, _inside(raw, rng, CHUNK), rng)


def _data_crc_zero_and(opcode: int) -> Callable:
    def mutate(raw, rng):
        end = [s for op, s, _ in frames(raw) if op == DATA_END]
        pos = _inside(raw, rng, opcode)
        if not end or pos is None:
            return None
        return _flip(_set(raw, end[0] + 9, b"\0\0\0\0"), pos, rng)
    return mutate


def _span(raw, rng):
    pos = int(rng.integers(0, len(raw)))
    n = int(rng.integers(2, 65))
    return _set(raw, pos, rng.bytes(min(n, len(raw) - pos)))


MUTATIONS: dict[str, Callable] = {
    "a byte anywhere": lambda raw, rng: _flip(raw, int(rng.integers(0, len(raw))), rng),
    "a byte in a chunk": _in_record(CHUNK),
    "a byte in a metadata record": _in_record(METADATA),
    "a byte in an attachment": _in_record(ATTACHMENT),
    "a byte in the footer": _in_record(FOOTER),
    "chunk CRC 0 + a chunk byte": _chunk_crc_zero_and_byte,
    "no summary + a chunk byte": _no_summary_and_byte,
    "data CRC 0 + a metadata byte": _data_crc_zero_and(METADATA),
    "data CRC 0 + an attachment byte": _data_crc_zero_and(ATTACHMENT),
    "2-64 random bytes": _span,
    "cut short": lambda raw, rng: raw[:int(rng.integers(0, len(raw)))],
    "a byte inserted": lambda raw, rng: (lambda p: raw[:p] + rng.bytes(1) + raw[p:])(int(rng.integers(0, len(raw)))),
    "a byte deleted": lambda raw, rng: (lambda p: raw[:p] + raw[p + 1:])(int(rng.integers(0, len(raw)))),
}


class _Hang(Exception):
    pass


def _alarm(signum, frame):
    raise _Hang


def _answer(call: Callable[[], object], refusals: tuple[type[Exception], ...]) -> tuple[str, object]:
    """("", what ``call`` returned) when it returns within HANG_S; else ("refused", None) for a
    one-line exception of ``refusals``, ("HANG", None) or ("CRASH", None)."""
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_S)
    try:
        return "", call()
    except refusals as exc:
        return ("refused" if "\n" not in str(exc) else "CRASH"), None
    except _Hang:
        return "HANG", None
    except Exception:
        return "CRASH", None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def outcome(path: Path, original: recordings.Recording) -> str:
    """How the reader answers the file at ``path``, against the recording it was made from."""
    failed, rec = _answer(lambda: recordings.read(path, strict=False), (RecordingError,))
    if failed:
        return failed
    same = (rec.meta == original.meta and rec.data.equals(original.data) and rec.units == original.units
            and rec.attachments == original.attachments and rec.data.index.equals(original.data.index))
    return "identical" if same else "CHANGED"


def run(n: int, seed: int, kinds: tuple[str, ...], folder: Path) -> dict[str, Counter]:
    """``n`` mutations in all, drawn in turn over ``kinds`` and :data:`MUTATIONS` from ``seed``;
    the outcomes counted by mutation."""
    rng = np.random.default_rng(seed)
    sources = {kind: fixture(folder, kind, samples=40_000 if kind == catalogue.SHAKER else 2500)
               for kind in kinds}  # the shaker run spans two chunks
    originals = {kind: recordings.read(path, strict=False) for kind, path in sources.items()}
    raws = {kind: path.read_bytes() for kind, path in sources.items()}
    table = {name: Counter() for name in MUTATIONS}
    target = folder / "mutated.mcap"
    names = list(MUTATIONS)
    for i in range(n):
        kind = kinds[i % len(kinds)]
        name = names[(i // len(kinds)) % len(names)]
        damaged = MUTATIONS[name](raws[kind], rng)
        if damaged is None:
            continue
        target.write_bytes(damaged)
        table[name][outcome(target, originals[kind])] += 1
    return table


# the documented CSV example and the options that import it (docs/recordings.md, tests/test_csv_import.py)
CSV_EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "examples" / "friction_lab_export.csv"
CSV_COLUMNS = ("Weg [mm]=z:mm", "Kraft [kN]=F:kN", "Druck [barg]=p_as:barg")
CSV_OUTCOMES = ("refused", "accepted", "CRASH", "HANG")


def _csv_lines(text: str, rng, change) -> str:
    lines = text.split("\n")
    k = int(rng.integers(0, len(lines)))
    return "\n".join(change(lines, k))


def _csv_field(text: str, rng, value: str) -> str:
    """One field of a data row (after the header's 4 lines) replaced by ``value``."""
    lines = text.split("\n")
    k = int(rng.integers(4, len(lines) - 1))
    fields = lines[k].split(";")
    fields[int(rng.integers(0, len(fields)))] = value
    lines[k] = ";".join(fields)
    return "\n".join(lines)


CSV_MUTATIONS: dict[str, Callable] = {
    "a byte anywhere": lambda b, rng: _flip(b, int(rng.integers(0, len(b))), rng),
    "cut short": lambda b, rng: b[:int(rng.integers(0, len(b)))],
    "a line deleted": lambda b, rng: _csv_lines(b.decode("latin-1"), rng, lambda ls, k: ls[:k] + ls[k + 1:]).encode(
        "latin-1"),
    "a line repeated": lambda b, rng: _csv_lines(b.decode("latin-1"), rng, lambda ls, k: ls[:k + 1] + ls[k:]).encode(
        "latin-1"),
    "a field nan/inf/huge/empty/text": lambda b, rng: _csv_field(
        b.decode("latin-1"), rng, str(rng.choice(["nan", "inf", "-inf", "1e400", "", "abc", "1,2,3", ";"]))).encode(
        "latin-1"),
    "delimiters swapped": lambda b, rng: b.replace(b";", bytes([int(rng.choice(list(b",\t |")))])),
    "not UTF-8": lambda b, rng: _set(b, int(rng.integers(0, len(b))), bytes([int(rng.integers(0x80, 0x100))])),
}


def csv_outcome(path: Path, out: Path) -> str:
    """How ``import_file`` answers the CSV at ``path`` with the documented options."""
    from recordings.csv_import import ColumnMap, CsvOptions, import_file
    from seat.parameters import ParameterError
    from seat.simulate import InputError
    from seat.units import UnitError

    options = CsvOptions(time="Zeit [ms]", time_unit="ms", decimal=",", invert=("z",), seat="conventional",
                         load=100.0)
    failed, _ = _answer(lambda: import_file(path, out, "friction", [ColumnMap.parse(c) for c in CSV_COLUMNS],
                                            options, overwrite=True),
                        (RecordingError, UnitError, ParameterError, InputError))
    return failed or "accepted"


def csv_run(n: int, seed: int, folder: Path) -> dict[str, Counter]:
    """``n`` mutations of the documented CSV export through the import; the outcomes by mutation
    (an export carries no seal: "accepted" is a file the import could read, not a judgement)."""
    rng = np.random.default_rng(seed)
    raw = CSV_EXAMPLE.read_bytes()
    table = {name: Counter() for name in CSV_MUTATIONS}
    names = list(CSV_MUTATIONS)
    target, out = folder / "export.csv", folder / "export.mcap"
    for i in range(n):
        name = names[i % len(names)]
        target.write_bytes(CSV_MUTATIONS[name](raw, rng))
        table[name][csv_outcome(target, out)] += 1
    return table


def format_table(table: dict[str, Counter], outcomes: tuple[str, ...] = OUTCOMES) -> list[str]:
    """The outcome table, a row per mutation and a total."""
    width = max(map(len, table)) + 2
    lines = [f"{'mutation':{width}s}" + "".join(f"{o:>10s}" for o in outcomes)]
    total = Counter()
    for name, counts in table.items():
        total.update(counts)
        lines.append(f"{name:{width}s}" + "".join(f"{counts[o]:10d}" for o in outcomes))
    lines.append(f"{'all':{width}s}" + "".join(f"{total[o]:10d}" for o in outcomes))
    return lines


def main(argv: list[str]) -> int:
    n = int(argv[0]) if argv else 6000
    seed = int(argv[1]) if len(argv) > 1 else 0
    kinds = tuple(catalogue.KINDS)
    n_csv = int(argv[2]) if len(argv) > 2 else n // 6
    with tempfile.TemporaryDirectory() as tmp:
        table = run(n, seed, kinds, Path(tmp))
        csv = csv_run(n_csv, seed, Path(tmp))
    print(f"{n} mutations (seed {seed}) of recordings of {len(kinds)} test kinds: {', '.join(kinds)}")
    print("\n".join(format_table(table)))
    bad = sum(c[o] for c in table.values() for o in BAD)
    print(f"{bad} outcomes CHANGED, CRASH or HANG (target 0)")
    print(f"\n{n_csv} mutations (seed {seed}) of the documented CSV export ({CSV_EXAMPLE.name}) through import-csv")
    print("\n".join(format_table(csv, CSV_OUTCOMES)))
    bad_csv = sum(c[o] for c in csv.values() for o in ("CRASH", "HANG"))
    print(f"{bad_csv} outcomes CRASH or HANG (target 0)")
    return 1 if bad or bad_csv else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
