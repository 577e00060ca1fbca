"""udrill drill: its coupled horn, its bookkeeping, its removal law, its calibration against the
paper's Fig. 13."""

from __future__ import annotations

import json
import math

import pytest
from conftest import udrill

from ultradrill_cli import drilling
from ultradrill_cli.config import load_config


def test_coupled_horn_is_the_oscillator_at_the_drive_voltage():
    """horn: coupled drives the free mass with the oscillator horn at the drive voltage: its
    power balance closes (electrical = vibration's work + the transducer's damping, to the
    mode's energy change over the window) and its amplitude is what the loaded Q and the
    blows leave of the free steady response."""
    cfg, _ = load_config(None, ["simulation.drill.horn=coupled", "simulation.drill.duration=1",
                                "simulation.drill.warmup=0.2"])
    u0, f, r_load, blows, p_el, loss = drilling.coupled_horn(cfg)
    led = blows.ledger
    assert led["oscillator_error"] < 1e-9
    assert led["balance_error"] < 1e-9
    span = led["duration_s"]
    assert p_el == pytest.approx(blows.horn_power_w + loss
                                 + led["oscillator_energy_change_j"] / span, rel=1e-9)
    horn = drilling.oscillator_horn(cfg)
    w = 2 * math.pi * f
    free = horn.force_n / abs(complex(horn.modal_stiffness_n_m - horn.modal_mass_kg * w * w,
                                      horn.modal_damping_n_s_m * w))
    assert 0.1 * free < u0 < free
    assert 0.5 * r_load * (w * u0) ** 2 == pytest.approx(blows.horn_power_w, rel=1e-12)


def test_power_bookkeeping_and_force_balance_with_the_measured_amplitude():
    cfg, _ = load_config(None, ["simulation.drill.horn=config", "rock=sandstone",
                                "simulation.drill.duration=4"])
    row = drilling.analyze(cfg).rows[0]
    assert row["horn_amplitude_m"] == pytest.approx(22e-6)
    assert row["fracture_power_w"] > 0 and row["rate_mm_min"] > 0
    assert 0 < row["stem_power_w"] < row["horn_power_w"] < row["electrical_power_w"]
    assert abs(row["force_balance_error"]) < 0.01
    # the ledger of the counted window closes term by term; the rock's dissipation, from the
    # solver's accumulators, against each blow's (F_max + F_c) d_r / 2 from the event table
    assert row["energy_balance_error"] < 1e-12
    assert row["fracture_check_error"] < 1e-9
    # the electrical side: input = the horn's vibration power + the transducer's own losses
    # (modal damping and dielectric, computed on their own from the BVD equivalent)
    assert row["electrical_balance_error"] < 1e-3
    # the rate is the rock surface's mean advance
    led = row["ledger_j"]
    assert led["rock_dissipation_j"] == pytest.approx(row["fracture_power_w"] * 4, rel=1e-12)


def test_the_fit_recovers_constants_that_made_the_rates():
    """Rates made by the chain itself at known constants (on the scan's grid) are fitted back
    to those constants: the scan finds beta, the secant iteration kappa (to its tolerance)."""
    sets = ["simulation.drill.duration=2", "simulation.drill.warmup=0.5"]
    base, _ = load_config(None, sets)
    beta, kappa = 2.0, 5e4
    cfgs = []
    for rock in ("red-brick", "marble", "granite"):
        c = drilling._with_rock(base, rock)
        rate = drilling._rate(c, beta, kappa)
        raw = c.model_dump(mode="json")
        raw["rock"]["measured_rate_mm_min"] = rate
        from ultradrill_cli.config import validate

        cfgs.append(validate(raw))
    got = drilling.fit(cfgs, n_jobs=1, betas=(1.0, 2.0, 3.0), kappa0=3e4)
    assert got["threshold_factor"] == beta
    # kappa is found to what the rates resolve: each rate is a chaotic function of the
    # constants, noisy to about its batch-means error; the fitted constants reproduce every
    # rate within 3 of those errors
    for c, r in zip(cfgs, got["rates_mm_min"]):
        row = drilling.figures(c, drilling.run_rock(drilling.with_constants(c, beta, kappa)))
        assert abs(r - c.rock.measured_rate_mm_min) < 3 * row["rate_stderr_mm_min"], c.rock.name
    assert got["crushing_factor"] == pytest.approx(kappa, rel=0.2)


