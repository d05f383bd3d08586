"""pinmodel.symbolic against independent computations.

* The facade (Pinocchio: RNEA, CRBA, the Christoffel C of computeCoriolisMatrix, its
  geometric and analytical Jacobians) at random configurations, to 1e-12 relative, on the
  book's arms and on random tables of both conventions with prismatic joints, offsets, base
  and tool transforms, motors, and symmetric and asymmetric friction.
* Identities, exactly in the algebra: Bdot - 2C skew-symmetric; tau = Y pi term by term.
* The course notes' closed forms of the two-link arm (EPFL, 'IDM - Lagrange approach').
"""

from __future__ import annotations

import dataclasses
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

sympy = pytest.importorskip("sympy")

import pinmodel  # noqa: E402
from pinmodel import spatial  # noqa: E402
from pinmodel.dh import Convention, DHRow, DHTable, Friction, JointType, Motor  # noqa: E402
from pinmodel.errors import InputError, ModelError  # noqa: E402
from pinmodel.inertia import MassProperties  # noqa: E402
from pinmodel.robot import Robot  # noqa: E402
from pinmodel.symbolic import derive  # noqa: E402

TOL = 1e-12


def close(actual, expected, what: str) -> None:
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, (what, actual.shape, expected.shape)
    scale = max(1.0, float(np.abs(expected).max()))
    err = float(np.abs(actual - expected).max())
    assert err <= TOL * scale, f"{what}: error {err:.3g} at scale {scale:.3g}"


def _random_mass(gen: np.random.Generator) -> MassProperties:
    """A physical body: principal moments that satisfy the triangle inequality, rotated."""
    p = gen.uniform(0.05, 0.2, 3)
    p[2] = gen.uniform(abs(p[0] - p[1]) + 0.01, p[0] + p[1] - 0.01)
    R = spatial.rot_z(gen.uniform(-3, 3)) @ spatial.rot_y(gen.uniform(-3, 3))
    return MassProperties(gen.uniform(0.5, 3.0), gen.uniform(-0.3, 0.3, 3), R @ np.diag(p) @ R.T)


def with_dynamics(table: DHTable, seed: int, *, asymmetric: bool = False) -> DHTable:
    """``table`` with a random body, motor and friction on every link."""
    gen = np.random.default_rng(seed)
    rows = []
    for k, row in enumerate(table.rows):
        if asymmetric and k % 2 == 0:
            friction = Friction(
                gen.uniform(0, 1),
                coulomb_positive=gen.uniform(0, 1),
                coulomb_negative=gen.uniform(0, 1),
            )
        else:
            friction = Friction(gen.uniform(0, 1), gen.uniform(0, 1))
        rows.append(
            dataclasses.replace(
                row,
                inertial=_random_mass(gen),
                motor=Motor(gen.uniform(1e-4, 1e-3), gen.uniform(5.0, 50.0)),
                friction=friction,
            )
        )
    return dataclasses.replace(table, rows=tuple(rows))


def random_table(convention: str, seed: int) -> DHTable:
    """Four joints (R, P, R, R), generic a, alpha, d and offsets, base and tool transforms,
    gravity off every axis."""
    gen = np.random.default_rng(seed)
    types = [JointType.REVOLUTE, JointType.PRISMATIC, JointType.REVOLUTE, JointType.REVOLUTE]
    rows = tuple(
        DHRow(
            a=gen.uniform(-0.5, 0.5),
            alpha=gen.uniform(-3, 3),
            d=gen.uniform(-0.5, 0.5),
            theta=gen.uniform(-3, 3),
            joint_type=t,
            offset=gen.uniform(-1, 1) if t is JointType.REVOLUTE else gen.uniform(-0.2, 0.2),
            name=f"link{i + 1}",
            joint_name=f"joint{i + 1}",
        )
        for i, t in enumerate(types)
    )
    base = spatial.transform(spatial.rot_x(0.4) @ spatial.rot_z(-0.7), [0.1, -0.2, 0.3])
    tool = spatial.transform(spatial.rot_y(0.9), [0.05, 0.0, 0.12])
    table = DHTable(
        rows,
        convention=Convention(convention),
        name=f"random_{convention}",
        T_base=base,
        T_tool=tool,
        gravity=np.array([1.2, -3.4, -8.9]),
    )
    return with_dynamics(table, seed + 1, asymmetric=True)


def _states(robot: Robot, seed: int, k: int = 4):
    gen = np.random.default_rng(seed)
    for _ in range(k):
        q = robot.random_q(seed=gen)
        yield q, gen.standard_normal(robot.n), gen.standard_normal(robot.n)


