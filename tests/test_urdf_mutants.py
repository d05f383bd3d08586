"""Mutation-driven tests of ``pinmodel.urdf``: exact refusal messages, the exact XML the writer
produces, the verifier's tolerance boundary, and DH -> URDF kinematics against DH products
written out by hand.

Every expected value here is an independent fact: a message spelled out, XML written by hand,
a URDF written by hand whose error against its DH table is known in closed form, or a forward
kinematics product multiplied out on paper.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pinmodel.dh import DHTable
from pinmodel.errors import InputError, ModelError, NonPhysicalInertiaWarning, URDFError
from pinmodel.urdf.validate import read_urdf, validate_urdf, validate_urdf_string
from pinmodel.urdf.verify import KINEMATICS_TOLERANCE, dh_urdf_kinematics_error

BAD_DIR = Path(__file__).resolve().parent / "data" / "bad_urdf"

# --- verify: hand-written URDFs with a known error ------------------------------------------

_LIMIT = '<limit lower="{lo!r}" upper="{hi!r}" effort="1" velocity="1"/>'


def _chain_urdf(
    rows: list[tuple[str, float]],
    *,
    base_xyz: str = "0 0 0",
    tool_xyz: str = "0 0 0",
    fixed_xyz: dict[int, str] | None = None,
    axes: dict[int, str] | None = None,
    types: dict[int, str] | None = None,
    limits: list[tuple[float, float]] | None = None,
    frame_names: dict[int, str] | None = None,
) -> str:
    """The URDF layout of pinmodel.urdf.from_dh for a chain of z joints with a_i along x
    (alpha = d = theta = offset = 0): frame<i-1> --joint<i>--> link<i> --Tx(a_i)--> frame<i>.

    ``rows``: (joint type, a_i). The keyword arguments tamper with the file: the origin of the
    fixed joint link<i> -> frame<i>, the axis or type of joint i, a frame's name.
    """
    fixed_xyz, axes, types = fixed_xyz or {}, axes or {}, types or {}
    names = {i: f"frame{i}" for i in range(len(rows) + 1)} | (frame_names or {})
    parts = ['<robot name="chain">', '<link name="base_link"/>', f'<link name="{names[0]}"/>']
    parts.append(
        f'<joint name="base_to_frame0" type="fixed"><origin xyz="{base_xyz}"/>'
        f'<parent link="base_link"/><child link="{names[0]}"/></joint>'
    )
    for i, (kind, a) in enumerate(rows, start=1):
        lo, hi = limits[i - 1] if limits else (-1.0, 1.0)
        parts.append(f'<link name="link{i}"/><link name="{names[i]}"/>')
        parts.append(
            f'<joint name="joint{i}" type="{types.get(i, kind)}">'
            f'<parent link="{names[i - 1]}"/><child link="link{i}"/>'
            f'<axis xyz="{axes.get(i, "0 0 1")}"/>{_LIMIT.format(lo=lo, hi=hi)}</joint>'
        )
        parts.append(
            f'<joint name="link{i}_to_frame{i}" type="fixed">'
            f'<origin xyz="{fixed_xyz.get(i, f"{a!r} 0 0")}"/>'
            f'<parent link="link{i}"/><child link="{names[i]}"/></joint>'
        )
    n = len(rows)
    parts.append('<link name="tool"/>')
    parts.append(
        f'<joint name="frame{n}_to_tool" type="fixed"><origin xyz="{tool_xyz}"/>'
        f'<parent link="{names[n]}"/><child link="tool"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts)


def _chain_table(
    rows: list[tuple[str, float]],
    *,
    tool_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0),
    limits: list[tuple[float, float]] | None = None,
) -> DHTable:
    specs = []
    for i, (kind, a) in enumerate(rows):
        lo, hi = limits[i] if limits else (-1.0, 1.0)
        specs.append({"a": a, "joint_type": kind, "limits": _limits(lo, hi)})
    T_tool = np.eye(4)
    T_tool[:3, 3] = tool_xyz
    return DHTable.from_rows(specs, "standard", T_tool=T_tool)


def _limits(lo: float, hi: float):
    from pinmodel.dh.table import JointLimits

    return JointLimits(lo, hi, 1.0, 1.0)


PLANAR_2R = [("revolute", 0.5), ("revolute", 0.3)]


def _refused_by(table: DHTable, text: str) -> float:
    """The error in the verifier's refusal (the whole message checked), to 3 digits."""
    with pytest.raises(ModelError) as info:
        dh_urdf_kinematics_error(table, text)
    match = re.fullmatch(
        r"generated URDF's kinematics differ from the DH table by (\S+) \(tolerance 1e-09\): "
        r"this is a pinmodel bug, please report it",
        str(info.value),
    )
    assert match, str(info.value)
    return float(match.group(1))


def test_verify_accepts_a_hand_written_urdf_with_a_tool_offset() -> None:
    table = _chain_table(PLANAR_2R, tool_xyz=(0.0, 0.1, 0.2))
    error = dh_urdf_kinematics_error(table, _chain_urdf(PLANAR_2R, tool_xyz="0 0.1 0.2"))
    assert error < 1e-14


def test_verify_error_exactly_at_the_tolerance_is_accepted() -> None:
    """A base offset of z: every frame is off by exactly that z (the chain is planar in xy, so
    the z row of every product is exact), and KINEMATICS_TOLERANCE is the largest accepted."""
    table = _chain_table(PLANAR_2R)
    assert KINEMATICS_TOLERANCE == 1e-9
    at = _chain_urdf(PLANAR_2R, base_xyz="0 0 1e-9")
    assert dh_urdf_kinematics_error(table, at) == 1e-9
    below = _chain_urdf(PLANAR_2R, base_xyz="0 0 9.9e-10")
    assert dh_urdf_kinematics_error(table, below) == 9.9e-10


def test_verify_error_just_above_the_tolerance_is_refused() -> None:
    table = _chain_table(PLANAR_2R)
    above = _chain_urdf(PLANAR_2R, base_xyz="0 0 1.01e-9")
    with pytest.raises(ModelError) as info:
        dh_urdf_kinematics_error(table, above)
    assert str(info.value) == (
        "generated URDF's kinematics differ from the DH table by 1.01e-09 (tolerance 1e-09): "
        "this is a pinmodel bug, please report it"
    )


def test_verify_checks_the_last_dh_frame_itself() -> None:
    """Frame 2 off by 1e-6 along x of link 2, the tool put back where the table has it: only the
    comparison of frame n itself sees it."""
    table = _chain_table(PLANAR_2R)
    text = _chain_urdf(PLANAR_2R, fixed_xyz={2: "0.300001 0 0"}, tool_xyz="-1e-06 0 0")
    assert 1e-6 / math.sqrt(2) <= _refused_by(table, text) <= 1e-6


def test_verify_checks_the_tool_against_the_tool_transform() -> None:
    table = _chain_table(PLANAR_2R, tool_xyz=(0.0, 0.0, 0.2))
    text = _chain_urdf(PLANAR_2R, tool_xyz="0 0 0.2000001")
    assert _refused_by(table, text) == 1e-7


def test_verify_refuses_an_unloadable_urdf() -> None:
    with pytest.raises(ModelError) as info:
        dh_urdf_kinematics_error(_chain_table(PLANAR_2R), "<robot name='x'></robot>")
    assert str(info.value).startswith("Pinocchio cannot load the generated URDF: ")
    assert len(str(info.value)) > len("Pinocchio cannot load the generated URDF: ")


def test_verify_refuses_a_continuous_joint_nq_differs() -> None:
    """A continuous joint has nq = 2, nv = 1: nq alone differs from the table's n."""
    table = _chain_table(PLANAR_2R)
    text = _chain_urdf(PLANAR_2R, types={2: "continuous"})
    with pytest.raises(ModelError) as info:
        dh_urdf_kinematics_error(table, text)
    assert str(info.value) == "generated URDF has nq=3, nv=2; expected 2 (one per row)"


def test_verify_refuses_a_missing_dh_frame() -> None:
    table = _chain_table(PLANAR_2R)
    text = _chain_urdf(PLANAR_2R, frame_names={1: "frame_one"})
    with pytest.raises(ModelError) as info:
        dh_urdf_kinematics_error(table, text)
    assert str(info.value) == "generated URDF lacks a DH frame"


def test_verify_with_pinocchio_kinematics_sees_a_wrong_axis() -> None:
    """Below MAX_JOINTS_WITH_DATA, Pinocchio's own kinematics: a joint about x is measured."""
    table = _chain_table(PLANAR_2R)
    text = _chain_urdf(PLANAR_2R, axes={2: "1 0 0"})
    assert _refused_by(table, text) > 0.01


def test_verify_default_samples_and_seed() -> None:
    """Joint 1 in [0, pi/4], link 1 longer by delta in the URDF: frame 1 and all later frames
    are off by delta (cos q1, sin q1, 0), the largest entry delta cos q1. The documented
    sampling (``samples`` draws of uniform(lower, upper) from default_rng(seed)) fixes the
    smallest q1 seen, hence the error."""
    limits = [(0.0, math.pi / 4), (-1.0, 1.0)]
    table = _chain_table(PLANAR_2R, limits=limits)
    text = _chain_urdf(PLANAR_2R, fixed_xyz={1: "0.5000000005 0 0"}, limits=limits)
    delta = 0.5000000005 - 0.5

    def expected(samples: int, seed: int) -> float:
        rng = np.random.default_rng(seed)
        q1 = [rng.uniform([0.0, -1.0], [math.pi / 4, 1.0])[0] for _ in range(samples)]
        return delta * math.cos(min(q1))

    assert expected(11, 0) != pytest.approx(expected(10, 0), rel=1e-5, abs=0)  # the test can tell
    assert expected(10, 1) != pytest.approx(expected(10, 0), rel=1e-5, abs=0)
    assert dh_urdf_kinematics_error(table, text) == pytest.approx(expected(10, 0), rel=1e-5, abs=0)
    assert dh_urdf_kinematics_error(table, text, samples=3, seed=7) == pytest.approx(
        expected(3, 7), rel=1e-5
    )


def _long_rows(n: int) -> list[tuple[str, float]]:
    return [("prismatic" if i % 3 == 1 else "revolute", 0.01) for i in range(n)]


def test_verify_150_joints_uses_pinocchio_kinematics() -> None:
    """n = MAX_JOINTS_WITH_DATA: still Pinocchio's forward kinematics, which measures a joint
    about x (the model-level path would refuse its type instead)."""
    rows = _long_rows(150)
    table = _chain_table(rows)
    assert dh_urdf_kinematics_error(table, _chain_urdf(rows)) < 1e-12
    assert _refused_by(table, _chain_urdf(rows, axes={150: "1 0 0"})) > 1e-4


def test_verify_151_joints_model_level_path() -> None:
    """n > MAX_JOINTS_WITH_DATA: the product of joint placements and motions, revolute and
    prismatic; another joint type is refused by name."""
    rows = _long_rows(151)
    table = _chain_table(rows)
    assert dh_urdf_kinematics_error(table, _chain_urdf(rows)) < 1e-12
    tampered = _chain_urdf(rows, fixed_xyz={2: "0.0100001 0 0"})  # a prismatic row's link
    assert 1e-7 / math.sqrt(2) <= _refused_by(table, tampered) <= 1e-7
    with pytest.raises(ModelError) as info:
        dh_urdf_kinematics_error(table, _chain_urdf(rows, axes={3: "1 0 0"}))
    assert str(info.value) == "generated URDF has joint type JointModelRX, expected RZ or PZ"


# --- validate: exact refusal messages ----------------------------------------------------------

ARM = """<robot name="arm">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1"/>
      <geometry><box size="0.1 0.1 0.2"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
    </visual>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
    </visual>
  </link>
  <link name="l2">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
    <collision>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry>
    </collision>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
    <dynamics damping="0.1" friction="0.05"/>
  </joint>
  <joint name="elbow" type="continuous">
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="l2"/>
    <child link="tool"/>
  </joint>
  <pinmodel version="1">
    <gravity xyz="0 -9.81 0"/>
    <end_effector frame="tool"/>
    <motor joint="shoulder" rotor_inertia="0.0001" gear_ratio="-100" armature="1.0"/>
  </pinmodel>
</robot>
"""

