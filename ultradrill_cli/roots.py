"""Brent's two scalar methods, written once: a bracketed root and a bounded minimum.

* :func:`brent_root_step` is one iteration of Brent's bracketed root search (Brent 1973,
  ch. 4, "zeroin": inverse quadratic interpolation or a secant step kept inside the bracket,
  else bisection), in *reverse communication*: it takes the search's state and returns the
  next one with the next abscissa, and the caller evaluates the function there.  So the same
  statements serve the compiled event solver (:func:`ultradrill_cli.motion.brent`, which
  evaluates a motion row and compiles this step with numba) and Python callers
  (:func:`bracketed_root`, which evaluates any callable).  The iteration and its tolerances
  are those of ``scipy.optimize.brentq``: the same function, bracket and tolerances give the
  same iterates, hence the same root to the last bit.
* :func:`bounded_minimum` is Brent's minimisation on an interval (Brent 1973, ch. 5,
  "localmin": golden sections, parabolic steps when they are acceptable), with the tolerances
  of ``scipy.optimize.minimize_scalar(method="bounded")``, whose iterates it reproduces.

Nothing here imports numpy, scipy or numba: the transducer's resonance search starts in a few
milliseconds instead of the half second that ``scipy.optimize`` takes to import.
"""

from __future__ import annotations

import math
from collections.abc import Callable

EPS = 2.220446049250313e-16
"""Machine epsilon of a float64."""
RTOL_MIN = 4.0 * EPS
"""The smallest relative tolerance :func:`bracketed_root` accepts (4 ulp, as brentq)."""
SQRT_EPS = math.sqrt(2.2e-16)
"""Relative resolution of :func:`bounded_minimum` (Brent's sqrt(eps), as scipy's value)."""
GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))
"""The golden section's smaller fraction, (3 - sqrt 5) / 2."""


def brent_root_step(xpre, fpre, xcur, fcur, xblk, fblk, spre, scur, xtol, rtol):
    """One iteration of Brent's bracketed root search, in reverse communication.

    Parameters
    ----------
    xpre, fpre : float
        The previous abscissa and its value (on the first call: one end of the bracket).
    xcur, fcur : float
        The current abscissa and its value (on the first call: the other end; ``fpre`` and
        ``fcur`` of opposite signs, neither zero).
    xblk, fblk : float
        The contrapoint: the end of the bracket opposite ``xcur`` and its value (0.0 on the
        first call; set here whenever ``fpre`` and ``fcur`` have opposite signs).
    spre, scur : float
        The step before last and the last step (0.0 on the first call).
    xtol, rtol : float
        Absolute and relative tolerance: the search ends when the bracket is narrower than
        ``xtol + rtol * |xcur|``.

    Returns
    -------
    done : bool
        True when ``xcur`` is the root (``fcur`` is zero or the bracket is within the
        tolerance): stop.  False: evaluate the function at the returned ``xcur`` and call again
        with that value as ``fcur`` and the other returned values unchanged.
    xpre, fpre, xcur, xblk, fblk, spre, scur : float
        The new state (``fcur`` is the caller's to compute).

    Notes
    -----
    Every new abscissa lies strictly inside the bracket ``[xcur, xblk]``; a step that would not
    shrink the bracket fast enough is replaced by a bisection, so the bracket at least halves
    every other iteration (Brent 1973, ch. 4).
    """
    if fpre != 0.0 and fcur != 0.0 and ((fpre < 0.0) != (fcur < 0.0)):
        xblk, fblk = xpre, fpre
        spre = xcur - xpre
        scur = spre
    if abs(fblk) < abs(fcur):
        xpre, xcur, xblk = xcur, xblk, xcur
        fpre, fcur, fblk = fcur, fblk, fcur
    delta = (xtol + rtol * abs(xcur)) / 2.0
    sbis = (xblk - xcur) / 2.0
    if fcur == 0.0 or abs(sbis) < delta:
        return True, xpre, fpre, xcur, xblk, fblk, spre, scur
    if abs(spre) > delta and abs(fcur) < abs(fpre):
        if xpre == xblk:
            stry = -fcur * (xcur - xpre) / (fcur - fpre)          # secant
        else:
            dpre = (fpre - fcur) / (xpre - xcur)                   # inverse quadratic
            dblk = (fblk - fcur) / (xblk - xcur)
            stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
        if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):
            spre = scur
            scur = stry
        else:
            spre = sbis
            scur = sbis
    else:
        spre = sbis
        scur = sbis
    xpre, fpre = xcur, fcur
    if abs(scur) > delta:
        xcur += scur
    else:
        xcur += delta if sbis > 0 else -delta
    return False, xpre, fpre, xcur, xblk, fblk, spre, scur


def _value(f: Callable[[float], float], x: float) -> float:
    y = float(f(x))
    if math.isnan(y):
        raise ValueError(f"the function is NaN at {x!r}")
    return y


