"""Figures of ``make optimise``: the paper's Figs. 9-14."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import seat
from optimisation import characteristics, pareto
from optimisation.design import BOUNDS, PAPER_OPTIMUM, to_unit
from optimisation.table2 import DURATION_S, EXCITATIONS, FS, LOAD, conventional_of
from pipeline.plotting import decades, draw_forked, frequency_axis, plt, save
from recordings import excitation
from validation.metrics import psd, transmissibility


def _plt():
    return plt()


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    save(fig, path)


def fig9(o, path: Path) -> None:
    plt = _plt()
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    for v, (z, F) in characteristics.air_spring_force(o.base).items():
        ax[0].plot(z * 1e3, F, label=f"V_add = {v:g} L")
    ax[0].set(xlabel="z - ride height [mm]", ylabel="air-spring force F_as [N]", title="(a) at 0.16 mm/s")
    for d, (v, F) in characteristics.damper_forces(o.base).items():
        ax[1].plot(v, F, label=f"δ_d = {d:g}")
    ax[1].set(xlabel="relative velocity [m/s]", ylabel="damper force F_d [N]", title="(b) 3.2 Hz, ±25 mm")
    for c, (dp, m) in characteristics.throttle_flows(o.base).items():
        ax[2].plot(dp / 1e5, -m * 1e3, label=f"C = {c:g} L/(s bar)")  # into the reservoir, as identification draws it
    ax[2].set(xlabel="p_as - p_add [bar]", ylabel="mass flow into the reservoir [g/s]",
              title=f"(c) throttle, p_as = {characteristics.FIG9C_P_AS / 1e5:g} bar")
    for a in ax:
        a.legend(fontsize=8)
    _save(fig, path)


LABELS = {"V_add": ("reservoir volume V_add [L]", 1e3), "C": ("throttle conductance C [L/(s bar)]", 1e8),
          "delta_d": ("damper reduction ratio δ_d [-]", 1.0)}
SYMBOLS = {"V_add": ("V_add", "L"), "C": ("C", "L/(s bar)"), "delta_d": ("δ_d", "")}
CRITERIA = (("rms_acc", "r.m.s. seat acceleration [m/s²]", 1.0), ("travel", "peak-to-peak travel [mm]", 1e3))


def fig10(o, path: Path) -> None:
    """Both criteria over each pair of design variables (V_add–C, δ_d–C, δ_d–V_add, as the paper's
    Fig. 10), the third at the grid value nearest the optimum; one colour scale per criterion."""
    d = o.designs
    fig, ax = _plt().subplots(2, 3, figsize=(15, 8.5), layout="constrained")
    pairs = (("V_add", "C", "delta_d"), ("delta_d", "C", "V_add"), ("delta_d", "V_add", "C"))
    for row, (name, label, scale) in enumerate(CRITERIA):
        values = d[name].to_numpy() * scale
        levels = np.linspace(values.min(), values.max(), 15)
        for col, (i, j, k) in enumerate(pairs):
            grid_k = np.unique(d[k])
            fixed = grid_k[np.argmin(np.abs(grid_k - getattr(o.optimum, k)))]
            sub = d[np.isclose(d[k], fixed, rtol=1e-9, atol=0.0)].sort_values([i, j])
            X, Y = np.unique(sub[i]) * LABELS[i][1], np.unique(sub[j]) * LABELS[j][1]
            Z = sub[name].to_numpy().reshape(len(X), len(Y)) * scale
            cs = ax[row, col].contourf(X, Y, Z.T, levels=levels)
            ax[row, col].plot(getattr(o.optimum, i) * LABELS[i][1], getattr(o.optimum, j) * LABELS[j][1], "r*",
                              ms=11, clip_on=False, zorder=5)
            ax[row, col].set(xlabel=LABELS[i][0], ylabel=LABELS[j][0],
                             title=f"{SYMBOLS[k][0]} = {fixed * LABELS[k][1]:.3g} {SYMBOLS[k][1]}".strip())
        fig.colorbar(cs, ax=ax[row, :], label=label, shrink=0.9)
    fig.suptitle("Fig. 10: the criteria over the grid of designs (simulated); ★ the optimum")
    save(fig, path)


def _label_weights(ax, points: list[tuple[float, float, float]], spacing: float = 0.05) -> None:
    """Label each poly-optimal point with its weight, skipping one that would sit within ``spacing``
    (a fraction of the axes' span) of a point already labelled: several weights share an optimum."""
    xs, ys = [p[1] for p in points], [p[2] for p in points]
    span_x, span_y = (max(xs) - min(xs)) or 1.0, (max(ys) - min(ys)) or 1.0
    placed: list[tuple[float, float]] = []
    for w, x, y in points:
        if all(math.hypot((x - a) / span_x, (y - b) / span_y) > spacing for a, b in placed):
            ax.annotate(f"w = {w:.2f}", (x, y), textcoords="offset points", xytext=(5, 4), fontsize=7)
            placed.append((x, y))


def fig11(o, path: Path) -> None:
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(13, 5))
    d = o.designs
    ax[0].plot(d["rms_acc"], d["travel"] * 1e3, ".", color="0.75", ms=3, label="grid designs (simulated)")
    front = d[o.front].sort_values("rms_acc")
    ax[0].plot(front["rms_acc"], front["travel"] * 1e3, "k-", lw=1, label="Pareto front of the grid")
    ax[0].plot([p.f1 for p in o.poly_optimal], [p.f2 * 1e3 for p in o.poly_optimal], "o", mfc="none",
               label="poly-optimal (surfaces)")
    ax[0].plot(o.poly_simulated[:, 0], o.poly_simulated[:, 1] * 1e3, "x", label="poly-optimal (simulated)")
    _label_weights(ax[0], [(p.w, p.f1, p.f2 * 1e3) for p in o.poly_optimal])
    ax[0].plot(o.compromise_simulated[0], o.compromise_simulated[1] * 1e3, "r*", ms=12,
               label=f"maximum compromise w = {o.compromise.w:.2f}")
    ax[0].plot(o.paper_simulated[0], o.paper_simulated[1] * 1e3, "gD", label="paper's optimum (simulated)")
    ax[0].set(xlabel="r.m.s. seat acceleration [m/s²] (eq. 22)", ylabel="peak-to-peak travel [mm] (eq. 23)",
              title="(a) poly-optimal points")
    ax[0].legend(fontsize=8)
    ax[1].plot([p.w for p in o.poly_optimal], [p.value for p in o.poly_optimal], "o-")
    ax[1].axvline(o.compromise.w, color="r", lw=0.8)
    ax[1].set(xlabel="weight w (eq. 21)", ylabel="best objective value", title="(b) objective at the optimum")
    _save(fig, path)


