"""``make view``: a campaign's recordings as Rerun files under ``out/rerun/``, opened in the viewer
when there is a display.

- ``shaker_<load>kg.rrd`` (application id ``seat-rig-shaker-<load>kg``): every shaker and damping
  run at that load, measured at full rate, its simulation decimated (:mod:`pipeline.decimation`),
  the spectra of each excitation as images; one recording per load, so that the viewer overlays
  seats, runs, and measured against simulated. (One file of all 56 runs of the paper's campaign,
  556 MB, overran the web viewer's memory budget: it dropped the first runs as the last loaded.)
- ``characterisation.rrd`` (``seat-rig-characterisation``): every characterisation run at full
  rate, each with its force–displacement loop as an image.
- ``runs/<recording>.rrd`` (``seat-rig-run``), for the recordings asked for with ``--full-rate``:
  one run with everything at full rate.

What each holds is in :mod:`pipeline.rerun_log`; the layouts they open on in
:mod:`pipeline.rerun_blueprints`. Each file is written under ``.partial`` and renamed when whole.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import rerun as rr

import recordings
import seat
from pipeline import rerun_blueprints as blueprints
from pipeline import rerun_figures as figures
from pipeline.decimation import ATTENUATION_DB, PASS_HZ, RATE_HZ, STOP_HZ
from pipeline.plotting import draw_forked
from pipeline.rerun_log import (
    ShakerRun,
    characterisation_entity,
    image,
    is_shaker,
    log_characterisation,
    log_shaker_run,
    shaker_run,
)
from recordings.campaign import PAPER
from seat.parallel import thread_map
from seat.progress import phase
from validation.metrics import pooled

CHARACTERISATION, RUNS = "characterisation.rrd", "runs"
APPLICATIONS = {CHARACTERISATION: "seat-rig-characterisation", RUNS: "seat-rig-run"}


def shaker_file(load: float) -> tuple[str, str]:
    """(file name, application id) of the shaker and damping runs at ``load`` [kg]: a layout of
    their own entities for each load, so each its own application id."""
    return f"shaker_{load:g}kg.rrd", f"seat-rig-shaker-{load:g}kg"
LOOP_POINTS = 20_000  # a loop's image draws at most this many points


@contextmanager
def _rrd(path: Path, application: str, blueprint):
    """A recording stream saving to ``path`` (via ``.partial``, renamed when whole)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".partial")
    stream = rr.RecordingStream(application, recording_id=f"{application}:{path.stem}")
    stream.save(tmp, default_blueprint=blueprint)
    try:
        yield stream
    except BaseException:
        stream.disconnect()
        tmp.unlink(missing_ok=True)  # no half file left beside the whole ones
        raise
    stream.flush()
    stream.disconnect()
    tmp.replace(path)


def _about(runs: list[ShakerRun], p: seat.SeatParameters | None, decimated: bool = True) -> str:
    seats = sorted({r.meta.seat for r in runs})
    return "\n".join([
        "# Shaker and damping runs", "",
        f"{len(runs)} runs of {', '.join(seats)}; entities `/<seat>/<load>kg/<excitation>/run<k>`.",
        f"Simulated with: {p.name if p is not None else 'none (no parameter set)'}.", "",
        "- measured (`measured/acceleration`, `measured/displacement`): every sample, at the rig's rate;"
        " x_platform hidden (its legend entry shows it)",
        (f"- simulated: decimated to {RATE_HZ:g} Hz through a linear-phase FIR: gain 1 ± 0.1 % up to {PASS_HZ:g} Hz,"
         f" at least {ATTENUATION_DB:g} dB down from {STOP_HZ:g} Hz") if decimated else
        "- simulated: every step, at the rig's rate",
        "- spectra (`/spectra/<load>kg/<excitation>`): the runs' pooled Welch spectra, Ha greyed where γ² < 0.8",
        "", "Drag any entity into a view to overlay it; every run starts at 0 s."]) + "\n"


def _spectra_drawings(runs: list[ShakerRun], folder: Path) -> dict[str, tuple[Path, Callable[[], None]]]:
    """entity -> (its PNG, the drawing that makes it): one per load and excitation, a row per seat."""
    groups: dict[tuple[float, str], dict[str, list[ShakerRun]]] = {}
    for r in runs:
        groups.setdefault((r.meta.load_mass, r.excitation), {}).setdefault(r.meta.seat, []).append(r)
    out = {}
    for (load, exc), by_seat in sorted(groups.items()):
        seats = {}
        for name, rs in sorted(by_seat.items()):
            simulated = [r.spectra[1] for r in rs if r.spectra[1] is not None]
            seats[name] = (pooled([r.spectra[0] for r in rs]),
                           pooled(simulated) if len(simulated) == len(rs) else None)
        png = folder / f"spectra_{load:g}kg_{exc}.png"
        title = f"{load:g} kg, {exc}: measured against simulated ({sum(len(rs) for rs in by_seat.values())} runs)"
        out[blueprints.spectra_entity(load, exc)] = (png, lambda png=png, title=title, seats=seats, exc=exc:
                                                     figures.spectra(png, title, seats, exc))
    return out


