"""Bounded, sandboxed evaluation of the expressions of a model file (parameters and losses).

An expression is checked before it is evaluated: at most :data:`MAX_LENGTH` characters,
:data:`MAX_NODES` nodes and :data:`MAX_DEPTH` levels of nesting, and only numbers, names,
calls of the given functions, arithmetic, comparisons and ``a if c else b`` (no attributes,
subscripts, strings, lambdas or comprehensions). Numbers are evaluated as floats (an integer
literal is a float too), so no operation builds a huge integer: ``10**10**10`` overflows at
once instead of running for minutes. The evaluation itself is simpleeval's, never Python's
``eval``; every failure is an :class:`ExpressionError` with a user-facing message.
"""

from __future__ import annotations

import ast
import functools
import math
import operator as op

import numpy as np
import simpleeval

MAX_LENGTH = 1000   # characters
MAX_NODES = 2000    # expression nodes
MAX_DEPTH = 200     # levels of nesting (a long sum or product at the top level counts as one)

OPERATORS = {
    ast.Add: op.add, ast.Sub: op.sub, ast.Mult: op.mul, ast.Div: op.truediv, ast.FloorDiv: op.floordiv,
    ast.Mod: op.mod, ast.USub: op.neg, ast.UAdd: op.pos, ast.Not: op.not_,
    ast.Eq: op.eq, ast.NotEq: op.ne, ast.Gt: op.gt, ast.Lt: op.lt, ast.GtE: op.ge, ast.LtE: op.le,
}
ALLOWED = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.BoolOp, ast.Compare, ast.IfExp, ast.Call, ast.Name,
           ast.Constant, ast.Load, ast.operator, ast.unaryop, ast.boolop, ast.cmpop)


class ExpressionError(Exception):
    """An expression that cannot be evaluated (message is user-facing)."""


def short(text: str, limit: int = 60) -> str:
    """``repr`` of a text, cut to about ``limit`` characters for a one-line message."""
    return repr(text) if len(text) <= limit else repr(text[:limit]) + f"... ({len(text)} characters)"


def _power(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.power(np.asarray(a, dtype=float), b)
    if np.iscomplexobj(a) or np.iscomplexobj(b):   # a complex step's p + i h: the real part decides
        if np.real(a) < 0 and not float(np.real(b)).is_integer():
            raise ExpressionError("a negative number to a fractional power")
        return np.complex128(a) ** b
    if a < 0 and not float(b).is_integer():
        raise ExpressionError("a negative number to a fractional power")
    return math.pow(a, b)   # floats: OverflowError for a huge result, never a huge integer


OPERATORS[ast.Pow] = _power


@functools.lru_cache(maxsize=4096)
def parse_expression(text: str) -> ast.expr:
    """The checked syntax tree of an expression (integer literals turned into floats).

    Cached by text: a model's expressions are parsed again for every variant of a study and
    every compilation (the tree is only read afterwards, never changed; errors are not cached).
    """
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression is too long ({len(text)} characters, at most {MAX_LENGTH}): "
                              f"split it into parameters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"invalid expression {short(text)}: {exc.msg.split(';')[0]}") from None
    except (ValueError, RecursionError, MemoryError, OverflowError):
        raise ExpressionError(f"invalid expression {short(text)}: too complex") from None
    count = 0
    spine = {id(n) for n in _spine(tree.body)}
    stack = [(tree.body, 1)]
    while stack:  # iterative: a deep tree cannot overflow the stack here
        node, depth = stack.pop()
        count += 1
        if count > MAX_NODES:
            raise ExpressionError(f"expression is too large (more than {MAX_NODES} terms): split it into parameters")
        if depth > MAX_DEPTH:
            raise ExpressionError(f"expression is nested too deeply (more than {MAX_DEPTH} levels): "
                                  f"split it into parameters")
        if not isinstance(node, ALLOWED):
            what = {ast.Attribute: "attribute access", ast.Subscript: "subscripts", ast.Lambda: "lambda",
                    ast.Starred: "unpacking"}.get(type(node), type(node).__name__)
            raise ExpressionError(f"{what} is not allowed in expression {short(text)}")
        if isinstance(node, ast.Constant):
            value = node.value
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ExpressionError(f"only numbers are allowed in expression {short(text)} (got {short(repr(value), 30)})")
            try:
                node.value = float(value)
            except OverflowError:
                raise ExpressionError(f"number too large in expression {short(text)}") from None
            if not math.isfinite(node.value):
                raise ExpressionError(f"number too large in expression {short(text)}")
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.keywords:
                raise ExpressionError(f"only plain calls of named functions are allowed in expression {short(text)}")
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.expr):
                on_spine = id(node) in spine and child is node.left   # evaluated in a loop, not nested
                stack.append((child, depth if on_spine else depth + 1))
            elif isinstance(child, (ast.operator, ast.unaryop, ast.cmpop)) and type(child) not in OPERATORS:
                raise ExpressionError(f"operator {type(child).__name__} is not allowed in expression {short(text)}")
            elif not isinstance(child, ALLOWED):
                raise ExpressionError(f"{type(child).__name__} is not allowed in expression {short(text)}")
    return tree.body


def _spine(node) -> list:
    """The top-level chain of binary operations down their left operands (``a + b - c + ...``)."""
    out = []
    while isinstance(node, ast.BinOp):
        out.append(node)
        node = node.left
    return out


_EVALUATORS: dict = {}


def _evaluator(functions: dict) -> simpleeval.SimpleEval:
    """One evaluator per functions table, reused (building one costs more than most evaluations;
    the table is held, so its id stays its own). Evaluation never nests: the functions are plain
    numeric ones."""
    cached = _EVALUATORS.get(id(functions))
    if cached is None or cached.functions is not functions:
        cached = simpleeval.SimpleEval(operators=OPERATORS, names={}, functions=functions)
        _EVALUATORS[id(functions)] = cached
    return cached


def evaluate_expression(text: str, names: dict, functions: dict, tree: ast.expr | None = None):
    """The value of an expression (a float, or an array for array names); ExpressionError otherwise."""
    if tree is None:
        tree = parse_expression(text)
    evaluator = _evaluator(functions)
    evaluator.names = names
    try:
        with np.errstate(all="ignore"):   # inf and nan are caught by the caller's finiteness check
            spine = _spine(tree)
            if not spine:
                return evaluator.eval(text, previously_parsed=tree)
            value = evaluator.eval(text, previously_parsed=spine[-1].left)
            for node in reversed(spine):   # left to right, as Python would, without nesting
                value = OPERATORS[type(node.op)](value, evaluator.eval(text, previously_parsed=node.right))
            return value
    except ExpressionError:
        raise
    except simpleeval.NameNotDefined as exc:
        raise ExpressionError(f"undefined name '{exc.name}' in expression {short(text)}") from None
    except simpleeval.FunctionNotDefined as exc:
        raise ExpressionError(f"unknown function '{exc.func_name}' in expression {short(text)}") from None
    except ZeroDivisionError:
        raise ExpressionError(f"division by zero in expression {short(text)}") from None
    except OverflowError:
        raise ExpressionError(f"number too large in expression {short(text)}") from None
    except (RecursionError, MemoryError):
        raise ExpressionError(f"expression {short(text)} is too complex: split it into parameters") from None
    except Exception as exc:  # noqa: BLE001 — simpleeval and the functions raise many kinds; all are the user's
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ExpressionError(f"cannot evaluate {short(text)}: {detail[:120]}") from None