def test_stored_calibration_is_the_fit_of_the_library_data():
    """The packaged constants come from ``--calibrate`` on the library's rocks as they are now
    (its digest of the data matches), with a leave-one-out fit for every rock; the targets of
    Fig. 13 are reported, met or not (docs/calibration.md gives today's figures)."""
    from ultradrill_cli.config import stored_calibration

    cal = stored_calibration()
    base, _ = load_config(None)
    cfgs = [drilling._with_rock(base, r) for r in drilling.ROCKS]
    assert cal["data_key"] == drilling.data_key(cfgs)
    assert sorted(cal["leave_one_out"]) == sorted(c.rock.name for c in cfgs)
    r = udrill("drill", "--rock", "all", "--json", "--no-save", "--band-samples", "0")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert [x["rock"] for x in d["rocks"]] == ["red brick", "sandstone", "melaleuca stone",
                                               "marble", "green rock", "granite"]
    measured = {"red brick": 4.5, "sandstone": 3.4, "melaleuca stone": 0.42, "marble": 0.29,
                "green rock": 0.28, "granite": 0.13}
    for x in d["rocks"]:
        assert x["measured_rate_mm_min"] == measured[x["rock"]]
        assert x["log_error"] == pytest.approx(math.log(x["rate_mm_min"] / measured[x["rock"]]))
        assert 0 < x["rate_stderr_mm_min"] < 0.3 * x["rate_mm_min"]
        assert x["loo_rate_mm_min"] > 0 and x["baseline_loo_rate_mm_min"] > 0
        assert x["energy_balance_error"] < 1e-12
        assert x["configured_voltage_v"] == pytest.approx(138)
        assert not [k for k in x if k.startswith("paper")]  # paper values: not in a row
    errs = [x["loo_log_error"] for x in d["rocks"]]
    assert d["loo_rms_log_error"] == pytest.approx(math.sqrt(sum(e * e for e in errs) / 6))
    assert d["baseline_loo_rms_log_error"] > 0 and d["energy_balance_error"] < 1e-12
    assert d["paper"]["power_w"] == 15.0 and d["paper"]["rates_mm_min"] == measured
    assert set(d["targets"]) == {"within_factor_2", "ordering_violations"}
    assert d["calibration"]["fitted"] == ["threshold_factor", "crushing_factor"]


def test_rate_standard_error_of_equal_blows_is_zero():
    """Equal blows evenly spread: every batch removes as much, so the batch-means error is 0;
    the rate is the removed depth over the time."""
    import numpy as np

    n, t = 80, 0.5
    led = {"rock_advance_m": n * 1e-8}
    b = drilling.Blows(t, (np.arange(n) + 0.5) * t / n, 0.0, None, np.full(n, 100.0),
                       np.full(n, 1e-8), led)
    assert b.rate_m_s == pytest.approx(n * 1e-8 / t, rel=1e-12)
    assert drilling.rate_stderr(b) == pytest.approx(0, abs=1e-12)


def test_save_calibration_needs_calibrate(tmp_path):
    out = tmp_path / "c.yaml"
    r = udrill("drill", "--rock", "all", "--save-calibration", str(out), "--no-save")
    assert r.returncode == 2 and "--calibrate" in r.stderr and not out.exists()


def test_verdict_checks_factor_and_ordering():
    rows = [{"rock": "a", "rate_mm_min": 1.0, "measured_rate_mm_min": 1.5,
             "log_error": math.log(1 / 1.5)},
            {"rock": "b", "rate_mm_min": 2.0, "measured_rate_mm_min": 0.5,
             "log_error": math.log(4)}]
    v = drilling.verdict(rows)
    assert not v["within_factor_2"] and v["ordering_violations"] == ["a > b"]


