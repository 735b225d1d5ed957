"""The seat's parameter set: typed, in SI, with units, checked on construction.

Symbols follow the paper's nomenclature and Appendix A (``A_ef``, ``delta_as``, ``k_ff`` ...).
Two named seats ship in ``seat/data/seats.toml``: ``conventional`` (no reservoir) and
``modified`` (reservoir and throttle), both built on Appendix A; ``section5_optimum`` is the
paper's reported optimum. Parameter files are TOML; a value is either a number in SI or
``{ value = ..., unit = "..." }`` in one of the display units of :mod:`seat.units`.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

from seat import admissible
from seat.units import UnitError, to_si


class ParameterError(ValueError):
    """A parameter set that cannot describe a physical seat; the message names the parameter."""


def _p(unit: str, text: str, source: str = "Appendix A") -> Any:
    """A parameter: its SI unit, what it is, and where its value comes from when no stage
    identifies it (identification's [not_identified] table)."""
    return field(metadata={"unit": unit, "text": text, "source": source})


@dataclass(frozen=True)
class SeatParameters:
    """Every parameter of the seat model (paper section 3.3, 4.3, Appendix A), SI units."""

    # air spring (eqs. 3-6, 13-14)
    A_ef: float = _p("m^2", "effective area of the air spring")
    delta_as: float = _p("1", "reduction ratio of the air spring")
    h0: float = _p("m", "initial height of the air spring")
    A_as: float = _p("m^2", "wall surface of the air spring",
                     "Appendix A: wall surface of the air spring (only α_as·A_as is identifiable)")
    alpha_as: float = _p("W/(m^2 K)", "heat transfer coefficient of the air spring")
    # shock absorber (eq. 7)
    d1: float = _p("N s/m", "linear damping coefficient")
    d2: float = _p("N (s/m)^2", "quadratic damping coefficient")
    d3: float = _p("N (s/m)^3", "cubic damping coefficient")
    delta_d: float = _p("1", "reduction ratio of the shock absorber")
    # friction, Bouc-Wen (eq. 8)
    k_ff: float = _p("N/m", "stiffness at the change of movement direction")
    beta: float = _p("1/m", "hysteresis shape parameter beta")
    gamma: float = _p("1/m", "hysteresis shape parameter gamma")
    # end-stop buffers (eqs. 9-11)
    k_d1: float = _p("N/m", "linear stiffness of the bottom buffers")
    k_d3: float = _p("N/m^3", "cubic stiffness of the bottom buffers")
    k_u1: float = _p("N/m", "linear stiffness of the top buffers")
    k_u3: float = _p("N/m^3", "cubic stiffness of the top buffers")
    d_d: float = _p("m", "lower limit of travel without bottom-buffer contact")
    d_u: float = _p("m", "upper limit of travel without top-buffer contact")
    # masses and gravity (eqs. 2, 12)
    m: float = _p("kg", "suspended (load) mass, the default load of a simulation",
                  "Appendix A: the load, a condition of each test rather than a seat parameter")
    m_s: float = _p("kg", "mass of the suspension affixed to the suspended mass",
                    "Appendix A: the suspension mass carried with the load, not separable in these tests")
    g: float = _p("m/s^2", "gravity constant", "physical constant (Appendix A)")
    # gas and ambient
    p0: float = _p("Pa", "atmospheric pressure", "Appendix A: atmospheric pressure")
    kappa: float = _p("1", "adiabatic coefficient", "physical constant of air (Appendix A)")
    R: float = _p("J/(kg K)", "gas constant of air", "physical constant of air (Appendix A)")
    T_w: float = _p("K", "wall temperature of air spring and reservoir", "Appendix A: wall temperature")
    # reservoir and throttle (eqs. 13-20), used when ``reservoir`` is true
    V_add: float = _p("m^3", "volume of the additional air reservoir",
                      "Appendix A: the reservoir's volume, from its drawing")
    A_add: float = _p("m^2", "wall surface of the additional air reservoir",
                      "Appendix A: wall surface of the reservoir")
    alpha_add: float = _p("W/(m^2 K)", "heat transfer coefficient of the reservoir",
                          "Appendix A: no test of the paper excites the reservoir's heat transfer")
    C: float = _p("m^3/(s Pa)", "critical conductance of the throttle (ISO 6358)")
    b: float = _p("1", "critical pressure ratio of the throttle (ISO 6358)")
    rho_norm: float = _p("kg/m^3", "density at standard conditions (ISO 6358)",
                         "ISO 6358 standard conditions as Appendix A gives them")
    T_norm: float = _p("K", "temperature at standard conditions (ISO 6358)",
                       "ISO 6358 standard conditions as Appendix A gives them")
    r_lam: float = _p("1", "pressure ratio above which the throttle flow is laminar (not in the paper)",
                      "model choice, not in the paper (docs/model.md, departure 6)")
    # the mechanism's inertia (eq. 2 extended; docs/model.md, departure 8): 0 is the paper's model
    m_sh: float = field(default=0.0, metadata={
        "unit": "kg", "text": "effective inertia of the shear mechanism moving with z (not in the paper)",
        "source": "model: 0, the paper's eq. 2 has no mechanism inertia; set by the refinement on the shaker runs"})
    # viscous damping beside the damper (eq. 2 extended; docs/model.md, departure 9): 0 is the paper's model
    d_p: float = field(default=0.0, metadata={
        "unit": "N s/m", "text": "viscous damping of the mechanism's pivots and guides in z, beside the damper "
                                 "(not in the paper)",
        "source": "model: 0, the paper's eq. 2 damps only through the damper; set by the refinement on the "
                  "shaker runs"})
    reservoir: bool = field(default=False, metadata={"unit": "", "text": "reservoir and throttle fitted"})
    name: str = field(default="custom", metadata={"unit": "", "text": "name of the seat"})

    def __post_init__(self) -> None:
        validate(self)

    @property
    def friction_saturation(self) -> float:
        """Saturation force of the corrected Bouc-Wen friction, k_ff/(β+γ) [N]."""
        return self.k_ff / (self.beta + self.gamma)

    @property
    def ride_height(self) -> float:
        """Relative displacement at mid travel, (d_d + d_u)/2 [m], where the seat is levelled."""
        return 0.5 * (self.d_d + self.d_u)

    def replace(self, **changes: Any) -> SeatParameters:
        """A copy with some values changed (SI), validated again."""
        return replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        """All values, SI."""
        return asdict(self)


NUMERIC = tuple(f.name for f in fields(SeatParameters) if f.name not in ("reservoir", "name"))
UNITS: dict[str, str] = {f.name: f.metadata["unit"] for f in fields(SeatParameters)}
SOURCES: dict[str, str] = {f.name: f.metadata["source"] for f in fields(SeatParameters) if f.name in NUMERIC}


def validate(p: SeatParameters) -> None:
    """Refuse a parameter set that is not physical, naming the first offending parameter (the
    rules are :mod:`seat.admissible`'s, one per component)."""
    found = admissible.problems({name: getattr(p, name) for name in NUMERIC})
    if found:
        name, why = found[0]
        raise ParameterError(f"parameter {name}: {why}")


# --- files -----------------------------------------------------------------------------------


def _read_toml(path: Path | str) -> dict[str, Any]:
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such parameter file") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the parameter file ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{path}: not valid TOML ({exc})") from None


