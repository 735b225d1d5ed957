"""Accuracy figures quoted in docs/model.md: step convergence and agreement with the reference."""

from __future__ import annotations

import numpy as np

import seat
from tests.reference import simulate_reference
from tests.signals import band_limited, em3_like

FS = 1000.0


def _nrmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.std(b))


def step_convergence() -> None:
    """Default step against half of it, as tests/test_simulator.py::test_default_step_is_converged."""
    inputs = {"EM3": em3_like(40.0, FS, seed=11), "WNP": band_limited(40.0, FS, 1.0, 12.5, 2.0, seed=12),
              "slow": band_limited(40.0, FS, 1.0, 3.0, 0.8, seed=13)}
    print("step convergence: default step against half of it, 40 s runs")
    for p in (seat.conventional(), seat.modified()):
        for name, a in inputs.items():
            c = seat.simulate(p, a, FS, 100.0)
            f = seat.simulate(p, a, FS, 100.0, substeps=2 * c.attrs["substeps"])
            print(f"  {p.name:12s} {name:4s} step {c.attrs['step_s'] * 1e3:.2f} ms: "
                  f"z {np.max(np.abs(c['z'] - f['z'])) * 1e6:.3f} µm, "
                  f"x_ddot NRMSE {_nrmse(c['x_ddot'].to_numpy(), f['x_ddot'].to_numpy()):.1e}, "
                  f"F_ff {np.max(np.abs(c['F_ff'] - f['F_ff'])):.3f} N, "
                  f"p_as {np.max(np.abs(c['p_as'] - f['p_as'])):.2f} Pa")


def reference_agreement() -> None:
    """The simulator against tests/reference.py, as tests/test_reference.py."""
    a = band_limited(20.0, FS, 0.5, 15.0, 2.0, seed=7)
    print("against the solve_ivp reference (LSODA rtol 1e-8), 20 s of 0.5-15 Hz input, 2 m/s² r.m.s.")
    for p in (seat.conventional(), seat.modified()):
        o = seat.simulate(p, a, FS, 100.0)
        r = simulate_reference(p, a, FS, 100.0, method="LSODA", rtol=1e-8)
        print(f"  {p.name:12s} stroke {np.ptp(o['z']) * 1e3:.0f} mm p-p: "
              f"z {np.max(np.abs(o['z'].to_numpy() - r['z'])) * 1e6:.2f} µm, "
              f"x_ddot NRMSE {_nrmse(o['x_ddot'].to_numpy(), r['x_ddot']):.1e}, "
              f"F_ff {np.max(np.abs(o['F_ff'].to_numpy() - r['F_ff'])):.3f} N, "
              f"p_as {np.max(np.abs(o['p_as'].to_numpy() - r['p_as'])):.2f} Pa")


def main() -> None:
    step_convergence()
    reference_agreement()
