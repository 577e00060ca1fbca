"""The rod's foot with a dashpot beside its spring or rock law (docs/model.md (M68)): the
radiation of waves into the rock. Against closed forms (a rectangular wave on spring and
dashpot; the block's first pulse through them), the reflection coefficient of the dashpot, the
foot's own energy balance (the work the waves do on it = its spring's energy + the rock's
dissipation + what the dashpot took), and Lysmer's coefficient as written."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ultradrill_cli import contact
from ultradrill_cli import rod as R
from ultradrill_cli.jit import compiling

STEEL = R.Rod(length=0.1, area=math.pi * 3e-3 ** 2, density=7850.0, youngs_modulus=2.0e11)
Z, TAU = STEEL.impedance, STEEL.transit_time
K1, K2, FC = 4.0e7, 3.5e8, 3934.0


def run(top, foot, duration, rod=STEEL, **kw):
    res = R.solve(R.RodParams(rod, top, foot, duration=duration, **kw))
    assert res.status == 0, res.message
    return res


def foot_balance(res):
    led = res.ledger
    return led["foot_work"] - (led["foot_elastic_energy"] + led["dissipation"] + led["radiated"])


@pytest.mark.parametrize("c", [315.0, 1120.0, 5000.0])
def test_rectangular_wave_on_spring_and_dashpot(c):
    """(M68) under d = F_i for T: the spring's force N_e = 2 F_i (1 - e^(-k s/(Z+c))), the
    contact force N = N_e + c (2 F_i - N_e)/(Z + c), the dashpot's work
    c (2 F_i/(Z+c))^2 (Z+c)/(2k) (1 - e^(-2kT/(Z+c)))."""
    f_i, k, dur = 500.0, 3.56e7, 2 * TAU
    res = run(R.Top(kind="incident", history=R.rectangular(f_i, dur)),
              R.Foot(kind="spring", stiffness=k, damping=c), TAU + dur)
    s = np.linspace(0.0, dur, 61)[1:-1]
    ne = 2 * f_i * (1 - np.exp(-k * s / (Z + c)))
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", TAU + s),
                               ne + c * (2 * f_i - ne) / (Z + c), rtol=1e-12, atol=1e-12 * f_i)
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "w", TAU + s), ne / k,
                               rtol=1e-12, atol=1e-12 * f_i / k)
    # the first reflection: g = N - d = F_i (c - Z)/(c + Z) as the wave arrives (1e-9 tau
    # later the spring has taken 2 k tau 1e-9 / (Z + c) of it)
    n0 = R.evaluate(res.foot_pieces, "N", [TAU * (1 + 1e-9)])[0]
    assert n0 - f_i == pytest.approx(f_i * (c - Z) / (c + Z), abs=1e-6 * f_i)
    radiated = (c * (2 * f_i / (Z + c)) ** 2 * (Z + c) / (2 * k)
                * (1 - math.exp(-2 * k * dur / (Z + c))))
    i = np.searchsorted(res.t_win, TAU + dur - 1e-12 * TAU)
    assert res.ledger["radiated"][i] == pytest.approx(radiated, rel=1e-11)
    assert abs(foot_balance(res)).max() <= 1e-11 * f_i ** 2 * dur / Z


def test_a_dashpot_alone_absorbs_a_matched_wave():
    """c = Z (a stiffness too small to matter over the wave): the foot is a matched end and
    reflects nothing; all of the wave's energy F_i^2 T / Z goes into the dashpot."""
    f_i, dur = 400.0, 1.5 * TAU
    res = run(R.Top(kind="incident", history=R.rectangular(f_i, dur)),
              R.Foot(kind="spring", stiffness=1e-3, damping=Z), TAU + dur + 2 * TAU)
    s = np.linspace(0.0, dur, 31)[1:-1]
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", TAU + s), f_i, rtol=1e-9)
    assert res.ledger["radiated"][-1] == pytest.approx(f_i ** 2 * dur / Z, rel=1e-9)
    assert res.ledger["rod_energy"][-1] == pytest.approx(0.0, abs=1e-9 * f_i ** 2 * dur / Z)


