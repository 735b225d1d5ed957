"""Daily vibration exposure A(8) and the times to the EU action and limit values
(Directive 2002/44/EC, whole body; ``../shared/standards.md`` §2)."""

from __future__ import annotations

import numpy as np

ACTION_VALUE = 0.5  # m/s², A(8) daily exposure action value
LIMIT_VALUE = 1.15  # m/s², A(8) daily exposure limit value
REFERENCE_S = 8 * 3600.0  # s
K_VERTICAL = 1.0  # multiplying factor of the z axis (1.4 for x and y)


def a8(a_w: float, exposure_s: float = REFERENCE_S, k: float = K_VERTICAL) -> float:
    """A(8) = k·a_w·√(T / 8 h) [m/s²] for one exposure of ``exposure_s`` seconds at a_w [m/s²]."""
    return float(k * a_w * np.sqrt(exposure_s / REFERENCE_S))


def a8_combined(exposures: list[tuple[float, float]], k: float = K_VERTICAL) -> float:
    """A(8) of several exposures (a_w [m/s²], T [s]): √(Σ (k a_wi)² Ti / 8 h)."""
    return float(np.sqrt(sum((k * a) ** 2 * t for a, t in exposures) / REFERENCE_S))


def time_to_reach(value: float, a_w: float, k: float = K_VERTICAL) -> float:
    """Exposure time [s] at a_w [m/s²] after which A(8) reaches ``value``: 8 h·(V / k a_w)²."""
    if a_w <= 0:
        return float("inf")
    return float(REFERENCE_S * (value / (k * a_w)) ** 2)
