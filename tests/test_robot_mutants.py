"""Robot paths no other test runs, each against a hand formula (issue 10, mutation testing).

The two-link planar arm's Jacobian is the book's closed form (Siciliano et al. 2009, eq. 3.35
extended to the 6 rows of the geometric Jacobian), a1 = a2 = 1 m (robots/two_link_planar.toml).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.robot import Robot

A1 = A2 = 1.0  # two_link_planar.toml


def _J_planar(q: np.ndarray, a1: float = A1, a2: float = A2) -> np.ndarray:
    """Geometric Jacobian of the planar RR arm (book eq. 3.35 and omega = (0, 0, qd1 + qd2))."""
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s12, c12 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    return np.array(
        [
            [-a1 * s1 - a2 * s12, -a2 * s12],
            [a1 * c1 + a2 * c12, a2 * c12],
            [0.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.0],
            [1.0, 1.0],
        ]
    )


@pytest.fixture(scope="module")
def planar() -> Robot:
    return Robot.from_dh("two_link_planar")


# -- batched statics: tau = J^T h (book eq. 3.111) --------------------------------------------
def test_joint_torques_batched_q(planar, rng):
    Q = rng.uniform(-math.pi, math.pi, size=(5, 2))
    h = np.array([3.0, -2.0, 0.5, 0.1, -0.2, 0.7])
    tau = planar.joint_torques(Q, h)
    expected = np.array([_J_planar(q).T @ h for q in Q])
    assert_close(tau, expected, 1e-12, what="tau, (N, n) q and (6,) h")


def test_joint_torques_batched_wrench(planar, rng):
    q = np.array([0.4, -1.1])
    H = rng.normal(size=(4, 6))
    tau = planar.joint_torques(q, H)
    # written out: tau_1 = f_x dp_x/dq1 + f_y dp_y/dq1 + mu_z, tau_2 likewise
    s1, c1, s12, c12 = math.sin(0.4), math.cos(0.4), math.sin(-0.7), math.cos(-0.7)
    expected = np.stack(
        [
            H[:, 0] * (-s1 - s12) + H[:, 1] * (c1 + c12) + H[:, 5],
            H[:, 0] * -s12 + H[:, 1] * c12 + H[:, 5],
        ],
        axis=1,
    )
    assert tau.shape == (4, 2)
    assert_close(tau, expected, 1e-12, what="tau, (n,) q and (N, 6) h")


def test_joint_torques_batched_both(planar, rng):
    Q = rng.uniform(-math.pi, math.pi, size=(3, 2))
    H = rng.normal(size=(3, 6))
    tau = planar.joint_torques(Q, H)
    expected = np.array([_J_planar(q).T @ h for q, h in zip(Q, H, strict=True)])
    assert_close(tau, expected, 1e-12, what="tau, (N, n) q and (N, 6) h")


# -- a planar RR URDF: a continuous first joint, and joint limits to choose --------------------
def _planar_urdf(joint1: str = "continuous", limits2: tuple[float, float] = (-2.0, 2.0)) -> str:
    lim1 = '<limit lower="-3" upper="3" effort="10" velocity="5"/>' if joint1 == "revolute" else ""
    inertial = (
        '<inertial><origin xyz="{x} 0 0"/><mass value="{m}"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    )
    return f"""<robot name="rr">
  <link name="base"/>
  <link name="l1">{inertial.format(x=0.3, m=2.0)}</link>
  <link name="l2">{inertial.format(x=0.2, m=1.0)}</link>
  <link name="tool"/>
  <joint name="j1" type="{joint1}"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/>{lim1}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.6 0 0"/><axis xyz="0 0 1"/>
    <limit lower="{limits2[0]}" upper="{limits2[1]}" effort="10" velocity="5"/></joint>
  <joint name="j3" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.4 0 0"/></joint>
</robot>"""


def _tool_position(q1: float, q2: float) -> np.ndarray:
    """Tip of the 0.6 m + 0.4 m planar RR arm (book eq. 2.63 with a1 = 0.6, a2 = 0.4)."""
    return np.array(
        [
            0.6 * math.cos(q1) + 0.4 * math.cos(q1 + q2),
            0.6 * math.sin(q1) + 0.4 * math.sin(q1 + q2),
            0.0,
        ]
    )


@pytest.mark.parametrize("q1", [0.7, -2.4, 2.9])
def test_lock_continuous_joint(q1):
    """Locking a continuous joint sets its (cos, sin) pair: the tool follows the closed form."""
    robot = Robot.from_urdf_string(_planar_urdf(), ee="tool", locked={"j1": q1})
    assert robot.n == 1
    assert robot.joint_names == ("j2",)
    assert robot.continuous_joints == ()
    for q2 in (-1.3, 0.0, 0.8):
        T = robot.fk([q2], "tool")
        assert_close(T[:3, 3], _tool_position(q1, q2), 1e-12, what=f"p(q1={q1}, q2={q2})")
        angle = math.atan2(T[1, 0], T[0, 0])
        assert math.isclose(math.remainder(angle - (q1 + q2), 2 * math.pi), 0.0, abs_tol=1e-12), (
            "tool orientation q1 + q2"
        )


def test_continuous_joint_matches_revolute_with_wide_limits(rng):
    """fk of a continuous joint ((cos, sin) in Pinocchio) vs a revolute one: two joint models."""
    cont = Robot.from_urdf_string(_planar_urdf("continuous"), ee="tool")
    rev = Robot.from_urdf_string(_planar_urdf("revolute"), ee="tool")
    assert cont.continuous_joints == (0,)
    for _ in range(5):
        q = rng.uniform(-3, 3, size=2)
        assert_close(cont.fk(q, "tool"), rev.fk(q, "tool"), 1e-12, what="T_0e")
        assert_close(cont.fk(q, "tool")[:3, 3], _tool_position(*q), 1e-12, what="p_e")


# -- equal joint limits ------------------------------------------------------------------------
def test_equal_limits_are_kept_and_sampled():
    robot = Robot.from_urdf_string(_planar_urdf("revolute", (0.3, 0.3)), ee="tool")
    assert robot.lower[1] == robot.upper[1] == 0.3
    assert (robot.lower[0], robot.upper[0]) == (-3.0, 3.0)
    Q = robot.random_q(50, seed=3)
    assert np.all(Q[:, 1] == 0.3)
    assert np.all((Q[:, 0] >= -3.0) & (Q[:, 0] <= 3.0))
    assert np.ptp(Q[:, 0]) > 1.0
