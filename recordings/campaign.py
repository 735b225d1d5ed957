"""A test campaign: the seats, loads, excitations and runs a rig records, and which conditions the
validation's tables, checks and figures are drawn for.

The paper's campaign ships as ``recordings/data/campaign_paper.toml``; a laboratory's is a file of
the same form. The virtual rig plays it (:class:`recordings.virtual_rig.RigConfig`), and Table 1,
its regression, the WNP calibration, the loads check and the figures read it, so a campaign with
other loads, excitations or a subset of the seats needs no code. The seats are the model's two,
conventional and modified (:data:`SEATS`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from recordings.excitation import CLASSES, InputClass, declared_class
from recordings.format import RecordingError, read_toml

SEATS = ("conventional", "modified")  # the model's two seats (seat.conventional, seat.modified)


@dataclass(frozen=True)
class Reference:
    """The condition of Table 1 and its regression: one seat at one load [kg]."""

    seat: str
    load: float


@dataclass(frozen=True)
class Comparison:
    """Two seats compared at loads [kg] under excitations, in a frequency band [Hz] (§5.3)."""

    baseline: str
    candidate: str
    loads: tuple[float, ...]
    excitations: tuple[str, ...]
    band: tuple[float, float]


@dataclass(frozen=True)
class Campaign:
    """What a rig records and what validation reports of it."""

    name: str
    seats: tuple[str, ...]
    loads: tuple[float, ...]  # kg on the seat (without m_s); characterisation at the first
    excitations: tuple[str, ...]
    runs_per_condition: int
    shaker_duration: float  # s
    shaker_fs: float  # Hz
    reference: Reference
    comparison: Comparison | None
    classes: dict[str, InputClass] = field(default_factory=dict)  # the campaign's own excitations
    # the paper's own campaign (its file says `paper = true`): only then do the paper's Table 1
    # columns, its regression on the Appendix A seat and its reproduction appear in the results
    paper: bool = False

    @property
    def input_classes(self) -> dict[str, InputClass]:
        """Every excitation the campaign's runs may name: ISO 7096's, the paper's WNP and its own."""
        return CLASSES | self.classes


def _floats(table: dict[str, Any], key: str, origin: str) -> tuple[float, ...]:
    values = table.get(key)
    if not (isinstance(values, list) and values and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        and v > 0 for v in values)):
        raise RecordingError(f"{origin}: {key} must be a non-empty list of positive numbers, got {values!r}")
    return tuple(float(v) for v in values)


def _strings(table: dict[str, Any], key: str, origin: str) -> tuple[str, ...]:
    values = table.get(key)
    if not (isinstance(values, list) and values and all(isinstance(v, str) and v for v in values)):
        raise RecordingError(f"{origin}: {key} must be a non-empty list of names, got {values!r}")
    return tuple(values)


def _number(table: dict[str, Any], key: str, origin: str) -> float:
    value = table.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise RecordingError(f"{origin}: {key} must be a positive number, got {value!r}")
    return float(value)


def _name(table: dict[str, Any], key: str, origin: str) -> str:
    value = table.get(key)
    if not (isinstance(value, str) and value):
        raise RecordingError(f"{origin}: {key} must be a name, got {value!r}")
    return value


