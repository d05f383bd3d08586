"""Tests of pinmodel.spatial against independent computations.

References: Pinocchio (exp3/log3, rpy, Quaternion, SE3), NumPy (cross, inv, matmul) and
algebraic identities. Random rotations are drawn independently of the code under test, from
uniformly random unit quaternions turned into matrices by Pinocchio.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import reduce
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import assert_close
from pinmodel import spatial as sp
from pinmodel.errors import InputError, PinmodelError

# Tolerances. Each entry of a rotation matrix is O(1); every conversion here is a few tens of
# floating-point operations with rounding ~1.1e-16 each, so exact maths reproduces R to ~1e-15.
# 1e-12 leaves a wide margin while still catching any formula or convention error (those give
# O(1e-3) or larger).
ATOL = 1e-12
# Angle comparisons against a reference: atan2 is well-conditioned away from singularities.
ANGLE_ATOL = 1e-12

PI = math.pi
E = np.eye(3)  # rows are the coordinate axes x, y, z

hyp = settings(derandomize=True, max_examples=200, deadline=None)

# A uniformly distributed unit quaternion: normalise a 4-vector drawn inside the unit ball.
_quat4 = st.tuples(*[st.floats(-1.0, 1.0) for _ in range(4)]).filter(
    lambda q: 0.1 < float(np.linalg.norm(q)) <= 1.0
)
angles = st.floats(-PI, PI)


def pin_rot(q: tuple[float, float, float, float]) -> np.ndarray:
    """Rotation matrix of the quaternion q = (w, x, y, z), computed by Pinocchio."""
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return pin.Quaternion(w, x, y, z).matrix()


rotations = _quat4.map(pin_rot)


def seeded_rotations(n: int, seed: int) -> list[np.ndarray]:
    """n rotation matrices from a seeded generator, via Pinocchio's exp3."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        axis = rng.normal(size=3)
        out.append(pin.exp3(rng.uniform(0.0, PI) * axis / np.linalg.norm(axis)))
    return out


# ----------------------------------------------------------------------------------------------
# Elementary rotations, skew
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("fn", "axis"), [(sp.rot_x, 0), (sp.rot_y, 1), (sp.rot_z, 2)])
@pytest.mark.parametrize("angle", [-2.5, -0.3, 0.0, 0.7, PI])
def test_elementary_rotations_match_pinocchio_exp3(
    fn: Callable[[float], np.ndarray], axis: int, angle: float
) -> None:
    assert_close(fn(angle), pin.exp3(angle * E[axis]), ATOL, what=f"{fn.__name__}({angle})")


@hyp
@given(st.tuples(*[st.floats(-10, 10)] * 3), st.tuples(*[st.floats(-10, 10)] * 3))
def test_skew_is_cross_product(w: tuple[float, ...], v: tuple[float, ...]) -> None:
    S = sp.skew(w)
    # |w x v| <= 100 here; rounding of the products is ~1e-14 in absolute terms.
    assert_close(S @ np.array(v), np.cross(w, v), 1e-12, what="S(w) v")
    assert_close(S, -S.T, 0.0, what="S + S^T")
    assert_close(S, pin.skew(np.array(w)), 0.0, what="vs pin.skew")
    assert_close(sp.unskew(S), w, 0.0, what="unskew(skew(w))")


def test_unskew_rejects_non_skew_matrix() -> None:
    S = sp.skew([1.0, 2.0, 3.0])
    S[0, 0] = 1e-6
    with pytest.raises(InputError, match="skew-symmetric"):
        sp.unskew(S)
    # Within the tolerance the antisymmetric part is returned.
    S[0, 0] = 1e-12
    assert_close(sp.unskew(S), [1.0, 2.0, 3.0], 0.0, what="unskew within tol")


# ----------------------------------------------------------------------------------------------
# ZYZ Euler angles
# ----------------------------------------------------------------------------------------------


@hyp
@given(angles, angles, angles)
def test_zyz_matrix_matches_product_of_exp3(phi: float, theta: float, psi: float) -> None:
    expected = pin.exp3(phi * E[2]) @ pin.exp3(theta * E[1]) @ pin.exp3(psi * E[2])
    assert_close(sp.euler_zyz_to_rot(phi, theta, psi), expected, ATOL, what="Rz Ry Rz")


