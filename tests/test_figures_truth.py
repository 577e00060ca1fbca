"""Figures that tell the truth (issue 15): each checks what a reader would misread before."""

from __future__ import annotations

import h5py
import matplotlib
import numpy as np
import pytest
from conftest import udrill

matplotlib.use("Agg")

from ultradrill_cli import plots  # noqa: E402

PAPER = "configs/paper-impact.yaml"


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    out = tmp_path_factory.mktemp("paper") / "paper.h5"
    assert udrill("impact", root / PAPER, "--out", out).returncode == 0
    return out


def test_trajectories_stay_on_the_sampled_window_and_zoom_on_the_horn_impacts(paper_run):
    data = plots.read_group(paper_run, "impact")
    fig = plots.trajectories_figure(data)
    top, zoom = fig.axes[:2]
    t = np.asarray(data.arrays["time"]) * 1e3
    assert top.get_xlim() == pytest.approx((t[0], t[-1]))
    horn = np.asarray(data.arrays["events/t"])[
        np.asarray(data.arrays["events/kind"]).astype(str) == "horn"] * 1e3
    assert len(horn) == 4  # the paper's model: four horn impacts, 78-92 ms
    lo, hi = zoom.get_xlim()
    assert lo <= horn.min() and horn.max() <= hi
    shown = [ln for ln in zoom.get_lines() if ln.get_gid() == "horn_impact"]
    assert shown and len(shown[0].get_xdata()) == 4


def test_stress_map_colours_cover_the_whole_field(tmp_path):
    out = tmp_path / "c.h5"
    assert udrill("contact", "--out", out).returncode == 0
    data = plots.read_group(out, "contact")
    fig = plots.stress_map_figure(data)
    mesh = next(c for c in fig.axes[0].collections if c.get_gid() == "sigma_1")
    s1 = np.asarray(data.arrays["sigma_1"], float)
    fs, _ = plots.scaled(s1, "Pa")
    lim = np.nanmax(np.abs(s1 * fs))
    assert mesh.norm.vmin <= np.nanmin(s1 * fs) and mesh.norm.vmax >= np.nanmax(s1 * fs)
    assert mesh.norm.vmax == pytest.approx(lim)
    assert "N" in fig.axes[0].get_title()  # the load is stated


def test_zero_rates_are_marked_not_dropped(tmp_path):
    out = tmp_path / "d.h5"
    run = udrill("drill", "--rock", "all", "--out", out, "--set", "simulation.impact.u0=10um",
                 "--set", "free_mass.alpha1=0.5", "--set", "simulation.drill.duration=1",
                 "--set", "simulation.drill.warmup=0.2", "--set", "calibration.threshold_factor=4",
                 "--band-samples", "0")
    assert run.returncode == 0, run.stderr
    data = plots.read_group(out, "drill")
    rates = np.asarray(data.arrays["rate_mm_min"], float)
    assert np.any(rates == 0)
    fig = plots.rates_figure(data)
    ax = fig.axes[0]
    zero = [ln for ln in ax.get_lines() if ln.get_gid() == "zero_rate"]
    assert zero and len(zero[0].get_xdata()) == int(np.sum(rates == 0))
    assert "fitted in this run" not in ax.get_title()  # nothing was fitted here
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    # the stored leave-one-out constants were fitted to other data (u0, durations): no
    # leave-one-out markers, and no legend line claiming them
    assert not any(t.startswith("leave-one-out:") for t in labels)
    assert "loo_rate_mm_min" not in data.arrays


def test_a_tune_result_plots(tmp_path):
    out = tmp_path / "t.h5"
    run = udrill("tune", "--param", "transducer.horn[2].length=60mm:80mm", "--param",
                 "voltage=1:50", "--maximize", "tip_amplitude_m", "--max-evals", "30",
                 "--set", 'requirements=["electrical_power_w <= 2"]', "--out", out,
                 cwd=tmp_path)            # the tuned config's default place is runs/ here
    assert run.returncode in (0, 1), run.stderr
    done = udrill("plot", out, "--out", tmp_path, "--json")
    assert done.returncode == 0, done.stderr
    png = tmp_path / "t-tune.png"
    assert png.stat().st_size > 10_000
    with h5py.File(out) as f:
        assert f.attrs["kind"] == "tune"
