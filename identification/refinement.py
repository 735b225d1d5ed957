"""The refinement: a few parameters fitted to the shaker runs' training split, by output error.

The component stages identify each force law on its own test; the shaker runs then show what the
assembled model still misses (on the virtual rig, the shear mechanism's inertia, which eq. 2
omits; on its paper-like plant, the pivots' viscous damping, which the damper test cannot see).
This stage starts from the component-identified set and fits at most the parameters the training
runs determine (:func:`identifiability`), each held to its component value by its
standard error (a value no stage identifies, by its assumption's σ), so that it moves only as far
as the shaker data demand.

Residuals are spectral (docs/validation.md, "The refinement"): for each training run, in each
1/3-octave band of 0.5-10 Hz whose measured coherence with the platform is >= 0.9, the log ratio
of simulated to measured band r.m.s. of the seat acceleration (= ln |Ha_sim/Ha_meas|, the
platform being common) and of the suspension deflection. Magnitudes, not time histories: the
anti-alias filter's phase and the friction's stick-slip timing would dominate a time-domain
error, and SEAT, travel and |Ha| are the quantities the model is judged on. Each signal's
residuals are scaled by their own r.m.s. at the fit (re-estimated until it settles), the priors
by the component standard errors.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import lmfit
import numpy as np

import recordings
import seat
from identification.common import IdentificationError
from recordings.spectra import SEGMENT_S, Transforms, segment_length, spectra
from seat import admissible
from seat.parallel import thread_map

STAGE = "refinement"
TRAINING_RUN = 1  # the run of each excitation at the reference condition the refinement fits
BAND_LOW, BAND_HIGH = 0.5, 10.0  # Hz, the comparison band (issue 14; the Wk band's body)
COHERENCE_MIN = 0.9  # a band enters when the measured coherence averaged over it reaches this
# a coherence from few Welch segments means nothing (from one it is 1 for any two signals): a run
# needs this many 16 s segments at 50 % overlap (72 s) to be fitted
MIN_SEGMENTS = 8
MOVE_LIMIT = 3.0  # component standard errors a refined value may move before it is flagged
DETERMINED = 1.0 / 3.0  # a candidate enters when the shaker runs know it to this fraction of its prior σ
CORRELATION_MAX = 0.95  # and no chosen candidate is more correlated with it than this

# the candidates: name -> (finite-difference step [SI], assumption σ for one no stage identifies)
# m_sh: the mechanism's inertia eq. 2 omits (0 in the paper's model); its scale, like m_s's, is
# half of Appendix A's m_s (7 kg): a scissors' links and rollers weigh a few kilograms
# d_p: the pivots' and guides' viscous damping beside the damper (0 in the paper's model); its scale
# a quarter of Appendix A's damper in z, d1/δ_d² ≈ 609 N s/m: a mechanism dissipates less than its damper
# V_add, A_add, alpha_add: the modified seat's reservoir, which no characterisation test sees and a
# lab's exports seldom state; their scales: V_add a quarter of Appendix A's 1.322 L (a volume read
# from a drawing or catalogue, the reservoir's fittings and hose beside it), A_add and alpha_add half
# of Appendix A's 0.1 m² and 25 W/(m² K) (a wall's area and its heat transfer known to a factor)
CANDIDATES: dict[str, tuple[float, float | None]] = {
    "m_sh": (0.25, 3.5), "m_s": (0.25, 3.5), "d_p": (5.0, 150.0), "d1": (0.01, None), "k_ff": (0.01, None),
    "A_ef": (0.002, None), "V_add": (0.01, 0.25 * 1.322e-3), "A_add": (0.01, 0.05), "alpha_add": (0.01, 12.5)}
RELATIVE_STEP = {"d1", "k_ff", "A_ef", "V_add", "A_add", "alpha_add"}  # steps given as a fraction of the value
RESERVOIR = ("V_add", "A_add", "alpha_add")  # candidates only the modified seat's runs can see


class NotRefinable(IdentificationError):
    """The recordings hold nothing the refinement can fit (no training run, no coherent band):
    not a user's mistake; the validation goes on with the component set and says why."""