def test_rates_figure_renders_from_a_real_file(tmp_path):
    from ultradrill_cli import plots

    out = tmp_path / "d.h5"
    r = udrill("drill", "--rock", "all", "--out", str(out), "--plot", "--json")
    assert r.returncode == 0, r.stderr
    assert [p.split("/")[-1] for p in json.loads(r.stdout)["figures"]] == ["d-rates.png"]
    data = plots.read_group(out, "drill")
    ax = plots.rates_figure(data).axes[0]
    assert ax.get_ylabel() == "drilling rate [mm/min]" and ax.get_yscale() == "log"
    # every predicted and every measured rate is drawn as a bar of that height
    heights = sorted(round(b.get_height(), 9) for b in ax.patches)
    for col in ("rate_mm_min", "measured_rate_mm_min"):
        assert all(round(float(v), 9) in heights for v in data.arrays[col])
    # measured beside computed, each labelled: the measured bars are the paper's
    assert {c.get_label() for c in ax.containers} >= {"measured (paper Fig. 13)", "udrill"}
    measured_bars = [b.get_height() for b in ax.patches if b.get_gid() == "measured"]
    assert measured_bars == pytest.approx(list(data.arrays["measured_rate_mm_min"]))
    # the prediction bands (32 samples of each rock's published ranges) and the leave-one-out
    # of the chain and of the baseline, with their legend lines
    rows = json.loads(r.stdout)["rocks"]
    assert all(x["rate_band_mm_min"][0] <= x["rate_band_mm_min"][1] for x in rows)
    assert [p for p in ax.patches if p.get_gid() == "rate_band"]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "prediction band p05-p95 over published property ranges" in labels
    assert "baseline A·σc^-b, leave-one-out" in labels
    assert any(t.startswith("leave-one-out:") for t in labels)
    assert "paper: 22 um at 138 V" in ax.get_title()
    # the paper's values stored apart, with units and sources, as paper.* attributes
    import h5py

    with h5py.File(out) as f:
        g = f["drill"]
        assert json.loads(g.attrs["paper.units"])["rates_mm_min"] == "mm min-1"
        assert "Fig. 13" in json.loads(g.attrs["paper.where"])["rates_mm_min"]
        assert json.loads(g.attrs["paper.rates_mm_min"]) == pytest.approx(
            {str(n): float(v) for n, v in zip(data.arrays["rock_name"],
                                              data.arrays["measured_rate_mm_min"])})
        assert "paper_power_w" not in f["drill"].attrs
        assert f["drill/measured_rate_mm_min"].attrs["long_name"].startswith(
            "measured drilling rate, not computed")
        # the energy ledger, term by term per rock, in J; it closes to rounding
        led = {k[len("ledger_"):]: f["drill"][k][:] for k in f["drill"] if k.startswith("ledger_")}
        assert all(f["drill"][f"ledger_{k}"].attrs["units"] == "J" for k in led)
        import numpy as np

        resid = (led["vibration_work_j"] + led["gravity_work_j"] + led["spring_work_j"]
                 + led["preload_work_j"] - led["impact_losses_j"] - led["rock_work_j"]
                 - led["kinetic_change_j"])
        np.testing.assert_allclose(resid, led["balance_residual_j"], rtol=0,
                                   atol=1e-12 * float(np.max(led["vibration_work_j"])))
        assert np.all(np.abs(resid) < 1e-12 * led["vibration_work_j"])


def test_rate_standard_error_is_the_size_of_the_spread_of_independent_runs():
    """The batch-means standard error of one run against the spread of the rates of eight
    runs started from different block speeds (the chaotic free mass makes them independent
    samples): both must agree within a factor of 3."""
    import numpy as np

    sets = ["simulation.drill.duration=16", "rock=sandstone"]
    cfg, _ = load_config(None, sets)
    se = drilling.figures(cfg, drilling.run_rock(cfg))["rate_stderr_mm_min"]
    rates = []
    for i in range(8):
        c, _ = load_config(None, sets + [f"simulation.impact.initial.ydot0={0.3 + 0.05 * i}"])
        rates.append(drilling.figures(c, drilling.run_rock(c))["rate_mm_min"])
    spread = float(np.std(rates, ddof=1))
    assert spread / 3 < se < 3 * spread


