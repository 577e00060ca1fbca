"""What every command shares: its options (defined once, as ``Annotated`` aliases), loading
a config or exiting 2 with the table of what is wrong, the one run -> store -> print flow of a
solver command, JSON output, and the SIGTERM handling of long runs.

Exit codes: 0 ok, 1 solver failure, 2 bad config or usage, 3 some sweep cases failed,
130 interrupted.
"""

from __future__ import annotations

import contextlib
import json
import os
import shlex
import signal
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer
from rich.console import Console
from rich.markup import escape

if TYPE_CHECKING:  # the config and the solvers load only when a command runs
    from .. import solvers
    from ..config import ConfigError, DrillConfig

err = Console(stderr=True, highlight=False)

EXIT_OK, EXIT_SOLVER, EXIT_USAGE, EXIT_CASES_FAILED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
PROGRESS_DELAY_S = 1.0  # a live line shows from this long on: a quick run never flashes one

# --------------------------------------------------------------------------- options

ConfigArg = Annotated[Optional[Path], typer.Argument(
    help="Drill config (YAML). Default: the embedded prototype (configs/prototype.yaml).",
    show_default=False)]
SetOpt = Annotated[Optional[list[str]], typer.Option(
    "--set", help="Override a field: dotted.path=value (value read as YAML, units allowed, "
    "e.g. --set drive.voltage='100 V'). Repeatable. Default: none.",
        show_default=False, metavar="PATH=VALUE")]
OutOpt = Annotated[Optional[Path], typer.Option(
    "--out", help="HDF5 result file. Default: runs/<command>-<config>-<UTC time>.h5.",
    show_default=False, metavar="FILE")]
JsonOpt = Annotated[bool, typer.Option(
    "--json", help="Print one JSON object of summary figures on stdout and nothing else. "
    "Default: off (a table).", metavar="", show_default=False)]
NoSaveOpt = Annotated[bool, typer.Option(
    "--no-save", help="Do not write a result file. Default: off.", metavar="", show_default=False)]
PlotOpt = Annotated[bool, typer.Option(
    "--plot", help="Also draw the result's figures (PNG) next to its HDF5 file. Default: off.",
        metavar="", show_default=False)]
JobsOpt = Annotated[int, typer.Option(
    "--jobs", help="Parallel workers, as joblib's n_jobs: N > 0 workers; -1 all cores (loky) "
    "or all workers (dask), -2 all but one, ... 0, and negatives that leave no core, are "
    "refused. Default: -1.", metavar="N", show_default=False)]
BackendOpt = Annotated[str, typer.Option(
    "--backend", help="loky (this machine) | dask (a Dask cluster, see --scheduler). "
    "Default: loky.", metavar="loky|dask", show_default=False)]
SchedulerOpt = Annotated[Optional[str], typer.Option(
    "--scheduler", help="Dask scheduler address tcp://HOST:PORT (with --backend dask).",
    show_default=False, metavar="tcp://HOST:PORT")]
ResultArg = Annotated[Path, typer.Argument(help="A udrill result file (HDF5).",
                                           show_default=False)]

# --------------------------------------------------------------------------- config and usage


def fail_config(exc: ConfigError):
    """Print the rows of a config error (a table on a terminal, plain lines otherwise) and
    exit 2."""
    from rich.table import Table
    if err.is_terminal:
        table = Table(title=exc.title, title_justify="left", show_lines=False, expand=False)
        table.add_column("field", style="bold", overflow="fold")
        table.add_column("given", overflow="fold")
        table.add_column("expected", overflow="fold")
        for path, given, expected in exc.rows:  # user text: never read as rich markup
            table.add_row(escape(path), escape(given), escape(expected))
        err.print(table)
    else:
        sys.stderr.write(exc.format() + "\n")
    raise typer.Exit(EXIT_USAGE)


def fail_usage(title: str, message: str):
    """``title: message`` on stderr (title in red: "bad sweep", "cannot plot"), and exit 2."""
    err.print(f"[red]{escape(title)}[/red]: {escape(message)}")
    raise typer.Exit(EXIT_USAGE)


