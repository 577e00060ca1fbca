"""The free-mass solver compiled ahead of time (ultradrill_cli.aot): what it is built from, that
it is built once, and what happens when it cannot be. That its events are those of the JIT and
of the uncompiled source is tests/test_impact.py::test_kernel_agrees_with_python."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

from ultradrill_cli import aot, impact, jit

pytestmark = pytest.mark.skipif(not aot.enabled(), reason="numba missing or disabled")


def _reached_files(handle) -> set[str]:
    """The source files of every compiled function ``handle`` reaches (its callees, through the
    compiled world's globals)."""
    seen, files, todo = set(), set(), [handle.dispatcher()]
    while todo:
        d = todo.pop()
        if id(d) in seen:
            continue
        seen.add(id(d))
        files.add(Path(d.py_func.__code__.co_filename).name)
        for value in d.py_func.__globals__.values():
            if type(value).__name__ == "CPUDispatcher":
                todo.append(value)
    return files


def test_the_hash_covers_every_source_the_entries_are_compiled_from():
    import importlib

    reached = set()
    for mod, fn, _ in aot.ENTRIES:
        reached |= _reached_files(getattr(importlib.import_module(mod), fn))
    assert {"impact_kernel.py", "motion.py", "rock.py", "roots.py"} <= reached
    assert reached <= set(aot.SOURCES), sorted(reached - set(aot.SOURCES))


def test_an_edit_of_a_source_or_another_toolchain_gives_another_module(tmp_path, monkeypatch):
    for name in aot.SOURCES:
        shutil.copy(aot.HERE / name, tmp_path / name)
    monkeypatch.setattr(aot, "HERE", tmp_path)
    first = aot.key()
    assert aot.key() == first
    with open(tmp_path / "motion.py", "a") as f:
        f.write("\n")
    edited = aot.key()
    assert edited != first
    monkeypatch.setattr(aot, "_library_stamp", lambda name: name.encode() + b"9.9")
    assert aot.key() != edited


@pytest.fixture(scope="module")
def built() -> Path:
    """The module for the current sources, built (once) where udrill keeps it."""
    module = aot.ensure()
    assert module is not None, aot.failure()
    return aot.path()


def _ensure_in(directory: Path, extra: str = "", copy_of: Path | None = None):
    # copy_of: the "build" copies that module (after a second, so that two runs overlap):
    # the lock, the digest and the renaming are tested without compiling again (the real
    # build: the `built` fixture, test_startup_imports, the kernel='aot' agreement tests)
    fake = ""
    if copy_of is not None:
        script = directory.parent / f"{directory.name}-copy.py"
        script.write_text("import shutil, sys, time\ntime.sleep(1)\n"
                          f"shutil.copy({str(copy_of)!r}, sys.argv[1])\n")
        fake = ("import sys\n"
                f"aot.build_command = lambda d, n: [sys.executable, {str(script)!r}, str(d)]\n")
    code = ("import warnings; warnings.simplefilter('error')\n"
            "from ultradrill_cli import aot\n"
            "notes = []; aot.on_build = notes.append\n"
            f"{fake}{extra}"
            "m = aot.ensure()\n"
            "print('LOADED', m is not None, 'BUILT', len(notes))\n")
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "UDRILL_AOT": str(directory)})


def test_concurrent_runs_build_the_module_once_and_all_load_it(tmp_path, built):
    runs = [_ensure_in(tmp_path, copy_of=built) for _ in range(2)]
    outs = [r.communicate(timeout=600) for r in runs]
    assert all(r.returncode == 0 for r in runs), [o[1][-2000:] for o in outs]
    lines = [o[0].strip().splitlines()[-1] for o in outs]
    assert all(line.startswith("LOADED True") for line in lines), lines
    assert sorted(int(line.split()[-1]) for line in lines) == [0, 1]   # one of them built it
    name = aot.path().name
    assert sorted(p.name for p in tmp_path.iterdir() if not p.name.endswith(".lock")) \
        == [name, name + ".sha256"]                                     # nothing half-made