def test_a_blow_is_a_contact_with_the_rock_and_removes_its_permanent_penetration():
    """One blow per contact (rock_contact .. rock_release), with the exact peak force the
    free-mass run reports; a blow past the threshold removes d_r = d_max - F_max / k2, so the
    surface's advance is the sum of the removed depths."""
    import numpy as np

    cfg, _ = load_config(None, ["simulation.drill.duration=2", "simulation.drill.warmup=0",
                                "rock=sandstone"])
    b = drilling.run_free_mass(cfg, 22e-6, 16140.0)
    res = b.impact
    ends = res.kind == "rock_release"
    rock_events = [k for k in res.kind if k in ("rock_contact", "rock_release")]
    open_at_end = rock_events[-1] == "rock_contact"
    n_contacts = rock_events.count("rock_contact") + 1
    assert b.peak_forces_n.size == int(ends.sum()) == n_contacts - int(open_at_end) > 100
    assert np.all(b.peak_forces_n > 0) and np.all(b.removed_m >= 0)
    crushed = b.removed_m > 0
    assert np.all(b.peak_forces_n[crushed] > b.threshold_n)
    assert np.all(b.removed_m[b.peak_forces_n < b.threshold_n] == 0)
    assert b.removed_m.sum() == pytest.approx(b.ledger["rock_advance_m"], rel=1e-9)


def test_rock_option_keeps_the_users_rock_edits(tmp_path):
    def run(*args):
        r = udrill(*args, "--json", "--no-save")
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout)

    base = run("contact", "--rock", "red-brick")["ring_crack_force_n"]
    edited = run("contact", "--rock", "red-brick", "--set", "rock.tensile_strength=4e6")
    assert edited["ring_crack_force_n"] == pytest.approx(2 * base, rel=1e-12)
    r = udrill("drill", "--rock", "all", "--set", "rock.tensile_strength=3e6", "--no-save")
    assert r.returncode == 2 and "--rock all" in r.stderr and "Traceback" not in r.stderr


def test_too_short_a_run_is_flagged():
    r = udrill("drill", "--set", "simulation.drill.duration=0.001", "--json", "--no-save")
    assert r.returncode == 1 and "lengthen simulation.drill.duration" in r.stderr
    d = json.loads(r.stdout)
    assert d["blows"] < 16 and d["peak_force_per_blow_n"] is None


def test_after_the_warm_up_the_rate_has_no_trend():
    """The two halves of the counted 16 s agree within their errors (each half has twice the
    variance of the whole, whose standard error the run reports)."""
    import numpy as np

    cfg, _ = load_config(None, ["rock=sandstone"])
    b = drilling.run_free_mass(cfg, 22e-6, 16140.0)
    se = drilling.rate_stderr(b)

    def rate(lo, hi):
        m = (b.times_s >= lo) & (b.times_s < hi)
        return float(np.sum(b.removed_m[m])) / (hi - lo) * 6e4

    assert abs(rate(0, 8) - rate(8, 16)) < 3 * 2 * se


def test_rock_set_changes_one_library_rock_for_one_run():
    base = json.loads(udrill("drill", "--rock", "all", "--json", "--no-save",
                             "--band-samples", "0").stdout)
    r = udrill("drill", "--rock", "all", "--json", "--no-save", "--band-samples", "0",
               "--rock-set", "sandstone.tensile_strength=1.9 MPa")
    assert r.returncode == 0, r.stderr
    edited = json.loads(r.stdout)
    assert edited["rock_edits"] == ["sandstone.tensile_strength=1.9 MPa"]
    by = {x["rock"]: x for x in base["rocks"]}
    for x in edited["rocks"]:
        if x["rock"] == "sandstone":
            # F_ring is proportional to sigma_t: twice the strength, twice the threshold
            assert x["threshold_force_n"] == pytest.approx(2 * by["sandstone"]["threshold_force_n"],
                                                           rel=1e-12)
            assert x["rate_mm_min"] < by["sandstone"]["rate_mm_min"]
        else:
            assert x["rate_mm_min"] == by[x["rock"]]["rate_mm_min"]
    for args, words in [(["--rock-set", "basalt.density=1"], "ROCK.FIELD=VALUE"),
                        (["--rock-set", "sandstone.densty=1"], "rock.densty"),
                        (["--rock-set", "sandstone.density=-5"], "rock.density")]:
        r = udrill("drill", "--rock", "all", "--no-save", *args)
        assert r.returncode == 2 and words in r.stderr and "Traceback" not in r.stderr, args
    r = udrill("drill", "--rock-set", "sandstone.density=2000", "--no-save")
    assert r.returncode == 2 and "--rock all" in r.stderr


