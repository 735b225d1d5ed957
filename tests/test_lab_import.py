"""A laboratory's campaign through its layout file: frames, signs, units, time bases, .mat, the
load check, all or nothing, and one-line refusals."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io

import recordings
import seat
from recordings.virtual_rig import RigConfig, Truth, plan, record
from seat import units
from tests.conftest import run_pipeline

P0 = 1.0e5
LAYOUT = """
[layout]
name = "Lab A, rig 2"
delimiter = ";"
decimal = ","
p0_pa = 1.0e5
skip_rows = 2      # a block of key-value lines
units_row = true

[columns.suspension]
"Weg" = { channel = "z", unit = "mm", frame = "change", polarity = -1 }
"Kraft" = { channel = "F", unit = "kN" }
"Druck" = { channel = "p_as", unit = "bar g" }

[columns.damper]
kraft = { channel = "F_d", unit = "kN", polarity = -1 }
weg = { channel = "s_d", unit = "mm" }
v = { channel = "v_d", unit = "mm/s" }

[[files]]
match = 'Reibung_(?P<hz>[0-9.]+)Hz_R(?P<run>\\d)\\.csv'
kind = "friction"
seat = "conventional"
load_kg = 107
load_is = "moving"
run = "{run}"
columns = "suspension"
time = { column = "Zeit", unit = "ms" }
figures = { frequency_hz = "{hz}" }

