"""URDF -> DH with locked joints: a value outside the joint's <limit> is refused naming the
joint, the value and the limits; a misspelt joint gets the closest name; a continuous joint
takes any angle; the lock is applied (the table's robot is the URDF's with the joint held)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.cli import main
from pinmodel.dh.urdf2dh import convert
from pinmodel.errors import InputError, NotFoundError
from pinmodel.robot import Robot

_LINK = """<link name="{name}"><inertial><origin xyz="0.05 0.02 0.1"/><mass value="0.8"/>
<inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>"""
ARM = f"""<robot name="lockable"><link name="base"/>
{_LINK.format(name="l1")}{_LINK.format(name="l2")}{_LINK.format(name="l3")}
{_LINK.format(name="l4")}
<joint name="shoulder" type="revolute"><parent link="base"/><child link="l1"/>
<axis xyz="0 0 1"/><limit lower="-2" upper="2.5" effort="10" velocity="3"/></joint>
<joint name="elbow" type="revolute"><origin xyz="0.1 0.05 0.3" rpy="0.2 0.1 0"/>
<parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
<limit lower="0.1" upper="1.5" effort="10" velocity="3"/></joint>
<joint name="slide" type="prismatic"><origin xyz="0.25 0 0.05"/><parent link="l2"/>
<child link="l3"/><axis xyz="1 0 0"/><limit lower="-0.05" upper="0.2" effort="10" velocity="1"/>
</joint>
<joint name="wrist" type="continuous"><origin xyz="0.1 0 0"/><parent link="l3"/>
<child link="l4"/><axis xyz="0.6 0 0.8"/></joint></robot>"""


@pytest.fixture
def arm(tmp_path: Path) -> Path:
    path = tmp_path / "lockable.urdf"
    path.write_text(ARM, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("joint", "value", "limits"),
    [
        ("shoulder", 2.6, "[-2.0, 2.5] rad"),  # above
        ("shoulder", -2.0001, "[-2.0, 2.5] rad"),  # below
        ("elbow", 0.0, "[0.1, 1.5] rad"),  # the default 0 of --lock JOINT is outside too
        ("slide", 0.3, "[-0.05, 0.2] m"),  # prismatic: metres
    ],
)
def test_a_value_outside_the_limits_is_refused(
    arm: Path, joint: str, value: float, limits: str
) -> None:
    with pytest.raises(InputError) as err:
        convert(str(arm), locked={joint: value})
    assert str(err.value) == (
        f"{arm}: cannot lock joint {joint!r} at {value!r} {limits.split()[-1]}: outside its "
        f"limits; expected a value in {limits} (its <limit lower upper>)"
    )


@pytest.mark.parametrize(("joint", "value"), [("shoulder", 2.5), ("elbow", 0.1), ("slide", -0.05)])
def test_a_value_on_a_limit_is_accepted_and_held(arm: Path, joint: str, value: float) -> None:
    result = convert(str(arm), locked={joint: value})
    assert joint not in [row.joint_name for row in result.table.rows]
    urdf = Robot.from_urdf(arm, locked={joint: value})
    Q = urdf.random_q(6, np.random.default_rng(1))
    assert_close(Robot.from_dh(result.table).fk(Q), urdf.fk(Q), 1e-10, what="T_b^e")


def test_the_held_value_is_the_one_given(arm: Path) -> None:
    # the elbow held at 1.2 or at 0.4: each table's robot is the full URDF's with the elbow
    # at that value (a lock at 0 or at the other value would fail one of the two)
    high = Robot.from_dh(convert(str(arm), locked={"elbow": 1.2}).table)
    low = Robot.from_dh(convert(str(arm), locked={"elbow": 0.4}).table)
    full = Robot.load(str(arm))
    for q3 in ([0.0, 0.0, 0.0], [0.3, 0.1, -2.0]):
        q = np.array(q3)
        assert_close(high.fk(q), full.fk(np.insert(q, 1, 1.2)), 1e-10, what="held at 1.2")
        assert_close(low.fk(q), full.fk(np.insert(q, 1, 0.4)), 1e-10, what="held at 0.4")


def test_a_continuous_joint_is_locked_at_any_angle(arm: Path) -> None:
    result = convert(str(arm), locked={"wrist": 7.0})  # beyond 2 pi: no limits to break
    full = Robot.load(str(arm))
    dh = Robot.from_dh(result.table)
    q = np.array([0.4, 0.9, 0.1])
    assert_close(dh.fk(q), full.fk(np.append(q, 7.0 - 2 * math.pi)), 1e-10, what="T_b^e")


def test_a_misspelt_joint_gets_the_closest_name(arm: Path) -> None:
    with pytest.raises(NotFoundError, match=r"cannot lock \['elbo'\]: no such joint \(did you "):
        convert(str(arm), locked={"elbo": 0.5})
    with pytest.raises(NotFoundError, match=r"did you mean 'elbow'\?"):
        convert(str(arm), locked={"elbo": 0.5})


@pytest.mark.parametrize("value", [math.nan, math.inf, "half", None])
def test_a_value_that_is_not_a_finite_number_is_refused(arm: Path, value: object) -> None:
    with pytest.raises(InputError, match=r"locked value of joint 'elbow' must be"):
        convert(str(arm), locked={"elbow": value})  # type: ignore[dict-item]


def test_the_command_names_the_joint_value_and_limits(
    arm: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["urdf2dh", str(arm), "--lock", "shoulder=150 deg"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "cannot lock joint 'shoulder' at 2.61799" in err
    assert "expected a value in [-2.0, 2.5] rad" in err
    assert main(["urdf2dh", str(arm), "--lock", "elbow"]) == 2  # the default 0
    assert "[0.1, 1.5] rad" in capsys.readouterr().err
    assert main(["urdf2dh", str(arm), "--lock", "shoulder=140 deg"]) == 0
