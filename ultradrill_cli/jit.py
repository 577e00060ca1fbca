"""One source, compiled or not: the ``njit`` shim of the event solver and the rod.

The free-mass solver (:mod:`ultradrill_cli.motion`, :mod:`ultradrill_cli.impact_laws`,
:mod:`ultradrill_cli.rock`, :mod:`ultradrill_cli.impact_kernel`) and the rod
(:mod:`ultradrill_cli.rod`) are written once, as plain functions over floats and numpy arrays
that numba's nopython mode accepts.

* :func:`njit` marks a function for compilation.  When numba is installed (and
  ``NUMBA_DISABLE_JIT`` is not set) it returns a :class:`Compiled` handle, which imports numba
  only when it is first called: importing the solvers costs nothing of numba's start (about
  0.6 s: its import and its compiler's first call, docs/benchmarks.md).  Otherwise it returns the
  function unchanged.
* The handle runs the function ahead-of-time compiled when :mod:`ultradrill_cli.aot` has loaded
  a compiled module that exports it (the event solver's entry points: no numba at run time), and
  otherwise through ``numba.njit(cache=True)`` (compiled on first call, then loaded from numba's
  cache on disk).
* The compiled world has its own copy of each module's globals in which every handle is
  replaced by its numba dispatcher (what numba resolves when it compiles a caller); the
  module's own names keep the handles, so Python callers always go through
  :meth:`Compiled.__call__`.
* :func:`python_twin` gives, for a handle, the *same* function run uncompiled: its code object
  with a copy of its module's globals in which every handle is replaced by its own twin, so that
  nothing it calls is compiled either.  ``kernel="python"`` runs this path in the same process
  as the compiled ones, which is how they are compared event by event.  Without numba, the twin
  of a function is the function itself.

There is no second implementation to keep in step: every path executes the same statements.
"""

from __future__ import annotations

import importlib.util
import os
import types

HAVE_NUMBA = importlib.util.find_spec("numba") is not None
"""numba can be imported (whether or not ``NUMBA_DISABLE_JIT`` is set)."""


def compiling() -> bool:
    """True when :func:`njit` really compiles (numba installed, JIT not disabled)."""
    return HAVE_NUMBA and os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")


def interrupted(exc: BaseException) -> bool:
    """Whether ``exc`` is, down its chain of causes, a KeyboardInterrupt (numba wraps one
    raised in its call back into the interpreter in SystemErrors)."""
    seen = 0
    while exc is not None and seen < 16:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc, seen = exc.__cause__, seen + 1
    return False


class Compiled:
    """A function marked by :func:`njit`: called from Python, it runs compiled (ahead of time
    when :attr:`aot` is set, else numba's dispatcher, made at the first call)."""

    def __init__(self, fn, nrt: bool = True):
        self.nrt = nrt
        """False: compiled without numba's reference counting (the function takes arrays but
        allocates none; a call then costs a few ns instead of tens)."""
        self.py = fn
        """The Python function (the one source)."""
        self.aot = None
        """The same function compiled ahead of time (set by :mod:`ultradrill_cli.aot`)."""
        self._dispatcher = None
        self.__name__ = fn.__name__
        self.__qualname__ = fn.__qualname__
        self.__module__ = fn.__module__
        self.__doc__ = fn.__doc__
        self.__wrapped__ = fn

    def __call__(self, *args):
        if self.aot is None and self._dispatcher is None and _loader is not None:
            _loader()                    # once per process: the built module, if there is one
        if self.aot is not None:
            return self.aot(*args)
        try:
            return self.dispatcher()(*args)
        except SystemError as exc:
            # Ctrl-C (or SIGTERM, udrill's) arriving while numba's code calls back into the
            # interpreter raises there, and numba reports a SystemError caused by it: it is an
            # interruption, not a failure
            if interrupted(exc):
                raise KeyboardInterrupt from None
            raise

    def dispatcher(self):
        """numba's dispatcher of the function (imports numba on first use)."""
        if self._dispatcher is None:
            self._dispatcher = _dispatcher(self)
        return self._dispatcher

    def __repr__(self):
        return f"<compiled {self.__module__}.{self.__qualname__}>"


_loader = None


def set_loader(load) -> None:
    """Register :func:`ultradrill_cli.aot.load`, which a handle calls (once: it memoises)
    before its first call falls back to numba's JIT."""
    global _loader
    _loader = load


_COMPILED_GLOBALS = {}  # id(module globals) -> the module's globals as the compiled world sees them
_TWINS = {}             # Compiled -> its uncompiled twin
_TWIN_GLOBALS = {}      # id(module globals) -> the twin globals of that module


def njit(fn=None, *, nrt: bool = True):
    """Mark a function for compilation with numba (nopython, cached on disk) when it can be.

    Parameters
    ----------
    fn : function
        Plain Python over floats and numpy arrays, as numba's nopython mode accepts.
    nrt : bool
        ``njit(nrt=False)``: compiled without numba's reference counting, for a hot function
        that takes arrays but allocates none (numba's atomic reference counts on its array
        arguments cost tens of nanoseconds a call where it is not inlined).

    Returns
    -------
    Compiled or function
        A :class:`Compiled` handle (numba is imported at its first call), or ``fn`` itself when
        numba is missing or ``NUMBA_DISABLE_JIT`` is set.
    """
    if fn is None:
        return lambda f: njit(f, nrt=nrt)
    if not compiling():
        return fn
    return Compiled(fn, nrt)


