"""``make validate``: every shaker recording against the identified seat, Table 1, and the checks.

Steps: read the identified parameter set (and its covariance); refine it on the training split
(:mod:`identification.refinement`; not with ``--no-refine``); compare each shaker recording
with the identified seat driven by its platform (:mod:`validation.shaker`); group the runs by
seat, load and excitation; Table 1's rows (the campaign's reference seat and load: the paper's
conventional seat at 100 kg); the Table 1 regression of the Appendix A seat on the same inputs;
the identified parameters' uncertainty carried through to Table 1's simulated values; the damping
test; exposure; the checks (:mod:`validation.checks`).

Output folder (default ``out/validation``), written under a temporary name and renamed: the
files of :data:`OUTPUTS` (``table1.csv``, ``table1.md``, ``conditions.csv`` with every seat, load
and excitation, ``checks.txt``, ``report.md``), the refined parameter set :data:`REFINED` and
``figures/`` (those of :func:`pipeline.validation_figures.figures` for the campaign). An earlier
result is kept as ``<out>.previous``.
"""

from __future__ import annotations

import csv
import io
import os
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

import recordings
import seat
from identification.common import IdentificationError
from identification.refinement import NotRefinable, Refinement, refine, training_runs
from pipeline import provenance
from pipeline import summary as S
from pipeline.rounding import md_cell, md_table
from pipeline.validation_figures import figures
from recordings import catalogue, manifest
from recordings.campaign import PAPER, Campaign, from_conditions
from recordings.excitation import CLASSES, InputClass
from recordings.folders import staged
from seat.parallel import thread_map
from seat.parameters import UNITS, dumps, toml_comment, toml_string
from seat.progress import phase
from validation import checks as vchecks
from validation import paper_checks
from validation.assumptions import STEP, Assumption, sensitivities
from validation.damping import Resonance, damping_test
from validation.exposure import ACTION_VALUE, LIMIT_VALUE, time_to_reach
from validation.heldout import Errors, band_centres, errors
from validation.limits import Limits
from validation.metrics import peak_to_peak, seat_factor
from validation.paper_checks import Reproduction
from validation.shaker import STAGE, RunComparison, ValidationError, compare, resimulated, simulate_run
from validation.table1 import Condition, conditions, of_reference, rows, to_csv, to_markdown
from validation.uncertainty import SAMPLES, Interval, draw, propagate, read_covariance
from validation.weighting import wk

OUTPUTS = ("table1.csv", "table1.md", "conditions.csv", "checks.txt", "report.md")  # and figures/
REFINED = "parameters_refined.toml"  # the refined parameter set, when the refinement ran


@dataclass
class Validation:
    """Everything ``make validate`` found."""

    campaign: Campaign
    parameters: seat.SeatParameters
    runs: list[RunComparison]
    conditions: list[Condition]
    table: list[dict]
    appendix_a: dict[str, tuple[float, float]]  # excitation -> (SEAT, travel [m]), Appendix A seat
    intervals: dict[str, tuple[Interval, Interval]]  # excitation -> (SEAT, travel [m]) over parameter draws
    refused_draws: int
    samples: int  # parameter draws behind the intervals
    resonances: list[Resonance]
    checks: list[vchecks.Check]
    seconds: dict[str, float] = field(default_factory=dict)
    assumptions: list[Assumption] = field(default_factory=list)  # values not identified, with their effect
    training: list[Path] = field(default_factory=list)  # the refinement's training split
    refinement: Refinement | None = None  # None with --no-refine
    errors: list[Errors] = field(default_factory=list)  # the validated model's, per condition, held-out runs
    component_errors: list[Errors] = field(default_factory=list)  # the component-only model's
    limits: Limits = field(default_factory=Limits)  # the laboratory's acceptance limits (test sheet)
    reproduction: Reproduction | None = None  # the paper's Table 1 from stated assumptions (docs/paper.md)

    @property
    def model(self) -> str:
        """Which model the checks judge: "refined" or "component-only"."""
        return "component-only" if self.refinement is None else "refined"

    @property
    def failed(self) -> list[vchecks.Check]:
        return [c for c in self.checks if c.failed]

    @property
    def gaps(self) -> list[vchecks.Check]:
        """Targets missed for a documented cause (docs/paper.md §5): reported, not failed."""
        return [c for c in self.checks if c.status == "gap"]

    @property
    def not_applicable(self) -> list[vchecks.Check]:
        return [c for c in self.checks if not c.applicable]


