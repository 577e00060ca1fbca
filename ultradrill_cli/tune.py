"""Inverse design behind ``udrill tune``: the parameters that make a drill do what is needed.

Two problems, both over parameters given like ``sweep``'s (``NAME[=lo:hi]``, a dotted config
path or an alias) and solved in the unit cube of their bounds:

- **target**: one parameter x in [lo, hi] such that a summary figure F(x) equals a value.
  Bracketed root-finding of F(x) - target (``scipy.optimize.brentq`` or ``toms748``); when the
  ends do not bracket a sign change, the bracket is scanned (one parallel batch) for the first
  one. Converged when |F - target| <= tol |target|.
- **maximize / minimize**: a figure over several parameters within their bounds, subject to the
  config's ``requirements:`` ("FIGURE OP VALUE") as inequality constraints. ``local``: SLSQP with
  forward-difference gradients evaluated as one batch per gradient; ``de``: differential
  evolution (seeded, whole populations evaluated as one batch, requirements as an exterior
  penalty), polished by SLSQP.

Every evaluation is one case of ``sweep.run_chunk`` (the same pure case function as ``udrill
sweep``; batches go through ``sweep.execute``: joblib's loky processes or a Dask cluster) and is
keyed by ``sweep.case_key``, so a resumed run takes evaluations from an earlier history instead
of recomputing them. ``make_problem`` checks and assembles a problem, ``evaluator`` and
``solve`` run it, ``tuned_config_yaml`` and ``result_of`` give its outputs: pure functions,
tested in-process. Nothing here prints; the history file (journal and HDF5) is read and
written through ``store``. ``ultradrill_cli.commands.tune`` is the command around them.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import requirements as rq
from . import sweep as sw
from .config import field_unit, set_path, to_yaml, validate

ROOT_METHODS = ("brentq", "toms748")
OPT_METHODS = ("local", "de")
PARETO_METHODS = ("nsga2",)
FAILED_ENERGY = 1e6  # objective of a failed evaluation inside the optimizers (scaled units)
PENALTY = 1e3  # DE: energy added per unit of (relative) requirement violation


class TuneError(ValueError):
    """A tuning problem that cannot be set up (bad --param, --target, figure, method)."""


class BudgetExhausted(RuntimeError):
    """The evaluation budget (--max-evals) is spent."""


# --------------------------------------------------------------------------- problem


@dataclass(frozen=True)
class TuneParam:
    """One tuned parameter: name as given, config path, bounds in SI, the unit given."""

    name: str
    path: str
    lo: float
    hi: float
    unit: str = ""  # base-unit string of the bounds as given ("m"), "" for plain numbers
    start: float | None = None  # the config's value

    def value(self, x: float):
        """The override put into the config for x (SI): a quantity string when the bounds
        carried units, so that the config's validation checks the dimension."""
        x = float(x)
        return f"{x!r} {self.unit}" if self.unit else x

    @property
    def si_unit(self) -> str:
        """The unit of the SI values (x, lo, hi): the config field's ("V", as the sweeps'
        inputs), else the bounds' ("1": a plain number)."""
        return field_unit(self.path) or self.unit or "1"

    def to_dict(self) -> dict:
        return {"name": self.name, "path": self.path, "lo": self.lo, "hi": self.hi,
                "unit": self.si_unit, "start": self.start}


def parse_param(arg: str, resolved: dict) -> tuple[TuneParam, str]:
    """``NAME[=lo:hi]`` -> (TuneParam, default solver). No range: the config's value
    x 0.5 .. x 1.5 (like ``sweep``), clipped to the field's bounds."""
    name, eq, spec = arg.partition("=")
    name = name.strip()
    path, solver = sw.resolve_name(name)
    try:
        current = sw._get(resolved, path)
    except (KeyError, IndexError, TypeError, ValueError):
        raise TuneError(f"--param {name}: {path!r} is not a field of the config") from None
    numeric = isinstance(current, (int, float)) and not isinstance(current, bool)
    if isinstance(current, int) and numeric:
        raise TuneError(f"--param {name}: {path} is a whole number ({current}); tune works on "
                        f"continuous parameters (use udrill sweep for it)")
    if eq:
        parts = spec.split(":")
        if len(parts) != 2:
            raise TuneError(f"--param {name}={spec}: give the bounds as lo:hi (units allowed, "
                            f"e.g. 60mm:80mm)")
        try:
            (lo, ulo), (hi, uhi) = sw._number(parts[0]), sw._number(parts[1])
        except sw.SweepError as exc:
            raise TuneError(f"--param {name}: {exc}") from None
        if ulo != uhi:
            raise TuneError(f"--param {name}: bounds in different units ({ulo!r}, {uhi!r})")
        if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
            raise TuneError(f"--param {name}: need lo < hi, got {parts[0]!r}:{parts[1]!r}")
        unit = ulo
    else:
        if not numeric or not math.isfinite(current):
            raise TuneError(f"--param {name}: the config's value is {current!r}; give bounds "
                            f"NAME=lo:hi")
        lo, hi = sorted((current * (1 - sw.DEFAULT_SPAN), current * (1 + sw.DEFAULT_SPAN)))
        if path in sw.BOUNDS:
            lo, hi = max(lo, sw.BOUNDS[path][0]), min(hi, sw.BOUNDS[path][1])
        if not lo < hi:
            raise TuneError(f"--param {name}: the config's value is {current!r}, so the default "
                            f"range x0.5..x1.5 is empty; give bounds NAME=lo:hi")
        unit = ""
    start = float(current) if numeric and math.isfinite(current) else None
    return TuneParam(name, path, float(lo), float(hi), unit, start), solver


@dataclass(frozen=True)
class Target:
    figure: str
    value: float  # in the figure's unit
    unit: str
    text: str


def parse_target(text: str) -> Target:
    """``FIGURE=VALUE``; VALUE a number in the figure's unit or a quantity with units, converted
    like a requirement's (``tip_amplitude_m=22um``)."""
    figure, eq, value = text.partition("=")
    figure, value = figure.strip(), value.strip()
    if not eq or not figure or not value:
        raise TuneError(f"--target {text!r}: expected FIGURE=VALUE, e.g. resonance_hz=16140 or "
                        f"tip_amplitude_m=22um")
    check_figure(figure, "--target")
    try:
        req = rq.parse(f"{figure} >= {value}")
    except rq.RequirementError as exc:
        what = str(exc).split(": ", 1)[-1].split("; expected")[0]
        raise TuneError(f"--target {text!r}: {what}") from None
    return Target(figure, req.value, req.unit, text)


