"""``udrill drill``: the whole chain, volts to mm/min.

The options that change the physics are shortcuts for fields of ``simulation.drill``
(``--rock all`` -> ``rocks: all``, ``--calibrate`` -> ``calibrate: true``, ``--rock-set`` ->
``rock_edits``, ``--band-samples`` / ``--band-seed`` -> ``band_samples`` / ``band_seed``), so
that sweeps and tune reach them too and the config validates them.
``--save-calibration`` is output, so it stays an option of this command.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape

from ._common import (
    EXIT_USAGE,
    ConfigArg,
    JsonOpt,
    NoSaveOpt,
    OutOpt,
    PlotOpt,
    SetOpt,
    err,
    fail_usage,
    run,
)

RockOpt = Annotated[Optional[str], typer.Option(
    "--rock", help="A rock of the library, or 'all' for the paper's six rocks beside their "
    "measured rates. Default: the config's rock.", show_default=False, metavar="NAME|all")]
CalibrateOpt = Annotated[bool, typer.Option(
    "--calibrate", help="Fit the rock law's two constants (calibration.threshold_factor, "
    "crushing_factor) to the measured rates (needs --rock all), with a leave-one-out fit for "
    "every rock (about a minute on 2 cores). "
    "Default: off.", metavar="", show_default=False)]
SaveCalibrationOpt = Annotated[Optional[Path], typer.Option(
    "--save-calibration", help="With --calibrate: write the fitted constants as a YAML "
    "'calibration:' section to this file.", show_default=False, metavar="FILE.yaml")]
RockSetOpt = Annotated[Optional[list[str]], typer.Option(
    "--rock-set", help="With --rock all: change one field of one library rock for this run, "
    "ROCK.FIELD=VALUE (e.g. sandstone.compressive_strength='30 MPa'), to see how the rates "
    "and the fit depend on it. Repeatable. Default: none.",
        show_default=False, metavar="ROCK.FIELD=VALUE")]
BandSamplesOpt = Annotated[Optional[int], typer.Option(
    "--band-samples", help="Rocks drawn within each rock's published property ranges for "
    "its prediction band (p05-p95 of the rate; simulation.drill.band_samples); 0: no bands. "
    "Default: the config's (32).", show_default=False, metavar="N")]
BandSeedOpt = Annotated[Optional[int], typer.Option(
    "--band-seed", help="Seed of the band's draws (simulation.drill.band_seed). Default: the "
    "config's (0).", show_default=False, metavar="S")]


def drill(config: ConfigArg = None, rock: RockOpt = None, calibrate: CalibrateOpt = False,
          save_calibration: SaveCalibrationOpt = None, rock_set: RockSetOpt = None,
          band_samples: BandSamplesOpt = None, band_seed: BandSeedOpt = None,
          set_: SetOpt = None, out: OutOpt = None, as_json: JsonOpt = False,
          no_save: NoSaveOpt = False, plot: PlotOpt = False) -> None:
    """The whole chain, volts to mm/min: transducer at the drive voltage, free mass in rock
    mode, blows on the rock, drilling rate; powers and efficiencies at each link. With
    --rock all: the six rocks beside the paper's measured rates (Fig. 13), each with a
    leave-one-out check of the two fitted constants. docs/calibration.md says where the model
    and the paper disagree (power, impact frequency)."""
    sets = drill_sets(rock, calibrate, rock_set, list(set_ or []))
    sets += [f"simulation.drill.{k}={v}" for k, v in (("band_samples", band_samples),
                                                       ("band_seed", band_seed)) if v is not None]
    if save_calibration is not None and not calibrate:
        fail_usage("bad usage", "--save-calibration needs --calibrate")
    if save_calibration is not None and rock_set:
        fail_usage("bad usage", "--save-calibration with --rock-set would store constants fitted "
                   "to edited rocks; save only a fit to the library's")
    cfg, res = run("drill", config, sets, out, as_json, no_save, plot, progress=drill_step)
    if save_calibration is not None:
        save_fit(save_calibration, res)


def drill_step(stage: str, i: int, n: int, rock: str = "") -> str:
    """The live line's step on a terminal (``drilling.analyze``'s progress): "fitting the
    constants to 6 rocks", "rock 3/6 marble" (nothing for a single rock), "prediction
    bands: 64/192 evaluations"."""
    if stage == "fit":
        return f"fitting the constants to {n} rocks, and leaving each out"
    if stage == "bands":
        return f"prediction bands: {i}/{n} evaluations"
    return f"rock {i}/{n} {rock}" if n > 1 else ""


def drill_sets(rock: Optional[str], calibrate: bool, rock_set: Optional[list[str]],
               sets: list[str]) -> list[str]:
    """The overrides that the shortcut options stand for, around the user's ``--set``."""
    if rock == "all":
        edits = [a for a in sets if a.split("=", 1)[0].strip().startswith("rock")]
        if edits:
            fail_usage("bad usage", f"--rock all runs the library's rocks as they are; "
                       f"{edits[0]!r} would reach only the config's rock. Edit a rock with "
                       "--rock NAME --set rock.FIELD=VALUE, or in its configs/rocks/ file.")
        sets = [*sets, "simulation.drill.rocks=all"]
    elif rock is not None:
        # the rock first, so that --set rock.FIELD=... edits the chosen rock; and only it runs
        sets = [f"rock={rock}", *sets, "simulation.drill.rocks=null"]
    if calibrate:
        sets.append("simulation.drill.calibrate=true")
    if rock_set:
        sets.append(f"simulation.drill.rock_edits={json.dumps(list(rock_set))}")
    return sets


def save_fit(path: Path, res) -> None:
    """The fitted constants, with the leave-one-out fits and the digest of the data they were
    fitted to, as a config's ``calibration:`` section, written atomically."""
    import yaml

    from .. import store
    cal = res.calibration or {}
    text = ("# written by: udrill drill --rock all --calibrate (2 constants of the rock law "
            "fitted to the\n# paper's Fig. 13 rates, and for each rock the 2 constants fitted "
            "without it)\n"
            + yaml.safe_dump({"calibration": {
                "threshold_factor": float(res.threshold_factor),
                "crushing_factor": float(res.crushing_factor),
                "leave_one_out": {k: {kk: float(vv) for kk, vv in v.items()}
                                  for k, v in (cal.get("leave_one_out") or {}).items()},
                "data_key": cal.get("data_key")}}, sort_keys=False))
    try:
        store.atomic_text(path, text)
    except OSError as exc:
        err.print(f"[red]cannot write[/red] {escape(str(path))}: {escape(str(exc))}")
        raise typer.Exit(EXIT_USAGE) from None
    err.print(f"calibration written to {escape(str(path))}")
