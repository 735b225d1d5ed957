"""Geometry stage: the reduction ratios δ_as and δ_d and the air-spring height h0 (§3.4, eq. 5).

"A proportion of the motions": from the slow stroke, the air-spring height h_as = z/δ_as + h0
(eq. 5 with V_as = A_ef h_as) and the damper stroke s_d = z/δ_d + const are straight lines in
the suspension displacement z.
"""

from __future__ import annotations

import lmfit

from identification.common import RecordingSet, StageResult, check_fit, nrmse
from identification.stage import Prior, Stage

NAME = "geometry"


def _line(z, inverse_ratio, offset):
    return inverse_ratio * z + offset


def identify(recs: RecordingSet, start: Prior) -> StageResult:
    """δ_as, h0 and δ_d from the slow stroke (``start`` is not needed: this stage comes first)."""
    rec = recs.find("geometry", NAME)[0]
    z = rec.data["z"].to_numpy()
    model = lmfit.Model(_line)
    out = {}
    fits = {}
    for channel, ratio, offset in (("h_as", "delta_as", "h0"), ("s_d", "delta_d", "s_d0")):
        y = rec.data[channel].to_numpy()
        pars = model.make_params(inverse_ratio=dict(value=0.3, min=0.01, max=10.0), offset=dict(value=0.0))
        fit = model.fit(y, pars, z=z)
        values, errors = check_fit(NAME, fit, ["inverse_ratio", "offset"])
        k, dk = values["inverse_ratio"], errors["inverse_ratio"]
        out[ratio] = (1.0 / k, dk / k**2)  # δ = 1/k, σ_δ = σ_k / k²
        out[offset] = (values["offset"], errors["offset"])
        fits[channel] = fit
    values = {k: v for k, (v, _) in out.items() if k != "s_d0"}
    stderr = {k: e for k, (_, e) in out.items() if k != "s_d0"}

    def plot(fig):
        for i, (channel, fit) in enumerate(fits.items()):
            ax = fig.add_subplot(1, 2, i + 1)
            ax.plot(z * 1e3, fit.data * 1e3, ".", ms=1, label="measured")
            ax.plot(z * 1e3, fit.best_fit * 1e3, "-", label="model")
            ax.set_xlabel("suspension displacement z [mm]")
            ax.set_ylabel(f"{channel} [mm]")
            ax.legend()

    report = "\n\n".join(f"{channel}:\n{fit.fit_report()}" for channel, fit in fits.items())
    goodness = {f"nrmse_{c}": nrmse(f.best_fit, f.data) for c, f in fits.items()}
    return StageResult(NAME, values, stderr, report, goodness, [], plot=plot)


STAGE = Stage(NAME, "eq. 5 (reduction ratios), §3.4", {"geometry": ("z", "h_as", "s_d")},
              ("delta_as", "h0", "delta_d"), identify)
