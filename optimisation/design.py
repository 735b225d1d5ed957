"""The decision variables of §5.1 and their ranges (§4.4), in SI inside and display units outside.

V_add ∈ [0.3, 1.5] L, C ∈ [0.46, 1.47] L/(s·bar), δ_d ∈ [2.5, 3.86].
"""

from __future__ import annotations

import numpy as np

import seat

NAMES = ("V_add", "C", "delta_d")
BOUNDS = np.array([[0.3e-3, 1.5e-3],  # m³
                   [0.46e-8, 1.47e-8],  # m³/(s Pa) (1 L/(s bar) = 1e-8)
                   [2.5, 3.86]])
DISPLAY = {"V_add": ("L", 1e3), "C": ("L/(s bar)", 1e8), "delta_d": ("-", 1.0)}
PAPER_OPTIMUM = np.array([1.5e-3, 1.32e-8, 3.13])  # §5.1, at w = 0.46
PAPER_WEIGHT = 0.46


def grid(n: int | tuple[int, int, int]) -> np.ndarray:
    """Every combination of ``n`` evenly spaced values of each variable over its range: (n³, 3), SI."""
    counts = (n, n, n) if isinstance(n, int) else n
    axes = [np.linspace(lo, hi, k) for (lo, hi), k in zip(BOUNDS, counts, strict=True)]
    return np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T


def to_unit(x: np.ndarray) -> np.ndarray:
    """Designs scaled to [-1, 1] per variable."""
    return 2 * (np.asarray(x) - BOUNDS[:, 0]) / (BOUNDS[:, 1] - BOUNDS[:, 0]) - 1


def from_unit(u: np.ndarray) -> np.ndarray:
    return BOUNDS[:, 0] + (np.asarray(u) + 1) / 2 * (BOUNDS[:, 1] - BOUNDS[:, 0])


def apply(p: seat.SeatParameters, x: np.ndarray) -> seat.SeatParameters:
    """The modified seat ``p`` with the design x = (V_add [m³], C [m³/(s Pa)], δ_d)."""
    return p.replace(V_add=float(x[0]), C=float(x[1]), delta_d=float(x[2]), reservoir=True)


def describe(x: np.ndarray) -> str:
    return ", ".join(f"{n} = {v * DISPLAY[n][1]:.4g} {DISPLAY[n][0]}".replace(" -", "")
                     for n, v in zip(NAMES, x, strict=True))
