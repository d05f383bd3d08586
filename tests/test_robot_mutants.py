"""Robot paths no other test runs, each against a hand formula (issue 10, mutation testing).

The two-link planar arm's Jacobian is the book's closed form (Siciliano et al. 2009, eq. 3.35
extended to the 6 rows of the geometric Jacobian), a1 = a2 = 1 m (robots/two_link_planar.toml).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.errors import InputError, ModelError, NotFoundError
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


# -- analytical Jacobian and J_dot against the closed forms --------------------------------------
def test_J_A_defaults_to_zyz_and_takes_a_frame(rng):
    robot = Robot.from_dh("puma560")
    q = robot.random_q(seed=rng)
    assert_close(robot.J_A(q), robot.J_A(q, "zyz"), 0.0, what="default rep")
    assert_close(robot.euler(q), robot.euler(q, "zyz"), 0.0, what="default rep of euler")
    # RPY of the planar arm: phi = q1 + q2 (yaw), theta = psi = 0, so xdot = [pdot; q1d + q2d, 0, 0]
    planar = Robot.from_urdf_string(_planar_urdf("revolute"), ee="tool")
    Q = np.array([[0.3, 0.5], [-1.0, 0.4], [2.0, -0.7]])
    J_A = planar.J_A(Q, "rpy")
    assert J_A.shape == (3, 6, 2)
    for q, Ja in zip(Q, J_A, strict=True):
        expected = _J_planar(q, 0.6, 0.4)
        expected[3:] = [[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]]
        assert_close(Ja, expected, 1e-12, what="J_A rpy, planar")
        assert_close(planar.euler(q, "rpy"), [q.sum(), 0.0, 0.0], 1e-12, what="rpy angles")
    # the frame of link 2 (at the elbow): p = 0.6 (c1, s1), yaw q1 + q2
    q = np.array([0.3, 0.5])
    J_l2 = planar.J_A(q, "rpy", frame="l2")
    expected = np.zeros((6, 2))
    expected[:2, 0] = 0.6 * np.array([-math.sin(0.3), math.cos(0.3)])
    expected[3] = [1.0, 1.0]
    assert_close(J_l2, expected, 1e-12, what="J_A rpy of frame l2")


def test_J_dot_closed_form_one_joint_and_batch():
    """p = 0.6 (c1, s1) + 0.4 (c12, s12) with q1 locked: dJ/dt = -0.4 qd2 (c12, s12) (n = 1)."""
    q1 = 0.7
    one = Robot.from_urdf_string(_planar_urdf(), ee="tool", locked={"j1": q1})
    for q2, qd2 in ((0.4, 1.5), (-1.2, -0.8)):
        J_dot = one.J_dot([q2], [qd2])
        expected = np.zeros((6, 1))
        expected[:2, 0] = -0.4 * qd2 * np.array([math.cos(q1 + q2), math.sin(q1 + q2)])
        assert J_dot.shape == (6, 1)
        assert_close(J_dot, expected, 1e-12, what="J_dot, n = 1")
    # two joints, batch, and at the elbow frame: p = 0.6 (c1, s1), dJ/dt = -0.6 qd1 (c1, s1)
    two = Robot.from_urdf_string(_planar_urdf("revolute"), ee="tool")
    Q = np.array([[0.3, 0.5], [-1.0, 0.4], [2.0, -0.7]])
    QD = np.array([[1.0, -2.0], [0.5, 0.5], [-1.5, 0.2]])
    J_dot = two.J_dot(Q, QD, frame="l2")
    assert J_dot.shape == (3, 6, 2)
    for (a, _), (ad, _), Jd in zip(Q, QD, J_dot, strict=True):
        expected = np.zeros((6, 2))
        expected[:2, 0] = -0.6 * ad * np.array([math.cos(a), math.sin(a)])
        assert_close(Jd, expected, 1e-12, what="J_dot of frame l2")


def test_ee_velocity_of_a_frame():
    planar = Robot.from_urdf_string(_planar_urdf("revolute"), ee="tool")
    q, qd = np.array([0.3, 0.5]), np.array([1.0, -2.0])
    v = planar.ee_velocity(q, qd, frame="l2")  # the elbow: 0.6 qd1 (-s1, c1), omega_z = qd1+qd2
    expected = [-0.6 * math.sin(0.3), 0.6 * math.cos(0.3), 0.0, 0.0, 0.0, -1.0]
    assert_close(v, expected, 1e-12, what="v of frame l2")
    assert planar.model.frames[planar.frame_id("l2")].name == "l2"


# -- wrenches: tau = RNEA + J^T h_e and B (qdd_h - qdd_0) = -J^T h_e --------------------------
def test_inverse_and_forward_dynamics_with_batched_wrenches(planar, rng):
    N = 3  # neither n = 2 nor 6, so a swapped dimension cannot pass
    Q = rng.uniform(-math.pi, math.pi, size=(N, 2))
    QD = rng.normal(size=(N, 2))
    QDD = rng.normal(size=(N, 2))
    H = rng.normal(size=(N, 6))
    JTh = np.array([_J_planar(q).T @ h for q, h in zip(Q, H, strict=True)])
    free = planar.inverse_dynamics(Q, QD, QDD)
    for h_arg, expected in ((H, JTh), (H[0], np.array([_J_planar(q).T @ H[0] for q in Q]))):
        tau = planar.inverse_dynamics(Q, QD, QDD, h_e=h_arg)
        assert_close(tau - free, expected, 1e-9, what="RNEA with h_e - RNEA")
    tau = planar.inverse_dynamics(Q[0], QD[0], QDD[0], h_e=H)  # one state, N wrenches
    expected = np.array([_J_planar(Q[0]).T @ h for h in H])
    assert_close(tau - free[0], expected, 1e-9, what="one state, N wrenches")
    TAU = rng.normal(size=(N, 2)) * 50
    qdd_h = planar.forward_dynamics(Q, QD, TAU, h_e=H)
    qdd_0 = planar.forward_dynamics(Q, QD, TAU)
    for k in range(N):
        lhs = planar.B(Q[k]) @ (qdd_h[k] - qdd_0[k])
        assert_close(lhs, -JTh[k], 1e-9, what="B (qdd_h - qdd_0)")
    with pytest.raises(InputError, match="first dimension N"):
        planar.inverse_dynamics(Q, QD, QDD, h_e=H[:2])


# -- the input named in each message ---------------------------------------------------------
def _calls(robot: Robot):
    q, bad = np.zeros(robot.n), np.zeros(robot.n + 1)
    h = np.zeros(6)
    return [
        ("q", lambda: robot.to_pinocchio(bad)),
        ("q", lambda: robot.J_A(bad, "rpy")),
        ("q", lambda: robot.J_dot(bad, q)),
        ("qd", lambda: robot.J_dot(q, bad)),
        ("qd", lambda: robot.friction(bad)),
        ("q", lambda: robot.n_(bad, q)),
        ("qd", lambda: robot.n_(q, bad)),
        ("qd", lambda: robot.ee_velocity(q, bad)),
        ("q", lambda: robot.regressor(bad, q, q)),
        ("qd", lambda: robot.regressor(q, bad, q)),
        ("qdd", lambda: robot.regressor(q, q, bad)),
        ("h_e", lambda: robot.joint_torques(q, np.zeros(5))),
        ("h_e", lambda: robot.inverse_dynamics(q, q, q, h_e=np.zeros(5))),
        ("qd", lambda: robot.inverse_dynamics(q, bad, q, h_e=h)),
    ]


@pytest.mark.parametrize("k", range(14))
def test_messages_name_the_input(planar, k):
    name, call = _calls(planar)[k]
    with pytest.raises(InputError) as info:
        call()
    message = str(info.value)
    assert message.startswith(f"{name} must"), message
    if name == "q":
        assert "[rad or m]" in message
    if name == "h_e":
        assert "[N, N m]" in message


def test_shape_messages(planar):
    with pytest.raises(InputError, match=r"q must have shape \(2,\), got \(3, 2\)"):
        planar.to_pinocchio(np.zeros((3, 2)))
    with pytest.raises(InputError, match=r"^euler takes one configuration$"):
        planar.euler(np.zeros((3, 2)))
    massless = Robot.from_dh("anthropomorphic_arm")
    with pytest.raises(
        ModelError,
        match=r"^anthropomorphic_arm: .* undefined \(give the links inertial parameters\)$",
    ):
        massless.forward_dynamics(np.zeros(3), np.zeros(3), np.zeros(3), h_e=np.zeros(6))


def test_batched_n_and_regressor(planar, rng):
    """n(q, qd) = RNEA(q, qd, 0) and Y pi = tau on a batch of 3."""
    Q, QD, QDD = (rng.normal(size=(3, 2)) for _ in range(3))
    n_batch = planar.n_(Q, QD)
    Y = planar.regressor(Q, QD, QDD)
    assert n_batch.shape == (3, 2)
    assert Y.shape == (3, 2, 28)  # 14 parameters per joint (F_v, F_s+, F_s- last)
    for k in range(3):
        assert_close(n_batch[k], planar.inverse_dynamics(Q[k], QD[k], np.zeros(2)), 1e-9)
        assert_close(Y[k] @ planar.parameters(), planar.inverse_dynamics(Q[k], QD[k], QDD[k]), 1e-8)


def test_exact_messages(planar):
    with pytest.raises(InputError) as info:
        planar.joint_torques(np.zeros(2), np.zeros(5))
    assert (
        str(info.value) == "h_e must have shape (6,) or (N, 6) with N >= 1 [N, N m]; got shape (5,)"
    )
    with pytest.raises(InputError) as info:
        planar.inverse_dynamics(
            np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)), np.ones((2, 6))
        )
    assert str(info.value) == "batched inputs must share their first dimension N"
    with pytest.raises(InputError) as info:
        planar.J_A(np.zeros(2), "zxz")
    assert str(info.value) == "rep must be one of zyz, rpy, xyz, rotvec; got 'zxz'"
    with pytest.raises(Exception, match=r"^<urdf text>: joint #1: missing name attribute"):
        Robot.from_urdf_string('<robot name="x"><link name="a"/><joint/></robot>')


# -- a frame argument reaches the computation --------------------------------------------------
def test_frame_argument_of_statics_and_euler():
    robot = Robot.from_urdf_string(_planar_urdf("revolute"), ee="tool")
    q = np.array([0.3, 0.5])
    h = np.array([2.0, -1.0, 0.0, 0.0, 0.0, 0.5])
    # at the elbow (frame l2, at 0.6 (c1, s1)) a force loads joint 1 only, mu_z loads both
    expected = [0.6 * (-math.sin(0.3) * 2.0 - math.cos(0.3) * 1.0) + 0.5, 0.5]
    assert_close(robot.joint_torques(q, h, frame="l2"), expected, 1e-12, what="tau, frame l2")
    assert_close(robot.euler(q, "rpy", frame="l1"), [0.3, 0.0, 0.0], 1e-12, what="rpy of l1")


def test_fk_all_closed_form():
    robot = Robot.from_urdf_string(_planar_urdf("revolute"), ee="tool")
    q = np.array([0.3, 0.5])
    frames = robot.fk_all(q)
    assert {"base", "l1", "l2", "tool", "j1", "j2", "j3"} <= set(frames)
    assert_close(frames["l2"][:3, 3], [0.6 * math.cos(0.3), 0.6 * math.sin(0.3), 0.0], 1e-12)
    assert_close(frames["tool"][:3, 3], _tool_position(0.3, 0.5), 1e-12, what="tool")
    assert_close(frames["base"], np.eye(4), 0.0, what="base")
    with pytest.raises(InputError, match=r"fk_all takes one configuration, shape \(2,\)"):
        robot.fk_all(np.zeros((3, 2)))


# -- wrench from torques: the minimum-norm solution h = J (J^T J)^-1 tau -----------------------
def test_wrench_from_torques_minimum_norm(planar, rng):
    Q = rng.uniform(0.3, 2.8, size=(3, 2))  # away from q2 = 0 (singular)
    TAU = rng.normal(size=(3, 2))
    expected = []
    for q, tau in zip(Q, TAU, strict=True):
        J = _J_planar(q)
        expected.append(J @ np.linalg.solve(J.T @ J, tau))
    assert_close(planar.wrench_from_torques(Q[0], TAU[0]), expected[0], 1e-9, what="one")
    assert_close(planar.wrench_from_torques(Q, TAU), expected, 1e-9, what="batch")
    one_q = [_J_planar(Q[0]) @ np.linalg.solve(_J_planar(Q[0]).T @ _J_planar(Q[0]), t) for t in TAU]
    assert_close(planar.wrench_from_torques(Q[0], TAU), one_q, 1e-9, what="(n,) q, (N, n) tau")
    with pytest.raises(InputError, match=r"^tau must"):
        planar.wrench_from_torques(Q[0], np.zeros(3))


# -- locking: messages, a revolute joint, friction kept, a link named like a joint ------------
def _rr_dynamics_urdf(joint2_name: str = "j2") -> str:
    text = _planar_urdf("revolute", (-2.0, 2.0)).replace('name="j2"', f'name="{joint2_name}"')
    return text.replace(
        '<axis xyz="0 0 1"/>\n    <limit lower="-2.0"',
        '<axis xyz="0 0 1"/><dynamics damping="0.7" friction="0.2"/>\n    <limit lower="-2.0"',
    ).replace(
        '<axis xyz="0 0 1"/><limit lower="-3"',
        '<axis xyz="0 0 1"/><dynamics damping="0.3" friction="0.1"/><limit lower="-3"',
    )


def test_lock_messages():
    text = _planar_urdf("revolute")
    with pytest.raises(NotFoundError) as info:
        Robot.from_urdf_string(text, locked={"j9": 0.0})
    assert str(info.value) == "<urdf text>: cannot lock ['j9']: no such joint; joints: j1, j2"
    with pytest.raises(InputError) as info:
        Robot.from_urdf_string(text, locked={"j1": math.inf})
    assert str(info.value) == "locked value of 'j1' must be finite, got inf"


@pytest.mark.parametrize("joint2_name", ["j2", "l2"])  # "l2": a joint named like a link
def test_lock_revolute_keeps_friction_and_frames(joint2_name):
    full = Robot.from_urdf_string(_rr_dynamics_urdf(joint2_name), ee="tool")
    assert_close(full.F_v, [0.3, 0.7], 0.0, what="F_v of the URDF")
    assert_close(full.F_s, [0.1, 0.2], 0.0, what="F_s of the URDF")
    first = Robot.from_urdf_string(_rr_dynamics_urdf(joint2_name), ee="tool", locked={"j1": 0.4})
    assert_close(first.F_v, [0.7], 0.0, what="F_v of the remaining joint 2")
    assert_close(first.F_s, [0.2], 0.0, what="F_s of the remaining joint 2")
    assert_close(first.fk([0.5], "tool")[:3, 3], _tool_position(0.4, 0.5), 1e-12, what="tool")
    elbow = [0.6 * math.cos(0.4), 0.6 * math.sin(0.4), 0.0]
    assert_close(first.fk([0.5], "l2")[:3, 3], elbow, 1e-12, what="link l2 (the elbow)")
    assert "l2" in first.frame_names
    assert not any("\x00" in name for name in first.frame_names)
    second = Robot.from_urdf_string(
        _rr_dynamics_urdf(joint2_name), ee="tool", locked={joint2_name: -0.6}
    )
    assert_close(second.F_v, [0.3], 0.0, what="F_v of the remaining joint 1")
    assert_close(second.F_s, [0.1], 0.0, what="F_s of the remaining joint 1")
    assert_close(second.fk([1.1], "tool")[:3, 3], _tool_position(1.1, -0.6), 1e-12, what="tool")


# -- the two-link arm's dynamics in closed form (book sec. 7.3.2, eqs. 7.82-7.83) ----------------
# URDF RR arm of _rr_dynamics_urdf in a vertical plane (g_0 = (0, -9.81, 0)): a1 = 0.6 m,
# l1 = 0.3 m, l2 = 0.2 m (joint to COM), m1 = 2 kg, m2 = 1 kg, I1 = I2 = 0.01 kg m^2 about the
# COM (axis z); F_v = (0.3, 0.7) N m s/rad, F_s = (0.1, 0.2) N m.
M1, M2, L1, L2, A1_, I_ZZ, G0 = 2.0, 1.0, 0.3, 0.2, 0.6, 0.01, 9.81


def _closed_form(q, qd):
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    b11 = I_ZZ + M1 * L1**2 + I_ZZ + M2 * (A1_**2 + L2**2 + 2 * A1_ * L2 * c2)
    b12 = I_ZZ + M2 * (L2**2 + A1_ * L2 * c2)
    b22 = I_ZZ + M2 * L2**2
    B = np.array([[b11, b12], [b12, b22]])
    h = -M2 * A1_ * L2 * s2
    C = np.array([[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]])
    g = G0 * np.array([(M1 * L1 + M2 * A1_) * c1 + M2 * L2 * c12, M2 * L2 * c12])
    s1, s12 = math.sin(q[0]), math.sin(q[0] + q[1])
    U = G0 * (M1 * L1 * s1 + M2 * (A1_ * s1 + L2 * s12))
    friction = np.array([0.3, 0.7]) * qd + np.array([0.1, 0.2]) * np.sign(qd)
    return B, C, g, U, friction


@pytest.fixture(scope="module")
def vertical() -> Robot:
    return Robot.from_urdf_string(_rr_dynamics_urdf(), ee="tool", gravity=[0.0, -G0, 0.0])


def test_dynamics_closed_form(vertical, rng):
    assert_close(vertical.gravity, [0.0, -G0, 0.0], 0.0, what="gravity argument")
    Q = rng.uniform(-3, 3, size=(3, 2))
    QD = rng.normal(size=(3, 2))
    QDD = rng.normal(size=(3, 2))
    parts = [_closed_form(q, qd) for q, qd in zip(Q, QD, strict=True)]
    for k, (B, C, g, U, friction) in enumerate(parts):
        q, qd, qdd = Q[k], QD[k], QDD[k]
        assert_close(vertical.B(q), B, 1e-12, what="B")
        assert_close(vertical.C(q, qd), C, 1e-12, what="C")
        assert_close(vertical.g(q), g, 1e-12, what="g")
        assert_close(vertical.friction(qd), friction, 1e-15, what="friction")
        assert_close(vertical.n_(q, qd), C @ qd + friction + g, 1e-12, what="n")
        tau = B @ qdd + C @ qd + friction + g
        assert_close(vertical.inverse_dynamics(q, qd, qdd), tau, 1e-12, what="RNEA")
        assert_close(vertical.inverse_dynamics(list(q), list(qd), list(qdd)), tau, 1e-12)
        assert_close(vertical.forward_dynamics(q, qd, tau), qdd, 1e-10, what="ABA")
        assert_close(vertical.forward_dynamics(list(q), list(qd), list(tau)), qdd, 1e-10)
        assert math.isclose(vertical.kinetic_energy(q, qd), 0.5 * qd @ B @ qd, abs_tol=1e-12)
        assert math.isclose(vertical.potential_energy(q), U, abs_tol=1e-12)
    # the same quantities on the batch
    assert_close(vertical.B(Q), [p[0] for p in parts], 1e-12, what="B batch")
    assert_close(vertical.C(Q, QD), [p[1] for p in parts], 1e-12, what="C batch")
    assert_close(vertical.g(Q), [p[2] for p in parts], 1e-12, what="g batch")
    assert_close(vertical.potential_energy(Q), [p[3] for p in parts], 1e-12, what="U batch")
    T = [0.5 * qd @ p[0] @ qd for qd, p in zip(QD, parts, strict=True)]
    assert_close(vertical.kinetic_energy(Q, QD), T, 1e-12, what="T batch")
    TAU = [p[0] @ a + p[1] @ v + p[4] + p[2] for a, v, p in zip(QDD, QD, parts, strict=True)]
    assert_close(vertical.inverse_dynamics(Q, QD, QDD), TAU, 1e-12, what="RNEA batch")
    assert_close(vertical.forward_dynamics(Q, QD, np.array(TAU)), QDD, 1e-10, what="ABA batch")


def test_friction_is_dissipative_and_signed(vertical):
    """The report's check: F_v qd + F_s sgn(qd) by hand, and qd . friction(qd) >= 0."""
    qd = np.array([0.4, -0.9])
    assert_close(vertical.friction(qd), [0.3 * 0.4 + 0.1, -0.7 * 0.9 - 0.2], 1e-15)
    for v in ([1.0, 1.0], [-1.0, 2.0], [-0.1, -3.0]):
        assert np.dot(v, vertical.friction(v)) > 0.0
    assert_close(vertical.friction([0.0, 0.0]), [0.0, 0.0], 0.0, what="no motion, no friction")


