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

State y = (z, v, F_ff, p_as, p_add, m_as, m_add), as :data:`seat.layout.STATE` names it:
relative displacement [m] and velocity [m/s] (eq. 2), friction force [N] (eq. 8), pressures [Pa]
(eqs. 13, 15), air masses [kg] (the integrals of ṁ in eqs. 14 and 16, with the reservoir losing
what the air spring gains). The rate functions unpack and return it in that order; the tuple
arithmetic and the parameter vector's layout are generated (:mod:`seat.layout`).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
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
    suspension_force,
    throttle_mass_flow,
    upstream_temperature,
)
from seat.layout import N_PARAMS, N_STATE, O_INDEX, P_INDEX, S_INDEX, tuple_helpers

# fastmath limited to reciprocals and fused multiply-add (no reassociation, no NaN/inf
# assumptions): divisions by parameters become multiplications hoisted out of the loop.
FASTMATH = {"arcp", "contract"}
_JIT = {"cache": True, "error_model": "numpy", "fastmath": FASTMATH, "nogil": True}  # threads: seat.parallel
_INLINE = _JIT | {"inline": "always"}  # helpers: no call (and no array refcount) per stage

# the parameter vector's slots, by name (seat.layout generates the layout from SeatParameters)
(A_EF, DELTA_AS, H0, A_AS, ALPHA_AS, D1, D2, D3, DELTA_D, K_FF, BETA, GAMMA, K_D1, K_D3, K_U1,
 K_U3, D_D, D_U, M_TOT, G, P0, KAPPA, R, T_W, V_ADD, A_ADD, ALPHA_ADD, C, B, RHO_NORM, T_NORM,
 R_LAM, RESERVOIR, INERTIA_RATIO, C_PLANT) = (P_INDEX[name] for name in (
    "A_ef", "delta_as", "h0", "A_as", "alpha_as", "d1", "d2", "d3", "delta_d", "k_ff", "beta",
    "gamma", "k_d1", "k_d3", "k_u1", "k_u3", "d_d", "d_u", "M_tot", "g", "p0", "kappa", "R", "T_w",
    "V_add", "A_add", "alpha_add", "C", "b", "rho_norm", "T_norm", "r_lam", "reservoir",
    "inertia_ratio", "c_plant"))
# output columns, by name
(O_Z, O_Z_DOT, O_X_DDOT, O_F_AS, O_F_D, O_F_FF, O_F_B, O_P_AS, O_P_ADD, O_M_AS, O_M_ADD, O_MDOT,
 O_T_AS, O_T_ADD) = (O_INDEX[name] for name in (
    "z", "z_dot", "x_ddot", "F_as", "F_d", "F_ff", "F_b", "p_as", "p_add", "m_as", "m_add", "mdot",
    "T_as", "T_add"))
V_STATE, M_AS_STATE = S_INDEX["v"], S_INDEX["m_as"]  # the rates' entries that are z̈ and ṁ (and v's in y)
Z_STATE = S_INDEX["z"]

# the state arithmetic on STATE tuples (_axpy, _sum, _ssprk3, _with_motion), generated for its length
_helpers: dict[str, object] = {}
exec(compile(tuple_helpers(), "<seat.layout.tuple_helpers>", "exec"), _helpers)
_axpy, _sum, _ssprk3, _with_motion = (njit(inline="always", fastmath=FASTMATH, error_model="numpy")(_helpers[n])
                                      for n in ("_axpy", "_sum", "_ssprk3", "_with_motion"))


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
    return suspension_force(z, v, F, p_as, P[A_EF], P[DELTA_AS], P[P0], P[D1], P[D2], P[D3], P[DELTA_D],
                            P[K_D1], P[K_D3], P[K_U1], P[K_U3], P[D_D], P[D_U])


