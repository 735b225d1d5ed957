"""``make paper``: the paper's own numbers from stated assumptions (docs/paper.md, issue 16).

Steps: the sensitivity of Table 1's six simulated figures to each unstated choice and their spread
over conforming input realisations; the WNP shape, its level and the conventional seat's δ_d
fitted to Table 1 under two explanations of WNP (:mod:`validation.paper_fit`); Table 2's modified
seat predicted under each, the held-out figures deciding between them; the section-5 optimum
through the optimisation's own procedure on the chosen WNP (the Appendix A seat, the 120 mm travel
constraint), its uncertainty from the fit's; Fig. 10's trends; the targets of issue 16 item 5.

Output folder (default ``out/paper``, written under ``.partial`` and renamed): ``report.md``,
``sensitivity.csv``, ``spread.csv``, ``reconstruction.csv``, ``predictions.csv``, ``targets.csv``
and ``paper.json``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

import seat
from identification.common import Timer
from optimisation.design import BOUNDS, NAMES, PAPER_OPTIMUM, PAPER_WEIGHT
from optimisation.objective import Constraints
from pipeline import provenance
from pipeline.rounding import md_table
from recordings.folders import staged
from validation import paper_fit, paper_prediction, paper_sensitivity
from validation.paper_checks import SEAT_TARGET, TRAVEL_TARGET
from validation.paper_table1 import FIGURES, PAPER, Choices, Figure, figures
from validation.table1 import rows_csv

GAIN_TARGET = 2.0  # points: Table 2's gains within 2 points of those the paper's values imply
OPTIMUM_TARGET = 0.10  # the optimum's C and δ_d within 10 % of the paper's
TRAVEL_LIMIT = 0.120  # m, section 5's "about 120 mm", the optimisation's constraint


@dataclass
class Settings:
    choices: Choices = field(default_factory=Choices)  # the realisations, run length and readings
    spread_runs: int = 30  # conforming realisations per excitation
    optimum: bool = True  # run the optimisation (with its uncertainty) on the chosen WNP
    grid: int = 10  # the optimisation's values per variable
    opt_duration: float = 120.0  # s of WNP per design
    threads: int | None = None  # the sweep's threads in this process (None: every core)


@dataclass(frozen=True)
class Target:
    name: str
    value: float
    paper: float
    departure: float  # relative, or points for a gain
    limit: float
    unit: str  # "%" for a relative departure, "points"
    cause: str = ""

    @property
    def met(self) -> bool:
        return bool(abs(self.departure) <= self.limit)


@dataclass
class OptimumPrediction:
    w: float
    x: np.ndarray  # V_add [m³], C [m³/(s Pa)], δ_d
    sigma: np.ndarray  # of w and x, from the fit's covariance
    active_bounds: tuple[str, ...]
    table2: list[dict]


@dataclass
class Study:
    settings: Settings
    flat: dict[str, Figure]  # the current choices: flat WNP calibrated to 71 mm, Appendix A's δ_d
    sensitivity: list[dict]
    spread: dict[str, paper_sensitivity.Spread]
    reconstructions: dict[str, paper_fit.Reconstruction]
    predictions: dict[str, paper_prediction.Prediction]
    held_out_chi2: dict[str, float]
    chosen: str
    optimum: OptimumPrediction | None
    trends: list[dict]
    targets: list[Target]
    seconds: dict[str, float]


def held_out_chi2(pred: paper_prediction.Prediction, sd: dict[str, Figure]) -> float:
    """Σ ((predicted − printed)/σ)² over Table 2's modified-seat figures, σ combining the
    prediction's and one realisation's spread."""
    total = 0.0
    for k, printed in paper_prediction.HELD_OUT.items():
        s = np.hypot(pred.sigma[k], sd[k].sd)
        total += ((pred.value[k] - printed) / s) ** 2
    return float(total)


def optimise_on(wnp, s: Settings, client=None):
    """The optimisation's whole procedure on the Appendix A seat with WNP ``wnp``."""
    from pipeline.optimise import Settings as OptSettings
    from pipeline.optimise import run

    opt = OptSettings(grid=s.grid, duration=s.opt_duration, constraints=Constraints(travel_limit=TRAVEL_LIMIT),
                      wnp=wnp, wnp_name="reconstructed")
    return run(seat.named("appendix-a"), opt, client, threads=s.threads)