# -- constructors pass every option on ---------------------------------------------------------
def test_from_urdf_passes_ee_gravity_and_locked(tmp_path):
    path = tmp_path / "rr.urdf"
    path.write_text(_planar_urdf("revolute"))
    robot = Robot.from_urdf(path, ee="l2", gravity=[0.0, -1.0, 0.0], locked={"j1": 0.3})
    assert robot.ee == "l2"
    assert_close(robot.gravity, [0.0, -1.0, 0.0], 0.0, what="gravity")
    assert robot.joint_names == ("j2",)
    text = Robot.from_urdf_string(_planar_urdf("revolute"), ee="l2", locked={"j2": 0.0})
    assert text.ee == "l2"
    assert text.joint_names == ("j1",)
    with pytest.raises(Exception, match=r"^mine\.urdf: joint #1: missing name attribute"):
        Robot.from_urdf_string('<robot name="x"><link name="a"/><joint/></robot>', name="mine.urdf")


def test_from_example_passes_ee_gravity_and_locked():
    default = Robot.from_example("panda")
    assert default.ee == "panda_hand"  # the library's end effector (pinmodel.library)
    assert default.n == 7  # the fingers held, as for example:panda (pinmodel.library)
    fingers = {"panda_finger_joint1": 0.02}
    robot = Robot.from_example("panda", ee="panda_hand_tcp", gravity=[0, 0, -1], locked=fingers)
    assert robot.ee == "panda_hand_tcp"
    assert robot.n == 7
    assert robot.locked == {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.0}
    assert_close(robot.gravity, [0.0, 0.0, -1.0], 0.0, what="gravity")


