"""Parameter spaces and the case runner behind ``udrill sweep`` and ``udrill batch``.

A sweep is a base config, a list of parameters (dotted config paths or short aliases) with
their values, a plan (full grid, Latin hypercube or Sobol), and a solver from the registry.
Each case is a pure function of (base config, overrides, solver): ``run_chunk`` returns plain
data, so joblib's loky workers or a Dask cluster can run it unchanged; only the parent writes.

Nothing here touches files or the terminal; ``store.SweepStore`` keeps the results.
"""

from __future__ import annotations

import copy
import hashlib
import importlib.util
import itertools
import json
import math
import os
import time
import traceback
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import solvers
from .aliases import ALIASES  # noqa: F401  (alias -> (dotted path, default solver))
from .config import ConfigError, set_path, to_yaml, validate
from .parallel import _quiet_loky_abort, _watch_parent, run_loky  # noqa: F401

#: bounds that a default range (no SPEC) is clipped to, by path
BOUNDS = {"free_mass.alpha1": (0.0, 1.0), "free_mass.alpha2": (0.0, 1.0)}
DEFAULT_SPAN = 0.5  # default range: the config's value x (1 -/+ 0.5)
DEFAULT_POINTS = 5
SERIAL_BELOW_S = 2.0  # estimated serial time under which a sweep is not worth new processes
BACKENDS = ("loky", "dask")
MAX_CASES = 10_000_000  # refused from the spec, before a single value or case is built


class SweepError(ValueError):
    """A sweep that cannot be set up (bad --param, unknown solver, ...)."""


@dataclass(frozen=True)
class Param:
    """One swept parameter: its name as given, its config path, and its values."""

    name: str
    path: str
    values: tuple  # floats (SI) or strings (units, library names)
    log: bool = False
    spec: str = ""

    @property
    def numeric(self) -> bool:
        return all(isinstance(v, (int, float)) for v in self.values)


CHAIN = ["impedance", "impact", "contact", "drill"]  # order of the solvers along the chain


def resolve_name(name: str) -> tuple[str, str]:
    """(config path, default solver) of a --param NAME (an alias or a dotted path)."""
    if name in ALIASES:
        return ALIASES[name]
    head = name.split(".")[0].split("[")[0]
    if name.startswith("simulation.impact") or head in ("free_mass", "stem", "environment"):
        return name, "impact"
    if head in ("rock", "calibration"):
        return name, "drill"
    return name, "impedance"


def default_solver(solvers_of_params: list[str]) -> str:
    """The solver furthest along the chain among the parameters' defaults."""
    return max(solvers_of_params, key=lambda s: CHAIN.index(s) if s in CHAIN else -1)


def _get(tree: Any, path: str):
    from .config import _split_path

    node = tree
    for p in _split_path(path):
        node = node[p]
    return node


def _number(text: str) -> tuple[float, str]:
    """A spec endpoint: (SI magnitude, base-unit string or '')."""
    text = text.strip()
    try:
        return float(text), ""
    except ValueError:
        pass
    from .units import registry

    try:
        q = registry().Quantity(text).to_base_units()
    except Exception as exc:  # pint raises many kinds; all mean "not a quantity"
        raise SweepError(f"cannot read {text!r} as a number with units") from exc
    # 15 digits: "10 um" is 1e-05 m, not pint's 9.999999999999999e-06
    return float(f"{q.magnitude:.15g}"), f"{q.units:~}".replace(" ", "")