@njit(**_INLINE)
def _shaker_rates(y, a_s, P):
    """dy/dt on the shaker, in the order of STATE; ``a_s`` is the platform acceleration [m/s²] (eq. 2 in z).

    INERTIA_RATIO = M/(M + m_sh) adds the shear mechanism's inertia m_sh moving with z (1 in the
    paper's model; docs/model.md, departure 8): (M + m_sh) z̈ = ΣF - c_plant ż - M g - M ẍ_s, with
    C_PLANT the viscous damping beside the damper, the model's d_p (departure 9) and a virtual
    plant's own (0 in the paper's model).
    """
    z, v, F, p_as, p_add, m_as, m_add = y
    F_dot, p_as_dot, p_add_dot, mdot = _gas_rates(z, v, F, p_as, p_add, m_as, m_add, P)
    acc = P[INERTIA_RATIO] * ((_suspension_force(z, v, F, p_as, P) - P[C_PLANT] * v) / P[M_TOT] - P[G] - a_s)
    return (v, acc, F_dot, p_as_dot, p_add_dot, mdot, -mdot)


@njit(**_INLINE)
def _write_outputs(out, k, y, x_ddot, mdot, P):
    """Row k of the outputs at state y; x_ddot and ṁ come from the step's first stage."""
    z, v, F, p_as, p_add, m_as, m_add = y
    V_as = air_spring_volume(z, P[A_EF], P[DELTA_AS], P[H0])
    T_as = gas_temperature(p_as, V_as, m_as, P[R])
    out[k, O_Z] = z
    out[k, O_Z_DOT] = v
    out[k, O_X_DDOT] = x_ddot
    out[k, O_F_AS] = air_spring_force(p_as, P[A_EF], P[DELTA_AS], P[P0])
    out[k, O_F_D] = damper_force(v, P[D1], P[D2], P[D3], P[DELTA_D])
    out[k, O_F_FF] = F
    out[k, O_F_B] = buffer_force(z, P[K_D1], P[K_D3], P[K_U1], P[K_U3], P[D_D], P[D_U])
    out[k, O_P_AS] = p_as
    out[k, O_M_AS] = m_as
    out[k, O_MDOT] = mdot
    out[k, O_T_AS] = T_as
    if P[RESERVOIR] > 0.0:
        T_add = gas_temperature(p_add, P[V_ADD], m_add, P[R])
        out[k, O_P_ADD] = p_add
        out[k, O_M_ADD] = m_add
        out[k, O_T_ADD] = T_add
    else:
        out[k, O_P_ADD] = np.nan
        out[k, O_M_ADD] = np.nan
        out[k, O_T_ADD] = np.nan


@njit(**_INLINE)
def _shaker_interval(y, k1, a0, a1, n_sub, h, P):
    """The state one input sample later: ``n_sub`` SSP-RK3 steps of h from y, whose rates k1 at
    a0 are known, the platform acceleration linear from a0 to a1 across the interval."""
    da = (a1 - a0) / n_sub
    for j in range(n_sub):
        a_start = a0 + j * da
        a_mid = a_start + 0.5 * da
        a_end = a_start + da
        if j > 0:
            k1 = _shaker_rates(y, a_start, P)
        k2 = _shaker_rates(_axpy(y, h, k1), a_end, P)
        k3 = _shaker_rates(_axpy(y, 0.25 * h, _sum(k1, k2)), a_mid, P)
        y = _ssprk3(y, h, k1, k2, k3)
    return y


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
    y = to_fixed_tuple(y0, N_STATE)
    for k in range(n):
        a0 = a_s[k]
        k1 = _shaker_rates(y, a0, P)
        # x_ddot = z_ddot + a_s
        _write_outputs(out, k, y, k1[V_STATE] + a0, k1[M_AS_STATE], P)
        if k == n - 1:
            break
        y = _shaker_interval(y, k1, a0, a_s[k + 1], n_sub, h, P)


