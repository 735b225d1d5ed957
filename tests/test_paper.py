"""The paper's own numbers from stated assumptions (issue 16): the choices' machinery against
independent calculations, the fit recovering choices it was not told, the stored reconstruction,
the documented gaps, and the Table 1 figures guarded against change."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import seat
from recordings import excitation
from validation import paper_checks, paper_fit, paper_prediction, paper_sensitivity
from validation.checks import Check
from validation.paper_table1 import CURRENT, FIGURES, PAPER, Choices, figures, travel_of

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "golden" / "table1_paper.json"
REGRESSION_LIMIT = 0.005  # issue 16 item 6: a change of more than 0.5 % in any Table 1 figure fails


# --- the inputs -----------------------------------------------------------------------------------


def test_a_tilted_wnp_has_the_slope_it_is_given():
    flat, tilted = excitation.CLASSES["WNP"], excitation.shaped(excitation.CLASSES["WNP"], slope=2.0)
    f = np.array([3.0, 6.0])  # inside the flat part: the edges' factors cancel in the ratio
    ratio = (tilted.psd(f) / flat.psd(f))
    assert ratio[1] / ratio[0] == pytest.approx(4.0, rel=1e-12)  # (6/3)² for slope 2
    # the level follows the r.m.s. over the band, whatever the shape
    for c in (tilted, excitation.wnp("paper-fit")):
        grid = np.linspace(c.band[0], c.band[1], 200001)
        assert np.sqrt(np.trapezoid(c.psd(grid), grid)) == pytest.approx(c.rms, rel=1e-6)


def test_random_amplitudes_keep_the_mean_square_and_scatter_the_spectrum():
    c = excitation.input_class("EM3")
    phase = excitation.synthesise(c, 180.0, 1000.0, 5)
    gauss = excitation.synthesise(c, 180.0, 1000.0, 5, random_amplitude=True)
    # the r.m.s. is set before the 0.5 s tapers, which take 0.5/180 of the mean square off at most
    assert excitation.band_rms(gauss, 1000.0, c.band) == pytest.approx(c.rms, rel=0.003)
    # a Gaussian realisation's periodogram scatters as χ² with 2 degrees of freedom: its bins' relative
    # spread about the target is 1 (over 270 bins the sample's σ is itself uncertain by 0.09: the
    # tolerance is 3.5 of those); random phases alone leave the amplitudes exact (spread 0)
    f = np.fft.rfftfreq(phase.size, 1e-3)
    band = (f > 1.5) & (f < 3.0)
    for x, spread in ((phase, 0.0), (gauss, 1.0)):
        core = x.copy()
        core[:1000] = core[-1000:] = 0.0  # away from the tapers
        g = np.abs(np.fft.rfft(core)) ** 2
        rel = g[band] / c.psd(f[band])  # each bin against the target's shape
        rel /= np.mean(rel)
        assert np.std(rel) == pytest.approx(spread, abs=0.3)


def test_an_unknown_wnp_variant_is_refused_by_name():
    with pytest.raises(excitation.RecordingError, match="WNP variant 'pink'"):
        excitation.wnp("pink")


# --- the seat and the readings --------------------------------------------------------------------


def test_a_seat_levelled_elsewhere_stays_there_at_rest():
    p = seat.conventional()
    for offset in (-0.02, 0.03):
        ride = p.ride_height + offset
        out = seat.simulate(p, np.zeros(2000), 1000.0, 100.0, ride_height=ride)
        assert np.max(np.abs(out["z"].to_numpy() - ride)) < 1e-9  # static equilibrium: nothing moves
    with pytest.raises(seat.ParameterError, match="ride_height"):
        seat.simulate(p, np.zeros(100), 1000.0, 100.0, ride_height=p.d_u + 0.01)


def test_the_travel_readings_on_a_known_signal():
    z = 0.1 + 0.02 * np.sin(np.linspace(0, 20 * np.pi, 100001))  # ±20 mm about a ride height of 0.1 m
    assert travel_of(z, 0.1, "peak-to-peak") == pytest.approx(0.04, rel=1e-6)
    assert travel_of(z, 0.1, "twice the largest excursion") == pytest.approx(0.04, rel=1e-6)
    # the 0.1 and 99.9 % points of a sine of amplitude a are ±a·cos(π·0.001)
    assert travel_of(z, 0.1, "range 0.1-99.9 %") == pytest.approx(0.04 * np.cos(np.pi * 0.001), rel=1e-3)
    with pytest.raises(ValueError, match="travel reading"):
        Choices(travel="rms")


# --- sensitivity and spread -------------------------------------------------------------------------

QUICK = replace(CURRENT, seeds=(0, 1, 2), duration=90.0)


def test_moving_one_choice_moves_only_what_it_can_reach():
    rows = {(r["choice"], r["value"]): r for r in paper_sensitivity.table(seat.conventional(), QUICK)}
    wnp_edge = rows[("WNP upper edge [Hz]", "8")]
    assert all(wnp_edge[f"{k} change"] == 0.0 for k in FIGURES if not k.startswith("WNP"))  # WNP alone
    unweighted = rows[("SEAT reading", "unweighted")]
    assert all(unweighted[f"{k} change"] == 0.0 for k in FIGURES if k.endswith("travel"))  # SEAT alone
    # physics: a softer damper (δ_d divides the force) lets every excitation travel further
    assert all(rows[("conventional δ_d", "3.86")][f"{e} travel change"] > 0 for e in ("WNP", "EM3", "EM6"))


def test_random_phase_realisations_all_pass_their_class():
    seeds, drawn = paper_sensitivity.conforming_seeds("EM6", replace(QUICK, duration=180.0), 3)
    assert len(seeds) == 3 and drawn == 3


# --- the reconstruction -----------------------------------------------------------------------------


def test_the_fit_recovers_choices_it_was_not_told():
    """Figures made under known choices (not the paper's) are fitted back: each value within 3 σ
    of the truth, σ the fit's own from the figures' spread."""
    truth = {"wnp_lp_hz": 9.5, "wnp_rms": 2.6, "delta_d": 3.4}
    made = figures(seat.conventional(), paper_fit.choices_for("edge", truth, QUICK))
    targets = {k: f.mean for k, f in made.items()}
    sigma = paper_fit.sigmas(seat.conventional(), QUICK)
    rec = paper_fit.fit("edge", base=QUICK, sigma=sigma, targets=targets)
    for k, v in truth.items():
        assert abs(rec.values[k] - v) <= 3 * rec.stderr[k], (k, rec.values[k], v, rec.stderr[k])
    assert rec.chi2 < 1e-3  # the model contains the truth: the six figures are met exactly


def test_a_prediction_carries_the_fits_covariance():
    """σ² = J C Jᵀ for a function linear in the fitted values (computed by hand)."""
    cov = np.array([[0.04, 0.01], [0.01, 0.09]])
    rec = paper_fit.Reconstruction("edge", {"a": 1.0, "b": 2.0}, {"a": 0.2, "b": 0.3}, cov, ("a", "b"), {}, {}, 0.0,
                                   0, PAPER)
    got = paper_prediction.propagated(lambda v: {"y": 3 * v["a"] - 2 * v["b"]}, rec)
    assert got.value["y"] == pytest.approx(-1.0)
    assert got.sigma["y"] == pytest.approx(np.sqrt(9 * 0.04 - 12 * 0.01 + 4 * 0.09), rel=1e-9)


def test_the_gains_the_papers_table2_implies():
    # its own values, by hand: 0.484 → 0.431, 0.766 → 0.622, 0.389 → 0.374; 71 → 67, 84 → 78, 10 → 10
    expected = {"WNP SEAT gain": 10.95, "EM3 SEAT gain": 18.80, "EM6 SEAT gain": 3.86,
                "WNP travel gain": 5.63, "EM3 travel gain": 7.14, "EM6 travel gain": 0.0}
    got = paper_prediction.implied_gains()
    assert got == pytest.approx(expected, abs=0.01)


# --- the stored reconstruction, its checks and the regression ---------------------------------------


@pytest.fixture(scope="module")
def reproduction():
    return paper_checks.reproduce()


def test_the_stored_reconstruction_meets_the_wnp_figures_it_was_fitted_to(reproduction):
    """WNP's two figures fix WNP's two parameters exactly (docs/paper.md §3); stored to their
    standard errors, they must still meet Table 1's WNP targets."""
    for k in ("WNP SEAT", "WNP travel"):
        assert abs(reproduction.reconstructed[k].mean / PAPER[k] - 1) <= paper_checks.limit_of(k), k


def test_the_documented_gaps_are_exactly_the_missed_targets(reproduction):
    checks = {c.name: c for c in paper_checks.checks(reproduction)}
    missed = {k for k in FIGURES
              if abs(reproduction.reconstructed[k].mean / PAPER[k] - 1) > paper_checks.limit_of(k)}
    assert missed == set(paper_checks.KNOWN_GAPS), "docs/paper.md §5 and KNOWN_GAPS must list what is missed"
    for k in FIGURES:
        c = checks[f"Table 1 reproduced {k} (reconstructed choices)"]
        assert c.status == ("gap" if k in missed else "pass") and not c.failed
        assert c.limit and c.source


def test_a_gap_is_reported_and_a_miss_without_one_fails():
    assert Check("x", False, "d", gap="cause").status == "gap" and not Check("x", False, "d", gap="cause").failed
    assert Check("x", False, "d").failed and "gap" in Check("x", False, "d", gap="cause").line()
    assert Check("x", True, "d", gap="cause").status == "pass"  # a gap that closed is a pass


def _current(reproduction) -> dict[str, dict[str, float]]:
    return {"reconstructed": {k: f.mean for k, f in reproduction.reconstructed.items()},
            "first choices": {k: f.mean for k, f in reproduction.current.items()}}


def test_no_table1_figure_moves_by_more_than_half_a_percent(reproduction):
    """A change detector (issue 16 item 6), not a correctness check: the golden file holds the
    figures as recorded by ``python -m tests.test_paper``; a change of the simulator, the inputs
    or the readings that moves one by more than 0.5 % names it. Record again only for a change
    that is meant, and say so in its commit."""
    golden = json.loads(GOLDEN.read_text(encoding="utf-8"))
    now = _current(reproduction)
    moved = [f"{which} {k}: {now[which][k]:.6g} against {v:.6g} ({now[which][k] / v - 1:+.2%})"
             for which, figs in golden["figures"].items() for k, v in figs.items()
             if abs(now[which][k] / v - 1) > REGRESSION_LIMIT]
    assert not moved, "Table 1 figures moved: " + "; ".join(moved)


def test_the_regression_names_the_figure_that_moved(tmp_path, reproduction):
    """The detector fails on a 1 % change and names the figure (a copy of the golden file moved)."""
    golden = json.loads(GOLDEN.read_text(encoding="utf-8"))
    golden["figures"]["reconstructed"]["EM6 SEAT"] *= 1.01
    moved = [k for k, v in golden["figures"]["reconstructed"].items()
             if abs(_current(reproduction)["reconstructed"][k] / v - 1) > REGRESSION_LIMIT]
    assert moved == ["EM6 SEAT"]


# --- the command ------------------------------------------------------------------------------------


def test_make_paper_small_writes_its_report(tmp_path):
    out = tmp_path / "paper"
    done = subprocess.run([sys.executable, "-m", "pipeline", "paper", "--realisations", "2", "--duration", "90",
                           "--no-optimum", "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                          timeout=900, check=False)
    assert done.returncode == 0, done.stderr
    for name in ("report.md", "sensitivity.csv", "spread.csv", "reconstruction.csv", "predictions.csv",
                 "targets.csv", "paper.json"):
        assert (out / name).stat().st_size > 0, name
    data = json.loads((out / "paper.json").read_text(encoding="utf-8"))
    assert data["schema"] == "seat-rig/paper/1" and data["chosen"] in paper_fit.MODELS
    assert {t["name"] for t in data["targets"]} >= {f"Table 1 {k}" for k in FIGURES}
    assert "targets met" in done.stdout
    bad = subprocess.run([sys.executable, "-m", "pipeline", "paper", "--duration", "30", "--out", str(tmp_path / "b")],
                         cwd=ROOT, capture_output=True, text=True, timeout=60, check=False)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--duration" in bad.stderr


def record() -> None:
    """Write the golden Table 1 figures (``python -m tests.test_paper``)."""
    GOLDEN.write_text(json.dumps({"what": "Table 1's six simulated figures (SEAT, travel [m]) under the "
                                  "reconstructed and the first choices; tests/test_paper.py",
                                  "figures": _current(paper_checks.reproduce())}, indent=1) + "\n",
                      encoding="utf-8")


if __name__ == "__main__":
    os.chdir(ROOT)
    record()
    print(f"wrote {GOLDEN}")


# --- the paper-like plant (issue 16 item 8) --------------------------------------------------------

PLANT_LIMIT = 0.015  # issue 16 item 8: the plant's departure within ±1.5 points of the paper's


def test_the_paper_like_plant_departs_from_the_model_as_the_papers_seat_did():
    """SEAT within ±1.5 points of the paper's measured/simulated − 1 (Table 1); travel within ±1.5
    points of the range the paper's printing to 1 mm allows (its EM6 "10 → 11 mm" is anything from
    0 to +21 %). The default plant (4 kg of shear inertia) departs the other way: below the model."""
    from recordings.virtual_rig import RigConfig
    from validation.plant_departure import PAPER_DEPARTURE, departure, paper_departure_range

    like = departure(RigConfig.paper_like()).relative
    for k in FIGURES:
        if k.endswith("SEAT"):
            assert abs(like[k] - PAPER_DEPARTURE[k]) <= PLANT_LIMIT, (k, like[k], PAPER_DEPARTURE[k])
        else:
            lo, hi = paper_departure_range(k)
            assert lo - PLANT_LIMIT <= like[k] <= hi + PLANT_LIMIT, (k, like[k], lo, hi)
    default = departure(RigConfig()).relative
    assert all(default[f"{e} SEAT"] < 0 for e in ("WNP", "EM3", "EM6"))  # inertia in series transmits less


def test_guide_mounts_soften_the_stick_and_keep_the_slip_force():
    from recordings.virtual_rig import with_guide_bushing

    p = seat.conventional()
    q = with_guide_bushing(p, 300e3)
    assert q.k_ff == pytest.approx(p.k_ff * 300e3 / (p.k_ff + 300e3))  # springs in series
    assert q.friction_saturation == pytest.approx(p.friction_saturation, rel=1e-12)
    assert with_guide_bushing(p, 0.0) is p
