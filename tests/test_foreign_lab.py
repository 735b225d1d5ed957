"""Acceptance, end to end (issue 12, item 13): two foreign laboratories' campaigns, made here
(tests/foreign_lab.py), imported with their layout files, identified and validated through the
command line as a lab would, with exit 0.

The limits are stated beforehand and not the code's: every reported parameter within its band of
docs/identification.md (tests/bands.py, measured on the virtual rig with every effect on), the
saturation force k_ff/(β+γ) within 2 % where the friction's loop cannot be resolved (the issue's
limit), and every parameter the campaign cannot determine said so, with its reason.

Lab B gives z and h_as as changes from ride height: the import places them at Appendix A's
values there, so the campaign's z is the true z shifted by s = 0.134 m - the seat's own ride
height. What the recordings determine is then d_d + s, d_u + s and h0 - s/δ_as (the frames
test's law); those are the truths compared against.
"""

from __future__ import annotations

import tomllib

import pytest

import seat
from identification import stages
from recordings.layout import NOMINAL_ORIGIN
from tests import foreign_lab
from tests.bands import band
from tests.conftest import run_pipeline

F_SAT_WITHIN = 0.02  # the limit on k_ff/(β+γ)


def _through_the_pipeline(root, exports):
    """import, identify, validate, as the README tells a lab; each must exit 0."""
    done = {"import": run_pipeline("import", root / "layout.toml", exports, "--out", root / "rec")}
    done["identify"] = run_pipeline("identify", "--recordings", root / "rec", "--out", root / "id")
    done["validate"] = run_pipeline("validate", "--recordings", root / "rec", "--parameters",
                                    root / "id" / "parameters.toml", "--campaign", root / "campaign.toml",
                                    "--samples", "0", "--out", root / "val")
    return done


@pytest.fixture(scope="module")
def lab_b(tmp_path_factory):
    root = tmp_path_factory.mktemp("lab_b")
    exports, truth = foreign_lab.write_lab_b(root)
    return root, truth, _through_the_pipeline(root, exports)


@pytest.fixture(scope="module")
def lab_c(tmp_path_factory):
    root = tmp_path_factory.mktemp("lab_c")
    exports, truth = foreign_lab.write_lab_c(root)
    return root, truth, _through_the_pipeline(root, exports)


def _identified(root) -> dict:
    return tomllib.loads((root / "id" / "parameters.toml").read_text())


def _within_bands(table: dict, truth: dict[str, float]) -> list[str]:
    misses = []
    for name, entry in table["identified"].items():
        error = entry["value"] / truth[name] - 1
        if abs(error) > band(name):
            misses.append(f"{name}: {entry['value']:.6g} against {truth[name]:.6g} ({error:+.2%}, "
                          f"band {band(name):.1%})")
    return misses


def test_every_command_exits_0(lab_b, lab_c):
    for root, _, done in (lab_b, lab_c):
        for command, result in done.items():
            assert result.returncode == 0, (root.name, command, result.stderr[-2000:])


def test_lab_b_imports_one_line_per_file(lab_b):
    _, _, done = lab_b
    lines = done["import"].stdout.strip().splitlines()
    assert len(lines) == 12 + 1  # 11 exports and the protocol note, then the summary
    assert "Pruefprotokoll.txt: skipped" in done["import"].stdout
    assert lines[-1].endswith("11 recordings imported, 1 files skipped")
    friction = next(line for line in lines if line.startswith("B_Reibung_1.csv -> B_Reibung_1.mcap: friction, "
                                                             "conventional, 97 kg, the rig's moving mass"))
    assert friction.endswith("samples at 2000 Hz")  # the stated rate; the others' from their ms time stamps
    assert next(line for line in lines if line.startswith("B_Balg.csv")).endswith("samples at 200 Hz")


def test_lab_b_every_reported_parameter_is_within_its_band(lab_b):
    root, truth, _ = lab_b
    s = NOMINAL_ORIGIN["z"] - truth.ride_height  # the shift of the campaign's z (module docstring)
    assert abs(s) > 0.005  # the seat's ride height is not Appendix A's mid-travel
    expected = truth.as_dict() | {"d_d": truth.d_d + s, "d_u": truth.d_u + s, "h0": truth.h0 - s / truth.delta_as}
    table = _identified(root)
    assert set(table["identified"]) == set(stages.determined()) - {"alpha_as", "C", "b"}
    assert _within_bands(table, expected) == []
    assert table["identified"]["beta"]["value"] > 1.2 * table["identified"]["gamma"]["value"]  # β ≠ γ found


def test_lab_b_says_what_it_cannot_determine(lab_b):
    root, _, _ = lab_b
    sources = {k: v["source"] for k, v in _identified(root)["not_identified"].items()}
    assert "no air_spring_relaxation recording" in sources["alpha_as"]
    assert "no throttle recording" in sources["C"] and "no throttle recording" in sources["b"]
    assert "h_as is a change from ride height: the air-spring test's pressure-volume curve" in \
           (root / "id" / "report.md").read_text()