def fig12(o, path: Path) -> None:
    """The objective at the compromise weight over each pair of variables, the third at the optimum."""
    plt = _plt()
    w, acc, travel, sc = o.compromise.w, o.surfaces["rms_acc"], o.surfaces["travel"], o.scaling
    u_opt = to_unit(o.compromise.x)
    fig, ax = plt.subplots(1, 3, figsize=(15, 5))
    names = ("V_add [L]", "C [L/(s bar)]", "δ_d")
    scale = (1e3, 1e8, 1.0)
    g = np.linspace(-1, 1, 61)
    for k, (i, j) in enumerate(((1, 2), (0, 2), (0, 1))):  # the fixed variable is k
        U = np.tile(u_opt, (g.size * g.size, 1))
        A, B = np.meshgrid(g, g, indexing="ij")
        U[:, i], U[:, j] = A.ravel(), B.ravel()
        F = (w * sc.u1(acc.at_unit(U)) + (1 - w) * sc.u2(travel.at_unit(U))).reshape(g.size, g.size)
        xi = (BOUNDS[i, 0] + (g + 1) / 2 * (BOUNDS[i, 1] - BOUNDS[i, 0])) * scale[i]
        xj = (BOUNDS[j, 0] + (g + 1) / 2 * (BOUNDS[j, 1] - BOUNDS[j, 0])) * scale[j]
        cs = ax[k].contour(xi, xj, F.T, levels=15)
        ax[k].clabel(cs, cs.levels[::3], fontsize=7, inline_spacing=2)
        ax[k].plot(o.compromise.x[i] * scale[i], o.compromise.x[j] * scale[j], "r*", ms=12, clip_on=False, zorder=5,
                   label="ours")
        ax[k].plot(PAPER_OPTIMUM[i] * scale[i], PAPER_OPTIMUM[j] * scale[j], "gD", clip_on=False, zorder=5,
                   label="the paper's")
        ax[k].margins(0.04)
        ax[k].set(xlabel=names[i], ylabel=names[j],
                  title=f"{names[k].split(' ')[0]} = {o.compromise.x[k] * scale[k]:.3g} (w = {w:.2f})")
    ax[0].legend(fontsize=8, loc="upper left")
    fig.suptitle("Fig. 12: objective (eq. 21) at the weight of maximum compromise; ★ ours, ◆ the paper's optimum")
    _save(fig, path)


