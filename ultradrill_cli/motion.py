"""Closed-form motions and the certified first-root search of the event solver.

``docs/model.md`` 2.3-2.4, (M12), (M13).  Between events every body moves in closed form (a
quadratic under gravity and the spring force, the horn's cosine, harmonic motion on the rock's
spring), so every body position, every gap between two bodies and every contact force is a *motion*

    q(tau) = c0 + c1 tau + c2 tau^2 + sum_i A_i e^(-D_i tau) cos(W_i tau + P_i),   tau >= 0 (s),

stored as one row of a float64 work matrix: ``[c0, c1, c2, n, A_0, W_0, P_0, D_0, A_1, ...]``
with up to ``MAXS`` terms (terms of one frequency and one decay rate are merged into one).  A
term with ``D = 0`` is a plain sinusoid; ``D > 0`` a damped one (the oscillator horn,
docs/model.md 5.1, (M38)), ``W = 0`` a pure exponential.  Every operation on a ``D = 0`` term
is the undamped formula itself, so rows without decay behave bit for bit as they did before
decays existed.  The range of each term over an interval is enclosed (exactly for ``D = 0``;
for ``D > 0`` the cosine's exact range times the envelope's, ``e^(-D tau)`` being monotone), so
their sum encloses q: an interval whose lower bound is positive
holds no root, and one whose slope enclosure has one sign holds at most one, which a bracketed
Brent iteration refines.  Processing intervals left to right finds the *first* root; right
after an event, where a gap is zero, a Taylor bound with the sup of the fifth derivative
certifies a first root-free step.  No time step is used anywhere.

All functions are compiled with numba when it is installed (:mod:`ultradrill_cli.jit`).
"""

from __future__ import annotations

import cmath
import math

import numpy as np

from . import roots
from .jit import njit

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi

MAXS = 8
"""Most sinusoid terms in one motion row."""
TW = 4
"""Numbers per term: amplitude A, angular frequency W, phase P, decay rate D."""
NCOL = 4 + TW * MAXS

TAYLOR_ORDER = 5
REL_ZERO = 1e-9
"""A Taylor coefficient below this fraction of the sum of its terms' magnitudes is zero."""
ABS_ZERO_POS = 1e-13
"""A gap below this (m) at the start of a step is a contact."""
GRAZE_DEPTH = 1e-18
"""Contacts shallower than this (m) are not resolved: it keeps the search finite on gaps that
stay identically zero (a body at rest in equilibrium) and is far below any physical length."""
RELEASE_DT = 1e-12
"""Bound on the error of a release instant (s), far above the root tolerance: what it can leave
of the orders that vanish at a release by construction counts as zero."""
XTOL = 1e-15
"""Absolute part of the root tolerance in the step's own time tau (s)."""
RTOL = 4.0 * 2.220446049250313e-16
"""Relative part of the root tolerance (4 ulp of tau)."""
STACK = 512

brent_root_step = njit(roots.brent_root_step)
"""Brent's root iteration, compiled for :func:`brent`."""


# ---------------------------------------------------------------------------- building rows
@njit
def mset(M, r, c0, c1, c2):
    """Row r = c0 + c1 tau + c2 tau^2."""
    M[r, 0] = c0
    M[r, 1] = c1
    M[r, 2] = c2
    M[r, 3] = 0.0


@njit
def madd_term(M, r, a, w, p, d):
    """Row r += a e^(-d tau) cos(w tau + p); merged into a term of the same frequency and decay
    rate if there is one."""
    n = int(M[r, 3])
    for i in range(n):
        j = 4 + TW * i
        if M[r, j + 1] == w and M[r, j + 3] == d:
            re = M[r, j] * math.cos(M[r, j + 2]) + a * math.cos(p)
            im = M[r, j] * math.sin(M[r, j + 2]) + a * math.sin(p)
            M[r, j] = math.hypot(re, im)
            M[r, j + 2] = math.atan2(im, re)
            return
    j = 4 + TW * n
    M[r, j] = a
    M[r, j + 1] = w
    M[r, j + 2] = p
    M[r, j + 3] = d
    M[r, 3] = n + 1


@njit
def madd_sin(M, r, a, w, p):
    """Row r += a cos(w tau + p) (an undamped term)."""
    madd_term(M, r, a, w, p, 0.0)


