"""Computed torque with a perfect model converges in a sampled loop, Coulomb friction included.

Issue 21: on example:z1 and example:xarm7 the law held F_s sgn(qd(t)) over the control period
while the plant's velocity changed sign inside it, so the plant met the opposite Coulomb torque
for the rest of the period: 2 F_s against the feedback at every attempt to cross qd = 0. A
joint of small inertia stayed caught near qd = 0 and the run ended 0.05-1.75 rad off (z1 and
xarm7 below, 1e-4 and 5e-5 s). The sampled law holds the friction's mean over the period
along the commanded velocity ramp qd + y s instead.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.control import ComputedTorque
from pinmodel.dh import load_dh
from pinmodel.dh.table import Friction
from pinmodel.robot import Robot
from pinmodel.simulate import simulate
from pinmodel.trajectory import Quintic

OMEGA = 20.0  # [rad/s]: Kp = omega^2, Kd = 2 omega (every joint critically damped)


def _asymmetric_arm() -> Robot:
    """two_link_planar with viscous and asymmetric Coulomb friction (F_s+ != F_s-)."""
    table = load_dh("two_link_planar")
    rows = list(table.rows)
    rows[0] = replace(rows[0], friction=Friction(0.3, coulomb_positive=2.0, coulomb_negative=0.5))
    rows[1] = replace(rows[1], friction=Friction(0.1, 0.7))
    return Robot.from_dh(replace(table, rows=tuple(rows)))


@pytest.mark.parametrize(
    ("qd", "y"),
    [
        ([0.01, -0.02], [-300.0, 250.0]),  # both joints reverse inside the period
        ([0.0, 0.0], [50.0, -80.0]),  # from rest: break-away in the direction of y
        ([0.0, 0.0], [0.0, 0.0]),  # at rest, nothing commanded: no friction
        ([0.3, -0.2], [-10.0, 5.0]),  # no sign change: the Coulomb term as sampled
        ([-0.004, 0.0], [100.0, 0.0]),  # one joint reverses, the other rests
    ],
)
def test_the_sampled_law_holds_the_mean_friction_of_the_period(qd, y):
    """tau(dt) - tau(no period) = mean of tau_f(qd + y s) over s in [0, h] - tau_f(qd), by
    midpoint quadrature of the robot's friction law (error <= (F_s+ + F_s-) / N per joint at
    one jump; exact for the viscous part, which is linear)."""
    robot = _asymmetric_arm()
    h = 1e-4
    qd, y = np.array(qd), np.array(y)
    q, q_d, qd_d = np.array([0.3, -0.4]), np.array([0.5, 0.1]), np.zeros(2)
    Kp, Kd = OMEGA**2, 2 * OMEGA
    qdd_d = y - Kp * (q_d - q) - Kd * (qd_d - qd)  # so that the law's y is the one above
    instantaneous = ComputedTorque(robot, Kp, Kd)(0.0, q, qd, q_d, qd_d, qdd_d)
    sampled = ComputedTorque(robot, Kp, Kd, dt=h)(0.0, q, qd, q_d, qd_d, qdd_d)
    N = 200_000
    s = (np.arange(N) + 0.5) / N * h
    mean = robot.friction(qd + s[:, None] * y).mean(axis=0)
    assert_close(sampled - instantaneous, mean - robot.friction(qd), atol=3.0 / N, what="hold")
    if np.all(qd * (qd + h * y) > 0):  # no sign change: the correction is viscous only
        # (to the rounding of the difference of two torques of ~1e2 N m)
        assert_close(sampled - instantaneous, 0.5 * h * robot.F_v * y, 1e-12, what="viscous")


def _kick_bound(robot: Robot, traj: Quintic, h: float) -> float:
    """2 dv / (e omega) with dv = h max_j sum_k |B^-1|_jk (F_s+ + F_s-)_k along the path.

    The fixed-step plant cannot place a velocity reversal inside its step: the step that
    crosses qd = 0 sees the Coulomb jump F_s+ + F_s- for at most h, a velocity error of at
    most dv (B^-1 spreads it over the joints). The critically damped loop turns a velocity
    error dv into a position error of at most dv t e^(-omega t) <= dv / (e omega); we allow
    two such kicks within a loop time constant (the crossing step and the one after)."""
    jump = np.asarray(robot.F_s_pos) + np.asarray(robot.F_s_neg)
    worst = max(
        float((np.abs(np.linalg.inv(robot.B(traj(t)[0]))) @ jump).max())
        for t in np.linspace(0.0, traj.duration, 41)
    )
    return 2.0 * h * worst / (math.e * OMEGA)


@pytest.mark.parametrize(
    ("name", "h"),
    [
        ("example:z1", 1e-4),
        # xarm7's wrist (B_77 = 1.4e-4 kg m^2, F_s = 1 N m): at 1e-4 s one step's Coulomb
        # error is 0.73 rad/s, more than the move's own joint speeds; at 5e-5 s it is resolved
        ("example:xarm7", 5e-5),
        ("puma560", 1e-4),  # a library DH arm (viscous and asymmetric Coulomb friction)
    ],
)
def test_perfect_model_computed_torque_converges(name: str, h: float) -> None:
    robot = Robot.load(name)
    assert np.any(robot.F_s_pos), "the case is about Coulomb friction"
    rng = np.random.default_rng(0)
    q_f = np.clip(rng.uniform(0.8 * robot.lower, 0.8 * robot.upper), -1.5, 1.5)
    traj = Quintic(np.zeros(robot.n), q_f, 2.0)
    run = simulate(
        robot,
        duration=2.5,
        dt=h,
        trajectory=traj,
        controller=ComputedTorque(robot, OMEGA**2, 2 * OMEGA),
        progress=False,
    )
    bound = _kick_bound(robot, traj, h)
    # measured with the held sgn(qd): z1 0.025 rad at the end (0.13 on the way), xarm7 0.054
    # (0.23), puma560 1.3e-4 (4.7e-3); with the period's mean: 5.6e-4, 5.0e-4, 1.9e-5
    assert np.abs(run.error[-1]).max() < bound, (np.abs(run.error[-1]), bound)
    assert np.abs(run.error).max() < bound, (np.abs(run.error).max(axis=0), bound)
