"""URDF -> DH of a continuous joint about a skewed axis (Pinocchio's
RevoluteUnboundedUnaligned, (cos, sin) in its configuration): the URDF loads, and the table's
T_b^e and J equal the URDF's, and a product of exponentials written here, at random
configurations, past +-pi included."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from helpers import assert_close
from pinmodel.dh.table import DEFAULT_REVOLUTE_RANGE, JointType
from pinmodel.dh.urdf2dh import convert
from pinmodel.robot import Robot

AXIS = np.array([0.6, 0.0, 0.8])  # unit already
_LINK = """<link name="{name}"><inertial><origin xyz="0.05 0.02 0.1"/><mass value="{m}"/>
<inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>"""
SKEWED = f"""<robot name="skewed"><link name="base"/>
{_LINK.format(name="l1", m=1.0)}{_LINK.format(name="l2", m=0.8)}{_LINK.format(name="l3", m=0.5)}
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
<joint name="j2" type="continuous"><origin xyz="0.1 0.05 0.3"/><parent link="l1"/>
<child link="l2"/><axis xyz="0.6 0 0.8"/><dynamics damping="0.2" friction="0.1"/></joint>
<joint name="j3" type="revolute"><origin xyz="0.25 0 0.05"/><parent link="l2"/>
<child link="l3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="3"/>
</joint></robot>"""


@pytest.fixture(scope="module")
def skewed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("skewed") / "skewed.urdf"
    path.write_text(SKEWED, encoding="utf-8")
    return path


def _T(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _fk_by_hand(q: np.ndarray) -> np.ndarray:
    """T_b^e of SKEWED: joint origin, then the rotation q about the joint's axis (Rodrigues,
    through SciPy's rotation vector), for each joint in turn."""
    T = _T(Rotation.from_rotvec(q[0] * np.array([0, 0, 1.0])).as_matrix(), np.zeros(3))
    T = T @ _T(np.eye(3), np.array([0.1, 0.05, 0.3]))
    T = T @ _T(Rotation.from_rotvec(q[1] * AXIS).as_matrix(), np.zeros(3))
    T = T @ _T(np.eye(3), np.array([0.25, 0.0, 0.05]))
    return T @ _T(Rotation.from_rotvec(q[2] * np.array([0, 1.0, 0])).as_matrix(), np.zeros(3))


def _configurations() -> np.ndarray:
    rng = np.random.default_rng(7)
    Q = np.column_stack(
        [rng.uniform(-2, 2, 12), rng.uniform(-2 * math.pi, 2 * math.pi, 12), rng.uniform(-1, 1, 12)]
    )
    Q[0, 1], Q[1, 1] = 3.5, -4.0  # past +-pi on the continuous joint
    return Q


def test_the_urdf_loads_as_a_continuous_joint(skewed: Path) -> None:
    urdf = Robot.load(str(skewed))
    assert urdf.n == 3
    assert urdf.continuous_joints == (1,)
    for q in _configurations():
        assert_close(urdf.fk(q), _fk_by_hand(q), 1e-12, what="T_b^e of the URDF")


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_the_table_matches_the_urdf(skewed: Path, convention: str) -> None:
    result = convert(str(skewed), convention)
    row = result.table.rows[1]
    assert row.joint_type is JointType.REVOLUTE
    assert (row.limits.lower, row.limits.upper) == DEFAULT_REVOLUTE_RANGE
    assert any("'j2': continuous" in note for note in result.notes)
    urdf, dh = Robot.load(str(skewed)), Robot.from_dh(result.table)
    Q = _configurations()
    assert_close(dh.fk(Q), np.array([_fk_by_hand(q) for q in Q]), 1e-12, what="T_b^e")
    assert_close(dh.J(Q), urdf.J(Q), 1e-12, what="J")
    # and the dynamics: B, g, and RNEA with the joint's friction
    rng = np.random.default_rng(8)
    QD, QDD = rng.normal(size=Q.shape), rng.normal(size=Q.shape)
    assert_close(dh.B(Q), urdf.B(Q), 1e-12, what="B")
    assert_close(dh.g(Q), urdf.g(Q), 1e-11, what="g")
    tau = urdf.inverse_dynamics(Q, QD, QDD)
    assert_close(dh.inverse_dynamics(Q, QD, QDD), tau, 1e-11, what="RNEA")
