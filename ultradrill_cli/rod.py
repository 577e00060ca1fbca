"""The drill stem as an elastic rod: d'Alembert's two waves, each end solved between events.

``docs/model.md`` section 5.7, (M60)-(M66).  Groundwork for issue 14: a solver on its own, not
yet wired into the free-mass event solver (:mod:`impact_kernel`).  SI units: m, s, kg, N.

A uniform rod (length ``L``, area ``A``, density ``rho``, Young's modulus ``E``; wave speed
``c = sqrt(E / rho)``, impedance ``Z = rho c A``, transit time ``tau = L / c``) carries a wave
``f`` going down and a wave ``g`` going up.  Forces are compressive positive, velocities and
displacements positive *down* the rod (from its top towards the rock; the opposite of the
drill's z), so that at any section

    N = f + g,     v = (f - g) / Z                                                    (M60)

Inside the rod nothing is discretised: what leaves one end arrives at the other exactly
``tau`` later.  At each end the wave leaving is set by the wave arriving and the end's law, a
linear ODE of order 0, 1 or 2 between the end's events.  The solver advances both ends
window by window (windows of length ``tau``): in window ``k`` each end needs only what the
other end sent in window ``k - 1``.

The histories at the ends are stored as *pieces*: on ``[t0, t1)`` a Chebyshev interpolant of
degree ``nodes - 1`` (values at the Chebyshev-Lobatto points).  A piece never spans an event, a
breakpoint of a prescribed history or one of these arriving (the *hard* breakpoints, where a
history may have a kink or a jump), so every piece is an entire function (a sum of exponentials
times polynomials).  It is at most ``8 / |lambda|`` long for the largest rate of the ends, and
it is halved until the last two coefficients of its leaving wave and force are below
``resolve`` times the run's force scale (the halves are *soft* joins, which the other end
integrates across).  On each piece the end's ODE is solved by collocation of its integral form
with the spectral integration matrix (M62).  The number of terms is bounded by construction:
``nodes`` per piece (trailing coefficients below ``tol`` of the force scale are dropped, their
sum reported).  Events (separation, recontact, the rock's branches) are roots of the
interpolants, found by sampling and Brent's method (not certified).

The per-piece work is written once, over floats and flat arrays (pieces as rows of a 2-D
array, an end's state and parameters in named slots), and compiled with numba when it is
installed (:mod:`ultradrill_cli.jit`); ``RodParams.kernel = "python"`` runs the same functions
uncompiled.  The window-by-window driver :func:`solve` and the results stay in Python.

An exact representation (sums of ``c s^p exp(lambda s)``, merged by rate and power) was built
first and dropped: after many resonant reflections the polynomials are Laguerre-like and their
monomial coefficients cancel (``docs/model.md`` 5.7 gives the measured error growth).

Ends:

* top: ``"mass"`` (a rigid mass striking at ``velocity``, in direct contact or behind a linear
  contact stiffness; unilateral), ``"free"``, or a prescribed history: ``"incident"`` (the wave
  sent down; the top absorbs what arrives), ``"force"`` (the force on the top) or
  ``"velocity"``;
* foot: ``"free"``, ``"wall"`` (rigid, unilateral), ``"spring"`` (linear, bilateral) or
  ``"rock"`` (the threshold law of :mod:`ultradrill_cli.rock`, (M50)-(M51), with removal).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.polynomial import chebyshev as cheb

from .impact_laws import body_impact, horn_impact
from .jit import compiling, njit, python_twin
from .motion import brent_root_step
from .rock import envelope_force, episode_dissipation, permanent_penetration

MESSAGES = {
    0: "reached the end of the run",
    1: "stopped after max_pieces pieces",
    2: "events chatter: more than 8 events at one instant, or 4096 in one transit (the block "
       "accumulating impacts on the ringing top: Zeno)",
    3: "stopped after max_events events",
    4: "stopped after max_wall_s of wall time",
    5: "the block is pinched between the stem's top and the horn (not modelled: the run stops)",
}

MAX_WINDOW_EVENTS = 4096
"""Events of one end in one window (a transit time) beyond which the run stops as chattering:
the block's impacts on a ringing top accumulating (Zeno), which nothing here sums."""

RATE_TIMES_PIECE = 8.0
"""Largest ``|lambda| h`` of a piece: the interpolant of ``exp(lambda s)`` on it then has
coefficients ``~ I_k(4)``, below 1e-16 of the first from degree 23 on."""


# ---------------------------------------------------------------------------------------------
# Flat arrays of the kernel: slots and codes

P_T0, P_T1, P_HARD, P_NC, P_C = 0, 1, 2, 3, 4
"""A piece row: ``[t0, t1, hard (1.0 or 0.0), number of coefficients, coefficients...]``."""

QUANTITIES = ("N", "v", "w", "V", "X")
"""The quantities of an end, in the order of their coefficient blocks in a quantity row
``[t0, t1, N coefficients, v coefficients, ...]`` (``nodes`` each; ``V``, ``X`` the mass's)."""
NQ = len(QUANTITIES)

# an end's state: its quantities first (slot = index in QUANTITIES), then the rock's
S_N, S_VEL, S_W, S_MASS_V, S_MASS_X, S_PHASE, S_SURFACE, S_DMAX, S_DR, S_COMMITTED, S_ADVANCE, \
    S_RADIATED, S_RELAX_N, S_RELAX_T, S_HORN_LOSS, S_HORN_WORK, S_PEAK, S_BODY_X, \
    S_BODY_V, S_REL_SURFACE, S_REL_DMAX, S_REL_DR, S_REL_COMMITTED, S_REL_ADVANCE, \
    S_REL_PEAK = range(25)
S_SIZE = 25
# S_REL_*: the rock's state just before the foot's last release (its surface, episode and
# peak), for a retouch (:func:`_foot_event`)

# an end's parameters
E_KIND, E_MASS, E_KC, E_STIFFNESS, E_K1, E_K2, E_FC, E_REMOVAL, E_DAMP, E_GRAV, E_HORN, E_A1, \
    E_F0, E_HAMP, E_HW, E_HPH, E_ZENO, E_BODY_M, E_BODY_A = range(19)
E_SIZE = 19
# E_BODY_M, E_BODY_A: the transducer body carrying the horn (kg; 0: fixed) and its acceleration
# down the rod from its constant force (the preload, m/s^2); S_BODY_X, S_BODY_V its
# displacement and velocity down the rod
# E_HAMP, E_HW, E_HPH: the horn's vibration, amplitude (m), angular frequency (rad/s) and phase
# at t = 0 (rad): its face at E_HORN - E_HAMP cos(E_HW t + E_HPH), down the rod

TOP_MASS, TOP_FREE, TOP_INCIDENT, TOP_FORCE, TOP_VELOCITY = range(5)
TOP_KINDS = ("mass", "free", "incident", "force", "velocity")
FOOT_FREE, FOOT_WALL, FOOT_SPRING, FOOT_ROCK = range(4)
FOOT_KINDS = ("free", "wall", "spring", "rock")
PH_CONTACT, PH_FREE, PH_K1, PH_K2, PH_ON_HORN = range(5)
EV_CONTACT, EV_SEPARATION, EV_RELEASE, EV_CRUSH, EV_UNLOAD, EV_HORN, EV_HORN_RELEASE, \
    EV_PINCH, EV_RETOUCH = range(9)
EVENT_NAMES = ("contact", "separation", "release", "crush", "unload", "horn", "horn_release",
               "pinch", "retouch")
# EV_RETOUCH: a foot contact that goes on with the blow it was released from (the rock's
# spring had not relaxed to its crushing threshold: :func:`_foot_event`); recorded in place
# of the contact
RELAXED = 1e-9
"""A rock with no threshold (``F_c = 0``) has sprung back from a blow once its spring holds
less than this fraction of the blow's peak force (:func:`_foot_event`)."""
ADV_OK, ADV_CHATTER, ADV_PINCH = 0, 1, 2
"""What :func:`advance_end` returns first: the window done, events chattering (more than 8 at
one instant), or the block pinched between the stem's top and the horn (not modelled)."""
WHERE_TOP, WHERE_FOOT = 0, 1

# the run's context: limits in, counters out
(C_HMAX, C_FLOOR, C_RESOLVE, C_TAU, C_TINY_F, C_TINY_W, C_HALVINGS, C_UNRESOLVED,
 C_TRUNCATED, C_TAIL, C_MAX_TERMS, C_MERGE, C_MERGED, C_KEPT) = range(14)
C_SIZE = 14
# C_MERGE: an arriving breakpoint whose jump is at most this (N) is tried as a soft join
# (0: never); C_MERGED / C_KEPT count the breakpoints so tried that were merged / kept

V_T, V_WHERE, V_KIND, V_VALUE, V_SURFACE, V_PEAK, V_W, V_VEL, V_MASS_V, V_MASS_X, V_BODY_X, \
    V_BODY_V, V_PHASE, V_TOP_W, V_TOP_VEL, V_TOP_MASS_V, V_TOP_MASS_X = range(17)
V_SIZE = 17
"""An event row: time, end, kind, the end's force N at the event; after it, at the foot, the
rock's surface (the foot's position at which it touches, m down) and the largest force of
the contact episode so far (N); the end's displacement and velocity (m, m/s, down) and, at
the top, the mass's velocity and position (m/s, m), the body's displacement and velocity
(m, m/s) and the end's phase after it (``PH_*``); and, at either end, the top's displacement
and velocity and the mass's velocity and position at that time (from the top's pieces of the
window for a foot event; after a top event)."""

BRENT_TOL = 1e-15
"""Absolute and relative tolerance of an event's root, in the piece's own ``x`` on [-1, 1]."""
FACTORIALS = np.array([1.0, 1.0, 2.0, 6.0])


# ---------------------------------------------------------------------------------------------
# Chebyshev pieces


@lru_cache(maxsize=8)
def _basis(n: int):
    """Lobatto points on [-1, 1] (ascending), values -> coefficients, the integration matrix
    from the left end (for the local time ``s = h (x + 1) / 2``: ``int_0^s f = h Q f``), the
    event search's sampling points (``4 n + 1`` on [-1, 1]) and the Gauss-Legendre table of
    :func:`_integrals` (row ``k``: the ``max(k, 2)`` nodes and weights, exact for products of
    two pieces of ``k`` coefficients)."""
    x = -np.cos(np.pi * np.arange(n) / (n - 1))
    to_coef = np.linalg.inv(cheb.chebvander(x, n - 1))
    integ = np.empty((n, n))
    for k in range(n):
        unit = np.zeros(n)
        unit[k] = 1.0
        integ[:, k] = cheb.chebval(x, cheb.chebint(unit, lbnd=-1)) / 2
    gauss_x, gauss_w = np.zeros((n + 1, max(n, 2))), np.zeros((n + 1, max(n, 2)))
    for k in range(n + 1):
        gx, gw = np.polynomial.legendre.leggauss(max(k, 2))
        gauss_x[k, :len(gx)], gauss_w[k, :len(gw)] = gx, gw
    return (x, np.ascontiguousarray(to_coef), np.ascontiguousarray(integ @ to_coef),
            np.linspace(-1.0, 1.0, 4 * n + 1), gauss_x, gauss_w)


class Piece(NamedTuple):
    """A stretch ``[t0, t1)`` of a prescribed history: Chebyshev coefficients ``c`` on it.
    ``hard``: the history may have a kink or a jump at ``t0``."""

    t0: float
    t1: float
    c: np.ndarray
    hard: bool = True


def history(fun, t0: float, t1: float, nodes: int = 24) -> Piece:
    """A prescribed history on ``[t0, t1)`` from a function of time (interpolated)."""
    x, to_coef = _basis(nodes)[:2]
    return Piece(t0, t1, to_coef @ np.asarray(fun(t0 + (t1 - t0) * (x + 1) / 2), float))


def rectangular(amplitude: float, duration: float, start: float = 0.0) -> tuple:
    """A rectangular history: ``amplitude`` on ``[start, start + duration)``, 0 elsewhere."""
    return (Piece(start, start + duration, np.array([float(amplitude)])),)


def _piece_rows(pieces, width: int = 0) -> np.ndarray:
    """Pieces as rows ``[t0, t1, hard, n, c_0 .. c_{n-1}, 0 ...]`` of at least ``width``."""
    n_max = max([len(pc.c) for pc in pieces] + [1, width - P_C])
    rows = np.zeros((len(pieces), P_C + n_max))
    for i, pc in enumerate(pieces):
        rows[i, :P_C] = pc.t0, pc.t1, float(pc.hard), len(pc.c)
        rows[i, P_C:P_C + len(pc.c)] = pc.c
    return rows


@njit
def clenshaw(c, nc, x):
    """The Chebyshev series ``c[:nc]`` at ``x``: Clenshaw's recurrence, the operations of
    ``numpy.polynomial.chebyshev.chebval`` in its order.

    Parameters
    ----------
    c : ndarray
        Coefficients (at least ``nc``).
    nc : int
        Number of coefficients used, >= 1.
    x : float
        The point, on [-1, 1] for a piece.

    Returns
    -------
    float
    """
    if nc == 1:
        c0 = c[0]
        c1 = 0.0
    elif nc == 2:
        c0 = c[0]
        c1 = c[1]
    else:
        x2 = 2.0 * x
        c0 = c[nc - 2]
        c1 = c[nc - 1]
        for i in range(3, nc + 1):
            tmp = c0
            c0 = c[nc - i] - c1
            c1 = tmp + c1 * x2
    return c0 + c1 * x


@njit
def cheb_row(P, r, x):
    """Piece row ``r`` of ``P`` at the piece's own ``x`` on [-1, 1].

    Parameters
    ----------
    P : ndarray
        Piece rows ``[t0, t1, hard, n, c_0 .. c_{n-1}, ...]``.
    r : int
        The row.
    x : float
        The point, ``2 (t - t0) / (t1 - t0) - 1``.

    Returns
    -------
    float
    """
    return clenshaw(P[r, P_C:], int(P[r, P_NC]), x)


@njit
def _chebder(c, nc, der):
    """``der[:nc - 1]``: the derivative of the series ``c[:nc]`` (numpy's ``chebder``, in its
    order; ``c`` is overwritten)."""
    n = nc - 1
    for j in range(n, 2, -1):
        der[j - 1] = (2 * j) * c[j]
        c[j - 2] += (j * c[j]) / (j - 2)
    if n > 1:
        der[1] = 4 * c[2]
    der[0] = c[1]


