"""Public simulator: the seat on the shaker, or driven by a prescribed suspension motion.

Both return a DataFrame indexed by time [s] (``df.attrs["units"]`` gives each column's unit):

    z [m]        relative displacement x - x_s (free travel d_d < z < d_u)
    z_dot [m/s]  relative velocity
    x_ddot       seat's absolute acceleration [m/s²] (shaker; NaN for prescribed motion)
    F_as, F_d, F_ff, F_b [N]  air spring, damper, friction, buffers (positive up on the mass)
    p_as, p_add [Pa]          absolute pressures (p_add NaN without reservoir)
    m_as, m_add [kg]          air masses (m_add NaN without reservoir)
    mdot [kg/s]  throttle mass flow into the air spring
    T_as, T_add [K]           air temperatures
    F_total [N]  (prescribed motion only) F_as + F_d + F_ff + F_b - d_p ż, what the load cell reads

Integration step: ``substeps`` SSP-RK3 steps per input sample; by default the smallest number that
keeps the step h at or below :data:`DEFAULT_MAX_STEP`, which ``tests/test_simulator.py`` shows to
be converged (halving it changes the outputs by less than the tolerances stated there). The
fastest mode is the friction's approach to saturation, with rate (β+γ)|ż|; SSP-RK3 is stable for
rate·h < 2.51, so a run whose (β+γ)·max|ż|·h exceeds :data:`MAX_FRICTION_RATE_STEP` is run
again with as many more substeps as that needs (shaker), or planned so from the start
(prescribed motion, where ż is known).
"""

from __future__ import annotations

import math
import numbers
import threading
from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np
import pandas as pd

from seat import kernel, layout
from seat.equilibrium import InitialState, initial_state
from seat.forces import air_spring_volume
from seat.parameters import NUMERIC, ParameterError, SeatParameters

DEFAULT_MAX_STEP = 1e-3  # s
MAX_FRICTION_RATE_STEP = 2.0  # (β+γ)·|ż|·h, below the SSP-RK3 stability limit 2.51

UNITS = {"z": "m", "z_dot": "m/s", "x_ddot": "m/s^2", "F_as": "N", "F_d": "N", "F_ff": "N",
         "F_b": "N", "p_as": "Pa", "p_add": "Pa", "m_as": "kg", "m_add": "kg", "mdot": "kg/s",
         "T_as": "K", "T_add": "K", "F_total": "N"}


_ALWAYS_FINITE = [layout.O_INDEX[name] for name in layout.ALWAYS_FINITE]

# what switching a component off sets to zero in the parameter vector
SWITCHED_OFF: dict[str, tuple[str, ...]] = {"friction": ("k_ff",), "damper": ("d1", "d2", "d3"),
                                            "buffers": ("k_d1", "k_d3", "k_u1", "k_u3"),
                                            "heat_transfer": ("alpha_as", "alpha_add")}
SWITCHES = tuple(SWITCHED_OFF)


class InputError(ValueError):
    """An input signal or option the simulator cannot use; the message names it."""


def parameter_vector(p: SeatParameters, load_mass: float, switch_off: Iterable[str] = (),
                     shear_inertia: float = 0.0, extra_damping: float = 0.0) -> np.ndarray:
    """The kernel's parameter vector; ``switch_off`` removes components by name (see SWITCHES).

    ``shear_inertia`` [kg] is a plant's shear-mechanism mass moving with z beyond the model's own
    ``p.m_sh`` (the paper's model has neither); ``extra_damping`` [N s/m] a plant's viscous force
    beside the damper beyond the model's own ``p.d_p``. The virtual rig's plants set them; the model
    leaves them 0.
    """
    off = set(switch_off)
    unknown = off - set(SWITCHES)
    if unknown:
        raise InputError(f"switch_off: unknown component {sorted(unknown)[0]!r} "
                         f"(known: {', '.join(SWITCHES)})")
    if not (isinstance(shear_inertia, numbers.Real) and math.isfinite(shear_inertia) and shear_inertia >= 0):
        raise InputError(f"shear_inertia: must be a mass >= 0 kg, got {shear_inertia!r}")
    if not (isinstance(extra_damping, numbers.Real) and math.isfinite(extra_damping) and extra_damping >= 0):
        raise InputError(f"extra_damping: must be a damping coefficient >= 0 N s/m, got {extra_damping!r}")
    values = {name: float(getattr(p, name)) for name in NUMERIC}
    m_tot = load_mass + p.m_s
    values |= {"M_tot": m_tot, "reservoir": 1.0 if p.reservoir else 0.0,
               "inertia_ratio": m_tot / (m_tot + p.m_sh + shear_inertia), "c_plant": p.d_p + float(extra_damping)}
    for component in off:
        values |= dict.fromkeys(SWITCHED_OFF[component], 0.0)
    P = np.array([values[name] for name in layout.PARAMETERS])  # every slot by name: none is left 0
    return P


