"""The physics: energy terms on jets, exact derivatives, equilibrium and linearisation.

This layer knows nothing of YAML, pydantic or the command line; it imports only
:mod:`sus_cli.errors`. Submodules are imported where they are used (nothing here), so
that importing one of them stays cheap.
"""
