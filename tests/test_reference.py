"""pinmodel.reference, the NumPy implementation of the book, against independent computations.

Independent means: raw Pinocchio (crba, rnea, computeCoriolisMatrix, ...), finite differences,
algebraic identities of the equations of motion, the closed form of the Lagrange course notes,
and the reference built from a DH table against the reference built from the URDF of that
table (which checks the DH -> URDF conversion, not the reference against itself).

Tolerances (float64, eps = 2.2e-16):
* Kinematics (fk, J): 1e-12 absolute [m or -]: a product of n <= 7 4x4 matrices with entries
  <= 1 m, each side rounding a few ulps per factor.
* Dynamics (B, C, g, tau): 1e-10 relative to the largest entry of the expected array. Sums of
  O(n^2) products of masses, lever arms and inertias, each with relative rounding of a few eps;
  1e-10 leaves three orders of magnitude above the ~1e-14 seen.
* Finite differences: stated at each test, from step h: central differences have truncation
  error O(h^2) and rounding error O(eps / h).
"""

from __future__ import annotations

import ast
import math
import subprocess
import sys
import tempfile
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import assert_close
from pinmodel import spatial
from pinmodel.dh import DHTable, Friction, Motor, load_dh
from pinmodel.errors import InputError, ModelError, NotFoundError, SingularityError, URDFError
from pinmodel.inertia import MassProperties
from pinmodel.library import dh_names, example_robot
from pinmodel.reference import ReferenceChain
from pinmodel.reference.dynamics import inertia_matrix
from pinmodel.urdf import dh_to_urdf, urdf_to_string

REFERENCE_DIR = Path(__file__).resolve().parents[1] / "src" / "pinmodel" / "reference"
KIN_TOL = 1e-12
DYN_RTOL = 1e-10
DYNAMIC_TABLES = [name for name in dh_names() if load_dh(name).has_dynamics]
PINOCCHIO_TABLES = ["puma560", "ur5", "panda", "two_link_planar"]

# The PUMA 560's link 1 has m = 0 and I_yy = 0.35 kg m^2 about the joint-1 axis (Corke's data):
# the DH-vs-URDF and Pinocchio tests on it guard the fix of commit 75124e2 (from_dh.py used to
# drop the <inertial> of a zero-mass link, lowering B_11 of the URDF by 0.35 kg m^2).


def _close(actual: Any, expected: Any, what: str, rtol: float = DYN_RTOL) -> None:
    """Entrywise |actual - expected| <= rtol * max(|expected|, 1e-300)."""
    scale = max(float(np.abs(np.asarray(expected)).max()), 1e-300)
    assert_close(actual, expected, rtol * scale, what=what)


