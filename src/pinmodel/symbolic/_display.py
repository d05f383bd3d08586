"""Readable forms: sums of angles, and the book's notation in LaTeX (c_12, s_123)."""

from __future__ import annotations

import re
from typing import Any

import sympy
from sympy.printing.latex import LatexPrinter

_FACTOR_TERMS = 40
"""Common factors are taken out of sums up to this many terms (longer ones stay expanded:
the search costs more than it gives there)."""


_EXACT_DIGITS = 10**6


def plain_numbers(expr: sympy.Expr, max_denominator: int = _EXACT_DIGITS) -> sympy.Expr:
    """``expr`` with fractions of denominators above ``max_denominator`` (default 10^6), and
    numerators beyond 2^53, as 17-digit floats: 5/11 and 245/2 stay exact, the 40-digit
    fractions of a generic number (a product of decimals) become the float they are (which
    NumPy, lambdify and a reader can use)."""
    big = {
        r: sympy.Float(r, 17)
        for r in expr.atoms(sympy.Rational)
        if r.q > max_denominator or abs(r.p) >= 2**53
    }
    return expr.xreplace(big) if big else expr


def readable(expr: sympy.Expr, *, full: bool = False) -> sympy.Expr:
    """``expr`` (already canonical, in the angles of the book: c_1, c_23) with common factors
    taken out; ``full``: then sympy's ``simplify`` (slow on six joints)."""
    out = sympy.factor_terms(expr) if len(sympy.Add.make_args(expr)) <= _FACTOR_TERMS else expr
    if full:
        out = sympy.simplify(out)
    return out


_JOINT = re.compile(r"^q(\d+)$")
_NAMES = {
    "qd": r"\dot{{q}}_{{{i}}}", "qdd": r"\ddot{{q}}_{{{i}}}", "q": r"q_{{{i}}}",
    "a": r"a_{{{i}}}", "alpha": r"\alpha_{{{i}}}", "d": r"d_{{{i}}}", "theta": r"\vartheta_{{{i}}}",
    "offset": r"\delta_{{{i}}}", "m": r"m_{{{i}}}", "cx": r"\ell_{{C{i},x}}",
    "cy": r"\ell_{{C{i},y}}", "cz": r"\ell_{{C{i},z}}", "Ixx": r"I_{{{i},xx}}",
    "Ixy": r"I_{{{i},xy}}", "Ixz": r"I_{{{i},xz}}", "Iyy": r"I_{{{i},yy}}",
    "Iyz": r"I_{{{i},yz}}", "Izz": r"I_{{{i},zz}}", "Im": r"I_{{m{i}}}", "kr": r"k_{{r{i}}}",
    "Fv": r"F_{{v{i}}}", "Fs": r"F_{{s{i}}}",
}  # fmt: skip
_NAME = re.compile(r"^([A-Za-z]+?)(\d+)$")


def _joint_sum(arg: sympy.Expr) -> str | None:
    """'12' for q1 + q2 (a sum of distinct joint variables with coefficient 1), else None."""
    terms = sympy.Add.make_args(arg)
    digits = []
    for t in terms:
        m = _JOINT.match(str(t)) if isinstance(t, sympy.Symbol) else None
        if m is None:
            return None
        digits.append(int(m.group(1)))
    if len(set(digits)) != len(digits):
        return None
    digits.sort()
    sep = "," if any(d > 9 for d in digits) else ""
    return sep.join(map(str, digits))


class BookLatexPrinter(LatexPrinter):
    """LaTeX as the book prints it: c_1, s_12, \\dot{q}_1, a_1, m_1, I_{1,zz}."""

    def _print_cos(self, expr: Any, exp: Any = None) -> str:
        return self._trig("c", expr, exp) or super()._print_cos(expr, exp)

    def _print_sin(self, expr: Any, exp: Any = None) -> str:
        return self._trig("s", expr, exp) or super()._print_sin(expr, exp)

    def _trig(self, letter: str, expr: Any, exp: Any) -> str | None:
        sub = _joint_sum(expr.args[0])
        if sub is None:
            return None
        out = f"{letter}_{{{sub}}}"
        return f"{out}^{{{exp}}}" if exp is not None else out

    def _print_Symbol(self, expr: Any, style: str = "plain") -> str:
        m = _NAME.match(expr.name)
        if m and m.group(1) in _NAMES:
            return _NAMES[m.group(1)].format(i=m.group(2))
        if expr.name == "g0":
            return "g_{0}"
        return super()._print_Symbol(expr, style)

    def _print_sign(self, expr: Any, exp: Any = None) -> str:
        out = rf"\operatorname{{sgn}}\left({self._print(expr.args[0])}\right)"
        return f"{out}^{{{exp}}}" if exp is not None else out


def latex(expr: Any, **settings: Any) -> str:
    """``expr`` in the book's LaTeX notation (numbers as they are: rationals as fractions)."""
    return BookLatexPrinter(settings).doprint(expr)
