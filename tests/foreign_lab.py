"""Foreign laboratories' campaigns, made by the tests themselves (issue 12, item 13).

A seat the project was not tuned to (every identified parameter of Appendix A moved by 10-25 %,
β ≠ γ, its ride height not Appendix A's mid-travel), played on the virtual rig with every plant
effect on (shear inertia, sensor offsets, anti-aliasing, quantisation: a plant richer than the
model), with the laboratory's own protocol timings and rates, and exported as that laboratory
writes its files. Nothing here is the project's layout:

- Lab B (conventional seat): semicolons and decimal commas, two lines of key-value header and a
  units row, time stamps in ms, displacements in mm as changes from ride height, forces in kN,
  gauge pressures in bar, z and the damper force read the other way round; 200 Hz with a time
  column, the damper and the friction runs at 2 kHz with a stated rate; no relaxation test, no
  throttle test (the seat has no reservoir), no x_platform; its shaker runs at its own load.
- Lab C (modified seat at another load): commas and decimal points, time in s, pressures in kPa
  absolute, the flow in kg/h, the shaker runs as MATLAB files; one friction rate recorded with
  the long-stroke transducer at 200 Hz (lab grade), no damper run at the second amplitude; its own
  WNP level.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.io

import seat
from identification import stages
from recordings import campaign as campaigns
from recordings.virtual_rig import RigConfig, Run, Truth, record

# every parameter a stage determines, moved by 10-25 % (fixed, not random; β ≠ γ)
FOREIGN = {"delta_as": 1.12, "h0": 0.85, "delta_d": 0.88, "A_ef": 1.1, "alpha_as": 0.8, "d1": 1.2, "d2": 0.85,
           "d3": 1.15, "k_ff": 0.82, "beta": 1.2, "gamma": 0.85, "k_d1": 1.15, "k_d3": 0.88, "k_u1": 1.1,
           "k_u3": 0.8, "d_d": 0.88, "d_u": 1.1, "C": 1.2, "b": 0.88}
P0 = 1.0e5  # Pa, the labs' stated ambient pressure (the model's p0)


def foreign_seat() -> seat.SeatParameters:
    """Appendix A's modified seat with every determined parameter moved by its FOREIGN factor."""
    a = seat.modified()
    return a.replace(**{k: getattr(a, k) * FOREIGN[k] for k in stages.determined()}, name="foreign")


def _figures(kind: str, **changes: float) -> dict[str, float]:
    from recordings import catalogue
    return dict(catalogue.KINDS[kind].figures) | changes


# --- Lab B: the conventional seat ------------------------------------------------------------

LAB_B_LOAD = 90.0  # kg on the seat; the lab states the rig's moving mass, 97 kg
LAB_B_LAYOUT = """
[layout]
name = "Lab B, seat rig 1"
delimiter = ";"
decimal = ","
p0_pa = 1.0e5
skip_rows = 2
units_row = true
time = { column = "t", unit = "ms" }

[columns.geometry]
"Weg" = { channel = "z", unit = "mm", frame = "change", polarity = -1 }
"Balg" = { channel = "h_as", unit = "mm", frame = "change" }
"Hub" = { channel = "s_d", unit = "mm" }

[columns.balg]
"Kraft" = { channel = "F", unit = "kN" }
"Druck" = { channel = "p_as", unit = "bar g" }
"Balg" = { channel = "h_as", unit = "mm", frame = "change" }

[columns.federung]
"Weg" = { channel = "z", unit = "mm", frame = "change", polarity = -1 }
"Kraft" = { channel = "F", unit = "kN" }
"Druck" = { channel = "p_as", unit = "bar g" }

[columns.daempfer]
"Kraft" = { channel = "F_d", unit = "kN", polarity = -1 }
"Hub" = { channel = "s_d", unit = "mm" }
"v" = { channel = "v_d", unit = "mm/s" }

[columns.schwingtisch]
"a_Tisch" = { channel = "a_platform", unit = "g" }
"a_Sitz" = { channel = "a_seat", unit = "g" }
"Weg" = { channel = "z", unit = "mm", frame = "change", polarity = -1 }

[[files]]
match = 'B_Geometrie\\.csv'
kind = "geometry"
seat = "conventional"
load_kg = 97
load_is = "moving"
columns = "geometry"

[[files]]
match = 'B_Balg\\.csv'
kind = "air_spring"
seat = "conventional"
load_kg = 97
load_is = "moving"
columns = "balg"

[[files]]
match = 'B_Daempfer_(?P<run>\\d)\\.csv'
kind = "damper"
seat = "conventional"
run = "{run}"
columns = "daempfer"
rate_hz = 2000

[[files]]
match = 'B_Reibung_(?P<run>\\d)\\.csv'
kind = "friction"
seat = "conventional"
load_kg = 97
load_is = "moving"
run = "{run}"
columns = "federung"
rate_hz = 2000

[[files]]
match = 'B_Anschlag_(?P<run>\\d)\\.csv'
kind = "buffers"
seat = "conventional"
load_kg = 97
load_is = "moving"
run = "{run}"
columns = "federung"

[[files]]
match = 'B_Schwingtisch_(?P<exc>EM\\d)_(?P<run>\\d)\\.csv'
kind = "shaker"
seat = "conventional"
load_kg = 97
load_is = "moving"
run = "{run}"
excitation = "{exc}"
columns = "schwingtisch"
"""

