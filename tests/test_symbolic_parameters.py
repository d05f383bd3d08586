"""Which parameters a derivation keeps symbolic, and how they enter its forms.

* ``"dynamic"`` is every link's mass, centre of mass, inertia, rotor and friction, and g0.
* A symbolic constant angle (alpha_i) enters through its own cosine and sine: the forms are
  right at any value of it (against the facade of the table at that value) and canonical
  (no sin(alpha)^2, which the algebra reduces to 1 - cos(alpha)^2).
* An expression whose value is not finite is refused; numbers beyond 2^53 print as floats in
  code; Jupyter shows a model as its B, C and g.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

sympy = pytest.importorskip("sympy")

import pinmodel  # noqa: E402
from pinmodel.errors import InputError  # noqa: E402
from pinmodel.robot import Robot  # noqa: E402
from pinmodel.symbolic import derive  # noqa: E402
from pinmodel.symbolic._chain import LINK_PARAMETERS, parameter_names  # noqa: E402
from pinmodel.symbolic._display import plain_numbers  # noqa: E402


def test_dynamic_parameters_are_the_links_and_gravity():
    table = pinmodel.load_dh("two_link_planar")
    expected = [f"{p}{i}" for i in (1, 2) for p in LINK_PARAMETERS] + ["g0"]
    assert parameter_names(table, "dynamic") == expected
    kinematic = parameter_names(table, "kinematic")
    assert kinematic == ["a1", "alpha1", "d1", "offset1", "a2", "alpha2", "d2", "offset2"]
    assert parameter_names(table, "all") == [
        *kinematic[:4], *expected[:14], *kinematic[4:], *expected[14:28], "g0",
    ]  # fmt: skip
    model = derive(table, "dynamic", progress=False)
    assert "g0" in {str(s) for s in model.free_symbols}


@pytest.fixture(scope="module")
def arm():
    return pinmodel.load_dh("anthropomorphic_arm")


def _at_alpha(table, value):
    rows = (dataclasses.replace(table.rows[0], alpha=value), *table.rows[1:])
    return dataclasses.replace(table, rows=rows)


@pytest.mark.parametrize("alpha", [0.3, math.pi / 2, -2.0])
def test_a_symbolic_alpha_is_right_at_any_value(arm, alpha):
    model = derive(arm, ["alpha1"], progress=False)
    robot = Robot.from_dh(_at_alpha(arm, alpha))
    q = np.array([0.4, -0.9, 1.2])
    np.testing.assert_allclose(model.numpy_function("T")(q, alpha1=alpha), robot.fk(q), atol=1e-12)
    np.testing.assert_allclose(model.numpy_function("J")(q, alpha1=alpha), robot.J(q), atol=1e-12)


def test_a_symbolic_alpha_gives_canonical_forms(arm):
    model = derive(arm, ["alpha1"], progress=False)
    s = sympy.sin(sympy.Symbol("alpha1", real=True))
    for name in ("T", "J"):
        M = model.quantity(name)
        for entry in M:
            powers = [p.exp for p in sympy.expand(entry).atoms(sympy.Pow) if p.base == s]
            assert all(e < 2 for e in powers), (name, entry)


@pytest.mark.parametrize("text", ["tan(pi/2)", "0*tan(pi/2)", "1/tan(0)"])
def test_a_value_that_is_not_finite_is_refused(text):
    with pytest.raises(InputError, match=r"^symbols: a1 = .*(not finite|division by zero)"):
        derive("two_link_planar", {"a1": text}, progress=False)


def test_integers_beyond_2_to_the_53_print_as_floats():
    x = sympy.Symbol("x")
    big = plain_numbers(sympy.Integer(2**60) * x, max_denominator=1)
    assert big.atoms(sympy.Float)
    assert not big.atoms(sympy.Integer) - {sympy.Integer(1)}
    small = plain_numbers(sympy.Integer(2**52) * x, max_denominator=1)
    assert small == sympy.Integer(2**52) * x
    assert plain_numbers(sympy.Rational(5, 11) * x) == sympy.Rational(5, 11) * x


def test_jupyter_shows_a_model_as_its_B_C_and_g():
    model = derive("two_link_planar", progress=False)
    text = model._repr_latex_()
    assert text.startswith("$$B(q) = ")
    assert text.endswith("$$")
    assert text.count(r" \\quad ") == 2
    assert "\n\n" not in text
    assert r"C(q, \dot{q}) = " in text
    assert "g(q) = " in text


@pytest.mark.skipif(__import__("shutil").which("cc") is None, reason="needs a C compiler")
def test_a_symbolic_alpha_is_a_parameter_of_the_c_code(arm, tmp_path):
    import ctypes
    import subprocess

    model = derive(arm, ["alpha1"], progress=False)
    code = model.to_c(["T"])
    assert "/* p = [alpha1] */" in code
    src, lib = tmp_path / "t.c", tmp_path / "t.so"
    src.write_text(code, encoding="utf-8")
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-shared", "-fPIC", "-o", str(lib),
                    str(src), "-lm"], check=True)  # fmt: skip
    so = ctypes.CDLL(str(lib))
    ptr = ctypes.POINTER(ctypes.c_double)
    q, p, out = np.array([0.4, -0.9, 1.2]), np.array([0.3]), np.zeros(16)
    getattr(so, f"pinmodel_{arm.name}_T")(*(a.ctypes.data_as(ptr) for a in (q, p, out)))
    expected = Robot.from_dh(_at_alpha(arm, 0.3)).fk(q)
    np.testing.assert_allclose(out.reshape(4, 4), expected, atol=1e-12)
