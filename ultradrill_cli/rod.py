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
from dataclasses import dataclass, field
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.polynomial import chebyshev as cheb

from .rock import envelope_force, episode_dissipation, permanent_penetration
from .roots import bracketed_root

MESSAGES = {
    0: "reached the end of the run",
    1: "stopped after max_pieces pieces",
    2: "events chatter: more than 8 events at one instant",
}

RATE_TIMES_PIECE = 8.0
"""Largest ``|lambda| h`` of a piece: the interpolant of ``exp(lambda s)`` on it then has
coefficients ``~ I_k(4)``, below 1e-16 of the first from degree 23 on."""


# ---------------------------------------------------------------------------------------------
# Chebyshev pieces


@lru_cache(maxsize=8)
def _basis(n: int):
    """Lobatto points on [-1, 1] (ascending), values -> coefficients, the integration matrix
    from the left end (for the local time ``s = h (x + 1) / 2``: ``int_0^s f = h Q f``) and
    Gauss-Legendre nodes and weights (exact for products of two pieces)."""
    x = -np.cos(np.pi * np.arange(n) / (n - 1))
    to_coef = np.linalg.inv(cheb.chebvander(x, n - 1))
    integ = np.empty((n, n))
    for k in range(n):
        unit = np.zeros(n)
        unit[k] = 1.0
        integ[:, k] = cheb.chebval(x, cheb.chebint(unit, lbnd=-1)) / 2
    gx, gw = np.polynomial.legendre.leggauss(n)
    return x, to_coef, integ @ to_coef, gx, gw


class Piece(NamedTuple):
    """A stretch ``[t0, t1)`` of a history: Chebyshev coefficients ``c`` on it.  ``hard``: the
    history may have a kink or a jump at ``t0`` (an event, a window edge, a breakpoint of a
    prescribed history, or one of these arriving); a piece split off only to resolve it is
    not hard, and the other end integrates across it."""

    t0: float
    t1: float
    c: np.ndarray
    hard: bool = True


def piece_values(pc: Piece | None, t) -> np.ndarray:
    """The piece's values at times ``t`` (0 for no piece)."""
    t = np.asarray(t, float)
    if pc is None:
        return np.zeros_like(t)
    return cheb.chebval(2.0 * (t - pc.t0) / (pc.t1 - pc.t0) - 1.0, pc.c)


def piece_integral(pc: Piece, square: bool = False) -> float:
    """``int f dt`` (or ``int f^2 dt``) over the piece, exact (Gauss-Legendre)."""
    _, _, _, gx, gw = _basis(max(len(pc.c), 2))
    f = cheb.chebval(gx, pc.c)
    return 0.5 * (pc.t1 - pc.t0) * float(np.dot(gw, f * f if square else f))


def history(fun, t0: float, t1: float, nodes: int = 24) -> Piece:
    """A prescribed history on ``[t0, t1)`` from a function of time (interpolated)."""
    x, to_coef, _, _, _ = _basis(nodes)
    return Piece(t0, t1, to_coef @ np.asarray(fun(t0 + (t1 - t0) * (x + 1) / 2), float))


def rectangular(amplitude: float, duration: float, start: float = 0.0) -> tuple:
    """A rectangular history: ``amplitude`` on ``[start, start + duration)``, 0 elsewhere."""
    return (Piece(start, start + duration, np.array([float(amplitude)])),)


def _collocate(a_mat, forcing, y0, h, q):
    """Node values of ``y`` with ``y' = A y + forcing`` and ``y(0) = y0`` on a piece of length
    ``h``: collocation of ``y = y0 + int_0^s (A y + forcing)`` (M62)."""
    d, n = forcing.shape
    lhs = np.eye(d * n) - h * np.kron(a_mat, q)
    rhs = np.repeat(np.asarray(y0, float), n) + h * (forcing @ q.T).ravel()
    return np.linalg.solve(lhs, rhs).reshape(d, n)


def _scalar_ode(rate, forcing, y0, h, q):
    """``y' = rate y + forcing``, ``y(0) = y0``, node values."""
    return _collocate(np.array([[rate]]), forcing[None, :], [y0], h, q)[0]


