"""``udrill check``: the config's design requirements, for CI."""

from __future__ import annotations

import typer
from rich.markup import escape

from ._common import (
    EXIT_OK,
    EXIT_SOLVER,
    EXIT_USAGE,
    ConfigArg,
    JsonOpt,
    SetOpt,
    err,
    fail_config,
    fail_usage,
    load,
    print_json,
    stdout,
)


def check(config: ConfigArg = None, set_: SetOpt = None, as_json: JsonOpt = False) -> None:
    """Check the config's design requirements ("FIGURE OP VALUE", e.g. "resonance_hz >= 15500")
    by running the solvers they need: exit 0 when all pass, 1 when any fails, 2 when a
    requirement is malformed."""
    from .. import requirements as rq
    cfg, _ = load(config, set_)
    if not cfg.requirements:
        err.print("[yellow]no requirements[/yellow]: add a 'requirements:' list to the config, "
                  "e.g. - \"resonance_hz >= 15500\"")
        raise typer.Exit(EXIT_USAGE)
    try:
        reqs = rq.parse_all(cfg.requirements)
    except rq.RequirementError as exc:
        fail_usage("malformed requirement", str(exc))
    outcomes = rq.evaluate(reqs, figures_for(cfg, reqs))
    ok = rq.all_pass(outcomes)
    if as_json:
        print_json({"passed": ok, "requirements": [o.as_dict() for o in outcomes]})
    else:
        print_table(outcomes, ok)
    raise typer.Exit(EXIT_OK if ok else EXIT_SOLVER)


def figures_for(cfg, reqs) -> dict:
    """The summary figures of every solver the requirements need, run on the config."""
    from .. import requirements as rq
    from .. import solvers
    from ..config import ConfigError

    figures: dict = {}
    for name in sorted(rq.solvers_needed(reqs)):
        if name not in solvers.names():
            err.print(f"[red]requirement needs the {name} solver[/red], not available yet")
            raise typer.Exit(EXIT_USAGE)
        try:
            figures.update(solvers.get(name).solve(cfg).summary())
        except ConfigError as exc:      # a combination the solver cannot run: exit 2
            fail_config(exc)
        except (ValueError, ArithmeticError, RuntimeError) as exc:
            err.print(f"[red]solver {name} failed[/red]: {escape(str(exc))}")
            raise typer.Exit(EXIT_SOLVER) from None
    return figures


def print_table(outcomes, ok: bool) -> None:
    from rich.table import Table

    from ..show import fmt, print_wide
    table = Table(title=f"udrill check: {'all pass' if ok else 'FAILED'}", title_justify="left")
    for c in ("requirement", "value", "unit", "result"):
        table.add_column(c)
    for o in outcomes:
        table.add_row(o.requirement.text, fmt(o.value), o.requirement.unit,
                      "[green]pass[/green]" if o.passed else f"[red]fail[/red] {o.message}")
    print_wide(table, stdout())