def _state_vector(s: InitialState) -> np.ndarray:
    """The kernel's initial state, in the order of :data:`seat.layout.STATE`."""
    fields = {"z": s.z, "v": s.z_dot, "F_ff": s.F_ff, "p_as": s.p_as, "p_add": s.p_add, "m_as": s.m_as,
              "m_add": s.m_add}
    return np.array([fields[name] for name in layout.STATE])


def default_substeps(fs: float) -> int:
    """Integrator steps per input sample so that the step is at most DEFAULT_MAX_STEP."""
    return max(1, math.ceil(1.0 / (fs * DEFAULT_MAX_STEP) - 1e-9))


def _signal(values: object, name: str) -> np.ndarray:
    """``values`` as a contiguous, writeable float array, checked. Writeable even when the caller's
    is not (a record a dask worker received, a memory map): numba compiles a read-only array into
    another specialisation of the kernel, whose results differ in the last bits (1e-16), and the
    same input must give the same output on every path."""
    x = np.require(np.asarray(values, dtype=float), requirements=("C", "W"))
    if x.ndim != 1 or x.size < 2:
        raise InputError(f"{name}: need a 1-D signal of at least 2 samples, got shape {x.shape}")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise InputError(f"{name}: sample {bad[0]} is not finite ({x[bad[0]]!r})")
    return x


def _check_rate(fs: float, substeps: int | None) -> int:
    if not (isinstance(fs, numbers.Real) and math.isfinite(fs) and fs > 0):
        raise InputError(f"fs: sample rate must be a positive number of Hz, got {fs!r}")
    n_sub = default_substeps(fs) if substeps is None else substeps
    if not (isinstance(n_sub, numbers.Integral) and n_sub >= 1):
        raise InputError(f"substeps: must be a whole number >= 1, got {substeps!r}")
    return int(n_sub)


def _friction_steps(P: np.ndarray, v_max: np.ndarray | float, fs: float) -> np.ndarray:
    """Integrator steps per input sample that keep (β+γ)·v_max·h within MAX_FRICTION_RATE_STEP,
    for one parameter vector or a row of them (0 without friction; not finite for a diverged run)."""
    with np.errstate(invalid="ignore", over="ignore"):
        rate = np.where(P[..., kernel.K_FF] > 0, (P[..., kernel.BETA] + P[..., kernel.GAMMA]) * v_max, 0.0)
        return np.ceil(rate / (fs * MAX_FRICTION_RATE_STEP) - 1e-9)


def _substeps_for_friction(P: np.ndarray, v_max: float, fs: float, n_sub: int) -> int:
    """Substeps that keep (β+γ)·v_max·h within MAX_FRICTION_RATE_STEP (at least ``n_sub``)."""
    steps = float(_friction_steps(P, v_max, fs))
    if not math.isfinite(steps):
        return n_sub  # the run diverged; _check_finite reports it
    return max(n_sub, int(steps))


def _check_finite(out: np.ndarray, what: str) -> None:
    # a state that left the finite range never returns (NaN propagates), so the last row tells
    if not np.isfinite(out[-1, _ALWAYS_FINITE]).all():
        row = int(np.flatnonzero(~np.isfinite(out[:, _ALWAYS_FINITE]).all(axis=1))[0])
        raise InputError(f"{what}: the simulation left the model's range at sample {row} "
                         "(state not finite); check the input's level and the parameters")


def _frame(out: np.ndarray, fs: float, n_sub: int) -> pd.DataFrame:
    """The outputs as a DataFrame; ``attrs`` carry the units and the integrator steps used."""
    t = pd.Index(np.arange(out.shape[0]) / fs, name="t")
    df = pd.DataFrame(out, index=t, columns=list(layout.COLUMNS), copy=False)
    df.attrs["units"] = {c: UNITS[c] for c in df.columns}
    df.attrs["substeps"] = n_sub
    df.attrs["step_s"] = 1.0 / (fs * n_sub)
    return df


