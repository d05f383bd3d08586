"""Code from closed forms: NumPy functions vectorised over a batch, and C99 functions.

Both share one plan (see ``_plan``): the joint variables read from the arguments, the cosines
and sines of the angles computed once, each entry assigned once. A NumPy
function takes q of shape (n,) or (N, n) (and qd, qdd alike) and returns the quantity's shape,
with a leading N for a batch; a C function takes pointers to one configuration and writes the
entries row-major.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

from pinmodel.errors import InputError
from pinmodel.symbolic._display import plain_numbers
from pinmodel.symbolic._names import TEMPORARY_PREFIX


def _poly_code(p: Any, names: tuple[str, ...], c: bool) -> list[str]:
    """A polynomial as code: the sum of its terms, float coefficients (17 digits), powers by
    ``**`` (Python) or products and ``pow`` (C)."""
    terms = []
    for monom, coeff in sorted(p.terms(), reverse=True):
        factors = []
        for name, e in zip(names, monom, strict=True):
            if e == 1:
                factors.append(name)
            elif e == 2 and c:
                factors.append(f"{name}*{name}")
            elif e:
                factors.append(f"pow({name}, {e})" if c else f"{name}**{e}")
        value = float(coeff)
        if factors and value in (1.0, -1.0):
            body = "*".join(factors)
            terms.append(("-" if value < 0 else "+") + body)
        else:
            body = "*".join([repr(abs(value)), *factors])
            terms.append(("-" if value < 0 else "+") + body)
    return [_join(terms[k : k + _CHUNK]) for k in range(0, len(terms), _CHUNK)]


def _join(terms: list[str]) -> str:
    text = " ".join(f"{t[0]} {t[1:]}" for t in terms)
    return text[2:] if text.startswith("+ ") else "-" + text[2:]


_CHUNK = 100
"""Terms per statement: a sum of thousands of terms on one line exceeds the depth of Python's
compiler (a 7-joint arm's regressor), so longer sums are accumulated in statements of 100."""


@dataclass
class _Plan:
    """What a generated function computes: shape, temporaries, entries, parameters."""

    rows: int
    cols: int
    temps: list[tuple[str, sympy.Expr]]
    entries: list[tuple[int, int, Any]]
    params: list[str]
    poly_names: tuple[str, ...] = ()


# the polynomial form of each quantity in the book's derivation (see _model._Derivation)
_POLY = {"T": "T_e", "J": "_J", "B": "_B", "C": "_C", "g": "_g_col", "tau": "_tau_col",
         "Y": "_Y_rows"}  # fmt: skip


def _plan(model: Any, what: str) -> _Plan:
    """The polynomial quantities are printed from their canonical polynomials in the angle
    generators (c_i = cos psi_i, s_i = sin psi_i computed once each: they are the common
    subexpressions); J_A, a rational function, goes through SymPy's ``cse``."""
    if what in _POLY:
        derivation = model._book
        polys = getattr(derivation, _POLY[what])
        chain = derivation.chain
        used: set[int] = set()
        for row in polys:
            for p in row:
                for monom in p.monoms():
                    used.update(k for k, e in enumerate(monom) if e)
        names = tuple(str(g) for g in chain.alg.ring.symbols)
        temps, params = [], []
        joint = {*model.q, *model.qd, *model.qdd}
        for k in sorted(used):
            value = chain.back[chain.alg.ring.symbols[k]]
            if isinstance(value, sympy.Symbol) and value not in joint:  # a parameter symbol
                params.append(str(value))
            else:  # cos psi_i, or the cosine of a symbolic angle: its symbols are parameters
                temps.append((names[k], _floats(value)))
                params += [str(x) for x in value.free_symbols if x not in joint]
        params = list(dict.fromkeys(params))
        entries = [(r, c, p) for r, row in enumerate(polys) for c, p in enumerate(row) if p]
        return _Plan(len(polys), len(polys[0]), temps, entries, sorted(params), names)
    matrix = model.quantity(what)  # J_A; an unknown name is refused here, naming the quantities
    nonzero = [(r, c, _floats(matrix[r, c])) for r in range(matrix.rows)
               for c in range(matrix.cols) if matrix[r, c] != 0]  # fmt: skip
    cse_temps, reduced = sympy.cse(
        [e for _, _, e in nonzero], symbols=sympy.numbered_symbols(TEMPORARY_PREFIX)
    )
    joint = {*model.q, *model.qd, *model.qdd}
    params = sorted(str(s) for s in matrix.free_symbols if s not in joint)
    entries = [(r, c, e) for (r, c, _), e in zip(nonzero, reduced, strict=True)]
    return _Plan(matrix.rows, matrix.cols, [(str(t), e) for t, e in cse_temps], entries, params)


def _assign(plan: _Plan, target: str, expr: Any, printer: Any, c: bool) -> list[str]:
    """The statements that set ``target`` to an entry (in chunks for a long polynomial)."""
    end = ";" if c else ""
    chunks = _poly_code(expr, plan.poly_names, c) if plan.poly_names else [printer.doprint(expr)]
    lines = [f"    {target} = {chunks[0]}{end}"]
    lines += [f"    {target} += {chunk}{end}" for chunk in chunks[1:]]
    return lines


def _floats(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` with every fraction (and integer beyond 2^53) as a 17-digit float: the code's
    arithmetic is float64 anyway, and a C literal or a NumPy scalar cannot hold a 40-digit
    integer."""
    return plain_numbers(expr, max_denominator=1)


def python_source(model: Any, what: str, name: str | None = None) -> str:
    """The source of a NumPy function computing ``what`` (see :func:`numpy_function`)."""
    plan = _plan(model, what)
    args = model.arguments(what)
    params, temps, entries = plan.params, plan.temps, plan.entries
    func = name or what
    printer = NumPyPrinter({"fully_qualified_modules": True, "inline": True})
    shape = (plan.rows,) if plan.cols == 1 else (plan.rows, plan.cols)
    sig = ", ".join(args) + (", *, " + ", ".join(params) if params else "")
    doc = f"{what} of {model.table.name!r} (pinmodel.symbolic), shape {shape} or (N, *{shape})."
    lines = [f"def {func}({sig}):", f'    """{doc}"""']
    for a in args:
        lines.append(f"    {a} = numpy.asarray({a}, dtype=numpy.float64)")
    lines.append(f"    batch = {args[0]}.shape[:-1]")
    for a, syms in zip(args, (model.q, model.qd, model.qdd), strict=False):
        for k, s in enumerate(syms):
            lines.append(f"    {s} = {a}[..., {k}]")
    for sym, expr in temps:
        lines.append(f"    {sym} = {printer.doprint(expr)}")
    lines.append(f"    out = numpy.zeros(batch + {shape!r})")
    for r, c, expr in entries:
        index = f"..., {r}" if plan.cols == 1 else f"..., {r}, {c}"
        lines += _assign(plan, f"out[{index}]", expr, printer, False)
    lines.append("    return out")
    return "\n".join(lines) + "\n"


def numpy_function(model: Any, what: str) -> Callable[..., np.ndarray]:
    """A NumPy function of ``what``: f(q[, qd[, qdd]], *, <symbols>), vectorised over a
    leading batch axis (q of shape (N, n) gives (N, ...))."""
    source = python_source(model, what)
    namespace: dict[str, Any] = {"numpy": np}
    exec(compile(source, f"<pinmodel.symbolic {model.table.name} {what}>", "exec"), namespace)
    fn: Callable[..., np.ndarray] = namespace[what]
    fn.__source__ = source  # type: ignore[attr-defined]
    return fn


class _CPrinter(C99CodePrinter):
    def _print_sign(self, expr: Any) -> str:
        return f"pm_sgn({self._print(expr.args[0])})"


def c_source(model: Any, what: str, name: str | None = None) -> str:
    """C99 source of ``void NAME(const double *q[, *qd[, *qdd]][, const double *p],
    double *out)``: one configuration, the entries row-major; ``p`` holds the symbols in the
    order of the comment above the function."""
    plan = _plan(model, what)
    args = model.arguments(what)
    params, temps, entries = plan.params, plan.temps, plan.entries
    # a table name may hold '-', which C identifiers do not
    func = name or f"pinmodel_{model.table.name.replace('-', '_')}_{what}"
    if not (func.isascii() and func.isidentifier()):
        raise InputError(f"{func!r} is not a C identifier; give a name")
    printer = _CPrinter()
    sig = ", ".join(f"const double *{a}" for a in args)
    if params:
        sig += ", const double *p"
    sig += ", double *out"
    size = plan.rows * plan.cols
    head = textwrap.dedent(
        f"""\
        /* {what} of {model.table.name!r}, generated by pinmodel.symbolic: {plan.rows} x
           {plan.cols}, row-major in out[{size}]. */"""
    )
    lines = [head]
    if params:
        lines.append("/* p = [" + ", ".join(params) + "] */")
    lines.append(f"void {func}({sig})")
    lines.append("{")
    for a, syms in zip(args, (model.q, model.qd, model.qdd), strict=False):
        for k, s in enumerate(syms):
            lines.append(f"    const double {s} = {a}[{k}];")
    for k, pname in enumerate(params):
        lines.append(f"    const double {pname} = p[{k}];")
    for sym, expr in temps:
        lines.append(f"    const double {sym} = {printer.doprint(expr)};")
    lines.append(f"    for (int k = 0; k < {size}; ++k) out[k] = 0.0;")
    for r, c, expr in entries:
        lines += _assign(plan, f"out[{r * plan.cols + c}]", expr, printer, True)
    lines.append("}")
    return "\n".join(lines) + "\n"


C_PRELUDE = (
    "#include <math.h>\n\n"
    "static inline double pm_sgn(double x) { return (double)((x > 0.0) - (x < 0.0)); }\n"
)
"""What every generated C file starts with."""