def _recordings(folder: Path) -> tuple[list[Path], list[Path]]:
    """(shaker, damping) recordings of ``folder``."""
    if not folder.is_dir():
        raise ValidationError("recordings", f"{folder} is not a folder of recordings "
                              "(make recordings, or RECORDINGS=dir)")
    try:
        manifest.check(folder)
    except recordings.RecordingError as exc:
        raise ValidationError("recordings", str(exc)) from None
    shaker, damping = [], []
    for path in sorted(folder.glob("*.mcap")):
        try:
            kind = recordings.read_meta(path).test_kind
        except recordings.RecordingError as exc:
            raise ValidationError("recordings", str(exc)) from None
        (shaker if kind == catalogue.SHAKER else damping if kind == catalogue.DAMPING else []).append(path)
    if not shaker:
        raise ValidationError(STAGE, f"no shaker recording in {folder} (make recordings, or RECORDINGS=dir)")
    return shaker, damping


def _appendix_a(conds: list[Condition], campaign: Campaign) -> dict[str, tuple[float, float]]:
    """The Appendix A conventional seat on Table 1's recorded inputs: mean SEAT and travel (none
    when the campaign's reference is not the paper's Table 1 condition)."""
    p = seat.conventional()
    out: dict[str, tuple[float, float]] = {}
    if campaign.reference != PAPER.reference:
        return out
    for c in conds:
        if of_reference(c, campaign.reference):
            s, d = [], []
            for r in c.runs:
                a_p, fs = r.signals["a_platform"], r.meta.sample_rate
                a_sim, z_sim = simulate_run(p, a_p, fs, campaign.reference.load)
                s.append(seat_factor(a_p, a_sim, fs))
                d.append(peak_to_peak(z_sim))
            out[c.excitation] = (float(np.mean(s)), float(np.mean(d)))
    return out


def _campaign_of(runs: list[RunComparison], recordings_dir: Path) -> Campaign:
    """The paper's campaign when the virtual rig recorded it (the folder's manifest has the rig's
    configuration, and every condition is one of the paper's, its reference among them), else the
    one the recordings amount to (:func:`recordings.campaign.from_conditions`): a laboratory's
    recordings are never taken for the paper's, whatever their conditions."""
    keys = [(r.meta.seat, r.meta.load_mass, r.meta.excitation) for r in runs]
    made = manifest.read(recordings_dir) or {}
    papers = {(s, m, e) for s in PAPER.seats for m in PAPER.loads for e in PAPER.excitations}
    if ("config" in made and set(keys) <= papers
            and any((s, m) == (PAPER.reference.seat, PAPER.reference.load) for s, m, _ in keys)):
        return PAPER
    per = [keys.count(k) for k in dict.fromkeys(keys)]
    return from_conditions(list(dict.fromkeys(keys)), min(per), runs[0].meta.sample_rate,
                           float(runs[0].t[-1] - runs[0].t[0]))