_SHOULDER_LIMIT = '<limit lower="-3" upper="3" effort="10" velocity="2"/>'
_L1_INERTIA = '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'
_MOTOR = '<motor joint="shoulder" rotor_inertia="0.0001" gear_ratio="-100" armature="1.0"/>'
_ELBOW_AXIS = '<axis xyz="0 1 0"/>\n  </joint>'
_EXT_END = "  </pinmodel>"


def _arm(*edits: tuple[str, str]) -> str:
    text = ARM
    for old, new in edits:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def _joint(name: str, kind: str, parent: str, child: str, extra: str = "") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f"{extra}</joint>\n"
    )


_MASSIVE = (
    '<inertial><mass value="1"/>'
    '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'
)
_LIM = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'

# (id, edits of ARM, the whole message after "arm.urdf: ")
REFUSALS: list[tuple[str, tuple[tuple[str, str], ...], str]] = [
    (
        "doctype",
        (('<robot name="arm">', '<!DOCTYPE robot>\n<robot name="arm">'),),
        "<!DOCTYPE> found: DOCTYPE and ENTITY declarations are refused (entity expansion); "
        "a URDF needs neither",
    ),
    (
        "not_xml",
        (("</robot>", "</robt>"),),
        "not well-formed XML: mismatched tag: line 51, column 2",
    ),
    (
        "root",
        (('<robot name="arm">', '<robt name="arm">'), ("</robot>", "</robt>")),
        "<robt>: the root element must be <robot>",
    ),
    ("link_no_name", (('<link name="l2">', "<link>"),), "link #3: missing name attribute"),
    (
        "link_empty_name",
        (('<link name="l2">', '<link name="">'),),
        "link #3: missing name attribute",
    ),
    (
        "duplicate_link",
        (('<link name="tool"/>', '<link name="tool"/><link name="l1"/>'),),
        "link 'l1': duplicate link name",
    ),
    (
        "material_top_level",
        (
            ('<link name="base"/>', '<material name="m"><color rgba="1 0 0"/></material>\n'),
            ('<link name="l1">', '<link name="base"/><link name="l1">'),
        ),
        "robot <material> #1 <color rgba>: expected 4 finite numbers, got 3: '1 0 0'",
    ),
    (
        "joint_no_name",
        (('<joint name="elbow" type="continuous">', '<joint type="continuous">'),),
        "joint #2: missing name attribute",
    ),
    (
        "floating",
        (('"shoulder" type="revolute"', '"shoulder" type="floating"'),),
        "joint 'shoulder' type 'floating': floating base / planar joints are not supported yet "
        "(pinmodel handles fixed-base serial and tree robots for now)",
    ),
    (
        "planar",
        (('"elbow" type="continuous"', '"elbow" type="planar"'),),
        "joint 'elbow' type 'planar': floating base / planar joints are not supported yet "
        "(pinmodel handles fixed-base serial and tree robots for now)",
    ),
    (
        "unknown_type",
        (('"elbow" type="continuous"', '"elbow" type="ball"'),),
        "joint 'elbow': type must be one of revolute, continuous, prismatic, fixed, floating, "
        "planar, got 'ball'",
    ),
    (
        "missing_type",
        (('"elbow" type="continuous"', '"elbow"'),),
        "joint 'elbow': type must be one of revolute, continuous, prismatic, fixed, floating, "
        "planar, got None",
    ),
    (
        "no_parent",
        (('<parent link="l1"/>', ""),),
        "joint 'elbow': no <parent link=...>",
    ),
    (
        "parent_without_link",
        (('<parent link="l1"/>', "<parent/>"),),
        "joint 'elbow': no <parent link=...>",
    ),
    (
        "no_child",
        (('<child link="l2"/>', '<child link=""/>'),),
        "joint 'elbow': no <child link=...>",
    ),
    (
        "unknown_parent",
        (('<parent link="l1"/>', '<parent link="l9"/>'),),
        "joint 'elbow' <parent link>: no link named 'l9'",
    ),
    (
        "unknown_child",
        (('<child link="l2"/>', '<child link="l9"/>'),),
        "joint 'elbow' <child link>: no link named 'l9'",
    ),
    (
        "parent_is_child",
        (('<child link="l2"/>', '<child link="l1"/>'),),
        "joint 'elbow': parent and child are the same link 'l1'",
    ),
    (
        "duplicate_joint",
        (('"tool_joint"', '"elbow"'),),
        "joint 'elbow': duplicate joint name",
    ),
    (
        "two_parents",
        (('<child link="tool"/>', '<child link="l1"/>'),),
        "link 'l1': two parent joints, 'shoulder' and 'tool_joint' (a URDF is a tree)",
    ),
    (
        "two_roots",
        (('<link name="tool"/>', '<link name="tool"/><link name="cam"/><link name="imu"/>'),),
        "<robot>: more than one root link: 'base', 'cam', 'imu' (expected one link that no joint "
        "moves; join the others with joints)",
    ),
    (
        "cycle_beside_root",
        (
            ('<link name="tool"/>', '<link name="tool"/><link name="a"/><link name="b"/>'),
            (
                "<pinmodel",
                _joint("ab", "fixed", "a", "b") + _joint("ba", "fixed", "b", "a") + "<pinmodel",
            ),
        ),
        "<robot>: the joints form a cycle through links 'a', 'b' (expected a tree)",
    ),
    (
        "cycle_everywhere",
        (
            ('<link name="base"/>', ""),
            ('<link name="l1">', '<link name="base"/><link name="l1">'),
            ("<pinmodel", _joint("back", "fixed", "tool", "base") + "<pinmodel"),
        ),
        "<robot>: the joints form a cycle through links 'base', 'l1', 'l2', 'tool' "
        "(expected a tree)",
    ),
    (
        "visual_origin",
        (('<origin xyz="0 0 0.1"/>', '<origin xyz="0 0.1"/>'),),
        "link 'l1' <visual> <origin xyz>: expected 3 finite numbers, got 2: '0 0.1'",
    ),
    (
        "second_visual_rpy",
        (("<geometry><sphere", '<origin rpy="0 0 x"/><geometry><sphere'),),
        "link 'l1' <visual> #2 <origin rpy>: expected 3 finite numbers, got '0 0 x' "
        "('x' not a number)",
    ),
    (
        "box_count",
        (('<box size="0.1 0.1 0.2"/>', '<box size="0.1 0.1"/>'),),
        "link 'l1' <visual> <geometry> <box size>: expected 3 finite numbers, got 2: '0.1 0.1'",
    ),
    (
        "box_negative",
        (('<box size="0.1 0.1 0.2"/>', '<box size="0.1 -0.1 0.2"/>'),),
        "link 'l1' <visual> <geometry> <box size>: expected sizes >= 0, got [0.1, -0.1, 0.2]",
    ),
    (
        "box_zero_ok_then_sphere",
        (
            ('<box size="0.1 0.1 0.2"/>', '<box size="0 0 0"/>'),
            ('<sphere radius="0.05"/>', '<sphere radius="-0.05"/>'),
        ),
        "link 'l1' <visual> #2 <geometry> <sphere radius>: expected >= 0, got -0.05",
    ),
    (
        "sphere_missing_radius",
        (('<sphere radius="0.05"/>', "<sphere/>"),),
        "link 'l1' <visual> #2 <geometry> <sphere radius>: missing (expected a finite number)",
    ),
    (
        "cylinder_radius",
        (('radius="0.05" length="0.3"', 'radius="-1" length="0.3"'),),
        "link 'l2' <collision> <geometry> <cylinder radius>: expected >= 0, got -1.0",
    ),
    (
        "cylinder_length",
        (('radius="0.05" length="0.3"', 'radius="0" length="-0.3"'),),
        "link 'l2' <collision> <geometry> <cylinder length>: expected >= 0, got -0.3",
    ),
    (
        "capsule_length",
        (('<cylinder radius="0.05" length="0.3"/>', '<capsule radius="0.05" length="-2"/>'),),
        "link 'l2' <collision> <geometry> <capsule length>: expected >= 0, got -2.0",
    ),
    (
        "mesh_scale",
        (
            (
                '<cylinder radius="0.05" length="0.3"/>',
                '<mesh filename="a.stl" scale="1 1"/>',
            ),
        ),
        "link 'l2' <collision> <geometry> <mesh scale>: expected 3 finite numbers, got 2: '1 1'",
    ),
    (
        "second_collision",
        (
            (
                "</collision>",
                "</collision><collision><geometry><box size='1 1 nan'/></geometry></collision>",
            ),
        ),
        "link 'l2' <collision> #2 <geometry> <box size>: expected 3 finite numbers, "
        "got '1 1 nan' ('nan' not finite)",
    ),
    (
        "color",
        (('<color rgba="0.5 0.5 0.5 1"/>', '<color rgba="0.5 0.5 0.5"/>'),),
        "link 'l1' <visual> <material> <color rgba>: expected 4 finite numbers, got 3: "
        "'0.5 0.5 0.5'",
    ),
    (
        "collision_material",
        (
            (
                "</geometry>\n    </collision>",
                '</geometry><material name="m"><color rgba="1 1 1 inf"/></material></collision>',
            ),
        ),
        "link 'l2' <collision> <material> <color rgba>: expected 4 finite numbers, "
        "got '1 1 1 inf' ('inf' not finite)",
    ),
    (
        "inertial_origin",
        (('<origin xyz="0 0 0.1" rpy="0 0 0"/>\n      <mass', '<origin rpy="0 0"/><mass'),),
        "link 'l1' <inertial> <origin rpy>: expected 3 finite numbers, got 2: '0 0'",
    ),
    (
        "no_mass",
        (('<mass value="0.5"/>', ""),),
        "link 'l2' <inertial>: no <mass> element (expected <mass value=...>)",
    ),
    (
        "mass_no_value",
        (('<mass value="0.5"/>', '<mass valu="0.5"/>'),),
        "link 'l2' <inertial> <mass value>: missing (expected a finite number)",
    ),
    (
        "negative_mass",
        (('<mass value="0.5"/>', '<mass value="-0.5"/>'),),
        "link 'l2' <inertial> <mass value>: mass must be >= 0 kg, got -0.5",
    ),
    (
        "no_inertia",
        ((_L1_INERTIA, ""),),
        "link 'l1' <inertial>: no <inertia> element (expected ixx, ixy, ixz, iyy, iyz, izz)",
    ),
    (
        "inertia_missing_izz",
        ((_L1_INERTIA, _L1_INERTIA.replace(' izz="0.01"', "")),),
        "link 'l1' <inertial> <inertia izz>: missing (expected a finite number)",
    ),
    (
        "inertia_missing_ixy",
        ((_L1_INERTIA, _L1_INERTIA.replace(' ixy="0"', "")),),
        "link 'l1' <inertial> <inertia ixy>: missing (expected a finite number)",
    ),
    (
        "inertia_triangle",
        (
            (
                _L1_INERTIA,
                '<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.004"/>',
            ),
        ),
        "link 'l1' <inertial> <inertia>: inertia violates the triangle inequality: principal "
        "moment 0.004 > sum of the other two 0.002 kg m^2 (no mass distribution has these "
        "moments); to load published data as it is, pass allow_nonphysical=True "
        "(--allow-nonphysical)",
    ),
    (
        "inertia_not_psd",
        (
            (
                _L1_INERTIA,
                '<inertia ixx="-0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>',
            ),
        ),
        "link 'l1' <inertial> <inertia>: inertia about the centre of mass is not positive "
        "semi-definite (principal moments [-0.001, 0.01, 0.01] kg m^2); to load published data "
        "as it is, pass allow_nonphysical=True (--allow-nonphysical)",
    ),
    (
        "joint_origin",
        (('<origin xyz="0 0 0.2" rpy="0 0 0"/>', '<origin xyz="0 0 0.2" rpy="0 0 1e999"/>'),),
        "joint 'elbow' <origin rpy>: expected 3 finite numbers, got '0 0 1e999' "
        "('1e999' overflows)",
    ),
    (
        "axis_count",
        ((_ELBOW_AXIS, '<axis xyz="0 1"/></joint>'),),
        "joint 'elbow' <axis xyz>: expected 3 finite numbers, got 2: '0 1'",
    ),
    (
        "axis_missing_xyz",
        ((_ELBOW_AXIS, "<axis/></joint>"),),
        "joint 'elbow' <axis xyz>: missing (expected 3 finite numbers)",
    ),
    (
        "zero_axis",
        ((_ELBOW_AXIS, '<axis xyz="0 1e-13 0"/></joint>'),),
        "joint 'elbow' <axis xyz>: zero axis '0 1e-13 0'",
    ),
    (
        "revolute_no_limit",
        ((_SHOULDER_LIMIT, ""),),
        "joint 'shoulder': a revolute joint needs <limit lower upper effort velocity>, none given",
    ),
    (
        "prismatic_no_limit",
        ((_SHOULDER_LIMIT, ""), ('"shoulder" type="revolute"', '"shoulder" type="prismatic"')),
        "joint 'shoulder': a prismatic joint needs <limit lower upper effort velocity>, none given",
    ),
    (
        "limit_no_effort",
        ((_SHOULDER_LIMIT, '<limit lower="-3" upper="3" velocity="2"/>'),),
        "joint 'shoulder' <limit>: no effort attribute (URDF requires it)",
    ),
    (
        "limit_no_velocity",
        ((_SHOULDER_LIMIT, '<limit lower="-3" upper="3" effort="2"/>'),),
        "joint 'shoulder' <limit>: no velocity attribute (URDF requires it)",
    ),
    (
        "limits_reversed",
        ((_SHOULDER_LIMIT, '<limit lower="3" upper="-3" effort="10" velocity="2"/>'),),
        "joint 'shoulder' <limit>: lower 3.0 > upper -3.0 (expected lower <= upper)",
    ),
    (
        "lower_defaults_to_zero",
        ((_SHOULDER_LIMIT, '<limit upper="-0.5" effort="10" velocity="2"/>'),),
        "joint 'shoulder' <limit>: lower 0.0 > upper -0.5 (expected lower <= upper)",
    ),
    (
        "upper_defaults_to_zero",
        ((_SHOULDER_LIMIT, '<limit lower="0.5" effort="10" velocity="2"/>'),),
        "joint 'shoulder' <limit>: lower 0.5 > upper 0.0 (expected lower <= upper)",
    ),
    (
        "limit_lower_garbage",
        ((_SHOULDER_LIMIT, '<limit lower="1_0" upper="3" effort="10" velocity="2"/>'),),
        "joint 'shoulder' <limit lower>: expected a finite number, got '1_0' ('1_0' not a number)",
    ),
    (
        "limit_upper_two",
        ((_SHOULDER_LIMIT, '<limit lower="1" upper="3 4" effort="10" velocity="2"/>'),),
        "joint 'shoulder' <limit upper>: expected a finite number, got 2: '3 4'",
    ),
    (
        "negative_effort",
        ((_SHOULDER_LIMIT, '<limit lower="-3" upper="3" effort="-10" velocity="2"/>'),),
        "joint 'shoulder' <limit effort>: expected >= 0, got -10.0",
    ),
    (
        "negative_velocity",
        ((_SHOULDER_LIMIT, '<limit lower="-3" upper="3" effort="10" velocity="-2"/>'),),
        "joint 'shoulder' <limit velocity>: expected >= 0, got -2.0",
    ),
    (
        "continuous_limit_negative_velocity",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><limit velocity="-1"/></joint>'),),
        "joint 'elbow' <limit velocity>: expected >= 0, got -1.0",
    ),
    (
        "continuous_limit_lower_garbage",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><limit lower="x"/></joint>'),),
        "joint 'elbow' <limit lower>: expected a finite number, got 'x' ('x' not a number)",
    ),
    (
        "dynamics_neither",
        (('<dynamics damping="0.1" friction="0.05"/>', "<dynamics/>"),),
        "joint 'shoulder' <dynamics>: expected a damping or a friction attribute, got neither",
    ),
    (
        "negative_damping",
        (('<dynamics damping="0.1" friction="0.05"/>', '<dynamics damping="-0.1"/>'),),
        "joint 'shoulder' <dynamics damping>: expected >= 0, got -0.1",
    ),
    (
        "negative_friction",
        (('<dynamics damping="0.1" friction="0.05"/>', '<dynamics friction="-0.05"/>'),),
        "joint 'shoulder' <dynamics friction>: expected >= 0, got -0.05",
    ),
    (
        "mimic_multiplier",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><mimic joint="shoulder" multiplier="two"/></joint>'),),
        "joint 'elbow' <mimic multiplier>: expected a finite number, got 'two' "
        "('two' not a number)",
    ),
    (
        "mimic_offset",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><mimic joint="shoulder" offset="-NaN"/></joint>'),),
        "joint 'elbow' <mimic offset>: expected a finite number, got '-NaN' ('-NaN' not finite)",
    ),
    (
        "mimic_unknown",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><mimic joint="wrist"/></joint>'),),
        "joint 'elbow' <mimic joint>: no joint named 'wrist'",
    ),
    (
        "mimic_no_joint",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><mimic multiplier="2"/></joint>'),),
        "joint 'elbow' <mimic joint>: no joint named None",
    ),
    (
        "mimic_self",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><mimic joint="elbow"/></joint>'),),
        "joint 'elbow' <mimic joint>: a joint cannot mimic itself",
    ),
    (
        "mimic_fixed",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><mimic joint="tool_joint"/></joint>'),),
        "joint 'elbow' <mimic joint>: joint 'tool_joint' is fixed, expected a moving joint",
    ),
    (
        "safety_k_velocity",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><safety_controller k_position="1"/></joint>'),),
        "joint 'elbow' <safety_controller k_velocity>: missing (expected a finite number)",
    ),
    (
        "safety_soft_lower",
        (
            (
                _ELBOW_AXIS,
                '<axis xyz="0 1 0"/><safety_controller soft_lower_limit="+inf" k_velocity="1"/>'
                "</joint>",
            ),
        ),
        "joint 'elbow' <safety_controller soft_lower_limit>: expected a finite number, "
        "got '+inf' ('+inf' not finite)",
    ),
    (
        "safety_soft_upper",
        (
            (
                _ELBOW_AXIS,
                '<axis xyz="0 1 0"/><safety_controller soft_upper_limit="Infinity" '
                'k_velocity="1"/></joint>',
            ),
        ),
        "joint 'elbow' <safety_controller soft_upper_limit>: expected a finite number, "
        "got 'Infinity' ('Infinity' not finite)",
    ),
    (
        "safety_k_position",
        (
            (
                _ELBOW_AXIS,
                '<axis xyz="0 1 0"/><safety_controller k_position="-infinity" k_velocity="1"/>'
                "</joint>",
            ),
        ),
        "joint 'elbow' <safety_controller k_position>: expected a finite number, "
        "got '-infinity' ('-infinity' not finite)",
    ),
    (
        "calibration_rising",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><calibration rising="0x1"/></joint>'),),
        "joint 'elbow' <calibration rising>: expected a finite number, got '0x1' "
        "('0x1' not a number)",
    ),
    (
        "calibration_falling",
        ((_ELBOW_AXIS, '<axis xyz="0 1 0"/><calibration falling="nan"/></joint>'),),
        "joint 'elbow' <calibration falling>: expected a finite number, got 'nan' "
        "('nan' not finite)",
    ),
    (
        "two_extensions",
        ((_EXT_END, _EXT_END + '\n  <pinmodel version="1"/>'),),
        "<pinmodel>: expected at most one extension element, got 2",
    ),
    (
        "gravity_twice",
        (('<gravity xyz="0 -9.81 0"/>', '<gravity xyz="0 -9.81 0"/><gravity xyz="0 0 -1"/>'),),
        "<pinmodel> <gravity>: given 2 times",
    ),
    (
        "gravity_count",
        (('<gravity xyz="0 -9.81 0"/>', '<gravity xyz="0 -9.81"/>'),),
        "<pinmodel> <gravity xyz>: expected 3 finite numbers, got 2: '0 -9.81'",
    ),
    (
        "ee_no_frame",
        (('<end_effector frame="tool"/>', "<end_effector/>"),),
        "<pinmodel> <end_effector>: no frame attribute",
    ),
    (
        "ee_unknown",
        (('<end_effector frame="tool"/>', '<end_effector frame="gripper"/>'),),
        "<pinmodel> <end_effector frame>: no link or joint named 'gripper'",
    ),
    (
        "motor_no_joint",
        ((_MOTOR, _MOTOR + '<motor armature="1"/>'),),
        "<pinmodel> <motor> #2: no joint attribute",
    ),
    (
        "motor_unknown_joint",
        ((_MOTOR, '<motor joint="wrist" armature="1"/>'),),
        "<pinmodel> motor of joint 'wrist': no joint named 'wrist'",
    ),
    (
        "motor_fixed_joint",
        ((_MOTOR, '<motor joint="tool_joint" armature="1"/>'),),
        "<pinmodel> motor of joint 'tool_joint': joint 'tool_joint' is fixed, "
        "expected a moving joint",
    ),
    (
        "motor_twice",
        ((_MOTOR, _MOTOR + '<motor joint="shoulder" armature="1"/>'),),
        "<pinmodel> motor of joint 'shoulder': a second <motor> for the same joint",
    ),
    (
        "motor_negative_rotor",
        ((_MOTOR, '<motor joint="shoulder" rotor_inertia="-1"/>'),),
        "<pinmodel> motor of joint 'shoulder' <motor rotor_inertia>: expected >= 0, got -1.0",
    ),
    (
        "motor_zero_gear",
        ((_MOTOR, '<motor joint="shoulder" gear_ratio="0"/>'),),
        "<pinmodel> motor of joint 'shoulder' <motor gear_ratio>: expected a non-zero gear "
        "ratio, got 0",
    ),
    (
        "motor_gear_garbage",
        ((_MOTOR, '<motor joint="shoulder" gear_ratio="1e"/>'),),
        "<pinmodel> motor of joint 'shoulder' <motor gear_ratio>: expected a finite number, "
        "got '1e' ('1e' not a number)",
    ),
    (
        "motor_negative_armature",
        ((_MOTOR, '<motor joint="shoulder" armature="-1"/>'),),
        "<pinmodel> motor of joint 'shoulder' <motor armature>: expected >= 0, got -1.0",
    ),
    (
        "motor_inconsistent",
        (
            (
                _MOTOR,
                '<motor joint="shoulder" rotor_inertia="0.0001" gear_ratio="-100" armature="2"/>',
            ),
        ),
        "<pinmodel> motor of joint 'shoulder' <motor armature>: armature 2.0 != gear_ratio^2 "
        "* rotor_inertia = 1.0",
    ),
    (
        "motor_armature_just_outside_tolerance",
        (
            (
                _MOTOR,
                '<motor joint="shoulder" rotor_inertia="1" gear_ratio="1" '
                'armature="1.0000000011"/>',
            ),
        ),
        "<pinmodel> motor of joint 'shoulder' <motor armature>: armature 1.0000000011 != "
        "gear_ratio^2 * rotor_inertia = 1.0",
    ),
    (
        "friction_no_joint",
        ((_EXT_END, '<friction coulomb_positive="1" coulomb_negative="1"/>' + _EXT_END),),
        "<pinmodel> <friction> #1: no joint attribute",
    ),
    (
        "friction_unknown_joint",
        (
            (
                _EXT_END,
                '<friction joint="wrist" coulomb_positive="1" coulomb_negative="1"/>' + _EXT_END,
            ),
        ),
        "<pinmodel> friction of joint 'wrist': no joint named 'wrist'",
    ),
    (
        "friction_fixed_joint",
        (
            (
                _EXT_END,
                '<friction joint="tool_joint" coulomb_positive="1" coulomb_negative="1"/>'
                + _EXT_END,
            ),
        ),
        "<pinmodel> friction of joint 'tool_joint': joint 'tool_joint' is fixed, "
        "expected a moving joint",
    ),
    (
        "friction_twice",
        (
            (
                _EXT_END,
                '<friction joint="elbow" coulomb_positive="1" coulomb_negative="1"/>' * 2
                + _EXT_END,
            ),
        ),
        "<pinmodel> friction of joint 'elbow': a second <friction> for the same joint",
    ),
    (
        "friction_no_positive",
        ((_EXT_END, '<friction joint="elbow" coulomb_negative="1"/>' + _EXT_END),),
        "<pinmodel> friction of joint 'elbow' <friction>: no coulomb_positive attribute "
        "(expected both coulomb_positive, for qd > 0, and coulomb_negative, the magnitude for "
        "qd < 0, each >= 0 [N m or N])",
    ),
    (
        "friction_no_negative",
        ((_EXT_END, '<friction joint="elbow" coulomb_positive="1"/>' + _EXT_END),),
        "<pinmodel> friction of joint 'elbow' <friction>: no coulomb_negative attribute "
        "(expected both coulomb_positive, for qd > 0, and coulomb_negative, the magnitude for "
        "qd < 0, each >= 0 [N m or N])",
    ),
    (
        "friction_negative_positive",
        (
            (
                _EXT_END,
                '<friction joint="elbow" coulomb_positive="-1" coulomb_negative="1"/>' + _EXT_END,
            ),
        ),
        "<pinmodel> friction of joint 'elbow' <friction coulomb_positive>: expected >= 0, got -1.0",
    ),
    (
        "friction_negative_negative",
        (
            (
                _EXT_END,
                '<friction joint="elbow" coulomb_positive="1" coulomb_negative="-1"/>' + _EXT_END,
            ),
        ),
        "<pinmodel> friction of joint 'elbow' <friction coulomb_negative>: expected >= 0, got -1.0",
    ),
    (
        "friction_not_the_mean",
        (
            (
                _EXT_END,
                '<friction joint="shoulder" coulomb_positive="0.04" coulomb_negative="0.08"/>'
                + _EXT_END,
            ),
        ),
        "joint 'shoulder' <dynamics friction>: 0.05 != 0.06, the mean of the extension's "
        "coulomb_positive 0.04 and coulomb_negative 0.08 (a plain-URDF tool reads the "
        "symmetric value; it must be their mean)",
    ),
    (
        "moves_no_mass",
        (('<mass value="0.5"/>', '<mass value="0"/>'),),
        "joint 'elbow' moves no mass: the inertia matrix B would be singular (give the links an "
        "<inertial> or the joint an armature)",
    ),
    (
        "zero_armature_does_not_rescue",
        (
            ('<mass value="0.5"/>', '<mass value="0"/>'),
            (_MOTOR, _MOTOR + '<motor joint="elbow" armature="0"/>'),
        ),
        "joint 'elbow' moves no mass: the inertia matrix B would be singular (give the links an "
        "<inertial> or the joint an armature)",
    ),
]