LAB_B_CAMPAIGN = """
[campaign]
name = "Lab B"
seats = ["conventional"]
loads_kg = [90.0]
excitations = ["EM3"]
runs_per_condition = 3
shaker_duration_s = 90.0
shaker_fs_hz = 200.0

[reference]
seat = "conventional"
load_kg = 90.0
"""


def lab_b_runs() -> list[Run]:
    """Lab B's own protocol: other strokes, rates and sample rates than the catalogue's."""
    m = LAB_B_LOAD
    return [
        Run("B_Geometrie", "geometry", "conventional", m, 200.0,
            figures=_figures("geometry", frequency_hz=0.02, amplitude_m=0.05)),
        Run("B_Balg", "air_spring", "conventional", m, 200.0,
            figures=_figures("air_spring", frequency_hz=2e-3, amplitude_m=0.025)),
        Run("B_Daempfer_1", "damper", "conventional", 0.0, 2000.0, run=1,
            figures=_figures("damper", frequency_hz=2.0, amplitude_m=0.010, cycles=8)),
        Run("B_Daempfer_2", "damper", "conventional", 0.0, 2000.0, run=2,
            figures=_figures("damper", frequency_hz=2.0, amplitude_m=0.020, cycles=8)),
        Run("B_Reibung_1", "friction", "conventional", m, 2000.0, run=1,
            figures=_figures("friction", frequency_hz=0.5, amplitude_m=0.0015, cycles=4)),
        Run("B_Reibung_2", "friction", "conventional", m, 2000.0, run=2,
            figures=_figures("friction", frequency_hz=0.1, amplitude_m=0.0015, cycles=2)),
        Run("B_Anschlag_1", "buffers", "conventional", m, 200.0, run=1,
            figures=_figures("buffers", frequency_hz=5e-3, amplitude_m=0.092)),
        Run("B_Anschlag_2", "buffers", "conventional", m, 200.0, run=2,
            figures=_figures("buffers", frequency_hz=5e-3, force_limit_N=1800.0)),
        *(Run(f"B_Schwingtisch_EM3_{k}", "shaker", "conventional", m, 200.0, "EM3", k, {"duration_s": 90.0})
          for k in (1, 2, 3)),
    ]


def _lab_b_csv(path: Path, data: pd.DataFrame, columns: list[tuple[str, str, str, float, float]],
               with_time: bool) -> None:
    """Lab B's CSV: columns (name, channel, unit row, factor from SI, offset after scaling)."""
    names = (["t"] if with_time else []) + [c[0] for c in columns]
    units = (["ms"] if with_time else []) + [c[2] for c in columns]
    rows = ["Pruefstand;Sitzpruefstand 1", "Datum;16.12.2026", ";".join(names), ";".join(units)]
    cols = [data.index.to_numpy() * 1e3] if with_time else []
    cols += [data[ch].to_numpy() * factor + offset for _, ch, _, factor, offset in columns]
    for row in np.column_stack(cols):
        rows.append(";".join(f"{x:.8g}" for x in row).replace(".", ","))
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")


