"""``udrill tune``: inverse design. The problem, the evaluations and the solvers are pure
functions of ``ultradrill_cli.tune``; this command does the I/O around them: the history
journal and HDF5 file, the tuned YAML, the table or JSON, the exit code."""

from __future__ import annotations

import contextlib
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer
from rich.markup import escape

from ._common import (
    EXIT_INTERRUPTED,
    EXIT_SOLVER,
    BackendOpt,
    ConfigArg,
    JobsOpt,
    NoSaveOpt,
    SchedulerOpt,
    SetOpt,
    command_line,
    err,
    fail_config,
    fail_usage,
    fail_write,
    load_raw_or_exit,
    n_workers,
    print_json,
    progress_line,
    stdout,
    writable_or_exit,
    writing,
)

if TYPE_CHECKING:
    from .. import tune as tuning

ParamOpt = Annotated[Optional[list[str]], typer.Option(
    "--param", help="NAME[=lo:hi]: a parameter to tune, an alias (voltage, u0, horn_length, "
    "...) or a dotted config path, bounds in SI or with units ('60mm:80mm'). No bounds: the "
    "config's value x 0.5 .. x 1.5. One with --target; one or more with "
    "--maximize/--minimize.", show_default=False, metavar="NAME[=SPEC]")]
TargetOpt = Annotated[Optional[str], typer.Option(
    "--target", help="FIGURE=VALUE: solve for the parameter that puts a summary figure at "
    "VALUE (in the figure's unit or with units: tip_amplitude_m=22um).",
    show_default=False, metavar="FIGURE=VALUE")]
MaximizeOpt = Annotated[Optional[list[str]], typer.Option(
    "--maximize", help="FIGURE to maximize within the bounds, subject to the config's "
    "requirements. Repeatable: two or more --maximize/--minimize in all find the Pareto "
    "front (NSGA-II).", show_default=False, metavar="FIGURE")]
MinimizeOpt = Annotated[Optional[list[str]], typer.Option(
    "--minimize", help="FIGURE to minimize within the bounds, subject to the config's "
    "requirements. Repeatable (see --maximize).", show_default=False, metavar="FIGURE")]
GenerationsOpt = Annotated[int, typer.Option(
    "--generations", help="Pareto front (several objectives): NSGA-II generations (count); "
    "the population is --popsize x parameters, at least 8. Default: 40.", metavar="N",
    show_default=False)]
SolverOpt = Annotated[Optional[str], typer.Option(
    "--solver", help="Solver of the figure (impedance | impact | contact). Default: the one "
    "whose summary holds it.", show_default=False, metavar="NAME")]
MethodOpt = Annotated[Optional[str], typer.Option(
    "--method", help="--target: brentq | toms748 (default brentq). --maximize/--minimize: "
    "local (SLSQP, default) | de (differential evolution, polished by SLSQP); several "
    "objectives: nsga2 (default).", show_default=False, metavar="NAME")]
TolOpt = Annotated[float, typer.Option(
    "--tol", help="--target: relative tolerance on the figure, |F - target| <= tol |target|; "
    "optimization: SLSQP ftol on the scaled objective, and the relative margin by which "
    "requirements are held. Default: 1e-6.", metavar="X", show_default=False)]
MaxEvalsOpt = Annotated[Optional[int], typer.Option(
    "--max-evals", help="Most evaluations (count). Default: 200; with --method de, 60 x "
    "popsize x parameters + 200.", show_default=False, metavar="N")]
ScanOpt = Annotated[int, typer.Option(
    "--scan", help="Points of the bracket scan when the bounds do not bracket the target "
    "(count, ends included). Default: 9.", metavar="N", show_default=False)]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed of --method de and nsga2, and of "
                                      "the --replications (recorded). Default: 0.",
                                      metavar="N", show_default=False)]
PopsizeOpt = Annotated[int, typer.Option("--popsize", help="--method de: population per "
                                         "parameter (count). Default: 15.",
                                         metavar="N", show_default=False)]
