"""The x–y plots of the Rerun files, drawn by matplotlib as images: the viewer plots series only
against a timeline, and its 2D views have no axes, so spectra and force–displacement loops go in
as PNGs with their axes, ticks and legends (the report's panels, :mod:`pipeline.validation_figures`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.plotting import frequency_axis, legend, plt
from pipeline.validation_figures import class_band, psd_panel, transmissibility_panel
from recordings.catalogue import CHANNELS
from recordings.excitation import CLASSES
from validation.limits import COHERENCE_MIN
from validation.metrics import Transmissibility

DPI = 100  # a viewer's image: about a screen's width
DISPLAY = {"m": ("mm", 1e3), "Pa": ("bar", 1e-5)}  # SI unit -> the unit drawn and its factor

# test kind -> (abscissa, ordinate) of its loop
LOOPS = {"friction": ("z", "F"), "buffers": ("z", "F"), "air_spring": ("h_as", "F"),
         "air_spring_relaxation": ("h_as", "F"), "damper": ("s_d", "F_d"), "geometry": ("z", "h_as")}


def _display(channel: str) -> tuple[str, float]:
    unit = CHANNELS[channel].unit if channel in CHANNELS else ""
    return DISPLAY.get(unit, (unit, 1.0))


def spectra(path: Path, title: str, seats: dict[str, tuple[Transmissibility, Transmissibility | None]],
            excitation: str) -> None:
    """For each seat (rows): the acceleration PSDs and the transmissibility, measured against
    simulated, from the runs' pooled spectra; Ha greyed where the coherence is below 0.8 (the
    report's rule); the input class's band shaded. Saved as the PNG ``path``."""
    fig, axes = plt().subplots(len(seats), 2, figsize=(10.0, 3.0 * len(seats)), squeeze=False)
    for row, (seat, (measured, simulated)) in zip(axes, seats.items(), strict=True):
        psd_panel(row[0], measured, simulated, f"{seat}: acceleration PSDs")
        transmissibility_panel(row[1], measured, simulated, COHERENCE_MIN, f"{seat}: transmissibility")
        for ax in row:
            class_band(ax, excitation, CLASSES)
            frequency_axis(ax)
    for ax in axes[0]:
        legend(ax, fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("frequency [Hz]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt().close(fig)


def loop(path: Path, title: str, kind: str, x: np.ndarray, y: np.ndarray) -> None:
    """The test's loop (:data:`LOOPS`): ``y`` against ``x`` in display units, with axes. Saved as ``path``."""
    x_name, y_name = LOOPS[kind]
    (x_unit, x_scale), (y_unit, y_scale) = _display(x_name), _display(y_name)
    fig, ax = plt().subplots(figsize=(5.5, 4.5))
    ax.plot(x * x_scale, y * y_scale, lw=0.6, color="C0")
    ax.set(xlabel=f"{x_name} [{x_unit}]", ylabel=f"{y_name} [{y_unit}]", title=title)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt().close(fig)
