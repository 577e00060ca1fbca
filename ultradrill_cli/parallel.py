"""The one process pool of udrill: joblib's loky workers that ignore Ctrl-C and die with
their parent, with loky's abort race kept quiet.

``sweep.execute`` runs its case chunks through :func:`run_loky`; :func:`map_calls` maps any
picklable function over a list through the same pool (the prediction bands of
``judging.rate_band``). It sits low in the layers (it imports nothing of the package), so
that a solver can use it as well as the exploration commands. No files, no terminal.
"""

from __future__ import annotations

import math
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

_watching: list[int] = []


def _watch_parent(parent: int) -> None:
    """In a loky worker: ignore Ctrl-C (the parent stops the sweep and its workers; a
    traceback per worker helps nobody), and exit as soon as the parent is gone, even when
    it was killed (SIGKILL) and could not stop us."""
    if _watching or os.getpid() == parent:
        return
    _watching.append(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="udrill-parent-watch", daemon=True).start()


def _quiet_loky_abort(args) -> None:
    """``threading.excepthook`` during a loky run: when a run is interrupted, loky's manager
    thread races the abort of its queue and dies with a KeyError (a known loky race) whose
    traceback says nothing to the user. That one is kept quiet; any other is shown."""
    if (args.thread is not None and args.thread.name == "ExecutorManagerThread"
            and issubclass(args.exc_type, KeyError)):
        return
    threading.__excepthook__(args)


def run_loky(tasks: Iterable, jobs: int, on_done: Callable[[Any], None]) -> None:
    """Run joblib ``delayed`` tasks in ``jobs`` loky workers (joblib's n_jobs: -1 all
    cores) and hand each output to ``on_done`` in this process, in completion order.

    The workers start with SIGINT blocked, so a Ctrl-C to the terminal's process group
    reaches only this process, which stops them; each task should call
    :func:`_watch_parent` first so that a worker also dies when this process is killed.
    """
    from joblib import Parallel

    previous_hook = threading.excepthook
    threading.excepthook = _quiet_loky_abort
    try:
        # the workers start in this call (fork, exec): with SIGINT blocked here for that
        # moment, they inherit it blocked (and ignore it once they run a task), so a Ctrl-C
        # to the terminal's process group reaches only this process, which stops them. A
        # Ctrl-C that comes while it is blocked is kept pending, not lost: it is delivered
        # here as soon as the workers are started (ignoring it instead lost it, and a sweep
        # interrupted at that moment ran to its end)
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            outputs = Parallel(n_jobs=jobs, backend="loky", return_as="generator_unordered",
                               pre_dispatch="4 * n_jobs")(tasks)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, previous)
        for out in outputs:
            on_done(out)
    except KeyboardInterrupt:
        raise  # the hook stays: loky's manager thread may die after we are gone
    except BaseException:
        threading.excepthook = previous_hook
        raise
    threading.excepthook = previous_hook


def _call_chunk_in_worker(parent: int, fn: Callable, chunk: list) -> list:
    """[(index, fn(item))] of a chunk [(index, item)], in a worker that dies with its
    parent (``parent``: its PID)."""
    _watch_parent(parent)
    return [(i, fn(item)) for i, item in chunk]


def in_worker() -> bool:
    """Whether this process is a worker of a pool (loky, multiprocessing, a Dask worker's
    process): nested maps then run serially, instead of a pool inside every worker."""
    import multiprocessing

    return multiprocessing.current_process().name != "MainProcess"


def map_calls(fn: Callable[[Any], Any], items: Sequence, *, jobs: int = 1,
              chunk: int | None = None,
              on_progress: Callable[[int], None] | None = None) -> list:
    """``[fn(item) for item in items]``, in the order of ``items``, run in loky workers.

    Parameters
    ----------
    fn : callable
        A function of one item; it and the items must pickle (loky uses cloudpickle, so a
        lambda will do). An exception in ``fn`` is raised here, as joblib does.
    items : sequence
        The arguments.
    jobs : int
        joblib's n_jobs: 1 runs in this process, N > 1 in N workers, -1 on every core;
        inside a pool's worker (:func:`in_worker`) always in this process.
    chunk : int, optional
        Items per task. Default: about four tasks per worker.
    on_progress : callable, optional
        Called in this process with the number of items done so far, after each finished
        task (each item, when they run in this process). It only reports.

    Returns
    -------
    list
        ``fn(item)`` for each item, in order: the same whatever ``jobs``.
    """
    items = list(items)
    if jobs == 1 or len(items) <= 1 or in_worker():
        out = []
        for item in items:
            out.append(fn(item))
            if on_progress is not None:
                on_progress(len(out))
        return out
    from joblib import delayed

    workers = jobs if jobs > 0 else max(1, (os.cpu_count() or 1) + 1 + jobs)
    size = chunk or max(1, math.ceil(len(items) / (4 * workers)))
    indexed = list(enumerate(items))
    chunks = [indexed[k:k + size] for k in range(0, len(indexed), size)]
    out: list = [None] * len(items)
    done = 0

    def keep(pairs):
        nonlocal done
        for i, value in pairs:
            out[i] = value
        done += len(pairs)
        if on_progress is not None:
            on_progress(done)

    run_loky((delayed(_call_chunk_in_worker)(os.getpid(), fn, c) for c in chunks), jobs, keep)
    return out
