"""The layouts the Rerun files open on (one per application id, so that each opens as designed).

Shaker and damping runs of one load (``seat-rig-shaker-<load>kg``), in tabs: the reference seat
measured against simulated, one tab per excitation; conventional against modified at each
excitation; the reference seat's runs against each other; the other seat's conditions. Each time view opens on the whole
run with its y range set by the series it shows (not by the buffer lines), and the spectra are the
condition's image. Characterisation runs (``seat-rig-characterisation``): a tab per recording, a
view per channel beside its force–displacement loop and its metadata. The side panels open
collapsed (the blueprint, selection and time panels: a click opens each).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from pipeline.rerun_log import ShakerRun

MARGIN = 0.05  # of the data's span, above and below


def y_range(*arrays: np.ndarray) -> tuple[float, float]:
    """The span of the data shown, with :data:`MARGIN` either side."""
    lo = min(float(np.nanmin(a)) for a in arrays)
    hi = max(float(np.nanmax(a)) for a in arrays)
    pad = MARGIN * (hi - lo) or 0.5 * abs(hi) or 1.0
    return lo - pad, hi + pad


def plot(name: str, contents: Sequence[str], t_end: float, y: tuple[float, float] | None = None) -> rrb.TimeSeriesView:
    """A time view of ``contents`` over the whole run (0 to ``t_end`` s), y over ``y``."""
    whole = rr.encodings.TimeRange(start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
                                   end=rrb.TimeRangeBoundary.absolute(seconds=t_end))
    return rrb.TimeSeriesView(name=name, origin="/", contents=list(contents), axis_x=rrb.TimeAxis(view_range=whole),
                              axis_y=rrb.ScalarAxis(range=y) if y is not None else None,
                              plot_legend=rrb.PlotLegend(corner="RightTop", visible=True))


def _accelerations(runs: Iterable[ShakerRun]) -> list[np.ndarray]:
    out = []
    for r in runs:
        out += [r.measured["a_platform"].to_numpy(), r.measured["a_seat"].to_numpy()]
        if r.simulated is not None:
            out.append(r.simulated["x_ddot"].to_numpy())
    return out


def _travel(runs: Iterable[ShakerRun]) -> list[np.ndarray]:
    out = []
    for r in runs:
        out.append(r.measured["z"].to_numpy())
        if r.simulated is not None:
            out.append(r.simulated["z"].to_numpy())
    return out


def spectra_entity(load: float, excitation: str) -> str:
    return f"/spectra/{load:g}kg/{excitation}"


def condition_tab(run: ShakerRun) -> rrb.Container:
    """One run measured against simulated: accelerations, travel with the buffer lines, the
    simulation's forces; the condition's spectra and the file's notes beside them."""
    e, t_end = run.entity, float(run.t[-1])
    views = [plot("acceleration [m/s²]: platform, seat measured and simulated",
                  [f"{e}/measured/acceleration", f"{e}/simulated/acceleration"], t_end,
                  y_range(*_accelerations([run]))),
             plot("relative displacement z [m], buffer positions", [f"{e}/measured/displacement",
                  f"{e}/simulated/displacement", f"{e}/limits"], t_end, y_range(*_travel([run])))]
    if run.simulated is not None:
        views.append(plot("forces of the simulation [N]", [f"{e}/simulated/forces"], t_end))
    side = [rrb.Spatial2DView(name="spectra: PSDs and transmissibility", origin=spectra_entity(run.meta.load_mass,
                                                                                                run.excitation)),
            rrb.TextDocumentView(name="about this file", origin="/info")]
    name = f"{run.meta.seat} {run.meta.load_mass:g} kg {run.excitation} run {run.meta.run}"
    return rrb.Horizontal(rrb.Vertical(*views, row_shares=[3, 3, 2][:len(views)]),
                          rrb.Vertical(*side, row_shares=[3, 1]), column_shares=[3, 2], name=name)