def _derived_globals(py, store):
    """A copy of ``py``'s module globals, one per module (the caller replaces its
    :class:`Compiled` values with :func:`_fill` once its own entry is made: the functions of a
    module refer to each other); True when the copy is new."""
    key = id(py.__globals__)
    if key in store:
        return store[key], False
    glb = dict(py.__globals__)
    store[key] = glb
    return glb, True


def _fill(glb, source, convert):
    """Replace in ``glb`` every :class:`Compiled` value of ``source`` by ``convert(value)``."""
    for name, value in source.items():
        if isinstance(value, Compiled):
            glb[name] = convert(value)


def source_key(paths) -> str:
    """A digest of the files ``paths`` (their bytes, in order of name): what numba's cache
    of the compiled solvers is keyed on."""
    import hashlib

    h = hashlib.sha256()
    for path in sorted(str(p) for p in paths):
        h.update(path.rsplit(os.sep, 1)[-1].encode())
        with open(path, "rb") as f:
            h.update(f.read())
    return h.hexdigest()[:16]


def compiled_sources(folder) -> list:
    """The modules in ``folder`` that numba compiles from: those with functions marked by
    :func:`njit` (this one too), and the package modules they import (a plain function there
    may be compiled by them: ``motion.brent_root_step = njit(roots.brent_root_step)``)."""
    import glob
    import re

    texts = {}
    for path in glob.glob(os.path.join(folder, "*.py")):
        with open(path, encoding="utf-8") as f:
            texts[os.path.basename(path)[:-3]] = (path, f.read())
    out = set()
    for path, text in texts.values():
        if "njit" in text:
            out.add(path)
            for group in re.findall(r"^from \. import ([\w, ]+)", text, re.M):
                names = [m.split()[0] for m in group.split(",") if m.strip()]   # "x as y"
                out.update(texts[m][0] for m in names if m in texts)
            out.update(texts[m][0] for m in re.findall(r"^from \.(\w+) import", text, re.M)
                       if m in texts)
    return sorted(out)


def _newest(folder) -> float:
    """The latest modification time of ``folder`` and anything in it."""
    newest = os.path.getmtime(folder)
    for base, dirs, files in os.walk(folder):
        for name in dirs + files:
            try:
                newest = max(newest, os.path.getmtime(os.path.join(base, name)))
            except OSError:
                pass
    return newest


_CACHE_SET = False


def _set_cache_dir(numba) -> None:
    """Point numba's on-disk cache at ``__pycache__/numba-<key>`` beside the package, the key
    a digest of the package's modules that numba compiles from (:func:`compiled_sources`,
    :func:`source_key`), unless the user set ``NUMBA_CACHE_DIR``.  numba keys a cached
    function on its own file's time stamp only, so an edit to a function it calls in another
    module (``rod._foot_event`` called by the lattice's kernel) left the caller's cached
    machine code stale; with the key, an edit of any of those modules compiles them all
    afresh (about 30 s).  ``NUMBA_CACHE_DIR`` is set too (numba reloads its configuration
    from the environment; the processes this one starts use the same folder).  The caches of
    other keys with nothing touched for an hour are removed (best effort: a run still going
    keeps its own).  Where the folder cannot be written numba falls back to its own places.
    numba's configuration is the process's: another library's cached functions go to the same
    folder."""
    global _CACHE_SET
    if _CACHE_SET or os.environ.get("NUMBA_CACHE_DIR"):
        return
    _CACHE_SET = True
    import glob
    import shutil
    import time

    here = os.path.dirname(os.path.abspath(__file__))
    key = source_key(compiled_sources(here))
    root = os.path.join(here, "__pycache__")
    for old in glob.glob(os.path.join(root, "numba-*")):
        if old.endswith(key):
            continue
        try:
            stale = time.time() - _newest(old) > 3600.0
        except OSError:
            continue
        if stale:
            shutil.rmtree(old, ignore_errors=True)
    path = os.path.join(root, "numba-" + key)
    try:
        os.makedirs(path, exist_ok=True)
        os.utime(path)                  # in use: not stale for the next hour
    except OSError:
        pass
    os.environ["NUMBA_CACHE_DIR"] = path
    numba.config.CACHE_DIR = path


def _dispatcher(handle: Compiled):
    import numba

    _set_cache_dir(numba)
    py = handle.py
    glb, fresh = _derived_globals(py, _COMPILED_GLOBALS)
    fn = types.FunctionType(py.__code__, glb, py.__name__, py.__defaults__, py.__closure__)
    fn.__qualname__, fn.__doc__, fn.__module__ = py.__qualname__, py.__doc__, py.__module__
    options = {} if handle.nrt else {"_nrt": False}
    handle._dispatcher = numba.njit(cache=True, **options)(fn)  # before filling: mutual refs
    if fresh:
        _fill(glb, py.__globals__, lambda h: h.dispatcher())
    return handle._dispatcher


def python_twin(fn):
    """The same function run uncompiled.

    Parameters
    ----------
    fn : Compiled or function
        What :func:`njit` returned.

    Returns
    -------
    function
        ``fn``'s code with a copy of its module's globals in which every compiled function is
        replaced by its own twin (nothing it calls is compiled); ``fn`` itself when it was not
        compiled.
    """
    if not isinstance(fn, Compiled):
        return fn
    if fn in _TWINS:
        return _TWINS[fn]
    py = fn.py
    glb, fresh = _derived_globals(py, _TWIN_GLOBALS)
    twin = types.FunctionType(py.__code__, glb, py.__name__, py.__defaults__, py.__closure__)
    twin.__doc__ = py.__doc__
    _TWINS[fn] = twin            # before filling: the functions of a module call each other
    if fresh:
        _fill(glb, py.__globals__, python_twin)
    return twin
