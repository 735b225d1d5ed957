"""Throttle stage: the critical conductance C and critical pressure ratio b of eqs. 17-20 from
the flow test (Fig. 9c): the air spring held at 8 bar, the reservoir raised slowly, both at wall
temperature, the mass flow measured (positive into the air spring).
"""

from __future__ import annotations

import lmfit
import numpy as np

from identification.common import (
    RecordingSet,
    StageResult,
    check_fit,
    correlations,
    fit_panels,
    nrmse,
    residual_of,
    white_noise_level,
)
from identification.stage import Prior, Stage
from seat.admissible import ceiling
from seat.forces import throttle_mass_flow

NAME = "throttle"


def identify(recs: RecordingSet, start: Prior) -> StageResult:
    """C and b from the flow test, at the prior's T_w, ρ_norm, T_norm and r_lam."""
    base = start.parameters
    rec = recs.find("throttle", NAME)[0]
    p_as, p_add, mdot = (rec.data[c].to_numpy() for c in ("p_as", "p_add", "mdot"))
    flowing = np.abs(p_as - p_add) > 0.02 * p_as  # leave out the last 2 %, where the flow vanishes

    def law(p_as, p_add, C, b):
        return throttle_mass_flow(p_as, p_add, base.T_w, base.T_w, C, b, base.rho_norm, base.T_norm, base.r_lam)

    model = lmfit.Model(law, independent_vars=["p_as", "p_add"])
    pars = model.make_params(C=dict(value=base.C, min=1e-11, max=ceiling("C")),
                             b=dict(value=base.b, min=0.01, max=0.95))
    # the flow meter's noise is 1 % of reading: weight each sample by 1/|ṁ|, first the measured
    # one, then (so that the weights do not follow the noise) the first fit's prediction
    weights = 1.0 / np.maximum(np.abs(mdot[flowing]), 1e-12)
    fit = model.fit(mdot[flowing], pars, p_as=p_as[flowing], p_add=p_add[flowing], weights=weights)
    weights = 1.0 / np.maximum(np.abs(fit.best_fit), 1e-12)
    fit = model.fit(mdot[flowing], fit.params, p_as=p_as[flowing], p_add=p_add[flowing], weights=weights)
    values, errors = check_fit(NAME, fit, ["C", "b"])
    model_all = law(p_as, p_add, values["C"], values["b"])

    def plot(fig):
        ax, res = fit_panels(fig, 1, 1, "p_as - p_add [bar]", "mass flow into the reservoir [g/s]", "g/s")
        dp = (p_as - p_add) / 1e5
        ax.plot(dp, -mdot * 1e3, ".", ms=2, label="measured")
        ax.plot(dp, -model_all * 1e3, "-", label="eqs. 17-20")
        res.plot(dp, -(mdot - model_all) * 1e3, ".", ms=2)
        ax.legend()

    subcritical = flowing & (p_add > values["b"] * p_as)
    return StageResult(NAME, values, errors, fit.fit_report(),
                       {"nrmse": nrmse(model_all[flowing], mdot[flowing]),
                        "nrmse_subcritical": nrmse(model_all[subcritical], mdot[subcritical])},
                       [], correlations=correlations(fit, ["C", "b"]), plot=plot,
                       residuals=[_residual(law, values, p_as, p_add, mdot, model_all, flowing)])


def _residual(law, values, p_as, p_add, mdot, model, flowing):
    """The flow fit's residual against the noise expected per sample: the flow meter's relative
    noise (its level from the reading over the model) at each sample's flow, with the two
    pressures' noise carried in through the law's slopes (eqs. 17-20)."""
    nonzero = flowing & (model != 0)  # the reading over the model where the model has a flow
    m, r = model[nonzero], (model - mdot)[nonzero]
    relative = white_noise_level(mdot[nonzero] / m) if m.size > 2 else 0.0
    s_as, s_add = white_noise_level(p_as), white_noise_level(p_add)
    through_as = 0.5 * (law(p_as + s_as, p_add, **values) - law(p_as - s_as, p_add, **values))
    through_add = 0.5 * (law(p_as, p_add + s_add, **values) - law(p_as, p_add - s_add, **values))
    spread = np.sqrt((relative * m) ** 2 + through_as[nonzero] ** 2 + through_add[nonzero] ** 2)
    # the reading's noise is relative, so its level goes in per sample (the measured argument empty)
    return residual_of("flowing part of the ramp", "mdot", r, np.empty(0), spread)


STAGE = Stage(NAME, "eqs. 17-20, §4.4, Fig. 9c", {"throttle": ("p_as", "p_add", "mdot")}, ("C", "b"), identify,
              informative="nrmse_subcritical")
