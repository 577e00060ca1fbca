"""The whole chain, volts to mm/min (docs/model.md section 4): ``udrill drill``.

1. Transducer (section 1) at the drive voltage and its free resonance. The horn tip carries
   the free mass as a mechanical load. Its equivalent resistance is R = 2 P_h / (w u0)^2,
   P_h being the mean power the horn's vibration gives the block (the solver's energy
   ledger). ``horn: coupled`` solves u0 = V |H(R(u0))| for the tip amplitude u0 (bisection
   on log u0), H being the tip displacement per volt with that load. ``horn: config`` takes
   ``simulation.impact.u0``.
2. Free mass in rock mode (section 2) at that amplitude, on the rock's threshold law
   (docs/model.md 3.3, (M50)-(M52)) with removal inside the dynamics: every contact of the
   stem with the rock is a blow; virgin rock is elastic up to the crushing threshold
   F_c = beta F_ring (F_ring the ring-crack force), then crushes along a softer branch; on
   unloading the permanent penetration is the depth the blow removed, and when the stem
   leaves the rock the surface advances by it (the debris is cleared), so that the next blow
   meets virgin rock. The energy spent on crushing and fracture is the law's hysteresis: the
   rock gives back only its elastic part.
3. Rate = the rock surface's mean advance over the counted window, read from the dynamics;
   the energy ledger of the window (``ImpactResult.ledger``) closes term by term.

beta (``calibration.threshold_factor``) and kappa (``calibration.crushing_factor``, the
crushed zone's stiffness kappa a sigma_c) are the only constants fitted to the paper's
measured rates (Fig. 13), by :func:`fit` (``udrill drill --rock all --calibrate``): 2 global
constants for 6 rocks, with a leave-one-out fit for every rock.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from . import impact, paper, result, transducer
from .config import DrillConfig, rock_edit_configs, rock_library

ROCKS = ["red-brick", "sandstone", "melaleuca-stone", "marble", "green-rock", "granite"]


@dataclass
class Blows:
    """What the rock sees from one run of the free mass (SI), counted over the window after
    the warm-up: one blow per contact of the stem with the rock (``rock_contact`` to
    ``rock_release``), and the energy ledger of the window."""

    duration_s: float  # the counted window
    times_s: np.ndarray  # time of each blow's end (rock_release), from the window's start
    horn_power_w: float  # mean power the horn's vibration gives the block, over the window
    impact: impact.ImpactResult = field(repr=False)
    peak_forces_n: np.ndarray  # largest rock force of each contact
    removed_m: np.ndarray  # depth each blow removed (the surface's advance at its release)
    ledger: dict = field(default_factory=dict)  # impact.ImpactResult.ledger of the window
    stem_power_w: float = 0.0  # net kinetic energy the block gives the stem, per second
    stem_impacts: int = 0  # in the window
    threshold_n: float = 0.0  # the crushing threshold F_c of the rock law

    @property
    def rate_m_s(self) -> float:
        """Mean advance of the rock surface over the counted window (m/s)."""
        return self.ledger["rock_advance_m"] / self.duration_s if self.duration_s > 0 else 0.0


BATCHES = 8  # windows of a run for the batch-means standard error of its rate


def horn_motion(cfg: DrillConfig):
    """The horn of the free mass of a config.  Prescribed (:class:`impact.PrescribedHorn`):
    ``simulation.impact.u0`` and ``f``, and where they are null the transducer's tip
    amplitude at the drive voltage and its drive frequency (free transducer, section 1).
    ``simulation.impact.horn: oscillator``: :func:`oscillator_horn`.  The one place where the
    chain from the transducer to the free mass is resolved for ``udrill impact``."""
    s = cfg.simulation.impact
    if s.horn == "oscillator":
        return oscillator_horn(cfg)
    u0, f = s.u0, s.f
    if u0 is None or f is None:
        figs = transducer_figures(cfg)
        u0 = figs["tip_amplitude_m"] if u0 is None else u0
        f = figs["drive_frequency_hz"] if f is None else f
    return impact.PrescribedHorn(float(u0), float(f))


def oscillator_horn(cfg: DrillConfig, loaded_q: float | None = None) -> impact.OscillatorHorn:
    """The horn tip as the transducer's working mode (docs/model.md 5.5): modal mass and
    stiffness of the BVD equivalent at the tip (``transducer.bvd_equivalent``), the drive
    force Phi V0 at the peak drive voltage, at the drive frequency (``drive.frequency``, else
    the resonance; ``simulation.impact.f`` overrides it), and the modal damping of the loaded
    transducer, ``c_h = m_h w_s / Q`` with Q = ``calibration.loaded_q`` (or ``loaded_q``;
    null: the free transducer's)."""
    figs = transducer_figures(cfg)
    q = cfg.calibration.loaded_q if loaded_q is None else loaded_q
    mh, kh = figs["modal_mass_kg"], figs["modal_stiffness_n_m"]
    ch = figs["modal_damping_n_s_m"] if q is None else math.sqrt(kh * mh) / q
    f = cfg.simulation.impact.f or figs["drive_frequency_hz"]
    return impact.OscillatorHorn(mh, kh, ch, figs["force_factor_n_v"] * cfg.drive.peak_voltage,
                                 f)


def transducer_figures(cfg: DrillConfig) -> dict:
    """The free transducer's figures (``transducer.analyze``) of a config's transducer, drive
    and impedance settings, cached: every rock, band sample and fit run of a drill shares one
    transducer, as every case of a sweep over the free mass does (do not modify the dict)."""
    key = json.dumps([cfg.transducer.model_dump(mode="json"),
                      cfg.drive.model_dump(mode="json"),
                      cfg.simulation.impedance.model_dump(mode="json")], sort_keys=True)
    return _transducer_figures(key)


@lru_cache(maxsize=64)
def _transducer_figures(key: str) -> dict:
    """The free transducer's figures of a transducer + drive (JSON key; cached)."""
    from .config import DrillConfig

    tr, drive, imp = json.loads(key)
    cfg = DrillConfig.model_validate({"transducer": tr, "drive": drive,
                                      "simulation": {"impedance": imp}})
    return dict(transducer.analyze(cfg).figures)


def solve_impact(cfg: DrillConfig, progress=None):
    """``udrill impact``: the free mass of a config, its horn resolved by :func:`horn_motion`.

    docs/model.md section 2 (``stem.model: rigid``) or 5.7.3 (``elastic``:
    :func:`elastic_impact.solve`); pure: config in, result out.

    Parameters
    ----------
    cfg : DrillConfig
        A validated config; ``free_mass``, ``stem``, ``rock``, ``environment`` and
        ``simulation.impact`` are used (the transducer too when ``simulation.impact.u0`` or
        ``f`` is null).
    progress : callable, optional
        The elastic stem's long runs report ``progress(t_s, events)``; the rigid solver none.

    Returns
    -------
    ImpactResult or ElasticImpactResult
        Status 0 (end of the run reached) or the code of what stopped it
        (``result.MESSAGES["impact"]``), the event table, the sampled trajectories and
        ``summary()``.

    Raises
    ------
    ConfigError
        ``stem.model: elastic`` with what its chain does not model yet (the fields to change).
    """
    if cfg.stem.model == "elastic":
        from . import elastic_impact

        elastic_impact.check_supported(cfg)
        return elastic_impact.solve(cfg, horn_motion(cfg), progress=progress)
    return impact.solve(cfg, horn_motion(cfg))


def run_free_mass(cfg: DrillConfig, u0: float, f: float, horn=None) -> Blows:
    """The free mass at horn amplitude u0 and frequency f (or driven by the ``horn`` given, an
    :class:`impact.OscillatorHorn`), on the config's rock (pure).

    It runs ``simulation.drill.warmup`` + ``duration``; blows, powers, the rock's advance and
    the energy ledger are counted over the last ``duration`` only."""
    if cfg.stem.model == "elastic":
        return _elastic_blows(cfg, u0, f)
    d = cfg.simulation.drill
    p = impact.params_from_config(cfg, horn if horn is not None else impact.PrescribedHorn(u0, f))
    p = dataclasses.replace(p, duration=d.warmup + d.duration, sample_dt=0.0, max_samples=0)
    t_w = p.t0 + d.warmup
    res = impact.simulate(p, marks=(t_w,) if d.warmup > 0 else ())
    ledger = res.ledger(t_w if t_w in res.states else None)
    span = ledger["duration_s"]
    late = res.t >= t_w
    stem = (res.kind == "stem") & late
    stem_power = float(np.sum(res.stem_energy_change[stem]) / span) if span > 0 else 0.0
    ends = (res.kind == "rock_release") & late
    # depth removed by each blow: the surface's advance at its release
    idx = np.flatnonzero(ends)
    before = np.where(idx > 0, res.rock_surface[np.maximum(idx - 1, 0)], p.rock_surface
                      if p.rock_surface is not None else p.x0)
    removed = np.asarray(before - res.rock_surface[idx], float)
    return Blows(span, np.asarray(res.t[ends]) - t_w,
                 ledger["vibration_work_j"] / span if span > 0 else 0.0, res,
                 np.asarray(res.rock_peak_force[ends], float), removed, ledger, stem_power,
                 int(stem.sum()), p.rock_threshold)


def _elastic_blows(cfg: DrillConfig, u0: float, f: float) -> Blows:
    """:func:`run_free_mass` on the elastic stem (docs/model.md 5.7.3-5.7.4): the chain of
    ``udrill impact`` with ``stem.model: elastic`` (the lattice unless
    ``simulation.impact.stem_solver: exact``), run for the warm-up and the counted window;
    the blows are the foot's contacts with the rock, counted after the warm-up."""
    from . import elastic_impact

    d = cfg.simulation.drill
    s = cfg.simulation.impact
    run = cfg.model_copy(update={"simulation": cfg.simulation.model_copy(update={
        "impact": s.model_copy(update={"u0": u0, "f": f, "duration": d.warmup + d.duration,
                                       "sample_dt": 0.0})})})
    t_w = s.initial.t0 + d.warmup
    res = elastic_impact.solve(run, impact.PrescribedHorn(u0, f), command="drill",
                               marks=(t_w,) if d.warmup > 0 else ())
    led = res.rod.ledger
    # the ledger's row at the warm-up's end (on the lattice's grid, within a step of it)
    i_w = int(np.argmin(np.abs(res.rod.t_win + s.initial.t0 - t_w))) if d.warmup > 0 else 0
    t_w = float(res.rod.t_win[i_w] + s.initial.t0)
    span = float(res.rod.t_win[-1] - res.rod.t_win[i_w])

    def window(key):
        return float(led[key][-1] - led[key][i_w])

    late = res.t >= t_w
    ends = res.blow_ends & late
    idx = np.flatnonzero(ends)
    # what each blow removed: the surface's advance at its release (a lift inside the blow
    # is not a release: its retouch took the surface back)
    surface = res.rock_surface
    before = np.where(idx > 0, surface[np.maximum(idx - 1, 0)], s.initial.x0)
    removed = np.asarray(before - surface[idx], float)
    horn_work = window("horn_work")
    tot = led["total_energy"]
    ledger = {"duration_s": span, "rock_advance_m": float(removed.sum()),
              "vibration_work_j": horn_work, "impact_losses_j": window("horn_loss"),
              "rock_dissipation_j": window("dissipation"), "radiated_j": window("radiated"),
              "quiet_removed_j": window("quiet_removed"),
              "stem_damping_j": window("rod_damping") if "rod_damping" in led else 0.0,
              "balance_error": (abs(float(tot[-1] - tot[i_w])) / horn_work
                                if horn_work > 0 else None)}
    return Blows(span, np.asarray(res.t[ends]) - t_w, horn_work / span if span > 0 else 0.0,
                 res, np.asarray(res.rock_peak_force[ends], float), removed, ledger, 0.0,
                 int((res.stem_impacts & late).sum()), blow_law_threshold(cfg))


def blow_law_threshold(cfg: DrillConfig) -> float:
    """The crushing threshold F_c of the config's rock law (N)."""
    from .rock import blow_law

    return float(blow_law(cfg).threshold)


def elastic_figures(cfg: DrillConfig, run: RockRun) -> dict:
    """:func:`figures` on the elastic stem: the rate, the transducer's side and the blows;
    the rigid chain's ledger terms that have no counterpart (the stem's kinetic energy, the
    impacts' restitution at the stem) are left out, the foot's radiation is in."""
    b = run.blows
    led = b.ledger
    t = b.duration_s
    meas = run.measured_rate_mm_min
    rate = b.rate_m_s * 6e4
    p_el, p_h = run.electrical_power_w, b.horn_power_w
    crushed = b.removed_m > 0
    s = b.impact.summary()
    return {
        "rock": run.rock, "stem_model": "elastic", "stem_solver": s.get("stem_solver"),
        "stem_cells": s.get("stem_cells"),
        "rate_mm_min": rate, "rate_stderr_mm_min": rate_stderr(b),
        "measured_rate_mm_min": meas,
        "log_error": math.log(rate / meas) if meas and rate > 0 else None,
        "drive_voltage_v": run.drive_voltage_v, "configured_voltage_v": cfg.drive.peak_voltage,
        "power_at_configured_voltage_w": p_el * (cfg.drive.peak_voltage / run.drive_voltage_v)
        ** 2 if run.drive_voltage_v > 0 else None,
        "drive_frequency_hz": run.f, "horn_amplitude_m": run.u0,
        "load_resistance_n_s_m": run.load_resistance, "electrical_power_w": p_el,
        "transducer_loss_w": run.transducer_loss_w, "horn_power_w": p_h,
        "impact_loss_power_w": led["impact_losses_j"] / t if t > 0 else 0.0,
        "fracture_power_w": led["rock_dissipation_j"] / t if t > 0 else 0.0,
        "radiated_power_w": led["radiated_j"] / t if t > 0 else 0.0,
        "stem_damping_power_w": led["stem_damping_j"] / t if t > 0 else 0.0,
        "transducer_efficiency": p_h / p_el if p_el > 0 else None,
        "overall_efficiency": led["rock_dissipation_j"] / t / p_el if p_el > 0 and t > 0
        else None,
        "energy_balance_error": led["balance_error"],
        "stem_impact_frequency_hz": b.stem_impacts / t if t > 0 else None,
        "peak_force_per_blow_n": float(b.peak_forces_n.mean()) if b.peak_forces_n.size
        else None,
        "max_peak_force_n": float(b.peak_forces_n.max()) if b.peak_forces_n.size else None,
        "blow_frequency_hz": b.peak_forces_n.size / t if t > 0 else None,
        "threshold_force_n": b.threshold_n, "blows": int(b.peak_forces_n.size),
        "blows_above_threshold": int(np.count_nonzero(crushed)),
        "removed_per_blow_m": float(b.removed_m[crushed].mean()) if crushed.any() else 0.0,
        "counted_time_s": t, "stem_impacts": b.stem_impacts,
        "wall_s": s.get("wall_s"),
    }


def tip_per_volt(model: transducer.Model, f: float, resistance: float) -> tuple[float, complex]:
    """(tip displacement amplitude per volt, electrical impedance) with a resistive load."""
    loaded = dataclasses.replace(model, z_front=(model.z_front[0] + resistance,
                                                 model.z_front[1], model.z_front[2]))
    r = transducer.response(loaded, np.array([f]))
    return abs(r["v_tip"][0]) / (2 * math.pi * f), complex(r["z"][0])


def coupled_horn(cfg: DrillConfig, loaded_q: float | None = None):
    """(u0, f, load resistance, Blows, electrical power, transducer loss) of the free mass
    driven by the oscillator horn at the drive voltage (docs/model.md 5.5): the tip is the
    transducer's working mode, kicked by every impact, so its amplitude is whatever the drive
    sustains under the blows.  Over the counted window: u0 is q's first-harmonic amplitude at
    the drive frequency, the electrical power the drive force's work per second
    ``<Phi V(t) q'>`` (the BVD circuit's motional branch; its C0 branch is lossless), the
    transducer's loss the modal damping's ``<c_h q'^2>``, the load resistance (M32) that of
    the vibration's mean power."""
    horn = oscillator_horn(cfg, loaded_q)
    b = run_free_mass(cfg, 0.0, horn.frequency_hz, horn)
    led = b.ledger
    span = led["duration_s"]
    u0 = led["horn_amplitude_m"] or 0.0
    w = 2 * math.pi * horn.frequency_hz
    r_load = max(0.0, 2 * b.horn_power_w / (w * u0) ** 2) if u0 > 0 else 0.0
    p_el = led["electrical_power_w"] or 0.0
    loss = led["damping_work_j"] / span if span > 0 else 0.0
    return u0, horn.frequency_hz, r_load, b, p_el, loss


def fit_loaded_q(cfg: DrillConfig, target_m: float = 22e-6, lo: float = 30.0,
                 hi: float = 3000.0, rtol: float = 0.01) -> tuple[float, float]:
    """``calibration.loaded_q`` fitted to one measured number only: the Q at which the coupled
    horn's tip amplitude (:func:`coupled_horn`, the config's drive voltage read as configured)
    is ``target_m`` (the paper's 22 um), by bisection on log Q to ``rtol``.  Returns
    (Q, amplitude at Q).  The other measured number, 15 W, is left to be predicted.

    ``udrill``-free use:
    ``drilling.fit_loaded_q(load_config(None, ["simulation.drill.horn=coupled"])[0])``."""
    def amp(q):
        return coupled_horn(cfg, q)[0]

    a, b = math.log(lo), math.log(hi)
    if amp(lo) > target_m or amp(hi) < target_m:
        raise ValueError("the target amplitude is outside the bracket of Q")
    while b - a > rtol:
        mid = 0.5 * (a + b)
        if amp(math.exp(mid)) < target_m:
            a = mid
        else:
            b = mid
    q = math.exp(0.5 * (a + b))
    return q, amp(q)


def rate_stderr(blows: Blows) -> float | None:
    """Batch-means standard error of the rate (mm/min): the rock's advance in BATCHES equal
    windows of the run; their spread gives the error of the whole run's rate (the chaotic free
    mass makes blows irregular)."""
    t = blows.duration_s
    if t <= 0 or blows.removed_m.size == 0:
        return None
    win = np.minimum((blows.times_s / t * BATCHES).astype(int), BATCHES - 1)
    rates = np.bincount(win, weights=blows.removed_m, minlength=BATCHES) / (t / BATCHES)
    return float(np.std(rates, ddof=1) / math.sqrt(BATCHES)) * 6e4


@dataclass
class RockRun:
    """The chain on one rock: transducer, free mass, rock."""

    rock: str
    measured_rate_mm_min: float | None  # the rock config's: paper Fig. 13 for library rocks
    u0: float
    f: float
    load_resistance: float
    electrical_power_w: float
    blows: Blows = field(repr=False)
    drive_voltage_v: float = 0.0
    transducer_loss_w: float = 0.0  # mechanical (modal damping) + dielectric, on their own


def run_rock(cfg: DrillConfig) -> RockRun:
    """The chain for the config's rock, with the config's calibration constants."""
    if cfg.simulation.drill.horn == "coupled":
        u0, f, r_load, b, p_el, loss = coupled_horn(cfg)
        return RockRun(cfg.rock.name, cfg.rock.measured_rate_mm_min, u0, f, r_load, p_el, b,
                       cfg.drive.peak_voltage, loss)
    figs = transducer_figures(cfg)
    f = cfg.simulation.impact.f or figs["resonance_hz"]
    u0 = cfg.simulation.impact.u0 or figs["tip_amplitude_m"]
    b = run_free_mass(cfg, u0, f)
    r_load = max(0.0, 2 * b.horn_power_w / (2 * math.pi * f * u0) ** 2)
    model = transducer.build_model(cfg.transducer)
    h, z = tip_per_volt(model, f, r_load)
    # the voltage that sustains u0 under the load
    volts = u0 / h
    p_el = 0.5 * volts**2 * float(np.real(1 / z))
    return RockRun(cfg.rock.name, cfg.rock.measured_rate_mm_min, u0, f, r_load, p_el, b,
                   volts, transducer_losses(cfg, f, u0, volts))


def transducer_losses(cfg: DrillConfig, f: float, u0: float, volts: float) -> float:
    """Power the transducer itself dissipates (W), computed on its own: the working mode's
    modal damping at the tip's velocity amplitude, c_h (w u0)^2 / 2, plus the ceramic's
    dielectric loss, w C0 tan(delta) V^2 / 2 (BVD equivalent, docs/model.md 5.1)."""
    figs = transducer_figures(cfg)
    w = 2 * math.pi * f
    c_h = figs.get("modal_damping_n_s_m", math.nan)
    c0 = figs.get("bvd_c0_f", math.nan)
    tan_d = cfg.transducer.stack.material.tan_delta
    mech = 0.5 * c_h * (w * u0) ** 2 if math.isfinite(c_h) else math.nan
    diel = 0.5 * w * c0 * tan_d * volts**2 if math.isfinite(c0) else 0.0
    return mech + diel


def figures(cfg: DrillConfig, run: RockRun) -> dict:
    """All figures of one rock: the rate read from the dynamics (the rock surface's mean
    advance), the chain's powers and efficiencies, the energy ledger, beside the rock's
    measured rate (``measured_rate_mm_min``: the rock config's record, the paper's Fig. 13
    for the library rocks; not computed).  On the elastic stem: :func:`elastic_figures`."""
    if cfg.stem.model == "elastic":
        return elastic_figures(cfg, run)
    s = run.blows.impact.summary()
    b = run.blows
    led = b.ledger
    t = b.duration_s
    rate = b.rate_m_s * 6e4
    p_el, p_h = run.electrical_power_w, b.horn_power_w
    a = cfg.stem.diameter / 2
    area = math.pi * a * a
    diss = led["rock_dissipation_j"]
    advance = led["rock_advance_m"]
    # the rock law's own account of each blow: (F_max + F_c) d_r / 2 from the blows' peak
    # forces and removed depths (event table), against the solver's accumulated dissipation
    crushed = b.removed_m > 0
    law_diss = float(np.sum(0.5 * (b.peak_forces_n[crushed] + b.threshold_n)
                            * b.removed_m[crushed]))
    meas = run.measured_rate_mm_min
    p_diss = diss / t if t > 0 else 0.0
    k2 = b.impact.params.rock_unloading_stiffness or b.impact.params.rock_stiffness
    blow_energy = float(np.sum(b.peak_forces_n**2) / (2 * k2)) + diss
    out = {
        "rock": run.rock,
        "rate_mm_min": rate,
        "rate_stderr_mm_min": rate_stderr(b),
        "measured_rate_mm_min": meas,
        "log_error": math.log(rate / meas) if meas and rate > 0 else None,
        "drive_voltage_v": run.drive_voltage_v,
        "configured_voltage_v": cfg.drive.peak_voltage,
        "power_at_configured_voltage_w": p_el * (cfg.drive.peak_voltage / run.drive_voltage_v)
        ** 2 if run.drive_voltage_v > 0 else None,
        "drive_frequency_hz": run.f,
        "horn_amplitude_m": run.u0,
        "load_resistance_n_s_m": run.load_resistance,
        "electrical_power_w": p_el,
        "transducer_loss_w": run.transducer_loss_w,
        # the electrical side: input = horn's vibration power + the transducer's losses
        "electrical_balance_error": abs(p_el - p_h - run.transducer_loss_w) / p_el
        if p_el > 0 else None,
        "horn_power_w": p_h,
        "stem_power_w": b.stem_power_w,
        "impact_loss_power_w": led["impact_losses_j"] / t if t > 0 else 0.0,
        "rock_power_w": led["rock_work_j"] / t if t > 0 else 0.0,
        "fracture_power_w": p_diss,
        "transducer_efficiency": p_h / p_el if p_el > 0 else None,
        "free_mass_efficiency": blow_energy / t / p_h if p_h > 0 and t > 0 else None,
        # of the energy the blows put into the rock up to their peaks (elastic F^2 / 2 k2
        # returned, plus the dissipation), the part crushing and fracture keep
        "blow_power_w": blow_energy / t if t > 0 else 0.0,
        # the elastic energy the blows stored in the rock at their peaks, given back on
        # unloading
        "rock_returned_power_w": (blow_energy - diss) / t if t > 0 else 0.0,
        "removal_efficiency": diss / blow_energy if blow_energy > 0 else None,
        "overall_efficiency": p_diss / p_el if p_el > 0 else None,
        "specific_energy_j_m3": diss / (advance * area) if advance > 0 else None,
        "fracture_check_error": abs(law_diss - diss) / diss if diss > 0 else None,
        "energy_balance_error": led["balance_error"],
        "rock_energy_error": led["rock_error"],
        "ledger_j": {k: led[k] for k in ("vibration_work_j", "gravity_work_j", "spring_work_j",
                                         "preload_work_j", "impact_losses_j", "rock_work_j",
                                         "rock_dissipation_j", "rock_elastic_change_j",
                                         "kinetic_change_j", "balance_residual_j")},
        "stem_impact_frequency_hz": b.stem_impacts / t if t > 0 else None,
        "peak_force_per_blow_n": float(b.peak_forces_n.mean()) if b.peak_forces_n.size
        else None,
        "blow_frequency_hz": b.peak_forces_n.size / t if t > 0 else None,
        "threshold_force_n": b.threshold_n,
        "blows": int(b.peak_forces_n.size),
        "blows_above_threshold": int(np.count_nonzero(crushed)),
        "removed_per_blow_m": float(b.removed_m[crushed].mean()) if crushed.any() else 0.0,
        "counted_time_s": t,
        "stem_impacts": b.stem_impacts,
        "force_balance_error": s["force_balance_error"],
    }
    return out


@dataclass
class DrillResult:
    """``udrill drill``: one row of figures per rock, and the constants used."""

    rows: list[dict]
    threshold_factor: float
    crushing_factor: float
    calibration: dict | None = None
    status: int = 0  # result.MESSAGES["drill"]
    message: str = "ok"
    rock_edits: list[str] = field(default_factory=list)  # --rock-set ROCK.FIELD=VALUE
    judged: dict = field(default_factory=dict)  # top-level figures of the judging protocol

    def summary(self) -> dict:
        out = {"threshold_factor": self.threshold_factor,
               "crushing_factor": self.crushing_factor}
        if len(self.rows) == 1:
            # the computed figures; the rock's measured rate stays in its row (``rocks``),
            # labelled, and the paper's Fig. 13 rates are in the ``paper`` block
            out.update({k: v for k, v in self.rows[0].items() if k not in paper.MEASURED_COLUMNS})
        out["rocks"] = [dict(r) for r in self.rows]
        errs = [r["energy_balance_error"] for r in self.rows
                if r.get("energy_balance_error") is not None]
        out["energy_balance_error"] = max(errs) if errs else None
        out.update(self.judged)
        if len(self.rows) > 1:
            out["targets"] = verdict(self.rows)
        if self.calibration:
            out["calibration"] = self.calibration
        if self.rock_edits:
            out["rock_edits"] = list(self.rock_edits)
        out["paper"] = paper.block("drill")
        return out


def _with_rock(cfg: DrillConfig, rock: str) -> DrillConfig:
    from .config import validate

    raw = cfg.model_dump(mode="json")
    raw["rock"] = rock
    return validate(raw)


def with_constants(cfg: DrillConfig, beta: float, kappa: float) -> DrillConfig:
    """The config with the rock law's two fitted constants replaced."""
    cal = cfg.calibration.model_copy(update={"threshold_factor": float(beta),
                                             "crushing_factor": float(kappa)})
    return cfg.model_copy(update={"calibration": cal})


def band_rate(cfg: DrillConfig) -> float:
    """The rate (mm/min) of one sample of a prediction band (the config's constants)."""
    return figures(cfg, run_rock(cfg))["rate_mm_min"]


def _rate(cfg: DrillConfig, beta: float, kappa: float) -> float:
    return figures(cfg, run_rock(with_constants(cfg, beta, kappa)))["rate_mm_min"]


def _rate_case(case) -> float:
    cfg, beta, kappa = case
    return _rate(cfg, beta, kappa)


FIT_BETAS = tuple(np.round(np.arange(0.0, 9.01, 0.5), 10))
"""The threshold factors the fit scans by default (``simulation.drill.fit_beta_step``)."""


def fit(cfgs: list[DrillConfig], n_jobs: int = -1, betas=FIT_BETAS, kappa0: float = 3e4,
        tol: float = 0.01, rates=None) -> dict:
    """The two constants (threshold_factor beta, crushing_factor kappa) minimizing the sum of
    squared log errors of the rates of ``cfgs`` (each with a measured rate), the rates read
    from the dynamics (docs/calibration.md, "The fit").

    For each beta of ``betas``, kappa is the root of mean(log rate - log measured) = 0 (the
    stationary point of the cost in log kappa, the rates falling about as 1/kappa): secant
    iterations on log kappa, each running every rock, to ``tol``.  The best beta of the scan
    wins.  Runs go over the cores (:func:`parallel.map_calls`, the sweeps' pool).
    ``rates``: an optional cache {(rock, beta, kappa): rate} shared between fits."""
    return fit_many([cfgs], n_jobs, betas, kappa0, tol, rates)[0]


def fit_many(sets: list[list[DrillConfig]], n_jobs: int = -1, betas=FIT_BETAS,
             kappa0: float = 3e4, tol: float = 0.01, rates=None) -> list[dict]:
    """:func:`fit` on several sets of rocks at once, each on its own (the leave-one-out
    fits): their iterations advance in step, so that each runs its rocks in one batch of the
    pool with the others'."""
    from . import parallel

    cache = {} if rates is None else rates
    meas = [np.log([c.rock.measured_rate_mm_min for c in cfgs]) for cfgs in sets]
    lk = [{b: [math.log(kappa0)] for b in betas} for _ in sets]
    g = [{b: [] for b in betas} for _ in sets]
    done = [{} for _ in sets]

    def gap(n, b, k):
        r = np.array([cache[(c.rock.name, b, k)] for c in sets[n]])
        if np.any(r <= 0):
            return None, math.inf
        e = np.log(r) - meas[n]
        return float(np.mean(e)), float(np.sum(e**2))

    # secant on log kappa for every set and beta at once (one parallel batch per iteration)
    for _ in range(6):
        pairs = [(n, b, float(math.exp(lk[n][b][-1]))) for n in range(len(sets))
                 for b in betas if b not in done[n]]
        if not pairs:
            break
        todo = list({(c.rock.name, b, k): (c, b, k) for n, b, k in pairs for c in sets[n]
                     if (c.rock.name, b, k) not in cache}.values())
        for (c, b, k), r in zip(todo, parallel.map_calls(_rate_case, todo, jobs=n_jobs)):
            cache[(c.rock.name, b, k)] = r
        for n, b, k in pairs:
            gb, cost = gap(n, b, k)
            if gb is None:
                done[n][b] = (k, math.inf)
                continue
            g[n][b].append(gb)
            if abs(gb) < tol:
                done[n][b] = (k, cost)
                continue
            if len(g[n][b]) == 1:
                lk[n][b].append(lk[n][b][-1] + gb)          # rates ~ 1 / kappa
            else:
                slope = (g[n][b][-1] - g[n][b][-2]) / (lk[n][b][-1] - lk[n][b][-2])
                slope = slope if slope < -0.2 else -1.0
                lk[n][b].append(lk[n][b][-1] - gb / slope)
    out = []
    for n, cfgs in enumerate(sets):
        for b in betas:
            if b not in done[n]:
                k = float(math.exp(lk[n][b][len(g[n][b]) - 1])) if g[n][b] else kappa0
                done[n][b] = (k, gap(n, b, k)[1] if g[n][b] else math.inf)
        best = min(betas, key=lambda b: done[n][b][1])
        kappa, cost = done[n][best]
        if not math.isfinite(cost):
            raise ValueError("no threshold factor of the scan gives every rock a nonzero rate")
        out.append({"threshold_factor": float(best), "crushing_factor": float(kappa),
                    "cost": cost, "rocks": [c.rock.name for c in cfgs],
                    "rates_mm_min": [cache[(c.rock.name, best, kappa)] for c in cfgs]})
    return out


def calibrate(cfgs: list[DrillConfig], n_jobs: int = -1, **kw) -> dict:
    """The fit on every rock, and the leave-one-out fits: for each rock the two constants
    fitted on the others (its rate is then predicted with them, by ``analyze``)."""
    sets = [cfgs] + [[x for j, x in enumerate(cfgs) if j != i] for i in range(len(cfgs))]
    full, *loos = fit_many(sets, n_jobs, rates={}, **kw)
    loo = {c.rock.name: {"threshold_factor": fi["threshold_factor"],
                         "crushing_factor": fi["crushing_factor"]}
           for c, fi in zip(cfgs, loos)}
    return {"threshold_factor": full["threshold_factor"],
            "crushing_factor": full["crushing_factor"], "leave_one_out": loo,
            "data_key": data_key(cfgs)}


def data_key(cfgs: list[DrillConfig]) -> str:
    """A digest of what a calibration depends on besides its constants: the rocks, the stem,
    the free mass, the body, the horn and the durations (a stored leave-one-out fit is valid
    only for the same)."""
    import hashlib

    parts = []
    for c in cfgs:
        raw = c.model_dump(mode="json")
        parts.append({k: raw[k] for k in ("rock", "stem", "free_mass", "environment")})
        imp = dict(raw["simulation"]["impact"])
        if imp.get("horn") == "prescribed":
            del imp["horn"]          # the default: the digests of before the oscillator horn
        # the elastic stem's settings, at their defaults (the rigid stem: the drill's) leave
        # the digests of before them
        if parts[-1]["stem"].get("model") == "rigid":
            del parts[-1]["stem"]["model"]
            parts[-1]["stem"].pop("damping", None)      # the elastic stem's
            # the elastic stem's solver settings do not touch the rigid chain
            for key in ("stem_solver", "stem_cells", "stem_quiet"):
                imp.pop(key, None)
        else:
            if parts[-1]["stem"].get("damping") == "none":
                del parts[-1]["stem"]["damping"]    # lossless: the digests of before it
            if imp.get("stem_solver") == "lattice":
                imp["stem_solver"] = None   # null runs the lattice in the drill: the same chain
            if imp.get("stem_cells") is None:
                # the default resolution: the cells it gives, so that a change to its rule
                # (lattice.STEP_MAX) invalidates the fits made with it
                from . import lattice

                m = c.stem.material
                imp["stem_cells"] = lattice.default_cells(
                    c.stem.length / math.sqrt(m.youngs_modulus / m.density))
        if imp.get("foot_radiation") is True and imp.get("contact_stiffness") is None:
            del imp["foot_radiation"], imp["contact_stiffness"]
        parts[-1]["sim"] = {"drill": {k: raw["simulation"]["drill"][k]
                                      for k in ("horn", "duration", "warmup")},
                            "impact": imp}
    text = json.dumps(parts, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def analyze(cfg: DrillConfig, *, progress=None) -> DrillResult:
    """The chain for the config's rock, or for the rocks of ``simulation.drill.rocks``
    ('all': the library's). With ``simulation.drill.calibrate`` the two constants are fitted
    first, with leave-one-out fits; otherwise the config's are used, and the stored
    leave-one-out constants (``calibration.leave_one_out``) when they were fitted to the same
    data.  ``simulation.drill.rock_edits`` change one field of a library rock for this run (a
    sensitivity study).

    docs/model.md section 4; pure: config in, result out.

    Parameters
    ----------
    cfg : DrillConfig
        A validated config; ``simulation.drill`` and ``calibration`` choose the rocks, the
        durations and the constants.
    progress : callable, optional
        Told what runs: ``progress("fit", 0, n)`` before the fit of the constants to n rocks
        (``calibrate``), ``progress("rock", i, n, rock_name)`` before the run on each rock
        (the i-th of n, 1-based), ``progress("bands", done, total)`` as the prediction bands'
        runs finish (``done`` 0 before the first). It only reports; the result does not
        depend on it.

    Returns
    -------
    DrillResult
        Status 0, 1 (a free-mass run stopped early) or 2 (too few blows); ``summary()`` gives
        ``rate_mm_min`` with ``rate_stderr_mm_min`` and, per rock, the chain's figures.

    Raises
    ------
    ConfigError
        ``stem.model: elastic`` with what its drill does not run (the coupled horn, the
        fit of the constants, a contact stiffness on the lattice): the fields to change.
    """
    d = cfg.simulation.drill
    if cfg.stem.model == "elastic":
        _check_elastic_drill(cfg)
    rocks = all_rocks() if d.rocks == "all" else None if d.rocks is None else list(d.rocks)
    res = _analyze(cfg, rocks, d.calibrate, rock_edit_configs(cfg), progress=progress)
    res.rock_edits = list(d.rock_edits)
    return res


def _check_elastic_drill(cfg: DrillConfig) -> None:
    """Refuse, with the fields to change, what the drill does not run on the elastic stem."""
    from . import elastic_impact
    from .config import ConfigError

    rows = []
    d = cfg.simulation.drill
    if d.horn != "config":
        rows.append(("simulation.drill.horn", repr(d.horn), "config with stem.model elastic "
                     "(the oscillator horn on the elastic stem is not built)"))
    if rows:
        raise ConfigError(rows, "not supported by udrill drill")
    elastic_impact.check_supported(cfg, "drill")


def _analyze(cfg: DrillConfig, rocks: list[str] | None, calibrate_now: bool,
             rock_configs: dict[str, DrillConfig], *, progress=None) -> DrillResult:
    own = rock_configs
    if rocks is None:
        names, cfgs = [cfg.rock.name], [cfg]
    else:  # library rocks as they are (or as --rock-set edited them), whatever the config's
        names = rocks
        cfgs = [own[n] if n in own else _with_rock(cfg, n) for n in names]
    measured = all(c.rock.measured_rate_mm_min for c in cfgs)
    calib = None
    beta = cfg.calibration.threshold_factor
    kappa = cfg.calibration.crushing_factor
    if calibrate_now:
        if not measured or len(cfgs) < 3:
            raise ValueError("calibration needs three or more rocks with measured rates")
        step = cfg.simulation.drill.fit_beta_step
        if progress is not None:
            progress("fit", 0, len(cfgs))
        fitted = calibrate(cfgs, betas=tuple(np.round(np.arange(0.0, 9.0 + 1e-9, step), 10)))
        beta, kappa = fitted["threshold_factor"], fitted["crushing_factor"]
        calib = {"fitted": ["threshold_factor", "crushing_factor"], "source": "this run's fit",
                 **fitted}
    elif measured and len(cfgs) >= 3:
        stored = cfg.calibration.leave_one_out
        calib = {"fitted": ["threshold_factor", "crushing_factor"],
                 "source": "the config's calibration section", "threshold_factor": beta,
                 "crushing_factor": kappa}
        if stored and cfg.calibration.data_key == data_key(cfgs):
            calib["leave_one_out"] = {k: dict(v) for k, v in stored.items()}
            calib["data_key"] = cfg.calibration.data_key
        else:
            calib["leave_one_out_note"] = (
                "no leave-one-out: the stored leave-one-out constants were fitted to other "
                "data (rocks, stem, free mass or durations); run udrill drill --rock all "
                "--calibrate")
    cfgs = [with_constants(c, beta, kappa) for c in cfgs]
    runs = []
    for i, (name, c) in enumerate(zip(names, cfgs), 1):
        if progress is not None:
            progress("rock", i, len(cfgs), name)
        runs.append(run_rock(c))
    rows = [figures(c, r) for c, r in zip(cfgs, runs)]
    judged = {}
    if calib and calib.get("leave_one_out"):
        errs = []
        for c, row in zip(cfgs, rows):
            lo = calib["leave_one_out"].get(row["rock"])
            if lo is None:
                continue
            pred = _rate(c, lo["threshold_factor"], lo["crushing_factor"])
            row["loo_rate_mm_min"] = pred
            row["loo_log_error"] = (math.log(pred / row["measured_rate_mm_min"]) if pred > 0
                                    else None)
            errs.append(row["loo_log_error"])
        judged["loo_rms_log_error"] = (float(np.sqrt(np.mean(np.square(errs))))
                                       if errs and None not in errs else None)
    d = cfg.simulation.drill
    if len(cfgs) > 1 and (measured or d.band_samples > 0):
        from . import judging

        bands = None if progress is None else (lambda k, n: progress("bands", k, n))
        jd = judging.judge(rows, cfgs, band_rate, d.band_samples if len(cfgs) > 1 else 0,
                           d.band_seed, n_jobs=-1, progress=bands)
        for row in rows:
            row.update(jd["rocks"].get(row["rock"], {}))
        judged.update({k: v for k, v in jd.items()
                       if k not in ("rocks", "chain_loo_rms_log_error")})
    stopped = [(r.rock, r.blows.impact) for r in runs if r.blows.impact.status != 0]
    if stopped:
        rock, res = stopped[0]
        d = cfg.simulation.drill
        return DrillResult(rows, beta, kappa, calib, status=1, judged=judged,
                           message=result.message(
            "drill", 1, f"the free-mass run on {rock} stopped early ({res.message}); "
            f"{max(_simulated(res) - d.warmup, 0.0):.3g} s of the "
            f"{d.duration:g} s after the {d.warmup:g} s warm-up were counted"))
    few = [r["rock"] for r in rows if r["blows"] < 2 * BATCHES]
    if few:
        return DrillResult(rows, beta, kappa, calib, status=2, judged=judged,
                           message=result.message(
            "drill", 2, f"fewer than {2 * BATCHES} blows on {', '.join(few)} in the "
            f"{cfg.simulation.drill.duration:g} s counted: the rate and its error are not "
            "meaningful; lengthen simulation.drill.duration"))
    return DrillResult(rows, beta, kappa, calib, judged=judged)


def _simulated(res) -> float:
    """Simulated time a free-mass run reached (s), rigid or elastic."""
    if hasattr(res, "t_end"):
        return float(res.t_end - res.params.t0)
    return float(res.figures["simulated_time_s"])


def all_rocks() -> list[str]:
    lib = rock_library()
    return [r for r in ROCKS if r in lib] + sorted(set(lib) - set(ROCKS))


def verdict(rows: list[dict]) -> dict:
    """The model's accuracy targets against the paper's Fig. 13: every rock's rate within
    x2 of its measured rate, and the order right where measured rates differ by more than
    10 %."""
    within = all(r["log_error"] is not None and abs(r["log_error"]) <= math.log(2)
                 for r in rows if r["measured_rate_mm_min"])
    wrong = []
    for a in rows:
        for b in rows:
            ma, mb = a["measured_rate_mm_min"], b["measured_rate_mm_min"]
            if ma and mb and ma > 1.1 * mb and not a["rate_mm_min"] > b["rate_mm_min"]:
                wrong.append(f"{a['rock']} > {b['rock']}")
    return {"within_factor_2": within, "ordering_violations": wrong}
