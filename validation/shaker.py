"""The validation stage: each shaker recording against the identified seat driven by its platform.

For a recording of seat ``conventional`` or ``modified`` at load m, the identified parameter set
(with the reservoir open for the modified seat) is simulated on the recorded platform
acceleration, less its mean (an accelerometer's offset, which on a shaker that does not drift is
the only mean there is), from static equilibrium at ride height. Measurement and simulation give
the same quantities (:class:`Quantities`), and their relative errors follow.

The simulation is read as the recording was: the relative displacement's transducer noise, as
the recording itself shows it (white noise from its second differences), is added to the
simulated z before its peak-to-peak travel is taken (seeded by the file's name), since a
peak-to-peak of a noisy record exceeds the motion's by about the noise's extremes (0.05 mm is
+0.6 to +0.8 % of EM6's 11 mm). The share the noise adds is kept with each run.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

import recordings
import seat
from identification.common import white_noise_level
from recordings import catalogue
from recordings.excitation import CLASSES, Conformance, InputClass, conformance
from validation.metrics import (
    Transmissibility,
    peak_to_peak,
    rms,
    spectral_seat_factor,
    transmissibility,
    weighted_rms,
)
from validation.weighting import weight

STAGE = "validation"


class ValidationError(Exception):
    """A validation stage cannot go on; the message names the stage, the file and what to check."""

    def __init__(self, stage: str, message: str):
        super().__init__(f"{stage}: {message}")
        self.stage = stage


@dataclass(frozen=True)
class Quantities:
    """What ISO 10326-1 and the paper report of one shaker run (SI units)."""

    a_w_platform: float  # m/s², Wk-weighted r.m.s.
    a_w_seat: float  # m/s²
    seat: float  # SEAT, time domain
    seat_spectral: float  # SEAT from the PSDs (cross-check)
    vdv_seat: float  # m/s^1.75, (∫ a_w⁴ dt)^¼ (ISO 2631-1 eq. 8)
    rms_seat: float  # m/s², unweighted r.m.s. of the seat acceleration (eq. 22)
    travel: float  # m, peak-to-peak relative displacement (eq. 23)
    f: np.ndarray  # Hz, Welch frequencies
    psd_platform: np.ndarray  # (m/s²)²/Hz
    psd_seat: np.ndarray  # (m/s²)²/Hz
    transmissibility: Transmissibility


def quantities(platform_acc: np.ndarray, seat_acc: np.ndarray, z: np.ndarray, fs: float,
               a_w_platform: float | None = None) -> Quantities:
    """The quantities of one run from its platform and seat accelerations and relative displacement
    (``a_w_platform``, when known, saves weighting the platform again)."""
    a_wp = weighted_rms(platform_acc, fs) if a_w_platform is None else a_w_platform
    seat_w = weight(seat_acc, fs)
    a_ws = rms(seat_w)
    t = transmissibility(platform_acc, seat_acc, fs)
    return Quantities(a_wp, a_ws, a_ws / a_wp, spectral_seat_factor(t.f, t.G_xx, t.G_yy),
                      float(np.sum(seat_w**4) / fs) ** 0.25, rms(seat_acc - np.mean(seat_acc)), peak_to_peak(z),
                      t.f, t.G_xx, t.G_yy, t)


@dataclass(frozen=True)
class RunComparison:
    """One shaker recording: measured, simulated, and its input's check against its class."""

    path: Path
    meta: recordings.TestMeta
    measured: Quantities
    simulated: Quantities
    conformance: Conformance | None  # None when the input could not be checked against its class
    t: np.ndarray  # s
    signals: dict[str, np.ndarray]  # a_platform, a_seat, z measured; a_seat_sim, z_sim simulated (as read)
    unchecked: str = ""  # why the input was not checked against its class
    z_noise: float = 0.0  # m, the z transducer's white noise r.m.s. added to the simulation
    travel_noise_share: float = 0.0  # of the simulated travel as read, the share its noise adds

    @property
    def seat_error(self) -> float:
        """(simulated - measured) / measured SEAT."""
        return self.simulated.seat / self.measured.seat - 1

    @property
    def travel_error(self) -> float:
        return self.simulated.travel / self.measured.travel - 1


REQUIRED = catalogue.KINDS[catalogue.SHAKER].required  # a_platform, a_seat, z


def seat_for(p: seat.SeatParameters, meta: recordings.TestMeta) -> seat.SeatParameters:
    """The parameter set of the seat a recording names: the reservoir open only for ``modified``."""
    if meta.seat not in ("conventional", "modified"):
        raise ValidationError(STAGE, f"seat {meta.seat!r} of the recording is neither conventional nor modified")
    return p.replace(reservoir=meta.seat == "modified", name=meta.seat)


