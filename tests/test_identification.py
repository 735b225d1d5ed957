"""Identification on the virtual rig: accuracy against the plant's truth, outputs, and failures."""

from __future__ import annotations

import hashlib
import re
import subprocess
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import recordings
import seat
from identification import air_spring, buffers, friction, stages
from identification.common import IdentificationError, RecordingSet
from identification.stage import Prior
from pipeline.identify import identify
from recordings import catalogue
from recordings.virtual_rig import RigConfig, Truth, plan, record, record_runs
from tests.bands import BAND, INFORMATIVE, NRMSE_MAX, band
from tests.conftest import run_pipeline

ROOT = Path(__file__).resolve().parents[1]
IDENTIFIED = stages.determined()
LOOSE = {"k_d1": 0.10, "k_u1": 0.10}  # the issue's tolerances: 2 %, the buffers' linear terms 10 %


def characterisation(folder: Path, truth: Truth, config: RigConfig) -> Path:
    """Every characterisation run of the virtual rig (no shaker runs: identification needs none)."""
    return record_runs(folder, truth, config)


# a second seat: every identified value of Appendix A moved by up to ±20 % (fixed, not random)
MOVED = {"delta_as": 1.1, "h0": 0.85, "delta_d": 1.15, "A_ef": 0.9, "alpha_as": 1.2, "d1": 1.12, "d2": 0.8,
         "d3": 0.9, "k_ff": 1.18, "beta": 0.88, "gamma": 1.1, "k_d1": 1.2, "k_d3": 0.85, "k_u1": 0.9,
         "k_u3": 1.15, "d_d": 1.05, "d_u": 0.97, "C": 0.82, "b": 1.16}


def moved_truth() -> seat.SeatParameters:
    """Appendix A with every parameter a registered stage determines moved by its MOVED factor."""
    p = seat.modified()
    return p.replace(**{k: getattr(p, k) * MOVED[k] for k in IDENTIFIED})


def test_every_determined_parameter_has_a_moved_value_and_the_bands_name_determined_parameters():
    assert set(MOVED) == set(IDENTIFIED)
    assert set(BAND) <= set(IDENTIFIED)
    assert set(INFORMATIVE) <= {s.name for s in stages.STAGES}


@pytest.fixture(scope="module")
def ideal_run(tmp_path_factory):
    folder = characterisation(tmp_path_factory.mktemp("ideal"), Truth.from_modified(seat.modified()),
                              RigConfig.ideal())
    out = tmp_path_factory.mktemp("out") / "identification"
    p, results, _ = identify(folder, out)
    return folder, out, p, results


@pytest.mark.parametrize("which", ["appendix_a", "moved"])
def test_effects_off_recovers_the_truth(which, ideal_run, tmp_path):
    if which == "appendix_a":
        truth, p = seat.modified(), ideal_run[2]
    else:
        truth = moved_truth()
        folder = characterisation(tmp_path / "rec", Truth.from_modified(truth), RigConfig.ideal())
        p = identify(folder, tmp_path / "out", figures=False)[0]
    for name in IDENTIFIED:
        tol = LOOSE.get(name, 0.02)
        assert getattr(p, name) == pytest.approx(getattr(truth, name), rel=tol), name
    assert p.friction_saturation == pytest.approx(truth.friction_saturation, rel=0.01)


def test_outputs_are_complete_and_read_back(ideal_run):
    folder, out, p, results = ideal_run
    assert seat.load(out / "parameters.toml") == p
    table = tomllib.loads((out / "parameters.toml").read_text())
    assert set(table["identified"]) == set(IDENTIFIED)
    for name, entry in table["identified"].items():
        assert entry["stderr"] >= 0 and entry["stage"] in {r.stage for r in results}, name
    others = set(seat.parameters.NUMERIC) - set(IDENTIFIED)
    assert set(table["not_identified"]) == others
    assert all(entry["source"] for entry in table["not_identified"].values())
    for entry in table["provenance"]["inputs"]:
        assert hashlib.sha256((folder / entry["file"]).read_bytes()).hexdigest() == entry["sha256"]
    assert table["provenance"]["package"].startswith("seat-rig ")
    report = (out / "report.md").read_text()
    for r in results:
        assert f"## {r.stage} (" in report and (out / "figures" / f"{r.stage}.png").stat().st_size > 10_000


