"""CSV import: another lab's layout in, a checked recording in SI out; every refusal in one line."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import recordings
from tests.conftest import run_pipeline

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "examples" / "friction_lab_export.csv"


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return run_pipeline("import-csv", *args)


def test_documented_example_imports(tmp_path):
    out = tmp_path / "friction.mcap"
    res = cli(str(EXAMPLE), "--test", "friction", "--time", "Zeit [ms]", "--time-unit", "ms",
              "--decimal", ",", "--column", "Weg [mm]=z:mm", "--invert", "z", "--column", "Kraft [kN]=F:kN",
              "--column", "Druck [barg]=p_as:barg", "--seat", "conventional", "--load", "100", "--out", str(out))
    assert res.returncode == 0, res.stderr
    rec = recordings.read(out)
    assert rec.meta.sample_rate == pytest.approx(200.0)
    # first data row: 0,0;-133,9325;1,04187;4,22565 → z = +0.1339325 m, F = 1041.87 N, p = 5.22565 bar abs
    first = rec.data.iloc[0]
    assert first["z"] == pytest.approx(0.1339325)
    assert first["F"] == pytest.approx(1041.87)
    assert first["p_as"] == pytest.approx(522565.0)
    assert rec.units == {"z": "m", "F": "N", "p_as": "Pa"}


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "lab.csv"
    path.write_text(text, encoding="utf-8")
    return path


SHAKER_HEAD = "time\tacc_floor_g\tdisp_floor_mm\tacc_seat_g\tstroke_mm\n"


def _shaker_rows(n=50, dt=0.002, t0=0.0):
    t = t0 + np.arange(n) * dt
    return "".join(f"{ti:.4f}\t{0.1 * np.sin(ti):.6f}\t{np.cos(ti):.4f}\t{0.05 * np.sin(ti):.6f}\t{134 + ti:.3f}\n"
                   for ti in t)


SHAKER_MAP = ["--column", "acc_floor_g=a_platform:g", "--column", "disp_floor_mm=x_platform:mm",
              "--column", "acc_seat_g=a_seat:g", "--column", "stroke_mm=z:mm", "--time", "time",
              "--excitation", "EM3"]  # a shaker run names its excitation


def test_tab_separated_shaker_export_in_g_and_mm(tmp_path):
    path = _write(tmp_path, SHAKER_HEAD + _shaker_rows())
    out = tmp_path / "s.mcap"
    res = cli(str(path), "--test", "shaker", *SHAKER_MAP, "--load", "100", "--out", str(out))
    assert res.returncode == 0, res.stderr
    rec = recordings.read(out)
    assert rec.meta.sample_rate == pytest.approx(500.0)
    t = np.arange(50) * 0.002
    np.testing.assert_allclose(rec.data["a_platform"], np.round(0.1 * np.sin(t), 6) * 9.80665, rtol=1e-12)
    np.testing.assert_allclose(rec.data["z"], np.round(134 + t, 3) * 1e-3, rtol=1e-12)
    # never overwritten unless asked
    again = cli(str(path), "--test", "shaker", *SHAKER_MAP, "--out", str(out))
    assert again.returncode == 2 and "exists already" in again.stderr


FOUR = SHAKER_MAP[:6]  # a_platform, x_platform, a_seat: the fourth mapping is the case's own


@pytest.mark.parametrize(
    ("body", "mapping", "message"),
    [
        (SHAKER_HEAD + _shaker_rows(5) + _shaker_rows(5, t0=0.008), SHAKER_MAP, "appears twice"),
        (SHAKER_HEAD + _shaker_rows(5, t0=0.02) + _shaker_rows(5), SHAKER_MAP, "time decreases"),
        (SHAKER_HEAD + _shaker_rows(5) + _shaker_rows(5, t0=0.013), SHAKER_MAP, "sampling not uniform"),
        (SHAKER_HEAD + _shaker_rows(5) + "0.0100\t0.1\tnan\t0.2\t134\n", SHAKER_MAP,
         "column 'disp_floor_mm' has 1 empty"),
        (SHAKER_HEAD + _shaker_rows(5) + "0.0100\t0.1\t\t0.2\t134\n", SHAKER_MAP,
         "column 'disp_floor_mm' has 1 empty"),
        (SHAKER_HEAD, SHAKER_MAP, "column 'acc_floor_g' is empty"),  # a header and no data: the first column read
        (SHAKER_HEAD + _shaker_rows(5), [*FOUR, "--column", "stroke_mm=z:furlong", "--time", "time"],
         "unknown unit 'furlong'"),
        (SHAKER_HEAD + _shaker_rows(5), [*FOUR, "--column", "stroke_mm=z:bar", "--time", "time"],
         "unit 'bar' is not a unit of m"),
        (SHAKER_HEAD + _shaker_rows(5), [*FOUR, "--column", "nosuch=z:mm", "--time", "time"],
         "no column 'nosuch'"),
        (SHAKER_HEAD + _shaker_rows(5), [*FOUR, "--column", "stroke_mm=zz:mm", "--time", "time"],
         "unknown channel 'zz'"),
    ],
)
def test_bad_csv_refused_in_one_line(tmp_path, body, mapping, message):
    path = _write(tmp_path, body)
    res = cli(str(path), "--test", "shaker", "--excitation", "EM3", *mapping, "--out", str(tmp_path / "x.mcap"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in res.stderr
    assert not (tmp_path / "x.mcap").exists()


def test_missing_required_channel_refused(tmp_path):
    path = _write(tmp_path, SHAKER_HEAD + _shaker_rows())
    res = cli(str(path), "--test", "shaker", "--column", "acc_floor_g=a_platform:g", "--time", "time",
              "--excitation", "EM3", "--out", str(tmp_path / "x.mcap"))
    assert res.returncode == 2
    assert "channel 'a_seat' required by a shaker test is missing" in res.stderr


def test_shaker_run_without_platform_displacement_imports(tmp_path):
    """x_platform is optional for a shaker run (catalogue: validation never reads it)."""
    path = _write(tmp_path, SHAKER_HEAD + _shaker_rows())
    res = cli(str(path), "--test", "shaker", "--column", "acc_floor_g=a_platform:g", "--column",
              "acc_seat_g=a_seat:g", "--column", "stroke_mm=z:mm", "--time", "time", "--excitation", "EM3",
              "--out", str(tmp_path / "x.mcap"))
    assert res.returncode == 0, res.stderr
    rec = recordings.read(tmp_path / "x.mcap")
    assert set(rec.data.columns) == {"a_platform", "a_seat", "z"}


GEOMETRY = "".join(f"{k * 0.01:.2f};{-30 + 0.5 * k:.3f};{(-30 + 0.5 * k) / 2.88:.4f};{(-30 + 0.5 * k) / 3.13:.4f}\n"
                   for k in range(121))
GEOMETRY_HEAD = "Messung 7\nt;Weg;Balg;Hub\ns;mm;mm;mm\n"


def test_a_relative_air_spring_height_is_refused_unless_declared_a_change(tmp_path):
    """h_as exported as a change from ride height reads negative: without --change it is refused
    in one line naming the channel and the likely cause; with it, it is placed and marked so."""
    path = _write(tmp_path, GEOMETRY_HEAD + GEOMETRY)
    args = [str(path), "--test", "geometry", "--skip-rows", "1", "--units-row", "--column", "Weg=z:mm",
            "--column", "Balg=h_as:mm", "--column", "Hub=s_d:mm", "--change", "z"]
    res = cli(*args, "--out", str(tmp_path / "bad.mcap"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "channel 'h_as' reads down to -0.0104167 m" in res.stderr and "--change h_as" in res.stderr
    assert not (tmp_path / "bad.mcap").exists()
    res = cli(*args, "--change", "h_as", "--origin", "h_as=0.09", "--scale", "Hub=1", "--out", str(tmp_path / "g.mcap"))
    assert res.returncode == 2 and "--scale names channel 'Hub', which is not mapped" in res.stderr
    res = cli(*args, "--change", "h_as", "--origin", "h_as=0.09", "--scale", "s_d=2", "--offset", "s_d=1",
              "--out", str(tmp_path / "g.mcap"))
    assert res.returncode == 0, res.stderr
    rec = recordings.read(tmp_path / "g.mcap")
    assert rec.meta.extra["frame_h_as"] == "change from ride height" and "frame_s_d" not in rec.meta.extra
    assert rec.data["h_as"].iloc[0] == pytest.approx(0.09 - 0.030 / 2.88, abs=1e-7)
    assert rec.data["z"].iloc[0] == pytest.approx(0.134 - 0.030)  # Appendix A's ride height, the default origin
    assert rec.data["s_d"].iloc[0] == pytest.approx((2 * -30 / 3.13 + 1) * 1e-3, abs=2e-7)  # (2 r + 1) mm
    assert rec.meta.sample_rate == pytest.approx(100.0)


def test_a_shaker_run_names_its_excitation(tmp_path):
    path = _write(tmp_path, SHAKER_HEAD + _shaker_rows())
    res = cli(str(path), "--test", "shaker", *SHAKER_MAP[:-2], "--out", str(tmp_path / "x.mcap"))
    assert res.returncode == 2 and "a shaker run needs its excitation (--excitation EM3" in res.stderr


@pytest.mark.parametrize(("option", "message"), [
    (["--decimal", ""], "decimal = '' must be one character"),
    (["--p0", "nan"], "p0_pa = nan is not a valid float"),
    (["--tolerance", "nan"], "tolerance = nan is not a valid float"),
    (["--load", "-100"], "load_kg = -100 is negative"),
    (["--load", "inf"], "load_kg = inf is not a finite number"),
    (["--out", "."], ": is a folder; --out names the recording (.mcap) to write"),
])
def test_a_bad_option_is_one_line(tmp_path, option, message):
    """Options a careful user can get wrong (issue 13's list): one line, exit 2, nothing written."""
    args = [str(EXAMPLE), "--test", "friction", "--time", "Zeit [ms]", "--time-unit", "ms", "--decimal", ",",
            "--column", "Weg [mm]=z:mm", "--column", "Kraft [kN]=F:kN", "--column", "Druck [barg]=p_as:barg",
            "--out", str(tmp_path / "x.mcap"), *option]
    res = cli(*args)
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "Traceback" not in res.stderr, res.stderr
    assert message in res.stderr
    assert not (tmp_path / "x.mcap").exists()


def test_bounded_fuzz_of_the_import_never_crashes_or_hangs(tmp_path):
    """140 mutations (seed fixed) of the documented export through import-csv: each one a one-line
    refusal or an import; never another exception, never a hang (``make fuzz`` runs 1,000)."""
    from bench import fuzz

    table = fuzz.csv_run(140, 20261216, tmp_path)
    total = {o: sum(c[o] for c in table.values()) for o in fuzz.CSV_OUTCOMES}
    assert total["CRASH"] == 0 and total["HANG"] == 0, fuzz.format_table(table, fuzz.CSV_OUTCOMES)
    assert total["refused"] + total["accepted"] == 140


def test_a_recording_not_named_mcap_is_refused(tmp_path):
    """A folder's manifest lists *.mcap files: a recording named otherwise would never be found."""
    res = cli(str(EXAMPLE), "--test", "friction", "--time", "Zeit [ms]", "--time-unit", "ms", "--decimal", ",",
              "--column", "Weg [mm]=z:mm", "--column", "Kraft [kN]=F:kN", "--column", "Druck [barg]=p_as:barg",
              "--load", "100", "--out", str(tmp_path / "run.MCAP"))
    assert res.returncode == 2 and "a recording's name ends in .mcap" in res.stderr and res.stderr.count("\n") == 1
