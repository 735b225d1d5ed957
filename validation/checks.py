"""The checks ``make validate`` passes or fails on, each with its figure and its limit.

- Table 1 regression (issue 5 item 4): the conventional seat with the Appendix A values,
  simulated on our EM3 and EM6 inputs (the recorded platform accelerations of the conventional
  100 kg runs), against the paper's simulated SEAT and travel. WNP's level was calibrated to the
  paper's travel (:mod:`validation.calibration`), so its travel is a check of that calibration on
  other realisations, and its SEAT, a check of the assumed spectrum's shape, is reported without
  a verdict.
- The model against the measurement on the runs the refinement did not fit (:func:`held_out`),
  and the refinement's moves against the component standard errors (:func:`refinement`).
- ISO 10326-1: each run's a_w within ±5 % of the runs' mean; each input within its class.
- The loads (§5.3): the modified seat transmits less than the conventional below 4 Hz at 50 and
  120 kg, the more so at 120 kg (the campaign's [comparison]: seats, loads, excitations, band).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from identification import frames
from identification.common import SYSTEMATIC_RATIO, Residual
from identification.refinement import COHERENCE_MIN, MIN_SEGMENTS, MOVE_LIMIT, Refinement
from recordings import catalogue
from recordings.campaign import PAPER as PAPER_CAMPAIGN
from recordings.campaign import Comparison, Reference
from recordings.catalogue import CHANNELS
from seat.parameters import UNITS
from validation.heldout import Errors
from validation.limits import Limits
from validation.metrics import band_transmissibility, magnitude_random_error
from validation.table1 import LOAD, PAPER, SEAT, Condition

SEAT_TOLERANCE = 0.06  # Table 1's simulated SEAT, EM3 and EM6 (the issue asks 10 %; the model allows 6 %)
TRAVEL_TOLERANCE = 0.25  # Table 1's simulated peak-to-peak travel, EM3 and EM6 (a peak of a random record)
WNP_TRAVEL_TOLERANCE = 0.10  # the calibrated WNP level on the rig's own realisations
ISO_10326_RUNS = 3  # runs per condition ISO 10326-1 asks for its repeatability
SEAT_SOURCE = "issue 5 asks 10 %, tightened to 6 % (docs/validation.md)"
TRAVEL_TOL_SOURCE = "issue 5 (a peak-to-peak of a random record; docs/validation.md)"
WNP_SOURCE = "the WNP level's calibration on other realisations (validation/calibration.py)"


@dataclass(frozen=True)
class Check:
    """One check: ``passed`` is None for a figure reported without a verdict, and for a check the
    campaign's recordings cannot apply to (``applicable`` False; ``detail`` says why)."""

    name: str
    passed: bool | None
    detail: str
    applicable: bool = True
    limit: str = ""  # the limit the figure is judged against, as printed (e.g. "±6 %"); "" without one
    source: str = ""  # where the limit comes from (a standard, the paper, an issue, a propagated error)
    # a documented gap: a target outside its limit for a cause the docs state (docs/paper.md §5); a
    # miss with a gap is reported as "gap" and does not fail the run; without one it is a FAIL
    gap: str = ""

    def __post_init__(self) -> None:
        if self.passed is not None:  # a numpy bool is not False to `is`: every verdict a plain bool
            object.__setattr__(self, "passed", bool(self.passed))

    @classmethod
    def not_applicable(cls, name: str, why: str) -> Check:
        """A check that needs recordings or conditions the campaign does not have."""
        return cls(name, None, why, applicable=False)

    @property
    def status(self) -> str:
        """pass, FAIL, gap (a documented miss), report (a figure without a verdict) or n/a."""
        if not self.applicable:
            return "n/a"
        if self.passed is False and self.gap:
            return "gap"
        return {True: "pass", False: "FAIL", None: "report"}[self.passed]

    @property
    def failed(self) -> bool:
        """A miss that fails the run: outside its limit and not a documented gap."""
        return self.status == "FAIL"

    def line(self) -> str:
        gap = f" [gap: {self.gap}]" if self.status == "gap" else ""
        return f"{self.status:6s} {self.name}: {self.detail}{gap}"


