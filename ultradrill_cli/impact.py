"""Event-driven free mass: the impact block between the horn tip and the drill stem.

``docs/model.md`` section 2 (paper section 4, eqs. 2-16) and section 3 (the stem on the rock).
SI units; z points up, from the rock towards the transducer.  This module holds the solver's
contract -- parameters (:class:`ImpactParams`), result (:class:`ImpactResult`, one table of
status messages), the driver :func:`simulate` and the config wiring; the algorithm itself is
:mod:`ultradrill_cli.impact_kernel` (written once, compiled with numba when it is installed),
with the impact laws in :mod:`ultradrill_cli.impact_laws`, the rock's in
:mod:`ultradrill_cli.rock` and the closed forms and certified root search in
:mod:`ultradrill_cli.motion`.

The horn is an explicit input: the motion law ``u = b + u0 cos(2 pi f t)`` of its tip relative
to the transducer body (:class:`PrescribedHorn`).  Where its amplitude comes from the transducer
model, the chain resolves it (:func:`ultradrill_cli.drilling.horn_motion`).

Events (``ImpactResult.kind``)
------------------------------
``horn``, ``stem``        impacts (eq. 11 and eqs. 14/15; with a free body the horn impact is the
                          same two-body law with the body mass);
``stick``                 accumulation point of a Zeno chatter, summed as a geometric series; the
                          block then rides on the stem or is pressed on the horn;
``pinch``                 horn, block and stem meet and move on together, carried by the horn
                          tip (the limit of a three-body impact cascade);
``release``               a contact force reaches zero and turns tensile: the contact opens;
``rock_contact``, ``rock_release``  the stem bottom meets / leaves the rock;
``rock_unload``, ``rock_load``      turning point on the loading branch (k1 -> k2) and return to
                          the virgin loading curve on reloading (k2 -> k1), bilinear law.

What the literal paper model does (``mode="paper"``, Tables 1 and 2)
--------------------------------------------------------------------
Measured with this solver (Table 1 with m = 5 g, Table 2): the block leaves the stem at
0.4 m/s; its apex (8.2 mm) stays below the horn 10 mm above, so the first event is a *stem*
impact at t = 0.06 s (y - x = 0.3 t - 5 t^2 = 0), not a horn impact.  That impact sends the
block (0.29 m/s) up to the horn, which the stem (+0.2 m/s^2) is slowly approaching; four horn
impacts interleaved with stem impacts follow by t = 0.095 s and drive the stem away downwards
at -2.2 m/s, its only restoring acceleration being a_s = -g + F/M = 0.2 m/s^2.  After that the
block never reaches the horn again.  Nothing like Fig. 7 or 500-1000 Hz appears; the sustained
regime needs the rock under the stem (``mode="rock"``).

Static load and force balance (``rock`` mode)
---------------------------------------------
With a free, pressed body the chain body + block + stem is loaded from outside only by the
preload, gravity and the rock (the spring acts between body and stem and is internal), so over a
long run the time-average rock force must equal ``preload + (body_mass + M + m) g``, or
``preload + (M + m) g`` when the arm carries the body's weight (``body_weight_carried``).  With
the body fixed the body is an external support: the mean rock force must equal
``(M + m) g - F`` plus the mean thrust the horn transmits (horn impulse on the block / time,
impacts and contact phases alike).  ``force_balance_error`` is the relative difference; it tends
to zero as 1 / duration (the final momentum over the run time).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import NamedTuple, Optional

import numpy as np

from . import aot, paper
from . import impact_kernel as K
from .impact_laws import horn_impact, stem_impact
from .jit import compiling, python_twin

TWO_PI = 2.0 * math.pi
KERNELS = ("auto", "aot", "numba", "python")
"""The event solver's paths (:func:`kernel`)."""

STATUS_OK = K.STATUS_OK
STATUS_MAX_EVENTS = K.STATUS_MAX_EVENTS
STATUS_WALL_TIME = K.STATUS_WALL_TIME
STATUS_FIXED_STEM_PINCHED = K.STATUS_FIXED_STEM_PINCHED
STATUS_STALLED = K.STATUS_STALLED
STATUS_RESONANT_PINCH = K.STATUS_RESONANT_PINCH

MESSAGES = {
    K.STATUS_OK: "reached the end of the run",
    K.STATUS_MAX_EVENTS: "stopped after max_events = {max_events}",
    K.STATUS_WALL_TIME: "stopped after max_wall_s = {max_wall_s} s",
    K.STATUS_FIXED_STEM_PINCHED: "the horn pinched the block against a fixed stem at t = {t:.9g} s"
                                 " (a fixed stem cannot be carried)",
    K.STATUS_STALLED: "no progress in time at t = {t:.9g} s",
    K.STATUS_RESONANT_PINCH: "the pinched phase at t = {t:.9g} s is resonant with the horn "
                             "(the rock's spring under body + block + stem rings at the horn "
                             "frequency)",
    K.STATUS_OSC_DEGENERATE: "a contact phase of the oscillator horn at t = {t:.9g} s is "
                             "critically damped or has degenerate modes (no closed form)",
}
"""One message per status of :func:`simulate` (status 0 is success)."""


class OscillatorHorn(NamedTuple):
    """The horn tip as the transducer's working mode (docs/model.md 5.5, (M44)): modal mass,
    stiffness and damping at the tip, the drive force amplitude Phi V0 and its frequency."""

    modal_mass_kg: float
    modal_stiffness_n_m: float
    modal_damping_n_s_m: float
    force_n: float
    frequency_hz: float


class PrescribedHorn(NamedTuple):
    """The horn tip's motion law relative to the transducer body: ``u0 cos(2 pi f t)``."""

    amplitude_m: float
    frequency_hz: float


