"""Force laws and gas equations of the seat model, each on its own (paper eqs. 3-20).

Every function is a numba ufunc: it takes floats or numpy arrays (broadcast like any ufunc),
and the compiled simulator calls the very same code for its scalar states, so identification and
simulation cannot drift apart. Coordinates: z = x - x_s is the suspension's relative
displacement [m] (free travel d_d < z < d_u), v = dz/dt [m/s]. A force is positive upwards on the
suspended mass. Where the implemented form departs from the printed equation the docstring says
so; docs/model.md lists each departure with the test that shows it.
"""

from __future__ import annotations

import math

from numba import float64, vectorize

_F = float64
_FASTMATH = {"arcp", "contract"}  # as seat.kernel.FASTMATH


@vectorize(cache=True, fastmath=_FASTMATH)
def air_spring_force(p_as, A_ef, delta_as, p0):
    """Air-spring force on the suspended mass, eq. 3: F_as = A_ef (p_as - p0) / δ_as [N].

    Eq. 3 is missing from the printed text; this form follows from virtual work with eq. 5.
    """
    return A_ef * (p_as - p0) / delta_as


@vectorize(cache=True, fastmath=_FASTMATH)
def air_spring_volume(z, A_ef, delta_as, h0):
    """Air-spring volume, eq. 5: V_as = A_ef (z/δ_as + h0) [m³]."""
    return A_ef * (z / delta_as + h0)


@vectorize(cache=True, fastmath=_FASTMATH)
def gas_temperature(p, V, m, R):
    """Ideal-gas temperature, eqs. 6, 14, 16: T = p V / (m R) [K], m the current air mass."""
    return p * V / (m * R)


@vectorize(cache=True, fastmath=_FASTMATH)
def air_spring_pressure_rate(p_as, V_as, V_as_dot, T_as, enthalpy_in, kappa, R, A_as, alpha_as, T_w):
    """dp_as/dt from eq. 13 (eq. 4 when ``enthalpy_in`` = 0) [Pa/s].

    ṗ V + κ p V̇ + (κ-1) A α (T - T_w) = κ R ṁ T, with ``enthalpy_in`` = ṁ·T_up [kg K/s], ṁ
    positive into the air spring and T_up the temperature of the volume it comes from.
    """
    return (kappa * R * enthalpy_in - kappa * p_as * V_as_dot
            - (kappa - 1.0) * A_as * alpha_as * (T_as - T_w)) / V_as


@vectorize(cache=True, fastmath=_FASTMATH)
def reservoir_pressure_rate(V_add, T_add, enthalpy_in, kappa, R, A_add, alpha_add, T_w):
    """dp_add/dt from eq. 15 [Pa/s]: ṗ V_add + (κ-1) A α (T - T_w) = -κ R ṁ T.

    ``enthalpy_in`` = ṁ·T_up with ṁ positive into the air spring, that is out of the reservoir.
    """
    return (-kappa * R * enthalpy_in - (kappa - 1.0) * A_add * alpha_add * (T_add - T_w)) / V_add


@vectorize(cache=True, fastmath=_FASTMATH)
def scaled_flow_squared(p_up, p_down, b, r_lam):
    """(p_up·φ(p_down/p_up))² [Pa²], see :func:`flow_function`, written without the ratio.

    The throttle's mass flow is proportional to p_up·φ; in this form the simulator needs no
    division for r and one square root for √(T_norm/T_up)·p_up·φ.
    """
    if p_down <= b * p_up:
        return p_up * p_up
    if p_down <= r_lam * p_up:
        q = (p_down - b * p_up) / (1.0 - b)
        return (p_up - q) * (p_up + q)
    x = (r_lam - b) / (1.0 - b)
    lam = (p_up - p_down) / (1.0 - r_lam)
    return (1.0 - x * x) * lam * lam


@vectorize(cache=True, fastmath=_FASTMATH)
def flow_function(r, b, r_lam):
    """ISO 6358 flow function φ(r) of the pressure ratio r = p_down/p_up (eqs. 17-20).

    φ = 1 for r <= b (choked, eqs. 18, 20); √(1 - ((r-b)/(1-b))²) for b < r <= r_lam (eqs. 17,
    19); above r_lam, linear in 1 - r down to φ(1) = 0 (laminar, ISO 6358-3), so that dφ/dr stays
    finite at equal pressures. r_lam is a regularisation the paper does not have.
    """
    return math.sqrt(scaled_flow_squared(1.0, r, b, r_lam))