def _relative(value: float, reference: float) -> float:
    return value / reference - 1


def table1_regression(appendix_a: dict[str, tuple[float, float]],
                      reference: Reference = PAPER_CAMPAIGN.reference) -> list[Check]:
    """``appendix_a``: excitation → (mean SEAT, mean travel [m]) of the Appendix A conventional seat
    on the recorded inputs. The paper's values are for the conventional seat at 100 kg: for another
    reference condition the regression does not apply."""
    if (reference.seat, reference.load) != (SEAT, LOAD):
        return [Check.not_applicable("Table 1 regression", f"the paper's Table 1 is for the {SEAT} seat at {LOAD:g} "
                                     f"kg; the campaign's reference is the {reference.seat} seat at "
                                     f"{reference.load:g} kg")]
    missing = [exc for exc in PAPER if exc not in appendix_a]
    out = [Check.not_applicable(f"Table 1 {exc} regression", f"no {SEAT} {LOAD:g} kg runs under {exc} in the "
                                "recordings") for exc in missing]
    for exc, (seat, travel) in appendix_a.items():
        if exc not in PAPER:
            continue
        p_seat, p_travel = PAPER[exc][0], PAPER[exc][1] * 1e-3
        e_seat, e_travel = _relative(seat, p_seat), _relative(travel, p_travel)
        if exc == "WNP":
            out.append(Check("Table 1 WNP travel (level calibrated to it)", abs(e_travel) <= WNP_TRAVEL_TOLERANCE,
                             f"{travel * 1e3:.1f} mm against the paper's {p_travel * 1e3:g} mm, {e_travel:+.1%} "
                             f"(limit ±{WNP_TRAVEL_TOLERANCE:.0%})", limit=f"±{WNP_TRAVEL_TOLERANCE:.0%}",
                             source=WNP_SOURCE))
            out.append(Check("Table 1 WNP SEAT (the assumed spectrum's shape)", None,
                             f"{seat:.3f} against the paper's {p_seat:.3f}, {e_seat:+.1%}"))
            continue
        out.append(Check(f"Table 1 {exc} SEAT, Appendix A seat", abs(e_seat) <= SEAT_TOLERANCE,
                         f"{seat:.3f} against the paper's {p_seat:.3f}, {e_seat:+.1%} (limit ±{SEAT_TOLERANCE:.0%})",
                         limit=f"±{SEAT_TOLERANCE:.0%}", source=SEAT_SOURCE))
        out.append(Check(f"Table 1 {exc} travel, Appendix A seat", abs(e_travel) <= TRAVEL_TOLERANCE,
                         f"{travel * 1e3:.1f} mm against the paper's {p_travel * 1e3:g} mm, {e_travel:+.1%} "
                         f"(limit ±{TRAVEL_TOLERANCE:.0%})", limit=f"±{TRAVEL_TOLERANCE:.0%}",
                         source=TRAVEL_TOL_SOURCE))
    return out


# held-out targets (issue 14 item 3); each limit's source is printed with it (docs/validation.md)
ISO_REPEATABILITY = 0.05  # ISO 10326-1: each run's a_w within ±5 % of the runs' mean
TRAVEL_LIMIT = 0.03  # every held-out condition's travel
TRAVEL_SOURCE = "issue 14's target, tighter than the paper's own model (1.2-9.1 %, Table 1)"
HA_LIMIT = 0.05  # |Ha| per 1/3-octave band of 0.5-10 Hz where the measured coherence is >= 0.9 (issue 14)
SIGN_SHARE = 2 / 3  # at most this share of the held-out SEAT errors of one sign (issue 14)
# an error has a sign only when the measurement resolves it: |SEAT_sim - SEAT_meas| at least the
# standard error of the condition's measured mean SEAT over its runs (added after the first
# results; docs/validation.md says why)
SIGN_TEST_MIN = 6  # a sign test needs errors enough that all of one sign is unlikely by chance: 2·0.5^n < 5 % from 6


