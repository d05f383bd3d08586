"""Base parameters: the identifiable combinations of the regressor's parameters.

Columns of Y(q, qd, qdd) that are identically zero (a parameter that no motion excites) or
linear combinations of others (parameters that act only together) leave some of pi
unidentifiable. The regressor is sampled at random (q, qd, qdd), stacked, and its columns kept
greedily in a preferred order: a column is kept when its part orthogonal to the kept ones is
above 1e-9 of its norm. Each dropped column is the least-squares combination of the kept ones
(exact to rounding), so that Y pi = Y_b beta with beta_k = pi_k + sum_j K_kj pi_j. The
coefficients K_kj come out of the numbers of the table's kinematics; each is given as the
simplest fraction within 1e-9 of its value (they are sums of products of lengths and signs),
and the decomposition is checked on fresh samples before it is returned.

The preferred order keeps, per link, the inertia entries and first moments before I_yy, m r_Cz
and the mass (as the classical regrouping of Khalil and Gautier does for revolute joints: the
mass of link j goes into the parameters of the links before it), and a rotor's k_r^2 I_m last
(it goes into the moment of its link about the joint axis when only their sum acts).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np
import sympy

from pinmodel.errors import InputError, ModelError

_ORDER = ("Ixx", "Ixy", "Ixz", "Iyz", "Izz", "mcx", "mcy", "Iyy", "mcz", "m", "Ia")
_KEEP_TOL = 1e-9
_COEFF_TOL = 1e-9


@dataclass(frozen=True)
class BaseParameters:
    """tau = Y pi = Y_b beta, beta = pi_b + K pi_d.

    Attributes:
        names: The kept entries of pi, one per base parameter.
        beta: The base parameters as expressions in the entries of pi (symbols named as
            :attr:`~pinmodel.symbolic.SymbolicModel.pi_names`), a column of r entries.
        values: beta with the model's parameter values (numbers or its symbols).
        Y: The base regressor Y_b (the kept columns of Y), n x r.
        index: Positions of the kept columns in pi.
        dropped: The names of pi with no column of their own (identically zero or combined).
    """

    names: tuple[str, ...]
    beta: sympy.Matrix
    values: sympy.Matrix
    Y: sympy.Matrix
    index: tuple[int, ...]
    dropped: tuple[str, ...]


_NAME = re.compile(r"^([A-Za-z]+?)(\d+)(_O)?$")


def _preference(name: str) -> tuple[int, int, int]:
    """(bodies before friction, link, the place of its kind in _ORDER)."""
    m = _NAME.match(name)
    assert m is not None, name
    kind, link = m.group(1), int(m.group(2))
    if kind in _ORDER:
        return (0, link, _ORDER.index(kind))
    return (1, link, 0)


def _simple(x: float) -> sympy.Expr:
    if abs(x) < _COEFF_TOL:
        return sympy.Integer(0)
    fr = Fraction(x).limit_denominator(1_000_000)
    if abs(float(fr) - x) <= _COEFF_TOL * max(1.0, abs(x)):
        return sympy.Rational(fr.numerator, fr.denominator)
    return sympy.Float(x, 15)


def base_parameters(model: Any, *, samples: int | None = None, seed: int = 0) -> BaseParameters:
    """The base parameters of a model's regressor (see the module docstring)."""
    Y_sym = model.Y
    joint = {*model.q, *model.qd, *model.qdd}
    kinematic = sorted(str(s) for s in Y_sym.free_symbols if s not in joint)
    if kinematic:
        raise InputError(
            f"base parameters need the kinematics in numbers: the regressor of "
            f"{model.table.name!r} depends on {', '.join(kinematic)} (the dynamic parameters "
            "may be symbols; the kinematic ones may not)"
        )
    n, names = model.n, model.pi_names
    p = len(names)
    fn = model.numpy_function("Y")
    gen = np.random.default_rng(seed)
    N = samples if samples is not None else max(40, 4 * p // n)
    lower, upper = model.table.lower, model.table.upper
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)

    def stack(N: int) -> np.ndarray:
        q = gen.uniform(lower, upper, size=(N, n))
        qd = gen.standard_normal((N, n))
        qdd = gen.standard_normal((N, n))
        return fn(q, qd, qdd).reshape(N * n, p)

    W = stack(N)
    norms = np.linalg.norm(W, axis=0)
    scale = norms.max() if norms.size else 1.0
    order = sorted(range(p), key=lambda k: _preference(names[k]))
    basis: list[np.ndarray] = []
    kept: list[int] = []
    for k in order:
        w = W[:, k]
        if norms[k] <= _KEEP_TOL * scale:
            continue
        r = w.copy()
        for b in basis:
            r -= (b @ r) * b
        if np.linalg.norm(r) > _KEEP_TOL * norms[k]:
            basis.append(r / np.linalg.norm(r))
            kept.append(k)
    kept.sort()
    dependent = [k for k in range(p) if k not in kept]
    Wb = W[:, kept]
    K = (
        np.linalg.lstsq(Wb, W[:, dependent], rcond=None)[0]
        if dependent
        else np.zeros((len(kept), 0))
    )
    pi_sym = [sympy.Symbol(name, real=True) for name in names]
    beta = []
    for a, k in enumerate(kept):
        expr = pi_sym[k] + sum(
            (_simple(float(K[a, b])) * pi_sym[d] for b, d in enumerate(dependent)), sympy.Integer(0)
        )
        beta.append(expr)
    beta_m = sympy.Matrix(beta)
    # the decomposition, with the coefficients as given, on fresh samples
    W2 = stack(max(10, len(kept) // n + 1))
    Kx = np.array([[float(sympy.diff(b, pi_sym[d])) for d in dependent] for b in beta])
    Kx = Kx.reshape(len(kept), len(dependent))
    pi_test = gen.standard_normal(p)
    lhs = W2 @ pi_test
    rhs = W2[:, kept] @ (pi_test[kept] + Kx @ pi_test[dependent])
    err = np.abs(lhs - rhs).max() / max(1.0, np.abs(lhs).max())
    if not err < 1e-8:  # pragma: no cover - a coefficient that is not a simple fraction
        raise ModelError(
            f"{model.table.name}: the base-parameter decomposition does not reproduce the torques "
            f"(relative error {err:.2g}); try more samples"
        )
    values = beta_m.xreplace(dict(zip(pi_sym, list(model.pi), strict=True)))
    return BaseParameters(
        names=tuple(names[k] for k in kept),
        beta=beta_m,
        values=sympy.Matrix([sympy.expand(v) for v in values]),
        Y=Y_sym[:, kept],
        index=tuple(kept),
        dropped=tuple(names[k] for k in dependent),
    )
