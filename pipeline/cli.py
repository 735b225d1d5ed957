"""The command line: ``python -m pipeline COMMAND``.

A user's mistake (a bad file, parameter or option) ends with one line on stderr naming what is
wrong, and exit status 2; never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import seat
from seat.parameters import UNITS, dumps


def _parameters(source: str) -> seat.SeatParameters:
    """A named seat, or a parameter file."""
    if source in seat.named_seats():
        return seat.named(source)
    if not Path(source).exists():
        raise seat.ParameterError(f"{source}: neither a seat name ({', '.join(seat.named_seats())}) "
                                  "nor an existing parameter file")
    return seat.load(source)


def _cmd_params_show(args: argparse.Namespace) -> int:
    p = _parameters(args.source)
    sys.stdout.write(dumps(p))
    load = p.m if args.load is None else args.load
    k = seat.linear_stiffness(p, load)
    f = (k / (load + p.m_s)) ** 0.5 / (2 * 3.141592653589793)
    s = seat.initial_state(p, load)
    c_v = p.R / (p.kappa - 1)  # J/(kg K)
    tau_as = s.m_as * c_v / (p.alpha_as * p.A_as) if p.alpha_as * p.A_as > 0 else float("inf")
    print(f"# derived at load {load:g} kg: static pressure {seat.static_pressure(p, load) / 1e5:.4f} bar"
          f" abs, adiabatic stiffness {k:.1f} N/m, natural frequency {f:.3f} Hz,"
          f" friction saturation {p.friction_saturation:.2f} N")
    print(f"# air mass {s.m_as * 1e3:.3f} g, thermal time constant m c_v/(alpha A) {tau_as:.2f} s"
          + (f"; reservoir {s.m_add * 1e3:.3f} g, {s.m_add * c_v / (p.alpha_add * p.A_add):.2f} s"
             if p.reservoir and p.alpha_add * p.A_add > 0 else ""))
    return 0


def _cmd_params_check(args: argparse.Namespace) -> int:
    for path in args.files:
        p = seat.load(path)
        print(f"{path}: ok ({p.name}, {'with' if p.reservoir else 'no'} reservoir)")
    return 0


def _cmd_params_units(args: argparse.Namespace) -> int:
    for name, unit in UNITS.items():
        if unit:
            print(f"{name:10s} {unit}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m pipeline", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    params = sub.add_parser("params", help="show or check seat parameter sets")
    psub = params.add_subparsers(dest="action", required=True)
    show = psub.add_parser("show", help="print a parameter set as TOML (SI) with derived figures")
    show.add_argument("source", help="a seat name (conventional, modified, ...) or a TOML file")
    show.add_argument("--load", type=float, default=None, help="load mass [kg] for the derived figures")
    show.set_defaults(func=_cmd_params_show)
    check = psub.add_parser("check", help="validate parameter files")
    check.add_argument("files", nargs="+")
    check.set_defaults(func=_cmd_params_check)
    units = psub.add_parser("units", help="list every parameter with its SI unit")
    units.set_defaults(func=_cmd_params_units)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (seat.ParameterError, seat.InputError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
