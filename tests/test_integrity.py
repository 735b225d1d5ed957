"""End-to-end integrity of recordings: the seal, MCAP's CRCs, files of other writers, salvage, and
a bounded fuzz of the reader (``make fuzz`` runs the long one)."""

from __future__ import annotations

import zlib
from collections import Counter

import numpy as np
import pandas as pd
import pytest
from google.protobuf import descriptor_pb2
from mcap.writer import CompressionType, Writer

import recordings
from bench import fuzz
from recordings import RecordingError, catalogue
from recordings.format import METADATA_NAME, PROFILE, SCHEMA_NAME, TOPIC_PREFIX, message_class, schema_bytes
from recordings.io import frames
from tests.conftest import run_pipeline

DATA_END, FOOTER, CHUNK, METADATA, ATTACHMENT = 0x0F, 0x02, 0x06, 0x0C, 0x09


@pytest.fixture
def sealed(tmp_path):
    return fuzz.fixture(tmp_path, "friction")


def _record(raw: bytes, opcode: int) -> tuple[int, int]:
    return next((s, e) for op, s, e in frames(raw) if op == opcode)


def _recompute_data_crc(raw: bytes) -> bytes:
    """The data-section CRC made to match again, as a writer that forged a change would."""
    start, _ = _record(raw, DATA_END)
    crc = zlib.crc32(raw[:start])
    return raw[:start + 9] + crc.to_bytes(4, "little") + raw[start + 13:]


def _recompute_attachment_crc(raw: bytes) -> bytes:
    """The first attachment's own CRC made to match again (a forger's second step)."""
    start, end = _record(raw, ATTACHMENT)
    crc = zlib.crc32(raw[start + 9:end - 4])
    return raw[:end - 4] + crc.to_bytes(4, "little") + raw[end:]


def _replace_in(raw: bytes, opcode: int, old: bytes, new: bytes) -> bytes:
    """``old`` replaced by ``new`` (same length) inside the first record with ``opcode``."""
    start, end = _record(raw, opcode)
    body = raw[start:end]
    assert old in body and len(old) == len(new)
    return raw[:start] + body.replace(old, new, 1) + raw[end:]


def _zero_chunk_crc_and_flip(raw: bytes) -> bytes:
    start, end = _record(raw, CHUNK)
    at = start + 9 + 24
    raw = raw[:at] + b"\0\0\0\0" + raw[at + 4:]
    return raw[:end - 10] + bytes([raw[end - 10] ^ 0x40]) + raw[end - 9:]


def _no_summary(raw: bytes) -> bytes:
    start, _ = [(s, e) for op, s, e in frames(raw) if op == FOOTER][-1]
    return raw[:start + 9] + b"\0" * 8 + raw[start + 17:]


def _zero_data_crc(raw: bytes) -> bytes:
    start, _ = _record(raw, DATA_END)
    return raw[:start + 9] + b"\0\0\0\0" + raw[start + 13:]


# each damage, and the fragment the one-line refusal must name
DAMAGE = [
    ("the load forged 100 -> 500 kg, the data CRC recomputed",
     lambda raw: _recompute_data_crc(_replace_in(raw, METADATA, b"100.0", b"500.0")),
     "metadata seatrig.test does not match its blake2b-256"),
    ("the run number forged, the data CRC recomputed",
     lambda raw: _recompute_data_crc(_replace_in(raw, METADATA, b"run\x01\x00\x00\x003", b"run\x01\x00\x00\x009")),
     "metadata seatrig.test does not match"),
    ("an attachment forged, its CRC and the data CRC recomputed",
     lambda raw: _recompute_data_crc(_recompute_attachment_crc(_replace_in(raw, ATTACHMENT, b"0.3]", b"0.9]"))),
     "attachment calibration.toml does not match"),
    ("an attachment changed, the data CRC recomputed", lambda raw: _recompute_data_crc(
        _replace_in(raw, ATTACHMENT, b"0.3]", b"0.9]")), "attachment calibration.toml is damaged (its CRC"),
    ("a chunk's CRC set to 0 and a byte of it changed", _zero_chunk_crc_and_flip, "is damaged"),
    ("the footer says there is no summary", _no_summary, "the footer says the file has no summary"),
    ("the data-section CRC set to 0", _zero_data_crc, "the data section's CRC was not computed"),
    ("the load changed, the data CRC left", lambda raw: _replace_in(raw, METADATA, b"100.0", b"500.0"),
     "the data section is damaged (its CRC does not match)"),
    ("cut short by 100 bytes", lambda raw: raw[:-100], "cut short"),
]