@pytest.mark.parametrize(
    ("edits", "message"), [c[1:] for c in REFUSALS], ids=[c[0] for c in REFUSALS]
)
def test_validate_refusal_message(edits: tuple[tuple[str, str], ...], message: str) -> None:
    with pytest.raises(URDFError) as info:
        validate_urdf_string(_arm(*edits), name="arm.urdf")
    assert str(info.value) == f"arm.urdf: {message}"


def test_validate_arm_summary() -> None:
    summary = validate_urdf_string(ARM)
    assert summary.name == "arm"
    assert summary.root_link == "base"
    assert summary.joint_names == ("shoulder", "elbow")
    assert summary.joint_types == ("revolute", "continuous")
    assert summary.links == ("base", "l1", "l2", "tool")
    assert summary.gravity == (0.0, -9.81, 0.0)
    assert summary.ee == "tool"
    assert dict(summary.armature) == {"shoulder": 1.0}
    assert dict(summary.coulomb) == {}
    assert summary.is_serial is True
    assert summary.total_mass == 1.5
    assert summary.n == 2
    assert validate_urdf_string(ARM.replace('<robot name="arm">', "<robot>")).name == ""


def test_validate_accepts_every_number_form_urdfdom_reads() -> None:
    text = _arm(
        ('<origin xyz="0 0 0.2" rpy="0 0 0"/>', '<origin xyz=".5 5. +1e+3" rpy="-1E-3 1e3 0"/>'),
        ('<box size="0.1 0.1 0.2"/>', '<box size="  0.1\t0.1\n0.2 "/>'),
    )
    assert validate_urdf_string(text).joint_names == ("shoulder", "elbow")