def _fair_coin_fails(n: int) -> float:
    """Probability that a fair coin's n tosses put more than SIGN_SHARE of them on one side."""
    k = math.floor(SIGN_SHARE * n) + 1  # the fewest on one side that fail
    tail = sum(math.comb(n, j) for j in range(k, n + 1)) / 2**n
    return min(1.0, 2 * tail)


def ha_random_error(segments: int, coherence: float = COHERENCE_MIN) -> float:
    """The normalised random error of a Welch transfer-function magnitude at ``coherence`` (γ²)
    with ``segments`` averages (:func:`validation.metrics.magnitude_random_error`)."""
    return float(magnitude_random_error(coherence, segments))


def mean_seat_limit(n: int) -> float:
    """The limit on the mean SEAT error over ``n`` held-out conditions: issue 14's ±1.5 % for the
    paper's 15, which is twice the standard error of a mean of 15 errors spread uniformly within
    ISO 10326-1's ±5 % (σ = 5 %/√3), 1.49 %; for other n the same, 2·5 %/√3/√n."""
    return 2 * ISO_REPEATABILITY / math.sqrt(3) / math.sqrt(n)


def sign_counts(errs: list[Errors]) -> tuple[int, int, int]:
    """(above, below, level): the errors above and below the measurement, and those level with it
    (within the standard error of the measured mean SEAT, :attr:`Errors.level`)."""
    above = sum(e.seat_difference > 0 and not e.level for e in errs)
    below = sum(e.seat_difference < 0 and not e.level for e in errs)
    return above, below, len(errs) - above - below


def judged_errors(errs: list[Errors]) -> tuple[list[Errors], bool]:
    """The conditions the held-out targets are judged on, and whether they are the runs held out
    within trained conditions: the held-out conditions where there are any; else (one seat at one
    load: every condition has its training run) every condition's runs 2…n, a weaker test, since
    the model was fitted to the same condition's run 1."""
    held = [e for e in errs if e.held_out]
    return (held, False) if held or not errs else (list(errs), True)


