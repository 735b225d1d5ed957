"""Progress on stderr (seat.progress): a bar on a terminal, plain lines in a log, nothing from a
library call the command line did not ask to report."""

from __future__ import annotations

import io
import re

import pytest

from seat.parallel import thread_map
from seat.progress import phase, reporting


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_log_gets_a_line_at_the_start_each_quarter_and_the_end():
    log = io.StringIO()
    with reporting("validate", log), phase("shaker runs", total=8) as step:
        squares = thread_map(step.counted(lambda x: x * x), range(8))
    assert squares == [x * x for x in range(8)]  # in order, every item counted once across the threads
    lines = log.getvalue().splitlines()
    assert lines[0] == "validate: shaker runs: 8 to do ..."
    assert [re.sub(r" \(.*", "", ln) for ln in lines[1:4]] == [f"validate: shaker runs: {k}/8" for k in (2, 4, 6)]
    assert re.fullmatch(r"validate: shaker runs: done \(8/8, \d+\.\d s\)", lines[4]) and len(lines) == 5
    assert step.done == 8 and step.seconds >= 0


def test_notes_replace_the_quarters_and_an_uncounted_step_gets_its_time():
    log = io.StringIO()
    with reporting("identify", log):
        with phase("stages", total=2) as step:
            step.advance(note="stage geometry: 0.1 s")
            step.advance(note="stage damper: 0.2 s")
        with phase("figures"):
            pass
    assert log.getvalue().splitlines()[:3] == ["identify: stages: 2 to do ...", "identify: stage geometry: 0.1 s",
                                               "identify: stage damper: 0.2 s"]
    assert re.search(r"^identify: figures: done \(\d+\.\d s\)$", log.getvalue(), re.M)


def test_a_failing_step_says_nothing_of_being_done():
    log = io.StringIO()
    with pytest.raises(ValueError), reporting("identify", log), phase("stages", total=3) as step:
        step.advance()
        raise ValueError("stage damper failed")
    assert "done" not in log.getvalue()


def test_silent_unless_a_command_reports(capsys):
    with phase("shaker runs", total=4) as step:
        thread_map(step.counted(abs), [-1, 2, -3, 4])
    assert capsys.readouterr() == ("", "") and step.done == 4


def test_a_terminal_gets_a_bar_and_the_notes_as_lines():
    tty = _Terminal()
    with reporting("identify", tty), phase("stages", total=2) as step:
        step.advance(note="stage geometry: 0.1 s")
        step.advance()
    text = tty.getvalue()
    assert "identify: stages" in text and "\r" in text  # tqdm redraws its bar in place
    assert "identify: stage geometry: 0.1 s\n" in text
    assert "2 to do ..." not in text  # the bar, not the log's lines


def test_a_short_step_has_only_its_start_and_end():
    log = io.StringIO()
    with reporting("view", log), phase("reading the recordings", total=1) as step:
        step.advance()
    lines = log.getvalue().splitlines()
    assert len(lines) == 2 and lines[0] == "view: reading the recordings: 1 to do ..." and "done (1/1" in lines[1]
