"""``--help`` of every command: flags show no metavar, no default is said twice."""

from __future__ import annotations

import pytest
from conftest import udrill

from ultradrill_cli.cli import app

COMMANDS = [c.callback.__name__ for c in app.registered_commands]
WIDE = {"COLUMNS": "200", "NO_COLOR": "1"}


def option_rows(text: str) -> list[str]:
    """The rows of the help's panels, one string per option or argument (wrapped lines
    joined): a row starts on a panel line indented by at most 5 spaces."""
    rows: list[str] = []
    for line in text.splitlines():
        if not line.startswith("│"):
            continue
        body = line.strip("│")
        if len(body) - len(body.lstrip()) <= 5:
            rows.append(body.strip())
        elif rows:
            rows[-1] += " " + body.strip()
    return rows


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_flags_show_no_metavar(command):
    r = udrill(*([command] if command else []), "--help", env=WIDE)
    assert r.returncode == 0, r.stderr
    rows = option_rows(r.stdout)
    flags = {"--help": "Show", "--json": "Print", "--no-save": "Do", "--version": "Print"}
    seen = {row.split()[0]: row.split()[1] for row in rows if row.split()[0] in flags}
    assert "--help" in seen and (command is not None or "--version" in seen)
    # the word after a flag is its help text, not a metavar
    assert seen == {k: flags[k] for k in seen}
    assert "<bool>" not in r.stdout, [row for row in rows if "<bool>" in row]


@pytest.mark.parametrize("command", COMMANDS)
def test_no_default_is_said_twice(command):
    r = udrill(command, "--help", env=WIDE)
    assert r.returncode == 0, r.stderr
    rows = option_rows(r.stdout)
    assert any("Default" in row for row in rows)  # the options say their defaults
    twice = [row for row in rows if "Default" in row and "[default:" in row]
    assert twice == []


def test_option_rows_reads_wrapped_rows():
    text = ("╭─ Options ─╮\n│ --seed   N  Seed. Default: 0.                │\n"
            "│             [default: 0]                     │\n"
            "│ --help       Show this message and exit.     │\n╰──╯\n")
    assert option_rows(text) == ["--seed   N  Seed. Default: 0. [default: 0]",
                                 "--help       Show this message and exit."]


def test_the_sweeps_help_lists_every_alias():
    """``udrill sweep --help`` names every parameter alias the sweep takes (the list is the
    sweep's own, :data:`ultradrill_cli.aliases.ALIASES`: it was written out by hand and had
    lost stem_length, block_velocity and pressure_index)."""
    from ultradrill_cli import sweep

    r = udrill("sweep", "--help", env=WIDE)
    assert r.returncode == 0, r.stderr
    row = next(row for row in option_rows(r.stdout) if row.startswith("--param"))
    names = row.split("an alias (", 1)[1].split(")", 1)[0].replace(" ", "").split(",")
    assert names == list(sweep.ALIASES) and "stem_length" in names
