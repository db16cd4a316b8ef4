"""Named inputs and outputs: coordinates, forces, actuators and their linear combinations.

One vocabulary for every analysis (transfer functions, noise, state space):

* inputs: a support coordinate (``x00``: a displacement), a body or float coordinate or
  ``F_<coordinate>`` (``x3`` or ``F_x3``: a generalised force on it), an actuator the model
  declares, a named input of the model, or a linear combination (``zIM - zIRM``);
* outputs: a body or float coordinate, a linear combination, a named output, or the force
  of the suspension on the support ``F_<support coordinate>`` (``F_x00``).

Coordinate names may contain dots and signs (``zN.+y``), so names are matched
against the model's list (longest first) rather than parsed as identifiers.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..errors import UsageError

ANGLES = ("yaw", "pitch", "roll")


@dataclass
class Signal:
    """An input or output: a vector over all coordinates and what it means."""

    label: str
    vector: np.ndarray    # over all coordinates
    kind: str             # "displacement" (support input or coordinate output), "force" or "reaction"
    unit: str             # m, rad, N, N·m


def _unit(dofs, force: bool) -> str:
    angular = {d in ANGLES for d in dofs}
    if angular == {True}:
        return "N·m" if force else "rad"
    if angular == {False}:
        return "N" if force else "m"
    return "N|N·m" if force else "m|rad"


def input_signal(compiled, x: np.ndarray, text: str) -> Signal:
    """The input named ``text`` of a compiled model linearised at coordinates ``x``."""
    text = compiled.named_inputs.get(text, text)
    n = len(compiled.coordinates)
    for act in compiled.actuators:
        if act.name == text:
            from ..mechanics.kinematics import Context

            vec = np.zeros(n)
            vec[list(act.deps)] = act.generalised_force(Context(x, list(act.deps), compiled.order))
            return Signal(text, vec, "force", "N")
    index = compiled.index
    movable = [c.name for c in compiled.coordinates if c.kind in ("var", "float")]
    forces = {f"F_{name}": name for name in movable}
    names = [c.name for c in compiled.coordinates] + list(forces)
    coeffs = parse_linear(text, names, "input")
    targets = {forces.get(name, name): v for name, v in coeffs.items()}
    kinds = {compiled.coordinates[index[name]].kind for name in targets}
    if "param" in kinds and kinds != {"param"}:
        raise UsageError(f"input {text!r} mixes support coordinates (displacement inputs) with body "
                         f"coordinates (force inputs)")
    vec = np.zeros(n)
    for name, v in coeffs.items():
        vec[index[forces.get(name, name)]] += v
    dofs = [compiled.coordinates[index[name]].dof for name in targets]
    if kinds == {"param"}:
        return Signal(text, vec, "displacement", _unit(dofs, False))
    return Signal(text, vec, "force", _unit(dofs, True))


def output_signal(compiled, text: str) -> Signal:
    """A coordinate output, or a reaction force on the support (``F_x00``: the force and
    torque the suspension exerts on the support, N and N·m)."""
    text = compiled.named_outputs.get(text, text)
    index = compiled.index
    reactions = {f"F_{c.name}": c.name for c in compiled.coordinates if c.kind == "param"}
    names = [c.name for c in compiled.coordinates if c.kind in ("var", "float")]
    coeffs = parse_linear(text, names + list(reactions), "output")
    kinds = {name in reactions for name in coeffs}
    if kinds == {True, False}:
        raise UsageError(f"output {text!r} mixes coordinates and reaction forces")
    vec = np.zeros(len(compiled.coordinates))
    for name, v in coeffs.items():
        vec[index[reactions.get(name, name)]] = v
    dofs = [compiled.coordinates[index[reactions.get(name, name)]].dof for name in coeffs]
    if kinds == {True}:
        return Signal(text, vec, "reaction", _unit(dofs, True))
    return Signal(text, vec, "displacement", _unit(dofs, False))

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