@pytest.mark.parametrize("digest", [False, True])
def test_a_damaged_module_is_set_aside_and_built_anew(tmp_path, digest, built):
    target = tmp_path / aot.path().name
    target.write_bytes(b"not an extension module")
    if digest:      # a digest that is not the file's (the file changed after it was built)
        (tmp_path / (target.name + ".sha256")).write_text("0" * 64 + "\n")
    r = _ensure_in(tmp_path, "warnings.simplefilter('ignore')\n", copy_of=built)
    out, errs = r.communicate(timeout=600)
    assert r.returncode == 0, errs[-2000:]
    assert out.strip().splitlines()[-1] == "LOADED True BUILT 1"
    assert (tmp_path / f".{target.name}.broken").read_bytes() == b"not an extension module"


@pytest.fixture
def fresh_state(monkeypatch, tmp_path):
    """aot's memo emptied and its directory a new one, restored afterwards."""
    monkeypatch.setattr(aot, "_state", {})
    monkeypatch.setenv("UDRILL_AOT", str(tmp_path))
    return tmp_path


def test_a_build_that_fails_says_why_and_the_jit_runs_instead(fresh_state, monkeypatch):
    monkeypatch.setattr(aot, "build_command", lambda d, n: [
        sys.executable, "-c", "import sys; sys.exit('error: no C compiler found')"])
    with pytest.warns(RuntimeWarning, match="no C compiler found.*numba's JIT is used"):
        assert aot.ensure() is None
    assert "no C compiler" in aot.failure()
    marker = fresh_state / f"{aot.module_name()}.failed"
    assert sorted(fresh_state.iterdir()) == sorted([fresh_state / "udrill_kernels.lock", marker])
    assert "no C compiler" in marker.read_text()
    with warnings.catch_warnings():
        warnings.simplefilter("error")                   # said once, not at every run
        assert impact.kernel("auto") is impact.K.run_chunk.dispatcher()
    with pytest.raises(ValueError, match="could not be compiled ahead of time.*no C compiler"):
        impact.kernel("aot")
    # the next process with the same sources does not try again (the marker says why)
    monkeypatch.setattr(aot, "_state", {})
    monkeypatch.setattr(aot, "build_command", lambda d, n: pytest.fail("built again"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert aot.ensure() is None
    assert "no C compiler" in aot.failure()


def test_udrill_aot_off_uses_the_jit(monkeypatch):
    monkeypatch.setattr(aot, "_state", {})
    monkeypatch.setenv("UDRILL_AOT", "off")
    assert not aot.enabled() and aot.load() is None
    assert impact.kernel("auto") is impact.K.run_chunk.dispatcher()


def test_the_handles_run_the_module_once_it_is_loaded(built):
    module = aot.ensure()
    assert module is not None
    from ultradrill_cli import rock

    assert rock.punch_stiffness.aot is module.punch_stiffness
    assert rock.punch_stiffness(3e-3, 5e10, 0.25) == jit.python_twin(rock.punch_stiffness)(
        3e-3, 5e10, 0.25) == 2 * 3e-3 * 5e10 / (1 - 0.25 ** 2)
    assert impact.kernel("auto") is module.run_chunk


def test_where_the_module_is_kept_when_the_package_is_not_writable(tmp_path, monkeypatch):
    monkeypatch.delenv("UDRILL_AOT", raising=False)
    monkeypatch.setattr(aot, "HERE", tmp_path / "pkg")
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__pycache__").write_text("a file, not a directory")
    monkeypatch.setenv("UDRILL_CACHE_DIR", str(tmp_path / "cache"))
    assert aot.directory() == tmp_path / "cache"         # udrill's cache, as the unit cache
    monkeypatch.setenv("UDRILL_CACHE_DIR", "off")         # none: not a directory named "off"
    assert aot.directory() == tmp_path / "pkg" / "__pycache__"
    monkeypatch.setenv("UDRILL_AOT", str(tmp_path / "mine"))
    assert aot.directory() == tmp_path / "mine"