def _load(p: SeatParameters, load_mass: float | None) -> float:
    if load_mass is not None and not isinstance(load_mass, numbers.Real):
        raise ParameterError(f"parameter load_mass: must be a number of kg, got {load_mass!r}")
    mass = p.m if load_mass is None else float(load_mass)
    if not (math.isfinite(mass) and mass > 0):
        raise ParameterError(f"parameter load_mass: must be > 0 kg, got {load_mass!r}")
    return mass


def simulate(p: SeatParameters, platform_acc: object, fs: float, load_mass: float | None = None,
             *, z_initial: float | None = None, substeps: int | None = None,
             switch_off: Iterable[str] = (), shear_inertia: float = 0.0,
             extra_damping: float = 0.0, ride_height: float | None = None) -> pd.DataFrame:
    """The seat on the shaker, driven by the platform acceleration [m/s²] sampled at ``fs`` [Hz].

    The seat starts at rest, levelled at ride height for ``load_mass`` [kg] (default ``p.m``;
    ``ride_height`` [m] levels it elsewhere than mid travel);
    ``z_initial`` [m] starts it elsewhere with the same air mass (isothermal). Only the platform
    acceleration enters the equation of motion (eq. 2 in the relative coordinate).
    ``shear_inertia`` [kg] and ``extra_damping`` [N s/m] add a plant's effects the model
    neglects (virtual rig only; :func:`parameter_vector`).
    """
    a_s = _signal(platform_acc, "platform_acc")
    n_sub = _check_rate(fs, substeps)
    mass = _load(p, load_mass)
    P = parameter_vector(p, mass, switch_off, shear_inertia, extra_damping)
    s = initial_state(p, mass, z_initial, ride_height)
    y0 = _state_vector(s)
    out = np.empty((a_s.size, len(layout.COLUMNS)))
    kernel.run_shaker(P, a_s, float(fs), n_sub, y0, out)
    if substeps is None:
        finer = _substeps_for_friction(P, float(np.max(np.abs(out[:, 1]))), fs, n_sub)
        if finer > n_sub:
            n_sub = finer
            kernel.run_shaker(P, a_s, float(fs), n_sub, y0, out)
    _check_finite(out, "platform_acc")
    return _frame(out, fs, n_sub)


def simulate_prescribed(p: SeatParameters, z: object, fs: float, load_mass: float | None = None,
                        *, z_dot: object | None = None, substeps: int | None = None,
                        switch_off: Iterable[str] = (), air_mass: float | None = None) -> pd.DataFrame:
    """Forces and gas states for a prescribed relative displacement z(t) [m] sampled at ``fs``.

    The air spring holds the air mass that levels the seat at ride height for ``load_mass``
    [kg], or ``air_mass`` [kg] when given (identification); at t = 0 it is at wall temperature
    at z[0], the reservoir (if any) at the same pressure. ``z_dot`` [m/s] defaults to the central
    difference of z. The column ``F_total`` is the force the upper part's load cell reads.
    """
    z_in = _signal(z, "z")
    n_sub = _check_rate(fs, substeps)
    v_in = np.gradient(z_in, 1.0 / fs) if z_dot is None else _signal(z_dot, "z_dot")
    if v_in.shape != z_in.shape:
        raise InputError(f"z_dot: {v_in.size} samples where z has {z_in.size}")
    mass = _load(p, load_mass)
    P = parameter_vector(p, mass, switch_off)
    s = initial_state(p, mass, float(z_in[0]))
    if air_mass is not None:
        if not (isinstance(air_mass, numbers.Real) and math.isfinite(air_mass) and air_mass > 0):
            raise InputError(f"air_mass: must be a mass > 0 kg, got {air_mass!r}")
        V0 = float(air_spring_volume(s.z, p.A_ef, p.delta_as, p.h0))
        p_start = air_mass * p.R * p.T_w / V0
        m_add = p_start * p.V_add / (p.R * p.T_w) if p.reservoir else 0.0
        s = replace(s, p_as=p_start, p_add=p_start, m_as=float(air_mass), m_add=m_add)
    y0 = _state_vector(s)
    if substeps is None:
        n_sub = _substeps_for_friction(P, float(np.max(np.abs(v_in))), fs, n_sub)
    out = np.empty((z_in.size, len(layout.COLUMNS)))
    kernel.run_prescribed(P, z_in, np.ascontiguousarray(v_in), float(fs), n_sub, y0, out)
    _check_finite(out, "z")
    df = _frame(out, fs, n_sub)
    df["F_total"] = df["F_as"] + df["F_d"] + df["F_ff"] + df["F_b"] - p.d_p * df["z_dot"]  # the pivots' (eq. 2 ext.)
    df.attrs["units"]["F_total"] = UNITS["F_total"]
    return df