# ----------------------------------------------------------------------------------------------
# parameters
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ImpactParams:
    """Parameters of the free-mass model, plain floats in SI units.

    Defaults are the paper's Table 1 and Table 2 (docs/model.md section 2) with a 5 g block.
    """

    mode: str = "paper"
    """"paper": horn unaffected, stem under constant net acceleration, no rock. "rock": stem on
    the rock's force-penetration law (and optionally a free, pressed transducer body)."""
    u0: float = 22.0e-6
    """Horn tip vibration amplitude (m)."""
    f: float = 16147.0
    """Horn tip vibration frequency (Hz)."""
    block_mass: float = 0.005
    """Impact block mass m (kg)."""
    stem_mass: float = 0.025
    """Drill stem mass M (kg); mu = M / m (Table 1: 5).  ``math.inf`` = a fixed stem (tests)."""
    alpha1: float = 0.7
    """Restitution coefficient block <-> horn (eq. 11), 0..1."""
    alpha2: float = 0.9
    """Restitution coefficient block <-> stem (eq. 15), 0..1."""
    gravity: float = 9.8
    """Gravitational acceleration (m/s^2), acting in -z."""
    spring_force: float = 0.25
    """Constant spring force on the stem (N), +z (paper: F / M = 10 m/s^2).  With a free body its
    reaction acts on the body."""
    t0: float = 0.0
    """Initial time (s)."""
    x0: float = -0.01
    """Initial stem top position (m), relative to the horn's rest position."""
    xdot0: float = 0.1
    """Initial stem velocity (m/s)."""
    y0: Optional[float] = None
    """Initial block position (m); None: the block starts on the stem (y0 = x0)."""
    ydot0: float = 0.4
    """Initial block velocity (m/s)."""
    # rock mode
    rock_stiffness: float = 3.56e8
    """Rock loading stiffness k1 (N/m); elastic punch k = 2 a E / (1 - nu^2) (eq. 20), see
    :func:`ultradrill_cli.rock.punch_stiffness` (default: granite, a = 3 mm)."""
    rock_unloading_stiffness: Optional[float] = None
    """Rock unloading stiffness k2 >= k1 (N/m), bilinear (Lundberg) law with permanent
    penetration d_max (1 - k1 / k2); None: k2 = k1 (elastic rock)."""
    rock_threshold: float = 0.0
    """Crushing threshold force F_c (N): virgin rock is elastic (k2) up to it, then crushes along
    k1 (docs/model.md (M50)); 0: Lundberg's bilinear law (crushing from the first contact);
    ``math.inf``: never crushes."""
    rock_removal: bool = False
    """True: when the stem leaves the rock, the blow's permanent penetration is removed (the
    debris is cleared) and the surface advances; the next blow meets virgin rock.  False: the
    crater stays, and later blows reload it along k2 (the bilinear law's memory)."""
    rock_surface: Optional[float] = None
    """Stem-top position (m) at which the stem bottom just touches the undisturbed rock;
    None: x0 (the stem starts resting on the rock surface)."""
    preload: float = 0.0
    """Drilling pressure pressing the transducer body forward, -z (N); 0: the body is fixed and
    the horn's rest position stays at 0.  Acts in addition to the body's weight."""
    body_mass: float = 0.402
    """Transducer body mass (kg), used when ``preload > 0``."""
    body0: float = 0.0
    """Initial body (horn rest) position (m), used when ``preload > 0``."""
    bodydot0: float = 0.0
    """Initial body velocity (m/s), used when ``preload > 0``."""
    body_weight_carried: bool = False
    """True: the arm carries the transducer body's weight, which is then not applied to the free
    body; the static load on the rock is ``preload + (M + m) g`` instead of
    ``preload + (body_mass + M + m) g``.  Used when ``preload > 0``."""
    # solver and output
    duration: float = 0.1
    """Simulated time after t0 (s)."""
    max_events: int = 1_000_000
    """Cap on the number of recorded events."""
    max_wall_s: float = 600.0
    """Cap on the wall-clock time (s)."""
    zeno_time_s: float = 1e-7
    """A chatter whose remaining geometric series lasts less than this (s) is summed to its
    accumulation point and followed by sticking."""
    sample_dt: Optional[float] = None
    """Spacing of the dense trajectory samples (s); None: 1 / (16 f); 0: event instants only."""
    max_samples: int = 2_000_000
    """Cap on the number of trajectory samples (the simulation itself goes on)."""
    search_window: Optional[float] = None
    """Length of the window each step searches for the next event (s); None: 64 horn periods
    (0.01 s for a still horn).  Fixed for the run, so that the end time enters no event."""
    horn: str = "prescribed"
    """"prescribed": the tip vibrates as ``u0 cos(2 pi f t)`` whatever the impacts (M10);
    "oscillator": the tip is the transducer's working mode, a driven, damped oscillator that
    the impacts and contacts act on (docs/model.md 5.5, (M44)); ``u0`` is then unused."""
    horn_modal_mass: float = 0.022
    """Oscillator horn: modal mass m_h of the tip (kg) (``transducer.bvd_equivalent``)."""
    horn_modal_stiffness: float = 2.26e8
    """Oscillator horn: modal stiffness k_h of the tip (N/m)."""
    horn_modal_damping: float = 1.0
    """Oscillator horn: modal damping c_h of the tip (N s/m), > 0."""
    horn_force: float = 0.0
    """Oscillator horn: amplitude Phi V0 of the drive force on the mode (N) at frequency f."""
    horn_q0: Optional[float] = None
    """Oscillator horn: initial modal displacement q (m); None: with ``horn_qdot0`` None, the
    steady forced response at t0."""
    horn_qdot0: Optional[float] = None
    """Oscillator horn: initial modal velocity q' (m/s); None: the steady forced response."""
    kernel: str = "auto"
    """The event solver :mod:`ultradrill_cli.impact_kernel` (:func:`kernel`): "aot" compiled
    ahead of time, "numba" numba's JIT (both need numba, else ``ValueError``), "python" the very
    same functions uncompiled, "auto" the first of these that can run.  All paths are tested to
    agree event by event."""

    def oscillator_start(self) -> tuple[float, float]:
        """(q, q') of the oscillator horn at t0: ``horn_q0``, ``horn_qdot0``, or where both are
        None the steady response ``Phi V0 / |k_h - m_h w^2 + i c_h w|`` lagging the drive by
        ``atan2(c_h w, k_h - m_h w^2)`` (docs/model.md (M45))."""
        w = TWO_PI * self.f
        den = complex(self.horn_modal_stiffness - self.horn_modal_mass * w * w,
                      self.horn_modal_damping * w)
        z = self.horn_force / den * complex(math.cos(w * self.t0), math.sin(w * self.t0))
        if self.horn_q0 is None and self.horn_qdot0 is None:
            return z.real, (1j * w * z).real
        return (self.horn_q0 or 0.0), (self.horn_qdot0 or 0.0)

    @property
    def mass_ratio(self) -> float:
        """mu = M / m."""
        return self.stem_mass / self.block_mass

    def validate(self) -> None:
        """Raise ``ValueError`` for parameters that do not describe a valid case."""
        if self.mode not in ("paper", "rock"):
            raise ValueError(f"mode must be 'paper' or 'rock', got {self.mode!r}")
        if self.kernel not in KERNELS:
            raise ValueError(f"kernel must be one of {', '.join(map(repr, KERNELS))}, "
                             f"got {self.kernel!r}")
        if self.horn not in ("prescribed", "oscillator"):
            raise ValueError(f"horn must be 'prescribed' or 'oscillator', got {self.horn!r}")
        if self.horn == "oscillator":
            for name in ("horn_modal_mass", "horn_modal_stiffness", "horn_modal_damping"):
                v = getattr(self, name)
                if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                    raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
            for name in ("horn_force", "horn_q0", "horn_qdot0"):
                v = getattr(self, name)
                if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v)):
                    raise ValueError(f"{name} must be a finite number, got {v!r}")
        finite = ["u0", "f", "block_mass", "alpha1", "alpha2", "gravity", "spring_force", "t0",
                  "x0", "xdot0", "ydot0", "rock_stiffness", "preload", "body_mass", "body0",
                  "bodydot0", "duration", "max_wall_s", "zeno_time_s"]
        for name in finite:
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
        for name in ("y0", "rock_unloading_stiffness", "rock_surface", "sample_dt"):
            v = getattr(self, name)
            if v is not None and (not isinstance(v, (int, float)) or not math.isfinite(v)):
                raise ValueError(f"{name} must be a finite number or None, got {v!r}")
        if self.u0 < 0 or self.f < 0:
            raise ValueError("u0 and f must be >= 0")
        if self.block_mass <= 0:
            raise ValueError("block_mass must be > 0")
        if not (self.stem_mass > 0):
            raise ValueError("stem_mass must be > 0 (math.inf: fixed stem)")
        if not (0 <= self.alpha1 <= 1 and 0 <= self.alpha2 <= 1):
            raise ValueError("alpha1 and alpha2 must lie in [0, 1]")
        if self.duration < 0 or self.max_wall_s <= 0 or self.zeno_time_s < 0:
            raise ValueError("duration, zeno_time_s must be >= 0 and max_wall_s > 0")
        if self.max_events < 1 or self.max_samples < 0:
            raise ValueError("max_events must be >= 1, max_samples >= 0")
        if self.search_window is not None and not (math.isfinite(self.search_window)
                                                   and self.search_window > 0):
            raise ValueError(f"search_window must be > 0 or None, got {self.search_window!r}")
        if self.sample_dt is not None and self.sample_dt < 0:
            raise ValueError("sample_dt must be >= 0")
        if self.mode == "rock":
            if math.isinf(self.stem_mass):
                raise ValueError("rock mode needs a finite stem_mass")
            if self.rock_stiffness <= 0:
                raise ValueError("rock_stiffness must be > 0")
            k2 = self.rock_unloading_stiffness
            if k2 is not None and k2 < self.rock_stiffness:
                raise ValueError("rock_unloading_stiffness must be >= rock_stiffness")
            if not self.rock_threshold >= 0:
                raise ValueError(f"rock_threshold must be >= 0, got {self.rock_threshold!r}")
        if self.preload < 0:
            raise ValueError("preload must be >= 0")
        if self.preload > 0 and self.body_mass <= 0:
            raise ValueError("body_mass must be > 0 when preload > 0")
        if self.preload > 0 and self.mode != "rock":
            raise ValueError("a pressed, free transducer body (preload > 0) needs mode='rock'")
        y0 = self.x0 if self.y0 is None else self.y0
        b0 = self.body0 if self.preload > 0 else 0.0
        if self.horn == "oscillator":
            u_start = b0 + self.oscillator_start()[0]
        else:
            u_start = b0 + self.u0 * math.cos(TWO_PI * self.f * self.t0)
        if not (self.x0 <= y0 <= u_start + 1e-13):
            raise ValueError(f"initial state violates x0 <= y0 <= u(t0): "
                             f"{self.x0} <= {y0} <= {u_start}")
        if math.isinf(self.stem_mass) and self.xdot0 != 0:
            raise ValueError("a fixed stem (stem_mass = inf) needs xdot0 = 0")


