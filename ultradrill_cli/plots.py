"""Figures drawn from stored results only (never by re-running a solver).

``plot_file(path)`` reads a result file's root attribute ``kind`` and writes its PNGs next to
it (``<stem>-<figure>.png``). Each figure also has its own public function that takes the data
read from the file and returns a matplotlib Figure, so tests can inspect the axes:

- impedance: ``impedance_figure`` (|Z| and phase vs frequency, the paper's Fig. 4),
  ``mode_shape_figure`` (displacement and stress along the transducer, nodal planes);
- impact: ``trajectories_figure`` (x, y, u vs time, the paper's Fig. 7),
  ``return_map_figure`` (horn phase at stem impact n+1 vs n);
- sweep: ``sweep_figure`` (one output: a curve over one parameter, a map over two, a
  coloured scatter for sampled designs) and ``sweep_overview_figure`` (the main outputs).

A new result kind is one more entry in ``PLOTTERS``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display, and no GUI toolkit needed on a cluster

import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from .config import field_unit as input_unit  # noqa: E402  (a config field's SI unit)
from .result import is_check  # noqa: E402  (a solver's check on itself)
from .store import text_of  # noqa: E402

DPI = 120
STYLE = {"font.size": 10, "axes.titlesize": 11, "axes.labelsize": 10, "legend.fontsize": 9,
         "axes.grid": True, "grid.alpha": 0.3}
TWO_PI = 2.0 * math.pi


# --------------------------------------------------------------------------- reading

@dataclass
class GroupData:
    """The arrays of one result group (``/impedance``, ``/impact``...), read into memory.

    ``arrays`` and ``units`` are keyed by the path below the group (``events/t``);
    ``summary`` is the group's ``summary_json``; ``config`` the resolved config of the run.
    """

    name: str
    arrays: dict[str, np.ndarray]
    units: dict[str, str]
    summary: dict
    config: dict = field(default_factory=dict)
    source: str = ""


def _read_config(f: h5py.File) -> dict:
    if "config" not in f:
        return {}
    try:
        return yaml.safe_load(text_of(f["config"][()])) or {}
    except yaml.YAMLError:
        return {}


def read_group(path: str | Path, group: str) -> GroupData:
    """Read ``/group`` of a result file: every dataset below it, its units, its summary."""
    arrays, units = {}, {}
    with h5py.File(path, "r") as f:
        if group not in f:
            raise ValueError(f"{path}: no group /{group} (a {f.attrs.get('kind', '?')!s} "
                             f"file has {', '.join(k for k in f if k != 'config')})")
        g = f[group]

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                data = obj[()]
                if data.dtype.kind in "OS":
                    data = np.array([text_of(v) for v in np.ravel(data)], dtype=object)
                arrays[name] = data
                units[name] = str(text_of(obj.attrs.get("units", "")))

        g.visititems(visit)
        summary = json.loads(text_of(g.attrs["summary_json"])) if "summary_json" in g.attrs \
            else {}
        config = _read_config(f)
    return GroupData(group, arrays, units, summary, config, str(path))


@dataclass
class SweepParam:
    """One swept parameter as plotted: numeric coordinates (SI) or categories."""

    name: str
    path: str
    values: np.ndarray  # per case: floats, or category indices for text values
    unit: str  # SI unit ("" for dimensionless or categories)
    categories: list[str] | None = None
    log: bool = False
    strengths_pa: list[float] | None = None  # rocks: each category's compressive strength


@dataclass
class SweepData:
    """The case table of a sweep file, ready to plot."""

    solver: str
    sample: str
    params: list[SweepParam]
    outputs: dict[str, np.ndarray]  # numeric summary figures, NaN where a case failed
    units: dict[str, str]
    status: np.ndarray
    source: str = ""
    #: a rock sweep: each case's measured rate (the rock's ``measured_rate_mm_min``, the
    #: paper's Fig. 13), NaN where the rock has none
    measured_rate_mm_min: np.ndarray | None = None

    @property
    def failed(self) -> np.ndarray:
        return self.status != 0


_NOT_OUTPUTS = {"case", "status", "seconds", "key", "error", "traceback", "summary_json"}


def read_sweep_data(path: str | Path) -> SweepData:
    """Read a sweep file's case table (``store.read_sweep``) and its plan."""
    from .store import read_sweep

    table = read_sweep(path)
    attrs = table.pop("_attrs")
    plan = json.loads(text_of(attrs.get("plan", "{}")) or "{}")
    with h5py.File(path, "r") as f:
        units = {k: str(text_of(v.attrs.get("units", ""))) for k, v in f["sweep"].items()
                 if isinstance(v, h5py.Dataset)}
    params = []
    for p in plan.get("params", []):
        col = table.get(f"input_{p['name']}")
        if col is None:
            continue
        params.append(_sweep_param(p, col))
    outputs = {}
    for name, col in table.items():
        if name in _NOT_OUTPUTS or name.startswith("input_") or name.startswith("paper_"):
            continue
        if col.dtype.kind in "fiu" and col.ndim == 1:
            outputs[name] = np.asarray(col, dtype=float)
    status = np.asarray(table.get("status", np.zeros(0)), dtype=int)
    measured = None
    if "rate_mm_min" in outputs and any(p.path == "rock" for p in params):
        measured = np.array([_measured_rate(s) for s in table.get("summary_json", [])],
                            dtype=float)
    return SweepData(str(text_of(attrs.get("solver", ""))), str(plan.get("sample", "grid")),
                     params, outputs, units, status, str(path), measured)


def _measured_rate(summary_json) -> float:
    """The measured rate of a drill case's rock (its summary's one row), NaN if none."""
    try:
        rows = json.loads(text_of(summary_json) or "{}").get("rocks") or []
        value = rows[0].get("measured_rate_mm_min") if len(rows) == 1 else None
        return float(value) if value is not None else math.nan
    except (ValueError, TypeError, AttributeError):
        return math.nan


def _sweep_param(p: dict, col: np.ndarray) -> SweepParam:
    if col.dtype.kind in "fiu":
        return SweepParam(p["name"], p["path"], np.asarray(col, dtype=float),
                          input_unit(p["path"]), log=bool(p.get("log")))
    # strings: quantities with units ("1e-05 m") or categories (rock names)
    from .units import registry

    ureg = registry()
    try:
        qs = [ureg.Quantity(str(v)).to_base_units() for v in col]
        unit = f"{qs[0].units:~}"
        if all(f"{q.units:~}" == unit for q in qs):
            return SweepParam(p["name"], p["path"], np.array([q.magnitude for q in qs], float),
                              unit.replace(" ", ""), log=bool(p.get("log")))
    except Exception:  # pint raises many kinds; all mean "not a quantity"
        pass
    cats = list(dict.fromkeys(str(v) for v in col))
    strengths = None
    if p["path"] == "rock":  # softest first, whatever the order of the cases
        from .config import _rock_key, rock_library, rocks_by_hardness

        cats = rocks_by_hardness(cats)
        lib = rock_library()
        strengths = [float(lib[_rock_key(c)]["compressive_strength"]) if _rock_key(c) in lib
                     else math.nan for c in cats]
    return SweepParam(p["name"], p["path"], np.array([cats.index(str(v)) for v in col], float),
                      "", categories=cats, strengths_pa=strengths)


