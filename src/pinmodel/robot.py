"""The robot facade: the book's quantities on a Pinocchio model.

``Robot`` owns a Pinocchio ``Model`` and its ``Data`` and exposes the book's symbols. Every
quantity is computed by Pinocchio (CRBA, RNEA, ABA, Jacobians); the facade adds input checks,
the book's conventions and friction. Conventions (Siciliano et al. 2009):

* ``q``: the n joint variables [rad or m], one per joint, continuous joints included (Pinocchio
  stores those as (cos, sin): the facade converts). ``qd``, ``qdd``: their derivatives.
* Frames: the base frame is Pinocchio's world frame. ``J`` is the geometric Jacobian
  [J_P; J_O] with linear velocity of the end-effector origin and angular velocity both in the
  base frame (Pinocchio's ``LOCAL_WORLD_ALIGNED``), book eq. 3.56.
* h_e = [f_e; mu_e]: the wrench the end effector exerts on the environment, in the base frame,
  at the end-effector origin (book eq. 7.42): it enters the dynamics as tau = ... + J^T h_e.
* Dynamics: B(q) qdd + C(q, qd) qd + tau_f(qd) + g(q) = tau - J^T(q) h_e (eq. 7.42, 7.83),
  tau_f = F_v qd + F_s sgn(qd) in the book, here with an asymmetric Coulomb term (F_s+ when
  qd > 0, -F_s- when qd < 0, see :meth:`Robot.friction`), with the rotors as their reflected
  inertia k_r^2 I_m on the diagonal of B (Pinocchio's ``armature``).

Fast path: each method checks ``x.dtype is float64``, calls Pinocchio (which checks the length
and refuses a 2-D batch at once), then checks finiteness in one C call (the sum of squares,
``bottleneck.ss``). Anything else (lists, other dtypes, big-endian, batches (N, n), wrong
shapes, non-finite values) goes through ``pinmodel._inputs.as_array``, which converts or
raises an InputError naming the input. Every array returned is a fresh array owned by the
caller.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import bottleneck
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinmodel._inputs import as_array, flag, rng
from pinmodel.analytical import REPRESENTATIONS, T_inverse
from pinmodel.errors import (
    InputError,
    ModelError,
    NonPhysicalInertiaWarning,
    NotFoundError,
    did_you_mean,
)

__all__ = ["Robot"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
_F64 = np.dtype(np.float64)
_isfinite = math.isfinite
# Finiteness of a vector in one C call: the sum of squares is NaN or inf as soon as one entry
# is (bottleneck's ss: ~80 ns for n = 6, where isfinite(sum(x.tolist())) takes ~190 ns). An
# overflow (|x| > 1e154) also reads as non-finite and sends the call to the slow path, which
# checks entry by entry.
_ss = bottleneck.ss
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_LOCAL = pin.ReferenceFrame.LOCAL
_crba = pin.crba
_gravity = pin.computeGeneralizedGravity
_rnea = pin.rnea
_aba = pin.aba
_coriolis = pin.computeCoriolisMatrix
_nle = pin.nonLinearEffects
_frame_jacobian = pin.computeFrameJacobian
_fk = pin.forwardKinematics
_update_frame = pin.updateFramePlacement
_BOOK_ORDER = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9]
"""Pinocchio's dynamic parameters (m, mc_x, mc_y, mc_z, Ixx, Ixy, Iyy, Ixz, Iyz, Izz, inertia
about the body origin) in the book's order (m, m l_C, Ixx, Ixy, Ixz, Iyy, Iyz, Izz)."""
_PARALLEL_MIN = 64
"""Batches at least this long go to Pinocchio's rneaInParallel / abaInParallel."""


class _Configurations(Mapping[str, FloatArray]):
    """A robot's named configurations, read-only; an unknown name is a NotFoundError with the
    closest name and the list."""

    def __init__(self, robot: str, named: dict[str, FloatArray]) -> None:
        self._robot = robot
        self._named = MappingProxyType(named)

    def __getitem__(self, name: str) -> FloatArray:
        try:
            return self._named[name]
        except (KeyError, TypeError):
            known = ", ".join(self._named) or "none"
            raise NotFoundError(
                f"{self._robot}: no configuration {name!r}{did_you_mean(name, self._named)}; "
                f"its configurations: {known}"
            ) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._named)

    def __len__(self) -> int:
        return len(self._named)

    def __repr__(self) -> str:
        return f"configurations({dict(self._named)!r})"


def _rows(out: Any, N: int, n: int) -> FloatArray:
    """A parallel call's (n, N) result as (N, n) rows: for n = 1 Pinocchio returns a vector
    (N,), which would broadcast wrongly against (N, 1)."""
    return np.ascontiguousarray(np.asarray(out).reshape(n, N).T)


# A URDF link and a joint may share a name (so100's "gripper" is both): the link's frame is the
# one a name designates, then an operational frame, a fixed joint's, a moving joint's.
_FRAME_PRIORITY = {
    pin.FrameType.BODY: 0,
    pin.FrameType.OP_FRAME: 1,
    pin.FrameType.FIXED_JOINT: 2,
    pin.FrameType.JOINT: 3,
    pin.FrameType.SENSOR: 4,
}


def _batch_threads() -> int:
    """The threads of Pinocchio's parallel batches (see ``Robot._threads``)."""
    text = os.environ.get("PINMODEL_THREADS", "").strip()
    if text:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise InputError(f"PINMODEL_THREADS must be a positive integer; got {text!r}")
        return value
    return max(1, min(len(os.sched_getaffinity(0)), 8))


def _frame_ids(model: Any) -> dict[str, int]:
    """Frame name -> id, a link's frame first when names collide (in model order)."""
    best: dict[str, tuple[int, int]] = {}
    for i, f in enumerate(model.frames):
        rank = _FRAME_PRIORITY.get(f.type, 5)
        if f.name not in best or rank < best[f.name][0]:
            best[f.name] = (rank, i)
    return {name: i for name, (_, i) in best.items()}


def _reduce(model: Any, locked: dict[str, float], source: str) -> Any:
    """The model with the ``locked`` joints held at their values (book variables)."""
    unknown = sorted(name for name in locked if not model.existJointName(name))
    if unknown:
        moving = ", ".join(model.names[j] for j in range(1, model.njoints))
        hint = did_you_mean(unknown[0], (model.names[j] for j in range(1, model.njoints)))
        raise NotFoundError(
            f"{source}: cannot lock {unknown}: no such joint{hint}; joints: {moving}"
        )
    q_ref = pin.neutral(model)
    ids = []
    for name, value in locked.items():
        if not math.isfinite(value):
            raise InputError(f"locked value of {name!r} must be finite, got {value!r}")
        jid = model.getJointId(name)
        joint = model.joints[jid]
        if joint.nq == 2:
            q_ref[joint.idx_q : joint.idx_q + 2] = (math.cos(value), math.sin(value))
        else:
            q_ref[joint.idx_q] = value
        ids.append(jid)
    damping, friction, armature = {}, {}, {}
    for jid in range(1, model.njoints):
        iv = model.joints[jid].idx_v
        name = model.names[jid]
        damping[name], friction[name] = model.damping[iv], model.friction[iv]
        armature[name] = model.armature[iv]
    # buildReducedModel looks a joint's frame up by the joint's name alone and fails when a
    # link has that name too (so100's "gripper"): rename the other frames while it runs
    model = pin.Model(model)
    counts: dict[str, int] = {}
    for f in model.frames:
        counts[f.name] = counts.get(f.name, 0) + 1
    renamed = {}
    for i, f in enumerate(model.frames):
        if counts[f.name] > 1 and f.type != pin.FrameType.JOINT:
            renamed[f"{f.name}\x00{i}"] = f.name
            f.name = f"{f.name}\x00{i}"
            model.frames[i] = f
    reduced = pin.buildReducedModel(model, ids, q_ref)
    for i, f in enumerate(reduced.frames):
        if f.name in renamed:
            f.name = renamed[f.name]
            reduced.frames[i] = f
    for jid in range(1, reduced.njoints):  # keep the per-joint data of the remaining joints
        iv, name = reduced.joints[jid].idx_v, reduced.names[jid]
        reduced.damping[iv] = damping[name]
        reduced.friction[iv] = friction[name]
        reduced.armature[iv] = armature[name]
    return reduced