def optimum_prediction(rec: paper_fit.Reconstruction, s: Settings, client=None):
    """The optimum on ``rec``'s WNP, with σ from the WNP parameters' covariance (central
    differences of ±1 σ; δ_d is the conventional seat's and does not enter), and the
    optimisation at the centre."""
    def at(values: dict[str, float]):
        return optimise_on(paper_fit.choices_for(rec.model, values, s.choices).wnp, s, client)

    centre = at(rec.values)
    vec = lambda o: np.array([o.compromise.w, *o.compromise.x])  # noqa: E731
    wnp_names = [n for n in rec.names if n.startswith("wnp_")]
    idx = [rec.names.index(n) for n in wnp_names]
    jac = np.zeros((4, len(idx)))
    for j, name in enumerate(wnp_names):
        h = rec.stderr[name]
        up = at({**rec.values, name: rec.values[name] + h})
        down = at({**rec.values, name: rec.values[name] - h})
        jac[:, j] = (vec(up) - vec(down)) / (2 * h)
    cov = rec.covariance[np.ix_(idx, idx)]
    sigma = np.sqrt(np.maximum(0.0, np.einsum("ij,jk,ik->i", jac, cov, jac)))
    return OptimumPrediction(centre.compromise.w, np.asarray(centre.compromise.x), sigma,
                             tuple(centre.compromise.active_bounds), centre.table2), centre


def fig10_trends(o) -> list[dict]:
    """Each variable's mean effect on both criteria over its range (least squares of each
    criterion on the three variables scaled to [0, 1], over the simulated designs), and whether
    it trades one against the other, as §4.5 says of Fig. 10: "decreasing of acceleration of
    suspended mass goes together with significant increases in the maximum relative displacement"."""
    d = o.designs
    u = (d[list(NAMES)].to_numpy() - BOUNDS[:, 0]) / (BOUNDS[:, 1] - BOUNDS[:, 0])
    a = np.column_stack([np.ones(len(u)), u])
    acc = np.linalg.lstsq(a, d["rms_acc"].to_numpy(), rcond=None)[0][1:]
    travel = np.linalg.lstsq(a, d["travel"].to_numpy() * 1e3, rcond=None)[0][1:]
    return [{"variable": n, "rms_acc change [m/s²]": float(da), "travel change [mm]": float(dt),
             "trade-off": bool(np.sign(da) != np.sign(dt))} for n, da, dt in zip(NAMES, acc, travel, strict=True)]


def _cause(figure: str, sensitivity: list[dict], gap: float, met: set[str]) -> str:
    """The choices of the sensitivity table that move ``figure`` at least half way back towards
    the paper's value, each with the largest change it makes to a figure that meets its target
    (``met``); or that none does."""
    movers = []
    for r in sensitivity[1:]:
        ch = r[f"{figure} change"]
        if gap and np.sign(ch) == np.sign(-gap) and abs(ch) >= 0.5 * abs(gap):
            others = [k for k in met if k != figure]
            side = max(others, key=lambda k: abs(r[f"{k} change"])) if others else None
            movers.append(f"{r['choice']} = {r['value']} ({ch:+.1%}" +
                          (f"; {side} {r[f'{side} change']:+.1%})" if side else ")"))
    if not movers:
        return f"no choice of the sensitivity table moves it half of its {gap:+.1%} back"
    return ("half way back only with " + "; ".join(movers[:3])
            + " (each moving the figure named, which meets its target)")


