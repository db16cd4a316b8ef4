"""The version of sus (one place: the package, the CLI and every export read it here)."""

__version__ = "0.1.0"
