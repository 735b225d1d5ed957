"""A validation as its :class:`~pipeline.summary.Summary`: what ``summary.json`` and the HTML
report hold (:mod:`pipeline.report`)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np

import recordings
from pipeline import summary as S
from pipeline.provenance import Provenance
from pipeline.rounding import with_stderr
from pipeline.validation_figures import RESONANCE_HZ, figures
from seat.parameters import NUMERIC, SOURCES, UNITS
from seat.units import display
from validation import paper_checks
from validation.metrics import coherent_peak, pooled

STATUSES = ("pass", "FAIL", "gap", "n/a", "report")


def check_status(c) -> str:
    """A check's status word (:attr:`validation.checks.Check.status`)."""
    return c.status


def _or_none(x: float) -> float | None:
    return float(x) if x is not None and np.isfinite(x) else None


def parameters(v, parameters_file: Path) -> list[S.Parameter]:
    """Every numeric parameter of the validated set: its standard error and source from the
    parameter file's [identified] and [not_identified] tables, the refinement's where it moved one."""
    table = tomllib.loads(parameters_file.read_text(encoding="utf-8"))
    identified, assumed = table.get("identified", {}), table.get("not_identified", {})
    r = v.refinement
    out = []
    for n in NUMERIC:
        value = float(getattr(v.parameters, n))
        if r is not None and n in r.chosen:
            stderr, source = float(r.stderr[n]), "refinement (shaker runs' training split)"
        elif isinstance(identified.get(n), dict):
            stderr, source = float(identified[n]["stderr"]), f"stage {identified[n].get('stage', '?')}"
        else:
            stderr = None
            source = str(assumed[n].get("source", "")) if isinstance(assumed.get(n), dict) else SOURCES[n]
        shown, unit = display(value, UNITS[n])
        shown_se = None if stderr is None else display(stderr, UNITS[n])[0]
        text, text_se = with_stderr(shown, shown_se)
        out.append(S.Parameter(n, value, UNITS[n], stderr, text, text_se, unit, source))
    return out


def _limit_status(value: float, limit: float | None) -> str:
    return "n/a" if limit is None else ("pass" if value <= limit else "FAIL")


def conditions(v) -> list[S.Condition]:
    training = {Path(p).name for p in v.training}
    errors = {(e.seat, e.load, e.excitation): e for e in v.errors}
    classes = v.campaign.input_classes
    out = []
    for c in v.conditions:
        runs = [S.Run(r.path.name, r.meta.run, r.path.name not in training, r.measured.a_w_platform,
                      r.measured.a_w_seat, r.measured.seat, r.simulated.seat, r.measured.travel * 1e3,
                      r.simulated.travel * 1e3) for r in c.runs]
        peak = coherent_peak(pooled([r.measured.transmissibility for r in c.runs]), RESONANCE_HZ,
                             v.limits.coherence_min)
        e = errors.get((c.seat, c.load, c.excitation))
        seat_meas = c.mean("seat", "measured")
        limit = v.limits.seat_limit(c.excitation)
        cls = classes.get(c.excitation)
        out.append(S.Condition(
            c.seat, c.load, c.excitation, list(cls.band) if cls else None, runs, seat_meas.mean, seat_meas.spread,
            c.mean("seat", "simulated").mean, c.mean("travel", "measured").mean * 1e3,
            c.mean("travel", "simulated").mean * 1e3, c.mean("a_w_platform", "measured").mean,
            c.mean("a_w_seat", "measured").mean, c.mean("vdv_seat", "measured").mean,
            peak[0] if peak else None, peak[1] if peak else None, limit, _limit_status(seat_meas.mean, limit),
            _or_none(e.seat_error) if e else None, _or_none(e.travel_error) if e else None,
            _or_none(e.worst_ha) if e else None))
    return out


def damping(v) -> list[S.Damping]:
    limit = v.limits.damping_peak
    return [S.Damping(r.path.name, r.seat, r.load, r.f_measured, r.H_measured, r.f_simulated, r.H_simulated,
                      limit, _limit_status(r.H_measured, limit)) for r in v.resonances]


def checks(v) -> list[S.Check]:
    return [S.Check(c.name, check_status(c), c.detail + (f"; gap: {c.gap}" if c.status == "gap" else ""),
                    c.limit or None, c.source or None) for c in v.checks]


def _attachment(rec, *names: str) -> str:
    for n in names:
        if n in rec.attachments:
            return rec.attachments[n].decode("utf-8", errors="replace").strip()
    return f"not stated in the recording ({' or '.join(names)} absent)"


def test_sheet(v) -> S.TestSheet:
    first = v.runs[0]
    rec = recordings.read(first.path)
    dates = sorted({r.meta.extra.get("date", "") for r in v.runs} - {""})
    recorded = (f"{dates[0]} to {dates[-1]}" if len(dates) > 1 else dates[0]) if dates else \
        "not stated in the recordings (no date in their metadata)"
    per = [len(c.runs) for c in v.conditions]
    return S.TestSheet(sorted({c.seat for c in v.conditions}), sorted({c.load for c in v.conditions}),
                       list(dict.fromkeys(c.excitation for c in v.conditions)), min(per), first.meta.sample_rate,
                       len(first.t) / first.meta.sample_rate, recorded, _attachment(rec, "rig.toml", "import.txt"),
                       _attachment(rec, "calibration.toml", "import.txt"), v.limits.path or None,
                       v.limits.source or None, v.limits.coherence_min)


def summarise(v, parameters_file: Path, provenance: Provenance, verdict: str) -> S.Summary:
    """The :class:`~pipeline.summary.Summary` of the validation ``v`` of ``parameters_file``;
    ``verdict``: the report's verdict paragraph (plain text)."""
    checks_ = checks(v)
    counts = {s: sum(c.status == s for c in checks_) for s in STATUSES}
    table1 = [{k: (None if val == "" else val) for k, val in row.items()} for row in v.table]
    figs = [S.Figure(f"figures/{name}", caption) for name, caption, _ in
            figures(v.campaign, v.conditions, v.limits.coherence_min)]
    ref = v.campaign.reference
    return S.Summary(S.SCHEMA, v.campaign.name, f"{ref.seat} seat, {ref.load:g} kg", v.model, verdict, provenance,
                     test_sheet(v), parameters(v, parameters_file), conditions(v), table1, damping(v), checks_, figs,
                     counts, paper=reproduction(v))


def reproduction(v) -> S.Reproduction | None:
    """The paper's Table 1 from stated assumptions, when the validation made it."""
    r = v.reproduction
    if r is None:
        return None
    by_name = {c.name.split(" (")[0].removeprefix("Table 1 reproduced "): c for c in v.checks
               if c.name.startswith("Table 1 reproduced ")}
    rows = [S.Reproduced(k, paper_checks.PAPER[k], r.reconstructed[k].mean, paper_checks.limit_of(k),
                         by_name[k].status, by_name[k].gap if by_name[k].status == "gap" else None, r.current[k].mean)
            for k in paper_checks.FIGURES]
    return S.Reproduction([S.Assumed(*a) for a in paper_checks.assumptions()], rows, len(paper_checks.CURRENT.seeds),
                          paper_checks.CURRENT.duration)
