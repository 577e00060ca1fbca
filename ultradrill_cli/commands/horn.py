"""``udrill horn``: a half-wave horn on its own, tuned to a frequency, for each shape."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from ._common import ConfigArg, JsonOpt, SetOpt, err, fail_usage, load, print_json, stdout

#: horn.SHAPES, spelled out so that --help loads no physics (tests/test_horn.py keeps them equal)
SHAPE_NAMES = ("uniform", "stepped", "conical", "exponential", "catenoidal", "gaussian")

FrequencyOpt = Annotated[Optional[str], typer.Option(
    "--frequency", help="Frequency to tune to (Hz, or with units: '20 kHz'). Default: the "
    "config's drive.frequency, else 16140 Hz (the prototype's resonance).",
    show_default=False, metavar="F")]
ShapeOpt = Annotated[Optional[list[str]], typer.Option(
    "--shape", help=f"Horn shape (repeatable): {', '.join(SHAPE_NAMES)}. Default: all.",
    show_default=False, metavar="SHAPE")]
D1Opt = Annotated[Optional[str], typer.Option(
    "--d1", help="Back (input) diameter (m, or with units). Default: the config's first horn "
    "section's diameter.", show_default=False, metavar="D")]
D2Opt = Annotated[Optional[str], typer.Option(
    "--d2", help="Tip (output) diameter (m, or with units). Default: the config's last horn "
    "section's end diameter.", show_default=False, metavar="D")]
PngOpt = Annotated[Optional[Path], typer.Option(
    "--png", help="Figure of displacement and stress along each horn (PNG). Default: "
    "runs/horn-<config>.png.", show_default=False, metavar="FILE.png")]

DEFAULT_HZ = 16140.0


def horn(config: ConfigArg = None, frequency: FrequencyOpt = None, shape: ShapeOpt = None,
         d1: D1Opt = None, d2: D2Opt = None, png: PngOpt = None, set_: SetOpt = None,
         as_json: JsonOpt = False) -> None:
    """A half-wave horn alone (the material of the config's first horn section, end
    diameters, shape), free at both ends, tuned to a frequency: length, gain, largest stress
    per unit tip amplitude and where, nodal plane, and the Rayleigh-Love estimate of the 1-D
    model's error from lateral inertia, for each shape side by side; a figure of
    displacement and stress along the horns."""
    from .. import horn as hn

    cfg, name = load(config, set_)
    mat = cfg.transducer.horn[0].material
    f, r1, r2, shapes = _inputs(cfg, frequency, d1, d2, shape)
    designs = []
    for s in shapes:
        try:
            designs.append(hn.design(s, f, mat.density, mat.youngs_modulus, mat.poisson_ratio,
                                     r1, r2))
        except ValueError as exc:
            err.print(f"[yellow]{s}[/yellow]: {exc}")
    if not designs:
        fail_usage("bad horn", "no shape gives a half-wave horn at this frequency")
    from .. import explore_plots

    png = png or Path("runs") / f"horn-{name}.png"
    explore_plots.save(explore_plots.horn_figure(designs), png)
    payload = {"frequency_hz": f, "material": mat.name, "back_diameter_m": 2 * r1,
               "tip_diameter_m": 2 * r2, "wave_speed_m_s": mat.sound_speed,
               "shapes": {d.shape: d.summary() for d in designs}, "figure_file": str(png)}
    if as_json:
        print_json(payload)
        return
    print_table(payload, designs)
    err.print(f"figure written to {png}")


def _inputs(cfg, frequency, d1, d2, shape) -> tuple[float, float, float, list[str]]:
    """(frequency Hz, back radius m, tip radius m, shapes) from the options and the config;
    exit 2 when one is wrong."""
    from .. import horn as hn
    from .. import sweep as sw

    sections = cfg.transducer.horn
    try:
        f = _si(frequency, "--frequency") if frequency else (
            float(cfg.drive.frequency) if cfg.drive.frequency else DEFAULT_HZ)
        r1 = 0.5 * (_si(d1, "--d1") if d1 else sections[0].diameter)
        r2 = 0.5 * (_si(d2, "--d2") if d2 else sections[-1].d_end)
    except sw.SweepError as exc:
        fail_usage("bad horn", str(exc))
    shapes = shape or list(hn.SHAPES)
    bad = [s for s in shapes if s not in hn.SHAPES]
    if bad or not f > 0 or not r1 > 0 or not r2 > 0:
        fail_usage("bad horn", f"unknown shape {', '.join(bad)} (known: {', '.join(hn.SHAPES)})"
                   if bad else "--frequency, --d1 and --d2 must be positive")
    if r1 < r2:
        fail_usage("bad horn", "the horn must narrow towards the tip: --d1 >= --d2")
    return f, r1, r2, shapes


def _si(text: str, option: str) -> float:
    from .. import sweep as sw

    value, _ = sw._number(text)
    return value


def print_table(payload: dict, designs) -> None:
    from rich.table import Table

    from ..show import fmt, print_wide

    table = Table(title=f"udrill horn: half-wave horns at {payload['frequency_hz']:.6g} Hz, "
                  f"{payload['material']}, {1e3 * payload['back_diameter_m']:.4g} -> "
                  f"{1e3 * payload['tip_diameter_m']:.4g} mm", title_justify="left")
    rows = [("length", "mm", lambda d: 1e3 * d.length_m),
            ("gain", "", lambda d: d.gain),
            ("max stress", "MPa/um", lambda d: 1e-12 * d.max_stress_pa_per_m),
            ("max stress at", "mm", lambda d: 1e3 * d.max_stress_position_m),
            ("nodal plane", "mm", lambda d: 1e3 * d.nodal_plane_m),
            ("R-L df/f", "%", lambda d: 100 * d.rayleigh_love_error),
            ("two-port", "", lambda d: "closed form" if d.closed_form else "numerical")]
    table.add_column("")
    table.add_column("unit")
    for d in designs:
        table.add_column(d.shape, justify="right")
    for label, unit, get in rows:
        table.add_row(label, unit, *[v if isinstance(v := get(d), str) else fmt(v)
                                     for d in designs])
    table.caption = ("positions from the back face; stress per um of tip amplitude; R-L df/f: "
                     "the Rayleigh-Love estimate of the 1-D model's frequency error from "
                     "lateral inertia (the horn is about that much too long)")
    print_wide(table, stdout(), keep=2)
