"""The virtual rig: sensor chain, plant, determinism, and the recordings it writes."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import recordings
import seat
from recordings import catalogue, sensors
from recordings.check import problems
from recordings.manifest import MANIFEST
from recordings.virtual_rig import RigConfig, Truth, plan, record, record_all
from tests.conftest import run_pipeline

ROOT = Path(__file__).resolve().parents[1]
TRUTH = Truth.from_modified(seat.modified())
SMALL = RigConfig(shaker_duration=85.0, runs_per_condition=1, loads=(100.0,), excitations=("EM3",))


def test_sensor_chain_figures():
    rng = np.random.default_rng(0)
    plant_rate, fs = 4000.0, 1000.0
    t = np.arange(0, 20.0, 1 / plant_rate)
    zero = {"a_seat": np.zeros_like(t), "F": np.zeros_like(t), "p_as": np.full_like(t, 5e5)}
    noisy = sensors.measure(zero, plant_rate, fs, sensors.SensorEffects(), rng)
    assert np.std(noisy["a_seat"]) == pytest.approx(0.01, rel=0.05)  # 0.01 m/s² r.m.s.
    assert abs(np.mean(noisy["a_seat"])) <= 0.03 + 1e-3  # offset within ±0.03 m/s²
    assert np.std(noisy["F"]) == pytest.approx(1.0, rel=0.05)  # 1 N
    assert np.std(noisy["p_as"]) == pytest.approx(500.0, rel=0.05)  # 500 Pa
    # 16 bits over 0-12 bar: every sample is a whole number of steps of 18.3 Pa
    steps = (noisy["p_as"] - 0.0) / (1.2e6 / 2**16)
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)


def test_anti_alias_filter_removes_what_would_fold():
    plant_rate, fs = 4000.0, 1000.0
    t = np.arange(0, 5.0, 1 / plant_rate)
    effects = sensors.SensorEffects(offsets=False, noise=False, quantisation=False)
    # a 4th-order Butterworth low-pass at 0.4 fs = 400 Hz, realised at the plant rate by the
    # bilinear transform: |H| = 1/√(1 + (tan(π f/4000)/tan(π 400/4000))⁸). 900 Hz, which would
    # fold to 100 Hz, comes through at 0.021 (-34 dB) instead of 1
    for f in (5.0, 300.0, 900.0):
        out = sensors.measure({"a_seat": np.sin(2 * np.pi * f * t)}, plant_rate, fs, effects,
                              np.random.default_rng(0))["a_seat"][1000:]
        amplitude = np.sqrt(2) * np.std(out)
        warped = np.tan(np.pi * f / plant_rate) / np.tan(np.pi * 400.0 / plant_rate)
        assert amplitude == pytest.approx(1 / np.sqrt(1 + warped**8), rel=0.02), f


def test_ideal_rig_records_the_model_exactly():
    """Effects off: the shaker recording is the model's own output, sampled (identification's premise)."""
    config = RigConfig.ideal(shaker_duration=85.0, runs_per_condition=1, loads=(100.0,), excitations=("EM3",))
    run = next(r for r in plan(config) if r.kind == "shaker" and r.seat == "modified")
    meta, data = record(run, TRUTH, config)
    rate = run.fs * config.oversample
    rng = np.random.default_rng([config.seed, __import__("zlib").crc32(run.name.encode())])
    from recordings.excitation import synthesise

    acc = synthesise("EM3", 85.0, rate, int(rng.integers(2**31)))
    model = seat.simulate(seat.modified(), acc, rate, 100.0)
    np.testing.assert_array_equal(data["z"].to_numpy(), model["z"].to_numpy()[::4])
    np.testing.assert_array_equal(data["a_seat"].to_numpy(), model["x_ddot"].to_numpy()[::4])
    assert meta.sample_rate == 1000.0 and meta.excitation == "EM3"


def test_shear_inertia_is_in_the_plant():
    config = replace(SMALL, sensors=RigConfig.ideal().sensors)
    run = next(r for r in plan(config) if r.kind == "shaker")
    with_inertia = record(run, TRUTH, config)[1]
    without = record(run, TRUTH, replace(config, shear_inertia=0.0))[1]
    gap = np.max(np.abs(with_inertia["z"] - without["z"]))
    assert 1e-4 < gap < 0.02  # it matters, by less than the stroke


def test_every_kind_is_played_and_recorded_with_its_channels():
    kinds = {r.kind for r in plan(SMALL)}
    assert kinds == set(catalogue.KINDS)
    for run in plan(SMALL):
        if run.kind == "shaker" and run.seat == "modified":
            continue
        meta, data = record(run, TRUTH, SMALL)
        assert catalogue.channel_problems(meta.test_kind, data.attrs["units"]) == [], run.name
        assert np.all(np.isfinite(data.to_numpy())), run.name


def test_protocol_figures_reach_the_plant():
    runs = {r.name: r for r in plan(SMALL)}
    buffers = record(runs["buffers_80mm"], TRUTH, RigConfig.ideal())[1]
    assert buffers["z"].max() == pytest.approx(0.134 + 0.080, abs=2e-4)  # ±80 mm about ride height
    assert buffers["z"].min() == pytest.approx(0.134 - 0.080, abs=2e-4)
    deep = record(runs["buffers_deep"], TRUTH, RigConfig.ideal())[1]
    p = TRUTH.conventional
    F_b = seat.forces.buffer_force(deep["z"].to_numpy(), p.k_d1, p.k_d3, p.k_u1, p.k_u3, p.d_d, p.d_u)
    assert F_b.max() == pytest.approx(2000.0, rel=0.02) and F_b.min() == pytest.approx(-2000.0, rel=0.02)
    throttle = record(runs["throttle"], TRUTH, RigConfig.ideal())[1]
    assert throttle["p_as"].iloc[0] == 8e5
    rise = np.diff(throttle["p_add"].to_numpy()) * 10.0  # Pa/s at 10 Hz
    assert np.median(rise[rise > 0]) == pytest.approx(0.48e5 / 60, rel=1e-6)  # 0.48 bar/min
    damper = record(runs["damper_25mm"], TRUTH, RigConfig.ideal())[1]
    assert damper["s_d"].max() == pytest.approx(0.025, rel=1e-3)


def test_same_seed_same_recordings_other_seed_other_noise():
    run = next(r for r in plan(SMALL) if r.kind == "friction")
    a = record(run, TRUTH, SMALL)[1]
    assert a.equals(record(run, TRUTH, SMALL)[1])
    assert not a.equals(record(run, TRUTH, replace(SMALL, seed=2))[1])


def test_record_all_writes_a_checked_set_and_keeps_it(tmp_path):
    out = tmp_path / "rec"
    written = list(record_all(out, TRUTH, SMALL))
    assert len(written) == len(plan(SMALL))
    for _run, path in written:
        rec = recordings.read(path)  # strict: every required channel with its unit
        assert rec.attachments["truth.toml"].decode().startswith("[seat]")
        assert problems(rec) == [], path.name
    manifest = json.loads((out / MANIFEST).read_text())
    assert set(manifest["sha256"]) == {p.name for _, p in written}
    assert list(record_all(out, TRUTH, SMALL)) == []  # up to date: nothing rewritten
    with pytest.raises(recordings.RecordingError, match="another configuration"):
        list(record_all(out, TRUTH, replace(SMALL, seed=5)))


def test_make_recordings_cli_refuses_a_foreign_folder(tmp_path):
    (tmp_path / "lab_run.mcap").write_bytes(b"x")
    res = run_pipeline("recordings", "--out", tmp_path)
    assert res.returncode == 2 and "holds recordings already" in res.stderr
    assert (tmp_path / "lab_run.mcap").read_bytes() == b"x"


def test_cli_switches_each_effect_off(tmp_path):
    res = run_pipeline("recordings", "--shaker-seconds", "5", "--no-noise", "--no-shear-inertia", "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    rig = recordings.read(tmp_path / "geometry.mcap").attachments["rig.toml"].decode()
    assert "noise = false" in rig and "offsets = true" in rig and "shear_inertia_kg = 0.0" in rig
