"""Air-spring stage: the effective area A_ef (eq. 3), the pressure model (eqs. 4-6) and the
heat-transfer coefficient α_as (eq. 4) (§3.4, Fig. 3).

The air spring is tested alone in its own coordinate h_as (V = A_ef·h_as), so eq. 3 reads
F = A_ef (p - p0). The pressure model is the simulator's own (eqs. 4-6, the closed air spring
moved along the measured h_as), fitted for the air mass it holds. The heat transfer is fitted on
the quick compression held still, whose relaxation is governed by the thermal time constant
m c_v/(α_as A_as); the 1 mHz triangle is nearly isothermal and barely depends on α_as, which the
stage shows by fitting α_as there too and reporting how poorly it is determined.
"""

from __future__ import annotations

import lmfit
import numpy as np

import seat
from identification.common import (
    IdentificationError,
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

NAME = "air_spring"


_H0 = 0.01  # m: with δ_as = 1, V = A_ef (z + h0) = A_ef h_as for z = h_as - h0


def _alone(base: seat.SeatParameters, A_ef: float, alpha_as: float) -> seat.SeatParameters:
    """The air spring on its own, in its own coordinate (δ_as = 1); nothing else acts (its top
    "buffer" at 1 m, above any air-spring height: catalogue.PLAUSIBLE)."""
    return base.replace(A_ef=A_ef, alpha_as=alpha_as, delta_as=1.0, h0=_H0, d_d=0.0, d_u=1.0, reservoir=False)


def simulate_pressure(base: seat.SeatParameters, h: np.ndarray, fs: float, A_ef: float, alpha_as: float,
                      air_mass: float) -> np.ndarray:
    """Pressure [Pa] of the closed air spring moved along h(t) [m] (eqs. 4-6)."""
    out = seat.simulate_prescribed(_alone(base, A_ef, alpha_as), h - _H0, fs, 100.0, air_mass=air_mass,
                                   switch_off=("friction", "damper", "buffers"))
    return out["p_as"].to_numpy()


def _pressure_fit(base, h, p_meas, fs, A_ef, alpha_start, vary_alpha: bool):
    m_start = p_meas[0] * A_ef * h[0] / (base.R * base.T_w)
    params = lmfit.Parameters()
    params.add("air_mass", value=m_start, min=0.2 * m_start, max=5 * m_start)
    params.add("alpha_as", value=alpha_start, min=0.01, max=ceiling("alpha_as"), vary=vary_alpha)
    scale = float(np.std(p_meas)) or 1.0

    def residual(pars):
        return (simulate_pressure(base, h, fs, A_ef, pars["alpha_as"].value, pars["air_mass"].value) - p_meas) / scale

    return lmfit.minimize(residual, params, method="least_squares", x_scale="jac")


def _effective_area(slow, p0: float, A_ef: float):
    """Eq. 3 in the air spring's own coordinate, p - p0 = (F - F_0)/A_ef, F_0 a load-cell offset,
    fitted on the slow triangle. The force is the regressor: relative to its swing its noise is a
    quarter of the pressure's, so the regression dilution of the slope stays below its error."""
    area = lmfit.Model(lambda F, A_ef, F_0: (F - F_0) / A_ef, independent_vars=["F"])
    gauge = slow.data["p_as"].to_numpy() - p0
    F = slow.data["F"].to_numpy()
    fit = area.fit(gauge, area.make_params(A_ef=dict(value=A_ef, min=1e-4, max=0.1), F_0=dict(value=0.0)), F=F)
    return fit, gauge, F


def _without_relaxation(slow, start: Prior, why: str | None = None) -> StageResult:
    """A_ef alone, when the campaign has no relaxation test (or one that cannot carry α_as, ``why``):
    α_as is then not determined."""
    base = start.parameters
    h = start.placed(slow, "h_as")
    fit, gauge, F = _effective_area(slow, base.p0, base.A_ef)
    values, errors = check_fit(NAME, fit, ["A_ef"])

    def plot(fig):
        ax, res = fit_panels(fig, 1, 1, "air-spring height h_as [mm]", "force F [N]", "N")
        model = values["A_ef"] * gauge + fit.params["F_0"].value
        ax.plot(h * 1e3, F, ".", ms=1, label="measured")
        ax.plot(h * 1e3, model, "-", label="A_ef (p - p0) + F_0")
        res.plot(h * 1e3, F - model, ".", ms=1)
        ax.legend()

    why = why or ("no air_spring_relaxation recording: the 1 mHz triangle is nearly isothermal and does not carry "
                  f"the heat transfer; α_as is the starting set's ({base.name})")
    return StageResult(NAME, values, errors, f"effective area (eq. 3):\n{fit.fit_report()}",
                       {"nrmse_force": nrmse(values["A_ef"] * gauge + fit.params["F_0"].value, F)}, [],
                       plot=plot, not_determined={"alpha_as": (None, why)})


# α_as needs the relaxation resolved: its pressure change during the hold at least this many times
# the pressure's noise, and at least this many samples per thermal time constant m c_v/(α_as A_as)
RELAXATION_SNR = 10.0
SAMPLES_PER_TIME_CONSTANT = 10.0


def _hold(relax) -> np.ndarray:
    """Where the relaxation test holds still after its quick compression (2 s at rest, then the ramp)."""
    t = relax.data.index.to_numpy()
    return t > t[0] + 2.0 + float(relax.meta.extra.get("ramp_s", 0.2))


def _relaxation_unresolved(base: seat.SeatParameters, relax, p_model: np.ndarray, air_mass: float,
                           alpha: float) -> str:
    """Why the relaxation recording cannot carry α_as (its effect in the model's pressure ``p_model``
    [Pa] against the noise, and the sample rate against the thermal time constant), or "" when it can."""
    fs = relax.meta.sample_rate
    c_v = base.R / (base.kappa - 1.0)
    tau = air_mass * c_v / (alpha * base.A_as)  # s
    hold = p_model[_hold(relax)]
    effect = float(abs(hold[0] - hold[-1])) if hold.size else 0.0
    noise = white_noise_level(relax.data["p_as"].to_numpy())
    if tau * fs < SAMPLES_PER_TIME_CONSTANT:
        return (f"the relaxation test samples its thermal time constant ({tau:.3g} s) {tau * fs:.2g} times "
                f"(needed: {SAMPLES_PER_TIME_CONSTANT:g}) at {fs:g} Hz")
    if effect < RELAXATION_SNR * noise:
        return (f"the relaxation's pressure change during the hold ({effect:.0f} Pa) is {effect / noise:.2g} times "
                f"the pressure's noise ({noise:.0f} Pa r.m.s.; needed: {RELAXATION_SNR:g})")
    return ""


def identify(recs: RecordingSet, start: Prior) -> StageResult:
    """A_ef from the slow triangle, α_as and the air mass from the relaxation."""
    base = start.parameters
    slow = recs.find("air_spring", NAME)[0]
    if not recs.has("air_spring_relaxation"):
        return _without_relaxation(slow, start)
    relax = recs.find("air_spring_relaxation", NAME)[0]
    fit_area, gauge, F = _effective_area(slow, base.p0, base.A_ef)
    (values, errors) = check_fit(NAME, fit_area, ["A_ef"])
    A_ef = values["A_ef"]

    # α_as from the relaxation (the quick compression held still)
    h_r, p_r = start.placed(relax, "h_as"), relax.data["p_as"].to_numpy()
    fit_relax = _pressure_fit(base, h_r, p_r, relax.meta.sample_rate, A_ef, base.alpha_as, vary_alpha=True)
    v_relax, e_relax = check_fit(NAME, fit_relax, ["alpha_as", "air_mass"])
    alpha = v_relax["alpha_as"]
    p_model_relax = simulate_pressure(base, h_r, relax.meta.sample_rate, A_ef, alpha, v_relax["air_mass"])
    unresolved = _relaxation_unresolved(base, relax, p_model_relax, v_relax["air_mass"], alpha)
    if unresolved:
        return _without_relaxation(slow, start, f"{unresolved}; α_as is the starting set's ({base.name})")

    # the pressure model on the slow triangle, with α_as as found; then with α_as free, to show
    # that this test cannot carry it
    h_s, p_s = start.placed(slow, "h_as"), slow.data["p_as"].to_numpy()
    fs_s = slow.meta.sample_rate
    fit_slow = _pressure_fit(base, h_s, p_s, fs_s, A_ef, alpha, vary_alpha=False)
    check_fit(NAME, fit_slow, ["air_mass"])
    fit_free = _pressure_fit(base, h_s, p_s, fs_s, A_ef, alpha, vary_alpha=True)
    free = fit_free.params["alpha_as"]
    # the same with the pressure reading drifting by 500 Pa over the run (0.1 % of reading)
    drift = 500.0 * np.linspace(0.0, 1.0, p_s.size)
    shifted = _pressure_fit(base, h_s, p_s + drift, fs_s, A_ef, alpha, vary_alpha=True).params["alpha_as"]
    p_model_slow = simulate_pressure(base, h_s, fs_s, A_ef, alpha, fit_slow.params["air_mass"].value)
    # a 10x change of α_as moves the slow test's pressure by this much [Pa]
    p_tenfold = simulate_pressure(base, h_s, fs_s, A_ef, 10 * alpha, fit_slow.params["air_mass"].value)
    sensitivity = float(np.max(np.abs(p_tenfold - p_model_slow)))
    hold = _hold(relax)
    if free.stderr is None or not np.isfinite(free.stderr):
        carried = "its standard error cannot even be estimated there"
    else:
        carried = f"α_as = {free.value:.3g} ± {free.stderr:.2g} W/(m² K)"
    swing = float(np.ptp(p_s))
    notes = [f"the 1 mHz triangle is nearly isothermal: multiplying α_as by 10 changes its pressure by at "
             f"most {sensitivity:.0f} Pa, {sensitivity / swing:.2%} of its {swing / 1e5:.2f} bar swing. Fitted "
             f"there, {carried}; with the pressure reading drifting by 500 Pa over the run (0.1 % of "
             f"reading) it gives {shifted.value:.3g}. The test carries α_as only through an effect the size "
             "of a sensor's drift, so α_as comes from the relaxation test, whose 1 s decay a slow drift "
             "cannot imitate",
             f"α_as is identified for A_as = {base.A_as:g} m² (Appendix A): only the product α_as·A_as "
             "is identifiable"]
    if not np.isfinite(sensitivity):
        raise IdentificationError(NAME, "the pressure model could not be simulated; check the recordings")

    def plot(fig):
        ax, res = fit_panels(fig, 3, 1, "air-spring height h_as [mm]", "force F [N]", "N")
        model = A_ef * gauge + fit_area.params["F_0"].value
        ax.plot(h_s * 1e3, F, ".", ms=1, label="measured")
        ax.plot(h_s * 1e3, model, "-", label="A_ef (p - p0) + F_0")
        res.plot(h_s * 1e3, F - model, ".", ms=1)
        ax.legend()
        ax, res = fit_panels(fig, 3, 2, "air-spring height h_as [mm]", "pressure [bar abs]", "mbar")
        ax.plot(h_s * 1e3, p_s / 1e5, ".", ms=1, label="measured")
        ax.plot(h_s * 1e3, p_model_slow / 1e5, "-", label="eqs. 4-6")
        res.plot(h_s * 1e3, (p_s - p_model_slow) / 1e2, ".", ms=1)
        ax.legend()
        ax, res = fit_panels(fig, 3, 3, "time [s]", "pressure [bar abs]", "mbar")
        t = relax.data.index.to_numpy()
        ax.plot(t, p_r / 1e5, ".", ms=1, label="measured")
        ax.plot(t, p_model_relax / 1e5, "-", label=f"α_as = {alpha:.3g}")
        res.plot(t, (p_r - p_model_relax) / 1e2, ".", ms=1)
        ax.set_title("compression and hold")
        ax.legend()

    report = "\n\n".join([f"effective area (eq. 3):\n{fit_area.fit_report()}",
                          f"relaxation (eq. 4):\n{lmfit.fit_report(fit_relax)}",
                          f"slow triangle, α_as fixed (eqs. 4-6):\n{lmfit.fit_report(fit_slow)}",
                          f"slow triangle, α_as free:\n{lmfit.fit_report(fit_free)}"])
    goodness = {"nrmse_force": nrmse(A_ef * gauge + fit_area.params["F_0"].value, F),
                "nrmse_pressure_slow": nrmse(p_model_slow, p_s),
                "nrmse_pressure_relaxation": nrmse(p_model_relax, p_r),
                "nrmse_pressure_relaxation_hold": nrmse(p_model_relax[hold], p_r[hold])}
    stderr = {"A_ef": errors["A_ef"], "alpha_as": e_relax["alpha_as"]}
    # against the noise expected: the load cell's with the pressure's through A_ef (eq. 3); the
    # pressure's with the height reading's through the adiabatic volume law, κ p/h_as (eqs. 4-6)
    F_model = A_ef * gauge + fit_area.params["F_0"].value
    sigma_p = white_noise_level(slow.data["p_as"].to_numpy())
    through_h = base.kappa * p_model_relax / h_r * white_noise_level(h_r)
    residuals = [residual_of("slow triangle's force", "F", F_model - F, F, np.full(F.size, A_ef * sigma_p)),
                 residual_of("hold after the compression", "p_as", p_model_relax[hold] - p_r[hold], p_r,
                             through_h[hold])]
    return StageResult(NAME, {"A_ef": A_ef, "alpha_as": alpha}, stderr, report, goodness, [],
                       correlations=correlations(fit_relax, ["alpha_as", "air_mass"]), notes=notes, plot=plot,
                       residuals=residuals)


STAGE = Stage(NAME, "eqs. 3-6 (A_ef), eq. 4 (α_as), §3.4, Fig. 3", {"air_spring": ("F", "p_as", "h_as")},
              ("A_ef", "alpha_as"), identify, informative="nrmse_pressure_relaxation_hold",
              optional={"air_spring_relaxation": ("p_as", "h_as")})
