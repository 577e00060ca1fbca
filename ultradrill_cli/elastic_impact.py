"""``udrill impact`` on the elastic stem: the free mass between the horn and a stem that
carries stress waves (``docs/model.md`` 5.7.3; issue 14).

The chain is solved by the rod solver (:mod:`ultradrill_cli.rod`), whose top is the free
mass's stage: the block in flight under gravity, the vibrating horn above it (the paper's
prescribed tip, eq. 6, with eq. 11 at its impacts), the block on the stem's top in direct
contact (M63) or behind a contact stiffness (M64) -- no restitution there: the waves make the
rebound --, the spring force and the stem's weight on the top, and the foot on the rock's
threshold law (M50) with removal and, by default, its radiation into the rock (M68). Exact
between events (d'Alembert along the rod, the ends' laws spectrally), so the cost grows with
the simulated time and with the events whose wave fronts are still ringing in the stem.

The transducer body is free or fixed as for the rigid stem (``simulation.impact.body_free``).
What it does not do yet (refused with the field to change): the oscillator horn, the paper
mode without rock, ``mass_ratio``; a pinch (the stem pushing the block up to the horn) is not
modelled as the rigid solver's pinched phase: the run stops there.

Coordinates of the result: as the rigid solver's, z up from the rock towards the transducer,
relative to the horn tip's rest position (``x`` the stem's top, ``y`` the block, ``u`` the
tip); the rod solver's run positions down the rod from the stem's top at the start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import paper
from .config import ConfigError
from .impact import EventTable

KINDS = {("top", "contact"): "stem", ("top", "separation"): "release", ("top", "horn"): "horn",
         ("foot", "contact"): "rock_contact", ("foot", "release"): "rock_release",
         ("foot", "crush"): "rock_crush", ("foot", "unload"): "rock_unload",
         ("foot", "retouch"): "rock_retouch",
         ("top", "horn_release"): "horn_release", ("top", "pinch"): "pinch"}
"""The rod solver's events as the free mass's event kinds: ``stem`` the block landing on the
stem's top, ``release`` its leaving it, ``horn_release`` its leaving the horn it rode,
``pinch`` the stem carrying it up to the horn (the exact solver stops there; on the lattice the
pinched phase begins); ``rock_retouch`` the foot back on the rock before it has sprung back
(the release before it undone: the blow goes on, :func:`rod._foot_event`).  On the lattice,
from the pinched phase, ``release`` is the top leaving
the block on the face and ``horn_release`` the face leaving it on the top."""

STATUS = {0: 0, 3: 1, 4: 2, 2: 4, 1: 2, 5: 3}
"""The rod solver's status -> the impact solver's (result.MESSAGES["impact"]); its piece cap
(1) is set out of reach and reported as the wall-time stop should it ever be met."""


def check_supported(cfg, command: str = "impact") -> None:
    """Refuse, with the fields to change, what the elastic chain does not model yet (in
    ``command``: its default solver, :func:`solver_of`)."""
    s = cfg.simulation.impact
    rows = []
    if s.mode != "rock":
        rows.append(("simulation.impact.mode", repr(s.mode), "rock with stem.model elastic "
                     "(the paper's literal mode has no rock for the stem's foot)"))
    if s.horn != "prescribed":
        rows.append(("simulation.impact.horn", repr(s.horn), "prescribed with stem.model "
                     "elastic (the oscillator horn on the elastic stem is not built yet)"))
    if s.mass_ratio is not None:
        rows.append(("simulation.impact.mass_ratio", repr(s.mass_ratio), "null with stem.model "
                     "elastic (the rod's mass comes from stem.length, diameter, material)"))
    y0 = s.initial.y0 if s.initial.y0 is not None else s.initial.x0
    if not y0 < 0:
        field = "y0" if s.initial.y0 is not None else "x0"
        rows.append((f"simulation.impact.initial.{field}", repr(y0),
                     "the block below the horn's rest position (< 0)"))
    if s.initial.y0 is not None and s.initial.y0 < s.initial.x0:
        rows.append(("simulation.impact.initial.y0", repr(s.initial.y0),
                     f"at or above the stem's top x0 = {s.initial.x0!r}"))
    if solver_of(cfg, command) == "lattice" and s.contact_stiffness is not None:
        why = ("null with simulation.impact.stem_solver lattice (direct contact only; the exact "
               "solver takes a contact stiffness")
        if s.stem_solver is None and command != "drill" and damped(cfg):
            why += ", with stem.damping none: the lattice is chosen for the damped stem"
        rows.append(("simulation.impact.contact_stiffness", repr(s.contact_stiffness),
                     why + ")"))
    if solver_of(cfg, command) == "exact" and damped(cfg):
        rows.append(("stem.damping", repr(cfg.stem.damping),
                     "none with simulation.impact.stem_solver exact (the exact rod solver is "
                     "lossless; material damping is built on the lattice)"))
    if rows:
        raise ConfigError(rows, "not supported on the elastic stem")


def solver_of(cfg, command: str = "impact") -> str:
    """The elastic stem's solver: ``simulation.impact.stem_solver``, or when null the exact
    rod solver for ``udrill impact`` and the lattice for ``udrill drill``."""
    given = cfg.simulation.impact.stem_solver
    if given is not None:
        return given
    return "lattice" if command == "drill" or damped(cfg) else "exact"


def damped(cfg) -> bool:
    """Whether the config's elastic stem has material damping (``stem.damping: material``
    and a material with ``q_m``): the lattice's (docs/model.md 5.7.5)."""
    return cfg.stem.damping == "material" and cfg.stem.material.q_m is not None


