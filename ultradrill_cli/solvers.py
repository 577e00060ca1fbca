"""The registry of solvers: name -> pure function of a config, and its HDF5 layout.

``udrill sweep``, ``batch`` and ``check`` reach every solver through this table, so a new
solver needs one entry here and nothing else in those commands. Every ``solve`` keeps the
result contract of ``result.py`` (``.status``, ``.message``, ``.summary()``, status codes in
``result.MESSAGES[name]``); ``tests/test_results_contract.py`` checks each entry.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .config import DrillConfig
    from .result import Result


@dataclass(frozen=True)
class Solver:
    """One entry of the registry: a solver's name, pure ``solve`` function, HDF5 layout
    (``groups``) and a one-line description."""

    name: str
    solve: Callable[[DrillConfig], Result]  # pure: config in, result out
    groups: Callable  # result -> {group: (coords, variables, summary)}
    doc: str


def _impedance():
    from . import transducer, views

    return Solver("impedance", transducer.analyze, views.impedance_groups,
                  "transducer impedance, resonance, coupling, Q, mode shape")


def _impact():
    from . import drilling, views

    return Solver("impact", drilling.solve_impact, views.impact_groups,
                  "free mass between horn and stem, event by event")


def _contact():
    from . import contact, views

    return Solver("contact", contact.analyze, views.contact_groups,
                  "stem on the rock: punch, stresses, ring crack, blows")


def _drill():
    from . import drilling, views

    return Solver("drill", drilling.analyze, views.drill_groups,
                  "the whole chain, volts to mm/min")


FACTORIES: dict[str, Callable[[], Solver]] = {"impedance": _impedance, "impact": _impact,
                                              "contact": _contact, "drill": _drill}


def get(name: str) -> Solver:
    """The solver registered as ``name``.

    Parameters
    ----------
    name : str
        ``impedance``, ``impact``, ``contact`` or ``drill`` (see :func:`names`).

    Returns
    -------
    Solver
        ``solve(config) -> Result`` (pure), ``groups(result)`` (its HDF5 layout) and a
        one-line ``doc``.

    Raises
    ------
    KeyError
        For an unknown name; the message lists the known ones.
    """
    if name not in FACTORIES:
        raise KeyError(f"unknown solver {name!r}; known: {', '.join(sorted(FACTORIES))}")
    return FACTORIES[name]()


def names() -> list[str]:
    """The registered solvers' names.

    Returns
    -------
    list of str
        Sorted (``contact``, ``drill``, ``impact``, ``impedance``, and any a test registers).
    """
    return sorted(FACTORIES)
