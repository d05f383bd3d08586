"""A DH table as trigonometric polynomials: its parameters, frames, Jacobians and dynamics.

The derivation follows the book step by step, each step exact in the algebra of
:mod:`pinmodel.symbolic._poly`:

* frames T_0^i = A_1^0 ... A_i^{i-1} (eq. 2.50, 2.52; Craig's modified form), in DH frame 0:
  T_b^0 enters T_b^e, J and g_0 at the end;
* the geometric Jacobian of a point, columns z_{j} x (p - p_{j}) and z_{j} (eq. 3.30),
  where joint j's axis is z and origin p of DH frame j - 1 (standard) or j (modified);
* B(q) from each link's kinetic energy written linearly in its parameters about the link
  frame's origin (eq. 7.72-7.83): with v_i, omega_i of frame i's origin and a = R_i m_i r_Ci,
  2 T_i = m_i v^T v + 2 omega^T S(a) v + omega^T R_i I_i^O R_i^T omega, so that
  B_i = m J_P^T J_P + J_O^T S(a) J_P + J_P^T S(a)^T J_O + J_O^T R I^O R^T J_O, plus the
  rotor's k_r^2 I_m on the diagonal (eq. 7.26 without the gyroscopic terms, as the facade);
* U_i = -m_i g_0^T p_i - g_0^T R_i (m_i r_Ci) and g = (dU/dq)^T (eq. 7.39);
* C(q, qd) from the Christoffel symbols of B (eq. 7.45);
* the regressor: each parameter's column is the Lagrange equation of its own energy terms
  (eq. 7.81), so that tau = Y(q, qd, qdd) pi holds term by term.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import sympy
from sympy.polys.rings import PolyElement

from pinmodel.dh import Convention, DHTable
from pinmodel.dh.expr import Evaluator, ExpressionError, parse_tree
from pinmodel.errors import InputError, ModelError, did_you_mean
from pinmodel.symbolic._names import symbol_name_problem
from pinmodel.symbolic._poly import (
    Algebra,
    Matrix,
    cross,
    exact_angle,
    exact_cos_sin,
    exact_rotation,
    matmul,
    quarter_turns,
    rational,
    transpose,
)

ROW_PARAMETERS = ("a", "alpha", "d", "theta", "offset")
"""Kinematic parameters of row i, named ``a1``, ``alpha1``, ... (``d`` of a revolute row,
``theta`` of a prismatic one; ``offset`` is an angle or a length)."""
LINK_PARAMETERS = (
    "m", "cx", "cy", "cz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "Im", "kr", "Fv", "Fs",
)  # fmt: skip
"""Dynamic parameters of link and joint i, named ``m1``, ``cx1``, ...: mass [kg]; centre of
mass r_C in DH frame i [m]; inertia tensor about the centre of mass, axes of frame i
[kg m^2] (its entries, as URDF's ixx..izz); rotor inertia I_m [kg m^2] and gear ratio k_r;
viscous F_v and Coulomb F_s friction."""
GLOBAL_PARAMETERS = ("g0",)
"""``g0``: the magnitude of gravity [m/s^2], along the table's gravity direction."""

_ROW_RE = re.compile(r"^([A-Za-z]+)(\d+)$")


def parameter_names(table: DHTable, kind: str = "all") -> list[str]:
    """The parameter names of a table: ``"kinematic"``, ``"dynamic"`` or ``"all"``."""
    names: list[str] = []
    for i, row in enumerate(table.rows, start=1):
        if kind in ("kinematic", "all"):
            skip = "theta" if row.is_revolute else "d"
            names += [f"{p}{i}" for p in ROW_PARAMETERS if p != skip]
        if kind in ("dynamic", "all"):
            names += [f"{p}{i}" for p in LINK_PARAMETERS]
    if kind in ("dynamic", "all"):
        names += list(GLOBAL_PARAMETERS)
    return names


def table_values(table: DHTable) -> dict[str, float]:
    """Every parameter's number in the table (0 for a massless link, k_r = 1 without motor)."""
    values: dict[str, float] = {}
    for i, row in enumerate(table.rows, start=1):
        values.update({f"a{i}": row.a, f"alpha{i}": row.alpha, f"offset{i}": row.offset})
        if row.is_revolute:
            values[f"d{i}"] = row.d
        else:
            values[f"theta{i}"] = row.theta
        inertial = row.inertial
        m = inertial.mass if inertial is not None else 0.0
        com = inertial.com if inertial is not None else (0.0, 0.0, 0.0)
        inertia = inertial.inertia if inertial is not None else [[0.0] * 3] * 3
        values[f"m{i}"] = m
        for k, axis in enumerate("xyz"):
            values[f"c{axis}{i}"] = float(com[k])
        for key, (r, c) in _INERTIA_ENTRIES.items():
            values[f"I{key}{i}"] = float(inertia[r][c])
        values[f"Im{i}"] = row.motor.rotor_inertia if row.motor is not None else 0.0
        values[f"kr{i}"] = row.motor.gear_ratio if row.motor is not None else 1.0
        fr = row.friction
        values[f"Fv{i}"] = fr.viscous if fr is not None else 0.0
        values[f"Fs{i}"] = fr.coulomb if fr is not None else 0.0
    values["g0"] = math.hypot(*(float(x) for x in table.gravity))
    return values


_INERTIA_ENTRIES = {
    "xx": (0, 0), "xy": (0, 1), "xz": (0, 2), "yy": (1, 1), "yz": (1, 2), "zz": (2, 2),
}  # fmt: skip
_ANGLES = ("alpha", "theta")


def _is_angle(table: DHTable, name: str) -> bool:
    m = _ROW_RE.match(name)
    assert m is not None
    base, i = m.group(1), int(m.group(2))
    return base in _ANGLES or (base == "offset" and table.rows[i - 1].is_revolute)


def parse_symbols(
    table: DHTable, symbols: str | Sequence[str] | Mapping[str, Any] | None
) -> dict[str, sympy.Expr]:
    """The parameters to keep symbolic, name -> expression (a plain name is its own symbol).

    ``symbols`` is None (every parameter a number), ``"dynamic"``, ``"kinematic"``, ``"all"``,
    a list of names (``["a1", "m2"]``), or a mapping of names to expressions in new symbols
    (``{"cx1": "-l1/2"}``: link 1's centre of mass halfway along a link of length l1). An
    expression string is read by the project's own parser (:func:`parse_parameter`), never by
    SymPy's ``sympify``, which runs Python; a SymPy expression is taken as it is.

    Raises:
        InputError: an unknown name (with the closest one), a symbol name that collides with
            the derivation or the generated code (``_names.symbol_name_problem``), a new
            symbol named like a parameter left a number, or an expression outside the grammar.
    """
    if symbols is None:
        return {}
    known = parameter_names(table)
    if isinstance(symbols, str):
        if symbols in ("dynamic", "kinematic", "all"):
            return {name: sympy.Symbol(name, real=True) for name in parameter_names(table, symbols)}
        symbols = [s.strip() for s in symbols.split(",") if s.strip()]
    items: list[tuple[str, Any]]
    if isinstance(symbols, Mapping):
        items = list(symbols.items())
    elif isinstance(symbols, Sequence | set | frozenset):
        items = [(name, name) for name in symbols]
    else:
        raise InputError(
            "symbols must be None, 'dynamic', 'kinematic', 'all', a list of parameter names or "
            f"a mapping of names to expressions; got {type(symbols).__name__}"
        )
    out: dict[str, sympy.Expr] = {}
    for name, value in items:
        if not isinstance(name, str) or name not in known:
            raise InputError(
                f"symbols: {name!r} is not a parameter of table {table.name!r}"
                f"{did_you_mean(name, known)}; its parameters are {', '.join(known)}"
            )
        if isinstance(value, str):
            expr = parse_parameter(value, f"symbols: {name} = {value!r}")
        elif isinstance(value, sympy.Expr):
            expr = value
        else:
            raise InputError(
                f"symbols: {name} must be given a name or an expression (a str or a sympy "
                f"expression), got {type(value).__name__}"
            )
        for sym in sorted(expr.free_symbols, key=str):
            problem = symbol_name_problem(str(sym))
            if problem is not None:
                raise InputError(
                    f"symbols: {name} = {value!r}: {str(sym)!r} cannot be a symbol name: "
                    f"{problem}; choose another name"
                )
        out[name] = expr
    for name, expr in out.items():  # a new symbol named like a parameter kept a number
        for sym in sorted(expr.free_symbols, key=str):
            other = str(sym)
            if other in known and other != name and out.get(other) != sym:
                raise InputError(
                    f"symbols: {name} = {expr} uses {other}, a parameter of table "
                    f"{table.name!r} that is not kept as its own symbol; keep it too "
                    f"({name}=..., {other}) or name the new symbol otherwise"
                )
    return out


_FUNCTIONS = {"sqrt": sympy.sqrt, "sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan}
"""The functions a parameter expression may call."""
MAX_EXPONENT = 32
"""The largest |p| and q of a power's constant exponent p/q."""


def parse_parameter(text: str, where: str) -> sympy.Expr:
    """A parameter expression read by :func:`pinmodel.dh.expr.parse_tree` (numbers exact,
    names as real symbols, pi, + - * / ^, sqrt, sin, cos, tan), built into SymPy node by node.

    Raises:
        InputError: outside the grammar, a division by zero, a power whose exponent is not a
            constant p/q with |p|, q <= 32, or a number beyond float64's range; ``where``
            starts the message.
    """
    try:
        tree, _scale = parse_tree(text, names=True, functions=_FUNCTIONS)
        expr = _Sympy(text)(tree)
    except ExpressionError as exc:
        raise InputError(f"{where}: {exc}") from None
    if expr.has(sympy.zoo, sympy.nan):  # tan(pi/2), 0*tan(pi/2): the grammar makes no oo
        raise InputError(f"{where}: the expression is not finite ({expr})")
    return expr


class _Sympy(Evaluator[sympy.Expr]):
    """A tree as a SymPy expression: decimals exact (0.4318 is 2159/5000), names real."""

    def number(self, literal: str) -> sympy.Expr:
        _mantissa, _, exponent = literal.lower().partition("e")
        if exponent and abs(int(exponent)) > 308:
            raise ExpressionError(f"number {literal} is beyond float64's range in {self.text!r}")
        return sympy.Rational(literal)

    def pi(self) -> sympy.Expr:
        return sympy.pi

    def name(self, name: str) -> sympy.Expr:
        return sympy.Symbol(name, real=True)

    def call(self, function: str, argument: sympy.Expr) -> sympy.Expr:
        return _FUNCTIONS[function](argument)

    def divide(self, a: sympy.Expr, b: sympy.Expr) -> sympy.Expr:
        if b.is_zero:
            raise ExpressionError(f"division by zero in {self.text!r}")
        return a / b

    def power(self, a: sympy.Expr, b: sympy.Expr) -> sympy.Expr:
        if not (b.is_Rational and abs(b.p) <= MAX_EXPONENT and b.q <= MAX_EXPONENT):
            raise ExpressionError(
                f"the exponent {b} in {self.text!r} must be a constant p/q with |p|, q <= "
                f"{MAX_EXPONENT}"
            )
        if a.is_zero and b.is_negative:
            raise ExpressionError(f"division by zero in {self.text!r}")
        return a**b


@dataclass
class Chain:
    """A table in the algebra: generators, parameter values, frames and axes."""

    table: DHTable
    alg: Algebra
    q: tuple[sympy.Symbol, ...]
    qd: tuple[sympy.Symbol, ...]
    qdd: tuple[sympy.Symbol, ...]
    values: dict[str, PolyElement]
    exprs: dict[str, sympy.Expr]
    back: dict[sympy.Symbol, sympy.Expr]
    symbolic_gravity: bool = False
    sigma: list[int] = field(default_factory=list)
    R_base: list[list[Any]] = field(default_factory=list)
    p_base: list[Any] = field(default_factory=list)
    moved: list[list[int]] = field(default_factory=list)
    frames: list[Matrix] = field(default_factory=list)
    T_e: Matrix = field(default_factory=list)
    axes: list[tuple[list[PolyElement], list[PolyElement], bool]] = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.table.n

    def d_dq(self, p: PolyElement, j: int) -> PolyElement:
        """dp/dq_j (j = 0..n-1). A revolute q_j enters the angles psi_i of its run, i >= j,
        each with the coefficient sigma_j: dp/dq_j = sigma_j sum_i (-s_i dp/dc_i +
        c_i dp/ds_i); a prismatic q_j is a generator itself."""
        alg = self.alg
        if not self.table.rows[j].is_revolute:
            return p.diff(alg[f"_q{j + 1}"])
        out = alg.ring.zero
        for i in self.moved[j]:
            c, s = alg[f"_c{i + 1}"], alg[f"_s{i + 1}"]
            out += -s * p.diff(c) + c * p.diff(s)
        return alg.reduce(out * self.sigma[j])


def build_chain(table: DHTable, symbols: Mapping[str, sympy.Expr], *, runs: bool = True) -> Chain:
    """The table's frames and joint axes in the algebra, with ``symbols`` kept symbolic;
    ``runs``: parallel revolute axes share the angle about their common axis (c_23), else
    each joint has its own (c_2, c_3)."""
    if table.convention not in (Convention.STANDARD, Convention.MODIFIED):  # pragma: no cover
        raise ModelError(f"table {table.name!r}: unknown convention {table.convention!r}")
    numbers = table_values(table)
    n = table.n
    exprs: dict[str, sympy.Expr] = {}
    for name, value in numbers.items():
        if name in symbols:
            exprs[name] = symbols[name]
        elif _ROW_RE.match(name) and _is_angle(table, name):
            exprs[name] = exact_angle(value)
        else:
            exprs[name] = rational(value)
    if "g0" in symbols and numbers["g0"] == 0.0:
        raise ModelError(f"table {table.name!r} has no gravity: g0 has no direction to scale")
    # Symbolic constant angles (alpha_i, a prismatic theta_i) get a (cos, sin) pair of
    # generators; a revolute offset enters the joint's own angle theta_i = q_i + offset_i.
    pairs: dict[str, tuple[str, str]] = {}
    for name in exprs:
        if name in symbols and _is_angle(table, name) and not name.startswith("offset"):
            pairs[name] = (f"_ca_{name}", f"_sa_{name}")
    # Runs of parallel revolute axes: joint i's generators are c, s of the angle about the
    # common axis, psi_i = psi_{i-1} + sigma_i q_i (sigma flips at each alpha = pi between
    # them), so that frames come out in c_1, c_23, s_123 as the book writes them.
    sigma = [1] * n
    previous: list[int | None] = [None] * n
    for i in range(1, n):
        row, before = table.rows[i], table.rows[i - 1]
        between = f"alpha{i}" if table.convention is Convention.STANDARD else f"alpha{i + 1}"
        k = None if between in symbols else quarter_turns(float(numbers[between]))
        if runs and row.is_revolute and before.is_revolute and k is not None and k % 2 == 0:
            previous[i] = i - 1
            sigma[i] = sigma[i - 1] * (1 if k % 4 == 0 else -1)
    moved = [[j] for j in range(n)]
    for i in range(n):
        k = previous[i]
        while k is not None:
            moved[k].append(i)
            k = previous[k]
    psi: list[sympy.Expr] = []
    free = sorted({str(s) for e in symbols.values() for s in e.free_symbols})
    gen_names: list[str] = []
    trig: list[tuple[str, str]] = []
    for i, row in enumerate(table.rows, start=1):
        if row.is_revolute:
            gen_names += [f"_c{i}", f"_s{i}"]
            trig.append((f"_c{i}", f"_s{i}"))
        else:
            gen_names.append(f"_q{i}")
    for c, s in pairs.values():
        gen_names += [c, s]
        trig.append((c, s))
    gen_names += [f"_qd{i}" for i in range(1, n + 1)]
    gen_names += [f"_qdd{i}" for i in range(1, n + 1)]
    gen_names += [f"_sg{i}" for i in range(1, n + 1)]
    gen_names += free
    alg = Algebra(gen_names, trig)
    q = tuple(sympy.Symbol(f"q{i}", real=True) for i in range(1, n + 1))
    qd = tuple(sympy.Symbol(f"qd{i}", real=True) for i in range(1, n + 1))
    qdd = tuple(sympy.Symbol(f"qdd{i}", real=True) for i in range(1, n + 1))
    back: dict[sympy.Symbol, sympy.Expr] = {}
    for i, row in enumerate(table.rows, start=1):
        k = previous[i - 1]
        theta = q[i - 1] + exprs[f"offset{i}"] if row.is_revolute else q[i - 1]
        psi.append(theta if k is None else psi[k] + sigma[i - 1] * theta)
        if row.is_revolute:
            back[alg[f"_c{i}"].as_expr()] = sympy.cos(psi[i - 1])
            back[alg[f"_s{i}"].as_expr()] = sympy.sin(psi[i - 1])
        else:
            back[alg[f"_q{i}"].as_expr()] = q[i - 1]
        back[alg[f"_qd{i}"].as_expr()] = qd[i - 1]
        back[alg[f"_qdd{i}"].as_expr()] = qdd[i - 1]
        back[alg[f"_sg{i}"].as_expr()] = sympy.sign(qd[i - 1])
    for name, (c, s) in pairs.items():
        back[alg[c].as_expr()] = sympy.cos(exprs[name])
        back[alg[s].as_expr()] = sympy.sin(exprs[name])
    for name in free:
        back[alg[name].as_expr()] = sympy.Symbol(name, real=True)

    def poly(name: str) -> PolyElement:
        expr = exprs[name]
        try:
            return alg.ring.from_expr(
                expr.subs({s: sympy.Symbol(str(s)) for s in expr.free_symbols})
            )
        except (ValueError, sympy.polys.polyerrors.PolynomialError) as exc:
            raise InputError(
                f"symbols: {name} = {expr} must be a polynomial in its symbols "
                f"(the derivation is exact in polynomials): {exc}"
            ) from None

    values = {name: poly(name) for name in exprs
              if not (_ROW_RE.match(name) and _is_angle(table, name))}  # fmt: skip

    def cos_sin(name: str) -> tuple[PolyElement, PolyElement]:
        if name in pairs:
            c, s = pairs[name]
            return alg[c], alg[s]
        c_val, s_val = exact_cos_sin(float(numbers[name]))
        return alg.const(c_val), alg.const(s_val)

    chain = Chain(table, alg, q, qd, qdd, values, exprs, back, "g0" in symbols,
                  sigma=sigma, moved=moved)  # fmt: skip
    zero, one = alg.ring.zero, alg.ring.one
    # The chain is derived in DH frame 0; T_b^0 enters T and J at the end (B and C do not
    # depend on it, g through g_0 in frame 0).
    chain.frames = [[[one if r == c else zero for c in range(4)] for r in range(4)]]
    chain.R_base = exact_rotation(table.T_base[:3, :3])
    chain.p_base = [rational(float(x)) for x in table.T_base[:3, 3]]
    for i, row in enumerate(table.rows, start=1):
        ca, sa = cos_sin(f"alpha{i}")
        a = values[f"a{i}"]
        if row.is_revolute:
            ct, st = alg[f"_c{i}"], alg[f"_s{i}"]
            k = previous[i - 1]
            if k is not None:  # theta_i = sigma_i (psi_i - psi_k)
                ck, sk = alg[f"_c{k + 1}"], alg[f"_s{k + 1}"]
                ct, st = (alg.reduce(ct * ck + st * sk),
                          alg.reduce((st * ck - ct * sk) * sigma[i - 1]))  # fmt: skip
            d = values[f"d{i}"]
        else:
            ct, st = cos_sin(f"theta{i}")
            d = alg[f"_q{i}"] + values[f"offset{i}"]
        if table.convention is Convention.STANDARD:
            A = [
                [ct, -st * ca, st * sa, a * ct],
                [st, ct * ca, -ct * sa, a * st],
                [zero, sa, ca, d],
                [zero, zero, zero, one],
            ]
        else:
            A = [
                [ct, -st, zero, a],
                [st * ca, ct * ca, -sa, -sa * d],
                [st * sa, ct * sa, ca, ca * d],
                [zero, zero, zero, one],
            ]
        A = [[alg.reduce(x) for x in r] for r in A]
        chain.frames.append(matmul(alg, chain.frames[-1], A))
    R_tool = exact_rotation(table.T_tool[:3, :3])
    p_tool = [rational(float(x)) for x in table.T_tool[:3, 3]]
    tool = [[*(alg.const(x) for x in R_tool[r]), alg.const(p_tool[r])] for r in range(3)]
    tool.append([zero, zero, zero, one])
    chain.T_e = matmul(alg, chain.frames[-1], tool)
    for j, row in enumerate(table.rows, start=1):
        F = chain.frames[j - 1] if table.convention is Convention.STANDARD else chain.frames[j]
        z = [F[0][2], F[1][2], F[2][2]]
        p = [F[0][3], F[1][3], F[2][3]]
        chain.axes.append((z, p, row.is_revolute))
    return chain


def point_jacobian(chain: Chain, p: Sequence[PolyElement], upto: int) -> tuple[Matrix, Matrix]:
    """(J_P, J_O) of point p carried by link ``upto`` (joints 1..upto move it), 3 x n each."""
    alg = chain.alg
    zero = alg.ring.zero
    JP = [[zero] * chain.n for _ in range(3)]
    JO = [[zero] * chain.n for _ in range(3)]
    for j in range(upto):
        z, pj, revolute = chain.axes[j]
        if revolute:
            col = cross(alg, z, [p[k] - pj[k] for k in range(3)])
            for k in range(3):
                JP[k][j] = col[k]
                JO[k][j] = z[k]
        else:
            for k in range(3):
                JP[k][j] = z[k]
    return JP, JO


def skew(v: Sequence[PolyElement], zero: PolyElement) -> Matrix:
    return [[zero, -v[2], v[1]], [v[2], zero, -v[0]], [-v[1], v[0], zero]]


@dataclass
class Basis:
    """One parameter's energy terms: B_k (n x n) and U_k, with its value pi_k."""

    name: str
    B: Matrix
    U: PolyElement
    value: PolyElement
    latex: str


def dynamic_basis(chain: Chain) -> list[Basis]:
    """Every link's 10 body parameters (about its frame origin) and its rotor term."""
    alg, n = chain.alg, chain.n
    zero = alg.ring.zero
    v = chain.values
    # g_0 in DH frame 0: R_b^0 g_0 = (R_b^0)^T g_b (the base rotation is exact, see build_chain)
    g_b = [rational(float(x)) for x in chain.table.gravity]
    if chain.symbolic_gravity:
        norm = math.hypot(*(float(x) for x in chain.table.gravity))
        g_b = [rational(float(x) / norm) for x in chain.table.gravity]
    Rb = chain.R_base
    grav = [
        alg.const(sum((Rb[r][c] * g_b[r] for r in range(3)), sympy.Integer(0))) for c in range(3)
    ]
    if chain.symbolic_gravity:
        grav = [v["g0"] * x for x in grav]
    out: list[Basis] = []
    for i in range(1, n + 1):
        F = chain.frames[i]
        R = [[F[r][c] for c in range(3)] for r in range(3)]
        p = [F[0][3], F[1][3], F[2][3]]
        JP, JO = point_jacobian(chain, p, i)
        JPt, JOt = transpose(JP), transpose(JO)
        m = v[f"m{i}"]
        c = [v[f"cx{i}"], v[f"cy{i}"], v[f"cz{i}"]]
        I_C = [[v["I" + _key(r, k) + str(i)] for k in range(3)] for r in range(3)]
        # I^O = I_C + m S(c)^T S(c) = I_C + m (|c|^2 1 - c c^T)
        c2 = sum((x * x for x in c), zero)
        I_O = [[alg.reduce(I_C[r][k] + m * ((c2 if r == k else zero) - c[r] * c[k]))
                for k in range(3)] for r in range(3)]  # fmt: skip
        out.append(Basis(f"m{i}", matmul(alg, JPt, JP),
                         alg.reduce(-sum((grav[k] * p[k] for k in range(3)), zero)), m,
                         f"m_{{{i}}}"))  # fmt: skip
        for e, axis in enumerate("xyz"):
            Re = [R[0][e], R[1][e], R[2][e]]
            half = matmul(alg, matmul(alg, JOt, skew(Re, zero)), JP)
            Bk = [[alg.reduce(half[r][k] + half[k][r]) for k in range(n)] for r in range(n)]
            Uk = alg.reduce(-sum((grav[k] * Re[k] for k in range(3)), zero))
            out.append(Basis(f"mc{axis}{i}", Bk, Uk, alg.reduce(m * c[e]),
                             f"m_{{{i}}} \\ell_{{C{i},{axis}}}"))  # fmt: skip
        RJ = matmul(alg, transpose(R), JO)  # R^T J_O: the angular velocity in frame i's axes
        RJt = transpose(RJ)
        for key, (r, k) in _INERTIA_ENTRIES.items():
            E = [[zero] * 3 for _ in range(3)]
            E[r][k] = E[k][r] = alg.ring.one
            Bk = matmul(alg, matmul(alg, RJt, E), RJ)
            out.append(Basis(f"I{key}{i}_O", Bk, zero, I_O[r][k],
                             f"\\hat{{I}}_{{{i},{key}}}"))  # fmt: skip
        Bk = [[zero] * n for _ in range(n)]
        Bk[i - 1][i - 1] = alg.ring.one
        value = alg.reduce(v[f"kr{i}"] ** 2 * v[f"Im{i}"])
        out.append(Basis(f"Ia{i}", Bk, zero, value, f"k_{{r{i}}}^2 I_{{m{i}}}"))
    return out


def _key(r: int, k: int) -> str:
    a, b = sorted((r, k))
    return "xyz"[a] + "xyz"[b]
