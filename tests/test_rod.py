"""The elastic stem (docs/model.md 5.7): the rod solver against exact results -- Saint-Venant's
mass on a rod (M41), a rod on a wall, Lundberg's stress wave at a spring and at the bilinear
rock (M42)-(M43), the rigid stem's blow on the threshold law (M50) -- and against an
independent method (a lumped chain of 2000 masses), with energy kept over many round trips."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from ultradrill_cli import rod as R

STEEL = R.Rod(length=0.1, area=math.pi * 3e-3 ** 2, density=7850.0, youngs_modulus=2.0e11)
Z, TAU = STEEL.impedance, STEEL.transit_time
K1, K2 = 4.0e7, 3.5e8


def run(top, foot, duration, rod=STEEL, **kw):
    res = R.solve(R.RodParams(rod, top, foot, duration=duration, **kw))
    assert res.status == 0, res.message
    return res


def first(res, kind, where=None):
    for t, w, k, val in zip(res.event_t, res.event_where, res.event_kind, res.event_value):
        if k == kind and (where is None or w == where):
            return t, val
    raise AssertionError(f"no {kind} event")


# --- 1. a rod striking a rigid wall (M41) -----------------------------------------------------


@pytest.mark.parametrize("v0", [0.5, 2.0])
def test_rod_on_a_wall(v0):
    res = run(R.Top(kind="free"), R.Foot(kind="wall"), 6 * TAU, rod_velocity=v0)
    t_rel, _ = first(res, "release")
    assert t_rel == pytest.approx(2 * TAU, rel=1e-12)
    ts = np.linspace(0.0, 2 * TAU, 41)[1:-1]
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", ts), Z * v0, rtol=1e-13)
    # the rod leaves the wall as a rigid body at -v0, and nothing is left ringing
    mom = res.ledger["rod_momentum"][res.t_win > 2 * TAU + 1e-12]
    np.testing.assert_allclose(mom / STEEL.mass, -v0, rtol=1e-13)
    assert list(res.event_kind) == ["release"]


# --- 2. a mass striking the free end (Saint-Venant, M41) ---------------------------------------


@pytest.mark.parametrize("m", [0.005, 0.025])
def test_saint_venant_until_the_reflection_returns(m):
    res = run(R.Top(kind="mass", mass=m, velocity=1.0), R.Foot(kind="wall"), 4 * TAU)
    beta = Z / m
    ts = np.linspace(0.0, 2 * TAU, 81)[:-1]
    np.testing.assert_allclose(R.evaluate(res.top_pieces, "N", ts), Z * np.exp(-beta * ts),
                               rtol=1e-12, atol=1e-12 * Z)
    # after 2L/c, with the wave the wall sent back: N = Z v0 e^(-b s) (2 + e^(-2 b tau) - 2 b s),
    # s = t - 2 tau, until it reaches 0 (the mass leaves)
    s_sep = (2 + math.exp(-2 * beta * TAU)) / (2 * beta)
    t_sep, _ = first(res, "separation")
    assert t_sep == pytest.approx(2 * TAU + s_sep, rel=1e-12)
    s = np.linspace(0.0, s_sep, 21)
    np.testing.assert_allclose(
        R.evaluate(res.top_pieces, "N", 2 * TAU + s),
        Z * np.exp(-beta * s) * (2 + math.exp(-2 * beta * TAU) - 2 * beta * s),
        rtol=1e-11, atol=1e-12 * Z)


def test_saint_venant_on_a_free_rod_leaves_at_the_reflection():
    """On a free rod the reflection is a tension wave: the mass leaves at 2L/c exactly, at
    its speed then, v0 exp(-2 Z tau / m)."""
    m = 0.02
    res = run(R.Top(kind="mass", mass=m, velocity=1.0), R.Foot(kind="free"), 6 * TAU)
    t_sep, _ = first(res, "separation")
    assert t_sep == pytest.approx(2 * TAU, rel=1e-12)
    v_after = R.evaluate(res.top_pieces, "V", [3 * TAU, 5 * TAU])
    np.testing.assert_allclose(v_after, math.exp(-2 * Z * TAU / m), rtol=1e-12)


@pytest.mark.parametrize("nodes,bound", [(8, 1e-4), (12, 1e-8), (16, 1e-12), (32, 1e-14)])
def test_pieces_converge_geometrically_with_their_nodes(nodes, bound):
    """The only discretisation is the Chebyshev interpolant of each piece: without halving
    (``resolve`` infinite) Saint-Venant's force is reached geometrically in the nodes, to
    rounding at 32; with the default halving, already with 12."""
    m = 0.005
    ts = np.linspace(0.0, 2 * TAU, 41)[:-1]

    def err(**kw):
        res = run(R.Top(kind="mass", mass=m, velocity=1.0), R.Foot(kind="wall"), 2 * TAU,
                  nodes=nodes, **kw)
        return np.abs(R.evaluate(res.top_pieces, "N", ts) - Z * np.exp(-Z * ts / m)).max() / Z

    fixed = err(resolve=math.inf)
    assert fixed < bound
    if nodes < 32:
        assert fixed > bound / 1e3          # the error is the interpolant's, not rounding
    if nodes >= 12:
        assert err() < 1e-12


# the independent reference: a lumped chain of n masses and springs (velocity Verlet)


def chain(m, kc, foot, n_el, t_out):
    """The mass's velocity at ``t_out``: rod as ``n_el`` lumped elements; the mass in direct
    contact (one body with the first node while the first element is compressed, unilateral)
    or behind a unilateral spring ``kc``; the foot on a unilateral wall or free."""
    rod = STEEL
    dx = rod.length / n_el
    k = rod.youngs_modulus * rod.area / dx
    mi = np.full(n_el + 1, rod.density * rod.area * dx)
    mi[0] /= 2
    mi[-1] /= 2
    direct = math.isinf(kc)
    dt = 0.25 * dx / rod.wave_speed if direct else min(0.25 * dx / rod.wave_speed,
                                                       0.05 * math.sqrt(m / kc))
    u, v = np.zeros(n_el + 1), np.zeros(n_el + 1)
    x_m, v_m, merged, held = 0.0, 1.0, direct, foot == "wall"
    if merged:
        v[0] = v_m

    def accel():
        s = k * (u[:-1] - u[1:])
        f = np.zeros_like(u)
        f[:-1] -= s
        f[1:] += s
        fc = 0.0 if direct else max(kc * (x_m - u[0]), 0.0)
        f[0] += fc
        acc = f / mi
        if merged:
            acc[0] = f[0] / (mi[0] + m)
        if held:
            acc[-1] = 0.0
        return acc, -fc / m, s[0], s[-1]

    out, j, t = [], 0, 0.0
    acc, am, s0, s1 = accel()
    while j < len(t_out):
        v += 0.5 * dt * acc
        v_m = v[0] if merged else v_m + 0.5 * dt * am
        u += dt * v
        x_m = u[0] if merged else x_m + dt * v_m
        acc, am, s0, s1 = accel()
        v += 0.5 * dt * acc
        v_m = v[0] if merged else v_m + 0.5 * dt * am
        if merged and s0 < 0:
            merged = False
        if held and s1 < 0:
            held = False
        t += dt
        while j < len(t_out) and t >= t_out[j]:
            out.append(v_m)
            j += 1
    return np.array(out)


@pytest.mark.parametrize("m,kc,t_end,bound", [
    (0.1, math.inf, 6.4, 1.5e-3),   # a heavy mass in direct contact: 3 round trips pressed
    (0.005, 1e8, 12.0, 4e-4),       # the block behind a contact spring, 6 round trips
])
def test_against_a_lumped_chain_over_round_trips(m, kc, t_end, bound):
    """The mass's velocity against the chain of 1000 and 2000 elements: the chain converges
    to the rod solver (first order in the element length)."""
    res = run(R.Top(kind="mass", mass=m, velocity=1.0, contact_stiffness=kc),
              R.Foot(kind="wall"), t_end * TAU)
    ts = np.linspace(0.0, t_end * TAU, 65)[1:-1]
    exact = R.evaluate(res.top_pieces, "V", ts)
    errs = [np.abs(chain(m, kc, "wall", n, ts) - exact).max() for n in (1000, 2000)]
    assert errs[1] < bound
    assert errs[1] < 0.8 * errs[0]


# --- 3. a rectangular wave on a linear spring (M42) --------------------------------------------


@pytest.mark.parametrize("k,dur", [(3.56e7, 30e-6), (3.56e8, 10e-6), (1e7, 60e-6)])
def test_rectangular_wave_on_a_spring(k, dur):
    f_i = 500.0
    res = run(R.Top(kind="incident", history=R.rectangular(f_i, dur)),
              R.Foot(kind="spring", stiffness=k), TAU + dur + 3 * TAU)
    s = np.linspace(0.0, dur, 61)[:-1]
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", TAU + s),
                               2 * f_i * (1 - np.exp(-k * s / Z)), rtol=1e-12, atol=1e-12 * f_i)
    # the energy in the spring at the end of the wave, F(T)^2 / 2k, and the work done on it
    f_t = 2 * f_i * (1 - math.exp(-k * dur / Z))
    n_end = R.evaluate(res.foot_pieces, "N", [TAU + dur * (1 - 1e-12)])[0]
    assert n_end ** 2 / (2 * k) == pytest.approx(f_t ** 2 / (2 * k), rel=1e-10)
    # after the wave the spring unloads into the rod: N = F(T) exp(-k s / Z)
    s2 = np.linspace(0.0, 2 * TAU, 11)
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", TAU + dur + s2),
                               f_t * np.exp(-k * s2 / Z), rtol=1e-11, atol=1e-12 * f_i)


def test_wave_work_on_the_spring_is_its_energy():
    """The work the waves do on the spring, (f^2 - g^2)/Z integrated, is its N^2/2k at every
    transit time (and the incident energy F_i^2 T / Z went into the spring or back up)."""
    f_i, k, dur = 500.0, 3.56e7, 3 * TAU
    res = run(R.Top(kind="incident", history=R.rectangular(f_i, dur)),
              R.Foot(kind="spring", stiffness=k), 6 * TAU)
    np.testing.assert_allclose(res.ledger["foot_work"], res.ledger["foot_elastic_energy"],
                               rtol=1e-11, atol=1e-14 * f_i ** 2 * dur / Z)


# --- 4. a rectangular wave on the bilinear rock (Lundberg, M43) --------------------------------


@pytest.mark.parametrize("kappa", [0.3, 1.26, 3.0])
def test_lundberg_efficiency_and_penetration(kappa):
    f_i = 800.0
    dur = kappa * Z / K1
    res = run(R.Top(kind="incident", history=R.rectangular(f_i, dur)),
              R.Foot(kind="rock", k1=K1, k2=K2, threshold=0.0, removal=False),
              TAU + dur + 3 * TAU)
    eta = (1 - K1 / K2) * 2 * (1 - math.exp(-kappa)) ** 2 / kappa
    f_max = 2 * f_i * (1 - math.exp(-kappa))
    t_un, n_un = first(res, "unload")
    assert t_un == pytest.approx(TAU + dur, rel=1e-12)
    assert n_un == pytest.approx(f_max, rel=1e-12)
    w_in = f_i ** 2 * dur / Z
    assert res.ledger["dissipation"][-1] / w_in == pytest.approx(eta, rel=1e-12)
    # the permanent penetration F_max (1/k1 - 1/k2): the foot sinks back to it on the k2 line
    d_r = f_max * (1 / K1 - 1 / K2)
    w_end = R.evaluate(res.foot_pieces, "w", [res.t_win[-1]])[0]
    n_end = R.evaluate(res.foot_pieces, "N", [res.t_win[-1]])[0]
    assert w_end - n_end / K2 == pytest.approx(d_r, rel=1e-11)
    # the rock's work is what it dissipated plus what it still holds elastically
    led = res.ledger
    np.testing.assert_allclose(led["foot_work"][-1],
                               led["dissipation"][-1] + led["foot_elastic_energy"][-1],
                               rtol=1e-11)


def test_lundberg_optimum():
    """Largest efficiency 0.815 at kappa = 1.26 for k2 -> inf (model.md 5.3)."""
    kap = np.linspace(0.5, 2.5, 2001)
    eta = 2 * (1 - np.exp(-kap)) ** 2 / kap
    assert eta.max() == pytest.approx(0.815, abs=5e-4)
    assert kap[eta.argmax()] == pytest.approx(1.26, abs=5e-3)


# --- 5. the rigid limit: a stiff rod on the threshold law --------------------------------------


def rigid_blow(v, f_c, mass):
    """A rigid stem at v on the threshold law: (F_max, contact time, rebound speed, d_r), the
    one-blow closed form of tests/test_rock_law.py with the branches' harmonic times."""
    w1, w2 = math.sqrt(K1 / mass), math.sqrt(K2 / mass)
    e0, d_c = 0.5 * mass * v * v, f_c / K2
    if e0 <= f_c * f_c / (2 * K2):
        return math.sqrt(2 * e0 * K2), math.pi / w2, v, 0.0
    big_d = (-f_c + math.sqrt(f_c * f_c + 2 * K1 * (e0 - f_c * f_c / (2 * K2)))) / K1
    f_max = f_c + K1 * big_d
    t_elastic = math.asin(w2 * d_c / v) / w2              # virgin elastic, to d_c
    v_c = math.sqrt(v * v - (w2 * d_c) ** 2)
    t_crush = math.atan2(v_c / w1, f_c / K1) / w1         # to the turning point on k1
    return (f_max, t_elastic + t_crush + math.pi / (2 * w2), f_max / math.sqrt(K2 * mass),
            d_c + big_d - f_max / K2)


