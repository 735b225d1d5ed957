"""Table 2 (§5.2): the conventional seat against the modified one at the chosen optimum, for WNP,
EM3 and EM6 at 100 kg: SEAT, peak-to-peak relative displacement and the improvements, beside
the paper's values and the improvements its own values imply (its printed EM3 9 % does not
follow from 0.766 → 0.622, which is 18.8 %; DESIGN §Physics 7)."""

from __future__ import annotations

import numpy as np

import seat
from recordings import excitation
from recordings.excitation import InputClass
from validation.metrics import peak_to_peak, seat_factor

EXCITATIONS = ("WNP", "EM3", "EM6")
SEEDS = (1, 2, 3)  # realisations, as the three runs of ISO 10326-1
DURATION_S, FS, LOAD = 180.0, 1000.0, 100.0
# excitation: (SEAT conv, travel conv [mm], SEAT mod, travel mod [mm], printed improvements SEAT, travel [%])
PAPER = {"WNP": (0.484, 71.0, 0.431, 67.0, 11.0, 6.0), "EM3": (0.766, 84.0, 0.622, 78.0, 9.0, 7.0),
         "EM6": (0.389, 10.0, 0.374, 10.0, 4.0, 0.0)}
COLUMNS = ("excitation", "seat_conv", "seat_mod", "disp_conv_mm", "disp_mod_mm", "seat_gain_pct", "disp_gain_pct",
           "paper_seat_conv", "paper_seat_mod", "paper_disp_conv_mm", "paper_disp_mod_mm", "paper_seat_gain_pct",
           "paper_disp_gain_pct", "paper_implied_seat_gain_pct", "paper_implied_disp_gain_pct")


def gain(before: float, after: float) -> float:
    """Improvement [%]: the reduction relative to the conventional seat."""
    return 100.0 * (before - after) / before


def conventional_of(base: seat.SeatParameters) -> seat.SeatParameters:
    """The conventional seat Table 2 compares against: ``base`` without its reservoir and throttle
    (its own damper and δ_d; for Appendix A, the named ``conventional`` seat)."""
    return base.replace(reservoir=False, name=f"{base.name} without reservoir")


def simulated(p: seat.SeatParameters, exc: str, wnp: InputClass | None = None) -> tuple[float, float]:
    """Mean SEAT and travel [m] of seat ``p`` over SEEDS realisations of ``exc`` (WNP as ``wnp``,
    default :func:`recordings.excitation.wnp`)."""
    cls = (wnp or excitation.wnp()) if exc == "WNP" else excitation.input_class(exc)
    s, d = [], []
    for seed in SEEDS:
        acc = excitation.synthesise(cls, DURATION_S, FS, seed)
        out = seat.simulate(p, acc, FS, LOAD)
        s.append(seat_factor(acc, out["x_ddot"].to_numpy(), FS))
        d.append(peak_to_peak(out["z"]))
    return float(np.mean(s)), float(np.mean(d))


def rows(conventional: seat.SeatParameters, modified: seat.SeatParameters,
         wnp: InputClass | None = None) -> list[dict[str, float | str]]:
    """Table 2's rows: ``conventional`` against ``modified`` (WNP as ``wnp``)."""
    out = []
    for exc in EXCITATIONS:
        (s_c, d_c), (s_m, d_m) = simulated(conventional, exc, wnp), simulated(modified, exc, wnp)
        pc = PAPER[exc]
        out.append({"excitation": exc, "seat_conv": s_c, "seat_mod": s_m, "disp_conv_mm": d_c * 1e3,
                    "disp_mod_mm": d_m * 1e3, "seat_gain_pct": gain(s_c, s_m), "disp_gain_pct": gain(d_c, d_m),
                    "paper_seat_conv": pc[0], "paper_seat_mod": pc[2], "paper_disp_conv_mm": pc[1],
                    "paper_disp_mod_mm": pc[3], "paper_seat_gain_pct": pc[4], "paper_disp_gain_pct": pc[5],
                    "paper_implied_seat_gain_pct": gain(pc[0], pc[2]),
                    "paper_implied_disp_gain_pct": gain(pc[1], pc[3])})
    return out
