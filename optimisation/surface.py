"""Polynomial response surfaces of a criterion over the three decision variables (§5.1: "the
equations describing particular criteria were obtained as polynomial functions determined from
numerical simulations"). Variables are scaled to [-1, 1]; the surface is the full polynomial of
total degree d in them, fitted by least squares; the degree is the one with the smallest k-fold
cross-validated error among :data:`DEGREES`."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from optimisation.design import to_unit

DEGREES = (2, 3, 4)
FOLDS = 5


def _terms(degree: int, n_vars: int = 3) -> list[tuple[int, ...]]:
    return [c for d in range(degree + 1) for c in itertools.combinations_with_replacement(range(n_vars), d)]


@lru_cache(maxsize=16)
def _factors(terms: tuple[tuple[int, ...], ...]) -> np.ndarray:
    """Each term's variables as columns of indices (n_terms × the largest degree), padded with 3:
    the column of ones that :func:`_matrix` appends."""
    width = max((len(t) for t in terms), default=0) or 1
    return np.array([list(t) + [3] * (width - len(t)) for t in terms], dtype=np.intp)


def _matrix(u: np.ndarray, terms) -> np.ndarray:
    """The terms' products at the points ``u`` (n × 3): the factors multiplied left to right, as
    ``np.prod`` over each term's variables would (a factor of 1 changes no bit), in one pass for
    all the terms: the objective evaluates a surface tens of thousands of times at one point."""
    u = np.atleast_2d(u)
    padded = np.column_stack([u, np.ones(len(u))])
    index = _factors(tuple(terms))
    m = padded[:, index[:, 0]]
    for k in range(1, index.shape[1]):
        m = m * padded[:, index[:, k]]
    return m


@dataclass(frozen=True)
class Surface:
    """A fitted polynomial; ``quality`` holds R², the relative r.m.s. error and the cross-validated one."""

    degree: int
    terms: tuple[tuple[int, ...], ...]
    coefficients: np.ndarray
    quality: dict[str, float]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """The surface at designs ``x`` (SI, (n, 3) or (3,))."""
        return _matrix(to_unit(x), list(self.terms)) @ self.coefficients

    def at_unit(self, u: np.ndarray) -> np.ndarray:
        return _matrix(u, list(self.terms)) @ self.coefficients


def _fit(u: np.ndarray, y: np.ndarray, terms) -> np.ndarray:
    return np.linalg.lstsq(_matrix(u, terms), y, rcond=None)[0]


def _cv_error(u: np.ndarray, y: np.ndarray, terms, folds: int, seed: int) -> float:
    """r.m.s. of the held-out residuals over ``folds`` folds, relative to the range of y."""
    order = np.random.default_rng(seed).permutation(len(y))
    residuals = []
    for k in range(folds):
        test = order[k::folds]
        train = np.setdiff1d(order, test)
        c = _fit(u[train], y[train], terms)
        residuals.append(y[test] - _matrix(u[test], terms) @ c)
    r = np.concatenate(residuals)
    return float(np.sqrt(np.mean(r**2)) / np.ptp(y))


def fit(x: np.ndarray, y: np.ndarray, degrees: tuple[int, ...] = DEGREES, seed: int = 0) -> Surface:
    """The best-cross-validated polynomial surface of y over designs x (SI)."""
    u = to_unit(x)
    usable = [d for d in degrees if len(_terms(d)) < 0.8 * len(y)] or [min(degrees)]
    errors = {d: _cv_error(u, y, _terms(d), FOLDS, seed) for d in usable}
    degree = min(errors, key=errors.get)
    terms = _terms(degree)
    c = _fit(u, y, terms)
    pred = _matrix(u, terms) @ c
    ss_res, ss_tot = float(np.sum((y - pred) ** 2)), float(np.sum((y - np.mean(y)) ** 2))
    quality = {"r2": 1 - ss_res / ss_tot if ss_tot > 0 else 1.0,
               "rms_rel": float(np.sqrt(np.mean((y - pred) ** 2)) / np.ptp(y)) if np.ptp(y) > 0 else 0.0,
               "max_rel": float(np.max(np.abs(y - pred)) / np.ptp(y)) if np.ptp(y) > 0 else 0.0,
               "cv_rms_rel": errors[degree]} | {f"cv_rms_rel_degree_{d}": e for d, e in errors.items()}
    return Surface(degree, tuple(terms), c, quality)
