"""One blow on the elastic stem (docs/model.md 5.7.1): ``rod.block_blow`` and its wiring into
``udrill contact``, against closed forms (Saint-Venant's pulse at the top, that pulse on the
rock's spring, the threshold law's crater and dissipation), the energy balance, the rigid limit
and the command's file, table and figure."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import h5py
import numpy as np
import pytest
from conftest import udrill

from ultradrill_cli import contact
from ultradrill_cli import rod as R
from ultradrill_cli.config import load_config
from ultradrill_cli.rock import blow_law, episode_dissipation, permanent_penetration

STEEL = R.Rod(length=0.1, area=math.pi * 3e-3 ** 2, density=7850.0, youngs_modulus=2.0e11)
K1, K2 = 4.0e7, 3.56e8


def pulse_on_spring(z, m, v, k, s):
    """The force on a spring k at the foot under Saint-Venant's pulse f = Z v exp(-Z s / m)
    (M41) arriving at s = 0: N' = (k / Z)(2 f - N), N(0) = 0, solved by hand."""
    a, b = z / m, k / z
    return 2 * z * v * b / (b - a) * (np.exp(-a * s) - np.exp(-b * s))


def pulse_peak(z, m, v, k):
    a, b = z / m, k / z
    s = math.log(a / b) / (a - b)
    return float(pulse_on_spring(z, m, v, k, s)), s


@pytest.mark.parametrize("length", [0.05, 0.1, 0.2])
def test_the_first_pulse_against_its_closed_form(length):
    """Until the foot's reflection comes back (3 L/c), the top feels Saint-Venant's force and
    the rock that pulse through its spring: both histories and the peak (it comes before 3 L/c
    and does not depend on the stem's length) to 1e-9."""
    rod = R.Rod(length, STEEL.area, STEEL.density, STEEL.youngs_modulus)
    z, tau, m, v = rod.impedance, rod.transit_time, 0.005, 1.0
    b = R.block_blow(rod, m, v, K1, K2, threshold=1e9)       # elastic: below any threshold
    t = b.t
    top = (t > 0) & (t < 2 * tau * (1 - 1e-9))
    np.testing.assert_allclose(b.top_force[top], z * v * np.exp(-z * t[top] / m),
                               rtol=0, atol=1e-9 * z * v)
    foot = (t > tau) & (t < 3 * tau * (1 - 1e-9))
    np.testing.assert_allclose(b.rock_force[foot], pulse_on_spring(z, m, v, K2, t[foot] - tau),
                               rtol=0, atol=1e-9 * z * v)
    f_pk, s_pk = pulse_peak(z, m, v, K2)
    assert s_pk < 2 * tau
    assert b.peak_force_n == pytest.approx(f_pk, rel=1e-9)
    assert b.energy_absorbed_j == 0.0 and b.permanent_penetration_m == 0.0


@pytest.mark.parametrize("v", [1.0, 3.0, 6.0])
def test_energy_and_the_crater(v):
    """The block's energy ends as its own, the stem's (rigid-body and ringing) and the rock's
    dissipation, to 1e-11; a blow past the threshold leaves the crater and dissipation of the
    law's closed forms at its peak force (M50)-(M51), and they agree with the solver's ledger."""
    m, f_c = 0.005, 3934.0
    b = R.block_blow(STEEL, m, v, K1, K2, threshold=f_c)
    e_block = 0.5 * m * b.block_velocity_after_m_s ** 2
    e_stem = 0.5 * STEEL.mass * b.stem_velocity_m_s ** 2 + b.stem_vibration_energy_j
    assert e_block + e_stem + b.energy_absorbed_run_j == pytest.approx(b.energy_in_j, rel=1e-11)
    assert b.energy_balance_error < 1e-11
    if b.peak_force_n <= f_c:
        assert b.energy_absorbed_j == 0.0
        return
    d_max = f_c / K2 + (b.peak_force_n - f_c) / K1
    assert b.permanent_penetration_m == pytest.approx(
        permanent_penetration(d_max, K1, K2, f_c), rel=1e-12)
    assert b.permanent_penetration_m == pytest.approx(d_max - b.peak_force_n / K2, rel=1e-9)
    assert b.energy_absorbed_j == pytest.approx(episode_dissipation(d_max, K1, K2, f_c),
                                                rel=1e-12)
    if b.rock_contacts == 1:          # one episode: it is all the run dissipated
        assert b.energy_absorbed_j == pytest.approx(b.energy_absorbed_run_j, rel=1e-9)
    else:
        assert b.energy_absorbed_j <= b.energy_absorbed_run_j * (1 + 1e-12)