@pytest.mark.parametrize("what, damage, fragment", DAMAGE, ids=[d[0] for d in DAMAGE])
def test_damage_is_refused_naming_the_record(sealed, what, damage, fragment):
    bad = sealed.with_name("damaged.mcap")
    bad.write_bytes(damage(sealed.read_bytes()))
    with pytest.raises(RecordingError) as caught:
        recordings.read(bad)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(str(bad)) and fragment in message, message


def test_check_refuses_every_damage_in_one_line_each_with_exit_2(sealed):
    """The command a lab runs: every damaged file of the table at once, a line each on stderr."""
    raw = sealed.read_bytes()
    files = []
    for k, (_what, damage, _fragment) in enumerate(DAMAGE):
        files.append(sealed.with_name(f"damaged_{k}.mcap"))
        files[-1].write_bytes(damage(raw))
    res = run_pipeline("inspect", *files)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and "Traceback" not in res.stderr and len(lines) == len(files)
    for path, line, (_what, _damage, fragment) in zip(files, lines, DAMAGE, strict=True):
        assert line.startswith(f"error: {path}: ") and fragment in line, line


def test_check_refuses_in_one_line_and_says_which_checks_applied(sealed):
    bad = sealed.with_name("damaged.mcap")
    bad.write_bytes(_no_summary(sealed.read_bytes()))
    res = run_pipeline("inspect", sealed, bad)
    assert res.returncode == 2
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0] and "no summary" in err[0] and "--salvage" in err[0]
    assert ("integrity: verified: chunk CRCs (1 of 1 computed), attachment CRCs (2 of 2 computed), data-section "
            "CRC, summary CRC, blake2b-256 of 3 channels, the test record and 2 attachments") in res.stdout


def _foreign(path, crcs: bool, chunked: bool = True, starts: dict | None = None, attachment: bool = False,
             float_samples: bool = False, **record: str):
    """A recording in this format by another writer: stock mcap, no seal, CRCs as asked; ``record``
    overrides entries of its test record, ``starts`` a channel's first sample time [s]; an
    attachment where asked; ``float_samples``: the writer's own schema, with float samples."""
    block = message_class(schema_bytes())
    with open(path, "wb") as fh:
        w = Writer(fh, compression=CompressionType.ZSTD, enable_crcs=crcs, use_chunking=chunked)
        w.start(profile=PROFILE, library="labwriter 0.3")
        schema = schema_bytes()
        if float_samples:  # the same message name, samples declared as 32-bit floats
            fds = descriptor_pb2.FileDescriptorSet.FromString(schema)
            fds.file[0].message_type[0].field[2].type = descriptor_pb2.FieldDescriptorProto.TYPE_FLOAT
            schema = fds.SerializeToString()
            block = message_class(schema)
        sid = w.register_schema(name=SCHEMA_NAME, encoding="protobuf", data=schema)
        for name in catalogue.KINDS["friction"].required:
            cid = w.register_channel(topic=TOPIC_PREFIX + name, message_encoding="protobuf", schema_id=sid,
                                     metadata={"unit": catalogue.CHANNELS[name].unit})
            samples = np.full(500, 2.0e5 if name == "p_as" else 0.125)
            t0 = (starts or {}).get(name, 0.0)
            w.add_message(cid, log_time=0, publish_time=0,
                          data=block(t0=t0, dt=0.001, samples=samples).SerializeToString())
        meta = recordings.TestMeta("friction", "lab seat", 100.0, 1000.0, format_version="1")
        w.add_metadata(METADATA_NAME, meta.to_record() | record)
        if attachment:
            w.add_attachment(create_time=0, log_time=0, name="calibration.toml", media_type="application/toml",
                             data=b"[z]\nrange = [0.0, 0.3]\n")
        w.finish()
    return path


