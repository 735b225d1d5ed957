"""The paper's Table 1 reproduced under the reconstructed choices, against issue 16's targets
(``make validate``; docs/paper.md §5).

The Appendix A conventional seat with the δ_d that Table 1 implies (the named seat
``conventional_paper_fit``) on the WNP that Table 1 implies (:func:`recordings.excitation.wnp`
"paper-fit") and on EM3 and EM6, :data:`~validation.paper_table1.CURRENT`'s realisations; beside
it, the project's first choices (flat WNP at 71 mm, Appendix A's δ_d), reported without a verdict.
A target the reconstruction misses for the cause docs/paper.md §5 states is a documented gap
(:data:`KNOWN_GAPS`): reported, not failed. A miss not listed there fails, and so does a listed gap
that closes (tests/test_paper.py), so that the list cannot go stale either way.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import seat
from recordings import excitation
from validation.checks import Check
from validation.paper_table1 import CURRENT, FIGURES, PAPER, Choices, Figure, figures

SEAT_TARGET = 0.02  # issue 16 item 5: Table 1's simulated SEAT within 2 %
TRAVEL_TARGET = 0.10  # and its travel within 10 %
TARGET_SOURCE = "issue 16 item 5 (docs/paper.md §5)"
RECONSTRUCTED_SEAT = "conventional_paper_fit"

# figure -> the cause docs/paper.md §5 gives, from `make paper`'s sensitivity table and spread
KNOWN_GAPS = {
    "EM3 SEAT": "no listed choice lowers EM3's SEAT by 5 % without lowering EM6's: δ_d 3.86 gives −4.0 % "
                "and EM6 −9.5 %, every other choice moves it 2.2 % or less, and conforming realisations "
                "spread it by 0.2 % (docs/paper.md §5)",
    "EM3 travel": "the paper prints one run, and single conforming runs spread EM3's travel over 68–88 mm "
                  "(σ 4.3 mm) about their mean: its 84 mm lies inside (docs/paper.md §5)",
    "EM6 travel": "the paper's 10 mm (printed to 1 mm) lies below the lowest of 30 conforming single runs "
                  "(10.6 mm); only readings or run lengths that also shorten WNP's and EM3's travel reach it "
                  "(docs/paper.md §5)",
}


def reconstructed() -> Choices:
    """The choices Table 1 implies: WNP "paper-fit" (δ_d is the named seat's)."""
    return replace(CURRENT, wnp=excitation.wnp("paper-fit"))


def limit_of(figure: str) -> float:
    return SEAT_TARGET if figure.endswith("SEAT") else TRAVEL_TARGET


@dataclass(frozen=True)
class Reproduction:
    """Table 1's six simulated figures under the reconstructed choices and the current ones."""

    reconstructed: dict[str, Figure]
    current: dict[str, Figure]


def reproduce() -> Reproduction:
    """Both sets of figures (two × 30 runs of 180 s)."""
    return Reproduction(figures(seat.named(RECONSTRUCTED_SEAT), reconstructed()),
                        figures(seat.conventional(), CURRENT))


def _show(figure: str, value: float) -> str:
    return f"{value * 1e3:.1f} mm" if figure.endswith("travel") else f"{value:.3f}"


def checks(r: Reproduction) -> list[Check]:
    """One check per figure under the reconstructed choices, one report per figure under the
    current ones."""
    out = []
    for k in FIGURES:
        value, paper, limit = r.reconstructed[k].mean, PAPER[k], limit_of(k)
        dep = value / paper - 1
        out.append(Check(f"Table 1 reproduced {k} (reconstructed choices)", abs(dep) <= limit,
                         f"{_show(k, value)} against the paper's {_show(k, paper)}, {dep:+.1%} (limit ±{limit:.0%})",
                         limit=f"±{limit:.0%}", source=TARGET_SOURCE, gap=KNOWN_GAPS.get(k, "")))
    for k in FIGURES:
        value, paper = r.current[k].mean, PAPER[k]
        out.append(Check(f"Table 1 {k} under the first choices (flat WNP, δ_d 3.1286)", None,
                         f"{_show(k, value)} against the paper's {_show(k, paper)}, {value / paper - 1:+.1%}"))
    return out


def assumptions() -> list[tuple[str, float, str, str]]:
    """(name, value, unit, source) of each reconstructed choice the reproduction uses."""
    src = "fitted to the paper's simulated Table 1 (docs/paper.md §3; make paper)"
    return [(f"WNP {k}", float(v), "Hz" if k.endswith("hz") else "m/s²", src)
            for k, v in excitation.WNP_PAPER_FIT.items()] + \
        [("conventional δ_d", seat.named(RECONSTRUCTED_SEAT).delta_d, "1", src)]
