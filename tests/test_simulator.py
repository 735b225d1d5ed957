"""The simulator against physical laws and independent calculations.

Every expected value here comes from the paper, a conservation law, or a calculation written
out in the test; none is copied from the simulator's output.
"""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import seat
from seat.simulate import default_substeps
from tests.signals import band_limited, em3_like

FS = 1000.0
CONV, MOD = seat.conventional(), seat.modified()
ROOT = Path(__file__).resolve().parents[1]
M = 100.0 + 7.0  # load and suspension mass of Appendix A [kg]


def _isothermal_band(p: seat.SeatParameters, load: float) -> tuple[float, float]:
    """Relative displacements at which the isothermal air spring is F_sat off the load."""
    p_s = p.p0 + (load + p.m_s) * p.g * p.delta_as / p.A_ef
    z_ride = 0.5 * (p.d_d + p.d_u)
    V_extra = p.V_add if p.reservoir else 0.0
    pv = p_s * (p.A_ef * (z_ride / p.delta_as + p.h0) + V_extra)
    F_sat = p.k_ff / (p.beta + p.gamma)
    limits = []
    for dF in (+F_sat, -F_sat):  # air spring carrying more (lower z) or less (higher z)
        p_needed = p_s + dF * p.delta_as / p.A_ef
        V_as = pv / p_needed - V_extra
        limits.append((V_as / p.A_ef - p.h0) * p.delta_as)
    return limits[0], limits[1]


@pytest.mark.parametrize("p", [CONV, MOD], ids=["conventional", "modified"])
def test_at_rest_it_stays_at_ride_height(p):
    out = seat.simulate(p, np.zeros(5000), FS, 100.0)
    assert np.ptp(out["z"]) < 1e-12
    assert out["z"].iloc[0] == pytest.approx(0.134)
    assert np.max(np.abs(out["x_ddot"])) < 1e-9


@pytest.mark.parametrize("p", [CONV, MOD], ids=["conventional", "modified"])
def test_em3_then_rest_returns_within_friction_band_and_conserves_air(p):
    a = np.concatenate([em3_like(60.0, FS, seed=3), np.zeros(int(60 * FS))])
    out = seat.simulate(p, a, FS, 100.0)
    shaking = out.loc[:60.0]
    assert np.ptp(shaking["z"]) > 0.03  # it really moved: more than 30 mm peak to peak
    end = out.iloc[-1]
    z_low, z_high = _isothermal_band(p, 100.0)
    assert z_low < p.ride_height < z_high
    assert z_low <= end["z"] <= z_high
    assert abs(end["z_dot"]) < 1e-5
    assert abs(end["T_as"] - p.T_w) < 0.01  # back at wall temperature, so the band is isothermal
    air = out["m_as"] + (out["m_add"] if p.reservoir else 0.0)
    assert np.max(np.abs(air / air.iloc[0] - 1.0)) < 1e-9
    if p.reservoir:
        assert np.max(np.abs(out["mdot"])) > 1e-4  # air did flow through the throttle


def test_friction_saturates_at_k_ff_over_beta_plus_gamma():
    t = np.arange(0, 3.0, 1 / FS)
    z = CONV.ride_height + 0.010 * np.sin(2 * np.pi * t)
    out = seat.simulate_prescribed(CONV, z, FS, 100.0, z_dot=0.010 * 2 * np.pi * np.cos(2 * np.pi * t))
    F_sat = 215e3 / (2e3 + 2e3)
    assert np.max(np.abs(out["F_ff"])) <= F_sat * (1 + 1e-9)
    assert np.max(np.abs(out["F_ff"])) >= F_sat * (1 - 1e-4)


def _cycle(p, amplitude, freq, cycles=4, **kw):
    """Prescribed sine about ride height; the last full cycle's samples and its work integrals."""
    t = np.arange(0, cycles / freq + 0.5 / FS, 1 / FS)
    w = 2 * np.pi * freq
    z = p.ride_height + amplitude * np.sin(w * t)
    v = amplitude * w * np.cos(w * t)
    out = seat.simulate_prescribed(p, z, FS, 100.0, z_dot=v, **kw)
    last = out.index >= (cycles - 1) / freq - 1e-9
    tt, vv = out.index[last].to_numpy(), v[last]

    def work(col):  # ∮ F dz = ∫ F ż dt over the last cycle [J]
        return np.trapezoid(out[col].to_numpy()[last] * vv, tt)

    return out, work