def check_figure(figure: str, option: str) -> None:
    try:
        rq.check_computed(figure, f"{option} {figure!r}")
    except rq.RequirementError as exc:
        raise TuneError(str(exc)) from None
    if figure not in rq.SOLVER_OF:
        raise TuneError(f"{option} {figure!r}: unknown figure (known: "
                        f"{', '.join(rq.known_figures())})")


# --------------------------------------------------------------------------- evaluations


@dataclass
class Evaluation:
    """One point of the history: inputs, the figure, requirements, feasibility."""

    n: int
    x: tuple[float, ...]  # SI values, one per parameter
    key: str
    status: int  # 0 ok, 1 solver failure, 2 bad config, 3 exception, 4 figure not computed
    error: str
    summary: dict
    value: float  # the tuned figure (nan when not computed)
    feasible: bool
    violation: float  # sum of relative requirement violations (0 when feasible)
    phase: str
    resumed: bool
    seconds: float
    stderr: float = math.nan  # standard error of the mean over the replications (R > 1)

    @property
    def ok(self) -> bool:
        return self.status == 0 and math.isfinite(self.value)


def violation_of(outcomes: list[rq.Outcome]) -> float:
    """Sum over failed requirements of |value - limit| / |limit| (inf when not computed)."""
    total = 0.0
    for o in outcomes:
        if o.passed:
            continue
        if o.value is None:
            return math.inf
        r = o.requirement
        total += abs(o.value - r.value) / (abs(r.value) or 1.0)
    return total


#: initial conditions varied by the replications of a noisy figure (impact and drill)
REPLICATED_PATHS = ("simulation.impact.initial.x0", "simulation.impact.initial.ydot0")


def replication_overrides(resolved: dict, replications: int, seed: int) -> list[dict]:
    """The overrides of each replication: none for the first (the config as given); for
    r >= 1 the block's launch speed and the stem's start scaled by factors in [0.5, 1.5)
    drawn from ``default_rng([seed, r])``. The same list for every candidate: common random
    numbers, so two candidates differ by their parameters, not by their luck."""
    out: list[dict] = [{}]
    for r in range(1, replications):
        rng = np.random.default_rng([seed, r])
        ov = {}
        for path in REPLICATED_PATHS:
            base = sw._get(resolved, path)
            factor = 0.5 + float(rng.random())
            ov[path] = float(base) * factor if base else 0.5 * (factor - 0.5)
        out.append(ov)
    return out


class Evaluator:
    """Runs points (parameter vectors) as sweep cases, once each, keeping the history.

    ``replications`` R > 1: each point is R cases (``replication_overrides``: other initial
    conditions, the same for every point); its figures are the means, its ``stderr`` the
    standard error of the tuned figure's mean.

    ``previous``: key -> (status, error, summary) from an earlier history (``--resume``):
    those points are not recomputed. ``on_batch`` gets each batch of new history rows (the
    CLI journals them). Batches of more than one new point go through ``sweep.execute``;
    single points run in this process.
    """

    def __init__(self, base_raw: dict, resolved: dict, base_yaml: str,
                 params: list[TuneParam], figure: str, solver: str, reqs: list[rq.Requirement],
                 *, jobs: int = 1, backend: str = "loky", scheduler: str | None = None,
                 max_evals: int = 200, previous: dict | None = None,
                 on_batch: Callable[[list[Evaluation]], None] | None = None,
                 replications: int = 1, replication_seed: int = 0,
                 extra_figures: tuple[str, ...] = ()):
        self.base_raw, self.resolved, self.base_yaml = base_raw, resolved, base_yaml
        self.params, self.figure, self.reqs = params, figure, reqs
        # an objective that the main solver's summary holds comes from that solver
        needed = rq.solvers_needed(reqs) | {rq.SOLVER_OF[f] for f in extra_figures
                                            if f in rq.SOLVER_OF and not rq.holds(solver, f)}
        self.solvers = [solver] + sorted(needed - {solver})
        self.solver_tag = "+".join(self.solvers)
        self.extra_figures = tuple(extra_figures)
        self.replications = max(1, int(replications))
        self.reps = replication_overrides(resolved, self.replications, replication_seed)
        if self.replications > 1:  # R = 1 keeps the keys of earlier histories
            self.solver_tag += f"|R{self.replications}s{replication_seed}"
        self.jobs, self.backend, self.scheduler = jobs, backend, scheduler
        self.max_evals = max_evals
        self.previous = previous or {}
        self.on_batch = on_batch
        self.history: list[Evaluation] = []
        self.by_key: dict[str, Evaluation] = {}

    # -- points
    def overrides(self, x) -> dict:
        return {p.path: p.value(v) for p, v in zip(self.params, x)}

    def key(self, x) -> str:
        return sw.case_key(self.base_yaml, self.overrides(x), self.solver_tag)

    @property
    def computed(self) -> int:
        return sum(1 for e in self.history if not e.resumed)

    def one(self, x, phase: str) -> Evaluation:
        return self.batch([x], phase)[0]

    def batch(self, xs, phase: str) -> list[Evaluation]:
        """Evaluate the points xs (SI vectors); each distinct point is run at most once."""
        xs = [tuple(float(v) for v in np.atleast_1d(x)) for x in xs]
        keys = [self.key(x) for x in xs]
        new: dict[str, tuple] = {}
        for x, k in zip(xs, keys):
            if k not in self.by_key and k not in new:
                new[k] = x
        if len(self.history) + len(new) > self.max_evals:
            room = self.max_evals - len(self.history)
            new = dict(list(new.items())[:max(room, 0)])
            self._run(new, phase)
            raise BudgetExhausted(f"the evaluation budget ({self.max_evals}) is spent")
        self._run(new, phase)
        return [self.by_key[k] for k in keys]

    def _run(self, new: dict, phase: str) -> None:
        if not new:
            return
        rows: list[Evaluation] = []
        todo = []
        for k, x in new.items():
            if k in self.previous:
                status, error, summary = self.previous[k]
                rows.append(self._row(x, k, status, error, summary, phase, True, 0.0))
            else:
                todo.append((k, x))
        if todo:
            R = self.replications
            results = {k: {"status": 0, "error": "", "reps": [{} for _ in range(R)],
                           "seconds": 0.0} for k, _ in todo}
            for solver in self.solvers:
                cases = [(i * R + j, k, {**self.overrides(x), **self.reps[j]})
                         for i, (k, x) in enumerate(todo) for j in range(R)
                         if results[k]["status"] == 0]
                for out in self._execute(solver, cases):
                    i, j = divmod(out.index, R)
                    r = results[todo[i][0]]
                    r["seconds"] += out.seconds
                    # a figure in two summaries is the main solver's (the first)
                    rep = r["reps"][j]
                    for n, v in out.summary.items():
                        if not n.startswith("requirement") and (solver == self.solvers[0]
                                                                or n not in rep):
                            rep[n] = v
                    if out.status != 0 and r["status"] == 0:
                        r["status"], r["error"] = out.status, f"{solver}: {out.error}"
            for k, x in todo:
                r = results[k]
                summary = _mean_summary(r["reps"], self.figure) if R > 1 else r["reps"][0]
                rows.append(self._row(x, k, r["status"], r["error"], summary, phase,
                                      False, r["seconds"]))
        order = {k: i for i, k in enumerate(new)}
        rows.sort(key=lambda e: order[e.key])
        for e in rows:
            e.n = len(self.history)
            self.history.append(e)
            self.by_key[e.key] = e
        if self.on_batch is not None:
            self.on_batch(rows)

    def _execute(self, solver: str, cases: list) -> list:
        if not cases:
            return []
        if len(cases) == 1 or self.jobs == 1:
            return sw.run_chunk(self.base_raw, self.resolved, solver, cases, False)
        outs: list = []
        sw.execute(self.base_raw, self.resolved, solver, cases, jobs=self.jobs,
                   backend=self.backend, scheduler=self.scheduler, keep_arrays=False,
                   on_done=outs.extend, chunk=max(1, math.ceil(len(cases) / max(self.jobs, 1))))
        return outs

    def _row(self, x, key, status, error, summary, phase, resumed, seconds) -> Evaluation:
        value = summary.get(self.figure)
        if status == 0 and not (isinstance(value, (int, float)) and not isinstance(value, bool)
                                and math.isfinite(value)):
            status, error = 4, (f"{self.figure} is {value!r}" if self.figure in summary else
                                f"{self.figure} is not in the {self.solvers[0]} summary")
        value = float(value) if status == 0 else math.nan
        if status == 0 and self.reqs:
            outcomes = rq.evaluate(self.reqs, summary)
            feasible, violation = rq.all_pass(outcomes), violation_of(outcomes)
        else:
            feasible, violation = status == 0, (0.0 if status == 0 else math.inf)
        reps = summary.get("replications", {}).get(self.figure) if status == 0 else None
        stderr = (float(np.std(reps, ddof=1) / math.sqrt(len(reps)))
                  if reps and len(reps) > 1 else math.nan)
        return Evaluation(0, tuple(x), key, int(status), error, summary, value, feasible,
                          violation, phase, resumed, seconds, stderr)

    # -- reading the history
    def ok(self) -> list[Evaluation]:
        return [e for e in self.history if e.ok]

    def describe(self, e: Evaluation) -> str:
        return ", ".join(f"{p.name}={_fmt_si(v, p.unit)}" for p, v in zip(self.params, e.x))


