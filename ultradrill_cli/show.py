"""What a result file holds, at a glance: ``describe`` (plain JSON-able data), ``render`` (rich).

``describe`` reads provenance (root attributes), the config's hash and name, every group's
summary figures (``summary_json``) and, for a sweep, its counts and the head of its case table.
Any kind whose groups carry ``summary_json`` is described the same way, so a new solver's
files need nothing here.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .store import text_of

if TYPE_CHECKING:  # h5py loads only where a file is read or written
    import h5py

PROVENANCE = ("kind", "udrill_version", "git_commit", "created_utc", "command_line",
              "python_version", "numpy_version", "scipy_version", "h5py_version")
EXPECTED = ("a udrill result file: HDF5 with root attributes kind, udrill_version, ... "
            "and a /config dataset (made by udrill impedance, impact, sweep, ...)")
HEAD_ROWS = 10
HEAD_OUTPUTS = 4
STATUS = {-1: "not run", 0: "ok", 1: "solver failure", 2: "bad config", 3: "exception"}


def _decode(v):
    if isinstance(v, bytes):
        return text_of(v)
    if isinstance(v, np.ndarray):
        return [_decode(x) for x in v.tolist()]
    if isinstance(v, np.generic):
        return v.item()
    return v


def describe(path: str | Path, head: int = HEAD_ROWS) -> dict:
    """A summary of any result file as plain JSON types.

    Returns
    -------
    dict with ``file``, ``kind``, ``provenance`` (root attributes), ``config`` (``sha256``,
    ``name``), ``groups`` ({group: summary figures}) and, for a sweep, ``sweep``: solver,
    sample, params, counts (``cases``, ``finished``, ``failed``, ``not_run``), ``columns``
    of the head and ``head`` (the first ``head`` cases: inputs, status, error, a few outputs).

    Raises
    ------
    ValueError
        The file is not HDF5, or not a udrill result file; the message names the file and
        what was expected.
    """
    import h5py

    from .store import json_safe

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file; expected {EXPECTED}")
    try:
        f = h5py.File(path, "r")
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: cannot read it as HDF5 ({exc}); expected {EXPECTED}") from None
    with f:
        kind = _decode(f.attrs.get("kind"))
        if not kind or "config" not in f:
            missing = "root attribute 'kind'" if not kind else "/config dataset"
            raise ValueError(f"{path}: no {missing}, so not a udrill result file; "
                             f"expected {EXPECTED}")
        prov = {k: _decode(f.attrs[k]) for k in PROVENANCE if k in f.attrs}
        prov.update({k: _decode(v) for k, v in f.attrs.items() if k not in prov})
        config = {"sha256": _decode(f["config"].attrs.get("sha256", "")),
                  "name": _config_name(f["config"])}
        groups = {}

        def visit(name, obj):
            import h5py
            if isinstance(obj, h5py.Group) and "summary_json" in obj.attrs:
                groups[name] = json.loads(_decode(obj.attrs["summary_json"]))

        f.visititems(visit)
        desc = {"file": str(path), "kind": str(kind), "provenance": prov, "config": config,
                "groups": groups}
        if "sweep" in f and isinstance(f["sweep"], h5py.Group):
            desc["sweep"] = _sweep(f["sweep"], head)
        elif not groups:
            raise ValueError(f"{path}: a {kind!r} file with no group holding summary figures "
                             f"(summary_json); expected {EXPECTED}")
    return json_safe(desc)


def _config_name(ds) -> str:
    import yaml

    try:
        cfg = yaml.safe_load(_decode(ds[()])) or {}
    except yaml.YAMLError:
        return ""
    return str(cfg.get("name", "")) if isinstance(cfg, dict) else ""


def _sweep(g: h5py.Group, head: int) -> dict:
    attrs = {k: _decode(v) for k, v in g.attrs.items()}
    plan = json.loads(attrs.get("plan") or "{}")
    status = np.asarray(g["status"][()], dtype=int) if "status" in g else np.zeros(0, int)
    n = int(attrs.get("n_cases", len(status)))
    params = [{"name": p["name"], "path": p["path"], "spec": p.get("spec", ""),
               "values": len(p.get("values", []))} for p in plan.get("params", [])]
    inputs = [f"input_{p['name']}" for p in params if f"input_{p['name']}" in g]
    summaries = [json.loads(_decode(s)) if _decode(s) else {}
                 for s in (g["summary_json"][:head] if "summary_json" in g else [])]
    outputs = _head_outputs(g, str(attrs.get("solver", "")))
    show_error = "error" in g and any(_decode(e) for e in g["error"][:head])
    rows = []
    for i in range(min(head, n)):
        row = {"case": i}
        for col in inputs:
            row[col[len("input_"):]] = _decode(g[col][i])
        row["status"] = int(status[i]) if i < len(status) else -1
        row["error"] = _decode(g["error"][i]) if "error" in g else ""
        s = summaries[i] if i < len(summaries) else {}
        for name in outputs:
            row[name] = s.get(name)
        rows.append(row)
    return {
        "solver": attrs.get("solver", ""), "sample": plan.get("sample", "grid"),
        "params": params, "cases": n, "finished": int((status >= 0).sum()),
        "failed": int((status > 0).sum()), "not_run": int((status < 0).sum()),
        "columns": ["case", *[p["name"] for p in params if f"input_{p['name']}" in g],
                    "status", *(["error"] if show_error else []), *outputs],
        "head": rows,
    }


def _head_outputs(g: h5py.Group, solver: str) -> list[str]:
    """A few outputs for the head: the solver's main figures that vary over the sweep first."""
    import h5py

    from .plots import MAIN_OUTPUTS

    skip = {"case", "status", "seconds"}
    numeric = []
    for name, ds in g.items():
        if (isinstance(ds, h5py.Dataset) and ds.ndim == 1 and ds.dtype.kind == "f"
                and name not in skip and not name.startswith(("input_", "paper_"))):
            v = ds[()]
            fin = v[np.isfinite(v)]
            numeric.append((name, fin.size > 1 and np.ptp(fin) > 0))
    have = {name for name, _ in numeric}
    varying = [name for name, var in numeric if var]
    main = [k for k in MAIN_OUTPUTS.get(solver, []) if k in have]
    order = [k for k in main if k in varying] + [k for k in varying if k not in main] + main
    return list(dict.fromkeys(order))[:HEAD_OUTPUTS]


