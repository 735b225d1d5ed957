"""``make optimise``: the multi-criteria optimisation of the modified seat (paper §§4.4-5.2).

Steps: a grid of designs (V_add, C, δ_d) simulated on one WNP realisation (serial or on dask);
polynomial response surfaces of both criteria; eq. 21 maximised for w from 0 to 1 (the
poly-optimal points, 9 starts each) and at the weight of maximum compromise (27 starts); the Pareto
front of the simulated designs, against which the poly-optimal points (simulated too) are
measured; Table 2 for the optimum; Fig. 9's characteristics.

Output folder (default ``out/optimisation``, written under ``.partial`` and renamed; an earlier
one kept as ``.previous``): ``designs.csv`` (every evaluated design), ``poly_optimal.csv``,
``optimum.toml`` (a parameter file the other stages accept), ``table2.csv``, ``report.md`` and
``figures/``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numba
import numpy as np
import pandas as pd

import seat
from identification.common import Timer
from optimisation import characteristics, pareto, surface
from optimisation import lq_limit as lq
from optimisation import objective as obj
from optimisation import table2 as t2
from optimisation.criteria import evaluate_batch
from optimisation.design import NAMES, PAPER_OPTIMUM, PAPER_WEIGHT, apply, describe, grid, to_unit
from optimisation.sweep import frame, local, on_cluster
from pipeline import provenance
from pipeline.rounding import significant
from recordings import excitation
from recordings.excitation import InputClass
from recordings.folders import staged
from seat.parallel import workers
from seat.progress import phase
from validation.table1 import rows_csv

WEIGHTS = np.linspace(0.0, 1.0, 21)
OPTIMUM_DIGITS = 4  # significant digits of the optimum's design variables


@dataclass
class Settings:
    grid: int = 20  # values per variable (8000 designs: the batched kernel sweeps them in about 37 s here)
    duration: float = 120.0  # s of WNP per design
    fs: float = 1000.0
    load: float = 100.0  # kg
    seed: int = 1  # the WNP realisation
    constraints: obj.Constraints = field(default_factory=obj.Constraints)
    wnp: InputClass = field(default_factory=lambda: excitation.wnp("paper-fit"))  # docs/paper.md §3
    wnp_name: str = "paper-fit"


@dataclass
class Optimisation:
    settings: Settings
    base: seat.SeatParameters
    designs: pd.DataFrame
    surfaces: dict[str, surface.Surface]
    scaling: obj.Scaling
    poly_optimal: list[obj.Optimum]
    poly_simulated: np.ndarray  # (len(WEIGHTS), len(COLUMNS)) the poly-optimal designs on the simulator
    compromise: obj.Optimum
    compromise_simulated: np.ndarray
    paper_simulated: np.ndarray  # the paper's optimum on the simulator
    front: np.ndarray  # mask of designs on the Pareto front (feasible ones)
    feasible: np.ndarray
    table2: list[dict]
    optimum: seat.SeatParameters
    seconds: dict[str, float]
    executor: str
    limits: list[lq.Limit] = field(default_factory=list)  # the LQ limit on WNP and EM3 (issue 18)


def _evaluate(x, base, acc, s: Settings, client, threads: int) -> np.ndarray:
    if client is None:
        return local(x, base, acc, s.fs, s.load, threads)
    return on_cluster(x, base, acc, s.fs, s.load, client)


def run(base: seat.SeatParameters, s: Settings, client=None, threads: int | None = None) -> Optimisation:
    """The whole procedure for the modified seat ``base`` (its V_add, C and δ_d are the variables):
    the sweep on the dask ``client``'s workers, or without one in this process on ``threads``
    threads (default: every core)."""
    seconds = {}
    threads = min(threads or workers(), numba.config.NUMBA_NUM_THREADS)  # what the batched kernel can use
    acc = excitation.synthesise(s.wnp, s.duration, s.fs, s.seed)
    x = grid(s.grid)
    with Timer() as t:
        values = _evaluate(x, base, acc, s, client, threads)
    seconds["sweep"] = t.seconds
    designs = frame(x, values)
    with Timer() as t:
        surfaces = {c: surface.fit(x, designs[c].to_numpy()) for c in ("rms_acc", "travel", "a_w")}
        scaling = obj.Scaling.over_domain(surfaces["rms_acc"], surfaces["travel"])
        searched = binding(s.constraints, scaling)
        args = (surfaces["rms_acc"], surfaces["travel"], scaling, surfaces["a_w"], searched)
        poly = obj.sweep_weights(*args[:3], WEIGHTS, *args[3:])
        compromise = obj.maximum_compromise(*args)
    seconds["surfaces and objective"] = t.seconds
    with Timer() as t:
        checked = np.vstack([[o.x for o in poly], compromise.x, PAPER_OPTIMUM])
        sim = evaluate_batch(checked, base, acc, s.fs, s.load, threads)
    seconds["poly-optimal points simulated"] = t.seconds
    feasible = np.ones(len(designs), bool)
    if s.constraints.travel_limit is not None:
        feasible &= designs["travel"].to_numpy() <= s.constraints.travel_limit
    if s.constraints.a_w_limit() is not None:
        feasible &= designs["a_w"].to_numpy() <= s.constraints.a_w_limit()
    front = np.zeros(len(designs), bool)
    if feasible.any():
        front[np.flatnonzero(feasible)[pareto.non_dominated(designs.loc[feasible, ["rms_acc", "travel"]].to_numpy())]] \
            = True
    # the optimum to OPTIMUM_DIGITS significant digits: the response surface does not place it better,
    # and an active bound's 1.5 L is not 0.0014999999999999998 m³
    x_opt = np.array([significant(v, OPTIMUM_DIGITS) for v in compromise.x])
    optimum = apply(base, x_opt).replace(name=f"optimum w={compromise.w:.3f}")
    with Timer() as t:
        table = t2.rows(t2.conventional_of(base), optimum, s.wnp)
    seconds["Table 2"] = t.seconds
    with Timer() as t, phase("the LQ limit"):
        limits = [lq.limit(t2.conventional_of(base), optimum, c, s.duration, s.fs, s.seed, s.load)
                  for c in (s.wnp, excitation.CLASSES["EM3"]) if not c.slope]
    seconds["LQ limit"] = t.seconds
    return Optimisation(s, base, designs, surfaces, scaling, poly, sim[:len(poly)], compromise, sim[len(poly)],
                        sim[-1], front, feasible, table, optimum, seconds,
                        (f"this process ({threads} thread{'s' if threads > 1 else ''})" if client is None
                         else f"dask ({_workers(client)} workers)"), limits)


INACTIVE_MARGIN = 0.01  # a travel limit this far above the surface's largest travel cannot bind


def binding(c: obj.Constraints, scaling: obj.Scaling) -> obj.Constraints:
    """The constraints the search needs: a travel limit above the travel surface's largest value
    over the domain (by :data:`INACTIVE_MARGIN`) cannot bind and is left out of the search."""
    if c.travel_limit is not None and scaling.f2_max <= c.travel_limit * (1 - INACTIVE_MARGIN):
        return replace(c, travel_limit=None)
    return c


def _workers(client) -> int:
    return len(client.scheduler_info(n_workers=-1)["workers"])


# --- what it writes ----------------------------------------------------------------------------


def poly_optimal_rows(o: Optimisation) -> list[dict]:
    out = []
    for p, sim in zip(o.poly_optimal, o.poly_simulated, strict=True):
        out.append({"w": p.w, "V_add_L": p.x[0] * 1e3, "C_L_per_s_bar": p.x[1] * 1e8, "delta_d": p.x[2],
                    "objective": p.value, "rms_acc_surface": p.f1, "travel_mm_surface": p.f2 * 1e3,
                    "rms_acc_simulated": sim[0], "travel_mm_simulated": sim[1] * 1e3, "distinct_optima": p.distinct})
    return out


def report_md(o: Optimisation) -> str:
    s, c = o.settings, o.compromise
    sim = o.compromise_simulated
    front = o.designs.loc[o.front, ["rms_acc", "travel"]].to_numpy()
    excess = pareto.excess(o.poly_simulated[:, :2], front) if len(front) else np.full(len(o.poly_optimal), np.nan)
    du = to_unit(c.x) - to_unit(PAPER_OPTIMUM)
    lines = ["# Optimisation of the modified seat (paper §5)", "",
             f"{len(o.designs)} designs ({s.grid} values of each of V_add ∈ [0.3, 1.5] L, C ∈ [0.46, 1.47] L/(s·bar), "
             f"δ_d ∈ [2.5, 3.86]), each simulated on the same WNP realisation ({s.wnp_name}, seed {s.seed}, "
             f"{s.duration:g} s at "
             f"{s.fs:g} Hz, {s.load:g} kg), {o.executor}; "
             + ", ".join(f"{k} {v:.1f} s" for k, v in o.seconds.items()) + ".", "",
             "Criteria: the seat's r.m.s. acceleration (eq. 22) and its peak-to-peak relative displacement (eq. 23). "
             "Eq. 21 as printed, F = w·u1 + (1 − w)·u2 → max, so a high w favours the acceleration; the paper's "
             "text says low weights limit the acceleration, the opposite (DESIGN §Physics 10).", "",
             "## Response surfaces", "", "| criterion | degree | R² | r.m.s. error / range | max error / range | "
             "5-fold CV r.m.s. / range |", "|---|---|---|---|---|---|"]
    for name, surf in o.surfaces.items():
        q = surf.quality
        lines.append(f"| {name} | {surf.degree} | {q['r2']:.6f} | {q['rms_rel']:.2e} | {q['max_rel']:.2e} | "
                     f"{q['cv_rms_rel']:.2e} |")
    lines += ["", "The degree is the one of 2, 3, 4 with the smallest cross-validated error (per-degree errors: "
              + "; ".join(f"{n}: " + ", ".join(f"{k[-1]} {v:.1e}" for k, v in surf.quality.items()
                                                  if k.startswith("cv_rms_rel_degree"))
                          for n, surf in o.surfaces.items()) + ").", "",
              f"Scaling (eqs. 24-25) over the domain: r.m.s. acceleration {o.scaling.f1_min:.4f}–"
              f"{o.scaling.f1_max:.4f} m/s², travel {o.scaling.f2_min * 1e3:.2f}–{o.scaling.f2_max * 1e3:.2f} mm.", ""]
    if s.constraints.active:
        cons = s.constraints
        parts = []
        if cons.travel_limit is not None:
            parts.append(f"travel ≤ {cons.travel_limit * 1e3:g} mm" + (
                f" (the travel surface's largest value over the domain, {o.scaling.f2_max * 1e3:.1f} mm, stays below "
                "it: it cannot bind and is left out of the search)"
                if binding(cons, o.scaling).travel_limit is None else ""))
        if cons.exposure_hours is not None:
            parts.append(f"A(8) ≤ {cons.a8_limit} m/s² after {cons.exposure_hours:g} h "
                         f"(a_w ≤ {cons.a_w_limit():.4g} m/s²)")
        lines += [f"Constraints on: {'; '.join(parts)}; {int(o.feasible.sum())} of {len(o.designs)} grid designs "
                  "feasible.", ""]
    lines += ["## The weight of maximum compromise and its optimum", "",
              f"w = {c.w:.4f} (the paper: {PAPER_WEIGHT}); {describe(c.x)}; objective {c.value:.4f}.",
              f"Surface: r.m.s. acceleration {c.f1:.4f} m/s², travel {c.f2 * 1e3:.2f} mm; simulated: "
              f"{sim[0]:.4f} m/s², {sim[1] * 1e3:.2f} mm (SEAT {sim[3]:.4f}).",
              f"Active bounds: {', '.join(c.active_bounds) or 'none'}. Distinct optima among the 27 starts that "
              f"reached the best value: {c.distinct}" + (" (unique)." if c.distinct == 1 else "."), "",
              f"The paper's optimum ({describe(PAPER_OPTIMUM)}) simulated here: {o.paper_simulated[0]:.4f} m/s², "
              f"{o.paper_simulated[1] * 1e3:.2f} mm. Distance from ours in unit coordinates (each range mapped to "
              f"[-1, 1]): V_add {du[0]:+.3f}, C {du[1]:+.3f}, δ_d {du[2]:+.3f} (norm {np.linalg.norm(du):.3f}).", "",
              "## Poly-optimal points (Fig. 11)", "",
              "| w | V_add [L] | C [L/(s bar)] | δ_d | F | r.m.s. acc. surface / simulated [m/s²] | travel surface / "
              "simulated [mm] | distinct optima (9 starts) | beyond the simulated front |",
              "|---|---|---|---|---|---|---|---|---|"]
    for p, simp, e in zip(o.poly_optimal, o.poly_simulated, excess, strict=True):
        lines.append(f"| {p.w:.2f} | {p.x[0] * 1e3:.3f} | {p.x[1] * 1e8:.3f} | {p.x[2]:.3f} | {p.value:.4f} | "
                     f"{p.f1:.4f} / {simp[0]:.4f} | {p.f2 * 1e3:.2f} / {simp[1] * 1e3:.2f} | {p.distinct} | "
                     f"{e:+.2%} |")
    lines += ["", "The last column: how much worse than the front of the simulated grid designs each simulated "
              "poly-optimal point is, in the worse of its two criteria relative to the nearest front point (0 or "
              f"less: on or beyond the front). {front_resolution(o)}",
              "", "## Table 2 (100 kg, 3 realisations of 180 s each)", "",
              "| excitation | SEAT conv | SEAT mod | travel conv [mm] | travel mod [mm] | SEAT gain [%] | "
              "travel gain [%] | paper SEAT conv / mod | paper travel conv / mod [mm] | paper's printed gains [%] | "
              "gains its values imply [%] |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in o.table2:
        lines.append(f"| {r['excitation']} | {r['seat_conv']:.3f} | {r['seat_mod']:.3f} | {r['disp_conv_mm']:.1f} | "
                     f"{r['disp_mod_mm']:.1f} | {r['seat_gain_pct']:.1f} | {r['disp_gain_pct']:.1f} | "
                     f"{r['paper_seat_conv']:.3f} / {r['paper_seat_mod']:.3f} | {r['paper_disp_conv_mm']:g} / "
                     f"{r['paper_disp_mod_mm']:g} | {r['paper_seat_gain_pct']:g}, {r['paper_disp_gain_pct']:g} | "
                     f"{r['paper_implied_seat_gain_pct']:.1f}, {r['paper_implied_disp_gain_pct']:.1f} |")
    lines += ["", "The paper prints 9 % for EM3's SEAT gain; its own values 0.766 → 0.622 give 18.8 %.", ""]
    lines += limit_md(o.limits)
    lines += ["## Figures", ""] + [f"![{n}](figures/{n}.png)" for n in FIGURES] + [""]
    return "\n".join(lines)


FIGURES = ("fig9_characteristics", "fig10_criteria", "fig11_poly_optimal", "fig12_contours", "fig13_spectra",
           "fig14_time_series", "lq_limit")


SCHEMA = "seat-rig/optimisation/1"  # the optimisation's summary.json (docs/summary.md)
CAPTIONS = {
    "fig9_characteristics": "Fig. 9: the modified seat's characteristics: (a) air-spring force over the stroke "
                            "for V_add, (b) damper force against velocity for δ_d, (c) the throttle's mass flow "
                            "for C at the paper's upstream pressure",
    "fig10_criteria": "Fig. 10: both criteria over every pair of design variables, the third at the optimum",
    "fig11_poly_optimal": "Fig. 11: the poly-optimal points (labelled with their weight w) and the Pareto front "
                          "of the simulated designs",
    "fig12_contours": "Fig. 12: the objective's contours at the weight of maximum compromise, with the optimum",
    "fig13_spectra": "Fig. 13: conventional against optimised seat: acceleration PSDs and transmissibility (log-log)",
    "fig14_time_series": "Fig. 14: conventional against optimised seat: platform and seat acceleration in time",
    "lq_limit": "The LQ limit of eq. 1 with Wk beside the passive seats: Wk-weighted r.m.s. acceleration against "
                "r.m.s. travel (above) and SEAT against the peak-to-peak travel of eq. 23 (below); the sweep's "
                "passive designs and their front, the conventional seat and the optimum (optimisation/lq_limit.py)",
}


def front_gaps(o: Optimisation) -> np.ndarray:
    """The largest step between neighbouring designs of the simulated front, in r.m.s. acceleration
    and travel, as fractions of their ranges over the domain (eqs. 24-25's extremes)."""
    s = o.scaling
    points = o.designs.loc[o.front, ["rms_acc", "travel"]].to_numpy()
    return pareto.largest_gaps(points, np.array([s.f1_max - s.f1_min, s.f2_max - s.f2_min]))


def front_resolution(o: Optimisation) -> str:
    """The report's sentence on the simulated front's resolution."""
    gaps = front_gaps(o)
    return (f"The front holds {int(o.front.sum())} of the {len(o.designs)} designs; neighbouring front designs "
            f"are at most {gaps[0]:.1%} of the r.m.s. acceleration's range and {gaps[1]:.1%} of the travel's "
            "apart (the front's resolution: a finer grid narrows it).")


def limit_rows(limits: list[lq.Limit]) -> list[dict]:
    """For each input: the conventional seat's and the optimum's SEAT, the optimum's travel, the SEAT
    the LQ limit reaches at that travel and the share of that possible gain the optimum takes."""
    return [{"excitation": L.excitation, "seat_conventional": L.conventional.seat, "seat_optimum": L.optimum.seat,
             "travel_optimum_mm": L.optimum.travel * 1e3, "seat_lq": _number(L.lq_seat), "share": _number(L.share)}
            for L in limits]


def _shown(v: float, spec: str) -> str:
    """``v`` formatted, or a dash where there is no number (NaN: the optimum's travel outside the front)."""
    return format(v, spec) if np.isfinite(v) else "–"


def _number(v: float) -> float | None:
    """JSON's number, or null for what is not one (NaN: outside the front)."""
    return float(v) if np.isfinite(v) else None


def front_rows(limits: list[lq.Limit]) -> list[dict]:
    """lq_limit.csv: every point of each input's LQ front, from its covariance and on the record
    (r.m.s. travel [mm], a_w and the unweighted acceleration [m/s²], the covariance's also up to the
    record's fs/2 only; the peak-to-peak travel [mm] and SEAT)."""
    return [{"excitation": L.excitation, "c2_over_c1": q.ratio, "rms_travel_mm_covariance": q.rms_travel * 1e3,
             "rms_travel_mm_record": q.rms_travel_record * 1e3, "a_w_covariance": q.a_w, "a_w_record": q.a_w_record,
             "acceleration_covariance": q.acceleration, "acceleration_covariance_to_fs_2": q.acceleration_in_band,
             "acceleration_record": q.acceleration_record, "travel_mm": q.travel * 1e3, "seat": q.seat}
            for L in limits for q in L.front]


def limit_md(limits: list[lq.Limit]) -> list[str]:
    """The report's section on the LQ limit."""
    if not limits:
        return []
    lines = ["## How far from possible: the LQ limit of eq. 1", "",
             "What the force that minimises eq. 1 would give at the same travel: the seat linear about its ride "
             "height with the whole suspension force free, the input as the output of its class's shaping "
             "filter, and the full-state feedback that minimises eq. 1 with Wk on the acceleration "
             f"(J = c1 E[ẍ_w²] + c2 E[z²] + {lq.UNWEIGHTED_SHARE:g} c1 E[ẍ²]), for c2/c1 from "
             f"{lq.RATIOS[0]:g} to {lq.RATIOS[-1]:g} s⁻⁴; each point simulated on the sweep's own record for "
             "its SEAT and eq. 23's travel (docs/optimisation.md, the LQ limit). The feedback knows every state, "
             "the input's shaping filter's too. In r.m.s. terms (a_w against r.m.s. travel) no linear seat, "
             "passive or active, lies below it (tested); read as SEAT against eq. 23's peak-to-peak travel it is "
             "the same controllers on the record, a reference rather than a proven bound.", "",
             "| excitation | SEAT conventional | SEAT optimum | optimum's travel [mm] | SEAT of the limit there | "
             "share of the possible gain the optimum takes | k/M, c/M conventional | k/M, c/M optimum |",
             "|---|---|---|---|---|---|---|---|"]
    for L in limits:
        lines.append(f"| {L.excitation} | {L.conventional.seat:.3f} | {L.optimum.seat:.3f} | "
                     f"{L.optimum.travel * 1e3:.1f} | {_shown(L.lq_seat, '.3f')} | {_shown(L.share, '.1%')} | "
                     f"{L.conventional.linear[0]:.1f} s⁻², {L.conventional.linear[1]:.2f} s⁻¹ | "
                     f"{L.optimum.linear[0]:.1f} s⁻², {L.optimum.linear[1]:.2f} s⁻¹ |")
    lines += ["", "k/M and c/M: each seat's statistical linearisation at that input (the suspension force per "
              "unit moving mass regressed on z and ż). The fronts: lq_limit.csv.", ""]
    return lines


def summary(o: Optimisation, made: provenance.Provenance) -> dict:
    """The optimisation's part of the campaign's summary.json (schema :data:`SCHEMA`)."""
    from optimisation.design import DISPLAY

    x = [getattr(o.optimum, n) for n in NAMES]
    gaps = front_gaps(o)
    return {"schema": SCHEMA, "provenance": made.to_dict(), "weight": o.compromise.w, "paper_weight": PAPER_WEIGHT,
            "optimum": [{"name": n, "value": f"{v * DISPLAY[n][1]:.4g}", "paper": f"{pv * DISPLAY[n][1]:.4g}",
                         "unit": DISPLAY[n][0], "si": v} for n, v, pv in zip(NAMES, x, PAPER_OPTIMUM, strict=True)],
            "table2": [{k: (None if v == "" else v) for k, v in r.items()} for r in o.table2],
            "lq_limit": limit_rows(o.limits),
            "surfaces": {n: {"degree": f.degree, "r2": f.quality["r2"], "cv_rms_over_range": f.quality["cv_rms_rel"]}
                         for n, f in o.surfaces.items()},
            "front": {"designs": int(o.front.sum()), "of": len(o.designs), "largest_gap_rms_acc": _number(gaps[0]),
                      "largest_gap_travel": _number(gaps[1])},
            "figures": [{"file": f"figures/{n}.png", "caption": CAPTIONS[n]} for n in FIGURES]}


def optimum_toml(o: Optimisation, made: provenance.Provenance) -> str:
    """optimum.toml: the optimised seat as a parameter file (seat.load reads it) with its provenance."""
    from seat.parameters import toml_string

    return (f"# The maximum-compromise optimum of `make optimise` (pipeline/optimise.py), w = {o.compromise.w:.4f};\n"
            f"# design variables to {OPTIMUM_DIGITS} significant digits; SI units throughout.\n"
            + seat.parameters.dumps(o.optimum)
            + f"\n[provenance]\npackage = {toml_string(made.package)}\n"
            f"commit = {toml_string(made.commit or '')}\ndate = {toml_string(made.date)}\n"
            f"command = {toml_string(made.command)}\ninputs = ["
            + ", ".join(f"{{ file = {toml_string(i.file)}, sha256 = {toml_string(i.sha256)} }}" for i in made.inputs)
            + "]\n")


def write(o: Optimisation, out: Path, figures: bool = True, inputs: tuple[Path, ...] = ()) -> Path:
    """The optimisation's files in ``out`` (via ``.partial``; an earlier one kept as ``.previous``),
    then the campaign's report.html and summary.json again with its section, when a validation's
    summary is beside ``out`` (:mod:`pipeline.report`)."""
    import json

    from pipeline.report import SUMMARY, publish

    made = provenance.collect(list(inputs))
    with staged(out) as tmp:
        o.designs.assign(travel_mm=o.designs["travel"] * 1e3, feasible=o.feasible, pareto=o.front).to_csv(
            tmp / "designs.csv", index=False, float_format="%.6g")
        poly = poly_optimal_rows(o)
        (tmp / "poly_optimal.csv").write_text(rows_csv(poly, list(poly[0])), encoding="utf-8")
        (tmp / "table2.csv").write_text(rows_csv(o.table2, t2.COLUMNS), encoding="utf-8")
        fronts = front_rows(o.limits)
        if fronts:
            (tmp / "lq_limit.csv").write_text(rows_csv(fronts, list(fronts[0])), encoding="utf-8")
        (tmp / "optimum.toml").write_text(optimum_toml(o, made), encoding="utf-8")
        seat.load(tmp / "optimum.toml")
        (tmp / "report.md").write_text(report_md(o), encoding="utf-8")
        (tmp / SUMMARY).write_text(json.dumps(summary(o, made), indent=1, ensure_ascii=False) + "\n",
                                   encoding="utf-8")
        if figures:
            from pipeline.optimisation_figures import draw_all

            draw_all(o, tmp / "figures")
    validation = out.parent / "validation"
    if (validation / SUMMARY).is_file():
        publish(validation, out)
    return out


__all__ = ["NAMES", "Optimisation", "Settings", "characteristics", "run", "write"]
