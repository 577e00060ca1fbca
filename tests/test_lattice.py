"""The elastic stem on the characteristic lattice (docs/model.md 5.7.4): against the exact rod
solver (an independent representation: Chebyshev pieces, window by window) and closed forms;
its convergence with the cells, its energy ledger, the quiet jump's booking, compiled and
uncompiled paths, and ``udrill impact --set simulation.impact.stem_solver=lattice``."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from ultradrill_cli import drilling
from ultradrill_cli import lattice as L
from ultradrill_cli import rod as R
from ultradrill_cli.cli import app
from ultradrill_cli.config import load_config
from ultradrill_cli.jit import compiling

STEEL = R.Rod(length=0.1, area=math.pi * 3e-3 ** 2, density=7850.0, youngs_modulus=2.0e11)
Z, TAU = STEEL.impedance, STEEL.transit_time
K1, K2, FC = 4.0e7, 3.56e8, 3934.0
F0 = 6.0
runner = CliRunner()


def blow(v0=6.0, damping=315.0, threshold=FC, transits=60, gravity=0.0, force=F0, **kw):
    top = R.Top(kind="mass", mass=0.005, velocity=v0, force=force, gravity=gravity)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=threshold, removal=True, damping=damping)
    return R.RodParams(STEEL, top, foot, preload=force, duration=transits * TAU, **kw)


def first(res, where, kind):
    """(time, row) of the first ``where`` event of ``kind``."""
    ev = res.event_rows
    i = np.flatnonzero((ev[:, R.V_WHERE] == where) & (ev[:, R.V_KIND] == kind))[0]
    return ev[i, R.V_T], ev[i]


def figures(res):
    t_sep, sep = first(res, R.WHERE_TOP, R.EV_SEPARATION)
    t_rel, rel = first(res, R.WHERE_FOOT, R.EV_RELEASE)
    return {"separation_s": t_sep, "rebound_m_s": sep[R.V_MASS_V], "release_s": t_rel,
            "peak_n": rel[R.V_PEAK], "advance_m": rel[R.V_SURFACE]}


def _rod_state(down, up, k, n, dt):
    """The rod's state itself at step ``k`` from its records: the down wave at ``x`` sent
    ``x / c`` ago by the top, the up wave ``(L - x) / c`` ago by the foot, at the points and
    weights of two-point Gauss-Legendre between the waves' breakpoints (exact for the
    products of lines): ``(x, weight, f, g)``, ``x`` and the weights as times along the rod."""

    def value(row, t):
        t = min(max(t, 0.0), dt)        # a point within rounding of a step's edge
        j = max(int(np.searchsorted(row[1:1 + 3 * int(row[L.W_N]):3], t, side="right")) - 1, 0)
        s0 = row[1 + 3 * j]
        s1 = row[1 + 3 * (j + 1)] if j + 1 < row[L.W_N] else dt
        return row[2 + 3 * j] + (row[3 + 3 * j] - row[2 + 3 * j]) * (t - s0) / (s1 - s0)

    tau = n * dt
    cuts = {0.0, tau}
    for w, down_wave in ((down, True), (up, False)):
        for i in range(k - n - 1, k + 1):
            row = w[i % (n + 1)]
            for jj in range(int(row[L.W_N])):
                sent = i * dt + row[1 + 3 * jj]
                for t0 in (sent, i * dt + dt):
                    x = k * dt - t0 if down_wave else tau - (k * dt - t0)
                    if 0.0 < x < tau:
                        cuts.add(x)
    cuts = np.array(sorted(cuts))
    a, b = cuts[:-1], cuts[1:]
    half, mid = 0.5 * (b - a), 0.5 * (a + b)
    xi = np.concatenate([mid - half / math.sqrt(3), mid + half / math.sqrt(3)])
    wts = np.concatenate([half, half])
    f, g = np.empty(len(xi)), np.empty(len(xi))
    for q, x in enumerate(xi):
        sent = k * dt - x                          # the down wave there, sent then
        i = int(math.floor(sent / dt))
        f[q] = value(down[i % (n + 1)], sent - i * dt)
        sent = k * dt - (tau - x)                  # the up wave there
        i = int(math.floor(sent / dt))
        g[q] = value(up[i % (n + 1)], sent - i * dt)
    return xi, wts, f, g


def _random_records(rng, n, dt):
    down, up = np.zeros((n + 1, L.W_SIZE)), np.zeros((n + 1, L.W_SIZE))
    for w in (down, up):
        for i in range(n + 1):
            ns = rng.integers(1, 4)
            cuts = np.sort(rng.uniform(0, dt, ns - 1))
            w[i, L.W_N] = ns
            for j in range(ns):
                w[i, 1 + 3 * j] = 0.0 if j == 0 else cuts[j - 1]
                w[i, 2 + 3 * j], w[i, 3 + 3 * j] = rng.normal(50.0, 300.0, 2)
    return down, up


def _brute_vibration(down, up, k, n, dt, n_top, n_foot):
    """``(total, momentum, vibration)`` of the rod's state (:func:`_rod_state`): its energy
    ``int N^2 / 2EA + rho A v^2 / 2``, ``int rho A v`` and the energy of its deviation from
    the rigid motion ``v = P / M`` with the force linear between ``n_top`` and ``n_foot``."""
    xi, wts, f, g = _rod_state(down, up, k, n, dt)
    nn, v = f + g, (f - g) / Z
    c = STEEL.wave_speed
    ea, rho_a, length = Z * c, Z / c, STEEL.length
    dx = wts * c                                   # time along the rod to length
    x = xi * c
    total = np.sum((nn ** 2 / (2 * ea) + 0.5 * rho_a * v ** 2) * dx)
    mom = np.sum(rho_a * v * dx)
    n_qs = n_top + (n_foot - n_top) * x / length
    vib = np.sum(((nn - n_qs) ** 2 / (2 * ea) + 0.5 * rho_a * (v - mom / (rho_a * length)) ** 2)
                 * dx)
    return total, mom, vib


def _random_case(rng, n, dt):
    """Random records, end forces and a step for the vibration's tests."""
    down, up = _random_records(rng, n, dt)
    n_top, n_foot = rng.normal(0.0, 400.0, 2)
    return down, up, n_top, n_foot, int(rng.integers(n, 5 * n))


def test_the_vibration_energy_is_the_rods_less_its_quasi_static_state():
    """``rod_vibration_energy`` (the waves less the quasi-static state's, :func:`L._reference`)
    against the rod's state itself, integrated exactly between the waves' breakpoints
    (:func:`_rod_state`): ``int (N - N_qs)^2 / 2EA + rho A (v - P / M)^2 / 2``, ``N_qs``
    linear between the ends' forces.  Random records (up to three segments a step), random end
    forces; a rod moving rigidly under a uniform preload has none, nor one decelerated rigidly
    by unequal end forces (its force linear along it)."""
    n, dt = 16, TAU / 16
    rng = np.random.default_rng(7)
    for case in range(7):
        down, up, n_top, n_foot, k = _random_case(rng, n, dt)
        if case == 0:       # rigid motion at 2 m/s down under 40 N: no vibration
            n_top = n_foot = 40.0
            down[:, 1:] = up[:, 1:] = 0.0
            down[:, L.W_N] = up[:, L.W_N] = 1.0
            down[:, 2:4], up[:, 2:4] = 0.5 * (40.0 + Z * 2.0), 0.5 * (40.0 - Z * 2.0)
        if case == 1:       # the quasi-static state of 300 N on the top, 100 N at the foot
            n_top, n_foot = 300.0, 100.0
            for w, is_down in ((down, True), (up, False)):
                for jj in range(n):
                    i = (k - n + jj) % (n + 1)
                    w[i, :] = 0.0
                    w[i, L.W_N] = 1.0
                    age = (n - jj) * dt
                    w[i, 2] = L._reference(is_down, age, n_top, n_foot, Z * 1.5, TAU)
                    w[i, 3] = L._reference(is_down, age - dt, n_top, n_foot, Z * 1.5, TAU)
        i_f, i_g = L.sent_integrals(down, up, k, n, dt)
        vib = L.vibration_energy(down, up, k, n, Z, dt, n_top, n_foot)
        total, mom, brute = _brute_vibration(down, up, k, n, dt, n_top, n_foot)
        assert mom == pytest.approx(i_f - i_g, rel=1e-12, abs=1e-12 * Z * TAU)
        assert vib == pytest.approx(brute, abs=1e-12 * total), case
        if case <= 1:
            assert abs(vib) < 1e-12 * total and total > 0
        if case == 1:
            assert mom == pytest.approx(STEEL.mass * 1.5, rel=1e-12)


def test_the_damping_scales_the_vibration_and_keeps_the_rest():
    """One transit's material damping (:func:`L._deviation`) on random records: the vibration
    (about the quasi-static state) scaled by ``decay^2``, the momentum kept, the energy it
    reports taken the rod's own loss; the quasi-static state is left as it is.  And where the
    ends are in the deviation, against the rod's state."""
    n, dt = 16, TAU / 16
    rng = np.random.default_rng(11)
    for case in range(5):
        down, up, n_top, n_foot, k = _random_case(rng, n, dt)
        decay = 0.9 if case < 4 else 1.0
        total0, mom0, vib0 = _brute_vibration(down, up, k, n, dt, n_top, n_foot)
        i_f, i_g = L.sent_integrals(down, up, k, n, dt)
        # the ends' displacements in the deviation (its field with no mean), against the state
        xi, wts, f, g = _rod_state(down, up, k, n, dt)
        n_dev = f + g - (n_top + (n_foot - n_top) * xi / TAU)
        u0 = np.sum(n_dev * (TAU - xi) / TAU * wts) / Z
        vib, u_top, u_foot, _ = L._deviation(down, up, k, n, Z, dt, n_top, n_foot,
                                              (i_f - i_g) / (n * dt), 1.0)
        assert vib == pytest.approx(vib0, abs=1e-12 * total0)
        assert u_top == pytest.approx(u0, abs=1e-12 * np.sum(np.abs(f + g) * wts) / Z)
        assert u_foot == pytest.approx(u0 - np.sum(n_dev * wts) / Z,
                                       abs=1e-12 * np.sum(np.abs(f + g) * wts) / Z)
        took = L._deviation(down, up, k, n, Z, dt, n_top, n_foot, (i_f - i_g) / (n * dt),
                            decay)[3]
        total1, mom1, vib1 = _brute_vibration(down, up, k, n, dt, n_top, n_foot)
        assert mom1 == pytest.approx(mom0, abs=1e-12 * Z * TAU * 300)
        assert vib1 == pytest.approx(decay ** 2 * vib0, abs=1e-12 * total0), case
        assert took == pytest.approx(total0 - total1, abs=1e-12 * total0), case
        if case == 4:
            assert took == 0.0