# --------------------------------------------------------------------------- units on axes

_PRETTY = {"ohm": "Ω", "degree": "°", "mm min-1": "mm/min", "N m-1": "N/m", "m s-1": "m/s",
           "m s-1 V-1": "m/s per V", "m V-1": "m/V", "Pa V-1": "Pa/V", "1": "", "SI": "",
           "m/s**2": "m/s²", "m / s ** 2": "m/s²", "kg/m^3": "kg/m³"}
_PREFIXABLE = {"m", "Hz", "W", "J", "N", "s", "V", "Pa", "N s", "ohm", "F", "S"}
_PREFIXES = [(1e-12, "p"), (1e-9, "n"), (1e-6, "µ"), (1e-3, "m"), (1.0, ""), (1e3, "k"),
             (1e6, "M"), (1e9, "G")]


def pretty_unit(unit: str) -> str:
    """A unit as printed on an axis: ``ohm`` -> Ω, ``mm min-1`` -> mm/min."""
    return _PRETTY.get(unit, unit)


def scaled(values, unit: str) -> tuple[float, str]:
    """(factor, unit) so that values * factor are in a prefixed unit near 1..1000."""
    if unit not in _PREFIXABLE:
        return 1.0, pretty_unit(unit)
    v = np.asarray(values, dtype=float)
    v = np.abs(v[np.isfinite(v) & (v != 0)])
    if v.size == 0:
        return 1.0, pretty_unit(unit)
    top = float(np.max(v))
    scale, prefix = _PREFIXES[0]
    for s, p in _PREFIXES:
        if top >= s * 0.9995:
            scale, prefix = s, p
    if unit == "m" and prefix in ("k", "M", "G"):
        scale, prefix = 1.0, ""
    return 1.0 / scale, prefix + pretty_unit(unit)


def label(name: str, unit: str) -> str:
    """``name [unit]``, or just the name for a pure number."""
    u = pretty_unit(unit)
    return f"{name} [{u}]" if u else name


def _figure_unit(name: str) -> str:
    from .store import unit_of_figure

    return unit_of_figure(name)


def _title_of(name: str) -> str:
    return name


# --------------------------------------------------------------------------- impedance

def impedance_figure(data: GroupData) -> Figure:
    """|Z| (log) and phase of the electrical input impedance vs frequency (paper's Fig. 4),
    resonance (min |Z|) and antiresonance (max |Z|) marked."""
    a, s = data.arrays, data.summary
    f_khz = np.asarray(a["frequency"]) / 1e3
    with plt.rc_context(STYLE):
        fig, (ax_z, ax_p) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True,
                                         constrained_layout=True)
        ax_z.semilogy(f_khz, a["impedance_abs"], color="C0", lw=1.5, label="|Z|")
        ax_p.plot(f_khz, a["impedance_phase"], color="C1", lw=1.5, label="phase of Z")
        marks = [("resonance", s.get("resonance_hz"), s.get("min_impedance_ohm"), "C3"),
                 ("antiresonance", s.get("antiresonance_hz"), s.get("max_impedance_ohm"), "C2")]
        for name, f_hz, z_ohm, color in marks:
            if f_hz is None:
                continue
            for ax in (ax_z, ax_p):
                ax.axvline(f_hz / 1e3, color=color, ls="--", lw=1.0, gid=name,
                           label=f"{name} {f_hz:.1f} Hz" if ax is ax_z else None)
            if z_ohm is not None:
                ax_z.plot([f_hz / 1e3], [z_ohm], "o", color=color, ms=6)
                ax_z.annotate(f"{name}\n{f_hz:.0f} Hz, {z_ohm:.4g} Ω", (f_hz / 1e3, z_ohm),
                              textcoords="offset points", xytext=(8, -4 if name == "resonance"
                                                                  else -26),
                              fontsize=9, color=color)
        ref = s.get("paper") or {}
        if ref.get("resonance_hz") is not None and ref.get("min_impedance_ohm") is not None:
            # the paper's value, drawn apart from the computed marks
            ax_z.plot([ref["resonance_hz"] / 1e3], [ref["min_impedance_ohm"]], "x", ms=9,
                      mew=2, color="k", gid="paper_resonance",
                      label=f"paper Fig. 4 model: {ref['resonance_hz']:.0f} Hz, "
                            f"{ref['min_impedance_ohm']:g} Ω")
        ax_z.set_ylabel(label("|Z|", "ohm"))
        ax_z.set_title("Electrical input impedance")
        ax_z.legend(loc="upper left")
        ax_p.set_ylabel(label("phase of Z", "degree"))
        ax_p.set_xlabel(label("frequency", "kHz"))
        ax_p.set_ylim(-95, 95)
        ax_p.set_yticks([-90, -45, 0, 45, 90])
        fig.suptitle(_run_title(data), fontsize=9, color="0.35")
    return fig


def mode_shape_figure(data: GroupData) -> Figure:
    """Axial displacement and stress along the transducer at resonance (signed, in phase
    with the tip), at the drive voltage; nodal plane(s) marked."""
    a, s = data.arrays, data.summary
    x_mm = np.asarray(a["position"]) * 1e3
    v = s.get("drive_voltage_v")
    per = "at drive" if v is None else f"at {v:g} V"
    volts = 1.0 if v is None else float(v)
    disp = np.asarray(a["displacement_per_volt"]) * volts
    stress = np.asarray(a["stress_per_volt"]) * volts
    dk, du = scaled(disp, "m")
    sk, su = scaled(stress, "Pa")
    if v is None:
        du, su = du + "/V", su + "/V"
    nodes = s.get("nodal_planes_m") or ([s["nodal_plane_m"]] if s.get("nodal_plane_m")
                                        is not None else [])
    with plt.rc_context(STYLE):
        fig, (ax_u, ax_s) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True,
                                         constrained_layout=True)
        ax_u.plot(x_mm, disp * dk, color="C0", lw=1.8)
        ax_s.plot(x_mm, stress * sk, color="C3", lw=1.8)
        for ax in (ax_u, ax_s):
            ax.axhline(0.0, color="0.5", lw=0.8)
            for xn in nodes:
                ax.axvline(xn * 1e3, color="k", ls="--", lw=1.0, gid="nodal_plane",
                           label=f"nodal plane {xn * 1e3:.1f} mm" if ax is ax_u else None)
        ax_u.set_ylabel(label(f"displacement {per}", du))
        ax_s.set_ylabel(label(f"stress {per}", su))
        ax_s.set_xlabel(label("position from the back face", "mm"))
        f = s.get("drive_frequency_hz") or s.get("resonance_hz")
        ax_u.set_title("Mode shape" + (f" at {f:.0f} Hz" if f else "")
                       + " (tip displacement positive; tensile stress positive)")
        margin, part = s.get("stress_margin"), s.get("stress_margin_part")
        if margin is not None and math.isfinite(margin) and v is not None:
            limit = float(s["peak_stress_pa"]) * margin  # the limiting part's strength
            for sign in (1, -1):
                ax_s.axhline(sign * limit * sk, color="C1", ls=":", lw=1.2, gid="fatigue",
                             label=f"fatigue strength of {part} ±{limit / 1e6:.0f} MPa"
                             if sign > 0 else None)
            past = margin < 1
            ax_s.set_title(f"stress margin {margin:.2f} ({part})"
                           + (": PAST THE FATIGUE STRENGTH" if past else ""),
                           color="C3" if past else "k", fontsize=10)
            ax_s.legend(loc="best", fontsize=8)
        if nodes:
            ax_u.legend(loc="best")
        fig.suptitle(_run_title(data), fontsize=9, color="0.35")
    return fig


