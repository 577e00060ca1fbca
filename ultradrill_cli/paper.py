"""The paper's published numbers (``data/paper.yaml``), kept apart from computed figures.

Every solver's summary carries the values that concern it in a ``paper`` block,
``summary()["paper"] = {"power_w": 15.0, ...}``, beside its computed figures and never among
them. The names carry their units like summary figures do (``units.figure_unit``).
Requirements and tune targets name computed figures only: ``refusal`` says why a name that
points at a paper value is refused and which computed figure to use instead.

It imports nothing else of the package but the reader of its data files
(:mod:`ultradrill_cli.packaged`), so any module may use it.
"""

from __future__ import annotations

import copy

from . import packaged

#: a per-rock column of the drill's rows that holds the paper's measurement, not a computed
#: figure: the rock config's ``measured_rate_mm_min`` (paper Fig. 13 for the library rocks)
MEASURED_COLUMNS = {"measured_rate_mm_min": "rates_mm_min"}


def _table() -> dict:
    return packaged.yaml_data("paper.yaml")["values"]


def load() -> dict[str, dict]:
    """The paper's values: name -> {value, unit, where, shown_in, computed[, input]}.

    A fresh copy each call (callers may change it; the cached table stays as read)."""
    return copy.deepcopy(_table())


def block(solver: str) -> dict:
    """The ``paper`` block of ``solver``'s summary: name -> value (plain JSON types), for the
    values whose ``shown_in`` names the solver."""
    return {name: _plain(v["value"]) for name, v in _table().items()
            if solver in v.get("shown_in", ())}


def _plain(value):
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, bool):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    return value


def value(name: str):
    """The paper's value ``name`` (a float, a [lo, hi] list or a rock -> float dict)."""
    return _plain(_table()[name]["value"])


def where(name: str) -> str:
    """Where in the paper a value is printed ("" for a name that is not a paper value)."""
    return str(_table().get(name, {}).get("where", ""))


def paper_name(figure: str) -> str | None:
    """The paper value that a requirement or target name points at, or None.

    ``paper.power_w`` (the dotted name of the summary's block), the names that summaries used
    before the block existed (``paper_power_w``) and the drill's per-rock
    ``measured_rate_mm_min`` column all point at a paper value."""
    if figure in MEASURED_COLUMNS:
        return MEASURED_COLUMNS[figure]
    for prefix in ("paper.", "paper_"):
        if figure.startswith(prefix):
            return figure[len(prefix):] or None
    return None


def refusal(figure: str) -> str | None:
    """Why ``figure`` may not be a requirement or a tune target, or None when it may.

    The message gives the dotted name of the value in the summaries, what it is, where the
    paper prints it and the computed figure(s) to name instead."""
    name = paper_name(figure)
    if name is None:
        return None
    v = _table().get(name)
    dotted = f"paper.{name}"
    if figure in MEASURED_COLUMNS:
        what = (f"{figure!r} is the paper's measurement for each rock (rocks[]."
                f"{figure}, from the rock's config), not a computed figure")
    elif v is None:
        known = ", ".join(f"paper.{n}" for n in sorted(_table()))
        return (f"{figure!r} names a paper value, not a computed figure, and the paper block "
                f"has no {name!r} (it has {known}); requirements and targets name computed "
                "figures")
    elif figure == dotted:
        what = f"{dotted!r} is the paper's value, not a computed figure"
    else:
        what = f"{figure!r} is the paper's value {dotted}, not a computed figure"
    unit = f" {v['unit']}" if v.get("unit") else ""
    text = f"{what}: {_show(v['value'])}{unit}, {v['where']}"
    computed = v.get("computed") or []
    if computed:
        text += f"; name the computed figure {' or '.join(computed)} instead"
    if v.get("input"):
        text += f" (the model takes it as an input: {v['input']})"
    return text


def _show(value) -> str:
    if isinstance(value, dict):
        return ", ".join(f"{k} {_show(x)}" for k, x in value.items())
    if isinstance(value, (list, tuple)):
        return "-".join(_show(x) for x in value)
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)
