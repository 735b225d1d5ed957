"""``make identify``: the registered identification stages in order, and what they write.

The stages, their order, what each reads and determines are those registered in
:mod:`identification.stages` (each takes what the earlier ones identified); ``python -m pipeline
stages`` lists them.

Output folder (default ``out/identification``): ``parameters.toml`` (a parameter file the other
stages accept: every value in SI, each identified value with its standard error and stage, each
other value with its source, and provenance), ``covariance.csv`` (the values'
covariance, block-diagonal by stage), ``report.md`` and one figure per stage. The folder
is written under a temporary name and renamed when every stage has succeeded; an earlier result
is kept as ``<out>.previous``. A stage whose test kind the folder lacks does not run; its
parameters are listed as not determined, with where their values come from. A stage that fails
stops the run with one line naming it; the folder then holds ``failed.txt`` with that line and a
partial ``report.md`` (the stages that ran and their figures), but no parameter file (the earlier
result moved to ``<out>.previous``), so nothing in it looks like a complete identification.
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np

import seat
from identification import frames
from identification import stages as registry
from identification.common import SYSTEMATIC_RATIO, IdentificationError, RecordingSet, StageResult, Timer, covariance
from identification.stage import Prior, Stage
from pipeline import provenance
from pipeline.plotting import draw_forked, plt, save
from pipeline.rounding import md_cell, md_table, with_stderr
from recordings import catalogue
from recordings.folders import FAILED, NEEDS, claimed, keep_previous, staged
from seat.parameters import NUMERIC, SOURCES, UNITS, SeatParameters, bouc_wen_comment, toml_string
from seat.progress import Step, phase
from seat.units import display


def not_identified(stages: list[Stage]) -> dict[str, str]:
    """Every parameter no stage determines, with where its value comes from."""
    determined = set(registry.determined(stages))
    return {name: SOURCES[name] for name in NUMERIC if name not in determined}


def run_stages(recs: RecordingSet, base: SeatParameters, stages: list[Stage] | None = None
               ) -> tuple[SeatParameters, list[StageResult]]:
    """Run ``stages`` (default: the registered ones) in order; the prior gathers what each identifies."""
    results: list[StageResult] = []
    done: dict[str, StageResult] = {}
    stages = registry.STAGES if stages is None else stages
    readers = {}
    for stage in stages:
        readers |= {kind: readers.get(kind, stage.name) for kind in (*stage.reads, *stage.optional)}
    with phase("reading the recordings"):
        recs.check_all(readers)  # every recording a stage reads, before any fit
    with phase("stages", total=len(stages)) as step:
        prior = _each_stage(recs, base, stages, step, results, done)
    if not any(r.values for r in results):
        raise IdentificationError("recordings", f"no characterisation recording in {recs.folder} that a stage can "
                                  f"use (test kinds: {', '.join(catalogue.kinds_for(catalogue.CHARACTERISATION))}); "
                                  "nothing to identify")
    if any({"d_d", "d_u"} <= set(r.values) for r in results):  # one frame for the campaign (identification.frames)
        try:
            frames.check(recs, prior, results)
        except IdentificationError as exc:
            exc.completed = list(results)
            raise
    return prior.replace(name="identified"), results


def _each_stage(recs: RecordingSet, base: SeatParameters, stages: list[Stage], step: Step,
                results: list[StageResult], done: dict[str, StageResult]) -> SeatParameters:
    """Each stage in order on the set so far (appended to ``results`` and ``done``); the set after them."""
    prior = base
    for stage in stages:
        used_before = len(recs.used)
        missing = [kind for kind in stage.reads if not recs.has(kind)]
        with Timer() as timer:
            if missing:  # a test the campaign lacks disables only the parameters that need it
                why = (f"no {missing[0]} recording in {recs.folder}: the stage did not run; the value is the "
                       f"starting set's ({base.name})")
                result = StageResult(stage.name, {}, {}, "", {}, [],
                                     not_determined={n: (None, why) for n in stage.determines})
            else:
                try:
                    result = stage.identify(recs, Prior(prior, dict(done)))
                except IdentificationError as exc:
                    exc.completed = list(results)  # the stages that ran, for the partial report
                    raise
        if result.stage != stage.name or set(result.values) | set(result.not_determined) != set(stage.determines):
            raise RuntimeError(f"stage {stage.name} returned {sorted(result.values)} as stage {result.stage!r}; "
                               f"it declares {list(stage.determines)}")
        result.seconds = timer.seconds
        result.inputs = recs.used[used_before:]
        try:
            assumed = {n: v for n, (v, _) in result.not_determined.items() if v is not None}
            prior = prior.replace(**result.values, **assumed)
        except seat.ParameterError as exc:
            raise IdentificationError(result.stage, f"identified an unphysical set ({exc})") from None
        results.append(result)
        done[result.stage] = result
        step.advance(note=f"stage {stage.name}: {result.seconds:.1f} s"
                     + (f" ({', '.join(result.values)})" if result.values else " (did not run)"))
    return prior


def characterisation_files(recs: RecordingSet) -> list[str]:
    """The names of the folder's recordings of characterisation kinds (what identification may read)."""
    kinds = catalogue.kinds_for(catalogue.CHARACTERISATION)
    return sorted(path.name for path, meta in recs.meta.items() if meta.test_kind in kinds)


