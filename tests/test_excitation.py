"""ISO 7096 classes and WNP: target spectra against the published figures, synthesis, checks."""

from __future__ import annotations

import numpy as np
import pytest

from recordings import excitation
from recordings.format import RecordingError

FS = 1000.0

# standards.md §3: peak of G and where, as tabulated (HVLab hvtestspectrum)
PUBLISHED_PEAKS = {"EM1": (2.20, 1.94), "EM2": (2.40, 2.12), "EM3": (1.71, 2.12), "EM4": (0.53, 2.12),
                   "EM5": (0.76, 2.09), "EM6": (0.341, 7.65), "EM7": (5.54, 3.24), "EM8": (0.40, 3.33),
                   "EM9": (0.78, 4.01)}
# r.m.s. targets over the band (EM7's PSD integrates to 2.26 where its target says 2.36)
PUBLISHED_RMS = {"EM1": 1.71, "EM2": 2.05, "EM3": 1.73, "EM4": 0.96, "EM5": 1.94, "EM6": 1.65,
                 "EM7": 2.26, "EM8": 1.05, "EM9": 1.63}


@pytest.mark.parametrize("name", sorted(PUBLISHED_PEAKS))
def test_target_psd_reproduces_the_published_peaks_and_rms(name):
    c = excitation.input_class(name)
    f = np.linspace(0.05, 40, 400_000)
    G = c.psd(f)
    peak, at = PUBLISHED_PEAKS[name]
    assert G.max() == pytest.approx(peak, rel=0.01, abs=0.005)
    assert f[np.argmax(G)] == pytest.approx(at, abs=0.02)
    band = (f >= c.band[0]) & (f <= c.band[1])
    assert np.sqrt(np.trapezoid(G[band], f[band])) == pytest.approx(PUBLISHED_RMS[name], rel=0.01)


def test_wnp_is_flat_between_its_edges_at_the_stated_level():
    c = excitation.input_class("WNP")
    G = c.psd(np.linspace(2.0, 8.0, 50))
    # flat in acceleration well inside 1-12.5 Hz: 4th-order Butterworth edges take 1/(1 + 0.64⁸)
    # = 2.7 % off at 8 Hz and 1/(1 + 0.5⁸) = 0.4 % at 2 Hz
    assert np.ptp(G) / G.max() < 0.03
    f = np.linspace(c.band[0], c.band[1], 100_000)
    assert np.sqrt(np.trapezoid(c.psd(f), f)) == pytest.approx(excitation.WNP_RMS, rel=1e-3)


@pytest.mark.parametrize("name", ["EM3", "EM6", "WNP", "EM1", "EM9"])
def test_synthesised_signal_conforms(name):
    a = excitation.synthesise(name, 180.0, FS, seed=3)
    result = excitation.conformance(a, FS, name)
    assert result.ok, result.problems
    assert abs(result.rms_error) < 0.01
    assert result.worst_psd_deviation < 0.05


def test_conformance_catches_a_wrong_level_a_wrong_class_and_a_long_stroke():
    a = excitation.synthesise("EM3", 180.0, FS, seed=4)
    loud = excitation.conformance(1.2 * a, FS, "EM3")
    assert not loud.ok and any("r.m.s." in p for p in loud.problems) and any("PSD" in p for p in loud.problems)
    other = excitation.conformance(a, FS, "EM6")
    assert not other.ok
    short_shaker = excitation.conformance(a, FS, "EM3", stroke_limit=0.05)
    assert any("stroke" in p for p in short_shaker.problems)
    with pytest.raises(RecordingError, match="too short"):
        excitation.conformance(a[: int(30 * FS)], FS, "EM3")


def test_same_seed_same_signal():
    a = excitation.synthesise("EM6", 60.0, FS, seed=7)
    assert np.array_equal(a, excitation.synthesise("EM6", 60.0, FS, seed=7))
    assert not np.array_equal(a, excitation.synthesise("EM6", 60.0, FS, seed=8))


def test_displacement_integrates_twice():
    t = np.arange(0, 20.0, 1 / FS)
    x = 0.01 * np.sin(2 * np.pi * 2.0 * t)  # 20 s holds whole cycles, so the FFT sees it exactly
    a = -((2 * np.pi * 2.0) ** 2) * x
    np.testing.assert_allclose(excitation.displacement(a, FS), x - x[0], atol=1e-9)


def test_em3_platform_displacement_is_about_12_mm_rms():
    # standards.md §3: platform displacement r.m.s. ≈ 12 mm (EM3), ≈ 1.3 mm (EM6)
    for name, rms in (("EM3", 0.012), ("EM6", 0.0013)):
        x = excitation.displacement(excitation.synthesise(name, 180.0, FS, seed=5), FS)
        assert np.std(x) == pytest.approx(rms, rel=0.15)


def test_unknown_class_refused():
    with pytest.raises(RecordingError, match="unknown excitation 'EM10'"):
        excitation.input_class("EM10")