def stiff_blow(v, f_c, factor):
    rod = R.Rod(STEEL.length, STEEL.area, STEEL.density, STEEL.youngs_modulus * factor)
    res = run(R.Top(kind="free"), R.Foot(kind="rock", k1=K1, k2=K2, threshold=f_c), 60e-6,
              rod=rod, rod_velocity=v)
    t_rel, _ = first(res, "release")
    peaks = [val for k, val in zip(res.event_kind, res.event_value) if k == "unload"]
    ts = np.linspace(0.0, t_rel, 2001)
    peak = max(peaks + [float(np.nanmax(R.evaluate(res.foot_pieces, "N", ts)))])
    rebound = -res.ledger["rod_momentum"][-1] / rod.mass
    return peak, t_rel, rebound, res.counters["advance"]


BLOWS = [(0.8, 0.0), (0.8, 1500.0), (0.8, 3000.0), (0.3, 3000.0)]


@pytest.mark.parametrize("v,f_c", BLOWS)
def test_rigid_limit(v, f_c):
    """E raised 1000-fold (mass kept): peak force, contact time and rebound within 1 % of the
    rigid stem; the differences are the rod's compliance, first order in k2 L / (E A) (they
    shrink 100-fold from E x 100 to E x 10^4).  At E x 100 the contact time of an elastic blow
    is longer by about k2 L / (6 E A) = 1.03 % (the rod on the spring rings slower), which is
    why the factor is 1000 (docs/model.md 5.7)."""
    rigid = np.array(rigid_blow(v, f_c, STEEL.mass)[:3])
    err = {fac: np.abs(np.array(stiff_blow(v, f_c, fac)[:3]) / rigid - 1)
           for fac in (100.0, 1000.0, 1e4)}
    assert err[1000.0].max() < 0.01
    assert err[1e4].max() < 1e-3
    assert err[100.0][0] < 0.01                       # the peak force already at E x 100
    big = err[100.0] > 1e-3
    np.testing.assert_array_less(err[1e4][big], err[100.0][big] / 30)
    if f_c >= 3000.0:
        # below the threshold the blow is elastic: its contact lasts half a period of the
        # rod's fundamental on the rock's spring (beta L tan(beta L) = k2 L / E A), longer
        # than the rigid stem's by 1.03 % at E x 100, which is why the "1 % at x100"
        # is missed (by 0.04 %); measured 1.043 %, the higher modes' share making the rest
        for fac in (100.0, 1000.0):
            r = K2 * STEEL.length / (STEEL.youngs_modulus * fac * STEEL.area)
            x = brentq(lambda x, r=r: x * math.tan(x) - r, 1e-9, 1.5)
            assert err[fac][1] == pytest.approx(math.sqrt(r) / x - 1, rel=0.02)
        assert err[100.0][1] > 0.01


