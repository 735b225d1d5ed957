"""The compiled kernel's layouts, each generated from its one source.

- The parameter vector: every numeric field of :class:`~seat.parameters.SeatParameters`, in the
  dataclass's order, then the kernel's derived slots (:data:`DERIVED`). Adding a field to the
  dataclass adds it here; :func:`seat.simulate.parameter_vector` fills the vector by name, so no
  field can be forgotten and stay 0.
- The state: :data:`STATE`, one list of names; the kernel's tuple arithmetic is generated for
  its length (:func:`tuple_helpers`).
- The outputs: :data:`COLUMNS`, addressed by name.
"""

from __future__ import annotations

from seat.parameters import NUMERIC

# slots the kernel needs that are not fields of the parameter set
DERIVED = (
    "M_tot",  # kg, load + m_s, the mass the shaker's equation of motion divides by (eq. 2)
    "reservoir",  # 1 with the reservoir and throttle fitted, 0 without
    "inertia_ratio",  # M/(M + m_sh + the plant's shear inertia): 1 in the paper's model (eq. 2)
    "c_plant",  # N s/m, viscous damping beside the damper: the model's d_p and a plant's own (0 in the paper)
)
PARAMETERS: tuple[str, ...] = NUMERIC + DERIVED
P_INDEX: dict[str, int] = {name: k for k, name in enumerate(PARAMETERS)}
N_PARAMS = len(PARAMETERS)

# fields the kernel does not read: the load ``m`` enters as M_tot = load + m_s, and a simulation's
# load is an argument (default p.m), so a change of m reaches the kernel only through M_tot
READ_THROUGH_DERIVED = {"m": "M_tot", "m_s": "M_tot", "m_sh": "inertia_ratio", "d_p": "c_plant"}

# y = (z, v, F_ff, p_as, p_add, m_as, m_add): relative displacement [m] and velocity [m/s]
# (eq. 2), friction force [N] (eq. 8), pressures [Pa] (eqs. 13, 15), air masses [kg] (the
# integrals of ṁ in eqs. 14 and 16)
STATE = ("z", "v", "F_ff", "p_as", "p_add", "m_as", "m_add")
S_INDEX: dict[str, int] = {name: k for k, name in enumerate(STATE)}
N_STATE = len(STATE)

# output columns, in order (seat.simulate documents each)
COLUMNS = ("z", "z_dot", "x_ddot", "F_as", "F_d", "F_ff", "F_b", "p_as", "p_add", "m_as", "m_add",
           "mdot", "T_as", "T_add")
O_INDEX: dict[str, int] = {name: k for k, name in enumerate(COLUMNS)}
# finite in every mode and seat (the others are NaN without reservoir or on prescribed motion)
ALWAYS_FINITE = ("z", "z_dot", "F_as", "F_d", "F_ff", "F_b", "p_as", "m_as")


def tuple_helpers() -> str:
    """Source of the kernel's state arithmetic on :data:`STATE` tuples: ``_axpy(y, c, k)`` = y + c·k,
    ``_sum(a, b)`` = a + b, ``_ssprk3(y, h, k1, k2, k3)`` (the Shu-Osher update) and
    ``_with_motion(y, z, v)`` (y with its states z and v replaced). Written out element by
    element, as scalar code that numba keeps in registers (no small arrays inside the loop)."""
    idx = range(N_STATE)

    def tup(expr: str) -> str:
        return "(" + ", ".join(expr.format(i=i) for i in idx) + ",)"

    return "\n".join([
        "def _axpy(y, c, k):", f"    return {tup('y[{i}] + c * k[{i}]')}",
        "def _sum(a, b):", f"    return {tup('a[{i}] + b[{i}]')}",
        "def _ssprk3(y, h, k1, k2, k3):", "    w = h / 6.0",
        f"    return {tup('y[{i}] + w * (k1[{i}] + k2[{i}] + 4.0 * k3[{i}])')}",
        "def _with_motion(y, z, v):",
        "    return (" + ", ".join({"z": "z", "v": "v"}.get(name, f"y[{i}]") for i, name in enumerate(STATE)) + ",)",
    ]) + "\n"
