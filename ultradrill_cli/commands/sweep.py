"""``udrill sweep``: design parameters over a grid or a sampled design, in parallel."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer
from rich.markup import escape

from ..aliases import ALIASES
from ._common import (
    EXIT_CASES_FAILED,
    EXIT_INTERRUPTED,
    BackendOpt,
    ConfigArg,
    JobsOpt,
    JsonOpt,
    OutOpt,
    SchedulerOpt,
    SetOpt,
    command_line,
    err,
    fail_config,
    fail_usage,
    load_raw_or_exit,
    n_workers,
    print_json,
    solver_or_exit,
    stdout,
    writable_or_exit,
    writing,
)

if TYPE_CHECKING:
    from .. import store
    from .. import sweep as sw
    from ..config import DrillConfig

ParamOpt = Annotated[Optional[list[str]], typer.Option(
    "--param", help=f"NAME[=SPEC]: an alias ({', '.join(ALIASES)}) or a "
    "dotted config path. SPEC: lo:hi:n, lo:hi:n:log or a,b,c, units allowed "
    "('10 um:30 um:5'). No SPEC: the config's value x (0.5 .. 1.5) in 5 steps. Repeatable "
    "(a full grid, or the --sample design).", show_default=False, metavar="NAME[=SPEC]")]
SolverOpt = Annotated[Optional[str], typer.Option(
    "--solver", help="impedance | impact (| drill). Default: the one the parameters need "
    "(u0 -> impact, voltage -> impedance, ...).", show_default=False, metavar="NAME")]
SampleOpt = Annotated[str, typer.Option(
    "--sample", help="grid | lhs | sobol | saltelli | morris (the last two for udrill "
    "sensitivity). Default: grid.", metavar="grid|lhs|sobol|saltelli|morris",
    show_default=False)]
NOpt = Annotated[Optional[int], typer.Option(
    "--n", help="Cases for lhs/sobol; saltelli: base sample N, a power of 2 (N (d + 2) cases); "
    "morris: trajectories N (N (d + 1) cases) (count).", show_default=False, metavar="N")]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed of the sampled design. "
                                      "Default: 0.", metavar="N", show_default=False)]
ResumeOpt = Annotated[Optional[Path], typer.Option(
    "--resume", help="Sweep file to complete: finished cases are kept and skipped, its stored "
    "plan is rerun. A --param, --set, CONFIG or --solver given with it must match the stored "
    "plan (else exit 2, naming the difference).", show_default=False, metavar="FILE.h5")]
ArraysOpt = Annotated[Optional[bool], typer.Option(
    "--arrays/--no-arrays", help="Store each case's arrays. Default: only when the sweep has "
    "at most 200 cases.", show_default=False, metavar="")]


@dataclass
class Setup:
    """A sweep ready to run: the base config (raw and resolved), the plan, the solver."""

    base_raw: dict
    cfg: DrillConfig
    name: str
    plan: sw.Plan
    solver: str


def sweep(config: ConfigArg = None, param: ParamOpt = None, solver: SolverOpt = None,
          sample: SampleOpt = "grid", n: NOpt = None, seed: SeedOpt = 0, jobs: JobsOpt = -1,
          backend: BackendOpt = "loky", scheduler: SchedulerOpt = None,
          resume: ResumeOpt = None, arrays: ArraysOpt = None, set_: SetOpt = None,
          out: OutOpt = None, as_json: JsonOpt = False) -> None:
    """Sweep design parameters over a grid or a sampled design, in parallel (joblib), on
    this machine or a Dask cluster; resumable HDF5 results with one row per case."""
    from .. import store
    from .. import sweep as sw
    t_start = time.perf_counter()
    if backend not in sw.BACKENDS:  # before anything is written
        fail_usage("bad sweep", f"--backend must be loky or dask, got {backend!r}")
    n_jobs = n_workers(jobs, backend)
    setup = set_up(config, param, solver, sample, n, seed, resume, set_)
    path = resume or out or store.default_path("sweep", setup.name)
    writable_or_exit(path)
    keep = arrays if arrays is not None else setup.plan.n_cases <= 200
    with writing(path, "sweep"):
        st, skipped, ran = execute(setup, path, resume is not None, keep, n_jobs, backend,
                                   scheduler, as_json, t_start)
    report(st, setup, path, skipped, ran, time.perf_counter() - t_start, as_json)


def set_up(config, param, solver, sample, n, seed, resume, sets) -> Setup:
    """The sweep's base config and plan, from the options or from the file to resume;
    exit 2 when anything is wrong."""
    from .. import sweep as sw
    from ..config import ConfigError
    try:
        if resume is not None:
            setup = _from_file(resume, solver)
            if param or sets or config is not None:
                _same_as_stored(setup, resume, config, param, sample, n, seed, sets)
        else:
            if not param:
                raise sw.SweepError("give at least one --param NAME[=SPEC] (e.g. --param u0)")
            raw, cfg, name = load_raw_or_exit(config, sets)
            resolved = cfg.model_dump(mode="python")
            parsed = [sw.parse_param(p, resolved) for p in param]
            solver = solver or sw.default_solver([s for _, s in parsed])
            plan = sw.make_plan([p for p, _ in parsed], sample, n, seed)
            sw.check_values(raw, resolved, list(plan.params))
            setup = Setup(raw, cfg, name, plan, solver)
    except sw.SweepError as exc:
        fail_usage("bad sweep", exc.args[0] if exc.args else str(exc))
    except ConfigError as exc:
        fail_config(exc)
    solver_or_exit(setup.solver, "sweep")
    return setup


def _from_file(resume: Path, solver: Optional[str]) -> Setup:
    import yaml

    from .. import store
    from .. import sweep as sw
    from ..config import ConfigError, validate

    if not resume.exists():
        raise sw.SweepError(f"--resume {resume}: no such file (give --param to start)")
    if resume.is_dir() or resume.stat().st_size == 0:
        raise sw.SweepError(f"--resume {resume}: an empty file or a directory, not a udrill "
                            "sweep file")
    try:
        plan_json, design, stored_solver, config_yaml = store.read_sweep_plan(resume)
        plan = sw.Plan.from_json(plan_json, design)
        base_raw = yaml.safe_load(config_yaml)
        cfg = validate(base_raw)
    except (OSError, KeyError, ValueError, TypeError, IndexError, yaml.YAMLError,
            ConfigError) as exc:
        # h5py reports a truncated file as OSError, a foreign HDF5 file as KeyError
        why = "truncated or not HDF5" if isinstance(exc, OSError) else "no udrill sweep plan"
        raise sw.SweepError(f"--resume {resume}: not a udrill sweep file ({why}: "
                            f"{type(exc).__name__}: {str(exc)[:160]})") from None
    if solver and solver != stored_solver:
        raise sw.SweepError(f"--resume {resume}: the file is a sweep of the {stored_solver} "
                            f"solver, not {solver}")
    return Setup(base_raw, cfg, resume.stem, plan, stored_solver)


def _same_as_stored(setup: Setup, resume: Path, config, param, sample, n, seed,
                    sets) -> None:
    """Refuse (SweepError) a --param, --set or CONFIG given with --resume that differs from
    the stored plan, naming the difference: resuming never silently changes a sweep."""
    import numpy as np

    from .. import sweep as sw

    stored = setup.plan
    if config is not None or sets:
        _, cfg, _ = load_raw_or_exit(config, sets)
        diff = _differences(setup.cfg.model_dump(mode="json"), cfg.model_dump(mode="json"))
        if diff:
            what = "CONFIG" if config is not None else "--set"
            what += " and --set" if config is not None and sets else ""
            shown = "; ".join(f"{p}: stored {a}, given {b}" for p, a, b in diff[:3])
            more = f" (and {len(diff) - 3} more)" if len(diff) > 3 else ""
            raise sw.SweepError(f"--resume {resume}: {what} differs from the stored base "
                                f"config: {shown}{more}. Resume with the stored plan alone, "
                                "or start a new sweep (another --out)")
    if param:
        resolved = setup.cfg.model_dump(mode="python")
        parsed = [sw.parse_param(p, resolved) for p in param]
        given = sw.make_plan([p for p, _ in parsed], sample, n, seed)
        mine = json.loads(given.to_json())
        theirs = json.loads(stored.to_json())
        if mine != theirs or not np.array_equal(given.design, stored.design):
            def show(plan):
                return ", ".join(f"{p['name']}={p['spec']}" for p in plan["params"]) + (
                    f" ({plan['sample']}, n={plan['n']}, seed={plan['seed']})"
                    if plan["sample"] != "grid" else "")
            raise sw.SweepError(f"--resume {resume}: --param differs from the stored plan: "
                                f"stored {show(theirs)} ({theirs['n_cases']} cases), given "
                                f"{show(mine)} ({mine['n_cases']} cases). Resume with the "
                                "stored plan alone, or start a new sweep (another --out)")


def _differences(a, b, path: str = "") -> list[tuple[str, str, str]]:
    """(dotted path, stored, given) of the leaves where two config trees differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in dict.fromkeys([*a, *b]):
            out += _differences(a.get(k), b.get(k), f"{path}.{k}" if path else str(k))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = []
        for i, (x, y) in enumerate(zip(a, b)):
            out += _differences(x, y, f"{path}[{i}]")
        return out
    return [] if a == b else [(path, fmt_short(a), fmt_short(b))]