class Robot:
    """A fixed-base robot (serial or tree) with the book's kinematics and dynamics.

    Build it with :meth:`from_urdf`, :meth:`from_dh` or :meth:`from_example`.

    Attributes:
        name: Robot name.
        n: Number of joint variables.
        ee: Name of the end-effector frame.
        joint_names: Names of the n joints, in the order of q.
        lower, upper: Joint position limits, shape (n,) [rad or m] ([-pi, pi] for a continuous
            joint, which has none).
        gravity: Gravity acceleration g_0 in the base frame, shape (3,) [m/s^2].
        F_v: Viscous friction coefficients, shape (n,) [N m s/rad or N s/m].
        F_s_pos, F_s_neg: Coulomb friction magnitudes for qd > 0 (F_s+) and qd < 0 (F_s-),
            shape (n,) [N m or N]: tau_f = F_v qd + F_s+ (qd > 0), F_v qd - F_s- (qd < 0), 0
            at qd = 0.
        F_s: Their mean (F_s+ + F_s-)/2, shape (n,): the book's symmetric F_s, equal to F_s+ and
            F_s- for a symmetric model (what Pinocchio's ``model.friction`` holds).
        armature: Reflected rotor inertias k_r^2 I_m, shape (n,) [kg m^2].
        effort_limit, velocity_limit: |tau| and |qd| limits of the URDF, shape (n,)
            [N m or N, rad/s or m/s].
        urdf: The URDF text the robot was built from (None for a bare Pinocchio model).
        urdf_path: The URDF file, when it came from one (for relative mesh paths).
        locked: Joints of the URDF held at a value and removed from q [rad or m].
        dh: The :class:`~pinmodel.dh.DHTable` of a robot built by :meth:`from_dh` (the
            closed-form IK takes the robot itself), else None.
        configurations: Named configurations q (n,) [rad or m] that the robot's source defines
            (:attr:`configurations`), e.g. ``robot.configurations["qn"]``.
    """

    __slots__ = (
        "F_s",
        "F_s_neg",
        "F_s_pos",
        "F_v",
        "_asymmetric",
        "_configurations",
        "_continuous",
        "_dF_s",
        "_data",
        "_ee_id",
        "_fast",
        "_frame_ids",
        "_has_coulomb",
        "_has_friction",
        "_kinematic_only",
        "_model",
        "_pool",
        "armature",
        "dh",
        "ee",
        "effort_limit",
        "gravity",
        "joint_names",
        "locked",
        "lower",
        "n",
        "name",
        "source",
        "upper",
        "urdf",
        "urdf_path",
        "velocity_limit",
    )

    # -- construction ---------------------------------------------------------------------
    def __init__(
        self,
        model: Any,
        *,
        ee: str | None = None,
        gravity: ArrayLike | None = None,
        source: str = "",
        coulomb: tuple[ArrayLike, ArrayLike] | None = None,
    ) -> None:
        """Wrap a Pinocchio model (prefer the ``from_*`` constructors, which validate files).

        Args:
            model: A fixed-base ``pinocchio.Model``; the robot keeps its own copy.
            ee: End-effector frame name; default: the last frame of the model.
            gravity: g_0 in the base frame [m/s^2]; default: the model's gravity.
            source: Where the model came from (for messages).
            coulomb: (F_s+, F_s-), the Coulomb friction magnitudes for qd > 0 and qd < 0,
                each shape (n,) and >= 0 [N m or N]; default: the model's symmetric
                ``friction`` for both. The robot's model then holds their mean.
        """
        model = pin.Model(model)
        self.source = source
        self.urdf: str | None = None
        self.urdf_path: Path | None = None
        self.locked: dict[str, float] = {}
        self.dh: Any = None
        self._configurations: Mapping[str, FloatArray] = MappingProxyType({})
        self.name = model.name
        continuous: list[tuple[int, int]] = []
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            if joint.nq == joint.nv == 1:
                continue
            # continuous: RUBX/Y/Z, or RevoluteUnboundedUnaligned about a skewed axis
            short = joint.shortname()
            if joint.nq == 2 and joint.nv == 1 and ("RUB" in short or "Unbounded" in short):
                continuous.append((joint.idx_q, joint.idx_v))
                continue
            raise ModelError(
                f"{source or model.name}: joint {model.names[jid]!r} is a "
                f"{joint.shortname()} (nq={joint.nq}, nv={joint.nv}); pinmodel handles "
                "fixed-base robots with revolute, continuous and prismatic joints "
                "(a floating base is not supported yet)"
            )
        self._continuous = tuple(continuous)
        # The fast paths test `q.dtype is self._fast`: float64 for robots whose q is
        # Pinocchio's configuration, None (never a dtype) when continuous joints need the
        # (cos, sin) conversion, so those always take the converting path.
        # For n = 1 too: Pinocchio reads a (1, 1) batch as one configuration and returns a
        # one-column Jacobian as (6,); the checked path gives every shape as documented.
        self._fast = None if (continuous or model.nv == 1) else _F64
        if gravity is not None:
            g = as_array(gravity, 3, "gravity", unit=" [m/s^2]")
            if g.ndim != 1:
                raise InputError(f"gravity must have shape (3,), got {g.shape}")
            model.gravity.linear = g
        self.gravity = np.array(model.gravity.linear)
        self.gravity.setflags(write=False)
        self._model = model
        self._data = model.createData()
        self._pool: Any = None
        self.n = int(model.nv)
        if self.n == 0:
            raise ModelError(f"{source or model.name}: the model has no moving joint")
        self.joint_names = tuple(model.names[j] for j in range(1, model.njoints))
        self.lower, self.upper = self._limits()
        self.F_v = np.array(model.damping, dtype=np.float64)
        if coulomb is None:
            self.F_s_pos = np.array(model.friction, dtype=np.float64)
            self.F_s_neg = self.F_s_pos.copy()
        else:
            self.F_s_pos, self.F_s_neg = (  # own copies: they are made read-only below
                np.array(as_array(side, self.n, name, unit=" [N m or N]"), dtype=np.float64)
                for side, name in zip(coulomb, ("F_s+", "F_s-"), strict=True)
            )
            for side, name in ((self.F_s_pos, "F_s+"), (self.F_s_neg, "F_s-")):
                if side.shape != (self.n,) or np.any(side < 0.0):
                    raise InputError(
                        f"{name} must be {self.n} numbers >= 0 [N m or N], got {side.tolist()}"
                    )
            model.friction = 0.5 * (self.F_s_pos + self.F_s_neg)
        self.F_s = np.array(model.friction, dtype=np.float64)
        # tau_f = F_v qd + sgn(qd) (F_s + dF_s sgn(qd)), dF_s = (F_s+ - F_s-)/2: one product
        # and one sum more than the symmetric law, paid only by asymmetric models.
        self._dF_s = 0.5 * (self.F_s_pos - self.F_s_neg)
        self._asymmetric = bool(np.any(self._dF_s))
        self.armature = np.array(model.armature, dtype=np.float64)
        self.effort_limit = np.array(model.effortLimit, dtype=np.float64)
        self.velocity_limit = np.array(model.velocityLimit, dtype=np.float64)
        for arr in (
            self.lower,
            self.upper,
            self.F_v,
            self.F_s,
            self.F_s_pos,
            self.F_s_neg,
            self._dF_s,
            self.armature,
            self.effort_limit,
            self.velocity_limit,
        ):
            arr.setflags(write=False)
        self._has_friction = bool(np.any(self.F_v) or np.any(self.F_s))
        self._has_coulomb = bool(np.any(self.F_s))
        self._frame_ids = _frame_ids(model)
        self.ee = ee if ee is not None else model.frames[model.nframes - 1].name
        self._ee_id = self._frame_id(self.ee)
        self._kinematic_only = sum(
            inertia.mass for inertia in model.inertias
        ) == 0.0 and not np.any(self.armature)
        if not self._kinematic_only:
            self._check_inertia_matrix()

    def _limits(self) -> tuple[FloatArray, FloatArray]:
        model = self._model
        lower = np.empty(self.n)
        upper = np.empty(self.n)
        cont = {iv for _, iv in self._continuous}
        for jid in range(1, model.njoints):
            joint = model.joints[jid]
            iv, iq = joint.idx_v, joint.idx_q
            if iv in cont:
                lower[iv], upper[iv] = -math.pi, math.pi
            else:
                lower[iv] = model.lowerPositionLimit[iq]
                upper[iv] = model.upperPositionLimit[iq]
        # URDF joints without limits come out of Pinocchio as +-max float: sample in +-pi.
        lower = np.where(np.abs(lower) > 1e10, -math.pi, lower)
        upper = np.where(np.abs(upper) > 1e10, math.pi, upper)
        return lower, upper

    def _check_inertia_matrix(self) -> None:
        """Refuse models whose B(q) is singular (massless subtrees without armature)."""
        sampler = np.random.default_rng(0)
        for _ in range(3):
            q = sampler.uniform(self.lower, self.upper)
            B = self.B(q)
            if not np.isfinite(B).all():
                raise ModelError(
                    f"{self.source or self.name}: the inertia matrix B(q) is not finite "
                    "(overflow: masses or inertias too large)"
                )
            eig = np.linalg.eigvalsh(B)
            if not eig[0] > 1e-12 * max(1.0, eig[-1]):
                weakest = int(np.argmin(np.diag(B)))
                raise ModelError(
                    f"{self.source or self.name}: the inertia matrix B(q) is singular "
                    f"(smallest eigenvalue {eig[0]:.3g}); joint {self.joint_names[weakest]!r} "
                    "moves too little inertia: give its links an <inertial> or the joint an "
                    "armature"
                )

    @classmethod
    def from_urdf(
        cls,
        path: str | os.PathLike[str],
        *,
        ee: str | None = None,
        gravity: ArrayLike | None = None,
        locked: Mapping[str, float] | None = None,
        allow_nonphysical: bool = False,
    ) -> Robot:
        """Load a URDF file, validated before Pinocchio sees it (for URDF text, see
        :meth:`from_urdf_string`).

        Args:
            path: The ``.urdf`` file (a str is a path, never a document).
            ee: End-effector frame name; default: the ``<pinmodel>`` extension's, else the
                last frame.
            gravity: g_0 in the base frame [m/s^2]; default: the extension's, else
                (0, 0, -9.81).
            locked: Joints held at a value [rad or m] and removed from q (for instance a
                gripper's fingers: ``{"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}``),
                through Pinocchio's ``buildReducedModel``.
            allow_nonphysical: Load link inertias that are not positive semi-definite or
                violate the triangle inequalities (published data as published), with a
                :class:`~pinmodel.errors.NonPhysicalInertiaWarning` naming each; refused by
                default. B(q) must still be positive definite.

        Raises:
            InputError: ``path`` is URDF text (use :meth:`from_urdf_string`).
            URDFError: the file cannot be read, or the URDF is malformed or not physical (file
                and element named).
            ModelError: B(q) is singular, or the model has unsupported joints.
        """
        from pinmodel.urdf.validate import read_urdf

        return cls.from_document(
            read_urdf(path),
            ee=ee,
            gravity=gravity,
            locked=locked,
            allow_nonphysical=allow_nonphysical,
        )

    @classmethod
    def from_urdf_string(
        cls,
        text: str,
        *,
        name: str = "<urdf text>",
        ee: str | None = None,
        gravity: ArrayLike | None = None,
        locked: Mapping[str, float] | None = None,
        allow_nonphysical: bool = False,
    ) -> Robot:
        """:meth:`from_urdf` of URDF text; ``name`` names it in messages."""
        from pinmodel.urdf.validate import urdf_document

        return cls.from_document(
            urdf_document(text, name),
            ee=ee,
            gravity=gravity,
            locked=locked,
            allow_nonphysical=allow_nonphysical,
        )

    @classmethod
    def from_document(
        cls,
        doc: Any,
        *,
        ee: str | None = None,
        gravity: ArrayLike | None = None,
        locked: Mapping[str, float] | None = None,
        allow_nonphysical: bool = False,
    ) -> Robot:
        """Load a :class:`~pinmodel.urdf.validate.UrdfDocument` (read once, validated, then
        given to Pinocchio as the same text); the arguments as in :meth:`from_urdf`."""
        from pinmodel.urdf.validate import validate_urdf

        summary = validate_urdf(doc, allow_nonphysical=allow_nonphysical)
        display = doc.name
        try:
            model = pin.buildModelFromXML(doc.text)
        except (RuntimeError, ValueError) as exc:  # pragma: no cover - validated above
            raise ModelError(f"{display}: Pinocchio cannot load it: {exc}") from None
        if locked:
            model = _reduce(model, dict(locked), display)
        for joint_name, value in summary.armature.items():
            if model.existJointName(joint_name):
                jid = model.getJointId(joint_name)
                model.armature[model.joints[jid].idx_v] = value
        if gravity is None:
            gravity = summary.gravity
        coulomb = None
        if summary.coulomb:
            positive = np.array(model.friction, dtype=np.float64)
            negative = positive.copy()
            for joint_name, (pos, neg) in summary.coulomb.items():
                if model.existJointName(joint_name):
                    iv = model.joints[model.getJointId(joint_name)].idx_v
                    positive[iv], negative[iv] = pos, neg
            coulomb = (positive, negative)
        robot = cls(model, ee=ee or summary.ee, gravity=gravity, source=display, coulomb=coulomb)
        robot.urdf = doc.text
        robot.urdf_path = doc.path
        robot.locked = dict(locked or {})
        return robot

    @classmethod
    def from_dh(
        cls,
        table: Any,
        *,
        ee: str | None = None,
        gravity: ArrayLike | None = None,
        allow_nonphysical: bool = False,
    ) -> Robot:
        """Build from a DH table: a :class:`~pinmodel.dh.DHTable`, a ``.toml`` path or a
        library name (``"puma560"``). DH frame i is the frame ``frame<i>``; the robot keeps
        its table as ``robot.dh`` (with ``gravity`` when given).

        Args:
            ee: End-effector frame name; default the table's.
            gravity: g_0 in the base frame [m/s^2]; default the table's.
            allow_nonphysical: Load a file's non-physical inertias with a warning naming file,
                row and field (see :func:`pinmodel.dh.loads_dh`), and accept a table holding
                them.
        """
        import dataclasses

        from pinmodel.dh import DHTable, load_dh
        from pinmodel.urdf import dh_to_urdf, urdf_to_string
        from pinmodel.urdf.validate import urdf_document

        dh = (
            table
            if isinstance(table, DHTable)
            else load_dh(table, allow_nonphysical=allow_nonphysical)
        )
        if gravity is not None:
            g = as_array(gravity, 3, "gravity", unit=" [m/s^2]")
            if g.ndim != 1:
                raise InputError(f"gravity must have shape (3,), got {g.shape}")
            dh = dataclasses.replace(dh, gravity=g)
        doc = urdf_document(urdf_to_string(dh_to_urdf(dh)), f"DH table {dh.name}")
        with warnings.catch_warnings():  # the table's loader has named them already
            warnings.simplefilter("ignore", NonPhysicalInertiaWarning)
            robot = cls.from_document(doc, ee=ee or dh.ee, allow_nonphysical=allow_nonphysical)
        robot.source = f"DH table {dh.name}"
        robot.dh = dh
        robot._name_configurations(dh.configurations)
        return robot

    @classmethod
    def from_example(
        cls,
        name: str,
        *,
        ee: str | None = None,
        gravity: ArrayLike | None = None,
        locked: Mapping[str, float] | None = None,
    ) -> Robot:
        """Load an example-robot-data arm by short name (see
        :data:`pinmodel.library.EXAMPLE_ROBOTS`: ur5, panda, kinova, xarm7, ...): the same
        robot as ``example:NAME`` everywhere, its gripper's joints held (the library's
        ``locked``); ``locked`` adds to them (or overrides their values), as in
        :meth:`from_urdf`."""
        from pinmodel.library import EXAMPLE_ROBOTS, example_robot

        path, _, default_ee = example_robot(name)
        held = {**dict.fromkeys(EXAMPLE_ROBOTS[name].locked, 0.0), **dict(locked or {})}
        robot = cls.from_urdf(path, ee=ee or default_ee, gravity=gravity, locked=held or None)
        if set(held) == set(EXAMPLE_ROBOTS[name].locked):  # the configurations' joints
            robot._name_configurations(EXAMPLE_ROBOTS[name].configurations)
        return robot

    @classmethod
    def load(cls, name: str | Path, *, allow_nonphysical: bool = False) -> Robot:
        """A robot by the name every ``pinmodel`` command takes: a ``.urdf`` file,
        ``example:NAME`` (example-robot-data, its gripper locked), or a DH table (library name
        or ``.toml`` file); see :func:`pinmodel.library.resolve_robot`. ``allow_nonphysical``
        as in :meth:`from_urdf`."""
        from pinmodel.library import resolve_robot

        return cls.from_spec(resolve_robot(name, allow_nonphysical=allow_nonphysical))

    @classmethod
    def from_spec(cls, spec: Any) -> Robot:
        """The robot a :class:`pinmodel.library.RobotSpec` designates."""
        if spec.kind == "dh":
            return cls.from_dh(spec.table, allow_nonphysical=spec.allow_nonphysical)
        if spec.kind == "delta":
            raise ModelError(
                f"{spec.delta.name!r} is a Delta (a parallel robot), not a serial chain: "
                f"use pinmodel.delta.Delta.load({spec.delta.name!r})"
            )
        assert spec.urdf is not None  # "urdf" and "example" specs carry their file
        robot = cls.from_urdf(
            spec.urdf,
            ee=spec.ee,
            locked=spec.locked or None,
            allow_nonphysical=spec.allow_nonphysical,
        )
        robot._name_configurations(spec.configurations)
        return robot

    @property
    def configurations(self) -> Mapping[str, FloatArray]:
        """Named configurations q (n,) [rad or m] that the robot's source defines, by name: the
        DH table's ``[configurations]`` (``qz``, ``qr``, ``qs``, ``qn`` of the PUMA 560, the
        UR5's ``home``, the Panda's ``ready``, ...) or an example arm's
        (:data:`pinmodel.library.EXAMPLE_ROBOTS`). Read-only; each within the joint limits."""
        return self._configurations

    def _name_configurations(self, configurations: Mapping[str, ArrayLike]) -> None:
        named: dict[str, FloatArray] = {}
        for key, value in configurations.items():
            q = np.array(value, dtype=np.float64)
            if q.shape != (self.n,):
                raise ModelError(
                    f"{self.name}: configuration {key!r} has {q.size} values for {self.n} joints"
                )
            outside = np.flatnonzero((q < self.lower) | (q > self.upper))
            if outside.size:
                i = int(outside[0])
                raise ModelError(
                    f"{self.name}: configuration {key!r}: joint {self.joint_names[i]!r} = "
                    f"{q[i]:.6g} is outside its limits [{self.lower[i]:.6g}, {self.upper[i]:.6g}]"
                )
            q.setflags(write=False)
            named[key] = q
        self._configurations = _Configurations(self.name, named)

    # -- Pinocchio objects ------------------------------------------------------------------
    @property
    def model(self) -> Any:
        """The Pinocchio model (do not resize it; reuse only with :attr:`data`)."""
        return self._model

    @property
    def data(self) -> Any:
        """The Pinocchio data owned by this robot (its content changes at every call)."""
        return self._data

    @property
    def continuous_joints(self) -> tuple[int, ...]:
        """Indices in q of the continuous joints (no limits: angles wrap)."""
        return tuple(iv for _, iv in self._continuous)

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model."""
        return list(self._frame_ids)

    def frame_id(self, frame: str | None = None) -> int:
        """Pinocchio's id of a frame (default: the end effector), checked.

        Raises:
            NotFoundError: no such frame; the message lists the frames.
        """
        return self._ee_id if frame is None else self._frame_id(frame)

    def _frame_id(self, frame: str) -> int:
        try:
            return self._frame_ids[frame]
        except (KeyError, TypeError):
            raise NotFoundError(
                f"{self.name}: no frame {frame!r}{did_you_mean(frame, self._frame_ids)}; frames: "
                f"{', '.join(self._frame_ids)}"
            ) from None

    # -- conversions --------------------------------------------------------------------------
    def to_pinocchio(self, q: ArrayLike) -> FloatArray:
        """Pinocchio's configuration vector (nq,) for the book's q (n,): (cos, sin) for each
        continuous joint. Always a fresh array (never the caller's ``q``)."""
        q_arr = self._q_slow(q, "q")
        if q_arr.ndim != 1:
            raise InputError(f"q must have shape ({self.n},), got {q_arr.shape}")
        out = self._config(q_arr)
        return out.copy() if out is q else out

    def _config(self, q: FloatArray) -> FloatArray:
        if not self._continuous:
            return q
        out = np.empty(self._model.nq)
        iv_prev = iq_prev = 0
        for iq, iv in self._continuous:
            out[iq_prev : iq_prev + (iv - iv_prev)] = q[iv_prev:iv]
            out[iq] = math.cos(q[iv])
            out[iq + 1] = math.sin(q[iv])
            iq_prev, iv_prev = iq + 2, iv + 1
        out[iq_prev:] = q[iv_prev:]
        return out

    def _q_slow(self, x: Any, name: str) -> FloatArray:
        unit = " [rad or m]" if name == "q" else ""
        return as_array(x, self.n, name, unit=unit)

    def _call(
        self,
        fn: Callable[..., FloatArray],
        args: tuple[Any, ...],
        names: tuple[str, ...],
        shape: tuple[int, ...],
        raw: Callable[..., FloatArray] | None = None,
    ) -> FloatArray:
        """Slow path: convert and check every input, then one call or a batch loop.

        ``raw`` is the bare Pinocchio function ``raw(model, data, *inputs)`` equivalent to
        ``fn``; batches call it directly when q needs no conversion (the per-row cost is then
        that of a bare loop)."""
        arrays = [self._q_slow(a, nm) for a, nm in zip(args, names, strict=True)]
        ndims = {a.ndim for a in arrays}
        if ndims == {1}:
            return fn(*arrays)
        batch = {a.shape[0] for a in arrays if a.ndim == 2}
        if len(batch) != 1:
            raise InputError(
                "batched inputs must share their first dimension N; got shapes "
                + ", ".join(f"{nm} {a.shape}" for a, nm in zip(arrays, names, strict=True))
            )
        N = batch.pop()
        arrays = [a if a.ndim == 2 else np.broadcast_to(a, (N, self.n)) for a in arrays]
        out = np.empty((N, *shape))
        if raw is not None and not self._continuous:
            model, data = self._model, self._data
            if len(arrays) == 1:
                (A,) = arrays
                for k in range(N):
                    out[k] = raw(model, data, A[k])
            else:
                for k in range(N):
                    out[k] = raw(model, data, *[a[k] for a in arrays])
        elif len(arrays) == 1:
            (A,) = arrays
            for k in range(N):
                out[k] = fn(A[k])
        else:
            for k in range(N):
                out[k] = fn(*[a[k] for a in arrays])
        return out

    # -- kinematics -------------------------------------------------------------------------
    # The per-sample helpers below get q checked by _call (shape (n,), finite), and every
    # joint kind a Robot accepts takes that q: Pinocchio has nothing left to refuse.
    def _fk_one(self, q: FloatArray, fid: int) -> FloatArray:
        _fk(self._model, self._data, self._config(q))
        return _update_frame(self._model, self._data, fid).homogeneous

    def fk(self, q: ArrayLike, frame: str | None = None) -> FloatArray:
        """Direct kinematics T_b^e(q) (book eq. 2.50): pose of a frame in the base frame.

        Args:
            q: Joint variables, shape (n,) or (N, n) [rad or m].
            frame: Frame name; default the end effector.

        Returns:
            Homogeneous transform, shape (4, 4) or (N, 4, 4).
        """
        fid = self._ee_id if frame is None else self._frame_id(frame)
        try:
            if q.dtype is self._fast:  # type: ignore[union-attr]
                _fk(self._model, self._data, q)
                if _isfinite(_ss(q)):
                    return _update_frame(self._model, self._data, fid).homogeneous
        except (AttributeError, TypeError, ValueError):
            pass
        return self._call(lambda x: self._fk_one(x, fid), (q,), ("q",), (4, 4))

    def fk_all(self, q: ArrayLike) -> dict[str, FloatArray]:
        """T_b^f(q) for every frame f of the model, by name (shape (4, 4) each)."""
        q_arr = self._q_slow(q, "q")
        if q_arr.ndim != 1:
            raise InputError(f"fk_all takes one configuration, shape ({self.n},)")
        pin.framesForwardKinematics(self._model, self._data, self._config(q_arr))
        return {name: self._data.oMf[i].homogeneous for name, i in self._frame_ids.items()}

    def _J_one(self, q: FloatArray, fid: int, rf: Any) -> FloatArray:
        J = _frame_jacobian(self._model, self._data, self._config(q), fid, rf)
        # eigenpy returns a one-column matrix as a 1-D array: J is (6, n) whatever n
        return J if J.ndim == 2 else J.reshape(6, self.n)

    def J(self, q: ArrayLike, frame: str | None = None, *, local: bool = False) -> FloatArray:
        """Geometric Jacobian J = [J_P; J_O] (book eq. 3.56): v_e = [pdot_e; omega_e] = J qd.

        Args:
            q: Joint variables, shape (n,) or (N, n) [rad or m].
            frame: Frame name; default the end effector.
            local: If True, both velocities in the frame's own axes (Pinocchio ``LOCAL``,
                the book's J^e = blockdiag(R_e^T, R_e^T) J, eq. 3.87); default the base frame
                (Pinocchio ``LOCAL_WORLD_ALIGNED``).

        Returns:
            Shape (6, n) or (N, 6, n).
        """
        if frame is None and local is False:  # the common case, without the look-ups
            try:
                if q.dtype is self._fast:  # type: ignore[union-attr]
                    J = _frame_jacobian(self._model, self._data, q, self._ee_id, _LWA)
                    if _isfinite(_ss(q)):
                        return J
            except (AttributeError, TypeError, ValueError):
                pass
        fid = self._ee_id if frame is None else self._frame_id(frame)
        rf = _LOCAL if flag(local, "local") else _LWA
        try:
            if q.dtype is self._fast:  # type: ignore[union-attr]
                J = _frame_jacobian(self._model, self._data, q, fid, rf)
                if _isfinite(_ss(q)):
                    return J
        except (AttributeError, TypeError, ValueError):
            pass
        return self._call(lambda x: self._J_one(x, fid, rf), (q,), ("q",), (6, self.n))

    def _J_A_one(self, q: FloatArray, fid: int, rep: str) -> FloatArray:
        J = self._J_one(q, fid, _LWA)
        R = _update_frame(self._model, self._data, fid).rotation
        J[3:] = T_inverse(R, rep) @ J[3:]
        return J

    def J_A(self, q: ArrayLike, rep: str = "zyz", frame: str | None = None) -> FloatArray:
        """Analytical Jacobian J_A = T_A^{-1}(phi_e) J (book eq. 3.66), xdot_e = J_A qd with
        x_e = [p_e; phi_e].

        Args:
            q: Joint variables, shape (n,) or (N, n) [rad or m].
            rep: ``"zyz"`` (Euler ZYZ, eq. 3.64), ``"rpy"`` (R = Rz(phi) Ry(theta) Rx(psi)),
                ``"xyz"`` (R = Rx(phi) Ry(theta) Rz(psi)) or ``"rotvec"`` (exponential
                coordinates); see :data:`pinmodel.analytical.REPRESENTATIONS`.
            frame: Frame name; default the end effector.

        Returns:
            Shape (6, n) or (N, 6, n).

        Raises:
            SingularityError: at a representation singularity of ``rep`` (sin theta = 0 for
                ZYZ, cos theta = 0 for RPY and XYZ), where T_A is not invertible.
        """
        if rep not in REPRESENTATIONS:
            raise InputError(f"rep must be one of {', '.join(REPRESENTATIONS)}; got {rep!r}")
        fid = self._ee_id if frame is None else self._frame_id(frame)
        try:
            if q.dtype is self._fast:  # type: ignore[union-attr]
                J = _frame_jacobian(self._model, self._data, q, fid, _LWA)
                if _isfinite(_ss(q)):
                    R = _update_frame(self._model, self._data, fid).rotation
                    J[3:] = T_inverse(R, rep).dot(J[3:])
                    return J
        except (AttributeError, TypeError, ValueError):
            pass
        return self._call(lambda x: self._J_A_one(x, fid, rep), (q,), ("q",), (6, self.n))

    def euler(self, q: ArrayLike, rep: str = "zyz", frame: str | None = None) -> FloatArray:
        """phi_e: the frame's orientation in ``rep`` (see
        :data:`pinmodel.analytical.REPRESENTATIONS`: ZYZ, RPY, XYZ angles or the rotation
        vector), shape (3,) [rad], first branch (theta in (0, pi) for ZYZ, (-pi/2, pi/2) for RPY
        and XYZ, |phi| in [0, pi] for the rotation vector)."""
        from pinmodel.analytical import angles

        if rep not in REPRESENTATIONS:
            raise InputError(f"rep must be one of {', '.join(REPRESENTATIONS)}; got {rep!r}")
        T = self.fk(q, frame)
        if T.ndim != 2:
            raise InputError("euler takes one configuration")
        return np.array(angles(T[:3, :3], rep))

    def _J_dot_one(self, q: FloatArray, qd: FloatArray, fid: int) -> FloatArray:
        pin.computeJointJacobiansTimeVariation(self._model, self._data, self._config(q), qd)
        pin.updateFramePlacements(self._model, self._data)
        J_dot = pin.getFrameJacobianTimeVariation(self._model, self._data, fid, _LWA)
        return J_dot if J_dot.ndim == 2 else J_dot.reshape(6, self.n)

    def J_dot(self, q: ArrayLike, qd: ArrayLike, frame: str | None = None) -> FloatArray:
        """Time derivative of the geometric Jacobian dJ/dt (book eq. 3.119 uses it:
        [pddot_e; omegadot_e] = J qdd + Jdot qd), base frame.

        Returns:
            Shape (6, n) or (N, 6, n).
        """
        fid = self._ee_id if frame is None else self._frame_id(frame)
        return self._call(
            lambda a, b: self._J_dot_one(a, b, fid), (q, qd), ("q", "qd"), (6, self.n)
        )

    # -- dynamics -------------------------------------------------------------------------
    def _friction(self, qd: FloatArray) -> FloatArray:
        if self._asymmetric:  # sgn(qd) (F_s + dF_s sgn(qd)) + F_v qd, in place (fewer temporaries)
            s = np.sign(qd)
            tau_f = self._dF_s * s
            tau_f += self.F_s
            tau_f *= s
            tau_f += self.F_v * qd
            return tau_f
        if self._has_coulomb:
            return self.F_v * qd + self.F_s * np.sign(qd)
        return self.F_v * qd

    def friction(self, qd: ArrayLike) -> FloatArray:
        """Joint friction (book eq. 7.83 with an asymmetric Coulomb term), shape (n,) or (N, n):
        tau_f = F_v qd + F_s+ where qd > 0, F_v qd - F_s- where qd < 0, 0 where qd = 0
        (= F_v qd + F_s sgn(qd) when F_s+ = F_s- = F_s) [N m or N]."""
        qd_arr = self._q_slow(qd, "qd")
        return self._friction(qd_arr)

    def B(self, q: ArrayLike) -> FloatArray:
        """Inertia matrix B(q) (book eq. 7.32), rotors included as k_r^2 I_m on the diagonal.

        Args:
            q: Joint variables, shape (n,) or (N, n) [rad or m].

        Returns:
            Symmetric positive definite, shape (n, n) or (N, n, n) [kg m^2 or kg].
        """
        try:
            if q.dtype is self._fast:  # type: ignore[union-attr]
                B = _crba(self._model, self._data, q)  # a 2-D q raises TypeError at once
                if _isfinite(_ss(q)):
                    return B
        except (AttributeError, TypeError, ValueError):
            pass
        return self._call(self._B_one, (q,), ("q",), (self.n, self.n), raw=_crba)

    def _B_one(self, q: FloatArray) -> FloatArray:
        return _crba(self._model, self._data, self._config(q))

    def g(self, q: ArrayLike) -> FloatArray:
        """Gravity torques g(q) = (dU/dq)^T (book eq. 7.39), shape (n,) or (N, n) [N m or N]."""
        try:
            if q.dtype is self._fast:  # type: ignore[union-attr]
                g = _gravity(self._model, self._data, q)
                if _isfinite(_ss(q)):
                    return g
        except (AttributeError, TypeError, ValueError):
            pass
        q_arr = self._q_slow(q, "q")
        if q_arr.ndim == 2 and q_arr.shape[0] >= _PARALLEL_MIN and not self._continuous:
            zeros = np.zeros((self.n, q_arr.shape[0]))
            threads = self._threads()
            out = pin.rneaInParallel(threads, self._get_pool(threads), q_arr.T, zeros, zeros)
            return _rows(out, q_arr.shape[0], self.n)
        return self._call(self._g_one, (q_arr,), ("q",), (self.n,))

    def _g_one(self, q: FloatArray) -> FloatArray:
        return _gravity(self._model, self._data, self._config(q))

    def C(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """Coriolis and centrifugal matrix C(q, qd) from the Christoffel symbols (book eq.
        7.45), so that Bdot - 2C is skew-symmetric. Shape (n, n) or (N, n, n)."""
        try:
            if q.dtype is self._fast and qd.dtype is _F64:  # type: ignore[union-attr]
                C = _coriolis(self._model, self._data, q, qd)
                if _isfinite(_ss(q) + _ss(qd)):
                    return C
        except (AttributeError, TypeError, ValueError):
            pass
        return self._call(self._C_one, (q, qd), ("q", "qd"), (self.n, self.n), raw=_coriolis)

    def _C_one(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        try:
            return _coriolis(self._model, self._data, self._config(q), qd)
        except ValueError as exc:
            raise InputError(str(exc)) from None

    def n_(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """n(q, qd) = C(q, qd) qd + tau_f(qd) + g(q) (book eq. 7.82 with :meth:`friction`),
        shape (n,) or (N, n). (Named ``n_`` because ``n`` is the number of joints.)"""
        return self._call(self._n_one, (q, qd), ("q", "qd"), (self.n,))

    def _n_one(self, q: FloatArray, qd: FloatArray) -> FloatArray:
        out = _nle(self._model, self._data, self._config(q), qd)
        if self._has_friction:
            out += self._friction(qd)
        return out

    def inverse_dynamics(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        qdd: ArrayLike,
        h_e: ArrayLike | None = None,
        *,
        local: bool = False,
    ) -> FloatArray:
        """Joint torques by RNEA (book sec. 7.5):
        tau = B(q) qdd + C(q, qd) qd + tau_f(qd) + g(q) + J^T(q) h_e, tau_f of :meth:`friction`.

        Args:
            q, qd, qdd: Joint positions, velocities, accelerations, shape (n,) or (N, n).
            h_e: End-effector wrench [f_e; mu_e] exerted on the environment, at the end
                effector's origin, shape (6,) or (N, 6) [N, N m]; None for free motion.
            local: h_e in the end effector's own axes (the book's h_e^e; RTB's ``fext``, and
                ModernRobotics' ``Ftip`` with its moment and force swapped) instead of the
                base frame's.

        Returns:
            tau, shape (n,) or (N, n) [N m or N].
        """
        if h_e is None:
            # Inputs are checked through the output: a NaN or inf in q, qd or qdd reaches tau
            # (IEEE arithmetic, no data-dependent branch in RNEA), and n numbers are cheaper to
            # sum than 3n. A non-finite tau sends the call to the slow path, which names the
            # bad input.
            try:
                if q.dtype is self._fast and qd.dtype is _F64 and qdd.dtype is _F64:  # type: ignore[union-attr]
                    tau = _rnea(self._model, self._data, q, qd, qdd)
                    if self._has_friction:
                        tau += self._friction(qd)  # type: ignore[arg-type]
                    if _isfinite(_ss(tau)):
                        return tau
            except (AttributeError, TypeError, ValueError):
                pass
            return self._rnea_slow(q, qd, qdd)
        return self._with_wrench(self._id_one, (q, qd, qdd), ("q", "qd", "qdd"), h_e, local)

    def _rnea_slow(self, q: Any, qd: Any, qdd: Any) -> FloatArray:
        arrays = [
            self._q_slow(a, nm) for a, nm in zip((q, qd, qdd), ("q", "qd", "qdd"), strict=True)
        ]
        if all(a.ndim == 2 for a in arrays) and len({a.shape[0] for a in arrays}) == 1:
            return self._rnea_batch(*arrays)
        return self._call(self._id_one, tuple(arrays), ("q", "qd", "qdd"), (self.n,))

    def _id_one(
        self,
        q: FloatArray,
        qd: FloatArray,
        qdd: FloatArray,
        h: FloatArray | None = None,
        local: bool = False,
    ) -> FloatArray:
        try:
            tau = _rnea(self._model, self._data, self._config(q), qd, qdd)
        except ValueError as exc:
            raise InputError(str(exc)) from None
        if self._has_friction:
            tau += self._friction(qd)
        if h is not None:
            tau += self._JT(q, h, local)
        return tau

    def _with_wrench(
        self,
        fn: Callable[..., FloatArray],
        args: tuple[Any, ...],
        names: tuple[str, ...],
        h_e: ArrayLike,
        local: bool = False,
    ) -> FloatArray:
        """fn(*args) + J^T h_e (inverse dynamics) or fn with tau - J^T h_e (direct); h_e in
        the end effector's axes when ``local``."""
        local = flag(local, "local")
        h = as_array(h_e, 6, "h_e", unit=" [N, N m]")
        arrays = [self._q_slow(a, nm) for a, nm in zip(args, names, strict=True)]
        if h.ndim == 1 and all(a.ndim == 1 for a in arrays):
            return fn(*arrays, h=h, local=local)
        N = max(a.shape[0] for a in [*arrays, h] if a.ndim == 2)
        try:
            full = [np.broadcast_to(a, (N, a.shape[-1])) for a in [*arrays, h]]
        except ValueError:
            raise InputError("batched inputs must share their first dimension N") from None
        out = np.empty((N, self.n))
        for k in range(N):
            *xs, hk = (a[k] for a in full)
            out[k] = fn(*xs, h=hk, local=local)
        return out

    def _JT(self, q: FloatArray, h: FloatArray, local: bool = False) -> FloatArray:
        return self._J_one(q, self._ee_id, _LOCAL if local else _LWA).T @ h

    def _rnea_batch(self, Q: FloatArray, QD: FloatArray, QDD: FloatArray) -> FloatArray:
        if Q.shape[0] < _PARALLEL_MIN or self._continuous:
            return self._call(self._id_one, (Q, QD, QDD), ("q", "qd", "qdd"), (self.n,))
        threads = self._threads()
        tau = _rows(pin.rneaInParallel(threads, self._get_pool(threads), Q.T, QD.T, QDD.T),
                    Q.shape[0], self.n)  # fmt: skip
        if self._has_friction:
            tau += self._friction(QD)
        return tau

    def _threads(self) -> int:
        """Threads of Pinocchio's parallel batches: the usable cores (at most 8), or the
        ``PINMODEL_THREADS`` environment variable (1: no thread pool, e.g. in a process that
        forks, as mutation testing does: an OpenMP pool does not survive a fork)."""
        return _batch_threads()

    def _get_pool(self, threads: int) -> Any:
        if self._pool is None or self._pool.size() < threads:
            self._pool = pin.ModelPool(self._model, threads)
        return self._pool

    def forward_dynamics(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        tau: ArrayLike,
        h_e: ArrayLike | None = None,
        *,
        local: bool = False,
    ) -> FloatArray:
        """Joint accelerations by ABA (book sec. 7.6, direct dynamics):
        qdd = B(q)^{-1} (tau - C(q, qd) qd - tau_f(qd) - g(q) - J^T(q) h_e), tau_f of
        :meth:`friction`.

        Args:
            q, qd: Joint positions and velocities, shape (n,) or (N, n).
            tau: Joint torques, shape (n,) or (N, n) [N m or N].
            h_e: End-effector wrench [f_e; mu_e] on the environment, or None.
            local: h_e in the end effector's own axes instead of the base frame's.

        Returns:
            qdd, shape (n,) or (N, n) [rad/s^2 or m/s^2].
        """
        if h_e is None:
            # As in inverse_dynamics, the inputs are checked through the output qdd.
            try:
                if (
                    q.dtype is self._fast  # type: ignore[union-attr]
                    and qd.dtype is _F64  # type: ignore[union-attr]
                    and tau.dtype is _F64  # type: ignore[union-attr]
                    and not self._kinematic_only
                ):
                    tau_net = tau - self._friction(qd) if self._has_friction else tau  # type: ignore[operator, arg-type]
                    qdd = _aba(self._model, self._data, q, qd, tau_net)
                    if _isfinite(_ss(qdd)):
                        return qdd
            except (AttributeError, TypeError, ValueError):
                pass
            arrays = [
                self._q_slow(a, nm) for a, nm in zip((q, qd, tau), ("q", "qd", "tau"), strict=True)
            ]
            if all(a.ndim == 2 for a in arrays) and len({a.shape[0] for a in arrays}) == 1:
                return self._aba_batch(*arrays)
            return self._call(self._fd_one, tuple(arrays), ("q", "qd", "tau"), (self.n,))
        return self._with_wrench(self._fd_one, (q, qd, tau), ("q", "qd", "tau"), h_e, local)

    @property
    def kinematic_only(self) -> bool:
        """True when the model carries no mass and no rotor inertia: kinematics only (B = 0,
        and :meth:`forward_dynamics` is refused)."""
        return self._kinematic_only

    def _fd_one(
        self,
        q: FloatArray,
        qd: FloatArray,
        tau: FloatArray,
        h: FloatArray | None = None,
        local: bool = False,
    ) -> FloatArray:
        if self._kinematic_only:
            raise ModelError(
                f"{self.name}: the model has no mass: B(q) = 0 and the direct dynamics is "
                "undefined (give the links inertial parameters)"
            )
        if self._has_friction:
            tau = tau - self._friction(qd)
        if h is not None:
            tau = tau - self._JT(q, h, local)
        try:
            return _aba(self._model, self._data, self._config(q), qd, tau)
        except ValueError as exc:
            raise InputError(str(exc)) from None

    def _aba_batch(self, Q: FloatArray, QD: FloatArray, TAU: FloatArray) -> FloatArray:
        if Q.shape[0] < _PARALLEL_MIN or self._continuous or self._kinematic_only:
            return self._call(self._fd_one, (Q, QD, TAU), ("q", "qd", "tau"), (self.n,))
        if self._has_friction:
            TAU = TAU - self._friction(QD)
        threads = self._threads()
        qdd = pin.abaInParallel(threads, self._get_pool(threads), Q.T, QD.T, TAU.T)
        return _rows(qdd, Q.shape[0], self.n)

    # -- statics and energy ---------------------------------------------------------------
    def joint_torques(
        self, q: ArrayLike, h_e: ArrayLike, frame: str | None = None, *, local: bool = False
    ) -> FloatArray:
        """Statics: tau = J^T(q) h_e balances the wrench h_e = [f_e; mu_e] exerted by the end
        effector (book eq. 3.111), at the frame's origin, in the base frame's axes, or in the
        frame's own axes with ``local`` (tau = J^e^T h_e^e, the same torques). Shape (n,) or
        (N, n) [N m or N]."""
        h = as_array(h_e, 6, "h_e", unit=" [N, N m]")
        J = self.J(q, frame, local=local)
        return np.einsum("...ji,...j->...i", J, h) if (J.ndim == 3 or h.ndim == 2) else J.T @ h

    def ee_velocity(self, q: ArrayLike, qd: ArrayLike, frame: str | None = None) -> FloatArray:
        """The dual map of statics: v_e = [pdot_e; omega_e] = J(q) qd (book eq. 3.56, 3.113),
        base frame, shape (6,) or (N, 6) [m/s, rad/s]."""
        qd_arr = self._q_slow(qd, "qd")
        J = self.J(q, frame)
        return np.einsum("...ij,...j->...i", J, qd_arr)

    def wrench_from_torques(
        self, q: ArrayLike, tau: ArrayLike, frame: str | None = None
    ) -> FloatArray:
        """The end-effector wrench h_e that the joint torques tau balance: the least-squares
        (minimum-norm) solution of J^T h_e = tau, exact when J is square and non-singular.
        Wrenches in N(J^T) need no torque and cannot be recovered (book sec. 3.8.2)."""
        tau_arr = self._q_slow(tau, "tau")
        J = self.J(q, frame)
        if J.ndim == 2 and tau_arr.ndim == 1:
            return np.asarray(np.linalg.lstsq(J.T, tau_arr, rcond=None)[0], dtype=np.float64)
        return np.einsum("...ij,...j->...i", np.linalg.pinv(np.swapaxes(J, -1, -2)), tau_arr)

    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> FloatArray | float:
        """T = 1/2 qd^T B(q) qd (book eq. 7.31), rotors included [J]."""
        qd_arr = self._q_slow(qd, "qd")
        B = self.B(q)
        energy = 0.5 * np.einsum("...i,...ij,...j->...", qd_arr, B, qd_arr)
        return float(energy) if energy.ndim == 0 else energy

    def potential_energy(self, q: ArrayLike) -> FloatArray | float:
        """U = -sum_i m_i g_0^T p_Ci (book eq. 7.36) [J]."""

        def one(x: FloatArray) -> FloatArray:
            return np.array([pin.computePotentialEnergy(self._model, self._data, self._config(x))])

        out = self._call(one, (q,), ("q",), (1,))
        return float(out[0]) if out.ndim == 1 else out[:, 0]

    # -- linear in the parameters ---------------------------------------------------------
    def parameters(self) -> FloatArray:
        """Dynamic parameters pi with tau = Y(q, qd, qdd) pi (book eq. 7.81), per joint body in
        the book's order: m, m l_C (3), inertia about the body-frame origin (xx, xy, xz, yy,
        yz, zz), then the rotor term I_a (armature k_r^2 I_m), then F_v, F_s+ and F_s- per joint.
        Shape (14 n,): 10 n body parameters, then n rotor, n viscous, n Coulomb F_s+ (qd > 0)
        and n Coulomb F_s- (qd < 0) terms (a symmetric model has F_s+ = F_s- = F_s). The
        body frame is the frame of joint i as Pinocchio holds it (for
        a DH robot: DH frame i in the modified convention, F_{i-1} Rz(q_i) in the standard)."""
        per = []
        for jid in range(1, self._model.njoints):
            p = self._model.inertias[jid].toDynamicParameters()
            per.append(p[_BOOK_ORDER])
        pi = np.concatenate(
            [np.array(per).reshape(-1), self.armature, self.F_v, self.F_s_pos, self.F_s_neg]
        )
        return pi

    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> FloatArray:
        """Y(q, qd, qdd) with tau = Y pi exactly (book eq. 7.81); pi from :meth:`parameters`.
        The Coulomb columns are diag(qd > 0) for F_s+ and -diag(qd < 0) for F_s-.
        Shape (n, 14 n) or (N, n, 14 n)."""
        n = self.n

        def one(a: FloatArray, b: FloatArray, c: FloatArray) -> FloatArray:
            Y = pin.computeJointTorqueRegressor(self._model, self._data, self._config(a), b, c)
            Yb = Y.reshape(n, -1, 10)[:, :, _BOOK_ORDER].reshape(n, -1)
            positive = np.diag((b > 0.0).astype(np.float64))
            negative = -np.diag((b < 0.0).astype(np.float64))
            return np.hstack([Yb, np.diag(c), np.diag(b), positive, negative])

        return self._call(one, (q, qd, qdd), ("q", "qd", "qdd"), (n, 14 * n))

    # -- sampling -------------------------------------------------------------------------
    def random_q(
        self, N: int | None = None, seed: int | np.random.Generator | None = None
    ) -> FloatArray:
        """Uniform random configurations within the joint limits, shape (n,) or (N, n).

        Args:
            N: Number of configurations; None: one, shape (n,).
            seed: An integer >= 0, a numpy Generator (its stream continues), or None.

        Raises:
            InputError: a bad seed or N.
        """
        generator = rng(seed)
        if N is not None and (isinstance(N, bool) or not isinstance(N, int | np.integer) or N < 1):
            raise InputError(f"N must be an integer >= 1 or None; got {N!r}")
        size = None if N is None else (int(N), self.n)
        return generator.uniform(self.lower, self.upper, size=size)

    def plot(self, q: ArrayLike, t: ArrayLike | None = None, **options: Any) -> Any:
        """Draw the robot at q (n,) in matplotlib: the stick figure through its DH frames (a
        robot from a DH table) or joint frames, each a triad; q of shape (N, n) (at times t
        [s]) animates it. See :func:`pinmodel.plot.plot` for ``options``; returns the Axes or
        the animation."""
        from pinmodel.plot import plot

        return plot(self, q, t, **options)

    def __str__(self) -> str:
        """The robot as ``pinmodel info`` prints it: its DH table (convention, a, alpha, d,
        theta, offsets, limits in degrees, masses, motors, friction) for a robot built from one,
        then the joints, limits, bodies, frames and named configurations of the model."""
        from pinmodel._describe import describe_model, describe_table

        model = describe_model(self)
        if self.dh is None:
            return model
        return f"{describe_table(self.dh)}\n\nthe model built from it:\n{model}"

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, n={self.n}, ee={self.ee!r})"
