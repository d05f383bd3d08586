"""URDF -> DH refuses a <mimic> joint on the chain (a DH row is an independent joint, so the
table would free the follower), naming it and what it follows; locking the follower converts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.cli import main
from pinmodel.dh.urdf2dh import convert
from pinmodel.errors import ModelError
from pinmodel.robot import Robot

_LINK = """<link name="{name}"><inertial><origin xyz="0.05 0.02 0.1"/><mass value="0.8"/>
<inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>"""


def _arm(j2_mimic: str = "", j3_mimic: str = "") -> str:
    return f"""<robot name="mimicky"><link name="base"/>
{_LINK.format(name="l1")}{_LINK.format(name="l2")}{_LINK.format(name="l3")}
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
<joint name="j2" type="revolute"><origin xyz="0.1 0.05 0.3" rpy="0.2 0.1 0"/>
<parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
<limit lower="-1.5" upper="1.5" effort="10" velocity="3"/>{j2_mimic}</joint>
<joint name="j3" type="revolute"><origin xyz="0.25 0 0.05"/><parent link="l2"/>
<child link="l3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="3"/>
{j3_mimic}</joint></robot>"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "mimicky.urdf"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_mimic_joint_is_refused_naming_it_and_its_leader(tmp_path: Path) -> None:
    path = _write(tmp_path, _arm(j2_mimic='<mimic joint="j1" multiplier="2" offset="0.1"/>'))
    # Pinocchio alone builds j2 as an independent joint: the conversion must not follow it
    assert Robot.load(str(path)).n == 3
    with pytest.raises(ModelError) as err:
        convert(str(path))
    message = str(err.value)
    assert message.startswith(f"{path}: joint 'j2' mimics joint 'j1' (q_j2 = 2 q_j1 + 0.1)")
    assert "<mimic> joints are not supported" in message
    assert "locked={'j2': VALUE}" in message
    assert "--lock j2=VALUE" in message


def test_every_follower_is_named_with_its_defaults(tmp_path: Path) -> None:
    # multiplier and offset default to 1 and 0 (URDF)
    path = _write(
        tmp_path,
        _arm(j2_mimic='<mimic joint="j1"/>', j3_mimic='<mimic joint="j2" multiplier="-1"/>'),
    )
    with pytest.raises(ModelError) as err:
        convert(str(path), "modified")
    message = str(err.value)
    assert "joint 'j2' mimics joint 'j1' (q_j2 = 1 q_j1 + 0)" in message
    assert "joint 'j3' mimics joint 'j2' (q_j3 = -1 q_j2 + 0)" in message
    assert "hold them with locked={'j2': VALUE, 'j3': VALUE}" in message


def test_a_locked_follower_converts_to_the_chain_without_it(tmp_path: Path) -> None:
    path = _write(tmp_path, _arm(j3_mimic='<mimic joint="j2" multiplier="0.5"/>'))
    result = convert(str(path), locked={"j3": 0.25})
    assert [row.joint_name for row in result.table.rows] == ["j1", "j2"]
    urdf = Robot.from_urdf(path, locked={"j3": 0.25})
    dh = Robot.from_dh(result.table)
    Q = urdf.random_q(8, np.random.default_rng(3))
    assert_close(dh.fk(Q), urdf.fk(Q), 1e-10, what="T_b^e")
    assert_close(dh.B(Q), urdf.B(Q), 1e-10, what="B")


def test_the_command_refuses_it_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _write(tmp_path, _arm(j2_mimic='<mimic joint="j1"/>'))
    assert main(["urdf2dh", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "joint 'j2' mimics joint 'j1'" in err
    assert main(["urdf2dh", str(path), "--lock", "j2=0.2"]) == 0