def _mean_summary(reps: list[dict], figure: str) -> dict:
    """The summary of a replicated point: each numeric figure's mean over the replications
    (NaN when one lacks it), other entries from the first; ``replications`` keeps the tuned
    figure's values, one per replication."""
    out = dict(reps[0])
    for name, v in reps[0].items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            vals = [r.get(name) for r in reps]
            ok = all(isinstance(w, (int, float)) and not isinstance(w, bool) for w in vals)
            out[name] = float(np.mean(vals)) if ok else math.nan
    vals = [r.get(figure) for r in reps]
    if all(isinstance(w, (int, float)) and not isinstance(w, bool) for w in vals):
        out["replications"] = {figure: [float(w) for w in vals]}
    return out


def _fmt_si(v: float, unit: str = "") -> str:
    return f"{v:.8g}{' ' + unit if unit else ''}"


# --------------------------------------------------------------------------- outcomes


@dataclass
class Outcome:
    """The result of a tuning: the best point, whether it converged, and why not."""

    converged: bool
    best: Evaluation | None
    message: str
    method: str
    iterations: int = 0
    extra: dict = field(default_factory=dict)


def _closest(ev: Evaluator, target: float) -> Evaluation | None:
    ok = ev.ok()
    return min(ok, key=lambda e: abs(e.value - target)) if ok else None


class _Converged(Exception):
    def __init__(self, e: Evaluation):
        self.e = e


def solve_target(ev: Evaluator, target: Target, *, tol: float = 1e-6, method: str = "brentq",
                 scan: int = 9) -> Outcome:
    """Root of F(x) - target over the one parameter's bounds (see the module docstring).

    Converged when |F - target| <= tol * |target| (tol absolute for a zero target). A sign
    change across which F jumps (a mode leaving the band) is reported as not converged.
    """
    from scipy import optimize

    p = ev.params[0]
    ftol = tol * (abs(target.value) or 1.0)
    unit = f" {target.unit}" if target.unit else ""

    def g_of(e: Evaluation) -> float:
        return e.value - target.value

    def g(x: float) -> float:
        e = ev.one((x,), "root")
        if not e.ok:
            raise _Failed(e)
        if abs(g_of(e)) <= ftol:
            raise _Converged(e)
        return g_of(e)

    try:
        ends = ev.batch([(p.lo,), (p.hi,)], "ends")
        hit = [e for e in ends if e.ok and abs(g_of(e)) <= ftol]
        if hit:
            return Outcome(True, hit[0], "target reached at a bound", method)
        bracket = _bracket([e for e in ends if e.ok], g_of)
        if bracket is None and scan > 2:
            inner = np.linspace(p.lo, p.hi, scan)[1:-1]
            scanned = ev.batch([(x,) for x in inner], "scan")
            hit = [e for e in scanned if e.ok and abs(g_of(e)) <= ftol]
            if hit:
                return Outcome(True, min(hit, key=lambda e: abs(g_of(e))), "target reached "
                               "on the scan", method)
            bracket = _bracket([e for e in ends + scanned if e.ok], g_of)
        if bracket is None:
            return Outcome(False, _closest(ev, target.value),
                           _unreachable(ev, target, unit), method)
        a, b = bracket
        root = getattr(optimize, method)
        x, info = root(g, a.x[0], b.x[0], xtol=1e-15 * max(abs(p.lo), abs(p.hi), 1e-300),
                       rtol=4 * np.finfo(float).eps, maxiter=max(ev.max_evals, 1),
                       full_output=True, disp=False)
        e = ev.one((x,), "root")
        if e.ok and abs(g_of(e)) <= ftol:
            return Outcome(True, e, "converged", method, info.iterations)
        lo_, hi_ = sorted((a.x[0], b.x[0]))
        return Outcome(False, _closest(ev, target.value),
                       f"{target.figure} jumps across {p.name} = {_fmt_si(x, p.unit)} instead of "
                       f"crossing {target.value:.8g}{unit} (a mode entering or leaving the band?)"
                       f"; searched {p.name} in [{_fmt_si(lo_, p.unit)}, {_fmt_si(hi_, p.unit)}]",
                       method, info.iterations)
    except _Converged as c:
        return Outcome(True, c.e, "converged", method,
                       sum(1 for e in ev.history if e.phase == "root"))
    except _Failed as f:
        return Outcome(False, _closest(ev, target.value),
                       f"evaluation at {ev.describe(f.e)} failed: {f.e.error}", method)
    except BudgetExhausted as exc:
        return Outcome(False, _closest(ev, target.value), f"not converged: {exc}", method)


