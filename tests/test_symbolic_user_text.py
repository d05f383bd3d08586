"""User text in pinmodel.symbolic is data, never code.

* Expressions (``--symbols cx1=-l1/2``, ``derive(table, {"cx1": "-l1/2"})``) are read by the
  project's own parser: Python in them is refused and never runs (SymPy's ``sympify`` ran it).
* The parser's grammar against SymPy expressions built by hand (precedence, exact decimals).
* Symbol names that would merge with the derivation's generators (``_c1``) or collide with the
  generated code (``p``, ``out``, ``numpy``, C keywords, ``<math.h>``) are refused; for every
  accepted name the generated NumPy and C code compile, run and equal the facade.
"""

from __future__ import annotations

import ctypes
import inspect
import re
import shutil
import string
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

sympy = pytest.importorskip("sympy")

import pinmodel  # noqa: E402
from pinmodel.cli import main  # noqa: E402
from pinmodel.errors import InputError  # noqa: E402
from pinmodel.robot import Robot  # noqa: E402
from pinmodel.symbolic import derive  # noqa: E402
from pinmodel.symbolic._chain import parameter_names, parse_parameter, table_values  # noqa: E402
from pinmodel.symbolic._names import symbol_name_problem  # noqa: E402

PAYLOADS = [
    "(2).__add__(3)",
    "__import__('os').system('touch {marker}')",
    "open('{marker}', 'w')",
    "Symbol('x').__class__",
    "lambda: 0",
    "x if 1 else 0",
    "[1, 2]",
    "a1; import os",
    "exec('1')",
    "eval('1')",
    "x.y",
    "'text'",
    "1 @ 2",
    "x[0]",
    "f(1)",
]


@pytest.mark.parametrize("payload", PAYLOADS)
def test_python_in_a_symbol_expression_is_refused_and_never_runs(payload, tmp_path, capsys):
    marker = tmp_path / "ran"
    text = payload.format(marker=marker)
    with pytest.raises(InputError, match=r"^symbols: a1 = "):
        derive("two_link_planar", {"a1": text}, progress=False)
    code = main(["symbolic", "two_link_planar", "--symbols", f"a1={text}", "--what", "g"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("pinmodel symbolic: error: symbols: a1 = "), err
    assert len(err.strip().splitlines()) == 1, err
    assert not marker.exists()


def test_the_old_sympify_example_is_refused_with_the_position():
    with pytest.raises(InputError) as info:
        derive("two_link_planar", {"a1": "(2).__add__(3)"}, progress=False)
    assert str(info.value) == (
        "symbols: a1 = '(2).__add__(3)': unexpected character '.' at position 4 in '(2).__add__(3)'"
    )


L, X, Y = (sympy.Symbol(n, real=True) for n in ("l1", "x", "y"))


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("-l1/2", -L / 2),
        ("0.4318^2", sympy.Rational(4661281, 25000000)),  # exact, not the nearest fraction
        ("1e-3", sympy.Rational(1, 1000)),
        ("2^3^2", sympy.Integer(512)),  # right-associative
        ("2**3**2", sympy.Integer(512)),
        ("-x^2", -(X**2)),  # the sign binds looser than the power
        ("(-x)^2", X**2),
        ("x^-1", 1 / X),
        ("x - y - 1", X - Y - 1),  # left-associative
        ("x / y / 2", X / Y / 2),
        ("2*pi/3", 2 * sympy.pi / 3),
        ("sqrt(2)*x", sympy.sqrt(2) * X),
        ("x^(1/2)", sympy.sqrt(X)),
        ("cos(x)^2 + sin(x)^2", sympy.cos(X) ** 2 + sympy.sin(X) ** 2),
        ("tan(pi/4)", sympy.Integer(1)),
        ("+x", X),
    ],
)
def test_parameter_expressions_read_as_written(text, expected):
    got = parse_parameter(text, "here")
    assert sympy.simplify(got - expected) == 0, (text, got, expected)
    assert all(s.is_real for s in got.free_symbols)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1/0", "here: division by zero in '1/0'"),
        ("1/(x - x)", "here: division by zero in '1/(x - x)'"),
        ("0^-1", "here: division by zero in '0^-1'"),
        ("x^y", "here: the exponent y in 'x^y' must be a constant p/q with |p|, q <= 32"),
        (
            "9^9^9",
            "here: the exponent 387420489 in '9^9^9' must be a constant p/q with |p|, q <= 32",
        ),
        ("1e400", "here: number 1e400 is beyond float64's range in '1e400'"),
        (
            "exp(x)",
            "here: unknown function 'exp' at position 1 in 'exp(x)' (allowed: numbers, "
            "pi, names, + - * / ^ and parentheses, cos(), sin(), sqrt(), tan())",
        ),
        ("sqrt", "here: sqrt is a function: write sqrt(...) in 'sqrt'"),
        ("sqrt(2", "here: missing ')' after the argument of sqrt()"),
        ("30 deg", "here: unit 'deg' is only allowed on angles, got '30 deg'"),
        ("(" * 51 + "x" + ")" * 51, "here: expression nested deeper than 50 levels"),
    ],
)
def test_bad_parameter_expressions_say_what(text, message):
    with pytest.raises(InputError) as info:
        parse_parameter(text, "here")
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("name", "reason"),
    [
        ("_c1", "a leading '_' is kept for the derivation's own generators"),
        ("_x0", "a leading '_' is kept"),
        ("q", "joint variable"),
        ("qd3", "joint variable"),
        ("p", "the generated code uses it"),
        ("out", "the generated code uses it"),
        ("numpy", "the generated code uses it"),
        ("batch", "the generated code uses it"),
        ("pm_sgn", "the generated code uses it"),
        ("B", "the generated code uses it"),
        ("lambda", "Python keyword or builtin"),
        ("len", "Python keyword or builtin"),
        ("double", "C keyword or type name"),
        ("restrict", "C keyword or type name"),
        ("M_PI", "<math.h>"),
        ("y1", "<math.h>"),
        ("sin", "<math.h>"),
        ("é", "ASCII"),
        ("a" * 64, "up to 62"),
    ],
)
def test_symbol_names_that_collide_are_refused_with_the_reason(name, reason):
    with pytest.raises(InputError) as info:
        derive("two_link_planar", {"m2": sympy.Symbol(name, real=True)}, progress=False)
    assert f"{name!r} cannot be a symbol name: " in str(info.value)
    assert reason in str(info.value)