@njit
def mcopy(M, src, dst):
    if src != dst:
        n = int(M[src, 3])
        for j in range(4 + TW * n):
            M[dst, j] = M[src, j]


@njit
def mharmonic(M, r, center, q0, v0, omega):
    """Row r: the motion of q'' = -omega^2 (q - center) from q(0) = q0, q'(0) = v0."""
    a = q0 - center
    b = v0 / omega
    mset(M, r, center, 0.0, 0.0)
    madd_sin(M, r, math.hypot(a, b), omega, math.atan2(-b, a))


@njit
def mdamped(M, r, center, q0, v0, omega0, decay):
    """Row r: the motion of q'' + 2 decay q' + omega0^2 (q - center) = 0 from q(0) = q0,
    q'(0) = v0 (decay >= 0).  Under-damped: one damped cosine; over-damped: two exponentials.
    False (row left as the constant ``center``) at critical damping, whose t e^(-D t) a row
    cannot hold."""
    mset(M, r, center, 0.0, 0.0)
    a = q0 - center
    disc = omega0 * omega0 - decay * decay
    if disc > 0.0:
        wd = math.sqrt(disc)
        b = (v0 + decay * a) / wd
        madd_term(M, r, math.hypot(a, b), wd, math.atan2(-b, a), decay)
        return True
    if disc == 0.0:
        return False
    s = math.sqrt(-disc)
    d1 = decay - s                      # the slow root (>= 0 for omega0 >= 0)
    d2 = decay + s
    # a = c1 + c2, v0 = -d1 c1 - d2 c2
    c2 = -(v0 + d1 * a) / (d2 - d1)
    c1 = a - c2
    madd_term(M, r, c1, 0.0, 0.0, d1)
    madd_term(M, r, c2, 0.0, 0.0, d2)
    return True


@njit
def mderiv(M, src, dst):
    """Row dst = d/dtau of row src (dst != src).  d/dtau [A e^(-D tau) cos(W tau + P)] =
    A R e^(-D tau) cos(W tau + P + phi), R = sqrt(D^2 + W^2), phi = atan2(W, -D) (pi / 2 for
    D = 0)."""
    M[dst, 0] = M[src, 1]
    M[dst, 1] = 2.0 * M[src, 2]
    M[dst, 2] = 0.0
    n = int(M[src, 3])
    M[dst, 3] = n
    for i in range(n):
        j = 4 + TW * i
        a, w, p, d = M[src, j], M[src, j + 1], M[src, j + 2], M[src, j + 3]
        if d == 0.0:
            M[dst, j] = a * w
            M[dst, j + 2] = p + HALF_PI
        else:
            M[dst, j] = a * math.hypot(d, w)
            M[dst, j + 2] = p + math.atan2(w, -d)
        M[dst, j + 1] = w
        M[dst, j + 3] = d


@njit
def msub(M, ra, rb, dst):
    """Row dst = row ra - row rb (dst distinct from both)."""
    M[dst, 0] = M[ra, 0] - M[rb, 0]
    M[dst, 1] = M[ra, 1] - M[rb, 1]
    M[dst, 2] = M[ra, 2] - M[rb, 2]
    M[dst, 3] = 0.0
    for i in range(int(M[ra, 3])):
        j = 4 + TW * i
        madd_term(M, dst, M[ra, j], M[ra, j + 1], M[ra, j + 2], M[ra, j + 3])
    for i in range(int(M[rb, 3])):
        j = 4 + TW * i
        madd_term(M, dst, -M[rb, j], M[rb, j + 1], M[rb, j + 2], M[rb, j + 3])


@njit
def mscaled(M, src, s, offset, dst):
    """Row dst = offset + s * row src (dst may be src)."""
    M[dst, 0] = offset + s * M[src, 0]
    M[dst, 1] = s * M[src, 1]
    M[dst, 2] = s * M[src, 2]
    n = int(M[src, 3])
    M[dst, 3] = n
    for i in range(n):
        j = 4 + TW * i
        M[dst, j] = s * M[src, j]
        M[dst, j + 1] = M[src, j + 1]
        M[dst, j + 2] = M[src, j + 2]
        M[dst, j + 3] = M[src, j + 3]


