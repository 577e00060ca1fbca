"""numba's on-disk cache keyed on the compiled modules' sources (:func:`jit._set_cache_dir`):
numba keys a cached function on its own file's time stamp, so an edit to a function it calls
in another module left the caller's machine code stale (``rod._foot_event`` under the
lattice's kernel, session 9).  A package of two modules, the caller's file untouched, the
callee's edited: the next process runs the new callee."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from ultradrill_cli import jit

pytestmark = pytest.mark.skipif(not jit.HAVE_NUMBA, reason="numba is not installed")


def test_the_key_follows_the_sources(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("x = 1\n")
    b.write_text("y = 1\n")
    k0 = jit.source_key([a, b])
    assert jit.source_key([b, a]) == k0                 # the order given does not matter
    b.write_text("y = 2\n")
    assert jit.source_key([a, b]) != k0
    b.write_text("y = 1\n")
    assert jit.source_key([a, b]) == k0


def test_an_edited_callee_in_another_module_is_compiled_again(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    shutil.copy(Path(jit.__file__), pkg / "jit.py")
    (pkg / "callee.py").write_text(textwrap.dedent("""
        from .jit import njit

        @njit
        def g(x):
            return x + 1.0
        """))
    (pkg / "plain.py").write_text(textwrap.dedent("""
        def h(x):
            return 0.0 * x
        """))
    (pkg / "caller.py").write_text(textwrap.dedent("""
        from . import plain as P
        from .callee import g
        from .jit import njit

        hh = njit(P.h)      # a plain function compiled here (as motion does roots')

        @njit
        def f(x):
            return 2.0 * g(x) + hh(x)
        """))
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR",
                                                            "NUMBA_DISABLE_JIT")}
    env["PYTHONPATH"] = str(tmp_path)

    def run():
        out = subprocess.run([sys.executable, "-c", "from pkg.caller import f; print(f(1.0))"],
                             env=env, capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return float(out.stdout.split()[-1])

    assert run() == 4.0
    assert run() == 4.0                                  # from the cache
    caches = list((pkg / "__pycache__").glob("numba-*"))
    assert len(caches) == 1 and any(caches[0].rglob("*.nbi"))
    stamp = os.stat(pkg / "caller.py")
    (pkg / "callee.py").write_text((pkg / "callee.py").read_text().replace("1.0", "3.0"))
    os.utime(pkg / "caller.py", ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
    assert run() == 8.0                                  # numba's own key gives 4.0 again
    (pkg / "plain.py").write_text((pkg / "plain.py").read_text().replace("0.0 * x", "x"))
    os.utime(pkg / "caller.py", ns=(stamp.st_atime_ns, stamp.st_mtime_ns))
    assert run() == 9.0                                  # the plain module is in the key
    assert [p.name for p in (pkg / "__pycache__").glob("numba-*")] != [caches[0].name]