def test_a_symbol_named_like_a_generator_no_longer_merges_with_cos_q1():
    # `_c1` once became the generator of cos(q1) and gave a silently wrong g
    with pytest.raises(InputError, match="'_c1' cannot be a symbol name"):
        derive("two_link_planar", {"m1": "_c1"}, progress=False)


def test_a_new_symbol_named_like_a_parameter_left_a_number_is_refused():
    with pytest.raises(InputError) as info:
        derive("two_link_planar", {"a1": "2*a2"}, progress=False)
    assert str(info.value) == (
        "symbols: a1 = 2*a2 uses a2, a parameter of table 'two_link_planar' that is not kept "
        "as its own symbol; keep it too (a1=..., a2) or name the new symbol otherwise"
    )
    # kept as its own symbol too, a2 means one thing: accepted
    model = derive("two_link_planar", {"a1": "a2", "a2": "a2"}, progress=False)
    assert [str(s) for s in model.free_symbols] == ["a2"]


# -- any accepted name gives code that compiles, runs and equals the facade ------------------

_PARAMETERS = ("m1", "m2", "cx1", "cx2", "Fv1", "Fv2")
# accepted names that are new symbols: not a parameter of the table (a new symbol named like
# a parameter left a number is refused, see above)
_TABLE_PARAMETERS = frozenset(parameter_names(pinmodel.load_dh("two_link_planar")))
_names = st.text(string.ascii_letters + string.digits + "_", min_size=1, max_size=12).filter(
    lambda s: symbol_name_problem(s) is None and s not in _TABLE_PARAMETERS
)
_name_sets = st.lists(_names, min_size=len(_PARAMETERS), max_size=len(_PARAMETERS), unique=True)


def _model_and_values(names: list[str]):
    table = pinmodel.load_dh("two_link_planar")
    values = table_values(table)
    model = derive(table, dict(zip(_PARAMETERS, names, strict=True)), progress=False)
    kwargs = {name: values[p] for p, name in zip(_PARAMETERS, names, strict=True)}
    return table, model, kwargs


_STATES = [
    (np.array([0.3, -1.1]), np.array([0.7, -0.4]), np.array([1.5, 0.2])),
    (np.array([2.0, 0.5]), np.array([-0.3, 0.0]), np.array([-0.8, 2.1])),  # Coulomb at rest
]


