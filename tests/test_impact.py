"""Tests of the event-driven free-mass solver against exact results and independent methods.

The physics tests run on both paths of the one event solver (``kernel="python"``, the
functions of :mod:`ultradrill_cli.impact_kernel` uncompiled, and ``kernel="numba"``, the same
functions compiled) where that is cheap; the two are also compared with each other event by
event.
"""
import dataclasses
import importlib.util
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ultradrill_cli.impact as impact_mod
from ultradrill_cli import impact_kernel as K
from ultradrill_cli.impact import STATUS_OK, ImpactParams, reference_solve_ivp, simulate
from ultradrill_cli.impact_laws import horn_impact, stem_impact, two_body_impact
from ultradrill_cli.jit import python_twin
from ultradrill_cli.motion import closing_root, meval, row
from ultradrill_cli.rock import bilinear_force, punch_stiffness, residual_penetration

W = 2 * math.pi * 16147.0

HAVE_NUMBA = importlib.util.find_spec("numba") is not None
NUMBA = pytest.param("numba", marks=pytest.mark.skipif(not HAVE_NUMBA, reason="numba missing"))
KERNELS = ["python", NUMBA]


def assert_non_intrusion(r, tol=1e-12):
    assert len(r.t_samples) > 0
    assert np.all(r.y_samples - r.x_samples >= -tol), np.min(r.y_samples - r.x_samples)
    assert np.all(r.u_samples - r.y_samples >= -tol), np.min(r.u_samples - r.y_samples)
    assert np.all(np.diff(r.t_samples) >= 0)
    assert np.all(np.diff(r.t) >= 0)


# ------------------------------------------------------------------ impact laws in isolation
@pytest.mark.parametrize("mu", [0.2, 1.0, 5.0, 80.4])
@pytest.mark.parametrize("alpha", [0.0, 0.3, 0.9, 1.0])
@pytest.mark.parametrize("v1,v2", [(0.4, 0.1), (-1.0, -3.0), (2.5, -0.7)])
def test_eq14_momentum_and_restitution(mu, alpha, v1, v2):
    v1p, v2p = two_body_impact(v1, v2, mu, alpha)
    assert v1p + mu * v2p == pytest.approx(v1 + mu * v2, rel=1e-14, abs=1e-14)
    assert v2p - v1p == pytest.approx(-alpha * (v2 - v1), rel=1e-13, abs=1e-14)
    e0 = 0.5 * v1 ** 2 + 0.5 * mu * v2 ** 2
    e1 = 0.5 * v1p ** 2 + 0.5 * mu * v2p ** 2
    assert e1 <= e0 + 1e-12
    if alpha == 1.0:
        assert e1 == pytest.approx(e0, rel=1e-12)


def test_eq15_and_eq11_printed_forms():
    mu, a2, yd, xd = 5.0, 0.9, 0.4, 0.1
    xdp, ydp = stem_impact(yd, xd, mu, a2)
    assert xdp == pytest.approx(((1 + a2) * yd + (mu - a2) * xd) / (1 + mu), rel=1e-15)
    assert ydp == pytest.approx(((1 - mu * a2) * yd + mu * (1 + a2) * xd) / (1 + mu), rel=1e-15)
    assert horn_impact(1.0, -2.0, 0.7) == pytest.approx(-2.0 - 0.7 * 3.0)
    # an unmovable partner is eq. 11
    assert two_body_impact(1.0, -2.0, math.inf, 0.7) == (horn_impact(1.0, -2.0, 0.7), -2.0)


def test_rock_law_bilinear():
    k1, k2 = 1e8, 4e8
    dmax = 2e-6
    dr = residual_penetration(dmax, k1, k2)
    assert dr == pytest.approx(1.5e-6)
    assert bilinear_force(dmax, dmax, k1, k2) == pytest.approx(k1 * dmax)
    assert bilinear_force(dr, dmax, k1, k2) == 0.0
    assert bilinear_force(1.75e-6, dmax, k1, k2) == pytest.approx(k2 * 0.25e-6)
    assert bilinear_force(3e-6, dmax, k1, k2) == pytest.approx(k1 * 3e-6)
    exact = 2 * 3e-3 * 0.55e11 / (1 - 0.27 ** 2)
    assert punch_stiffness(3e-3, 0.55e11, 0.27) == pytest.approx(exact)