def targets(rec: paper_fit.Reconstruction, pred: paper_prediction.Prediction,
            opt: OptimumPrediction | None, sensitivity: list[dict]) -> list[Target]:
    out = []
    limits = {k: SEAT_TARGET if k.endswith("SEAT") else TRAVEL_TARGET for k in FIGURES}
    met = {k for k in FIGURES if abs(rec.simulated[k] / PAPER[k] - 1) <= limits[k]}
    for k in FIGURES:
        dep = rec.simulated[k] / PAPER[k] - 1
        out.append(Target(f"Table 1 {k}", rec.simulated[k], PAPER[k], dep, limits[k], "%",
                          "" if k in met else _cause(k, sensitivity, dep, met)))
    implied = paper_prediction.implied_gains()
    for k, v in implied.items():
        dep = pred.value[k] - v
        out.append(Target(f"Table 2 {k}", pred.value[k], v, dep, GAIN_TARGET, "points",
                          "" if abs(dep) <= GAIN_TARGET else
                          f"the modified seat's figure is {pred.value[k.removesuffix(' gain')]:.4g} against the "
                          f"paper's {paper_prediction.HELD_OUT[k.removesuffix(' gain')]:.4g}"))
    if opt is not None:
        for i, name in ((2, "C"), (3, "delta_d")):
            value, paper = opt.x[i - 1], PAPER_OPTIMUM[i - 1]
            dep = value / paper - 1
            out.append(Target(f"optimum {name}", value, paper, dep, OPTIMUM_TARGET, "%",
                              "" if abs(dep) <= OPTIMUM_TARGET else
                              (f"on its bound ({BOUNDS[i - 1, 1]:.3g}): the objective still improves there"
                               if any(b.startswith(f"{name} ") for b in opt.active_bounds)
                               else "an interior optimum elsewhere")))
    return out


def run(s: Settings | None = None, client=None) -> Study:
    s = s or Settings()
    seconds = {}
    p = seat.conventional()
    with Timer() as t:
        flat = figures(p, s.choices)
        sens = paper_sensitivity.table(p, s.choices)
        spread = paper_sensitivity.realisation_spread(p, s.choices, s.spread_runs)
    seconds["sensitivity and spread"] = t.seconds
    with Timer() as t:
        sigma = paper_fit.sigmas(p, s.choices)
        recs = {m: paper_fit.fit(m, p, s.choices, sigma) for m in paper_fit.MODELS}
    seconds["reconstructions"] = t.seconds
    with Timer() as t:
        preds, chi2 = {}, {}
        for m, r in recs.items():
            preds[m] = paper_prediction.propagated(lambda v, m=m: paper_prediction.table2(v, m, s.choices), r)
            sd = figures(seat.named("section5_optimum"), replace(r.choices(s.choices), delta_d=None))
            chi2[m] = held_out_chi2(preds[m], sd)
    seconds["predictions"] = t.seconds
    chosen = min(chi2, key=chi2.get)
    opt, trends = None, []
    if s.optimum:
        with Timer() as t:
            opt, centre = optimum_prediction(recs[chosen], s, client)
            trends = fig10_trends(centre)
        seconds["optimum"] = t.seconds
    return Study(s, flat, sens, spread, recs, preds, chi2, chosen, opt, trends,
                 targets(recs[chosen], preds[chosen], opt, sens), seconds)


# --- what it writes ----------------------------------------------------------------------------


def _trade(r: dict) -> str:
    if r["trade-off"]:
        return "yes"
    return "no: both fall" if r["travel change [mm]"] < 0 else "no: both rise"


def _table(header: list[str], rows: list[list[object]]) -> str:
    return "\n".join(md_table(header, rows))


def _show(figure: str, value: float) -> str:
    """A Table 1 figure as printed: SEAT to 3 decimals, travel in mm to 1."""
    return f"{value * 1e3:.1f} mm" if figure.endswith("travel") else f"{value:.3f}"


