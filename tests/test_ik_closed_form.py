"""The book's closed-form inverse kinematics (pinmodel.ik.closed_form), checked against direct
kinematics, a numerical search from many starts (Pinocchio's fk and Jacobian), and Corke's
PUMA 560 ``ikine_a`` for the branch names.

Tolerances: the closed forms are a few dozen roundings deep, so a solution reproduces its pose to
~1e-15; 1e-10 leaves room for the base and tool products. Recovering the sampled q is
ill-conditioned near a singularity (an angle error ~ eps / sigma_min of the task Jacobian), so
samples with sigma_min < SKIP_SIGMA are skipped for that check only, and counted.
"""

from __future__ import annotations

import ast
import math
import warnings
from collections.abc import Callable
from dataclasses import FrozenInstanceError, dataclass, replace
from pathlib import Path

import numpy as np
import pytest

import pinmodel
from helpers import assert_close
from pinmodel import spatial
from pinmodel.dh import DHTable
from pinmodel.errors import InputError, ModelError, NotFoundError
from pinmodel.ik import closed_form as cf

POSE_TOL = 1e-10  # [m] and rotation entries: see the module docstring
Q_TOL = 1e-8  # [rad] recovering the sampled q
SKIP_SIGMA = 1e-5  # smallest singular value of the task Jacobian below which q is not compared
N_SAMPLES = 500
N_POSES, N_STARTS = 20, 200  # numerical completeness search


def wrap(x: np.ndarray) -> np.ndarray:
    return np.remainder(np.asarray(x) + np.pi, 2 * np.pi) - np.pi


def angle_distance(q1: np.ndarray, q2: np.ndarray) -> float:
    """Largest joint difference modulo 2 pi [rad]."""
    return float(np.abs(wrap(np.asarray(q1) - np.asarray(q2))).max())


# ----------------------------------------------------------------------------------------------
# The five structures: how to pose a target, solve it, and which entries it constrains
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Structure:
    name: str  # library robot
    solve: Callable[[DHTable, np.ndarray], cf.IKResult]  # from the full pose T_b^e
    rows: list[int]  # rows of the geometric Jacobian the target constrains
    count: int  # generic number of solutions
    planar: bool = False

    def entries(self, T: np.ndarray) -> np.ndarray:
        """The entries of a pose the target fixes (the residual's entries)."""
        T = np.asarray(T)
        if self.rows == [0, 1, 5]:
            return T[..., [0, 1, 0, 1], [3, 3, 0, 0]]
        if self.rows == [0, 1, 2]:
            return T[..., :3, 3]
        if self.rows == [3, 4, 5]:
            return T[..., :3, :3]
        return T[..., :3, :]

    def error(self, T: np.ndarray, T_d: np.ndarray) -> np.ndarray:
        """Task error for the numerical search, shape (N, len(rows)): position difference,
        angle difference in the plane, orientation error (book eq. 3.85)."""
        parts = []
        if self.rows == [0, 1, 5]:
            parts.append(T_d[:2, 3] - T[:, :2, 3])
            dphi = np.arctan2(T_d[1, 0], T_d[0, 0]) - np.arctan2(T[:, 1, 0], T[:, 0, 0])
            parts.append(wrap(dphi)[:, None])
            return np.concatenate(parts, axis=1)
        if 0 in self.rows:
            parts.append(T_d[:3, 3] - T[:, :3, 3])
        if 3 in self.rows:
            R_d = np.broadcast_to(T_d[:3, :3], T[:, :3, :3].shape)
            e_o = 0.5 * np.cross(T[:, :3, :3], R_d, axis=1).sum(axis=2)
            parts.append(e_o)
        return np.concatenate(parts, axis=1)


STRUCTURES = {
    "three_link_planar": Structure(
        "three_link_planar",
        lambda t, T: cf.three_link_planar(t, T[0, 3], T[1, 3], math.atan2(T[1, 0], T[0, 0])),
        [0, 1, 5],
        2,
        planar=True,
    ),
    "anthropomorphic_arm": Structure(
        "anthropomorphic_arm", lambda t, T: cf.anthropomorphic_arm(t, T[:3, 3]), [0, 1, 2], 4
    ),
    "spherical_wrist": Structure(
        "spherical_wrist", lambda t, T: cf.spherical_wrist(t, T[:3, :3]), [3, 4, 5], 2
    ),
    "anthropomorphic_wrist": Structure(
        "anthropomorphic_wrist", cf.anthropomorphic_wrist, [0, 1, 2, 3, 4, 5], 8
    ),
    "puma560": Structure("puma560", cf.puma560, [0, 1, 2, 3, 4, 5], 8),
}