def run(recordings_dir: Path, parameters: Path, samples: int = SAMPLES, campaign: Campaign | None = None,
        refined: bool = True, limits: Limits | None = None) -> Validation:
    """Validate the parameter file ``parameters`` on the shaker recordings of ``recordings_dir``;
    Table 1, the checks and the figures are those of ``campaign`` (default: the paper's when the
    recordings hold its reference condition, else the campaign the recordings amount to). With
    ``refined`` the parameters are first refined on the training split (run 1 of each excitation
    at the reference condition) and the refined model is the one validated; either way the
    targets are judged on the runs outside the split. ``limits``: the laboratory's acceptance
    limits for the test sheet (none set by default)."""
    seconds = {}
    limits = limits or Limits()
    if not parameters.exists():
        raise ValidationError(STAGE, f"{parameters}: no identified parameter set (make identify)")
    component = seat.load(parameters)
    shaker, damping = _recordings(recordings_dir)
    with phase("shaker runs", total=len(shaker)) as t:
        classes = (campaign or PAPER).input_classes
        component_runs = thread_map(t.counted(lambda path: compare(path, component, classes)), shaker)
    seconds["shaker runs"] = t.seconds
    campaign = campaign or _campaign_of(component_runs, recordings_dir)
    ref = campaign.reference
    training = training_runs(shaker, ref.seat, ref.load)
    refinement, p, runs, unrefined = None, component, component_runs, []
    if refined:
        with phase("refinement") as t:
            try:
                refinement = refine(parameters, training, component)
            except NotRefinable as exc:
                why = str(exc).removeprefix("stage refinement: ")
                unrefined = [vchecks.Check.not_applicable("refinement", f"{why}; the component-identified set is "
                                                          "validated")]
            except IdentificationError as exc:
                raise ValidationError("refinement", str(exc).removeprefix("stage refinement: ")) from None
            if refinement is not None:
                p = refinement.refined
                with phase("shaker runs again, refined", total=len(component_runs)) as again:
                    runs = thread_map(again.counted(lambda r: resimulated(r, p)), component_runs)
        seconds["refinement"] = t.seconds
    conds = conditions(runs, ref)
    table = rows(conds, ref, paper=campaign.paper)
    with phase("Table 1 regression") as t:
        appendix = _appendix_a(conds, campaign) if campaign.paper else {}
    seconds["Table 1 regression"] = t.seconds
    with phase("Table 1 reproduced") as t:
        reproduction = (paper_checks.reproduce() if campaign.paper and campaign.reference == PAPER.reference
                        else None)
    seconds["Table 1 reproduced"] = t.seconds
    intervals, refused = {}, 0
    covariance = parameters.with_name("covariance.csv")
    reference = [c for c in conds if of_reference(c, ref)] if covariance.exists() and samples > 0 else []
    with phase("uncertainty: parameter draws", total=len(reference) * samples or None) as t:
        if reference:
            names, cov = read_covariance(covariance)
            draws, refused = draw(p, names, cov, samples)
            for c in reference:
                intervals[c.excitation] = propagate(draws, c, t.counted)
    seconds["uncertainty"] = t.seconds
    with phase("damping test") as t:
        resonances = [damping_test(path, p) for path in damping]
    seconds["damping test"] = t.seconds
    with phase("assumptions") as t:
        assumed = sensitivities(p, parameters, [c for c in conds if c.load == ref.load],
                                refinement.chosen if refinement else ())
    seconds["assumptions"] = t.seconds
    split = set(training) if refinement is not None else set()  # without a refinement no run was fitted
    with phase("held-out comparison") as t:
        errs = errors(conds, split)
        component_errs = errors(conditions(component_runs, ref), split) if refinement else errs
    seconds["held-out comparison"] = t.seconds
    model = "component-only" if refinement is None else "refined"
    found = ((vchecks.table1_regression(appendix, ref) if campaign.paper else [])
             + (paper_checks.checks(reproduction) if reproduction else [])
             + [vchecks.split(errs, refinement is not None)] + vchecks.held_out(errs, model)
             + (vchecks.refinement(refinement) if refinement else unrefined)
             + vchecks.iso_10326(conds) + vchecks.ride_height(conds) + vchecks.loads(conds, campaign.comparison)
             + vchecks.acceptance(conds, resonances, limits))
    if not table:
        found.append(vchecks.Check.not_applicable("Table 1", f"no shaker runs of the {ref.seat} seat at "
                                                  f"{ref.load:g} kg (the campaign's reference)"))
    found += vchecks.fit_residuals(tomllib.loads(parameters.read_text(encoding="utf-8")).get("residuals", {}))
    found += [vchecks.Check(f"assumption {a.name}", None, a.line()) for a in assumed]
    return Validation(campaign, p, runs, conds, table, appendix, intervals, refused, samples, resonances, found,
                      seconds, assumed, sorted(split), refinement, errs, component_errs, limits, reproduction)


# --- what it writes ----------------------------------------------------------------------------


def intended_a_w(excitation: str, classes: dict[str, InputClass] = CLASSES) -> float:
    """Wk-weighted r.m.s. [m/s²] of the class's target PSD (ISO 10326-1's intended input a*_wP)."""
    f = np.linspace(0.05, 60.0, 200_001)
    return float(np.sqrt(np.trapezoid(classes[excitation].psd(f) * np.abs(wk(f)) ** 2, f)))