def simulation(p: seat.SeatParameters, platform_acc: np.ndarray, fs: float, load: float) -> pd.DataFrame:
    """``seat.simulate`` of ``p`` on a recorded platform acceleration less its mean (every state
    and force; see the module docstring)."""
    return seat.simulate(p, platform_acc - np.mean(platform_acc), fs, load)


def simulate_run(p: seat.SeatParameters, platform_acc: np.ndarray, fs: float, load: float) -> tuple[np.ndarray, ...]:
    """(seat acceleration [m/s²], relative displacement [m]) of ``p`` on the platform acceleration."""
    out = simulation(p, platform_acc, fs, load)
    return out["x_ddot"].to_numpy(), out["z"].to_numpy()


# the shaker's z noise from its 4th differences: a 5 Hz, 5 mm motion at a lab's 200 Hz leaves 0.12
# mm in the second differences beside 0.12 mm of a 0.05 mm noise, and 0.003 mm in the fourth
NOISE_ORDER = 4


def as_read(z_sim: np.ndarray, z_measured: np.ndarray, path: Path) -> tuple[np.ndarray, float, float]:
    """(the simulated z with the transducer's noise the measured z shows [m], that noise's r.m.s.
    [m], the share of the travel it adds): the simulation read through the same sensor."""
    sigma = white_noise_level(z_measured, order=NOISE_ORDER)
    seed = zlib.crc32(path.name.encode("utf-8"))
    read = z_sim + np.random.default_rng(seed).normal(0.0, sigma, z_sim.size)
    clean, noisy = peak_to_peak(z_sim), peak_to_peak(read)
    return read, sigma, (1.0 - clean / noisy) if noisy > 0 else 0.0


def readable(rec: recordings.Recording, path: Path) -> None:
    """Refuse a recording with samples no measurement can have (not finite, implausibly large): a
    result computed from them would be published as NaN or nonsense."""
    for channel in rec.data.columns:
        for problem in catalogue.physical_problems(channel, rec.data[channel].to_numpy()):
            raise ValidationError(STAGE, f"{path}: {problem}")


def compare(path: Path, p: seat.SeatParameters, classes: dict[str, InputClass] = CLASSES) -> RunComparison:
    """Measured against simulated for the shaker recording at ``path``; its input checked against
    its excitation's class in ``classes`` (ISO 7096's and WNP, and a campaign's own)."""
    try:
        rec = recordings.read(path)
    except recordings.RecordingError as exc:
        raise ValidationError(STAGE, str(exc)) from None
    missing = [c for c in REQUIRED if c not in rec.data.columns]
    if missing:
        raise ValidationError(STAGE, f"{path}: shaker recording lacks channel(s) {', '.join(missing)}")
    readable(rec, path)
    fs, load = rec.meta.sample_rate, rec.meta.load_mass
    if not load > 0:
        raise ValidationError(STAGE, f"{path}: load_mass {load!r} kg; a shaker run needs the seat's load")
    a_p, a_s, z = (rec.data[c].to_numpy() for c in REQUIRED)
    try:
        a_sim, z_sim = simulate_run(seat_for(p, rec.meta), a_p, fs, load)
    except (seat.InputError, seat.ParameterError) as exc:
        raise ValidationError(STAGE, f"{path}: {exc}") from None
    exc, check, unchecked = rec.meta.excitation, None, ""
    if exc not in classes:
        unchecked = (f"{exc!r} is not a class of ISO 7096, the paper's WNP or the campaign's own excitations"
                     if exc else "the recording names no excitation")
    else:
        try:
            check = conformance(a_p, fs, classes[exc])
        except recordings.RecordingError as error:
            unchecked = str(error)
    measured = quantities(a_p, a_s, z, fs)
    z_read, sigma, share = as_read(z_sim, z, path)
    simulated = quantities(a_p, a_sim, z_read, fs, measured.a_w_platform)
    return RunComparison(path, rec.meta, measured, simulated, check,
                         rec.data.index.to_numpy(),
                         {"a_platform": a_p, "a_seat": a_s, "z": z, "a_seat_sim": a_sim, "z_sim": z_read}, unchecked,
                         sigma, share)


def resimulated(run: RunComparison, p: seat.SeatParameters) -> RunComparison:
    """``run`` compared with another parameter set ``p``: its measurement kept, its simulation
    made again (the refined model beside the component-only one)."""
    s, fs = run.signals, run.meta.sample_rate
    try:
        a_sim, z_sim = simulate_run(seat_for(p, run.meta), s["a_platform"], fs, run.meta.load_mass)
    except (seat.InputError, seat.ParameterError) as exc:
        raise ValidationError(STAGE, f"{run.path}: {exc}") from None
    z_read, sigma, share = as_read(z_sim, s["z"], run.path)
    simulated = quantities(s["a_platform"], a_sim, z_read, fs, run.measured.a_w_platform)
    return replace(run, simulated=simulated, signals=s | {"a_seat_sim": a_sim, "z_sim": z_read}, z_noise=sigma,
                   travel_noise_share=share)