@settings(
    max_examples=15, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(_name_sets)
def test_any_accepted_name_gives_python_code_that_runs_and_equals_the_facade(names):
    table, model, kwargs = _model_and_values(names)
    namespace: dict = {}
    exec(model.to_python(["B", "g", "tau"]), namespace)
    robot = Robot.from_dh(table)

    def used(f):  # each function takes the symbols that enter its quantity
        return {k: v for k, v in kwargs.items() if k in inspect.signature(f).parameters}

    for q, qd, qdd in _STATES:
        B, g, tau = (namespace[k] for k in ("B", "g", "tau"))
        np.testing.assert_allclose(B(q, **used(B)), robot.B(q), rtol=1e-12)
        np.testing.assert_allclose(g(q, **used(g)), robot.g(q), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(
            tau(q, qd, qdd, **kwargs), robot.inverse_dynamics(q, qd, qdd), rtol=1e-12, atol=1e-9
        )


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
@settings(
    max_examples=6, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(_name_sets)
def test_any_accepted_name_gives_c_code_that_compiles_and_equals_the_facade(names):
    import tempfile

    table, model, kwargs = _model_and_values(names)
    robot = Robot.from_dh(table)
    with tempfile.TemporaryDirectory() as tmp:
        src, lib = Path(tmp) / "arm.c", Path(tmp) / "arm.so"
        code = model.to_c(["B", "tau"])
        src.write_text(code, encoding="utf-8")
        build = ["cc", "-std=c99", "-Wall", "-Werror", "-O1", "-shared", "-fPIC"]
        subprocess.run([*build, "-o", str(lib), str(src), "-lm"], check=True)
        so = ctypes.CDLL(str(lib))
    ptr = ctypes.POINTER(ctypes.c_double)
    # p holds the symbols in the order of the comment above each function
    orders = re.findall(r"/\* p = \[(.*)\] \*/\nvoid (\w+)", code)
    p = {f: np.array([kwargs[n] for n in names.split(", ")]) for names, f in orders}
    assert set(p) == {"pinmodel_two_link_planar_B", "pinmodel_two_link_planar_tau"}
    for q, qd, qdd in _STATES:
        out = np.zeros(4)
        so.pinmodel_two_link_planar_B(q.ctypes.data_as(ptr),
                                      p["pinmodel_two_link_planar_B"].ctypes.data_as(ptr),
                                      out.ctypes.data_as(ptr))  # fmt: skip
        np.testing.assert_allclose(out.reshape(2, 2), robot.B(q), rtol=1e-12)
        tau = np.zeros(2)
        so.pinmodel_two_link_planar_tau(
            *(a.ctypes.data_as(ptr) for a in (q, qd, qdd, p["pinmodel_two_link_planar_tau"], tau))
        )
        np.testing.assert_allclose(tau, robot.inverse_dynamics(q, qd, qdd), rtol=1e-12, atol=1e-9)


def test_a_symbol_named_like_the_old_temporaries_works_in_J_A():
    # J_A's common subexpressions were x0, x1, ...: a symbol x0 would have been overwritten
    table = pinmodel.load_dh("anthropomorphic_arm")
    model = derive(table, {"a2": "x0"}, progress=False)
    f = model.numpy_function("J_A")
    robot = Robot.from_dh(table)
    q = np.array([0.4, 0.9, -0.7])
    np.testing.assert_allclose(f(q, x0=table.rows[1].a), robot.J_A(q), atol=1e-12)


def test_a_table_name_with_a_dash_gives_c_function_names():
    import dataclasses

    table = dataclasses.replace(pinmodel.load_dh("two_link_planar"), name="two-link")
    code = derive(table, progress=False).to_c(["g"])
    assert "void pinmodel_two_link_g(const double *q, double *out)" in code


def test_no_module_hands_text_to_an_evaluator():
    """sympify, parse_expr, S(...) and eval run Python on a str; exec is only for the code
    pinmodel.symbolic generates itself (numpy_function)."""
    import ast

    root = Path(pinmodel.__file__).parent
    found = []
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if not isinstance(node, ast.Call):
                continue
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if name in ("sympify", "parse_expr", "S", "eval", "__import__"):
                found.append(f"{path.relative_to(root)}:{node.lineno} {name}")
            if name == "exec" and path.name != "_codegen.py":
                found.append(f"{path.relative_to(root)}:{node.lineno} exec")
    assert found == []