def test_realistic_plant_within_the_stated_band_and_fits_the_informative_windows(tmp_path):
    """Effects on (noise, offsets, anti-alias, 16 bits, shear inertia): every value within the
    stated band, and the fits follow the recordings where they are informative: buffer contact,
    friction reversals, the flow curve, the pressure's relaxation, the damper's fast half."""
    folder = characterisation(tmp_path / "rec", Truth.from_modified(seat.modified()), RigConfig(seed=3))
    p, results, _ = identify(folder, tmp_path / "out", figures=False)
    truth = seat.modified()
    for name in IDENTIFIED:
        assert getattr(p, name) == pytest.approx(getattr(truth, name), rel=band(name)), name
    assert p.friction_saturation == pytest.approx(truth.friction_saturation, rel=band("F_sat"))
    goodness = {r.stage: r.goodness for r in results}
    for stage, window in INFORMATIVE.items():
        assert goodness[stage][window] < NRMSE_MAX, (stage, window)


def _cli(folder: Path, out: Path) -> subprocess.CompletedProcess[str]:
    return run_pipeline("identify", "--recordings", folder, "--out", out)


def _copy(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for f in src.glob("*.mcap"):
        (dst / f.name).write_bytes(f.read_bytes())
    return dst


def _expect_failure(folder: Path, out: Path, *fragments: str) -> None:
    res = _cli(folder, out)
    assert res.returncode == 2, res.stdout
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr
    for fragment in fragments:
        assert fragment in lines[0]
    assert not (out / "parameters.toml").exists()
    assert (out / "failed.txt").read_text().strip() in lines[0]


def test_wrong_recording_fails_naming_the_stage(ideal_run, tmp_path):
    folder = _copy(ideal_run[0], tmp_path / "rec")
    rec = recordings.read(folder / "damper_25mm.mcap")
    data = rec.data.drop(columns=["F_d"])
    data.attrs["units"] = {k: v for k, v in rec.units.items() if k != "F_d"}
    recordings.write(folder / "damper_25mm.mcap", rec.meta, data, overwrite=True)
    out = tmp_path / "out"
    out.mkdir()
    (out / "parameters.toml").write_text("# an earlier result\n")
    _expect_failure(folder, out, "stage damper", "channel 'F_d' required by a damper test is missing")
    assert (tmp_path / "out.previous" / "parameters.toml").read_text() == "# an earlier result\n"
    # found before any fit: nothing ran, so there is no report, only the one line
    assert (out / "failed.txt").exists() and not (out / "report.md").exists()


def test_a_stage_failing_midway_leaves_a_partial_report(ideal_run, tmp_path):
    """A damper force that is noise alone passes every check of the samples but carries no
    damping: the damper stage fails after geometry and air_spring have run."""
    folder = _copy(ideal_run[0], tmp_path / "rec")
    for name in ("damper_12.5mm", "damper_25mm"):
        rec = recordings.read(folder / f"{name}.mcap")
        data = rec.data.copy()
        data["F_d"] = np.random.default_rng(3).normal(0.0, 1.0, len(data))
        data.attrs["units"] = rec.units
        recordings.write(folder / f"{name}.mcap", rec.meta, data, overwrite=True)
    out = tmp_path / "out"
    _expect_failure(folder, out, "stage damper")
    # a partial report: the stages that ran before the failure, their figures, and the failure
    report = (out / "report.md").read_text()
    assert report.startswith("# Identification report (partial: a stage failed)")
    assert all(f"## {s} (" in report for s in ("geometry", "air_spring")) and "## damper (" not in report
    assert "## Failed" in report and "stage damper" in report
    assert (out / "figures" / "air_spring.png").exists() and not (out / "figures" / "damper.png").exists()
    # as a user sees it without --quiet: each stage's line with its time as it ends, then the one error
    seen = run_pipeline("identify", "--recordings", folder, "--out", tmp_path / "seen", quiet=False)
    lines = seen.stderr.strip().splitlines()
    assert seen.returncode == 2 and [ln for ln in lines if ln.startswith("error:")] == [lines[-1]]
    assert "stage damper" in lines[-1]
    stages = [m.group(1) for ln in lines if (m := re.match(r"identify: stage (\w+): \d+\.\d s \(", ln))]
    assert stages == ["geometry", "air_spring"] and not any("stages: done" in ln for ln in lines)


def test_fit_on_a_bound_fails(ideal_run, tmp_path):
    folder = _copy(ideal_run[0], tmp_path / "rec")
    for path in folder.glob("*.mcap"):  # the throttle test alone: the other stages do not run
        if path.name != "throttle.mcap":
            path.unlink()
    rec = recordings.read(folder / "throttle.mcap")
    data = rec.data.copy()
    data["mdot"] = np.where(data["p_add"] < data["p_as"], -1e-9, 0.0)  # a throttle that barely flows
    data.attrs["units"] = rec.units
    recordings.write(folder / "throttle.mcap", rec.meta, data, overwrite=True)
    _expect_failure(folder, tmp_path / "out", "stage throttle", "ended on its bound")


def test_unexcited_parameter_fails(ideal_run, tmp_path):
    folder = _copy(ideal_run[0], tmp_path / "rec")
    rec = recordings.read(folder / "geometry.mcap")
    data = rec.data.copy()
    data["z"] = 0.134  # the stroke never happened: the ratio cannot be estimated
    data["h_as"] = 0.0885 + np.random.default_rng(0).normal(0, 5e-5, len(data))
    data.attrs["units"] = rec.units
    recordings.write(folder / "geometry.mcap", rec.meta, data, overwrite=True)
    _expect_failure(folder, tmp_path / "out", "stage geometry")


def test_no_recordings_folder(tmp_path):
    _expect_failure(tmp_path / "nowhere", tmp_path / "out", "is not a folder of recordings")


# a lab's export layout for each channel: CSV column, unit, factor from SI, offset after scaling
_LAB = {"z": ("Weg [mm]", "mm", 1e3, 0.0), "F": ("Kraft [kN]", "kN", 1e-3, 0.0),
        "p_as": ("Druck [barg]", "barg", 1e-5, -1.0), "p_add": ("Behaelter [barg]", "barg", 1e-5, -1.0),
        "mdot": ("Massenstrom [g/s]", "g/s", 1e3, 0.0), "h_as": ("Balghoehe [mm]", "mm", 1e3, 0.0),
        "s_d": ("Hub [mm]", "mm", 1e3, 0.0), "v_d": ("Geschw [mm/s]", "mm/s", 1e3, 0.0),
        "F_d": ("Daempferkraft [kN]", "kN", 1e-3, 0.0)}


def test_a_seat_never_seen_through_import_csv(tmp_path):
    """Another seat's tests exported as a lab would (ms, mm, kN, bar gauge, semicolons, decimal
    commas, no protocol figures), imported with import-csv and identified."""
    truth = moved_truth().replace(d1=5000.0, gamma=1500.0)  # not the moved set the other test uses
    rec_dir = tmp_path / "imported"
    rec_dir.mkdir()
    config = RigConfig.ideal()
    for run in plan(config):
        if catalogue.KINDS[run.kind].role != catalogue.CHARACTERISATION:
            continue
        _, data = record(run, Truth.from_modified(truth), config)
        header = ["Zeit [ms]"] + [_LAB[c][0] for c in data.columns]
        rows = [";".join([f"{t * 1e3:.3f}"] + [f"{row[c] * _LAB[c][2] + _LAB[c][3]:.7g}" for c in data.columns])
                for t, row in zip(data.index, data.to_dict("records"), strict=True)]
        csv = tmp_path / f"{run.name}.csv"
        csv.write_text("\n".join([";".join(header), *rows]).replace(".", ",") + "\n", encoding="utf-8")
        args = ["import-csv", str(csv), "--test", run.kind, "--time",
                "Zeit [ms]", "--time-unit", "ms", "--decimal", ",", "--run", str(run.run), "--load", str(run.load),
                "--out", str(rec_dir / f"{run.name}.mcap")]
        for c in data.columns:
            args += ["--column", f"{_LAB[c][0]}={c}:{_LAB[c][1]}"]
        res = run_pipeline(*args)
        assert res.returncode == 0, res.stderr
    p = identify(rec_dir, tmp_path / "out", figures=False)[0]
    for name in IDENTIFIED:
        assert getattr(p, name) == pytest.approx(getattr(truth, name), rel=LOOSE.get(name, 0.02)), name


def test_a_campaign_with_fewer_tests_identifies_what_it_determines(ideal_run, tmp_path):
    """No relaxation test, one friction rate, no throttle test: α_as, the loop's shape and C, b are
    said not determined, once each, with where their values come from; nothing else is blocked."""
    folder = _copy(ideal_run[0], tmp_path / "rec")
    for name in ("air_spring_relaxation", "friction_0.1Hz", "throttle"):
        (folder / f"{name}.mcap").unlink()
    done = run_pipeline("identify", "--recordings", folder, "--out", tmp_path / "out")
    assert done.returncode == 0, done.stderr
    table = tomllib.loads((tmp_path / "out" / "parameters.toml").read_text())
    absent = {"alpha_as", "beta", "gamma", "C", "b"}
    assert set(table["identified"]) == set(IDENTIFIED) - absent
    sources = {k: v["source"] for k, v in table["not_identified"].items()}
    assert "no air_spring_relaxation recording" in sources["alpha_as"]
    assert "one rate" in sources["beta"] and "β = γ" in sources["gamma"]
    assert "no throttle recording" in sources["C"] and "no throttle recording" in sources["b"]
    p, truth = seat.load(tmp_path / "out" / "parameters.toml"), seat.modified()
    assert p.beta == p.gamma and p.friction_saturation == pytest.approx(truth.friction_saturation, rel=0.01)
    for name in set(IDENTIFIED) - absent:
        assert getattr(p, name) == pytest.approx(getattr(truth, name), rel=LOOSE.get(name, 0.02)), name
    report = (tmp_path / "out" / "report.md").read_text()
    assert report.count("**alpha_as not determined**") == 1 and "## throttle (" in report
    assert "not determined: C, b (no throttle recording" in done.stdout


def test_a_relaxation_too_coarse_for_its_time_constant_leaves_alpha_as_not_determined(tmp_path):
    """The relaxation at 1 Hz samples its thermal time constant (about 0.7 s) less than once: the
    stage says so in one line and keeps A_ef (issue 12, item 7); at 100 Hz it gives α_as."""
    truth = seat.modified()
    folder = record_runs(tmp_path / "r", Truth.from_modified(truth), RigConfig.noise_only(seed=3),
                         ("air_spring", "air_spring_relaxation"))
    fine = air_spring.identify(RecordingSet(folder), Prior(truth))
    assert fine.values["alpha_as"] == pytest.approx(truth.alpha_as, abs=1.96 * fine.stderr["alpha_as"])
    rec = recordings.read(folder / "air_spring_relaxation.mcap")
    coarse = rec.data.iloc[::100].copy()
    coarse.index = coarse.index - coarse.index[0]
    coarse.attrs["units"] = rec.units
    recordings.write(folder / "air_spring_relaxation.mcap", replace(rec.meta, sample_rate=1.0), coarse,
                     overwrite=True)
    r = air_spring.identify(RecordingSet(folder), Prior(truth))
    assert set(r.values) == {"A_ef"} and r.values["A_ef"] == fine.values["A_ef"]
    why = r.not_determined["alpha_as"][1]
    assert "samples its thermal time constant" in why and "(needed: 10) at 1 Hz" in why


def test_start_gives_the_starting_values_and_every_value_not_determined(ideal_run, tmp_path):
    """`identify --start FILE`: a lab's own set (its reservoir's drawing says 2.0 L) supplies what the
    recordings do not determine, named as its source; what they determine does not move."""
    folder = _copy(ideal_run[0], tmp_path / "rec")
    for name in ("friction_1Hz", "friction_0.1Hz", "buffers_80mm", "buffers_deep"):
        (folder / f"{name}.mcap").unlink()
    own = seat.modified().replace(V_add=2.0e-3, d1=4000.0, name="lab drawing")
    seat.save(own, tmp_path / "own.toml")
    done = run_pipeline("identify", "--recordings", folder, "--out", tmp_path / "out", "--start", tmp_path / "own.toml")
    assert done.returncode == 0, done.stderr
    table = tomllib.loads((tmp_path / "out" / "parameters.toml").read_text())
    assert table["not_identified"]["V_add"] == {"value": 2.0e-3, "source": "the starting set (lab drawing)"}
    assert table["not_identified"]["alpha_add"]["source"].startswith("Appendix A")  # unchanged by the set
    d1 = table["identified"]["d1"]  # started 33 % below the truth, it lands on it
    assert d1["value"] == pytest.approx(ideal_run[2].d1, rel=1e-6)


def test_a_stroke_that_barely_enters_the_buffers_holds_what_it_cannot_determine(tmp_path):
    """Both buffer runs enter each buffer by 1-1.3 mm only, where the cubic terms make under 2 N: the
    stage holds each term its strokes leave undetermined at the starting set's value and says so
    (issue 12, item 7), and what it reports covers the truth within ±1.96 σ."""
    truth = seat.modified()
    half = (truth.d_u - truth.d_d) / 2
    for k, enter in enumerate((0.001, 0.0013), 1):
        run = plan(RigConfig())[0].__class__(
            f"b{k}", "buffers", "conventional", 100.0, 50.0, run=k,
            figures=dict(catalogue.KINDS["buffers"].figures) | {"amplitude_m": half + enter, "frequency_hz": 4e-3})
        meta, data = record(run, Truth.from_modified(truth), RigConfig.noise_only(seed=4))
        recordings.write(tmp_path / f"b{k}.mcap", meta, data)
    r = buffers.identify(RecordingSet(tmp_path), Prior(truth))
    assert "k_d3" in r.not_determined and "the buffer strokes do not determine it" in r.not_determined["k_d3"][1]
    assert set(r.values) | set(r.not_determined) == set(buffers.NAMES)
    for name, value in r.values.items():
        assert abs(value - getattr(truth, name)) <= 1.96 * r.stderr[name], (name, value, r.stderr[name])


@pytest.mark.parametrize(("change", "message"), [
    ({"rows": 20}, "20 samples; a characterisation test needs at least 30"),
    ({"nan_at": 7}, "channel 'z' has 1 samples not finite (the first at t = 0.007 s)"),
    ({"frequency_hz": "nan"}, "frequency_hz = 'nan' is not a positive number"),
    ({"frequency_hz": "1", "fs": 30.0, "rounding_s": "0.05"},
     "sampled at 30 Hz, under 40 samples per cycle of its 1 Hz (a time column in ms read as s?)"),
    ({"fs": 1.0}, "sampled at 1 Hz: its reversals, rounded over 20 ms, hold no sample (a friction test needs at "
                  "least 50 Hz; a time column in ms read as s?)"),
    ({"frequency_hz": "0.1", "fs": 20.0}, "sampled at 20 Hz: its reversals, rounded over 20 ms, hold no sample"),
])
def test_a_recording_a_fit_cannot_use_is_one_line(tmp_path, change, message):
    """NaN samples, a 2-sample import, a stated rate of "nan", a time column in ms read as s (issue
    13's tracebacks and hang): the stage refuses in one line naming the file."""
    fs = change.get("fs", 1000.0)
    n = change.get("rows", 2000)
    z = 0.134 + 0.002 * np.sin(2 * np.pi * np.arange(n) / fs)
    if "nan_at" in change:
        z[change["nan_at"]] = np.nan
    data = pd.DataFrame({"F": np.full(n, 1050.0), "z": z, "p_as": np.full(n, 5e5)},
                        index=pd.Index(np.arange(n) / fs, name="t"))
    data.attrs["units"] = {"F": "N", "z": "m", "p_as": "Pa"}
    extra = {k: change[k] for k in ("frequency_hz", "rounding_s") if k in change}
    meta = recordings.TestMeta("friction", "conventional", 100.0, fs, extra=extra)
    recordings.write(tmp_path / "friction.mcap", meta, data)
    with pytest.raises(IdentificationError) as caught:
        RecordingSet(tmp_path).find("friction", "friction")
    assert str(caught.value).startswith(f"stage friction: {tmp_path / 'friction.mcap'}: {message}")
    if change.get("fs") == 1.0:  # the run that hung for > 300 s: refused before any fit, in seconds
        res = run_pipeline("identify", "--recordings", tmp_path, "--out", tmp_path / "out", timeout=120)
        assert res.returncode == 2 and res.stderr.count("\n") == 1 and message in res.stderr, res.stderr


def test_a_gauge_pressure_read_as_absolute_is_named_not_fitted(tmp_path):
    """A friction run whose p_as is a bar low (psig declared as psi, the new user's trial): the load
    cell and the air spring disagree by about A_ef·1 bar/δ_as = 250 N, more than friction can carry
    (3 × the saturation force); the stage says so instead of fitting a nonsense loop."""
    truth = seat.modified()
    folder = record_runs(tmp_path / "r", Truth.from_modified(truth), RigConfig.noise_only(seed=5), ("friction",))
    for path in folder.glob("*.mcap"):
        rec = recordings.read(path)
        data = rec.data.copy()
        data["p_as"] = data["p_as"] - 1.01325e5
        data.attrs["units"] = rec.units
        recordings.write(path, rec.meta, data, overwrite=True)
    with pytest.raises(IdentificationError) as caught:
        friction.identify(RecordingSet(folder), Prior(truth))
    found = re.search(r"friction run 1: the load cell's median force is \+(\d+) N", str(caught.value))
    expected = truth.A_ef * 1.01325e5 / truth.delta_as  # eq. 3 at the seat: 252 N
    assert found and abs(int(found.group(1)) - expected) < 0.05 * expected, str(caught.value)
    assert "is p_as gauge or absolute" in str(caught.value)


def test_the_contact_estimate_ignores_a_transient_in_free_travel():
    """Noise seed 5's deep buffer run starts with 21 N for 0.8 s at ride height (the friction's state
    settling): the contact points are sought outside the stroke's middle half, so d_u's start is the
    top buffer's, not ride height (which stopped make coverage)."""
    z = np.concatenate([np.full(80, 0.134), np.linspace(0.134, 0.22, 2000), np.linspace(0.22, 0.05, 4000)])
    F_b = np.where(z > 0.207, 6.39e4 * (z - 0.207), 0.0) + np.where(z < 0.061, -6.38e3 * (0.061 - z), 0.0)
    F_b = F_b - np.where(z < 0.061, 8.18e8 * (0.061 - z) ** 3, 0.0)
    F_b[:80] = 21.0
    d_d0, d_u0 = buffers.contact_points(z, F_b)
    assert d_u0 == pytest.approx(0.207, abs=0.001) and d_d0 == pytest.approx(0.061, abs=0.003)


def test_the_motion_direction_has_hysteresis_as_a_schmitt_trigger():
    """identification.suspension._direction against the sample-by-sample rule it replaced: flip
    only on a sample faster than the threshold the other way (3000 random signals, holds, zeros)."""
    from identification.suspension import _direction

    def by_sample(v, threshold):
        rising, up = np.empty(v.size, bool), bool(v[np.argmax(np.abs(v) > threshold)] > 0)
        for k, vk in enumerate(v):
            if (vk < -threshold and up) or (vk > threshold and not up):
                up = not up
            rising[k] = up
        return rising

    rng = np.random.default_rng(0)
    for i in range(3000):
        n = int(rng.integers(1, 300))
        v = rng.normal(size=n) * rng.choice([0.0, 1e-3, 1.0]) + np.sin(np.arange(n) / rng.uniform(1, 50))
        if i % 7 == 0:
            v[:] = 0.0
        threshold = 0.05 * np.max(np.abs(v)) if i % 3 else rng.uniform(0, 2)
        assert np.array_equal(_direction(v, threshold), by_sample(v, threshold)), i
