"""How far any suspension could go: the LQ-optimal limit of eq. 1 for a given input (issue 18).

The seat about its ride height, linear, with the whole suspension force u between platform and
seat (eq. 2 with the spring, damper, friction and buffers replaced by u; the static force that
carries the load is left out, as it is in any deviation from the ride height):

    M z̈ = u − M a_p,      the seat's acceleration ẍ = z̈ + a_p = u / M = v,

M the moving mass (load + m_s + m_sh), z the relative displacement from ride height, a_p the
platform acceleration. The input is the output of a shaping filter driven by white noise w of
intensity W (E[w(t) w(t+τ)] = W δ(τ)): a_p = C_f x_f + D_f w, ẋ_f = A_f x_f + B_f w. An ISO 7096
class's PSD is rational (Butterworth edges of a flat acceleration spectrum, recordings.excitation),
so its shaping filter is exact: G(f) = A |H_hp H_lp(j2πf)|², one-sided, and W = A / 2.

Eq. 1, J = c1 E[ẍ²] + c2 E[z²], is then a linear-quadratic cost in the state (z, ż, x_f) and the
control v: Q = c2 on z, R = c1. With the Wk weighting on the acceleration (Wk's state-space filter
driven by v, validation.weighting), J = c1 E[ẍ_w²] + c2 E[z²]; Wk is strictly proper, so the cost
would not penalise v itself and the optimum would not exist (unbounded acceleration above Wk's
band costs nothing): :data:`UNWEIGHTED_SHARE` of c1 E[ẍ²] is added, stated with each result. The
optimal full-state feedback v = −K x follows from the algebraic Riccati equation
(scipy.linalg.solve_continuous_are); the closed loop's covariance from its Lyapunov equation
(scipy.linalg.solve_continuous_lyapunov), and from it the r.m.s. travel, acceleration and weighted
acceleration. A passive linear seat (stiffness k, damping c) is the same system with
v = −(k z + c ż) / M, so it is measured the same way (:func:`passive`).

The 1-DOF isolator under white-noise acceleration has the trade-off in closed form
(docs/optimisation.md, "The LQ limit"): σ_a = (√3 / 2) · W^(2/3) · σ_z^(−1/3).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import linalg, signal

from recordings.excitation import InputClass, section_polynomials
from validation.weighting import WK, Weighting

UNWEIGHTED_SHARE = 1e-3  # of c1 E[ẍ²] added to a Wk-weighted cost, which alone has no optimum


@dataclass(frozen=True)
class Filter:
    """A linear filter ẋ = A x + B w, y = C x + D w (w scalar)."""

    A: np.ndarray
    B: np.ndarray  # (n, 1)
    C: np.ndarray  # (1, n)
    D: float

    @property
    def order(self) -> int:
        return self.A.shape[0]

    @classmethod
    def of(cls, num: np.ndarray, den: np.ndarray) -> Filter:
        A, B, C, D = signal.tf2ss(num, den)
        return cls(np.atleast_2d(A), np.atleast_2d(B).reshape(-1, 1), np.atleast_2d(C).reshape(1, -1),
                   float(np.squeeze(D)))

    def then(self, other: Filter) -> Filter:
        """This filter's output into ``other``."""
        n, m = self.order, other.order
        A = np.zeros((n + m, n + m))
        A[:n, :n], A[n:, n:], A[n:, :n] = self.A, other.A, other.B @ self.C
        return Filter(A, np.vstack([self.B, other.B * self.D]), np.hstack([other.D * self.C, other.C]),
                      other.D * self.D)

    @classmethod
    def cascade(cls, sections: Sequence[tuple[np.ndarray, np.ndarray]]) -> Filter:
        """Second-order sections one after another: far better conditioned than one realisation of
        their product (Wk's companion form had a condition number of 10¹³)."""
        out = cls.of(*sections[0])
        for section in sections[1:]:
            out = out.then(cls.of(*section))
        return out


@dataclass(frozen=True)
class Input:
    """The platform acceleration as the output of ``shaping`` driven by white noise of intensity W."""

    name: str
    shaping: Filter
    W: float  # the white noise's intensity: E[w(t) w(t+τ)] = W δ(τ)


def white(W: float) -> Input:
    """White-noise platform acceleration of intensity ``W`` [(m/s²)² s] (the closed form's case)."""
    return Input("white", Filter(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), 1.0), W)