def rod_params(cfg, horn):
    """The chain of a validated config as a :class:`ultradrill_cli.rod.RodParams`, and the
    rock law, the force on the top, the foot's dashpot and how far the load sinks the stem
    into the rock at the start: ``(params, law, top_force_n, foot_damping_n_s_m, sink_m)``."""
    from .contact import radiation_damping, stem_rod
    from .rock import blow_law
    from .rod import Foot, RodParams, Top

    check_supported(cfg)
    s = cfg.simulation.impact
    ini = s.initial
    rod = stem_rod(cfg)
    g = cfg.environment.gravity
    law = blow_law(cfg)
    # the spring's force and the stem's weight, on the stem's top (the weight is a body force:
    # applied at the top, its static stress in the stem is left out, 0.2 N on 100 mm of steel)
    spring = (s.spring_accel * rod.mass if s.spring_accel is not None
              else cfg.stem.spring_force)
    force = spring + rod.mass * g
    preload = force if 0.0 < force < law.threshold else 0.0
    # the stem starts at rest on the rock, sunk into it by its load (the rigid stem's
    # equilibrium: the rock's surface stays where the top is x0 with the rock unloaded)
    sink = preload / law.k2
    top0 = ini.x0 - sink
    # the block on the stem as the rigid solver puts it (at x0: so its flight to the horn is
    # the rigid solver's), a hair above the sunk top
    y0 = ini.y0 if ini.y0 is not None else ini.x0
    damping = (radiation_damping(cfg.stem.diameter / 2, cfg.rock.youngs_modulus,
                                 cfg.rock.poisson_ratio, cfg.rock.density)
               if s.foot_radiation else 0.0)
    f = float(horn.frequency_hz)
    # the transducer body pressed towards the rock by the preload, the spring's reaction and
    # its weight unless the arm carries it (the rigid solver's, impact.params_from_config)
    body_mass, body_accel = 0.0, 0.0
    if s.body_free and cfg.environment.preload > 0:
        from .transducer import build_model

        body_mass = build_model(cfg.transducer).mass
        push = (cfg.environment.preload + spring
                + (0.0 if s.body_weight_carried else body_mass * g))
        body_accel = push / body_mass
    face0 = float(horn.amplitude_m) * math.cos(2 * math.pi * f * ini.t0)
    if not y0 < face0:
        field = "simulation.impact.initial.y0" if ini.y0 is not None else \
            "simulation.impact.initial.x0"
        raise ConfigError([(field, repr(y0), f"the block below the horn's face at t0, "
                            f"u0 cos(2 pi f t0) = {face0:.6g} m")],
                          "not supported on the elastic stem")
    top = Top(kind="mass", mass=cfg.free_mass.mass, velocity=-ini.ydot0, gap=max(y0 - top0, 0.0),
              gravity=g, horn_gap=-y0, restitution=cfg.free_mass.alpha1,
              horn_amplitude=float(horn.amplitude_m), horn_frequency=f,
              horn_phase=math.fmod(2 * math.pi * f * ini.t0, 2 * math.pi), force=force,
              zeno_time=s.zeno_time, body_mass=body_mass, body_acceleration=body_accel,
              contact_stiffness=(s.contact_stiffness if s.contact_stiffness is not None
                                 else math.inf))
    foot = Foot(kind="rock", k1=law.k1, k2=law.k2, threshold=law.threshold, removal=True,
                damping=damping)
    if preload == 0.0 and force > 0.0 and law.threshold > 0.0:
        raise ConfigError([("stem.spring_force", repr(cfg.stem.spring_force),
                            f"with the stem's weight below the rock's threshold "
                            f"{law.threshold:.4g} N (the stem starts at rest on the rock)")],
                          "not supported on the elastic stem")
    # null: 16 samples per horn period or per transit of the stem's waves, the finer
    dt = s.sample_dt if s.sample_dt is not None else min(1.0 / (16 * f), rod.transit_time / 16)
    params = RodParams(rod, top, foot, rod_velocity=-ini.xdot0, preload=preload,
                       duration=s.duration, max_events=s.max_events, max_wall_s=s.max_wall_s,
                       max_pieces=10 ** 15, keep_pieces=0.0, sample_dt=dt,
                       sample_until=min(s.duration, s.sample_window))
    return params, law, force, damping, sink