def test_validate_ignores_what_pinocchio_ignores() -> None:
    """The axis of a fixed joint, unknown geometry, a mesh without scale, materials without
    colour, unknown elements; zero sizes and a zero mass with zero inertia are allowed."""
    text = _arm(
        (
            '<child link="tool"/>',
            '<child link="tool"/><axis xyz="0 0 0"/><limit lower="1" upper="0"/>',
        ),
        ('<sphere radius="0.05"/>', '<mesh filename="a.stl"/>'),
        (
            '<cylinder radius="0.05" length="0.3"/>',
            '<cylinder radius="0" length="0"/></geometry><geometry><torus r="x"/>',
        ),
        ('<color rgba="0.5 0.5 0.5 1"/>', '<texture filename="t.png"/>'),
        ("<pinmodel", '<gazebo reference="l1"><mu>x</mu></gazebo><pinmodel'),
    )
    summary = validate_urdf_string(text)
    assert summary.joint_names == ("shoulder", "elbow")
    assert summary.total_mass == 1.5


def test_validate_axis_norm_boundary() -> None:
    at = _arm((_ELBOW_AXIS, '<axis xyz="0 1e-12 0"/></joint>'))
    assert validate_urdf_string(at).n == 2
    with pytest.raises(URDFError, match=r"zero axis '0 9\.9e-13 0'$"):
        validate_urdf_string(_arm((_ELBOW_AXIS, '<axis xyz="0 9.9e-13 0"/></joint>')))
    tilted = _arm((_ELBOW_AXIS, '<axis xyz="6e-13 8e-13 0"/></joint>'))  # norm exactly 1e-12
    assert validate_urdf_string(tilted).n == 2


def test_validate_zero_bounds_are_inclusive() -> None:
    """Every >= 0 bound accepts 0; lower == upper is a valid (frozen) joint."""
    text = _arm(
        (_SHOULDER_LIMIT, '<limit lower="1" upper="1" effort="0" velocity="0"/>'),
        ('<dynamics damping="0.1" friction="0.05"/>', '<dynamics damping="0" friction="0"/>'),
        ('<mass value="0.5"/>', '<mass value="0"/>'),
        (_MOTOR, '<motor joint="shoulder" rotor_inertia="0" gear_ratio="2" armature="0"/>'),
        (_EXT_END, '<motor joint="elbow" armature="0.25"/>' + _EXT_END),
    )
    summary = validate_urdf_string(text)
    assert dict(summary.armature) == {"shoulder": 0.0, "elbow": 0.25}
    assert summary.total_mass == 1.0


def test_validate_armature_from_the_motor_data() -> None:
    """armature = gear_ratio^2 rotor_inertia when not given; given alone it is kept; rotor
    inertia or gear ratio alone give no armature; equality within 1e-9 relative."""
    cases = [
        ('<motor joint="shoulder" rotor_inertia="0.0002" gear_ratio="-50"/>', 0.5),
        ('<motor joint="shoulder" armature="0.75"/>', 0.75),
        ('<motor joint="shoulder" rotor_inertia="0.0002"/>', 0.0),
        ('<motor joint="shoulder" gear_ratio="3"/>', 0.0),
        (
            '<motor joint="shoulder" rotor_inertia="1" gear_ratio="1" armature="1.0000000009"/>',
            1.0000000009,
        ),
        (
            '<motor joint="shoulder" rotor_inertia="1" gear_ratio="1" armature="0.9999999991"/>',
            0.9999999991,
        ),
    ]
    for motor, armature in cases:
        summary = validate_urdf_string(_arm((_MOTOR, motor)))
        assert dict(summary.armature) == {"shoulder": pytest.approx(armature, rel=1e-15)}, motor
    with pytest.raises(URDFError, match=r"armature 0\.9999999989 != gear_ratio"):
        validate_urdf_string(
            _arm(
                (
                    _MOTOR,
                    '<motor joint="shoulder" rotor_inertia="1" gear_ratio="1" '
                    'armature="0.9999999989"/>',
                )
            )
        )


def test_validate_armature_rescues_a_massless_joint_and_coulomb_summary() -> None:
    text = _arm(
        ('<mass value="0.5"/>', '<mass value="0"/>'),
        (_EXT_END, '<motor joint="elbow" gear_ratio="10" rotor_inertia="0.001"/>' + _EXT_END),
        (
            _EXT_END,
            '<friction joint="shoulder" coulomb_positive="0.04" coulomb_negative="0.06"/>'
            '<friction joint="elbow" coulomb_positive="1" coulomb_negative="0"/>' + _EXT_END,
        ),
    )
    summary = validate_urdf_string(text)
    assert dict(summary.armature) == {"shoulder": 1.0, "elbow": pytest.approx(0.1, rel=1e-15)}
    assert dict(summary.coulomb) == {"shoulder": (0.04, 0.06), "elbow": (1.0, 0.0)}
    assert summary.total_mass == 1.0


def test_validate_friction_mean_within_relative_tolerance() -> None:
    friction = '<friction joint="shoulder" coulomb_positive="{p}" coulomb_negative="0.05"/>'
    ok = _arm((_EXT_END, friction.format(p="0.0500000001") + _EXT_END))
    assert dict(validate_urdf_string(ok).coulomb) == {"shoulder": (0.0500000001, 0.05)}
    bad = _arm((_EXT_END, friction.format(p="0.0500000002") + _EXT_END))
    with pytest.raises(URDFError, match=r"<dynamics friction>: 0\.05 != 0\.0500000001, the mean"):
        validate_urdf_string(bad)
    # no <dynamics friction>: nothing to agree with
    no_plain = _arm(
        ('<dynamics damping="0.1" friction="0.05"/>', '<dynamics damping="0.1"/>'),
        (_EXT_END, friction.format(p="3") + _EXT_END),
    )
    assert dict(validate_urdf_string(no_plain).coulomb) == {"shoulder": (3.0, 0.05)}


def test_validate_ee_may_name_a_joint_and_defaults() -> None:
    summary = validate_urdf_string(
        _arm(('<end_effector frame="tool"/>', '<end_effector frame="elbow"/>'))
    )
    assert summary.ee == "elbow"
    bare = _arm(
        ('<gravity xyz="0 -9.81 0"/>', ""), ('<end_effector frame="tool"/>', ""), (_MOTOR, "")
    )
    summary = validate_urdf_string(bare)
    assert (summary.gravity, summary.ee, dict(summary.armature)) == ((0.0, 0.0, -9.81), None, {})
    no_ext = ARM[: ARM.index("  <pinmodel")] + "</robot>\n"
    summary = validate_urdf_string(no_ext)
    assert (summary.gravity, summary.ee, dict(summary.armature)) == ((0.0, 0.0, -9.81), None, {})


_MASSLESS = _arm(
    ('<mass value="1.0"/>', '<mass value="0"/>'),
    (_L1_INERTIA, '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>'),
    ('<mass value="0.5"/>', '<mass value="0"/>'),
    (_MOTOR, ""),
)


def test_validate_kinematic_model_and_require_dynamics(tmp_path: Path) -> None:
    massless = _MASSLESS
    summary = validate_urdf_string(massless)
    assert summary.total_mass == 0.0
    with pytest.raises(URDFError) as info:
        validate_urdf_string(massless, name="k.urdf", require_dynamics=True)
    assert str(info.value) == (
        "k.urdf: joint 'shoulder' moves no mass: the inertia matrix B would be singular "
        "(give the links an <inertial> or the joint an armature)"
    )
    path = _write(tmp_path, "k.urdf", massless)
    assert validate_urdf(path).total_mass == 0.0
    with pytest.raises(URDFError, match=r"k\.urdf: joint 'shoulder' moves no mass"):
        validate_urdf(path, require_dynamics=True)


