"""SymbolicModel: the closed forms of one DH table, derived once and kept exact."""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping, Sequence
from functools import cached_property
from typing import Any

import sympy
from sympy.polys.rings import PolyElement

from pinmodel.dh import DHTable
from pinmodel.errors import InputError
from pinmodel.symbolic import _chain, _poly
from pinmodel.symbolic._chain import Basis, Chain
from pinmodel.symbolic._poly import Matrix, transpose

QUANTITIES = ("T", "J", "J_A", "B", "C", "g", "tau", "Y")
"""What a model derives: T_b^e, J, J_A (ZYZ), B, C, g, the inverse dynamics tau and the
regressor Y (with the parameter vector ``pi``)."""

_ARGS = {
    "T": ("q",), "J": ("q",), "J_A": ("q",), "B": ("q",), "C": ("q", "qd"), "g": ("q",),
    "tau": ("q", "qd", "qdd"), "Y": ("q", "qd", "qdd"),
}  # fmt: skip
_SIMPLIFY = ("trig", "full", "none")


class _Progress:
    """One line on stderr, rewritten in place, when stderr is a terminal."""

    def __init__(self, name: str, enabled: bool | None) -> None:
        self.name = name
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.t0 = time.perf_counter()

    def __call__(self, step: str) -> None:
        if self.enabled:
            dt = time.perf_counter() - self.t0
            sys.stderr.write(f"\r\x1b[Ksymbolic {self.name}: {step} ({dt:.1f} s)")
            sys.stderr.flush()

    def done(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()


class _Derivation:
    """The polynomial forms of every quantity in one choice of angle variables."""

    def __init__(self, chain: Chain, progress: _Progress) -> None:
        self.chain = chain
        self.table = chain.table
        self.n = chain.n
        self._progress = progress

    @cached_property
    def _basis(self) -> list[Basis]:
        self._progress("link energies")
        return _chain.dynamic_basis(self.chain)

    @cached_property
    def _B(self) -> Matrix:
        alg, n = self.chain.alg, self.n
        out = [[alg.ring.zero] * n for _ in range(n)]
        for k, b in enumerate(self._basis):
            self._progress(f"B(q), term {k + 1}/{len(self._basis)}")
            if not b.value:
                continue
            for r in range(n):
                for c in range(r, n):
                    if b.B[r][c]:
                        out[r][c] += b.value * b.B[r][c]
        for r in range(n):
            for c in range(r, n):
                out[r][c] = out[c][r] = alg.reduce(out[r][c])
        return out

    @cached_property
    def _dB(self) -> list[Matrix]:
        """dB/dq_l, l = 0..n-1."""
        n = self.n
        out = []
        for ell in range(n):
            self._progress(f"dB/dq{ell + 1}")
            D = [[self.chain.d_dq(self._B[r][c], ell) if c >= r else None for c in range(n)]
                 for r in range(n)]  # fmt: skip
            out.append([[D[r][c] if c >= r else D[c][r] for c in range(n)] for r in range(n)])
        return out

    @cached_property
    def _C(self) -> Matrix:
        """C_ij = sum_k c_ijk qd_k, c_ijk = (dB_ij/dq_k + dB_ik/dq_j - dB_jk/dq_i) / 2."""
        alg, n, dB = self.chain.alg, self.n, self._dB
        qd = [alg[f"_qd{k}"] for k in range(1, n + 1)]
        half = alg.const(sympy.Rational(1, 2))
        self._progress("C(q, qd) by the Christoffel symbols")
        return [[alg.reduce(half * sum(((dB[k][i][j] + dB[j][i][k] - dB[i][j][k]) * qd[k]
                                        for k in range(n)), alg.ring.zero))
                 for j in range(n)] for i in range(n)]  # fmt: skip

    @cached_property
    def _U(self) -> PolyElement:
        alg = self.chain.alg
        return alg.reduce(sum((b.value * b.U for b in self._basis), alg.ring.zero))

    @cached_property
    def _g(self) -> list[PolyElement]:
        self._progress("g(q)")
        return [self.chain.d_dq(self._U, j) for j in range(self.n)]

    def _friction_terms(self) -> list[tuple[str, int, PolyElement, PolyElement, str]]:
        """(name, joint index, value, regressor entry, LaTeX) of every friction parameter:
        F_v qd, F_s sgn(qd), and dF_s sgn(qd)^2 where the table's Coulomb law is asymmetric
        (sgn(qd) (F_s + dF_s sgn(qd)), dF_s = (F_s+ - F_s-) / 2, as the facade)."""
        alg, v = self.chain.alg, self.chain.values
        out = []
        for i, row in enumerate(self.table.rows, start=1):
            out.append((f"Fv{i}", i - 1, v[f"Fv{i}"], alg[f"_qd{i}"], f"F_{{v{i}}}"))
            out.append((f"Fs{i}", i - 1, v[f"Fs{i}"], alg[f"_sg{i}"], f"F_{{s{i}}}"))
            fr = row.friction
            if fr is not None and not fr.is_symmetric:
                value = sympy.Rational(1, 2) * (
                    _chain.rational(fr.coulomb_positive) - _chain.rational(fr.coulomb_negative)
                )
                out.append(
                    (f"dFs{i}", i - 1, alg.const(value), alg[f"_sg{i}"] ** 2, f"\\Delta F_{{s{i}}}")
                )
        return out

    @cached_property
    def _tau(self) -> list[PolyElement]:
        alg, n = self.chain.alg, self.n
        qd = [alg[f"_qd{k}"] for k in range(1, n + 1)]
        qdd = [alg[f"_qdd{k}"] for k in range(1, n + 1)]
        tau = [
            sum((self._B[i][j] * qdd[j] + self._C[i][j] * qd[j] for j in range(n)), self._g[i])
            for i in range(n)
        ]
        for _, i, value, entry, _ in self._friction_terms():
            tau[i] += value * entry
        return [alg.reduce(t) for t in tau]

    @cached_property
    def _Y(self) -> tuple[list[list[PolyElement]], list[PolyElement], list[str], list[str]]:
        """Columns of the regressor, the parameter values, names and LaTeX names."""
        alg, n = self.chain.alg, self.n
        qd = [alg[f"_qd{k}"] for k in range(1, n + 1)]
        qdd = [alg[f"_qdd{k}"] for k in range(1, n + 1)]
        cols, values, names, latex = [], [], [], []
        for k, b in enumerate(self._basis):
            self._progress(f"regressor, column {k + 1}/{len(self._basis)}")
            # Lagrange's equation of this parameter's energy: d/dt (B_k qd) - dK_k/dq + dU_k/dq
            v = [sum((b.B[i][j] * qd[j] for j in range(n)), alg.ring.zero) for i in range(n)]
            K = alg.reduce(sum((qd[i] * v[i] for i in range(n)), alg.ring.zero))
            col = []
            for i in range(n):
                acc = sum((b.B[i][j] * qdd[j] for j in range(n)), alg.ring.zero)
                acc += sum((self.chain.d_dq(v[i], ell) * qd[ell] for ell in range(n)),
                           alg.ring.zero)  # fmt: skip
                acc -= alg.const(sympy.Rational(1, 2)) * self.chain.d_dq(K, i)
                acc += self.chain.d_dq(b.U, i)
                col.append(alg.reduce(acc))
            cols.append(col)
            values.append(b.value)
            names.append(b.name)
            latex.append(b.latex)
        for name, i, value, entry, tex in self._friction_terms():
            col = [alg.ring.zero] * n
            col[i] = entry
            cols.append(col)
            values.append(value)
            names.append(name)
            latex.append(tex)
        return cols, values, names, latex

    @cached_property
    def T_e(self) -> Matrix:
        """T_b^e = T_b^0 T_0^e."""
        alg, Rb, pb = self.chain.alg, self.chain.R_base, self.chain.p_base
        zero, one = alg.ring.zero, alg.ring.one
        base = [[alg.const(Rb[r][c]) for c in range(3)] + [alg.const(pb[r])] for r in range(3)]
        return _poly.matmul(alg, [*base, [zero, zero, zero, one]], self.chain.T_e)

    @property
    def _g_col(self) -> Matrix:
        return [[x] for x in self._g]

    @property
    def _tau_col(self) -> Matrix:
        return [[x] for x in self._tau]

    @property
    def _Y_rows(self) -> Matrix:
        return transpose(self._Y[0])

    @property
    def _pi_col(self) -> Matrix:
        return [[v] for v in self._Y[1]]

    @cached_property
    def _J(self) -> Matrix:
        """J in the base frame: blockdiag(R_b^0, R_b^0) times J in frame 0."""
        T, alg = self.chain.T_e, self.chain.alg
        JP, JO = _chain.point_jacobian(self.chain, [T[0][3], T[1][3], T[2][3]], self.n)
        Rb = [[alg.const(x) for x in row] for row in self.chain.R_base]
        return _poly.matmul(alg, Rb, JP) + _poly.matmul(alg, Rb, JO)

    @cached_property
    def _N(self) -> Matrix:
        """Bdot - 2C."""
        alg, n = self.chain.alg, self.n
        qd = [alg[f"_qd{k}"] for k in range(1, n + 1)]
        Bdot = [[alg.reduce(sum((self._dB[ell][i][j] * qd[ell] for ell in range(n)),
                                alg.ring.zero)) for j in range(n)] for i in range(n)]  # fmt: skip
        return [[alg.reduce(Bdot[i][j] - 2 * self._C[i][j]) for j in range(n)] for i in range(n)]


class SymbolicModel:
    """The closed forms of a DH table in SymPy (book notation, eq. numbers of Siciliano et
    al. 2009): T_b^e, J, J_A, B(q), C(q, qd), g(q), tau and the regressor Y(q, qd, qdd).

    Built with :func:`pinmodel.symbolic.derive`. Every quantity is derived exactly (rational
    arithmetic in the polynomials of the c_i = cos q_i, s_i = sin q_i) on first use, then
    kept. The joint variables are the symbols ``q``, ``qd``, ``qdd`` (``q1``, ``qd1``,
    ``qdd1``, ...), in the facade's meaning: theta_i = q_i + offset_i for a revolute joint.

    Attributes:
        table: The DH table.
        n: Number of joints.
        q, qd, qdd: The joint symbols [rad or m, per s, per s^2].
        symbols: The parameters kept symbolic, name -> expression.
        parameters: Every parameter, name -> its value (a number or an expression).
    """

    def __init__(
        self,
        table: DHTable,
        symbols: str | Sequence[str] | Mapping[str, Any] | None = None,
        *,
        simplify: str = "trig",
        progress: bool | None = None,
    ) -> None:
        if simplify not in _SIMPLIFY:
            raise InputError(
                f"simplify must be one of {', '.join(map(repr, _SIMPLIFY))}; got {simplify!r}"
            )
        self.table = table
        self.n = table.n
        self.simplify = simplify
        self.symbols = _chain.parse_symbols(table, symbols)
        self._progress = _Progress(table.name, progress)
        book = _chain.build_chain(table, self.symbols, runs=True)
        self._book = _Derivation(book, self._progress)
        self.q, self.qd, self.qdd = book.q, book.qd, book.qdd
        self.parameters = dict(book.exprs)

    @cached_property
    def _joint(self) -> _Derivation | None:
        """The derivation in the joint angles (c_2, c_3), when they differ from the book's
        (c_23: parallel axes)."""
        if all(len(m) == 1 for m in self._book.chain.moved):
            return None
        return _Derivation(_chain.build_chain(self.table, self.symbols, runs=False), self._progress)

    def __repr__(self) -> str:
        free = ", ".join(self.symbols) or "none"
        return f"SymbolicModel({self.table.name!r}, n={self.n}, symbols: {free})"

    # -- from polynomials to expressions ----------------------------------------------------
    def _expr(self, p: PolyElement, chain: Chain) -> sympy.Expr:
        from pinmodel.symbolic._display import plain_numbers, readable

        expr = plain_numbers(p.as_expr().xreplace(chain.back))
        if self.simplify == "none":
            return expr

        return readable(expr, full=self.simplify == "full")

    def _pick(self, attr: str, joint_too: bool = True) -> sympy.Matrix:
        """The quantity ``attr`` of the derivations, each entry in the angles that give it the
        fewer terms: c_23 for what follows the links (T, J, g), c_3 for what depends on the
        relative angles (B's coupling of joints 2 and 3); both are exact and canonical."""
        book = getattr(self._book, attr)
        other = getattr(self._joint, attr) if joint_too and self._joint is not None else None
        rows = []
        for r, row in enumerate(book):
            out = []
            for c, p in enumerate(row):
                if other is not None and len(other[r][c]) < len(p):
                    out.append(self._expr(other[r][c], self._joint.chain))  # type: ignore[union-attr]
                else:
                    out.append(self._expr(p, self._book.chain))
            rows.append(out)
        self._progress.done()
        return sympy.Matrix(rows)

    # -- public quantities --------------------------------------------------------------------
    @cached_property
    def T(self) -> sympy.Matrix:
        """T_b^e(q), the end-effector pose in the base frame (book eq. 2.50), 4 x 4."""
        return self._pick("T_e")

    @cached_property
    def J(self) -> sympy.Matrix:
        """The geometric Jacobian J(q) of the end effector, linear then angular velocity, both
        in the base frame (book eq. 3.30; the facade's ``J``), 6 x n."""
        return self._pick("_J")

    @cached_property
    def J_A(self) -> sympy.Matrix:
        """The analytical Jacobian with ZYZ Euler angles, J_A = T_A^{-1}(phi) J (book eq.
        3.66), 6 x n, in the entries r_ij of R_b^e(q) on the branch sin theta > 0:
        T^{-1} = [[-r13 r33/s^2, -r23 r33/s^2, 1], [-r23/s, r13/s, 0], [r13/s^2, r23/s^2, 0]],
        s = sin theta = sqrt(r13^2 + r23^2); singular where s = 0."""
        R = self.T[:3, :3]
        r13, r23, r33 = R[0, 2], R[1, 2], R[2, 2]
        chain, T_e = self._book.chain, self._book.T_e
        s2 = self._expr(chain.alg.reduce(T_e[0][2] ** 2 + T_e[1][2] ** 2), chain)
        s = sympy.sqrt(s2)
        Tinv = sympy.Matrix(
            [[-r13 * r33 / s2, -r23 * r33 / s2, 1], [-r23 / s, r13 / s, 0], [r13 / s2, r23 / s2, 0]]
        )
        J = self.J
        return sympy.Matrix.vstack(J[:3, :], Tinv * J[3:, :])

    @cached_property
    def B(self) -> sympy.Matrix:
        """The inertia matrix B(q) (book eq. 7.32, rotors as k_r^2 I_m on the diagonal), n x n."""
        return self._pick("_B")

    @cached_property
    def C(self) -> sympy.Matrix:
        """C(q, qd) from the Christoffel symbols of the first kind (book eq. 7.45), n x n."""
        return self._pick("_C")

    @cached_property
    def g(self) -> sympy.Matrix:
        """The gravity torques g(q) = (dU/dq)^T (book eq. 7.39), n x 1."""
        return self._pick("_g_col")

    @cached_property
    def tau(self) -> sympy.Matrix:
        """tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g (book eq. 7.87 without contact), n x 1."""
        return self._pick("_tau_col")

    @cached_property
    def N(self) -> sympy.Matrix:
        """N(q, qd) = Bdot - 2C, skew-symmetric (book eq. 7.49), n x n."""
        return self._pick("_N")

    @cached_property
    def Y(self) -> sympy.Matrix:
        """The regressor Y(q, qd, qdd) with tau = Y pi (book eq. 7.81), n x p."""
        return self._pick("_Y_rows")

    @cached_property
    def pi(self) -> sympy.Matrix:
        """The parameter vector of ``Y`` (p x 1): per link, m, m r_C (3), the inertia tensor
        about the link frame's origin I^O = I_C + m S(r_C)^T S(r_C) (xx, xy, xz, yy, yz, zz)
        and the rotor's k_r^2 I_m (the book's pi_i, eq. 7.83, with its 11 entries), then F_v
        and F_s per joint (and dF_s where the Coulomb law is asymmetric)."""
        return self._pick("_pi_col", joint_too=False)

    @property
    def pi_names(self) -> list[str]:
        """The name of each entry of ``pi``: ``m1``, ``mcx1`` (m_1 r_C1,x), ``Ixx1_O`` (about
        the frame origin), ``Ia1`` (k_r1^2 I_m1), ``Fv1``, ``Fs1``, ``dFs1``."""
        return list(self._book._Y[2])

    @property
    def pi_latex(self) -> list[str]:
        """The LaTeX of each entry of ``pi`` (m_{1}, \\hat{I}_{1,zz}, ...)."""
        return list(self._book._Y[3])

    def quantity(self, what: str) -> sympy.Matrix:
        """A quantity by name (one of ``QUANTITIES``: T, J, J_A, B, C, g, tau, Y)."""
        if what not in QUANTITIES:
            from pinmodel.errors import did_you_mean

            raise InputError(
                f"unknown quantity {what!r}{did_you_mean(what, QUANTITIES)}; "
                f"choose from {', '.join(QUANTITIES)}"
            )
        return getattr(self, what)

    def arguments(self, what: str) -> tuple[str, ...]:
        """The joint arguments of a quantity: ``("q",)``, ``("q", "qd")`` or all three."""
        if what not in _ARGS:
            self.quantity(what)  # raises, naming the quantities
        return _ARGS[what]

    def base_parameters(self, *, samples: int | None = None, seed: int = 0) -> Any:
        """The base parameters of the regressor: tau = Y pi = Y_b beta (see
        :class:`~pinmodel.symbolic.BaseParameters`); the kinematics must be numbers."""
        from pinmodel.symbolic._base import base_parameters

        return base_parameters(self, samples=samples, seed=seed)

    # -- output -----------------------------------------------------------------------------
    def to_latex(self, what: str | Sequence[str] = ("B", "C", "g")) -> str:
        """LaTeX of quantities as the book prints them (c_12 = cos(q_1 + q_2), \\dot{q}_1),
        one ``name = matrix`` equation per quantity, joined by blank lines."""
        from pinmodel.symbolic._display import latex

        names = [what] if isinstance(what, str) else list(what)
        symbol = {
            "T": "T_b^e(q)", "J": "J(q)", "J_A": "J_A(q)", "B": "B(q)", "C": r"C(q, \dot{q})",
            "g": "g(q)", "tau": r"\tau", "Y": r"Y(q, \dot{q}, \ddot{q})",
        }  # fmt: skip
        parts = []
        for name in names:
            M = self.quantity(name)
            parts.append(f"{symbol[name]} = {latex(M)}")
            if name == "Y":
                parts.append(rf"\pi = {latex(self.pi)}")
        return "\n\n".join(parts)

    def _repr_latex_(self) -> str:
        """Jupyter shows a model as its B, C and g."""
        return "$$" + self.to_latex().replace("\n\n", r" \\quad ") + "$$"

    def numpy_function(self, what: str) -> Any:
        """A NumPy function of a quantity, ``f(q[, qd[, qdd]], *, <symbols>)``, vectorised: q of
        shape (N, n) gives a leading N. Its source is ``f.__source__``. It is meant for
        batches (on one configuration every operation is a NumPy call: the facade, or the C
        code of :meth:`to_c`, is faster there)."""
        from pinmodel.symbolic._codegen import numpy_function

        return numpy_function(self, what)

    def to_python(self, what: str | Sequence[str] = ("B", "C", "g")) -> str:
        """A Python module (NumPy) with one function per quantity."""
        from pinmodel.symbolic._codegen import python_source

        names = [what] if isinstance(what, str) else list(what)
        head = (f'"""Closed forms of {self.table.name!r} generated by pinmodel.symbolic."""\n\n'
                "import numpy\n")  # fmt: skip
        return head + "".join("\n\n" + python_source(self, name) for name in names)

    def to_c(self, what: str | Sequence[str] = ("B", "C", "g")) -> str:
        """A C99 file with one function per quantity, ``void pinmodel_<table>_<quantity>(const
        double *q, [const double *qd, [const double *qdd,]] [const double *p,] double *out)``:
        the entries row-major in ``out``, ``p`` the parameter symbols in the order of the
        comment above each function."""
        from pinmodel.symbolic._codegen import C_PRELUDE, c_source

        names = [what] if isinstance(what, str) else list(what)
        return C_PRELUDE + "".join("\n" + c_source(self, name) for name in names)

    @property
    def free_symbols(self) -> list[sympy.Symbol]:
        """The parameter symbols left in the model, sorted by name."""
        syms = {s for e in self.symbols.values() for s in e.free_symbols}
        return sorted(syms, key=str)
