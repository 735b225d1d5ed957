"""The stage protocol: a new stage is one module and one registration, and everything that lists
stages or parameters follows the registry."""

from __future__ import annotations

import tomllib

import pytest

import seat
from identification import geometry
from identification import stages as registry
from identification.common import RecordingSet, StageResult
from identification.stage import Prior, Stage
from pipeline.identify import identify
from recordings.virtual_rig import RigConfig, Truth, record_runs

TOY_T_W = 301.5  # K, what the toy stage "identifies"


def _toy_identify(recs: RecordingSet, start: Prior) -> StageResult:
    rec = recs.find("geometry", "toy")[0]  # reads a recording, as a stage does
    assert start.parameters.delta_as == start.results["geometry"].values["delta_as"]  # the prior carries geometry
    return StageResult("toy", {"T_w": TOY_T_W}, {"T_w": 0.5}, "toy report", {"nrmse_toy": 0.001}, [],
                       notes=[f"read {len(rec.data)} samples"])


TOY = Stage("toy", "no equation (a test stage)", {"geometry": ("z",)}, ("T_w",), _toy_identify,
            informative="nrmse_toy", after=("geometry",))


def test_a_registered_toy_stage_runs_reports_and_appears_in_the_parameter_file(monkeypatch, tmp_path):
    monkeypatch.setattr(registry, "STAGES", [geometry.STAGE])
    registry.register(TOY)
    assert registry.determined() == ("delta_as", "h0", "delta_d", "T_w")
    assert registry.informative() == {"toy": "nrmse_toy"}
    folder = record_runs(tmp_path / "rec", Truth.from_modified(seat.modified()), RigConfig.ideal(), ("geometry",))
    p, results, out = identify(folder, tmp_path / "out", figures=False)
    assert [r.stage for r in results] == ["geometry", "toy"]
    assert p.T_w == TOY_T_W
    table = tomllib.loads((out / "parameters.toml").read_text())
    assert table["identified"]["T_w"] == {"value": TOY_T_W, "stderr": 0.5, "stage": "toy"}
    assert "T_w" not in table["not_identified"] and "A_ef" in table["not_identified"]
    assert table["provenance"]["inputs"][0]["file"] == "geometry.mcap"
    report = (out / "report.md").read_text()
    # shown to two significant digits of its standard error (0.50 K), so to two decimals
    assert "## toy (" in report and "read " in report and "| T_w | 301.50 | 0.50 | K |" in report


@pytest.mark.parametrize(("stage", "message"), [
    (Stage("x", "", {"nope": ("z",)}, ("T_w",), _toy_identify), "unknown test kind 'nope'"),
    (Stage("x", "", {"geometry": ("F",)}, ("T_w",), _toy_identify), "a geometry test need not carry channel 'F'"),
    (Stage("x", "", {"geometry": ("z",)}, ("h0",), _toy_identify), "h0 is determined by stage geometry already"),
    (Stage("x", "", {"geometry": ("z",)}, ("load",), _toy_identify), "'load' is not a parameter of the seat"),
    (Stage("x", "", {"geometry": ("z",)}, ("T_w",), _toy_identify, after=("friction",)),
     "needs stage friction before it"),
    (geometry.STAGE, "registered twice"),
])
def test_a_declaration_that_does_not_fit_is_refused(stage, message):
    with pytest.raises(ValueError, match=message):
        registry.register(stage, [geometry.STAGE])


def test_the_registered_stages_cover_the_paper_and_declare_what_they_read():
    assert [s.name for s in registry.STAGES] == ["geometry", "air_spring", "damper", "friction", "buffers", "throttle"]
    # the parameters the paper's component tests identify (§3.4, §4.4), each by exactly one stage
    assert sorted(registry.determined()) == sorted(
        ["delta_as", "h0", "delta_d", "A_ef", "alpha_as", "d1", "d2", "d3", "k_ff", "beta", "gamma", "k_d1",
         "k_d3", "k_u1", "k_u3", "d_d", "d_u", "C", "b"])