@njit
def _collocate(a_mat, forcing, y0, h, q):
    """Node values of ``y`` with ``y' = A y + forcing`` and ``y(0) = y0`` on a piece of length
    ``h``: collocation of ``y = y0 + int_0^s (A y + forcing)`` (M62)."""
    d, n = forcing.shape
    lhs = np.eye(d * n)
    rhs = np.empty(d * n)
    for i in range(d):
        rhs[i * n:(i + 1) * n] = y0[i] + h * (q @ forcing[i])
        for j in range(d):
            lhs[i * n:(i + 1) * n, j * n:(j + 1) * n] -= h * (a_mat[i, j] * q)
    return np.linalg.solve(lhs, rhs).reshape(d, n)


@njit
def _scalar_ode(rate, forcing, y0, h, q):
    """``y' = rate y + forcing``, ``y(0) = y0``, node values."""
    n = forcing.shape[0]
    return _collocate(np.full((1, 1), rate), forcing.reshape(1, n), np.full(1, y0), h, q)[0]


# ---------------------------------------------------------------------------------------------
# The ends: node values of the leaving wave ``out`` and of the end's quantities ``quant`` on
# one piece, and the event functions to watch (``evg`` node values, ``evk`` kinds; an event is
# its function falling through 0); each returns the number of event functions


@njit
def _top_phase(ep, z, st, a, hv, s, h, q, out, quant, evg, evk, tn):
    """The top on one piece: ``a`` the wave arriving from below, ``hv`` the prescribed history
    (node values at the times ``tn``; ``s = tn - t`` from the piece's start)."""
    kind = int(ep[E_KIND])
    f0 = ep[E_F0]                   # a constant force pressing on the top (N, compressive)
    if kind == TOP_MASS and st[S_PHASE] == PH_ON_HORN:
        # the block rides the horn's face (its stuck impacts' limit): X = H(t), the top free
        out[:] = f0 - a
        v = (out - a) / z
        quant[S_N, :] = 0.0
        quant[S_VEL, :] = v
        quant[S_W, :] = st[S_W] + h * (q @ v)
        wt = ep[E_HW] * tn + ep[E_HPH]
        bv = _body_velocity_nodes(ep, st, s, tn)
        quant[S_MASS_X, :] = _horn_face_nodes(ep, st, s, tn)
        quant[S_MASS_V, :] = bv + ep[E_HAMP] * ep[E_HW] * np.sin(wt)
        evg[0, :] = quant[S_W] - quant[S_MASS_X]          # the stem's top reaching it: a pinch
        evk[0] = EV_PINCH
        # the face's push on the block (its acceleration down less g, per unit mass): it holds
        # the block while >= 0 (M17); with a free body c + (1 - K) A w^2 cos(theta) - g
        mb, m = ep[E_BODY_M], ep[E_MASS]
        kk = m / (mb + m) if mb > 0.0 else 0.0
        c = (mb * ep[E_BODY_A] + m * ep[E_GRAV]) / (mb + m) if mb > 0.0 else 0.0
        evg[1, :] = c + (1.0 - kk) * ep[E_HAMP] * ep[E_HW] ** 2 * np.cos(wt) - ep[E_GRAV]
        evk[1] = EV_HORN_RELEASE
        return 2
    if kind == TOP_FREE or (kind == TOP_MASS and st[S_PHASE] == PH_FREE):
        out[:] = f0 - a                                    # free end under f0: f + g = f0
        v = (out - a) / z
        quant[S_N, :] = 0.0
        quant[S_VEL, :] = v
        quant[S_W, :] = st[S_W] + h * (q @ v)
        if kind == TOP_FREE:
            return 0
        g = ep[E_GRAV]              # the block's own flight, under gravity (down +)
        quant[S_MASS_V, :] = st[S_MASS_V] + g * s
        quant[S_MASS_X, :] = st[S_MASS_X] + st[S_MASS_V] * s + 0.5 * g * s * s
        evg[0, :] = quant[S_W] - quant[S_MASS_X]          # gap, rod top below the mass
        evk[0] = EV_CONTACT
        if math.isinf(ep[E_HORN]):
            return 1
        # gap to the horn above the mass, its face vibrating (still when E_HAMP = 0)
        evg[1, :] = quant[S_MASS_X] - _horn_face_nodes(ep, st, s, tn)
        evk[1] = EV_HORN
        return 2
    if kind != TOP_MASS:
        if kind == TOP_INCIDENT:
            out[:] = hv
        elif kind == TOP_FORCE:
            out[:] = hv - a
        else:
            out[:] = z * hv + a
        v = (out - a) / z
        quant[S_N, :] = out + a
        quant[S_VEL, :] = v
        quant[S_W, :] = st[S_W] + h * (q @ v)
        return 0
    m, kc = ep[E_MASS], ep[E_KC]
    if math.isinf(kc):
        # (M63): m V' = m g - N, the top's force N + f0 = Z V + 2 a:
        # V' = -(Z/m) V - (2 a - f0)/m + g
        big_v = _scalar_ode(-z / m, -(2.0 * a - f0) / m + ep[E_GRAV], st[S_MASS_V], h, q)
        x = st[S_MASS_X] + h * (q @ big_v)
        out[:] = z * big_v + a
        quant[S_N, :] = z * big_v + 2.0 * a - f0
        quant[S_VEL, :] = big_v
        quant[S_W, :] = x
        quant[S_MASS_V, :] = big_v
        quant[S_MASS_X, :] = x
        evg[0, :] = quant[S_N]
        evk[0] = EV_SEPARATION
        return _horn_watch(ep, st, s, quant, evg, evk, tn)
    # (M64): N = kc (X - w), m V' = -N, Z w' = N - 2 g
    a_mat = np.empty((2, 2))
    a_mat[0, 0], a_mat[0, 1], a_mat[1, 0], a_mat[1, 1] = -kc / z, kc, -1.0 / m, 0.0
    forcing = np.zeros((2, a.shape[0]))
    forcing[0, :] = kc / z * (2.0 * a - f0)
    forcing[1, :] = ep[E_GRAV]
    y0 = np.empty(2)
    y0[0], y0[1] = st[S_N], st[S_MASS_V]
    y = _collocate(a_mat, forcing, y0, h, q)
    x = st[S_MASS_X] + h * (q @ y[1])
    out[:] = y[0] + f0 - a
    quant[S_N, :] = y[0]
    quant[S_VEL, :] = (y[0] + f0 - 2.0 * a) / z
    quant[S_W, :] = x - y[0] / kc
    quant[S_MASS_V, :] = y[1]
    quant[S_MASS_X, :] = x
    evg[0, :] = y[0]
    evk[0] = EV_SEPARATION
    return _horn_watch(ep, st, s, quant, evg, evk, tn)


@njit
def _horn_watch(ep, st, s, quant, evg, evk, tn):
    """With the mass on the top, the horn is watched too: the stem carrying the block up to
    it is the pinch, which is not modelled (the run stops there)."""
    if math.isinf(ep[E_HORN]):
        return 1
    evg[1, :] = quant[S_MASS_X] - _horn_face_nodes(ep, st, s, tn)
    evk[1] = EV_PINCH
    return 2


@njit
def _foot_phase(ep, z, st, d, h, q, out, quant, evg, evk, tn):
    """The foot on one piece; ``d`` the wave arriving from above (node values at the times
    ``tn``)."""
    kind = int(ep[E_KIND])
    if kind == FOOT_FREE or st[S_PHASE] == PH_FREE:
        v = 2.0 * d / z                                    # free end: g = -f
        quant[S_N, :] = 0.0
        quant[S_VEL, :] = v
        quant[S_W, :] = st[S_W] + h * (q @ v)
        out[:] = -d
        if kind == FOOT_WALL:
            evg[0, :] = -quant[S_W]
            evk[0] = EV_CONTACT
            return 1
        if kind == FOOT_ROCK:       # the foot reaches the foot of the unloading line
            evg[0, :] = st[S_SURFACE] + st[S_DR] - quant[S_W]
            if ep[E_DAMP] > 0.0:    # which, with the dashpot, relaxes back up to it (M68)
                evg[0, :] += (st[S_RELAX_N] / ep[E_K2]) * np.exp(
                    -(ep[E_K2] / ep[E_DAMP]) * (tn - st[S_RELAX_T]))
            evk[0] = EV_CONTACT
            return 1
        return 0
    if kind == FOOT_WALL:
        out[:] = d
        quant[S_N, :] = 2.0 * d
        quant[S_VEL, :] = 0.0
        quant[S_W, :] = st[S_W]
        evg[0, :] = quant[S_N]
        evk[0] = EV_RELEASE
        return 1
    c = ep[E_DAMP]
    if kind == FOOT_SPRING:
        k = ep[E_STIFFNESS]
        if c == 0.0:
            n = _scalar_ode(-k / z, 2.0 * k / z * d, st[S_N], h, q)   # (M65)
            out[:] = n - d
            quant[S_N, :] = n
            quant[S_VEL, :] = (2.0 * d - n) / z
            quant[S_W, :] = n / k
            return 0
        # a dashpot c beside the spring (M68): the spring's force is the state
        ne = _scalar_ode(-k / (z + c), 2.0 * k / (z + c) * d, k * st[S_W], h, q)
        vel = (2.0 * d - ne) / (z + c)
        quant[S_N, :] = ne + c * vel
        quant[S_VEL, :] = vel
        quant[S_W, :] = ne / k
        out[:] = quant[S_N] - d
        return 0
    k1, k2, f_c = ep[E_K1], ep[E_K2], ep[E_FC]
    zc = z + c                  # the rock's dashpot c in parallel with its law (M68)
    if st[S_PHASE] == PH_K1:    # crushing, on the virgin curve (M50)
        n0 = st[S_N] if c == 0.0 else k1 * (st[S_W] - st[S_SURFACE] - f_c / k2 + f_c / k1)
        n = _scalar_ode(-k1 / zc, 2.0 * k1 / zc * d, n0, h, q)
        quant[S_W, :] = st[S_SURFACE] + (f_c / k2 - f_c / k1 + n / k1)
        evg[0, :] = 2.0 * d - n                            # Z d', the turning point
        evk[0] = EV_UNLOAD
        n_ev = 1
    else:                       # elastic, on the line k2 (d - d_r)
        n0 = st[S_N] if c == 0.0 else k2 * (st[S_W] - st[S_SURFACE] - st[S_DR])
        n = _scalar_ode(-k2 / zc, 2.0 * k2 / zc * d, n0, h, q)
        quant[S_W, :] = st[S_SURFACE] + (st[S_DR] + n / k2)
        n_hit = envelope_force(max(st[S_DMAX], f_c / k2), k1, k2, f_c)
        evg[0, :] = n if c == 0.0 else n + c * (2.0 * d - n) / zc     # the whole contact force
        evk[0] = EV_RELEASE
        evg[1, :] = n_hit - n
        evk[1] = EV_CRUSH
        n_ev = 2
    if c == 0.0:
        out[:] = n - d
        quant[S_N, :] = n
        quant[S_VEL, :] = (2.0 * d - n) / z
        return n_ev
    vel = (2.0 * d - n) / zc
    quant[S_N, :] = n + c * vel
    quant[S_VEL, :] = vel
    out[:] = quant[S_N] - d
    return n_ev


@njit(nrt=False)
def _horn_face(ep, st, s, t):
    """The horn's face, down the rod (m), at local time ``s`` of a piece (absolute ``t``): its
    rest position, moved with the body, less the tip's vibration ``u = E_HAMP cos(E_HW t +
    E_HPH)`` (the tip's u is up, towards the transducer)."""
    return ep[E_HORN] + _body(ep, st, s, t)[0] - ep[E_HAMP] * np.cos(ep[E_HW] * t + ep[E_HPH])


@njit(nrt=False)
def _body(ep, st, s, t):
    """``(b, b')``: the transducer body's displacement and velocity down the rod at local time
    ``s`` of a piece (absolute ``t``).  Fixed: 0.  Free, the block in flight: a parabola under
    its constant force.  Free, the block riding the face (mass ratio ``K = m / (M_b + m)``):
    ``b'' = c - K A w^2 cos(theta)``, ``c = (M_b a_b + m g) / (M_b + m)``, in closed form."""
    if ep[E_BODY_M] == 0.0:
        return 0.0 * s, 0.0 * s
    b0, v0, ab = st[S_BODY_X], st[S_BODY_V], ep[E_BODY_A]
    if st[S_PHASE] != PH_ON_HORN:
        return b0 + v0 * s + 0.5 * ab * s * s, v0 + ab * s
    m, mb, a, w = ep[E_MASS], ep[E_BODY_M], ep[E_HAMP], ep[E_HW]
    kk = m / (mb + m)
    c = (mb * ab + m * ep[E_GRAV]) / (mb + m)
    th0 = w * (t - s) + ep[E_HPH]
    th = w * t + ep[E_HPH]
    b = (b0 + v0 * s + 0.5 * c * s * s + kk * a * (np.cos(th) - np.cos(th0))
         + kk * a * w * np.sin(th0) * s)
    v = v0 + c * s - kk * a * w * (np.sin(th) - np.sin(th0))
    return b, v


@njit
def _horn_face_nodes(ep, st, s, t):
    """:func:`_horn_face` at the nodes ``s`` (local) and ``t`` (absolute) of a piece."""
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = _horn_face(ep, st, s[i], t[i])
    return out


@njit
def _body_velocity_nodes(ep, st, s, t):
    """The body's velocity (:func:`_body`) at the nodes of a piece."""
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = _body(ep, st, s[i], t[i])[1]
    return out


