"""simulate() refuses each malformed per-run input with one InputError, as simulate_batch
does (the same checks), before any step: no NumPy broadcast error from inside the loop."""

from __future__ import annotations

import numpy as np
import pytest

from pinmodel import control, trajectory
from pinmodel.errors import InputError
from pinmodel.robot import Robot
from pinmodel.simulate import simulate


@pytest.fixture(scope="module")
def puma():
    return Robot.from_dh("puma560")


def _refused(robot, message, **kwargs):
    with pytest.raises(InputError) as info:
        simulate(robot, duration=0.01, progress=False, **kwargs)
    assert str(info.value) == message


def test_a_trajectory_of_another_joint_count_is_refused_with_or_without_q0(puma):
    five = trajectory.Quintic(np.zeros(5), np.ones(5), 1.0)
    message = (
        "trajectory gives q_d of shape (5,) at t = 0, but puma560 has 6 joints: expected "
        "trajectory(t) -> (q_d, qd_d, qdd_d), each of shape (6,)"
    )
    _refused(puma, message, trajectory=five)
    _refused(puma, message, trajectory=five, q0=np.zeros(6))


def test_a_trajectory_that_is_not_callable_is_refused(puma):
    _refused(
        puma,
        "trajectory must be callable as trajectory(t) -> (q_d, qd_d, qdd_d), each of shape "
        "(6,); got ndarray",
        trajectory=np.zeros(6),
    )


def test_a_controller_without_reset_or_of_another_robot_is_refused(puma):
    _refused(
        puma,
        "controller must be callable as controller(t, q, qd, q_d, qd_d, qdd_d) -> tau, with "
        "reset(dt) (see pinmodel.control.Controller); got function",
        controller=lambda t, q, qd, q_d, qd_d, qdd_d: np.zeros(6),
    )
    other = Robot.from_dh("two_link_planar")
    ct = control.ComputedTorque(other, np.full(2, 100.0), np.full(2, 20.0))
    _refused(
        puma,
        "controller is for 2 joints (a model of two_link_planar), but the plant has 6",
        controller=ct,
    )


def test_an_actuator_of_another_joint_count_is_refused(puma):
    _refused(
        puma,
        "actuator is for 3 joints (tau_max has 3 values), not 6",
        actuator=control.Actuator(tau_max=np.ones(3)),
    )
