"""The event solver compiled ahead of time: a run that needs no numba.

A command that runs the free-mass solver (``udrill impact``, ``udrill drill``, a sweep's worker)
would otherwise start numba first: its import and its compiler's first call cost about 0.6 s,
six times ``import numpy``, before any physics (issue 15, docs/benchmarks.md). Here the same
source (:mod:`ultradrill_cli.impact_kernel` and what it calls, through :mod:`ultradrill_cli.jit`)
is compiled once, with numba's ``numba.pycc``, into an extension module that imports only
numpy. Nothing is rewritten: the exported functions are numba's own compilations of the one
source, with the same callees as the JIT path (tested event by event, tests/test_aot.py).

* :data:`ENTRIES`: what Python calls of the solver, with its signature (the kernel's driver and
  the few helpers the driver's Python side calls).
* :func:`load` imports the module for the current sources, if one was built, and points each
  entry's :class:`~ultradrill_cli.jit.Compiled` handle at it. It costs a hash of the kernel's
  sources and a file lookup (~1 ms) and never imports numba.
* :func:`ensure` builds it first when it is missing: in a subprocess (``python -m
  ultradrill_cli.aot DIR NAME``), under a file lock (concurrent runs build it once), into a
  temporary file renamed into place. A build takes about 10 s with numba's cache of the kernel
  warm, 75 s cold. When it fails (no C compiler, a numba without ``pycc``), the caller falls back
  to numba's JIT with a warning naming the reason, and a file ``NAME.failed`` beside it holds
  the reason: later runs with the same sources go straight to the JIT (delete it to retry).

Where: beside numba's own cache of the same functions, ``ultradrill_cli/__pycache__``, when that
is writable, else udrill's cache directory (:func:`ultradrill_cli.units.user_cache_dir`).
The module's name carries a hash of the kernel's sources (:data:`SOURCES`) and of the python,
numpy, numba and llvmlite it was built with, so an edit or an upgrade builds a new one.
``UDRILL_AOT=off`` turns all of this off (numba's JIT as before); ``UDRILL_AOT=DIR`` puts the
module in DIR.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import shutil
import subprocess
import sys
import sysconfig
import warnings
from collections.abc import Callable
from pathlib import Path

from . import jit

HERE = Path(__file__).resolve().parent

#: (module, function, signature) of what the solver's Python side calls; the exported name is
#: the function's
ENTRIES = (
    ("ultradrill_cli.impact_kernel", "run_chunk",
     "i8(f8[::1], f8[::1], i8[::1], f8[:, ::1], i8[::1], f8[:, ::1], i8)"),
    ("ultradrill_cli.impact_kernel", "spring", "Tuple((f8, f8, b1))(f8[::1], f8[::1], i8[::1])"),
    ("ultradrill_cli.impact_kernel", "kinetic", "f8(f8[::1], f8[::1])"),
    ("ultradrill_cli.rock", "punch_stiffness", "f8(f8, f8, f8)"),
    ("ultradrill_cli.rock", "ring_crack_force", "f8(f8, f8, f8)"),
)

#: the package's sources the entries' compiled code comes from (tests/test_aot.py checks that
#: every function the entries reach is defined in one of them)
SOURCES = ("jit.py", "aot.py", "impact_kernel.py", "motion.py", "impact_laws.py", "rock.py",
           "roots.py")

on_build: Callable[[str], None] | None = None
"""Called with a one-line note when a build starts (the CLI shows it on a terminal)."""

_state: dict = {}     # "module": the loaded module (or None: looked for, none), "failed": reason


def enabled() -> bool:
    """Ahead-of-time compilation can be used: numba compiles (see :func:`jit.compiling`) and
    ``UDRILL_AOT`` is not ``off``."""
    return jit.compiling() and os.environ.get("UDRILL_AOT", "").lower() != "off"


def _library_stamp(name: str) -> bytes:
    spec = importlib.util.find_spec(name)
    if spec is None or spec.origin is None:
        return name.encode() + b": none"
    version = Path(spec.origin).parent / "_version.py"
    try:
        return name.encode() + version.read_bytes()
    except OSError:
        return name.encode() + spec.origin.encode()


def key() -> str:
    """Hash of the kernel's sources and of the toolchain: part of the module's name."""
    h = hashlib.sha256()
    for name in SOURCES:
        h.update(name.encode() + b"\0" + (HERE / name).read_bytes())
    import numpy

    h.update(sys.version.encode() + str(sysconfig.get_config_var("EXT_SUFFIX")).encode())
    h.update(numpy.__version__.encode() + _library_stamp("numba") + _library_stamp("llvmlite"))
    return h.hexdigest()[:16]


def module_name() -> str:
    """The extension module's name for the current sources."""
    return f"udrill_kernels_{key()}"


