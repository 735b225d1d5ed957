"""What goes into the Rerun files of ``make view``: each run under its condition's entity, its
measured series at their own rate, its simulation decimated, every series with a colour and a name.

A shaker or damping run is logged under ``/<seat>/<load>kg/<excitation>/run<k>`` (a damping test's
excitation is ``damping``)::

    .../measured/acceleration     a_platform, a_seat [m/s²]    the rig's rate (1 kHz)
    .../measured/displacement     x_platform (hidden), z [m]   the rig's rate
    .../simulated/acceleration    a_seat simulated [m/s²]      RATE_HZ (pipeline.decimation)
    .../simulated/displacement    z simulated [m]              RATE_HZ
    .../simulated/forces          F_as, F_d, F_ff, F_b [N]     RATE_HZ (eqs. 3, 7, 8, 9-11)
    .../simulated/pressures       p_as (, p_add) [Pa]          RATE_HZ
    .../simulated/temperatures    T_as (, T_add) [K]           full-rate files only (``view --full-rate``)
    .../simulated/mass_flow       mdot [kg/s], with a reservoir full-rate files only
    .../limits                    d_d, d_u [m], drawn across the run

and a characterisation run under ``/<seat>/<load>kg/<recording>/measured/<channel>`` (every channel
on its own, at its rate), with ``.../limits`` where it records z and ``.../info``. A series of several
channels shares one entity and its time stamps: a sample costs its 8 bytes and a share of one row.
Series of one seat share its colour (measured: blue for the conventional seat, green for the
modified one; simulated: orange, red), lighter for later runs; the platform is grey.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import rerun as rr

import recordings
import seat
from pipeline.decimation import decimate
from recordings import catalogue
from validation.metrics import Transmissibility, transmissibility
from validation.shaker import seat_for, simulation

TIMELINE = "time"
PLATFORM, LIMIT = (110, 110, 110), (150, 150, 150)
SEAT_COLOURS = {"conventional": ((31, 119, 180), (255, 127, 14)), "modified": ((44, 160, 44), (214, 39, 40))}
OTHER_SEAT = ((148, 103, 189), (140, 86, 75))  # a seat of another name: measured, simulated
FORCE_COLOURS = [(148, 103, 189), (140, 86, 75), (227, 119, 194), (188, 189, 34)]
MEASURED_WIDTH, SIMULATED_WIDTH = 2.0, 1.0  # px: the measured line stays visible under the simulated one
FORCES = ("F_as", "F_d", "F_ff", "F_b")
SIMULATED = {"forces": FORCES, "pressures": ("p_as", "p_add")}  # beside acceleration and displacement
FULL_RATE_ONLY = {"temperatures": ("T_as", "T_add"), "mass_flow": ("mdot",)}  # in a run's own full-rate file


@dataclass
class ShakerRun:
    """One shaker or damping run, ready to log: measured at full rate, simulated decimated."""

    path: Path
    meta: recordings.TestMeta
    units: dict[str, str]
    t: np.ndarray  # s
    measured: pd.DataFrame
    simulated: pd.DataFrame | None  # at ``fs_simulated``, states and forces
    fs_simulated: float
    spectra: tuple[Transmissibility, Transmissibility | None]  # platform -> seat, measured and simulated
    reservoir: bool
    full_rate: bool  # the simulation at the rig's rate, with FULL_RATE_ONLY

    @property
    def excitation(self) -> str:
        return "damping" if self.meta.test_kind == catalogue.DAMPING else self.meta.excitation

    @property
    def condition(self) -> str:
        """``/<seat>/<load>kg/<excitation>``."""
        return f"/{self.meta.seat}/{self.meta.load_mass:g}kg/{self.excitation}"

    @property
    def entity(self) -> str:
        return f"{self.condition}/run{self.meta.run}"


def is_shaker(rec: recordings.Recording) -> bool:
    """A run of the validation's kinds (shaker, damping) with the channels it requires."""
    kind = catalogue.KINDS.get(rec.meta.test_kind)
    return kind is not None and kind.role == catalogue.VALIDATION and set(kind.required) <= set(rec.data.columns)