# --------------------------------------------------------------------------- impact

def horn_frequency_hz(data: GroupData) -> float | None:
    """The horn's vibration frequency of an impact run, u(t) = b + u0 cos(2 pi f t).

    From the summary or the config when stored there; otherwise (f taken from the transducer's
    drive frequency at run time) fitted to the stored u(t) samples: an FFT peak refined by
    least squares of a sinusoid on a slow quadratic drift (the body's motion).
    """
    for key in ("horn_frequency_hz", "drive_frequency_hz", "f_hz"):
        if data.summary.get(key):
            return float(data.summary[key])
    f_cfg = ((data.config.get("simulation") or {}).get("impact") or {}).get("f")
    if isinstance(f_cfg, (int, float)) and f_cfg > 0:
        return float(f_cfg)
    t, u = data.arrays.get("time"), data.arrays.get("u")
    if t is None or u is None or len(t) < 16:
        return None
    return _fit_frequency(np.asarray(t, float), np.asarray(u, float))


def _fit_frequency(t: np.ndarray, u: np.ndarray) -> float | None:
    from .roots import bounded_minimum

    order = np.argsort(t)
    t, u = t[order], u[order]
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        return None
    grid = np.arange(t[0], t[-1], dt)
    # second differences: the horn's u0 w^2 dwarfs the body's slow accelerations
    d2 = np.diff(np.interp(grid, t, u), 2)
    tg = grid[1:-1]
    if len(d2) < 8:
        return None
    spec = np.abs(np.fft.rfft((d2 - d2.mean()) * np.hanning(len(d2))))
    freqs = np.fft.rfftfreq(len(d2), dt)
    f0 = float(freqs[int(np.argmax(spec[1:]) + 1)])

    def residual(f):
        w = TWO_PI * f
        A = np.vstack([np.ones_like(tg), np.cos(w * tg), np.sin(w * tg)]).T
        coef, *_ = np.linalg.lstsq(A, d2, rcond=None)
        return float(np.sum((A @ coef - d2) ** 2))

    df = float(freqs[1])
    f, _, converged = bounded_minimum(residual, f0 - df, f0 + df, xatol=1e-7 * f0)
    return float(f) if converged else f0


def _events(data: GroupData) -> tuple[np.ndarray, np.ndarray, dict]:
    a = data.arrays
    kinds = np.asarray(a.get("events/kind", np.zeros(0, dtype=object))).astype(str)
    t = np.asarray(a.get("events/t", np.zeros(0)), dtype=float)
    return t, kinds, a


def trajectories_figure(data: GroupData) -> Figure:
    """Stem top x, block y and horn tip u vs time in mm and ms (the paper's Fig. 7), stem and
    horn impacts marked, over the sampled window only (``simulation.impact.sample_window``:
    the trajectories are stored there, the events over the whole run); below, a zoom on the
    horn impacts (on the first stem impacts when there is none) where the horn's cycles show."""
    a = data.arrays
    t_ms = np.asarray(a["time"]) * 1e3
    curves = [("x", "stem top x", "C0"), ("y", "block y", "C1"), ("u", "horn tip u", "C2")]
    te, kinds, _ = _events(data)
    stem, horn = kinds == "stem", kinds == "horn"
    f = horn_frequency_hz(data)
    sampled = (t_ms[0], t_ms[-1]) if len(t_ms) else (0.0, 0.0)
    te_ms = te * 1e3
    inside = (te_ms >= sampled[0]) & (te_ms <= sampled[1])
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 1, figsize=(9, 7), constrained_layout=True)
        lo, hi = _zoom_window(te_ms, stem & inside, horn & inside, sampled, f)
        for ax, window in zip(axes, (sampled, (lo, hi))):
            sel = (t_ms >= window[0]) & (t_ms <= window[1])
            for key, name, color in curves:
                ax.plot(t_ms[sel], np.asarray(a[key])[sel] * 1e3, color=color, lw=1.0,
                        label=name)
            stem_name = "stem landing" if "stem_contacts" in data.summary else "stem impact"
            for mask, col, name, marker, color in ((stem, "events/x", stem_name, "v", "C3"),
                                                   (horn, "events/y", "horn impact", "^", "C4")):
                keep = (te_ms[mask] >= window[0]) & (te_ms[mask] <= window[1])
                if np.any(keep):
                    ax.plot(te_ms[mask][keep], np.asarray(a[col])[mask][keep] * 1e3, marker,
                            ms=5, color=color, ls="none", gid=name.replace(" ", "_"),
                            label=(f"{name} ({int(keep.sum())} here, {int(mask.sum())} in "
                                   "the run)") if window is sampled else None)
            if window[1] > window[0]:
                ax.set_xlim(*window)
            ax.set_xlabel(label("time", "ms"))
            ax.set_ylabel(label("position", "mm"))
        mode = data.summary.get("mode", "")
        run_s = data.summary.get("simulated_time_s")
        span = (f"sampled {sampled[0]:.4g}-{sampled[1]:.4g} ms"
                + ((f" of a {run_s * 1e3:.4g} ms run" if run_s < 1 else f" of a {run_s:.4g} s run")
                   if run_s else ""))
        contacts = data.summary.get("stem_contacts")        # the elastic stem's landings
        axes[0].set_title(f"Free-mass trajectories ({mode} mode), {span}:\n"
                          f"{data.summary.get('stem_impacts', 0)} stem"
                          + (f" ({contacts} landings)" if contacts is not None else "")
                          + f", {data.summary.get('horn_impacts', 0)} horn impacts"
                          + ("" if contacts is not None else " in the run"))
        axes[0].legend(loc="best", ncol=2, fontsize=8)
        what = "horn impacts" if np.any(horn & inside) else "first stem impacts"
        axes[1].set_title(f"zoom on the {what}: {lo:.2f} to {hi:.2f} ms"
                          + (f" (horn at {f:.0f} Hz)" if f else ""))
        if not len(t_ms) or hi <= lo:
            axes[1].set_visible(False)
        fig.suptitle(_run_title(data), fontsize=9, color="0.35")
    return fig


def _zoom_window(te_ms, stem, horn, sampled, f) -> tuple[float, float]:
    """The zoom (ms): from 3 horn periods (or 4 % of the span, if more) before the first horn
    impact of the sampled window to as much after the last one within 20 ms of it, at least 40
    periods; without horn impacts the
    same around the first stem impact; clipped to the sampled window."""
    period_ms = 1e3 / f if f else (sampled[1] - sampled[0]) / 50 or 1.0
    marks = te_ms[horn] if np.any(horn) else te_ms[stem]
    if not len(marks):
        return sampled[0], min(sampled[1], sampled[0] + 40 * period_ms)
    first = marks.min()
    last = marks[marks <= first + 20.0].max()
    pad = max(3 * period_ms, 0.04 * (last - first))   # the first and last markers whole
    lo = max(sampled[0], first - pad)
    hi = min(sampled[1], max(last + pad, lo + 40 * period_ms))
    return lo, hi