def directory() -> Path:
    """Where the compiled module is kept (see the module's docstring)."""
    where = os.environ.get("UDRILL_AOT", "")
    if where and where.lower() != "off":
        return Path(where)
    pycache = HERE / "__pycache__"
    try:
        pycache.mkdir(exist_ok=True)
        if os.access(pycache, os.W_OK):
            return pycache
    except OSError:
        pass
    from .units import user_cache_dir  # (pydantic is loaded by then: a command runs)

    # with UDRILL_CACHE_DIR=off: the unwritable __pycache__, whose build fails and says so
    return user_cache_dir() or pycache


def path(name: str | None = None) -> Path:
    """The compiled module's file."""
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    return directory() / f"{name or module_name()}{suffix}"


def _attach(module) -> None:
    import importlib

    for mod, fn, _ in ENTRIES:
        handle = getattr(importlib.import_module(mod), fn)
        if isinstance(handle, jit.Compiled):
            handle.aot = getattr(module, fn)


def _digest(file: Path) -> str:
    return hashlib.sha256(file.read_bytes()).hexdigest()


def _digest_file(file: Path) -> Path:
    return file.with_name(file.name + ".sha256")


def _recorded_digest(file: Path) -> str | None:
    try:
        return _digest_file(file).read_text().strip()
    except OSError:
        return None


def load():
    """The compiled module for the current sources, if it was built.

    Never builds, never imports numba; looked for once per process.

    Returns
    -------
    module or None
        The extension module, its functions attached to the :data:`ENTRIES`' handles (their
        calls run it from then on); None when there is none, ahead-of-time compilation is off
        (:func:`enabled`), or the file is not the one built (it is then set aside).
    """
    if "module" in _state:
        return _state["module"]
    module = None
    if enabled():
        name = module_name()
        file = path(name)
        if file.exists():
            if _digest(file) != _recorded_digest(file):
                # not the file that was built (damaged, or not ours): set aside, so that
                # ensure() builds it anew
                warnings.warn(f"udrill: {file} is not the module that was built; it is set "
                              "aside", RuntimeWarning, stacklevel=2)
                file.replace(file.with_name(f".{file.name}.broken"))
            else:
                spec = importlib.util.spec_from_file_location(name, file)
                module = importlib.util.module_from_spec(spec)
                spec.loader.exec_module(module)
                _attach(module)
    _state["module"] = module
    return module


def build_command(directory_: Path, name: str) -> list[str]:
    """The subprocess that builds the module ``name`` into ``directory_``."""
    return [sys.executable, "-m", "ultradrill_cli.aot", str(directory_), name]


