"""``udrill impact`` with ``stem.model: elastic`` (docs/model.md 5.7.3): the free mass on the
rod solver. Against the rigid solver, an independent code, where the two chains are the same
(the block's flight to the horn and back), the energy ledger over a run, the refusals of what
the elastic chain does not model, and the result file."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from ultradrill_cli import drilling, elastic_impact
from ultradrill_cli.cli import app
from ultradrill_cli.config import ConfigError, load_config

FIXED = ["simulation.impact.body_free=false"]
runner = CliRunner()


def solve(*sets):
    return drilling.solve_impact(load_config(None, [*FIXED, *sets])[0])


@pytest.mark.parametrize("body_free", ["false", "true"])
def test_until_the_block_lands_the_chain_is_the_rigid_solvers(body_free):
    """Launched from the resting stem, the block flies to the vibrating horn and back: the
    rigid solver (certified roots of the closed forms) and the rod's top (its own flight and
    the horn's face, eq. 11 on a fixed body, eq. 14 on the free body pressed by the preload)
    give the same horn impact, the block's and the tip's velocity after it, to rounding; the
    landing differs only by where each stem's top is then (the rigid stem swings on the rock
    under its weight, the elastic one starts at its equilibrium), at the landing speed."""
    sets = [f"simulation.impact.body_free={body_free}", "simulation.impact.duration=2.4 ms"]
    rig = drilling.solve_impact(load_config(None, sets)[0])
    el = drilling.solve_impact(load_config(None, [*sets, "stem.model=elastic",
                                                  "stem.damping=none"])[0])
    assert list(rig.kind[:2]) == ["horn", "stem"]
    assert list(el.kind[:2]) == ["horn", "stem"]
    assert el.t[0] == pytest.approx(rig.t[0], rel=1e-14)
    assert el.ydot[0] == pytest.approx(rig.ydot[0], rel=1e-12)
    assert el.udot[0] == pytest.approx(rig.udot[0], rel=1e-12)
    dx = el.x[1] - rig.x[1]                        # m, the elastic top higher
    assert 0 < dx < 2e-9
    v_land = abs(el.ydot[1])                       # in direct contact the block's speed goes on
    assert el.t[1] - rig.t[1] == pytest.approx(-dx / v_land, rel=1e-3)


@pytest.mark.parametrize("body_free", ["false", "true"])
def test_the_ledger_closes_over_a_run_with_blows_and_radiation(body_free):
    """Tens of horn impacts, landings and blows on granite in 10 ms: the horn's work = the
    restitution losses + the rock's dissipation + what the foot radiated + what the block,
    the stem, the rock and the free body hold, at every transit of the waves; the foot's
    radiation and the blows are there."""
    res = drilling.solve_impact(load_config(None, [
        f"simulation.impact.body_free={body_free}", "simulation.impact.duration=10 ms",
        "stem.model=elastic", "stem.damping=none"])[0])
    s = res.summary()
    assert s["status"] == 0 and s["stem_model"] == "elastic"
    assert s["horn_impacts"] >= 5 and s["blows"] >= 5 and s["stem_impacts"] >= 5
    assert s["radiated_power_w"] > 0 and s["vibration_power_w"] > 0
    assert s["energy_balance_error"] <= 1e-11
    led = res.rod.ledger
    e = led["total_energy"]
    assert np.max(np.abs(e - e[0])) <= 1e-11 * led["horn_work"][-1]
    # the foot's own balance: the work the waves did on it is its spring's energy, the rock's
    # dissipation and the radiated energy
    foot = led["foot_elastic_energy"] + led["dissipation"] + led["radiated"]
    np.testing.assert_allclose(led["foot_work"], foot, rtol=0, atol=1e-11 * led["horn_work"][-1])


def test_stem_impacts_count_landings_after_a_flight_of_a_round_trip():
    """The block landing again on the ringing top within 2 L/c of leaving it is the same
    blow's contact, not a new stem impact."""
    tau = 2e-5
    res = elastic_impact.ElasticImpactResult(
        status=0, message="", t=np.array([0.0, 1e-3, 1.03e-3, 1.05e-3, 1.2e-3, 2e-3]),
        kind=np.array(["release", "stem", "release", "stem", "release", "stem"], dtype=object),
        **{k: np.zeros(6) for k in ("x", "xdot", "y", "ydot", "impulse", "energy_change",
                                    "stem_energy_change", "rock_peak_force", "udot",
                                    "horn_impulse", "rock_surface")},
        **{k: np.zeros(0) for k in ("t_samples", "x_samples", "y_samples", "u_samples",
                                    "rock_force_samples", "top_force_samples")},
        figures={"stem_transit_time_s": tau})
    assert list(res.stem_impacts) == [False, True, False, False, False, True]