# --------------------------------------------------------------------------- printing

def fmt(value) -> str:
    """The one number format of every table udrill prints."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return ", ".join(fmt(v) for v in value) or "-"
    return str(value)


#: a header's words fold from this many characters on, so that they never widen a column alone
HEADER_WORD = 10


def print_wide(table, console, keep: int = 1) -> None:
    """Print a rich ``table`` so that no number in it is cut, wrapped or ellipsized.

    A right-justified column (numbers) is as wide as its widest number; any other cell
    (text) wraps at its words, and its column is as wide as its longest word (at most a
    third of the console; a longer word folds); a long header folds. A table wider than the
    console is split into several, one below the other, each repeating the first ``keep``
    columns (the case, the rock, the figure): the title heads the first, the caption ends
    the last."""
    import copy

    width = console.width
    need = [_widths(console, c, width // 3) for c in table.columns]
    pad = table.padding[1] + table.padding[3]

    def cost(cols: list[int]) -> int:  # the width of a table of these columns at their least
        edges = ((2 if table.show_edge else 0) + len(cols) - 1) if table.box else 0
        return sum(need[i][0] + pad for i in cols) + edges

    ids = list(range(len(table.columns)))
    first, rest, groups = ids[:keep], ids[keep:], [[]]
    for i in rest:
        if groups[-1] and cost(first + groups[-1] + [i]) > width:
            groups.append([])
        groups[-1].append(i)
    size = -(-len(rest) // len(groups))  # as many columns in each, when that fits too
    even = [rest[k:k + size] for k in range(0, len(rest), size)] or [[]]
    if len(even) == len(groups) and all(cost(first + g) <= width for g in even):
        groups = even
    for k, group in enumerate(groups):
        cols = first + group
        part = copy.copy(table)
        part.title = table.title if k == 0 else None
        part.caption = table.caption if k == len(groups) - 1 else None
        part.columns = [copy.copy(table.columns[i]) for i in cols]
        widths = [need[i][0] for i in cols]
        spare = width - cost(cols)
        while spare > 0:  # the room left goes to the columns below their natural width
            grow = [j for j, i in enumerate(cols) if widths[j] < need[i][1]][:spare]
            if not grow:
                break
            for j in grow:
                widths[j] += 1
            spare -= len(grow)
        for j, (col, w) in enumerate(zip(part.columns, widths)):
            col._index, col.width, col.overflow = j, w, "fold"
        console.print(part)


def _widths(console, column, text_most: int) -> tuple[int, int]:
    """(least, natural) width of a column's content. Least: a right-justified column's cells
    of one or two words (a number, "3 mm", "+0.42 (x1.52)") whole; any other cell's longest
    word (an indent belongs to its line's first word), at most ``text_most``; a header's
    words count up to HEADER_WORD characters."""
    import re

    from rich.cells import cell_len

    def lines(cell) -> list[str]:
        text = console.render_str(cell) if isinstance(cell, str) else cell
        return getattr(text, "plain", str(text)).splitlines() or [""]

    def least_of(line: str) -> int:
        words = re.findall(r"^\s*\S+|\S+", line)
        if column.justify == "right" and len(words) <= 2:
            return cell_len(line.strip())
        return min(max((cell_len(w) for w in words), default=1), text_most)

    cells = [line for cell in column.cells for line in lines(cell)] or [""]
    head = lines(column.header)
    head_word = max((cell_len(w) for line in head for w in line.split()), default=0)
    least = max(*(least_of(line) for line in cells), min(head_word, HEADER_WORD), 1)
    natural = max(least, *(cell_len(line) for line in cells + head))
    return least, natural


def _unit(name: str) -> str:
    from .store import unit_of_figure

    u = unit_of_figure(name)
    return "" if u == "1" else u


def _g3(value, scale: float = 1.0) -> str:
    """Three significant figures, without an exponent between 1e-3 and 1e6."""
    if value is None:
        return "-"
    v = float(f"{value * scale:.3g}")
    if 1e3 <= abs(v) < 1e6:
        return f"{v:.0f}"
    return f"{v:.3g}"


def rock_tables(title: str, summary: dict, console) -> None:
    """Two tables for a multi-rock drill run: the rates beside the paper's (a row per rock),
    and the chain (a column per rock)."""
    import math

    from rich.table import Table

    def log_err(v):
        return "-" if v is None else f"{v:+.2f} (x{math.exp(v):.2f})"

    rows = summary["rocks"]
    cal = summary.get("calibration") or {}
    ref = summary.get("paper") or {}
    rates = Table(title=f"{title}: drilling rate (mm/min) beside the paper's Fig. 13",
                  title_justify="left")
    def band(v):
        return "-" if not v else f"{_g3(v[0])}-{_g3(v[1])}"

    for name in ("rock", "rate", "±", "band p05-p95", "measured (paper)", "log error",
                 "leave-one-out", "log error ", "baseline (loo)"):
        rates.add_column(name, justify="left" if name == "rock" else "right")
    for r in rows:
        rates.add_row(r["rock"], _g3(r["rate_mm_min"]), _g3(r.get("rate_stderr_mm_min")),
                      band(r.get("rate_band_mm_min")),
                      _g3(r["measured_rate_mm_min"]), log_err(r["log_error"]),
                      _g3(r.get("loo_rate_mm_min")), log_err(r.get("loo_log_error")),
                      _g3(r.get("baseline_loo_rate_mm_min")))
    t = summary.get("targets", {})
    rates.caption = (
        f"2 fitted constants, from {cal.get('source', 'the config')}: threshold_factor "
        f"{summary['threshold_factor']:.4g}, crushing_factor "
        f"{summary['crushing_factor']:.4g}. ±: standard error of the run (batch means). "
        "measured (paper): the rock's measured rate, the paper's Fig. 13 for the library "
        "rocks. "
        "leave-one-out: the constants fitted on the other rocks"
        + (f" (RMS log error {summary['loo_rms_log_error']:.3f}"
           if summary.get("loo_rms_log_error") is not None else " (none: "
           + str(cal.get("leave_one_out_note", "not computed")) + "")
        + (f"; baseline A sigma_c^-b: {summary['baseline_loo_rms_log_error']:.3f})"
           if summary.get("baseline_loo_rms_log_error") is not None else ")")
        + ". Every rock within x2: "
        f"{t.get('within_factor_2')}; ordering violations: "
        f"{', '.join(t.get('ordering_violations', [])) or 'none'}"
        + (f". Library rocks edited for this run: {', '.join(summary['rock_edits'])}"
           if summary.get("rock_edits") else ""))
    rates.caption_justify = "left"
    volts = _g3(rows[0].get("configured_voltage_v")) if rows else "-"
    lines = [
        ("horn amplitude, um", "horn_amplitude_m", 1e6),
        ("drive voltage holding it, V", "drive_voltage_v", 1),
        ("electrical power, W", "electrical_power_w", 1),
        (f"power at {volts} V, W{_paper_note(ref, 'power_w')}",
         "power_at_configured_voltage_w", 1),
        ("horn to block, W", "horn_power_w", 1),
        ("block to stem (net), W", "stem_power_w", 1),
        (f"stem impacts, Hz{_paper_note(ref, 'impact_frequency_hz')}",
         "stem_impact_frequency_hz", 1),
        ("blows on the rock, Hz", "blow_frequency_hz", 1),
        ("peak force per blow, N", "peak_force_per_blow_n", 1),
        ("threshold force, N", "threshold_force_n", 1),
        ("blows above it", "blows_above_threshold", 1),
        ("blows into the rock (to their peaks), W", "blow_power_w", 1),
        ("crushing and fracture, mW", "fracture_power_w", 1e3),
        ("radiated into the rock, W", "radiated_power_w", 1),
        ("stem's material damping, W", "stem_damping_power_w", 1),
        ("removed per blow, nm", "removed_per_blow_m", 1e9),
        ("specific energy, MJ/m^3", "specific_energy_j_m3", 1e-6),
        ("efficiency: transducer, %", "transducer_efficiency", 100),
        ("  free mass (blows / horn), %", "free_mass_efficiency", 100),
        ("  removal (fracture / blows), %", "removal_efficiency", 100),
        ("  overall (product), %", "overall_efficiency", 100),
    ]
    chain = Table(title="the chain, per rock", title_justify="left")
    chain.add_column("figure")
    for r in rows:
        chain.add_column(r["rock"], justify="right")
    for name, key, scale in lines:
        if all(r.get(key) is None for r in rows):
            continue        # a figure of the other stem model (the elastic stem's radiation)
        chain.add_row(name, *[_g3(r.get(key), scale) for r in rows])
    print_wide(rates, console)
    print_wide(chain, console)
    ledger_table(rows, console)
    # the per-rock rates are the rates table's "measured (paper)" column already
    paper_table(title, {k: v for k, v in ref.items() if k != "rates_mm_min"}, console)


def _paper_note(ref: dict, name: str) -> str:
    """`` (paper 15)`` or `` (paper 500-1000)`` for a row label; "" when not in the block."""
    v = ref.get(name)
    if v is None:
        return ""
    if isinstance(v, list):
        return f" (paper {'-'.join(_g3(x) for x in v)})"
    return f" (paper {_g3(v)})"


def paper_table(title: str, ref: dict, console) -> None:
    """The ``paper`` block of a summary: the paper's values with units and where the paper
    prints them, in a table of its own (they are not computed)."""
    from rich.table import Table

    from .paper import where

    if not ref:
        return
    table = Table(title=f"{title}: the paper's values (not computed)", title_justify="left")
    for col in ("paper", "value", "unit", "where in the paper"):
        table.add_column(col, justify="right" if col == "value" else "left",
                         overflow="fold")
    for key, value in ref.items():
        if isinstance(value, dict):
            value = ", ".join(f"{k} {fmt(v)}" for k, v in value.items())
        elif isinstance(value, list):
            value = "-".join(fmt(v) for v in value)
        table.add_row(f"paper.{key}", fmt(value), _unit(key), where(key))
    print_wide(table, console)


LEDGER = (
    ("electrical input", "electrical_power_w", None),
    ("  transducer losses (modal damping + dielectric)", "transducer_loss_w", None),
    ("horn's vibration -> block", "vibration_work_j", +1),
    ("gravity", "gravity_work_j", +1),
    ("spring force on the stem", "spring_work_j", +1),
    ("preload on the body", "preload_work_j", +1),
    ("losses at impacts", "impact_losses_j", -1),
    ("rock: crushing and fracture", "rock_dissipation_j", -1),
    ("rock: elastic energy held (change)", "rock_elastic_change_j", -1),
    ("kinetic energy (change)", "kinetic_change_j", -1),
    ("residual", "balance_residual_j", None),
    ("(transfers) block -> stem at impacts", "stem_power_w", None),
    ("(transfers) into the rock up to the blows' peaks", "blow_power_w", None),
    ("(transfers) elastic energy the rock gave back", "rock_returned_power_w", None),
)


def ledger_table(rows: list[dict], console) -> None:
    """The energy ledger of each rock's counted window, as mean powers (W)."""
    from rich.table import Table

    rows = [r for r in rows if r.get("ledger_j")]
    if not rows:
        return
    table = Table(title="energy ledger of the counted window, mean power (W); + in, - out "
                  "of block, stem and body", title_justify="left")
    table.add_column("term")
    for r in rows:
        table.add_column(r["rock"], justify="right")
    for name, key, sign in LEDGER:
        cells = []
        for r in rows:
            t = r["counted_time_s"]
            if key in r["ledger_j"]:
                v = r["ledger_j"][key] / t * (sign or 1)
                cells.append(f"{v:+.4g}" if sign else f"{v:.3g}")
            else:
                cells.append(_g3(r.get(key)))
        table.add_row(name, *cells)
    table.add_row("balance error (of the horn's power)",
                  *[f"{r['energy_balance_error']:.1e}" if r.get("energy_balance_error")
                    is not None else "-" for r in rows])
    table.add_row("fracture vs advance x area x law",
                  *[f"{r['fracture_check_error']:.1e}" if r.get("fracture_check_error")
                    is not None else "-" for r in rows])
    print_wide(table, console)


BLOW_ROWS = (
    ("peak force at the rock", "peak_force_n", "peak_force_n"),
    ("contact time with the rock", "contact_time_s", "contact_time_s"),
    ("energy the rock absorbed (crushing, fracture)", "energy_absorbed_j", "energy_absorbed_j"),
    ("permanent penetration", "permanent_penetration_m", "penetration_per_blow_m"),
    ("block after the blow (up +)", "block_velocity_after_m_s", "block_velocity_after_m_s"),
    ("stem after the blow (up +)", "velocity_after_m_s", "rebound_velocity_m_s"),
    ("energy left ringing in the stem", "vibration_energy_j", None),
    ("energy radiated into the rock (foot's dashpot)", "energy_radiated_j", None),
)


def blow_table(summary: dict, console) -> None:
    """``udrill contact``: the blow on the rigid and on the elastic stem side by side."""
    from rich.table import Table

    pre = "elastic_stem_"
    e = {k[len(pre):]: v for k, v in summary.items() if k.startswith(pre)}
    if not e:
        return
    table = Table(title="one blow: rigid against elastic stem (docs/model.md 5.7.1)",
                  title_justify="left", caption_justify="left")
    for col, just in (("figure", "left"), ("rigid", "right"), ("elastic", "right"),
                      ("unit", "left")):
        table.add_column(col, justify=just)
    for name, key_e, key_r in BLOW_ROWS:
        if key_e not in e or (key_e == "energy_radiated_j" and not e.get("foot_damping_n_s_m")):
            continue
        rigid = summary.get(key_r) if key_r else (0.0 if key_e.endswith("_j") else None)
        table.add_row(name, fmt(rigid) if rigid is not None else "-", fmt(e[key_e]),
                      _unit(key_e))
    table.caption = (f"elastic: impedance {fmt(e.get('impedance_n_s_m'))} N s/m, "
                     f"transit L/c {fmt(e.get('transit_time_s'))} s, energy balance "
                     f"{e['energy_balance_error']:.1e}; "
                     + (f"the foot radiates into the rock (Lysmer, "
                        f"{fmt(e['foot_damping_n_s_m'])} N s/m; the rigid stem does not); "
                        if e.get("foot_damping_n_s_m") else "")
                     + ("rigid: eq. 14, then the rigid stem on the rock" if "top_contacts" in e
                        else "both stems arrive on their own at the rock"))
    print_wide(table, console)


def figures_table(title: str, summary: dict, console) -> None:
    """A result's summary figures with their units; a multi-rock drill run as its two rock
    tables."""
    from rich.table import Table

    if len(summary.get("rocks", [])) > 1:
        rock_tables(title, summary, console)
        return
    table = Table(title=title, title_justify="left")
    table.add_column("figure")
    table.add_column("value", justify="right")
    table.add_column("unit")
    # a tuning's value, target and standard error are in the unit of the figure it tuned
    tuned = _unit(summary["figure"]) if isinstance(summary.get("figure"), str) else ""
    for key, value in summary.items():
        if key in ("rocks", "calibration", "paper", "ledger_j"):
            continue
        unit = tuned if key in ("value", "target", "stderr") and tuned else _unit(key)
        table.add_row(key, fmt(value), unit)
    print_wide(table, console)
    blow_table(summary, console)
    ledger_table(summary.get("rocks") or [], console)
    paper_table(title, summary.get("paper") or {}, console)


def render(desc: dict, console) -> None:
    """Print a ``describe`` result with rich: provenance panel, figures, a sweep's head."""
    from rich.panel import Panel
    from rich.table import Table

    prov = desc.get("provenance", {})
    cfg = desc.get("config", {})
    lines = [f"[bold]kind[/bold] {desc.get('kind', '')}",
             f"[bold]config[/bold] {cfg.get('name', '')}  sha256 {cfg.get('sha256', '')}"]
    for key in ("command_line", "created_utc", "udrill_version", "git_commit",
                "python_version", "numpy_version", "scipy_version", "h5py_version"):
        if key in prov:
            lines.append(f"[bold]{key}[/bold] {prov[key]}")
    console.print(Panel("\n".join(lines), title=str(desc.get("file", "")), title_align="left",
                        expand=False))
    for group, summary in desc.get("groups", {}).items():
        figures_table(f"/{group}", summary, console)
    sw = desc.get("sweep")
    if sw:
        params = ", ".join(f"{p['name']} ({p['path']}, {p['values']} values)"
                           for p in sw["params"])
        table = Table(title=f"/sweep ({sw['solver']}, {sw['sample']}): {sw['cases']} cases, "
                      f"{sw['finished']} finished, {sw['failed']} failed; over {params}",
                      title_justify="left")
        for col in sw["columns"]:
            table.add_column(col, justify="left" if col == "error" else "right")
        for row in sw["head"]:
            cells = []
            for col in sw["columns"]:
                v = row.get(col)
                if col == "status":
                    v = f"{v} {STATUS.get(v, '')}".strip()
                elif col == "error":
                    v = (v or "")[:80]
                cells.append(fmt(v))
            table.add_row(*cells)
        if sw["cases"] > len(sw["head"]):
            table.caption = f"first {len(sw['head'])} of {sw['cases']} cases"
        print_wide(table, console)