# -- energies and statics: messages, types, frames -----------------------------------------------
def test_energy_and_fk_all_messages(vertical):
    q, bad = np.zeros(2), np.zeros(3)
    for name, call in (
        ("q", lambda: vertical.fk_all(bad)),
        ("qd", lambda: vertical.kinetic_energy(q, bad)),
        ("q", lambda: vertical.potential_energy(bad)),
        ("qd", lambda: vertical.forward_dynamics(q, bad, q, h_e=np.zeros(6))),
    ):
        with pytest.raises(InputError) as info:
            call()
        assert str(info.value).startswith(f"{name} must"), str(info.value)
        if name == "q":
            assert "[rad or m]" in str(info.value)
    with pytest.raises(InputError) as info:
        vertical.inverse_dynamics(q, q, q, h_e=np.zeros(5))
    assert (
        str(info.value) == "h_e must have shape (6,) or (N, 6) with N >= 1 [N, N m]; got shape (5,)"
    )
    assert type(vertical.kinetic_energy(q, np.ones(2))) is float
    assert type(vertical.potential_energy(q)) is float


def test_wrench_from_torques_of_a_frame():
    robot = Robot.from_urdf_string(_planar_urdf("revolute"), ee="tool")
    q, tau = np.array([0.3, 0.5]), np.array([1.0, 0.4])
    J = np.zeros((6, 2))  # frame l2 (the elbow): p = 0.6 (c1, s1), omega_z = qd1 + qd2
    J[:2, 0] = 0.6 * np.array([-math.sin(0.3), math.cos(0.3)])
    J[5] = 1.0
    h = robot.wrench_from_torques(q, tau, frame="l2")
    assert_close(J.T @ h, tau, 1e-12, what="J^T h = tau")
    assert_close(h, np.linalg.pinv(J.T) @ tau, 1e-12, what="minimum norm")