# ---------------------------------------------------------------------------------------------
# The rod, its ends, the parameters of a run


@dataclass(frozen=True)
class Rod:
    """A uniform elastic rod (SI)."""

    length: float
    area: float
    density: float
    youngs_modulus: float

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
    absorbs what arrives), ``"force"`` (compressive force on the top, N), ``"velocity"`` (m/s)."""

    kind: str = "mass"
    mass: float = 0.005
    velocity: float = 1.0
    contact_stiffness: float = math.inf
    history: tuple = ()


@dataclass(frozen=True)
class Foot:
    """The rod's foot.  ``kind``: ``"free"``, ``"wall"`` (rigid, unilateral, touching at t = 0),
    ``"spring"`` (``stiffness`` N/m, bilateral, unstretched at t = 0), ``"rock"`` (the threshold
    law (M50): ``k1`` crushing, ``k2`` elastic, ``threshold`` F_c N; touching virgin rock at
    t = 0; ``removal``: the crushed depth is removed when the foot leaves)."""

    kind: str = "rock"
    stiffness: float = 0.0
    k1: float = 4.0e7
    k2: float = 3.56e8
    threshold: float = 0.0
    removal: bool = True


@dataclass(frozen=True)
class RodParams:
    """One run: the rod, its ends, the rod's initial velocity (uniform, stress-free; m/s down),
    the duration (s), the Chebyshev ``nodes`` per piece, the coefficient floor ``tol`` and the
    resolution ``resolve`` (a piece is halved until its last two coefficients are below it;
    both relative to the run's force scale) and dense sampling (``sample_dt`` s, 0: none)."""

    rod: Rod
    top: Top = field(default_factory=Top)
    foot: Foot = field(default_factory=Foot)
    rod_velocity: float = 0.0
    duration: float = 1e-3
    tol: float = 1e-16
    nodes: int = 32
    resolve: float = 1e-12
    sample_dt: float = 0.0
    max_pieces: int = 2_000_000


@dataclass
class RodResult:
    """The run: event table, window-edge ledger, exact pieces, dense samples, counters.

    Ledger at the window edges ``t_win`` (every transit time ``tau``):
    ``rod_energy`` (kinetic + strain, J, (M66)), ``rod_momentum`` (N s, down), ``mass_energy``,
    ``top_spring_energy``, ``foot_spring_energy`` (elastic energy in the foot's spring or rock),
    ``foot_work`` (work done on the foot's spring or rock, J), ``dissipation`` (the rock's, J,
    (M51))."""

    status: int
    message: str
    params: RodParams
    event_t: np.ndarray
    event_where: np.ndarray
    event_kind: np.ndarray
    event_value: np.ndarray
    t_win: np.ndarray
    ledger: dict
    top_pieces: list
    foot_pieces: list
    samples: dict
    counters: dict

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
            "penetration_m": float(c["advance"]),
        }


# ---------------------------------------------------------------------------------------------
# The ends: node values of the leaving wave and of the end's quantities on one piece, and the
# event functions to watch (an event is its function falling through 0)


class _Phase(NamedTuple):
    out: np.ndarray      # the wave leaving the end
    q: dict              # N (force), v (velocity), w (displacement); V, X at a mass top
    events: list         # (name, node values of g), g > 0 inside the phase


