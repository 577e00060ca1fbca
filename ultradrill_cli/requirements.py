"""Design requirements: ``"FIGURE OP VALUE"`` strings checked against summary figures.

A requirement names one JSON summary figure of a solver (``resonance_hz``, ``rate_mm_min``),
an operator (``<``, ``<=``, ``>``, ``>=``) and a value: a number in the figure's unit, or a
quantity with units (``"tip_amplitude_m >= 20 um"``) converted with pint to the unit that the
figure's name carries (``_hz`` Hz, ``_m`` m, ``_n_s`` N s, ...). Nothing here runs a solver:
``solvers_needed`` says which ones the requirements need, the caller runs them and passes the
merged summaries to ``evaluate``.

Requirements name computed figures only. A name that points at one of the paper's values
(``paper.power_w``, the summaries' ``paper`` block; the older ``paper_power_w``; the drill's
per-rock ``measured_rate_mm_min``) is refused with a message saying what it is and which
computed figure to name instead (``paper.refusal``).
"""

from __future__ import annotations

import math
import operator
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

#: summary figures of each solver (the JSON of ``udrill CMD --json``), numeric ones only
SOLVER_FIGURES: dict[str, tuple[str, ...]] = {
    "impedance": (
        "resonance_hz", "antiresonance_hz", "series_resonance_hz", "min_impedance_ohm",
        "max_impedance_ohm", "k_eff", "q_m", "drive_frequency_hz", "drive_voltage_v",
        "tip_velocity_per_volt_m_s_v", "tip_displacement_per_volt_m_v", "tip_amplitude_m",
        "electrical_power_w", "voltage_for_22um_v", "horn_gain", "nodal_plane_m",
        "clamped_capacitance_f", "length_m", "mass_kg", "bvd_c0_f", "bvd_r1_ohm", "bvd_l1_h",
        "bvd_c1_f", "force_factor_n_v", "modal_mass_kg", "modal_stiffness_n_m",
        "modal_damping_n_s_m", "peak_stress_pa", "stress_margin",
    ),
    "impact": (
        "status", "horn_amplitude_m", "horn_frequency_hz", "simulated_time_s", "events",
        "stem_impacts", "horn_impacts",
        "zeno_accumulations", "first_event_time_s", "stem_impact_frequency_hz",
        "stem_impact_frequency_std_hz", "impulse_per_stem_impact_n_s",
        "energy_per_stem_impact_j", "power_to_stem_w", "penetration_m", "max_penetration_m",
        "mean_rock_force_n", "expected_rock_force_n", "force_balance_error", "pinches",
        "pinched_time_s", "peak_pinch_force_n", "rock_advance_m", "vibration_power_w",
        "rock_dissipation_power_w", "energy_balance_error",
    ),
    "contact": (
        "radius_m", "pressure_index_n", "contact_stiffness_n_m", "ring_crack_force_n",
        "ring_crack_r_m", "ring_crack_z_m", "crushing_force_n", "peak_force_n",
        "centre_pressure_pa", "peak_mean_pressure_pa", "elastic_displacement_m",
        "penetration_per_blow_m", "peak_penetration_m", "contact_time_s", "energy_in_j",
        "energy_absorbed_j", "energy_returned_j", "rebound_velocity_m_s",
        "peak_tensile_stress_pa", "stem_velocity_m_s", "loading_stiffness_n_m",
        "unloading_stiffness_n_m", "crushing_threshold_n", "depth_after_blows_m",
        "energy_absorbed_in_blows_j", "block_velocity_after_m_s",
        # the same blow on the elastic stem (docs/model.md 5.7.1)
        "elastic_stem_impedance_n_s_m", "elastic_stem_transit_time_s",
        "elastic_stem_peak_force_n", "elastic_stem_contact_time_s", "elastic_stem_energy_in_j",
        "elastic_stem_energy_absorbed_j", "elastic_stem_energy_absorbed_run_j",
        "elastic_stem_permanent_penetration_m", "elastic_stem_energy_radiated_j",
        "elastic_stem_foot_damping_n_s_m", "elastic_stem_rock_contacts",
        "elastic_stem_top_contacts", "elastic_stem_block_velocity_after_m_s",
        "elastic_stem_velocity_after_m_s", "elastic_stem_vibration_energy_j",
        "elastic_stem_energy_balance_error", "elastic_stem_duration_s",
        "elastic_to_rigid_peak_force",
    ),
    "drill": (
        "rate_mm_min", "rate_stderr_mm_min", "log_error",
        "power_at_configured_voltage_w", "load_resistance_n_s_m", "horn_power_w",
        "stem_power_w", "blow_power_w", "fracture_power_w", "impact_loss_power_w",
        "rock_power_w", "rock_returned_power_w", "transducer_loss_w", "transducer_efficiency",
        "free_mass_efficiency", "removal_efficiency", "overall_efficiency",
        "peak_force_per_blow_n", "blow_frequency_hz", "threshold_force_n",
        "removed_per_blow_m", "specific_energy_j_m3", "blows", "blows_above_threshold",
        "counted_time_s",
        # the elastic stem's (missing from the rigid stem's summary): the foot's radiation
        # into the rock and the stem's material damping
        "radiated_power_w", "stem_damping_power_w",
    ),
}

