"""The virtual rig: plays every test of the catalogue on a plant and records what its sensors see.

The plant is richer than the model being identified: the shear mechanism's inertia (which the
paper's model neglects) moves with the suspension, and every signal passes the sensor chain of
:mod:`recordings.sensors` (anti-alias filter, offsets, noise, 16-bit conversion). Each effect
can be switched off (:meth:`RigConfig.ideal`). The truth is a modified seat's parameter set
(Appendix A by default); the conventional seat is the same without its reservoir. Everything is
deterministic given the seed: each run draws from its own stream, seeded by the rig's seed and
the run's name.
"""

from __future__ import annotations

import itertools
import json
import tomllib
import zlib
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

import seat
from recordings import catalogue, excitation, manifest, sensors
from recordings.campaign import PAPER, Campaign
from recordings.folders import NEEDS, claimed, staged
from recordings.format import FORMAT_VERSION, RecordingError, TestMeta
from recordings.io import write
from seat.forces import damper_force, throttle_mass_flow
from seat.parameters import dumps, model_defaults
from seat.progress import phase

# the paper-like plant's effects (docs/paper.md §6): N s/m in the pivots, N/m of guide mounts
PAPER_LIKE = {"extra_damping": 75.0, "guide_bushing": 300e3}


def with_guide_bushing(p: seat.SeatParameters, k_b: float) -> seat.SeatParameters:
    """``p``'s friction seen through guide mounts of stiffness ``k_b`` [N/m] in series: the
    pre-sliding stiffness k_ff·k_b/(k_ff + k_b), β and γ scaled with it so that the saturation
    force k_ff/(β + γ) (eq. 8 as corrected, DESIGN §Physics 3) is unchanged; 0 leaves ``p``."""
    if not k_b:
        return p
    k = p.k_ff * k_b / (p.k_ff + k_b)
    return p.replace(k_ff=k, beta=p.beta * k / p.k_ff, gamma=p.gamma * k / p.k_ff)


@dataclass(frozen=True)
class RigConfig:
    """What the virtual rig plays and how realistic it is."""

    seed: int = 1
    sensors: sensors.SensorEffects = field(default_factory=sensors.SensorEffects)
    shear_inertia: float = 4.0  # kg moving with z; 0 switches the effect off
    # N s/m, a viscous force in the mechanism's pivots beside the damper (the second plant's
    # effect, docs/validation.md "The second plant"); 0, the default, has none
    extra_damping: float = 0.0
    # N/m, rubber mounts of the guide rollers in series with the friction's pre-sliding stiffness
    # k_ff: the plant's friction sticks through k_ff·k_b/(k_ff + k_b), saturating at the same force
    # (the paper-like plant, docs/paper.md §6); 0, the default, is rigid
    guide_bushing: float = 0.0
    oversample: int = 4  # plant rate / sample rate
    # the campaign played (default: the paper's, recordings/data/campaign_paper.toml; for_campaign)
    shaker_duration: float = PAPER.shaker_duration  # s
    shaker_fs: float = PAPER.shaker_fs  # Hz
    runs_per_condition: int = PAPER.runs_per_condition
    seats: tuple[str, ...] = PAPER.seats
    loads: tuple[float, ...] = PAPER.loads  # kg; characterisation at the first
    excitations: tuple[str, ...] = PAPER.excitations
    buffer_force_limit: float = 2000.0  # N, the deeper buffer stroke's end points
    excitation_classes: tuple[excitation.InputClass, ...] = ()  # a campaign's own excitations
    # the friction test as a lab without the paper's fitted sensor records it: with the rig's
    # long-stroke displacement transducer (0.05 mm) at LAB_GRADE_FS, not the short-stroke one at 1 kHz
    lab_grade_friction: bool = False

    @classmethod
    def for_campaign(cls, campaign: Campaign, **changes) -> RigConfig:
        """The rig playing ``campaign``'s seats, loads, excitations and runs."""
        return replace(cls(), shaker_duration=campaign.shaker_duration, shaker_fs=campaign.shaker_fs,
                       runs_per_condition=campaign.runs_per_condition, seats=campaign.seats, loads=campaign.loads,
                       excitations=campaign.excitations, excitation_classes=tuple(campaign.classes.values()),
                       **changes)

    @classmethod
    def paper_like(cls, **changes) -> RigConfig:
        """The plant whose unmodelled effects depart from the model as the paper's seat did
        (docs/paper.md §6): pivot damping and compliant guide mounts, no shear inertia."""
        return replace(cls(), shear_inertia=0.0, extra_damping=PAPER_LIKE["extra_damping"],
                       guide_bushing=PAPER_LIKE["guide_bushing"], **changes)

    @classmethod
    def ideal(cls, **changes) -> RigConfig:
        """The plant as the model sees it: no sensor effects and no shear inertia."""
        effects = sensors.SensorEffects(anti_alias=False, offsets=False, noise=False, quantisation=False)
        return replace(cls(sensors=effects, shear_inertia=0.0), **changes)

    @classmethod
    def noise_only(cls, **changes) -> RigConfig:
        """The ideal plant with each sensor's white noise: what the standard errors are judged on."""
        effects = sensors.SensorEffects(anti_alias=False, offsets=False, noise=True, quantisation=False)
        return replace(cls.ideal(), sensors=effects, **changes)

    def describe(self) -> dict:
        """The configuration as plain data (for the manifest and the rig.toml attachment)."""
        d = asdict(self)
        d["format_version"] = FORMAT_VERSION
        if not self.excitation_classes:
            del d["excitation_classes"]  # the paper's campaign: the manifest as before
        if not self.extra_damping:
            del d["extra_damping"]  # the default plant: the manifest as before
        if not self.guide_bushing:
            del d["guide_bushing"]
        d["wnp_rms"] = excitation.WNP_RMS  # recordings made at another WNP level are other recordings
        return d


