"""Linear combinations of coordinates: ``x3``, ``zIM - zIRM``, ``0.5*pitch3 + x3``.

Coordinate names may contain dots and signs (``zN.+y``), so names are matched
against the model's list (longest first) rather than parsed as identifiers.
"""

from __future__ import annotations

import re

from ..errors import UsageError

_NUMBER = re.compile(r"\s*((?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)")


def parse_linear(text: str, names: list[str], what: str = "expression") -> dict[str, float]:
    """{coordinate: coefficient} of a linear expression; UsageError if it is not one."""
    ordered = sorted(names, key=len, reverse=True)
    pos, out, n = 0, {}, len(text)

    def skip():
        nonlocal pos
        while pos < n and text[pos].isspace():
            pos += 1

    def number():
        nonlocal pos
        m = _NUMBER.match(text, pos)
        if not m:
            return None
        pos = m.end()
        return float(m.group(1))

    def name():
        nonlocal pos
        skip()
        for candidate in ordered:
            if text.startswith(candidate, pos):
                end = pos + len(candidate)
                if end == n or not (text[end].isalnum() or text[end] in "_."):
                    pos = end
                    return candidate
        return None

    def bad(reason):
        word = re.match(r"[\w.+-]*", text[pos:]).group(0) or text[pos:pos + 1]
        hint = ""
        if reason == "unknown" and not word.strip():
            return UsageError(f"{what} {text!r}: a coordinate is missing at the end")
        if reason == "unknown":
            hint = f" (valid: {', '.join(names)})"
            return UsageError(f"{what} {text!r}: unknown coordinate {word!r}{hint}")
        return UsageError(f"{what} {text!r} is not a linear expression of coordinates ({reason})")

    skip()
    if pos == n:
        raise UsageError(f"{what} is empty")
    while True:
        skip()
        sign = 1.0
        while pos < n and text[pos] in "+-":
            sign = -sign if text[pos] == "-" else sign
            pos += 1
            skip()
        coeff = number()
        skip()
        if coeff is not None:
            if pos < n and text[pos] == "*":
                pos += 1
            elif pos >= n or text[pos] in "+-":
                raise bad("a number without a coordinate")
            coord = name()
        else:
            coord = name()
            coeff = 1.0
        if coord is None:
            raise bad("unknown")
        skip()
        while pos < n and text[pos] in "*/":
            op = text[pos]
            pos += 1
            value = number()
            if value is None:
                raise bad("products of coordinates are not linear")
            coeff = coeff * value if op == "*" else coeff / value
            skip()
        out[coord] = out.get(coord, 0.0) + sign * coeff
        skip()
        if pos == n:
            break
        if text[pos] not in "+-":
            raise bad(f"unexpected {text[pos]!r}")
    return out
