"""The rod's top as the free mass's stage (docs/model.md 5.7, wiring step 4): the block in
flight under gravity, landing on the stem's top, and a still horn above it that returns it
with Newton's restitution. Against closed forms (the free fall's landing, Saint-Venant's
pulse with gravity, the horn's bounce) and the energy of hundreds of events."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from ultradrill_cli import rod as R
from ultradrill_cli.jit import compiling

STEEL = R.Rod(length=0.1, area=math.pi * 3e-3 ** 2, density=7850.0, youngs_modulus=2.0e11)
Z, TAU = STEEL.impedance, STEEL.transit_time
M = 0.005


def run(top, foot, duration, **kw):
    res = R.solve(R.RodParams(STEEL, top, foot, duration=duration, **kw))
    assert res.status == 0, res.message
    return res


def first(res, kind):
    i = list(res.event_kind).index(kind)
    return res.event_t[i], res.event_value[i]


@pytest.mark.parametrize("v0, gap, g", [(0.5, 5e-6, 2e3), (0.0, 2e-6, 1e4), (-0.1, 1e-6, 5e4)])
def test_the_falling_block_lands_at_the_closed_form_time_and_speed(v0, gap, g):
    """Released gap above the resting top at v0 (down +) under g: it lands at
    v_c = sqrt(v0^2 + 2 g gap) after (v_c - v0)/g; then, in direct contact and until the foot's
    reflection returns, N = m g + (Z v_c - m g) exp(-Z s / m) (Saint-Venant with gravity)."""
    res = run(R.Top(kind="mass", mass=M, velocity=v0, gap=gap, gravity=g),
              R.Foot(kind="wall"), 4 * TAU)
    v_c = math.sqrt(v0 * v0 + 2 * g * gap)
    t_c, _ = first(res, "contact")
    assert t_c == pytest.approx((v_c - v0) / g, rel=1e-12)
    s = np.linspace(0.0, 2 * TAU, 41)[1:-1]
    np.testing.assert_allclose(R.evaluate(res.top_pieces, "N", t_c + s),
                               M * g + (Z * v_c - M * g) * np.exp(-Z * s / M),
                               rtol=1e-10, atol=1e-12 * Z * v_c)


@pytest.mark.parametrize("alpha1", [1.0, 0.6])
def test_the_still_horn_returns_the_block_with_its_restitution(alpha1):
    """Thrown up at v0 from 1 um above the top towards a horn d above it, under g: it meets the
    horn after t_h = (v0 - sqrt(v0^2 - 2 g d))/g at v_h = v0 - g t_h, and leaves it at
    alpha1 v_h down (eq. 11 with the horn at rest)."""
    v0, d, g = 0.5, 3e-6, 2e3
    res = run(R.Top(kind="mass", mass=M, velocity=-v0, gap=1e-6, gravity=g, horn_gap=d,
                    restitution=alpha1), R.Foot(kind="wall"), 2 * TAU)
    t_h = (v0 - math.sqrt(v0 * v0 - 2 * g * d)) / g
    v_h = v0 - g * t_h
    t, _ = first(res, "horn")
    assert t == pytest.approx(t_h, rel=1e-12)
    after = R.evaluate(res.top_pieces, "V", [t * (1 + 1e-9)])[0]
    assert after == pytest.approx(alpha1 * v_h, rel=1e-6)


@pytest.mark.parametrize("alpha1", [1.0, 0.6])
def test_energy_over_hundreds_of_events_between_a_still_horn_and_the_stem(alpha1):
    """The block bounces between a still horn and the stem's top (behind a contact spring,
    1e8 N/m), the stem held on the rock's elastic line (a bilateral spring k2): hundreds of
    landings, separations and horn impacts in 600 transits. The block's kinetic and potential
    energy, the stem's waves, the springs and the horn's restitution losses add up to the
    initial energy at every transit time."""
    top = R.Top(kind="mass", mass=M, velocity=0.5, gap=5e-6, gravity=2e3, horn_gap=10e-6,
                restitution=alpha1, contact_stiffness=1e8)
    res = run(top, R.Foot(kind="spring", stiffness=3.5e8), 600 * TAU, max_pieces=10 ** 7)
    kinds = Counter(res.event_kind)
    assert kinds["contact"] >= 50 and kinds["separation"] >= 50 and kinds["horn"] >= 3
    if alpha1 == 1.0:
        assert len(res.event_t) >= 200
    led = res.ledger
    e0 = 0.5 * M * 0.5 ** 2 + M * 2e3 * 5e-6            # from the top's level: -m g X, X = -gap
    assert led["total_energy"][0] == pytest.approx(e0, rel=1e-15)
    assert np.max(np.abs(led["total_energy"] - e0)) <= 1e-11 * e0


@pytest.mark.skipif(not compiling(), reason="numba missing or disabled")
def test_compiled_and_uncompiled_agree_with_gravity_and_a_horn():
    args = (STEEL, R.Top(kind="mass", mass=M, velocity=0.5, gap=5e-6, gravity=2e3,
                         horn_gap=10e-6, restitution=0.8, contact_stiffness=1e8),
            R.Foot(kind="spring", stiffness=3.5e8))
    a = R.solve(R.RodParams(*args, duration=40 * TAU, kernel="python"))
    b = R.solve(R.RodParams(*args, duration=40 * TAU, kernel="numba"))
    assert list(a.event_kind) == list(b.event_kind) and len(a.event_t) >= 10
    np.testing.assert_allclose(b.event_t, a.event_t, rtol=0, atol=1e-12 * TAU)
    np.testing.assert_allclose(b.ledger["total_energy"], a.ledger["total_energy"], rtol=1e-12)


def test_bad_block_flight_is_refused():
    foot = R.Foot(kind="wall")
    for top in (R.Top(kind="mass", gap=-1e-6), R.Top(kind="mass", horn_gap=0.0),
                R.Top(kind="mass", restitution=1.5), R.Top(kind="free", gravity=9.81)):
        with pytest.raises(ValueError, match="top:"):
            R.solve(R.RodParams(STEEL, top, foot, rod_velocity=1.0, duration=TAU))


def test_a_force_on_the_top_sends_its_step_and_the_wall_doubles_it():
    """A constant force F0 on the free top from t = 0, the foot on a wall: the top sends
    f = F0 - a, the wall meets the step at tau and holds 2 F0 until 3 tau (the top's
    reflection of it, f = F0 - F0 = 0, arriving then)."""
    f0 = 6.0
    res = run(R.Top(kind="free", force=f0), R.Foot(kind="wall"), 2.9 * TAU)
    s = np.linspace(1.01, 2.89, 30) * TAU
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", s), 2 * f0, rtol=1e-12)
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", [0.5 * TAU]), 0.0, atol=1e-12)


@pytest.mark.parametrize("radiation", [0.0, 315.0])
def test_energy_with_the_stem_pressed_on_the_unilateral_rock(radiation):
    """The block bouncing between a still horn and the top (contact spring 1e8 N/m), the stem
    pressed by 6 N on the unilateral elastic rock (its k2 line, no crushing), with or without
    the foot's radiation (booked as the foot's work): the total energy holds at every
    transit."""
    top = R.Top(kind="mass", mass=M, velocity=0.5, gap=5e-6, gravity=2e3, horn_gap=10e-6,
                restitution=1.0, contact_stiffness=1e8, force=6.0)
    foot = R.Foot(kind="rock", k1=3.5e8, k2=3.5e8, threshold=0.0, removal=False,
                  damping=radiation)
    res = run(top, foot, 300 * TAU, max_pieces=10 ** 7)
    kinds = Counter(res.event_kind)
    assert kinds["contact"] >= 20 and kinds["horn"] >= 2
    led = res.ledger
    e0 = led["total_energy"][0]
    assert np.max(np.abs(led["total_energy"] - e0)) <= 1e-11 * (0.5 * M * 0.5 ** 2)


def test_the_vibrating_horn_keeps_the_block_on_its_period_one_orbit():
    """The bouncing ball on a vibrating table, upside down: gravity pulls the block towards
    the horn (its tip u = A cos(w t + theta)), the stem far away. The period-one orbit has a
    closed form: impacts every T = 2 pi / w at the same phase, the block leaving at
    V = g T / 2 and coming back at -V, so eq. 11 needs the horn's speed
    u' = g T (1 - alpha1) / (2 (1 + alpha1)) there. Started on it, the solver repeats it:
    five impacts at k T, the block leaving at V each time, the horn's work equal to the
    restitution losses (the block's energy the same at every impact)."""
    amp, freq, alpha1, g = 1e-5, 1000.0, 0.8, 500.0
    w, period = 2 * math.pi * freq, 1.0 / freq
    v_leave = g * period / 2
    uh = g * period * (1 - alpha1) / (2 * (1 + alpha1))
    theta = math.pi - math.asin(uh / (amp * w))     # the horn moving away from the rod, cos < 0
    # the block at the horn's face at t = 0, 1 mm above the stem's top: it never gets there
    top = R.Top(kind="mass", mass=M, velocity=v_leave, gap=1e-3, gravity=-g,
                horn_gap=-amp * math.cos(theta), restitution=alpha1, horn_amplitude=amp,
                horn_frequency=freq, horn_phase=theta)
    res = run(top, R.Foot(kind="free"), 5.5 * period)
    horn = res.event_kind == "horn"
    np.testing.assert_allclose(res.event_t[horn], period * np.arange(1, 6), rtol=0,
                               atol=1e-13 * period)
    after = R.evaluate(res.top_pieces, "V", res.event_t[horn] * (1 + 1e-12))
    np.testing.assert_allclose(after, v_leave, rtol=1e-10)
    led = res.ledger
    loss = 0.5 * M * (v_leave + uh) ** 2 * (1 - alpha1 ** 2)       # (V- - u')^2, V- = -V
    assert led["horn_loss"][-1] == pytest.approx(5 * loss, rel=1e-9)
    assert led["horn_work"][-1] == pytest.approx(5 * loss, rel=1e-12)
    e0 = led["total_energy"][0]
    assert np.max(np.abs(led["total_energy"] - e0)) <= 1e-12 * 0.5 * M * v_leave ** 2


@pytest.mark.parametrize("damping", [0.0, 315.0])
def test_a_preloaded_stem_on_the_rock_stays_at_rest(damping):
    """The stem compressed by its preload P, held by the same force on its top, on the rock's
    elastic line: a static state, so the foot holds P and is P / k2 into the rock, the top does
    not move and nothing happens, with or without the foot's radiation."""
    load, k2 = 6.0, 3.5e8
    foot = R.Foot(kind="rock", k1=4e7, k2=k2, threshold=4000.0, damping=damping)
    res = run(R.Top(kind="free", force=load), foot, 20 * TAU, preload=load)
    assert len(res.event_t) == 0
    s = np.linspace(0.0, 20 * TAU, 57)
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", s), load, rtol=1e-14)
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "w", s), load / k2, rtol=1e-14)
    np.testing.assert_allclose(R.evaluate(res.top_pieces, "v", s), 0.0, atol=1e-13 * load / Z)
    led = res.ledger
    assert led["foot_elastic_energy"][-1] == pytest.approx(load ** 2 / (2 * k2), rel=1e-14)
    e0 = led["total_energy"][0]         # the rod's strain energy and the rock's
    assert e0 == pytest.approx(load ** 2 * TAU / (2 * Z) + load ** 2 / (2 * k2), rel=1e-14)
    assert np.max(np.abs(led["total_energy"] - e0)) <= 1e-14 * e0


