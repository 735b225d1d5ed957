"""One frame for the whole campaign: a test recorded or imported in another frame than the buffer
tests' is refused, naming it and by how much (its own file, so that it runs beside test_frames.py)."""

from __future__ import annotations

import pytest

import recordings
from identification.common import IdentificationError
from pipeline.identify import identify
from recordings.virtual_rig import RigConfig, Truth, record_runs
from tests.test_identification import moved_truth


def test_a_test_in_another_frame_is_refused_naming_it(tmp_path):
    """The geometry test left in another frame (its z 12 mm off, as a change from ride height
    placed at the default origin while the buffer tests are absolute): identify refuses, naming
    the geometry recording and the offset, where it used to move h0 silently."""
    base = record_runs(tmp_path / "rec", Truth.from_modified(moved_truth()), RigConfig.noise_only(seed=3))
    folder = tmp_path / "mixed"
    folder.mkdir()
    for path in sorted(base.glob("*.mcap")):
        rec = recordings.read(path)
        data = rec.data.copy()
        if rec.meta.test_kind == "geometry":
            data["z"] = data["z"] + 0.012
        data.attrs["units"] = rec.units
        recordings.write(folder / path.name, rec.meta, data)
    with pytest.raises(IdentificationError, match=r"stage frames: geometry\.mcap: its z centres \+1[12]\.\d mm from "
                                                  r"the ride height the buffer tests put at"):
        identify(folder, tmp_path / "out", figures=False)
    assert not (tmp_path / "out" / "parameters.toml").exists()
