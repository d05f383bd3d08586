"""Trigonometric polynomials: the algebra the derivation runs in.

Every quantity of a DH chain (frames, Jacobians, B, C, g, the regressor) is a polynomial in
c_i = cos q_i and s_i = sin q_i of the revolute joints, q_i of the prismatic ones, the joint
velocities and accelerations, and the symbolic parameters, with rational coefficients. Kept
in sympy's sparse polynomial ring and reduced modulo s^2 + c^2 - 1 after each product, every
quantity has one canonical form: identities such as c_1^2 + s_1^2 = 1 cancel exactly as they
arise, and the expressions stay as small as the mechanics makes them, without a general
simplifier. A symbolic constant angle gets a (cos, sin) pair of its own, reduced the same way;
a numeric one is an exact rational pair (see ``exact_cos_sin``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import sympy
from sympy.polys.domains import QQ
from sympy.polys.orderings import lex
from sympy.polys.rings import PolyElement, PolyRing

Poly = PolyElement
Matrix = list[list[PolyElement]]

_QUARTER = math.pi / 2
_EXACT_TOL = 1e-12  # an angle within this of k pi/2 is k pi/2 (tables store pi/2 as a float)


def rational(x: float) -> sympy.Rational:
    """The simplest rational that is the same float: -0.45454545454545453 -> -5/11,
    0.4318 -> 2159/5000 (a denominator up to 10^6, else the decimal of its shortest repr)."""
    x = float(x)
    decimal = Fraction(repr(x))
    simple = decimal.limit_denominator(1_000_000)
    return sympy.Rational(simple if float(simple) == x else decimal)


def quarter_turns(angle: float) -> int | None:
    """k when ``angle`` is k pi/2 (within 1e-12 rad), else None."""
    k = round(angle / _QUARTER)
    return k if abs(angle - k * _QUARTER) <= _EXACT_TOL else None


def exact_angle(angle: float) -> sympy.Expr:
    """``angle`` as sympy reads it: k pi/12 exactly when it is one (within 1e-12), so that
    cos(pi/4) prints as sqrt(2)/2; else the rational of its repr."""
    k = round(angle / (math.pi / 12))
    if abs(angle - k * math.pi / 12) <= _EXACT_TOL:
        return sympy.pi * sympy.Rational(k, 12)
    return rational(angle)


def exact_cos_sin(angle: float) -> tuple[sympy.Rational, sympy.Rational]:
    """(cos, sin) of a numeric angle as rationals with c^2 + s^2 = 1 exactly: 0, +-1 at
    quarter turns, else (1 - t^2, 2 t) / (1 + t^2) with t the rational of tan(angle / 2),
    within rounding of the float's cos and sin."""
    k = quarter_turns(angle)
    if k is not None:
        c, s = ((1, 0), (0, 1), (-1, 0), (0, -1))[k % 4]
        return sympy.Integer(c), sympy.Integer(s)
    t = rational(math.tan(angle / 2.0))
    return (1 - t**2) / (1 + t**2), 2 * t / (1 + t**2)


def exact_rotation(R: Any) -> list[list[sympy.Rational]]:
    """A rotation matrix as rationals, exactly orthonormal: entries that are 0 or +-1 (to
    1e-12) as they are; else the Cayley transform R = (I - K)^{-1} (I + K) of the rational
    skew matrix K nearest (R - I)(R + I)^{-1}, after a half turn F that keeps R F away from
    -1 eigenvalues (R = (R F) F^T)."""
    import numpy as np

    R = np.asarray(R, dtype=float)
    ints = np.round(R)
    if np.abs(R - ints).max() <= _EXACT_TOL:
        return [[sympy.Integer(int(x)) for x in row] for row in ints]
    flips = [np.diag(d) for d in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1))]
    F = max(flips, key=lambda F: abs(np.linalg.det(R @ F + np.eye(3))))
    RF = R @ F
    K = (RF - np.eye(3)) @ np.linalg.inv(RF + np.eye(3))
    k = [rational((K[2, 1] - K[1, 2]) / 2), rational((K[0, 2] - K[2, 0]) / 2),
         rational((K[1, 0] - K[0, 1]) / 2)]  # fmt: skip
    Ks = sympy.Matrix([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    I3 = sympy.eye(3)
    exact = (I3 - Ks).inv() * (I3 + Ks) * sympy.Matrix(F.astype(int).tolist())
    return [[sympy.Rational(exact[r, c]) for c in range(3)] for r in range(3)]


class Algebra:
    """The polynomial ring of one derivation and its reduction."""

    def __init__(self, names: Sequence[str], pairs: Sequence[tuple[str, str]]) -> None:
        self.ring: PolyRing
        self.ring, *gens = sympy.ring(list(names), QQ, lex)
        self.gens: dict[str, PolyElement] = dict(zip(names, gens, strict=True))
        index = {name: i for i, name in enumerate(names)}
        self._pairs = [(index[c], index[s]) for c, s in pairs]
        self._ones: dict[tuple[int, int], PolyElement] = {}

    def __getitem__(self, name: str) -> PolyElement:
        return self.gens[name]

    def const(self, value: Any) -> PolyElement:
        return self.ring(value)

    def _one_minus_c2(self, ci: int, k: int) -> PolyElement:
        """(1 - c^2)^k."""
        key = (ci, k)
        if key not in self._ones:
            c = self.ring.gens[ci]
            self._ones[key] = (1 - c**2) ** k
        return self._ones[key]

    def reduce(self, p: PolyElement) -> PolyElement:
        """p modulo s^2 + c^2 - 1 for every pair: no s of degree 2 or more."""
        if not self._pairs:
            return p
        kept: dict[tuple[int, ...], Any] = {}
        rest = self.ring.zero
        for monom, coeff in p.items():
            if all(monom[si] < 2 for _, si in self._pairs):
                kept[monom] = kept.get(monom, 0) + coeff
                continue
            exps = list(monom)
            factor = self.ring.one
            for ci, si in self._pairs:
                k, exps[si] = divmod(monom[si], 2)
                if k:
                    factor = factor * self._one_minus_c2(ci, k)
            rest += factor.mul_monom(tuple(exps)) * coeff
        out = self.ring.from_dict({m: c for m, c in kept.items() if c})
        return out + self.reduce(rest) if rest else out


def matmul(alg: Algebra, A: Matrix, B: Matrix) -> Matrix:
    """A B, reduced."""
    cols = list(zip(*B, strict=True))
    return [[alg.reduce(sum((a * b for a, b in zip(row, col, strict=True)), alg.ring.zero))
             for col in cols] for row in A]  # fmt: skip


def transpose(A: Matrix) -> Matrix:
    return [list(col) for col in zip(*A, strict=True)]


def cross(alg: Algebra, u: Sequence[PolyElement], v: Sequence[PolyElement]) -> list[PolyElement]:
    return [
        alg.reduce(u[1] * v[2] - u[2] * v[1]),
        alg.reduce(u[2] * v[0] - u[0] * v[2]),
        alg.reduce(u[0] * v[1] - u[1] * v[0]),
    ]
