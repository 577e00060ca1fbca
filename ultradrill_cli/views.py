"""How each solver's result maps onto HDF5 groups (names, units, dimensions). No I/O here."""

from __future__ import annotations

import numpy as np

from .store import Var


def impedance_groups(res) -> dict:
    """The ``/impedance`` group of an ImpedanceResult."""
    z = res.z
    coords = {
        "frequency": Var(res.frequency_hz, "Hz", ("frequency",), "frequency"),
        "position": Var(res.position_m, "m", ("position",),
                        "axial position from the transducer's back face"),
    }
    tip = res.displacement[-1]
    phase = np.conj(tip) / abs(tip) if abs(tip) > 0 else 1.0
    v = res.figures["drive_voltage_v"]
    variables = {
        "impedance_real": Var(z.real, "ohm", ("frequency",), "electrical input resistance"),
        "impedance_imag": Var(z.imag, "ohm", ("frequency",), "electrical input reactance"),
        "impedance_abs": Var(np.abs(z), "ohm", ("frequency",), "|Z|"),
        "impedance_phase": Var(np.degrees(np.angle(z)), "degree", ("frequency",), "phase of Z"),
        "conductance": Var((1 / z).real, "S", ("frequency",), "input conductance G"),
        "tip_velocity_per_volt": Var(np.abs(res.v_tip), "m s-1 V-1", ("frequency",),
                                     "horn tip velocity amplitude per volt"),
        "displacement_per_volt": Var((res.displacement * phase).real, "m V-1", ("position",),
                                     "axial displacement at resonance, in phase with the tip"),
        "displacement_at_drive": Var(np.abs(res.displacement) * v, "m", ("position",),
                                     "axial displacement amplitude at the drive voltage"),
        "stress_per_volt": Var((res.stress * phase).real, "Pa V-1", ("position",),
                               "axial stress at resonance (tensile positive), in phase with tip"),
        "stress_at_drive": Var(np.abs(res.stress) * v, "Pa", ("position",),
                               "axial stress amplitude at the drive voltage"),
    }
    return {"impedance": (coords, variables, res.summary())}


IMPACT_EVENT_COLUMNS = [
    ("t", "s", "event time"),
    ("kind", "", "event kind: horn, stem, stick, pinch, release, rock_contact, rock_release, "
                 "rock_unload, rock_load; on the elastic stem also rock_crush, rock_retouch "
                 "(the foot back on the rock before it sprang back: the blow goes on), "
                 "horn_release"),
    ("x", "m", "stem top position after the event"),
    ("xdot", "m s-1", "stem velocity after the event"),
    ("y", "m", "block position after the event"),
    ("ydot", "m s-1", "block velocity after the event"),
    ("impulse", "N s", "momentum change at the event (stem for stem impacts, block for horn)"),
    ("energy_change", "J", "change of the total kinetic energy at the event"),
    ("stem_energy_change", "J", "kinetic energy gained by the stem at the event"),
    ("rock_peak_force", "N", "at a rock_release: the largest rock force of the contact it ends"),
    ("udot", "m s-1", "horn tip velocity at the event"),
    ("horn_impulse", "N s", "momentum the horn gives the block at the event"),
]


def impact_groups(res) -> dict:
    """``/impact`` (trajectories on ``time``) and ``/impact/events`` (one column per dataset)."""
    traj_coords = {"time": Var(res.t_samples, "s", ("time",), "time")}
    traj = {
        "x": Var(res.x_samples, "m", ("time",), "stem top position x(t)"),
        "y": Var(res.y_samples, "m", ("time",), "impact block position y(t)"),
        "u": Var(res.u_samples, "m", ("time",), "horn tip position u(t)"),
    }
    if getattr(res, "rock_force_samples", None) is not None:     # the elastic stem's
        traj["rock_force"] = Var(res.rock_force_samples, "N", ("time",),
                                 "force of the stem's foot on the rock (elastic stem)")
        traj["top_force"] = Var(res.top_force_samples, "N", ("time",),
                                "force between the block and the stem's top (elastic stem)")
    ev_coords = {"event": Var(np.arange(len(res.t)), "1", ("event",), "event number")}
    events = {}
    for name, unit, desc in IMPACT_EVENT_COLUMNS:
        data = getattr(res, name)
        if name == "kind":
            data = np.asarray(data, dtype=object).astype(str).astype(object)
        events[name] = Var(data, unit, ("event",), desc)
    return {"impact": (traj_coords, traj, res.summary()),
            "impact/events": (ev_coords, events, None)}


