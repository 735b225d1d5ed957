"""Platform excitations: the ISO 7096 input classes EM1-EM9, the paper's WNP, and their checks.

Target PSDs follow ``../shared/standards.md`` §3 (as implemented by the ISVR HVLab toolbox):
G(f) = A·|Π HP_i(s)·Π LP_j(s)|² [(m/s²)²/Hz], Butterworth sections. Signals are synthesised from a
seed by random-phase synthesis in the frequency domain (each FFT bin has the amplitude of the
target and a random phase), rescaled to the class's r.m.s. target in its band, and tapered 0.5 s
at both ends, as HVLab does.

WNP ("white, band limited noise 1-12.5 Hz"): the paper gives neither its level nor whether it is
flat in acceleration or displacement. Assumed here: flat in acceleration between 4th-order
Butterworth edges at 1 and 12.5 Hz, r.m.s. :data:`WNP_RMS` over 0.89-17.78 Hz. The level is
calibrated to the paper's Table 1 travel (71 mm peak-to-peak, conventional seat, 100 kg) by
``python -m validation.calibration``; the shape remains an assumption.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from recordings.format import RecordingError

# Butterworth sections: quality factors of the 2nd-order stages of each order
_BUTTER_Q = {2: (0.7071,), 4: (0.541, 1.306), 8: (0.510, 0.601, 0.900, 2.563)}
TAPER_S = 0.5
WNP_RMS = 2.745  # m/s², calibrated to Table 1's 71 mm by `python -m validation.calibration`


@dataclass(frozen=True)
class InputClass:
    """A target platform-acceleration spectrum."""

    name: str
    hp_order: int
    hp_hz: float
    lp_order: int
    lp_hz: float
    A: float  # (m/s²)²/Hz
    rms: float  # m/s², the r.m.s. target over the band
    band: tuple[float, float]  # Hz
    peak: tuple[float, float] | None = None  # (G_max, f at it) as tabulated, for checking
    slope: float = 0.0  # the flat part tilted as (f / 1 Hz)^slope: 0 flat acceleration, 2 flat velocity

    def psd(self, f: np.ndarray) -> np.ndarray:
        """Target one-sided PSD G(f) [(m/s²)²/Hz]."""
        f = np.asarray(f, dtype=float)
        s = 2j * np.pi * f
        g = self.A * np.abs(_sections(s, self.hp_order, self.hp_hz, "hp")
                            * _sections(s, self.lp_order, self.lp_hz, "lp")) ** 2
        if self.slope:
            with np.errstate(divide="ignore"):
                g = g * np.where(f > 0, np.abs(f) ** self.slope, 0.0)
        return g


def section_polynomials(order: int, fc: float, kind: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """(numerator, denominator) in s, highest power first, of each Butterworth section that
    :func:`_sections` evaluates (their product is the edge): what a shaping filter of the class is
    built from, one section after another."""
    wn = 2 * np.pi * fc
    if order == 1:
        return [((np.array([wn]) if kind == "lp" else np.array([1.0, 0.0])), np.array([1.0, wn]))]
    return [(np.array([wn * wn]) if kind == "lp" else np.array([1.0, 0.0, 0.0]), np.array([1.0, wn / q, wn * wn]))
            for q in _BUTTER_Q[order]]


def _sections(s: np.ndarray, order: int, fc: float, kind: str) -> np.ndarray:
    wn = 2 * np.pi * fc
    h = np.ones_like(s)
    with np.errstate(divide="ignore", invalid="ignore"):
        if order == 1:
            h = h * (wn / (s + wn) if kind == "lp" else s / (s + wn))
            return h
        for q in _BUTTER_Q[order]:
            den = s * s + wn * s / q + wn * wn
            h = h * (wn * wn / den if kind == "lp" else s * s / den)
    return h


CLASSES: dict[str, InputClass] = {c.name: c for c in (
    InputClass("EM1", 4, 1.5, 4, 2.5, 2.82, 1.71, (0.89, 11.22), (2.20, 1.94)),
    InputClass("EM2", 4, 1.5, 4, 3.0, 2.72, 2.05, (0.89, 11.22), (2.40, 2.12)),
    InputClass("EM3", 4, 1.5, 4, 3.0, 1.93, 1.73, (0.89, 11.22), (1.71, 2.12)),
    InputClass("EM4", 4, 1.5, 4, 3.0, 0.60, 0.96, (0.89, 11.22), (0.53, 2.12)),
    InputClass("EM5", 4, 1.5, 1, 3.5, 1.11, 1.94, (0.89, 17.78), (0.76, 2.09)),
    InputClass("EM6", 2, 6.5, 2, 9.0, 0.79, 1.65, (0.89, 17.78), (0.341, 7.65)),
    # EM7: the table gives 2.36 m/s² while its PSD integrates to 2.26; the band is not stated
    InputClass("EM7", 8, 3.0, 8, 3.5, 9.25, 2.36, (0.89, 17.78), (5.54, 3.24)),
    InputClass("EM8", 4, 3.0, 2, 3.0, 1.45, 1.05, (0.89, 17.78), (0.40, 3.33)),
    InputClass("EM9", 4, 3.5, 2, 4.0, 2.10, 1.63, (0.89, 17.78), (0.78, 4.01)),
    InputClass("WNP", 4, 1.0, 4, 12.5, 1.0, WNP_RMS, (0.89, 17.78)),
)}


def _level_for_rms(c: InputClass) -> InputClass:
    """The same shape with A set so that the PSD integrates to the r.m.s. target over the band."""
    f = np.linspace(c.band[0], c.band[1], 20001)
    unit = replace(c, A=1.0, peak=None)
    return replace(unit, A=c.rms**2 / float(np.trapezoid(unit.psd(f), f)))


def shaped(c: InputClass, **changes: float) -> InputClass:
    """``c`` with some of its shape (``hp_hz``, ``lp_hz``, ``slope``, orders) or its ``rms``
    changed, its level set again from the r.m.s. over its band."""
    return _level_for_rms(replace(c, **changes))


CLASSES["WNP"] = _level_for_rms(CLASSES["WNP"])

# WNP as the paper's Table 1 implies it (docs/paper.md §3): flat acceleration with its upper
# 4th-order edge at lp_hz [Hz] and its r.m.s. [m/s²] over 0.89-17.78 Hz, fitted with the
# conventional seat's δ_d to the six simulated figures by `python -m pipeline paper` (rounded to
# their standard errors). The other explanation, a tilted flat part, fitted as well and lost on
# the held-out Table 2 (docs/paper.md §4).
WNP_PAPER_FIT = {"lp_hz": 7.48, "rms": 2.16}
WNP_VARIANTS = ("flat", "paper-fit")


def wnp(variant: str = "flat") -> InputClass:
    """The paper's WNP as ``variant``: "flat" (the project's first assumption, calibrated to
    71 mm) or "paper-fit" (:data:`WNP_PAPER_FIT`)."""
    if variant == "flat":
        return CLASSES["WNP"]
    if variant == "paper-fit":
        return shaped(CLASSES["WNP"], **WNP_PAPER_FIT)
    raise RecordingError(f"WNP variant {variant!r}: one of {', '.join(WNP_VARIANTS)}")


def declared_class(name: str, spec: dict, origin: str) -> InputClass:
    """A laboratory's own excitation from its campaign file: ``like`` (a class whose shape it
    takes, default WNP) with any of ``hp_order``, ``hp_hz``, ``lp_order``, ``lp_hz`` (Butterworth
    edges of a flat acceleration spectrum), ``band_hz`` and ``rms`` [m/s² over the band] changed;
    its level follows from its r.m.s. over its band."""
    where = f"{origin} [excitations.{name}]"
    known = {"like", "hp_order", "hp_hz", "lp_order", "lp_hz", "band_hz", "rms"}
    extra = sorted(set(spec) - known)
    if extra:
        raise RecordingError(f"{where}: unknown key {extra[0]!r} (known: {', '.join(sorted(known))})")
    like = spec.get("like", "WNP")
    if like not in CLASSES:
        raise RecordingError(f"{where}: like = {like!r} is not a class (known: {', '.join(CLASSES)})")
    base = CLASSES[like]
    values = {"hp_order": base.hp_order, "hp_hz": base.hp_hz, "lp_order": base.lp_order, "lp_hz": base.lp_hz,
              "rms": base.rms}
    for key in values:
        if key in spec:
            v = spec[key]
            order = key.endswith("order")
            ok = (v in _BUTTER_Q or v == 1) if order else (isinstance(v, (int, float)) and not isinstance(v, bool)
                                                            and v > 0)
            if not ok:
                what = "an order of 1, 2, 4 or 8" if order else "a positive number"
                raise RecordingError(f"{where}: {key} = {v!r} is not {what}")
            values[key] = int(v) if order else float(v)
    band = spec.get("band_hz", list(base.band))
    if not (isinstance(band, list) and len(band) == 2 and all(isinstance(b, (int, float)) and b > 0 for b in band)
            and band[0] < band[1]):
        raise RecordingError(f"{where}: band_hz = {band!r}: write [low, high] in Hz, low < high")
    return _level_for_rms(InputClass(name, values["hp_order"], values["hp_hz"], values["lp_order"], values["lp_hz"],
                                     1.0, values["rms"], (float(band[0]), float(band[1]))))


def input_class(name: str) -> InputClass:
    """The class ``name`` (EM1-EM9 or WNP)."""
    if name not in CLASSES:
        raise RecordingError(f"unknown excitation {name!r} (known: {', '.join(CLASSES)})")
    return CLASSES[name]


def band_rms(x: np.ndarray, fs: float, band: tuple[float, float]) -> float:
    """r.m.s. of x within ``band`` [Hz], from its FFT."""
    X = np.fft.rfft(x)
    f = np.fft.rfftfreq(x.size, 1 / fs)
    w = np.where((f >= band[0]) & (f <= band[1]), 2.0, 0.0)
    w[0] = 0.0
    if x.size % 2 == 0:
        w[-1] = min(w[-1], 1.0)
    return float(np.sqrt(np.sum(w * np.abs(X) ** 2)) / x.size)


def _draw(c: InputClass, duration: float, fs: float, seed: int, random_amplitude: bool) -> np.ndarray:
    """The rfft bins of a record of ``c`` drawn from ``seed``, before its level and tapers."""
    n = round(duration * fs)
    if n < 4 * round(TAPER_S * fs):
        raise RecordingError(f"duration: {duration!r} s is too short for an excitation at {fs!r} Hz")
    rng = np.random.default_rng(seed)
    f = np.fft.rfftfreq(n, 1 / fs)
    amplitude = np.sqrt(c.psd(f) * (fs / n) / 2) * n
    amplitude[0] = 0.0
    X = amplitude * np.exp(2j * np.pi * rng.random(f.size))
    if random_amplitude:
        X *= np.sqrt(-np.log1p(-rng.random(f.size)))  # Rayleigh with E[r²] = 1
    return X


def spectrum(cls: InputClass | str, duration: float, fs: float, seed: int, *,
             random_amplitude: bool = False) -> np.ndarray:
    """The rfft of :func:`synthesise`'s record before its tapers: its bins as drawn from ``seed``,
    at the class's r.m.s. over its band (what a linear system's periodic response to the record is
    computed from, optimisation.lq_limit)."""
    c = input_class(cls) if isinstance(cls, str) else cls
    X = _draw(c, duration, fs, seed, random_amplitude)
    return X * (c.rms / band_rms(np.fft.irfft(X, round(duration * fs)), fs, c.band))


def synthesise(cls: InputClass | str, duration: float, fs: float, seed: int, *,
               random_amplitude: bool = False) -> np.ndarray:
    """Platform acceleration [m/s²] with the class's target PSD, from ``seed``.

    Random-phase synthesis: bin k has amplitude √(G(f_k)·Δf/2)·N and a uniform random phase;
    then the r.m.s. in the band is set to the target and 0.5 s cosine tapers close both ends.
    ``random_amplitude`` draws each bin's amplitude from a Rayleigh law of the same mean square
    (a Gaussian process: each realisation's spectrum scatters about the target, as a shaker's
    drive file's does, and :func:`conformance` tells which pass).
    """
    c = input_class(cls) if isinstance(cls, str) else cls
    a = np.fft.irfft(_draw(c, duration, fs, seed, random_amplitude), round(duration * fs))
    a *= c.rms / band_rms(a, fs, c.band)
    m = round(TAPER_S * fs)
    ramp = 0.5 * (1 - np.cos(np.pi * np.arange(m) / m))
    a[:m] *= ramp
    a[-m:] *= ramp[::-1]
    return a


def displacement(acc: np.ndarray, fs: float, f_high_pass: float = 0.3) -> np.ndarray:
    """Platform displacement [m] from its acceleration, integrated twice in the frequency domain.

    Content below ``f_high_pass`` [Hz] (none in the classes' bands) is dropped, so that the
    shaker does not drift; the result starts at 0.
    """
    X = np.fft.rfft(acc)
    f = np.fft.rfftfreq(acc.size, 1 / fs)
    with np.errstate(divide="ignore", invalid="ignore"):
        D = np.where(f >= f_high_pass, -X / (2 * np.pi * f) ** 2, 0.0)
    x = np.fft.irfft(D, acc.size)
    return x - x[0]


@dataclass(frozen=True)
class Conformance:
    """The outcome of :func:`conformance`."""

    ok: bool
    rms: float  # m/s² in the band
    rms_error: float  # relative to the target
    worst_psd_deviation: float  # max |G_meas - G| / max(G) within the band
    worst_at_hz: float
    stroke: float  # peak-to-peak platform displacement [m]
    problems: tuple[str, ...]


PSD_RESOLUTION_HZ = 0.25  # the full record's periodogram averaged over bands this wide
PSD_TOLERANCE = 0.10  # of the target's peak value (HVLab)
RMS_TOLERANCE = 0.05  # relative


def band_averaged_psd(x: np.ndarray, fs: float, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD [unit²/Hz]: the whole record's periodogram averaged over ``resolution`` bands.

    The periodogram of the whole record resolves 1/T; averaging adjacent bins (Daniell) gives
    the stated resolution. For a random-phase synthesised signal it reproduces the target exactly
    (no segmenting), where a Welch estimate of the same resolution scatters by ~10 % per bin.
    """
    n = x.size
    P = np.abs(np.fft.rfft(x)) ** 2 * (2.0 / (fs * n))
    P[0] /= 2
    width = max(1, round(resolution * n / fs))
    k = (P.size - 1) // width
    bands = P[1:1 + k * width].reshape(k, width).mean(axis=1)
    f = (np.arange(k) * width + 1 + (width - 1) / 2) * fs / n
    return f, bands


def conformance(acc: np.ndarray, fs: float, cls: InputClass | str, *, stroke_limit: float = 0.2,
                resolution: float = PSD_RESOLUTION_HZ) -> Conformance:
    """Check a platform acceleration against its class.

    Its PSD (:func:`band_averaged_psd`, Δf = ``resolution``) must lie within ±10 % of the
    target's peak value around the target over the band, the band r.m.s. within ±5 % of the
    target, and the platform displacement within ``stroke_limit`` [m] peak to peak.
    """
    c = input_class(cls) if isinstance(cls, str) else cls
    if acc.size / fs < 20 / resolution:
        raise RecordingError(f"conformance: {acc.size / fs:.1f} s is too short for a {resolution} Hz PSD "
                             f"check (at least {20 / resolution:.0f} s)")
    f, G = band_averaged_psd(acc, fs, resolution)
    in_band = (f >= c.band[0]) & (f <= c.band[1])
    width = max(1, round(resolution * acc.size / fs))
    bins = np.arange(1, 1 + f.size * width) * fs / acc.size
    target = c.psd(bins).reshape(f.size, width).mean(axis=1)  # averaged over the same bins
    g_peak = float(np.max(c.psd(np.linspace(c.band[0], c.band[1], 4000))))
    dev = np.abs(G - target)[in_band] / g_peak
    worst = int(np.argmax(dev))
    rms = band_rms(acc, fs, c.band)
    stroke = float(np.ptp(displacement(acc, fs)))
    problems = []
    if dev[worst] > PSD_TOLERANCE:
        problems.append(f"PSD off its target by {dev[worst]:.0%} of the peak at {f[in_band][worst]:.2f} Hz "
                        f"(limit {PSD_TOLERANCE:.0%})")
    if abs(rms / c.rms - 1) > RMS_TOLERANCE:
        problems.append(f"r.m.s. {rms:.3f} m/s² in {c.band[0]}-{c.band[1]} Hz, target {c.rms} "
                        f"(limit ±{RMS_TOLERANCE:.0%})")
    if stroke > stroke_limit:
        problems.append(f"platform stroke {stroke * 1e3:.0f} mm peak to peak exceeds "
                        f"{stroke_limit * 1e3:.0f} mm")
    return Conformance(not problems, rms, rms / c.rms - 1, float(dev[worst]), float(f[in_band][worst]),
                       stroke, tuple(problems))