@hyp
@given(rotations)
def test_zyz_round_trip_both_branches(R: np.ndarray) -> None:
    phi1, theta1, psi1 = sp.rot_to_euler_zyz(R)
    phi2, theta2, psi2 = sp.rot_to_euler_zyz(R, branch=2)
    assert_close(sp.euler_zyz_to_rot(phi1, theta1, psi1), R, ATOL, what="branch 1")
    assert_close(sp.euler_zyz_to_rot(phi2, theta2, psi2), R, ATOL, what="branch 2")
    assert 0.0 <= theta1 <= PI
    if math.hypot(R[0, 2], R[1, 2]) <= sp.SINGULAR_TOL:
        assert theta2 in (0.0, PI)  # singular: same result on both branches, in (-pi, pi]
    else:
        assert -PI < theta2 < 0.0
        # The branches are related by (phi + pi, -theta, psi + pi) (book eqs. 2.19-2.20).
        assert_close(theta2, -theta1, ANGLE_ATOL, what="theta2 = -theta1")
        assert_close(math.cos(phi2 - phi1), -1.0, ATOL, what="phi2 = phi1 + pi")
        assert_close(math.cos(psi2 - psi1), -1.0, ATOL, what="psi2 = psi1 + pi")


@hyp
@given(angles, st.floats(1e-3, PI - 1e-3), angles)
def test_zyz_recovers_angles_in_book_range(phi: float, theta: float, psi: float) -> None:
    R = pin.exp3(phi * E[2]) @ pin.exp3(theta * E[1]) @ pin.exp3(psi * E[2])
    got = sp.rot_to_euler_zyz(R)
    # Angles compared on the circle; conditioning ~1/sin(theta) <= 1e3, so 1e-12 * 1e3.
    assert_close(np.cos(np.subtract(got, (phi, theta, psi))), 1.0, 1e-18, what="cos(dangle)")
    assert_close(np.sin(np.subtract(got, (phi, theta, psi))), 0.0, 1e-9, what="sin(dangle)")


@pytest.mark.parametrize("theta", [0.0, PI, -PI])
@pytest.mark.parametrize(("phi", "psi"), [(0.0, 0.0), (0.4, 1.1), (-2.0, 3.0), (PI, -PI)])
@pytest.mark.parametrize("branch", [1, 2])
def test_zyz_singular_convention(theta: float, phi: float, psi: float, branch: int) -> None:
    R = pin.exp3(phi * E[2]) @ pin.exp3(theta * E[1]) @ pin.exp3(psi * E[2])
    got = sp.rot_to_euler_zyz(R, branch=branch)
    assert np.isfinite(got).all()
    assert got[0] == 0.0
    assert got[1] == (0.0 if theta == 0.0 else PI)
    assert_close(sp.euler_zyz_to_rot(*got), R, ATOL, what="singular ZYZ reproduces R")


@pytest.mark.parametrize("theta", [1e-9, 1e-13, PI - 1e-9, PI - 1e-13, -1e-9])
@pytest.mark.parametrize("branch", [1, 2])
def test_zyz_near_singular_reproduces_R(theta: float, branch: int) -> None:
    R = pin.exp3(0.7 * E[2]) @ pin.exp3(theta * E[1]) @ pin.exp3(-1.9 * E[2])
    got = sp.rot_to_euler_zyz(R, branch=branch)
    assert np.isfinite(got).all()
    # Within SINGULAR_TOL of the singularity theta is snapped to 0 or pi: error <= ~1e-12.
    assert_close(sp.euler_zyz_to_rot(*got), R, ATOL, what=f"ZYZ at theta={theta}")


# ----------------------------------------------------------------------------------------------
# RPY angles (book order phi=yaw, theta=pitch, psi=roll)
# ----------------------------------------------------------------------------------------------


