"""Closed-form inverse kinematics (pinmodel.ik.closed_form): the documented messages, residuals,
structure checks, branch codes and the direct-kinematics verification, each checked against an
independent expectation: direct kinematics (DHTable.fk), the documented text and tolerances.

Complements tests/test_ik_closed_form.py, which checks the solutions themselves (round trips,
completeness, branch geometry).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import replace

import numpy as np
import pytest

import pinmodel
from pinmodel import spatial
from pinmodel.dh import DHTable
from pinmodel.errors import InputError, ModelError, NotFoundError
from pinmodel.ik import closed_form as cf

NAMES = ("three_link_planar", "anthropomorphic_arm", "spherical_wrist", "anthropomorphic_wrist")


@pytest.fixture(scope="module")
def tables() -> dict[str, DHTable]:
    return {name: pinmodel.load_dh(name) for name in (*NAMES, "puma560")}


def with_row(table: DHTable, i: int, **changes) -> DHTable:
    """The table with row i (1-based) changed."""
    rows = list(table.rows)
    rows[i - 1] = replace(rows[i - 1], **changes)
    return replace(table, rows=tuple(rows))


def message(excinfo: pytest.ExceptionInfo) -> str:
    return str(excinfo.value)


# ----------------------------------------------------------------------------------------------
# The result types and the branch codes
# ----------------------------------------------------------------------------------------------


def test_ik_solution_normalises_its_fields():
    sol = cf.IKSolution([0, 1, 2], "elbow up", 0, 1)
    assert sol.q.dtype == np.float64
    assert sol.q.tolist() == [0.0, 1.0, 2.0]
    assert not sol.q.flags.writeable
    assert type(sol.error) is float
    assert sol.within_limits is True


def test_branch_codes_are_the_first_letters_of_the_posture_words(tables):
    assert cf.branch_code("arm right, elbow up, wrist no-flip") == "run"
    assert cf.branch_code("arm left, elbow down, wrist flip") == "ldf"
    assert cf.branch_code("shoulder singular, elbow up") == "su"
    assert cf.branch_code("wrist singular") == "s"
    table = tables["puma560"]
    result = cf.puma560(table, table.fk(np.full(6, 0.3)))
    assert result.solution("NUR") is result.solution("arm right, elbow up, wrist no-flip")
    assert result.solution("ldf") is result[7]
    assert result.solution("rdf").branch == "arm right, elbow down, wrist flip"


def test_unknown_branch_lists_names_and_codes(tables):
    table = tables["three_link_planar"]
    result = cf.three_link_planar(table, 0.8, 0.4, 0.3)
    with pytest.raises(NotFoundError) as excinfo:
        result.solution("elbow sideways")
    assert message(excinfo) == (
        "no solution with branch 'elbow sideways'; branches: 'elbow up' (u), 'elbow down' (d)"
    )


def test_a_branch_that_is_not_a_name(tables):
    table = tables["three_link_planar"]
    result = cf.three_link_planar(table, 0.8, 0.4, 0.3)
    with pytest.raises(NotFoundError) as excinfo:
        result.solution(0)
    assert message(excinfo) == (
        "no solution with branch 0; branches: 'elbow up' (u), 'elbow down' (d)"
    )


def test_a_robot_built_from_a_table_is_solved_as_its_table(tables):
    from pinmodel.robot import Robot

    table = tables["three_link_planar"]
    robot = Robot.from_dh(table)
    T = table.fk([0.4, -0.9, 0.3])
    phi = math.atan2(T[1, 0], T[0, 0])
    expected = cf.three_link_planar(table, T[0, 3], T[1, 3], phi)
    result = cf.three_link_planar(robot, T[0, 3], T[1, 3], phi)
    assert result.branches == ("elbow up", "elbow down")
    for sol, ref in zip(result, expected, strict=True):
        np.testing.assert_array_equal(sol.q, ref.q)
        np.testing.assert_allclose(table.fk(sol.q)[:2, 3], T[:2, 3], atol=1e-12)


# ----------------------------------------------------------------------------------------------
# The residual (``error``) is the largest entry of |T(q) - T_target| over the constrained entries
# ----------------------------------------------------------------------------------------------


def test_error_of_a_clipped_stretched_arm_is_its_position_residual(tables):
    """2e-13 m beyond the reach along x: the cosine is clipped, the arm reaches 1 m, and the
    error is |x(q) - p_x| = 2e-13, the largest entry of the position residual."""
    arm = tables["anthropomorphic_arm"]
    p = np.array([1.0 + 2e-13, 0.0, 0.0])
    result = cf.anthropomorphic_arm(arm, p)
    assert result.reachable
    assert len(result) == 4
    for sol in result:
        residual = np.abs(arm.fk(sol.q)[:3, 3] - p)
        assert sol.error == float(residual.max())
        assert 1e-13 < sol.error < 1e-12


def placed(table: DHTable, seed: int, planar: bool) -> DHTable:
    """The table with a random base, tool (rotations about z for a planar arm) and offsets."""
    rng = np.random.default_rng(seed)

    def placement(size: float) -> np.ndarray:
        angles = rng.uniform(-np.pi, np.pi, 3)
        R = spatial.rot_z(angles[0]) if planar else spatial.rpy_to_rot(*angles)
        return spatial.transform(R, rng.uniform(-size, size, 3))

    rows = tuple(replace(row, offset=float(rng.uniform(-np.pi, np.pi))) for row in table.rows)
    return replace(table, rows=rows, T_base=placement(0.5), T_tool=placement(0.1))


def planar_target(table, T):
    phi = math.atan2(T[1, 0], T[0, 0])
    x, y = float(T[0, 3]), float(T[1, 3])
    return cf.three_link_planar(table, x, y, phi), np.array([x, y, math.cos(phi), math.sin(phi)])


# name -> (solve from T, the user's target entries, the same entries of a pose)
RESIDUALS = {
    "three_link_planar": (planar_target, lambda T: T[[0, 1, 0, 1], [3, 3, 0, 0]]),
    "anthropomorphic_arm": (
        lambda t, T: (cf.anthropomorphic_arm(t, T[:3, 3]), T[:3, 3]),
        lambda T: T[:3, 3],
    ),
    "spherical_wrist": (
        lambda t, T: (cf.spherical_wrist(t, T[:3, :3]), T[:3, :3]),
        lambda T: T[:3, :3],
    ),
    "anthropomorphic_wrist": (
        lambda t, T: (cf.anthropomorphic_wrist(t, T), T[:3, :]),
        lambda T: T[:3, :],
    ),
    "puma560": (lambda t, T: (cf.puma560(t, T), T[:3, :]), lambda T: T[:3, :]),
}


@pytest.mark.parametrize("name", list(RESIDUALS))
def test_error_is_the_largest_residual_entry_the_target_constrains(name, tables, rng):
    """error = max |T(q) - T_target| over the target's entries: x, y, cos phi, sin phi (planar
    arm), p (anthropomorphic arm), R (wrist), the top three rows of T (six-joint arms)."""
    solve, entries = RESIDUALS[name]
    table = placed(tables[name], seed=3, planar=name == "three_link_planar")
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, table.n)
        result, target = solve(table, table.fk(q))
        assert result.reachable, result.reason
        for sol in result:
            assert sol.error == float(np.abs(entries(table.fk(sol.q)) - target).max())


# ----------------------------------------------------------------------------------------------
# Verification by direct kinematics: a candidate whose residual exceeds
# VERIFY_TOL * max(1, length scale) is dropped, with a debug record and a note in the reason
# ----------------------------------------------------------------------------------------------


def faulty(table: DHTable, shift: float) -> DHTable:
    """The table with a direct kinematics that is wrong by ``shift`` in x_b and in the x entry of
    x_e (entries every target constrains): the closed form is right, its verification must
    catch the wrong fk."""

    class Faulty(DHTable):
        def fk(self, q):
            T = super().fk(q)
            T[0, 0] += shift
            T[0, 3] += shift
            return T

    return Faulty(**{f.name: getattr(table, f.name) for f in dataclasses.fields(table)})


@pytest.mark.parametrize(("shift", "kept"), [(0.9e-9, True), (1.1e-9, False), (1.9e-9, False)])
def test_verification_tolerance_of_a_unit_length_arm(tables, shift, kept):
    """a2 + a3 = 1 m, no base or tool: the length scale is 1 and the tolerance 1e-9."""
    arm = tables["anthropomorphic_arm"]
    p = arm.fk([0.3, 0.4, -0.5])[:3, 3]
    result = cf.anthropomorphic_arm(faulty(arm, shift), p)
    if kept:
        assert result.reachable
        assert result.reason == ""
        assert len(result) == 4
    else:
        assert (result.reachable, result.solutions) == (False, ())
        assert result.reason == "4 candidate(s) dropped: residual by direct kinematics above 1e-09"


def test_verification_tolerance_grows_with_the_length_scale(tables):
    """A base 1 m above the floor: length scale 1 + 1 m, tolerance 2e-9."""
    arm = tables["anthropomorphic_arm"]
    lifted = replace(arm, T_base=spatial.transform(None, [0.0, 0.0, 1.0]))
    p = lifted.fk([0.3, 0.4, -0.5])[:3, 3]
    assert len(cf.anthropomorphic_arm(faulty(lifted, 1.9e-9), p)) == 4
    result = cf.anthropomorphic_arm(faulty(lifted, 2.1e-9), p)
    assert result.reason == "4 candidate(s) dropped: residual by direct kinematics above 2e-09"


# name -> a target of each function (q -> fk -> the function's argument)
SOLVE = {
    "three_link_planar": lambda t, T: cf.three_link_planar(
        t, T[0, 3], T[1, 3], math.atan2(T[1, 0], T[0, 0])
    ),
    "anthropomorphic_arm": lambda t, T: cf.anthropomorphic_arm(t, T[:3, 3]),
    "spherical_wrist": lambda t, T: cf.spherical_wrist(t, T[:3, :3]),
    "anthropomorphic_wrist": cf.anthropomorphic_wrist,
    "puma560": cf.puma560,
}


@pytest.mark.parametrize("name", list(SOLVE))
def test_dropped_candidates_are_logged_and_noted(name, tables, caplog):
    table = tables[name]
    T = table.fk(np.linspace(0.3, 0.8, table.n))
    good = SOLVE[name](table, T)
    bad_table = faulty(table, 1e-6)
    with caplog.at_level(logging.DEBUG, logger="pinmodel.ik.closed_form"):
        result = SOLVE[name](bad_table, T)
    assert (result.reachable, result.solutions) == (False, ())
    n = len(good)
    tol = cf.VERIFY_TOL * max(
        1.0,
        sum(abs(row.a) + abs(row.d) for row in table.rows),  # no base or tool translation
    )
    assert result.reason == (
        f"{n} candidate(s) dropped: residual by direct kinematics above {tol:.3g}"
    )
    records = [r for r in caplog.records if r.name == "pinmodel.ik.closed_form"]
    assert [r.levelno for r in records] == [logging.DEBUG] * n
    for record, sol in zip(records, good, strict=True):
        assert record.getMessage() == (
            f"{name}: {table.name}: branch {sol.branch!r} dropped, residual 1e-06 > {tol:.3g} "
            f"(q = {sol.q.tolist()})"
        )


# ----------------------------------------------------------------------------------------------
# Workspace boundary, unreachable and singular targets: the whole reason
# ----------------------------------------------------------------------------------------------


def test_planar_target_beyond_the_reach(tables):
    result = cf.three_link_planar(tables["three_link_planar"], 2.0, 0.0, 0.0)
    assert (result.reachable, result.solutions) == (False, ())
    assert result.reason == (
        "wrist point p_W = p - a3 [cos phi, sin phi] at distance 1.5 m is beyond the reach 1 m"
    )


def test_target_inside_the_inner_reach(tables):
    """a2 = 0.5, a3 = 0.3: the shoulder-to-target distance must be at least |a2 - a3| = 0.2 m."""
    arm = with_row(tables["anthropomorphic_arm"], 3, a=0.3)
    result = cf.anthropomorphic_arm(arm, [0.1, 0.0, 0.0])
    assert (result.reachable, result.solutions) == (False, ())
    assert result.reason == "target at distance 0.1 m is inside the inner reach 0.2 m"


@pytest.mark.parametrize("p_wy", [0.0, 1e-12])
def test_planar_wrist_point_on_the_joint_1_axis(tables, p_wy):
    """a1 = a2: the folded arm puts p_W on the joint-1 axis, theta1 is arbitrary (0 returned);
    a distance of 1e-12 m is rounding and counts as on the axis."""
    planar = tables["three_link_planar"]
    result = cf.three_link_planar(planar, 0.5, p_wy, 0.0)  # p_W = p - a3 [1, 0]
    assert result.reason == (
        "elbow singularity (links 1-2 stretched or folded): elbow up and down coincide; "
        "wrist point on the joint-1 axis: theta1 is arbitrary, theta1 = 0 returned"
    )
    assert result.branches == ("elbow up", "elbow down")
    for sol in result:
        assert sol.q[0] == 0.0
        np.testing.assert_allclose(planar.fk(sol.q)[:2, 3], [0.5, p_wy], atol=1e-11)


def test_wrist_centre_on_the_shoulder_offset_cylinder(tables):
    """PUMA: wrist centre at r = d3 from the joint-1 axis (up to rounding): right and left
    coincide."""
    table = tables["puma560"]
    d3 = table.rows[2].d
    T = np.eye(4)
    T[:3, 3] = [d3 - 1e-13, 0.0, 0.9]
    result = cf.puma560(table, T)
    assert result.reason == (
        "the wrist centre is on the shoulder-offset cylinder: the right and left solutions coincide"
    )
    assert len(result) == 8
    right = [s.q for s in result if s.branch.startswith("arm right")]
    left = [s.q for s in result if s.branch.startswith("arm left")]
    for q in right:  # each right solution is a left one (up to 2 pi)
        gaps = [np.abs(np.remainder(q - q_l + np.pi, 2 * np.pi) - np.pi).max() for q_l in left]
        assert min(gaps) < 1e-9
    for sol in result:
        np.testing.assert_allclose(table.fk(sol.q)[:3], T[:3], atol=1e-10)


def test_wrist_singularity_reasons(tables):
    wrist = tables["spherical_wrist"]
    result = cf.spherical_wrist(wrist, wrist.fk([0.7, 0.0, 0.9])[:3, :3])
    assert result.reason == (
        "wrist singularity: theta5 = 0 (z6 parallel to z3), only theta4 + theta6 is defined; "
        "theta4 = 0 is returned"
    )
    result = cf.spherical_wrist(wrist, wrist.fk([0.7, np.pi, 0.9])[:3, :3])
    assert result.reason == (
        "wrist singularity: theta5 = pi (z6 parallel to z3), only theta4 - theta6 is defined; "
        "theta4 = 0 is returned"
    )
    # R = Rz(theta4 - theta6) Ry(pi): the returned theta6 is theta6 - theta4 = 0.2
    assert result.branches == ("wrist singular",)
    np.testing.assert_allclose(result[0].q, [0.0, np.pi, 0.2], atol=1e-12)


def test_wrist_singularity_threshold_is_inclusive(tables):
    """z6 at SINGULAR_TOL = 1e-12 rad from z3 is the wrist singularity: one solution."""
    wrist = tables["spherical_wrist"]
    R = spatial.rot_y(spatial.SINGULAR_TOL)
    assert math.hypot(R[0, 2], R[1, 2]) == spatial.SINGULAR_TOL
    result = cf.spherical_wrist(wrist, R)
    assert result.branches == ("wrist singular",)
    assert result.reason.startswith("wrist singularity: theta5 = 0 (z6 parallel to z3)")
    np.testing.assert_allclose(wrist.fk(result[0].q)[:3, :3], R, atol=1e-11)


# ----------------------------------------------------------------------------------------------
# Bad tables: the whole message names the function, the table, the row, the field
# ----------------------------------------------------------------------------------------------


def test_the_table_argument_must_be_a_table_or_a_robot(tables):
    with pytest.raises(ModelError) as excinfo:
        cf.puma560("puma560", np.eye(4))
    assert message(excinfo) == "puma560: expected a DHTable or a Robot built from one, got str"


def test_structure_error_names_the_function_table_row_field_and_structure(tables):
    with pytest.raises(ModelError) as excinfo:
        cf.anthropomorphic_wrist(tables["puma560"], np.eye(4))
    assert message(excinfo) == (
        "anthropomorphic_wrist: table 'puma560', link row 3 (link3): expected a = 0.0 "
        "(the anthropomorphic arm with spherical wrist (book Table 2.6)), got 0.0203"
    )


def test_structure_errors_name_their_function(tables):
    arm = tables["anthropomorphic_arm"]
    with pytest.raises(ModelError) as excinfo:
        cf.anthropomorphic_arm(with_row(arm, 3, a=0.0), [0.5, 0.0, 0.0])
    assert message(excinfo) == (
        "anthropomorphic_arm: table 'anthropomorphic_arm', link row 3 (link3): a must be "
        "non-zero for the closed form, got 0.0"
    )
    with pytest.raises(ModelError) as excinfo:
        cf.three_link_planar(arm, 0.5, 0.0, 0.0)
    assert message(excinfo) == (
        "three_link_planar: table 'anthropomorphic_arm', link row 1 (link1): expected alpha = 0 "
        "(the three-link planar arm (book Table 2.1)), got 1.5707963267948966"
    )


def test_negative_upper_arm_is_rejected(tables):
    table = with_row(tables["anthropomorphic_wrist"], 2, a=-0.5)
    with pytest.raises(ModelError) as excinfo:
        cf.anthropomorphic_wrist(table, np.eye(4))
    assert message(excinfo) == (
        "anthropomorphic_wrist: table 'anthropomorphic_wrist', link row 2 (link2): a must be > 0 "
        "(the posture names assume it), got -0.5"
    )


def test_zero_length_forearm(tables):
    """A tool translation -a3 along x3 puts the wrist point on joint 3's axis."""
    arm = tables["anthropomorphic_arm"]
    arm = replace(arm, T_tool=spatial.transform(None, [-0.5, 0.0, 0.0]))
    with pytest.raises(ModelError) as excinfo:
        cf.anthropomorphic_arm(arm, [0.5, 0.0, 0.0])
    assert message(excinfo) == (
        "table 'anthropomorphic_arm': the forearm (from joint 3 to the wrist point) has zero "
        "length in the plane of the arm; the closed form needs it non-zero"
    )