@njit(nrt=False)
def _top_event(ep, st, kind, t):
    """The top's state after ``separation``, ``contact`` or ``horn`` at ``t`` (the mass strikes
    the horn, moving at ``u'``, which the impact does not change: eq. 11,
    :func:`impact_laws.horn_impact`; its restitution loss and the work the horn did, booked)."""
    if kind == EV_HORN:
        v, m, mb = st[S_MASS_V], ep[E_MASS], ep[E_BODY_M]
        wt = ep[E_HW] * t + ep[E_HPH]
        vib = ep[E_HAMP] * ep[E_HW] * math.sin(wt)       # the tip's vibration velocity, down
        bv = st[S_BODY_V]
        if mb == 0.0:       # a fixed body: eq. 11
            vp, bp, mu = horn_impact(v, vib, ep[E_A1]), 0.0, m
        else:               # a free body: eq. 14 on velocities relative to the vibration
            vp, bp = body_impact(v, bv, vib, mb / m, ep[E_A1])
            mu = m * mb / (m + mb)
        loss = 0.5 * mu * (v - bv - vib) ** 2 * (1.0 - ep[E_A1] * ep[E_A1])
        # the block would be back on the face within zeno_time (its relative speed against the
        # face's acceleration beyond g): the impacts accumulate; it sticks, riding the horn
        # (the rigid solver's rule (M15)-(M17)); the relative motion left is lost
        over = ep[E_BODY_A] * (mb > 0.0) + ep[E_HAMP] * ep[E_HW] ** 2 * math.cos(wt) \
            - ep[E_GRAV]
        rel = vp - bp - vib
        if over > 0.0 and rel <= 0.5 * over * ep[E_ZENO]:
            loss += 0.5 * mu * rel * rel
            common = (m * (vp - vib) + mb * bp) / (m + mb) if mb > 0.0 else 0.0
            vp, bp = common + vib, common
            st[S_PHASE] = PH_ON_HORN
        st[S_HORN_LOSS] += loss
        st[S_HORN_WORK] += 0.5 * m * (vp * vp - v * v) + 0.5 * mb * (bp * bp - bv * bv) + loss
        st[S_MASS_V], st[S_BODY_V] = vp, bp
        return
    if kind == EV_HORN_RELEASE:
        st[S_PHASE] = PH_FREE
        return
    if kind == EV_PINCH:        # the run stops here (not modelled)
        return
    st[S_PHASE] = PH_FREE if kind == EV_SEPARATION else PH_CONTACT
    st[S_N] = 0.0
    if math.isinf(ep[E_KC]):
        st[S_MASS_X] = st[S_W]                             # in direct contact: one body


@njit(nrt=False)
def _event_state(events, i, st):
    """The end's state after the event of row ``i`` into its columns."""
    events[i, V_SURFACE], events[i, V_PEAK] = st[S_SURFACE], st[S_PEAK]
    events[i, V_W], events[i, V_VEL] = st[S_W], st[S_VEL]
    events[i, V_MASS_V], events[i, V_MASS_X] = st[S_MASS_V], st[S_MASS_X]
    events[i, V_BODY_X], events[i, V_BODY_V] = st[S_BODY_X], st[S_BODY_V]
    events[i, V_PHASE] = st[S_PHASE]


@njit(nrt=False)
def _yield(ep, st, n_el, dmax):
    """The rock just put on its crushing line (phase K1), its spring holding ``n_el`` before
    and the episode's deepest point ``dmax``: the spring's energy and the episode's
    dissipation before and after (as :func:`_foot_elastic_energy` and :func:`_dissipation`)
    are equal where the force meets the crushing line continuously.  A spring met above it
    (touched again while it relaxed, on the rock the removal cleared) yields at once, and what
    it held above the crushing state at this penetration is dissipated, booked with the
    committed episodes."""
    k1, k2, f_c = ep[E_K1], ep[E_K2], ep[E_FC]
    d = st[S_W] - st[S_SURFACE]
    before = n_el * n_el / (2.0 * k2) + episode_dissipation(dmax, k1, k2, f_c)
    n_cr = st[S_N] if ep[E_DAMP] == 0.0 else envelope_force(d, k1, k2, f_c)
    after = n_cr * n_cr / (2.0 * k2) + episode_dissipation(max(st[S_DMAX], d), k1, k2, f_c)
    if before > after:
        st[S_COMMITTED] += before - after


@njit(nrt=False)
def _foot_event(ep, st, kind, t):
    """The foot's state after an event at ``t`` (the rock law's branches, (M50)-(M51)); the
    kind of event taken: ``kind``, or :data:`EV_RETOUCH` for a contact that goes on with the
    blow.

    With a dashpot (M68) the rock's spring relaxes after a release (``S_RELAX_N``), and the
    removal has cleared the crushed depth at the release.  A foot that touches the rock again
    while its spring still holds more than the crushing threshold ``F_c`` (and, for a rock with
    none, more than :data:`RELAXED` of the blow's peak: within microseconds, a lift inside the
    blow as the waves in the stem ring) meets a rock that has not sprung back: the cleared
    surface would be virgin rock loaded above its crushing line, which the law cannot hold.
    The release is undone (a retouch): the surface, the episode's deepest point, its
    permanent penetration and peak are those before the release, and the foot goes on with the
    blow on its elastic line, the spring's force continuous (``k2 (w - s - d_r)`` is what the
    relaxed spring holds).  What the dashpot took while the spring relaxed stays booked."""
    if int(ep[E_KIND]) == FOOT_WALL:
        st[S_PHASE] = PH_FREE if kind == EV_RELEASE else PH_CONTACT
        st[S_N] = 0.0
        return kind
    k1, k2, f_c = ep[E_K1], ep[E_K2], ep[E_FC]
    if kind == EV_CONTACT:
        taken = EV_CONTACT
        if ep[E_DAMP] > 0.0:
            ne = k2 * (st[S_W] - st[S_SURFACE] - st[S_DR])
            if ne > f_c and ne > RELAXED * st[S_REL_PEAK]:      # a retouch: the release undone
                st[S_SURFACE], st[S_DMAX], st[S_DR] = (st[S_REL_SURFACE], st[S_REL_DMAX],
                                                       st[S_REL_DR])
                st[S_COMMITTED], st[S_ADVANCE] = st[S_REL_COMMITTED], st[S_REL_ADVANCE]
                taken = EV_RETOUCH
        st[S_N] = 0.0
        # a new contact episode, or the blow's own going on
        st[S_PEAK] = st[S_REL_PEAK] if taken == EV_RETOUCH else 0.0
        st[S_PHASE] = PH_K1 if max(st[S_DMAX], f_c / k2) <= st[S_DR] else PH_K2
        if ep[E_DAMP] > 0.0:        # met before its spring had relaxed: what is left of it
            ne = k2 * (st[S_W] - st[S_SURFACE] - st[S_DR])
            st[S_RADIATED] -= ne * ne / (2.0 * k2)
            st[S_RELAX_N] = 0.0
            if st[S_PHASE] == PH_K1:        # straight onto the crushing line (F_c = 0)
                _yield(ep, st, ne, st[S_DMAX])
        return taken
    elif kind == EV_CRUSH:
        d = st[S_W] - st[S_SURFACE]
        n_el = st[S_N] if ep[E_DAMP] == 0.0 else k2 * (d - st[S_DR])
        st[S_PHASE] = PH_K1
        st[S_N] = envelope_force(max(st[S_DMAX], f_c / k2), k1, k2, f_c)
        _yield(ep, st, n_el, st[S_DMAX])
    elif kind == EV_UNLOAD:
        st[S_PHASE] = PH_K2
        st[S_DMAX] = st[S_W] - st[S_SURFACE]
        st[S_DR] = permanent_penetration(st[S_DMAX], k1, k2, f_c)
    elif kind == EV_RELEASE:
        st[S_REL_SURFACE], st[S_REL_DMAX], st[S_REL_DR] = st[S_SURFACE], st[S_DMAX], st[S_DR]
        st[S_REL_COMMITTED], st[S_REL_ADVANCE] = st[S_COMMITTED], st[S_ADVANCE]
        st[S_REL_PEAK] = st[S_PEAK]
        if ep[E_DAMP] > 0.0:        # the rock's spring relaxes through its dashpot (M68)
            ne = k2 * (st[S_W] - st[S_SURFACE] - st[S_DR])
            st[S_RADIATED] += ne * ne / (2.0 * k2)
            st[S_RELAX_N], st[S_RELAX_T] = ne, t
        st[S_PHASE] = PH_FREE
        st[S_N] = 0.0
        if ep[E_REMOVAL] != 0.0:    # the crushed depth is cleared; the next blow meets virgin rock
            st[S_COMMITTED] += episode_dissipation(st[S_DMAX], k1, k2, f_c)
            st[S_ADVANCE] += st[S_DR]
            st[S_SURFACE] += st[S_DR]
            st[S_DMAX] = 0.0
            st[S_DR] = 0.0
    return kind


# ---------------------------------------------------------------------------------------------
# Events


@njit
def _first_root(ec, r, h, tiny, xs):
    """First local time in ``(0, h]`` where the interpolant (row ``r`` of ``ec``) falls below
    ``-tiny`` (its value at 0 being >= -tiny), at its crossing of 0; -1 if it does not.
    Sampled at the points ``xs``, then Brent's method (:func:`roots.brent_root_step`) on the
    first sign change: a dip below 0 between two samples is missed (not certified). A function
    that starts at 0, rises and falls back before the first sample (a block that leaves the
    top for a few nanoseconds) is followed on finer grids towards the start."""
    prev = cheb_row(ec, r, xs[0])
    for i in range(1, xs.shape[0]):
        val = cheb_row(ec, r, xs[i])
        if val < -tiny:
            lo = xs[i - 1]
            if prev <= 0.0 and i == 1:
                # at the start the function is 0 (the caller found it not falling: it rises
                # first); a rise shorter than the first sampling step is looked for on ever
                # finer grids towards the start, down to 1e-15 of the piece
                width = xs[1] - xs[0]
                while prev <= 0.0 and width > 1e-15:
                    width /= 32.0
                    for k in range(1, 33):
                        v = cheb_row(ec, r, xs[0] + k * width)
                        if v > 0.0:
                            lo, prev = xs[0] + k * width, v
                            break
                if prev > 0.0:       # the first negative sample after the rise
                    step = width
                    xi, val = lo + step, cheb_row(ec, r, lo + step)
                    while val >= -tiny and xi < xs[1]:
                        lo, prev = xi, val
                        step *= 2.0
                        xi = min(lo + step, xs[1])
                        val = cheb_row(ec, r, xi)
                    xpre, fpre, xcur, fcur = lo, prev, xi, val
                else:
                    return 0.0
            elif prev <= 0.0:
                return 0.5 * h * (xs[i - 1] + 1.0)
            else:
                xpre, fpre, xcur, fcur = xs[i - 1], prev, xs[i], val
            xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
            for _ in range(100):
                done, xpre, fpre, xcur, xblk, fblk, spre, scur = brent_root_step(
                    xpre, fpre, xcur, fcur, xblk, fblk, spre, scur, BRENT_TOL, BRENT_TOL)
                if done:
                    break
                fcur = cheb_row(ec, r, xcur)
            return 0.5 * h * (xcur + 1.0)
        prev = val
    return -1.0


@njit
def _starts_outside(ec, r, tiny, c, der):
    """The event fires at the start of the piece: the first of ``g(0)``, ``g'(0) h``,
    ``g''(0) h^2 / 2``, ... that is not negligible is negative (at a separation the gap and
    its rate both start at 0: the sign is the curvature's).  Negligible: below ``tiny`` for the
    value, and ``(4 n^2)^j`` times that for the j-th derivative, the growth of rounding when an
    interpolant of n coefficients is differentiated.  ``c``, ``der``: work arrays."""
    nc = int(ec[r, P_NC])
    c[:nc] = ec[r, P_C:P_C + nc]
    grow = 4.0 * nc ** 2
    for j in range(4):
        # the Taylor term g^(j)(0) h^j / j! in s = h (x + 1) / 2 is c^(j)(-1) 2^j / j! in x
        val = clenshaw(c, nc, -1.0) * 2.0 ** j / FACTORIALS[j]
        if val < -tiny * grow ** j:
            return True
        if val > tiny * grow ** j:
            return False
        if nc > 1:
            _chebder(c, nc, der)
            nc -= 1
            c[:nc] = der[:nc]
        else:
            c[0] = 0.0
    return False


# ---------------------------------------------------------------------------------------------
# One end over one window


@njit
def _room(a, n):
    """``a``, or a copy with more rows when row ``n`` does not fit."""
    if n < a.shape[0]:
        return a
    b = np.zeros((2 * a.shape[0] + 8, a.shape[1]))
    b[:n] = a[:n]
    return b


@njit
def _within(pieces, n_rows, b0, b1, idx):
    """``idx[:m]``: the rows overlapping ``[b0, b1)``; returns ``m``."""
    m = 0
    for i in range(n_rows):
        if pieces[i, P_T1] > b0 and pieces[i, P_T0] < b1:
            idx[m] = i
            m += 1
    return m


@njit
def _values(pieces, idx, m, t, out):
    """``out``: the history at the nodes ``t`` of a piece (one smooth stretch, possibly over
    several soft pieces ``idx[:m]``; 0 where none).  Each node takes the piece that holds it
    once moved a hair towards the piece's middle: the end nodes sit on breakpoints, where the
    history may jump, and must see the side they belong to."""
    n = t.shape[0]
    if n == 0:
        return
    mid = 0.5 * (t[0] + t[n - 1])
    for j in range(n):
        out[j] = 0.0
        # a hair towards the middle: at least a few units of the last place of t (a piece of
        # picoseconds between two breakpoints, at a time of milliseconds), never past it
        off = abs(mid - t[j])
        hair = min(0.5 * off, max(1e-9 * off, 8.9e-16 * abs(t[j])))
        pick = t[j] + (hair if mid > t[j] else -hair)
        k = m - 1
        while k >= 0 and pieces[idx[k], P_T0] > pick:
            k -= 1
        if k >= 0:
            i = idx[k]
            if pick < pieces[i, P_T1]:
                out[j] = cheb_row(pieces, i, 2.0 * (t[j] - pieces[i, P_T0])
                                  / (pieces[i, P_T1] - pieces[i, P_T0]) - 1.0)


@njit
def _jump(pieces, i, hmax):
    """The jump of a history at the start of piece row ``i`` from the row before it, which ends
    there: the larger of the jump in value and that in slope times ``hmax`` (N)."""
    left, right = pieces[i - 1], pieces[i]
    if not (left[P_T1] > left[P_T0] and right[P_T1] > right[P_T0]):
        return math.inf
    nl, nr = int(left[P_NC]), int(right[P_NC])
    v_l, v_r, d_l, d_r = 0.0, 0.0, 0.0, 0.0
    for k in range(nl):         # T_k(1) = 1, T_k'(1) = k^2
        v_l += left[P_C + k]
        d_l += k * k * left[P_C + k]
    for k in range(nr):         # T_k(-1) = (-1)^k, T_k'(-1) = (-1)^(k+1) k^2
        sign = 1.0 if k % 2 == 0 else -1.0
        v_r += sign * right[P_C + k]
        d_r -= sign * k * k * right[P_C + k]
    d_l *= 2.0 / (left[P_T1] - left[P_T0])
    d_r *= 2.0 / (right[P_T1] - right[P_T0])
    return max(abs(v_r - v_l), abs(d_r - d_l) * hmax)


