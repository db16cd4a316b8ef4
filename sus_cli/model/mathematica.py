"""Read the subset of Mathematica's expression syntax that SUMCON save files use, safely.

A SUMCON save file (T. Sekiguchi, "Suspension Model Usage Notes") is what Mathematica's
``Save`` writes: one ``name = expression`` per definition, expressions made of lists
``{…}``, rules ``a -> b``, numbers (``1.5*^-6`` for 1.5e-6, ``2.`` and ``.5``), strings,
symbols (``xF0``, ``save$mass``), ``True``/``False``, arithmetic ``+ - * / ^`` (with
juxtaposition as multiplication on one line, ``2 x``) and function calls ``f[…]``.

Nothing is evaluated while reading: the result is a tree of :class:`Node`. Turning a node
into numbers (:func:`evaluate`) knows only arithmetic, ``I``, ``Pi``, ``E``, a few elementary
functions and the values of symbols it is given; anything else is an error that names the
line and column. Every error is a :class:`~sus_cli.errors.ModelError` with file, line and column.
"""

from __future__ import annotations

import cmath
import gzip
import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import ModelError

MAX_BYTES = 50 * 1024 * 1024   # a save file (the largest of KAGRA's are about 1 MB)
MAX_NESTING = 100   # levels of lists, calls, parentheses and signs (Python's stack allows about 140)

_TOKEN = re.compile(r"""
    (?P<space>[ \t\r\n]+|\(\*(?:.|\n)*?\*\))
  | (?P<number>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:`[0-9.]*)?(?:\*\^-?[0-9]+)?)
  | (?P<string>"(?:[^"\\]|\\[\s\S])*")
  | (?P<symbol>[A-Za-z$][A-Za-z0-9$`]*)
  | (?P<op>->|:>|:=|/:|::|[{}\[\](),=+\-*/^;])
""", re.VERBOSE)


@dataclass(frozen=True)
class Node:
    """One expression: ``kind`` is num, str, sym, list, rule, call, plus, times, power, neg or div."""

    kind: str
    value: object          # the number, string or symbol name; the head's name for a call
    args: tuple            # sub-expressions
    line: int
    column: int


class Definitions(dict):
    """name → Node, with ``where[name]``: the (line, column) of the name itself."""

    def __init__(self):
        super().__init__()
        self.where: dict = {}


@dataclass(frozen=True)
class Token:
    kind: str
    text: str
    line: int
    column: int
    start: int


def read_save_file(path: Path) -> tuple[dict, str]:
    """The definitions of a save file (``.m`` or ``.m.gz``): name → Node, and the file's text."""
    path = Path(path)
    try:
        if path.suffix == ".gz":   # read at most MAX_BYTES + 1 of it: a small file may inflate without bound
            with gzip.open(path, "rb") as stream:
                raw = stream.read(MAX_BYTES + 1)
        else:
            with open(path, "rb") as stream:
                raw = stream.read(MAX_BYTES + 1)
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc   # not "[Errno 2] ... 'x.m'"
        raise ModelError(f"cannot read SUMCON save file: {reason}", file=str(path)) from None
    if len(raw) > MAX_BYTES:
        raise ModelError(f"SUMCON save file larger than {MAX_BYTES // 2**20} MB", file=str(path))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")   # Mathematica writes 8-bit characters in comments and labels
    return parse_definitions(text, str(path)), text


def parse_definitions(text: str, file: str = "<string>") -> dict:
    """``name = expression`` statements → {name: Node}; a name defined twice keeps the last value."""
    parser = _Parser(text, file)
    out = Definitions()
    while not parser.at_end():
        name = parser.expect("symbol")
        op = parser.next()
        key = name.text
        if op.text == "/:":    # a usage message, ``bodylist /: bodylist::usage = "…"``: kept as name::tag
            parser.expect("symbol")
            parser.expect("op", "::")
            key = f"{key}::{parser.expect('symbol').text}"
            op = parser.next()
        if op.text not in ("=", ":="):
            raise parser.error(op, f"expected '=' after {name.text}")
        value = parser.expression()
        if parser.peek() is not None and parser.peek().text == ";":
            parser.next()
        out[key] = value
        out.where[key] = (name.line, name.column)
        nxt = parser.peek()
        if nxt is not None and nxt.kind != "symbol":
            raise parser.error(nxt, f"unexpected {nxt.text!r} after the value of {name.text}")
    return out