def test_the_warm_up_is_cut_from_the_same_trajectory():
    """The counted window is the end of one run from 0: the events before the warm-up's mark
    are bit for bit those of a run without it, and the window starts at the mark."""
    import numpy as np

    a_cfg, _ = load_config(None, ["simulation.drill.warmup=2", "simulation.drill.duration=3"])
    b_cfg, _ = load_config(None, ["simulation.drill.warmup=0", "simulation.drill.duration=5"])
    a = drilling.run_free_mass(a_cfg, 22e-6, 16140.0)
    b = drilling.run_free_mass(b_cfg, 22e-6, 16140.0)
    n = int(np.searchsorted(b.impact.t, 2.0))
    np.testing.assert_array_equal(a.impact.t[:n], b.impact.t[:n])
    assert a.duration_s == pytest.approx(3.0) and a.ledger["duration_s"] == pytest.approx(3.0)
    assert a.stem_impacts < b.stem_impacts


def test_a_free_mass_run_that_stops_early_is_not_a_result():
    r = udrill("drill", "--set", "simulation.impact.max_events=2000", "--json", "--no-save")
    assert r.returncode == 1 and "stopped early" in r.stderr, r.stderr
    assert json.loads(r.stdout)["counted_time_s"] < 16


def test_rock_all_runs_the_library_rocks_whatever_the_configs_rock(tmp_path):
    cfg = tmp_path / "edited.yaml"
    cfg.write_text("extends: prototype\nrock: {base: granite, tensile_strength: 2.0e+7}\n")
    mine = json.loads(udrill("drill", str(cfg), "--rock", "all", "--json", "--no-save",
                             "--band-samples", "0").stdout)
    lib = json.loads(udrill("drill", "--rock", "all", "--json", "--no-save",
                            "--band-samples", "0").stdout)
    assert [x["rate_mm_min"] for x in mine["rocks"]] == [x["rate_mm_min"] for x in lib["rocks"]]


def test_drill_options_are_shortcuts_for_config_fields(tmp_path):
    """--rock all, --calibrate and --rock-set set simulation.drill.rocks, calibrate and
    rock_edits: the same run from a config file, and a sweep reaches them (short runs: the
    fit runs the chain a few hundred times)."""
    edit = "sandstone.tensile_strength=2.4 MPa"
    short = ["--set", "simulation.drill.duration=1", "--set", "simulation.drill.warmup=0.2",
             "--set", "simulation.drill.fit_beta_step=3", "--band-samples", "0"]
    by_options = json.loads(udrill("drill", "--rock", "all", "--calibrate", "--rock-set", edit,
                                   *short, "--json", "--no-save").stdout)
    cfg = tmp_path / "fields.yaml"
    cfg.write_text("extends: prototype\nsimulation:\n  drill:\n    rocks: all\n"
                   f"    calibrate: true\n    rock_edits: ['{edit}']\n"
                   "    duration: 1\n    warmup: 0.2\n    band_samples: 0\n"
                   "    fit_beta_step: 3\n")
    r = udrill("drill", str(cfg), "--json", "--no-save")
    assert r.returncode == 0, r.stderr
    by_fields = json.loads(r.stdout)
    assert by_fields == by_options
    assert by_fields["rock_edits"] == [edit]
    # a list of library rocks, and the fit swept on and off
    out = tmp_path / "s.h5"
    r = udrill("sweep", "--param", "simulation.drill.calibrate=false,true", "--solver", "drill",
               "--set", "simulation.drill.rocks=[red-brick, marble, granite]", "--out", out,
               *short[:6], "--json")
    assert r.returncode == 0, r.stderr
    from ultradrill_cli import store

    rows = [json.loads(s) for s in store.read_sweep(out)["summary_json"]]
    assert [[x["rock"] for x in s["rocks"]] for s in rows] == [["red brick", "marble",
                                                                "granite"]] * 2
    assert rows[0]["calibration"]["source"] == "the config's calibration section"
    assert rows[1]["calibration"]["source"] == "this run's fit"


