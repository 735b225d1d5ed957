"""The seat's physics: parameter sets, force laws (paper eqs. 2-20), and the fast simulator."""

from seat._jit_cache import configure as _configure_jit_cache

_configure_jit_cache()  # before the compiled modules below are imported

from seat import forces
from seat.equilibrium import InitialState, initial_state, linear_stiffness, static_pressure
from seat.parameters import (
    ParameterError,
    SeatParameters,
    conventional,
    load,
    modified,
    named,
    named_seats,
    save,
)
from seat.simulate import InputError, simulate, simulate_batch, simulate_prescribed

__all__ = [
    "InitialState",
    "InputError",
    "ParameterError",
    "SeatParameters",
    "conventional",
    "forces",
    "initial_state",
    "linear_stiffness",
    "load",
    "modified",
    "named",
    "named_seats",
    "save",
    "simulate",
    "simulate_batch",
    "simulate_prescribed",
    "static_pressure",
]