# ------------------------------------------------------------------ certified root search
def test_root_finder_finds_first_of_many_roots():
    # gap = 1e-6 + 1e-5 cos(w t) - ... : many roots, the first must be returned
    gap = row(0.5e-5, 0.0, 0.0, ((1e-5, W, 0.0),))
    tau = closing_root(gap, 1e-3)
    assert tau == pytest.approx(math.acos(-0.5) / W, abs=1e-15)


def test_root_finder_grazing_between_grid_points():
    # a parabola dipping 1e-15 below zero for ~2e-10 s
    tc, depth, curv = 3.333345e-4, 1e-15, 1e5
    c0, c1 = curv * tc ** 2 - depth, -2 * curv * tc
    gap = row(c0, c1, curv)
    grid = np.linspace(0, 1e-3, 100001)
    assert np.all(c0 + grid * (c1 + grid * curv) > 0)        # a grid search misses it
    tau = closing_root(gap, 1e-3)
    assert tau == pytest.approx(tc - math.sqrt(depth / curv), abs=1e-12)


# ------------------------------------------------------------------ exact periodic motions
@pytest.mark.parametrize("g", [0.0, 9.8])
@pytest.mark.parametrize("kernel", KERNELS)
def test_elastic_block_between_still_horn_and_fixed_stem_period(g, kernel):
    L, v = 2e-3, 1.5
    p = ImpactParams(u0=0.0, stem_mass=math.inf, spring_force=0.0, gravity=g, alpha1=1.0,
                     alpha2=1.0, x0=-L, xdot0=0.0, ydot0=v, duration=0.2, sample_dt=1e-5)
    r = simulate(dataclasses.replace(p, kernel=kernel))
    assert r.status == STATUS_OK
    # time to rise L against gravity: L = v t - g t^2 / 2 (time reversal: same way down)
    t_up = L / v if g == 0 else (v - math.sqrt(v * v - 2 * g * L)) / g
    stem_t = r.t[r.kind == "stem"]
    horn_t = r.t[r.kind == "horn"]
    assert len(stem_t) > 50
    np.testing.assert_allclose(np.diff(stem_t), 2 * t_up, rtol=1e-10)
    assert horn_t[0] == pytest.approx(t_up, rel=1e-12)
    s = r.summary()
    assert s["stem_impact_frequency_hz"] == pytest.approx(1 / (2 * t_up), rel=1e-9)
    assert_non_intrusion(r)


@pytest.mark.parametrize("kernel", KERNELS)
def test_energy_conservation_elastic_rock_restitution_one(kernel):
    m, M, k = 0.005, 0.025, 3.56e8
    p = ImpactParams(mode="rock", u0=0.0, alpha1=1.0, alpha2=1.0, gravity=0.0, spring_force=0.0,
                     block_mass=m, stem_mass=M, rock_stiffness=k, x0=-1e-3, xdot0=0.0,
                     ydot0=1.0, duration=2.5, sample_dt=0, max_events=6000)
    r = simulate(dataclasses.replace(p, kernel=kernel))
    assert r.n_events >= 3000
    d = np.maximum(p.x0 - r.x, 0.0)
    e = 0.5 * m * r.ydot ** 2 + 0.5 * M * r.xdot ** 2 + 0.5 * k * d ** 2
    e0 = 0.5 * m * p.ydot0 ** 2
    assert np.max(np.abs(e - e0)) / e0 < 1e-9
    assert np.max(np.abs(r.energy_change)) < 1e-12 * e0 * 1e3


