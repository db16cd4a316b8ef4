"""Parameter expressions: safe evaluation, dependency order and overrides.

Parameters are numbers or expressions of other parameters and math functions
(``m3: pi * r3**2 * t3 * rho_silica``). Expressions are evaluated with
simpleeval (never Python ``eval`` of file content), bounded and checked
(:mod:`sus_cli.mechanics.expressions`), in dependency order, so a
``--set`` override re-evaluates everything that depends on the overridden name,
as the calculation notebook of Barton's Mathematica toolkit overrides default values.
"""

from __future__ import annotations

import ast
import functools
import math

import numpy as np

from ..errors import ModelError
from ..mechanics.expressions import ExpressionError, evaluate_expression, parse_expression, short

FUNCTIONS = {
    "sqrt": math.sqrt, "sin": math.sin, "cos": math.cos, "tan": math.tan,
    "asin": math.asin, "acos": math.acos, "atan": math.atan, "atan2": math.atan2,
    "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh,
    "exp": math.exp, "log": math.log, "log10": math.log10, "hypot": math.hypot,
    "abs": abs, "min": min, "max": max, "radians": math.radians, "degrees": math.degrees,
}
CONSTANTS = {"pi": math.pi, "e": math.e}


def _complex_step(real, numpy_function):
    """``real`` (a math function), or ``numpy_function`` for a complex argument: the complex-step
    derivative (sus_cli.mechanics.complex_step) evaluates the parameters at p + i h, and math's
    functions would drop (or refuse) the imaginary part."""
    def function(*args):
        if any(isinstance(a, (complex, np.complexfloating)) for a in args):
            return numpy_function(*args)
        return real(*args)
    function.__name__ = real.__name__
    return function


def _complex_atan2(y, x):
    # first order in the imaginary parts (all a complex step keeps): atan2(y, x) + i d atan2
    y, x = np.complex128(y), np.complex128(x)
    return np.complex128(math.atan2(y.real, x.real)
                         + 1j * (x.real * y.imag - y.real * x.imag) / (x.real ** 2 + y.real ** 2))


FUNCTIONS.update({name: _complex_step(FUNCTIONS[name], function) for name, function in {
    "sqrt": np.sqrt, "sin": np.sin, "cos": np.cos, "tan": np.tan, "asin": np.arcsin, "acos": np.arccos,
    "atan": np.arctan, "atan2": _complex_atan2, "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh,
    "exp": np.exp, "log": np.log, "log10": np.log10, "hypot": lambda a, b: np.sqrt(a * a + b * b),
    "radians": lambda a: a * (math.pi / 180), "degrees": lambda a: a * (180 / math.pi)}.items()})
FUNCTIONS.update(min=_complex_step(min, lambda *a: min(*a, key=np.real)),
                 max=_complex_step(max, lambda *a: max(*a, key=np.real)),
                 abs=_complex_step(abs, lambda a: a if a.real >= 0 else -a))   # |a + i h| would not be analytic


def _refuse_non_finite_word(expression: str):
    if expression.strip().lower().lstrip("+-") in ("nan", ".nan", "inf", ".inf", "infinity"):
        raise ExpressionError(f"must be a finite number (got {expression.strip()})")


def names_in(expression: str) -> set[str]:
    """The free names an expression refers to (functions excluded)."""
    return set(_names_in(expression))


@functools.lru_cache(maxsize=4096)
def _sorted_names(expression: str) -> tuple[str, ...]:
    return tuple(sorted(_names_in(expression)))


@functools.lru_cache(maxsize=4096)
def _names_in(expression: str) -> frozenset[str]:
    # once per text: a study compiles the same expressions for every variant
    _refuse_non_finite_word(expression)
    tree = parse_expression(expression)
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    return frozenset({n.id for n in ast.walk(tree) if isinstance(n, ast.Name)} - called)


def finite(value: float, what: str = "") -> float:
    """``value`` if it is a finite number, else ExpressionError ("must be a finite number (got nan)")."""
    if not np.isfinite(value):
        raise ExpressionError(f"{what}must be a finite number (got {value})")
    return value


def evaluate(expression, namespace: dict[str, float]) -> float:
    """Evaluate a number or an expression string to a finite float."""
    if isinstance(expression, bool):
        raise ExpressionError(f"expected a number, got {expression!r}")
    if isinstance(expression, (complex, np.complexfloating)):   # a complex step's p + i h (never from a file)
        return np.complex128(finite(expression))
    if isinstance(expression, (int, float)):
        try:
            return finite(float(expression))
        except OverflowError:
            raise ExpressionError("must be a finite number (got a number too large for a float)") from None
    if not isinstance(expression, str):
        raise ExpressionError(f"expected a number or an expression, got {short(repr(expression))}")
    # a study evaluates the same texts for every variant: the value is cached by the text and the
    # values of the names it uses (each zero with its sign), so only what a change reaches is evaluated
    try:
        key = (expression, tuple(_value_key(namespace.get(n, _MISSING)) for n in _sorted_names(expression)))
        hit = _VALUES.get(key)
    except (ExpressionError, TypeError):   # a text that is no expression, or an array name
        key = hit = None
    if hit is not None:
        return hit
    value = _value_of_name(expression, namespace)
    if value is None:
        value = _evaluate(expression, namespace)
    if key is not None:
        if len(_VALUES) >= MAX_CACHED_VALUES:
            _VALUES.clear()
        _VALUES[key] = value
    return value


_VALUES: dict = {}
MAX_CACHED_VALUES = 20_000   # entries (a few MB); a long study with per-copy values starts afresh
_MISSING = object()