def test_planar_arm_needs_a_planar_base(tables):
    planar = replace(tables["three_link_planar"], T_base=spatial.transform(spatial.rot_x(0.1)))
    with pytest.raises(ModelError) as excinfo:
        cf.three_link_planar(planar, 0.5, 0.0, 0.0)
    text = message(excinfo)
    assert text.startswith(
        "three_link_planar: table 'three_link_planar': T_base must be a rotation about z "
        "(planar), got its z axis [0.0, "
    )
    assert text.endswith(f"{math.cos(0.1)!r}]")


def test_planar_arm_refuses_a_base_tilted_by_a_microradian(tables):
    """1 - cos(1e-6) = 5e-13 is below the tolerance; the z axis's 1e-6 is not: a tilted base is
    a wrong structure, not an unreachable target."""
    planar = replace(tables["three_link_planar"], T_base=spatial.transform(spatial.rot_x(1e-6)))
    with pytest.raises(ModelError, match="T_base must be a rotation about z"):
        cf.three_link_planar(planar, 0.8, 0.5, 0.3)


# ----------------------------------------------------------------------------------------------
# Bad targets: the whole message names the argument
# ----------------------------------------------------------------------------------------------


def test_planar_target_must_be_finite(tables):
    with pytest.raises(InputError) as excinfo:
        cf.three_link_planar(tables["three_link_planar"], float("nan"), 0.0, 0.0)
    assert message(excinfo) == "(p_x, p_y, phi): expected finite values, got [nan, 0.0, 0.0]"