# ------------------------------------------------------------------ grazing impacts
@pytest.mark.parametrize("delta,touches", [(1e-12, True), (-1e-12, False)])
@pytest.mark.parametrize("kernel", KERNELS)
def test_grazing_horn_impact_missed_by_a_grid(delta, touches, kernel):
    u0, g = 22e-6, 9.8
    t_a = 17 * math.pi / W                    # horn at its lowest point -u0
    y_a = -u0 + delta                         # apex of the block's flight
    p = ImpactParams(u0=u0, gravity=g, stem_mass=math.inf, spring_force=0.0, x0=-1.0, xdot0=0.0,
                     y0=y_a - 0.5 * g * t_a ** 2, ydot0=g * t_a, duration=1.2e-3, sample_dt=1e-7)
    def gap(t):
        return u0 * np.cos(W * t) - (y_a - 0.5 * g * (t - t_a) ** 2)
    grid = np.arange(0, 1.2e-3, 1e-7)
    assert np.all(gap(grid) > 0)              # sampling the gap on a 0.1 us grid sees nothing
    r = simulate(dataclasses.replace(p, kernel=kernel))
    horn = r.t[r.kind == "horn"]
    if touches:
        from scipy.optimize import brentq
        half = math.sqrt(2 * delta / (u0 * W ** 2 + g))
        t_exact = brentq(gap, t_a - 3 * half, t_a, xtol=1e-18)
        assert len(horn) >= 1
        assert horn[0] == pytest.approx(t_exact, abs=1e-12)
    else:
        assert len(horn) == 0
    assert_non_intrusion(r)


# ------------------------------------------------------------------ chatter, Zeno, sticking
@pytest.mark.parametrize("kernel", KERNELS)
def test_chatter_on_stem_sticks_at_geometric_sum(kernel):
    m, M, F, g, a2, v0 = 0.005, 0.025, 0.25, 9.8, 0.5, 0.1
    p = ImpactParams(u0=0.0, alpha2=a2, gravity=g, spring_force=F, block_mass=m, stem_mass=M,
                     x0=-1.0, xdot0=0.0, ydot0=v0, duration=0.1, sample_dt=1e-4)
    r = simulate(dataclasses.replace(p, kernel=kernel))
    closing = F / M                          # block acc - stem acc
    t_stick = 2 * v0 / closing / (1 - a2)    # sum of the geometric series of flights
    i = np.flatnonzero(r.kind == "stick")
    assert len(i) == 1
    assert r.t[i[0]] == pytest.approx(t_stick, rel=1e-9)
    assert np.all(r.kind[:i[0]] == "stem")   # finitely many impacts before it
    a_cm = (F - (m + M) * g) / (m + M)
    v_cm = m * v0 / (m + M) + a_cm * t_stick
    assert r.xdot[i[0]] == pytest.approx(v_cm, rel=1e-9)
    assert r.ydot[i[0]] == r.xdot[i[0]]
    # stuck: the block rides on the stem to the end
    assert r.n_events == i[0] + 1
    assert_non_intrusion(r)


@pytest.mark.parametrize("kernel", KERNELS)
def test_chatter_on_horn_sticks_and_releases_when_horn_pulls_away(kernel):
    u0, g = 22e-6, 9.8
    p = ImpactParams(u0=u0, gravity=g, alpha1=0.3, stem_mass=math.inf, spring_force=0.0,
                     x0=-1.0, xdot0=0.0, y0=u0, ydot0=0.01, duration=2e-5, sample_dt=1e-7)
    r = simulate(dataclasses.replace(p, kernel=kernel))
    kinds = list(r.kind)
    assert kinds[0] == "horn" and "stick" in kinds and "release" in kinds
    i_stick, i_rel = kinds.index("stick"), kinds.index("release")
    assert i_stick < i_rel
    assert r.t[i_stick] < 1e-6                  # finite time, well before the release
    # released when the horn's acceleration rises above -g: -u0 w^2 cos(w t) = -g
    t_rel = math.acos(g / (u0 * W ** 2)) / W
    assert r.t[i_rel] == pytest.approx(t_rel, abs=1e-12)
    assert_non_intrusion(r)


