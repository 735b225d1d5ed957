"""Friction stage: k_ff, β, γ of the Bouc-Wen law (eq. 8, with the sign of the γ term corrected)
from the two small triangle runs (§3.4, Fig. 5).

The model of the load-cell force (:func:`identification.suspension.load_cell_force`) is
F = F_as + F_d + F_ff + F_b with the air-spring force from the measured pressure (eq. 3 with
the identified A_ef and δ_as), the damper force from the identified polynomial (eq. 7), the
buffers (zero in ±2 mm about ride height), and the friction force simulated along the measured
motion for candidate k_ff, β, γ. The parameters are fitted as k_ff, s = β + γ and d = β - γ; β
and γ follow. A parametric bootstrap (see _bootstrap), which accounts for the displacement's
noise, corrects their bias and gives their standard errors: the replicates' spread and the bias
taken off, in quadrature (or lmfit's, when larger).
"""

from __future__ import annotations

import lmfit
import numpy as np

import seat
from identification.common import (
    IdentificationError,
    RecordingSet,
    StageResult,
    bias_corrected,
    check_fit,
    correlations,
    cycle_frequency,
    fit_panels,
    nrmse,
    residual_of,
    white_noise_level,
)
from identification.stage import Prior, Stage
from identification.suspension import friction_stiffness, load_cell_force, motion_path, path_noise
from seat.admissible import ceiling
from seat.forces import suspension_force
from seat.parameters import BOUC_WEN

NAME = "friction"
NAMES = ("k_ff", "beta", "gamma")
DISTINCT_RATES = 2.0  # runs whose cycle rates differ by less than this factor count as one rate
# the loop's stiffness and shape (k_ff, β, γ apart) need the pre-sliding travel F_sat/k_ff resolved:
# at least this many times the displacement's resolution (its noise, or its step per sample at the
# runs' peak speed, whichever is larger): ten points across the transition, each to a tenth of it
RESOLVED = 10.0


def resolution(runs) -> tuple[float, float, float]:
    """The displacement's resolution [m] on the friction runs: the larger, over the runs, of its
    noise r.m.s. [m] and its step per sample at the triangle's speed, 2·(peak-to-peak)·f [m];
    returned with those two."""
    noise = max(white_noise_level(r.data["z"].to_numpy()) for r in runs)
    step = max(2 * float(np.ptp(r.data["z"].to_numpy())) * cycle_frequency(r, "z") / r.meta.sample_rate
               for r in runs)
    return max(noise, step), noise, step


# the friction force cannot exceed its saturation force: a load cell whose median reads more than
# this many times the starting set's k_ff/(β+γ) above what the air spring, damper and buffers
# carry is not measuring friction (a gauge pressure read as absolute moves it by A_ef·1 bar/δ_as, 250 N)
BALANCE_LIMIT = 3.0


def _force_balance(prior: seat.SeatParameters, z, v_smooth, p_as, F, run: int) -> None:
    """Refuse a friction run whose load cell and air spring disagree by more than friction can."""
    rest = F - suspension_force(z, v_smooth, np.zeros_like(z), p_as, prior.A_ef, prior.delta_as, prior.p0,
                                prior.d1, prior.d2, prior.d3, prior.delta_d, prior.k_d1, prior.k_d3, prior.k_u1,
                                prior.k_u3, prior.d_d, prior.d_u)
    offset, limit = float(np.median(rest)), BALANCE_LIMIT * prior.friction_saturation
    if abs(offset) > limit:
        raise IdentificationError(NAME, f"friction run {run}: the load cell's median force is {offset:+.0f} N from "
                                        f"what the air spring (its measured pressure less p0 = {prior.p0:g} Pa), the "
                                        f"damper and the buffers carry, more than friction can ({limit:.0f} N); is "
                                        "p_as gauge or absolute, and has the load cell an offset?")


