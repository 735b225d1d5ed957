"""Geometry stage: the reduction ratios δ_as and δ_d and the air-spring height h0 (§3.4, eq. 5).

"A proportion of the motions": from the slow stroke, the air-spring height h_as = z/δ_as + h0
(eq. 5 with V_as = A_ef h_as) and the damper stroke s_d = z/δ_d + const are straight lines in
the suspension displacement z.

A campaign that gives h_as as a change from ride height (an import's ``frame = "change"``) has
no absolute height: its zero is placed at a nominal value, and h0 would be whatever that is.
The air-spring test's 1 mHz triangle then places it: nearly isothermal, its pressure follows
p = K/(h_as + Δ), Δ the placement's error; h0 is the line's offset plus Δ, and Δ is handed to the
later stages for the recordings that give h_as as a change (StageResult.origins).
"""

from __future__ import annotations

import lmfit
import numpy as np

from identification.common import (
    IdentificationError,
    RecordingSet,
    StageResult,
    check_fit,
    fit_panels,
    nrmse,
    residual_of,
    white_noise_level,
)
from identification.stage import Prior, Stage
from recordings import catalogue
from seat.admissible import ceiling

NAME = "geometry"


def _line(z, inverse_ratio, offset):
    return inverse_ratio * z + offset


def identify(recs: RecordingSet, start: Prior) -> StageResult:
    """δ_as, h0 and δ_d from the slow stroke, started from ``start``'s values."""
    rec = recs.find("geometry", NAME)[0]
    for problem in catalogue.physical_problems("h_as", rec.data["h_as"].to_numpy()):
        raise IdentificationError(NAME, f"the geometry test (run {rec.meta.run}): {problem}")
    z = rec.data["z"].to_numpy()
    model = lmfit.Model(_line)
    out = {}
    fits = {}
    first = start.parameters
    for channel, ratio, offset in (("h_as", "delta_as", "h0"), ("s_d", "delta_d", "s_d0")):
        y = rec.data[channel].to_numpy()
        pars = model.make_params(
            inverse_ratio=dict(value=1.0 / getattr(first, ratio), min=1.0 / ceiling(ratio), max=10.0),
            offset=dict(value=getattr(first, offset, 0.0)))
        fit = model.fit(y, pars, z=z)
        try:  # the offset may be zero (s_d's origin is arbitrary); its line's terms named as the user knows them
            values, errors = check_fit(NAME, fit, ["inverse_ratio", "offset"], may_be_zero=("offset",))
        except IdentificationError as exc:
            quantity = {"h_as": "h0, the air spring's height at z = 0", "s_d": "the damper stroke's offset"}[channel]
            message = str(exc).split(": ", 1)[1].replace("inverse_ratio", f"1/{ratio}").replace("offset", quantity)
            raise IdentificationError(NAME, f"the line {channel} = z/{ratio} + offset on the geometry test: "
                                            f"{message}") from None
        k, dk = values["inverse_ratio"], errors["inverse_ratio"]
        out[ratio] = (1.0 / k, dk / k**2)  # δ = 1/k, σ_δ = σ_k / k²
        out[offset] = (values["offset"], errors["offset"])
        fits[channel] = fit
    values = {k: v for k, (v, _) in out.items() if k != "s_d0"}
    stderr = {k: e for k, (_, e) in out.items() if k != "s_d0"}
    notes, not_determined, origins = [], {}, {}
    if catalogue.is_change(rec.meta.extra, "h_as"):
        placed = _place_height(recs)
        if isinstance(placed, str):
            not_determined["h0"] = (values.pop("h0") + 0.0, placed)
            stderr.pop("h0")
        else:
            delta, d_delta, text = placed
            values["h0"] += delta
            stderr["h0"] = float(np.hypot(stderr["h0"], d_delta))
            origins["h_as"] = delta
            notes.append(text)

    def plot(fig):
        for i, (channel, fit) in enumerate(fits.items()):
            ax, res = fit_panels(fig, 2, i + 1, "suspension displacement z [mm]", f"{channel} [mm]", "µm")
            ax.plot(z * 1e3, fit.data * 1e3, ".", ms=1, label="measured")
            ax.plot(z * 1e3, fit.best_fit * 1e3, "-", label="model")
            res.plot(z * 1e3, (fit.data - fit.best_fit) * 1e6, ".", ms=1)
            ax.legend()

    report = "\n\n".join(f"{channel}:\n{fit.fit_report()}" for channel, fit in fits.items())
    goodness = {f"nrmse_{c}": nrmse(f.best_fit, f.data) for c, f in fits.items()}
    # each line against its channel's noise with z's carried in through the line's slope 1/δ
    sigma_z = white_noise_level(z)
    residuals = [residual_of(f"{channel} line over the stroke", channel, fit.best_fit - fit.data, fit.data,
                             np.full(z.size, sigma_z * abs(fit.params["inverse_ratio"].value)))
                 for channel, fit in fits.items()]
    return StageResult(NAME, values, stderr, report, goodness, [], plot=plot, notes=notes,
                       not_determined=not_determined, origins=origins, residuals=residuals)


def _isothermal(h, K, delta):
    return K / (h + delta)


def _place_height(recs: RecordingSet) -> tuple[float, float, str] | str:
    """The error Δ [m] of a relative h_as's placed zero, with its standard error and a note, from
    the air-spring test's pressure-volume curve; or why it cannot be found."""
    h0 = "h0, the air spring's height at z = 0"
    if not recs.has("air_spring"):
        return (f"{h0}: the geometry test gives h_as as a change from ride height and there is no air_spring "
                "test whose pressure-volume curve places it; h0 is the import's nominal placement")
    slow = recs.find("air_spring", NAME)[0]
    if not catalogue.is_change(slow.meta.extra, "h_as"):
        return (f"{h0}: the geometry test gives h_as as a change from ride height but the air_spring test "
                f"(run {slow.meta.run}) gives it absolute, so its pressure-volume curve cannot place the geometry "
                "test's zero; h0 is the import's nominal placement")
    h, p = slow.data["h_as"].to_numpy(), slow.data["p_as"].to_numpy()
    model = lmfit.Model(_isothermal)
    span = float(np.ptp(h))
    pars = model.make_params(K=dict(value=float(np.mean(p * h)), min=0.0),
                             delta=dict(value=0.0, min=-float(np.min(h)) + 0.05 * span, max=10 * span))
    fit = model.fit(p, pars, h=h)
    values, errors = check_fit(NAME, fit, ["K", "delta"], may_be_zero=("delta",))
    delta, d_delta = values["delta"], errors["delta"]
    text = (f"h_as is a change from ride height: the air-spring test's pressure-volume curve (isothermal, "
            f"p = K/(h_as + Δ)) places its zero {delta * 1e3:+.3f} ± {d_delta * 1e3:.3f} mm "
            f"from the import's; h0 moved by as much, and the later stages' h_as with it")
    return delta, d_delta, text


STAGE = Stage(NAME, "eq. 5 (reduction ratios), §3.4", {"geometry": ("z", "h_as", "s_d")},
              ("delta_as", "h0", "delta_d"), identify, optional={"air_spring": ("p_as", "h_as")})