# ------------------------------------------------------------------ independent integration
@pytest.mark.parametrize("mode", ["paper", "rock"])
@pytest.mark.parametrize("kernel", KERNELS)
def test_event_times_against_solve_ivp(mode, kernel):
    p = ImpactParams(mode=mode, x0=-0.5e-3, xdot0=-0.01, ydot0=1.0, gravity=9.81,
                     spring_force=0.0 if mode == "rock" else 0.25, duration=0.01, sample_dt=0)
    r = simulate(dataclasses.replace(p, kernel=kernel))
    t_ref, k_ref = reference_solve_ivp(p, 25)
    n = len(t_ref)
    assert n >= 6
    assert list(r.kind[:n]) == k_ref
    np.testing.assert_allclose(r.t[:n], t_ref, rtol=0, atol=1e-9)


# ------------------------------------------------------------------ the two modes
@pytest.mark.parametrize("kernel", KERNELS)
def test_paper_mode_literal_tables(kernel):
    r = simulate(ImpactParams(duration=1.0, kernel=kernel))
    s = r.summary()
    json.dumps(s)
    assert s["first_event_kind"] == "stem"
    assert s["first_event_time_s"] == pytest.approx(0.06, rel=1e-12)  # y - x = 0.3 t - 5 t^2
    assert r.status == STATUS_OK
    assert abs(r.xdot[-1]) > 1.0              # the stem is driven away at metres per second
    assert_non_intrusion(r)


@pytest.mark.parametrize("kernel", KERNELS)
def test_rock_mode_force_balance_with_preload(kernel):
    p = ImpactParams(mode="rock", x0=-0.5e-3, xdot0=0.0, ydot0=1.0, gravity=9.81,
                     spring_force=0.25, preload=6.0, rock_unloading_stiffness=7.12e8,
                     duration=1.0, sample_dt=2e-5)
    r = simulate(dataclasses.replace(p, kernel=kernel))
    s = r.summary()
    json.dumps(s)
    assert r.status == STATUS_OK
    assert s["stem_impacts"] > 100
    assert abs(s["force_balance_error"]) < 0.01
    assert s["penetration_m"] > 0
    assert_non_intrusion(r)


@pytest.mark.parametrize("kernel", KERNELS)
def test_caps_reported(kernel):
    r = simulate(ImpactParams(mode="rock", x0=-0.5e-3, xdot0=0.0, ydot0=1.0, duration=1.0,
                              max_events=50, sample_dt=0, kernel=kernel))
    assert r.status == 1 and r.n_events == 50 and "max_events" in r.message


@pytest.mark.parametrize("bad", [dict(mode="moon"), dict(alpha1=1.5), dict(block_mass=0),
                                 dict(y0=1.0), dict(mode="rock", rock_unloading_stiffness=1.0),
                                 dict(u0=float("nan")), dict(preload=6.0)])
def test_invalid_params_raise(bad):
    with pytest.raises(ValueError):
        simulate(ImpactParams(**bad))


# ------------------------------------------------------------------ properties
@pytest.mark.parametrize("kernel", ["auto"])      # the uncompiled path: the agreement tests
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mode=st.sampled_from(["paper", "rock"]),
       u0=st.one_of(st.just(0.0), st.floats(1e-6, 40e-6)), a1=st.floats(0.0, 1.0),
       a2=st.floats(0.0, 1.0),
       gap=st.floats(5e-5, 2e-3), ydot0=st.one_of(st.just(0.0), st.floats(0.0, 3.0)),
       xdot0=st.one_of(st.just(1e-308), st.floats(-0.2, 0.2)),
       k2_over_k1=st.sampled_from([1.0, 2.0, 10.0]), preload=st.sampled_from([0.0, 6.0]),
       F=st.floats(-0.5, 0.5))
def test_non_intrusion_property(kernel, mode, u0, a1, a2, gap, ydot0, xdot0, k2_over_k1,
                                preload, F):
    if mode == "paper":
        preload = 0.0
    p = ImpactParams(mode=mode, u0=u0, alpha1=a1, alpha2=a2, x0=-gap, xdot0=xdot0, ydot0=ydot0,
                     spring_force=F, rock_unloading_stiffness=3.56e8 * k2_over_k1,
                     preload=preload, duration=5e-3, max_events=3000, max_wall_s=5.0,
                     sample_dt=2e-6)
    r = simulate(dataclasses.replace(p, kernel=kernel))
    assert r.status in (0, 1, 2), r.message
    assert_non_intrusion(r, tol=1e-11)
    json.dumps(r.summary())


