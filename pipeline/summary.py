"""``summary.json``: a campaign's results, machine-readable (schema :data:`SCHEMA`, docs/summary.md).

The schema is the dataclasses of this module: :class:`Summary` and what it holds. Numbers are
SI (a field's name carries another unit where it has one: ``load_kg``, ``travel_mm``), JSON
``null`` stands for a value that does not exist (no limit set, no standard error), and every
check carries its status (``pass``, ``FAIL``, ``gap``, ``n/a``, ``report``), limit and the limit's source.
:func:`from_json` reads a file back into the same objects (checked field by field, so a file of
another schema is refused by name), which the tests round-trip.
"""

from __future__ import annotations

import json
import math
import types
import typing
from dataclasses import asdict, dataclass, field, fields, is_dataclass
from pathlib import Path

from pipeline.provenance import Input, Provenance

SCHEMA = "seat-rig/summary/2"  # 2: the paper reproduction (paper), the gap status, d_p


class SummaryError(ValueError):
    """A summary file that is not of :data:`SCHEMA`; the message names the file and the field."""


@dataclass(frozen=True)
class Parameter:
    """One model parameter as validated: SI value and standard error, and how a report shows it."""

    name: str  # the paper's symbol (seat.parameters)
    value: float
    unit: str  # SI
    stderr: float | None  # 1 σ; None for a value not identified
    display_value: str  # rounded to its significance, in display_unit
    display_stderr: str | None
    display_unit: str
    source: str  # the stage that identified it, "refinement", or where an assumed value comes from


@dataclass(frozen=True)
class Run:
    """One shaker run of a condition (ISO 10326-1's consecutive runs)."""

    file: str
    run: int
    held_out: bool  # not in the refinement's training split
    a_w_platform: float  # m/s², Wk-weighted r.m.s.
    a_w_seat: float  # m/s²
    seat_measured: float  # SEAT [-]
    seat_simulated: float
    travel_measured_mm: float  # peak-to-peak relative displacement
    travel_simulated_mm: float


@dataclass(frozen=True)
class Condition:
    """One seat, load and excitation over its runs."""

    seat: str
    load_kg: float
    excitation: str
    class_band_hz: list[float] | None  # the input class's band (ISO 7096), None for a campaign's own
    runs: list[Run]
    seat_measured: float  # mean over the runs
    seat_measured_spread: float  # largest relative deviation of a run from the mean
    seat_simulated: float
    travel_measured_mm: float
    travel_simulated_mm: float
    a_w_platform: float  # m/s², mean
    a_w_seat: float  # m/s², mean
    vdv_seat: float  # m/s^1.75, mean
    resonance_hz: float | None  # the pooled measured Ha's peak (0.5-5 Hz, coherence ≥ coherence_min)
    resonance_ha: float | None
    seat_limit: float | None  # the laboratory's limit for the class (limits file), None when not set
    seat_status: str  # pass / FAIL against seat_limit, n/a without one
    seat_error: float | None  # (simulated − measured)/measured mean SEAT over the held-out runs
    travel_error: float | None
    worst_ha_error: float | None  # the worst coherent 1/3-octave band of 0.5-10 Hz


@dataclass(frozen=True)
class Damping:
    """One damping test (sine sweep): the transmissibility's resonance."""

    file: str
    seat: str
    load_kg: float
    f_measured_hz: float
    peak_measured: float  # |H1| at resonance [-]
    f_simulated_hz: float
    peak_simulated: float
    peak_limit: float | None
    status: str  # pass / FAIL / n/a


@dataclass(frozen=True)
class Check:
    name: str
    status: str  # pass, FAIL, gap (a documented miss, its cause in detail), n/a, report
    detail: str
    limit: str | None
    source: str | None


@dataclass(frozen=True)
class Assumed:
    """A choice the paper leaves unstated, as reconstructed from its numbers (docs/paper.md)."""

    name: str
    value: float
    unit: str
    source: str


@dataclass(frozen=True)
class Reproduced:
    """One of the paper's simulated Table 1 figures from stated assumptions."""

    figure: str  # "WNP SEAT", "WNP travel" [m], ...
    paper: float
    reconstructed: float  # under the reconstructed choices
    limit: float  # relative (issue 16 item 5)
    status: str  # pass, FAIL or gap
    gap: str | None  # the documented cause of a gap
    first_choices: float  # under the first choices (flat WNP at 71 mm, Appendix A's δ_d)


@dataclass(frozen=True)
class Reproduction:
    """The paper's Table 1 from stated assumptions (``make validate``; docs/paper.md)."""

    assumptions: list[Assumed]
    figures: list[Reproduced]
    realisations: int  # per figure
    duration_s: float  # per run


@dataclass(frozen=True)
class Figure:
    file: str  # relative to the summary's folder; an SVG beside each PNG
    caption: str


@dataclass(frozen=True)
class TestSheet:
    """The test's particulars, as ISO 10326-1 / ISO 7096 reports ask for them."""

    seats: list[str]
    loads_kg: list[float]
    excitations: list[str]
    runs_per_condition: int
    sample_rate_hz: float
    run_duration_s: float
    recorded: str  # the recordings' date where they state one
    rig: str  # the rig's description as recorded (the first shaker run's rig.toml / import.txt)
    calibration: str  # the transducers' calibration as recorded
    limits_file: str | None
    limits_source: str | None
    coherence_min: float  # γ² below which transmissibility is greyed