def _random_inertia(rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    """A physical inertia: a random box's principal moments, rotated randomly."""
    a, b, c = rng.uniform(0.05, 0.5, size=3)
    moments = scale * np.array([b * b + c * c, a * a + c * c, a * a + b * b]) / 12.0
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return Q @ np.diag(moments) @ Q.T


def _synthetic_table(convention: str = "standard", seed: int = 7) -> DHTable:
    """A 6-joint table with two prismatic joints, offsets, masses, full inertias, motors,
    friction, a base and a tool transform, and a tilted gravity: every field in use."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(6):
        prismatic = i in (1, 4)
        rows.append(
            {
                "a": rng.normal() * 0.3,
                "alpha": rng.uniform(-math.pi, math.pi),
                "d": 0.0 if prismatic else rng.normal() * 0.3,
                "theta": rng.uniform(-math.pi, math.pi) if prismatic else 0.0,
                "joint_type": "prismatic" if prismatic else "revolute",
                "offset": rng.normal(),
                "inertial": MassProperties(
                    rng.uniform(0.5, 5.0), rng.normal(size=3) * 0.2, _random_inertia(rng)
                ),
                "motor": Motor(rng.uniform(1e-5, 1e-4), 50.0),
                "friction": Friction(rng.uniform(0, 2), rng.uniform(0, 1)),
            }
        )
    T_base = spatial.transform(spatial.rot_z(0.4) @ spatial.rot_y(-1.1), [0.3, -0.2, 0.5])
    T_tool = spatial.transform(spatial.rot_x(0.9) @ spatial.rot_z(2.0), [0.01, 0.02, 0.15])
    return DHTable.from_rows(
        rows,
        convention,
        name=f"synthetic_{convention}",
        T_base=T_base,
        T_tool=T_tool,
        gravity=[1.2, -0.7, -9.6],
    )


# A hand-written serial URDF that uses what the DH tables never produce: a fixed mount with a
# rotation before the first joint, unit-less (non-normalised) and negative axes, a continuous
# joint, a prismatic joint along an oblique axis, inertials with rpy origins and products of
# inertia, a massive link folded through a fixed joint on the chain, a fixed branch off the chain
# (a sensor) and a massive tool link, <dynamics>, and pinmodel's extension (gravity, motors as
# armature and as rotor_inertia/gear_ratio, end effector).
SYNTHETIC_URDF = """<?xml version="1.0"?>
<robot name="synthetic">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.2 0.5"/>
  </joint>
  <link name="base">
    <inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/>
    <axis xyz="0.3 -0.5 0.8"/>
    <limit lower="-3" upper="3" effort="100" velocity="5"/>
    <dynamics damping="0.5" friction="0.2"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.05 0.02 0.1" rpy="0.4 -0.3 1.1"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0.002" ixz="-0.001" iyy="0.04" iyz="0.003" izz="0.05"/>
    </inertial>
  </link>
  <joint name="j2" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0.1" rpy="-1.2 0.1 0.0"/>
    <axis xyz="0 1 0"/>
    <dynamics damping="0.1"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.15 0.0 0.0" rpy="0 0.5 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="sensor_mount" type="fixed">
    <parent link="l2"/><child link="sensor"/>
    <origin xyz="0.1 0.05 0.02" rpy="0.7 0 -0.4"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0.3"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="l2_extension" type="fixed">
    <parent link="l2"/><child link="l2b"/>
    <origin xyz="0.3 0 0" rpy="0 0 0.25"/>
  </joint>
  <link name="l2b">
    <inertial>
      <origin xyz="0.02 0.01 0" rpy="0.2 0.1 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.005" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="l2b"/><child link="l3"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
    <dynamics damping="2.0" friction="1.0"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.0 0.0 0.05" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="j4" type="revolute">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0 0.1 0.1" rpy="0.5 0.5 0.5"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3" upper="3" effort="100" velocity="5"/>
  </joint>
  <link name="l4">
    <inertial>
      <origin xyz="0.03 -0.02 0.04" rpy="-0.3 0.2 0.9"/>
      <mass value="0.6"/>
      <inertia ixx="0.002" ixy="-0.0001" ixz="0.0002" iyy="0.0025" iyz="0.0001" izz="0.003"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="l4"/><child link="tool"/>
    <origin xyz="0 0 0.12" rpy="0.1 -0.4 1.3"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <pinmodel version="1">
    <gravity xyz="0.5 -1.0 -9.7"/>
    <end_effector frame="tool"/>
    <motor joint="j1" armature="0.3"/>
    <motor joint="j3" rotor_inertia="1e-4" gear_ratio="50"/>
  </pinmodel>
</robot>
"""
SYNTHETIC_ARMATURE = {"j1": 0.3, "j3": 1e-4 * 50.0**2}
SYNTHETIC_GRAVITY = np.array([0.5, -1.0, -9.7])


# ----------------------------------------------------------------------------------------------
# Cases: a reference and the matching raw Pinocchio model
# ----------------------------------------------------------------------------------------------


@dataclass
class Case:
    """A reference chain and the same robot in raw Pinocchio."""

    ref: ReferenceChain
    model: pin.Model
    data: pin.Data
    ee_id: int
    coulomb: tuple[np.ndarray, np.ndarray] | None = None  # (F_s+, F_s-) from the DH table

    def q_pin(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration: a continuous joint is (cos q, sin q)."""
        out = pin.neutral(self.model)
        for joint in self.model.joints[1:]:
            angle = q[joint.idx_v]
            if joint.nq == 2:
                out[joint.idx_q : joint.idx_q + 2] = [math.cos(angle), math.sin(angle)]
            else:
                out[joint.idx_q] = angle
        return out


def _urdf_file(table: DHTable, tmp_path: Path) -> tuple[Path, str]:
    text = urdf_to_string(dh_to_urdf(table))
    path = tmp_path / f"{table.name}.urdf"
    path.write_text(text, encoding="utf-8")
    return path, text


def _pin_from_text(text: str, armature: np.ndarray, gravity: np.ndarray) -> pin.Model:
    model = pin.buildModelFromXML(text)
    model.armature = np.asarray(armature, dtype=float)
    model.gravity.linear = np.asarray(gravity, dtype=float)
    return model


def _case(name: str, source: str, tmp_path: Path) -> Case:
    """``name``: a library table, "erd_ur5" (example-robot-data) or "synthetic_urdf";
    ``source``: "dh" or "urdf", how the reference is built."""
    if name == "erd_ur5":
        path, _, ee = example_robot("ur5")
        model = pin.buildModelFromUrdf(str(path))
        ref = ReferenceChain.from_urdf(path, ee=ee)
    elif name == "synthetic_urdf":
        path = tmp_path / "synthetic.urdf"
        path.write_text(SYNTHETIC_URDF, encoding="utf-8")
        ref = ReferenceChain.from_urdf(path)
        model = pin.buildModelFromXML(SYNTHETIC_URDF)
        model.armature = np.array(
            [SYNTHETIC_ARMATURE.get(model.names[j], 0.0) for j in range(1, model.njoints)]
        )
        model.gravity.linear = SYNTHETIC_GRAVITY
        ee = "tool"
    else:
        table = load_dh(name)
        path, text = _urdf_file(table, tmp_path)
        armature = [row.motor.armature if row.motor else 0.0 for row in table.rows]
        model = _pin_from_text(text, np.array(armature), table.gravity)
        ref = ReferenceChain.from_dh(table) if source == "dh" else ReferenceChain.from_urdf(path)
        ee = table.ee
        sides = [
            (r.friction.coulomb_positive, r.friction.coulomb_negative) if r.friction else (0, 0)
            for r in table.rows
        ]
        coulomb = (np.array([p for p, _ in sides]), np.array([n for _, n in sides]))
        return Case(ref, model, model.createData(), model.getFrameId(ee), coulomb)
    return Case(ref, model, model.createData(), model.getFrameId(ee))


PIN_CASES = [
    *[pytest.param(name, "dh", id=f"{name}-dh") for name in PINOCCHIO_TABLES],
    *[pytest.param(name, "urdf", id=f"{name}-urdf") for name in PINOCCHIO_TABLES],
    pytest.param("erd_ur5", "urdf", id="erd_ur5-urdf"),
    pytest.param("synthetic_urdf", "urdf", id="synthetic-urdf"),
]


def _states(ref: ReferenceChain, rng: np.random.Generator, count: int = 8) -> list:
    """Random (q, qd, qdd) with joint values in [-pi, pi] (prismatic: [-0.4, 0.4] m)."""
    out = []
    span = np.where(ref.chain.revolute, math.pi, 0.4)
    for _ in range(count):
        q = rng.uniform(-span, span)
        out.append((q, rng.normal(size=ref.n) * 1.5, rng.normal(size=ref.n) * 2.0))
    return out


# ----------------------------------------------------------------------------------------------
# Independence from Pinocchio
# ----------------------------------------------------------------------------------------------


def test_reference_sources_never_import_pinocchio():
    files = sorted(REFERENCE_DIR.glob("*.py"))
    assert len(files) >= 5, f"expected the reference package's modules, found {files}"
    for path in files:
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            for imported in names:
                assert imported.split(".")[0] != "pinocchio", f"{path.name} imports {imported}"
                assert imported != "pinmodel.urdf.verify", f"{path.name} imports {imported}"


def test_using_the_reference_loads_no_pinocchio(tmp_path):
    """Import the reference, build it from a table and from a URDF, compute the dynamics: no
    module of the process (pinmodel.dh, .spatial, .inertia, yourdfpy, ...) pulls Pinocchio in."""
    table = load_dh("ur5")
    path, _ = _urdf_file(table, tmp_path)
    script = textwrap.dedent(
        f"""
        import sys
        import numpy as np
        import pinmodel.reference
        from pinmodel.dh import load_dh
        ref = pinmodel.reference.ReferenceChain.from_dh(load_dh("ur5"))
        ref2 = pinmodel.reference.ReferenceChain.from_urdf({str(path)!r})
        q = np.linspace(-1, 1, 6)
        ref.C(q, q), ref2.rnea(q, q, q), ref.J_A(q)
        loaded = sorted(m for m in sys.modules if m.split(".")[0] in ("pinocchio", "pin"))
        print("LOADED", loaded)
        """
    )
    src = str(REFERENCE_DIR.parents[1])
    result = subprocess.run(
        [sys.executable, "-c", script],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": src, "PATH": "/usr/bin:/bin"},
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "LOADED []" in result.stdout, result.stdout


# ----------------------------------------------------------------------------------------------
# DH table vs the URDF made from it
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", dh_names())
def test_dh_frames_equal_the_tables_own_product(name, rng):
    """The reference's DH matrices (written again from eq. 2.52 / Craig 3.6) against
    pinmodel.dh's."""
    table = load_dh(name)
    ref = ReferenceChain.from_dh(table)
    for q, _, _ in _states(ref, rng, 5):
        assert_close(ref.frames(q), table.frames(q), KIN_TOL, what="T_b^i")
        assert_close(ref.fk(q), table.fk(q), KIN_TOL, what="T_b^e")


@pytest.mark.parametrize("name", dh_names())
def test_dh_and_urdf_kinematics_agree(name, rng, tmp_path):
    table = load_dh(name)
    path, _ = _urdf_file(table, tmp_path)
    from_dh, from_urdf = ReferenceChain.from_dh(table), ReferenceChain.from_urdf(path)
    assert from_urdf.n == table.n
    assert from_urdf.joint_names == table.joint_names
    assert from_urdf.ee == table.ee
    for q, _, _ in _states(from_dh, rng, 5):
        assert_close(from_urdf.fk(q), from_dh.fk(q), KIN_TOL, what="T_b^e")
        assert_close(from_urdf.J(q), from_dh.J(q), KIN_TOL, what="J")


@pytest.mark.parametrize("name", DYNAMIC_TABLES)
def test_dh_and_urdf_dynamics_agree(name, rng, tmp_path):
    table = load_dh(name)
    path, _ = _urdf_file(table, tmp_path)
    from_dh, from_urdf = ReferenceChain.from_dh(table), ReferenceChain.from_urdf(path)
    assert_close(from_urdf.gravity, table.gravity, 0.0, what="g_0")
    assert_close(from_urdf.armature, from_dh.armature, 1e-15, what="armature")
    assert_close(from_urdf.F_v, from_dh.F_v, 0.0, what="F_v")
    assert_close(from_urdf.F_s, from_dh.F_s, 0.0, what="F_s")
    for q, qd, qdd in _states(from_dh, rng, 5):
        _close(from_urdf.B(q), from_dh.B(q), "B")
        _close(from_urdf.g(q), from_dh.g(q), "g")
        _close(from_urdf.C(q, qd), from_dh.C(q, qd), "C")
        _close(from_urdf.rnea(q, qd, qdd), from_dh.rnea(q, qd, qdd), "tau")


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_dh_and_urdf_agree_on_a_table_using_every_field(convention, rng, tmp_path):
    """Prismatic joints, offsets, base and tool transforms, full tensors, motors, friction,
    tilted gravity: none of them is in the library tables all at once."""
    table = _synthetic_table(convention)
    path, _ = _urdf_file(table, tmp_path)
    from_dh, from_urdf = ReferenceChain.from_dh(table), ReferenceChain.from_urdf(path)
    for q, qd, qdd in _states(from_dh, rng, 5):
        assert_close(from_urdf.fk(q), from_dh.fk(q), KIN_TOL, what="T_b^e")
        assert_close(from_urdf.J(q), from_dh.J(q), KIN_TOL, what="J")
        _close(from_urdf.B(q), from_dh.B(q), "B")
        _close(from_urdf.g(q), from_dh.g(q), "g")
        _close(from_urdf.C(q, qd), from_dh.C(q, qd), "C")
        _close(from_urdf.rnea(q, qd, qdd), from_dh.rnea(q, qd, qdd), "tau")


# ----------------------------------------------------------------------------------------------
# Against raw Pinocchio
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "source"), PIN_CASES)
def test_pinocchio_kinematics(name, source, rng, tmp_path):
    case = _case(name, source, tmp_path)
    assert case.model.nv == case.ref.n
    for q, _, _ in _states(case.ref, rng):
        qp = case.q_pin(q)
        pin.framesForwardKinematics(case.model, case.data, qp)
        assert_close(case.ref.fk(q), case.data.oMf[case.ee_id].homogeneous, KIN_TOL, what="fk")
        J = pin.computeFrameJacobian(case.model, case.data, qp, case.ee_id, pin.LOCAL_WORLD_ALIGNED)
        assert_close(case.ref.J(q), J, KIN_TOL, what="J")