@pytest.mark.parametrize("kernel", KERNELS)
@settings(max_examples=15, deadline=None)
@given(a1=st.floats(0.0, 1.0), a2=st.floats(0.0, 1.0), ydot0=st.floats(0.1, 3.0))
def test_energy_never_created_by_still_horn(kernel, a1, a2, ydot0):
    p = ImpactParams(mode="rock", u0=0.0, alpha1=a1, alpha2=a2, gravity=0.0, spring_force=0.0,
                     x0=-1e-3, xdot0=0.0, ydot0=ydot0, duration=5e-3, max_events=2000,
                     sample_dt=0, kernel=kernel)
    r = simulate(p)
    assert np.all(r.energy_change <= 1e-15)


# ------------------------------------------------------------------ compiled kernel vs Python
_PROTO = dict(mode="rock", x0=-0.5e-3, xdot0=0.0, ydot0=1.0, gravity=9.81, spring_force=0.25)
AGREEMENT_CASES = {
    "paper_literal": dict(duration=1.0, sample_dt=1e-4),
    "rock_no_preload": dict(_PROTO, duration=0.05, sample_dt=2e-5),
    "rock_elastic_F0": dict(_PROTO, spring_force=0.0, xdot0=-0.01, duration=0.05, sample_dt=0),
    "rock_preload_bilinear": dict(_PROTO, preload=6.0, rock_unloading_stiffness=7.12e8,
                                  duration=0.3, sample_dt=2e-5),
    "rock_preload_weight_carried": dict(_PROTO, preload=6.0, rock_unloading_stiffness=7.12e8,
                                        body_weight_carried=True, duration=0.2, sample_dt=0),
    "chatter_stem_stick": dict(u0=0.0, alpha2=0.5, gravity=9.8, spring_force=0.25, x0=-1.0,
                               xdot0=0.0, ydot0=0.1, duration=0.1, sample_dt=1e-4),
    "chatter_horn_stick_release": dict(u0=22e-6, gravity=9.8, alpha1=0.3, stem_mass=math.inf,
                                       spring_force=0.0, x0=-1.0, xdot0=0.0, y0=22e-6,
                                       ydot0=0.01, duration=2e-5, sample_dt=1e-7),
    "grazing_touch": dict(u0=22e-6, gravity=9.8, stem_mass=math.inf, spring_force=0.0, x0=-1.0,
                          xdot0=0.0, y0=-22e-6 + 1e-12 - 0.5 * 9.8 * (17 * math.pi / W) ** 2,
                          ydot0=9.8 * 17 * math.pi / W, duration=1.2e-3, sample_dt=1e-7),
    "elastic_fixed_stem": dict(u0=0.0, stem_mass=math.inf, spring_force=0.0, gravity=9.8,
                               alpha1=1.0, alpha2=1.0, x0=-2e-3, xdot0=0.0, ydot0=1.5,
                               duration=0.05, sample_dt=1e-5),
    "rest_on_elastic_rock": dict(mode="rock", x0=-0.5e-3, xdot0=0.0, ydot0=0.0, spring_force=0.0,
                                 duration=1e-3, sample_dt=1e-6),
    "max_events_cap": dict(_PROTO, duration=1.0, max_events=200, sample_dt=0),
}


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba missing")
@pytest.mark.parametrize("compiled", ["numba", "aot"])
@pytest.mark.parametrize("case", sorted(AGREEMENT_CASES))
def test_kernel_agrees_with_python(case, compiled):
    """numba's JIT and the module compiled ahead of time (ultradrill_cli.aot) against the same
    source run uncompiled, event by event."""
    p = ImpactParams(**AGREEMENT_CASES[case])
    a = simulate(dataclasses.replace(p, kernel="python"))
    b = simulate(dataclasses.replace(p, kernel=compiled))
    assert a.n_events > 0 or case == "rest_on_elastic_rock"
    assert (a.status, a.message, a.n_events, a.n_segments, a.n_zeno) == \
        (b.status, b.message, b.n_events, b.n_segments, b.n_zeno)
    assert list(a.kind) == list(b.kind)
    np.testing.assert_allclose(b.t, a.t, rtol=0, atol=1e-12)
    for col in ("x", "xdot", "y", "ydot", "impulse", "energy_change", "stem_energy_change",
                "rock_peak_force", "udot", "horn_impulse"):
        va, vb = getattr(a, col), getattr(b, col)
        scale = max(float(np.max(np.abs(va))), 1e-300) if len(va) else 1.0
        np.testing.assert_allclose(vb, va, rtol=1e-12, atol=1e-12 * scale, err_msg=col)
    assert len(a.t_samples) == len(b.t_samples)
    for col in ("t_samples", "x_samples", "y_samples", "u_samples"):
        va, vb = getattr(a, col), getattr(b, col)
        scale = max(float(np.max(np.abs(va))), 1e-300) if len(va) else 1.0
        np.testing.assert_allclose(vb, va, rtol=1e-12, atol=1e-12 * scale, err_msg=col)
    assert b.t_end == pytest.approx(a.t_end, abs=1e-12)
    for name in ("mean_rock_force_n", "penetration_m", "max_penetration_m", "horn_impulse_n_s"):
        assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-9, abs=1e-15), name
    sa, sb = a.summary(), b.summary()
    assert sa.keys() == sb.keys()
    for k in sa:
        if isinstance(sa[k], float):
            assert sb[k] == pytest.approx(sa[k], rel=1e-9, abs=1e-15), k
        else:
            assert sb[k] == sa[k], k


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba missing")
@pytest.mark.parametrize("gap,horizon", [
    (row(0.5e-5, 0.0, 0.0, ((1e-5, W, 0.0),)), 1e-3),
    (row(1e5 * 3.333345e-4 ** 2 - 1e-15, -2e5 * 3.333345e-4, 1e5), 1e-3),
    (row(0.0, 0.3, -5.0), 1.0),
    (row(1e-3, -0.1, 0.0, ((2e-5, W, 1.0), (-1e-6, 2.5e3, 0.3))), 0.05),
])
def test_compiled_root_finder_matches_the_uncompiled_one(gap, horizon):
    got = K.root_of(gap[0], horizon)                       # compiled
    ref = python_twin(K.root_of)(gap[0], horizon)          # the same source, uncompiled
    assert ref >= 0
    assert got == pytest.approx(ref, abs=1e-15)
    assert abs(meval(gap, 0, got)) < 1e-13