@pytest.mark.parametrize("force", [0.0, 6.0])
def test_a_free_rod_rings_down_at_the_materials_rate(force):
    """The stem thrown off the rock, its top free (the block far above, no gravity), pushed
    by ``force`` on its top: after the release it rings freely, and with the material damping
    every mode decays as ``exp(-sigma t)``, ``sigma = eta pi c / 2L``: the vibration (about the
    accelerating rigid motion, :func:`L.vibration_energy`) falls as ``exp(-2 sigma t)`` at
    every transit (the damping is taken once a transit), over 600 transits to 40 % of itself;
    the momentum grows as ``force t`` exactly (the damping takes none); the ledger closes with
    what the damping took; the flights' jump (damped in closed form) is the stepped run; the
    uncompiled kernel is the compiled one."""
    from dataclasses import replace

    rod = replace(STEEL, loss_factor=5e-4)
    sigma = rod.damping_rate
    assert sigma == pytest.approx(0.5 * 5e-4 * math.pi * rod.wave_speed / rod.length)
    top = R.Top(kind="mass", mass=0.005, velocity=0.0, force=force, gravity=0.0, gap=1.0)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=True, damping=0.0)
    p = R.RodParams(rod, top, foot, rod_velocity=3.0, preload=0.0, duration=600 * TAU,
                    sample_until=0.0)
    marks = [j * TAU for j in range(4, 600, 37)]
    runs = {}
    for jump, kernel in ((True, "auto"), (False, "auto"), (True, "python")):
        res = L.solve(replace(p, jump=jump, kernel=kernel), cells=32, quiet=0.0, marks=marks)
        assert res.status == 0 and list(res.event_kind) == ["release"]
        led = res.ledger
        j = np.round(res.t_win / TAU).astype(int)
        after = j >= 4                  # the release at 2.3 transits
        vib, t = led["rod_vibration_energy"][after], res.t_win[after]
        assert vib[0] > 1e-3
        np.testing.assert_allclose(vib, vib[0] * np.exp(-2 * sigma * (t - t[0])), rtol=1e-12)
        assert vib[-1] < 0.45 * vib[0]
        mom = led["rod_momentum"][after]
        np.testing.assert_allclose(mom, mom[0] + force * (t - t[0]), rtol=0, atol=1e-15)
        tot = led["total_energy"]
        assert led["rod_damping"][-1] > 0.5 * vib[0]
        assert float(np.max(np.abs(tot - tot[0]))) < 1e-12 * vib[0]
        runs[jump, kernel] = res
    assert runs[True, "auto"].counters["jumped_steps"] > 0.9 * 600 * 32
    for other in (runs[False, "auto"], runs[True, "python"]):
        for key in ("rod_energy", "mass_energy", "rod_damping", "rod_momentum"):
            np.testing.assert_allclose(other.ledger[key], runs[True, "auto"].ledger[key],
                                       rtol=0, atol=1e-12 * vib[0])


def test_no_damping_is_taken_while_the_stem_rests_on_the_rock():
    """The stem at rest on the rock under its load, the block resting on it: the material
    damping is taken only while both ends are free, so none here; the top stays put."""
    from dataclasses import replace

    rod = replace(STEEL, loss_factor=5e-3)
    top = R.Top(kind="mass", mass=0.005, velocity=0.0, force=F0, gravity=0.0)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=True, damping=315.0)
    res = L.solve(R.RodParams(rod, top, foot, preload=F0, duration=0.05), cells=16, quiet=0.0)
    assert res.status == 0 and res.counters["damping_lumps"] == 0
    led = res.ledger
    assert led["rod_damping"][-1] == 0.0
    ln = led["rod_length"]
    assert abs(ln[-1] - ln[0]) < 1e-15
    me = led["mass_energy"]         # the top force's potential -F0 w: the top stays put
    assert abs(me[-1] - me[0]) < 1e-15


@pytest.mark.parametrize("near", ["block", "rock"])
def test_a_transits_damping_that_would_put_an_end_on_the_block_or_rock_is_left_out(near):
    """A free rod ringing in its first mode, its top below its mean and its foot above (the
    damping moves both towards the mean, 7 nm at a loss factor of 5e-3), with the block 3 nm
    above the top or the rock 3 nm below the foot: the damping at the start is left out
    (``damping_skipped``), the run goes on and the end meets the block or the rock; with
    nothing near, it is taken."""
    from dataclasses import replace

    rod = replace(STEEL, loss_factor=5e-3)
    n = 16
    ep_t, ep_f, st_t, st_f, down, up, z, dt, cx = _free_mode(rod, n, 1)
    i_f, i_g = L.sent_integrals(down, up, 0, n, dt)
    _, u_top, u_foot, _ = L._deviation(down, up, 0, n, z, dt, 0.0, 0.0, (i_f - i_g) / (n * dt),
                                       1.0)
    decay = cx[L.X_DECAY]
    assert (decay - 1) * u_top < -5e-9 and (decay - 1) * u_foot > 5e-9   # towards each other
    if near == "block":
        st_t[R.S_MASS_X] = st_t[R.S_W] - 3e-9
    else:
        st_f[R.S_SURFACE] = st_f[R.S_W] + 3e-9
    events, samples = np.zeros((64, R.V_SIZE)), np.zeros((1, L.SAMPLE_COLUMNS))
    k, events, n_ev, samples, n_smp = L.run(ep_t, ep_f, st_t, st_f, down, up, z, dt, n, 0,
                                            1, cx, events, 0, samples, 0, 10 ** 9)
    assert cx[L.X_STATUS] == 0 and cx[L.X_SKIPPED] == 1 and cx[L.X_LUMPS] == 0
    far = _free_mode(rod, n, 1)     # nothing near: taken
    L.run(*far[:7], far[7], n, 0, 1, far[8], np.zeros((64, R.V_SIZE)), 0,
          np.zeros((1, L.SAMPLE_COLUMNS)), 0, 10 ** 9)
    assert far[8][L.X_SKIPPED] == 0 and far[8][L.X_LUMPS] == 1
    # the run on: the end meets the block or the rock
    k, events, n_ev, samples, n_smp = L.run(ep_t, ep_f, st_t, st_f, down, up, z, dt, n, k,
                                            40 * n, cx, events, n_ev, samples, n_smp, 10 ** 9)
    assert cx[L.X_STATUS] == 0 and n_ev > 0
    kinds = {int(e) for e in events[:n_ev, R.V_KIND]}
    assert (R.EV_CONTACT in kinds)


def _free_mode(rod, n, mode, amp=1e-6, phase=0.3):
    """The kernel's state for a free rod ringing in its ``mode``-th mode (no top force, the
    block and the rock far away): ``u = amp cos(j pi x / L) cos(j pi t / tau + phase)``, its
    waves sampled at the step ends over the transit before ``t = 0``, the ends at ``u``."""
    z, tau = rod.impedance, rod.transit_time
    dt = tau / n
    top = R.Top(kind="mass", mass=0.005, velocity=0.0, force=0.0, gravity=0.0, gap=1.0)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=True, damping=0.0)
    cx = np.zeros(L.X_SIZE)
    scale = z * amp * mode * math.pi / tau
    cx[L.X_TINY_F], cx[L.X_TINY_W] = 1e-13 * scale, 1e-13 * scale * tau / z
    cx[L.X_SPLIT] = 1e-9 * scale
    cx[L.X_DECAY] = math.exp(-rod.damping_rate * tau)
    cx[L.X_LUMPED] = -1.0
    st_top, st_foot = np.zeros(R.S_SIZE), np.zeros(R.S_SIZE)
    st_top[R.S_PHASE], st_top[R.S_MASS_X] = R.PH_FREE, -1.0
    st_top[R.S_W] = amp * math.cos(phase)
    st_foot[R.S_PHASE], st_foot[R.S_SURFACE] = R.PH_FREE, 1e-3       # the rock 1 mm below
    down, up = np.zeros((n + 1, L.W_SIZE)), np.zeros((n + 1, L.W_SIZE))
    omega = mode * math.pi / tau
    for j in range(-n, 0):
        for row, sign in ((down[j % (n + 1)], 1.0), (up[j % (n + 1)], -math.cos(mode * math.pi))):
            row[L.W_N] = 1.0
            for col, s in ((2, 0.0), (3, dt)):      # f = Z v(0) / 2, g = -Z v(L) / 2
                row[col] = 0.5 * z * sign * -amp * omega * math.sin(omega * (j * dt + s) + phase)
    # the foot where the sampled waves' strain puts it (the unstrained length 0)
    i_f, i_g = L.sent_integrals(down, up, 0, n, dt)
    st_foot[R.S_W] = st_top[R.S_W] - (i_f + i_g) / z
    return (R._end_params(top, None), R._end_params(None, foot), st_top, st_foot, down, up, z,
            dt, cx)