def _runs(o):
    out = {}
    for exc in EXCITATIONS:
        acc = excitation.synthesise(o.settings.wnp if exc == "WNP" else exc, DURATION_S, FS, 1)
        out[exc] = (acc, seat.simulate(conventional_of(o.base), acc, FS, LOAD), seat.simulate(o.optimum, acc, FS, LOAD))
    return out


def fig13_14(o, path13: Path, path14: Path) -> None:
    plt = _plt()
    runs = _runs(o)
    fig, ax = plt.subplots(len(EXCITATIONS), 2, figsize=(12, 10))
    for row, (exc, (acc, conv, mod)) in zip(ax, runs.items(), strict=True):
        f, g_p = psd(acc, FS)
        m = (f >= 0.5) & (f <= 20)
        row[0].loglog(f[m], g_p[m], "k:", lw=0.8, label="platform")
        for name, out, style in (("conventional", conv, "-"), ("modified (optimum)", mod, "--")):
            a = out["x_ddot"].to_numpy()
            row[0].loglog(f[m], psd(a, FS)[1][m], style, lw=0.9, label=name)
            t = transmissibility(acc, a, FS)
            row[1].loglog(t.f[m], t.Ha[m], style, lw=0.9, label=name)
        for a in row:
            decades(a)
            frequency_axis(a)
        band = excitation.CLASSES[exc].band
        for a in row:
            a.axvspan(*band, color="0.95", zorder=0, label=f"input band {band[0]:g}-{band[1]:g} Hz")
        row[0].set(ylabel="PSD [(m/s²)²/Hz]", title=f"{exc}: seat acceleration PSD (simulated)")
        row[1].set(ylabel="Ha [-]", title=f"{exc}: transmissibility (simulated)")
        for a in row:
            a.legend(fontsize=8)
    for a in ax[-1]:
        a.set_xlabel("frequency [Hz]")
    fig.suptitle("Fig. 13: conventional against modified (the optimum), 100 kg")
    _save(fig, path13)
    fig, ax = plt.subplots(len(EXCITATIONS), 2, figsize=(12, 9))
    for row, (exc, (acc, conv, mod)) in zip(ax, runs.items(), strict=True):
        t = conv.index.to_numpy()
        w = (t >= 60) & (t < 70)
        row[0].plot(t[w], acc[w], "k:", lw=0.6, label="platform")
        for name, out, style in (("conventional", conv, "-"), ("modified", mod, "--")):
            row[0].plot(t[w], out["x_ddot"].to_numpy()[w], style, lw=0.8, label=name)
            z = out["z"].to_numpy()
            row[1].plot(t[w], (z[w] - z.mean()) * 1e3, style, lw=0.8, label=name)
        row[0].set(ylabel="acceleration [m/s²]", title=exc)
        row[1].set(ylabel="relative displacement - mean [mm]")
        for a in row:
            a.legend(fontsize=8)
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    fig.suptitle("Fig. 14: platform and simulated seat accelerations, relative displacements, 100 kg")
    _save(fig, path14)