def stem_impact_phases(data: GroupData) -> np.ndarray:
    """Phase of the horn cycle at each stem impact, in degrees in [0, 360):
    0 where the horn tip is at its highest (u = b + u0 cos(2 pi f t))."""
    te, kinds, _ = _events(data)
    f = horn_frequency_hz(data)
    if f is None:
        return np.zeros(0)
    return np.degrees((TWO_PI * f * te[kinds == "stem"]) % TWO_PI)


def return_map_figure(data: GroupData) -> Figure:
    """Return map of stem-impact phases: horn phase at stem impact n+1 vs at impact n.
    Periodic motion gives a few points, chaotic motion a cloud."""
    ph = stem_impact_phases(data)
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(6.5, 6), constrained_layout=True)
        ax.plot([0, 360], [0, 360], color="0.7", lw=0.8, ls="--")
        if len(ph) >= 2:
            sc = ax.scatter(ph[:-1], ph[1:], c=np.arange(len(ph) - 1), cmap="viridis", s=22,
                            gid="return_map")
            fig.colorbar(sc, ax=ax, label="impact number n", ticks=MaxNLocator(integer=True))
        else:
            ax.text(180, 180, f"{len(ph)} stem impact(s): no return map", ha="center",
                    va="center", fontsize=11, color="0.3")
        ax.set_xlim(0, 360)
        ax.set_ylim(0, 360)
        ax.set_xticks(range(0, 361, 90))
        ax.set_yticks(range(0, 361, 90))
        ax.set_aspect("equal")
        ax.set_xlabel(label("horn phase at stem impact n", "degree"))
        ax.set_ylabel(label("horn phase at stem impact n+1", "degree"))
        ax.set_title(f"Return map of stem impacts ({len(ph)} impacts)")
        fig.suptitle(_run_title(data), fontsize=9, color="0.35")
    return fig


# --------------------------------------------------------------------------- sweeps

MAIN_OUTPUTS = {
    "impedance": ["resonance_hz", "min_impedance_ohm", "k_eff", "q_m", "tip_amplitude_m",
                  "electrical_power_w"],
    "impact": ["stem_impact_frequency_hz", "impulse_per_stem_impact_n_s",
               "energy_per_stem_impact_j", "power_to_stem_w", "penetration_m", "horn_impacts"],
    "contact": ["contact_stiffness_n_m", "ring_crack_force_n", "peak_force_n",
                "penetration_per_blow_m", "energy_absorbed_j", "elastic_stem_peak_force_n",
                "elastic_stem_vibration_energy_j"],
    "drill": ["rate_mm_min", "stem_impact_frequency_hz", "power_to_stem_w"],
}


def sweep_outputs(sw: SweepData) -> list[str]:
    """Numeric outputs that vary over the finished cases (a quantity the sweep does not
    change, such as ``simulated_time_s``, is not a result of it, nor one that repeats a swept
    input), the solver's main ones first; with a single finished case, its finite outputs."""
    def varies(v):
        # a spread within 1e-9 of the magnitude is the solvers' own accuracy, not a result
        # (the elastic stem's peak force is independent of its length, computed to ~1e-12)
        f = v[np.isfinite(v)]
        return f.size > 1 and np.ptp(f) > 1e-9 * max(np.max(np.abs(f)), 1e-300)

    def echo(v):
        # the summary repeating a swept input (pressure_index_n of a pressure_index sweep):
        # a line of itself against itself, not a result
        return any(p.categories is None and v.shape == p.values.shape
                   and np.allclose(v, p.values, rtol=1e-12, atol=0.0, equal_nan=False)
                   for p in sw.params)

    finite = [k for k, v in sw.outputs.items() if np.any(np.isfinite(v)) and not echo(v)]
    single = max((int(np.isfinite(v).sum()) for v in sw.outputs.values()), default=0) <= 1
    have = finite if single else [k for k in finite if varies(sw.outputs[k])]
    main = [k for k in MAIN_OUTPUTS.get(sw.solver, []) if k in have]
    return main + [k for k in have if k not in main]


def _param_axis(ax, p: SweepParam, which: str) -> float:
    k, u = (1.0, "") if p.categories else scaled(p.values, p.unit)
    setter = ax.set_xlabel if which == "x" else ax.set_ylabel
    setter(label(p.name, u) if not p.strengths_pa
           else f"{p.name}, softest first (by compressive strength)")
    if p.categories:
        ticks = ax.set_xticks if which == "x" else ax.set_yticks
        names = p.categories if not p.strengths_pa else [
            f"{c} ({s / 1e6:.3g} MPa)" if math.isfinite(s) else c
            for c, s in zip(p.categories, p.strengths_pa)]
        ticks(range(len(p.categories)), names, rotation=30 if which == "x" else 0,
              ha="right", rotation_mode="anchor")
    elif p.log:
        (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    return k


def _is_grid(sw: SweepData) -> bool:
    if sw.sample != "grid" or len(sw.params) != 2:
        return False
    n0, n1 = (len(np.unique(p.values)) for p in sw.params)
    return n0 * n1 == len(sw.status) and n0 > 1 and n1 > 1


def draw_sweep(ax, sw: SweepData, output: str) -> None:
    """Draw one output of a sweep on ``ax``: a curve over one parameter, a map over a grid of
    two, a coloured scatter otherwise (sampled designs); failed cases marked with x."""
    y = np.asarray(sw.outputs[output], float)
    unit = sw.units.get(output) or _figure_unit(output)
    failed = sw.failed  # NaN in a finished case: a figure undefined there, left blank
    yk, yu = scaled(np.where(failed, np.nan, y), unit)
    ax.set_title(_title_of(output))
    if not sw.params:
        ax.text(0.5, 0.5, "no swept parameter recorded", transform=ax.transAxes, ha="center")
        return
    if len(sw.params) == 1:
        p = sw.params[0]
        xk = _param_axis(ax, p, "x")
        order = np.argsort(p.values, kind="stable")
        x, yy = p.values[order] * xk, y[order] * yk
        # a failed case's figures are not results: marked, not drawn
        ok = ~failed[order] & np.isfinite(yy)
        # categories (rocks) have no order: points, not a line
        ax.plot(x[ok], yy[ok], "o" if p.categories else "o-", color="C0", ms=5, lw=1.4,
                gid="response")
        ax.set_ylabel(label(output, yu))
        if p.categories and output == "rate_mm_min" and sw.measured_rate_mm_min is not None:
            _rates_beside_measured(ax, sw, p, yk)
        if np.any(failed):
            ax.plot(p.values[failed] * xk, np.zeros(int(failed.sum())), "x", color="C3", ms=8,
                    mew=2, transform=ax.get_xaxis_transform(), clip_on=False,
                    label=f"failed ({int(failed.sum())})", gid="failed")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=7)
        return
    px, py = sw.params[0], sw.params[1]
    xk = _param_axis(ax, px, "x")
    yk2 = _param_axis(ax, py, "y")
    ax.grid(False)
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.85")
    if _is_grid(sw):
        xs, ys = np.unique(px.values), np.unique(py.values)
        Z = np.full((len(ys), len(xs)), np.nan)
        ix = np.searchsorted(xs, px.values)
        iy = np.searchsorted(ys, py.values)
        Z[iy, ix] = np.where(failed, np.nan, y * yk)
        mesh = ax.pcolormesh(xs * xk, ys * yk2, np.ma.masked_invalid(Z), cmap=cmap,
                             shading="nearest", gid="map")
        ax.figure.colorbar(mesh, ax=ax, label=label(output, yu))
    else:
        ok = ~failed & np.isfinite(y)
        sc = ax.scatter(px.values[ok] * xk, py.values[ok] * yk2, c=y[ok] * yk, cmap=cmap, s=30,
                        gid="map")
        ax.figure.colorbar(sc, ax=ax, label=label(output, yu))
        if len(sw.params) > 2:
            ax.set_title(f"{_title_of(output)} (first 2 of {len(sw.params)} parameters)")
    if np.any(failed):
        ax.plot(px.values[failed] * xk, py.values[failed] * yk2, "x", color="C3", ms=9, mew=2,
                ls="none", label=f"failed ({int(failed.sum())})", gid="failed")
        ax.legend(loc="upper right")


