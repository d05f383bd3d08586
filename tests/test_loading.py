"""One way in: every command reads a robot through the same resolver and validated loader
(`info` included), a path is never a document, names mean the same everywhere, and every
quantity has its documented shape on 1-, 2- and 7-joint robots."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from pinmodel.cli import main
from pinmodel.robot import Robot

DATA = Path(__file__).resolve().parent / "data"
BAD_URDF = sorted((DATA / "bad_urdf").glob("*.urdf"))
_EXPECT = re.compile(r"<!-- expect: (.+?) -->")


def _one_error_line(capsys: pytest.CaptureFixture[str], command: str) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"pinmodel {command}: error: "), err
    return err.removeprefix(f"pinmodel {command}: error: ").strip()


@pytest.mark.parametrize("path", BAD_URDF, ids=[p.stem for p in BAD_URDF])
def test_info_refuses_what_check_refuses(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    expected = _EXPECT.search(path.read_text(encoding="utf-8", errors="replace"))
    assert main(["info", str(path)]) == 2
    info_message = _one_error_line(capsys, "info")
    if expected:
        assert expected.group(1) in info_message
    assert main(["check", str(path), "--samples", "2"]) == 2
    assert _one_error_line(capsys, "check") == info_message


def test_info_prints_the_loaded_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # a URDF written by dh2urdf: its masses and joint order, read independently of pinmodel
    urdf = tmp_path / "puma.urdf"
    assert main(["dh2urdf", "puma560", "-o", str(urdf)]) == 0
    capsys.readouterr()
    assert main(["info", str(urdf)]) == 0
    out = capsys.readouterr().out
    root = ET.parse(urdf).getroot()
    masses = [float(m.get("value", "0")) for m in root.iter("mass")]
    total = float(re.search(r"^  total\s+(\S+)", out, re.M).group(1))  # type: ignore[union-attr]
    assert total == pytest.approx(sum(masses), rel=1e-3)
    names = list(pin.buildModelFromUrdf(str(urdf)).names)[1:]
    listed = re.findall(r"^\s+\d+\s+(\S+)\s+(?:revolute|prismatic|continuous)", out, re.M)
    assert listed == names
    assert "end-eff." in out


NAME_FORMS = [
    "puma560",  # a library DH table
    str(Path(__file__).resolve().parents[1] / "robots" / "two_link_planar.toml"),  # a DH file
    "example:ur5",  # an example-robot-data arm
    "ur10",  # its short name, when no DH table has it
    "example:so100",  # a tree: its jaw is held for check
    "clavel_delta",  # a library Delta
    str(Path(__file__).resolve().parents[1] / "robots" / "clavel_delta.toml"),  # a Delta file
]


@pytest.mark.parametrize("name", NAME_FORMS, ids=lambda n: Path(n).name)
def test_every_command_reads_every_name_form(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["info", name]) == 0, capsys.readouterr().err
    assert main(["check", name, "--samples", "3"]) == 0, capsys.readouterr().err
    out = tmp_path / "run.npz"
    argv = ["simulate", name, "--duration", "0.01", "--controller", "none", "-o", str(out)]
    assert main(argv) == 0, capsys.readouterr().err
    assert out.exists()


def test_a_tree_is_checked_along_its_chain(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # a planar arm with a branch (a second finger) off the base-to-tool path
    def link(name: str, mass: float = 0.5) -> str:
        return (
            f'<link name="{name}"><inertial><origin xyz="0.1 0 0"/><mass value="{mass}"/>'
            '<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>'
            "</inertial></link>"
        )

    def joint(name: str, parent: str, child: str, x: float) -> str:
        return (
            f'<joint name="{name}" type="revolute"><origin xyz="{x} 0 0"/><parent link="{parent}"/>'
            f'<child link="{child}"/><axis xyz="0 0 1"/>'
            '<limit lower="-2" upper="2" effort="10" velocity="3"/></joint>'
        )

    text = (
        '<robot name="branchy"><link name="base"/>'
        + link("l1") + link("l2") + link("finger", 0.1)
        + joint("j1", "base", "l1", 0.0) + joint("j2", "l1", "l2", 0.3)
        + joint("finger_joint", "l1", "finger", 0.3)
        + '<pinmodel><end_effector frame="l2"/></pinmodel></robot>'
    )  # fmt: skip
    path = tmp_path / "branchy.urdf"
    path.write_text(text, encoding="utf-8")
    assert main(["check", str(path), "--samples", "5"]) == 0
    out = capsys.readouterr().out
    assert "held and left out: finger_joint = 0" in out
    assert "all quantities within tolerance" in out


def test_a_link_and_a_joint_of_one_name_mean_the_link() -> None:
    # so100: the link "gripper" ends the arm, the jaw's joint is also "gripper"
    robot = Robot.load("example:so100")
    assert robot.n == 5
    assert "gripper" not in robot.joint_names
    q = np.array([0.1, 1.0, -0.8, 0.3, 0.2])
    J = robot.J(q)
    h = 1e-6
    fd = np.column_stack(
        [(robot.fk(q + h * e)[:3, 3] - robot.fk(q - h * e)[:3, 3]) / (2 * h) for e in np.eye(5)]
    )
    assert_close(J[:3], fd, 1e-8, what="J_P against central differences of fk")


# -- shapes on n = 1, 2, 7 ------------------------------------------------------------------
ONE_LINK = """
[robot]
name = "one_link"
convention = "standard"
gravity = [0.0, -9.81, 0.0]