def test_kernel_choice_and_optional_numba(monkeypatch):
    with pytest.raises(ValueError):
        simulate(ImpactParams(kernel="fortran"))
    monkeypatch.setattr(impact_mod, "compiling", lambda: False)     # numba not importable
    with pytest.raises(ValueError, match="numba"):
        simulate(ImpactParams(kernel="numba", duration=0.07))
    auto = simulate(ImpactParams(kernel="auto", duration=0.07))
    ref = simulate(ImpactParams(kernel="python", duration=0.07))
    assert list(auto.kind) == list(ref.kind) and auto.summary() == ref.summary()
    assert auto.kind[0] == "stem" and auto.t[0] == pytest.approx(0.06, rel=1e-12)


@pytest.mark.parametrize("kernel", KERNELS)
def test_summary_is_deterministic_without_wall_time(kernel):
    p = ImpactParams(**dict(_PROTO, preload=6.0, duration=0.05, sample_dt=0, kernel=kernel))
    a, b = simulate(p), simulate(p)
    assert "wall_s" not in a.summary()
    assert a.wall_s >= 0.0                                      # kept on the result
    assert json.dumps(a.summary(), sort_keys=True) == json.dumps(b.summary(), sort_keys=True)


@pytest.mark.parametrize("kernel", KERNELS)
def test_force_balance_body_weight_carried_by_the_arm(kernel):
    m, M, g, pre = 0.005, 0.025, 9.81, 6.0
    p = ImpactParams(**dict(_PROTO, preload=pre, rock_unloading_stiffness=7.12e8,
                            body_weight_carried=True, duration=4.0, sample_dt=0, kernel=kernel))
    r = simulate(p)
    s = r.summary()
    assert r.status == STATUS_OK
    assert s["expected_rock_force_n"] == pytest.approx(pre + (M + m) * g, rel=1e-15)
    assert s["stem_impacts"] > 100
    assert abs(r.mean_rock_force_n - (pre + (M + m) * g)) / (pre + (M + m) * g) < 0.01
    assert abs(s["force_balance_error"]) < 0.01
    # the body's weight is not applied: a lighter effective load, fewer impacts than with it
    heavy = simulate(dataclasses.replace(p, body_weight_carried=False))
    assert heavy.summary()["expected_rock_force_n"] == pytest.approx(
        pre + (p.body_mass + M + m) * g, rel=1e-15)
    assert heavy.mean_rock_force_n > r.mean_rock_force_n + 0.5 * p.body_mass * g