@dataclass(frozen=True)
class Summary:
    """A validation's results (and, once ``make optimise`` has run, the optimisation's)."""

    schema: str
    campaign: str
    reference: str  # "conventional seat, 100 kg"
    model: str  # "refined" or "component-only"
    verdict: str  # one paragraph
    provenance: Provenance
    test_sheet: TestSheet
    parameters: list[Parameter]
    conditions: list[Condition]
    table1: list[dict[str, float | str | None]]
    damping: list[Damping]
    checks: list[Check]
    figures: list[Figure]
    counts: dict[str, int] = field(default_factory=dict)  # checks by status
    optimisation: dict[str, typing.Any] | None = None  # see pipeline.optimise.summary
    paper: Reproduction | None = None  # the paper's campaign only


def _finite(x: object) -> object:
    """NaN and ±inf as null (JSON has neither)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    return x


def to_json(s: Summary) -> str:
    return json.dumps(_finite(asdict(s)), indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def _build(tp, value, where: str):
    """``value`` read as type ``tp`` (a dataclass, list[..], dict[str, ..], a union, a scalar)."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(tp)
        if value is None and type(None) in options:
            return None
        errors = []
        for option in (o for o in options if o is not type(None)):
            try:
                return _build(option, value, where)
            except SummaryError as exc:
                errors.append(str(exc))
        raise SummaryError(errors[0] if errors else f"{where}: null not allowed")
    if tp is typing.Any:
        return value
    if is_dataclass(tp):
        if not isinstance(value, dict):
            raise SummaryError(f"{where}: expected an object")
        hints = typing.get_type_hints(tp)
        names = {f.name for f in fields(tp)}
        unknown = set(value) - names
        if unknown:
            raise SummaryError(f"{where}: unknown field {sorted(unknown)[0]!r}")
        kwargs = {}
        for f in fields(tp):
            if f.name in value:
                kwargs[f.name] = _build(hints[f.name], value[f.name], f"{where}.{f.name}")
        try:
            return tp(**kwargs)
        except TypeError:
            missing = [f.name for f in fields(tp) if f.name not in value]
            raise SummaryError(f"{where}: missing field {missing[0]!r}") from None
    if origin is list or origin is tuple:
        if not isinstance(value, list):
            raise SummaryError(f"{where}: expected a list")
        (item,) = typing.get_args(tp)[:1]
        out = [_build(item, v, f"{where}[{k}]") for k, v in enumerate(value)]
        return tuple(out) if origin is tuple else out
    if origin is dict:
        if not isinstance(value, dict):
            raise SummaryError(f"{where}: expected an object")
        _, item = typing.get_args(tp)
        return {k: _build(item, v, f"{where}.{k}") for k, v in value.items()}
    if tp is float:
        if value is None:  # a NaN or an infinity, written as null
            return math.nan
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise SummaryError(f"{where}: expected a number, got {value!r}")
        return value  # an int stays an int: written again, the same text
    if tp in (int, str, bool):
        if not isinstance(value, tp) or (tp is int and isinstance(value, bool)):
            raise SummaryError(f"{where}: expected {tp.__name__}, got {value!r}")
        return value
    if tp is type(None):
        if value is not None:
            raise SummaryError(f"{where}: expected null")
        return None
    raise SummaryError(f"{where}: no reader for {tp}")


def from_json(text: str, origin: str = "summary.json") -> Summary:
    """The :class:`Summary` of a ``summary.json``'s text (a one-line error naming the field)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SummaryError(f"{origin}: not JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        raise SummaryError(f"{origin}: not a summary of schema {SCHEMA!r}")
    try:
        return _build(Summary, data, origin)
    except SummaryError:
        raise
    except (TypeError, ValueError) as exc:
        raise SummaryError(f"{origin}: {exc}") from None


def read(path: Path) -> Summary:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SummaryError(f"{path}: cannot be read ({exc})") from None
    return from_json(text, str(path))


OPTIMISATION_SCHEMA = "seat-rig/optimisation/1"
OPTIMISATION_KEYS = ("provenance", "weight", "paper_weight", "optimum", "table2", "figures")


def read_optimisation(path: Path) -> dict[str, typing.Any]:
    """An optimisation's summary.json (schema :data:`OPTIMISATION_SCHEMA`), its keys checked."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SummaryError(f"{path}: not an optimisation summary ({exc})") from None
    if not isinstance(data, dict) or data.get("schema") != OPTIMISATION_SCHEMA:
        raise SummaryError(f"{path}: not a summary of schema {OPTIMISATION_SCHEMA!r}")
    missing = [k for k in OPTIMISATION_KEYS if k not in data]
    if missing:
        raise SummaryError(f"{path}: missing field {missing[0]!r}")
    try:
        Provenance.from_dict(data["provenance"])
        figures = [Figure(**f) for f in data["figures"]]
    except (TypeError, KeyError, AttributeError) as exc:
        raise SummaryError(f"{path}: a malformed provenance or figures entry ({exc})") from None
    if not all(isinstance(f.file, str) and isinstance(f.caption, str) for f in figures):
        raise SummaryError(f"{path}: figures must be {{file, caption}} texts")
    return data


__all__ = ["SCHEMA", "Check", "Condition", "Damping", "Figure", "Input", "Parameter", "Provenance", "Run",
           "Summary", "SummaryError", "TestSheet", "from_json", "read", "to_json"]
