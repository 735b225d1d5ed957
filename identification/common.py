"""What every identification stage shares: its result, its failure, and the checks on a fit."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import recordings
from recordings import RecordingError, catalogue, manifest

if TYPE_CHECKING:  # the fits' result types only: the command line's start need not load lmfit
    import lmfit


class IdentificationError(RuntimeError):
    """A stage that cannot give a trustworthy result; the message names the stage and what to check."""

    def __init__(self, stage: str, message: str):
        super().__init__(f"stage {stage}: {message}")
        self.stage = stage


class UndeterminedError(IdentificationError):
    """A parameter the recording does not determine: its standard error over half its value, or
    not estimable (``stderr`` NaN)."""

    def __init__(self, stage: str, name: str, value: float, stderr: float):
        if math.isnan(stderr):
            text = f"the standard error of {name} cannot be estimated (the recording may not excite it)"
        else:
            text = (f"{name} is not determined by the recording ({value:.4g} ± {stderr:.2g}); check that the test "
                    "moved what it should")
        super().__init__(stage, text)
        self.name, self.value, self.stderr = name, value, stderr

    @property
    def found(self) -> str:
        """What the fit found, in a few words."""
        if math.isnan(self.stderr):
            return f"{self.value:.4g} without an estimable standard error"
        return f"{self.value:.4g} ± {self.stderr:.2g}, the standard error over half the value"


# a fit's residual on its informative window is systematic when its r.m.s. exceeds this many times
# the channel's own white noise: a model that explains all but the noise leaves a ratio near 1, and
# 3 leaves room for a coloured noise's estimate (a choice written before any result was seen)
SYSTEMATIC_RATIO = 3.0


@dataclass(frozen=True)
class Residual:
    """A fit's residual on one window, against the measured channel's own noise."""

    window: str  # e.g. "reversals", "contact"
    channel: str  # the measured channel, e.g. "F"
    rms: float  # residual r.m.s. [the channel's SI unit]
    noise: float  # the noise expected there [same unit]: the channel's own white noise with what its inputs carry in
    lag1: float  # the residual's lag-1 autocorrelation (0 for a white residual)

    @property
    def ratio(self) -> float:
        return self.rms / self.noise if self.noise > 0 else math.inf

    @property
    def systematic(self) -> bool:
        return self.ratio > SYSTEMATIC_RATIO

    def line(self, stage: str, unit: str) -> str:
        return (f"{stage} fit on its {self.window}: residual r.m.s. {self.rms:.3g} {unit}, {self.ratio:.1f} × the "
                f"noise expected there ({self.noise:.2g} {unit}: the {self.channel} channel's and what its inputs "
                f"carry in; systematic above {SYSTEMATIC_RATIO:g} ×), "
                f"lag-1 autocorrelation {self.lag1:+.2f}")


def white_noise_level(x: np.ndarray, order: int = 2) -> float:
    """r.m.s. of the white noise on a smooth signal, from its differences of ``order`` (robust: MAD).

    A smooth motion's second difference is nearly zero between its reversals; white noise of
    r.m.s. σ gives k-th differences of r.m.s. σ·√C(2k, k) (√6 for the second). A motion of
    frequency f at rate fs leaves (2πf/fs)^k of its amplitude in them: a higher order for a
    faster motion (a shaker run's z at a lab's 200 Hz).
    """
    d = np.diff(x, order)
    return float(np.median(np.abs(d - np.median(d))) / 0.6745 / math.sqrt(math.comb(2 * order, order)))


def residual_of(window: str, channel: str, residual: np.ndarray, measured: np.ndarray,
                propagated: np.ndarray | None = None) -> Residual:
    """:class:`Residual` of ``residual`` (model − measured on the window) against the noise of the
    whole ``measured`` channel (:func:`white_noise_level`), in quadrature with ``propagated``: the
    r.m.s. of the noise the model's other inputs carry into it on the window (e.g. a displacement's
    noise through the model's stiffness), per sample, in the channel's unit."""
    r = np.asarray(residual, dtype=float)
    noise = white_noise_level(np.asarray(measured, dtype=float)) if np.size(measured) > 2 else 0.0
    if propagated is not None and np.size(propagated):
        noise = float(np.hypot(noise, np.sqrt(np.mean(np.asarray(propagated, dtype=float) ** 2))))
    c = r - r.mean() if r.size else r
    lag1 = float(np.dot(c[:-1], c[1:]) / np.dot(c, c)) if r.size > 2 and np.any(c) else 0.0
    return Residual(window, channel, float(np.sqrt(np.mean(r ** 2))) if r.size else 0.0, noise, lag1)


@dataclass
class StageResult:
    """One stage's identified values (SI) with standard errors, and how well the model fits."""

    stage: str
    values: dict[str, float]
    stderr: dict[str, float]
    report: str  # lmfit's fit report
    goodness: dict[str, float]  # NRMSE of the fit on the whole record and on its informative windows
    inputs: list[Path]
    correlations: dict[tuple[str, str], float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    plot: Callable[[object], None] | None = None  # draws measured against model on a matplotlib figure
    seconds: float = 0.0
    samples: dict[str, np.ndarray] = field(default_factory=dict)  # bootstrap replicates, where a stage has them
    # parameters the stage declares but its recordings cannot determine: name -> (the value the
    # seat then takes, or None to keep the prior's; where it comes from and why), said once
    not_determined: dict[str, tuple[float | None, str]] = field(default_factory=dict)
    # the origin corrections [SI] this stage found for channels that recordings give as a change
    # from ride height (added to them by later stages, Prior.placed)
    origins: dict[str, float] = field(default_factory=dict)
    # the fit's residual on its informative windows against the measured channel's noise
    residuals: list[Residual] = field(default_factory=list)


def nrmse(model: np.ndarray, measured: np.ndarray) -> float:
    """Root-mean-square error relative to the measured signal's range."""
    if measured.size == 0:
        return math.nan
    span = float(np.ptp(measured))
    return float(np.sqrt(np.mean((model - measured) ** 2)) / span) if span > 0 else math.inf


class RecordingSet:
    """The recordings in a folder, indexed by their metadata (read once)."""

    def __init__(self, folder: Path | str):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise IdentificationError("recordings", f"{self.folder} is not a folder of recordings "
                                      "(make recordings, or RECORDINGS=dir)")
        try:
            manifest.check(self.folder)
        except RecordingError as exc:
            raise IdentificationError("recordings", str(exc)) from None
        self.meta: dict[Path, recordings.TestMeta] = {}
        for path in sorted(self.folder.glob("*.mcap")):
            try:
                self.meta[path] = recordings.read_meta(path)
            except RecordingError as exc:
                raise IdentificationError("recordings", str(exc)) from None
        self.used: list[Path] = []
        self._read: dict[Path, recordings.Recording] = {}

    def has(self, test_kind: str) -> bool:
        """Whether the folder holds a recording of ``test_kind``."""
        return any(m.test_kind == test_kind for m in self.meta.values())

    def find(self, test_kind: str, stage: str, **meta: object) -> list[recordings.Recording]:
        """Every recording of ``test_kind`` whose metadata match ``meta``, ordered by run, read strictly."""
        paths = [p for p, m in self.meta.items()
                 if m.test_kind == test_kind and all(getattr(m, k) == v for k, v in meta.items())]
        if not paths:
            wanted = ", ".join(f"{k} {v}" for k, v in meta.items())
            raise IdentificationError(stage, f"no {test_kind} recording{' with ' + wanted if wanted else ''} "
                                      f"in {self.folder} (make recordings, or RECORDINGS=dir)")
        out = []
        for path in sorted(paths, key=lambda p: (self.meta[p].run, p.name)):
            out.append(self._usable(path, stage))
            self.used.append(path)
        return out

    def check_all(self, readers: Mapping[str, str]) -> None:
        """Read and check every recording whose test kind is in ``readers`` (kind -> the stage that
        reads it) now, before any fit, so that a bad one stops the run at once with an
        IdentificationError naming that stage and the file; they are kept for :meth:`find`."""
        for path, m in self.meta.items():
            if m.test_kind in readers:
                self._usable(path, readers[m.test_kind])

    def read(self, path: Path, stage: str) -> recordings.Recording:
        """The recording at ``path`` of this folder, read strictly and found usable (once), for
        ``stage``; not counted among the stages' inputs."""
        return self._usable(path, stage)

    def _usable(self, path: Path, stage: str) -> recordings.Recording:
        """The recording at ``path``, read strictly and found usable (read once)."""
        if path not in self._read:
            try:
                rec = recordings.read(path)
            except RecordingError as exc:
                raise IdentificationError(stage, str(exc)) from None
            problem = usable(rec)
            if problem:
                raise IdentificationError(stage, f"{path}: {problem}")
            self._read[path] = rec
        return self._read[path]


# fewer samples cannot pass the motion path's zero-phase low-pass (4th order, forwards and back:
# scipy pads 15 samples at each end); twice that
MIN_SAMPLES = 30
SAMPLES_PER_CYCLE = 40  # the motion path is low-passed at 20 x the test's rate (identification.suspension)


def usable(rec: recordings.Recording) -> str:
    """What makes a characterisation recording unusable for a fit, or "" (non-finite samples, too few
    samples, a stated cycle rate that is not a positive number or that the sample rate cannot resolve)."""
    n = len(rec.data)
    if n < MIN_SAMPLES:
        return f"{n} samples; a characterisation test needs at least {MIN_SAMPLES}"
    for channel in rec.data.columns:
        for problem in catalogue.physical_problems(channel, rec.data[channel].to_numpy(), rec.data.index):
            return problem  # not finite, implausibly large, or not positive
    kind = catalogue.KINDS.get(rec.meta.test_kind)
    rounding = _number(rec.meta.extra.get("rounding_s", kind.figures.get("rounding_s") if kind else None))
    if rounding and rounding > 0 and rec.meta.sample_rate * rounding < 1.0:
        return (f"sampled at {rec.meta.sample_rate:g} Hz: its reversals, rounded over {rounding * 1e3:g} ms, hold "
                f"no sample (a {rec.meta.test_kind} test needs at least {1.0 / rounding:g} Hz; a time column in ms "
                "read as s?)")
    stated = rec.meta.extra.get("frequency_hz")
    if stated is not None:
        try:
            f = float(stated)
        except ValueError:
            f = math.nan
        if not (math.isfinite(f) and f > 0):
            return f"frequency_hz = {stated!r} is not a positive number"
        if rec.meta.sample_rate < SAMPLES_PER_CYCLE * f:
            return (f"sampled at {rec.meta.sample_rate:g} Hz, under {SAMPLES_PER_CYCLE} samples per cycle of its "
                    f"{f:g} Hz (a time column in ms read as s?)")
    return ""


def _number(text: object) -> float | None:
    """A metadata figure as a number (None when absent or not a number)."""
    try:
        return None if text is None else float(text)
    except (TypeError, ValueError):
        return None


def bootstrap_spread(replicates: np.ndarray) -> np.ndarray:
    """Standard errors from bootstrap replicates (B, k): their standard deviation, widened by
    t(0.975, B-1)/1.96 (1.068 for B = 20) so that ±1.96 of it is a 95 % interval although it is
    estimated from only B replicates."""
    from scipy import stats  # here: loading scipy.stats costs the command line's start 0.8 s

    b = replicates.shape[0]
    return np.std(replicates, axis=0, ddof=1) * float(stats.t.ppf(0.975, b - 1)) / 1.96


def bias_corrected(fitted: np.ndarray, replicates: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(corrected values, their standard errors, the bias taken off, the replicates centred on the
    corrected values with their spread widened by the bias) from a fit's values ``fitted`` (k,) and
    its parametric bootstrap's ``replicates`` (B, k), each analysed as the recording was.

    The replicates show the bias the analysis itself has (a noisy regressor's, errors in the
    variables of a steep law): θ = 2θ̂ − mean θ*. The replicates' mean adds σ²/B to the corrected
    value's variance, and the correction is itself uncertain by about its size, so the bias enters
    the standard error in quadrature with the (widened, :func:`bootstrap_spread`) spread. A value
    the replicates hold fixed keeps a zero spread.
    """
    b = replicates.shape[0]
    bias = replicates.mean(axis=0) - fitted
    corrected = fitted - bias
    stderr = np.hypot(bootstrap_spread(replicates) * np.sqrt(1 + 1 / b), bias)
    raw = np.std(replicates, axis=0, ddof=1)
    widen = np.divide(np.hypot(raw, bias), raw, out=np.ones_like(raw), where=raw > 0)
    centred = corrected + (replicates - replicates.mean(axis=0)) * widen
    return corrected, stderr, bias, centred


def autocorrelation_time(residual: np.ndarray) -> float:
    """Integrated autocorrelation time of a fit's residual, in samples (1 for white residuals).

    τ = 1 + 2 Σ ρ_k, summed up to the first lag M with M >= 5 τ(M) (Sokal's window). Residuals
    correlated over τ samples carry about 1/τ of the information least squares assumes, so the
    standard errors are scaled by √τ (used by :func:`check_fit`).
    """
    r = np.asarray(residual, dtype=float)
    r = r - r.mean()
    n = r.size
    if n < 16 or not np.any(r):
        return 1.0
    spectrum = np.fft.rfft(r, 2 * n)
    acf = np.fft.irfft(spectrum * np.conj(spectrum))[:n]
    rho = acf / acf[0]
    tau = 1.0
    for m in range(1, n // 10):
        tau = 1.0 + 2.0 * float(np.sum(rho[1:m + 1]))
        if m >= 5 * tau:
            break
    return max(1.0, tau)


def check_fit(stage: str, result: lmfit.minimizer.MinimizerResult | lmfit.model.ModelResult,
              names: list[str], may_be_zero: tuple[str, ...] = ()) -> tuple[dict[str, float], dict[str, float]]:
    """Values and standard errors of ``names``; refuse a fit that failed, sits on a bound, has no
    errors, or leaves a parameter undetermined (standard error over half its value, except for
    those in ``may_be_zero``, whose value may lie at zero). The standard errors are lmfit's,
    scaled by √τ for residuals correlated over τ samples (:func:`autocorrelation_time`)."""
    if not result.success:
        raise IdentificationError(stage, f"the fit did not converge ({result.message}); check the recording")
    values, errors = {}, {}
    inflation = math.sqrt(autocorrelation_time(result.residual))
    # noise-free data (the ideal virtual rig) fits exactly and leaves nothing to estimate errors from
    data = getattr(result, "data", None)  # ModelResult: residuals in the data's unit; minimize: scaled to ~1
    scale = float(np.ptp(data)) if data is not None and np.size(data) else 1.0
    exact = math.sqrt(result.chisqr / max(result.ndata, 1)) <= 1e-9 * scale
    for name in names:
        par = result.params[name]
        span = par.max - par.min
        if math.isfinite(span) and (abs(par.value - par.min) < 1e-6 * span or abs(par.max - par.value) < 1e-6 * span):
            raise IdentificationError(stage, f"{name} ended on its bound ({par.value:.6g} in [{par.min:.6g}, "
                                             f"{par.max:.6g}]); check the recording and the starting values")
        if exact and par.stderr is None:
            values[name], errors[name] = float(par.value), 0.0
            continue
        if par.stderr is None or not math.isfinite(par.stderr) or par.stderr < 0:
            raise UndeterminedError(stage, name, float(par.value), math.nan)
        stderr = float(par.stderr) * inflation
        if name not in may_be_zero and stderr > 0.5 * abs(par.value):
            raise UndeterminedError(stage, name, float(par.value), stderr)
        values[name], errors[name] = float(par.value), stderr
    return values, errors


def covariance(result: StageResult) -> tuple[list[str], np.ndarray]:
    """(names, covariance) of a stage's values, in SI: standard errors on the diagonal, the
    correlations from the bootstrap replicates where the stage has them for every value, else
    from the fit (a pair the fit does not report is taken as uncorrelated)."""
    names = list(result.values)
    err = np.array([result.stderr[n] for n in names])
    corr = np.eye(len(names))
    if result.samples and all(n in result.samples for n in names) and len(names) > 1:
        corr = np.corrcoef(np.array([result.samples[n] for n in names]))
    else:
        for (a, b), c in result.correlations.items():
            if a in names and b in names:
                i, j = names.index(a), names.index(b)
                corr[i, j] = corr[j, i] = c
    return names, corr * np.outer(err, err)


def undetermined(stage: str, result, names: list[str]) -> dict[str, UndeterminedError]:
    """Those of ``names`` the fit leaves undetermined (check_fit's criterion), with what it found;
    every other failure of check_fit is raised."""
    out = {}
    for name in names:
        try:
            check_fit(stage, result, [name])
        except UndeterminedError as exc:
            out[name] = exc
    return out


def correlations(result, names: list[str]) -> dict[tuple[str, str], float]:
    """Pairwise correlations of the fitted parameters."""
    out = {}
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            c = (result.params[a].correl or {}).get(b)
            if c is not None:
                out[(a, b)] = float(c)
    return out


def cycle_frequency(rec: recordings.Recording, channel: str) -> float:
    """The test's cycle rate [Hz]: the protocol's ``frequency_hz`` when the recording states it,
    else the strongest line of ``channel``'s spectrum (a recording imported from CSV)."""
    stated = rec.meta.extra.get("frequency_hz")
    if stated is not None:
        return float(stated)
    x = rec.data[channel].to_numpy()
    spectrum = np.abs(np.fft.rfft(x - x.mean()))
    f = np.fft.rfftfreq(x.size, 1.0 / rec.meta.sample_rate)
    return float(f[1 + int(np.argmax(spectrum[1:]))])


class Timer:
    """Seconds spent in a block."""

    def __enter__(self) -> Timer:
        self.start = time.perf_counter()
        return self

    def __exit__(self, *exc: object) -> None:
        self.seconds = time.perf_counter() - self.start


def fit_panels(fig, columns: int, column: int, xlabel: str, ylabel: str, unit: str):
    """A fit's axes in column ``column`` (1-based) of ``columns``: measured against model above, the
    residual (measured − model, in ``unit``) beneath on the same x axis. Returns (fit, residual)."""
    grid = getattr(fig, "_fit_grid", None)
    if grid is None or grid.ncols != columns:
        grid = fig.add_gridspec(2, columns, height_ratios=(3, 1))
        fig._fit_grid = grid
    ax = fig.add_subplot(grid[0, column - 1])
    res = fig.add_subplot(grid[1, column - 1], sharex=ax)
    ax.set_ylabel(ylabel)
    ax.tick_params(labelbottom=False)
    res.axhline(0.0, color="0.5", lw=0.6)
    res.set(xlabel=xlabel, ylabel=f"residual [{unit}]")
    return ax, res