def shaped(cls: InputClass) -> Input:
    """The class's spectrum as a shaping filter (exact for its Butterworth edges; a tilted one has none)."""
    if cls.slope:
        raise ValueError(f"{cls.name}: a tilted spectrum (slope {cls.slope:g}) has no rational shaping filter")
    sections = section_polynomials(cls.hp_order, cls.hp_hz, "hp") + section_polynomials(cls.lp_order, cls.lp_hz, "lp")
    return Input(cls.name, Filter.cascade(sections), cls.A / 2)


@dataclass(frozen=True)
class Point:
    """One closed loop: its r.m.s. travel [m], acceleration and Wk-weighted acceleration [m/s²]."""

    ratio: float  # c2 / c1 [1/s⁴] (NaN for a passive design)
    travel: float
    acceleration: float
    weighted: float


class _Model:
    """States [z, ż, x_f, x_w]: the seat, the input's shaping filter, Wk driven by the seat's acceleration v."""

    def __init__(self, source: Input, weighting: Weighting = WK):
        f, wk = source.shaping, Filter.cascade(weighting.sections())
        nf, nw = f.order, wk.order
        n = 2 + nf + nw
        self.A = np.zeros((n, n))
        self.A[0, 1] = 1.0
        self.A[1, 2:2 + nf] = -f.C[0]  # z̈ = v − a_p
        self.A[2:2 + nf, 2:2 + nf] = f.A
        self.A[2 + nf:, 2 + nf:] = wk.A
        self.B = np.zeros((n, 1))  # the control v
        self.B[1, 0] = 1.0
        self.B[2 + nf:, 0] = wk.B[:, 0]
        self.G = np.zeros((n, 1))  # the white noise
        self.G[1, 0] = -f.D
        self.G[2:2 + nf, 0] = f.B[:, 0]
        self.Cw = np.zeros((1, n))  # ẍ_w = C_w x_w + D_w v, D_w = 0 (Wk strictly proper)
        self.Cw[0, 2 + nf:] = wk.C[0]
        if abs(wk.D) > 0:
            raise ValueError("the weighting is not strictly proper")
        self.W = source.W
        self.nf = nf
        self.Cf = np.zeros((1, n))  # a_p = C_f x_f + D_f w
        self.Cf[0, 2:2 + nf] = f.C[0]
        self.Df = f.D

    def covariance(self, K: np.ndarray) -> np.ndarray:
        """The closed loop's state covariance (Lyapunov), solved in diagonally balanced coordinates."""
        A = self.A - self.B @ K
        if np.max(np.linalg.eigvals(A).real) >= 0:
            raise ValueError("the closed loop is not stable")
        _, (scale, _) = linalg.matrix_balance(A, permute=False, separate=True)
        Ab = A / scale[:, None] * scale[None, :]  # T⁻¹ A T with T = diag(scale)
        G = self.G / scale[:, None]
        Sb = linalg.solve_continuous_lyapunov(Ab, -self.W * (G @ G.T))
        return Sb * scale[:, None] * scale[None, :]

    def point(self, K: np.ndarray, ratio: float) -> Point:
        S = self.covariance(K)
        return Point(ratio, float(np.sqrt(S[0, 0])), float(np.sqrt((K @ S @ K.T)[0, 0])),
                     float(np.sqrt((self.Cw @ S @ self.Cw.T)[0, 0])))


def gain(source: Input, ratio: float, weighted: bool = False) -> np.ndarray:
    """The LQ-optimal feedback v = −K x (states of :class:`_Model`) for J = E[ẍ²] + ratio · E[z²]
    (``weighted``: E[ẍ_w²] + UNWEIGHTED_SHARE E[ẍ²] + ratio · E[z²]); c1 = 1 without loss: only
    c2 / c1 moves the optimum."""
    return _gain(_Model(source), ratio, weighted)


def _gain(m: _Model, ratio: float, weighted: bool) -> np.ndarray:
    n = m.A.shape[0]
    Q = np.zeros((n, n))
    Q[0, 0] = ratio
    R = np.array([[1.0]])
    if weighted:
        Q += m.Cw.T @ m.Cw
        R = np.array([[UNWEIGHTED_SHARE]])
    P = linalg.solve_continuous_are(m.A, m.B, Q, R)
    return np.linalg.solve(R, m.B.T @ P)


def closed_loop(source: Input, K: np.ndarray, ratio: float = float("nan")) -> Point:
    """The r.m.s. values of the closed loop v = −K x from its covariance."""
    return _Model(source).point(K, ratio)