def _top_phase(top: Top, z: float, st: dict, a, hv, s, h, q) -> _Phase:
    """The top on one piece: ``a`` the wave arriving from below, ``hv`` the prescribed history
    (node values)."""
    if top.kind == "free" or (top.kind == "mass" and st["phase"] == "free"):
        v = -2.0 * a / z                                   # free end: f = -g
        w = st["w"] + h * (q @ v)
        quant = {"N": np.zeros_like(a), "v": v, "w": w}
        if top.kind == "free":
            return _Phase(-a, quant, [])
        quant["V"] = np.full_like(a, st["V"])
        quant["X"] = st["X"] + st["V"] * s
        return _Phase(-a, quant, [("contact", w - quant["X"])])   # gap, rod top below the mass
    if top.kind != "mass":
        out = {"incident": hv, "force": hv - a, "velocity": z * hv + a}[top.kind]
        v = (out - a) / z
        return _Phase(out, {"N": out + a, "v": v, "w": st["w"] + h * (q @ v)}, [])
    m, kc = top.mass, top.contact_stiffness
    if math.isinf(kc):
        # (M63): m V' = -N with N = Z V + 2 g:  V' = -(Z/m) V - (2/m) g
        big_v = _scalar_ode(-z / m, -2.0 * a / m, st["V"], h, q)
        n = z * big_v + 2.0 * a
        x = st["X"] + h * (q @ big_v)
        return _Phase(z * big_v + a, {"N": n, "v": big_v, "w": x, "V": big_v, "X": x},
                      [("separation", n)])
    # (M64): N = kc (X - w), m V' = -N, Z w' = N - 2 g
    y = _collocate(np.array([[-kc / z, kc], [-1.0 / m, 0.0]]),
                   np.vstack([2.0 * kc / z * a, np.zeros_like(a)]), [st["N"], st["V"]], h, q)
    n, big_v = y
    x = st["X"] + h * (q @ big_v)
    return _Phase(n - a, {"N": n, "v": (n - 2.0 * a) / z, "w": x - n / kc, "V": big_v, "X": x},
                  [("separation", n)])


def _foot_phase(foot: Foot, z: float, st: dict, d, h, q) -> _Phase:
    """The foot on one piece; ``d`` the wave arriving from above (node values)."""
    if foot.kind == "free" or st["phase"] == "free":
        v = 2.0 * d / z                                    # free end: g = -f
        w = st["w"] + h * (q @ v)
        events = []
        if foot.kind == "wall":
            events = [("contact", -w)]
        elif foot.kind == "rock":   # the foot reaches the foot of the unloading line
            events = [("contact", st["surface"] + st["d_r"] - w)]
        return _Phase(-d, {"N": np.zeros_like(d), "v": v, "w": w}, events)
    if foot.kind == "wall":
        n = 2.0 * d
        return _Phase(d, {"N": n, "v": np.zeros_like(d), "w": np.full_like(d, st["w"])},
                      [("release", n)])
    if foot.kind == "spring":
        k = foot.stiffness
        n = _scalar_ode(-k / z, 2.0 * k / z * d, st["N"], h, q)       # (M65)
        return _Phase(n - d, {"N": n, "v": (2.0 * d - n) / z, "w": n / k}, [])
    k1, k2, f_c = foot.k1, foot.k2, foot.threshold
    if st["phase"] == "k1":     # crushing, on the virgin curve (M50)
        n = _scalar_ode(-k1 / z, 2.0 * k1 / z * d, st["N"], h, q)
        pen = f_c / k2 - f_c / k1 + n / k1
        events = [("unload", 2.0 * d - n)]                 # Z d', the turning point
    else:                       # elastic, on the line k2 (d - d_r)
        n = _scalar_ode(-k2 / z, 2.0 * k2 / z * d, st["N"], h, q)
        pen = st["d_r"] + n / k2
        n_hit = envelope_force(max(st["d_max"], f_c / k2), k1, k2, f_c)
        events = [("release", n), ("crush", n_hit - n)]
    return _Phase(n - d, {"N": n, "v": (2.0 * d - n) / z, "w": st["surface"] + pen}, events)


# ---------------------------------------------------------------------------------------------
# Events


def _first_root(c: np.ndarray, h: float, tiny: float):
    """First local time in ``(0, h]`` where the interpolant ``c`` falls below ``-tiny`` (its
    value at 0 being >= -tiny), at its crossing of 0; None if it does not.  Sampled at
    ``4 nodes`` points, then Brent's method on the first sign change: a dip below 0 between two
    samples is missed (not certified)."""
    x = np.linspace(-1.0, 1.0, 4 * len(c) + 1)
    val = cheb.chebval(x, c)
    out = np.nonzero(val[1:] < -tiny)[0]
    if not len(out):
        return None
    i = out[0] + 1
    if val[i - 1] <= 0.0:
        return 0.5 * h * (x[i - 1] + 1.0)
    root = bracketed_root(lambda u: cheb.chebval(u, c), x[i - 1], x[i], xtol=1e-15,
                          rtol=1e-15)
    return 0.5 * h * (root + 1.0)