@dataclass(frozen=True)
class Run:
    """One recording the rig will make."""

    name: str  # file stem
    kind: str
    seat: str
    load: float
    fs: float
    excitation: str = ""
    run: int = 1
    figures: dict[str, float] = field(default_factory=dict)


def plan(config: RigConfig) -> list[Run]:
    """Every run of the catalogue, in the order the rig plays them."""
    load = config.loads[0]
    fig = {k: dict(v.figures) for k, v in catalogue.KINDS.items()}
    friction_fs = LAB_GRADE_FS if config.lab_grade_friction else 1000.0
    runs = [
        Run("geometry", "geometry", "conventional", load, 100.0, figures=fig["geometry"]),
        Run("air_spring", "air_spring", "conventional", load, 100.0, figures=fig["air_spring"]),
        Run("air_spring_relaxation", "air_spring_relaxation", "conventional", load, 100.0,
            figures=fig["air_spring_relaxation"]),
        Run("damper_12.5mm", "damper", "conventional", 0.0, 1000.0, run=1, figures=fig["damper"]),
        Run("damper_25mm", "damper", "conventional", 0.0, 1000.0, run=2,
            figures=fig["damper"] | {"amplitude_m": 0.025}),
        Run("friction_1Hz", "friction", "conventional", load, friction_fs, run=1, figures=fig["friction"]),
        Run("friction_0.1Hz", "friction", "conventional", load, friction_fs, run=2,
            figures=fig["friction"] | {"frequency_hz": 0.1, "cycles": 3}),
        Run("buffers_80mm", "buffers", "conventional", load, 100.0, run=1, figures=fig["buffers"]),
        Run("buffers_deep", "buffers", "conventional", load, 100.0, run=2,
            figures=fig["buffers"] | {"force_limit_N": config.buffer_force_limit}),
        Run("throttle", "throttle", "modified", 0.0, 10.0, figures=fig["throttle"]),
    ]
    for seat_name in config.seats:
        for m in config.loads:
            for exc in config.excitations:
                for k in range(1, config.runs_per_condition + 1):
                    runs.append(Run(f"shaker_{seat_name}_{m:g}kg_{exc}_run{k}", catalogue.SHAKER, seat_name, m,
                                    config.shaker_fs, exc, k, {"duration_s": config.shaker_duration}))
    for seat_name in config.seats:
        d = fig[catalogue.DAMPING]
        runs.append(Run(f"damping_{seat_name}_{d['load_kg']:g}kg", catalogue.DAMPING, seat_name, d["load_kg"],
                        config.shaker_fs, "sine sweep", 1, d))
    return runs


# --- motions ----------------------------------------------------------------------------------


