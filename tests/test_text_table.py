"""report/text_table.py draws sus's tables as rich does on a plain console, character for character.

The second method is rich itself: every command table (modes, shape, tf, noise, equilibrium) and
several hundred random tables are drawn by ``TextTable.plain`` and by rich's Console (the
same table as a ``rich.table.Table``) at many widths; wherever ``plain`` takes a table it must
give rich's text exactly, and it must take the commands' tables at the usual widths (else the
comparison would be empty). On a terminal the CLI still prints through rich.
"""

import io
import random
import sys

import numpy as np
import pytest
from rich.cells import cell_len
from rich.console import Console

import sus_cli
from sus_cli.report import tables
from sus_cli.report import text_table
from sus_cli.report.text_table import TextTable, plain_console_width

WIDTHS = [24, 40, 57, 80, 101, 132, 200]


def _rich(table: TextTable, width: int) -> str:
    out = io.StringIO()
    Console(file=out, width=width).print(table.to_rich())
    return out.getvalue()


def test_rich_prints_a_text_table_as_its_rich_table():
    table = TextTable(title="t", caption="c")
    table.add_column("N", justify="right")
    table.add_row("1")
    out = io.StringIO()
    Console(file=out, width=40).print(table)
    assert out.getvalue() == _rich(table, 40) == table.plain(40)


@pytest.fixture(scope="module")
def command_tables():
    quad, toy = sus_cli.load_model("quad"), sus_cli.load_model("toy")
    out = {}
    for model in (quad, toy):
        modes = model.modes()
        out[f"modes {model.name}"] = tables.modes_table(model, modes, 0.3)
        out[f"shape {model.name}"] = tables.shape_table(model, modes[2])
        out[f"shape body-fixed {model.name}"] = tables.shape_table(model, modes[0], body_fixed=True)
        coords, wires = tables.equilibrium_tables(model, model.equilibrium())[0]
        out[f"equilibrium {model.name}"], out[f"wires {model.name}"] = coords, wires
    f = np.logspace(-1, 2, 50)
    tf = quad.transfer(["x00", "yaw00"], ["x3", "pitch3"], f=f)
    responses = [{"input": i, "output": o, "unit": "m/m", "value": tf[o, i]}
                 for i in ("x00", "yaw00") for o in ("x3", "pitch3")]
    out["tf quad"] = tables.tf_table(quad, f, responses[:1])
    out["tf quad, four responses"] = tables.tf_table(quad, f, responses)   # wider than 80: rich's ellipses
    noise = quad.noise("x3", f=f)
    out["noise quad"], _ = tables.noise_table(quad, f, noise.asd, noise.contributions, "m/√Hz", "x3", [293.0])
    return out


def test_the_command_tables_are_drawn_as_rich_draws_them(command_tables):
    for name, table in command_tables.items():
        for width in WIDTHS:
            plain = table.plain(width)
            if plain is not None:
                assert plain == _rich(table, width), (name, width)
        if "four" not in name:   # the fast path is taken for what the commands print by default
            assert table.plain(80) is not None and table.plain(200) is not None, name


def test_random_tables_are_drawn_as_rich_draws_them():
    rng = random.Random(14)
    words = ["a", "bb", "ccc", "x3(+0.607)", "pitch3(+0.510)", "0.325845", "4.49e+03", "–", "≥ 0.3", "f (Hz)",
             "type (|amplitude| ≥ 0.3; unit-norm shape, m and rad)", "", "  ", "two words", "foo  bar ", "m/√Hz"]
    refused = ["[bold]markup[/bold]", ":smile:", "wide 漢字", "tab\there"]   # rich draws these

    def word():
        return rng.choice(refused) if rng.random() < 0.01 else rng.choice(words)

    titles = [None, "Normal modes of quad", "a title long enough to wrap over two or three lines of a narrow table"]
    drawn = 0
    for _ in range(500):
        table = TextTable(title=rng.choice(titles), caption=rng.choice([None, "cap", "aLIGO quad (QUAD v14)"]))
        columns = rng.randint(1, 6)
        for _ in range(columns):
            table.add_column(word(), justify=rng.choice(["left", "right", "center"]),
                             style=rng.choice([None, "bold"]))
        for _ in range(rng.randint(0, 5)):
            table.add_row(*[" ".join(word() for _ in range(rng.randint(0, 6))) for _ in range(columns)])
        width = rng.randint(20, 160)
        plain = table.plain(width)
        if plain is not None:
            drawn += 1
            assert plain == _rich(table, width), (table.columns, table.rows, width)
    assert drawn > 200   # most of them take the fast path, so the comparison means something


def test_what_plain_refuses_rich_draws_differently_or_it_would_not_matter():
    """Markup, emoji codes, wide characters and words wider than their column go to rich."""
    for text in ["[bold]x[/bold]", "a :smile: b", "漢字", "tab\tstop", "line\nbreak"]:
        table = TextTable()
        table.add_column("h")
        table.add_row(text)
        assert table.plain(80) is None, text
    narrow = TextTable()
    narrow.add_column("h")
    narrow.add_row("a-word-wider-than-the-column")
    assert narrow.plain(12) is None and "…" in _rich(narrow, 12)


