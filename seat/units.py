"""Units at the edges: the paper's display units converted once to SI.

Values inside the project are SI. A parameter file may give a value as a plain number (SI) or as
``{ value = 1.5, unit = "L" }``; :func:`to_si` converts the latter. Only the units listed here are
accepted, so a typo is an error rather than a silent factor of 1000.
"""

from __future__ import annotations

# unit as written -> (SI unit it converts to, factor to SI)
_UNITS: dict[str, tuple[str, float]] = {
    "1": ("1", 1.0),
    "m": ("m", 1.0),
    "mm": ("m", 1e-3),
    "m^2": ("m^2", 1.0),
    "cm^2": ("m^2", 1e-4),
    "m^3": ("m^3", 1.0),
    "L": ("m^3", 1e-3),
    "kg": ("kg", 1.0),
    "Pa": ("Pa", 1.0),
    "bar": ("Pa", 1e5),
    "K": ("K", 1.0),
    "N/m": ("N/m", 1.0),
    "kN/m": ("N/m", 1e3),
    "N/m^3": ("N/m^3", 1.0),
    "N s/m": ("N s/m", 1.0),
    "N (s/m)^2": ("N (s/m)^2", 1.0),
    "N (s/m)^3": ("N (s/m)^3", 1.0),
    "1/m": ("1/m", 1.0),
    "m/s^2": ("m/s^2", 1.0),
    "kg/m^3": ("kg/m^3", 1.0),
    "J/(kg K)": ("J/(kg K)", 1.0),
    "W/(m^2 K)": ("W/(m^2 K)", 1.0),
    "m^3/(s Pa)": ("m^3/(s Pa)", 1.0),
    # ISO 6358 catalogue conductance: 1 L/(s·bar) = 1e-3 m³/s / 1e5 Pa = 1e-8 m³/(s·Pa)
    "L/(s bar)": ("m^3/(s Pa)", 1e-8),
}


class UnitError(ValueError):
    """A unit that is not known or does not fit the quantity."""


def normalise(unit: str) -> str:
    """Spell a unit the one way the table uses (``·`` → space, ``²`` → ``^2``, ...)."""
    text = unit.replace("·", " ").replace("²", "^2").replace("³", "^3")
    if text == "l" or text.startswith("l/"):  # litre, lower case
        text = "L" + text[1:]
    return " ".join(text.split())


def to_si(value: float, unit: str, si_unit: str) -> float:
    """Convert ``value`` given in ``unit`` to ``si_unit``; raise :class:`UnitError` if they differ."""
    key = normalise(unit)
    if key not in _UNITS:
        raise UnitError(f"unknown unit {unit!r} (expected {si_unit} or one of its display units)")
    target, factor = _UNITS[key]
    if target != si_unit:
        raise UnitError(f"unit {unit!r} is not a unit of {si_unit}")
    return value * factor
