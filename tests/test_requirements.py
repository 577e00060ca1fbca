"""Design requirements: parsing (numbers, units, operators, malformed ones) and evaluation."""

from __future__ import annotations

import json

import pytest
from conftest import udrill

from ultradrill_cli import paper
from ultradrill_cli.requirements import (
    ALSO_HOLDS,
    OPERATORS,
    SOLVER_FIGURES,
    Requirement,
    RequirementError,
    evaluate,
    parse,
    solvers_needed,
    unit_of,
)


@pytest.mark.parametrize("text, figure, op, value, unit", [
    ("resonance_hz >= 15500", "resonance_hz", ">=", 15500.0, "Hz"),
    ("min_impedance_ohm < 30", "min_impedance_ohm", "<", 30.0, "ohm"),
    ("stem_impact_frequency_hz > 500", "stem_impact_frequency_hz", ">", 500.0, "Hz"),
    ("mass_kg <= 0.45", "mass_kg", "<=", 0.45, "kg"),
    ("rate_mm_min > 0.1", "rate_mm_min", ">", 0.1, "mm/min"),
    ("tip_amplitude_m >= 20 um", "tip_amplitude_m", ">=", 20e-6, "m"),
    ("resonance_hz>=15.5 kHz", "resonance_hz", ">=", 15500.0, "Hz"),
    ("mass_kg <= 450 g", "mass_kg", "<=", 0.45, "kg"),
    ("rate_mm_min > 6 mm/hour", "rate_mm_min", ">", 0.1, "mm/min"),
    ("impulse_per_stem_impact_n_s > 10 mN*s", "impulse_per_stem_impact_n_s", ">", 0.01, "N*s"),
    ("energy_per_stem_impact_j >= 5 mJ", "energy_per_stem_impact_j", ">=", 0.005, "J"),
    ("electrical_power_w < 15 W", "electrical_power_w", "<", 15.0, "W"),
    ("drive_voltage_v <= 0.2 kV", "drive_voltage_v", "<=", 200.0, "V"),
    ("contact_stiffness_n_m > 1e6 N/mm", "contact_stiffness_n_m", ">", 1e9, "N/m"),
    ("clamped_capacitance_f < 5 nF", "clamped_capacitance_f", "<", 5e-9, "F"),
    ("ring_crack_force_n > 0.1 kN", "ring_crack_force_n", ">", 100.0, "N"),
    ("first_event_time_s < 2 ms", "first_event_time_s", "<", 0.002, "s"),
    ("k_eff > 0.1", "k_eff", ">", 0.1, ""),
    ("q_m >= 1e3", "q_m", ">=", 1000.0, ""),  # q_m ends in _m but is a pure number
    ("horn_gain > 50 percent", "horn_gain", ">", 0.5, ""),
    ("  nodal_plane_m<60mm ", "nodal_plane_m", "<", 0.06, "m"),
])
def test_parse(text, figure, op, value, unit):
    r = parse(text)
    assert (r.figure, r.op, r.unit) == (figure, op, unit)
    assert r.value == pytest.approx(value, rel=1e-12)
    assert r.text == text.strip()


@pytest.mark.parametrize("op", sorted(OPERATORS))
@pytest.mark.parametrize("x, limit", [(1.0, 2.0), (2.0, 2.0), (3.0, 2.0)])
def test_every_operator(op, x, limit):
    expected = {"<": x < limit, "<=": x <= limit, ">": x > limit, ">=": x >= limit}[op]
    (out,) = evaluate([parse(f"resonance_hz {op} {limit}")], {"resonance_hz": x})
    assert out.passed is expected and out.value == x


