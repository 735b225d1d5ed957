"""Figures of ``make validate``, drawn for the campaign's conditions: the paper's Fig. 7 (the
reference seat and load, measured against simulated), time-series excerpts, and Figs. 15-16 (the
comparison's seats at each of its loads). :func:`figures` lists them, for the report and for
:func:`draw_all`."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from pipeline.plotting import decades, draw_forked, frequency_axis, legend, plt, save
from recordings.campaign import Campaign, Comparison, Reference
from recordings.excitation import CLASSES, InputClass
from validation.limits import COHERENCE_MIN
from validation.metrics import Transmissibility, coherent_peak, pooled
from validation.table1 import Condition

F_RANGE = (0.5, 20.0)  # Hz, drawn
EXCERPT_S = (60.0, 70.0)  # s, the time-series window
RESONANCE_HZ = (0.5, 5.0)  # where the seat's resonance is sought for the annotation


def FIGSIZE(rows: int) -> tuple[float, float]:
    """Inches of a three-panel-per-row figure: the report's page width at 200 dpi, 2600 px."""
    return 13.0, 3.4 * rows


def _margins(fig) -> None:
    """Fixed margins for the three-panel rows (FIGSIZE): tight_layout would measure every label
    again, a whole draw of the figure (1.7 s of its 7)."""
    rows = len(fig.axes) // 3 or 1
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.06 * 3 / rows, top=1 - 0.075 * 3 / rows, wspace=0.3,
                        hspace=0.38)


def _find(conds: list[Condition], seat: str, load: float, exc: str) -> Condition | None:
    return next((c for c in conds if (c.seat, c.load, c.excitation) == (seat, load, exc)), None)


def pooled_of(c: Condition, which: str) -> Transmissibility:
    """The condition's platform → seat transmissibility from its runs' pooled spectra."""
    return pooled([getattr(r, which).transmissibility for r in c.runs])


def class_band(ax, excitation: str, classes: dict[str, InputClass]) -> None:
    """Shade the input class's band (ISO 7096)."""
    cls = classes.get(excitation)
    if cls is not None:
        ax.axvspan(*cls.band, color="0.95", zorder=0, label=f"input band {cls.band[0]:g}-{cls.band[1]:g} Hz")


def psd_panel(ax, t: Transmissibility, simulated: Transmissibility | None, title: str) -> None:
    m = t.band(*F_RANGE)
    ax.loglog(t.f[m], t.G_xx[m], "k:", lw=0.8, label="platform")
    ax.loglog(t.f[m], t.G_yy[m], "-", lw=0.9, label="seat, measured")
    if simulated is not None:
        ax.loglog(t.f[m], simulated.G_yy[m], "--", lw=0.9, label="seat, simulated")
    ax.set(ylabel="PSD [(m/s²)²/Hz]", title=title)
    decades(ax)


def _masked(x: np.ndarray, ok: np.ndarray) -> np.ndarray:
    return np.where(ok, x, np.nan)


def transmissibility_panel(ax, t: Transmissibility, simulated: Transmissibility | None, coherence_min: float,
                            title: str) -> None:
    """Ha and |H1| measured (|H1| with its 95 % random-error band), Ha simulated; log-log; values
    where the measured coherence is below ``coherence_min`` drawn thin grey; the resonance
    annotated."""
    m = t.band(*F_RANGE)
    f, ok = t.f[m], t.coherence[m] >= coherence_min
    ha, h1, eps = t.Ha[m], np.abs(t.H1[m]), t.random_error()[m]
    ax.loglog(f, ha, color="0.75", lw=0.6, label=f"γ² < {coherence_min:g}: not a transfer (greyed)")
    ax.loglog(f, _masked(ha, ok), "-", color="C0", lw=1.0, label="Ha measured")
    ax.fill_between(f, _masked(np.clip(h1 * (1 - 2 * eps), 1e-3 * h1, None), ok), _masked(h1 * (1 + 2 * eps), ok),
                    color="C1", alpha=0.25, lw=0, label=f"|H1| 95 % band ({t.averages} averages)")
    ax.loglog(f, _masked(h1, ok), ":", color="C1", lw=1.0, label="|H1| measured")
    if simulated is not None:
        ax.loglog(f, simulated.Ha[m], color="0.75", lw=0.6, ls="--")
        ax.loglog(f, _masked(simulated.Ha[m], ok), "--", color="C2", lw=1.0, label="Ha simulated")
    peak = coherent_peak(t, RESONANCE_HZ, coherence_min)
    if peak is not None:
        ax.plot(*peak, "v", color="C0", ms=6)
        ax.annotate(f"resonance {peak[0]:.2f} Hz, Ha {peak[1]:.2f}", peak, textcoords="offset points",
                    xytext=(8, -14), fontsize=8)
    ax.set(ylabel="transmissibility [-]", title=title)
    decades(ax)


