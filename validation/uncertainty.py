"""The identified parameters' uncertainty carried through to the simulated SEAT and travel.

Parameter sets are drawn from the identification's covariance (``covariance.csv``, a
multivariate normal about the identified values, seeded); a draw outside the model's valid range
(a negative coefficient, a damper that would feed energy in: :mod:`seat.admissible`) is drawn
again, up to ten times the draws asked for. Each is simulated on
the recorded platform accelerations of a condition, and the draws' 2.5 and 97.5 percentiles of
the runs' mean SEAT and travel give a 95 % interval.
"""

from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import seat
from seat.parallel import thread_map
from validation.metrics import peak_to_peak, weighted_rms
from validation.shaker import STAGE, ValidationError, as_read, seat_for, simulate_run
from validation.table1 import Condition

SAMPLES = 40
SEED = 20261214


def read_covariance(path: Path) -> tuple[list[str], np.ndarray]:
    """(names, covariance) from the identification's ``covariance.csv``."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            table = list(csv.reader(fh))
        names = table[0][1:]
        cov = np.array([[float(v) for v in row[1:]] for row in table[1:]])
    except (OSError, ValueError, IndexError) as exc:
        raise ValidationError(STAGE, f"{path}: not a covariance table ({exc})") from None
    if cov.shape != (len(names), len(names)) or [row[0] for row in table[1:]] != names:
        raise ValidationError(STAGE, f"{path}: the covariance table is not square with matching names")
    return names, cov


def admissible_draw(p: seat.SeatParameters, names: list[str], x: np.ndarray) -> seat.SeatParameters | None:
    """``p`` with the values ``x`` of ``names``, or None when :mod:`seat.admissible` refuses them
    (the one rule the parameter set and identification also use)."""
    try:
        return p.replace(**dict(zip(names, map(float, x), strict=True)))
    except seat.ParameterError:
        return None


def draw(p: seat.SeatParameters, names: list[str], cov: np.ndarray, n: int, seed: int = SEED
         ) -> tuple[list[seat.SeatParameters], int]:
    """``n`` parameter sets about ``p`` with covariance ``cov``; and how many draws were refused."""
    rng = np.random.default_rng(seed)
    mean = np.array([getattr(p, k) for k in names])
    out, refused = [], 0
    while len(out) < n:
        q = admissible_draw(p, names, rng.multivariate_normal(mean, cov, method="eigh"))
        if q is None:
            refused += 1
            if refused > 10 * n:
                raise ValidationError(STAGE, f"the covariance gives mostly unphysical parameter sets ({refused} "
                                      f"of {refused + len(out)} draws refused); check covariance.csv")
            continue
        out.append(q)
    return out, refused


@dataclass(frozen=True)
class Interval:
    """Mean over the draws and the 95 % interval of a simulated quantity."""

    mean: float
    low: float
    high: float

    @classmethod
    def of(cls, values: np.ndarray) -> Interval:
        lo, hi = np.percentile(values, [2.5, 97.5])
        return cls(float(np.mean(values)), float(lo), float(hi))


def propagate(draws: list[seat.SeatParameters], cond: Condition,
              counted: Callable[[Callable], Callable] = lambda fn: fn) -> tuple[Interval, Interval]:
    """(SEAT, travel [m]) intervals of the runs' means of ``cond`` over the parameter draws
    (``counted`` wraps the simulation of one draw: a progress step's)."""
    def one(q: seat.SeatParameters) -> tuple[float, float]:
        s, d = [], []
        for r in cond.runs:
            a_p = r.signals["a_platform"]
            a_sim, z_sim = simulate_run(seat_for(q, r.meta), a_p, r.meta.sample_rate, r.meta.load_mass)
            s.append(weighted_rms(a_sim, r.meta.sample_rate) / r.measured.a_w_platform)
            d.append(peak_to_peak(as_read(z_sim, r.signals["z"], r.path)[0]))  # read as the run was
        return float(np.mean(s)), float(np.mean(d))

    seats, travels = zip(*thread_map(counted(one), draws), strict=True) if draws else ((), ())
    return Interval.of(np.array(seats)), Interval.of(np.array(travels))
