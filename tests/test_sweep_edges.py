"""Sweep settings at their edges: the adaptive integrator runs one run at a time and equals
simulate(); a Delta's start or goal that cannot be assembled is refused before any run; a study
reference that is not a trajectory is refused; messages name the robot, not its file's path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pinmodel.errors import InputError, PinmodelError
from pinmodel.robot import Robot
from pinmodel.simulate import simulate
from pinmodel.sweep import Study, sweep
from pinmodel.trajectory import Quintic

ROBOTS = Path(__file__).parent.parent / "robots"


def test_an_adaptive_sweep_equals_the_adaptive_simulation():
    study = Study("two_link_planar", duration=0.1, integrator="adaptive", q1=(0.3, -0.2),
                  controller="computed-torque")  # fmt: skip
    table, runs = sweep(study, sets=[{"bandwidth": 20.0}], progress=False, keep_runs=True)
    assert table["status"].tolist() == ["ok"]
    robot = Robot.from_dh("two_link_planar")
    from pinmodel import control

    gains = control.default_gains(robot, np.zeros(2), "computed-torque", 1e-3, bandwidth=20.0)
    single = simulate(robot, duration=0.1, dt=1e-3, integrator="adaptive",
                      trajectory=Quintic(np.zeros(2), np.array([0.3, -0.2]), 0.1),
                      controller=control.ComputedTorque(robot, gains.Kp, gains.Kd),
                      progress=False)  # fmt: skip
    np.testing.assert_allclose(runs[0].q, single.q, atol=1e-9)


def test_a_delta_goal_that_cannot_be_assembled_is_refused_before_any_run():
    study = Study("rl5_delta", duration=0.05, q1=(0.9, -1.4, -2.9))
    with pytest.raises(PinmodelError) as info:
        sweep(study, sets=[{}], progress=False)
    assert str(info.value) == (
        "study q1 = [0.9, -1.4, -2.9] rad cannot be assembled: the forearms are too short to meet"
    )


def test_a_reference_that_is_not_a_trajectory_is_refused():
    with pytest.raises(InputError) as info:
        Study("two_link_planar", reference=42)
    assert str(info.value) == (
        "study reference must be a trajectory, reference(t) -> (q_d, qd_d, qdd_d); got int"
    )


def test_messages_name_the_robot_not_its_path():
    study = Study(str(ROBOTS / "two_link_planar.toml"), duration=0.05)
    with pytest.raises(InputError) as info:
        sweep(study, sets=[{"kp": [1.0, 2.0, 3.0]}], progress=False)
    assert "but two_link_planar has 2 joints" in str(info.value)
    assert str(ROBOTS) not in str(info.value)