#: figures a solver's summary holds only on the elastic stem (``stem.model: elastic``)
ELASTIC_ONLY: frozenset[str] = frozenset({"radiated_power_w", "stem_damping_power_w"})

#: figures that a solver's summary holds besides its own ones in SOLVER_FIGURES (where another
#: solver comes first in SOLVER_OF): the drill's electrical power is that of the loaded
#: transducer at the drive voltage that holds its horn amplitude, not the free transducer's
ALSO_HOLDS: dict[str, tuple[str, ...]] = {
    "contact": ("blows",),
    "drill": ("drive_voltage_v", "drive_frequency_hz", "electrical_power_w", "horn_amplitude_m",
              "stem_impact_frequency_hz", "stem_impacts", "force_balance_error"),
}


def holds(solver: str, figure: str) -> bool:
    """Whether ``solver``'s summary holds ``figure``."""
    return figure in SOLVER_FIGURES.get(solver, ()) or figure in ALSO_HOLDS.get(solver, ())


#: figure -> solver whose summary holds it (a figure in two summaries: the first solver wins;
#: ``status`` is the impact solver's own figure)
SOLVER_OF: dict[str, str] = {}
for _solver, _names in SOLVER_FIGURES.items():
    for _name in _names:
        SOLVER_OF.setdefault(_name, _solver)

OPERATORS: dict[str, Callable[[float, float], bool]] = {
    "<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
}

FORM = "'FIGURE OP VALUE', OP one of < <= > >=, e.g. 'resonance_hz >= 15.5 kHz'"

# figure names may be dotted (``paper.power_w``) so that such a name gets its own message
_PATTERN = re.compile(r"^\s*(?P<figure>[A-Za-z_][A-Za-z0-9_.]*)\s*(?P<op><=|>=|<|>)\s*"
                      r"(?P<value>\S.*?)\s*$")
_BAD_OP = re.compile(r"^\s*(?P<figure>[A-Za-z_][A-Za-z0-9_.]*)\s*(?P<op>==|=<|=>|!=|=|<>|≤|≥)")