ORDER = {
    "three_link_planar": ("elbow up", "elbow down"),
    "anthropomorphic_arm": tuple(
        f"shoulder {s}, elbow {e}" for s in ("right", "left") for e in ("up", "down")
    ),
    "spherical_wrist": ("wrist no-flip", "wrist flip"),
    "anthropomorphic_wrist": tuple(
        f"shoulder {s}, elbow {e}, wrist {w}"
        for s in ("right", "left")
        for e in ("up", "down")
        for w in ("no-flip", "flip")
    ),
    "puma560": tuple(
        f"arm {s}, elbow {e}, wrist {w}"
        for s in ("right", "left")
        for e in ("up", "down")
        for w in ("no-flip", "flip")
    ),
}


def shifted(table: DHTable, rng: np.random.Generator, planar: bool) -> DHTable:
    """The table with a random base transform, tool transform and joint offsets (planar ones,
    rotations about z, for the planar arm)."""

    def placement(size: float) -> np.ndarray:
        if planar:
            R = spatial.rot_z(rng.uniform(-np.pi, np.pi))
        else:
            R = spatial.rpy_to_rot(*rng.uniform(-np.pi, np.pi, 3))
        return spatial.transform(R, rng.uniform(-size, size, 3))

    rows = tuple(replace(row, offset=float(rng.uniform(-np.pi, np.pi))) for row in table.rows)
    return replace(table, rows=rows, T_base=placement(0.5), T_tool=placement(0.1))


def sample_q(table: DHTable, rng: np.random.Generator, size: int | None = None) -> np.ndarray:
    """Uniform in the joint limits; in (-pi, pi) for a joint whose range is a full turn or more."""
    lo, hi = table.lower.copy(), table.upper.copy()
    full = hi - lo >= 2 * np.pi
    lo[full], hi[full] = -np.pi, np.pi
    shape = (table.n,) if size is None else (size, table.n)
    return rng.uniform(lo, hi, shape)


@pytest.fixture(scope="module")
def tables() -> dict[str, DHTable]:
    return {name: pinmodel.load_dh(name) for name in STRUCTURES}


def variant(tables: dict[str, DHTable], name: str, kind: str, seed: int) -> DHTable:
    table = tables[name]
    if kind == "plain":
        return table
    return shifted(table, np.random.default_rng(seed), STRUCTURES[name].planar)


# ----------------------------------------------------------------------------------------------
# Round trip: q -> T = fk(q) -> all solutions reproduce T, q is among them
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["plain", "base_tool_offsets"])
@pytest.mark.parametrize("name", list(STRUCTURES))
def test_round_trip(name, kind, tables, rng):
    from pinmodel.robot import Robot

    structure = STRUCTURES[name]
    table = variant(tables, name, kind, seed=7)
    robot = Robot.from_dh(table)
    Q = sample_q(table, rng, N_SAMPLES)
    sigma_min = np.linalg.svd(robot.J(Q)[:, structure.rows, :], compute_uv=False)[:, -1]
    skipped = 0
    worst = 0.0
    for q, sigma in zip(Q, sigma_min, strict=True):
        T = table.fk(q)
        result = structure.solve(table, T)
        assert result.reachable, result.reason
        for sol in result:
            T_sol = table.fk(sol.q)
            assert_close(structure.entries(T_sol), structure.entries(T), POSE_TOL, what=sol.branch)
            assert sol.error <= POSE_TOL
            assert np.all(sol.q > -np.pi)
            assert np.all(sol.q <= np.pi)
            assert sol.within_limits == bool(
                np.all((sol.q >= table.lower) & (sol.q <= table.upper))
            )
            worst = max(worst, sol.error)
        if sigma < SKIP_SIGMA:
            skipped += 1
            continue
        assert result.branches == ORDER[name], result.reason
        assert len(result) == structure.count
        distance = min(angle_distance(sol.q, q) for sol in result)
        assert distance <= Q_TOL, f"q = {q.tolist()} not among the solutions ({distance:.3g})"
    assert skipped <= N_SAMPLES // 100, f"{skipped} of {N_SAMPLES} samples near-singular"
    assert worst <= POSE_TOL


