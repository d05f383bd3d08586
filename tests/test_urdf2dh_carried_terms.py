"""URDF -> DH carries every term of the URDF's dynamics into the table: each one is checked
against the number written in the URDF below and through its effect on the table's robot
(friction torque, rotor inertia in B, gravity in g, limits), so a conversion that drops or
mixes up a term fails here. Link inertias are covered by test_urdf2dh.py (B, C, g, RNEA)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from pinmodel.dh.table import DEFAULT_VELOCITY, Friction, JointLimits, Motor
from pinmodel.dh.urdf2dh import UrdfToDH, convert
from pinmodel.robot import Robot

_LINK = """<link name="{name}"><inertial><origin xyz="0.05 0.02 0.1"/><mass value="{m}"/>
<inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>"""
TERMS = f"""<robot name="terms"><link name="base"/>
{_LINK.format(name="l1", m=1.0)}{_LINK.format(name="l2", m=0.8)}{_LINK.format(name="l3", m=0.5)}
{_LINK.format(name="l4", m=0.3)}
<joint name="coulomb_only" type="revolute"><parent link="base"/><child link="l1"/>
<axis xyz="0 0 1"/><limit lower="-2" upper="2.5" effort="10" velocity="3"/>
<dynamics friction="0.3"/></joint>
<joint name="geared" type="revolute"><origin xyz="0.1 0.05 0.3" rpy="0.2 0.1 0"/>
<parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
<limit lower="-1.5" upper="1.5" effort="20" velocity="4"/><dynamics damping="0.4"/></joint>
<joint name="asymmetric" type="revolute"><origin xyz="0.25 0 0.05"/><parent link="l2"/>
<child link="l3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="30" velocity="5"/>
<dynamics damping="0.1" friction="0.35"/></joint>
<joint name="slide" type="prismatic"><origin xyz="0.2 0 0"/><parent link="l3"/>
<child link="l4"/><axis xyz="1 0 0"/><limit lower="-0.1" upper="0.2" effort="40" velocity="0"/>
</joint>
<pinmodel><motor joint="geared" rotor_inertia="2e-4" gear_ratio="50"/>
<motor joint="slide" armature="0.7"/>
<friction joint="asymmetric" coulomb_positive="0.5" coulomb_negative="0.2"/>
<gravity xyz="0 -9.81 0"/></pinmodel></robot>"""
# what the URDF above says, joint by joint: (F_v, F_s+, F_s-), the rotor inertia added to B_ii
FRICTION = np.array([[0.0, 0.3, 0.3], [0.4, 0.0, 0.0], [0.1, 0.5, 0.2], [0.0, 0.0, 0.0]])
ARMATURE = np.array([0.0, 50.0**2 * 2e-4, 0.0, 0.7])


@pytest.fixture(scope="module")
def path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("terms") / "terms.urdf"
    out.write_text(TERMS, encoding="utf-8")
    return out


@pytest.fixture(scope="module", params=["standard", "modified"])
def converted(request: pytest.FixtureRequest, path: Path) -> tuple[UrdfToDH, Robot, Robot]:
    result = convert(str(path), request.param)
    return result, Robot.from_dh(result.table), Robot.load(str(path))


def test_the_rows_hold_the_urdf_numbers(converted: tuple[UrdfToDH, Robot, Robot]) -> None:
    result, _, _ = converted
    rows = result.table.rows
    assert rows[0].friction == Friction(0.0, 0.3)  # Coulomb alone: no damping given
    assert rows[1].friction == Friction(0.4, 0.0)  # viscous alone
    assert rows[2].friction == Friction(0.1, coulomb_positive=0.5, coulomb_negative=0.2)
    assert rows[3].friction is None
    assert rows[1].motor == Motor(2e-4, 50.0)  # I_m and k_r, not only their product
    assert rows[3].motor == Motor(0.7, 1.0)  # an armature alone: I_m with k_r = 1
    assert rows[0].motor is None
    assert rows[2].motor is None
    assert rows[0].limits == JointLimits(-2.0, 2.5, 3.0, 10.0)
    assert rows[1].limits == JointLimits(-1.5, 1.5, 4.0, 20.0)
    assert rows[2].limits == JointLimits(-1.0, 1.0, 5.0, 30.0)
    assert rows[3].limits == JointLimits(-0.1, 0.2, DEFAULT_VELOCITY, 40.0)  # velocity 0: none
    assert any("'slide': no velocity limit" in note for note in result.notes)
    np.testing.assert_array_equal(result.table.gravity, [0.0, -9.81, 0.0])


def test_friction_torque_is_the_urdf_law(converted: tuple[UrdfToDH, Robot, Robot]) -> None:
    # tau_f = F_v qd + F_s+ (qd > 0), F_v qd - F_s- (qd < 0), written out from the URDF
    _, dh, _ = converted
    F_v, pos, neg = FRICTION.T
    for qd in (np.array([0.7, -1.3, 2.0, 0.4]), np.array([-0.7, 1.3, -2.0, -0.4])):
        expected = F_v * qd + np.where(qd > 0, pos, -neg)
        assert_close(dh.friction(qd), expected, 1e-15, what=f"tau_f at qd = {qd}")


def test_rotors_add_k_r_squared_I_m_to_B(converted: tuple[UrdfToDH, Robot, Robot]) -> None:
    _, dh, urdf = converted
    model = pin.Model(dh.model)  # the same model without its rotors
    model.armature[:] = 0.0
    bare = Robot(model, ee=dh.ee)
    for q in dh.random_q(4, np.random.default_rng(2)):
        assert_close(dh.B(q) - bare.B(q), np.diag(ARMATURE), 1e-12, what="rotor inertias")
        assert_close(dh.B(q), urdf.B(q), 1e-12, what="B")


def test_gravity_and_the_whole_law_match_the_urdf(converted: tuple[UrdfToDH, Robot, Robot]) -> None:
    _, dh, urdf = converted
    rng = np.random.default_rng(4)
    Q = dh.random_q(8, rng)
    QD, QDD = rng.normal(size=Q.shape), rng.normal(size=Q.shape)
    # gravity along -y: the torque of the first (vertical-axis) joint is not zero
    assert np.abs(dh.g(Q)[:, 0]).max() > 0.1
    assert_close(dh.g(Q), urdf.g(Q), 1e-11, what="g")
    assert_close(dh.inverse_dynamics(Q, QD, QDD), urdf.inverse_dynamics(Q, QD, QDD), 1e-11)
    np.testing.assert_array_equal(dh.velocity_limit, [3.0, 4.0, 5.0, DEFAULT_VELOCITY])
    np.testing.assert_array_equal(dh.effort_limit, [10.0, 20.0, 30.0, 40.0])
    assert_close(dh.lower, [-2.0, -1.5, -1.0, -0.1], 0.0)
    assert_close(dh.upper, [2.5, 1.5, 1.0, 0.2], 0.0)