def conditions_csv(v: Validation) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["seat", "load_kg", "excitation", "runs", "seat_meas", "seat_meas_spread", "seat_sim",
                "seat_spectral_meas", "disp_meas_mm", "disp_sim_mm", "a_w_platform", "a_w_seat_meas",
                "a_w_seat_sim", "vdv_seat_meas", "vdv_seat_sim", "rms_seat_meas", "rms_seat_sim"])
    for c in v.conditions:
        m = {k: (c.mean(k, "measured"), c.mean(k, "simulated")) for k in
             ("seat", "seat_spectral", "travel", "a_w_platform", "a_w_seat", "vdv_seat", "rms_seat")}
        w.writerow([c.seat, f"{c.load:g}", c.excitation, len(c.runs), f"{m['seat'][0].mean:.6g}",
                    f"{m['seat'][0].spread:.4g}", f"{m['seat'][1].mean:.6g}", f"{m['seat_spectral'][0].mean:.6g}",
                    f"{m['travel'][0].mean * 1e3:.6g}", f"{m['travel'][1].mean * 1e3:.6g}",
                    f"{m['a_w_platform'][0].mean:.6g}", f"{m['a_w_seat'][0].mean:.6g}",
                    f"{m['a_w_seat'][1].mean:.6g}", f"{m['vdv_seat'][0].mean:.6g}", f"{m['vdv_seat'][1].mean:.6g}",
                    f"{m['rms_seat'][0].mean:.6g}", f"{m['rms_seat'][1].mean:.6g}"])
    return buf.getvalue()


def _hours(seconds: float) -> str:
    return "> 24 h" if seconds > 24 * 3600 else f"{seconds / 3600:.1f} h"


def reproduction_md(r: Reproduction) -> list[str]:
    """The paper's Table 1 under the reconstructed choices and the first ones (docs/paper.md)."""
    rows = []
    for k in paper_checks.FIGURES:
        rec, cur, paper = r.reconstructed[k].mean, r.current[k].mean, paper_checks.PAPER[k]
        scale, unit = (1e3, " mm") if k.endswith("travel") else (1.0, "")
        gap = k in paper_checks.KNOWN_GAPS and abs(rec / paper - 1) > paper_checks.limit_of(k)
        rows.append([k, f"{paper * scale:.3g}{unit}", f"{rec * scale:.3g}{unit}", f"{rec / paper - 1:+.1%}",
                     f"±{paper_checks.limit_of(k):.0%}", f"{cur * scale:.3g}{unit}", f"{cur / paper - 1:+.1%}",
                     paper_checks.KNOWN_GAPS[k] if gap else ""])
    return ["### The paper's Table 1 from stated assumptions (docs/paper.md)", "",
            "The Appendix A conventional seat simulated on synthesised inputs "
            f"({len(paper_checks.CURRENT.seeds)} realisations of {paper_checks.CURRENT.duration:g} s per figure), "
            "under the choices the paper's Table 1 implies: "
            + "; ".join(f"{n} = {val:g} {u} ({src})" for n, val, u, src in paper_checks.assumptions())
            + "; and under the first choices (flat WNP calibrated to 71 mm, δ_d 3.1286).", "",
            *md_table(["figure", "paper", "reconstructed", "departure", "target", "first choices", "departure",
                       "documented gap"], rows), ""]


def _assumptions_md(assumed: list[Assumption]) -> list[str]:
    """The report's table of assumptions: each value not identified, its source and its effect."""
    if not assumed:
        return []
    labels = list(assumed[0].effect)
    out = ["## Assumptions", "",
           f"Values the simulation uses that the recordings did not determine, largest effect first: the change "
           f"of SEAT and travel (first run of each condition at the reference load) when each is moved by "
           f"+{STEP:.0%}.", "",
           *md_table(["parameter", "value", "source", *(f"{lb}: SEAT, travel" for lb in labels)],
                     [[a.name, f"{a.value:.6g} {UNITS[a.name]}", a.origin,
                       *(f"{a.effect[lb][0]:+.2%}, {a.effect[lb][1]:+.2%}" for lb in labels)] for a in assumed])]
    return [*out, ""]