def compare_with_facade(table: DHTable, quantities=("T", "J", "B", "C", "g", "tau", "Y")):
    model = derive(table, progress=False)
    robot = Robot.from_dh(table)
    f = {what: model.numpy_function(what) for what in quantities}
    pi = np.array(model.pi, dtype=float).ravel()
    for q, qd, qdd in _states(robot, 7):
        facade = {
            "T": (robot.fk, (q,)),
            "J": (robot.J, (q,)),
            "J_A": (robot.J_A, (q,)),
            "B": (robot.B, (q,)),
            "C": (robot.C, (q, qd)),
            "g": (robot.g, (q,)),
            "tau": (robot.inverse_dynamics, (q, qd, qdd)),
        }
        expected = {w: facade[w][0](*facade[w][1]) for w in (*quantities, "tau") if w != "Y"}
        for what in quantities:
            args = {"T": (q,), "J": (q,), "J_A": (q,), "B": (q,), "C": (q, qd), "g": (q,)}
            got = f[what](*args.get(what, (q, qd, qdd)))
            if what == "Y":
                close(got @ pi, expected["tau"], f"{table.name}: Y pi")
            else:
                close(got, expected[what], f"{table.name}: {what}")
    # the printed expressions themselves (SymPy's own lambdify, not our code printer)
    q, qd, _ = next(_states(robot, 8, k=1))
    for what, args, expected_value in [
        ("B", model.q, robot.B(q)),
        ("C", (*model.q, *model.qd), robot.C(q, qd)),
        ("g", model.q, robot.g(q)),
    ]:
        fn = sympy.lambdify(args, getattr(model, what), "numpy")
        values = (*q, *qd) if what == "C" else tuple(q)
        close(np.array(fn(*values), dtype=float).reshape(expected_value.shape), expected_value,
              f"{table.name}: printed {what}")  # fmt: skip
    return model


@pytest.mark.parametrize("name", ["two_link_planar", "two_link_lagrange", "puma560"])
def test_library_arms_with_dynamics_equal_the_facade(name):
    quantities = ("T", "J", "B", "C", "g", "tau") if name == "puma560" else (
        "T", "J", "B", "C", "g", "tau", "Y")  # fmt: skip
    compare_with_facade(pinmodel.load_dh(name), quantities)


@pytest.mark.parametrize(
    "name", ["three_link_planar", "anthropomorphic_arm", "spherical_wrist", "stanford"]
)
def test_book_arms_with_random_bodies_equal_the_facade(name):
    model = compare_with_facade(with_dynamics(pinmodel.load_dh(name), seed=3))
    if name == "stanford":  # sums beyond 100 terms are accumulated (Python's compiler depth)
        assert "] += " in model.numpy_function("Y").__source__


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_four_joint_tables_equal_the_facade(convention):
    compare_with_facade(random_table(convention, seed=11))


def test_the_analytical_jacobian_equals_the_facade_off_its_singularity():
    table = with_dynamics(pinmodel.load_dh("anthropomorphic_wrist"), seed=5)
    model = derive(table, progress=False)
    robot = Robot.from_dh(table)
    fn = model.numpy_function("J_A")
    for q, _, _ in _states(robot, 2):
        close(fn(q), robot.J_A(q), "J_A")


def test_sympy_evaluation_equals_the_generated_code():
    """The expressions themselves (evalf), not only the code printed from them."""
    model = derive("two_link_planar", progress=False)
    q, qd = np.array([0.3, -1.1]), np.array([0.7, 0.2])
    subs = dict(zip(model.q, q, strict=True)) | dict(zip(model.qd, qd, strict=True))
    robot = Robot.from_dh("two_link_planar")
    close(np.array(model.B.evalf(subs=subs), dtype=float), robot.B(q), "B")
    close(np.array(model.C.evalf(subs=subs), dtype=float), robot.C(q, qd), "C")
    close(np.array(model.g.evalf(subs=subs), dtype=float).ravel(), robot.g(q), "g")


def test_numpy_functions_take_a_batch():
    model = derive("two_link_planar", progress=False)
    robot = Robot.from_dh("two_link_planar")
    Q = robot.random_q(50, seed=2)
    Qd = np.random.default_rng(3).standard_normal((50, 2))
    for what, args, expected in [
        ("B", (Q,), robot.B(Q)),
        ("C", (Q, Qd), robot.C(Q, Qd)),
        ("g", (Q,), robot.g(Q)),
    ]:
        got = model.numpy_function(what)(*args)
        assert got.shape == expected.shape
        close(got, expected, what)


