"""The ``udrill`` command line: the Typer app, its version option and its commands.

Each command lives in its own module of ``ultradrill_cli.commands`` and is registered here;
commands never import this module. Conventions for every command: ``udrill CMD [CONFIG]
[--set dotted.path=value ...] [--out FILE.h5] [--json]``. stdout carries results
(``--json``: exactly one JSON object); messages go to stderr. Exit codes: 0 ok, 1 solver
failure, 2 bad config or usage, 3 some sweep cases failed, 130 interrupted.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import warnings
from typing import Annotated

import typer
from typer.core import TyperCommand, TyperGroup

from . import __version__, aot
from .commands import (
    batch,
    check,
    contact,
    drill,
    horn,
    impact,
    impedance,
    plot,
    sensitivity,
    show,
    sweep,
    tune,
)
from .commands._common import EXIT_INTERRUPTED, err, interruptible


class _Flags:
    """A flag (--json, --help, --version, ...) shows no metavar in --help: Typer would show
    its type, ``<bool>``, as if it took a value."""

    def get_params(self, ctx):
        params = super().get_params(ctx)
        for p in params:
            if getattr(p, "is_flag", False) and p.metavar is None:
                p.metavar = ""
        return params


class Command(_Flags, TyperCommand):
    """A udrill command."""


class Group(_Flags, TyperGroup):
    """The ``udrill`` group of commands."""


app = typer.Typer(
    cls=Group,
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="udrill: design exploration for piezoelectric ultrasonic percussive drills.\n\n"
    "Every command runs on the embedded prototype drill when no CONFIG is given.",
)

# in the order of ``udrill --help``
for command in (impedance.impedance, impact.impact, contact.contact, drill.drill, sweep.sweep,
                batch.batch, plot.plot, show.show, check.check, tune.tune,
                sensitivity.sensitivity, horn.horn):
    app.command(cls=Command)(command)


def version_callback(value: bool):
    if value:
        typer.echo(f"udrill {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[bool, typer.Option("--version", callback=version_callback,
                                          is_eager=True,
                                          help="Print the version and exit.")] = False,
) -> None:
    """udrill: design exploration for piezoelectric ultrasonic percussive drills."""


#: the youngest generation's collection threshold in a udrill process (Python's default: 700)
GC_YOUNG_THRESHOLD = 20_000
EXIT_BROKEN_PIPE = 141
"""Exit code when the reader of stdout has gone (128 + SIGPIPE, as a shell reports it)."""


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    text = str(message)
    err.print(text if text.startswith("udrill:") else f"udrill: {category.__name__}: {text}",
              markup=False, highlight=False)


def entry() -> None:
    # A command's start builds hundreds of thousands of objects that live as long as the
    # process (pydantic's validators, numba's typing registries) and next to no garbage
    # cycles: collecting every 700 allocations traversed them some 300 times in the start of a
    # drill (0.09 s, docs/benchmarks.md). Cycles are still collected, every 20,000.
    gc.set_threshold(GC_YOUNG_THRESHOLD, *gc.get_threshold()[1:])
    # the free-mass solver's one-time ahead-of-time build (ultradrill_cli.aot) says so on a
    # terminal: the first run of a command that needs it waits 10-80 s
    if err.is_terminal:
        aot.on_build = lambda note: err.print(f"udrill: {note}", style="dim")
    # a warning is a message to the user, not to a developer: its text, not the source line
    warnings.showwarning = _show_warning
    try:
        # SIGTERM (a scheduler, `kill`, a CI timeout) stops a command as Ctrl-C does: exit
        # 130, "interrupted", nothing half-written (sweep and tune keep what they finished)
        with interruptible():
            app()
    except KeyboardInterrupt:
        err.print("interrupted")
        sys.exit(EXIT_INTERRUPTED)
    except BrokenPipeError:
        # the reader of stdout left (`udrill drill | head -1`): nothing more to say; the exit
        # code of a writer that SIGPIPE stopped, 128 + 13, not a solver's failure
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(EXIT_BROKEN_PIPE)
    except SystemExit as exc:
        # Typer turns a Ctrl-C that no command handled into a silent exit 130 (typer.Exit from
        # the KeyboardInterrupt): say so. A command that handled it (sweep, tune) has said what
        # it kept and exits 130 on its own, with no KeyboardInterrupt as the cause.
        cause = getattr(exc.__context__, "__cause__", None)
        if exc.code == EXIT_INTERRUPTED and isinstance(cause, KeyboardInterrupt):
            err.print("interrupted")
        if isinstance(exc.__context__, BrokenPipeError):
            # Click turns a closed stdout into exit 1, which reads as a solver's failure
            sys.exit(EXIT_BROKEN_PIPE)
        raise
    finally:
        # the command is over (its result written or refused): a Ctrl-C while the interpreter
        # shuts down (joining the workers' threads) changes nothing and prints no traceback
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        # and nothing it leaves needs collecting: the process's exit frees it. Frozen, the
        # objects left are not traversed again by the interpreter's last garbage collections
        # (numba's compiler state alone took them 0.15 s after a drill, docs/benchmarks.md);
        # atexit handlers still run, and objects are still freed by reference counting
        gc.freeze()