@hyp
@given(angles, angles, angles)
def test_rpy_matrix_matches_pinocchio(phi: float, theta: float, psi: float) -> None:
    expected = pin.exp3(phi * E[2]) @ pin.exp3(theta * E[1]) @ pin.exp3(psi * E[0])
    R = sp.rpy_to_rot(phi, theta, psi)
    assert_close(R, expected, ATOL, what="Rz Ry Rx")
    # Pinocchio takes (roll, pitch, yaw) = (psi, theta, phi).
    assert_close(R, pin.rpy.rpyToMatrix(psi, theta, phi), ATOL, what="vs rpyToMatrix")
    assert_close(
        R, pin.rpy.rpyToMatrix(sp.rpy_to_pinocchio(phi, theta, psi)), ATOL, what="converted"
    )


@hyp
@given(rotations)
def test_rpy_branch1_matches_pinocchio_matrix_to_rpy(R: np.ndarray) -> None:
    if math.hypot(R[0, 0], R[1, 0]) < 1e-6:
        return  # near the singularity the split of phi and psi is convention-dependent
    got = sp.rot_to_rpy(R)
    # matrixToRpy returns pitch in [-pi/2, pi/2], the book's eq. 2.23 branch.
    expected = sp.rpy_from_pinocchio(pin.rpy.matrixToRpy(R))
    assert_close(np.sin(np.subtract(got, expected)), 0.0, 1e-9, what="vs matrixToRpy")
    assert_close(np.cos(np.subtract(got, expected)), 1.0, 1e-12, what="vs matrixToRpy")


@hyp
@given(rotations)
def test_rpy_round_trip_both_branches(R: np.ndarray) -> None:
    phi1, theta1, psi1 = sp.rot_to_rpy(R)
    phi2, theta2, psi2 = sp.rot_to_rpy(R, branch=2)
    assert_close(sp.rpy_to_rot(phi1, theta1, psi1), R, ATOL, what="branch 1")
    assert_close(sp.rpy_to_rot(phi2, theta2, psi2), R, ATOL, what="branch 2")
    assert -PI / 2 <= theta1 <= PI / 2
    if math.hypot(R[0, 0], R[1, 0]) > sp.SINGULAR_TOL:
        assert abs(theta2) >= PI / 2
        # Branch 2 is (phi + pi, pi - theta, psi + pi) (book eq. 2.24).
        assert_close(math.cos(phi2 - phi1), -1.0, ATOL, what="phi2 = phi1 + pi")
        assert_close(math.cos(theta2 + theta1), -1.0, ATOL, what="theta2 = pi - theta1")
        assert_close(math.cos(psi2 - psi1), -1.0, ATOL, what="psi2 = psi1 + pi")


@pytest.mark.parametrize("theta", [PI / 2, -PI / 2])
@pytest.mark.parametrize(("phi", "psi"), [(0.0, 0.0), (0.4, 1.1), (-2.0, 3.0)])
@pytest.mark.parametrize("branch", [1, 2])
def test_rpy_singular_convention(theta: float, phi: float, psi: float, branch: int) -> None:
    R = pin.rpy.rpyToMatrix(psi, theta, phi)
    got = sp.rot_to_rpy(R, branch=branch)
    assert np.isfinite(got).all()
    assert got[0] == 0.0
    assert got[1] == theta
    assert_close(sp.rpy_to_rot(*got), R, ATOL, what="singular RPY reproduces R")


@pytest.mark.parametrize("delta", [1e-9, 1e-13, -1e-9, -1e-13])
@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("branch", [1, 2])
def test_rpy_near_singular_reproduces_R(delta: float, sign: float, branch: int) -> None:
    R = pin.rpy.rpyToMatrix(-0.8, sign * (PI / 2 + delta), 2.2)
    got = sp.rot_to_rpy(R, branch=branch)
    assert np.isfinite(got).all()
    assert_close(sp.rpy_to_rot(*got), R, ATOL, what=f"RPY near pi/2, delta={delta}")


def test_rpy_pinocchio_order_conversions_are_inverse() -> None:
    assert_close(sp.rpy_to_pinocchio(1.0, 2.0, 3.0), [3.0, 2.0, 1.0], 0.0, what="to pin")
    assert sp.rpy_from_pinocchio([3.0, 2.0, 1.0]) == (1.0, 2.0, 3.0)