@pytest.mark.parametrize(("name", "source"), PIN_CASES)
def test_pinocchio_inertia_matrix(name, source, rng, tmp_path):
    case = _case(name, source, tmp_path)
    for q, _, _ in _states(case.ref, rng):
        M = pin.crba(case.model, case.data, case.q_pin(q))
        M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
        _close(case.ref.B(q), M, "B")


@pytest.mark.parametrize(("name", "source"), PIN_CASES)
def test_pinocchio_gravity_and_coriolis(name, source, rng, tmp_path):
    case = _case(name, source, tmp_path)
    for q, qd, _ in _states(case.ref, rng):
        qp = case.q_pin(q)
        g = pin.computeGeneralizedGravity(case.model, case.data, qp)
        _close(case.ref.g(q), g, "g")
        C = pin.computeCoriolisMatrix(case.model, case.data, qp, qd)
        _close(case.ref.C(q, qd), C, "C")


def _pin_external_force(case: Case, qp: np.ndarray, h_e: np.ndarray) -> list:
    """h_e (exerted BY the end effector, base frame, at its origin) as Pinocchio's fext: the
    wrench exerted ON the last body, about the joint origin, in the joint frame."""
    pin.framesForwardKinematics(case.model, case.data, qp)
    p_e = case.data.oMf[case.ee_id].translation
    f, mu = -h_e[:3], -h_e[3:]
    world = pin.Force(f, mu + np.cross(p_e, f))  # moment about the world origin
    jid = case.model.frames[case.ee_id].parentJoint
    fext = [pin.Force.Zero() for _ in range(case.model.njoints)]
    fext[jid] = case.data.oMi[jid].actInv(world)
    return fext