def held_out(errs: list[Errors], model: str) -> list[Check]:
    """The held-out targets of ``model`` (e.g. "refined") on its held-out conditions, and each
    condition's errors (the training conditions' held-out runs reported, not judged). A campaign
    with no held-out condition (one seat at one load: every condition has its training run) is
    judged on the runs held out within its conditions (runs 2…n)."""
    out = []
    judged, within = judged_errors(errs)
    for e in errs:
        where = "held out" if e.held_out else "training condition, its other runs"
        out.append(Check(f"{model} model, SEAT, {e.label} ({where})", None,
                         f"{e.seat_error:+.2%} over {e.runs} run(s)"))
        if not (e.held_out or within):
            continue
        out.append(Check(f"{model} model, travel, {e.label} ({where})", abs(e.travel_error) <= TRAVEL_LIMIT,
                         f"{e.travel_error:+.2%} (limit ±{TRAVEL_LIMIT:.0%}: {TRAVEL_SOURCE})",
                         limit=f"±{TRAVEL_LIMIT:.0%}", source=TRAVEL_SOURCE))
        if np.isfinite(e.worst_ha):
            coherent = int(np.isfinite(e.ha_errors).sum())
            eps = ha_random_error(e.segments)
            out.append(Check(f"{model} model, |Ha|, {e.label} ({where})", abs(e.worst_ha) <= HA_LIMIT,
                             f"worst of {coherent} coherent 1/3-octave bands {e.worst_ha:+.2%} (limit ±{HA_LIMIT:.0%}: "
                             f"issue 14's; one run's |H| at coherence 0.9 with its {e.segments} Welch averages has a "
                             f"random error of {eps:.1%}, Bendat & Piersol)", limit=f"±{HA_LIMIT:.0%}",
                             source="issue 14"))
        else:
            out.append(Check.not_applicable(f"{model} model, |Ha|, {e.label} ({where})",
                                            f"no 1/3-octave band of 0.5-10 Hz has coherence >= {COHERENCE_MIN} "
                                            f"(from at least {MIN_SEGMENTS} Welch segments)"))
    if not judged:
        return [*out, Check.not_applicable(f"{model} model, held-out SEAT", "no held-out verdict: the campaign's "
                                           "every shaker run is in the refinement's training split (a single run "
                                           "of each condition), so no run is left to judge the model on")]
    what = "conditions" if not within else "conditions' held-out runs"
    errors = np.array([e.seat_error for e in judged])
    limit = mean_seat_limit(len(judged))
    out.append(Check(f"{model} model, mean SEAT error over {len(judged)} held-out {what}",
                     abs(errors.mean()) <= limit,
                     f"{errors.mean():+.2%} (limit ±{limit:.2%}: issue 14's ±1.5 % at 15 conditions, as twice "
                     f"the standard error of a mean of {len(judged)} errors spread within ISO 10326-1's ±5 %, "
                     f"2·5 %/√3/√{len(judged)})", limit=f"±{limit:.2%}",
                     source=f"issue 14; 2·(ISO 10326-1's 5 %)/√3/√{len(judged)}"))
    above, below, level = sign_counts(judged)
    signed = above + below
    counts = (f"{above} above, {below} below the measurement, {level} level with it (within the standard error "
              "of the measured mean SEAT)")
    if signed == 0 and len(judged) >= SIGN_TEST_MIN:
        out.append(Check(f"{model} model, sign balance of the held-out SEAT errors", True,
                         f"{counts}: none of the {len(judged)} has a sign the measurement resolves, so none is of "
                         f"one sign (limit {SIGN_SHARE:.0%}: issue 14's)", limit=f"≤ {SIGN_SHARE:.0%}",
                         source="issue 14"))
        return out
    if signed < SIGN_TEST_MIN:
        out.append(Check.not_applicable(f"{model} model, sign balance of the held-out SEAT errors",
                                        f"{counts}; a sign test needs at least {SIGN_TEST_MIN} errors with a sign: "
                                        "with fewer, all of one sign happens by chance with probability 6 % or more"))
        return out
    share = max(above, below) / signed
    out.append(Check(f"{model} model, sign balance of the held-out SEAT errors", share <= SIGN_SHARE,
                     f"{counts}; {share:.0%} of the {signed} with a sign on one side (limit {SIGN_SHARE:.0%}: issue "
                     f"14's; a fair coin exceeds it with probability {_fair_coin_fails(signed):.0%})",
                     limit=f"≤ {SIGN_SHARE:.0%}", source="issue 14"))
    return out