def _values_si(table: dict[str, Any], origin: str) -> dict[str, float]:
    """Parameter values from a TOML table, converted once to SI."""
    out: dict[str, float] = {}
    for name, raw in table.items():
        if name not in UNITS or name in ("reservoir", "name"):
            raise ParameterError(f"{origin}: unknown parameter {name!r}")
        if isinstance(raw, dict):
            if set(raw) != {"value", "unit"}:
                raise ParameterError(f"{origin}: parameter {name}: give {{ value = ..., unit = ... }}")
            value, unit = raw["value"], raw["unit"]
        else:
            value, unit = raw, UNITS[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"{origin}: parameter {name}: must be a number, got {value!r:.40}")
        try:
            out[name] = to_si(float(value), str(unit), UNITS[name])
        except UnitError as exc:
            raise ParameterError(f"{origin}: parameter {name}: {exc}") from None
        except OverflowError:
            raise ParameterError(f"{origin}: parameter {name}: {str(value)[:20]}... is too large for a "
                                 "number") from None
    return out


def _data_file(name: str) -> Path:
    return Path(str(resources.files("seat") / "data" / name))


def appendix_a() -> dict[str, float]:
    """The paper's Appendix A, SI (without the seat's choices)."""
    path = _data_file("appendix_a.toml")
    return _values_si(_read_toml(path)["parameters"], str(path))


