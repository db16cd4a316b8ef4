"""sus_cli/cli/coercion.py against typer's own conversion of option values (pydantic TypeAdapters).

On every parameter of every command, for values a user may type (and defaults), the two
must give the same value, or the same error message; the fast path must also be the one in
use, and must keep pydantic's schema machinery out of a command's start.
"""

import math
import subprocess
import sys
from pathlib import Path

import pytest
import typer.core
import typer.main

from sus_cli.cli import app, coercion

RAW = ["abc", "", " ", "1", "-2", "1.5", "2e3", " 3 ", "1_000", "0x1f", "inf", "-inf", "nan", "1e400", "007",
       "true", "-", "a b", "é", "../x.png", "1,5", 3, 2.5, True, ["x00", "y00"], ("a",), []]


def _parameters():
    group = typer.main.get_command(app)
    out = []

    def walk(g, prefix):
        for name, cmd in g.commands.items():
            if hasattr(cmd, "commands"):
                walk(cmd, prefix + name + " ")
            else:
                out.extend((prefix + name, cmd, p) for p in cmd.params)
    walk(group, "")
    return out


PARAMETERS = _parameters()


def _outcome(runtime, value, param, ctx):
    try:
        got = runtime.coerce(value, param=param, ctx=ctx)
    except Exception as exc:   # BadParameter, or whatever typer raises on a value of the wrong kind
        return type(exc).__name__, str(getattr(exc, "message", exc))
    if isinstance(got, float) and math.isnan(got):
        return "nan"
    return type(got).__name__, got


def test_the_light_conversion_is_installed():
    assert getattr(typer.core.build_runtime_param, "sus_light", False)


@pytest.mark.parametrize("command,cmd,param", PARAMETERS, ids=[f"{c}:{p.name}" for c, _, p in PARAMETERS])
def test_values_and_errors_are_typers(command, cmd, param):
    light, original = typer.core.build_runtime_param, typer.core.build_runtime_param.original
    ctx = typer.core._click.Context(cmd)
    values = RAW + [param.default]
    mine = light(param.type_descriptor)
    theirs = original(param.type_descriptor)
    compared = 0
    for value in values:
        assert _outcome(mine, value, param, ctx) == _outcome(theirs, value, param, ctx), (command, param.name, value)
        compared += 1
    assert compared == len(values)


def test_the_fast_path_covers_every_option_type():
    """Every parameter of sus takes the pydantic-core path (none falls back to TypeAdapters)."""
    for command, _, param in PARAMETERS:
        runtime = typer.core.build_runtime_param(param.type_descriptor)
        assert type(runtime).__name__ == "LightRuntimeParam", (command, param.name, param.type_descriptor.annotation)


def test_a_command_does_not_load_pydantics_schema_machinery(tmp_path):
    code = ("import sys\nfrom sus_cli.cli import app\n"
            "try:\n    app(['validate', 'toy', '--set', 'g=9.8'])\nexcept SystemExit:\n    pass\n"
            "print('loaded:', ' '.join(m for m in ('typer._adapters', 'pydantic.main', 'pydantic.type_adapter',"
            " 'pydantic._internal._generate_schema') if m in sys.modules))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path,
                         env={"PYTHONPATH": str(Path(__file__).resolve().parents[1]), "PATH": ""})
    assert run.stdout.strip().splitlines()[-1] == "loaded:", run.stdout + run.stderr
