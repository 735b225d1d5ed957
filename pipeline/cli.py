"""The command line: ``seat-rig COMMAND`` when installed, ``python -m pipeline COMMAND`` from a checkout.

A user's mistake (a bad file, parameter or option) ends with one line on stderr naming what is
wrong, and exit status 2; never a traceback.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import textwrap
from collections.abc import Sequence
from contextlib import nullcontext
from pathlib import Path

import seat
from optimisation.cluster import SCHEDULER_ENV, DaskMissing
from pipeline import __version__
from recordings import RecordingError, excitation
from recordings.folders import NEEDS, OutputError, claimed
from seat import progress
from seat.parameters import UNITS, dumps
from seat.units import UnitError
from validation.paper_table1 import CURRENT
from validation.uncertainty import SAMPLES

DEFAULT_RECORDINGS = Path("data/recordings")
IDENTIFIED = Path("out/identification/parameters.toml")  # what make identify writes
VALIDATED = Path("out/validation/parameters_refined.toml")  # make validate's refinement of it
TRAVEL_LIMIT_MM = 120.0  # section 5: "the maximum value of suspension travel ... typically about 120 mm"


def _parameters(source: str) -> seat.SeatParameters:
    """A named seat, or a parameter file."""
    if source in seat.named_seats():
        return seat.named(source)
    if not Path(source).exists():
        raise seat.ParameterError(f"{source}: neither a seat name ({', '.join(seat.named_seats())}) "
                                  "nor an existing parameter file")
    return seat.load(source)


def _parameter_file(source: str, out: Path) -> Path:
    """``source`` as a file: a parameter file as it is; a named seat written beside ``out``
    (``<out>/../seats/<name>.toml``, derived from the package's data, so rewriting it loses nothing)."""
    if source not in seat.named_seats():
        _parameters(source)  # the same one-line error for a missing file
        return Path(source)
    path = out.parent / "seats" / f"{source}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(seat.named(source)), encoding="utf-8")
    print(f"validating the named seat {source} (written to {path})", file=sys.stderr)
    return path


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
    status = 0
    for path in args.files:  # every file, each bad one a line on stderr
        try:
            p = seat.load(path)
        except seat.ParameterError as exc:
            print(f"error: {exc}", file=sys.stderr)
            status = 2
            continue
        print(f"{path}: ok ({p.name}, {'with' if p.reservoir else 'no'} reservoir)")
    return status


def _cmd_params_units(args: argparse.Namespace) -> int:
    for name, unit in UNITS.items():
        if unit:
            print(f"{name:10s} {unit}")
    return 0


def _campaign(path: str | None):
    """The campaign file ``path``; None for the default (the paper's, or for validation the one
    the recordings amount to)."""
    from recordings import campaign

    return None if path is None else campaign.load(path)


def _cmd_inspect(args: argparse.Namespace) -> int:
    from recordings import read
    from recordings.check import check, salvage

    status = 0
    given = _campaign(args.campaign)
    classes = given.input_classes if given is not None else None
    for path in args.files:
        try:
            rec = read(path, strict=False, salvage=args.salvage is not None)
            report = check(rec, path, classes)
            if rec.integrity.salvaged:
                print(f"salvaged: {path} -> {salvage(rec, path, args.salvage)}")
        except RecordingError as exc:
            print(f"error: {exc}", file=sys.stderr)
            status = 2
            continue
        print("\n".join(report.lines()))
        if report.problems and status == 0:
            status = 1
    return status


def _cmd_recordings(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from recordings.campaign import PAPER
    from recordings.virtual_rig import RigConfig, Truth, record_all

    truth = Truth.from_modified(_parameters(args.truth) if args.truth else seat.modified())
    config = RigConfig.for_campaign(_campaign(args.campaign) or PAPER, seed=args.seed)
    if args.plant == "paper-like":
        like = RigConfig.paper_like()
        config = replace(config, shear_inertia=like.shear_inertia, extra_damping=like.extra_damping,
                         guide_bushing=like.guide_bushing)
    if args.ideal:
        ideal = RigConfig.ideal()
        config = replace(config, sensors=ideal.sensors, shear_inertia=ideal.shear_inertia)
    effects = {name: False for name in ("anti_alias", "offsets", "noise", "quantisation")
               if getattr(args, f"no_{name}")}
    config = replace(config, sensors=replace(config.sensors, **effects))
    if args.no_shear_inertia:
        config = replace(config, shear_inertia=0.0)
    if args.extra_damping is not None:
        if not (math.isfinite(args.extra_damping) and args.extra_damping >= 0):
            print(f"error: --extra-damping {args.extra_damping!r}: must be >= 0 N s/m", file=sys.stderr)
            return 2
        config = replace(config, extra_damping=args.extra_damping)
    if args.shaker_seconds is not None:
        config = replace(config, shaker_duration=args.shaker_seconds)
    written = list(record_all(args.out, truth, config, overwrite=args.overwrite))
    if written:
        print(f"{args.out}: {len(written)} recordings written (seed {args.seed}"
              f"{', ideal plant' if args.ideal else ''})")
    else:
        print(f"{args.out}: up to date")
    return 0


def _channel_numbers(items: list[str], flag: str) -> dict[str, float]:
    """``CHANNEL=NUMBER`` options as a dict; a malformed one is a one-line error."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        try:
            out[key.strip()] = float(value)
        except ValueError:
            raise RecordingError(f"{flag} {item!r}: write NAME=NUMBER") from None
        if not sep or not key.strip():
            raise RecordingError(f"{flag} {item!r}: write NAME=NUMBER")
    return out


def _cmd_import_csv(args: argparse.Namespace) -> int:
    from recordings.csv_import import ColumnMap, CsvOptions, import_file

    known = (_campaign(args.campaign).input_classes if args.campaign else excitation.CLASSES)
    if args.excitation and args.excitation not in known:
        raise RecordingError(f"--excitation {args.excitation}: not an excitation of "
                             f"{args.campaign or 'ISO 7096 or the paper'} (known: {', '.join(known)})")
    options = CsvOptions(time=args.time, time_unit=args.time_unit, rate=args.rate, delimiter=args.delimiter,
                         decimal=args.decimal, skip_rows=args.skip_rows, units_row=args.units_row,
                         tolerance=args.tolerance, p0=args.p0, invert=tuple(args.invert), change=tuple(args.change),
                         scale=_channel_numbers(args.scale, "--scale"),
                         offset=_channel_numbers(args.offset, "--offset"),
                         origin=_channel_numbers(args.origin, "--origin"), seat=args.seat, load=args.load,
                         load_is=args.load_is, run=args.run, excitation=args.excitation,
                         figures=_channel_numbers(args.figure, "--figure"))
    out = Path(args.out) if args.out else Path(args.file).with_suffix(".mcap")
    path = import_file(args.file, out, args.test, [ColumnMap.parse(c) for c in args.column], options, args.notes,
                       overwrite=args.overwrite)
    print(f"{path}: written")
    return 0


def _cmd_stages(args: argparse.Namespace) -> int:
    from identification.stages import STAGES

    for n, stage in enumerate(STAGES, 1):
        reads = "; ".join(f"{kind} ({', '.join(ch)})" for kind, ch in stage.reads.items())
        print(f"{n}. {stage.name}: {', '.join(stage.determines)}  [{stage.paper}]")
        print(f"   reads {reads}" + (f"; after {', '.join(stage.after)}" if stage.after else ""))
    return 0


def _cmd_import(args: argparse.Namespace) -> int:
    from recordings import layout
    from recordings.lab_import import import_campaign

    done = import_campaign(layout.load(args.layout), args.exports, args.out, overwrite=args.overwrite)
    for item in done:
        print(item.line)
    written = sum(item.target is not None for item in done)
    print(f"{args.out}: {written} recordings imported, {len(done) - written} files skipped")
    return 0


def _cmd_identify(args: argparse.Namespace) -> int:
    from identification.common import IdentificationError
    from pipeline.identify import identify

    start = _parameters(args.start) if args.start else None  # the options' mistakes before any recording
    folder = Path(args.recordings) if args.recordings else DEFAULT_RECORDINGS
    if not args.recordings:
        _virtual_rig_if_empty(folder)
    try:
        _, results, out = identify(folder, args.out, base=start)
    except IdentificationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for r in results:
        shown = ", ".join(f"{k} = {v:.5g} ± {r.stderr[k]:.2g}" for k, v in r.values.items())
        if r.not_determined:
            names = ", ".join(r.not_determined)
            shown += ("; " if shown else "") + f"not determined: {names} ({next(iter(r.not_determined.values()))[1]})"
        print(f"{r.stage:10s} {r.seconds:6.2f} s  {shown}")
    print(f"{out}: parameters.toml, report.md, figures/ ({sum(r.seconds for r in results):.1f} s)")
    return 0


def _virtual_rig_if_empty(folder: Path) -> None:
    if not any(folder.glob("*.mcap")):
        print(f"{folder}: no recordings; making the virtual rig's first", file=sys.stderr)
        from recordings.virtual_rig import record_all

        for _ in record_all(folder):
            pass


def _stale(parameters: Path, folder: Path) -> str:
    """Why ``parameters`` must be identified again from ``folder`` ('' when it need not)."""
    import hashlib
    import tomllib

    if not parameters.exists():
        return f"{parameters} does not exist"
    try:
        provenance = tomllib.loads(parameters.read_text(encoding="utf-8"))["provenance"]
        inputs = provenance["inputs"]
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, KeyError, TypeError) as exc:
        return f"{parameters} has no provenance ({exc})"
    well_formed = (isinstance(inputs, list) and all(isinstance(i, dict) and isinstance(i.get("file"), str)
                                                     and isinstance(i.get("sha256"), str) for i in inputs)
                   and isinstance(provenance.get("characterisation", []), list))
    if not well_formed:
        return f"{parameters}: its [provenance] is malformed (inputs = [{{ file, sha256 }}, ...])"
    try:
        seat.load(parameters)
    except seat.ParameterError as exc:
        return f"{parameters} cannot be read ({exc})"
    if "characterisation" in provenance:
        from identification.common import IdentificationError, RecordingSet
        from pipeline.identify import characterisation_files

        try:
            now = characterisation_files(RecordingSet(folder))
        except IdentificationError:
            now = []
        added = sorted(set(now) - set(provenance["characterisation"]))
        if added:
            return f"{added[0]} is in {folder} but was not there when {parameters} was identified"
    for item in inputs:
        path = folder / item["file"]
        if not path.exists():
            return f"{path.name}, an input of {parameters}, is not in {folder}"
        if hashlib.sha256(path.read_bytes()).hexdigest() != item["sha256"]:
            return f"{path.name} changed since {parameters} was identified"
    return ""


def _cmd_validate(args: argparse.Namespace) -> int:
    with claimed(args.out, NEEDS["validation"]):
        return _validate(args)


def _validate(args: argparse.Namespace) -> int:
    from identification.common import IdentificationError
    from pipeline.identify import identify
    from pipeline.report import REPORT, SUMMARY
    from pipeline.summary import SummaryError
    from pipeline.validate import OUTPUTS, REFINED, run, write
    from validation.limits import LimitsError
    from validation.limits import load as load_limits
    from validation.shaker import ValidationError

    try:  # the small input files first: their mistakes are found before anything runs
        campaign = _campaign(args.campaign)
        limits = load_limits(args.limits) if args.limits else None
    except LimitsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    parameters = _parameter_file(args.parameters, args.out) if args.parameters else \
        args.identification / "parameters.toml"
    folder = Path(args.recordings) if args.recordings else DEFAULT_RECORDINGS
    if not args.recordings:
        _virtual_rig_if_empty(folder)
    if not args.parameters:
        why = _stale(parameters, folder)
        if why:
            print(f"identifying first: {why}", file=sys.stderr)
            try:
                identify(folder, args.identification)
            except IdentificationError as exc:
                print(f"error: {exc}", file=sys.stderr)
                return 2
    try:
        v = run(folder, parameters, samples=args.samples, campaign=campaign, refined=not args.no_refine, limits=limits)
        extra = tuple(Path(f) for f in (args.campaign, args.limits) if f)
        out = write(v, folder, parameters, args.out, figures=not args.no_figures, extra_inputs=extra)
    except (ValidationError, IdentificationError, LimitsError, SummaryError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    sys.stdout.write(Path(out / "table1.md").read_text(encoding="utf-8"))
    passed = sum(c.passed is True for c in v.checks)
    print(f"{out}: {', '.join(OUTPUTS)}, {SUMMARY}{', ' + REFINED if v.refinement else ''}, figures/ "
          f"({sum(v.seconds.values()):.1f} s); checks: {passed} passed, {len(v.failed)} failed"
          + (f", {len(v.gaps)} documented gaps" if v.gaps else "")
          + (f", {len(v.not_applicable)} not applicable" if v.not_applicable else ""))
    print(f"the campaign's report: {out.parent / REPORT} (and {out.parent / SUMMARY})")
    for c in v.checks:
        if c.passed is None or c.status == "gap":
            print(c.line())
    for c in v.failed:
        print(c.line(), file=sys.stderr)
    return 1 if v.failed else 0


def _cmd_view(args: argparse.Namespace) -> int:
    import shlex

    from pipeline.view import has_display, open_viewer, viewer_command, write_all
    from recordings import catalogue, read_meta

    full_rate = [Path(f) for f in args.full_rate]
    for f in full_rate:  # the options' mistakes before anything is recorded, said or written
        kind = catalogue.KINDS.get(read_meta(f).test_kind)
        if kind is None or kind.role != catalogue.VALIDATION:
            raise RecordingError(f"--full-rate {f}: not a shaker or damping run (the characterisation runs are "
                                 "at full rate in characterisation.rrd)")
    p = _parameters(args.parameters) if args.parameters else (seat.load(IDENTIFIED) if IDENTIFIED.exists() else None)
    if args.files:
        paths = list(dict.fromkeys(Path(f) for f in args.files))  # a recording named twice is viewed once
        missing = [p for p in paths if not p.is_file()]
        if missing:
            raise RecordingError(f"{missing[0]}: no such recording")
    else:
        folder = Path(args.recordings) if args.recordings else DEFAULT_RECORDINGS
        if not args.recordings:
            _virtual_rig_if_empty(folder)
        paths = sorted(folder.glob("*.mcap"))
        if not paths:
            raise RecordingError(f"{folder}: no recordings (.mcap) to view")
    if p is None:
        print(f"{IDENTIFIED}: no identified parameter set (make identify, or seat-rig identify); the recordings "
              "without their simulation" + (", and --full-rate files with none" if full_rate else ""),
              file=sys.stderr)
    # about 10 MB a 180 s shaker run, 31 MB a full-rate file (docs/rerun.md): a margin over both
    with claimed(args.out, 12e6 * len(paths) + 35e6 * len(full_rate)):
        files = write_all(paths, args.out, p, full_rate)
    sizes = ", ".join(f"{f.relative_to(args.out)} ({f.stat().st_size / 1e6:.0f} MB)" for f in files)
    print(f"{args.out}: {sizes}")
    command = " ".join(shlex.quote(c) for c in viewer_command(files))
    if args.no_open or not has_display():
        print(f"open them with: {command}")
    else:
        open_viewer(files)
        print(f"opened in the Rerun viewer ({command})")
    return 0


def _cmd_paper(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from pipeline.paper import Settings, run, write
    if args.realisations < 2:
        raise seat.ParameterError(f"--realisations: {args.realisations}; a spread needs at least 2")
    if not (math.isfinite(args.duration) and args.duration >= 80):
        raise seat.ParameterError(f"--duration: {args.duration} s; checking an input against its class at "
                                  "0.25 Hz resolution needs at least 80 s")
    s = Settings(choices=replace(CURRENT, seeds=tuple(range(args.realisations)), duration=args.duration),
                 optimum=not args.no_optimum, threads=1 if args.serial else None)
    client = _cluster(None) if os.environ.get(SCHEDULER_ENV) and not (args.serial or args.no_optimum) else None
    with claimed(args.out, NEEDS["optimisation"]):
        try:
            st = run(s, client)
        finally:
            if client is not None:
                client.close()
        out = write(st, args.out)
    rec = st.reconstructions[st.chosen]
    print(f"reconstruction: {st.chosen} WNP, " + ", ".join(f"{k} = {v:.4g} ± {rec.stderr[k]:.2g}"
                                                         for k, v in rec.values.items()))
    for t in st.targets:
        dep = f"{t.departure:+.1%}" if t.unit == "%" else f"{t.departure:+.1f} points"
        print(f"  {'met' if t.met else 'GAP':4s} {t.name}: {t.value:.4g} against {t.paper:.4g} ({dep})")
    print(f"{sum(t.met for t in st.targets)} of {len(st.targets)} targets met; {out}/report.md")
    return 0


def _identified_seat() -> Path | str:
    """The seat ``optimise`` takes by default, said on stderr: make validate's refined set when it
    refines the current identification (written after it), else the identification's, else the
    paper's Appendix A."""
    if VALIDATED.is_file() and IDENTIFIED.is_file() and VALIDATED.stat().st_mtime >= IDENTIFIED.stat().st_mtime:
        print(f"note: optimising the validated seat, {VALIDATED} (the identification refined on the shaker runs)",
              file=sys.stderr)
        return VALIDATED
    if IDENTIFIED.is_file():
        print(f"note: optimising the identified seat, {IDENTIFIED} (not refined: make validate refines it)",
              file=sys.stderr)
        return IDENTIFIED
    print(f"note: no identified seat at {IDENTIFIED} (make identify writes it); optimising the paper's "
          "Appendix A seat (--parameters appendix-a)", file=sys.stderr)
    return "appendix-a"


def _sweep_client(args: argparse.Namespace):
    """The dask client optimise's sweep runs on: --scheduler's (or $DASK_SCHEDULER_ADDRESS's
    unless --threads or --serial keep it here), a LocalCluster of --workers; else None (the
    batched kernel in this process)."""
    if args.workers is not None:
        from optimisation.cluster import connect

        return connect(None, args.workers, local=True)
    if args.scheduler or (os.environ.get(SCHEDULER_ENV) and not args.serial and args.threads is None):
        return _cluster(args.scheduler)
    return None


def _cluster(scheduler: str | None):
    """A client of the dask scheduler at ``scheduler`` (else $DASK_SCHEDULER_ADDRESS); one that
    cannot be reached is the user's mistake, named in one line."""
    from optimisation.cluster import connect

    where = f"--scheduler {scheduler}" if scheduler else f"${SCHEDULER_ENV}={os.environ.get(SCHEDULER_ENV)}"
    try:
        return connect(scheduler)
    except DaskMissing:
        raise
    except (OSError, ValueError, TypeError) as exc:  # a malformed address, no scheduler there, a timeout
        raise seat.ParameterError(f"{where}: no dask scheduler reached ({exc})") from None


def _cmd_optimise(args: argparse.Namespace) -> int:
    from optimisation.objective import Constraints
    from pipeline.optimise import Settings, run, write
    from pipeline.summary import SummaryError

    if args.grid < 3:
        raise seat.ParameterError(f"--grid: {args.grid} values per variable; a cubic surface needs at least 3")
    if not (math.isfinite(args.duration) and args.duration >= 20):
        raise seat.ParameterError(f"--duration: {args.duration} s; WNP needs at least 20 s")
    if args.parameters is None:
        args.parameters = str(_identified_seat())
    base = _parameters(args.parameters)
    if not base.reservoir:
        raise seat.ParameterError(f"--parameters {args.parameters}: the seat has no reservoir and throttle "
                                  "(reservoir = false); there is nothing to optimise")
    if args.travel_limit_mm is not None and not (math.isfinite(args.travel_limit_mm) and args.travel_limit_mm > 0):
        raise seat.ParameterError(f"--travel-limit-mm: {args.travel_limit_mm} mm; give a positive travel or "
                                  "--no-travel-limit")
    limit = None if args.no_travel_limit else args.travel_limit_mm * 1e-3
    cons = Constraints(exposure_hours=args.exposure_hours, travel_limit=limit)
    settings = Settings(grid=args.grid, duration=args.duration, load=args.load, seed=args.seed, constraints=cons,
                        wnp=excitation.wnp(args.wnp), wnp_name=args.wnp)
    client = _sweep_client(args)  # before the folder is claimed: a scheduler not reached is no disk error
    with claimed(args.out, NEEDS["optimisation"]):
        try:
            o = run(base, settings, client, threads=1 if args.serial else args.threads)
        except ValueError as exc:
            print(f"error: optimise: {exc}", file=sys.stderr)
            return 2
        finally:
            if client is not None:
                client.close()
        given = Path(args.parameters)
        try:
            out = write(o, args.out, figures=not args.no_figures, inputs=(given,) if given.is_file() else ())
        except SummaryError as exc:
            print(f"error: {exc}; {args.out} is written, the campaign's report is not", file=sys.stderr)
            return 2
    c = o.compromise
    print(f"{len(o.designs)} designs, {o.executor}, sweep {o.seconds['sweep']:.1f} s; maximum compromise w = "
          f"{c.w:.3f}: V_add = {c.x[0] * 1e3:.3f} L, C = {c.x[1] * 1e8:.3f} L/(s bar), delta_d = {c.x[2]:.3f}"
          f" (active bounds: {', '.join(c.active_bounds) or 'none'})")
    for r in o.table2:
        print(f"  {r['excitation']}: SEAT {r['seat_conv']:.3f} -> {r['seat_mod']:.3f} ({r['seat_gain_pct']:.1f} %), "
              f"travel {r['disp_conv_mm']:.1f} -> {r['disp_mod_mm']:.1f} mm ({r['disp_gain_pct']:.1f} %)")
    print(f"{out}: designs.csv, poly_optimal.csv, optimum.toml, table2.csv, report.md, summary.json, figures/")
    report = out.parent / "report.html"
    print(f"the campaign's report: {report} (its optimisation section added)" if (out.parent / "validation").is_dir()
          else f"no validation beside {out}: report.html is written by make validate, then extended here")
    return 0


EXIT_STATUS = """exit status:
  0  done; every check passed
  1  done, but a check failed: the output says which, by how much (validate, inspect)
  2  a user's mistake (a bad file, channel, parameter or option): one line on stderr names it"""

SEAT_HELP = "a name ({names}) or a parameter file"
DESCRIPTION = "Identification and validation of a passive seat suspension from its rig recordings."


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Each option's default after its help, unless the help says it in words (a default that is
    computed, or none: an off switch, an empty list); descriptions and epilogs as written."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        unset = action.default is None or action.default is False or action.default == [] \
            or action.default == argparse.SUPPRESS or action.default == ""
        if "default" in text or unset or not action.option_strings:
            return text
        return text + " (default: %(default)s)"


QUIET_HELP = "no progress on stderr (errors and failed checks still go there)"


class _Parser(argparse.ArgumentParser):
    """argparse's parser with its mistakes in one line (not the usage block first)."""

    def error(self, message: str):
        hint = " (recordings are described by `inspect` now)" if "invalid choice: 'check'" in message else ""
        self.exit(2, f"{self.prog}: error: {message}{hint}; see {self.prog} --help\n")


def _count(text: str) -> int:
    """A whole number >= 0 (a seed, a number of draws)."""
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be a whole number >= 0")
    return n


def _positive(text: str) -> float:
    """A finite number > 0 (a duration, a mass)."""
    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and x > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number > 0")
    return x


def _one_or_more(text: str) -> int:
    n = _count(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be a whole number >= 1")
    return n


def _quiet(default: object) -> argparse.ArgumentParser:
    """-q/--quiet, accepted before the command and after it."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-q", "--quiet", action="store_true", default=default, help=QUIET_HELP)
    return common


def _command(sub, name: str, summary: str, description: str | None = None) -> argparse.ArgumentParser:
    """A subcommand with the project's help conventions (its description wrapped to 78 columns)."""
    return sub.add_parser(name, help=summary, description=textwrap.fill(description or summary, 78), epilog=EXIT_STATUS,
                          formatter_class=_HelpFormatter, parents=[_quiet(argparse.SUPPRESS)])


def build_parser(prog: str = "python -m pipeline") -> argparse.ArgumentParser:
    from recordings.catalogue import KINDS

    names = ", ".join(seat.named_seats())
    seat_help = SEAT_HELP.format(names=names)
    parser = _Parser(prog=prog, description=DESCRIPTION,
                                     epilog=EXIT_STATUS, formatter_class=_HelpFormatter, parents=[_quiet(False)])
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    params = _command(sub, "params", "show or check seat parameter sets")
    psub = params.add_subparsers(dest="action", required=True, metavar="ACTION")
    show = _command(psub, "show", "print a parameter set as TOML (SI) with derived figures")
    show.add_argument("source", metavar="SEAT", help=seat_help)
    show.add_argument("--load", type=_positive, default=None, metavar="KG",
                      help="load mass for the derived figures [kg] (default: the set's own m)")
    show.set_defaults(func=_cmd_params_show)
    pcheck = _command(psub, "check", "check parameter files: every value present, in range, in its unit")
    pcheck.add_argument("files", nargs="+", metavar="FILE", help="parameter files (TOML)")
    pcheck.set_defaults(func=_cmd_params_check)
    units = _command(psub, "units", "list every parameter with its SI unit")
    units.set_defaults(func=_cmd_params_units)

    ins = _command(sub, "inspect", "describe recordings and list every problem found",
                   "Describe each recording (its test, seat, load, channels, the integrity checks that applied) "
                   "and list every problem found; exit 1 when a recording has one.")
    ins.add_argument("files", nargs="+", metavar="RECORDING", help="recordings (.mcap) to inspect")
    ins.add_argument("--campaign", metavar="FILE", help="campaign file whose own excitations the shaker runs may "
                     "name (default: ISO 7096's and the paper's only)")
    ins.add_argument("--salvage", type=Path, metavar="DIR",
                     help="read damaged recordings as far as they are whole, and write what is whole to DIR "
                     "(default: damaged recordings are reported, not read)")
    ins.set_defaults(func=_cmd_inspect)

    rec = _command(sub, "recordings", "record every test of the paper on the virtual rig")
    rec.add_argument("--out", type=Path, default=DEFAULT_RECORDINGS, metavar="DIR", help="folder to record into")
    rec.add_argument("--seed", type=_count, default=1, metavar="N", help="seed of the plant's noise and excitations")
    rec.add_argument("--truth", metavar="SEAT", help=f"the plant's (modified) seat: {seat_help} "
                     "(default: Appendix A's modified seat)")
    rec.add_argument("--ideal", action="store_true", help="no sensor effects, no shear inertia")
    for name in ("anti-alias", "offsets", "noise", "quantisation", "shear-inertia"):
        rec.add_argument(f"--no-{name}", action="store_true", help=f"switch the plant's {name} off")
    rec.add_argument("--extra-damping", type=float, default=None, metavar="N_S_PER_M",
                     help="a viscous force in the plant's pivots beside the damper [N s/m] (the second plant; "
                     "default: none)")
    rec.add_argument("--plant", choices=("default", "paper-like"), default="default",
                     help="the plant's unmodelled effects: the default (4 kg of shear inertia) or those whose "
                     "departure from the model is the paper's seat's (docs/paper.md section 6)")
    rec.add_argument("--shaker-seconds", type=_positive, default=None, metavar="SECONDS",
                     help="duration of each shaker run (default: the campaign's)")
    rec.add_argument("--campaign", metavar="FILE", help="campaign file: seats, loads, excitations and runs to "
                     "record (default: the paper's)")
    rec.add_argument("--overwrite", action="store_true",
                     help="replace the recordings of an earlier campaign in --out (else refused)")
    rec.set_defaults(func=_cmd_recordings)

    stg = _command(sub, "stages", "the identification stages in order: what each reads and determines")
    stg.set_defaults(func=_cmd_stages)

    ide = _command(sub, "identify", "identify the seat's parameters from its recordings")
    ide.add_argument("--recordings", metavar="DIR", help=f"folder of recordings (default {DEFAULT_RECORDINGS}, "
                     "made by the virtual rig when empty)")
    ide.add_argument("--out", type=Path, default=Path("out/identification"), metavar="DIR",
                     help="folder of the identified parameters, covariance, report and figures")
    ide.add_argument("--start", metavar="SEAT", help=f"where the stages start: {seat_help}; the starting values "
                     "and every value the recordings do not determine (default: Appendix A's modified seat)")
    ide.set_defaults(func=_cmd_identify)

    val = _command(sub, "validate", "shaker runs against the identified seat; Table 1 and the checks",
                   "Simulate every shaker run with the identified seat (refined first on the training split), "
                   "compare with the measurement, and write Table 1, the checks, the test sheet and the report; "
                   "exit 1 when a check fails.")
    val.add_argument("--recordings", metavar="DIR", help=f"folder of recordings (default {DEFAULT_RECORDINGS}, "
                     "made by the virtual rig when empty)")
    val.add_argument("--parameters", metavar="SEAT", help=f"the seat to validate: {seat_help} (default: "
                     "parameters.toml of the --identification folder, identified first when it is missing or "
                     "when the SHA-256 of a recording it was identified from no longer matches)")
    val.add_argument("--identification", type=Path, default=Path("out/identification"), metavar="DIR",
                     help="identification folder")
    val.add_argument("--out", type=Path, default=Path("out/validation"), metavar="DIR", help="validation folder")
    val.add_argument("--samples", type=_count, default=SAMPLES, metavar="N",
                     help="parameter draws for the uncertainty (0: none)")
    val.add_argument("--campaign", metavar="FILE", help="campaign file: the reference condition of Table 1, the "
                     "comparison of the loads check, the figures (default: the paper's, "
                     "recordings/data/campaign_paper.toml)")
    val.add_argument("--no-figures", action="store_true", help="write the tables, checks and report without figures")
    val.add_argument("--limits", metavar="FILE", help="the laboratory's acceptance limits for the test sheet: SEAT "
                     "per input class, the damping test's peak, the coherence below which transmissibility is "
                     "greyed (a TOML file, docs/validation.md; default: none set)")
    val.add_argument("--no-refine", action="store_true",
                     help="validate the component-identified set as it is (no refinement on the training split)")
    val.set_defaults(func=_cmd_validate)

    view = _command(sub, "view", "a campaign's recordings (and their simulation) in Rerun, opened in the viewer",
                    "Write the shaker and damping runs as shaker_<load>kg.rrd (one file per load) and the "
                    "characterisation runs as "
                    "characterisation.rrd (docs/rerun.md), and open them in the Rerun viewer when there is a display.")
    view.add_argument("files", nargs="*", metavar="RECORDING", help="recordings to view (default: the folder's)")
    view.add_argument("--recordings", metavar="DIR", help=f"folder of recordings (default {DEFAULT_RECORDINGS}, "
                      "made by the virtual rig when empty)")
    view.add_argument("--parameters", metavar="SEAT", help=f"the seat whose simulation is overlaid on the shaker "
                      f"runs: {seat_help} (default: {IDENTIFIED} when it exists, else no simulation)")
    view.add_argument("--out", type=Path, default=Path("out/rerun"), metavar="DIR", help="folder of the .rrd files")
    view.add_argument("--full-rate", action="append", default=[], metavar="RECORDING",
                      help="a shaker or damping recording to write also as a file of its own with the simulation "
                      "at full rate (runs/<recording>.rrd; the load's file holds it decimated; repeat)")
    view.add_argument("--no-open", action="store_true", help="write the files only")
    view.set_defaults(func=_cmd_view)

    pap = _command(sub, "paper", "the paper's own numbers from stated assumptions: sensitivity, reconstruction, "
                   "predictions (docs/paper.md; about 15 minutes)")
    pap.add_argument("--realisations", type=int, default=len(CURRENT.seeds), metavar="N",
                     help="input realisations averaged per figure")
    pap.add_argument("--duration", type=float, default=180.0, metavar="SECONDS", help="length of each simulated run")
    pap.add_argument("--no-optimum", action="store_true", help="leave out the optimisation on the reconstructed WNP")
    pap.add_argument("--serial", action="store_true", help="the optimisation's sweeps on one thread (default: every "
                     f"core, or the dask cluster at ${SCHEDULER_ENV} when set)")
    pap.add_argument("--out", type=Path, default=Path("out/paper"), metavar="DIR", help="folder of the study")
    pap.set_defaults(func=_cmd_paper)

    opt = _command(sub, "optimise", "multi-criteria optimisation of the modified seat (paper section 5)")
    opt.add_argument("--parameters", metavar="SEAT", default=None,
                     help=f"the modified seat to optimise: {seat_help} (default, said on stderr: the validated "
                     f"seat {VALIDATED} when it refines the current {IDENTIFIED}, else that identified seat, else "
                     "appendix-a, the paper's Appendix A)")
    opt.add_argument("--grid", type=int, default=20, metavar="N", help="values per decision variable (N³ designs)")
    opt.add_argument("--duration", type=float, default=120.0, metavar="SECONDS", help="length of WNP per design")
    opt.add_argument("--load", type=_positive, default=100.0, metavar="KG", help="load mass [kg]")
    opt.add_argument("--seed", type=_count, default=1, metavar="N", help="the WNP realisation")
    opt.add_argument("--exposure-hours", type=float, default=None, metavar="HOURS",
                     help="constrain A(8) to 1.15 m/s² for this many hours of exposure a day (default: no "
                     "exposure constraint)")
    travel = opt.add_mutually_exclusive_group()
    travel.add_argument("--travel-limit-mm", type=float, default=TRAVEL_LIMIT_MM, metavar="MM",
                        help="constrain the peak-to-peak travel (the paper's 'about 120 mm', section 5)")
    travel.add_argument("--no-travel-limit", action="store_true", help="no travel constraint")
    opt.add_argument("--wnp", choices=excitation.WNP_VARIANTS, default="paper-fit",
                     help="WNP's spectrum: the one reconstructed from the paper's Table 1 (docs/paper.md) or "
                     "flat acceleration calibrated to 71 mm")
    where = opt.add_mutually_exclusive_group()
    where.add_argument("--threads", type=_one_or_more, default=None, metavar="N",
                       help="threads of the batched kernel in this process (default: every core it may use)")
    where.add_argument("--serial", action="store_true", help="one thread in this process (--threads 1)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="sweep on this dask cluster, each worker running the batched kernel on its batch "
                       f"(default: ${SCHEDULER_ENV} when set, else this process)")
    where.add_argument("--workers", type=_one_or_more, default=None, metavar="N",
                       help="sweep on a dask LocalCluster of N single-threaded worker processes here (the "
                       "cluster path, tried on this machine)")
    opt.add_argument("--out", type=Path, default=Path("out/optimisation"), metavar="DIR", help="folder of the study")
    opt.add_argument("--no-figures", action="store_true", help="write the tables and report without figures")
    opt.set_defaults(func=_cmd_optimise)

    lab = _command(sub, "import", "import a laboratory's whole campaign of exports through its layout file")
    lab.add_argument("layout", metavar="LAYOUT", help="layout file (TOML; docs/recordings.md)")
    lab.add_argument("exports", metavar="DIR", help="folder of the lab's exports (.csv, .txt, .dat, .mat)")
    lab.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder of recordings to write")
    lab.add_argument("--overwrite", action="store_true", help="replace recordings of the same name (else refused)")
    lab.set_defaults(func=_cmd_import)

    imp = _command(sub, "import-csv", "import a rig's CSV export as a checked recording")
    imp.add_argument("file", metavar="CSV", help="the export: a delimited text file with a header row")
    imp.add_argument("--test", required=True, choices=tuple(KINDS), metavar="KIND",
                     help=f"test kind: {', '.join(KINDS)} (docs/recordings.md)")
    imp.add_argument("--column", action="append", default=[], metavar="SOURCE=CHANNEL[:UNIT]",
                     help="map a CSV column to a channel, e.g. 'Disp [mm]=z:mm' (repeat)")
    imp.add_argument("--time", default="t", metavar="COLUMN", help="name of the time column")
    imp.add_argument("--time-unit", default="s", choices=("s", "ms"), help="unit of the time column")
    imp.add_argument("--rate", type=float, default=None, metavar="HZ",
                     help="sample rate of a file without a time column (default: read the time column)")
    imp.add_argument("--invert", action="append", default=[], metavar="CHANNEL",
                     help="reverse a channel's polarity (repeat)")
    imp.add_argument("--change", action="append", default=[], metavar="CHANNEL",
                     help="a channel given as a change from ride height (placed at Appendix A's value there, "
                     "or at --origin; repeat)")
    imp.add_argument("--origin", action="append", default=[], metavar="CHANNEL=SI",
                     help="the SI value at which a --change channel reads zero")
    imp.add_argument("--scale", action="append", default=[], metavar="CHANNEL=FACTOR",
                     help="multiply a channel's reading (a calibration factor, before its unit)")
    imp.add_argument("--offset", action="append", default=[], metavar="CHANNEL=NUMBER",
                     help="add to a channel's scaled reading, in its column's unit")
    imp.add_argument("--delimiter", default=None, metavar="CHAR", help="field separator (default: sniffed)")
    imp.add_argument("--decimal", default=".", metavar="CHAR", help="decimal mark")
    imp.add_argument("--skip-rows", type=int, default=0, metavar="N", help="lines before the header row")
    imp.add_argument("--units-row", action="store_true", help="a row of units below the header")
    imp.add_argument("--tolerance", type=float, default=0.01, metavar="FRACTION",
                     help="allowed time-step jitter, relative to the step")
    imp.add_argument("--p0", type=float, default=1e5, metavar="PA", help="atmospheric pressure for gauge units [Pa]")
    imp.add_argument("--seat", default="unknown", metavar="NAME", help="the seat's name in the recording's metadata")
    imp.add_argument("--load", type=float, default=0.0, metavar="KG",
                     help="load mass [kg] (on the seat, unless --load-is moving)")
    imp.add_argument("--load-is", choices=("seat", "moving"), default="seat",
                     help="what --load is: the mass on the seat, or the rig's moving mass (load + m_s)")
    imp.add_argument("--run", type=int, default=1, metavar="K", help="the run's number within its condition")
    imp.add_argument("--excitation", default="", metavar="NAME",
                     help=f"a shaker run's excitation: {', '.join(excitation.CLASSES)}, or one of --campaign's "
                     "own (default: none, for a component test)")
    imp.add_argument("--campaign", metavar="FILE", help="campaign file whose own excitations --excitation may name "
                     "(default: ISO 7096's and the paper's only)")
    imp.add_argument("--notes", default="", metavar="TEXT", help="free text for the recording's metadata")
    imp.add_argument("--figure", action="append", default=[], metavar="KEY=NUMBER",
                     help="a protocol figure for the metadata, e.g. frequency_hz=1.67 (repeat)")
    imp.add_argument("--out", metavar="FILE", help="output .mcap (default: the CSV's name with .mcap)")
    imp.add_argument("--overwrite", action="store_true", help="replace an existing --out (else refused)")
    imp.set_defaults(func=_cmd_import_csv)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: ``seat-rig`` when installed, ``python -m pipeline`` from a checkout."""
    prog = "seat-rig" if Path(sys.argv[0]).name == "seat-rig" else "python -m pipeline"
    args = build_parser(prog).parse_args(argv)
    try:
        with nullcontext() if args.quiet else progress.reporting(args.command):
            return int(args.func(args))
    except (seat.ParameterError, seat.InputError, RecordingError, UnitError, OutputError, DaskMissing) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader stopped (`| head`): nothing lost, nothing to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # the machine's, not the code's: a full disk, a folder made read-only
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"error: {where}cannot be written or read ({exc.strerror or exc}); an earlier result is kept",
              file=sys.stderr)
        return 2
