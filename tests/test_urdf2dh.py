"""URDF -> DH: every example-robot-data arm gives a table whose robot equals the URDF's in
T_b^e, J, B, C, g and RNEA; DH -> URDF -> DH gives back every library table; published DH
parameters are recovered from a maker's URDF; a tree is refused with the joints to lock."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.cli import main
from pinmodel.dh import from_urdf, load_dh, loads_dh
from pinmodel.dh.urdf2dh import convert
from pinmodel.dh.writer import dumps_dh
from pinmodel.errors import ModelError
from pinmodel.library import EXAMPLE_ROBOTS, dh_names
from pinmodel.robot import Robot

TOL = 1e-10


def _same_robot(urdf: Robot, dh: Robot, samples: int = 12, seed: int = 0) -> None:
    rng = np.random.default_rng(seed)
    Q = urdf.random_q(samples, rng)
    QD, QDD = rng.normal(size=Q.shape), rng.normal(size=Q.shape)
    assert_close(dh.fk(Q), urdf.fk(Q), TOL, what="T_b^e")
    assert_close(dh.J(Q), urdf.J(Q), TOL, what="J")
    if urdf.kinematic_only:
        return
    scale = max(1.0, float(np.abs(urdf.g(Q)).max()))
    assert_close(dh.B(Q), urdf.B(Q), TOL * scale, what="B")
    assert_close(dh.g(Q), urdf.g(Q), TOL * scale, what="g")
    assert_close(dh.C(Q[0], QD[0]), urdf.C(Q[0], QD[0]), TOL * scale, what="C")
    tau = urdf.inverse_dynamics(Q, QD, QDD)
    assert_close(dh.inverse_dynamics(Q, QD, QDD), tau, TOL * scale, what="RNEA")


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("name", sorted(EXAMPLE_ROBOTS))
def test_every_example_arm(name: str, convention: str) -> None:
    result = convert(f"example:{name}", convention)
    urdf = Robot.load(f"example:{name}")
    _same_robot(urdf, Robot.from_dh(result.table))
    # and through the file: it reads back to the same table
    again = loads_dh(dumps_dh(result.table, result.notes), "x.toml")
    for r, s in zip(result.table.rows, again.rows, strict=True):  # bit for bit
        assert (r.a, r.alpha, r.d, r.theta, r.offset) == (s.a, s.alpha, s.d, s.theta, s.offset)
        assert (r.joint_limits, r.motor, r.friction, r.name) == (
            s.joint_limits, s.motor, s.friction, s.name,
        )  # fmt: skip
        if r.inertial is not None:
            assert s.inertial is not None
            assert r.inertial.mass == s.inertial.mass
            np.testing.assert_array_equal(r.inertial.com, s.inertial.com)
            np.testing.assert_allclose(r.inertial.inertia, s.inertial.inertia, rtol=0, atol=1e-18)
    assert_close(again.T_base, result.table.T_base, 1e-15)
    assert_close(again.T_tool, result.table.T_tool, 1e-15)


@pytest.mark.parametrize("name", dh_names())
def test_dh_to_urdf_to_dh_gives_the_table_back(name: str) -> None:
    table = load_dh(name)
    robot = Robot.from_dh(table)
    back = from_urdf(robot, table.convention.value)
    assert len(back.rows) == len(table.rows)
    for i, (r, s) in enumerate(zip(table.rows, back.rows, strict=True), start=1):
        for key in ("a", "alpha", "d", "theta", "offset"):
            got, want = getattr(s, key), getattr(r, key)
            if key in ("alpha", "offset", "theta"):  # angles: modulo 2 pi
                got = math.remainder(got - want, 2 * math.pi) + want
            assert got == pytest.approx(want, abs=1e-12), (name, i, key, got, want)
        assert s.joint_type == r.joint_type
        assert s.joint_limits == r.joint_limits
        assert (s.motor is None) == (r.motor is None or r.motor.armature == 0.0)
        if r.motor is not None and s.motor is not None:
            assert s.motor.armature == pytest.approx(r.motor.armature, rel=1e-12)
        if r.inertial is not None and r.inertial.mass > 0:
            assert s.inertial is not None
            assert s.inertial.mass == pytest.approx(r.inertial.mass, rel=1e-12)
            assert_close(s.inertial.com, r.inertial.com, 1e-12, what=f"{name} com {i}")
            assert_close(s.inertial.inertia, r.inertial.inertia, 1e-12, what=f"{name} I {i}")
        assert (s.friction or None) == (r.friction or None)
    assert_close(back.T_base, table.T_base, 1e-12, what="T_base")
    assert_close(back.T_tool, table.T_tool, 1e-12, what="T_tool")
    # the other convention: another table of the same robot
    other = "modified" if table.convention.value == "standard" else "standard"
    _same_robot(robot, Robot.from_dh(from_urdf(robot, other)))


def test_a_makers_urdf_gives_its_published_dh_parameters() -> None:
    # the UR5 of Universal Robots' ur_description against the library's ur5 table, whose
    # numbers are UR's published DH parameters (robots/ur5.toml cites them): the same |a|,
    # |d| and |alpha| (the signs of a and alpha follow the conversion's stated choices)
    converted = from_urdf("example:ur5")
    published = load_dh("ur5")
    for i, (c, p) in enumerate(zip(converted.rows, published.rows, strict=True), start=1):
        assert abs(c.a) == pytest.approx(abs(p.a), abs=1e-9), i
        assert abs(c.d) == pytest.approx(abs(p.d), abs=1e-9), i
        assert abs(math.sin(c.alpha)) == pytest.approx(abs(math.sin(p.alpha)), abs=1e-9), i


BRANCHY = """<robot name="branchy"><link name="base"/>
<link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
<link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
<link name="finger"><inertial><mass value="0.1"/>
<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
<joint name="j2" type="prismatic"><origin xyz="0.3 0.05 0" rpy="0.3 0 0"/><parent link="l1"/>
<child link="l2"/><axis xyz="0 1 0"/><limit lower="-0.2" upper="0.2" effort="10" velocity="1"/>
<dynamics damping="0.4" friction="0.2"/></joint>
<joint name="finger_joint" type="revolute"><origin xyz="0.3 0 0"/><parent link="l1"/>
<child link="finger"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
</joint>
<pinmodel><end_effector frame="l2"/></pinmodel></robot>
"""


def test_a_tree_is_refused_with_the_joints_to_lock(tmp_path: Path) -> None:
    path = tmp_path / "branchy.urdf"
    path.write_text(BRANCHY, encoding="utf-8")
    with pytest.raises(ModelError, match=r"'finger_joint' is off the path; hold it with locked="):
        from_urdf(str(path))
    table = from_urdf(str(path), locked={"finger_joint": 0.5})
    assert [r.joint_type.value for r in table.rows] == ["revolute", "prismatic"]
    assert table.rows[1].friction is not None
    assert (table.rows[1].friction.viscous, table.rows[1].friction.coulomb) == (0.4, 0.2)
    urdf = Robot.from_urdf(path, locked={"finger_joint": 0.5})
    _same_robot(urdf, Robot.from_dh(table))


def test_cli_urdf2dh_writes_a_table_that_checks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "z1.toml"
    assert main(["urdf2dh", "example:z1", "--convention", "modified", "-o", str(out)]) == 0
    assert "match the URDF to" in capsys.readouterr().err
    text = out.read_text(encoding="utf-8")
    assert "Meshes and visuals are not part of a DH table" in text
    assert main(["check", str(out), "--samples", "10"]) == 0
    assert "all quantities within tolerance" in capsys.readouterr().out
    drawn = tmp_path / "z1.urdf"
    assert main(["dh2urdf", str(out), "-o", str(drawn)]) == 0
    assert "<cylinder" in drawn.read_text(encoding="utf-8")  # generated geometry
    assert main(["urdf2dh", "example:z1", "-o", str(out)]) == 2  # exists, no --force
    assert "exists" in capsys.readouterr().err
    assert main(["urdf2dh", "example:z1"]) == 0
    assert capsys.readouterr().out.startswith("# z1")
    branchy = tmp_path / "branchy.urdf"
    branchy.write_text(BRANCHY, encoding="utf-8")
    assert main(["urdf2dh", str(branchy)]) == 2
    assert "--lock finger_joint" in capsys.readouterr().err
    assert main(["urdf2dh", str(branchy), "--lock", "finger_joint=30 deg"]) == 0


def test_a_zero_axis_is_refused_naming_the_joint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "zero.urdf"
    path.write_text(BRANCHY.replace('<axis xyz="0 1 0"/>', '<axis xyz="0 0 0"/>'), "utf-8")
    assert main(["urdf2dh", str(path), "--lock", "finger_joint"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "joint 'j2'" in err
    assert "zero axis" in err