@njit
def _breaks(t0, t1, arriving, n_arr, hist, n_hist, merge, hmax):
    """``(times, weak)``: ``t0``, the hard breakpoints of the arriving pieces and of the history
    inside the window, ``t1``; breakpoints closer than 1e-12 of the window are one (an arrival
    is a sent time plus ``tau``, a window edge a multiple of it: the two differ by rounding).
    ``weak[i]``: breakpoint ``i`` is an arriving one whose jump (:func:`_jump`) is at most
    ``merge`` (N): a candidate to be integrated across as a soft join (:func:`advance_end`
    keeps it when that fails)."""
    inner = np.empty(n_arr + 2 * n_hist)
    soft = np.zeros(n_arr + 2 * n_hist)
    m = 0
    for i in range(n_arr):
        b = arriving[i, P_T0]
        if arriving[i, P_HARD] != 0.0 and t0 < b < t1:
            inner[m] = b
            if merge > 0.0 and i > 0 and abs(arriving[i - 1, P_T1] - b) <= 1e-12 * (t1 - t0):
                soft[m] = 1.0 if _jump(arriving, i, hmax) <= merge else 0.0
            m += 1
    for i in range(n_hist):
        for b in (hist[i, P_T0], hist[i, P_T1]):
            if t0 < b < t1:
                inner[m] = b
                m += 1
    order = np.argsort(inner[:m])
    out = np.empty(m + 2)
    weak = np.zeros(m + 2, np.bool_)
    out[0] = t0
    k = 1
    for i in range(m + 1):
        b = inner[order[i]] if i < m else t1
        w = soft[order[i]] != 0.0 if i < m else False
        if b - out[k - 1] > 1e-12 * (t1 - t0):
            out[k] = b
            weak[k] = w
            k += 1
        elif not w:         # one breakpoint: weak only if every one merged into it is
            weak[k - 1] = False
    out[k - 1] = t1
    weak[k - 1] = False
    return out[:k], weak[:k]


@njit
def _phase(where, ep, z, st, arriving, ia, na, hist, ih, nh, t, h, x, q, a, hv, out, quant,
           evg, evk):
    """The end's phase on the piece ``[t, t + h)``: its node values (see :func:`_top_phase`)."""
    tn = t + h * (x + 1.0) / 2.0
    _values(arriving, ia, na, tn, a)
    if where == WHERE_TOP:
        _values(hist, ih, nh, tn, hv)
        return _top_phase(ep, z, st, a, hv, tn - t, h, q, out, quant, evg, evk, tn)
    return _foot_phase(ep, z, st, a, h, q, out, quant, evg, evk, tn)


@njit
def _hmax(where, ep, st, z, cx):
    """The longest piece of an end in its present phase: ``8 / rate`` for the largest rate of
    its law (M63)-(M65), (M68) and, at a top under a vibrating horn, the horn's angular
    frequency; a transit time where it has none (a free end, the mass in flight under a still
    horn: only the arriving wave's resolution then limits a piece)."""
    rate = 0.0
    kind = int(ep[E_KIND])
    phase = st[S_PHASE]
    if where == WHERE_TOP:
        if kind == TOP_MASS and phase == PH_CONTACT:
            kc, m = ep[E_KC], ep[E_MASS]
            rate = z / m if math.isinf(kc) else max(kc / z, math.sqrt(kc / m))
        if kind == TOP_MASS and ep[E_HAMP] > 0.0:
            # the horn's face is in the event functions (and the riding block's motion), which
            # the resolution test does not see: its angular frequency is a rate too
            rate = max(rate, ep[E_HW])
    elif phase != PH_FREE:
        zc = z + ep[E_DAMP]
        if kind == FOOT_SPRING:
            rate = ep[E_STIFFNESS] / zc
        elif kind == FOOT_ROCK:
            rate = max(ep[E_K1], ep[E_K2]) / zc
    if rate <= 0.0:
        return min(cx[C_HMAX], cx[C_TAU])
    return min(RATE_TIMES_PIECE / rate, cx[C_TAU])


@njit
def advance_end(where, ep, z, st, arriving, n_arr, hist, n_hist, t0, t1, cx, x, to_coef, q,
                xs):
    """One end over the window ``[t0, t1)``.

    Parameters
    ----------
    where : int
        ``WHERE_TOP`` or ``WHERE_FOOT``.
    ep : ndarray
        The end's parameters (``E_*`` slots); ``z`` the rod's impedance.
    st : ndarray
        The end's state at ``t0`` (``S_*`` slots), advanced in place to ``t1``.
    arriving, hist : ndarray
        Piece rows (``P_*``) of the wave arriving at the end and of its prescribed history;
        ``n_arr``, ``n_hist`` their numbers.
    t0, t1 : float
        The window.
    cx : ndarray
        The run's limits and counters (``C_*`` slots; the counters are updated).
    x, to_coef, q, xs : ndarray
        The Lobatto points, values -> coefficients, the integration matrix, the event search's
        sampling points (:func:`_basis`).

    Returns
    -------
    code : int
        ``ADV_OK``; ``ADV_CHATTER`` when events chatter (more than 8 at one instant);
        ``ADV_PINCH`` at a pinch (the event recorded, the end's state at it).
    sent, n_sent : ndarray, int
        Piece rows of the wave the end sends.
    quantities, n_q : ndarray, int
        Quantity rows (``[t0, t1]`` and ``NQ`` blocks of coefficients).
    events, n_ev : ndarray, int
        Event rows (``V_*``).
    """
    nodes = x.shape[0]
    nq_end = NQ if (where == WHERE_TOP and int(ep[E_KIND]) == TOP_MASS) else 3
    sent = np.zeros((16, P_C + nodes))
    quants = np.zeros((16, 2 + NQ * nodes))
    events = np.zeros((4, V_SIZE))
    n_sent, n_q, n_ev = 0, 0, 0
    a, hv, out = np.empty(nodes), np.empty(nodes), np.empty(nodes)
    quant = np.zeros((NQ, nodes))
    evg = np.zeros((2, nodes))
    evk = np.zeros(2, np.int64)
    ec = np.zeros((2, P_C + nodes))
    work, der = np.empty(nodes), np.empty(nodes)
    ia = np.empty(max(n_arr, 1), np.int64)
    ih = np.empty(max(n_hist, 1), np.int64)
    br, weak = _breaks(t0, t1, arriving, n_arr, hist, n_hist, cx[C_MERGE],
                       _hmax(where, ep, st, z, cx))
    eps = 1e-15 * (t1 - t0)
    bi = 0
    while bi < br.shape[0] - 1:
        # the stretch [b0, b1) to the next strong breakpoint; the weak ones inside it
        # (br[wk:bj]) are integrated across as soft joins where the pieces stay resolved
        bj = bi + 1
        while weak[bj]:
            bj += 1
        b0, b1 = br[bi], br[bj]
        wk, stop = bi + 1, b1
        bi = bj
        na = _within(arriving, n_arr, b0, b1, ia)
        nh = _within(hist, n_hist, b0, b1, ih)
        t, same_instant, hard = b0, 0, True
        graze, last_kind = -1, -1
        while t < b1 - eps:
            while stop == b1 and wk < bj and br[wk] <= t + eps:
                wk += 1             # a weak breakpoint where a piece starts: nothing to merge
            h = min(stop - t, _hmax(where, ep, st, z, cx))
            while True:     # halve the piece until its interpolants are resolved (M62)
                n_evf = _phase(where, ep, z, st, arriving, ia, na, hist, ih, nh, t, h, x, q,
                               a, hv, out, quant, evg, evk)
                tail = max(np.abs((to_coef @ out)[-2:]).max(),
                           np.abs((to_coef @ quant[S_N])[-2:]).max())
                if tail <= cx[C_RESOLVE] or h < 1e-6 * cx[C_TAU]:
                    if tail > cx[C_RESOLVE]:
                        cx[C_UNRESOLVED] += 1.0
                    break
                if stop == b1 and wk < bj and br[wk] < t + h - eps:
                    # across a weak breakpoint the piece is not resolved: keep it, as a hard
                    # breakpoint, and cut there first
                    stop = br[wk]
                    h = stop - t
                    cx[C_KEPT] += 1.0
                    continue
                h *= 0.5
                cx[C_HALVINGS] += 1.0
            fired, fired_at = -1, 0.0
            for e in range(n_evf):
                ec[e, P_NC] = nodes
                ec[e, P_C:] = to_coef @ evg[e]
            for e in range(n_evf):
                if evk[e] == graze:
                    continue
                tiny = cx[C_TINY_W] if evk[e] == EV_CONTACT else cx[C_TINY_F]
                if _starts_outside(ec, e, tiny, work, der):
                    fired = e
                    break
            if fired < 0:
                for e in range(n_evf):
                    tiny = cx[C_TINY_W] if evk[e] == EV_CONTACT else cx[C_TINY_F]
                    r = _first_root(ec, e, h, tiny, xs)
                    if evk[e] == graze and t + r <= t:
                        continue            # not again at this instant
                    if r >= 0.0 and (fired < 0 or r < fired_at):
                        fired, fired_at = e, r
            kind = evk[fired] if fired >= 0 else -1
            if fired >= 0 and t + fired_at == t:
                fired_at = 0.0      # below the resolution of the time: at this instant
            if fired >= 0 and 0.0 < fired_at < h:
                h = fired_at        # the same phase again, on the piece up to the event
                _phase(where, ep, z, st, arriving, ia, na, hist, ih, nh, t, h, x, q,
                       a, hv, out, quant, evg, evk)
            if fired >= 0 and fired_at == 0.0:
                # the foot grazing the rock: released and touching again at one instant (its
                # force and its speed against the relaxing surface both 0 to rounding): it
                # stays on the rock, not released again at this instant (a sticking rule)
                if (where == WHERE_FOOT and kind == EV_CONTACT and same_instant > 0
                        and last_kind == EV_RELEASE):
                    graze = EV_RELEASE
                last_kind = kind
                same_instant += 1
                if same_instant > 8 or n_ev >= MAX_WINDOW_EVENTS:
                    return ADV_CHATTER, sent, n_sent, quants, n_q, events, n_ev
                events = _room(events, n_ev)
                events[n_ev, V_T], events[n_ev, V_WHERE] = t, where
                events[n_ev, V_KIND], events[n_ev, V_VALUE] = kind, quant[S_N, 0]
                n_ev += 1
                if where == WHERE_TOP:
                    _top_event(ep, st, kind, t)
                else:
                    events[n_ev - 1, V_KIND] = _foot_event(ep, st, kind, t)
                _event_state(events, n_ev - 1, st)
                if kind == EV_PINCH:
                    return ADV_PINCH, sent, n_sent, quants, n_q, events, n_ev
                hard = True
                continue
            same_instant = 0
            graze, last_kind = -1, -1
            c_out = to_coef @ out
            n_keep = 1
            for i in range(nodes - 1, -1, -1):
                if abs(c_out[i]) >= cx[C_FLOOR]:
                    n_keep = i + 1
                    break
            cx[C_TRUNCATED] += np.abs(c_out[n_keep:]).sum()
            cx[C_TAIL] = max(cx[C_TAIL], np.abs(c_out[-3:]).max())
            cx[C_MAX_TERMS] = max(cx[C_MAX_TERMS], float(n_keep))
            sent = _room(sent, n_sent)
            sent[n_sent, P_T0], sent[n_sent, P_T1] = t, t + h
            sent[n_sent, P_HARD], sent[n_sent, P_NC] = 1.0 if hard else 0.0, n_keep
            sent[n_sent, P_C:P_C + n_keep] = c_out[:n_keep]
            n_sent += 1
            quants = _room(quants, n_q)
            quants[n_q, 0], quants[n_q, 1] = t, t + h
            for k in range(nq_end):
                quants[n_q, 2 + k * nodes:2 + (k + 1) * nodes] = to_coef @ quant[k]
            n_q += 1
            hard = fired >= 0
            if where == WHERE_FOOT and st[S_PHASE] != PH_FREE:
                st[S_PEAK] = max(st[S_PEAK], quant[S_N].max())
            if where == WHERE_FOOT and ep[E_DAMP] > 0.0 and st[S_PHASE] != PH_FREE:
                # the dashpot's work on the piece: c int v^2 dt (Clenshaw-Curtis weights)
                st[S_RADIATED] += ep[E_DAMP] * h * (q[nodes - 1] @ (quant[S_VEL] ** 2))
            if where == WHERE_TOP and st[S_PHASE] == PH_ON_HORN:
                # riding the horn, the block's energy is the horn's work (less gravity's), and
                # so is a free body's (less its constant force's)
                m, g = ep[E_MASS], ep[E_GRAV]
                st[S_HORN_WORK] += (0.5 * m * quant[S_MASS_V, nodes - 1] ** 2
                                    - m * g * quant[S_MASS_X, nodes - 1]
                                    - 0.5 * m * st[S_MASS_V] ** 2 + m * g * st[S_MASS_X])
            if where == WHERE_TOP and ep[E_BODY_M] > 0.0:
                b_end, v_end = _body(ep, st, h, t + h)
                if st[S_PHASE] == PH_ON_HORN:
                    mb, ab = ep[E_BODY_M], ep[E_BODY_A]
                    st[S_HORN_WORK] += (0.5 * mb * (v_end ** 2 - st[S_BODY_V] ** 2)
                                        - mb * ab * (b_end - st[S_BODY_X]))
                st[S_BODY_X], st[S_BODY_V] = b_end, v_end
            for k in range(nq_end):
                st[k] = quant[k, nodes - 1]
            while stop == b1 and wk < bj and br[wk] < t + h - eps:
                wk += 1             # a weak breakpoint inside the piece: merged
                cx[C_MERGED] += 1.0
            t += h
            if stop < b1 and t >= stop - eps:
                t, stop, hard = br[wk], b1, True      # at the kept breakpoint
                wk += 1
            if fired >= 0:
                if n_ev >= MAX_WINDOW_EVENTS:
                    return ADV_CHATTER, sent, n_sent, quants, n_q, events, n_ev
                events = _room(events, n_ev)
                events[n_ev, V_T], events[n_ev, V_WHERE] = t, where
                events[n_ev, V_KIND], events[n_ev, V_VALUE] = kind, st[S_N]
                n_ev += 1
                if where == WHERE_TOP:
                    _top_event(ep, st, kind, t)
                else:
                    events[n_ev - 1, V_KIND] = _foot_event(ep, st, kind, t)
                _event_state(events, n_ev - 1, st)
                if kind == EV_PINCH:
                    return ADV_PINCH, sent, n_sent, quants, n_q, events, n_ev
    return ADV_OK, sent, n_sent, quants, n_q, events, n_ev


