"""A robot of one joint (n = 1) goes through every command and every batched call.

Pinocchio hands a one-joint model's batch results and Jacobian columns back as vectors, which
broadcast wrongly against (N, 1); these tests pin each path against the one-configuration
calls, and each command's exit code.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pinmodel.cli import main
from pinmodel.robot import Robot

ONE = """\
[robot]
name = "one_{kind}"
convention = "standard"
gravity = [0.0, -9.81, 0.0]

[[link]]
type = "{kind}"
a = 0.5
alpha = {alpha}
{free} = 0

[link.inertial]
mass = 2.0
com = [-0.25, 0.0, 0.0]
inertia = {{ xx = 0.01, yy = 0.05, zz = 0.05 }}

[link.friction]
viscous = 0.1
coulomb = 0.2

[link.motor]
rotor_inertia = 0.001
gear_ratio = 10.0

[link.limits]
lower = -2.0
upper = 2.0
"""


@pytest.fixture(params=["revolute", "prismatic"])
def one(request, tmp_path) -> Path:
    kind = request.param
    path = tmp_path / f"one_{kind}.toml"
    # prismatic: the joint slides along z0, tilted off the vertical so gravity loads it
    alpha, free = ("0", "d") if kind == "revolute" else ("0.3", "theta")
    path.write_text(ONE.format(kind=kind, alpha=alpha, free=free))
    return path


def test_batched_calls_equal_the_one_configuration_calls(one):
    robot = Robot.from_dh(str(one))
    rng = np.random.default_rng(0)
    N = 100  # beyond the length that goes to Pinocchio's parallel calls
    Q, QD, QDD = (rng.uniform(-1.5, 1.5, (N, 1)) for _ in range(3))
    tau = robot.inverse_dynamics(Q, QD, QDD)
    assert tau.shape == (N, 1)
    expected = np.array(
        [robot.inverse_dynamics(q, qd, qdd) for q, qd, qdd in zip(Q, QD, QDD, strict=True)]
    )
    np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12)
    g = robot.g(Q)
    assert g.shape == (N, 1)
    np.testing.assert_allclose(g, [robot.g(q) for q in Q], rtol=1e-12, atol=1e-12)
    qdd = robot.forward_dynamics(Q, QD, tau)
    assert qdd.shape == (N, 1)
    np.testing.assert_allclose(qdd, QDD, rtol=1e-9, atol=1e-9)  # ABA inverts RNEA


def test_every_command_takes_a_one_joint_robot(one, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    table = str(one)
    assert main(["info", table]) == 0
    for samples in ("1", "100"):
        assert main(["check", table, "--samples", samples]) == 0, capsys.readouterr().out
    for controller in ("pid", "pd-gravity", "computed-torque", "none"):
        argv = ["simulate", table, "--duration", "0.05", "--q1", "0.2", "-o", "r.npz"]
        assert main([*argv, "--controller", controller, "--force"]) == 0
    assert main(["symbolic", table, "--what", "B,C,g,tau,Y,base"]) == 0
    assert main(["dh2urdf", table, "-o", "one.urdf"]) == 0
    assert main(["urdf2dh", "one.urdf", "-o", "back.toml"]) == 0
    assert main(["view", table, "--html", "one.html"]) == 0
    Path("s.toml").write_text(
        "[study]\nduration = 0.05\nq1 = 0.2\n[grid]\nbandwidth = [10.0, 20.0]\n"
    )
    assert main(["sweep", table, "--config", "s.toml", "-o", "s.csv"]) == 0
    capsys.readouterr()
    # the round trip kept the joint: same g and B at a few positions
    first, back = Robot.from_dh(table), Robot.from_dh("back.toml")
    for q in (np.array([-0.7]), np.array([0.4]), np.array([1.1])):
        np.testing.assert_allclose(back.g(q), first.g(q), atol=1e-12)
        np.testing.assert_allclose(back.B(q), first.B(q), atol=1e-12)


def test_a_batch_of_one_joint_runs_equals_the_single_runs(one):
    from pinmodel import control, trajectory
    from pinmodel.batch import simulate_batch
    from pinmodel.simulate import simulate

    robot = Robot.from_dh(str(one))
    ref = trajectory.Quintic(np.zeros(1), np.array([0.3]), 0.1)

    def controller(kp):
        return control.ComputedTorque(robot, np.array([kp]), np.array([2 * np.sqrt(kp)]))

    kps = (100.0, 400.0)
    batch = simulate_batch(robot, duration=0.1, dt=1e-3, q0=np.zeros(1), trajectory=ref,
                           controller=[controller(k) for k in kps])  # fmt: skip
    for r, kp in enumerate(kps):
        single = simulate(robot, duration=0.1, dt=1e-3, q0=np.zeros(1), trajectory=ref,
                          controller=controller(kp))  # fmt: skip
        np.testing.assert_allclose(batch[r].q, single.q, rtol=0, atol=1e-12)