_NON_PSD = _arm(
    (_L1_INERTIA, '<inertia ixx="-0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>')
)


def test_validate_string_refuses_nonphysical_by_default_and_allows_on_request() -> None:
    with pytest.raises(URDFError, match="not positive semi-definite"):
        validate_urdf_string(_NON_PSD)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        summary = validate_urdf_string(_NON_PSD, name="np.urdf", allow_nonphysical=True)
    assert summary.total_mass == 1.5
    [warning] = caught
    assert warning.category is NonPhysicalInertiaWarning
    assert str(warning.message).startswith(
        "np.urdf: link 'l1' <inertial> <inertia>: non-physical inertia loaded as asked "
        "(allow_nonphysical): inertia about the centre of mass is not positive semi-definite"
    )


def test_validate_file_nonphysical(tmp_path: Path) -> None:
    path = tmp_path / "np.urdf"
    path.write_text(_NON_PSD, encoding="utf-8")
    with pytest.raises(URDFError, match="not positive semi-definite"):
        validate_urdf(path)
    with pytest.warns(NonPhysicalInertiaWarning, match=r"^named\.urdf: link 'l1' <inertial>"):
        assert validate_urdf(path, name="named.urdf", allow_nonphysical=True).n == 2


def _write(directory: Path, name: str, text: str) -> Path:
    path = directory / name
    path.write_text(text, encoding="utf-8")
    return path


# --- validate: reading files -------------------------------------------------------------------


def test_read_urdf_document_fields(tmp_path: Path) -> None:
    path = _write(tmp_path, "arm.urdf", ARM)
    doc = read_urdf(path)
    assert (doc.text, doc.name, doc.path) == (ARM, str(path), path)
    named = read_urdf(str(path), name="my arm")
    assert (named.text, named.name, named.path) == (ARM, "my arm", path)
    assert isinstance(named.path, Path)


def test_read_urdf_named_errors_use_the_name(tmp_path: Path) -> None:
    cases = [
        (tmp_path / "missing.urdf", "no such file"),
        (_write(tmp_path, "empty.urdf", ""), "empty file"),
        (_write(tmp_path, "blank.urdf", " \n"), "empty (whitespace only)"),
        (
            _write(tmp_path, "nul.urdf", "<r\0"),
            "binary data (a NUL byte at offset 2), not URDF text",
        ),
        (tmp_path, "is a directory, not a URDF file"),
    ]
    for path, message in cases:
        with pytest.raises(URDFError) as info:
            read_urdf(path, name="shown.urdf")
        assert str(info.value) == f"shown.urdf: {message}"
        with pytest.raises(URDFError) as info:
            validate_urdf(str(path), name="shown.urdf")
        assert str(info.value) == f"shown.urdf: {message}"
        with pytest.raises(URDFError) as info:
            read_urdf(path)
        assert str(info.value) == f"{path}: {message}"


def test_read_urdf_refuses_text_and_non_paths() -> None:
    message = (
        "got URDF text where a file path is expected: use urdf_document(text) or "
        "Robot.from_urdf_string(text)"
    )
    for text in ("<robot/>", "  \ufeff<robot/>", "\ufeff \n<robot/>", "\n\t<robot/>"):
        with pytest.raises(InputError) as info:
            read_urdf(text)
        assert str(info.value) == message, repr(text)
    for value, kind in ((42, "int"), (None, "NoneType"), (b"arm.urdf", "bytes")):
        with pytest.raises(InputError) as info:
            read_urdf(value)  # type: ignore[arg-type]
        assert str(info.value) == f"a URDF path must be a str or a path, got {kind}"


# --- writer: the exact XML of a small robot ----------------------------------------------------

_HEADER = (
    '<?xml version="1.0" encoding="utf-8"?>\n'
    "<!-- Written by pinmodel. The <pinmodel> element holds what URDF cannot: gravity, the\n"
    "     end-effector frame, motor data (armature = gear_ratio^2 * rotor_inertia [kg m^2]) and\n"
    "     asymmetric Coulomb friction (<friction coulomb_positive> for qd > 0,\n"
    "     <friction coulomb_negative> the magnitude for qd < 0; <dynamics friction> holds their\n"
    "     mean). Other URDF tools ignore it. -->\n"
)

_Rz90 = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]  # yaw pi/2
_Rx90 = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]  # roll pi/2


def _T(R: list[list[float]], p: tuple[float, float, float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def _tiny_robot():
    from pinmodel.urdf import ir

    inertia = [[0.1, 0.01, 0.02], [0.01, 0.2, 0.03], [0.02, 0.03, 0.3]]
    arm = ir.Link(
        "arm",
        ir.Inertial(2.0, _T(np.eye(3).tolist(), (0.01, -0.02, 0.15)), inertia),
        (
            ir.Visual(ir.Cylinder(0.05, 0.3), _T(_Rx90, (0.0, 0.0, 0.15)), "red", "v1"),
            ir.Visual(ir.Box((0.1, 0.2, 0.3))),
            ir.Visual(ir.Sphere(0.025), material="blue"),
            ir.Visual(ir.Mesh("package://arm/a.stl", (1.0, 2.0, 3.0)), name="mesh"),
        ),
    )
    slider = ir.Link("slider", ir.Inertial(0.5, np.eye(4), np.diag([1e-3, 2e-3, 3e-3])))
    joints = (
        ir.Joint(
            "j1",
            "revolute",
            "base",
            "arm",
            _T(_Rz90, (0.0, 0.0, 0.1)),
            (0.0, 1.0, 0.0),
            ir.Limit(-1.5, 2.5, 3.0, 40.0),
            ir.Dynamics(0.125, 0.2),
        ),
        ir.Joint("j2", "prismatic", "arm", "slider", limit=ir.Limit(0.0, 0.25, 0.5, 100.0)),
        ir.Joint("spin", "continuous", "slider", "wheel", axis=(1.0, 0.0, 0.0)),
        ir.Joint("fix", "fixed", "wheel", "tip", _T(np.eye(3).tolist(), (1e-16, -0.0, 0.5))),
    )
    extension = ir.PinmodelExtension(
        gravity=(0.0, -9.81, 0.0),
        ee="tip",
        motors=(ir.MotorData("j1", 0.0001, -50.0), ir.MotorData("j2", 0.002, 3.0)),
        coulomb=(ir.CoulombData("j1", 0.1, 0.3),),
        dh_convention="modified",
        source="book, table 2.1",
    )
    return ir.Robot(
        "tiny",
        (ir.Link("base"), arm, slider, ir.Link("wheel"), ir.Link("tip")),
        joints,
        (ir.Material("red", (1.0, 0.0, 0.0, 1.0)), ir.Material("blue", (0.0, 0.0, 0.5, 0.25))),
        extension,
    )


TINY_URDF = (
    _HEADER
    + """<robot name="tiny">
  <material name="red">
    <color rgba="1.0 0 0 1.0" />
  </material>
  <material name="blue">
    <color rgba="0 0 0.5 0.25" />
  </material>
  <link name="base" />
  <link name="arm">
    <inertial>
      <origin xyz="0.01 -0.02 0.15" rpy="0 0 0" />
      <mass value="2.0" />
      <inertia ixx="0.1" ixy="0.01" ixz="0.02" iyy="0.2" iyz="0.03" izz="0.3" />
    </inertial>
    <visual name="v1">
      <origin xyz="0 0 0.15" rpy="1.5707963267948966 0 0" />
      <geometry>
        <cylinder radius="0.05" length="0.3" />
      </geometry>
      <material name="red" />
    </visual>
    <visual>
      <geometry>
        <box size="0.1 0.2 0.3" />
      </geometry>
    </visual>
    <visual>
      <geometry>
        <sphere radius="0.025" />
      </geometry>
      <material name="blue" />
    </visual>
    <visual name="mesh">
      <geometry>
        <mesh filename="package://arm/a.stl" scale="1.0 2.0 3.0" />
      </geometry>
    </visual>
  </link>
  <link name="slider">
    <inertial>
      <mass value="0.5" />
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003" />
    </inertial>
  </link>
  <link name="wheel" />
  <link name="tip" />
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966" />
    <parent link="base" />
    <child link="arm" />
    <axis xyz="0 1.0 0" />
    <limit lower="-1.5" upper="2.5" velocity="3.0" effort="40.0" />
    <dynamics damping="0.125" friction="0.2" />
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="arm" />
    <child link="slider" />
    <axis xyz="0 0 1.0" />
    <limit lower="0" upper="0.25" velocity="0.5" effort="100.0" />
  </joint>
  <joint name="spin" type="continuous">
    <parent link="slider" />
    <child link="wheel" />
    <axis xyz="1.0 0 0" />
  </joint>
  <joint name="fix" type="fixed">
    <origin xyz="0 0 0.5" rpy="0 0 0" />
    <parent link="wheel" />
    <child link="tip" />
  </joint>
  <pinmodel version="1">
    <gravity xyz="0 -9.81 0" />
    <end_effector frame="tip" />
    <dh convention="modified" />
    <source>book, table 2.1</source>
    <motor joint="j1" rotor_inertia="0.0001" gear_ratio="-50.0" armature="0.25" />
    <motor joint="j2" rotor_inertia="0.002" gear_ratio="3.0" armature="0.018000000000000002" />
    <friction joint="j1" coulomb_positive="0.1" coulomb_negative="0.3" />
  </pinmodel>
</robot>
"""
)


def test_writer_exact_xml() -> None:
    from pinmodel.urdf import urdf_to_string

    assert urdf_to_string(_tiny_robot()) == TINY_URDF


def test_writer_minimal_robot_and_empty_extension() -> None:
    from pinmodel.urdf import ir, urdf_to_string

    bare = ir.Robot("one", (ir.Link("only"),), ())
    assert (
        urdf_to_string(bare) == _HEADER + '<robot name="one">\n  <link name="only" />\n</robot>\n'
    )
    ext = ir.Robot("one", (ir.Link("only"),), (), extension=ir.PinmodelExtension())
    assert urdf_to_string(ext) == _HEADER + (
        '<robot name="one">\n  <link name="only" />\n  <pinmodel version="1">\n'
        '    <gravity xyz="0 0 -9.81" />\n  </pinmodel>\n</robot>\n'
    )


def test_writer_number_formatting() -> None:
    from pinmodel.urdf.writer import _num, _nums

    assert _num(9.99e-16) == "0"
    assert _num(-9.99e-16) == "0"
    assert _num(-0.0) == "0"
    assert _num(1e-15) == "1e-15"
    assert _num(-1e-15) == "-1e-15"
    assert _num(2) == "2.0"
    assert _num(np.float64(0.1)) == "0.1"
    assert _num(1e20) == "1e+20"
    assert _num(1 / 3) == "0.3333333333333333"
    assert _nums([[1.0, 2e-16], [-3.5, 4]]) == "1.0 0 -3.5 4.0"
    assert _nums(()) == ""


def test_rpy_of_known_rotations() -> None:
    """R = Rz(yaw) Ry(pitch) Rx(roll), the matrices multiplied out by hand."""
    from pinmodel.urdf.writer import matrix_to_urdf_rpy

    c, s = math.cos(0.3), math.sin(0.3)
    cases = [
        (np.eye(3), (0.0, 0.0, 0.0)),
        (np.array(_Rz90), (0.0, 0.0, math.pi / 2)),
        (np.array(_Rx90), (math.pi / 2, 0.0, 0.0)),
        (np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]), (0.0, math.pi / 2, 0.0)),
        # gimbal lock, Ry(pi/2) Rx(0.3) = Rz(-0.3) Ry(pi/2): roll folded into yaw
        (np.array([[0.0, s, c], [0.0, c, -s], [-1.0, 0.0, 0.0]]), (0.0, math.pi / 2, -0.3)),
        # Ry(-pi/2) Rx(0.3) = Rz(0.3) Ry(-pi/2)
        (np.array([[0.0, -s, -c], [0.0, c, -s], [1.0, 0.0, 0.0]]), (0.0, -math.pi / 2, 0.3)),
        # Rz(0.3) Ry(0) Rx(pi): a half-turn roll
        (np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]]), (math.pi, 0.0, 0.3)),
    ]
    for R, expected in cases:
        assert matrix_to_urdf_rpy(R) == pytest.approx(expected, abs=1e-15), R
    # cos(pitch) = 1e-11, above the 1e-12 gimbal threshold: Ry(pi/2 - 1e-11) Rx(0.3)
    e = 1e-11
    R = np.array([[e, s, c], [0.0, c, -s], [-1.0, e * s, e * c]])
    roll, pitch, yaw = matrix_to_urdf_rpy(R)
    assert (roll, yaw) == pytest.approx((0.3, 0.0), abs=1e-15)
    assert pitch == pytest.approx(math.pi / 2 - e, abs=1e-15)