def _rates_beside_measured(ax, sw: SweepData, p: SweepParam, yk: float) -> None:
    """A rock sweep's drilling rates: the computed ones (already drawn, here moved right
    and given ± 2 standard errors) beside the measured ones (the paper's Fig. 13, left), on a
    log axis since they span decades; a computed rate of 0 (no blow above the threshold)
    cannot sit on it and is marked at the bottom."""
    y = np.asarray(sw.outputs["rate_mm_min"], float) * yk
    meas = np.asarray(sw.measured_rate_mm_min, float) * yk
    ok = ~sw.failed & np.isfinite(y)
    pos, zero = ok & (y > 0), ok & ~(y > 0)
    has = np.isfinite(meas) & (meas > 0)
    for line in ax.get_lines():
        if line.get_gid() == "response":
            line.remove()
    dx = 0.12
    if np.any(has):
        ax.plot(p.values[has] - dx, meas[has], "s", color="0.45", ms=6, ls="none",
                gid="measured", label="measured (paper Fig. 13)")
    err = sw.outputs.get("rate_stderr_mm_min")
    ax.errorbar(p.values[pos] + dx, y[pos],
                yerr=None if err is None else 2 * np.asarray(err, float)[pos] * yk,
                fmt="o", color="C0", ms=5, capsize=3, lw=1, gid="response",
                label="udrill" + ("" if err is None else " ± 2 standard errors"))
    ax.set_yscale("log")
    positive = np.concatenate([y[pos], meas[has]])
    if positive.size:
        bottom = float(positive.min()) / 10
        ax.set_ylim(bottom, float(positive.max()) * 3)
        if np.any(zero):
            ax.plot(p.values[zero] + dx, np.full(int(zero.sum()), bottom * 1.25), "X",
                    color="C0", ms=8, ls="none", gid="zero_rate",
                    label="udrill rate 0 (no blow above the threshold)")
    ax.set_xlim(-0.6, len(p.categories) - 0.4)


def sweep_figure(sw: SweepData, output: str) -> Figure:
    """One output of a sweep (see ``draw_sweep``) as its own figure."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
        draw_sweep(ax, sw, output)
        fig.suptitle(_sweep_title(sw), fontsize=9, color="0.35")
    return fig


def sweep_overview_figure(sw: SweepData, outputs: list[str] | None = None) -> Figure:
    """A grid of the sweep's main outputs (up to 6; without ``outputs``, its checks left out:
    :func:`is_check`)."""
    outputs = (outputs or [k for k in sweep_outputs(sw) if not is_check(k)])[:6]
    n = max(1, len(outputs))
    cols = 1 if n == 1 else 2 if n <= 4 else 3
    rows = math.ceil(n / cols)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.6 * rows),
                                 constrained_layout=True, squeeze=False)
        for ax, name in zip(axes.flat, outputs):
            draw_sweep(ax, sw, name)
        for ax in list(axes.flat)[len(outputs):]:
            ax.set_visible(False)
        if not outputs:
            ax = axes.flat[0]
            ax.set_visible(True)
            ax.text(0.5, 0.5, f"no finished case ({int(sw.failed.sum())} failed)",
                    transform=ax.transAxes, ha="center", va="center", fontsize=12)
            ax.set_axis_off()
        fig.suptitle(_sweep_title(sw), fontsize=10)
    return fig


# --------------------------------------------------------------------------- titles

def _run_title(data: GroupData) -> str:
    name = data.config.get("name", "")
    return f"{Path(data.source).name}" + (f"  (config {name})" if name else "")


def _sweep_title(sw: SweepData) -> str:
    n, bad = len(sw.status), int(sw.failed.sum())
    names = ", ".join(p.name for p in sw.params)
    return (f"{Path(sw.source).name}: {sw.solver} sweep over {names} ({sw.sample}), "
            f"{n} cases, {bad} failed")


# --------------------------------------------------------------------------- files

def impedance_figures(path: Path) -> list[tuple[str, Figure]]:
    data = read_group(path, "impedance")
    return [("impedance", impedance_figure(data)), ("mode_shape", mode_shape_figure(data))]


def impact_figures(path: Path) -> list[tuple[str, Figure]]:
    data = read_group(path, "impact")
    figs = [("trajectories", trajectories_figure(data)), ("return_map", return_map_figure(data))]
    if "rock_force" in data.arrays:             # the elastic stem's
        figs.append(("rock_force", rock_force_figure(data)))
    return figs


def rock_force_figure(data: GroupData) -> Figure:
    """The elastic stem's forces against time over the sampled window: at the rock (the
    foot) and between block and stem top; below, the first blow from the block's landing for
    six round trips of the stem, where the stress waves' steps show."""
    a = data.arrays
    t_ms = np.asarray(a["time"]) * 1e3
    rock, top = np.asarray(a["rock_force"], float), np.asarray(a["top_force"], float)
    te, kinds, _ = _events(data)
    te_ms = te * 1e3
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 1, figsize=(9, 7), constrained_layout=True)
        # the first blow: from just before the block's first landing to six round trips on
        tau_ms = 1e3 * (data.summary.get("stem_transit_time_s") or 2e-5)
        landings = te_ms[(kinds == "stem") & (te_ms >= t_ms[0])] if len(t_ms) else []
        windows = [(t_ms[0], t_ms[-1]) if len(t_ms) else (0.0, 1.0)]
        if len(landings) and landings[0] < t_ms[-1]:
            windows.append((landings[0] - 0.25 * tau_ms, landings[0] + 12 * tau_ms))
        for ax, window in zip(axes, windows):
            sel = (t_ms >= window[0]) & (t_ms <= window[1])
            f_r, unit = scaled(np.concatenate([rock[sel], top[sel], [1.0]]), "N")
            ax.plot(t_ms[sel], rock[sel] * f_r, color="C3", lw=1.0, gid="rock_force",
                    label="at the rock (stem's foot)")
            ax.plot(t_ms[sel], top[sel] * f_r, color="C1", lw=0.8, alpha=0.8, gid="top_force",
                    label="block on the stem's top")
            ax.set_xlim(*window)
            ax.set_xlabel(label("time", "ms"))
            ax.set_ylabel(label("force", unit))
            ax.grid(True, alpha=0.3)
        s = data.summary
        peak = s.get("peak_rock_force_n")
        f_p, u_p = scaled(np.array([peak or 1.0]), "N")
        axes[0].set_title(f"Elastic stem: forces over the sampled window; {s.get('blows', 0)} "
                          "blows in the run" + (f", largest {peak * f_p:.3g} {u_p}" if peak
                                                else ""))
        if not len(t_ms):
            axes[0].text(0.5, 0.5, "no samples (simulation.impact.sample_dt: 0)",
                         transform=axes[0].transAxes, ha="center", va="center")
        axes[0].legend(loc="best", fontsize=8)
        if len(windows) > 1:
            axes[1].set_title(f"the first blow, from the block's landing: {windows[1][0]:.3f} to "
                              f"{windows[1][1]:.3f} ms (a round trip 2L/c = {2e3 * tau_ms:.1f} us)")
        else:
            axes[1].set_visible(False)
        fig.suptitle(_run_title(data), fontsize=9, color="0.35")
    return fig


