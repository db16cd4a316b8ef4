"""The error hierarchy of sus.

Every error a user can cause is a :class:`SusError`; the CLI prints it as one
line and exits with code 1. Like pint's errors, each class also subclasses the
builtin exception it resembles, so ``except ValueError`` works in notebooks.
"""

from __future__ import annotations


class SusError(Exception):
    """Base class of every error sus reports to a user."""


class ModelError(SusError, ValueError):
    """A model file that cannot be read, validated or compiled.

    ``file``, ``line`` and ``column`` (1-based) locate the offending key;
    ``key`` is its dotted path (``bodies[0].mass``).
    """

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 column: int | None = None, key: str | None = None):
        self.message = message
        self.file = file
        self.line = line
        self.column = column
        self.key = key
        self.others: list[ModelError] = []  # further errors found in the same pass (sus validate lists them)
        super().__init__(self.__str__())

    def __str__(self) -> str:
        if self.file is None:
            return f"{self.key}: {self.message}" if self.key else self.message
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        key = f" {self.key}:" if self.key else ""
        return f"{where}:{key} {self.message}"


class EquilibriumError(SusError, RuntimeError):
    """The static equilibrium could not be found, or it is unstable."""


class UsageError(SusError, ValueError):
    """A bad command-line value (unknown coordinate, bad --set, ...)."""
