"""Default gains chosen from the robot (control.default_gains) and the plant-stiffness refusal.

Every expectation is computed here independently of the code under test: the closed-loop poles
from the characteristic polynomial (np.roots), kappa from SciPy's generalised eigensolver, the
computed-torque step response from its closed form, and the tracking-error bound of a PD loop
from the L1 norm of its impulse response.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from pinmodel import control, trajectory
from pinmodel.cli import main
from pinmodel.delta import Delta
from pinmodel.errors import InputError
from pinmodel.robot import Robot
from pinmodel.simulate import simulate

DATA = Path(__file__).parent / "data" / "gains"
SMALL = [str(DATA / "small_scara.toml"), str(DATA / "arm4.toml")]
# The library's DH tables with mass (the kinematics-only ones cannot be simulated).
LIBRARY = ["two_link_planar", "two_link_lagrange", "puma560", "ur5", "panda"]
K_DERIVATIVE = {"pid": 3.0, "pd": 2.0, "computed-torque": 2.0}


def _kappa(B: np.ndarray) -> float:
    """lambda_max(B^-1 diag b): the generalised eigenvalues of diag(b) v = lambda B v."""
    return float(scipy.linalg.eigh(np.diag(np.diag(B)), B, eigvals_only=True).max())


def _controller(robot, law: str, gains):
    if law == "pid":
        ff = control.gravity_feedforward(robot, desired=True)
        return control.PID(gains.Kp, gains.Ki, gains.Kd, feedforward=ff, n=robot.n)
    if law == "pd":
        return control.PDGravity(robot, gains.Kp, gains.Kd)
    return control.ComputedTorque(robot, gains.Kp, gains.Kd)


@pytest.mark.parametrize("law", ["pid", "pd"])
def test_poles_of_each_decoupled_joint_are_at_minus_omega(law):
    robot = Robot.load(SMALL[0])
    q0 = np.array([0.1, 0.2, 0.05, 0.0])
    gains = control.default_gains(robot, q0, law, 1e-3)
    omega = 2 * math.pi * gains.bandwidth_hz
    b = np.diag(robot.B(q0))
    for i in range(robot.n):
        # b s^3 + Kd s^2 + Kp s + Ki (PID) or b s^2 + Kd s + Kp (PD)
        coeffs = [b[i], gains.Kd[i], gains.Kp[i]] + ([gains.Ki[i]] if law == "pid" else [])
        roots = np.roots(coeffs)
        # a triple (double) root: np.roots splits it by ~eps^(1/3) relative
        assert np.abs(roots + omega).max() < 1e-4 * omega, (i, roots, omega)


def test_the_sampled_loop_cap_lowers_omega_to_rho_over_k_kappa_dt():
    robot = Robot.load(SMALL[1])  # the 4R arm: strong coupling, kappa ~ 11
    q0 = np.zeros(4)
    kappa = _kappa(robot.B(q0))
    assert kappa > 5.0
    for law, dt in (("pid", 1e-3), ("pd", 1e-3), ("pid", 5e-3)):
        gains = control.default_gains(robot, q0, law, dt)
        omega = 2 * math.pi * gains.bandwidth_hz
        cap = 0.5 / (K_DERIVATIVE[law] * kappa * dt)
        assert omega == pytest.approx(min(20.0, cap), rel=1e-9), (law, dt)
        # the fastest mode of the PD part, lambda_max(B^-1 Kd), is within the margin
        fastest = scipy.linalg.eigh(np.diag(gains.Kd), robot.B(q0), eigvals_only=True).max()
        assert fastest * dt <= 0.5 * (1 + 1e-9)
        assert ("lowered" in gains.note) == (cap < 20.0)
    ct = control.default_gains(robot, q0, "computed-torque", 1e-3)
    assert np.all(ct.Kp == 400.0)
    assert np.all(ct.Kd == 40.0)  # kappa = 1: the model cancels B
    faster = control.default_gains(robot, q0, "pd", 1e-3, bandwidth=5.0)
    assert 2 * math.pi * faster.bandwidth_hz == pytest.approx(5.0)


def test_computed_torque_default_follows_the_analytic_step_response():
    """Perfect model: e'' + 2 w e' + w^2 e = 0, so e(t) = (1 + w t) e^(-w t) e0 from rest."""
    robot = Robot.load(SMALL[0])
    q0 = np.array([0.0, 0.0, 0.02, 0.0])
    q_goal = np.array([0.2, -0.1, 0.06, 0.3])
    dt = 1e-4
    gains = control.default_gains(robot, q0, "computed-torque", dt)
    w = 2 * math.pi * gains.bandwidth_hz
    run = simulate(
        robot,
        duration=0.4,
        dt=dt,
        q0=q0,
        trajectory=trajectory.Cubic(q_goal, q_goal, 0.4),
        controller=_controller(robot, "computed-torque", gains),
        progress=False,
    )
    t = run.t[:, None]
    expected = (1 + w * t) * np.exp(-w * t) * (q_goal - q0)
    # zero-order hold over dt: the law lags by about dt/2, an error ~ w dt |e0| = 0.2 % of e0
    assert np.abs(run.error - expected).max() < 5 * w * dt * np.abs(q_goal - q0).max()


def _tracking(robot, q0, q1, law, dt=1e-3, duration=1.5):
    gains = control.default_gains(robot, q0, law, dt)
    run = simulate(
        robot,
        duration=duration,
        dt=dt,
        q0=q0,
        trajectory=trajectory.Quintic(q0, q1, 1.0),
        controller=_controller(robot, law, gains),
        progress=False,
    )
    return run, 2 * math.pi * gains.bandwidth_hz


