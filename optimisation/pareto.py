"""The Pareto front of the two criteria on the simulator itself (a dense sweep, no surrogate)."""

from __future__ import annotations

import numpy as np


def non_dominated(f: np.ndarray) -> np.ndarray:
    """Mask of the rows of ``f`` (n, 2), both to be minimised, that no other row dominates."""
    f = np.asarray(f, dtype=float)
    keep = np.ones(len(f), bool)
    for i in range(len(f)):
        if keep[i]:
            dominated = np.all(f[i] <= f, axis=1) & np.any(f[i] < f, axis=1)
            keep &= ~dominated
    return keep


def excess(points: np.ndarray, front: np.ndarray) -> np.ndarray:
    """For each point (n, 2), the smallest relative amount by which it is worse than some front
    point in both criteria: max over criteria of (f - f_front) / f_front, minimised over the
    front; 0 or less means on or beyond the front."""
    rel = (points[:, None, :] - front[None, :, :]) / front[None, :, :]
    return np.min(np.max(rel, axis=2), axis=1)


def largest_gaps(front: np.ndarray, ranges: np.ndarray) -> np.ndarray:
    """The front's resolution: the largest step between neighbouring front points (n, 2), sorted by
    the first criterion, in each criterion as a fraction of its ``ranges`` (2,) (e.g. its spread
    over the domain). A finer grid puts its front points closer together."""
    f = np.asarray(front, dtype=float)
    if len(f) < 2:
        return np.full(2, np.nan)
    steps = np.abs(np.diff(f[np.argsort(f[:, 0])], axis=0))
    return steps.max(axis=0) / np.asarray(ranges, dtype=float)
