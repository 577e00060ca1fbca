"""The transducer model against exact results and an independent finite-element reference."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fe_reference import FEModel
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from ultradrill_cli import transducer as T
from ultradrill_cli.config import EPS0, load_config

STEEL = dict(rho=7850.0, modulus=2.0e11)


def cfg_with(*sets):
    return load_config(None, list(sets))[0]


def bar_config(t=0.005, q=None, tan_delta=0.0, n=1):
    """A single free ceramic bar (one ring, nothing else), optionally lossless."""
    sets = [
        "transducer.bolt=null", "transducer.back_mass=null", "transducer.horn=[]",
        f"transducer.stack.rings={n}", f"transducer.stack.thickness={t}",
        "transducer.stack.inner_diameter=0",
        f"transducer.stack.material.q_m={'null' if q is None else q}",
        f"transducer.stack.material.tan_delta={tan_delta}",
    ]
    return cfg_with(*sets)


# --------------------------------------------------------------------------- two-ports


def test_uniform_free_free_rod_resonances_at_n_c_over_2L():
    # free at both ends: F1 = F2 = 0 needs B = j Z0 sin(kl) = 0, i.e. f = n c / 2L
    length, area = 0.2, 1e-4
    c = math.sqrt(STEEL["modulus"] / STEEL["rho"])

    def b_over_z0(f):
        _, b, _, _ = T.rod(2 * math.pi * f, STEEL["rho"], STEEL["modulus"], area, length)
        return (b / 1j).real / (area * math.sqrt(STEEL["rho"] * STEEL["modulus"]))

    for n in (1, 2, 3):
        exact = n * c / (2 * length)
        root = optimize.brentq(b_over_z0, exact * 0.97, exact * 1.03, xtol=1e-12)
        assert root == pytest.approx(exact, rel=1e-12)


def test_cascade_of_pieces_equals_whole_rod():
    om = 2 * math.pi * np.array([1e3, 16e3, 51e3])
    whole = T.rod(om, 7850, 2e11 * (1 + 1j / 500), 1e-4, 0.1)
    piece = T.rod(om, 7850, 2e11 * (1 + 1j / 500), 1e-4, 0.1 / 7)
    prod = piece
    for _ in range(6):
        prod = T.matmul(prod, piece)
    for x, y in zip(whole, prod):
        np.testing.assert_allclose(x, y, rtol=1e-11, atol=1e-11 * np.abs(whole[1]).max())


def test_rod_stays_finite_where_sin_kl_vanishes():
    # eq. 1's impedance-matrix form Z_C = Z0 / (j sin kl) has a pole here; the transfer matrix
    # does not, and the impedance curve passes through without NaN or inf
    c = math.sqrt(2e11 / 7850)
    f = c / (2 * 0.1)
    a, b, c_, d = T.rod(2 * math.pi * np.array([f]), 7850, 2e11, 1e-4, 0.1)
    assert np.all(np.isfinite([a, b, c_, d]))
    assert abs(a[0] + 1) < 1e-12  # cos(pi)


@pytest.mark.parametrize("shape", ["conical", "exponential"])
def test_horn_two_ports_are_reciprocal_and_lossy_ones_too(shape):
    om = 2 * math.pi * np.linspace(1e3, 60e3, 50)
    for q in (None, 300.0):
        mod = 1.14e11 * (1 + (1j / q if q else 0))
        a, b, c, d = T.horn(om, 4430, mod, 0.017, 0.006, 0.05, shape)
        np.testing.assert_allclose(a * d - b * c, 1.0, rtol=1e-9)


@pytest.mark.parametrize("shape", ["conical", "exponential"])
def test_horn_against_finely_cut_stepped_approximation(shape):
    om = 2 * math.pi * np.array([8e3, 16e3, 33e3])
    rho, mod, r1, r2, length = 4430.0, 1.14e11 * (1 + 1j / 2000), 0.017, 0.006, 0.05
    exact = T.horn(om, rho, mod, r1, r2, length, shape)
    seg = T.Segment("h", rho, mod, r1, r2, length, shape)
    errors = []
    for n in (50, 100, 200, 400):
        s = (np.arange(n) + 0.5) * length / n
        radii = seg.radius_at(s)
        prod = None
        for r in radii:
            t = T.rod(om, rho, mod, math.pi * r * r, length / n)
            prod = t if prod is None else T.matmul(prod, t)
        # dimensionless form [[A, B/Zr], [C Zr, D]], Zr = sqrt(|B/C|) of the exact matrix
        zr = np.sqrt(np.abs(exact[1] / exact[2]))
        scale = [1, 1 / zr, zr, 1]
        diff = np.max([np.abs(x - y) * w for x, y, w in zip(prod, exact, scale)], axis=0)
        size = np.max([np.abs(y) * w for y, w in zip(exact, scale)], axis=0)
        errors.append(float(np.max(diff / size)))
    assert errors[-1] < 1e-4
    # midpoint steps converge as 1/n^2: each halving of the step cuts the error by ~4
    ratios = [errors[i] / errors[i + 1] for i in range(len(errors) - 1)]
    assert all(3.5 < r < 4.5 for r in ratios), ratios


def test_nearly_uniform_cone_is_the_rod():
    om = 2 * math.pi * np.array([16e3])
    cone = T.horn(om, 7850, 2e11, 0.01, 0.01 * (1 + 1e-7), 0.1, "conical")
    rod = T.rod(om, 7850, 2e11, math.pi * 0.01**2, 0.1)
    for x, y in zip(cone, rod):
        assert abs(x[0] - y[0]) <= 1e-5 * (abs(y[0]) + 1e-12) + 1e-12


def test_three_section_frequency_equation():
    # free-free stepped rod, three sections: Z1 t1 + Z2 t2 + Z3 t3 - (Z1 Z3 / Z2) t1 t2 t3 = 0
    cfg = cfg_with(
        "transducer.horn[0].length=30 mm", "transducer.horn[1].shape=uniform",
        "transducer.horn[1].diameter=20 mm", "transducer.horn[1].diameter_end=null",
        "transducer.horn[1].length=40 mm", "transducer.horn[2].length=60 mm",
        "transducer.horn[2].material=al7075", "transducer.horn[0].material.q_m=null",
        "transducer.horn[1].material.q_m=null", "transducer.horn[2].material.q_m=null",
    )
    model = T.build_model(cfg.transducer)
    secs = model.front

    def freq_eq(f):
        om = 2 * math.pi * f
        total = 0.0
        zs, ts = [], []
        for s in secs:
            z0 = math.pi * s.r1**2 * math.sqrt(s.rho * s.modulus.real)
            zs.append(z0)
            ts.append(math.tan(om * math.sqrt(s.rho / s.modulus.real) * s.length))
        total = (zs[0] * ts[0] + zs[1] * ts[1] + zs[2] * ts[2]
                 - zs[0] * zs[2] / zs[1] * ts[0] * ts[1] * ts[2])
        cos_prod = 1.0
        for s in secs:
            cos_prod *= math.cos(om * math.sqrt(s.rho / s.modulus.real) * s.length)
        return total * cos_prod  # free of the tangent's poles

    def chain_force(f):
        # the solver's fold of the horn chain, free tip: force at its back face per unit tip
        # velocity vanishes at the free-free resonances
        fh, _ = T._fold_front(model, np.array([2 * math.pi * f]))
        return (fh[0] / 1j).real

    def roots_of(fun):
        f = np.linspace(2e3, 100e3, 9801)
        vals = np.array([fun(x) for x in f])
        return [optimize.brentq(fun, f[i], f[i + 1], xtol=1e-9)
                for i in range(len(f) - 1) if vals[i] * vals[i + 1] < 0]

    solver_roots = roots_of(chain_force)
    equation_roots = roots_of(freq_eq)
    assert len(solver_roots) >= 4
    np.testing.assert_allclose(solver_roots, equation_roots, rtol=1e-10)


# --------------------------------------------------------------------------- ceramic bar


def test_free_ceramic_bar_antiresonance_and_ieee176_coupling():
    t = 0.005
    cfg = bar_config(t=t)
    pm = cfg.transducer.stack.material
    res = T.analyze(cfg.model_copy(update={"drive": cfg.drive.model_copy(
        update={"frequency_band": (2.5e5, 4.5e5)})}))
    k33 = pm.d33 / math.sqrt(pm.s33_e * pm.eps33_t_rel * EPS0)
    s33d = pm.s33_e * (1 - k33**2)
    vd = 1 / math.sqrt(pm.density * s33d)
    fr, fa = res.figures["resonance_hz"], res.figures["antiresonance_hz"]
    assert fa == pytest.approx(vd / (2 * t), rel=1e-10)
    k_ieee = math.sqrt(math.pi / 2 * fr / fa * math.tan(math.pi / 2 * (fa - fr) / fa))
    assert k_ieee == pytest.approx(k33, abs=1e-9)
    # and sqrt(1 - fr^2/fa^2) (the effective coupling) is not k33
    assert abs(res.figures["k_eff"] - k33) > 0.03


def test_ceramic_bar_capacitance_at_low_frequency_is_free_capacitance():
    cfg = bar_config()
    model = T.build_model(cfg.transducer)
    pm = cfg.transducer.stack.material
    area = math.pi * cfg.transducer.stack.diameter**2 / 4
    ct = pm.eps33_t_rel * EPS0 * area / cfg.transducer.stack.thickness
    z = T.impedance(model, np.array([10.0]))[0]
    assert (1 / (1j * 2 * math.pi * 10 * z)).real == pytest.approx(ct, rel=1e-6)


# --------------------------------------------------------------------------- whole transducer


@pytest.mark.parametrize("connection", ["parallel", "series"])
def test_prototype_against_finite_elements(connection):
    cfg = cfg_with(f"transducer.bolt.connection={connection}")
    model = T.build_model(cfg.transducer)
    freqs = [14e3, 15.5e3, 16.1e3, 17e3, 18e3]
    zt = T.impedance(model, np.array(freqs))
    errs = []
    for h in (4e-4, 2e-4):
        fe = FEModel(cfg.transducer, h)
        errs.append(np.array([abs(fe.impedance(f)[0] - z) / abs(z) for f, z in zip(freqs, zt)]))
    assert np.all(errs[1] < 1e-3)
    ratio = errs[0] / errs[1]
    assert np.all((ratio > 3.5) & (ratio < 4.5)), ratio  # h^2 convergence to the same answer


def test_exponential_horn_and_loads_against_finite_elements():
    cfg = cfg_with("transducer.horn[1].shape=exponential",
                   "transducer.front_load={resistance: 50, mass: 2 g, stiffness: 1e5}",
                   "transducer.back_load={resistance: 5}")
    model = T.build_model(cfg.transducer)
    fe = FEModel(cfg.transducer, 1e-4)
    for f in (13e3, 16e3, 19e3):
        z = T.impedance(model, np.array([f]))[0]
        assert abs(fe.impedance(f)[0] - z) / abs(z) < 1e-4


@pytest.mark.parametrize("shape", ["catenoidal", "gaussian"])
def test_new_horn_shapes_against_finite_elements(shape):
    cfg = cfg_with(f"transducer.horn[1].shape={shape}",
                   "transducer.front_load={resistance: 50, mass: 2 g, stiffness: 1e5}")
    model = T.build_model(cfg.transducer)
    fe = FEModel(cfg.transducer, 1e-4)
    for f in (13e3, 16e3, 19e3):
        z = T.impedance(model, np.array([f]))[0]
        assert abs(fe.impedance(f)[0] - z) / abs(z) < 1e-4


def test_series_and_parallel_bolt_differ_and_both_are_physical():
    figs = {}
    for conn in ("series", "parallel"):
        cfg = cfg_with(f"transducer.bolt.connection={conn}")
        res = T.analyze(cfg)
        figs[conn] = res.figures
        assert np.all(res.z.real > 0)
        assert 0 < res.figures["k_eff"] < 1
        assert res.figures["q_m"] > 1
    assert abs(figs["series"]["resonance_hz"] - figs["parallel"]["resonance_hz"]) > 50
    # the bolt in parallel stiffens the back part; in series it is a mass-spring behind it
    assert figs["series"]["mass_kg"] == pytest.approx(figs["parallel"]["mass_kg"], rel=1e-12)


@settings(max_examples=25, deadline=None)
@given(
    rings=st.integers(1, 8),
    thickness=st.floats(2e-3, 8e-3),
    horn_len=st.floats(0.02, 0.12),
    d_end=st.floats(0.006, 0.03),
    q=st.floats(20, 5000),
    conn=st.sampled_from(["parallel", "series"]),
    shape=st.sampled_from(["uniform", "conical", "exponential", "catenoidal", "gaussian"]),
)
def test_passivity_and_reciprocity(rings, thickness, horn_len, d_end, q, conn, shape):
    sets = [f"transducer.stack.rings={rings}", f"transducer.stack.thickness={thickness}",
            f"transducer.horn[2].length={horn_len}", f"transducer.bolt.connection={conn}",
            f"transducer.horn[1].shape={shape}", f"transducer.horn[1].diameter_end={d_end}",
            f"transducer.horn[2].diameter={d_end}", f"transducer.stack.material.q_m={q}"]
    if shape == "uniform":
        sets[-3:-2] = ["transducer.horn[1].diameter_end=null"]
        sets[-2] = "transducer.horn[2].diameter=34 mm"
    model = T.build_model(cfg_with(*sets).transducer)
    f = np.linspace(1e3, 60e3, 3001)
    z = T.impedance(model, f)
    assert np.all(z.real > 0)  # passive: it absorbs power at every frequency
    y11, y12, y21, y22 = T.port_admittance(model, f)
    np.testing.assert_allclose(y12, -y21, rtol=1e-8, atol=1e-12 * np.abs(y21).max())
    assert np.all(-y22.real > 0)  # the tip, shorted, absorbs power (F pushes, v_tip points away)


def test_symmetric_transducer_has_its_node_at_the_centre_and_unit_gain():
    cfg = cfg_with("transducer.bolt=null", "transducer.back_mass.inner_diameter=0",
                   "transducer.back_mass.length=40 mm", "transducer.stack.rings=2",
                   "transducer.horn=[{shape: uniform, material: steel_45, length: 40 mm, "
                   "diameter: 34 mm}]", "drive.frequency_band=[20 kHz, 40 kHz]")
    res = T.analyze(cfg)
    centre = 0.040 + cfg.transducer.stack.thickness
    assert res.figures["nodal_plane_m"] == pytest.approx(centre, abs=1e-6)
    assert res.figures["horn_gain"] == pytest.approx(1.0, rel=1e-6)


def test_mode_shape_is_continuous_and_free_at_the_ends():
    cfg = cfg_with()
    model = T.build_model(cfg.transducer)
    res = T.analyze(cfg)
    z, disp, force, _ = T.mode_shape(model, res.figures["resonance_hz"], 40)
    # free faces carry no force; the force is continuous through every interface
    scale = np.abs(force).max()
    assert abs(force[-1]) < 1e-9 * scale
    # with the parallel bolt the main path's back face carries the bolt's force, not zero
    same = np.nonzero(np.diff(z) == 0)[0]
    for i in same:
        assert abs(force[i] - force[i + 1]) < 1e-9 * scale
        assert abs(disp[i] - disp[i + 1]) < 1e-9 * np.abs(disp).max()


def test_reference_design_matches_paper_figure_4():
    res = T.analyze(cfg_with())
    assert res.figures["resonance_hz"] == pytest.approx(16140, rel=0.005)
    assert res.figures["min_impedance_ohm"] == pytest.approx(23, rel=0.20)
    assert res.status == 0
    # the paper's Fig. 4 and Table 4 values sit in their own block, not among the figures
    s = res.summary()
    assert s["paper"]["resonance_hz"] == 16140 and s["paper"]["min_impedance_ohm"] == 23
    assert s["paper"]["mass_kg"] == 0.402
    assert not [k for k in s if k.startswith("paper_")]
    assert {k: v for k, v in s.items() if k != "paper"} == res.figures


def test_resonance_refinement_is_not_limited_by_the_grid():
    coarse = T.analyze(cfg_with("simulation.impedance.n_points=41",
                                "simulation.impedance.refine_points=201"))
    fine = T.analyze(cfg_with("simulation.impedance.n_points=20001"))
    # the coarse grid's spacing is ~110 Hz, 40 times the resonance's half-power bandwidth;
    # zoom and root-finding still land on the same frequencies to a few mHz
    assert coarse.figures["resonance_hz"] == pytest.approx(fine.figures["resonance_hz"], abs=0.01)
    assert coarse.figures["antiresonance_hz"] == pytest.approx(
        fine.figures["antiresonance_hz"], abs=0.01)


def _complex_resonance(model, f0):
    """Complex zero of Z(w) = 1/I(w) near f0 by the secant method (the model is analytic)."""

    def z(om):
        return 1 / T._solve_chunk(model, np.array([om]))[0][0]

    w0, w1 = 2 * math.pi * f0, 2 * math.pi * f0 * (1 + 1e-4) + 1j
    z0, z1 = z(w0), z(w1)
    for _ in range(60):
        w2 = w1 - z1 * (w1 - w0) / (z1 - z0)
        w0, z0, w1, z1 = w1, z1, w2, z(w2)
        if abs(w1 - w0) < 1e-12 * abs(w1):
            break
    return w1


@pytest.mark.parametrize("q", [100.0, 400.0, 2000.0])
def test_q_from_conductance_bandwidth_against_the_complex_resonance(q):
    # independent definition: Q = Re(w*) / (2 Im(w*)) of the complex zero w* of Z(w);
    # for one high-Q mode both agree to O(1/Q)
    cfg = bar_config(q=q)
    cfg = cfg.model_copy(update={"drive": cfg.drive.model_copy(
        update={"frequency_band": (2.0e5, 4.5e5)})})
    res = T.analyze(cfg)
    w = _complex_resonance(T.build_model(cfg.transducer), res.figures["resonance_hz"])
    q_pole = w.real / (2 * w.imag)
    assert res.figures["q_m"] == pytest.approx(q_pole, rel=2 / q)
    assert res.figures["series_resonance_hz"] == pytest.approx(w.real / (2 * math.pi),
                                                               rel=1 / q**2 + 1e-9)


def test_prototype_q_against_the_complex_resonance():
    cfg = cfg_with()
    res = T.analyze(cfg)
    w = _complex_resonance(T.build_model(cfg.transducer), res.figures["resonance_hz"])
    assert res.figures["q_m"] == pytest.approx(w.real / (2 * w.imag), rel=1e-3)


def test_tip_amplitude_and_power_scale_with_voltage():
    a = T.analyze(cfg_with("drive.voltage=10 V")).figures
    b = T.analyze(cfg_with("drive.voltage=20 V")).figures
    assert b["tip_amplitude_m"] == pytest.approx(2 * a["tip_amplitude_m"], rel=1e-9)
    assert b["electrical_power_w"] == pytest.approx(4 * a["electrical_power_w"], rel=1e-9)
    v22 = a["voltage_for_22um_v"]
    c = T.analyze(cfg_with(f"drive.voltage={v22}")).figures
    assert c["tip_amplitude_m"] == pytest.approx(22e-6, rel=1e-9)


# --------------------------------------------------------------------------- new horn shapes

# the prototype with its last section flared to a 6 mm tip (a wider band: the shorter
# wavelength of the thinner tip raises the resonance above the prototype's band)
FLARED = ["transducer.horn[2].diameter_end=6 mm", "drive.frequency_band=[12 kHz, 26 kHz]"]


def flared(shape, *extra):
    return cfg_with(*FLARED, f"transducer.horn[2].shape={shape}", *extra)


def staircase_of_last(cfg, n):
    """The same transducer with its last horn section cut into n uniform rods of the
    section's radius at their midpoints (the full model, through the config)."""
    horn = cfg.transducer.horn
    last = horn[-1]
    secs = [s.model_dump(mode="json", include={"shape", "length", "diameter", "diameter_end"})
            | {"material": "ti6al4v"} for s in horn[:-1]]
    for i in range(n):
        r = float(T.radius(last.shape, last.diameter / 2, last.d_end / 2, last.length,
                           (i + 0.5) * last.length / n))
        secs.append({"shape": "uniform", "material": "ti6al4v", "length": last.length / n,
                     "diameter": 2 * r})
    flow = ", ".join("{" + ", ".join(f"{k}: {v!r}" for k, v in s.items() if v is not None)
                     + "}" for s in secs)
    return cfg_with(*FLARED, f"transducer.horn=[{flow}]")


