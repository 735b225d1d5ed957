"""The optimisation: sweeps in this process and on dask equal the serial result; the surfaces, the scaling, the
objective and the Pareto filter against cases solved by hand; Table 2's arithmetic; the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import seat
from optimisation import cluster, pareto, surface, sweep
from optimisation import objective as obj
from optimisation.design import BOUNDS, from_unit, grid, to_unit
from optimisation.table2 import PAPER, gain
from recordings import excitation
from tests.conftest import run_pipeline

ROOT = Path(__file__).resolve().parents[1]


def test_a_sweep_on_a_two_worker_local_cluster_equals_the_serial_one():
    acc = excitation.synthesise("WNP", 20.0, 1000.0, 4)
    designs = grid(2)
    expected = sweep.serial(designs, seat.modified(), acc, 1000.0, 100.0)
    client = cluster.connect(workers=2)
    try:
        assert len(client.scheduler_info(n_workers=-1)["workers"]) == 2
        got = sweep.on_cluster(designs, seat.modified(), acc, 1000.0, 100.0, client)
    finally:
        client.close()
    np.testing.assert_array_equal(got, expected)
    assert np.all(np.diff(expected[:, 1]) != 0)  # the designs do differ, so the comparison means something


def test_the_sweeps_criteria_agree_with_the_simulator_and_the_exact_weighting():
    # the batched path against seat.simulate and validation.metrics on the same designs: rounding
    # (1e-9) for the r.m.s. acceleration and the travels; a_w and SEAT through the digital Wk within
    # 0.53 % of the exact analogue weighting's: the digital response's bound up to 20 Hz
    # (test_validation_metrics), above which EM3's seat carries next to nothing of its weighted power
    from optimisation.criteria import COLUMNS, evaluate_batch
    from optimisation.design import apply
    from validation.metrics import peak_to_peak, rms
    from validation.weighting import weight

    acc = excitation.synthesise("EM3", 30.0, 1000.0, 7)
    base = seat.named("appendix-a")
    designs = grid(3)[[0, 13, 26]]
    got = evaluate_batch(designs, base, acc, 1000.0, 100.0)
    for x, row in zip(designs, got, strict=True):
        out = seat.simulate(apply(base, x), acc, 1000.0, 100.0)
        a, z = out["x_ddot"].to_numpy(), out["z"].to_numpy()
        a_w = rms(weight(a, 1000.0))
        expected = {"rms_acc": rms(a - a.mean()), "travel": peak_to_peak(z), "rms_travel": rms(z - z.mean()),
                    "a_w": a_w, "seat": a_w / rms(weight(acc, 1000.0))}
        for name, value in expected.items():
            limit = 4 * (np.pi * 20 / 1000) ** 2 / 3 if name in ("a_w", "seat") else 1e-9
            assert row[COLUMNS.index(name)] == pytest.approx(value, rel=limit), name


@pytest.mark.skipif(sweep.workers() < 2, reason="two threads need two cores")
def test_the_local_sweep_does_not_depend_on_its_threads_or_its_batches(monkeypatch):
    from optimisation import criteria

    acc = excitation.synthesise("WNP", 20.0, 1000.0, 4)
    designs = grid(5)  # 125 designs: two batches of 64 and 61
    both = sweep.local(designs, seat.modified(), acc, 1000.0, 100.0, threads=2)
    np.testing.assert_array_equal(sweep.serial(designs, seat.modified(), acc, 1000.0, 100.0), both)
    np.testing.assert_array_equal(sweep.local(designs[::-1], seat.modified(), acc, 1000.0, 100.0), both[::-1])
    np.testing.assert_array_equal(sweep.local(designs[5:6], seat.modified(), acc, 1000.0, 100.0), both[5:6])
    monkeypatch.setattr(criteria, "BATCH", 7)  # other batches: 18 of 7 and one of 6
    np.testing.assert_array_equal(sweep.local(designs, seat.modified(), acc, 1000.0, 100.0, threads=2), both)
    assert len(np.unique(both[:, 1])) == len(designs)  # the designs differ, so equality means something


def test_batches_run_at_least_a_tenth_of_a_second():
    assert sweep.batch_size(1000, 2, 0.02) * 0.02 >= sweep.MIN_TASK_S
    assert sweep.batch_size(1000, 2, 0.02) == 125  # four tasks per worker
    assert sweep.batch_size(10, 2, 0.001) == 100  # 0.1 s of 1 ms designs


def analytic(u: np.ndarray, centre: tuple[float, float, float]) -> np.ndarray:
    """1 + |u - centre|² in unit coordinates: a criterion whose minimum is at ``centre``."""
    return 1.0 + np.sum((np.atleast_2d(u) - np.array(centre)) ** 2, axis=1)


@pytest.fixture(scope="module")
def surfaces():
    x = grid(6)
    u = to_unit(x)
    return (surface.fit(x, analytic(u, (0.2, -0.1, 0.4))), surface.fit(x, analytic(u, (-0.5, 0.3, -0.2))))


def test_the_surfaces_terms_are_the_products_of_their_variables():
    # the design matrix against its definition, term by term (math.prod: left to right, from 1)
    import math

    u = np.random.default_rng(3).uniform(-1, 1, (50, 3))
    terms = surface._terms(4)
    expected = np.array([[math.prod(row[v] for v in t) for t in terms] for row in u])
    np.testing.assert_array_equal(surface._matrix(u, terms), expected)
    np.testing.assert_array_equal(surface._matrix(u[7], terms), expected[7:8])  # one point, as the objective asks


def test_a_polynomial_surface_recovers_a_cubic_exactly():
    x = grid(5)
    u = to_unit(x)
    y = 2 + u[:, 0] - 3 * u[:, 1] * u[:, 2] + 0.5 * u[:, 0] ** 3 + u[:, 1] ** 2 * u[:, 2]
    s = surface.fit(x, y, degrees=(2, 3))
    assert s.degree == 3 and s.quality["r2"] == pytest.approx(1.0, abs=1e-12)
    probe = from_unit(np.array([[0.13, -0.71, 0.44]]))
    pu = to_unit(probe)[0]
    assert s(probe)[0] == pytest.approx(2 + pu[0] - 3 * pu[1] * pu[2] + 0.5 * pu[0] ** 3 + pu[1] ** 2 * pu[2])


def test_linear_scaling_of_eqs_24_25():
    sc = obj.Scaling(1.0, 3.0, 0.05, 0.10)
    assert sc.u1(1.0) == 1.0 and sc.u1(3.0) == 0.0 and sc.u1(2.0) == 0.5
    assert sc.u2(0.05) == 1.0 and sc.u2(0.10) == 0.0


def test_the_objective_at_w_1_and_0_minimises_each_criterion_alone(surfaces):
    acc, travel = surfaces
    sc = obj.Scaling.over_domain(acc, travel)
    at_1 = obj.maximise(1.0, acc, travel, sc)
    at_0 = obj.maximise(0.0, acc, travel, sc)
    np.testing.assert_allclose(to_unit(at_1.x), [0.2, -0.1, 0.4], atol=1e-4)
    np.testing.assert_allclose(to_unit(at_0.x), [-0.5, 0.3, -0.2], atol=1e-4)
    assert at_1.distinct == 1 and at_1.active_bounds == ()


def test_maximum_compromise_equalises_the_scaled_criteria(surfaces):
    acc, travel = surfaces
    sc = obj.Scaling.over_domain(acc, travel)
    best = obj.maximum_compromise(acc, travel, sc)
    assert sc.u1(best.f1) == pytest.approx(sc.u2(best.f2), abs=2e-3)
    # and it is the lowest best value over w
    assert all(best.value <= obj.maximise(w, acc, travel, sc).value + 1e-9 for w in (0.2, 0.4, 0.6, 0.8))


def test_a_travel_limit_is_respected(surfaces):
    acc, travel = surfaces
    sc = obj.Scaling.over_domain(acc, travel)
    free = obj.maximise(1.0, acc, travel, sc)
    limit = 0.5 * (free.f2 + sc.f2_min)  # tighter than where the acceleration alone would go
    held = obj.maximise(1.0, acc, travel, sc, cons=obj.Constraints(travel_limit=limit))
    assert held.f2 <= limit + 1e-8 and held.f1 > free.f1


def test_a_travel_limit_the_surface_never_reaches_is_left_out_of_the_search(surfaces):
    """A limit above the travel surface's largest value cannot bind: the search drops it (and finds
    the free optimum); one the surface reaches stays."""
    from pipeline.optimise import binding

    acc, travel = surfaces
    sc = obj.Scaling.over_domain(acc, travel)
    loose = obj.Constraints(travel_limit=sc.f2_max * 1.02)
    assert binding(loose, sc).travel_limit is None
    assert obj.maximise(1.0, acc, travel, sc, cons=loose).x == pytest.approx(obj.maximise(1.0, acc, travel, sc).x,
                                                                              abs=1e-6)
    tight = obj.Constraints(travel_limit=sc.f2_max * 0.995)  # within the 1 % margin: kept
    assert binding(tight, sc) == tight


def test_exposure_limit_from_the_directive():
    # A(8) = a_w √(T/8 h) = 1.15 m/s² for T = 2 h allows a_w = 2.3 m/s²
    assert obj.Constraints(exposure_hours=2.0).a_w_limit() == pytest.approx(2.3)


def test_pareto_filter_on_a_hand_made_set():
    f = np.array([[1.0, 5.0], [2.0, 3.0], [3.0, 3.5], [4.0, 1.0], [2.5, 2.9], [5.0, 5.0]])
    # (3, 3.5) is dominated by (2, 3), (5, 5) by all; (2, 3) and (2.5, 2.9) each win in one criterion
    assert pareto.non_dominated(f).tolist() == [True, True, False, True, True, False]
    # (3, 3.5) against (2.5, 2.9): worse by 20 % and 20.7 %; the nearest front point in that sense
    assert pareto.excess(np.array([[3.0, 3.5]]), f[pareto.non_dominated(f)])[0] == pytest.approx(0.6 / 2.9)


def test_table2_gains_as_the_issue_states():
    seat_conv, _, seat_mod, *_ = PAPER["EM3"]
    assert gain(seat_conv, seat_mod) == pytest.approx(18.8, abs=0.05)  # the paper prints 9 %


def test_make_optimise_small_writes_every_output(tmp_path):
    out = tmp_path / "opt"
    done = run_pipeline("optimise", "--grid", "3", "--duration", "20", "--serial", "--parameters", "appendix-a",
                        "--out", out, timeout=600)
    assert done.returncode == 0, done.stderr
    designs = pd.read_csv(out / "designs.csv")
    assert len(designs) == 27 and designs["pareto"].any()
    assert np.all((designs["V_add"] >= BOUNDS[0, 0] - 1e-12) & (designs["V_add"] <= BOUNDS[0, 1] + 1e-12))
    p = seat.load(out / "optimum.toml")
    assert p.reservoir and BOUNDS[2, 0] <= p.delta_d <= BOUNDS[2, 1]
    assert tomllib.loads((out / "optimum.toml").read_text())["seat"]["reservoir"] is True
    table = pd.read_csv(out / "table2.csv")
    assert table["excitation"].tolist() == ["WNP", "EM3", "EM6"]
    for name in ("report.md", "poly_optimal.csv", "figures/fig9_characteristics.png", "figures/fig11_poly_optimal.png",
                 "figures/fig12_contours.png", "figures/fig13_spectra.png"):
        assert (out / name).stat().st_size > 0, name
    # the optimum to 4 significant digits (an active bound is 1.5 L, not 0.0014999999999999998 m³), traced
    text = (out / "optimum.toml").read_text()
    table = tomllib.loads(text)
    for name in ("V_add", "C", "delta_d"):
        digits = repr(table["parameters"][name]).split("e")[0].replace(".", "").replace("-", "").strip("0")
        assert len(digits) <= 4, (name, table["parameters"][name])
    prov = table["provenance"]
    assert prov["package"].startswith("seat-rig ") and prov["date"].endswith("Z") and "optimise" in prov["command"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["schema"] == "seat-rig/optimisation/1" and len(summary["figures"]) == 7  # Figs. 9-14, LQ limit
    limits = {r["excitation"]: r for r in summary["lq_limit"]}
    assert set(limits) == {"WNP", "EM3"} and (out / "lq_limit.csv").stat().st_size > 0
    for r in limits.values():  # the limit lies below the passive seats, and the optimum takes part of the way
        assert r["seat_lq"] < r["seat_optimum"] < r["seat_conventional"] and 0 < r["share"] < 1, r
    assert [v["name"] for v in summary["optimum"]] == ["V_add", "C", "delta_d"]
    assert all((out / f["file"]).is_file() and (out / f["file"]).with_suffix(".svg").is_file()
               for f in summary["figures"])
    assert "no validation beside" in done.stdout  # report.html is the validation's, extended here
    bad = run_pipeline("optimise", "--grid", "2", "--out", tmp_path / "x")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "--grid" in bad.stderr


def _optimise_in(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    """``python -m pipeline optimise`` run from ``folder``, as a user in another working copy."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "pipeline", "optimise", "--grid", "3", "--duration", "20",
                           "--serial", "--no-figures", *args], cwd=folder, env=env, capture_output=True, text=True,
                          timeout=600, check=False)