PolishOpt = Annotated[bool, typer.Option("--polish/--no-polish", help="--method de: polish "
                                         "the best point with SLSQP. Default: on.",
                                         metavar="", show_default=False)]
ReplicationsOpt = Annotated[int, typer.Option(
    "--replications", help="Evaluate each candidate over R runs from other initial conditions "
    "(the same R for every candidate: common random numbers, seeded by --seed); the figure is "
    "their mean, reported with its standard error. Impact and drill figures. Default: 1.",
    metavar="R", show_default=False)]
ResumeOpt = Annotated[Optional[Path], typer.Option(
    "--resume", help="A tune file (HDF5) of an earlier or interrupted run of the same "
    "problem: its evaluations are reused, not recomputed; it is rewritten with the whole "
    "history.", show_default=False, metavar="FILE.h5")]
OutConfigOpt = Annotated[Optional[Path], typer.Option(
    "--out-config", help="The tuned config (YAML). Default: beside the history file "
    "(--out FILE.h5: FILE.yaml), else runs/tune-<config>-<UTC time>.yaml.", show_default=False,
    metavar="FILE.yaml")]
OutOpt = Annotated[Optional[Path], typer.Option(
    "--out", help="HDF5 history file. Default: runs/tune-<config>-<UTC time>.h5 (with "
    "--resume: the resumed file).", show_default=False, metavar="FILE")]
JsonOpt = Annotated[bool, typer.Option(
    "--json", help="Print one JSON object (parameters found, figure reached, target, "
    "evaluations, converged, files) on stdout and nothing else. Default: off.",
    metavar="", show_default=False)]


def tune(config: ConfigArg = None, param: ParamOpt = None, target: TargetOpt = None,
         maximize: MaximizeOpt = None, minimize: MinimizeOpt = None, solver: SolverOpt = None,
         method: MethodOpt = None, tol: TolOpt = 1e-6, max_evals: MaxEvalsOpt = None,
         scan: ScanOpt = 9, seed: SeedOpt = 0, popsize: PopsizeOpt = 15,
         polish: PolishOpt = True, replications: ReplicationsOpt = 1,
         generations: GenerationsOpt = 40, jobs: JobsOpt = -1, backend: BackendOpt = "loky",
         scheduler: SchedulerOpt = None, resume: ResumeOpt = None,
         out_config: OutConfigOpt = None, set_: SetOpt = None, out: OutOpt = None,
         as_json: JsonOpt = False, no_save: NoSaveOpt = False) -> None:
    """Inverse design: solve for one parameter that puts a figure at a target value
    (bracketed root-finding), or maximize / minimize a figure over several parameters
    within bounds subject to the config's requirements, or find the Pareto front of two or
    more objectives (NSGA-II). Writes the tuned config (YAML; one per Pareto design) and the
    history of every evaluation (HDF5); with --no-save neither, unless --out-config names the
    tuned config's file."""
    from .. import sweep as sw
    from .. import tune as tuning
    t_start = time.perf_counter()
    base_raw, cfg, name = load_raw_or_exit(config, set_)
    resolved = cfg.model_dump(mode="python")
    problem, previous = set_up(base_raw, cfg, resolved, param, resume, dict(
        target=target, maximize=maximize, minimize=minimize, solver=solver, method=method,
        tol=tol, max_evals=max_evals, scan=scan, seed=seed, popsize=popsize, polish=polish,
        backend=backend, replications=replications, generations=generations))
    path, yaml_path = output_paths(name, no_save, out, resume, out_config, problem.mode)
    writable_or_exit(*[p for p in (path, yaml_path) if p is not None])
    live = LiveLine(problem, quiet=as_json)
    with writing(path, "tune"):
        ev = tuning.evaluator(problem, base_raw, resolved, sw.base_yaml(cfg),
                              jobs=n_workers(jobs, backend), backend=backend,
                              scheduler=scheduler, previous=previous,
                              on_batch=lambda rows: (journal(path, rows), live.add(rows)))
        if problem.mode == "pareto":
            run_pareto(problem, ev, path, yaml_path, base_raw, resolved, t_start, as_json, live)
            return
        outcome = solve(problem, ev, path, live=live)
        tuned = tuning.tuned_config_yaml(problem, outcome, base_raw, resolved, command_line())
        result = tuning.result_of(problem, outcome, ev, time.perf_counter() - t_start)
        write_outputs(problem, ev, result, tuned, path, yaml_path)
    report(problem, ev, result, result["output_config"] is not None, as_json)


