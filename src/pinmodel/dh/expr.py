"""Safe expressions from user text: the numbers of DH and Delta files and of the command line
(``"pi/2"``, ``"-170 deg"``, ``"2*pi/3"``), and the parameter expressions of
:mod:`pinmodel.symbolic` (``"-l1/2"``, ``"sqrt(2)*a"``).

Nothing here runs Python: a tokenizer and a recursive-descent parser build a small tree
(:func:`parse_tree`), and a walk over that tree gives a float (:func:`parse_expression`) or, in
:mod:`pinmodel.symbolic`, a SymPy expression built node by node. Grammar::

    value  := expr [unit]          unit := "deg" | "rad"   (angles only)
    expr   := term (("+" | "-") term)*
    term   := unary (("*" | "/") unary)*
    unary  := ("+" | "-") unary | power
    power  := atom [("^" | "**") unary]        (symbolic only; right-associative)
    atom   := NUMBER | "pi" | "(" expr ")"
            | NAME | FUNCTION "(" expr ")"      (symbolic only)

so that ``-x^2`` is ``-(x^2)`` and ``2^3^2`` is ``2^(3^2)``. Texts longer than
:data:`MAX_LENGTH` characters or nested deeper than :data:`MAX_DEPTH` are refused (a crafted
text cannot exhaust the stack or the memory).
"""

from __future__ import annotations

import math
import re
from collections.abc import Collection
from typing import Generic, TypeVar, Union

__all__ = [
    "MAX_DEPTH",
    "MAX_LENGTH",
    "Evaluator",
    "ExpressionError",
    "Node",
    "parse_expression",
    "parse_tree",
]

T = TypeVar("T")


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


MAX_LENGTH = 1000
"""The longest expression accepted [characters]."""
MAX_DEPTH = 50
"""The deepest nesting of parentheses, signs and powers accepted."""

_TOKEN_RE = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_][A-Za-z0-9_]*)"
    r"|(?P<op>\*\*|[-+*/^()]))"
)

Node = Union[  # noqa: UP007 - a runtime alias on Python 3.10 too
    tuple[str, str],  # ("num", "0.4318"), ("name", "l1"), ("pi", "pi")
    tuple[str, "Node"],  # ("neg", node)
    tuple[str, str, "Node", "Node"],  # ("op", "+" | "-" | "*" | "/" | "^", left, right)
    tuple[str, str, "Node"],  # ("call", "sqrt", argument)
]
"""A parsed expression: nested tuples, the first item the kind (``num`` keeps the literal's
text, so that ``0.4318`` can be read exactly)."""


class ExpressionError(ValueError):
    """An expression string does not follow the grammar (the loader adds file and field)."""


def _tokenize(text: str) -> list[tuple[str, str, int]]:
    """(kind, token, offset) triples; the offset counts from 0 in ``text``."""
    tokens: list[tuple[str, str, int]] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        match = _TOKEN_RE.match(text, pos)
        if match is None or match.end() == pos:
            at = len(text) - len(text[pos:].lstrip())
            raise ExpressionError(
                f"unexpected character {text[at]!r} at position {at + 1} in {text!r}"
            )
        kind = match.lastgroup or "op"
        tokens.append((kind, match.group(kind), match.start(kind)))
        pos = match.end()
    return tokens


class _Parser:
    def __init__(
        self,
        tokens: list[tuple[str, str, int]],
        text: str,
        names: bool,
        functions: Collection[str],
    ) -> None:
        self.tokens = tokens
        self.pos = 0
        self.text = text
        self.names = names
        self.functions = functions
        self.depth = 0

    def allowed(self) -> str:
        if not self.names:
            return "numbers, pi, + - * / and parentheses"
        calls = ", ".join(f"{f}()" for f in sorted(self.functions))
        return "numbers, pi, names, + - * / ^ and parentheses" + (f", {calls}" if calls else "")

    def peek(self) -> str | None:
        return self.tokens[self.pos][1] if self.pos < len(self.tokens) else None

    def take(self) -> tuple[str, str, int]:
        if self.pos >= len(self.tokens):
            raise ExpressionError(f"expression {self.text!r} ends too early")
        self.pos += 1
        return self.tokens[self.pos - 1]

    def unexpected(self, token: str, offset: int) -> ExpressionError:
        return ExpressionError(
            f"unexpected {token!r} at position {offset + 1} in {self.text!r} "
            f"(allowed: {self.allowed()})"
        )

    def nest(self) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExpressionError(f"expression nested deeper than {MAX_DEPTH} levels")

    def expr(self) -> Node:
        node = self.term()
        while self.peek() in ("+", "-"):
            op = self.take()[1]
            node = ("op", op, node, self.term())
        return node

    def term(self) -> Node:
        node = self.unary()
        while self.peek() in ("*", "/"):
            op = self.take()[1]
            node = ("op", op, node, self.unary())
        return node

    def unary(self) -> Node:
        if self.peek() in ("+", "-"):
            self.nest()
            sign = self.take()[1]
            operand = self.unary()
            self.depth -= 1
            return operand if sign == "+" else ("neg", operand)
        return self.power()

    def power(self) -> Node:
        base = self.atom()
        if self.peek() in ("^", "**"):
            _kind, token, offset = self.take()
            if not self.names:
                raise self.unexpected(token, offset)
            self.nest()
            exponent = self.unary()
            self.depth -= 1
            return ("op", "^", base, exponent)
        return base

    def atom(self) -> Node:
        kind, token, offset = self.take()
        if token == "(":
            self.nest()
            node = self.expr()
            self.depth -= 1
            if self.peek() is None:
                raise ExpressionError(f"expression {self.text!r} ends too early")
            if self.peek() != ")":
                raise ExpressionError(f"missing ')' in {self.text!r}")
            self.take()
            return node
        if kind == "num":
            return ("num", token)
        if token == "pi":
            return ("pi", "pi")
        if kind == "name" and self.names:
            if self.peek() == "(":
                if token not in self.functions:
                    raise ExpressionError(
                        f"unknown function {token!r} at position {offset + 1} in {self.text!r} "
                        f"(allowed: {self.allowed()})"
                    )
                self.take()
                self.nest()
                argument = self.expr()
                self.depth -= 1
                if self.peek() != ")":
                    raise ExpressionError(f"missing ')' after the argument of {token}()")
                self.take()
                return ("call", token, argument)
            if token in self.functions:
                raise ExpressionError(f"{token} is a function: write {token}(...) in {self.text!r}")
            return ("name", token)
        raise self.unexpected(token, offset)


