"""``report.html`` and ``summary.json`` of a campaign: one self-contained page (figures inline as
data URIs, styles inline, no script and no external request) and the same content machine-readable.

``make validate`` writes them beside its output folder (``out/report.html``, ``out/summary.json``
for ``out/validation``) from the validation's ``summary.json``; ``make optimise`` writes them again
with its section added when a validation's summary is there. The page is rendered by Jinja2 from
``templates/report.html.j2`` with autoescaping, so every text from a recording, a file name or a
user's limits file is escaped.
"""

from __future__ import annotations

import base64
import math
import os
from dataclasses import replace
from pathlib import Path

from jinja2 import Environment, FileSystemLoader, StrictUndefined, select_autoescape

from pipeline import summary as S

TEMPLATES = Path(__file__).with_name("templates")
REPORT, SUMMARY = "report.html", "summary.json"


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{x:+.2%}"


def _num(x: object) -> str:
    if isinstance(x, float):
        return f"{x:.4g}" if math.isfinite(x) else "–"
    return "–" if x is None else str(x)


TABLE2_LABELS = {  # optimisation/table2.COLUMNS as a reader reads them
    "excitation": "excitation", "seat_conv": "SEAT conv.", "seat_mod": "SEAT optimum",
    "disp_conv_mm": "travel conv. [mm]", "disp_mod_mm": "travel optimum [mm]", "seat_gain_pct": "SEAT gain [%]",
    "disp_gain_pct": "travel gain [%]",
    "paper_seat_conv": "paper: SEAT conv.", "paper_seat_mod": "paper: SEAT mod.",
    "paper_disp_conv_mm": "paper: travel conv. [mm]", "paper_disp_mod_mm": "paper: travel mod. [mm]",
    "paper_seat_gain_pct": "paper's printed SEAT gain [%]", "paper_disp_gain_pct": "paper's printed travel gain [%]",
    "paper_implied_seat_gain_pct": "SEAT gain the paper's values imply [%]",
    "paper_implied_disp_gain_pct": "travel gain the paper's values imply [%]"}


def _inline(folder: Path, figures: list[S.Figure]) -> list[dict[str, str]]:
    """Each figure's PNG as a data URI; a figure whose file is missing is shown as its caption and
    the words "figure missing"."""
    out = []
    for f in figures:
        path = folder / f.file
        if path.is_file():
            data = base64.b64encode(path.read_bytes()).decode("ascii")
            out.append({"src": f"data:image/png;base64,{data}", "caption": f.caption, "file": f.file})
        else:
            out.append({"src": None, "caption": f.caption, "file": f.file})
    return out


def render(s: S.Summary, folder: Path, optimisation_folder: Path | None = None) -> str:
    """The HTML page of ``s``, its figures read relative to ``folder`` (the optimisation's
    relative to ``optimisation_folder``)."""
    env = Environment(loader=FileSystemLoader(TEMPLATES), autoescape=select_autoescape(["html", "j2"]),
                      undefined=StrictUndefined, trim_blocks=False, lstrip_blocks=False)
    optimisation_figures = []
    if s.optimisation and optimisation_folder is not None:
        optimisation_figures = _inline(optimisation_folder, [S.Figure(**f) for f in s.optimisation["figures"]])
    return env.get_template("report.html.j2").render(s=s, figures=_inline(folder, s.figures), pct=_pct, num=_num,
                                                     optimisation_figures=optimisation_figures,
                                                     table2_label=lambda k: TABLE2_LABELS.get(k, k))


def _replace(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all; an earlier file kept as ``<stem>.previous<suffix>``."""
    tmp = path.with_name(f".{path.name}.partial")
    tmp.write_text(text, encoding="utf-8")
    if path.exists():
        os.replace(path, path.with_name(f"{path.stem}.previous{path.suffix}"))
    os.replace(tmp, path)


def publish(validation: Path, optimisation: Path | None = None, target: Path | None = None) -> Path:
    """``report.html`` and ``summary.json`` in ``target`` (default: ``validation``'s parent) from the
    validation folder's ``summary.json`` and, when given and there, the optimisation folder's."""
    target = target or validation.parent
    s = S.read(validation / SUMMARY)
    if optimisation is not None and (optimisation / SUMMARY).is_file():
        s = replace(s, optimisation=S.read_optimisation(optimisation / SUMMARY))
    rel = os.path.relpath(validation, target)
    s_top = replace(s, figures=[S.Figure(os.path.normpath(os.path.join(rel, f.file)), f.caption) for f in s.figures])
    if s.optimisation is not None and optimisation is not None:
        orel = os.path.relpath(optimisation, target)
        s_top = replace(s_top, optimisation=s.optimisation | {
            "figures": [{"file": os.path.normpath(os.path.join(orel, f["file"])), "caption": f["caption"]}
                        for f in s.optimisation["figures"]]})
    _replace(target / SUMMARY, S.to_json(s_top))
    _replace(target / REPORT, render(s_top, target, target))
    return target / REPORT