@njit
def _integrals(pieces, n_rows, gauss_x, gauss_w):
    """``(sum of int f dt, sum of int f^2 dt)`` over piece rows, exact (Gauss-Legendre)."""
    s1, s2 = 0.0, 0.0
    for i in range(n_rows):
        nc = int(pieces[i, P_NC])
        a1, a2 = 0.0, 0.0
        for k in range(max(nc, 2)):
            f = cheb_row(pieces, i, gauss_x[nc, k])
            a1 += gauss_w[nc, k] * f
            a2 += gauss_w[nc, k] * (f * f)
        half = 0.5 * (pieces[i, P_T1] - pieces[i, P_T0])
        s1 += half * a1
        s2 += half * a2
    return s1, s2


@njit
def _evaluate(rows, n_rows, col, nodes, t, out):
    """``out``: the coefficient block at column ``col`` of quantity rows at the times ``t``,
    each from the last row starting at or before it (its end included); NaN outside."""
    for j in range(t.shape[0]):
        out[j] = np.nan
        lo, hi = 0, n_rows
        while lo < hi:
            mid = (lo + hi) // 2
            if rows[mid, 0] <= t[j]:
                lo = mid + 1
            else:
                hi = mid
        i = lo - 1
        if i >= 0 and t[j] <= rows[i, 1]:
            out[j] = clenshaw(rows[i, col:], nodes,
                              2.0 * (t[j] - rows[i, 0]) / (rows[i, 1] - rows[i, 0]) - 1.0)


def _kernel(fn, name: str):
    """``fn`` compiled (``"numba"``; ``"auto"`` when numba can be imported) or its uncompiled
    twin (``"python"``)."""
    if name not in ("auto", "python", "numba"):
        raise ValueError(f"kernel must be 'auto', 'python' or 'numba', got {name!r}")
    if name == "numba" and not compiling():
        raise ValueError("kernel='numba' needs numba, which cannot be imported or is disabled "
                         "(NUMBA_DISABLE_JIT); install numba, or use kernel='python' or 'auto'")
    return python_twin(fn) if name == "python" else fn


# ---------------------------------------------------------------------------------------------
# The rod, its ends, the parameters of a run


@dataclass(frozen=True)
class Rod:
    """A uniform elastic rod (SI)."""

    length: float
    area: float
    density: float
    youngs_modulus: float
    loss_factor: float = 0.0
    """The material's loss factor ``eta = 1 / Q`` (0: lossless): the rod's vibration about its
    quasi-static state decays at :attr:`damping_rate` (the lattice, docs/model.md 5.7.5)."""

    @property
    def damping_rate(self) -> float:
        """``sigma = eta omega_1 / 2`` (1/s), ``omega_1 = pi c / L`` the free rod's fundamental:
        every mode of the rod's vibration decays as ``exp(-sigma t)``, its energy as
        ``exp(-2 sigma t)``, the fundamental with the quality factor ``1 / eta`` of the
        material."""
        return 0.5 * self.loss_factor * math.pi / self.transit_time

    @property
    def wave_speed(self) -> float:
        """``c = sqrt(E / rho)`` (m/s)."""
        return math.sqrt(self.youngs_modulus / self.density)

    @property
    def impedance(self) -> float:
        """``Z = rho c A`` (N s/m)."""
        return self.density * self.wave_speed * self.area

    @property
    def transit_time(self) -> float:
        """``tau = L / c`` (s); a round trip is ``2 tau``."""
        return self.length / self.wave_speed

    @property
    def mass(self) -> float:
        """``rho A L`` (kg)."""
        return self.density * self.area * self.length


@dataclass(frozen=True)
class Top:
    """The rod's top.  ``kind``: ``"mass"`` (``mass`` kg at ``velocity`` m/s down, touching the
    top at t = 0; ``contact_stiffness`` N/m, ``inf`` for direct contact), ``"free"``, or a
    prescribed ``history`` (pieces): ``"incident"`` (the force wave sent down, N; the top
    absorbs what arrives), ``"force"`` (compressive force on the top, N), ``"velocity"`` (m/s).

    The mass may start ``gap`` (m) above the top, in flight; it falls under ``gravity`` (m/s^2,
    down; 0: none) and, ``horn_gap`` (m) above its start, meets a still horn (a rigid face)
    that returns it with the restitution ``restitution`` (eq. 11).  The horn's tip may vibrate:
    ``u = horn_amplitude cos(2 pi horn_frequency t + horn_phase)`` (m, up, away from the rod;
    ``horn_gap`` is then to its rest position), the paper's prescribed horn (eq. 6).  A block
    that would strike it again within ``zeno_time`` (s; 0: never) rides it instead until the
    face's acceleration no longer exceeds gravity (the rigid solver's rule, (M15)-(M17)); the
    stem's top reaching the block then, or the horn reaching the block on the top, is the pinch,
    which stops the run (status 5).  The horn's body may be free: ``body_mass`` (kg; 0: fixed)
    moving under a constant force (``body_acceleration``, m/s^2 down the rod: the preload),
    struck by the block through the horn by eq. 14 on velocities relative to the tip's
    vibration (:func:`impact_laws.body_impact`), and carrying the block that rides it.
    ``force`` (N, compressive): a constant force on the rod's top from t = 0 (a free or mass
    top), the spring's force and the stem's weight pressing the stem on the rock."""

    kind: str = "mass"
    mass: float = 0.005
    velocity: float = 1.0
    contact_stiffness: float = math.inf
    history: tuple = ()
    gap: float = 0.0
    gravity: float = 0.0
    horn_gap: float = math.inf
    restitution: float = 1.0
    force: float = 0.0
    horn_amplitude: float = 0.0
    horn_frequency: float = 0.0
    horn_phase: float = 0.0
    zeno_time: float = 0.0
    body_mass: float = 0.0
    body_acceleration: float = 0.0


@dataclass(frozen=True)
class Foot:
    """The rod's foot.  ``kind``: ``"free"``, ``"wall"`` (rigid, unilateral, touching at t = 0),
    ``"spring"`` (``stiffness`` N/m, bilateral, unstretched at t = 0), ``"rock"`` (the threshold
    law (M50): ``k1`` crushing, ``k2`` elastic, ``threshold`` F_c N; touching virgin rock at
    t = 0; ``removal``: the crushed depth is removed when the foot leaves).  ``damping``
    (N s/m): a dashpot beside the spring or the rock's law while the foot touches (M68), the
    radiation of waves into the rock (:func:`ultradrill_cli.contact.radiation_damping`); at a
    release the rock's spring relaxes through it."""

    kind: str = "rock"
    stiffness: float = 0.0
    k1: float = 4.0e7
    k2: float = 3.56e8
    threshold: float = 0.0
    removal: bool = True
    damping: float = 0.0


@dataclass(frozen=True)
class RodParams:
    """One run: the rod, its ends, the rod's initial velocity (uniform; m/s down), its initial
    ``preload`` (N, a uniform static compression, which the top's ``force`` holds and the foot
    carries at t = 0: a spring or wall foot, or a rock foot on its elastic line below
    ``threshold``; 0: stress-free),
    the duration (s), the Chebyshev ``nodes`` per piece, the coefficient floor ``tol`` and the
    resolution ``resolve`` (a piece is halved until its last two coefficients are below it;
    both relative to the run's force scale), ``keep_pieces`` (s: the ends' quantities are kept
    for the windows that start before it; inf: all), ``max_events``, ``max_wall_s``,
    ``merge``: an arriving breakpoint whose jump is at most ``merge`` times ``resolve`` is
    integrated across as a soft join when the piece
    over it is resolved (0: every breakpoint stays; docs/model.md 5.7, "Merging"), dense
    sampling (``sample_dt`` s, 0: none; taken window by window up to ``sample_until`` s, so a
    long run need not keep its pieces), ``jump``: while both ends are free (the mass in
    flight) the windows in which no event can happen are jumped over in closed form
    (:func:`_free_flight_jump`; only past ``keep_pieces``: a jumped window has no pieces, its
    samples are the closed form's) and the
    ``kernel``: ``"numba"`` compiled (needs numba), ``"python"`` the very same functions
    uncompiled, ``"auto"`` compiled when numba can be imported."""

    rod: Rod
    top: Top = field(default_factory=Top)
    foot: Foot = field(default_factory=Foot)
    rod_velocity: float = 0.0
    preload: float = 0.0
    duration: float = 1e-3
    tol: float = 1e-16
    nodes: int = 32
    resolve: float = 1e-12
    sample_dt: float = 0.0
    max_pieces: int = 2_000_000
    kernel: str = "auto"
    merge: float = 64.0
    max_events: int = 10 ** 9
    max_wall_s: float = math.inf
    keep_pieces: float = math.inf
    sample_until: float = math.inf
    jump: bool = True


@dataclass
class RodResult:
    """The run: event table, window-edge ledger, exact pieces, dense samples, counters.

    Ledger at the window edges ``t_win`` (every transit time ``tau``):
    ``rod_energy`` (kinetic + strain, J, (M66)), ``rod_momentum`` (N s, down), ``mass_energy``
    (the mass's kinetic energy, its potential ``-m g X`` and what its horn impacts took, less
    what the vibrating horn gave: ``horn_loss``, ``horn_work``),
    ``top_spring_energy``, ``foot_spring_energy`` (elastic energy in the foot's spring or rock),
    ``foot_work`` (work done on the foot's spring or rock, J), ``dissipation`` (the rock's, J,
    (M51)), ``radiated`` (the foot's dashpot, J, (M68)); the foot's balance is
    ``foot_work = foot_elastic_energy + dissipation + radiated``."""

    status: int
    message: str
    params: RodParams
    event_t: np.ndarray
    event_where: np.ndarray
    event_kind: np.ndarray
    event_value: np.ndarray
    t_win: np.ndarray
    ledger: dict
    top_pieces: EndPieces
    foot_pieces: EndPieces
    samples: dict
    counters: dict
    event_rows: np.ndarray = None
    """Every event's row (the ``V_*`` columns: the ends' state after it)."""

    def summary(self) -> dict:
        """The run's figures (plain JSON types)."""
        c = self.counters
        led = self.ledger
        e0 = led["total_energy"][0] if len(self.t_win) else float("nan")
        drift = (float(np.max(np.abs(led["total_energy"] - e0))) if len(self.t_win)
                 else float("nan"))
        return {
            "status": self.status, "message": self.message,
            "impedance_n_s_m": self.params.rod.impedance,
            "transit_time_s": self.params.rod.transit_time,
            "events": int(len(self.event_t)),
            "pieces": int(c["pieces"]),
            "max_terms": int(c["max_terms"]),
            "windows": int(c["windows"]),
            "truncated_force_n": float(c["truncated"]),
            "energy_drift_j": drift,
            "dissipation_j": float(led["dissipation"][-1]) if len(self.t_win) else 0.0,
            "radiated_j": float(led["radiated"][-1]) if len(self.t_win) else 0.0,
            "penetration_m": float(c["advance"]),
        }




# ---------------------------------------------------------------------------------------------
# The driver


@dataclass(frozen=True)
class EndPieces:
    """The quantities of one end over a run, piece by piece: row ``i`` of ``rows`` is
    ``[t0, t1, coefficients of each quantity]`` (``nodes`` Chebyshev coefficients per
    quantity, in :data:`QUANTITIES` order); ``names`` the quantities the end has."""

    rows: np.ndarray
    names: tuple
    nodes: int
    kernel: str = "auto"

    def __len__(self) -> int:
        return int(self.rows.shape[0])


def _end_params(top: Top | None, foot: Foot | None) -> np.ndarray:
    """The ``E_*`` slots of an end."""
    ep = np.zeros(E_SIZE)
    if top is not None:
        if top.kind not in TOP_KINDS:
            raise ValueError(f"unknown top kind {top.kind!r}")
        ep[E_KIND], ep[E_MASS], ep[E_KC] = TOP_KINDS.index(top.kind), top.mass, \
            top.contact_stiffness
        if not (top.gap >= 0.0 and top.horn_gap > 0.0 and 0.0 <= top.restitution <= 1.0
                and math.isfinite(top.gravity)):
            raise ValueError("top: gap must be >= 0, horn_gap > 0, restitution in [0, 1] and "
                             f"gravity finite; got gap={top.gap!r}, horn_gap={top.horn_gap!r}, "
                             f"restitution={top.restitution!r}, gravity={top.gravity!r}")
        if top.force != 0.0 and (top.kind not in ("mass", "free")
                                 or not math.isfinite(top.force)):
            raise ValueError(f"top: a force needs a free or mass top and a finite value, got "
                             f"{top.force!r} on {top.kind!r}")
        ep[E_F0] = top.force
        if (top.gap > 0.0 or top.gravity != 0.0 or math.isfinite(top.horn_gap)) \
                and top.kind != "mass":
            raise ValueError(f"top: gap, gravity and horn_gap need a mass top, not {top.kind!r}")
        # positions down the rod from its top at t = 0: the mass starts at -gap, the horn's
        # face is horn_gap above it
        ep[E_GRAV], ep[E_A1] = top.gravity, top.restitution
        ep[E_HORN] = -(top.gap + top.horn_gap) if math.isfinite(top.horn_gap) else -math.inf
        if not (top.horn_amplitude >= 0.0 and top.horn_frequency >= 0.0
                and math.isfinite(top.horn_amplitude * top.horn_frequency + top.horn_phase)):
            raise ValueError("top: horn_amplitude and horn_frequency must be finite and >= 0, "
                             f"got {top.horn_amplitude!r}, {top.horn_frequency!r}")
        if top.horn_amplitude > 0.0 and not math.isfinite(top.horn_gap):
            raise ValueError("top: a vibrating horn needs a finite horn_gap")
        ep[E_HAMP], ep[E_HW] = top.horn_amplitude, 2.0 * math.pi * top.horn_frequency
        ep[E_HPH] = top.horn_phase
        if not (top.zeno_time >= 0.0 and math.isfinite(top.zeno_time)):
            raise ValueError(f"top: zeno_time must be finite and >= 0, got {top.zeno_time!r}")
        ep[E_ZENO] = top.zeno_time
        if not (top.body_mass >= 0.0 and math.isfinite(top.body_mass)
                and math.isfinite(top.body_acceleration)):
            raise ValueError(f"top: body_mass must be finite and >= 0 and body_acceleration "
                             f"finite, got {top.body_mass!r}, {top.body_acceleration!r}")
        if top.body_mass > 0.0 and not math.isfinite(top.horn_gap):
            raise ValueError("top: a free body needs a horn (a finite horn_gap)")
        ep[E_BODY_M], ep[E_BODY_A] = top.body_mass, top.body_acceleration
    else:
        if foot.kind not in FOOT_KINDS:
            raise ValueError(f"unknown foot kind {foot.kind!r}")
        ep[E_KIND], ep[E_STIFFNESS] = FOOT_KINDS.index(foot.kind), foot.stiffness
        ep[E_K1], ep[E_K2], ep[E_FC] = foot.k1, foot.k2, foot.threshold
        ep[E_REMOVAL] = float(foot.removal)
        if not (foot.damping >= 0.0 and math.isfinite(foot.damping)):
            raise ValueError(f"foot damping must be finite and >= 0, got {foot.damping!r}")
        if foot.damping > 0.0 and foot.kind not in ("spring", "rock"):
            raise ValueError(f"foot damping needs a spring or rock foot, not {foot.kind!r}")
        ep[E_DAMP] = foot.damping
    return ep


