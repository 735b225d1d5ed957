"""The unstated choices the paper's numbers imply: fitted to its simulated Table 1 only (docs/paper.md
§3, issue 16 item 3).

Two explanations of WNP are fitted, each with the conventional seat's δ_d:

- ``slope``: flat acceleration between 4th-order Butterworth edges at 1 and 12.5 Hz, tilted as
  f^s, with its r.m.s. level (WNP's two figures fix s and the level);
- ``edge``: flat acceleration with the upper edge f_u moved, with its level.

δ_d is shared by all six figures (EM3's and EM6's fix it). Each residual is the simulated figure
(mean over :data:`~validation.paper_table1.Choices` seeds) less the paper's, over that figure's σ:
the spread of one realisation's figure (the paper prints one run of unknown seed) combined with
the printed rounding. The uncertainties are lmfit's, from the Jacobian at the optimum with those σ
(``scale_covar=False``: the σ are absolute).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import lmfit
import numpy as np

import seat
from recordings import excitation
from validation.paper_table1 import CURRENT, FIGURES, PAPER, PRINTED_STEP, Choices, figures

MODELS = {  # explanation -> (WNP shape parameter, its start, bounds, unit)
    "slope": ("slope", 0.0, (-2.0, 2.0), "1"),
    "edge": ("lp_hz", 12.5, (5.0, 20.0), "Hz"),
}
DELTA_D_BOUNDS = (2.0, 5.0)  # wider than section 4's 2.5-3.86, so that a bound does not decide
RMS_BOUNDS = (0.5, 8.0)  # m/s²


@dataclass(frozen=True)
class Reconstruction:
    """One explanation's fit."""

    model: str
    values: dict[str, float]  # "wnp_<shape>", "wnp_rms", "delta_d"
    stderr: dict[str, float]
    covariance: np.ndarray  # in the order of ``names``
    names: tuple[str, ...]
    simulated: dict[str, float]  # figure -> fitted value
    sigma: dict[str, float]  # figure -> σ of its residual
    chi2: float
    evaluations: int
    targets: dict[str, float]  # the figures fitted (the paper's)

    @property
    def residuals(self) -> dict[str, float]:
        """Relative departure of each fitted figure from its target."""
        return {k: self.simulated[k] / self.targets[k] - 1 for k in FIGURES}

    def choices(self, base: Choices = CURRENT) -> Choices:
        """``base`` with this reconstruction's WNP and δ_d."""
        return choices_for(self.model, self.values, base)


def choices_for(model: str, values: dict[str, float], base: Choices = CURRENT) -> Choices:
    """``base`` with WNP shaped by ``model``'s parameter and level and δ_d from ``values``."""
    shape = MODELS[model][0]
    wnp = excitation.shaped(excitation.CLASSES["WNP"], **{shape: values[f"wnp_{shape}"]}, rms=values["wnp_rms"])
    return replace(base, wnp=wnp, delta_d=values["delta_d"])


def sigmas(p: seat.SeatParameters, base: Choices = CURRENT) -> dict[str, float]:
    """σ of each figure's residual: one realisation's spread under ``base`` and the printed
    step's rounding (uniform, step/√12)."""
    figs = figures(p, base)
    return {k: float(np.hypot(figs[k].sd, PRINTED_STEP[k.split()[1]] / np.sqrt(12))) for k in FIGURES}


def fit(model: str, p: seat.SeatParameters | None = None, base: Choices = CURRENT,
        sigma: dict[str, float] | None = None, targets: dict[str, float] | None = None) -> Reconstruction:
    """Fit ``model``'s WNP shape and level and δ_d of ``p`` (default: the Appendix A conventional
    seat) to the six simulated Table 1 figures ``targets`` (default: the paper's)."""
    p = p or seat.conventional()
    targets = targets or PAPER
    sigma = sigma or sigmas(p, base)
    shape, start, bounds, _ = MODELS[model]
    params = lmfit.Parameters()
    params.add(f"wnp_{shape}", value=start, min=bounds[0], max=bounds[1])
    params.add("wnp_rms", value=base.wnp.rms, min=RMS_BOUNDS[0], max=RMS_BOUNDS[1])
    params.add("delta_d", value=p.delta_d, min=DELTA_D_BOUNDS[0], max=DELTA_D_BOUNDS[1])
    last: dict[str, float] = {}

    def residual(pars: lmfit.Parameters) -> np.ndarray:
        figs = figures(p, choices_for(model, pars.valuesdict(), base))
        last.clear()
        last.update({k: figs[k].mean for k in FIGURES})
        return np.array([(figs[k].mean - targets[k]) / sigma[k] for k in FIGURES])

    result = lmfit.minimize(residual, params, method="least_squares", scale_covar=False, diff_step=1e-3)
    values = {k: float(v.value) for k, v in result.params.items()}
    residual(result.params)  # the figures at the optimum itself
    names = tuple(result.var_names)
    cov = result.covar if result.covar is not None else np.full((len(names),) * 2, np.nan)
    stderr = {k: float(np.sqrt(cov[i, i])) for i, k in enumerate(names)}
    return Reconstruction(model, values, stderr, np.asarray(cov), names, dict(last), sigma, float(result.chisqr),
                          int(result.nfev), dict(targets))