def parse_param(arg: str, resolved: dict) -> tuple[Param, str | None]:
    """Parse ``NAME[=SPEC]`` against the resolved base config (a dict of it).

    SPEC: ``lo:hi:n`` (linear), ``lo:hi:n:log``, or a list ``a,b,c``; units allowed. With no
    SPEC: the config's value x (1 - 0.5, 1 + 0.5) in 5 linear steps, clipped to the field's
    bounds (restitutions to [0, 1]); for ``rock``, the six rocks of the library. Rocks are
    ordered softest first (``config.rocks_by_hardness``), however they are given.
    """
    name, eq, spec = arg.partition("=")
    name = name.strip()
    path, solver = resolve_name(name)
    try:
        current = _get(resolved, path)
    except (KeyError, IndexError, TypeError, ValueError):
        raise SweepError(f"--param {name}: {path!r} is not a field of the config") from None
    if not eq:
        if path == "rock":
            from .config import rock_library, rocks_by_hardness

            return Param(name, path, tuple(rocks_by_hardness(rock_library())),
                         spec="all rocks"), solver
        if not isinstance(current, (int, float)) or isinstance(current, bool):
            raise SweepError(f"--param {name}: the config's value is {current!r}; give a range "
                             f"NAME=lo:hi:n or a list NAME=a,b,c")
        lo, hi = current * (1 - DEFAULT_SPAN), current * (1 + DEFAULT_SPAN)
        if path in BOUNDS:
            lo, hi = max(lo, BOUNDS[path][0]), min(hi, BOUNDS[path][1])
        values = np.linspace(lo, hi, DEFAULT_POINTS)
        if isinstance(current, int):
            values = np.unique(np.round(values).astype(int))
        return Param(name, path, tuple(v.item() for v in values),
                     spec=f"default: {lo:g}:{hi:g}:{len(values)}"), solver
    spec = spec.strip()
    parts = spec.split(":")
    if len(parts) in (3, 4) and "," not in spec:
        (lo, ulo), (hi, uhi) = _number(parts[0]), _number(parts[1])
        if ulo != uhi:
            raise SweepError(f"--param {name}: endpoints in different units ({ulo!r}, {uhi!r})")
        try:
            n = int(parts[2])
        except ValueError:
            raise SweepError(f"--param {name}: n must be a whole number, "
                             f"got {parts[2]!r}") from None
        if n < 1:
            raise SweepError(f"--param {name}: n must be >= 1")
        if n > MAX_CASES:
            raise SweepError(f"--param {name}: {n} values is over the cap of {MAX_CASES} "
                             f"cases of a sweep")
        log = len(parts) == 4
        if log and parts[3].strip() != "log":
            raise SweepError(f"--param {name}: the 4th field must be 'log', got {parts[3]!r}")
        if log and (lo <= 0 or hi <= 0):
            raise SweepError(f"--param {name}: a log range needs positive endpoints")
        grid = np.geomspace(lo, hi, n) if log else np.linspace(lo, hi, n)
        values = tuple(f"{float(f'{v:.15g}')!r} {ulo}" if ulo else float(v) for v in grid)
        if isinstance(current, int) and not isinstance(current, bool) and not ulo:
            values = tuple(int(round(v)) for v in grid)
        return Param(name, path, values, log=log, spec=spec), solver
    items = [s.strip() for s in spec.split(",") if s.strip()]
    if not items:
        raise SweepError(f"--param {name}: empty list")
    values = []
    for item in items:
        try:
            v = float(item)
            values.append(int(v) if isinstance(current, int) and v.is_integer() else v)
        except ValueError:
            values.append(item)
    if path == "rock":  # rocks run, and are tabled and plotted, softest first
        from .config import rocks_by_hardness

        values = rocks_by_hardness(values)
    return Param(name, path, tuple(values), spec=spec), solver


def _hopeless(expected: str) -> bool:
    """Whether a field's own error means no case could use the value: a wrong dimension,
    text that is not a quantity, or a name that is not in the library."""
    return ("which is [" in expected or "could not read" in expected
            or expected.startswith("unknown "))