def fmt_short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def execute(setup: Setup, path: Path, resuming: bool, keep: bool, n_jobs: int, backend: str,
            scheduler, quiet: bool, t_start: float):
    """Run the plan's unfinished cases, journaling each finished chunk; on Ctrl-C or SIGTERM
    save what is done and exit 130."""
    from .. import sweep as sw

    base_yaml = sw.base_yaml(setup.cfg)
    plan, solver = setup.plan, setup.solver

    def key_of(i: int) -> str:
        return sw.case_key(base_yaml, plan.case(i), solver)

    st, skipped = _open_store(setup, path, resuming, base_yaml, key_of)
    todo = ((i, key_of(i), plan.case(i)) for i in range(plan.n_cases) if not st.done(i))
    if resuming:
        st.write()
    # a new sweep's file appears with its first finished chunk (a run that cannot start,
    # such as an unreachable Dask scheduler, leaves no file)
    progress = Progress(plan.n_cases, skipped, quiet, t_start)
    try:
        with progress:
            sw.execute(setup.base_raw, setup.cfg.model_dump(mode="python"), solver, todo,
                       jobs=n_jobs, backend=backend, scheduler=scheduler, keep_arrays=keep,
                       on_done=progress.recorder(st), n_todo=plan.n_cases - skipped)
        st.finish()              # a Ctrl-C while the final file is written is one too
    except KeyboardInterrupt:
        st.write()
        err.print(f"interrupted: {int((st.status >= 0).sum())} of {plan.n_cases} cases kept "
                  f"in {escape(str(path))}; complete it with: udrill sweep --resume "
                  f"{escape(str(path))}")
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except sw.SweepError as exc:
        fail_usage("bad sweep", str(exc))
    return st, skipped, progress.ran