def _coulomb(qd: np.ndarray, pos: np.ndarray, neg: np.ndarray) -> np.ndarray:
    """F_s+ for qd > 0, -F_s- for qd < 0, 0 at rest, written out."""
    return np.where(qd > 0.0, pos, 0.0) - np.where(qd < 0.0, neg, 0.0)


def _pin_friction(case: Case, qd: np.ndarray) -> np.ndarray:
    """F_v qd + Coulomb (book eq. 7.83, with the two sides) written out, F_v as Pinocchio's
    URDF parser read it (model.damping) and F_s+-/ F_s- from the DH table's rows (or
    Pinocchio's symmetric model.friction for a plain URDF): not the reference's friction."""
    pos, neg = case.coulomb if case.coulomb is not None else (case.model.friction,) * 2
    return case.model.damping * qd + _coulomb(qd, pos, neg)


@pytest.mark.parametrize(("name", "source"), PIN_CASES)
def test_pinocchio_kinetic_energy(name, source, rng, tmp_path):
    """T = sum of the bodies' 1/2 v^T I v (pin.computeKineticEnergy: Pinocchio's forward
    kinematics, no mass matrix; on a copy without armature, since Pinocchio 3.x adds the
    armature term itself only for some joint models) + 1/2 sum_k I_a,k qd_k^2 by hand."""
    case = _case(name, source, tmp_path)
    bodies = pin.Model(case.model)
    bodies.armature[:] = 0.0
    data = bodies.createData()
    for q, qd, _ in _states(case.ref, rng, count=3):
        T_bodies = pin.computeKineticEnergy(bodies, data, case.q_pin(q), qd)
        expected = T_bodies + 0.5 * float(case.model.armature @ qd**2)
        assert case.ref.kinetic_energy(q, qd) == pytest.approx(expected, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize(("name", "source"), PIN_CASES)
def test_pinocchio_inverse_dynamics(name, source, rng, tmp_path):
    """pin.rnea (armature included, friction not: Pinocchio's rnea ignores model.damping and
    model.friction) plus F_v qd + F_s sgn(qd), with and without an end-effector wrench."""
    case = _case(name, source, tmp_path)
    for q, qd, qdd in _states(case.ref, rng):
        qp = case.q_pin(q)
        tau = pin.rnea(case.model, case.data, qp, qd, qdd) + _pin_friction(case, qd)
        _close(case.ref.rnea(q, qd, qdd), tau, "rnea")
        _close(case.ref.inverse_dynamics(q, qd, qdd), tau, "inverse_dynamics")
        h_e = rng.normal(size=6) * 10.0
        fext = _pin_external_force(case, qp, h_e)
        tau_h = pin.rnea(case.model, case.data, qp, qd, qdd, fext) + _pin_friction(case, qd)
        _close(case.ref.rnea(q, qd, qdd, h_e), tau_h, "rnea with h_e")
        _close(case.ref.inverse_dynamics(q, qd, qdd, h_e), tau_h, "inverse_dynamics with h_e")


@pytest.mark.parametrize(("name", "source"), PIN_CASES)
def test_pinocchio_forward_dynamics(name, source, rng, tmp_path):
    """pin.aba on tau minus the friction (Pinocchio's aba has no friction either).

    Tolerance 1e-9 relative: solving with B amplifies the 1e-16 input errors by cond(B),
    up to ~1e5 for the arms with large armatures."""
    case = _case(name, source, tmp_path)
    for q, qd, _ in _states(case.ref, rng):
        tau = rng.normal(size=case.ref.n) * 5.0
        qdd = pin.aba(case.model, case.data, case.q_pin(q), qd, tau - _pin_friction(case, qd))
        _close(case.ref.forward_dynamics(q, qd, tau), qdd, "qdd", rtol=1e-9)


# ----------------------------------------------------------------------------------------------
# Identities of the equations of motion
# ----------------------------------------------------------------------------------------------

IDENTITY_ROBOTS = ["puma560", "ur5", "panda", "two_link_planar", "synthetic_dh", "synthetic_urdf"]


def _ref(name: str, tmp_path: Path) -> ReferenceChain:
    if name == "synthetic_dh":
        return ReferenceChain.from_dh(_synthetic_table("standard"))
    if name == "synthetic_urdf":
        path = tmp_path / "synthetic.urdf"
        path.write_text(SYNTHETIC_URDF, encoding="utf-8")
        return ReferenceChain.from_urdf(path)
    return ReferenceChain.from_dh(load_dh(name))


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_B_symmetric_positive_definite(name, rng, tmp_path):
    ref = _ref(name, tmp_path)
    for q, _, _ in _states(ref, rng):
        B = ref.B(q)
        assert_close(B, B.T, 1e-14 * np.abs(B).max(), what="B - B^T")
        assert np.linalg.eigvalsh(B).min() > 0.0, "B must be positive definite"


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_dB_dt_minus_2C_is_skew_symmetric(name, rng, tmp_path):
    """N = dB/dt - 2C skew-symmetric (book eq. 7.47), dB/dt = sum_k dB/dq_k qd_k."""
    ref = _ref(name, tmp_path)
    for q, qd, _ in _states(ref, rng):
        B_dot = np.einsum("kij,k->ij", ref.dB(q), qd)
        N = B_dot - 2.0 * ref.C(q, qd)
        assert_close(N + N.T, 0.0, 1e-12 * max(np.abs(N).max(), 1.0), what="N + N^T")


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_complex_step_dB_matches_central_differences(name, rng, tmp_path):
    """Central differences with h = 1e-5: truncation h^2 |B'''| ~ 1e-10 |B|, rounding
    eps |B| / h ~ 2e-11 |B|; tolerance 1e-8 relative to max |B|."""
    ref = _ref(name, tmp_path)
    h = 1e-5
    for q, _, _ in _states(ref, rng, 4):
        dB = ref.dB(q)
        scale = np.abs(ref.B(q)).max()
        for k in range(ref.n):
            e = np.zeros(ref.n)
            e[k] = h
            fd = (ref.B(q + e) - ref.B(q - e)) / (2.0 * h)
            assert_close(dB[k], fd, 1e-8 * scale, what=f"dB/dq_{k + 1}")


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_rnea_equals_lagrange_inverse_dynamics(name, rng, tmp_path):
    ref = _ref(name, tmp_path)
    for q, qd, qdd in _states(ref, rng):
        _close(ref.rnea(q, qd, qdd), ref.inverse_dynamics(q, qd, qdd), "tau")
        h_e = rng.normal(size=6) * 20.0
        _close(ref.rnea(q, qd, qdd, h_e), ref.inverse_dynamics(q, qd, qdd, h_e), "tau(h_e)")
        # static: only gravity and the wrench (tau = g + J^T h_e, book eq. 3.111 + 7.39)
        zero = np.zeros(ref.n)
        _close(ref.rnea(q, zero, zero, h_e), ref.g(q) + ref.J(q).T @ h_e, "static tau")


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_forward_dynamics_inverts_inverse_dynamics(name, rng, tmp_path):
    """Tolerance 1e-8 relative to |qdd|: the solve amplifies rounding by cond(B) <= ~1e6."""
    ref = _ref(name, tmp_path)
    for q, qd, qdd in _states(ref, rng):
        h_e = rng.normal(size=6)
        tau = ref.rnea(q, qd, qdd, h_e)
        _close(ref.forward_dynamics(q, qd, tau, h_e), qdd, "qdd", rtol=1e-8)


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_gravity_is_the_gradient_of_the_potential_energy(name, rng, tmp_path):
    """g = dU/dq by central differences, h = 1e-6: truncation h^2 |U'''| ~ 1e-12 |U|, rounding
    eps |U| / h ~ 2e-10 |U|; tolerance 1e-7 relative to max |g| (|U| ~ |g| for m-size arms)."""
    ref = _ref(name, tmp_path)
    h = 1e-6
    for q, _, _ in _states(ref, rng):
        fd = np.array(
            [
                (ref.potential_energy(q + h * e) - ref.potential_energy(q - h * e)) / (2.0 * h)
                for e in np.eye(ref.n)
            ]
        )
        _close(ref.g(q), fd, "g vs dU/dq", rtol=1e-7)


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_power_balance(name, rng, tmp_path):
    """qd^T (tau - g - tau_f) = dT/dt along the motion the torques cause (book eq. 7.48 with
    friction; C does not enter). T(t) = 1/2 qd(t)^T B(q(t)) qd(t) with q(t) = q + t qd +
    t^2 qdd / 2, qd(t) = qd + t qdd, differentiated by a complex step in t (exact to rounding;
    a real central difference loses ~1e-6 here, the wrist accelerations reach 1e3 rad/s^2).
    Tolerance 1e-9 relative to the largest power term: qdd comes from a solve with B."""
    ref = _ref(name, tmp_path)
    h = 1e-30
    for q, qd, _ in _states(ref, rng):
        tau = rng.normal(size=ref.n) * 10.0
        qdd = ref.forward_dynamics(q, qd, tau)
        t = 1j * h
        q_t, qd_t = q + t * qd + 0.5 * t * t * qdd, qd + t * qdd
        dT_dt = (0.5 * qd_t @ inertia_matrix(ref.chain, q_t) @ qd_t).imag / h
        friction = ref.F_v @ qd + _coulomb(qd, np.diag(ref.F_s_pos), np.diag(ref.F_s_neg))
        terms = qd * (tau - ref.g(q) - friction)
        assert abs(dT_dt - terms.sum()) <= 1e-9 * max(np.abs(terms).max(), 1.0), (dT_dt, terms)


@pytest.mark.parametrize("name", IDENTITY_ROBOTS)
def test_geometric_jacobian_by_finite_differences(name, rng, tmp_path):
    """J_P = dp_e/dq and S(J_O,k) = dR_e/dq_k R_e^T, central differences h = 1e-6 (error
    ~1e-10); tolerance 1e-8."""
    ref = _ref(name, tmp_path)
    h = 1e-6
    for q, _, _ in _states(ref, rng, 4):
        J = ref.J(q)
        R = ref.fk(q)[:3, :3]
        for k, e in enumerate(np.eye(ref.n) * h):
            dT = (ref.fk(q + e) - ref.fk(q - e)) / (2.0 * h)
            assert_close(J[:3, k], dT[:3, 3], 1e-8, what=f"J_P column {k + 1}")
            S = dT[:3, :3] @ R.T
            omega = 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])
            assert_close(J[3:, k], omega, 1e-8, what=f"J_O column {k + 1}")


