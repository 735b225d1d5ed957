"""Causes named rightly: an assumed value the shaker runs determine is refined, and a component
value the residual blames lists the assumed values that could produce that residual first."""

from __future__ import annotations

import tomllib
from dataclasses import replace

import numpy as np

import seat
from identification.refinement import Prior, Refinement, refine, training_runs
from recordings import campaign
from recordings.virtual_rig import RigConfig, Truth, record_runs
from validation import checks as vchecks

LAB = """
[campaign]
name = "lab with a smaller reservoir"
seats = ["modified"]
loads_kg = [80.0]
excitations = ["EM3", "WNP"]
runs_per_condition = 1
shaker_duration_s = 100.0
shaker_fs_hz = 500.0

[reference]
seat = "modified"
load_kg = 80.0
"""


def test_the_reservoirs_volume_is_refined_from_the_shaker_runs(tmp_path):
    """The lab's reservoir is 1.1 L; its exports do not say, so Appendix A's 1.322 L is assumed.
    The modified seat's shaker runs see V_add: the refinement must choose it and find 1.1 L within
    1 % (a tenth of the 17 % the assumption is off), within 3 of its σ."""
    truth = seat.modified().replace(V_add=1.1e-3)
    lab = campaign.parse(tomllib.loads(LAB), "lab")
    config = replace(RigConfig.for_campaign(lab, seed=3), shear_inertia=0.0)
    rec = record_runs(tmp_path / "rec", Truth.from_modified(truth), config, ("shaker",))
    seat.save(truth.replace(V_add=seat.modified().V_add), tmp_path / "p.toml")
    r = refine(tmp_path / "p.toml", training_runs(sorted(rec.glob("shaker_*.mcap")), "modified", 80.0))
    assert "V_add" in r.chosen, r.why["V_add"]
    found = r.refined.V_add
    assert abs(found / truth.V_add - 1) < 0.01 and abs(found - truth.V_add) <= 3 * r.stderr["V_add"], (
        found, r.stderr["V_add"])


def _refinement(asked: dict[str, tuple[float, float]]) -> Refinement:
    p = seat.modified()
    priors = {"A_ef": Prior(p.A_ef, 1e-5, "component stage air_spring"),
              "V_add": Prior(p.V_add, 0.25 * p.V_add, "assumption"),
              "alpha_add": Prior(p.alpha_add, 12.5, "assumption")}
    names = list(priors)
    return Refinement(p, p, [], priors, [], {n: "not determined" for n in names}, {}, np.eye(3), {}, (0.01, 0.01),
                      (0.01, 0.01), 10, 1, names=names, asked=asked)


def test_a_blamed_component_value_lists_the_assumed_values_that_could_produce_the_residual():
    """The residual asks A_ef to move 20 σ, and V_add to move 0.2 L (±0.01 L) of its assumed
    1.322 ± 0.33 L: the check names V_add before the model's structure; alpha_add, which the
    residual does not resolve (its σ larger than its move), is not named."""
    r = _refinement({"A_ef": (2e-4, 1e-6), "V_add": (-2.2e-4, 1e-5), "alpha_add": (3.0, 10.0)})
    check = next(c for c in vchecks.refinement(r) if c.name.startswith("refinement, A_ef"))
    assert check.status == "FAIL"
    assert "before the model's structure, the assumed values the same residual asks to move" in check.detail
    assert "V_add (assumed 0.001322" in check.detail and "alpha_add" not in check.detail


def test_with_no_assumed_value_to_blame_the_structure_is_named():
    r = _refinement({"A_ef": (2e-4, 1e-6), "V_add": (-5e-3, 1e-5), "alpha_add": (3.0, 10.0)})  # V_add: 15 σ
    check = next(c for c in vchecks.refinement(r) if c.name.startswith("refinement, A_ef"))
    assert check.status == "FAIL" and "the model's structure, not the value, is wrong" in check.detail
