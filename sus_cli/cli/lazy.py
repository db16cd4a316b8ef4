"""Only the command being run is built.

typer turns every command of an app into click objects (options, help texts, type
conversions) on each start: ~30 ms for sus's commands, for a run that needs one of them.
``narrowed`` gives the app with just the command named first on the command line; its
parsing, help and errors are that command's in the whole app (``tests/test_startup.py``
compares the two). Anything else (``sus``, ``sus --help``, ``sus --version``, a mistyped
command) gets the whole app.
"""

from __future__ import annotations

import copy


def narrowed(app, args: list[str]):
    """``app`` (a typer.Typer with a callback) with only the command or group ``args[0]`` names."""
    from typer.main import get_command_name

    if not args or app.registered_callback is None:   # without a callback one command would become the app
        return app
    commands = [c for c in app.registered_commands
                if (c.name or get_command_name(c.callback.__name__)) == args[0]]
    groups = [g for g in app.registered_groups if g.name == args[0]]
    if len(commands) + len(groups) != 1:
        return app
    one = copy.copy(app)
    one.registered_commands, one.registered_groups = commands, groups
    return one