@pytest.mark.parametrize("mode", [1, 2])
def test_a_ringing_free_rods_ends_decay_about_its_centre_of_mass(mode):
    """A free rod in its first or second mode, with a loss factor of 5e-3: at every transit
    its vibration is the undamped rod's times ``exp(-2 sigma t)``, and so is each end's
    distance from the centre of mass (the centre of mass from the rod's state itself,
    :func:`_rod_state`: it does not move); the unstrained length the ends and the strain imply
    stays the same; jumped and stepped runs agree.  (An even mode's ends come back to the same
    place at every transit: damping the waves without moving the ends would freeze them.)"""
    from dataclasses import replace

    n, transits, every = 16, 300, 10          # the state every 10 transits (jumps between)
    out = {}
    for loss, jump in ((0.0, False), (5e-3, False), (5e-3, True)):
        rod = replace(STEEL, loss_factor=loss)
        ep_t, ep_f, st_t, st_f, down, up, z, dt, cx = _free_mode(rod, n, mode)
        cx[L.X_JUMP] = 1.0 if jump else 0.0
        events, samples = np.zeros((64, R.V_SIZE)), np.zeros((1, L.SAMPLE_COLUMNS))
        k, n_ev, n_smp, rows = 0, 0, 0, []
        for tr in range(0, transits + 1, every):
            while k < tr * n:
                k, events, n_ev, samples, n_smp = L.run(ep_t, ep_f, st_t, st_f, down, up, z,
                                                        dt, n, k, tr * n, cx, events, n_ev,
                                                        samples, n_smp, 10 ** 9)
            assert cx[L.X_STATUS] == 0 and n_ev == 0
            xi, wts, f, g = _rod_state(down, up, k, n, dt)
            # the centre of mass of u(x) = W_top - int_0^x N / EA: W_top less
            # int N (L - x) dx / (L EA) (x as time along the rod, EA = Z c)
            tau = n * dt
            com = st_t[R.S_W] - np.sum((f + g) * (tau - xi) / tau * wts) / z
            i_f, i_g = L.sent_integrals(down, up, k, n, dt)
            rows.append((st_t[R.S_W] - com, st_f[R.S_W] - com, com, i_f - i_g,
                         st_f[R.S_W] - st_t[R.S_W] + (i_f + i_g) / z,
                         L.vibration_energy(down, up, k, n, z, dt, 0.0, 0.0)))
        out[loss, jump] = np.array(rows)
        assert (cx[L.X_JUMPED] > 0.5 * transits * n) == jump
    sigma = replace(STEEL, loss_factor=5e-3).damping_rate
    t = np.arange(0, transits + 1, every) * STEEL.transit_time
    ref = out[0.0, False]
    for key in ((5e-3, False), (5e-3, True)):
        o = out[key]
        decay = np.exp(-sigma * t)
        np.testing.assert_allclose(o[:, 0], decay * ref[:, 0], rtol=0, atol=1e-9 * 1e-6)
        np.testing.assert_allclose(o[:, 1], decay * ref[:, 1], rtol=0, atol=1e-9 * 1e-6)
        np.testing.assert_allclose(o[:, 2], o[0, 2], rtol=0, atol=1e-9 * 1e-6)     # the COM
        np.testing.assert_allclose(o[:, 3], 0.0, rtol=0, atol=1e-12 * Z * 1e-6)
        np.testing.assert_allclose(o[:, 4], o[0, 4], rtol=0, atol=1e-15)          # length
        np.testing.assert_allclose(o[:, 5], decay ** 2 * ref[:, 5], rtol=1e-10)
        assert o[-1, 5] < 0.1 * o[0, 5]
    # the undamped ends do ring: a distance from the centre of mass of order the amplitude
    assert np.max(np.abs(ref[:, 0])) > 0.5e-6
    np.testing.assert_allclose(out[5e-3, True], out[5e-3, False], rtol=0, atol=1e-15)


def test_saint_venant_until_the_first_reflection():
    """A mass striking the preloaded stem: until the wave's round trip the block-top force is
    Z v0 exp(-Z t / m) (M63), which the lattice solves in closed form on each step (the wave
    arriving from below is the static preload): equal to rounding at every sample."""
    cells = 32
    p = blow(transits=3, sample_dt=TAU / cells)
    res = L.solve(p, cells=cells, quiet=0.0)
    t, force = res.samples["t"], res.samples["top_N"]
    early = t < 2 * TAU * (1 - 1e-9)
    assert early.sum() == 2 * cells - 1
    exact = Z * 6.0 * np.exp(-Z * t[early] / 0.005)
    assert np.max(np.abs(force[early] - exact)) < 1e-10 * Z * 6.0


def test_samples_finer_than_a_step_come_at_every_step():
    """A sample spacing below half a step (the elastic stem's default, ``tau / 16``, on a
    lattice of 8 cells) samples at every step's end; it used to round to no samples."""
    cells = 8
    p = blow(transits=3, sample_dt=TAU / 16)
    res = L.solve(p, cells=cells, quiet=0.0)
    t = res.samples["t"]
    assert len(t) >= 3 * cells - 1
    np.testing.assert_allclose(np.diff(t), TAU / cells, rtol=1e-9)


def test_a_blow_converges_to_the_exact_solver_at_second_order():
    """One blow on granite's law (crushing, removal, the foot radiating): the block's rebound
    and separation, the rock's peak force, the release and the depth removed converge to the
    exact rod solver's at second order as the cells grow from 16 to 512 (the fronts the block
    and the rock send are carried sharp, split inside their step).  The errors change sign
    with where the fronts fall in their steps, so the order is shown by the envelope: the
    error times ``cells^2`` is no larger on the finest lattices (128-512) than twice its
    largest on the coarsest (16-32); at first order it would grow 4 to 32-fold."""
    exact = figures(R.solve(blow()))
    errs = {}
    for cells in (16, 24, 32, 128, 256, 512):
        f = figures(L.solve(blow(), cells=cells, quiet=0.0))
        errs[cells] = {k: abs(f[k] - exact[k]) / abs(exact[k]) for k in exact}
    # the separation at the first reflection: the lattice's transport is exact
    assert errs[32]["separation_s"] < 1e-12 and errs[32]["rebound_m_s"] < 1e-10
    for key in ("peak_n", "release_s", "advance_m"):
        coarse = max(errs[c][key] * c * c for c in (16, 24, 32))
        fine = max(errs[c][key] * c * c for c in (128, 256, 512))
        assert fine < 2.0 * coarse, (key, errs)
    assert errs[32]["peak_n"] < 1.5e-3 and errs[128]["peak_n"] < 1.5e-4
    assert errs[128]["advance_m"] < 1e-5 and errs[128]["release_s"] < 1e-5


def test_the_energy_ledger_closes_to_rounding():
    """Each step's record carries the exact impulse and energy of what its end sent (the line
    of the wave's mean and variance, :func:`lattice._settle`), the ends' laws are solved in
    closed form and the foot's dashpot work is integrated exactly: one blow on granite's law
    (crushing, removal, radiation) closes its ledger to rounding at any number of cells."""
    e_block = 0.5 * 0.005 * 6.0 ** 2
    for cells in (8, 32, 128):
        res = L.solve(blow(), cells=cells, quiet=0.0)
        tot = res.ledger["total_energy"]
        assert res.ledger["dissipation"][-1] > 0.05 * e_block      # the rock took its share
        assert res.ledger["radiated"][-1] > 0.05 * e_block
        assert float(np.max(np.abs(tot - tot[0]))) < 1e-12 * e_block, cells


def conservative_chain(duration, **kw):
    """The block between a still horn (restitution 1, 0.2 mm above the top) and the stem's top,
    the stem pressed (6 N, gravity) on an elastic rock (no crushing, no radiation)."""
    top = R.Top(kind="mass", mass=0.005, velocity=1.0, force=F0, gravity=9.81, horn_gap=2e-4,
                restitution=1.0)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=math.inf, removal=False, damping=0.0)
    return R.RodParams(STEEL, top, foot, preload=F0, duration=duration, **kw)


def test_energy_is_conserved_over_thousands_of_events():
    """Nothing dissipates: the block's impacts on the horn and the top, the stem leaving the
    rock and landing on it, thousands of events in 0.3 s, and the total energy (waves, block,
    the force's potential, the rock's spring) stays what it was to rounding, at 8 cells as at
    32; the block's energy goes into the rod's ringing meanwhile (no damping takes it)."""
    for cells in (8, 32):
        res = L.solve(conservative_chain(0.3), cells=cells, quiet=0.0)
        assert res.status == 0, res.message
        kinds = set(res.event_kind)
        assert {"horn", "contact", "separation"} <= kinds and len(res.event_t) > 5000
        assert (res.event_where == "foot").sum() > 100      # the stem leaves the rock, lands
        tot = res.ledger["total_energy"]
        assert res.ledger["rod_energy"][-1] > 0.5 * tot[0]
        assert float(np.max(np.abs(tot - tot[0]))) < 1e-10 * tot[0], cells


def test_the_quiet_jump_books_what_it_removes():
    """A slow block on a stem pressed on the rock (200 N, an elastic rock, radiation): once
    the waves have decayed below ``quiet`` the rod is set static and skipped; the energy this
    removes is in the ledger, small, and the run's balance with it is the run's without the
    jump to its own discretisation error."""
    p = blow(v0=0.5, threshold=1e9, transits=400, gravity=9.81, force=200.0)
    on = L.solve(p, cells=32, quiet=1e-2)
    off = L.solve(p, cells=32, quiet=0.0)
    assert on.status == 0 and off.status == 0
    assert on.counters["quiets"] >= 1 and on.counters["quiet_steps"] > 100 * 32
    removed = on.ledger["quiet_removed"][-1]
    e_block = 0.5 * 0.005 * 0.5 ** 2
    assert 0 < abs(removed) < 1e-2 * e_block
    for res in (on, off):
        tot = res.ledger["total_energy"]
        assert abs(tot[-1] - tot[0]) < 1e-11 * e_block
    # the block rests where it rested without the jump
    assert on.event_rows[-1, R.V_MASS_X] == pytest.approx(off.event_rows[-1, R.V_MASS_X],
                                                          abs=1e-9)


def test_a_run_cut_into_calls_is_the_run_made_at_once(monkeypatch):
    """The driver calls the kernel in chunks of at most ``lattice.CHUNK`` steps (to check the
    wall time and report progress), and the kernel's loop returns whenever its events or
    samples need room: the loop's state (the quiet and jump checks' countdowns, the quiet
    phase) is kept between the calls, so the run cut into 7- and 13-step calls is the run
    made in one, to the bit: a rod set quiet on the rock and skipped (the block resting on
    it), and the default chain's free flights jumped.  (Before, each call started the checks
    anew, and where the chunks fell moved the run.)  The ledger's marks are another matter:
    a call that ends at a mark clips the flights' jump and the quiet transit there, which
    moves the chaotic run at rounding (a review found it, session 13)."""
    from dataclasses import replace

    from ultradrill_cli import elastic_impact

    quiet = blow(v0=0.5, threshold=1e9, transits=400, gravity=9.81, force=200.0)
    cfg = load_config(None, ["stem.model=elastic", "simulation.impact.duration=60 ms"])[0]
    flight = replace(elastic_impact.rod_params(cfg, drilling.horn_motion(cfg))[0],
                     sample_dt=TAU / 8, sample_until=2e-3)
    for p, cells, q, what in ((quiet, 32, 1e-2, "quiet_steps"),
                              (flight, 8, 1e-6, "jumped_steps")):
        whole = L.solve(p, cells=cells, quiet=q)
        assert whole.counters[what] > 10 * cells and len(whole.event_t) >= 3
        for chunk in (7, 13):
            monkeypatch.setattr(L, "CHUNK", chunk)
            cut = L.solve(p, cells=cells, quiet=q)
            monkeypatch.undo()
            assert cut.status == whole.status == 0
            np.testing.assert_array_equal(cut.event_rows, whole.event_rows)
            for key in whole.samples:
                np.testing.assert_array_equal(cut.samples[key], whole.samples[key])
            assert cut.counters == whole.counters


