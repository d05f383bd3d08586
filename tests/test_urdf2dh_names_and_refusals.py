"""URDF -> DH, what the conversion says: the exact refusals (several joints off the path,
several mimic followers, a robot without a URDF document to reload), the notes for names a
DH file cannot hold, and an ``ee=`` that reloads the robot to that frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from pinmodel.dh.urdf2dh import convert
from pinmodel.errors import InputError, ModelError
from pinmodel.robot import Robot

_LIMIT = '<limit lower="-2" upper="2" effort="1" velocity="1"/>'
_FINGERS = {"ja": 0.0, "jb": 0.0}

# A planar 2R arm named "my arm" to the flange "tool tip", with two fingers on link 1 and a
# camera on link 2 (turned and offset, so it is not the flange).
ARM = f"""<robot name="my arm"><link name="base"/><link name="l1"/><link name="l2"/>
<link name="tool tip"/><link name="camera"/><link name="fa"/><link name="fb"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
{_LIMIT}</joint>
<joint name="j2" type="revolute"><origin xyz="0.3 0 0"/><parent link="l1"/><child link="l2"/>
<axis xyz="0 0 1"/>{_LIMIT}</joint>
<joint name="ja" type="revolute"><origin xyz="0 0.1 0"/><parent link="l1"/><child link="fa"/>
<axis xyz="0 0 1"/>{_LIMIT}</joint>
<joint name="jb" type="revolute"><origin xyz="0 -0.1 0"/><parent link="l1"/>
<child link="fb"/><axis xyz="0 0 1"/>{_LIMIT}</joint>
<joint name="jt" type="fixed"><origin xyz="0.2 0 0"/><parent link="l2"/>
<child link="tool tip"/></joint>
<joint name="jc" type="fixed"><origin xyz="0.1 0.05 0.02" rpy="0.3 -0.2 0.7"/>
<parent link="l2"/><child link="camera"/></joint>
<pinmodel><end_effector frame="tool tip"/></pinmodel></robot>"""


@pytest.fixture
def arm(tmp_path: Path) -> Path:
    path = tmp_path / "arm.urdf"
    path.write_text(ARM, encoding="utf-8")
    return path


def test_two_joints_off_the_path_are_named_in_the_plural(arm: Path) -> None:
    with pytest.raises(ModelError) as err:
        convert(str(arm))
    assert str(err.value) == (
        f"{arm}: not a serial chain to 'tool tip': joints 'ja', 'jb' are off the path; hold "
        "them with locked={'ja': 0.0, 'jb': 0.0} (pinmodel urdf2dh: --lock ja --lock jb)"
    )


def test_names_a_dh_file_cannot_hold_are_renamed_with_a_note(arm: Path) -> None:
    result = convert(str(arm), locked=_FINGERS)
    assert (result.table.name, result.table.ee) == ("my_arm", "tool_tip")
    rule = "(DH names are letters, digits, _ and -)"
    assert f"end-effector frame 'tool tip' renamed 'tool_tip' {rule}" in result.notes
    assert f"robot 'my arm' renamed 'my_arm' {rule}" in result.notes


def test_an_ee_given_reloads_the_robot_to_that_frame(arm: Path) -> None:
    result = convert(str(arm), ee="camera", locked=_FINGERS)
    assert result.table.ee == "camera"
    urdf = Robot.from_urdf(arm, locked=_FINGERS)
    Q = urdf.random_q(6, np.random.default_rng(11))
    dh = Robot.from_dh(result.table)
    assert_close(dh.fk(Q), urdf.fk(Q, frame="camera"), 1e-12, what="T_b^camera")


def test_a_robot_without_a_urdf_document_cannot_be_reloaded() -> None:
    model = pin.buildModelFromXML(ARM)
    robot = Robot(model, ee="tool tip")
    assert robot.urdf is None
    with pytest.raises(InputError) as err:
        convert(robot, ee="camera")
    assert str(err.value) == "the robot has no URDF document to reload with ee/locked"


# Three joints in a chain, the last two following the first.
MIMIC = f"""<robot name="mimic"><link name="base"/><link name="l1"/><link name="l2"/>
<link name="l3"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
{_LIMIT}</joint>
<joint name="j2" type="revolute"><origin xyz="0.3 0 0"/><parent link="l1"/><child link="l2"/>
<axis xyz="0 0 1"/>{_LIMIT}<mimic joint="j1" multiplier="2"/></joint>
<joint name="j3" type="revolute"><origin xyz="0.2 0 0"/><parent link="l2"/><child link="l3"/>
<axis xyz="0 0 1"/>{_LIMIT}<mimic joint="j1" multiplier="-0.5" offset="0.25"/></joint>
</robot>"""


def test_two_mimic_followers_are_named_with_both_ways_to_hold_them(tmp_path: Path) -> None:
    path = tmp_path / "mimic.urdf"
    path.write_text(MIMIC, encoding="utf-8")
    with pytest.raises(ModelError) as err:
        convert(str(path))
    assert str(err.value) == (
        f"{path}: joint 'j2' mimics joint 'j1' (q_j2 = 2 q_j1 + 0); joint 'j3' mimics joint "
        "'j1' (q_j3 = -0.5 q_j1 + 0.25): <mimic> joints are not supported (a DH row is an "
        "independent joint: the table would free them); hold them with "
        "locked={'j2': VALUE, 'j3': VALUE} (pinmodel urdf2dh: --lock j2=VALUE --lock j3=VALUE)"
    )