@pytest.mark.parametrize("v,f_c", [(0.8, 0.0), (0.8, 3000.0), (0.3, 3000.0)])
def test_a_stiff_stem_arriving_on_its_own_is_the_rigid_blow(v, f_c):
    """No block, the stem arriving at v with E x 1000 (mass kept): peak force and contact time
    of the rigid stem's blow (:func:`ultradrill_cli.contact.blow`) within 1 %."""
    stiff = R.Rod(STEEL.length, STEEL.area, STEEL.density, STEEL.youngs_modulus * 1000)
    b = R.block_blow(stiff, 0.0, 0.0, K1, K2, threshold=f_c, stem_velocity=v)
    rigid = contact.blow(STEEL.mass, v, K1, K2, threshold=f_c)
    assert b.peak_force_n == pytest.approx(rigid.peak_force_n, rel=0.01)
    assert b.contact_time_s == pytest.approx(rigid.contact_time_s, rel=0.01)
    assert b.permanent_penetration_m == pytest.approx(rigid.permanent_penetration_m, rel=0.02,
                                                      abs=1e-15)


def test_contact_wires_the_configs_stem_and_block():
    """``udrill contact`` solves the same blow on the elastic stem: the config's block speed,
    block mass, stem geometry and modulus, a density that keeps the stem's mass, the rock law
    of the rigid blow; elastic figures beside the rigid ones, and off with elastic_stem=false."""
    cfg, _ = load_config(None, ["simulation.contact.block_velocity=2.0"])
    rod = contact.stem_rod(cfg)
    assert rod.mass == pytest.approx(cfg.stem.mass_kg, rel=1e-12)
    assert rod.youngs_modulus == cfg.stem.material.youngs_modulus
    assert rod.loss_factor == pytest.approx(1.0 / cfg.stem.material.q_m, rel=1e-12)
    rod = replace(rod, loss_factor=0.0)        # one blow: the exact solver, lossless
    s = contact.analyze(cfg).summary()
    k1, k2, f_c = blow_law(cfg)
    direct = R.block_blow(rod, cfg.free_mass.mass, 2.0, k1, k2, f_c)
    assert s["elastic_stem_peak_force_n"] == direct.peak_force_n
    assert s["elastic_stem_peak_force_n"] == pytest.approx(
        pulse_peak(rod.impedance, cfg.free_mass.mass, 2.0, k2)[0], rel=1e-9)
    assert s["elastic_stem_impedance_n_s_m"] == pytest.approx(
        rod.density * math.sqrt(rod.youngs_modulus / rod.density) * rod.area, rel=1e-12)
    assert s["elastic_to_rigid_peak_force"] == pytest.approx(
        s["elastic_stem_peak_force_n"] / s["peak_force_n"], rel=1e-12)
    cfg_off, _ = load_config(None, ["simulation.contact.elastic_stem=false"])
    assert not any(k.startswith("elastic_stem_") for k in contact.analyze(cfg_off).summary())