@dataclass
class ElasticImpactResult(EventTable):
    """The free mass on the elastic stem: the event table in the rigid solver's columns (state
    after each event, z up from the horn's rest position), dense samples over
    ``simulation.impact.sample_window`` and the run's figures.

    Column meanings that differ from the rigid solver's (:class:`impact.ImpactResult`): the
    block's contact with the stem is not an instant, so ``impulse`` and ``energy_change`` are
    the block's at ``horn`` events only (0 elsewhere) and ``stem_energy_change`` is 0;
    ``xdot`` is the stem top's velocity at the event (before a jump a landing makes)."""

    status: int
    message: str
    rock_force_samples: np.ndarray
    """The force of the stem's foot on the rock (N, compressive), on ``t_samples``."""
    top_force_samples: np.ndarray
    """The force between the block and the stem's top (N), on ``t_samples``."""
    figures: dict
    rod: object = field(repr=False, default=None)

    @property
    def success(self) -> bool:
        return self.status == 0

    @property
    def stem_impacts(self) -> np.ndarray:
        """Which events are stem impacts: the block landing on the stem after a flight of at
        least the stem's round trip ``2 tau`` since it last left it (or since the start);
        the shorter flights are the same blow's contacts again on the ringing top."""
        landing = self.kind == "stem"
        leaving = self.kind == "release"
        round_trip = 2 * self.figures["stem_transit_time_s"]
        # the last leaving at or before each event (at a landing: before it)
        last = np.maximum.accumulate(np.where(leaving, self.t, -math.inf))
        return landing & (self.t - last >= round_trip)

    @property
    def blow_ends(self) -> np.ndarray:
        """Which events end a blow: the foot's releases from the rock but those the foot
        comes back from before the rock has sprung back (``rock_retouch``: a lift inside the
        blow, the release undone, docs/model.md 5.7.3)."""
        from . import rod as R

        rock = np.flatnonzero(np.char.startswith(self.kind.astype(str), "rock_"))
        out = np.zeros(len(self.t), bool)
        out[rock[R.blow_ends(self.kind[rock], "rock_release", "rock_retouch")]] = True
        return out

    def summary(self) -> dict:
        """JSON-serialisable summary figures (plain floats, ints, str; None when undefined)."""
        stem = self.stem_impacts
        ts = self.t[stem]
        n_stem = int(stem.sum())
        f_mean = f_std = None
        if n_stem >= 2 and ts[-1] > ts[0]:
            dts = np.diff(ts)
            f_mean = float((n_stem - 1) / (ts[-1] - ts[0]))
            f_std = float(np.std(dts) / np.mean(dts) ** 2)
        releases = self.blow_ends
        peaks = self.rock_peak_force[releases]
        return {
            "status": int(self.status), "message": str(self.message), "mode": "rock",
            "stem_model": "elastic",
            **{k: self.figures[k] for k in ("horn_amplitude_m", "horn_frequency_hz",
                                            "simulated_time_s")},
            "events": int(len(self.t)),
            "stem_impacts": n_stem,
            "stem_contacts": int((self.kind == "stem").sum()),
            "horn_impacts": int((self.kind == "horn").sum()),
            "blows": int(releases.sum()),
            "first_event_time_s": float(self.t[0]) if len(self.t) else None,
            "first_event_kind": str(self.kind[0]) if len(self.t) else None,
            "stem_impact_frequency_hz": f_mean,
            "stem_impact_frequency_std_hz": f_std,
            "peak_rock_force_n": float(peaks.max()) if peaks.size else None,
            "mean_peak_rock_force_n": float(peaks.mean()) if peaks.size else None,
            **{k: v for k, v in self.figures.items()
               if k not in ("horn_amplitude_m", "horn_frequency_hz", "simulated_time_s")},
            "paper": paper.block("impact"),
        }