def test_damper_cycle_work_matches_eq7_in_closed_form():
    A, f = 0.0125, FS / 600  # the paper's damper test: ±12.5 mm, 1.67 Hz (600 samples a cycle)
    out, work = _cycle(CONV, A, f)
    w = 2 * np.pi * f
    # ∮ F_d dz = -(1/δ) ∮ (d1 u + d2 u² + d3 u³) ż dt with u = ż/δ; the d2 (asymmetric) term
    # integrates to zero over a cycle, ∮ ż² dt = π A² ω, ∮ ż⁴ dt = (3π/4) A⁴ ω³
    d = CONV.delta_d
    expected = -(5.96e3 * math.pi * A**2 * w / d**2 + 237.8e3 * 0.75 * math.pi * A**4 * w**3 / d**4)
    assert work("F_d") == pytest.approx(expected, rel=1e-3)
    assert np.all(out["F_d"] * out["z_dot"] <= 0)  # dissipates at every instant
    # the asymmetry is there: compression and rebound peaks differ by the d2 term
    assert out["F_d"].max() + out["F_d"].min() != pytest.approx(0.0, abs=1.0)


def test_friction_cycle_work_matches_bouc_wen_loop_in_closed_form():
    A, f = 0.010, 1.0
    _, work = _cycle(CONV, A, f)
    k, c = 215e3, 2e3 + 2e3
    F_sat = k / c
    # with β = γ: after a reversal F unloads linearly over F_sat/k, then saturates as 1 - e^{-c s}
    s = 2 * A - F_sat / k
    half = F_sat**2 / (2 * k) - F_sat * (s - (1 - math.exp(-c * s)) / c)
    assert work("F_ff") == pytest.approx(2 * half, rel=2e-3)
    assert work("F_ff") < 0


def test_air_spring_dissipates_only_through_heat_transfer():
    _, work_ht = _cycle(CONV, 0.03, 0.5)
    _, work_adiabatic = _cycle(CONV, 0.03, 0.5, switch_off=["heat_transfer"])
    assert work_ht("F_as") < 0
    assert abs(work_adiabatic("F_as")) < 1e-3 * abs(work_ht("F_as"))


def test_buffers_are_conservative():
    # ±80 mm about ride height enters both buffers (d_d = 61 mm, d_u = 207 mm; ride height 134 mm)
    out, work = _cycle(CONV, 0.080, 0.05, cycles=2, switch_off=["friction", "damper"])
    assert out["F_b"].max() > 100 and out["F_b"].min() < -100
    stroke_work = np.trapezoid(np.abs(out["F_b"] * out["z_dot"]), out.index)
    assert abs(work("F_b")) < 1e-4 * stroke_work


def test_free_decay_frequency_matches_linearised_stiffness():
    # DESIGN §Physics 6: friction and damping off, the adiabatic stiffness at ride height
    p_s = 1e5 + M * 9.81 * 2.88 / 7.164e-3
    V = 7.164e-3 * (0.134 / 2.88 + 0.042)
    k = 1.4 * p_s * (7.164e-3 / 2.88) ** 2 / V
    f_lin = math.sqrt(k / M) / (2 * math.pi)
    assert f_lin == pytest.approx(1.3, abs=0.05)  # the paper's resonance of the conventional seat
    assert seat.linear_stiffness(CONV, 100.0) == pytest.approx(k, rel=1e-12)
    for off, tol in ((["friction", "damper"], 0.05), (["friction", "damper", "heat_transfer"], 0.002)):
        out = seat.simulate(CONV, np.zeros(int(12 * FS)), FS, 100.0, z_initial=0.134 + 0.0005, switch_off=off)
        x = out["z"].to_numpy() - 0.134
        up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
        t_up = out.index[up] + (-x[up] / (x[up + 1] - x[up])) / FS
        f_decay = (len(t_up) - 1) / (t_up[-1] - t_up[0])
        assert f_decay == pytest.approx(f_lin, abs=tol), off


def test_modified_tends_to_conventional_as_throttle_closes():
    a = em3_like(30.0, FS, seed=5)
    conv = seat.simulate(CONV, a, FS, 100.0)
    gaps = []
    for scale in (1.0, 1e-2, 1e-4, 1e-6):
        mod = seat.simulate(MOD.replace(C=MOD.C * scale), a, FS, 100.0)
        gaps.append(np.max(np.abs(mod["z"] - conv["z"])))
    assert gaps[0] > 5e-3  # the open reservoir changes the motion by millimetres
    assert all(later < earlier for earlier, later in itertools.pairwise(gaps))
    assert gaps[-1] < 1e-6