@pytest.mark.parametrize("rep", ["zyz", "rpy"])
@pytest.mark.parametrize("name", ["puma560", "ur5", "panda", "synthetic_dh", "synthetic_urdf"])
def test_analytical_jacobian_by_finite_differences(name, rep, rng, tmp_path):
    """Columns of J_A = d[p_e; phi_e]/dq by central differences, h = 1e-6: truncation ~1e-12,
    rounding ~1e-10 (angles wrapped to (-pi, pi]); tolerance 1e-6, with configurations kept
    1e-2 away from the representation singularity (where T(phi)^{-1} grows like 1/sin)."""
    ref = _ref(name, tmp_path)
    to_angles = spatial.rot_to_euler_zyz if rep == "zyz" else spatial.rot_to_rpy
    h = 1e-6
    checked = 0
    for q, _, _ in _states(ref, rng, 12):
        phi = np.array(to_angles(ref.fk(q)[:3, :3]))
        away = abs(math.sin(phi[1])) if rep == "zyz" else abs(math.cos(phi[1]))
        if away < 1e-2:
            continue
        J_A = ref.J_A(q, rep)
        for k, e in enumerate(np.eye(ref.n) * h):
            a = np.array(to_angles(ref.fk(q + e)[:3, :3]))
            b = np.array(to_angles(ref.fk(q - e)[:3, :3]))
            d_phi = (np.mod(a - b + math.pi, 2 * math.pi) - math.pi) / (2.0 * h)
            d_p = (ref.fk(q + e)[:3, 3] - ref.fk(q - e)[:3, 3]) / (2.0 * h)
            assert_close(J_A[:, k], np.concatenate([d_p, d_phi]), 1e-6, what=f"J_A col {k + 1}")
        checked += 1
    assert checked >= 6, "too few configurations away from the singularity"