@dataclass(frozen=True)
class Prior:
    """A candidate's starting value and its standard error, with where they come from."""

    value: float
    sigma: float
    source: str  # "component stage NAME" or "assumption"


@dataclass(frozen=True)
class Run:
    """One training run: the platform acceleration, the measured band values, the bands used."""

    path: Path
    meta: recordings.TestMeta
    a_platform: np.ndarray  # m/s², less its mean
    seat_bands: np.ndarray  # m/s², r.m.s. of the measured seat acceleration per band
    z_bands: np.ndarray  # m, r.m.s. of the measured deflection per band
    used: np.ndarray  # bool per band: coherence >= COHERENCE_MIN


@dataclass
class Refinement:
    """What the refinement found."""

    start: seat.SeatParameters
    refined: seat.SeatParameters
    training: list[Path]
    priors: dict[str, Prior]
    chosen: list[str]
    why: dict[str, str]  # candidate -> why it was chosen or left out
    shaker_sigma: dict[str, float]  # σ of each from the shaker runs, every other candidate free within its prior
    correlation: np.ndarray  # of the candidates from the shaker runs and their priors, CANDIDATES' order
    stderr: dict[str, float]  # σ of each chosen value after the fit (shaker runs and priors)
    residual_rms: tuple[float, float]  # (seat acceleration, deflection) log residuals' r.m.s. at the fit
    start_rms: tuple[float, float]  # the same at the component set
    bands: int  # band residuals used
    evaluations: int
    seconds: float = 0.0
    names: list[str] = field(default_factory=lambda: list(CANDIDATES))
    asked: dict[str, tuple[float, float]] = field(default_factory=dict)  # candidate -> (Δ, σ) the residual asks

    def disagreeing(self) -> list[str]:
        """Component-stage values the shaker runs' remaining residual would move by more than
        MOVE_LIMIT of the combined σ (shaker and component): the two tests disagree. A value the
        runs do not see (nan ± inf) is not among them: there is nothing to disagree with."""
        out = []
        for n, (delta, sigma) in self.asked.items():
            prior = self.priors[n]
            if n not in self.chosen and prior.source != "assumption" and abs(delta) > MOVE_LIMIT * math.hypot(
                    sigma, prior.sigma):
                out.append(n)
        return out

    def moved(self, name: str) -> float:
        """How far ``name`` moved, in its prior standard errors."""
        return (getattr(self.refined, name) - self.priors[name].value) / self.priors[name].sigma

    def flagged(self) -> list[str]:
        """Chosen values moved by more than MOVE_LIMIT of their prior standard errors: the
        component test (or the assumption) and the shaker disagree (a model structure error, not
        a better value)."""
        return [n for n in self.chosen if abs(self.moved(n)) > MOVE_LIMIT]


def bands() -> np.ndarray:
    """(n, 2) edges [Hz] of the 1/3-octave bands (IEC 61260, base 10) centred from 0.5 to 10 Hz."""
    centres = 10.0 ** (np.arange(-3, 11) / 10.0)
    return np.column_stack([centres * 10 ** -0.05, centres * 10 ** 0.05])


def segments(n: int, fs: float) -> int:
    """Welch segments (50 % overlap) in a record of ``n`` samples at ``fs`` [Hz]."""
    length = segment_length(fs, n)
    return 1 + (n - length) // (length - length // 2)


