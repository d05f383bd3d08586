"""pinmodel.reference paths the other tests leave open (mutation testing of the reference).

Every expected value is computed independently of the reference: DH matrices and Jacobians of
the two-link planar arm written out from the book (Siciliano et al. 2009, eqs. 2.52, 3.35,
3.64), Pinocchio (through :class:`pinmodel.Robot`) for URDF chains with locked joints, point
masses by hand, and whole error messages (a message is the reference's output too).
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.dh import DHTable, load_dh
from pinmodel.errors import InputError, ModelError, NotFoundError, SingularityError, URDFError
from pinmodel.inertia import MassProperties
from pinmodel.reference import ReferenceChain, kinematics
from pinmodel.reference.chain import Chain, ChainJoint, DHGeometry, LinkInertia, URDFGeometry
from pinmodel.reference.dynamics import jacobian_at_ee
from pinmodel.robot import Robot
from pinmodel.urdf.validate import urdf_document

KIN_TOL = 1e-12
A1 = A2 = 1.0  # robots/two_link_planar.toml


def _message(error: type[Exception], fn, *args, **kwargs) -> str:
    """The message of the ``error`` that fn(*args, **kwargs) raises."""
    with pytest.raises(error) as info:
        fn(*args, **kwargs)
    assert type(info.value) is error, f"{type(info.value).__name__}: {info.value}"
    return str(info.value)


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _dh_standard(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Book eq. 2.52, written out."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _revolute(name: str = "j") -> ChainJoint:
    return ChainJoint(name, DHGeometry(False, 1.0, 0.0, 0.0, 0.0, 0.0, "revolute"))


@pytest.fixture(scope="module")
def planar() -> ReferenceChain:
    return ReferenceChain.from_dh(load_dh("two_link_planar"))


# ----------------------------------------------------------------------------------------------
# chain: validation of vectors, transforms, axes, inertias, joints
# ----------------------------------------------------------------------------------------------


def test_vectors_are_float64_read_only_and_any_shape_of_three_numbers():
    link = LinkInertia(Fraction(5, 2), [[Fraction(1, 10), 0.2, 0.3]])  # (1, 3), exact rationals
    assert type(link.mass) is float
    assert link.mass == 2.5
    assert isinstance(link.com, np.ndarray)
    assert link.com.dtype == np.float64
    assert link.com.shape == (3,)
    assert_close(link.com, [0.1, 0.2, 0.3], 0.0)
    assert not link.com.flags.writeable
    chain = Chain((_revolute(),), gravity=[Fraction(0), 0, Fraction(-981, 100)])
    assert isinstance(chain.gravity, np.ndarray)
    assert chain.gravity.dtype == np.float64
    assert_close(chain.gravity, [0.0, 0.0, -9.81], 0.0)
    assert not chain.gravity.flags.writeable
    assert isinstance(chain.joints, tuple)
    from_list = Chain([_revolute("a"), _revolute("b")])
    assert isinstance(from_list.joints, tuple)
    assert [joint.name for joint in from_list.joints] == ["a", "b"]


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        ({"com": [0.1, 0.2]}, "centre of mass must be 3 finite numbers, got [0.1, 0.2]"),
        (
            {"com": [0.0, math.nan, 0.0]},
            "centre of mass must be 3 finite numbers, got [0.0, nan, 0.0]",
        ),
        ({"mass": -1}, "link mass must be finite and >= 0 kg, got -1"),
        ({"mass": math.inf}, "link mass must be finite and >= 0 kg, got inf"),
        (
            {"inertia": [[1.0, 0.0], [0.0, 1.0]]},
            "link inertia must be a finite 3x3 matrix, got [[1.0, 0.0], [0.0, 1.0]]",
        ),
        (
            {"inertia": [[1.0, 0.0, 0.0], [0.0, math.nan, 0.0], [0.0, 0.0, 1.0]]},
            "link inertia must be a finite 3x3 matrix, got "
            "[[1.0, 0.0, 0.0], [0.0, nan, 0.0], [0.0, 0.0, 1.0]]",
        ),
        (
            # small tensors: the symmetry tolerance is relative (1e-9 of the largest entry)
            {"inertia": [[1e-6, 1e-12, 0.0], [0.0, 1e-6, 0.0], [0.0, 0.0, 1e-6]]},
            "link inertia is not symmetric: [[1e-06, 1e-12, 0.0], [0.0, 1e-06, 0.0], "
            "[0.0, 0.0, 1e-06]]",
        ),
        (
            {"inertia": [[1.0, 1e-3, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]},
            "link inertia is not symmetric: [[1.0, 0.001, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]",
        ),
    ],
)
def test_link_inertia_refusals(kwargs, expected):
    assert _message(ModelError, LinkInertia, **kwargs) == expected


def test_link_inertia_symmetry_tolerance_boundary_and_storage():
    """|I - I^T| = 1e-9 max|I| exactly is accepted (the test is strict) and symmetrised."""
    raw = [[1.0, 1e-9, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    link = LinkInertia(1.0, inertia=raw)
    assert isinstance(link.inertia, np.ndarray)
    assert link.inertia[0, 1] == link.inertia[1, 0] == 0.5e-9
    assert not link.inertia.flags.writeable
    exact = LinkInertia(1.0, inertia=[[Fraction(1, 2), 0, 0], [0, Fraction(1, 4), 0], [0, 0, 1]])
    assert exact.inertia.dtype == np.float64
    assert_close(exact.inertia, np.diag([0.5, 0.25, 1.0]), 0.0)
    assert_close(LinkInertia().inertia, np.zeros((3, 3)), 0.0)  # zero tensor: no division


def test_chain_joint_and_chain_refusals():
    geometry = DHGeometry(False, 1.0, 0.0, 0.0, 0.0, 0.0, "revolute")
    assert (
        _message(ModelError, ChainJoint, "j", geometry, armature=-1)
        == "joint 'j': armature must be finite and >= 0, got -1.0"
    )
    assert (
        _message(ModelError, ChainJoint, "j", geometry, viscous=math.nan)
        == "joint 'j': viscous must be finite and >= 0, got nan"
    )
    assert (
        _message(ModelError, Chain, ()) == "robot 'robot': a chain needs at least one moving joint"
    )
    joints = (_revolute(),)
    assert (
        _message(ModelError, Chain, joints, gravity=[0.0, 0.0])
        == "gravity must be 3 finite numbers, got [0.0, 0.0]"
    )
    assert (
        _message(ModelError, Chain, joints, gravity=[0.0, math.inf, 0.0])
        == "gravity must be 3 finite numbers, got [0.0, inf, 0.0]"
    )


def _T(R: np.ndarray, last_row: tuple = (0.0, 0.0, 0.0, 1.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = [0.1, -0.2, 0.3]
    T[3] = last_row
    return T


@pytest.mark.parametrize("which", ["T_base", "T_tool"])
def test_transform_refusals(which):
    what = {"T_base": "base transform T_b^0", "T_tool": "tool transform T_n^e"}[which]
    joints = (_revolute(),)
    bad_shape = np.eye(4)[:3]
    bad_nan = np.eye(4)
    bad_nan[0, 0] = math.nan
    cases = [
        (bad_shape, f"{what} must be a finite 4x4 homogeneous transform"),
        (bad_nan, f"{what} must be a finite 4x4 homogeneous transform"),
        (_T(np.diag([1.0, 1.0, 1.001])), f"{what}: rotation part is not a rotation matrix"),
        (_T(np.diag([1.0, 1.0, -1.0])), f"{what}: rotation part is not a rotation matrix"),
        (_T(np.eye(3), (0.0, 0.0, 0.0, 1.5)), f"{what}: last row must be [0, 0, 0, 1]"),
        (_T(np.eye(3), (0.0, 1e-12, 0.0, 1.0)), f"{what}: last row must be [0, 0, 0, 1]"),
    ]
    for T, expected in cases:
        assert _message(ModelError, Chain, joints, **{which: T}) == expected


def test_transforms_are_float64_read_only_and_the_tolerance_is_strict():
    # R^T R - I has the single entry 1e-9 exactly (1 * 1e-9 + 0 + 0): accepted
    R = np.array([[1.0, 1e-9, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    assert np.abs(R.T @ R - np.eye(3)).max() == 1e-9
    exact = [[Fraction(1), 0, 0, Fraction(1, 10)], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    chain = Chain((_revolute(),), T_base=_T(R).tolist(), T_tool=exact)
    for T in (chain.T_base, chain.T_tool):
        assert isinstance(T, np.ndarray)
        assert T.dtype == np.float64
        assert not T.flags.writeable
    assert_close(chain.T_base, _T(R), 0.0)
    assert chain.T_tool[0, 3] == 0.1


def test_urdf_geometry_validation_and_storage():
    origin = np.eye(4)
    origin[:3, 3] = [0.1, 0.2, 0.3]
    geometry = URDFGeometry(origin.tolist(), [[0.0, 0.0, 2.0]], "revolute")  # axis (1, 3)
    assert isinstance(geometry.origin, np.ndarray)
    assert not geometry.origin.flags.writeable
    assert_close(geometry.origin, origin, 0.0)
    assert_close(geometry.local_axis, [0.0, 0.0, 1.0], 0.0)
    assert not geometry.local_axis.flags.writeable
    exact = URDFGeometry(np.eye(4), [Fraction(0), Fraction(3, 5), Fraction(4, 5)], "prismatic")
    assert exact.local_axis.dtype == np.float64
    assert_close(exact.local_axis, [0.0, 0.6, 0.8], 1e-16)
    for axis, expected in [
        ([0.0, 1.0], "joint axis must be 3 finite numbers, got [0.0, 1.0]"),
        ([math.nan, 0.0, 1.0], "joint axis must be 3 finite numbers, got [nan, 0.0, 1.0]"),
        ([0.0, 0.0, 0.0], "joint axis must be non-zero"),
    ]:
        assert _message(ModelError, URDFGeometry, np.eye(4), axis, "revolute") == expected
    bad = np.eye(4)[:3]
    assert (
        _message(ModelError, URDFGeometry, bad, [0.0, 0.0, 1.0], "revolute")
        == "joint origin must be a finite 4x4 homogeneous transform"
    )


def test_urdf_geometry_A_of_integer_and_float32_joint_values():
    """A(q) = origin [[Rz(q), 0], [0, 1]] for an int q too (not rounded to integers)."""
    origin = np.eye(4)
    origin[:3, 3] = [0.1, 0.2, 0.3]
    revolute = URDFGeometry(origin, [0.0, 0.0, 1.0], "revolute")
    expected = origin.copy()
    expected[:3, :3] = _rz(1.0)
    assert_close(revolute.A(1), expected, 1e-15, what="A(1)")
    angle = np.float32(0.3)
    expected[:3, :3] = _rz(float(angle))
    assert_close(revolute.A(angle), expected, 1e-7, what="A(float32)")


def test_dh_geometry_A_is_float64_for_float32_joint_values():
    geometry = DHGeometry(False, 0.7, 0.4, 0.1, 0.0, 0.0, "revolute")
    q = np.float32(0.5)
    A = geometry.A(q)
    assert A.dtype == np.float64
    assert A[2, 3] == 0.1  # d kept exactly, not rounded to float32
    assert_close(A, _dh_standard(0.7, 0.4, 0.1, float(q)), 1e-7)


# ----------------------------------------------------------------------------------------------
# from_dh: names, kinds
# ----------------------------------------------------------------------------------------------


def test_from_dh_keeps_names_and_joint_kinds():
    rows = [
        {"a": 0.5, "joint_name": "shoulder", "inertial": MassProperties(1.0)},
        {"a": 0.2, "joint_type": "prismatic", "joint_name": "slide"},
    ]
    table = DHTable.from_rows(rows, name="slider_arm", ee="flange")
    ref = ReferenceChain.from_dh(table)
    assert ref.name == "slider_arm"
    assert ref.ee == "flange"
    assert ref.joint_names == ["shoulder", "slide"]
    assert [joint.kind for joint in ref.chain.joints] == ["revolute", "prismatic"]
    assert repr(ref) == "ReferenceChain('slider_arm', n=2, ee='flange')"
    # T_b^e(q) = A_1(q1) A_2(q2): theta_2 = 0, d_2 = q2 (book eq. 2.52)
    q = np.array([0.4, 0.3])
    expected = _dh_standard(0.5, 0.0, 0.0, 0.4) @ _dh_standard(0.2, 0.0, 0.3, 0.0)
    assert_close(ref.fk(q), expected, KIN_TOL)


# ----------------------------------------------------------------------------------------------
# kinematics: frames, Jacobians, Euler rates
# ----------------------------------------------------------------------------------------------


def test_frames_of_an_integer_configuration(planar):
    """T_b^1, T_b^2 of q = (1, 0) as ints: the DH product of eq. 2.52, not rounded."""
    T = kinematics.frames(planar.chain, np.array([1, 0]))
    A_1 = _dh_standard(A1, 0.0, 0.0, 1.0)
    assert_close(T[0], np.eye(4), 0.0)
    assert_close(T[1], A_1, KIN_TOL)
    assert_close(T[2], A_1 @ _dh_standard(A2, 0.0, 0.0, 0.0), KIN_TOL)


def _J_planar(q: np.ndarray) -> np.ndarray:
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s12, c12 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    return np.array(
        [
            [-A1 * s1 - A2 * s12, -A2 * s12],
            [A1 * c1 + A2 * c12, A2 * c12],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [1.0, 1.0],
        ]
    )


def test_jacobian_accepts_complex_joint_variables(planar):
    """Complex step of J (book eq. 3.35): Im J(q + i h e_1) / h = dJ/dq_1, written out."""
    q = np.array([0.4, -1.1])
    h = 1e-30
    T_e, J = jacobian_at_ee(planar.chain, q + 1j * h * np.array([1.0, 0.0]))
    assert_close(J.real, _J_planar(q), KIN_TOL, what="Re J")
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s12, c12 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    dJ = np.zeros((6, 2))
    dJ[0] = [-A1 * c1 - A2 * c12, -A2 * c12]
    dJ[1] = [-A1 * s1 - A2 * s12, -A2 * s12]
    assert_close(J.imag / h, dJ, KIN_TOL, what="dJ/dq_1")
    assert_close(T_e.imag[:2, 3] / h, _J_planar(q)[:2, 0], KIN_TOL, what="dp_e/dq_1")


def test_joint_axes_of_the_planar_arm(planar):
    """z_0 = z_1 = (0, 0, 1); p_0 = 0, p_1 = (a1 c1, a1 s1, 0)."""
    q = np.array([0.7, -0.3])
    z, p = planar.joint_axes(q)
    assert_close(z, [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]], KIN_TOL, what="z")
    assert_close(p, [[0.0, 0.0, 0.0], [A1 * math.cos(0.7), A1 * math.sin(0.7), 0.0]], KIN_TOL)
    Z, P = planar.joint_axes(np.array([q, q]))
    assert_close(Z[1], z, KIN_TOL)
    assert_close(P[1], p, KIN_TOL)


def test_bad_representation_messages(planar):
    expected = "rep must be 'zyz' or 'rpy', got 'xyz'"
    assert _message(InputError, planar.J_A, [0.1, 0.2], "xyz") == expected
    assert _message(InputError, kinematics.euler_angles, np.eye(3), "xyz") == expected
    assert _message(InputError, kinematics.rate_transform, np.zeros(3), "xyz") == expected


def test_zyz_rate_transform_at_the_singularity_tolerance():
    """|sin theta| equal to the tolerance is regular (the test is strict): eq. 3.64."""
    theta = 1.0000000000001666e-06
    assert math.sin(theta) == kinematics.EULER_SINGULAR_TOL
    phi = 0.3
    T = kinematics.rate_transform(np.array([phi, theta, 0.2]), "zyz")
    cf, sf, st, ct = math.cos(phi), math.sin(phi), math.sin(theta), math.cos(theta)
    assert_close(T, [[0.0, -sf, cf * st], [0.0, cf, sf * st], [1.0, 0.0, ct]], 0.0)
    below = math.nextafter(theta, 0.0)
    with pytest.raises(SingularityError, match="ZYZ"):
        kinematics.rate_transform(np.array([phi, below, 0.2]), "zyz")


def test_rpy_rate_transform_at_the_singularity_tolerance(monkeypatch):
    """No double theta has |cos theta| = 1e-6 exactly: move the tolerance onto cos(1.5)."""
    theta, phi = 1.5, -0.4
    ct = math.cos(theta)
    monkeypatch.setattr(kinematics, "EULER_SINGULAR_TOL", ct)
    T = kinematics.rate_transform(np.array([phi, theta, 0.0]), "rpy")
    cf, sf, st = math.cos(phi), math.sin(phi), math.sin(theta)
    assert_close(T, [[0.0, -sf, cf * ct], [0.0, cf, sf * ct], [1.0, 0.0, -st]], 0.0)
    monkeypatch.setattr(kinematics, "EULER_SINGULAR_TOL", math.nextafter(ct, 1.0))
    with pytest.raises(SingularityError, match="RPY"):
        kinematics.rate_transform(np.array([phi, theta, 0.0]), "rpy")


# ----------------------------------------------------------------------------------------------
# model: input handling
# ----------------------------------------------------------------------------------------------


def test_inputs_skip_absent_arrays_wherever_they_come(planar):
    """The validator's contract: None entries stay None, in any position."""
    Q = np.zeros((3, 2))
    batch, values = planar._inputs(h_e=None, q=Q)
    assert batch is True
    assert values[0] is None
    assert_close(values[1], Q, 0.0)