def _starts_outside(c: np.ndarray, tiny: float) -> bool:
    """The event fires at the start of the piece: the first of ``g(0)``, ``g'(0) h``,
    ``g''(0) h^2 / 2``, ... that is not negligible is negative (at a separation the gap and
    its rate both start at 0: the sign is the curvature's).  Negligible: below ``tiny`` for the
    value, and ``(4 n^2)^j`` times that for the j-th derivative, the growth of rounding when an
    interpolant of n coefficients is differentiated."""
    grow = 4.0 * len(c) ** 2
    for j in range(4):
        # the Taylor term g^(j)(0) h^j / j! in s = h (x + 1) / 2 is c^(j)(-1) 2^j / j! in x
        val = cheb.chebval(-1.0, c) * 2.0 ** j / math.factorial(j)
        if val < -tiny * grow ** j:
            return True
        if val > tiny * grow ** j:
            return False
        c = cheb.chebder(c) if len(c) > 1 else np.zeros(1)
    return False


def _top_event(top: Top, st: dict, name: str, q: dict) -> dict:
    """The top's state after ``separation`` or ``contact``, from its quantities there."""
    st = dict(st, phase="free" if name == "separation" else "contact", N=0.0)
    if math.isinf(top.contact_stiffness):
        st["X"] = st["w"]                                  # in direct contact: one body
    return st


def _foot_event(foot: Foot, st: dict, name: str, q: dict) -> dict:
    """The foot's state after an event (the rock law's branches, (M50)-(M51))."""
    st = dict(st)
    if foot.kind == "wall":
        return dict(st, phase="free" if name == "release" else "contact", N=0.0)
    k1, k2, f_c = foot.k1, foot.k2, foot.threshold
    if name == "contact":
        st["N"] = 0.0
        st["phase"] = "k1" if max(st["d_max"], f_c / k2) <= st["d_r"] else "k2"
    elif name == "crush":
        st["phase"] = "k1"
        st["N"] = envelope_force(max(st["d_max"], f_c / k2), k1, k2, f_c)
    elif name == "unload":
        st["phase"] = "k2"
        st["d_max"] = st["w"] - st["surface"]
        st["d_r"] = permanent_penetration(st["d_max"], k1, k2, f_c)
    elif name == "release":
        st["phase"] = "free"
        st["N"] = 0.0
        if foot.removal:        # the crushed depth is cleared; the next blow meets virgin rock
            st["committed"] += episode_dissipation(st["d_max"], k1, k2, f_c)
            st["advance"] += st["d_r"]
            st["surface"] += st["d_r"]
            st["d_max"] = 0.0
            st["d_r"] = 0.0
    return st


def _dissipation(foot: Foot, st: dict) -> float:
    """The rock's dissipation so far (J, (M51)), the current episode to its last turning point."""
    if foot.kind != "rock":
        return 0.0
    return st["committed"] + episode_dissipation(st["d_max"], foot.k1, foot.k2, foot.threshold)


def _foot_elastic_energy(foot: Foot, st: dict) -> float:
    """Elastic energy held by the foot's spring (J); in the rock, the unloading line's."""
    if foot.kind == "spring":
        return st["N"] ** 2 / (2 * foot.stiffness)
    if foot.kind == "rock" and st["phase"] != "free":
        return st["N"] ** 2 / (2 * foot.k2)
    return 0.0


# ---------------------------------------------------------------------------------------------
# The driver


def _values(pieces, t: np.ndarray) -> np.ndarray:
    """The history at the nodes ``t`` of a piece (one smooth stretch, possibly over several
    soft pieces).  Each node takes the piece that holds it once moved a hair towards the
    piece's middle: the end nodes sit on breakpoints, where the history may jump, and must
    see the side they belong to."""
    if not len(t):
        return np.zeros_like(t)
    pick = t + 1e-9 * (0.5 * (t[0] + t[-1]) - t)
    return _by_piece(pieces, t, pick, False, 0.0, piece_values)