# ------------------------------------------------------------------ degenerate starts (stalls)
@pytest.mark.parametrize("kernel", KERNELS)
def test_block_and_stem_at_rest_on_elastic_rock_surface(kernel):
    # F = 0: stem + block drop onto the elastic punch and oscillate harmonically about the
    # static deflection, touching the surface tangentially at the top: no event at all
    m, M, k, g, s0 = 0.005, 0.025, 3.56e8, 9.8, -0.5e-3
    p = ImpactParams(mode="rock", x0=s0, xdot0=0.0, ydot0=0.0, spring_force=0.0, gravity=g,
                     block_mass=m, stem_mass=M, rock_stiffness=k, duration=2e-3, sample_dt=1e-6,
                     max_wall_s=5.0, kernel=kernel)
    r = simulate(p)
    assert r.status == STATUS_OK and r.n_events == 0
    delta, om = (M + m) * g / k, math.sqrt(k / (M + m))
    exact = s0 - delta * (1 - np.cos(om * (r.t_samples - p.t0)))
    np.testing.assert_allclose(r.x_samples, exact, rtol=0, atol=1e-17)
    np.testing.assert_array_equal(r.y_samples, r.x_samples)
    assert r.mean_rock_force_n == pytest.approx((M + m) * g, rel=0.02)   # over ~35 periods


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("tiny", [dict(ydot0=-1e-308), dict(xdot0=1e-308), dict(ydot0=5e-324),
                                  dict(u0=1e-308)])
def test_subnormal_velocities_and_amplitudes_act_as_zero(kernel, tiny):
    # a velocity or amplitude of 1e-308 must behave as the exact zero (continuity), not stall
    base = dict(mode="rock", x0=-1e-3, xdot0=0.0, ydot0=0.0, u0=0.0, spring_force=0.1,
                gravity=9.81, duration=0.1, sample_dt=0, max_events=3000, max_wall_s=5.0,
                kernel=kernel)
    r0 = simulate(ImpactParams(**base))
    r = simulate(ImpactParams(**dict(base, **tiny)))
    assert r0.status == STATUS_OK and r.status == STATUS_OK
    # a start impact of ~1e-308 m/s relative velocity (and the sticking or rock contact it
    # ends in) may be recorded within 1e-300 s of t0 = 0; after it, the same motion
    later = r.t > 1e-12
    assert np.all(np.abs(r.impulse[~later]) < 1e-300)
    assert list(r.kind[later]) == list(r0.kind)
    np.testing.assert_allclose(r.t[later], r0.t, rtol=0, atol=1e-12)
    for a, b in ((r.x_samples, r0.x_samples), (r.y_samples, r0.y_samples)):
        assert len(a) == len(b)
    assert r.t_end == r0.t_end


@pytest.mark.parametrize("kernel", ["python", "numba"] if HAVE_NUMBA else ["python"])
@pytest.mark.parametrize("v, k1, k2, F", [(1.0, 3.2e7, 3.56e8, 0.25), (0.3, 3.56e8, 3.56e8, 0.0),
                                          (2.0, 1e7, 6e7, -0.5)])
