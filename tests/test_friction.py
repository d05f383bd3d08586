"""Asymmetric Coulomb friction: F_s+ for qd > 0, F_s- (a magnitude) for qd < 0, 0 at rest.

Through every layer that carries it: the DH file and its writer, DHTable's Friction, the URDF
extension (writer, validator, URDF -> DH), the facade (friction, inverse and forward dynamics,
n, the regressor), the NumPy reference and the simulator. The expected values are written out
by hand from the law, or come from the NumPy reference (which does not use the facade's code).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.dh import DHTable, dumps_dh, from_urdf, load_dh, loads_dh
from pinmodel.dh.table import Friction
from pinmodel.errors import DHFileError, ModelError, URDFError
from pinmodel.reference import ReferenceChain
from pinmodel.robot import Robot
from pinmodel.urdf import dh_to_urdf, urdf_to_string
from pinmodel.urdf.validate import validate_urdf_string

ROW = """
[robot]
name = "one"
convention = "standard"

[[link]]
type = "revolute"
a = 0.5
alpha = 0.0
d = 0.0
[link.inertial]
mass = 1.0
com = [-0.25, 0, 0]
inertia = {{ xx = 0.01, yy = 0.02, zz = 0.02 }}
[link.friction]
{friction}
"""


def _table() -> DHTable:
    """two_link_planar with joint 1 asymmetric (F_s+ = 2, F_s- = 0.5) and joint 2 symmetric."""
    table = load_dh("two_link_planar")
    rows = list(table.rows)
    rows[0] = replace(rows[0], friction=Friction(0.3, coulomb_positive=2.0, coulomb_negative=0.5))
    rows[1] = replace(rows[1], friction=Friction(0.1, 0.7))
    return replace(table, rows=tuple(rows))


# -- the value type ---------------------------------------------------------------------------
def test_friction_symmetric_is_the_simple_case() -> None:
    f = Friction(0.2, 1.5)
    assert (f.coulomb, f.coulomb_positive, f.coulomb_negative) == (1.5, 1.5, 1.5)
    assert f.is_symmetric
    assert f == Friction(0.2, coulomb_positive=1.5, coulomb_negative=1.5)
    g = Friction(0.2, coulomb_positive=3.0, coulomb_negative=1.0)
    assert not g.is_symmetric
    assert g.coulomb == 2.0
    assert replace(g, viscous=0.4).coulomb_negative == 1.0  # replace keeps both sides
    # the law, written out: F_v qd + F_s+ (qd > 0), F_v qd - F_s- (qd < 0), 0 at rest
    assert (g.torque(2.0), g.torque(-2.0), g.torque(0.0)) == (3.4, -1.4, 0.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"coulomb_positive": 1.0}, "coulomb_negative is missing"),
        ({"coulomb_negative": 1.0}, "coulomb_positive is missing"),
        ({"coulomb": 1.0, "coulomb_positive": 3.0, "coulomb_negative": 2.0}, "not both"),
        ({"coulomb_positive": 1.0, "coulomb_negative": -1.0}, "coulomb_negative must be >= 0"),
        ({"coulomb_positive": float("nan"), "coulomb_negative": 1.0}, "must be finite"),
    ],
)
def test_friction_refuses(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ModelError, match=message):
        Friction(0.0, **kwargs)  # type: ignore[arg-type]


# -- the DH file ------------------------------------------------------------------------------
def test_dh_file_reads_both_forms() -> None:
    sym = loads_dh(ROW.format(friction="viscous = 0.1\ncoulomb = 0.4")).rows[0].friction
    assert sym == Friction(0.1, 0.4)
    asym = (
        loads_dh(
            ROW.format(friction="viscous = 0.1\ncoulomb_positive = 0.6\ncoulomb_negative = 0.2")
        )
        .rows[0]
        .friction
    )
    assert asym is not None
    assert (asym.viscous, asym.coulomb_positive, asym.coulomb_negative) == (0.1, 0.6, 0.2)


@pytest.mark.parametrize(
    ("friction", "field", "message"),
    [
        ("coulomb = 0.4\ncoulomb_positive = 0.6", "link 1.friction", "not both"),
        ("coulomb_positive = 0.6", "link 1.friction", "missing field 'coulomb_negative'"),
        ("coulomb_negative = 0.6", "link 1.friction", "missing field 'coulomb_positive'"),
        (
            "coulomb_positive = 0.6\ncoulomb_negative = -0.2",
            "link 1.friction.coulomb_negative",
            "must be >= 0, got -0.2 (a magnitude",
        ),
        ("coulomb_plus = 0.6", "link 1.friction", "unknown field 'coulomb_plus'"),
    ],
)
def test_dh_file_errors_name_file_row_and_field(friction: str, field: str, message: str) -> None:
    with pytest.raises(DHFileError) as info:
        loads_dh(ROW.format(friction=friction), path="arm.toml")
    text = str(info.value)
    assert "arm.toml" in text, text
    assert field in text, text
    assert message in text, text


def test_writer_round_trip_keeps_both_sides() -> None:
    table = _table()
    text = dumps_dh(table)
    assert re.search(r"coulomb_positive = 2\.0", text)
    assert "coulomb_negative = 0.5" in text
    assert "coulomb = 0.7" in text  # the symmetric row keeps the simple form
    back = loads_dh(text)
    assert [r.friction for r in back.rows] == [r.friction for r in table.rows]


# -- URDF -------------------------------------------------------------------------------------
def test_urdf_extension_written_and_read() -> None:
    table = _table()
    text = urdf_to_string(dh_to_urdf(table))
    joint1 = table.rows[0].joint_name
    assert re.search(
        rf'<friction joint="{joint1}" coulomb_positive="2.0" coulomb_negative="0.5"', text
    )
    assert 'damping="0.3" friction="1.25"' in text  # plain URDF: the mean, symmetric
    summary = validate_urdf_string(text)
    assert dict(summary.coulomb) == {joint1: (2.0, 0.5)}
    robot = Robot.from_urdf_string(text)
    assert_close(robot.F_s_pos, [2.0, 0.7], 0.0)
    assert_close(robot.F_s_neg, [0.5, 0.7], 0.0)
    assert_close(robot.F_s, [1.25, 0.7], 0.0)


def test_urdf_to_dh_keeps_asymmetric_friction(tmp_path: Path) -> None:
    table = _table()
    path = tmp_path / "arm.urdf"
    path.write_text(urdf_to_string(dh_to_urdf(table)), encoding="utf-8")
    back = from_urdf(path)
    assert [r.friction for r in back.rows] == [r.friction for r in table.rows]


def _urdf_with(extension: str, dynamics: str = 'damping="0.1" friction="1.0"') -> str:
    return f"""<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <dynamics {dynamics}/></joint>
  <pinmodel version="1">{extension}</pinmodel>