def parameters_toml(p: SeatParameters, results: list[StageResult], stages: list[Stage] | None = None,
                    characterisation: list[str] | None = None, start: str | None = None) -> str:
    """The identified parameter file (read back by ``seat.load``); ``start`` names the starting set
    when it is not Appendix A's."""
    units = {f.name: f.metadata["unit"] for f in fields(SeatParameters)}
    stage_of = {name: r for r in results for name in r.values}
    lines = ["# Identified by `make identify` (pipeline/identify.py); SI units throughout.",
             "[seat]", f"name = {toml_string(p.name)}", f"reservoir = {'true' if p.reservoir else 'false'}",
             'bouc_wen = "paper"  # the labels of beta and gamma (see [parameters])', "", "[parameters]"]
    for n in NUMERIC:
        if n == "beta":
            lines += bouc_wen_comment()
        lines.append(f"{n} = {getattr(p, n)!r}  # [{units[n]}]")
    lines += ["", "[identified]  # value, standard error (1 sigma), stage"]
    for name, r in stage_of.items():
        lines.append(f"{name} = {{ value = {r.values[name]!r}, stderr = {r.stderr[name]!r}, "
                     f"stage = {toml_string(r.stage)} }}")
    lines += ["", "[not_identified]  # value and where it comes from"]
    sources = not_identified(registry.STAGES if stages is None else stages)
    appendix_a = seat.modified()
    if start is not None:  # a value the starting set changed comes from it, not from Appendix A
        sources |= {n: f"the starting set ({start})" for n in sources
                    if getattr(p, n) != getattr(appendix_a, n)}
    sources |= {n: f"not determined by stage {r.stage}: {why}"
                for r in results for n, (_, why) in r.not_determined.items()}
    for name in NUMERIC:
        if name not in stage_of:
            lines.append(f'{name} = {{ value = {getattr(p, name)!r}, source = {toml_string(sources[name])} }}')
    if any(r.residuals for r in results):
        lines += ["", f"[residuals]  # each fit's residual on its informative windows [SI] against the channel's own "
                      f"noise; systematic above {SYSTEMATIC_RATIO:g} times it"]
        for r in results:
            if r.residuals:
                lines.append(f"{r.stage} = [" + ", ".join(
                    f"{{ window = {toml_string(x.window)}, channel = {toml_string(x.channel)}, rms = {x.rms!r}, "
                    f"noise = {x.noise!r}, lag1 = {x.lag1!r}, systematic = {'true' if x.systematic else 'false'} }}"
                    for x in r.residuals) + "]")
    made = provenance.collect(sorted({path for r in results for path in r.inputs}))
    lines += ["", "[provenance]", f"package = {toml_string(made.package)}",
              f"commit = {toml_string(made.commit or '')}  # the checkout's; empty outside git",
              f"date = {toml_string(made.date)}", f"command = {toml_string(made.command)}", "inputs = ["]
    for i in made.inputs:
        lines.append(f"  {{ file = {toml_string(Path(i.file).name)}, sha256 = {toml_string(i.sha256)} }},")
    lines += ["]", "stage_seconds = { " + ", ".join(f"{r.stage} = {r.seconds:.3f}" for r in results) + " }"]
    if characterisation is not None:  # every characterisation recording the folder held, read or not
        lines.append("characterisation = [" + ", ".join(toml_string(n) for n in characterisation) + "]")
    return "\n".join(lines) + "\n"


def covariance_csv(results: list[StageResult]) -> str:
    """The identified values' covariance [SI units squared] as CSV, block-diagonal by stage
    (stages are fitted one after another and their cross-covariances are not estimated)."""
    blocks = [covariance(r) for r in results]
    names = [n for b in blocks for n in b[0]]
    full = np.zeros((len(names), len(names)))
    k = 0
    for block_names, block in blocks:
        m = len(block_names)
        full[k:k + m, k:k + m] = block
        k += m
    rows = ["name," + ",".join(names)]
    rows += [f"{n}," + ",".join(repr(float(v)) for v in row) for n, row in zip(names, full, strict=True)]
    return "\n".join(rows) + "\n"


def uncertainty_method(r: StageResult) -> str:
    """Where a stage's ± comes from: its bootstrap where it has one, else the fit's covariance."""
    return ("a parametric bootstrap (bias-corrected values, widened standard errors)" if r.samples
            else "the least-squares fit's covariance")


