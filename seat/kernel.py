"""The compiled integrator: fixed-step SSP-RK3 (Shu-Osher), aligned to the input samples.

Each input sample interval is split into ``n_sub`` equal steps of the three-stage, third-order
strong-stability-preserving Runge-Kutta scheme (stages at t, t + h, t + h/2). The friction's
|v|, the buffers' contact and the throttle's regimes make the right-hand side only piecewise
smooth, which limits any scheme's observed order to about two at a 1 ms step; classical RK4 was
measured to give the same errors at 4/3 of the cost (docs/model.md, "Integrator"). The shaker's platform
acceleration is held first-order (linear) between samples; a prescribed suspension motion is
interpolated as a cubic Hermite curve through the sampled z and dz/dt, so that the interpolated
velocity is the derivative of the interpolated displacement. States are carried as tuples of
floats (no small arrays inside the loop), which numba keeps in registers.

State y = (z, v, F_ff, p_as, p_add, m_as, m_add): relative displacement [m] and velocity [m/s]
(eq. 2), friction force [N] (eq. 8), pressures [Pa] (eqs. 13, 15), air masses [kg] (the
integrals of ṁ in eqs. 14 and 16, with the reservoir losing what the air spring gains).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.np.unsafe.ndarray import to_fixed_tuple

from seat.forces import (
    air_spring_force,
    air_spring_pressure_rate,
    air_spring_volume,
    buffer_force,
    damper_force,
    friction_rate,
    gas_temperature,
    reservoir_pressure_rate,
    throttle_mass_flow,
    upstream_temperature,
)

# fastmath limited to reciprocals and fused multiply-add (no reassociation, no NaN/inf
# assumptions): divisions by parameters become multiplications hoisted out of the loop.
FASTMATH = {"arcp", "contract"}
_JIT = {"cache": True, "error_model": "numpy", "fastmath": FASTMATH}
_INLINE = _JIT | {"inline": "always"}  # helpers: no call (and no array refcount) per stage

# layout of the parameter vector built by seat.simulate.parameter_vector
(A_EF, DELTA_AS, H0, A_AS, ALPHA_AS, D1, D2, D3, DELTA_D, K_FF, BETA, GAMMA, K_D1, K_D3, K_U1,
 K_U3, D_D, D_U, M_TOT, G, P0, KAPPA, R, T_W, V_ADD, A_ADD, ALPHA_ADD, C, B, RHO_NORM, T_NORM,
 R_LAM, RESERVOIR, INERTIA_RATIO) = range(34)
N_PARAMS = 34

# output columns, in order
COLUMNS = ("z", "z_dot", "x_ddot", "F_as", "F_d", "F_ff", "F_b", "p_as", "p_add", "m_as", "m_add",
           "mdot", "T_as", "T_add")


@njit(**_INLINE)
def _gas_rates(z, v, F, p_as, p_add, m_as, m_add, P):
    """(dF_ff/dt, dp_as/dt, dp_add/dt, ṁ) at one state."""
    V_as = air_spring_volume(z, P[A_EF], P[DELTA_AS], P[H0])
    V_dot = P[A_EF] * v / P[DELTA_AS]
    T_as = gas_temperature(p_as, V_as, m_as, P[R])
    if P[RESERVOIR] > 0.0:
        T_add = gas_temperature(p_add, P[V_ADD], m_add, P[R])
        mdot = throttle_mass_flow(p_as, p_add, T_as, T_add, P[C], P[B], P[RHO_NORM], P[T_NORM],
                                  P[R_LAM])
        enthalpy = mdot * upstream_temperature(p_as, p_add, T_as, T_add)
        p_add_dot = reservoir_pressure_rate(P[V_ADD], T_add, enthalpy, P[KAPPA], P[R], P[A_ADD],
                                            P[ALPHA_ADD], P[T_W])
    else:
        mdot = 0.0
        enthalpy = 0.0
        p_add_dot = 0.0
    p_as_dot = air_spring_pressure_rate(p_as, V_as, V_dot, T_as, enthalpy, P[KAPPA], P[R], P[A_AS],
                                        P[ALPHA_AS], P[T_W])
    F_dot = friction_rate(v, F, P[K_FF], P[BETA], P[GAMMA])
    return F_dot, p_as_dot, p_add_dot, mdot


@njit(**_INLINE)
def _suspension_force(z, v, F, p_as, P):
    """F_as + F_d + F_ff + F_b: what the suspension exerts on the suspended mass [N]."""
    return (air_spring_force(p_as, P[A_EF], P[DELTA_AS], P[P0])
            + damper_force(v, P[D1], P[D2], P[D3], P[DELTA_D])
            + F
            + buffer_force(z, P[K_D1], P[K_D3], P[K_U1], P[K_U3], P[D_D], P[D_U]))


@njit(**_INLINE)
def _shaker_rates(y, a_s, P):
    """dy/dt on the shaker; ``a_s`` is the platform acceleration [m/s²] (eq. 2 in z).

    INERTIA_RATIO = M/(M + m_sh) adds the shear mechanism's inertia m_sh moving with z (a
    plant effect the paper's model neglects; 1 in the model): (M + m_sh) z̈ = ΣF - M g - M ẍ_s.
    """
    z, v, F, p_as, p_add, m_as, m_add = y
    F_dot, p_as_dot, p_add_dot, mdot = _gas_rates(z, v, F, p_as, p_add, m_as, m_add, P)
    acc = P[INERTIA_RATIO] * (_suspension_force(z, v, F, p_as, P) / P[M_TOT] - P[G] - a_s)
    return (v, acc, F_dot, p_as_dot, p_add_dot, mdot, -mdot)


@njit(**_INLINE)
def _axpy7(y, c, k):
    return (y[0] + c * k[0], y[1] + c * k[1], y[2] + c * k[2], y[3] + c * k[3], y[4] + c * k[4],
            y[5] + c * k[5], y[6] + c * k[6])


@njit(**_INLINE)
def _sum7(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4], a[5] + b[5], a[6] + b[6])


@njit(**_INLINE)
def _ssprk3_7(y, h, k1, k2, k3):
    """Shu-Osher SSP-RK3 update from stages at t (k1), t + h (k2), t + h/2 (k3)."""
    w = h / 6.0
    return (y[0] + w * (k1[0] + k2[0] + 4.0 * k3[0]), y[1] + w * (k1[1] + k2[1] + 4.0 * k3[1]),
            y[2] + w * (k1[2] + k2[2] + 4.0 * k3[2]), y[3] + w * (k1[3] + k2[3] + 4.0 * k3[3]),
            y[4] + w * (k1[4] + k2[4] + 4.0 * k3[4]), y[5] + w * (k1[5] + k2[5] + 4.0 * k3[5]),
            y[6] + w * (k1[6] + k2[6] + 4.0 * k3[6]))


@njit(**_INLINE)
def _write_outputs(out, k, y, x_ddot, mdot, P):
    """Row k of the outputs at state y; x_ddot and ṁ come from the step's first stage."""
    z, v, F, p_as, p_add, m_as, m_add = y
    V_as = air_spring_volume(z, P[A_EF], P[DELTA_AS], P[H0])
    T_as = gas_temperature(p_as, V_as, m_as, P[R])
    out[k, 0] = z
    out[k, 1] = v
    out[k, 2] = x_ddot
    out[k, 3] = air_spring_force(p_as, P[A_EF], P[DELTA_AS], P[P0])
    out[k, 4] = damper_force(v, P[D1], P[D2], P[D3], P[DELTA_D])
    out[k, 5] = F
    out[k, 6] = buffer_force(z, P[K_D1], P[K_D3], P[K_U1], P[K_U3], P[D_D], P[D_U])
    out[k, 7] = p_as
    out[k, 9] = m_as
    out[k, 11] = mdot
    out[k, 12] = T_as
    if P[RESERVOIR] > 0.0:
        T_add = gas_temperature(p_add, P[V_ADD], m_add, P[R])
        out[k, 8] = p_add
        out[k, 10] = m_add
        out[k, 13] = T_add
    else:
        out[k, 8] = np.nan
        out[k, 10] = np.nan
        out[k, 13] = np.nan


