"""Rerun files of `make view`, read back with Rerun's own reader and checked against the recording."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import rerun as rr

import recordings
import seat
from pipeline.rerun_log import write_rrd
from recordings.virtual_rig import RigConfig, Truth, plan, record
from tests.conftest import run_pipeline
from validation.shaker import seat_for, simulation

ROOT = Path(__file__).resolve().parents[1]


def read_rrd(path: Path) -> dict[str, list]:
    """entity path -> its chunks (Rerun's reader)."""
    out: dict[str, list] = {}
    for chunk in rr.chunk.RrdReader(path).store().stream():
        out.setdefault(str(chunk.entity_path), []).append(chunk)
    return out


def scalars(chunks: list) -> tuple[np.ndarray, np.ndarray]:
    """(time [s], values (n, k)) of an entity's temporal scalar chunks."""
    t, v = [], []
    for c in chunks:
        if c.is_static:
            continue
        b = c.to_record_batch()
        t.append(b.column("time").cast("int64").to_numpy() / 1e9)
        v.append(np.array(b.column("Scalars:scalars").to_pylist(), dtype=float))
    order = np.argsort(np.concatenate(t), kind="stable")
    return np.concatenate(t)[order], np.concatenate(v)[order]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    root = tmp_path_factory.mktemp("view")
    config = replace(RigConfig(seed=3), shaker_duration=30.0)
    truth = Truth.from_modified(seat.modified())
    runs = {r.name: r for r in plan(config)}
    out = {}
    for name in ("shaker_modified_100kg_EM3_run1", "friction_1Hz"):
        meta, data = record(runs[name], truth, config)
        path = recordings.write(root / f"{name}.mcap", meta, data)
        out[name] = (path, write_rrd(path, root / "rrd" / f"{name}.rrd", seat.modified()))
    return out


def test_shaker_run_holds_every_channel_and_its_simulation(made):
    mcap, rrd = made["shaker_modified_100kg_EM3_run1"]
    rec = recordings.read(mcap)
    entities = read_rrd(rrd)
    for c in rec.data.columns:
        t, v = scalars(entities[f"/recording/{c}"])
        assert v.shape == (len(rec.data), 1)
        np.testing.assert_array_equal(v[:, 0], rec.data[c].to_numpy())
        np.testing.assert_allclose(t, rec.data.index.to_numpy(), atol=1e-9)
    sim = simulation(seat_for(seat.modified(), rec.meta), rec.data["a_platform"].to_numpy(),
                     rec.meta.sample_rate, rec.meta.load_mass)
    _, z = scalars(entities["/simulation/z"])
    np.testing.assert_allclose(z[:, 0], sim["z"].to_numpy(), rtol=0, atol=1e-12)
    _, forces = scalars(entities["/simulation/forces"])
    assert forces.shape == (len(rec.data), 4)
    np.testing.assert_allclose(forces[:, 2], sim["F_ff"].to_numpy(), atol=1e-9)  # F_as, F_d, F_ff, F_b
    _, limits = scalars(entities["/derived/limits"])
    np.testing.assert_allclose(limits[0], [seat.modified().d_d, seat.modified().d_u])
    assert "/simulation/mdot" in entities  # the modified seat has its reservoir
    assert {"/spectra/psd/measured", "/spectra/transmissibility/simulated", "/info"} <= set(entities)


def test_units_are_in_the_series_names(made):
    _, rrd = made["shaker_modified_100kg_EM3_run1"]
    names = [c.to_record_batch().column("SeriesLines:names").to_pylist()[0]
             for c in read_rrd(rrd)["/recording/a_seat"] if c.is_static]
    assert names == [["a_seat measured [m/s^2]"]]


def test_characterisation_run_has_its_force_displacement_loop_and_a_blueprint(made):
    mcap, rrd = made["friction_1Hz"]
    entities = read_rrd(rrd)
    assert "/derived/loop" in entities and "/derived/deflection" in entities
    _, F = scalars(entities["/recording/F"])
    np.testing.assert_array_equal(F[:, 0], recordings.read(mcap).data["F"].to_numpy())
    assert rr.chunk.RrdReader(rrd).blueprints(), "no blueprint stored"


def test_rerun_verifies_the_files(made):
    rerun = Path(sys.executable).parent / "rerun"
    done = subprocess.run([str(rerun), "rrd", "verify", *(str(r) for _, r in made.values())],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_cli_without_display_writes_and_prints_the_command(made, tmp_path):
    mcap, _ = made["friction_1Hz"]
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    done = run_pipeline("view", mcap, "--out", tmp_path / "rr", "--parameters", tmp_path / "none.toml", env=env)
    assert done.returncode == 0, done.stderr
    assert "open them with:" in done.stdout and (tmp_path / "rr" / "friction_1Hz.rrd").exists()
    assert "without their simulation" in done.stderr
    missing = run_pipeline("view", tmp_path / "nope.mcap", env=env)
    assert missing.returncode == 2 and missing.stderr.count("\n") == 1 and "nope.mcap" in missing.stderr
