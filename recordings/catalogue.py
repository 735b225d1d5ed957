"""The test catalogue: every rig test of the paper, its protocol and the channels it must carry.

In the characterisation tests the rig holds the seat's (or the component's) upper part on a load
cell and moves the lower part (DESIGN.md, simulation modes); on the shaker the platform moves
and the seat carries its load. Channel units are SI; a recording whose channel has another unit,
or lacks a required channel, is refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from recordings.format import RecordingError


@dataclass(frozen=True)
class Channel:
    """A signal the rig records: its SI unit, what it is, which way is positive, and its frame."""

    name: str
    unit: str
    text: str
    positive: str  # the sign convention: what a positive reading means
    frame: str  # the origin the reading is measured from


CHANNELS: dict[str, Channel] = {c.name: c for c in (
    Channel("z", "m", "suspension relative displacement x - x_s, the paper's coordinate (free travel "
            "d_d < z < d_u)", "seat moving up relative to the platform (extension)",
            "absolute: the model's z, in which the buffers sit at d_d and d_u"),
    Channel("F", "N", "load-cell force on the held upper part", "pushing the held part up (the suspension "
            "carrying it)", "absolute in the friction and buffer tests (the model's force sum has no offset); the "
            "air-spring test fits an offset"),
    Channel("p_as", "Pa", "air-spring pressure", "above vacuum", "absolute"),
    Channel("p_add", "Pa", "reservoir pressure", "above vacuum", "absolute"),
    Channel("mdot", "kg/s", "throttle mass flow", "air flowing into the air spring", "absolute"),
    Channel("h_as", "m", "air-spring height (its own coordinate; V_as = A_ef h_as)", "the air spring "
            "extending", "absolute: h_as = 0 at zero volume"),
    Channel("s_d", "m", "damper stroke (its own coordinate)", "the damper extending",
            "any constant offset (only its changes are used)"),
    Channel("v_d", "m/s", "damper velocity (its own coordinate)", "the damper extending", "absolute"),
    Channel("F_d", "N", "damper force on its upper eye", "pushing the upper eye up (away from the lower)",
            "any constant offset (fitted)"),
    Channel("a_platform", "m/s^2", "platform (cabin floor) vertical acceleration", "upwards",
            "inertial (its mean is taken off)"),
    Channel("x_platform", "m", "platform vertical displacement", "upwards", "any constant offset"),
    Channel("a_seat", "m/s^2", "seat (suspended mass) vertical acceleration", "upwards", "inertial"),
)}

CHARACTERISATION, VALIDATION = "characterisation", "validation"  # what a test kind is for

# a recording whose channel was exported as a change from ride height says so in its metadata
# (extra[frame_key(channel)] = CHANGE): the import placed it at a nominal origin, which a stage
# may correct (h_as's from the air-spring test's pressure-volume curve)
CHANGE = "change from ride height"


# channels whose reading has a physical lower bound, and what a reading below it most likely is
POSITIVE: dict[str, str] = {
    "h_as": "an air-spring height is positive (its own coordinate, V = A_ef·h_as): is it a change from ride "
            "height? (frame = \"change\" in the layout, --change h_as for import-csv)",
    "p_as": "an absolute pressure is positive: is it a gauge reading? (unit \"bar g\", \"kPa(g)\", ...)",
    "p_add": "an absolute pressure is positive: is it a gauge reading? (unit \"bar g\", \"kPa(g)\", ...)",
}


# the largest magnitude a reading of a seat suspension's channel can have, SI: an order above what
# any seat test reaches (travel 0.15 m, accelerations 30 m/s², forces 10 kN, pressures 12 bar);
# a reading beyond it is a unit or a transducer fault, not a measurement
PLAUSIBLE: dict[str, float] = {"z": 1.0, "h_as": 1.0, "s_d": 1.0, "x_platform": 1.0, "v_d": 20.0,
                               "a_platform": 500.0, "a_seat": 500.0, "F": 1e5, "F_d": 1e5,
                               "p_as": 1e7, "p_add": 1e7, "mdot": 1.0}


def physical_problems(channel: str, x, t=None) -> list[str]:
    """What is impossible in the SI readings ``x`` of ``channel``: samples not finite, a magnitude
    beyond :data:`PLAUSIBLE`, a non-positive reading of a :data:`POSITIVE` channel (empty when nothing).
    With the sample times ``t`` [s], the first sample not finite is located."""
    if not x.size:
        return []
    unit = CHANNELS[channel].unit if channel in CHANNELS else ""
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        where = "" if t is None else f" (the first at t = {float(t[bad[0]]):.6g} s)"
        return [f"channel {channel!r} has {bad.size} samples not finite{where}"]
    largest = float(np.max(np.abs(x)))
    if channel in PLAUSIBLE and largest > PLAUSIBLE[channel]:
        return [f"channel {channel!r} reads {largest:.6g} {unit}, beyond any seat test's ({PLAUSIBLE[channel]:g} "
                f"{unit}): a unit or a transducer fault?"]
    if channel in POSITIVE and float(x.min()) <= 0.0:
        return [f"channel {channel!r} reads down to {float(x.min()):.6g} {unit}: {POSITIVE[channel]}"]
    return []


def frame_key(channel: str) -> str:
    """The metadata key that records ``channel``'s frame when it is not the catalogue's."""
    return f"frame_{channel}"


def is_change(extra: dict[str, str], channel: str) -> bool:
    """Whether a recording (its metadata's ``extra``) gives ``channel`` as a change from ride height."""
    return extra.get(frame_key(channel)) == CHANGE


@dataclass(frozen=True)
class TestKind:
    """One kind of rig test: what the rig does, what it records, and what it is for."""

    __test__ = False  # not a pytest class

    name: str
    title: str
    paper: str  # where the paper describes it
    protocol: str
    required: tuple[str, ...]  # channels every consumer of the test reads
    figures: dict[str, float] = field(default_factory=dict)  # the protocol's numbers, SI
    optional: tuple[str, ...] = ()  # channels recorded when the rig has them, read by no stage
    role: str = CHARACTERISATION  # CHARACTERISATION (identification) or VALIDATION (shaker runs)

    @property
    def channels(self) -> tuple[str, ...]:
        """Required, then optional channels."""
        return self.required + self.optional


SHAKER, DAMPING = "shaker", "damping"  # the validation kinds, by name

KINDS: dict[str, TestKind] = {k.name: k for k in (
    TestKind("geometry", "Shear-mechanism geometry", "§3.4 (reduction ratios)",
             "Slow triangle stroke of the suspension over its free travel; the air-spring height and "
             "the damper stroke are measured against the suspension displacement; delta_as and delta_d "
             "are the ratios of the motions.",
             ("z", "h_as", "s_d"), {"frequency_hz": 0.01, "amplitude_m": 0.06, "cycles": 1}),
    TestKind("air_spring", "Air spring alone, slow triangle", "§3.4, Fig. 3",
             "The air spring alone, closed, its upper part on the load cell, reciprocated by a triangle "
             "of 1 mHz and +/-30 mm about its ride-height position; force, pressure and height. Nearly "
             "isothermal: it carries A_ef (eq. 3) and the volume law (eqs. 4-6), not the heat transfer.",
             ("F", "p_as", "h_as"), {"frequency_hz": 1e-3, "amplitude_m": 0.030, "cycles": 1}),
    TestKind("air_spring_relaxation", "Air spring alone, quick compression and hold", "§3.4 (eq. 4)",
             "The air spring alone, closed, compressed quickly (stroke and time in the figures) and held "
             "still for a minute; the pressure relaxes with the thermal time constant, which carries the "
             "heat-transfer coefficient alpha_as.",
             ("F", "p_as", "h_as"), {"stroke_m": 0.020, "ramp_s": 0.2, "hold_s": 60.0}),
    TestKind("damper", "Shock absorber alone, sine", "§3.4, Fig. 4",
             "The damper alone, moved sinusoidally at 1.67 Hz, +/-12.5 mm as the paper does, and a second "
             "run at +/-25 mm so that the fitted polynomial covers the shaker runs' velocities; force, "
             "velocity and stroke in the damper's own coordinate.",
             ("F_d", "v_d", "s_d"), {"frequency_hz": 1.67, "amplitude_m": 0.0125, "cycles": 10}),
    TestKind("friction", "Suspension friction, small triangle", "§3.4, Fig. 5",
             "The whole suspension, air spring at the working pressure of the stated load and damper "
             "fitted, moved by a triangle of +/-2 mm with rounded reversals, at 1 Hz and at a slower "
             "rate; force, displacement and pressure.",
             ("F", "z", "p_as"), {"frequency_hz": 1.0, "amplitude_m": 0.002, "cycles": 6,
                                  "rounding_s": 0.02}),
    TestKind("buffers", "End-stop buffers, slow triangle", "§3.4, Fig. 6",
             "The whole suspension with the air spring pumped to the load's pressure and closed, moved by "
             "a triangle of 2 mHz and +/-80 mm about ride height, as the paper does; a second run strokes "
             "deeper, into each buffer up to a stated force limit. Force, displacement and pressure.",
             ("F", "z", "p_as"), {"frequency_hz": 2e-3, "amplitude_m": 0.080, "cycles": 1}),
    TestKind("throttle", "Throttle flow", "§4.4, Fig. 9c",
             "Both pressures imposed: the air spring held at 8 bar absolute and the reservoir raised by "
             "a regulator at 0.48 bar/min from atmospheric to the air-spring pressure; the mass flow is "
             "measured (positive into the air spring).",
             ("p_as", "p_add", "mdot"), {"p_as_pa": 8e5, "ramp_pa_per_s": 0.48e5 / 60}),
    TestKind(SHAKER, "Shaker run", "§3.5, §5.3, Figs. 7, 15, 16",
             "The loaded seat on the vibration platform driven by an excitation (WNP, EM3, EM6), 180 s "
             "by default, three runs per condition (ISO 10326-1); platform acceleration and "
             "displacement, seat acceleration, suspension relative displacement.",
             ("a_platform", "a_seat", "z"), {"duration_s": 180.0}, optional=("x_platform",), role=VALIDATION),
    TestKind(DAMPING, "ISO 10326-1 damping test", "ISO 10326-1 (referenced by ISO 7096)",
             "The seat loaded with a 75 kg inert mass, driven by a logarithmic sinusoidal sweep through "
             "the suspension's resonance at constant platform displacement amplitude; the "
             "transmissibility at resonance. The amplitude (+/-10 mm) and sweep are this project's "
             "choice, not figures confirmed from the standard's text.",
             ("a_platform", "a_seat", "z"),
             {"load_kg": 75.0, "f_start_hz": 0.5, "f_end_hz": 3.0, "sweep_s": 120.0, "amplitude_m": 0.010},
             optional=("x_platform",), role=VALIDATION),
)}




def kinds_for(role: str) -> tuple[str, ...]:
    """The test kinds of ``role`` (CHARACTERISATION or VALIDATION), in catalogue order."""
    return tuple(k for k, v in KINDS.items() if v.role == role)


def kind(name: str) -> TestKind:
    """The catalogue entry ``name``; an unknown name is a one-line error."""
    if name not in KINDS:
        raise RecordingError(f"unknown test kind {name!r} (known: {', '.join(KINDS)})")
    return KINDS[name]


def channel_problems(test_kind: str, units: dict[str, str]) -> list[str]:
    """What is wrong with a recording's channels for its test kind (empty when nothing)."""
    if test_kind not in KINDS:
        return [f"unknown test kind {test_kind!r}"]
    problems = []
    for name in KINDS[test_kind].required:
        if name not in units:
            problems.append(f"channel {name!r} required by a {test_kind} test is missing")
        elif units[name] != CHANNELS[name].unit:
            problems.append(f"channel {name!r} has unit {units[name]!r}, expected {CHANNELS[name].unit!r}")
    for name, unit in units.items():
        if name in CHANNELS and name not in KINDS[test_kind].required and unit != CHANNELS[name].unit:
            problems.append(f"channel {name!r} has unit {unit!r}, expected {CHANNELS[name].unit!r}")
    return problems


def require(test_kind: str, units: dict[str, str], origin: str) -> None:
    """Refuse a recording that lacks a required channel or carries a wrong unit (first problem)."""
    problems = channel_problems(test_kind, units)
    if problems:
        raise RecordingError(f"{origin}: {problems[0]}")