def named_seats() -> tuple[str, ...]:
    """Names of the seats shipped in ``seat/data/seats.toml``."""
    table = _read_toml(_data_file("seats.toml"))
    return tuple(k for k in table if k != "model")


def model_defaults() -> dict[str, float]:
    """Model parameters the paper does not have (``[model]`` of seats.toml), SI."""
    path = _data_file("seats.toml")
    return _values_si(_read_toml(path)["model"], f"{path} [model]")


def named(name: str) -> SeatParameters:
    """A shipped seat of seats.toml (:func:`named_seats`): ``conventional``, ``modified``,
    ``section5_optimum``, ``appendix-a`` (= modified), ``conventional_paper_fit`` (docs/paper.md)."""
    path = _data_file("seats.toml")
    table = _read_toml(path)
    if name == "model" or name not in table:
        raise ParameterError(f"unknown seat {name!r} (known: {', '.join(named_seats())})")
    values = appendix_a() | model_defaults()
    seat = table[name]
    values |= _values_si(seat.get("parameters", {}), f"{path} [{name}]")
    return _construct(values, reservoir=bool(seat["reservoir"]), name=name, origin=str(path))


def conventional() -> SeatParameters:
    """The conventional seat: Appendix A, no reservoir."""
    return named("conventional")


def modified() -> SeatParameters:
    """The modified seat: Appendix A with the reservoir and throttle."""
    return named("modified")


def _construct(values: dict[str, Any], *, reservoir: bool, name: str, origin: str) -> SeatParameters:
    missing = [n for n in NUMERIC if n not in values]
    if missing:
        raise ParameterError(f"{origin}: parameter {missing[0]}: missing")
    try:
        return SeatParameters(**values, reservoir=reservoir, name=name)
    except ParameterError as exc:
        raise ParameterError(f"{origin}: {exc}") from None


# the friction law's labels (DESIGN §Physics 3): the paper's, which this project keeps, and the
# standard Bouc-Wen form's; a file says which it uses, so that neither is misread as the other
BOUC_WEN = {
    "paper": "dF_ff/dt = -k_ff v - gamma |v| F_ff + beta v |F_ff| (eq. 8 as corrected; saturates at k_ff/(beta+gamma))",
    "standard": "dz/dt = A v - beta |v| z - gamma v |z| with z = -F_ff (the paper's gamma is this beta, "
                "its beta this gamma)",
}


def bouc_wen_comment() -> list[str]:
    """The lines a parameter file or report writes next to beta and gamma."""
    return [f"# beta, gamma in the paper's labels: {BOUC_WEN['paper']}",
            f"#   in the standard form {BOUC_WEN['standard']}"]


def _bouc_wen_labels(head: dict[str, Any], raw: dict[str, Any], path: Path | str,
                     own_output: bool = False) -> dict[str, Any]:
    """``raw``'s beta and gamma in the paper's labels. A file that gives beta != gamma must say
    which labels it uses ([seat] bouc_wen = "paper" or "standard"); "standard" ones are swapped.
    ``own_output``: the file is one of this project's identifications (it has [provenance])."""
    labels = head.get("bouc_wen")
    if labels is None and own_output:
        labels = "paper"  # written by this project's identification before files declared their labels
    if labels is None:
        if "beta" in raw or "gamma" in raw:
            beta, gamma = raw.get("beta"), raw.get("gamma")
            if beta != gamma:
                raise ParameterError(f"{path}: [seat] does not say which Bouc-Wen labels beta and gamma use; add "
                                     f'bouc_wen = "paper" ({BOUC_WEN["paper"]}) or "standard"')
        return raw
    if labels not in BOUC_WEN:
        raise ParameterError(f"{path}: [seat] bouc_wen = {labels!r}: write \"paper\" or \"standard\"")
    if labels == "standard":
        raw = dict(raw)
        raw["beta"], raw["gamma"] = raw.pop("gamma", None), raw.pop("beta", None)
        raw = {k: v for k, v in raw.items() if v is not None}
    return raw


