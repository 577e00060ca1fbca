"""Faults, concurrency and hostile input (issue 12): nothing lost, nothing leaked, nothing
hung. Each test reproduced its fault before the fix; docs/faults.md lists them."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import PY, udrill, udrill_process

from ultradrill_cli import store
from ultradrill_cli import sweep as sw
from ultradrill_cli.config import ConfigError, load_config, load_raw

FAST_IMPEDANCE = "simulation.impedance.n_points=201"
FAST_IMPACT = "simulation.impact.duration=0.02"
# a sweep that goes parallel (loky workers) and lasts some seconds
SLOW = ["--param", "transducer.horn[2].length=60 mm:80 mm:24", "--solver", "impedance",
        "--set", "simulation.impedance.n_points=4001", "--jobs", "2"]
# long enough per case (about 0.3 s) for the sweep to start its loky workers
PARALLEL = ["--param", "transducer.horn[2].length=60 mm:80 mm:40", "--solver", "impedance",
            "--set", "simulation.impedance.n_points=16001", "--jobs", "2"]


def flat(text: str) -> str:
    """Messages with rich's line wrapping undone."""
    return " ".join(text.split())


def leftovers(directory: Path) -> list[str]:
    """Temporary files a run must never leave behind."""
    return sorted(p.name for p in Path(directory).rglob("*")
                  if p.name.endswith((".partial", ".tmp", ".lock")))


def wait_for(predicate, timeout: float = 120.0, step: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step)
    return False


# --------------------------------------------------------------------------- concurrency

CONCURRENT = r"""
import multiprocessing as mp, os, sys
from ultradrill_cli.cli import app

RUNS = {
    "impedance": ["impedance", "--set", "simulation.impedance.n_points=201"],
    "impact": ["impact", "--set", "simulation.impact.duration=0.02"],
    "contact": ["contact"],
    "drill": ["drill"],
}

def run(args, barrier):
    barrier.wait()
    try:
        app(args + ["--json"], standalone_mode=False)
    except SystemExit as exc:
        os._exit(exc.code or 0)
    os._exit(0)

if __name__ == "__main__":
    os.chdir(sys.argv[1])
    for args in RUNS.values():  # warm up: imports and caches, before forking
        app(args + ["--no-save", "--json"], standalone_mode=False)
    ctx = mp.get_context("fork")
    codes = {}
    for name, args in RUNS.items():
        barrier = ctx.Barrier(8)
        procs = [ctx.Process(target=run, args=(args, barrier)) for _ in range(8)]
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        codes[name] = [p.exitcode for p in procs]
    print("CODES", codes)
"""