def test_peak_rock_force_of_a_blow_is_the_closed_form(kernel, v, k1, k2, F):
    """The stem hits virgin rock at speed v, the block far behind: the largest rock force of the
    contact is k1 d_max, with 1/2 M v^2 + (M g - F) d_max = 1/2 k1 d_max^2 (energy), and it is
    reported at the rock_release that ends the contact."""
    M, g = 0.025, 9.81
    p = ImpactParams(mode="rock", u0=1e-9, x0=-0.5e-3, xdot0=-v, y0=-0.4e-3, ydot0=0.0,
                     gravity=g, spring_force=F, stem_mass=M, rock_surface=-0.5e-3 - 2e-6,
                     rock_stiffness=k1, rock_unloading_stiffness=k2, duration=2e-3, sample_dt=0,
                     kernel=kernel)
    res = simulate(p)
    rel = np.flatnonzero(res.kind == "rock_release")
    assert rel.size >= 1 and not np.any(res.kind[:rel[0]] == "stem")
    w = M * g - F
    v2 = v * v + 2 * (w / M) * 2e-6  # speed at the surface, 2 um below the start
    d_max = (w + math.sqrt(w * w + k1 * M * v2)) / k1
    assert res.rock_peak_force[rel[0]] == pytest.approx(k1 * d_max, rel=1e-9)
    others = np.ones(res.kind.size, bool)
    others[rel] = False
    assert np.all(res.rock_peak_force[others] == 0.0)


def test_a_run_starting_inside_the_rock_moving_out_keeps_its_speed():
    """Stem 2 um deep in virgin rock, moving out at 0.5 m/s: the first event switches it to
    the unloading branch (rock_unload) without touching its speed."""
    p = ImpactParams(mode="rock", u0=1e-9, x0=-1e-3, xdot0=0.5, y0=-0.9e-3, ydot0=0.0,
                     rock_surface=-1e-3 + 2e-6, rock_stiffness=3.2e7,
                     rock_unloading_stiffness=3.56e8, duration=1e-4, sample_dt=0)
    for kernel in (["python", "numba"] if HAVE_NUMBA else ["python"]):
        res = simulate(dataclasses.replace(p, kernel=kernel))
        assert res.kind[0] == "rock_unload" and res.t[0] == 0.0
        assert res.xdot[0] == 0.5


@pytest.mark.parametrize("case", ["rock_preload_bilinear", "rock_no_preload"])
def test_peak_rock_force_is_the_largest_force_on_a_fine_trajectory(case):
    """Every contact's reported peak against the bilinear law evaluated on the trajectory
    sampled every 0.1 us (the law's memory from the rock_unload events before each sample):
    the samples never exceed the peak and come within 1e-3 of it."""
    p = dataclasses.replace(ImpactParams(**AGREEMENT_CASES[case]), duration=0.03,
                            sample_dt=1e-7, max_samples=400_000)
    res = simulate(p)
    s, k1 = p.x0 if p.rock_surface is None else p.rock_surface, p.rock_stiffness
    k2 = p.rock_unloading_stiffness or k1
    depth = s - res.x_samples
    # deepest penetration reached at the rock_unload events up to each sample
    unl = np.flatnonzero(res.kind == "rock_unload")
    d_unl = np.maximum.accumulate(s - res.x[unl]) if unl.size else np.zeros(0)
    j = np.searchsorted(res.t[unl], res.t_samples, side="left")
    d_prev = np.where(j > 0, d_unl[np.maximum(j - 1, 0)] if unl.size else 0.0, 0.0)
    force = np.array([bilinear_force(d, max(dm, d), k1, k2) for d, dm in zip(depth, d_prev)])
    starts = np.concatenate([[p.t0], res.t[res.kind == "rock_contact"]])
    ends = np.flatnonzero(res.kind == "rock_release")
    checked = 0
    for e in ends:
        t1 = res.t[e]
        t0 = starts[starts < t1].max()
        inside = (res.t_samples > t0) & (res.t_samples < t1)
        if inside.sum() < 20:
            continue
        top = force[inside].max()
        assert top <= res.rock_peak_force[e] * (1 + 1e-9)
        assert top >= res.rock_peak_force[e] * (1 - 1e-3)
        checked += 1
    assert checked >= 3