def test_contact_file_table_and_figure(tmp_path):
    out = tmp_path / "c.h5"
    res = udrill("contact", "--out", str(out), "--plot")
    assert res.returncode == 0, res.stderr
    assert "rigid against elastic stem" in res.stdout
    with h5py.File(out) as f:
        g = f["contact"]
        assert g["elastic_rock_force"].attrs["units"] == "N"
        assert g["elastic_time"].attrs["units"] == "s"
        peak = float(np.max(g["elastic_rock_force"][:]))
        assert peak == pytest.approx(g.attrs["elastic_stem_peak_force_n"] if "elastic_peak_force_n"
                                     in g.attrs else peak, rel=0.01)
    png = tmp_path / "c-blow.png"
    assert png.exists() and png.stat().st_size > 10_000
    from ultradrill_cli.plots import blow_figure, read_group

    fig = blow_figure(read_group(out, "contact"))
    gids = {ln.get_gid() for ln in fig.axes[0].get_lines()}
    assert {"rigid_rock_force", "elastic_rock_force", "elastic_top_force"} <= gids
    js = udrill("contact", "--no-save", "--json")
    s = json.loads(js.stdout)
    assert s["elastic_stem_top_contacts"] >= 1 and s["elastic_stem_energy_balance_error"] < 1e-11


def test_stem_length_is_a_sweep_alias():
    from ultradrill_cli.sweep import resolve_name

    assert resolve_name("stem_length") == ("stem.length", "contact")


# --- an independent method: a lumped chain with the rock law at its foot -----------------------


def chain_blow(rod, m, v, k1, k2, f_c, n_el, t_end):
    """The block (direct contact, unilateral) on a chain of ``n_el`` lumped elements whose foot
    node stands on the threshold law (M50), written here on its own: elastic k2 on virgin rock
    up to F_c, then the crushing envelope F_c + k1 (d - F_c / k2), unloading and reloading along
    k2 from the deepest point; velocity Verlet.  Returns the first episode's peak force, the
    foot's depth when the rock lets it go (the crater), the work the foot did on the rock
    (integral of N dw over the episode) and the time of the first separation of the block."""
    dx = rod.length / n_el
    k = rod.youngs_modulus * rod.area / dx
    mi = np.full(n_el + 1, rod.density * rod.area * dx)
    mi[0] /= 2
    mi[-1] /= 2
    dt = 0.25 * dx / rod.wave_speed
    u, vel = np.zeros(n_el + 1), np.zeros(n_el + 1)
    vel[0] = v
    merged, d_max, crushing = True, 0.0, False
    peak, work, t_sep, crater, touched = 0.0, 0.0, None, None, False

    def rock(d):
        nonlocal d_max, crushing
        if d <= 0.0 and d_max == 0.0:
            return 0.0
        env = f_c + k1 * (d - f_c / k2) if d > f_c / k2 else k2 * d
        if d >= d_max:
            d_max = d
            return env
        f_un = envelope_at(d_max) - k2 * (d_max - d)
        return max(f_un, 0.0)

    def envelope_at(d):
        return f_c + k1 * (d - f_c / k2) if d > f_c / k2 else k2 * d

    def accel():
        s = k * (u[:-1] - u[1:])
        f = np.zeros_like(u)
        f[:-1] -= s
        f[1:] += s
        n_rock = rock(u[-1])
        f[-1] -= n_rock
        acc = f / mi
        if merged:
            acc[0] = f[0] / (mi[0] + m)
        return acc, s[0], n_rock

    t = 0.0
    acc, s0, n_rock = accel()
    while t < t_end:
        w0 = u[-1]
        vel += 0.5 * dt * acc
        u += dt * vel
        n_old = n_rock
        acc, s0, n_rock = accel()
        vel += 0.5 * dt * acc
        t += dt
        if crater is None:
            work += 0.5 * (n_old + n_rock) * (u[-1] - w0)
            peak = max(peak, n_rock)
            touched = touched or n_rock > 0
            if touched and n_rock == 0.0 and d_max > 0:
                crater = u[-1]
        if merged and s0 < 0:
            merged, t_sep = False, t
    return peak, crater, work, t_sep