_BATCH = threading.Lock()  # one batched kernel at a time in this process (numba's workqueue layer)


STATISTICS = kernel.STATISTICS  # the columns of simulate_batch's result
MAX_BATCH_SUBSTEPS = 10_000  # a friction rate that needs more steps per sample than this is a diverged run
NO_WEIGHTING = np.array([[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]])  # a filter section that passes x_ddot unchanged


def simulate_batch(seats: Sequence[SeatParameters], platform_acc: object, fs: float,
                   load_mass: float | None = None, *, weighting: np.ndarray = NO_WEIGHTING,
                   threads: int | None = None) -> np.ndarray:
    """Many seats on one platform record [m/s²] at ``fs`` [Hz], each reduced to the running
    statistics of :data:`STATISTICS` (len(seats) × 8; SI units) as it runs: no time series is kept.

    ``weighting`` (sections × 6, scipy's ``sos`` layout) is the digital filter whose output's
    squares make ``x_w_sq`` (e.g. Wk, :meth:`validation.weighting.Weighting.digital`). Each seat
    starts as :func:`simulate` starts it (at rest, levelled for ``load_mass``, default its own
    ``m``) with the same integrator steps, the friction's finer ones too; the seats run in parallel
    on ``threads`` of numba's threads (default: all it has). A row does not depend on the batch it
    is in or on the threads (bit for bit), and agrees with :func:`simulate` to rounding
    (tests/test_simulator.py).
    """
    import numba

    a_s = _signal(platform_acc, "platform_acc")
    n_sub0 = _check_rate(fs, None)
    sos = np.ascontiguousarray(weighting, dtype=float)
    if sos.ndim != 2 or sos.shape[1] != 6 or not np.all(sos[:, 3] == 1.0):
        raise InputError(f"weighting: need sections × 6 with a0 = 1 (scipy's sos), got shape {sos.shape}")
    masses = [_load(p, load_mass) for p in seats]
    P = np.array([parameter_vector(p, m) for p, m in zip(seats, masses, strict=True)]).reshape(len(seats), -1)
    y0 = np.array([_state_vector(initial_state(p, m)) for p, m in zip(seats, masses, strict=True)])
    stats = np.empty((len(seats), len(STATISTICS)))
    n_sub = np.full(len(seats), n_sub0, dtype=np.int64)
    most = numba.config.NUMBA_NUM_THREADS
    use = most if threads is None else max(1, min(int(threads), most))
    v_max = STATISTICS.index("v_max")
    with _BATCH:
        before = numba.get_num_threads()
        numba.set_num_threads(use)
        try:
            kernel.run_shaker_batch(P, a_s, float(fs), n_sub, y0, sos, stats)
            steps = _friction_steps(P, stats[:, v_max], fs)
            too_fast = steps > MAX_BATCH_SUBSTEPS
            gone = ~np.isfinite(stats).all(axis=1) | ~np.isfinite(steps) | too_fast  # not run again
            finer = np.where(gone, n_sub0, np.maximum(n_sub0, np.nan_to_num(steps))).astype(np.int64)
            again = np.flatnonzero(finer > n_sub)
            if again.size:
                redone = np.empty((again.size, len(STATISTICS)))
                kernel.run_shaker_batch(P[again], a_s, float(fs), finer[again], y0[again], sos, redone)
                stats[again] = redone
        finally:
            numba.set_num_threads(before)
    left = np.flatnonzero(gone | ~np.isfinite(stats).all(axis=1))
    if left.size:
        i = int(left[0])
        why = (f"reached |ż| = {stats[i, v_max]:.3g} m/s, whose friction would need more than {MAX_BATCH_SUBSTEPS:,} "
               "integrator steps per sample" if too_fast[i] and np.isfinite(stats[i]).all()
               else "left the model's range (state not finite)")
        raise InputError(f"platform_acc: the simulation of seat {i} ({seats[i].name!r}) {why}; check the input's "
                         "level and the parameters")
    return stats
