"""Write requirements.lock, requirements-dask.lock and requirements-dev.lock from pyproject.toml.

``make lock`` (``python3 tools/lock.py``): in one fresh virtual environment, install the runtime
dependencies of pyproject.toml's ranges, then its ``dask`` extra, then its ``dev`` extra, freezing
after each; each lock holds what its step added, pinned exactly, with the sha256 of each
distribution pip downloads for this machine (``make`` installs them with ``--require-hashes``).
Run it after changing a range, and commit the three files with the change.
"""

from __future__ import annotations

import hashlib
import re
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LOCKS = {  # file: (the step's requirements, its header)
    "requirements.lock": ("runtime", "The exact versions `make` installs for every target (pip --require-hashes): the\n"
                                     "# runtime dependencies of pyproject.toml's ranges. The dask and dev extras have\n"
                                     "# their own locks. Regenerate all three with `make lock` (tools/lock.py)."),
    "requirements-dask.lock": ("dask", "The dask extra on top of requirements.lock: make optimise, paper, bench and\n"
                                       "# test install it."),
    "requirements-dev.lock": ("dev", "The dev extra (pytest, xdist, ruff) on top of requirements.lock: make test\n"
                                     "# and lint install it."),
}


def _key(name: str) -> str:
    """A distribution's name as pip compares them (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def _run(*cmd: str | Path) -> str:
    return subprocess.run([str(c) for c in cmd], check=True, capture_output=True, text=True).stdout


def _freeze(python: Path) -> dict[str, str]:
    lines = _run(python, "-m", "pip", "freeze", "--exclude-editable").split()
    return dict(line.split("==", 1) for line in lines if "==" in line)


def main() -> int:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    steps = {"runtime": project["dependencies"], **project["optional-dependencies"]}
    with tempfile.TemporaryDirectory() as tmp:
        venv = Path(tmp) / "venv"
        _run(sys.executable, "-m", "venv", venv)
        python = venv / "bin" / "python"
        before: dict[str, str] = _freeze(python)
        added: dict[str, dict[str, str]] = {}
        for step in ("runtime", "dask", "dev"):
            _run(python, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", *steps[step])
            now = _freeze(python)
            added[step] = {n: v for n, v in now.items() if n not in before}
            before = now
        wheels = Path(tmp) / "wheels"
        pins = [f"{n}=={v}" for step in added.values() for n, v in step.items()]
        _run(python, "-m", "pip", "download", "--quiet", "--no-deps", "-d", wheels, *pins)
        files: dict[str, list[Path]] = {}
        for f in sorted(wheels.iterdir()):
            files.setdefault(_key(re.split(r"-\d", f.name, maxsplit=1)[0]), []).append(f)
        for lock, (step, header) in LOCKS.items():
            out = [f"# {header}"]
            for name, version in sorted(added[step].items(), key=lambda nv: _key(nv[0])):
                hashes = " ".join(f"--hash=sha256:{hashlib.sha256(f.read_bytes()).hexdigest()}"
                                  for f in files[_key(name)])
                out.append(f"{name}=={version} \\\n    {hashes}")
            (ROOT / lock).write_text("\n".join(out) + "\n", encoding="utf-8")
            print(f"{lock}: {len(added[step])} distributions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
