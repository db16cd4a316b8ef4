"""Tolerances: a distribution of a parameter's value, and which copies it acts on.

Written ``NAME=DIST`` (the value is drawn) or ``NAME+=DIST`` (the draw is added to the
nominal value), with DIST one of

* ``normal(mu, sigma)``      (sigma ≥ 0; sigma = 0 gives mu every time)
* ``uniform(a, b)``          (a ≤ b)
* ``triangular(a, mode, b)`` (a ≤ mode ≤ b)
* ``lognormal(mu, sigma)``   (of the logarithm; sigma ≥ 0)

and NAME a parameter, optionally with the copies it addresses after ``@``:

* ``d0`` or ``d0@each``: every element copy whose numbers use ``d0`` (the four wires of a
  mirrored set) gets its own, independent draw; a parameter no element copy uses (a mass)
  gets one draw;
* ``d0@all``: one draw shared by every use (as ``--set d0=…`` would);
* ``d0@UIM.+x-y``: only that copy.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import UsageError

ARGUMENTS = {"normal": 2, "uniform": 2, "triangular": 3, "lognormal": 2}
_FORM = re.compile(r"^\s*([A-Za-z_]\w*)(?:@(\S+?))?\s*(\+?=)\s*([a-z]+)\s*\((.*)\)\s*$")


@dataclass(frozen=True)
class Distribution:
    kind: str
    args: tuple

    @property
    def text(self) -> str:
        return f"{self.kind}({', '.join(f'{a:g}' for a in self.args)})"

    def draw(self, rng: np.random.Generator) -> float:
        a = self.args
        if self.kind == "normal":
            return float(a[0] + a[1] * rng.standard_normal())
        if self.kind == "uniform":
            return float(a[0] + (a[1] - a[0]) * rng.random())
        if self.kind == "triangular":
            return float(a[0]) if a[0] == a[2] else float(rng.triangular(a[0], a[1], a[2]))
        return float(math.exp(a[0] + a[1] * rng.standard_normal()))

    @property
    def spread(self) -> float:
        """The standard deviation of the distribution (of the value for lognormal)."""
        a = self.args
        if self.kind == "normal":
            return a[1]
        if self.kind == "uniform":
            return (a[1] - a[0]) / math.sqrt(12)
        if self.kind == "triangular":
            lo, c, hi = a
            return math.sqrt((lo * lo + c * c + hi * hi - lo * c - lo * hi - c * hi) / 18)
        return math.sqrt((math.exp(a[1] ** 2) - 1) * math.exp(2 * a[0] + a[1] ** 2))


@dataclass(frozen=True)
class Tolerance:
    parameter: str
    scope: str             # "each", "all" or a copy name
    distribution: Distribution
    offset: bool           # True: the draw is added to the nominal value (``+=``)

    @property
    def text(self) -> str:
        scope = "" if self.scope == "each" else f"@{self.scope}"
        return f"{self.parameter}{scope}{'+=' if self.offset else '='}{self.distribution.text}"


def distribution(kind: str, args, where: str = "") -> Distribution:
    """A checked distribution; an impossible one is a one-line error naming ``where``."""
    prefix = f"{where}: " if where else ""
    if kind not in ARGUMENTS:
        raise UsageError(f"{prefix}unknown distribution '{kind}' (choose from {', '.join(ARGUMENTS)})")
    try:
        args = tuple(float(a) for a in args)
    except (TypeError, ValueError):
        raise UsageError(f"{prefix}{kind}(...) takes numbers (got {', '.join(map(str, args))})") from None
    if len(args) != ARGUMENTS[kind]:
        raise UsageError(f"{prefix}{kind} takes {ARGUMENTS[kind]} numbers (got {len(args)})")
    if not all(math.isfinite(a) for a in args):
        raise UsageError(f"{prefix}{kind}(...) takes finite numbers")
    if kind in ("normal", "lognormal") and args[1] < 0:
        raise UsageError(f"{prefix}{kind}: sigma must not be negative (got {args[1]:g})")
    if kind == "uniform" and args[0] > args[1]:
        raise UsageError(f"{prefix}uniform(a, b) needs a ≤ b (got {args[0]:g} > {args[1]:g})")
    if kind == "triangular" and not args[0] <= args[1] <= args[2]:
        raise UsageError(f"{prefix}triangular(a, mode, b) needs a ≤ mode ≤ b")
    return Distribution(kind, args)


def parse_tolerance(text: str) -> Tolerance:
    """``NAME[@SCOPE]=DIST(...)`` or ``NAME[@SCOPE]+=DIST(...)``."""
    m = _FORM.match(text)
    if not m:
        raise UsageError(f"--tolerance {text!r}: use NAME=normal(mu,sigma), NAME+=uniform(a,b), "
                         "NAME@all=… or NAME@COPY=…")
    name, scope, op, kind, args = m.groups()
    parts = [a.strip() for a in args.split(",")] if args.strip() else []
    return Tolerance(name, scope or "each", distribution(kind, parts, f"--tolerance {text}"), op == "+=")
