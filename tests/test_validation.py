"""``make validate`` end to end on the virtual rig: Table 1, its regression and golden file, the
loads, and failures; plus the WNP calibration and the Table 1 regression on inputs of our own."""

from __future__ import annotations

import csv
import json
import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import recordings
import seat
from identification import refinement
from pipeline.validate import OUTPUTS, REFINED, run, write
from pipeline.validation_figures import figures
from recordings import campaign, catalogue, excitation
from recordings.virtual_rig import RigConfig, Truth, plan, record_all, record_runs
from tests.conftest import run_pipeline
from validation import calibration, checks
from validation.metrics import peak_to_peak, seat_factor
from validation.table1 import COLUMNS, PAPER, Condition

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
    verdicts = checks.table1_regression(found)
    assert [c.name for c in verdicts if not c.applicable] == ["Table 1 WNP regression"]  # no WNP runs given
    for c in verdicts:
        assert c.passed or not c.applicable, c.line()
    # and the check does fail: a SEAT 10 % off the paper's
    off = checks.table1_regression({"EM3": (PAPER["EM3"][0] * 1.1, PAPER["EM3"][1] * 1e-3)})
    assert [c.passed for c in off if c.applicable] == [False, True]


# a laboratory's acceptance limits as a user writes them (validation/limits.py); WNP left unset
LIMITS = """source = "the test lab's procedure <QA-7> | rev. \\"B\\""
coherence_min = 0.8
[seat]
EM3 = 1.0
EM6 = 1.0
[damping]
peak = 2.0
"""


@pytest.fixture(scope="module")
def validated(tmp_path_factory):
    """The virtual rig's recordings (default seed), validated through the CLI as `make validate` does,
    with a limits file."""
    root = tmp_path_factory.mktemp("validate")
    for _ in record_all(root / "rec"):
        pass
    (root / "limits.toml").write_text(LIMITS, encoding="utf-8")
    done = run_pipeline("validate", "--recordings", str(root / "rec"), "--identification", str(root / "ident"),
                        "--out", str(root / "val"), "--samples", "5", "--limits", str(root / "limits.toml"),
                        quiet=False)  # as a user sees it: with progress
    return root, done


def test_validate_reports_its_progress(validated):
    """The runs and the draws counted as they go, each step's time when it ends (the issue's 11-30 s
    of silence); the counts are the paper's campaign's: 2 seats x 3 loads x 3 excitations x 3 runs,
    and 5 draws at each of the reference condition's 3 excitations."""
    _, done = validated
    runs = len(campaign.PAPER.seats) * len(campaign.PAPER.loads) * len(campaign.PAPER.excitations) \
        * campaign.PAPER.runs_per_condition
    assert runs == 54
    for line in (r"validate: stage friction: \d+\.\d s \(k_ff, beta, gamma\)",  # identifying first
                 rf"validate: shaker runs: done \({runs}/{runs}, \d+\.\d s\)",
                 r"validate: uncertainty: parameter draws: done \(15/15, \d+\.\d s\)",
                 r"validate: figures: done \(\d+\.\d s\)"):
        assert re.search(f"^{line}$", done.stderr, re.M), line


