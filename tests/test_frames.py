"""No result depends on the arbitrary origin of the displacement channels (issue 12, item 4), nor
on where the fits start (item 6).

A laboratory that gives z as a change from ride height, or from its transducer's own zero, places
the whole campaign's z by an offset nobody knows. Shifting every z of a campaign by s must move
the buffers' contact points d_d and d_u by exactly s and h0 (the air spring's height at z = 0)
by -s/δ_as, and leave every other parameter within 0.1 % (the limit is the issue's).

Started from Appendix A with every determined parameter moved by -30 % and by +30 % (the issue's
figure), each stage must land where it lands from Appendix A: within a hundredth of the value's
standard error, so that where a fit starts is nothing against what the data leave uncertain.
"""

from __future__ import annotations

import pytest

import recordings
import seat
from identification import stages
from pipeline.identify import identify
from recordings.virtual_rig import RigConfig, Truth, record_runs
from tests.test_identification import moved_truth

SHIFT = 0.005  # m
EXACT = 1e-7  # m: "exactly", far below a displacement transducer's 0.05 mm noise
OTHERS = 1e-3  # relative: the 0.1 %
START_MOVE = 0.30  # the issue's: Appendix A moved by ±30 %
SAME = 0.01  # of a standard error: "the same result"


def _shifted(src, dst, shift: float):
    dst.mkdir()
    for path in sorted(src.glob("*.mcap")):
        rec = recordings.read(path)
        data = rec.data.copy()
        if "z" in data:
            data["z"] = data["z"] + shift
        data.attrs["units"] = rec.units
        recordings.write(dst / path.name, rec.meta, data)
    return dst


@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    root = tmp_path_factory.mktemp("frames")
    # a seat the project did not tune to (every identified value moved, so its ride height is not
    # Appendix A's mid-travel), with the sensors' noise
    base = record_runs(root / "rec", Truth.from_modified(moved_truth()), RigConfig.noise_only(seed=2))
    out = {}
    for shift in (0.0, SHIFT, -SHIFT):
        folder = base if shift == 0.0 else _shifted(base, root / f"rec{shift:+.3f}", shift)
        out[shift] = identify(folder, root / f"out{shift:+.3f}", figures=False)[:2]
    a = seat.modified()
    for move in (-START_MOVE, START_MOVE):
        start = a.replace(**{k: getattr(a, k) * (1 + move) for k in stages.determined()}, name=f"A {move:+.0%}")
        out[f"start {move:+.0%}"] = identify(base, root / f"start{move:+.2f}", base=start, figures=False)[:2]
    return out


@pytest.mark.parametrize("shift", [SHIFT, -SHIFT])
def test_shifting_every_z_moves_only_the_contact_points_and_h0(identified, shift):
    p, q = identified[0.0][0], identified[shift][0]
    assert q.d_d - p.d_d == pytest.approx(shift, abs=EXACT)
    assert q.d_u - p.d_u == pytest.approx(shift, abs=EXACT)
    assert q.h0 - p.h0 == pytest.approx(-shift / p.delta_as, abs=EXACT)
    for name in stages.determined():
        if name not in ("d_d", "d_u", "h0"):
            assert getattr(q, name) == pytest.approx(getattr(p, name), rel=OTHERS), name


@pytest.mark.parametrize("move", [-START_MOVE, START_MOVE])
def test_every_stage_lands_where_it_does_from_appendix_a(identified, move):
    (_, results), q = identified[0.0], identified[f"start {move:+.0%}"][0]
    for r in results:
        for name, value in r.values.items():
            assert abs(getattr(q, name) - value) <= SAME * r.stderr[name], (name, getattr(q, name), value)