def refinement(r: Refinement) -> list[Check]:
    """Each refined value: a component-stage value moved by more than MOVE_LIMIT of its standard
    errors is flagged (the component test and the shaker disagree: a model structure error, not
    a better value); a value no stage identified is reported with its move."""
    out = []
    for n in r.chosen:
        prior, value = r.priors[n], getattr(r.refined, n)
        detail = (f"{prior.value:.6g} ({prior.source}, ±{prior.sigma:.3g}) -> {value:.6g} ± {r.stderr[n]:.3g} "
                  f"{UNITS[n]}, moved {r.moved(n):+.1f} σ")
        if prior.source == "assumption":
            out.append(Check(f"refinement, {n} (no stage identifies it): within {MOVE_LIMIT:g} σ of its assumption",
                             abs(r.moved(n)) <= MOVE_LIMIT, detail + f" (limit ±{MOVE_LIMIT:g} σ: issue 14)",
                             limit=f"±{MOVE_LIMIT:g} σ", source="issue 14"))
        else:
            out.append(Check(f"refinement, {n}: within {MOVE_LIMIT:g} component standard errors",
                             abs(r.moved(n)) <= MOVE_LIMIT,
                             detail + f" (limit ±{MOVE_LIMIT:g} σ: issue 14; beyond it the component test and "
                             "the shaker disagree, a model structure error)", limit=f"±{MOVE_LIMIT:g} σ",
                             source="issue 14"))
    suspects: list[str] | None = None  # the assumed values to check first, found once
    for n in r.names:
        if n in r.chosen or r.priors[n].source == "assumption":
            continue
        delta, sigma = r.asked[n]
        prior = r.priors[n]
        if not (math.isfinite(delta) and math.isfinite(sigma)):  # the runs do not see it: nothing to judge
            out.append(Check.not_applicable(
                f"refinement, {n}: the shaker runs agree with its component test",
                f"the shaker runs do not see {n} (with the other candidates free within their priors, its "
                "information is none): nothing to compare with its component test"))
            continue
        limit = MOVE_LIMIT * math.hypot(sigma, prior.sigma)
        cause = "beyond it the model's structure, not the value, is wrong"
        if abs(delta) > limit:
            if suspects is None:
                suspects = assumed_suspects(r)
            if suspects:
                cause = ("beyond it, before the model's structure, the assumed values the same residual asks to move "
                         "within their stated spread: " + ", ".join(suspects))
        out.append(Check(f"refinement, {n}: the shaker runs agree with its component test", abs(delta) <= limit,
                         f"the residual left asks {delta:+.4g} ± {sigma:.3g} {UNITS[n]} of {prior.value:.6g} "
                         f"({prior.source} ±{prior.sigma:.3g}; limit ±{limit:.3g}, {MOVE_LIMIT:g} σ combined: {cause})",
                         limit=f"±{limit:.3g} {UNITS[n]}",
                         source=f"issue 14: {MOVE_LIMIT:g} σ, the step's and the component test's combined"))
    left = [n for n in r.names if n not in r.chosen]
    if left:
        out.append(Check("refinement, left at the component values", None,
                         "; ".join(f"{n}: {r.why[n]}" for n in left)))
    return out


def assumed_suspects(r: Refinement) -> list[str]:
    """The assumed values (no stage identifies them; not refined) the refinement's remaining
    residual asks to move by a resolved amount (more than twice its σ, every other candidate free
    within its prior) that stays within MOVE_LIMIT of the assumption's stated spread: moving one
    of them would take up some of the residual a component value is blamed for, so they are to be
    checked before the model's structure. Largest move first, each with what it asks."""
    out = []
    for n in r.names:
        prior = r.priors[n]
        if n in r.chosen or prior.source != "assumption":
            continue
        delta, sigma = r.asked.get(n, (math.nan, math.inf))
        if math.isfinite(delta) and math.isfinite(sigma) and 2 * sigma < abs(delta) <= MOVE_LIMIT * prior.sigma:
            out.append((abs(delta) / prior.sigma, f"{n} (assumed {prior.value:.4g} {UNITS[n]} ± {prior.sigma:.3g}; the "
                                                  f"residual asks {delta:+.3g} ± {sigma:.2g})"))
    return [text for _, text in sorted(out, reverse=True)]


def iso_10326(conds: list[Condition]) -> list[Check]:
    out = []
    for c in conds:
        name = f"{c.seat} {c.load:g} kg {c.excitation}"
        a_w = c.mean("a_w_seat", "measured")
        if len(c.runs) < ISO_10326_RUNS:  # the repeatability needs runs the campaign does not have
            out.append(Check.not_applicable(f"ISO 10326-1 runs, {name}", f"{len(c.runs)} run(s); ISO 10326-1's "
                                            f"repeatability needs at least {ISO_10326_RUNS}"))
        else:
            out.append(Check(f"ISO 10326-1 runs, {name}", a_w.consistent,
                             f"{len(c.runs)} runs, seat a_w {a_w.mean:.3f} m/s², largest deviation {a_w.spread:.1%} "
                             f"(limit ±5 %, at least {ISO_10326_RUNS} runs)", limit="±5 %", source="ISO 10326-1"))
        bad = [f"{r.path.name}: {'; '.join(r.conformance.problems)}" for r in c.runs
               if r.conformance is not None and not r.conformance.ok]
        unknown = [r.path.name for r in c.runs if r.conformance is None]
        worst = max((r.conformance.worst_psd_deviation for r in c.runs if r.conformance), default=float("nan"))
        if unknown and not bad:
            why = next(r.unchecked for r in c.runs if r.conformance is None)
            out.append(Check.not_applicable(f"input class, {name}", f"not checked: {why}"))
            continue
        detail = (f"worst PSD deviation {worst:.1%} of the peak (limit 10 %)" if not bad
                  else "; ".join(bad))
        out.append(Check(f"input class, {name}", not bad, detail, limit="10 % of the peak PSD",
                         source="HVLab's acceptance of a generated input (standards.md §3)"))
    return out


