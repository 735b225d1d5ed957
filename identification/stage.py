"""What an identification stage is: the one protocol every stage follows.

A stage declares its name, the test kinds and channels it reads (required and optional), the
parameters it determines, the goodness-of-fit entry of its informative window, and its
``identify(recordings, prior) -> StageResult``. The stage order, the not-identified list, the
report's sections, the coverage bands' keys and the test seats' truth factors all derive from
the registered stages (:mod:`identification.stages`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

import recordings
import seat
from identification.common import RecordingSet, StageResult
from recordings import catalogue


@dataclass(frozen=True)
class Prior:
    """What a stage starts from: the parameter set gathered so far (earlier stages' values in
    it), and the earlier stages' results by name (e.g. bootstrap replicates to carry over)."""

    parameters: seat.SeatParameters
    results: Mapping[str, StageResult] = field(default_factory=dict)

    def placed(self, rec: recordings.Recording, channel: str) -> np.ndarray:
        """``channel`` of ``rec`` in SI; a channel the recording gives as a change from ride height
        is moved by the origin correction an earlier stage found for it (StageResult.origins)."""
        x = rec.data[channel].to_numpy()
        if not catalogue.is_change(rec.meta.extra, channel):
            return x
        return x + sum(r.origins.get(channel, 0.0) for r in self.results.values())


@dataclass(frozen=True)
class Stage:
    """One identification stage."""

    name: str
    paper: str  # the equations and section it identifies
    reads: Mapping[str, tuple[str, ...]]  # test kind -> channels it needs
    determines: tuple[str, ...]  # parameters of SeatParameters it identifies
    identify: Callable[[RecordingSet, Prior], StageResult]
    informative: str | None = None  # goodness key of the window where its recordings are informative
    optional: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # kind -> channels used if present
    after: tuple[str, ...] = ()  # stages whose values it needs
