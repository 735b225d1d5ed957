"""The WNP level, calibrated to the paper's Table 1 travel.

The paper gives WNP as "white, band limited noise 1-12.5 Hz" without a level. Its Table 1 gives
the conventional seat's simulated peak-to-peak relative displacement under WNP, 71 mm, at
100 kg. The level (the r.m.s. over 0.89-17.78 Hz of the assumed flat-acceleration spectrum,
:mod:`recordings.excitation`) is the one at which the Appendix A conventional seat, simulated on
CALIBRATION_SEEDS realisations of CALIBRATION_S seconds, travels 71 mm peak-to-peak on average.
That uses Table 1's WNP travel up; its WNP SEAT (0.484) is then a check of the spectrum's shape.

``python -m validation.calibration`` prints the level; :data:`recordings.excitation.WNP_RMS`
holds it (rounded to 3 digits), and ``tests/test_validation.py`` checks that it still gives 71 mm.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

import seat
from recordings import excitation
from recordings.campaign import PAPER as PAPER_CAMPAIGN
from validation.metrics import peak_to_peak

PAPER_WNP_TRAVEL = 0.071  # m, Table 1, simulated, conventional seat
CALIBRATION_SEEDS = tuple(range(10))
CALIBRATION_S = PAPER_CAMPAIGN.shaker_duration  # s, the rig's shaker-run duration
CALIBRATION_FS = PAPER_CAMPAIGN.shaker_fs  # Hz
LOAD = PAPER_CAMPAIGN.reference.load  # kg, Table 1's load


def mean_travel(rms: float, p: seat.SeatParameters | None = None, seeds: tuple[int, ...] = CALIBRATION_SEEDS,
                duration: float = CALIBRATION_S, fs: float = CALIBRATION_FS) -> float:
    """Mean peak-to-peak relative displacement [m] of seat ``p`` (default: conventional) under
    WNP of r.m.s. ``rms`` [m/s²] over the realisations ``seeds``."""
    p = p or seat.conventional()
    cls = replace(excitation.CLASSES["WNP"], rms=rms)
    travels = [peak_to_peak(seat.simulate(p, excitation.synthesise(cls, duration, fs, s), fs, LOAD)["z"])
               for s in seeds]
    return float(np.mean(travels))


def wnp_level(target: float = PAPER_WNP_TRAVEL) -> float:
    """The WNP r.m.s. [m/s²] at which the conventional seat travels ``target`` [m] peak-to-peak."""
    return float(brentq(lambda a: mean_travel(a) - target, 0.5, 6.0, xtol=1e-4))


if __name__ == "__main__":
    level = wnp_level()
    print(f"WNP r.m.s. {level:.4f} m/s² over {excitation.CLASSES['WNP'].band} Hz gives "
          f"{mean_travel(level) * 1e3:.2f} mm mean peak-to-peak travel (Table 1: {PAPER_WNP_TRAVEL * 1e3:g} mm)")
