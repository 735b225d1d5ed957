"""Static equilibrium, initial state and the linearised air-spring stiffness (DESIGN §Physics 6).

The seat is levelled at mid travel for its load: the air mass is set so that at z = ride height,
at rest and at wall temperature, the air-spring force carries the load (eq. 2 with the
velocity-dependent forces zero, eq. 3 solved for the pressure). The reservoir, when fitted, is at
the same pressure and temperature.
"""

from __future__ import annotations

from dataclasses import dataclass

from seat.forces import air_spring_volume
from seat.parameters import ParameterError, SeatParameters


@dataclass(frozen=True)
class InitialState:
    """The model's states at t = 0, SI."""

    z: float  # relative displacement [m]
    z_dot: float  # relative velocity [m/s]
    F_ff: float  # friction force [N]
    p_as: float  # air-spring pressure [Pa]
    p_add: float  # reservoir pressure [Pa] (p_as when there is no reservoir)
    m_as: float  # air mass in the air spring [kg]
    m_add: float  # air mass in the reservoir [kg] (0 when there is no reservoir)


def static_pressure(p: SeatParameters, load_mass: float) -> float:
    """Absolute air-spring pressure that carries ``load_mass`` + m_s at rest [Pa] (eqs. 2, 3, 12)."""
    if not load_mass > 0:
        raise ParameterError(f"parameter load_mass: must be > 0 kg, got {load_mass!r}")
    return p.p0 + (load_mass + p.m_s) * p.g * p.delta_as / p.A_ef


def initial_state(p: SeatParameters, load_mass: float, z: float | None = None,
                  ride_height: float | None = None) -> InitialState:
    """States at t = 0: levelled at ride height for ``load_mass``, then (optionally) moved to ``z``.

    ``ride_height`` [m] levels the seat elsewhere than mid travel (a user's height adjustment).

    The air masses are those of the equilibrium at ride height and wall temperature; a start at
    another ``z`` [m] compresses or expands that air isothermally, as a seat held there long
    enough would be (with the reservoir, if fitted, at the same pressure through its throttle).
    """
    p_ride = static_pressure(p, load_mass)
    ride = p.ride_height if ride_height is None else float(ride_height)
    if not p.d_d < ride < p.d_u:
        raise ParameterError(f"parameter ride_height: {ride!r} m is outside the free travel ({p.d_d}, {p.d_u}) m")
    V_ride = float(air_spring_volume(ride, p.A_ef, p.delta_as, p.h0))
    V_add = p.V_add if p.reservoir else 0.0
    m_total = p_ride * (V_ride + V_add) / (p.R * p.T_w)
    z0 = ride if z is None else float(z)
    V0 = float(air_spring_volume(z0, p.A_ef, p.delta_as, p.h0))
    if not V0 > 0:
        raise ParameterError(f"parameter z: air-spring volume at z = {z0!r} m is not positive")
    p_start = m_total * p.R * p.T_w / (V0 + V_add)
    m_add = m_total * V_add / (V0 + V_add)
    return InitialState(z=z0, z_dot=0.0, F_ff=0.0, p_as=p_start, p_add=p_start,
                        m_as=m_total - m_add, m_add=m_add)


def linear_stiffness(p: SeatParameters, load_mass: float, polytropic: float | None = None,
                     reservoir_open: bool = False) -> float:
    """Air-spring stiffness at ride height, linearised, in the suspension's coordinate [N/m].

    k = n p (A_ef/δ_as)² / V, with n = κ (adiabatic, the default) or 1 (isothermal); V is the
    air-spring volume, or with ``reservoir_open`` the air spring and reservoir together (an
    unrestricted throttle).
    """
    n = p.kappa if polytropic is None else polytropic
    V = float(air_spring_volume(p.ride_height, p.A_ef, p.delta_as, p.h0))
    if reservoir_open and p.reservoir:
        V += p.V_add
    return n * static_pressure(p, load_mass) * (p.A_ef / p.delta_as) ** 2 / V