def _time(duration: float, rate: float) -> np.ndarray:
    return np.arange(round(duration * rate)) / rate


def _smooth(x: np.ndarray, width_s: float, rate: float) -> np.ndarray:
    """Round the corners of a piecewise-linear motion with a Hann window ``width_s`` wide."""
    n = max(1, round(width_s * rate))
    if n < 3:
        return x
    w = np.hanning(n)
    w /= w.sum()
    padded = np.concatenate([np.full(n, x[0]), x, np.full(n, x[-1])])
    return np.convolve(padded, w, mode="same")[n:-n]


def _through(points: list[float], speed: float, rate: float, hold: float = 2.0,
             dwell: float = 0.0) -> np.ndarray:
    """Constant-speed moves through ``points`` [m] at ``speed`` [m/s], held ``hold`` s at both ends
    and ``dwell`` s at each turning point (so that rounding the corners keeps their extremes)."""
    xs = [np.full(round(hold * rate), points[0])]
    for i, (a, b) in enumerate(itertools.pairwise(points)):
        if i > 0 and dwell > 0:
            xs.append(np.full(round(dwell * rate), a))
        n = max(2, round(abs(b - a) / speed * rate))
        xs.append(np.linspace(a, b, n, endpoint=False))
    xs.append(np.full(round(hold * rate), points[-1]))
    return np.concatenate(xs)