def test_non_numeric_target(tables):
    with pytest.raises(InputError) as excinfo:
        cf.anthropomorphic_arm(tables["anthropomorphic_arm"], ["a", "b", "c"])
    assert message(excinfo) == "p: expected a numeric array of shape (3,), got ['a', 'b', 'c']"


def test_orientation_target_shape(tables):
    with pytest.raises(InputError) as excinfo:
        cf.spherical_wrist(tables["spherical_wrist"], np.eye(2))
    assert message(excinfo) == "R: expected shape (3, 3), got shape (2, 2)"


def test_orientation_target_must_be_a_rotation(tables):
    with pytest.raises(InputError) as excinfo:
        cf.spherical_wrist(tables["spherical_wrist"], 2.0 * np.eye(3))
    assert message(excinfo) == (
        f"R: expected a rotation matrix (R^T R = I, det R = +1), got {2.0 * np.eye(3)}"
    )


def test_pose_target_rotation_must_be_a_rotation(tables):
    T = np.diag([2.0, 2.0, 2.0, 1.0])
    with pytest.raises(InputError) as excinfo:
        cf.puma560(tables["puma560"], T)
    assert message(excinfo) == (
        "T[:3, :3]: expected a rotation matrix (R^T R = I, det R = +1), got "
        f"{np.diag([2.0, 2.0, 2.0])}"
    )