def _dissipation(foot: Foot, st: np.ndarray) -> float:
    """The rock's dissipation so far (J, (M51)): the current episode to its deepest point, the
    foot's present penetration while it crushes."""
    if foot.kind != "rock":
        return 0.0
    d = st[S_DMAX]
    if st[S_PHASE] == PH_K1:
        d = max(d, st[S_W] - st[S_SURFACE])
    return st[S_COMMITTED] + episode_dissipation(d, foot.k1, foot.k2, foot.threshold)


def _foot_elastic_energy(foot: Foot, st: np.ndarray) -> float:
    """Elastic energy held by the foot's spring (J); in the rock, the unloading line's."""
    if foot.kind == "spring":
        n = st[S_N] if foot.damping == 0.0 else foot.stiffness * st[S_W]
        return n ** 2 / (2 * foot.stiffness)
    if foot.kind == "rock" and st[S_PHASE] != PH_FREE:
        # the spring's force, not the dashpot's: on the virgin curve while crushing, else on
        # the unloading line
        if foot.damping == 0.0:
            n = st[S_N]
        elif st[S_PHASE] == PH_K1:
            n = envelope_force(st[S_W] - st[S_SURFACE], foot.k1, foot.k2, foot.threshold)
        else:
            n = foot.k2 * (st[S_W] - st[S_SURFACE] - st[S_DR])
        return n ** 2 / (2 * foot.k2)
    return 0.0


def _preload(p: RodParams, foot_st: np.ndarray) -> None:
    """The foot's state carrying the initial preload (see :class:`RodParams`)."""
    top, foot, load = p.top, p.foot, p.preload
    if not (load > 0.0 and math.isfinite(load)) or top.force != load or top.kind not in (
            "mass", "free"):
        raise ValueError(f"preload: a positive force that the top's force holds (top.force = "
                         f"preload on a free or mass top), got preload={load!r}, "
                         f"top.force={top.force!r} on {top.kind!r}")
    if foot.kind == "free" or (foot.kind == "rock" and foot.threshold > 0.0
                               and load >= foot.threshold) or (foot.kind == "rock"
                                                               and foot.threshold == 0.0):
        raise ValueError(f"preload: a foot that carries it elastically (spring, wall, or rock on "
                         f"its elastic line: 0 < preload < threshold), got {foot.kind!r} with "
                         f"threshold {foot.threshold!r} for {load!r} N")
    foot_st[S_N] = load
    if foot.kind == "spring":
        foot_st[S_W] = load / foot.stiffness
    elif foot.kind == "rock":
        foot_st[S_W] = load / foot.k2             # on the virgin elastic line, d_r = 0
    foot_st[S_PHASE] = PH_CONTACT if foot.kind in ("wall", "spring") else PH_K2


def _top_state_at(ev_top: np.ndarray, ev_foot: np.ndarray, tq: np.ndarray, nodes: int,
                  kernel: str, mass: bool) -> None:
    """Fill the ``V_TOP_*`` columns of a window's events: a top event's own state after it; at
    a foot event, the top's quantity rows of the window evaluated at its time."""
    ev_top[:, V_TOP_W], ev_top[:, V_TOP_VEL] = ev_top[:, V_W], ev_top[:, V_VEL]
    ev_top[:, V_TOP_MASS_V], ev_top[:, V_TOP_MASS_X] = ev_top[:, V_MASS_V], ev_top[:, V_MASS_X]
    if len(ev_foot) == 0:
        return
    ends = EndPieces(tq, QUANTITIES, nodes, kernel)
    ts = ev_foot[:, V_T]
    ev_foot[:, V_TOP_W] = evaluate(ends, "w", ts)
    ev_foot[:, V_TOP_VEL] = evaluate(ends, "v", ts)
    if mass:
        ev_foot[:, V_TOP_MASS_V] = evaluate(ends, "V", ts)
        ev_foot[:, V_TOP_MASS_X] = evaluate(ends, "X", ts)


def _row_integrals(rows: np.ndarray) -> np.ndarray:
    """``int f dt`` over each piece row (``int T_k = 2 / (1 - k^2)`` for even k)."""
    n = rows.shape[1] - P_C
    k = np.arange(0, n, 2, dtype=float)
    half = 0.5 * (rows[:, P_T1] - rows[:, P_T0])
    return half * (rows[:, P_C:P_C + n:2] @ (2.0 / (1.0 - k ** 2)))


def _periodic_part(first: np.ndarray, second: np.ndarray, a1: float, b1: float, a2: float,
                   b2: float, tau: float, accel: float, samples: int = 48):
    """A free end's velocity over the next round trip is ``a1 + b1 r(s)`` on the first
    window (``r`` the rows ``first`` on ``[0, tau)``) and ``a2 + b2 r(s)`` on the second (rows
    ``second``), plus ``2 F / Z`` more each round trip: its displacement is
    ``w0 + vbar T + accel T^2 / 2 + R(T mod 2 tau)`` with ``R`` periodic, ``R(0) = 0``.
    Returns ``(vbar, R(tau), R_min, R_max)``, the bounds from ``samples`` points per piece
    (widened by 1e-3 of their spread)."""
    anti_of, at = _antiderivative(first.shape[1] - P_C, samples)

    def window(rows, a, b, t_start):
        # the displacement from the window's start at the sample points of every piece
        h = rows[:, P_T1] - rows[:, P_T0]
        vals = (rows[:, P_C:] @ anti_of.T) @ at.T * (0.5 * h)[:, None]    # int from the start
        ends = vals[:, -1]
        before = np.concatenate([[0.0], np.cumsum(ends)[:-1]])
        tt = (t_start + (rows[:, P_T0] - rows[0, P_T0])[:, None]
              + 0.5 * h[:, None] * (np.linspace(-1.0, 1.0, samples) + 1.0)[None, :])
        disp = a * (tt - t_start) + b * (before[:, None] + vals)
        return tt.ravel(), disp.ravel(), a * tau + b * float(ends.sum())

    t1, c1, end1 = window(first, a1, b1, 0.0)
    t2, c2, end2 = window(second, a2, b2, tau)
    vbar = (end1 + end2) / (2 * tau) - accel * tau
    tt = np.concatenate([[0.0], t1, t2])
    cs = np.concatenate([[0.0], c1, end1 + c2])
    r = cs - vbar * tt - 0.5 * accel * tt ** 2
    spread = float(r.max() - r.min())
    margin = 1e-3 * spread + 1e-12 * (abs(vbar) * tau + abs(accel) * tau * tau) + 1e-300
    return vbar, end1 - vbar * tau - 0.5 * accel * tau ** 2, float(r.min()) - margin, \
        float(r.max()) + margin


@lru_cache(maxsize=4)
def _antiderivative(n: int, samples: int):
    """(J, T): ``J`` maps ``n`` Chebyshev coefficients to those of the antiderivative that is 0
    at -1 (``n + 1``), ``T`` evaluates ``n + 1`` coefficients at ``samples`` points of [-1, 1]."""
    eye = np.eye(n)
    anti = np.stack([cheb.chebint(eye[i], lbnd=-1.0) for i in range(n)], axis=1)
    return anti, cheb.chebvander(np.linspace(-1.0, 1.0, samples), n)


def _free_end_at(first: np.ndarray, second: np.ndarray, a1: float, b1: float, a2: float,
                 b2: float, tau: float, accel: float, kick: float, w0: float,
                 big_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(w, v)`` of a free end at the times ``big_t`` after a jump's start (see
    :func:`_periodic_part`): ``v = j kick + a + b r(sigma)`` in round trip ``j`` at
    ``sigma = T mod 2 tau`` (``kick = 2 F / Z``), ``w`` its integral from ``w0``."""
    n = first.shape[1] - P_C
    anti_of, _ = _antiderivative(n, 2)

    def cumulative(rows, x):
        # int_0^x r and r(x) on the window's rows (x from the first row's start)
        starts = rows[:, P_T0] - rows[0, P_T0]
        h = rows[:, P_T1] - rows[:, P_T0]
        anti = (rows[:, P_C:] @ anti_of.T) * (0.5 * h)[:, None]
        ends = cheb.chebval(1.0, anti.T)
        before = np.concatenate([[0.0], np.cumsum(ends)[:-1]])
        i = np.clip(np.searchsorted(starts, x, side="right") - 1, 0, len(rows) - 1)
        u = np.clip(2.0 * (x - starts[i]) / h[i] - 1.0, -1.0, 1.0)
        vander = cheb.chebvander(u, n)                 # T_0 .. T_n at each point
        val = np.sum(vander[:, :n] * rows[i, P_C:], axis=1)
        ant = np.sum(vander * anti[i], axis=1)
        return before[i] + ant, val, float(ends.sum())

    # a time on a window's edge (to rounding) is the next window's start, as in the stepped
    # solver: the histories may jump there
    j = np.floor(big_t / (2 * tau) + 1e-12)
    sigma = np.maximum(big_t - 2 * tau * j, 0.0)
    lo = sigma < tau * (1.0 - 1e-12)
    w = np.empty(len(big_t))
    v = np.empty(len(big_t))
    c1, r1, i1 = cumulative(first, np.minimum(sigma, tau))
    c2, r2, _ = cumulative(second, np.where(lo, 0.0, np.maximum(sigma - tau, 0.0)))
    end1 = a1 * tau + b1 * i1
    cs = np.where(lo, a1 * sigma + b1 * c1, end1 + a2 * (sigma - tau) + b2 * c2)
    v[:] = j * kick + np.where(lo, a1 + b1 * r1, a2 + b2 * r2)
    # w = w0 + sum over the round trips done (each the first's displacement plus j kick 2 tau)
    whole = end1 + a2 * tau + b2 * cumulative(second, np.array([tau]))[2]
    w[:] = w0 + j * whole + kick * 2 * tau * j * (j - 1) / 2 + j * kick * sigma + cs
    return w, v


@njit(nrt=False)
def _first_fall(a, b, c):
    """The first ``T > 0`` where ``a T^2 + b T + c`` reaches 0 (0 if it is not above 0 at
    0); inf if never."""
    if not c > 0.0:
        return 0.0
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return math.inf
    # the roots without cancellation: q = -(b + sign(b) sqrt(disc)) / 2, roots q / a and c / q
    qq = -0.5 * (b + math.copysign(math.sqrt(disc), b))
    best = math.inf
    if qq != 0.0 and c / qq > 0.0:
        best = c / qq
    if a != 0.0 and 0.0 < qq / a < best:
        best = qq / a
    return best


def _free_flight_jump(k, n_win, tau, z, top, ep_top, ep_foot, top_st, foot_st, sent_down,
                      sent_up, nodes):
    """Windows jumped over while the top is free (the mass in flight) and the foot free.

    Free at both ends (the top under its constant force F), the rod reflects what arrives:
    with ``D``, ``U`` the waves sent down and up in the last window, window ``n`` after it
    sends down ``j F + D`` and up ``-j F + U`` (``n = 2 j``) or ``(j + 1) F - U`` and
    ``-j F - D`` (``n = 2 j + 1``).  Each end's displacement is a parabola (the rigid-body
    motion, ``F / M``) plus a part of period ``2 tau`` (:func:`_periodic_part`); bounded by
    that part's extremes, the landing gap, the foot's gap to the rock and the mass's gap to the
    horn's lowest face are quadratics, whose first zeros (:func:`_first_fall`) no event can
    precede.  The windows up to one before the earliest are jumped; returns ``(n, D_n, U_n)``
    (the waves the n-th window sent) with the ends' states moved on in place, or None when
    fewer than two windows can be jumped."""
    f0 = top.force
    accel = f0 / (z * tau)                               # F / M, M = rho A L = Z tau
    d_rows, u_rows = sent_down, sent_up
    # the top's velocity (f - g) / Z with f = F - g: (F - 2 g) / Z; the foot's 2 d / Z
    vt, rt_tau, rt_min, rt_max = _periodic_part(u_rows, d_rows, f0 / z, -2.0 / z, f0 / z,
                                                2.0 / z, tau, accel)
    vf, rf_tau, rf_min, rf_max = _periodic_part(d_rows, u_rows, 0.0, 2.0 / z, 2.0 * f0 / z,
                                                -2.0 / z, tau, accel)
    g = ep_top[E_GRAV]
    wt, wf = top_st[S_W], foot_st[S_W]
    xm, vm = top_st[S_MASS_X], top_st[S_MASS_V]
    bound = math.inf
    # the landing: w_top - X >= 0 until then
    bound = min(bound, _first_fall(0.5 * (accel - g), vt - vm, wt + rt_min - xm))
    # the body carrying the horn (fixed: b0 = v0 = ab = 0) on its parabola
    b0, bv0 = top_st[S_BODY_X], top_st[S_BODY_V]
    ab = ep_top[E_BODY_A] if ep_top[E_BODY_M] > 0.0 else 0.0
    if math.isfinite(ep_top[E_HORN]):                    # the mass reaching the horn's face
        bound = min(bound, _first_fall(0.5 * (g - ab), vm - bv0,
                                       xm - (ep_top[E_HORN] + ep_top[E_HAMP] + b0)))
    if int(ep_foot[E_KIND]) == FOOT_ROCK:                # the foot reaching the rock
        bound = min(bound, _first_fall(-0.5 * accel, -vf,
                                       foot_st[S_SURFACE] + foot_st[S_DR] - (wf + rf_max)))
    n = min(int(bound / tau) - 1 if math.isfinite(bound) else n_win, n_win - k - 1)
    if n < 2:
        return None
    j, odd = divmod(n, 2)
    big_t = n * tau
    if odd:
        down = _transformed(u_rows, (j + 1) * f0, -1.0, n * tau)
        up = _transformed(d_rows, -j * f0, -1.0, n * tau)
        down_prev_end, up_prev_end = j * f0 + _end_value(d_rows), -j * f0 + _end_value(u_rows)
    else:
        down = _transformed(d_rows, j * f0, 1.0, n * tau)
        up = _transformed(u_rows, -j * f0, 1.0, n * tau)
        down_prev_end = j * f0 - _end_value(u_rows)
        up_prev_end = -(j - 1) * f0 - _end_value(d_rows)
    top_st[S_W] = wt + vt * big_t + 0.5 * accel * big_t ** 2 + (rt_tau if odd else 0.0)
    foot_st[S_W] = wf + vf * big_t + 0.5 * accel * big_t ** 2 + (rf_tau if odd else 0.0)
    top_st[S_VEL] = (f0 - 2.0 * up_prev_end) / z
    foot_st[S_VEL] = 2.0 * down_prev_end / z
    top_st[S_MASS_X] = xm + vm * big_t + 0.5 * g * big_t ** 2
    top_st[S_MASS_V] = vm + g * big_t
    top_st[S_BODY_X] = b0 + bv0 * big_t + 0.5 * ab * big_t ** 2
    top_st[S_BODY_V] = bv0 + ab * big_t
    return n, down, up


def _transformed(rows: np.ndarray, add: float, sign: float, shift: float) -> np.ndarray:
    """Piece rows ``add + sign * f``, ``shift`` later."""
    out = rows.copy()
    out[:, P_C:] *= sign
    out[:, P_C] += add
    out[:, P_NC] = np.maximum(out[:, P_NC], 1.0)
    out[:, P_T0] += shift
    out[:, P_T1] += shift
    return out


def _end_value(rows: np.ndarray) -> float:
    """The last row's value at its end."""
    r = rows[-1]
    return float(np.sum(r[P_C:P_C + int(r[P_NC])]))


