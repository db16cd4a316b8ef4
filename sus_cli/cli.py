"""The `sus` command line: thin typer commands over the sus_cli API.

Results go to stdout, diagnostics to stderr, so ``--json`` output pipes cleanly.
Every user error is one line on stderr and exit code 1 (``--debug`` shows the
traceback).
"""

from __future__ import annotations

import json
import sys
from typing import Annotated, Optional

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode="rich",
                  help="Model the suspensions of gravitational-wave detectors: "
                       "equilibrium, normal modes and more, from a YAML model.\n\n"
                       "Example: [bold]sus modes quad[/bold]")

ModelArg = Annotated[str, typer.Argument(help="Model file (.yaml) or bundled model name (quad, toy).",
                                         show_default=True)]
SetOpt = Annotated[Optional[list[str]], typer.Option(
    "--set", metavar="NAME=VALUE", help="Override a parameter (repeatable); dependants are re-evaluated.")]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object to stdout.")]
DebugOpt = Annotated[bool, typer.Option("--debug", help="Show a traceback on errors.")]


def _stderr():
    from rich.console import Console

    return Console(stderr=True)


def _run(debug: bool, job):
    from .errors import SusError

    try:
        return job()
    except SusError as exc:
        if debug:
            raise
        print(f"error: {exc}", file=sys.stderr)
        raise typer.Exit(1) from None


def _load(model: str, sets):
    from .api import load_model
    from .params import parse_assignments

    loaded = load_model(model, overrides=parse_assignments(sets or []))
    if loaded.compiled.unsupported:
        print(f"warning: {loaded.compiled.file}: no elastic path to the support for bodies "
              f"{', '.join(loaded.compiled.unsupported)}: held at nominal; their modes are zero (free) modes",
              file=sys.stderr)
    return loaded


def _print_json(data):
    sys.stdout.write(json.dumps(data, indent=2) + "\n")


@app.command(epilog="Example: sus modes quad --set m3=40 --threshold 0.3")
def modes(model: ModelArg = "quad", set_: SetOpt = None,
          threshold: Annotated[float, typer.Option(help="Show coordinates with |amplitude| above this "
                                                        "in the type column.")] = 0.3,
          json_: JsonOpt = False, debug: DebugOpt = False):
    """Normal modes about the static equilibrium: frequency and dominant coordinates."""
    from . import tables

    def job():
        loaded = _load(model, set_)
        result = loaded.modes()
        if json_:
            _print_json(tables.modes_dict(loaded, result, threshold))
        else:
            from rich.console import Console

            Console().print(tables.modes_table(loaded, result, threshold))

    _run(debug, job)


@app.command(epilog="Example: sus equilibrium quad --json")
def equilibrium(model: ModelArg = "quad", set_: SetOpt = None, json_: JsonOpt = False, debug: DebugOpt = False):
    """Static equilibrium: coordinates, float positions, wire tensions and residual forces."""
    from . import tables

    def job():
        loaded = _load(model, set_)
        eq = loaded.equilibrium()
        if json_:
            _print_json(tables.equilibrium_dict(loaded, eq))
        else:
            from rich.console import Console

            console = Console()
            parts, footer = tables.equilibrium_tables(loaded, eq)
            for part in parts:
                console.print(part)
            console.print(footer)

    _run(debug, job)


@app.command(epilog="Example: sus validate models/quad.yaml")
def validate(model: ModelArg = "quad", set_: SetOpt = None, json_: JsonOpt = False, debug: DebugOpt = False):
    """Parse, validate and compile a model; print a one-screen summary or the error."""
    from . import tables

    def job():
        loaded = _load(model, set_)
        data, rows = tables.summary(loaded)
        if json_:
            _print_json(data)
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"{data['model']} ({data['file']}): valid", show_header=False)
        table.add_column(style="bold")
        table.add_column()
        for key, value in rows:
            table.add_row(key, value)
        Console().print(table)

    _run(debug, job)


def main():  # pragma: no cover - console-script entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