def sweep_figures(path: Path) -> Iterator[tuple[str, Figure]]:
    # a generator: a sweep has a figure per output, each saved and closed before the next
    # one overview, then a figure of each of the solver's main outputs that the sweep varies
    # (not one per column: most are constant or follow from the main ones)
    sw = read_sweep_data(path)
    yield "overview", sweep_overview_figure(sw)
    outputs = sweep_outputs(sw)
    main = [k for k in MAIN_OUTPUTS.get(sw.solver, []) if k in outputs] or outputs[:1]
    for name in main:
        yield name, sweep_figure(sw, name)


def contact_profile_figure(data: GroupData) -> Figure:
    """Contact pressure (eq. 17) and surface displacement (eq. 18) against the radius."""
    a = data.arrays
    r = a["r_profile"] * 1e3
    fig, (ax_p, ax_u) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    fp, up = scaled(a["pressure"], "Pa")
    ax_p.plot(r, a["pressure"] * fp, color="C3", gid="pressure")
    ax_p.set_ylabel(label("contact pressure", up))
    fu, uu = scaled(a["displacement"], "m")
    ax_u.plot(r, a["displacement"] * fu, color="C0", gid="displacement")
    ax_u.set_ylabel(label("surface displacement u_z", uu))
    ax_u.set_xlabel(label("radius r", "mm"))
    radius = data.summary.get("radius_m")
    for ax in (ax_p, ax_u):
        ax.grid(True, alpha=0.3)
        if radius:
            ax.axvline(radius * 1e3, color="k", ls="--", lw=1, gid="contact_edge")
    s = data.summary
    ax_p.set_title(f"stem on {s.get('rock', '?')} at the blow's peak force "
                   f"{s.get('peak_force_n', float('nan')):.0f} N", fontsize=10)
    fig.suptitle(_run_title(data), fontsize=9, color="0.4")
    fig.tight_layout()
    return fig


def stress_map_figure(data: GroupData) -> Figure:
    """The largest principal stress in the rock on (r, z), with the ring-crack position.

    The colours cover the whole range of the field on a symmetric log scale (linear within
    1 % of the largest magnitude), so the compressive zone under the stem does not saturate
    and the weak tension outside it still shows; the title states the load."""
    from matplotlib.colors import SymLogNorm

    a = data.arrays
    r, z, s1 = a["r"] * 1e3, a["z"] * 1e3, np.asarray(a["sigma_1"], float)
    fs, us = scaled(s1, "Pa")
    v = s1 * fs
    finite = v[np.isfinite(v)]
    lim = float(np.max(np.abs(finite))) if finite.size else 1.0
    lim = lim or 1.0
    norm = SymLogNorm(linthresh=lim / 100, vmin=-lim, vmax=lim, base=10)
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    mesh = ax.pcolormesh(r, z, v.T, cmap="RdBu_r", norm=norm, shading="auto", gid="sigma_1")
    ticks = [-lim, -lim / 10, -lim / 100, 0.0, lim / 100, lim / 10, lim]
    bar = fig.colorbar(mesh, ax=ax, ticks=ticks,
                       label=label("largest principal stress (tension +, symmetric log)", us))
    bar.ax.set_yticklabels([f"{t:.3g}" for t in ticks])
    ax.invert_yaxis()
    ax.set_xlabel(label("radius r", "mm"))
    ax.set_ylabel(label("depth z", "mm"))
    s = data.summary
    if s.get("ring_crack_r_m") is not None:
        ax.plot([s["ring_crack_r_m"] * 1e3], [s.get("ring_crack_z_m", 0) * 1e3], "k*", ms=12,
                gid="ring_crack", label=f"ring crack starts at "
                f"{s.get('ring_crack_force_n', float('nan')):.0f} N")
        ax.legend(loc="lower right")
    if s.get("radius_m") is not None:
        ax.axvline(s["radius_m"] * 1e3, color="0.3", lw=0.8, ls="--")
    load = s.get("peak_force_n")
    rock = s.get("rock")
    ax.set_title("stress in the rock under the stem" + (f" ({rock})" if rock else "")
                 + (f" at the blow's peak force {load:.0f} N" if load is not None else "")
                 + f"\nrange {finite.min():.3g} to {finite.max():.3g} {us}" if finite.size
                 else "stress in the rock under the stem", fontsize=10)
    fig.suptitle(_run_title(data), fontsize=9, color="0.4")
    fig.tight_layout()
    return fig


def penetration_figure(data: GroupData) -> Figure:
    """Penetration of the stem into the rock over the repeated blows (the paper's Fig. 11)."""
    a = data.arrays
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    ax.plot(a["time"] * 1e3, -a["penetration"] * 1e6, color="C2", gid="penetration")
    ax.set_xlabel(label("time", "ms"))
    ax.set_ylabel(label("invasion depth", "µm"))
    ax.grid(True, alpha=0.3)
    s = data.summary
    ref = s.get("paper") or {}
    note = ""
    if {"collisions", "collision_window_s", "invasion_depth_m"} <= set(ref):
        note = (f" (paper Fig. 11: {ref['collisions']:g} collisions in "
                f"{ref['collision_window_s'] * 1e3:g} ms, about "
                f"{ref['invasion_depth_m'] * 1e6:g} µm)")
    ax.set_title(f"{s.get('blows', '?')} blows on {s.get('rock', '?')}: "
                 f"{s.get('depth_after_blows_m', float('nan')) * 1e6:.2f} µm" + note,
                 fontsize=10)
    fig.suptitle(_run_title(data), fontsize=9, color="0.4")
    fig.tight_layout()
    return fig