@pytest.mark.skipif(not compiling(), reason="needs numba")
def test_compiled_and_uncompiled_paths_agree_event_by_event():
    p = blow(transits=6)
    a = L.solve(p, cells=16, quiet=0.0)
    b = L.solve(R.RodParams(**{**p.__dict__, "kernel": "python"}), cells=16, quiet=0.0)
    assert list(a.event_kind) == list(b.event_kind) and len(a.event_t) >= 4
    np.testing.assert_allclose(a.event_rows, b.event_rows, rtol=1e-12, atol=1e-18)
    # and on the conservative chain: hundreds of events, the ledgers too
    p = conservative_chain(0.03)
    a = L.solve(p, cells=8, quiet=0.0)
    b = L.solve(R.RodParams(**{**p.__dict__, "kernel": "python"}), cells=8, quiet=0.0)
    assert list(a.event_kind) == list(b.event_kind) and len(a.event_t) >= 300
    np.testing.assert_allclose(a.event_rows, b.event_rows, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(a.ledger["total_energy"], b.ledger["total_energy"], rtol=1e-13)


def test_the_chain_on_the_lattice_matches_the_exact_chain_at_first():
    """``udrill impact`` on the default chain: the lattice's events agree with the exact
    solver's through the first blow (the block's landing to the foot's release), to a step."""
    sets = ["stem.model=elastic", "simulation.impact.duration=2.4 ms",
            "simulation.impact.sample_dt=0"]
    ex = drilling.solve_impact(load_config(None, sets)[0])
    la = drilling.solve_impact(load_config(None, [*sets,
                                                  "simulation.impact.stem_solver=lattice"])[0])
    assert la.status == 0 and la.summary()["stem_solver"] == "lattice"
    n = min(len(ex.t), 6)
    assert n >= 4 and list(la.kind[:n]) == list(ex.kind[:n])
    dt = la.figures["lattice_step_s"]
    assert la.t[0] == pytest.approx(ex.t[0], rel=1e-13)          # the horn: no rod yet
    assert np.max(np.abs(la.t[:n] - ex.t[:n])) < dt


def test_cli_runs_the_lattice_and_refuses_what_it_does_not_take(tmp_path):
    out = tmp_path / "lat.h5"
    r = runner.invoke(app, ["impact", "--set", "stem.model=elastic", "--set",
                            "simulation.impact.stem_solver=lattice", "--set",
                            "simulation.impact.duration=20 ms", "--out", str(out)])
    assert r.exit_code == 0, r.output
    with h5py.File(out) as h:
        g = h["impact"]                     # summary figures: units in their names
        assert g.attrs["stem_solver"] == "lattice"
        assert g.attrs["stem_cells"] == 8           # the default
        assert g.attrs["lattice_step_s"] == pytest.approx(TAU / 8, rel=0.05)
        assert g.attrs["lattice_steps"] > 0 and "quiet_removed_j" in g.attrs
        assert g["rock_force"].attrs["units"] == "N"
    bad = runner.invoke(app, ["impact", "--set", "stem.model=elastic", "--set",
                              "simulation.impact.stem_solver=lattice", "--set",
                              "simulation.impact.contact_stiffness=1e9", "--no-save"])
    assert bad.exit_code == 2
    assert "simulation.impact.contact_stiffness" in bad.output and "Traceback" not in bad.output


def test_the_pinched_phase_keeps_the_run_going():
    """The body fixed, the block struck on the stem's top and held against the face: the
    pinched phase (the top moving with the face) instead of a stop. At each entry the block
    and the top take the face's velocity (the tip's vibration) to rounding; the run reaches
    its end, and the ledger closes to rounding (the vibration's work and the moments of what
    the pinched top sends by 8-point Gauss-Legendre, exact to rounding on a step)."""
    from dataclasses import replace

    from ultradrill_cli import elastic_impact

    # pinches are rare (a few to tens a second, chaotic): a second of the chain has some
    cfg = load_config(None, ["stem.model=elastic", "simulation.impact.duration=1 s",
                             "simulation.impact.body_free=false", "stem.damping=none"])[0]
    params = replace(elastic_impact.rod_params(cfg, drilling.horn_motion(cfg))[0], sample_dt=0.0)
    errs, pinches = {}, 0
    top = params.top
    w = 2 * math.pi * top.horn_frequency
    for cells in (32, 128):
        res = L.solve(params, cells=cells, quiet=1e-6)
        assert res.status == 0, res.message
        tot = res.ledger["total_energy"]
        errs[cells] = abs(tot[-1] - tot[0]) / res.ledger["horn_work"][-1]
        ev = res.event_rows
        entries = np.flatnonzero(ev[:, R.V_PHASE] == L.PH_PINCHED)
        pinches += len(entries)
        face = top.horn_amplitude * w * np.sin(w * ev[entries, R.V_T] + top.horn_phase)
        np.testing.assert_allclose(ev[entries, R.V_MASS_V], face, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ev[entries, R.V_VEL], face, rtol=0, atol=1e-12)
    assert pinches >= 1
    assert errs[32] < 1e-12 and errs[128] < 1e-12, errs


def test_udrill_drill_runs_the_elastic_stem(tmp_path):
    """``udrill drill`` with ``stem.model: elastic``: the lattice by default, the rate read
    from the rock's advance (the depth each blow removed), blows and forces beside the rigid
    chain's figures; what it does not run is refused with the field named."""
    cfg = load_config(None, ["stem.model=elastic", "simulation.drill.duration=0.3",
                             "simulation.drill.warmup=0.05"])[0]
    res = drilling.analyze(cfg)
    row = res.rows[0]
    assert row["stem_model"] == "elastic" and row["stem_solver"] == "lattice"
    assert row["blows"] > 20 and row["rate_mm_min"] > 0
    b = res.rows[0]
    assert b["rate_mm_min"] == pytest.approx(
        b["removed_per_blow_m"] * b["blows_above_threshold"] / b["counted_time_s"] * 6e4,
        rel=1e-9)
    assert abs(b["energy_balance_error"]) < 1e-11
    bad = runner.invoke(app, ["drill", "--set", "stem.model=elastic", "--set",
                              "simulation.drill.horn=coupled", "--no-save"])
    assert bad.exit_code == 2 and "simulation.drill.horn" in bad.output


@pytest.mark.parametrize("body_free", ["true", "false"])
def test_the_free_flights_jump_is_the_stepped_run(body_free):
    """Stem and block in flight, both ends free: what each end sends repeats every round
    trip but for the top's force, so the round trips before the first possible landing, rock
    contact or horn impact are jumped in closed form. The jumped run's events are the
    stepped run's to rounding (the chain is chaotic: compared over its first 20 events), and
    most steps are jumped."""
    from dataclasses import replace

    from ultradrill_cli import elastic_impact

    cfg = load_config(None, ["stem.model=elastic", "simulation.impact.duration=100 ms",
                             f"simulation.impact.body_free={body_free}"])[0]
    p = replace(elastic_impact.rod_params(cfg, drilling.horn_motion(cfg))[0], sample_dt=0.0,
                sample_until=0.0)
    jumped = L.solve(p, cells=32, quiet=0.0)
    stepped = L.solve(replace(p, jump=False), cells=32, quiet=0.0)
    assert stepped.counters["jumped_steps"] == 0
    c = jumped.counters
    assert c["jumped_steps"] > 0.4 * (c["steps"] + c["jumped_steps"])
    assert list(jumped.event_kind[:20]) == list(stepped.event_kind[:20])
    np.testing.assert_allclose(jumped.event_t[:20], stepped.event_t[:20], rtol=0, atol=1e-12)
    np.testing.assert_allclose(jumped.event_rows[:20, R.V_TOP_MASS_X],
                               stepped.event_rows[:20, R.V_TOP_MASS_X], rtol=0, atol=1e-12)


def test_the_elastic_stems_stored_calibration_is_a_fit_of_the_library_data():
    """``configs/elastic-stem.yaml`` carries the 2 constants fitted on the elastic chain
    (``udrill drill configs/elastic-stem.yaml --rock all --calibrate``); the digest of the
    data they were fitted to is that of the library rocks with this config as they are."""
    from pathlib import Path

    cfg = load_config(str(Path(__file__).parents[1] / "configs" / "elastic-stem.yaml"), [])[0]
    assert cfg.stem.model == "elastic"
    cfgs = [drilling._with_rock(cfg, r) for r in drilling.all_rocks()]
    assert cfg.calibration.data_key == drilling.data_key(cfgs)
    assert set(cfg.calibration.leave_one_out) == {c.rock.name for c in cfgs}


def test_the_drill_rates_on_the_default_cells_are_a_fine_lattices():
    """The lattice's default resolution (8 cells) against a fine one (64) where it matters,
    the drill rates: ``configs/elastic-stem.yaml`` on the six library rocks, each rate within
    3.5 combined standard errors (batch means, ``drilling.rate_stderr``) of the 64-cell rate,
    and the six together consistent with no bias: the sum of the squared normalised
    differences below the chi-square's 99th percentile for 6, 16.8 (measured: 6.9, the
    largest difference 1.6 errors; session 12's trajectories 4.4 and 1.35).  4 cells fails
    it (granite 5.1 errors high, the sum 44): the resolution is not free below 8
    (docs/model.md 5.7.4)."""
    _rates_agree_with_a_fine_lattice(8)


def test_the_default_resolution_keeps_a_blows_accuracy_on_any_stem():
    """The default resolution is a step (at most 2.5 us, at least 8 cells:
    :func:`lattice.default_cells`), not a count of cells, because the step against the ends'
    time constants (the block on the top ``m / Z``, the foot ``(Z + c) / k2``, some 4 us) is
    what sets a blow's accuracy.  One blow (6 m/s, 5 g, granite-like law) against the exact
    solver on 60, 100, 160 and 200 mm stems: at the default (8, 8, 13, 16 cells) the peak
    force, release and depth are within 4e-3 (measured: at most 3.0e-3), while 8 cells on the
    160 and 200 mm stems (3.96 and 4.95 us) miss the peak by more than 1e-2 (1.3e-2, 1.4e-2;
    on the chain, a 160 mm stem's granite rate at 8 cells was 4.5 % high, docs/model.md
    5.7.4)."""
    cells_of = {}
    for length in (0.06, 0.1, 0.16, 0.2):
        rod = R.Rod(length=length, area=STEEL.area, density=STEEL.density,
                    youngs_modulus=STEEL.youngs_modulus)
        top = R.Top(kind="mass", mass=0.005, velocity=6.0, force=F0)
        foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=True, damping=315.0)
        p = R.RodParams(rod, top, foot, preload=F0, duration=60 * rod.transit_time)
        exact = figures(R.solve(p))
        cells = cells_of[length] = L.default_cells(rod.transit_time)
        for n in {cells, 8}:
            f = figures(L.solve(p, cells=n, quiet=0.0))
            err = {k: abs(f[k] / exact[k] - 1.0) for k in ("peak_n", "release_s", "advance_m")}
            if n == cells:
                assert max(err.values()) < 4e-3, (length, n, err)
            else:
                assert err["peak_n"] > 1e-2, (length, n, err)
    assert cells_of == {0.06: 8, 0.1: 8, 0.16: 13, 0.2: 16}