def parse(table: dict[str, Any], origin: str) -> Campaign:
    """A campaign from its TOML tables; a missing or wrong entry is a one-line error naming it."""
    unknown = set(table) - {"campaign", "reference", "comparison", "excitations"}
    if unknown:
        raise RecordingError(f"{origin}: unknown section [{sorted(unknown)[0]}]")
    c, r = table.get("campaign", {}), table.get("reference", {})
    where, ref = f"{origin} [campaign]", f"{origin} [reference]"
    runs = c.get("runs_per_condition")
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise RecordingError(f"{where}: runs_per_condition must be a whole number >= 1, got {runs!r}")
    comparison = None
    if "comparison" in table:
        k, cmp = table["comparison"], f"{origin} [comparison]"
        band = _floats(k, "band_hz", cmp)
        if len(band) != 2 or not band[0] < band[1]:
            raise RecordingError(f"{cmp}: band_hz must be [low, high] with low < high, got {list(band)}")
        comparison = Comparison(_name(k, "baseline", cmp), _name(k, "candidate", cmp), _floats(k, "loads_kg", cmp),
                                _strings(k, "excitations", cmp), (band[0], band[1]))
    classes = {name: declared_class(name, spec, origin) for name, spec in table.get("excitations", {}).items()}
    excitations = _strings(c, "excitations", where)
    unknown_exc = [e for e in excitations if e not in CLASSES and e not in classes]
    if unknown_exc:
        raise RecordingError(f"{where}: excitation {unknown_exc[0]!r} is neither a class of ISO 7096 nor the paper's "
                             f"WNP; declare it as [excitations.{unknown_exc[0]}]")
    seats, loads = _strings(c, "seats", where), _floats(c, "loads_kg", where)
    odd = [s for s in seats if s not in SEATS]
    if odd:
        raise RecordingError(f"{where}: seat {odd[0]!r}: the model's seats are {' and '.join(SEATS)} (without and "
                             "with the reservoir and throttle); name each run's seat by one of them")
    reference = Reference(_name(r, "seat", ref), _number(r, "load_kg", ref))
    if reference.seat not in seats or reference.load not in loads:
        raise RecordingError(f"{ref}: the {reference.seat} seat at {reference.load:g} kg is not a condition of "
                             f"[campaign] (seats {', '.join(seats)}; loads {', '.join(f'{m:g}' for m in loads)} kg)")
    if comparison is not None:
        cmp = f"{origin} [comparison]"
        for name in (comparison.baseline, comparison.candidate):
            if name not in seats:
                raise RecordingError(f"{cmp}: seat {name!r} is not a seat of [campaign] ({', '.join(seats)})")
        for m in comparison.loads:
            if m not in loads:
                raise RecordingError(f"{cmp}: load {m:g} kg is not a load of [campaign]")
        for e in comparison.excitations:
            if e not in excitations:
                raise RecordingError(f"{cmp}: excitation {e!r} is not an excitation of [campaign]")
    paper = c.get("paper", False)
    if not isinstance(paper, bool):
        raise RecordingError(f"{where}: paper must be true (the paper's own campaign) or false, got {paper!r}")
    return Campaign(_name(c, "name", where), seats, loads,
                    excitations, runs, _number(c, "shaker_duration_s", where),
                    _number(c, "shaker_fs_hz", where), reference, comparison, classes, paper)


def load(path: Path | str) -> Campaign:
    """The campaign file at ``path``."""
    return parse(read_toml(path, "campaign"), str(path))


def from_conditions(conditions: list[tuple[str, float, str]], runs_per_condition: int, shaker_fs: float,
                    shaker_duration: float) -> Campaign:
    """The campaign a set of shaker conditions (seat, load [kg], excitation) amounts to, for
    recordings made without a campaign file: its seats, loads and excitations as recorded; the
    reference condition the paper's (conventional, 100 kg) where recorded, else the first
    conventional (else first) seat at its most recorded load; the paper's comparison (modified
    against conventional, 0.5-4 Hz) at every load and excitation both seats were recorded at."""
    if not conditions:
        raise RecordingError("no shaker conditions to make a campaign of")

    def ordered(values):
        return tuple(dict.fromkeys(values))

    seats = ordered(sorted({c[0] for c in conditions}, key=lambda s: (s != "conventional", s != "modified", s)))
    loads = ordered(c[1] for c in conditions)
    excitations = ordered(sorted({c[2] for c in conditions}, key=lambda e: (e not in ("WNP", "EM3", "EM6"), e)))
    paper_ref = PAPER.reference
    if any((c[0], c[1]) == (paper_ref.seat, paper_ref.load) for c in conditions):
        reference = paper_ref
    else:
        first = seats[0]
        at = [c[1] for c in conditions if c[0] == first]
        reference = Reference(first, max(dict.fromkeys(at), key=at.count))
    comparison = None
    cmp = PAPER.comparison
    if cmp is not None:
        both = [(m, e) for (s, m, e) in conditions if s == cmp.baseline and (cmp.candidate, m, e) in set(conditions)]
        if both:
            comparison = Comparison(cmp.baseline, cmp.candidate, tuple(sorted({m for m, _ in both})),
                                    ordered(e for e in excitations if any(e == x for _, x in both)), cmp.band)
    return Campaign("derived from the recordings", seats, loads, excitations, runs_per_condition, shaker_duration,
                    shaker_fs, reference, comparison)


def paper() -> Campaign:
    """The paper's campaign (``recordings/data/campaign_paper.toml``)."""
    return load(Path(str(resources.files("recordings") / "data" / "campaign_paper.toml")))


PAPER = paper()
