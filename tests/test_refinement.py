"""The refinement on the shaker runs' training split (identification/refinement.py).

Plants unlike the model's defaults: one equal to the model (sensor noise only), one with the
virtual rig's 4 kg shear inertia and its whole sensor chain, and the paper-like plant (pivot
damping beside the damper, compliant guide mounts, no shear inertia; docs/paper.md §6). The component set is the plant's
own truth, each identified value given a 1 % standard error (a fixture's choice: the virtual
rig's identification reaches 0.004-0.14 %, which would pin them harder still). Shaker runs of
80 s (the campaign's are 180 s) keep the file quick; the refinement needs 8 Welch segments.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import recordings
import seat
from identification import refinement
from recordings.virtual_rig import PAPER_LIKE, RigConfig, Truth, plan, record, with_guide_bushing
from seat.parameters import dumps

SECONDS = 80.0  # 9 Welch segments of 16 s: the refinement needs 8
PRIOR = 0.01  # relative standard error given to the component values (see the docstring)
TRAINING = [("EM3", 1), ("EM6", 1), ("WNP", 1)]
HELD_OUT = [("EM3", 2)]


def _record(folder: Path, config: RigConfig, which: list[tuple[str, int]]) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    truth = Truth.from_modified(seat.modified())
    out = []
    for run in plan(replace(config, shaker_duration=SECONDS)):
        if (run.kind, run.seat, run.load) == ("shaker", "conventional", 100.0) and (run.excitation, run.run) in which:
            meta, data = record(run, truth, config)
            out.append(recordings.write(folder / f"{run.name}.mcap", meta, data))
    return sorted(out)


def _component_file(path: Path, p: seat.SeatParameters) -> Path:
    """``p`` as a component identification would write it: values and [identified] standard errors."""
    lines = [dumps(p), "[identified]"]
    lines += [f'{n} = {{ value = {getattr(p, n)!r}, stderr = {PRIOR * getattr(p, n)!r}, stage = "fixture" }}'
              for n in ("A_ef", "d1", "k_ff")]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def model_equal(tmp_path_factory):
    root = tmp_path_factory.mktemp("model_equal")
    paths = _record(root / "rec", RigConfig.noise_only(), TRAINING + HELD_OUT)
    return root, paths, _component_file(root / "component.toml", seat.conventional())


@pytest.fixture(scope="module")
def shear_inertia(tmp_path_factory):
    root = tmp_path_factory.mktemp("shear_inertia")
    paths = _record(root / "rec", RigConfig(), TRAINING)
    return root, paths, _component_file(root / "component.toml", seat.conventional())


@pytest.fixture(scope="module")
def paper_like(tmp_path_factory):
    """The component set is what the component tests of this plant measure: the friction through
    the compliant mounts (k_ff in series with them), the damper alone (its d1 without the pivots)."""
    root = tmp_path_factory.mktemp("paper_like")
    paths = _record(root / "rec", RigConfig.paper_like(), TRAINING)
    measured = with_guide_bushing(seat.conventional(), PAPER_LIKE["guide_bushing"])
    return root, paths, _component_file(root / "component.toml", measured)


def test_the_training_split_is_run_1_of_each_excitation_at_the_reference(model_equal):
    _, paths, _ = model_equal
    chosen = refinement.training_runs(paths, "conventional", 100.0)
    assert [p.name for p in chosen] == [f"shaker_conventional_100kg_{e}_run1.mcap" for e, _ in TRAINING]
    assert refinement.training_runs(paths, "conventional", 50.0) == []


def test_on_a_plant_equal_to_the_model_the_parameters_stay_within_their_standard_errors(model_equal):
    _, paths, component = model_equal
    r = refinement.refine(component, refinement.training_runs(paths, "conventional", 100.0))
    assert "m_sh" in r.chosen, r.why
    for n in r.chosen:  # within the standard error each value brought: its component stage's or assumption's
        start, value = r.priors[n].value, getattr(r.refined, n)
        assert abs(value - start) <= r.priors[n].sigma, f"{n}: {start} -> {value} ± {r.priors[n].sigma}"
    # the inertia this plant does not have: within the refinement's own standard error of 0
    assert r.refined.m_sh <= r.stderr["m_sh"], (r.refined.m_sh, r.stderr["m_sh"])
    assert not r.flagged()


def test_on_the_shear_inertia_plant_it_recovers_the_inertia_within_20_percent(shear_inertia):
    _, paths, component = shear_inertia
    r = refinement.refine(component, paths)
    truth = RigConfig().shear_inertia  # 4 kg moving with z: (M + m_sh) z'' = ΣF - M g - M a_s
    assert r.refined.m_sh == pytest.approx(truth, rel=0.20), r.why
    # the effective inertia at the seat, load + m_s + m_sh, against the plant's 100 + 7 + 4 kg
    assert 100 + r.refined.m_s + r.refined.m_sh == pytest.approx(100 + 7.0 + truth, rel=0.20)
    assert r.residual_rms[0] < r.start_rms[0] / 5  # the spectral error it was fitted to has gone


def test_on_the_paper_like_plant_it_finds_the_pivot_damping_and_leaves_the_damper(paper_like):
    """docs/model.md departure 9. The damper test sees the damper alone, so the extra damping the
    shaker runs show is the mechanism's: the refinement must put it in d_p, not in d1. Limits,
    set before the run: d_p within 25 % of the plant's 75 N s/m (the shear-inertia test's 20 %,
    widened for a term the shaker runs know less well than an inertia, whose effect grows with
    frequency) and within 3 of its own standard errors; d1 not chosen, so at its damper test's
    value (first written as "within 1 of its component standard error", which could not fail);
    no inertia found where the plant has none (m_sh within 2 of its standard errors of 0)."""
    _, paths, component = paper_like
    r = refinement.refine(component, paths)
    truth = PAPER_LIKE["extra_damping"]
    assert "d_p" in r.chosen, r.why
    assert r.refined.d_p == pytest.approx(truth, rel=0.25), (r.refined.d_p, r.stderr.get("d_p"), r.why)
    assert abs(r.refined.d_p - truth) <= 3 * r.stderr["d_p"], (r.refined.d_p, r.stderr["d_p"])
    assert "d1" not in r.chosen and r.refined.d1 == r.priors["d1"].value  # the damper test's d1 stays
    assert r.refined.m_sh <= 2 * r.stderr.get("m_sh", math.inf), (r.refined.m_sh, r.stderr.get("m_sh"))
    assert not r.disagreeing(), r.asked


def test_a_changed_held_out_run_changes_no_refined_parameter(model_equal, tmp_path):
    _, paths, component = model_equal
    training = refinement.training_runs(paths, "conventional", 100.0)
    before = refinement.refine(component, training)
    held = [p for p in paths if p not in training]
    assert held
    for path in held:  # every held-out run's seat acceleration 20 % larger
        rec = recordings.read(path)
        rec.data["a_seat"] *= 1.2
        recordings.write(path, rec.meta, rec.data, overwrite=True)
    after = refinement.refine(component, refinement.training_runs(paths, "conventional", 100.0))
    assert after.refined == before.refined
    # and the same change to a training run does move them: the test can fail
    changed = tmp_path / training[0].name
    rec = recordings.read(training[0])
    rec.data["a_seat"] *= 1.2
    recordings.write(changed, rec.meta, rec.data)
    moved = refinement.refine(component, [changed, *training[1:]])
    assert moved.refined != before.refined


def test_identifiability_keeps_what_the_component_tests_know_better(shear_inertia):
    _, paths, component = shear_inertia
    r = refinement.refine(component, paths)
    names = r.names
    assert r.correlation.shape == (len(names), len(names))
    assert np.allclose(np.diag(r.correlation), 1.0)
    for n in names:
        if n not in r.chosen:
            assert r.why[n].startswith(("not determined", "correlated")), r.why[n]


def test_a_training_run_without_its_channels_is_one_line(model_equal, tmp_path):
    _, paths, component = model_equal
    rec = recordings.read(paths[0])
    bad = recordings.write(tmp_path / "bad.mcap", rec.meta, rec.data.drop(columns=["z"]))
    message = r"refinement: .*bad\.mcap: channel 'z' required by a shaker test is missing"
    with pytest.raises(refinement.IdentificationError, match=message):
        refinement.refine(component, [bad])


def test_what_the_residual_asks_is_the_gauss_newton_step_with_its_own_prior_left_out():
    """disagreements() against the formula it states, (JᵀWJ + P_i)⁻¹(JᵀWr + P_i d), inverted
    directly on a small well-conditioned problem; and on two candidates that act alike (d_p and
    d1 both damp in proportion to ż), a finite σ set by the other's prior, where the direct
    inverse is singular without it."""
    rng = np.random.default_rng(3)
    names = ["m_sh", "d_p", "d1"]
    priors = {"m_sh": refinement.Prior(0.0, 3.5, "assumption"), "d_p": refinement.Prior(0.0, 150.0, "assumption"),
              "d1": refinement.Prior(5960.0, 0.3, "component stage damper")}
    p = seat.conventional().replace(m_sh=0.5, d_p=10.0)
    J = rng.normal(size=(30, 3)) * np.array([0.01, 1e-3, 2e-4])
    residual = (rng.normal(0, 0.02, 18), rng.normal(0, 0.02, 12))
    scale = (0.02, 0.03)
    got = refinement.disagreements(J, names, residual, scale, priors, p)
    w = np.concatenate([np.full(18, scale[0] ** -2), np.full(12, scale[1] ** -2)])
    r = np.concatenate(residual)
    sigma0 = np.array([priors[n].sigma for n in names])
    d = np.array([getattr(p, n) - priors[n].value for n in names])
    for k, n in enumerate(names):
        P = np.diag(np.where(np.arange(3) == k, 0.0, sigma0**-2.0))
        cov = np.linalg.inv(J.T @ (w[:, None] * J) + P)
        step = -cov @ (J.T @ (w * r) + P @ d)
        assert got[n] == pytest.approx((step[k], math.sqrt(cov[k, k])), rel=1e-6), n
    # d1's column is d_p's times 1/δ_d² (the damper's linear term in z): alone they are one direction
    alike = J.copy()
    alike[:, 2] = alike[:, 1] / p.delta_d**2
    asked = refinement.disagreements(alike, names, residual, scale, priors, p)
    # with d_p held by its 150 N s/m, d1 is known to about δ_d² · 150 (m_sh's share aside)
    assert math.isfinite(asked["d1"][0]) and asked["d1"][1] == pytest.approx(p.delta_d**2 * 150.0, rel=0.2)