def test_batch_threads_follow_pinmodel_threads(monkeypatch):
    """PINMODEL_THREADS caps Pinocchio's parallel batches (1: no OpenMP pool, fork-safe)."""
    import os

    from pinmodel.robot import _batch_threads

    monkeypatch.delenv("PINMODEL_THREADS", raising=False)
    assert _batch_threads() == max(1, min(len(os.sched_getaffinity(0)), 8))
    monkeypatch.setenv("PINMODEL_THREADS", " 3 ")
    assert _batch_threads() == 3
    robot = Robot.load("puma560")
    assert robot._threads() == 3
    for bad in ("0", "-2", "two"):
        monkeypatch.setenv("PINMODEL_THREADS", bad)
        with pytest.raises(
            InputError, match=f"PINMODEL_THREADS must be a positive integer; got '{bad}'"
        ):
            _batch_threads()


@pytest.mark.parametrize("N", [2.5, 0, -1, True, "3"])
def test_random_q_refuses_a_count_that_is_not_a_positive_integer(N) -> None:
    robot = Robot.from_dh("two_link_planar")
    with pytest.raises(
        InputError, match=rf"^N must be an integer >= 1 or None; got {re.escape(repr(N))}$"
    ):
        robot.random_q(N, seed=0)


def test_an_example_arm_by_name_keeps_its_library_end_effector() -> None:
    """example:panda's end effector is the library's panda_hand, not the URDF's last frame."""
    assert Robot.load("example:panda").ee == "panda_hand"
    robot = Robot.load("example:panda")
    assert Robot.from_urdf(robot.urdf_path).ee == "panda_hand_tcp"  # the file's own last frame


