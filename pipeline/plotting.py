"""What every figure of the pipeline shares: matplotlib without a display, the files a figure is
saved as (PNG at :data:`DPI` and SVG beside it), log axes limited to the decades that carry data,
legends only where something was drawn."""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from seat.parallel import workers

DPI = 200  # PNG resolution (issue 15: fit to publish)
DECADES = 6  # a log axis shows this many decades below its largest value (a PSD's floor is noise)


def plt():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    matplotlib.rcParams["svg.fonttype"] = "none"  # text as text in an SVG: selectable, and 10x faster than paths
    import matplotlib.pyplot as pyplot

    return pyplot


DENSE = 2000  # points above which a line is rasterised inside the SVG (at DPI; axes and text stay vector)


def save(fig, path: Path) -> None:
    """``fig`` as ``path`` (a .png at :data:`DPI`) and as the same name with .svg; then closed. In the
    SVG a line of more than :data:`DENSE` points is embedded as an image: a recording's 10⁵ samples
    as vector dots would make a file of tens of MB that a browser draws for seconds."""
    path = Path(path)
    fig.savefig(path, dpi=DPI)
    for ax in fig.axes:
        for line in ax.get_lines():
            if len(line.get_xdata()) > DENSE:
                line.set_rasterized(True)
        for collection in ax.collections:
            paths = collection.get_paths()
            if sum(len(p.vertices) for p in paths) > DENSE:
                collection.set_rasterized(True)
    fig.savefig(path.with_suffix(".svg"), dpi=DPI)
    plt().close(fig)


def decades(ax) -> None:
    """Limit a log y axis to DECADES below its top: a floor near 0 would draw tens of empty decades
    and cost matplotlib seconds of tick layout."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, NullLocator

    low, high = ax.get_ylim()
    if high <= 0:
        return
    low = max(low, high / 10**DECADES)
    ax.set_ylim(low, high)
    span = high / low
    if span <= 100:  # within two decades the decades alone leave the axis unread: 2 and 5 labelled too
        ax.yaxis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
    else:  # decades labelled, the minor ticks not (mathtext is slow); past three decades none at all
        ax.yaxis.set_minor_formatter(NullFormatter())
        if span > 1e3:
            ax.yaxis.set_minor_locator(NullLocator())


FREQUENCY_TICKS = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0)  # Hz, labelled on a log frequency axis


def frequency_axis(ax) -> None:
    """A log frequency axis labelled at 0.5, 1, 2, 5, 10, 20 Hz in plain numbers (not 10ⁿ)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter

    ax.set_xscale("log")
    ax.xaxis.set_major_locator(FixedLocator(FREQUENCY_TICKS))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def legend(ax, **kw) -> None:
    """A legend where the axes drew something to label (a condition not run draws nothing)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=kw.pop("fontsize", 8), **kw)


_PENDING: list[Callable[[], None]] = []  # the drawings the forked processes run, by index


def _draw_one(k: int) -> None:
    _PENDING[k]()


def draw_forked(drawings: list[Callable[[], None]]) -> None:
    """Run each drawing (a figure made and saved), one process per drawing on the cores there are:
    matplotlib draws in one thread, and forked children share the parent's arrays without copying
    or pickling them. Serial where fork is not available or there is one core, and after a child
    was killed (out of memory)."""
    global _PENDING
    n = min(workers(), len(drawings))
    if n < 2 or "fork" not in multiprocessing.get_all_start_methods():
        for draw in drawings:
            draw()
        return
    _PENDING = list(drawings)
    try:
        with ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("fork")) as pool:
            list(pool.map(_draw_one, range(len(drawings))))
    except BrokenProcessPool:
        for draw in drawings:
            draw()
    finally:
        _PENDING = []
