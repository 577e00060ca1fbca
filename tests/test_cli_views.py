"""udrill plot / show / check and --plot from the command line."""

from __future__ import annotations

import json

import h5py
from conftest import udrill


def cfg(tmp_path, reqs):
    p = tmp_path / "req.yaml"
    lines = "".join(f"  - {json.dumps(r)}\n" for r in reqs)
    p.write_text(f"extends: prototype\nsimulation: {{impedance: {{n_points: 401}}}}\n"
                 f"requirements:\n{lines}")
    return p


def test_check_passes_fails_and_refuses_malformed(tmp_path):
    ok = udrill("check", str(cfg(tmp_path, ["resonance_hz >= 15500", "mass_kg <= 0.45",
                                            "tip_amplitude_m >= 20 um"])), "--json")
    assert ok.returncode == 0, ok.stderr
    out = json.loads(ok.stdout)
    assert out["passed"] and len(out["requirements"]) == 3
    bad = udrill("check", str(cfg(tmp_path, ["resonance_hz >= 15500",
                                             "min_impedance_ohm < 10"])), "--json")
    assert bad.returncode == 1
    res = json.loads(bad.stdout)["requirements"]
    assert [r["passed"] for r in res] == [True, False]
    assert res[1]["value"] > 10
    both = udrill("check", str(cfg(tmp_path, ["stem_impacts > 1", "k_eff > 0.05"])), "--json")
    assert both.returncode == 0, both.stderr  # impedance and impact both run
    mal = udrill("check", str(cfg(tmp_path, ["resonance_hz => 15500"])))
    assert mal.returncode == 2 and "resonance_hz => 15500" in mal.stderr
    unit = udrill("check", str(cfg(tmp_path, ["resonance_hz >= 15 mm"])))
    assert unit.returncode == 2
    none = udrill("check")
    assert none.returncode == 2 and "requirements" in none.stderr


def test_plot_show_and_the_plot_flag(tmp_path):
    out = tmp_path / "z.h5"
    r = udrill("impedance", "--points", "401", "--out", str(out), "--plot", "--json")
    assert r.returncode == 0, r.stderr
    pngs = json.loads(r.stdout)["figures"]
    assert any(p.endswith("-impedance.png") for p in pngs)
    assert all((tmp_path / p.split("/")[-1]).stat().st_size > 10_000 for p in pngs)
    r = udrill("plot", str(out), "--out", str(tmp_path / "figs"), "--json")
    assert r.returncode == 0 and len(json.loads(r.stdout)["figures"]) == len(pngs)
    r = udrill("show", str(out), "--json")
    d = json.loads(r.stdout)
    assert d["kind"] == "impedance"
    with h5py.File(out) as f:
        assert d["config"]["sha256"] == f["config"].attrs["sha256"]
    assert d["groups"]["impedance"]["resonance_hz"] > 16000
    assert udrill("show", str(tmp_path / "nothing.h5")).returncode == 2
    (tmp_path / "junk.h5").write_text("not hdf5")
    assert udrill("plot", str(tmp_path / "junk.h5")).returncode == 2


def test_sweep_records_requirements_per_case(tmp_path):
    p = cfg(tmp_path, ["tip_amplitude_m >= 20 um", "stem_impacts > 1"])
    out = tmp_path / "s.h5"
    r = udrill("sweep", str(p), "--param", "voltage=5,10", "--out", str(out), "--json")
    assert r.returncode == 0, r.stderr
    with h5py.File(out) as f:
        # 5 V gives 15.7 um (fails), 10 V 31 um (passes); the impact requirement is not
        # checked by an impedance sweep
        assert list(f["sweep/requirement_0"][()]) == [0.0, 1.0]
        assert all(v != v for v in f["sweep/requirement_1"][()])  # NaN: not evaluated
        assert list(f["sweep/requirements_pass"][()]) == [0.0, 1.0]


def test_a_tunings_value_and_target_carry_the_tuned_figures_unit():
    from rich.console import Console

    from ultradrill_cli import show

    console = Console(width=100, record=True)
    show.figures_table("/tune", {"figure": "tip_amplitude_m", "value": 3.1e-5, "target": 5e-6,
                                 "evaluations": 9}, console)
    rows = {line.split("│")[1].strip(): line.split("│")[3].strip()
            for line in console.export_text().splitlines() if line.count("│") >= 4}
    assert rows["value"] == rows["target"] == "m" and rows["evaluations"] == ""


def test_a_runs_wall_time_carries_seconds():
    from ultradrill_cli.store import unit_of_figure

    assert unit_of_figure("seconds") == "s" and unit_of_figure("seconds_total") == "1"