def identify(recs: RecordingSet, start: Prior) -> StageResult:
    """``start.parameters`` carries the earlier stages' values (A_ef, δ_as, h0, d1-d3, δ_d)."""
    prior = start.parameters
    runs = recs.find("friction", NAME)
    rates = sorted(cycle_frequency(r, "z") for r in runs)
    shape = rates[-1] > DISTINCT_RATES * rates[0]  # the loop's shape (β - γ) needs two rates; its size one
    data = []
    for r in runs:
        fs = r.meta.sample_rate
        z, v, v_smooth = motion_path(r.data["z"].to_numpy(), fs, cycle_frequency(r, "z"))
        data.append((z, v, v_smooth, r.data["p_as"].to_numpy(), r.data["F"].to_numpy(), fs))
    scale = float(np.std(np.concatenate([d[4] for d in data])))
    for (z, _, vs, pa, F, _), r in zip(data, runs, strict=True):
        _force_balance(prior, z, vs, pa, F, r.meta.run)

    limit = min(ceiling("beta"), ceiling("gamma"))  # β, γ = (s ± d)/2 stay within their plausible ranges
    params = lmfit.Parameters()
    params.add("k_ff", value=prior.k_ff, min=1e3, max=ceiling("k_ff"))
    params.add("s", value=prior.beta + prior.gamma, min=10.0, max=limit)  # β + γ
    params.add("d", value=prior.beta - prior.gamma if shape else 0.0, min=-limit, max=limit, vary=shape)  # β - γ
    params.add("beta", expr="(s + d) / 2")
    params.add("gamma", expr="(s - d) / 2")

    def candidate(pars) -> seat.SeatParameters:
        return prior.replace(k_ff=pars["k_ff"].value, beta=pars["beta"].value, gamma=pars["gamma"].value,
                             reservoir=False)  # the characterisation rig tests the seat without its reservoir

    def residual(pars):
        p = candidate(pars)
        return np.concatenate([(load_cell_force(p, z, v, vs, pa, fs)[0] - F) / scale for z, v, vs, pa, F, fs in data])

    result = lmfit.minimize(residual, params, method="least_squares", x_scale="jac")
    check_fit(NAME, result, ["k_ff", "s", "d"] if shape else ["k_ff", "s"], may_be_zero=("d",))
    travel = 1.0 / result.params["s"].value  # the pre-sliding travel F_sat/k_ff = 1/(β+γ) [m]
    step, noise, per_sample = resolution(runs)
    resolved = travel >= RESOLVED * step
    if not resolved:
        # only the loop's size is carried: k_ff/(β+γ) fitted with β ± γ the starting set's
        params["s"].set(value=prior.beta + prior.gamma, vary=False)
        params["d"].set(value=prior.beta - prior.gamma, vary=False)
        result = lmfit.minimize(residual, params, method="least_squares", x_scale="jac")
        check_fit(NAME, result, ["k_ff"])
    replicates = _bootstrap(result, runs, data, candidate, scale)
    # where the runs cannot separate β and γ, β/γ is an assumption: its spread over RATIO_RANGE
    assumed = _ratio_spread(result, residual) if not (shape and resolved) else None
    # bootstrap bias correction: the displacement's noise biases the loop's shape (γ by about one
    # σ); the replicates, analysed as the recording was, show the same bias, which is taken off
    # (θ = 2θ̂ - mean θ*). The replicates' mean adds σ²/BOOTSTRAP to the corrected value's variance,
    # and the correction itself is uncertain by about its size (over 40 noise seeds the estimated
    # bias scatters by 0.3 σ about a mean of up to 0.6 σ, and k_ff's true bias is larger than the
    # bootstrap's): the bias enters the standard error in quadrature with the spread.
    fitted = np.array([float(result.params[k].value) for k in NAMES])
    corrected, widened, bias, replicates = bias_corrected(fitted, replicates)
    values, errors = {}, {}
    for n, name in enumerate(NAMES):
        values[name] = float(corrected[n])
        errors[name] = max(float(result.params[name].stderr or 0.0), float(widened[n]))
    p = prior.replace(**values, reservoir=False)
    F_sat = values["k_ff"] / (values["beta"] + values["gamma"])
    F_sat_err = float(np.std(replicates[:, 0] / (replicates[:, 1] + replicates[:, 2]), ddof=1))
    if assumed is not None:
        shifts, u = assumed
        errors = {k: float(np.hypot(errors[k], u[n])) for n, k in enumerate(NAMES)}
        F_sat_err = float(np.hypot(F_sat_err, u[3]))
        replicates = replicates + shifts  # the buffers stage sees the assumption's spread too

    fits, windows, residuals = [], [], []
    for (z, v, vs, pa, F, fs), r in zip(data, runs, strict=True):
        F_model, F_ff = load_cell_force(p, z, v, vs, pa, fs)
        reversal = _near_reversals(vs, fs, 0.15)
        fits.append((r, F, F_model, F_ff, z))
        windows.append(nrmse(F_model[reversal], F[reversal]))
        moved = np.abs(friction_stiffness(p, F_ff, v)) * path_noise(r.data["z"].to_numpy(), fs)
        residuals.append(residual_of(f"reversals, run {r.meta.run}", "F", F_model[reversal] - F[reversal], F,
                                     moved[reversal]))
    goodness = {"nrmse": nrmse(np.concatenate([f[2] for f in fits]), np.concatenate([f[1] for f in fits])),
                "nrmse_reversals": float(max(windows))}

    def plot(fig):
        for n, (r, F, F_model, _F_ff, z) in enumerate(fits):
            ax, res = fit_panels(fig, len(fits), n + 1, "z - ride height [mm]", "load-cell force [N]", "N")
            ax.plot((z - p.ride_height) * 1e3, F, ".", ms=1, label="measured")
            ax.plot((z - p.ride_height) * 1e3, F_model, "-", lw=0.8, label="model")
            res.plot((z - p.ride_height) * 1e3, F - F_model, ".", ms=1)
            ax.set_title(f"run {r.meta.run} ({cycle_frequency(r, 'z'):.3g} Hz)")
            ax.legend()

    corr = correlations(result, ["k_ff", "s", "d"])
    notes = [f"β and γ in the paper's labels: {BOUC_WEN['paper']}; in the standard form {BOUC_WEN['standard']}",
             f"saturation force k_ff/(β+γ) = {F_sat:.2f} ± {F_sat_err:.2f} N",
             "bootstrap bias taken off (mean of the replicates less the fit): "
             + ", ".join(f"{k} {b / v:+.2%}" for k, b, v in zip(NAMES, bias, fitted, strict=True)),
             "correlations of the fitted parameters (k_ff, s = β+γ, d = β-γ): "
             + ", ".join(f"{a}-{b} {c:+.3f}" for (a, b), c in corr.items())]
    samples = {name: replicates[:, n] for n, name in enumerate(NAMES)}
    not_determined = {}
    if not resolved:
        why = (f"the displacement's resolution on the friction runs ({noise * 1e3:.3g} mm r.m.s. noise, "
               f"{per_sample * 1e3:.3g} mm a sample at the triangle's speed) is {step / travel:.2g} of the pre-sliding "
               f"travel F_sat/k_ff ≈ {travel * 1e3:.2g} mm (needed: under 1/{RESOLVED:g}); the loop's size "
               f"k_ff/(β+γ) = {F_sat:.2f} ± {F_sat_err:.2f} N is fitted (its σ carries β/γ anywhere from "
               f"{RATIO_RANGE[0]:.3g} to {RATIO_RANGE[1]:.3g}), its stiffness and shape are not: β, γ are "
               f"the starting set's ({prior.name}), k_ff = F_sat·(β+γ)")
        not_determined = {name: (values.pop(name), why) for name in NAMES}
        errors = {}
    elif not shape:
        why = (f"the friction runs have one rate ({rates[0]:.3g} Hz), which determines the loop's size, "
               f"k_ff/(β+γ) = {F_sat:.2f} ± {F_sat_err:.2f} N, not its shape (β − γ): β = γ = (β+γ)/2 assumed, "
               f"as Appendix A has them; k_ff's and F_sat's σ carry β/γ anywhere from {RATIO_RANGE[0]:.3g} to "
               f"{RATIO_RANGE[1]:.3g} (k_ff ± {u[0]:.3g} N/m of it)")
        not_determined = {name: (values.pop(name), why) for name in ("beta", "gamma")}
        errors = {k: v for k, v in errors.items() if k in values}  # the replicates keep β, γ for the buffers
    return StageResult(NAME, values, errors, lmfit.fit_report(result), goodness, [], correlations=corr,
                       notes=notes, plot=plot, samples=samples, not_determined=not_determined, residuals=residuals)