def test_analytical_jacobian_singularities():
    # The planar arm's z_e stays along z_0: ZYZ theta = 0 at every configuration.
    planar = ReferenceChain.from_dh(load_dh("two_link_planar"))
    with pytest.raises(SingularityError, match="ZYZ"):
        planar.J_A([0.3, -0.4], "zyz")
    assert planar.J_A([0.3, -0.4], "rpy").shape == (6, 2)  # RPY theta = 0 is regular
    # A tool pitched by pi/2: R = Rz(q) Ry(pi/2), RPY theta = pi/2.
    pitched = DHTable.from_rows(
        [{"a": 0.5, "inertial": MassProperties(1.0)}],
        T_tool=spatial.transform(spatial.rot_y(math.pi / 2)),
    )
    ref = ReferenceChain.from_dh(pitched)
    with pytest.raises(SingularityError, match="RPY"):
        ref.J_A([0.7], "rpy")
    assert ref.J_A([0.7], "zyz").shape == (6, 1)
    with pytest.raises(InputError):
        ref.J_A([0.7], "xyz")


# ----------------------------------------------------------------------------------------------
# Published closed form: the two-link planar arm of the Lagrange course notes
# ----------------------------------------------------------------------------------------------


def test_two_link_arm_closed_form_of_the_lagrange_notes(rng):
    """M. Bouri, EPFL, 'IDM - Lagrange approach' (Nov. 2024), example 'Two-Link Planar Arm RR'
    (robots/two_link_lagrange.toml; the book's eq. 7.82 with the COM at l_i / 2):
        b11 = I1 + m1 (l1/2)^2 + I2 + m2 (l1^2 + (l2/2)^2 + 2 l1 (l2/2) c2)
        b12 = I2 + m2 ((l2/2)^2 + l1 (l2/2) c2),  b22 = I2 + m2 (l2/2)^2
        h = -m2 l1 (l2/2) s2,  C = [[h qd2, h (qd1 + qd2)], [-h qd1, 0]]
        g1 = (m1 l1/2 + m2 l1) g c1 + m2 (l2/2) g c12,  g2 = m2 (l2/2) g c12
    with gravity g along -y of the base. The notes print G with the opposite sign (they write
    g_i = sum m g0^T J_P); the book's g(q) = dU/dq, the torque that holds the arm, is this one."""
    table = load_dh("two_link_lagrange")
    ref = ReferenceChain.from_dh(table)
    l1 = table.rows[0].a
    l2 = table.rows[1].a
    props = [row.inertial for row in table.rows]
    assert props[0] is not None
    assert props[1] is not None
    m1, m2 = props[0].mass, props[1].mass
    I1, I2 = props[0].inertia[2, 2], props[1].inertia[2, 2]
    g0 = -table.gravity[1]
    assert (l1, l2, m1, m2, g0) == (1.0, 1.0, 1.0, 1.0, 9.81)
    for _ in range(10):
        q = rng.uniform(-math.pi, math.pi, 2)
        qd = rng.normal(size=2)
        c1, c2, s2 = math.cos(q[0]), math.cos(q[1]), math.sin(q[1])
        c12 = math.cos(q[0] + q[1])
        lc1, lc2 = l1 / 2, l2 / 2
        b11 = I1 + m1 * lc1**2 + I2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2)
        b12 = I2 + m2 * (lc2**2 + l1 * lc2 * c2)
        b22 = I2 + m2 * lc2**2
        h = -m2 * l1 * lc2 * s2
        C = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]]
        g = [(m1 * lc1 + m2 * l1) * g0 * c1 + m2 * lc2 * g0 * c12, m2 * lc2 * g0 * c12]
        _close(ref.B(q), [[b11, b12], [b12, b22]], "B")
        assert_close(ref.C(q, qd), C, 1e-13, what="C")
        _close(ref.g(q), g, "g")