# ----------------------------------------------------------------------------------------------
# from_urdf: against Pinocchio (locked joints, a mimic finger, rotated frames, prismatic)
# ----------------------------------------------------------------------------------------------

LOCKED_ARM = """<?xml version="1.0"?>
<robot name="locked_arm">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="0.1 -0.05 0.2" rpy="0.2 -0.1 0.4"/>
  </joint>
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.15" rpy="0.1 0.2 -0.3"/>
    <axis xyz="0 0 2"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.05 0.02 0.1" rpy="0.4 -0.3 1.1"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0.002" ixz="-0.001" iyy="0.04" iyz="0.003" izz="0.05"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="l1"/><child link="l1s"/>
    <origin xyz="0.2 0 0.05" rpy="0 0.3 0"/>
    <axis xyz="0 3 0"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <link name="l1s">
    <inertial>
      <origin xyz="0.02 0.01 0" rpy="0.2 0.1 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.005" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="j2" type="continuous">
    <parent link="l1s"/><child link="l2"/>
    <origin xyz="0.3 0 0.1" rpy="-1.2 0.1 0.0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.15 0.0 0.0" rpy="0 0.5 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="finger" type="revolute">
    <parent link="l2"/><child link="finger_link"/>
    <origin xyz="0.1 0.05 0.02" rpy="0.7 0 -0.4"/>
    <axis xyz="0 2 2"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
    <mimic joint="j2" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_link">
    <inertial>
      <origin xyz="0.06 0 0.01" rpy="0 0 0.3"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.05 0 0" rpy="0.3 0 0.2"/>
    <axis xyz="1 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="1"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="flange" type="fixed">
    <parent link="l3"/><child link="tool"/>
    <origin xyz="0 0 0.12" rpy="0.1 -0.4 1.3"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0.01 0.02" rpy="0 0.2 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <pinmodel version="1">
    <gravity xyz="0.5 -1.0 -9.7"/>
    <end_effector frame="tool"/>
  </pinmodel>
</robot>
"""


