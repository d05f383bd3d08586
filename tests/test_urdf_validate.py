"""URDF validation before Pinocchio: a corpus of bad files, what Pinocchio does with them, and
the valid robots of the library and of example-robot-data."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

from pinmodel.dh import load_dh
from pinmodel.errors import InputError, URDFError
from pinmodel.library import dh_names, example_robot
from pinmodel.robot import Robot
from pinmodel.urdf import dh_to_urdf, urdf_to_string
from pinmodel.urdf.validate import (
    DEFAULT_GRAVITY,
    read_urdf,
    urdf_document,
    validate_urdf,
    validate_urdf_string,
)

BAD_DIR = Path(__file__).resolve().parent / "data" / "bad_urdf"
BAD_FILES = sorted(BAD_DIR.glob("*.urdf"))
_EXPECT = re.compile(r"<!-- expect: (.+?) -->")

# The corpus files are this robot with one mistake each.
GOOD_URDF = """<robot name="arm">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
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


def _expected(path: Path) -> str:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    match = _EXPECT.fullmatch(first.strip())
    assert match, f"{path.name}: first line must be <!-- expect: ... -->, got {first!r}"
    return match.group(1)


# --- the bad corpus --------------------------------------------------------------------------


def test_corpus_is_there() -> None:
    assert len(BAD_FILES) >= 60, f"expected the bad-URDF corpus in {BAD_DIR}"