@vectorize(cache=True, fastmath=_FASTMATH)
def upstream_temperature(p_as, p_add, T_as, T_add):
    """Temperature of the air that flows: that of the volume at the higher pressure [K]."""
    return T_add if p_add > p_as else T_as


@vectorize(cache=True, fastmath=_FASTMATH)
def throttle_mass_flow(p_as, p_add, T_as, T_add, C, b, rho_norm, T_norm, r_lam):
    """Mass flow through the throttle into the air spring, eqs. 17-20 [kg/s].

    ṁ = C p_up ρ_norm √(T_norm/T_up) φ(p_down/p_up), from the higher to the lower pressure, so
    positive when p_add > p_as. The printed eqs. 17-18 give the flow out of the air spring a
    positive sign, against eq. 13; here the sign follows eq. 13.
    """
    if p_add > p_as:
        sign, p_up, p_down, T_up = 1.0, p_add, p_as, T_add
    elif p_add < p_as:
        sign, p_up, p_down, T_up = -1.0, p_as, p_add, T_as
    else:
        return 0.0
    return sign * C * rho_norm * math.sqrt(T_norm / T_up * scaled_flow_squared(p_up, p_down, b, r_lam))


@vectorize(cache=True, fastmath=_FASTMATH)
def damper_force(v, d1, d2, d3, delta_d):
    """Shock-absorber force, eq. 7 as printed [N], with u = v/δ_d the damper's own velocity.

    F_d = -(d3 u³ + d2 u² + d1 u)/δ_d. The d2 u² term is the rebound/compression asymmetry; with
    d2² < 4 d1 d3 the force always opposes the motion.
    """
    u = v / delta_d
    return -(u * (d1 + u * (d2 + u * d3))) / delta_d


@vectorize(cache=True, fastmath=_FASTMATH)
def friction_rate(v, F_ff, k_ff, beta, gamma):
    """Bouc-Wen friction, eq. 8 with the sign of the γ term corrected [N/s].

    dF_ff/dt = -k_ff v - γ|v| F_ff + β v |F_ff|, which saturates at |F_ff| = k_ff/(β+γ). As
    printed (+γ|v|F_ff) the force grows without bound for β = γ.
    """
    return -k_ff * v - gamma * abs(v) * F_ff + beta * v * abs(F_ff)


@vectorize(cache=True, fastmath=_FASTMATH)
def buffer_force(z, k_d1, k_d3, k_u1, k_u3, d_d, d_u):
    """End-stop buffer force F_b = F_bd + F_bu, eqs. 9-11 with restoring signs [N].

    Bottom (z < d_d): -(k_d3 e³ + k_d1 e), e = z - d_d < 0, pushes up; top (z > d_u):
    -(k_u3 e³ + k_u1 e), e = z - d_u > 0, pushes down. As printed, eqs. 9-10 push the wrong way
    and eq. 10's cubic term has d_d where d_u is meant.
    """
    if z < d_d:
        e = z - d_d
        return -e * (k_d1 + k_d3 * e * e)
    if z > d_u:
        e = z - d_u
        return -e * (k_u1 + k_u3 * e * e)
    return 0.0


@vectorize(cache=True, fastmath=_FASTMATH)
def suspension_force(z, v, F_ff, p_as, A_ef, delta_as, p0, d1, d2, d3, delta_d, k_d1, k_d3, k_u1, k_u3, d_d, d_u):
    """What the suspension exerts on the suspended mass, F_as + F_d + F_ff + F_b (eq. 2) [N]:
    eqs. 3, 7, the friction force F_ff (eq. 8's state) and eqs. 9-11. On the characterisation
    rig it is what the load cell on the held upper part reads."""
    return (air_spring_force(p_as, A_ef, delta_as, p0) + damper_force(v, d1, d2, d3, delta_d) + F_ff
            + buffer_force(z, k_d1, k_d3, k_u1, k_u3, d_d, d_u))


@vectorize(cache=True, fastmath=_FASTMATH)
def gravity_force(m, m_s, g):
    """Gravity on the suspended mass, eq. 12: F_g = -(m + m_s) g [N] (eq. 2's F_a)."""
    return -(m + m_s) * g