@pytest.mark.parametrize("shape", ["catenoidal", "gaussian"])
def test_new_horn_shape_in_the_transducer_against_a_staircase(shape):
    """Resonance and tip displacement per volt of a transducer whose last section is
    catenoidal (closed form) or Gaussian (RK4 march) against the same profile cut into n
    uniform rods: the staircase's error falls as n^-2, towards the section's own values."""
    cfg = flared(shape)
    assert T.build_model(cfg.transducer).front[-1].shape == shape
    exact = T.analyze(cfg).figures
    assert exact["resonance_hz"] > 12e3 and exact["resonance_hz"] < 26e3
    errs = []
    for n in (16, 32, 64):
        st = T.analyze(staircase_of_last(cfg, n)).figures
        errs.append((abs(st["resonance_hz"] / exact["resonance_hz"] - 1),
                     abs(st["tip_displacement_per_volt_m_v"]
                         / exact["tip_displacement_per_volt_m_v"] - 1)))
    assert errs[-1][0] < 1e-4 and errs[-1][1] < 5e-4, errs
    for (fa, ua), (fb, ub) in zip(errs, errs[1:]):
        assert 3.5 < fa / fb < 4.5 and 3.5 < ua / ub < 4.5, errs  # midpoint rule: O(n^-2)


@pytest.mark.parametrize("shape", ["catenoidal", "gaussian"])
def test_mode_shape_along_a_new_horn_shape_matches_the_staircase(shape):
    cfg = flared(shape)
    model = T.build_model(cfg.transducer)
    f = T.analyze(cfg).figures["resonance_hz"]
    z, disp, force, _ = T.mode_shape(model, f, 65)
    scale_u, scale_f = np.abs(disp).max(), np.abs(force).max()
    assert abs(force[-1]) < 1e-9 * scale_f  # the free tip
    for i in np.nonzero(np.diff(z) == 0)[0]:  # continuous through every interface
        assert abs(disp[i] - disp[i + 1]) < 1e-9 * scale_u
        assert abs(force[i] - force[i + 1]) < 1e-9 * scale_f
    # the last section: its samples are the last ones; smooth along it (no step between
    # samples much bigger than the others)
    du = np.abs(np.diff(disp[-65:]))
    assert du.max() < 3 * np.median(du) + 1e-3 * scale_u
    # each at its own resonance (Q ~ 3400: the staircase's small frequency error would turn
    # the phase at a common frequency), the shape normalized to a unit tip displacement
    errs = []
    for n in (16, 32, 64):
        _, u_sec, _, _ = T.mode_shape(model, f, n + 1)  # at the n + 1 ends of the rods below
        z_sec = z[-65:][:: 64 // n]
        stair = staircase_of_last(cfg, n)
        sm = T.build_model(stair.transducer)
        zs, us, _, _ = T.mode_shape(sm, T.analyze(stair).figures["resonance_hz"], 2)
        zs, us = np.append(zs[-2 * n::2], zs[-1]), np.append(us[-2 * n::2], us[-1])
        np.testing.assert_allclose(zs, z_sec, rtol=0, atol=1e-12)
        mine = u_sec[-(n + 1):]
        errs.append(float(np.max(np.abs(us / us[-1] - mine / mine[-1]))))
    assert errs[-1] < 3e-4, errs
    for coarse, fine in zip(errs, errs[1:]):
        assert 3 < coarse / fine < 5, errs  # O(n^-2)


def test_sub_sections_of_the_new_shapes():
    """``sub(s)``, as the mode shape samples it: the catenoid's front part is a catenoid of
    the same flare; the Gaussian's is the same profile from an offset, whose two-port is the
    rest of the whole section's (T_whole = T_[0,s] T_sub)."""
    om = 2 * math.pi * np.array([9e3, 16e3, 30e3])
    mod = 1.14e11 * (1 + 1j / 1000)
    for shape in ("catenoidal", "gaussian"):
        seg = T.Segment("h", 4430.0, mod, 0.017, 0.006, 0.07, shape)
        s = 0.023
        sub = seg.sub(s)
        t = np.linspace(0, sub.length, 7)
        np.testing.assert_allclose(sub.radius_at(t), seg.radius_at(s + t), rtol=1e-12)
        np.testing.assert_allclose(sub.sub(0.01).radius_at(t[:3]),
                                   seg.radius_at(s + 0.01 + t[:3]), rtol=1e-12)
        # the back part [0, s] as a fine staircase, times the sub-section: the whole
        n = 400
        head = None
        for i in range(n):
            r = float(seg.radius_at((i + 0.5) * s / n))
            ti = T.rod(om, 4430.0, mod, math.pi * r * r, s / n)
            head = ti if head is None else T.matmul(head, ti)
        whole, parts = seg.transfer(om), T.matmul(head, sub.transfer(om))
        for x, y in zip(parts, whole):
            np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-5 * np.abs(whole[1]).max())
        a, b, c, d = sub.transfer(om)
        np.testing.assert_allclose(a * d - b * c, 1.0, rtol=1e-9)  # reciprocal
    assert T.Segment("h", 1.0, 1.0, 0.017, 0.006, 0.07, "catenoidal").sub(0.02).offset == 0


