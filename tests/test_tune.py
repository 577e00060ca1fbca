"""udrill tune: root-finding against a closed form (a uniform rod, c / 2L), optimizations whose
optimum is known analytically (a bound; an active power constraint on a linear model), failures
(unreachable target, no feasible design), all solved in this process by the pure functions of
``ultradrill_cli.tune``; and through the command: the tuned YAML run again, the history file,
bad usage, resume, a Dask cluster."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import h5py
import pytest
from conftest import udrill

from ultradrill_cli import sweep as sw
from ultradrill_cli import transducer as T
from ultradrill_cli import tune as tuning
from ultradrill_cli.config import EPS0, load_config, load_raw, material_library

FAST_SETS = ["simulation.impedance.n_points=401", "simulation.impedance.refine_points=201",
             "simulation.impedance.mode_points=5"]
FAST = [a for s in FAST_SETS for a in ("--set", s)]


def solve(config, params, sets=FAST_SETS, **goal):
    """A tuning problem solved in this process: (result figures, evaluator)."""
    raw, cfg, _ = load_raw(config, sets)
    resolved = cfg.model_dump(mode="python")
    problem = tuning.make_problem(resolved, cfg.requirements, params, **goal)
    tuning.check_bounds(problem, raw, resolved)
    ev = tuning.evaluator(problem, raw, resolved, sw.base_yaml(cfg), jobs=1)
    outcome = tuning.solve(problem, ev)
    return tuning.result_of(problem, outcome, ev, 0.0), ev


def tune_json(*args, cwd, code=0):
    r = udrill("tune", *args, "--json", cwd=cwd)
    assert r.returncode == code, r.stderr
    assert "Traceback" not in r.stderr
    return json.loads(r.stdout), r.stderr


# --------------------------------------------------------------------------- a known root

ROD_BACK, RING, ROD_FRONT = 0.050, 0.005, 0.050  # m


def rod_config(tmp_path):
    """A steel rod, 50 mm + ring + 50 mm, with a ring whose open-circuit constants are the
    steel's: rho = rho_steel and s33^D = s33^E (1 - k33^2) = s33^E - d33^2 / eps33^T = 1 / E.

    Why this is exact: a 33-mode ring with end electrodes carries a uniform D (Gauss), so
    open-circuited (I = 0) it is exactly a rod with compliance s33^D. The antiresonance of the
    electrical impedance (|Z| -> infinity, lossless here) is then the free-free resonance of a
    uniform steel rod of length L_total: f = c / (2 L_total), c = sqrt(E / rho), with no
    approximation (tests/test_transducer checks v^D / 2t of a bare bar to 1e-10)."""
    steel = material_library()["steel_45"]
    E, rho = steel["youngs_modulus"], steel["density"]
    d33, eps_r = 1.2e-10, 1000.0
    s33e = 1 / E + d33**2 / (eps_r * EPS0)
    text = f"""
extends: prototype
name: rod
transducer:
  bolt: null
  back_mass: {{material: {{base: steel_45, q_m: null}}, length: {ROD_BACK}, diameter: 20 mm,
              inner_diameter: 0}}
  stack:
    material: {{base: pzt8, density: {rho}, s33_e: {s33e!r}, d33: {d33}, eps33_t_rel: {eps_r},
               k33: null, q_m: null, tan_delta: 0}}
    rings: 1
    thickness: {RING}
    diameter: 20 mm
    inner_diameter: 0
  horn:
    - {{shape: uniform, material: {{base: steel_45, q_m: null}}, length: 50 mm,
       diameter: 20 mm}}
drive:
  frequency_band: [15 kHz, 35 kHz]
