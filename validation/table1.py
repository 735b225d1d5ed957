"""The paper's Table 1 (conventional seat, 100 kg; §3.5) and our rows of it.

Table 1 of the paper, simulated and measured SEAT and peak-to-peak relative displacement ("maximum
relative displacement", DESIGN §Physics 9) and their relative errors |sim - meas| / meas.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass

from recordings.campaign import PAPER as PAPER_CAMPAIGN
from recordings.campaign import Reference
from validation.metrics import RunMean, run_mean
from validation.shaker import RunComparison

EXCITATIONS = ("WNP", "EM3", "EM6")  # Table 1's rows
SEAT, LOAD = PAPER_CAMPAIGN.reference.seat, PAPER_CAMPAIGN.reference.load  # Table 1's condition

# excitation: (SEAT simulated, travel simulated [mm], SEAT measured, travel measured [mm])
PAPER = {"WNP": (0.484, 71.0, 0.500, 68.0), "EM3": (0.766, 84.0, 0.789, 83.0), "EM6": (0.389, 10.0, 0.388, 11.0)}

COLUMNS = ("excitation", "seat_sim", "seat_meas", "disp_sim_mm", "disp_meas_mm", "seat_err_pct", "disp_err_pct",
           "paper_seat_sim", "paper_seat_meas", "paper_disp_sim_mm", "paper_disp_meas_mm")


@dataclass(frozen=True)
class Condition:
    """The runs of one seat, load and excitation, as ISO 10326-1 means over runs."""

    seat: str
    load: float
    excitation: str
    runs: tuple[RunComparison, ...]

    def mean(self, what: str, which: str) -> RunMean:
        """``what`` (a :class:`~validation.shaker.Quantities` field) of ``which`` ("measured" or
        "simulated") as the mean over the runs."""
        return run_mean([getattr(getattr(r, which), what) for r in self.runs])


def conditions(runs: list[RunComparison], reference: Reference = PAPER_CAMPAIGN.reference) -> list[Condition]:
    """The runs grouped by seat, load and excitation (ordered: seat, the reference load first, load,
    the paper's excitations first)."""
    groups: dict[tuple[str, float, str], list[RunComparison]] = {}
    for r in sorted(runs, key=lambda r: r.meta.run):
        groups.setdefault((r.meta.seat, r.meta.load_mass, r.meta.excitation), []).append(r)
    order = {e: k for k, e in enumerate(EXCITATIONS)}
    keys = sorted(groups, key=lambda k: (k[0], k[1] != reference.load, k[1], order.get(k[2], 99), k[2]))
    return [Condition(*k, tuple(groups[k])) for k in keys]


def of_reference(c: Condition, reference: Reference) -> bool:
    """Whether ``c`` is a condition of Table 1: the reference seat and load (any excitation recorded;
    the paper's figures stand beside the paper's three)."""
    return c.seat == reference.seat and c.load == reference.load


def rows(conds: list[Condition], reference: Reference = PAPER_CAMPAIGN.reference,
         paper: bool = False) -> list[dict[str, float | str]]:
    """Table 1's rows: the reference seat and load (the paper's: conventional, 100 kg), one per
    excitation the recordings hold; the paper's figures beside them only with ``paper`` (the
    paper's own campaign) and its reference condition."""
    paper = paper and (reference.seat, reference.load) == (SEAT, LOAD)
    out = []
    for c in conds:
        if not of_reference(c, reference):
            continue
        s_sim, s_meas = c.mean("seat", "simulated").mean, c.mean("seat", "measured").mean
        d_sim, d_meas = c.mean("travel", "simulated").mean * 1e3, c.mean("travel", "measured").mean * 1e3
        figures = PAPER.get(c.excitation, ("",) * 4) if paper else ("",) * 4  # empty: the paper has none
        out.append({"excitation": c.excitation, "seat_sim": s_sim, "seat_meas": s_meas,
                    "disp_sim_mm": d_sim, "disp_meas_mm": d_meas,
                    "seat_err_pct": 100 * abs(s_sim - s_meas) / s_meas,
                    "disp_err_pct": 100 * abs(d_sim - d_meas) / d_meas,
                    "paper_seat_sim": figures[0], "paper_seat_meas": figures[2],
                    "paper_disp_sim_mm": figures[1], "paper_disp_meas_mm": figures[3]})
    order = {e: k for k, e in enumerate(EXCITATIONS)}
    out.sort(key=lambda r: (order.get(str(r["excitation"]), len(order)), r["excitation"]))
    return out


def _cell(value: float | str, spec: str) -> str:
    """A Table 1 figure formatted, or an empty cell's dash."""
    return "–" if isinstance(value, str) else format(value, spec)


def rows_csv(table: list[dict[str, float | str]], columns) -> str:
    """Rows as CSV with ``columns``, numbers to 6 significant digits."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in table:
        w.writerow([r[c] if isinstance(r[c], str) else f"{r[c]:.6g}" for c in columns])
    return buf.getvalue()


def to_csv(table: list[dict[str, float | str]]) -> str:
    """Table 1's rows as CSV with :data:`COLUMNS`."""
    return rows_csv(table, COLUMNS)


def has_paper(table: list[dict[str, float | str]]) -> bool:
    """Whether the rows carry the paper's figures (the paper's own campaign)."""
    return any(not isinstance(r["paper_seat_sim"], str) for r in table)


def to_markdown(table: list[dict[str, float | str]]) -> str:
    """Table 1 as the paper lays it out, the paper's beside ours in the paper's own campaign."""
    paper = has_paper(table)
    lines = ["| excitation | SEAT sim | SEAT meas | travel sim [mm] | travel meas [mm] | SEAT error [%] | "
             "travel error [%] |" + (" paper: SEAT sim | SEAT meas | travel sim [mm] | travel meas [mm] |" if paper
                                     else ""),
             "|---|---|---|---|---|---|---|" + ("---|---|---|---|" if paper else "")]
    for r in table:
        name = str(r["excitation"]).replace("|", "\\|")  # a campaign's own excitation may hold one
        lines.append(f"| {name} | {r['seat_sim']:.3f} | {r['seat_meas']:.3f} | {r['disp_sim_mm']:.1f} | "
                     f"{r['disp_meas_mm']:.1f} | {r['seat_err_pct']:.1f} | {r['disp_err_pct']:.1f} |"
                     + (f" {_cell(r['paper_seat_sim'], '.3f')} | {_cell(r['paper_seat_meas'], '.3f')} | "
                        f"{_cell(r['paper_disp_sim_mm'], 'g')} | {_cell(r['paper_disp_meas_mm'], 'g')} |" if paper
                        else ""))
    return "\n".join(lines) + "\n"