def test_validate_succeeds_and_writes_every_output(validated):
    root, done = validated
    assert done.returncode == 0, done.stderr
    assert "identifying first" in done.stderr
    val = root / "val"
    drawn = [name for name, _, _ in figures(campaign.PAPER)]
    # the paper's campaign: Fig. 7 and the excerpts at its reference condition, Figs. 15-16 at 50 and 120 kg
    assert drawn == ["fig7_conventional_100kg.png", "time_series_conventional_100kg.png", "fig15_50kg.png",
                     "fig16_120kg.png"]
    for name in [*OUTPUTS, *(f"figures/{f}" for f in drawn)]:
        assert (val / name).stat().st_size > 0, name
    assert f"{val}: {', '.join(OUTPUTS)}, summary.json, {REFINED}, figures/" in done.stdout
    for name in ("report.html", "summary.json"):  # the campaign's, beside the validation's folder
        assert (root / name).stat().st_size > 0, name
    with open(val / "table1.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert tuple(table[0]) == COLUMNS
    assert [r["excitation"] for r in table] == ["WNP", "EM3", "EM6"]
    report = (val / "report.md").read_text()
    assert "95 % interval" in report and "A(8)" in report and "Damping test" in report
    assert "## Refinement on the shaker runs' training split" in report and "## Held out" in report


def test_the_refined_set_is_a_parameter_file_and_recovers_the_rigs_inertia(validated):
    """Issue 14 item 7 on the identified (not the true) component set: the virtual rig's plant
    moves 4 kg of shear mechanism with z, (M + m_sh) z'' = ΣF - M g - M a_s."""
    root, _ = validated
    refined = seat.load(root / "val" / REFINED)
    assert refined.m_sh == pytest.approx(RigConfig().shear_inertia, rel=0.20)
    component = seat.load(root / "ident" / "parameters.toml")
    assert component.m_sh == 0.0
    done = cli("params", "check", str(root / "val" / REFINED))
    assert done.returncode == 0, done.stderr
    checks_txt = (root / "val" / "checks.txt").read_text()
    assert "pass   refined model, mean SEAT error over 15 held-out conditions" in checks_txt
    assert "pass   refinement, m_sh (no stage identifies it): within 3 σ of its assumption: 0 (assumption" in checks_txt
    # validated again, the refined file starts from the refined values with their σ, not from the assumptions
    table = tomllib.loads((root / "val" / REFINED).read_text())
    assert table["identified"]["m_sh"]["stage"] == "refinement" and "m_sh" not in table["not_identified"]
    # the pivot damping this plant does not have: chosen, and found within 3 of its σ of 0
    assert table["identified"]["d_p"]["stage"] == "refinement"
    assert table["identified"]["d_p"]["value"] <= 3 * table["identified"]["d_p"]["stderr"]
    again = refinement.refine(root / "val" / REFINED, refinement.training_runs(
        sorted((root / "rec").glob("shaker_*.mcap")), "conventional", 100.0))
    assert again.priors["m_sh"].source == "component stage refinement"
    assert abs(again.refined.m_sh - refined.m_sh) <= table["identified"]["m_sh"]["stderr"]


def test_no_refine_validates_the_component_set_and_its_offset_fails(validated, tmp_path):
    """The component-only model's SEAT is above the measurement in every condition (the 4 kg the
    model omits): nothing was fitted on the shaker runs, so all 18 are judged, and the held-out
    mean and sign checks must fail it."""
    root, _ = validated
    done = cli("validate", "--recordings", str(root / "rec"), "--identification", str(root / "ident"),
               "--out", str(tmp_path / "val"), "--samples", "0", "--no-figures", "--no-refine")
    assert done.returncode == 1
    assert "FAIL   component-only model, mean SEAT error over 18 held-out conditions" in done.stderr
    assert "FAIL   component-only model, sign balance of the held-out SEAT errors: 18 above" in done.stderr
    checks = (tmp_path / "val" / "checks.txt").read_text()
    assert "report split: no refinement: every shaker run is judged" in checks
    assert not (tmp_path / "val" / REFINED).exists()


def test_every_shaker_run_sits_in_the_characterisation_tests_frame(validated):
    """The virtual rig levels each run at the ride height the buffer tests give: every condition's
    "ride height" check passes (measured z's median within the levelling's ±5 mm of the
    simulation's, levelled at the identified ride height)."""
    root, _ = validated
    found = json.loads((root / "val" / "summary.json").read_text(encoding="utf-8"))["checks"]
    ride = [c for c in found if c["name"].startswith("ride height, ")]
    assert len(ride) == 18 and all(c["status"] == "pass" for c in ride), [c for c in ride if c["status"] != "pass"]


def test_a_shaker_run_in_another_frame_fails_naming_it():
    """A run whose z was placed 12 mm off (another origin for its change from ride height) fails the
    condition's ride-height check, naming the run and the offset; a condition whose runs sit 1 and
    2 mm off passes; runs that give z as a change from ride height are not judged."""
    from types import SimpleNamespace

    z = np.sin(np.linspace(0.0, 60.0, 3000)) * 0.02 + 0.134

    def run(name, shift):
        return SimpleNamespace(path=Path(name), signals={"z": z + shift, "z_sim": z}, meta=SimpleNamespace(extra={}))

    good, bad = (Condition("conventional", 100.0, "EM3", (run("r1.mcap", 0.001), run("r2.mcap", shift)))
                 for shift in (0.002, 0.012))
    ok, off = checks.ride_height([good, bad])
    assert ok.status == "pass" and "+2.0 mm (r2.mcap)" in ok.detail
    assert off.status == "FAIL" and "+12.0 mm (r2.mcap; is its z in the characterisation tests' frame?)" in off.detail
    changed = run("r3.mcap", 0.012)
    changed.meta.extra[catalogue.frame_key("z")] = catalogue.CHANGE
    (skipped,) = checks.ride_height([Condition("conventional", 100.0, "EM3", (changed,))])
    assert not skipped.applicable and "change from ride height" in skipped.detail


def test_table1_matches_the_golden_file(validated):
    root, _ = validated
    with open(root / "val" / "table1.csv", newline="") as fh:
        ours = list(csv.DictReader(fh))
    with open(GOLDEN, newline="") as fh:
        golden = list(csv.DictReader(fh))
    assert len(ours) == len(golden)
    for a, b in zip(ours, golden, strict=True):
        for k in COLUMNS[1:]:
            # an error column is |sim - meas|/meas of two columns pinned to 2e-5: near 0 (the refined
            # model's) it is pinned absolutely, to the 2·2e-5 = 0.004 percentage points they allow
            tol = {"abs": 100 * 2 * 2e-5} if k.endswith("_err_pct") else {"rel": 2e-5}
            assert float(a[k]) == pytest.approx(float(b[k]), **tol), (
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
    for load in (100, 50):
        for k in (1, 2, 3):
            name = f"shaker_conventional_{load}kg_EM6_run{k}.mcap"
            shutil.copy(root / "rec" / name, rec / name)
    p = seat.load(root / "ident" / "parameters.toml")
    seat.save(p.replace(d1=3 * p.d1, d3=3 * p.d3), tmp_path / "stiff_damper.toml")
    done = cli("validate", "--recordings", str(rec), "--parameters", str(tmp_path / "stiff_damper.toml"),
               "--out", str(tmp_path / "val"), "--samples", "0", "--no-figures", "--no-refine")
    assert done.returncode == 1
    assert "FAIL   component-only model, travel, conventional 50 kg EM6 (held out)" in done.stderr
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
    (tmp_path / "limits.toml").write_text("[seat]\nEM3 = -1\n", encoding="utf-8")
    limits = cli("validate", "--recordings", str(root / "rec"), "--parameters", str(root / "ident" / "parameters.toml"),
                 "--out", str(tmp_path / "v4"), "--limits", str(tmp_path / "limits.toml"))
    assert limits.returncode == 2 and limits.stderr.count("\n") == 1
    assert f"{tmp_path / 'limits.toml'}: [seat] EM3 must be a positive number, got -1" in limits.stderr
    assert not (tmp_path / "v4").exists() and not (tmp_path / "report.html").exists()


LAB_CAMPAIGN = """
[campaign]
name = "lab"
seats = ["conventional", "modified"]
loads_kg = [80.0]
excitations = ["EM3"]
runs_per_condition = 3
shaker_duration_s = 30.0
shaker_fs_hz = 500.0

[reference]
seat = "modified"
load_kg = 80.0

[comparison]
baseline = "conventional"
candidate = "modified"
loads_kg = [80.0]
excitations = ["EM3"]
band_hz = [0.5, 3.0]
"""


def test_a_campaign_with_other_loads_needs_no_code(tmp_path):
    """A lab's campaign (one load of 80 kg, EM3 only, 500 Hz, its own comparison band) from its file:
    the rig plays it, and Table 1, the loads check and the figures follow it."""
    (tmp_path / "lab.toml").write_text(LAB_CAMPAIGN)
    lab = campaign.load(tmp_path / "lab.toml")
    config = RigConfig.for_campaign(lab, seed=4)
    shaker = [r for r in plan(config) if r.kind == "shaker"]
    assert {(r.seat, r.load, r.excitation, r.fs) for r in shaker} == {("conventional", 80.0, "EM3", 500.0),
                                                                        ("modified", 80.0, "EM3", 500.0)}
    assert len(shaker) == 6
    rec = record_runs(tmp_path / "rec", Truth.from_modified(seat.modified()), config, ("shaker",))
    seat.save(seat.modified(), tmp_path / "p.toml")
    v = run(rec, tmp_path / "p.toml", samples=0, campaign=lab)
    assert [r["excitation"] for r in v.table] == ["EM3"]  # Table 1 at the lab's reference: modified, 80 kg
    loads = [c for c in v.checks if c.name.startswith("loads, ")]
    assert [c.name for c in loads] == ["loads, EM3 80 kg: modified transmits less below 3 Hz"]
    assert "0.5-3 Hz" in loads[0].detail
    out = write(v, rec, tmp_path / "p.toml", tmp_path / "val")
    for name in ("fig7_modified_80kg.png", "time_series_modified_80kg.png", "fig15_80kg.png"):
        assert (out / "figures" / name).stat().st_size > 0, name
    report = (out / "report.md").read_text()
    assert "## Table 1 (modified seat, 80 kg)" in report and "figures/fig15_80kg.png" in report
    assert "50 kg" not in report and "120 kg" not in report


def test_a_labs_campaign_at_the_papers_condition_gets_none_of_the_papers_figures(tmp_path):
    """A lab's one-condition campaign (one seat, one load, one excitation, three runs) whose
    reference happens to be the paper's (conventional, 100 kg), on a seat the suite was not tuned
    to: its Table 1 has its own condition and no paper column, no regression on the Appendix A
    seat, no reproduction; there being no held-out condition, the refinement trains on run 1 and
    runs 2 and 3 are judged, and the split says so. The paper's own campaign file says it is the
    paper's."""
    from tests.test_honest_uncertainty import moved_seat
    text = (LAB_CAMPAIGN.replace('seats = ["conventional", "modified"]', 'seats = ["conventional"]')
            .replace("shaker_duration_s = 30.0", "shaker_duration_s = 80.0")
            .replace("loads_kg = [80.0]\n", "loads_kg = [100.0]\n", 1)
            .replace('seat = "modified"', 'seat = "conventional"').replace("load_kg = 80.0", "load_kg = 100.0"))
    text = text[:text.index("[comparison]")]
    lab = campaign.parse(__import__("tomllib").loads(text), "lab")
    assert campaign.PAPER.paper and not lab.paper
    assert (lab.reference.seat, lab.reference.load) == ("conventional", 100.0)
    truth = moved_seat(0.5)
    rec = record_runs(tmp_path / "rec", Truth.from_modified(truth), RigConfig.for_campaign(lab, seed=6), ("shaker",))
    seat.save(truth, tmp_path / "p.toml")
    v = run(rec, tmp_path / "p.toml", samples=0, campaign=lab)
    assert v.refinement is not None and [p.name for p in v.training] == ["shaker_conventional_100kg_EM3_run1.mcap"]
    split = next(c for c in v.checks if c.name == "split")
    assert split.detail.startswith("held-out runs within the conditions")
    verdict = [c for c in v.checks if c.name.endswith("mean SEAT error over 1 held-out conditions' held-out runs")]
    assert len(verdict) == 1 and verdict[0].status in ("pass", "FAIL")
    assert [r["excitation"] for r in v.table] == ["EM3"]
    assert all(r["paper_seat_sim"] == "" and r["paper_disp_sim_mm"] == "" for r in v.table)
    assert not [c.name for c in v.checks if "regression" in c.name or "reproduced" in c.name]
    assert v.reproduction is None
    out = write(v, rec, tmp_path / "p.toml", tmp_path / "val")
    assert "paper:" not in (out / "table1.md").read_text()
    assert __import__("json").loads((out / "summary.json").read_text())["paper"] is None
    with pytest.raises(campaign.RecordingError, match="paper must be true"):
        campaign.parse(__import__("tomllib").loads(text.replace('name = "lab', 'paper = "yes"\nname = "lab')), "lab")


@pytest.mark.parametrize(("text", "message"), [
    ("[campaign]\nname = 'x'", "runs_per_condition must be a whole number"),
    (LAB_CAMPAIGN.replace("loads_kg = [80.0]", "loads_kg = []", 1), "loads_kg must be a non-empty list"),
    (LAB_CAMPAIGN.replace("band_hz = [0.5, 3.0]", "band_hz = [3.0, 0.5]"), "band_hz must be [low, high]"),
    (LAB_CAMPAIGN.replace("load_kg = 80.0", "load_kg = -1"), "[reference]: load_kg must be a positive number"),
    (LAB_CAMPAIGN + "[extra]\n", "unknown section [extra]"),
    ("[campaign", "not valid TOML"),
])
def test_a_bad_campaign_file_is_one_line_naming_the_entry(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    done = cli("validate", "--recordings", str(tmp_path), "--parameters", str(tmp_path / "none.toml"),
               "--campaign", str(path), "--out", str(tmp_path / "v"))
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert message in done.stderr and "bad.toml" in done.stderr


def test_recordings_without_a_campaign_file_make_their_own_and_conditions_not_run_are_not_failures(tmp_path):
    """A lab's shaker runs at 80 kg only, validated without --campaign: Table 1, Fig. 7 and the loads
    check follow the conditions recorded; the paper's regression is not made (not the paper's
    campaign), the loads at 50 and 120 kg are n/a with the reason, not failures; exit 0."""
    lab = campaign.parse(__import__("tomllib").loads(LAB_CAMPAIGN.replace("shaker_duration_s = 30.0",
                                                                          "shaker_duration_s = 60.0")), "lab")
    rec = record_runs(tmp_path / "rec", Truth.from_modified(seat.modified()), RigConfig.for_campaign(lab, seed=5),
                      ("shaker",))
    seat.save(seat.modified(), tmp_path / "p.toml")
    done = cli("validate", "--recordings", str(rec), "--parameters", str(tmp_path / "p.toml"), "--samples", "0",
               "--out", str(tmp_path / "val"))
    assert done.returncode == 0, done.stderr
    checks_txt = (tmp_path / "val" / "checks.txt").read_text()
    assert "regression" not in checks_txt  # a lab's campaign: none of the paper's Table 1 in its checks
    assert "FAIL" not in checks_txt and "pass   loads, EM3 80 kg: modified transmits less below 4 Hz" in checks_txt
    assert (tmp_path / "val" / "figures" / "fig7_conventional_80kg.png").exists()
    assert "not applicable" in done.stdout


OWN_WNP = (LAB_CAMPAIGN.replace('excitations = ["EM3"]', 'excitations = ["WNP_lab"]')
           .replace("shaker_duration_s = 30.0", "shaker_duration_s = 90.0") + """
[excitations.WNP_lab]
like = "WNP"
rms = 2.0
band_hz = [1.0, 12.5]
""")


def test_a_campaign_declares_its_own_excitation_and_conformance_follows_it(tmp_path):
    """A lab's WNP at 2.0 m/s² over 1-12.5 Hz (the paper's is calibrated to 2.745 m/s² over
    0.89-17.78 Hz): the rig plays it, the input class check is made against what was declared and
    passes, and exposure uses the declared spectrum."""
    (tmp_path / "lab.toml").write_text(OWN_WNP)
    lab = campaign.load(tmp_path / "lab.toml")
    declared = lab.classes["WNP_lab"]
    assert declared.rms == 2.0 and declared.band == (1.0, 12.5)
    rec = record_runs(tmp_path / "rec", Truth.from_modified(seat.modified()), RigConfig.for_campaign(lab, seed=6),
                      ("shaker",))
    seat.save(seat.modified(), tmp_path / "p.toml")
    v = run(rec, tmp_path / "p.toml", samples=0, campaign=lab)
    classes = [c for c in v.checks if c.name.startswith("input class")]
    assert len(classes) == 2 and all(c.passed for c in classes), [c.line() for c in classes]
    # the same runs against the paper's WNP level would not conform: the declaration is what is checked
    from recordings.excitation import CLASSES, band_rms
    a_p = v.runs[0].signals["a_platform"]
    assert band_rms(a_p, 500.0, declared.band) == pytest.approx(2.0, rel=0.05)
    assert abs(band_rms(a_p, 500.0, CLASSES["WNP"].band) / CLASSES["WNP"].rms - 1) > 0.05
    from pipeline.validate import intended_a_w
    assert intended_a_w("WNP_lab", lab.input_classes) < intended_a_w("WNP")


def test_an_undeclared_excitation_in_a_campaign_is_one_line(tmp_path):
    path = tmp_path / "lab.toml"
    path.write_text(LAB_CAMPAIGN.replace('excitations = ["EM3"]\nruns_per_condition',
                                         'excitations = ["WNP_lab"]\nruns_per_condition'))
    done = cli("validate", "--recordings", str(tmp_path), "--parameters", str(tmp_path / "none.toml"),
               "--campaign", str(path), "--out", str(tmp_path / "v"))
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "excitation 'WNP_lab' is neither a class of ISO 7096 nor the paper's WNP; declare it as " \
           "[excitations.WNP_lab]" in done.stderr


@pytest.mark.parametrize(("channel", "value", "message"), [
    ("a_seat", np.nan, "channel 'a_seat' has 1 samples not finite"),
    ("z", np.inf, "channel 'z' has 1 samples not finite"),
    ("a_seat", 1e300, "channel 'a_seat' reads 1e+300 m/s^2, beyond any seat test's (500 m/s^2)"),
])
def test_a_shaker_run_with_impossible_samples_is_refused_not_published(tmp_path, channel, value, message):
    """NaN, inf or 1e300 in a shaker run (issue 13): one line naming the file and the channel, exit 2,
    no table1.csv with nan in it."""
    rec_dir = record_runs(tmp_path / "rec", Truth.from_modified(seat.modified()),
                          RigConfig.for_campaign(campaign.parse(tomllib.loads(
                              LAB_CAMPAIGN.replace("shaker_duration_s = 30.0", "shaker_duration_s = 20.0")), "lab"),
                              seed=7), ("shaker",))
    path = sorted(rec_dir.glob("*.mcap"))[0]
    rec = recordings.read(path)
    data = rec.data.copy()
    data.iloc[100, data.columns.get_loc(channel)] = value
    data.attrs["units"] = rec.units
    recordings.write(path, rec.meta, data, overwrite=True)
    seat.save(seat.modified(), tmp_path / "p.toml")
    done = cli("validate", "--recordings", str(rec_dir), "--parameters", str(tmp_path / "p.toml"), "--samples", "0",
               "--out", str(tmp_path / "val"))
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert f"{path}: {message}" in done.stderr
    assert not (tmp_path / "val" / "table1.csv").exists()


# --- the campaign's report.html and summary.json (issue 15) ------------------------------------


def _checks_txt_statuses(val: Path) -> list[str]:
    """The first word of each line of checks.txt (the human summary), read independently of the JSON."""
    return [line.split()[0] for line in (val / "checks.txt").read_text(encoding="utf-8").splitlines() if line]


def test_summary_json_round_trips_and_agrees_with_the_human_summary(validated):
    from pipeline import summary as S
    from seat.parameters import NUMERIC

    root, done = validated
    assert done.returncode == 0, done.stderr
    text = (root / "val" / "summary.json").read_text(encoding="utf-8")
    s = S.from_json(text)
    assert S.to_json(s) == text  # read back into the schema's objects and written again: the same bytes
    top = S.read(root / "summary.json")
    assert top.figures and all(f.file.startswith("val/") or f.file.startswith("ident/") for f in top.figures)
    assert [f.file.split("/")[-1] for f in top.figures] == [f.file.split("/")[-1] for f in s.figures]
    # every check, with the status checks.txt prints, and a limit and its source wherever there is a verdict
    assert [c.status for c in s.checks] == _checks_txt_statuses(root / "val")
    assert s.counts == {k: [c.status for c in s.checks].count(k) for k in ("pass", "FAIL", "gap", "n/a", "report")}
    judged = [c for c in s.checks if c.status in ("pass", "FAIL", "gap")]
    assert judged and all(c.limit and c.source for c in judged), [c.name for c in judged if not c.limit or not c.source]
    # the paper's Table 1 from stated assumptions: its six figures, each gap's cause stated
    assert s.paper is not None and [r.figure for r in s.paper.figures] == [
        f"{e} {q}" for e in ("WNP", "EM3", "EM6") for q in ("SEAT", "travel")]
    assert all((r.status == "gap") == (r.gap is not None) for r in s.paper.figures)
    assert {a.name for a in s.paper.assumptions} == {"WNP lp_hz", "WNP rms", "conventional δ_d"}
    # every parameter with its SI unit, and its display unit's conversion (1 L/(s bar) = 1e-8 m³/(s Pa))
    assert [p.name for p in s.parameters] == list(NUMERIC)
    C = next(p for p in s.parameters if p.name == "C")
    assert (C.unit, C.display_unit) == ("m^3/(s Pa)", "L/(s bar)")
    assert float(C.display_value) == pytest.approx(C.value * 1e8, rel=1e-3)
    assert float(C.display_stderr) == pytest.approx(C.stderr * 1e8, rel=0.05)
    assumed = [p for p in s.parameters if p.stderr is None]
    assert assumed and all(p.display_stderr is None and p.source for p in assumed)
    # each condition's runs are the recordings of that condition (the file names say which)
    for c in s.conditions:
        assert len(c.runs) == 3 and all(f"_{c.seat}_{c.load_kg:g}kg_{c.excitation}_run" in r.file for r in c.runs)
        assert c.seat_measured == pytest.approx(np.mean([r.seat_measured for r in c.runs]), rel=1e-12)
    # the limits file's verdicts: SEAT against the class's limit where it sets one, n/a where not
    limits = {"EM3": 1.0, "EM6": 1.0}
    for c in s.conditions:
        want = "n/a" if c.excitation not in limits else ("pass" if c.seat_measured <= limits[c.excitation] else "FAIL")
        assert c.seat_status == want
    assert [d.status for d in s.damping] == ["pass" if d.peak_measured <= 2.0 else "FAIL" for d in s.damping]
    assert s.test_sheet.limits_source == 'the test lab\'s procedure <QA-7> | rev. "B"'
    assert len(s.provenance.inputs) == len(list((root / "rec").glob("shaker_*.mcap"))) + 2 + 3  # + damping, files


def test_a_summary_of_another_shape_is_refused_naming_the_field(validated):
    import json

    from pipeline import summary as S

    root, _ = validated
    data = json.loads((root / "val" / "summary.json").read_text(encoding="utf-8"))
    del data["conditions"][0]["seat_limit"]
    with pytest.raises(S.SummaryError, match=r"conditions\[0\]: missing field 'seat_limit'"):
        S.from_json(json.dumps(data))
    data = json.loads((root / "val" / "summary.json").read_text(encoding="utf-8"))
    data["parameters"][2]["value"] = "big"
    with pytest.raises(S.SummaryError, match=r"parameters\[2\]\.value: expected a number"):
        S.from_json(json.dumps(data))
    with pytest.raises(S.SummaryError, match="not a summary of schema"):
        S.from_json(json.dumps({"schema": "other/1"}))


def _cells(line: str) -> int:
    """Cells of a Markdown table row: the pipes not escaped by a backslash, less one."""
    return len([k for k, ch in enumerate(line) if ch == "|" and (k == 0 or line[k - 1] != "\\")]) - 1


def test_every_markdown_table_has_as_many_cells_in_each_row_as_in_its_header(validated):
    root, _ = validated
    for name in ("val/report.md", "val/table1.md", "ident/report.md"):
        lines = (root / name).read_text(encoding="utf-8").splitlines()
        in_fence = False
        for k, line in enumerate(lines):
            in_fence ^= line.startswith("```")
            if not in_fence and line.startswith("|---"):
                header = _cells(lines[k - 1])
                assert _cells(line) == header, f"{name}:{k}: delimiter {_cells(line)} cells, header {header}"
                for row in lines[k + 1:]:
                    if not row.startswith("|"):
                        break
                    assert _cells(row) == header, f"{name}: {row[:80]}"


def test_the_report_escapes_every_text_it_shows(validated):
    from dataclasses import replace

    from pipeline import report
    from pipeline import summary as S

    root, _ = validated
    s = S.read(root / "summary.json")
    hostile = '<script>alert("x")</script> seat "42" C:\\lab & co'
    s = replace(s, campaign=hostile, checks=[replace(s.checks[0], detail=hostile), *s.checks[1:]])
    page = report.render(s, root)
    assert "<script>" not in page
    assert "&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt; seat &#34;42&#34; C:\\lab &amp; co" in page
    # and the limits file's source, with its < > | and quotes, is escaped on the page written
    written = (root / "report.html").read_text(encoding="utf-8")
    assert "procedure &lt;QA-7&gt; | rev. &#34;B&#34;" in written


def test_the_report_in_a_real_browser(validated):
    """report.html in headless Chromium: every image decoded, no console error, nothing fetched but
    the page itself and its inline images, the tables of the expected rows. In CI Chromium must be
    there (.ci/run installs it); elsewhere the test skips without it. SCREENSHOT=path keeps the
    first screen (make screenshot: docs/report.png)."""
    import json
    import os

    from pipeline import summary as S
    from tests import browser

    if browser.executable() is None:
        if os.environ.get("CI"):
            pytest.fail("CI: no chromium on PATH (.ci/run installs it with `make browser`)")
        pytest.skip("no chromium on PATH: `make browser` installs Debian's (as root)")
    root, done = validated
    assert done.returncode == 0, done.stderr
    s = S.read(root / "summary.json")
    with browser.Browser(width=1280, height=1600) as b:
        page = b.open(root / "report.html")
        images = json.loads(b.evaluate("JSON.stringify([...document.images].map(i => [i.complete, i.naturalWidth]))"))
        rows = json.loads(b.evaluate("JSON.stringify(Object.fromEntries([...document.querySelectorAll('table')]"
                                     ".map(t => [t.id, t.rows.length])))"))
        b.screenshot(Path(os.environ.get("SCREENSHOT", root / "report.png")))
    assert page.errors == []
    assert page.requests[0] == (root / "report.html").resolve().as_uri()
    assert all(u.startswith("data:image/png;base64,") for u in page.requests[1:])  # nothing from elsewhere
    assert all((root / f.file).is_file() for f in s.figures)
    assert len(images) == len(s.figures) == 4 + 6  # the validation's 4 and an identification figure per stage
    assert all(complete and width > 0 for complete, width in images), images
    shaker = len(list((root / "rec").glob("shaker_*.mcap")))
    damping = len(list((root / "rec").glob("damping_*.mcap")))
    checks_txt = len(_checks_txt_statuses(root / "val"))
    assert rows["conditions"] == 1 + shaker  # a header, then a row per run
    assert rows["damping"] == 1 + damping
    assert rows["check-table"] == 1 + checks_txt
    assert rows["parameter-table"] == 1 + len(seat.parameters.NUMERIC)
    assert rows["table1"] == 1 + 3
    assert rows["paper-reproduction"] == 1 + 6  # the paper's six simulated Table 1 figures
    assert rows["inputs"] == 1 + shaker + damping + 3  # and the parameter file, its covariance, the limits


def test_make_optimise_extends_the_campaigns_report_and_a_bad_optimisation_summary_is_refused(validated, tmp_path):
    """The optimisation's section joins the page when its summary.json is beside the validation
    (pipeline.report.publish, as `make optimise` calls it); one of another schema is an error
    naming the file, and the page is not written."""
    import json
    import shutil as sh
    from types import SimpleNamespace

    from pipeline import provenance, report
    from pipeline import summary as S
    from pipeline.optimise import FIGURES, summary

    root, _ = validated
    opt = tmp_path / "optimisation"
    (opt / "figures").mkdir(parents=True)
    for name in FIGURES:  # any PNG stands for each figure here
        sh.copy(root / "val" / "figures" / "fig7_conventional_100kg.png", opt / "figures" / f"{name}.png")
    p = seat.modified().replace(V_add=1.5e-3, C=1.136e-8, delta_d=3.363)
    row = {"excitation": "EM3", "seat_conv": 0.799, "seat_mod": 0.619}
    from optimisation.lq_limit import Limit, Seat

    conv, opt_seat = Seat(0.80, 0.069, 0.011, 0.90, (71.0, 9.8)), Seat(0.66, 0.060, 0.010, 0.72, (26.0, 10.9))
    limit = Limit("EM3", conv, opt_seat, (), 0.073, (0.80 - 0.66) / (0.80 - 0.073))
    designs = pd.DataFrame({"rms_acc": [1.0, 1.2], "travel": [0.08, 0.07]})  # two front designs
    o = SimpleNamespace(optimum=p, compromise=SimpleNamespace(w=0.42), table2=[row], limits=[limit], surfaces={},
                        designs=designs, front=np.array([True, True]),
                        scaling=SimpleNamespace(f1_min=1.0, f1_max=1.4, f2_min=0.06, f2_max=0.10))
    (opt / "summary.json").write_text(json.dumps(summary(o, provenance.collect([]))), encoding="utf-8")
    page = report.publish(root / "val", opt, tmp_path).read_text(encoding="utf-8")
    assert 'id="optimisation"' in page and page.count("<img ") == 4 + 6 + len(FIGURES)
    assert 'id="lq-limit"' in page and "<td class=\"num\">19 %</td>" in page  # the share the optimum takes
    assert "<td class=\"num\">1.5</td>" in page and "<td class=\"num\">1.136</td>" in page  # V_add [L], C [L/(s bar)]
    assert S.read(tmp_path / "summary.json").optimisation["optimum"][0]["name"] == "V_add"
    gaps = S.read(tmp_path / "summary.json").optimisation["front"]
    assert gaps["largest_gap_rms_acc"] == pytest.approx(0.2 / 0.4) and gaps["largest_gap_travel"] == pytest.approx(0.25)
    older = {k: v for k, v in summary(o, provenance.collect([])).items() if k not in ("lq_limit", "front", "surfaces")}
    (opt / "summary.json").write_text(json.dumps(older), encoding="utf-8")  # as make optimise wrote it before them
    page = report.publish(root / "val", opt, tmp_path).read_text(encoding="utf-8")
    assert 'id="optimisation"' in page and 'id="lq-limit"' not in page
    (opt / "summary.json").write_text(json.dumps({"schema": "seat-rig/optimisation/1"}), encoding="utf-8")
    before = (tmp_path / "report.html").read_bytes()
    with pytest.raises(S.SummaryError, match=r"optimisation/summary.json: missing field 'provenance'"):
        report.publish(root / "val", opt, tmp_path)
    assert (tmp_path / "report.html").read_bytes() == before  # the earlier page is kept
