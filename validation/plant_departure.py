"""How far a virtual plant's unmodelled effects take its measurement from the model (docs/paper.md
§6, issue 16 item 8).

The plant (the rig's effects: shear inertia, pivot damping, guide mounts) and the model, both with
the same seat values, are driven by the same synthesised inputs; the departure of the plant's
Table 1 figures from the model's is the effects' signature, beside the paper's own measured
against simulated Table 1. Sensor effects are left out: they are the rig's, not the seat's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import seat
from recordings import excitation
from recordings.virtual_rig import RigConfig, with_guide_bushing
from seat.parallel import thread_map
from validation.paper_table1 import CURRENT, EXCITATIONS, FIGURES, FS, LOAD, Choices, seat_of, travel_of
from validation.table1 import PAPER as TABLE1

# the paper's measured against simulated Table 1 (measured / simulated − 1)
PAPER_DEPARTURE = {f"{e} {q}": TABLE1[e][2 + j] / TABLE1[e][j] - 1 for e in EXCITATIONS
                   for j, q in enumerate(("SEAT", "travel"))}
# the same with each printed figure anywhere within its last digit (SEAT to 0.001, travel to 1 mm)
PRINTED_HALF_STEP = {"SEAT": 0.0005, "travel": 0.5}


def paper_departure_range(figure: str) -> tuple[float, float]:
    """The paper's departure for ``figure`` as its printed figures' rounding allows it."""
    exc, what = figure.split()
    sim, meas = (TABLE1[exc][0], TABLE1[exc][2]) if what == "SEAT" else (TABLE1[exc][1], TABLE1[exc][3])
    h = PRINTED_HALF_STEP[what]
    return (meas - h) / (sim + h) - 1, (meas + h) / (sim - h) - 1


@dataclass(frozen=True)
class Departure:
    plant: dict[str, float]  # figure -> mean over the realisations
    model: dict[str, float]

    @property
    def relative(self) -> dict[str, float]:
        return {k: self.plant[k] / self.model[k] - 1 for k in FIGURES}


def departure(config: RigConfig, p: seat.SeatParameters | None = None, c: Choices = CURRENT) -> Departure:
    """Table 1's figures of the plant ``config`` and of the model, seat ``p`` (default: the
    Appendix A conventional seat) on the same realisations of ``c``."""
    p = p or seat.conventional()
    plant_seat = with_guide_bushing(p, config.guide_bushing)

    def one(task: tuple[str, int]) -> tuple[float, float, float, float]:
        exc, seed = task
        cls = c.input_class(exc)
        acc = excitation.synthesise(cls, c.duration, FS, seed)
        model = seat.simulate(p, acc, FS, LOAD)
        plant = seat.simulate(plant_seat, acc, FS, LOAD, shear_inertia=config.shear_inertia,
                              extra_damping=config.extra_damping)
        return (seat_of(acc, plant["x_ddot"].to_numpy(), cls.band, "Wk"),
                travel_of(plant["z"].to_numpy(), p.ride_height, "peak-to-peak"),
                seat_of(acc, model["x_ddot"].to_numpy(), cls.band, "Wk"),
                travel_of(model["z"].to_numpy(), p.ride_height, "peak-to-peak"))

    res = np.array(thread_map(one, [(e, s) for e in EXCITATIONS for s in c.seeds]))
    res = res.reshape(len(EXCITATIONS), len(c.seeds), 4).mean(axis=1)
    plant = {f"{e} {q}": float(res[i, j]) for i, e in enumerate(EXCITATIONS) for j, q in enumerate(("SEAT", "travel"))}
    model = {f"{e} {q}": float(res[i, 2 + j]) for i, e in enumerate(EXCITATIONS)
             for j, q in enumerate(("SEAT", "travel"))}
    return Departure(plant, model)