class _Failed(Exception):
    def __init__(self, e: Evaluation):
        self.e = e


def _bracket(points: list[Evaluation], g_of) -> tuple[Evaluation, Evaluation] | None:
    """The first adjacent pair (in x) of computed points across which F - target changes sign."""
    pts = sorted(points, key=lambda e: e.x[0])
    for a, b in zip(pts, pts[1:]):
        if np.sign(g_of(a)) * np.sign(g_of(b)) < 0:
            return a, b
    return None


def _unreachable(ev: Evaluator, target: Target, unit: str) -> str:
    p = ev.params[0]
    ok = ev.ok()
    if not ok:
        first = ev.history[0] if ev.history else None
        why = f": {first.error}" if first is not None else ""
        return f"no evaluation of {target.figure} succeeded over {p.name} in " \
               f"[{_fmt_si(p.lo, p.unit)}, {_fmt_si(p.hi, p.unit)}]{why}"
    vals = [e.value for e in ok]
    c = _closest(ev, target.value)
    return (f"target {target.figure} = {target.value:.8g}{unit} is not reached over {p.name} "
            f"in [{_fmt_si(p.lo, p.unit)}, {_fmt_si(p.hi, p.unit)}]: {target.figure} spans "
            f"[{min(vals):.8g}, {max(vals):.8g}]{unit} over {len(ok)} evaluations; closest "
            f"{c.value:.8g}{unit} at {ev.describe(c)}")


STALL = 5  # DE on a noisy figure: generations without an improvement beyond the noise
NOISE_RATIO = 0.5  # |d2 - d1| / max(|d1|, |d2|) above which a step does not resolve a slope


@dataclass(frozen=True)
class Resolution:
    """Whether a forward difference of step ``h`` (unit cube) resolves the figure's slope at a
    point: along each parameter the figure is evaluated at u, u + h, u + 2h; a smooth figure
    changes twice by about the same amount (d1 ~ d2), a noisy one (a chaotic free mass, whose
    figures change with the trajectory) by unrelated amounts."""

    resolved: bool
    ratios: tuple[float, ...]  # |d2 - d1| / max(|d1|, |d2|) per parameter (0 for a smooth one)
    noise: float  # estimated noise of one evaluation, in the figure's unit (0 when resolved)
    stderr: float  # largest standard error over the replications at the point (R > 1)
    detail: str


def fd_resolution(ev: Evaluator, u, x_of, h: float) -> Resolution:
    """Probe the figure at u with steps h and 2h along every parameter (2 d evaluations,
    one batch). Unresolved when the two differences disagree (``NOISE_RATIO``), or, with
    replications, when the standard error of the paired difference f_j(u + h) - f_j(u) over
    the replications j exceeds half its mean: with common random numbers the noise that the
    initial conditions add is the same at both points and cancels; what does not cancel is
    what the step cannot resolve."""
    u = np.clip(np.asarray(u, float), 0.0, 1.0)
    d = len(u)
    pts = [u]
    for i in range(d):
        s = h if u[i] + 2 * h <= 1.0 else -h
        pts += [u + s * np.eye(d)[i], u + 2 * s * np.eye(d)[i]]
    es = ev.batch([x_of(q) for q in pts], "probe")
    if not all(e.ok for e in es):
        bad = next(e for e in es if not e.ok)
        return Resolution(False, (), math.nan, math.nan,
                          f"an evaluation next to the start failed: {bad.error}")

    def reps(e):
        return np.asarray(e.summary.get("replications", {}).get(ev.figure, []), float)

    f0 = es[0].value
    ratios, noises, lines = [], [], []
    worst_se = 0.0
    for i, p in enumerate(ev.params):
        e1, e2 = es[1 + 2 * i], es[2 + 2 * i]
        d1, d2 = e1.value - f0, e2.value - e1.value
        big = max(abs(d1), abs(d2))
        tiny = 1e-12 * max(abs(f0), 1e-300)
        ratio = 0.0 if big <= tiny else abs(d2 - d1) / big
        ratios.append(ratio)
        # three values with independent noise: var(d2 - d1) = 6 sigma^2
        noises.append(abs(d2 - d1) / math.sqrt(6.0))
        r0, r1 = reps(es[0]), reps(e1)
        se = (float(np.std(r1 - r0, ddof=1) / math.sqrt(r0.size))
              if r0.size > 1 and r0.size == r1.size else 0.0)
        worst_se = max(worst_se, se)
        if ratio > NOISE_RATIO or (se > tiny and 2.0 * se > abs(d1)):
            lines.append(f"{p.name}: {ev.figure} changes by {d1:.3g} then {d2:.3g} over two "
                         f"steps of {h:g} of its range"
                         + (f", the first with a standard error of {se:.3g} over the "
                            f"replications" if se > 0 else ""))
    noise = max(max(noises, default=0.0), worst_se * math.sqrt(r0.size) if worst_se else 0.0)
    return Resolution(not lines, tuple(ratios), noise if lines else 0.0, worst_se,
                      "; ".join(lines))