# ----------------------------------------------------------------------------------------------
# result
# ----------------------------------------------------------------------------------------------
@dataclass
class EventTable:
    """The free mass's event table (state after each event; z up from the horn tip's rest
    position, SI) and its dense samples: the columns every free-mass result has
    (:func:`views.impact_groups` stores them), the rigid stem's and the elastic one's."""

    t: np.ndarray
    kind: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    y: np.ndarray
    ydot: np.ndarray
    impulse: np.ndarray
    energy_change: np.ndarray
    stem_energy_change: np.ndarray
    """Kinetic energy gained by the stem at the event (J)."""
    rock_peak_force: np.ndarray
    """At a ``rock_release``: the largest rock force of the contact episode it ends (N), exact
    (the stem on a rock branch moves harmonically); 0 at every other event."""
    udot: np.ndarray
    """Horn tip velocity at the event (m/s)."""
    horn_impulse: np.ndarray
    """Momentum the horn gives the block at the event (N s, +z): the impulse of ``horn``
    events, the horn's share of a ``pinch`` or of a ``stick`` on the horn; 0 otherwise."""
    rock_surface: np.ndarray
    """Rock surface (stem-top position at which the stem bottom touches it, m) after the event:
    it advances (decreases) at a ``rock_release`` that removes a blow's crushed depth."""
    t_samples: np.ndarray
    x_samples: np.ndarray
    y_samples: np.ndarray
    u_samples: np.ndarray


