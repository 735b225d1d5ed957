"""Damper stage: d1, d2, d3 of eq. 7 from force against velocity in the damper's own coordinate
(§3.4, Fig. 4). Both sine runs (±12.5 mm as the paper, ±25 mm to cover the shaker runs'
velocities) are fitted together: F_d = -(d1 u + d2 u² + d3 u³) + F_0, u the damper velocity.
"""

from __future__ import annotations

import lmfit
import numpy as np
from scipy import signal

from identification.common import IdentificationError, RecordingSet, StageResult, check_fit, correlations, nrmse

STAGE = "damper"


def _eq7(u, d1, d2, d3, F_0):
    return -(d1 * u + d2 * u**2 + d3 * u**3) + F_0


def _smooth_velocity(rec) -> np.ndarray:
    """The measured damper velocity, zero-phase low-passed at 20 × the sine's frequency.

    The rig drives a sine, which passes unchanged; the velocity sensor's noise, in the regressor,
    would otherwise dilute the fitted coefficients by σ²/variance (about 2e-4 here).
    """
    fs = rec.meta.sample_rate
    f = float(rec.meta.extra.get("frequency_hz", 1.67))
    sos = signal.butter(4, min(20 * f, 0.4 * fs), fs=fs, output="sos")
    return signal.sosfiltfilt(sos, rec.data["v_d"].to_numpy())


def identify(recs: RecordingSet) -> StageResult:
    runs = recs.find("damper", STAGE)
    u = np.concatenate([_smooth_velocity(r) for r in runs])
    F = np.concatenate([r.data["F_d"].to_numpy() for r in runs])
    model = lmfit.Model(_eq7, independent_vars=["u"])
    pars = model.make_params(d1=dict(value=5e3, min=0.0, max=1e6), d2=dict(value=0.0, min=-1e7, max=1e7),
                             d3=dict(value=1e5, min=0.0, max=1e8), F_0=dict(value=0.0))
    fit = model.fit(F, pars, u=u)
    values, errors = check_fit(STAGE, fit, ["d1", "d2", "d3"], may_be_zero=("d2",))
    if values["d2"] ** 2 >= 4 * values["d1"] * values["d3"]:
        raise IdentificationError(STAGE, "the fitted polynomial has d2² >= 4·d1·d3 and would feed energy in; "
                                  "check the damper recordings' velocity range and sign")
    fast = np.abs(u) > 0.5 * np.max(np.abs(u))

    def plot(fig):
        ax = fig.add_subplot(1, 1, 1)
        for r in runs:
            ax.plot(_smooth_velocity(r), r.data["F_d"], ".", ms=1, label=f"measured, run {r.meta.run}")
        grid = np.linspace(u.min(), u.max(), 400)
        ax.plot(grid, _eq7(grid, **{k: fit.params[k].value for k in ("d1", "d2", "d3", "F_0")}), "k-",
                label="eq. 7")
        ax.set_xlabel("damper velocity u [m/s]")
        ax.set_ylabel("damper force F_d [N]")
        ax.legend()

    return StageResult(STAGE, values, errors, fit.fit_report(),
                       {"nrmse": nrmse(fit.best_fit, F), "nrmse_fast_half": nrmse(fit.best_fit[fast], F[fast])},
                       [], correlations=correlations(fit, ["d1", "d2", "d3"]), plot=plot)