def report_md(st: Study) -> str:
    c = st.settings.choices
    lines = ["# The paper's own numbers from stated assumptions (issue 16)", "",
             f"Appendix A conventional seat, 100 kg, {len(c.seeds)} realisations of {c.duration:g} s at 1 kHz per "
             f"figure (means), travel read as {c.travel}, SEAT as {c.seat_reading}; "
             + ", ".join(f"{k} {v:.0f} s" for k, v in st.seconds.items()) + ". The choices and their ranges: "
             "docs/paper.md.", "",
             "## 1. The current choices (flat WNP calibrated to 71 mm, δ_d 3.1286)", "",
             _table(["figure", "simulated", "paper", "departure"],
                      [[k, _show(k, st.flat[k].mean), _show(k, PAPER[k]), f"{st.flat[k].mean / PAPER[k] - 1:+.1%}"]
                       for k in FIGURES]), "",
             "## 2. Sensitivity (each choice moved alone; change from the current choices)", "",
             _table(["choice", "value", *FIGURES],
                      [[r["choice"], r["value"], *(f"{r[f'{k} change']:+.1%}" for k in FIGURES)]
                       for r in st.sensitivity[1:]]), "",
             f"Spread over {st.settings.spread_runs} conforming realisations per excitation (single runs):", "",
             _table(["figure", "lowest", "highest", "σ", "paper", "the paper's inside"],
                      [[k, _show(k, sp.low), _show(k, sp.high), _show(k, sp.sd), _show(k, sp.paper),
                        "yes" if sp.paper_inside else "no"] for k, sp in st.spread.items()]), "",
             "## 3. Reconstructions (fitted to Table 1's six simulated figures only)", ""]
    for m, r in st.reconstructions.items():
        lines += [f"**{m}**" + (" (chosen)" if m == st.chosen else "") + ": "
                  + ", ".join(f"{k} = {v:.4g} ± {r.stderr.get(k, float('nan')):.2g}" for k, v in r.values.items())
                  + f"; χ² {r.chi2:.1f} on {len(FIGURES) - len(r.names)} degrees of freedom, {r.evaluations} "
                  "evaluations.", "",
                  _table(["figure", "fitted", "paper", "residual", "σ"],
                           [[k, _show(k, r.simulated[k]), _show(k, PAPER[k]), f"{r.residuals[k]:+.1%}",
                             _show(k, r.sigma[k])] for k in FIGURES]), ""]
    lines += ["## 4. Predictions of what was not fitted", "",
              "Table 2, the modified seat at the paper's section-5 optimum (V_add 1.5 L, C 1.32 L/(s·bar), "
              "δ_d 3.13), under each reconstruction, nothing re-tuned (± from the fit's covariance):", ""]
    rows = []
    for k, printed in paper_prediction.HELD_OUT.items():
        rows.append([k, _show(k, printed), *(f"{_show(k, st.predictions[m].value[k])} ± "
                                             f"{_show(k, st.predictions[m].sigma[k])}" for m in st.predictions)])
    for k, v in paper_prediction.implied_gains().items():
        rows.append([k + " [%]", f"{v:.1f}", *(f"{st.predictions[m].value[k]:.1f} ± {st.predictions[m].sigma[k]:.1f}"
                                               for m in st.predictions)])
    lines += [_table(["figure", "paper", *st.predictions], rows), "",
              "Held-out χ² (the six modified-seat figures, σ the prediction's and one realisation's): "
              + ", ".join(f"{m} {v:.1f}" for m, v in st.held_out_chi2.items())
              + f". The held-out figures choose **{st.chosen}**; EM3's and EM6's predictions are the same under "
              "both (only WNP differs), so WNP's two figures decide.", ""]
    if st.optimum is not None:
        o = st.optimum
        lines += [f"The optimisation's procedure on the {st.chosen} WNP (Appendix A seat, {st.settings.grid}³ "
                  f"designs, {st.settings.opt_duration:g} s, travel ≤ {TRAVEL_LIMIT * 1e3:g} mm):", "",
                  _table(["", "predicted", "σ", "paper"],
                           [["w", f"{o.w:.3f}", f"{o.sigma[0]:.3f}", f"{PAPER_WEIGHT}"],
                            ["V_add [L]", f"{o.x[0] * 1e3:.3f}", f"{o.sigma[1] * 1e3:.3f}", "1.5"],
                            ["C [L/(s·bar)]", f"{o.x[1] * 1e8:.3f}", f"{o.sigma[2] * 1e8:.3f}", "1.32"],
                            ["δ_d", f"{o.x[2]:.3f}", f"{o.sigma[3]:.3f}", "3.13"]]), "",
                  f"Active bounds: {', '.join(o.active_bounds) or 'none'}.", "",
                  "Fig. 10's trends (each criterion's mean change over each variable's range, least squares over "
                  "the designs); §4.5 says lower acceleration goes with more travel (a trade-off):", "",
                  _table(["variable", "r.m.s. acceleration", "travel", "a trade-off, as §4.5 says"],
                         [[r["variable"], f"{r['rms_acc change [m/s²]']:+.4f} m/s²",
                           f"{r['travel change [mm]']:+.2f} mm", _trade(r)] for r in st.trends]), ""]
    lines += ["## 5. Targets (issue 16 item 5)", "",
              _table(["target", "value", "paper", "departure", "limit", "met", "cause of the gap"],
                       [[t.name, f"{t.value:.4g}", f"{t.paper:.4g}",
                         f"{t.departure:+.1%}" if t.unit == "%" else f"{t.departure:+.1f} points",
                         f"±{t.limit:.0%}" if t.unit == "%" else f"±{t.limit:g} points",
                         "yes" if t.met else "no", t.cause] for t in st.targets]), "",
              f"{sum(t.met for t in st.targets)} of {len(st.targets)} targets met.", ""]
    return "\n".join(lines)