@njit(**_JIT)
def run_shaker(params, a_s, fs, n_sub, y0, out):
    """Integrate the seat on the shaker driven by the platform acceleration ``a_s`` [m/s²] at fs.

    Writes one row of :data:`COLUMNS` per input sample into ``out`` (len(a_s) × 14); row k is the
    state at t = k/fs. ``x_ddot`` is the seat's absolute acceleration z̈ + ẍ_s (ΣF/M - g without
    shear inertia).
    """
    n = a_s.shape[0]
    P = to_fixed_tuple(params, N_PARAMS)  # a tuple of locals: loop-invariant, kept in registers
    h = 1.0 / (fs * n_sub)
    y = (y0[0], y0[1], y0[2], y0[3], y0[4], y0[5], y0[6])
    for k in range(n):
        a0 = a_s[k]
        k1 = _shaker_rates(y, a0, P)
        # x_ddot = z_ddot + a_s
        _write_outputs(out, k, y, k1[1] + a0, k1[5], P)
        if k == n - 1:
            break
        da = (a_s[k + 1] - a0) / n_sub
        for j in range(n_sub):
            a_start = a0 + j * da
            a_mid = a_start + 0.5 * da
            a_end = a_start + da
            if j > 0:
                k1 = _shaker_rates(y, a_start, P)
            k2 = _shaker_rates(_axpy7(y, h, k1), a_end, P)
            k3 = _shaker_rates(_axpy7(y, 0.25 * h, _sum7(k1, k2)), a_mid, P)
            y = _ssprk3_7(y, h, k1, k2, k3)