# ----------------------------------------------------------------------------------------------
# Angle and axis
# ----------------------------------------------------------------------------------------------


@hyp
@given(st.floats(-2 * PI, 2 * PI), st.tuples(*[st.floats(-1, 1)] * 3))
def test_angle_axis_matches_exp3(theta: float, r: tuple[float, ...]) -> None:
    r_arr = np.asarray(r)
    if np.linalg.norm(r_arr) < 1e-3:
        return
    u = r_arr / np.linalg.norm(r_arr)
    assert_close(sp.angle_axis_to_rot(theta, r), pin.exp3(theta * u), ATOL, what="Rodrigues")


@hyp
@given(rotations)
def test_rot_to_angle_axis_matches_log3(R: np.ndarray) -> None:
    theta, r = sp.rot_to_angle_axis(R)
    assert 0.0 <= theta <= PI
    assert_close(np.linalg.norm(r), 1.0, ATOL, what="|r|")
    assert_close(sp.angle_axis_to_rot(theta, r), R, ATOL, what="round trip")
    if theta < PI - 1e-6:  # at pi the sign of the axis is a convention
        assert_close(theta * r, pin.log3(R), 1e-10, what="vs log3")


@pytest.mark.parametrize("theta", [0.0, 1e-9, 1e-15, 1.0, PI / 2, 2.0, PI - 1e-9, PI - 1e-13, PI])
@pytest.mark.parametrize("axis", [E[0], E[1], E[2], [1.0, -2.0, 0.5], [-0.3, -0.3, -0.9]])
def test_angle_axis_singular_and_near_singular(theta: float, axis: Any) -> None:
    u = np.asarray(axis) / np.linalg.norm(axis)
    R = pin.exp3(theta * u)
    got_theta, got_r = sp.rot_to_angle_axis(R)
    assert np.isfinite(got_theta)
    assert np.isfinite(got_r).all()
    assert_close(got_theta, theta, 1e-14, what="theta")
    assert_close(sp.angle_axis_to_rot(got_theta, got_r), R, ATOL, what="reproduces R")
    # Conventions apply where 2 sin(theta) <= 1e-14, rounding level of R - R^T.
    if theta <= 1e-15:
        assert_close(got_r, [0.0, 0.0, 1.0], 0.0, what="axis convention at theta = 0")
    elif theta == PI:
        # sign convention at pi: largest-magnitude component positive
        assert got_r[np.argmax(np.abs(got_r))] > 0.0
        assert_close(np.abs(got_r), np.abs(u), 1e-7, what="axis up to sign at pi")
    else:
        # Short of pi the axis is unique, its sign read from R - R^T even at pi - 1e-13.
        # Near 0 it has error ~eps/theta.
        assert_close(got_r, u, 1e-15 / max(theta, 1e-15) + 1e-14, what="axis")


def test_angle_axis_at_pi_is_deterministic() -> None:
    u = np.array([0.6, -0.8, 0.0])
    a = sp.rot_to_angle_axis(sp.angle_axis_to_rot(PI, u))
    b = sp.rot_to_angle_axis(sp.angle_axis_to_rot(PI, -u))
    assert_close(a[1], b[1], 1e-15, what="same axis for r and -r at pi")
    assert_close(a[1], -u, 1e-15, what="largest component (|-0.8|) positive")


# ----------------------------------------------------------------------------------------------
# Quaternions
# ----------------------------------------------------------------------------------------------


@hyp
@given(_quat4)
def test_quat_to_rot_matches_pinocchio(q: tuple[float, ...]) -> None:
    Q = np.asarray(q)
    w, x, y, z = Q / np.linalg.norm(Q)
    expected = pin.Quaternion(w, x, y, z).matrix()
    assert_close(sp.quat_to_rot(Q), expected, ATOL, what="quat_to_rot (normalises input)")
    xyzw = sp.quat_to_pinocchio(Q)
    assert_close(pin.Quaternion(xyzw).matrix(), expected, ATOL, what="quat_to_pinocchio")