def write_lab_b(folder: Path, seed: int = 11) -> tuple[Path, seat.SeatParameters]:
    """Lab B's exports, layout and campaign file in ``folder``; returns the exports folder and the truth."""
    truth = foreign_seat()
    config = replace(RigConfig(seed=seed), shaker_fs=200.0, shaker_duration=90.0)
    exports = folder / "exports"
    exports.mkdir(parents=True)
    ride = truth.ride_height
    h_ride = truth.h0 + ride / truth.delta_as
    G_N = 9.80665
    z_change = ("Weg", "z", "mm", -1e3, ride * 1e3)  # -(z - ride) in mm
    h_change = ("Balg", "h_as", "mm", 1e3, -h_ride * 1e3)
    force = ("Kraft", "F", "kN", 1e-3, 0.0)
    gauge = ("Druck", "p_as", "bar", 1e-5, -P0 * 1e-5)
    sets = {"geometry": [z_change, h_change, ("Hub", "s_d", "mm", 1e3, 0.0)],
            "air_spring": [force, gauge, h_change],
            "friction": [z_change, force, gauge], "buffers": [z_change, force, gauge],
            "damper": [("Kraft", "F_d", "kN", -1e-3, 0.0), ("Hub", "s_d", "mm", 1e3, 0.0),
                       ("v", "v_d", "mm/s", 1e3, 0.0)],
            "shaker": [("a_Tisch", "a_platform", "g", 1 / G_N, 0.0), ("a_Sitz", "a_seat", "g", 1 / G_N, 0.0),
                       z_change]}
    for run in lab_b_runs():
        _, data = record(run, Truth.from_modified(truth), config)
        _lab_b_csv(exports / f"{run.name}.csv", data, sets[run.kind], with_time=run.fs != 2000.0)
    (exports / "Pruefprotokoll.txt").write_text("Sitz Nr. 4711, Messreihe Dezember\n", encoding="utf-8")
    (folder / "layout.toml").write_text(LAB_B_LAYOUT, encoding="utf-8")
    (folder / "campaign.toml").write_text(LAB_B_CAMPAIGN, encoding="utf-8")
    return exports, truth


# --- Lab C: the modified seat at another load, its own WNP -------------------------------------

LAB_C_LOAD = 75.0  # kg on the seat
LAB_C_LAYOUT = """
[layout]
name = "Lab C"
delimiter = ","
decimal = "."
p0_pa = 1.0e5
time = { column = "time_s", unit = "s" }

[columns.geometry]
z_mm = { channel = "z", unit = "mm" }
h_mm = { channel = "h_as", unit = "mm" }
s_mm = { channel = "s_d", unit = "mm" }

[columns.spring]
F_N = { channel = "F", unit = "N" }
p_kPa = { channel = "p_as", unit = "kPa" }
h_mm = { channel = "h_as", unit = "mm" }

[columns.suspension]
z_mm = { channel = "z", unit = "mm" }
F_N = { channel = "F", unit = "N" }
p_kPa = { channel = "p_as", unit = "kPa" }

[columns.damper]
F_N = { channel = "F_d", unit = "N" }
s_mm = { channel = "s_d", unit = "mm" }
v_mps = { channel = "v_d", unit = "m/s" }

[columns.throttle]
p_kPa = { channel = "p_as", unit = "kPa" }
p_res_kPa = { channel = "p_add", unit = "kPa" }
flow = { channel = "mdot", unit = "kg/h" }

[columns.shaker]
acc_floor = { channel = "a_platform", unit = "m/s^2" }
acc_seat = { channel = "a_seat", unit = "m/s^2" }
defl = { channel = "z", unit = "mm" }

[[files]]
match = 'C_geometry\\.csv'
kind = "geometry"
seat = "modified"
columns = "geometry"

[[files]]
match = 'C_spring_slow\\.csv'
kind = "air_spring"
seat = "modified"
load_kg = 75
columns = "spring"

[[files]]
match = 'C_spring_step\\.csv'
kind = "air_spring_relaxation"
seat = "modified"
load_kg = 75
columns = "spring"
figures = { stroke_m = 0.015, ramp_s = 0.15, hold_s = 40 }

[[files]]
match = 'C_damper\\.csv'
kind = "damper"
seat = "modified"
columns = "damper"
figures = { frequency_hz = 1.5 }

[[files]]
match = 'C_friction\\.csv'
kind = "friction"
seat = "modified"
load_kg = 75
columns = "suspension"
figures = { frequency_hz = 1.0 }

[[files]]
match = 'C_buffers_(?P<run>\\d)\\.csv'
kind = "buffers"
seat = "modified"
load_kg = 75
run = "{run}"
columns = "suspension"
figures = { frequency_hz = 0.003 }

[[files]]
match = 'C_throttle\\.csv'
kind = "throttle"
seat = "modified"
columns = "throttle"

[[files]]
match = 'C_shaker_(?P<run>\\d)\\.mat'
kind = "shaker"
seat = "modified"
load_kg = 75
run = "{run}"
excitation = "WNP_C"
columns = "shaker"
rate_hz = 250
"""