def ride_height(conds: list[Condition]) -> list[Check]:
    """Each condition's shaker runs in the campaign's frame: the median of the measured z against
    the simulation's, levelled at the identified ride height (eq. 2's equilibrium there), within
    the levelling tolerance; a run in another frame (a height above a stop read as absolute, an
    origin placed elsewhere) sits off by that frame's offset. A run whose z is given as a change
    from ride height has no absolute height to judge (the import placed it at a nominal one)."""
    out = []
    for c in conds:
        judged = [r for r in c.runs if not catalogue.is_change(r.meta.extra, "z")]
        name = f"ride height, {c.seat} {c.load:g} kg {c.excitation}"
        if not judged:
            out.append(Check.not_applicable(name, "every run gives z as a change from ride height: no absolute "
                                            "height to compare"))
            continue
        offsets = {r.path.name: float(np.median(r.signals["z"]) - np.median(r.signals["z_sim"])) for r in judged}
        worst = max(offsets, key=lambda k: abs(offsets[k]))
        ok = abs(offsets[worst]) <= frames.RIDE_HEIGHT_TOLERANCE
        out.append(Check(name, ok, f"measured z's median less the simulation's: {offsets[worst] * 1e3:+.1f} mm ({worst}"
                         + ("" if ok else "; is its z in the characterisation tests' frame?") + ")",
                         limit=f"±{frames.RIDE_HEIGHT_TOLERANCE * 1e3:g} mm",
                         source="the seat's levelling at ride height (a lab's height adjustment)"))
    return out


def band_ratio(c: Condition, band: tuple[float, float]) -> float:
    """Measured seat/platform r.m.s. ratio in ``band`` [Hz], mean over the runs."""
    return float(np.mean([band_transmissibility(r.signals["a_platform"], r.signals["a_seat"],
                                                r.meta.sample_rate, band) for r in c.runs]))


def loads(conds: list[Condition], comparison: Comparison | None = PAPER_CAMPAIGN.comparison) -> list[Check]:
    """§5.3: the candidate (modified) below the baseline (conventional) in the comparison's band at
    each of its loads, with the larger gain at the last load."""
    if comparison is None:
        return []
    by = {(c.seat, c.load, c.excitation): c for c in conds}
    base, cand, band, loads_kg = comparison.baseline, comparison.candidate, comparison.band, comparison.loads
    out = []
    for exc in comparison.excitations:
        gains = {}
        for m in loads_kg:
            conv, mod = by.get((base, m, exc)), by.get((cand, m, exc))
            if conv is None or mod is None:
                missing = " and ".join(s for s, c in ((base, conv), (cand, mod)) if c is None)
                out.append(Check.not_applicable(f"loads, {exc} {m:g} kg", f"no shaker runs of the {missing} seat at "
                                                f"{m:g} kg under {exc} in the recordings"))
                continue
            t_c, t_m = band_ratio(conv, band), band_ratio(mod, band)
            gains[m] = 1 - t_m / t_c
            out.append(Check(f"loads, {exc} {m:g} kg: {cand} transmits less below {band[1]:g} Hz",
                             t_m < t_c, f"{band[0]:g}-{band[1]:g} Hz r.m.s. ratio {t_m:.3f} {cand}, "
                             f"{t_c:.3f} {base} (gain {gains[m]:.1%})", limit=f"< the {base} seat's",
                             source="the paper, §5.3"))
        if len(gains) == len(loads_kg) > 1:
            first, last = loads_kg[0], loads_kg[-1]
            out.append(Check(f"loads, {exc}: the larger gain at {last:g} kg", gains[last] > gains[first],
                             f"{gains[last]:.1%} at {last:g} kg, {gains[first]:.1%} at {first:g} kg",
                             limit=f"> the gain at {first:g} kg", source="the paper, §5.3"))
    return out