def _rates_agree_with_a_fine_lattice(cells):
    from pathlib import Path

    path = str(Path(__file__).parents[1] / "configs" / "elastic-stem.yaml")
    cfg = load_config(path, [])[0]
    assert cfg.simulation.impact.stem_cells is None      # the default: 8 on this stem
    m = cfg.stem.material
    assert L.default_cells(cfg.stem.length / math.sqrt(m.youngs_modulus / m.density)) == 8
    chi2 = 0.0
    for rock in drilling.ROCKS:     # the paper's six
        rates = []
        for n in (cells, 64):
            cfg = load_config(path, [f"rock={rock}", f"simulation.impact.stem_cells={n}"])[0]
            b = drilling.run_rock(cfg).blows
            rates.append((b.rate_m_s * 6e4, drilling.rate_stderr(b)))
        (r_n, e_n), (r64, e64) = rates
        z = (r_n - r64) / math.hypot(e_n, e64)
        assert abs(z) < 3.5, (rock, rates)
        chi2 += z * z
    assert chi2 < 16.8, chi2


def test_impacts_on_the_face_accumulating_within_zeno_time_ride_it():
    """The block struck by the face again and again within ``zeno_time`` in free flight (the
    face pushing it at the face's velocity, each impact some ulps after the last) rides the
    face, as the rigid chain's zeno rule (M15)-(M17) has it; before, only impacts at the very
    same instant did, and a 60 mm stem on granite at 64 cells stopped at 5.53 s with 4096 of
    them in one step.  (A regression run: where the chain meets this depends on its chaotic
    trajectory, here the one this machine's build follows.)"""
    from pathlib import Path

    path = str(Path(__file__).parents[1] / "configs" / "elastic-stem.yaml")
    cfg = load_config(path, ["rock=granite", "simulation.impact.stem_cells=64",
                             "stem.length=60 mm"])[0]
    run = drilling.run_rock(cfg)
    assert run.blows.impact.status == 0, run.blows.impact.message
    assert run.blows.impact.rod.event_t[-1] > 17.0


def test_the_first_impact_on_the_face_bounces_however_long_zeno_time_is():
    """The block rising 10 um into a still horn at 1 m/s, restitution 0.5: the first impact
    sends it back at half its speed (0.49995 m/s, gravity having slowed it), with a
    zeno_time (1e-4 s) longer than the time to the impact.  The zeno rules compare with the
    last impact on the face, and before any there is none (it was taken as t = 0, and the
    first impact within zeno_time of the start stuck the block to the face: found by
    review, session 12)."""
    top = R.Top(kind="mass", mass=0.005, velocity=-1.0, force=F0, gravity=9.81, gap=1e-3,
                horn_gap=1e-5, restitution=0.5, zeno_time=1e-4)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=True, damping=315.0)
    res = L.solve(R.RodParams(STEEL, top, foot, preload=F0, duration=2e-4), cells=8, quiet=0.0)
    ev = res.event_rows
    assert res.event_kind[0] == "horn" and ev[0, R.V_T] == pytest.approx(1e-5, rel=1e-3)
    assert ev[0, R.V_PHASE] == R.PH_FREE
    assert ev[0, R.V_MASS_V] == pytest.approx(-0.5 * (-1.0 + 9.81 * ev[0, R.V_T]), rel=1e-9)


def test_the_pinched_law_against_a_numerical_integration():
    """(M69) in closed form (``lattice._pinched_at``) against scipy's integration of the same
    ODE, ``(M_b + m) b'' = M_b a_b + m g + f0 - 2 a(s) - Z (b' + u') - m u''``, the arriving wave
    a straight line, over a step of several microseconds: the body's displacement and velocity
    to 1e-10 of their scale, and the face's force H from the block's equation."""
    from scipy.integrate import solve_ivp

    from ultradrill_cli.jit import python_twin

    top = R.Top(kind="mass", mass=0.005, velocity=0.0, force=F0, gravity=9.81, gap=1e-4,
                horn_gap=1e-4, horn_amplitude=22e-6, horn_frequency=16140.0, horn_phase=0.7,
                body_mass=0.4, body_acceleration=15.0)
    ep = R._end_params(top, None)
    st = np.zeros(R.S_SIZE)
    st[R.S_PHASE], st[R.S_BODY_X], st[R.S_BODY_V] = L.PH_PINCHED, 2e-6, -0.3
    a0, a1, t0 = 40.0, -3e6, 1.3e-4
    q = np.zeros(L.Q_SIZE)
    m, mb, amp, w, ph = 0.005, 0.4, 22e-6, 2 * math.pi * 16140.0, 0.7

    def rhs(s, y):
        th = w * (t0 + s) + ph
        a = a0 + a1 * s
        du_vib, dd_vib = amp * w * math.sin(th), amp * w * w * math.cos(th)
        acc = (mb * 15.0 + m * 9.81 + F0 - 2 * a - Z * (y[1] + du_vib) - m * dd_vib) / (mb + m)
        return [y[1], acc]

    span = 5e-6
    sol = solve_ivp(rhs, (0.0, span), [2e-6, -0.3], rtol=1e-12, atol=1e-16, dense_output=True)
    pinched = python_twin(L._pinched_at)
    for s in np.linspace(0.0, span, 7):
        pinched(ep, st, Z, a0, a1, s, t0, q)
        b, u = sol.sol(s)
        assert q[L.Q_BX] == pytest.approx(b, abs=1e-10 * 1e-6)
        assert q[L.Q_BV] == pytest.approx(u, abs=1e-10 * 0.3)
        th = w * (t0 + s) + ph
        v = u + amp * w * math.sin(th)
        c = Z * v + 2 * (a0 + a1 * s) - F0
        acc = rhs(s, [b, u])[1]
        h = m * (acc + amp * w * w * math.cos(th)) - m * 9.81 + c
        assert q[L.Q_G0] == pytest.approx(c, rel=1e-9)
        assert q[L.Q_G1] == pytest.approx(h, rel=1e-6, abs=1e-6)


def test_a_segments_moments_and_inner_peak_against_quadrature():
    """The exact mean and variance of a line plus ``C exp(-lam s)`` over a segment (what a
    record stores, :func:`lattice._moments`), on both sides of the series' switch at
    ``lam r = 0.1``, against scipy's quadrature; its largest inner value against a dense
    sampling."""
    from scipy.integrate import quad

    rng = np.random.default_rng(7)
    for lam in (1e-7, 1e-3, 0.0999, 0.1, 0.1001, 0.7, 3.0, 40.0, 900.0):
        for _ in range(3):
            a, b, c = rng.normal(size=3)
            r = rng.uniform(0.5, 2.0)
            lam_s = lam / r             # lam r = the tabulated x

            def f(s, a=a, b=b, c=c, lam_s=lam_s):
                return a + b * s + c * math.exp(-lam_s * s)

            kw = dict(epsabs=1e-16, epsrel=1e-13, limit=200, points=[min(0.5 * r, 5 / lam_s)])
            mean = quad(f, 0, r, **kw)[0] / r
            var = quad(lambda s, mean=mean, f=f: (f(s) - mean) ** 2, 0, r, **kw)[0] / r
            m, v = L._moments(f(0), f(r), c, lam_s, r)
            assert m == pytest.approx(mean, abs=1e-13), lam
            assert v == pytest.approx(var, abs=1e-13), lam
            s = np.linspace(0, r, 200001)
            vals = a + b * s + c * np.exp(-lam_s * s)
            inner = L._inner_max(f(0), f(r), c, lam_s, r)
            top = max(f(0), f(r), inner)
            assert top == pytest.approx(vals.max(), abs=1e-9)
            assert top >= vals.max() - 1e-12


def test_a_relaxing_spring_met_above_the_crushing_line_yields_and_books_it():
    """A crush event with the rock's spring above its crushing line: it yields at once, and
    what the spring held above the crushing state at that penetration is dissipation (the
    ledger's terms, the spring's energy and the episode's dissipation, are the same after
    the event as before).  Then runs of blows on rocks radiating through a dashpot, where the
    foot leaves with its spring holding ``c v`` and is often back before the rock has sprung
    back (a retouch, or a new contact on a spring still relaxing): the ledger closes, on the
    rock at F_c = 0 and 3 N, and on the lattice's chain on every library rock."""
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=3.0, removal=True, damping=315.0)
    ep = R._end_params(None, foot)
    st = np.zeros(R.S_SIZE)
    st[R.S_PHASE], st[R.S_SURFACE], st[R.S_W] = R.PH_K2, 1e-6, 1e-6 + 40.0 / K2  # 40 N on k2
    before = R._foot_elastic_energy(foot, st) + R._dissipation(foot, st)
    R._foot_event(ep, st, R.EV_CRUSH, 0.0)
    after = R._foot_elastic_energy(foot, st) + R._dissipation(foot, st)
    assert st[R.S_PHASE] == R.PH_K1 and after == pytest.approx(before, rel=1e-13)
    assert R._dissipation(foot, st) > 0.5 * before      # most of the spring's energy yields
    for fc in (0.0, 3.0):
        foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=fc, removal=True, damping=315.0)
        # a run of blows on it: 4000 transits, hundreds of contacts
        top = R.Top(kind="mass", mass=0.005, velocity=6.0, force=F0, gravity=9.81)
        res = L.solve(R.RodParams(STEEL, top, foot, duration=4000 * TAU), cells=16, quiet=0.0)
        tot = res.ledger["total_energy"]
        assert np.isin(res.event_kind, ("contact", "retouch")).sum() > 100
        assert float(np.max(np.abs(tot - tot[0]))) < 1e-12 * tot[0], fc
    # the chain: 3 s of the elastic stem's drill on each library rock
    for rock in drilling.all_rocks():
        cfg = load_config("configs/elastic-stem.yaml", [f"rock={rock}",
                                                         "simulation.drill.duration=2.5",
                                                         "simulation.drill.warmup=0.5"])[0]
        row = drilling.analyze(cfg).rows[0]
        assert abs(row["energy_balance_error"]) < 1e-11, (rock, row["energy_balance_error"])


