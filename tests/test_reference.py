"""The compiled simulator against the independent solve_ivp implementation of tests/reference.py.

Tolerances (20 s of band-limited random platform acceleration, 0.5-15 Hz, 2 m/s² r.m.s., 1 kHz):
relative displacement within 5 µm everywhere, seat acceleration within 5e-4 of its r.m.s.
(NRMSE), friction force within 0.5 N, air-spring pressure within 20 Pa. The reference runs at
rtol 1e-8, tight enough that the differences are the simulator's own step error (at rtol 1e-6
the reference itself is off by about 2 µm).
"""

from __future__ import annotations

import numpy as np
import pytest

import seat
from tests.reference import simulate_reference
from tests.signals import band_limited

FS = 1000.0


@pytest.mark.parametrize("name", ["conventional", "modified"])
def test_simulator_agrees_with_independent_reference(name):
    p = seat.named(name)
    a = band_limited(20.0, FS, 0.5, 15.0, 2.0, seed=7)
    ours = seat.simulate(p, a, FS, 100.0)
    ref = simulate_reference(p, a, FS, 100.0, method="LSODA", rtol=1e-8)
    assert np.ptp(ours["z"]) > 0.03  # large strokes, friction reversals throughout
    assert np.max(np.abs(ours["z"].to_numpy() - ref["z"])) < 5e-6
    nrmse = np.sqrt(np.mean((ours["x_ddot"].to_numpy() - ref["x_ddot"]) ** 2)) / np.std(ref["x_ddot"])
    assert nrmse < 5e-4
    assert np.max(np.abs(ours["F_ff"].to_numpy() - ref["F_ff"])) < 0.5
    assert np.max(np.abs(ours["p_as"].to_numpy() - ref["p_as"])) < 20.0


def test_reference_agrees_with_itself_across_methods():
    """The reference is a fair judge: two different integrators of it agree far inside the tolerances."""
    p = seat.modified()
    a = band_limited(5.0, FS, 0.5, 15.0, 2.0, seed=9)
    lsoda = simulate_reference(p, a, FS, 100.0, method="LSODA", rtol=1e-8)
    rk45 = simulate_reference(p, a, FS, 100.0, method="RK45", rtol=1e-8)
    assert np.max(np.abs(lsoda["z"] - rk45["z"])) < 1e-6