# ----------------------------------------------------------------------------------------------
# Completeness: every solution a numerical search finds is one of the closed-form solutions
# ----------------------------------------------------------------------------------------------


def numerical_solutions(robot, structure, T_d, rng) -> np.ndarray:
    """Damped least squares from N_STARTS random starts, all at once (Pinocchio fk and J);
    the configurations that converged to the target (residual < 1e-11), wrapped."""
    n = robot.n
    Q = rng.uniform(-np.pi, np.pi, (N_STARTS, n))
    m = len(structure.rows)
    for it in range(80):
        J = robot.J(Q)[:, structure.rows, :]
        e = structure.error(robot.fk(Q), T_d)
        damping = 1e-2 if it < 60 else 1e-8
        A = J @ J.transpose(0, 2, 1) + damping**2 * np.eye(m)
        dq = (J.transpose(0, 2, 1) @ np.linalg.solve(A, e[..., None]))[..., 0]
        norm = np.linalg.norm(dq, axis=1, keepdims=True)
        Q = Q + dq * np.minimum(1.0, 0.5 / np.maximum(norm, 1e-300))
    residual = np.abs(structure.entries(robot.fk(Q)) - structure.entries(T_d)).reshape(N_STARTS, -1)
    return wrap(Q[residual.max(axis=1) < 1e-11])


@pytest.mark.parametrize("kind", ["plain", "base_tool_offsets"])
@pytest.mark.parametrize("name", list(STRUCTURES))
def test_numerical_search_finds_the_closed_form_solutions_and_no_other(name, kind, tables, rng):
    """Every configuration the numerical search converges to is a closed-form solution, and
    (200 starts are plenty for these arms) every closed-form solution is found by some start."""
    from pinmodel.robot import Robot

    structure = STRUCTURES[name]
    table = variant(tables, name, kind, seed=11)
    robot = Robot.from_dh(table)
    checked = 0
    while checked < N_POSES:
        q = sample_q(table, rng)
        J = robot.J(q)[structure.rows, :]
        if np.linalg.svd(J, compute_uv=False)[-1] < 1e-3:  # keep the numerical q accurate
            continue
        checked += 1
        T_d = table.fk(q)
        closed = [sol.q for sol in structure.solve(table, T_d)]
        assert len(closed) == structure.count
        numerical = numerical_solutions(robot, structure, T_d, rng)
        assert len(numerical) > N_STARTS // 2, "the numerical search mostly failed to converge"
        found = set()
        for q_num in numerical:
            distances = [angle_distance(q_num, q_cf) for q_cf in closed]
            k = int(np.argmin(distances))
            # converged to 1e-11 on a pose with sigma_min >= 1e-3: q to ~1e-8
            assert distances[k] < 1e-7, f"numerical solution {q_num.tolist()} is not closed-form"
            found.add(k)
        assert found == set(range(len(closed))), f"closed-form solutions found: {sorted(found)}"


# ----------------------------------------------------------------------------------------------
# Branch names: geometry and Corke's PUMA configuration letters
# ----------------------------------------------------------------------------------------------


def above_line(S: np.ndarray, W: np.ndarray, E: np.ndarray) -> bool:
    """Whether E is above the line through S and W in the vertical plane that holds them."""
    h = (W - S)[:2]
    t = float((E - S)[:2] @ h / (h @ h))
    return bool(E[2] > S[2] + t * (W[2] - S[2]))


@pytest.mark.parametrize(
    ("name", "wrist_row"), [("anthropomorphic_arm", 3), ("anthropomorphic_wrist", 4)]
)
def test_elbow_up_is_above_the_shoulder_wrist_line(name, wrist_row, tables, rng):
    table = tables[name]
    structure = STRUCTURES[name]
    for q in sample_q(table, rng, 50):
        for sol in structure.solve(table, table.fk(q)):
            F = table.frames(sol.q)
            S, E, W = F[1, :3, 3], F[2, :3, 3], F[wrist_row, :3, 3]
            assert above_line(S, W, E) == ("elbow up" in sol.branch), sol.branch
            # shoulder right: the wrist ahead of the shoulder along x1, left: behind it
            ahead = float((W - S) @ F[1, :3, 0]) > 0.0
            assert ahead == ("shoulder right" in sol.branch), sol.branch


