"""Per-run inputs of simulate_batch: each run's plant is checked for its step with the batch's
integrator (as simulate() does), a list of actuators alone sets the number of runs, and the
messages for lists that disagree or mix None are whole."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import pinmodel
from pinmodel import control, trajectory
from pinmodel.batch import simulate_batch
from pinmodel.dh import Friction
from pinmodel.errors import InputError
from pinmodel.robot import Robot
from pinmodel.simulate import simulate


def _arm(viscous: float) -> Robot:
    table = pinmodel.load_dh("two_link_planar")
    rows = tuple(dataclasses.replace(r, friction=Friction(viscous, 0.0)) for r in table.rows)
    return Robot.from_dh(dataclasses.replace(table, rows=rows))


# F_v = 1.5e5 N m s/rad on B_22 = 122 kg m^2: lambda dt = 1.4 at dt = 1e-3 s, within rk4's
# margin (2) and beyond euler's (1)
STIFF_FOR_EULER = 1.5e5


def test_every_plant_of_a_batch_is_checked_not_only_the_first():
    with pytest.raises(InputError, match=r"^two_link_planar: the plant is stiff for dt = 0\.001"):
        simulate_batch([_arm(0.0), _arm(3e5)], duration=0.01, progress=False)


def test_a_plant_is_checked_with_the_batch_s_integrator():
    plants = [_arm(0.0), _arm(STIFF_FOR_EULER)]
    simulate_batch(plants, duration=0.01, integrator="rk4", progress=False)  # within rk4's margin
    with pytest.raises(InputError, match="so an euler step needs dt <= "):
        simulate_batch(plants, duration=0.01, integrator="euler", progress=False)
    with pytest.raises(InputError, match="so an euler step needs dt <= "):  # as simulate() does
        simulate(plants[1], duration=0.01, integrator="euler", progress=False)


def test_a_list_of_actuators_alone_sets_the_runs():
    robot = Robot.from_dh("two_link_planar")
    ref = trajectory.Quintic(np.zeros(2), np.array([0.5, -0.4]), 0.05)
    gains = control.default_gains(robot, np.zeros(2), "pid", 1e-3)
    pid = control.PID(gains.Kp, gains.Ki, gains.Kd)
    caps = [control.Actuator(tau_max=1e4), control.Actuator(tau_max=50.0)]
    result = simulate_batch(robot, duration=0.05, trajectory=ref, controller=pid, actuator=caps,
                            progress=False)  # fmt: skip
    assert len(result.meta) == 2
    assert np.abs(result[1].tau).max() <= 50.0
    assert np.abs(result[0].tau).max() > 50.0


@pytest.mark.parametrize("name", ["trajectory", "controller", "encoder", "actuator"])
def test_lists_of_another_length_name_the_input(name):
    robot = Robot.from_dh("two_link_planar")
    with pytest.raises(InputError) as info:
        simulate_batch(robot, duration=0.01, runs=2, progress=False, **{name: [None] * 3})
    assert str(info.value) == (
        f"the per-run inputs disagree on the number of runs: runs (2), {name} (3)"
    )


def test_a_trajectory_list_mixing_none_is_refused():
    robot = Robot.from_dh("two_link_planar")
    ref = trajectory.Quintic(np.zeros(2), np.ones(2), 0.05)
    with pytest.raises(InputError) as info:
        simulate_batch(robot, duration=0.01, trajectory=[ref, None], progress=False)
    assert str(info.value) == "trajectory: give one per run, or None for every run (hold q0)"


class _Integrating:
    """A user's controller (not one of pinmodel's, so the batch calls it run by run) with a
    state: a PD plus an integral of the error."""

    def __init__(self, kp: float, kd: float, ki: float) -> None:
        self.kp, self.kd, self.ki = kp, kd, ki
        self.integral = np.zeros(2)
        self.dt = 1e-3

    def reset(self, dt: float) -> None:
        self.integral = np.zeros(2)
        self.dt = dt

    def __call__(self, t, q, qd, q_d, qd_d, qdd_d):
        self.integral = self.integral + (q_d - q) * self.dt
        return self.kp * (q_d - q) + self.kd * (qd_d - qd) + self.ki * self.integral


def test_one_stateful_controller_shared_by_the_runs_keeps_a_state_per_run():
    robot = Robot.from_dh("two_link_planar")
    q0 = np.array([[0.2, 0.1], [-0.4, 0.6]])
    shared = _Integrating(2e4, 2e3, 1e4)
    batch = simulate_batch(robot, duration=0.1, q0=q0, controller=shared, progress=False)
    for i in range(2):
        single = simulate(robot, duration=0.1, q0=q0[i], controller=_Integrating(2e4, 2e3, 1e4),
                          progress=False)  # fmt: skip
        np.testing.assert_allclose(batch[i].tau, single.tau, rtol=1e-12, atol=1e-9)


def test_a_run_that_stops_leaves_the_moving_runs_as_they_are():
    robot = Robot.from_dh("two_link_planar")
    ref = trajectory.Quintic(np.zeros(2), np.array([0.6, -0.5]), 0.1)

    def pid(k):
        g = control.default_gains(robot, np.zeros(2), "pid", 1e-3)
        return control.PID(k * g.Kp, k * g.Ki, k * g.Kd)

    # run 0's gains make it diverge within a few steps; run 1 tracks the moving reference
    batch = simulate_batch(robot, duration=0.1, trajectory=ref, controller=[pid(1e12), pid(1.0)],
                           progress=False)  # fmt: skip
    assert batch.meta[0]["stop_reason"] == "non-finite"
    single = simulate(robot, duration=0.1, trajectory=ref, controller=pid(1.0), progress=False)
    np.testing.assert_allclose(batch[1].q, single.q, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(batch[1].qd, single.qd, rtol=1e-12, atol=1e-12)
