"""Brent's bracketed root and bounded minimum (:mod:`ultradrill_cli.roots`) against closed
forms and against ``scipy.optimize.brentq`` / ``minimize_scalar(method="bounded")``, whose
iterates they follow (so their answers agree to the last bit, not only to the tolerance); and
the event solver's compiled :func:`ultradrill_cli.motion.brent` against the Python driver of
the same iteration."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, minimize_scalar

from ultradrill_cli import motion as mo
from ultradrill_cli.roots import RTOL_MIN, bounded_minimum, bracketed_root

# (function, bracket, exact root)
CLOSED_ROOTS = [
    (lambda x: x * x - 2.0, (0.0, 2.0), math.sqrt(2.0)),
    (math.cos, (1.0, 2.0), math.pi / 2),
    (lambda x: x ** 3 - 27.0, (-1.0, 10.0), 3.0),
    (lambda x: math.exp(x) - 5.0, (0.0, 4.0), math.log(5.0)),
    (lambda x: math.tan(x) - 1.0, (0.0, 1.5), math.pi / 4),
    (lambda x: x - 1e-3, (0.0, 1.0), 1e-3),                     # a secant step finds it
    (lambda x: math.atan(10.0 * (x - 0.3)), (-20.0, 1.0), 0.3),     # flat far off: bisections
    (lambda x: math.copysign(1.0, x - 0.7), (0.0, 1.0), 0.7),     # a jump
]


@pytest.mark.parametrize("f, bracket, root", CLOSED_ROOTS)
def test_the_root_is_the_closed_form_within_the_tolerance(f, bracket, root):
    x = bracketed_root(f, *bracket, xtol=1e-15, rtol=RTOL_MIN)
    assert abs(x - root) <= 1e-15 + 2 * RTOL_MIN * abs(root)


@pytest.mark.parametrize("f, bracket, root", CLOSED_ROOTS)
@pytest.mark.parametrize("xtol, rtol", [(2e-12, RTOL_MIN), (1e-15, 1e-15), (1e-6, 1e-10)])
def test_the_root_is_brentqs_to_the_last_bit(f, bracket, root, xtol, rtol):
    assert bracketed_root(f, *bracket, xtol=xtol, rtol=rtol) == brentq(f, *bracket, xtol=xtol,
                                                                         rtol=rtol)


@settings(max_examples=200, deadline=None)
@given(st.floats(-5, 5), st.floats(0.1, 20), st.floats(0.01, 3), st.floats(0, 1))
def test_random_roots_are_brentqs(shift, scale, width, tilt):
    def f(x):
        return math.tanh(scale * (x - shift)) + tilt * (x - shift) ** 3

    a, b = shift - width, shift + 2 * width
    assert bracketed_root(f, a, b) == brentq(f, a, b)


def test_an_end_of_the_bracket_that_is_a_root_is_returned():
    assert bracketed_root(lambda x: x - 1.0, 1.0, 3.0) == 1.0
    assert bracketed_root(lambda x: x - 3.0, 1.0, 3.0) == 3.0


def test_what_brentq_refuses_is_refused():
    with pytest.raises(ValueError, match="different signs"):
        bracketed_root(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="xtol"):
        bracketed_root(math.sin, 3.0, 4.0, xtol=0.0)
    with pytest.raises(ValueError, match="rtol"):
        bracketed_root(math.sin, 3.0, 4.0, rtol=1e-17)
    with pytest.raises(ValueError, match="NaN"):
        bracketed_root(lambda x: math.nan if x > 3.5 else x - 3.7, 3.0, 4.0)
    with pytest.raises(RuntimeError, match="2 iterations"):
        bracketed_root(math.sin, 3.0, 4.0, xtol=1e-15, maxiter=2)
    with pytest.raises(RuntimeError):
        brentq(math.sin, 3.0, 4.0, xtol=1e-15, maxiter=2)


# (function, interval, exact minimiser)
CLOSED_MINIMA = [
    (lambda x: (x - 1.0) ** 2, (0.0, 3.0), 1.0),
    (lambda x: -math.sin(x), (0.0, math.pi), math.pi / 2),
    (lambda x: math.cosh(x - 0.25), (-2.0, 2.0), 0.25),
    (lambda x: abs(x - 0.6), (0.0, 1.0), 0.6),                   # a kink: golden sections
    (lambda x: x, (2.0, 5.0), 2.0),                               # at the end of the interval
    (lambda x: x ** 4 - x, (0.0, 2.0), 0.25 ** (1 / 3)),
]


@pytest.mark.parametrize("f, bounds, xmin", CLOSED_MINIMA)
def test_the_minimum_is_the_closed_form_within_the_tolerance(f, bounds, xmin):
    xatol = 1e-10
    x, fx, ok = bounded_minimum(f, *bounds, xatol=xatol)
    assert ok and fx == f(x)
    # the final bracket is 2 (sqrt(eps) |x| + xatol / 3) about x, plus a last step of tol
    assert abs(x - xmin) <= 3 * (math.sqrt(2.2e-16) * abs(xmin) + xatol)


@pytest.mark.parametrize("f, bounds, xmin", CLOSED_MINIMA)
@pytest.mark.parametrize("xatol", [1e-5, 1e-9, 1e-12])
def test_the_minimum_is_minimize_scalars_to_the_last_bit(f, bounds, xmin, xatol):
    x, fx, ok = bounded_minimum(f, *bounds, xatol=xatol)
    ref = minimize_scalar(f, bounds=bounds, method="bounded", options={"xatol": xatol})
    assert (x, fx, ok) == (float(ref.x), float(ref.fun), bool(ref.success))


@settings(max_examples=200, deadline=None)
@given(st.floats(-3, 3), st.floats(0.1, 5), st.floats(-2, 2), st.integers(3, 60))
def test_random_minima_are_minimize_scalars_also_when_cut_short(centre, width, skew, maxiter):
    def f(x):
        return math.cosh(x - centre) + skew * math.sin(3 * x)

    lo, hi = centre - width, centre + 1.5 * width
    x, fx, ok = bounded_minimum(f, lo, hi, xatol=1e-9, maxiter=maxiter)
    ref = minimize_scalar(f, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-9, "maxiter": maxiter})
    assert (x, fx, ok) == (float(ref.x), float(ref.fun), bool(ref.success))


def test_an_empty_interval_is_refused():
    with pytest.raises(ValueError, match="empty"):
        bounded_minimum(abs, 1.0, 1.0)


def test_the_event_solvers_root_is_the_same_iteration():
    rng = np.random.default_rng(15)
    checked = 0
    for _ in range(200):
        M = mo.row(rng.normal() * 1e-5, rng.normal() * 1e-2, rng.normal(),
                   [(rng.normal() * 1e-5, 2 * math.pi * 16e3 * rng.uniform(0.5, 2),
                     rng.uniform(0, 2 * math.pi))])
        a, b = sorted(rng.uniform(0, 1e-4, 2))
        fa, fb = mo.meval(M, 0, a), mo.meval(M, 0, b)
        if not fa * fb < 0:
            continue
        checked += 1
        expected = bracketed_root(lambda t, M=M: mo.meval(M, 0, t), a, b, xtol=mo.XTOL,
                                  rtol=mo.RTOL)
        assert mo.brent(M, 0, a, b, fa, fb) == expected
    assert checked > 20
