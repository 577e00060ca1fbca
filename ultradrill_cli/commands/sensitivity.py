"""``udrill sensitivity``: global sensitivity indices of a sweep made for it (SALib)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from ._common import JsonOpt, ResultArg, err, fail_usage, print_json, stdout

if TYPE_CHECKING:
    from .. import sensitivity as sa

FigureOpt = Annotated[Optional[list[str]], typer.Option(
    "--figure", help="Summary figure to analyse (repeatable). Default: every numeric figure "
    "that varies over the sweep.", show_default=False, metavar="FIGURE")]
MethodOpt = Annotated[Optional[str], typer.Option(
    "--method", help="sobol (a --sample saltelli sweep: S1, ST) | morris (a --sample morris "
    "sweep: mu*, sigma). Default: the one the sweep's design was made for.",
    show_default=False, metavar="sobol|morris")]
ResamplesOpt = Annotated[int, typer.Option(
    "--resamples", help="Bootstrap resamples of the confidence intervals (count). "
    "Default: 200.", show_default=False, metavar="N")]
ConfOpt = Annotated[float, typer.Option(
    "--conf-level", help="Confidence level of the bootstrap intervals. Default: 0.95.",
    show_default=False, metavar="X")]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed of the bootstrap. Default: 0.",
                                      show_default=False, metavar="N")]
PngOpt = Annotated[Optional[Path], typer.Option(
    "--png", help="Bar figure (PNG). Default: FILE-sensitivity.png next to the sweep file.",
    show_default=False, metavar="FILE.png")]
NoStoreOpt = Annotated[bool, typer.Option(
    "--no-store", help="Do not write the indices into the sweep file. Default: off (they go "
    "to /sensitivity/<figure>).", show_default=False)]


def sensitivity(file: ResultArg, figure: FigureOpt = None, method: MethodOpt = None,
                resamples: ResamplesOpt = 200, conf_level: ConfOpt = 0.95,
                seed: SeedOpt = 0, png: PngOpt = None, no_store: NoStoreOpt = False,
                as_json: JsonOpt = False) -> None:
    """Which parameters matter: first-order and total Sobol indices with bootstrap
    confidence intervals (sweep --sample saltelli), or Morris mu* and sigma (sweep --sample
    morris), of the sweep's figures; a table or JSON, the indices stored in the sweep file,
    a bar figure."""
    from .. import sensitivity as sa
    from .. import store

    if not 0 < conf_level < 1 or resamples < 2:
        fail_usage("bad sensitivity", "--conf-level in (0, 1) and --resamples >= 2")
    results = analyse(file, figure, method, resamples, conf_level, seed)
    payload = [r.as_dict() for r in results]
    if not no_store:
        try:
            store.add_groups(file, sa.groups(results), replace="sensitivity")
        except OSError as exc:
            fail_usage("cannot write", f"{file}: {exc}")
    from .. import explore_plots

    png = png or file.with_name(f"{file.stem}-sensitivity.png")
    explore_plots.save(explore_plots.sensitivity_figure(payload), png)
    if as_json:
        print_json({"file": str(file), "figure_file": str(png), "results": payload})
        return
    for r in results:
        print_table(r)
    err.print(f"figure written to {png}")
    if not no_store:
        err.print(f"indices stored in {file} (/sensitivity)")


def analyse(file: Path, figure, method, resamples: int, conf_level: float,
            seed: int) -> list[sa.Indices]:
    """The indices of the figures asked for (or of every varying one); exit 2 when the file
    is not a sweep made for them."""
    from .. import sensitivity as sa
    from .. import store
    from ..result import is_check
    from ..sweep import Plan

    try:
        plan_json, design, _, _ = store.read_sweep_plan(file)
        columns = store.read_sweep(file)
    except (OSError, KeyError) as exc:
        fail_usage("bad sensitivity", f"{file}: not a udrill sweep file ({exc})")
    plan = Plan.from_json(plan_json, design)
    inputs = {f"input_{p.name}" for p in plan.params} | {p.name for p in plan.params}
    try:
        sa.method_for(plan.sample, method)
        # without --figure: every figure that varies, less the solvers' checks on themselves
        names = figure or [f for f in sa.numeric_figures(columns, inputs)
                           if _varies(columns[f]) and not is_check(f)]
        missing = [f for f in names if f not in columns]
        if missing:
            raise sa.SensitivityError(f"not a figure of this sweep: {', '.join(missing)}")
        if not names:
            raise sa.SensitivityError("the sweep has no numeric figure that varies")
        return [sa.indices(plan, f, columns[f], columns["status"], method=method,
                           num_resamples=resamples, conf_level=conf_level, seed=seed)
                for f in names]
    except sa.SensitivityError as exc:
        fail_usage("bad sensitivity", str(exc))
        raise  # unreachable: fail_usage exits


def print_table(r: sa.Indices) -> None:
    from rich.table import Table

    from .. import sensitivity as sa
    from ..show import fmt, print_wide

    cols = sa.COLUMNS[r.method]
    table = Table(title=f"udrill sensitivity: {r.figure} ({r.method}, {r.n_cases} cases, "
                  f"{100 * r.conf_level:.0f} % bootstrap)", title_justify="left")
    table.add_column("parameter")
    for c in cols:
        table.add_column(c, justify="right")
    for i, p in enumerate(r.params):
        table.add_row(p, *[fmt(float(r.values[c][i])) for c in cols])
    print_wide(table, stdout())


def _varies(a) -> bool:
    import numpy as np

    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    return a.size > 1 and float(a.max() - a.min()) > 0