# what a batched run keeps of each seat's run, by column: the running sums of x_ddot [m/s²], of
# its square, and of the square of x_ddot through the weighting filter; of z [m] and its square;
# z's least and greatest value, and max |ż| [m/s]
STATISTICS = ("x_ddot_sum", "x_ddot_sq", "x_w_sq", "z_sum", "z_sq", "z_min", "z_max", "v_max")
N_STATISTICS = len(STATISTICS)


@njit(**_JIT)  # not inlined: inlined into the parallel loop, the code compiled in a process and the
# code numba loaded from its cache differed in the last bits (2e-16; tests/test_simulator.py)
def _shaker_statistics(params, a_s, fs, n_sub, y0, sos, stats):
    """:func:`run_shaker`'s integration, keeping :data:`STATISTICS` in ``stats`` instead of rows.
    ``sos`` (sections × 6, a0 = 1) is the weighting as a digital filter, run in transposed direct
    form II from rest on x_ddot as :func:`scipy.signal.sosfilt` runs it."""
    n = a_s.shape[0]
    P = to_fixed_tuple(params, N_PARAMS)
    h = 1.0 / (fs * n_sub)
    y = to_fixed_tuple(y0, N_STATE)
    n_sos = sos.shape[0]
    w = np.zeros((n_sos, 2))
    x_sum = x_sq = xw_sq = z_sum = z_sq = v_max = 0.0
    z_min = np.inf
    z_max = -np.inf
    for k in range(n):
        a0 = a_s[k]
        k1 = _shaker_rates(y, a0, P)
        x = k1[V_STATE] + a0  # x_ddot = z_ddot + a_s
        z = y[Z_STATE]
        x_sum += x
        x_sq += x * x
        z_sum += z
        z_sq += z * z
        z_min = min(z_min, z)
        z_max = max(z_max, z)
        v_max = max(v_max, abs(y[V_STATE]))
        u = x
        for j in range(n_sos):
            out = sos[j, 0] * u + w[j, 0]
            w[j, 0] = sos[j, 1] * u - sos[j, 4] * out + w[j, 1]
            w[j, 1] = sos[j, 2] * u - sos[j, 5] * out
            u = out
        xw_sq += u * u
        if k == n - 1:
            break
        y = _shaker_interval(y, k1, a0, a_s[k + 1], n_sub, h, P)
    stats[0], stats[1], stats[2], stats[3] = x_sum, x_sq, xw_sq, z_sum
    stats[4], stats[5], stats[6], stats[7] = z_sq, z_min, z_max, v_max


@njit(**(_JIT | {"parallel": True}))
def run_shaker_batch(params, a_s, fs, n_sub, y0, sos, stats):
    """Many seats on one platform record: row i of ``params`` (k × N_PARAMS), ``n_sub`` (k,) and
    ``y0`` (k × N_STATE) is one seat, whose :data:`STATISTICS` fill row i of ``stats`` (k ×
    N_STATISTICS); the rows run in parallel on numba's threads (``prange``), the record shared.
    A row's arithmetic does not depend on the others or on the threads."""
    for i in prange(params.shape[0]):
        _shaker_statistics(params[i], a_s, fs, n_sub[i], y0[i], sos, stats[i])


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
    """dy/dt for a prescribed motion z, v (in the order of STATE): the motion is an input."""
    _z, _v, F, p_as, p_add, m_as, m_add = y
    F_dot, p_as_dot, p_add_dot, mdot = _gas_rates(z, v, F, p_as, p_add, m_as, m_add, P)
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
    y = _with_motion(to_fixed_tuple(y0, N_STATE), z_in[0], v_in[0])
    for k in range(n):
        k1 = _prescribed_rates(y, z_in[k], v_in[k], P)
        _write_outputs(out, k, y, np.nan, k1[M_AS_STATE], P)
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
            k2 = _prescribed_rates(_axpy(y, h, k1), ze, ve, P)
            k3 = _prescribed_rates(_axpy(y, 0.25 * h, _sum(k1, k2)), zm, vm, P)
            y = _ssprk3(y, h, k1, k2, k3)
        y = _with_motion(y, z1, v1)