def refinement_md(r: Refinement) -> list[str]:
    """The report's refinement section: the training split, the candidates and why each was chosen
    or not, their correlation, the refined values and their moves."""
    out = ["## Refinement on the shaker runs' training split", "",
           f"Training runs: {', '.join(f'`{p.name}`' for p in r.training)} ({r.bands} coherent band values; "
           f"{r.evaluations} simulations of the split, {r.seconds:.1f} s). Residuals: ln(simulated/measured) "
           "band r.m.s. of the seat acceleration and the deflection in the 1/3-octave bands of 0.5-10 Hz "
           "with measured coherence ≥ 0.9; r.m.s. of those residuals at the component set "
           f"{r.start_rms[0]:.2%} (acceleration), {r.start_rms[1]:.2%} (deflection); at the refined set "
           f"{r.residual_rms[0]:.2%}, {r.residual_rms[1]:.2%}.", "",
    ]
    rows = []
    for n in r.names:
        pr = r.priors[n]
        refined = ([f"{getattr(r.refined, n):.6g}", f"{r.stderr[n]:.3g}", f"{r.moved(n):+.1f} σ"] if n in r.chosen
                   else ["–", "–", "–"])
        rows.append([f"{n} [{UNITS[n]}]", f"{pr.value:.6g}", f"{pr.sigma:.3g}", pr.source, f"{r.shaker_sigma[n]:.3g}",
                     *refined, r.why[n]])
    out += md_table(["candidate", "start", "prior σ", "prior from",
                     "σ from the shaker runs (the others within their priors)",
                     "refined", "σ", "moved", "decision"], rows)
    out += ["", "Correlation of the candidates from the shaker runs and their priors:", "",
            "| | " + " | ".join(r.names) + " |", "|---|" + "---|" * len(r.names)]
    out += [f"| {n} | " + " | ".join(f"{x:+.2f}" for x in row) + " |" for n, row in zip(r.names, r.correlation,
                                                                                       strict=True)]
    flagged = r.flagged()
    out += ["", (f"**Flagged** (moved beyond {vchecks.MOVE_LIMIT:g} component standard errors: the component "
                 f"test and the shaker disagree, a model structure error): {', '.join(flagged)}.") if flagged
            else f"No component-stage value moved beyond {vchecks.MOVE_LIMIT:g} of its standard errors.", ""]
    return out


def _pct(x: float) -> str:
    return "–" if not np.isfinite(x) else f"{x:+.2%}"


def noise_md(runs: list[RunComparison]) -> str:
    """The z transducer's noise and the share of the travel it adds, as the comparison reads it."""
    if not runs:
        return ""
    sigma = np.array([r.z_noise for r in runs]) * 1e3
    share = np.array([r.travel_noise_share for r in runs])
    return (f"The simulated travel is read through the z transducer's noise as each recording shows it "
            f"({sigma.min():.3g}–{sigma.max():.3g} mm r.m.s.), which adds {share.min():.2%}–{share.max():.2%} to a "
            "run's peak-to-peak travel.")


def held_out_md(v: Validation) -> list[str]:
    """Per condition, the component-only and the refined model's errors side by side, and the
    held-out conditions' mean and sign balance."""
    both = v.refinement is not None
    out = ["## Held out: the runs the refinement did not fit", "",
           f"Training split: {', '.join(p.name for p in v.training) or 'none'}. Errors are (simulated − measured) "
           "/ measured over each condition's runs outside the split; |Ha|: the worst 1/3-octave band of "
           f"0.5-10 Hz with coherence ≥ 0.9 (centres {', '.join(f'{f:.2g}' for f in band_centres())} Hz). "
           + noise_md(v.runs), "",
           "| condition | split | runs | SEAT: component-only | SEAT: refined | travel: component-only | "
           r"travel: refined | worst \|Ha\|: component-only | refined |", "|---|---|---|---|---|---|---|---|---|"]
    for e, c in zip(v.errors, v.component_errors, strict=True):
        r = e if both else None
        out.append(f"| {md_cell(e.label)} | {'held out' if e.held_out else 'training condition'} | {e.runs} | "
                   f"{_pct(c.seat_error)} | {_pct(r.seat_error) if r else '–'} | {_pct(c.travel_error)} | "
                   f"{_pct(r.travel_error) if r else '–'} | {_pct(c.worst_ha)} | {_pct(r.worst_ha) if r else '–'} |")
    for name, errs in (("component-only", v.component_errors), ("refined", v.errors if both else [])):
        held, within = vchecks.judged_errors(errs)
        judged = np.array([e.seat_error for e in held])
        if judged.size:
            above, below, level = vchecks.sign_counts(held)
            what = "conditions' held-out runs" if within else "held-out conditions"
            out += ["", f"{name}: mean SEAT error over {judged.size} {what} {judged.mean():+.2%} "
                    f"(limit ±{vchecks.mean_seat_limit(judged.size):.2%}); {above} above, {below} below the "
                    f"measurement, {level} level with it (within the standard error of the "
                    "measured mean SEAT); travel errors "
                    f"{min(e.travel_error for e in held):+.2%} to {max(e.travel_error for e in held):+.2%}."]
    return [*out, "", *verdict_md(v), ""]


