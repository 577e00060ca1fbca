"""The elastic-rod solver compiled and uncompiled (docs/model.md 5.7): ``kernel="numba"`` and
``kernel="python"`` run the same functions (:mod:`ultradrill_cli.jit`), and agree event by
event and in the energy ledger; the rod's event search refines its roots with the event
solver's Brent step, which is scipy's ``brentq`` step for step."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ultradrill_cli import motion
from ultradrill_cli import rod as R
from ultradrill_cli.jit import compiling, python_twin

STEEL = R.Rod(length=0.1, area=math.pi * 3e-3 ** 2, density=7850.0, youngs_modulus=2.0e11)
STEM = R.Rod(0.1, math.pi * 3e-3 ** 2, 7850.0, 2.06e11)
TAU = STEEL.transit_time

CASES = {
    "Saint-Venant, mass on a rod on a wall": R.RodParams(
        STEEL, R.Top(kind="mass", mass=0.005, velocity=1.0), R.Foot(kind="wall"),
        duration=4 * TAU),
    "block behind a contact spring on a spring, 120 transits": R.RodParams(
        STEEL, R.Top(kind="mass", mass=0.005, velocity=1.0, contact_stiffness=1e8),
        R.Foot(kind="spring", stiffness=3.56e8), duration=120 * TAU),
    "heavy mass on a wall, 200 transits": R.RodParams(
        STEEL, R.Top(kind="mass", mass=0.1, velocity=1.0), R.Foot(kind="wall"),
        duration=200 * TAU),
    "Lundberg's wave on the bilinear rock": R.RodParams(
        STEEL, R.Top(kind="incident", history=R.rectangular(800.0, 1.26 * STEEL.impedance / 4e7)),
        R.Foot(kind="rock", k1=4e7, k2=3.5e8, threshold=0.0, removal=False),
        duration=8 * TAU),
}


@pytest.mark.skipif(not compiling(), reason="numba missing or disabled")
@pytest.mark.parametrize("case", list(CASES))
def test_rod_compiled_and_uncompiled_agree_event_by_event(case):
    p = CASES[case]
    a = R.solve(dataclasses.replace(p, kernel="python"))
    b = R.solve(dataclasses.replace(p, kernel="numba"))
    assert (a.status, list(a.event_where), list(a.event_kind)) == \
        (b.status, list(b.event_where), list(b.event_kind))
    assert a.counters["pieces"] == b.counters["pieces"]
    np.testing.assert_allclose(b.event_t, a.event_t, rtol=1e-12)
    ts = np.linspace(0.0, a.t_win[-1], 301)
    forces = {end: R.evaluate(getattr(a, end), "N", ts) for end in ("top_pieces", "foot_pieces")}
    scale = max(float(np.nanmax(np.abs(f))) for f in forces.values())     # N
    np.testing.assert_allclose(b.event_value, a.event_value, rtol=1e-12, atol=1e-12 * scale)
    # the ledger to 1e-12 of the run's largest energy (J) and momentum (N s)
    e_max = max(float(np.abs(v).max()) for k, v in a.ledger.items() if k != "rod_momentum")
    for key in a.ledger:
        tol = float(np.abs(a.ledger[key]).max()) if key == "rod_momentum" else e_max
        np.testing.assert_allclose(b.ledger[key], a.ledger[key], rtol=1e-12, atol=1e-12 * tol,
                                   err_msg=key)
    for end, force in forces.items():
        np.testing.assert_allclose(R.evaluate(getattr(b, end), "N", ts), force, rtol=1e-12,
                                   atol=1e-12 * scale, err_msg=end)


@pytest.mark.skipif(not compiling(), reason="numba missing or disabled")
@pytest.mark.parametrize("v", [1.0, 6.0])
def test_blow_on_the_threshold_rock_compiled_and_uncompiled_agree(v):
    """The prototype's block on its elastic stem on the threshold rock (it crushes at 6 m/s):
    every figure of the blow to 1e-12, the energy balance (a rounding residue) to 1e-12 of
    the block's energy."""
    a = R.block_blow(STEM, 0.005, v, 4e7, 3.56e8, threshold=3934.0, kernel="python")
    b = R.block_blow(STEM, 0.005, v, 4e7, 3.56e8, threshold=3934.0, kernel="numba")
    sa, sb = a.summary(), b.summary()
    assert sa.keys() == sb.keys()
    for key in sa:
        if key == "energy_balance_error":
            assert abs(sb[key] - sa[key]) < 1e-12, key
        else:
            assert sb[key] == pytest.approx(sa[key], rel=1e-12, abs=1e-300), key
    assert a.pieces == b.pieces
    np.testing.assert_allclose(b.rock_force, a.rock_force, rtol=0, atol=1e-12 * a.peak_force_n)
    if v == 6.0:
        assert a.energy_absorbed_j > 0.0