@pytest.mark.parametrize("shape", ["catenoidal", "gaussian", "exponential", "conical"])
def test_section_mass_against_quadrature(shape):
    from scipy import integrate

    rho = 4430.0
    seg = T.Segment("h", rho, 1.14e11, 0.017, 0.006, 0.07, shape)
    for part in (seg, seg.sub(0.025)):
        quad = rho * integrate.quad(lambda z, p=part: math.pi * float(p.radius_at(z)) ** 2,
                                    0.0, part.length, epsabs=0, epsrel=1e-13)[0]
        assert part.mass == pytest.approx(quad, rel=1e-10)


def test_new_horn_shapes_in_the_config_and_on_the_command_line():
    from conftest import udrill

    from ultradrill_cli.config import ConfigError

    with pytest.raises(ConfigError, match="narrows towards the tip"):
        cfg_with("transducer.horn[1].shape=catenoidal", "transducer.horn[1].diameter=12 mm",
                 "transducer.horn[1].diameter_end=34 mm")
    with pytest.raises(ConfigError, match="needs diameter_end"):
        cfg_with("transducer.horn[2].shape=gaussian")
    widening = cfg_with("transducer.horn[1].shape=gaussian", "transducer.horn[1].diameter=12 mm",
                        "transducer.horn[1].diameter_end=34 mm")
    assert T.build_model(widening.transducer).front[1].shape == "gaussian"
    for shape in ("catenoidal", "gaussian"):
        r = udrill("impedance", "--no-save", "--json", "--set",
                   f"transducer.horn[1].shape={shape}")
        assert r.returncode == 0, r.stderr
        assert '"resonance_hz"' in r.stdout


def test_the_distinct_sorted_frequencies_are_np_uniques():
    rng = np.random.default_rng(15)
    for n in (0, 1, 2, 50, 2001):
        f = np.round(rng.uniform(14e3, 18.5e3, n), 1)
        f = np.concatenate([f, f[: n // 3], [-0.0, 0.0] if n > 1 else []])
        got = T._distinct_sorted(f)
        assert got.dtype == np.unique(f).dtype
        assert np.array_equal(got, np.unique(f))