def verdict_md(v: Validation) -> list[str]:
    """One paragraph: whether the validated model meets the held-out targets, and where it does
    not, by how much and what the refinement's diagnostics point at."""
    judged, within = vchecks.judged_errors(v.errors)
    failed = [c for c in v.failed if "held out" in c.name or "held-out" in c.name or "its other runs" in c.name
              or c.name.startswith("refinement")]
    if not judged:
        return ["**Verdict:** no held-out verdict: every shaker run is in the refinement's training split (a single "
                "run of each condition), so no run is left to judge the model on."]
    what = "conditions' held-out runs (runs 2…n; their run 1 was fitted)" if within else "conditions"
    if not failed:
        return [f"**Verdict:** the {v.model} model meets every held-out target on {len(judged)} {what}."]
    seat = np.array([e.seat_error for e in judged])
    travel = max((e.travel_error for e in judged), key=abs)
    ha = [e.worst_ha for e in judged if np.isfinite(e.worst_ha)]
    worst_ha = max(ha, key=abs) if ha else float("nan")
    out = [f"**Verdict: the {v.model} model cannot represent this plant within the held-out targets.** Over "
           f"{len(judged)} {'held-out ' if not within else ''}{what} the mean SEAT error is {seat.mean():+.2%} (limit "
           f"±{vchecks.mean_seat_limit(len(judged)):.2%}), the largest travel error {travel:+.2%} (limit "
           f"±{vchecks.TRAVEL_LIMIT:.0%}), the largest |Ha| error {_pct(worst_ha)} (limit ±{vchecks.HA_LIMIT:.0%}); "
           f"{len(failed)} held-out or refinement checks failed."]
    r = v.refinement
    if r is not None and r.disagreeing():
        asks = "; ".join(f"{n} {r.asked[n][0]:+.4g} ± {r.asked[n][1]:.3g} {UNITS[n]} "
                         f"({r.asked[n][0] / r.priors[n].value:+.1%} of its {r.priors[n].source} value, known there "
                         f"to ±{r.priors[n].sigma:.3g})" for n in r.disagreeing())
        out += ["", f"What the shaker runs' remaining residual asks of values the component tests fixed: {asks}. "
                "The component tests exclude those moves, so the refinement does not make them: the shaker runs "
                "hold an effect the model's structure lacks (of the kind those parameters stand for), not a "
                "better value of them."]
    return out


