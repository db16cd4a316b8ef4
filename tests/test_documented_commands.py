"""Every documented command runs: the `sus ...` lines of the fenced code blocks of README.md
and docs/*.md, and every `Example: sus ...` of the command line's own help (read from the
typer app, not copied here).

Each runs in-process (typer's CliRunner) in an empty temporary directory, with the
repository's paths (docs/..., tests/..., models/...) made absolute, and must exit 0 with
output: something on stdout, or the files it names (--plot, --csv, -o/--output, --animate,
`> FILE`) written and non-empty. A documented command must use today's flag names (no
deprecation note), and every file it leaves behind must be non-empty.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
import typer.main
from typer.testing import CliRunner

from sus_cli.cli import app

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.S | re.M)
EXAMPLE = re.compile(r"Example: (sus\s.*)")
FILE_OPTIONS = {"--plot", "--csv", "-o", "--output", "--animate"}


def documented() -> list[tuple[str, str]]:
    """(where, command line) for every `sus ` line in a fenced block of the docs."""
    found = []
    for path in DOCS:
        for block in FENCE.findall(path.read_text()):
            for line in block.splitlines():
                if line.strip().startswith("sus "):
                    found.append((path.relative_to(ROOT).as_posix(), line.strip()))
    return found


def examples() -> list[tuple[str, str]]:
    """(where, command line) for every `Example: sus ...` in the app's and the commands' help."""
    group = typer.main.get_command(app)
    found = [("sus --help", m) for m in EXAMPLE.findall(group.help or "")]
    commands = list(group.commands.items())
    while commands:   # and of the subcommands of a group (sus import sumcon)
        name, command = commands.pop(0)
        for text in (command.help or "", command.epilog or ""):
            found += [(f"sus {name} --help", m.strip()) for m in EXAMPLE.findall(text)]
        commands += [(f"{name} {sub}", c) for sub, c in getattr(command, "commands", {}).items()]
    return found


def unique(found):
    """One run per distinct command line (README, docs and --help repeat some)."""
    seen, out = set(), []
    for where, line in found:
        key = tuple(shlex.split(line, comments=True))
        if key not in seen:
            seen.add(key)
            out.append((where, line))
    return out


ALL = documented() + examples()
COMMANDS = unique(ALL)


def parse(line: str):
    """argv (after `sus`), the file stdout is redirected to (or None), the files named."""
    words = shlex.split(line, comments=True)
    assert words[0] == "sus", line
    words = words[1:]
    redirect = None
    if ">" in words:
        k = words.index(">")
        redirect, words = words[k + 1], words[:k]
    argv = []
    for word in words:
        if re.match(r"(docs|tests|models)/", word) and (ROOT / word).exists():
            word = str(ROOT / word)
        argv.append(word)
    named = [argv[k + 1] for k, word in enumerate(argv[:-1])
             if word in FILE_OPTIONS and argv[k + 1] != "-"]
    return argv, redirect, named


def shell_words(line: str) -> list[str]:
    """The words a POSIX shell makes of a line: unquoted ( ) < > | ; & are its own tokens."""
    lexer = shlex.shlex(line, posix=True, punctuation_chars=True)
    lexer.whitespace_split, lexer.commenters = True, "#"
    return list(lexer)


@pytest.mark.parametrize("where, line", COMMANDS, ids=[f"{w}: {c}" for w, c in COMMANDS])
def test_documented_command_is_one_shell_command(where, line):
    """Pasted into bash it runs as written: `normal(0,1e-4)` unquoted is a syntax error and
    `--limit f1>0.33` a redirection to a file named 0.33, so such words must be quoted."""
    assert shell_words(line) == shlex.split(line, comments=True), f"{where}: {line}: quote the shell characters"


def test_the_docs_and_the_help_have_commands():
    where = {w for w, _ in ALL}
    assert "README.md" in where and "docs/dynamics.md" in where
    # every command's --help has at least one example, and each is collected here
    for name in typer.main.get_command(app).commands:
        assert f"sus {name} --help" in where, name
    assert len(COMMANDS) >= 25


@pytest.mark.parametrize("where, line", COMMANDS, ids=[f"{w}: {c}" for w, c in COMMANDS])
def test_documented_command_runs(where, line, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv, redirect, named = parse(line)
    if "--animate" in argv:      # the same GIF code path with 3 frames instead of 24 (20 s -> 3 s)
        import functools

        from sus_cli.report import plots3d

        real = plots3d.animate

        @functools.wraps(real)
        def quick(*args, **kw):
            return real(*args, **{**kw, "frames": 3})

        monkeypatch.setattr(plots3d, "animate", quick)
    result = CliRunner().invoke(app, argv)
    assert result.exit_code == 0, f"{where}: {line}\n{result.stderr}\n{result.exception!r}"
    assert "Traceback" not in result.output
    assert "deprecated" not in result.stderr, f"{where}: {line} uses an old flag name: {result.stderr}"
    if redirect is not None:
        (tmp_path / redirect).write_text(result.stdout)
        named.append(redirect)
    for name in named:                          # the files the command line names
        path = tmp_path / name
        assert path.is_file() and path.stat().st_size > 0, f"{where}: {line} did not write {name}"
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    for path in written:                        # including default names (toy.png, quad_ss.m)
        assert path.stat().st_size > 0, f"{where}: {line} wrote an empty {path.name}"
        assert not path.name.startswith("."), f"{where}: {line} left a temporary file {path.name}"
    assert len(result.stdout.strip()) > 20 or written, f"{where}: {line} printed nothing and wrote nothing"


def test_readme_python_example_runs(tmp_path, monkeypatch):
    """README's "From Python" block runs as written (it writes mode1.png here)."""
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## From Python"):]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    exec(compile(code, "README.md (From Python)", "exec"), {})
    assert (tmp_path / "mode1.png").stat().st_size > 0
