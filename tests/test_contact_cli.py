"""udrill contact end to end: the config's stem and rock, exact blow figures, file layout."""

from __future__ import annotations

import json
import math

import pytest
from conftest import udrill

from ultradrill_cli import contact
from ultradrill_cli.config import load_config
from ultradrill_cli.rock import blow_law


def threshold_blow(mass, v, k1, k2, f_c):
    """(F_max, d_r) of one blow of a rigid mass at v on the threshold law (docs/model.md
    (M50)), by hand: elastic along k2 up to F_c, then crushing along k1."""
    e0, e_c = 0.5 * mass * v * v, f_c * f_c / (2 * k2)
    if e0 <= e_c:
        return v * math.sqrt(mass * k2), 0.0
    big_d = (-f_c + math.sqrt(f_c * f_c + 2 * k1 * (e0 - e_c))) / k1
    f_max = f_c + k1 * big_d
    return f_max, f_c / k2 + big_d - f_max / k2


@pytest.mark.parametrize("rock, velocity", [("granite", None), ("red-brick", None),
                                            ("granite", 2.0), ("red-brick", 1.0)])
def test_contact_figures_against_closed_forms(rock, velocity):
    sets = [f"rock={rock}"] + ([f"simulation.contact.velocity={velocity}"] if velocity else [])
    cfg, _ = load_config(None, sets)
    run = contact.analyze(cfg)
    s = run.summary()
    a, r = cfg.stem.diameter / 2, cfg.rock
    assert s["contact_stiffness_n_m"] == pytest.approx(
        2 * a * r.youngs_modulus / (1 - r.poisson_ratio**2), rel=1e-12)  # eq. 20
    f_ring = 2 * math.pi * a * a * r.tensile_strength / (1 - 2 * r.poisson_ratio)
    assert s["ring_crack_force_n"] == pytest.approx(f_ring, rel=1e-6)
    if velocity is None:
        # the block at 0.5 m/s hits the resting stem: eq. 14 gives the stem (1 + alpha2)/(1 + mu)
        mu = cfg.stem.mass_kg / cfg.free_mass.mass
        v = 0.5 * (1 + cfg.free_mass.alpha2) / (1 + mu)
    else:
        v = velocity
    assert s["stem_velocity_m_s"] == pytest.approx(v, rel=1e-12)
    k1, k2, f_c = blow_law(cfg)
    assert s["crushing_threshold_n"] == pytest.approx(cfg.calibration.threshold_factor * f_ring,
                                                      rel=1e-9)
    f_max, d_r = threshold_blow(cfg.stem.mass_kg, v, k1, k2, f_c)
    assert s["peak_force_n"] == pytest.approx(f_max, rel=1e-9)
    assert s["penetration_per_blow_m"] == pytest.approx(d_r, rel=1e-9, abs=1e-18)
    assert s["energy_in_j"] == pytest.approx(s["energy_absorbed_j"] + s["energy_returned_j"],
                                             rel=1e-12)
    assert s["blows"] == 3
    if d_r > 0:   # with the crater kept, the next blows reload it and crush deeper
        assert s["depth_after_blows_m"] > s["penetration_per_blow_m"]
    else:         # below the threshold: elastic, nothing is left
        assert s["depth_after_blows_m"] == 0.0 and s["energy_absorbed_j"] == pytest.approx(
            0.0, abs=1e-12 * s["energy_in_j"])


def test_contact_command_rock_option_and_file(tmp_path):
    out = tmp_path / "c.h5"
    r = udrill("contact", "--rock", "marble", "--json", "--out", str(out))
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    for key in ("contact_stiffness_n_m", "ring_crack_force_n", "peak_force_n",
                "penetration_per_blow_m", "energy_absorbed_j"):
        assert isinstance(s[key], float), key
    assert s["rock"] == "marble"
    assert s["paper"] == {"block_velocity_m_s": 0.5, "collisions": 3, "collision_window_s": 4e-3,
                          "invasion_depth_m": 5e-6}
    xr = pytest.importorskip("xarray")
    ds = xr.open_dataset(out, engine="h5netcdf", group="contact")
    assert ds["sigma_1"].dims == ("r", "z") and ds["sigma_1"].attrs["units"] == "Pa"
    assert ds["penetration"].dims == ("time",) and ds["penetration"].attrs["units"] == "m"
    # the history ends at the final depth, after peaks deeper than it
    assert float(ds["penetration"][-1]) == pytest.approx(s["depth_after_blows_m"], rel=1e-9)
    assert float(ds["penetration"].max()) > s["depth_after_blows_m"]
    ds.close()
    r = udrill("contact", "--rock", "basalt", "--no-save")
    assert r.returncode == 2 and "unknown rock" in r.stderr


def test_contact_figures_render_from_a_real_file(tmp_path):
    from ultradrill_cli import plots

    out = tmp_path / "c.h5"
    assert udrill("contact", "--out", str(out)).returncode == 0
    files = plots.plot_file(out)
    assert sorted(f.name for f in files) == ["c-blow.png", "c-contact_profile.png",
                                             "c-penetration.png", "c-stress_map.png"]
    assert all(f.stat().st_size > 10_000 for f in files)
    data = plots.read_group(out, "contact")
    fig = plots.stress_map_figure(data)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "radius r [mm]" and ax.get_ylabel() == "depth z [mm]"
    fig = plots.penetration_figure(data)
    assert fig.axes[0].get_xlabel() == "time [ms]"
    # the paper's LS-DYNA figures, from the file's paper block, labelled as the paper's
    assert data.summary["paper"]["invasion_depth_m"] == 5e-6
    assert "(paper Fig. 11: 3 collisions in 4 ms, about 5 µm)" in fig.axes[0].get_title()
    line = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() == "penetration"][0]
    assert -line.get_ydata()[-1] * 1e-6 == pytest.approx(data.summary["depth_after_blows_m"],
                                                         rel=1e-9)
