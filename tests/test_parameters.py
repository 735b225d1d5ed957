"""Parameter sets: Appendix A as shipped, named seats, TOML round trip, units, refusals."""

from __future__ import annotations

import math

import pytest

import seat
from seat.parameters import NUMERIC, appendix_a, dumps

# Appendix A of the paper, as printed (SI), typed in again here from the paper's text.
PAPER_APPENDIX_A = {
    "A_add": 0.1, "A_as": 0.1, "A_ef": 7.164e-3, "b": 0.5, "C": 1.322e-8, "d1": 5.96e3,
    "d2": 24.34e3, "d3": 237.8e3, "d_d": 0.061, "d_u": 0.207, "g": 9.81, "h0": 0.042,
    "k_d1": 6.38e3, "k_d3": 818e6, "k_ff": 215e3, "k_u1": 63.9e3, "k_u3": 583e6, "m": 100.0,
    "m_s": 7.0, "p0": 1e5, "R": 287.0, "T_norm": 293.0, "T_w": 293.0, "V_add": 1.322e-3,
    "alpha_add": 25.0, "alpha_as": 25.0, "beta": 2e3, "gamma": 2e3, "delta_as": 2.88,
    "delta_d": 3.1286, "kappa": 1.4, "rho_norm": 1.293,
}


def test_appendix_a_as_printed():
    values = appendix_a()
    assert set(values) == set(PAPER_APPENDIX_A)
    for name, printed in PAPER_APPENDIX_A.items():
        assert values[name] == pytest.approx(printed, rel=1e-12), name


def test_named_seats_follow_design_choices():
    conv, mod = seat.conventional(), seat.modified()
    assert not conv.reservoir and mod.reservoir
    # DESIGN §Physics 7: Appendix A for both, δ_d included
    for p in (conv, mod):
        assert p.delta_d == 3.1286 and p.V_add == 1.322e-3 and p.C == 1.322e-8
    opt = seat.named("section5_optimum")
    assert opt.reservoir
    assert opt.V_add == pytest.approx(1.5e-3) and opt.C == pytest.approx(1.32e-8)
    assert opt.delta_d == 3.13


def test_friction_saturation_and_static_pressure():
    p = seat.conventional()
    assert p.friction_saturation == pytest.approx(53.75)  # 215e3 / (2e3 + 2e3), DESIGN §Physics 3
    # eq. 3 at rest: A_ef (p - p0)/δ_as = (m + m_s) g
    assert seat.static_pressure(p, 100.0) == pytest.approx(1e5 + 107 * 9.81 * 2.88 / 7.164e-3)


def test_toml_round_trip_is_exact(tmp_path):
    for p in (seat.conventional(), seat.modified()):
        path = seat.save(p, tmp_path / f"{p.name}.toml")
        assert seat.load(path) == p


def test_save_refuses_to_overwrite(tmp_path):
    path = seat.save(seat.conventional(), tmp_path / "p.toml")
    with pytest.raises(seat.ParameterError, match="exists already"):
        seat.save(seat.modified(), path)
    assert seat.load(path).name == "conventional"
    seat.save(seat.modified(), path, overwrite=True)
    assert seat.load(path).name == "modified"


def test_display_units_converted_once(tmp_path):
    path = tmp_path / "user.toml"
    path.write_text('[seat]\nbase = "modified"\nname = "mine"\n[parameters]\n'
                    'V_add = { value = 1.5, unit = "L" }\n'
                    'C = { value = 1.32, unit = "L/(s·bar)" }\n'
                    'd_d = { value = 61, unit = "mm" }\n'
                    'p0 = { value = 1.01325, unit = "bar" }\n', encoding="utf-8")
    p = seat.load(path)
    assert p.V_add == pytest.approx(1.5e-3, rel=1e-15)
    assert p.C == pytest.approx(1.32e-8, rel=1e-15)  # 1 L/(s·bar) = 1e-8 m³/(s·Pa)
    assert p.d_d == pytest.approx(0.061)
    assert p.p0 == pytest.approx(101325.0)
    assert p.reservoir and p.name == "mine"
    # saved in SI, read back the same
    assert seat.load(seat.save(p, tmp_path / "again.toml")) == p