# ----------------------------------------------------------------------------------------------
# Batches and input validation
# ----------------------------------------------------------------------------------------------


def test_batches_equal_single_evaluations(rng):
    ref = ReferenceChain.from_dh(_synthetic_table("modified"))
    N = 4
    states = _states(ref, rng, N)
    Q = np.array([s[0] for s in states])
    QD = np.array([s[1] for s in states])
    QDD = np.array([s[2] for s in states])
    H = rng.normal(size=(N, 6))
    singles = [
        ("fk", (Q,), lambda k: ref.fk(Q[k]), (N, 4, 4)),
        ("frames", (Q,), lambda k: ref.frames(Q[k]), (N, ref.n + 1, 4, 4)),
        ("J", (Q,), lambda k: ref.J(Q[k]), (N, 6, ref.n)),
        ("J_A", (Q,), lambda k: ref.J_A(Q[k]), (N, 6, ref.n)),
        ("B", (Q,), lambda k: ref.B(Q[k]), (N, ref.n, ref.n)),
        ("g", (Q,), lambda k: ref.g(Q[k]), (N, ref.n)),
        ("C", (Q, QD), lambda k: ref.C(Q[k], QD[k]), (N, ref.n, ref.n)),
        ("friction", (QD,), lambda k: ref.friction(QD[k]), (N, ref.n)),
        ("nonlinear_effects", (Q, QD), lambda k: ref.nonlinear_effects(Q[k], QD[k]), (N, ref.n)),
        ("rnea", (Q, QD, QDD, H), lambda k: ref.rnea(Q[k], QD[k], QDD[k], H[k]), (N, ref.n)),
        (
            "inverse_dynamics",
            (Q, QD, QDD),
            lambda k: ref.inverse_dynamics(Q[k], QD[k], QDD[k]),
            (N, ref.n),
        ),
        (
            "forward_dynamics",
            (Q, QD, QDD, H),
            lambda k: ref.forward_dynamics(Q[k], QD[k], QDD[k], H[k]),
            (N, ref.n),
        ),
        ("kinetic_energy", (Q, QD), lambda k: ref.kinetic_energy(Q[k], QD[k]), (N,)),
        ("potential_energy", (Q,), lambda k: ref.potential_energy(Q[k]), (N,)),
    ]
    for method, args, single, shape in singles:
        batch = getattr(ref, method)(*args)
        assert batch.shape == shape, f"{method}: {batch.shape} != {shape}"
        for k in range(N):
            assert_close(batch[k], single(k), 0.0, what=f"{method}[{k}]")
    z, p = ref.joint_axes(Q)
    assert z.shape == p.shape == (N, ref.n, 3)
    # one h_e for the whole batch
    assert_close(ref.rnea(Q, QD, QDD, H[0]), ref.rnea(Q, QD, QDD, np.tile(H[0], (N, 1))), 0.0)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda r: r.B(np.zeros(5)), "shape"),
        (lambda r: r.B(np.zeros((2, 3, 6))), "shape"),
        (lambda r: r.B([0, 0, math.nan, 0, 0, 0]), "finite"),
        (lambda r: r.fk([0, 0, math.inf, 0, 0, 0]), "finite"),
        (lambda r: r.C(np.zeros(6), np.zeros(5)), "shape"),
        (lambda r: r.C(np.zeros((2, 6)), np.zeros((3, 6))), "batch"),
        (lambda r: r.C(np.zeros((2, 6)), np.zeros(6)), "batch"),
        (lambda r: r.rnea(np.zeros(6), np.zeros(6), np.zeros(6), np.zeros(3)), "h_e"),
        (lambda r: r.B("abc"), "numeric"),
    ],
)
def test_bad_inputs_raise_input_error(call, match):
    ref = ReferenceChain.from_dh(load_dh("ur5"))
    with pytest.raises(InputError, match=match):
        call(ref)


# ----------------------------------------------------------------------------------------------
# URDF reading: conventions and refusals
# ----------------------------------------------------------------------------------------------