def test_a_file_of_another_writer_reads_with_the_checks_it_offers(tmp_path):
    with_crcs = recordings.read(_foreign(tmp_path / "lab.mcap", crcs=True))
    assert with_crcs.integrity.applied == ["chunk CRCs (1 of 1 computed)", "summary CRC"]
    assert "content digests (written by 'labwriter 0.3', not sealed)" in with_crcs.integrity.absent
    bare = recordings.read(_foreign(tmp_path / "bare.mcap", crcs=False))
    assert bare.integrity.applied == []
    assert bare.integrity.absent[:2] == ["chunk CRCs (0 of 1 computed)", "data-section CRC"]
    pd.testing.assert_frame_equal(bare.data, with_crcs.data)
    unchunked = recordings.read(_foreign(tmp_path / "flat.mcap", crcs=False, chunked=False))  # messages outside chunks
    pd.testing.assert_frame_equal(unchunked.data, with_crcs.data)
    assert unchunked.integrity.applied == [] and "chunk CRCs" not in " ".join(unchunked.integrity.absent)


def test_salvage_keeps_what_is_whole_and_never_overwrites(tmp_path):
    source = fuzz.fixture(tmp_path, "shaker", samples=40_000)  # two chunks
    raw = source.read_bytes()
    second = [s for op, s, _ in frames(raw) if op == CHUNK][1]
    cut = tmp_path / "cut" / "shaker.mcap"
    cut.parent.mkdir()
    cut.write_bytes(raw[:second + 1000])  # the second chunk cut short
    out = tmp_path / "salvaged"
    res = run_pipeline("inspect", cut, "--salvage", out)
    assert res.returncode in (0, 1), res.stderr
    assert f"salvaged: {cut} -> {out / 'shaker.mcap'}" in res.stdout
    saved = recordings.read(out / "shaker.mcap")
    original = recordings.read(source)
    n = len(saved.data)
    assert 0 < n < len(original.data)
    pd.testing.assert_frame_equal(saved.data, original.data.iloc[:n])  # what is kept is what was written
    assert b"cut short" in saved.attachments["salvage.txt"]
    again = run_pipeline("inspect", cut, "--salvage", out)
    assert again.returncode == 2 and "exists already" in again.stderr


def test_the_fuzz_classifier_sees_a_change(tmp_path):
    source = fuzz.fixture(tmp_path, "throttle")
    original = recordings.read(source, strict=False)
    assert fuzz.outcome(source, original) == "identical"
    data = original.data.copy()
    data.iloc[100, 0] *= 1.0 + 1e-12
    data.attrs["units"] = original.units
    other = recordings.write(tmp_path / "other.mcap", original.meta, data, attachments=original.attachments)
    assert fuzz.outcome(other, original) == "CHANGED"


def test_bounded_fuzz_of_the_projects_files(tmp_path):
    """300 mutations (seed fixed) of three kinds' recordings: every outcome a clean refusal or the
    data as written (the target of the issue: no change accepted, no crash, no hang)."""
    table = fuzz.run(300, 20261216, ("friction", "shaker", "throttle"), tmp_path)
    total = sum(table.values(), start=Counter())
    assert sum(total.values()) == 300
    assert {o: total[o] for o in fuzz.BAD} == {"CHANGED": 0, "CRASH": 0, "HANG": 0}, fuzz.format_table(table)


def test_fuzz_of_an_unsealed_file_can_show_changes(tmp_path):
    """The harness can see what a seal prevents: another writer's file without CRCs accepts
    changed chunk bytes (MCAP has nothing else to check)."""
    path = _foreign(tmp_path / "bare.mcap", crcs=False)
    original = recordings.read(path)
    raw = path.read_bytes()
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(60):
        (tmp_path / "m.mcap").write_bytes(fuzz.MUTATIONS["a byte in a chunk"](raw, rng))
        seen.add(fuzz.outcome(tmp_path / "m.mcap", original))
    assert "CHANGED" in seen and not seen & {"CRASH", "HANG"}



def test_the_fast_block_decoder_agrees_with_protobuf():
    """decode_block reads the writer's packed layout directly: on 3000 damaged and whole
    messages it gives what protobuf gives wherever protobuf parses them."""
    from recordings.format import decode_block

    block, schema = message_class(schema_bytes()), schema_bytes()
    rng = np.random.default_rng(7)
    compared = 0
    for i in range(3000):
        x = rng.normal(size=int(rng.integers(0, 20)))
        data = bytearray(block(t0=float(rng.normal()) if i % 3 else 0.0, dt=0.001, samples=x).SerializeToString())
        for _ in range(int(rng.integers(0, 3))):
            if data:
                data[int(rng.integers(len(data)))] = int(rng.integers(256))
        try:
            msg = block.FromString(bytes(data))
        except Exception:  # protobuf refuses it: nothing to compare
            continue
        t0, dt, samples = decode_block(bytes(data), schema)
        assert np.array_equal([t0, dt], [msg.t0, msg.dt], equal_nan=True)
        assert np.array_equal(samples, np.asarray(msg.samples, dtype=float), equal_nan=True)
        compared += 1
    assert compared > 1500