def bracketed_root(f: Callable[[float], float], a: float, b: float, *, xtol: float = 2e-12,
                   rtol: float = RTOL_MIN, maxiter: int = 100) -> float:
    """The root of ``f`` in ``[a, b]`` by Brent's method (:func:`brent_root_step`).

    Parameters
    ----------
    f : callable
        ``f(x) -> float``, continuous on ``[a, b]``, with ``f(a)`` and ``f(b)`` of opposite signs
        (or one of them zero).
    a, b : float
        The bracket.
    xtol, rtol : float, optional
        The root is within ``xtol + rtol * |x|`` of a sign change of ``f`` (``xtol > 0``,
        ``rtol >= 4 eps``).  Defaults: those of ``scipy.optimize.brentq``.
    maxiter : int, optional
        Most iterations (one evaluation of ``f`` each). Default 100.

    Returns
    -------
    float
        The root: ``a`` or ``b`` when ``f`` is zero there, else the last iterate.

    Raises
    ------
    ValueError
        For a bad tolerance, an interval that does not bracket a sign change, or ``f`` NaN.
    RuntimeError
        When the tolerance is not reached in ``maxiter`` iterations.

    Examples
    --------
    >>> bracketed_root(lambda x: x * x - 2.0, 0.0, 2.0) == math.sqrt(2.0)
    True
    """
    if not xtol > 0:
        raise ValueError(f"xtol too small ({xtol:g} <= 0)")
    if not rtol >= RTOL_MIN:
        raise ValueError(f"rtol too small ({rtol:g} < {RTOL_MIN:g})")
    fa, fb = _value(f, a), _value(f, b)
    if fa * fb > 0:
        raise ValueError(f"f(a) and f(b) must have different signs (f({a!r}) = {fa!r}, "
                         f"f({b!r}) = {fb!r})")
    if fa == 0:
        return a
    if fb == 0:
        return b
    xpre, fpre, xcur, fcur, xblk, fblk, spre, scur = a, fa, b, fb, 0.0, 0.0, 0.0, 0.0
    for _ in range(maxiter):
        done, xpre, fpre, xcur, xblk, fblk, spre, scur = brent_root_step(
            xpre, fpre, xcur, fcur, xblk, fblk, spre, scur, xtol, rtol)
        if done:
            return xcur
        fcur = _value(f, xcur)
    raise RuntimeError(f"no root within xtol = {xtol:g}, rtol = {rtol:g} after {maxiter} "
                       f"iterations (last iterate {xcur!r})")


def bounded_minimum(f: Callable[[float], float], lo: float, hi: float, *,
                    xatol: float = 1e-5, maxiter: int = 500) -> tuple[float, float, bool]:
    """A local minimum of ``f`` on ``[lo, hi]`` by Brent's method (golden sections and
    parabolic interpolation; Brent 1973, ch. 5).

    Parameters
    ----------
    f : callable
        ``f(x) -> float``, evaluated only strictly inside ``[lo, hi]``.
    lo, hi : float
        The interval, ``lo < hi``.
    xatol : float, optional
        Absolute tolerance on the abscissa: the search ends when the bracket around the best
        point is within ``2 (sqrt(eps) |x| + xatol / 3)`` of it. Default 1e-5, as scipy's.
    maxiter : int, optional
        Most evaluations of ``f``. Default 500, as scipy's.

    Returns
    -------
    x : float
        The best abscissa found.
    fx : float
        ``f(x)``.
    converged : bool
        False when ``maxiter`` evaluations did not reach the tolerance (``x`` is then the best
        point so far).

    Notes
    -----
    With the same function, interval and tolerance the iterates are those of
    ``scipy.optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded",
    options={"xatol": xatol, "maxiter": maxiter})``, whose ``x``, ``fun`` and ``success`` are
    the three values returned here.

    Examples
    --------
    >>> x, fx, ok = bounded_minimum(lambda x: (x - 1.0) ** 2, 0.0, 3.0, xatol=1e-10)
    >>> abs(x - 1.0) < 1e-9 and ok
    True
    """
    if not lo < hi:
        raise ValueError(f"the interval [{lo!r}, {hi!r}] is empty")
    a, b = lo, hi
    # x the best point, w the second best, v the previous w; fx, fw, fv their values
    v = w = x = a + GOLDEN * (b - a)
    fv = fw = fx = float(f(x))
    step = last = 0.0           # this step and the one before (Brent's d and e)
    calls = 1
    mid = 0.5 * (a + b)
    tol = SQRT_EPS * abs(x) + xatol / 3.0
    while abs(x - mid) > 2.0 * tol - 0.5 * (b - a):
        golden = True
        if abs(last) > tol:                     # try a parabola through x, w, v
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r, last = last, step
            if abs(p) < abs(0.5 * q * r) and q * (a - x) < p < q * (b - x):
                golden = False
                step = p / q
                u = x + step
                if u - a < 2.0 * tol or b - u < 2.0 * tol:   # not too close to an end
                    step = tol if mid >= x else -tol
        if golden:
            last = (a - x) if x >= mid else (b - x)
            step = GOLDEN * last
        u = x + (step if abs(step) >= tol else (tol if step >= 0 else -tol))
        fu = float(f(u))
        calls += 1
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
        mid = 0.5 * (a + b)
        tol = SQRT_EPS * abs(x) + xatol / 3.0
        if calls >= maxiter:
            return x, fx, False
    return x, fx, True
