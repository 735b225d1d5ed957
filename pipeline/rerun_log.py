"""One recording as a Rerun .rrd: every channel with its unit, the simulation beside it, and a
blueprint that opens on what a seat engineer looks at first.

Entities:

    /info                       the recording's metadata (text)
    /recording/<channel>        every recorded channel, SI, unit in the series name
    /simulation/z, x_ddot       shaker and damping runs: the identified seat on the recorded platform
    /simulation/forces          (validation.shaker.simulation); F_as, F_d, F_ff, F_b [N] together,
    /simulation/pressures, ...  p_as (p_add), T_as (T_add), mdot with the reservoir
    /derived/deflection         z - ride height [m] (characterisation tests that record z)
    /derived/limits             the buffers' positions d_d and d_u [m], drawn across the run
    /derived/loop               characterisation tests: force against displacement (2D, see below)
    /spectra/...                shaker runs: PSDs (log10) and transmissibility Ha over frequency

Samples go in with ``send_columns`` (one call per entity; series of one kind share an entity
and its time stamps, which keeps a 180 s shaker run's file near 40 MB). A 2D view has its y axis pointing down
and equal scales, so the loop is drawn with x the displacement in mm and y = -force × a scale
given in the entity's name (force upward on screen). Rerun plots series only against a
timeline, so spectra are bar charts with frequency as the abscissa.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

import recordings
import seat
from recordings import catalogue
from recordings.catalogue import CHANNELS
from validation.metrics import psd, transmissibility
from validation.shaker import seat_for, simulation

TIMELINE = "time"
MEASURED, SIMULATED, LIMIT = (31, 119, 180), (255, 127, 14), (120, 120, 120)
LOOPS = {"friction": ("z", "F"), "buffers": ("z", "F"), "air_spring": ("h_as", "F"),
         "air_spring_relaxation": ("h_as", "F"), "damper": ("s_d", "F_d"), "geometry": ("z", "h_as")}
LOOP_POINTS = 20_000  # the loop's line is decimated to at most this many points
SPECTRUM_HZ = (0.5, 20.0)
FORCES = ("F_as", "F_d", "F_ff", "F_b")


def _series(stream: rr.RecordingStream, entity: str, t: np.ndarray, values: np.ndarray,
            labels: str | list[str], colors: list[tuple[int, int, int]]) -> None:
    """A time series (n,) or a group of series sharing their time stamps (n, k), in one call."""
    stream.log(entity, rr.SeriesLines(names=labels, colors=colors), static=True)
    stream.send_columns(entity, indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))


def _info(rec: recordings.Recording, p: seat.SeatParameters | None, source: Path) -> str:
    m = rec.meta
    lines = [f"# {source.name}", "", f"- test: {m.test_kind}", f"- seat: {m.seat}", f"- load: {m.load_mass:g} kg",
             f"- run: {m.run}", f"- sample rate: {m.sample_rate:g} Hz", f"- duration: {rec.duration:.1f} s"]
    if m.excitation:
        lines.append(f"- excitation: {m.excitation}")
    if m.notes:
        lines.append(f"- notes: {m.notes}")
    lines.append(f"- simulation: {p.name if p is not None else 'none (no identified parameter set)'}")
    return "\n".join(lines) + "\n"


def _blueprint_shaker(channels: list[str], simulated: bool) -> rrb.Blueprint:
    acc = ["/recording/a_platform", "/recording/a_seat"] + (["/simulation/x_ddot"] if simulated else [])
    travel = ["/recording/z", "/derived/limits"] + (["/simulation/z"] if simulated else [])
    views: list = [rrb.TimeSeriesView(name="platform and seat acceleration [m/s²]", origin="/", contents=acc),
                   rrb.TimeSeriesView(name="relative displacement z [m], buffer limits", origin="/", contents=travel)]
    if simulated:
        views.append(rrb.TimeSeriesView(name="forces of the simulation [N]", origin="/simulation/forces"))
    lower: list = [rrb.BarChartView(name="transmissibility Ha over frequency [Hz]", origin="/spectra/transmissibility"),
                   rrb.BarChartView(name="seat PSD, log10 (m/s²)²/Hz, over frequency [Hz]", origin="/spectra/psd")]
    others = [c for c in channels if c not in ("a_platform", "a_seat", "z")]
    if others:
        lower.append(rrb.TimeSeriesView(name="other channels", origin="/",
                                        contents=[f"/recording/{c}" for c in others]))
    lower.append(rrb.TextDocumentView(name="recording", origin="/info"))
    return rrb.Blueprint(rrb.Vertical(*views, rrb.Horizontal(*lower), row_shares=[3] * len(views) + [2]),
                         collapse_panels=False)


def _blueprint_characterisation(channels: list[str], loop: bool) -> rrb.Blueprint:
    series = [rrb.TimeSeriesView(name=f"{c} [{CHANNELS[c].unit}]" if c in
                                 CHANNELS else c, origin="/", contents=[f"/recording/{c}"]
                                 + (["/derived/limits", "/derived/deflection"] if c == "z" else []))
              for c in channels]
    right: list = [rrb.TextDocumentView(name="recording", origin="/info")]
    if loop:
        right.insert(0, rrb.Spatial2DView(name="force against displacement", origin="/derived/loop"))
    return rrb.Blueprint(rrb.Horizontal(rrb.Vertical(*series), rrb.Vertical(*right, row_shares=[4, 1][:len(right)]),
                                        column_shares=[3, 2]), collapse_panels=False)


def _loop(stream: rr.RecordingStream, rec: recordings.Recording) -> bool:
    x_name, y_name = LOOPS.get(rec.meta.test_kind, (None, None))
    if x_name not in rec.data.columns or y_name not in rec.data.columns:
        return False
    x = rec.data[x_name].to_numpy() * 1e3  # mm
    y = rec.data[y_name].to_numpy()
    step = max(1, x.size // LOOP_POINTS)
    x, y = x[::step], y[::step]
    span_y = float(np.ptp(y)) or 1.0
    scale = float(np.ptp(x)) / span_y if np.ptp(x) > 0 else 1.0
    y_unit = CHANNELS[y_name].unit if y_name in CHANNELS else ""
    stream.log("/derived/loop", rr.LineStrips2D([np.column_stack([x - x.mean(), -(y - y.mean()) * scale])],
                                                colors=[MEASURED], radii=[0.05 * float(np.ptp(x)) / 100]),
               static=True)
    stream.log("/derived/loop/axes", rr.TextDocument(
        f"x: {x_name} - mean [mm]; up: {y_name} - mean [{y_unit}] × {scale:.3g} mm per {y_unit} "
        f"(mean {y_name} {float(np.mean(rec.data[y_name])):.4g} {y_unit})"), static=True)
    return True


def _spectra(stream: rr.RecordingStream, a_platform: np.ndarray, a_seat: np.ndarray, a_sim: np.ndarray | None,
             fs: float) -> None:
    for label, acc, color in (("measured", a_seat, MEASURED), ("simulated", a_sim, SIMULATED)):
        if acc is None:
            continue
        t = transmissibility(a_platform, acc, fs)
        m = t.band(*SPECTRUM_HZ)
        stream.log(f"/spectra/transmissibility/{label}", rr.BarChart(t.Ha[m], abscissa=t.f[m], color=color),
                   static=True)
        f, g = psd(acc, fs)
        k = (f >= SPECTRUM_HZ[0]) & (f <= SPECTRUM_HZ[1])
        stream.log(f"/spectra/psd/{label}", rr.BarChart(np.log10(g[k]), abscissa=f[k], color=color), static=True)


SIM_SINGLE = ("z", "x_ddot", "mdot")  # simulated columns logged on their own
SIM_GROUPS = {"forces": FORCES, "pressures": ("p_as", "p_add"), "temperatures": ("T_as", "T_add")}
PALETTE = [(214, 39, 40), (44, 160, 44), (148, 103, 189), (140, 86, 75)]


def _simulation(stream: rr.RecordingStream, t: np.ndarray, sim) -> None:
    """The simulation's states and forces; the reservoir's only when the seat has one."""
    units = sim.attrs.get("units", {})
    reservoir = bool(np.any(sim["mdot"].to_numpy() != 0))
    for c in SIM_SINGLE:
        if c != "mdot" or reservoir:
            _series(stream, f"/simulation/{c}", t, sim[c].to_numpy(), f"{c} simulated [{units.get(c, '')}]",
                    [SIMULATED])
    for group, cols in SIM_GROUPS.items():
        cols = [c for c in cols if reservoir or not c.endswith("_add")]
        _series(stream, f"/simulation/{group}", t, sim[cols].to_numpy(),
                [f"{c} simulated [{units.get(c, '')}]" for c in cols], PALETTE[:len(cols)])


def write_rrd(source: Path, out: Path, p: seat.SeatParameters | None = None) -> Path:
    """The recording at ``source`` as the .rrd ``out`` (written under ``.partial`` and renamed).
    ``p``: the identified parameter set, simulated on a shaker run's platform."""
    rec = recordings.read(source)
    data, fs, kind = rec.data, rec.meta.sample_rate, rec.meta.test_kind
    t = data.index.to_numpy()
    shaker = (kind in catalogue.KINDS and catalogue.KINDS[kind].role == catalogue.VALIDATION
              and set(catalogue.KINDS[kind].required) <= set(data.columns))
    sim = simulation(seat_for(p, rec.meta), data["a_platform"].to_numpy(), fs, rec.meta.load_mass) \
        if shaker and p is not None and rec.meta.load_mass > 0 else None
    channels = list(data.columns)
    loop = kind in LOOPS
    blueprint = _blueprint_shaker(channels, sim is not None) if shaker else _blueprint_characterisation(channels, loop)
    tmp = out.with_name(out.name + ".partial")
    out.parent.mkdir(parents=True, exist_ok=True)
    stream = rr.RecordingStream("seat-rig", recording_id=f"{source.stem}")
    stream.save(tmp, default_blueprint=blueprint)
    stream.log("/info", rr.TextDocument(_info(rec, p, source), media_type=rr.MediaType.MARKDOWN), static=True)
    units = rec.units
    for c in channels:
        _series(stream, f"/recording/{c}", t, data[c].to_numpy(), f"{c} measured [{units.get(c, '')}]", [MEASURED])
    limits = p if p is not None else seat.modified()
    if "z" in data.columns:
        _series(stream, "/derived/limits", t[[0, -1]], np.array([[limits.d_d, limits.d_u]] * 2),
                ["d_d, bottom buffer [m]", "d_u, top buffer [m]"], [LIMIT, LIMIT])
        if not shaker:
            _series(stream, "/derived/deflection", t, data["z"].to_numpy() - limits.ride_height,
                    "z - ride height [m]", [MEASURED])
    if sim is not None:
        _simulation(stream, t, sim)
    if shaker:
        _spectra(stream, data["a_platform"].to_numpy(), data["a_seat"].to_numpy(),
                 None if sim is None else sim["x_ddot"].to_numpy(), fs)
    if loop:
        _loop(stream, rec)
    stream.flush()
    stream.disconnect()
    tmp.replace(out)
    return out