def _coherence_panel(ax, parts: list[tuple[str, Transmissibility]], coherence_min: float, title: str) -> None:
    for (label, t), style in zip(parts, ("-", "--"), strict=False):
        m = t.band(*F_RANGE)
        ax.semilogx(t.f[m], t.coherence[m], style, lw=0.9, label=label)
    ax.axhline(coherence_min, color="C3", lw=0.8, ls="-.", label=f"γ² = {coherence_min:g} (below: greyed)")
    ax.set(ylabel="coherence γ² [-]", ylim=(0, 1.05), title=title)


def fig7(conds: list[Condition], reference: Reference, excitations: tuple[str, ...], path: Path,
         classes: dict[str, InputClass] = CLASSES, coherence_min: float = COHERENCE_MIN) -> None:
    """The paper's Fig. 7: per excitation the PSDs, the transmissibility and the coherence of the
    reference condition, from the runs' pooled spectra, measured against simulated."""
    fig, axes = plt().subplots(len(excitations), 3, figsize=FIGSIZE(len(excitations)), squeeze=False)
    for row, exc in zip(axes, excitations, strict=True):
        c = _find(conds, reference.seat, reference.load, exc)
        if c is None:
            row[0].set_title(f"{exc}: no runs")
            continue
        t, t_sim = pooled_of(c, "measured"), pooled_of(c, "simulated")
        n = f"{len(c.runs)} runs pooled"
        psd_panel(row[0], t, t_sim, f"{exc}: acceleration PSDs")
        transmissibility_panel(row[1], t, t_sim, coherence_min, f"{exc}: transmissibility ({n})")
        _coherence_panel(row[2], [("measured", t)], coherence_min, f"{exc}: coherence, platform → seat")
        for ax in row:
            class_band(ax, exc, classes)
    for ax in axes[0]:  # the same curves in every row: one legend per column
        legend(ax, fontsize=7)
    for ax in axes.ravel():
        frequency_axis(ax)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    fig.suptitle(f"Fig. 7: {reference.seat} seat, {reference.load:g} kg, measured against simulated "
                 "(shaded: the input class's band)")
    _margins(fig)
    save(fig, path)


def time_series(conds: list[Condition], reference: Reference, excitations: tuple[str, ...], path: Path) -> None:
    fig, axes = plt().subplots(len(excitations), 2, figsize=(12, 3.0 * len(excitations)), squeeze=False)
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
        z, z_sim = r.signals["z"], r.signals["z_sim"]
        row[1].plot(r.t[w], (z[w] - np.mean(z)) * 1e3, lw=0.8, label="measured")
        row[1].plot(r.t[w], (z_sim[w] - np.mean(z_sim)) * 1e3, "--", lw=0.8, label="simulated")
        row[1].set_ylabel("relative displacement - mean [mm]")
    for ax in axes[0]:  # the same curves in every row: one legend per column
        legend(ax)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.tight_layout()
    save(fig, path)