def solve(cfg, horn, progress=None, *, command: str = "impact",
          marks=()) -> ElasticImpactResult:
    """The free mass of a validated config on its elastic stem, driven by the prescribed horn
    ``horn`` (:class:`impact.PrescribedHorn`); pure but for ``progress(t_s, events)``, called
    about every 0.2 s of wall time on long runs.  ``command`` chooses the default solver
    (:func:`solver_of`); ``marks`` (s, the run's own time): the lattice's ledger is kept
    there too (the drill's warm-up).

    Raises :class:`ConfigError` (with the fields to change) for what the elastic chain does not
    model yet (:func:`check_supported`)."""
    import time

    from . import result as result_mod
    from . import rod as R

    params, law, force, damping, sink = rod_params(cfg, horn)
    s = cfg.simulation.impact
    t0, x_surface = s.initial.t0, s.initial.x0
    x0 = x_surface - sink       # the stem's top at the start
    wall = time.perf_counter()
    report = None if progress is None else (lambda t, n: progress(t0 + t, n))
    solver = solver_of(cfg, command)
    if solver == "lattice":
        from . import lattice

        cells = (s.stem_cells if s.stem_cells is not None
                 else lattice.default_cells(params.rod.transit_time))
        res = lattice.solve(params, cells=cells, quiet=s.stem_quiet, progress=report,
                            marks=[m - t0 for m in marks])
    else:
        res = R.solve(params, progress=report)
    wall = time.perf_counter() - wall
    rows = res.event_rows
    # KINDS by the rod solver's codes, [where, kind] (None: a pair it never makes)
    table = np.array([[KINDS.get((where, name)) for name in R.EVENT_NAMES]
                      for where in ("top", "foot")], dtype=object)
    kinds = table[rows[:, R.V_WHERE].astype(np.intp), rows[:, R.V_KIND].astype(np.intp)]
    if np.any(kinds == None):  # noqa: E711 (elementwise on an object array)
        raise ValueError("elastic_impact: an event the free mass has no kind for")
    top = res.event_where == "top"
    t = rows[:, R.V_T] + t0
    # the top's state at every event (at a foot event, from the top's pieces at its time)
    top_w, top_v = rows[:, R.V_TOP_W], rows[:, R.V_TOP_VEL]
    mass_v, mass_x = rows[:, R.V_TOP_MASS_V], rows[:, R.V_TOP_MASS_X]
    m = cfg.free_mass.mass
    a, w = float(horn.amplitude_m), 2 * math.pi * float(horn.frequency_hz)
    phase0 = params.top.horn_phase
    # the body's velocity at each event: the lattice records it (its pinched phase carries
    # the body on (M69)); the exact solver's from its top events' rows
    body_v = (rows[:, R.V_BODY_V] if solver == "lattice"
              else _body_at(rows[:, R.V_T], rows[top], params)[1])
    udot = -(body_v + a * w * np.sin(w * rows[:, R.V_T] + phase0))     # the face's, z up
    horn_ev = kinds == "horn"
    ydot_after = -mass_v
    # the block's velocity before a horn impact: in free flight since the top's event before
    # it (a horn impact or the block leaving the stem), or since the start
    last = np.maximum.accumulate(np.where(top, np.arange(len(t)), -1)) if len(t) else top
    before = np.concatenate([[-1], last[:-1]]).astype(int) if len(t) else np.zeros(0, int)
    v_prev = np.where(before >= 0, mass_v[np.maximum(before, 0)], params.top.velocity)
    t_prev = np.where(before >= 0, rows[np.maximum(before, 0), R.V_T], 0.0)
    if solver == "lattice":     # it records the block's velocity before each horn strike
        ydot_before = np.where(horn_ev, -rows[:, R.V_VALUE], ydot_after)
    else:
        ydot_before = np.where(horn_ev, -(v_prev + params.top.gravity
                                          * (rows[:, R.V_T] - t_prev)), ydot_after)
    impulse = np.where(horn_ev, m * (ydot_after - ydot_before), 0.0)
    de = np.where(horn_ev, 0.5 * m * (ydot_after ** 2 - ydot_before ** 2), 0.0)
    surface = _carry(~top, rows[:, R.V_SURFACE])
    peak = np.where(kinds == "rock_release", rows[:, R.V_PEAK], 0.0)

    smp = res.samples
    ts = smp.get("t", np.zeros(0))
    nothing = np.zeros(len(ts))

    span = float(res.t_win[-1]) if len(res.t_win) else 0.0
    led = res.ledger
    e0 = float(led["total_energy"][0]) if len(res.t_win) else 0.0
    drift = float(np.max(np.abs(led["total_energy"] - e0))) if len(res.t_win) else 0.0
    horn_work = float(led["horn_work"][-1]) if len(res.t_win) else 0.0
    # relative to the energy the run moved: the horn's work, or what there was at the start
    scale = max(horn_work, abs(e0), 0.5 * m * s.initial.ydot0 ** 2, 1e-300)
    figures = {
        "horn_amplitude_m": a, "horn_frequency_hz": float(horn.frequency_hz),
        "simulated_time_s": span,
        "rock_advance_m": float(res.counters["advance"]),
        "vibration_power_w": horn_work / span if span > 0 else None,
        "horn_loss_power_w": float(led["horn_loss"][-1]) / span if span > 0 else None,
        "rock_dissipation_power_w": float(led["dissipation"][-1]) / span if span > 0 else None,
        "radiated_power_w": float(led["radiated"][-1]) / span if span > 0 else None,
        "stem_damping_power_w": (float(led["rod_damping"][-1]) / span
                                 if span > 0 and "rod_damping" in led else 0.0),
        "stem_loss_factor": params.rod.loss_factor,
        "stem_damping_rate_1_s": params.rod.damping_rate,
        "mean_rock_force_n": res.counters["foot_impulse"] / span if span > 0 else None,
        "top_force_n": force,
        "energy_balance_error": drift / scale,
        "stem_impedance_n_s_m": params.rod.impedance,
        "stem_transit_time_s": params.rod.transit_time,
        "foot_damping_n_s_m": damping,
        "pieces": int(res.counters["pieces"]),
        "merged_breakpoints": int(res.counters["merged"]),
        "stem_solver": solver,
        "wall_s": wall,
    }
    if solver == "lattice":
        c = res.counters
        figures.update({"stem_cells": int(c["cells"]), "lattice_step_s": float(c["dt"]),
                        "lattice_steps": int(c["steps"]),
                        "quiet_steps": int(c["quiet_steps"]), "quiet_jumps": int(c["quiets"]),
                        "split_overflows": int(c["split_overflows"]),
                        "quiet_removed_j": float(led["quiet_removed"][-1])
                        if len(res.t_win) else 0.0})
    status = STATUS[res.status]
    why = res.message if res.status else None
    if why is not None and solver == "exact" and res.status in (2, 5):
        # what the exact solver stops at, the lattice models (its pinched phase, sticking)
        why += "; simulation.impact.stem_solver=lattice runs on past it (docs/model.md 5.7.4)"
    return ElasticImpactResult(
        status=status, message=result_mod.message("impact", status, why),
        t=t, kind=kinds, x=x0 - top_w, xdot=-top_v, y=x0 - mass_x, ydot=ydot_after,
        impulse=impulse, energy_change=de, stem_energy_change=np.zeros(len(t)),
        rock_peak_force=peak, udot=udot, horn_impulse=impulse,
        rock_surface=x_surface - surface,
        t_samples=ts + t0, x_samples=x0 - smp.get("top_w", nothing),
        y_samples=x0 - smp.get("mass_X", nothing),
        u_samples=a * np.cos(w * ts + phase0) - (smp["body_x"] if "body_x" in smp
                                                 else _body_at(ts, rows[top], params)[0]),
        rock_force_samples=smp.get("foot_N", nothing), top_force_samples=smp.get("top_N", nothing),
        figures=figures, rod=res)