@pytest.mark.parametrize("sets, field", [
    (["simulation.impact.body_free=false", "simulation.impact.horn=oscillator"],
     "simulation.impact.horn"),
    (["simulation.impact.body_free=false", "simulation.impact.mode=paper"],
     "simulation.impact.mode"),
    (["simulation.impact.body_free=false", "simulation.impact.mass_ratio=5"],
     "simulation.impact.mass_ratio"),
    (["simulation.impact.stem_solver=exact", "stem.damping=material"], "stem.damping"),
])
def test_what_the_elastic_chain_does_not_model_is_refused(sets, field, tmp_path):
    out = tmp_path / "r.h5"
    r = runner.invoke(app, ["impact", "--out", str(out), "--set", "stem.model=elastic",
                            "--set", "stem.damping=none",
                            *[a for s in sets for a in ("--set", s)]])
    assert r.exit_code == 2, r.output
    assert field in r.output and "Traceback" not in r.output
    assert not out.exists()
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        elastic_impact.check_supported(load_config(None, ["stem.model=elastic",
                                                          "stem.damping=none", *sets])[0])


def test_a_damped_stem_runs_on_the_lattice_by_default():
    """``stem.damping: material`` (the default) with the steel's q_m: ``udrill impact`` takes
    the lattice (the exact solver is lossless), the damping's energy is in the ledger, and the
    stem's unstrained length (its ends' positions and its strain) holds over 20 ms."""
    cfg = load_config(None, ["stem.model=elastic", "simulation.impact.duration=20 ms"])[0]
    assert elastic_impact.damped(cfg) and elastic_impact.solver_of(cfg) == "lattice"
    res = drilling.solve_impact(cfg)
    assert res.status == 0
    led = res.rod.ledger
    assert led["rod_damping"][-1] > 0.0
    tot = led["total_energy"]
    assert abs(tot[-1] - tot[0]) < 1e-12 * led["horn_work"][-1]
    # the ends moved with the damped vibration: the rod's length is what its strain says
    assert res.rod.counters["damping_lumps"] > 500
    assert abs(led["rod_length"][-1] - led["rod_length"][0]) < 1e-15
    none = load_config(None, ["stem.model=elastic", "stem.damping=none"])[0]
    assert not elastic_impact.damped(none) and elastic_impact.solver_of(none) == "exact"


def test_the_stem_carrying_the_block_to_the_horn_stops_the_run():
    """The stem's top 10 um below the horn's rest position, the block on it: the horn's face
    (22 um) comes down onto the block on the stem, the pinch, which the elastic chain does not
    model: the run stops there with the pinch's status."""
    res = solve("stem.model=elastic", "stem.damping=none", "simulation.impact.duration=1 ms",
                "simulation.impact.initial.x0=-10 um", "simulation.impact.initial.ydot0=0")
    assert res.status == 3 and "pinched" in res.message
    assert res.kind[-1] == "pinch"
    # the horn's face is at the block then
    t = res.t[-1]
    u = 22e-6 * math.cos(2 * math.pi * res.figures["horn_frequency_hz"] * t)
    assert res.y[-1] == pytest.approx(u, abs=1e-12)