def check_values(base_raw: dict, resolved: dict, params: list[Param]) -> None:
    """Refuse, before any case runs, a parameter value that no case could use (``10 kg`` for
    a length, an unknown rock), and a parameter none of whose values is valid. A value that
    is merely out of range (a restitution of 1.5) stays a failed case: a failed case is
    data. Ranges share one unit, so only their ends are checked."""
    for p in params:
        values = ([p.values[0], p.values[-1]] if p.spec and ":" in p.spec and "," not in p.spec
                  else list(dict.fromkeys(p.values)))
        bad = []
        for v in values:
            raw = copy.deepcopy(base_raw)
            try:
                set_path(raw, resolved, p.path, v)
                validate(raw)
            except ConfigError as exc:
                own = [e for path_, _, e in exc.rows if path_ == p.path
                       or path_.startswith(p.path + ".")]
                if any(_hopeless(e) for e in own):
                    raise SweepError(f"--param {p.name}: value {v!r} cannot be used: "
                                     f"{own[0][:200]}") from None
                bad.append((v, (own or [e for *_, e in exc.rows])[0]))
        if bad and len(bad) == len(values):
            v, why = bad[0]
            raise SweepError(f"--param {p.name}: none of its values is valid (e.g. {v!r}: "
                             f"{why[:200]})")


@dataclass(frozen=True)
class Plan:
    """The cases of a sweep, generated on demand from a small design matrix.

    ``design`` has one row per case and one column per parameter: value indices for a grid,
    the unit-cube sample for lhs/sobol. Storing it (``/sweep/design``) lets the plan be rerun
    exactly, whatever the version of scipy.
    """

    params: tuple[Param, ...]
    sample: str
    n: int | None
    seed: int | None
    design: np.ndarray = field(repr=False)

    @property
    def n_cases(self) -> int:
        return int(self.design.shape[0])

    def case(self, i: int) -> dict:
        """The overrides (config path -> value) of case i."""
        row = self.design[i]
        out = {}
        for p, x in zip(self.params, row):
            if self.sample == "grid":
                out[p.path] = p.values[int(x)]
                continue
            ranged = p.numeric and len(p.values) >= 2 and p.spec and ":" in p.spec
            if ranged:
                lo, hi = float(p.values[0]), float(p.values[-1])
                v = lo * (hi / lo) ** x if p.log else lo + (hi - lo) * x
                out[p.path] = int(round(v)) if isinstance(p.values[0], int) else float(v)
            else:
                out[p.path] = p.values[min(int(x * len(p.values)), len(p.values) - 1)]
        return out

    @property
    def cases(self) -> list[dict]:
        return [self.case(i) for i in range(self.n_cases)]

    def to_json(self) -> str:
        """The parameters and the design's recipe (the design itself is stored apart)."""
        return json.dumps({
            "params": [{"name": p.name, "path": p.path, "values": list(p.values),
                        "log": p.log, "spec": p.spec} for p in self.params],
            "sample": self.sample, "n": self.n, "seed": self.seed, "n_cases": self.n_cases,
        })

    @classmethod
    def from_json(cls, text: str, design) -> Plan:
        d = json.loads(text)
        params = tuple(Param(p["name"], p["path"], tuple(p["values"]), p["log"], p["spec"])
                       for p in d["params"])
        return cls(params, d["sample"], d["n"], d["seed"], np.asarray(design))