@njit
def maxpy(M, src, s, dst):
    """Row dst += s * row src (dst distinct from src)."""
    M[dst, 0] += s * M[src, 0]
    M[dst, 1] += s * M[src, 1]
    M[dst, 2] += s * M[src, 2]
    for i in range(int(M[src, 3])):
        j = 4 + TW * i
        madd_term(M, dst, s * M[src, j], M[src, j + 1], M[src, j + 2], M[src, j + 3])


# ---------------------------------------------------------------------------- evaluating rows
@njit
def meval(M, r, tau):
    """Value of row r at tau."""
    v = M[r, 0] + tau * (M[r, 1] + tau * M[r, 2])
    for i in range(int(M[r, 3])):
        j = 4 + TW * i
        d = M[r, j + 3]
        if d == 0.0:
            v += M[r, j] * math.cos(M[r, j + 1] * tau + M[r, j + 2])
        else:
            v += M[r, j] * math.exp(-d * tau) * math.cos(M[r, j + 1] * tau + M[r, j + 2])
    return v


@njit
def mintegral(M, r, tau):
    """Integral of row r over [0, tau]."""
    s = tau * (M[r, 0] + tau * (M[r, 1] / 2.0 + tau * M[r, 2] / 3.0))
    for i in range(int(M[r, 3])):
        j = 4 + TW * i
        a, w, p, d = M[r, j], M[r, j + 1], M[r, j + 2], M[r, j + 3]
        if d == 0.0:
            if w == 0.0:
                s += a * math.cos(p) * tau
            else:
                s += a / w * (math.sin(w * tau + p) - math.sin(p))
        else:
            # Re[A e^(iP) (e^((-D + iW) tau) - 1) / (-D + iW)], 1 / (-D + iW) = e^(-i phi) / R;
            # (1 - e^(-D tau)) by expm1 keeps the small-D tau limit exact
            rr = math.hypot(d, w)
            q = p - math.atan2(w, -d)
            cq = math.cos(q)
            s += a / rr * (math.exp(-d * tau) * (math.cos(w * tau + q) - cq)
                           + math.expm1(-d * tau) * cq)
    return s


@njit
def tk_exp_integral(k, lam, tau):
    """Integral of t^k e^(lam t) over [0, tau] (complex lam, k >= 0): by parts,
    ``I_k = (tau^k e^(lam tau) - k I_(k-1)) / lam``, or its power series where |lam tau| < 1/2
    (no cancellation)."""
    z = lam * tau
    if abs(z) < 0.5:
        total = 0.0 + 0.0j
        term = (tau ** (k + 1)) + 0.0j
        for n in range(60):
            total += term / (n + k + 1)
            term = term * z / (n + 1)
            if abs(term) <= 1e-18 * abs(total):
                break
        return total
    e = cmath.exp(z)
    acc = (e - 1.0) / lam
    tk = 1.0
    for j in range(1, k + 1):
        tk *= tau
        acc = (tk * e - j * acc) / lam
    return acc


@njit
def mint_prod(M, ra, rb, tau):
    """Integral of (row ra) x (row rb) over [0, tau], in closed form: polynomial x polynomial,
    polynomial x term (``Re A e^(iP) int t^k e^((-D + iW) t)``) and term x term (two terms of
    the sum and difference frequencies, decay D_a + D_b)."""
    s = 0.0
    tp = tau
    pa = (M[ra, 0], M[ra, 1], M[ra, 2])
    pb = (M[rb, 0], M[rb, 1], M[rb, 2])
    for i in range(3):
        for j in range(3):
            s += pa[i] * pb[j] * tau ** (i + j + 1) / (i + j + 1)
    for side in range(2):
        rp = ra if side == 1 else rb        # the polynomial's row
        rs = rb if side == 1 else ra        # the terms' row
        for t in range(int(M[rs, 3])):
            j = 4 + TW * t
            a, w, p, d = M[rs, j], M[rs, j + 1], M[rs, j + 2], M[rs, j + 3]
            lam = complex(-d, w)
            ph = complex(math.cos(p), math.sin(p))
            for i in range(3):
                c = M[rp, i]
                if c != 0.0:
                    s += c * a * (ph * tk_exp_integral(i, lam, tp)).real
    for t1 in range(int(M[ra, 3])):
        j1 = 4 + TW * t1
        a1, w1, p1, d1 = M[ra, j1], M[ra, j1 + 1], M[ra, j1 + 2], M[ra, j1 + 3]
        for t2 in range(int(M[rb, 3])):
            j2 = 4 + TW * t2
            a2, w2, p2, d2 = M[rb, j2], M[rb, j2 + 1], M[rb, j2 + 2], M[rb, j2 + 3]
            dd = -(d1 + d2)
            plus = cmath.exp(complex(0.0, p1 + p2)) * tk_exp_integral(0, complex(dd, w1 + w2), tp)
            minus = cmath.exp(complex(0.0, p1 - p2)) * tk_exp_integral(0, complex(dd, w1 - w2), tp)
            s += 0.5 * a1 * a2 * (plus.real + minus.real)
    return s