@pytest.mark.parametrize("path", BAD_FILES, ids=[p.stem for p in BAD_FILES])
def test_bad_urdf_refused(path: Path) -> None:
    expected = _expected(path)
    with pytest.raises(URDFError) as info:
        validate_urdf(path)
    message = str(info.value)
    assert message.startswith(f"{path}: "), message
    assert expected in message, f"expected {expected!r} in {message!r}"
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("path", BAD_FILES[:5], ids=[p.stem for p in BAD_FILES[:5]])
def test_bad_text_named_in_message(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    with pytest.raises(URDFError, match=r"^my\.urdf: "):
        validate_urdf_string(text, name="my.urdf")
    with pytest.raises(URDFError, match=r"^<urdf text>: "):
        validate_urdf_string(text)


# A crash-proof probe: the child prints a "start" line before each load and a result line after
# it, so that when Pinocchio kills the process the parent knows which file did it, records the
# signal and runs a new child on the remaining files.
_PROBE = r"""
import json, sys
import numpy as np
import pinocchio as pin
for path in sys.argv[1:]:
    print(json.dumps({"start": path}), flush=True)
    try:
        model = pin.buildModelFromUrdf(path)
    except Exception as exc:
        result = {"status": "raised", "error": f"{type(exc).__name__}: {exc}"[:200]}
    else:
        result = {
            "status": "loaded",
            "nv": model.nv,
            "masses": [float(I.mass) for I in model.inertias[1:]],
            "min_moment": min(
                (float(np.linalg.eigvalsh(I.inertia)[0]) for I in model.inertias[1:]),
                default=0.0,
            ),
        }
    print(json.dumps({"path": path, **result}), flush=True)
"""


@pytest.fixture(scope="module")
def pinocchio_outcomes() -> dict[str, dict[str, Any]]:
    """What Pinocchio does with each bad file: loaded (silently), raised, or crashed."""
    outcomes: dict[str, dict[str, Any]] = {}
    remaining = [str(p) for p in BAD_FILES]
    while remaining:
        run = subprocess.run(
            [sys.executable, "-c", _PROBE, *remaining],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        started = None
        for line in run.stdout.splitlines():
            record = json.loads(line)
            if "start" in record:
                started = record["start"]
            else:
                outcomes[Path(record.pop("path")).name] = record
                started = None
        if run.returncode != 0:
            assert started is not None, f"probe failed outside a load: {run.stderr[-2000:]}"
            outcomes[Path(started).name] = {"status": "crashed", "returncode": run.returncode}
        done = {str(BAD_DIR / name) for name in outcomes}
        remaining = [p for p in remaining if p not in done]
    return outcomes


def test_pinocchio_outcomes_recorded(pinocchio_outcomes: dict[str, dict[str, Any]]) -> None:
    """Every bad file was probed; the table is printed for ``pytest -s``."""
    assert set(pinocchio_outcomes) == {p.name for p in BAD_FILES}
    for name, outcome in sorted(pinocchio_outcomes.items()):
        print(f"{name:34s} {outcome['status']:8s} {outcome.get('error', '')[:70]}")


def test_pinocchio_stores_negative_mass_silently(
    pinocchio_outcomes: dict[str, dict[str, Any]],
) -> None:
    """Why the guard matters: Pinocchio loads a -0.5 kg link (link 2 of the file) as is."""
    outcome = pinocchio_outcomes["negative_mass.urdf"]
    assert outcome["status"] == "loaded", outcome
    assert outcome["masses"][1] == -0.5


def test_pinocchio_stores_non_psd_inertia_silently(
    pinocchio_outcomes: dict[str, dict[str, Any]],
) -> None:
    """Why the guard matters: Pinocchio loads an inertia with principal moment -0.001 kg m^2."""
    for name in ("inertia_not_psd.urdf", "inertia_triangle.urdf"):
        assert pinocchio_outcomes[name]["status"] == "loaded", pinocchio_outcomes[name]
    assert pinocchio_outcomes["inertia_not_psd.urdf"]["min_moment"] == pytest.approx(-0.001)


# --- valid inputs ----------------------------------------------------------------------------


def test_good_urdf_summary() -> None:
    summary = validate_urdf_string(GOOD_URDF)
    assert summary.name == "arm"
    assert summary.root_link == "base"
    assert summary.joint_names == ("shoulder", "elbow")
    assert summary.joint_types == ("revolute", "continuous")
    assert summary.links == ("base", "l1", "l2", "tool")
    assert summary.gravity == (0.0, -9.81, 0.0)
    assert summary.ee == "tool"
    assert dict(summary.armature) == {"shoulder": 1.0}
    assert summary.is_serial
    assert summary.total_mass == 1.5
    model = pin.buildModelFromXML(GOOD_URDF)
    assert summary.n == model.nv == 2  # the continuous joint: nq 2, nv 1


def test_path_str_and_path_object(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(GOOD_URDF, encoding="utf-8")
    expected = validate_urdf_string("  \n" + GOOD_URDF)
    assert validate_urdf(str(path)) == validate_urdf(path) == expected
    assert validate_urdf(read_urdf(path)) == expected


# A path and a document never share an argument: each file below is read as a file, and its
# content never as a path (the last rows are files whose content is a path).
FILE_CASES = [
    ("bom.urdf", "\ufeff" + GOOD_URDF, None),
    ("leading.urdf", "hello\n" + GOOD_URDF, "not well-formed XML"),
    ("empty.urdf", "", "empty file"),
    ("blank.urdf", "  \n\t\n", "empty (whitespace only)"),
    ("nul.urdf", "ab\0cd", "binary data (a NUL byte at offset 2)"),
    ("long.urdf", "x" * 5000, "not well-formed XML"),
    ("pointer.urdf", "{good}", "not well-formed XML"),
    ("dir_pointer.urdf", "/tmp", "not well-formed XML"),
]


@pytest.mark.parametrize(("file", "content", "message"), FILE_CASES, ids=[c[0] for c in FILE_CASES])
def test_a_file_is_read_as_a_file(tmp_path: Path, file: str, content: str, message: str) -> None:
    good = tmp_path / "good.urdf"
    good.write_text(GOOD_URDF, encoding="utf-8")
    path = tmp_path / file
    path.write_text(content.format(good=good) if "{good}" in content else content, "utf-8")
    if message is None:
        assert validate_urdf(path) == validate_urdf(good)
        np.testing.assert_array_equal(
            Robot.from_urdf(path).fk([0.3, 0.2]), Robot.from_urdf_string(GOOD_URDF).fk([0.3, 0.2])
        )
        return
    for load in (validate_urdf, Robot.from_urdf):
        with pytest.raises(URDFError) as info:
            load(path)
        text = str(info.value)
        assert text.startswith(f"{path}: "), text
        assert message in text, text
        assert "good.urdf" not in text  # never the file the content names


def test_file_errors(tmp_path: Path) -> None:
    with pytest.raises(URDFError, match=r"missing\.urdf: no such file"):
        read_urdf(tmp_path / "missing.urdf")
    latin1 = tmp_path / "latin1.urdf"
    latin1.write_bytes(GOOD_URDF.replace('name="arm"', 'name="bras\xe9"').encode("latin-1"))
    with pytest.raises(URDFError, match=r"latin1\.urdf: not UTF-8 text"):
        validate_urdf(latin1)
    with pytest.raises(URDFError, match="is a directory, not a URDF file"):
        read_urdf(tmp_path)
    # text where a path is expected, and the other way round: one clear line each
    with pytest.raises(InputError, match=r"URDF text where a file path is expected"):
        validate_urdf(GOOD_URDF)
    with pytest.raises(InputError, match=r"from_urdf_string"):
        Robot.from_urdf("\ufeff  " + GOOD_URDF)
    assert urdf_document("\ufeff" + GOOD_URDF).text == GOOD_URDF
    with pytest.raises(URDFError, match="<urdf text>: empty file"):
        urdf_document("")


def test_armature_rescues_a_massless_joint() -> None:
    text = (BAD_DIR / "massless_subtree.urdf").read_text(encoding="utf-8")
    with pytest.raises(URDFError, match="moves no mass"):
        validate_urdf_string(text)
    rescued = text.replace("</pinmodel>", '  <motor joint="elbow" armature="0.01"/>\n  </pinmodel>')
    assert dict(validate_urdf_string(rescued).armature) == {"shoulder": 1.0, "elbow": 0.01}
    zero = text.replace("</pinmodel>", '  <motor joint="elbow" armature="0"/>\n  </pinmodel>')
    with pytest.raises(URDFError, match="joint 'elbow' moves no mass"):
        validate_urdf_string(zero)


def test_kinematic_model_without_any_mass() -> None:
    """No mass anywhere: a kinematics-only model, accepted unless dynamics are required."""
    text = urdf_to_string(dh_to_urdf(load_dh("stanford")))
    summary = validate_urdf_string(text)
    assert summary.total_mass == 0.0
    with pytest.raises(URDFError, match="joint 'joint1' moves no mass"):
        validate_urdf_string(text, require_dynamics=True)


def _chain(n: int, *, reverse: bool = False) -> str:
    links = "".join(
        f'<link name="l{i}"><inertial><mass value="1"/>'
        f'<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
        for i in range(n + 1)
    )
    joints = [
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>'
        f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(1, n + 1)
    ]
    if reverse:
        joints.reverse()
    return f'<robot name="chain">{links}{"".join(joints)}</robot>'


def test_long_chain_is_iterative() -> None:
    """5,000 joints: no recursion limit, joints in tree order whatever the document order."""
    summary = validate_urdf_string(_chain(5000, reverse=True))
    assert summary.joint_names == tuple(f"j{i}" for i in range(1, 5001))
    assert summary.is_serial


def test_tree_order_matches_pinocchio_and_is_serial() -> None:
    """Two branches from the base: Pinocchio's depth-first order, not serial. A fixed-only
    branch does not break a chain."""
    text = _chain(3).replace(
        "</robot>",
        '<link name="b1"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>'
        '<link name="cam"/>'
        '<joint name="cam_mount" type="fixed"><parent link="l1"/><child link="cam"/></joint>'
        '<joint name="side" type="prismatic"><parent link="l0"/><child link="b1"/>'
        '<axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>'
        "</robot>",
    )
    summary = validate_urdf_string(text)
    model = pin.buildModelFromXML(text)
    assert list(summary.joint_names) == list(model.names)[1:]
    assert summary.joint_types == ("revolute",) * 3 + ("prismatic",)
    assert not summary.is_serial
    fixed_branch_only = text.replace('<joint name="side"', '<joint name="side_x"').replace(
        'type="prismatic"', 'type="fixed"'
    )
    assert validate_urdf_string(fixed_branch_only).is_serial


@pytest.mark.parametrize("name", dh_names())
def test_library_dh_tables_pass(name: str) -> None:
    table = load_dh(name)
    text = urdf_to_string(dh_to_urdf(table))
    summary = validate_urdf_string(text, name=f"{name}.urdf")
    model = pin.buildModelFromXML(text)
    assert summary.n == table.n == model.nv
    assert list(summary.joint_names) == list(model.names)[1:]
    assert summary.is_serial
    assert summary.ee == table.ee
    motors = {row.joint_name: row.motor.armature for row in table.rows if row.motor is not None}
    assert dict(summary.armature) == pytest.approx(motors)
    assert np.linalg.norm(summary.gravity) > 0.0


EXAMPLE_ARMS = ["ur5", "panda", "kinova", "xarm7", "z1"]


@pytest.mark.parametrize("name", EXAMPLE_ARMS)
def test_example_robot_data_arms_pass(name: str) -> None:
    path = example_robot(name)[0]
    summary = validate_urdf(path)
    model = pin.buildModelFromUrdf(str(path))
    assert summary.n == model.nv  # continuous joints (kinova) count 1 in nv, 2 in nq
    assert list(summary.joint_names) == list(model.names)[1:]
    assert summary.gravity == DEFAULT_GRAVITY
    assert summary.ee is None
    assert summary.total_mass > 0.0
    # The panda URDF has the two finger joints on the hand: a tree, not a chain.
    has_fingers = any("finger" in joint for joint in summary.joint_names)
    assert summary.is_serial == (not has_fingers)
    if name == "panda":
        assert has_fingers
    if name == "kinova":
        assert "continuous" in summary.joint_types
        assert model.nq > model.nv
