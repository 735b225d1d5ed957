"""An independent implementation of the seat model for checking the compiled simulator.

Plain Python and numpy, integrated by scipy's solve_ivp. It shares nothing with ``seat``'s code
but the parameter values: the equations (paper eqs. 2-20 in the forms of docs/model.md) and the
static equilibrium are written out again here from the paper. The platform acceleration is
interpolated linearly between samples, as the simulator does.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from seat import SeatParameters


def equilibrium(p: SeatParameters, load: float) -> tuple[float, float, float, float]:
    """(z_ride, p_static, m_as, m_add): mid travel, and the air that carries the load there."""
    z_ride = (p.d_d + p.d_u) / 2
    p_static = p.p0 + (load + p.m_s) * p.g * p.delta_as / p.A_ef
    V_ride = p.A_ef * (z_ride / p.delta_as + p.h0)
    m_as = p_static * V_ride / (p.R * p.T_w)
    m_add = p_static * p.V_add / (p.R * p.T_w) if p.reservoir else 0.0
    return z_ride, p_static, m_as, m_add


class ReferenceSeat:
    """The seat on the shaker, as a right-hand side for solve_ivp."""

    def __init__(self, p: SeatParameters, load: float, t: np.ndarray, a_s: np.ndarray):
        self.p, self.M, self.t, self.a_s = p, load + p.m_s, t, a_s

    def flow_into_air_spring(self, p_as: float, p_add: float, T_as: float, T_add: float) -> float:
        p = self.p
        if p_as == p_add:
            return 0.0
        if p_add > p_as:
            up, down, T_up, direction = p_add, p_as, T_add, 1.0
        else:
            up, down, T_up, direction = p_as, p_add, T_as, -1.0
        r = down / up
        if r <= p.b:
            phi = 1.0
        elif r <= p.r_lam:
            phi = math.sqrt(1 - ((r - p.b) / (1 - p.b)) ** 2)
        else:
            phi = math.sqrt(1 - ((p.r_lam - p.b) / (1 - p.b)) ** 2) * (1 - r) / (1 - p.r_lam)
        return direction * p.C * up * p.rho_norm * math.sqrt(p.T_norm / T_up) * phi

    def forces(self, z: float, v: float, F_ff: float, p_as: float) -> float:
        p = self.p
        F_as = p.A_ef * (p_as - p.p0) / p.delta_as
        u = v / p.delta_d
        F_d = -(p.d3 * u**3 + p.d2 * u**2 + p.d1 * u) / p.delta_d
        F_b = 0.0
        if z < p.d_d:
            F_b = -(p.k_d3 * (z - p.d_d) ** 3 + p.k_d1 * (z - p.d_d))
        elif z > p.d_u:
            F_b = -(p.k_u3 * (z - p.d_u) ** 3 + p.k_u1 * (z - p.d_u))
        return F_as + F_d + F_ff + F_b

    def rhs(self, t: float, y: np.ndarray) -> list[float]:
        p = self.p
        z, v, F_ff, p_as = y[0], y[1], y[2], y[3]
        a_s = float(np.interp(t, self.t, self.a_s))
        V_as = p.A_ef * (z / p.delta_as + p.h0)
        V_dot = p.A_ef * v / p.delta_as
        if p.reservoir:
            p_add, m_as, m_add = y[4], y[5], y[6]
            T_as = p_as * V_as / (m_as * p.R)
            T_add = p_add * p.V_add / (m_add * p.R)
            mdot = self.flow_into_air_spring(p_as, p_add, T_as, T_add)
            T_flow = T_add if mdot > 0 else T_as
        else:
            T_as = p_as * V_as / (self._m_as * p.R)
            mdot, T_flow = 0.0, T_as
        dp_as = (p.kappa * p.R * mdot * T_flow - p.kappa * p_as * V_dot
                 - (p.kappa - 1) * p.A_as * p.alpha_as * (T_as - p.T_w)) / V_as
        dF = -p.k_ff * v - p.gamma * abs(v) * F_ff + p.beta * v * abs(F_ff)
        dv = self.forces(z, v, F_ff, p_as) / self.M - p.g - a_s
        out = [v, dv, dF, dp_as]
        if p.reservoir:
            dp_add = (-p.kappa * p.R * mdot * T_flow
                      - (p.kappa - 1) * p.A_add * p.alpha_add * (T_add - p.T_w)) / p.V_add
            out += [dp_add, mdot, -mdot]
        return out

    def initial(self) -> np.ndarray:
        z_ride, p_static, m_as, m_add = equilibrium(self.p, self.M - self.p.m_s)
        self._m_as = m_as
        y = [z_ride, 0.0, 0.0, p_static]
        if self.p.reservoir:
            y += [p_static, m_as, m_add]
        return np.array(y)

    def scales(self) -> np.ndarray:
        """Typical magnitude of each state, for absolute tolerances."""
        s = [1e-2, 1e-1, 50.0, 5e5]
        if self.p.reservoir:
            s += [5e5, 4e-3, 8e-3]
        return np.array(s)


def simulate_reference(p: SeatParameters, a_s: np.ndarray, fs: float, load: float, *,
                       method: str = "LSODA", rtol: float = 1e-6, max_step: float | None = None):
    """Integrate the reference model; returns (z, v, x_ddot, F_ff, p_as) at the sample times."""
    t = np.arange(a_s.size) / fs
    seat = ReferenceSeat(p, load, t, np.asarray(a_s, dtype=float))
    y0 = seat.initial()
    sol = solve_ivp(seat.rhs, (t[0], t[-1]), y0, method=method, t_eval=t, rtol=rtol,
                    atol=rtol * seat.scales(), max_step=max_step or 1.0 / fs)
    if not sol.success:
        raise RuntimeError(f"reference integration failed: {sol.message}")
    z, v, F_ff, p_as = sol.y[0], sol.y[1], sol.y[2], sol.y[3]
    x_ddot = np.array([seat.forces(*s) for s in zip(z, v, F_ff, p_as, strict=True)]) / seat.M - p.g
    return {"z": z, "z_dot": v, "x_ddot": x_ddot, "F_ff": F_ff, "p_as": p_as}
