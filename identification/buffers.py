"""Buffer stage: k_d1, k_d3, k_u1, k_u3, d_d, d_u of eqs. 9-11 from the slow strokes with the air
spring closed (§3.4, Fig. 6).

The load cell reads F = F_as + F_d + F_ff + F_b; the air-spring force comes from the recorded
pressure (eq. 3), the damper and friction from the earlier stages, and the buffers' six
coefficients are fitted to what remains, on both runs at once. The paper's ±80 mm stroke enters
each buffer by about 7 mm, where the cubic and linear terms and the contact point are hard to tell
apart; the deeper run (to 2 kN) separates them. The report gives the fit on the paper's run alone
for comparison.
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
    bootstrap_spread,
    check_fit,
    correlations,
    cycle_frequency,
    fit_panels,
    nrmse,
    residual_of,
    undetermined,
    white_noise_level,
)
from identification.stage import Prior, Stage
from identification.suspension import friction_stiffness, load_cell_force, motion_path, path_noise
from seat.admissible import ceiling
from seat.forces import buffer_force

NAME = "buffers"
NAMES = ["k_d1", "k_d3", "k_u1", "k_u3", "d_d", "d_u"]
PLOT_MARGIN = 0.010  # m of free travel drawn before each contact point
# the stiffness terms: a stroke that barely enters a buffer leaves its cubic term undetermined (it
# ends at zero), one whose force at the contact is small against the noise its linear term; such a
# term is held at the starting set's value and said so, rather than the whole campaign refused
SECONDARY = ("k_d1", "k_d3", "k_u1", "k_u3")


def _weak(result) -> dict[str, str]:
    """The stiffness terms the fit leaves undetermined, with what it found."""
    out = {n: "it ends at zero, its lower bound" for n in SECONDARY
           if result.params[n].value <= 1e-9 * result.params[n].max}
    for n, e in undetermined(NAME, result, [n for n in SECONDARY if n not in out]).items():
        out[n] = e.found
    return out


def _buffer_data(runs, prior: seat.SeatParameters, z_readings: list[np.ndarray], forces: list[np.ndarray]):
    """(path, F - F_as - F_d - F_ff, recording) of each run: what the buffers must explain."""
    no_buffers = prior.replace(k_d1=0.0, k_d3=0.0, k_u1=0.0, k_u3=0.0, reservoir=False)
    data = []
    for r, z_meas, F in zip(runs, z_readings, forces, strict=True):
        fs = r.meta.sample_rate
        z, v, v_smooth = motion_path(z_meas, fs, cycle_frequency(r, "z"))
        F_rest = load_cell_force(no_buffers, z, v, v_smooth, r.data["p_as"].to_numpy(), fs)[0]
        # the path, not the raw reading, in the buffers' law: its noise would dilute the stiffnesses
        data.append((z, F - F_rest, r))
    return data


BOOTSTRAP = 20
CONTACT_FORCE = 20.0  # N: where F - F_as - F_d - F_ff leaves zero by this much, a buffer has been reached
CONTACT_RANGE = 0.03  # m: the fitted contact points lie within this of the data's estimate
CONTACT_STARTS = (0.0, -0.002, 0.002)  # m: starts of the contact points about the estimate (inwards first)


def contact_points(z: np.ndarray, F_b: np.ndarray) -> tuple[float, float]:
    """Starting values of d_d and d_u [m] from the data: the innermost z below and above the
    stroke's middle half (taken as free travel) where what the buffers must explain, F_b [N],
    exceeds CONTACT_FORCE (or five times its scatter in the middle half, if larger). A stroke that never leaves
    the free-travel line on one side is refused, naming it."""
    lo, hi = float(np.min(z)), float(np.max(z))
    mid = 0.5 * (lo + hi)
    middle = np.abs(z - mid) < 0.25 * (hi - lo)
    level = float(np.median(F_b[middle])) if middle.any() else 0.0  # a load-cell offset the free travel shows
    scatter = float(np.median(np.abs(F_b[middle] - level))) / 0.6745 if middle.any() else 0.0
    loaded = np.abs(F_b - level) > max(CONTACT_FORCE, 5.0 * scatter)
    # the middle half is free travel by this estimate's own assumption: a transient there (a run's
    # first second at ride height, where the friction's state is not yet the plant's) is no contact
    below, above = loaded & (z < mid) & ~middle, loaded & (z > mid) & ~middle
    for side, found, reach in (("bottom", below, lo), ("top", above, hi)):
        if not found.any():
            raise IdentificationError(NAME, f"the strokes do not reach the {side} buffer: the load-cell force "
                                      f"never leaves the free-travel line by {CONTACT_FORCE:g} N (z reaches "
                                      f"{reach * 1e3:.1f} mm); check the buffer recordings")
    return float(np.max(z[below])), float(np.min(z[above]))



def _bootstrap(result, runs, data, prior, friction_samples, residual) -> np.ndarray:
    """The six coefficients refitted on BOOTSTRAP replicates (a parametric bootstrap, as the
    friction stage's): the displacement is the fitted path plus its noise, the load-cell force is
    the fitted model's plus noise of the fit's residual level, and each replicate subtracts the
    friction of one of the friction stage's own replicates, so that its uncertainty carries over."""
    fitted = [result.params[n].value for n in NAMES]
    sigma = float(np.std(result.residual))
    rng = np.random.default_rng(20261)
    n_friction = len(next(iter(friction_samples.values()))) if friction_samples else 0
    # the fitted model's load-cell force along each path: F_rest (fitted friction) + F_b (fitted buffers)
    models = [(z, r.data["F"].to_numpy() - F_b + buffer_force(z, *fitted), r) for z, F_b, r in data]
    sigma_z = [white_noise_level(r.data["z"].to_numpy()) for _, _, r in models]
    out = []
    for i in range(BOOTSTRAP):
        p = prior
        if n_friction:
            p = prior.replace(**{k: float(v[i % n_friction]) for k, v in friction_samples.items()})
        readings = [z + rng.normal(0.0, sz, z.size) for (z, _, _), sz in zip(models, sigma_z, strict=True)]
        forces = [F + rng.normal(0.0, sigma, F.size) for _, F, _ in models]
        rep = _buffer_data(runs, p, readings, forces)
        fit = lmfit.minimize(residual, result.params.copy(), args=(rep,), method="least_squares", x_scale="jac")
        out.append([fit.params[n].value for n in NAMES])
    return np.array(out)


def identify(recs: RecordingSet, start: Prior) -> StageResult:
    """``start.parameters`` carries the earlier stages' values (air spring, damper, friction); the
    friction stage's bootstrap replicates (``start.results["friction"].samples``), where it ran,
    carry its uncertainty over."""
    prior = start.parameters
    friction = start.results.get("friction")
    friction_samples = friction.samples if friction is not None else {}
    runs = recs.find("buffers", NAME)
    data = _buffer_data(runs, prior, [r.data["z"].to_numpy() for r in runs], [r.data["F"].to_numpy() for r in runs])
    d_d0, d_u0 = contact_points(np.concatenate([d[0] for d in data]), np.concatenate([d[1] for d in data]))

    def make_params(d_d=d_d0, d_u=d_u0):
        pars = lmfit.Parameters()
        pars.add("k_d1", value=prior.k_d1, min=0.0, max=ceiling("k_d1"))
        pars.add("k_d3", value=prior.k_d3, min=0.0, max=ceiling("k_d3"))
        pars.add("k_u1", value=prior.k_u1, min=0.0, max=ceiling("k_u1"))
        pars.add("k_u3", value=prior.k_u3, min=0.0, max=ceiling("k_u3"))
        pars.add("d_d", value=d_d, min=d_d0 - CONTACT_RANGE, max=d_d0 + CONTACT_RANGE)
        pars.add("d_u", value=d_u, min=d_u0 - CONTACT_RANGE, max=d_u0 + CONTACT_RANGE)
        return pars

    def residual(pars, sets):
        v = [pars[n].value for n in NAMES]
        return np.concatenate([buffer_force(z, *v[:4], v[4], v[5]) - F_b for z, F_b, _ in sets])

    # the contact points make the objective non-convex: several starts about the data's own estimate
    fits = [lmfit.minimize(residual, make_params(d_d0 + e, d_u0 - e), args=(data,), method="least_squares",
                           x_scale="jac") for e in CONTACT_STARTS]
    result = min(fits, key=lambda f: f.chisqr)
    weak: dict[str, str] = {}
    while True:  # a term the strokes do not determine is held at the starting set's value, and the rest refitted
        new = _weak(result)
        if not new:
            found = [n for n in NAMES if n not in weak]
            values, errors = check_fit(NAME, result, found)
            values |= {n: getattr(prior, n) for n in weak}  # the model's force uses them; they are not reported
            replicates = _bootstrap(result, runs, data, prior, friction_samples or {}, residual)
            # the displacement's noise on the buffers' steep law (up to 4e5 N/m at the deep run's
            # end) biases the stiffnesses upwards (k_d1 by +1 to +4 % of itself); the replicates
            # show the same bias, which is taken off as the friction stage does
            # whether a term is determined is judged on the fit and the replicates' spread (as every
            # stage judges it); what is reported is bias-corrected, its σ with the bias in quadrature
            spread = bootstrap_spread(replicates)
            judged = {n: max(errors[n], float(spread[k])) for k, n in enumerate(NAMES) if n in found}
            new = {n: f"{values[n]:.4g} ± {judged[n]:.2g} with the bootstrap's spread, over half the value"
                   for n in SECONDARY if n in found and judged[n] > 0.5 * abs(values[n])}
            if not new:
                fitted = np.array([values[n] for n in NAMES])
                corrected, widened, bias, replicates = bias_corrected(fitted, replicates)
                values |= {n: float(corrected[k]) for k, n in enumerate(NAMES) if n in found}
                errors = {n: max(errors[n], float(widened[k])) for k, n in enumerate(NAMES) if n in found}
                break
        weak |= new
        for buffer, terms in (("bottom", ("k_d1", "k_d3")), ("top", ("k_u1", "k_u3"))):
            if set(terms) <= set(weak):
                raise IdentificationError(NAME, f"the strokes enter the {buffer} buffer too little to determine "
                                                f"either of its terms ({terms[0]}: {weak[terms[0]]}; {terms[1]}: "
                                                f"{weak[terms[1]]}); stroke deeper, e.g. a run to 2 kN")
        held = result.params.copy()
        for name in weak:
            held[name].set(value=getattr(prior, name), vary=False)
        result = lmfit.minimize(residual, held, args=(data,), method="least_squares", x_scale="jac")
    paper_only = lmfit.minimize(residual, make_params(), args=(data[:1],), method="least_squares", x_scale="jac")

    fits, windows, residuals = [], [], []
    for z, F_b, r in data:
        model = buffer_force(z, *(values[n] for n in NAMES))
        contact = (z < values["d_d"]) | (z > values["d_u"])
        fits.append((r, z, F_b, model))
        windows.append(nrmse(model[contact], F_b[contact]))
        # the path's noise through the buffers' and the friction's stiffness
        fs = r.meta.sample_rate
        _, v, v_smooth = motion_path(r.data["z"].to_numpy(), fs, cycle_frequency(r, "z"))
        F_ff = load_cell_force(prior.replace(**values, reservoir=False), z, v, v_smooth, r.data["p_as"].to_numpy(),
                               fs)[1]
        coefficients, h = [values[n] for n in NAMES], 1e-6
        k_b = (buffer_force(z + h, *coefficients) - buffer_force(z - h, *coefficients)) / (2 * h)
        k_path = k_b + friction_stiffness(prior.replace(**values), F_ff, v)
        moved = np.abs(k_path) * path_noise(r.data["z"].to_numpy(), fs)
        residuals.append(residual_of(f"buffer contact, run {r.meta.run}", "F", model[contact] - F_b[contact],
                                     r.data["F"].to_numpy(), moved[contact]))
    goodness = {"nrmse": nrmse(np.concatenate([f[3] for f in fits]), np.concatenate([f[2] for f in fits])),
                "nrmse_contact": float(max(windows))}

    def plot(fig):
        """The two end stops side by side (the free travel between them carries no buffer force),
        each from PLOT_MARGIN before its contact point to the deepest stroke."""
        stops = (("lower end stop (eq. 9)", lambda z: z < values["d_d"] + PLOT_MARGIN),
                 ("upper end stop (eq. 10)", lambda z: z > values["d_u"] - PLOT_MARGIN))
        for k, (title, near) in enumerate(stops):
            ax, res = fit_panels(fig, 2, k + 1, "relative displacement z [mm]", "buffer force F_b [N]", "N")
            for r, z, F_b, model in fits:
                m = near(z)
                (dots,) = ax.plot(z[m] * 1e3, F_b[m], ".", ms=1,
                                  label=f"measured F - F_as - F_d - F_ff, run {r.meta.run}")
                ax.plot(z[m] * 1e3, model[m], "-", lw=0.8, label=f"eqs. 9-11, run {r.meta.run}")
                res.plot(z[m] * 1e3, F_b[m] - model[m], ".", ms=1, color=dots.get_color())
            ax.axvline((values["d_d"] if k == 0 else values["d_u"]) * 1e3, color="0.5", lw=0.7, ls="--",
                       label="contact point d_d" if k == 0 else "contact point d_u")
            ax.set_title(title)
            ax.legend(fontsize=7)

    def describe(fit) -> str:
        return ", ".join(f"{n} = {fit.params[n].value:.4g} ± {fit.params[n].stderr or float('nan'):.2g}"
                         for n in NAMES)

    notes = ["bootstrap bias taken off (mean of the replicates less the fit): "
             + ", ".join(f"{n} {b / f:+.2%}" for n, b, f in zip(NAMES, bias, fitted, strict=True) if n in found),
             f"the paper's ±80 mm run alone: {describe(paper_only)}",
             f"with the deeper run: {describe(result)}"]
    report = (f"both runs:\n{lmfit.fit_report(result)}\n\nthe paper's ±80 mm run alone:\n"
              f"{lmfit.fit_report(paper_only)}")
    not_determined = {n: (values.pop(n), f"the buffer strokes do not determine it ({why}): the starting set's "
                                         f"({prior.name}) is held") for n, why in weak.items()}
    return StageResult(NAME, values, errors, report, goodness, [], correlations=correlations(result, found),
                       notes=notes, plot=plot, samples={n: replicates[:, k] for k, n in enumerate(NAMES)},
                       not_determined=not_determined, residuals=residuals)


STAGE = Stage(NAME, "eqs. 9-11 (restoring signs), §3.4, Fig. 6", {"buffers": ("F", "z", "p_as")}, tuple(NAMES),
              identify, informative="nrmse_contact", after=("geometry", "air_spring", "damper", "friction"))
