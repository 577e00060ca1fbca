"""The elastic stem on a characteristic lattice: the rod solver's ends, a fast transport.

``docs/model.md`` 5.7.4.  The exact rod solver (:mod:`ultradrill_cli.rod`) represents the
waves as Chebyshev pieces and advances them window by window from Python: its cost is that of
every transit of every wave, hundreds of microseconds each, far too slow for the 16 s of a
drill evaluation.  This solver is the same model on a *characteristic lattice*:

* the rod is cut into ``cells`` equal parts; the time step is ``dt = tau / cells``, so that a
  wave leaving one end at a grid time arrives at the other exactly ``cells`` steps later.  What
  each end sends over a step is kept as a record of up to :data:`W_NSEG` straight segments,
  split where the sent wave jumps (ring buffers of records), each the line with the exact
  mean and variance of what was sent over it (:func:`_settle`): the waves carry the exact
  impulse and energy, and the lattice conserves energy to rounding; inside the rod nothing is
  approximated but these straight lines;
* at each end, on each segment, the end's law with the arriving wave a straight line is a
  linear ODE of order 0 or 1 solved in closed form (``y' = -lam y + alpha + beta s``; the
  pinched top's (M69) with the tip's vibration too); events (the block landing and leaving,
  the horn, the rock's branches, the foot leaving and touching) are roots of those closed
  forms, found by sampling and bisecting; the state after an event is the rod solver's own
  (:func:`rod._top_event`, :func:`rod._foot_event`, the same functions), and so are the horn,
  the free body and the riding block (:func:`rod._horn_face`, :func:`rod._body`);
* the block held between the face and the top is the *pinched* phase (:data:`PH_PINCHED`):
  the top moves with the face (the exact solver stops there);
* free flights are jumped (:func:`_flight_jump`): with both ends free what each end sends
  repeats every round trip but for the top's force, so whole round trips are moved on in
  closed form, exactly, up to the first step where the block could reach the top or the
  horn, or the foot the rock;
* *quiet* phases are jumped: while the foot rests on the rock's elastic line, the block is off
  the top (or at rest on it) and every wave in the rod is within ``quiet`` (of the force
  scale) of the static state, the rod is set to that state exactly (the energy this removes is
  booked, ``quiet_removed``) and only the block and the body are followed until the block
  comes back to the top.

The discretisation converges to the exact solver at second order as ``cells`` grows
(tests/test_lattice.py: a blow's peak force, release, rebound and depth; the energy ledger
closes to rounding); ``quiet`` -> 0 turns the quiet jump off, ``RodParams.jump`` the
flights' jump.

SI units, positions and velocities down the rod (the rod solver's conventions, (M60)):
``N = f + g``, ``v = (f - g) / Z``, ``f`` sent down by the top, ``g`` up by the foot.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import rod as R
from .jit import njit
from .rock import envelope_force
from .rod import (
    E_BODY_A,
    E_BODY_M,
    E_DAMP,
    E_F0,
    E_FC,
    E_GRAV,
    E_HAMP,
    E_HORN,
    E_HPH,
    E_HW,
    E_K1,
    E_K2,
    E_MASS,
    E_ZENO,
    EV_CONTACT,
    EV_CRUSH,
    EV_HORN,
    EV_HORN_RELEASE,
    EV_PINCH,
    EV_RELEASE,
    EV_SEPARATION,
    EV_UNLOAD,
    PH_CONTACT,
    PH_FREE,
    PH_K1,
    PH_K2,
    PH_ON_HORN,
    S_BODY_V,
    S_BODY_X,
    S_DMAX,
    S_DR,
    S_HORN_LOSS,
    S_HORN_WORK,
    S_MASS_V,
    S_MASS_X,
    S_N,
    S_PEAK,
    S_PHASE,
    S_RADIATED,
    S_RELAX_N,
    S_RELAX_T,
    S_SURFACE,
    S_VEL,
    S_W,
    V_BODY_V,
    V_BODY_X,
    V_KIND,
    V_T,
    V_TOP_MASS_V,
    V_TOP_MASS_X,
    V_TOP_VEL,
    V_TOP_W,
    V_VALUE,
    V_WHERE,
    WHERE_FOOT,
    WHERE_TOP,
    _body,
    _event_state,
    _foot_event,
    _horn_face,
    _top_event,
)

# quantities of an end at a local time (a small array)
(Q_N, Q_VEL, Q_W, Q_MV, Q_MX, Q_OUT, Q_G0, Q_G1, Q_BX, Q_BV, Q_LAM, Q_CO, Q_CV, Q_CN,
 Q_SHAPE, Q_C0, Q_K0, Q_C1, Q_K1, Q_M1) = range(20)
Q_SIZE = 20
"""``Q_LAM``, ``Q_CO``, ``Q_CV``, ``Q_CN``: on a stretch from ``s = 0`` the sent wave, the
end's velocity and its force are each a line plus ``C exp(-lam s)``: the rate ``lam`` and the
three ``C`` (0 where the law is linear), for the exact integrals of :func:`_moments`.
``Q_SHAPE``: which of the two event functions is a line plus ``Q_C0 exp(-lam s)`` plus
``Q_K0 s^2 / 2`` (bit 1; ``Q_C1``, ``Q_K1`` and bit 2 the second), one of the two terms 0:
their least value inside a step is then known in closed form (:func:`_dip`).  Bit 4: the
second (the horn's gap, a cosine) has a second derivative of at most ``Q_M1`` in size."""

PH_PINCHED = 5
"""The top's phase with the block held between the horn's face and the stem's top (the
rod solver's phases are 0-4): the top moves with the face."""

W_NSEG = 4
W_N = 0
W_SIZE = 1 + 3 * W_NSEG
"""A step's wave, as sent or arriving: ``row[W_N]`` straight segments (at most
:data:`W_NSEG`); segment ``j`` starts at local time ``row[1 + 3 j]`` (0 for the first) with
the value ``row[2 + 3 j]`` and ends, where the next starts (``dt`` for the last), with
``row[3 + 3 j]``.  The segments are split where the end's wave jumps or kinks (its events,
the arriving wave's own splits), so that a front
the block or the rock sends is carried sharp, not spread over a step."""

A_LEN, A_MEAN, A_M2, A_START, A_END, A_PARTS, A_BENT = range(7)
A_SIZE = 7
"""The sent wave's current segment, accumulated over its parts (the stretches it spans): its
length, exact mean and second central moment (combined part by part, Chan's rule), its raw
values at start and end, its number of parts and whether one is curved or a jump was spread
over it (a single straight part is kept as it is).  Closed, the segment is stored as the line
of that mean and that variance (:func:`_settle`): the waves carry each step's impulse and
energy exactly."""

# the kernel's context: in and out
(X_TINY_F, X_TINY_W, X_QUIET, X_QUIET_REMOVED, X_STEPS, X_QUIET_STEPS, X_SAMPLE_EVERY,
 X_SAMPLE_UNTIL, X_STATUS, X_IMPULSE, X_QUIETS, X_PRELOAD, X_JUMP, X_JUMPED, X_ON_ROCK,
 X_ON_TOP, X_SPLIT, X_LAST_HORN, X_EVENT_CAP, X_OVERFLOW, X_ON_HORN, X_ATTEMPTS,
 X_DIPS, X_DECAY, X_DAMPED, X_LUMPED, X_LUMPS, X_SKIPPED, X_ROOT_EVALS, X_FREE_HORN,
 X_CHECK, X_CHECK_JUMP, X_IN_QUIET, X_QUIET_HALF, X_FREE_FAST,
 X_FREE_STEPS) = range(36)
X_SIZE = 36
"""``X_DECAY``: the material damping's factor ``exp(-sigma tau)`` on the rod's vibration, taken
once a transit (at the steps ``k = 0 mod n``, :func:`_deviation`; 1: lossless); ``X_DAMPED`` the
energy it took (J); ``X_LUMPED`` the last step it was taken at; ``X_LUMPS`` how often;
``X_SKIPPED`` how often it was left out because moving the ends would have put one on the
block or the rock; ``X_ROOT_EVALS`` the event functions' evaluations in the events' root
searches (:func:`_root`); ``X_LAST_HORN`` the last impact of the face on the block on the
top, ``X_FREE_HORN`` the last in the present flight (the zeno rules'; -inf: none).
``X_CHECK``, ``X_CHECK_JUMP``: the steps before the quiet state and the flight's jump are
next looked for; ``X_IN_QUIET``: 0, or the quiet phase's (1: the block off the top, 2: on it),
``X_QUIET_HALF`` its static wave (N): the loop's state, kept here so that a run cut into calls
(:func:`_advance`, :func:`run`, the driver's chunks) is the run made at once.
``X_FREE_FAST``: 1 where a free end's step may be taken in one piece (:func:`_free_step`),
``X_FREE_STEPS`` how many were."""

LAT_OK, LAT_CHATTER = 0, 2
"""The kernel's status codes: the rod solver's (:data:`rod.MESSAGES`)."""

BISECTIONS = 60
DIP_SAMPLES = 8
"""Samples inside a step of an event function known only by a bound on its curvature (the
horn's gap) where the bound does not clear it."""
STEP_EVENTS = 4096
"""Events one end may have in one step (or one quiet transit); beyond, the run stops as
chattering."""
SAMPLE_COLUMNS = 6
"""A sample row: time, top displacement, block position, foot force, block-top force, the
transducer body's displacement."""


@njit(nrt=False)
def _larger(a, b):
    """``max(a, b)`` of two floats (numba's ``max`` and ``**`` cost tens of ns in a kernel that
    is not inlined: the lattice's hot functions use plain comparisons and products)."""
    return a if a > b else b


@njit(nrt=False)
def _expo(y0, lam, alpha, beta, s):
    """``(y(s), int_0^s y)`` of ``y' = -lam y + alpha + beta s``, ``y(0) = y0`` (lam > 0).

    Written as ``y0 e + (alpha / lam) (1 - e) + (beta / lam^2) g`` with ``u = lam s``,
    ``e = exp(-u)``, ``g = u - (1 - e)`` (and the integral likewise with
    ``h = u^2 / 2 - g``), ``1 - e`` by ``expm1`` and ``g``, ``h`` by their series below
    ``u = 0.1``: every term vanishes with ``s``, so the rounding does too (to 5e-16 of
    ``|y0| + |alpha| s + |beta| s^2`` for ``y``, 4e-15 of that times ``s`` for the integral,
    where ``h``'s cancellation just above 0.1 costs some ulps).  (The particular
    solution's form, ``p0 + p1 s + (y0 - p0) e`` with ``p1 = beta / lam``, ``p0 = (alpha -
    p1) / lam``, cancels terms of size ``|p0|`` at every ``s``: an arriving front as steep
    as an overflowed split's, 5e11 N/s, made ``|p0|`` 7e7 N and the foot's crushing test
    wrong by 1e-8 N at ``s = 0``, 30 times its tolerance, and its crush and unload
    alternated at one instant.)"""
    u = lam * s
    em = -math.expm1(-u)                    # 1 - e^-u
    if u < 0.1:
        # g = u^2/2 - u^3/6 + ..., h = u^3/6 - u^4/24 + ... (to u^12: below 1e-17 of them)
        g, h, term = 0.0, 0.0, u * u / 2.0
        for k in range(2, 13):
            g += term
            term *= -u / (k + 1)
            h -= term
    else:
        g = u - em
        h = 0.5 * u * u - g
    c = alpha / lam
    b = beta / (lam * lam)
    return y0 * (1.0 - em) + c * em + b * g, (y0 * em + c * g + b * h) / lam


@njit(nrt=False)
def _bow(x):
    """The moments over ``u`` in [0, 1] of ``phi(u) = exp(-x u)`` less its chord,
    ``(E phi, cov(u, phi), var phi)``: series below ``x = 0.1`` (to ``x^11``: 2e-12 relative
    at most), closed forms above (their cancellation: 2e-9 relative at most, just above 0.1).
    All are of order ``x^2`` to ``x^4`` and multiply ``c`` or ``c^2``: the absolute error of a
    moment is about 1e-16 of ``c^2``."""
    if x < 0.1:
        x2 = x * x
        e1 = x2 * (-1.0 / 12 + x * (1.0 / 24 + x * (-1.0 / 80 + x * (1.0 / 360 + x * (
            -1.0 / 2016 + x * (1.0 / 13440 + x * (-1.0 / 103680 + x * (1.0 / 907200 + x * (
                -1.0 / 8870400 + x / 95800320)))))))))
        cov = x2 * x * (1.0 / 720 + x * (-1.0 / 1440 + x * (1.0 / 5040 + x * (-1.0 / 24192 + x * (
            1.0 / 145152 + x * (-1.0 / 1036800 + x * (1.0 / 8553600 + x * (
                -1.0 / 79833600 + x / 830269440))))))))
        var = x2 * x2 * (1.0 / 720 + x * (-1.0 / 720 + x * (47.0 / 60480 + x * (
            -19.0 / 60480 + x * (367.0 / 3628800 + x * (-11.0 / 403200 + x * (
                127.0 / 19958400 - 157.0 * x / 119750400)))))))
        return e1, cov, var
    e = math.exp(-x)
    om = -math.expm1(-x)
    e1 = om / x - 0.5 * (1.0 + e)
    cov = (x * x * om - 6.0 * x * (1.0 + e) + 12.0 * om) / (12.0 * x * x)
    var = (x * x * om * om - 6.0 * x * om * (1.0 + e) + 12.0 * om * om) / (12.0 * x * x)
    return e1, cov, var


@njit(nrt=False)
def _moments(f0, f1, c, lam, r):
    """Mean and variance over ``[0, r]`` of ``f`` = a line plus ``c exp(-lam s)``, given by its
    values ``f0``, ``f1`` at the ends: ``f`` is its chord plus ``c phi(s / r)``, exactly."""
    d = f1 - f0
    if c == 0.0 or lam * r == 0.0:
        return 0.5 * (f0 + f1), d * d / 12.0
    e1, cov, var = _bow(lam * r)
    return 0.5 * (f0 + f1) + c * e1, d * d / 12.0 + 2.0 * d * c * cov + c * c * var


@njit(nrt=False)
def _inner_max(f0, f1, c, lam, r):
    """The largest value of ``f`` (as :func:`_moments`) inside ``(0, r)`` (``-inf`` if it
    has none there: then it is at an end)."""
    x = lam * r
    if c == 0.0 or x == 0.0:
        return -math.inf
    # f(u) = f0 + d u + c phi(u), phi(u) = exp(-x u) - 1 + (1 - exp(-x)) u, d = f1 - f0:
    # f'(u) = d + c (1 - exp(-x) - x exp(-x u)) = 0, a maximum where f'' = c x^2 exp(-x u) < 0
    om = -math.expm1(-x)
    w = ((f1 - f0) / c + om) / x           # exp(-x u) at the stationary point
    if not (w > 0.0) or c * x * x * w > 0.0:
        return -math.inf                   # no stationary point, or a minimum
    u = -math.log(w) / x
    if not (0.0 < u < 1.0):
        return -math.inf
    return f0 + (f1 - f0) * u + c * (math.expm1(-x * u) + om * u)


@njit(nrt=False)
def _face_gap(ep, st, s, t, x):
    """The block at ``x`` against the horn's face, as an event function: the gap itself where
    the block is within the face's band (the face's rest position moved with the body, less
    its amplitude), else the gap to the band, a lower bound on it that is positive.  An
    event test (below ``-tiny``) is then the gap's own, and a chord's bound on a dip holds for
    the gap too (it lies above those values); the face's cosine is only computed where the
    block could meet it."""
    band = x - (ep[E_HORN] + _body(ep, st, s, t)[0] + ep[E_HAMP])
    if band > 0.0:
        return band
    return x - _horn_face(ep, st, s, t)


@njit(nrt=False)
def _free_end(foot, f0, z, a):
    """A free end's law, the wave ``a`` (N) arriving: ``(sent wave, velocity)``.  The free foot
    sends what arrives negated and moves at ``2 a / Z``; the free top, pushed by ``f0``, sends
    ``f0 - a`` and moves at ``(f0 - 2 a) / Z`` (down the rod, (M60))."""
    if foot:
        return -a, 2.0 * a / z
    return f0 - a, (f0 - 2.0 * a) / z


@njit(nrt=False)
def _top_at(ep, st, z, a0, a1, s, t0, q):
    """The top at local time ``s`` of a stretch starting at ``t0`` in state ``st``, the wave
    arriving from below ``a0 + a1 s``; returns the kinds of its two event functions (-1:
    none), ``q[Q_G0]``, ``q[Q_G1]`` (each fires falling below 0)."""
    f0, g = ep[E_F0], ep[E_GRAV]
    a = a0 + a1 * s
    t = t0 + s
    ph = st[S_PHASE]
    k0, k1 = -1, -1
    q[Q_SHAPE] = 0.0
    if ph == PH_PINCHED:
        _pinched_at(ep, st, z, a0, a1, s, t0, q)
        return EV_SEPARATION, EV_HORN_RELEASE
    if ph == PH_CONTACT:
        m = ep[E_MASS]
        lam = z / m
        alpha, beta = (f0 - 2.0 * a0) / m + g, -2.0 * a1 / m
        v, x = _expo(st[S_MASS_V], lam, alpha, beta, s)
        x += st[S_MASS_X]
        cv = st[S_MASS_V] - (alpha - beta / lam) / lam
        q[Q_LAM], q[Q_CV], q[Q_CO], q[Q_CN] = lam, cv, z * cv, z * cv
        q[Q_SHAPE], q[Q_C0], q[Q_K0] = 1.0, z * cv, 0.0         # the separation: N
        q[Q_N] = z * v + 2.0 * a - f0
        q[Q_VEL], q[Q_W], q[Q_MV], q[Q_MX] = v, x, v, x
        q[Q_OUT] = z * v + a
        q[Q_G0] = q[Q_N]
        k0 = EV_SEPARATION
        if not math.isinf(ep[E_HORN]):
            # the horn striking the block on the top (eq. 11 on the block, the top follows)
            q[Q_G1] = _face_gap(ep, st, s, t, x)
            k1 = EV_HORN
            # |x''| <= |p1| + lam |cv| (x' = v), the face's |b''| + A w^2
            q[Q_SHAPE] = 5.0
            q[Q_M1] = (abs(beta / lam) + lam * abs(cv) + _face_curvature(ep))
        return k0, k1
    q[Q_LAM], q[Q_CV], q[Q_CO], q[Q_CN] = 0.0, 0.0, 0.0, 0.0
    q[Q_N] = 0.0
    q[Q_OUT], q[Q_VEL] = _free_end(False, f0, z, a)
    q[Q_W] = st[S_W] + ((f0 - 2.0 * a0) * s - a1 * s * s) / z
    if ph == PH_ON_HORN:
        wt = ep[E_HW] * t + ep[E_HPH]
        bx, bv = _body(ep, st, s, t)
        q[Q_MX] = _horn_face(ep, st, s, t)
        q[Q_MV] = bv + ep[E_HAMP] * ep[E_HW] * math.sin(wt)
        q[Q_G0] = q[Q_W] - q[Q_MX]
        k0 = EV_PINCH
        mb, m = ep[E_BODY_M], ep[E_MASS]
        kk = m / (mb + m) if mb > 0.0 else 0.0
        c = (mb * ep[E_BODY_A] + m * g) / (mb + m) if mb > 0.0 else 0.0
        q[Q_G1] = c + (1.0 - kk) * ep[E_HAMP] * ep[E_HW] * ep[E_HW] * math.cos(wt) - g
        k1 = EV_HORN_RELEASE
        return k0, k1
    q[Q_MV] = st[S_MASS_V] + g * s
    q[Q_MX] = st[S_MASS_X] + st[S_MASS_V] * s + 0.5 * g * s * s
    q[Q_G0] = q[Q_W] - q[Q_MX]
    q[Q_SHAPE], q[Q_C0], q[Q_K0] = 1.0, 0.0, -2.0 * a1 / z - g     # the landing: a parabola
    k0 = EV_CONTACT
    if not math.isinf(ep[E_HORN]):
        q[Q_G1] = _face_gap(ep, st, s, t, q[Q_MX])
        k1 = EV_HORN
        q[Q_SHAPE], q[Q_M1] = 5.0, abs(g) + _face_curvature(ep)
    return k0, k1


@njit(nrt=False)
def _pinched_at(ep, st, z, a0, a1, s, t0, q):
    """The pinched top (:data:`PH_PINCHED`): the block between the face and the top, moving
    with the face.  A fixed body: the top's velocity is the tip's vibration.  A free body
    (mass ``M_b``, pressed by ``M_b a_b``) carries the block with it on the rod's top,
    ``(M_b + m) b'' = M_b a_b + m g + f0 - 2 a - Z (b' + u') - m u''``, the tip's vibration
    ``u = A cos(w t + phi)`` (down the rod, velocity ``A w sin``) forcing it: in closed form.
    ``q[Q_G0]`` the top's force on the block ``C`` (separation below 0: the block rides the
    face), ``q[Q_G1]`` the face's ``H = m (b'' + u'') - m g + C`` (below 0: the face leaves
    the block on the top)."""
    f0, g = ep[E_F0], ep[E_GRAV]
    amp, w = ep[E_HAMP], ep[E_HW]
    th0 = w * t0 + ep[E_HPH]
    th = th0 + w * s
    vv = amp * w * math.sin(th)
    va = amp * w * w * math.cos(th)
    a = a0 + a1 * s
    m, mb = ep[E_MASS], ep[E_BODY_M]
    u, b, du = 0.0, 0.0, 0.0
    # the exponential's part, for the record (this phase's moments and work are integrated
    # whole, sinusoids included, by :func:`_pinched_part`)
    q[Q_LAM], q[Q_CV], q[Q_CO], q[Q_CN] = 0.0, 0.0, 0.0, 0.0
    if mb > 0.0:
        big = mb + m
        lam = z / big
        alpha = (mb * ep[E_BODY_A] + m * g + f0 - 2.0 * a0) / big
        beta = -2.0 * a1 / big
        pc, qs = -m * amp * w * w / big, -z * amp * w / big
        den = lam * lam + w * w
        c1, s1 = (lam * pc - w * qs) / den, (lam * qs + w * pc) / den
        wave = ((c1 * (math.sin(th) - math.sin(th0)) - s1 * (math.cos(th) - math.cos(th0))) / w
                if w > 0.0 else 0.0)
        y0 = st[S_BODY_V] - (c1 * math.cos(th0) + s1 * math.sin(th0))
        y, iy = _expo(y0, lam, alpha, beta, s)
        cy = y0 - (alpha - beta / lam) / lam
        q[Q_LAM], q[Q_CV], q[Q_CO], q[Q_CN] = lam, cy, z * cy, z * cy
        u = y + c1 * math.cos(th) + s1 * math.sin(th)
        b = st[S_BODY_X] + iy + wave
        du = -lam * u + alpha + beta * s + pc * math.cos(th) + qs * math.sin(th)
    v = u + vv
    x = ep[E_HORN] + b - amp * math.cos(th)
    c = z * v + 2.0 * a - f0
    q[Q_N], q[Q_VEL], q[Q_W], q[Q_MV], q[Q_MX] = c, v, x, v, x
    q[Q_OUT] = z * v + a
    q[Q_BX], q[Q_BV] = b, u
    q[Q_G0] = c
    q[Q_G1] = m * (du + va) - m * g + c


@njit(nrt=False)
def _stick(ep, st, t, phase):
    """The block stuck to the face, ``phase`` after: held against it on the top (pinched), or
    its impacts on it accumulating at one instant (riding): it takes the face's velocity (with
    a free body, block and body merge, momentum kept); the loss is booked with the horn's, and
    what block and body gained as the horn's work (as eq. 11's)."""
    m, mb = ep[E_MASS], ep[E_BODY_M]
    vib = ep[E_HAMP] * ep[E_HW] * math.sin(ep[E_HW] * t + ep[E_HPH])
    v, bv = st[S_MASS_V], st[S_BODY_V]
    common = (m * (v - vib) + mb * bv) / (m + mb) if mb > 0.0 else 0.0
    mu = m * mb / (m + mb) if mb > 0.0 else m
    loss = 0.5 * mu * (v - vib - bv) * (v - vib - bv)
    vp, bp = common + vib, common
    # the face's work in the merge: what block and body gained, and the loss (as eq. 11's)
    st[S_HORN_WORK] += 0.5 * m * (vp * vp - v * v) + 0.5 * mb * (bp * bp - bv * bv) + loss
    st[S_HORN_LOSS] += loss
    st[S_MASS_V], st[S_BODY_V] = vp, bp
    if phase == PH_PINCHED:
        st[S_VEL] = st[S_MASS_V]            # the top moves with the block
    st[S_PHASE] = phase


@njit(nrt=False)
def _pinched_event(st, kind):
    """The pinched top's events: the top leaving the block (it rides the face) or the face
    leaving it (it stays on the top)."""
    st[S_N] = 0.0
    if kind == EV_SEPARATION:
        st[S_PHASE] = PH_ON_HORN
    else:
        st[S_PHASE] = PH_CONTACT
        st[S_MASS_X] = st[S_W]


@njit(nrt=False)
def _foot_at(ep, st, z, d0, d1, s, t0, q):
    """The foot (rock, threshold law with removal, dashpot ``E_DAMP``) at local time ``s``,
    the wave arriving from above ``d0 + d1 s``; as :func:`_top_at`."""
    d = d0 + d1 * s
    c = ep[E_DAMP]
    k1r, k2, f_c = ep[E_K1], ep[E_K2], ep[E_FC]
    ph = st[S_PHASE]
    if ph == PH_FREE:
        q[Q_LAM], q[Q_CV], q[Q_CO], q[Q_CN] = 0.0, 0.0, 0.0, 0.0
        # the touch: a parabola, and while the surface still relaxes an exponential too
        # (:func:`_dip2`)
        q[Q_SHAPE], q[Q_C0], q[Q_K0] = 1.0, 0.0, -2.0 * d1 / z
        q[Q_N] = 0.0
        q[Q_OUT], q[Q_VEL] = _free_end(True, 0.0, z, d)
        q[Q_W] = st[S_W] + 2.0 * (d0 * s + 0.5 * d1 * s * s) / z
        gap = st[S_SURFACE] + st[S_DR] - q[Q_W]
        if c > 0.0 and st[S_RELAX_N] != 0.0:
            lam = k2 / c
            c_rel = (st[S_RELAX_N] / k2) * math.exp(-lam * (t0 - st[S_RELAX_T]))
            gap += c_rel * math.exp(-lam * s)
            q[Q_LAM], q[Q_C0] = lam, c_rel
        q[Q_G0] = gap
        return EV_CONTACT, -1
    zc = z + c
    if ph == PH_K1:
        n0 = st[S_N] if c == 0.0 else k1r * (st[S_W] - st[S_SURFACE] - f_c / k2 + f_c / k1r)
        lam, alpha, beta = k1r / zc, 2.0 * k1r / zc * d0, 2.0 * k1r / zc * d1
        n = _expo(n0, lam, alpha, beta, s)[0]
        q[Q_W] = st[S_SURFACE] + (f_c / k2 - f_c / k1r + n / k1r)
        q[Q_G0] = 2.0 * d - n
        k0, k1 = EV_UNLOAD, -1
    else:
        n0 = st[S_N] if c == 0.0 else k2 * (st[S_W] - st[S_SURFACE] - st[S_DR])
        lam, alpha, beta = k2 / zc, 2.0 * k2 / zc * d0, 2.0 * k2 / zc * d1
        n = _expo(n0, lam, alpha, beta, s)[0]
        q[Q_W] = st[S_SURFACE] + (st[S_DR] + n / k2)
        q[Q_G1] = envelope_force(_larger(st[S_DMAX], f_c / k2), k1r, k2, f_c) - n
        k0, k1 = EV_RELEASE, EV_CRUSH
    # the spring's force n = line + cn exp(-lam s); velocity, force and sent wave follow
    cn = n0 - (alpha - beta / lam) / lam
    q[Q_LAM], q[Q_CV], q[Q_CN], q[Q_CO] = lam, -cn / zc, cn * z / zc, cn * z / zc
    # the events: unload 2 d - n (K1); release N, crush envelope - n (K2)
    q[Q_K0], q[Q_K1], q[Q_C1] = 0.0, 0.0, -cn
    if ph == PH_K1:
        q[Q_SHAPE], q[Q_C0] = 1.0, -cn
    else:
        q[Q_SHAPE], q[Q_C0] = 3.0, cn * z / zc
    vel = (2.0 * d - n) / zc
    q[Q_VEL] = vel
    q[Q_N] = n + c * vel
    q[Q_OUT] = q[Q_N] - d
    if k0 == EV_RELEASE:
        q[Q_G0] = q[Q_N]
    return k0, k1


@njit(nrt=False)
def _at(where, ep, st, z, a0, a1, s, t0, q):
    if where == WHERE_TOP:
        return _top_at(ep, st, z, a0, a1, s, t0, q)
    return _foot_at(ep, st, z, a0, a1, s, t0, q)


@njit(nrt=False)
def _commit(where, ep, st, q, s, t0, q0, cx):
    """The end's state moved to local time ``s`` (its quantities ``q`` there, ``q0`` at 0; the
    foot's integrals exact, :func:`_moments`)."""
    if where == WHERE_TOP and st[S_PHASE] == PH_PINCHED:
        # the body carried along (the vibration's work: :func:`_pinched_part`)
        st[S_BODY_X], st[S_BODY_V] = q[Q_BX], q[Q_BV]
        st[S_MASS_V], st[S_MASS_X] = q[Q_MV], q[Q_MX]
    elif where == WHERE_TOP:
        if st[S_PHASE] == PH_ON_HORN:
            m, g = ep[E_MASS], ep[E_GRAV]
            st[S_HORN_WORK] += (0.5 * m * q[Q_MV] * q[Q_MV] - m * g * q[Q_MX]
                                - 0.5 * m * st[S_MASS_V] * st[S_MASS_V] + m * g * st[S_MASS_X])
        if ep[E_BODY_M] > 0.0:
            b_end, v_end = _body(ep, st, s, t0 + s)
            if st[S_PHASE] == PH_ON_HORN:
                mb, ab = ep[E_BODY_M], ep[E_BODY_A]
                st[S_HORN_WORK] += (0.5 * mb * (v_end * v_end - st[S_BODY_V] * st[S_BODY_V])
                                    - mb * ab * (b_end - st[S_BODY_X]))
            st[S_BODY_X], st[S_BODY_V] = b_end, v_end
        st[S_MASS_V], st[S_MASS_X] = q[Q_MV], q[Q_MX]
    elif st[S_PHASE] != PH_FREE:
        lam = q[Q_LAM]
        st[S_PEAK] = _larger(st[S_PEAK], _larger(
            q0[Q_N], _larger(q[Q_N], _inner_max(q0[Q_N], q[Q_N], q[Q_CN], lam, s))))
        # the dashpot's work c int v^2 and the force's impulse, exactly
        mv, vv = _moments(q0[Q_VEL], q[Q_VEL], q[Q_CV], lam, s)
        st[S_RADIATED] += ep[E_DAMP] * s * (mv * mv + vv)
        cx[X_IMPULSE] += s * _moments(q0[Q_N], q[Q_N], q[Q_CN], lam, s)[0]
    st[S_N], st[S_VEL], st[S_W] = q[Q_N], q[Q_VEL], q[Q_W]


@njit(nrt=False)
def _tiny(kind, tiny_f, tiny_w):
    if kind == EV_CONTACT or kind == EV_HORN or kind == EV_PINCH:
        return tiny_w
    return tiny_f


@njit(nrt=False)
def _outside(k0, k1, q, tiny_f, tiny_w):
    """``(0, kind)`` for the first of the forces in ``q`` (the events of a force crossing 0
    or the threshold: they jump with an arriving front) already below ``-tiny``, ``(-1, -1)``
    if none.  The gaps are continuous: theirs is never taken at the start."""
    if _jumps(k0) and q[Q_G0] < -_tiny(k0, tiny_f, tiny_w):
        return 0.0, k0
    if _jumps(k1) and q[Q_G1] < -_tiny(k1, tiny_f, tiny_w):
        return 0.0, k1
    return -1.0, -1


@njit(nrt=False)
def _jumps(kind):
    return (kind == EV_SEPARATION or kind == EV_RELEASE or kind == EV_CRUSH
            or kind == EV_UNLOAD or kind == EV_HORN_RELEASE)


@njit(nrt=False)
def _face_curvature(ep):
    """A bound on the horn face's acceleration (the block off it): the body's constant one and
    the tip's ``A w^2``."""
    body = abs(ep[E_BODY_A]) if ep[E_BODY_M] > 0.0 else 0.0
    return body + ep[E_HAMP] * ep[E_HW] * ep[E_HW]


@njit(nrt=False)
def _dip(g0, g1, c, lam, kap, h):
    """Where inside ``(0, h)`` an event function, a line plus ``c exp(-lam s)`` plus
    ``kap s^2 / 2`` (one of the two 0) with the values ``g0``, ``g1`` at the ends, is least:
    ``(s, value)``, ``(-1, inf)`` if it has no inner minimum."""
    if not (abs(g0) < math.inf and abs(g1) < math.inf):
        return -1.0, math.inf      # a threshold at infinity: no crushing to find
    if c != 0.0 and kap != 0.0 and lam * h > 0.0:
        return _dip2(g0, g1, c, lam, kap, h)
    d = g1 - g0
    if c != 0.0 and lam * h > 0.0:
        # a minimum of f = a maximum of -f (:func:`_inner_max`)
        x = lam * h
        om = -math.expm1(-x)
        w = (d / c + om) / x
        if not (w > 0.0) or c < 0.0:
            return -1.0, math.inf
        u = -math.log(w) / x
        if not (0.0 < u < 1.0):
            return -1.0, math.inf
        return u * h, g0 + d * u + c * (math.expm1(-x * u) + om * u)
    if kap > 0.0 and h > 0.0:
        u = 0.5 - d / (kap * h * h)
        if not (0.0 < u < 1.0):
            return -1.0, math.inf
        return u * h, g0 + d * u + 0.5 * kap * h * h * u * (u - 1.0)
    return -1.0, math.inf


@njit(nrt=False)
def _dip2(g0, g1, c, lam, kap, h):
    """:func:`_dip` with both terms: ``g(s) = chord + c phi(s) + kap s (s - h) / 2``,
    ``phi`` the exponential less its chord.  ``g'' = c lam^2 exp(-lam s) + kap`` is monotone,
    so ``g'`` is monotone on each side of the one point where ``g''`` may change sign: each
    side holds at most one root of ``g'`` where it rises through 0 (a minimum), found by
    bisection.  ``(s, value)`` of the least inner minimum, ``(-1, inf)`` if none or if a
    bound shows the function above 0 on the whole step (its callers look for dips below 0)."""
    if not (abs(g0) < math.inf and abs(g1) < math.inf) or not (h > 0.0 and lam > 0.0):
        return -1.0, math.inf
    # a lower bound first (the callers look for a dip below 0): the exponential less its
    # chord lies in [-min(x^2/8, 1), 0], x = lam h, the parabola's term in [-kap h^2/8, 0]
    x = lam * h
    low = min(g0, g1) - (c * min(0.125 * x * x, 1.0) if c > 0.0 else 0.0) - (
        0.125 * kap * h * h if kap > 0.0 else 0.0)
    if low > 0.0:
        return -1.0, math.inf
    d = g1 - g0
    om = -math.expm1(-lam * h)
    split = h                   # where g'' changes sign, if inside
    r = -kap / (c * lam * lam) if c != 0.0 else 0.0
    if 0.0 < r < 1.0:
        si = -math.log(r) / lam
        if 0.0 < si < h:
            split = si
    best_s, best_v = -1.0, math.inf
    for i in range(2):
        a, b = (0.0, split) if i == 0 else (split, h)
        if b <= a:
            continue
        ga = d / h + c * (om / h - lam * math.exp(-lam * a)) + kap * (a - 0.5 * h)
        gb = d / h + c * (om / h - lam * math.exp(-lam * b)) + kap * (b - 0.5 * h)
        if not (ga < 0.0 < gb):
            continue
        for _ in range(BISECTIONS):
            mid = 0.5 * (a + b)
            if mid <= a or mid >= b:
                break
            gm = d / h + c * (om / h - lam * math.exp(-lam * mid)) + kap * (mid - 0.5 * h)
            if gm < 0.0:
                a = mid
            else:
                b = mid
        s = 0.5 * (a + b)
        v = (g0 + d * s / h + c * (math.expm1(-lam * s) + om * s / h)
             + 0.5 * kap * s * (s - h))
        if v < best_v:
            best_s, best_v = s, v
    return best_s, best_v


@njit(nrt=False)
def _fires(where, ep, st, z, a0, a1, h, t0, q, q0, tiny_f, tiny_w, n_samp, cx):
    """The first event on ``(0, h]``: ``(local time, kind)``, ``(-1, -1)`` if none (``q`` then
    holds the end's quantities at ``h``; ``q0`` holds them at 0).  The event functions are
    sampled at ``n_samp`` equal steps and bisected on the first sample below ``-tiny``.  With
    one sample, a function whose form is known (``Q_SHAPE``) is also checked at its least
    value inside the step (:func:`_dip`): a dip that comes back above 0 by the step's end is
    caught (counted in ``cx[X_DIPS]``); the others' dips between samples are missed (not
    certified, as the rod solver's)."""
    lo = 0.0
    g_lo0, g_lo1 = q0[Q_G0], q0[Q_G1]       # the functions at lo: not below their tolerance
    for j in range(1, n_samp + 1):
        s = h * j / n_samp
        k0, k1 = _at(where, ep, st, z, a0, a1, s, t0, q)
        v0, v1 = q[Q_G0], q[Q_G1]
        f0 = k0 >= 0 and v0 < -_tiny(k0, tiny_f, tiny_w)
        f1 = k1 >= 0 and v1 < -_tiny(k1, tiny_f, tiny_w)
        hi0, hi1 = s, s
        if n_samp == 1 and q[Q_SHAPE] > 0.0:
            # (each function not below at the end: the other's crossing may come later)
            found = f0 or f1
            shape = int(q[Q_SHAPE])
            if k0 >= 0 and shape & 1 and not f0:
                sm, vm = _dip(q0[Q_G0], v0, q[Q_C0], q[Q_LAM], q[Q_K0], s)
                if vm < -_tiny(k0, tiny_f, tiny_w):
                    f0, hi0 = True, sm
            if k1 >= 0 and shape & 2 and not f1:
                sm, vm = _dip(q0[Q_G1], v1, q[Q_C1], q[Q_LAM], q[Q_K1], s)
                if vm < -_tiny(k1, tiny_f, tiny_w):
                    f1, hi1 = True, sm
            if k1 >= 0 and shape & 4 and not f1:
                # the horn's gap: above the chord less M s^2 / 8; where that bound does not
                # clear it, sampled inside the step (not certified there)
                tiny = _tiny(k1, tiny_f, tiny_w)
                if min(q0[Q_G1], v1) - 0.125 * q[Q_M1] * s * s < -tiny:
                    for i in range(1, DIP_SAMPLES):
                        si = s * i / DIP_SAMPLES
                        _at(where, ep, st, z, a0, a1, si, t0, q)
                        if q[Q_G1] < -tiny:
                            f1, hi1 = True, si
                            break
                    if not f1:
                        _at(where, ep, st, z, a0, a1, s, t0, q)     # the step's end again
            if (f0 or f1) and not found or (found and (hi0 < s or hi1 < s)):
                cx[X_DIPS] += 1.0
        if f0 or f1:
            best, kind = -1.0, -1
            for e in range(2):
                if (e == 0 and not f0) or (e == 1 and not f1):
                    continue
                ke = k0 if e == 0 else k1
                tiny = _tiny(ke, tiny_f, tiny_w)
                b = hi0 if e == 0 else hi1
                if b == s:
                    fb = (v0 if e == 0 else v1) + tiny
                else:                           # a dip's least point
                    _at(where, ep, st, z, a0, a1, b, t0, q)
                    fb = q[Q_G0 + e] + tiny
                b, it = _root(where, ep, st, z, a0, a1, t0, q, e, tiny, lo, b,
                              (g_lo0 if e == 0 else g_lo1) + tiny, fb)
                cx[X_ROOT_EVALS] += it
                if best < 0.0 or b < best:
                    best, kind = b, ke
            return best, kind
        lo = s
        g_lo0, g_lo1 = v0, v1
    return -1.0, -1


@njit(nrt=False)
def _root(where, ep, st, z, a0, a1, t0, q, e, tiny, a, b, fa, fb):
    """The first crossing of event function ``e`` below ``-tiny`` in ``[a, b]``, given the
    bracket (not below at ``a``, below at ``b``; ``fa``, ``fb`` the function plus ``tiny``
    there): ``(b, evaluations)``, ``b`` the bracket's end once it holds no float between its
    ends (or after :data:`BISECTIONS` halvings' worth of evaluations).  Safeguarded regula
    falsi (Illinois: the end kept twice has its value halved), with a bisection every fourth
    step and wherever the secant point falls outside the bracket, and the secant's point kept
    1/256 of the bracket from its ends (a probe beside an end of a wide bracket can meet an
    event function at its rounding: the face's gap, docs/model.md 5.7.4): the bracket halves
    at least every four evaluations, and a smooth crossing closes to the last float in about
    20 (bisection: about 55).  The side of each point is decided by the event's own test
    (below ``-tiny``), as a plain bisection's."""
    side = 0
    it = 0
    while it < 4 * BISECTIONS:
        mid = 0.5 * (a + b)
        if mid <= a or mid >= b:
            break
        if it % 4 != 3 and fa > 0.0 and fb < 0.0:
            # the secant's point, kept 1/256 of the bracket from its ends
            w = (b - a) * 0.00390625
            sec = a + (b - a) * (fa / (fa - fb))
            mid = a + w if not sec > a + w else (b - w if not sec < b - w else sec)
            if not a < mid < b:
                mid = 0.5 * (a + b)
        it += 1
        _at(where, ep, st, z, a0, a1, mid, t0, q)
        g = q[Q_G0 + e]
        if g < -tiny:
            b, fb = mid, g + tiny
            if side < 0:
                fa *= 0.5
            side = -1
        else:
            a, fa = mid, g + tiny
            if side > 0:
                fb *= 0.5
            side = 1
    return b, it


@njit(nrt=False)
def _open(dep, acc, s, value, cx):
    """A new segment of the sent wave from local time ``s`` with ``value`` (the current one
    ends where it is: the caller has set its end value).  Where the wave is continuous (to
    ``cx[X_SPLIT]``) the current segment goes on (a kink is smoothed over the step: the
    splits of the waves do not pile up reflection after reflection); a segment of zero length
    is replaced; with no room left the current one goes on (the jump is spread over it,
    counted in ``cx[X_OVERFLOW]``).  The segment closed is settled (:func:`_settle`)."""
    n = int(dep[W_N])
    if n > 0 and dep[1 + 3 * (n - 1)] == s:
        dep[2 + 3 * (n - 1)] = value
        acc[A_START] = value
        return
    if n > 0 and abs(value - dep[3 + 3 * (n - 1)]) <= cx[X_SPLIT]:
        return
    if n >= W_NSEG:
        cx[X_OVERFLOW] += 1.0
        acc[A_BENT] = 1.0
        return
    if n > 0:
        _settle(dep, acc)
    dep[1 + 3 * n], dep[2 + 3 * n] = s, value
    dep[W_N] = n + 1
    acc[A_LEN], acc[A_MEAN], acc[A_M2] = 0.0, 0.0, 0.0
    acc[A_START], acc[A_END], acc[A_PARTS], acc[A_BENT] = value, value, 0.0, 0.0


@njit(nrt=False)
def _close(dep, acc, value):
    """The current segment of the sent wave ends (for now) with ``value``."""
    dep[3 + 3 * (int(dep[W_N]) - 1)] = value
    acc[A_END] = value


@njit(nrt=False)
def _add(acc, mean, var, r, bent):
    """A part of length ``r`` of the current segment, the wave sent over it of ``mean`` and
    ``var``iance (``bent``: not a straight line), into the segment's moments (Chan's rule)."""
    if not r > 0.0:
        return
    n_a = acc[A_LEN]
    n = n_a + r
    delta = mean - acc[A_MEAN]
    acc[A_MEAN] += delta * r / n
    acc[A_M2] += var * r + delta * delta * n_a * r / n
    acc[A_LEN] = n
    acc[A_PARTS] += 1.0
    if bent:
        acc[A_BENT] = 1.0


@njit(nrt=False)
def _add_part(acc, q0, q, r):
    """The part over ``[0, r]`` of the end's stretch (``q0``, ``q`` its quantities at 0 and
    ``r``; the sent wave a line plus ``C exp(-lam s)``) into the segment's moments."""
    c, lam = q[Q_CO], q[Q_LAM]
    mean, var = _moments(q0[Q_OUT], q[Q_OUT], c, lam, r)
    _add(acc, mean, var, r, c != 0.0 and lam != 0.0)


GL_X = (0.019855071751231912, 0.10166676129318664, 0.2372337950418355, 0.4082826787521751,
        0.5917173212478248, 0.7627662049581645, 0.8983332387068134, 0.9801449282487681)
GL_W = (0.05061426814518853, 0.11119051722668721, 0.15685332293894344, 0.18134189168918083,
        0.18134189168918083, 0.15685332293894344, 0.11119051722668721, 0.05061426814518853)
"""Gauss-Legendre's 8 nodes and weights on [0, 1]: exact for polynomials of degree 15; on a
step (a tenth of the tip's period or less) the pinched top's sinusoids and exponential to
rounding."""


@njit(nrt=False)
def _pinched_part(ep, st, z, a0, a1, r, t0, q, acc):
    """The pinched top over ``[0, r]`` (its state at 0): the vibration's work on the block
    ``int H u' dt`` into the horn's work and the moments of the wave it sends into the
    segment's, by Gauss-Legendre (:data:`GL_X`); ``q`` is used as scratch."""
    w, amp, ph = ep[E_HW], ep[E_HAMP], ep[E_HPH]
    _pinched_at(ep, st, z, a0, a1, 0.0, t0, q)
    ref = q[Q_OUT]
    work, m1, m2 = 0.0, 0.0, 0.0
    for i in range(8):
        s = r * GL_X[i]
        _pinched_at(ep, st, z, a0, a1, s, t0, q)
        work += GL_W[i] * q[Q_G1] * amp * w * math.sin(w * (t0 + s) + ph)
        d = q[Q_OUT] - ref
        m1 += GL_W[i] * d
        m2 += GL_W[i] * d * d
    st[S_HORN_WORK] += work * r
    _add(acc, ref + m1, _larger(m2 - m1 * m1, 0.0), r, True)


@njit(nrt=False)
def _settle(dep, acc):
    """The current segment stored as the line of its exact mean and variance, its slope the
    sign of the wave's change over it: the impulse and the energy it carries are those sent
    (a single straight part is that line already, and kept)."""
    if acc[A_LEN] > 0.0 and (acc[A_PARTS] > 1.0 or acc[A_BENT] > 0.0):
        j = int(dep[W_N]) - 1
        d = math.sqrt(12.0 * _larger(acc[A_M2] / acc[A_LEN], 0.0))
        if acc[A_END] < acc[A_START]:
            d = -d
        dep[2 + 3 * j] = acc[A_MEAN] - 0.5 * d
        dep[3 + 3 * j] = acc[A_MEAN] + 0.5 * d


@njit(nrt=False)
def _stretch(where, ep, st, z, a_start, a_end, t, s_from, s_to, q, q0, acc, cx, events, n_ev,
             n_samp, dep):
    """One end over ``[t + s_from, t + s_to]``, the arriving wave the line from ``a_start`` to
    ``a_end``: ``(code, wave sent at the end, n_ev)``; the sent wave's segments into ``dep``
    (a new one at the start and at each event)."""
    h = s_to - s_from
    a1 = (a_end - a_start) / h if h > 0.0 else 0.0
    s = 0.0
    same = 0
    k0, k1 = _at(where, ep, st, z, a_start, a1, 0.0, t + s_from, q0)
    _open(dep, acc, s_from, q0[Q_OUT], cx)
    while True:
        rem = h - s
        a0 = a_start + a1 * s
        # an event function already below its tolerance (a front arriving): at this instant
        r, kind = _outside(k0, k1, q0, cx[X_TINY_F], cx[X_TINY_W])
        if kind < 0:
            r, kind = _fires(where, ep, st, z, a0, a1, rem, t + s_from + s, q, q0,
                             cx[X_TINY_F], cx[X_TINY_W], n_samp, cx)
        pinched = where == WHERE_TOP and st[S_PHASE] == PH_PINCHED
        if kind < 0:
            if pinched:
                _pinched_part(ep, st, z, a0, a1, rem, t + s_from + s, q, acc)
                _at(where, ep, st, z, a0, a1, rem, t + s_from + s, q)
            else:
                _add_part(acc, q0, q, rem)
            _commit(where, ep, st, q, rem, t + s_from + s, q0, cx)
            return LAT_OK, q[Q_OUT], n_ev
        if pinched:
            _pinched_part(ep, st, z, a0, a1, r, t + s_from + s, q, acc)
        _at(where, ep, st, z, a0, a1, r, t + s_from + s, q)
        if not pinched:
            _add_part(acc, q0, q, r)
        _commit(where, ep, st, q, r, t + s_from + s, q0, cx)
        if s + r == s:
            same += 1
            if same > 8:
                return LAT_CHATTER, q[Q_OUT], n_ev
        else:
            same = 0
        s += r
        te = t + s_from + s
        if n_ev >= cx[X_EVENT_CAP]:
            return LAT_CHATTER, q[Q_OUT], n_ev      # more events in one step than room
        events[n_ev, V_T], events[n_ev, V_WHERE] = te, where
        # the value: the end's force, at a horn strike the block's velocity before it (m/s)
        events[n_ev, V_KIND] = kind
        events[n_ev, V_VALUE] = st[S_MASS_V] if kind == EV_HORN else st[S_N]
        n_ev += 1
        before = st[S_PHASE]
        if where == WHERE_FOOT:
            events[n_ev - 1, V_KIND] = _foot_event(ep, st, kind, te)
        elif before == PH_PINCHED:
            _pinched_event(st, kind)
        elif kind == EV_PINCH:      # the top reaching the block that rides the face
            st[S_PHASE] = PH_PINCHED
            st[S_VEL] = st[S_MASS_V]        # the top takes the block's (the face's) velocity
        else:
            _top_event(ep, st, kind, te)
            if (before == PH_FREE and kind == EV_HORN and st[S_PHASE] == PH_FREE
                    and (same >= 1 or te - cx[X_FREE_HORN] <= ep[E_ZENO])):
                # impacts on the face accumulating in one flight (at one instant, where the
                # zeno rule's condition sits on its edge, or within zeno_time of the last,
                # as the rigid chain's rule: a face pushing the block at its own velocity,
                # struck again ulps later): the block rides the face (M15)-(M17)
                _stick(ep, st, te, PH_ON_HORN)
            if before == PH_CONTACT and kind == EV_HORN:
                if st[S_PHASE] == PH_ON_HORN or te - cx[X_LAST_HORN] <= ep[E_ZENO]:
                    # struck on the top and held against the face (stuck to it, or struck
                    # again within zeno_time): pinched
                    _stick(ep, st, te, PH_PINCHED)
                cx[X_LAST_HORN] = te
            if kind == EV_HORN and before == PH_FREE:
                cx[X_FREE_HORN] = te        # the flight's last impact on the face
            elif kind == EV_CONTACT:
                cx[X_FREE_HORN] = -math.inf     # landed: the next flight's impacts anew
        _event_state(events, n_ev - 1, st)
        if where == WHERE_TOP:
            events[n_ev - 1, V_TOP_W], events[n_ev - 1, V_TOP_VEL] = st[S_W], st[S_VEL]
            events[n_ev - 1, V_TOP_MASS_V] = st[S_MASS_V]
            events[n_ev - 1, V_TOP_MASS_X] = st[S_MASS_X]
        # the law after the event, at its instant
        k0, k1 = _at(where, ep, st, z, a_start + a1 * s, a1, 0.0, te, q0)
        _close(dep, acc, q[Q_OUT])
        _open(dep, acc, s_from + s, q0[Q_OUT], cx)
        if s >= h:
            return LAT_OK, q0[Q_OUT], n_ev


@njit(nrt=False)
def _free_step(where, ep, st, z, arr, t, h, cx, dep):
    """A free end's step in one piece where bounds show it meets nothing: the foot off the
    rock, the top with the block in flight (its landing, and the face's band), over the step
    ``[t, t + h]`` with the wave ``arr`` arriving.  The free foot sends what arrives negated,
    the free top ``f0`` less it (:func:`_foot_at`, :func:`_top_at`), so the sent record is the
    arriving one's segments mapped, and the end moves by the exact integral of its velocity;
    the block and the body move on their parabolas.  The bounds: over each segment the end's
    velocity lies between its values at the segment's ends (a line), so its displacement
    over the step lies between the sums of the segments' lengths times the velocity's least
    and largest value (or 0); the block's and the body's between their parabolas' bounds.
    Returns False, and changes nothing, where a gap's bound does not clear its tolerance
    (the step is then taken segment by segment, :func:`_stretch`)."""
    n_seg = int(arr[W_N])
    f0 = ep[E_F0]
    foot = where == WHERE_FOOT
    lo_w, hi_w, moved = 0.0, 0.0, 0.0
    for j in range(n_seg):
        s0 = arr[1 + 3 * j]
        s1 = arr[1 + 3 * (j + 1)] if j + 1 < n_seg else h
        ln = s1 - s0
        if not ln > 0.0:
            continue
        va = _free_end(foot, f0, z, arr[2 + 3 * j])[1]
        vb = _free_end(foot, f0, z, arr[3 + 3 * j])[1]
        hi_w += _larger(_larger(va, vb), 0.0) * ln
        lo_w += -_larger(_larger(-va, -vb), 0.0) * ln
        moved += 0.5 * (va + vb) * ln
    tiny = cx[X_TINY_W]
    slack = tiny + 1e-12 * (abs(st[S_W]) + abs(hi_w) + abs(lo_w))
    g = ep[E_GRAV]
    if foot:
        gap = st[S_SURFACE] + st[S_DR] - st[S_W] - hi_w
        c = ep[E_DAMP]
        if c > 0.0 and st[S_RELAX_N] != 0.0:     # the surface still relaxing (_foot_at)
            lam = ep[E_K2] / c
            c_rel = (st[S_RELAX_N] / ep[E_K2]) * math.exp(-lam * (t - st[S_RELAX_T]))
            gap += c_rel * math.exp(-lam * h) if c_rel > 0.0 else c_rel
        if not gap > slack:
            return False
    else:
        v0, x0 = st[S_MASS_V], st[S_MASS_X]
        up_x = _larger(v0, 0.0) * h + _larger(g, 0.0) * 0.5 * h * h
        if not st[S_W] + lo_w - x0 - up_x > slack:
            return False
        if not math.isinf(ep[E_HORN]):
            # the block clear of the face's whole band (:func:`_face_gap`)
            dn_x = -_larger(-v0, 0.0) * h - _larger(-g, 0.0) * 0.5 * h * h
            up_b = 0.0
            if ep[E_BODY_M] > 0.0:
                up_b = (st[S_BODY_X] + _larger(st[S_BODY_V], 0.0) * h
                        + _larger(ep[E_BODY_A], 0.0) * 0.5 * h * h)
            band = x0 + dn_x - (ep[E_HORN] + up_b + ep[E_HAMP])
            if not band > slack + 1e-12 * (abs(x0) + abs(ep[E_HORN]) + ep[E_HAMP]):
                return False
    # clear: the sent record, the end's state at the step's end
    n_out = 0
    last = 0.0
    for j in range(n_seg):
        s0 = arr[1 + 3 * j]
        s1 = arr[1 + 3 * (j + 1)] if j + 1 < n_seg else h
        if not s1 > s0:
            continue
        dep[1 + 3 * n_out] = s0 if n_out > 0 else 0.0
        dep[2 + 3 * n_out] = _free_end(foot, f0, z, arr[2 + 3 * j])[0]
        dep[3 + 3 * n_out] = _free_end(foot, f0, z, arr[3 + 3 * j])[0]
        last = arr[3 + 3 * j]
        n_out += 1
    dep[W_N] = n_out
    st[S_W] += moved
    st[S_N] = 0.0
    st[S_VEL] = _free_end(foot, f0, z, last)[1]
    if not foot:
        if ep[E_BODY_M] > 0.0:
            st[S_BODY_X], st[S_BODY_V] = _body(ep, st, h, t + h)
        st[S_MASS_X] = st[S_MASS_X] + st[S_MASS_V] * h + 0.5 * g * h * h
        st[S_MASS_V] = st[S_MASS_V] + g * h
    return True


@njit(nrt=False)
def _end_step(where, ep, st, z, arr, t, h, q, q0, acc, cx, events, n_ev, n_samp, dep):
    """One end over the step ``[t, t + h]``, the arriving wave ``arr`` (a step's record,
    :data:`W_SIZE`); the wave it sends into ``dep`` (the same form): ``(code, n_ev)``; the
    events into ``events``, which must have room for :data:`STEP_EVENTS` more (the run stops
    as chattering beyond)."""
    if cx[X_FREE_FAST] > 0.0 and st[S_PHASE] == PH_FREE and _free_step(where, ep, st, z, arr,
                                                                        t, h, cx, dep):
        cx[X_FREE_STEPS] += 1.0
        return LAT_OK, n_ev
    dep[W_N] = 0.0
    n_seg = int(arr[W_N])
    code, out = LAT_OK, 0.0
    for j in range(n_seg):
        s0 = arr[1 + 3 * j]
        s1 = arr[1 + 3 * (j + 1)] if j + 1 < n_seg else h
        if s1 <= s0:
            continue
        if int(dep[W_N]) > 0:
            _close(dep, acc, out)   # the sent wave up to the arriving one's split
        code, out, n_ev = _stretch(where, ep, st, z, arr[2 + 3 * j], arr[3 + 3 * j], t, s0,
                                   s1, q, q0, acc, cx, events, n_ev, n_samp, dep)
        if code != LAT_OK:
            return code, n_ev
    _close(dep, acc, out)
    _settle(dep, acc)
    return code, n_ev


@njit(nrt=False)
def _quiet(down, up, half):
    """The largest deviation of the waves in the rod from the static state (``f = g = half``:
    ``N = 2 half`` everywhere, ``v = 0``)."""
    dev = 0.0
    for i in range(down.shape[0]):
        for w in (down, up):
            for j in range(int(w[i, W_N])):
                dev = max(dev, abs(w[i, 2 + 3 * j] - half), abs(w[i, 3 + 3 * j] - half))
    return dev


@njit(nrt=False)
def _line_square(a, b, length):
    """``int_0^length`` of the square of the line from ``a`` to ``b``."""
    return length * (a * a + a * b + b * b) / 3.0


@njit(nrt=False)
def rod_energy(down, up, k, n, z, dt):
    """The waves' energy (J, (M66)), ``int (f^2 + g^2) / Z`` over the last ``tau`` sent (the
    steps ``k - n .. k - 1``, each its two lines, exactly)."""
    m = n + 1
    e = 0.0
    for j in range(n):
        i = (k - n + j) % m
        for w in (down, up):
            n_seg = int(w[i, W_N])
            for j in range(n_seg):
                s1 = w[i, 1 + 3 * (j + 1)] if j + 1 < n_seg else dt
                e += _line_square(w[i, 2 + 3 * j], w[i, 3 + 3 * j], s1 - w[i, 1 + 3 * j])
    return e / z


@njit(nrt=False)
def sent_integrals(down, up, k, n, dt):
    """``(int f, int g)`` over the last ``tau`` sent (the steps ``k - n .. k - 1``): the rod's
    momentum is their difference (N s, down), its mean force times ``tau`` their sum."""
    m = n + 1
    i_f, i_g = 0.0, 0.0
    for j in range(n):
        i = (k - n + j) % m
        i_f += _row_integral(down[i], dt)
        i_g += _row_integral(up[i], dt)
    return i_f, i_g


@njit(nrt=False)
def _reference(is_down, age, n_top, n_foot, zv, tau):
    """The quasi-static state's wave (N) at a point of the rod: the down wave (``is_down``)
    sent ``age`` ago by the top, or the up wave sent ``age`` ago by the foot, in the rod moving
    rigidly at ``v = zv / Z`` with its force linear between the ends' ``n_top`` and
    ``n_foot`` (a rigid rod's under those end forces, and the static rod's)."""
    u = age / tau
    if is_down:     # x / L = u from the top
        return 0.5 * (n_top + (n_foot - n_top) * u + zv)
    return 0.5 * (n_foot + (n_top - n_foot) * u - zv)


@njit(nrt=False)
def _deviation(down, up, k, n, z, dt, n_top, n_foot, zv, decay):
    """The rod's waves against the quasi-static state (:func:`_reference`; ``zv``: ``Z P / M``,
    the rigid velocity times ``Z``), in one pass over the records in the rod:

    * the vibration's energy, ``int (f'^2 + g'^2) / Z`` (J);
    * where the ends are in it (m, down): the displacement of the deviation's field, taken with
      no mean (the quasi-static state carries the centre of mass), at the top and at the foot,
      ``u'(0) = int N' (L - x) dx / (L EA)``, ``u'(L) = u'(0) - int N' dx / EA``,
      ``N' = f' + g'`` (each wave's share over its own records, exactly);
    * with ``decay < 1``, the material damping over a transit taken at once: every deviation
      scaled by ``decay``, in place; the energy the waves lost (J; else 0).

    The scaling keeps the rod's momentum (the deviation carries none) and the quasi-static
    state (a rigid motion is not slowed); in free flight it is the exact decay of every mode,
    ``exp(-sigma t)``.  The ends, which are where the waves put them, are to be moved with it
    (by the caller): each by ``(decay - 1)`` times its displacement in the deviation, so that
    the rod's length stays what its strain says and its centre of mass does not move.
    Returns ``(vibration energy, u'(0), u'(L), energy lost)``, all but the last from before the
    scaling."""
    tau = n * dt
    m = n + 1
    vib, s0_sum, s1_sum, lost = 0.0, 0.0, 0.0, 0.0
    for jj in range(n):
        i = (k - n + jj) % m
        base = (n - jj) * dt                # the age of the row's start
        for is_down in (True, False):
            row = down[i] if is_down else up[i]
            n_seg = int(row[W_N])
            for j in range(n_seg):
                s0 = row[1 + 3 * j]
                s1 = row[1 + 3 * (j + 1)] if j + 1 < n_seg else dt
                ln = s1 - s0
                ra = _reference(is_down, base - s0, n_top, n_foot, zv, tau)
                rb = _reference(is_down, base - s1, n_top, n_foot, zv, tau)
                a, b = row[2 + 3 * j] - ra, row[3 + 3 * j] - rb
                vib += _line_square(a, b, ln)
                # the weight (L - x) / L: 1 - age / tau for the down wave, age / tau for the up
                wa, wb = (base - s0) / tau, (base - s1) / tau
                if is_down:
                    wa, wb = 1.0 - wa, 1.0 - wb
                s0_sum += 0.5 * ln * (a + b)
                s1_sum += ln * (a * wa + (a + b) * (wa + wb) + b * wb) / 6.0   # Simpson, exact
                if decay < 1.0:
                    lost += (_line_square(ra + a, rb + b, ln)
                             - _line_square(ra + decay * a, rb + decay * b, ln))
                    row[2 + 3 * j], row[3 + 3 * j] = ra + decay * a, rb + decay * b
    return vib / z, s1_sum / z, (s1_sum - s0_sum) / z, lost / z


@njit(nrt=False)
def vibration_energy(down, up, k, n, z, dt, n_top, n_foot):
    """The rod's vibration (J): the energy of its waves' deviation from the quasi-static state
    (:func:`_reference`: the rigid-body motion ``v = P / M`` of the rod's momentum, the force
    linear between the ends' forces ``n_top``, ``n_foot``), ``int (f'^2 + g'^2) / Z`` over
    the rod: what the material damping acts on (:func:`_deviation`).  In free flight (both
    ends free) it is the energy of the free rod's modes."""
    i_f, i_g = sent_integrals(down, up, k, n, dt)
    return _deviation(down, up, k, n, z, dt, n_top, n_foot, (i_f - i_g) / (n * dt), 1.0)[0]


@njit
def _reserve(a, rows):
    """``a``, or a copy of it with at least ``rows`` rows."""
    if rows <= a.shape[0]:
        return a
    b = np.zeros((max(2 * a.shape[0], rows), a.shape[1]))
    b[:a.shape[0]] = a
    return b


@njit(nrt=False)
def _sample(samples, n_smp, t, st_top, st_foot):
    """The sample row ``n_smp`` (:data:`SAMPLE_COLUMNS`; ``samples`` has room): ``n_smp + 1``."""
    samples[n_smp, 0], samples[n_smp, 1] = t, st_top[S_W]
    samples[n_smp, 2], samples[n_smp, 3] = st_top[S_MASS_X], st_foot[S_N]
    on_top = st_top[S_PHASE] == PH_CONTACT or st_top[S_PHASE] == PH_PINCHED
    samples[n_smp, 4] = st_top[S_N] if on_top else 0.0
    samples[n_smp, 5] = st_top[S_BODY_X]
    return n_smp + 1


@njit(nrt=False)
def _static(down, up, half, dt):
    for i in range(down.shape[0]):
        for w in (down, up):
            w[i, :] = 0.0
            w[i, W_N], w[i, 1], w[i, 2], w[i, 3] = 1.0, 0.0, half, half


@njit(nrt=False)
def _snap(ep_top, ep_foot, st_top, st_foot, down, up, k, n, z, dt, half, cx):
    """The quiet rod set to its static state exactly; returns the energy this removed (J)."""
    k2, f0 = ep_foot[E_K2], ep_top[E_F0]
    spring = st_foot[S_N] - ep_foot[E_DAMP] * st_foot[S_VEL]
    before = (rod_energy(down, up, k, n, z, dt) + spring * spring / (2.0 * k2)
              - f0 * st_top[S_W])
    x_before = st_top[S_MASS_X]
    _static(down, up, half, dt)
    st_foot[S_N], st_foot[S_VEL] = 2.0 * half, 0.0
    st_foot[S_W] = st_foot[S_SURFACE] + st_foot[S_DR] + 2.0 * half / k2
    # the top where the static rod puts it: from the start (the preload p0, the top at 0 and
    # the foot at p0 / k2) the rod is shorter by (N - p0) tau / Z
    p0 = cx[X_PRELOAD]
    st_top[S_W] = st_foot[S_W] - p0 / k2 + (2.0 * half - p0) * n * dt / z
    if st_top[S_PHASE] == PH_CONTACT:
        st_top[S_MASS_X] = st_top[S_W]
    st_top[S_VEL] = 0.0
    if st_top[S_PHASE] == PH_CONTACT:       # the block at rest on the top
        m = ep_top[E_MASS]
        before += 0.5 * m * st_top[S_MASS_V] ** 2 - m * ep_top[E_GRAV] * x_before
        st_top[S_MASS_V] = 0.0
        st_top[S_N] = m * ep_top[E_GRAV]
        after_block = -m * ep_top[E_GRAV] * st_top[S_MASS_X]
    else:
        after_block = 0.0
    after = (rod_energy(down, up, k, n, z, dt) + (2.0 * half) ** 2 / (2.0 * k2) - f0 * st_top[S_W]
             + after_block)
    return before - after


@njit(nrt=False)
def _row_integral(row, dt):
    """``int`` over its step of a step's wave (its two lines)."""
    n_seg = int(row[W_N])
    total = 0.0
    for j in range(n_seg):
        s1 = row[1 + 3 * (j + 1)] if j + 1 < n_seg else dt
        total += 0.5 * (s1 - row[1 + 3 * j]) * (row[2 + 3 * j] + row[3 + 3 * j])
    return total


@njit(nrt=False)
def _bow_range(row, sign, dt):
    """How far below and above its chord (``(lo, hi)``, ``lo <= 0 <= hi``) the integral over
    a step of ``sign`` times a step's wave (its lines) bows: the displacement an end makes
    over the step with that velocity, less the straight line between its ends.  Exact: the
    integral is a parabola on each segment, least or largest at a segment's end or where the
    velocity crosses its step mean."""
    n_seg = int(row[W_N])
    mean = sign * _row_integral(row, dt) / dt
    lo, hi, d = 0.0, 0.0, 0.0
    for j in range(n_seg):
        s0 = row[1 + 3 * j]
        h = (row[1 + 3 * (j + 1)] if j + 1 < n_seg else dt) - s0
        if h <= 0.0:
            continue
        va, vb = sign * row[2 + 3 * j] - mean, sign * row[3 + 3 * j] - mean
        if (va < 0.0) != (vb < 0.0) and vb != va:
            u = va * h / (va - vb)              # the velocity at the mean: a turning point
            e = d + 0.5 * va * u
            lo, hi = min(lo, e), max(hi, e)
        d += 0.5 * (va + vb) * h
        lo, hi = min(lo, d), max(hi, d)
    return lo, hi


@njit(nrt=False)
def _quad_min(a, b, c, xa, xb):
    """The least of ``a x^2 + b x + c`` on ``[xa, xb]``."""
    lo = min(a * xa * xa + b * xa + c, a * xb * xb + b * xb + c)
    if a > 0.0:
        xv = -b / (2.0 * a)
        if xa < xv < xb:
            lo = min(lo, a * xv * xv + b * xv + c)
    return lo


@njit(nrt=False)
def _extreme(a, sign):
    """The largest of ``sign`` times the entries of ``a`` (1-D): its max with ``sign`` 1,
    minus its min with ``sign`` -1."""
    best = sign * a[0]
    for i in range(1, a.shape[0]):
        best = max(best, sign * a[i])
    return best


@njit(nrt=False)
def _flight_jump(ep_top, ep_foot, st_top, st_foot, down, up, k, n, z, dt, k_end, cx, work,
                 old_d, old_u, last):
    """Both ends free (the stem in flight, the block too): the waves reflect whole, so what
    each end sends repeats every round trip ``T = 2 n dt`` but for ``+-f0`` (the top's force
    accelerating the stem): ``down[j + 2n] = down[j] + f0``, ``up[j + 2n] = up[j] - f0``.
    Each end's position is then a quadratic trend plus a part of period ``T``, computed from
    one virtual round trip.  The first time the block could land (the top's band against
    its parabola), the foot touch the rock (the foot's band against the surface) or the block
    reach the horn's band (``|u| <= A`` about the body's parabola) is bounded by quadratics;
    the whole round trips before it are jumped exactly, and the steps of the last one before
    the first step in which an event could happen.  Returns the steps jumped (0: none).
    ``work`` (at least 7 rows of ``2 n + 1``), ``old_d``, ``old_u`` (the records' shape) and
    ``last`` (a record) are scratch space: nothing is allocated here."""
    m = n + 1
    f0 = ep_top[E_F0]
    # within a step a position leaves the straight line between its step ends by at most
    # dt times the spread of its velocity over the step (a front inside a step can reverse
    # it), and the block's parabola its chord by g dt^2 / 8: a gap clear by that margin at
    # both ends of a step is clear inside it
    # (each step end is checked with the larger margin of the two steps it joins; the whole
    # round trip's bounds with the largest).  The margins are exact: how far each end's
    # displacement bows below (the top, against the block) or above (the foot, against the
    # rock) its chord over the step (:func:`_bow_range`), the block's parabola its chord by
    # |g| dt^2 / 8, and a rounding allowance
    sp_t, sp_f = work[0, :2 * n], work[1, :2 * n]
    g_dt2 = 0.125 * abs(ep_top[E_GRAV]) * dt * dt
    for i in range(n):
        # the top's velocity (f0 - 2 a) / Z, a what arrives: the foot's wave, which after the
        # first transit is what the free foot sends, -(the top's own wave); the foot's 2 d / Z,
        # d the top's wave, after the first transit f0 - (the foot's own).  So each of the n
        # rows in the rod serves twice: step i and step i + n of the round trip
        r = (k - n + i) % m
        lo_u, hi_u = _bow_range(up[r], -2.0 / z, dt)
        lo_d, hi_d = _bow_range(down[r], 2.0 / z, dt)
        sp_t[i], sp_f[i] = -lo_u + g_dt2, hi_d
        sp_t[i + n], sp_f[i + n] = -lo_d + g_dt2, hi_u
    scale_w = abs(st_top[S_W]) + abs(st_top[S_MASS_X]) + abs(st_foot[S_W])
    slack = 1e-13 * scale_w + 1e-12 * (_extreme(sp_t, 1.0) + _extreme(sp_f, 1.0))
    # the rigid motion's displacement bows from its chord by (f0 / M) dt^2 / 8: the whole
    # round trip's check puts the vibration's chord on a smooth trend, so the vibration's own
    # bow (the total less the rigid motion's) is bounded by the margins and that; and the
    # damped velocity is w times the undamped plus 1 - w times the rigid motion's
    slack += 0.125 * abs(f0) / (z * n * dt) * dt * dt
    sp_t += slack
    sp_f += slack
    margin_t, margin_f = _extreme(sp_t, 1.0), _extreme(sp_f, 1.0)
    g = ep_top[E_GRAV]
    x0, v0 = st_top[S_MASS_X], st_top[S_MASS_V]
    tol = cx[X_TINY_W]
    floor = st_foot[S_SURFACE] + st_foot[S_DR]
    if st_top[S_W] - margin_t - x0 <= tol or floor - st_foot[S_W] - margin_f <= tol:
        return 0        # the first step's start: too close already
    # each end's displacement over each step of the next round trip: what arrives is in the
    # records for the first n steps, and what the other end sends meanwhile after that
    step_t, step_f = work[2, :2 * n], work[3, :2 * n]
    p_rod = 0.0     # the rod's momentum (N s, down)
    for i in range(n):
        r = (k - n + i) % m
        i_up, i_down = _row_integral(up[r], dt), _row_integral(down[r], dt)
        step_t[i], step_f[i] = (f0 * dt - 2.0 * i_up) / z, 2.0 * i_down / z
        step_t[i + n] = (f0 * dt + 2.0 * i_down) / z
        step_f[i + n] = 2.0 * (f0 * dt - i_up) / z
        p_rod += i_down - i_up
    # the rigid part: the rod's momentum P (the first n rows are the rod now) and ``f0``
    # accelerating it, v(x) = vbar + f0 x / M; each end's position is the rigid motion's
    # plus its displacement in the rod's modes about the quasi-static state, U, which the
    # material damping scales by ``decay`` at each transit's start (:func:`_deviation`):
    # w U, w = decay^L, L the transits begun since k.  U starts at what the waves hold
    # (:func:`_deviation`) and moves by the undamped partial sums D of each end's steps
    # less the rigid motion's
    mass = z * n * dt
    vbar = p_rod / mass
    quad = f0 / (2.0 * mass)
    decay = cx[X_DECAY]
    u0_t, u0_f = 0.0, 0.0
    if decay < 1.0:
        _, u0_t, u0_f, _ = _deviation(down, up, k, n, z, dt, f0, 0.0, p_rod / (n * dt), 1.0)
    dev_t, dev_f = work[4, :2 * n + 1], work[5, :2 * n + 1]      # U - U(0), one round trip
    w_in = work[6, :2 * n + 1]              # decay^L after step i's start (w_in[2n] = dd)
    dev_t[0], dev_f[0], w_in[0] = 0.0, 0.0, 1.0
    for i in range(2 * n):
        rigid = vbar * dt + 2.0 * quad * dt * dt * (i + 0.5)
        dev_t[i + 1] = dev_t[i] + step_t[i] - rigid
        dev_f[i + 1] = dev_f[i] + step_f[i] - rigid
        w_in[i + 1] = w_in[i] * decay if (k + i + 1) % n == 0 else w_in[i]
    # U's range over the jump: one round trip's, widened by its drift over the trips (the
    # modes' net displacement over a round trip, 0 but for rounding)
    max_trips = (k_end - k) // (2 * n)
    per_t, per_f = dev_t[2 * n], dev_f[2 * n]
    lo_u = u0_t - _extreme(dev_t, -1.0) - abs(per_t) * (max_trips + 1)
    hi_u = u0_f + _extreme(dev_f, 1.0) + abs(per_f) * (max_trips + 1)
    dd = decay * decay                      # a round trip: two transits
    lin_t = lin_f = vbar
    horn = not math.isinf(ep_top[E_HORN])
    amp, w = ep_top[E_HAMP], ep_top[E_HW]
    bm, ba = ep_top[E_BODY_M], ep_top[E_BODY_A]
    # the block's speed against the face, bounded: its within-step margin
    margin_h = (abs(v0) + abs(st_top[S_BODY_V]) + amp * w) * dt
    t = k * dt
    jumps = 0
    fail = -1       # the first step (counted from k, 1-based) whose end is not clear
    ab = ep_top[E_BODY_A] if bm > 0.0 else 0.0
    pw = 1.0                    # dd^jumps
    while jumps < max_trips:
        # first the whole round trip at once: each gap's lower bound (the periodic parts at
        # their extremes, the faces' band) is a quadratic in x, smallest at an end or vertex;
        # w U with w in [pw dd, pw] and U in its range is bounded at a corner
        xa, xb = 2 * n * jumps * dt, 2 * n * (jumps + 1) * dt
        lo_t = -u0_t + (pw * lo_u if lo_u < 0.0 else pw * dd * lo_u)
        hi_f = -u0_f + (pw * hi_u if hi_u > 0.0 else pw * dd * hi_u)
        land = _quad_min(quad - 0.5 * g, lin_t - v0, st_top[S_W] + lo_t - margin_t - x0, xa, xb)
        rock = _quad_min(-quad, -lin_f, floor - st_foot[S_W] - hi_f - margin_f, xa, xb)
        face = math.inf
        if horn:
            face = _quad_min(0.5 * (g - ab), v0 - st_top[S_BODY_V],
                             x0 - ep_top[E_HORN] - st_top[S_BODY_X] - amp, xa, xb) \
                - margin_h - (abs(g) + abs(ab)) * xb * dt
        if land > tol and rock > tol and face > tol:
            pw *= dd
            jumps += 1
            continue
        for i in range(2 * n):
            x = (2 * n * jumps + i + 1) * dt
            bx = x0 + v0 * x + 0.5 * g * x * x
            trend = (lin_t + quad * x) * x
            nxt = (i + 1) % (2 * n)         # the rows repeat each round trip (but for f0)
            mt = max(sp_t[i], sp_t[nxt])
            mf = max(sp_f[i], sp_f[nxt])
            # at the step's end, before and after a transit's damping there
            ut = u0_t + jumps * per_t + dev_t[i + 1]
            uf = u0_f + jumps * per_f + dev_f[i + 1]
            wa, wb = pw * w_in[i], pw * w_in[i + 1]
            top_w = st_top[S_W] + trend - u0_t + min(wa * ut, wb * ut)
            if top_w - mt - bx <= tol:
                fail = 2 * n * jumps + i + 1
                break
            foot_w = st_foot[S_W] + (lin_f + quad * x) * x - u0_f + max(wa * uf, wb * uf)
            if floor - (foot_w + mf) <= tol:
                fail = 2 * n * jumps + i + 1
                break
            if horn:
                body = (st_top[S_BODY_X] + st_top[S_BODY_V] * x + 0.5 * ba * x * x
                        if bm > 0.0 else 0.0)
                slack = margin_h + (abs(g) + abs(ba)) * x * dt + tol
                # clear of the face's whole band (no cosine needed), or of the face itself
                if bx - (ep_top[E_HORN] + body + amp) <= slack:
                    face = ep_top[E_HORN] + body - amp * math.cos(w * (t + x) + ep_top[E_HPH])
                    if bx - face <= slack:
                        fail = 2 * n * jumps + i + 1
                        break
        if fail > 0:
            break
        pw *= dd
        jumps += 1
    # the steps jumped: whole round trips, or up to the step in which an event could happen
    # (stepped next)
    shift = fail - 1 if fail > 0 else 2 * n * jumps
    if shift < 1:
        return 0
    e_before = rod_energy(down, up, k, n, z, dt) if decay < 1.0 else 0.0
    # the transits begun in the jump (their damping taken): L(shift - 1)
    lumps = (k + shift - 1) // n - k // n
    big_w = decay ** lumps
    # the rows k + shift - n .. k + shift - 1 from the rows k - n .. k - 1 (:func:`_moved`),
    # their deviation from the quasi-static state's (sent at t: the top's (f0 + Z v(t)) / 2,
    # the foot's -Z v(t) / 2) damped by big_w
    for i in range(m):
        for j in range(W_SIZE):
            old_d[i, j], old_u[i, j] = down[i, j], up[i, j]
    for o in range(shift, shift + n):
        dst = (k - n + o) % m
        _moved(old_d, old_u, k, n, o, f0, True, down[dst])
        _moved(old_d, old_u, k, n, o, f0, False, up[dst])
        if big_w < 1.0:
            for w_row, is_down in ((down[dst], True), (up[dst], False)):
                n_seg = int(w_row[W_N])
                for j in range(n_seg):
                    for c_i, s_loc in ((2 + 3 * j, w_row[1 + 3 * j]),
                                       (3 + 3 * j, w_row[1 + 3 * (j + 1)] if j + 1 < n_seg
                                        else dt)):
                        vq = vbar + 2.0 * quad * ((o - n) * dt + s_loc)
                        ref = 0.5 * (f0 + z * vq) if is_down else -0.5 * z * vq
                        w_row[c_i] = ref + big_w * (w_row[c_i] - ref)
    # the ends' velocities at the last jumped step's end: what arrived then (sent tau before,
    # damped by w_(shift - 1) = big_w)
    x = shift * dt
    v_sent = vbar + 2.0 * quad * (x - n * dt)
    _moved(old_d, old_u, k, n, shift - 1, f0, False, last)
    a_end = last[3 + 3 * (int(last[W_N]) - 1)]
    a_end = -0.5 * z * v_sent + big_w * (a_end + 0.5 * z * v_sent)
    _moved(old_d, old_u, k, n, shift - 1, f0, True, last)
    d_end = last[3 + 3 * (int(last[W_N]) - 1)]
    d_end = 0.5 * (f0 + z * v_sent) + big_w * (d_end - 0.5 * (f0 + z * v_sent))
    q_trips, r_steps = divmod(shift - 1, 2 * n)
    r_steps += 1
    ut = u0_t + q_trips * per_t + dev_t[r_steps]
    uf = u0_f + q_trips * per_f + dev_f[r_steps]
    moved_t = (lin_t + quad * x) * x - u0_t + big_w * ut
    st_top[S_W] += moved_t
    st_foot[S_W] += (lin_f + quad * x) * x - u0_f + big_w * uf
    if decay < 1.0:
        cx[X_LUMPS] += lumps
    st_top[S_VEL] = _free_end(False, f0, z, a_end)[1]
    st_foot[S_VEL] = _free_end(True, f0, z, d_end)[1]
    if decay < 1.0:
        # what the damping took: the top force's work less what the rod gained
        cx[X_DAMPED] += f0 * moved_t - (rod_energy(down, up, k + shift, n, z, dt) - e_before)
    t = k * dt
    if ep_top[E_BODY_M] > 0.0:
        b_end, v_end = _body(ep_top, st_top, x, t + x)
        st_top[S_BODY_X], st_top[S_BODY_V] = b_end, v_end
    st_top[S_MASS_X] = x0 + v0 * x + 0.5 * g * x * x
    st_top[S_MASS_V] = v0 + g * x
    return shift


@njit(nrt=False)
def _moved(old_d, old_u, k, n, o, f0, is_down, out):
    """The row sent at step ``k - n + o`` of a free flight (both ends free from step ``k - n``
    on), into ``out``, from the rows ``k - n .. k - 1`` (``old_d``, ``old_u``): the free top
    sends ``f0`` less what arrives, the free foot what arrives negated, so
    ``down[j + 2n] = down[j] + f0`` and ``up[j + 2n] = up[j] - f0``."""
    m = n + 1
    q, p = divmod(o, 2 * n)
    if p < n:
        src = old_d[(k - n + p) % m] if is_down else old_u[(k - n + p) % m]
        sign, base = 1.0, 0.0
    else:       # sent meanwhile by the other end: f0 - up (the top), -down (the foot)
        src = old_u[(k - 2 * n + p) % m] if is_down else old_d[(k - 2 * n + p) % m]
        sign, base = -1.0, (f0 if is_down else 0.0)
    shift = q * f0 if is_down else -q * f0
    for j in range(src.shape[0]):
        out[j] = src[j]
    for j in range(int(src[W_N])):
        out[2 + 3 * j] = base + sign * src[2 + 3 * j] + shift
        out[3 + 3 * j] = base + sign * src[3 + 3 * j] + shift


@njit(nrt=False)
def _step_ends(ep_top, ep_foot, st_top, st_foot, down, up, z, dt, n, k, q, q0, acc, cx, events,
               n_ev, dep_top, dep_foot):
    """Step ``k`` of both ends (the top, then the foot, each on what arrives from the other),
    their sent waves stored as step ``k``'s records: ``(code, n_ev)``.  ``events`` has room
    for ``2 STEP_EVENTS`` more rows.  Compiled without reference counting, as everything a
    step calls: the kernel's loop allocates nothing per step."""
    m = n + 1
    t = k * dt
    arrive = (k - n) % m
    cx[X_EVENT_CAP] = n_ev + STEP_EVENTS
    code, n_ev = _end_step(WHERE_TOP, ep_top, st_top, z, up[arrive], t, dt, q, q0, acc, cx,
                           events, n_ev, 1, dep_top)
    if code != LAT_OK:
        return code, n_ev
    n_top = n_ev
    cx[X_EVENT_CAP] = n_ev + STEP_EVENTS
    code, n_ev = _end_step(WHERE_FOOT, ep_foot, st_foot, z, down[arrive], t, dt, q, q0, acc,
                           cx, events, n_ev, 1, dep_foot)
    for i in range(n_top, n_ev):    # the top's state at a foot event: at the step's end
        events[i, V_TOP_W], events[i, V_TOP_VEL] = st_top[S_W], st_top[S_VEL]
        events[i, V_TOP_MASS_V] = st_top[S_MASS_V]
        events[i, V_TOP_MASS_X] = st_top[S_MASS_X]
        events[i, V_BODY_X], events[i, V_BODY_V] = st_top[S_BODY_X], st_top[S_BODY_V]
    if code != LAT_OK:
        return code, n_ev
    row = k % m
    for j in range(W_SIZE):
        down[row, j], up[row, j] = dep_top[j], dep_foot[j]
    return code, n_ev


@njit(nrt=False)
def _advance(ep_top, ep_foot, st_top, st_foot, down, up, z, dt, n, k0, k_end, cx, events, n_ev,
             samples, n_smp, budget, q, q0, acc, saved, dep_top, dep_foot, still, work, last,
             old_d, old_u):
    """The lattice's loop: steps ``k0 .. k_end - 1`` (``n`` cells, step ``dt``), at most about
    ``budget`` of them, until the end, the budget, a stop (``cx[X_STATUS]``, :data:`rod.MESSAGES`
    codes) or ``events`` or ``samples`` needing room (:func:`run` makes it and calls again):
    ``(k, n_ev, n_smp, done)``.  Compiled without reference counting: its state between calls
    is in ``cx`` (the quiet and jump checks' countdowns, the quiet phase), the rest is scratch
    space (:func:`run`'s), so that a call resumed where the last returned goes on as one."""
    every = int(cx[X_SAMPLE_EVERY])
    k = k0
    done = 0
    decay = cx[X_DECAY]
    while k < k_end and done < budget:
        if n_ev + 2 * STEP_EVENTS > events.shape[0] or n_smp + 2 > samples.shape[0]:
            break                               # room first (the caller makes it)
        if (cx[X_IN_QUIET] == 0.0 and decay < 1.0 and k % n == 0 and cx[X_LUMPED] != k
                and st_foot[S_PHASE] == PH_FREE
                and (st_top[S_PHASE] == PH_FREE or st_top[S_PHASE] == PH_ON_HORN)):
            # the material damping, once a transit, while both ends are free (:func:`_deviation`),
            # the ends moved with it, unless that would put the top on the block or the foot
            # on the rock (then left out: a lumped move is not a motion the events can follow);
            # the top force's work on the top's move is the damping's too
            i_f, i_g = sent_integrals(down, up, k, n, dt)
            zv = (i_f - i_g) / (n * dt)
            _, u_top, u_foot, _ = _deviation(down, up, k, n, z, dt, ep_top[E_F0], 0.0, zv, 1.0)
            d_top, d_foot = (decay - 1.0) * u_top, (decay - 1.0) * u_foot
            gap_foot = st_foot[S_SURFACE] + st_foot[S_DR] - st_foot[S_W] - d_foot
            if ep_foot[E_DAMP] > 0.0 and st_foot[S_RELAX_N] != 0.0:
                gap_foot += (st_foot[S_RELAX_N] / ep_foot[E_K2]) * math.exp(
                    -(ep_foot[E_K2] / ep_foot[E_DAMP]) * (k * dt - st_foot[S_RELAX_T]))
            tiny = cx[X_TINY_W]
            if st_top[S_W] + d_top - st_top[S_MASS_X] > tiny and gap_foot > tiny:
                lost = _deviation(down, up, k, n, z, dt, ep_top[E_F0], 0.0, zv, decay)[3]
                st_top[S_W] += d_top
                st_foot[S_W] += d_foot
                cx[X_DAMPED] += lost + ep_top[E_F0] * d_top
                cx[X_LUMPS] += 1.0
            else:
                cx[X_SKIPPED] += 1.0
            cx[X_LUMPED] = k
        if (cx[X_IN_QUIET] == 0.0 and cx[X_QUIET] > 0.0 and cx[X_CHECK] <= 0
                and st_foot[S_PHASE] == PH_K2 and st_top[S_PHASE] != PH_PINCHED):
            cx[X_CHECK] = n
            # the static load: the top's force, and the block's weight when it rests on it
            on_top = st_top[S_PHASE] == PH_CONTACT
            half = 0.5 * (ep_top[E_F0] + (ep_top[E_MASS] * ep_top[E_GRAV] if on_top else 0.0))
            if (_quiet(down, up, half) <= cx[X_QUIET]
                    and max(abs(st_top[S_VEL]), abs(st_top[S_MASS_V]) if on_top else 0.0)
                    * z <= cx[X_QUIET]):
                cx[X_QUIET_REMOVED] += _snap(ep_top, ep_foot, st_top, st_foot, down, up, k, n,
                                             z, dt, half, cx)
                cx[X_QUIETS] += 1.0
                cx[X_IN_QUIET], cx[X_QUIET_HALF] = 2.0 if on_top else 1.0, half
        if cx[X_IN_QUIET] > 0.0:
            # the block and the body alone, a transit at a time, the rod static, until the
            # block comes back to the top (the lattice takes that transit)
            on_top = cx[X_IN_QUIET] == 2.0
            half = cx[X_QUIET_HALF]
            while k < k_end and done < budget:
                if (n_ev + 2 * STEP_EVENTS > events.shape[0]
                        or n_smp + 2 > samples.shape[0]):
                    return k, n_ev, n_smp, done     # room first (the caller makes it)
                mk = min(n, k_end - k)
                if every > 0 and k * dt < cx[X_SAMPLE_UNTIL]:
                    mk = min(mk, every - k % every)
                t = k * dt
                for j in range(saved.shape[0]):
                    saved[j] = st_top[j]
                last_horn, free_horn = cx[X_LAST_HORN], cx[X_FREE_HORN]
                dips, root_evals = cx[X_DIPS], cx[X_ROOT_EVALS]
                n_before = n_ev
                cx[X_EVENT_CAP] = n_ev + STEP_EVENTS
                still[W_N], still[1], still[2], still[3] = 1.0, 0.0, half, half
                code, n_ev = _end_step(WHERE_TOP, ep_top, st_top, z, still, t, mk * dt, q, q0,
                                       acc, cx, events, n_ev, 16, dep_top)
                # the block reaching the top (landing, or pinched by the face it rides):
                # back to the transit's start, which the lattice takes
                if code != LAT_OK or (st_top[S_PHASE] == PH_CONTACT) != on_top or (
                        on_top and n_ev > n_before) or st_top[S_PHASE] == PH_PINCHED:
                    for j in range(saved.shape[0]):
                        st_top[j] = saved[j]
                    cx[X_LAST_HORN], cx[X_FREE_HORN] = last_horn, free_horn
                    cx[X_DIPS], cx[X_ROOT_EVALS] = dips, root_evals
                    n_ev = n_before
                    cx[X_CHECK] = mk
                    cx[X_IN_QUIET] = 0.0
                    break
                k += mk
                done += 1
                cx[X_QUIET_STEPS] += mk
                cx[X_IMPULSE] += 2.0 * half * mk * dt     # the rock holds the static load
                if every > 0 and k * dt <= cx[X_SAMPLE_UNTIL] and k % every == 0:
                    n_smp = _sample(samples, n_smp, k * dt, st_top, st_foot)
            if k >= k_end or done >= budget:
                break
        if (cx[X_JUMP] > 0.0 and cx[X_CHECK_JUMP] <= 0 and st_top[S_PHASE] == PH_FREE
                and st_foot[S_PHASE] == PH_FREE and k * dt >= cx[X_SAMPLE_UNTIL]):
            cx[X_CHECK_JUMP] = n // 4
            cx[X_ATTEMPTS] += 1.0
            jumped = _flight_jump(ep_top, ep_foot, st_top, st_foot, down, up, k, n, z, dt,
                                  k_end, cx, work, old_d, old_u, last)
            if jumped > 0:
                k += jumped
                done += 1
                cx[X_JUMPED] += jumped
                continue
        cx[X_CHECK_JUMP] -= 1
        cx[X_CHECK] -= 1
        code, n_ev = _step_ends(ep_top, ep_foot, st_top, st_foot, down, up, z, dt, n, k, q, q0,
                                acc, cx, events, n_ev, dep_top, dep_foot)
        if code != LAT_OK:
            cx[X_STATUS] = code
            return k, n_ev, n_smp, done
        k += 1
        done += 1
        cx[X_STEPS] += 1.0
        if st_foot[S_PHASE] != PH_FREE:     # where the stepped steps go
            cx[X_ON_ROCK] += 1.0
        if st_top[S_PHASE] == PH_CONTACT or st_top[S_PHASE] == PH_PINCHED:
            cx[X_ON_TOP] += 1.0
        elif st_top[S_PHASE] == PH_ON_HORN:
            cx[X_ON_HORN] += 1.0
        if every > 0 and k * dt <= cx[X_SAMPLE_UNTIL] and k % every == 0:
            n_smp = _sample(samples, n_smp, k * dt, st_top, st_foot)
    return k, n_ev, n_smp, done


@njit
def run(ep_top, ep_foot, st_top, st_foot, down, up, z, dt, n, k0, k_end, cx, events, n_ev,
        samples, n_smp, budget):
    """Steps ``k0 .. k_end - 1`` of the lattice (``n`` cells, step ``dt``), at most about
    ``budget`` of them: returns ``(k, events, n_ev, samples, n_smp)``; ``cx[X_STATUS]`` is set
    when the run stops (:data:`rod.MESSAGES` codes).  The loop is :func:`_advance`'s; here its
    scratch space is allocated, and room made in ``events`` and ``samples`` when it asks."""
    q, q0, acc = np.zeros(Q_SIZE), np.zeros(Q_SIZE), np.zeros(A_SIZE)
    saved = np.zeros(st_top.shape[0])
    dep_top, dep_foot, still = np.zeros(W_SIZE), np.zeros(W_SIZE), np.zeros(W_SIZE)
    work, last = np.zeros((7, 2 * n + 1)), np.zeros(W_SIZE)   # the jump's scratch space
    old_d, old_u = np.zeros_like(down), np.zeros_like(up)
    k = k0
    done = 0
    while True:
        events = _reserve(events, n_ev + 2 * STEP_EVENTS)
        samples = _reserve(samples, n_smp + 2)
        k, n_ev, n_smp, did = _advance(ep_top, ep_foot, st_top, st_foot, down, up, z, dt, n, k,
                                       k_end, cx, events, n_ev, samples, n_smp, budget - done,
                                       q, q0, acc, saved, dep_top, dep_foot, still, work, last,
                                       old_d, old_u)
        done += did
        if cx[X_STATUS] != 0.0 or k >= k_end or done >= budget:
            return k, events, n_ev, samples, n_smp


# ---------------------------------------------------------------------------------------------
# The driver

STEP_MAX = 2.5e-6
"""The default resolution's largest step (s): :func:`default_cells`."""


def default_cells(transit_time: float) -> int:
    """The lattice's default cells for a stem of ``transit_time`` (s): the fewest whose step
    is at most :data:`STEP_MAX`, and at least 8.  What sets the accuracy is the step against
    the ends' time constants (the block on the top ``m / Z``, the foot on granite
    ``(Z + c) / k2``, both about 4 us on the prototype), not the cells: the prototype's 100 mm
    stem at 8 cells (2.48 us) has its drill rates those of 64 cells, a 160 mm stem at 8
    (3.96 us) rates 4.5 % high on granite and at 13 (2.44 us) not (docs/model.md 5.7.4)."""
    return min(4096, max(8, math.ceil(transit_time / STEP_MAX)))


CHUNK = 200_000
"""Steps per call of the kernel: the driver checks the wall time and reports progress
between calls."""


def solve(p: R.RodParams, cells: int = 32, quiet: float = 1e-6, marks=(),
          progress=None, free_steps: bool = True) -> R.RodResult:
    """The run of ``p`` (the rod solver's parameters: its rod, ends and limits) on the lattice
    of ``cells`` cells (``dt = tau / cells``), the quiet rod jumped when its waves are within
    ``quiet`` times the force scale of the static state (0: never).

    Returns a :class:`rod.RodResult` (no pieces; the ledger at the start, at each of ``marks``
    (s) and at the end, with ``quiet_removed``, the energy the quiet jumps took out, in its
    balance, ``rod_momentum`` (N s, down), ``rod_vibration_energy``, the energy of the waves'
    deviation from the quasi-static state (J, :func:`vibration_energy`), ``rod_length``, the
    foot's position less the top's plus the rod's compression ``int N dx / EA`` (m: its
    unstrained length, a constant but for rounding), ``rod_damping``, what the material
    damping took (J, :func:`_deviation`); counters ``steps``, ``quiet_steps``, ``quiets``,
    ``damping_lumps``).  Ends: a ``mass`` top in direct contact (or its block in flight, a vibrating
    horn and a free body), a ``rock`` foot.
    ``p.jump``: the free flights of stem and block are jumped (:func:`_flight_jump`; only
    past ``p.sample_until``); counter ``jumped_steps``.  ``free_steps``: a free end's step is
    taken in one piece where bounds show it meets nothing (:func:`_free_step`); counter
    ``free_steps`` (end-steps so taken).
    ``p.kernel = "python"`` runs the same functions uncompiled."""
    rod, top, foot = p.rod, p.top, p.foot
    if top.kind != "mass" or not math.isinf(top.contact_stiffness) or top.history:
        raise ValueError("lattice: a mass top in direct contact (contact_stiffness inf)")
    if foot.kind != "rock":
        raise ValueError(f"lattice: a rock foot, not {foot.kind!r}")
    if not (int(cells) == cells and cells >= 2):
        raise ValueError(f"lattice: cells must be an integer >= 2, got {cells!r}")
    if not (quiet >= 0.0 and math.isfinite(quiet)):
        raise ValueError(f"lattice: quiet must be finite and >= 0, got {quiet!r}")
    cells = int(cells)
    kern = R._kernel(run, p.kernel)
    energy = R._kernel(rod_energy, p.kernel)
    integrals = R._kernel(sent_integrals, p.kernel)
    vibration = R._kernel(vibration_energy, p.kernel)
    z, tau = rod.impedance, rod.transit_time
    dt = tau / cells
    fall = 2 * abs(top.gravity) * (top.gap + (top.horn_gap if math.isfinite(top.horn_gap)
                                              else 0.0))
    horn_speed = 2 * math.pi * top.horn_amplitude * top.horn_frequency
    scale = max(z * (math.sqrt(top.velocity ** 2 + fall) + horn_speed), abs(top.force),
                z * abs(p.rod_velocity), abs(p.preload), 1e-300)
    cx = np.zeros(X_SIZE)
    cx[X_TINY_F], cx[X_TINY_W] = 1e-13 * scale, 1e-13 * scale * tau / z
    cx[X_SPLIT] = 1e-9 * scale      # a jump of the sent wave below it is no split
    cx[X_QUIET] = quiet * scale
    cx[X_PRELOAD] = p.preload
    cx[X_JUMP] = 1.0 if p.jump else 0.0
    cx[X_FREE_FAST] = 1.0 if free_steps else 0.0
    cx[X_DECAY] = math.exp(-rod.damping_rate * tau)
    cx[X_LUMPED] = -1.0
    cx[X_LAST_HORN] = cx[X_FREE_HORN] = -math.inf      # no impact on the face yet
    # samples at step ends, every `every` steps (every step when sample_dt is below a step)
    every = max(1, int(round(p.sample_dt / dt))) if p.sample_dt > 0 else 0
    cx[X_SAMPLE_EVERY] = every
    cx[X_SAMPLE_UNTIL] = p.sample_until
    ep_top, ep_foot = R._end_params(top, None), R._end_params(None, foot)
    top_st, foot_st = np.zeros(R.S_SIZE), np.zeros(R.S_SIZE)
    top_st[R.S_PHASE], top_st[R.S_MASS_V] = R.PH_CONTACT, top.velocity
    if top.gap > 0.0:
        top_st[R.S_PHASE], top_st[R.S_MASS_X] = R.PH_FREE, -top.gap
    foot_st[R.S_PHASE] = R.PH_K1 if foot.threshold == 0.0 else R.PH_K2
    down, up = np.zeros((cells + 1, W_SIZE)), np.zeros((cells + 1, W_SIZE))
    down[:, W_N], up[:, W_N] = 1.0, 1.0
    down[:, 2:4] = 0.5 * (p.preload + z * p.rod_velocity)
    up[:, 2:4] = 0.5 * (p.preload - z * p.rod_velocity)
    if p.preload != 0.0:
        R._preload(p, foot_st)
    events = np.zeros((64, R.V_SIZE))
    samples = np.zeros((64 if every else 1, SAMPLE_COLUMNS))
    n_ev = n_smp = 0
    k_end = int(math.ceil(p.duration / dt - 1e-9))
    stops = sorted({min(k_end, max(0, int(round(t / dt)))) for t in marks} | {k_end})
    t_win, ledger = [], {k: [] for k in ("rod_energy", "rod_momentum", "rod_vibration_energy",
                                         "rod_length",
                                         "mass_energy", "foot_elastic_energy",
                                         "foot_work", "dissipation", "radiated", "horn_work",
                                         "horn_loss", "quiet_removed", "rod_damping",
                                         "total_energy")}

    def record(k):
        rod_e = float(energy(down, up, k, cells, z, dt))
        i_f, i_g = integrals(down, up, k, cells, dt)
        vib = float(vibration(down, up, k, cells, z, dt, top.force + top_st[R.S_N],
                              foot_st[R.S_N]))
        mass_e = (0.5 * top.mass * top_st[R.S_MASS_V] ** 2 - top.mass * top.gravity
                  * top_st[R.S_MASS_X] + top_st[R.S_HORN_LOSS] - top_st[R.S_HORN_WORK]
                  - top.force * top_st[R.S_W]
                  + 0.5 * top.body_mass * top_st[R.S_BODY_V] ** 2
                  - top.body_mass * top.body_acceleration * top_st[R.S_BODY_X])
        elastic = R._foot_elastic_energy(foot, foot_st)
        diss = R._dissipation(foot, foot_st)
        rad = float(foot_st[R.S_RADIATED])
        t_win.append(k * dt)
        length = float(foot_st[R.S_W] - top_st[R.S_W]) + (i_f + i_g) / z
        for key, val in (("rod_energy", rod_e), ("rod_momentum", i_f - i_g),
                         ("rod_vibration_energy", vib), ("rod_length", length),
                         ("mass_energy", mass_e),
                         ("foot_elastic_energy", elastic), ("foot_work", elastic + diss + rad),
                         ("dissipation", diss), ("radiated", rad),
                         ("horn_work", float(top_st[R.S_HORN_WORK])),
                         ("horn_loss", float(top_st[R.S_HORN_LOSS])),
                         ("quiet_removed", float(cx[X_QUIET_REMOVED])),
                         ("rod_damping", float(cx[X_DAMPED])),
                         ("total_energy", rod_e + mass_e + elastic + diss + rad
                          + float(cx[X_QUIET_REMOVED]) + float(cx[X_DAMPED]))):
            ledger[key].append(val)

    record(0)
    wall0 = time.perf_counter()
    wall_note = wall0
    status, k = 0, 0
    for stop in stops:
        while k < stop:
            k, events, n_ev, samples, n_smp = kern(ep_top, ep_foot, top_st, foot_st, down, up,
                                                   z, dt, cells, k, stop, cx, events, n_ev,
                                                   samples, n_smp, CHUNK)
            if cx[X_STATUS] != 0:
                status = int(cx[X_STATUS])
                break
            status = R.limit_reached(n_ev, p, wall0)
            if status:
                break
            now = time.perf_counter()
            if progress is not None and now - wall_note > 0.2:
                progress(k * dt, n_ev)
                wall_note = now
        record(k)
        if status:
            break
    ev = events[:n_ev]
    ev = ev[np.argsort(ev[:, R.V_T], kind="stable")]
    smp = samples[:n_smp]
    sample_dict = ({"t": smp[:, 0], "top_w": smp[:, 1], "mass_X": smp[:, 2],
                    "foot_N": smp[:, 3], "top_N": smp[:, 4], "body_x": smp[:, 5]}
                   if every else {})
    empty = R.EndPieces(np.zeros((0, 2)), (), 0, p.kernel)
    counters = dict(pieces=0, merged=0, advance=float(foot_st[R.S_ADVANCE]),
                    foot_impulse=float(cx[X_IMPULSE]), steps=int(cx[X_STEPS]),
                    quiet_steps=int(cx[X_QUIET_STEPS]), quiets=int(cx[X_QUIETS]),
                    jumped_steps=int(cx[X_JUMPED]), steps_on_rock=int(cx[X_ON_ROCK]),
                    steps_on_top=int(cx[X_ON_TOP]), steps_on_horn=int(cx[X_ON_HORN]),
                    jump_attempts=int(cx[X_ATTEMPTS]), dips=int(cx[X_DIPS]),
                    damping_lumps=int(cx[X_LUMPS]), damping_skipped=int(cx[X_SKIPPED]),
                    split_overflows=int(cx[X_OVERFLOW]), root_evals=int(cx[X_ROOT_EVALS]),
                    windows=int(k // cells), cells=cells, dt=dt,
                    free_steps=int(cx[X_FREE_STEPS]))
    return R.RodResult(
        status=status, message=R.MESSAGES[status], params=p,
        event_t=ev[:, R.V_T].copy(),
        event_where=np.array(("top", "foot"), dtype=object)[ev[:, R.V_WHERE].astype(np.intp)],
        event_kind=np.array(R.EVENT_NAMES, dtype=object)[ev[:, R.V_KIND].astype(np.intp)],
        event_value=ev[:, R.V_VALUE].copy(), event_rows=ev,
        t_win=np.array(t_win), ledger={kk: np.array(v) for kk, v in ledger.items()},
        top_pieces=empty, foot_pieces=empty, samples=sample_dict, counters=counters)