class _Parser:
    def __init__(self, text: str, file: str):
        self.file = file
        self.text = text
        self.tokens = list(self._tokenize(text))
        self.pos = 0
        self.last = None
        self.depth = 0

    def _tokenize(self, text):
        line, line_start, i, n = 1, 0, 0, len(text)
        while i < n:
            m = _TOKEN.match(text, i)
            if m is None:
                raise ModelError(f"unexpected character {text[i]!r}", file=self.file, line=line,
                                 column=i - line_start + 1)
            kind = m.lastgroup
            if kind != "space":
                yield Token(kind, m.group(), line, i - line_start + 1, i)
            newlines = m.group().count("\n")
            if newlines:
                line += newlines
                line_start = m.start() + m.group().rindex("\n") + 1
            i = m.end()

    def at_end(self) -> bool:
        return self.pos >= len(self.tokens)

    def peek(self):
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def next(self) -> Token:
        if self.pos >= len(self.tokens):
            end = self.tokens[-1] if self.tokens else Token("op", "", 1, 1, 0)
            raise ModelError("file ends in the middle of an expression (truncated?)", file=self.file,
                             line=end.line, column=end.column + len(end.text))
        tok = self.tokens[self.pos]
        self.pos += 1
        self.last = tok
        return tok

    def expect(self, kind: str, text: str | None = None) -> Token:
        tok = self.next()
        if tok.kind != kind or (text is not None and tok.text != text):
            raise self.error(tok, f"expected {text or kind}, found {tok.text!r}")
        return tok

    def error(self, tok: Token, message: str) -> ModelError:
        return ModelError(message, file=self.file, line=tok.line, column=tok.column)

    # expression := rule ; rule := sum ('->' rule)? ; sum := product (('+'|'-') product)*
    # product := unary (('*'|'/'|juxtaposition) unary)* ; unary := '-' unary | power ; power := atom ('^' unary)?
    def expression(self) -> Node:
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise self.error(self.peek() or self.last, f"nesting deeper than {MAX_NESTING} levels")
        try:
            left = self.sum()
            tok = self.peek()
            if tok is not None and tok.text in ("->", ":>"):
                self.next()
                return Node("rule", None, (left, self.expression()), tok.line, tok.column)
            return left
        finally:
            self.depth -= 1

    def sum(self) -> Node:
        terms = [self.product()]
        while (tok := self.peek()) is not None and tok.text in ("+", "-"):
            self.next()
            term = self.product()
            terms.append(term if tok.text == "+" else Node("neg", None, (term,), tok.line, tok.column))
        return terms[0] if len(terms) == 1 else Node("plus", None, tuple(terms), terms[0].line, terms[0].column)

    def product(self) -> Node:
        factors = [self.unary()]
        while (tok := self.peek()) is not None:
            if tok.text == "*":
                self.next()
                factors.append(self.unary())
            elif tok.text == "/":
                self.next()
                factors.append(Node("div", None, (self.unary(),), tok.line, tok.column))
            elif tok.line == self.last.line and (tok.kind in ("number", "symbol", "string") or tok.text in ("(", "{")):
                factors.append(self.unary())     # juxtaposition: 2 x
            else:
                break
        return factors[0] if len(factors) == 1 else Node("times", None, tuple(factors), factors[0].line, factors[0].column)

    def unary(self) -> Node:
        tok = self.peek()
        if tok is not None and tok.text in ("-", "+"):
            self.next()
            self.depth += 1
            if self.depth > MAX_NESTING:
                raise self.error(tok, f"nesting deeper than {MAX_NESTING} levels")
            try:
                inner = self.unary()
            finally:
                self.depth -= 1
            return inner if tok.text == "+" else Node("neg", None, (inner,), tok.line, tok.column)
        return self.power()

    def power(self) -> Node:
        base = self.atom()
        tok = self.peek()
        if tok is not None and tok.text == "^":
            self.next()
            self.depth += 1
            if self.depth > MAX_NESTING:
                raise self.error(tok, f"nesting deeper than {MAX_NESTING} levels")
            try:
                return Node("power", None, (base, self.unary()), tok.line, tok.column)
            finally:
                self.depth -= 1
        return base

    def atom(self) -> Node:
        tok = self.next()
        if tok.kind == "number":
            try:
                return Node("num", _number(tok.text), (), tok.line, tok.column)
            except (OverflowError, ValueError):
                raise self.error(tok, f"number out of range: {tok.text[:40]}") from None
        if tok.kind == "string":
            return Node("str", _unescape(tok.text[1:-1]), (), tok.line, tok.column)
        if tok.kind == "symbol":
            node = Node("sym", tok.text, (), tok.line, tok.column)
            while (nxt := self.peek()) is not None and nxt.text == "[":
                self.next()
                args = self.sequence("]")
                node = Node("call", tok.text, tuple(args), tok.line, tok.column)
            return node
        if tok.text == "{":
            return Node("list", None, tuple(self.sequence("}")), tok.line, tok.column)
        if tok.text == "(":
            inner = self.expression()
            self.expect("op", ")")
            return inner
        raise self.error(tok, f"unexpected {tok.text!r}")

    def sequence(self, close: str) -> list:
        items = []
        if self.peek() is not None and self.peek().text == close:
            self.next()
            return items
        while True:
            items.append(self.expression())
            tok = self.next()
            if tok.text == close:
                return items
            if tok.text != ",":
                raise self.error(tok, f"expected ',' or '{close}', found {tok.text!r}")