def study_json(st: Study, made: provenance.Provenance) -> dict:
    return {"schema": "seat-rig/paper/1",
            "flat": {k: f.mean for k, f in st.flat.items()},
            "reconstructions": {m: {"values": r.values, "stderr": r.stderr, "chi2": r.chi2, "fitted": r.simulated,
                                    "held_out_chi2": st.held_out_chi2[m]} for m, r in st.reconstructions.items()},
            "chosen": st.chosen,
            "predictions": {m: {"value": p.value, "sigma": p.sigma} for m, p in st.predictions.items()},
            "optimum": None if st.optimum is None else {
                "w": st.optimum.w, "x": dict(zip(NAMES, map(float, st.optimum.x), strict=True)),
                "sigma": dict(zip(("w", *NAMES), map(float, st.optimum.sigma), strict=True)),
                "active_bounds": list(st.optimum.active_bounds)},
            "targets": [{"name": t.name, "value": t.value, "paper": t.paper, "departure": t.departure,
                         "limit": t.limit, "unit": t.unit, "met": t.met, "cause": t.cause} for t in st.targets],
            "provenance": made.to_dict()}


def write(st: Study, out: Path) -> Path:
    made = provenance.collect([])
    with staged(out) as tmp:
        (tmp / "report.md").write_text(report_md(st), encoding="utf-8")
        sens_cols = ["choice", "value", *FIGURES, *(f"{k} change" for k in FIGURES)]
        (tmp / "sensitivity.csv").write_text(rows_csv(st.sensitivity, sens_cols), encoding="utf-8")
        spread = [{"figure": k, "run": i, "value": v} for k, sp in st.spread.items() for i, v in enumerate(sp.values)]
        (tmp / "spread.csv").write_text(rows_csv(spread, ["figure", "run", "value"]), encoding="utf-8")
        rec = [{"model": m, "name": k, "value": v, "stderr": r.stderr.get(k, float("nan"))}
               for m, r in st.reconstructions.items() for k, v in r.values.items()]
        (tmp / "reconstruction.csv").write_text(rows_csv(rec, ["model", "name", "value", "stderr"]), encoding="utf-8")
        pred = [{"model": m, "figure": k, "value": v, "sigma": p.sigma[k]}
                for m, p in st.predictions.items() for k, v in p.value.items()]
        (tmp / "predictions.csv").write_text(rows_csv(pred, ["model", "figure", "value", "sigma"]), encoding="utf-8")
        tg = [{"name": t.name, "value": t.value, "paper": t.paper, "departure": t.departure, "limit": t.limit,
               "unit": t.unit, "met": str(t.met), "cause": t.cause} for t in st.targets]
        (tmp / "targets.csv").write_text(rows_csv(tg, list(tg[0])), encoding="utf-8")
        (tmp / "paper.json").write_text(json.dumps(study_json(st, made), indent=1, ensure_ascii=False) + "\n",
                                        encoding="utf-8")
    return out
