"""The LQ limit of eq. 1 (optimisation.lq_limit) against closed forms and the optimality it claims."""

from __future__ import annotations

import numpy as np
import pytest

from optimisation import lq_limit as lq
from recordings import excitation
from recordings.excitation import CLASSES, wnp
from validation.metrics import rms
from validation.weighting import WK, weight

RATIOS = np.logspace(1, 7, 13)  # c2 / c1 [1/s⁴]: travels from about 0.1 m down to 1 mm under the classes


def _response(f: lq.Filter, hz: np.ndarray) -> np.ndarray:
    return np.array([(f.C @ np.linalg.solve(2j * np.pi * x * np.eye(f.order) - f.A, f.B))[0, 0] + f.D for x in hz])


@pytest.mark.parametrize("cls", [CLASSES["EM3"], CLASSES["EM6"], CLASSES["WNP"], wnp("paper-fit")],
                         ids=lambda c: c.name)
def test_the_shaping_filter_gives_the_class_psd(cls):
    """One-sided G(f) = 2 W |H(j2πf)|² against the class's own PSD (recordings.excitation)."""
    source = lq.shaped(cls)
    hz = np.logspace(-1, 2, 60)
    np.testing.assert_allclose(2 * source.W * np.abs(_response(source.shaping, hz)) ** 2, cls.psd(hz), rtol=1e-9)


def test_the_weighting_filter_is_wk():
    hz = np.logspace(-1, 2.5, 60)
    np.testing.assert_allclose(_response(lq.Filter.cascade(WK.sections()), hz), WK.response(hz), rtol=1e-10)


def test_a_passive_isolator_under_white_noise_against_its_closed_form():
    """z̈ + 2ζω ż + ω² z = −a_p, a_p white of intensity W: E[z²] = W / (4ζω³), E[ẍ²] = Wω (1/(4ζ) + ζ)."""
    W = 0.3
    for hz, zeta in ((1.0, 0.2), (2.0, 0.7), (0.7, 1.3)):
        w = 2 * np.pi * hz
        p = lq.passive(lq.white(W), w * w, 2 * zeta * w)
        assert p.travel == pytest.approx(np.sqrt(W / (4 * zeta * w**3)), rel=1e-9)
        assert p.acceleration == pytest.approx(np.sqrt(W * w * (1 / (4 * zeta) + zeta)), rel=1e-9)


def test_the_lq_front_under_white_noise_is_the_closed_form_within_1_percent():
    """docs/optimisation.md: the optimum is ζ = 1/√2, ω = (c2/c1)^(1/4), and σ_a = (√3/2) W^(2/3) σ_z^(−1/3)."""
    W = 0.5
    for point in lq.front(lq.white(W), RATIOS):
        assert point.acceleration == pytest.approx(lq.closed_form_acceleration(W, point.travel), rel=0.01)
        assert point.travel == pytest.approx(np.sqrt(W / (2 * np.sqrt(2) * point.ratio ** 0.75)), rel=0.01)


def _cost(p: lq.Point, ratio: float, weighted: bool) -> float:
    if weighted:
        return p.weighted**2 + lq.UNWEIGHTED_SHARE * p.acceleration**2 + ratio * p.travel**2
    return p.acceleration**2 + ratio * p.travel**2


@pytest.mark.parametrize("source", [lq.white(0.5), lq.shaped(CLASSES["EM3"]), lq.shaped(CLASSES["EM6"]),
                                    lq.shaped(wnp("paper-fit"))], ids=lambda s: s.name)
@pytest.mark.parametrize("weighted", [False, True], ids=["unweighted", "Wk"])
def test_no_passive_linear_design_lies_below_the_lq_optimum(source, weighted):
    """Random passive seats (0.5-4 Hz, ζ 0.05-1.5): eq. 1's cost never below the LQ optimum's at
    the same c2/c1, and the LQ front's acceleration at a design's own travel never above its."""
    rng = np.random.default_rng(18)
    ratios = np.logspace(0, 8, 17)
    optima = [lq.optimal(source, r, weighted) for r in ratios]
    for _ in range(25):
        w = 2 * np.pi * rng.uniform(0.5, 4.0)
        design = lq.passive(source, w * w, 2 * rng.uniform(0.05, 1.5) * w)
        for r, best in zip(ratios, optima, strict=True):
            assert _cost(design, r, weighted) >= _cost(best, r, weighted) * (1 - 1e-9)
    if not weighted:
        travel = np.array([p.travel for p in optima])
        accel = np.array([p.acceleration for p in optima])
        order = np.argsort(travel)
        for _ in range(25):
            w = 2 * np.pi * rng.uniform(0.5, 4.0)
            design = lq.passive(source, w * w, 2 * rng.uniform(0.05, 1.5) * w)
            if travel.min() <= design.travel <= travel.max():
                limit = np.exp(np.interp(np.log(design.travel), np.log(travel[order]), np.log(accel[order])))
                assert design.acceleration >= limit * 0.99  # 1 %: the front interpolated between 17 points


@pytest.mark.parametrize("cls", [CLASSES["EM3"], CLASSES["EM6"], wnp("paper-fit")], ids=lambda c: c.name)
@pytest.mark.parametrize("weighted", [False, True], ids=["unweighted", "Wk"])
def test_the_closed_loop_on_the_sweeps_realisation_agrees_with_its_covariance_within_2_percent(cls, weighted):
    """Issue 18's 2 % between the covariance and the controlled system simulated on the record the
    sweep uses (120 s at 1 kHz, seed 1): travel and Wk-weighted acceleration at every c2/c1, the
    unweighted acceleration against the covariance's where it is the cost's, and everywhere
    against the part of the covariance's below the record's 500 Hz. (With Wk in the cost the
    optimum's unweighted acceleration carries content above 500 Hz, which the covariance counts
    and no 1 kHz record can hold: 13 % for EM6.)"""
    fs, duration = 1000.0, 120.0
    source, X = lq.shaped(cls), excitation.spectrum(cls, duration, fs, 1)
    for ratio in (1e1, 1e3, 1e5, 1e7):
        K = lq.gain(source, ratio, weighted)
        expected = lq.closed_loop(source, K, ratio)
        z, v = lq.response(source, K, X, round(duration * fs), fs)
        assert rms(z) == pytest.approx(expected.travel, rel=0.02)
        assert rms(weight(v, fs)) == pytest.approx(expected.weighted, rel=0.02)
        if not weighted:
            assert rms(v) == pytest.approx(expected.acceleration, rel=0.02)
        assert rms(v) == pytest.approx(lq.acceleration_in_band(source, K, round(duration * fs), fs), rel=0.02)


def test_the_spectrum_is_the_records_before_its_tapers():
    fs, duration, n = 1000.0, 30.0, 30000
    record = excitation.synthesise("EM3", duration, fs, 4)
    again = np.fft.irfft(excitation.spectrum("EM3", duration, fs, 4), n)
    inner = slice(round(excitation.TAPER_S * fs), -round(excitation.TAPER_S * fs))
    np.testing.assert_allclose(again[inner], record[inner], rtol=0, atol=1e-12 * np.abs(record).max())