@pytest.mark.parametrize("text, what", [
    ("resonance_hz 15500", "no comparison operator"),
    ("resonance_hz", "no comparison operator"),
    ("", "empty"),
    ("resonance_hz = 15500", "operator '=' is not one of"),
    ("resonance_hz == 15500", "operator '==' is not one of"),
    ("resonance_hz => 15500", "operator '=>' is not one of"),
    ("resonance_hz != 15500", "operator '!=' is not one of"),
    ("resonance_hz >> 15500", "operator '>>' is not one of"),
    ("resonance_hz >=", "no value"),
    ("resonance_hz >= fifteen", "not a number or a quantity"),
    ("resonance_hz >= 1.5.5", "not a number or a quantity"),
    ("resonance_hz >= nan", "not a finite number"),
    ("resonance_hz >= 15 mm", "not in Hz"),
    ("tip_amplitude_m >= 20 N", "not in m"),
    ("k_eff > 3 m", "not a number"),
    ("rate_mm_min > 1 m", "not in mm/min"),
    ("resonace_hz >= 15500", "unknown figure 'resonace_hz'"),
    (">= 15500", "does not start with a figure name"),
    (42, "not a string"),
])
def test_malformed_requirements_are_named(text, what):
    with pytest.raises(RequirementError) as info:
        parse(text)
    msg = str(info.value)
    assert what in msg
    assert repr(text) in msg  # names the requirement
    assert "FIGURE OP VALUE" in msg  # and the expected form


def test_evaluate_pass_fail_and_missing():
    figures = {"resonance_hz": 16140.0, "mass_kg": 0.401, "stem_impact_frequency_hz": None,
               "mode": "rock"}
    out = evaluate(["resonance_hz >= 15500", "mass_kg <= 0.4", "rate_mm_min > 0.1",
                    "stem_impact_frequency_hz > 500", "tip_amplitude_m >= 20 um"], figures)
    assert [o.passed for o in out] == [True, False, False, False, False]
    assert out[0].value == 16140.0 and "satisfies" in out[0].message
    assert out[1].value == 0.401 and "violates" in out[1].message
    assert out[2].value is None and "rate_mm_min" in out[2].message and "missing" in out[2].message
    assert "stem_impact_frequency_hz" in out[3].message and "None" in out[3].message
    assert "tip_amplitude_m" in out[4].message
    json.dumps([o.as_dict() for o in out])


def test_evaluate_converts_units_before_comparing():
    (o,) = evaluate([parse("tip_amplitude_m >= 20 um")], {"tip_amplitude_m": 2.2e-5})
    assert o.passed
    (o,) = evaluate([parse("tip_amplitude_m >= 25 um")], {"tip_amplitude_m": 2.2e-5})
    assert not o.passed


def test_solvers_needed():
    reqs = [parse(t) for t in ["resonance_hz >= 15500", "min_impedance_ohm < 30",
                               "mass_kg <= 0.45"]]
    assert solvers_needed(reqs) == {"impedance"}
    assert solvers_needed(["stem_impact_frequency_hz > 500", "resonance_hz > 1"]) == {
        "impact", "impedance"}
    assert solvers_needed(["rate_mm_min > 0.1"]) == {"drill"}
    assert solvers_needed(["peak_force_n < 100", "penetration_per_blow_m > 1 um",
                           "energy_absorbed_j > 0"]) == {"contact"}
    assert solvers_needed([]) == set()


def test_requirement_is_frozen_and_printable():
    r = parse("resonance_hz >= 15500")
    assert isinstance(r, Requirement) and str(r) == "resonance_hz >= 15500"
    with pytest.raises(AttributeError):
        r.value = 1.0


@pytest.mark.parametrize("command, solver", [("impedance", "impedance"), ("impact", "impact"),
                                             ("contact", "contact")])
def test_figure_tables_match_the_solvers_json(command, solver):
    # meta-test: every numeric figure a solver prints is known to the requirements, and to
    # that solver; every listed figure is printed
    args = [command, "--json", "--no-save"]
    args += {"impedance": ["--points", "201"], "impact": ["--duration", "0.005"],
             "contact": ["--set", "simulation.contact.grid=[11,11]"]}[command]
    out = udrill(*args)
    summary = json.loads(out.stdout)
    numeric = {k for k, v in summary.items() if k != "output_file"
               and not isinstance(v, (str, list, bool, dict))}
    assert numeric == set(SOLVER_FIGURES[solver]) | set(ALSO_HOLDS.get(solver, ()))
    # the paper's values are not figures: their own block, none of them nameable
    assert summary["paper"] == paper.block(solver)
    for name in summary["paper"]:
        with pytest.raises(RequirementError, match="only computed figures"):
            parse(f"paper.{name} > 0")
    for name in numeric - set(ALSO_HOLDS.get(solver, ())):
        r = parse(f"{name} > 0")
        assert r.solver == solver