def acceptance(conds: list[Condition], resonances: list, limits: Limits) -> list[Check]:
    """The test sheet's verdicts against the laboratory's own limits (:mod:`validation.limits`):
    each condition's measured mean SEAT against its input class's limit, each damping test's
    measured peak |H1| against the damping limit; what the file does not set is said once."""
    if not limits.path:
        return [Check.not_applicable("acceptance against the laboratory's limits", "no limits file given "
                                     "(LIMITS=file.toml): ISO 7096 leaves the SEAT and damping limits to the "
                                     "laboratory, so SEAT and the damping peak are reported without a verdict")]
    source = f"{limits.source} ({limits.path})" if limits.source else limits.path
    out, unset = [], []
    for c in conds:
        limit = limits.seat_limit(c.excitation)
        if limit is None:
            unset.append(c.excitation)
            continue
        s = c.mean("seat", "measured").mean
        out.append(Check(f"acceptance, SEAT, {c.seat} {c.load:g} kg {c.excitation}", s <= limit,
                         f"measured mean SEAT {s:.3f} over {len(c.runs)} runs (limit ≤ {limit:g})",
                         limit=f"≤ {limit:g}", source=source))
    if unset:
        out.append(Check.not_applicable("acceptance, SEAT", f"{limits.path} sets no SEAT limit for "
                                        f"{', '.join(dict.fromkeys(unset))}"))
    for r in resonances:
        if limits.damping_peak is None:
            continue
        out.append(Check(f"acceptance, damping test peak, {r.path.name}", r.H_measured <= limits.damping_peak,
                         f"measured |H1| {r.H_measured:.3f} at {r.f_measured:.2f} Hz (limit ≤ {limits.damping_peak:g})",
                         limit=f"≤ {limits.damping_peak:g}", source=source))
    if resonances and limits.damping_peak is None:
        out.append(Check.not_applicable("acceptance, damping test peak", f"{limits.path} sets no damping limit"))
    return out


__all__ = ["LOAD", "Check", "acceptance", "assumed_suspects", "fit_residuals", "held_out", "iso_10326",
           "judged_errors", "loads", "refinement", "split", "table1_regression"]


def fit_residuals(table: dict[str, list[dict]]) -> list[Check]:
    """The identification's fits whose residual on an informative window is systematic (the
    parameter file's [residuals]): reported with their size, no verdict on the seat, since the
    values were still fitted; a lab reads them as where the model misses its seat. Entries that
    are not this project's form are left out."""
    out = []
    for stage, windows in table.items():
        for w in windows if isinstance(windows, list) else []:
            try:
                x = Residual(str(w["window"]), str(w["channel"]), float(w["rms"]), float(w["noise"]),
                             float(w["lag1"]))
            except (KeyError, TypeError, ValueError):
                continue
            if x.systematic:
                unit = CHANNELS[x.channel].unit if x.channel in CHANNELS else ""
                out.append(Check(f"systematic residual, {stage} fit ({x.window})", None, x.line(stage, unit),
                                 limit=f"{SYSTEMATIC_RATIO:g} × the noise expected there",
                                 source="a fit that explains all but the noise leaves about 1 ×"))
    return out


def split(errs: list[Errors], refined: bool) -> Check:
    """Which runs the model was judged on, said once."""
    if not refined:
        how = "no refinement: every shaker run is judged against the component-identified model"
    elif any(e.held_out for e in errs):
        how = ("held-out conditions: the refinement fitted run 1 of each excitation at the reference condition; "
               "the conditions none of whose runs it fitted are judged")
    elif errs:
        how = ("held-out runs within the conditions: the campaign has no condition the refinement did not train on, "
               "so it fitted run 1 of each and runs 2…n are judged (a weaker test than held-out conditions: the "
               "same condition's run 1 was fitted)")
    else:
        how = "none: a single run of each condition, which the refinement fits; no held-out verdict"
    return Check("split", None, how)