@dataclass
class ImpactResult(EventTable):
    """Event table (state after each event), dense samples and counters of one run.

    ``impulse``: for ``stem``, ``pinch`` and ``stick``-on-stem events the momentum change of the
    stem, M (xdot+ - xdot-) (N s, +z); for ``horn`` and ``stick``-on-horn events that of the
    block, m (ydot+ - ydot-); 0 for other events.  ``energy_change``: change of the total
    kinetic energy at the event (J, <= 0 unless the horn does work).
    """

    status: int
    message: str
    t_end: float
    n_events: int
    n_segments: int
    n_zeno: int
    wall_s: float
    mean_rock_force_n: float
    expected_rock_force_n: Optional[float]
    penetration_m: float
    max_penetration_m: float
    horn_impulse_n_s: float
    pinches: int = 0
    """Pinched phases entered (horn, block and stem carried together by the horn tip)."""
    pinched_time_s: float = 0.0
    """Time spent pinched (s)."""
    peak_pinch_force_n: float = 0.0
    """Largest horn-on-block contact force N_h while pinched (N)."""
    params: ImpactParams = field(repr=False, default=None)
    states: dict = field(repr=False, default_factory=dict)
    """Kernel states ``(P, S, IS)`` (copies): "start" (initial contacts classified), "end", one per
    time of ``simulate``'s ``marks`` (key: the time)."""

    @property
    def success(self) -> bool:
        return self.status == STATUS_OK

    def _ledger_figures(self, span: float) -> dict:
        """The run's advance of the rock and the closure of its energy ledger."""
        if "start" not in self.states:
            return {}
        led = self.ledger()
        return {"rock_advance_m": led["rock_advance_m"],
                "vibration_power_w": led["vibration_work_j"] / span if span > 0 else None,
                "rock_dissipation_power_w": led["rock_dissipation_j"] / span if span > 0
                else None,
                "energy_balance_error": led["balance_error"]}

    def ledger(self, since: Optional[float] = None) -> dict:
        """Energy ledger of the run from its start, or from the mark ``since``, to its end (J).

        Every term is computed on its own (docs/model.md (M52)): the vibration's work on the
        block and the losses at impacts are accumulated event by event by the solver, the work
        on the rock step by step along its branches, the rock's dissipation blow by blow from
        the law's closed form, and the works of gravity, the spring force and the preload and
        the kinetic and elastic energies from the states at both ends.
        ``balance_error`` is what is left of

            vibration + gravity + spring + preload - impact losses - rock work - d(kinetic)

        relative to the vibration's work; ``rock_error`` that of rock work = dissipation +
        d(elastic energy in the rock), relative to the rock work."""
        a = self.states["start"] if since is None else self.states[since]
        b = self.states["end"]
        return energy_ledger(self.params, a, b)

    def summary(self) -> dict:
        """JSON-serialisable summary figures (plain floats, ints, str; None when undefined)."""
        p = self.params
        stem = self.kind == "stem"
        horn = self.kind == "horn"
        n_stem, n_horn = int(stem.sum()), int(horn.sum())
        span = self.t_end - p.t0
        ts = self.t[stem]
        if n_stem >= 2:
            dts = np.diff(ts)
            f_mean = float((n_stem - 1) / (ts[-1] - ts[0])) if ts[-1] > ts[0] else None
            # delta method: spread of the rate from the spread of the intervals
            f_std = float(np.std(dts) / np.mean(dts) ** 2) if np.mean(dts) > 0 else None
        else:
            f_mean, f_std = None, None
        imp = -self.impulse[stem]
        de = self.stem_energy_change[stem]
        fbe = None
        if self.expected_rock_force_n is not None and self.expected_rock_force_n != 0:
            fbe = float((self.mean_rock_force_n - self.expected_rock_force_n)
                        / self.expected_rock_force_n)
        return {
            "status": int(self.status),
            "message": str(self.message),
            "mode": str(p.mode),
            "horn_amplitude_m": float(p.u0),
            "horn_frequency_hz": float(p.f),
            "simulated_time_s": float(span),
            "events": int(self.n_events),
            "stem_impacts": n_stem,
            "horn_impacts": n_horn,
            "zeno_accumulations": int(self.n_zeno),
            "first_event_time_s": float(self.t[0]) if self.n_events else None,
            "first_event_kind": str(self.kind[0]) if self.n_events else None,
            "stem_impact_frequency_hz": f_mean,
            "stem_impact_frequency_std_hz": f_std,
            "impulse_per_stem_impact_n_s": float(imp.mean()) if n_stem else None,
            "energy_per_stem_impact_j": float(de.mean()) if n_stem else None,
            "power_to_stem_w": float(de.sum() / span) if span > 0 else None,
            "penetration_m": float(self.penetration_m),
            "max_penetration_m": float(self.max_penetration_m),
            "mean_rock_force_n": float(self.mean_rock_force_n) if p.mode == "rock" else None,
            "expected_rock_force_n": (float(self.expected_rock_force_n)
                                      if self.expected_rock_force_n is not None else None),
            "force_balance_error": fbe,
            "pinches": int(self.pinches),
            "pinched_time_s": float(self.pinched_time_s),
            "peak_pinch_force_n": float(self.peak_pinch_force_n),
            **self._ledger_figures(span),
            **self._oscillator_summary(),
            "paper": paper.block("impact"),
        }

    def _oscillator_summary(self) -> dict:
        """The oscillator horn's figures over the whole run (none for a prescribed horn):
        ``horn_amplitude_m`` is then q's first-harmonic amplitude at the drive frequency."""
        if self.params.horn != "oscillator" or "end" not in self.states:
            return {}
        o = oscillator_ledger(self.states["start"], self.states["end"])
        return {"horn": "oscillator", "horn_amplitude_m": o["horn_amplitude_m"],
                "electrical_power_w": o["electrical_power_w"],
                "horn_damping_power_w": (o["damping_work_j"] / (self.t_end - self.params.t0)
                                         if self.t_end > self.params.t0 else None),
                "oscillator_error": o["oscillator_error"]}