@pytest.mark.parametrize("c", [91.0, 315.0])
def test_first_pulse_of_the_block_through_rock_and_dashpot(c):
    """(M67) with the dashpot: the block's pulse d = Z v e^(-a s) on k2 and c gives
    N_e = 2 Z v b/(b - a) (e^(-a s) - e^(-b s)) with b = k2/(Z + c), and N = N_e + c w'."""
    m, v = 0.005, 1.0
    res = run(R.Top(kind="mass", mass=m, velocity=v),
              R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, damping=c), 3 * TAU)
    a, b = Z / m, K2 / (Z + c)
    s = np.linspace(0.0, 2 * TAU, 81)[1:-1]
    d = Z * v * np.exp(-a * s)
    ne = 2 * Z * v * b / (b - a) * (np.exp(-a * s) - np.exp(-b * s))
    np.testing.assert_allclose(R.evaluate(res.foot_pieces, "N", TAU + s),
                               ne + c * (2 * d - ne) / (Z + c), rtol=1e-9, atol=1e-9 * Z * v)


@pytest.mark.parametrize("removal", [True, False])
def test_the_foot_balance_holds_through_crushing_and_releases(removal):
    """A hard blow on the threshold law with the dashpot: crushing, unloading, releases (the
    spring relaxing through the dashpot), later contacts; the foot's balance and the total
    energy hold at every transit time."""
    m, v = 0.005, 6.0
    res = run(R.Top(kind="mass", mass=m, velocity=v),
              R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=removal, damping=315.0),
              60 * TAU)
    kinds = list(res.event_kind)
    assert "crush" in kinds and "unload" in kinds and "release" in kinds
    e_in = 0.5 * m * v * v
    assert res.ledger["dissipation"][-1] > 0 and res.ledger["radiated"][-1] > 0
    assert abs(foot_balance(res)).max() <= 1e-10 * e_in
    drift = res.ledger["total_energy"] - res.ledger["total_energy"][0]
    assert abs(drift).max() <= 1e-10 * e_in


def test_the_dashpot_quiets_the_ringing_stem():
    """The block strikes the stem held on the rock's elastic line (a bilateral spring k2: the
    stem pressed on the rock): without the dashpot the energy left in the stem and the spring
    stays for ever; with Lysmer's 315 N s/m it falls, only while the foot moves, to below 1e-3
    of the block's energy within 300 transits (6 ms, about one stem impact's interval)."""
    m, v = 0.005, 2.0
    e_in = 0.5 * m * v * v
    left = {}
    for c in (0.0, 315.0):
        res = run(R.Top(kind="mass", mass=m, velocity=v),
                  R.Foot(kind="spring", stiffness=K2, damping=c), 300 * TAU)
        led = res.ledger
        left[c] = (led["rod_energy"] + led["foot_elastic_energy"]) / e_in
        assert abs(foot_balance(res)).max() <= 1e-11 * e_in
        gone = res.t_win > res.event_t[list(res.event_kind).index("separation")] + TAU
    np.testing.assert_allclose(left[0.0][gone], left[0.0][-1], rtol=1e-11)
    assert left[0.0][-1] > 0.3
    assert np.all(np.diff(left[315.0][gone]) <= 1e-15) and left[315.0][-1] < 1e-3


@pytest.mark.skipif(not compiling(), reason="numba missing or disabled")
def test_compiled_and_uncompiled_agree_with_the_dashpot():
    args = (STEEL, R.Top(kind="mass", mass=0.005, velocity=4.0),
            R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, damping=315.0))
    a = R.solve(R.RodParams(*args, duration=12 * TAU, kernel="python"))
    b = R.solve(R.RodParams(*args, duration=12 * TAU, kernel="numba"))
    assert list(a.event_kind) == list(b.event_kind)
    np.testing.assert_allclose(b.event_t, a.event_t, rtol=0, atol=1e-12 * TAU)
    for key in ("radiated", "dissipation", "foot_work", "rod_energy"):
        np.testing.assert_allclose(b.ledger[key], a.ledger[key], rtol=1e-12, atol=1e-18)


def test_lysmer_coefficient_as_written():
    """Lysmer's analog (docs/model.md (M68)): c = 3.4 a^2 sqrt(G rho)/(1 - nu), G = E/2(1+nu);
    granite of the library under the prototype's 6 mm stem: 315 N s/m."""
    a, e, nu, rho = 3e-3, 5.5e10, 0.27, 2600.0
    g = e / (2 * (1 + nu))
    assert contact.radiation_damping(a, e, nu, rho) == pytest.approx(
        3.4 * a * a * math.sqrt(g * rho) / (1 - nu), rel=1e-15)
    assert contact.radiation_damping(a, e, nu, rho) == pytest.approx(315.0, abs=1.0)


