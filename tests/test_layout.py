"""The kernel's layouts are generated: every parameter reaches the compiled simulator."""

from __future__ import annotations

import numpy as np
import pytest

import seat
from seat import layout
from seat.parameters import NUMERIC
from seat.simulate import parameter_vector

LOAD = 90.0  # kg, not Appendix A's m, so that m's own effect (the default load) can be told apart


def test_the_vector_holds_every_field_by_name():
    p = seat.modified()
    P = parameter_vector(p, LOAD)
    assert len(P) == layout.N_PARAMS == len(NUMERIC) + len(layout.DERIVED)
    for name in NUMERIC:
        assert P[layout.P_INDEX[name]] == getattr(p, name), name
    assert P[layout.P_INDEX["M_tot"]] == LOAD + p.m_s
    assert P[layout.P_INDEX["reservoir"]] == 1.0 and P[layout.P_INDEX["inertia_ratio"]] == 1.0


def _run(p: seat.SeatParameters, load: float | None) -> np.ndarray:
    t = np.arange(4000) / 1000.0  # 4 s at 1 kHz: near resonance, into both buffers, plus broadband noise
    a = 3.0 * np.sin(2 * np.pi * 1.5 * t) + np.random.default_rng(5).normal(0.0, 0.5, t.size)
    out = seat.simulate(p, a, 1000.0, load, substeps=1)
    return out[["z", "x_ddot", "F_ff", "p_as", "p_add", "mdot", "T_as"]].to_numpy()


@pytest.mark.parametrize("name", NUMERIC)
def test_every_field_moves_the_output(name):
    """Perturb each field by 1 %: the shaker run of the modified seat must change. A field the
    kernel reads only through a derived slot (m and m_s through M_tot) is run at its default
    load, so that the field reaches the simulation at all."""
    p = seat.modified().replace(d_d=0.09, d_u=0.12)  # ±15 mm of free travel: both buffers are reached
    load = None if name in layout.READ_THROUGH_DERIVED else LOAD
    base = _run(p, load)
    # b and r_lam must keep b < r_lam < 1: move r_lam towards b, the others by +1 % (-1 % where +1 %
    # leaves the plausible range: g, at 9.81 of [9.7, 9.9]); a field whose default is 0 (m_sh, d_p) to 1 % of m_s
    value = getattr(p, name)
    try:
        moved = p.replace(**{name: value - 0.01 * (value - p.b) if name == "r_lam"
                             else value * 1.01 if value else 0.01 * p.m_s})
    except seat.ParameterError:
        moved = p.replace(**{name: value * 0.99})
    assert np.max(np.abs(_run(moved, load) - base)) > 0, f"{name} does not reach the kernel"