@njit
def cos_range(ta, tb):
    """Exact range of cos over [ta, tb]."""
    if tb - ta >= TWO_PI:
        return -1.0, 1.0
    ca = math.cos(ta)
    cb = math.cos(tb)
    if ca < cb:
        mn, mx = ca, cb
    else:
        mn, mx = cb, ca
    # a maximum of cos (a multiple of 2 pi) or a minimum (an odd multiple of pi) inside
    if math.floor(tb / TWO_PI) > math.floor(ta / TWO_PI):
        mx = 1.0
    if math.floor((tb - math.pi) / TWO_PI) > math.floor((ta - math.pi) / TWO_PI):
        mn = -1.0
    return mn, mx


@njit
def mbounds(M, r, lo, hi):
    """Enclosure (min, max) of row r over [lo, hi]: the exact range of each term, summed."""
    c0, c1, c2 = M[r, 0], M[r, 1], M[r, 2]
    qa = c0 + lo * (c1 + lo * c2)
    qb = c0 + hi * (c1 + hi * c2)
    if qa < qb:
        mn, mx = qa, qb
    else:
        mn, mx = qb, qa
    if c2 != 0.0:
        tv = -c1 / (2.0 * c2)
        if lo < tv < hi:
            qv = c0 + tv * (c1 + tv * c2)
            mn = min(mn, qv)
            mx = max(mx, qv)
    for i in range(int(M[r, 3])):
        j = 4 + TW * i
        a, w, p, d = M[r, j], M[r, j + 1], M[r, j + 2], M[r, j + 3]
        ca, cb = cos_range(w * lo + p, w * hi + p)
        if d != 0.0:
            # envelope e^(-d tau) in [e_lo, e_hi] (> 0): the product of the two ranges
            e_hi = math.exp(-d * lo)
            e_lo = math.exp(-d * hi)
            if e_lo > e_hi:                 # a growing term (d < 0, round-off of a mode)
                e_lo, e_hi = e_hi, e_lo
            ca = ca * e_hi if ca < 0.0 else ca * e_lo
            cb = cb * e_hi if cb > 0.0 else cb * e_lo
        if a >= 0:
            mn += a * ca
            mx += a * cb
        else:
            mn += a * cb
            mx += a * ca
    return mn, mx


@njit
def damped(M, r):
    """Row r has a decaying term."""
    for i in range(int(M[r, 3])):
        if M[r, 4 + TW * i + 3] != 0.0:
            return True
    return False


@njit
def mmin(M, r, tau, stk, rd):
    """Least value of row r over [0, tau] (branch and bound on the enclosures, to 1e-12 of the
    row's scale; one-sinusoid rows in closed form).  A row with a decaying term also prunes
    every interval on which its slope (row ``rd``, overwritten) has one sign, whose least value
    is then at an end: only the intervals holding a stationary point are split, so the search
    stays short although the envelope's enclosure is only first-order tight."""
    lo = min(meval(M, r, 0.0), meval(M, r, tau))
    n = int(M[r, 3])
    if M[r, 1] == 0.0 and M[r, 2] == 0.0 and n == 1 and M[r, 7] == 0.0:
        a, w, p = M[r, 4], M[r, 5], M[r, 6]
        if a > 0.0 and w > 0.0:
            t_star = ((math.pi - p) % TWO_PI) / w
            if t_star <= tau:
                lo = min(lo, M[r, 0] - a)
        elif a < 0.0 and w > 0.0:
            t_star = ((-p) % TWO_PI) / w
            if t_star <= tau:
                lo = min(lo, M[r, 0] + a)
        return lo
    prune = damped(M, r)
    if prune:
        mderiv(M, r, rd)
    scale = abs(M[r, 0]) + abs(M[r, 1]) * tau + abs(M[r, 2]) * tau * tau
    for i in range(n):
        scale += abs(M[r, 4 + TW * i])
    tol = 1e-12 * scale
    best = lo
    k = 1
    stk[0, 0] = 0.0
    stk[0, 1] = tau
    while k > 0:
        k -= 1
        a = stk[k, 0]
        b = stk[k, 1]
        bl, _ = mbounds(M, r, a, b)
        if bl >= best - tol:
            continue
        if prune:
            dlo, dhi = mbounds(M, rd, a, b)
            if dlo > 0.0 or dhi < 0.0:
                best = min(best, meval(M, r, a), meval(M, r, b))
                continue
        m = 0.5 * (a + b)
        vm = meval(M, r, m)
        if vm < best:
            best = vm
        if m <= a or m >= b or k + 2 > stk.shape[0]:
            continue
        stk[k, 0] = m
        stk[k, 1] = b
        stk[k + 1, 0] = a
        stk[k + 1, 1] = m
        k += 2
    return best