def make_plan(params: list[Param], sample: str = "grid", n: int | None = None,
              seed: int | None = None) -> Plan:
    """Full grid, or n cases of a Latin hypercube / scrambled Sobol design over the ranges.

    For lhs and sobol, a numeric parameter given as a range is sampled continuously between
    its ends (log-uniformly for a log range); a list or a categorical parameter by index.
    """
    if not params:
        raise SweepError("no --param given")
    if sample == "grid":
        sizes = [len(p.values) for p in params]
        total = math.prod(sizes)
        if total > MAX_CASES:
            raise SweepError(f"the grid has {total} cases, over the cap of {MAX_CASES}; use "
                             f"--sample lhs|sobol --n N")
        design = np.stack(np.unravel_index(np.arange(total), sizes), axis=1).astype(np.int32)
        return Plan(tuple(params), "grid", None, None, design)
    if sample in SENSITIVITY_SAMPLES:
        return _sensitivity_plan(params, sample, n, seed)
    if sample not in ("lhs", "sobol"):
        raise SweepError(f"--sample must be grid, lhs, sobol, saltelli or morris, "
                         f"got {sample!r}")
    if not n or n < 1:
        raise SweepError(f"--sample {sample} needs --n N (number of cases)")
    if n > MAX_CASES:
        raise SweepError(f"--n {n} is over the cap of {MAX_CASES} cases of a sweep")
    from scipy.stats import qmc

    seed = 0 if seed is None else seed
    d = len(params)
    engine = qmc.LatinHypercube(d=d, seed=seed) if sample == "lhs" else qmc.Sobol(
        d=d, scramble=True, seed=seed)
    return Plan(tuple(params), sample, n, seed, engine.random(n))


#: designs made for ``udrill sensitivity``: --n is the base sample (saltelli: N (d + 2) cases,
#: first-order and total Sobol indices) or the number of trajectories (morris: N (d + 1) cases)
SENSITIVITY_SAMPLES = ("saltelli", "morris")
MORRIS_LEVELS = 4


def _sensitivity_plan(params: list[Param], sample: str, n: int | None,
                      seed: int | None) -> Plan:
    """A Saltelli (Sobol-sequence) or Morris design in the unit cube, drawn by SALib; every
    parameter must be a numeric range ``lo:hi:n`` (its n is not used)."""
    if importlib.util.find_spec("SALib") is None:
        raise SweepError(f"--sample {sample} needs SALib: pip install 'ultradrill-cli[explore]'")
    bad = [p.name for p in params
           if not (p.numeric and len(p.values) >= 2 and ":" in p.spec)]
    if bad:
        raise SweepError(f"--sample {sample}: every --param must be a range of plain SI "
                         f"numbers NAME=lo:hi:n (no units) or have no SPEC; not "
                         f"{', '.join(bad)}")
    if not n or n < 2:
        raise SweepError(f"--sample {sample} needs --n N >= 2 ("
                         + ("base sample, a power of 2: N (d + 2) cases)" if sample == "saltelli"
                            else "trajectories: N (d + 1) cases)"))
    if sample == "saltelli" and n & (n - 1):
        raise SweepError(f"--sample saltelli: --n must be a power of 2 (the Sobol sequence's "
                         f"balance), got {n}")
    seed = 0 if seed is None else seed
    problem = unit_problem(len(params))
    if sample == "saltelli":
        from SALib.sample import sobol as salib_sobol

        design = salib_sobol.sample(problem, n, calc_second_order=False, scramble=True,
                                    seed=seed)
    else:
        from SALib.sample import morris as salib_morris

        design = salib_morris.sample(problem, n, num_levels=MORRIS_LEVELS, seed=seed)
    return Plan(tuple(params), sample, n, seed, np.asarray(design, dtype=float))


def unit_problem(d: int) -> dict:
    """SALib's problem over the unit cube of d parameters (the design's own coordinates)."""
    return {"num_vars": d, "names": [f"x{i}" for i in range(d)], "bounds": [[0.0, 1.0]] * d}


