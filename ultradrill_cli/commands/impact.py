"""``udrill impact``: the free mass between the horn tip and the drill stem."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from ._common import ConfigArg, JsonOpt, NoSaveOpt, OutOpt, PlotOpt, SetOpt, run

DurationOpt = Annotated[Optional[str], typer.Option(
    "--duration", help="Simulated time in s (units allowed: '20 ms'). Default: "
    "simulation.impact.duration (prototype: 2 s).", show_default=False, metavar="TIME")]
MaxEventsOpt = Annotated[Optional[int], typer.Option(
    "--max-events", help="Cap on the number of events (count). Default: "
    "simulation.impact.max_events (1e6).", show_default=False, metavar="N")]


def impact(config: ConfigArg = None, set_: SetOpt = None, out: OutOpt = None,
           as_json: JsonOpt = False, no_save: NoSaveOpt = False, plot: PlotOpt = False,
           duration: DurationOpt = None, max_events: MaxEventsOpt = None) -> None:
    """The free mass bouncing between the horn tip and the drill stem, event by event:
    the paper's literal model (mode: paper) or the stem on the rock (mode: rock)."""
    sets = list(set_ or [])
    if duration is not None:
        sets.append(f"simulation.impact.duration={duration!r}")
    if max_events is not None:
        sets.append(f"simulation.impact.max_events={max_events}")
    run("impact", config, sets, out, as_json, no_save, plot, progress=_progress)


def _progress(t: float, events: int) -> str:
    """The live line of a long run (the elastic stem's): simulated time and events so far."""
    return f"{t * 1e3:.2f} ms simulated, {events} events"
