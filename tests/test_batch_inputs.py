"""simulate_batch refuses per-run inputs that do not fit the plant with one InputError, never
NumPy's broadcast error (issue 21): trajectories, actuators, controllers and feed-forwards of
the wrong joint count, parts that are not callable; the whole message is pinned."""

from __future__ import annotations

import numpy as np
import pytest

from pinmodel import control
from pinmodel.batch import simulate_batch
from pinmodel.errors import InputError
from pinmodel.robot import Robot
from pinmodel.simulate import simulate
from pinmodel.trajectory import Quintic

SHAPE6 = "expected trajectory(t) -> (q_d, qd_d, qdd_d), each of shape (6,)"


@pytest.fixture(scope="module")
def puma() -> Robot:
    return Robot.load("puma560")


@pytest.fixture(scope="module")
def pid(puma) -> control.PID:
    g = control.default_gains(puma, np.zeros(6), "pid", 1e-3)
    return control.PID(g.Kp, g.Ki, g.Kd)


def _refused(message: str, **kwargs) -> None:
    with pytest.raises(InputError) as info:
        simulate_batch(duration=0.01, progress=False, **kwargs)
    assert str(info.value) == message


def test_a_trajectory_of_the_wrong_joint_count(puma):
    five = Quintic(np.zeros(5), np.ones(5), 0.1)
    six = Quintic(np.zeros(6), np.ones(6), 0.1)
    message = f"trajectory gives q_d of shape (5,) at t = 0, but puma560 has 6 joints: {SHAPE6}"
    _refused(message, plant=puma, runs=2, trajectory=five)
    _refused(message, plant=puma, trajectory=[five, five])  # one object: shared
    _refused(
        f"trajectory of run 1 gives q_d of shape (5,) at t = 0, but puma560 has 6 joints: {SHAPE6}",
        plant=puma, q0=np.zeros(6), trajectory=[six, five],
    )  # fmt: skip


def test_a_trajectory_whose_rates_have_the_wrong_shape(puma):
    def bad(t):
        return np.zeros(6), np.zeros(5), np.zeros(6)

    _refused(
        f"trajectory gives qd_d of shape (5,) at t = 0, but puma560 has 6 joints: {SHAPE6}",
        plant=puma, runs=2, trajectory=bad,
    )  # fmt: skip
    _refused(
        f"trajectory must return (q_d, qd_d, qdd_d) as {SHAPE6[9:]}; at t = 0 it did not",
        plant=puma, runs=2, trajectory=lambda t: np.zeros(6),
    )  # fmt: skip
    _refused(
        f"trajectory must be callable as {SHAPE6[9:]}; got int", plant=puma, runs=2, trajectory=3
    )


def test_an_actuator_of_the_wrong_joint_count(puma, pid):
    _refused(
        "actuator of run 1 is for 5 joints (tau_max has 5 values), not 6",
        plant=puma, controller=pid, actuator=[None, control.Actuator(tau_max=[1.0] * 5)],
    )  # fmt: skip
    _refused(
        "actuator of run 0 is for 5 joints (full_scale has 5 values), not 6",
        plant=puma, runs=1, controller=pid,
        actuator=control.Actuator(dac_bits=8, full_scale=[10.0] * 5),
    )  # fmt: skip


def test_a_feedforward_of_another_robot(puma):
    panda = Robot.load("panda")
    g = control.default_gains(puma, np.zeros(6), "pid", 1e-3)
    on_panda = control.PID(g.Kp, g.Ki, g.Kd, feedforward=control.gravity_feedforward(panda))
    _refused(
        "the PID feed-forward of the controller of run 0 is for 7 joints (a model of panda), "
        "but the plant has 6",
        plant=puma, runs=2, controller=on_panda,
    )  # fmt: skip
    table = control.TabulatedFeedforward([0.0, 1.0], np.zeros((2, 5)))
    tabulated = control.PID(g.Kp, g.Ki, g.Kd, feedforward=table)
    _refused(
        "the PID feed-forward of the controller of run 1 is for 5 joints, but the plant has 6",
        plant=puma, controller=[control.PID(g.Kp, g.Ki, g.Kd), tabulated],
    )  # fmt: skip


def test_a_controller_without_the_contract(puma):
    _refused(
        "controller of run 0 must be callable as controller(t, q, qd, q_d, qd_d, qdd_d) -> tau, "
        "with reset(dt) (see pinmodel.control.Controller); got function",
        plant=puma, runs=2, controller=lambda t, q, qd, q_d, qd_d, qdd_d: np.zeros(6),
    )  # fmt: skip


class _FiveTorques(control.Controller):
    """A controller that returns one torque too few."""

    def __init__(self) -> None:
        super().__init__(6)

    def _clear(self) -> None:
        pass

    def __call__(self, t, q, qd, q_d, qd_d, qdd_d):
        return np.zeros(5)


def test_a_controller_that_returns_the_wrong_shape(puma, pid):
    _refused(
        "the controller of run 1 returned shape (5,) at t = 0 s; expected 6 torques, shape (6,)",
        plant=puma, controller=[pid, _FiveTorques()],
    )  # fmt: skip


def test_good_per_run_inputs_still_run_as_sequential_runs(puma, pid):
    # the checks change nothing for inputs that fit: each run equals its sequential run
    ref = Quintic(np.zeros(6), np.full(6, 0.2), 0.05)
    act = [control.Actuator(tau_max=[150.0] * 6), control.Actuator(dac_bits=10, full_scale=200.0)]
    batch = simulate_batch(puma, duration=0.05, trajectory=[ref, ref], controller=pid,
                           actuator=act, progress=False)  # fmt: skip
    for i in range(2):
        g = control.default_gains(puma, np.zeros(6), "pid", 1e-3)
        seq = simulate(puma, duration=0.05, trajectory=ref,
                       controller=control.PID(g.Kp, g.Ki, g.Kd), actuator=act[i],
                       progress=False)  # fmt: skip
        np.testing.assert_allclose(batch[i].q, seq.q, rtol=0, atol=1e-12)