[[link]]
type = "revolute"
a = 0.4
alpha = 0.0
d = 0.0
limits = { lower = -3.0, upper = 3.0 }

[link.inertial]
mass = 2.0
com = [-0.15, 0.0, 0.0]
inertia_about = "com"
inertia = { xx = 0.01, yy = 0.02, zz = 0.03 }
"""
ONE_LINK_KINEMATIC = ONE_LINK[: ONE_LINK.index("[link.inertial]")]


@pytest.fixture(scope="module")
def one_link(tmp_path_factory: pytest.TempPathFactory) -> Robot:
    path = tmp_path_factory.mktemp("one") / "one.toml"
    path.write_text(ONE_LINK, encoding="utf-8")
    return Robot.from_dh(str(path))


def test_one_link_by_hand(one_link: Robot) -> None:
    q = 0.7
    a, m, lc = 0.4, 2.0, 0.4 - 0.15  # the centre of mass is 0.25 m from the axis
    c, s = math.cos(q), math.sin(q)
    assert_close(one_link.J(np.array([q])), [[-a * s], [a * c], [0], [0], [0], [1]], 1e-14)
    assert_close(one_link.B(np.array([q])), [[0.03 + m * lc * lc]], 1e-12, what="B = I_zz + m l^2")
    assert_close(one_link.g(np.array([q])), [m * 9.81 * lc * c], 1e-12, what="g = m g0 l c")


@pytest.mark.parametrize("name", ["one", "two_link_planar", "panda"])
def test_every_quantity_has_its_shape(name: str, one_link: Robot) -> None:
    robot = one_link if name == "one" else Robot.from_dh(name)
    n = robot.n
    rng = np.random.default_rng(0)
    q, qd, h = robot.random_q(1, rng)[0], rng.normal(size=n), rng.normal(size=6)
    Q, QD, H = robot.random_q(4, rng), rng.normal(size=(4, n)), rng.normal(size=(4, 6))
    for value, shape in (
        (robot.J(q), (6, n)), (robot.J(list(q)), (6, n)), (robot.J(q, local=True), (6, n)),
        (robot.J(Q), (4, 6, n)), (robot.J_A(q, "rpy"), (6, n)), (robot.J_A(Q, "rpy"), (4, 6, n)),
        (robot.J_dot(q, qd), (6, n)), (robot.J_dot(Q, QD), (4, 6, n)),
        (robot.joint_torques(q, h), (n,)), (robot.joint_torques(Q, H), (4, n)),
        (robot.ee_velocity(q, qd), (6,)), (robot.ee_velocity(Q, QD), (4, 6)),
        (robot.wrench_from_torques(q, qd), (6,)), (robot.B(q), (n, n)), (robot.g(q), (n,)),
        (robot.C(q, qd), (n, n)), (robot.inverse_dynamics(q, qd, qd), (n,)),
        (robot.inverse_dynamics(Q, QD, QD), (4, n)),
    ):  # fmt: skip
        assert np.shape(value) == shape, (name, shape, np.shape(value))
    # statics by virtual work: tau . qd = h . (J qd), whatever n
    assert np.dot(robot.joint_torques(q, h), qd) == pytest.approx(np.dot(h, robot.J(q) @ qd))


def test_check_on_one_link(
    one_link: Robot, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "one.toml"
    path.write_text(ONE_LINK, encoding="utf-8")
    assert main(["check", str(path), "--samples", "20"]) == 0, capsys.readouterr().err
    kinematic = tmp_path / "one_kin.toml"
    kinematic.write_text(ONE_LINK_KINEMATIC, encoding="utf-8")
    assert main(["check", str(kinematic), "--samples", "20"]) == 0, capsys.readouterr().err


# -- the same rules for every kind of file ------------------------------------------------------
@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "empty file"),
        (b" \n\t", "empty (whitespace only)"),
        (b"ab\0cd", "binary data"),
        (b"\xff\xfe[robot]", "not UTF-8"),
    ],
)
@pytest.mark.parametrize("suffix", [".urdf", ".toml"])
def test_unreadable_files_get_one_line(
    content: bytes, message: str, suffix: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / f"robot{suffix}"
    path.write_bytes(content)
    for command in ("info", "check"):
        assert main([command, str(path)]) == 2
        line = _one_error_line(capsys, command)
        assert line.startswith(f"{path}: "), line
        assert message in line, line


def test_a_bom_is_accepted_in_every_format(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    root = Path(__file__).resolve().parents[1] / "robots"
    for source in ("two_link_planar.toml", "clavel_delta.toml"):
        path = tmp_path / source
        path.write_bytes(b"\xef\xbb\xbf" + (root / source).read_bytes())
        assert main(["info", str(path)]) == 0, capsys.readouterr().err
    capsys.readouterr()