def band_mean(f: np.ndarray, x: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """The mean of a spectrum ``x`` at frequencies ``f`` [Hz] over each band of ``edges``."""
    return np.array([float(np.mean(x[(f >= lo) & (f < hi)])) for lo, hi in edges])


def band_rms(t: Transforms, i: int, edges: np.ndarray) -> np.ndarray:
    """r.m.s. of signal ``i`` of the transforms ``t`` in each band of ``edges`` (from its Welch
    PSD; bands compare by their mean power density as well as by their power)."""
    return np.sqrt(band_mean(t.f, t.density(i), edges))


def band_coherence(t: Transforms, i: int, j: int, edges: np.ndarray) -> np.ndarray:
    """Coherence of signals i and j of ``t``, averaged over each band of ``edges``."""
    return band_mean(t.f, np.abs(t.density(i, j)) ** 2 / (t.density(i) * t.density(j)), edges)


def training_runs(paths: list[Path], seat_name: str, load: float) -> list[Path]:
    """Of the shaker recordings ``paths``, run TRAINING_RUN (or the lowest run) of each excitation
    of ``seat_name`` at ``load`` [kg]: the training split. Every other run is held out."""
    lowest: dict[str, tuple[int, Path]] = {}
    for path in paths:
        meta = recordings.read_meta(path)
        if meta.seat != seat_name or meta.load_mass != load:
            continue
        key = (0 if meta.run == TRAINING_RUN else 1, meta.run)
        have = lowest.get(meta.excitation)
        if have is None or key < have[0]:
            lowest[meta.excitation] = (key, path)
    return sorted(p for _, p in lowest.values())


def read_run(path: Path) -> Run:
    """A training run's measured band values, for the bands where the measurement is coherent."""
    try:
        rec = recordings.read(path)
    except recordings.RecordingError as exc:
        raise IdentificationError(STAGE, str(exc)) from None
    missing = [c for c in ("a_platform", "a_seat", "z") if c not in rec.data.columns]
    if missing:
        raise IdentificationError(STAGE, f"{path}: shaker recording lacks channel(s) {', '.join(missing)}")
    fs, edges = rec.meta.sample_rate, bands()
    a_p, a_s, z = (rec.data[c].to_numpy() for c in ("a_platform", "a_seat", "z"))
    if segments(a_p.size, fs) < MIN_SEGMENTS:
        raise NotRefinable(STAGE, f"{path}: {a_p.size / fs:.0f} s give {segments(a_p.size, fs)} Welch segment(s); "
                           f"a coherence needs at least {MIN_SEGMENTS} ({(MIN_SEGMENTS + 1) * SEGMENT_S / 2:.0f} s)")
    t = spectra(fs, a_p, a_s, z)  # each signal transformed once
    used = (band_coherence(t, 0, 1, edges) >= COHERENCE_MIN) & (band_coherence(t, 0, 2, edges) >= COHERENCE_MIN)
    return Run(path, rec.meta, a_p - np.mean(a_p), band_rms(t, 1, edges), band_rms(t, 2, edges), used)


def _seat_for(p: seat.SeatParameters, meta: recordings.TestMeta) -> seat.SeatParameters:
    return p.replace(reservoir=meta.seat == "modified", name=meta.seat)


def _log_ratios(p: seat.SeatParameters, runs: list[Run]) -> tuple[np.ndarray, np.ndarray]:
    """(seat acceleration, deflection) log ratios simulated/measured, the used bands of every run."""
    edges = bands()

    def one(r: Run) -> tuple[np.ndarray, np.ndarray]:
        try:
            sim = seat.simulate(_seat_for(p, r.meta), r.a_platform, r.meta.sample_rate, r.meta.load_mass)
        except (seat.InputError, seat.ParameterError) as exc:
            raise IdentificationError(STAGE, f"{r.path}: {exc}") from None
        t = spectra(r.meta.sample_rate, sim["x_ddot"].to_numpy(), sim["z"].to_numpy())
        a, z = (band_rms(t, k, edges)[r.used] for k in (0, 1))
        return np.log(a / r.seat_bands[r.used]), np.log(z / r.z_bands[r.used])

    a_out, z_out = zip(*thread_map(one, runs), strict=True)
    return np.concatenate(a_out), np.concatenate(z_out)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x**2)))


def priors_from(parameters: Path, p: seat.SeatParameters) -> dict[str, Prior]:
    """Each candidate's prior: the component stage's value and standard error from the parameter
    file's [identified] table, or for a value no stage identified its assumption σ."""
    try:
        identified = tomllib.loads(Path(parameters).read_text(encoding="utf-8")).get("identified", {})
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise IdentificationError(STAGE, f"{parameters}: cannot read its [identified] table ({exc})") from None
    out = {}
    for name, (_step, assumption) in CANDIDATES.items():
        entry = identified.get(name)
        if isinstance(entry, dict) and entry.get("stderr", 0) > 0:
            out[name] = Prior(float(entry["value"]), float(entry["stderr"]), f"component stage {entry.get('stage')}")
        elif assumption is not None:
            out[name] = Prior(float(getattr(p, name)), assumption, "assumption")
    return out