def _by_piece(pieces, t, pick, closed: bool, fill: float, value) -> np.ndarray:
    """``value(piece, times)`` at the times ``t``, each from the piece whose span holds its
    ``pick`` time (the span's end included if ``closed``); ``fill`` where none does (or where
    ``value`` gives None)."""
    out = np.full(t.shape, fill)
    if not pieces:
        return out
    starts = np.array([pc.t0 for pc in pieces])
    idx = np.searchsorted(starts, pick, side="right") - 1
    for i in np.unique(idx):
        if i < 0:
            continue
        pc = pieces[i]
        sel = (idx == i) & ((pick <= pc.t1) if closed else (pick < pc.t1))
        if sel.any():
            v = value(pc, t[sel])
            if v is not None:
                out[sel] = v
    return out


def _breaks(t0, t1, arriving, hist):
    """``t0``, the hard breakpoints of ``pieces`` inside the window, ``t1``; breakpoints closer
    than 1e-12 of the window are one (an arrival is a sent time plus ``tau``, a window edge a
    multiple of it: the two differ by rounding)."""
    inner = sorted([pc.t0 for pc in arriving if pc.hard and t0 < pc.t0 < t1]
                   + [b for pc in hist for b in (pc.t0, pc.t1) if t0 < b < t1])
    out = [t0]
    for b in inner + [t1]:
        if b - out[-1] > 1e-12 * (t1 - t0):
            out.append(b)
    out[-1] = t1
    return out


def _within(pieces, b0, b1):
    """The pieces overlapping ``[b0, b1)``."""
    return [pc for pc in pieces if pc.t1 > b0 and pc.t0 < b1]


def _advance_end(where, end, z, st, arriving, hist, t0, t1, ctx, events):
    """One end over the window ``[t0, t1)``: the pieces it sends, its state at ``t1`` and the
    pieces of its quantities; None when events chatter."""
    x, to_coef, q, _, _ = ctx["basis"]
    sent, quantities = [], []
    for b0, b1 in zip(*(lambda b: (b[:-1], b[1:]))(_breaks(t0, t1, arriving, hist))):
        pa = _within(arriving, b0, b1)
        ph = _within(hist, b0, b1)
        t, same_instant, hard = b0, 0, True
        while t < b1 - 1e-15 * (t1 - t0):
            h = min(b1 - t, ctx["h_max"])
            while True:     # halve the piece until its interpolants are resolved (M62)
                tn = t + h * (x + 1.0) / 2.0
                a = _values(pa, tn)
                phase = (_top_phase(end, z, st, a, _values(ph, tn), tn - t, h, q)
                         if where == "top" else _foot_phase(end, z, st, a, h, q))
                tail = max(float(np.abs((to_coef @ v)[-2:]).max())
                           for v in (phase.out, phase.q["N"]))
                if tail <= ctx["resolve"] or h < 1e-6 * ctx["tau"]:
                    ctx["unresolved"] += tail > ctx["resolve"]
                    break
                h *= 0.5
                ctx["halvings"] += 1
            fired = None
            coefs = [(name, to_coef @ g) for name, g in phase.events]
            for name, c in coefs:
                if _starts_outside(c, ctx["tiny"][name]):
                    fired = (name, 0.0)
                    break
            if fired is None:
                for name, c in coefs:
                    r = _first_root(c, h, ctx["tiny"][name])
                    if r is not None and (fired is None or r < fired[1]):
                        fired = (name, r)
            if fired is not None and fired[1] > 0.0 and fired[1] < h:
                h = fired[1]        # the same phase again, on the piece up to the event
                tn = t + h * (x + 1.0) / 2.0
                a = _values(pa, tn)
                phase = (_top_phase(end, z, st, a, _values(ph, tn), tn - t, h, q)
                         if where == "top" else _foot_phase(end, z, st, a, h, q))
            if fired is not None and fired[1] == 0.0:
                same_instant += 1
                if same_instant > 8:
                    return None
                events.append((t, where, fired[0], float(phase.q["N"][0])))
                st = _top_event(end, st, fired[0], phase.q) if where == "top" else \
                    _foot_event(end, st, fired[0], phase.q)
                hard = True
                continue
            same_instant = 0
            c_out = to_coef @ phase.out
            keep = np.nonzero(np.abs(c_out) >= ctx["floor"])[0]
            n_keep = keep[-1] + 1 if len(keep) else 1
            ctx["truncated"] += float(np.abs(c_out[n_keep:]).sum())
            ctx["tail"] = max(ctx["tail"], float(np.abs(c_out[-3:]).max()))
            ctx["max_terms"] = max(ctx["max_terms"], n_keep)
            sent.append(Piece(t, t + h, c_out[:n_keep], hard))
            quantities.append(Piece(t, t + h, {k: to_coef @ v for k, v in phase.q.items()}))
            hard = fired is not None
            st = dict(st, **{k: float(v[-1]) for k, v in phase.q.items()})
            t += h
            if fired is not None:
                events.append((t, where, fired[0], st["N"]))
                st = _top_event(end, st, fired[0], phase.q) if where == "top" else \
                    _foot_event(end, st, fired[0], phase.q)
    return sent, st, quantities