# ----------------------------------------------------------------------------------------------
# the driver
# ----------------------------------------------------------------------------------------------
def kernel(name: str = "auto"):
    """The event solver's ``run_chunk``.

    ``"aot"``: compiled ahead of time (:mod:`ultradrill_cli.aot`, built on first use; no numba at
    run time); ``"numba"``: numba's JIT (compiled on first call, then from numba's cache);
    ``"python"``: the very same functions uncompiled; ``"auto"``: ahead of time when it can be
    built, else the JIT when numba can be imported, else Python."""
    if name not in KERNELS:
        raise ValueError(f"kernel must be one of {', '.join(map(repr, KERNELS))}, got {name!r}")
    if name in ("numba", "aot") and not compiling():
        raise ValueError(f"kernel={name!r} needs numba, which cannot be imported or is disabled "
                         "(NUMBA_DISABLE_JIT); install numba, or use kernel='python' or 'auto'")
    if name == "python" or not compiling():
        return python_twin(K.run_chunk)
    if name == "numba":
        return K.run_chunk.dispatcher()
    module = aot.ensure() if aot.enabled() else None
    if module is not None:
        return module.run_chunk
    if name == "aot":
        raise ValueError("kernel='aot': the free-mass solver could not be compiled ahead of time "
                         f"({aot.failure() or 'UDRILL_AOT=off'}); use kernel='numba' or 'auto'")
    return K.run_chunk.dispatcher()


def _initial_arrays(p: ImpactParams):
    """Parameter, float-state and integer-state arrays of the kernel for ``p``."""
    fixed = math.isinf(p.stem_mass)
    k2 = p.rock_unloading_stiffness if p.rock_unloading_stiffness is not None else p.rock_stiffness
    free = p.preload > 0
    # net external force on the free body besides the impacts (N, +z): the preload, its
    # weight unless the arm carries it, and the spring's reaction
    fb = -p.preload - p.spring_force - (0.0 if p.body_weight_carried else p.body_mass * p.gravity)
    sdt = p.sample_dt
    if sdt is None:
        sdt = 1.0 / (16.0 * p.f) if p.f > 0 else p.duration / 1000.0
    window = p.search_window
    if window is None:
        window = 64.0 / p.f if p.f > 0 else 0.01
    P = np.zeros(K.NP)
    P[K.P_M], P[K.P_MM], P[K.P_FIX] = p.block_mass, p.stem_mass, float(fixed)
    P[K.P_MU], P[K.P_G], P[K.P_F] = p.mass_ratio, p.gravity, p.spring_force
    P[K.P_W], P[K.P_ROCK] = TWO_PI * p.f, float(p.mode == "rock")
    never = math.isinf(p.rock_threshold)      # a threshold never reached: elastic rock
    P[K.P_K1], P[K.P_K2] = (k2, k2) if never else (p.rock_stiffness, k2)
    P[K.P_EL] = float(P[K.P_K1] == k2)
    P[K.P_FC] = 0.0 if never or P[K.P_EL] else p.rock_threshold
    P[K.P_DC] = P[K.P_FC] * (1.0 / k2 - 1.0 / P[K.P_K1])
    P[K.P_REMOVE] = float(p.rock_removal)
    P[K.P_S] = p.rock_surface if p.rock_surface is not None else p.x0
    P[K.P_FREE], P[K.P_MB], P[K.P_U0] = float(free), p.body_mass, p.u0
    P[K.P_A1], P[K.P_A2], P[K.P_ZENO] = p.alpha1, p.alpha2, p.zeno_time_s
    P[K.P_TEND], P[K.P_SDT], P[K.P_FB] = p.t0 + p.duration, sdt, fb
    P[K.P_MAXEV], P[K.P_MAXSAMP], P[K.P_H] = p.max_events, p.max_samples, window
    S = np.zeros(K.NS)
    S[K.S_T], S[K.S_X], S[K.S_XD] = p.t0, p.x0, p.xdot0
    S[K.S_Y], S[K.S_YD] = (p.x0 if p.y0 is None else p.y0), p.ydot0
    S[K.S_B], S[K.S_BD] = (p.body0, p.bodydot0) if free else (0.0, 0.0)
    S[K.S_PH] = (TWO_PI * p.f * p.t0) % TWO_PI
    S[K.S_NEXTS] = p.t0
    S[K.S_SURF] = P[K.P_S]
    if p.horn == "oscillator":
        P[K.P_OSC], P[K.P_U0] = 1.0, 0.0
        P[K.P_MH], P[K.P_KH] = p.horn_modal_mass, p.horn_modal_stiffness
        P[K.P_CH], P[K.P_FV] = p.horn_modal_damping, p.horn_force
        S[K.S_Q], S[K.S_QD] = p.oscillator_start()
    IS = np.zeros(K.NI, dtype=np.int64)
    IS[K.I_REL] = -1
    return P, S, IS