def test_a_preload_the_top_does_not_hold_is_refused():
    foot = R.Foot(kind="rock", k1=4e7, k2=3.5e8, threshold=4000.0)
    for top, load, f in ((R.Top(kind="free", force=5.0), 6.0, foot),
                         (R.Top(kind="free", force=6.0), 6.0, R.Foot(kind="free")),
                         (R.Top(kind="free", force=5e3), 5e3, foot)):
        with pytest.raises(ValueError, match="preload"):
            R.solve(R.RodParams(STEEL, top, f, duration=TAU, preload=load))


def _jump_pair(top, foot, transits, sample_dt=0.0):
    p = R.RodParams(STEEL, top, foot, duration=transits * TAU, keep_pieces=0.0,
                    sample_dt=sample_dt)
    a, b = R.solve(p), R.solve(R.RodParams(**{**p.__dict__, "jump": False}))
    assert a.status == 0 and b.status == 0
    return a, b


def test_the_free_flight_jump_is_the_stepped_solution():
    """The block leaves the top after its Saint-Venant pulse; the stem, free at its foot and
    pushed by 0.5 N, rings and flies away from it: free at both ends, every later window is
    the last one's waves reflected (docs/model.md 5.7.3, "the jump"). Jumped in closed form,
    the rod's energy, momentum and the block's energy at the end are the stepped solver's to
    1e-11, and the total is the block's initial energy to 1e-14 (the stepped run's rounding
    over 300 windows is 4e-12)."""
    top = R.Top(kind="mass", mass=M, velocity=1.0, gravity=9.8, force=0.5)
    a, b = _jump_pair(top, R.Foot(kind="free"), 300, sample_dt=TAU / 7.3)
    assert a.counters["jumped"] >= 290 and b.counters["jumped"] == 0
    assert a.counters["windows"] == b.counters["windows"]
    for key in ("rod_energy", "rod_momentum", "mass_energy"):
        assert a.ledger[key][-1] == pytest.approx(b.ledger[key][-1], rel=1e-11)
    assert a.ledger["total_energy"][-1] == pytest.approx(0.5 * M * 1.0 ** 2, rel=1e-14)
    # the samples of the jumped windows are the closed form's: the stepped run's, to its own
    # rounding, which grows by about 4e-14 of the scale a transit (1.1e-11 at the end of the
    # 300, the foot's velocity; 1e-13 a transit allowed); the waves' fronts reach
    # the ends at multiples of tau, where the velocities jump, a sample on one taking the side
    # after it in both
    np.testing.assert_array_equal(a.samples["t"], b.samples["t"])
    for key in ("top_w", "top_v", "foot_w", "foot_v", "mass_X", "mass_V"):
        scale = np.max(np.abs(b.samples[key]))
        np.testing.assert_allclose(a.samples[key], b.samples[key], rtol=0,
                                   atol=1e-13 * 300 * scale)