def parse_tree(
    text: str, *, names: bool = False, functions: Collection[str] = (), angle: bool = False
) -> tuple[Node, float]:
    """Parse ``text`` into a tree; with ``angle=True`` a trailing ``deg`` or ``rad`` is allowed.

    Args:
        text: The expression.
        names: Whether names (symbols) are allowed, with ``^``/``**`` powers and the
            ``functions``; without, the grammar is the numeric one of the file formats.
        functions: The function names allowed, called with one argument.
        angle: Whether the value is an angle (a unit allowed).

    Returns:
        (tree, scale): the tree and the unit's factor to radians (1 without a unit).

    Raises:
        ExpressionError: the text is not a str, too long, not in the grammar, nested too
            deeply, or has a unit where none is allowed.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"an expression must be a str, got {type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression of {len(text)} characters (at most {MAX_LENGTH})")
    tokens = _tokenize(text)
    scale = 1.0
    if tokens and tokens[-1][1] in ("deg", "rad"):
        if not angle:
            raise ExpressionError(f"unit {tokens[-1][1]!r} is only allowed on angles, got {text!r}")
        scale = math.pi / 180.0 if tokens[-1][1] == "deg" else 1.0
        tokens = tokens[:-1]
    if not tokens:
        raise ExpressionError(f"empty expression {text!r}")
    parser = _Parser(tokens, text, names, frozenset(functions))
    tree = parser.expr()
    if parser.pos < len(tokens):
        _kind, token, offset = tokens[parser.pos]
        raise parser.unexpected(token, offset)
    return tree, scale


class Evaluator(Generic[T]):
    """A walk over a tree that gives a value of type T: one method per kind of leaf, and the
    operations (``+``, ``-``, ``*`` and the sign by Python's operators on T)."""

    def __init__(self, text: str) -> None:
        self.text = text  # for messages

    def number(self, literal: str) -> T:
        raise NotImplementedError

    def pi(self) -> T:
        raise NotImplementedError

    def name(self, name: str) -> T:
        raise ExpressionError(f"unexpected name {name!r} in {self.text!r}")

    def call(self, function: str, argument: T) -> T:
        raise ExpressionError(f"unexpected function {function!r} in {self.text!r}")

    def divide(self, a: T, b: T) -> T:
        raise NotImplementedError

    def power(self, a: T, b: T) -> T:
        raise ExpressionError(f"unexpected power in {self.text!r}")

    def __call__(self, node: Node) -> T:
        kind = node[0]
        if kind == "num":
            return self.number(node[1])  # type: ignore[arg-type]
        if kind == "pi":
            return self.pi()
        if kind == "name":
            return self.name(node[1])  # type: ignore[arg-type]
        if kind == "neg":
            return -self(node[1])  # type: ignore[arg-type, operator]
        if kind == "call":
            return self.call(node[1], self(node[2]))  # type: ignore[arg-type, misc]
        _, op, left, right = node  # type: ignore[misc]
        a, b = self(left), self(right)
        if op == "+":
            return a + b  # type: ignore[operator]
        if op == "-":
            return a - b  # type: ignore[operator]
        if op == "*":
            return a * b  # type: ignore[operator]
        return self.divide(a, b) if op == "/" else self.power(a, b)


class _Float(Evaluator[float]):
    def number(self, literal: str) -> float:
        return float(literal)

    def pi(self) -> float:
        return math.pi

    def divide(self, a: float, b: float) -> float:
        if b == 0.0:
            raise ExpressionError(f"division by zero in {self.text!r}")
        return a / b


def parse_expression(text: str, *, angle: bool) -> float:
    """Evaluate a numeric expression; with ``angle=True`` a trailing ``deg`` or ``rad`` is allowed.

    Args:
        text: The expression, e.g. ``"pi/2"`` or ``"-170 deg"``.
        angle: Whether the value is an angle (units allowed, result in [rad]).

    Returns:
        The value, in radians for an angle.

    Raises:
        ExpressionError: the text is not a valid expression, has a unit where none is allowed,
            or its value is not finite.
    """
    tree, scale = parse_tree(text, angle=angle)
    value = _Float(text)(tree) * scale
    if not math.isfinite(value):
        raise ExpressionError(f"expression {text!r} is not finite")
    return value
