"""The recording format: round trip, independent readers, damaged files, safe writing."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader

import recordings
from recordings import RecordingError, TestMeta
from recordings import io as rio
from tests.conftest import run_pipeline

ROOT = Path(__file__).resolve().parents[1]
FS = 1000.0


def shaker_frame(n: int = 4321, seed: int = 0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    cols = {"a_platform": rng.normal(size=n), "x_platform": rng.normal(size=n) * 1e-2,
            "a_seat": rng.normal(size=n), "z": 0.134 + rng.normal(size=n) * 1e-3}
    df = pd.DataFrame(cols, index=pd.Index(np.arange(n) / FS, name="t"))
    df.attrs["units"] = {"a_platform": "m/s^2", "x_platform": "m", "a_seat": "m/s^2", "z": "m"}
    return df


META = TestMeta(test_kind="shaker", seat="conventional", load_mass=100.0, sample_rate=FS, run=2,
                excitation="EM3", notes="bench 4, new accelerometer", extra={"operator": "LM"})


@pytest.fixture
def recording(tmp_path) -> Path:
    return recordings.write(tmp_path / "run.mcap", META, shaker_frame(),
                            attachments={"rig.toml": b"gain = 1.0\n", "calibration.toml": b"# none\n"})


def test_round_trip_is_exact(recording):
    rec = recordings.read(recording)
    original = shaker_frame()
    assert rec.meta == META
    np.testing.assert_array_equal(rec.data.to_numpy(), original.to_numpy())
    np.testing.assert_allclose(rec.data.index.to_numpy(), original.index.to_numpy(), atol=1e-12)
    assert rec.units == original.attrs["units"]
    assert rec.attachments == {"rig.toml": b"gain = 1.0\n", "calibration.toml": b"# none\n"}
    assert rec.duration == pytest.approx(4.321)
    meta, data = rec  # unpacks as (metadata, DataFrame)
    assert meta.excitation == "EM3" and data.shape == (4321, 4)


def test_samples_are_batched_in_blocks(recording):
    with open(recording, "rb") as fh:
        summary = make_reader(fh).get_summary()
    # 4321 samples in blocks of 1000: 5 messages per channel
    assert set(summary.statistics.channel_message_counts.values()) == {5}


def test_stock_reader_decodes_with_the_files_own_schema_only(recording):
    """No project code: mcap's reader and protobuf, the schema taken from the file."""
    out: dict[str, list[float]] = {}
    with open(recording, "rb") as fh:
        reader = make_reader(fh)
        for schema, channel, message in reader.iter_messages():
            fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
            pool = descriptor_pool.DescriptorPool()
            for proto in fds.file:
                pool.Add(proto)
            cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
            msg = cls.FromString(message.data)
            assert msg.dt == pytest.approx(1 / FS)
            out.setdefault(channel.topic, []).extend(msg.samples)
            assert channel.metadata["unit"]
        md = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    assert md["seatrig.test"]["test_kind"] == "shaker" and md["seatrig.test"]["format_version"] == "1.1"
    np.testing.assert_array_equal(out["/rig/z"], shaker_frame()["z"].to_numpy())


def test_rerun_accepts_the_file(recording):
    rerun = shutil.which("rerun", path=str(Path(sys.executable).parent))
    if rerun is None:
        pytest.skip("rerun-sdk's CLI is not installed")
    res = subprocess.run([rerun, "mcap", "info", str(recording)], capture_output=True, text=True,
                         timeout=120, check=False)
    assert res.returncode == 0, res.stderr
    assert "/rig/a_seat" in res.stdout + res.stderr


def test_refuses_to_overwrite_and_leaves_no_partial_file(recording, monkeypatch):
    before = recording.read_bytes()
    with pytest.raises(RecordingError, match="exists already"):
        recordings.write(recording, META, shaker_frame(seed=1))
    assert recording.read_bytes() == before

    def fail(stream, *args):
        stream.write(b"\x89MCAP0\r\nhalf")
        raise OSError("disk full")

    monkeypatch.setattr(rio, "_write_stream", fail)
    with pytest.raises(OSError):
        recordings.write(recording.with_name("other.mcap"), META, shaker_frame())
    assert sorted(p.name for p in recording.parent.iterdir()) == ["run.mcap"]