def solve_optimum(ev: Evaluator, sense: int, *, method: str = "local", tol: float = 1e-6,
                  seed: int = 0, popsize: int = 15, polish: bool = True,
                  fd_step: float = 1e-6) -> Outcome:
    """Maximize (sense +1) or minimize (sense -1) the figure over the parameters' box,
    subject to the requirements (see the module docstring). Works in the unit cube.

    Before any gradient step the start is probed (``fd_resolution``): on a figure whose noise
    the finite-difference step cannot resolve, ``local`` refuses (not converged, with the
    measured changes), and ``de`` skips its SLSQP polish and counts its population as
    converged when its spread is within about twice that noise. SLSQP's gradients there are
    noise over 1e-6 (scaled slopes of 1e4-1e5): SLSQP then reports success on a noisy
    "improvement" (scipy 1.17 does so on pure noise), or its QP subproblem breaks down (the
    "Inequality constraints incompatible" of issue 16, from an older scipy's SLSQP; not
    reproduced with scipy 1.17)."""
    from scipy import optimize

    ps = ev.params
    lo = np.array([p.lo for p in ps])
    span = np.array([p.hi - p.lo for p in ps])
    d = len(ps)

    def x_of(u) -> tuple:
        return tuple(lo + span * np.clip(np.asarray(u, float), 0.0, 1.0))

    u0 = np.array([0.5 if p.start is None else min(max((p.start - p.lo) / (p.hi - p.lo), 0.0),
                                                       1.0) for p in ps])
    scale = [1.0]
    margin = tol
    extra: dict = {}
    try:
        e0 = ev.one(x_of(u0), "start")
        if e0.ok and e0.value != 0:
            scale[0] = abs(e0.value)
        res_probe = fd_resolution(ev, u0, x_of, fd_step)
        extra["fd_resolved"] = res_probe.resolved
        extra["noise"] = res_probe.noise
        if not res_probe.resolved:
            extra["noise_detail"] = res_probe.detail

        def phi(e: Evaluation) -> float:
            return -sense * e.value / scale[0] if e.ok else FAILED_ENERGY

        def cons(e: Evaluation) -> np.ndarray:
            out = []
            for r in ev.reqs:
                v = e.summary.get(r.figure) if e.ok else None
                ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                s = 1.0 if r.op in (">", ">=") else -1.0
                # the margin keeps SLSQP's converged point strictly feasible (it lands on an
                # active constraint to ~1e-8, on either side)
                out.append(s * (float(v) - r.value) / (abs(r.value) or 1.0) - margin
                           if ok else -1e3)
            return np.array(out)

        def grad(u) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
            u = np.clip(np.asarray(u, float), 0.0, 1.0)
            steps = [fd_step if u[i] + fd_step <= 1.0 else -fd_step for i in range(d)]
            pts = [u] + [u + steps[i] * np.eye(d)[i] for i in range(d)]
            es = ev.batch([x_of(q) for q in pts], "gradient")
            f0, c0 = phi(es[0]), cons(es[0])
            gf = np.array([(phi(es[i + 1]) - f0) / steps[i] for i in range(d)])
            gc = np.array([(cons(es[i + 1]) - c0) / steps[i] for i in range(d)]).T
            return f0, gf, c0, gc.reshape(len(ev.reqs), d)

        def local(u_start) -> Any:
            constraints = []
            if ev.reqs:
                constraints = [{"type": "ineq", "fun": lambda u: cons(ev.one(x_of(u), "local")),
                                "jac": lambda u: grad(u)[3]}]
            return optimize.minimize(lambda u: phi(ev.one(x_of(u), "local")), u_start,
                                     jac=lambda u: grad(u)[1], method="SLSQP",
                                     bounds=[(0.0, 1.0)] * d, constraints=constraints,
                                     options={"ftol": tol, "maxiter": ev.max_evals})

        if method == "de":
            def energies(U):
                U = np.atleast_2d(U.T if U.ndim == 2 else U[None, :])
                es = ev.batch([x_of(u) for u in U], "de")
                return np.array([phi(e) + PENALTY * min(e.violation, 1e3) if e.ok and
                                 not e.feasible else phi(e) for e in es])

            # leave a quarter of the budget to the polish
            budget = ev.max_evals * (3 if polish else 4) // 4
            maxiter = max(1, budget // max(popsize * d, 1) - 1)
            # a noisy figure: the population never agrees better than its noise, so DE's
            # own test (spread <= tol x mean) would run out of budget; instead stop when the
            # best has not improved by more than the figure's relative noise in STALL
            # generations
            noise_rel = res_probe.noise / scale[0] if not res_probe.resolved else 0.0
            bests: list[float] = []

            def stalled(xk, convergence=None) -> bool:
                ok = [phi(e) for e in ev.history if e.ok and e.feasible]
                bests.append(min(ok) if ok else math.inf)
                return (noise_rel > 0 and len(bests) > STALL
                        and bests[-STALL - 1] - bests[-1] <= noise_rel * abs(bests[-1]))

            res = optimize.differential_evolution(
                energies, [(0.0, 1.0)] * d, seed=seed, popsize=popsize, maxiter=maxiter,
                tol=0.01, polish=False, vectorized=True, updating="deferred",
                init="latinhypercube", x0=u0, callback=stalled if noise_rel > 0 else None)
            extra["de_success"], extra["de_message"] = bool(res.success), str(res.message)
            converged = bool(res.success) or (noise_rel > 0 and len(bests) > STALL
                                              and bests[-STALL - 1] - bests[-1]
                                              <= noise_rel * abs(bests[-1]))
            iterations = int(res.nit)
            if polish and not res_probe.resolved:
                extra["polish_message"] = ("polish skipped: the finite-difference step does "
                                           "not resolve the figure (" + res_probe.detail + ")")
            elif polish:
                start = _best(ev, sense)
                u_start = (np.asarray(start.x) - lo) / span if start is not None else res.x
                pol = local(u_start)
                # the polish can only improve on the population's best (the best of the
                # history is reported); its failure does not undo the global search
                extra["polish_success"], extra["polish_message"] = bool(pol.success), \
                    str(pol.message)
            if not converged:
                extra["message"] = f"differential evolution: {res.message}"
        else:
            if not res_probe.resolved:
                best = _best(ev, sense)
                return Outcome(False, best or _least_violation(ev), (
                    f"not converged: {ev.figure} is noisier than the local method's "
                    f"finite-difference step resolves ({res_probe.detail}); use --method de, "
                    f"and --replications R to average the noise"), method, 0, extra)
            res = local(u0)
            converged, iterations = bool(res.success), int(res.nit)
            extra["message"] = str(res.message)
    except BudgetExhausted as exc:
        best = _best(ev, sense)
        return Outcome(False, best or _least_violation(ev), f"not converged: {exc}" + (
            "" if best else "; " + _infeasible(ev)), method, 0, extra)
    best = _best(ev, sense)
    if best is None:
        return Outcome(False, _least_violation(ev), _infeasible(ev), method, iterations, extra)
    msg = "converged" if converged else "not converged: " + str(extra.get("message"))
    if converged and method == "de" and not res_probe.resolved:
        msg = (f"converged within the figure's noise: no improvement beyond "
               f"{100 * res_probe.noise / scale[0]:.2g} % (the noise next to the start, "
               f"{res_probe.noise:.3g}{_unit(ev.figure)}) in {STALL} generations; polish "
               f"skipped")
    elif converged and extra.get("polish_success") is False:
        msg = f"converged (polish did not improve: {extra['polish_message']})"
    return Outcome(converged, best, msg, method, iterations, extra)


def _best(ev: Evaluator, sense: int) -> Evaluation | None:
    ok = [e for e in ev.ok() if e.feasible]
    return max(ok, key=lambda e: sense * e.value) if ok else None


def _least_violation(ev: Evaluator) -> Evaluation | None:
    ok = ev.ok()
    return min(ok, key=lambda e: e.violation) if ok else None


def _infeasible(ev: Evaluator) -> str:
    c = _least_violation(ev)
    if c is None:
        first = ev.history[0].error if ev.history else ""
        return f"no evaluation succeeded ({len(ev.history)} tried): {first}"
    fails = [o.message for o in rq.evaluate(ev.reqs, c.summary) if not o.passed]
    return (f"no feasible design in {len(ev.history)} evaluations: the closest, at "
            f"{ev.describe(c)}, has {ev.figure} = {c.value:.8g}{_unit(ev.figure)} and "
            f"{'; '.join(fails)}")


def _unit(figure: str) -> str:
    u = rq.unit_of(figure)
    return f" {u}" if u else ""


# --------------------------------------------------------------------------- the whole problem


@dataclass(frozen=True)
class Problem:
    """A tuning problem as the command line states it, checked: what to vary, what to reach
    and how (``make_problem``)."""

    params: tuple[TuneParam, ...]
    mode: str  # target | maximize | minimize
    figure: str
    solver: str
    method: str
    reqs: tuple[rq.Requirement, ...]
    goal: Target | None = None
    tol: float = 1e-6
    max_evals: int = 200
    scan: int = 9
    seed: int = 0
    popsize: int = 15
    polish: bool = True
    replications: int = 1
    #: (figure, +1 maximize / -1 minimize) of every objective; two or more: a Pareto front
    objectives: tuple[tuple[str, int], ...] = ()
    generations: int = 40

    @property
    def solvers(self) -> list[str]:
        needed = rq.solvers_needed(list(self.reqs)) | {
            rq.SOLVER_OF[f] for f, _ in self.objectives[1:] if not rq.holds(self.solver, f)}
        return [self.solver] + sorted(needed - {self.solver})

    def info(self) -> dict:
        """The problem as stored in the ``/tune`` attributes of the history file."""
        out = {"mode": self.mode, "figure": self.figure, "unit": rq.unit_of(self.figure),
               "solver": self.solver, "solvers": self.solvers, "method": self.method,
               "seed": self.seed if self.method == "de" else None, "tol": self.tol,
               "max_evals": self.max_evals,
               "params": json.dumps([p.to_dict() for p in self.params]),
               "requirements": [r.text for r in self.reqs],
               "replications": self.replications,
               "objectives": json.dumps([[f, "maximize" if k > 0 else "minimize"]
                                         for f, k in self.objectives])}
        if self.mode == "pareto":
            out.update(seed=self.seed, popsize=self.popsize, generations=self.generations)
        if self.goal is not None:
            out["target"] = self.goal.value
        return out


def make_problem(resolved: dict, requirements: list[str], param_args: list[str], *,
                 target: str | None = None, maximize: str | None = None,
                 minimize: str | None = None, solver: str | None = None,
                 method: str | None = None, tol: float = 1e-6, max_evals: int | None = None,
                 scan: int = 9, seed: int = 0, popsize: int = 15, polish: bool = True,
                 backend: str = "loky", replications: int = 1,
                 generations: int = 40) -> Problem:
    """Check and assemble a tuning problem; ``TuneError`` says what is wrong. ``maximize``
    and ``minimize`` take one figure or a list: two or more objectives in all make a Pareto
    problem (mode ``pareto``, method ``nsga2``)."""
    from . import solvers

    maxs = [maximize] if isinstance(maximize, str) else list(maximize or [])
    mins = [minimize] if isinstance(minimize, str) else list(minimize or [])
    objectives = tuple([(f.strip(), 1) for f in maxs] + [(f.strip(), -1) for f in mins])
    if len(objectives) >= 2:
        return _pareto_problem(resolved, requirements, param_args, objectives, target,
                               solver=solver, method=method, max_evals=max_evals, seed=seed,
                               popsize=popsize, backend=backend, replications=replications,
                               generations=generations)
    maximize = maxs[0] if maxs else None
    minimize = mins[0] if mins else None
    goals = [g for g in (target, maximize, minimize) if g is not None]
    if len(goals) != 1:
        raise TuneError("give exactly one of --target FIGURE=VALUE, --maximize FIGURE, "
                        "--minimize FIGURE (or two or more --maximize/--minimize for a "
                        "Pareto front)")
    if not param_args:
        raise TuneError("give at least one --param NAME[=lo:hi] (e.g. --param voltage=1:50)")
    params = tuple(parse_param(p, resolved)[0] for p in param_args)
    if len({p.path for p in params}) != len(params):
        raise TuneError("the same parameter is given twice")
    goal, figure, method = _goal(target, maximize, minimize, len(params), method)
    if max_evals is None:
        max_evals = 60 * popsize * len(params) + 200 if method == "de" else 200
    if max_evals < 1 or scan < 2 or popsize < 1 or not tol > 0:
        raise TuneError("--max-evals >= 1, --scan >= 2, --popsize >= 1 and --tol > 0")
    if backend not in ("loky", "dask"):
        raise TuneError(f"--backend must be loky or dask, got {backend!r}")
    try:
        reqs = tuple(rq.parse_all(requirements))
    except rq.RequirementError as exc:
        raise TuneError(f"malformed requirement in the config: {exc}") from None
    mode = "target" if target is not None else "maximize" if maximize is not None else "minimize"
    problem = Problem(params, mode, figure, solver or rq.SOLVER_OF[figure], method, reqs, goal,
                      tol, max_evals, scan, seed, popsize, polish, replications,
                      ((figure, 1 if mode == "maximize" else -1),) if goal is None else ())
    if replications < 1:
        raise TuneError("--replications >= 1")
    if replications > 1 and problem.solver in ("impedance", "contact"):
        raise TuneError(f"--replications varies the free mass's initial conditions; "
                        f"{figure} comes from the {problem.solver} solver, which has none")
    for s in problem.solvers:
        if s not in solvers.names():
            raise TuneError(f"{figure if s == problem.solver else 'a requirement'} needs the "
                            f"{s} solver, not available (known: {', '.join(solvers.names())})")
    return problem


def _pareto_problem(resolved, requirements, param_args, objectives, target, *, solver,
                    method, max_evals, seed, popsize, backend, replications,
                    generations) -> Problem:
    from . import solvers

    if target is not None:
        raise TuneError("--target does not combine with several objectives")
    if not param_args:
        raise TuneError("give at least one --param NAME[=lo:hi]")
    params = tuple(parse_param(p, resolved)[0] for p in param_args)
    if len({p.path for p in params}) != len(params):
        raise TuneError("the same parameter is given twice")
    names = [f for f, _ in objectives]
    if len(set(names)) != len(names):
        raise TuneError("the same figure is given twice as an objective")
    for f, k in objectives:
        check_figure(f, "--maximize" if k > 0 else "--minimize")
    method = method or "nsga2"
    if method not in PARETO_METHODS:
        raise TuneError(f"--method with several objectives: one of "
                        f"{', '.join(PARETO_METHODS)}, got {method!r}")
    if popsize < 2 or generations < 1:
        raise TuneError("--popsize >= 2 and --generations >= 1")
    pop = pareto_population(popsize, len(params))
    if max_evals is None:
        max_evals = pop * (generations + 1)
    if max_evals < 1:
        raise TuneError("--max-evals >= 1")
    if backend not in ("loky", "dask"):
        raise TuneError(f"--backend must be loky or dask, got {backend!r}")
    if replications < 1:
        raise TuneError("--replications >= 1")
    try:
        reqs = tuple(rq.parse_all(requirements))
    except rq.RequirementError as exc:
        raise TuneError(f"malformed requirement in the config: {exc}") from None
    figure = names[0]
    problem = Problem(params, "pareto", figure, solver or rq.SOLVER_OF[figure], method, reqs,
                      None, 1e-6, max_evals, 9, seed, popsize, False, replications,
                      objectives, generations)
    for s in problem.solvers:
        if s not in solvers.names():
            raise TuneError(f"an objective or a requirement needs the {s} solver, not "
                            f"available (known: {', '.join(solvers.names())})")
    return problem


def pareto_population(popsize: int, n_params: int) -> int:
    """NSGA-II's population: --popsize per parameter, at least 8 (an even number)."""
    n = max(8, popsize * n_params)
    return n + (n % 2)


def _goal(target, maximize, minimize, n_params: int, method):
    """(Target or None, figure, method) of the one goal given."""
    if target is not None:
        goal = parse_target(target)
        if n_params != 1:
            raise TuneError(f"--target solves for one parameter; {n_params} given (use "
                            f"--maximize/--minimize for several)")
        method = method or "brentq"
        if method not in ROOT_METHODS:
            raise TuneError(f"--method with --target: one of {', '.join(ROOT_METHODS)}, "
                            f"got {method!r}")
        return goal, goal.figure, method
    figure = (maximize or minimize).strip()
    check_figure(figure, "--maximize" if maximize is not None else "--minimize")
    method = method or "local"
    if method not in OPT_METHODS:
        raise TuneError(f"--method with --maximize/--minimize: one of "
                        f"{', '.join(OPT_METHODS)}, got {method!r}")
    return None, figure, method


def check_bounds(problem: Problem, base_raw: dict, resolved: dict) -> None:
    """Both bounds of every parameter make a valid config (a length given in volts is caught
    here, before anything runs); raises ``ConfigError``."""
    for p in problem.params:
        for x in (p.lo, p.hi):
            raw = copy.deepcopy(base_raw)
            set_path(raw, resolved, p.path, p.value(x), f"--param {p.name}")
            validate(raw)


def evaluator(problem: Problem, base_raw: dict, resolved: dict, base_yaml: str,
              **kwargs) -> Evaluator:
    """The Evaluator of a problem (``kwargs``: jobs, backend, scheduler, previous,
    on_batch)."""
    kwargs.setdefault("replications", problem.replications)
    kwargs.setdefault("extra_figures", tuple(f for f, _ in problem.objectives[1:]))
    kwargs.setdefault("replication_seed", problem.seed)
    return Evaluator(base_raw, resolved, base_yaml, list(problem.params), problem.figure,
                     problem.solver, list(problem.reqs), max_evals=problem.max_evals, **kwargs)


def solve(problem: Problem, ev: Evaluator) -> Outcome:
    """Run the problem's method on the evaluator."""
    if problem.goal is not None:
        return solve_target(ev, problem.goal, tol=problem.tol, method=problem.method,
                            scan=problem.scan)
    return solve_optimum(ev, 1 if problem.mode == "maximize" else -1, method=problem.method,
                         tol=problem.tol, seed=problem.seed, popsize=problem.popsize,
                         polish=problem.polish)


def tuned_config_yaml(problem: Problem, outcome: Outcome, base_raw: dict, resolved: dict,
                      command_line: str) -> str | None:
    """The tuned config (YAML, headed by how it was found), or None when not converged."""
    best = outcome.best
    if not outcome.converged or best is None:
        return None
    raw = copy.deepcopy(base_raw)
    for p, x in zip(problem.params, best.x):
        set_path(raw, resolved, p.path, p.value(x))
    target = f", target {problem.goal.value!r}" if problem.goal is not None else ""
    head = (f"# tuned by: {command_line}\n# {problem.figure} = {best.value!r}"
            f"{_unit(problem.figure)} ({problem.mode}{target}); "
            + ", ".join(f"{p.path} = {x!r}" for p, x in zip(problem.params, best.x)) + "\n")
    return head + to_yaml(validate(raw))


def result_of(problem: Problem, outcome: Outcome, ev: Evaluator, seconds: float) -> dict:
    """The figures of a finished tuning (``udrill tune --json``, the history's attributes)."""
    best, ps = outcome.best, problem.params
    return {
        "mode": problem.mode, "figure": problem.figure, "unit": rq.unit_of(problem.figure),
        "value": best.value if best is not None else None,
        "stderr": best.stderr if best is not None and math.isfinite(best.stderr) else None,
        "replications": problem.replications,
        "target": problem.goal.value if problem.goal is not None else None,
        "parameters": {p.name: x for p, x in zip(ps, best.x)} if best is not None else {},
        "paths": {p.name: p.path for p in ps},
        "bounds": {p.name: [p.lo, p.hi] for p in ps},
        "converged": outcome.converged, "message": outcome.message,
        "feasible": bool(best.feasible) if best is not None else False,
        "method": problem.method, "seed": problem.info()["seed"], "solver": problem.solver,
        "evaluations": len(ev.history), "computed": ev.computed,
        "resumed": len(ev.history) - ev.computed, "iterations": outcome.iterations,
        "seconds": seconds,
        "requirements": [o.as_dict() for o in rq.evaluate(list(problem.reqs), best.summary)]
        if best is not None and problem.reqs else [],
    }


# --------------------------------------------------------------------------- history files

def history_record(e: Evaluation) -> dict:
    from .store import json_safe

    return {"n": e.n, "x": list(e.x), "key": e.key, "status": e.status, "error": e.error,
            "summary_json": json.dumps(json_safe(e.summary)), "phase": e.phase,
            "seconds": e.seconds}


def journal_path(path: Path) -> Path:
    return path.with_name(path.name + ".journal")


def journal(path: Path, rows: list[Evaluation]) -> None:
    """Append a batch of evaluations to the journal of the history file ``path`` (one JSON
    line each, synced: an interruption, even SIGKILL, loses no finished evaluation)."""
    from . import store

    store.append_lines(journal_path(path), [json.dumps(history_record(e)) for e in rows])


def read_previous(path: Path) -> dict:
    """key -> (status, error, summary) of every evaluation in a tune file's history (the HDF5
    file and, when an interrupted run left it, its journal)."""
    from . import store

    out: dict = {}
    if path.exists():
        try:
            cols = store.read_table(path, "tune/history",
                                    ("key", "status", "error", "summary_json"))
        except KeyError:
            raise TuneError(f"--resume {path}: not a udrill tune file "
                            "(no /tune/history)") from None
        except OSError as exc:
            raise TuneError(f"--resume {path}: not a udrill tune file ({exc})") from None
        for k, s, err, sj in zip(*cols):
            out[k] = (int(s), err, json.loads(sj) if sj else {})
    for line in store.read_lines(journal_path(path)):
        try:
            r = json.loads(line)
        except ValueError:
            continue  # a line cut by SIGKILL
        out[r["key"]] = (int(r["status"]), r["error"], json.loads(r["summary_json"]))
    if not out and not path.exists():
        raise TuneError(f"--resume {path}: no such file")
    return out


def write_history(path: Path, *, command_line: str, config_yaml: str, ev: Evaluator,
                  info: dict, tuned_yaml: str | None, extra_groups: dict | None = None) -> Path:
    """The tune file, through ``store.write_result`` (provenance, base config, atomic):
    ``/tune`` attrs (problem, method, seed, result), ``/tune/tuned_config`` (YAML, when
    converged) and ``/tune/history`` (one dataset per column on the ``evaluation``
    dimension)."""
    from . import store

    groups = {"tune": ({}, {}, info), "tune/history": _history_columns(ev),
              **(extra_groups or {})}
    texts = {"tune/tuned_config": tuned_yaml} if tuned_yaml is not None else {}
    return store.write_result(path, kind="tune", command_line=command_line,
                              config_yaml=config_yaml, groups=groups, texts=texts)


def _history_columns(ev: Evaluator) -> tuple[dict, dict, None]:
    from .store import Var, json_safe, unit_of_figure

    hist = ev.history
    dims = ("evaluation",)

    def col(data, units, long_name, dtype):
        return Var(np.asarray(list(data), dtype=dtype).reshape(len(hist)), units, dims,
                   long_name)

    cols = {}
    for j, p in enumerate(ev.params):
        cols[f"input_{p.name}"] = col((e.x[j] for e in hist), p.si_unit, f"input {p.path}",
                                      "f8")
    cols[ev.figure] = col((e.value for e in hist), unit_of_figure(ev.figure),
                          f"{ev.figure} (the tuned figure)", "f8")
    for f in ev.extra_figures:
        if f not in cols:
            cols[f] = col((_num(e.summary.get(f)) for e in hist), unit_of_figure(f),
                          f"{f} (an objective)", "f8")
    for r in ev.reqs:
        if r.figure not in cols:
            cols[r.figure] = col((_num(e.summary.get(r.figure)) for e in hist),
                                 unit_of_figure(r.figure),
                                 f"{r.figure} (requirement {r.text!r})", "f8")
    spec = [("stderr", lambda e: e.stderr, unit_of_figure(ev.figure),
             f"standard error of {ev.figure} over the replications", "f8"),
            ("feasible", lambda e: int(e.feasible), "1", "1 when every requirement holds",
             "i1"),
            ("violation", lambda e: e.violation, "1", "sum of relative requirement violations",
             "f8"),
            ("status", lambda e: e.status, "1", "0 ok, 1 solver failure, 2 bad config, "
             "3 exception, 4 figure not computed", "i1"),
            ("error", lambda e: e.error, "", "error message", str),
            ("phase", lambda e: e.phase, "", "ends, scan, root, start, gradient, local, de",
             str),
            ("resumed", lambda e: int(e.resumed), "1",
             "1 when taken from an earlier history, not recomputed", "i1"),
            ("key", lambda e: e.key, "", "sweep.case_key of the evaluation", str),
            ("seconds", lambda e: e.seconds, "s", "wall time (not a result)", "f8"),
            ("summary_json", lambda e: json.dumps(json_safe(e.summary)), "",
             "the evaluation's summary figures, exactly", str)]
    for name, get, units, long_name, dtype in spec:
        cols[name] = col((get(e) for e in hist), units, long_name, dtype)
    return {"evaluation": Var(np.arange(len(hist)), "1", dims, "evaluation")}, cols, None


def _num(v) -> float:
    ok = isinstance(v, (int, float)) and not isinstance(v, bool)
    return float(v) if ok else math.nan