BOOTSTRAP = 20  # replicates of the parametric bootstrap behind the friction's standard errors
# β/γ a seat's friction plausibly has where the runs cannot tell β from γ (one rate, or a loop not
# resolved): the assumption β/γ = 1 (or the starting set's) carries this range's spread, log-uniform
RATIO_RANGE = (1 / 3, 3.0)


def _ratio_spread(result, residual) -> tuple[np.ndarray, np.ndarray]:
    """What the assumed β/γ does to the fit: (shifts (BOOTSTRAP, 3) of (k_ff, β, γ) to add to the
    replicates, one stratified draw of β/γ each; the standard uncertainty (k_ff, β, γ, k_ff/(β+γ))
    the assumption adds).

    (k_ff, β, γ) are refitted with β/γ held at each end of RATIO_RANGE (β + γ fitted where the fit
    fits it, else held), θ(ln β/γ) is taken piecewise linear through those and the fit, and ln β/γ
    as uniform over the range (a rectangular distribution, GUM JCGM 100:2008 §4.3.7), propagated
    by evaluating θ at 401 points (GUM Supplement 1's approach): u² is the mean of (θ − θ̂)².
    """
    s0, d0 = result.params["s"].value, result.params["d"].value
    x0 = float(np.log((s0 + d0) / (s0 - d0)))
    xs, thetas = [x0], [[result.params[k].value for k in NAMES]]
    for r in RATIO_RANGE:
        pars = result.params.copy()
        if pars["s"].vary:
            pars["d"].set(expr=f"s * {(r - 1) / (r + 1)!r}")
        else:
            pars["d"].set(value=s0 * (r - 1) / (r + 1), vary=False)
        fit = lmfit.minimize(residual, pars, method="least_squares", x_scale="jac")
        xs.append(float(np.log(r)))
        thetas.append([fit.params[k].value for k in NAMES])
    order = np.argsort(xs)
    xs, thetas = np.array(xs)[order], np.array(thetas)[order]
    thetas = np.column_stack([thetas, thetas[:, 0] / (thetas[:, 1] + thetas[:, 2])])
    centre = np.array([np.interp(x0, xs, thetas[:, k]) for k in range(4)])

    def at(x: np.ndarray) -> np.ndarray:
        return np.column_stack([np.interp(x, xs, thetas[:, k]) for k in range(4)]) - centre

    lo, hi = np.log(RATIO_RANGE)
    u = np.sqrt(np.mean(at(np.linspace(lo, hi, 401)) ** 2, axis=0))
    draws = lo + (hi - lo) * (np.random.default_rng(20262).permutation(BOOTSTRAP) + 0.5) / BOOTSTRAP
    shifts = at(draws)[:, :3]
    # centred: the replicates keep the stage's values as their mean (the buffers stage's bootstrap
    # would take a mean shift for its own bias)
    return shifts - shifts.mean(axis=0), u