def test_write_urdf_writes_the_text_and_returns_the_path(tmp_path: Path) -> None:
    from pinmodel.urdf import write_urdf

    target = tmp_path / "tiny.urdf"
    returned = write_urdf(_tiny_robot(), str(target))
    assert isinstance(returned, Path)
    assert returned == target
    assert target.read_bytes() == TINY_URDF.encode("utf-8")
    write_urdf("<robot name='\u00e9'/>", target, force=True)
    assert target.read_bytes() == "<robot name='\u00e9'/>".encode()


_ASCII_LOCALE_WRITE = """
import sys
from pinmodel.urdf import ir, write_urdf
robot = ir.Robot("bras\\u00e9", (ir.Link("\\u00e9paule"),), ())
write_urdf(robot, sys.argv[1])
write_urdf("<robot name='\\u00e9'/>", sys.argv[2])
"""


def test_write_urdf_is_utf8_whatever_the_locale(tmp_path: Path) -> None:
    """Under an ASCII locale (no UTF-8 mode, no locale coercion) the file is still UTF-8."""
    env = dict(os.environ, LC_ALL="C", LANG="C", PYTHONUTF8="0", PYTHONCOERCECLOCALE="0")
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    run = subprocess.run(
        [sys.executable, "-c", _ASCII_LOCALE_WRITE, str(a), str(b)],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert '<robot name="bras\u00e9">\n  <link name="\u00e9paule" />' in a.read_text("utf-8")
    assert b.read_bytes() == b"<robot name='\xc3\xa9'/>"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('<robot name="r"/>', "<robot>: no <link> elements (a robot needs at least one link)"),
        (
            '<robot name="r"><joint name="j"/></robot>',
            "<robot>: no <link> elements (a robot needs at least one link)",
        ),
        ("<urdf/>", "<urdf>: the root element must be <robot>"),
        ("hello", "not well-formed XML: syntax error: line 1, column 0"),
        (
            '<robot name="r"><link name="a"/><link name="a"/></robot>',
            "link 'a': duplicate link name",
        ),
    ],
)
def test_validate_whole_document_refusals(text: str, message: str) -> None:
    with pytest.raises(URDFError) as info:
        validate_urdf_string(text, name="r.urdf")
    assert str(info.value) == f"r.urdf: {message}"
    with pytest.raises(URDFError) as info:
        validate_urdf_string(text)
    assert str(info.value) == f"<urdf text>: {message}"


# --- from_dh: DH tables -> URDF, checked with Pinocchio and by hand ----------------------------