def lq_limit(o, path: Path) -> None:
    """Each input of ``o.limits`` in a column: above, the Wk-weighted r.m.s. acceleration against
    the r.m.s. travel (eq. 1's two terms); below, SEAT against eq. 23's peak-to-peak travel. On
    the sweep's input (WNP) its passive designs and their non-dominated set in those axes; on every
    input the conventional seat, the optimum and the LQ front."""
    plt = _plt()
    n = max(1, len(o.limits))
    fig, axes = plt.subplots(2, n, figsize=(6.5 * n, 9.0), squeeze=False)
    for col, L in enumerate(o.limits):
        top, bottom = axes[0, col], axes[1, col]
        q = sorted(L.front, key=lambda p: p.rms_travel)
        panels = ((top, "rms_travel", "a_w", [p.rms_travel for p in q], [p.a_w for p in q], "covariance"),
                  (bottom, "travel", "seat", [p.travel for p in q], [p.seat for p in q], "simulated on the record"))
        for ax, x_name, y_name, x_lq, y_lq, how in panels:
            if L.excitation == o.settings.wnp.name:
                d = o.designs
                ax.plot(d[x_name] * 1e3, d[y_name], ".", color="0.75", ms=3, label="passive designs of the sweep")
                best = d.iloc[pareto.non_dominated(d[[x_name, y_name]].to_numpy())].sort_values(x_name)
                ax.plot(best[x_name] * 1e3, best[y_name], "k-", lw=1, label="their front")
            ax.plot(np.array(x_lq) * 1e3, y_lq, "C0-o", ms=3, lw=1.2, label=f"LQ limit of eq. 1 with Wk ({how})")
            ax.plot(getattr(L.conventional, x_name) * 1e3, getattr(L.conventional, y_name), "ks",
                    label="conventional seat")
            ax.plot(getattr(L.optimum, x_name) * 1e3, getattr(L.optimum, y_name), "r*", ms=12, label="optimum")
            right = 1.25 * max(getattr(L.conventional, x_name), getattr(L.optimum, x_name)) * 1e3
            ax.set_xlim(0, right)
            ax.set_ylim(bottom=0)  # the top from the data
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, loc="best")
        top.set(xlabel="r.m.s. travel [mm]", ylabel="Wk-weighted r.m.s. acceleration [m/s²]", title=L.excitation)
        bottom.set(xlabel="peak-to-peak travel [mm] (eq. 23)", ylabel="SEAT (Wk)")
        if np.isfinite(L.lq_seat):
            bottom.plot([L.optimum.travel * 1e3] * 2, [L.lq_seat, L.optimum.seat], "r:", lw=1)
            taken = f"; the optimum takes {L.share:.0%} of the gain" if np.isfinite(L.share) else ""
            bottom.annotate(f"limit {L.lq_seat:.3f}{taken}",
                            (L.optimum.travel * 1e3, L.lq_seat), textcoords="offset points", xytext=(-6, 4),
                            ha="right", fontsize=8)
    _save(fig, path)


def draw_all(o, folder: Path) -> None:
    """Figs. 9-14 and the LQ limit's into ``folder``, in parallel (:func:`pipeline.plotting.draw_forked`)."""
    folder.mkdir(parents=True, exist_ok=True)
    draw_forked([lambda: fig9(o, folder / "fig9_characteristics.png"),
                 lambda: fig10(o, folder / "fig10_criteria.png"),
                 lambda: fig11(o, folder / "fig11_poly_optimal.png"),
                 lambda: fig12(o, folder / "fig12_contours.png"),
                 lambda: fig13_14(o, folder / "fig13_spectra.png", folder / "fig14_time_series.png"),
                 *([lambda: lq_limit(o, folder / "lq_limit.png")] if o.limits else [])])