def test_lab_b_validates_its_own_condition(lab_b):
    root, _, _ = lab_b
    checks = (root / "val" / "checks.txt").read_text()
    assert "FAIL" not in checks
    assert "pass   ISO 10326-1 runs, conventional 90 kg EM3: 3 runs" in checks
    assert "| EM3 |" in (root / "val" / "table1.md").read_text()
    assert (root / "val" / "figures" / "fig7_conventional_90kg.png").stat().st_size > 0


def test_lab_c_at_lab_grade_friction_reports_only_the_loops_size(lab_c):
    root, truth, done = lab_c
    table = _identified(root)
    undetermined = {"k_ff", "beta", "gamma"}
    assert undetermined.isdisjoint(table["identified"])
    for name in undetermined:
        assert "the displacement's resolution on the friction runs" in table["not_identified"][name]["source"]
    assert done["identify"].stdout.count("not determined: k_ff, beta, gamma") == 1
    p = seat.load(root / "id" / "parameters.toml")
    assert p.friction_saturation == pytest.approx(truth.friction_saturation, rel=F_SAT_WITHIN)
    assert set(table["identified"]) == set(stages.determined()) - undetermined
    assert _within_bands(table, truth.as_dict()) == []


def test_lab_c_validates_against_its_own_excitation(lab_c):
    root, _, _ = lab_c
    checks = (root / "val" / "checks.txt").read_text()
    assert "FAIL" not in checks
    assert "pass   input class" in checks and "WNP_C" in checks
    assert "| WNP_C |" in (root / "val" / "table1.md").read_text()
    # what the recordings did not determine is listed as an assumption with its effect
    assert "report assumption V_add: V_add = 0.001322 m^3 (Appendix A); +10% moves modified 75 kg WNP_C: SEAT" \
           in checks
    assert "report assumption k_ff: " in checks and "(not determined by stage friction)" in checks
    assert "## Assumptions" in (root / "val" / "report.md").read_text()
    assert (root / "val" / "figures" / "fig7_modified_75kg.png").stat().st_size > 0


def test_lab_c_gets_a_summary_and_a_report_of_its_own_campaign(lab_c):
    """The report on a campaign the virtual rig did not design: the lab's own excitation, its
    import's record of the rig, what its recordings did not determine, the campaign file traced."""
    import re

    from pipeline import summary as S

    root, _, _ = lab_c
    s = S.read(root / "summary.json")
    assert S.to_json(S.read(root / "val" / "summary.json")) == (root / "val" / "summary.json").read_text()
    assert {c.excitation for c in s.conditions} == {"WNP_C"} and all(c.class_band_hz for c in s.conditions)
    assert not s.test_sheet.rig.startswith("not stated")  # the import's own record
    k_ff = next(p for p in s.parameters if p.name == "k_ff")
    assert k_ff.stderr is None and "not determined by stage friction" in k_ff.source
    assert any(i.file.endswith("campaign.toml") for i in s.provenance.inputs)
    page = (root / "report.html").read_text(encoding="utf-8")
    shaker = len([p for p in (root / "rec").glob("*.mcap") if "WNP_C" in p.name or "shaker" in p.name])
    rows = re.search(r'<table id="conditions">(.*?)</table>', page, re.S).group(1).count('<tr class="run">')
    assert rows == sum(len(c.runs) for c in s.conditions) > 0 and shaker >= rows


def _summary(root) -> dict:
    import json
    return json.loads((root / "val" / "summary.json").read_text())


def test_a_one_condition_campaign_gets_a_held_out_verdict(lab_b):
    """Lab B runs one seat at one load under one excitation: there is no held-out condition, so
    the refinement trains on run 1 and runs 2 and 3 are judged; the split is said."""
    root, _, done = lab_b
    assert done["validate"].returncode in (0, 1)
    checks = (root / "val" / "checks.txt").read_text()
    assert "report split: held-out runs within the conditions" in checks
    verdict = [line for line in checks.splitlines()
               if "mean SEAT error over 1 held-out conditions' held-out runs" in line]
    assert len(verdict) == 1 and verdict[0].split()[0] in ("pass", "FAIL"), verdict
    assert "travel, conventional 90 kg EM3 (training condition, its other runs)" in checks


def test_a_labs_campaign_carries_none_of_the_papers_figures(lab_b, lab_c):
    for root, _, _ in (lab_b, lab_c):
        checks = (root / "val" / "checks.txt").read_text()
        paper_lines = [line for line in checks.splitlines()
                       if "regression" in line or "Appendix A seat" in line or "Table 1 reproduced" in line]
        assert paper_lines == []
        assert "paper:" not in (root / "val" / "table1.md").read_text()
        assert _summary(root)["paper"] is None
