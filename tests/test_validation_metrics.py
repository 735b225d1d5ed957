"""Validation metrics against the standards and against signals whose answer is known by hand."""

from __future__ import annotations

import numpy as np
import pytest

import seat
import validation
from pipeline.validate import intended_a_w
from recordings import excitation
from validation.exposure import ACTION_VALUE, LIMIT_VALUE, a8, a8_combined, time_to_reach
from validation.metrics import psd, run_mean, transmissibility

FS = 1000.0

# ISO 2631-1:1997 Table 3, |Wk| × 1000 at the nominal one-third-octave frequencies (standards.md §1)
ISO_2631_TABLE3 = {0.5: 418, 1.0: 482, 2.0: 531, 4.0: 967, 6.3: 1054, 8.0: 1036, 12.5: 902, 20.0: 636, 80.0: 132}


@pytest.mark.parametrize(("f", "value"), ISO_2631_TABLE3.items())
def test_wk_matches_the_standards_table(f, value):
    assert abs(validation.wk(f)) * 1000 == pytest.approx(value, abs=0.6)  # the table is rounded to 1


def test_wk_is_a_complex_response_that_vanishes_at_dc_and_rolls_off():
    h = validation.wk(np.array([0.0, 4.0, 1000.0]))
    assert h.dtype.kind == "c" and h[0] == 0
    assert abs(h[2]) < 0.01 * abs(h[1])


def test_wk_as_a_digital_filter_keeps_the_analogue_response():
    # bilinear, each stage prewarped at its corner f_c: at f the stage sees f moved by
    # |x² − x_c²|/3 (x = πf/fs). The stages at 0.4, 3.35 and 12.5 Hz: at most x²/3 up to a band top
    # above them, with a log-magnitude slope of at most 2 together (40 dB/decade); the 100 Hz stage:
    # moved by up to x_2²/3, its log-slope 2(f/f2)² at most below f2, so x²·2/3 again. The limit is
    # the sum, 4(πf/fs)²/3 at the band's top: 0.53 % to 20 Hz, 3.3 % to 50 Hz at 1000 Hz. The
    # corners are checked exactly after, which a filter without prewarping fails.
    from scipy import signal

    from validation.weighting import WK

    fs = 1000.0
    for top, limit in ((20.0, 4 * (np.pi * 20 / fs) ** 2 / 3), (50.0, 4 * (np.pi * 50 / fs) ** 2 / 3)):
        f = np.geomspace(0.5, top, 200)
        _, h = signal.sosfreqz(WK.digital(fs), worN=f, fs=fs)
        assert np.max(np.abs(np.abs(h) / np.abs(validation.wk(f)) - 1)) <= limit, top
    for (num, den), row, f_c in zip(WK.sections(), WK.digital(fs), (WK.f1, WK.f2, WK.f4, WK.f6), strict=True):
        _, h = signal.sosfreqz(row[None], worN=[f_c], fs=fs)  # each stage at its prewarped corner: exact
        assert abs(h[0]) == pytest.approx(abs(np.polyval(num, 2j * np.pi * f_c) / np.polyval(den, 2j * np.pi * f_c)),
                                          rel=1e-9)


def sine(f: float, amplitude: float, seconds: float = 100.0) -> np.ndarray:
    t = np.arange(round(seconds * FS)) / FS
    return amplitude * np.sin(2 * np.pi * f * t)


def test_a_seat_that_passes_the_platform_through_has_seat_1():
    acc = excitation.synthesise("EM3", 120.0, FS, 7)
    assert validation.seat_factor(acc, acc, FS) == pytest.approx(1.0, rel=1e-12)
    assert validation.seat_factor(acc, 0.4 * acc, FS) == pytest.approx(0.4, rel=1e-12)