def report_md(v: Validation, recordings_dir: Path, parameters: Path) -> str:
    out = ["# Validation report", "",
           f"Recordings `{recordings_dir}`; parameters `{parameters}`. {len(v.runs)} shaker runs in "
           f"{len(v.conditions)} conditions; {sum(v.seconds.values()):.1f} s "
           f"({', '.join(f'{k} {s:.1f} s' for k, s in v.seconds.items())}).", "",
           "Each shaker recording's platform acceleration (less its mean) drives the identified seat from "
           "static equilibrium. SEAT = a_wS/a_wP (Wk, ISO 2631-1, applied as its exact response on the "
           "FFT); travel is the peak-to-peak relative displacement; values are means over the runs "
           "(ISO 10326-1). Spectra: Welch, Hann, 16 s segments (Δf = 0.0625 Hz), 50 % overlap.", "",
           f"Campaign: {v.campaign.name} (reference condition {v.campaign.reference.seat} seat at "
           f"{v.campaign.reference.load:g} kg).", "",
           f"## Table 1 ({v.campaign.reference.seat} seat, {v.campaign.reference.load:g} kg)", "",
           to_markdown(v.table)]
    if v.intervals:
        out += [f"Uncertainty of the simulated values: {v.samples} parameter sets drawn from the identification's "
                f"covariance ({v.refused_draws} unphysical draws refused), each simulated on the same inputs; "
                "mean and 95 % interval:", "", "| excitation | SEAT sim | 95 % interval | travel sim [mm] | "
                "95 % interval [mm] |", "|---|---|---|---|---|"]
        for exc, (s, d) in v.intervals.items():
            out.append(f"| {exc} | {s.mean:.4f} | {s.low:.4f} – {s.high:.4f} | {d.mean * 1e3:.2f} | "
                       f"{d.low * 1e3:.2f} – {d.high * 1e3:.2f} |")
        out.append("")
    out += ["Spreads over the runs (largest deviation of a run from the mean):", ""]
    for c in v.conditions:
        if (c.seat, c.load) == (v.campaign.reference.seat, v.campaign.reference.load):
            out.append(f"- {c.excitation}: SEAT measured {c.mean('seat', 'measured').spread:.1%}, simulated "
                       f"{c.mean('seat', 'simulated').spread:.1%}; travel measured "
                       f"{c.mean('travel', 'measured').spread:.1%}, simulated "
                       f"{c.mean('travel', 'simulated').spread:.1%}")
    if v.appendix_a:  # the paper's own campaign only
        out += ["", "### Regression: the Appendix A conventional seat on the same inputs", ""]
        for exc, (s, d) in v.appendix_a.items():
            out.append(f"- {exc}: SEAT {s:.4f}, travel {d * 1e3:.1f} mm")
    out += ["", *(reproduction_md(v.reproduction) if v.reproduction else [])]
    out += [*(refinement_md(v.refinement) if v.refinement else []), *held_out_md(v)]
    out += ["## Checks", "", f"The {v.model} model's.", "", "```", *[c.line() for c in v.checks], "```", ""]
    out += _assumptions_md(v.assumptions)
    rows = []
    for c in v.conditions:
        def m(k, which="measured", c=c):
            return c.mean(k, which).mean
        rows.append([c.seat, f"{c.load:g}", c.excitation, len(c.runs), f"{m('seat'):.3f}",
                     f"{m('seat', 'simulated'):.3f}", f"{m('seat_spectral'):.3f}", f"{m('travel') * 1e3:.1f}",
                     f"{m('travel', 'simulated') * 1e3:.1f}",
                     f"{m('a_w_platform'):.3f}", f"{m('a_w_seat'):.3f}", f"{m('vdv_seat'):.2f}"])
    out += ["## Every condition", "",
            *md_table(["seat", "load [kg]", "excitation", "runs", "SEAT meas", "SEAT sim", "SEAT spectral (meas)",
                       "travel meas [mm]", "travel sim [mm]", "a_wP [m/s²]", "a_wS meas", "VDV meas [m/s^1.75]"], rows)]
    exposure = []
    classes = v.campaign.input_classes
    intended = {exc: intended_a_w(exc, classes) for exc in {c.excitation for c in v.conditions} if exc in classes}
    for c in v.conditions:
        if c.excitation not in classes:
            continue
        a_wp = intended[c.excitation]
        s = c.mean("seat", "measured").mean
        a_ws = s * a_wp
        exposure.append([c.seat, f"{c.load:g}", c.excitation, f"{a_wp:.3f}", f"{s:.3f}", f"{a_ws:.3f}",
                         _hours(time_to_reach(ACTION_VALUE, a_ws)),
                         _hours(time_to_reach(LIMIT_VALUE, a_ws))])
    out += ["", "## Exposure (Directive 2002/44/EC)", "",
            "The seat value corrected to the class's intended input (ISO 10326-1: a*_wS = SEAT · a*_wP, "
            "a*_wP the Wk-weighted r.m.s. of the class's target PSD). For 8 h a day A(8) = a*_wS (k = 1, "
            "T = 8 h), so it has no column of its own; the exposure times are those after which A(8) reaches "
            f"the action value ({ACTION_VALUE} m/s²) and the limit value ({LIMIT_VALUE} m/s²).", "",
            *md_table(["seat", "load [kg]", "class", "a*_wP [m/s²]", "SEAT (meas)", "a*_wS = A(8) for 8 h [m/s²]",
                       "to action", "to limit"], exposure)]
    if v.resonances:
        out += ["", "## Damping test (sine sweep)", "",
                *md_table(["recording", "seat", "load [kg]", "f measured [Hz]", "|H1| measured", "f simulated [Hz]",
                           "|H1| simulated"],
                          [[r.path.name, r.seat, f"{r.load:g}", f"{r.f_measured:.3f}", f"{r.H_measured:.3f}",
                            f"{r.f_simulated:.3f}", f"{r.H_simulated:.3f}"] for r in v.resonances])]
    out += ["", "## Figures", ""]
    for name, caption, _draw in figures(v.campaign, v.conditions, v.limits.coherence_min):
        out += [f"![{caption}](figures/{name})", ""]
    return "\n".join(out)