def test_the_jump_stops_before_the_block_lands_again():
    """Thrown up off the ringing stem, the block falls back under g and lands on it again,
    hundreds of times in 400 transits: each jump ends before the next landing, which the
    stepped solver then finds where the stepped run finds it. The two runs agree event by
    event over the first 20 events to 2e-11 of a transit (measured: 2e-14 at the tenth, 4e-12
    at the twentieth: the bouncing block amplifies rounding, 1e-9 at the fortieth), and the
    energy holds to 1e-10."""
    top = R.Top(kind="mass", mass=M, velocity=-0.3, gap=1e-6, gravity=2e3, force=0.5)
    a, b = _jump_pair(top, R.Foot(kind="free"), 400)
    assert a.counters["jumped"] > 50 and len(a.event_t) > 100
    assert list(a.event_kind[:20]) == list(b.event_kind[:20])
    np.testing.assert_allclose(a.event_t[:10], b.event_t[:10], rtol=0, atol=1e-13 * TAU)
    np.testing.assert_allclose(a.event_t[:20], b.event_t[:20], rtol=0, atol=2e-11 * TAU)
    e = a.ledger["total_energy"]
    assert np.max(np.abs(e - e[0])) <= 1e-10 * abs(e[0])


def test_a_block_accumulating_impacts_on_the_ringing_top_stops_as_chatter():
    """Under a strong pull (5e4 m/s^2) the block lands again and again on the free stem's
    ringing top ever faster (Zeno), which nothing sums in the rod's top: the run stops with
    the chatter status (its impacts come closer than the time's resolution: more than 8 at
    one instant; or 4096 in one transit) instead of running until the machine's memory is gone
    (as it did)."""
    top = R.Top(kind="mass", mass=M, velocity=-0.3, gap=1e-6, gravity=5e4, force=0.5)
    res = R.solve(R.RodParams(STEEL, top, R.Foot(kind="free"), duration=400 * TAU,
                              keep_pieces=0.0))
    assert res.status == 2 and "Zeno" in res.message
    assert len(res.event_t) > 1000 and res.event_t[-1] < 400 * TAU
