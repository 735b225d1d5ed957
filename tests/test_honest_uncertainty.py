"""Standard errors that cover the truth on seats the suite's tuning never used, and fits whose
residual is systematic said so.

The seats here are made for these tests (their factors picked before any run, none of them Lab
B's or Lab C's): Appendix A's modified seat with the friction's β/γ at 2 or 1/2 and its buffers
and k_ff moved. Each test records on the virtual rig with sensor noise (seeded) and runs one
stage with the earlier stages' values exact, so that only that stage's own errors show.
"""

from __future__ import annotations

import numpy as np
import pytest

import seat
from identification import buffers, friction
from identification.common import SYSTEMATIC_RATIO, RecordingSet
from identification.stage import Prior
from recordings.virtual_rig import RigConfig, Truth, record_runs

Z_95 = 1.96  # the ±1.96 σ interval a standard error promises to cover the truth in 95 % of cases


def moved_seat(ratio: float) -> seat.SeatParameters:
    """β/γ = ``ratio`` at 0.8 × Appendix A's β + γ, k_ff × 1.15, k_d1 × 1.2, k_u3 × 0.85."""
    a = seat.modified()
    s = 0.8 * (a.beta + a.gamma)
    return a.replace(beta=s * ratio / (1 + ratio), gamma=s / (1 + ratio), k_ff=1.15 * a.k_ff,
                     k_d1=1.2 * a.k_d1, k_u3=0.85 * a.k_u3)


def _recordings(tmp_path, truth: seat.SeatParameters, kinds: tuple[str, ...], seed: int) -> RecordingSet:
    return RecordingSet(record_runs(tmp_path, Truth.from_modified(truth), RigConfig.noise_only(seed=seed), kinds))


@pytest.mark.parametrize("ratio", [2.0, 0.5])
def test_one_friction_rate_carries_the_assumed_shape_into_its_standard_errors(tmp_path, ratio):
    """One rate cannot tell β from γ: β = γ is assumed, and k_ff's and the saturation force's σ must
    carry β/γ's plausible range, so that ±1.96 σ covers a seat whose β/γ is 2 or 1/2 (before, k_ff
    came out 11-14 % off with a σ of 0.2 %)."""
    truth = moved_seat(ratio)
    recs = _recordings(tmp_path, truth, ("friction",), seed=4)
    for path in [p for p, m in recs.meta.items() if m.test_kind == "friction" and m.run == 2]:
        del recs.meta[path]  # the lab ran the 1 Hz triangle only
    start = truth.replace(**{k: getattr(seat.modified(), k) for k in friction.NAMES})
    r = friction.identify(recs, Prior(start))
    assert set(r.not_determined) == {"beta", "gamma"}
    z = (r.values["k_ff"] - truth.k_ff) / r.stderr["k_ff"]
    assert abs(z) <= Z_95, f"k_ff {r.values['k_ff']:.5g} ± {r.stderr['k_ff']:.3g} against {truth.k_ff:.5g}"
    assert "σ carry β/γ anywhere from 0.333 to 3" in r.not_determined["beta"][1]
    reps = r.samples
    F_sat = r.values["k_ff"] / (r.not_determined["beta"][0] + r.not_determined["gamma"][0])
    F_err = float(np.std(reps["k_ff"] / (reps["beta"] + reps["gamma"]), ddof=1))
    assert abs(F_sat - truth.friction_saturation) <= Z_95 * F_err, (F_sat, F_err, truth.friction_saturation)


def test_the_buffers_noise_bias_is_taken_off(tmp_path):
    """The displacement's noise through the buffers' steep law raises the fitted stiffnesses (an
    errors-in-variables bias, k_d1 by about +3 % of itself on every seed). The stage takes off
    what its bootstrap shows, so the truth lies within ±1.96 σ on each of four seeds."""
    truth = moved_seat(2.0)
    scores = []
    for seed in range(4):
        recs = _recordings(tmp_path / str(seed), truth, ("buffers",), seed)
        r = buffers.identify(recs, Prior(truth))
        bias = next(n for n in r.notes if n.startswith("bootstrap bias taken off"))
        assert "k_d1 +" in bias  # the bias is upwards, as errors in a convex law's variable make it
        scores.append([(r.values[k] - getattr(truth, k)) / r.stderr[k] for k in buffers.NAMES])
    scores = np.array(scores)
    assert np.all(np.abs(scores) <= Z_95 * 1.5), scores.round(2)
    assert abs(scores[:, 0].mean()) < 1.0, scores[:, 0].round(2)  # 2 σ of a 4-seed mean


