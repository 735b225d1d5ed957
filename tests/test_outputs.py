"""Results never lost or mixed: output folders claimed before computing, written aside, a failure
never displacing a good result; campaigns written aside and checked against their manifest."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

import seat
from recordings import manifest
from recordings.folders import FAILED, claimed, keep_previous, publish, staging
from recordings.virtual_rig import RigConfig, Truth, record_all
from tests.conftest import run_pipeline
from tests.test_integrity import _foreign

TRUTH = Truth.from_modified(seat.modified())
SMALL = RigConfig(shaker_duration=85.0, runs_per_condition=1, loads=(100.0,), excitations=("EM3",))


def _one_line_exit_2(res: subprocess.CompletedProcess, *fragments: str) -> str:
    assert res.returncode == 2, (res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]
    return lines[0]


def _good_result(out: Path) -> Path:
    """A complete identification result (what a successful run leaves)."""
    tmp = staging(out)
    seat.save(seat.modified(), tmp / "parameters.toml")
    return publish(tmp, out)


@pytest.fixture
def broken_folder(tmp_path) -> Path:
    """Recordings that stop identification at once: one file that is not a recording."""
    folder = tmp_path / "broken"
    folder.mkdir()
    (folder / "friction_1Hz.mcap").write_bytes(b"not MCAP at all")
    return folder


def test_two_failed_runs_in_a_row_keep_the_last_good_result(tmp_path, broken_folder):
    out = _good_result(tmp_path / "identification")
    for _ in range(2):
        _one_line_exit_2(run_pipeline("identify", "--recordings", broken_folder, "--out", out), "friction_1Hz.mcap")
        assert (out / FAILED).exists() and not (out / "parameters.toml").exists()
    kept = out.with_name("identification.previous")
    assert seat.load(kept / "parameters.toml").name == seat.modified().name  # the good one survives both
    # and a success after the failures replaces the failure, keeping the good one as .previous
    publish(staging(out), out)
    assert not (out / FAILED).exists() and (kept / "parameters.toml").exists()


def test_keep_previous_moves_only_a_complete_result():
    """The rule itself, on a table of what ``out`` and ``.previous`` hold before and after."""
    import tempfile

    for before_out, before_prev, after_prev in [("good A", None, "good A"), ("good A", "good B", "good A"),
                                                 ("failed", "good B", "good B"), ("failed", None, None)]:
        with tempfile.TemporaryDirectory() as tmp:
            out, prev = Path(tmp) / "o", Path(tmp) / "o.previous"
            for folder, what in ((out, before_out), (prev, before_prev)):
                if what:
                    folder.mkdir()
                    (folder / (FAILED if what == "failed" else "parameters.toml")).write_text(what)
            keep_previous(out)
            assert not out.exists()
            got = (prev / "parameters.toml").read_text() if prev.exists() else None
            assert got == after_prev, (before_out, before_prev)


@pytest.mark.parametrize("command", [
    ["identify", "--recordings", "{rec}", "--out", "{out}"],
    ["validate", "--recordings", "{rec}", "--out", "{out}", "--parameters", "{params}"],
])
def test_a_second_run_into_a_held_folder_refuses_at_once(tmp_path, broken_folder, command):
    params = seat.save(seat.modified(), tmp_path / "p.toml")
    out = tmp_path / "held"
    args = [a.format(rec=broken_folder, out=out, params=params) for a in command]
    with claimed(out):
        line = _one_line_exit_2(run_pipeline(*args), str(out), "another run", "is writing it")
    assert "process" in line and not out.exists()  # refused before writing anything


@pytest.fixture
def tiny_disk(tmp_path):
    """A 1 MB file system, and one mounted read-only (tmpfs; needs root, as CI and this machine have)."""
    mounts = {"full": tmp_path / "full", "readonly": tmp_path / "readonly"}
    for name, where in mounts.items():
        where.mkdir()
        options = "size=1m" + (",ro" if name == "readonly" else "")
        if subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)],
                          capture_output=True).returncode != 0:
            pytest.skip("cannot mount a tmpfs here (not root)")
    yield mounts
    for where in mounts.values():
        subprocess.run(["umount", str(where)], capture_output=True)


@pytest.mark.parametrize("where, fragment", [("full", "MB free on its disk; this run writes up to"),
                                             ("readonly", "cannot be written there (Read-only file system)")])
@pytest.mark.parametrize("command", ["identify", "validate", "optimise"])
def test_an_unwritable_output_is_refused_before_computing(tmp_path, tiny_disk, where, fragment, command):
    out = tiny_disk[where] / "out"
    extra = {"identify": ["--recordings", tmp_path], "validate": ["--recordings", tmp_path, "--parameters",
                                                                 seat.save(seat.modified(), tmp_path / "p.toml")],
             "optimise": ["--serial", "--grid", "3", "--parameters", "appendix-a"]}[command]
    res = run_pipeline(command, *extra, "--out", out, timeout=60)
    _one_line_exit_2(res, str(out), fragment)


def test_a_killed_campaign_leaves_the_earlier_one_whole(tmp_path):
    out = tmp_path / "rec"
    first = list(record_all(out, TRUTH, SMALL))
    before = {p.name: manifest.sha256(p) for _, p in first}
    runs = record_all(out, TRUTH, RigConfig(**{**SMALL.__dict__, "seed": 4}), overwrite=True)
    next(runs), next(runs)
    runs.close()  # killed after two recordings of the new seed
    assert {p.name: manifest.sha256(p) for p in out.glob("*.mcap")} == before
    assert manifest.problems(out) == [] and not out.with_name("rec.partial").exists()


@pytest.mark.parametrize("edit, fragment", [
    (lambda f: (f / "throttle.mcap").unlink(), "throttle.mcap is listed but missing"),
    (lambda f: shutil.copy(f / "throttle.mcap", f / "throttle_copy.mcap"), "throttle_copy.mcap is not listed"),
    (lambda f: _foreign(f / "geometry.mcap", crcs=False), "geometry.mcap has changed since"),
])
@pytest.mark.parametrize("command", ["identify", "validate"])
def test_consumers_refuse_a_folder_that_is_not_its_manifests_campaign(tmp_path, edit, fragment, command):
    folder = tmp_path / "rec"
    folder.mkdir()
    for name in ("throttle", "geometry"):
        _foreign(folder / f"{name}.mcap", crcs=True)
    manifest.write(folder, {p.name: manifest.sha256(p) for p in folder.glob("*.mcap")}, made_by="this test")
    edit(folder)
    args = ["--parameters", seat.save(seat.modified(), tmp_path / "p.toml")] if command == "validate" else []
    res = run_pipeline(command, "--recordings", folder, "--out", tmp_path / "out", *args)
    _one_line_exit_2(res, str(folder), fragment, "remove manifest.json")


@pytest.mark.parametrize("out", [".", ".."])
def test_the_current_folder_or_one_above_is_no_output_folder(tmp_path, out):
    """An output folder is replaced as a whole: the folder a user stands in, or its parent, must
    never be (one line, exit 2, nothing moved)."""
    import os
    import sys

    res = subprocess.run([sys.executable, "-m", "pipeline", "validate", "--recordings", str(tmp_path), "--out", out],
                         cwd=tmp_path, capture_output=True, text=True,
                         env=os.environ | {"PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    assert res.returncode == 2, res.stderr
    assert "the current folder or one above it" in res.stderr and "Traceback" not in res.stderr