def load(config: Optional[Path], sets: Optional[list[str]]) -> tuple[DrillConfig, str]:
    """The validated config (with its ``--set`` overrides) and its name, or exit 2."""
    _, cfg, name = load_raw_or_exit(config, sets)
    return cfg, name


def load_raw_or_exit(config: Optional[Path],
                     sets: Optional[list[str]]) -> tuple[dict, DrillConfig, str]:
    """``config.load_raw`` (raw mapping with the overrides, config, name), or exit 2."""
    from ..config import ConfigError, load_raw
    try:
        return load_raw(config, sets or [])
    except ConfigError as exc:
        fail_config(exc)
        raise  # unreachable: fail_config exits


def solver_or_exit(name: str, what: str) -> solvers.Solver:
    from .. import solvers
    try:
        return solvers.get(name)
    except KeyError as exc:
        fail_usage(f"bad {what}", exc.args[0])
        raise  # unreachable


def command_line() -> str:
    return shlex.join(["udrill", *sys.argv[1:]])


def n_workers(jobs: int, backend: str = "loky") -> int:
    """--jobs as joblib's n_jobs (-1 every core or every Dask worker, -2 all but one, ...),
    as a worker count for loky; exit 2 for 0 or a negative count that leaves no core."""
    if jobs == 0:
        fail_usage("bad --jobs", "0 workers; give N > 0, or -1 for all cores, -2 for all "
                   "but one, ...")
    if backend != "loky":
        return jobs
    cores = os.cpu_count() or 1
    n = jobs if jobs > 0 else cores + 1 + jobs
    if n < 1:
        fail_usage("bad --jobs", f"--jobs {jobs} leaves no core of {cores} (the lowest is "
                   f"-{cores}, one worker)")
    return n


# --------------------------------------------------------------------------- output


def print_json(payload: dict) -> None:
    """One JSON object on stdout (NaN and infinities as null)."""
    from .. import store
    sys.stdout.write(json.dumps(store.json_safe(payload)) + "\n")


def stdout() -> Console:
    return Console(highlight=False)


def print_summary(title: str, summary: dict, out_path: Optional[Path]) -> None:
    from ..show import figures_table

    figures_table(title, summary, stdout())
    if out_path is not None:
        err.print(f"result written to {escape(str(out_path))}")


def run(command: str, config: Optional[Path], sets: Optional[list[str]], out: Optional[Path],
        as_json: bool, no_save: bool, plot: bool = False,
        progress: Optional[Callable[..., str]] = None):
    """THE flow of a solver command: load -> solve -> store -> print -> exit code. Returns
    (config, result) when the result's status is 0; exits 1 otherwise.

    ``progress``: for a solver that reports its steps (``solve(cfg, progress=...)``, the
    drill's rocks), turns a step's arguments into the text of the live line ("rock 3/6
    marble"; "" for none)."""
    from .. import solvers, store
    cfg, name = load(config, sets)
    solver = solvers.get(command)
    result = _solve(solver, cfg, quiet=as_json, progress=progress)
    path = None if no_save else _store(command, out or store.default_path(command, name),
                                       cfg, solver, result)
    pngs = _figures(path) if plot and path is not None else []
    summary = result.summary()
    if as_json:
        print_json({**summary, "output_file": str(path) if path else None,
                    **({"figures": pngs} if plot else {})})
    else:
        print_summary(f"udrill {command}", summary, path)
        for png in pngs:
            err.print(f"figure written to {png}")
    if result.status != 0:
        err.print(f"[yellow]warning[/yellow]: {escape(str(result.message))}")
        raise typer.Exit(EXIT_SOLVER)
    return cfg, result


def _solve(solver: solvers.Solver, cfg: DrillConfig, quiet: bool = False,
           progress: Optional[Callable[..., str]] = None):
    from ..config import ConfigError
    try:
        with progress_line(f"udrill {solver.name}: {solver.doc}", quiet) as note:
            if progress is None:
                return solver.solve(cfg)
            return solver.solve(cfg, progress=lambda *step: note(progress(*step)))
    except ConfigError as exc:      # a combination the solver cannot run: the fields to change
        fail_config(exc)
    except (ValueError, ArithmeticError, RuntimeError) as exc:
        if os.environ.get("UDRILL_DEBUG"):
            raise
        err.print(f"[red]solver failed[/red]: {type(exc).__name__}: {escape(str(exc))}")
        raise typer.Exit(EXIT_SOLVER) from None