def simulate(params: ImpactParams, marks=()) -> ImpactResult:
    """Run the event-driven free-mass model.

    ``marks``: times (s) inside the run at which the solver's state is kept
    (``ImpactResult.states``), e.g. to start an energy ledger after a warm-up
    (:meth:`ImpactResult.ledger`).

    The kernel runs in chunks of steps; between chunks this driver checks the wall-time cap and
    grows the event and sample buffers.  Physical outcomes and caps are reported in ``status``
    / ``message`` (:data:`MESSAGES`); only invalid parameters raise ``ValueError``.
    """
    params.validate()
    run_chunk = kernel(params.kernel)
    p = params
    wall0 = time.perf_counter()
    P, S, IS = _initial_arrays(p)
    cap = max(4096, 2 * K.MARGIN)
    ev, ek = np.zeros((cap, K.NE)), np.zeros(cap, dtype=np.int64)
    smp = np.zeros((min(p.max_samples, 65536) if P[K.P_SDT] > 0 else 0, 4))
    status = STATUS_OK
    states = {}
    t_end = P[K.P_TEND]
    # the start is kept once the initial contacts are classified (a zero-length first call)
    stops = [p.t0] + sorted(float(t) for t in marks if p.t0 < t < t_end) + [t_end]
    P[K.P_TEND] = stops.pop(0)
    while True:
        code = run_chunk(P, S, IS, ev, ek, smp, 1 << 13)
        if code == K.RET_DONE:
            status = int(IS[K.I_STATUS])
            if stops and status == STATUS_OK and S[K.S_T] >= P[K.P_TEND]:
                # a mark: keep the state and go on (one step is split there; a Zeno
                # accumulation summed at an event may carry the state up to zeno_time past it)
                key = "start" if not states else float(P[K.P_TEND])
                states[key] = (P.copy(), S.copy(), IS.copy())
                P[K.P_TEND] = stops.pop(0)
                IS[K.I_DONE] = 0
                continue
            break
        if code == K.RET_GROW_EVENTS:
            n = int(IS[K.I_NEV])
            new = max(2 * ev.shape[0], n + K.MARGIN)
            ev2, ek2 = np.zeros((new, K.NE)), np.zeros(new, dtype=np.int64)
            ev2[:n], ek2[:n] = ev[:n], ek[:n]
            ev, ek = ev2, ek2
        elif code == K.RET_GROW_SAMPLES:
            n = int(IS[K.I_NSAMP])
            smp2 = np.zeros((min(max(2 * smp.shape[0], int(IS[K.I_NEED])), p.max_samples), 4))
            smp2[:n] = smp[:n]
            smp = smp2
        if time.perf_counter() - wall0 > p.max_wall_s:
            status = STATUS_WALL_TIME
            break
    states.setdefault("start", (P.copy(), S.copy(), IS.copy()))
    states["end"] = (P.copy(), S.copy(), IS.copy())
    return _result(p, P, S, IS, ev, ek, smp, status, time.perf_counter() - wall0, states)


def _result(p, P, S, IS, ev, ek, smp, status, wall, states) -> ImpactResult:
    n, ns = int(IS[K.I_NEV]), int(IS[K.I_NSAMP])
    t_final = float(S[K.S_T])
    span = t_final - p.t0
    mean_r = float(S[K.S_RIMP]) / span if span > 0 else 0.0
    h_imp = float(S[K.S_HIMP])
    expected = None
    if p.mode == "rock" and span > 0:
        m, M, g = p.block_mass, p.stem_mass, p.gravity
        if p.preload > 0:
            carried = 0.0 if p.body_weight_carried else p.body_mass
            expected = p.preload + (carried + M + m) * g
        else:
            expected = (M + m) * g - p.spring_force - h_imp / span
    message = MESSAGES[status].format(t=t_final, max_events=p.max_events,
                                      max_wall_s=p.max_wall_s)

    def col(j):
        return ev[:n, j].copy()

    return ImpactResult(
        t=col(K.E_T), kind=np.asarray(K.KIND_NAMES)[ek[:n]], x=col(K.E_X), xdot=col(K.E_XD),
        y=col(K.E_Y), ydot=col(K.E_YD), impulse=col(K.E_IMP), energy_change=col(K.E_DE),
        stem_energy_change=col(K.E_DES), rock_peak_force=col(K.E_FPK), udot=col(K.E_UD),
        horn_impulse=col(K.E_HIMP), rock_surface=col(K.E_SURF),
        t_samples=smp[:ns, 0].copy(), x_samples=smp[:ns, 1].copy(),
        y_samples=smp[:ns, 2].copy(), u_samples=smp[:ns, 3].copy(),
        status=status, message=message, t_end=t_final, n_events=n,
        n_segments=int(IS[K.I_NSEG]), n_zeno=int(IS[K.I_NZENO]), wall_s=wall,
        mean_rock_force_n=mean_r, expected_rock_force_n=expected,
        penetration_m=float(S[K.S_DR]), max_penetration_m=max(float(S[K.S_DMAX]), 0.0),
        horn_impulse_n_s=h_imp, pinches=int(IS[K.I_NPINCH]),
        pinched_time_s=float(S[K.S_PTIME]), peak_pinch_force_n=float(S[K.S_PPEAK]), params=p,
        states=states)


def _rock_energy(P, S, IS) -> tuple[float, float]:
    """(elastic energy held by the rock R^2 / 2 k2, energy dissipated so far) of a state (J)."""
    from .rock import episode_dissipation

    k, d_off, on = K.spring(P, S, IS)
    r = k * (S[K.S_SURF] - d_off - S[K.S_X]) if on else 0.0
    diss = float(S[K.S_DISS])
    if IS[K.I_BRANCH] == K.ROCK_LOAD and P[K.P_EL] == 0.0:
        # crushing in progress beyond the last turning point
        d = max(float(S[K.S_SURF] - S[K.S_X]), float(S[K.S_DMAX]))
        diss += episode_dissipation(d, P[K.P_K1], P[K.P_K2], P[K.P_FC]) - S[K.S_DEP]
    return (r * r / (2.0 * P[K.P_K2]) if on else 0.0), diss