def load(path: Path | str) -> SeatParameters:
    """Read a parameter file written by :func:`save` or by hand.

    ``[seat]`` gives ``name``, ``reservoir``, optionally ``base`` (a named seat whose values
    fill in what ``[parameters]`` leaves out) and ``bouc_wen``, the labels of beta and gamma
    (required when they differ: :data:`BOUC_WEN`). Without a base, every parameter of the paper
    must be given; those it does not have (r_lam) default to seats.toml's ``[model]``.
    """
    table = _read_toml(path)
    # identification's files add what each value rests on; the parameter set is [seat] and [parameters]
    unknown = set(table) - {"seat", "parameters", "identified", "not_identified", "residuals", "provenance"}
    if unknown:
        raise ParameterError(f"{path}: unknown section [{sorted(unknown)[0]}]")
    for section, entry in table.items():
        if not isinstance(entry, dict):
            raise ParameterError(f"{path}: {section} must be a table ([{section}]), not {type(entry).__name__} "
                                 f"{entry!r:.40}")
    head = table.get("seat", {})
    values: dict[str, Any] = dict(model_defaults())
    if "base" in head:
        try:
            values = named(str(head["base"])).as_dict()
        except ParameterError as exc:
            raise ParameterError(f"{path}: [seat] base: {exc}") from None
        reservoir_default = values.pop("reservoir")
        values.pop("name")
    else:
        reservoir_default = False
    own = "provenance" in table and str(table["provenance"].get("package", "")).startswith("seat-rig")
    values |= _values_si(_bouc_wen_labels(head, table.get("parameters", {}), path, own), str(path))
    reservoir = head.get("reservoir", reservoir_default)
    if not isinstance(reservoir, bool):
        raise ParameterError(f"{path}: [seat] reservoir must be true or false")
    return _construct(values, reservoir=reservoir, name=str(head.get("name", Path(path).stem)),
                      origin=str(path))


def toml_string(text: str) -> str:
    """``text`` as a TOML basic string, quotes, backslashes and control characters escaped (JSON's
    escapes are all TOML's), so that a seat named like ``seat "42" C:/lab`` with a backslash reads back."""
    return json.dumps(str(text), ensure_ascii=False).replace("\x7f", "\\u007f")  # DEL: JSON leaves it, TOML not


def toml_comment(text: str) -> str:
    """``text`` safe inside a TOML comment: control characters (a line break, DEL), which TOML
    refuses there, written as their escapes."""
    return "".join(ch if ch == "\t" or (ord(ch) >= 0x20 and ord(ch) != 0x7F) else ch.encode("unicode_escape").decode()
                   for ch in str(text))


def dumps(p: SeatParameters) -> str:
    """The parameter set as TOML, SI, one commented line per value (round-trips exactly)."""
    lines = ["[seat]", f"name = {toml_string(p.name)}", f"reservoir = {'true' if p.reservoir else 'false'}",
             'bouc_wen = "paper"  # the labels of beta and gamma (see [parameters])', "", "[parameters]  # SI units"]
    for f in fields(SeatParameters):
        if f.name in NUMERIC:
            if f.name == "beta":
                lines += bouc_wen_comment()
            lines.append(f"{f.name} = {getattr(p, f.name)!r}  # [{f.metadata['unit']}] {f.metadata['text']}")
    return "\n".join(lines) + "\n"


def save(p: SeatParameters, path: Path | str, *, overwrite: bool = False) -> Path:
    """Write ``p`` to ``path`` (temporary name, then rename); refuse to replace a file unless asked."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise ParameterError(f"{path}: exists already (pass overwrite=True to replace it)")
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(dumps(p), encoding="utf-8")
    tmp.replace(path)
    return path