[[files]]
match = 'Daempfer_(?P<run>\\d)\\.mat'
kind = "damper"
seat = "conventional"
run = "{run}"
columns = "damper"
rate_hz = 2000
"""


def _friction_csv(data, path):
    """Time in ms, z in mm as a change from ride height read upside down, F in kN, p in bar gauge,
    decimal commas, two lines of key-value header and a units row."""
    ride = seat.modified().ride_height
    rows = ["Datum;2026-12-16", "Pruefstand;2", "Zeit;Weg;Kraft;Druck", "ms;mm;kN;bar"]
    for t, z, F, p in zip(data.index, data["z"], data["F"], data["p_as"], strict=True):
        rows.append(f"{t * 1e3:.3f};{-(z - ride) * 1e3:.6f};{F / 1e3:.7f};{(p - P0) / 1e5:.7f}".replace(".", ","))
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    """The virtual rig's friction and damper runs (ideal plant), exported as Lab A writes them;
    the damper at 2 kHz as .mat variables (force inverted, kN; stroke in mm; velocity in mm/s)."""
    root = tmp_path_factory.mktemp("lab")
    folder = root / "exports"
    folder.mkdir()
    truth, config = Truth.from_modified(seat.modified()), RigConfig.ideal()
    originals = {}
    for run in plan(config):
        if run.kind == "friction":
            _, data = record(run, truth, config)
            name = f"Reibung_{run.figures['frequency_hz']:g}Hz_R{run.run}"
            _friction_csv(data, folder / f"{name}.csv")
            originals[name] = data
        elif run.kind == "damper":
            _, data = record(run.__class__(**{**run.__dict__, "fs": 2000.0}), truth, config)
            name = f"Daempfer_{run.run}"
            scipy.io.savemat(folder / f"{name}.mat", {"kraft": -data["F_d"].to_numpy() / 1e3,
                                                       "weg": data["s_d"].to_numpy() * 1e3,
                                                       "v": data["v_d"].to_numpy() * 1e3})
            originals[name] = data
    (folder / "protokoll.txt").write_text("operator: A. N. Other\n")
    (root / "layout.toml").write_text(LAYOUT)
    return root, originals


def test_a_campaign_imports_in_one_command_and_reads_back_in_si(exports, tmp_path):
    root, originals = exports
    done = run_pipeline("import", root / "layout.toml", root / "exports", "--out", tmp_path / "rec")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert len(lines) == len(originals) + 2  # one per file (the notes skipped), and the summary
    assert "protokoll.txt: skipped" in done.stdout and "4 recordings imported, 1 files skipped" in lines[-1]
    for name, data in originals.items():
        rec = recordings.read(tmp_path / "rec" / f"{name}.mcap")
        assert rec.meta.sample_rate == pytest.approx(2000.0 if name.startswith("Daempfer") else 1000.0)
        for channel in data.columns:
            # back to the rig's SI values: the CSV's 6-7 digits are the only loss
            tol = {"z": 2e-9, "F": 2e-4, "p_as": 0.02, "F_d": 1e-9, "s_d": 1e-12, "v_d": 1e-12}[channel]
            assert np.max(np.abs(rec.data[channel].to_numpy() - data[channel].to_numpy())) < tol, (name, channel)
    friction = recordings.read(tmp_path / "rec" / "Reibung_0.1Hz_R2.mcap")
    assert friction.meta.load_mass == 100.0  # 107 kg moving mass less m_s = 7 kg (Appendix A)
    assert friction.meta.run == 2 and float(friction.meta.extra["frequency_hz"]) == 0.1
    provenance = friction.attachments["import.txt"].decode()
    assert "z <- Weg [mm] inverted, a change from ride height placed at 0.134 m" in provenance
    assert "gauge pressures made absolute with p0 = 100000.0 Pa" in provenance


def test_a_wrong_load_is_refused_naming_both_figures(exports, tmp_path):
    root, _ = exports
    (tmp_path / "layout.toml").write_text(LAYOUT.replace('load_is = "moving"', 'load_is = "seat"'))
    done = run_pipeline("import", tmp_path / "layout.toml", root / "exports", "--out", tmp_path / "rec")
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "107 kg on the seat" in done.stderr and "114.0 kg" in done.stderr and "107.0 kg" in done.stderr
    assert 'load_is = "moving"' in done.stderr
    assert not (tmp_path / "rec").exists()  # all or nothing


def test_one_bad_file_leaves_the_output_folder_as_it_was(exports, tmp_path):
    root, _ = exports
    folder = tmp_path / "exports"
    folder.mkdir()
    for f in (root / "exports").iterdir():
        (folder / f.name).write_bytes(f.read_bytes())
    text = (folder / "Reibung_1Hz_R1.csv").read_text().splitlines()
    text[100] = text[100].split(";")[0] + ";x;1;1"
    (folder / "Reibung_1Hz_R1.csv").write_text("\n".join(text) + "\n")
    out = tmp_path / "rec"
    out.mkdir()
    (out / "earlier.mcap").write_bytes(b"an earlier recording")
    done = run_pipeline("import", root / "layout.toml", folder, "--out", out)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "Reibung_1Hz_R1.csv" in done.stderr and "'Weg'" in done.stderr and "data row 97" in done.stderr
    assert sorted(p.name for p in out.iterdir()) == ["earlier.mcap"]


@pytest.mark.parametrize(("change", "message"), [
    (('channel = "z"', 'channel = "zz"'), "column 'Weg': unknown channel 'zz'"),
    (('unit = "bar g"', 'unit = "furlong"'), "column 'Druck': unknown unit 'furlong'"),
    (('unit = "bar g"', 'unit = "mm"'), "column 'Druck': unit 'mm' is not a unit of Pa"),
    (('frame = "change"', 'frame = "relative"'), "frame 'relative'"),
    (('columns = "damper"', 'columns = "daempfer"'), "columns = 'daempfer' names no [columns.<set>]"),
    (('kind = "damper"', 'kind = "shock"'), "unknown test kind 'shock'"),
    (('run = "{run}"\ncolumns = "damper"', 'run = "{lauf}"\ncolumns = "damper"'), "names group 'lauf'"),
    (('load_is = "moving"', 'load_is = "total"'), "load_is 'total'"),
    (("rate_hz = 2000", "rate_hz = -1"), "rate_hz = -1 must be a positive number"),
    (('unit = "kN", polarity = -1', 'unit = "kN", polarity = 2'), "polarity 2 must be 1 or -1"),
    (("[layout]", "[layout]\nsheet = 1"), "[layout]: unknown key 'sheet'"),
])
def test_a_mistake_in_the_layout_is_one_line_naming_it(exports, tmp_path, change, message):
    root, _ = exports
    assert change[0] in LAYOUT
    (tmp_path / "layout.toml").write_text(LAYOUT.replace(change[0], change[1], 1))
    done = run_pipeline("import", tmp_path / "layout.toml", root / "exports", "--out", tmp_path / "rec")
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert message in done.stderr and "layout.toml" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "rec").exists()


PSI = 0.45359237 * 9.80665 / 0.0254**2  # Pa: a pound-force (avoirdupois pound, g_n) per square inch


@pytest.mark.parametrize(("unit", "si", "value", "expected"), [
    ("bar g", "Pa", 1.0, 2.0e5), ("barg", "Pa", 1.0, 2.0e5), ("bar(g)", "Pa", 1.0, 2.0e5),
    ("bar abs", "Pa", 1.0, 1.0e5), ("bara", "Pa", 1.0, 1.0e5), ("kPa", "Pa", 1.0, 1.0e3),
    ("kPa(a)", "Pa", 1.0, 1.0e3), ("psi", "Pa", 1.0, PSI), ("psig", "Pa", 1.0, PSI + P0),
    ("mm/s", "m/s", 1.0, 1e-3), ("g", "m/s^2", 1.0, 9.80665), ("kN", "N", 1.0, 1e3), ("ms", "s", 1.0, 1e-3),
    ("kg/h", "kg/s", 3600.0, 1.0), ("µm", "m", 1.0, 1e-6),
])
def test_units_as_labs_write_them(unit, si, value, expected):
    assert units.array_to_si(np.array([value]), unit, si, P0)[0] == pytest.approx(expected, rel=1e-12)


def test_a_normal_volume_flow_needs_its_reference_density():
    # 60 Nl/min = 1e-3 m³/s at the reference conditions; at 0 °C and 1.01325 bar (DIN 1343) air is 1.293 kg/m³
    assert units.array_to_si(np.array([60.0]), "Nl/min", "kg/s", P0, 1.293)[0] == pytest.approx(1.293e-3)
    with pytest.raises(units.UnitError, match="reference density"):
        units.array_to_si(np.array([60.0]), "Nl/min", "kg/s", P0)


@pytest.mark.parametrize("args", [("import", "docs", "docs", "--out", "x"), ("params", "check", "docs"),
                                  ("validate", "--campaign", "docs", "--parameters", "docs", "--recordings", "docs")])
def test_a_folder_given_for_a_file_is_one_line(args, tmp_path):
    done = run_pipeline(*args)
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "Traceback" not in done.stderr, done.stderr
    assert "docs: cannot read the" in done.stderr


def test_a_change_from_ride_height_that_never_nears_zero_is_refused_with_its_median(exports, tmp_path):
    """The friction runs' z written as a height above the lower stop (about 67 mm) into a column the
    layout declares a change from ride height: it never passes ride height, so it is refused in one
    line naming the file, the column and the median, and nothing is written."""
    _, originals = exports
    folder = tmp_path / "exports"
    folder.mkdir()
    for name, data in originals.items():
        if name.startswith("Reibung"):
            above_stop = data.assign(z=2 * seat.modified().ride_height - data["z"] - seat.modified().d_d)
            _friction_csv(above_stop, folder / f"{name}.csv")  # written as -(z - ride): 67 mm and more
    (tmp_path / "layout.toml").write_text(LAYOUT)
    done = run_pipeline("import", tmp_path / "layout.toml", folder, "--out", tmp_path / "rec")
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert "'Weg' is declared a change from ride height but never comes within 1 mm of zero (median" in done.stderr
    assert "Reibung_" in done.stderr and not (tmp_path / "rec").exists()


def test_a_height_above_the_lower_stop_is_a_frame_of_its_own(exports, tmp_path):
    """z written as the height above the lower stop (0 at the stop, read the other way round) and
    declared so: it comes back as the rig's z, placed at Appendix A's d_d (0.061 m); the frame is
    refused for a channel that is not z."""
    _, originals = exports
    folder = tmp_path / "exports"
    folder.mkdir()
    p = seat.modified()
    for name, data in originals.items():
        if name.startswith("Reibung"):
            _friction_csv(data.assign(z=data["z"] + p.ride_height - p.d_d), folder / f"{name}.csv")  # Weg = d_d - z
    layout = LAYOUT.replace('frame = "change"', 'frame = "above_lower_stop"')
    (tmp_path / "layout.toml").write_text(layout)
    done = run_pipeline("import", tmp_path / "layout.toml", folder, "--out", tmp_path / "rec")
    assert done.returncode == 0, done.stderr
    for name, data in originals.items():
        if name.startswith("Reibung"):
            z = recordings.read(tmp_path / "rec" / f"{name}.mcap").data["z"].to_numpy()
            assert np.max(np.abs(z - data["z"].to_numpy())) < 2e-9, name
    (tmp_path / "bad.toml").write_text(layout.replace('"Druck" = { channel = "p_as", unit = "bar g" }',
                                                      '"Druck" = { channel = "p_as", unit = "bar g", '
                                                      'frame = "above_lower_stop" }'))
    bad = run_pipeline("import", tmp_path / "bad.toml", folder, "--out", tmp_path / "rec2")
    assert bad.returncode == 2 and "is a height of the suspension (z), not of p_as" in bad.stderr, bad.stderr
