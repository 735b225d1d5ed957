"""The installable tool: a wheel built from the checkout installs a ``seat-rig`` command that works
outside the checkout, with the seat data files as package data.

The wheel goes into a fresh virtual environment with ``--no-deps``; the locked dependencies reach it
through a ``.pth`` line to this checkout's .venv (which holds them, and not the project), so the
test costs seconds, not a 40 s install. Expected values come from pyproject.toml and
seat/data/appendix_a.toml, read here, not from the command's own code.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _declared_version() -> str:
    """The version pyproject.toml's dynamic metadata reads (``pipeline.__version__``), from the text."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    attr = project["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    module, name = attr.rsplit(".", 1)
    source = (ROOT / Path(*module.split(".")) / "__init__.py").read_text(encoding="utf-8")
    return re.search(rf'^{name}\s*=\s*"([^"]+)"', source, re.M).group(1)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """Built from a copy of the sources: setuptools writes build/ and *.egg-info beside what it builds."""
    source = tmp_path_factory.mktemp("source") / "seat-rig"
    top = {"data", "out", "build", "dist"}  # the checkout's own outputs (seat/data is package data)

    def ignore(folder: str, names: list[str]) -> set[str]:
        return {n for n in names if n.startswith(".") or n == "__pycache__" or n.endswith(".egg-info")
                or (Path(folder) == ROOT and n in top)}

    shutil.copytree(ROOT, source, ignore=ignore)
    out = tmp_path_factory.mktemp("dist")
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--disable-pip-version-check",
                          "-w", str(out), str(source)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    (path,) = out.glob("seat_rig-*.whl")
    return path


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory) -> Path:
    """A fresh venv holding the wheel; returns its bin folder."""
    venv = tmp_path_factory.mktemp("venv") / "env"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    purelib = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                             capture_output=True, text=True, check=True).stdout.strip()
    Path(purelib, "locked_dependencies.pth").write_text(sysconfig.get_path("purelib") + "\n", encoding="utf-8")
    res = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet", "--no-deps",
                          "--disable-pip-version-check", str(wheel)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    return venv / "bin"


def _run(bin_dir: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["NUMBA_CACHE_DIR"] = str(cwd / "numba-cache")
    return subprocess.run([str(bin_dir / "seat-rig"), *args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=300)


def test_wheel_carries_the_packages_and_their_data(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for data in ("seat/data/appendix_a.toml", "seat/data/seats.toml", "recordings/data/campaign_paper.toml"):
        assert data in names
    assert any(n.startswith("pipeline/templates/") and n.endswith(".j2") for n in names)
    assert not any(n.startswith(("tests/", "bench/", "tools/")) for n in names)
    entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    assert "seat-rig = pipeline.cli:main" in zipfile.ZipFile(wheel).read(entry_points).decode()


def test_seat_rig_version_outside_the_checkout(installed, tmp_path):
    res = _run(installed, tmp_path, "--version")
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == f"seat-rig {_declared_version()}"


def test_seat_rig_params_show_outside_the_checkout(installed, tmp_path):
    res = _run(installed, tmp_path, "params", "show", "conventional")
    assert res.returncode == 0, res.stderr
    shown = tomllib.loads(res.stdout)
    printed = tomllib.loads((ROOT / "seat/data/appendix_a.toml").read_text(encoding="utf-8"))["parameters"]
    assert shown["seat"]["name"] == "conventional" and shown["seat"]["reservoir"] is False
    for name in ("A_ef", "d1", "d2", "d3", "k_ff", "k_d3", "d_u"):  # SI in both files
        assert shown["parameters"][name] == pytest.approx(printed[name]["value"], rel=1e-12), name
    # and the installed package, not the checkout, answered
    where = subprocess.run([str(installed / "python"), "-c", "import seat; print(seat.__file__)"], cwd=tmp_path,
                           capture_output=True, text=True, check=True).stdout
    assert str(ROOT) not in where and "site-packages" in where
