"""The command line follows argparse's conventions: every option explained, its default shown,
a metavar that says what goes there, choices where the values are a closed set, plain text (no
reST) and the exit statuses in the help."""

from __future__ import annotations

import argparse
import re

import pytest

from pipeline.cli import build_parser
from recordings.catalogue import KINDS
from tests.conftest import run_pipeline


def _parsers(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()):
    """Every (sub)parser with its command path."""
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                yield from _parsers(child, (*path, name))


PARSERS = list(_parsers(build_parser()))
OPTIONS = [(" ".join(path) or "top", a) for path, p in PARSERS for a in p._actions
           if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))]


def test_there_are_commands_to_check():
    commands = {" ".join(path) for path, _ in PARSERS}
    assert {"validate", "identify", "inspect", "params check", "import-csv", "optimise"} <= commands
    assert "check" not in commands  # `inspect` describes recordings; `params check` checks parameter files


@pytest.mark.parametrize(("command", "action"), OPTIONS, ids=lambda x: x if isinstance(x, str) else x.dest)
def test_every_argument_has_help_and_a_metavar(command, action):
    assert action.help and action.help.strip(), f"{command} {action.dest}: no help"
    takes_value = action.nargs != 0 and not isinstance(action, argparse._VersionAction)
    if takes_value and action.option_strings and action.choices is None:
        # a word in capitals that says what goes there, not the option's own name
        assert action.metavar and action.metavar != action.dest.upper(), f"{command} {action.option_strings[0]}"


@pytest.mark.parametrize(("path", "parser"), PARSERS, ids=lambda x: " ".join(x) or "top" if isinstance(x, tuple)
                         else "")
def test_help_shows_defaults_plain_text_and_exit_statuses(path, parser):
    text = parser.format_help()
    for marker in ("``", ":class:", ":func:", ":meth:", "::"):
        assert marker not in text, f"{' '.join(path)}: reST {marker!r} in its help"
    assert re.search(r"^  0 .*\n  1 .*check failed.*\n  2 .*mistake", text, re.M), "exit statuses"
    for action in parser._actions:
        unset = action.default is None or action.default is False or action.default in ([], "", argparse.SUPPRESS)
        shown = action.option_strings and not unset  # 0 is a default to show (0 == False: compared by identity)
        if shown:
            options = text[text.index("\noptions:"):]
            entry = re.search(rf"^  {re.escape(action.option_strings[-1])}\b.*?(?=^  \S|^\S|\Z)", options, re.M | re.S)
            assert entry and "default" in entry.group(), f"{' '.join(path)} {action.option_strings[-1]}: no default"


def test_closed_sets_are_choices():
    imp = dict(PARSERS)[("import-csv",)]
    by_option = {a.option_strings[0]: a for a in imp._actions if a.option_strings}
    assert set(by_option["--test"].choices) == set(KINDS)
    assert set(by_option["--time-unit"].choices) == {"s", "ms"}


def test_a_bad_choice_is_exit_2_naming_the_option(tmp_path):
    csv = tmp_path / "run.csv"
    csv.write_text("t,z\n0,1\n", encoding="utf-8")
    res = run_pipeline("import-csv", csv, "--test", "shakers")
    assert res.returncode == 2 and "--test" in res.stderr and "invalid choice" in res.stderr


def test_an_unknown_excitation_is_one_line_and_exit_2(tmp_path):
    csv = tmp_path / "run.csv"
    csv.write_text("t,z\n0,1\n0.001,1\n", encoding="utf-8")
    res = run_pipeline("import-csv", csv, "--test", "shaker", "--excitation", "EM11", "--column", "z=z:mm")
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1 and "--excitation EM11" in lines[0] and "EM6" in lines[0]
    assert not (tmp_path / "run.mcap").exists()


def test_version_and_the_validation_staleness_rule_in_help(monkeypatch):
    res = run_pipeline("--version")
    assert res.returncode == 0 and re.fullmatch(r"python -m pipeline \d+\.\d+\.\d+\n", res.stdout)
    monkeypatch.setenv("COLUMNS", "1000")  # no line breaks inside words
    text = dict(PARSERS)[("validate",)].format_help()
    assert "SHA-256" in text and not re.search(r"\bolder\b", text)  # _stale compares the recordings' SHA-256, not dates


def test_a_named_seat_is_validated_from_a_file_of_its_values(tmp_path):
    """``validate --parameters modified``: the name is written out as a parameter file, which the
    validation reads (and its provenance hashes) like any other."""
    import seat
    from pipeline.cli import _parameter_file

    path = _parameter_file("modified", tmp_path / "validation")
    assert path == tmp_path / "seats" / "modified.toml"
    assert seat.load(path) == seat.named("modified")
    with pytest.raises(seat.ParameterError, match="no_such_seat"):
        _parameter_file("no_such_seat", tmp_path / "validation")


@pytest.mark.parametrize(("args", "named"), [
    (("recordings", "--seed", "-1"), "--seed"), (("recordings", "--shaker-seconds", "nan"), "--shaker-seconds"),
    (("recordings", "--shaker-seconds", "inf"), "--shaker-seconds"), (("params", "show", "modified", "--load", "0"),
                                                                      "--load"),
    (("optimise", "--seed", "-1"), "--seed"), (("optimise", "--workers", "0"), "--workers"),
    (("import-csv", "x.csv", "--test", "bogus"), "--test")])
def test_an_options_mistake_is_one_line_before_anything_runs(args, named):
    res = run_pipeline(*args)
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and named in res.stderr, res.stderr
    assert res.stdout == "" and "Traceback" not in res.stderr


def test_a_scheduler_that_cannot_be_reached_is_one_line_and_writes_nothing(tmp_path, monkeypatch):
    # a malformed address, in the environment (the command) or given (the option's own message)
    from pipeline.cli import _cluster
    from seat import ParameterError

    out = tmp_path / "opt"
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "bad")
    res = run_pipeline("optimise", "--parameters", "appendix-a", "--out", str(out))
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert "$DASK_SCHEDULER_ADDRESS=bad: no dask scheduler reached" in res.stderr and not out.exists()
    with pytest.raises(ParameterError, match=r"^--scheduler nonsense: no dask scheduler reached"):
        _cluster("nonsense")


def test_the_old_command_name_points_to_the_new():
    res = run_pipeline("check", "x.mcap")
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "`inspect`" in res.stderr


def test_a_default_of_zero_is_shown(monkeypatch):
    monkeypatch.setenv("COLUMNS", "1000")
    text = dict(PARSERS)[("import-csv",)].format_help()
    assert re.search(r"--skip-rows N +lines before the header row \(default: 0\)", text)


def test_a_seat_name_mistake_is_found_before_the_virtual_rig_records(tmp_path):
    """In a folder without recordings, identify and validate would have the virtual rig record
    first (16 s, 100 MB): a wrong --start or --parameters is said before that."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])}
    for args in (("identify", "--start", "nosuchseat"), ("validate", "--parameters", "nosuchseat"),
                 ("view", "--parameters", "nosuchseat")):
        res = subprocess.run([sys.executable, "-m", "pipeline", "--quiet", *args], cwd=tmp_path, env=env,
                             capture_output=True, text=True, timeout=120)
        assert res.returncode == 2 and res.stderr.count("\n") == 1 and "nosuchseat" in res.stderr, res.stderr
        assert not (tmp_path / "data").exists(), args