def _body_at(ts: np.ndarray, top_rows: np.ndarray, params) -> tuple[np.ndarray, np.ndarray]:
    """The transducer body's displacement and velocity down the rod at the times ``ts`` (rod
    time), from the top's event rows: on its parabola from the last event before, or, while the
    block rides the horn, on the closed form of :func:`rod._body` (0 for a fixed body); at an
    event's own time, after it."""
    from . import rod as R

    top = params.top
    if top.body_mass == 0.0 or len(ts) == 0:
        return np.zeros(len(ts)), np.zeros(len(ts))
    ep = R._end_params(top, None)
    times = top_rows[:, R.V_T]
    idx = np.searchsorted(times, ts, side="right") - 1
    out, vel = np.empty(len(ts)), np.empty(len(ts))
    st = np.zeros(R.S_SIZE)
    for i in np.unique(idx):
        sel = idx == i
        if i < 0:
            st[R.S_BODY_X], st[R.S_BODY_V], st[R.S_PHASE], t_e = 0.0, 0.0, R.PH_FREE, 0.0
        else:
            row = top_rows[i]
            st[R.S_BODY_X], st[R.S_BODY_V] = row[R.V_BODY_X], row[R.V_BODY_V]
            st[R.S_PHASE], t_e = row[R.V_PHASE], row[R.V_T]
        out[sel], vel[sel] = R.python_twin(R._body)(ep, st, ts[sel] - t_e, ts[sel])
    return out, vel


def _carry(mask: np.ndarray, values: np.ndarray, start: float = 0.0) -> np.ndarray:
    """``values`` where ``mask``, else the last masked value before (``start`` before any)."""
    idx = np.where(mask, np.arange(len(mask)), -1)
    idx = np.maximum.accumulate(idx) if len(idx) else idx
    return np.where(idx >= 0, values[np.maximum(idx, 0)], start)