"""
    path = tmp_path / "rod.yaml"
    path.write_text(text)
    return path, math.sqrt(E / rho)


@pytest.mark.parametrize("method", ["brentq", "toms748"])
def test_rod_length_for_a_resonance_is_c_over_2f(tmp_path, method):
    path, c = rod_config(tmp_path)
    f = 24_000.0
    res, _ = solve(path, ["transducer.horn[0].length=40mm:60mm"],
                   target="antiresonance_hz=24 kHz", tol=1e-11, method=method)
    exact = c / (2 * f) - ROD_BACK - RING
    assert res["converged"] and res["target"] == f
    # tol 1e-11 on f gives |dL| <= 1e-11 * L_total: 1e-12 m
    assert res["parameters"]["transducer.horn[0].length"] == pytest.approx(exact, abs=3e-12)
    assert res["value"] == pytest.approx(f, rel=1e-11)
    assert res["evaluations"] <= 15


def test_the_tuned_config_lands_beside_the_history_by_default(tmp_path):
    out = tmp_path / "sub" / "h.h5"
    out.parent.mkdir()
    res, _ = tune_json("--param", "voltage=1:50", "--target", "tip_amplitude_m=22um",
                       "--out", out, *FAST, cwd=tmp_path)
    assert res["converged"] and Path(res["output_config"]) == out.with_suffix(".yaml")
    assert out.with_suffix(".yaml").is_file() and not (tmp_path / "runs").exists()


def test_the_tuned_yaml_gives_the_tuned_figure_again(tmp_path):
    path, _ = rod_config(tmp_path)
    res, _ = tune_json(str(path), "--param", "transducer.horn[0].length=40mm:60mm",
                       "--target", "antiresonance_hz=24 kHz", "--tol", "1e-11",
                       "--out", "t.h5", "--out-config", "t.yaml", *FAST, cwd=tmp_path)
    assert res["converged"] and res["output_config"] == "t.yaml"
    # the written YAML is a config for every command and gives the tuned figure again
    r = udrill("impedance", "t.yaml", "--json", "--no-save", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["antiresonance_hz"] == pytest.approx(res["value"], rel=1e-13)


def test_horn_length_for_the_prototypes_resonance_and_its_history_file(tmp_path):
    res, _ = tune_json("--param", "transducer.horn[2].length=60mm:80mm", "--target",
                       "resonance_hz=16140", "--out", "len.h5", "--out-config", "len.yaml",
                       *FAST, cwd=tmp_path)
    # the prototype's own thin section (69.9067 mm, fitted to 16140 Hz at 2001 points)
    assert res["parameters"]["transducer.horn[2].length"] == pytest.approx(0.0699067, abs=2e-6)
    assert abs(res["value"] - 16140) <= 16140 * 1e-6
    with h5py.File(tmp_path / "len.h5", "r") as f:
        assert f.attrs["kind"] == "tune" and "git_commit" in f.attrs
        assert "transducer" in f["config"][()].decode()
        h = f["tune/history"]
        n = h["status"].shape[0]
        assert n == res["evaluations"]
        for col in ("input_transducer.horn[2].length", "resonance_hz", "feasible", "key",
                    "phase", "summary_json"):
            assert h[col].shape == (n,)
        assert h["resonance_hz"].attrs["units"] == "Hz"
        assert json.loads(f["tune"].attrs["summary_json"])["converged"] is True
        tuned = f["tune/tuned_config"][()].decode()
    assert tuned == (tmp_path / "len.yaml").read_text()


def test_voltage_for_a_tip_amplitude_is_linear():
    res, _ = solve(None, ["voltage=1:50"], target="tip_amplitude_m=22um")
    # the model is linear in the voltage: V = 22 um / (tip displacement per volt)
    cfg = load_config(None, FAST_SETS)[0]
    per_volt = T.analyze(cfg).figures["tip_displacement_per_volt_m_v"]
    assert res["parameters"]["voltage"] == pytest.approx(22e-6 / per_volt, rel=2e-6)
    assert res["parameters"]["voltage"] == pytest.approx(7.03, abs=0.01)


# --------------------------------------------------------------------------- optima

def req_config(tmp_path, limit="0.5 W"):
    path = tmp_path / "req.yaml"
    path.write_text(f'extends: prototype\nname: req\nrequirements:\n'
                    f'  - "electrical_power_w <= {limit}"\n'
                    f'simulation:\n  impedance: {{n_points: 401, refine_points: 201, '
                    f'mode_points: 5}}\n')
    return path


def power_per_volt_sq(path):
    fig = T.analyze(load_config(path, ["drive.voltage=1"])[0]).figures
    return fig["electrical_power_w"], fig["tip_displacement_per_volt_m_v"]


def test_maximum_of_a_monotone_figure_is_at_the_bound():
    res, _ = solve(None, ["voltage=1:50"], maximize="tip_amplitude_m")
    assert res["converged"] and res["parameters"]["voltage"] == 50.0
    res, _ = solve(None, ["voltage=1:50"], minimize="electrical_power_w")
    assert res["parameters"]["voltage"] == 1.0


@pytest.mark.parametrize("method", ["local", "de"])
def test_active_power_requirement_gives_the_analytic_voltage(tmp_path, method):
    # P = P1 V^2 and u = u1 V (linear model): max u subject to P <= 0.5 W is V* = sqrt(0.5/P1)
    path = req_config(tmp_path)
    p1, u1 = power_per_volt_sq(path)
    v_star = math.sqrt(0.5 / p1)
    res, ev = solve(path, ["voltage=1:50"], [], maximize="tip_amplitude_m", method=method,
                    seed=3)
    assert res["converged"] and res["feasible"]
    # the constraint is held with a relative margin of tol (1e-6) on the power: 5e-7 on V
    assert res["parameters"]["voltage"] == pytest.approx(v_star, rel=2e-6)
    assert res["parameters"]["voltage"] <= v_star
    assert res["value"] == pytest.approx(u1 * v_star, rel=2e-6)
    assert res["method"] == method and res["seed"] == (3 if method == "de" else None)
    assert {e.feasible for e in ev.history} == {True, False}


def test_history_file_of_an_optimization(tmp_path):
    res, _ = tune_json(str(req_config(tmp_path)), "--param", "voltage=1:50", "--maximize",
                       "tip_amplitude_m", "--method", "de", "--seed", "3", "--out", "o.h5",
                       cwd=tmp_path)
    with h5py.File(tmp_path / "o.h5", "r") as f:
        info = json.loads(f["tune"].attrs["summary_json"])
        assert info["method"] == "de" and info["seed"] == 3
        assert info["evaluations"] == res["evaluations"]
        h = f["tune/history"]
        assert "electrical_power_w" in h and set(h["feasible"][()]) == {0, 1}
        assert h["electrical_power_w"].attrs["units"] == "W"


# --------------------------------------------------------------------------- failures

def test_unreachable_target_names_the_closest_figure(tmp_path):
    res, _ = solve(None, ["transducer.horn[2].length=60mm:80mm"], target="resonance_hz=30kHz")
    assert not res["converged"]
    # the shortest thin section gives the highest resonance
    assert res["parameters"]["transducer.horn[2].length"] == pytest.approx(0.06)
    assert "not reached" in res["message"] and "closest" in res["message"]
    assert f"{res['value']:.8g}" in res["message"]
    # the command: exit 1, the reason on stderr, no tuned config
    out, err = tune_json("--param", "transducer.horn[2].length=60mm:80mm", "--target",
                         "resonance_hz=30kHz", *FAST, cwd=tmp_path, code=1)
    assert out["output_config"] is None and out["message"] == res["message"]
    assert "tune failed" in err and not list(tmp_path.glob("runs/*.yaml"))


def test_no_feasible_design_names_the_least_violating_one(tmp_path):
    path = req_config(tmp_path, "1e-9 W")
    res, _ = solve(path, ["voltage=1:50"], [], maximize="tip_amplitude_m")
    assert not res["converged"] and not res["feasible"]
    assert "no feasible design" in res["message"]
    assert "voltage=1," in res["message"] and "electrical_power_w" in res["message"]


@pytest.mark.parametrize("args, words", [
    (["--param", "no.such.path=1:2", "--target", "resonance_hz=16140"], "not a field"),
    (["--param", "voltage=1:50", "--target", "resonance_hz"], "FIGURE=VALUE"),
    (["--param", "voltage=1:50", "--target", "no_such_hz=3"], "unknown figure"),
    (["--param", "voltage=1:50", "--target", "resonance_hz=3 kg"], "resonance_hz"),
    (["--param", "voltage=1:50", "--maximize", "nope"], "unknown figure"),
    (["--param", "voltage=1:50", "--param", "u0", "--target", "resonance_hz=1"], "one parameter"),
    (["--param", "voltage=1:2:3", "--target", "resonance_hz=1"], "lo:hi"),
    (["--param", "voltage=1:50"], "exactly one of"),
    (["--param", "transducer.horn[2].length=1V:2V", "--target", "resonance_hz=1"], "length"),
    (["--param", "voltage=1:50", "--maximize", "k_eff", "--method", "nope"], "--method"),
])
def test_bad_usage_exits_2_without_traceback(tmp_path, args, words):
    r = udrill("tune", *args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and words in r.stderr
    assert not (tmp_path / "runs").exists() or not list((tmp_path / "runs").glob("*.h5"))


# --------------------------------------------------------------------------- resume

def test_resume_takes_evaluations_from_the_history(tmp_path):
    args = ["--param", "transducer.horn[2].length=60mm:80mm", "--target", "resonance_hz=16140",
            "--out", "r.h5", *FAST]
    # a run cut short (budget of 3) leaves a history of 3 evaluations and exit 1
    cut, _ = tune_json(*args, "--max-evals", "3", cwd=tmp_path, code=1)
    assert cut["evaluations"] == 3 and not cut["converged"]
    fresh, _ = tune_json(*args[:-8], "--out", "fresh.h5", *FAST, cwd=tmp_path)
    res, _ = tune_json(*args, "--resume", "r.h5", cwd=tmp_path)
    assert res["converged"] and res["resumed"] == 3
    assert res["computed"] == fresh["evaluations"] - 3
    assert res["parameters"] == fresh["parameters"]
    # resuming a finished run recomputes nothing
    again, _ = tune_json(*args, "--resume", "r.h5", cwd=tmp_path)
    assert again["computed"] == 0 and again["parameters"] == fresh["parameters"]
    with h5py.File(tmp_path / "r.h5", "r") as f:
        assert list(f["tune/history/resumed"][()]) == [1] * again["evaluations"]


# --------------------------------------------------------------------------- a Dask cluster

def test_batches_on_a_dask_cluster_match_the_local_run(tmp_path, dask_cluster):
    # an unreachable target: the ends and the bracket scan are batches (through sweep.execute)
    args = ["--param", "transducer.horn[2].length=60mm:80mm", "--target",
            "resonance_hz=30kHz", *FAST]
    tune_json(*args, "--out", "local.h5", cwd=tmp_path, code=1)
    tune_json(*args, "--out", "dask.h5", "--backend", "dask", "--scheduler", dask_cluster,
              "--jobs", "2", cwd=tmp_path, code=1)
    with h5py.File(tmp_path / "local.h5") as a, h5py.File(tmp_path / "dask.h5") as b:
        for col in ("key", "resonance_hz", "input_transducer.horn[2].length"):
            assert list(a["tune/history"][col][()]) == list(b["tune/history"][col][()])


def test_resume_of_a_file_that_is_not_a_tune_history_is_a_usage_error(tmp_path):
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    r = udrill("tune", "--param", "voltage=1:50", "--maximize", "k_eff", "--resume", junk)
    assert r.returncode == 2 and "not a udrill tune file" in " ".join(r.stderr.split())
    assert junk.read_text() == "not hdf5"


# --------------------------------------------------------------------------- the live line

@pytest.mark.parametrize("terminal, args, shown", [
    (True, [], True),             # a terminal: evaluations so far and the best so far
    (True, ["--json"], False),    # --json: stdout is one object, stderr quiet
    (False, [], False),           # a pipe or a file: nothing of the line
])
def test_live_line_counts_evaluations_on_a_terminal_only(monkeypatch, tmp_path, terminal, args,
                                                         shown):
    import io

    from rich.console import Console

    from ultradrill_cli.commands import _common

    screen = io.StringIO()
    monkeypatch.setattr(_common, "err", Console(file=screen, force_terminal=terminal,
                                                width=150))
    monkeypatch.setattr(_common, "PROGRESS_DELAY_S", 0.0)  # every step drawn at once
    r = udrill("tune", "--param", "voltage=1:50", "--maximize", "tip_amplitude_m",
               "--method", "de", "--jobs", "1", "--no-save", *FAST, *args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    text = screen.getvalue()
    if shown:
        counts = [int(n) for n in re.findall(r"udrill tune: (\d+)/\d+ evaluations; best "
                                             r"[0-9.e+-]+ m\b", text)]
        assert len(counts) >= 3 and counts == sorted(counts), text[-500:]
    else:
        assert "evaluations" not in text and "udrill tune" not in text
    if "--json" in args:
        assert json.loads(r.stdout)["converged"]


def test_live_line_says_the_closest_to_a_target_and_the_feasible_of_a_front():
    from types import SimpleNamespace

    from ultradrill_cli.commands.tune import LiveLine

    def row(value, ok=True, feasible=True):
        return SimpleNamespace(value=value, ok=ok, feasible=feasible)

    target = SimpleNamespace(mode="target", goal=SimpleNamespace(value=10.0), max_evals=50,
                             figure="resonance_hz")
    live = LiveLine(target, quiet=True)
    live.add([row(4.0), row(13.0), row(math.nan, ok=False)])
    assert live.text() == "3/50 evaluations; closest 13 Hz"
    live.add([row(9.0, feasible=False)])  # a target's closest need not be feasible
    assert live.text().endswith("; closest 9 Hz")
    minimum = SimpleNamespace(mode="minimize", goal=None, max_evals=50,
                              figure="electrical_power_w")
    live = LiveLine(minimum, quiet=True)
    live.add([row(2.0, feasible=False)])
    assert live.text() == "1/50 evaluations; none feasible yet"
    live.add([row(3.0), row(2.5), row(1.0, feasible=False)])
    assert live.text().endswith("; best 2.5 W")
    front = SimpleNamespace(mode="pareto", goal=None, max_evals=80, figure="a")
    live = LiveLine(front, quiet=True)
    live.add([row(1.0), row(2.0, feasible=False), row(math.nan, ok=False)])
    assert live.text() == "3/80 evaluations; 1 feasible"


def test_history_inputs_carry_their_units_and_show_lists_them(tmp_path):
    # bounds with units (pint's base units of a volt are kg m2 / (A s3)) and a plain number
    res, _ = tune_json("--param", "voltage=1V:50V", "--param", "alpha1=0.3:0.9", "--maximize",
                       "tip_amplitude_m", "--out", "u.h5", "--out-config", "u.yaml", *FAST,
                       cwd=tmp_path)
    assert res["converged"]
    with h5py.File(tmp_path / "u.h5", "r") as f:
        h = f["tune/history"]
        # SI numbers with the config field's unit, as a sweep's inputs
        assert h["input_voltage"].attrs["units"] == "V"
        assert h["input_alpha1"].attrs["units"] == "1"
        assert res["parameters"]["voltage"] in h["input_voltage"][()]  # in volts
    r = udrill("show", tmp_path / "u.h5", "--json")
    assert r.returncode == 0, r.stderr
    params = json.loads(json.loads(r.stdout)["groups"]["tune"]["params"])
    assert {p["name"]: p["unit"] for p in params} == {"voltage": "V", "alpha1": "1"}