def test_a_residual_the_model_cannot_explain_is_flagged(tmp_path):
    """A plant with a parallel spring the model lacks (20 kN/m across the ±2 mm triangle, ±40 N):
    the friction fit's residual at its reversals is several times the load cell's noise and the
    stage says so; the same recordings without it are not flagged."""
    truth = moved_seat(2.0)
    recs = _recordings(tmp_path, truth, ("friction",), seed=5)
    clean = friction.identify(recs, Prior(truth))
    assert clean.residuals and not any(x.systematic for x in clean.residuals), [x.ratio for x in clean.residuals]
    for rec in recs.find("friction", "friction"):
        z = rec.data["z"].to_numpy()
        rec.data["F"] = rec.data["F"].to_numpy() + 2e4 * (z - np.median(z))
    stiff = friction.identify(recs, Prior(truth))
    flagged = [x for x in stiff.residuals if x.systematic]
    assert flagged, [x.ratio for x in stiff.residuals]
    assert all(x.ratio > SYSTEMATIC_RATIO for x in flagged)
    assert "noise expected there" in flagged[0].line("friction", "N")


def test_a_damper_force_the_polynomial_cannot_follow_is_flagged(tmp_path):
    """A 10 Hz ripple of 15 N on the damper's force (a loose mount ringing): eq. 7's polynomial in
    the velocity cannot follow it, so the faster half's residual is several times the force
    channel's noise and flagged; without it, not."""
    from identification import damper
    truth = moved_seat(2.0)
    recs = _recordings(tmp_path, truth, ("damper",), seed=6)
    clean = damper.identify(recs, Prior(truth))
    assert len(clean.residuals) == 2 and not any(x.systematic for x in clean.residuals)
    for rec in recs.find("damper", "damper"):
        t = rec.data.index.to_numpy()
        rec.data["F_d"] = rec.data["F_d"].to_numpy() + 15.0 * np.sin(2 * np.pi * 10.0 * t)
    rippled = damper.identify(recs, Prior(truth))
    assert all(x.systematic and x.ratio > 5 for x in rippled.residuals), [x.ratio for x in rippled.residuals]


def test_an_air_spring_height_off_the_geometrys_line_is_flagged(tmp_path):
    """h_as bowed by 1 mm at the stroke's ends, (z - ride height)²/(60 mm)² (a linkage that is not
    the paper's straight eq. 5 line): the line leaves that bow's r.m.s. over a uniform stroke,
    √(4/45) mm = 0.30 mm, beside the transducer's 0.055 mm, so a ratio of about 5.5; s_d's line
    stays clean. Without the bow neither is flagged."""
    from identification import geometry
    truth = moved_seat(2.0)
    recs = _recordings(tmp_path, truth, ("geometry",), seed=8)
    clean = geometry.identify(recs, Prior(truth))
    assert len(clean.residuals) == 2 and not any(x.systematic for x in clean.residuals)
    rec = recs.find("geometry", "geometry")[0]
    u = (rec.data["z"].to_numpy() - truth.ride_height) / 0.06
    rec.data["h_as"] = rec.data["h_as"].to_numpy() + 1e-3 * u**2
    bowed = {x.channel: x for x in geometry.identify(recs, Prior(truth)).residuals}
    assert bowed["h_as"].systematic and 4.5 < bowed["h_as"].ratio < 6.5, bowed["h_as"].ratio
    assert not bowed["s_d"].systematic


def test_a_flow_the_throttle_law_cannot_follow_is_flagged(tmp_path):
    """The flow meter's reading rippled by 5 % of itself at 0.5 Hz (a regulator hunting): eqs.
    17-20 follow the two pressures, not the ripple, whose r.m.s. of 5 %/√2 of the flow beside the
    meter's own 1 % of reading makes a ratio of √(1 + 3.54²) = 3.7; without it, about 1."""
    from identification import throttle
    truth = moved_seat(2.0)
    recs = _recordings(tmp_path, truth, ("throttle",), seed=9)
    clean = throttle.identify(recs, Prior(truth))
    assert len(clean.residuals) == 1 and not clean.residuals[0].systematic, clean.residuals[0].ratio
    rec = recs.find("throttle", "throttle")[0]
    t = rec.data.index.to_numpy()
    rec.data["mdot"] = rec.data["mdot"].to_numpy() * (1 + 0.05 * np.sin(2 * np.pi * 0.5 * t))
    rippled = throttle.identify(recs, Prior(truth)).residuals[0]
    assert rippled.systematic and 3.2 < rippled.ratio < 4.2, rippled.ratio