def test_the_result_file_has_the_forces_with_units(tmp_path):
    out = tmp_path / "el.h5"
    r = runner.invoke(app, ["impact", "--out", str(out), "--duration", "3 ms", "--set",
                            "stem.model=elastic", "--set", "stem.damping=none", "--set",
                            "simulation.impact.body_free=false"])
    assert r.exit_code == 0, r.output
    with h5py.File(out) as f:
        g = f["impact"]
        assert g["rock_force"].attrs["units"] == "N" and g["top_force"].attrs["units"] == "N"
        assert g["rock_force"].shape == g["time"].shape
        assert np.max(g["rock_force"][()]) > 100.0             # a blow in the window
        kinds = set(f["impact/events/kind"][()].astype(str))
        assert {"horn", "stem", "rock_release"} <= kinds


@pytest.mark.parametrize("body_free", ["false", "true"])
def test_jumping_the_free_flights_changes_nothing_but_the_cost(body_free):
    """The stem off the rock and the block in flight (most of a run): the windows in which no
    event can happen are jumped in closed form (docs/model.md 5.7.3). Against the same chain
    stepped window by window: the same events (the first 11, to the first landing after a
    jump and its contacts, to 2e-11 of a transit, measured 6e-12, the stepped run's own
    rounding of the stem's displacement, 1e-13 of it; 30 to 1e-8, measured 2e-9: the chaotic
    chain amplifies rounding), the ledger closed as tightly, and far fewer windows stepped."""
    import dataclasses

    from ultradrill_cli import rod

    cfg = load_config(None, [f"simulation.impact.body_free={body_free}", "stem.model=elastic",
                             "stem.damping=none",
                             "simulation.impact.duration=6 ms"])[0]
    p, *_ = elastic_impact.rod_params(cfg, drilling.horn_motion(cfg))
    p = dataclasses.replace(p, sample_dt=0.0)
    a, b = rod.solve(p), rod.solve(dataclasses.replace(p, jump=False))
    assert a.counters["jumped"] > 0.3 * a.counters["windows"] and b.counters["jumped"] == 0
    n = 30
    assert len(a.event_t) > n and list(a.event_kind[:n]) == list(b.event_kind[:n])
    tau = p.rod.transit_time
    np.testing.assert_allclose(a.event_t[:11], b.event_t[:11], rtol=0, atol=2e-11 * tau)
    np.testing.assert_allclose(a.event_t[:n], b.event_t[:n], rtol=0, atol=1e-8 * tau)
    for r in (a, b):
        e = r.ledger["total_energy"]
        assert np.max(np.abs(e - e[0])) <= 1e-11 * r.ledger["horn_work"][-1]


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_an_interrupted_elastic_run_exits_130_and_leaves_no_file(sig, tmp_path):
    """A signal while the compiled rod solver runs reaches the interpreter inside numba's call
    back into it, which numba reports as a SystemError: udrill still stops as interrupted
    (exit 130, no traceback, no file)."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "r.h5"
    cmd = [sys.executable, "-m", "ultradrill_cli", "impact", "--out", str(out), "--set",
           "stem.model=elastic", "--set", "stem.damping=none",
           "--duration", "200 ms"]       # about 15 s with the free body
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(6.0)
    assert p.poll() is None, "the run ended before the signal"
    p.send_signal(getattr(signal, sig))
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert not out.exists() and not any(f.name.startswith("r.") for f in tmp_path.iterdir()
                                        if f != out)


@pytest.mark.parametrize("body_free", ["false", "true"])
def test_the_ledger_closes_with_the_block_riding_the_horn(body_free):
    """A long zeno_time (10 ms) makes every horn impact whose return would be quick a ride
    on the horn: the block carried by the face (and with the free body, the two moving
    together in closed form) until the face no longer holds it. The horn's work booked piece
    by piece while riding keeps the ledger closed to 1e-11 of it."""
    res = drilling.solve_impact(load_config(None, [
        f"simulation.impact.body_free={body_free}", "simulation.impact.duration=6 ms",
        "simulation.impact.zeno_time=10 ms", "stem.model=elastic", "stem.damping=none"])[0])
    assert "horn_release" in set(res.kind)
    led = res.rod.ledger
    e = led["total_energy"]
    assert np.max(np.abs(e - e[0])) <= 1e-11 * led["horn_work"][-1]
