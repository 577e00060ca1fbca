"""Every example command of the README and of docs/ runs, so the docs cannot drift.

The examples are collected from the Markdown: every ```bash (or sh, shell, console) block.
Its ``udrill ...`` lines run in this process (``conftest.udrill``), in a fresh directory per
block with ``configs/`` of the repository beside it, in order, so a later line may use a file
an earlier one wrote.

Markers, an HTML comment on the line before a block's opening fence (invisible on the site):

- ``<!-- not run: REASON -->``: the block is not run (installation, cluster start-up, the test
  suite itself); the reason is required.
- ``<!-- test: ARGS -->``: ARGS are appended to every ``udrill`` line of the block (short
  durations: ``--set simulation.drill.duration=0.5``).

A line's trailing ``# exits N`` comment gives the exit code it must end with (default 0).
Every other line of a run block must be a ``udrill`` command, a comment or blank, and every
fence must name its language, so nothing runnable hides from this test.
"""

from __future__ import annotations

import glob
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest
from conftest import udrill

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]

FENCE = re.compile(r"^(`{3,})(.*)$")
MARKER = re.compile(r"^<!--\s*(not run|test):\s*(.*?)\s*-->$")
EXITS = re.compile(r"#\s*exits\s+(\d+)")

#: what every run block gets (MPLBACKEND: figures without a display)
ENV = {"MPLBACKEND": "Agg", "COLUMNS": "100"}


@dataclass
class Block:
    page: str
    line: int  # of the opening fence, 1-based
    lang: str
    lines: list[str]
    marker: tuple[str, str] | None  # ("not run" | "test", text)

    @property
    def id(self) -> str:
        return f"{self.page}:{self.line}"


def blocks(path: Path) -> list[Block]:
    """The fenced blocks of a Markdown page, with the marker comment before each."""
    out, text = [], path.read_text(encoding="utf-8").splitlines()
    i, last = 0, ""
    while i < len(text):
        m = FENCE.match(text[i].strip())
        if m is None:
            if text[i].strip():
                last = text[i].strip()
            i += 1
            continue
        fence, lang, start = m.group(1), m.group(2).strip(), i
        body = []
        i += 1
        while i < len(text) and text[i].strip() != fence:
            body.append(text[i])
            i += 1
        mk = MARKER.match(last)
        out.append(Block(str(path.relative_to(ROOT)), start + 1, lang, body,
                         (mk.group(1), mk.group(2)) if mk else None))
        last, i = "", i + 1
    return out


def commands(block: Block) -> list[tuple[list[str], int, str]]:
    """(argv after ``udrill``, expected exit code, source line) of each command of a block."""
    joined, buf = [], ""
    for raw in block.lines:
        if raw.rstrip().endswith("\\"):
            buf += raw.rstrip()[:-1] + " "
            continue
        joined.append(buf + raw)
        buf = ""
    out = []
    for line in joined:
        words = shlex.split(line, comments=True)
        if not words:
            continue
        assert words[0] == "udrill", (
            f"{block.id}: {line!r} is not a udrill command; mark the block "
            "<!-- not run: REASON --> if it must not run")
        m = EXITS.search(line)
        out.append((words[1:], int(m.group(1)) if m else 0, line.strip()))
    return out


ALL = [b for page in PAGES for b in blocks(page)]
SHELL = ("bash", "sh", "shell", "console")
RUN = [b for b in ALL if b.lang in SHELL and (b.marker is None or b.marker[0] == "test")]


def test_pages_have_examples_and_fences_name_their_language():
    assert any(b.page == "README.md" for b in RUN)
    assert len(RUN) >= 20
    unnamed = [b.id for b in ALL if not b.lang]
    assert not unnamed, f"fences without a language (```bash, ```text, ...): {unnamed}"


def test_no_udrill_command_hides_in_a_block_that_is_not_run():
    # a block of any language with a line that starts with `udrill ` runs, unless it is marked
    # <!-- not run: REASON --> (a synopsis, an installation, a cluster)
    hidden = [b.id for b in ALL if b not in RUN and not (b.marker and b.marker[0] == "not run")
              and any(line.strip().startswith("udrill ") for line in b.lines)]
    assert not hidden, f"udrill commands in blocks that do not run: {hidden}"


def test_not_run_blocks_give_a_reason():
    for b in ALL:
        if b.marker and b.marker[0] == "not run":
            assert len(b.marker[1]) >= 10, f"{b.id}: say why the block is not run"


def test_readme_first_block_is_the_setup_command():
    # .ci/run relies on it
    first = next(b for b in blocks(ROOT / "README.md") if b.lang == "bash")
    assert first.lines == ["pip install -e '.[all]' && udrill impedance"]


def test_the_configs_the_docs_use_are_shipped():
    for b in RUN:
        for argv, _, line in commands(b):
            for word in argv:
                if word.startswith("configs/") and "*" not in word:
                    assert (ROOT / word).is_file(), f"{b.id}: {line!r} uses {word}"


@pytest.mark.parametrize("block", RUN, ids=[b.id for b in RUN])
def test_example_block_runs(block, tmp_path):
    (tmp_path / "configs").symlink_to(ROOT / "configs", target_is_directory=True)
    extra = shlex.split(block.marker[1]) if block.marker else []
    cmds = commands(block)
    assert cmds, f"{block.id}: a bash block with no udrill command"
    for argv, expected, line in cmds:
        args = []
        for word in argv:
            hits = sorted(glob.glob(word, root_dir=tmp_path)) if "*" in word else []
            args.extend(hits or [word])
        run = udrill(*args, *extra, cwd=tmp_path, env=ENV)
        assert run.returncode == expected, (
            f"{block.id}: {line!r} exited {run.returncode}, not {expected}\n"
            f"stdout:\n{run.stdout[-2000:]}\nstderr:\n{run.stderr[-2000:]}")
