"""Progress of a long command on stderr: a bar on a terminal, plain lines in a log.

The command line turns it on for the command it runs (:func:`reporting`); a library call made
without it stays silent. Code that takes time marks its steps with :func:`phase`::

    with phase("shaker runs", total=len(paths)) as step:
        runs = thread_map(step.counted(compare), paths)
    seconds = step.seconds

On a terminal a step with a ``total`` is a tqdm bar; in a log (stderr not a terminal) it is a line
when it starts, one at each quarter it crosses (a step of four items or fewer: none), and one when
it ends, with its time. An uncounted step is a line when it starts and one when it ends, anywhere.
Every line starts with the command's name, so a log of several commands reads apart.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import TextIO, TypeVar

T = TypeVar("T")
R = TypeVar("R")

QUARTERS = (0.25, 0.5, 0.75)  # the fractions of a step's total at which a log gets a line


class _Reporter:
    def __init__(self, command: str, stream: TextIO, bar: bool) -> None:
        self.command, self.stream, self.bar = command, stream, bar

    def line(self, text: str) -> None:
        if self.bar:
            from tqdm import tqdm

            tqdm.write(f"{self.command}: {text}", file=self.stream)
        else:
            print(f"{self.command}: {text}", file=self.stream, flush=True)


_CURRENT: ContextVar[_Reporter | None] = ContextVar("seat_progress", default=None)


@contextmanager
def reporting(command: str, stream: TextIO | None = None, bar: bool | None = None) -> Iterator[None]:
    """Report the steps of ``command`` on ``stream`` (default stderr): bars when ``bar`` (default:
    when the stream is a terminal), plain lines otherwise."""
    stream = stream or sys.stderr
    token = _CURRENT.set(_Reporter(command, stream, stream.isatty() if bar is None else bar))
    try:
        yield
    finally:
        _CURRENT.reset(token)


class Step:
    """One step of a command: its count of items done (thread-safe) and, when it ends, its seconds."""

    def __init__(self, name: str, total: int | None, reporter: _Reporter | None) -> None:
        self.name, self.total, self.done, self.seconds = name, total, 0, 0.0
        self._reporter, self._lock, self._t0 = reporter, threading.Lock(), time.perf_counter()
        self._bar, self._quarter = None, 0
        if reporter is None:
            return
        if reporter.bar and total:
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=f"{reporter.command}: {name}", file=reporter.stream, leave=False)
        else:  # on a terminal too: an uncounted step says what runs until it ends
            reporter.line(f"{name}" + (f": {total} to do" if total else "") + " ...")

    def advance(self, n: int = 1, note: str | None = None) -> None:
        """``n`` more items done; ``note``, when given, printed as a line of its own (in a log, in
        place of the quarter's line)."""
        with self._lock:
            self.done += n
            if self._reporter is None:
                return
            if note:
                self._reporter.line(note)
            if self._bar is not None:
                self._bar.update(n)
            elif self.total and self.total >= len(QUARTERS) + 1 and not self._reporter.bar and not note:
                crossed = self._quarter  # a note is the step's line; a short step has only its end
                while crossed < len(QUARTERS) and self.done >= QUARTERS[crossed] * self.total:
                    crossed += 1
                if crossed > self._quarter and self.done < self.total:
                    self._quarter = crossed
                    self._reporter.line(f"{self.name}: {self.done}/{self.total} "
                                        f"({time.perf_counter() - self._t0:.1f} s)")

    def counted(self, fn: Callable[[T], R]) -> Callable[[T], R]:
        """``fn`` that advances this step by one each time it returns (for :func:`thread_map`)."""
        def one(x: T) -> R:
            out = fn(x)
            self.advance()
            return out
        return one

    def _end(self, finished: bool) -> None:
        self.seconds = time.perf_counter() - self._t0
        if self._bar is not None:
            self._bar.close()
        if self._reporter is not None and finished:
            count = f"{self.done}/{self.total}, " if self.total else ""
            self._reporter.line(f"{self.name}: done ({count}{self.seconds:.1f} s)")


@contextmanager
def phase(name: str, total: int | None = None) -> Iterator[Step]:
    """A step named ``name`` of ``total`` items (None: not counted), reported if a command reports."""
    step = Step(name, total, _CURRENT.get())
    try:
        yield step
    except BaseException:
        step._end(finished=False)  # the error says what went wrong; no "done" line before it
        raise
    step._end(finished=True)