@pytest.mark.parametrize("entry, value, message", [
    ("sample_rate_hz", "nan", "metadata sample_rate_hz = 'nan' is not a positive number"),
    ("sample_rate_hz", "-1000", "metadata sample_rate_hz = '-1000' is not a positive number"),
    ("load_mass_kg", "inf", "metadata load_mass_kg = 'inf' is not a number >= 0"),
    ("run", "one", "metadata value not a number"),
])
def test_impossible_metadata_is_refused(tmp_path, entry, value, message):
    path = _foreign(tmp_path / "lab.mcap", crcs=True, **{entry: value})
    with pytest.raises(RecordingError) as caught:
        recordings.read(path)
    assert str(caught.value).startswith(f"{path}: {message}")


def _flip_in(raw: bytes, opcode: int, old: bytes, new: bytes) -> bytes:
    return _replace_in(raw, opcode, old, new)


# found by a review of this format's reader (issue 13): each a file that must be refused
REVIEWED = [
    ("another writer's channels starting at different times", lambda p: _foreign(p, True, starts={"z": 5.0}),
     "channel 'z' starts at t = 5 s"),
    ("another writer's block with t0 = nan", lambda p: _foreign(p, True, starts={"F": float("nan")}),
     "a sample block of channel 'F' has t0 = nan s"),
    ("another writer's attachment changed under its CRC", lambda p: p.write_bytes(
        _replace_in(_foreign(p, True, attachment=True).read_bytes(), ATTACHMENT, b"0.3]", b"0.9]")),
     "attachment calibration.toml is damaged (its CRC does not match)"),
    ("the DataEnd record's opcode flipped (0x0F -> 0x8F)",
     lambda p: p.write_bytes((lambda raw, at: raw[:at] + b"\x8f" + raw[at + 1:])(
         fuzz.fixture(p.parent, "friction").read_bytes(),
         _record(fuzz.fixture(p.parent / "again", "friction").read_bytes(), DATA_END)[0])),
     "no DataEnd record"),
]


@pytest.mark.parametrize("what, make, fragment", REVIEWED, ids=[r[0] for r in REVIEWED])
def test_what_the_review_found_is_refused(tmp_path, what, make, fragment):
    path = tmp_path / "bad.mcap"
    (tmp_path / "again").mkdir()
    make(path)
    with pytest.raises(RecordingError) as caught:
        recordings.read(path)
    assert fragment in str(caught.value) and "\n" not in str(caught.value), str(caught.value)


def test_another_writers_float_samples_are_decoded_by_its_own_schema(tmp_path):
    rec = recordings.read(_foreign(tmp_path / "f.mcap", crcs=True, float_samples=True))
    assert float(rec.data["z"].iloc[0]) == 0.125  # exact in float32 too; the fast path would misread it


def test_salvage_still_checks_the_test_record_and_attachments(tmp_path):
    sealed = fuzz.fixture(tmp_path, "shaker", samples=40_000)
    raw = sealed.read_bytes()
    cut = lambda raw: raw[:[s for op, s, _ in frames(raw) if op == CHUNK][1] + 1000]  # noqa: E731
    forged = tmp_path / "forged.mcap"
    forged.write_bytes(cut(_replace_in(raw, METADATA, b"100.0", b"900.0")))
    with pytest.raises(RecordingError, match=r"damaged beyond salvage: the seatrig\.test record does not match"):
        recordings.read(forged, salvage=True)
    changed = tmp_path / "attachment.mcap"
    changed.write_bytes(cut(_replace_in(raw, ATTACHMENT, b"0.3]", b"0.9]")))
    rec = recordings.read(changed, salvage=True)
    assert "calibration.toml" not in rec.attachments and "rig.toml" in rec.attachments
    assert "attachment calibration.toml is damaged (its CRC does not match)" in rec.integrity.salvaged
