"""URDF -> DH: the DH table (standard or modified) of a serial chain, with its dynamics.

The joint axes of the URDF at q = 0 are lines in the base frame: a point o_i and a unit
direction u_i per joint (the direction of the joint's positive motion, so the table's q is the
URDF's q). The DH frames are built on the common normals of consecutive lines, with these
choices where the geometry leaves one free:

* **skew lines**: the common normal is unique; x runs along it from line i to line i+1;
* **intersecting lines** (a = 0): the origin is their intersection and x = u_i x u_(i+1)
  (so alpha is in (0, pi));
* **parallel lines**: the common normal through the previous frame's origin on line i (so the
  row's d is 0), or, for the first joint, through the base origin's projection on line 1;
* **coincident lines**: x keeps the previous frame's x (made perpendicular to the axis);
* **a prismatic joint's line** passes through its URDF joint origin (only its direction
  matters to the motion);
* **frame 0** (standard) lies on line 1 at the foot of the first common normal, with x_0 = x_1,
  so that d_1 = 0 and theta_1's offset is 0; in the modified convention frame 0 is frame 1 at
  q = 0 (a_0 = alpha_0 = d_1 = 0);
* **frame n** has z_n along line n and x_n = x_(n-1); in the standard convention its origin is
  the end effector's projection on line n (d_n carries the flange distance), in the modified
  one the foot of the last common normal (d_n = 0).

What the DH frames do not carry goes into the base transform T_b^0 (DH frame 0 in the URDF's
base frame) and the tool transform T_n^e (the end-effector frame in DH frame n).

Dynamics: each body of the chain (a link and the fixed links folded into it, as Pinocchio
builds it) is expressed in its DH frame: mass, centre of mass and inertia about the centre of
mass. Friction comes from ``<dynamics damping friction>`` (asymmetric Coulomb friction from
``<pinmodel><friction>``), limits from ``<limit>``, motors from
the ``<pinmodel>`` extension (k_r and I_m when given, else the armature as I_m with k_r = 1).
Continuous joints (about any axis) become revolute rows in [-2 pi, 2 pi]. A ``<mimic>``
joint on the chain is refused (a DH row is an independent joint variable: the table would
free the follower); lock it. A locked joint's value must lie within its ``<limit>``.
Meshes and visuals are not part of a DH table (:func:`pinmodel.urdf.dh_to_urdf` draws
generated geometry for the result).
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pinmodel.dh.table import (
    Convention,
    DHRow,
    DHTable,
    Friction,
    JointLimits,
    JointType,
    Motor,
    dh_modified,
    dh_standard,
)
from pinmodel.errors import InputError, ModelError, NonPhysicalInertiaWarning
from pinmodel.inertia import MassProperties

__all__ = ["STATED_CHOICES", "UrdfToDH", "convert"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
_PARALLEL = 1e-9  # |u_i x u_(i+1)| below this: parallel axes
_ON_LINE = 1e-9  # [m] distances below this: the lines meet, or coincide
_EXACT = 1e-12  # an existing frame is kept as a DH frame only when it is one to rounding
_NAME = re.compile(r"[^A-Za-z0-9_\-]")


@dataclass(frozen=True)
class _Line:
    point: FloatArray
    direction: FloatArray
    prismatic: bool


@dataclass(frozen=True)
class UrdfToDH:
    """The result of :func:`convert`: the table and what the conversion chose.

    Attributes:
        table: The :class:`~pinmodel.dh.DHTable`.
        notes: One line per choice or approximation, for the file's comments (parallel and
            intersecting axes met, renamed names, defaults used).
    """

    table: DHTable
    notes: tuple[str, ...]
    robot: Any = None
    """The URDF robot the table was read from (its chain, locked joints removed)."""


STATED_CHOICES = {
    "standard": (
        "z_(i-1) along joint i's axis, in the URDF's positive direction (q is the URDF's q)",
        "a URDF frame that already is a valid DH frame of its link is kept (frame<i> of a "
        "table written by dh2urdf, or the end effector for frame n)",
        "otherwise x_i along the common normal from axis i to axis i+1 (a_i >= 0); for "
        "intersecting axes x_i = z_(i-1) x z_i; for parallel axes the normal through O_(i-1) "
        "(d_i = 0); for coincident axes x_i = x_(i-1)",
        "frame 0 on joint 1's axis at the projection of the base origin, x_0 the base's x "
        "made perpendicular to the axis; the rest in [base]",
        "frame n: x_n along the common normal of joint n's axis and the end effector's z; "
        "the end effector's projection on the axis when they coincide (d_n = flange "
        "distance); the rest in [tool]",
        "a prismatic joint's axis passes through its URDF joint origin",
    ),
    "modified": (
        "z_i along joint i's axis, in the URDF's positive direction (q is the URDF's q)",
        "a URDF frame that already is a valid DH frame of its link is kept",
        "otherwise x_i along the common normal from axis i to axis i+1 (a_i >= 0), its foot "
        "on axis i the origin of frame i; intersecting axes: x_i = z_i x z_(i+1); parallel "
        "axes: the normal through the point where x_(i-1) meets axis i (d_i = 0)",
        "frame 0 at the projection of the base origin on joint 1's axis, x_0 the base's x "
        "made perpendicular to it (a_0 = alpha_0 = 0); the rest in [base]",
        "frame n on joint n's axis where x_(n-1) meets it, x_n = x_(n-1); the rest in [tool]",
        "a prismatic joint's axis passes through its URDF joint origin",
    ),
}
"""The conversion's choices, per convention, as the output file states them."""


