"""``python -m sus_cli.cli``: the same as the ``sus`` command."""

from . import main

main()