def _cli_check(*paths: Path) -> subprocess.CompletedProcess[str]:
    return run_pipeline("inspect", *paths)


def _damaged(recording: Path, kind: str) -> Path:
    data = bytearray(recording.read_bytes())
    bad = recording.with_name(f"{kind}.mcap")
    if kind == "truncated":
        data = data[: len(data) // 2]
    elif kind == "corrupted":
        mid = len(data) // 3  # inside the first (compressed) chunk
        data[mid:mid + 64] = bytes(64)
    elif kind == "not_mcap":
        data = bytearray(b"time,z\n0,0.134\n0.001,0.135\n")
    elif kind == "empty":
        data = bytearray()
    bad.write_bytes(bytes(data))
    return bad


@pytest.mark.parametrize("kind", ["truncated", "corrupted", "not_mcap", "empty"])
def test_damaged_files_give_one_line_exit_2(recording, kind):
    bad = _damaged(recording, kind)
    with pytest.raises(RecordingError) as info:
        recordings.read(bad)
    assert str(bad) in str(info.value) and "\n" not in str(info.value)
    res = _cli_check(bad)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and str(bad) in lines[0]


def test_unknown_format_version_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(recordings.io, "FORMAT_VERSION", "9.0")  # a writer of a later major version
    path = recordings.write(tmp_path / "v9.mcap", META, shaker_frame())
    monkeypatch.undo()
    with pytest.raises(RecordingError, match=r"format version '9.0' is not supported"):
        recordings.read(path)
    assert _cli_check(path).returncode == 2


def test_missing_channel_or_wrong_unit_refused(tmp_path):
    df = shaker_frame().drop(columns=["a_seat"])
    df.attrs["units"] = {k: v for k, v in shaker_frame().attrs["units"].items() if k != "a_seat"}
    lacking = recordings.write(tmp_path / "lacking.mcap", META, df)
    with pytest.raises(RecordingError, match="channel 'a_seat' required by a shaker test is missing"):
        recordings.read(lacking)
    df = shaker_frame()
    df.attrs["units"]["z"] = "mm"
    wrong = recordings.write(tmp_path / "wrong.mcap", META, df)
    with pytest.raises(RecordingError, match="channel 'z' has unit 'mm', expected 'm'"):
        recordings.read(wrong)
    # the checker reads them anyway and lists the problem
    res = _cli_check(lacking, wrong)
    assert res.returncode == 1
    assert "problem: channel 'a_seat' required by a shaker test is missing" in res.stdout
    assert "problem: channel 'z' has unit 'mm', expected 'm'" in res.stdout


def test_check_describes_a_good_file(recording):
    res = _cli_check(recording)
    assert "test shaker (seat conventional, load 100 kg, excitation EM3, run 2), 4.3 s at 1000 Hz" in res.stdout
    assert "channels: a_platform [m/s^2], x_platform [m], a_seat [m/s^2], z [m]" in res.stdout
    # random numbers are no EM3 signal, and 4.3 s is too short to tell: said, not hidden
    assert "problem: excitation EM3" in res.stdout and res.returncode == 1


def test_write_refuses_bad_frames(tmp_path):
    df = shaker_frame()
    df.attrs["units"] = {}
    with pytest.raises(RecordingError, match="channel 'a_platform' has no unit"):
        recordings.write(tmp_path / "x.mcap", META, df)
    with pytest.raises(RecordingError, match="extra key 'run' is reserved"):
        recordings.write(tmp_path / "y.mcap", TestMeta(**{**META.__dict__, "extra": {"run": "3"}}),
                         shaker_frame())
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("bad_range", ['"wide"', "[]", "{ lo = 0 }", "[0, 1, 2]", '["a", "b"]'])
def test_check_reads_a_malformed_calibration_range_as_no_range(tmp_path, bad_range):
    """A calibration attachment whose range is not [low, high] (issue 13's ValueError, IndexError,
    KeyError): `check` skips the clipping check for it and reports, no traceback."""
    target = tmp_path / "r.mcap"
    calibration = f"z = {{ noise_rms = 5e-5, range = {bad_range} }}\n".encode()
    recordings.write(target, META, shaker_frame(), attachments={"calibration.toml": calibration})
    res = run_pipeline("inspect", target)
    assert res.returncode in (0, 1) and "Traceback" not in res.stderr, res.stderr
    assert str(target) in res.stdout