# ---------------------------------------------------------------------------- certified roots
@njit
def start_exclusion(M, r, horizon, released):
    """Certified root-free start (0, h] of a row that is (almost) zero at tau = 0.

    The first Taylor coefficient c_j that is not zero within rounding and the sup L5 of the
    fifth derivative give
    ``|q(h)| >= h^j (c_j / j! - sum_k |c_k| h^(k-j) / k! - L5 h^(5-j) / 5!)``.
    ``released``: the row is the gap of a contact just released at a zero of its force
    (docs/model.md 2.6.4, (M24)), whose orders 0-2 vanish by construction; each of them then
    counts as zero up to what an error of RELEASE_DT in the release instant leaves of it,
    ``|c_k| <= tol + |c_(k+1)| RELEASE_DT``.  Returns -1 if the row closes at once (c_j < 0),
    ``horizon`` if it is identically zero."""
    c = np.zeros(TAYLOR_ORDER)
    sc = np.zeros(TAYLOR_ORDER)
    c[0] = M[r, 0]
    c[1] = M[r, 1]
    c[2] = 2.0 * M[r, 2]
    sc[0] = abs(M[r, 0])
    sc[1] = abs(M[r, 1])
    sc[2] = 2.0 * abs(M[r, 2])
    sup = 0.0
    for i in range(int(M[r, 3])):
        j = 4 + TW * i
        a, w, p, d = M[r, j], M[r, j + 1], M[r, j + 2], M[r, j + 3]
        if d == 0.0:
            for k in range(TAYLOR_ORDER):
                c[k] += a * math.pow(w, float(k)) * math.cos(p + HALF_PI * k)
                sc[k] += abs(a) * math.pow(w, float(k))
            sup += abs(a) * math.pow(w, float(TAYLOR_ORDER))
        else:
            # the k-th derivative is A R^k e^(-D tau) cos(W tau + P + k phi); the envelope is
            # at most 1 for tau >= 0, so |A| R^5 bounds the fifth
            rr = math.hypot(d, w)
            phi = math.atan2(w, -d)
            for k in range(TAYLOR_ORDER):
                c[k] += a * math.pow(rr, float(k)) * math.cos(p + phi * k)
                sc[k] += abs(a) * math.pow(rr, float(k))
            sup += abs(a) * math.pow(rr, float(TAYLOR_ORDER))
    jj = -1
    for k in range(TAYLOR_ORDER):
        tol = REL_ZERO * sc[k] + (ABS_ZERO_POS if k == 0 else 0.0)
        if released and k < 3:
            tol += abs(c[k + 1]) * RELEASE_DT
        if abs(c[k]) > tol:
            jj = k
            break
    if (jj == 1 and c[1] < 0 < c[2] and c[2] > REL_ZERO * sc[2]
            and c[1] * c[1] <= 2.0 * c[2] * GRAZE_DEPTH):
        # closing at first order but turning back within the graze depth (c1^2 / (2 c2)), as
        # with a subnormal velocity: no contact, the row opens at second order
        jj = 2
    if jj < 0:
        return horizon if sup == 0.0 else 1e-15
    if c[jj] < 0:
        return -1.0
    fact = (1.0, 1.0, 2.0, 6.0, 24.0, 120.0)
    lead = c[jj] / fact[jj]
    h = horizon
    for _ in range(200):
        rest = 0.0
        for k in range(jj + 1, TAYLOR_ORDER):
            rest += abs(c[k]) * math.pow(h, float(k - jj)) / fact[k]
        rest += sup * math.pow(h, float(TAYLOR_ORDER - jj)) / fact[TAYLOR_ORDER]
        if lead - rest > 0:
            return h
        h *= 0.5
    return 0.0