@pytest.mark.parametrize(
    ("changes", "names"),
    [
        ({"m": -1.0}, "parameter m"),
        ({"m_s": -7.0}, "parameter m_s"),
        ({"A_ef": 0.0}, "parameter A_ef"),
        ({"d_d": 0.3}, "parameter d_d"),
        ({"d_d": 0.207}, "parameter d_d"),
        ({"b": 0.0}, "parameter b"),
        ({"b": 1.0}, "parameter b"),
        ({"beta": -2e3, "gamma": 1e3}, "parameter beta"),
        ({"beta": -2e3, "gamma": 2e3}, "parameter beta"),
        ({"d2": 2 * math.sqrt(5.96e3 * 237.8e3)}, "parameter d2"),
        ({"d2": 1e6}, "parameter d2"),
        ({"kappa": 1.0}, "parameter kappa"),
        ({"C": float("nan")}, "parameter C"),
        ({"k_ff": float("inf")}, "parameter k_ff"),
        ({"r_lam": 0.4}, "parameter r_lam"),
        ({"V_add": 0.0}, "parameter V_add"),
    ],
)
def test_bad_values_refused_naming_the_parameter(changes, names):
    with pytest.raises(seat.ParameterError, match=names) as info:
        seat.conventional().replace(**changes)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(("name", "value", "why"), [
    # issue 13: accepted before, and what a unit slip makes of them
    ("V_add", 1e305, "beyond any working-machine seat's (100 x Appendix A's 0.001322): a unit slip?"),
    ("V_add", 1.322, "beyond any working-machine seat's"),  # L given as m^3
    ("k_d3", 8.18e11, "beyond any working-machine seat's"),  # N/mm^3 read as N/m^3 would be 1e9 x
    ("gamma", 5e5, "beyond any working-machine seat's"),
    ("d1", 6e7, "beyond any working-machine seat's"),  # N s/mm read as N s/m would be 1000 x
    ("m", 1e300, "outside [0, 500] (a seat's load: ISO 7096 tests 50-120 kg; at most 500 kg)"),
    ("m", 100e3, "outside [0, 500]"),  # g read as kg
    ("g", 981.0, "outside [9.7, 9.9] (gravity at the Earth's surface"),  # cm/s^2
    ("p0", 1.0, "outside [50000, 200000]"),  # bar as Pa
    ("kappa", 1.8, "outside [1, 1.66667]"),
    ("T_w", 20.0, "outside [200, 400]"),  # degC as K
    ("d_u", 207.0, "outside [0, 1] (seat travel, under 1 m)"),  # mm as m
    ("delta_as", 288.0, "outside [0, 20]"),
])
def test_implausible_values_refused_naming_the_parameter_and_the_range(tmp_path, name, value, why):
    with pytest.raises(seat.ParameterError) as info:
        seat.modified().replace(**{name: value})
    assert str(info.value).startswith(f"parameter {name}: ") and why in str(info.value), str(info.value)


def test_params_check_refuses_implausible_files_in_one_line_each(tmp_path):
    """The command a lab runs on its own parameter file: exit 2, one line per bad file naming it."""
    from tests.conftest import run_pipeline

    files = []
    for name, value in (("V_add", "1e305"), ("m", "1e300")):
        path = tmp_path / f"{name}.toml"
        path.write_text(f'[seat]\nbase = "modified"\n[parameters]\n{name} = {value}\n', encoding="utf-8")
        files.append(path)
    res = run_pipeline("params", "check", *files)
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 2 and "Traceback" not in res.stderr
    assert all(str(f) in line and f"parameter {f.stem}:" in line for f, line in zip(files, lines, strict=True))