def test_default_step_is_converged():
    """Halving the default step changes the outputs by less than the stated tolerances.

    Tolerances (docs/model.md): z 2 µm, seat acceleration 2e-4 of its r.m.s. (NRMSE), friction
    0.5 N (1 % of its saturation force), air-spring pressure 10 Pa: each far below the virtual
    rig's sensor noise (0.05 mm, 0.01 m/s², 1 N, 500 Pa).
    """
    inputs = {"EM3": em3_like(40.0, FS, seed=11), "WNP": band_limited(40.0, FS, 1.0, 12.5, 2.0, seed=12),
              "slow": band_limited(40.0, FS, 1.0, 3.0, 0.8, seed=13)}
    for p in (CONV, MOD):
        for name, a in inputs.items():
            coarse = seat.simulate(p, a, FS, 100.0)
            fine = seat.simulate(p, a, FS, 100.0, substeps=2 * coarse.attrs["substeps"])
            where = f"{p.name} {name}"
            assert np.max(np.abs(coarse["z"] - fine["z"])) < 2e-6, where
            nrmse = np.sqrt(np.mean((coarse["x_ddot"] - fine["x_ddot"]) ** 2)) / np.std(fine["x_ddot"])
            assert nrmse < 2e-4, where
            assert np.max(np.abs(coarse["F_ff"] - fine["F_ff"])) < 0.5, where
            assert np.max(np.abs(coarse["p_as"] - fine["p_as"])) < 10.0, where
    assert seat.simulate(CONV, inputs["WNP"], FS).attrs["step_s"] == default_substeps(FS) / FS == 1e-3


def test_fast_motion_refines_the_step():
    # (β+γ)·|ż|·h above 2 at the default step: the run is repeated with more substeps
    a = band_limited(10.0, FS, 1.0, 3.0, 6.0, seed=2)
    auto = seat.simulate(CONV, a, FS, 100.0)
    assert 4000 * np.max(np.abs(auto["z_dot"])) * 1e-3 > 2.0
    assert auto.attrs["substeps"] > 1
    assert 4000 * np.max(np.abs(auto["z_dot"])) * auto.attrs["step_s"] <= 2.0
    fine = seat.simulate(CONV, a, FS, 100.0, substeps=8)
    assert np.max(np.abs(auto["z"] - fine["z"])) < 1e-5


def test_a_batch_agrees_with_one_seat_at_a_time_and_does_not_depend_on_its_threads():
    # the batched kernel (many seats, one record, numba's parallel loop) against simulate() seat by
    # seat: the same integration, so agreement to rounding (1e-9 relative, far above the 1e-14
    # that a different fusion of multiply-adds leaves), the friction's finer steps included
    from seat.simulate import STATISTICS

    a = band_limited(10.0, FS, 1.0, 3.0, 6.0, seed=2)  # fast enough to need finer steps (above)
    seats = [CONV, seat.modified(), CONV.replace(d1=0.6 * CONV.d1), seat.modified().replace(C=0.2 * seat.modified().C)]
    stats = seat.simulate_batch(seats, a, FS, 100.0, threads=2)
    needed_finer = 0
    for p, row in zip(seats, stats, strict=True):
        out = seat.simulate(p, a, FS, 100.0)
        z, x = out["z"].to_numpy(), out["x_ddot"].to_numpy()
        needed_finer += out.attrs["substeps"] > 1
        expected = {"x_ddot_sum": x.sum(), "x_ddot_sq": (x * x).sum(), "x_w_sq": (x * x).sum(),  # no weighting
                    "z_sum": z.sum(), "z_sq": (z * z).sum(), "z_min": z.min(), "z_max": z.max(),
                    "v_max": np.abs(out["z_dot"]).max()}
        scale = {"x_ddot_sum": np.abs(x).sum(), "z_sum": np.abs(z).sum()}  # sums of either sign: their size
        for k, name in enumerate(STATISTICS):
            assert abs(row[k] - expected[name]) <= 1e-9 * scale.get(name, abs(expected[name])), (p.name, name)
    assert needed_finer >= 1  # the re-run with finer steps is exercised
    np.testing.assert_array_equal(seat.simulate_batch(seats[::-1], a, FS, 100.0, threads=1), stats[::-1])
    np.testing.assert_array_equal(seat.simulate_batch(seats[1:2], a, FS, 100.0, threads=1), stats[1:2])
    frozen = a.copy()
    frozen.flags.writeable = False  # as a dask worker receives it: the same bits all the same
    np.testing.assert_array_equal(seat.simulate_batch(seats, frozen, FS, 100.0, threads=2), stats)
    np.testing.assert_array_equal(seat.simulate(CONV, frozen, FS, 100.0).to_numpy(),
                                  seat.simulate(CONV, a, FS, 100.0).to_numpy())


