"""What makes a parameter set physical: one rule per component, and nothing else decides it.

Each rule takes the parameter values (a mapping of name → SI value) and returns the problems it
finds as (parameter, why) pairs, the first of which names what to fix. The parameter set's own
check (:func:`seat.parameters.validate`), the identification stages and the uncertainty draws of
validation all ask :func:`problems`, so they cannot disagree about a seat.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from functools import cache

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
    """Eqs. 2, 12: a positive load and gravity, a suspension mass, mechanism inertia and pivot damping >= 0."""
    return _positive(v, "m", "g") + _non_negative(v, "m_s", "m_sh", "d_p")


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


# Plausible ranges. Within them any working-machine seat fits; outside them lies a unit slip
# (mm as m is 1000x, L as m^3 1000x, g as kg 1000x) or a number that overflows the simulation.
# Coefficients: at most CEILING x their Appendix A magnitude (an engineering judgement: two orders
# of magnitude beyond the paper's seat). The rest from physics or the application, as noted.
CEILING = 100.0
COEFFICIENTS = ("A_ef", "A_as", "alpha_as", "d1", "d2", "d3", "k_ff", "beta", "gamma", "k_d1", "k_d3", "k_u1",
                "k_u3", "V_add", "A_add", "alpha_add", "C")


@cache
def _appendix_a() -> dict[str, float]:
    from seat.parameters import appendix_a  # the paper's values (seat/data/appendix_a.toml)

    return appendix_a()


RANGES = {  # (lowest, highest), SI, and where the bounds come from
    "delta_as": (0.0, 20.0, "a scissors' lever ratio (Appendix A: 2.88)"),
    "delta_d": (0.0, 20.0, "a scissors' lever ratio (Appendix A: 3.13)"),
    "h0": (0.0, 1.0, "a seat air spring's height, under 1 m"),
    "d_d": (0.0, 1.0, "seat travel, under 1 m"), "d_u": (0.0, 1.0, "seat travel, under 1 m"),
    "m": (0.0, 500.0, "a seat's load: ISO 7096 tests 50-120 kg; at most 500 kg"),
    "m_s": (0.0, 100.0, "the suspension's moving parts, under 100 kg"),
    "m_sh": (0.0, 100.0, "the suspension's moving parts, under 100 kg"),
    "d_p": (0.0, 1.0e4, "a mechanism's own damping, under 16 x Appendix A's damper in z (d1/δ_d² ≈ 609 N s/m)"),
    "g": (9.7, 9.9, "gravity at the Earth's surface, 9.78-9.83 m/s^2"),
    "p0": (5.0e4, 2.0e5, "ambient pressure from 5000 m altitude to a deep mine (about 1.6 bar at 4 km)"),
    "kappa": (1.0, 5.0 / 3.0, "the ratio of specific heats, at most 5/3 (a monatomic gas)"),
    "R": (100.0, 5000.0, "a gas constant (air 287, hydrogen 4124 J/(kg K))"),
    "T_w": (200.0, 400.0, "a machine's surroundings, -73 to 127 degC"),
    "T_norm": (200.0, 400.0, "ISO 6358's reference temperature (293.15 K)"),
    "rho_norm": (0.0, 10.0, "a gas density at the reference condition (air 1.2 kg/m^3)"),
}


def ceiling(name: str) -> float:
    """The largest plausible magnitude of parameter ``name`` (SI): what a fit's bound may reach."""
    return CEILING * abs(_appendix_a()[name]) if name in COEFFICIENTS else RANGES[name][1]


def plausible(v: Mapping[str, float]) -> Problems:
    """Every value within its plausible range: :data:`RANGES`, and :data:`COEFFICIENTS` within
    :data:`CEILING` x their Appendix A magnitude."""
    out = []
    for name, x in v.items():
        if name in COEFFICIENTS and abs(x) > ceiling(name):
            out.append((name, f"{x!r} is beyond any working-machine seat's ({CEILING:g} x Appendix A's "
                              f"{_appendix_a()[name]:g}): a unit slip?"))
        elif name in RANGES and not RANGES[name][0] <= x <= RANGES[name][1]:
            lo, hi, why = RANGES[name]
            out.append((name, f"{x!r} is outside [{lo:g}, {hi:g}] ({why})"))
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
    return out + plausible(values)