def test_pose_last_row_tolerance(tables):
    """A last row off [0, 0, 0, 1] by 1e-12 (rounding) is accepted, beyond it is not."""
    table = tables["puma560"]
    T = table.fk(np.full(6, 0.3))
    T[3, :3] = 1e-12
    result = cf.puma560(table, T)
    assert len(result) == 8
    for sol in result:
        np.testing.assert_allclose(table.fk(sol.q)[:3], T[:3], atol=1e-10)
    T[3, :3] = 2e-12
    with pytest.raises(InputError) as excinfo:
        cf.puma560(table, T)
    assert message(excinfo) == "T: last row must be [0, 0, 0, 1], got [2e-12, 2e-12, 2e-12, 1.0]"


@pytest.mark.parametrize("name", ["spherical_wrist", "anthropomorphic_wrist", "puma560"])
def test_a_rotation_rounded_within_the_input_tolerance_is_solved(name, tables):
    """R^T R = I holds to 1e-9 only (R[0, 1] off by 1.35e-9): accepted as a rotation, so it
    must be solved, not reported unreachable by a verification at 1e-9 x scale; the caller's
    array is left as it was."""
    table = tables[name]
    R = spatial.rot_z(0.3) @ spatial.rot_y(0.7)
    R[0, 1] += 1.35e-9
    assert spatial.is_rotation(R, tol=1e-9)
    if name == "spherical_wrist":
        target, given = R, R.copy()
        result = cf.spherical_wrist(table, R)
    else:
        T = table.fk(np.array([0.3, -0.5, 0.4, 0.2, 0.6, -0.1]))
        T[:3, :3] = R
        target, given = T, T.copy()
        result = getattr(cf, name)(table, T)
    assert np.array_equal(target, given)
    assert result.reachable, result.reason
    assert result.solutions
    for sol in result.solutions:
        reached = table.fk(sol.q)
        reached = reached[:3, :3] if name == "spherical_wrist" else reached
        assert np.abs(reached - given).max() < 3e-9  # the rounding, not a wrong solution