# a number then a unit; pint alone would evaluate "1.5.5" or "3 4" as products
_QUANTITY = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\s*[A-Za-zµμΩ°%(].*$")


class RequirementError(ValueError):
    """A malformed requirement: the message names it, what is wrong and the expected form."""


@dataclass(frozen=True)
class Requirement:
    """One parsed requirement; ``value`` is in ``unit``, the unit of the figure's name."""

    text: str
    figure: str
    op: str
    value: float
    unit: str  # pint unit string, "" for a dimensionless figure
    solver: str

    def holds(self, x: float) -> bool:
        return OPERATORS[self.op](x, self.value)

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class Outcome:
    """The check of one requirement: the figure's value (None when missing), pass or fail."""

    requirement: Requirement
    value: float | None
    passed: bool
    message: str

    def as_dict(self) -> dict:
        r = self.requirement
        return {"requirement": r.text, "figure": r.figure, "op": r.op, "limit": r.value,
                "unit": r.unit, "solver": r.solver, "value": self.value,
                "passed": self.passed, "message": self.message}


def unit_of(figure: str) -> str:
    """The pint unit of a figure, from its name (``resonance_hz`` -> ``Hz``); "" if none."""
    from .units import figure_unit

    return figure_unit(figure, "pint")


def known_figures() -> list[str]:
    return sorted(SOLVER_OF)


def check_computed(figure: str, what: str = "a requirement") -> None:
    """Raise RequirementError when ``figure`` names one of the paper's values, not a
    computed figure: the message gives its dotted name, what it is, where the paper prints
    it and the computed figure to use instead."""
    from .paper import refusal

    why = refusal(figure)
    if why is not None:
        raise RequirementError(f"{what} may name only computed figures; {why}")


def _error(text: str, what: str) -> RequirementError:
    return RequirementError(f"requirement {text!r}: {what}; expected {FORM}")


def parse(text: Any) -> Requirement:
    """Parse ``"FIGURE OP VALUE"`` into a Requirement, VALUE in the figure's unit.

    Parameters
    ----------
    text : str
        For example ``"resonance_hz >= 15500"``, ``"tip_amplitude_m >= 20 um"``.

    Raises
    ------
    RequirementError
        Not a string, no or a bad operator, an unknown figure, a value that is not a number
        or a quantity, or a quantity of the wrong dimension for the figure.
    """
    if not isinstance(text, str):
        raise RequirementError(f"requirement {text!r}: not a string; expected {FORM}")
    if re.match(r"^\s*[A-Za-z_][A-Za-z0-9_.]*\s*(<=|>=|<|>)\s*$", text):
        raise _error(text, "no value after the operator")
    m = _PATTERN.match(text)
    if m is None or m.group("value").startswith(("=", "<", ">")):
        bad = _BAD_OP.match(text)
        if bad is not None:
            raise _error(text, f"operator {bad.group('op')!r} is not one of < <= > >=")
        if m is not None:
            raise _error(text, f"operator {m.group('op') + m.group('value')[0]!r} is not one "
                               f"of < <= > >=")
        if not text.strip():
            raise _error(text, "it is empty")
        if not re.match(r"^\s*[A-Za-z_]", text):
            raise _error(text, "it does not start with a figure name")
        raise _error(text, "no comparison operator")
    figure, op, value_text = m.group("figure"), m.group("op"), m.group("value")
    check_computed(figure, f"requirement {text!r}")
    solver = SOLVER_OF.get(figure)
    if solver is None:
        raise _error(text, f"unknown figure {figure!r} (known: {', '.join(known_figures())})")
    unit = unit_of(figure)
    value = _value(text, value_text, unit)
    return Requirement(text=text.strip(), figure=figure, op=op, value=value, unit=unit,
                       solver=solver)


def _value(text: str, value_text: str, unit: str) -> float:
    """VALUE as a float in ``unit``: a bare number is taken in that unit already."""
    try:
        x = float(value_text)
    except ValueError:
        x = None
    if x is None and not _QUANTITY.match(value_text):
        raise _error(text, f"value {value_text!r} is not a number or a quantity with units "
                           f"(a number, then a unit: '20 um')")
    if x is None:
        import pint

        from .units import registry

        ureg = registry()
        try:
            q = ureg.Quantity(value_text)
        except (pint.errors.PintError, ValueError, TypeError, AttributeError, SyntaxError,
                AssertionError):
            raise _error(text, f"value {value_text!r} is not a number or a quantity with "
                               f"units") from None
        target = unit or "dimensionless"
        try:
            x = float(q.to(target).magnitude) if isinstance(q, ureg.Quantity) else float(q)
        except pint.errors.DimensionalityError:
            raise _error(text, f"value {value_text!r} is {q.dimensionality}, not "
                               f"{'a number' if not unit else 'in ' + unit} like the figure"
                         ) from None
        except (TypeError, ValueError):
            raise _error(text, f"value {value_text!r} is not a number") from None
    if not math.isfinite(x):
        raise _error(text, f"value {value_text!r} is not a finite number")
    # 15 digits: "20 um" is 2e-05 m, not pint's 1.9999999999999998e-05
    return float(f"{x:.15g}")


def parse_all(texts: Iterable[Any]) -> list[Requirement]:
    """Parse a config's ``requirements:`` list; the first malformed one raises."""
    return [parse(t) for t in texts]


def evaluate(reqs: Iterable[Requirement | str], figures: dict) -> list[Outcome]:
    """Check each requirement against ``figures`` (merged JSON summaries of the solvers).

    A figure missing from ``figures``, None (NaN in JSON) or not a number fails, with a message
    naming it; a requirement never passes by default.
    """
    out = []
    for r in _parsed(reqs):
        v = figures.get(r.figure)
        unit = f" {r.unit}" if r.unit else ""
        if r.figure not in figures:
            why = (" (a figure of the elastic stem: stem.model elastic)"
                   if r.figure in ELASTIC_ONLY else "")
            out.append(Outcome(r, None, False, f"{r.figure} is missing from the "
                                               f"{r.solver} summary{why}"))
            continue
        if v is None or isinstance(v, bool) or not isinstance(v, (int, float)):
            what = "None (not computed)" if v is None else f"not a number ({v!r})"
            out.append(Outcome(r, None, False, f"{r.figure} is {what}"))
            continue
        v = float(v)
        if not math.isfinite(v):
            out.append(Outcome(r, None, False, f"{r.figure} is {v}"))
            continue
        ok = r.holds(v)
        out.append(Outcome(r, v, ok, f"{r.figure} = {v:.6g}{unit} "
                                     f"{'satisfies' if ok else 'violates'} "
                                     f"{r.op} {r.value:.6g}{unit}"))
    return out


def solvers_needed(reqs: Iterable[Requirement | str]) -> set[str]:
    """The solvers whose summaries hold the requirements' figures."""
    return {r.solver for r in _parsed(reqs)}


def _parsed(reqs: Iterable[Requirement | str]) -> list[Requirement]:
    return [r if isinstance(r, Requirement) else parse(r) for r in reqs]


def all_pass(outcomes: Iterable[Outcome]) -> bool:
    return all(o.passed for o in outcomes)
