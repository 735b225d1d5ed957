"""Figures of ``make validate``, drawn for the campaign's conditions: the paper's Fig. 7 (the
reference seat and load, measured against simulated), time-series excerpts, and Figs. 15-16 (the
comparison's seats at each of its loads). :func:`figures` lists them, for the report and for
:func:`draw_all`."""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import numpy as np

from recordings.campaign import Campaign, Comparison, Reference
from seat.parallel import workers
from validation.table1 import Condition

F_RANGE = (0.5, 20.0)  # Hz, drawn
EXCERPT_S = (60.0, 70.0)  # s, the time-series window


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _find(conds: list[Condition], seat: str, load: float, exc: str) -> Condition | None:
    return next((c for c in conds if (c.seat, c.load, c.excitation) == (seat, load, exc)), None)


def _mean_spectra(c: Condition, which: str):
    q = [getattr(r, which) for r in c.runs]
    f = q[0].f
    return (f, np.mean([x.psd_platform for x in q], axis=0), np.mean([x.psd_seat for x in q], axis=0),
            np.mean([x.transmissibility.Ha for x in q], axis=0),
            np.mean([np.abs(x.transmissibility.H1) for x in q], axis=0),
            np.mean([x.transmissibility.coherence for x in q], axis=0))


def fig7(conds: list[Condition], reference: Reference, excitations: tuple[str, ...], path: Path) -> None:
    plt = _plt()
    fig, axes = plt.subplots(len(excitations), 2, figsize=(12, 10), squeeze=False)
    for row, exc in zip(axes, excitations, strict=True):
        c = _find(conds, reference.seat, reference.load, exc)
        if c is None:
            row[0].set_title(f"{exc}: no runs")
            continue
        f, g_p, g_s, ha, h1, coh = _mean_spectra(c, "measured")
        _, _, g_sim, ha_sim, _, _ = _mean_spectra(c, "simulated")
        m = (f >= F_RANGE[0]) & (f <= F_RANGE[1])
        row[0].semilogy(f[m], g_p[m], "k:", lw=0.8, label="platform")
        row[0].semilogy(f[m], g_s[m], "-", lw=0.9, label="seat, measured")
        row[0].semilogy(f[m], g_sim[m], "--", lw=0.9, label="seat, simulated")
        row[0].set_ylabel("PSD [(m/s²)²/Hz]")
        row[0].set_title(f"{exc}: acceleration PSDs (mean of {len(c.runs)} runs)")
        _legend(row[0])
        row[1].plot(f[m], ha[m], "-", lw=0.9, label="Ha measured")
        row[1].plot(f[m], ha_sim[m], "--", lw=0.9, label="Ha simulated")
        row[1].plot(f[m], h1[m], ":", lw=0.9, label="|H1| measured")
        row[1].plot(f[m], coh[m], color="0.6", lw=0.7, label="coherence (measured)")
        row[1].set_yscale("log")
        _decades(row[0])
        _decades(row[1])
        row[1].set_ylabel("transmissibility, coherence [-]")
        row[1].set_title(f"{exc}: transmissibility")
        _legend(row[1])
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    fig.suptitle(f"Fig. 7: {reference.seat} seat, {reference.load:g} kg, measured against simulated")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def time_series(conds: list[Condition], reference: Reference, excitations: tuple[str, ...], path: Path) -> None:
    plt = _plt()
    fig, axes = plt.subplots(len(excitations), 2, figsize=(12, 9), squeeze=False)
    for row, exc in zip(axes, excitations, strict=True):
        c = _find(conds, reference.seat, reference.load, exc)
        if c is None:
            continue
        r = c.runs[0]
        w = (r.t >= EXCERPT_S[0]) & (r.t < EXCERPT_S[1])
        row[0].plot(r.t[w], r.signals["a_platform"][w], "k:", lw=0.6, label="platform")
        row[0].plot(r.t[w], r.signals["a_seat"][w], lw=0.8, label="seat, measured")
        row[0].plot(r.t[w], r.signals["a_seat_sim"][w], "--", lw=0.8, label="seat, simulated")
        row[0].set_ylabel("acceleration [m/s²]")
        row[0].set_title(f"{exc}, {r.path.name}")
        _legend(row[0])
        z, z_sim = r.signals["z"], r.signals["z_sim"]
        row[1].plot(r.t[w], (z[w] - np.mean(z)) * 1e3, lw=0.8, label="measured")
        row[1].plot(r.t[w], (z_sim[w] - np.mean(z_sim)) * 1e3, "--", lw=0.8, label="simulated")
        row[1].set_ylabel("relative displacement - mean [mm]")
        _legend(row[1])
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