def _bootstrap(result, runs, data, candidate, scale: float) -> np.ndarray:
    """(k_ff, β, γ) refitted on BOOTSTRAP replicates of the recordings (parametric bootstrap).

    The displacement's noise enters the model as motion; least squares' standard errors assume
    it all lies in the force and miss it (by a factor of about 3 here). Each replicate is the
    fitted model's force plus white noise of the fit's residual level, along the fitted path plus
    white noise of the displacement's level (:func:`white_noise_level`), analysed as the recording
    was. Seeded, so the same recordings give the same errors.
    """
    p = candidate(result.params)
    models = []
    for (z, v, vs, pa, F, fs), r in zip(data, runs, strict=True):
        F_model = load_cell_force(p, z, v, vs, pa, fs)[0]
        sigma_z = white_noise_level(r.data["z"].to_numpy())
        models.append((z, F_model, float(np.std(F - F_model)), sigma_z, pa, fs, cycle_frequency(r, "z")))
    rng = np.random.default_rng(20260)
    out = []
    for _ in range(BOOTSTRAP):
        rep = []
        for z, F_model, sigma_F, sigma_z, pa, fs, f in models:
            zr, vr, vsr = motion_path(z + rng.normal(0.0, sigma_z, z.size), fs, f)
            rep.append((zr, vr, vsr, pa, F_model + rng.normal(0.0, sigma_F, z.size), fs))

        def residual(pars, rep=rep):
            q = candidate(pars)
            return np.concatenate([(load_cell_force(q, *d[:3], d[3], d[5])[0] - d[4]) / scale for d in rep])

        fit = lmfit.minimize(residual, result.params.copy(), method="least_squares", x_scale="jac")
        out.append([fit.params[k].value for k in NAMES])
    return np.array(out)


def _near_reversals(v: np.ndarray, fs: float, window_s: float) -> np.ndarray:
    """Samples within ``window_s`` of a change of the direction of motion."""
    moving = np.abs(v) > 0.2 * np.max(np.abs(v))
    sign = np.sign(v) * moving
    flips = np.flatnonzero(np.diff(sign[moving]) != 0)
    idx = np.flatnonzero(moving)[flips]
    mask = np.zeros(v.size, bool)
    half = round(window_s * fs)
    for i in idx:
        mask[max(0, i - half):i + 2 * half] = True
    return mask


STAGE = Stage(NAME, "eq. 8 (γ term's sign corrected), §3.4, Fig. 5", {"friction": ("F", "z", "p_as")}, NAMES,
              identify, informative="nrmse_reversals", after=("geometry", "air_spring", "damper"))
