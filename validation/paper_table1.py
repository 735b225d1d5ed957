"""The paper's simulated Table 1 (§3.5) formed under stated choices (docs/paper.md, issue 16).

The paper prints six simulated figures for its conventional seat at 100 kg: SEAT and "maximum
relative displacement" under WNP, EM3 and EM6. It leaves unstated how the inputs were made, how
long the runs were, how each figure was read off and how the seat was set up. :class:`Choices`
holds one answer to each; :func:`figures` simulates the Appendix A seat (or any seat) under them.

Each figure is the mean over the choices' input realisations; its spread is the standard
deviation of one realisation's figure, which is what the paper's single printed value carries.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

import seat
from recordings import excitation
from recordings.excitation import InputClass
from seat.parallel import thread_map
from validation.metrics import peak_to_peak, rms, seat_factor

EXCITATIONS = ("WNP", "EM3", "EM6")
FIGURES = tuple(f"{e} {q}" for e in EXCITATIONS for q in ("SEAT", "travel"))  # Table 1's six simulated
# Table 1, simulated: SEAT, travel [m]
PAPER = {"WNP SEAT": 0.484, "WNP travel": 0.071, "EM3 SEAT": 0.766, "EM3 travel": 0.084,
         "EM6 SEAT": 0.389, "EM6 travel": 0.010}
# the last printed digit: SEAT to 0.001, travel to 1 mm
PRINTED_STEP = {"SEAT": 0.001, "travel": 0.001}
TRAVEL_READINGS = ("peak-to-peak", "range 0.1-99.9 %", "twice the largest excursion")
SEAT_READINGS = ("Wk", "unweighted", "Wk in the class band")
FS = 1000.0
LOAD = 100.0  # kg, Table 1's


@dataclass(frozen=True)
class Choices:
    """One answer to each question the paper leaves open about its simulated Table 1."""

    wnp: InputClass = excitation.CLASSES["WNP"]  # WNP's spectrum and level
    delta_d: float | None = None  # the conventional seat's δ_d (None: the seat's own)
    duration: float = 180.0  # s per simulated run
    seeds: tuple[int, ...] = tuple(range(10))  # input realisations, averaged
    random_amplitude: bool = False  # EM3/EM6/WNP as Gaussian realisations (else exact-amplitude, random phase)
    travel: str = "peak-to-peak"  # how "maximum relative displacement" is read (TRAVEL_READINGS)
    seat_reading: str = "Wk"  # how SEAT is formed (SEAT_READINGS)
    ride_offset: float = 0.0  # m, the ride height above mid travel
    m_s: float | None = None  # kg, the suspension mass moving with the load (None: the seat's own)

    def __post_init__(self) -> None:
        if self.travel not in TRAVEL_READINGS:
            raise ValueError(f"travel reading {self.travel!r}: one of {', '.join(TRAVEL_READINGS)}")
        if self.seat_reading not in SEAT_READINGS:
            raise ValueError(f"SEAT reading {self.seat_reading!r}: one of {', '.join(SEAT_READINGS)}")

    def input_class(self, exc: str) -> InputClass:
        return self.wnp if exc == "WNP" else excitation.input_class(exc)

    def seat(self, p: seat.SeatParameters) -> seat.SeatParameters:
        """``p`` with the choices' δ_d and m_s."""
        changes = {k: v for k, v in (("delta_d", self.delta_d), ("m_s", self.m_s)) if v is not None}
        return p.replace(**changes) if changes else p


CURRENT = Choices()  # the project's choices before issue 16: flat WNP at 71 mm, Appendix A's δ_d


@dataclass(frozen=True)
class Figure:
    """One simulated figure of Table 1 over the realisations."""

    mean: float
    sd: float  # of one realisation's figure
    values: tuple[float, ...]


def travel_of(z: np.ndarray, ride: float, reading: str) -> float:
    """The relative displacement z [m] read as ``reading`` (TRAVEL_READINGS) [m]."""
    if reading == "peak-to-peak":
        return peak_to_peak(z)
    if reading == "range 0.1-99.9 %":
        lo, hi = np.percentile(z, (0.1, 99.9))
        return float(hi - lo)
    return float(2 * np.max(np.abs(z - ride)))


def seat_of(platform: np.ndarray, seat_acc: np.ndarray, band: tuple[float, float], reading: str) -> float:
    """SEAT of one run, formed as ``reading`` (SEAT_READINGS)."""
    if reading == "Wk":
        return seat_factor(platform, seat_acc, FS)
    if reading == "unweighted":
        return rms(seat_acc) / rms(platform)
    return seat_factor(_band_passed(platform, band), _band_passed(seat_acc, band), FS)


def _band_passed(x: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    """``x`` with its content outside ``band`` [Hz] removed (ideal filter on the record's FFT)."""
    X = np.fft.rfft(x)
    f = np.fft.rfftfreq(x.size, 1 / FS)
    X[(f < band[0]) | (f > band[1])] = 0.0
    return np.fft.irfft(X, x.size)


def run_figures(p: seat.SeatParameters, exc: str, c: Choices, seed: int) -> tuple[float, float]:
    """SEAT and travel [m] of seat ``p`` (already under ``c``) on one realisation of ``exc``."""
    cls = c.input_class(exc)
    acc = excitation.synthesise(cls, c.duration, FS, seed, random_amplitude=c.random_amplitude)
    ride = p.ride_height + c.ride_offset
    out = seat.simulate(p, acc, FS, LOAD, ride_height=ride)
    return (seat_of(acc, out["x_ddot"].to_numpy(), cls.band, c.seat_reading),
            travel_of(out["z"].to_numpy(), ride, c.travel))


def figures(p: seat.SeatParameters, c: Choices | None = None,
            excitations: tuple[str, ...] = EXCITATIONS) -> dict[str, Figure]:
    """Table 1's simulated figures ("WNP SEAT", "WNP travel", ...) of seat ``p`` under ``c``
    (default :data:`CURRENT`)."""
    c = c or CURRENT
    q = c.seat(p)
    tasks = [(e, s) for e in excitations for s in c.seeds]
    results = thread_map(lambda t: run_figures(q, t[0], c, t[1]), tasks)
    out: dict[str, Figure] = {}
    for k, e in enumerate(excitations):
        block = np.array(results[k * len(c.seeds):(k + 1) * len(c.seeds)])
        for j, what in enumerate(("SEAT", "travel")):
            v = block[:, j]
            out[f"{e} {what}"] = Figure(float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0,
                                        tuple(float(x) for x in v))
    return out


def deviations(figs: dict[str, Figure]) -> dict[str, float]:
    """Each figure's relative departure from the paper's printed one."""
    return {k: f.mean / PAPER[k] - 1 for k, f in figs.items() if k in PAPER}


def with_wnp(c: Choices, **shape: float) -> Choices:
    """``c`` with WNP's shape or level changed (:func:`recordings.excitation.shaped`)."""
    return replace(c, wnp=excitation.shaped(c.wnp, **shape))
