"""The book's closed-form inverse kinematics: every solution, named and checked.

Siciliano, Sciavicco, Villani, Oriolo, *Robotics: Modelling, Planning and Control* (Springer
2009), sec. 2.12, and the PUMA 560 closed form of Paul and Zhang (IJRR 5(2), 1986) in the
standard-DH frames of Corke's Robotics Toolbox:

=========================  ====================================  =========  ===================
function                   structure (book)                      target     solutions
=========================  ====================================  =========  ===================
three_link_planar          three-link planar arm (2.12.1)        x, y, phi  2 (elbow)
anthropomorphic_arm        anthropomorphic arm (2.12.4)          p          4 (shoulder, elbow)
spherical_wrist            spherical wrist (2.12.5)              R          2 (wrist)
anthropomorphic_wrist      anthropomorphic arm + spherical       T          8
                           wrist, kinematic decoupling (2.12.2)
puma560                    PUMA 560 (shoulder offset d3,         T          8
                           forearm offset a3)
=========================  ====================================  =========  ===================

Conventions shared by every function:

* Lengths and twists come from the DH table, and each function first checks that the table has
  the structure its closed form is written for (standard DH, n revolute joints, the twists and
  the zero entries of the book's table), raising :class:`~pinmodel.errors.ModelError` that names
  the link row and the field otherwise.
* The target is the end-effector frame in the table's base frame b. The base and tool
  transforms are removed first, T_0^n = (T_b^0)^{-1} T_b^e (T_n^e)^{-1}, and the joint variables
  are q_i = theta_i - offset_i, wrapped to (-pi, pi].
* Every candidate is checked by direct kinematics (:meth:`~pinmodel.dh.DHTable.fk`); its residual,
  the largest entry of the difference with the target (metres and rotation-matrix entries alike), is
  the solution's ``error``. A candidate whose residual exceeds ``VERIFY_TOL`` times the robot's
  length scale is dropped with a debug log record and a note in the result's ``reason`` (it should
  not happen; it would be a bug).
* Branches are named after the arm's posture and returned in a fixed order: shoulder (or arm)
  right before left, elbow up before down, wrist no-flip before flip.
* An unreachable target gives ``IKResult((), False, reason)``; a cosine that leaves [-1, 1] by
  rounding only (by at most ``CLIP_TOL``) is clipped, so a fully stretched arm has finite
  solutions. Singular targets (shoulder, wrist) give a documented representative set, with the
  singularity named in ``reason``; at an elbow singularity (arm stretched or folded) the elbow-up
  and elbow-down solutions coincide and both are returned.

Pure NumPy: this module never imports Pinocchio, so it can cross-check the Pinocchio model.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinmodel import spatial
from pinmodel.dh.table import Convention, DHTable
from pinmodel.errors import InputError, ModelError, NotFoundError

__all__ = [
    "CLIP_TOL",
    "VERIFY_TOL",
    "IKResult",
    "IKSolution",
    "anthropomorphic_arm",
    "anthropomorphic_wrist",
    "branch_code",
    "puma560",
    "spherical_wrist",
    "three_link_planar",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]

_LOG = logging.getLogger(__name__)

CLIP_TOL = 1e-12
"""A cosine with 1 < |c| <= 1 + CLIP_TOL is rounding and is clipped to +-1 [-]."""

VERIFY_TOL = 1e-9
"""A candidate whose residual exceeds VERIFY_TOL * max(1, length scale [m]) is dropped [-]."""

_STRUCTURE_TOL = 1e-12
"""Tolerance of the structure checks: twists [rad] and entries that must be zero [m]."""

_SINGULAR_TOL = 1e-12
"""Shoulder singularity: wrist centre within _SINGULAR_TOL * reach of the joint-1 axis [-]."""

_TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IKSolution:
    """One inverse-kinematics solution.

    Attributes:
        q: Joint variables, shape (n,), each wrapped to (-pi, pi] [rad]; read-only.
        branch: Posture name, e.g. ``"shoulder right, elbow up, wrist no-flip"``.
        error: Residual of the solution by direct kinematics: the largest entry of
            |T(q) - T_target| over the entries the target constrains [m or -].
        within_limits: Whether ``q`` itself lies in the table's joint limits (a revolute joint
            whose range exceeds (-pi, pi] may reach the pose at q_i +- 2 pi instead).
    """

    q: FloatArray
    branch: str
    error: float
    within_limits: bool

    def __post_init__(self) -> None:
        q = np.array(self.q, dtype=np.float64)
        q.setflags(write=False)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "error", float(self.error))
        object.__setattr__(self, "within_limits", bool(self.within_limits))


@dataclass(frozen=True)
class IKResult:
    """All the closed-form solutions of one target.

    Iterating, indexing and ``len`` go over ``solutions``.

    Attributes:
        solutions: The solutions, in the order documented by the function that made them.
        reachable: False when the target is outside the workspace (then no solutions).
        reason: Why the target is unreachable, or the singularities met; empty otherwise.
    """

    solutions: tuple[IKSolution, ...]
    reachable: bool
    reason: str = ""

    def __len__(self) -> int:
        return len(self.solutions)

    def __iter__(self) -> Iterator[IKSolution]:
        return iter(self.solutions)

    def __getitem__(self, index: int) -> IKSolution:
        return self.solutions[index]

    @property
    def branches(self) -> tuple[str, ...]:
        """The branch names, in solution order."""
        return tuple(s.branch for s in self.solutions)

    def solution(self, branch: str) -> IKSolution:
        """The solution of a branch, by its name (``"arm right, elbow up, wrist no-flip"``) or
        by its configuration letters (roboticstoolbox's ``ikine_a`` codes, in any order and
        case: ``"run"``, ``"NUR"``): the first letter of each posture word, right/left,
        up/down, no-flip/flip, singular.

        Raises:
            NotFoundError: No solution has this branch (the message lists names and codes).
        """
        for s in self.solutions:
            if s.branch == branch:
                return s
        if isinstance(branch, str) and branch.isalpha():
            wanted = sorted(branch.lower())
            for s in self.solutions:
                if sorted(branch_code(s.branch)) == wanted:
                    return s
        listed = ", ".join(f"{b!r} ({branch_code(b)})" for b in self.branches)
        raise NotFoundError(f"no solution with branch {branch!r}; branches: {listed}")


def branch_code(branch: str) -> str:
    """The configuration letters of a branch name: ``"arm right, elbow up, wrist no-flip"``
    -> ``"run"`` (the first letter of each posture word after its joint group)."""
    return "".join(part.split()[-1][0] for part in branch.split(",") if part.strip())


# ----------------------------------------------------------------------------------------------
# Checks of the table and of the target
# ----------------------------------------------------------------------------------------------

_ANGLE_NAMES = {0.0: "0", math.pi / 2: "pi/2", -math.pi / 2: "-pi/2"}


def _angle_diff(a: float, b: float) -> float:
    return abs(math.remainder(a - b, _TWO_PI))


def _table_of(table: Any) -> Any:
    """The DHTable of a table, or of a Robot built from one (:attr:`Robot.dh`)."""
    dh = getattr(table, "dh", None)
    return dh if isinstance(dh, DHTable) else table


def _check_table(
    table: DHTable,
    func: str,
    structure: str,
    n: int,
    fixed: Sequence[dict[str, float]],
    nonzero: Sequence[tuple[int, str]] = (),
    positive: Sequence[tuple[int, str]] = (),
) -> None:
    """Raise ModelError unless ``table`` has the structure the closed form is written for.

    Args:
        fixed: Per row, the fields whose value is prescribed (``alpha`` compared modulo 2 pi).
        nonzero: (row, field) pairs, 1-based rows, that must not be zero.
        positive: (row, field) pairs that must be > 0 (the posture names assume it).
    """
    if not isinstance(table, DHTable):
        raise ModelError(
            f"{func}: expected a DHTable or a Robot built from one, got {type(table).__name__}"
        )
    where = f"{func}: table {table.name!r}"
    if table.convention is not Convention.STANDARD:
        raise ModelError(
            f"{where} is in {table.convention.value} DH; the closed form is written for the "
            f"{structure} in standard DH"
        )
    if table.n != n:
        raise ModelError(f"{where}: expected {n} rows (the {structure}), got {table.n}")
    for i, row in enumerate(table.rows, start=1):
        at = f"{where}, link row {i} ({row.name})"
        if not row.is_revolute:
            raise ModelError(f"{at}: expected a revolute joint, got {row.joint_type.value}")
        for key, expected in fixed[i - 1].items():
            value = float(getattr(row, key))
            if key == "alpha":
                bad = _angle_diff(value, expected) > _STRUCTURE_TOL
                shown = _ANGLE_NAMES.get(expected, repr(expected))
            else:
                bad = abs(value - expected) > _STRUCTURE_TOL
                shown = repr(expected)
            if bad:
                raise ModelError(f"{at}: expected {key} = {shown} (the {structure}), got {value!r}")
    for i, key in nonzero:
        value = float(getattr(table.rows[i - 1], key))
        if abs(value) <= _STRUCTURE_TOL:
            raise ModelError(
                f"{where}, link row {i} ({table.rows[i - 1].name}): {key} must be non-zero "
                f"for the closed form, got {value!r}"
            )
    for i, key in positive:
        value = float(getattr(table.rows[i - 1], key))
        if not value > _STRUCTURE_TOL:
            raise ModelError(
                f"{where}, link row {i} ({table.rows[i - 1].name}): {key} must be > 0 "
                f"(the posture names assume it), got {value!r}"
            )


def _as_finite(x: ArrayLike, shape: tuple[int, ...], name: str) -> FloatArray:
    try:
        arr = np.array(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected a numeric array of shape {shape}, got {x!r}") from exc
    if arr.shape != shape:
        raise InputError(f"{name}: expected shape {shape}, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise InputError(f"{name}: expected finite values, got {arr.tolist()}")
    return arr


def _as_rotation(R: ArrayLike, name: str) -> tuple[FloatArray, FloatArray]:
    """R as given, checked (R^T R = I within 1e-9, det R > 0), and the nearest rotation
    matrix U V^T of its SVD R = U S V^T (polar decomposition), which the closed forms solve:
    their solutions are verified tighter than a rounded R's 1e-9."""
    arr = _as_finite(R, (3, 3), name)
    if not spatial.is_rotation(arr, tol=1e-9):
        raise InputError(f"{name}: expected a rotation matrix (R^T R = I, det R = +1), got {arr}")
    U, _, Vt = np.linalg.svd(arr)
    return arr, U @ Vt