def test_the_characters_taken_as_one_cell_are_one_cell_for_rich():
    assert all(cell_len(c) == 1 for c in text_table._NARROW)


class _Stream(io.StringIO):
    def __init__(self, tty: bool, encoding: str = "utf-8"):
        super().__init__()
        self.tty, self._encoding = tty, encoding

    def isatty(self):
        return self.tty

    @property
    def encoding(self):
        return self._encoding


@pytest.mark.parametrize("env, tty, encoding", [
    ({}, False, "utf-8"), ({"COLUMNS": "123"}, False, "utf-8"), ({"COLUMNS": "wide"}, False, "utf-8"),
    ({}, True, "utf-8"), ({"FORCE_COLOR": "1"}, False, "utf-8"), ({"TTY_COMPATIBLE": "1"}, False, "utf-8"),
    ({}, False, "ascii")])
def test_the_console_width_is_richs_and_terminals_are_left_to_rich(monkeypatch, env, tty, encoding):
    for key in ("COLUMNS", "FORCE_COLOR", "TTY_COMPATIBLE", "TTY_INTERACTIVE", "JUPYTER_COLUMNS", "JUPYTER_LINES"):
        monkeypatch.delenv(key, raising=False)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    stream = _Stream(tty, encoding)
    console = Console(file=stream)
    width = plain_console_width(stream)
    if console.is_terminal or not console.encoding.startswith("utf"):
        assert width is None
    elif not env:
        assert width == console.width
    else:
        assert width in (None, console.width)
    if env.get("COLUMNS") == "123":
        assert width == 123


def test_the_cli_prints_the_apis_modes_as_rich_would(monkeypatch):
    from typer.testing import CliRunner

    from sus_cli.cli import app

    monkeypatch.setenv("COLUMNS", "80")
    quad = sus_cli.load_model("quad")
    expected = _rich(tables.modes_table(quad, quad.modes(), 0.3), 80)
    run = CliRunner().invoke(app, ["modes", "quad"])
    assert run.exit_code == 0 and run.stdout == expected
    assert "0.325845" in expected   # the table holds the API's numbers (first mode, Hz)


def test_a_terminal_still_gets_richs_styles(monkeypatch):
    from sus_cli import cli

    table = TextTable(title="t")
    table.add_column("N", justify="right")
    table.add_row("1")
    tty = _Stream(True)
    monkeypatch.setattr(sys, "stdout", tty)
    for key in ("TTY_COMPATIBLE", "FORCE_COLOR", "NO_COLOR"):
        monkeypatch.delenv(key, raising=False)
    monkeypatch.setenv("TERM", "xterm-256color")
    cli._print(table)
    assert "\x1b[" in tty.getvalue()   # rich drew it, with its escape codes


def test_the_word_and_emoji_rules_are_richs_patterns():
    """text_table splits words and spots emoji codes without regular expressions (their compilation
    is a millisecond of every start): the same answers as rich's patterns on plain text."""
    import re

    words, emoji = re.compile(r"\s*\S+\s*"), re.compile(r"(:(\S*?)(?:(?:\-)(emoji|text))?:)")
    rng = random.Random(3)
    for _ in range(3000):
        text = "".join(rng.choice("ab :-") for _ in range(rng.randint(0, 12)))
        assert list(text_table._words(text)) == [(m.start(), m.group(0)) for m in words.finditer(text)], text
        assert text_table._emoji_code(text) == bool(emoji.search(text)), text



@pytest.mark.parametrize("args", [["modes", "quad"], ["modes", "quad", "--shape", "2"], ["equilibrium", "toy"],
                                  ["tf", "quad", "--in", "x00", "--out", "x3"], ["noise", "quad", "--out", "x3"]],
                         ids=" ".join)
def test_each_command_prints_what_rich_printed(monkeypatch, args):
    """The whole output of a command, with the tables drawn by text_table and by rich (the code
    before it: ``_print`` falls back to rich when there is no plain width)."""
    from typer.testing import CliRunner

    from sus_cli.cli import app

    def no_rich(self):
        raise AssertionError("drawn by rich")

    monkeypatch.setenv("COLUMNS", "80")
    with monkeypatch.context() as m:   # every table of the command drawn by text_table
        m.setattr(TextTable, "to_rich", no_rich)
        plain = CliRunner().invoke(app, args)
    monkeypatch.setattr(text_table, "plain_console_width", lambda stream=None: None)
    drawn_by_rich = CliRunner().invoke(app, args)
    assert plain.exit_code == drawn_by_rich.exit_code == 0, plain.output
    assert plain.stdout == drawn_by_rich.stdout and "┏" in plain.stdout
