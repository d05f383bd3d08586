"""Conveniences met while porting other toolboxes' suites: one example robot per name, the DH
table kept by its robot, gravity for DH robots, end-effector-frame wrenches, more orientation
representations for J_A, and the closed-form IK's configuration letters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel import ik
from pinmodel.errors import InputError, NotFoundError
from pinmodel.robot import Robot


@pytest.mark.parametrize("name", ["panda", "z1", "so100", "ur5"])
def test_one_definition_of_each_example_robot(name: str) -> None:
    a, b = Robot.from_example(name), Robot.load(f"example:{name}")
    assert (a.n, a.joint_names, a.ee) == (b.n, b.joint_names, b.ee)
    q = a.random_q(3, np.random.default_rng(0))
    assert_close(a.fk(q), b.fk(q), 0.0)


def test_a_dh_robot_keeps_its_table_and_takes_a_gravity() -> None:
    robot = Robot.from_dh("two_link_planar")
    assert robot.dh is not None
    assert robot.dh.name == "two_link_planar"
    moon = Robot.from_dh("two_link_planar", gravity=[0.0, -1.62, 0.0])
    assert_close(moon.gravity, [0.0, -1.62, 0.0], 0.0)
    q = np.array([0.3, -0.7])
    # gravity torques scale with g_0 (book eq. 7.79: g(q) is linear in g_0)
    assert_close(moon.g(q), robot.g(q) * (1.62 / 9.81), 1e-12, what="g on the Moon")
    assert_close(moon.dh.gravity, [0.0, -1.62, 0.0], 0.0)
    with pytest.raises(InputError, match="gravity"):
        Robot.from_dh("two_link_planar", gravity=[0.0, 1.0])


def test_closed_form_ik_takes_the_robot() -> None:
    robot = Robot.from_dh("puma560")
    q = np.array([0.4, -0.6, 0.3, 0.8, -0.9, 0.2])
    result = ik.closed_form.puma560(robot, robot.fk(q))
    assert any(np.allclose(s.q, q, atol=1e-9) for s in result)
    # the configuration letters, in any order and case, name the same solution
    named = result.solution("arm right, elbow up, wrist no-flip")
    assert result.solution("run") is named
    assert result.solution("NUR") is named
    for s in result:
        assert result.solution(ik.closed_form.branch_code(s.branch)) is s
    with pytest.raises(NotFoundError, match=r"\(run\)"):
        result.solution("rux")


def test_wrench_in_the_end_effector_frame() -> None:
    robot = Robot.from_dh("puma560")
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.normal(size=6), rng.normal(size=6), rng.normal(size=6)
    h_local = rng.normal(size=6)
    R = robot.fk(q)[:3, :3]
    h_base = np.concatenate([R @ h_local[:3], R @ h_local[3:]])  # the same wrench, base axes
    assert_close(robot.joint_torques(q, h_local, local=True), robot.joint_torques(q, h_base), 1e-12)
    assert_close(
        robot.inverse_dynamics(q, qd, qdd, h_local, local=True),
        robot.inverse_dynamics(q, qd, qdd, h_base), 1e-10,
    )  # fmt: skip
    tau = robot.inverse_dynamics(q, qd, qdd)
    assert_close(
        robot.forward_dynamics(q, qd, tau + robot.joint_torques(q, h_base), h_local, local=True),
        qdd, 1e-8,
    )  # fmt: skip
    with pytest.raises(InputError, match="local"):
        robot.joint_torques(q, h_local, local="yes")  # type: ignore[arg-type]


@pytest.mark.parametrize("rep", ["zyz", "rpy", "xyz", "rotvec"])
def test_analytical_jacobian_against_finite_differences(rep: str) -> None:
    robot = Robot.from_dh("puma560")
    q = np.array([0.3, -0.5, 0.4, 0.7, -0.6, 0.9])
    J_A = robot.J_A(q, rep)
    h = 1e-6
    fd = np.column_stack(
        [(robot.euler(q + h * e, rep) - robot.euler(q - h * e, rep)) / (2 * h) for e in np.eye(6)]
    )
    assert_close(J_A[3:], fd, 1e-7, what=f"J_A,O ({rep})")
    assert_close(J_A[:3], robot.J(q)[:3], 0.0)


def test_the_new_representations_by_hand() -> None:
    from pinmodel import spatial
    from pinmodel.analytical import angles

    phi, theta, psi = 0.4, -0.3, 1.1
    R = spatial.rot_x(phi) @ spatial.rot_y(theta) @ spatial.rot_z(psi)
    assert_close(angles(R, "xyz"), [phi, theta, psi], 1e-14, what="R = Rx Ry Rz")
    axis = np.array([1.0, -2.0, 0.5]) / math.sqrt(5.25)
    rv = 1.3 * axis
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    R_rodrigues = np.eye(3) + math.sin(1.3) * K + (1 - math.cos(1.3)) * K @ K
    assert_close(angles(R_rodrigues, "rotvec"), rv, 1e-13, what="rotvec")
    with pytest.raises(InputError, match="rep must be one of"):
        Robot.from_dh("puma560").euler(np.zeros(6), "quat")