DECADES = 6  # a log axis shows this many decades below its largest value (a PSD's floor is noise)


def _decades(ax) -> None:
    """Limit a log axis to DECADES below its top: a floor near 0 would draw tens of empty decades
    and cost matplotlib seconds of tick layout."""
    low, high = ax.get_ylim()
    if high > 0:
        ax.set_ylim(max(low, high / 10**DECADES), high)


def _legend(ax) -> None:
    """A legend where the axes drew something to label (a condition not run draws nothing)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)


def loads_figure(conds: list[Condition], comparison: Comparison, excitations: tuple[str, ...], load: float,
                 path: Path, title: str) -> None:
    plt = _plt()
    fig, axes = plt.subplots(len(excitations), 2, figsize=(12, 10), squeeze=False)
    for row, exc in zip(axes, excitations, strict=True):
        for seat_name, style in ((comparison.baseline, "-"), (comparison.candidate, "--")):
            c = _find(conds, seat_name, load, exc)
            if c is None:
                continue
            f, g_p, g_s, ha, _, _ = _mean_spectra(c, "measured")
            m = (f >= F_RANGE[0]) & (f <= F_RANGE[1])
            if seat_name == comparison.baseline:
                row[0].semilogy(f[m], g_p[m], "k:", lw=0.8, label="platform")
            row[0].semilogy(f[m], g_s[m], style, lw=0.9, label=seat_name)
            row[1].plot(f[m], ha[m], style, lw=0.9, label=seat_name)
        row[0].set_ylabel("PSD [(m/s²)²/Hz]")
        row[0].set_title(f"{exc}: measured acceleration PSDs")
        row[1].set_yscale("log")
        _decades(row[0])
        _decades(row[1])
        row[1].set_ylabel("Ha [-]")
        row[1].axvline(comparison.band[1], color="0.7", lw=0.7)
        row[1].set_title(f"{exc}: measured transmissibility")
        for ax in row:
            _legend(ax)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def figures(campaign: Campaign, conds: list[Condition] | None = None
            ) -> list[tuple[str, str, Callable[[list[Condition], Path], None]]]:
    """(file name, caption, drawing) of every figure ``make validate`` draws for ``campaign``; given
    the conditions recorded, only the comparison's loads at which both of its seats were run."""
    ref, exc = campaign.reference, campaign.excitations
    tag = f"{ref.seat}_{ref.load:g}kg"
    out: list[tuple[str, str, Callable[[list[Condition], Path], None]]] = [
        (f"fig7_{tag}.png", "Fig. 7", lambda conds, path: fig7(conds, ref, exc, path)),
        (f"time_series_{tag}.png", "time series", lambda conds, path: time_series(conds, ref, exc, path))]
    cmp = campaign.comparison
    if cmp is not None:
        for k, load in enumerate(cmp.loads):
            if conds is not None and not all(any(c.seat == name and c.load == load for c in conds)
                                             for name in (cmp.baseline, cmp.candidate)):
                continue  # a condition not run gets no empty figure
            title = f"Fig. {15 + k}: {cmp.baseline} against {cmp.candidate}, {load:g} kg"

            def draw(conds, path, load=load, title=title):
                loads_figure(conds, cmp, exc, load, path, title)

            out.append((f"fig{15 + k}_{load:g}kg.png", f"Fig. {15 + k}", draw))
    return out


_PENDING: tuple = ()  # (figures, conditions, folder) for the forked drawing processes


def _draw_one(k: int) -> None:
    figs, conds, folder = _PENDING
    name, _caption, draw = figs[k]
    draw(conds, folder / name)


def draw_all(v, folder: Path) -> None:
    """Every figure of :func:`figures` for the validation ``v`` into ``folder``, one process per
    figure on the cores there are (matplotlib draws in one thread; forked, the children share the
    recordings' arrays without copying them)."""
    global _PENDING
    folder.mkdir(parents=True, exist_ok=True)
    figs = figures(v.campaign, v.conditions)
    n = min(workers(), len(figs))
    if n < 2 or "fork" not in multiprocessing.get_all_start_methods():
        for name, _caption, draw in figs:
            draw(v.conditions, folder / name)
        return
    _PENDING = (figs, v.conditions, folder)
    try:
        with ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("fork")) as pool:
            list(pool.map(_draw_one, range(len(figs))))
    except BrokenProcessPool:  # a child killed (out of memory): draw them here, one by one
        for name, _caption, draw in figs:
            draw(v.conditions, folder / name)
    finally:
        _PENDING = ()