def _sample_jump(samples: dict, t0: float, t1: float, dt: float, tau: float, z: float, top,
                 ep_top, top_st, foot_st, sent_down, sent_up) -> None:
    """Append the ends' quantities at the sample times in ``[t0, t1)`` of a jump that started
    at ``t0`` from the states and waves given (:func:`_free_end_at`; both ends free: no
    forces)."""
    ts = np.arange(math.ceil(t0 / dt - 1e-9), math.ceil(t1 / dt - 1e-9)) * dt
    ts = ts[(ts >= t0) & (ts < t1)]
    big_t = ts - t0
    f0 = top.force
    accel, kick = f0 / (z * tau), 2.0 * f0 / z
    wt, vt = _free_end_at(sent_up, sent_down, f0 / z, -2.0 / z, f0 / z, 2.0 / z, tau, accel,
                          kick, top_st[S_W], big_t)
    wf, vf = _free_end_at(sent_down, sent_up, 0.0, 2.0 / z, 2.0 * f0 / z, -2.0 / z, tau, accel,
                          kick, foot_st[S_W], big_t)
    g = ep_top[E_GRAV]
    zero = np.zeros(len(ts))
    for key, val in (("t", ts), ("top_N", zero), ("top_v", vt), ("top_w", wt),
                     ("foot_N", zero), ("foot_v", vf), ("foot_w", wf),
                     ("mass_V", top_st[S_MASS_V] + g * big_t),
                     ("mass_X", top_st[S_MASS_X] + top_st[S_MASS_V] * big_t
                      + 0.5 * g * big_t ** 2)):
        samples.setdefault(key, []).append(val)


def _sample(samples: dict, t0: float, t1: float, dt: float, tq, fq, nodes: int, kernel: str,
            mass: bool) -> None:
    """Append the ends' quantities at the sample times ``k dt`` in ``[t0, t1)`` (one window's
    quantity rows ``tq``, ``fq``) to the lists of ``samples``."""
    ts = np.arange(math.ceil(t0 / dt - 1e-9), math.ceil(t1 / dt - 1e-9)) * dt
    ts = ts[(ts >= t0) & (ts < t1)]
    samples.setdefault("t", []).append(ts)
    for name, rows in (("top", tq), ("foot", fq)):
        ends = EndPieces(rows, QUANTITIES, nodes, kernel)
        for qn in ("N", "v", "w") + (("V", "X") if mass and name == "top" else ()):
            key = f"{name}_{qn}" if qn in ("N", "v", "w") else f"mass_{qn}"
            samples.setdefault(key, []).append(evaluate(ends, qn, ts))


def _impulse(rows: np.ndarray, nodes: int) -> float:
    """``int N dt`` over an end's quantity rows (the N block: Chebyshev coefficients in columns
    2 .. 2 + nodes; ``int T_k = 2 / (1 - k^2)`` for even k, 0 for odd)."""
    if rows.shape[0] == 0:
        return 0.0
    k = np.arange(0, nodes, 2, dtype=float)
    half = 0.5 * (rows[:, 1] - rows[:, 0])
    return float(np.sum(half * (rows[:, 2:2 + nodes:2] @ (2.0 / (1.0 - k ** 2)))))


def _shifted(rows: np.ndarray, tau: float) -> np.ndarray:
    """Piece rows ``tau`` later: what one end sent, arriving at the other."""
    out = rows.copy()
    out[:, P_T0] += tau
    out[:, P_T1] += tau
    return out


def limit_reached(n_events: int, p: RodParams, wall0: float) -> int:
    """A run's stop on its limits: 3 once it has ``p.max_events`` events, 4 once it has run
    ``p.max_wall_s`` of wall time since ``wall0`` (``time.perf_counter``), else 0."""
    if n_events >= p.max_events:
        return 3
    if time.perf_counter() - wall0 > p.max_wall_s:
        return 4
    return 0


def solve(p: RodParams, progress=None) -> RodResult:
    """Waves in the rod between its two ends (docs/model.md 5.7).

    The per-piece work (:func:`advance_end`, the ledger's integrals, :func:`evaluate`) is
    compiled with numba when it is installed (:mod:`ultradrill_cli.jit`); ``p.kernel =
    "python"`` runs the same functions uncompiled.

    Parameters
    ----------
    p : RodParams
        The rod, its ends, the initial velocity, the duration, the nodes per piece.
    progress : callable, optional
        Called as ``progress(t, events)`` (s, count) about every 0.2 s of wall time.

    Returns
    -------
    RodResult
        ``status`` 0 when the run reached ``p.duration``; events, the ledger at every transit
        time, the pieces of both ends (:func:`evaluate`), dense samples when
        ``p.sample_dt > 0``."""
    rod, top, foot = p.rod, p.top, p.foot
    if rod.loss_factor != 0.0:
        raise ValueError("the exact rod solver is lossless (rod.loss_factor 0); material "
                         "damping is built on the lattice (ultradrill_cli.lattice)")
    advance = _kernel(advance_end, p.kernel)
    integrals = _kernel(_integrals, p.kernel)
    z, tau = rod.impedance, rod.transit_time
    hist_peak = max([float(np.abs(pc.c).sum()) for pc in top.history] + [0.0])
    fall = (2 * abs(top.gravity) * (top.gap + (top.horn_gap if math.isfinite(top.horn_gap)
                                               else 0.0)) if top.kind == "mass" else 0.0)
    horn_speed = 2 * math.pi * top.horn_amplitude * top.horn_frequency
    scale = max(z * (math.sqrt(top.velocity ** 2 + fall) + horn_speed) if top.kind == "mass"
                else 0.0,
                abs(top.force),
                z * abs(p.rod_velocity), abs(p.preload),
                hist_peak * (z if top.kind == "velocity" else 1.0), 1e-300)
    x, to_coef, q, xs, gauss_x, gauss_w = _basis(p.nodes)
    nodes = p.nodes
    cx = np.zeros(C_SIZE)
    # the longest piece: a transit time, shorter in a phase with a rate (:func:`_hmax`)
    cx[C_HMAX] = tau
    cx[C_FLOOR], cx[C_RESOLVE], cx[C_TAU] = p.tol * scale, p.resolve * scale, tau
    cx[C_TINY_F], cx[C_TINY_W] = 1e-13 * scale, 1e-13 * scale * tau / z
    if not (p.merge >= 0.0 and math.isfinite(p.merge)):
        raise ValueError(f"merge must be finite and >= 0, got {p.merge!r}")
    cx[C_MERGE] = p.merge * p.resolve * scale
    ep_top, ep_foot = _end_params(top, None), _end_params(None, foot)
    top_st, foot_st = np.zeros(S_SIZE), np.zeros(S_SIZE)
    top_st[S_PHASE], top_st[S_MASS_V] = PH_CONTACT, top.velocity
    if top.kind == "mass" and top.gap > 0.0:        # in flight, gap above the top
        top_st[S_PHASE], top_st[S_MASS_X] = PH_FREE, -top.gap
    foot_st[S_PHASE] = PH_CONTACT if foot.kind in ("wall", "spring") else PH_FREE
    if foot.kind == "rock":     # touching virgin rock, unloaded
        foot_st[S_PHASE] = PH_K1 if foot.threshold == 0.0 else PH_K2
    hist = _piece_rows(top.history)
    # the rod moving at V, stress-free: f = Z V / 2 and g = -Z V / 2 everywhere (M60)
    # and compressed by the preload P: N = P, so f = (P + Z V) / 2 and g = (P - Z V) / 2
    sent_down = _piece_rows([Piece(-tau, 0.0, np.array([0.5 * (p.preload + z * p.rod_velocity)]))],
                            P_C + nodes)
    sent_up = _piece_rows([Piece(-tau, 0.0, np.array([0.5 * (p.preload - z * p.rod_velocity)]))],
                          P_C + nodes)
    if p.preload != 0.0:
        _preload(p, foot_st)
    events, top_q, foot_q, t_win = [], [], [], []
    ledger = {k: [] for k in ("rod_energy", "rod_momentum", "mass_energy", "top_spring_energy",
                              "foot_elastic_energy", "foot_work", "dissipation", "radiated",
                              "horn_work", "horn_loss", "total_energy")}
    # the work done on the foot before t = 0 to hold the preload: its spring's energy
    foot_work = _foot_elastic_energy(foot, foot_st)
    foot_impulse = 0.0
    samples = {}
    status, n_pieces = 0, 0

    def record(t):
        # (M66): the rod's energy and momentum are those of the waves sent in the last tau
        down1, down2 = integrals(sent_down, len(sent_down), gauss_x, gauss_w)
        up1, up2 = integrals(sent_up, len(sent_up), gauss_x, gauss_w)
        rod_e = (down2 + up2) / z
        mom = down1 - up1
        # the mass's kinetic and potential energy (down +), and what its horn impacts took;
        # the top's constant force: its potential -force w
        # less the work the vibrating horn did on it
        mass_e = (0.5 * top.mass * top_st[S_MASS_V] ** 2 - top.mass * top.gravity
                  * top_st[S_MASS_X] + top_st[S_HORN_LOSS] - top_st[S_HORN_WORK]
                  if top.kind == "mass" else 0.0)
        mass_e -= top.force * top_st[S_W]
        mass_e += (0.5 * top.body_mass * top_st[S_BODY_V] ** 2
                   - top.body_mass * top.body_acceleration * top_st[S_BODY_X])
        top_spring = (top_st[S_N] ** 2 / (2 * top.contact_stiffness)
                      if top.kind == "mass" and top_st[S_PHASE] == PH_CONTACT
                      and not math.isinf(top.contact_stiffness) else 0.0)
        t_win.append(t)
        for key, val in (("rod_energy", rod_e), ("rod_momentum", mom), ("mass_energy", mass_e),
                         ("top_spring_energy", top_spring),
                         ("foot_elastic_energy", _foot_elastic_energy(foot, foot_st)),
                         ("foot_work", foot_work), ("dissipation", _dissipation(foot, foot_st)),
                         ("radiated", float(foot_st[S_RADIATED])),
                         ("horn_work", float(top_st[S_HORN_WORK])),
                         ("horn_loss", float(top_st[S_HORN_LOSS])),
                         ("total_energy", rod_e + mass_e + top_spring + foot_work)):
            ledger[key].append(val)

    record(0.0)
    n_win = int(math.ceil(p.duration / tau - 1e-9))
    wall0 = time.perf_counter()
    wall_note, n_events, jumped, stepped = wall0, 0, 0, 0
    can_jump = (p.jump and top.kind == "mass" and len(hist) == 0
                and foot.kind in ("free", "rock"))
    k = -1
    while k < n_win - 1:
        k += 1
        if (can_jump and top_st[S_PHASE] == PH_FREE and foot_st[S_PHASE] == PH_FREE
                and k * tau >= p.keep_pieces):
            before = (top_st.copy(), foot_st.copy(), sent_down, sent_up)
            jump = _free_flight_jump(k, n_win, tau, z, top, ep_top, ep_foot, top_st, foot_st,
                                     sent_down, sent_up, nodes)
            if jump is not None:
                n_j, sent_down, sent_up = jump
                if p.sample_dt > 0 and k * tau < p.sample_until:
                    _sample_jump(samples, k * tau, min((k + n_j) * tau, p.sample_until),
                                 p.sample_dt, tau, z, top, ep_top, *before)
                k += n_j
                jumped += n_j
                record(k * tau)
                if k >= n_win:
                    break
        t0, t1 = k * tau, (k + 1) * tau
        g_in, f_in = _shifted(sent_up, tau), _shifted(sent_down, tau)
        st_top, st_foot = top_st.copy(), foot_st.copy()
        ok_top, sd, n_sd, tq, n_tq, ev_top, n_ev_top = advance(
            WHERE_TOP, ep_top, z, st_top, g_in, len(g_in), hist, len(hist), t0, t1, cx,
            x, to_coef, q, xs)
        ok_foot, su, n_su, fq, n_fq, ev_foot, n_ev_foot = advance(
            WHERE_FOOT, ep_foot, z, st_foot, f_in, len(f_in), hist, 0, t0, t1, cx,
            x, to_coef, q, xs)
        _top_state_at(ev_top[:n_ev_top], ev_foot[:n_ev_foot], tq[:n_tq], nodes, p.kernel,
                      top.kind == "mass")
        events += [ev_top[:n_ev_top], ev_foot[:n_ev_foot]]
        n_events += n_ev_top + n_ev_foot
        if ADV_PINCH in (ok_top, ok_foot):
            status = 5
            break
        if ok_top != ADV_OK or ok_foot != ADV_OK:
            status = 2
            break
        sent_down, top_st, sent_up, foot_st = sd[:n_sd], st_top, su[:n_su], st_foot
        if t0 < p.keep_pieces:
            top_q.append(tq[:n_tq])
            foot_q.append(fq[:n_fq])
        if p.sample_dt > 0 and t0 < p.sample_until:
            _sample(samples, t0, min(t1, p.sample_until), p.sample_dt, tq[:n_tq], fq[:n_fq],
                    nodes, p.kernel, top.kind == "mass")
        foot_impulse += _impulse(fq[:n_fq], nodes)
        # the work on the foot's law: the power N v = (f^2 - g^2) / Z in and out (M66)
        foot_work += (integrals(f_in, len(f_in), gauss_x, gauss_w)[1]
                      - integrals(sent_up, len(sent_up), gauss_x, gauss_w)[1]) / z
        record(t1)
        stepped += 1
        n_pieces += len(sent_down) + len(sent_up)
        if n_pieces > p.max_pieces:
            status = 1
            break
        status = limit_reached(n_events, p, wall0)
        if status:
            break
        now = time.perf_counter()
        if progress is not None and now - wall_note > 0.2:
            progress(t1, n_events)
            wall_note = now

    ev = np.concatenate(events) if events else np.zeros((0, V_SIZE))
    ev = ev[np.argsort(ev[:, V_T], kind="stable")]
    width = 2 + NQ * nodes
    top_pieces = EndPieces(np.concatenate(top_q) if top_q else np.zeros((0, width)),
                           QUANTITIES if top.kind == "mass" else QUANTITIES[:3], nodes,
                           p.kernel)
    foot_pieces = EndPieces(np.concatenate(foot_q) if foot_q else np.zeros((0, width)),
                            QUANTITIES[:3], nodes, p.kernel)
    samples = {k: np.concatenate(v) for k, v in samples.items()}
    counters = dict(pieces=n_pieces, max_terms=int(cx[C_MAX_TERMS]),
                    truncated=float(cx[C_TRUNCATED]), halvings=int(cx[C_HALVINGS]),
                    unresolved=int(cx[C_UNRESOLVED]), tail=float(cx[C_TAIL]),
                    merged=int(cx[C_MERGED]), kept=int(cx[C_KEPT]),
                    advance=float(foot_st[S_ADVANCE]), windows=stepped + jumped,
                    foot_impulse=foot_impulse, jumped=jumped)
    return RodResult(
        status=status, message=MESSAGES[status], params=p,
        event_t=ev[:, V_T].copy(),
        event_where=np.array([("top", "foot")[int(w)] for w in ev[:, V_WHERE]], dtype=object),
        event_kind=np.array([EVENT_NAMES[int(k)] for k in ev[:, V_KIND]], dtype=object),
        event_value=ev[:, V_VALUE].copy(), event_rows=ev,
        t_win=np.array(t_win), ledger={k: np.array(v) for k, v in ledger.items()},
        top_pieces=top_pieces, foot_pieces=foot_pieces, samples=samples, counters=counters)