def test_a_retouch_converges_to_the_exact_solver():
    """The lift inside a blow on a soft rock (tests/test_rod_damping.py's ``lift_blow``): the
    lattice takes the same events at the foot as the exact rod solver (crushing, the release,
    the retouch, the final release), and the retouch's time, the blow's peak and the depth it
    removed converge to the exact solver's as the cells grow."""
    from test_rod_damping import lift_blow

    def fig(res):
        rows = res.event_rows[res.event_rows[:, R.V_WHERE] == R.WHERE_FOOT]
        kinds = [R.EVENT_NAMES[int(k)] for k in rows[:, R.V_KIND]]
        i = kinds.index("retouch")
        return kinds, {"retouch_s": rows[i, R.V_T], "peak_n": rows[-1, R.V_PEAK],
                       "advance_m": rows[-1, R.V_SURFACE]}

    kinds, exact = fig(R.solve(lift_blow()))
    errs = {}
    for cells in (32, 128, 512):
        k, f = fig(L.solve(lift_blow(), cells=cells, quiet=0.0))
        assert k == kinds, (cells, k, kinds)
        errs[cells] = {key: abs(f[key] - exact[key]) / abs(exact[key]) for key in exact}
    for key in exact:
        assert errs[512][key] < 0.1 * errs[32][key] + 1e-9, (key, errs)
    assert errs[128]["advance_m"] < 1e-3 and errs[128]["retouch_s"] < 1e-3, errs


def test_a_grazing_foot_on_sandstone_runs_to_the_end():
    """The chain that chattered before the retouch (sandstone, beta 1, kappa 2.88e5): the foot
    released with its spring far above the rock's 0.1 kN threshold, back within picoseconds,
    crushing, unloading and released again at once, 4096 times, until the run stopped at
    0.99 s (the undamped stem of then).  Now the foot goes on with its blow, and the run
    reaches its end with its ledger closed."""
    cfg = load_config("configs/elastic-stem.yaml", [
        "rock=sandstone", "calibration.threshold_factor=1.0",
        "calibration.crushing_factor=287874.26920046064", "stem.damping=none",
        "simulation.drill.duration=1.2", "simulation.drill.warmup=0"])[0]
    run = drilling.run_rock(cfg)
    res = run.blows.impact
    assert res.status == 0, res.message
    assert (res.kind == "rock_retouch").sum() > 100
    assert run.blows.ledger["balance_error"] < 1e-11
    # each blow's removal counted once: the blows' depths add up to the solver's own advance
    # (the rock's state, not the event table)
    assert run.blows.removed_m.sum() == pytest.approx(res.figures["rock_advance_m"], rel=1e-9)


def test_a_pinch_during_a_quiet_transit_is_taken_by_the_lattice():
    """The rod quiet on the rock and the block riding the face of a free body pressed down, a
    micron above the top: the face brings it onto the top within the quiet transit (a pinch).
    The quiet loop gives that transit back to the lattice, so the run is the one without the
    quiet jump: the same events, the top where it was, the ledger closed."""
    top = R.Top(kind="mass", mass=0.005, velocity=0.0, force=F0, gravity=9.81, horn_gap=1e-6,
                restitution=0.5, body_mass=0.1, body_acceleration=100.0)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=1e9, removal=True, damping=315.0)
    cells = 16
    dt = TAU / cells
    out = {}
    for quiet in (0.0, 1e-6):
        ep_top, ep_foot = R._end_params(top, None), R._end_params(None, foot)
        st_t, st_f = np.zeros(R.S_SIZE), np.zeros(R.S_SIZE)
        st_f[R.S_PHASE] = R.PH_K2
        R._preload(R.RodParams(STEEL, top, foot, preload=F0, duration=1.0), st_f)
        st_t[R.S_PHASE], st_t[R.S_MASS_X] = R.PH_ON_HORN, ep_top[R.E_HORN]
        down, up = np.zeros((cells + 1, L.W_SIZE)), np.zeros((cells + 1, L.W_SIZE))
        down[:, L.W_N] = up[:, L.W_N] = 1.0
        down[:, 2:4] = up[:, 2:4] = 0.5 * F0
        scale = F0
        cx = np.zeros(L.X_SIZE)
        cx[L.X_TINY_F], cx[L.X_TINY_W] = 1e-13 * scale, 1e-13 * scale * TAU / Z
        cx[L.X_SPLIT], cx[L.X_QUIET], cx[L.X_PRELOAD] = 1e-9 * scale, quiet * scale, F0
        k, ev, n_ev, _, _ = L.run(ep_top, ep_foot, st_t, st_f, down, up, Z, dt, cells, 0,
                                  30 * cells, cx, np.zeros((64, R.V_SIZE)), 0,
                                  np.zeros((1, L.SAMPLE_COLUMNS)), 0, 10 ** 9)
        out[quiet] = ([R.EVENT_NAMES[int(x)] for x in ev[:n_ev, R.V_KIND]], st_t[R.S_W])
    assert "pinch" in out[0.0][0]
    assert out[1e-6][0] == out[0.0][0]
    assert out[1e-6][1] == pytest.approx(out[0.0][1], rel=1e-9)


def test_a_release_dipping_inside_one_step_is_caught():
    """The foot on a stiff rock's unloading line: its force ``N`` (a line plus an exponential,
    the spring relaxing through the dashpot) falls below 0 inside a step and is back above it
    by the step's end.  Sampled at the step's end only the release would be missed; checked
    at its least value (:func:`lattice._dip`), it fires at the first root, which scipy's
    root finder on the closed form confirms."""
    from scipy.optimize import brentq

    h = TAU / 32
    k2 = 3.56e9
    foot = R.Foot(kind="rock", k1=4e7, k2=k2, threshold=1e9, removal=True, damping=315.0)
    ep = R._end_params(None, foot)
    st = np.zeros(R.S_SIZE)
    st[R.S_PHASE], st[R.S_DMAX], st[R.S_W] = R.PH_K2, 1e-3, 166.4 / k2
    d0, d1 = -174.9, 260.4 / h
    q, q0, cx = np.zeros(L.Q_SIZE), np.zeros(L.Q_SIZE), np.zeros(L.X_SIZE)

    def force(s):
        L._foot_at(ep, st, Z, d0, d1, s, 0.0, q)
        return q[L.Q_N]

    ss = np.linspace(0.0, h, 4001)
    n = np.array([force(x) for x in ss])
    assert n[0] > 0 and n[-1] > 0 and n.min() < -0.5 * n[0]
    root = brentq(force, 0.0, ss[np.argmax(n < 0)], xtol=1e-16 * h, rtol=1e-15)
    L._foot_at(ep, st, Z, d0, d1, 0.0, 0.0, q0)
    r, kind = L._fires(R.WHERE_FOOT, ep, st, Z, d0, d1, h, 0.0, q, q0, 1e-30, 1e-30, 1, cx)
    assert kind == R.EV_RELEASE and cx[L.X_DIPS] == 1
    assert r == pytest.approx(root, rel=1e-9)


def test_a_steep_front_on_the_crushing_foot_unloads_it_once():
    """The foot crushing sandstone (414 N) when a front arrives that drops the wave to -337 N
    and climbs at 5e11 N/s over the rest of the step (a third front in one step, spread by
    the split's overflow; the state is a 64-cell chain's, session 12).  The foot unloads at
    once and crushes again 2.3 ns later, when the climbing wave has pushed it back: two
    events.  There, with the closed form written as the particular solution's line plus its
    exponential, terms of 7e7 N cancel: the crushing test carried up to 1e-8 N of rounding
    (30 times its tolerance) within a femtosecond of the unload, and a root search that
    probed there (a regula falsi, withdrawn) found crush and unload alternating at one
    instant until the run stopped as chattering; bisection did not probe there.  The form
    is now free of that cancellation (:func:`lattice._expo`, tested below)."""
    foot = R.Foot(kind="rock", k1=17648963.125371672, k2=17746228.92635315,
                  threshold=114.30049867316056, removal=True, damping=68.62939621058192)
    ep = R._end_params(None, foot)
    st = np.zeros(R.S_SIZE)
    for key, value in (("S_N", 413.65367389156495), ("S_VEL", -0.9708333805579425),
                       ("S_W", 4.092746936602872e-05), ("S_PHASE", R.PH_K1),
                       ("S_SURFACE", 1.3749957212903218e-05), ("S_DMAX", 2.71775121531255e-05),
                       ("S_DR", 1.1365624246964393e-07), ("S_RELAX_T", 0.430697150722659)):
        st[getattr(R, key)] = value
    z, dt, t0 = 1120.3203076292664, 3.0955644931498366e-07, 0.4307053899882436
    s_front, s_from = 2.9435840555672604e-07, 2.9435843179603793e-07
    a_front, a_end = -337.00845757983143, 7250.249172426695
    a_from = a_front + (a_end - a_front) / (dt - s_front) * (s_from - s_front)
    q, q0, acc, cx = np.zeros(L.Q_SIZE), np.zeros(L.Q_SIZE), np.zeros(L.A_SIZE), np.zeros(L.X_SIZE)
    cx[L.X_TINY_F], cx[L.X_TINY_W] = 3.081191074258902e-10, 1e-13 * 3081.191074258902 * TAU / Z
    cx[L.X_SPLIT] = 1e-9 * 3081.191074258902
    events, dep = np.zeros((2 * L.STEP_EVENTS, R.V_SIZE)), np.zeros(L.W_SIZE)
    cx[L.X_EVENT_CAP] = L.STEP_EVENTS
    code, _, n_ev = L._stretch(R.WHERE_FOOT, ep, st, z, a_from, a_end, t0, s_from, dt, q, q0,
                               acc, cx, events, 0, 1, dep)
    assert code == L.LAT_OK
    assert [R.EVENT_NAMES[int(k)] for k in events[:n_ev, R.V_KIND]] == ["unload", "crush"]
    assert 1e-9 < events[1, R.V_T] - events[0, R.V_T] < 5e-9


