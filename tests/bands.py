"""What identification on the virtual rig is held to (docs/identification.md, §Accuracy).

Shared by the tests and by ``python -m bench.identification_coverage`` (``make coverage``).
"""

from __future__ import annotations

from identification import stages

# the criterion: over >= 20 noise seeds, each parameter's ±1.96·stderr interval covers
# the truth in at least 90 % of the runs
COVERAGE_MIN = 0.90

# the band with every plant effect on, relative (measured over 40 seeds by
# `python -m bench.identification_coverage 40`, with margin: the largest errors are in the docs)
BAND = {"k_ff": 0.02, "beta": 0.05, "gamma": 0.05, "k_d1": 0.25, "k_d3": 0.03, "k_u1": 0.01, "k_u3": 0.01,
        "alpha_as": 0.01}
BAND_DEFAULT = 0.005


def band(name: str) -> float:
    """The stated relative band of parameter ``name`` with every plant effect on."""
    return BAND.get(name, BAND_DEFAULT)


# the windows where each recording is informative (as each registered stage declares it), and the
# NRMSE the model must reach there
INFORMATIVE = stages.informative()
NRMSE_MAX = 0.10