@pytest.mark.parametrize("sets, path, words", [
    (["simulation.drill.calibrate=true"], "simulation.drill.calibrate", "--rock all"),
    (["simulation.drill.rock_edits=['sandstone.density=2000']"], "simulation.drill.rock_edits",
     "--rock all"),
    (["simulation.drill.rocks=[granite, basalt]"], "simulation.drill.rocks", "'basalt'"),
    (["simulation.drill.rocks=granite"], "simulation.drill.rocks", "'all', null or"),
    (["simulation.drill.rocks=[granite, Granite]"], "simulation.drill.rocks", "each once"),
    (["simulation.drill.rocks=[granite]", "simulation.drill.rock_edits=['marble.density=1']"],
     "simulation.drill.rock_edits", "rocks run (granite)"),
    (["simulation.drill.rocks=all",
      "simulation.drill.rock_edits=['marble.density=2000', 'marble.density=3000']"],
     "simulation.drill.rock_edits", "given twice"),
    (["simulation.drill.rocks=all", "simulation.drill.rock_edits=['marble.sources=x']"],
     "simulation.drill.rock_edits[0]", "the paper's record"),
])
def test_drill_fields_are_validated_with_their_dotted_path(sets, path, words):
    from ultradrill_cli.config import ConfigError

    with pytest.raises(ConfigError) as exc:
        load_config(None, sets)
    rows = exc.value.rows
    assert [p for p, _, _ in rows] == [path] and words in rows[0][2], rows


# --------------------------------------------------------------------------- progress

def test_analyze_reports_each_rock_before_its_run_and_the_result_does_not_depend_on_it():
    cfg, _ = load_config(None, ["simulation.drill.rocks=all", "simulation.drill.band_samples=0",
                                "simulation.drill.duration=2"])
    calls = []
    reported = drilling.analyze(cfg, progress=lambda *step: calls.append(step))
    names = drilling.all_rocks()  # the library's names, as --rock takes them
    assert len(reported.rows) == len(names) == 6
    assert calls == [("rock", i, 6, n) for i, n in enumerate(names, 1)]
    assert reported.summary() == drilling.analyze(cfg).summary()
    calls.clear()
    drilling.analyze(load_config(None)[0], progress=lambda *step: calls.append(step))
    assert calls == [("rock", 1, 1, "granite")]


def test_analyze_reports_the_bands_after_the_rocks_as_their_runs_finish():
    cfg, _ = load_config(None, ["simulation.drill.rocks=all", "simulation.drill.band_samples=2",
                                "simulation.drill.duration=2"])
    calls = []
    reported = drilling.analyze(cfg, progress=lambda *step: calls.append(step))
    rocks = [c for c in calls if c[0] == "rock"]
    bands = [c for c in calls if c[0] == "bands"]
    assert calls == rocks + bands and len(rocks) == 6  # the bands run after the rocks
    total = 2 * sum(1 for r in reported.rows if r.get("rate_band_mm_min") is not None)
    assert total == 12 and bands[0] == ("bands", 0, total) and bands[-1] == ("bands", total,
                                                                            total)
    done = [k for _, k, _ in bands]
    assert done == sorted(done) and len(bands) >= 2


@pytest.mark.parametrize("terminal, args, shown", [
    (True, [], True),             # a terminal: the live line counts the rocks, then the bands
    (True, ["--json"], False),    # --json: stdout is one object, stderr quiet
    (False, [], False),           # a pipe or a file: nothing of the line
])
def test_rock_all_counts_the_rocks_on_a_terminal_only(monkeypatch, terminal, args, shown):
    import io

    from rich.console import Console

    from ultradrill_cli.commands import _common

    screen = io.StringIO()
    monkeypatch.setattr(_common, "err", Console(file=screen, force_terminal=terminal,
                                                width=150))
    monkeypatch.setattr(_common, "PROGRESS_DELAY_S", 0.0)  # every step drawn at once
    r = udrill("drill", "--rock", "all", "--no-save", "--band-samples", "2", *args)
    assert r.returncode == 0, r.stderr
    text = screen.getvalue()
    steps = ["rock 1/6 red-brick", "rock 2/6 sandstone", "rock 3/6 melaleuca-stone",
             "rock 4/6 marble", "rock 5/6 green-rock", "rock 6/6 granite",
             "prediction bands: 0/12 evaluations", "prediction bands: 12/12 evaluations"]
    if shown:
        where = [text.find(s) for s in steps]
        assert all(w >= 0 for w in where) and where == sorted(where), text[-500:]
    else:
        assert "rock 1/6" not in text and "rock 6/6" not in text
        assert "prediction bands" not in text
    if "--json" in args:
        json.loads(r.stdout)
