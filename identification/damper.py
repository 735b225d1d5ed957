"""Damper stage: d1, d2, d3 of eq. 7 from force against velocity in the damper's own coordinate
(§3.4, Fig. 4). Both sine runs (±12.5 mm as the paper, ±25 mm to cover the shaker runs'
velocities) are fitted together: F_d = -(d1 u + d2 u² + d3 u³) + F_0, u the damper velocity,
of a sine fitted jointly to the measured stroke and velocity.
"""

from __future__ import annotations

import lmfit
import numpy as np

from identification.common import (
    IdentificationError,
    RecordingSet,
    StageResult,
    check_fit,
    correlations,
    cycle_frequency,
    fit_panels,
    nrmse,
    residual_of,
)
from identification.stage import Prior, Stage
from seat import admissible
from seat.admissible import ceiling
from seat.forces import damper_force

NAME = "damper"


def _eq7(u, d1, d2, d3, F_0):
    """Eq. 7 in the damper's own coordinate (δ_d = 1), plus the load cell's offset F_0 [N]."""
    return damper_force(u, d1, d2, d3, 1.0) + F_0


def refuse_inadmissible(values: dict[str, float]) -> None:
    """Refuse fitted coefficients that :func:`seat.admissible.damper` (the parameter set's own rule)
    refuses, in the damper's own coordinate (δ_d = 1)."""
    found = admissible.damper(values | {"delta_d": 1.0})
    if found:
        name, why = found[0]
        raise IdentificationError(NAME, f"the fitted polynomial is not admissible ({name}: {why}); "
                                  "check the damper recordings' velocity range and sign")


def _steady(rec) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple[float, float, float, float]]:
    """(t, s_d, v_d, F_d) over the run's steady cycles, and a first sine fitted to the stroke.

    The first and last cycle, where a rig fades its sine in and out, are left out.
    """
    f0 = cycle_frequency(rec, "s_d")
    t = rec.data.index.to_numpy()
    steady = (t > t[0] + 1.0 / f0) & (t < t[-1] - 1.0 / f0)
    ts, s = t[steady], rec.data["s_d"].to_numpy()[steady]
    X = np.column_stack([np.sin(2 * np.pi * f0 * ts), np.cos(2 * np.pi * f0 * ts), np.ones_like(ts)])
    a, b, c = np.linalg.lstsq(X, s, rcond=None)[0]
    return (ts, s, rec.data["v_d"].to_numpy()[steady], rec.data["F_d"].to_numpy()[steady],
            (float(np.hypot(a, b)), f0, float(np.arctan2(b, a)), float(c)))


def _noise(x: np.ndarray, model: np.ndarray) -> float:
    """A channel's noise, from a fit's residual (floored for noise-free records)."""
    return max(float(np.std(x - model)), 1e-12 * float(np.ptp(x)))


def identify(recs: RecordingSet, start: Prior) -> StageResult:
    """d1, d2, d3 from the damper's sine runs, started from ``start``'s values (the damper is tested alone)."""
    runs = recs.find("damper", NAME)
    data = [_steady(r) for r in runs]
    # One fit of everything the runs measured: each run's sine (amplitude, frequency, phase,
    # offset) against its stroke and velocity, and eq. 7 against its force at the sine's velocity.
    # The motion's own uncertainty then reaches the coefficients' standard errors, and the
    # velocity sensor's noise stays out of the regressor (where it would bias them).
    params = lmfit.Parameters()
    first = start.parameters
    params.add("d1", value=first.d1, min=0.0, max=ceiling("d1"))
    params.add("d2", value=first.d2, min=-ceiling("d2"), max=ceiling("d2"))
    params.add("d3", value=first.d3, min=0.0, max=ceiling("d3"))
    params.add("F_0", value=0.0)
    for n, (_, _, _, _, (A, f, phi, c)) in enumerate(data):
        params.add(f"A{n}", value=A, min=0.0)
        params.add(f"f{n}", value=f, min=0.5 * f, max=2 * f)
        params.add(f"phi{n}", value=phi)
        params.add(f"c{n}", value=c)

    def motion(pars, n, t):
        A, f, phi, c = (pars[f"{k}{n}"].value for k in ("A", "f", "phi", "c"))
        w = 2 * np.pi * f
        return A * np.sin(w * t + phi) + c, A * w * np.cos(w * t + phi)

    def force(pars, u):
        return _eq7(u, pars["d1"].value, pars["d2"].value, pars["d3"].value, pars["F_0"].value)

    # noise of each channel from a first look: the linear sine fit, and eq. 7 at its velocity
    sigma = []
    for n, (t, s, v, F, _) in enumerate(data):
        s_m, v_m = motion(params, n, t)
        first = lmfit.Model(_eq7, independent_vars=["u"]).fit(F, params, u=v_m)
        sigma.append((_noise(s, s_m), _noise(v, v_m), _noise(F, first.best_fit)))

    def residual(pars):
        parts = []
        for n, ((t, s, v, F, _), (ss, sv, sF)) in enumerate(zip(data, sigma, strict=True)):
            s_m, v_m = motion(pars, n, t)
            parts += [(s - s_m) / ss, (v - v_m) / sv, (F - force(pars, v_m)) / sF]
        return np.concatenate(parts)

    fit = lmfit.minimize(residual, params, method="least_squares", x_scale="jac")
    values, errors = check_fit(NAME, fit, ["d1", "d2", "d3"], may_be_zero=("d2",))
    u = np.concatenate([motion(fit.params, n, t)[1] for n, (t, *_rest) in enumerate(data)])
    F = np.concatenate([d[3] for d in data])
    best = force(fit.params, u)
    refuse_inadmissible(values)
    fast = np.abs(u) > 0.5 * np.max(np.abs(u))

    def plot(fig):
        ax, res = fit_panels(fig, 1, 1, "damper velocity u [m/s]", "damper force F_d [N]", "N")
        for n, (r, (t, _s, _v, F_run, _)) in enumerate(zip(runs, data, strict=True)):
            u_run = motion(fit.params, n, t)[1]
            (dots,) = ax.plot(u_run, F_run, ".", ms=1, label=f"measured, run {r.meta.run}")
            res.plot(u_run, F_run - force(fit.params, u_run), ".", ms=1, color=dots.get_color())
        grid = np.linspace(u.min(), u.max(), 400)
        ax.plot(grid, force(fit.params, grid), "k-", label="eq. 7")
        ax.legend()

    # the damper's velocity is its fitted sine's, free of noise: the force channel's noise alone is expected
    residuals = []
    for n, (r, (t, _s, _v, F_run, _)) in enumerate(zip(runs, data, strict=True)):
        u_run = motion(fit.params, n, t)[1]
        half = np.abs(u_run) > 0.5 * np.max(np.abs(u_run))
        residuals.append(residual_of(f"faster half, run {r.meta.run}", "F_d",
                                     force(fit.params, u_run)[half] - F_run[half], F_run))
    return StageResult(NAME, values, errors, lmfit.fit_report(fit),
                       {"nrmse": nrmse(best, F), "nrmse_fast_half": nrmse(best[fast], F[fast])},
                       [], correlations=correlations(fit, ["d1", "d2", "d3"]), plot=plot, residuals=residuals)


STAGE = Stage(NAME, "eq. 7, §3.4, Fig. 4", {"damper": ("F_d", "v_d", "s_d")}, ("d1", "d2", "d3"), identify,
              informative="nrmse_fast_half")