def test_the_closed_forms_rounding_vanishes_with_the_time():
    """:func:`lattice._expo`, the ends' linear law ``y' = -lam y + alpha + beta s`` in closed
    form, against the same closed form in 40-digit arithmetic (``decimal``) on 2000 random
    cases spanning the chain's scales (lam 1e2-1e8 /s, s 1e-14-1e-5 s, alpha to 1e12,
    beta to 1e18): ``y`` within 1e-15 of ``|y0| + |alpha| s + |beta| s^2`` and its
    integral within 1e-14 of that times ``s``, so its error vanishes as the time does (the
    particular solution's form errs by about 1e-16 of ``|alpha| / lam + |beta| / lam^2``
    even at ``s = 0``)."""
    from decimal import Decimal, getcontext

    getcontext().prec = 40
    rng = np.random.default_rng(1)
    for _ in range(2000):
        lam, s = 10 ** rng.uniform(2, 8), 10 ** rng.uniform(-14, -5)
        y0, alpha = rng.uniform(-1e3, 1e3), rng.uniform(-1, 1) * 10 ** rng.uniform(0, 12)
        beta = rng.uniform(-1, 1) * 10 ** rng.uniform(0, 18)
        lam_, s_, y0_, a_, b_ = (Decimal(float(x)) for x in (lam, s, y0, alpha, beta))
        p1 = b_ / lam_
        p0 = (a_ - p1) / lam_
        e = (-lam_ * s_).exp()
        y = p0 + p1 * s_ + (y0_ - p0) * e
        iy = p0 * s_ + p1 * s_ * s_ / 2 + (y0_ - p0) * (1 - e) / lam_
        got_y, got_iy = (Decimal(float(v)) for v in L._expo(y0, lam, alpha, beta, s))
        scale = Decimal(abs(y0) + abs(alpha) * s + abs(beta) * s * s)
        assert abs(got_y - y) <= Decimal(1e-15) * scale
        assert abs(got_iy - iy) <= Decimal(1e-14) * scale * s_


def test_the_root_search_finds_the_bisections_root_in_fewer_evaluations():
    """An event's instant (:func:`lattice._root`, the safeguarded regula falsi) against plain
    bisection run to adjacent floats on the same closed form: the foot's force on a rock's
    unloading line (a line plus an exponential) falling through 0 inside a step, 135 random
    crossings.  Each instant found is a crossing to the last float (the force below 0 there,
    not below at the float before), and it is the bisection's own wherever the force's sign
    is monotone for 20 floats either side; where rounding makes it flicker (3 of the 135),
    within 8 floats of it (measured: none differ; without the clamp below, 2 by at most 5).
    In less than half the bisection's evaluations (57 to the last float; measured 20.7 on
    average, at most 30; 17.9 without the clamp of the secant's point 1/256 of the bracket
    from its ends, 27 with a clamp of 1/16).  (Tried in session 12 and withdrawn: its runs
    stopped on the foot's crush and unload alternating at one instant, 2 of 72 evaluations,
    from the ends' closed form's rounding, since mended (:func:`lattice._expo`); unclamped,
    1 of 200 evaluations then stopped on the face's rounding, clamped none of 362,
    docs/model.md 5.7.4.)"""
    rng = np.random.default_rng(7)
    h = TAU / 8
    k2 = 3.56e9
    foot = R.Foot(kind="rock", k1=4e7, k2=k2, threshold=1e9, removal=True, damping=315.0)
    ep = R._end_params(None, foot)
    q, q0 = np.zeros(L.Q_SIZE), np.zeros(L.Q_SIZE)
    evals, halvings, flickers = [], [], 0
    for _ in range(200):
        st = np.zeros(R.S_SIZE)
        n0 = rng.uniform(10.0, 3000.0)
        st[R.S_PHASE], st[R.S_DMAX], st[R.S_W] = R.PH_K2, 1e-3, n0 / k2
        d0, d1 = rng.uniform(-3000.0, -0.1 * n0), rng.uniform(-500.0, 500.0) / h

        def below(s, st=st, d0=d0, d1=d1):
            L._foot_at(ep, st, Z, d0, d1, s, 0.0, q)
            return q[L.Q_N] < -1e-30

        if below(0.0) or not below(h):
            continue
        cx = np.zeros(L.X_SIZE)
        L._foot_at(ep, st, Z, d0, d1, 0.0, 0.0, q0)
        r, kind = L._fires(R.WHERE_FOOT, ep, st, Z, d0, d1, h, 0.0, q, q0, 1e-30, 1e-30, 1, cx)
        a, b = 0.0, h           # bisection to adjacent floats, the first crossing below -tiny
        n_half = 0
        while True:
            mid = 0.5 * (a + b)
            if mid <= a or mid >= b:
                break
            n_half += 1
            if below(mid):
                b = mid
            else:
                a = mid
        assert kind == R.EV_RELEASE
        assert below(r) and not below(np.nextafter(r, 0.0))
        signs = [below(b + i * np.spacing(b)) for i in range(-20, 21)]
        if signs == sorted(signs):          # monotone: one crossing there
            assert r == b
        else:
            flickers += 1
            assert abs(r - b) <= 8 * np.spacing(b)
        evals.append(cx[L.X_ROOT_EVALS])
        halvings.append(n_half)
    assert len(evals) > 100 and flickers < 0.1 * len(evals)
    assert np.mean(evals) < 0.5 * np.mean(halvings) and max(evals) < 4 * L.BISECTIONS


def _random_row(rng, h, scale):
    """A step's record: 1 to 4 segments, random split points and values (N)."""
    row = np.zeros(L.W_SIZE)
    ns = int(rng.integers(1, L.W_NSEG + 1))
    cuts = np.sort(rng.uniform(0.0, h, ns - 1))
    row[L.W_N] = ns
    for j in range(ns):
        row[1 + 3 * j] = 0.0 if j == 0 else cuts[j - 1]
        row[2 + 3 * j], row[3 + 3 * j] = rng.uniform(-scale, scale, 2)
    return row


@pytest.mark.parametrize("where", ["top", "foot"])
def test_a_free_ends_step_in_one_piece_is_the_stepped_one(where):
    """A free end's step taken in one piece (:func:`lattice._free_step`: the foot off the
    rock, the top with the block in flight near a vibrating horn on a free body) against the
    same step taken segment by segment by the end's closed form (:func:`lattice._stretch`),
    on 400 random records and states whose gaps range from far clear to closed: where the
    bounds clear the step, the sent record and the end's state (position, velocity; the
    block's and the body's) are the stepped step's to rounding; where the stepped step meets
    an event the bounds never clear it (they are rigorous), and they clear most of the steps
    whose gaps are wide."""
    rng = np.random.default_rng(11)
    h = TAU / 8
    top = R.Top(kind="mass", mass=0.005, force=F0, gravity=9.81, gap=1e-4, horn_gap=2e-4,
                horn_amplitude=2.2e-5, horn_frequency=16140.0, body_mass=1.2,
                body_acceleration=-5.0)
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=True, damping=315.0)
    end = R.WHERE_TOP if where == "top" else R.WHERE_FOOT
    ep = R._end_params(top, None) if where == "top" else R._end_params(None, foot)
    q, q0, acc = np.zeros(L.Q_SIZE), np.zeros(L.Q_SIZE), np.zeros(L.A_SIZE)
    events = np.zeros((2 * L.STEP_EVENTS, R.V_SIZE))
    cleared = met = wide = wide_cleared = 0
    for _ in range(400):
        st = np.zeros(R.S_SIZE)
        st[R.S_PHASE] = R.PH_FREE
        arr = _random_row(rng, h, 3000.0)
        reach = 2.0 * 3000.0 / Z * h            # the end's largest move over the step
        gap = reach * rng.choice([-0.2, 0.1, 0.5, 1.0, 2.0, 5.0]) * rng.uniform(0.5, 1.5)
        if where == "foot":
            st[R.S_W], st[R.S_SURFACE], st[R.S_DR] = 1e-4, 1e-4 + gap, 0.0
            if rng.uniform() < 0.3:             # the surface still relaxing
                st[R.S_RELAX_N], st[R.S_RELAX_T] = rng.uniform(-50.0, 50.0), -2e-6
        else:
            st[R.S_W], st[R.S_MASS_X] = 0.0, -gap
            st[R.S_MASS_V] = rng.uniform(-2.0, 2.0)
            st[R.S_BODY_X], st[R.S_BODY_V] = rng.uniform(-1e-6, 1e-6), rng.uniform(-0.1, 0.1)
            # the face (at E_HORN + body - A cos) from far above the block to just above it
            ep[R.E_HORN] = st[R.S_MASS_X] - 2.2e-5 - reach * rng.choice([0.0, 0.3, 3.0])
        clear_face = where == "foot" or (st[R.S_MASS_X] - ep[R.E_HORN] - 2.2e-5 > 2.0 * reach)
        t = rng.uniform(0.0, 1e-3)
        fast, slow = st.copy(), st.copy()
        dep_f, dep_s = np.zeros(L.W_SIZE), np.zeros(L.W_SIZE)
        cx = np.zeros(L.X_SIZE)
        cx[L.X_TINY_F], cx[L.X_TINY_W], cx[L.X_SPLIT] = 1e-13 * 4e3, 1e-13 * 4e3 * TAU / Z, 0.0
        cx[L.X_LAST_HORN] = cx[L.X_FREE_HORN] = -math.inf
        cx[L.X_EVENT_CAP] = 2 * L.STEP_EVENTS
        ok = L._free_step(end, ep, fast, Z, arr, t, h, cx, dep_f)
        code, n_ev = L._end_step(end, ep, slow, Z, arr, t, h, q, q0, acc, cx, events, 0, 1,
                                 dep_s)
        assert code == 0
        if gap > 1.5 * reach and clear_face:
            wide += 1
            wide_cleared += ok
        if not ok:
            np.testing.assert_array_equal(fast, st)         # nothing changed
            met += n_ev > 0
            continue
        cleared += 1
        assert n_ev == 0
        assert dep_f[L.W_N] == dep_s[L.W_N]
        np.testing.assert_allclose(dep_f, dep_s, rtol=1e-12, atol=1e-9)
        for k in (R.S_W, R.S_VEL, R.S_MASS_X, R.S_MASS_V, R.S_BODY_X, R.S_BODY_V, R.S_N):
            assert fast[k] == pytest.approx(slow[k], rel=1e-12, abs=1e-18), k
    assert cleared > 100 and met > 20 and wide_cleared > 0.9 * wide, (cleared, met, wide)