def output_paths(name: str, no_save: bool, out: Optional[Path], resume: Optional[Path],
                 out_config: Optional[Path], mode: str) -> tuple[Optional[Path], Optional[Path]]:
    """(history file, tuned config file); None for what --no-save does not write."""
    from .. import store

    if no_save and out is not None:
        fail_usage("bad tune", "--no-save and --out exclude each other")
    if no_save and mode == "pareto":
        fail_usage("bad tune", "--no-save with several objectives: the Pareto front is written "
                   "as its history and tuned configs; give --out instead")
    stamp = store.utc_stamp()
    path = None if no_save else out or resume or Path("runs") / f"tune-{name}-{stamp}.h5"
    # the tuned config beside the history file it comes from (the run's outputs together)
    yaml_path = out_config or (None if no_save else
                               path.with_suffix(".yaml") if (out or resume) else
                               Path("runs") / f"tune-{name}-{stamp}.yaml")
    return path, yaml_path


def journal(path: Optional[Path], rows) -> None:
    """Each finished batch of evaluations into the history's journal (not with --no-save)."""
    from .. import tune as tuning

    if path is not None:
        tuning.journal(path, rows)


def set_up(base_raw, cfg, resolved, param, resume, options: dict):
    """The checked problem and the evaluations of the history to resume; exit 2 when
    anything is wrong."""
    from .. import tune as tuning
    from ..config import ConfigError

    try:
        problem = tuning.make_problem(resolved, cfg.requirements, param or [], **options)
        previous = tuning.read_previous(resume) if resume is not None else {}
        tuning.check_bounds(problem, base_raw, resolved)
    except tuning.TuneError as exc:
        fail_usage("bad tune", str(exc))
    except ConfigError as exc:
        fail_config(exc)
    return problem, previous


class LiveLine:
    """The live line of a tune (``progress_line``: on a terminal, from the first second on,
    not with --json): the evaluations so far and the best figure so far (the best feasible
    one; for a target, the closest to it; for a Pareto front, how many are feasible)."""

    def __init__(self, problem: tuning.Problem, quiet: bool):
        self.problem, self.quiet = problem, quiet
        self.n, self.feasible, self.best = 0, 0, None  # best: (score, value)
        self.note = self._none

    @staticmethod
    def _none(text: str) -> None:
        pass

    @contextlib.contextmanager
    def shown(self):
        with progress_line("udrill tune", self.quiet) as note:
            self.note = note
            try:
                yield
            finally:
                self.note = self._none

    def add(self, rows) -> None:
        """A batch of new evaluations (the evaluator's ``on_batch``)."""
        p = self.problem
        for e in rows:
            self.n += 1
            self.feasible += bool(e.ok and e.feasible)
            if not e.ok or (p.goal is None and not e.feasible) or p.mode == "pareto":
                continue
            score = (-abs(e.value - p.goal.value) if p.goal is not None
                     else e.value if p.mode == "maximize" else -e.value)
            if self.best is None or score > self.best[0]:
                self.best = (score, e.value)
        self.note(self.text())

    def text(self) -> str:
        """"12/200 evaluations; best 3.5 W" (short: the figure is the command's own)."""
        from .. import requirements as rq
        from ..show import fmt

        p = self.problem
        done = f"{self.n}/{p.max_evals} evaluations"
        if p.mode == "pareto":
            return f"{done}; {self.feasible} feasible"
        if self.best is None:
            return f"{done}; none feasible yet"
        unit = rq.unit_of(p.figure)
        return (f"{done}; {'closest' if p.goal is not None else 'best'} "
                f"{fmt(self.best[1])}{f' {unit}' if unit else ''}")


