"""The paper's procedure of §5.1 on the response surfaces: the linear scaling of eqs. 24-25, the
weighted objective of eq. 21 maximised for each weight w, the weight of maximum compromise, and
a multi-start check that the optimum is unique.

Eq. 21 as printed: F = w·u1(ẍ_RMS) + (1 - w)·u2((x - x_s)_max) → maximum, with u1 = 1 at the
least acceleration and u2 = 1 at the least travel. So a high w favours the acceleration; the
paper's text says the opposite (DESIGN §Physics 10). The printed equation is what is implemented.

Constraints a user can switch on: the daily exposure A(8) = a_w·√(T/8 h) at most 1.15 m/s² for
an exposure of T hours (a third surface, of a_w), and a travel limit [m]. Both enter the search
as inequality constraints on the surfaces (SLSQP).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from optimisation.design import from_unit, grid, to_unit
from optimisation.surface import Surface
from validation.exposure import LIMIT_VALUE, REFERENCE_S

STARTS = 27  # multi-start points of the final optimum: a 3×3×3 grid over the domain
QUICK_STARTS = 9  # of each poly-optimal point and inside the search for the compromise weight: corners and centre
UNIQUE_TOL = 1e-3  # in unit coordinates: optima closer than this are the same


@dataclass(frozen=True)
class Scaling:
    """Eqs. 24-25: the criteria's extremes over the domain (from the surfaces on a dense grid)."""

    f1_min: float
    f1_max: float
    f2_min: float
    f2_max: float

    def u1(self, f1):
        return (self.f1_max - f1) / (self.f1_max - self.f1_min)

    def u2(self, f2):
        return (self.f2_max - f2) / (self.f2_max - self.f2_min)

    @classmethod
    def over_domain(cls, acc: Surface, travel: Surface, n: int = 41) -> Scaling:
        x = grid(n)
        f1, f2 = acc(x), travel(x)
        return cls(float(f1.min()), float(f1.max()), float(f2.min()), float(f2.max()))


@dataclass(frozen=True)
class Constraints:
    """Optional limits: exposure hours T for A(8) ≤ 1.15 m/s² (needs the a_w surface), and travel [m]."""

    exposure_hours: float | None = None
    travel_limit: float | None = None
    a8_limit: float = LIMIT_VALUE

    def a_w_limit(self) -> float | None:
        """The largest a_w [m/s²] with A(8) at the limit after ``exposure_hours``."""
        if self.exposure_hours is None:
            return None
        return self.a8_limit / np.sqrt(self.exposure_hours * 3600 / REFERENCE_S)

    @property
    def active(self) -> bool:
        return self.exposure_hours is not None or self.travel_limit is not None


@dataclass(frozen=True)
class Optimum:
    w: float
    x: np.ndarray  # SI design
    value: float  # F at the optimum
    f1: float  # surface's r.m.s. acceleration [m/s²]
    f2: float  # surface's travel [m]
    distinct: int  # distinct optima among the starts that reached the best value
    active_bounds: tuple[str, ...]


def _feasible_constraints(acc, travel, a_w, cons: Constraints) -> list[dict]:
    out = []
    if cons.travel_limit is not None:
        out.append({"type": "ineq", "fun": lambda u: cons.travel_limit - travel.at_unit(u)[0]})
    limit = cons.a_w_limit()
    if limit is not None:
        if a_w is None:
            raise ValueError("an exposure constraint needs the a_w surface")
        out.append({"type": "ineq", "fun": lambda u: limit - a_w.at_unit(u)[0]})
    return out


def _starts(n: int) -> np.ndarray:
    """Starting points in unit coordinates: the 3×3×3 grid (27), or the 8 corners at ±0.8 and the centre (9)."""
    if n == STARTS:
        return to_unit(grid(3))
    corners = np.array(np.meshgrid(*[[-0.8, 0.8]] * 3, indexing="ij")).reshape(3, -1).T
    return np.vstack([np.zeros(3), corners])


def maximise(w: float, acc: Surface, travel: Surface, scaling: Scaling, a_w: Surface | None = None,
             cons: Constraints = Constraints(), starts: int = STARTS) -> Optimum:
    """The design maximising eq. 21 at weight ``w`` over the box, from ``starts`` starting points."""
    def negative(u):
        return -(w * scaling.u1(acc.at_unit(u)[0]) + (1 - w) * scaling.u2(travel.at_unit(u)[0]))

    constraints = _feasible_constraints(acc, travel, a_w, cons)
    found = []
    for u0 in _starts(starts):
        r = minimize(negative, u0, method="SLSQP", bounds=[(-1, 1)] * 3, constraints=constraints,
                     options={"ftol": 1e-12, "maxiter": 500})
        ok = r.success and all(c["fun"](r.x) >= -1e-9 for c in constraints)
        if ok:
            found.append((float(-r.fun), np.clip(r.x, -1, 1)))
    if not found:
        raise ValueError(f"no feasible design at w = {w:.3g} under the constraints")
    best_value = max(v for v, _ in found)
    near = [u for v, u in found if v >= best_value - 1e-9 * max(1.0, abs(best_value))]
    distinct: list[np.ndarray] = []
    for u in near:
        if all(np.max(np.abs(u - d)) > UNIQUE_TOL for d in distinct):
            distinct.append(u)
    u_best = max(found, key=lambda vu: vu[0])[1]
    x = from_unit(u_best)
    active = tuple(f"{n} at its {'lower' if u < 0 else 'upper'} bound" for n, u in zip(("V_add", "C", "delta_d"),
                                                                                   u_best, strict=True)
                   if abs(abs(u) - 1) < 1e-6)
    return Optimum(float(w), x, best_value, float(acc(x)[0]), float(travel(x)[0]), len(distinct), active)


def sweep_weights(acc: Surface, travel: Surface, scaling: Scaling, weights: np.ndarray, a_w: Surface | None = None,
                  cons: Constraints = Constraints()) -> list[Optimum]:
    """The poly-optimal points: the optimum at each weight."""
    return [maximise(float(w), acc, travel, scaling, a_w, cons, QUICK_STARTS) for w in weights]


def maximum_compromise(acc: Surface, travel: Surface, scaling: Scaling, a_w: Surface | None = None,
                       cons: Constraints = Constraints()) -> Optimum:
    """The weight at which the best objective value is lowest (where the scaled criteria meet),
    and its optimum."""
    r = minimize_scalar(lambda w: maximise(w, acc, travel, scaling, a_w, cons, QUICK_STARTS).value, bounds=(0.0, 1.0),
                        method="bounded", options={"xatol": 1e-4})
    return maximise(float(r.x), acc, travel, scaling, a_w, cons)