@pytest.mark.parametrize(
    "locked",
    [
        {"slide": 0.12, "finger": 0.7},  # prismatic along a scaled y axis; (0, 2, 2) axis
        {"slide": -0.3, "finger": -1.9},
    ],
)
def test_locked_joints_against_pinocchio(locked, rng):
    """Locked joints (one on the path, prismatic; a mimic finger off it) held at non-zero
    values, as Pinocchio's buildReducedModel holds them: fk, J, B, g and C agree."""
    ref = ReferenceChain.from_urdf(urdf_document(LOCKED_ARM, "locked_arm.urdf"), locked=locked)
    robot = Robot.from_urdf_string(LOCKED_ARM, locked=locked)
    assert ref.joint_names == ["j1", "j2", "j3"]
    assert ref.name == "locked_arm"
    for _ in range(3):
        q = rng.uniform(-1.0, 1.0, 3)
        qd = rng.normal(size=3)
        assert_close(ref.fk(q), robot.fk(q), KIN_TOL, what="fk")
        assert_close(ref.J(q), robot.J(q), KIN_TOL, what="J")
        assert_close(ref.B(q), robot.B(q), 1e-12, what="B")
        assert_close(ref.g(q), robot.g(q), 1e-11, what="g")
        assert_close(ref.C(q, qd), robot.C(q, qd), 1e-12, what="C")


