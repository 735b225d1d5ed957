"""``python -m pipeline``: what a user runs, and how it fails."""

from __future__ import annotations

import subprocess
from pathlib import Path

from tests.conftest import run_pipeline

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return run_pipeline(*args)


def test_params_show_named_seat_with_derived_figures():
    res = run("params", "show", "conventional")
    assert res.returncode == 0, res.stderr
    assert "A_ef = 0.007164" in res.stdout
    assert "natural frequency 1.299 Hz" in res.stdout  # √(k/M)/2π with k from eqs. 3-5, adiabatic
    assert "friction saturation 53.75 N" in res.stdout


def test_params_show_output_is_a_loadable_file(tmp_path):
    res = run("params", "show", "modified")
    path = tmp_path / "mod.toml"
    path.write_text(res.stdout, encoding="utf-8")
    assert run("params", "check", str(path)).returncode == 0


def test_bad_file_is_one_line_and_exit_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[seat]\nbase = "modified"\nbouc_wen = "paper"\n[parameters]\nbeta = -3000\n', encoding="utf-8")
    res = run("params", "check", str(path))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and "parameter beta" in lines[0]
    assert "Traceback" not in res.stderr


def test_missing_file_is_one_line():
    res = run("params", "show", "no/such/file.toml")
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1