def blow_figure(data: GroupData) -> Figure:
    """One blow, rigid and elastic stem side by side: the force at the rock against time
    (and, for the elastic stem, the force between block and stem top), from the block's
    arrival; the rigid stem's contact starts when the block has struck it (eq. 14)."""
    a, s = data.arrays, data.summary
    e = {k[len("elastic_stem_"):]: v for k, v in s.items() if k.startswith("elastic_stem_")}
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    ax.plot(a["blow_time"] * 1e6, a["blow_force"], color="C0", lw=1.6, gid="rigid_rock_force",
            label=f"rigid stem, at the rock (peak {s.get('peak_force_n', float('nan')):.0f} N)")
    if "elastic_time" in a:
        t = a["elastic_time"] * 1e6
        radiating = (f"; foot radiating, {e['foot_damping_n_s_m']:.0f} N s/m"
                     if e.get("foot_damping_n_s_m") else "")
        ax.plot(t, a["elastic_rock_force"], color="C3", lw=1.6, gid="elastic_rock_force",
                label=f"elastic stem, at the rock (peak {e.get('peak_force_n', float('nan')):.0f}"
                f" N{radiating})")
        if "top_contacts" in e:
            ax.plot(t, a["elastic_top_force"], color="C3", lw=1.0, ls="--",
                    gid="elastic_top_force", label="elastic stem, block on its top")
        tau = e.get("transit_time_s")
        end = a["blow_time"][-1]
        if tau:
            end = max(end, tau + (e.get("contact_time_s") or 0.0))
            ax.axvline(tau * 1e6, color="0.5", lw=0.8, ls=":", gid="transit")
            ax.text(tau * 1e6, ax.get_ylim()[1], " L/c", va="top", fontsize=8, color="0.4")
        ax.set_xlim(0, 1.6 * end * 1e6)
    f_c = s.get("crushing_threshold_n")
    if f_c and f_c < 1.5 * max(np.max(a["blow_force"]), e.get("peak_force_n", 0.0)):
        ax.axhline(f_c, color="k", lw=0.8, ls="-.", gid="threshold",
                   label=f"crushing threshold {f_c:.0f} N")
    ax.set_xlabel(label("time from the block's arrival" if "top_contacts" in e or not e
                        else "time from the stem's arrival", "µs"))
    ax.set_ylabel(label("force", "N"))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(f"one blow on {s.get('rock', '?')}: "
                 + ("rigid against elastic stem" if "elastic_time" in a else "rigid stem"),
                 fontsize=10)
    fig.suptitle(_run_title(data), fontsize=9, color="0.4")
    fig.tight_layout()
    return fig


def contact_figures(path: Path) -> list[tuple[str, Figure]]:
    data = read_group(path, "contact")
    return [("contact_profile", contact_profile_figure(data)),
            ("stress_map", stress_map_figure(data)), ("penetration", penetration_figure(data)),
            ("blow", blow_figure(data))]


def rates_figure(data: GroupData) -> Figure:
    """Predicted against measured drilling rate per rock (the paper's Fig. 13), log scale.

    A rate of zero (no blow above the rock's threshold) cannot sit on a log axis: it is
    marked at the bottom of the axis and named in the legend. The title says where the two
    constants come from (fitted in this run, or the config's stored fit). One rock gets a
    compact figure."""
    a, s = data.arrays, data.summary
    names = [str(n) for n in a["rock_name"]]
    pred = np.asarray(a["rate_mm_min"], float)
    meas = np.asarray(a["measured_rate_mm_min"], float)
    x = np.arange(len(names))
    judged = "rate_band_mm_min" in a or "baseline_loo_rate_mm_min" in a
    fig, ax = plt.subplots(figsize=(4.8, 4.4) if len(names) == 1 else
                           (8.5, 6.4) if judged else (8, 4.8))
    has_meas = np.isfinite(meas) & (meas > 0)
    if np.any(has_meas):
        ax.bar(x[has_meas] - 0.2, meas[has_meas], 0.4, label="measured (paper Fig. 13)",
               color="0.6", gid="measured")
    zero = ~(pred > 0)
    ax.bar(x[~zero] + 0.2, pred[~zero], 0.4, label="udrill", color="C0", gid="predicted")
    if "rate_stderr_mm_min" in a:
        err = np.asarray(a["rate_stderr_mm_min"], float)
        ax.errorbar(x[~zero] + 0.2, pred[~zero], yerr=2 * err[~zero], fmt="none", ecolor="k",
                    capsize=3, lw=1, label="udrill ± 2 standard errors", gid="error", zorder=5)
    if "loo_rate_mm_min" in a:
        loo = np.asarray(a["loo_rate_mm_min"], float)
        ok = loo > 0
        ax.plot(x[ok] + (0.1 if judged else 0.2), loo[ok], "v", color="C3", ms=7,
                gid="leave_one_out", ls="none", zorder=6,
                label="leave-one-out: udrill's constants fitted on the other rocks")
    if "baseline_loo_rate_mm_min" in a:
        base = np.asarray(a["baseline_loo_rate_mm_min"], float)
        ok = base > 0
        ax.plot(x[ok] + 0.3, base[ok], "D", mfc="white", mec="C4", mew=1.6, ms=6, ls="none",
                gid="baseline_loo", zorder=6, label="baseline A·σc^-b, leave-one-out")
    if np.any(has_meas):
        ax.vlines(x[has_meas] - 0.2, meas[has_meas] / 2, meas[has_meas] * 2, color="C1", lw=3,
                  alpha=0.6, label="x2 of measured", gid="band")
    ax.set_yscale("log")
    shown = [pred[~zero], meas[has_meas]] + [
        np.asarray(a[k], float).ravel() for k in ("rate_band_mm_min", "baseline_loo_rate_mm_min")
        if k in a]
    positive = np.concatenate(shown)
    positive = positive[np.isfinite(positive) & (positive > 0)]
    bottom = float(positive.min()) / 10 if positive.size else 1e-3
    top = float(positive.max()) * 3 if positive.size else 1.0
    ax.set_ylim(bottom, top)
    if "rate_band_mm_min" in a:
        _prediction_bands(ax, x + 0.2, np.asarray(a["rate_band_mm_min"], float), bottom)
    if np.any(zero):
        ax.plot(x[zero] + 0.2, np.full(int(zero.sum()), bottom * 1.25), "X", color="C0", ms=9,
                ls="none", gid="zero_rate", zorder=6,
                label="udrill rate 0 (no blow above the threshold)")
    ax.set_xticks(x, names, rotation=20 if len(names) > 1 else 0)
    ax.set_ylabel(label("drilling rate", "mm min-1"))
    amp = float(np.nanmean(a["horn_amplitude_m"])) * 1e6 if "horn_amplitude_m" in a \
        else float("nan")
    ref = s.get("paper") or {}
    note = (f" (paper: {ref['tip_amplitude_m'] * 1e6:g} um at {ref['drive_voltage_v']:g} V)"
            if ref.get("tip_amplitude_m") and ref.get("drive_voltage_v") else "")
    source = (s.get("calibration") or {}).get("source", "the config's calibration section")
    origin = "fitted in this run" if source == "this run's fit" else f"from {source}"
    sep = "\n" if len(names) == 1 else " "
    ax.set_title(f"drilling rate at {amp:.3g} um horn amplitude{note}\n"
                 f"threshold_factor {s.get('threshold_factor', float('nan')):.4g}, "
                 f"crushing_factor {s.get('crushing_factor', float('nan')):.4g}"
                 f"{sep}({origin})", fontsize=10 if len(names) > 1 else 8)
    if len(names) == 1:
        ax.set_xlim(-1.0, 1.0)
    if judged and len(names) > 1:  # nine entries: below the axes, off the bars
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    else:
        ax.legend(fontsize=8 if len(names) > 1 else 7)
    ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(_run_title(data), fontsize=9, color="0.4")
    fig.tight_layout()
    return fig


