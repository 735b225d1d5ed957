"""The suspension-level characteristics of Fig. 9, simulated as the paper did (§4.5):
(a) the air spring's force at 0.16 mm/s for several V_add, (b) the suspension damper's force at
3.2 Hz ±25 mm for several δ_d, (c) the throttle's mass flow for several C."""

from __future__ import annotations

import numpy as np

import seat
from seat.forces import damper_force, throttle_mass_flow

V_ADD_L = (0.3, 0.6, 1.2, 1.5)  # Fig. 9a
DELTA_D = (2.5, 3.18, 3.25, 3.86)  # Fig. 9b
C_L_PER_S_BAR = (0.46, 0.68, 0.91, 1.37)  # Fig. 9c
SLOW_SPEED = 0.16e-3  # m/s
STROKE = 0.06  # m either side of ride height
SINE_HZ, SINE_AMPLITUDE = 3.2, 0.025


def air_spring_force(p: seat.SeatParameters, load: float = 100.0) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """V_add [L] -> (z - ride height [m], F_as [N]) over a stroke down and up at SLOW_SPEED."""
    fs = 10.0
    n = round(STROKE / SLOW_SPEED * fs)
    path = np.concatenate([np.linspace(0, STROKE, n), np.linspace(STROKE, -STROKE, 2 * n), np.linspace(-STROKE, 0, n)])
    out = {}
    for v in V_ADD_L:
        q = p.replace(V_add=v * 1e-3, reservoir=True)
        sim = seat.simulate_prescribed(q, q.ride_height + path, fs, load, switch_off=("friction", "damper", "buffers"))
        out[v] = (path, sim["F_as"].to_numpy())
    return out


def damper_forces(p: seat.SeatParameters) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """δ_d -> (relative velocity [m/s], F_d [N]) over a 3.2 Hz, ±25 mm sine of the suspension."""
    t = np.linspace(0, 1 / SINE_HZ, 400)
    v = SINE_AMPLITUDE * 2 * np.pi * SINE_HZ * np.cos(2 * np.pi * SINE_HZ * t)
    return {d: (v, damper_force(v, p.d1, p.d2, p.d3, d)) for d in DELTA_D}


FIG9C_P_AS = 8e5  # Pa: "a constant pressure in the air-spring of 8 bar" (§5.1, Fig. 9c; taken as absolute)


def throttle_flows(p: seat.SeatParameters, p_as: float = FIG9C_P_AS) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """C [L/(s bar)] -> (p_as - p_add [Pa], ṁ [kg/s], eqs. 17-20, positive into the air spring) with
    the air spring held at ``p_as`` and the reservoir's pressure raised from ambient to it (Fig. 9c:
    8 bar, the reservoir filled at 0.48 bar/min, slow enough to be quasi-static)."""
    p_add = np.linspace(p.p0, p_as, 400)
    return {c: (p_as - p_add, throttle_mass_flow(np.full_like(p_add, p_as), p_add, p.T_w, p.T_w, c * 1e-8, p.b,
                                                  p.rho_norm, p.T_norm, p.r_lam)) for c in C_L_PER_S_BAR}
