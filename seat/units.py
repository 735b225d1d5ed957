"""Units at the edges, the project's one unit table: what a parameter file or a laboratory's
export may write, converted once to SI.

Values inside the project are SI. A parameter file may give a value as a plain number (SI) or as
``{ value = 1.5, unit = "L" }``; a recording's import names each column's unit. Only the units
listed here are accepted, so a typo is an error rather than a silent factor of 1000. A gauge
pressure (``barg``) becomes absolute by adding the ambient pressure, which the caller states.
The unit ``g`` is standard gravity :data:`G_N`, not the model's parameter ``g`` (Appendix A).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

G_N = 9.80665  # m/s², standard gravity (ISO 80000-3), the unit g of an accelerometer's reading


@dataclass(frozen=True)
class Unit:
    """A unit as written: the SI unit it converts to, and how (SI = factor · value [+ p0])."""

    si: str
    factor: float
    gauge: bool = False  # a gauge pressure: absolute = factor · value + p0


def _gauge(factor: float) -> Unit:
    return Unit("Pa", factor, gauge=True)


# unit as written (after :func:`normalise`) -> Unit
UNITS: dict[str, Unit] = {
    "1": Unit("1", 1.0),
    # time
    "s": Unit("s", 1.0), "ms": Unit("s", 1e-3),
    # length
    "m": Unit("m", 1.0), "cm": Unit("m", 1e-2), "mm": Unit("m", 1e-3), "um": Unit("m", 1e-6),
    "µm": Unit("m", 1e-6),
    # area, volume
    "m^2": Unit("m^2", 1.0), "cm^2": Unit("m^2", 1e-4),
    "m^3": Unit("m^3", 1.0), "L": Unit("m^3", 1e-3),
    # velocity, acceleration
    "m/s": Unit("m/s", 1.0), "mm/s": Unit("m/s", 1e-3),
    "m/s^2": Unit("m/s^2", 1.0), "mm/s^2": Unit("m/s^2", 1e-3), "g": Unit("m/s^2", G_N),
    # mass, force
    "kg": Unit("kg", 1.0),
    "N": Unit("N", 1.0), "daN": Unit("N", 10.0), "kN": Unit("N", 1e3),
    # pressure: absolute, then gauge
    "Pa": Unit("Pa", 1.0), "kPa": Unit("Pa", 1e3), "MPa": Unit("Pa", 1e6), "mbar": Unit("Pa", 1e2),
    "bar": Unit("Pa", 1e5),
    "barg": _gauge(1e5), "kPag": _gauge(1e3),
    # mass flow
    "kg/s": Unit("kg/s", 1.0), "g/s": Unit("kg/s", 1e-3), "g/min": Unit("kg/s", 1e-3 / 60),
    # temperature
    "K": Unit("K", 1.0),
    # the model's coefficients
    "N/m": Unit("N/m", 1.0), "kN/m": Unit("N/m", 1e3), "N/m^3": Unit("N/m^3", 1.0),
    "N s/m": Unit("N s/m", 1.0), "N (s/m)^2": Unit("N (s/m)^2", 1.0), "N (s/m)^3": Unit("N (s/m)^3", 1.0),
    "1/m": Unit("1/m", 1.0), "kg/m^3": Unit("kg/m^3", 1.0), "J/(kg K)": Unit("J/(kg K)", 1.0),
    "W/(m^2 K)": Unit("W/(m^2 K)", 1.0), "m^3/(s Pa)": Unit("m^3/(s Pa)", 1.0),
    # ISO 6358 catalogue conductance: 1 L/(s·bar) = 1e-3 m³/s / 1e5 Pa = 1e-8 m³/(s·Pa)
    "L/(s bar)": Unit("m^3/(s Pa)", 1e-8),
}


class UnitError(ValueError):
    """A unit that is not known or does not fit the quantity."""


def normalise(unit: str) -> str:
    """Spell a unit the one way the table uses (``·`` → space, ``²`` → ``^2``, ...)."""
    text = unit.replace("·", " ").replace("²", "^2").replace("³", "^3")
    if text == "l" or text.startswith("l/"):  # litre, lower case
        text = "L" + text[1:]
    return " ".join(text.split())


def units_of(si_unit: str) -> list[str]:
    """Every unit of the table that converts to ``si_unit``."""
    return [name for name, u in UNITS.items() if u.si == si_unit]


def lookup(unit: str, si_unit: str) -> Unit:
    """The table's entry for ``unit``, which must be a unit of ``si_unit`` (else :class:`UnitError`)."""
    key = normalise(unit)
    if key not in UNITS:
        raise UnitError(f"unknown unit {unit!r} (units of {si_unit}: {', '.join(units_of(si_unit))})")
    if UNITS[key].si != si_unit:
        raise UnitError(f"unit {unit!r} is not a unit of {si_unit}")
    return UNITS[key]


def to_si(value: float, unit: str, si_unit: str) -> float:
    """Convert ``value`` given in ``unit`` to ``si_unit``; raise :class:`UnitError` if they differ.
    A gauge unit is refused here: it needs the ambient pressure (:func:`array_to_si`)."""
    u = lookup(unit, si_unit)
    if u.gauge:
        raise UnitError(f"unit {unit!r} is a gauge pressure; give an absolute unit")
    return value * u.factor


def array_to_si(values: np.ndarray, unit: str, si_unit: str, p0: float) -> np.ndarray:
    """A signal in ``unit`` as ``si_unit``; a gauge pressure is made absolute with ``p0`` [Pa]."""
    u = lookup(unit, si_unit)
    x = np.asarray(values, dtype=float) * u.factor
    return x + p0 if u.gauge else x
