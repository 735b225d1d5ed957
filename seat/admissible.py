"""What makes a parameter set physical: one rule per component, and nothing else decides it.

Each rule takes the parameter values (a mapping of name → SI value) and returns the problems it
finds as (parameter, why) pairs, the first of which names what to fix. The parameter set's own
check (:func:`seat.parameters.validate`), the identification stages and the uncertainty draws of
validation all ask :func:`problems`, so they cannot disagree about a seat.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

Problems = list[tuple[str, str]]


def _positive(v: Mapping[str, float], *names: str) -> Problems:
    return [(n, f"must be > 0, got {v[n]!r}") for n in names if not v[n] > 0]


def _non_negative(v: Mapping[str, float], *names: str) -> Problems:
    return [(n, f"must be >= 0, got {v[n]!r}") for n in names if not v[n] >= 0]


def air_spring(v: Mapping[str, float]) -> Problems:
    """Eqs. 3-6: a positive area, ratio and height, and a volume that stays positive over the travel."""
    out = _positive(v, "A_ef", "delta_as", "h0") + _non_negative(v, "A_as", "alpha_as")
    if not out and not v["h0"] + v["d_d"] / v["delta_as"] > 0:
        out.append(("h0", "air-spring volume must stay positive over the travel"))
    return out


def damper(v: Mapping[str, float]) -> Problems:
    """Eq. 7: d1 + d2 u + d3 u² > 0 for every u, so the damper never feeds energy in (DESIGN
    §Physics 2): a linear damper (d2 = d3 = 0, d1 > 0), or d3 > 0 with d2² < 4 d1 d3."""
    out = _positive(v, "delta_d") + _non_negative(v, "d1", "d3")
    d1, d2, d3 = v["d1"], v["d2"], v["d3"]
    linear = d2 == 0 and d3 == 0 and d1 > 0
    if not out and not (linear or (d1 > 0 and d3 > 0 and d2**2 < 4 * d1 * d3)):
        out.append(("d2", f"d2^2 >= 4*d1*d3 ({d2**2:.4g} >= {4 * d1 * d3:.4g}): "
                          "the damper polynomial would feed energy in at some velocity"))
    return out


def friction(v: Mapping[str, float]) -> Problems:
    """Eq. 8 (corrected): k_ff >= 0 and β + γ > 0, so that the friction saturates at k_ff/(β+γ)."""
    out = _non_negative(v, "k_ff")
    if not v["beta"] + v["gamma"] > 0:
        out.append(("beta", f"beta + gamma must be > 0 for the friction to saturate, "
                            f"got {v['beta'] + v['gamma']!r}"))
    return out


def buffers(v: Mapping[str, float]) -> Problems:
    """Eqs. 9-11: stiffnesses >= 0 and a free travel 0 <= d_d < d_u."""
    out = _non_negative(v, "k_d1", "k_d3", "k_u1", "k_u3", "d_d")
    if not v["d_d"] < v["d_u"]:
        out.append(("d_d", f"must be below d_u ({v['d_d']!r} >= {v['d_u']!r})"))
    return out


def masses(v: Mapping[str, float]) -> Problems:
    """Eqs. 2, 12: a positive load and gravity, a suspension mass >= 0."""
    return _positive(v, "m", "g") + _non_negative(v, "m_s")


def gas(v: Mapping[str, float]) -> Problems:
    """The air and its surroundings: positive pressure, gas constant and temperature, κ > 1."""
    out = _positive(v, "p0", "R", "T_w")
    if not v["kappa"] > 1:
        out.append(("kappa", f"must be > 1 (ratio of specific heats), got {v['kappa']!r}"))
    return out


def reservoir_and_throttle(v: Mapping[str, float]) -> Problems:
    """Eqs. 13-20: a positive volume and conductance, 0 < b < r_lam < 1 (ISO 6358)."""
    out = _positive(v, "V_add", "C", "rho_norm", "T_norm") + _non_negative(v, "A_add", "alpha_add")
    if not 0 < v["b"] < 1:
        out.append(("b", f"must lie in (0, 1), got {v['b']!r}"))
    elif not v["b"] < v["r_lam"] < 1:
        out.append(("r_lam", f"must lie in (b, 1) = ({v['b']!r}, 1), got {v['r_lam']!r}"))
    return out


RULES: dict[str, Callable[[Mapping[str, float]], Problems]] = {
    "air_spring": air_spring, "damper": damper, "friction": friction, "buffers": buffers,
    "masses": masses, "gas": gas, "reservoir_and_throttle": reservoir_and_throttle}


def problems(values: Mapping[str, float], components: tuple[str, ...] | None = None) -> Problems:
    """Every problem of ``values`` (first: any value that is not a finite number), by the rules of
    ``components`` (default: all)."""
    out = [(n, f"must be a finite number, got {x!r}") for n, x in values.items()
           if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x)]
    if out:
        return out
    for name in components or tuple(RULES):
        out += RULES[name](values)
    return out