def _frame(origin: FloatArray, z: FloatArray, x: FloatArray) -> FloatArray:
    T = np.eye(4)
    T[:3, 0], T[:3, 2] = x, z
    T[:3, 1] = np.cross(z, x)
    T[:3, 3] = origin
    return T


def _perpendicular(x: FloatArray, u: FloatArray) -> FloatArray:
    """x made perpendicular to the unit u and normalised (another axis if x is along u)."""
    v = x - np.dot(x, u) * u
    if np.linalg.norm(v) < 1e-9:
        for e in np.eye(3):
            v = e - np.dot(e, u) * u
            if np.linalg.norm(v) > 0.5:
                break
    return np.asarray(v / np.linalg.norm(v), dtype=np.float64)


def _project(p: FloatArray, line: _Line) -> FloatArray:
    return np.asarray(
        line.point + np.dot(p - line.point, line.direction) * line.direction, dtype=np.float64
    )


def _common_normal(
    a: _Line, b: _Line, start: FloatArray, x_prev: FloatArray, name: str, notes: list[str]
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(foot on a, foot on b, x from a to b) of the common normal of two lines."""
    u, v = a.direction, b.direction
    n = np.cross(u, v)
    if np.linalg.norm(n) < _PARALLEL:  # parallel: the normal through `start` (on line a)
        foot_a = _project(start, a)
        foot_b = _project(foot_a, b)
        gap = foot_b - foot_a
        if np.linalg.norm(gap) < _ON_LINE:
            notes.append(f"{name}: coincident axes; x kept from the previous frame")
            return foot_a, foot_a, _perpendicular(x_prev, u)
        notes.append(f"{name}: parallel axes; the common normal through the previous origin")
        return foot_a, foot_b, gap / np.linalg.norm(gap)
    # skew or intersecting: solve for the closest points a.point + s u, b.point + t v
    w = a.point - b.point
    uv = float(np.dot(u, v))
    denom = 1.0 - uv * uv
    s = (uv * np.dot(w, v) - np.dot(w, u)) / denom
    t = (np.dot(w, v) - uv * np.dot(w, u)) / denom
    foot_a, foot_b = a.point + s * u, b.point + t * v
    gap = foot_b - foot_a
    if np.linalg.norm(gap) < _ON_LINE:
        notes.append(f"{name}: intersecting axes (a = 0); x = z_prev x z")
        return foot_a, foot_a, n / np.linalg.norm(n)
    return foot_a, foot_b, gap / np.linalg.norm(gap)


def _on_line(p: FloatArray, line: _Line, tol: float = _ON_LINE) -> bool:
    return bool(np.linalg.norm(p - _project(p, line)) < tol)


def _meets(origin: FloatArray, x: FloatArray, line: _Line, tol: float = _EXACT) -> bool:
    """The line through ``origin`` along ``x`` meets ``line`` at a right angle."""
    if abs(np.dot(x, line.direction)) > tol:
        return False
    n = np.cross(x, line.direction)
    return bool(abs(np.dot(origin - line.point, n / np.linalg.norm(n))) < tol)


def _valid_frame(T: FloatArray, z_line: _Line | None, x_meets: _Line | None) -> bool:
    """T's z runs along ``z_line`` (same direction, origin on it) and T's x axis meets
    ``x_meets`` at a right angle, both to rounding; None skips a condition."""
    if z_line is not None:
        z = T[:3, 2]
        # the angle itself, |z x u| = sin: a cosine above 1 - 1e-12 lets 1.4e-6 rad through
        same = (
            float(np.dot(z, z_line.direction)) > 0.0
            and float(np.linalg.norm(np.cross(z, z_line.direction))) < _EXACT
        )
        if not same or not _on_line(T[:3, 3], z_line, _EXACT):
            return False
    return x_meets is None or _meets(T[:3, 3], T[:3, 0], x_meets)


def _existing(
    candidates: list[tuple[str, FloatArray]],
    z_line: _Line | None,
    x_meets: _Line | None,
    prefer: str,
) -> FloatArray | None:
    """A frame of the body that already is a valid DH frame (``prefer`` first)."""
    ordered = sorted(candidates, key=lambda c: c[0] != prefer)
    for _, T in ordered:
        if _valid_frame(T, z_line, x_meets):
            return T
    return None


def _first_frame(line: _Line, candidates: list[tuple[str, FloatArray]], z_free: bool) -> FloatArray:
    """DH frame 0: an existing valid one, else on line 1 at the base origin's projection,
    z along line 1, x the base's x made perpendicular to it."""
    found = _existing(candidates, None if z_free else line, line if z_free else None, "frame0")
    if found is not None:
        return found
    x = _perpendicular(np.array([1.0, 0.0, 0.0]), line.direction)
    return _frame(_project(np.zeros(3), line), line.direction, x)


def _standard_frames(
    lines: list[_Line],
    attached: dict[int, list[tuple[str, FloatArray]]],
    ee_pose: FloatArray,
    notes: list[str],
) -> list[FloatArray]:
    """DH frames 0..n, standard convention: frame i (z along joint i+1's axis) on link i."""
    n = len(lines)
    frames = [_first_frame(lines[0], attached[0], False)]
    for i in range(1, n):  # frame i: z along line i+1, x along the normal from line i
        prev = frames[-1]
        found = _existing(attached[i], lines[i], lines[i - 1], f"frame{i}")
        if found is None:
            foot_a, foot_b, x = _common_normal(
                lines[i - 1], lines[i], prev[:3, 3], prev[:3, 0], f"joints {i}-{i + 1}", notes
            )
            found = _frame(foot_b, lines[i].direction, x)
        frames.append(found)
    # frame n: x meets line n at a right angle; the end effector itself when it can be
    ee_line = _Line(ee_pose[:3, 3], ee_pose[:3, 2], False)
    found = _existing([("<ee>", ee_pose), *attached[n]], None, lines[-1], "<ee>")
    if found is None:
        prev = frames[-1]
        foot_a, foot_b, x = _common_normal(
            lines[-1], ee_line, prev[:3, 3], prev[:3, 0], f"joint {n}-end effector", notes
        )
        if (
            np.linalg.norm(foot_b - foot_a) < _ON_LINE
            and np.linalg.norm(np.cross(lines[-1].direction, ee_line.direction)) < _PARALLEL
        ):  # the end effector on the last axis: the flange distance is d_n
            foot_b = _project(ee_pose[:3, 3], lines[-1])
        found = _frame(
            foot_b,
            ee_line.direction
            if _perp(x, ee_line.direction)
            else _perpendicular(np.cross(x, lines[-1].direction), x),
            x,
        )
    frames.append(found)
    return frames


def _perp(x: FloatArray, z: FloatArray) -> bool:
    return bool(abs(np.dot(x, z)) < _PARALLEL)


def _modified_frames(
    lines: list[_Line],
    attached: dict[int, list[tuple[str, FloatArray]]],
    ee_pose: FloatArray,
    notes: list[str],
) -> list[FloatArray]:
    """DH frames 0..n, modified convention: frame i (z along joint i's axis) on link i."""
    n = len(lines)
    frames = [_first_frame(lines[0], attached[0], True)]
    for i in range(1, n + 1):  # frame i on line i; its x along the normal to line i+1
        prev = frames[-1]
        nxt = lines[i] if i < n else None
        found = _existing(attached[i], lines[i - 1], nxt, f"frame{i}")
        if found is None:
            origin = _project(prev[:3, 3], lines[i - 1])  # where x_(i-1) meets line i
            if nxt is None:
                x = _perpendicular(prev[:3, 0], lines[i - 1].direction)
            else:
                origin, _, x = _common_normal(
                    lines[i - 1], nxt, origin, prev[:3, 0], f"joints {i}-{i + 1}", notes
                )
            found = _frame(origin, lines[i - 1].direction, x)
        frames.append(found)
    return frames


def _params_standard(T: FloatArray) -> tuple[float, float, float, float]:
    """(a, alpha, d, theta) with T = Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    R, p = T[:3, :3], T[:3, 3]
    theta = math.atan2(R[1, 0], R[0, 0])
    alpha = math.atan2(R[2, 1], R[2, 2])
    a = p[0] * math.cos(theta) + p[1] * math.sin(theta)
    return a, alpha, float(p[2]), theta


def _params_modified(T: FloatArray) -> tuple[float, float, float, float]:
    """(a, alpha, d, theta) with T = Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    R, p = T[:3, :3], T[:3, 3]
    alpha = math.atan2(-R[1, 2], R[2, 2])
    theta = math.atan2(-R[0, 1], R[0, 0])
    d = -p[1] * math.sin(alpha) + p[2] * math.cos(alpha)
    return float(p[0]), alpha, d, theta


def _clean(name: str, what: str, notes: list[str]) -> str:
    out = _NAME.sub("_", name)
    if not out or not (out[0].isalpha() or out[0] == "_"):
        out = f"_{out}"
    if out != name:
        notes.append(f"{what} {name!r} renamed {out!r} (DH names are letters, digits, _ and -)")
    return out


def _document(robot: Any) -> Any:
    """The root element of the robot's URDF document, or None (a robot built without one)."""
    if robot.urdf is None:
        return None
    from pinmodel.urdf.validate import _parse

    return _parse(robot.urdf, robot.source or robot.name)


def _motors(root: Any) -> dict[str, tuple[float, float]]:
    """(I_m, k_r) per joint from the URDF's <pinmodel><motor> elements, when both are given."""
    out: dict[str, tuple[float, float]] = {}
    ext = None if root is None else root.find("pinmodel")
    for motor in [] if ext is None else ext.findall("motor"):
        rotor, ratio = motor.get("rotor_inertia"), motor.get("gear_ratio")
        if motor.get("joint") and rotor is not None and ratio is not None:
            out[str(motor.get("joint"))] = (float(rotor), float(ratio))
    return out


def _refuse_mimics(root: Any, joints: list[str], where: str) -> None:
    """Refuse a <mimic> joint among ``joints`` (the chain's moving joints): a DH row is an
    independent joint variable, so the table would silently free the follower."""
    followers: dict[str, str] = {}
    for element in [] if root is None else root.findall("joint"):
        mimic, name = element.find("mimic"), element.get("name")
        if mimic is not None and name in joints:
            leader = mimic.get("joint")
            multiplier = float(mimic.get("multiplier", 1.0))
            offset = float(mimic.get("offset", 0.0))
            followers[name] = (
                f"joint {name!r} mimics joint {leader!r} "
                f"(q_{name} = {multiplier:g} q_{leader} + {offset:g})"
            )
    if not followers:
        return
    them = "them" if len(followers) > 1 else "it"
    values = ", ".join(f"{name!r}: VALUE" for name in followers)
    options = " ".join(f"--lock {name}=VALUE" for name in followers)
    raise ModelError(
        f"{where}: {'; '.join(followers.values())}: <mimic> joints are not supported (a DH row "
        f"is an independent joint: the table would free {them}); hold {them} with "
        f"locked={{{values}}} (pinmodel urdf2dh: {options})"
    )


def _check_locks(root: Any, locked: dict[str, Any], where: str) -> None:
    """Each locked value a finite number within its joint's URDF <limit> (a continuous joint
    takes any angle); names the URDF does not have are left to the loader (did you mean)."""
    limits = {}
    for element in [] if root is None else root.findall("joint"):
        limit = element.find("limit")
        if element.get("type") in ("revolute", "prismatic") and limit is not None:
            unit = "m" if element.get("type") == "prismatic" else "rad"
            lo, hi = float(limit.get("lower", 0.0)), float(limit.get("upper", 0.0))
            limits[element.get("name")] = (lo, hi, unit)
    for name, value in locked.items():
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise InputError(
                f"{where}: locked value of joint {name!r} must be a number [rad or m]; "
                f"got {value!r}"
            ) from None
        if not math.isfinite(number):
            raise InputError(
                f"{where}: locked value of joint {name!r} must be finite; got {value!r}"
            )
        if name not in limits:
            continue
        lo, hi, unit = limits[name]
        slack = 1e-12 * max(1.0, abs(lo), abs(hi))  # rounding of a value given in degrees
        if not lo - slack <= number <= hi + slack:
            raise InputError(
                f"{where}: cannot lock joint {name!r} at {number!r} {unit}: outside its limits; "
                f"expected a value in [{lo!r}, {hi!r}] {unit} (its <limit lower upper>)"
            )


def _convert_robot(
    robot: Any, convention: str = "standard", allow_nonphysical: bool = False
) -> UrdfToDH:
    """The DH table of a :class:`~pinmodel.robot.Robot` loaded from a URDF (its chain to the
    end effector; lock the other joints when loading it).

    Raises:
        InputError: unknown convention. ModelError: a moving joint off the base-to-end-effector
            path (named, with the ``locked=`` to pass), or a joint that is neither revolute nor
            prismatic.
    """
    if convention not in ("standard", "modified"):
        raise InputError(f"convention must be 'standard' or 'modified'; got {convention!r}")
    from pinmodel.check import _off_path_joints

    off = _off_path_joints(robot)
    if off:
        raise ModelError(
            f"{robot.source or robot.name}: not a serial chain to {robot.ee!r}: joint"
            f"{'s' if len(off) > 1 else ''} {', '.join(map(repr, off))} "
            f"{'are' if len(off) > 1 else 'is'} off the path; hold "
            f"{'them' if len(off) > 1 else 'it'} with locked={off} "
            f"(pinmodel urdf2dh: {' '.join(f'--lock {name}' for name in off)})"
        )
    root = _document(robot)
    model = pin.Model(robot.model)
    _refuse_mimics(
        root, [model.names[j] for j in range(1, model.njoints)], robot.source or robot.name
    )
    data = model.createData()
    q0 = pin.neutral(model)
    pin.forwardKinematics(model, data, q0)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q0)
    notes: list[str] = []
    lines: list[_Line] = []
    joints = list(range(1, model.njoints))
    for jid in joints:
        short = model.joints[jid].shortname()
        name = model.names[jid]
        prismatic = short.startswith("JointModelP")
        if not (prismatic or short.startswith("JointModelR")):
            raise ModelError(f"joint {name!r}: {short} is neither revolute nor prismatic")
        col = np.asarray(  # a one-joint model comes back as a vector
            pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        ).reshape(6, model.nv)
        motion = col[:3, model.joints[jid].idx_v] if prismatic else col[3:, model.joints[jid].idx_v]
        lines.append(
            _Line(data.oMi[jid].translation.copy(), motion / np.linalg.norm(motion), prismatic)
        )
    ee_pose = data.oMf[robot.frame_id()].homogeneous.copy()
    attached: dict[int, list[tuple[str, FloatArray]]] = {j: [] for j in range(model.njoints)}
    for f, placement in zip(model.frames, data.oMf, strict=True):
        attached[f.parentJoint].append((f.name, placement.homogeneous.copy()))
    if convention == "standard":
        frames = _standard_frames(lines, attached, ee_pose, notes)
        make, params = dh_standard, _params_standard
    else:
        frames = _modified_frames(lines, attached, ee_pose, notes)
        make, params = dh_modified, _params_modified
    motors = _motors(root)
    rows = []
    for i, jid in enumerate(joints):
        T_rel = np.asarray(np.linalg.solve(frames[i], frames[i + 1]), dtype=np.float64)
        a, alpha, d, theta = params(T_rel)
        back = make(a, alpha, d, theta)
        if np.abs(back - T_rel).max() > 1e-9:  # pragma: no cover - the frames are DH frames
            raise ModelError(f"joint {model.names[jid]!r}: the DH frames are inconsistent")
        name = model.names[jid]
        iv = model.joints[jid].idx_v
        prismatic = lines[i].prismatic
        lo, hi = float(robot.lower[i]), float(robot.upper[i])
        vel, eff = float(robot.velocity_limit[i]), float(robot.effort_limit[i])
        default = JointLimits.default(JointType.PRISMATIC if prismatic else JointType.REVOLUTE)
        if i in robot.continuous_joints:
            lo, hi = default.lower, default.upper
            notes.append(f"joint {name!r}: continuous, written as revolute in [-2 pi, 2 pi]")
        if not (vel > 0 and math.isfinite(vel)):
            vel = default.velocity
            notes.append(f"joint {name!r}: no velocity limit, the default {vel:g} written")
        if not (eff > 0 and math.isfinite(eff)):
            eff = default.effort
            notes.append(f"joint {name!r}: no effort limit, the default {eff:g} written")
        body = model.inertias[jid]
        X = np.linalg.solve(frames[i + 1], data.oMi[jid].homogeneous)  # joint frame in DH frame
        inertial = None
        if body.mass > 0 or np.abs(body.inertia).max() > 0:
            R = X[:3, :3]
            with warnings.catch_warnings():  # the URDF's loader has named it already
                warnings.simplefilter("ignore", NonPhysicalInertiaWarning)
                inertial = MassProperties(
                    float(body.mass),
                    R @ body.lever + X[:3, 3],
                    R @ body.inertia @ R.T,
                    allow_nonphysical=allow_nonphysical,
                )
        motor = None
        if name in motors:
            motor = Motor(*motors[name])
        elif model.armature[iv] > 0:
            motor = Motor(float(model.armature[iv]), 1.0)
            notes.append(f"joint {name!r}: armature {model.armature[iv]:g} written as I_m, k_r = 1")
        friction = None
        viscous = float(robot.F_v[iv])
        positive, negative = float(robot.F_s_pos[iv]), float(robot.F_s_neg[iv])
        if positive != negative:  # the <pinmodel><friction> extension
            friction = Friction(viscous, coulomb_positive=positive, coulomb_negative=negative)
        elif viscous > 0 or positive > 0:
            friction = Friction(viscous, positive)
        rows.append(
            DHRow(
                a=a, alpha=alpha,
                d=0.0 if prismatic else d, theta=theta if prismatic else 0.0,
                joint_type=JointType.PRISMATIC if prismatic else JointType.REVOLUTE,
                offset=d if prismatic else theta,
                limits=JointLimits(lo, hi, vel, eff), inertial=inertial, motor=motor,
                friction=friction,
                name=_clean(_child_link(model, jid), "link", notes),
                joint_name=_clean(name, "joint", notes),
            )
        )  # fmt: skip
    ee = _clean(robot.ee, "end-effector frame", notes)
    taken = {r.name for r in rows} | {r.joint_name for r in rows}
    if ee in taken:  # the ee is a link of the chain: the DH frame takes its name
        rows = [dataclasses.replace(r, name=f"{r.name}_link") if r.name == ee else r for r in rows]
        notes.append(f"link {ee!r} renamed {ee}_link: the end-effector frame keeps the name")
    T_tool = np.linalg.solve(frames[-1], ee_pose)
    table = DHTable(
        tuple(rows), Convention(convention), name=_clean(robot.name or "robot", "robot", notes),
        T_base=frames[0], T_tool=T_tool, gravity=np.asarray(robot.gravity), ee=ee,
        source=f"converted from {robot.source or robot.name} by pinmodel urdf2dh",
    )  # fmt: skip
    return UrdfToDH(table, tuple(notes), robot)