def _value_key(value):
    if isinstance(value, float) and value == 0.0:
        return (0.0, math.copysign(1.0, value))
    return value


def _value_of_name(expression: str, namespace: dict) -> float | None:
    """A bare name of ``namespace`` holding a float (``mass: m3``, ``inertia: [I3x, I3y, I3y]``): its
    value, as the evaluator gives it (the namespace before the constants), without building the
    evaluator's names; None for anything else (the evaluator then decides, and words its errors)."""
    if not expression.isidentifier() or expression.startswith("_"):
        return None
    value = namespace.get(expression)
    if type(value) is not float:
        return None
    _refuse_non_finite_word(expression)
    return finite(value, f"expression {short(expression)} ")


def _evaluate(expression: str, namespace: dict) -> float:
    _refuse_non_finite_word(expression)
    names = dict(CONSTANTS)
    names.update(namespace)
    value = evaluate_expression(expression, names, FUNCTIONS)
    if isinstance(value, (complex, np.complexfloating)):   # under a complex step
        return finite(np.complex128(value), f"expression {short(expression)} ")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ExpressionError(f"expression {short(expression)} does not give a number")
    try:
        value = float(value)
    except OverflowError:
        raise ExpressionError(f"number too large in expression {short(expression)}") from None
    return finite(value, f"expression {short(expression)} ")


def resolve_parameters(parameters: dict, overrides: dict | None, source) -> dict[str, float]:
    """Evaluate all parameters in dependency order, with overrides applied.

    ``source`` (a :class:`~sus_cli.source.Source`) gives file positions for
    errors. Overrides must name existing parameters; their values are numbers
    or expressions too.
    """
    exprs = dict(parameters)
    for name, value in (overrides or {}).items():
        if name not in exprs:
            known = ", ".join(sorted(exprs)) or "none"
            raise ModelError(f"override of unknown parameter '{name}' (parameters: {known})", file=source.file)
        exprs[name] = value
    overridden = set(overrides or {})
    again = _resolve_again(parameters, exprs, source, overridden)
    if again is not None:
        return again

    deps: dict[str, set[str]] = {}
    for name, expr in exprs.items():
        if name in CONSTANTS or name in FUNCTIONS:
            raise source.error(("parameters", name), f"parameter name '{name}' shadows a built-in")
        try:
            deps[name] = names_in(expr) if isinstance(expr, str) else set()
        except ExpressionError as exc:
            raise _param_error(source, name, overridden, str(exc)) from None
        for ref in deps[name]:
            if ref not in exprs and ref not in CONSTANTS:
                raise _param_error(source, name, overridden, f"undefined name '{ref}' in expression {expr!r}")

    values: dict[str, float] = {}
    state: dict[str, int] = {}  # 1 = visiting, 2 = done

    def visit(name: str, chain: list[str]):
        if state.get(name) == 2:
            return
        if state.get(name) == 1:
            cycle = chain[chain.index(name):] + [name]
            raise source.error(("parameters", name), "parameter cycle: " + " -> ".join(cycle))
        state[name] = 1
        for ref in sorted(deps[name]):
            if ref in exprs:
                visit(ref, chain + [name])
        try:
            values[name] = evaluate(exprs[name], values)
        except ExpressionError as exc:
            raise _param_error(source, name, overridden, str(exc)) from None
        state[name] = 2

    for name in exprs:
        visit(name, [])
    # kept: the order the names were evaluated in (each after the names it uses), for _resolve_again
    _LAST[id(parameters)] = (parameters, exprs, deps, list(values), values)
    if len(_LAST) > MAX_LAST:
        _LAST.pop(next(iter(_LAST)))
    return {name: values[name] for name in exprs}


_LAST: dict = {}   # id(parameters) -> (parameters, exprs, deps, order, values) of its last resolution
MAX_LAST = 8


def _resolve_again(parameters, exprs: dict, source, overridden) -> dict | None:
    """The values of ``exprs`` from the last resolution of the same ``parameters`` (a study's
    variants: the schema's mapping, other override values), re-evaluating only the names that use a
    changed one, in the order they were evaluated then: the same values (each expression sees the
    same numbers). None unless only plain numbers changed (another expression may use other names)."""
    last = _LAST.get(id(parameters))
    if last is None or last[0] is not parameters or last[1].keys() != exprs.keys():
        return None
    _, old, deps, order, old_values = last
    changed = set()
    for name, value in exprs.items():
        before = old[name]
        if value is before or (type(value) is type(before) and value == before):
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return None
        changed.add(name)
    reached = set(changed)
    values = dict(old_values)
    for name in order:   # each name after the names it uses: what they reach is known by then
        if name not in reached and not deps[name] & reached:
            continue
        reached.add(name)
        try:
            values[name] = evaluate(exprs[name], values)
        except ExpressionError as exc:
            raise _param_error(source, name, overridden, str(exc)) from None
    return {name: values[name] for name in exprs}


def _param_error(source, name, overridden, message):
    if name in overridden:
        return ModelError(f"override {name}: {message}", file=source.file)
    return source.error(("parameters", name), message)


def parse_assignments(items: list[str]) -> dict[str, object]:
    """Parse ``NAME=VALUE`` strings from ``--set``; numbers become floats."""
    out: dict[str, object] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name.isidentifier() or not value:
            raise ModelError(f"expected NAME=VALUE, got {item!r}")
        try:
            out[name] = float(value)
        except ValueError:
            out[name] = value
    return out