def _faded_sine(amplitude: float, f: float, cycles: int, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """A sine of ``cycles`` full cycles, faded in and out over one extra cycle each, and its
    exact derivative."""
    t = _time((cycles + 2) / f, rate)
    T = 1 / f
    x = np.minimum(t / T, (t[-1] - t) / T)
    ramp = (x > 0) & (x < 1)
    env = np.where(x >= 1, 1.0, 0.5 - 0.5 * np.cos(np.pi * np.clip(x, 0, 1)))
    dx = np.where(t / T < (t[-1] - t) / T, 1 / T, -1 / T)
    d_env = np.where(ramp, 0.5 * np.pi * np.sin(np.pi * np.clip(x, 0, 1)) * dx, 0.0)
    w = 2 * np.pi * f
    return amplitude * env * np.sin(w * t), amplitude * (d_env * np.sin(w * t) + env * w * np.cos(w * t))


# --- plants, one per test kind: true signals at the plant rate --------------------------------

Plant = Callable[[Run, "Truth", RigConfig, float, np.random.Generator], dict[str, np.ndarray]]


@dataclass(frozen=True)
class Truth:
    """The parameter sets the plant runs on."""

    conventional: seat.SeatParameters
    modified: seat.SeatParameters

    def of(self, name: str) -> seat.SeatParameters:
        return self.modified if name == "modified" else self.conventional

    @classmethod
    def from_modified(cls, p: seat.SeatParameters) -> Truth:
        return cls(conventional=p.replace(reservoir=False, name="conventional"),
                   modified=p.replace(reservoir=True, name="modified"))


def _geometry(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    p = truth.conventional
    a = run.figures["amplitude_m"]
    speed = 4 * a * run.figures["frequency_hz"]
    z = _through([p.ride_height, p.ride_height + a, p.ride_height - a, p.ride_height], speed, rate)
    return {"z": z, "h_as": z / p.delta_as + p.h0, "s_d": (z - p.ride_height) / p.delta_d}


def _air_spring_alone(p: seat.SeatParameters, h: np.ndarray, load: float,
                      rate: float) -> dict[str, np.ndarray]:
    """The closed air spring alone, in its own coordinate h (V = A_ef h), levelled for ``load``."""
    z = p.delta_as * (h - p.h0)
    out = seat.simulate_prescribed(p, z, rate, load, switch_off=("friction", "damper", "buffers"))
    return {"F": p.A_ef * (out["p_as"].to_numpy() - p.p0), "p_as": out["p_as"].to_numpy(), "h_as": h}


def _air_spring(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    p = truth.conventional
    h_ride = p.ride_height / p.delta_as + p.h0
    a = run.figures["amplitude_m"]
    speed = 4 * a * run.figures["frequency_hz"]
    h = _smooth(_through([h_ride, h_ride + a, h_ride - a, h_ride], speed, rate, dwell=1.0), 1.0, rate)
    return _air_spring_alone(p, h, run.load, rate)


def _relaxation(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    p = truth.conventional
    h_ride = p.ride_height / p.delta_as + p.h0
    f = run.figures
    t_ramp = _time(f["ramp_s"], rate)
    ramp = h_ride - f["stroke_m"] * (0.5 - 0.5 * np.cos(np.pi * t_ramp / f["ramp_s"]))
    h = np.concatenate([np.full(round(2.0 * rate), h_ride), ramp,
                        np.full(round(f["hold_s"] * rate), h_ride - f["stroke_m"])])
    return _air_spring_alone(p, h, run.load, rate)


def _damper(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    p = truth.conventional
    f = run.figures
    s, v = _faded_sine(f["amplitude_m"], f["frequency_hz"], int(f["cycles"]), rate)
    # eq. 7 in the damper's own coordinate: the force on its upper eye, velocity u = v
    F = damper_force(v, p.d1, p.d2, p.d3, 1.0)
    return {"F_d": F, "v_d": v, "s_d": s}


def _suspension(p: seat.SeatParameters, z: np.ndarray, load: float, rate: float,
                config: RigConfig) -> dict[str, np.ndarray]:
    """The whole suspension moved by the rig: the load cell reads ΣF less the mechanism's inertia
    and its pivots' viscous force."""
    out = seat.simulate_prescribed(p, z, rate, load)
    z_dot = out["z_dot"].to_numpy()
    z_ddot = np.gradient(z_dot, 1 / rate)
    F = out["F_total"].to_numpy() - config.shear_inertia * z_ddot - config.extra_damping * z_dot
    return {"F": F, "z": z, "p_as": out["p_as"].to_numpy()}


def _friction(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    p = truth.conventional
    f = run.figures
    a, freq = f["amplitude_m"], f["frequency_hz"]
    points = [p.ride_height] + [p.ride_height + s * a for _ in range(int(f["cycles"])) for s in (1, -1)]
    z = _smooth(_through([*points, p.ride_height], 4 * a * freq, rate, hold=1.0), f["rounding_s"], rate)
    return _suspension(p, z, run.load, rate, config)


def _buffers(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    p = truth.conventional
    f = run.figures
    a, speed = f["amplitude_m"], 4 * f["amplitude_m"] * f["frequency_hz"]
    if "force_limit_N" in f:
        lo, hi = _buffer_limits(p, f["force_limit_N"])
    else:
        lo, hi = p.ride_height - a, p.ride_height + a
    z = _smooth(_through([p.ride_height, hi, lo, p.ride_height], speed, rate, dwell=2.0), 2.0, rate)
    return _suspension(p, z, run.load, rate, config)


def _buffer_limits(p: seat.SeatParameters, force: float) -> tuple[float, float]:
    """Relative displacements at which each buffer pushes back with ``force`` [N]."""
    from scipy.optimize import brentq

    def bottom(e: float) -> float:
        return e * (p.k_d1 + p.k_d3 * e * e) - force

    def top(e: float) -> float:
        return e * (p.k_u1 + p.k_u3 * e * e) - force

    return p.d_d - brentq(bottom, 0.0, 1.0), p.d_u + brentq(top, 0.0, 1.0)


def _throttle(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    p = truth.modified
    f = run.figures
    duration = (f["p_as_pa"] - p.p0) / f["ramp_pa_per_s"]
    t = _time(duration + 10.0, rate)
    p_add = np.minimum(p.p0 + f["ramp_pa_per_s"] * np.maximum(t - 5.0, 0.0), f["p_as_pa"])
    p_as = np.full_like(t, f["p_as_pa"])
    # slow: both volumes at wall temperature
    mdot = throttle_mass_flow(p_as, p_add, p.T_w, p.T_w, p.C, p.b, p.rho_norm, p.T_norm, p.r_lam)
    return {"p_as": p_as, "p_add": p_add, "mdot": mdot}


def _shake(p: seat.SeatParameters, acc: np.ndarray, load: float, rate: float,
           config: RigConfig) -> dict[str, np.ndarray]:
    out = seat.simulate(p, acc, rate, load, shear_inertia=config.shear_inertia, extra_damping=config.extra_damping)
    return {"a_platform": acc, "x_platform": excitation.displacement(acc, rate),
            "a_seat": out["x_ddot"].to_numpy(), "z": out["z"].to_numpy()}


def _shaker(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    declared = {c.name: c for c in config.excitation_classes}
    acc = excitation.synthesise(declared.get(run.excitation, run.excitation), run.figures["duration_s"], rate,
                                int(rng.integers(2**31)))
    return _shake(truth.of(run.seat), acc, run.load, rate, config)


def _damping(run: Run, truth: Truth, config: RigConfig, rate: float, rng) -> dict[str, np.ndarray]:
    f = run.figures
    f0, f1, T = f["f_start_hz"], f["f_end_hz"], f["sweep_s"]
    t = _time(T, rate)
    k = np.log(f1 / f0) / T
    phase = 2 * np.pi * f0 * (np.exp(k * t) - 1) / k
    env = np.clip(np.minimum(t, T - t) / 2.0, 0, 1)  # 2 s fades
    x = f["amplitude_m"] * (0.5 - 0.5 * np.cos(np.pi * env)) * np.sin(phase)
    acc = np.gradient(np.gradient(x, 1 / rate), 1 / rate)
    return _shake(truth.of(run.seat), acc, run.load, rate, config)


# transducers a test brings of its own, in place of the rig's defaults
FITTED_SENSORS: dict[str, dict[str, sensors.Sensor]] = {"friction": {"z": sensors.SHORT_STROKE_Z}}
LAB_GRADE_FS = 200.0  # Hz, the friction test's sample rate with RigConfig.lab_grade_friction


def fitted_sensors(kind: str, config: RigConfig) -> dict[str, sensors.Sensor]:
    """The transducers test ``kind`` brings of its own (none for a lab-grade friction test)."""
    if kind == "friction" and config.lab_grade_friction:
        return {}
    return FITTED_SENSORS.get(kind, {})

PLANTS: dict[str, Plant] = {"geometry": _geometry, "air_spring": _air_spring,
                            "air_spring_relaxation": _relaxation, "damper": _damper,
                            "friction": _friction, "buffers": _buffers, "throttle": _throttle,
                            catalogue.SHAKER: _shaker, catalogue.DAMPING: _damping}


# --- recording ---------------------------------------------------------------------------------


def _rng(config: RigConfig, run: Run) -> np.random.Generator:
    return np.random.default_rng([config.seed, zlib.crc32(run.name.encode())])


def record(run: Run, truth: Truth, config: RigConfig) -> tuple[TestMeta, pd.DataFrame]:
    """Play one run on the plant and return what the rig records."""
    rng = _rng(config, run)
    if config.guide_bushing:
        truth = Truth(with_guide_bushing(truth.conventional, config.guide_bushing),
                      with_guide_bushing(truth.modified, config.guide_bushing))
    rate = run.fs * config.oversample
    true = PLANTS[run.kind](run, truth, config, rate, rng)
    measured = sensors.measure(true, rate, run.fs, config.sensors, rng, fitted_sensors(run.kind, config))
    n = len(next(iter(measured.values())))
    data = pd.DataFrame(measured, index=pd.Index(np.arange(n) / run.fs, name="t"))
    data.attrs["units"] = {c: catalogue.CHANNELS[c].unit for c in data.columns}
    meta = TestMeta(test_kind=run.kind, seat=run.seat, load_mass=run.load, sample_rate=run.fs,
                    run=run.run, excitation=run.excitation,
                    notes=f"virtual rig, seed {config.seed}",
                    extra={k: repr(float(v)) for k, v in run.figures.items()} | {"virtual_rig": "1"})
    return meta, data


def record_runs(folder: Path | str, truth: Truth, config: RigConfig,
                kinds: tuple[str, ...] | None = None) -> Path:
    """Write the runs of :func:`plan` whose kind is in ``kinds`` (by default every characterisation
    test of the catalogue) to ``folder``, as plain recordings without a
    manifest: a scratch set for identification, not a rig folder (:func:`record_all`)."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    for run in plan(config):
        if run.kind in (kinds if kinds is not None else catalogue.kinds_for(catalogue.CHARACTERISATION)):
            meta, data = record(run, truth, config)
            write(out / f"{run.name}.mcap", meta, data)
    return out


def _attachments(truth: Truth, config: RigConfig, run: Run) -> dict[str, bytes]:
    rig = ["# virtual rig configuration (recordings/virtual_rig.py)", f"seed = {config.seed}",
           f"shear_inertia_kg = {config.shear_inertia!r}", f"extra_damping_N_s_per_m = {config.extra_damping!r}",
           f"guide_bushing_N_per_m = {config.guide_bushing!r}",
           f"oversample = {config.oversample}",
           f"lab_grade_friction = {str(config.lab_grade_friction).lower()}",
           "[sensor_effects]"] + [f"{k} = {str(v).lower()}" for k, v in asdict(config.sensors).items()]
    calibration = ["# sensor chain: noise r.m.s., offset bound, 16-bit range, in SI",
                   f"anti_alias = \"{sensors.AA_ORDER}th-order Butterworth at {sensors.AA_CUTOFF} fs\""]
    for name in catalogue.KINDS[run.kind].channels:
        s = (sensors.SENSORS | fitted_sensors(run.kind, config))[name]
        calibration.append(f"{name} = {{ noise_rms = {s.noise_rms!r}, offset_max = {s.offset_max!r}, "
                           f"range = [{s.range_lo!r}, {s.range_hi!r}], lsb = {s.lsb!r}, "
                           f"relative_noise = {s.relative_noise!r} }}")
    return {"rig.toml": ("\n".join(rig) + "\n").encode(),
            "calibration.toml": ("\n".join(calibration) + "\n").encode(),
            "truth.toml": dumps(truth.of(run.seat)).encode()}


def _same_truth(had: object, wanted: str) -> bool:
    """Whether a manifest's truth (TOML text) is the wanted one: the same values, a parameter
    added since (m_sh, d_p) counted at its model default."""
    if not isinstance(had, str):
        return False
    try:
        a, b = tomllib.loads(had), tomllib.loads(wanted)
    except tomllib.TOMLDecodeError:
        return False
    defaults = model_defaults()
    values = [{**defaults, **t.get("parameters", {})} for t in (a, b)]
    return a.get("seat") == b.get("seat") and values[0] == values[1]


def record_all(out_dir: Path | str, truth: Truth | None = None, config: RigConfig | None = None, *,
               overwrite: bool = False) -> Iterator[tuple[Run, Path]]:
    """Write every run of :func:`plan` to ``out_dir``; yields each run and the file it will be
    (the campaign is written to ``<out_dir>.partial`` with its manifest last, and renamed when
    whole; an earlier folder replaced with ``overwrite`` is kept as ``<out_dir>.previous``).

    A folder that already holds this very set (same configuration and truth, files intact) is
    left as it is; one that holds other recordings is refused unless ``overwrite``. A progress
    step (:mod:`seat.progress`).
    """

    out = Path(out_dir)
    truth = truth or Truth.from_modified(seat.modified())
    config = config or RigConfig()
    runs = plan(config)
    wanted = json.loads(json.dumps({"config": config.describe(), "truth": dumps(truth.modified),
                                    "files": sorted(f"{r.name}.mcap" for r in runs)}))
    have = manifest.read(out) if out.is_dir() else None
    if have is not None and not overwrite:
        same = have.get("config") == wanted["config"] and _same_truth(have.get("truth"), wanted["truth"])
        if same and not manifest.problems(out) and set(have["sha256"]) == set(wanted["files"]):
            return
        older = (have.get("config") or {}).get("format_version")
        if older is not None and older != FORMAT_VERSION:
            raise RecordingError(f"{out}: recorded in format {older}; this version writes {FORMAT_VERSION} "
                                 "(delete the folder or pass --overwrite to record it anew)")
        raise RecordingError(f"{out}: holds recordings of another configuration or truth "
                             "(delete the folder or pass --overwrite)")
    if not overwrite and any(out.glob("*.mcap")):
        raise RecordingError(f"{out}: holds recordings already (delete them or pass --overwrite)")
    with claimed(out, NEEDS["recordings"]), staged(out) as tmp:  # written aside, renamed when whole
        hashes = {}
        with phase("virtual rig", total=len(runs)) as step:
            for run in runs:
                meta, data = record(run, truth, config)
                path = write(tmp / f"{run.name}.mcap", meta, data, attachments=_attachments(truth, config, run),
                             descriptions={c: catalogue.CHANNELS[c].text for c in data.columns})
                hashes[path.name] = manifest.sha256(path)
                step.advance()
                yield run, out / path.name
        manifest.write(tmp, hashes, **wanted)
