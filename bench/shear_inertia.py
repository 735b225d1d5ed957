"""What the virtual rig's shear inertia, which the paper's model omits, does to SEAT.

``python -m bench.shear_inertia``: the Appendix A conventional seat on three realisations of each
excitation, at 50, 100 and 120 kg, simulated without and with the plant's 4 kg shear inertia
(:class:`recordings.virtual_rig.RigConfig`); the relative SEAT difference is the model error the
validation's identified-model check (validation/checks.py) has to allow for.
"""

from __future__ import annotations

import numpy as np

import seat
from recordings import excitation
from recordings.virtual_rig import RigConfig
from validation.metrics import seat_factor

FS = 1000.0


def main() -> None:
    p, inertia = seat.conventional(), RigConfig().shear_inertia
    print(f"SEAT without / with {inertia:g} kg shear inertia, conventional seat, 3 realisations of 180 s")
    for exc in ("WNP", "EM3", "EM6"):
        for load in (50.0, 100.0, 120.0):
            ratios = []
            for s in (1, 2, 3):
                acc = excitation.synthesise(exc, 180.0, FS, s)
                without, with_ = (seat_factor(acc, seat.simulate(p, acc, FS, load, shear_inertia=j)["x_ddot"]
                                              .to_numpy(), FS) for j in (0.0, inertia))
                ratios.append(without / with_ - 1)
            print(f"  {exc} {load:5.0f} kg: model above plant by {np.mean(ratios):+.1%} "
                  f"(runs {min(ratios):+.1%} to {max(ratios):+.1%})")


if __name__ == "__main__":
    main()