def test_bad_damping_is_refused():
    with pytest.raises(ValueError, match="damping"):
        R.solve(R.RodParams(STEEL, R.Top(kind="free"), R.Foot(kind="wall", damping=10.0),
                            rod_velocity=1.0, duration=TAU))
    with pytest.raises(ValueError, match="damping"):
        R.solve(R.RodParams(STEEL, R.Top(kind="free"),
                            R.Foot(kind="spring", stiffness=1e6, damping=-1.0),
                            rod_velocity=1.0, duration=TAU))


def test_a_foot_that_lands_again_before_the_rock_has_relaxed():
    """A soft rock with a strong dashpot (relaxation time c/k2 = 0.86 ms): after a release its
    surface is still coming back when the foot lands again (tens of microseconds later), so the
    contact starts on a spring that holds part of its force, and only the part that relaxed
    was radiated. The foot's balance and the total energy hold (the block behind a contact
    spring, 50 N pressing on the top)."""
    k2, c = 3.5e6, 3000.0
    top = R.Top(kind="mass", mass=0.02, velocity=1.0, contact_stiffness=1e8, force=50.0)
    foot = R.Foot(kind="rock", k1=k2, k2=k2, threshold=0.0, removal=False, damping=c)
    res = run(top, foot, 200 * TAU)
    ev = list(zip(res.event_t, res.event_where, res.event_kind))
    releases = [t for t, w, k in ev if w == "foot" and k == "release"]
    landings = [t for t, w, k in ev if w == "foot" and k in ("contact", "retouch")]
    soon = [min(t for t in landings if t > r) - r for r in releases if any(t > r for t in landings)]
    assert soon and max(soon) < 0.1 * c / k2              # the spring had not relaxed
    # a rock with no threshold: every such landing goes on with its blow (a retouch)
    assert "retouch" in [k for _, w, k in ev if w == "foot"]
    e0 = res.ledger["total_energy"][0]
    assert abs(foot_balance(res)).max() <= 1e-12 * e0
    assert np.max(np.abs(res.ledger["total_energy"] - e0)) <= 1e-11 * e0


def lift_blow(cells=None):
    """A soft rock (sandstone's law in the elastic stem's chain: k2 = 1.8e7 N/m, F_c = 114 N)
    radiating through a dashpot of 150 N s/m, struck at 6 m/s: the foot leaves the rock at
    1-2 m/s, its spring holding ``c v`` (above F_c), and the stem's ringing brings it back
    within a microsecond, before the rock has sprung back."""
    top = R.Top(kind="mass", mass=0.005, velocity=6.0, force=6.0, gravity=0.0)
    foot = R.Foot(kind="rock", k1=1.77e7, k2=1.775e7, threshold=114.0, removal=True,
                  damping=150.0)
    return R.RodParams(STEEL, top, foot, preload=6.0, duration=80 * TAU)


def test_a_lift_inside_a_blow_is_a_retouch_not_a_new_blow():
    """The foot released and back on the rock while its spring still holds more than F_c: the
    cleared surface would be virgin rock above its crushing line.  The release is undone (a
    retouch): the surface, the episode and its peak are those before it, the spring's force
    is continuous, and the blow goes on to one final release that removes its crushed depth
    once.  The foot's balance and the total energy close (the exact rod solver)."""
    res = R.solve(lift_blow())
    assert res.status == 0, res.message
    rows = res.event_rows[res.event_rows[:, R.V_WHERE] == R.WHERE_FOOT]
    kinds = [R.EVENT_NAMES[int(k)] for k in rows[:, R.V_KIND]]
    i = kinds.index("retouch")
    assert kinds[i - 1] == "release" and kinds[-1] == "release" and "contact" not in kinds
    # the release before it cleared the crater; the retouch takes it back, peak and all
    assert rows[i - 1, R.V_SURFACE] > rows[i - 2, R.V_SURFACE]
    assert rows[i, R.V_SURFACE] == rows[i - 2, R.V_SURFACE]
    assert rows[i, R.V_PEAK] == rows[i - 1, R.V_PEAK] > 0.0
    assert rows[i, R.V_PHASE] == R.PH_K2
    # one removal for the blow: the advance is the final release's surface
    assert res.counters["advance"] == pytest.approx(rows[-1, R.V_SURFACE], rel=1e-12)
    e0 = res.ledger["total_energy"][0]
    assert abs(foot_balance(res)).max() <= 1e-11 * e0
    assert np.max(np.abs(res.ledger["total_energy"] - e0)) <= 1e-10 * e0