@hyp
@given(rotations)
def test_rot_to_quat_matches_pinocchio_and_round_trips(R: np.ndarray) -> None:
    Q = sp.rot_to_quat(R)
    assert Q[0] >= 0.0
    assert_close(np.linalg.norm(Q), 1.0, ATOL, what="|Q|")
    assert_close(sp.quat_to_rot(Q), R, ATOL, what="round trip")
    ref = sp.quat_from_pinocchio(pin.Quaternion(R).coeffs())
    ref = ref if ref[0] >= 0 else -ref
    if ref[0] > 1e-9:  # at eta = 0, Q and -Q are both canonical
        assert_close(Q, ref, ATOL, what="vs pin.Quaternion(R)")


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("delta", [0.0, 1e-12, 1e-9, 1e-6, -1e-9])
def test_rot_to_quat_accurate_near_pi(axis: int, delta: float) -> None:
    theta = PI - delta
    u = E[axis] + 0.01 * E[(axis + 1) % 3]  # a bit off the coordinate axis
    u = u / np.linalg.norm(u)
    expected = np.array([math.cos(theta / 2), *(math.sin(theta / 2) * u)])
    expected = expected if expected[0] >= 0 else -expected
    Q = sp.rot_to_quat(pin.exp3(theta * u))
    # Shepperd: every component good to ~1e-16 absolute; the naive eq. 2.34 would give eta
    # (~delta/2) with absolute error ~1e-8 from sqrt of a rounded ~1e-16 argument.
    if abs(expected[0]) < 1e-15:  # eta at rounding level: Q and -Q are both canonical
        expected = expected if Q @ expected > 0 else -expected
    assert_close(Q, expected, 1e-15, what=f"quat near pi about axis {axis}")


@hyp
@given(_quat4, _quat4)
def test_quat_product_is_matrix_product(q1: tuple[float, ...], q2: tuple[float, ...]) -> None:
    Q = sp.quat_product(q1, q2)
    assert_close(np.linalg.norm(Q), 1.0, ATOL, what="|Q1 Q2|")
    assert_close(sp.quat_to_rot(Q), pin_rot(q1) @ pin_rot(q2), ATOL, what="R(Q1 Q2)")
    a = pin.Quaternion(sp.quat_to_pinocchio(q1))
    b = pin.Quaternion(sp.quat_to_pinocchio(q2))
    assert_close(sp.quat_to_pinocchio(Q), (a * b).coeffs(), ATOL, what="vs pin product")
    Qi = sp.quat_inverse(q1)
    assert_close(sp.quat_to_rot(Qi), pin_rot(q1).T, ATOL, what="R(Q^-1) = R^T")
    assert_close(sp.quat_product(q1, Qi), [1.0, 0.0, 0.0, 0.0], ATOL, what="Q Q^-1")


@hyp
@given(st.floats(0.0, PI), st.tuples(*[st.floats(-1, 1)] * 3))
def test_quat_angle_axis_round_trip(theta: float, r: tuple[float, ...]) -> None:
    if np.linalg.norm(r) < 1e-3:
        return
    u = np.asarray(r) / np.linalg.norm(r)
    Q = sp.angle_axis_to_quat(theta, r)
    assert_close(sp.quat_to_rot(Q), pin.exp3(theta * u), ATOL, what="R(angle_axis_to_quat)")
    got_theta, got_r = sp.quat_to_angle_axis(Q)
    assert_close(got_theta, theta, 1e-14, what="theta")
    if theta > 1e-6:  # the axis is ill-defined (error ~eps/theta) near 0
        assert_close(got_r, u, 1e-9, what="axis")


def test_quat_to_angle_axis_conventions() -> None:
    theta, r = sp.quat_to_angle_axis([1.0, 0.0, 0.0, 0.0])
    assert theta == 0.0
    assert_close(r, [0.0, 0.0, 1.0], 0.0, what="axis at theta = 0")
    # -Q is the same rotation: theta stays in [0, pi].
    theta, r = sp.quat_to_angle_axis(-sp.angle_axis_to_quat(0.5, [0.0, 1.0, 0.0]))
    assert_close(theta, 0.5, 1e-15, what="theta of -Q")
    assert_close(r, [0.0, 1.0, 0.0], 1e-15, what="axis of -Q")