</robot>"""


@pytest.mark.parametrize(
    ("extension", "dynamics", "message"),
    [
        (
            '<friction joint="j1" coulomb_positive="1.5"/>',
            'friction="1.0"',
            "f.urdf: <pinmodel> friction of joint 'j1' <friction>: no coulomb_negative attribute",
        ),
        (
            '<friction joint="j1" coulomb_positive="1.5" coulomb_negative="-0.5"/>',
            'friction="1.0"',
            "<friction coulomb_negative>: expected >= 0, got -0.5",
        ),
        (
            '<friction joint="j2" coulomb_positive="1.5" coulomb_negative="0.5"/>',
            'friction="1.0"',
            "no joint named 'j2'",
        ),
        (
            '<friction joint="j1" coulomb_positive="1.5" coulomb_negative="0.5"/>'
            '<friction joint="j1" coulomb_positive="1.5" coulomb_negative="0.5"/>',
            'friction="1.0"',
            "a second <friction> for the same joint",
        ),
        (
            '<friction joint="j1" coulomb_positive="1.5" coulomb_negative="0.7"/>',
            'friction="1.0"',
            "joint 'j1' <dynamics friction>: 1.0 != 1.1, the mean of the extension's "
            "coulomb_positive 1.5 and coulomb_negative 0.7",
        ),
        ('<friction coulomb_positive="1" coulomb_negative="1"/>', 'damping="0"', "no joint"),
        (
            '<friction joint="j1" coulomb_positive="inf" coulomb_negative="1"/>',
            'damping="0"',
            "('inf' not finite)",
        ),
        ("", "", "joint 'j1' <dynamics>: expected a damping or a friction attribute, got neither"),
    ],
)
def test_urdf_extension_errors(extension: str, dynamics: str, message: str) -> None:
    with pytest.raises(URDFError) as info:
        validate_urdf_string(_urdf_with(extension, dynamics), name="f.urdf")
    assert message in str(info.value), str(info.value)


def test_urdf_extension_without_dynamics_gives_the_mean(tmp_path: Path) -> None:
    path = tmp_path / "f.urdf"
    path.write_text(
        _urdf_with(
            '<friction joint="j1" coulomb_positive="1.5" coulomb_negative="0.5"/>', 'damping="0"'
        ),
        encoding="utf-8",
    )
    robot = Robot.from_urdf(path)
    assert (robot.F_s_pos[0], robot.F_s_neg[0], robot.F_s[0]) == (1.5, 0.5, 1.0)
    ref = ReferenceChain.from_urdf(path, ee="l1")  # the reference reads the extension itself
    assert_close(ref.friction([2.0]), [1.5], 0.0)
    assert_close(ref.friction([-2.0]), [-0.5], 0.0)


# -- the facade, the reference, the simulator --------------------------------------------------
def test_facade_friction_law_by_hand() -> None:
    robot = Robot.from_dh(_table())
    # joint 1: F_v = 0.3, F_s+ = 2, F_s- = 0.5; joint 2: F_v = 0.1, F_s = 0.7
    qd = np.array([[2.0, -1.0], [-2.0, 1.0], [0.0, 0.0], [1e-300, -1e-300]])
    expected = [[2.6, -0.8], [-1.1, 0.8], [0.0, 0.0], [2.0, -0.7]]
    assert_close(robot.friction(qd), expected, 1e-15, what="batch")
    for k in range(len(qd)):
        assert_close(robot.friction(qd[k]), expected[k], 1e-15, what=f"single {k}")


def test_facade_dynamics_against_the_reference_both_signs() -> None:
    table = _table()
    robot, ref = Robot.from_dh(table), ReferenceChain.from_dh(table)
    rng = np.random.default_rng(7)
    Q = robot.random_q(40, rng)
    QD = rng.normal(size=Q.shape) * 2.0
    QD[::4] *= -1.0
    QD[::5, 0] = 0.0
    QDD = rng.normal(size=Q.shape)
    tau = robot.inverse_dynamics(Q, QD, QDD)  # batch path
    for k in range(len(Q)):
        q, qd, qdd = Q[k], QD[k], QDD[k]
        tau_ref = ref.rnea(q, qd, qdd)
        assert_close(tau[k], tau_ref, 1e-12, 1e-12, what="RNEA batch")
        assert_close(robot.inverse_dynamics(q, qd, qdd), tau_ref, 1e-12, 1e-12, what="RNEA")
        assert_close(robot.n_(q, qd), ref.nonlinear_effects(q, qd), 1e-12, 1e-12, what="n(q, qd)")
        assert_close(robot.forward_dynamics(q, qd, tau_ref), qdd, 1e-10, 1e-10, what="ABA")
        Y = robot.regressor(q, qd, qdd)
        assert_close(Y @ robot.parameters(), tau_ref, 1e-12, 1e-12, what="Y pi")
    assert_close(robot.forward_dynamics(Q, QD, tau), QDD, 1e-10, 1e-10, what="ABA batch")


def test_regressor_separates_the_two_sides() -> None:
    robot = Robot.from_dh(_table())
    n = robot.n
    pi = robot.parameters()
    assert pi.shape == (14 * n,)
    assert_close(pi[12 * n : 13 * n], [2.0, 0.7], 0.0, what="F_s+")
    assert_close(pi[13 * n :], [0.5, 0.7], 0.0, what="F_s-")
    Y = robot.regressor(np.zeros(n), np.array([1.0, -1.0]), np.zeros(n))
    assert_close(Y[:, 12 * n :], [[1, 0, 0, 0], [0, 0, 0, -1]], 0.0)


def test_simulator_feels_the_sign() -> None:
    """A joint coasting in either direction, no gravity: qdd = -(F_v qd +- F_s+-)/B."""
    from pinmodel.simulate import _Dynamics  # the right-hand side the simulator integrates

    table = replace(_table(), gravity=np.zeros(3))
    robot = Robot.from_dh(table)
    plant = _Dynamics(robot)
    q = np.array([0.3, -0.2])
    for qd_list, coulomb in (([1.0, 0.0], 2.0), ([-1.0, 0.0], -0.5)):
        qd = np.array(qd_list)
        qdd = plant(q, qd, np.zeros(2))
        tau_f = np.array([0.3 * qd[0] + coulomb, 0.0])
        expected = np.linalg.solve(robot.B(q), -tau_f - robot.C(q, qd) @ qd)
        assert_close(qdd, expected, 1e-12, 1e-12, what=f"qd = {qd_list}")


def test_info_shows_both_sides(capsys: pytest.CaptureFixture[str]) -> None:
    from pinmodel.cli import main

    assert main(["info", "puma560"]) == 0
    row1 = next(line for line in capsys.readouterr().out.splitlines() if "link1 " in line)
    # Corke's joint 1: |G| Tc+ = 62.6111 * 0.395 = 24.73, |G| |Tc-| = 62.6111 * 0.435 = 27.24
    assert row1.split()[-2:] == ["24.73", "27.24"], row1


def test_robot_coulomb_argument() -> None:
    from pinmodel.errors import InputError

    base = Robot.from_dh(_table())
    pos, neg = np.array([1.0, 2.0]), np.array([3.0, 0.0])
    robot = Robot(base.model, ee=base.ee, coulomb=(pos, neg))
    assert pos.flags.writeable  # the caller's arrays are copied, not frozen
    assert_close(robot.friction(np.array([1.0, -1.0])), [0.3 + 1.0, -0.1 - 0.0], 1e-15)
    assert_close(robot.F_s, [2.0, 1.0], 0.0)
    with pytest.raises(InputError, match=r"F_s- must be 2 numbers >= 0"):
        Robot(base.model, coulomb=(pos, [-1.0, 0.0]))