def _step(name: str, p: seat.SeatParameters) -> float:
    step = CANDIDATES[name][0]
    return step * abs(getattr(p, name)) if name in RELATIVE_STEP else step


def _jacobian(p: seat.SeatParameters, runs: list[Run], names: list[str], scale: tuple[float, float],
              base: np.ndarray) -> np.ndarray:
    """d(scaled residuals)/d(candidate) by forward differences, one column per name."""
    cols = []
    for name in names:
        h = _step(name, p)
        a, z = _log_ratios(p.replace(**{name: getattr(p, name) + h}), runs)
        cols.append((np.concatenate([a / scale[0], z / scale[1]]) - base) / h)
    return np.column_stack(cols)


def _inverse(fisher: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """The covariance of an information matrix, inverted in units of ``unit`` (the priors' σ) so
    that candidates of very different magnitudes do not make it singular in floating point."""
    scaled = fisher * np.outer(unit, unit)
    if not np.all(np.isfinite(scaled)) or np.linalg.cond(scaled) > 1e12:
        return np.full_like(scaled, np.inf)  # a direction the runs do not see: nothing is determined
    return np.linalg.inv(scaled) * np.outer(unit, unit)


def identifiability(p: seat.SeatParameters, runs: list[Run], priors: dict[str, Prior],
                    scale: tuple[float, float]
                    ) -> tuple[list[str], dict[str, float], np.ndarray, dict[str, str]]:
    """Which candidates the training runs determine: (chosen, σ of each from the shaker runs with
    the others free within their priors, the correlation matrix with every prior, why each was
    chosen or not). A candidate enters, most informative
    first, when the shaker runs alone know it to DETERMINED of its prior σ and it is correlated
    with no chosen one beyond CORRELATION_MAX (within the set it would join)."""
    names = [n for n in CANDIDATES if n in priors]
    a, z = _log_ratios(p, runs)
    base = np.concatenate([a / scale[0], z / scale[1]])
    J = _jacobian(p, runs, names, scale, base)
    fisher = J.T @ J
    sigma0 = np.array([priors[n].sigma for n in names])
    # what the runs know of each with the others free within their priors (all free at once is
    # singular: d_p and d1 both damp in proportion to ż), and the correlations with every prior
    sigma = {n: _sigma_of(_others(fisher, sigma0, k)[0]) for k, n in enumerate(names)}
    cov = _inverse(fisher + np.diag(sigma0**-2.0), sigma0)
    d = np.sqrt(np.clip(np.diag(cov), 1e-300, None))
    corr = cov / np.outer(d, d)
    marginal = {n: 1.0 / math.sqrt(fisher[k, k]) if fisher[k, k] > 0 else math.inf for k, n in enumerate(names)}
    chosen: list[str] = []
    why: dict[str, str] = {}
    for n in sorted(names, key=lambda n: marginal[n] / priors[n].sigma):
        k = names.index(n)
        trial = [names.index(c) for c in chosen] + [k]
        sub = _inverse(fisher[np.ix_(trial, trial)], np.array([priors[names[j]].sigma for j in trial]))
        s = math.sqrt(max(sub[-1, -1], 0.0))
        sd = np.sqrt(np.clip(np.diag(sub), 1e-300, None))
        with np.errstate(invalid="ignore"):
            within = np.abs(sub[-1, :-1] / (sd[-1] * sd[:-1]))  # correlation with the chosen, in the trial set
        worst = max(zip(within.tolist(), chosen, strict=True)) if chosen else (0.0, "")
        if s > DETERMINED * priors[n].sigma:
            why[n] = (f"not determined: the shaker runs give ±{s:.3g}, the {priors[n].source} ±{priors[n].sigma:.3g} "
                      f"(needs ≤ {DETERMINED:.2g} of it)")
        elif worst[0] > CORRELATION_MAX:
            why[n] = f"correlated {worst[0]:.2f} with {worst[1]} (limit {CORRELATION_MAX})"
        else:
            chosen.append(n)
            why[n] = f"chosen: the shaker runs give ±{s:.3g} against the {priors[n].source}'s ±{priors[n].sigma:.3g}"
    return chosen, sigma, corr, why


def disagreements(sensitivity: np.ndarray, names: list[str], residual: tuple[np.ndarray, np.ndarray],
                  scale: tuple[float, float], priors: dict[str, Prior], p: seat.SeatParameters
                  ) -> dict[str, tuple[float, float]]:
    """For each candidate i, the move the residual left at ``p`` asks of it from the shaker runs,
    with every other candidate free to move within its prior: (Δ_i, σ_i) from one Gauss-Newton
    step of the whole set with i's own prior left out, (JᵀWJ + P_i)⁻¹ (JᵀWr + P_i d), W the
    residual scale's, P_i the other priors' precisions, d the offsets from them. A move the
    component test excludes is a structure error the refinement cannot fit.

    Solved by eliminating the others (a Schur complement), whose matrix the priors keep well
    conditioned: i's own block may be nearly singular when another candidate does what i does
    (d_p and d1 both damp in proportion to ż), and then i is known only as well as that other
    candidate's prior allows, a large but finite σ_i. (nan, inf) where the runs do not see i."""
    r = np.concatenate(residual)
    w = np.concatenate([np.full(residual[0].size, scale[0] ** -2), np.full(residual[1].size, scale[1] ** -2)])
    fisher = sensitivity.T @ (w[:, None] * sensitivity)
    gradient = sensitivity.T @ (w * r)
    sigma0 = np.array([priors[n].sigma for n in names])
    offset = np.array([getattr(p, n) - priors[n].value for n in names])
    out = {}
    rhs = gradient + sigma0**-2.0 * offset  # i's own entry has no prior term: _others leaves it out
    for k, n in enumerate(names):
        schur, o, solved = _others(fisher, sigma0, k, rhs)
        sigma = _sigma_of(schur)
        out[n] = (float(-(gradient[k] - fisher[o, k] @ solved) / schur) if math.isfinite(sigma) else math.nan, sigma)
    return out


def _sigma_of(information: float) -> float:
    """The standard error an information (precision) gives; inf where it is none."""
    return information**-0.5 if np.isfinite(information) and information > 0 else math.inf


def _others(fisher: np.ndarray, sigma0: np.ndarray, k: int, rhs: np.ndarray | None = None
            ) -> tuple[float, list[int], np.ndarray]:
    """Candidate k's information once every other candidate is free within its prior σ (sigma0):
    the Schur complement F_kk - F_ko (F_oo + P_o)⁻¹ F_ok, the others' indices o, and
    (F_oo + P_o)⁻¹ rhs_o (zeros without ``rhs``). Solved in units of the priors, which keep
    F_oo + P_o well conditioned however alike two candidates are."""
    o = [j for j in range(len(sigma0)) if j != k]
    A = fisher[np.ix_(o, o)] + np.diag(sigma0[o] ** -2.0)
    u = sigma0[o]
    b = np.column_stack([fisher[o, k], np.zeros(len(o)) if rhs is None else rhs[o]])
    with np.errstate(all="ignore"):
        x = np.linalg.solve(A * np.outer(u, u), b * u[:, None]) * u[:, None]
    return float(fisher[k, k] - fisher[o, k] @ x[:, 0]), o, x[:, 1]


def refine(parameters: Path, training: list[Path], start: seat.SeatParameters | None = None) -> Refinement:
    """Refine the parameter file ``parameters`` (component-identified, with its [identified]
    standard errors) on the shaker recordings ``training``."""
    import time

    t0 = time.perf_counter()
    if not training:
        raise NotRefinable(STAGE, "no training run: the refinement needs run "
                                  f"{TRAINING_RUN} of each excitation at the reference condition")
    p = start or seat.load(parameters)
    runs = thread_map(read_run, training)
    if not any(r.used.any() for r in runs):
        raise NotRefinable(STAGE, f"no band of {BAND_LOW:g}-{BAND_HIGH:g} Hz has coherence ≥ "
                                  f"{COHERENCE_MIN} in the training runs ({', '.join(r.path.name for r in runs)})")
    priors = priors_from(parameters, p)
    if not any(r.meta.seat == "modified" for r in runs):  # the reservoir is shut off: nothing to see of it
        priors = {n: v for n, v in priors.items() if n not in RESERVOIR}
    a0, z0 = _log_ratios(p, runs)
    start_rms = (_rms(a0), _rms(z0))
    scale = tuple(max(s, 1e-4) for s in start_rms)
    evaluations = 1
    chosen, shaker_sigma, corr, why = identifiability(p, runs, priors, scale)
    evaluations += len(priors)
    current, stderr, fitted_rms = p, {}, start_rms
    for _ in range(3):  # the residual scale re-estimated at the fit, until it settles
        result = _fit(current, runs, chosen, priors, scale)
        evaluations += result.nfev
        current = p.replace(**{n: result.params[n].value for n in chosen}) if chosen else p
        a, z = _log_ratios(current, runs)
        fitted_rms = (_rms(a), _rms(z))
        new = tuple(max(s, 1e-4) for s in fitted_rms)
        stderr = _stderr(current, runs, chosen, priors, new)
        evaluations += len(chosen)
        settled = all(abs(math.log(n / o)) < 0.2 for n, o in zip(new, scale, strict=True))
        scale = new
        if settled or not chosen:
            break
    names = [n for n in CANDIDATES if n in priors]  # a, z: the residuals at ``current``, from the loop's last pass
    rows = np.concatenate([np.full(a.size, scale[0]), np.full(z.size, scale[1])])
    at_fit = _jacobian(current, runs, names, scale, np.concatenate([a / scale[0], z / scale[1]])) * rows[:, None]
    asked = disagreements(at_fit, names, (a, z), scale, priors, current)
    evaluations += len(names)
    return Refinement(p, current.replace(name=f"{p.name} refined"), list(training), priors, chosen, why, shaker_sigma,
                      corr, stderr, fitted_rms, start_rms, int(sum(r.used.sum() for r in runs)), evaluations,
                      time.perf_counter() - t0, names, asked)


def _stderr(p: seat.SeatParameters, runs: list[Run], chosen: list[str], priors: dict[str, Prior],
            scale: tuple[float, float]) -> dict[str, float]:
    """Standard errors of the chosen values at ``p``: the Gauss-Newton covariance (JᵀJ)⁻¹ of the
    scaled residuals and the priors, from a Jacobian of its own (it holds at a bound, e.g. m_sh
    at 0, where the fit's own estimate is undefined)."""
    if not chosen:
        return {}
    a, z = _log_ratios(p, runs)
    J = _jacobian(p, runs, chosen, scale, np.concatenate([a / scale[0], z / scale[1]]))
    fisher = J.T @ J + np.diag([priors[n].sigma ** -2 for n in chosen])
    cov = _inverse(fisher, np.array([priors[n].sigma for n in chosen]))
    return {n: float(math.sqrt(max(cov[k, k], 0.0))) for k, n in enumerate(chosen)}


def _fit(p: seat.SeatParameters, runs: list[Run], chosen: list[str], priors: dict[str, Prior],
         scale: tuple[float, float]) -> lmfit.minimizer.MinimizerResult:
    params = lmfit.Parameters()
    for n in chosen:  # a start on the bound 0 (m_sh, d_p) moves in by one difference step: the
        # trust region of least_squares' "trf" shrinks with the distance to a bound, and from 1e-10
        # its first steps are too short to pass ftol, so the fit would end where it began
        params.add(n, value=max(getattr(p, n), _step(n, p)), min=0.0, max=admissible.ceiling(n))

    def residual(values: lmfit.Parameters) -> np.ndarray:
        trial = p.replace(**{n: values[n].value for n in chosen}) if chosen else p
        a, z = _log_ratios(trial, runs)
        prior = [(values[n].value - priors[n].value) / priors[n].sigma for n in chosen]
        return np.concatenate([a / scale[0], z / scale[1], prior])

    if not chosen:
        params.add("_none", value=0.0, vary=False)
    return lmfit.minimize(residual, params, method="least_squares", scale_covar=False,
                          diff_step=1e-3) if chosen else _unfitted(residual, params)


def _unfitted(residual, params) -> lmfit.minimizer.MinimizerResult:
    """The result of a fit with nothing to fit: the residuals at the start."""
    result = lmfit.minimizer.MinimizerResult()
    result.params, result.nfev, result.residual = params, 1, residual(params)
    return result
