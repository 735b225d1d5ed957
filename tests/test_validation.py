"""``make validate`` end to end on the virtual rig: Table 1, its regression and golden file, the
loads, and failures; plus the WNP calibration and the Table 1 regression on inputs of our own."""

from __future__ import annotations

import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import seat
from recordings import excitation
from recordings.virtual_rig import record_all
from tests.conftest import run_pipeline
from validation import calibration, checks
from validation.metrics import peak_to_peak, seat_factor
from validation.table1 import COLUMNS, PAPER

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "golden" / "table1.csv"
FS = 1000.0


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return run_pipeline(*args)


def test_wnp_level_gives_the_papers_71_mm():
    travel = calibration.mean_travel(excitation.WNP_RMS)
    assert travel == pytest.approx(calibration.PAPER_WNP_TRAVEL, rel=0.01)


def test_table1_regression_on_inputs_the_rig_never_used():
    p = seat.conventional()
    found = {}
    for exc in ("EM3", "EM6"):
        s, d = [], []
        for seed in (101, 102, 103):
            acc = excitation.synthesise(exc, 180.0, FS, seed)
            out = seat.simulate(p, acc, FS, 100.0)
            s.append(seat_factor(acc, out["x_ddot"].to_numpy(), FS))
            d.append(peak_to_peak(out["z"]))
        found[exc] = (float(np.mean(s)), float(np.mean(d)))
    for c in checks.table1_regression(found):
        assert c.passed, c.line()
    # and the check does fail: a SEAT 10 % off the paper's
    off = checks.table1_regression({"EM3": (PAPER["EM3"][0] * 1.1, PAPER["EM3"][1] * 1e-3)})
    assert [c.passed for c in off] == [False, True]


@pytest.fixture(scope="module")
def validated(tmp_path_factory):
    """The virtual rig's recordings (default seed), validated through the CLI as `make validate` does."""
    root = tmp_path_factory.mktemp("validate")
    for _ in record_all(root / "rec", progress=False):
        pass
    done = cli("validate", "--recordings", str(root / "rec"), "--identification", str(root / "ident"),
               "--out", str(root / "val"), "--samples", "5")
    return root, done


def test_validate_succeeds_and_writes_every_output(validated):
    root, done = validated
    assert done.returncode == 0, done.stderr
    assert "identifying first" in done.stderr
    val = root / "val"
    for name in ("table1.csv", "table1.md", "conditions.csv", "checks.txt", "report.md",
                 "figures/fig7_conventional_100kg.png", "figures/fig15_50kg.png", "figures/fig16_120kg.png",
                 "figures/time_series_conventional_100kg.png"):
        assert (val / name).stat().st_size > 0, name
    with open(val / "table1.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert tuple(table[0]) == COLUMNS
    assert [r["excitation"] for r in table] == ["WNP", "EM3", "EM6"]
    report = (val / "report.md").read_text()
    assert "95 % interval" in report and "A(8)" in report and "Damping test" in report


def test_table1_matches_the_golden_file(validated):
    root, _ = validated
    with open(root / "val" / "table1.csv", newline="") as fh:
        ours = list(csv.DictReader(fh))
    with open(GOLDEN, newline="") as fh:
        golden = list(csv.DictReader(fh))
    assert len(ours) == len(golden)
    for a, b in zip(ours, golden, strict=True):
        for k in COLUMNS[1:]:
            assert float(a[k]) == pytest.approx(float(b[k]), rel=2e-5), (
                f"{a['excitation']} {k}: {a[k]} against golden {b[k]} (if the change is intended, copy "
                "out/validation/table1.csv of `make validate` to tests/golden/table1.csv)")


def test_table1_against_the_paper(validated):
    root, _ = validated
    with open(root / "val" / "table1.csv", newline="") as fh:
        table = {r["excitation"]: {k: float(v) for k, v in r.items() if k != "excitation"} for r in csv.DictReader(fh)}
    for exc in ("EM3", "EM6"):
        assert table[exc]["seat_sim"] == pytest.approx(PAPER[exc][0], rel=0.10)
        assert table[exc]["disp_sim_mm"] == pytest.approx(PAPER[exc][1], rel=0.25)
    assert table["WNP"]["disp_sim_mm"] == pytest.approx(71.0, rel=0.10)


def test_the_loads_check_passes_as_the_paper_measured(validated):
    root, _ = validated
    lines = [ln for ln in (root / "val" / "checks.txt").read_text().splitlines() if " loads, " in ln]
    assert len(lines) == 6  # WNP and EM3: 50 kg, 120 kg, and the larger gain at 120 kg
    assert all(ln.startswith("pass") for ln in lines), lines


def test_a_failed_check_exits_1_and_names_it(validated, tmp_path):
    root, _ = validated
    rec = tmp_path / "rec"
    rec.mkdir()
    for k in (1, 2, 3):
        name = f"shaker_conventional_100kg_EM6_run{k}.mcap"
        shutil.copy(root / "rec" / name, rec / name)
    p = seat.load(root / "ident" / "parameters.toml")
    seat.save(p.replace(d1=3 * p.d1, d3=3 * p.d3), tmp_path / "stiff_damper.toml")
    done = cli("validate", "--recordings", str(rec), "--parameters", str(tmp_path / "stiff_damper.toml"),
               "--out", str(tmp_path / "val"), "--samples", "0", "--no-figures")
    assert done.returncode == 1
    assert "FAIL   identified model, SEAT, conventional 100 kg EM6" in done.stderr
    assert (tmp_path / "val" / "table1.csv").exists()


def test_bad_inputs_are_one_line_and_exit_2(validated, tmp_path):
    root, _ = validated
    missing = cli("validate", "--recordings", str(root / "rec"), "--parameters", str(tmp_path / "none.toml"),
                  "--out", str(tmp_path / "v1"))
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1 and "none.toml" in missing.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    shutil.copy(root / "rec" / "geometry.mcap", empty / "geometry.mcap")
    none = cli("validate", "--recordings", str(empty), "--parameters", str(root / "ident" / "parameters.toml"),
               "--out", str(tmp_path / "v2"))
    assert none.returncode == 2 and "no shaker recording" in none.stderr and none.stderr.count("\n") == 1
    broken = tmp_path / "broken"
    broken.mkdir()
    data = (root / "rec" / "shaker_conventional_100kg_EM6_run1.mcap").read_bytes()
    (broken / "shaker_conventional_100kg_EM6_run1.mcap").write_bytes(data[: len(data) // 2])
    cut = cli("validate", "--recordings", str(broken), "--parameters", str(root / "ident" / "parameters.toml"),
              "--out", str(tmp_path / "v3"))
    assert cut.returncode == 2 and cut.stderr.count("\n") == 1 and "shaker_conventional_100kg_EM6_run1" in cut.stderr
    assert not (tmp_path / "v3").exists()