def test_planar_elbow_up_is_counter_clockwise_of_the_wrist_line(tables, rng):
    table = tables["three_link_planar"]
    for q in sample_q(table, rng, 50):
        T = table.fk(q)
        for sol in STRUCTURES["three_link_planar"].solve(table, T):
            F = table.frames(sol.q)
            E, W = F[1, :2, 3], F[2, :2, 3]
            ccw = W[0] * E[1] - W[1] * E[0] > 0.0
            assert ccw == (sol.branch == "elbow up")
            assert (sol.q[1] < 0.0) == (sol.branch == "elbow up")


def test_wrist_no_flip_is_theta5_positive(tables, rng):
    table = tables["spherical_wrist"]
    for q in sample_q(table, rng, 50):
        result = cf.spherical_wrist(table, table.fk(q)[:3, :3])
        assert result.solution("wrist no-flip").q[1] > 0.0
        assert result.solution("wrist flip").q[1] < 0.0


# ----------------------------------------------------------------------------------------------
# Workspace boundary and unreachable targets
# ----------------------------------------------------------------------------------------------


def test_unreachable_targets_give_a_reason_and_no_solutions(tables):
    planar = tables["three_link_planar"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = cf.three_link_planar(planar, 2.0, 0.0, 0.0)  # p_W at 1.5 m, reach 1 m
        assert not result.reachable
        assert len(result) == 0
        assert list(result) == []
        assert "beyond the reach 1 m" in result.reason
        assert "1.5 m" in result.reason

        arm = tables["anthropomorphic_arm"]
        result = cf.anthropomorphic_arm(arm, [1.2, 0.9, 0.0])
        assert (result.reachable, result.solutions) == (False, ())
        assert result.reason == "target at distance 1.5 m is beyond the reach 1 m"

        puma = tables["puma560"]
        T = np.eye(4)
        T[:3, 3] = [0.05, 0.0, 0.9]  # wrist centre 0.05 m from the waist axis, d3 = 0.15005
        result = cf.puma560(puma, T)
        assert not result.reachable
        assert len(result) == 0
        assert "inside the shoulder offset 0.15005 m" in result.reason

        T = np.eye(4)
        T[:3, 3] = [2.0, 0.0, 0.672]
        result = cf.anthropomorphic_wrist(tables["anthropomorphic_wrist"], T)
        assert not result.reachable
        assert "beyond the reach 1 m" in result.reason


@pytest.mark.parametrize(
    ("scale", "reachable"), [(1.0, True), (1.0 + 1e-14, True), (1.0 + 1e-9, False)]
)
def test_fully_stretched_arm(tables, scale, reachable):
    """At the reach the cosine is 1 up to rounding: clipped (finite solutions) up to CLIP_TOL,
    unreachable beyond it."""
    arm = tables["anthropomorphic_arm"]
    p = arm.fk([0.3, 0.4, 0.0])[:3, 3] * scale
    result = cf.anthropomorphic_arm(arm, p)
    assert result.reachable is reachable
    if reachable:
        assert len(result) == 4
        assert "elbow singularity" in result.reason or scale == 1.0
        for sol in result:
            assert np.isfinite(sol.q).all()
            assert_close(arm.fk(sol.q)[:3, 3], p, POSE_TOL, what=sol.branch)

    planar = tables["three_link_planar"]
    T = planar.fk([0.3, 0.0, 0.0])
    T[:2, 3] *= scale
    result = cf.three_link_planar(planar, T[0, 3], T[1, 3], 0.3)
    assert result.reachable is reachable
    for sol in result:
        assert_close(planar.fk(sol.q)[:2, 3], T[:2, 3], POSE_TOL)


@pytest.mark.parametrize("name", ["anthropomorphic_wrist", "puma560"])
def test_stretched_six_joint_arms(tables, name):
    table = tables[name]
    phase = math.atan2(table.rows[3].d, table.rows[2].a) if name == "puma560" else -math.pi / 2
    q = np.array([0.2, 0.5, -phase, 0.3, 0.7, -0.4])  # theta3 + arg(u) = 0: forearm in line
    T = table.fk(q)
    result = STRUCTURES[name].solve(table, T)
    assert result.reachable
    assert len(result) == 8
    for sol in result:
        assert np.isfinite(sol.q).all()
        assert_close(table.fk(sol.q)[:3, :], T[:3, :], POSE_TOL, what=sol.branch)
    assert min(angle_distance(sol.q, q) for sol in result) < 1e-6  # sqrt(eps) conditioning


# ----------------------------------------------------------------------------------------------
# Singular targets
# ----------------------------------------------------------------------------------------------


def test_shoulder_singularity(tables):
    arm = tables["anthropomorphic_arm"]
    p = [0.0, 0.0, 0.6]
    result = cf.anthropomorphic_arm(arm, p)
    assert result.reachable
    assert "shoulder singularity" in result.reason
    assert result.branches == ("shoulder singular, elbow up", "shoulder singular, elbow down")
    for sol in result:
        assert sol.q[0] == 0.0
        assert_close(arm.fk(sol.q)[:3, 3], p, POSE_TOL, what=sol.branch)

    table = tables["anthropomorphic_wrist"]
    q = np.array([0.4, np.pi / 2, np.pi / 2, 0.3, 0.8, -1.1])  # a2 c2 + d4 s23 = 0
    T = table.fk(q)
    result = cf.anthropomorphic_wrist(table, T)
    assert result.reachable
    assert "shoulder singularity" in result.reason
    assert len(result) == 4
    for sol in result:
        assert sol.branch.startswith("shoulder singular")
        assert_close(table.fk(sol.q)[:3, :], T[:3, :], POSE_TOL, what=sol.branch)


def test_wrist_singularity(tables):
    wrist = tables["spherical_wrist"]
    R = wrist.fk([0.7, 0.0, 0.9])[:3, :3]  # theta5 = 0: only theta4 + theta6 = 1.6 defined
    result = cf.spherical_wrist(wrist, R)
    assert result.reachable
    assert "wrist singularity" in result.reason
    assert result.branches == ("wrist singular",)
    assert_close(result[0].q, [0.0, 0.0, 1.6], 1e-12)
    assert_close(wrist.fk(result[0].q)[:3, :3], R, POSE_TOL)

    R = wrist.fk([0.7, np.pi, 0.9])[:3, :3]  # theta5 = pi: only theta6 - theta4 defined
    result = cf.spherical_wrist(wrist, R)
    assert len(result) == 1
    assert result[0].q[0] == 0.0
    assert_close(wrist.fk(result[0].q)[:3, :3], R, POSE_TOL)

    for name in ("anthropomorphic_wrist", "puma560"):
        table = tables[name]
        q = np.array([0.3, 0.4, -0.5, 0.6, 0.0, 0.2])
        T = table.fk(q)
        result = STRUCTURES[name].solve(table, T)
        assert "wrist singularity" in result.reason
        # singular in this arm posture, not in the others (their z3 differ): 1 + 1 + 2 + 2
        singular = [sol for sol in result if sol.branch.endswith("wrist singular")]
        assert len(singular) >= 1
        assert len(result) == 8 - len(singular)
        assert min(angle_distance(sol.q[:3], q[:3]) for sol in singular) < 1e-9
        for sol in result:
            assert_close(table.fk(sol.q)[:3, :], T[:3, :], POSE_TOL, what=sol.branch)
        for sol in singular:
            assert sol.q[3] == 0.0


# ----------------------------------------------------------------------------------------------
# Bad tables, bad targets, the result types
# ----------------------------------------------------------------------------------------------


def test_bad_tables_raise_model_error_naming_row_and_field(tables):
    ur5 = pinmodel.load_dh("ur5")
    with pytest.raises(ModelError, match=r"expected 3 rows .* got 6"):
        cf.anthropomorphic_arm(ur5, [0.3, 0.0, 0.3])
    with pytest.raises(ModelError, match=r"link row 1 \(link1\): expected alpha = pi/2"):
        cf.puma560(replace(ur5, rows=(replace(ur5.rows[0], alpha=0.0), *ur5.rows[1:])), np.eye(4))
    arm = tables["anthropomorphic_arm"]
    offset_arm = replace(arm, rows=(arm.rows[0], replace(arm.rows[1], d=0.1), arm.rows[2]))
    with pytest.raises(ModelError, match=r"link row 2 .*: expected d = 0.0 .* got 0.1"):
        cf.anthropomorphic_arm(offset_arm, [0.5, 0, 0])
    with pytest.raises(ModelError, match=r"link row 1 \(link1\): expected alpha = 0"):
        cf.three_link_planar(tables["anthropomorphic_arm"], 0.5, 0.0, 0.0)
    with pytest.raises(ModelError, match=r"link row 3 \(link3\): expected a = 0.0 .* got 0.0203"):
        cf.anthropomorphic_wrist(tables["puma560"], np.eye(4))
    with pytest.raises(ModelError, match=r"link row 3 \(link3\): expected alpha = -pi/2"):
        cf.puma560(tables["anthropomorphic_wrist"], np.eye(4))
    with pytest.raises(ModelError, match=r"link row 1 \(link1\): expected alpha = -pi/2"):
        cf.spherical_wrist(tables["anthropomorphic_arm"], np.eye(3))
    with pytest.raises(ModelError, match="modified DH"):
        cf.puma560(pinmodel.load_dh("panda"), np.eye(4))
    planar = tables["three_link_planar"]
    prismatic = replace(
        planar,
        rows=(planar.rows[0], replace(planar.rows[1], joint_type="prismatic"), planar.rows[2]),
    )
    with pytest.raises(ModelError, match=r"link row 2 .*: expected a revolute joint"):
        cf.three_link_planar(prismatic, 0.5, 0.0, 0.0)
    no_a2 = replace(planar, rows=(planar.rows[0], replace(planar.rows[1], a=0.0), planar.rows[2]))
    with pytest.raises(ModelError, match=r"link row 2 .*: a must be non-zero"):
        cf.three_link_planar(no_a2, 0.5, 0.0, 0.0)
    with pytest.raises(ModelError, match="T_base must be a rotation about z"):
        cf.three_link_planar(
            replace(planar, T_base=spatial.transform(spatial.rot_x(0.1))), 0.5, 0.0, 0.0
        )


def test_bad_targets_raise_input_error(tables):
    with pytest.raises(InputError, match="finite"):
        cf.three_link_planar(tables["three_link_planar"], float("nan"), 0.0, 0.0)
    with pytest.raises(InputError, match="shape"):
        cf.anthropomorphic_arm(tables["anthropomorphic_arm"], [0.1, 0.2])
    with pytest.raises(InputError, match="rotation matrix"):
        cf.spherical_wrist(tables["spherical_wrist"], 2.0 * np.eye(3))
    T = np.eye(4)
    T[3, 0] = 1.0
    with pytest.raises(InputError, match="last row"):
        cf.puma560(tables["puma560"], T)


def test_result_types(tables):
    table = tables["puma560"]
    result = cf.puma560(table, table.fk(np.full(6, 0.3)))
    assert len(result) == len(result.solutions) == len(list(result)) == 8
    assert result[0] is result.solutions[0]
    assert result.solution("arm left, elbow down, wrist flip") is result[7]
    with pytest.raises(NotFoundError, match="arm right, elbow up, wrist no-flip"):
        result.solution("elbow sideways")
    with pytest.raises(FrozenInstanceError):
        result.reachable = False  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        result[0].q[0] = 1.0
    assert result.reason == ""
    # PUMA joint 2 spans -45..225 deg: a wrapped q may need + 2 pi to be inside the limits
    q = np.array([0.1, np.radians(200.0), -0.5, 0.2, 0.4, 0.1])
    sol = min(cf.puma560(table, table.fk(q)), key=lambda s: angle_distance(s.q, q))
    assert not sol.within_limits
    assert sol.q[1] == pytest.approx(np.radians(200.0) - 2 * np.pi)


def test_closed_form_does_not_import_pinocchio():
    tree = ast.parse(Path(cf.__file__).read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            imported.add(node.module.split(".")[0])
    assert "pinocchio" not in imported
    imported.discard("mutmut")  # mutation testing's trampolines (a copy of the module under test)
    allowed = {
        "__future__",
        "logging",
        "math",
        "collections",
        "dataclasses",
        "numpy",
        "pinmodel",
        "typing",
    }
    assert imported <= allowed