@pytest.mark.parametrize("figure, unit", [
    ("resonance_hz", "Hz"), ("tip_amplitude_m", "m"), ("mass_kg", "kg"), ("power_to_stem_w", "W"),
    ("drive_voltage_v", "V"), ("min_impedance_ohm", "ohm"), ("simulated_time_s", "s"),
    ("peak_force_n", "N"), ("energy_absorbed_j", "J"), ("impulse_per_stem_impact_n_s", "N*s"),
    ("rate_mm_min", "mm/min"), ("contact_stiffness_n_m", "N/m"), ("clamped_capacitance_f", "F"),
    ("q_m", ""), ("k_eff", ""), ("force_balance_error", ""),
])
def test_unit_from_name(figure, unit):
    assert unit_of(figure) == unit


def test_drill_figures_are_known_to_the_requirements():
    # every figure listed for the drill is in its JSON and resolves to it; figures it shares
    # with the impedance or impact solver (electrical_power_w, ...) resolve to those
    from ultradrill_cli.requirements import ELASTIC_ONLY

    def numeric(*sets):
        out = udrill("drill", "--json", "--no-save", *[a for x in sets for a in ("--set", x)])
        summary = json.loads(out.stdout)
        return {k for k, v in summary.items() if isinstance(v, (int, float))
                and not isinstance(v, bool)}

    rigid = numeric()
    assert set(SOLVER_FIGURES["drill"]) - ELASTIC_ONLY <= rigid
    assert not ELASTIC_ONLY & rigid
    # the elastic stem's drill holds them (a short run)
    elastic = numeric("stem.model=elastic", "simulation.drill.duration=0.3 s",
                      "simulation.drill.warmup=0.1 s")
    assert ELASTIC_ONLY <= elastic
    for name in SOLVER_FIGURES["drill"]:
        assert parse(f"{name} > 0").solver == "drill"


@pytest.mark.parametrize("text, dotted, instead", [
    ("paper.power_w <= 20", "paper.power_w", "electrical_power_w"),
    ("paper_power_w <= 20 W", "paper.power_w", "power_at_configured_voltage_w"),
    ("paper_resonance_hz > 16 kHz", "paper.resonance_hz", "resonance_hz"),
    ("paper_min_impedance_ohm < 30", "paper.min_impedance_ohm", "min_impedance_ohm"),
    ("paper_mass_kg<0.5", "paper.mass_kg", "mass_kg"),
    ("measured_rate_mm_min > 0.1", "measured_rate_mm_min", "rate_mm_min"),
    ("paper.rates_mm_min > 0.1", "paper.rates_mm_min", "rate_mm_min"),
])
def test_a_requirement_naming_a_paper_value_is_refused(text, dotted, instead):
    with pytest.raises(RequirementError) as info:
        parse(text)
    msg = str(info.value)
    assert repr(text.strip()) in msg or repr(text) in msg
    assert dotted in msg and "not a computed figure" in msg and instead in msg


def test_paper_values_are_not_in_the_figure_tables():
    for names in SOLVER_FIGURES.values():
        assert not [n for n in names if n.startswith("paper") or n.startswith("measured_")]


def test_check_and_tune_refuse_a_paper_value_with_exit_2(tmp_path):
    p = tmp_path / "req.yaml"
    p.write_text('extends: prototype\nrequirements:\n  - "paper.power_w <= 20"\n')
    r = udrill("check", p)
    assert r.returncode == 2 and not r.stdout
    err = " ".join(r.stderr.split())
    assert "paper.power_w" in err and "electrical_power_w" in err
    r = udrill("tune", "--param", "voltage=1:200", "--target", "paper_resonance_hz=16140",
               "--out", tmp_path / "t.h5")
    assert r.returncode == 2 and not (tmp_path / "t.h5").exists()
    err = " ".join(r.stderr.split())
    assert "paper.resonance_hz" in err and "name the computed figure resonance_hz" in err


def test_an_elastic_stems_figure_on_the_rigid_stem_fails_saying_so():
    from ultradrill_cli.requirements import evaluate

    (out,) = evaluate(["stem_damping_power_w <= 5 W"], {"rate_mm_min": 1.0})
    assert not out.passed and "stem.model elastic" in out.message
