"""The Robot facade: inputs, book identities, finite differences, batches."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from pinmodel import spatial
from pinmodel.errors import InputError, ModelError, NotFoundError, SingularityError
from pinmodel.robot import Robot

ROBOTS = ["puma560", "ur5_dh", "panda_dh", "two_link_planar", "ur5", "panda", "kinova"]


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request) -> Robot:
    name = request.param
    if name.endswith("_dh"):
        return Robot.from_dh(name.removesuffix("_dh"))
    if name in ("puma560", "two_link_planar"):
        return Robot.from_dh(name)
    return Robot.from_example(name)


def _state(robot: Robot, rng: np.random.Generator):
    q = robot.random_q(seed=rng)
    qd = rng.normal(size=robot.n)
    qdd = rng.normal(size=robot.n)
    return q, qd, qdd


def test_B_symmetric_positive_definite(robot, rng):
    for _ in range(5):
        B = robot.B(robot.random_q(seed=rng))
        assert_close(B, B.T, 1e-12, what="B - B^T")
        assert np.linalg.eigvalsh(B)[0] > 0


def test_rnea_equals_lagrange_form(robot, rng):
    """tau = B qdd + C qd + F_v qd + F_s sgn(qd) + g (book eq. 7.82 + 7.83)."""
    for _ in range(5):
        q, qd, qdd = _state(robot, rng)
        tau = robot.inverse_dynamics(q, qd, qdd)
        # eq. 7.83 by hand, not _friction: F_s+ for qd > 0, -F_s- for qd < 0
        friction = (
            robot.F_v * qd
            + np.where(qd > 0, robot.F_s_pos, 0.0)
            - np.where(qd < 0, robot.F_s_neg, 0.0)
        )
        expected = robot.B(q) @ qdd + robot.C(q, qd) @ qd + friction + robot.g(q)
        assert_close(tau, expected, 1e-9, 1e-9, what="RNEA vs B, C, g")
        assert_close(robot.n_(q, qd), expected - robot.B(q) @ qdd, 1e-9, 1e-9, what="n(q, qd)")


def test_aba_inverts_rnea(robot, rng):
    for _ in range(5):
        q, qd, qdd = _state(robot, rng)
        tau = robot.inverse_dynamics(q, qd, qdd)
        assert_close(robot.forward_dynamics(q, qd, tau), qdd, 1e-8, 1e-8, what="ABA(RNEA)")
        h = rng.normal(size=6)
        tau_h = robot.inverse_dynamics(q, qd, qdd, h_e=h)
        assert_close(tau_h - tau, robot.J(q).T @ h, 1e-9, 1e-9, what="J^T h_e term")
        assert_close(robot.forward_dynamics(q, qd, tau_h, h_e=h), qdd, 1e-8, 1e-8, what="ABA h")


def test_Bdot_minus_2C_skew_symmetric(robot, rng):
    """N = Bdot - 2C is skew-symmetric (book eq. 7.49); Bdot by central differences along qd
    (step 1e-6: truncation O(1e-12) relative, rounding O(1e-10))."""
    q, qd, _ = _state(robot, rng)
    h = 1e-6
    Bdot = (robot.B(robot_clip(robot, q + h * qd)) - robot.B(robot_clip(robot, q - h * qd))) / (
        2 * h
    )
    N = Bdot - 2 * robot.C(q, qd)
    scale = max(1.0, float(np.abs(Bdot).max()))
    assert_close(N + N.T, np.zeros_like(N), 1e-6 * scale, what="N + N^T")


def robot_clip(robot: Robot, q: np.ndarray) -> np.ndarray:
    return q  # limits are not enforced by the dynamics: finite differences may step outside


def test_J_by_finite_differences(robot, rng):
    """Columns of J_P are dp_e/dq_i; J_O from dR R^T (central differences, step 1e-6)."""
    q = robot.random_q(seed=rng)
    J = robot.J(q)
    h = 1e-6
    for i in range(robot.n):
        e = np.zeros(robot.n)
        e[i] = h
        Tp, Tm = robot.fk(q + e), robot.fk(q - e)
        assert_close(J[:3, i], (Tp[:3, 3] - Tm[:3, 3]) / (2 * h), 1e-7, what=f"J_P col {i}")
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h)
        omega = spatial.unskew((dR @ robot.fk(q)[:3, :3].T - (dR @ robot.fk(q)[:3, :3].T).T) / 2)
        assert_close(J[3:, i], omega, 1e-7, what=f"J_O col {i}")


def test_local_jacobian(robot, rng):
    q = robot.random_q(seed=rng)
    R = robot.fk(q)[:3, :3]
    J = robot.J(q)
    J_e = robot.J(q, local=True)
    assert_close(J_e[:3], R.T @ J[:3], 1e-12, what="J^e_P")
    assert_close(J_e[3:], R.T @ J[3:], 1e-12, what="J^e_O")


@pytest.mark.parametrize("rep", ["zyz", "rpy"])
def test_J_A_by_finite_differences(robot, rep, rng):
    """J_A columns are d[p_e; phi_e]/dq_i (central differences, step 1e-6)."""
    if robot.name == "two_link_planar" and rep == "zyz":
        # a planar arm keeps z_e parallel to z_0: theta = 0 always, the ZYZ singularity
        with pytest.raises(SingularityError):
            robot.J_A(robot.random_q(seed=rng), rep)
        return
    for _ in range(20):  # random samples avoid the singularity almost surely; retry if not
        q = robot.random_q(seed=rng)
        try:
            J_A = robot.J_A(q, rep)
            break
        except SingularityError:
            continue
    else:
        raise AssertionError("20 random samples all at a representation singularity")
    h = 1e-6
    for i in range(robot.n):
        e = np.zeros(robot.n)
        e[i] = h
        dphi = (robot.euler(q + e, rep) - robot.euler(q - e, rep)) / (2 * h)
        dphi = (dphi + math.pi / h) % (2 * math.pi / h) - math.pi / h  # unwrap a 2 pi jump
        assert_close(J_A[3:, i], dphi, 1e-6, what=f"J_A {rep} col {i}")


def test_J_A_singularity_is_an_error():
    robot = Robot.from_dh("spherical_wrist")
    with pytest.raises(SingularityError, match="ZYZ representation singularity"):
        robot.J_A(np.zeros(3), "zyz")


def test_J_dot_by_finite_differences(robot, rng):
    q, qd, _ = _state(robot, rng)
    h = 1e-6
    fd = (robot.J(q + h * qd) - robot.J(q - h * qd)) / (2 * h)
    assert_close(robot.J_dot(q, qd), fd, 1e-6, 1e-6, what="Jdot")


def test_gravity_is_gradient_of_potential(robot, rng):
    q = robot.random_q(seed=rng)
    h = 1e-6
    grad = np.array(
        [
            (robot.potential_energy(q + h * e) - robot.potential_energy(q - h * e)) / (2 * h)
            for e in np.eye(robot.n)
        ]
    )
    assert_close(robot.g(q), grad, 1e-6, 1e-7, what="g = dU/dq")


def test_statics_by_virtual_work(robot, rng):
    """h^T v_e = tau^T qd for tau = J^T h (book sec. 3.8)."""
    q, qd, _ = _state(robot, rng)
    h = rng.normal(size=6)
    tau = robot.joint_torques(q, h)
    assert math.isclose(h @ robot.ee_velocity(q, qd), tau @ qd, rel_tol=1e-12, abs_tol=1e-12)


def test_regressor_linear_in_parameters(robot, rng):
    q, qd, qdd = _state(robot, rng)
    Y = robot.regressor(q, qd, qdd)
    assert_close(Y @ robot.parameters(), robot.inverse_dynamics(q, qd, qdd), 1e-9, 1e-9)


def _joint_frame_poses(robot: Robot, q: np.ndarray) -> list[np.ndarray]:
    """T_b^i of the frame of each joint i (where Pinocchio holds body i's inertia), by name
    from fk_all."""
    poses = robot.fk_all(q)
    out = []
    for jid in range(1, robot.model.njoints):
        name = robot.model.names[jid]
        frame = robot.model.frames[robot.frame_id(name)]
        assert frame.parentJoint == jid, name
        assert frame.placement.isIdentity(), name
        out.append(poses[name])
    return out


def test_kinetic_energy(robot, rng):
    """T = sum_i 1/2 (m_i v_Ci^T v_Ci + w_i^T R_i I_i R_i^T w_i) + 1/2 sum_k I_a,k qd_k^2
    (book eq. 7.14-7.16, rotor as armature), with each link's v_C and w from central
    differences of its pose along qd (step 1e-6: truncation ~1e-12, rounding ~1e-10, rel.)."""
    q, qd, _ = _state(robot, rng)
    h = 1e-6
    plus, minus = _joint_frame_poses(robot, q + h * qd), _joint_frame_poses(robot, q - h * qd)
    here = _joint_frame_poses(robot, q)
    expected = 0.5 * float(robot.armature @ qd**2)
    for jid, (Tp, Tm, T) in enumerate(zip(plus, minus, here, strict=True), start=1):
        inertia = robot.model.inertias[jid]
        m, c, I_local = inertia.mass, inertia.lever, inertia.inertia  # about C, frame i
        v_C = (Tp[:3, :3] @ c + Tp[:3, 3] - Tm[:3, :3] @ c - Tm[:3, 3]) / (2 * h)
        W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T[:3, :3].T  # Rdot R^T = [w]x
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        expected += 0.5 * m * v_C @ v_C + 0.5 * w @ T[:3, :3] @ I_local @ T[:3, :3].T @ w
    assert math.isclose(robot.kinetic_energy(q, qd), expected, rel_tol=1e-7, abs_tol=1e-12)
    Q = np.stack([q, q])
    assert_close(robot.kinetic_energy(Q, np.stack([qd, -qd])), [expected] * 2, 1e-12, 1e-7)


def test_batches_equal_loops(robot, rng):
    Q = robot.random_q(70, rng)  # > 64: the parallel RNEA/ABA path
    QD = rng.normal(size=Q.shape)
    QDD = rng.normal(size=Q.shape)
    TAU = robot.inverse_dynamics(Q, QD, QDD)
    for k in (0, 33, 69):
        assert_close(robot.B(Q)[k], robot.B(Q[k]), 0.0, what="batch B")
        assert_close(robot.g(Q)[k], robot.g(Q[k]), 0.0, what="batch g")
        assert_close(robot.fk(Q)[k], robot.fk(Q[k]), 0.0, what="batch fk")
        assert_close(robot.J(Q)[k], robot.J(Q[k]), 0.0, what="batch J")
        assert_close(TAU[k], robot.inverse_dynamics(Q[k], QD[k], QDD[k]), 1e-10, 1e-12)
        assert_close(robot.forward_dynamics(Q, QD, TAU)[k], QDD[k], 1e-7, 1e-7, what="batch ABA")
    assert robot.C(Q[:3], QD[:3]).shape == (3, robot.n, robot.n)


def test_results_are_fresh(robot, rng):
    q1, q2 = robot.random_q(seed=rng), robot.random_q(seed=rng)
    B1 = robot.B(q1)
    saved = B1.copy()
    robot.B(q2)
    assert np.array_equal(B1, saved)
    T1 = robot.fk(q1)
    saved = T1.copy()
    robot.fk(q2)
    assert np.array_equal(T1, saved)


def test_inputs_are_converted_or_refused(robot):
    n = robot.n
    q = np.linspace(-0.5, 0.5, n)
    B = robot.B(q)
    assert_close(robot.B(q.tolist()), B, 0.0, what="list input")
    assert_close(robot.B(q.astype(">f8")), B, 0.0, what="big-endian input")
    assert_close(robot.B(q.astype(np.float32)), robot.B(q.astype(np.float32).astype(float)), 0.0)
    strided = np.zeros(2 * n)
    strided[::2] = q
    assert_close(robot.B(strided[::2]), B, 0.0, what="strided input")
    bad = q.copy()
    bad[n - 1] = np.nan
    with pytest.raises(InputError, match=rf"q must be finite; q\[{n - 1}\] = nan"):
        robot.B(bad)
    with pytest.raises(InputError, match="finite"):
        robot.inverse_dynamics(q, q, np.full(n, np.inf))
    with pytest.raises(InputError, match=rf"shape \({n},\)"):
        robot.g(np.zeros(n + 1))
    with pytest.raises(InputError, match=rf"shape \({n},\)"):
        robot.J(np.zeros((2, 2, n)))
    with pytest.raises(InputError, match="numeric"):
        robot.fk(["a"] * n)
    with pytest.raises(InputError, match="first dimension"):
        robot.inverse_dynamics(np.zeros((3, n)), np.zeros((4, n)), np.zeros((3, n)))
    with pytest.raises(NotFoundError, match="frames: ") as info:
        robot.fk(q, frame="no_such_frame")
    assert robot.ee in str(info.value)
    with pytest.raises(InputError, match="rep must be"):
        robot.J_A(q, rep="zxz")


def _kinova_revolute() -> Robot:
    """kinova with its continuous joints written as revolute ones (their +-2 pi limits are in
    the file): another Pinocchio joint model (nq = 1), the same kinematics and dynamics."""
    from pinmodel.library import example_robot

    path, _, ee = example_robot("kinova")
    text = path.read_text().replace('type="continuous"', 'type="revolute"')
    return Robot.from_urdf_string(text, ee=ee)


def test_continuous_joints_take_one_angle(rng):
    """fk, J, B, g and RNEA of the continuous-joint kinova equal those of the same URDF with
    revolute joints (two Pinocchio joint models, no shared conversion), also past +-pi."""
    robot, revolute = Robot.from_example("kinova"), _kinova_revolute()
    assert robot.model.nq == robot.n + 3
    assert revolute.model.nq == revolute.n == robot.n
    assert robot.continuous_joints == (0, 3, 5)
    assert revolute.continuous_joints == ()
    for q in [np.linspace(-1, 1, robot.n), rng.uniform(-6, 6, robot.n)]:
        qd, qdd = rng.normal(size=robot.n), rng.normal(size=robot.n)
        assert_close(robot.fk(q), revolute.fk(q), 1e-12, what="fk")
        assert_close(robot.J(q), revolute.J(q), 1e-12, what="J")
        assert_close(robot.B(q), revolute.B(q), 1e-12, 1e-12, what="B")
        assert_close(robot.g(q), revolute.g(q), 1e-12, 1e-12, what="g")
        tau = robot.inverse_dynamics(q, qd, qdd)
        assert_close(tau, revolute.inverse_dynamics(q, qd, qdd), 1e-10, 1e-12, what="RNEA")
        assert_close(robot.forward_dynamics(q, qd, tau), qdd, 1e-8, 1e-8, what="ABA")
    Q = rng.uniform(-6, 6, (3, robot.n))
    assert_close(robot.fk(Q), revolute.fk(Q), 1e-12, what="batch fk")


def test_to_pinocchio_layout():
    """(cos, sin) in place of each continuous joint's angle (joints 0, 3 and 5 of kinova),
    written out by hand; a fresh array also when no joint is continuous."""
    robot = Robot.from_example("kinova")
    q = np.array([0.3, -0.2, 0.1, 2.5, 0.7, -3.0])
    c, s = math.cos, math.sin
    expected = [c(0.3), s(0.3), -0.2, 0.1, c(2.5), s(2.5), 0.7, c(-3.0), s(-3.0)]
    assert_close(robot.to_pinocchio(q), expected, 0.0, what="to_pinocchio")
    revolute = _kinova_revolute()
    config = revolute.to_pinocchio(q)
    assert_close(config, q, 0.0, what="revolute to_pinocchio")


def test_continuous_robot_refuses_a_pinocchio_configuration():
    """q has one angle per continuous joint: a vector of Pinocchio's nq entries is an error,
    not a configuration read silently."""
    robot = Robot.from_example("kinova")
    with pytest.raises(InputError, match=rf"shape \({robot.n},\)"):
        robot.B(np.zeros(robot.model.nq))


def test_non_finite_input_named_through_output_checks(robot):
    """RNEA/ABA check their inputs through the output; the error still names the input."""
    n = robot.n
    q, qd = np.zeros(n), np.zeros(n)
    for k in range(n):
        bad = np.zeros(n)
        bad[k] = np.nan
        with pytest.raises(InputError, match=rf"qd must be finite; qd\[{k}\] = nan"):
            robot.inverse_dynamics(q, bad, qd)
        with pytest.raises(InputError, match=rf"q must be finite; q\[{k}\] = nan"):
            robot.inverse_dynamics(bad, qd, qd)
        if not robot.kinematic_only:
            with pytest.raises(InputError, match=rf"tau must be finite; tau\[{k}\] = nan"):
                robot.forward_dynamics(q, qd, bad)


def test_floating_base_refused():
    from pinmodel.library import example_robot

    path = example_robot("ur5")[0]
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    with pytest.raises(ModelError, match="floating base is not supported"):
        Robot(model)


def test_dh_robot_carries_motor_and_friction():
    robot = Robot.from_dh("puma560")
    from pinmodel.dh import load_dh

    table = load_dh("puma560")
    for k, row in enumerate(table.rows):
        assert robot.armature[k] == pytest.approx(row.motor.armature, rel=1e-12)
        assert robot.F_v[k] == pytest.approx(row.friction.viscous, rel=1e-12)
    assert_close(robot.gravity, table.gravity, 0.0)
    assert robot.ee == "tool"
    assert "frame3" in robot.frame_names


def test_kinematic_only_robot():
    robot = Robot.from_dh("three_link_planar")
    assert robot.kinematic_only
    q = np.array([0.1, 0.2, 0.3])
    assert_close(robot.B(q), np.zeros((3, 3)), 0.0)
    with pytest.raises(ModelError, match="no mass"):
        robot.forward_dynamics(q, q, q)


def test_effort_and_velocity_limits_from_the_table():
    from pinmodel.dh import load_dh

    table = load_dh("ur5")
    robot = Robot.from_dh(table)
    assert_close(robot.effort_limit, [r.joint_limits.effort for r in table.rows], 0.0)
    assert_close(robot.velocity_limit, [r.joint_limits.velocity for r in table.rows], 0.0)


_FRICTION_URDF = """<robot name="two_link_friction">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.2 0 0"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.15 0 0.05"/><mass value="0.8"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/></inertial></link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>{d1}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>{d2}</joint>
  <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>"""


def _friction_robots() -> tuple[Robot, Robot]:
    """The same two links with F_v = [0.3, 0.7], F_s = [0.2, 0.5], and without friction."""
    with_friction = _FRICTION_URDF.format(
        d1='<dynamics damping="0.3" friction="0.2"/>', d2='<dynamics damping="0.7" friction="0.5"/>'
    )
    return (
        Robot.from_urdf_string(with_friction, ee="tool"),
        Robot.from_urdf_string(_FRICTION_URDF.format(d1="", d2=""), ee="tool"),
    )


def test_friction_hand_values(rng):
    """F_v qd + F_s sgn(qd) at qd = [0.4, -0.9]: [0.3 0.4 + 0.2, -0.7 0.9 - 0.5] =
    [0.32, -1.13] (by hand); zero at rest; RNEA adds it, ABA takes it off (the same robot
    without <dynamics> is the other side)."""
    robot, frictionless = _friction_robots()
    qd = np.array([0.4, -0.9])
    assert_close(robot.friction(qd), [0.32, -1.13], 1e-15, what="friction")
    assert_close(robot.friction(np.stack([qd, -qd])), [[0.32, -1.13], [-0.32, 1.13]], 1e-15)
    assert_close(robot.friction(np.zeros(2)), [0.0, 0.0], 0.0, what="friction at rest")
    assert_close(robot.friction([0.0, 2.0]), [0.0, 1.9], 1e-15, what="one joint at rest")
    q, qdd = np.array([0.5, -0.3]), np.array([1.2, -0.4])
    tau = robot.inverse_dynamics(q, qd, qdd)
    assert_close(tau - frictionless.inverse_dynamics(q, qd, qdd), [0.32, -1.13], 1e-12)
    assert_close(robot.n_(q, qd) - frictionless.n_(q, qd), [0.32, -1.13], 1e-12, what="n")
    assert_close(robot.forward_dynamics(q, qd, tau), qdd, 1e-10, what="ABA with friction")
    Q, QD = np.stack([q, q]), np.stack([qd, -qd])
    tau_batch = robot.inverse_dynamics(Q, QD, np.stack([qdd, qdd]))
    free = frictionless.inverse_dynamics(Q, QD, np.stack([qdd, qdd]))
    assert_close(tau_batch - free, [[0.32, -1.13], [-0.32, 1.13]], 1e-12, what="batch RNEA")
    assert_close(robot.forward_dynamics(Q, QD, tau_batch), [qdd, qdd], 1e-10, what="batch ABA")


def test_friction_is_dissipative(rng):
    """The friction power qd . (F_v qd + F_s sgn(qd)) >= 0 for every qd: a sign error on
    either term makes it negative somewhere."""
    robot, _ = _friction_robots()
    QD = rng.normal(size=(200, 2)) * np.array([[0.05], [3.0]]).repeat(100, axis=0)
    power = np.einsum("ki,ki->k", QD, robot.friction(QD))
    assert (power > 0).all(), power.min()


def test_batched_statics_equal_the_loop(rng):
    """joint_torques on (N, n) q with (N, 6) h, (N, n) q with one h, and one q with (N, 6) h,
    each row against tau = J(q_k)^T h_k of the single path, and the virtual-work identity
    h . (J qd) = tau . qd per row."""
    robot = Robot.from_dh("puma560")
    Q = robot.random_q(4, rng)
    H = rng.normal(size=(4, 6))
    QD = rng.normal(size=Q.shape)
    cases = [(Q, H), (Q, H[0]), (Q[0], H)]
    for q_in, h_in in cases:
        tau = robot.joint_torques(q_in, h_in)
        assert tau.shape == (4, robot.n)
        for k in range(4):
            q_k = q_in[k] if q_in.ndim == 2 else q_in
            h_k = h_in[k] if h_in.ndim == 2 else h_in
            assert_close(tau[k], robot.J(q_k).T @ h_k, 1e-12, 1e-12, what="batch statics")
            power = h_k @ (robot.J(q_k) @ QD[k])
            assert math.isclose(tau[k] @ QD[k], power, rel_tol=1e-12, abs_tol=1e-12)


def test_locking_a_continuous_joint(rng):
    """kinova with continuous joint 1 locked at 0.7 rad ((cos, sin) in Pinocchio) is the full
    robot with q_1 = 0.7: fk, J without column 1, and B without row and column 1."""
    full = Robot.from_example("kinova")
    locked = Robot.from_example("kinova", locked={"j2s6s200_joint_1": 0.7})
    assert locked.n == full.n - 1
    assert locked.continuous_joints == (2, 4)
    for _ in range(3):
        q = locked.random_q(seed=rng)
        q_full = np.concatenate([[0.7], q])
        assert_close(locked.fk(q), full.fk(q_full), 1e-12, what="fk")
        assert_close(locked.J(q), full.J(q_full)[:, 1:], 1e-12, what="J")
        assert_close(locked.B(q), full.B(q_full)[1:, 1:], 1e-12, 1e-12, what="B")
    with pytest.raises(InputError, match="finite"):
        Robot.from_example("kinova", locked={"j2s6s200_joint_1": math.nan})


def test_equal_joint_limits_fix_the_joint():
    """lower == upper is a valid (degenerate) range: accepted by the URDF validation and a DH
    row, and random_q returns exactly that value."""
    from pinmodel.dh.table import JointLimits

    text = _FRICTION_URDF.format(d1="", d2="").replace(
        '<limit lower="-3" upper="3" effort="10" velocity="2"/></joint>\n  <joint name="tool',
        '<limit lower="0.25" upper="0.25" effort="10" velocity="2"/></joint>\n  <joint name="tool',
    )
    robot = Robot.from_urdf_string(text, ee="tool")
    assert_close(robot.lower, [-3.0, 0.25], 0.0, what="lower")
    assert_close(robot.upper, [3.0, 0.25], 0.0, what="upper")
    Q = robot.random_q(20, seed=3)
    assert (Q[:, 1] == 0.25).all()
    assert np.ptp(Q[:, 0]) > 0
    limits = JointLimits(lower=-0.5, upper=-0.5)
    assert limits.lower == limits.upper == -0.5
    with pytest.raises(ModelError, match="lower"):
        JointLimits(lower=-0.5, upper=-0.5 - 1e-12)