def _rx(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _dh_standard_by_hand(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Book eq. 2.52, multiplied out."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _dh_modified_by_hand(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Craig: Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i), multiplied out."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st, 0.0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


# (a, alpha, d, theta, type, offset)
_ROWS = [
    (0.3, math.pi / 2, 0.2, 0.0, "revolute", 0.1),
    (0.1, -0.7, 0.0, 0.5, "prismatic", 0.05),
    (0.0, 0.4, -0.15, 0.0, "revolute", -0.3),
    (0.25, 0.0, 0.0, -0.2, "prismatic", 0.0),
]
_T_BASE = _T((_rz(0.4) @ _ry(-1.1)).tolist(), (0.3, -0.2, 0.5))
_T_TOOL = _T((_rx(0.9) @ _rz(2.0)).tolist(), (0.01, 0.02, 0.15))


def _table(convention: str, **kwargs: object) -> DHTable:
    from pinmodel.dh.table import JointLimits

    rows = [
        {
            "a": a,
            "alpha": alpha,
            "d": d,
            "theta": theta,
            "joint_type": kind,
            "offset": offset,
            "limits": JointLimits(-1.0 - i, 1.0 + i / 2, 2.0 + i, 30.0 + i),
        }
        for i, (a, alpha, d, theta, kind, offset) in enumerate(_ROWS)
    ]
    return DHTable.from_rows(rows, convention, T_base=_T_BASE, T_tool=_T_TOOL, **kwargs)


def _frames_by_hand(convention: str, q: np.ndarray) -> list[np.ndarray]:
    A = _dh_standard_by_hand if convention == "standard" else _dh_modified_by_hand
    out = [_T_BASE]
    for (a, alpha, d, theta, kind, offset), qi in zip(_ROWS, q, strict=True):
        if kind == "revolute":
            out.append(out[-1] @ A(a, alpha, d, qi + offset))
        else:
            out.append(out[-1] @ A(a, alpha, qi + offset, theta))
    return out


def _urdf_of(table: DHTable) -> str:
    from pinmodel.urdf import dh_to_urdf, urdf_to_string

    return urdf_to_string(dh_to_urdf(table))


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_dh_to_urdf_kinematics_equal_the_hand_product(convention: str) -> None:
    model = pin.buildModelFromXML(_urdf_of(_table(convention)))
    data = model.createData()
    assert model.nq == model.nv == 4
    assert list(model.names)[1:] == ["joint1", "joint2", "joint3", "joint4"]
    rng = np.random.default_rng(3)
    for q in [np.zeros(4), *rng.uniform(-1.0, 1.0, size=(4, 4))]:
        pin.framesForwardKinematics(model, data, q)
        expected = _frames_by_hand(convention, q)
        for i in range(5):
            actual = data.oMf[model.getFrameId(f"frame{i}")].homogeneous
            np.testing.assert_allclose(actual, expected[i], rtol=0, atol=1e-13)
        tool = data.oMf[model.getFrameId("tool")].homogeneous
        np.testing.assert_allclose(tool, expected[4] @ _T_TOOL, rtol=0, atol=1e-13)


def _tree(text: str):
    import xml.etree.ElementTree as ET

    return ET.fromstring(text)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_dh_to_urdf_layout(convention: str) -> None:
    from pinmodel.dh.table import Friction, Motor

    rows = [
        {"a": 0.5, "friction": Friction(0.5, coulomb_positive=0.2, coulomb_negative=0.4)},
        {"a": 0.25, "motor": Motor(0.001, -10.0), "friction": Friction(0.1, 0.3)},
        {
            "a": 0.125,
            "joint_type": "prismatic",
            "motor": Motor(0.5, 2.0),
            "name": "slide",
            "joint_name": "lift",
        },
    ]
    table = DHTable.from_rows(
        rows, convention, name="arm3", ee="flange", gravity=[0.0, 0.0, -1.62], source="moon"
    )
    root = _tree(_urdf_of(table))
    assert root.tag == "robot"
    assert root.get("name") == "arm3"
    assert [(m.get("name"), m.find("color").get("rgba")) for m in root.findall("material")] == [
        ("pinmodel_link", "0.93 0.55 0.13 1.0"),
        ("pinmodel_joint", "0.25 0.35 0.55 1.0"),
        ("pinmodel_tool", "0.2 0.7 0.3 1.0"),
    ]
    assert [link.get("name") for link in root.findall("link")] == [
        "base_link",
        "frame0",
        "link1",
        "frame1",
        "link2",
        "frame2",
        "slide",
        "frame3",
        "flange",
    ]
    joints = [
        (j.get("name"), j.get("type"), j.find("parent").get("link"), j.find("child").get("link"))
        for j in root.findall("joint")
    ]
    assert joints == [
        ("base_to_frame0", "fixed", "base_link", "frame0"),
        ("joint1", "revolute", "frame0", "link1"),
        ("link1_to_frame1", "fixed", "link1", "frame1"),
        ("joint2", "revolute", "frame1", "link2"),
        ("link2_to_frame2", "fixed", "link2", "frame2"),
        ("lift", "prismatic", "frame2", "slide"),
        ("slide_to_frame3", "fixed", "slide", "frame3"),
        ("frame3_to_flange", "fixed", "frame3", "flange"),
    ]
    moving = [j for j in root.findall("joint") if j.get("type") != "fixed"]
    assert [j.find("axis").get("xyz") for j in moving] == ["0 0 1.0"] * 3
    assert [j.find("limit").attrib for j in moving] == [
        {
            "lower": repr(-2 * math.pi),
            "upper": repr(2 * math.pi),
            "velocity": "100.0",
            "effort": "10000.0",
        },
    ] * 2 + [{"lower": "-10.0", "upper": "10.0", "velocity": "100.0", "effort": "10000.0"}]
    assert [None if j.find("dynamics") is None else j.find("dynamics").attrib for j in moving] == [
        {"damping": "0.5", "friction": "0.30000000000000004"},
        {"damping": "0.1", "friction": "0.3"},
        None,
    ]
    ext = root.find("pinmodel")
    assert [(e.tag, e.attrib, e.text) for e in ext] == [
        ("gravity", {"xyz": "0 0 -1.62"}, None),
        ("end_effector", {"frame": "flange"}, None),
        ("dh", {"convention": convention}, None),
        ("source", {}, "moon"),
        (
            "motor",
            {"joint": "joint2", "rotor_inertia": "0.001", "gear_ratio": "-10.0", "armature": "0.1"},
            None,
        ),
        (
            "motor",
            {"joint": "lift", "rotor_inertia": "0.5", "gear_ratio": "2.0", "armature": "2.0"},
            None,
        ),
        (
            "friction",
            {"joint": "joint1", "coulomb_positive": "0.2", "coulomb_negative": "0.4"},
            None,
        ),
    ]
    summary = validate_urdf_string(_urdf_of(table))
    assert dict(summary.coulomb) == {"joint1": (0.2, 0.4)}
    model = pin.buildModelFromXML(_urdf_of(table))
    np.testing.assert_array_equal(model.damping, [0.5, 0.1, 0.0])
    np.testing.assert_array_equal(model.friction, [0.30000000000000004, 0.3, 0.0])
    np.testing.assert_array_equal(model.lowerPositionLimit, [-2 * math.pi, -2 * math.pi, -10.0])
    np.testing.assert_array_equal(model.velocityLimit, [100.0, 100.0, 100.0])
    np.testing.assert_array_equal(model.effortLimit, [1e4, 1e4, 1e4])


def test_dh_to_urdf_limits_in_their_places() -> None:
    model = pin.buildModelFromXML(_urdf_of(_table("standard")))
    np.testing.assert_array_equal(model.lowerPositionLimit, [-1.0, -2.0, -3.0, -4.0])
    np.testing.assert_array_equal(model.upperPositionLimit, [1.0, 1.5, 2.0, 2.5])
    np.testing.assert_array_equal(model.velocityLimit, [2.0, 3.0, 4.0, 5.0])
    np.testing.assert_array_equal(model.effortLimit, [30.0, 31.0, 32.0, 33.0])
    root = _tree(_urdf_of(_table("modified", gravity=[1.0, 2.0, 3.0])))
    assert root.find("pinmodel/gravity").get("xyz") == "1.0 2.0 3.0"
    assert root.find("pinmodel/source") is None  # no source given


def _rpy_matrix(rpy: str) -> np.ndarray:
    roll, pitch, yaw = (float(x) for x in rpy.split())
    return _rz(yaw) @ _ry(pitch) @ _rx(roll)


def _visuals(root, link: str) -> list[tuple[str, str, dict[str, str], object]]:
    """(name, shape, attributes, (p0, p1) for a cylinder's axis ends or None) per visual."""
    out = []
    for visual in root.find(f"link[@name='{link}']").findall("visual"):
        shape = visual.find("geometry")[0]
        ends = None
        origin = visual.find("origin")
        if shape.tag == "cylinder" and origin is not None:
            centre = np.array([float(x) for x in origin.get("xyz").split()])
            half = 0.5 * float(shape.get("length")) * _rpy_matrix(origin.get("rpy"))[:, 2]
            ends = (centre - half, centre + half)
        out.append((visual.get("name"), shape.tag, dict(shape.attrib), ends))
        assert visual.find("material").get("name") == (
            "pinmodel_joint"
            if visual.get("name") in ("joint", "slider")
            else "pinmodel_tool"
            if visual.get("name") == "tool"
            else "pinmodel_link"
        )
    return out


def _check_segments(visuals, points: list[tuple[float, float, float]], names: list[str]) -> None:
    segments = [v for v in visuals if v[0].startswith("segment")]
    assert [v[0] for v in segments] == names
    assert len(segments) == len(points) - 1
    for (_, _, _, (p0, p1)), a, b in zip(segments, points[:-1], points[1:], strict=True):
        np.testing.assert_allclose(p0, a, rtol=0, atol=1e-13)
        np.testing.assert_allclose(p1, b, rtol=0, atol=1e-13)


def test_dh_to_urdf_geometry_standard() -> None:
    """Scale = sum |a| + sum |d| (revolute) + |tool offset| = 0.3 + 0.1 + 0.2 + 0.4 + 0.5 = 1.5:
    joint cylinders 0.045 x 0.12 scale, sliders 0.8 x 1.5 of that, links 0.02 scale, the tool
    sphere 0.03 scale. Segments follow M_i: Rz(offset) Tz(d) Tx(a) Rx(alpha)."""
    T_tool = np.eye(4)
    T_tool[:3, 3] = (0.3, 0.4, 0.0)
    rows = [
        {"a": 0.3, "alpha": math.pi / 2, "d": 0.2, "offset": math.pi / 2},
        {"a": 0.1, "d": 7.0, "theta": 0.0, "joint_type": "prismatic", "offset": 0.5},
        {"a": 0.0, "d": -0.4},
    ]
    root = _tree(_urdf_of(DHTable.from_rows(rows, "standard", T_tool=T_tool)))
    link1, link2, link3 = (_visuals(root, f"link{i}") for i in (1, 2, 3))
    assert link1[0][:3] == (
        "joint",
        "cylinder",
        {"radius": repr(0.045 * 1.5), "length": repr(0.12 * 1.5)},
    )
    assert link2[0][:3] == (
        "slider",
        "cylinder",
        {"radius": repr(0.045 * 1.5 * 0.8), "length": repr(0.12 * 1.5 * 1.5)},
    )
    for _, shape, attrs, _ in link1[1:] + link2[1:] + link3[1:]:
        assert (shape, attrs["radius"]) == ("cylinder", repr(0.02 * 1.5))
    _check_segments(link1, [(0, 0, 0), (0, 0, 0.2), (0, 0.3, 0.2)], ["segment0", "segment1"])
    _check_segments(link2, [(0, 0, 0), (0, 0, 0.5), (0.1, 0, 0.5)], ["segment0", "segment1"])
    _check_segments(link3, [(0, 0, 0), (0, 0, -0.4)], ["segment0"])  # along -z
    assert _visuals(root, "tool") == [("tool", "sphere", {"radius": repr(0.03 * 1.5)}, None)]


def test_dh_to_urdf_geometry_modified() -> None:
    """Modified DH: link i's segments go to the next joint's frame, Rx(alpha_i) Tx(a_i) Rz Tz(d),
    stopping before a prismatic joint's variable part; the last link's to the tool."""
    T_tool = np.eye(4)
    T_tool[:3, 3] = (0.0, 0.0, 0.25)
    rows = [
        {"a": 0.0, "d": 0.5},
        {"a": 0.3, "alpha": -math.pi / 2, "d": 0.1},
        {"a": 0.2, "theta": 0.3, "joint_type": "prismatic", "offset": 0.4},
    ]
    root = _tree(_urdf_of(DHTable.from_rows(rows, "modified", T_tool=T_tool)))
    scale = 0.0 + 0.3 + 0.2 + 0.5 + 0.1 + 0.25
    link1, link2, link3 = (_visuals(root, f"link{i}") for i in (1, 2, 3))
    assert link1[0][2] == {"radius": repr(0.045 * scale), "length": repr(0.12 * scale)}
    # to joint 2's frame: Tx(0.3) Rx(-pi/2) Tz(0.1): (0.3, 0, 0) then 0.1 along -y... of
    # Rx(-pi/2) z = (0, 1, 0)
    _check_segments(link1, [(0, 0, 0), (0.3, 0, 0), (0.3, 0.1, 0)], ["segment0", "segment1"])
    # to joint 3 (prismatic): Rx(0) Tx(0.2) Rz(0.3), not its Tz(offset)
    _check_segments(link2, [(0, 0, 0), (0.2, 0, 0)], ["segment0"])
    _check_segments(link3, [(0, 0, 0), (0, 0, 0.25)], ["segment0"])


def test_dh_to_urdf_geometry_degenerate() -> None:
    """No length at all: scale 1 (also at a reach of exactly 1e-6); a segment shorter than 1e-9
    is dropped, the next keeps its index."""
    tiny = _tree(_urdf_of(DHTable.from_rows([{"a": 1e-6}], "standard")))
    assert _visuals(tiny, "link1")[0][2] == {"radius": "0.045", "length": "0.12"}
    zero = _tree(_urdf_of(DHTable.from_rows([{"a": 0.0}], "standard")))
    assert [v[0] for v in _visuals(zero, "link1")] == ["joint"]
    assert _visuals(zero, "tool")[0][2] == {"radius": "0.03"}
    small = _tree(_urdf_of(DHTable.from_rows([{"a": 2e-6}], "standard")))
    assert _visuals(small, "link1")[0][2]["radius"] == repr(0.045 * 2e-6)
    short = _tree(_urdf_of(DHTable.from_rows([{"a": 0.3, "d": 5e-10}], "standard")))
    link1 = _visuals(short, "link1")
    _check_segments(link1, [(0, 0, 5e-10), (0.3, 0, 5e-10)], ["segment1"])


def test_dh_to_urdf_inertials() -> None:
    """Link i's mass properties, given in DH frame i, land where the DH product puts them; a
    link with zero mass and zero inertia gets no <inertial>, zero mass with an inertia does."""
    from pinmodel.inertia import MassProperties

    rows = [
        {
            "a": 0.3,
            "alpha": 0.5,
            "d": 0.2,
            "offset": 0.1,
            "inertial": MassProperties(2.0, [0.1, -0.05, 0.02], np.diag([0.01, 0.02, 0.025])),
        },
        {
            "a": 0.2,
            "joint_type": "prismatic",
            "theta": 0.4,
            "offset": 0.3,
            "inertial": MassProperties(1.5, [0.0, 0.1, 0.0], np.diag([0.03, 0.02, 0.04])),
        },
        {"a": 0.1, "inertial": MassProperties(0.0, [0.1, 0.0, 0.0], np.zeros((3, 3)))},
        {"a": 0.1, "inertial": MassProperties(0.0, [0.0, 0.0, 0.0], np.diag([0.1, 0.1, 0.1]))},
    ]
    for convention in ("standard", "modified"):
        table = DHTable.from_rows(rows, convention)
        text = _urdf_of(table)
        root = _tree(text)
        assert [root.find(f"link[@name='link{i}']/inertial") is None for i in (1, 2, 3, 4)] == [
            False,
            False,
            True,
            False,
        ]
        model = pin.buildModelFromXML(text)
        data = model.createData()
        q = np.array([0.7, -0.2, 0.4, 1.1])
        pin.forwardKinematics(model, data, q)
        A = _dh_standard_by_hand if convention == "standard" else _dh_modified_by_hand
        T = np.eye(4)
        for i, row in enumerate(rows, start=1):
            qi = q[i - 1] + row.get("offset", 0.0)
            if row.get("joint_type") == "prismatic":
                T = T @ A(row["a"], row.get("alpha", 0.0), qi, row["theta"])
            else:
                T = T @ A(row["a"], row.get("alpha", 0.0), row.get("d", 0.0), qi)
            body, oMi = model.inertias[i], data.oMi[i]
            props = row["inertial"]
            assert body.mass == props.mass
            com = T[:3, :3] @ props.com + T[:3, 3]
            if props.mass > 0.0:
                np.testing.assert_allclose(oMi.act(body.lever), com, rtol=0, atol=1e-14)
            I_world = oMi.rotation @ body.inertia @ oMi.rotation.T
            I_dh = T[:3, :3] @ props.inertia @ T[:3, :3].T
            np.testing.assert_allclose(I_world, I_dh, rtol=0, atol=1e-14)


# --- validate: documents, trees, more boundaries -----------------------------------------------


def test_urdf_document_name_and_refusals() -> None:
    from pinmodel.urdf.validate import UrdfDocument, urdf_document

    doc = urdf_document("\ufeff" + ARM)
    assert (doc.text, doc.name, doc.path) == (ARM, "<urdf text>", None)
    assert validate_urdf(doc).name == "arm"
    assert validate_urdf(UrdfDocument(ARM, "given.urdf")).name == "arm"
    cases = [
        ("", "empty file"),
        ("\n \t", "empty (whitespace only)"),
        ("<r\0/>", "binary data (a NUL character at offset 2), not URDF text"),
    ]
    for text, message in cases:
        with pytest.raises(URDFError) as info:
            urdf_document(text)
        assert str(info.value) == f"<urdf text>: {message}"
        with pytest.raises(URDFError) as info:
            urdf_document(text, "t.urdf")
        assert str(info.value) == f"t.urdf: {message}"
        with pytest.raises(URDFError) as info:
            validate_urdf_string(text, name="s.urdf")
        assert str(info.value) == f"s.urdf: {message}"


def test_validate_two_roots_exactly() -> None:
    with pytest.raises(URDFError) as info:
        validate_urdf_string(_arm(('<link name="tool"/>', '<link name="tool"/><link name="cam"/>')))
    assert str(info.value) == (
        "<urdf text>: <robot>: more than one root link: 'base', 'cam' (expected one link that "
        "no joint moves; join the others with joints)"
    )


def test_validate_prismatic_limit_rules() -> None:
    prismatic = ('"shoulder" type="revolute"', '"shoulder" type="prismatic"')
    with pytest.raises(URDFError) as info:
        validate_urdf_string(
            _arm(prismatic, (_SHOULDER_LIMIT, '<limit lower="0" upper="1" velocity="2"/>'))
        )
    assert str(info.value) == (
        "<urdf text>: joint 'shoulder' <limit>: no effort attribute (URDF requires it)"
    )
    with pytest.raises(URDFError) as info:
        validate_urdf_string(
            _arm(
                prismatic, (_SHOULDER_LIMIT, '<limit lower="1" upper="0" effort="1" velocity="2"/>')
            )
        )
    assert str(info.value) == (
        "<urdf text>: joint 'shoulder' <limit>: lower 1.0 > upper 0.0 (expected lower <= upper)"
    )
    # a continuous joint's limit needs neither effort nor velocity, and may be reversed
    loose = _arm((_ELBOW_AXIS, '<axis xyz="0 1 0"/><limit lower="2" upper="1"/></joint>'))
    assert validate_urdf_string(loose).joint_types == ("revolute", "continuous")


def test_validate_subnormal_differences_are_equal() -> None:
    """armature and gear_ratio^2 rotor_inertia, <dynamics friction> and the Coulomb mean, are
    compared with an absolute floor of 1e-300: 1e-310 equals 0."""
    motor = '<motor joint="shoulder" rotor_inertia="0" gear_ratio="1" armature="1e-310"/>'
    assert dict(validate_urdf_string(_arm((_MOTOR, motor))).armature) == {"shoulder": 1e-310}
    text = _arm(
        ('<dynamics damping="0.1" friction="0.05"/>', '<dynamics friction="1e-310"/>'),
        (
            _EXT_END,
            '<friction joint="shoulder" coulomb_positive="0" coulomb_negative="0"/>' + _EXT_END,
        ),
    )
    assert dict(validate_urdf_string(text).coulomb) == {"shoulder": (0.0, 0.0)}


def _tree_urdf(joints: list[tuple[str, str, str, str]]) -> str:
    links = {p for _, _, p, _ in joints} | {c for _, _, _, c in joints}
    parts = [f'<link name="{link}">{_MASSIVE}</link>' for link in sorted(links)]
    for name, kind, parent, child in joints:
        parts.append(_joint(name, kind, parent, child, _LIM if kind != "fixed" else ""))
    return '<robot name="t">' + "".join(parts) + "</robot>"


def test_validate_serial_and_tree_order() -> None:
    through_fixed = _tree_urdf(
        [("j1", "revolute", "a", "b"), ("f", "fixed", "b", "c"), ("j2", "revolute", "c", "d")]
    )
    summary = validate_urdf_string(through_fixed)
    assert (summary.joint_names, summary.is_serial, summary.root_link) == (("j1", "j2"), True, "a")
    branched = _tree_urdf(
        [
            ("j1", "revolute", "a", "b"),
            ("j2", "prismatic", "b", "c"),
            ("j3", "continuous", "b", "d"),
            ("j4", "revolute", "c", "e"),
        ]
    )
    summary = validate_urdf_string(branched)
    assert summary.joint_names == ("j1", "j2", "j4", "j3")  # depth first, document order
    assert summary.joint_types == ("revolute", "prismatic", "revolute", "continuous")
    assert summary.is_serial is False
    assert summary.total_mass == 5.0
    two_from_root = _tree_urdf([("j1", "revolute", "a", "b"), ("j2", "revolute", "a", "c")])
    assert validate_urdf_string(two_from_root).is_serial is False
    fixed_only = _tree_urdf([("f", "fixed", "a", "b")])
    summary = validate_urdf_string(fixed_only)
    assert (summary.joint_names, summary.is_serial, summary.n) == ((), True, 0)


def test_rpy_at_the_gimbal_threshold() -> None:
    """cos(pitch) exactly 1e-12 is treated as gimbal lock: roll 0, the rotation about x folded
    into yaw."""
    from pinmodel.urdf.writer import matrix_to_urdf_rpy

    c, s = math.cos(0.3), math.sin(0.3)
    e = 1e-12
    R = np.array([[e, s, c], [0.0, c, -s], [-1.0, e * s, e * c]])
    roll, pitch, yaw = matrix_to_urdf_rpy(R)
    assert roll == 0.0
    assert yaw == pytest.approx(-0.3, abs=1e-15)
    assert pitch == pytest.approx(math.pi / 2, abs=1e-11)


def test_writer_refuses_an_unknown_geometry() -> None:
    from pinmodel.errors import PinmodelError
    from pinmodel.urdf import ir, urdf_to_string

    robot = ir.Robot("r", (ir.Link("a", None, (ir.Visual("disc"),)),), ())  # type: ignore[arg-type]
    with pytest.raises(PinmodelError) as info:
        urdf_to_string(robot)
    assert str(info.value) == "unknown geometry 'disc'"


# --- ir: the intermediate representation refuses what it cannot write --------------------------


def test_ir_poses_are_frozen_float_arrays() -> None:
    from pinmodel.urdf import ir

    rows = [[1, 0, 0, 2], [0, 1, 0, 3], [0, 0, 1, 4], [0, 0, 0, 1]]
    inertia = [[1, 0, 0], [0, 2, 0], [0, 0, 3]]
    poses = [
        ir.Visual(ir.Sphere(1.0), rows).origin,
        ir.Inertial(1.0, rows, inertia).origin,
        ir.Inertial(1.0, rows, inertia).inertia,
        ir.Joint("j", "fixed", "a", "b", rows).origin,
    ]
    for pose in poses:
        assert isinstance(pose, np.ndarray)
        assert pose.dtype == np.float64
        assert pose.flags.writeable is False
    np.testing.assert_array_equal(poses[0], rows)
    np.testing.assert_array_equal(poses[2], inertia)
    identity = ir.Visual(ir.Sphere(1.0), None).origin  # type: ignore[arg-type]
    np.testing.assert_array_equal(identity, np.eye(4))
    assert identity.flags.writeable is False
    np.testing.assert_array_equal(ir.Joint("j", "fixed", "a", "b").origin, np.eye(4))


def test_ir_refusals() -> None:
    from pinmodel.urdf import ir

    bad_pose = np.eye(4)
    bad_pose[0, 3] = math.nan
    limit = ir.Limit(-1.0, 1.0, 1.0, 1.0)
    cases = [
        (
            lambda: ir.Visual(ir.Sphere(1.0), np.eye(3)),
            "a URDF origin must be a finite 4x4 homogeneous transform",
        ),
        (
            lambda: ir.Joint("j", "fixed", "a", "b", bad_pose),
            "a URDF origin must be a finite 4x4 homogeneous transform",
        ),
        (lambda: ir.Inertial(1.0, np.eye(4), np.eye(4)), "an inertial's inertia must be 3x3"),
        (
            lambda: ir.Joint("j", "ball", "a", "b"),
            "joint 'j': type must be one of ('revolute', 'prismatic', 'fixed', 'continuous')",
        ),
        (lambda: ir.Joint("j", "revolute", "a", "b"), "joint 'j': a revolute joint needs limits"),
        (lambda: ir.Joint("k", "prismatic", "a", "b"), "joint 'k': a prismatic joint needs limits"),
        (
            lambda: ir.Joint("j", "continuous", "a", "b", axis=(0.0, 0.0, 0.0)),
            "joint 'j': zero axis",
        ),
        (
            lambda: ir.Joint("j", "revolute", "a", "b", axis=(0.0, 0.0, 0.0), limit=limit),
            "joint 'j': zero axis",
        ),
        (
            lambda: ir.Robot("r", (ir.Link("a"), ir.Link("a")), ()),
            "robot 'r': duplicated link names",
        ),
        (
            lambda: ir.Robot("r", (ir.Link("a"),), (ir.Joint("j", "fixed", "a", "z"),)),
            "joint 'j': no link named 'z'",
        ),
        (
            lambda: ir.Robot("r", (ir.Link("a"),), (ir.Joint("j", "fixed", "y", "a"),)),
            "joint 'j': no link named 'y'",
        ),
        (
            lambda: ir.Robot(
                "r",
                (ir.Link("a"), ir.Link("b"), ir.Link("c")),
                (ir.Joint("j", "fixed", "a", "c"), ir.Joint("k", "fixed", "b", "c")),
            ),
            "link 'c' has two parent joints",
        ),
        (
            lambda: ir.Robot("r", (ir.Link("b"), ir.Link("a")), ()),
            "robot 'r': expected one root link, found ['a', 'b']",
        ),
        (
            lambda: ir.Robot(
                "r",
                (ir.Link("a"), ir.Link("b")),
                (ir.Joint("j", "fixed", "a", "b"), ir.Joint("k", "fixed", "b", "a")),
            ),
            "robot 'r': expected one root link, found []",
        ),
    ]
    for make, message in cases:
        with pytest.raises(ModelError) as info:
            make()
        assert str(info.value) == message
    # accepted: a fixed joint's axis is not used; joints with limits; one root
    assert ir.Joint("f", "fixed", "a", "b", axis=(0.0, 0.0, 0.0)).type == "fixed"
    assert ir.Joint("c", "continuous", "a", "b").limit is None
    assert ir.Joint("p", "prismatic", "a", "b", limit=limit).limit == limit
    robot = ir.Robot("r", (ir.Link("a"), ir.Link("b")), (ir.Joint("j", "fixed", "a", "b"),))
    assert robot.materials == ()
    assert robot.extension is None


def test_ir_defaults() -> None:
    from pinmodel.urdf import ir

    assert ir.Mesh("m.stl").scale == (1.0, 1.0, 1.0)
    visual = ir.Visual(ir.Box((1.0, 2.0, 3.0)))
    assert (visual.material, visual.name) == (None, None)
    assert ir.Dynamics() == ir.Dynamics(0.0, 0.0)
    joint = ir.Joint("c", "continuous", "a", "b")
    assert (joint.axis, joint.limit, joint.dynamics) == ((0.0, 0.0, 1.0), None, None)
    assert (ir.Link("a").inertial, ir.Link("a").visuals) == (None, ())
    ext = ir.PinmodelExtension()
    assert (ext.gravity, ext.ee, ext.motors, ext.coulomb, ext.dh_convention, ext.source) == (
        (0.0, 0.0, -9.81),
        None,
        (),
        (),
        None,
        "",
    )
    assert ir.MotorData("j", 0.25, -4.0).armature == 4.0


def test_dh_to_urdf_oblique_segments_point_along_the_segment() -> None:
    """A segment in a generic direction: the cylinder's axis (its origin's z) is the unit vector
    from one point to the next, its length their distance."""
    for tip in [(0.1, 0.2, 0.2), (-0.3, 0.1, -0.05), (0.0, -0.2, -0.1), (1e-12, 0.0, 1.0)]:
        T_tool = np.eye(4)
        T_tool[:3, 3] = tip
        table = DHTable.from_rows([{"a": 0.0}], "modified", T_tool=T_tool)
        [(name, _, attrs, ends)] = _visuals(_tree(_urdf_of(table)), "link1")[1:]
        assert name == "segment0"
        assert float(attrs["length"]) == pytest.approx(math.dist((0, 0, 0), tip), rel=1e-15)
        np.testing.assert_allclose(ends[0], (0.0, 0.0, 0.0), rtol=0, atol=1e-15)
        np.testing.assert_allclose(ends[1], tip, rtol=0, atol=1e-15)
    # the 1e-12 tilt is written, not rounded to the z axis
    origin = _tree(_urdf_of(table)).find("link[@name='link1']/visual[@name='segment0']/origin")
    roll, pitch, yaw = (float(x) for x in origin.get("rpy").split())
    assert (roll, yaw) == (0.0, 0.0)
    assert pitch == pytest.approx(1e-12, rel=1e-6)
    standard = DHTable.from_rows([{"a": 0.3, "d": 0.2, "offset": 0.5}], "standard")
    link1 = _visuals(_tree(_urdf_of(standard)), "link1")
    c, s = math.cos(0.5), math.sin(0.5)
    _check_segments(
        link1, [(0, 0, 0), (0, 0, 0.2), (0.3 * c, 0.3 * s, 0.2)], ["segment0", "segment1"]
    )


def test_dh_to_urdf_segment_length_thresholds() -> None:
    """A point 1e-12 from the previous one is the same point; a segment of exactly 1e-9 is
    kept."""
    same = _tree(_urdf_of(DHTable.from_rows([{"a": 0.3, "d": 1e-12}], "standard")))
    _check_segments(_visuals(same, "link1"), [(0, 0, 0), (0.3, 0, 1e-12)], ["segment0"])
    kept = _tree(_urdf_of(DHTable.from_rows([{"a": 0.3, "d": 1e-9}], "standard")))
    _check_segments(
        _visuals(kept, "link1"), [(0, 0, 0), (0, 0, 1e-9), (0.3, 0, 1e-9)], ["segment0", "segment1"]
    )


def test_dh_to_urdf_point_mass_keeps_its_inertial() -> None:
    from pinmodel.inertia import MassProperties

    rows = [{"a": 0.3, "inertial": MassProperties(0.5, [0.1, 0.0, 0.0], np.zeros((3, 3)))}]
    model = pin.buildModelFromXML(_urdf_of(DHTable.from_rows(rows, "standard")))
    assert model.inertias[1].mass == 0.5
    np.testing.assert_allclose(model.inertias[1].lever, [0.4, 0.0, 0.0], rtol=0, atol=1e-15)