def comparison_tab(runs: Sequence[ShakerRun]) -> rrb.Container:
    """The seats' first runs at one load and excitation, measured: seat acceleration and travel."""
    t_end = max(float(r.t[-1]) for r in runs)
    first = runs[0]
    seats = " against ".join(r.meta.seat for r in runs)
    views = [plot(f"acceleration [m/s²]: {seats}, measured", [f"{r.entity}/measured/acceleration" for r in runs],
                  t_end, y_range(*(r.measured[c].to_numpy() for r in runs for c in ("a_platform", "a_seat")))),
             plot(f"relative displacement z [m]: {seats}, measured", [f"{r.entity}/measured/displacement"
                  for r in runs], t_end, y_range(*(r.measured["z"].to_numpy() for r in runs)))]
    return rrb.Horizontal(rrb.Vertical(*views), rrb.Spatial2DView(name="spectra", origin=spectra_entity(
        first.meta.load_mass, first.excitation)), column_shares=[3, 2],
        name=f"{first.meta.load_mass:g} kg {first.excitation}: {seats}")


def runs_tab(runs: Sequence[ShakerRun]) -> rrb.Container:
    """The runs of one condition against each other, measured."""
    t_end = max(float(r.t[-1]) for r in runs)
    first = runs[0]
    views = [plot("acceleration [m/s²] of each run, measured", [f"{r.entity}/measured/acceleration" for r in runs],
                  t_end, y_range(*(r.measured[c].to_numpy() for r in runs for c in ("a_platform", "a_seat")))),
             plot("relative displacement z [m] of each run, measured", [f"{r.entity}/measured/displacement"
                  for r in runs], t_end, y_range(*(r.measured["z"].to_numpy() for r in runs)))]
    return rrb.Vertical(*views, name=f"{first.meta.seat} {first.meta.load_mass:g} kg {first.excitation}: "
                        f"runs {', '.join(str(r.meta.run) for r in runs)}")


def shaker(runs: Sequence[ShakerRun], reference: str) -> rrb.Blueprint:
    """The layout of one load's file; the ``reference`` seat's conditions open first (else the first seat's)."""
    by_condition: dict[str, list[ShakerRun]] = {}
    for r in sorted(runs, key=lambda r: (r.meta.seat, r.excitation, r.meta.run)):
        by_condition.setdefault(r.condition, []).append(r)
    seats = sorted({r.meta.seat for r in runs}, key=lambda s: (s != reference, s))
    first = [rs for rs in by_condition.values() if rs[0].meta.seat == seats[0]]
    others = [rs for rs in by_condition.values() if rs[0].meta.seat != seats[0]]
    pairs: dict[str, list[ShakerRun]] = {}
    for rs in by_condition.values():
        pairs.setdefault(rs[0].excitation, []).append(rs[0])
    tabs: list = [condition_tab(rs[0]) for rs in first]
    compared = [comparison_tab(sorted(rs, key=lambda r: r.meta.seat not in seats[:1])) for rs in pairs.values()
                if len(rs) > 1]
    if compared:
        tabs.append(rrb.Tabs(*compared, name="seats against each other"))
    repeated = [runs_tab(rs) for rs in first if len(rs) > 1]
    if repeated:
        tabs.append(rrb.Tabs(*repeated, name="runs against each other"))
    if others:
        tabs.append(rrb.Tabs(*(condition_tab(rs[0]) for rs in others), name="the other seat"))
    return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=0), collapse_panels=True)


def single_run(run: ShakerRun) -> rrb.Blueprint:
    """A full-rate file of one run."""
    return rrb.Blueprint(condition_tab(run), collapse_panels=True)


def characterisation_tab(entity: str, name: str, channels: dict[str, np.ndarray], t_end: float,
                         loop: bool, z_limits: bool) -> rrb.Container:
    """A characterisation run: a view per channel (z with the buffer positions), its loop and its metadata."""
    views = [plot(f"{c} measured", [f"{entity}/measured/{c}"] + ([f"{entity}/limits"] if c == "z" and z_limits else []),
                  t_end, y_range(v)) for c, v in channels.items()]
    side = ([rrb.Spatial2DView(name="loop", origin=f"{entity}/loop")] if loop else []) \
        + [rrb.TextDocumentView(name="recording", origin=f"{entity}/info")]
    return rrb.Horizontal(rrb.Vertical(*views), rrb.Vertical(*side, row_shares=[3, 1][:len(side)]),
                          column_shares=[3, 2], name=name)


def characterisation(tabs: Sequence[rrb.Container], active: str | None = None) -> rrb.Blueprint:
    """The characterisation file's layout, opened on the tab named ``active`` (default the first)."""
    index = next((i for i, tab in enumerate(tabs) if tab.name == active), 0)  # rerun names only views' tabs
    return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=index), collapse_panels=True)
