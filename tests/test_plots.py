"""Figures and summaries from real result files of each kind (made here by the CLI).

Markers are checked against the stored arrays themselves (min of |Z| on the grid, the sign
change of the mode shape, u(t) at the stem impacts), not against the plotting code's output.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import matplotlib
import numpy as np
import pytest
from conftest import udrill

from ultradrill_cli import plots, show

FAST_IMPACT = "simulation.impact.duration=0.02"
ROOT = Path(__file__).resolve().parents[1]


def run_ok(*args):
    out = udrill(*args)
    assert out.returncode in (0, 3), out.stderr
    return out


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("runs")
    made = {
        "impedance": ("impedance", "--points", "401"),
        "impact": ("impact", "--duration", "0.02"),
        "paper": ("impact", "configs/paper-impact.yaml"),
        "sweep1": ("sweep", "--param", "u0=10um:30um:3", "--set", FAST_IMPACT, "--jobs", "1"),
        "sweep2": ("sweep", "--param", "u0=1.5e-05,2.5e-05,3e-05", "--param",
                   "alpha1=0.6,0.9", "--set", FAST_IMPACT, "--jobs", "1"),
        "lhs": ("sweep", "--param", "u0", "--param", "alpha1", "--sample", "lhs", "--n", "5",
                "--set", FAST_IMPACT, "--jobs", "1"),
        "failing": ("sweep", "--param", "horn_length=0.03,0.07,0.3", "--set",
                    "simulation.impedance.n_points=401", "--jobs", "1"),
    }
    paths = {}
    for key, args in made.items():
        paths[key] = d / f"{key}.h5"
        run_ok(*args, "--out", str(paths[key]), "--json")
        assert paths[key].exists()
    return paths


def texts(ax):
    return ax.get_xlabel(), ax.get_ylabel()


def by_gid(ax, gid):
    return [a for a in ax.get_children() if getattr(a, "get_gid", lambda: None)() == gid]


def test_backend_is_agg():
    assert matplotlib.get_backend().lower() == "agg"


# --------------------------------------------------------------------------- impedance

def test_impedance_figure_marks_resonance_and_antiresonance(files):
    data = plots.read_group(files["impedance"], "impedance")
    fig = plots.impedance_figure(data)
    ax_z, ax_p = fig.axes[:2]
    assert ax_z.get_ylabel() == "|Z| [Ω]" and ax_z.get_yscale() == "log"
    assert ax_p.get_ylabel() == "phase of Z [°]"
    assert ax_p.get_xlabel() == "frequency [kHz]"
    # independent: the resonance is the minimum of the stored |Z| (to a grid step)
    f, z = data.arrays["frequency"], data.arrays["impedance_abs"]
    step = np.max(np.diff(f))
    (res,) = by_gid(ax_z, "resonance")
    (anti,) = by_gid(ax_z, "antiresonance")
    assert res.get_xdata()[0] * 1e3 == pytest.approx(data.summary["resonance_hz"], rel=1e-12)
    assert abs(res.get_xdata()[0] * 1e3 - f[np.argmin(z)]) <= step
    assert abs(anti.get_xdata()[0] * 1e3 - f[np.argmax(z)]) <= step
    assert 16000 < res.get_xdata()[0] * 1e3 < 16300  # the paper's Fig. 4: 16140 Hz
    # the paper's Fig. 4 point, drawn apart from the computed marks and labelled as the paper's
    (ref,) = by_gid(ax_z, "paper_resonance")
    assert (ref.get_xdata()[0] * 1e3, ref.get_ydata()[0]) == (16140.0, 23.0)
    assert ref.get_label().startswith("paper Fig. 4")


def test_mode_shape_figure_marks_the_nodal_plane(files):
    data = plots.read_group(files["impedance"], "impedance")
    fig = plots.mode_shape_figure(data)
    ax_u, ax_s = fig.axes[:2]
    assert ax_u.get_ylabel() == "displacement at 138 V [µm]"
    assert ax_s.get_ylabel() == "stress at 138 V [MPa]"
    assert ax_s.get_xlabel() == "position from the back face [mm]"
    (node,) = by_gid(ax_u, "nodal_plane")
    x_node = node.get_xdata()[0] / 1e3
    # independent: the stored displacement changes sign at the marked plane
    x, u = data.arrays["position"], data.arrays["displacement_per_volt"]
    i = np.flatnonzero(np.diff(np.sign(u)) != 0)[0]
    assert x[i] <= x_node <= x[i + 1]


def test_plot_file_writes_pngs_next_to_the_file(files):
    out = plots.plot_file(files["impedance"])
    assert [p.name for p in out] == ["impedance-impedance.png", "impedance-mode_shape.png"]
    for p in out:
        assert p.parent == files["impedance"].parent
        assert p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# --------------------------------------------------------------------------- impact

def test_trajectories_figure_in_mm_and_ms_with_impacts(files):
    data = plots.read_group(files["impact"], "impact")
    fig = plots.trajectories_figure(data)
    ax = fig.axes[0]
    assert texts(ax) == ("time [ms]", "position [mm]")
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert {"stem top x", "block y", "horn tip u"} <= set(labels)
    (stem,) = by_gid(ax, "stem_impact")
    (horn,) = by_gid(ax, "horn_impact")
    assert len(stem.get_xdata()) == data.summary["stem_impacts"]
    assert len(horn.get_xdata()) == data.summary["horn_impacts"]
    assert np.max(stem.get_xdata()) <= 20.0 + 1e-9  # ms


def test_horn_frequency_fitted_to_u_matches_the_transducer(files):
    # the rock-mode run drives the horn at the impedance model's resonance (not stored in
    # the impact file): the fit to u(t) must find it
    imp = plots.read_group(files["impedance"], "impedance").summary
    data = plots.read_group(files["impact"], "impact")
    assert data.config["simulation"]["impact"]["f"] is None
    assert plots.horn_frequency_hz(data) == pytest.approx(imp["drive_frequency_hz"], rel=1e-5)


def test_return_map_phases_agree_with_u_at_the_impacts(files):
    data = plots.read_group(files["paper"], "impact")
    fig = plots.return_map_figure(data)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "horn phase at stem impact n [°]"
    assert ax.get_ylabel() == "horn phase at stem impact n+1 [°]"
    (pts,) = by_gid(ax, "return_map")
    n = data.summary["stem_impacts"]
    assert n >= 3 and pts.get_offsets().shape == (n - 1, 2)
    # the paper's horn: u = b0 + u0 cos(phase), b0 fixed
    ph = np.radians(plots.stem_impact_phases(data))
    t, u = data.arrays["time"], data.arrays["u"]
    u0, b0 = (u.max() - u.min()) / 2, (u.max() + u.min()) / 2
    te = data.arrays["events/t"][data.arrays["events/kind"].astype(str) == "stem"]
    assert np.interp(te, t, u) == pytest.approx(b0 + u0 * np.cos(ph), abs=0.02 * u0)


def test_plot_file_impact_into_out_dir(files, tmp_path):
    out = plots.plot_file(files["impact"], tmp_path / "figs")
    assert [p.name for p in out] == ["impact-trajectories.png", "impact-return_map.png"]
    assert all(p.parent == tmp_path / "figs" and p.stat().st_size > 10_000 for p in out)


# --------------------------------------------------------------------------- sweeps

def test_sweep_1d_curve_with_units(files):
    sw = plots.read_sweep_data(files["sweep1"])
    assert sw.params[0].unit == "m"  # values given with units are stored as strings
    fig = plots.sweep_figure(sw, "stem_impact_frequency_hz")
    ax = fig.axes[0]
    assert texts(ax) == ("u0 [µm]", "stem_impact_frequency_hz [Hz]")
    (line,) = by_gid(ax, "response")
    assert line.get_xdata() == pytest.approx([10, 20, 30])
    assert line.get_ydata() == pytest.approx(sw.outputs["stem_impact_frequency_hz"])


def test_sweep_2d_map(files):
    sw = plots.read_sweep_data(files["sweep2"])
    fig = plots.sweep_figure(sw, "power_to_stem_w")
    ax = fig.axes[0]
    assert texts(ax) == ("u0 [µm]", "alpha1")
    (mesh,) = by_gid(ax, "map")
    assert mesh.get_array().shape == (2, 3)
    # the colour bar, in the prefixed unit the values are drawn in
    k, unit = plots.scaled(sw.outputs["power_to_stem_w"], "W")
    assert unit in ("W", "mW") and fig.axes[1].get_ylabel() == f"power_to_stem_w [{unit}]"
    # case order of the grid: u0 outer, alpha1 inner
    assert np.asarray(mesh.get_array())[1, 0] == pytest.approx(
        k * sw.outputs["power_to_stem_w"][1])


def test_sampled_design_is_a_coloured_scatter(files):
    sw = plots.read_sweep_data(files["lhs"])
    fig = plots.sweep_figure(sw, "mean_rock_force_n")
    (pts,) = by_gid(fig.axes[0], "map")
    assert pts.get_offsets().shape == (5, 2)
    assert fig.axes[1].get_ylabel() == "mean_rock_force_n [N]"


FAST_DRILL = ("--set", "simulation.drill.duration=0.5", "--set", "simulation.drill.warmup=0.1")


def test_rock_sweep_softest_first_with_measured_rates(tmp_path):
    import yaml

    from ultradrill_cli.config import rock_library

    out = tmp_path / "rocks.h5"
    r = run_ok("sweep", "--param", "rock=granite,red-brick,marble", *FAST_DRILL, "--jobs", "1",
               "--out", str(out))
    lib = rock_library()
    strength = {n: float(lib[n]["compressive_strength"]) for n in lib}
    order = sorted(["granite", "red-brick", "marble"], key=strength.get)
    assert order == ["red-brick", "marble", "granite"]
    # the table: rows softest first, each rate beside the measured one
    files_rate = [yaml.safe_load((ROOT / "configs" / "rocks" / f"{n}.yaml").read_text())
                  ["measured_rate_mm_min"] for n in order]  # paper Fig. 13, from the files
    rows = [[c.strip() for c in line.split("│")[1:-1]] for line in r.stdout.splitlines()
            if any(n in line for n in order)]
    assert [row[1] for row in rows] == order
    assert [float(row[4]) for row in rows] == files_rate  # right after rate_mm_min
    sw = plots.read_sweep_data(out)
    (p,) = sw.params
    assert p.categories == order
    for name in ("rate_mm_min", "overview"):
        fig = (plots.sweep_overview_figure(sw) if name == "overview"
               else plots.sweep_figure(sw, name))
        ax = fig.axes[0]
        assert ax.get_title() == "rate_mm_min" and ax.get_yscale() == "log"
        assert [t.get_text() for t in ax.get_xticklabels()] == [
            f"{n} ({strength[n] / 1e6:.3g} MPa)" for n in order]
        assert "softest first" in ax.get_xlabel()
        (meas,) = by_gid(ax, "measured")
        assert list(meas.get_ydata()) == pytest.approx(files_rate)
        assert list(meas.get_xdata() + 0.12) == pytest.approx([0, 1, 2])
        rate = sw.outputs["rate_mm_min"][np.argsort(p.values)]
        drawn = by_gid(ax, "response")[0]
        zero = by_gid(ax, "zero_rate")
        assert list(drawn.get_ydata()) == pytest.approx(list(rate[rate > 0]))
        assert (len(zero[0].get_xdata()) if zero else 0) == int((rate == 0).sum())
        labels = ax.get_legend_handles_labels()[1]
        assert "measured (paper Fig. 13)" in labels
        assert "udrill ± 2 standard errors" in labels
        plt_close(fig)


def plt_close(fig):
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_failed_cases_are_marked_not_drawn(files):
    sw = plots.read_sweep_data(files["failing"])
    assert list(sw.status) == [1, 0, 1]
    fig = plots.sweep_figure(sw, "min_impedance_ohm")
    ax = fig.axes[0]
    assert texts(ax) == ("horn_length [mm]", "min_impedance_ohm [Ω]")
    (line,) = by_gid(ax, "response")
    (bad,) = by_gid(ax, "failed")
    assert len(line.get_xdata()) == 1 and len(bad.get_xdata()) == 2


def test_plot_file_sweep_writes_overview_and_one_png_per_output(files, tmp_path):
    out = plots.plot_file(files["sweep2"], tmp_path)
    names = {p.name for p in out}
    assert "sweep2-overview.png" in names
    assert {"sweep2-stem_impact_frequency_hz.png", "sweep2-power_to_stem_w.png"} <= names
    assert all(p.stat().st_size > 5_000 for p in out)


def test_plot_file_rejects_unknown_files(tmp_path):
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    with pytest.raises(ValueError, match="junk.h5.*udrill result file"):
        plots.plot_file(junk)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.attrs["kind"] = "nonsense"
    with pytest.raises(ValueError, match="other.h5.*'nonsense'.*impedance, impact"):
        plots.plot_file(other)


# --------------------------------------------------------------------------- show

def test_describe_impedance(files):
    d = show.describe(files["impedance"])
    json.dumps(d)
    assert d["kind"] == "impedance"
    assert len(d["config"]["sha256"]) == 64 and d["config"]["name"] == "prototype"
    assert d["provenance"]["command_line"].startswith("udrill impedance")
    assert d["groups"]["impedance"]["resonance_hz"] == pytest.approx(16140, rel=5e-3)
    assert d["groups"]["impedance"]["paper"]["resonance_hz"] == 16140.0


def test_paper_values_are_stored_apart_with_units(files):
    with h5py.File(files["impedance"]) as f:
        g = f["impedance"]
        assert not [k for k in g.attrs if k.startswith("paper_")]
        assert g.attrs["paper.resonance_hz"] == 16140.0 and g.attrs["resonance_hz"] != 16140.0
        units = json.loads(g.attrs["paper.units"])
        assert units["resonance_hz"] == "Hz" and units["tip_amplitude_m"] == "m"
        assert "Fig. 4" in json.loads(g.attrs["paper.where"])["min_impedance_ohm"]
    # and the readers find the block in the summary, every computed dataset where it was
    data = plots.read_group(files["impedance"], "impedance")
    assert data.units["impedance_abs"] == "ohm" and data.summary["paper"]["mass_kg"] == 0.402


def test_describe_impact(files):
    d = show.describe(files["paper"])
    assert d["kind"] == "impact" and d["config"]["name"] == "paper-impact"
    assert d["groups"]["impact"]["mode"] == "paper"


def test_describe_sweep_counts_and_head(files):
    d = show.describe(files["failing"], head=2)
    sw = d["sweep"]
    assert (sw["cases"], sw["finished"], sw["failed"], sw["not_run"]) == (3, 3, 2, 0)
    assert len(sw["head"]) == 2
    row = sw["head"][0]
    assert row["status"] == 1 and "band" in row["error"] and row["horn_length"] == 0.03
    assert {"case", "horn_length", "status", "error"} <= set(sw["columns"])
    d2 = show.describe(files["sweep2"])
    assert [p["name"] for p in d2["sweep"]["params"]] == ["u0", "alpha1"]
    assert "error" not in d2["sweep"]["columns"]  # no failed case to explain


def test_render_prints_every_part(files):
    from rich.console import Console

    console = Console(record=True, width=200)
    for key in ("impedance", "impact", "failing"):
        show.render(show.describe(files[key]), console)
    text = console.export_text()
    assert "resonance_hz" in text and "stem_impacts" in text and "solver failure" in text
    # the paper's values in a table of their own, labelled as the paper's, with the source
    assert "the paper's values (not computed)" in text
    assert "paper.resonance_hz" in text and "Fig. 4" in text
    assert "paper_" not in text  # no paper value among the figures under an old name
    assert "sha256" in text


@pytest.mark.parametrize("content", [None, b"garbage", "h5-without-kind"])
def test_describe_unknown_file_is_a_clear_error(tmp_path, content):
    path = tmp_path / "thing.h5"
    if content == "h5-without-kind":
        with h5py.File(path, "w") as f:
            f["x"] = 1
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(ValueError, match="thing.h5.*expected a udrill result file"):
        show.describe(path)


def judged_rows():
    """Fake rows of a six-rock drill run carrying the judging protocol's columns (issue 13):
    bands, the baseline's and the chain's leave-one-out rates; one rock drills at rate 0."""
    meas = [3.5, 1.2, 0.8, 0.45, 0.3, 0.13]
    pred = [2.9, 1.5, 0.0, 0.5, 0.2, 0.16]
    rows = []
    for i, (m, p) in enumerate(zip(meas, pred)):
        rows.append({
            "rock": ["red brick", "sandstone", "melaleuca stone", "marble", "green rock",
                     "granite"][i],
            "rate_mm_min": p, "rate_stderr_mm_min": 0.05 * p, "measured_rate_mm_min": m,
            "log_error": float(np.log(p / m)) if p > 0 else None,
            "horn_amplitude_m": 22e-6,
            "loo_rate_mm_min": 1.3 * p if p > 0 else 0.0,
            "baseline_rate_mm_min": 0.9 * m, "baseline_loo_rate_mm_min": 0.7 * m,
            "rate_band_mm_min": [0.0, 0.04] if p == 0 else [0.4 * p, 2.5 * p],
        })
    return rows


def test_rates_figure_draws_bands_and_both_leave_one_outs(tmp_path):
    from ultradrill_cli import drilling, store, views
    from ultradrill_cli.config import load_config, to_yaml

    res = drilling.DrillResult(judged_rows(), 1.5, 0.01)
    cfg, _ = load_config(None, [])
    path = store.write_result(tmp_path / "judged.h5", kind="drill", command_line="udrill drill",
                              config_yaml=to_yaml(cfg), groups=views.drill_groups(res))
    data = plots.read_group(path, "drill")
    bands = np.asarray(data.arrays["rate_band_mm_min"])
    assert bands.shape == (6, 2) and bands[0] == pytest.approx([0.4 * 2.9, 2.5 * 2.9])
    ax = plots.rates_figure(data).axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for text in ("prediction band p05-p95 over published property ranges",
                 "baseline A·σc^-b, leave-one-out",
                 "leave-one-out: udrill's constants fitted on the other rocks",
                 "udrill rate 0 (no blow above the threshold)"):
        assert text in labels
    spans = [b for b in ax.patches if b.get_gid() == "rate_band"]
    assert len(spans) == 6
    bottom = ax.get_ylim()[0]
    assert spans[0].get_y() == pytest.approx(0.4 * 2.9)
    assert spans[0].get_y() + spans[0].get_height() == pytest.approx(2.5 * 2.9)
    assert spans[2].get_y() == pytest.approx(bottom)  # a band from 0 runs to the axis bottom
    base = next(ln for ln in ax.get_lines() if ln.get_gid() == "baseline_loo")
    assert list(base.get_ydata()) == pytest.approx([0.7 * r["measured_rate_mm_min"]
                                                    for r in judged_rows()])
    zero = next(ln for ln in ax.get_lines() if ln.get_gid() == "zero_rate")
    assert len(zero.get_xdata()) == 1 and zero.get_ydata()[0] > bottom
    pngs = plots.plot_file(path, tmp_path)
    assert [p.name for p in pngs] == ["judged-rates.png"] and pngs[0].stat().st_size > 10_000


def test_the_sweep_overview_leaves_out_the_solvers_checks_on_themselves(files):
    # an energy balance's error varies by rounding (1e-15) from case to case: it is the
    # solver's check, not a result of the design, and stays out of the overview unless asked
    sw = plots.read_sweep_data(files["sweep2"])
    checks = [k for k in plots.sweep_outputs(sw) if plots.is_check(k)]
    assert checks, "the fixture's sweep should have a varying check (energy_balance_error)"
    def drawn(fig):     # the outputs named on the panels' axes or colour bars
        names = {ax.get_ylabel().split(" [")[0] for ax in fig.axes if ax.get_visible()}
        return names & set(plots.sweep_outputs(sw))

    fig = plots.sweep_overview_figure(sw)
    assert drawn(fig) and not [k for k in drawn(fig) if plots.is_check(k)]
    plt_close(fig)
    asked = plots.sweep_overview_figure(sw, checks[:1])
    assert drawn(asked) == set(checks[:1])
    plt_close(asked)


def test_an_output_that_repeats_a_swept_input_is_not_a_result():
    # a contact sweep over pressure_index: the summary's pressure_index_n is the input again
    n = np.array([-0.5, 0.0, 0.5])
    sw = plots.SweepData(
        solver="contact", sample="grid",
        params=[plots.SweepParam("pressure_index", "simulation.contact.pressure_index", n, "")],
        outputs={"pressure_index_n": n.copy(), "centre_pressure_pa": np.array([1.0, 2.0, 3.5])},
        units={}, status=np.zeros(3, int))
    assert plots.sweep_outputs(sw) == ["centre_pressure_pa"]