def refined_toml(r: Refinement, parameters: Path) -> str:
    """The refined parameter set as a parameter file every command reads (``seat.load``): the
    component file's [identified] and [not_identified] tables carried over, each refined value
    moved to [identified] with its standard error and stage "refinement" (so that validating
    the file again starts from the refined values with their σ, not from the assumptions)."""
    table = tomllib.loads(parameters.read_text(encoding="utf-8"))
    identified = dict(table.get("identified", {}))
    for n in r.chosen:
        identified[n] = {"value": getattr(r.refined, n), "stderr": r.stderr[n], "stage": "refinement"}
    not_identified = {k: v for k, v in table.get("not_identified", {}).items() if k not in r.chosen}
    head = [f"# Refined by `make validate` (identification/refinement.py) from {toml_comment(parameters)} on the "
            f"shaker runs", f"# {toml_comment(', '.join(p.name for p in r.training))}; SI units throughout."]
    head += [f"# {n}: {r.priors[n].value:.6g} ({toml_comment(r.priors[n].source)}) -> {getattr(r.refined, n):.6g} ± "
             f"{r.stderr[n]:.3g} {UNITS[n]}" for n in r.chosen]
    lines = ["", "[identified]  # value, standard error (1 sigma), stage"]
    lines += [f"{n} = {{ value = {e['value']!r}, stderr = {e['stderr']!r}, stage = {toml_string(str(e['stage']))} }}"
              for n, e in identified.items() if isinstance(e, dict) and {"value", "stderr"} <= set(e)]
    lines += ["", "[not_identified]  # value and where it comes from"]
    lines += [f"{n} = {{ value = {e['value']!r}, source = {toml_string(str(e.get('source', '')))} }}"
              for n, e in not_identified.items() if isinstance(e, dict) and "value" in e]
    return "\n".join(head) + "\n" + dumps(r.refined) + "\n".join(lines) + "\n"


def inputs(v: Validation, parameters: Path, extra: tuple[Path, ...] = ()) -> list[Path]:
    """The files a validation read: its recordings, the parameter file (and its covariance), and
    ``extra`` (a campaign or limits file)."""
    paths = {r.path for r in v.runs} | {r.path for r in v.resonances} | {parameters, *extra}
    covariance = parameters.with_name("covariance.csv")
    return sorted(paths | ({covariance} if covariance.exists() else set()))


def identification_figures(parameters: Path, out: Path) -> list[S.Figure]:
    """The identification's fit figures beside ``parameters`` (``figures/*.png``), relative to ``out``."""
    folder = parameters.parent / "figures"
    caption = "Identification, stage {}: measured against the fitted model, residual (measured − model) beneath"
    return [S.Figure(os.path.normpath(os.path.relpath(path, out)), caption.format(path.stem))
            for path in sorted(folder.glob("*.png"))] if folder.is_dir() else []


def write(v: Validation, recordings_dir: Path, parameters: Path, out: Path, figures: bool = True,
          extra_inputs: tuple[Path, ...] = ()) -> Path:
    """Write the validation's files to ``out`` (via ``<out>.partial``; an earlier one kept as
    ``.previous``), then the campaign's report.html and summary.json beside it (:mod:`pipeline.report`)."""
    from pipeline.report import SUMMARY, publish
    from pipeline.validation_summary import summarise

    made = provenance.collect(inputs(v, parameters, extra_inputs))
    summary = summarise(v, parameters, made, " ".join(verdict_md(v)).replace("**", ""))
    summary = replace(summary, figures=summary.figures + identification_figures(parameters, out)) if figures \
        else replace(summary, figures=[])
    with staged(out) as tmp:
        texts = {"table1.csv": to_csv(v.table), "table1.md": to_markdown(v.table),
                 "conditions.csv": conditions_csv(v), "checks.txt": "\n".join(c.line() for c in v.checks) + "\n",
                 "report.md": report_md(v, recordings_dir, parameters)}
        for name in OUTPUTS:
            (tmp / name).write_text(texts[name], encoding="utf-8")
        (tmp / SUMMARY).write_text(S.to_json(summary), encoding="utf-8")
        if v.refinement is not None:
            (tmp / REFINED).write_text(refined_toml(v.refinement, parameters), encoding="utf-8")
        if figures:
            from pipeline.validation_figures import draw_all

            with phase("figures"):
                draw_all(v, tmp / "figures")
    optimisation = out.parent / "optimisation"
    with phase("report"):
        publish(out, optimisation if optimisation.is_dir() else None)
    return out
