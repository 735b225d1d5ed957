"""Each force law on its own, against values worked out by hand from the paper's equations."""

from __future__ import annotations

import numpy as np
import pytest

import seat
from seat import forces

P = seat.conventional()


def test_air_spring_force_eq3():
    # 1 bar over atmospheric on A_ef through δ_as: 7.164e-3 m² · 1e5 Pa / 2.88
    assert forces.air_spring_force(2e5, P.A_ef, P.delta_as, P.p0) == pytest.approx(248.75)
    assert forces.air_spring_volume(0.0, P.A_ef, P.delta_as, P.h0) == pytest.approx(7.164e-3 * 0.042)


def test_functions_take_arrays_and_floats():
    z = np.linspace(0.0, 0.3, 7)
    F = forces.buffer_force(z, P.k_d1, P.k_d3, P.k_u1, P.k_u3, P.d_d, P.d_u)
    assert F.shape == z.shape
    assert F[3] == forces.buffer_force(z[3], P.k_d1, P.k_d3, P.k_u1, P.k_u3, P.d_d, P.d_u)


def test_damper_dissipates_at_every_velocity_and_is_asymmetric():
    v = np.linspace(-2.0, 2.0, 4001)
    F = forces.damper_force(v, P.d1, P.d2, P.d3, P.delta_d)
    power = F * v
    assert np.all(power[v != 0] < 0)
    # eq. 7: the even part of the force is the d2 term alone, -d2 u²/δ_d
    u = v / P.delta_d
    np.testing.assert_allclose(F + F[::-1], -2 * P.d2 * u**2 / P.delta_d, rtol=1e-12, atol=1e-9)
    # 0.5 m/s: u = 0.15982, F = -(5960 u + 24340 u² + 237800 u³)/3.1286
    u1 = 0.5 / 3.1286
    assert forces.damper_force(0.5, P.d1, P.d2, P.d3, P.delta_d) == pytest.approx(
        -(5960 * u1 + 24340 * u1**2 + 237800 * u1**3) / 3.1286)


def test_friction_rate_vanishes_at_saturation():
    F_sat = P.k_ff / (P.beta + P.gamma)
    assert forces.friction_rate(0.3, -F_sat, P.k_ff, P.beta, P.gamma) == pytest.approx(0.0, abs=1e-9)
    assert forces.friction_rate(-0.3, F_sat, P.k_ff, P.beta, P.gamma) == pytest.approx(0.0, abs=1e-9)
    # after a reversal the force unloads at the pre-sliding stiffness: dF/dz = -k_ff
    assert forces.friction_rate(0.1, F_sat, P.k_ff, P.beta, P.gamma) == pytest.approx(-P.k_ff * 0.1)


def test_printed_friction_law_does_not_saturate():
    """The departure of DESIGN §Physics 3: eq. 8 as printed grows without bound for β = γ."""
    def printed(v, F):
        return -P.k_ff * v + P.gamma * abs(v) * F + P.beta * v * abs(F)

    dz, F_printed, F_used = 1e-6, 0.0, 0.0
    for _ in range(20000):  # 20 mm of upward travel at 1 m/s, explicit Euler in z
        F_printed += printed(1.0, F_printed) * dz
        F_used += forces.friction_rate(1.0, F_used, P.k_ff, P.beta, P.gamma) * dz
    assert F_printed == pytest.approx(-P.k_ff * 0.02, rel=1e-9)  # -4300 N and still growing
    assert F_used == pytest.approx(-P.k_ff / (P.beta + P.gamma), rel=1e-3)


