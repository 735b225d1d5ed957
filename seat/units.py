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
    normal_volume: bool = False  # a normal volume flow: mass flow = factor · value · ρ_ref [kg/s]


def _gauge(factor: float) -> Unit:
    return Unit("Pa", factor, gauge=True)


PSI = 6894.757293168  # Pa, one pound-force per square inch


# unit as written (after :func:`normalise`) -> Unit
UNITS: dict[str, Unit] = {
    "1": Unit("1", 1.0),
    # time
    "s": Unit("s", 1.0), "ms": Unit("s", 1e-3), "min": Unit("s", 60.0),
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
    "bar": Unit("Pa", 1e5), "psi": Unit("Pa", PSI),
    "bar abs": Unit("Pa", 1e5), "bara": Unit("Pa", 1e5), "bar(a)": Unit("Pa", 1e5), "kPa(a)": Unit("Pa", 1e3),
    "kPaa": Unit("Pa", 1e3), "psia": Unit("Pa", PSI),
    "barg": _gauge(1e5), "bar g": _gauge(1e5), "bar(g)": _gauge(1e5), "kPag": _gauge(1e3), "kPa(g)": _gauge(1e3),
    "kPa g": _gauge(1e3), "psig": _gauge(PSI),
    # mass flow
    "kg/s": Unit("kg/s", 1.0), "g/s": Unit("kg/s", 1e-3), "g/min": Unit("kg/s", 1e-3 / 60),
    "kg/h": Unit("kg/s", 1 / 3600), "kg/min": Unit("kg/s", 1 / 60),
    # normal volume flow: litres at the reference conditions a column states (its density ρ_ref)
    "Nl/min": Unit("kg/s", 1e-3 / 60, normal_volume=True), "NL/min": Unit("kg/s", 1e-3 / 60, normal_volume=True),
    "Nm^3/h": Unit("kg/s", 1 / 3600, normal_volume=True),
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


# the unit a report shows a parameter in, by its SI unit (a laboratory's, not the solver's)
DISPLAY: dict[str, str] = {"m": "mm", "m^2": "cm^2", "m^3": "L", "Pa": "bar", "N/m": "kN/m",
                           "m^3/(s Pa)": "L/(s bar)"}


def display(value: float, si_unit: str) -> tuple[float, str]:
    """``value`` [``si_unit``] in the unit a report shows it in (:data:`DISPLAY`; else as it is)."""
    shown = DISPLAY.get(si_unit)
    if shown is None:
        return value, si_unit
    return value / UNITS[shown].factor, shown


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
    A gauge unit or a normal volume flow is refused here: it needs the ambient pressure or the
    reference density (:func:`array_to_si`)."""
    u = lookup(unit, si_unit)
    if u.gauge:
        raise UnitError(f"unit {unit!r} is a gauge pressure; give an absolute unit")
    if u.normal_volume:
        raise UnitError(f"unit {unit!r} is a normal volume flow; give a mass flow")
    return value * u.factor


def array_to_si(values: np.ndarray, unit: str, si_unit: str, p0: float,
                reference_density: float | None = None) -> np.ndarray:
    """A signal in ``unit`` as ``si_unit``; a gauge pressure is made absolute with ``p0`` [Pa], a
    normal volume flow a mass flow with ``reference_density`` [kg/m³] (required for it)."""
    u = lookup(unit, si_unit)
    x = np.asarray(values, dtype=float) * u.factor
    if u.normal_volume:
        if reference_density is None or not reference_density > 0:
            raise UnitError(f"unit {unit!r} is a normal volume flow: state its reference density "
                            "(e.g. 1.293 kg/m³ at 0 °C and 1.01325 bar, DIN 1343; 1.185 kg/m³ ANR, ISO 6358)")
        x = x * reference_density
    return x + p0 if u.gauge else x
