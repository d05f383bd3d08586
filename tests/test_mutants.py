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
