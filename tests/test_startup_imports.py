"""Start-up hygiene (issue 15): what a command loads before it needs it. No wall times here:
the start-up figures are measured as ratios in bench/bench_startup.py."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from ultradrill_cli import aot
from ultradrill_cli.jit import compiling

HEAVY = ("numpy", "scipy", "h5py", "pint", "numba", "matplotlib", "pydantic", "dask",
         "distributed", "joblib", "yaml")


def _loaded(code: str, env: dict | None = None) -> list[str]:
    probe = (f"{code}\nimport json, sys\n"
             f"print(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         env={**os.environ, **(env or {})}, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_command_line_loads_no_heavy_library_before_a_command_runs():
    # what `udrill --help` needs: Typer and the commands' options, nothing of the physics
    assert _loaded("import ultradrill_cli.cli") == []


def test_a_known_config_is_read_without_pint(tmp_path):
    env = {"UDRILL_CACHE_DIR": str(tmp_path)}
    first = _loaded("from ultradrill_cli.config import load_config; load_config(None)", env)
    assert "pint" in first  # an empty cache: pint converts, and the cache remembers
    again = _loaded("from ultradrill_cli.config import load_config; load_config(None)", env)
    assert "pint" not in again and "h5py" not in again


def test_the_unit_cache_gives_what_pint_gives(tmp_path):
    env = {"UDRILL_CACHE_DIR": str(tmp_path)}
    code = ("from ultradrill_cli.config import load_config\n"
            "cfg, _ = load_config(None)\n"
            "print(repr(cfg.model_dump(mode='json')))")
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**os.environ, **env}, check=True).stdout for _ in range(2)]
    off = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "UDRILL_CACHE_DIR": "off"}, check=True).stdout
    assert runs[0] == runs[1] == off


#: the libraries a run of a command may load (beyond the standard library, Typer and rich)
NEEDED = {
    "--help": set(),
    "impedance --no-save --json": {"numpy", "pydantic", "yaml"},
    # numba loads scipy's BLAS wrappers when its compiler starts (numba.np.arraymath), and
    # scipy loads numpy.ma
    # the free-mass solver from its module compiled ahead of time (ultradrill_cli.aot): no
    # numba, hence no scipy either
    "drill --no-save --json": {"numpy", "pydantic", "yaml"},
}
#: finer: modules of the libraries above that these commands must not load either
#: (Typer itself loads rich.markdown, pygments and rich.traceback to format --help: not ours)
NOT_NEEDED = ("scipy.optimize", "scipy.integrate", "scipy.special", "numpy.ma")


def _command_loads(args: str, env: dict) -> list[str]:
    """The libraries of HEAVY and NOT_NEEDED loaded by the end of ``udrill ARGS`` (run as the
    console script runs it, in a new process)."""
    probe = ("import atexit, json, runpy, sys\n"
             f"watch = {HEAVY + NOT_NEEDED!r}\n"
             "atexit.register(lambda: print('LOADED', json.dumps(sorted(m for m in watch "
             "if m in sys.modules)), file=sys.stderr))\n"
             f"sys.argv = ['udrill', *{args.split()!r}]\n"
             "runpy.run_module('ultradrill_cli', run_name='__main__')\n")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         env={**os.environ, "MPLBACKEND": "Agg", **env})
    assert out.returncode == 0, out.stderr[-2000:]
    line = [x for x in out.stderr.splitlines() if x.startswith("LOADED ")][-1]
    return json.loads(line[len("LOADED "):])


def test_a_command_loads_only_what_it_needs(tmp_path):
    # --help: not even numpy; impedance: no scipy (its root finders are ultradrill_cli.roots),
    # no HDF5 with --no-save, no numba, no pint once the unit cache is warm; drill: numba
    # only for its compiled kernels, nothing of plotting, HDF5 or the cluster
    env = {"UDRILL_CACHE_DIR": str(tmp_path)}
    _command_loads("impedance --no-save --json", env)  # warms the unit cache
    if aot.enabled():
        assert aot.ensure() is not None                 # built once (tests/test_aot.py)
    for args, needed in NEEDED.items():
        loaded = set(_command_loads(args, env))
        assert loaded <= needed, f"udrill {args} loads {sorted(loaded - needed)}"


@pytest.mark.skipif(not compiling(), reason="numba missing or disabled")
def test_without_the_ahead_of_time_module_a_drill_starts_numba(tmp_path):
    # UDRILL_AOT=off: numba's JIT as before (numba starts its compiler, which loads scipy's
    # BLAS wrappers: numba.np.arraymath)
    env = {"UDRILL_CACHE_DIR": str(tmp_path), "UDRILL_AOT": "off"}
    loaded = set(_command_loads("drill --no-save --json", env))
    assert {"numba", "scipy"} <= loaded


def test_a_udrill_process_collects_less_often_and_leaves_its_objects_frozen_for_the_exit():
    # young collections every GC_YOUNG_THRESHOLD allocations (the start's long-lived objects
    # traversed less often); the interpreter's last collections skip what a finished command
    # leaves (numba's compiler state: 0.15 s)
    from ultradrill_cli.cli import GC_YOUNG_THRESHOLD

    probe = ("import atexit, gc, runpy, sys\n"
             "atexit.register(lambda: print('FROZEN', gc.get_freeze_count(), "
             "gc.get_threshold()[0], file=sys.stderr))\n"
             "sys.argv = ['udrill', '--version']\n"
             "runpy.run_module('ultradrill_cli', run_name='__main__')\n")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.startswith("udrill ")
    frozen = [x for x in out.stderr.splitlines() if x.startswith("FROZEN ")]
    assert frozen and int(frozen[-1].split()[1]) > 1000
    assert int(frozen[-1].split()[2]) == GC_YOUNG_THRESHOLD > 700