def solve(problem: tuning.Problem, ev: tuning.Evaluator, path: Optional[Path], run=None,
          live: Optional[LiveLine] = None):
    """Run the problem (with ``live``'s line on a terminal); on Ctrl-C or SIGTERM keep the
    history so far (unless --no-save) and exit 130."""
    from .. import sweep as sw
    from .. import tune as tuning

    try:
        with live.shown() if live else contextlib.nullcontext():
            return (run or tuning.solve)(problem, ev)
    except KeyboardInterrupt:
        if path is None:
            err.print(f"interrupted after {len(ev.history)} evaluations (--no-save: not kept)")
            raise typer.Exit(EXIT_INTERRUPTED) from None
        _write_history(problem, ev, path, {"converged": False, "message": "interrupted"}, None)
        err.print(f"interrupted after {len(ev.history)} evaluations, kept in "
                  f"{escape(str(path))}; go on with the same command and --resume "
                  f"{escape(str(path))}")
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except sw.SweepError as exc:
        fail_usage("bad tune", str(exc))


def _write_history(problem, ev, path: Path, result: dict, tuned_yaml,
                   extra_groups=None) -> None:
    from .. import tune as tuning

    info = problem.info()
    info.update({k: v for k, v in result.items() if k not in info})
    tuning.write_history(path, command_line=command_line(), config_yaml=ev.base_yaml, ev=ev,
                         info=info, tuned_yaml=tuned_yaml, extra_groups=extra_groups)
    tuning.journal_path(path).unlink(missing_ok=True)


def write_outputs(problem, ev, result: dict, tuned_yaml, path: Optional[Path],
                  yaml_path: Optional[Path]) -> None:
    """The tuned YAML (when converged) and the history file, both atomically; None: not
    written (--no-save)."""
    from .. import store

    if yaml_path is None:
        tuned_yaml = None
    try:
        if tuned_yaml is not None:
            store.atomic_text(yaml_path, tuned_yaml)
        if path is not None:
            _write_history(problem, ev, path, result, tuned_yaml)
    except OSError as exc:
        fail_write(path if path is not None else yaml_path, exc)
    result["output_file"] = str(path) if path is not None else None
    result["output_config"] = str(yaml_path) if tuned_yaml is not None else None


def report(problem, ev, result: dict, wrote_yaml: bool, as_json: bool) -> None:
    """JSON or a table on stdout; exit 1 when not converged, a warning when infeasible."""
    if as_json:
        print_json(result)
    else:
        print_table(result, problem.params)
        if result["output_file"] is not None:
            err.print(f"history written to {escape(result['output_file'])}")
        if wrote_yaml:
            err.print(f"tuned config written to {escape(result['output_config'])}")
    if not result["converged"]:
        err.print(f"[red]tune failed[/red]: {escape(str(result['message']))}")
        raise typer.Exit(EXIT_SOLVER)
    if result["value"] is not None and not result["feasible"]:
        err.print("[yellow]warning[/yellow]: the tuned design violates the config's "
                  "requirements: " + "; ".join(o["message"] for o in result["requirements"]
                                               if not o["passed"]))