def contact_groups(run) -> dict:
    """``/contact``: profiles on ``r_profile``, stresses on (``r``, ``z``) at the blow's peak
    force, the single blow on ``blow_time`` and the repeated blows (Fig. 11) on ``time``."""
    c = run.single
    sf = c.stress
    coords = {
        "r_profile": Var(c.r_profile_m, "m", ("r_profile",), "radius on the rock surface"),
        "r": Var(sf.r, "m", ("r",), "radius of the stress grid"),
        "z": Var(sf.z, "m", ("z",), "depth into the rock"),
        "blow_time": Var(c.blow.t, "s", ("blow_time",), "time from the start of the blow"),
        "time": Var(run.repeated.t, "s", ("time",), "time of the repeated blows"),
    }
    variables = {
        "pressure": Var(c.pressure_pa, "Pa", ("r_profile",), "contact pressure, eq. 17"),
        "displacement": Var(c.displacement_m, "m", ("r_profile",),
                            "vertical surface displacement, eq. 18 (Boussinesq)"),
        "blow_penetration": Var(c.blow.penetration, "m", ("blow_time",), "penetration"),
        "blow_force": Var(c.blow.force, "N", ("blow_time",), "contact force"),
        "penetration": Var(run.repeated.penetration, "m", ("time",),
                           "penetration over the repeated blows (Fig. 11)"),
        "force": Var(run.repeated.force, "N", ("time",), "contact force, repeated blows"),
    }
    if run.elastic is not None:
        e = run.elastic
        coords["elastic_time"] = Var(e.t, "s", ("elastic_time",),
                                     "time from the block's arrival on the elastic stem")
        variables["elastic_rock_force"] = Var(e.rock_force, "N", ("elastic_time",),
                                              "force at the rock, elastic stem")
        variables["elastic_top_force"] = Var(e.top_force, "N", ("elastic_time",),
                                             "force between block and stem top, elastic stem")
    for name, desc in (("sigma_r", "radial stress"), ("sigma_theta", "hoop stress"),
                       ("sigma_z", "axial stress"), ("tau_rz", "shear stress"),
                       ("sigma_1", "largest principal stress (tensile positive)")):
        variables[name] = Var(getattr(sf, name), "Pa", ("r", "z"), desc)
    return {"contact": (coords, variables, run.summary())}


#: descriptions of drill columns that are not computed figures
LONG_NAMES = {
    "measured_rate_mm_min": "measured drilling rate, not computed: the rock's record (the "
                            "paper's Fig. 13 for the library rocks)",
    "rate_band_mm_min": "prediction band: p05 and p95 of the rate over rocks drawn within "
                        "the published property ranges (docs/calibration.md)",
    "baseline_rate_mm_min": "baseline A sigma_c^-b fitted to the measured rates of the rocks",
    "baseline_loo_rate_mm_min": "baseline A sigma_c^-b fitted to the other rocks "
                                "(leave-one-out)",
}
#: drill columns of two values per rock, (p05, p95), on a ``quantile`` dimension
BAND_COLUMNS = ("rate_band_mm_min",)


def drill_groups(res) -> dict:
    """``/drill``: one row per rock on the ``rock`` dimension; summary figures as attrs."""
    from .store import unit_of_figure

    rows = res.rows
    coords = {"rock": Var(np.arange(len(rows)), "1", ("rock",), "rock number")}
    variables = {"rock_name": Var(np.array([r["rock"] for r in rows], dtype=object), "",
                                  ("rock",), "rock")}
    for key, value in rows[0].items():
        if key in BAND_COLUMNS:
            coords["quantile"] = Var(np.array([0.05, 0.95]), "1", ("quantile",),
                                     "quantile of the prediction band")
            data = np.array([[np.nan, np.nan] if r.get(key) is None else
                             [np.nan if v is None else float(v) for v in r[key]]
                             for r in rows], float)
            variables[key] = Var(data, unit_of_figure(key), ("rock", "quantile"),
                                 LONG_NAMES[key])
            continue
        if key == "ledger_j" and isinstance(value, dict):
            # the energy ledger of each rock's counted window, term by term (J)
            for term in value:
                data = np.array([float(r[key][term]) for r in rows])
                variables[f"ledger_{term}"] = Var(data, "J", ("rock",),
                                                  f"energy ledger: {term[:-2].replace('_', ' ')}")
            continue
        if key == "rock" or not (isinstance(value, (int, float)) or value is None):
            continue
        data = np.array([np.nan if r.get(key) is None else float(r[key]) for r in rows])
        variables[key] = Var(data, unit_of_figure(key), ("rock",), LONG_NAMES.get(key, key))
    return {"drill": (coords, variables, res.summary())}


def batch_groups(runs: list[dict], solver: str) -> dict:
    """The ``/batch`` group of a ``udrill batch`` run: one row per config on the ``run``
    dimension (``config`` path, ``status``, ``error``, ``summary_json``, and one column per
    numeric summary figure with its unit, NaN where a config has none)."""
    import json

    from .store import json_safe, unit_of_figure

    n = len(runs)
    figures: list[str] = []
    for r in runs:
        for k, v in r["summary"].items():
            if (isinstance(v, (int, float)) and not isinstance(v, bool) and k not in figures
                    and k != "status"):
                figures.append(k)
    coords = {"run": Var(np.arange(n), "1", ("run",), "index of the config, in the order given")}
    variables = {
        "config": Var(np.array([r["config"] for r in runs], dtype=object), "", ("run",),
                      "config file as given"),
        "status": Var(np.array([r["status"] for r in runs], dtype=np.int8), "1", ("run",),
                      "0 ok, 1 solver failure, 2 bad config, 3 exception"),
        "error": Var(np.array([r["error"] for r in runs], dtype=object), "", ("run",),
                     "error message"),
        "summary_json": Var(np.array([json.dumps(json_safe(r["summary"])) for r in runs],
                                     dtype=object), "", ("run",), "the run's summary, exactly"),
    }
    for k in figures:
        col = [r["summary"].get(k) for r in runs]
        variables[k] = Var(np.array([np.nan if not isinstance(v, (int, float)) or
                                     isinstance(v, bool) else float(v) for v in col]),
                           unit_of_figure(k), ("run",), k)
    failed = sum(1 for r in runs if r["status"] != 0)
    return {"batch": (coords, variables, {"solver": solver, "configs": n, "failed": failed})}