def test_seat_of_two_tones_from_the_standards_weights():
    # platform: 1 m/s² at 1 Hz and 1 m/s² at 8 Hz; seat: 1.5 at 1 Hz, 0.2 at 8 Hz. With the
    # table's |Wk| (0.482, 1.036) a_w² = Σ (|Wk| A)² / 2 for each, by hand.
    platform = sine(1.0, 1.0) + sine(8.0, 1.0)
    seat_acc = sine(1.0, 1.5) + sine(8.0, 0.2)
    expected = np.sqrt(((0.482 * 1.5) ** 2 + (1.036 * 0.2) ** 2) / (0.482**2 + 1.036**2))
    assert validation.seat_factor(platform, seat_acc, FS) == pytest.approx(expected, rel=2e-3)
    assert validation.weighted_rms(platform, FS) == pytest.approx(np.sqrt((0.482**2 + 1.036**2) / 2), rel=2e-3)


def test_vdv_of_a_sine_is_its_closed_form():
    # a_w = |Wk(4)| A sin: ∫ a_w⁴ dt = (|Wk| A)⁴ · 3T/8
    T, A = 100.0, 2.0
    expected = 0.967 * A * (3 * T / 8) ** 0.25
    assert validation.vdv(sine(4.0, A, T), FS) == pytest.approx(expected, rel=2e-3)


def test_time_domain_and_spectral_seat_agree_within_2_percent():
    acc = excitation.synthesise("EM3", 180.0, FS, 3)
    a_seat = seat.simulate(seat.conventional(), acc, FS, 100.0)["x_ddot"].to_numpy()
    t, s = validation.seat_factor(acc, a_seat, FS), validation.seat_factor_spectral(acc, a_seat, FS)
    assert s == pytest.approx(t, rel=0.02)


def test_welch_psd_of_a_synthesised_em3_matches_its_target():
    cls = excitation.input_class("EM3")
    f, g = psd(excitation.synthesise(cls, 180.0, FS, 11), FS)
    edges = np.arange(1.0, 11.0, 0.5)  # 0.5 Hz bands (8 Welch bins each)
    peak = cls.psd(np.linspace(*cls.band, 4000)).max()
    for lo in edges:
        m = (f >= lo) & (f < lo + 0.5)
        assert abs(g[m].mean() - cls.psd(f[m]).mean()) <= 0.10 * peak, f"{lo} Hz"


def test_h1_and_ha_of_a_linear_filter_with_output_noise():
    rng = np.random.default_rng(5)
    x = rng.normal(size=200_000)
    y = 0.5 * x + 0.05 * rng.normal(size=x.size)  # gain 0.5 plus uncorrelated output noise
    t = transmissibility(x, y, FS)
    band = t.band(1.0, 100.0)
    assert np.median(np.abs(t.H1[band])) == pytest.approx(0.5, rel=0.01)  # H1 is unbiased for output noise
    assert np.median(t.Ha[band]) == pytest.approx(np.sqrt(0.25 + 0.0025), rel=0.01)  # Ha includes it
    assert np.median(t.coherence[band]) == pytest.approx(0.25 / 0.2525, rel=0.01)


def test_intended_input_matches_the_derived_weighted_rms():
    assert intended_a_w("EM3") == pytest.approx(1.13, abs=0.01)  # standards.md §3, derived
    assert intended_a_w("EM6") == pytest.approx(1.64, abs=0.01)


def test_exposure_against_the_directive():
    assert a8(0.8, 4 * 3600) == pytest.approx(0.8 / np.sqrt(2))
    assert a8_combined([(1.0, 2 * 3600), (0.5, 4 * 3600)]) == pytest.approx(np.sqrt((2 + 0.25 * 4) / 8))
    assert time_to_reach(ACTION_VALUE, 0.5) == pytest.approx(8 * 3600)
    assert time_to_reach(LIMIT_VALUE, 2.3) == pytest.approx(2 * 3600)


def test_iso_10326_run_mean_flags_a_spread_over_5_percent():
    assert run_mean([1.0, 1.02, 0.98]).consistent
    bad = run_mean([1.0, 1.0, 1.2])
    assert not bad.consistent and bad.spread == pytest.approx((1.2 - 3.2 / 3) / (3.2 / 3))  # 12.5 %


def test_a_check_given_a_numpy_verdict_still_counts_as_failed():
    """A verdict computed with numpy (np.False_) must fail the run: `is False` does not see it."""
    from validation.checks import Check

    c = Check("x", np.float64(2.0) <= 1.0, "detail")
    assert c.passed is False and "FAIL" in c.line()