def print_table(result: dict, params) -> None:
    from rich.table import Table

    from ..show import fmt, print_wide
    title = (f"udrill tune: {result['mode']} {result['figure']} "
             f"({result['method']}, {result['solver']}): "
             f"{'converged' if result['converged'] else 'NOT converged'}")
    table = Table(title=title, title_justify="left")
    for c in ("", "value", "unit", "bounds / target"):
        table.add_column(c, justify="right" if c == "value" else "left")
    for p in params:
        unit = "" if p.si_unit == "1" else p.si_unit  # the config field's SI unit (V)
        table.add_row(f"{p.name} ({p.path})" if p.name != p.path else p.name,
                      fmt(result["parameters"].get(p.name)), unit, f"[{p.lo:.6g}, {p.hi:.6g}]")
    table.add_row(result["figure"], fmt(result["value"]), result["unit"],
                  "" if result["target"] is None else f"target {result['target']:.8g}")
    if result.get("stderr") is not None:
        table.add_row("standard error", fmt(result["stderr"]), result["unit"],
                      f"over {result['replications']} replications")
    for o in result["requirements"]:
        table.add_row(o["requirement"], fmt(o["value"]), o["unit"],
                      "pass" if o["passed"] else "FAIL")
    table.add_row("evaluations", str(result["evaluations"]), "",
                  f"{result['computed']} computed, {result['resumed']} resumed")
    table.add_row("seconds", f"{result['seconds']:.2f}", "s", "")
    print_wide(table, stdout())


# --------------------------------------------------------------------------- Pareto fronts


def run_pareto(problem, ev, path: Path, yaml_path: Path, base_raw, resolved, t_start,
               as_json: bool, live: Optional[LiveLine] = None) -> None:
    """NSGA-II, then: one tuned YAML per non-dominated design (``<stem>-pareto-<k>.yaml``),
    the history with ``/tune/pareto``, a figure of the front, the table or JSON; exit 1 when
    the run did not complete (budget) or found no feasible design."""
    from .. import explore_plots, store
    from .. import pareto as pa

    front = solve(problem, ev, path, run=pa.solve, live=live)
    result = pa.result_of(problem, front, ev, time.perf_counter() - t_start)
    yamls = pa.tuned_yamls(problem, front, base_raw, resolved, command_line())
    names = [yaml_path.with_name(f"{yaml_path.stem}-pareto-{k:02d}.yaml")
             for k in range(len(yamls))]
    png = path.with_name(f"{path.stem}-pareto.png")
    try:
        for name, text in zip(names, yamls):
            store.atomic_text(name, text)
        info = {k: v for k, v in result.items() if k not in ("front", "objectives")}
        info["front_json"] = json_dumps(result["front"])
        _write_history(problem, ev, path, info, None, pa.front_group(problem, front))
        explore_plots.save(explore_plots.pareto_figure(
            problem.objectives, [pa.objective_values(e, problem.objectives) for e in ev.history
                                 if e.status == 0], front_values(front, problem)), png)
    except OSError as exc:
        fail_write(path, exc)
    result.update(output_file=str(path), output_configs=[str(n) for n in names],
                  figure_file=str(png))
    if as_json:
        print_json(result)
    else:
        print_front(result, problem)
        err.print(f"history written to {path}; front figure {png}")
        if names:
            err.print(f"{len(names)} tuned configs written: {names[0]} ...")
    if not result["converged"]:
        err.print(f"[red]tune failed[/red]: {result['message']}")
        raise typer.Exit(EXIT_SOLVER)


def json_dumps(value) -> str:
    import json

    from .. import store

    return json.dumps(store.json_safe(value))


def front_values(front, problem):
    from .. import pareto as pa

    return [pa.objective_values(e, problem.objectives) for e in front.designs]


def print_front(result: dict, problem) -> None:
    from rich.table import Table

    from ..show import fmt, print_wide
    objs = [o["figure"] for o in result["objectives"]]
    table = Table(title=f"udrill tune: Pareto front of {', '.join(objs)} (nsga2, seed "
                  f"{result['seed']}): {result['message']}", title_justify="left")
    table.add_column("design", justify="right")
    for p in problem.params:
        table.add_column(p.name, justify="right")
    for o in result["objectives"]:
        table.add_column(f"{o['figure']} ({o['sense'][:3]})", justify="right")
    for k, d in enumerate(result["front"]):
        table.add_row(str(k), *[fmt(d["parameters"][p.name]) for p in problem.params],
                      *[fmt(d["objectives"][f]) for f in objs])
    table.caption = (f"{result['evaluations']} evaluations ({result['computed']} computed, "
                     f"{result['resumed']} resumed), {result['seconds']:.1f} s")
    print_wide(table, stdout())
