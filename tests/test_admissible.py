"""One admissibility rule per component: the parameter set, identification and the uncertainty
draws agree on what is physical (DESIGN §Physics 2, 3; seat/admissible.py)."""

from __future__ import annotations

import numpy as np
import pytest

import seat
from identification.common import IdentificationError
from identification.damper import refuse_inadmissible
from validation.uncertainty import admissible_draw, draw

DAMPER = ["d1", "d2", "d3"]


def _constructs(p: seat.SeatParameters, values: dict[str, float]) -> bool:
    try:
        p.replace(**values)
    except seat.ParameterError:
        return False
    return True


def _stage_accepts(values: dict[str, float]) -> bool:
    try:
        refuse_inadmissible(values)
    except IdentificationError:
        return False
    return True


def _random_dampers(n: int) -> list[dict[str, float]]:
    """Damper coefficients about Appendix A's, with d2 spread across the d2² = 4 d1 d3 boundary,
    and the edge cases: linear, no cubic term with a quadratic one, negative coefficients."""
    rng = np.random.default_rng(7)
    p = seat.modified()
    out = []
    for _ in range(n):
        d1, d3 = p.d1 * rng.uniform(0.1, 3), p.d3 * rng.uniform(0.1, 3)
        limit = 2 * np.sqrt(d1 * d3)
        out.append({"d1": d1, "d2": float(rng.uniform(-1.5, 1.5) * limit), "d3": d3})
    out += [{"d1": 5000.0, "d2": 0.0, "d3": 0.0}, {"d1": 5000.0, "d2": 100.0, "d3": 0.0},
            {"d1": 0.0, "d2": 0.0, "d3": 1e5}, {"d1": -1.0, "d2": 0.0, "d3": 1e5},
            {"d1": 5000.0, "d2": 0.0, "d3": -1.0}, {"d1": 0.0, "d2": 0.0, "d3": 0.0}]
    return out


def test_parameter_set_identification_and_draws_agree_on_the_damper():
    p = seat.modified().replace(delta_d=1.0)  # the damper stage works in the damper's own coordinate
    cases = _random_dampers(400)
    verdicts = [(_constructs(p, v), _stage_accepts(v), admissible_draw(p, DAMPER, np.array([v[k] for k in DAMPER]))
                 is not None) for v in cases]
    assert all(a == b == c for a, b, c in verdicts)
    accepted = sum(a for a, _, _ in verdicts)
    assert 100 < accepted < len(cases) - 100  # both sides of the boundary were tried
    # the boundary itself, d2² < 4 d1 d3, from eq. 7's discriminant (DESIGN §Physics 2)
    for v, (ok, _, _) in zip(cases[:400], verdicts[:400], strict=True):
        assert ok == (v["d2"] ** 2 < 4 * v["d1"] * v["d3"])


def test_parameter_set_and_draws_agree_on_random_whole_sets():
    """Every numeric parameter of the modified seat scaled by a random factor in [-0.5, 2]."""
    p = seat.modified()
    names = list(seat.parameters.NUMERIC)
    rng = np.random.default_rng(11)
    accepted = 0
    for _ in range(300):
        factors = np.where(rng.random(len(names)) < 0.1, rng.uniform(-0.5, 2, len(names)), 1.0)
        x = np.array([getattr(p, k) for k in names]) * factors
        ok = _constructs(p, dict(zip(names, map(float, x), strict=True)))
        assert ok == (admissible_draw(p, names, x) is not None)
        accepted += ok
    assert 30 < accepted < 270


def test_draws_about_a_linear_damper_end():
    """A linear damper (d2 = d3 = 0) is admissible; drawing about it once never ended."""
    p = seat.modified().replace(d2=0.0, d3=0.0)
    draws, refused = draw(p, ["d1"], np.array([[100.0**2]]), 20)
    assert len(draws) == 20 and refused == 0


def test_draws_from_a_covariance_of_mostly_unphysical_sets_stop_with_one_line():
    from validation.shaker import ValidationError

    p = seat.modified()
    with pytest.raises(ValidationError, match="mostly unphysical"):
        draw(p, ["d2"], np.array([[(1000 * 2 * np.sqrt(p.d1 * p.d3)) ** 2]]), 20)  # 0.08 % admissible