def energy_ledger(p: ImpactParams, a, b) -> dict:
    """The energy ledger between two kernel states ``(P, S, IS)`` (see
    :meth:`ImpactResult.ledger`)."""
    Pa, Sa, ISa = a
    Pb, Sb, ISb = b
    fixed = Pa[K.P_FIX] != 0.0
    free = Pa[K.P_FREE] != 0.0

    def d(i):
        return float(Sb[i] - Sa[i])

    dx = 0.0 if fixed else d(K.S_X)
    db = d(K.S_B) if free else 0.0
    carried = p.body_weight_carried or not free
    g = p.gravity
    el_a, diss_a = _rock_energy(Pa, Sa, ISa)
    el_b, diss_b = _rock_energy(Pb, Sb, ISb)
    out = {
        "duration_s": d(K.S_T),
        "vibration_work_j": d(K.S_WVIB),
        "impact_losses_j": d(K.S_LIMP),
        "gravity_work_j": -g * (p.block_mass * d(K.S_Y) + (0.0 if fixed else p.stem_mass * dx)
                                + (0.0 if carried else p.body_mass * db)),
        "spring_work_j": p.spring_force * (dx - db),
        "preload_work_j": -p.preload * db if free else 0.0,
        "rock_work_j": d(K.S_WROCK),
        "rock_dissipation_j": diss_b - diss_a,
        "rock_elastic_change_j": el_b - el_a,
        "kinetic_change_j": float(K.kinetic(Pb, Sb) - K.kinetic(Pa, Sa)),
        "rock_advance_m": float(Sa[K.S_SURF] - Sb[K.S_SURF]),
    }
    resid = (out["vibration_work_j"] + out["gravity_work_j"] + out["spring_work_j"]
             + out["preload_work_j"] - out["impact_losses_j"] - out["rock_work_j"]
             - out["kinetic_change_j"])
    out["balance_residual_j"] = resid
    vib = out["vibration_work_j"]
    out["balance_error"] = abs(resid) / abs(vib) if vib else None
    rw = out["rock_work_j"]
    rock_resid = rw - out["rock_dissipation_j"] - out["rock_elastic_change_j"]
    out["rock_error"] = abs(rock_resid) / abs(rw) if rw else None
    if Pa[K.P_OSC] != 0.0:
        out.update(oscillator_ledger(a, b))
    return out


def oscillator_energy(P, S) -> float:
    """Energy of the oscillator horn's mode, m_h q'^2 / 2 + k_h q^2 / 2 (J)."""
    return float(0.5 * P[K.P_MH] * S[K.S_QD] ** 2 + 0.5 * P[K.P_KH] * S[K.S_Q] ** 2)


def oscillator_ledger(a, b) -> dict:
    """The oscillator horn between two kernel states (docs/model.md (M54)): the drive's work
    ``int Phi V0 cos(w t) q'`` (the motional electrical energy), the damping's
    ``int c_h q'^2``, the work the mode gives what the tip strikes or carries (the vibration
    work of the free-mass ledger) and the change of the mode's energy; ``oscillator_error`` is
    the relative residual of ``drive = damping + vibration + change``.  Over the span T:
    ``electrical_power_w`` the drive's work / T (the BVD circuit's C0 branch is lossless and
    adds only ``C0 V0^2 (cos^2 w t_b - cos^2 w t_a) / 2`` to the energy), and q's first
    harmonic, amplitude ``horn_amplitude_m = 2 |int q e^(-i w t)| / T`` and its lag behind the
    drive."""
    Pa, Sa, _ = a
    Pb, Sb, _ = b
    span = float(Sb[K.S_T] - Sa[K.S_T])
    drive = float(Sb[K.S_WDRV] - Sa[K.S_WDRV])
    damp = float(Sb[K.S_WDMP] - Sa[K.S_WDMP])
    vib = float(Sb[K.S_WVIB] - Sa[K.S_WVIB])
    de = oscillator_energy(Pb, Sb) - oscillator_energy(Pa, Sa)
    resid = drive - damp - vib - de
    qc = float(Sb[K.S_QC] - Sa[K.S_QC])
    qs = float(Sb[K.S_QS] - Sa[K.S_QS])
    return {
        "drive_work_j": drive,
        "damping_work_j": damp,
        "oscillator_energy_change_j": de,
        "oscillator_residual_j": resid,
        "oscillator_error": abs(resid) / abs(drive) if drive else None,
        "electrical_power_w": drive / span if span > 0 else None,
        "horn_amplitude_m": 2.0 * math.hypot(qc, qs) / span if span > 0 else None,
        "horn_lag_rad": math.atan2(qs, qc),
    }