def shaker_run(path: Path, rec: recordings.Recording, p: seat.SeatParameters | None,
               full_rate: bool = False) -> ShakerRun:
    """The run of ``rec`` with ``p`` simulated on its platform (decimated unless ``full_rate``)."""
    data, fs = rec.data, rec.meta.sample_rate
    a_platform, a_seat = data["a_platform"].to_numpy(), data["a_seat"].to_numpy()
    measured_spectra = transmissibility(a_platform, a_seat, fs)
    simulated, fs_sim, simulated_spectra, reservoir = None, fs, None, False
    if p is not None and rec.meta.load_mass > 0:
        q = seat_for(p, rec.meta)
        full = simulation(q, a_platform, fs, rec.meta.load_mass)
        simulated_spectra = transmissibility(a_platform, full["x_ddot"].to_numpy(), fs)
        reservoir = q.reservoir
        groups = SIMULATED | FULL_RATE_ONLY if full_rate else SIMULATED
        columns = ["x_ddot", "z", *(c for cs in groups.values() for c in cs if reservoir or c in ("p_as", "T_as")
                                    or c in FORCES)]
        values, fs_sim = (full[columns].to_numpy(), fs) if full_rate else decimate(full[columns].to_numpy(), fs)
        simulated = pd.DataFrame(values, columns=columns)
        simulated.attrs["units"] = full.attrs["units"]
    return ShakerRun(path, rec.meta, dict(rec.units), data.index.to_numpy(), data, simulated, fs_sim,
                     (measured_spectra, simulated_spectra), reservoir, full_rate)


def seat_colours(seat_name: str, run: int) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    """(measured, simulated) colours of a seat's run: the seat's, lighter by a third for each later run."""
    def lighter(c: tuple[int, int, int]) -> tuple[int, int, int]:
        k = min(run - 1, 2) / 3
        return tuple(round(v + (255 - v) * k) for v in c)
    measured, simulated = SEAT_COLOURS.get(seat_name, OTHER_SEAT)
    return lighter(measured), lighter(simulated)


def series(stream: rr.RecordingStream, entity: str, t: np.ndarray, values: np.ndarray, names: list[str],
           colours: list[tuple[int, int, int]], widths: list[float] | None = None,
           visible: list[bool] | None = None) -> None:
    """Series sharing their time stamps ``t`` [s] (values (n,) or (n, k)), in one call."""
    stream.log(entity, rr.SeriesLines(names=names, colors=colours, widths=widths or [MEASURED_WIDTH] * len(names),
                                      visible_series=visible), static=True)
    stream.send_columns(entity, indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                        columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))


def _unit(units: dict[str, str], channel: str) -> str:
    return units.get(channel) or (catalogue.CHANNELS[channel].unit if channel in catalogue.CHANNELS else "")


def limits(stream: rr.RecordingStream, entity: str, t_end: float, p: seat.SeatParameters) -> None:
    """The buffers' positions d_d and d_u [m] as two lines across the run (reference lines: the
    views' y ranges are set by the data, not by them)."""
    series(stream, entity, np.array([0.0, t_end]), np.array([[p.d_d, p.d_u]] * 2),
           ["d_d, bottom buffer [m]", "d_u, top buffer [m]"], [LIMIT, LIMIT], [1.0, 1.0])