def _number(text: str):
    mantissa, _, exponent = text.partition("*^")
    mantissa = mantissa.split("`")[0]
    if not exponent and "." not in mantissa:
        return int(mantissa)
    return float(mantissa) * 10.0 ** int(exponent or 0) if exponent else float(mantissa)


def _unescape(text: str) -> str:
    return re.sub(r"\\([\s\S])", lambda m: {"n": "\n", "t": "\t", "\n": ""}.get(m.group(1), m.group(1)), text)


_CONSTANTS = {"I": 1j, "Pi": math.pi, "E": math.e, "True": True, "False": False, "Degree": math.pi / 180}
_FUNCTIONS = {"Sin": cmath.sin, "Cos": cmath.cos, "Tan": cmath.tan, "Sqrt": cmath.sqrt, "Exp": cmath.exp,
              "Log": cmath.log, "ArcTan": cmath.atan, "ArcSin": cmath.asin, "ArcCos": cmath.acos}


def evaluate(node: Node, symbols: dict | None = None, file: str = "<string>"):
    """A node as Python data: numbers (int, float, complex), str, bool, lists and (name, value) rules.

    ``symbols`` gives values to symbols (a body's coordinates, say); an unknown symbol or
    function is an error at its line and column, so no expression is ever run as code.
    """
    symbols = symbols or {}

    def ev(n: Node):
        k = n.kind
        if k in ("num", "str"):
            return n.value
        if k == "list":
            return [ev(a) for a in n.args]
        if k == "rule":   # a symbol on the left is a name (xBR -> 0.5)
            lhs = n.args[0].value if n.args[0].kind == "sym" else ev(n.args[0])
            return (lhs, ev(n.args[1]))
        if k == "sym":
            if n.value in symbols:
                return symbols[n.value]
            if n.value in _CONSTANTS:
                return _CONSTANTS[n.value]
            raise ModelError(f"unknown symbol {n.value}", file=file, line=n.line, column=n.column)
        if k == "call":
            if n.value not in _FUNCTIONS or len(n.args) != 1:
                raise ModelError(f"{n.value}[…] cannot be evaluated here", file=file, line=n.line, column=n.column)
            return _real(_FUNCTIONS[n.value](_numeric(ev(n.args[0]), n, file)))
        values = [_numeric(ev(a), a, file) for a in n.args]
        if k == "plus":
            return _real(sum(values))
        if k == "times":
            out = 1
            for v in values:
                out = out * v
            return _real(out)
        if k == "neg":
            return -values[0]
        if k == "div":
            if values[0] == 0:
                raise ModelError("division by zero", file=file, line=n.line, column=n.column)
            return 1 / values[0]
        if k == "power":   # in floats: an integer power can be made to take all memory (2^10^9)
            base, exponent = values
            return _real((float(base) if isinstance(base, int) else base) ** exponent)
        raise ModelError(f"cannot evaluate {k}", file=file, line=n.line, column=n.column)

    try:
        return ev(node)
    except (OverflowError, ZeroDivisionError, ValueError, RecursionError) as exc:
        if isinstance(exc, ModelError):
            raise
        raise ModelError(f"cannot evaluate: {exc}", file=file, line=node.line, column=node.column) from None


def _numeric(value, node: Node, file: str):
    if isinstance(value, bool) or not isinstance(value, (int, float, complex)):
        raise ModelError(f"arithmetic on a non-number ({type(value).__name__})", file=file,
                         line=node.line, column=node.column)
    return value


def _real(value):
    if isinstance(value, complex) and value.imag == 0:
        return value.real
    return value