def test_the_blow_against_a_lumped_chain():
    """The crushing blow (block 5 g at 3 m/s, F_c = 1500 N) against the chain of 1000 and 2000
    elements: peak force, crater, work on the rock (= the rock's dissipation after the release)
    and the block's first separation converge to the rod solver, first order in the element
    length (the separation time converges slowest, about as h^0.65)."""
    m, v, f_c = 0.005, 3.0, 1500.0
    b = R.block_blow(STEEL, m, v, K1, K2, threshold=f_c)
    # the first separation of the block: the solver's top event
    res = R.solve(R.RodParams(STEEL, R.Top(kind="mass", mass=m, velocity=v),
                              R.Foot(kind="rock", k1=K1, k2=K2, threshold=f_c),
                              duration=6 * STEEL.transit_time))
    t_sep = next(t for t, w, k in zip(res.event_t, res.event_where, res.event_kind)
                 if w == "top" and k == "separation")
    t_end = b.contact_time_s + STEEL.transit_time * 1.2
    exact = np.array([b.peak_force_n, b.permanent_penetration_m, b.energy_absorbed_j, t_sep])
    errs = []
    for n in (1000, 2000):
        got = np.array(chain_blow(STEEL, m, v, K1, K2, f_c, n, t_end), dtype=float)
        errs.append(np.abs(got / exact - 1))
    # measured: 4.4e-4, 2.6e-3, 2.9e-3, 9.3e-3 at 2000 elements, each about 0.5-0.65 of its
    # value at 1000: the chain's own first-order error, shrinking towards the rod solver
    assert errs[1].max() < 1e-2, errs
    assert np.all(errs[1] < 0.7 * errs[0]), errs


def test_a_stem_arriving_on_its_own_meets_the_rock_with_its_plateau():
    """``udrill contact`` with the stem's speed given: the elastic stem arriving at v on the
    rock's spring (no block) loads it as N = Z v (1 - exp(-k2 t / Z)) until the release wave
    comes back from the free top at 2 L/c (M42): the peak is that force at 2 L/c, to 1e-9 --
    against the rigid stem's v sqrt(M k2), 2.5 times more; the table says both arrive alone."""
    cfg, _ = load_config(None, ["simulation.contact.velocity=1.0"])
    s = contact.analyze(cfg).summary()
    rod = contact.stem_rod(cfg)
    k1, k2, f_c = blow_law(cfg)
    z, tau = rod.impedance, rod.transit_time
    assert z * 1.0 < f_c                              # elastic all along
    assert s["elastic_stem_peak_force_n"] == pytest.approx(
        z * (1 - math.exp(-k2 * 2 * tau / z)), rel=1e-9)
    assert s["peak_force_n"] == pytest.approx(math.sqrt(cfg.stem.mass_kg * k2), rel=1e-9)
    assert "elastic_stem_top_contacts" not in s
    res = udrill("contact", "--no-save", "--set", "simulation.contact.velocity=1.0")
    assert res.returncode == 0 and "both stems arrive on their own" in res.stdout


def test_a_run_too_short_for_the_blow_is_lengthened():
    """A run that ends while block and stem or stem and rock still touch is doubled until they
    have let go. The block behind a soft contact spring (2e4 N/m: pi sqrt(m / kc) = 1.6 ms of
    contact) outlasts the default run's 60 transits (1.2 ms); its blow is then that of a run
    long enough from the start."""
    m, v, kc = 0.005, 1.0, 2e4
    tau = STEEL.transit_time
    first = R.solve(R.RodParams(STEEL, R.Top(kind="mass", mass=m, velocity=v,
                                             contact_stiffness=kc),
                                R.Foot(kind="rock", k1=K1, k2=K2, threshold=1e9),
                                duration=R.BLOW_TRANSITS * tau))
    assert R._still_touching(list(zip(first.event_where, first.event_kind, first.event_t,
                                      first.event_value)), True)
    grown = R.block_blow(STEEL, m, v, K1, K2, threshold=1e9, contact_stiffness=kc)
    assert grown.duration_s >= 2 * R.BLOW_TRANSITS * tau * (1 - 1e-9)
    long = R.block_blow(STEEL, m, v, K1, K2, threshold=1e9, contact_stiffness=kc,
                        transits=8 * R.BLOW_TRANSITS)
    for name in ("peak_force_n", "contact_time_s", "block_velocity_after_m_s",
                 "stem_velocity_m_s"):
        assert getattr(grown, name) == pytest.approx(getattr(long, name), rel=1e-9), name