# -- exact identities ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "symbols"),
    [
        ("two_link_planar", None),
        ("two_link_lagrange", ["a1", "a2", "m1", "m2", "Izz1", "Izz2"]),
        ("three_link_planar", "dynamic"),
        ("anthropomorphic_arm", None),
    ],
)
def test_Bdot_minus_2C_is_skew_symmetric_symbolically(name, symbols):
    table = pinmodel.load_dh(name)
    if table.rows[0].inertial is None:
        table = with_dynamics(table, seed=1)
    model = derive(table, symbols, progress=False)
    N = model.N
    assert N.shape == (model.n, model.n)
    assert sympy.expand(N + N.T) == sympy.zeros(model.n, model.n)
    assert any(x != 0 for x in N)  # not trivially: the arm has Coriolis terms


def test_tau_is_the_regressor_times_the_parameters_symbolically():
    model = derive("two_link_lagrange", symbols="dynamic", progress=False)
    assert sympy.expand(model.Y * model.pi - model.tau) == sympy.zeros(2, 1)


# -- the course notes' two-link arm -------------------------------------------------------------

NOTES = {  # lengths l_i, COM at mid-link, inertias I_i,zz about the COM, g = [0, -g0, 0]
    "a1": "l1", "a2": "l2", "m1": "m1", "m2": "m2", "cx1": "-l1/2", "cx2": "-l2/2",
    "Izz1": "I1zz", "Izz2": "I2zz", "g0": "g0",
}  # fmt: skip


def test_the_notes_two_link_arm_term_by_term():
    """B, C (by the Christoffel symbols, h = -m2 l1 l2 s2 / 2) and G of the notes. G is the
    book's g = (dU/dq)^T (eq. 7.39): the notes print it with the opposite sign (their g_i =
    sum_j m_j g^T J_P omits the minus of the potential energy's gradient)."""
    model = derive("two_link_lagrange", NOTES, progress=False)
    l1, l2, m1, m2, I1, I2, g0 = sympy.symbols("l1 l2 m1 m2 I1zz I2zz g0", real=True)
    q1, q2 = model.q
    qd1, qd2 = model.qd
    c2, s2 = sympy.cos(q2), sympy.sin(q2)
    b11 = m1 * l1**2 / 4 + I1 + m2 * (l2**2 + 4 * l1**2 + 4 * l1 * l2 * c2) / 4 + I2
    b12 = m2 * (l2**2 + 2 * l1 * l2 * c2) / 4 + I2
    b22 = m2 * l2**2 / 4 + I2
    h = -m2 * l1 * l2 * s2 / 2
    B = sympy.Matrix([[b11, b12], [b12, b22]])
    C = sympy.Matrix([[h * qd2, h * (qd1 + qd2)], [-h * qd1, 0]])
    G = sympy.Matrix(
        [
            (m1 / 2 + m2) * l1 * g0 * sympy.cos(q1) + m2 * l2 * g0 * sympy.cos(q1 + q2) / 2,
            m2 * l2 * g0 * sympy.cos(q1 + q2) / 2,
        ]
    )
    for got, expected, what in [(model.B, B, "B"), (model.C, C, "C"), (model.g, G, "g")]:
        diff = (got - expected).applyfunc(lambda e: sympy.expand(sympy.expand_trig(e)))
        assert diff == sympy.zeros(*expected.shape), what


def test_latex_prints_the_book_notation():
    model = derive("two_link_lagrange", NOTES, progress=False)
    text = model.to_latex(["B", "g"])
    assert text.startswith("B(q) = ")
    assert "c_{2}" in text
    assert "c_{12}" in text
    assert r"\cos" not in text
    assert "g(q) = " in text


