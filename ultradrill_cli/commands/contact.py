"""``udrill contact``: the stem on the rock."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from ._common import ConfigArg, JsonOpt, NoSaveOpt, OutOpt, PlotOpt, SetOpt, run

RockOpt = Annotated[Optional[str], typer.Option(
    "--rock", help="Rock from the library (configs/rocks/: red-brick, sandstone, "
    "melaleuca-stone, marble, green-rock, granite). Default: the config's rock (granite). "
    "Every rock: udrill sweep --param rock --solver contact.",
    show_default=False, metavar="NAME")]


def contact(config: ConfigArg = None, rock: RockOpt = None, set_: SetOpt = None,
            out: OutOpt = None, as_json: JsonOpt = False, no_save: NoSaveOpt = False,
            plot: PlotOpt = False) -> None:
    """The stem on the rock: punch stiffness, pressure and surface displacement, stress field,
    ring-crack force, one blow on the bilinear law and repeated blows (the paper's Fig. 11)."""
    # the rock first, so that --set rock.FIELD=... edits the chosen rock
    sets = ([f"rock={rock}"] if rock is not None else []) + list(set_ or [])
    run("contact", config, sets, out, as_json, no_save, plot)