def test_buffers_restore_and_are_continuous():
    args = (P.k_d1, P.k_d3, P.k_u1, P.k_u3, P.d_d, P.d_u)
    # 10 mm into the bottom buffer: 818e6·1e-6 + 6.38e3·1e-2 = 881.8 N upwards
    assert forces.buffer_force(P.d_d - 0.01, *args) == pytest.approx(881.8)
    # 10 mm into the top buffer: 583e6·1e-6 + 63.9e3·1e-2 = 1222 N downwards (eq. 10 with d_u)
    assert forces.buffer_force(P.d_u + 0.01, *args) == pytest.approx(-1222.0)
    free = np.linspace(P.d_d, P.d_u, 50)
    assert np.all(forces.buffer_force(free, *args) == 0.0)
    assert abs(forces.buffer_force(P.d_d - 1e-9, *args)) < 1e-5
    assert abs(forces.buffer_force(P.d_u + 1e-9, *args)) < 1e-4


def test_flow_function_iso6358():
    b, r_lam = P.b, P.r_lam
    r = np.linspace(b + 1e-6, r_lam, 200)
    np.testing.assert_allclose(forces.flow_function(r, b, r_lam), np.sqrt(1 - ((r - b) / (1 - b)) ** 2),
                               rtol=1e-12)
    assert forces.flow_function(0.2, b, r_lam) == 1.0
    assert forces.flow_function(b, b, r_lam) == 1.0
    assert forces.flow_function(1.0, b, r_lam) == 0.0
    # continuous at r_lam, linear above it
    eps = 1e-12
    assert forces.flow_function(r_lam + eps, b, r_lam) == pytest.approx(
        forces.flow_function(r_lam, b, r_lam), rel=1e-6)
    mid = 0.5 * (r_lam + 1)
    assert forces.flow_function(mid, b, r_lam) == pytest.approx(0.5 * forces.flow_function(r_lam, b, r_lam))


def test_throttle_flow_direction_and_choked_value():
    q = seat.modified()
    args = (q.C, q.b, q.rho_norm, q.T_norm, q.r_lam)
    into = forces.throttle_mass_flow(5e5, 6e5, 293.0, 300.0, *args)
    out = forces.throttle_mass_flow(6e5, 5e5, 300.0, 293.0, *args)
    assert into > 0 and out == pytest.approx(-into)
    assert forces.throttle_mass_flow(5e5, 5e5, 293.0, 293.0, *args) == 0.0
    # choked (p_down <= b p_up): C p_up ρ_norm √(T_norm/T_up), whatever p_down
    choked = 1.322e-8 * 8e5 * 1.293 * np.sqrt(293.0 / 310.0)
    assert forces.throttle_mass_flow(3e5, 8e5, 290.0, 310.0, *args) == pytest.approx(choked, rel=1e-12)
    assert forces.throttle_mass_flow(1e5, 8e5, 290.0, 310.0, *args) == pytest.approx(choked, rel=1e-12)
    # subcritical: the ISO 6358 φ of the pressure ratio
    r = 6e5 / 8e5
    expected = 1.322e-8 * 8e5 * 1.293 * np.sqrt(293.0 / 300.0) * np.sqrt(1 - ((r - 0.5) / 0.5) ** 2)
    assert forces.throttle_mass_flow(8e5, 6e5, 300.0, 290.0, *args) == pytest.approx(-expected, rel=1e-12)


def test_closed_adiabatic_air_spring_obeys_p_v_kappa():
    # eq. 4 without heat transfer: dp/p = -κ dV/V
    rate = forces.air_spring_pressure_rate(5e5, 6e-4, 1e-5, 293.0, 0.0, 1.4, 287.0, 0.1, 0.0, 293.0)
    assert rate == pytest.approx(-1.4 * 5e5 * 1e-5 / 6e-4)


def test_heat_transfer_cools_a_hot_closed_volume():
    # eq. 4 at constant volume: V dp/dt = -(κ-1) A α (T - T_w)
    rate = forces.air_spring_pressure_rate(5e5, 6e-4, 0.0, 303.0, 0.0, 1.4, 287.0, 0.1, 25.0, 293.0)
    assert rate == pytest.approx(-0.4 * 0.1 * 25.0 * 10.0 / 6e-4)


def test_gravity_eq12():
    assert forces.gravity_force(100.0, 7.0, 9.81) == pytest.approx(-1049.67)
