"""Benchmark of ``udrill impact`` on the elastic stem against the rigid one.  A script, not a
test.

Prints, measured in the same run (CPU times of this process, best of ``--repeat``): the
prototype's free mass on granite with the body fixed (the elastic chain's case,
docs/model.md 5.7.3), rigid (``stem.model: rigid``, the event solver) and elastic
(``stem.model: elastic``, the rod solver with the foot radiating), over 5, 10 and 20 ms of
simulated time: events, the rod's pieces, CPU time and the ratio elastic / rigid; and the
elastic chain with the free flights stepped window by window instead of jumped
(``RodParams.jump = False``).  The
issue's target (the elastic stem within 5x the rigid one for a 16 s drill evaluation) is
measured here on the same chain; the drill itself does not run the elastic stem yet.

    python bench/bench_elastic_impact.py [--repeat N]
"""
import argparse
import time

from _timing import best

from ultradrill_cli import drilling
from ultradrill_cli.config import load_config

# the exact rod solver is lossless: the elastic stem undamped (a damped one takes the lattice)
BASE = ["simulation.impact.body_free=false", "simulation.impact.sample_window=0.1 ms",
        "stem.damping=none"]


def _run(model: str, ms: float):
    cfg = load_config(None, [*BASE, f"stem.model={model}",
                             f"simulation.impact.duration={ms} ms"])[0]
    return drilling.solve_impact(cfg)


def _stepped(ms: float):
    """The elastic chain with every window stepped (no jump)."""
    import dataclasses

    from ultradrill_cli import elastic_impact, rod

    cfg = load_config(None, [*BASE, "stem.model=elastic", f"simulation.impact.duration={ms} ms"])[0]
    p, *_ = elastic_impact.rod_params(cfg, drilling.horn_motion(cfg))
    return rod.solve(dataclasses.replace(p, jump=False))





def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="calls per timing (best is kept)")
    args, _ = ap.parse_known_args(argv if argv is not None else [])
    t0 = time.perf_counter()
    _run("rigid", 1.0)
    _run("elastic", 1.0)
    print(f"warm-up (compile / cache load) {time.perf_counter() - t0:.2f} s")
    print("prototype on granite, body fixed; rigid vs elastic stem (foot radiating):")
    for ms in (5.0, 10.0, 20.0):
        rig, t_r = best(lambda ms=ms: _run("rigid", ms), args.repeat)
        el, t_e = best(lambda ms=ms: _run("elastic", ms), max(1, args.repeat // 3))
        st, t_s = best(lambda ms=ms: _stepped(ms), 1)
        s = el.summary()
        print(f"  {ms:4.0f} ms: rigid {len(rig.t):4d} events {1e3 * t_r:8.2f} ms | elastic "
              f"{s['events']:4d} events {s['pieces']:7d} pieces {1e3 * t_e:9.1f} ms "
              f"({1e3 * t_e / ms:6.1f} ms CPU per simulated ms) | "
              f"elastic / rigid {t_e / t_r:8.0f}x | stepped, no jump: {len(st.event_t):4d} "
              f"events {st.counters['pieces']:7d} pieces, {t_s / t_e:4.1f}x the jumped run")


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
