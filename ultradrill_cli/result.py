"""The contract of every solver: ``solve(config) -> Result``.

A Result (the ``Result`` protocol below; each solver's own dataclass keeps it, as scipy's
``OdeResult`` does for every integrator) has

``status`` : int
    0 when the solver reached its answer; otherwise one of its codes in ``MESSAGES``. A
    nonzero status is data, not a crash (``udrill`` exits 1, a sweep records the case as
    failed and goes on); only an invalid config raises.
``message`` : str
    ``MESSAGES[solver][0]`` exactly when the status is 0; otherwise what went wrong, in
    words that name the quantity and the config field to change.
``summary()`` : dict
    The run's figures as plain JSON types (NaN and infinities are allowed; ``store.json_safe``
    turns them into null). Every number's name carries its unit (``resonance_hz``,
    ``rate_mm_min``; ``units.figure_unit``), or the name is listed as a pure number in
    ``units.DIMENSIONLESS_FIGURES``. The paper's values go in the ``paper`` block
    (``paper.block``), never among the computed figures. When a summary repeats ``status``
    or ``message`` they equal the attributes.

Status codes and messages (one table per solver):

========= ====== ==============================================================
solver    status meaning
========= ====== ==============================================================
impedance 0      ok
impedance 1      resonance or antiresonance not inside ``drive.frequency_band``
impact    0      reached the end of the run
impact    1      stopped after ``simulation.impact.max_events``
impact    2      stopped after ``simulation.impact.max_wall_s``
impact    3      block pinched between stem and horn (the stem reached the horn)
impact    4      no progress in time
contact   0      ok (contact has no soft failure: bad inputs raise)
drill     0      ok
drill     1      a free-mass run stopped early: part of the counted time is missing
drill     2      too few blows counted for a meaningful rate and standard error
========= ====== ==============================================================

``check(solver, result)`` lists every way a result breaks this contract; the meta-test over
the registry (``tests/test_results_contract.py``) runs it on every solver.
"""

from __future__ import annotations

import json
from typing import Protocol, runtime_checkable

STATUS_OK = 0

#: status -> meaning, per solver (the specific message of a run may say more)
MESSAGES: dict[str, dict[int, str]] = {
    "impedance": {
        0: "ok",
        1: "resonance or antiresonance not inside drive.frequency_band: widen the band",
    },
    "impact": {
        0: "reached the end of the run",
        1: "stopped after simulation.impact.max_events events",
        2: "stopped after simulation.impact.max_wall_s of wall time",
        3: "the block is pinched between stem and horn (the stem reached the horn)",
        4: "no progress in time",
    },
    "contact": {
        0: "ok",
    },
    "drill": {
        0: "ok",
        1: "a free-mass run stopped early: part of the counted time is missing",
        2: "too few blows counted for a meaningful rate: lengthen simulation.drill.duration",
    },
}


@runtime_checkable
class Result(Protocol):
    """What every solver returns (see the module docstring)."""

    status: int
    message: str

    def summary(self) -> dict: ...


def ok_message(solver: str) -> str:
    """The message of a run of ``solver`` that ended with status 0."""
    return MESSAGES[solver][STATUS_OK]


def message(solver: str, status: int, detail: str | None = None) -> str:
    """The message for ``status``: ``detail`` (what exactly happened) when given and the
    status is not 0, else the table's meaning. Raises KeyError for an undocumented code."""
    meaning = MESSAGES[solver][status]
    return detail if status != STATUS_OK and detail else meaning


def check(solver: str, result) -> list[str]:
    """Every way a result breaks the result contract of its solver.

    Parameters
    ----------
    solver : str
        The solver's name (:func:`ultradrill_cli.solvers.names`).
    result : object
        What the solver returned.

    Returns
    -------
    list of str
        One line per breach (empty: the result keeps the contract).
    """
    from .units import has_unit

    problems = []
    if not isinstance(result, Result):
        return [f"{type(result).__name__} lacks status, message or summary()"]
    status, msg = result.status, result.message
    if not isinstance(status, int) or isinstance(status, bool):
        problems.append(f"status is {type(status).__name__}, not int")
    elif status not in MESSAGES.get(solver, {}):
        problems.append(f"status {status} is not in MESSAGES[{solver!r}]")
    if not isinstance(msg, str) or not msg:
        problems.append(f"message {msg!r} is not a non-empty string")
    elif solver in MESSAGES and isinstance(status, int):
        ok = ok_message(solver)
        if status == STATUS_OK and msg != ok:
            problems.append(f"status 0 with message {msg!r} (expected {ok!r})")
        if status != STATUS_OK and msg == ok:
            problems.append(f"status {status} with the ok message {msg!r}")
    summary = result.summary()
    if not isinstance(summary, dict):
        return problems + [f"summary() is {type(summary).__name__}, not dict"]
    for key in ("status", "message"):
        if key in summary and summary[key] != getattr(result, key):
            problems.append(f"summary {key} {summary[key]!r} differs from the attribute "
                            f"{getattr(result, key)!r}")
    try:
        json.dumps(summary, allow_nan=True)
    except (TypeError, ValueError) as exc:
        problems.append(f"summary() is not JSON-serialisable: {exc}")
    for path, name in _numbers(summary):
        if not has_unit(name):
            problems.append(f"summary figure {path} is a number whose name carries no unit "
                            "(units.FIGURE_UNITS) and is not in units.DIMENSIONLESS_FIGURES")
    paper = summary.get("paper")
    if paper is not None and not isinstance(paper, dict):
        problems.append("summary 'paper' is not a block (dict) of the paper's values")
    problems += [f"summary figure {k!r} looks like a paper value among the computed figures; "
                 "it belongs in the 'paper' block" for k in summary if k.startswith("paper_")]
    return problems


def _numbers(value, path: str = "", name: str = ""):
    """(dotted path, name whose unit applies) of every number in a summary. Children of a
    figure that carries a unit take its unit (``rates_mm_min: {granite: 0.13}``,
    ``nodal_planes_m: [...]``); other dicts are containers of named figures."""
    from .units import has_unit

    if isinstance(value, bool) or value is None or isinstance(value, str):
        return
    if isinstance(value, (int, float)):
        yield path, name
        return
    if isinstance(value, dict):
        carried = bool(name) and has_unit(name)
        for k, v in value.items():
            sub = f"{path}.{k}" if path else str(k)
            yield from _numbers(v, sub, name if carried else str(k))
        return
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            yield from _numbers(v, f"{path}[{i}]", name)


def is_check(name: str) -> bool:
    """Whether a summary figure is a solver's check on itself (an energy or force balance's
    error, a residual), not a result of the design: a sweep's overview and a sensitivity
    analysis leave it out unless asked for (its spread is the solver's rounding, e.g. an
    energy balance of 1e-15). A fit's ``log_error`` is a result."""
    return (name.endswith(("balance_error", "check_error", "energy_error"))
            or "residual" in name or name.startswith("truncated"))
