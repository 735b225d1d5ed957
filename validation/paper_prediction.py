"""What the paper's numbers predict beyond Table 1: its Table 2 (the section-5 optimum against the
conventional seat) and its optimum, under a reconstruction and nothing re-tuned (docs/paper.md §4,
issue 16 item 4).

A prediction's uncertainty is the reconstruction's carried through: the Jacobian of the
predicted figure with respect to the fitted values (central differences of ±1 σ) with the fit's
covariance, σ² = J C Jᵀ.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

import seat
from optimisation import table2 as t2
from validation.paper_fit import Reconstruction, choices_for
from validation.paper_table1 import CURRENT, FIGURES, Choices, figures

# Table 2, the modified seat at the section-5 optimum: SEAT, travel [m]
HELD_OUT = {"WNP SEAT": 0.431, "WNP travel": 0.067, "EM3 SEAT": 0.622, "EM3 travel": 0.078,
            "EM6 SEAT": 0.374, "EM6 travel": 0.010}


def implied_gain(figure: str) -> float:
    """The improvement [%] the paper's own Table 2 values imply for ``figure`` ("WNP SEAT", ...)."""
    exc, what = figure.split()
    row = t2.PAPER[exc]
    conv, mod = (row[0], row[2]) if what == "SEAT" else (row[1], row[3])
    return t2.gain(conv, mod)


def table2(values: dict[str, float], model: str, base: Choices = CURRENT,
           modified: seat.SeatParameters | None = None) -> dict[str, float]:
    """The modified seat's SEAT and travel [m] and the gains [%] over the conventional seat, under
    ``model``'s reconstruction at ``values`` (the same realisations as the fit), the modified seat
    the paper's section-5 optimum (its own δ_d, 3.13: the reconstruction's δ_d is the conventional
    seat's)."""
    c = choices_for(model, values, base)
    conv = figures(seat.conventional(), c)
    mod = figures(modified or seat.named("section5_optimum"), replace(c, delta_d=None))
    out = {}
    for k in FIGURES:
        out[k] = mod[k].mean
        out[f"{k} gain"] = t2.gain(conv[k].mean, mod[k].mean)
    return out


def implied_gains() -> dict[str, float]:
    """Every figure's improvement [%] as the paper's Table 2 values imply it."""
    return {f"{k} gain": implied_gain(k) for k in FIGURES}


@dataclass(frozen=True)
class Prediction:
    """Predicted figures with their σ from the reconstruction."""

    value: dict[str, float]
    sigma: dict[str, float]


def propagated(fn: Callable[[dict[str, float]], dict[str, float]], rec: Reconstruction) -> Prediction:
    """``fn`` at the reconstruction's values, with σ from its covariance (central differences)."""
    centre = fn(rec.values)
    jac = {k: np.zeros(len(rec.names)) for k in centre}
    for i, name in enumerate(rec.names):
        h = rec.stderr[name]
        if not np.isfinite(h) or h == 0:
            continue
        up = fn({**rec.values, name: rec.values[name] + h})
        down = fn({**rec.values, name: rec.values[name] - h})
        for k in centre:
            jac[k][i] = (up[k] - down[k]) / (2 * h)
    sigma = {k: float(np.sqrt(max(0.0, jac[k] @ rec.covariance @ jac[k]))) for k in centre}
    return Prediction(centre, sigma)
