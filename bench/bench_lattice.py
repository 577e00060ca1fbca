"""Benchmark of the elastic stem's two solvers, and both against the rigid stem.  A script,
not a test.

Prints, measured in the same run (CPU times of this process, best of ``--repeat``), the
prototype's free mass on granite (the default config: body free, the foot radiating), over
20 and 200 ms of simulated time, and 2 s for the lattice and the rigid stem: events, CPU time
and the ratios exact / lattice and lattice / rigid; the lattice's own figures (steps,
quiet steps, the energy balance error); a drill evaluation (``drilling.run_rock``, 18 s
simulated on granite) on both stems with the rigid chain's constants; and issue 14's figure,
each stem with its own calibration (the prototype, and configs/elastic-stem.yaml fitted on
the elastic chain) on each of the six rocks, the lattice at its default cells and at 32.
The exact solver stops by itself at about 0.22 s (chatter).

    python bench/bench_lattice.py [--repeat N]
"""
import argparse
import time
from pathlib import Path

from _timing import best

from ultradrill_cli import drilling
from ultradrill_cli.config import load_config

ELASTIC = str(Path(__file__).resolve().parent.parent / "configs" / "elastic-stem.yaml")


def _run(ms: float, *sets):
    cfg = load_config(None, ["simulation.impact.sample_window=0.1 ms",
                             f"simulation.impact.duration={ms} ms", *sets])[0]
    return drilling.solve_impact(cfg)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="calls per timing (best is kept)")
    args, _ = ap.parse_known_args(argv if argv is not None else [])
    # the exact solver is lossless: the solvers side by side undamped; the lattice damped too
    exact = ["stem.model=elastic", "stem.damping=none", "simulation.impact.stem_solver=exact"]
    lattice = ["stem.model=elastic", "stem.damping=none", "simulation.impact.stem_solver=lattice"]
    damped = ["stem.model=elastic", "simulation.impact.stem_solver=lattice"]
    t0 = time.perf_counter()
    _run(1.0), _run(1.0, *exact), _run(1.0, *lattice), _run(1.0, *damped)
    print(f"warm-up (compile / cache load) {time.perf_counter() - t0:.2f} s")
    print("prototype on granite (default config): rigid stem, elastic stem exact and lattice")
    for ms in (20.0, 200.0, 2000.0):
        rig, t_r = best(lambda ms=ms: _run(ms), args.repeat)
        lat, t_l = best(lambda ms=ms: _run(ms, *lattice), max(1, args.repeat // 3))
        s = lat.summary()
        line = (f"  {ms:6.0f} ms: rigid {len(rig.t)} events {t_r:.4f} s; lattice "
                f"{s['simulated_time_s'] * 1e3:.0f} ms simulated, {len(lat.t)} events, "
                f"{t_l:.3f} s (lattice / rigid {t_l / t_r:.0f}x; steps {s['lattice_steps']}, "
                f"quiet {s['quiet_steps']}, balance error {s['energy_balance_error']:.2g})")
        if ms <= 200.0:
            ex, t_e = best(lambda ms=ms: _run(ms, *exact), 1)
            line += (f"; exact {ex.summary()['simulated_time_s'] * 1e3:.0f} ms simulated, "
                     f"{len(ex.t)} events, {t_e:.3f} s (exact / lattice {t_e / t_l:.1f}x)")
        print(line)
    # the figure: a drill evaluation (2 s warm-up, 16 s counted) on granite
    rig_cfg = load_config(None, [])[0]
    rr, t_rr = best(lambda: drilling.run_rock(rig_cfg), args.repeat)
    for name, sets in (("elastic, damped", damped), ("elastic, undamped", lattice)):
        el_cfg = load_config(None, sets)[0]
        er, t_er = best(lambda el_cfg=el_cfg: drilling.run_rock(el_cfg), args.repeat)
        c = er.blows.impact.rod.counters
        print(f"  drill evaluation (18 s simulated, granite, the rigid chain's constants): "
              f"rigid {t_rr:.3f} s, {name} (lattice, {c['cells']} cells) {t_er:.3f} s: "
              f"elastic / rigid {t_er / t_rr:.1f}x; rates {rr.blows.rate_m_s * 6e4:.3f} and "
              f"{er.blows.rate_m_s * 6e4:.3f} mm/min; {c['steps']} steps stepped, "
              f"{c['jumped_steps']} jumped")
    # issue 14's figure: each stem with its own constants, every rock (the prototype's 18 s
    # evaluation; the elastic config's own window, 18 s too)
    print("each stem with its own calibration (prototype; configs/elastic-stem.yaml), 18 s "
          "simulated; elastic / rigid (issue 14's target: 5x):")
    total = {"rigid": 0.0, "default": 0.0, "32": 0.0}
    for rock in drilling.ROCKS:      # the paper's six
        rig = load_config(None, [f"rock={rock}"])[0]
        el = load_config(ELASTIC, [f"rock={rock}"])[0]
        el32 = load_config(ELASTIC, [f"rock={rock}", "simulation.impact.stem_cells=32"])[0]
        _, t_r = best(lambda rig=rig: drilling.run_rock(rig), args.repeat)
        er, t_e = best(lambda el=el: drilling.run_rock(el), args.repeat)
        _, t_32 = best(lambda el32=el32: drilling.run_rock(el32), max(1, args.repeat // 3))
        total["rigid"] += t_r
        total["default"] += t_e
        total["32"] += t_32
        cells = er.blows.impact.rod.counters["cells"]
        print(f"  {rock.replace('-', ' '):16s} rigid {t_r:.4f} s; elastic, {cells} cells "
              f"{t_e:.3f} s ({t_e / t_r:.1f}x), 32 cells {t_32:.3f} s ({t_32 / t_r:.1f}x)")
    print(f"  all six: rigid {total['rigid']:.3f} s; elastic, {cells} cells "
          f"{total['default']:.3f} s ({total['default'] / total['rigid']:.1f}x), 32 cells "
          f"{total['32']:.3f} s ({total['32'] / total['rigid']:.1f}x)")


if __name__ == "__main__":
    main(__import__("sys").argv[1:])
