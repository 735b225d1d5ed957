"""The report's parts on their own: pooled transmissibility and its random-error band, numbers
rounded to their standard error, Markdown cells, the laboratory's limits and their verdicts,
provenance."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from pipeline import provenance
from pipeline.rounding import md_table, significant, with_stderr
from recordings.spectra import spectra
from validation import checks
from validation.limits import COHERENCE_MIN, Limits, LimitsError, load
from validation.metrics import RunMean, Transmissibility, pooled, transmissibility

FS = 200.0


def _system(seed: int, seconds: float = 160.0, noise: float = 0.5):
    """A platform noise through a 2nd-order low-pass (1.5 Hz, ζ 0.2) plus output noise: x, y, true H."""
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(int(seconds * FS))
    w0, zeta = 2 * np.pi * 1.5, 0.2
    b, a = signal.bilinear([w0**2], [1, 2 * zeta * w0, w0**2], FS)
    y = signal.lfilter(b, a, x)
    return x, y + noise * rng.standard_normal(x.size), (b, a)


def test_pooled_spectra_are_one_welch_estimate_over_every_runs_segments():
    runs = [_system(seed) for seed in (1, 2, 3)]
    parts = [transmissibility(x, y, FS) for x, y, _ in runs]
    t = pooled(parts)
    # independently: every segment of every run, conj(X)·Y averaged over all of them
    X = np.concatenate([spectra(FS, x, y).X[0] for x, y, _ in runs])
    Y = np.concatenate([spectra(FS, x, y).X[1] for x, y, _ in runs])
    G_xy = np.mean(np.conj(X) * Y, axis=0)
    G_xx = np.mean(np.abs(X) ** 2, axis=0)
    G_yy = np.mean(np.abs(Y) ** 2, axis=0)
    assert t.averages == X.shape[0] == sum(p.averages for p in parts)
    np.testing.assert_allclose(t.coherence[1:-1], (np.abs(G_xy) ** 2 / (G_xx * G_yy))[1:-1], rtol=1e-10)
    np.testing.assert_allclose(t.H1[1:-1], (G_xy / G_xx)[1:-1], rtol=1e-10)
    np.testing.assert_allclose(np.abs(t.H2[1:-1]), (G_yy / np.abs(G_xy))[1:-1], rtol=1e-10)
    # and it is not the mean of the runs' coherences: that is biased up by fewer averages
    mean_of_runs = np.mean([p.coherence for p in parts], axis=0)
    assert np.mean(mean_of_runs[t.band(5, 20)]) > np.mean(t.coherence[t.band(5, 20)])


def test_the_95_percent_band_of_H1_covers_the_true_transfer_at_about_95_percent_of_frequencies():
    x, y, (b, a) = _system(7, seconds=400.0)
    t = transmissibility(x, y, FS)
    m = t.band(0.5, 20.0)
    _, h = signal.freqz(b, a, worN=t.f[m], fs=FS)
    eps = t.random_error()[m]
    inside = np.abs(np.abs(t.H1[m]) - np.abs(h)) <= 2 * eps * np.abs(t.H1[m])
    # a normal approximation's 2σ band: 95.4 % expected; allow the binomial spread of the 313 frequencies
    # (±3 σ of a proportion, 3.6 %) and the approximation's bias at low coherence (measured: 94.6 %)
    assert 0.90 <= inside.mean() <= 0.995, inside.mean()
    # the formula itself (Bendat & Piersol): at γ² = 0.9 with 63 averages, √0.1 / (√0.9 · √126); the
    # band's (Transmissibility.random_error) and the check's (checks.ha_random_error) alike
    want = math.sqrt(0.1) / (math.sqrt(0.9) * math.sqrt(126))
    assert checks.ha_random_error(63, 0.9) == pytest.approx(want)
    one = np.ones(3)
    t09 = Transmissibility(np.arange(3.0), one, one, np.full(3, math.sqrt(0.9), complex), 63)
    np.testing.assert_allclose(t09.random_error(), want)


@pytest.mark.parametrize(("value", "stderr", "text", "se"), [
    (214710.68967766108, 304.49, "214710", "300"),  # the k_ff: to the tens
    (1.3220126984209279, 2.0764e-4, "1.32201", "0.00021"),
    (0.0419967, 2.1e-6, "0.0419967", "0.0000021"),
    (817976371.99, 5984390.3, "8.180e+08", "0.060e+08"),  # by hand: 6.0e6 = 0.060e8, so 8.180e8
    (1.23456, 0.0996, "1.23", "0.10"),  # the error rounds up a decade: its last digit at 10⁻²
    (123456, 996, "123500", "1000"),
    (5e-4, 0.0996, "0.00", "0.10"),  # an error larger than the value sets the notation
    (-2.5, 0.13, "-2.50", "0.13"),
    (1.0, 1e-20, "1", "1e-20"),  # no 21 decimals
    (5.0, None, "5", None),
    (5.0, float("nan"), "5", None),
])
def test_a_value_is_rounded_to_two_digits_of_its_standard_error(value, stderr, text, se):
    assert with_stderr(value, stderr) == (text, se)


def test_a_float_artefact_is_rounded_away():
    assert significant(0.0014999999999999998) == 0.0015  # the V_add
    assert significant(2.675, 3) == 2.67 or significant(2.675, 3) == 2.68  # binary ties either way
    assert significant(0.0) == 0.0


def test_markdown_cells_are_escaped_and_rows_must_fit_the_header():
    lines = md_table(["|H1| measured", "name"], [[1.5, 'seat "42" C:\\lab | x']])
    assert lines[0] == "| \\|H1\\| measured | name |"
    assert lines[1] == "|---|---|"
    assert lines[2] == '| 1.5 | seat "42" C:\\\\lab \\| x |'
    with pytest.raises(ValueError, match="a row of 1 cells under a header of 2"):
        md_table(["a", "b"], [[1]])


@dataclass
class _Condition:
    seat: str
    load: float
    excitation: str
    seats: tuple[float, ...]

    @property
    def runs(self):
        return self.seats

    def mean(self, what, which):
        assert (what, which) == ("seat", "measured")
        return RunMean(float(np.mean(self.seats)), self.seats)


@dataclass
class _Resonance:
    path: Path
    f_measured: float
    H_measured: float


def test_acceptance_against_the_labs_limits_passes_fails_and_says_what_is_not_set(tmp_path):
    conds = [_Condition("conventional", 100, "EM3", (0.78, 0.79, 0.80)),
             _Condition("conventional", 100, "EM6", (0.40, 0.41, 0.42)),
             _Condition("conventional", 100, "WNP", (0.5, 0.5, 0.5))]
    peaks = [_Resonance(Path("damping_a.mcap"), 1.8, 2.4), _Resonance(Path("damping_b.mcap"), 1.2, 1.9)]
    found = checks.acceptance(conds, peaks, Limits({"EM3": 0.8, "EM6": 0.5}, 2.0, source="QA-1", path="l.toml"))
    verdicts = {c.name: c.passed for c in found}
    assert verdicts == {"acceptance, SEAT, conventional 100 kg EM3": True,  # 0.79 ≤ 0.8
                        "acceptance, SEAT, conventional 100 kg EM6": True,
                        "acceptance, SEAT": None,  # WNP: not set
                        "acceptance, damping test peak, damping_a.mcap": False,
                        "acceptance, damping test peak, damping_b.mcap": True}
    assert all(c.source == "QA-1 (l.toml)" for c in found if c.passed is not None)
    assert "sets no SEAT limit for WNP" in next(c.detail for c in found if c.name == "acceptance, SEAT")
    (none,) = checks.acceptance(conds, peaks, Limits())
    assert not none.applicable and "no limits file" in none.detail


@pytest.mark.parametrize(("text", "message"), [
    ("[seat]\nEM3 = 0\n", "[seat] EM3 must be a positive number, got 0"),
    ("[seat]\nEM3 = true\n", "[seat] EM3 must be a positive number, got True"),
    ("[damping]\npeak = 'two'\n", "[damping] peak must be a positive number, got 'two'"),
    ("[damping]\nmax = 2\n", "[damping] takes one key, peak"),
    ("coherence_min = 1.2\n", "coherence_min must be a number between 0 and 1, got 1.2"),
    ("seat_limit = 1\n", "unknown key 'seat_limit'"),
    ("[seat\n", "not valid TOML"),
])
def test_a_bad_limits_file_is_one_line_naming_file_and_key(tmp_path, text, message):
    path = tmp_path / "limits.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(LimitsError) as err:
        load(path)
    assert str(err.value).startswith(f"{path}: ") and message in str(err.value) and "\n" not in str(err.value)


def test_a_limits_file_read_whole():
    here = Path(__file__).with_name("golden") / "limits_example.toml"
    lim = load(here)
    assert lim.seat == {"EM3": 0.9, "EM6": 0.6} and lim.damping_peak == 2.0 and lim.coherence_min == 0.75
    assert lim.source and lim.path == str(here)
    assert Limits().coherence_min == COHERENCE_MIN == 0.8  # issue 15's default


def test_provenance_names_inputs_by_hash_and_takes_a_fixed_date(tmp_path, monkeypatch):
    f = tmp_path / "a.bin"
    f.write_bytes(b"abc")
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "86400")
    p = provenance.collect([f], ["python -m pipeline", "validate", "--out", "o u t"])
    # SHA-256("abc"), FIPS 180-2's example
    assert p.inputs[0].sha256 == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    assert p.date == "1970-01-02T00:00:00Z"
    assert p.command == "python -m pipeline validate --out 'o u t'"
    assert p.package.startswith("seat-rig ")
    assert provenance.Provenance.from_dict(p.to_dict()) == p


def test_every_field_of_the_summary_schema_is_documented():
    from dataclasses import fields

    from pipeline import summary as S

    doc = (Path(__file__).resolve().parents[1] / "docs" / "summary.md").read_text(encoding="utf-8")
    for cls in (S.Summary, S.TestSheet, S.Parameter, S.Condition, S.Run, S.Damping, S.Check, S.Figure,
                S.Provenance):
        for f in fields(cls):
            assert f"`{f.name}`" in doc, f"{cls.__name__}.{f.name} is not in docs/summary.md"


def _second_order(zeta: float, seed: int = 3, seconds: float = 320.0):
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(int(seconds * FS))
    w0 = 2 * np.pi * 1.5
    b, a = signal.bilinear([w0**2], [1, 2 * zeta * w0, w0**2], FS)
    return x, signal.lfilter(b, a, x) + 0.5 * rng.standard_normal(x.size)


def test_the_resonance_is_a_coherent_amplifying_peak_and_ripple_is_none():
    from validation.metrics import coherent_peak

    x, y = _second_order(0.2)
    f, ha = coherent_peak(transmissibility(x, y, FS), (0.5, 5.0), 0.8)
    # a 2nd-order low-pass peaks at f0·√(1 − 2ζ²) with |H| = 1/(2ζ√(1 − ζ²)); Ha adds the output noise,
    # √(|H|² + σ_n²/σ_x²) with both noises white
    assert f == pytest.approx(1.5 * math.sqrt(1 - 2 * 0.2**2), abs=0.0625)
    assert ha == pytest.approx(math.sqrt((1 / (2 * 0.2 * math.sqrt(1 - 0.2**2))) ** 2 + 0.25), rel=0.05)
    x, y = _second_order(1.0)  # critically damped: |H| ≤ 1 everywhere, the estimate's ripple is no resonance
    assert coherent_peak(transmissibility(x, y, FS), (0.5, 5.0), 0.8) is None
