"""Benchmark: start-up of the command line, as ratios to ``python -c "import numpy"``.

Each command runs as a new process (``python -m ultradrill_cli``, what the ``udrill`` script
runs), interleaved with the baseline, several rounds; the figure is the median wall time of
each over the median of the baseline measured in the same run (the machines are shared and
noisy: absolute times drift, ratios much less). Targets (issue 15): ``--help`` within 2x,
``impedance --no-save --json`` within 4x, a one-rock ``drill --no-save --json`` within 6x.
Not a test: nothing here asserts. Below the targets, the libraries that set them, as ratios too
(no target): ``scipy.optimize`` (what the transducer's root finders cost before they became
udrill's own, ``ultradrill_cli.roots``: no command of the three imports it now), ``numba``
alone, numba with its compiler started and one udrill kernel loaded from numba's cache (what
the first JIT-compiled call costs), and the drill with ``UDRILL_AOT=off`` (numba's JIT instead
of the module compiled ahead of time, :mod:`ultradrill_cli.aot`).

The package's bytecode is written first (``compileall``), as installing it does: a run
measures what an installed ``udrill`` costs. ``--source`` leaves it as it is (with
``PYTHONDONTWRITEBYTECODE=1`` and an editable install, every module of the package is then
compiled from source at every start).

Last measured (issue 15, docs/benchmarks.md, with the free-mass solver compiled ahead of
time; 2 shared cores at load 0.7-0.9, three runs of 7 rounds): ``--help`` 1.21-1.40x,
``impedance`` 2.67-3.21x, ``drill`` 2.64-3.01x; the drill with ``UDRILL_AOT=off`` (numba's JIT
from its cache) 6.78-7.49x.

``python bench/bench_startup.py [ROUNDS] [--source]`` (default 7 rounds).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time

PY = sys.executable
BASELINE = ("import numpy", [PY, "-c", "import numpy"])
CASES = [
    ("udrill --help", [PY, "-m", "ultradrill_cli", "--help"], 2.0),
    ("udrill impedance --no-save --json",
     [PY, "-m", "ultradrill_cli", "impedance", "--no-save", "--json"], 4.0),
    ("udrill drill --no-save --json (one rock)",
     [PY, "-m", "ultradrill_cli", "drill", "--no-save", "--json"], 6.0),
]
#: what the commands above pay for a library, or would without the solver compiled ahead of
#: time, measured the same way (no target): (name, argv, extra environment)
PARTS = [
    ("import numpy, scipy.optimize", [PY, "-c", "import numpy, scipy.optimize"], {}),
    ("import numpy, numba", [PY, "-c", "import numpy, numba"], {}),
    # numba's compiler starts at the first call of a compiled function (it loads scipy's
    # BLAS wrappers, numba.np.arraymath), and one kernel is loaded from numba's cache; with
    # the garbage collector set as udrill's entry point sets it (cli.entry)
    ("numba, one udrill kernel from its cache",
     [PY, "-c", "import gc; gc.set_threshold(20_000, *gc.get_threshold()[1:]); "
      "from ultradrill_cli.rock import punch_stiffness as f; f.dispatcher()(1e-3, 5e10, 0.25); "
      "gc.freeze()"], {}),
    # the drill as it ran before ultradrill_cli.aot: numba's JIT, from numba's cache
    ("drill, UDRILL_AOT=off (numba's JIT)",
     [PY, "-m", "ultradrill_cli", "drill", "--no-save", "--json"], {"UDRILL_AOT": "off"}),
]


def wall(argv: list[str], extra: dict | None = None) -> float:
    env = dict(os.environ, MPLBACKEND="Agg", **(extra or {}))
    t0 = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    dt = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{argv} exited {done.returncode}: {done.stderr.decode()[-500:]}")
    return dt


def compile_package() -> None:
    """Write the package's bytecode, as installing it does (pip compiles a wheel's modules).
    An editable install run with ``PYTHONDONTWRITEBYTECODE=1`` has none and compiles every
    module of the package from source at every start (0.1 s for ``drill``), which no user of
    an installed udrill pays; ``--source`` measures that case."""
    import compileall

    import ultradrill_cli

    compileall.compile_dir(os.path.dirname(ultradrill_cli.__file__), quiet=1)


def main(rounds: int = 7, source: bool = False) -> dict:
    if not source:
        compile_package()
    # warm the OS file cache and the compiled code on disk (the first drill builds the solver's
    # module compiled ahead of time if it is missing; UDRILL_AOT=off fills numba's cache)
    for _, argv, _ in CASES:
        wall(argv)
    for _, argv, extra in PARTS:
        wall(argv, extra)
    times: dict[str, list[float]] = {BASELINE[0]: [], **{name: [] for name, _, _ in CASES},
                                     **{name: [] for name, _, _ in PARTS}}
    for _ in range(rounds):
        times[BASELINE[0]].append(wall(BASELINE[1]))
        for name, argv, _ in CASES:
            times[name].append(wall(argv))
        for name, argv, extra in PARTS:
            times[name].append(wall(argv, extra))
    base = statistics.median(times[BASELINE[0]])
    print(f"baseline {BASELINE[0]!r}: {base:.3f} s (median of {rounds}; udrill "
          f"{'compiled from source' if source else 'from its bytecode'})")
    out = {}
    for name, _, target in CASES:
        t = statistics.median(times[name])
        out[name] = t / base
        verdict = "within" if t / base <= target else "OVER"
        print(f"{name:42s} {t:6.3f} s  {t / base:5.2f}x  ({verdict} the {target:g}x target)")
    for name, _, _ in PARTS:
        t = statistics.median(times[name])
        out[name] = t / base
        print(f"{name:42s} {t:6.3f} s  {t / base:5.2f}x  (no target: for comparison)")
    return out


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--source"]
    main(int(args[0]) if args else 7, source="--source" in sys.argv[1:])
