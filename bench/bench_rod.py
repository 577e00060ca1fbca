"""Benchmark of the elastic-rod solver (:mod:`ultradrill_cli.rod`).  A script, not a test.

Prints, all measured in the same run:

* one blow of the prototype's block on its elastic stem (``rod.block_blow``: 5 g at 1 and at
  6 m/s, the threshold rock ``k1 = 4e7``, ``k2 = 3.56e8``, ``F_c = 3934`` N; 60 transit
  times), per blow and per piece, with the compiled solver (``kernel="numba"``, after a
  warm-up call so that compilation / cache loading is excluded) and with the very same
  functions uncompiled (``kernel="python"``), and their ratio;
* a long run (``rod.solve``, 200 transit times of a block on the stem pressed on a spring),
  both ways;
* the block bouncing between a still horn and the stem (``rod.Top`` with gravity 2e3 m/s^2,
  a contact spring of 1e8 N/m, the horn 10 um above; the stem on a spring) over 150, 300 and
  600 transits, compiled: events, pieces per transit and CPU time per transit, as ratios to
  the long run's per transit. Every event's breakpoint stays in flight while the ends reflect
  it whole, so the cost per transit grows with the events so far (docs/model.md 5.7, wiring
  steps 4 and 5);
* the same block on the stem pressed by 6 N on the rock that radiates (M68) over 1000
  transits, with breakpoints merged once their jumps have decayed (``merge = 64``, the
  default) and kept (``merge = 0``): pieces and CPU time.

Times are CPU times of this process (``time.process_time``, best of ``--repeat``).

    python bench/bench_rod.py [--repeat N]
"""
import argparse
import math
import time

from _timing import best

from ultradrill_cli import rod as R
from ultradrill_cli.jit import compiling

STEM = R.Rod(0.1, math.pi * 3e-3 ** 2, 7850.0, 2.06e11)
K1, K2, F_C = 4.0e7, 3.56e8, 3934.0


def _blow(v: float, kernel: str):
    return R.block_blow(STEM, 0.005, v, K1, K2, threshold=F_C, kernel=kernel)


def _long(kernel: str):
    top = R.Top(kind="mass", mass=0.005, velocity=1.0)
    foot = R.Foot(kind="spring", stiffness=K2)
    return R.solve(R.RodParams(STEM, top, foot, duration=200 * STEM.transit_time,
                               kernel=kernel))


def _chain(transits: int, kernel: str):
    top = R.Top(kind="mass", mass=0.005, velocity=0.5, gap=5e-6, gravity=2e3, horn_gap=10e-6,
                restitution=1.0, contact_stiffness=1e8)
    foot = R.Foot(kind="spring", stiffness=K2)
    return R.solve(R.RodParams(STEM, top, foot, duration=transits * STEM.transit_time,
                               max_pieces=10 ** 8, kernel=kernel))


def _radiating(transits: int, kernel: str, merge: float):
    top = R.Top(kind="mass", mass=0.005, velocity=0.5, gap=5e-6, gravity=2e3, horn_gap=10e-6,
                restitution=1.0, contact_stiffness=1e8, force=6.0)
    foot = R.Foot(kind="rock", k1=3.5e8, k2=3.5e8, threshold=0.0, removal=False, damping=315.0)
    return R.solve(R.RodParams(STEM, top, foot, duration=transits * STEM.transit_time,
                               max_pieces=10 ** 8, kernel=kernel, merge=merge))





def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="calls per timing (best is kept)")
    args, _ = ap.parse_known_args(argv if argv is not None else [])
    have_numba = compiling()
    kern = "numba" if have_numba else "python"
    if not have_numba:
        print("numba is not importable: only the pure-Python path is measured")

    t0 = time.perf_counter()              # warm-up: compilation or the cache's loading
    _blow(1.0, kern)
    _long(kern)
    print(f"warm-up (compile / cache load) {time.perf_counter() - t0:.2f} s")

    for v in (1.0, 6.0):
        b, t_k = best(lambda v=v: _blow(v, kern), args.repeat)
        _, t_p = best(lambda v=v: _blow(v, "python"), max(1, args.repeat // 2))
        print(f"block_blow 5 g at {v:g} m/s, {b.pieces} pieces, {b.rock_contacts} rock and "
              f"{b.top_contacts} top contacts:")
        print(f"  kernel={kern}: {1e3 * t_k:.2f} ms per blow, {b.pieces / t_k:,.0f} pieces/s")
        print(f"  uncompiled:   {1e3 * t_p:.1f} ms per blow, {b.pieces / t_p:,.0f} pieces/s; "
              f"compiled / uncompiled {t_p / t_k:.1f}x")

    r, t_k = best(lambda: _long(kern), args.repeat)
    _, t_p = best(lambda: _long("python"), 1)
    n = r.counters["pieces"]
    print(f"solve, block on the stem pressed on a spring, 200 transits, {n} pieces:")
    print(f"  kernel={kern}: {1e3 * t_k:.1f} ms ({1e3 * t_k / 200:.3f} ms per transit), "
          f"{n / t_k:,.0f} pieces/s")
    print(f"  uncompiled:   {1e3 * t_p:.0f} ms ({1e3 * t_p / 200:.2f} ms per transit), "
          f"{n / t_p:,.0f} pieces/s; compiled / uncompiled {t_p / t_k:.1f}x")

    base = t_k / 200                      # the long run's CPU time per transit
    _chain(20, kern)                      # warm-up of the block-flight paths
    print(f"block between a still horn and the stem (kernel={kern}), against the long run's "
          f"{1e3 * base:.3f} ms per transit:")
    for transits in (150, 300, 600):
        c, t_c = best(lambda n=transits: _chain(n, kern), max(1, args.repeat // 5))
        print(f"  {transits:4d} transits: {len(c.event_t):4d} events, "
              f"{c.counters['pieces'] / transits:7.1f} pieces per transit, "
              f"{t_c / transits / base:6.1f}x the long run's time per transit")

    # merging (docs/model.md 5.7, "Merging"): with the foot radiating into the rock the
    # breakpoints' jumps decay and are integrated across; without merging they stay
    print(f"block between a still horn and the stem pressed by 6 N on the radiating rock "
          f"(kernel={kern}), 1000 transits, merged (merge = 64) against kept (merge = 0):")
    runs = {}
    for merge in (64.0, 0.0):
        runs[merge] = best(lambda m=merge: _radiating(1000, kern, m), 1)
    (a, t_a), (b, t_b) = runs[64.0], runs[0.0]
    fewer = b.counters["pieces"] / a.counters["pieces"]
    print(f"  merged: {a.counters['pieces']:7d} pieces, {a.counters['merged']} breakpoints "
          f"merged; kept: {b.counters['pieces']:7d} pieces; pieces {fewer:.1f}x fewer, CPU "
          f"time {t_b / t_a:.1f}x less; events {len(a.event_t)} / {len(b.event_t)}")


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