def ensure():
    """The compiled module, built first if it is missing.

    Returns
    -------
    module or None
        As :func:`load`, after building the module when it was missing (in a subprocess,
        under a file lock, renamed into place with its digest); None when it cannot be built:
        the reason is in :func:`failure`, a ``RuntimeWarning`` says it once, and a file
        ``NAME.failed`` keeps later runs from trying again with the same sources.
    """
    module = load()
    if module is not None or not enabled() or "failed" in _state:
        return module
    name = module_name()
    target = path(name)
    marker = target.with_name(f"{name}.failed")
    if marker.exists():                    # failed before with these sources: not again
        _state["failed"] = marker.read_text(errors="replace").strip() or "failed before"
        return None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with _lock(target.parent / "udrill_kernels.lock"):
            if not target.exists():            # another process may have built it meanwhile
                if on_build is not None:
                    on_build(f"compiling the free-mass solver ahead of time into {target.parent} "
                             "(once per version of its sources; 10-80 s)")
                tmp = target.parent / f".{name}.{os.getpid()}.build"
                tmp.mkdir(exist_ok=True)
                try:
                    out = subprocess.run(build_command(tmp, name), capture_output=True,
                                         text=True)
                    built = path(name).name
                    if out.returncode != 0 or not (tmp / built).exists():
                        tail = (out.stderr or out.stdout).strip().splitlines()[-3:]
                        raise RuntimeError(" / ".join(tail) or f"exit code {out.returncode}")
                    # its digest first: a module is loaded only when it is the one built
                    sidecar = tmp / (built + ".sha256")
                    sidecar.write_text(_digest(tmp / built) + "\n")
                    os.replace(sidecar, _digest_file(target))
                    os.replace(tmp / built, target)
                    _prune(target)
                finally:
                    shutil.rmtree(tmp, ignore_errors=True)
    except (OSError, RuntimeError) as exc:
        _state["failed"] = str(exc)
        try:
            marker.write_text(f"{exc}\n")
        except OSError:
            pass
        warnings.warn(f"udrill: the free-mass solver could not be compiled ahead of time "
                      f"({exc}); numba's JIT is used instead (UDRILL_AOT=off skips the attempt)",
                      RuntimeWarning, stacklevel=2)
        return None
    _state.pop("module", None)
    return load()


jit.set_loader(load)

KEEP = 3
"""Modules kept in a directory (the newest; older sources' and versions' are removed)."""


def _prune(newest: Path) -> None:
    """Remove all but the :data:`KEEP` newest compiled modules beside ``newest`` (unlinking a
    module another process has loaded is safe: its mapping stays)."""
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    others = sorted((p for p in newest.parent.glob(f"udrill_kernels_*{suffix}") if p != newest),
                    key=lambda p: p.stat().st_mtime, reverse=True)
    for old in others[KEEP - 1:]:
        for file in (old, _digest_file(old)):
            try:
                file.unlink()
            except OSError:
                pass


def failure() -> str | None:
    """Why the last :func:`ensure` could not build the module (None: it did not fail)."""
    return _state.get("failed")


class _lock:
    """An exclusive lock on a file (fcntl, POSIX; elsewhere none: concurrent first runs may
    then build the module twice, each renaming a whole file into place)."""

    def __init__(self, file: Path):
        self.file = file

    def __enter__(self):
        self.fd = os.open(self.file, os.O_CREAT | os.O_RDWR, 0o644)
        if os.name == "posix":
            import fcntl

            fcntl.flock(self.fd, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        os.close(self.fd)           # closing drops the lock
        return False


def _build(directory_: str, name: str) -> None:
    """Compile :data:`ENTRIES` into the extension module ``name`` in ``directory_`` (run in the
    subprocess of :func:`ensure`)."""
    import importlib

    warnings.simplefilter("ignore")          # numba.pycc's pending-deprecation notice
    from numba.pycc import CC

    cc = CC(name)
    cc.output_dir = directory_
    cc.verbose = False
    for mod, fn, signature in ENTRIES:
        handle = getattr(importlib.import_module(mod), fn)
        # the function with the compiled world's globals: its callees are numba dispatchers
        cc.export(fn, signature)(handle.dispatcher().py_func)
    cc.compile()


if __name__ == "__main__":
    _build(sys.argv[1], sys.argv[2])
