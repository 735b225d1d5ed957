"""The registered identification stages, in the order they run.

Adding a stage is one new module that defines a :class:`~identification.stage.Stage` and one
:func:`register` call (here, for the project's own stages). Registration checks the declaration
against the catalogue and the parameter set, so a stage cannot read a channel its test kind does
not carry, or claim a parameter another stage determines.
"""

from __future__ import annotations

from identification import air_spring, buffers, damper, friction, geometry, throttle
from identification.stage import Stage
from recordings import catalogue
from seat.parameters import NUMERIC

STAGES: list[Stage] = []


def check(stage: Stage, before: list[Stage]) -> None:
    """Refuse a declaration that does not fit the catalogue, the parameters or the stages before it."""
    names = [s.name for s in before]
    if stage.name in names:
        raise ValueError(f"stage {stage.name}: registered twice")
    for kind, channels in (*stage.reads.items(), *stage.optional.items()):
        if kind not in catalogue.KINDS:
            raise ValueError(f"stage {stage.name}: reads unknown test kind {kind!r}")
        # a stage may count only on a kind's required channels (a recording need not carry the optional)
        extra = set(channels) - set(catalogue.KINDS[kind].required)
        if extra:
            raise ValueError(f"stage {stage.name}: a {kind} test need not carry channel {sorted(extra)[0]!r}")
    taken = {name: s.name for s in before for name in s.determines}
    for name in stage.determines:
        if name not in NUMERIC:
            raise ValueError(f"stage {stage.name}: {name!r} is not a parameter of the seat")
        if name in taken:
            raise ValueError(f"stage {stage.name}: {name} is determined by stage {taken[name]} already")
    missing = set(stage.after) - set(names)
    if missing:
        raise ValueError(f"stage {stage.name}: needs stage {sorted(missing)[0]} before it")


def register(stage: Stage, stages: list[Stage] | None = None) -> Stage:
    """Append ``stage`` to ``stages`` (default: the pipeline's, :data:`STAGES`), checked; returns it."""
    stages = STAGES if stages is None else stages
    check(stage, stages)
    stages.append(stage)
    return stage


def determined(stages: list[Stage] | None = None) -> tuple[str, ...]:
    """Every parameter the stages (default: the registered ones) determine, in stage order."""
    return tuple(name for s in (STAGES if stages is None else stages) for name in s.determines)


def informative(stages: list[Stage] | None = None) -> dict[str, str]:
    """Stage name -> the goodness entry of its informative window (stages that declare one)."""
    return {s.name: s.informative for s in (STAGES if stages is None else stages) if s.informative}


for _stage in (geometry.STAGE, air_spring.STAGE, damper.STAGE, friction.STAGE, buffers.STAGE, throttle.STAGE):
    register(_stage)