# ----------------------------------------------------------------------------------------------
# from_urdf: small URDFs, by hand
# ----------------------------------------------------------------------------------------------

_LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def _joint(
    name: str, parent: str, child: str, kind: str = "revolute", inner: str = '<axis xyz="0 0 1"/>'
) -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f"{inner}{_LIMIT}</joint>"
    )


def _links(*names: str) -> str:
    return "".join(f'<link name="{n}"/>' for n in names)


def _text(body: str) -> str:
    return f'<?xml version="1.0"?>\n<robot name="r">{body}</robot>'


def _load(body: str, **kwargs) -> ReferenceChain:
    return ReferenceChain.from_urdf(urdf_document(_text(body), "m.urdf"), **kwargs)


TWO_JOINTS = _links("base", "a", "b") + _joint("j1", "base", "a") + _joint("j2", "a", "b")


def test_point_mass_without_inertia_element():
    """<inertial> with a mass and no <inertia>: a point mass m at r = 0.5 m on a y axis:
    B = m r^2, p = (r c, 0, -r s), U = m g0 p_z, g = dU/dq = -m g0 r c (book eq. 7.39)."""
    link = '<link name="a"><inertial><origin xyz="0.5 0 0"/><mass value="2"/></inertial></link>'
    ref = _load(
        '<link name="base"/>' + link + _joint("j1", "base", "a", inner='<axis xyz="0 1 0"/>'),
        ee="a",
    )
    q = np.array([0.6])
    assert_close(ref.B(q), [[2.0 * 0.25]], 1e-15, what="B")
    assert_close(ref.g(q), [-2.0 * 9.81 * 0.5 * math.cos(0.6)], 1e-13, what="g")