def report_md(p: SeatParameters, results: list[StageResult], recordings_dir: Path) -> str:
    """The human-readable report: per stage its values (in display units, rounded to their standard
    error, with the SI value beside), fit quality, notes and lmfit's own report."""
    total = sum(r.seconds for r in results)
    out = ["# Identification report", "",
           f"Recordings: `{recordings_dir}`. Stages in order, {total:.1f} s in all. ± is one standard error: "
           "from the least-squares fit's covariance, or for a stage with a parametric bootstrap (friction, "
           "buffers) from the bootstrap, each stage says which. Values are rounded to two significant digits of "
           "their standard error; the SI column gives them whole (as parameters.toml does).", ""]
    for r in results:
        out += [f"## {r.stage} ({r.seconds:.2f} s)", ""]
        for name, (value, why) in r.not_determined.items():
            shown = getattr(p, name) if value is None else value
            out.append(f"- **{name} not determined** ({shown:.6g}): {md_cell(why)}")
        if r.not_determined:
            out.append("")
        if not r.values:
            continue
        rows = []
        for name, value in r.values.items():
            err = r.stderr[name]
            shown, unit = display(value, UNITS[name])
            text, text_se = with_stderr(shown, display(err, UNITS[name])[0])
            rows.append([name, text, text_se or "–", unit, f"{err / abs(value):.1e}" if value else "–",
                         f"{value:.6g} ± {err:.3g} {UNITS[name]}"])
        out += [f"± from {uncertainty_method(r)}.", "",
                *md_table(["parameter", "value", "± (1σ)", "unit", "relative", "SI"], rows)]
        out += ["", "Goodness of fit (NRMSE, relative to the measured range): "
                + ", ".join(f"{k} {v:.4f}" for k, v in r.goodness.items()) + ".", ""]
        for x in r.residuals:
            flag = "**Systematic residual**: the model misses what the recording shows here; " if x.systematic else ""
            out.append(f"- {flag}{x.line(r.stage, catalogue.CHANNELS[x.channel].unit)}")
        if r.residuals:
            out.append("")
        out += [f"- {note}" for note in r.notes]
        if r.notes:
            out.append("")
        dump = ("lmfit's report of the least-squares fit itself: its values and ± are the fit's, before the "
                "bootstrap's bias correction and widened errors, so they differ from the table above"
                if r.samples else "lmfit's report of the fit")
        out += [f"Inputs: {', '.join(path.name for path in r.inputs)}.", "",
                f"![{r.stage}: measured against model, residual beneath](figures/{r.stage}.png)", "",
                f"{dump}:", "", "```", r.report.strip(), "```", ""]
    return "\n".join(out)


def _figures(results: list[StageResult], folder: Path) -> None:
    """Each stage's fit (measured against model, the residual beneath) as PNG and SVG."""
    folder.mkdir(parents=True, exist_ok=True)

    def draw(r: StageResult) -> None:
        fig = plt().figure(figsize=(13, 6), layout="constrained")
        r.plot(fig)
        fig.suptitle(f"{r.stage}: measured against model, residual (measured − model) beneath")
        save(fig, folder / f"{r.stage}.png")

    draw_forked([lambda r=r: draw(r) for r in results if r.plot is not None])


def _record_failure(exc: IdentificationError, recordings_dir: Path, out: Path, base: SeatParameters | None,
                    figures: bool) -> None:
    """``out`` as a failed run leaves it: ``failed.txt`` with the one line, and a partial report
    of the stages that ran (an earlier complete result moved to ``.previous``, never lost)."""
    keep_previous(out)
    out.mkdir(parents=True)
    (out / FAILED).write_text(f"{exc}\n", encoding="utf-8")
    completed = getattr(exc, "completed", [])
    if completed:  # a partial report: the stages that ran, their figures, and the failure
        text = report_md(base or seat.modified(), completed, recordings_dir).replace(
            "# Identification report", "# Identification report (partial: a stage failed)", 1)
        (out / "report.md").write_text(text + f"\n## Failed\n\n{exc}\n\nNo parameter set was written.\n",
                                       encoding="utf-8")
        if figures:
            _figures(completed, out / "figures")


def identify(recordings_dir: Path | str, out_dir: Path | str, base: SeatParameters | None = None,
             figures: bool = True, stages: list[Stage] | None = None) -> tuple[SeatParameters, list[StageResult], Path]:
    """Run ``stages`` (default: every registered stage) on ``recordings_dir`` and write ``out_dir``;
    returns the set, the stages' results, the folder."""
    recordings_dir, out = Path(recordings_dir), Path(out_dir)
    with claimed(out, NEEDS["identification"]):
        try:
            recs = RecordingSet(recordings_dir)
            p, results = run_stages(recs, base or seat.modified(), stages)
        except IdentificationError as exc:
            _record_failure(exc, recordings_dir, out, base, figures)
            raise
        with staged(out) as tmp:
            (tmp / "parameters.toml").write_text(
                parameters_toml(p, results, stages, characterisation_files(recs), None if base is None else base.name),
                encoding="utf-8")
            (tmp / "covariance.csv").write_text(covariance_csv(results), encoding="utf-8")
            (tmp / "report.md").write_text(report_md(p, results, recordings_dir), encoding="utf-8")
            if figures:
                with phase("figures"):
                    _figures(results, tmp / "figures")
            seat.load(tmp / "parameters.toml")  # what we wrote reads back as a valid parameter set
    return p, results, out