def test_a_model_without_moving_joints_is_refused_with_its_source() -> None:
    urdf = (
        '<robot name="r"><link name="a"/><link name="b"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>'
    )
    with pytest.raises(ModelError, match=r"^<urdf text>: the model has no moving joint$"):
        Robot.from_urdf_string(urdf)


def test_an_unsupported_joint_of_a_pinocchio_model_is_refused_with_its_source() -> None:
    import pinocchio as pin

    model = pin.Model()
    model.name = "flyer"
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    with pytest.raises(ModelError, match=r"^my model: joint 'base' is a JointModelFreeFlyer"):
        Robot(model, source="my model")


def test_float64_calls_take_the_fast_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """The facade's speed contract: a float64 configuration goes straight to Pinocchio, and a
    batch of equal length to its batched call; neither reaches the checked, per-sample path."""
    from pinmodel.robot import _PARALLEL_MIN  # the smallest batch that goes to abaInParallel

    robot = Robot.from_dh("puma560")
    q, qd, tau = robot.random_q(seed=1), np.full(6, 0.1), np.full(6, 2.0)
    N = _PARALLEL_MIN
    Q = robot.random_q(N, seed=2)
    expected = {
        "g": robot.g(q),
        "J_A": robot.J_A(q),
        "fd": robot.forward_dynamics(q, qd, tau),
        "fd_batch": robot.forward_dynamics(Q, np.zeros((N, 6)), np.ones((N, 6))),
    }

    def slow(*args, **kwargs):
        raise AssertionError("the checked per-sample path was taken")

    monkeypatch.setattr(Robot, "_q_slow", slow)
    assert np.array_equal(robot.g(q), expected["g"])
    assert np.array_equal(robot.J_A(q), expected["J_A"])
    assert np.array_equal(robot.forward_dynamics(q, qd, tau), expected["fd"])
    monkeypatch.undo()
    monkeypatch.setattr(Robot, "_call", slow)
    batch = robot.forward_dynamics(Q, np.zeros((N, 6)), np.ones((N, 6)))
    assert np.array_equal(batch, expected["fd_batch"])