def test_quat_pinocchio_order() -> None:
    Q = np.array([0.5, 0.5, -0.5, 0.5])
    assert_close(sp.quat_to_pinocchio(Q), [0.5, -0.5, 0.5, 0.5], 0.0, what="to xyzw")
    assert_close(sp.quat_from_pinocchio([0.5, -0.5, 0.5, 0.5]), Q, 0.0, what="from xyzw")
    q = pin.Quaternion(0.5, 0.5, -0.5, 0.5)  # Pinocchio's 4-scalar constructor is (w, x, y, z)
    assert_close(sp.quat_from_pinocchio(q.coeffs()), Q, 0.0, what="from coeffs()")


@pytest.mark.parametrize(
    "fn",
    [
        sp.quat_to_rot,
        sp.quat_inverse,
        sp.quat_to_angle_axis,
        sp.quat_to_pinocchio,
        sp.quat_from_pinocchio,
        lambda Q: sp.quat_product([1.0, 0.0, 0.0, 0.0], Q),
    ],
)
def test_zero_quaternion_rejected(fn: Callable[[Any], Any]) -> None:
    with pytest.raises(InputError, match="non-zero"):
        fn([0.0, 0.0, 0.0, 0.0])


# ----------------------------------------------------------------------------------------------
# Homogeneous transforms
# ----------------------------------------------------------------------------------------------


