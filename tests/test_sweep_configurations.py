"""A sweep's start and goal read as ``pinmodel simulate --q0`` reads them (issue 21): angle
expressions through the project's parser (never eval), one value for every joint, comma-
separated text, or the name of one of the robot's configurations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinmodel.errors import InputError
from pinmodel.robot import Robot
from pinmodel.sweep import Study, load_sweep, sweep

ARM = "two_link_planar"


@pytest.mark.parametrize(
    ("given", "expected"),
    [
        (["10 deg", "-pi/12"], (math.radians(10.0), -math.pi / 12)),
        ([0.25, "2*pi/8"], (0.25, math.pi / 4)),
        ("0.1, pi/8", (0.1, math.pi / 8)),
        ("30 deg", math.radians(30.0)),  # one value for every joint
        (0.2, 0.2),
        (np.array([0.1, 0.2]), (0.1, 0.2)),
        ("qn", "qn"),  # a configuration's name, resolved with the robot
    ],
)
def test_study_reads_configurations(given, expected):
    assert Study(ARM, q0=given).q0 == expected


@pytest.mark.parametrize(
    ("given", "message"),
    [
        ("1 +", "study q0: expression '1 +' ends too early; expected a list of numbers or "
                "angles (0.5, 'pi/4', '30 deg'), one value for every joint, or the name of one "
                "of the robot's configurations"),
        ("__import__('os')", "study q0: unexpected character \"'\" at position 12 in "
                             "\"__import__('os')\"; expected a list of numbers or angles "
                             "(0.5, 'pi/4', '30 deg'), one value for every joint, or the name "
                             "of one of the robot's configurations"),
        ([True, 1.0], "study q0 must be a list of numbers or angles (0.5, 'pi/4', '30 deg'), "
                      "one value for every joint, or the name of one of the robot's "
                      "configurations; study q0[0] is True"),
        ([], "study q0 must be a list of numbers or angles (0.5, 'pi/4', '30 deg'), one value "
             "for every joint, or the name of one of the robot's configurations; got an empty "
             "list"),
    ],
)  # fmt: skip
def test_study_refuses_bad_configurations(given, message):
    with pytest.raises(InputError) as info:
        Study(ARM, q0=given)
    assert str(info.value) == message


def test_the_runs_start_and_end_where_the_expressions_say():
    study = Study(ARM, duration=0.3, q0=["10 deg", "-pi/12"], q1="5 deg", move_time=0.2)
    _, runs = sweep(study, sets=[{}], progress=False, keep_runs=True)
    run = runs[0]
    np.testing.assert_array_equal(run.q[0], [math.radians(10.0), -math.pi / 12])
    np.testing.assert_allclose(run.q_ref[-1], [math.radians(5.0)] * 2, rtol=0, atol=1e-15)


def test_a_named_configuration_is_the_robots():
    study = Study("puma560", duration=0.01, q0="qn")
    _, runs = sweep(study, sets=[{}], progress=False, keep_runs=True)
    qn = Robot.load("puma560").configurations["qn"]
    np.testing.assert_array_equal(runs[0].q[0], qn)
    np.testing.assert_array_equal(runs[0].q_ref[-1], qn)  # q1 defaults to q0


def test_a_sweep_file_reads_expressions_and_the_trapezoid(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(
        "[study]\nduration = 0.5\nq0 = ['10 deg', '-pi/12']\nq1 = '5 deg'\n"
        "trajectory = 'trapezoidal'\n[fixed]\na_max = 20.0\n[grid]\nv_max = [0.5, [1.0, 2.0]]\n"
    )
    study, sets = load_sweep(path, ARM)
    assert study.q0 == (math.radians(10.0), -math.pi / 12)
    assert study.q1 == math.radians(5.0)
    assert study.trajectory == "trapezoidal"
    assert sets == [{"v_max": 0.5}, {"v_max": [1.0, 2.0]}]
    table = sweep(study, sets=sets, progress=False)
    assert table["status"].tolist() == ["ok", "ok"]
    assert table["v_max"].tolist() == [0.5, "[1.0, 2.0]"]


def test_a_misspelled_trajectory_is_refused():
    with pytest.raises(InputError) as info:
        Study(ARM, trajectory="trapezodial")
    assert str(info.value) == (
        "study trajectory must be one of quintic, cubic, hold, trapezoidal; got 'trapezodial' "
        "(did you mean 'trapezoidal'?)"
    )