def log_shaker_run(stream: rr.RecordingStream, run: ShakerRun, p: seat.SeatParameters) -> None:
    """Every series of ``run`` under its entity (the module's table)."""
    who = f"{run.meta.seat} run {run.meta.run}"
    measured, simulated = seat_colours(run.meta.seat, run.meta.run)
    d, u = run.measured, run.units
    series(stream, f"{run.entity}/measured/acceleration", run.t, d[["a_platform", "a_seat"]].to_numpy(),
           [f"a_platform measured, {who} [{_unit(u, 'a_platform')}]", f"a_seat measured, {who} [{_unit(u, 'a_seat')}]"],
           [PLATFORM, measured], [1.0, MEASURED_WIDTH])
    series(stream, f"{run.entity}/measured/displacement", run.t, d[["x_platform", "z"]].to_numpy(),
           [f"x_platform measured, {who} [{_unit(u, 'x_platform')}]", f"z measured, {who} [{_unit(u, 'z')}]"],
           [PLATFORM, measured], [1.0, MEASURED_WIDTH], visible=[False, True])
    limits(stream, f"{run.entity}/limits", float(run.t[-1]), p)
    if run.simulated is None:
        return
    s, su = run.simulated, run.simulated.attrs["units"]
    t_sim = np.arange(len(s)) / run.fs_simulated + float(run.t[0])
    width = [SIMULATED_WIDTH]
    series(stream, f"{run.entity}/simulated/acceleration", t_sim, s["x_ddot"].to_numpy(),
           [f"a_seat simulated, {who} [{su['x_ddot']}]"], [simulated], width)
    series(stream, f"{run.entity}/simulated/displacement", t_sim, s["z"].to_numpy(),
           [f"z simulated, {who} [{su['z']}]"], [simulated], width)
    for group, columns in (SIMULATED | FULL_RATE_ONLY if run.full_rate else SIMULATED).items():
        cols = [c for c in columns if c in s.columns]
        if cols:
            series(stream, f"{run.entity}/simulated/{group}", t_sim, s[cols].to_numpy(),
                   [f"{c} simulated, {who} [{su[c]}]" for c in cols], FORCE_COLOURS[:len(cols)],
                   [SIMULATED_WIDTH] * len(cols))


def characterisation_entity(rec: recordings.Recording, path: Path) -> str:
    """``/<seat>/<load>kg/<recording>``."""
    return f"/{rec.meta.seat}/{rec.meta.load_mass:g}kg/{path.stem}"


def log_characterisation(stream: rr.RecordingStream, rec: recordings.Recording, path: Path,
                         p: seat.SeatParameters) -> None:
    """Every channel of a characterisation run on its own entity, at its rate; the buffer
    positions where it records z; its metadata as text."""
    entity, t = characterisation_entity(rec, path), rec.data.index.to_numpy()
    measured, _ = seat_colours(rec.meta.seat, 1)
    for c in rec.data.columns:
        series(stream, f"{entity}/measured/{c}", t, rec.data[c].to_numpy(),
               [f"{c} measured [{_unit(rec.units, c)}]"], [measured])
    if "z" in rec.data.columns:
        limits(stream, f"{entity}/limits", float(t[-1]), p)
    stream.log(f"{entity}/info", rr.TextDocument(info(rec, path, p), media_type=rr.MediaType.MARKDOWN), static=True)


def info(rec: recordings.Recording, path: Path, p: seat.SeatParameters | None) -> str:
    """A recording's metadata as markdown."""
    m = rec.meta
    lines = [f"# {path.name}", "", f"- test: {m.test_kind}", f"- seat: {m.seat}", f"- load: {m.load_mass:g} kg",
             f"- run: {m.run}", f"- sample rate: {m.sample_rate:g} Hz", f"- duration: {rec.duration:.1f} s"]
    if m.excitation:
        lines.append(f"- excitation: {m.excitation}")
    if m.notes:
        lines.append(f"- notes: {m.notes}")
    lines.append(f"- buffer positions from: {p.name if p is not None else 'Appendix A'}")
    return "\n".join(lines) + "\n"


def image(stream: rr.RecordingStream, entity: str, png: Path) -> None:
    """A PNG drawn by :mod:`pipeline.rerun_figures`, static."""
    stream.log(entity, rr.EncodedImage(contents=png.read_bytes(), media_type="image/png"), static=True)
