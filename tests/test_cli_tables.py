"""Tables on an 80-column terminal: a number is never cut, wrapped or ellipsized; a table wider
than the console is split into several, each repeating its first column(s)."""

from __future__ import annotations

import json
import math

import h5py
import pytest
from conftest import udrill
from rich.console import Console
from rich.table import Table

from ultradrill_cli import show

NARROW = {"COLUMNS": "80", "NO_COLOR": "1"}


def tokens(text: str) -> set[str]:
    """Every whitespace-separated word of a table's text, box characters left out."""
    for ch in "│┃┏┓┗┛┡┩└┘┳┻╇╈┼━─":
        text = text.replace(ch, " ")
    return set(text.split())


def assert_fits(text: str, width: int = 80) -> None:
    assert "…" not in text
    assert max(len(line.rstrip()) for line in text.splitlines()) <= width, text


def test_a_wide_table_is_split_and_repeats_its_first_columns():
    table = Table(title="wide", caption="the end")
    table.add_column("case", justify="right")
    table.add_column("note")
    names = [f"figure_number_{k}_long_name" for k in range(9)]
    for name in names:
        table.add_column(name, justify="right")
    values = [[1.37923e-06 * (k + 1) * 10 ** i for k in range(9)] for i in range(3)]
    for i, row in enumerate(values):
        table.add_row(str(i), "a note in words that may wrap", *[show.fmt(v) for v in row])
    console = Console(width=80, record=True)
    show.print_wide(table, console, keep=2)
    text = console.export_text()
    assert_fits(text)
    words = tokens(text)
    assert {show.fmt(v) for row in values for v in row} <= words  # each number whole
    parts = text.count("┃ case")
    assert parts >= 2 and text.count("┃ note") >= parts  # the first two columns in each part
    assert text.count("wide") == 1 and text.count("the end") == 1
    assert text.index("wide") < text.index("┃ case") and text.rindex("the end") > text.rindex(
        "┃ case")


def test_a_table_that_fits_is_printed_whole():
    table = Table(title="narrow")
    table.add_column("figure")
    table.add_column("value", justify="right")
    table.add_row("stem_impacts", show.fmt(1.234567e-05))
    console = Console(width=80, record=True)
    show.print_wide(table, console)
    text = console.export_text()
    assert text.count("┃ figure") == 1 and "1.23457e-05" in tokens(text)


@pytest.fixture(scope="module")
def impact_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "s.h5"
    r = udrill("sweep", "--param", "u0=10um:30um:4", "--set",
               "simulation.impact.duration=0.2", "--jobs", "1", "--out", out, env=NARROW)
    assert r.returncode == 0, r.stderr
    return out, r.stdout


def _figures(path) -> dict[str, list[str]]:
    """Each numeric summary figure of a sweep file, formatted, case by case."""
    with h5py.File(path, "r") as f:
        summaries = [json.loads(s) for s in f["sweep"]["summary_json"][()]]
    keys = [k for k, v in summaries[0].items()
            if isinstance(v, (int, float)) and not isinstance(v, bool) and k != "status"]
    return {k: [show.fmt(s[k]) for s in summaries] for k in keys}


def test_sweep_table_on_80_columns(impact_sweep):
    path, text = impact_sweep
    assert_fits(text)
    words = tokens(text)
    columns = _figures(path)
    shown = [k for k, v in columns.items() if len(set(v)) > 1][:4]  # the table's figures
    assert len(shown) == 4
    for k in shown:  # every case's number, whole: no column cropped away
        assert set(columns[k]) <= words, (k, columns[k])


def test_show_of_a_sweep_on_80_columns(impact_sweep):
    path, _ = impact_sweep
    r = udrill("show", path, env=NARROW)
    assert r.returncode == 0, r.stderr
    head = r.stdout[r.stdout.index("/sweep"):]
    assert_fits(head)
    desc = show.describe(path)
    words = tokens(head)
    numbers = [show.fmt(row[c]) for row in desc["sweep"]["head"]
               for c in desc["sweep"]["columns"] if isinstance(row.get(c), float)]
    assert len(numbers) >= 8 and set(numbers) <= words, set(numbers) - words


def test_drill_rock_all_on_80_columns():
    args = ["drill", "--rock", "all", "--no-save", "--band-samples", "0"]
    r = udrill(*args, env=NARROW)
    assert r.returncode == 0, r.stderr
    assert_fits(r.stdout)
    rows = json.loads(udrill(*args, "--json").stdout)["rocks"]
    words = tokens(r.stdout)
    for row in rows:
        rate, err = row["rate_mm_min"], row["log_error"]
        assert show._g3(rate) in words
        assert {f"{err:+.2f}", f"(x{math.exp(err):.2f})"} <= words, row["rock"]