def _open_store(setup: Setup, path: Path, resuming: bool, base_yaml: str, key_of):
    """The sweep's store, with the finished cases of the file to resume; exit 2 when that file
    is not a sweep, a warning for each damaged journal chunk (its cases run again)."""
    from .. import store

    st = store.SweepStore(path, solver=setup.solver, plan=setup.plan, config_yaml=base_yaml,
                          command_line=command_line(), key_of=key_of)
    try:
        skipped = st.load_previous() if resuming else 0
    except (OSError, KeyError, ValueError) as exc:  # nothing is written before this succeeds
        fail_usage("bad sweep", f"--resume {path}: not a udrill sweep file ({exc})")
    for chunk in st.damaged:
        err.print(f"[yellow]warning[/yellow]: skipped the damaged journal chunk "
                  f"{escape(str(chunk))}; its cases run again")
    return st, skipped


class Progress:
    """Counts the finished cases, rewrites the sweep file from time to time, and shows a
    rich progress bar on stderr (completed cases, rate, ETA) when stderr is a terminal."""

    def __init__(self, total: int, done: int, quiet: bool, t_start: float):
        self.t_start, self.ran = t_start, 0
        self.last_write, self.interval = time.monotonic(), 10.0
        self.bar = None if quiet or not err.is_terminal else _bar()
        if self.bar is not None:
            self.task = self.bar.add_task("sweep", total=total, completed=done, rate="")

    def __enter__(self):
        if self.bar is not None:
            self.bar.start()
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()

    def recorder(self, st: store.SweepStore):
        def on_done(outputs):
            st.add(outputs)
            if self.ran == 0:
                st.write()  # the plan is on disk with the first chunk
            self.ran += len(outputs)
            if self.bar is not None:
                rate = self.ran / (time.perf_counter() - self.t_start)
                self.bar.update(self.task, advance=len(outputs), rate=f"{rate:.1f} cases/s")
            if time.monotonic() - self.last_write > self.interval:
                t_w = time.monotonic()
                st.write()
                # writing a big sweep takes time: never spend more than ~10 % of it writing
                spent = time.monotonic() - t_w
                self.last_write, self.interval = time.monotonic(), max(10.0, 10 * spent)

        return on_done


