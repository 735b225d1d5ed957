"""The whole suspension on the characterisation rig (friction and buffer tests): its path from a
noisy displacement reading, and the load cell's force along it by the model's own force sum.

The rig moves the suspension's lower part and holds its upper part on a load cell, which reads
F = F_as + F_d + F_ff + F_b (eq. 2 at rest, :func:`seat.forces.suspension_force`): the air
spring at the measured pressure (eq. 3), the damper at the path's velocity (eq. 7), the friction
simulated along the path (eq. 8), the buffers at the path (eqs. 9-11).
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy import signal
from scipy.interpolate import PchipInterpolator
from scipy.optimize import isotonic_regression

import seat
from seat.forces import suspension_force

SMOOTH_HARMONIC = 20  # the velocity's direction is judged on z low-passed at this multiple of the test's rate
SG_WINDOW_S = 0.012  # s, the local cubic smoothing of the path (the rig rounds its reversals over 20 ms)
DAMPER_HZ = 100.0  # the damper's velocity: the path low-passed here (keeps the reversals' 20 ms rounding)


def _direction(v: np.ndarray, threshold: float) -> np.ndarray:
    """Whether the motion runs upwards at each sample, with hysteresis: the sign of the latest
    sample faster than ``threshold`` (before the first, that one's sign), so that slower samples
    (a hold, its noise) keep the direction the motion had."""
    strong = np.abs(v) > threshold
    latest = np.maximum.accumulate(np.where(strong, np.arange(v.size), -1))
    latest[latest < 0] = np.argmax(strong)
    return v[latest] > 0


def motion_path(z: np.ndarray, fs: float, cycle_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(path, path velocity, damper velocity) of the suspension from its measured displacement.

    The displacement transducer's noise (0.05 mm) is a fifth of the friction's pre-sliding
    length (about 0.25 mm) and, differentiated, larger than the slow run's velocity: fed as it is,
    it would reverse the model's friction at random. Friction is rate-independent, so only the
    path matters: between the reversals of the smoothed motion (zero-phase 4th-order Butterworth
    at SMOOTH_HARMONIC × the test's rate) the rig moves one way, and the path is the isotonic
    (monotone least-squares) fit of the measured z there. It keeps each reversal's true extreme,
    which any low-pass would round off. The damper's velocity is the path's, low-passed at
    DAMPER_HZ: light enough to keep the 20 ms rounding of the reversals
    (a heavier low-pass shifts the damper's force by up to 2 N there), heavy enough for the noise.
    """
    sos = signal.butter(4, min(SMOOTH_HARMONIC * cycle_hz, 0.4 * fs), fs=fs, output="sos")
    z_smooth = signal.sosfiltfilt(sos, z)
    v_smooth = np.gradient(z_smooth, 1.0 / fs)
    # the direction changes only when the smoothed motion clearly runs the other way (5 % of its
    # peak speed): a hold keeps the direction it had, so its noise cannot fake reversals
    threshold = 0.05 * np.max(np.abs(v_smooth))
    rising = _direction(v_smooth, threshold)
    edges = np.flatnonzero(np.diff(rising)) + 1
    # each reversal sits at the extreme of the smoothed z near where its velocity passes the
    # threshold (a zero-phase filter keeps a symmetric reversal's extreme in place)
    w = max(1, round(fs / (SMOOTH_HARMONIC * cycle_hz)))
    refined = []
    for e in edges:
        lo, hi = max(0, e - w), min(z.size, e + w)
        window = z_smooth[lo:hi]
        refined.append(lo + int(np.argmax(window) if rising[e - 1] else np.argmin(window)) + 1)
    bounds = np.r_[0, np.clip(refined, 1, z.size - 1), z.size]
    # a local cubic (Savitzky-Golay, SG_WINDOW_S wide) takes the noise down by ~4.6 while keeping a
    # reversal's rounded shape, which isotonic regression alone would advance by a pooled block
    window = max(5, 2 * round(SG_WINDOW_S * fs / 2) + 1)
    z_local = signal.savgol_filter(z, window, 3) if z.size > window else z
    path = np.empty_like(z)
    up = bool(rising[0])
    for lo, hi in itertools.pairwise(bounds):
        if hi > lo:
            path[lo:hi] = isotonic_regression(z_local[lo:hi], increasing=up).x
        up = not up
    # monotone (Fritsch-Carlson) slopes, so that the simulator's Hermite interpolation between
    # samples adds no reversals of its own where the path has flat steps
    t = np.arange(z.size) / fs
    damper_sos = signal.butter(4, min(DAMPER_HZ, 0.4 * fs), fs=fs, output="sos")
    v_damper = np.gradient(signal.sosfiltfilt(damper_sos, path), 1.0 / fs)
    return path, PchipInterpolator(t, path).derivative()(t), v_damper


def load_cell_force(p: seat.SeatParameters, z: np.ndarray, v_path: np.ndarray, v_smooth: np.ndarray,
                   p_as: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """(load-cell force, friction force) [N] along the path z with velocity v_path, the air spring
    at the measured pressure, the damper at the smoothed velocity."""
    out = seat.simulate_prescribed(p, z, fs, p.m, z_dot=v_path)
    F_ff = out["F_ff"].to_numpy()
    F = suspension_force(z, v_smooth, F_ff, p_as, p.A_ef, p.delta_as, p.p0, p.d1, p.d2, p.d3, p.delta_d,
                         p.k_d1, p.k_d3, p.k_u1, p.k_u3, p.d_d, p.d_u)
    return F, F_ff


def path_noise(z: np.ndarray, fs: float) -> float:
    """An upper bound [m] on the r.m.s. noise left on :func:`motion_path`'s path from the reading
    ``z``: the reading's white noise through the path's local cubic (the isotonic fit after it
    only lowers it further)."""
    from identification.common import white_noise_level
    window = max(5, 2 * round(SG_WINDOW_S * fs / 2) + 1)
    gain = float(np.sqrt(np.sum(signal.savgol_coeffs(window, 3) ** 2))) if z.size > window else 1.0
    return white_noise_level(z) * gain


def friction_stiffness(p: seat.SeatParameters, F_ff: np.ndarray, v: np.ndarray) -> np.ndarray:
    """dF_ff/dz [N/m] of eq. 8 (γ term's sign corrected) along the motion, −k_ff − γ sgn(v) F + β |F|:
    −k_ff at a reversal from rest, zero while sliding at saturation."""
    return -p.k_ff - p.gamma * np.sign(v) * F_ff + p.beta * np.abs(F_ff)