def _store(command: str, path: Path, cfg: DrillConfig, solver: solvers.Solver, result) -> Path:
    from .. import store
    from ..config import to_yaml
    try:
        return store.write_result(path, kind=command, command_line=command_line(),
                                  config_yaml=to_yaml(cfg), groups=solver.groups(result),
                                  status=result.status, message=result.message)
    except OSError as exc:
        fail_write(path, exc)
        raise  # unreachable


def writable_or_exit(*paths: Path) -> None:
    """Exit 2 at once when one of ``paths`` cannot be written (before a long run, not
    after)."""
    from .. import store

    for path in paths:
        try:
            store.check_writable(path)
        except OSError as exc:
            fail_write(path, exc)


@contextlib.contextmanager
def writing(path: Path, what: str):
    """Hold the OS lock of a file that a long run writes with its journal (sweep, tune):
    exit 2 naming the file and the holder's PID when another process holds it; a write
    that fails inside the block ends as ``fail_write`` says; ``path`` None (nothing written):
    no lock."""
    from .. import store

    if path is None:
        yield
        return
    try:
        with store.locked(path):
            yield
    except store.Locked as exc:
        fail_usage(f"{what} file in use", f"{exc.path} (and its journal) is being written by "
                   f"process {exc.holder}; wait for it, or give another --out")
    except OSError as exc:
        fail_write(path, exc)


def fail_write(path: Path, exc: OSError):
    """A result that cannot be written: a full disk is exit 1 ("no space left", nothing
    left behind), anything else (no such directory, no permission) exit 2."""
    from .. import store

    if store.is_no_space(exc):
        err.print(f"[red]no space left[/red] on the device of {escape(str(path))}; nothing "
                  "was written")
        raise typer.Exit(EXIT_SOLVER)
    err.print(f"[red]cannot write[/red] {escape(str(path))}: {escape(str(exc))}")
    raise typer.Exit(EXIT_USAGE) from None


def _figures(path: Path) -> list[str]:
    from .. import plots

    try:
        return [str(p) for p in plots.plot_file(path)]
    except ValueError as exc:
        err.print(f"[yellow]no figures[/yellow]: {escape(str(exc))}")
        return []


@contextlib.contextmanager
def progress_line(what: str, quiet: bool = False):
    """A live line on stderr (spinner, what runs, elapsed time) while the block runs, when
    stderr is a terminal and the output is not --json; it ticks from the first second on and
    is erased when the block ends (nothing of it stays in the terminal or reaches a pipe).

    Yields ``note(text)``, which shows ``text`` after ``what`` (the step under way, "rock 3/6
    marble"; "" for none); it does nothing when there is no line."""
    if quiet or not err.is_terminal:
        yield lambda text: None
        return
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    with Progress(SpinnerColumn(), TextColumn("{task.description}", markup=False),
                  TimeElapsedColumn(), console=err, transient=True, auto_refresh=False) as bar:
        task = bar.add_task(what, total=None)
        started = time.monotonic()
        stop = _refresh_after(bar, delay=PROGRESS_DELAY_S)

        def note(text: str) -> None:
            bar.update(task, description=f"{what}: {text}" if text else what)
            if time.monotonic() - started >= PROGRESS_DELAY_S:
                bar.refresh()  # at once, not at the next tick

        try:
            yield note
        finally:
            stop()


def _refresh_after(bar, delay: float):
    """Refresh ``bar`` 4 times a second from ``delay`` on, in a daemon thread; returns stop."""
    import threading

    done = threading.Event()

    def loop():
        if done.wait(delay):
            return
        while not done.is_set():
            bar.refresh()
            done.wait(0.25)

    threading.Thread(target=loop, daemon=True).start()
    return done.set


# --------------------------------------------------------------------------- interruption


@contextlib.contextmanager
def interruptible():
    """Inside the block SIGTERM raises KeyboardInterrupt, as Ctrl-C (SIGINT) does, so that a
    run killed by a scheduler stops as an interrupted one (sweep and tune keep what they have
    finished); the previous handler comes back after. ``cli.entry`` runs every command in it."""

    def on_term(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)