def evaluate(pieces: EndPieces, quantity: str, t) -> np.ndarray:
    """A quantity of one end at given times.

    Parameters
    ----------
    pieces : EndPieces
        A result's ``top_pieces`` or ``foot_pieces``.
    quantity : str
        ``"N"`` force, ``"v"`` velocity, ``"w"`` displacement; at a mass top also ``"V"``,
        ``"X"``, the mass's.
    t : array_like
        Times (s).

    Returns
    -------
    ndarray
        The values, shaped as ``t``; NaN outside the run (and for a quantity the end has
        not).
    """
    t = np.ascontiguousarray(np.atleast_1d(np.asarray(t, float)))
    out = np.full(t.shape, np.nan)
    if quantity not in pieces.names or not len(pieces):
        return out
    col = 2 + QUANTITIES.index(quantity) * pieces.nodes
    flat = t.ravel()
    res = np.empty(flat.shape)
    _kernel(_evaluate, pieces.kernel)(pieces.rows, len(pieces), col, pieces.nodes, flat, res)
    return res.reshape(t.shape)


# ---------------------------------------------------------------------------------------------
# One blow of the drill: the block on the elastic stem resting on the rock


@dataclass
class ElasticBlow:
    """One blow of the block on the elastic stem resting on virgin rock (docs/model.md 5.7.1).

    SI units; velocities positive *up* (the drill's z, away from the rock), as in
    :mod:`ultradrill_cli.contact`.  ``t`` (s), ``rock_force`` and ``top_force`` (N, at the
    foot and between block and stem top) sample the run 50 times per transit time (of the
    default run).  The rock's *first* contact episode is the blow: ``contact_time_s`` runs from
    its start (the wave's arrival at the foot, ``tau``; 0 for a stem arriving on its own) to the
    rock's first release, ``peak_force_n`` is the largest rock force in
    it, ``energy_absorbed_j`` what the rock dissipated in it (crushing and fracture, (M51)) and
    ``energy_absorbed_run_j`` over the whole run (later contacts of the ringing stem included),
    ``permanent_penetration_m`` the depth it removed, ``energy_radiated_j`` what the foot's
    dashpot (``foot_damping_n_s_m``, (M68); 0: none) radiated into the rock over the run.
    ``rock_contacts`` and ``top_contacts``
    count the contact episodes over the whole run (the block may strike the stem top more than
    once: the waves make the rebound).  At the end of the run the block moves at
    ``block_velocity_after_m_s``, the stem's centre of mass at ``stem_velocity_m_s``, and
    ``stem_vibration_energy_j`` is the stem's energy less that of its rigid-body motion:
    elastic waves still ringing.  ``energy_balance_error``: the largest change of the total
    energy (block, stem waves, the rock's work) over the run, relative to the block's energy."""

    block_mass_kg: float
    block_velocity_m_s: float
    stem_mass_kg: float
    impedance_n_s_m: float
    transit_time_s: float
    duration_s: float
    peak_force_n: float
    contact_time_s: float
    energy_in_j: float
    energy_absorbed_j: float
    energy_absorbed_run_j: float
    permanent_penetration_m: float
    energy_radiated_j: float
    foot_damping_n_s_m: float
    rock_contacts: int
    top_contacts: int
    block_velocity_after_m_s: float
    stem_velocity_m_s: float
    stem_vibration_energy_j: float
    energy_balance_error: float
    pieces: int
    t: np.ndarray = field(repr=False)
    rock_force: np.ndarray = field(repr=False)
    top_force: np.ndarray = field(repr=False)

    def summary(self) -> dict:
        """The blow's figures (plain JSON types, names with units); without a block, none of
        the block's."""
        out = {
            "impedance_n_s_m": self.impedance_n_s_m,
            "transit_time_s": self.transit_time_s,
            "peak_force_n": self.peak_force_n,
            "contact_time_s": self.contact_time_s,
            "energy_in_j": self.energy_in_j,
            "energy_absorbed_j": self.energy_absorbed_j,
            "energy_absorbed_run_j": self.energy_absorbed_run_j,
            "permanent_penetration_m": self.permanent_penetration_m,
            "energy_radiated_j": self.energy_radiated_j,
            "foot_damping_n_s_m": self.foot_damping_n_s_m,
            "rock_contacts": self.rock_contacts,
            "top_contacts": self.top_contacts,
            "block_velocity_after_m_s": self.block_velocity_after_m_s,
            "stem_velocity_m_s": self.stem_velocity_m_s,
            "stem_vibration_energy_j": self.stem_vibration_energy_j,
            "energy_balance_error": self.energy_balance_error,
            "duration_s": self.duration_s,
        }
        if self.block_mass_kg == 0:
            del out["top_contacts"], out["block_velocity_after_m_s"]
        return out


BLOW_TRANSITS = 60
"""Default length of a blow's run, in transit times (about 1.2 ms for the prototype's stem):
the block has left and the rock released well before (the first release comes after 2-4)."""


BLOW_EXTENSIONS = 4
"""How many times :func:`block_blow` doubles its run when block and stem, or stem and rock,
still touch at its end."""


def blow_ends(foot_kinds, release: str = "release", retouch: str = "retouch") -> np.ndarray:
    """Which of the foot's events (their kinds, in time order) end a blow: its releases but
    those a retouch undid at once (the next foot event: :func:`_foot_event`)."""
    k = np.asarray(foot_kinds, dtype=object)
    out = k == release
    out[:-1] &= k[1:] != retouch
    return out


def _still_touching(events, has_block: bool) -> bool:
    """Whether, at the end of a blow's run, the block still touches the stem's top or the foot
    the rock (both start in contact; each contact event reopens one, each separation or release
    closes it)."""
    def open_at_end(where, closing):
        n_open = 1 + sum(1 for w, k, _, _ in events if w == where and k in ("contact",
                                                                             "retouch"))
        return n_open > sum(1 for w, k, _, _ in events if w == where and k == closing)
    return open_at_end("foot", "release") or (has_block and open_at_end("top", "separation"))


def block_blow(rod: Rod, block_mass: float, block_velocity: float, k1: float, k2: float,
               threshold: float = 0.0, contact_stiffness: float = math.inf,
               stem_velocity: float = 0.0, transits: int = BLOW_TRANSITS,
               nodes: int = 32, kernel: str = "auto", damping: float = 0.0) -> ElasticBlow:
    """The block striking the elastic stem that stands, stress-free, on virgin rock.

    The block (``block_mass`` kg at ``block_velocity`` m/s towards the rock) touches the top of
    the stem at t = 0 in direct contact (M63), or behind ``contact_stiffness`` (M64); the foot
    stands on the threshold law (M50) with removal.  With ``block_mass = 0`` there is no block:
    the stem itself arrives at the rock at ``stem_velocity`` (its top free), the elastic
    counterpart of :func:`ultradrill_cli.contact.blow`.  Gravity and the spring force are left
    out (a few newtons against blows of hundreds to thousands), as in that rigid blow.

    Parameters
    ----------
    rod : Rod
        The stem.
    block_mass, block_velocity : float
        The block (kg, m/s; the speed's sign is ignored: it moves towards the rock); mass 0:
        no block.
    k1, k2, threshold : float
        The rock law: crushing and elastic stiffness (N/m), crushing threshold F_c (N).
    contact_stiffness : float
        Block-stem contact stiffness (N/m); ``inf``: direct contact.
    stem_velocity : float
        The stem's own speed towards the rock at t = 0 (m/s; sign ignored).
    transits : int
        Length of the run in transit times (at least four half-periods of the rigid stem and
        block on the crushing branch); doubled, up to ``BLOW_EXTENSIONS`` times, while block
        and stem or stem and rock still touch at its end.
    nodes : int
        Chebyshev nodes per piece.
    kernel : str
        ``"auto"``, ``"numba"`` or ``"python"``: see :class:`RodParams`.
    damping : float
        A dashpot beside the rock law while the foot touches (N s/m, (M68)): the radiation
        into the rock; 0: none.

    Returns
    -------
    ElasticBlow
    """
    v, v_stem = abs(float(block_velocity)), abs(float(stem_velocity))
    has_block = block_mass > 0
    if not ((has_block and v > 0) or (not has_block and v_stem > 0)):
        raise ValueError("block_blow needs a block with a positive speed, or no block and a "
                         "stem with a positive speed")
    tau = rod.transit_time
    # long enough for the slowest rigid-body contact too (a short, stiff stem): four
    # half-periods of stem and block on the crushing branch
    duration = max(transits * tau, 4 * math.pi * math.sqrt((rod.mass + block_mass) / k1))
    top = (Top(kind="mass", mass=block_mass, velocity=v, contact_stiffness=contact_stiffness)
           if has_block else Top(kind="free"))
    foot = Foot(kind="rock", k1=k1, k2=k2, threshold=threshold, removal=True, damping=damping)
    p = RodParams(rod, top, foot,
                  rod_velocity=v_stem, duration=duration, nodes=nodes,
                  sample_dt=duration / (50 * transits), kernel=kernel)
    for _ in range(BLOW_EXTENSIONS + 1):
        res = solve(p)
        if res.status != 0:
            raise RuntimeError(f"the elastic blow stopped: {res.message}")
        events = list(zip(res.event_where, res.event_kind, res.event_t, res.event_value))
        if not _still_touching(events, has_block):
            break
        p = replace(p, duration=2 * p.duration)    # the figures "after the blow" are not final
    else:
        raise RuntimeError(f"the elastic blow was still in contact after {p.duration:.3g} s")
    # the first blow's end: its first release that no retouch undid
    foot_t = np.array([t for w, _, t, _ in events if w == "foot"])
    releases = foot_t[blow_ends([k for w, k, _, _ in events if w == "foot"])]
    t_rel = float(releases[0]) if len(releases) else float(res.t_win[-1])
    # the first contact episode: its largest force is at its last turning point on the
    # crushing branch (an unload event), or, below the threshold, inside a piece (fine grid)
    unloads = [val for w, k, t, val in events if w == "foot" and k == "unload" and t <= t_rel]
    ts = np.linspace(0.0, t_rel, 4001)
    force = evaluate(res.foot_pieces, "N", ts)
    i = int(np.nanargmax(force))          # refined: a grid 2000 times finer around the best
    fine = np.linspace(ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)], 4001)
    peak = max([float(np.nanmax(evaluate(res.foot_pieces, "N", fine)))] + unloads)
    if unloads:             # (M50)-(M51): the episode's depth, crater and dissipation
        d_max = threshold / k2 + (max(unloads) - threshold) / k1
        d_r = permanent_penetration(d_max, k1, k2, threshold)
        absorbed = episode_dissipation(d_max, k1, k2, threshold)
    else:
        d_r = absorbed = 0.0
    led = res.ledger
    mom = float(led["rod_momentum"][-1])                 # down positive
    e_in = 0.5 * block_mass * v * v + 0.5 * rod.mass * v_stem * v_stem
    drift = float(np.max(np.abs(led["total_energy"] - led["total_energy"][0])))
    block_v = (float(evaluate(res.top_pieces, "V", [res.t_win[-1] * (1 - 1e-12)])[0])
               if has_block else float("nan"))
    smp = res.samples
    return ElasticBlow(
        block_mass_kg=block_mass, block_velocity_m_s=v, stem_mass_kg=rod.mass,
        impedance_n_s_m=rod.impedance, transit_time_s=tau, duration_s=float(res.t_win[-1]),
        peak_force_n=float(peak),
        contact_time_s=(float(t_rel - (tau if has_block else 0.0)) if len(releases)
                        else float("nan")),
        energy_in_j=e_in, energy_absorbed_j=absorbed,
        energy_absorbed_run_j=float(led["dissipation"][-1]), permanent_penetration_m=d_r,
        energy_radiated_j=float(led["radiated"][-1]), foot_damping_n_s_m=damping,
        rock_contacts=1 + sum(1 for w, k, _, _ in events if w == "foot" and k == "contact"),
        top_contacts=(1 + sum(1 for w, k, _, _ in events if w == "top" and k == "contact")
                      if has_block else 0),
        block_velocity_after_m_s=-block_v, stem_velocity_m_s=-mom / rod.mass,
        stem_vibration_energy_j=float(led["rod_energy"][-1]) - mom * mom / (2 * rod.mass),
        energy_balance_error=drift / e_in, pieces=int(res.counters["pieces"]),
        t=smp["t"], rock_force=smp["foot_N"], top_force=smp["top_N"])