def _rates(top: Top, foot: Foot, z: float) -> list:
    """The ends' rates (1/s): the largest sets the longest piece."""
    rates = [0.0]
    if top.kind == "mass":
        rates.append(z / top.mass)
        if not math.isinf(top.contact_stiffness):
            rates += [top.contact_stiffness / z, math.sqrt(top.contact_stiffness / top.mass)]
    if foot.kind == "spring":
        rates.append(foot.stiffness / z)
    if foot.kind == "rock":
        rates += [foot.k1 / z, foot.k2 / z]
    return rates


def solve(p: RodParams) -> RodResult:
    """Waves in the rod between its two ends (docs/model.md 5.7).

    Parameters
    ----------
    p : RodParams
        The rod, its ends, the initial velocity, the duration, the nodes per piece.

    Returns
    -------
    RodResult
        ``status`` 0 when the run reached ``p.duration``; events, the ledger at every transit
        time, the pieces of both ends (:func:`evaluate`), dense samples when
        ``p.sample_dt > 0``."""
    rod, top, foot = p.rod, p.top, p.foot
    z, tau = rod.impedance, rod.transit_time
    hist_peak = max([float(np.abs(pc.c).sum()) for pc in top.history] + [0.0])
    scale = max(z * abs(top.velocity) if top.kind == "mass" else 0.0, z * abs(p.rod_velocity),
                hist_peak * (z if top.kind == "velocity" else 1.0), 1e-300)
    tiny_f, tiny_w = 1e-13 * scale, 1e-13 * scale * tau / z
    rate_max = max(_rates(top, foot, z))
    ctx = {"basis": _basis(p.nodes),
           "h_max": RATE_TIMES_PIECE / rate_max if rate_max > 0 else tau,
           "floor": p.tol * scale, "resolve": p.resolve * scale, "tau": tau, "halvings": 0,
           "unresolved": 0, "truncated": 0.0, "tail": 0.0, "max_terms": 0,
           "tiny": {"contact": tiny_w, "separation": tiny_f, "release": tiny_f,
                    "crush": tiny_f, "unload": tiny_f}}
    top_st = {"phase": "contact", "V": top.velocity, "X": 0.0, "w": 0.0, "N": 0.0}
    foot_st = {"phase": {"wall": "contact", "spring": "contact"}.get(foot.kind, "free"),
               "w": 0.0, "N": 0.0, "surface": 0.0, "d_max": 0.0, "d_r": 0.0, "committed": 0.0,
               "advance": 0.0}
    if foot.kind == "rock":     # touching virgin rock, unloaded
        foot_st["phase"] = "k1" if foot.threshold == 0.0 else "k2"
    # the rod moving at V, stress-free: f = Z V / 2 and g = -Z V / 2 everywhere (M60)
    sent_down = [Piece(-tau, 0.0, np.array([0.5 * z * p.rod_velocity]))]
    sent_up = [Piece(-tau, 0.0, np.array([-0.5 * z * p.rod_velocity]))]
    events, top_q, foot_q, t_win = [], [], [], []
    ledger = {k: [] for k in ("rod_energy", "rod_momentum", "mass_energy", "top_spring_energy",
                              "foot_elastic_energy", "foot_work", "dissipation", "total_energy")}
    foot_work = 0.0
    status, n_pieces = 0, 0

    def record(t):
        # (M66): the rod's energy and momentum are those of the waves sent in the last tau
        rod_e = sum(piece_integral(pc, True) for pc in sent_down + sent_up) / z
        mom = (sum(piece_integral(pc) for pc in sent_down)
               - sum(piece_integral(pc) for pc in sent_up))
        mass_e = 0.5 * top.mass * top_st["V"] ** 2 if top.kind == "mass" else 0.0
        top_spring = (top_st["N"] ** 2 / (2 * top.contact_stiffness)
                      if top.kind == "mass" and top_st["phase"] == "contact"
                      and not math.isinf(top.contact_stiffness) else 0.0)
        t_win.append(t)
        for key, val in (("rod_energy", rod_e), ("rod_momentum", mom), ("mass_energy", mass_e),
                         ("top_spring_energy", top_spring),
                         ("foot_elastic_energy", _foot_elastic_energy(foot, foot_st)),
                         ("foot_work", foot_work), ("dissipation", _dissipation(foot, foot_st)),
                         ("total_energy", rod_e + mass_e + top_spring + foot_work)):
            ledger[key].append(val)

    record(0.0)
    n_win = int(math.ceil(p.duration / tau - 1e-9))
    for k in range(n_win):
        t0, t1 = k * tau, (k + 1) * tau
        g_in = [Piece(pc.t0 + tau, pc.t1 + tau, pc.c, pc.hard) for pc in sent_up]
        f_in = [Piece(pc.t0 + tau, pc.t1 + tau, pc.c, pc.hard) for pc in sent_down]
        res_top = _advance_end("top", top, z, top_st, g_in, top.history, t0, t1, ctx, events)
        res_foot = _advance_end("foot", foot, z, foot_st, f_in, (), t0, t1, ctx, events)
        if res_top is None or res_foot is None:
            status = 2
            break
        sent_down, top_st, tq = res_top
        sent_up, foot_st, fq = res_foot
        top_q += tq
        foot_q += fq
        # the work on the foot's law: the power N v = (f^2 - g^2) / Z in and out (M66)
        foot_work += (sum(piece_integral(pc, True) for pc in f_in)
                      - sum(piece_integral(pc, True) for pc in sent_up)) / z
        record(t1)
        n_pieces += len(sent_down) + len(sent_up)
        if n_pieces > p.max_pieces:
            status = 1
            break

    events.sort(key=lambda e: e[0])
    samples = {}
    if p.sample_dt > 0 and len(t_win) > 1:
        ts = np.arange(0.0, t_win[-1], p.sample_dt)
        samples = {"t": ts}
        for name, qs in (("top", top_q), ("foot", foot_q)):
            for qn in ("N", "v", "w"):
                samples[f"{name}_{qn}"] = evaluate(qs, qn, ts)
        if top.kind == "mass":
            samples["mass_V"] = evaluate(top_q, "V", ts)
    counters = dict(pieces=n_pieces, max_terms=ctx["max_terms"], truncated=ctx["truncated"],
                    halvings=ctx["halvings"], unresolved=ctx["unresolved"],
                    tail=ctx["tail"], advance=foot_st["advance"], windows=len(t_win) - 1)
    return RodResult(
        status=status, message=MESSAGES[status], params=p,
        event_t=np.array([e[0] for e in events]),
        event_where=np.array([e[1] for e in events], dtype=object),
        event_kind=np.array([e[2] for e in events], dtype=object),
        event_value=np.array([e[3] for e in events]),
        t_win=np.array(t_win), ledger={k: np.array(v) for k, v in ledger.items()},
        top_pieces=top_q, foot_pieces=foot_q, samples=samples, counters=counters)


def evaluate(pieces, quantity: str, t) -> np.ndarray:
    """``quantity`` (``"N"`` force, ``"v"`` velocity, ``"w"`` displacement; at a mass top also
    ``"V"``, ``"X"``, the mass's) at times ``t``, from a result's ``top_pieces`` or
    ``foot_pieces``; NaN outside the run."""
    t = np.atleast_1d(np.asarray(t, float))

    def value(pc, ts):
        if quantity not in pc.c:
            return None
        return cheb.chebval(2.0 * (ts - pc.t0) / (pc.t1 - pc.t0) - 1.0, pc.c[quantity])

    return _by_piece(pieces, t, t, True, np.nan, value)