def _prediction_bands(ax, x: np.ndarray, bands: np.ndarray, bottom: float) -> None:
    """Each rock's band [p05, p95] as a shaded span over its predicted bar, edged at its ends;
    a band reaching a rate of 0 runs to the bottom of the (log) axis."""
    lo, hi = bands.reshape(-1, 2).T
    ok = np.isfinite(lo) & np.isfinite(hi) & (hi > 0)
    if not np.any(ok):
        return
    lo_shown = np.maximum(lo[ok], bottom)
    ax.bar(x[ok], hi[ok] - lo_shown, 0.3, bottom=lo_shown, color="C2", alpha=0.35,
           edgecolor="C2", lw=1.4, zorder=3, gid="rate_band",
           label="prediction band p05-p95 over published property ranges")


def drill_figures(path: Path) -> list[tuple[str, Figure]]:
    return [("rates", rates_figure(read_group(path, "drill")))]


def tune_figure(hist: GroupData, info: dict) -> Figure:
    """A tuning's history: the tuned figure per evaluation (convergence, best so far, the
    target), and for two parameters the landscape of the evaluations, coloured by the figure,
    with the tuned point starred."""
    a = hist.arrays
    fig_name = str(info.get("figure", ""))
    params = [k[len("input_"):] for k in a if k.startswith("input_")]
    paths = info.get("paths") or {}
    value = np.asarray(a.get(fig_name, np.full(len(a.get("status", [])), np.nan)), float)
    ok = np.asarray(a.get("status", np.zeros(value.shape)), int) == 0
    n = np.arange(1, len(value) + 1)
    unit = hist.units.get(fig_name) or _figure_unit(fig_name)
    fv, fu = scaled(value[ok & np.isfinite(value)], unit) if unit else (1.0, unit)
    two = len(params) == 2
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2 if two else 1, figsize=(11, 4.6) if two else (7, 4.6),
                                 squeeze=False, constrained_layout=True)
        ax = axes[0][0]
        feas = ok & (np.asarray(a.get("feasible", np.ones(value.shape)), int) == 1)
        ax.plot(n[feas], value[feas] * fv, "o", ms=3, color="C0", label="evaluation",
                gid="history")
        if np.any(ok & ~feas):
            ax.plot(n[ok & ~feas], value[ok & ~feas] * fv, "o", ms=4, mfc="none", color="0.5",
                    label="infeasible (a requirement fails)", gid="infeasible")
        if np.any(~ok):     # no value: marked on the bottom edge, not at a made-up 0
            ax.plot(n[~ok], np.full(int((~ok).sum()), 0.02), "x", color="C3", ls="none",
                    transform=ax.get_xaxis_transform(), clip_on=False,
                    label="failed evaluation (no value; on the bottom edge)", gid="failed")
        mode = info.get("mode")
        if mode in ("maximize", "minimize") and np.any(ok):
            v = np.where(feas, value, np.nan)
            best = (np.fmax if mode == "maximize" else np.fmin).accumulate(
                np.nan_to_num(v, nan=-np.inf if mode == "maximize" else np.inf))
            best = np.where(np.isfinite(best), best, np.nan)
            ax.step(n, best * fv, where="post", color="C1", label="best feasible so far",
                    gid="best")
        if info.get("target") is not None:
            ax.axhline(float(info["target"]) * fv, color="C2", ls="--", label="target",
                       gid="target")
        ax.set_xlabel("evaluation")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel(label(fig_name, fu))
        ax.set_title(f"{mode} {fig_name} ({info.get('method', '')}): "
                     f"{'converged' if info.get('converged') else 'NOT converged'}, "
                     f"{len(value)} evaluations", fontsize=10)
        ax.legend(fontsize=8)
        if two:
            ax2 = axes[0][1]
            xs = [np.asarray(a[f"input_{p}"], float) for p in params]
            units = [input_unit(paths.get(p, p)) for p in params]
            sx = [scaled(x, u) if u else (1.0, u) for x, u in zip(xs, units)]
            sc = ax2.scatter(xs[0][ok] * sx[0][0], xs[1][ok] * sx[1][0], c=value[ok] * fv,
                             cmap="viridis", s=14, gid="landscape")
            fig.colorbar(sc, ax=ax2, label=label(fig_name, fu))
            best_x = info.get("parameters") or {}
            if all(best_x.get(p) is not None for p in params):
                ax2.plot([best_x[params[0]] * sx[0][0]], [best_x[params[1]] * sx[1][0]], "r*",
                         ms=14, label="tuned", gid="tuned")
                ax2.legend(fontsize=8)
            ax2.set_xlabel(label(params[0], sx[0][1]))
            ax2.set_ylabel(label(params[1], sx[1][1]))
            # values, not offsets: a search that stayed at a bound read "+1e2" and 1e-5 ticks
            ax2.ticklabel_format(useOffset=False)
            ax2.set_title("the evaluations over the two parameters", fontsize=10)
        fig.suptitle(_run_title(hist), fontsize=9, color="0.35")
    return fig


def tune_figures(path: Path) -> list[tuple[str, Figure]]:
    with h5py.File(path, "r") as f:  # /tune's attributes only (it also holds a YAML text)
        attrs = f["tune"].attrs if "tune" in f else {}
        info = json.loads(text_of(attrs["summary_json"])) if "summary_json" in attrs else {}
    return [("tune", tune_figure(read_group(path, "tune/history"), info))]


#: kind (root attribute of a result file) -> its figures; a new kind is one more entry
PLOTTERS: dict[str, Callable[[Path], Iterable[tuple[str, Figure]]]] = {
    "impedance": impedance_figures,
    "impact": impact_figures,
    "contact": contact_figures,
    "drill": drill_figures,
    "sweep": sweep_figures,
    "tune": tune_figures,
}


def file_kind(path: str | Path) -> str:
    """The root attribute ``kind`` of a result file; ValueError naming the file otherwise."""
    path = Path(path)
    expected = f"a udrill result file (HDF5 with a root attribute kind = {', '.join(PLOTTERS)})"
    try:
        with h5py.File(path, "r") as f:
            kind = text_of(f.attrs.get("kind"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot read it as HDF5 ({exc}); expected {expected}") from None
    if not kind:
        raise ValueError(f"{path}: no root attribute 'kind'; expected {expected}")
    return str(kind)


def plot_file(path: str | Path, out_dir: str | Path | None = None) -> list[Path]:
    """Write the PNG figures of a result file, chosen by its kind.

    Parameters
    ----------
    path : path of an HDF5 result file (impedance, impact or sweep).
    out_dir : directory for the PNGs; default: the file's own directory.

    Returns
    -------
    The written files, ``<stem>-<figure>.png``.

    Raises
    ------
    ValueError
        The file is not a result file, or of a kind that has no figures yet.
    """
    path = Path(path)
    kind = file_kind(path)
    if kind not in PLOTTERS:
        raise ValueError(f"{path}: no figures for result kind {kind!r} yet; "
                         f"expected one of {', '.join(PLOTTERS)}")
    out = Path(out_dir) if out_dir is not None else path.parent
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, fig in PLOTTERS[kind](path):
        target = out / f"{path.stem}-{name}.png"
        try:
            fig.savefig(target, dpi=DPI)
        finally:
            plt.close(fig)
        written.append(target)
    return written