def _child_link(model: Any, jid: int) -> str:
    """The name of the URDF link a joint moves (its first body frame)."""
    for f in model.frames:
        if f.parentJoint == jid and f.type == pin.FrameType.BODY:
            return str(f.name)
    return f"link_{model.names[jid]}"


def convert(
    robot: Any,
    convention: str = "standard",
    *,
    ee: str | None = None,
    locked: dict[str, float] | None = None,
    allow_nonphysical: bool = False,
) -> UrdfToDH:
    """The DH table of a URDF robot, with the notes of the conversion and the URDF robot.

    Args:
        robot: A URDF file, ``example:NAME``, a library example name, or a loaded
            :class:`~pinmodel.robot.Robot` (see :func:`pinmodel.library.resolve_robot`).
        convention: "standard" or "modified".
        ee: End-effector frame (default: the robot's).
        locked: Joints held at a value and removed, as for ``Robot.from_urdf(locked=...)``.
        allow_nonphysical: Load and carry over non-physical inertias, with a warning naming
            each (as :meth:`pinmodel.robot.Robot.from_urdf`).

    Raises:
        ModelError: not a serial chain (the message names the joints to lock), or a
            ``<mimic>`` joint on the chain (named, with its leader; lock it).
        InputError: a locked value that is not a finite number, or is outside its joint's
            URDF ``<limit>`` (the message names the joint, the value and the limits).
        URDFError, NotFoundError: as for loading the robot (a zero axis is a URDFError naming
            the joint; an unknown locked joint a NotFoundError with the closest name).
    """
    from pinmodel.library import resolve_robot
    from pinmodel.robot import Robot
    from pinmodel.urdf.validate import UrdfDocument

    if not isinstance(robot, Robot):
        spec = resolve_robot(robot, allow_nonphysical=allow_nonphysical)
        if spec.kind not in ("urdf", "example"):
            raise InputError(f"{robot!r} is a {spec.kind} robot, not a URDF")
        robot = Robot.from_spec(spec)
    if ee is not None or locked:
        if robot.urdf is None:
            raise InputError("the robot has no URDF document to reload with ee/locked")
        doc = UrdfDocument(robot.urdf, robot.source, robot.urdf_path)
        _check_locks(_document(robot), dict(locked or {}), robot.source or robot.name)
        held = {**robot.locked, **(locked or {})}
        with warnings.catch_warnings():  # warned when the robot was first loaded
            warnings.simplefilter("ignore", NonPhysicalInertiaWarning)
            robot = Robot.from_document(
                doc, ee=ee or robot.ee, locked=held, allow_nonphysical=allow_nonphysical
            )
    return _convert_robot(robot, convention, allow_nonphysical)