def test_linear_damper_is_accepted():
    # d2 = d3 = 0 with d1 > 0 dissipates at every velocity, although d2² = 4·d1·d3 = 0
    assert seat.conventional().replace(d2=0.0, d3=0.0).d1 == 5.96e3


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('[parameters]\nA_ef = 1\n', "parameter delta_as: missing"),
        ('[seat]\nbase = "conventional"\n[parameters]\nA_eff = 1.0\n', "unknown parameter 'A_eff'"),
        ('[seat]\nbase = "conventional"\n[parameters]\nV_add = { value = 1.5, unit = "gallon" }\n',
         "parameter V_add: unknown unit 'gallon'"),
        ('[seat]\nbase = "conventional"\n[parameters]\nV_add = { value = 1.5, unit = "bar" }\n',
         "parameter V_add: unit 'bar' is not a unit of m^3"),
        ('[seat]\nbase = "conventional"\n[parameters]\nm = "heavy"\n', "parameter m: must be a number"),
        ('[seat]\nbase = "nosuchseat"\n', "unknown seat 'nosuchseat'"),
        ('[seat]\nbase = "conventional"\nreservoir = "yes"\n', "reservoir must be true or false"),
        ('[seat\n', "not valid TOML"),
        # issue 13's tracebacks: sections that are not tables, a number too large for a float
        ("seat = 5\n", "seat must be a table ([seat]), not int 5"),
        ("seat = [1, 2]\n", "seat must be a table ([seat]), not list [1, 2]"),
        ("parameters = 1\n", "parameters must be a table ([parameters]), not int 1"),
        ('[seat]\nbase = "conventional"\n[parameters]\nm = ' + "9" * 400 + "\n",
         "parameter m: 99999999999999999999... is too large for a number"),
    ],
)
def test_bad_files_refused_in_one_line(tmp_path, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(body, encoding="utf-8")
    with pytest.raises(seat.ParameterError) as info:
        seat.load(path)
    assert message in str(info.value)
    assert str(info.value).startswith(str(path))
    assert "\n" not in str(info.value)


def test_every_numeric_parameter_has_a_unit():
    assert "reservoir" not in NUMERIC
    text = dumps(seat.modified())
    for name in NUMERIC:
        assert f"\n{name} = " in text


def test_a_full_file_without_base_takes_r_lam_from_the_model_defaults(tmp_path):
    text = "\n".join(line for line in dumps(seat.modified()).splitlines() if not line.startswith("r_lam"))
    path = tmp_path / "full.toml"
    path.write_text(text + "\n", encoding="utf-8")
    p = seat.load(path)
    assert p.r_lam == 0.999 and p == seat.modified()


def test_bouc_wen_labels_are_declared_and_never_misread(tmp_path):
    """A file with beta != gamma must say whose labels it uses; the standard form's are swapped
    into the paper's (DESIGN §Physics 3: the standard β_s is the paper's γ, γ_s its β)."""
    p = seat.modified().replace(beta=2500.0, gamma=1500.0)
    saved = seat.save(p, tmp_path / "p.toml")
    text = saved.read_text()
    assert 'bouc_wen = "paper"' in text and "# beta, gamma in the paper's labels:" in text
    assert seat.load(saved) == p
    head = '[seat]\nname = "x"\nbase = "modified"\n'
    (tmp_path / "undeclared.toml").write_text(head + "[parameters]\nbeta = 2500.0\ngamma = 1500.0\n")
    with pytest.raises(seat.ParameterError, match="does not say which Bouc-Wen labels"):
        seat.load(tmp_path / "undeclared.toml")
    standard = head + 'bouc_wen = "standard"\n[parameters]\nbeta = 1500.0\ngamma = 2500.0\n'
    (tmp_path / "standard.toml").write_text(standard)
    q = seat.load(tmp_path / "standard.toml")
    assert (q.beta, q.gamma) == (2500.0, 1500.0)
    (tmp_path / "equal.toml").write_text(head + "[parameters]\nbeta = 2100.0\ngamma = 2100.0\n")
    assert seat.load(tmp_path / "equal.toml").beta == 2100.0  # equal values cannot be misread
    (tmp_path / "bad.toml").write_text(head + 'bouc_wen = "wen"\n')
    with pytest.raises(seat.ParameterError, match=r'bouc_wen = .wen.: write "paper" or "standard"'):
        seat.load(tmp_path / "bad.toml")


def test_a_seat_name_with_quotes_and_backslashes_round_trips_through_every_writer(tmp_path):
    """Issue 15 item 5: the parameter file (seat.dumps), the identification's file and the
    validation's refined file write strings as TOML strings, escaped."""
    import tomllib

    from pipeline.identify import parameters_toml
    from seat.parameters import dumps

    name = 'seat "42" C:\\lab\tline\nnext'
    p = seat.modified().replace(name=name)
    path = tmp_path / "p.toml"
    path.write_text(dumps(p), encoding="utf-8")
    assert seat.load(path) == p
    identified = tmp_path / "identified.toml"
    identified.write_text(parameters_toml(p, [], stages=[], start=name), encoding="utf-8")
    table = tomllib.loads(identified.read_text(encoding="utf-8"))
    assert table["seat"]["name"] == name
    assert seat.load(identified).name == name


def test_the_hostile_name_round_trips_through_the_refined_and_the_optimum_files_too(tmp_path):
    """The same name (and a DEL, which JSON's escapes leave as it is but TOML refuses) through the
    validation's refined file, the optimisation's optimum.toml with its provenance, and a Markdown
    table: read back, the same text."""
    import tomllib
    from types import SimpleNamespace

    from pipeline import provenance
    from pipeline.identify import parameters_toml
    from pipeline.optimise import optimum_toml
    from pipeline.rounding import md_table
    from pipeline.validate import refined_toml

    name = 'seat "42" C:\\lab\x7f|x'
    p = seat.modified().replace(name=name)
    component = tmp_path / "identified.toml"
    component.write_text(parameters_toml(p, [], stages=[], start=name), encoding="utf-8")
    prior = SimpleNamespace(value=0.0, source=name, sigma=3.5)
    r = SimpleNamespace(chosen=["m_sh"], refined=p.replace(m_sh=4.0), stderr={"m_sh": 0.003}, priors={"m_sh": prior},
                        training=[tmp_path / f"{name}.mcap"])
    refined = tmp_path / "refined.toml"
    refined.write_text(refined_toml(r, component), encoding="utf-8")
    assert seat.load(refined) == p.replace(m_sh=4.0)
    f = tmp_path / "in.toml"
    f.write_text("x")
    made = provenance.collect([f], ["python -m pipeline", "optimise", "--parameters", name])
    o = SimpleNamespace(compromise=SimpleNamespace(w=0.42), optimum=p)
    optimum = tmp_path / "optimum.toml"
    optimum.write_text(optimum_toml(o, made), encoding="utf-8")
    assert seat.load(optimum) == p
    assert tomllib.loads(optimum.read_text(encoding="utf-8"))["provenance"]["command"] == made.command
    row = md_table(["seat"], [[name]])[2]
    assert row == '| seat "42" C:\\\\lab\x7f\\|x |'
