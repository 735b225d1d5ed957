"""One frame for the whole campaign: the tests the rig positions about ride height must sit where
the buffers' contact points put it.

The buffers stage finds the stops d_d and d_u in the frame of its own recordings' z; the seat is
levelled to mid-travel, (d_d + d_u)/2 (eq. 2's ride height, DESIGN note 6). The geometry test
(a triangle over the free travel) and the friction runs (±2 mm) are moved by the rig's actuator
about that ride height, so the median of their z must lie there too; a test whose z sits further
off was recorded or imported in another frame (a change from ride height placed at another
origin, a height above a stop read as absolute), and every parameter identified from it would be
placed wrongly without a sign in its fit. Refused, naming the test and the offset.
"""

from __future__ import annotations

import numpy as np

from identification.common import IdentificationError, RecordingSet

STAGE = "frames"
# how far a test positioned at ride height may sit from the buffers' mid-travel [m]: the levelling
# a lab's height adjustment gives (a choice written before any result; the friction runs' ±2 mm and
# the geometry's ±60 mm are both set about that point)
RIDE_HEIGHT_TOLERANCE = 0.005
POSITIONED = ("geometry", "friction")  # test kinds the actuator moves about ride height


def check(recs: RecordingSet, d_d: float, d_u: float) -> None:
    """Refuse the first test of :data:`POSITIONED` whose median z lies more than
    RIDE_HEIGHT_TOLERANCE from the buffers' mid-travel (d_d + d_u)/2 [m]."""
    ride = 0.5 * (d_d + d_u)
    for path, meta in recs.meta.items():
        if meta.test_kind not in POSITIONED:
            continue
        z = recs.read(path, STAGE).data["z"].to_numpy()
        offset = float(np.median(z)) - ride
        if abs(offset) > RIDE_HEIGHT_TOLERANCE:
            raise IdentificationError(STAGE, f"{path.name}: its z centres {offset * 1e3:+.1f} mm from the ride height "
                                      f"the buffer tests put at {ride * 1e3:.1f} mm (mid-way between the stops "
                                      f"{d_d * 1e3:.1f} and {d_u * 1e3:.1f} mm; tolerance ±"
                                      f"{RIDE_HEIGHT_TOLERANCE * 1e3:g} mm): is its z in the same frame (absolute, "
                                      "change from ride height, above the lower stop) as the buffer tests'?")