@njit
def brent(M, r, xa, xb, fa, fb):
    """Root of row r bracketed by [xa, xb] (fa fb < 0), by Brent's iteration
    (:func:`ultradrill_cli.roots.brent_root_step`), until the bracket is below
    XTOL + RTOL |x|; after 100 iterations, the last iterate."""
    xpre, fpre, xcur, fcur = xa, fa, xb, fb
    xblk, fblk, spre, scur = 0.0, 0.0, 0.0, 0.0
    for _ in range(100):
        done, xpre, fpre, xcur, xblk, fblk, spre, scur = brent_root_step(
            xpre, fpre, xcur, fcur, xblk, fblk, spre, scur, XTOL, RTOL)
        if done:
            return xcur
        fcur = meval(M, r, xcur)
    return xcur


@njit
def first_closing_root(M, r, horizon, stk, rd, released):
    """First tau in [0, horizon] where row r (>= 0 at tau = 0) reaches zero; -1 if none.

    Certified: subintervals whose enclosure is positive hold no root; subintervals whose slope
    enclosure (row ``rd`` is used for the derivative) has one sign hold at most one, bracketed
    and refined by :func:`brent`; they are processed left to right, so the root found is the
    first.  ``released``: see :func:`start_exclusion`."""
    if horizon <= 0.0:
        return -1.0
    g0 = meval(M, r, 0.0)
    start = 0.0
    if g0 <= ABS_ZERO_POS + REL_ZERO * abs(g0):
        h = start_exclusion(M, r, horizon, released)
        if h < 0.0:
            return 0.0
        start = h
    if start >= horizon:
        return -1.0
    mderiv(M, r, rd)
    n = 1
    stk[0, 0] = start
    stk[0, 1] = horizon
    while n > 0:
        n -= 1
        a = stk[n, 0]
        b = stk[n, 1]
        lo, _ = mbounds(M, r, a, b)
        if lo > -GRAZE_DEPTH:
            continue
        dlo, dhi = mbounds(M, rd, a, b)
        monotone = dhi < 0.0 or dlo > 0.0
        if monotone or b - a <= XTOL:
            gb = meval(M, r, b)
            if gb > 0.0:
                if monotone:
                    continue
                m = 0.5 * (a + b)
                if meval(M, r, m) > 0.0:
                    continue          # a tangency closer than rounding: no contact
                b = m
                gb = meval(M, r, m)
            ga = meval(M, r, a)
            if ga <= 0.0:
                return a
            if gb == 0.0:
                return b
            return brent(M, r, a, b, ga, gb)
        m = 0.5 * (a + b)
        if m <= a or m >= b:
            continue
        if n + 2 > stk.shape[0]:
            return a                  # unreachable: ~1100 halvings exhaust a double interval
        stk[n, 0] = m
        stk[n, 1] = b
        stk[n + 1, 0] = a
        stk[n + 1, 1] = m
        n += 2
    return -1.0


# ---------------------------------------------------------------------------- Python helpers
def row(c0: float = 0.0, c1: float = 0.0, c2: float = 0.0, sins=()) -> np.ndarray:
    """A motion as a one-row matrix (for tests and exploration): c0 + c1 t + c2 t^2 +
    sum a e^(-d t) cos(w t + p) over ``sins = ((a, w, p), (a, w, p, d), ...)`` (d = 0 when
    left out)."""
    M = np.zeros((2, NCOL))
    mset(M, 0, float(c0), float(c1), float(c2))
    for term in sins:
        a, w, p = term[:3]
        d = term[3] if len(term) > 3 else 0.0
        madd_term(M, 0, float(a), float(w), float(p), float(d))
    return M


def closing_root(M: np.ndarray, horizon: float, released: bool = False):
    """:func:`first_closing_root` of the motion made by :func:`row`; None when there is none."""
    tau = first_closing_root(M, 0, float(horizon), np.zeros((STACK, 2)), 1, bool(released))
    return None if tau < 0.0 else tau