def test_a_batch_compiled_here_equals_the_one_loaded_from_numbas_cache(tmp_path):
    # the first process compiles the kernels into an empty cache, the second loads them: the same
    # bits (a dask worker loads what the main process compiled)
    script = ("import sys, numpy as np, seat; from recordings import excitation; from validation.weighting import WK; "
              "a = excitation.synthesise('WNP', 20.0, 1000.0, 4); "
              "np.save(sys.argv[1], seat.simulate_batch([seat.modified(), seat.conventional()], a, 1000.0, 100.0, "
              "weighting=WK.digital(1000.0))); "
              "print(sum(seat.kernel.run_shaker_batch.stats.cache_hits.values()))")
    env = os.environ | {"NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(ROOT)}
    hits = [int(subprocess.run([sys.executable, "-c", script, str(tmp_path / f"{name}.npy")], env=env, check=True,
                               capture_output=True, text=True, cwd=tmp_path).stdout.split()[-1])
            for name in ("compiled", "loaded")]
    assert hits == [0, 1]  # compiled by the first, loaded from the cache by the second
    np.testing.assert_array_equal(np.load(tmp_path / "loaded.npy"), np.load(tmp_path / "compiled.npy"))


def test_a_batch_names_the_seat_that_left_the_models_range():
    a = np.r_[np.zeros(10), np.full(100, 1e6)]  # 10⁵ g: no seat stays in range
    with pytest.raises(seat.InputError, match="left the model's range"):
        seat.simulate(CONV, a, FS, 100.0)
    with pytest.raises(seat.InputError, match=r"^platform_acc: the simulation of seat 0 \('first'\) left the model's"):
        seat.simulate_batch([CONV.replace(name="first"), CONV.replace(name="second")], a, FS, 100.0)


def test_prescribed_motion_reproduces_the_shaker_forces():
    """Feeding the shaker's own z(t) back as a prescribed motion gives the same forces and gas."""
    a = em3_like(20.0, FS, seed=8)
    for p in (CONV, MOD):
        shaker = seat.simulate(p, a, FS, 100.0)
        rig = seat.simulate_prescribed(p, shaker["z"], FS, 100.0, z_dot=shaker["z_dot"])
        for col, tol in (("F_ff", 0.2), ("F_as", 0.05), ("p_as", 10.0), ("F_b", 1e-9)):
            assert np.max(np.abs(rig[col] - shaker[col])) < tol, (p.name, col)
        # the load cell reads what accelerates the mass: F_total = M (ẍ + g)
        np.testing.assert_allclose(rig["F_total"], M * (shaker["x_ddot"] + 9.81), atol=0.5)
        if p.reservoir:
            air = rig["m_as"] + rig["m_add"]
            assert np.max(np.abs(air / air.iloc[0] - 1)) < 1e-9


def test_throttle_flows_from_high_to_low_pressure_in_the_model():
    t = np.arange(0, 4.0, 1 / FS)
    z = MOD.ride_height + 0.02 * np.sin(2 * np.pi * 1.3 * t)
    out = seat.simulate_prescribed(MOD, z, FS, 100.0)
    dp = out["p_add"] - out["p_as"]
    moving = np.abs(dp) > 2000
    assert np.all(np.sign(out["mdot"][moving]) == np.sign(dp[moving]))


def test_output_frame():
    out = seat.simulate(MOD, np.zeros(100), FS, 80.0)
    assert out.index.name == "t" and out.index[1] == pytest.approx(1e-3)
    assert out.attrs["units"]["p_as"] == "Pa" and out.attrs["units"]["x_ddot"] == "m/s^2"
    expected = {"z", "z_dot", "x_ddot", "F_as", "F_d", "F_ff", "F_b", "p_as", "p_add", "m_as", "m_add"}
    assert expected | {"mdot", "T_as", "T_add"} <= set(out.columns)
    # a lighter load levels at a lower pressure: eq. 3 with 80 + 7 kg
    assert out["p_as"].iloc[0] == pytest.approx(1e5 + 87 * 9.81 * 2.88 / 7.164e-3)
    conv = seat.simulate(CONV, np.zeros(100), FS)
    assert conv["p_add"].isna().all() and (conv["mdot"] == 0).all()


def test_same_input_same_output():
    a = em3_like(10.0, FS, seed=4)
    first, second = seat.simulate(MOD, a, FS), seat.simulate(MOD, a, FS)
    assert first.equals(second)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: seat.simulate(CONV, [0.0, float("nan"), 0.0], FS), "platform_acc: sample 1 is not finite"),
        (lambda: seat.simulate(CONV, np.zeros((3, 2)), FS), "platform_acc: need a 1-D signal"),
        (lambda: seat.simulate(CONV, np.zeros(10), -5.0), "fs: sample rate must be a positive"),
        (lambda: seat.simulate(CONV, np.zeros(10), FS, substeps=0), "substeps: must be a whole number"),
        (lambda: seat.simulate(CONV, np.zeros(10), FS, switch_off=["springs"]), "switch_off: unknown"),
        (lambda: seat.simulate(CONV, np.zeros(10), FS, load_mass=-3), "parameter load_mass"),
        (lambda: seat.simulate(CONV, np.full(100, 1e6), FS), "left the model's range"),
        (lambda: seat.simulate_prescribed(CONV, np.full(10, 0.1), FS, z_dot=np.zeros(9)), "z_dot: 9 samples"),
    ],
)
def test_bad_input_refused_in_one_line(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_shear_inertia_lowers_the_frequency_as_an_added_mass():
    # (M + m_sh) z̈ = ΣF - M g - M ẍ_s: at rest the same ride height, in free decay √(k/(M + m_sh))
    k = seat.linear_stiffness(CONV, 100.0)
    off = ["friction", "damper", "heat_transfer"]
    out = seat.simulate(CONV, np.zeros(int(12 * FS)), FS, 100.0, z_initial=0.1345, switch_off=off,
                        shear_inertia=5.0)
    x = out["z"].to_numpy() - out["z"].mean()
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    f = (len(up) - 1) / ((up[-1] - up[0]) / FS)
    assert f == pytest.approx(math.sqrt(k / (M + 5.0)) / (2 * math.pi), abs=0.003)
    still = seat.simulate(CONV, np.zeros(1000), FS, 100.0, shear_inertia=5.0)
    assert np.ptp(still["z"]) < 1e-12
    with pytest.raises(seat.InputError, match="shear_inertia"):
        seat.simulate(CONV, np.zeros(10), FS, shear_inertia=-1.0)


def test_the_mechanism_inertia_is_the_rigs_shear_inertia():
    """docs/model.md departure 8: the model's m_sh is the same term as the virtual rig's shear
    inertia, (M + m_sh) z'' = ΣF - M g - M a_s; with it the seat's high-frequency acceleration is
    the share m_sh/(M + m_sh) of the platform's that the inertia cannot follow."""
    p, acc = seat.conventional(), em3_like(60.0, FS, seed=3)
    model = seat.simulate(p.replace(m_sh=4.0), acc, FS, 100.0)
    plant = seat.simulate(p, acc, FS, 100.0, shear_inertia=4.0)
    assert np.array_equal(model["x_ddot"].to_numpy(), plant["x_ddot"].to_numpy())
    without = seat.simulate(p, acc, FS, 100.0)
    assert not np.allclose(model["z"].to_numpy(), without["z"].to_numpy())
    # a 40 Hz sine, far above the 1-2 Hz suspension, damper and friction off: z'' = -M/(M + m_sh) a_s
    # but for the air spring's k/ω² (about 0.15 kg here, 4 %), so x'' = a_s m_sh/(M + m_sh)
    t = np.arange(0, 20.0, 1 / FS)
    w = 2 * np.pi * 40.0
    sine = 2.0 * np.sin(w * t) * np.clip(t / 2, 0, 1)
    out = seat.simulate(p.replace(m_sh=4.0), sine, FS, 100.0, switch_off=("damper", "friction"))
    late = t > 10
    x = out["x_ddot"].to_numpy()[late]
    amplitude = 2 * abs(np.mean(x * np.exp(-1j * w * t[late])))  # the 40 Hz component
    assert amplitude / 2.0 == pytest.approx(4.0 / (100.0 + p.m_s + 4.0), rel=0.10)


def test_the_second_plants_damping_acts_only_on_the_shaker_through_extra_damping():
    p, acc = seat.conventional(), em3_like(60.0, FS, seed=3)
    base, damped = (seat.simulate(p, acc, FS, 100.0, extra_damping=c)["z"].to_numpy() for c in (0.0, 300.0))
    assert np.std(damped) < np.std(base)  # more damping, less travel at the EM3 resonance
    with pytest.raises(seat.InputError, match="extra_damping"):
        seat.simulate(p, acc, FS, 100.0, extra_damping=-1.0)