def test_optimise_takes_the_identified_seat_then_appendix_a_with_a_note(tmp_path, monkeypatch, capsys):
    """Issue 16 item 7: out/identification's seat by default, Appendix A (with a note) without one;
    the paper's 120 mm travel constraint on unless switched off; WNP as Table 1 implies it."""
    alone = _optimise_in(tmp_path)
    assert alone.returncode == 0, alone.stderr
    assert "no identified seat" in alone.stderr and "appendix-a" in alone.stderr
    report = (tmp_path / "out/optimisation/report.md").read_text(encoding="utf-8")
    assert "travel ≤ 120 mm" in report and "paper-fit" in report
    # an identified seat (here: Appendix A with a larger effective area, a seat the paper never had)
    ident = tmp_path / "out/identification"
    ident.mkdir(parents=True)
    seat.save(seat.modified().replace(A_ef=7.6e-3, name="identified"), ident / "parameters.toml")
    found = _optimise_in(tmp_path, "--no-travel-limit", "--wnp", "flat", "--out", "out/opt2")
    assert found.returncode == 0, found.stderr
    assert "no identified seat" not in found.stderr
    opt = seat.load(tmp_path / "out/opt2/optimum.toml")
    assert opt.A_ef == pytest.approx(7.6e-3)  # the identified seat was optimised, not Appendix A
    report = (tmp_path / "out/opt2/report.md").read_text(encoding="utf-8")
    assert "Constraints on" not in report and "(flat," in report
    # make validate's refinement of that identification, written after it, is the seat taken; one
    # older than the identification refines another and is passed over (the choice itself, which
    # the runs above have shown to be the seat optimised)
    from pipeline.cli import _identified_seat

    validated = tmp_path / "out/validation/parameters_refined.toml"
    validated.parent.mkdir(parents=True)
    seat.save(seat.modified().replace(A_ef=7.6e-3, m_sh=3.0, name="refined"), validated)
    monkeypatch.chdir(tmp_path)
    assert _identified_seat() == Path("out/validation/parameters_refined.toml")
    assert "optimising the validated seat" in capsys.readouterr().err
    os.utime(validated, (1.0, 1.0))  # older than the identification
    assert _identified_seat() == Path("out/identification/parameters.toml")
    assert "optimising the identified seat" in capsys.readouterr().err
    # a seat without a reservoir has nothing to optimise: one line, exit 2
    seat.save(seat.conventional(), ident / "parameters.toml", overwrite=True)
    bad = _optimise_in(tmp_path, "--out", "out/opt3")
    errors = [line for line in bad.stderr.splitlines() if not line.startswith("note: ")]
    assert bad.returncode == 2 and len(errors) == 1 and "no reservoir" in errors[0], bad.stderr


def test_an_existing_cluster_is_reached_by_its_address(monkeypatch):
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as running:
        monkeypatch.setenv(cluster.SCHEDULER_ENV, running.scheduler_address)
        client = cluster.connect()  # no address given: DASK_SCHEDULER_ADDRESS
        try:
            assert client.scheduler.address == running.scheduler_address
            acc = excitation.synthesise("WNP", 20.0, 1000.0, 4)
            designs = grid(2)[:3]
            np.testing.assert_array_equal(sweep.on_cluster(designs, seat.modified(), acc, 1000.0, 100.0, client),
                                          sweep.serial(designs, seat.modified(), acc, 1000.0, 100.0))
        finally:
            client.close()
