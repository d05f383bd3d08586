"""Tests asked for by mutation testing (mutmut) of the modules that decide correctness.

Each test kills surviving mutants with an independent computation: a hand formula, a finite
difference, an identity or a published value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel import spatial as sp
from pinmodel.errors import InputError

# ----------------------------------------------------------------------------------------------
# spatial
# ----------------------------------------------------------------------------------------------

_I3, _I4, _Q0 = np.eye(3), np.eye(4), np.array([1.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: sp.unskew(np.zeros(3)), "S"),
        (lambda: sp.rot_to_euler_zyz(np.zeros(3)), "R"),
        (lambda: sp.rot_to_rpy(np.zeros(3)), "R"),
        (lambda: sp.rpy_from_pinocchio(np.zeros(2)), "rpy"),
        (lambda: sp.angle_axis_to_rot(0.1, np.zeros(3)), "r"),
        (lambda: sp.rot_to_angle_axis(np.zeros(3)), "R"),
        (lambda: sp.quat_to_rot(np.zeros(4)), "Q"),
        (lambda: sp.rot_to_quat(np.zeros(3)), "R"),
        (lambda: sp.quat_product(np.zeros(3), _Q0), "Q1"),
        (lambda: sp.quat_product(_Q0, np.zeros(4)), "Q2"),
        (lambda: sp.quat_inverse(np.zeros(4)), "Q"),
        (lambda: sp.quat_to_angle_axis(np.zeros(4)), "Q"),
        (lambda: sp.angle_axis_to_quat(0.1, np.zeros(2)), "r"),
        (lambda: sp.quat_to_pinocchio(np.zeros(4)), "Q"),
        (lambda: sp.quat_from_pinocchio(np.zeros(4)), "xyzw"),
        (lambda: sp.transform_inverse(np.zeros(3)), "T"),
        (lambda: sp.compose(_I4, _I4, np.zeros(3)), "Ts[2]"),
        (lambda: sp.apply(np.zeros(3), np.zeros(3)), "T"),
        (lambda: sp.transform_from_xyz_rpy(np.zeros(2), np.zeros(3)), "xyz"),
        (lambda: sp.transform_from_xyz_rpy(np.zeros(3), [0.0, math.nan, 0.0]), "rpy"),
        (lambda: sp.transform_to_xyz_rpy(np.zeros(3)), "T"),
    ],
)
def test_spatial_messages_name_the_argument(call, name):
    """Each refusal starts with the name of the argument it refuses (zero quaternions and axes,
    wrong shapes, NaN): the message says where."""
    with pytest.raises(InputError) as info:
        call()
    assert str(info.value).startswith(f"{name}: "), str(info.value)


def test_unskew_accepts_an_exactly_skew_matrix_at_zero_tolerance():
    """|S + S^T| = 0 <= tol = 0: exact skew matrices pass even with no tolerance."""
    S = np.array([[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]])
    assert_close(sp.unskew(S, tol=0.0), [1.0, 2.0, 3.0], 0.0, what="unskew")
    with pytest.raises(InputError, match="skew-symmetric"):
        sp.unskew(S + np.diag([0.0, 0.0, 1e-12]), tol=0.0)


def test_rot_to_quat_is_unit_for_a_slightly_non_orthogonal_matrix():
    """A matrix 1e-6 off a rotation (rounding drift after many products) still gives a unit
    quaternion: the result is normalised, as documented (|Q| = 1 to rounding)."""
    R = sp.rot_z(0.4) @ sp.rot_x(-1.1) * (1.0 + 1e-6)
    for M in (R, sp.rot_x(3.0) * (1.0 + 1e-6)):  # trace pivot, then an eps pivot
        assert abs(np.linalg.norm(sp.rot_to_quat(M)) - 1.0) < 1e-14


def test_rot_to_quat_at_half_turn_keeps_the_pivot_positive():
    """R = diag(1, -1, -1), a half turn about x: eta = 0 exactly, and the documented convention
    picks Q = [0, 1, 0, 0] (the pivot eps_x positive), not -Q."""
    Q = sp.rot_to_quat(np.diag([1.0, -1.0, -1.0]))
    assert_close(Q, [0.0, 1.0, 0.0, 0.0], 0.0, what="Q")
    assert math.copysign(1.0, Q[1]) > 0


def test_transform_to_xyz_rpy_passes_the_branch():
    """Branch 2 (|theta| > pi/2) of T = [Rz(0.3) Ry(0.5) Rx(-0.2), p] is (0.3 - pi, pi - 0.5,
    -0.2 + pi) (wrapped): the same rotation, the other triple (book eq. 2.22-2.23)."""
    p = np.array([0.1, -0.2, 0.3])
    T = sp.transform_from_xyz_rpy(p, [0.3, 0.5, -0.2])
    xyz, rpy = sp.transform_to_xyz_rpy(T, branch=2)
    assert_close(xyz, p, 0.0, what="xyz")
    expected = [0.3 - math.pi, math.pi - 0.5, -0.2 + math.pi]
    assert_close(rpy, expected, 1e-12, what="branch-2 rpy")
    assert_close(sp.transform_to_xyz_rpy(T)[1], [0.3, 0.5, -0.2], 1e-12, what="branch 1")


def test_float_results_from_integer_or_float32_inputs():
    """rpy_to_pinocchio of integers is a float64 array; wrap_angle computes in float64 also
    for float32 input (4 - 2 pi to double precision, not to float32's 1e-7)."""
    out = sp.rpy_to_pinocchio(1, 2, 3)
    assert out.dtype == np.float64
    assert_close(out, [3.0, 2.0, 1.0], 0.0)
    wrapped = sp.wrap_angle(np.array([4.0], dtype=np.float32))
    assert wrapped.dtype == np.float64
    assert_close(wrapped, [4.0 - 2.0 * math.pi], 1e-15, what="wrap_angle")


def test_quat_to_angle_axis_at_half_turn_keeps_the_given_sign():
    """eta = 0 (theta = pi): r follows the sign of the given eps (documented), so [0, 0, 1, 0]
    and [0, 0, -1, 0] give opposite axes (the same rotation), each with theta = pi."""
    for sign in (1.0, -1.0):
        theta, r = sp.quat_to_angle_axis([0.0, 0.0, sign, 0.0])
        assert theta == pytest.approx(math.pi, abs=1e-15)
        assert_close(r, [0.0, sign, 0.0], 0.0, what="axis")


def test_is_rotation_at_its_bounds():
    """tol = 0 accepts an exact rotation (|R R^T - I| = 0 <= 0); a singular matrix (det 0) is
    never a rotation, even with a tolerance that its |R R^T - I| = 1 meets."""
    assert sp.is_rotation(np.eye(3), tol=0.0)
    assert sp.is_rotation(np.diag([1.0, -1.0, -1.0]), tol=0.0)
    assert not sp.is_rotation(np.zeros((3, 3)), tol=1.0)
    assert not sp.is_rotation(np.diag([1.0, 1.0, -1.0]), tol=1.0)  # a reflection


def test_apply_names_non_numeric_points():
    with pytest.raises(InputError, match=r"^points: expected a numeric array"):
        sp.apply(_I4, "abc")
    with pytest.raises(InputError, match=r"^points: expected shape"):
        sp.apply(_I4, np.zeros((2, 2)))


# ----------------------------------------------------------------------------------------------
# dh
# ----------------------------------------------------------------------------------------------

_ONE_LINK = """{base}
[robot]
name = "one"
convention = "standard"

[[link]]
type = "revolute"
a = 0.5
alpha = 0.0
d = 0.0
"""


def _Rz(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _Ry(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _Rx(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def test_dh_file_base_and_tool_placements():
    """[base] and [tool]: T = [Rz(rpy0) Ry(rpy1) Rx(rpy2), xyz] (book order yaw, pitch, roll),
    each field defaulting to zero; fk(0) = T_b^0 Tx(0.5) T_n^e, all written out here."""
    from pinmodel.dh import loads_dh

    base = "[base]\nxyz = [0.1, -0.2, 0.3]\nrpy = [0.3, -0.2, 0.5]\n[tool]\nxyz = [0.0, 0.0, 0.1]\n"
    table = loads_dh(_ONE_LINK.format(base=base))
    T_b = np.eye(4)
    T_b[:3, :3] = _Rz(0.3) @ _Ry(-0.2) @ _Rx(0.5)
    T_b[:3, 3] = [0.1, -0.2, 0.3]
    T_e = np.eye(4)
    T_e[2, 3] = 0.1
    assert_close(table.T_base, T_b, 1e-15, what="T_base")
    assert_close(table.T_tool, T_e, 0.0, what="T_tool")
    A1 = np.eye(4)
    A1[0, 3] = 0.5
    assert_close(table.fk(np.zeros(1)), T_b @ A1 @ T_e, 1e-15, what="fk(0)")
    rpy_only = loads_dh(_ONE_LINK.format(base="[base]\nrpy = [0.0, 0.4, 0.0]\n"))
    T_b = np.eye(4)
    T_b[:3, :3] = _Ry(0.4)
    assert_close(rpy_only.T_base, T_b, 1e-15, what="T_base from rpy only")
    assert_close(rpy_only.T_tool, np.eye(4), 0.0, what="no tool")


@pytest.mark.parametrize(
    ("base", "where"),
    [
        ("base = 5\n", "[base]: expected a table"),
        ("[base]\nxyz = [0, 0, 0]\nrpz = [0, 0, 0]\n", "[base]: unknown field 'rpz'"),
        ("[base]\nxyz = [0, 'a', 0]\n", "[base].xyz[1]: "),
        ("[base]\nrpy = [0, 0, '1 +']\n", "[base].rpy[2]: "),
        ("[tool]\nrpy = [0, 0]\n", "[tool].rpy: expected a list of 3 numbers"),
    ],
)
def test_dh_file_placement_errors_say_where(base, where):
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    with pytest.raises(DHFileError) as info:
        loads_dh(_ONE_LINK.format(base=base), path="one.toml")
    assert str(info.value).startswith(f"one.toml: {where}"), str(info.value)


def test_from_rows_names_unnamed_rows_and_keeps_the_convention():
    """Rows with the default names become link<i>/joint<i>; a named row keeps its names; the
    convention argument is used: modified A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(q_i) (by hand)."""
    from pinmodel.dh import DHRow, DHTable
    from pinmodel.dh.table import Convention

    rows = [DHRow(a=0.0, alpha=0.0), DHRow(a=0.7, alpha=math.pi / 2, name="upper")]
    table = DHTable.from_rows(rows, convention="modified")
    assert table.convention is Convention.MODIFIED
    assert [r.name for r in table.rows] == ["link1", "upper"]
    assert [r.joint_name for r in table.rows] == ["joint1", "joint"]
    q = np.array([0.3, -0.4])
    A = []
    for (a, alpha), qi in zip([(0.0, 0.0), (0.7, math.pi / 2)], q, strict=True):
        T = np.eye(4)
        T[:3, :3] = _Rx(alpha) @ _Rz(qi)
        T[:3, 3] = [a, 0.0, 0.0]
        A.append(T)
    assert_close(table.fk(q), A[0] @ A[1], 1e-15, what="modified fk")
    dicts = DHTable.from_rows([{"a": 0.2}, {"a": 0.3, "name": "b", "joint_name": "jb"}])
    assert [r.name for r in dicts.rows] == ["link1", "b"]
    assert [r.joint_name for r in dicts.rows] == ["joint1", "jb"]
    assert dicts.convention is Convention.STANDARD


# ----------------------------------------------------------------------------------------------
# viewer server (in process: its other tests drive it as a subprocess)
# ----------------------------------------------------------------------------------------------


def test_allowed_host_headers_are_the_loopback_names_and_the_extras_with_the_port():
    """Host values, written out: loopback names, extras lower-cased and stripped, a bare IPv6
    literal bracketed, each with the port."""
    pytest.importorskip("meshcat")
    from pinmodel.viewer._server import allowed_host_headers

    assert allowed_host_headers(7000) == {"localhost:7000", "127.0.0.1:7000", "[::1]:7000"}
    got = allowed_host_headers(81, [" Robot.LAN ", "fe80::1", "[::2]"])
    loopback = {"localhost:81", "127.0.0.1:81", "[::1]:81"}
    assert got == loopback | {"robot.lan:81", "[fe80::1]:81", "[::2]:81"}


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("1 - 2 - 3", -4.0),  # left-associative
        ("8/4/2", 1.0),
        ("2*3+4*5", 26.0),
        ("+2", 2.0),
        ("-(1+2)*3", -9.0),
        ("2 * -3", -6.0),
        ("-.5", -0.5),
        ("1e2", 100.0),
        ("  3  ", 3.0),
        ("2 - -1", 3.0),
    ],
)
def test_dh_expression_values(text, value):
    from pinmodel.dh.expr import parse_expression

    assert parse_expression(text, angle=False) == value


def test_dh_expression_units():
    from pinmodel.dh.expr import parse_expression

    assert parse_expression("pi rad", angle=True) == math.pi
    assert parse_expression("180 deg", angle=True) == pytest.approx(math.pi, abs=1e-15)
    assert parse_expression("pi/2", angle=True) == math.pi / 2


ALLOWED = " (allowed: numbers, pi, + - * / and parentheses)"


@pytest.mark.parametrize(
    ("text", "angle", "message"),
    [
        ("(1", False, "expression '(1' ends too early"),
        ("(1 2", False, "missing ')' in '(1 2'"),
        ("1/0", False, "division by zero in '1/0'"),
        ("1 deg", False, "unit 'deg' is only allowed on angles, got '1 deg'"),
        ("", False, "empty expression ''"),
        ("deg", True, "empty expression 'deg'"),
        ("pi pi", False, "unexpected 'pi' at position 4 in 'pi pi'" + ALLOWED),
        ("1e400", False, "expression '1e400' is not finite"),
        ("2 $x", False, "unexpected character '$' at position 3 in '2 $x'"),
        ("*2", False, "unexpected '*' at position 1 in '*2'" + ALLOWED),
        ("2^3", False, "unexpected '^' at position 2 in '2^3'" + ALLOWED),
        ("l1/2", False, "unexpected 'l1' at position 1 in 'l1/2'" + ALLOWED),
        ("(" * 60 + "1" + ")" * 60, False, "expression nested deeper than 50 levels"),
        ("-" * 60 + "1", False, "expression nested deeper than 50 levels"),
        ("1+" * 600 + "1", False, "expression of 1201 characters (at most 1000)"),
    ],
)
def test_dh_expression_errors_say_what(text, angle, message):
    from pinmodel.dh.expr import ExpressionError, parse_expression

    with pytest.raises(ExpressionError) as info:
        parse_expression(text, angle=angle)
    assert str(info.value) == message


def test_dh_motor_and_friction_store_floats_and_name_the_field():
    """Integers and NumPy scalars come out as Python floats (k_r^2 I_m = 100^2 * 2e-4 = 2 by
    hand); zero friction is valid; a bad value names its field."""
    from pinmodel.dh.table import Friction, Motor
    from pinmodel.errors import ModelError

    motor = Motor(np.float32(0.5), 3)
    assert type(motor.rotor_inertia) is float
    assert type(motor.gear_ratio) is float
    assert Motor(2e-4, 100).armature == pytest.approx(2.0, rel=1e-15)
    friction = Friction(0, np.float64(1.5))
    assert type(friction.viscous) is float
    assert (friction.viscous, friction.coulomb) == (0.0, 1.5)
    assert Friction(0.0, 0.0).coulomb == 0.0
    for make, message in [
        (lambda: Motor(math.nan, 1.0), "motor rotor_inertia must be finite"),
        (lambda: Motor(1.0, math.inf), "motor gear_ratio must be finite"),
        (lambda: Motor(-1.0, 1.0), "motor rotor_inertia must be >= 0, got -1.0"),
        (lambda: Motor(1.0, 0.0), "motor gear_ratio must be non-zero"),
        (lambda: Friction(math.nan, 0.0), "friction viscous must be finite"),
        (lambda: Friction(0.0, -2.0), "friction coulomb must be >= 0, got -2.0"),
    ]:
        with pytest.raises(ModelError) as info:
            make()
        assert str(info.value).startswith(message), str(info.value)


_DH_FILE = """[robot]
name = "r"
convention = "standard"
{robot}
[[link]]
type = "revolute"
a = 0.1
alpha = 0.0
d = 0.0
{link}
"""


@pytest.mark.parametrize(
    ("robot", "link", "prefix"),
    [
        ("", "inertial = 5", "link 1.inertial: expected a table"),
        ("", "[link.inertial]\nmass = 1.0\nfoo = 1", "link 1.inertial: unknown field 'foo'"),
        ("", "[link.inertial]\ncom = [0, 0, 0]", "link 1.inertial: missing required field"),
        ("", "[link.inertial]\nmass = 'x'", "link 1.inertial.mass: "),
        ("", "[link.inertial]\nmass = -1.0", "link 1.inertial.mass: mass must be >= 0 kg"),
        ("", "[link.inertial]\nmass = 1.0\ncom = [0, 0]", "link 1.inertial.com: expected a list"),
        (
            "",
            "[link.inertial]\nmass = 1.0\ninertia_about = 'tip'",
            "link 1.inertial.inertia_about: ",
        ),
        (
            "",
            "[link.inertial]\nmass = 1.0\ninertia = 3",
            "link 1.inertial.inertia: expected a table",
        ),
        (
            "",
            "[link.inertial]\nmass = 1.0\n[link.inertial.inertia]\nxx = 1.0\nyy = 1.0",
            "link 1.inertial.inertia: missing required field 'zz'",
        ),
        (
            "",
            "[link.inertial]\nmass = 1.0\n[link.inertial.inertia]\nxx = 'a'\nyy = 1.0\nzz = 1.0",
            "link 1.inertial.inertia.xx: ",
        ),
        (
            "",
            "[link.inertial]\nmass = 1.0\n[link.inertial.inertia]\nxx = -1.0\nyy = 1.0\nzz = 1.0",
            "link 1.inertial.inertia: ",
        ),
        ("", "limits = 2", "link 1.limits: expected a table"),
        ("", "[link.limits]\nlow = 1.0", "link 1.limits: unknown field 'low'"),
        ("", "[link.limits]\nlower = 'a'", "link 1.limits.lower: "),
        ("", "[link.limits]\nlower = 1.0\nupper = 0.5", "link 1.limits: lower limit 1.0 > upper"),
        ("", "[link.limits]\nvelocity = 0.0", "link 1.limits.velocity: must be > 0, got 0.0"),
        ("", "[link.limits]\neffort = -1.0", "link 1.limits.effort: must be > 0, got -1.0"),
        ("", "motor = 1", "link 1.motor: expected a table"),
        ("", "[link.motor]\nrotor_inertia = 1.0", "link 1.motor: missing required field"),
        ("", "[link.motor]\nrotor_inertia = 'x'\ngear_ratio = 2.0", "link 1.motor.rotor_inertia: "),
        ("", "[link.motor]\nrotor_inertia = 1.0\ngear_ratio = 'y'", "link 1.motor.gear_ratio: "),
        (
            "",
            "[link.motor]\nrotor_inertia = -1.0\ngear_ratio = 2.0",
            "link 1.motor.rotor_inertia: must be >= 0, got -1.0",
        ),
        (
            "",
            "[link.motor]\nrotor_inertia = 1.0\ngear_ratio = 0.0",
            "link 1.motor.gear_ratio: must be non-zero",
        ),
        ("", "friction = 1", "link 1.friction: expected a table"),
        ("", "[link.friction]\nstatic = 1.0", "link 1.friction: unknown field 'static'"),
        ("", "[link.friction]\nviscous = -1.0", "link 1.friction.viscous: must be >= 0, got -1.0"),
        ("", "[link.friction]\ncoulomb = 'x'", "link 1.friction.coulomb: "),
        ("", "offset = 'x'", "link 1.offset: "),
        ("link = [1]", "", "[robot]: unknown field 'link'"),
        ("", "joint_name = 5", "link 1.joint_name: expected a string"),
        ("", "name = 5", "link 1.name: expected a string"),
        ("", "name = 'has space'", "link 1: link name must start"),
        ("", "convention = 'modified'", "link 1.convention: mixed conventions"),
        ("", "convention = 'craig'", "link 1.convention: expected one of"),
        ("", "alpha_ = 1", "link 1: unknown field 'alpha_'"),
        ("name2 = 1", "", "[robot]: unknown field 'name2'"),
        ("source = 5", "", "[robot].source: expected a string"),
        ("description = 5", "", "[robot].description: expected a string"),
        ("ee = 5", "", "[robot].ee: expected a string"),
        ("gravity = [0, 0]", "", "[robot].gravity: expected a list of 3 numbers"),
    ],
)
def test_dh_file_errors_say_where(robot, link, prefix):
    """Each refused field of a DH file is named in the message: file, link row, field path."""
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    with pytest.raises(DHFileError) as info:
        loads_dh(_DH_FILE.format(robot=robot, link=link), path="r.toml")
    assert str(info.value).startswith(f"r.toml: {prefix}"), str(info.value)


@pytest.mark.parametrize(
    ("link", "prefix"),
    [
        (
            "[link.inertial]\nmass = 1.0\ncom = ['1 deg', 0, 0]",
            "link 1.inertial.com[0]: unit 'deg'",
        ),
        ("[link.limits]\nvelocity = '1 rad'", "link 1.limits.velocity: unit 'rad'"),
        ("[link.limits]\neffort = '1 deg'", "link 1.limits.effort: unit 'deg'"),
    ],
)
def test_dh_file_units_only_on_angles(link, prefix):
    """'deg'/'rad' are accepted on angles only: not on a COM, a speed or an effort."""
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    with pytest.raises(DHFileError) as info:
        loads_dh(_DH_FILE.format(robot="", link=link), path="r.toml")
    assert str(info.value).startswith(f"r.toml: {prefix}"), str(info.value)


def test_dh_file_prismatic_limits_take_no_angle_units():
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    text = _DH_FILE.format(robot="", link="").replace(
        'type = "revolute"\na = 0.1\nalpha = 0.0\nd = 0.0',
        'type = "prismatic"\na = 0.1\nalpha = 0.0\ntheta = 0.0\n[link.limits]\nlower = "10 deg"',
    )
    with pytest.raises(DHFileError, match=r"link 1.limits.lower: unit 'deg'"):
        loads_dh(text, path="r.toml")


def test_dh_file_defaults_and_origin_inertia():
    """Defaults: revolute limits +-2 pi when only the speed is given, prismatic +-10 m, COM at
    the origin. inertia_about = "origin" moves the tensor to the COM by the parallel-axis
    theorem, written out: I_C = I_O - m (|c|^2 I - c c^T)."""
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    text = _DH_FILE.format(
        robot="", link="[link.limits]\nvelocity = 2.0\n[link.inertial]\nmass = 2.0"
    )
    row = loads_dh(text).rows[0]
    assert (row.limits.lower, row.limits.upper) == (-2 * math.pi, 2 * math.pi)
    assert row.limits.velocity == 2.0
    assert_close(row.inertial.com, [0.0, 0.0, 0.0], 0.0, what="default com")
    prismatic = _DH_FILE.format(robot="", link="").replace("d = 0.0", "theta = 0.0")
    prismatic = prismatic.replace('"revolute"', '"prismatic"')
    row = loads_dh(prismatic).rows[0]
    assert (row.limits.lower, row.limits.upper) == (-10.0, 10.0)
    c, m = np.array([0.1, 0.2, -0.1]), 2.0
    I_O = np.diag([0.5, 0.6, 0.7])
    origin = (
        "[link.inertial]\nmass = 2.0\ncom = [0.1, 0.2, -0.1]\ninertia_about = 'origin'\n"
        "[link.inertial.inertia]\nxx = 0.5\nyy = 0.6\nzz = 0.7"
    )
    row = loads_dh(_DH_FILE.format(robot="", link=origin)).rows[0]
    expected = I_O - m * ((c @ c) * np.eye(3) - np.outer(c, c))
    assert_close(row.inertial.inertia, expected, 1e-15, what="I about the COM")
    bad_com = "[link.inertial]\nmass = 2.0\n[link.inertial.inertia]\nxx = 0.1\nyy = 0.1\nzz = 0.5"
    with pytest.raises(DHFileError) as info:
        loads_dh(_DH_FILE.format(robot="", link=bad_com), path="r.toml")
    from pinmodel.errors import ModelError
    from pinmodel.inertia import MassProperties

    with pytest.raises(ModelError) as direct:
        MassProperties(2.0, np.zeros(3), np.diag([0.1, 0.1, 0.5]))
    assert str(info.value) == f"r.toml: link 1.inertial.inertia: {direct.value}"
    with pytest.raises(DHFileError, match=r"\(after moving the given tensor from the frame origin"):
        loads_dh(_DH_FILE.format(robot="", link=origin.replace("0.5", "0.01")), path="r.toml")


def test_dh_file_limit_bounds():
    """lower == upper is a valid range in a file too, and a speed or effort of 0.5 is > 0."""
    from pinmodel.dh import loads_dh

    link = "[link.limits]\nlower = 0.3\nupper = 0.3\nvelocity = 0.5\neffort = 0.5"
    limits = loads_dh(_DH_FILE.format(robot="", link=link)).rows[0].limits
    assert (limits.lower, limits.upper, limits.velocity, limits.effort) == (0.3, 0.3, 0.5, 0.5)


_PRISMATIC = 'type = "prismatic"\na = 0.1\nalpha = 0.0\ntheta = 0.0'
_REVOLUTE = 'type = "revolute"\na = 0.1\nalpha = 0.0\nd = 0.0'


def _dh_text(joint: str = _REVOLUTE, link: str = "", robot: str = "") -> str:
    return _DH_FILE.format(robot=robot, link=link).replace(_REVOLUTE, joint)


@pytest.mark.parametrize(
    ("text", "prefix"),
    [
        (
            _dh_text(link="theta = 0.1"),
            "link 1.theta: theta is the joint variable of a revolute joint: theta_i = q_i + "
            "offset; give the constant part as 'offset'",
        ),
        (
            _dh_text(_PRISMATIC, link="d = 0.1"),
            "link 1.d: d is the joint variable of a prismatic joint: d_i = q_i + offset; give "
            "the constant part as 'offset'",
        ),
        (
            _dh_text('type = "revolute"\na = 0.1\nalpha = 0.0'),
            "link 1: missing required field 'd' (revolute joint)",
        ),
        (
            _dh_text('type = "prismatic"\na = 0.1\nalpha = 0.0'),
            "link 1: missing required field 'theta' (prismatic joint)",
        ),
        (_dh_text(_PRISMATIC, link="offset = '1 deg'"), "link 1.offset: unit 'deg'"),
        (_dh_text(_PRISMATIC.replace("theta = 0.0", "theta = 'x'")), "link 1.theta: "),
        (_dh_text(link="joint_name = 'link1'"), "link 1: joint name 'link1' is already used"),
    ],
)
def test_dh_file_joint_variable_errors(text, prefix):
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    with pytest.raises(DHFileError) as info:
        loads_dh(text, path="r.toml")
    assert str(info.value).startswith(f"r.toml: {prefix}"), str(info.value)


def test_dh_file_row_fields():
    """Angles take units (alpha, a prismatic theta, a revolute offset); the field that is the
    joint variable is 0; a row may restate the table's convention; names, a zero rotor inertia
    and partial friction (the other coefficient 0) are read as given."""
    from pinmodel.dh import loads_dh

    link = (
        "convention = 'standard'\nname = 'arm'\njoint_name = 'shoulder'\noffset = '-90 deg'\n"
        "[link.motor]\nrotor_inertia = 0.0\ngear_ratio = 50\n[link.friction]\nviscous = 0.3"
    )
    row = loads_dh(_dh_text(link=link).replace("alpha = 0.0", "alpha = '90 deg'")).rows[0]
    assert row.alpha == pytest.approx(math.pi / 2, abs=1e-15)
    assert row.offset == pytest.approx(-math.pi / 2, abs=1e-15)
    assert row.theta == 0.0
    assert (row.name, row.joint_name) == ("arm", "shoulder")
    assert (row.motor.rotor_inertia, row.motor.gear_ratio) == (0.0, 50.0)
    assert (row.friction.viscous, row.friction.coulomb) == (0.3, 0.0)
    prismatic = _PRISMATIC.replace("theta = 0.0", "theta = '30 deg'")
    row = loads_dh(_dh_text(prismatic, link="[link.friction]\ncoulomb = 0.0")).rows[0]
    assert row.theta == pytest.approx(math.pi / 6, abs=1e-15)
    assert row.d == 0.0
    assert (row.friction.viscous, row.friction.coulomb) == (0.0, 0.0)


@pytest.mark.parametrize(
    ("text", "prefix"),
    [
        ("[robot]\nname = 'r'\nconvention = 'standard'\n[extra]\n", "top level: unknown field"),
        ("robot = 1\n[[link]]\ntype = 'revolute'\n", "[robot]: expected a table"),
        (
            "link = []\n[robot]\nname = 'r'\nconvention = 'standard'\n",
            "[[link]]: expected at least",
        ),
        ("link = 3\n[robot]\nname = 'r'\nconvention = 'standard'\n", "[[link]]: expected at least"),
        (_DH_FILE.format(robot="", link="").replace('"standard"', "1"), "[robot].convention: "),
        (
            _DH_FILE.format(robot="", link="").replace('"standard"', '"craig"'),
            "[robot].convention: expected one of standard, modified; got 'craig'",
        ),
        (_DH_FILE.format(robot="", link="").replace('name = "r"', "name = 5"), "[robot].name: "),
    ],
)
def test_dh_file_top_level_errors(text, prefix):
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    with pytest.raises(DHFileError) as info:
        loads_dh(text, path="r.toml")
    assert str(info.value).startswith(f"r.toml: {prefix}"), str(info.value)


def test_dh_file_robot_fields_and_defaults():
    from pinmodel.dh import loads_dh

    table = loads_dh(_DH_FILE.format(robot="", link=""))
    assert (table.name, table.source, table.description, table.ee) == ("r", "", "", "tool")
    assert_close(table.gravity, [0.0, 0.0, -9.81], 0.0, what="default gravity")
    robot = "source = 's'\ndescription = 'd'\nee = 'flange'\ngravity = [0, -9.8, 0]"
    table = loads_dh(_DH_FILE.format(robot=robot, link=""))
    assert (table.source, table.description, table.ee) == ("s", "d", "flange")
    assert_close(table.gravity, [0.0, -9.8, 0.0], 0.0, what="gravity")
    modified = loads_dh(_DH_FILE.format(robot="", link="").replace('"standard"', '"modified"'))
    assert modified.convention.value == "modified"


def test_loads_dh_refuses_empty_binary_and_non_text_with_the_name():
    from pinmodel.dh import loads_dh
    from pinmodel.errors import DHFileError

    for text, path, message in [
        ("", None, "<DH text>: empty file"),
        (" \n", "x.toml", "x.toml: empty (whitespace only)"),
        ("a\0b", "x.toml", "x.toml: binary data (a NUL character at offset 1), not DH table text"),
        (b"x", None, "<DH text>: a DH table document must be str, got bytes"),
    ]:
        with pytest.raises(DHFileError) as info:
            loads_dh(text, path)  # type: ignore[arg-type]
        assert str(info.value) == message


def test_dh_joint_limits_bounds_messages_and_defaults():
    from pinmodel.dh.table import JointLimits, JointType
    from pinmodel.errors import ModelError

    limits = JointLimits(lower=0.25, upper=0.25, velocity=0.5, effort=0.5)
    assert (limits.lower, limits.upper, limits.velocity, limits.effort) == (0.25, 0.25, 0.5, 0.5)
    revolute, prismatic = (
        JointLimits.default(JointType.REVOLUTE),
        JointLimits.default(JointType.PRISMATIC),
    )
    assert (revolute.lower, revolute.upper) == (-2 * math.pi, 2 * math.pi)
    assert (prismatic.lower, prismatic.upper) == (-10.0, 10.0)
    for kwargs, message in [
        ({"lower": math.nan, "upper": 1.0}, "limit lower must be finite"),
        ({"lower": 1.0, "upper": 0.0}, "limits: lower 1.0 > upper 0.0"),
        ({"lower": 0.0, "upper": 1.0, "velocity": 0.0}, "limits: velocity must be > 0, got 0.0"),
        ({"lower": 0.0, "upper": 1.0, "effort": 0.0}, "limits: effort must be > 0, got 0.0"),
    ]:
        with pytest.raises(ModelError) as info:
            JointLimits(**kwargs)
        assert str(info.value).startswith(message), str(info.value)


def test_dh_table_checks_and_freezes_its_fields():
    """rows become a tuple of DHRow, the convention an enum; T_base / T_tool must be finite
    4x4 rigid transforms with last row [0, 0, 0, 1] and are stored read-only, as float64."""
    from pinmodel.dh import DHRow, DHTable
    from pinmodel.dh.table import Convention
    from pinmodel.errors import ModelError

    T_int = [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]]
    table = DHTable([DHRow(a=0.1)], convention="modified", T_base=T_int)
    assert type(table.rows) is tuple
    assert table.convention is Convention.MODIFIED
    assert table.T_base.dtype == np.float64
    assert not table.T_base.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        table.T_base[0, 3] = 5.0
    assert not table.T_tool.flags.writeable
    bad_last = np.eye(4)
    bad_last[3, 3] = 1.5
    scaled = np.eye(4)
    scaled[:3, :3] *= 1.001  # det > 0, |R^T R - I| = 2e-3: not a rotation
    nan = np.eye(4)
    nan[0, 3] = math.nan
    for kwargs, message in [
        ({"T_base": np.eye(3)}, "base transform must be a finite 4x4 homogeneous transform"),
        ({"T_tool": nan}, "tool transform must be a finite 4x4 homogeneous transform"),
        ({"T_base": scaled}, "base transform has a rotation part that is not a rotation"),
        ({"T_tool": bad_last}, "tool transform: last row must be [0, 0, 0, 1]"),
        ({"name": "has space"}, "robot name must start with a letter"),
        ({"ee": "tool frame"}, "end-effector frame name must start with a letter"),
        ({"gravity": [0.0, 9.81]}, "gravity must be 3 finite numbers [m/s^2], got [0.0, 9.81]"),
        ({"gravity": [0.0, math.inf, 1.0]}, "gravity must be 3 finite numbers"),
    ]:
        with pytest.raises(ModelError) as info:
            DHTable([DHRow(a=0.1)], **kwargs)
        assert str(info.value).startswith(message), str(info.value)
    with pytest.raises(ModelError, match=r"^a DH table needs at least one row$"):
        DHTable([])
    with pytest.raises(ModelError, match="DH table rows must be DHRow, got int"):
        DHTable([DHRow(), 3])


def test_is_rotation_is_false_for_a_matrix_with_a_missing_entry():
    """'anything not a finite (3, 3) array gives False': None reads as NaN, not an error."""
    assert sp.is_rotation([[None, 0, 0], [0, 1, 0], [0, 0, 1]]) is False


def test_dh_link_rows_must_be_tables(tmp_path):
    """A [[link]] entry that is not a table is named by its row; a binary file is refused as
    'not DH table text', with its path."""
    from pinmodel.dh import load_dh, loads_dh
    from pinmodel.errors import DHFileError

    text = 'link = [1]\n[robot]\nname = "r"\nconvention = "standard"\n'
    with pytest.raises(DHFileError) as info:
        loads_dh(text, path="r.toml")
    assert str(info.value).startswith("r.toml: link 1: expected a table"), str(info.value)
    path = tmp_path / "bin.toml"
    path.write_bytes(b"[robot]\x00")
    with pytest.raises(DHFileError) as info:
        load_dh(path)
    assert str(info.value).startswith(str(path)), str(info.value)
    assert "not DH table text" in str(info.value), str(info.value)


def test_dh_table_gravity_and_reserved_names():
    """gravity is stored as a read-only float64 (3,) array, also from integers or a column;
    a row may not take the end effector's or the base link's name."""
    from pinmodel.dh import DHRow, DHTable
    from pinmodel.errors import ModelError

    table = DHTable([DHRow(a=0.1)], gravity=[0, 0, -10])
    assert isinstance(table.gravity, np.ndarray)
    assert table.gravity.dtype == np.float64
    assert not table.gravity.flags.writeable
    assert_close(table.gravity, [0.0, 0.0, -10.0], 0.0, what="gravity")
    column = DHTable([DHRow(a=0.1)], gravity=np.array([[0.0], [-9.8], [0.0]]))
    assert column.gravity.shape == (3,)
    for name, what in [("tool", "end-effector frame"), ("base_link", "base link")]:
        with pytest.raises(ModelError) as info:
            DHTable([DHRow(a=0.1, name=name)])
        assert str(info.value) == f"link 1: link name {name!r} is reserved for the {what}"


def test_dh_row_checks_and_defaults():
    """A row names its bad field; its default limits follow the joint type (+-2 pi, +-10 m);
    frame0..frame<n> are reserved (not frame<n+1>); a repeated name says which row has it."""
    from pinmodel.dh import DHRow, DHTable
    from pinmodel.dh.table import JointType
    from pinmodel.errors import ModelError

    with pytest.raises(ModelError) as info:
        DHRow(alpha=math.nan)
    assert str(info.value).startswith("alpha must be finite"), str(info.value)
    with pytest.raises(ModelError) as info:
        DHRow(joint_name="has space")
    assert str(info.value).startswith("joint name must start with a letter"), str(info.value)
    assert (DHRow().limits.lower, DHRow().limits.upper) == (-2 * math.pi, 2 * math.pi)
    prismatic = DHRow(joint_type=JointType.PRISMATIC).limits
    assert (prismatic.lower, prismatic.upper) == (-10.0, 10.0)
    assert DHTable([DHRow(name="frame2")]).rows[0].name == "frame2"
    with pytest.raises(ModelError) as info:
        DHTable([DHRow(name="frame1")])
    assert str(info.value) == "link 1: link name 'frame1' is reserved for the DH frame 1"
    with pytest.raises(ModelError) as info:
        DHTable([DHRow(name="a", joint_name="j1"), DHRow(name="a", joint_name="j2")])
    assert str(info.value) == "link 2: link name 'a' is already used by the link of link row 1"


def test_dh_messages_written_out():
    """Whole messages: the unit of a longer expression, two unknown fields (plural, each
    quoted), the type of a value that should be a table or a string, an origin tensor."""
    from pinmodel.dh import loads_dh
    from pinmodel.dh.expr import ExpressionError, parse_expression
    from pinmodel.errors import DHFileError

    with pytest.raises(ExpressionError) as info:
        parse_expression("2*3 deg", angle=False)
    assert str(info.value) == "unit 'deg' is only allowed on angles, got '2*3 deg'"
    for link, message in [
        (
            "[link.friction]\nstatic = 1.0\nrolling = 2.0",
            "link 1.friction: unknown fields 'rolling', 'static' (allowed: coulomb, "
            "coulomb_negative, coulomb_positive, viscous)",
        ),
        ("motor = 5", "link 1.motor: expected a table, got int 5"),
        ("name = 5", "link 1.name: expected a string, got int 5"),
    ]:
        with pytest.raises(DHFileError) as info:
            loads_dh(_DH_FILE.format(robot="", link=link), path="r.toml")
        assert str(info.value) == f"r.toml: {message}"
    with pytest.raises(DHFileError) as info:
        loads_dh(_DH_FILE.format(robot="", link="[link.inertial]\ncom = [0, 0, 0]"), "r.toml")
    assert str(info.value) == "r.toml: link 1.inertial: missing required field 'mass'"