def loads_figure(conds: list[Condition], comparison: Comparison, excitations: tuple[str, ...], load: float,
                 path: Path, title: str, coherence_min: float = COHERENCE_MIN,
                 classes: dict[str, InputClass] = CLASSES) -> None:
    """Figs. 15-16: the comparison's two seats at one load, measured: PSDs, Ha (greyed where the
    coherence is below ``coherence_min``, each seat's resonance marked) with the comparison's band
    between dashed lines, and the coherence; the input class's band shaded."""
    fig, axes = plt().subplots(len(excitations), 3, figsize=FIGSIZE(len(excitations)), squeeze=False)
    for row, exc in zip(axes, excitations, strict=True):
        parts = []
        for seat_name, style in ((comparison.baseline, "-"), (comparison.candidate, "--")):
            c = _find(conds, seat_name, load, exc)
            if c is None:
                continue
            t = pooled_of(c, "measured")
            parts.append((seat_name, t))
            m = t.band(*F_RANGE)
            if seat_name == comparison.baseline:
                row[0].loglog(t.f[m], t.G_xx[m], "k:", lw=0.8, label="platform")
            row[0].loglog(t.f[m], t.G_yy[m], style, lw=0.9, label=seat_name)
            ok = t.coherence[m] >= coherence_min
            row[1].loglog(t.f[m], t.Ha[m], style, color="0.75", lw=0.6)
            (line,) = row[1].loglog(t.f[m], _masked(t.Ha[m], ok), style, lw=1.0,
                                    label=f"{seat_name} ({len(c.runs)} runs)")
            peak = coherent_peak(t, RESONANCE_HZ, coherence_min)
            if peak is not None:
                row[1].plot(*peak, "v", color=line.get_color(), ms=6)
                row[1].annotate(f"{peak[0]:.2f} Hz, Ha {peak[1]:.2f}", peak, textcoords="offset points",
                                xytext=(6, -12), fontsize=7, color=line.get_color())
        lo, hi = comparison.band
        row[1].axvline(lo, color="C3", lw=0.7, ls="--")
        row[1].axvline(hi, color="C3", lw=0.7, ls="--", label=f"comparison band {lo:g}-{hi:g} Hz (§5.3)")
        for ax in row:
            class_band(ax, exc, classes)
        row[0].set(ylabel="PSD [(m/s²)²/Hz]", title=f"{exc}: measured acceleration PSDs")
        row[1].set(ylabel="Ha [-]", title=f"{exc}: measured transmissibility (grey: γ² < {coherence_min:g})")
        decades(row[0])
        decades(row[1])
        _coherence_panel(row[2], parts, coherence_min, f"{exc}: coherence, platform → seat")
    for ax in axes[0]:  # the same curves in every row: one legend per column
        legend(ax, fontsize=7)
    for ax in axes.ravel():
        frequency_axis(ax)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    fig.suptitle(f"{title} (shaded: the input class's band)")
    _margins(fig)
    save(fig, path)


def figures(campaign: Campaign, conds: list[Condition] | None = None, coherence_min: float = COHERENCE_MIN
            ) -> list[tuple[str, str, Callable[[list[Condition], Path], None]]]:
    """(file name, caption, drawing) of every figure ``make validate`` draws for ``campaign``; given
    the conditions recorded, only the comparison's loads at which both of its seats were run."""
    ref, exc = campaign.reference, campaign.excitations
    tag = f"{ref.seat}_{ref.load:g}kg"
    out: list[tuple[str, str, Callable[[list[Condition], Path], None]]] = [
        (f"fig7_{tag}.png", f"Fig. 7: the {ref.seat} seat at {ref.load:g} kg, measured against simulated: PSDs, "
         "transmissibility (Ha and |H1| with its 95 % band, from the runs' pooled spectra; grey where the coherence "
         f"is below {coherence_min:g}) and coherence",
         lambda conds, path: fig7(conds, ref, exc, path, campaign.input_classes, coherence_min)),
        (f"time_series_{tag}.png", f"Time series, {EXCERPT_S[0]:g}-{EXCERPT_S[1]:g} s of each excitation's first run: "
         "seat acceleration and relative displacement, measured against simulated",
         lambda conds, path: time_series(conds, ref, exc, path))]
    cmp = campaign.comparison
    if cmp is not None:
        for k, load in enumerate(cmp.loads):
            if conds is not None and not all(any(c.seat == name and c.load == load for c in conds)
                                             for name in (cmp.baseline, cmp.candidate)):
                continue  # a condition not run gets no empty figure
            title = f"Fig. {15 + k}: {cmp.baseline} against {cmp.candidate}, {load:g} kg"

            def draw(conds, path, load=load, title=title):
                loads_figure(conds, cmp, exc, load, path, title, coherence_min, campaign.input_classes)

            out.append((f"fig{15 + k}_{load:g}kg.png", f"{title}: measured PSDs, transmissibility Ha (grey where the "
                        f"coherence is below {coherence_min:g}) and coherence", draw))
    return out


def draw_all(v, folder: Path) -> None:
    """Every figure of :func:`figures` for the validation ``v`` into ``folder``, in parallel
    (:func:`pipeline.plotting.draw_forked`)."""
    folder.mkdir(parents=True, exist_ok=True)
    figs = figures(v.campaign, v.conditions, v.limits.coherence_min)
    draw_forked([lambda draw=draw, name=name: draw(v.conditions, folder / name) for name, _caption, draw in figs])
