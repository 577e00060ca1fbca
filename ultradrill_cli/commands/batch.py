"""``udrill batch``: many configs through one solver, for CI."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape

from ._common import (
    EXIT_SOLVER,
    EXIT_USAGE,
    JsonOpt,
    SetOpt,
    command_line,
    err,
    fail_write,
    n_workers,
    print_json,
    solver_or_exit,
    stdout,
    writable_or_exit,
)

ConfigsArg = Annotated[list[Path], typer.Argument(help="Config files (YAML) to run.",
                                                  show_default=False)]
SolverOpt = Annotated[str, typer.Option("--solver", help="impedance | impact (| drill). "
                                        "Default: impedance.", metavar="NAME", show_default=False)]
JobsOpt = Annotated[int, typer.Option("--jobs", help="Parallel workers (count). Default: 0 = "
                                      "all cores.", metavar="N", show_default=False)]
OutOpt = Annotated[Optional[Path], typer.Option(
    "--out", help="HDF5 file of the batch: one row per config (path, status, error, summary "
    "figures with their units) and each config resolved. Default: none (a batch is a CI "
    "gate: the exit code and the table are its result).", show_default=False,
    metavar="FILE")]


def batch(configs: ConfigsArg, solver: SolverOpt = "impedance", jobs: JobsOpt = -1,
          set_: SetOpt = None, out: OutOpt = None, as_json: JsonOpt = False) -> None:
    """Run many configs with one solver (for CI): one summary table; exit 1 if any failed
    (solver failure), 2 if any config is invalid. With --out, also one HDF5 file of the
    batch."""
    solver_or_exit(solver, "batch")
    n_jobs = n_workers(jobs)
    if out is not None:
        writable_or_exit(out)  # before the runs, not after
    runs, resolved = run_all(configs, solver, set_ or [], n_jobs)
    failed = sum(1 for r in runs if r["status"] != 0)
    path = None if out is None else write_batch(out, runs, resolved, solver, set_ or [])
    if as_json:
        print_json({"solver": solver, "runs": runs, "failed": failed,
                    "output_file": str(path) if path else None})
    else:
        print_table(runs, solver, failed)
        if path is not None:
            err.print(f"result written to {escape(str(path))}")
    if any(r["status"] == 2 for r in runs):
        raise typer.Exit(EXIT_USAGE)
    if failed:
        raise typer.Exit(EXIT_SOLVER)


def run_all(configs: list[Path], solver: str, sets: list[str],
            n_jobs: int) -> tuple[list[dict], list[str]]:
    """One row per config (status, 2 for an invalid config; error; summary), and each
    config resolved as YAML ("" for an invalid one)."""
    from joblib import Parallel, delayed

    from .. import sweep as sw
    from ..config import ConfigError, load_raw, to_yaml

    prepared, resolved = [], []
    for path in configs:
        try:
            raw, cfg, _ = load_raw(path, sets)
            prepared.append((str(path), raw, cfg.model_dump(mode="python"), None))
            resolved.append(to_yaml(cfg))
        except ConfigError as exc:
            prepared.append((str(path), None, None, exc.format()))
            resolved.append("")
    todo = [(i, raw, res) for i, (_, raw, res, e) in enumerate(prepared) if e is None]
    outs = Parallel(n_jobs=min(n_jobs, max(1, len(todo))))(
        delayed(sw.run_case)(raw, res, {}, solver, i, "", False) for i, raw, res in todo)
    by_index = {o.index: o for o in outs}
    runs = []
    for i, (path, _, _, error) in enumerate(prepared):
        o = by_index.get(i)
        runs.append({"config": path, "status": 2 if error else o.status,
                     "error": error or o.error, "summary": {} if error else o.summary})
    return runs, resolved


def write_batch(path: Path, runs: list[dict], resolved: list[str], solver: str,
                sets: list[str]) -> Path:
    """The batch file, atomically (``store.write_result``): ``/batch`` (``views.batch_groups``),
    ``/batch/configs/run_N`` each config resolved (YAML; none for an invalid one), and as
    ``/config`` the batch itself (solver, ``--set`` overrides, configs)."""
    import yaml

    from .. import store
    from ..views import batch_groups

    batch_yaml = ("# udrill batch: each config, resolved, is /batch/configs/run_N\n"
                  + yaml.safe_dump({"name": "batch", "solver": solver, "set": list(sets),
                                    "configs": [r["config"] for r in runs]}, sort_keys=False))
    texts = {f"batch/configs/run_{i}": text for i, text in enumerate(resolved) if text}
    try:
        return store.write_result(path, kind="batch", command_line=command_line(),
                                  config_yaml=batch_yaml, groups=batch_groups(runs, solver),
                                  texts=texts)
    except OSError as exc:
        fail_write(path, exc)
        raise  # unreachable: fail_write exits


def print_table(runs: list[dict], solver: str, failed: int) -> None:
    from rich.table import Table

    from ..show import fmt, print_wide
    table = Table(title=f"udrill batch ({solver}): {len(runs)} configs, {failed} failed",
                  title_justify="left")
    keys = []
    for r in runs:
        keys = [k for k, v in r["summary"].items() if k != "status"
                and isinstance(v, (int, float)) and not isinstance(v, bool)][:4]
        if keys:
            break
    for c in ["config", "status", *keys, "error"]:
        table.add_column(c, overflow="fold")
    for r in runs:
        table.add_row(r["config"], str(r["status"]), *[fmt(r["summary"].get(k)) for k in keys],
                      r["error"][:80])
    print_wide(table, stdout())
