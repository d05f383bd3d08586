"""URDF -> DH, the choices where the geometry leaves a DH frame free, against tables worked
by hand: parallel axes take the common normal through the previous origin (a planar 2R arm
gives its link lengths as a_i), and an end effector on the last axis puts the flange distance
in d_n with x_n kept from the previous frame."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from helpers import assert_close
from pinmodel.dh.table import dh_standard
from pinmodel.dh.urdf2dh import convert
from pinmodel.robot import Robot

TOL = 1e-12  # [m, rad] the URDFs' numbers are exact to a few ulps; the tables are too
_LIMIT = '<limit lower="-2" upper="2" effort="1" velocity="1"/>'

PLANAR_2R = f"""<robot name="planar"><link name="base"/><link name="l1"/><link name="l2"/>
<link name="flange"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
{_LIMIT}</joint>
<joint name="j2" type="revolute"><origin xyz="0.3 0 0"/><parent link="l1"/><child link="l2"/>
<axis xyz="0 0 1"/>{_LIMIT}</joint>
<joint name="fe" type="fixed"><origin xyz="0.2 0 0"/><parent link="l2"/><child link="flange"/>
</joint><pinmodel><end_effector frame="flange"/></pinmodel></robot>"""

# One joint about its frame's x (so no URDF frame of the link is a DH frame n), at z = 0.1;
# the flange 0.3 along the axis and 5e-11 m beside it (inside the 1e-9 m "on the axis"
# tolerance, outside the 1e-12 one that would keep the flange itself as frame n), its z along
# the axis (pitch pi/2) and its x along -z of the base.
ON_AXIS = f"""<robot name="spindle"><link name="base"/><link name="l1"/><link name="flange"/>
<joint name="j1" type="revolute"><origin xyz="0 0 0.1"/><parent link="base"/>
<child link="l1"/><axis xyz="1 0 0"/>{_LIMIT}</joint>
<joint name="fe" type="fixed"><origin xyz="0.3 5e-11 0" rpy="0 {math.pi / 2!r} 0"/>
<parent link="l1"/><child link="flange"/></joint>
<pinmodel><end_effector frame="flange"/></pinmodel></robot>"""


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / f"{name}.urdf"
    path.write_text(text, encoding="utf-8")
    return path


def _table_fk_matches(path: Path, table: object) -> None:
    urdf, dh = Robot.from_urdf(path), Robot.from_dh(table)
    Q = urdf.random_q(6, np.random.default_rng(7))
    assert_close(dh.fk(Q), urdf.fk(Q), 1e-12, what="T_b^e")


def test_parallel_axes_give_the_link_lengths_and_say_so(tmp_path: Path) -> None:
    path = _write(tmp_path, "planar", PLANAR_2R)
    result = convert(str(path))
    rows = [(r.a, r.alpha, r.d, r.offset) for r in result.table.rows]
    # the textbook planar 2R arm: a_i the link lengths, everything else 0
    assert_close(np.array(rows), [[0.3, 0, 0, 0], [0.2, 0, 0, 0]], TOL, what="DH rows")
    assert_close(result.table.T_base, np.eye(4), TOL, what="T_b^0")
    assert_close(result.table.T_tool, np.eye(4), TOL, what="T_n^e")
    assert result.notes == (
        "joints 1-2: parallel axes; the common normal through the previous origin",
    )
    _table_fk_matches(path, result.table)


def test_an_end_effector_on_the_last_axis_puts_the_flange_distance_in_d_n(
    tmp_path: Path,
) -> None:
    path = _write(tmp_path, "spindle", ON_AXIS)
    result = convert(str(path))
    (row,) = result.table.rows
    # by hand: frame 0 on the axis at the base origin's projection (0, 0, 0.1), z_0 = x_base,
    # x_0 = y_base (the base's x lies along the axis); frame 1 at the flange's projection on
    # the axis, z_1 the flange's z, x_1 = x_0: d_1 = 0.3, a_1 = alpha_1 = offset = 0
    assert_close([row.a, row.alpha, row.d, row.offset], [0, 0, 0.3, 0], TOL, what="DH row")
    T_base = np.array([[0.0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0.1], [0, 0, 0, 1]])
    assert_close(result.table.T_base, T_base, TOL, what="T_b^0")
    # the flange in frame 1: 5e-11 m along x_1, turned by -pi/2 about z_1
    T_tool = dh_standard(0.0, 0.0, 0.0, -math.pi / 2)
    T_tool[0, 3] = 5e-11
    assert_close(result.table.T_tool, T_tool, TOL, what="T_n^e")
    assert "joint 1-end effector: coincident axes; x kept from the previous frame" in result.notes
    _table_fk_matches(path, result.table)


# A frame of link 1 named frame1 on joint 2's axis, x along the common normal, but its z tilted
# by 1e-8 rad about x: _valid_frame compares cos(angle) with 1 - 1e-12, which admits angles up
# to 1.4e-6 rad, so it is kept as DH frame 1; frame 2 (built on the exact axis) then is not a
# DH frame of it and the conversion stops at its internal consistency check.
TILTED = f"""<robot name="tilted"><link name="base"/><link name="l1"/><link name="frame1"/>
<link name="l2"/><link name="flange"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
{_LIMIT}</joint>
<joint name="f1" type="fixed"><origin xyz="0.3 0 0" rpy="1e-8 0 0"/><parent link="l1"/>
<child link="frame1"/></joint>
<joint name="j2" type="revolute"><origin xyz="0.3 0 0" rpy="0 {-math.pi / 2!r} 0"/>
<parent link="l1"/><child link="l2"/><axis xyz="1 0 0"/>{_LIMIT}</joint>
<joint name="fe" type="fixed"><origin xyz="0 0 -0.2"/><parent link="l2"/><child link="flange"/>
</joint><pinmodel><end_effector frame="flange"/></pinmodel></robot>"""


def test_a_frame_a_little_off_a_dh_frame_still_gives_the_urdfs_kinematics(
    tmp_path: Path,
) -> None:
    path = _write(tmp_path, "tilted", TILTED)
    _table_fk_matches(path, convert(str(path)).table)