# ----------------------------------------------------------------------------------------------
# independent reference: general-purpose integration with event location (tests, benchmark)
# ----------------------------------------------------------------------------------------------
def reference_solve_ivp(params: ImpactParams, n_events: int, rtol: float = 1e-12,
                        atol: float = 1e-15, method: str = "DOP853",
                        max_step: Optional[float] = None) -> tuple[np.ndarray, list]:
    """Event times of the same model integrated by ``scipy.integrate.solve_ivp``.

    An independent check of :func:`simulate`: the equations of motion are integrated
    numerically (no closed forms, no certified root search) and the impacts are located by
    ``solve_ivp``'s event functions; only the impact laws (eqs. 11, 15) are shared.  Covers the
    free block, a free stem, a fixed body and an elastic rock (k2 = k1); it stops early (fewer
    events) if sticking or a Zeno accumulation would be needed.  ``max_step`` (default a 32nd of
    the horn period) must stay short: the equations of motion are polynomial, so the integrator
    would otherwise step over whole horn periods and its sign-change event detection would miss
    horn impacts (a double sign change inside one step).

    Returns
    -------
    (t, kinds) of the first ``n_events`` events.
    """
    from scipy.integrate import solve_ivp

    p = params
    m, M, g, F, w, u0 = p.block_mass, p.stem_mass, p.gravity, p.spring_force, TWO_PI * p.f, p.u0
    k = p.rock_stiffness
    rock = p.mode == "rock"
    s = p.rock_surface if p.rock_surface is not None else p.x0
    if rock and p.rock_unloading_stiffness not in (None, p.rock_stiffness):
        raise ValueError("the reference covers elastic rock only")
    if p.preload > 0:
        raise ValueError("the reference covers a fixed body only")
    state = np.array([p.x0, p.xdot0, p.x0 if p.y0 is None else p.y0, p.ydot0], float)
    contact = rock and (s - p.x0 > 0 or (s == p.x0 and (p.xdot0 < 0
                                                       or (p.xdot0 == 0 and F < M * g))))
    t = p.t0
    t_end = p.t0 + p.duration
    if max_step is None:
        max_step = 1.0 / (32.0 * p.f) if p.f > 0 else np.inf

    def rhs(_t, z, c):
        r = k * (s - z[0]) if c else 0.0
        return [z[1], -g + (F + r) / M, z[3], -g]

    def ev_stem(_t, z, c):
        return z[2] - z[0]
    ev_stem.terminal, ev_stem.direction = True, -1

    def ev_horn(_t, z, c):
        return u0 * math.cos(w * _t) - z[2]
    ev_horn.terminal, ev_horn.direction = True, -1

    def ev_rock(_t, z, c):
        return (z[0] - s) if not c else (s - z[0])
    ev_rock.terminal, ev_rock.direction = True, -1

    times, kinds = [], []
    events = [ev_stem, ev_horn] + ([ev_rock] if rock else [])
    while len(times) < n_events and t < t_end:
        sol = solve_ivp(rhs, (t, t_end), state, method=method, rtol=rtol, atol=atol,
                        events=events, args=(contact,), max_step=max_step)
        if sol.status != 1:
            break
        hit = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
        te, i = min(hit)
        z = sol.y_events[i][0].copy()
        if te - t < 1e-13 and len(times) and kinds[-1] in ("stem", "horn") and i < 2:
            break                              # chatter: the reference cannot sum it
        if i == 0:
            z[1], z[3] = stem_impact(z[3], z[1], M / m, p.alpha2)
            z[2] = z[0]
            kind = "stem"
        elif i == 1:
            ud = -u0 * w * math.sin(w * te)
            z[3] = horn_impact(z[3], ud, p.alpha1)
            z[2] = u0 * math.cos(w * te)
            kind = "horn"
        else:
            kind = "rock_release" if contact else "rock_contact"
            contact = not contact
            z[0] = s
        times.append(te)
        kinds.append(kind)
        state, t = z, te
    return np.asarray(times), kinds


# ----------------------------------------------------------------------------------------------
# config wiring
# ----------------------------------------------------------------------------------------------
def params_from_config(cfg, horn) -> ImpactParams:
    """ImpactParams of a validated DrillConfig with the horn ``horn``: a
    :class:`PrescribedHorn` motion law or an :class:`OscillatorHorn`.

    The horn is an input: :func:`ultradrill_cli.drilling.horn_motion` resolves it from the
    config (``simulation.impact.u0``/``f``, or the transducer at the drive voltage)."""
    from .rock import blow_law

    s = cfg.simulation.impact
    osc = isinstance(horn, OscillatorHorn)
    u0 = 0.0 if osc else float(horn.amplitude_m)
    f = float(horn.frequency_hz)
    m = cfg.free_mass.mass
    stem_mass = s.mass_ratio * m if s.mass_ratio is not None else cfg.stem.mass_kg
    spring = s.spring_accel * stem_mass if s.spring_accel is not None else cfg.stem.spring_force
    ini = s.initial
    if s.sample_dt is None:
        max_samples = int(min(2_000_000, s.sample_window * 16 * f + 2))
    else:
        max_samples = int(min(2_000_000, s.sample_window / max(s.sample_dt, 1e-12) + 2))
    kw = dict(
        mode=s.mode, u0=u0, f=f, block_mass=m, stem_mass=stem_mass,
        alpha1=cfg.free_mass.alpha1, alpha2=cfg.free_mass.alpha2,
        gravity=cfg.environment.gravity, spring_force=spring,
        t0=ini.t0, x0=ini.x0, xdot0=ini.xdot0, y0=ini.y0, ydot0=ini.ydot0,
        duration=s.duration, max_events=s.max_events, max_wall_s=s.max_wall_s,
        zeno_time_s=s.zeno_time, sample_dt=s.sample_dt, max_samples=max_samples,
        kernel=s.kernel, body_weight_carried=s.body_weight_carried,
    )
    if osc:
        kw.update(horn="oscillator", horn_modal_mass=float(horn.modal_mass_kg),
                  horn_modal_stiffness=float(horn.modal_stiffness_n_m),
                  horn_modal_damping=float(horn.modal_damping_n_s_m),
                  horn_force=float(horn.force_n))
    if s.mode == "rock":
        from . import transducer

        law = blow_law(cfg)
        kw.update(rock_stiffness=law.k1, rock_unloading_stiffness=law.k2,
                  rock_threshold=law.threshold, rock_removal=True)
        if s.body_free and cfg.environment.preload > 0:
            kw.update(preload=cfg.environment.preload,
                      body_mass=transducer.build_model(cfg.transducer).mass)
    return ImpactParams(**kw)


def solve(cfg, horn) -> ImpactResult:
    """The free mass of a validated config driven by the horn motion ``horn`` (pure)."""
    return simulate(params_from_config(cfg, horn))
