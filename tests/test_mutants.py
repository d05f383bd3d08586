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
