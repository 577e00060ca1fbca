"""What the benchmarks share: the fastest CPU time of a few calls."""
import time


def best(fn, repeat: int):
    """(result, fastest CPU time of ``repeat`` calls of ``fn``, s): ``time.process_time``, so
    another process on the shared machine does not count."""
    fastest, r = float("inf"), None
    for _ in range(repeat):
        t0 = time.process_time()
        r = fn()
        fastest = min(fastest, time.process_time() - t0)
    return r, fastest