def test_a_retouch_restores_the_rock_and_keeps_the_spring_continuous():
    """_foot_event on its own: an episode on the unloading line, released (the removal clears
    its crushed depth, the spring's energy booked to the dashpot), the surface relaxed part of
    the way back; touched again with the spring above F_c it is a retouch, the rock's state
    before the release is back and the spring holds what it held relaxed (its energy taken
    back from the dashpot's); with the spring below F_c it is a new contact on virgin rock."""
    k1, k2, fc, c = 1.0e7, 2.0e7, 100.0, 150.0
    foot = R.Foot(kind="rock", k1=k1, k2=k2, threshold=fc, removal=True, damping=c)
    ep = R._end_params(None, foot)
    for held, expect in ((300.0, R.EV_RETOUCH), (60.0, R.EV_CONTACT)):
        st = np.zeros(R.S_SIZE)
        d_max = 50e-6
        st[R.S_PHASE], st[R.S_SURFACE], st[R.S_DMAX] = R.PH_K2, 1e-3, d_max
        st[R.S_DR] = R.permanent_penetration(d_max, k1, k2, fc)
        st[R.S_COMMITTED], st[R.S_ADVANCE], st[R.S_PEAK] = 1e-4, 2e-5, 700.0
        st[R.S_W] = st[R.S_SURFACE] + st[R.S_DR] + 400.0 / k2       # the spring: 400 N
        before = st.copy()
        assert R._foot_event(ep, st, R.EV_RELEASE, 0.0) == R.EV_RELEASE
        assert st[R.S_SURFACE] == before[R.S_SURFACE] + before[R.S_DR] and st[R.S_DMAX] == 0
        st[R.S_W] = st[R.S_SURFACE] + held / k2             # relaxed to `held`, touched
        w = st[R.S_W]
        total = R._foot_elastic_energy(foot, st) + R._dissipation(foot, st) + st[R.S_RADIATED]
        assert R._foot_event(ep, st, R.EV_CONTACT, 1e-6) == expect
        after = R._foot_elastic_energy(foot, st) + R._dissipation(foot, st) + st[R.S_RADIATED]
        assert after == pytest.approx(total, rel=1e-12) and st[R.S_W] == w
        if expect == R.EV_RETOUCH:
            for k in (R.S_SURFACE, R.S_DMAX, R.S_DR, R.S_COMMITTED, R.S_ADVANCE, R.S_PEAK):
                assert st[k] == before[k], k
            assert st[R.S_PHASE] == R.PH_K2
            assert k2 * (st[R.S_W] - st[R.S_SURFACE] - st[R.S_DR]) == pytest.approx(held)
        else:
            assert st[R.S_DMAX] == 0.0 and st[R.S_PEAK] == 0.0 and st[R.S_PHASE] == R.PH_K2


def test_a_blow_with_a_lift_ends_at_its_final_release():
    """``rod.block_blow`` on a soft rock radiating strongly: the foot lifts, is back before the
    rock has sprung back (a retouch) and leaves for good later.  The blow's contact time runs
    to that final release (the retouch undid the first), and the run is not cut while the
    foot is back on the rock."""
    blow = R.block_blow(STEEL, 0.005, 10.0, 1.77e7, 1.775e7, threshold=114.0, damping=600.0)
    res = R.solve(R.RodParams(
        STEEL, R.Top(kind="mass", mass=0.005, velocity=10.0),
        R.Foot(kind="rock", k1=1.77e7, k2=1.775e7, threshold=114.0, removal=True,
               damping=600.0), duration=blow.duration_s))
    foot = [(k, t) for w, k, t in zip(res.event_where, res.event_kind, res.event_t)
            if w == "foot"]
    kinds = [k for k, _ in foot]
    assert "retouch" in kinds and kinds[kinds.index("retouch") - 1] == "release"
    final = next(t for i, (k, t) in enumerate(foot) if k == "release"
                 and not (i + 1 < len(foot) and foot[i + 1][0] == "retouch"))
    assert blow.contact_time_s == pytest.approx(final - TAU, rel=1e-12)
    first = next(t for k, t in foot if k == "release")
    assert final - first > 0.1 * TAU            # the lift was not the blow's end
    assert blow.rock_contacts == 1 + kinds.count("contact")
