"""Figures of ``make optimise``: the paper's Figs. 9-14."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import seat
from optimisation import characteristics
from optimisation.design import BOUNDS, PAPER_OPTIMUM, to_unit
from optimisation.table2 import DURATION_S, EXCITATIONS, FS, LOAD
from recordings import excitation
from validation.metrics import psd, transmissibility


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    _plt().close(fig)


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
        ax[2].plot(dp / 1e5, m * 1e3, label=f"C = {c:g} L/(s bar)")
    ax[2].set(xlabel="p_as - p_add [bar]", ylabel="mass flow [g/s]", title="(c) throttle")
    for a in ax:
        a.legend(fontsize=8)
    _save(fig, path)


def fig10(o, path: Path) -> None:
    """Both criteria over V_add × C at the lowest, middle and highest δ_d of the grid."""
    plt = _plt()
    d = o.designs
    levels = np.unique(d["delta_d"])
    picks = [levels[0], levels[len(levels) // 2], levels[-1]]
    fig, ax = plt.subplots(2, 3, figsize=(15, 8))
    for col, dd in enumerate(picks):
        sub = d[np.isclose(d["delta_d"], dd)]
        V, C = np.unique(sub["V_add"]) * 1e3, np.unique(sub["C"]) * 1e8
        for row, (name, unit, scale) in enumerate((("rms_acc", "m/s²", 1.0), ("travel", "mm", 1e3))):
            Z = sub.sort_values(["V_add", "C"])[name].to_numpy().reshape(len(V), len(C)) * scale
            cs = ax[row, col].contourf(V, C, Z.T, levels=14)
            fig.colorbar(cs, ax=ax[row, col], label=f"{name} [{unit}]")
            ax[row, col].set(xlabel="V_add [L]", ylabel="C [L/(s bar)]", title=f"{name}, δ_d = {dd:.3g}")
    fig.suptitle("Fig. 10: the criteria over the grid of designs (simulated)")
    _save(fig, path)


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
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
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
        ax[k].clabel(cs, fontsize=7)
        ax[k].plot(o.compromise.x[i] * scale[i], o.compromise.x[j] * scale[j], "r*", ms=12)
        ax[k].plot(PAPER_OPTIMUM[i] * scale[i], PAPER_OPTIMUM[j] * scale[j], "gD")
        ax[k].set(xlabel=names[i], ylabel=names[j],
                  title=f"{names[k].split(' ')[0]} = {o.compromise.x[k] * scale[k]:.3g} (w = {w:.2f})")
    fig.suptitle("Fig. 12: objective (eq. 21) at the weight of maximum compromise; ★ ours, ◆ the paper's optimum")
    _save(fig, path)


def _runs(o):
    out = {}
    for exc in EXCITATIONS:
        acc = excitation.synthesise(exc, DURATION_S, FS, 1)
        out[exc] = (acc, seat.simulate(seat.conventional(), acc, FS, LOAD), seat.simulate(o.optimum, acc, FS, LOAD))
    return out


def fig13_14(o, path13: Path, path14: Path) -> None:
    plt = _plt()
    runs = _runs(o)
    fig, ax = plt.subplots(len(EXCITATIONS), 2, figsize=(12, 10))
    for row, (exc, (acc, conv, mod)) in zip(ax, runs.items(), strict=True):
        f, g_p = psd(acc, FS)
        m = (f >= 0.5) & (f <= 20)
        row[0].semilogy(f[m], g_p[m], "k:", lw=0.8, label="platform")
        for name, out, style in (("conventional", conv, "-"), ("modified (optimum)", mod, "--")):
            a = out["x_ddot"].to_numpy()
            row[0].semilogy(f[m], psd(a, FS)[1][m], style, lw=0.9, label=name)
            t = transmissibility(acc, a, FS)
            row[1].plot(t.f[m], t.Ha[m], style, lw=0.9, label=name)
        row[0].set(ylabel="PSD [(m/s²)²/Hz]", title=f"{exc}: seat acceleration PSD (simulated)")
        row[1].set(ylabel="Ha [-]", title=f"{exc}: transmissibility (simulated)")
        for a in row:
            a.legend(fontsize=8)
    for a in ax[-1]:
        a.set_xlabel("frequency [Hz]")
    fig.suptitle("Fig. 13: conventional against modified (the optimum), 100 kg")
    _save(fig, path13)
    fig, ax = plt.subplots(len(EXCITATIONS), 2, figsize=(12, 9))
    for row, (exc, (_acc, conv, mod)) in zip(ax, runs.items(), strict=True):
        t = conv.index.to_numpy()
        w = (t >= 60) & (t < 70)
        for name, out, style in (("conventional", conv, "-"), ("modified", mod, "--")):
            row[0].plot(t[w], out["x_ddot"].to_numpy()[w], style, lw=0.8, label=name)
            z = out["z"].to_numpy()
            row[1].plot(t[w], (z[w] - z.mean()) * 1e3, style, lw=0.8, label=name)
        row[0].set(ylabel="seat acceleration [m/s²]", title=exc)
        row[1].set(ylabel="relative displacement - mean [mm]")
        for a in row:
            a.legend(fontsize=8)
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    fig.suptitle("Fig. 14: simulated accelerations and relative displacements, 100 kg")
    _save(fig, path14)


def draw_all(o, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    fig9(o, folder / "fig9_characteristics.png")
    fig10(o, folder / "fig10_criteria.png")
    fig11(o, folder / "fig11_poly_optimal.png")
    fig12(o, folder / "fig12_contours.png")
    fig13_14(o, folder / "fig13_spectra.png", folder / "fig14_time_series.png")
