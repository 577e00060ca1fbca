"""udrill sweep --sample saltelli|morris and udrill sensitivity: the Ishigami function
through the whole path (a test-only analytic solver), against its analytic Sobol indices;
and the free mass, where momentum balance makes preload set the stem impact rate."""

import json
import math
from dataclasses import dataclass

import h5py
import numpy as np
import pytest
from conftest import udrill

pytest.importorskip("SALib")

A, B = 7.0, 0.1
# Ishigami's inputs x1..x3 on [-pi, pi], carried by three config fields swept over [0, 1]
FIELDS = ("free_mass.alpha1", "free_mass.alpha2", "stem.spring_force")


def ishigami_indices():
    """Analytic first-order and total indices of Ishigami (a=7, b=0.1)."""
    v1 = 0.5 * (1 + B * math.pi**4 / 5) ** 2
    v2 = A**2 / 8
    v13 = B**2 * math.pi**8 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


@dataclass
class _Result:
    y: float
    status: int = 0
    message: str = "ok"

    def summary(self) -> dict:
        # and a solver's check on itself, varying by rounding: not a result to rank
        return {"ishigami_y": self.y, "energy_balance_error": 1e-15 * abs(self.y)}


def _ishigami_solve(cfg):
    u = (cfg.free_mass.alpha1, cfg.free_mass.alpha2, cfg.stem.spring_force)
    x1, x2, x3 = (-math.pi + 2 * math.pi * v for v in u)
    return _Result(math.sin(x1) + A * math.sin(x2) ** 2 + B * x3**4 * math.sin(x1))


@pytest.fixture
def ishigami_solver(monkeypatch):
    from ultradrill_cli import solvers

    def factory():
        return solvers.Solver("ishigami", _ishigami_solve, lambda r: {}, "Ishigami, test only")

    monkeypatch.setitem(solvers.FACTORIES, "ishigami", factory)


def _sweep(tmp_path, sample, n, *extra):
    out = tmp_path / f"{sample}.h5"
    params = [f"--param={f}=0:1:2" for f in FIELDS]
    r = udrill("sweep", *params, "--solver", "ishigami", "--sample", sample, "--n", n,
               "--jobs", 1, "--out", out, "--json", *extra)
    assert r.returncode == 0, r.stderr
    return out


def test_ishigami_sobol_against_analytic(tmp_path, ishigami_solver):
    out = _sweep(tmp_path, "saltelli", 512)
    png = tmp_path / "bars.png"
    r = udrill("sensitivity", out, "--figure", "ishigami_y", "--png", png, "--json")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)["results"][0]
    assert res["method"] == "sobol" and res["cases"] == 512 * 5
    s1, st = ishigami_indices()
    got = res["indices"]
    names = list(got)
    for i, name in enumerate(names):
        row = got[name]
        # N = 512 keeps the test fast; the estimators' error is then ~0.05-0.1, which the
        # bootstrap half-widths must account for (twice the 95 % half-width: ~4 sigma)
        assert abs(row["S1"] - s1[i]) <= 2 * row["S1_conf"] + 0.01
        assert abs(row["ST"] - st[i]) <= 2 * row["ST_conf"] + 0.01
        assert 0 < row["S1_conf"] < 0.15 and 0 < row["ST_conf"] < 0.15
    # the ranking is beyond doubt at this N: x2 first by S1, x3 has no first-order effect
    assert got[names[1]]["S1"] > got[names[0]]["S1"] > got[names[2]]["S1"]
    assert abs(got[names[2]]["S1"]) < 0.05 and got[names[2]]["ST"] > 0.15
    assert png.stat().st_size > 0
    with h5py.File(out) as f:
        g = f["sensitivity/ishigami_y"]
        assert g.attrs["method"] == "sobol"
        assert list(g["ST"][()]) == pytest.approx([got[n]["ST"] for n in names])
        assert f["sweep/status"].shape == (512 * 5,)  # the sweep is still whole