# -- base parameters ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["two_link_planar", "anthropomorphic_arm", "spherical_wrist"])
def test_base_parameters_have_full_rank_and_reproduce_the_torques(name):
    table = pinmodel.load_dh(name)
    if table.rows[0].inertial is None:
        table = with_dynamics(table, seed=2)
    model = derive(table, progress=False)
    base = model.base_parameters()
    r = len(base.names)
    assert 0 < r < len(model.pi_names)
    Yb = model.numpy_function("Y")
    robot = Robot.from_dh(table)
    rows = []
    beta = np.array(base.values, dtype=float).ravel()
    for q, qd, qdd in _states(robot, 9, k=max(4, 2 * r // robot.n)):
        Y = Yb(q, qd, qdd)
        rows.append(Y[:, list(base.index)])
        close(Y[:, list(base.index)] @ beta, robot.inverse_dynamics(q, qd, qdd), "Y_b beta")
    stacked = np.vstack(rows)
    assert np.linalg.matrix_rank(stacked) == r  # full column rank


def test_two_link_base_parameters_are_the_classical_groups():
    """The 2R planar arm's base set: m r_Cx of each link with the masses beyond it, the
    inertia of link 1 about joint 1's frame with its rotor."""
    model = derive("two_link_planar", progress=False)
    base = model.base_parameters()
    groups = dict(zip(base.names, base.beta, strict=True))
    s = {name: sympy.Symbol(name, real=True) for name in model.pi_names}
    assert sympy.expand(groups["mcx2"] - (s["mcx2"] + s["m2"])) == 0  # a2 = 1 m
    assert "m1" in base.dropped
    assert "m2" in base.dropped


def test_base_parameters_refuse_symbolic_kinematics():
    model = derive("two_link_planar", ["a1"], progress=False)
    with pytest.raises(InputError, match=r"^base parameters need the kinematics in numbers"):
        model.base_parameters()


# -- code generation ------------------------------------------------------------------------------


def test_generated_python_module_runs():
    model = derive("two_link_planar", ["m2"], progress=False)
    assert [str(s) for s in model.free_symbols] == ["m2"]
    namespace: dict = {}
    exec(model.to_python(["B", "g"]), namespace)
    robot = Robot.from_dh("two_link_planar")
    q = np.array([0.4, 1.3])
    close(namespace["B"](q, m2=50.0), robot.B(q), "B")
    close(namespace["g"](q, m2=50.0), robot.g(q), "g")


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_generated_c_compiles_and_equals_the_facade(tmp_path: Path):
    import ctypes

    table = with_dynamics(pinmodel.load_dh("anthropomorphic_arm"), seed=4)
    model = derive(table, progress=False)
    src = tmp_path / "arm.c"
    src.write_text(model.to_c(["B", "C", "g"]), encoding="utf-8")
    lib = tmp_path / "arm.so"
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", str(lib), str(src), "-lm"], check=True)
    so = ctypes.CDLL(str(lib))
    robot = Robot.from_dh(table)
    ptr = ctypes.POINTER(ctypes.c_double)
    for q, qd, _ in _states(robot, 3, k=2):
        q, qd = np.ascontiguousarray(q), np.ascontiguousarray(qd)
        out = np.zeros(9)
        getattr(so, f"pinmodel_{table.name}_B")(q.ctypes.data_as(ptr), out.ctypes.data_as(ptr))
        close(out.reshape(3, 3), robot.B(q), "C code B")
        getattr(so, f"pinmodel_{table.name}_C")(
            q.ctypes.data_as(ptr), qd.ctypes.data_as(ptr), out.ctypes.data_as(ptr)
        )
        close(out.reshape(3, 3), robot.C(q, qd), "C code C")
        g = np.zeros(3)
        getattr(so, f"pinmodel_{table.name}_g")(q.ctypes.data_as(ptr), g.ctypes.data_as(ptr))
        close(g, robot.g(q), "C code g")


# -- input errors ----------------------------------------------------------------------------


def test_unknown_parameter_names_get_the_closest():
    with pytest.raises(InputError, match=r"^symbols: 'a11' is not a parameter of table "
                       r"'two_link_planar' \(did you mean 'a1'\?\)"):  # fmt: skip
        derive("two_link_planar", ["a11"])


def test_symbols_of_another_type_are_refused():
    with pytest.raises(InputError, match=r"^symbols must be None, 'dynamic'.*; got int$"):
        derive("two_link_planar", 5)
    with pytest.raises(InputError, match=r"^symbols: m1 must be given a name or an expression"):
        derive("two_link_planar", {"m1": 2.0})


def test_a_joint_variable_name_is_refused_as_a_symbol():
    joint = r"'q1' cannot be a symbol name: it is the name of a joint variable"
    with pytest.raises(InputError, match=joint):
        derive("two_link_planar", {"a1": "q1 + 1"})


def test_a_non_polynomial_expression_is_refused():
    with pytest.raises(InputError, match=r"^symbols: a1 = 1/l must be a polynomial"):
        derive("two_link_planar", {"a1": "1/l"}, progress=False)


def test_g0_needs_a_gravity_direction():
    table = dataclasses.replace(pinmodel.load_dh("two_link_planar"), gravity=np.zeros(3))
    with pytest.raises(ModelError, match="has no gravity"):
        derive(table, ["g0"])


def test_unknown_quantity_and_simplify_option():
    model = derive("two_link_planar", progress=False)
    with pytest.raises(InputError, match=r"unknown quantity 'b' \(did you mean 'B'\?\)"):
        model.quantity("b")
    with pytest.raises(InputError, match="simplify must be one of"):
        derive("two_link_planar", simplify="fast")


def test_derive_takes_a_robot_built_from_a_table_and_refuses_others():
    assert derive(Robot.from_dh("two_link_planar"), progress=False).n == 2
    with pytest.raises(InputError, match="derive takes a DH table"):
        derive(3.0)


def test_angles_that_are_quarter_turns_are_exact():
    model = derive("puma560", progress=False)
    assert not any(isinstance(a, sympy.Float) for a in model.T.atoms(sympy.Number))
    assert math.isclose(float(model.parameters["alpha1"]), math.pi / 2)


# -- the command ------------------------------------------------------------------------------


def test_cli_prints_the_closed_forms(capsys):
    from pinmodel.cli import main

    assert main(["symbolic", "two_link_planar"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[1:] == [
        "B[1, 1] = 50*(cos(q2) + 4)",
        "B[1, 2] = 5*(5*cos(q2) + 9/2)",
        "B[2, 1] = 5*(5*cos(q2) + 9/2)",
        "B[2, 2] = 245/2",
        "C[1, 1] = -25*qd2*sin(q2)",
        "C[1, 2] = -25*(qd1 + qd2)*sin(q2)",
        "C[2, 1] = 25*qd1*sin(q2)",
        "C[2, 2] = 0",
        "g[1] = 981*(16*cos(q1) + 5*cos(q1 + q2))/20",
        "g[2] = 981*cos(q1 + q2)/4",
    ]
    # the book's numbers: b22 = I_l2 + m_l2 l_2^2 + k_r2^2 I_m2 = 10 + 12.5 + 100 = 122.5


def test_cli_writes_python_that_equals_the_facade(tmp_path, capsys):
    from pinmodel.cli import main

    out = tmp_path / "arm.py"
    assert main(["symbolic", "two_link_planar", "--what", "B,g", "--python", "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().err
    namespace: dict = {}
    exec(out.read_text(encoding="utf-8"), namespace)
    robot = Robot.from_dh("two_link_planar")
    Q = robot.random_q(7, seed=4)
    close(namespace["B"](Q), robot.B(Q), "B")
    close(namespace["g"](Q), robot.g(Q), "g")
    assert main(["symbolic", "two_link_planar", "--python", "-o", str(out)]) == 2  # no --force
    assert "exists" in capsys.readouterr().err


def test_cli_latex_with_symbols_and_base_parameters(capsys):
    from pinmodel.cli import main

    spec = "a1=l1,a2=l2,m1,m2,cx1=-l1/2,cx2=-l2/2,Izz1=I1zz,Izz2=I2zz,g0"
    assert main(["symbolic", "two_link_lagrange", "--symbols", spec, "--latex"]) == 0
    text = capsys.readouterr().out
    assert r"\frac{l_{1} l_{2} m_{2} \dot{q}_{2} s_{2}}{2}" in text
    assert main(["symbolic", "two_link_planar", "--what", "base"]) == 0
    assert "beta[mcx2] = m2 + mcx2 = 25" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--what", "b"], "--what: unknown quantity 'b' (did you mean 'B'?)"),
        (["--symbols", "a7"], "symbols: 'a7' is not a parameter of table 'two_link_planar'"),
        (["--what", "base", "--c"], "--what base: the base parameters print as text or --latex"),
        (["--symbols", "a1="], "--symbols 'a1=': expected NAME or NAME=EXPRESSION"),
    ],
)
def test_cli_refuses_in_one_line(argv, message, capsys):
    from pinmodel.cli import main

    assert main(["symbolic", "two_link_planar", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"pinmodel symbolic: error: {message}")
    assert err.count("\n") == 1


def test_progress_line_only_when_asked_or_on_a_terminal(capsys):
    derive("two_link_planar", progress=True).B  # noqa: B018
    err = capsys.readouterr().err
    assert "\r\x1b[Ksymbolic two_link_planar: B(q), term 1/22 (" in err
    assert err.endswith("\r\x1b[K")  # the line is cleared when the quantity is done
    derive("two_link_planar", progress=False).B  # noqa: B018
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("simplify", ["none", "full"])
def test_every_simplification_gives_the_same_forms(simplify):
    default = derive("two_link_planar", ["m2"], progress=False)
    other = derive("two_link_planar", ["m2"], simplify=simplify, progress=False)
    for what in ("B", "C", "g"):
        diff = (getattr(other, what) - getattr(default, what)).applyfunc(
            lambda e: sympy.expand(sympy.expand_trig(e))
        )
        assert diff == sympy.zeros(*diff.shape), what
