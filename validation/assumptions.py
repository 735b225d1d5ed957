"""The assumptions behind a validation: the seat's values the identification did not determine,
which the simulation still uses, each with the sensitivity of SEAT and travel to it (issue 12,
item 8).

An identified parameter file lists in ``[not_identified]`` every value it did not identify, with
its source: Appendix A (the reservoir's V_add and α_add, the wall surfaces, m_s, T_w, p0) or the
starting set, for a parameter a campaign's recordings could not determine (α_as without the
relaxation test, C and b without the throttle test, the friction's loop at a lab's noise). Each
is moved by +10 % and Table 1's conditions are simulated again, one run per condition: what a user
then reads is which assumption the figures hang on. Physical constants, the standard conditions
of ISO 6358, the model's laminar-flow choice and the load (a condition, not an assumption) are
not listed.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import seat
from seat.parallel import thread_map
from seat.parameters import UNITS
from validation.metrics import peak_to_peak, weighted_rms
from validation.shaker import seat_for, simulate_run
from validation.table1 import Condition

STEP = 0.10  # each assumption moved by +10 %
# the load, constants, standards, the model's own terms (m_sh, d_p: 0 is the paper's model, a move
# of +10 % of it none; the refinement sets them from the shaker runs)
NOT_ASSUMPTIONS = ("m", "g", "kappa", "R", "rho_norm", "T_norm", "r_lam", "m_sh", "d_p")


@dataclass(frozen=True)
class Assumption:
    """A value the simulation uses that the recordings did not determine."""

    name: str
    value: float  # SI
    source: str
    # condition label (seat, load, excitation) -> relative change of (SEAT, travel) when the value is moved by STEP
    effect: dict[str, tuple[float, float]]

    @property
    def origin(self) -> str:
        """Where the value comes from, in a few words (the source up to its explanation)."""
        return self.source.split(":")[0]

    @property
    def largest(self) -> float:
        """The largest relative change of SEAT or travel over the conditions."""
        return max((max(abs(s), abs(d)) for s, d in self.effect.values()), default=0.0)

    def line(self) -> str:
        moves = "; ".join(f"{label}: SEAT {s:+.2%}, travel {d:+.2%}" for label, (s, d) in self.effect.items())
        return (f"{self.name} = {self.value:.6g} {UNITS[self.name]} ({self.origin}); +{STEP:.0%} moves "
                f"{moves or 'nothing simulated'}")


def assumed(parameters: Path) -> dict[str, str]:
    """Name -> source of the values ``parameters`` did not identify that the simulation uses (empty
    for a parameter file that does not say which it identified)."""
    table = tomllib.loads(parameters.read_text(encoding="utf-8")).get("not_identified", {})
    return {k: str(v.get("source", "")) for k, v in table.items()
            if k not in NOT_ASSUMPTIONS and k in UNITS and isinstance(v, dict)}


def _label(c: Condition) -> str:
    return f"{c.seat} {c.load:g} kg {c.excitation}"


def sensitivities(p: seat.SeatParameters, parameters: Path, conds: list[Condition],
                  refined: Iterable[str] = ()) -> list[Assumption]:
    """Each assumption with the change of SEAT and travel on the first run of each of ``conds``
    when it is moved by STEP, largest first; ``refined`` values (set by the refinement on the
    shaker runs) are no longer assumptions and are left out."""
    runs = [(c, c.runs[0]) for c in conds if c.runs]

    def response(q: seat.SeatParameters) -> dict[str, tuple[float, float]]:
        """SEAT and travel of ``q`` on each condition's first run."""
        out = {}
        for c, r in runs:
            a_sim, z_sim = simulate_run(seat_for(q, r.meta), r.signals["a_platform"], r.meta.sample_rate, c.load)
            out[_label(c)] = (weighted_rms(a_sim, r.meta.sample_rate) / r.measured.a_w_platform, peak_to_peak(z_sim))
        return out

    moved: dict[str, tuple[float, str, seat.SeatParameters]] = {}
    for name, source in assumed(parameters).items():
        if name in refined:
            continue
        value = float(getattr(p, name))
        try:
            moved[name] = (value, source, p.replace(**{name: value * (1 + STEP)}))
        except seat.ParameterError:
            continue  # moved out of the admissible set: no sensitivity to report
    base, *responses = thread_map(response, [p] + [q for _, _, q in moved.values()])
    out = []
    for (name, (value, source, _q)), res in zip(moved.items(), responses, strict=True):
        effect = {k: (s / base[k][0] - 1, d / base[k][1] - 1) for k, (s, d) in res.items()}
        out.append(Assumption(name, value, source, effect))
    return sorted(out, key=lambda a: -a.largest)