LAB_C_CAMPAIGN = """
[campaign]
name = "Lab C"
seats = ["modified"]
loads_kg = [75.0]
excitations = ["WNP_C"]
runs_per_condition = 3
shaker_duration_s = 90.0
shaker_fs_hz = 250.0

[reference]
seat = "modified"
load_kg = 75.0

[excitations.WNP_C]
like = "WNP"
rms = 2.2
band_hz = [1.0, 12.5]
"""


def lab_c_runs() -> list[Run]:
    """Lab C's protocol: one damper run, one friction rate (at 200 Hz with the long-stroke
    transducer: RigConfig.lab_grade_friction), the relaxation at its own stroke."""
    m = LAB_C_LOAD
    return [
        Run("C_geometry", "geometry", "conventional", m, 100.0,
            figures=_figures("geometry", frequency_hz=0.015, amplitude_m=0.055)),
        Run("C_spring_slow", "air_spring", "conventional", m, 100.0,
            figures=_figures("air_spring", frequency_hz=1.5e-3, amplitude_m=0.028)),
        Run("C_spring_step", "air_spring_relaxation", "conventional", m, 100.0,
            figures={"stroke_m": 0.015, "ramp_s": 0.15, "hold_s": 40.0}),
        Run("C_damper", "damper", "conventional", 0.0, 1000.0,
            figures=_figures("damper", frequency_hz=1.5, amplitude_m=0.025, cycles=8)),
        Run("C_friction", "friction", "conventional", m, 200.0,
            figures=_figures("friction", frequency_hz=1.0, amplitude_m=0.002, cycles=6)),
        Run("C_buffers_1", "buffers", "conventional", m, 100.0, run=1,
            figures=_figures("buffers", frequency_hz=3e-3, amplitude_m=0.092)),
        Run("C_buffers_2", "buffers", "conventional", m, 100.0, run=2,
            figures=_figures("buffers", frequency_hz=3e-3, force_limit_N=2000.0)),
        Run("C_throttle", "throttle", "modified", 0.0, 10.0, figures=_figures("throttle")),
        *(Run(f"C_shaker_{k}", "shaker", "modified", m, 250.0, "WNP_C", k, {"duration_s": 90.0}) for k in (1, 2, 3)),
    ]


def write_lab_c(folder: Path, seed: int = 12) -> tuple[Path, seat.SeatParameters]:
    """Lab C's exports, layout and campaign file in ``folder``; returns the exports folder and the truth."""
    truth = foreign_seat()
    (folder / "campaign.toml").parent.mkdir(parents=True, exist_ok=True)
    (folder / "campaign.toml").write_text(LAB_C_CAMPAIGN, encoding="utf-8")
    lab = campaigns.load(folder / "campaign.toml")
    config = RigConfig.for_campaign(lab, seed=seed, lab_grade_friction=True)
    exports = folder / "exports"
    exports.mkdir()
    names = {"z": ("z_mm", 1e3), "h_as": ("h_mm", 1e3), "s_d": ("s_mm", 1e3), "F": ("F_N", 1.0),
             "p_as": ("p_kPa", 1e-3), "F_d": ("F_N", 1.0), "v_d": ("v_mps", 1.0), "p_add": ("p_res_kPa", 1e-3),
             "mdot": ("flow", 3600.0)}
    for run in lab_c_runs():
        _, data = record(run, Truth.from_modified(truth), config)
        if run.kind == "shaker":
            scipy.io.savemat(exports / f"{run.name}.mat", {"acc_floor": data["a_platform"].to_numpy(),
                                                            "acc_seat": data["a_seat"].to_numpy(),
                                                            "defl": data["z"].to_numpy() * 1e3})
            continue
        table = pd.DataFrame({"time_s": data.index.to_numpy()}
                             | {names[c][0]: data[c].to_numpy() * names[c][1] for c in data.columns
                                if c != "x_platform"})
        table.to_csv(exports / f"{run.name}.csv", index=False, float_format="%.9g")
    (folder / "layout.toml").write_text(LAB_C_LAYOUT, encoding="utf-8")
    return exports, truth