def _as_pose(T: ArrayLike, name: str = "T") -> tuple[FloatArray, FloatArray]:
    """T as given, checked, and T with the nearest rotation (see ``_as_rotation``)."""
    arr = _as_finite(T, (4, 4), name)
    if np.abs(arr[3] - [0.0, 0.0, 0.0, 1.0]).max() > 1e-12:
        raise InputError(f"{name}: last row must be [0, 0, 0, 1], got {arr[3].tolist()}")
    exact = arr.copy()
    exact[:3, :3] = _as_rotation(arr[:3, :3], f"{name}[:3, :3]")[1]
    exact[3] = (0.0, 0.0, 0.0, 1.0)
    return arr, exact


def _cos_sin(angle: float) -> tuple[float, float]:
    """cos and sin, exact (0, +-1) at multiples of pi/2 so that structural zeros stay zero."""
    quarter = angle / (math.pi / 2)
    k = round(quarter)
    if abs(quarter - k) * (math.pi / 2) <= _STRUCTURE_TOL:
        return ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))[k % 4]
    return math.cos(angle), math.sin(angle)


def _length_scale(table: DHTable) -> float:
    rows = sum(abs(row.a) + abs(row.d) for row in table.rows)
    ends = float(np.linalg.norm(table.T_base[:3, 3]) + np.linalg.norm(table.T_tool[:3, 3]))
    return max(1.0, rows + ends)