def _loop_drawing(rec: recordings.Recording, path: Path, folder: Path) -> tuple[Path, Callable[[], None]] | None:
    x_name, y_name = figures.LOOPS.get(rec.meta.test_kind, (None, None))
    if x_name not in rec.data.columns or y_name not in rec.data.columns:
        return None
    step = max(1, len(rec.data) // LOOP_POINTS)
    x, y = rec.data[x_name].to_numpy()[::step], rec.data[y_name].to_numpy()[::step]
    png = folder / f"loop_{path.stem}.png"
    return png, lambda: figures.loop(png, f"{path.stem}: {y_name} against {x_name}", rec.meta.test_kind, x, y)


def write_all(paths: list[Path], out_dir: Path, p: seat.SeatParameters | None,
              full_rate: list[Path] = (), open_on: str | None = None) -> list[Path]:
    """The campaign's files in ``out_dir`` for the recordings ``paths`` (and a full-rate file of each
    of ``full_rate``); returns the files written. ``open_on``: the recording (stem) whose tab the
    characterisation file opens on (default its first)."""
    limits = p if p is not None else seat.modified()
    with phase("reading the recordings", total=len(paths)) as step:
        recs = thread_map(step.counted(recordings.read), paths)
    known = dict(zip(paths, recs, strict=True))
    full = {path: known.get(path) or recordings.read(path) for path in full_rate}
    for path, rec in full.items():  # before anything is written
        if not is_shaker(rec):
            raise recordings.RecordingError(f"--full-rate {path}: a {rec.meta.test_kind} run is at full rate in "
                                            f"{CHARACTERISATION} already")
    shaker = [(path, rec) for path, rec in zip(paths, recs, strict=True) if is_shaker(rec)]
    characterisation = [(path, rec) for path, rec in zip(paths, recs, strict=True) if not is_shaker(rec)]
    with phase("shaker runs: simulation and spectra", total=len(shaker)) as step:
        runs = thread_map(step.counted(lambda pr: shaker_run(pr[0], pr[1], p)), shaker)
    written = []
    with tempfile.TemporaryDirectory(prefix=".view-", dir=out_dir.parent if out_dir.parent.exists() else None) as tmp:
        drawings = _spectra_drawings(runs, Path(tmp))
        loops = {path: d for path, rec in characterisation if (d := _loop_drawing(rec, path, Path(tmp)))}
        with phase(f"{len(drawings) + len(loops)} figures"):
            draw_forked([draw for _, draw in (*drawings.values(), *loops.values())])
        for load in sorted({r.meta.load_mass for r in runs}):
            at_load = [r for r in runs if r.meta.load_mass == load]
            name, application = shaker_file(load)
            with phase(f"writing {name}"):
                written.append(_write_shaker(out_dir / name, application, at_load, p, limits, drawings))
        if characterisation:
            with phase(f"writing {CHARACTERISATION}"):
                tabs = [blueprints.characterisation_tab(
                    characterisation_entity(rec, path), path.stem, {c: rec.data[c].to_numpy() for c in rec.data},
                    float(rec.data.index[-1]), path in loops, rec.meta.test_kind == "buffers")
                    for path, rec in characterisation]
                with _rrd(out_dir / CHARACTERISATION, APPLICATIONS[CHARACTERISATION],
                          blueprints.characterisation(tabs, open_on)) as stream:
                    for path, rec in characterisation:
                        log_characterisation(stream, rec, path, limits)
                        if path in loops:
                            image(stream, f"{characterisation_entity(rec, path)}/loop", loops[path][0])
            written.append(out_dir / CHARACTERISATION)
        written += _full_rate(full, out_dir / RUNS, p, limits, drawings)
    return written


def _write_shaker(path: Path, application: str, runs: list[ShakerRun], p: seat.SeatParameters | None,
                  limits: seat.SeatParameters, drawings: dict[str, tuple[Path, Callable[[], None]]]) -> Path:
    """The shaker and damping runs of one load as ``path``: its notes and spectra first (a viewer
    shows them while the runs load), then the runs, the reference seat's first."""
    reference = PAPER.reference.seat
    with _rrd(path, application, blueprints.shaker(runs, reference)) as stream:
        stream.log("/info", rr.TextDocument(_about(runs, p), media_type=rr.MediaType.MARKDOWN), static=True)
        for entity in sorted({blueprints.spectra_entity(r.meta.load_mass, r.excitation) for r in runs}):
            image(stream, entity, drawings[entity][0])
        for run in sorted(runs, key=lambda r: (r.meta.seat != reference, r.meta.seat, r.meta.run)):
            log_shaker_run(stream, run, limits)
    return path


def _full_rate(recs: dict[Path, recordings.Recording], folder: Path, p: seat.SeatParameters | None,
               limits: seat.SeatParameters, drawings: dict[str, tuple[Path, Callable[[], None]]]) -> list[Path]:
    """A file per shaker or damping recording of ``recs``, its simulation at full rate."""
    out = []
    for path, rec in recs.items():
        run = shaker_run(path, rec, p, full_rate=True)
        target = folder / f"{path.stem}.rrd"
        with phase(f"writing {RUNS}/{target.name}"), \
                _rrd(target, APPLICATIONS[RUNS], blueprints.single_run(run)) as stream:
            stream.log("/info", rr.TextDocument(_about([run], p, decimated=False), media_type=rr.MediaType.MARKDOWN),
                       static=True)
            log_shaker_run(stream, run, limits)
            entity = blueprints.spectra_entity(run.meta.load_mass, run.excitation)
            if entity in drawings:
                image(stream, entity, drawings[entity][0])
        out.append(target)
    return out


def has_display() -> bool:
    """Whether a viewer window can open here (macOS and Windows always; elsewhere X11 or Wayland)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def viewer_command(files: list[Path]) -> list[str]:
    """The command that opens ``files`` in the Rerun viewer (the one rerun-sdk installs)."""
    rerun = shutil.which("rerun", path=str(Path(sys.executable).parent)) or "rerun"
    return [rerun, *map(str, files)]


def open_viewer(files: list[Path]) -> None:
    subprocess.Popen(viewer_command(files), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                     start_new_session=True)