def test_ishigami_morris_ranking(tmp_path, ishigami_solver):
    out = _sweep(tmp_path, "morris", 60)
    r = udrill("sensitivity", out, "--json", "--no-store")
    assert r.returncode == 0, r.stderr
    # without --figure every varying figure but the solver's checks on itself
    assert [x["figure"] for x in json.loads(r.stdout)["results"]] == ["ishigami_y"]
    asked = udrill("sensitivity", out, "--json", "--no-store", "--figure", "energy_balance_error")
    assert asked.returncode == 0 and \
        [x["figure"] for x in json.loads(asked.stdout)["results"]] == ["energy_balance_error"]
    res = json.loads(r.stdout)["results"][0]
    assert res["method"] == "morris" and res["cases"] == 60 * 4
    mu = {k: v["mu_star"] for k, v in res["indices"].items()}
    sigma = {k: v["sigma"] for k, v in res["indices"].items()}
    a1, a2, sf = FIELDS[0], FIELDS[1], FIELDS[2]
    # x2 and x1 matter, x3 only through its interaction with x1 (sigma >> 0, mu* smaller)
    assert mu[a1] > mu[sf] and mu[a2] > mu[sf]
    assert sigma[sf] > 0.5 * mu[sf]


def test_sweep_resume_keeps_the_saltelli_design(tmp_path, ishigami_solver):
    out = _sweep(tmp_path, "saltelli", 16, "--seed", "5")
    with h5py.File(out) as f:
        design = f["sweep/design"][()]
    r = udrill("sweep", "--resume", out, "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["resumed"] == 16 * 5
    with h5py.File(out) as f:
        assert np.array_equal(f["sweep/design"][()], design)
    again = _sweep(tmp_path / "b", "saltelli", 16, "--seed", "5")
    with h5py.File(again) as f:
        assert np.array_equal(f["sweep/design"][()], design)  # seeded


@pytest.mark.parametrize("args, message", [
    (("--sample", "saltelli", "--n", "12"), "power of 2"),
    (("--sample", "morris"), "--n"),
])
def test_bad_sensitivity_sweeps(tmp_path, args, message):
    r = udrill("sweep", "--param", "alpha1=0.3:0.9:3", *args, "--out", tmp_path / "x.h5")
    assert r.returncode == 2 and message in r.stderr


def test_sensitivity_refuses_a_grid_and_a_wrong_method(tmp_path, ishigami_solver):
    out = tmp_path / "grid.h5"
    assert udrill("sweep", "--param=free_mass.alpha1=0:1:3", "--solver", "ishigami", "--out",
                  out, "--json").returncode == 0
    r = udrill("sensitivity", out)
    assert r.returncode == 2 and "saltelli" in r.stderr
    sal = _sweep(tmp_path, "saltelli", 8)
    r = udrill("sensitivity", sal, "--method", "morris")
    assert r.returncode == 2 and "--sample morris" in r.stderr


def test_free_mass_preload_sets_the_stem_impact_rate(tmp_path):
    """Momentum balance: over a long run the mean rock force equals the push, so the stem
    impact rate is about preload / impulse per impact; preload's total index for the rate is
    the largest of (preload, u0, alpha1). Short runs (0.3 s, f given: no transducer solve)
    and a small design (N = 16: 80 cases) keep it fast; the claim holds at seeds 0-3."""
    out = tmp_path / "fm.h5"
    r = udrill("sweep", "--param", "preload=2:14:2", "--param", "u0=15e-6:30e-6:2",
               "--param", "alpha1=0.5:0.9:2", "--sample", "saltelli", "--n", 16,
               "--set", "simulation.impact.duration=0.3s", "--set", "simulation.impact.f=16140",
               "--jobs", 1, "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    r = udrill("sensitivity", out, "--figure", "stem_impact_frequency_hz", "--json")
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)["results"][0]["indices"]
    st = {k: v["ST"] for k, v in got.items()}
    assert max(st, key=st.get) == "preload", st