def test_eight_concurrent_runs_of_each_solver_with_default_names_all_land(tmp_path):
    # forked after a warm-up, so the 8 runs of a solver start in the same instant
    script = tmp_path / "runs_together.py"
    script.write_text(CONCURRENT)
    work = tmp_path / "work"
    work.mkdir()
    r = subprocess.run([PY, str(script), str(work)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    codes = eval(r.stdout.split("CODES", 1)[1])  # a dict literal we printed ourselves
    for name in ("impedance", "impact", "contact", "drill"):
        assert codes[name] == [0] * 8, (name, codes[name])
        files = sorted((work / "runs").glob(f"{name}-prototype-*.h5"))
        assert len(files) == 8, (name, [f.name for f in files])
        for f in files:
            with h5py.File(f) as h:
                assert h.attrs["kind"] == name
    assert leftovers(work) == []


def test_default_names_are_unique_within_one_process_and_second():
    names = {store.default_path("impedance", "prototype") for _ in range(2000)}
    assert len(names) == 2000
    stamp = store.utc_stamp()
    assert "." in stamp.split("Z")[0]  # sub-second time


def test_a_locked_sweep_file_is_refused_naming_file_and_holder(tmp_path):
    out = tmp_path / "s.h5"
    with store.locked(out):
        r = udrill("sweep", "--param", "voltage=10,20", "--set", FAST_IMPEDANCE,
                   "--out", str(out), "--json")
    assert r.returncode == 2, r.stderr
    assert str(out) in flat(r.stderr).replace("\n", "") and str(os.getpid()) in flat(r.stderr)
    assert not out.exists() and not Path(str(out) + ".journal").exists()
    # the lock goes with its holder; the next writer goes ahead
    r = udrill("sweep", "--param", "voltage=10,20", "--set", FAST_IMPEDANCE,
               "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    assert leftovers(tmp_path) == []


def test_a_lock_of_a_dead_process_does_not_block(tmp_path):
    out = tmp_path / "s.h5"
    holder = subprocess.Popen([PY, "-c", "import sys,time; from ultradrill_cli import store\n"
                               "with store.locked(sys.argv[1]):\n"
                               "    print('held', flush=True); time.sleep(600)", str(out)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(store.Locked) as info, store.locked(out):
            pass
        assert info.value.holder == str(holder.pid)
    finally:
        holder.kill()
        holder.wait()
    with store.locked(out):  # SIGKILL released the kernel's lock
        pass


def test_two_sweeps_on_one_out_one_refused_the_other_complete(tmp_path):
    out = tmp_path / "s.h5"
    args = ["sweep", *SLOW[:-2], "--jobs", "1", "--out", str(out), "--json"]
    first = subprocess.Popen([PY, "-m", "ultradrill_cli", *args], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for(lambda: Path(str(out) + ".lock").exists()
                        or Path(str(out) + ".journal").exists() or first.poll() is not None)
        first_running = first.poll() is None
        second = udrill(*args)  # in this process: no start-up time, so surely while the first
        a_out, a_err = first.communicate(timeout=300)
    finally:
        if first.poll() is None:
            first.kill()
    if not first_running:
        pytest.skip("the first sweep ended before the second one started")
    assert second.returncode == 2, second.stderr
    assert "in use" in flat(second.stderr) and str(first.pid) in flat(second.stderr)
    assert "s.h5" in flat(second.stderr)
    assert first.returncode == 0, a_err
    info = json.loads(a_out)
    assert info["ran"] == 24 and info["failed"] == 0
    t = store.read_sweep(out)
    assert int((t["status"] == 0).sum()) == 24
    assert leftovers(tmp_path) == []


# --------------------------------------------------------------------------- limits

BOMB = "\n".join(["a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
                 + [f"{c}: &{c} [{', '.join(['*' + p] * 9)}]"
                    for p, c in zip("abcdefgh", "bcdefghi")])


def test_yaml_alias_bomb_is_refused(tmp_path):
    cfg = tmp_path / "bomb.yaml"
    cfg.write_text(BOMB + "\n")
    r = udrill("impedance", str(cfg), "--no-save")
    assert r.returncode == 2 and "aliases" in flat(r.stderr) and len(r.stderr) < 2000
    r = udrill("impedance", "--set", "drive.voltage=" + BOMB.replace("\n", ", ").join("{}"),
               "--no-save")
    assert r.returncode == 2 and len(r.stderr) < 2000


def test_config_file_size_is_bounded(tmp_path):
    cfg = tmp_path / "big.yaml"
    cfg.write_text("# " + "x" * (1 << 20) + "\n")
    r = udrill("impedance", str(cfg), "--no-save")
    assert r.returncode == 2 and "1 MiB" in flat(r.stderr)


def test_a_huge_value_is_cut_before_it_is_formatted():
    from ultradrill_cli import config

    big = [[list(range(1000))] * 1000] * 1000  # 1e9 numbers if formatted whole
    assert len(config._given(big)) <= 60
    with pytest.raises(ConfigError) as info:
        config.validate({"drive": {"voltage": big}})
    assert all(len(given) <= 60 for _, given, _ in info.value.rows)


def test_case_count_is_checked_from_the_spec_before_building_values(tmp_path, monkeypatch):
    real = np.linspace

    def guarded(lo, hi, n, *a, **k):
        assert n <= sw.MAX_CASES, "built the values before checking the cap"
        return real(lo, hi, n, *a, **k)

    monkeypatch.setattr(sw.np, "linspace", guarded)
    r = udrill("sweep", "--param", "u0=1um:40um:100000000", "--out", str(tmp_path / "a.h5"))
    assert r.returncode == 2 and str(sw.MAX_CASES) in flat(r.stderr)
    r = udrill("sweep", "--param", "u0", "--sample", "lhs", "--n", "100000000",
               "--out", str(tmp_path / "b.h5"))
    assert r.returncode == 2 and str(sw.MAX_CASES) in flat(r.stderr)
    r = udrill("sweep", "--param", "u0=1um:2um:5000", "--param", "f=1:2:5000",
               "--out", str(tmp_path / "c.h5"))
    assert r.returncode == 2 and str(sw.MAX_CASES) in flat(r.stderr)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("spec, word", [("u0=10 kg:40 kg:3", "[mass]"),
                                        ("rock=granite,basalt", "basalt"),
                                        ("u0=10um,10kg", "[mass]")])
def test_hopeless_sweep_values_are_refused_before_any_case(tmp_path, monkeypatch, spec, word):
    ran = []
    monkeypatch.setattr(sw, "run_case", lambda *a, **k: ran.append(a))
    r = udrill("sweep", "--param", spec, "--out", str(tmp_path / "s.h5"))
    assert r.returncode == 2 and word in flat(r.stderr) and ran == []
    assert list(tmp_path.iterdir()) == []


def test_jobs_follows_joblib(monkeypatch, tmp_path):
    from ultradrill_cli.commands import _common

    monkeypatch.setattr(_common.os, "cpu_count", lambda: 4)
    assert [_common.n_workers(j) for j in (1, 3, -1, -2, -4)] == [1, 3, 4, 3, 1]
    assert _common.n_workers(-1, "dask") == -1
    for bad in ("0", "-5"):
        r = udrill("sweep", "--param", "voltage=10,20", "--jobs", bad,
                   "--out", str(tmp_path / "s.h5"))
        assert r.returncode == 2 and "--jobs" in flat(r.stderr), bad
    help_text = udrill("sweep", "--help").stdout
    assert "-1" in help_text and "-2" in help_text and "joblib" in help_text
    assert list(tmp_path.iterdir()) == []


def test_extends_never_echoes_a_file_that_is_not_a_config(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("root:x:0:0:hunter2-password:/root:/bin/bash\n")
    secret_map = tmp_path / "secret.yaml"
    secret_map.write_text("token: hunter2-password\nuser: admin\n")
    for target in (secret, secret_map):
        cfg = tmp_path / "c.yaml"
        cfg.write_text(f"extends: {target}\n")
        r = udrill("impedance", str(cfg), "--no-save")
        assert r.returncode == 2
        assert "hunter2" not in r.stderr and "admin" not in r.stderr, r.stderr
    r = udrill("impedance", str(secret), "--no-save")
    assert r.returncode == 2 and "hunter2" not in r.stderr


# --------------------------------------------------------------------------- clean failures


@pytest.mark.parametrize("value", ["[1,2", "(138 V", "138 V)", "1 [V"])
def test_unit_parser_tokenizer_errors_exit_2(tmp_path, value):
    r = udrill("impedance", "--set", f"drive.voltage={value}", "--no-save")
    assert r.returncode == 2 and "drive.voltage" in flat(r.stderr)
    cfg = tmp_path / "c.yaml"
    cfg.write_text(f"extends: prototype\ndrive:\n  voltage: {json.dumps(value)}\n")
    r = udrill("impedance", str(cfg), "--no-save")
    assert r.returncode == 2 and "drive.voltage" in flat(r.stderr)


def test_rich_markup_in_user_text_is_shown_not_rendered(tmp_path):
    # FORCE_COLOR makes stderr a terminal for rich: the table path, with markup
    env = dict(os.environ, FORCE_COLOR="1")
    r = udrill_process("impedance", "--set", "drive.voltage=5 [/bold]V", "--no-save", env=env)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "[/bold]" in flat(r.stderr)
    r = udrill_process("sweep", "--param", "nope[/red]=1,2", "--out", tmp_path / "s.h5",
                       env=env)
    assert r.returncode == 2 and "Traceback" not in r.stderr and "[/red]" in flat(r.stderr)


@pytest.mark.parametrize("command", [
    ["sweep", "--param", "voltage=10,20", "--set", FAST_IMPEDANCE],
    ["tune", "--param", "voltage=10:100", "--target", "tip_amplitude_m=5 um", "--set",
     FAST_IMPEDANCE],
    ["impedance", "--set", FAST_IMPEDANCE],
])
def test_unwritable_out_exits_2_before_any_work(tmp_path, command):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    r = udrill(*command, "--out", str(blocker / "x.h5"))
    assert r.returncode == 2 and "cannot write" in flat(r.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def _sweep_file(tmp_path) -> Path:
    out = tmp_path / "good.h5"
    r = udrill("sweep", "--param", "voltage=10,20", "--set", FAST_IMPEDANCE, "--out", str(out),
               "--json")
    assert r.returncode == 0, r.stderr
    return out


def test_resume_of_empty_truncated_or_foreign_files_exits_2(tmp_path):
    good = _sweep_file(tmp_path)
    empty = tmp_path / "empty.h5"
    empty.write_bytes(b"")
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    text = tmp_path / "text.h5"
    text.write_text("hello\n")
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.arange(3)
    result = tmp_path / "impedance.h5"
    assert udrill("impedance", "--set", FAST_IMPEDANCE, "--out", str(result)).returncode == 0
    for bad in (empty, truncated, text, foreign, result):
        before = bad.read_bytes()
        r = udrill("sweep", "--resume", str(bad), "--json")
        assert r.returncode == 2, (bad.name, r.stderr)
        assert "not a udrill sweep file" in flat(r.stderr) or "empty" in flat(r.stderr), r.stderr
        assert bad.read_bytes() == before  # untouched
    assert leftovers(tmp_path) == []


def test_a_truncated_journal_chunk_is_skipped_with_a_warning_and_rerun(tmp_path):
    raw, cfg, _ = load_raw(None, [FAST_IMPEDANCE])
    resolved = cfg.model_dump(mode="python")
    plan = sw.make_plan([sw.parse_param("voltage=10,20", resolved)[0]])
    base = sw.base_yaml(cfg)

    def key_of(i):
        return sw.case_key(base, plan.case(i), "impedance")

    out = tmp_path / "s.h5"
    st = store.SweepStore(out, solver="impedance", plan=plan, config_yaml=base,
                          command_line="test", key_of=key_of)
    st.write()  # the plan, no case finished
    st.add([sw.run_case(raw, resolved, plan.case(i), "impedance", i, key_of(i), False)
            for i in range(2)])
    (chunk,) = Path(str(out) + ".journal").glob("chunk-*.npz")
    chunk.write_bytes(chunk.read_bytes()[:100])
    r = udrill("sweep", "--resume", str(out), "--json")
    assert r.returncode == 0, r.stderr
    assert "damaged journal chunk" in flat(r.stderr)
    info = json.loads(r.stdout)
    assert info["resumed"] == 0 and info["ran"] == 2
    assert list(store.read_sweep(out)["status"]) == [0, 0]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_dask_scheduler_exits_2_and_leaves_no_file(tmp_path):
    pytest.importorskip("distributed")
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s")
    out = tmp_path / "s.h5"
    r = udrill_process("sweep", "--param", "voltage=10,20", "--set", FAST_IMPEDANCE,
                       "--backend", "dask", "--scheduler", f"tcp://127.0.0.1:{_free_port()}",
                       "--out", out, env=env, timeout=120)
    assert r.returncode == 2, r.stderr
    assert "cannot reach the Dask scheduler" in flat(r.stderr) and "2s" in flat(r.stderr)
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []
    r = udrill("sweep", "--param", "voltage=10,20", "--backend", "ray", "--out", str(out))
    assert r.returncode == 2 and list(tmp_path.iterdir()) == []


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            with contextlib.suppress(OSError):
                stat = (d / "stat").read_text()
                if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _start_parallel_sweep(tmp_path, args=PARALLEL, chunks=2):
    out = tmp_path / "s.h5"
    proc = subprocess.Popen([PY, "-m", "ultradrill_cli", "sweep", *args, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    journal = Path(str(out) + ".journal")
    # the first case runs in the parent; the next chunks come from loky workers
    started = wait_for(lambda: proc.poll() is not None or (
        len(list(journal.glob("chunk-*.npz"))) >= chunks and len(_children(proc.pid)) >= 2))
    if not started or proc.poll() is not None:
        proc.kill()
        proc.communicate()
        pytest.skip("the sweep ended before its workers could be seen")
    return proc, out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_ctrl_c_during_a_sweep_exits_130_without_worker_tracebacks(tmp_path):
    # impact cases of a few seconds each: Ctrl-C while both workers are busy, which made
    # loky's manager thread die with a KeyError traceback
    # (ten minutes simulated: about 1.5 s a case, so that the Ctrl-C lands while the workers
    # run; a minute was 2 s a case while each worker still started numba, 0.15 s since the
    # solver is compiled ahead of time)
    proc, out = _start_parallel_sweep(tmp_path, ["--param", "u0=10um:30um:12", "--jobs", "2",
                                                 "--set", "simulation.impact.duration=600"],
                                      chunks=1)
    time.sleep(1.5)
    os.killpg(proc.pid, signal.SIGINT)  # a terminal's Ctrl-C reaches the whole group
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyError" not in err, err
    assert "udrill sweep --resume" in flat(err)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_workers_exit_when_the_parent_is_killed(tmp_path):
    proc, out = _start_parallel_sweep(tmp_path)
    workers = _children(proc.pid)
    try:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)  # not communicate(): orphaned workers would hold its pipes
        assert wait_for(lambda: not any(_alive(w) for w in workers), timeout=60, step=0.2), \
            [w for w in workers if _alive(w)]
    finally:
        for w in workers:
            with contextlib.suppress(OSError):
                if _alive(w):
                    os.kill(w, signal.SIGKILL)


@contextlib.contextmanager
def small_tmpfs(tmp_path, size="3m"):
    """A real tmpfs of ``size``, unmounted after; skip where mounting is refused."""
    mnt = tmp_path / "tmpfs"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {r.stderr.strip() or r.returncode}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def _fill(mnt: Path, leave: int) -> None:
    free = os.statvfs(mnt).f_bavail * os.statvfs(mnt).f_frsize
    with open(mnt / "filler", "wb") as fh:
        fh.write(b"\0" * max(0, free - leave))


@pytest.mark.skipif(sys.platform != "linux", reason="needs Linux mount")
def test_full_disk_exits_1_no_space_left_and_leaves_no_partial_file(tmp_path):
    with small_tmpfs(tmp_path) as mnt:
        _fill(mnt, 64 * 1024)
        r = udrill_process("impedance", "--set", "simulation.impedance.n_points=4001",
                           "--out", mnt / "x.h5")  # a subprocess: it used to segfault
        assert r.returncode == 1, (r.returncode, r.stderr[-1500:])
        assert "no space left" in flat(r.stderr) and "Traceback" not in r.stderr
        assert sorted(p.name for p in mnt.iterdir()) == ["filler"]
        r = udrill_process("sweep", "--param", "voltage=10:20:4", "--set",
                           "simulation.impedance.n_points=4001", "--arrays", "--jobs", "1",
                           "--out", mnt / "s.h5")
        assert r.returncode == 1, (r.returncode, r.stderr[-1500:])
        assert "no space left" in flat(r.stderr) and "Traceback" not in r.stderr
        assert leftovers(mnt) == [] and not (mnt / "s.h5").exists()


def test_plot_of_a_file_with_a_kind_but_no_group_exits_2(tmp_path):
    for kind in ("impedance", "impact", "sweep", "tune", "drill", "contact"):
        path = tmp_path / f"{kind}.h5"
        with h5py.File(path, "w") as f:
            f.attrs["kind"] = kind
        r = udrill("plot", str(path))
        assert r.returncode == 2, (kind, r.stderr)
        assert "cannot plot" in flat(r.stderr)


# --------------------------------------------------------------------------- resume


def test_resume_with_a_differing_param_set_or_config_is_refused(tmp_path):
    good = _sweep_file(tmp_path)
    before = good.read_bytes()
    r = udrill("sweep", "--resume", str(good), "--param", "voltage=10,30", "--json")
    assert r.returncode == 2 and "--param differs" in flat(r.stderr)
    assert "voltage=10,20" in flat(r.stderr) and "voltage=10,30" in flat(r.stderr)
    r = udrill("sweep", "--resume", str(good), "--set", "drive.frequency=16 kHz", "--json")
    assert r.returncode == 2 and "drive.frequency" in flat(r.stderr)
    cfg = tmp_path / "c.yaml"
    cfg.write_text("extends: prototype\nstem:\n  diameter: 9 mm\n")
    r = udrill("sweep", str(cfg), "--resume", str(good), "--set", FAST_IMPEDANCE, "--json")
    assert r.returncode == 2 and "stem.diameter" in flat(r.stderr) and "CONFIG" in flat(r.stderr)
    r = udrill("sweep", "--resume", str(good), "--solver", "impact", "--json")
    assert r.returncode == 2 and "impedance" in flat(r.stderr)
    assert good.read_bytes() == before
    # the same plan, given again, is a resume
    r = udrill("sweep", "--resume", str(good), "--param", "voltage=10,20", "--set",
               FAST_IMPEDANCE, "--json")
    assert r.returncode == 0 and json.loads(r.stdout)["resumed"] == 2


# --------------------------------------------------------------------------- fuzz

def test_load_config_still_takes_yaml_anchors():
    _, cfg, _ = load_raw(None, ["drive.voltage=&v 20"])
    assert cfg.drive.voltage == 20.0
    assert load_config(None, [])[0].drive.voltage > 0


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_ctrl_c_or_sigterm_during_a_single_run_says_interrupted_and_exits_130(tmp_path, sig):
    # Typer turns an unhandled Ctrl-C into a silent exit 130; udrill says what happened, and
    # takes SIGTERM (a scheduler, a CI timeout) the same way. A run of ten simulated hours
    # under the wall-time cap of 10 min: still running after 2 s
    out = tmp_path / "i.h5"
    proc = subprocess.Popen([PY, "-m", "ultradrill_cli", "impact", "--duration", "36000",
                             "--set", "simulation.impact.max_events=1000000000",
                             "--set", "simulation.impact.max_wall_s=600", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    time.sleep(2.0)
    assert proc.poll() is None, proc.communicate()
    if sig == "SIGINT":
        os.killpg(proc.pid, signal.SIGINT)  # a terminal's Ctrl-C reaches the whole group
    else:
        proc.terminate()
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "interrupted" and "Traceback" not in err, err
    assert not out.exists() and list(tmp_path.iterdir()) == []    # no half-written file


def test_a_reader_that_leaves_early_is_not_a_solver_failure():
    # `udrill drill | head -1`: stdout closed before the table is written; Click would exit 1
    # (a solver's failure): udrill exits 141 (128 + SIGPIPE, as a shell reports a writer
    # stopped by it), with no traceback
    proc = subprocess.Popen([PY, "-m", "ultradrill_cli", "impedance", "--no-save"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()
    err = proc.stderr.read()
    proc.wait(timeout=120)
    assert proc.returncode == 141, err
    assert "Traceback" not in err and "BrokenPipe" not in err, err