def _bar():
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as RichProgress

    return RichProgress(TextColumn("[bold]sweep"), BarColumn(), MofNCompleteColumn(),
                        TextColumn("{task.fields[rate]}"), TimeElapsedColumn(),
                        TimeRemainingColumn(), console=err, transient=False)


def report(st, setup: Setup, path: Path, skipped: int, ran: int, seconds: float,
           as_json: bool) -> None:
    """The sweep's summary (JSON or a table of its first cases); exit 3 if any case failed."""
    failed = int((st.status > 0).sum())
    summary = {"cases": setup.plan.n_cases, "failed": failed, "resumed": skipped, "ran": ran,
               "seconds": seconds, "solver": setup.solver, "output_file": str(path)}
    if as_json:
        print_json(summary)
    else:
        print_table(st, summary)
    if failed:
        err.print(f"[yellow]{failed} case(s) failed[/yellow]: see status/error in "
                  f"{escape(str(path))}")
        raise typer.Exit(EXIT_CASES_FAILED)


def print_table(st, summary: dict) -> None:
    from rich.table import Table

    from ..show import fmt, print_wide
    table = Table(title=f"udrill sweep ({summary['solver']}): {summary['cases']} cases, "
                  f"{summary['failed']} failed, {summary['seconds']:.1f} s",
                  title_justify="left")
    names = [p.name for p in st.params]
    head = st.head(20)
    rows = [s for *_, s in head if s]
    numeric = [k for k, v in (rows[0] if rows else {}).items()
               if isinstance(v, (int, float)) and not isinstance(v, bool) and k != "status"]
    varying = [k for k in numeric if len({r.get(k) for r in rows}) > 1]
    figures = (varying + [k for k in numeric if k not in varying])[:4]
    if "rate_mm_min" in figures and any(p.path == "rock" for p in st.params):
        # a rock sweep (softest rock first): each rate beside the paper's measured one
        figures.insert(figures.index("rate_mm_min") + 1, "measured_rate_mm_min")
        head = [(i, case, status, {**s, "measured_rate_mm_min": _measured(s)})
                for i, case, status, s in head]
    cells = [[str(i), *[fmt(case[p.path]) for p in st.params], str(status),
              *[fmt(s.get(f)) for f in figures]] for i, case, status, s in head]
    for c in ["case", *names, "status", *figures]:
        table.add_column(c, justify="right")
    for row in cells:
        table.add_row(*row)
    if st.n > 20:
        table.caption = f"first 20 of {st.n} cases; all in {summary['output_file']}"
    print_wide(table, stdout())
    err.print(f"result written to {escape(summary['output_file'])}")


def _measured(summary: dict):
    """The measured rate of a drill case's one rock (paper Fig. 13), None if it has none."""
    rows = summary.get("rocks") or []
    return rows[0].get("measured_rate_mm_min") if len(rows) == 1 else None