# --- 6. energy with elastic ends ----------------------------------------------------------------


ENERGY_CASES = {
    "free rod on a wall, bouncing back": (R.Top(kind="free"), R.Foot(kind="wall"), 1.0),
    "heavy mass, wall": (R.Top(kind="mass", mass=0.1, velocity=1.0), R.Foot(kind="wall"), 0.0),
    "block, spring": (R.Top(kind="mass", mass=0.005, velocity=1.0),
                      R.Foot(kind="spring", stiffness=3.56e8), 0.0),
    "block behind a contact spring, spring": (
        R.Top(kind="mass", mass=0.005, velocity=1.0, contact_stiffness=1e8),
        R.Foot(kind="spring", stiffness=3.56e8), 0.0),
    "heavy mass behind a contact spring, free": (
        R.Top(kind="mass", mass=0.05, velocity=1.0, contact_stiffness=3e8), R.Foot(kind="free"),
        0.0),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_energy_is_kept_over_many_round_trips(case):
    """Kinetic and strain energy of the rod (M66), the mass's kinetic energy, the contact
    spring's and the foot spring's, over 100 round trips: constant to rounding, which adds up
    to about 1e-14 of the energy per transit (docs/model.md 5.7)."""
    top, foot, v_rod = ENERGY_CASES[case]
    n_transits = 200
    res = run(top, foot, n_transits * TAU, rod_velocity=v_rod)
    e = res.ledger["total_energy"]
    assert np.abs(e - e[0]).max() < 2e-14 * n_transits * e[0]
    # the foot spring's work is its elastic energy
    np.testing.assert_allclose(res.ledger["foot_work"], res.ledger["foot_elastic_energy"],
                               rtol=0, atol=2e-14 * n_transits * e[0])