def _bound(law: str, q0, q1, omega: float) -> float:
    """A decoupled PD loop b e'' + 2 b w e' + b w^2 e = b qdd_d has the impulse response
    t e^(-w t), of L1 norm 1/w^2, so |e| <= max|qdd_d| / w^2 (a quintic over 1 s peaks at
    10/sqrt(3) |q1 - q0|). The coupling through B's off-diagonal terms and C is not in that
    model: the bound allows a factor 25 (the 4R arm, kappa = 11, reaches 17). Computed torque
    with a perfect model cancels the dynamics: only the hold and Coulomb friction remain."""
    if law == "computed-torque":
        return 5e-3
    qdd_max = 10 / math.sqrt(3) * np.abs(np.asarray(q1) - np.asarray(q0)).max()
    return 25.0 * qdd_max / omega**2


@pytest.mark.parametrize("name", SMALL + LIBRARY)
@pytest.mark.parametrize("law", ["pid", "pd", "computed-torque"])
def test_default_gains_track_on_every_robot_with_mass(name, law):
    robot = Robot.load(name)
    q0 = np.clip(np.zeros(robot.n), robot.lower, robot.upper)
    q1 = np.clip(q0 + 0.3, robot.lower, robot.upper)
    run, omega = _tracking(robot, q0, q1, law)
    assert run.meta["stopped"] is None
    assert np.isfinite(run.q).all()
    assert np.abs(run.error).max() <= _bound(law, q0, q1, omega)
    assert np.abs(run.error[-1]).max() < 0.02  # after 0.5 s of hold


@pytest.mark.parametrize("name", ["rl5_delta", "clavel_delta"])
@pytest.mark.parametrize("law", ["pid", "pd", "computed-torque"])
def test_default_gains_track_on_the_delta(name, law):
    delta = Delta.load(name)
    q0 = delta.home()
    q1 = q0 + 0.2
    run, omega = _tracking(delta, q0, q1, law, duration=1.2)
    assert run.meta["stopped"] is None
    assert np.abs(run.error).max() <= _bound(law, q0, q1, omega)


def test_old_fixed_gains_diverge_where_the_defaults_do_not():
    """The report's case: Kp 1000, Kd 50 on the SCARA's 0.05 kg wrist (b ~ 1e-5 kg m^2) puts
    a pole at Kd/b ~ 5e6 1/s, far outside RK4's region at dt = 1 ms."""
    robot = Robot.load(SMALL[0])
    q0, q1 = np.zeros(4), np.full(4, 0.05)
    old = control.PID(1000.0, 0.0, 50.0, n=4)
    run = simulate(
        robot, duration=0.2, q0=q0, trajectory=trajectory.Quintic(q0, q1, 0.1), controller=old
    )
    assert run.meta["stop_reason"] == "non-finite"
    new, _ = _tracking(robot, q0, q1, "pid", duration=0.2)
    assert new.meta["stopped"] is None


def test_plant_stiffness_refused_for_xarm7_at_1ms_not_at_1e_4():
    """xarm7's joint 7: F_v = 2 N m s/rad on b = 1.4e-4 kg m^2, a friction mode at ~1.4e4 1/s:
    lambda dt = 14 at 1 ms (RK4 diverges open loop), 1.4 at 1e-4 s (within the margin 2)."""
    robot = Robot.load("example:xarm7")
    q0 = np.zeros(robot.n)
    rate = scipy.linalg.eigh(np.diag(robot.F_v), robot.B(q0), eigvals_only=True).max()
    assert 1e4 < rate < 2e4
    with pytest.raises(
        InputError, match=r"stiff for dt = 0\.001 s.*'joint7'.*--integrator adaptive"
    ):
        control.check_plant_step(robot, q0, 1e-3)
    with pytest.raises(InputError, match="stiff"):
        simulate(robot, duration=0.01, dt=1e-3, q0=q0)
    control.check_plant_step(robot, q0, 1e-4)
    control.check_plant_step(robot, q0, 1e-3, "adaptive")
    assert simulate(robot, duration=0.002, dt=1e-4, q0=q0).meta["stopped"] is None


def test_cli_simulate_refuses_the_stiff_plant_in_one_line(tmp_path, capsys):
    out = tmp_path / "x.npz"
    assert main(["simulate", "example:xarm7", "--duration", "0.01", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "joint7" in err[0]
    assert "--dt" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_help_shows_every_default_with_units(capsys):
    assert main(["simulate", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for literal in (
        "default 20 rad/s",
        "3.18 Hz",
        "k omega kappa dt_c <= 0.5",
        "Kp = 3 b omega^2 [N m/rad]",
        "Ki = b omega^3 [N m/(rad s)]",
        "Kd = 3 b omega [N m s/rad]",
        "Kp = b omega^2 [N m/rad], Kd = 2 b omega [N m s/rad]",
        "Kp = omega^2 = 400 [1/s^2], Kd = 2 omega = 40 [1/s]",
        "plus g(q_d)",
        "exceeds 2 (rk4) or 1 (euler)",
        "integration step [s] (default 1e-3)",
        "3 simulate: stopped on a non-finite state",
        "4 simulate --limits stop",
        "130 interrupted",
    ):
        assert literal in text, literal


def test_cli_prints_the_gains_it_used(tmp_path, capsys):
    out = tmp_path / "a.npz"
    argv = ["simulate", SMALL[1], "--controller", "pid", "--q1", "0.3", "--duration", "0.3"]
    assert main([*argv, "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "pid gains (from the robot: every closed-loop pole at" in text
    assert "lowered from 20 rad/s" in text
    assert "plus gravity feed-forward g(q_d)" in text
    assert main([*argv, "--kp", "10", "-o", str(out), "--force"]) == 0
    assert "--kp given" in capsys.readouterr().out