def _wrap(angle: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    w = math.remainder(angle, _TWO_PI)
    return math.pi if w <= -math.pi else w


def _clip_cos(c: float) -> float | None:
    """c clipped to [-1, 1] when it leaves it by rounding only, None when it is out."""
    if abs(c) <= 1.0:
        return c
    if abs(c) <= 1.0 + CLIP_TOL:
        return math.copysign(1.0, c)
    return None


# ----------------------------------------------------------------------------------------------
# Building the result: q from theta, verification by direct kinematics
# ----------------------------------------------------------------------------------------------

_Candidate = tuple[Sequence[float], str]


def _finish(
    table: DHTable,
    func: str,
    candidates: Sequence[_Candidate],
    residual: _Residual,
    notes: list[str],
) -> IKResult:
    offsets = [row.offset for row in table.rows]
    lower, upper = table.lower, table.upper
    tol = VERIFY_TOL * _length_scale(table) + residual.slack
    solutions = []
    dropped = 0
    for theta, branch in candidates:
        q = np.array([_wrap(t - o) for t, o in zip(theta, offsets, strict=True)])
        err = residual(table.fk(q))
        if not err <= tol:  # NaN does not pass either
            dropped += 1
            _LOG.debug(
                "%s: %s: branch %r dropped, residual %.3g > %.3g (q = %s)",
                func,
                table.name,
                branch,
                err,
                tol,
                q.tolist(),
            )
            continue
        ok = bool(np.all((q >= lower) & (q <= upper)))
        solutions.append(IKSolution(q, branch, err, ok))
    if dropped:
        notes.append(
            f"{dropped} candidate(s) dropped: residual by direct kinematics above {tol:.3g}"
        )
    if not solutions:
        return IKResult((), False, "; ".join(notes))
    return IKResult(tuple(solutions), True, "; ".join(notes))


class _Residual:
    """Largest entry of |T(q) - T_target| over the constrained entries of the user's target;
    ``slack`` is how far that target is from the exact one solved (a rounded rotation)."""

    def __init__(
        self, target: FloatArray, rows: slice, cols: slice, exact: FloatArray | None = None
    ) -> None:
        self.target = target
        self.rows = rows
        self.cols = cols
        self.slack = 0.0 if exact is None else self(exact)

    def __call__(self, T: FloatArray) -> float:
        diff = T[self.rows, self.cols] - self.target[self.rows, self.cols]
        return float(np.abs(diff).max())


# ----------------------------------------------------------------------------------------------
# The pieces: a two-link planar arm, a positioning arm, a spherical wrist
# ----------------------------------------------------------------------------------------------


def _two_link(
    a1: float, a2: float, x: float, y: float, s_signs: Sequence[float]
) -> list[tuple[float, float]]:
    """(theta1, theta2) of a two-link planar arm reaching (x, y), one per sign of s2.

    c2 = (x² + y² - a1² - a2²) / (2 a1 a2) (clipped by the caller's reach check),
    s2 = sign sqrt(1 - c2²), theta2 = atan2(s2, c2),
    theta1 = atan2((a1 + a2 c2) y - a2 s2 x, (a1 + a2 c2) x + a2 s2 y)
    (book sec. 2.12.1: s1 and c1 share the positive denominator x² + y², which atan2 ignores;
    at x = y = 0 atan2(0, 0) = 0 gives theta1 = 0).
    """
    c2 = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    c2 = min(1.0, max(-1.0, c2))
    s_abs = math.sqrt(max(0.0, 1.0 - c2 * c2))
    out = []
    for sign in s_signs:
        s2 = sign * s_abs
        k1 = a1 + a2 * c2
        k2 = a2 * s2
        out.append((math.atan2(k1 * y - k2 * x, k1 * x + k2 * y), math.atan2(s2, c2)))
    return out


def _reach_reason(what: str, distance: float, r_min: float, r_max: float) -> str:
    if distance > r_max:
        return f"{what} at distance {distance:.6g} m is beyond the reach {r_max:.6g} m"
    return f"{what} at distance {distance:.6g} m is inside the inner reach {r_min:.6g} m"


@dataclass(frozen=True)
class _Arm:
    """A positioning arm with a1 = 0, alpha1 = pi/2, alpha2 = 0, a2 > 0.

    With the wrist point w in frame 3, let v = Rx(alpha3) w. In the arm plane (frame 1's x-y
    plane) the wrist is X + iY = e^{i theta2} (a2 + e^{i theta3} u), u = (a3 + v_x) + i v_y, and
    it sits h = d2 + d3 + v_z off that plane along z1; in frame 0,
    p = Rz(theta1) [X, -h, d1 + Y].
    """

    d1: float
    a2: float
    h: float
    forearm: float  # |u| [m]
    phase: float  # arg u [rad]

    @classmethod
    def of(cls, table: DHTable, wrist_point: ArrayLike) -> _Arm:
        """The arm of the table's first three rows; ``wrist_point`` in frame 3 [m]."""
        w = [float(v) for v in np.asarray(wrist_point, dtype=np.float64)]
        r1, r2, r3 = table.rows[:3]
        c, s = _cos_sin(r3.alpha)
        v = (w[0], c * w[1] - s * w[2], s * w[1] + c * w[2])
        ux, uy = r3.a + v[0], v[1]
        forearm = math.hypot(ux, uy)
        if forearm <= _STRUCTURE_TOL:
            raise ModelError(
                f"table {table.name!r}: the forearm (from joint 3 to the wrist point) has zero "
                "length in the plane of the arm; the closed form needs it non-zero"
            )
        return cls(r1.d, r2.a, r2.d + r3.d + v[2], forearm, math.atan2(uy, ux))

    def solve(self, p: FloatArray, arm: str, point: str) -> tuple[list[_Candidate], list[str], str]:
        """Candidates (theta1, theta2, theta3), notes, and a reason ("" when reachable) for the
        point ``p`` in frame 0 (named ``point`` in the messages).

        theta1 = atan2(p_y, p_x) - atan2(-h, +-rho), rho = sqrt(p_x² + p_y² - h²) (right: +,
        left: -); then the two-link arm (a2, |u|) on (X, Y) = (+-rho, p_z - d1), and
        theta3 = theta3' - arg u. Right ("facing the target") has the wrist ahead of the
        shoulder in the arm plane (X >= 0), left reaches back over it (X <= 0). Elbow up has the
        elbow above the shoulder-wrist line: sin(theta3') < 0 on the right, > 0 on the left.
        """
        px, py, pz = (float(v) for v in p)
        notes: list[str] = []
        reach = self.a2 + self.forearm
        tol = _SINGULAR_TOL * max(reach, abs(self.h))
        r = math.hypot(px, py)
        Y = pz - self.d1
        if abs(self.h) <= tol and r <= tol:
            notes.append(
                f"shoulder singularity: the {point} is on the joint-1 axis (p_x = p_y = 0), "
                "theta1 is arbitrary; the representative solutions with theta1 = 0 are returned"
            )
            shoulders = [("shoulder singular", 0.0, px, -1.0)]
        else:
            if r < abs(self.h):
                if abs(self.h) - r > tol:
                    return (
                        [],
                        notes,
                        f"{point} at distance {r:.6g} m from the joint-1 axis is inside "
                        f"the shoulder offset {abs(self.h):.6g} m",
                    )
                rho = 0.0
            else:
                rho = math.sqrt((r - abs(self.h)) * (r + abs(self.h)))
            if rho == 0.0:
                notes.append(
                    f"the {point} is on the shoulder-offset cylinder: the right and left "
                    "solutions coincide"
                )
            base = math.atan2(py, px)
            shoulders = [
                (f"{arm} right", base - math.atan2(-self.h, rho), rho, -1.0),
                (f"{arm} left", base - math.atan2(-self.h, -rho), -rho, 1.0),
            ]
        distance = math.hypot(shoulders[0][2], Y)
        r_min = abs(self.a2 - self.forearm)
        c = (distance * distance - self.a2**2 - self.forearm**2) / (2.0 * self.a2 * self.forearm)
        if _clip_cos(c) is None:
            return [], notes, _reach_reason(point, distance, r_min, reach)
        if abs(c) >= 1.0:
            notes.append("elbow singularity (arm stretched or folded): elbow up and down coincide")
        candidates: list[_Candidate] = []
        for name, theta1, X, up_sign in shoulders:
            pairs = _two_link(self.a2, self.forearm, X, Y, (up_sign, -up_sign))
            for elbow, (theta2, theta3p) in zip(("elbow up", "elbow down"), pairs, strict=True):
                candidates.append(((theta1, theta2, theta3p - self.phase), f"{name}, {elbow}"))
        return candidates, notes, ""


def _wrist(R: FloatArray, sigma: float) -> tuple[list[tuple[tuple[float, float, float], str]], str]:
    """(theta4, theta5, theta6) of a spherical wrist from R_3^6, and a singularity note.

    With alpha4 = -alpha5 = +-pi/2 and alpha6 = 0, R_3^6 = Rz(theta4) Ry(sigma theta5)
    Rz(theta6), sigma = -sin(alpha4) (+1 for the book's wrist, -1 for the PUMA's): ZYZ Euler
    angles (book sec. 2.12.5 with eqs. 2.19-2.20, :func:`pinmodel.spatial.rot_to_euler_zyz`).
    No-flip is the ZYZ branch theta in (0, pi), flip theta in (-pi, 0) (theta4 + pi,
    theta6 + pi). Singular (sqrt(r13² + r23²) <= spatial.SINGULAR_TOL): one solution,
    theta4 = 0, theta5 = 0 or sigma pi, theta6 = the whole rotation about z.
    """
    if math.hypot(float(R[0, 2]), float(R[1, 2])) <= spatial.SINGULAR_TOL:
        phi, theta, psi = spatial.rot_to_euler_zyz(R)
        which = "theta4 + theta6" if theta == 0.0 else "theta4 - theta6"
        note = (
            f"wrist singularity: theta5 = {'0' if theta == 0.0 else 'pi'} (z6 parallel to z3), "
            f"only {which} is defined; theta4 = 0 is returned"
        )
        return [((phi, sigma * theta, psi), "wrist singular")], note
    out = []
    for branch, name in ((1, "wrist no-flip"), (2, "wrist flip")):
        phi, theta, psi = spatial.rot_to_euler_zyz(R, branch)
        out.append(((phi, sigma * theta, psi), name))
    return out, ""


# ----------------------------------------------------------------------------------------------
# The book's structures
# ----------------------------------------------------------------------------------------------

_PI_2 = math.pi / 2


def three_link_planar(table: Any, p_x: float, p_y: float, phi: float) -> IKResult:
    """Inverse kinematics of the three-link planar arm (book sec. 2.12.1): 2 solutions.

    Structure (book Table 2.1): three revolute joints, alpha_i = 0, a1 != 0, a2 != 0 (the d_i
    only shift the plane of motion along z). T_base and T_tool must be planar (a rotation about
    z and any translation); the target is the pose of the end-effector frame in the base frame.

    phi = theta1 + theta2 + theta3; the wrist point p_W = [p_x - a3 c_phi, p_y - a3 s_phi] is
    reached by links 1-2::

        c2 = (p_Wx² + p_Wy² - a1² - a2²) / (2 a1 a2),  s2 = +-sqrt(1 - c2²),
        theta2 = atan2(s2, c2),
        theta1 = atan2((a1 + a2 c2) p_Wy - a2 s2 p_Wx, (a1 + a2 c2) p_Wx + a2 s2 p_Wy),
        theta3 = phi - theta1 - theta2

    (after removing the base and tool transforms).

    Order: "elbow up" (theta2 in (-pi, 0]: for a1, a2 > 0 the elbow lies counter-clockwise of
    the base-to-wrist line, above it for a target to the right), then "elbow down" (theta2 in
    [0, pi]). Singular cases: at |p_W| = |a1| +- |a2| the two coincide (both returned); at
    p_W = 0 (possible only for |a1| = |a2|) theta1 is arbitrary and 0 is returned.

    Args:
        table: The DH table.
        p_x: x of the end-effector origin in the base frame [m].
        p_y: y of the end-effector origin in the base frame [m].
        phi: Angle of x_e from x_b about z_b [rad].

    Returns:
        The solutions; residual over x, y, cos(phi), sin(phi).

    Raises:
        ModelError: The table is not a three-link planar arm.
        InputError: A target value is not finite.
    """
    func = "three_link_planar"
    zero_twist = {"alpha": 0.0}
    table = _table_of(table)
    _check_table(
        table,
        func,
        "three-link planar arm (book Table 2.1)",
        3,
        [zero_twist] * 3,
        nonzero=[(1, "a"), (2, "a")],
    )
    for what, T_end in (("T_base", table.T_base), ("T_tool", table.T_tool)):
        # the z axis itself: 1 - R[2, 2] grows only with the square of a tilt
        if np.abs(T_end[:3, 2] - (0.0, 0.0, 1.0)).max() > _STRUCTURE_TOL:
            raise ModelError(
                f"{func}: table {table.name!r}: {what} must be a rotation about z (planar), "
                f"got its z axis {[float(v) for v in T_end[:3, 2]]}"
            )
    x, y, angle = (float(v) for v in _as_finite([p_x, p_y, phi], (3,), "(p_x, p_y, phi)"))
    target = spatial.transform(spatial.rot_z(angle), [x, y, 0.0])
    T_03 = (
        spatial.transform_inverse(table.T_base) @ target @ spatial.transform_inverse(table.T_tool)
    )
    phi3 = math.atan2(T_03[1, 0], T_03[0, 0])
    a1, a2, a3 = (row.a for row in table.rows)
    wx = T_03[0, 3] - a3 * math.cos(phi3)
    wy = T_03[1, 3] - a3 * math.sin(phi3)
    distance = math.hypot(wx, wy)
    r_min, r_max = abs(abs(a1) - abs(a2)), abs(a1) + abs(a2)
    c2 = (distance * distance - a1 * a1 - a2 * a2) / (2.0 * a1 * a2)
    if _clip_cos(c2) is None:
        reason = _reach_reason(
            "wrist point p_W = p - a3 [cos phi, sin phi]", distance, r_min, r_max
        )
        return IKResult((), False, reason)
    notes = []
    if abs(c2) >= 1.0:
        notes.append(
            "elbow singularity (links 1-2 stretched or folded): elbow up and down coincide"
        )
    if distance <= _SINGULAR_TOL * r_max:
        notes.append("wrist point on the joint-1 axis: theta1 is arbitrary, theta1 = 0 returned")
    candidates: list[_Candidate] = []
    for name, (theta1, theta2) in zip(
        ("elbow up", "elbow down"), _two_link(a1, a2, wx, wy, (-1.0, 1.0)), strict=True
    ):
        candidates.append(((theta1, theta2, phi3 - theta1 - theta2), name))
    # x, y and the first column's x, y entries (cos phi, sin phi) of the pose
    residual = _Residual(target, slice(0, 2), slice(0, 4, 3))
    return _finish(table, func, candidates, residual, notes)


def anthropomorphic_arm(table: Any, p: ArrayLike) -> IKResult:
    """Inverse kinematics of the anthropomorphic arm (book sec. 2.12.4): 4 solutions.

    Structure (book Table 2.3): a1 = 0, alpha1 = pi/2; alpha2 = 0, d2 = 0, a2 > 0; alpha3 = 0,
    d3 = 0, a3 != 0 (d1 is a base height and is allowed). The target is the position of the
    end-effector origin in the base frame; a T_tool translation t extends the forearm (its x, y)
    or offsets the wrist point from the arm plane (its z, then handled like the PUMA's shoulder
    offset). With the base removed, p = [c1 (a2 c2 + a3 c23), s1 (a2 c2 + a3 c23),
    d1 + a2 s2 + a3 s23]::

        c3 = (p_x² + p_y² + (p_z - d1)² - a2² - a3²) / (2 a2 a3),  s3 = +-sqrt(1 - c3²),
        theta3 = atan2(s3, c3),
        theta1 = atan2(p_y, p_x) (right) or atan2(-p_y, -p_x) (left),
        theta2 = atan2((a2 + a3 c3) Y - a3 s3 X, (a2 + a3 c3) X + a3 s3 Y),

    X = +-sqrt(p_x² + p_y²), Y = p_z - d1.

    Order: "shoulder right, elbow up", "shoulder right, elbow down", "shoulder left, elbow up",
    "shoulder left, elbow down". Right is theta1 = atan2(p_y, p_x), facing the target (the
    book's theta1,I); left is theta1 + pi, reaching back over the shoulder. Elbow up has the
    elbow above the line from the shoulder to the target (theta3 < 0 on the right, > 0 on the
    left).

    Shoulder singularity (p_x = p_y = 0, no tool z offset): infinitely many solutions; the two
    with theta1 = 0, "shoulder singular, elbow up/down" (elbow named by the shoulder-right rule,
    sign of theta3), are returned and ``reason`` says so.

    Args:
        table: The DH table.
        p: End-effector position in the base frame, shape (3,) [m].

    Returns:
        The solutions; residual over the position.

    Raises:
        ModelError: The table is not an anthropomorphic arm.
        InputError: p is not a finite (3,) array.
    """
    func = "anthropomorphic_arm"
    table = _table_of(table)
    _check_table(
        table,
        func,
        "anthropomorphic arm (book Table 2.3)",
        3,
        [{"a": 0.0, "alpha": _PI_2}, {"alpha": 0.0, "d": 0.0}, {"alpha": 0.0, "d": 0.0}],
        nonzero=[(3, "a")],
        positive=[(2, "a")],
    )
    p_b = _as_finite(p, (3,), "p")
    p_0 = spatial.apply(spatial.transform_inverse(table.T_base), p_b)
    arm = _Arm.of(table, table.T_tool[:3, 3])
    candidates, notes, reason = arm.solve(p_0, "shoulder", "target")
    if reason:
        return IKResult((), False, reason)
    target = spatial.transform(None, p_b)
    return _finish(table, func, candidates, _Residual(target, slice(0, 3), slice(3, 4)), notes)


def spherical_wrist(table: Any, R: ArrayLike) -> IKResult:
    """Inverse kinematics of the spherical wrist (book sec. 2.12.5): 2 solutions.

    Structure (book Table 2.4, rows 4-6 there, 1-3 here): a_i = 0, alpha = (-pi/2, pi/2, 0),
    d4 = d5 = 0 (d6 allowed). The target is the orientation of the end-effector frame in the
    base frame; R_3^6 = (R_b^3)^T R (R_6^e)^T with the table's base and tool rotations, and
    R_3^6 = Rz(theta4) Ry(theta5) Rz(theta6) are ZYZ Euler angles::

        theta5 in (0, pi) ("wrist no-flip"):
            theta4 = atan2(a_y, a_x), theta5 = atan2(sqrt(a_x² + a_y²), a_z),
            theta6 = atan2(s_z, -n_z);
        theta5 in (-pi, 0) ("wrist flip"):
            theta4 = atan2(-a_y, -a_x), theta5 = atan2(-sqrt(a_x² + a_y²), a_z),
            theta6 = atan2(-s_z, n_z)

    (n, s, a the columns of R_3^6; theta5 and theta6 are read from Rz(-theta4) R_3^6, which is
    accurate as sin(theta5) -> 0, see :func:`pinmodel.spatial.rot_to_euler_zyz`).

    Order: "wrist no-flip", "wrist flip". Singular (z6 parallel to z3, theta5 = 0 or pi): one
    solution "wrist singular" with theta4 = 0 and theta6 the whole rotation about z3
    (theta4 + theta6, or theta6 - theta4 at pi); ``reason`` says so.

    Args:
        table: The DH table.
        R: End-effector orientation in the base frame, shape (3, 3); a matrix within 1e-9 of
            orthonormal is solved as its nearest rotation matrix (polar decomposition), and
            ``error`` is measured against R as given.

    Returns:
        The solutions; residual over the rotation matrix.

    Raises:
        ModelError: The table is not a spherical wrist.
        InputError: R is not a finite rotation matrix.
    """
    func = "spherical_wrist"
    table = _table_of(table)
    _check_table(
        table,
        func,
        "spherical wrist (book Table 2.4)",
        3,
        [
            {"a": 0.0, "alpha": -_PI_2, "d": 0.0},
            {"a": 0.0, "alpha": _PI_2, "d": 0.0},
            {"a": 0.0, "alpha": 0.0},
        ],
    )
    R_given, R_be = _as_rotation(R, "R")
    R_36 = table.T_base[:3, :3].T @ R_be @ table.T_tool[:3, :3].T
    wrist, note = _wrist(R_36, 1.0)
    target = spatial.transform(R_given)
    residual = _Residual(target, slice(0, 3), slice(0, 3), spatial.transform(R_be))
    return _finish(table, func, wrist, residual, [note] if note else [])


def _decoupled(table: DHTable, func: str, T: ArrayLike, arm_word: str) -> IKResult:
    """Kinematic decoupling (book sec. 2.12.2) for the two six-joint structures."""
    T_given, T_be = _as_pose(T)
    T_06 = spatial.transform_inverse(table.T_base) @ T_be @ spatial.transform_inverse(table.T_tool)
    rows = table.rows
    p_w = T_06[:3, 3] - rows[5].d * T_06[:3, 2]  # p_W = p_e - d6 a_e
    arm = _Arm.of(table, (0.0, 0.0, rows[3].d))  # the wrist centre is frame 4's origin
    arm_candidates, notes, reason = arm.solve(p_w, arm_word, "wrist centre")
    if reason:
        return IKResult((), False, reason)
    sigma = -_cos_sin(rows[3].alpha)[1]
    candidates: list[_Candidate] = []
    wrist_note = ""
    for theta_arm, arm_name in arm_candidates:
        q_arm = [t - row.offset for t, row in zip(theta_arm, rows[:3], strict=True)]
        R_03 = (table.A(1, q_arm[0]) @ table.A(2, q_arm[1]) @ table.A(3, q_arm[2]))[:3, :3]
        wrist, note = _wrist(R_03.T @ T_06[:3, :3], sigma)
        wrist_note = wrist_note or note
        for theta_wrist, wrist_name in wrist:
            candidates.append(((*theta_arm, *theta_wrist), f"{arm_name}, {wrist_name}"))
    if wrist_note:
        notes.append(wrist_note)
    residual = _Residual(T_given, slice(0, 3), slice(0, 4), T_be)
    return _finish(table, func, candidates, residual, notes)


def anthropomorphic_wrist(table: Any, T: ArrayLike) -> IKResult:
    """Anthropomorphic arm with spherical wrist by kinematic decoupling (book sec. 2.12.2,
    2.12.4, 2.12.5): up to 8 solutions.

    Structure (book Table 2.6): a1 = 0, alpha1 = pi/2; alpha2 = 0, d2 = 0, a2 > 0; a3 = 0,
    alpha3 = pi/2, d3 = 0; a4 = 0, alpha4 = -pi/2, d4 != 0; a5 = 0, alpha5 = pi/2, d5 = 0;
    a6 = 0, alpha6 = 0 (d1 and d6 allowed).

    With the base and tool removed, the wrist centre p_W = p_e - d6 a_e (a_e = z6) fixes the arm:
    p_W = [c1 (a2 c2 + d4 s23), s1 (a2 c2 + d4 s23), d1 + a2 s2 - d4 c23], the anthropomorphic
    arm of :func:`anthropomorphic_arm` with forearm d4 and theta3 - pi/2 in place of theta3
    (4 solutions); for each, R_3^6 = (R_0^3)^T R_e gives the wrist (:func:`spherical_wrist`,
    2 solutions).

    Order (8): shoulder right/left, then elbow up/down, then wrist no-flip/flip, e.g.
    "shoulder right, elbow up, wrist no-flip", "shoulder right, elbow up, wrist flip",
    "shoulder right, elbow down, wrist no-flip", ... Postures as in :func:`anthropomorphic_arm`
    (elbow up: the elbow above the line from the shoulder to the wrist centre) and
    :func:`spherical_wrist` (no-flip: theta5 in (0, pi)). At a shoulder singularity (p_W on the
    joint-1 axis) the 4 solutions with theta1 = 0 ("shoulder singular, ..."), at a wrist
    singularity (theta5 = 0) one wrist solution per arm solution ("..., wrist singular",
    theta4 = 0) are returned; ``reason`` names the singularity.

    Args:
        table: The DH table.
        T: End-effector pose in the base frame, shape (4, 4); a rotation part within 1e-9
            of orthonormal is solved as its nearest rotation matrix (polar decomposition), and
            ``error`` is measured against T as given.

    Returns:
        The solutions; residual over the position and the rotation matrix.

    Raises:
        ModelError: The table is not the book's anthropomorphic arm with spherical wrist.
        InputError: T is not a finite homogeneous transform.
    """
    func = "anthropomorphic_wrist"
    table = _table_of(table)
    _check_table(
        table,
        func,
        "anthropomorphic arm with spherical wrist (book Table 2.6)",
        6,
        [
            {"a": 0.0, "alpha": _PI_2},
            {"alpha": 0.0, "d": 0.0},
            {"a": 0.0, "alpha": _PI_2, "d": 0.0},
            {"a": 0.0, "alpha": -_PI_2},
            {"a": 0.0, "alpha": _PI_2, "d": 0.0},
            {"a": 0.0, "alpha": 0.0},
        ],
        nonzero=[(4, "d")],
        positive=[(2, "a")],
    )
    return _decoupled(table, func, T, "shoulder")


def puma560(table: Any, T: ArrayLike) -> IKResult:
    """Inverse kinematics of the PUMA 560 (Paul and Zhang, IJRR 5(2) 1986, in the standard-DH
    frames of Corke's Robotics Toolbox, robots/puma560.toml): up to 8 solutions.

    Structure: a1 = 0, alpha1 = pi/2 (d1, the shoulder height, allowed); alpha2 = 0, a2 > 0
    (d2 allowed); alpha3 = -pi/2 (a3, the forearm offset, and d3, the shoulder offset,
    allowed); a4 = 0, alpha4 = pi/2, d4 != 0; a5 = 0, alpha5 = -pi/2, d5 = 0; a6 = 0,
    alpha6 = 0 (d6 allowed).

    Kinematic decoupling as in :func:`anthropomorphic_wrist`. The wrist centre, frame 4's origin,
    is h = d2 + d3 off the arm plane, so with r² = p_Wx² + p_Wy²::

        theta1 = atan2(p_Wy, p_Wx) + asin(h / r)        (arm right)
        theta1 = atan2(p_Wy, p_Wx) + pi - asin(h / r)   (arm left)

    and in the arm plane, (X, Y) = (+-sqrt(r² - h²), p_Wz - d1), a two-link arm with upper arm
    a2 and forearm u = a3 + i d4 (length sqrt(a3² + d4²)) gives theta2 and theta3 + atan2(d4,
    a3). The wrist is R_3^6 = Rz(theta4) Ry(-theta5) Rz(theta6) (alpha4 = +pi/2), ZYZ Euler
    angles with theta5 = -theta.

    Order (8): arm right/left, elbow up/down, wrist no-flip/flip, named like Corke's
    ``ikine_a`` configuration letters: "arm right, elbow up, wrist no-flip" is ``"run"``,
    "arm left, elbow down, wrist flip" is ``"ldf"``. No-flip is the ZYZ branch theta in (0, pi),
    i.e. theta5 <= 0 with these frames. A wrist centre closer to the joint-1 axis than |h| is
    unreachable; at r = |h| right and left coincide; at a wrist singularity (theta5 = 0) one
    wrist solution per arm solution ("..., wrist singular", theta4 = 0) is returned.

    Args:
        table: The DH table (``pinmodel.load_dh("puma560")``), or a Robot built from it.
        T: End-effector pose in the base frame, shape (4, 4); a rotation part within 1e-9
            of orthonormal is solved as its nearest rotation matrix (polar decomposition), and
            ``error`` is measured against T as given.

    Returns:
        The solutions; residual over the position and the rotation matrix.

    Raises:
        ModelError: The table does not have the PUMA 560's structure.
        InputError: T is not a finite homogeneous transform.
    """
    func = "puma560"
    table = _table_of(table)
    _check_table(
        table,
        func,
        "PUMA 560 (Corke's standard DH)",
        6,
        [
            {"a": 0.0, "alpha": _PI_2},
            {"alpha": 0.0},
            {"alpha": -_PI_2},
            {"a": 0.0, "alpha": _PI_2},
            {"a": 0.0, "alpha": -_PI_2, "d": 0.0},
            {"a": 0.0, "alpha": 0.0},
        ],
        nonzero=[(4, "d")],
        positive=[(2, "a")],
    )
    return _decoupled(table, func, T, "arm")
