"""One frame for the whole campaign: a test recorded or imported in another frame than the buffer
tests' (its z) or than the geometry test's (the air spring's height) is refused, naming it and by
how much (its own file, so that it runs beside test_frames.py)."""

from __future__ import annotations

import pytest

import recordings
from identification import frames
from identification.common import IdentificationError, RecordingSet, StageResult
from pipeline.identify import identify
from recordings.virtual_rig import RigConfig, Truth, record_runs
from tests.test_identification import moved_truth


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    return record_runs(tmp_path_factory.mktemp("rec"), Truth.from_modified(moved_truth()), RigConfig.noise_only(seed=3))


def _moved(base, folder, kind: str, channel: str, by: float):
    """The campaign with test ``kind``'s ``channel`` moved by ``by`` [m], as another frame would."""
    folder.mkdir()
    for path in sorted(base.glob("*.mcap")):
        rec = recordings.read(path)
        data = rec.data.copy()
        if rec.meta.test_kind == kind:
            data[channel] = data[channel] + by
        data.attrs["units"] = rec.units
        recordings.write(folder / path.name, rec.meta, data)
    return folder


def test_a_test_in_another_frame_is_refused_naming_it(campaign, tmp_path):
    """The geometry test left in another frame (its z 12 mm off, as a change from ride height
    placed at the default origin while the buffer tests are absolute): identify refuses, naming
    the geometry recording and the offset, where it used to move h0 silently."""
    folder = _moved(campaign, tmp_path / "mixed", "geometry", "z", 0.012)
    with pytest.raises(IdentificationError, match=r"stage frames: geometry\.mcap: its z centres \+1[12]\.\d mm from "
                                                  r"the ride height the buffer tests put at"):
        identify(folder, tmp_path / "out", figures=False)
    assert not (tmp_path / "out" / "parameters.toml").exists()


def test_an_air_spring_measured_from_another_base_is_refused(campaign, tmp_path):
    """The air spring tested alone with its height read from another base (8 mm lower, against the
    positioning's 5 mm): the frame check refuses,
    naming the air-spring recording and its offset from the geometry's line (eq. 5) at ride
    height; the same campaign as recorded passes. (The check as identify runs it is the test above.)"""
    truth = moved_truth()
    geometry = StageResult("geometry", {"delta_as": truth.delta_as, "h0": truth.h0}, {}, "", {}, [])
    frames.check(RecordingSet(campaign), truth, [geometry])
    folder = _moved(campaign, tmp_path / "mixed", "air_spring", "h_as", -0.008)
    with pytest.raises(IdentificationError, match=r"stage frames: air_spring\.mcap: its h_as centres -8\.\d mm from "
                                                  r"the air-spring height the geometry test gives at ride height"):
        frames.check(RecordingSet(folder), truth, [geometry])