@njit(**_INLINE)
def _hermite(z0, v0, z1, v1, dt, s):
    """Cubic Hermite position and velocity at fraction s of a sample interval dt."""
    s2 = s * s
    s3 = s2 * s
    z = ((2 * s3 - 3 * s2 + 1) * z0 + (s3 - 2 * s2 + s) * dt * v0 + (-2 * s3 + 3 * s2) * z1
         + (s3 - s2) * dt * v1)
    v = ((6 * s2 - 6 * s) * z0 / dt + (3 * s2 - 4 * s + 1) * v0 + (-6 * s2 + 6 * s) * z1 / dt
         + (3 * s2 - 2 * s) * v1)
    return z, v


@njit(**_INLINE)
def _prescribed_rates(y, z, v, P):
    F_dot, p_as_dot, p_add_dot, mdot = _gas_rates(z, v, y[2], y[3], y[4], y[5], y[6], P)
    return (0.0, 0.0, F_dot, p_as_dot, p_add_dot, mdot, -mdot)


@njit(**_JIT)
def run_prescribed(params, z_in, v_in, fs, n_sub, y0, out):
    """Integrate forces and gas states for a prescribed suspension motion z(t), dz/dt at fs.

    The rig moves the lower part and holds the upper part on a load cell, so z and v are inputs.
    Writes rows of :data:`COLUMNS` into ``out``; ``x_ddot`` is NaN (the mass does not move).
    """
    n = z_in.shape[0]
    P = to_fixed_tuple(params, N_PARAMS)
    dt = 1.0 / fs
    h = dt / n_sub
    y = (z_in[0], v_in[0], y0[2], y0[3], y0[4], y0[5], y0[6])
    for k in range(n):
        k1 = _prescribed_rates(y, y[0], y[1], P)
        _write_outputs(out, k, y, np.nan, k1[5], P)
        if k == n - 1:
            break
        z0, v0, z1, v1 = z_in[k], v_in[k], z_in[k + 1], v_in[k + 1]
        for j in range(n_sub):
            s0 = j / n_sub
            za, va = _hermite(z0, v0, z1, v1, dt, s0)
            zm, vm = _hermite(z0, v0, z1, v1, dt, s0 + 0.5 / n_sub)
            ze, ve = _hermite(z0, v0, z1, v1, dt, s0 + 1.0 / n_sub)
            if j > 0:
                k1 = _prescribed_rates(y, za, va, P)
            k2 = _prescribed_rates(_axpy7(y, h, k1), ze, ve, P)
            k3 = _prescribed_rates(_axpy7(y, 0.25 * h, _sum7(k1, k2)), zm, vm, P)
            y = _ssprk3_7(y, h, k1, k2, k3)
        y = (z1, v1, y[2], y[3], y[4], y[5], y[6])