def random_transforms(n: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [sp.transform(R, rng.uniform(-2.0, 2.0, 3)) for R in seeded_rotations(n, seed)]


def test_transform_inverse_matches_linalg_inv() -> None:
    for T in random_transforms(20, seed=1):
        # |p| <= 3.5 m: inv() via LU has ~1e-15 relative rounding, 1e-12 is ample.
        assert_close(sp.transform_inverse(T), np.linalg.inv(T), ATOL, what="inverse")
        assert_close(sp.compose(T, sp.transform_inverse(T)), np.eye(4), ATOL, what="T T^-1")


def test_compose_matches_pinocchio_se3_product() -> None:
    Ts = random_transforms(4, seed=2)
    expected = reduce(lambda a, b: a * b, [pin.SE3(T[:3, :3], T[:3, 3]) for T in Ts])
    assert_close(sp.compose(*Ts), expected.homogeneous, ATOL, what="compose")
    assert_close(sp.compose(), np.eye(4), 0.0, what="empty compose")
    assert_close(sp.compose(Ts[0]), Ts[0], 0.0, what="single compose")


def test_apply_point_and_batch() -> None:
    T = random_transforms(1, seed=3)[0]
    rng = np.random.default_rng(4)
    P = rng.uniform(-1.0, 1.0, (7, 3))
    homogeneous = (T @ np.hstack([P, np.ones((7, 1))]).T).T[:, :3]
    assert_close(sp.apply(T, P), homogeneous, ATOL, what="batch")
    assert sp.apply(T, P[0]).shape == (3,)
    assert_close(sp.apply(T, P[0]), homogeneous[0], ATOL, what="single point")
    assert sp.apply(T, np.empty((0, 3))).shape == (0, 3)
    with pytest.raises(InputError, match=r"\(N, 3\)"):
        sp.apply(T, np.zeros((3, 4)))


@hyp
@given(st.tuples(*[st.floats(-5, 5)] * 3), angles, st.floats(-1.5, 1.5), angles)
def test_xyz_rpy_round_trip_and_pinocchio(
    xyz: tuple[float, ...], phi: float, theta: float, psi: float
) -> None:
    T = sp.transform_from_xyz_rpy(xyz, (phi, theta, psi))
    expected = pin.SE3(pin.rpy.rpyToMatrix(psi, theta, phi), np.asarray(xyz)).homogeneous
    assert_close(T, expected, ATOL, what="transform_from_xyz_rpy")
    got_xyz, got_rpy = sp.transform_to_xyz_rpy(T)
    assert_close(got_xyz, xyz, 0.0, what="xyz")
    # theta in (-1.5, 1.5) stays ~0.07 rad off the singularity: angles conditioned ~1/cos.
    assert_close(got_rpy, (phi, theta, psi), 1e-11, what="rpy")


def test_is_rotation() -> None:
    R = seeded_rotations(1, seed=5)[0]
    assert sp.is_rotation(R)
    assert not sp.is_rotation(-R)  # det = -1
    assert not sp.is_rotation(1.001 * R)
    assert not sp.is_rotation(np.eye(4))
    assert not sp.is_rotation([[np.nan] * 3] * 3)
    assert not sp.is_rotation("not a matrix")


# ----------------------------------------------------------------------------------------------
# Input validation
# ----------------------------------------------------------------------------------------------

_TAKES_R: list[Callable[[Any], Any]] = [
    sp.rot_to_euler_zyz,
    sp.rot_to_rpy,
    sp.rot_to_angle_axis,
    sp.rot_to_quat,
]
_TAKES_T: list[Callable[[Any], Any]] = [
    sp.transform_inverse,
    sp.transform_to_xyz_rpy,
    sp.compose,
    lambda T: sp.apply(T, [0.0, 0.0, 0.0]),
]


@pytest.mark.parametrize("fn", _TAKES_R)
def test_rotation_functions_reject_bad_input(fn: Callable[[Any], Any]) -> None:
    with pytest.raises(InputError, match=r"expected shape \(3, 3\), got shape \(4, 4\)"):
        fn(np.eye(4))
    with pytest.raises(InputError, match=r"expected shape \(3, 3\), got shape \(3,\)"):
        fn(np.ones(3))
    bad = np.eye(3)
    bad[1, 2] = np.nan
    with pytest.raises(InputError, match=r"finite.*index \(1, 2\)"):
        fn(bad)
    bad[1, 2] = np.inf
    with pytest.raises(InputError, match="finite"):
        fn(bad)
    with pytest.raises(InputError, match="numeric"):
        fn([["a", "b", "c"]] * 3)


@pytest.mark.parametrize("fn", _TAKES_T)
def test_transform_functions_reject_bad_input(fn: Callable[[Any], Any]) -> None:
    with pytest.raises(InputError, match=r"expected shape \(4, 4\), got shape \(3, 3\)"):
        fn(np.eye(3))
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(InputError, match="finite"):
        fn(bad)


def test_other_bad_inputs() -> None:
    with pytest.raises(InputError, match="branch"):
        sp.rot_to_rpy(np.eye(3), branch=3)
    with pytest.raises(InputError, match="branch"):
        sp.rot_to_euler_zyz(np.eye(3), branch=0)
    with pytest.raises(InputError, match="non-zero rotation axis"):
        sp.angle_axis_to_rot(0.3, [0.0, 0.0, 0.0])
    with pytest.raises(InputError, match=r"expected shape \(3,\)"):
        sp.angle_axis_to_quat(0.3, [1.0, 0.0])
    with pytest.raises(InputError, match=r"expected shape \(4,\)"):
        sp.quat_to_rot([1.0, 0.0, 0.0])
    with pytest.raises(InputError, match="finite"):
        sp.quat_product([1.0, 0.0, 0.0, 0.0], [np.nan, 0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="rpy"):
        sp.transform_from_xyz_rpy([0.0, 0.0, 0.0], [0.0, 0.0])
    with pytest.raises(InputError, match="S"):
        sp.unskew(np.eye(2))


def test_input_error_is_value_error_and_pinmodel_error() -> None:
    with pytest.raises(ValueError, match="shape"):
        sp.rot_to_quat(np.eye(2))
    with pytest.raises(PinmodelError):
        sp.rot_to_quat(np.eye(2))


def test_public_names_exported() -> None:
    for name in sp.__all__:
        assert hasattr(sp, name), name
    public = {n for n, v in vars(sp).items() if callable(v) and not n.startswith("_")}
    public -= {"ArrayLike", "NDArray", "FloatArray", "InputError", "annotations"}
    public = {n for n in public if getattr(sp, n).__module__ == sp.__name__}
    public = {n for n in public if "__mutmut_" not in n}  # mutmut's copies of each function
    assert public <= set(sp.__all__), public - set(sp.__all__)