def case_key(base_yaml: str, overrides: dict, solver: str) -> str:
    """The identity of a case: a hash of its resolved config (base + overrides) and solver."""
    blob = json.dumps({"base": base_yaml, "set": overrides, "solver": solver}, sort_keys=True,
                      default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


@dataclass
class CaseOutput:
    """What one case sends back: plain data only (picklable, JSON-friendly)."""

    index: int
    key: str
    status: int  # 0 ok, 1 solver reported failure, 2 bad config, 3 exception
    summary: dict
    error: str = ""
    trace: str = ""
    arrays: dict = field(default_factory=dict)  # name -> (ndarray, units)
    seconds: float = 0.0


def _arrays_of(solver, result) -> dict:
    out = {}
    for gname, (coords, variables, _) in solver.groups(result).items():
        for name, var in list(coords.items()) + list(variables.items()):
            data = np.asarray(var.data)
            if data.dtype.kind in "fiu":
                out[f"{gname}/{name}"] = (data, var.units)
    return out


def _shared_solve(solver_name: str, overrides: dict, cfg, shared: dict | None):
    """Impedance cases that differ only in the drive level share one model solve (the model
    is linear in the voltage): the sweep is vectorized across those cases."""
    if shared is None or solver_name != "impedance":
        return None, None
    from .transducer import DRIVE_LEVEL_PATHS

    model_key = json.dumps({k: v for k, v in overrides.items() if k not in DRIVE_LEVEL_PATHS},
                           sort_keys=True, default=str)
    base = shared.get(model_key)
    if base is None:
        return None, model_key
    return base.at_voltage(cfg.drive.peak_voltage), model_key


def run_case(base_raw: dict, resolved: dict, overrides: dict, solver_name: str, index: int,
             key: str, keep_arrays: bool, shared: dict | None = None) -> CaseOutput:
    """One case, as a pure function: never raises; a failure is data.

    ``shared``: a per-chunk cache that lets cases differing only in the drive level reuse one
    impedance solve.
    """
    t0 = time.perf_counter()
    try:
        raw = copy.deepcopy(base_raw)
        for path, value in overrides.items():
            set_path(raw, resolved, path, value)
        cfg = validate(raw)
    except ConfigError as exc:
        return CaseOutput(index, key, 2, {}, exc.format(), "", {}, time.perf_counter() - t0)
    solver = solvers.get(solver_name)
    try:
        result, model_key = _shared_solve(solver_name, overrides, cfg, shared)
        if result is None:
            result = solver.solve(cfg)
            if model_key is not None:
                shared[model_key] = result
        summary = result.summary()
        arrays = _arrays_of(solver, result) if keep_arrays else {}
        status = 0 if getattr(result, "status", 0) == 0 else 1
        msg = "" if status == 0 else str(getattr(result, "message", ""))
        if cfg.requirements:
            summary = dict(summary)
            summary.update(requirement_columns(cfg.requirements, summary, solver_name))
        return CaseOutput(index, key, status, summary, msg, "", arrays, time.perf_counter() - t0)
    except ConfigError as exc:  # a combination the solver cannot run: a bad config, as above
        return CaseOutput(index, key, 2, {}, exc.format(), "", {}, time.perf_counter() - t0)
    except Exception as exc:  # a failing case never stops the sweep
        return CaseOutput(index, key, 3, {}, f"{type(exc).__name__}: {exc}",
                          traceback.format_exc(), {}, time.perf_counter() - t0)


def requirement_columns(texts: list[str], summary: dict, solver_name: str) -> dict:
    """Pass/fail of each design requirement on a case's summary: ``requirement_K`` is 1 (pass),
    0 (fail) or None (needs another solver, or malformed); ``requirements_pass`` is 1 when
    all that could be checked pass."""
    from . import requirements as rq

    out, checked = {}, []
    for k, text in enumerate(texts):
        try:
            req = rq.parse(text)
        except rq.RequirementError:
            out[f"requirement_{k}"] = None
            continue
        if req.solver != solver_name:
            out[f"requirement_{k}"] = None
            continue
        ok = rq.evaluate([req], summary)[0].passed
        out[f"requirement_{k}"] = int(ok)
        checked.append(ok)
    out["requirements_pass"] = int(all(checked)) if checked else None
    return out


def run_chunk(base_raw: dict, resolved: dict, solver_name: str, chunk: list,
              keep_arrays: bool) -> list:
    """A chunk of cases [(index, key, overrides)], run in order in one worker."""
    shared: dict = {}
    return [run_case(base_raw, resolved, ov, solver_name, i, k, keep_arrays, shared)
            for i, k, ov in chunk]


def run_chunk_in_worker(parent: int, base_raw: dict, resolved: dict, solver_name: str,
                        chunk: list, keep_arrays: bool) -> list:
    """``run_chunk`` in a worker process that dies with its parent (``parent``: its PID)."""
    _watch_parent(parent)
    return run_chunk(base_raw, resolved, solver_name, chunk, keep_arrays)


def base_yaml(cfg) -> str:
    """The base of every case key (``case_key``) and the ``/config`` of a sweep or tune file:
    the fully resolved config as YAML. Sweeps and tune both take it from here, so that a
    case's identity means the same in both."""
    return to_yaml(cfg)


def execute(base_raw: dict, resolved: dict, solver_name: str, todo, *, jobs: int,
            backend: str = "loky", scheduler: str | None = None, keep_arrays: bool = False,
            on_done=None, serial_below_s: float = SERIAL_BELOW_S, n_todo: int | None = None,
            chunk: int | None = None) -> None:
    """Run the cases ``todo`` (an iterable of (index, key, overrides), consumed lazily) and
    hand each finished chunk of CaseOutput to ``on_done`` in the parent, in completion order.

    ``backend``: ``loky`` (joblib's processes on this machine; ``jobs == 1`` runs in this
    process) or ``dask`` (joblib's Dask backend on the cluster at ``scheduler``). With loky,
    a sweep whose estimated serial time (from its first case) is below ``serial_below_s``
    runs in this process: starting workers would cost more than it saves.
    """
    it = iter(todo)
    if n_todo is None:
        todo = list(it)
        n_todo, it = len(todo), iter(todo)
    if n_todo == 0:
        return
    size = chunk or max(1, min(256, math.ceil(n_todo / (16 * max(jobs, 1)))))

    def chunks(source):
        while True:
            c = list(itertools.islice(source, size))
            if not c:
                return
            yield c

    if backend == "loky" and (jobs == 1 or serial_below_s > 0):
        t0 = time.perf_counter()
        first = list(itertools.islice(it, 1))
        done = run_chunk(base_raw, resolved, solver_name, first, keep_arrays)
        seconds = time.perf_counter() - t0  # the case alone, not its recording
        on_done(done)
        if jobs == 1 or seconds * (n_todo - 1) < serial_below_s:
            for c in chunks(it):
                on_done(run_chunk(base_raw, resolved, solver_name, c, keep_arrays))
            return
    from joblib import Parallel, delayed, parallel_config

    if backend == "dask":
        tasks = (delayed(run_chunk)(base_raw, resolved, solver_name, c, keep_arrays)
                 for c in chunks(it))
        with connect(scheduler) as client, parallel_config(backend="dask"):
            n = jobs if jobs > 0 else max(1, sum(client.ncores().values()))
            for out in Parallel(n_jobs=n, return_as="generator_unordered")(tasks):
                on_done(out)
        return
    if backend != "loky":
        raise SweepError(f"--backend must be loky or dask, got {backend!r}")
    tasks = (delayed(run_chunk_in_worker)(os.getpid(), base_raw, resolved, solver_name, c,
                                          keep_arrays) for c in chunks(it))
    run_loky(tasks, jobs, on_done)


def connect(scheduler: str | None):
    """A Dask client of the cluster at ``scheduler``, or ``SweepError`` (not installed, or
    not reachable within Dask's connect timeout, ``distributed.comm.timeouts.connect``)."""
    # find_spec asks only whether it is installed: a broken install still raises below
    if importlib.util.find_spec("distributed") is None:
        raise SweepError("--backend dask needs dask[distributed]: pip install "
                         "'ultradrill-cli[all]'")
    import dask
    from distributed import Client

    timeout = dask.config.get("distributed.comm.timeouts.connect")
    try:
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"cannot reach the Dask scheduler {scheduler} within {timeout} "
                         f"({type(exc).__name__}: {str(exc)[:200]})") from None