def optimal(source: Input, ratio: float, weighted: bool = False) -> Point:
    """The LQ optimum's r.m.s. values from its covariance (:func:`gain`)."""
    return closed_loop(source, gain(source, ratio, weighted), ratio)


def passive_gain(source: Input, k_per_mass: float, c_per_mass: float) -> np.ndarray:
    """The feedback of a passive linear seat, v = −(k z + c ż) / M."""
    K = np.zeros((1, _Model(source).A.shape[0]))
    K[0, 0], K[0, 1] = k_per_mass, c_per_mass
    return K


def _bins(m: _Model, K: np.ndarray, n: int, fs: float) -> np.ndarray:
    """The closed loop's (sI − A)⁻¹ G from the white noise at the rfft bins of an ``n``-sample
    record at ``fs`` [Hz]: (states, n // 2 + 1)."""
    lam, V = np.linalg.eig(m.A - m.B @ K)
    VinvG = np.linalg.solve(V, m.G)[:, 0]
    s = 2j * np.pi * np.fft.rfftfreq(n, 1 / fs)
    return V @ (VinvG[:, None] / (s[None, :] - lam[:, None]))


def _on_record(m: _Model, K: np.ndarray, X: np.ndarray, spectrum: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    H = (m.Cf @ X)[0] + m.Df  # the shaping filter's response (the control does not reach its states)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(np.abs(H) > 0, spectrum / H, 0.0)
    w[0] = 0.0
    return np.fft.irfft(X[0] * w, n), np.fft.irfft((-K @ X)[0] * w, n)


def _in_band(m: _Model, K: np.ndarray, X: np.ndarray, n: int, fs: float) -> float:
    return float(np.sqrt(np.sum(2 * m.W * np.abs((K @ X[:, 1:])[0]) ** 2) * fs / n))


def response(source: Input, K: np.ndarray, spectrum: np.ndarray, n: int, fs: float) -> tuple[np.ndarray, np.ndarray]:
    """The closed loop v = −K x simulated on a platform acceleration record of ``n`` samples at
    ``fs`` [Hz] given as its rfft ``spectrum`` (recordings.excitation.spectrum: the sweep's own
    realisation, before its end tapers): (z [m], ẍ [m/s²]). An LTI system's periodic steady state:
    at each bin the closed loop's transfer from the shaping filter's input, driven by the bin's
    acceleration over the filter's response. The record is the class's spectrum with random
    phases, so that input is white at every bin but DC, where the filter's response is 0."""
    m = _Model(source)
    return _on_record(m, K, _bins(m, K, n, fs), spectrum, n)


def acceleration_in_band(source: Input, K: np.ndarray, n: int, fs: float) -> float:
    """The r.m.s. of v = −K x [m/s²] from its spectrum up to fs/2 only: the closed loop's one-sided
    PSD 2W|H_v(j2πf)|² summed over the rfft bins of an ``n``-sample record at ``fs`` but DC (what
    a record at ``fs`` can hold of the covariance's E[v²], which counts every frequency)."""
    m = _Model(source)
    return _in_band(m, K, _bins(m, K, n, fs), n, fs)


def front(source: Input, ratios: Sequence[float], weighted: bool = False) -> list[Point]:
    """The LQ trade-off for each c2 / c1 in ``ratios``."""
    return [optimal(source, r, weighted) for r in ratios]


def passive(source: Input, k_per_mass: float, c_per_mass: float) -> Point:
    """A passive linear seat: v = −(k z + c ż) / M, given as k / M [1/s²] and c / M [1/s]."""
    return closed_loop(source, passive_gain(source, k_per_mass, c_per_mass))


def closed_form_acceleration(W: float, travel: float) -> float:
    """The 1-DOF LQ limit under white-noise acceleration of intensity W: the r.m.s. acceleration
    [m/s²] at r.m.s. travel ``travel`` [m] (docs/optimisation.md)."""
    return float(np.sqrt(3.0) / 2 * W ** (2 / 3) * travel ** (-1 / 3))


# --- the limit beside a passive seat (issue 18 items 1-2) ------------------------------------------

RATIOS = np.logspace(-1, 9, 41)  # c2 / c1 [1/s⁴] of the front: travels from beyond a seat's to a few mm


@dataclass(frozen=True)
class Seat:
    """A seat on a record, as the sweep measures it, and its r.m.s. travel."""

    seat: float  # SEAT (Wk r.m.s. seat / platform)
    travel: float  # peak-to-peak relative displacement [m] (eq. 23)
    rms_travel: float  # m
    a_w: float  # Wk-weighted r.m.s. seat acceleration [m/s²]
    linear: tuple[float, float]  # its statistical linearisation at this input: (k/M [1/s²], c/M [1/s])


def measure(p, acc: np.ndarray, fs: float, load: float) -> Seat:
    """The seat ``p`` simulated on ``acc``, and its statistical linearisation at that level: the
    suspension force per unit moving mass regressed on the deviations of z and ż (the least-squares
    equivalent spring and damper, which for a Gaussian response is Kazakov's statistical
    linearisation)."""
    import seat as seat_model
    from validation.metrics import peak_to_peak
    from validation.metrics import rms as rms_of
    from validation.weighting import weight

    out = seat_model.simulate(p, acc, fs, load)
    z, zd, x_ddot = (out[c].to_numpy() for c in ("z", "z_dot", "x_ddot"))
    dz = z - z.mean()
    coef, *_ = np.linalg.lstsq(np.column_stack([dz, zd]), -(x_ddot - x_ddot.mean()), rcond=None)
    a_w = rms_of(weight(x_ddot, fs))
    return Seat(a_w / rms_of(weight(acc, fs)), peak_to_peak(z), rms_of(dz), a_w, (float(coef[0]), float(coef[1])))


@dataclass(frozen=True)
class FrontPoint:
    """The Wk-weighted LQ optimum at one c2/c1, from its covariance and simulated on the record."""

    ratio: float
    rms_travel: float  # m, covariance
    a_w: float  # m/s², covariance
    acceleration: float  # unweighted r.m.s. [m/s²], covariance (every frequency)
    acceleration_in_band: float  # the same up to the record's fs/2 (acceleration_in_band())
    rms_travel_record: float  # m, on the record
    a_w_record: float  # m/s², on the record
    acceleration_record: float  # m/s², on the record
    travel: float  # peak-to-peak [m] on the record (eq. 23)
    seat: float  # SEAT on the record


@dataclass(frozen=True)
class Limit:
    """How far the passive seats are from the LQ limit on one input."""

    excitation: str
    conventional: Seat
    optimum: Seat
    front: tuple[FrontPoint, ...]
    lq_seat: float  # SEAT the limit reaches at the optimum's eq.-23 travel (NaN: outside the front)
    share: float  # (SEAT conventional − optimum) / (SEAT conventional − LQ at the optimum's travel)


def limit(conventional, optimum, cls: InputClass, duration: float, fs: float, seed: int, load: float,
          ratios: Sequence[float] = RATIOS) -> Limit:
    """The Wk-weighted LQ front on the record of ``cls`` (``seed``), and where the conventional and
    the optimised seat lie against it."""
    from recordings import excitation
    from validation.metrics import peak_to_peak
    from validation.metrics import rms as rms_of
    from validation.weighting import weight

    acc = excitation.synthesise(cls, duration, fs, seed)
    a_wp = rms_of(weight(acc, fs))
    source, X, n = shaped(cls), excitation.spectrum(cls, duration, fs, seed), round(duration * fs)
    m, points = _Model(source), []
    for r in ratios:  # one model, and one transfer per gain, for the covariance, the record and the band
        K = _gain(m, r, weighted=True)
        cov, bins = m.point(K, r), _bins(m, K, n, fs)
        z, v = _on_record(m, K, bins, X, n)
        a_w = rms_of(weight(v, fs))
        points.append(FrontPoint(r, cov.travel, cov.weighted, cov.acceleration, _in_band(m, K, bins, n, fs),
                                 rms_of(z), a_w, rms_of(v), peak_to_peak(z), a_w / a_wp))
    conv, opt = measure(conventional, acc, fs, load), measure(optimum, acc, fs, load)
    travel = np.array([q.travel for q in points])
    seats = np.array([q.seat for q in points])
    order = np.argsort(travel)
    inside = travel.min() <= opt.travel <= travel.max()
    lq_seat = float(np.exp(np.interp(np.log(opt.travel), np.log(travel[order]), np.log(seats[order])))) \
        if inside else float("nan")
    share = (conv.seat - opt.seat) / (conv.seat - lq_seat) if inside and conv.seat > lq_seat else float("nan")
    return Limit(cls.name, conv, opt, tuple(points), lq_seat, float(share))