def test_the_free_ends_steps_in_one_piece_are_the_stepped_run():
    """The default chain (100 ms, the block and the horn, the body free) with free ends'
    steps taken in one piece where bounds clear them, and segment by segment: the same
    events to rounding (the chain is chaotic: its first 20), and most free steps taken in
    one piece."""
    from dataclasses import replace

    from ultradrill_cli import elastic_impact

    cfg = load_config(None, ["stem.model=elastic", "simulation.impact.duration=100 ms"])[0]
    p = replace(elastic_impact.rod_params(cfg, drilling.horn_motion(cfg))[0], sample_dt=0.0,
                sample_until=0.0)
    one = L.solve(p, cells=8)
    stepped = L.solve(p, cells=8, free_steps=False)
    assert stepped.counters["free_steps"] == 0
    assert one.counters["free_steps"] > 0.5 * one.counters["steps"]
    assert list(one.event_kind[:20]) == list(stepped.event_kind[:20])
    np.testing.assert_allclose(one.event_t[:20], stepped.event_t[:20], rtol=0, atol=1e-12)
    np.testing.assert_allclose(one.event_rows[:20, R.V_TOP_MASS_X],
                               stepped.event_rows[:20, R.V_TOP_MASS_X], rtol=0, atol=1e-12)


def test_how_far_a_steps_displacement_bows_from_its_chord():
    """The flight jump's margins (:func:`lattice._bow_range`): the displacement over a step
    with the velocity ``sign`` times a step's wave (up to four lines, jumps between them) less
    its chord, least and largest, against the integral sampled on a fine grid."""
    dt = 1.0
    rng = np.random.default_rng(11)
    for _ in range(200):
        ns = int(rng.integers(1, L.W_NSEG + 1))
        row = np.zeros(L.W_SIZE)
        row[L.W_N] = ns
        cuts = np.sort(rng.uniform(0.0, dt, ns - 1))
        for j in range(ns):
            row[1 + 3 * j] = 0.0 if j == 0 else cuts[j - 1]
            row[2 + 3 * j], row[3 + 3 * j] = rng.normal(0.0, 1.0, 2)
        sign = rng.choice([-2.0, 0.5])
        starts = row[1:1 + 3 * ns:3]
        t = np.union1d(np.linspace(0.0, dt, 200001), starts)   # the kinks sampled too
        j = np.searchsorted(starts, t, side="right") - 1
        s0 = starts[j]
        s1 = np.where(j + 1 < ns, row[1 + 3 * np.minimum(j + 1, ns - 1)], dt)
        va, vb = sign * row[2 + 3 * j], sign * row[3 + 3 * j]
        ends = np.append(starts[1:], dt)
        whole = np.concatenate([[0.0], np.cumsum(0.5 * sign * (row[2:2 + 3 * ns:3]
                                                               + row[3:3 + 3 * ns:3])
                                                 * (ends - starts))])
        u = t - s0             # the integral sampled: whole segments, then the part of one
        x = whole[j] + va * u + (vb - va) * u * u / (2.0 * (s1 - s0))
        dev = x - t * whole[-1] / dt
        lo, hi = L._bow_range(row, sign, dt)
        assert lo <= 0.0 <= hi
        assert lo == pytest.approx(dev.min(), abs=1e-8) and hi == pytest.approx(dev.max(), abs=1e-8)


def test_a_dip_inside_one_step_is_caught():
    """An event function that falls below 0 inside a step and is back above it by the step's
    end.  A line plus an exponential, a parabola, or both (:func:`lattice._dip`) against a
    dense sampling; the block passing just onto the top and off again within one step
    (sampled at the step's end only, the landing would be missed: it fires at the parabola's
    first root); the foot touching a surface that still springs back (both terms);
    the vibrating face passing just through the block within one step (its gap known by a
    bound on its curvature, then sampled)."""
    rng = np.random.default_rng(3)
    for _ in range(120):
        h = rng.uniform(0.5, 2.0)
        g0, g1 = rng.uniform(-0.2, 1.0, size=2)
        s = np.linspace(0.0, h, 400001)
        pick = rng.random()
        if pick < 0.33:
            c, lam, kap = rng.uniform(-2, 2), rng.uniform(0.01, 30) / h, 0.0
            x = lam * h
            f = g0 + (g1 - g0) * s / h + c * (np.expm1(-lam * s) - np.expm1(-x) * s / h)
        elif pick < 0.67:
            c, lam, kap = 0.0, 0.0, rng.uniform(-5, 5)
            f = g0 + (g1 - g0) * s / h + 0.5 * kap * s * (s - h)
        else:       # both (the touch on a surface still relaxing, :func:`lattice._dip2`)
            c, lam, kap = rng.uniform(-2, 2), rng.uniform(0.01, 30) / h, rng.uniform(-5, 5)
            x = lam * h
            f = (g0 + (g1 - g0) * s / h + c * (np.expm1(-lam * s) - np.expm1(-x) * s / h)
                 + 0.5 * kap * s * (s - h))
        sm, vm = L._dip(g0, g1, c, lam, kap, h)
        if sm > 0:      # an inner minimum: the least on the step, with the ends
            assert 0 < sm < h and vm == pytest.approx(np.interp(sm, s, f), abs=1e-9)
            assert min(vm, g0, g1) == pytest.approx(f.min(), abs=1e-9)
        elif c != 0 and kap != 0 and f.min() > 0:
            pass        # both terms: an inner minimum above 0 need not be found (a bound)
        else:
            assert f[1:-1].min() >= min(g0, g1) - 1e-12       # least at an end
    h, v0 = TAU / 32, 1.0
    # the block over the top: gap = delta - v0 s + (v0 / h) s^2, least -v0 h / 8 at h / 2
    top = R.Top(kind="mass", mass=0.005, velocity=0.0, force=0.0, gravity=0.0)
    ep = R._end_params(top, None)
    delta = v0 * h / 8
    st = np.zeros(R.S_SIZE)
    st[R.S_PHASE], st[R.S_MASS_X], st[R.S_MASS_V] = R.PH_FREE, -delta, v0
    q, q0, cx = np.zeros(L.Q_SIZE), np.zeros(L.Q_SIZE), np.zeros(L.X_SIZE)
    a1 = -v0 * Z / h                # the arriving wave pulls the top down: w = (v0 / h) s^2
    L._top_at(ep, st, Z, 0.0, a1, 0.0, 0.0, q0)
    L._top_at(ep, st, Z, 0.0, a1, h, 0.0, q)
    assert q0[L.Q_G0] > 0 and q[L.Q_G0] > 0         # clear at both ends of the step
    r, kind = L._fires(R.WHERE_TOP, ep, st, Z, 0.0, a1, h, 0.0, q, q0, 1e-30, 1e-30, 1, cx)
    assert kind == R.EV_CONTACT and cx[L.X_DIPS] == 1
    assert r == pytest.approx(h * (1 - math.sqrt(0.5)) / 2, rel=1e-9)
    # the face at its lowest in mid-step, the block at rest just above that: the face's gap
    # X - face = A cos(w (s - h/2)) - (A - delta) dips to -delta at h / 2
    amp, freq = 22e-6, 16140.0
    w = 2 * math.pi * freq
    top = R.Top(kind="mass", mass=0.005, velocity=0.0, force=0.0, gravity=0.0, horn_gap=1e-3,
                horn_amplitude=amp, horn_frequency=freq, horn_phase=-w * h / 2 - math.pi)
    ep = R._end_params(top, None)
    delta = amp * w * w * h * h / 64
    st = np.zeros(R.S_SIZE)
    st[R.S_PHASE], st[R.S_MASS_X], st[R.S_W] = R.PH_FREE, ep[R.E_HORN] + amp - delta, 1.0
    L._top_at(ep, st, Z, 0.0, 0.0, 0.0, 0.0, q0)
    L._top_at(ep, st, Z, 0.0, 0.0, h, 0.0, q)
    assert q0[L.Q_G1] > 0 and q[L.Q_G1] > 0
    s = np.linspace(0, h, 10001)
    face = ep[R.E_HORN] - amp * np.cos(w * s + top.horn_phase)
    assert (st[R.S_MASS_X] - face).min() == pytest.approx(-delta, rel=1e-6)
    cx[:] = 0.0
    r, kind = L._fires(R.WHERE_TOP, ep, st, Z, 0.0, 0.0, h, 0.0, q, q0, 1e-30, 1e-30, 1, cx)
    assert kind == R.EV_HORN and cx[L.X_DIPS] == 1
    root = h / 2 - math.acos(1 - delta / amp) / w     # the first crossing
    assert r == pytest.approx(root, rel=1e-9)
    # the foot leaving a rock whose surface still springs back (the dashpot's relaxation,
    # M68) faster than the foot at first: the gap dips to -1e-12 m inside the step and is
    # clear at both its ends; the first crossing against a dense sampling
    c_dash = 315.0
    foot = R.Foot(kind="rock", k1=K1, k2=K2, threshold=FC, removal=True, damping=c_dash)
    ep = R._end_params(None, foot)
    lam, depth = K2 / c_dash, 2e-9
    d0, d1 = -0.3 * Z * depth * lam, -0.1 * Z * depth * lam * lam
    s = np.linspace(0.0, h, 400001)
    f = -2 * (d0 * s + 0.5 * d1 * s * s) / Z + depth * np.exp(-lam * s)
    w0 = f.min() + 1e-12
    st = np.zeros(R.S_SIZE)
    st[R.S_PHASE], st[R.S_W], st[R.S_RELAX_N] = R.PH_FREE, w0, depth * K2
    L._foot_at(ep, st, Z, d0, d1, 0.0, 0.0, q0)
    L._foot_at(ep, st, Z, d0, d1, h, 0.0, q)
    assert q0[L.Q_G0] > 5e-11 and q[L.Q_G0] > 5e-11
    cx[:] = 0.0
    r, kind = L._fires(R.WHERE_FOOT, ep, st, Z, d0, d1, h, 0.0, q, q0, 1e-30, 1e-30, 1, cx)
    assert kind == R.EV_CONTACT and cx[L.X_DIPS] == 1
    assert r == pytest.approx(s[np.argmax(f - w0 < 0)], abs=2 * h / 400000)