def test_rod_kernel_choice():
    with pytest.raises(ValueError, match="kernel"):
        R.solve(dataclasses.replace(CASES["Saint-Venant, mass on a rod on a wall"],
                                    kernel="fortran"))


@pytest.mark.parametrize("coefs", [(0.3, -1.0, 0.2), (0.05, -0.4, 0.0, 0.3, -0.01),
                                   (1e-3, -2.0, 1.5, -0.7, 0.2, -0.05)])
def test_event_roots_are_scipys_brentq(coefs):
    """The rod's first root (sampling, then :func:`roots.brent_root_step`) is scipy's ``brentq``
    at the tolerances the rod used, to the last bit."""
    from numpy.polynomial import chebyshev as cheb
    from scipy.optimize import brentq

    nodes = 8
    ec = np.zeros((1, R.P_C + nodes))
    ec[0, R.P_NC] = nodes
    ec[0, R.P_C:R.P_C + len(coefs)] = coefs
    c = ec[0, R.P_C:]
    xs = np.linspace(-1.0, 1.0, 4 * nodes + 1)
    val = cheb.chebval(xs, c)
    i = int(np.nonzero(val[1:] < -1e-13)[0][0]) + 1
    ref = brentq(lambda u: cheb.chebval(u, c), xs[i - 1], xs[i], xtol=1e-15, rtol=1e-15)
    for fn in (R._first_root, python_twin(R._first_root)):
        assert fn(ec, 0, 2.0, 1e-13, xs) == 0.5 * 2.0 * (ref + 1.0)


@pytest.mark.parametrize("rise", [0.5, 1e-3, 1e-6])
def test_a_rise_shorter_than_the_first_sample_is_not_a_root_at_the_start(rise):
    """g(x) = (x + 1)(rise - (x + 1)): 0 at the start, up, and back through 0 at
    x + 1 = rise, which may lie before the first sample (x + 1 = 2/(4n)): the root is there,
    not at the start (a block leaving the stem's top for nanoseconds)."""
    from numpy.polynomial import chebyshev as cheb

    nodes = 8
    ec = np.zeros((1, R.P_C + nodes))
    ec[0, R.P_NC] = nodes
    poly = np.polynomial.Polynomial([0.0, rise, -1.0])          # in u = x + 1
    c = cheb.poly2cheb(poly(np.polynomial.Polynomial([1.0, 1.0])).coef)
    ec[0, R.P_C:R.P_C + len(c)] = c
    xs = np.linspace(-1.0, 1.0, 4 * nodes + 1)
    for fn in (R._first_root, python_twin(R._first_root)):
        got = fn(ec, 0, 2.0, 1e-18, xs)        # local time on a piece of h = 2: s = x + 1
        # to the rounding of the interpolant near x = -1 (1e-16) over the slope there (rise)
        assert got == pytest.approx(rise, abs=1e-15 + 1e-15 / rise)


def test_the_end_nodes_of_a_sliver_piece_read_their_own_side_of_a_jump():
    """A piece of 8.6 ps between two breakpoints at 2.4 ms (they occur: two breakpoints of
    different origin nearly meet): its last node sits on a jump of the arriving wave and must
    read the piece on its left. A hair of 1e-9 of the half-piece (4e-21 s) is below the unit in
    the last place of the time (4e-19 s): the node read the right side, across the jump."""
    nodes = 8
    b = 2.4e-3
    rows = np.zeros((2, R.P_C + nodes))
    rows[0, [R.P_T0, R.P_T1, R.P_HARD, R.P_NC]] = b - 1e-5, b, 1.0, 1
    rows[1, [R.P_T0, R.P_T1, R.P_HARD, R.P_NC]] = b, b + 1e-5, 1.0, 1
    rows[0, R.P_C], rows[1, R.P_C] = -31.5, -40.0          # constant on each side of the jump
    h = 8.6e-12
    t = (b - h) + h * (np.linspace(-1.0, 1.0, nodes) + 1.0) / 2.0
    assert t[-1] == b
    for fn in (R._values, python_twin(R._values)):
        out = np.empty(nodes)
        fn(rows, np.array([0, 1]), 2, t, out)
        assert np.all(out == -31.5)


def test_brent_step_is_the_event_solvers_brent():
    """:func:`motion.brent` (:func:`roots.brent_root_step` driven over a motion row) is
    scipy's ``brentq`` on that row."""
    M = motion.row(0.4, -1.0, 0.1, sins=((0.05, 30.0, 0.3),))
    a, b = 0.0, 1.0
    ref = brentq_row(M, a, b)
    assert motion.brent(M, 0, a, b, motion.meval(M, 0, a), motion.meval(M, 0, b)) == ref


def brentq_row(M, a, b):
    from scipy.optimize import brentq

    return brentq(lambda t: python_twin(motion.meval)(M, 0, t), a, b, xtol=motion.XTOL,
                  rtol=motion.RTOL)
