"""Per-copy parameter values: one mirrored copy (``UIM.+x-y``) sees its own value of a parameter.

A parameter such as ``d0`` is shared by every copy of a mirrored element: ``--set d0=…``
moves all four wires at once. A build tolerance acts on each wire separately (Barton's
"Suspension Dynamics Modeling for (TAMA and) LIGO and KAGRA": a 0.5 mm error in one wire's
break-off couples pitch into yaw), so a copy can be given its own values:
``copy_overrides={"UIM.+x-y": {"d0": 0.0015}}``. The parameters are resolved again for that
copy with its overrides, and every parameter whose value changes (``d0`` and its dependants)
is renamed, in that copy's expressions only, to a fresh name bound to the copy's value.
Elements' materials and bodies keep the shared values.
"""

from __future__ import annotations

import re

from ..mechanics.expressions import ExpressionError
from .parameters import names_in

# fields of an element that name things rather than hold an expression of the parameters
IDENTIFIER_FIELDS = frozenset({"name", "id", "body", "blade", "float", "on", "material", "model", "label",
                               "kind", "thermoelastic", "loss", "losses", "sum", "direction_of"})
SECTIONS = ("blades", "floats", "springs", "wires", "dampers", "actuators")


def fresh_name(parameter: str, copy: str, taken) -> str:
    """A parameter name for ``parameter`` as seen by ``copy`` that no other name uses."""
    base = f"{parameter}__" + re.sub(r"\W", "_", copy)
    name, k = base, 1
    while name in taken:
        k += 1
        name = f"{base}_{k}"
    return name


def rename(data, mapping: dict[str, str]):
    """``data`` (a copy's fields) with the parameter names of ``mapping`` renamed in its expressions."""
    if not mapping:
        return data
    if isinstance(data, dict):
        return {k: (v if k in IDENTIFIER_FIELDS else rename(v, mapping)) for k, v in data.items()}
    if isinstance(data, list):
        return [rename(v, mapping) for v in data]
    if isinstance(data, str):
        try:
            used = names_in(data)
        except ExpressionError:
            return data
        for old in used & set(mapping):
            data = re.sub(rf"(?<![\w.]){re.escape(old)}(?!\w)", mapping[old], data)
        return data
    return data


def expression_names(data) -> set[str]:
    """Every name used in the expressions of ``data`` (a copy's fields)."""
    if isinstance(data, dict):
        return set().union(*(expression_names(v) for k, v in data.items() if k not in IDENTIFIER_FIELDS))
    if isinstance(data, list):
        return set().union(*(expression_names(v) for v in data))
    if isinstance(data, str):
        try:
            return names_in(data)
        except ExpressionError:
            return set()
    return set()


def dependants(parameters: dict) -> dict[str, set[str]]:
    """Parameter -> every parameter whose expression depends on it, itself included (transitively)."""
    direct = {}
    for name, expr in parameters.items():
        try:
            direct[name] = names_in(expr) if isinstance(expr, str) else set()
        except ExpressionError:
            direct[name] = set()
    out = {name: {name} for name in parameters}
    changed = True
    while changed:
        changed = False
        for name, refs in direct.items():
            for ref in refs:
                if ref in out:
                    for p in list(out):
                        if ref in out[p] and name not in out[p]:
                            out[p].add(name)
                            changed = True
    return out
