"""One frame for the whole campaign: the tests the rig positions about ride height must sit where
the buffers' contact points put it, and the air spring tested alone where the geometry's line puts
it at that ride height.

The buffers stage finds the stops d_d and d_u in the frame of its own recordings' z; the seat is
levelled to mid-travel, (d_d + d_u)/2 (eq. 2's ride height, DESIGN note 6). The geometry test
(a triangle over the free travel) and the friction runs (±2 mm) are moved by the rig's actuator
about that ride height, so the median of their z must lie there too. The air spring alone is
reciprocated about its own ride-height position, which the geometry's line (eq. 5's height,
z/δ_as + h0) puts at (d_d + d_u)/(2 δ_as) + h0. A test that sits further off was recorded or
imported in another frame (a change from ride height placed at another origin, a height above a
stop read as absolute, an air-spring height from another base), and every parameter identified
from it would be placed wrongly without a sign in its fit. Refused, naming the test and the offset.
"""

from __future__ import annotations

import numpy as np

import seat
from identification.common import IdentificationError, RecordingSet, StageResult
from identification.stage import Prior

STAGE = "frames"
# how far a test positioned at ride height may sit from the buffers' mid-travel [m]: the levelling
# a lab's height adjustment gives (a choice written before any result; the friction runs' ±2 mm and
# the geometry's ±60 mm are both set about that point)
RIDE_HEIGHT_TOLERANCE = 0.005
POSITIONED = ("geometry", "friction")  # test kinds the actuator moves about ride height (their z)
AIR_SPRING_POSITIONED = ("air_spring",)  # the air spring alone, moved about its ride-height height (h_as)
# the air spring alone sits on a fixture of its own, positioned in its own height as the seat is
# levelled in z: the same tolerance, in h_as (not carried through δ_as, which would ask 1.7 mm of
# a fixture no seat's height adjustment sets)


def check(recs: RecordingSet, p: seat.SeatParameters, results: list[StageResult]) -> None:
    """Refuse the first test of :data:`POSITIONED` whose median z lies more than
    RIDE_HEIGHT_TOLERANCE from the buffers' mid-travel (d_d + d_u)/2 [m] of ``p``, and the first
    of :data:`AIR_SPRING_POSITIONED` whose median h_as lies more than that tolerance (in its own
    height) from the geometry's height there, ride height/δ_as + h0 (eq. 5), when the
    campaign's geometry test gave that line (an assumed line is no test's frame). A channel given
    as a change from ride height is placed as the stages placed it (``results``' origins)."""
    prior = Prior(p, {r.stage: r for r in results})
    geometry_line = any({"h0", "delta_as"} <= set(r.values) for r in results)
    ride = p.ride_height
    h_ride = ride / p.delta_as + p.h0
    # the z first: a geometry test in another frame moves h0, and the air spring's check with it
    for path, meta in recs.meta.items():
        if meta.test_kind in POSITIONED:
            offset = _centre(recs, prior, path, "z") - ride
            if abs(offset) > RIDE_HEIGHT_TOLERANCE:
                raise IdentificationError(STAGE, f"{path.name}: its z centres {offset * 1e3:+.1f} mm from the ride "
                                          f"height the buffer tests put at {ride * 1e3:.1f} mm (mid-way between the "
                                          f"stops {p.d_d * 1e3:.1f} and {p.d_u * 1e3:.1f} mm; tolerance ±"
                                          f"{RIDE_HEIGHT_TOLERANCE * 1e3:g} mm): is its z in the same frame "
                                          "(absolute, change from ride height, above the lower stop) as the buffer "
                                          "tests'?")
    for path, meta in recs.meta.items():
        if meta.test_kind in AIR_SPRING_POSITIONED and geometry_line:
            offset = _centre(recs, prior, path, "h_as") - h_ride
            if abs(offset) > RIDE_HEIGHT_TOLERANCE:
                raise IdentificationError(STAGE, f"{path.name}: its h_as centres {offset * 1e3:+.1f} mm from the "
                                          f"air-spring height the geometry test gives at ride height, "
                                          f"{ride * 1e3:.1f} mm/δ_as + h0 = {h_ride * 1e3:.1f} mm (eq. 5, δ_as = "
                                          f"{p.delta_as:.3g}; tolerance ±{RIDE_HEIGHT_TOLERANCE * 1e3:g} mm): is its "
                                          "h_as measured in the same frame as the geometry test's?")


def _centre(recs: RecordingSet, prior: Prior, path, channel: str) -> float:
    """The median [m] of ``channel`` of the recording at ``path``, placed as the stages placed it."""
    return float(np.median(prior.placed(recs.read(path, STAGE), channel)))