def test_urdf_rpy_convention_and_fixed_joint_folding(tmp_path):
    """URDF rpy="r p y" is R = Rz(y) Ry(p) Rx(r); fixed joints fold into T_n^e; the folded
    mass and inertia of the tool link land in the last body; the extension is read."""
    path = tmp_path / "synthetic.urdf"
    path.write_text(SYNTHETIC_URDF, encoding="utf-8")
    ref = ReferenceChain.from_urdf(path)
    assert ref.joint_names == ["j1", "j2", "j3", "j4"]
    assert ref.ee == "tool"
    assert_close(ref.gravity, SYNTHETIC_GRAVITY, 0.0)
    assert_close(ref.armature, [0.3, 0.0, 0.25, 0.0], 1e-15)
    assert_close(np.diag(ref.F_v), [0.5, 0.1, 2.0, 0.0], 0.0)
    assert_close(np.diag(ref.F_s), [0.2, 0.0, 1.0, 0.0], 0.0)
    expected_tool = spatial.transform(spatial.rpy_to_rot(1.3, -0.4, 0.1), [0.0, 0.0, 0.12])
    assert_close(ref.chain.T_tool, expected_tool, 1e-15, what="T_n^e")
    last = ref.chain.joints[-1].link
    assert last.mass == pytest.approx(0.8)
    assert ref.chain.joints[1].link.mass == pytest.approx(1.5 + 0.3 + 0.8)


def _write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "robot.urdf"
    path.write_text(f'<?xml version="1.0"?>\n<robot name="r">{body}</robot>', encoding="utf-8")
    return path


def _joint(name: str, parent: str, child: str, kind: str = "revolute") -> str:
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<axis xyz="0 0 1"/>{limit}</joint>'
    )


def _links(*names: str) -> str:
    return "".join(f'<link name="{n}"/>' for n in names)


def test_urdf_refuses_a_branching_tree(tmp_path):
    body = _links("base", "a", "b") + _joint("ja", "base", "a") + _joint("jb", "base", "b")
    path = _write(tmp_path, body)
    with pytest.raises(ModelError, match=r"not a serial chain: moving joint 'jb'"):
        ReferenceChain.from_urdf(path, ee="a")


def test_urdf_refuses_unknown_end_effector_and_lists_links(tmp_path):
    path = _write(tmp_path, _links("base", "a") + _joint("ja", "base", "a"))
    with pytest.raises(NotFoundError, match=r"'hand' for the end effector; links: a, base"):
        ReferenceChain.from_urdf(path, ee="hand")
    with pytest.raises(ModelError, match="no end effector given"):
        ReferenceChain.from_urdf(path)


def test_urdf_refuses_floating_joints_and_bad_extensions(tmp_path):
    path = _write(tmp_path, _links("base", "a") + _joint("ja", "base", "a", "floating"))
    with pytest.raises(ModelError, match="floating"):
        ReferenceChain.from_urdf(path, ee="a")
    ext = '<pinmodel><motor joint="nope" armature="1"/></pinmodel>'
    path = _write(tmp_path, _links("base", "a") + _joint("ja", "base", "a") + ext)
    with pytest.raises(URDFError, match="unknown or fixed joints"):
        ReferenceChain.from_urdf(path, ee="a")
    ext = '<pinmodel><gravity xyz="0 0"/></pinmodel>'
    path = _write(tmp_path, _links("base", "a") + _joint("ja", "base", "a") + ext)
    with pytest.raises(URDFError, match="gravity"):
        ReferenceChain.from_urdf(path, ee="a")
    path = _write(tmp_path, _links("base", "a") + _joint("ja", "base", "a", "fixed"))
    with pytest.raises(ModelError, match="no moving joint"):
        ReferenceChain.from_urdf(path, ee="a")
    with pytest.raises(URDFError, match="no such"):
        ReferenceChain.from_urdf(tmp_path / "missing.urdf", ee="a")


# ----------------------------------------------------------------------------------------------
# Property: random tables, DH reference == URDF reference == identities
# ----------------------------------------------------------------------------------------------


@settings(derandomize=True, max_examples=25, deadline=None)
@given(
    st.integers(1, 6),
    st.sampled_from(["standard", "modified"]),
    st.integers(0, 2**32 - 1),
)
def test_random_tables_dh_urdf_and_identities(n, convention, seed):
    """Random tables (masses > 0): the DH reference equals the URDF
    reference, and rnea equals the Lagrange inverse dynamics."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        prismatic = bool(rng.random() < 0.3)
        rows.append(
            {
                "a": rng.normal() * 0.5,
                "alpha": rng.uniform(-math.pi, math.pi),
                "d": 0.0 if prismatic else rng.normal() * 0.5,
                "theta": rng.uniform(-math.pi, math.pi) if prismatic else 0.0,
                "joint_type": "prismatic" if prismatic else "revolute",
                "offset": rng.normal(),
                "inertial": MassProperties(
                    rng.uniform(0.1, 5.0), rng.normal(size=3) * 0.3, _random_inertia(rng)
                ),
            }
        )
    table = DHTable.from_rows(rows, convention, gravity=rng.normal(size=3) * 5.0)
    from_dh = ReferenceChain.from_dh(table)
    with tempfile.TemporaryDirectory() as tmp:
        path, _ = _urdf_file(table, Path(tmp))
        from_urdf = ReferenceChain.from_urdf(path)
    q, qd, qdd = _states(from_dh, rng, 1)[0]
    assert_close(from_urdf.fk(q), from_dh.fk(q), KIN_TOL, what="fk")
    _close(from_urdf.B(q), from_dh.B(q), "B")
    # g and C can vanish (one joint, gravity along its axis): scale by 1 [N m] at least.
    for what, a, b in [
        ("g", from_urdf.g(q), from_dh.g(q)),
        ("C", from_urdf.C(q, qd), from_dh.C(q, qd)),
        ("tau", from_dh.rnea(q, qd, qdd), from_dh.inverse_dynamics(q, qd, qdd)),
    ]:
        assert_close(a, b, DYN_RTOL * max(np.abs(b).max(), 1.0), what=what)