def test_inertia_without_mass_element():
    """<inertial> with an <inertia> and no <mass>: massless, B = I_yy about the y axis, g = 0."""
    link = (
        '<link name="a"><inertial><origin xyz="0.5 0 0"/>'
        '<inertia ixx="1" iyy="2" izz="3" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )
    ref = _load(
        '<link name="base"/>' + link + _joint("j1", "base", "a", inner='<axis xyz="0 1 0"/>'),
        ee="a",
    )
    q = np.array([0.6])
    assert_close(ref.B(q), [[2.0]], 1e-15, what="B")
    assert_close(ref.g(q), [0.0], 0.0, what="g")


def test_fixed_joint_with_a_mimic_element_is_folded():
    """A <mimic> on a fixed joint moves nothing: T_b^e = Rz(q) Tx(0.2)."""
    fixed = (
        '<joint name="fx" type="fixed"><parent link="a"/><child link="b"/>'
        '<origin xyz="0.2 0 0"/><mimic joint="j1"/></joint>'
    )
    ref = _load(_links("base", "a", "b") + _joint("j1", "base", "a") + fixed, ee="b")
    assert ref.n == 1
    expected = np.eye(4)
    expected[:3, :3] = _rz(0.8)
    expected[:3, 3] = [0.2 * math.cos(0.8), 0.2 * math.sin(0.8), 0.0]
    assert_close(ref.fk([0.8]), expected, KIN_TOL)


def test_extension_zero_armature_and_zero_friction_side():
    ext = (
        '<pinmodel><motor joint="j1" armature="0"/><motor joint="j2" armature="0.5"/>'
        '<friction joint="j1" coulomb_positive="0" coulomb_negative="0.4"/></pinmodel>'
    )
    ref = _load(TWO_JOINTS + ext, ee="b")
    assert_close(ref.armature, [0.0, 0.5], 0.0)
    assert_close(ref.F_s_pos, np.diag([0.0, 0.0]), 0.0)
    assert_close(ref.F_s_neg, np.diag([0.4, 0.0]), 0.0)
    assert_close(ref.friction([-2.0, 0.0]), [-0.4, 0.0], 0.0)
    assert_close(ref.friction([2.0, 0.0]), [0.0, 0.0], 0.0)


_WHERE = "m.urdf: <pinmodel>"


@pytest.mark.parametrize(
    ("ext", "expected"),
    [
        ('<gravity xyz="0 0 abc"/>', f"{_WHERE}: <gravity xyz> must be 3 finite numbers [m/s^2]"),
        ('<gravity xyz="0 0"/>', f"{_WHERE}: <gravity xyz> must be 3 finite numbers [m/s^2]"),
        ('<motor armature="1"/>', f"{_WHERE}: <motor> without a joint attribute"),
        (
            '<motor joint="j1" armature="nan"/>',
            f"{_WHERE}: <motor armature=...> must be a finite number, got 'nan'",
        ),
        (
            '<motor joint="j1" gear_ratio="abc" rotor_inertia="1"/>',
            f"{_WHERE}: <motor gear_ratio=...> must be a finite number, got 'abc'",
        ),
        (
            '<motor joint="j1" gear_ratio="2"/>',
            f"{_WHERE}: <motor rotor_inertia=...> must be a finite number, got None",
        ),
        (
            '<motor joint="j1" armature="-1"/>',
            f"{_WHERE}: motor of joint 'j1': armature -1.0 < 0",
        ),
        (
            '<friction coulomb_positive="1" coulomb_negative="1"/>',
            f"{_WHERE}: <friction> without a joint attribute",
        ),
        (
            '<friction joint="j1" coulomb_positive="x" coulomb_negative="1"/>',
            f"{_WHERE}: <friction coulomb_positive=...> must be a finite number, got 'x'",
        ),
        (
            '<friction joint="j1" coulomb_positive="1"/>',
            f"{_WHERE}: <friction coulomb_negative=...> must be a finite number, got None",
        ),
        (
            '<friction joint="j1" coulomb_positive="0.5" coulomb_negative="-1"/>',
            f"{_WHERE}: friction of joint 'j1': (0.5, -1.0) has a value < 0",
        ),
        (
            '<motor joint="fx" armature="1"/>',
            "m.urdf: <pinmodel><motor> for unknown or fixed joints ['fx']",
        ),
    ],
)
def test_extension_refusals(ext, expected):
    fixed = '<joint name="fx" type="fixed"><parent link="b"/><child link="c"/></joint>'
    body = TWO_JOINTS + '<link name="c"/>' + fixed + f"<pinmodel>{ext}</pinmodel>"
    assert _message(URDFError, _load, body, ee="c") == expected


def _serial_message(body: str, ee: str) -> str:
    return _message(ModelError, _load, body, ee=ee)


def test_not_serial_messages_one_and_two_joints_off_the_path():
    one = _links("base", "a", "b") + _joint("ja", "base", "a") + _joint("jb", "base", "b")
    assert _serial_message(one, "a") == (
        "m.urdf: not a serial chain: moving joint 'jb' is not on the path from the root link "
        "'base' to the end effector 'a': hold it with locked={'jb': 0.0}"
    )
    two = one + '<link name="c"/>' + _joint("jc", "base", "c")
    assert _serial_message(two, "a") == (
        "m.urdf: not a serial chain: moving joints 'jb', 'jc' are not on the path from the root "
        "link 'base' to the end effector 'a': hold them with locked={'jb': 0.0, 'jc': 0.0}"
    )
    three = two + '<link name="d"/>' + _joint("jd", "base", "d")
    assert _serial_message(three, "a").startswith(
        "m.urdf: not a serial chain: moving joints 'jb', 'jc', 'jd' are not on the path"
    )
    # held as the message says, the tree is a one-joint chain
    assert _load(two, ee="a", locked={"jb": 0.0, "jc": 0.0}).joint_names == ["ja"]


def test_structure_refusals():
    two_parents = _links("base", "a") + _joint("j1", "base", "a") + _joint("j2", "base", "a")
    assert _message(ModelError, _load, two_parents, ee="a") == (
        "m.urdf: a link has two parent joints (not a tree)"
    )
    two_roots = _links("base", "a", "b") + _joint("j1", "base", "a")
    assert _message(ModelError, _load, two_roots, ee="a") == (
        "m.urdf: expected one root link, found ['b', 'base']"
    )
    assert _message(ModelError, _load, TWO_JOINTS) == (
        "m.urdf: no end effector given and no <pinmodel><end_effector> element; "
        "pass ee=<link name> (links: a, b, base)"
    )
    planar = _links("base", "a") + _joint("j1", "base", "a", "planar")
    assert _message(ModelError, _load, planar, ee="a") == (
        "m.urdf: joint 'j1': type 'planar' not supported"
    )
    zero_axis = _links("base", "a") + _joint("j1", "base", "a", inner='<axis xyz="0 0 0"/>')
    assert _message(ModelError, _load, zero_axis, ee="a") == "m.urdf: joint 'j1': zero axis"
    heavy = (
        '<link name="base"/><link name="a"><inertial><mass value="-1"/>'
        '<inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )
    assert _message(ModelError, _load, heavy + _joint("j1", "base", "a"), ee="a") == (
        "m.urdf: joint 'j1': link mass must be finite and >= 0 kg, got -1.0"
    )


def test_mimic_joints_are_refused_unless_locked():
    mimic = _joint("jm", "a", "b", inner='<axis xyz="0 0 1"/><mimic joint="j1"/>')
    body = _links("base", "a", "b") + _joint("j1", "base", "a") + mimic
    assert _message(ModelError, _load, body, ee="b") == (
        "m.urdf: joint 'jm': <mimic> joints are not supported"
    )
    held = _load(body, ee="b", locked={"jm": 0.5})
    assert held.joint_names == ["j1"]
    # T_b^e = Rz(q1) Rz(0.5) (both joints at the origin, axes z)
    expected = np.eye(4)
    expected[:3, :3] = _rz(0.3 + 0.5)
    assert_close(held.fk([0.3]), expected, KIN_TOL)


def test_locking_refusals_list_the_moving_joints():
    fixed = '<joint name="fx" type="fixed"><parent link="b"/><child link="c"/></joint>'
    body = TWO_JOINTS + '<link name="c"/>' + fixed
    for name in ("nope", "fx"):
        assert _message(NotFoundError, _load, body, ee="c", locked={name: 0.0}) == (
            f"m.urdf: cannot lock ['{name}']: not moving joints; moving joints: j1, j2"
        )


def test_unparsable_documents_name_the_file():
    assert _message(URDFError, _load, "<link", ee="a").startswith("m.urdf: not well-formed XML: ")
    no_parent = (
        '<link name="base"/><link name="a"/>'
        '<joint name="j1" type="revolute"><child link="a"/></joint>'
    )
    assert _message(URDFError, _load, no_parent, ee="a").startswith(
        "m.urdf: yourdfpy cannot parse it: "
    )


def test_a_refused_joint_parameter_names_the_joint_once():
    body = _links("base", "a") + _joint("j1", "base", "a", inner='<dynamics damping="-1"/>')
    with pytest.raises(ModelError) as info:
        _load(body, ee="a")
    assert str(info.value) == "m.urdf: joint 'j1': viscous must be finite and >= 0, got -1.0"
