"""How far each unstated choice moves the paper's simulated Table 1, and how far the input's
realisation alone does (docs/paper.md §2, issue 16 item 2).

Each choice of :class:`~validation.paper_table1.Choices` is moved across the range a reader could
defend, one at a time from the project's current choices, and Table 1's six simulated figures
of the Appendix A conventional seat are simulated again (the same realisations, so that the
change is the choice's and not the noise's). The realisation spread is that of single runs whose
inputs each pass ISO 7096's tolerance (:func:`recordings.excitation.conformance`). A shaker's
drive is iterated until its PSD matches the target, so a conforming realisation differs from
another mainly in its phases: random-phase realisations all pass, while Gaussian ones (random
amplitudes too) of 180 s almost never do at 0.25 Hz resolution (0-2 of 40 measured here), which
is why the spread is taken over random phases.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

import seat
from recordings import excitation
from seat.parallel import thread_map
from validation.paper_table1 import CURRENT, EXCITATIONS, FIGURES, PAPER, Choices, figures, run_figures, with_wnp


@dataclass(frozen=True)
class Variant:
    """One choice at one value of its range."""

    choice: str
    value: str
    choices: Choices
    current: bool = False


def variants(base: Choices = CURRENT) -> list[Variant]:
    """Every choice across its defensible range (docs/paper.md §1 gives the reasons)."""
    w = base.wnp
    out = [Variant("current choices", "–", base, True)]
    out += [Variant("WNP slope of the flat part", f"{s:+g}", with_wnp(base, slope=s), s == w.slope)
            for s in (-1.0, -0.5, 0.5, 1.0, 2.0)]
    out += [Variant("WNP upper edge [Hz]", f"{f:g}", with_wnp(base, lp_hz=f)) for f in (8.0, 10.0, 16.0)]
    out += [Variant("WNP lower edge [Hz]", f"{f:g}", with_wnp(base, hp_hz=f)) for f in (0.5, 1.5)]
    out += [Variant("WNP edge order", f"{n}", with_wnp(base, hp_order=n, lp_order=n)) for n in (2, 8)]
    out += [Variant("WNP r.m.s. [m/s²]", f"{w.rms * k:.3g}", with_wnp(base, rms=w.rms * k)) for k in (0.8, 1.2)]
    out += [Variant("conventional δ_d", f"{d:g}", replace(base, delta_d=d)) for d in (2.5, 2.8, 3.5, 3.86)]
    out += [Variant("run length [s]", f"{d:g}", replace(base, duration=d)) for d in (60.0, 120.0, 300.0)]
    out += [Variant("travel reading", r, replace(base, travel=r))
            for r in ("range 0.1-99.9 %", "twice the largest excursion")]
    out += [Variant("SEAT reading", r, replace(base, seat_reading=r)) for r in ("unweighted", "Wk in the class band")]
    out += [Variant("ride height above mid travel [mm]", f"{d * 1e3:+g}", replace(base, ride_offset=d))
            for d in (-0.010, 0.010)]
    out += [Variant("suspension mass moving with the load m_s [kg]", f"{m:g}", replace(base, m_s=m))
            for m in (0.0, 14.0)]
    out += [Variant("realisations", "Gaussian (random amplitude)", replace(base, random_amplitude=True))]
    return out


def table(p: seat.SeatParameters, base: Choices = CURRENT) -> list[dict[str, object]]:
    """Each variant's six figures and their change from the current choices'."""
    rows = []
    ref = None
    for v in variants(base):
        figs = figures(p, v.choices)
        if ref is None:
            ref = figs
        rows.append({"choice": v.choice, "value": v.value,
                     **{k: figs[k].mean for k in FIGURES},
                     **{f"{k} change": figs[k].mean / ref[k].mean - 1 for k in FIGURES}})
    return rows


@dataclass(frozen=True)
class Spread:
    """One figure over single, conforming realisations."""

    figure: str
    values: tuple[float, ...]
    paper: float

    @property
    def low(self) -> float:
        return min(self.values)

    @property
    def high(self) -> float:
        return max(self.values)

    @property
    def sd(self) -> float:
        return float(np.std(self.values, ddof=1))

    @property
    def paper_inside(self) -> bool:
        """Whether the paper's figure lies within the realisations' range."""
        return self.low <= self.paper <= self.high


def conforming_seeds(exc: str, c: Choices, n: int, first: int = 1000) -> tuple[list[int], int]:
    """The first ``n`` seeds from ``first`` whose realisation of ``exc`` under ``c`` passes its
    class's tolerance, and how many were drawn."""
    cls = c.input_class(exc)
    seeds, k = [], first
    while len(seeds) < n and k < first + 50 * n:
        acc = excitation.synthesise(cls, c.duration, 1000.0, k, random_amplitude=c.random_amplitude)
        if excitation.conformance(acc, 1000.0, cls).ok:
            seeds.append(k)
        k += 1
    return seeds, k - first


def realisation_spread(p: seat.SeatParameters, base: Choices = CURRENT, n: int = 30) -> dict[str, Spread]:
    """SEAT and travel of single runs over ``n`` conforming realisations per excitation."""
    c = base
    q = c.seat(p)
    out = {}
    for exc in EXCITATIONS:
        seeds, _ = conforming_seeds(exc, c, n)
        res = np.array(thread_map(lambda s, e=exc: run_figures(q, e, c, s), seeds))
        for j, what in enumerate(("SEAT", "travel")):
            key = f"{exc} {what}"
            out[key] = Spread(key, tuple(float(v) for v in res[:, j]), PAPER[key])
    return out