def test_from_dh_keeps_its_table_and_checks_gravity() -> None:
    import pinmodel

    table = pinmodel.load_dh("two_link_planar")
    robot = Robot.from_dh(table)
    assert robot.dh is table
    assert robot.gravity.flags.writeable is False
    with pytest.raises(InputError, match=r"^gravity must have shape \(3,\)"):
        Robot.from_dh(table, gravity=[0.0, -9.81])


def test_batches_take_the_batched_path_and_mix_with_single_vectors(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from pinmodel.robot import _PARALLEL_MIN

    robot = Robot.from_dh("puma560")
    q = robot.random_q(seed=4)
    Q = robot.random_q(_PARALLEL_MIN, seed=5)
    qd = np.full(6, 0.2)
    C_mixed = robot.C(Q[:3], qd)  # a batch of q with one qd
    assert C_mixed == pytest.approx(np.array([robot.C(Q[k], qd) for k in range(3)]), abs=1e-12)
    J, G = robot.J(q), robot.g(Q)
    monkeypatch.setattr(Robot, "_q_slow", lambda *a, **k: pytest.fail("slow path"))
    assert np.array_equal(robot.J(q), J)
    monkeypatch.undo()
    monkeypatch.setattr(Robot, "_call", lambda *a, **k: pytest.fail("per-sample path"))
    assert np.array_equal(robot.g(Q), G)  # exactly _PARALLEL_MIN: rneaInParallel


def test_inverse_dynamics_with_a_wrench_names_a_bad_qdd() -> None:
    robot = Robot.from_dh("two_link_planar")
    with pytest.raises(InputError, match=r"^qdd "):
        robot.inverse_dynamics(np.zeros(2), np.zeros(2), np.zeros(3), h_e=np.zeros(6))


def _two_link_with_a_nonphysical_link_2() -> str:
    """The library's two-link arm with link 2's yy moment made 1 (0 + 1 < 10: no body has
    these moments); the arm moves about z only, so its dynamics are the physical table's."""
    from pinmodel.library import resolve_dh

    text = resolve_dh("two_link_planar").read_text(encoding="utf-8")
    bad = text.replace(
        "inertia = { xx = 0.0, yy = 10.0, zz = 10.0 }",
        "inertia = { xx = 0.0, yy = 1.0, zz = 10.0 }",
    )
    assert bad != text
    return bad


def test_from_dh_passes_the_nonphysical_opt_in_and_names_the_table(rng) -> None:
    import warnings

    from pinmodel.dh import loads_dh
    from pinmodel.errors import NonPhysicalInertiaWarning, URDFError

    with pytest.warns(NonPhysicalInertiaWarning):
        table = loads_dh(_two_link_with_a_nonphysical_link_2(), path="np.toml",
                         allow_nonphysical=True)  # fmt: skip
    with pytest.raises(URDFError) as info:
        Robot.from_dh(table)  # a table holding them is refused without the opt-in
    assert str(info.value) == (
        "DH table two_link_planar: link 'link2' <inertial> <inertia>: inertia violates the "
        "triangle inequality: principal moment 10 > sum of the other two 1 kg m^2 (no mass "
        "distribution has these moments); to load published data as it is, pass "
        "allow_nonphysical=True (--allow-nonphysical)"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the table's loader has warned already: no second time
        robot = Robot.from_dh(table, allow_nonphysical=True)
    physical = Robot.from_dh("two_link_planar")
    for q in rng.uniform(-3.0, 3.0, size=(3, 2)):
        assert_close(robot.B(q), physical.B(q), 1e-12, 1e-12, what="B")


def test_from_dh_with_gravity_uses_it() -> None:
    robot = Robot.from_dh("two_link_planar", gravity=[0.0, 0.0, -9.81])  # g along -z0
    assert robot.gravity.tolist() == [0.0, 0.0, -9.81]
    assert robot.g(np.array([0.3, -0.4])) == pytest.approx([0.0, 0.0], abs=1e-12)  # planar arm


_CHAIN = (
    '<robot name="r"><link name="a"/><link name="b">{b}</link><link name="c">{c}</link>'
    '<joint name="{j1}" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>'
    '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
    '<joint name="j2" type="revolute"><parent link="b"/><child link="c"/>'
    '<origin xyz="1 0 0"/><axis xyz="0 0 1"/>'
    '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint></robot>'
)
_BODY = (
    '<inertial><mass value="1"/><origin xyz="0.5 0 0"/>'
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'
)


def test_a_link_frame_wins_over_a_joint_of_the_same_name() -> None:
    """Joint 1 is named 'c', like the link after joint 2: 'c' designates the link, whose
    origin is at (cos q1, sin q1, 0), not joint 1's frame at the base origin."""
    robot = Robot.from_urdf_string(_CHAIN.format(b=_BODY, c=_BODY, j1="c"), ee="c")
    q = np.array([0.7, -0.2])
    T = robot.fk(q, frame="c")
    assert T[:3, 3] == pytest.approx([math.cos(0.7), math.sin(0.7), 0.0], abs=1e-12)
    assert robot.fk(q)[:3, 3] == pytest.approx(T[:3, 3], abs=1e-15)


def test_a_singular_inertia_matrix_names_the_joint_that_moves_too_little() -> None:
    # link c: a point mass on joint 2's axis, which joint 2 turns without inertia
    point = (
        '<inertial><mass value="1"/>'
        '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>'
    )
    with pytest.raises(ModelError) as info:
        Robot.from_urdf_string(_CHAIN.format(b=_BODY, c=point, j1="j1"), ee="c")
    assert str(info.value) == (
        "<urdf text>: the inertia matrix B(q) is singular (smallest eigenvalue 0); joint 'j2' "
        "moves too little inertia: give its links an <inertial> or the joint an armature"
    )


@pytest.mark.parametrize(
    ("coulomb", "message"),
    [
        (([1.0, math.nan], [0.0, 0.0]), "F_s+ must be finite; F_s+[1] = nan"),
        (
            ([0.0, 0.0], "ab"),
            "F_s- must be numeric (real numbers) with shape (2,) or (N, 2) [N m or N]; got "
            "string data (str of dtype <U2)",
        ),
    ],
)
def test_coulomb_sides_are_named_in_their_errors(coulomb, message) -> None:
    model = Robot.from_dh("two_link_planar").model
    with pytest.raises(InputError) as info:
        Robot(model.copy(), coulomb=coulomb)
    assert str(info.value) == message


def test_the_common_calls_skip_the_look_ups(monkeypatch: pytest.MonkeyPatch) -> None:
    """J(q) of the end effector in the base frame and RNEA without a wrench go to Pinocchio
    without a frame look-up, a keyword check or the checked path."""
    import pinmodel.robot as robot_module

    robot = Robot.from_dh("puma560")
    q, qd, qdd = robot.random_q(seed=3), np.full(6, 0.3), np.full(6, -0.2)
    J, tau = robot.J(q), robot.inverse_dynamics(q, qd, qdd)

    def fail(*args, **kwargs):
        raise AssertionError("a look-up or the checked path was taken")

    monkeypatch.setattr(robot_module, "flag", fail)
    monkeypatch.setattr(Robot, "_frame_id", fail)
    monkeypatch.setattr(Robot, "_rnea_slow", fail)
    assert np.array_equal(robot.J(q), J)
    assert np.array_equal(robot.inverse_dynamics(q, qd, qdd), tau)
