"""The Delta as a closed-chain multibody model on Pinocchio's constraint API.

The tree: three arms on revolute joints about t_i at B_i (the actuated joints); on each arm a
forearm on a universal joint at the elbow A_i (first axis parallel to the motor axis, second
axis perpendicular to it and to the rod), one slender rod of the forearm's mass standing for
the parallelogram's two (the same kinetic energy: both rods keep the centre line's direction,
and a slender rod has no inertia about its own axis: :mod:`pinmodel.delta.parallelogram`
builds the two rods and checks it); the platform on a translation joint from the base. Three
``RigidConstraintModel(CONTACT_3D)`` close the loops at P_i = p + r e_i.

Tree coordinates (nq = nv = 12, all Euclidean): per arm i the arm angle theta_i, then the
universal angles (phi_i, gamma_i); then the platform position p. The forearm direction in the
arm's local axes (e_i, t_i, z) is d_i = R_t(theta_i + phi_i) R_e(gamma_i) (-z).

Inverse dynamics of the closed chain (the actuator torques of a consistent motion):
RNEA of the tree gives tau_tree = S^T tau + J_c^T lambda; the passive rows (9 of them, as many
as the constraint's 9 rows: the system is square) give lambda, the actuated rows tau.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pinmodel.delta import kinematics as kin
from pinmodel.delta.params import DeltaGeometry, DeltaMasses, plain
from pinmodel.errors import ModelError, PinmodelError

__all__ = ["ACTUATED", "PLATFORM", "DeltaMultibody"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
ACTUATED = np.array([0, 3, 6])
"""Indices of the arm angles theta_1..3 in the tree's q and v."""
PASSIVE = np.array([1, 2, 4, 5, 7, 8, 9, 10, 11])
PLATFORM = np.array([9, 10, 11])
"""Indices of the platform position p in the tree's q and v."""
UNIVERSAL = np.array([[1, 2], [4, 5], [7, 8]])
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _arm_frame(geo: DeltaGeometry, i: int) -> pin.SE3:
    """The motor frame of arm i: origin B_i, axes (e_i, t_i, z)."""
    R = np.column_stack([geo.e[i], geo.t[i], [0.0, 0.0, 1.0]])
    return pin.SE3(R, geo.base_radius * geo.e[i])


@dataclass
class _Loop:
    cmodels: Any
    cdatas: Any


class DeltaMultibody:
    """The Pinocchio tree and loop constraints of a Delta, and the closed-chain algorithms.

    Args:
        geo, masses: The robot.
        baumgarte: (Kp, Kd) of the loop constraints' Baumgarte stabilisation [1/s^2, 1/s]
            (used by simulation; 0 leaves the drift of the loops uncorrected).
    """

    def __init__(
        self,
        geo: DeltaGeometry,
        masses: DeltaMasses,
        *,
        baumgarte: tuple[float, float] = (0.0, 0.0),
    ):
        self.geo, self.masses = geo, masses
        model = pin.Model()
        model.name = "delta"
        LA, LB, m = geo.arm_length, geo.forearm_length, masses
        self.arm_joints, self.forearm_joints = [], []
        for i in range(3):
            jid = model.addJoint(0, pin.JointModelRY(), _arm_frame(geo, i), f"motor{i + 1}")
            arm = pin.Inertia(
                m.arm_mass,
                np.array([m.arm_com, 0.0, 0.0]),
                np.diag([0.0, m.arm_inertia, m.arm_inertia]),
            )
            elbow = pin.Inertia(m.elbow_mass, np.array([LA, 0.0, 0.0]), np.zeros((3, 3)))
            model.appendBodyToJoint(jid, arm + elbow, pin.SE3.Identity())
            model.addJointFrame(jid)
            model.addBodyFrame(f"arm{i + 1}", jid, pin.SE3.Identity(), -1)
            fid = model.addJoint(
                jid,
                pin.JointModelUniversal(np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])),
                pin.SE3(np.eye(3), np.array([LA, 0.0, 0.0])),
                f"elbow{i + 1}",
            )
            rod = m.forearm_mass * LB * LB / 12.0
            model.appendBodyToJoint(
                fid,
                pin.Inertia(m.forearm_mass, np.array([0.0, 0.0, -LB / 2]), np.diag([rod, rod, 0])),
                pin.SE3.Identity(),
            )
            model.addJointFrame(fid)
            model.addBodyFrame(f"forearm{i + 1}", fid, pin.SE3.Identity(), -1)
            model.addFrame(
                pin.Frame(
                    f"forearm{i + 1}_end",
                    fid,
                    pin.SE3(np.eye(3), np.array([0.0, 0.0, -LB])),
                    pin.FrameType.OP_FRAME,
                )
            )
            self.arm_joints.append(jid)
            self.forearm_joints.append(fid)
        pid = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "platform")
        model.appendBodyToJoint(
            pid, pin.Inertia(m.platform_mass, np.zeros(3), np.zeros((3, 3))), pin.SE3.Identity()
        )
        model.addJointFrame(pid)
        for i in range(3):
            model.addFrame(
                pin.Frame(
                    f"platform{i + 1}",
                    pid,
                    pin.SE3(np.eye(3), geo.platform_radius * geo.e[i]),
                    pin.FrameType.OP_FRAME,
                )
            )
        self.platform_joint = pid
        armature = np.zeros(model.nv)
        armature[ACTUATED] = m.armature
        model.armature = armature
        model.gravity = pin.Motion(np.array(m.gravity), np.zeros(3))
        if model.nq != 12 or model.nv != 12:  # pragma: no cover - construction invariant
            raise ModelError(f"Delta tree has nq = {model.nq}, nv = {model.nv}; expected 12")
        self.model = model
        self.data = model.createData()
        self._platform_inertia = model.inertias[pid].copy()
        self._payload = 0.0
        self.end_frames = [model.getFrameId(f"forearm{i + 1}_end") for i in range(3)]
        self.platform_frames = [model.getFrameId(f"platform{i + 1}") for i in range(3)]
        # the loops, created once the tree is complete (they size buffers with nv)
        cmodels = pin.StdVec_RigidConstraintModel()
        for i in range(3):
            cm = pin.RigidConstraintModel(
                pin.ContactType.CONTACT_3D,
                model,
                self.forearm_joints[i],
                pin.SE3(np.eye(3), np.array([0.0, 0.0, -LB])),
                pid,
                pin.SE3(np.eye(3), geo.platform_radius * geo.e[i]),
                pin.ReferenceFrame.LOCAL,
            )
            cm.name = f"loop{i + 1}"
            cmodels.append(cm)
        self.cmodels = cmodels
        self.set_baumgarte(*baumgarte)
        self.prox = pin.ProximalSettings(1e-12, 1e-12, 0.0, 1)

    # -- the model ------------------------------------------------------------------------

    def set_baumgarte(self, kp: float, kd: float) -> None:
        """Baumgarte gains of the three loops: the constraint acceleration is driven to
        -Kp e - Kd edot, so a drift e decays (Kp [1/s^2], Kd [1/s], both >= 0)."""
        for name, value in (("Kp", kp), ("Kd", kd)):
            if not (math.isfinite(value) and value >= 0):
                raise ModelError(
                    f"Baumgarte {name} must be a finite number >= 0, got {plain(value)!r}"
                )
        for cm in self.cmodels:
            bp = cm.m_baumgarte_parameters
            bp.Kp = np.full(3, float(kp)) if np.ndim(bp.Kp) else float(kp)
            bp.Kd = np.full(3, float(kd)) if np.ndim(bp.Kd) else float(kd)
            cm.setBaumgarteCorrectorParameters(bp)
        self.baumgarte = (float(kp), float(kd))
        self.cdatas = pin.StdVec_RigidConstraintData()
        for cm in self.cmodels:
            self.cdatas.append(cm.createData())
        pin.initConstraintDynamics(self.model, self.data, self.cmodels, self.cdatas)

    def set_payload(self, payload: float) -> None:
        """Put a point mass ``payload`` [kg] at the platform centre (replacing the last one)."""
        payload = float(payload)
        if not (math.isfinite(payload) and payload >= 0):
            raise PinmodelError(f"payload must be a finite mass >= 0 [kg], got {plain(payload)!r}")
        if payload != self._payload:
            extra = pin.Inertia(payload, np.zeros(3), np.zeros((3, 3)))
            self.model.inertias[self.platform_joint] = self._platform_inertia + extra
            self._payload = payload

    # -- coordinates -----------------------------------------------------------------------

    def tree_state(
        self, theta: FloatArray, theta_d: FloatArray, theta_dd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The tree's (q, v, a), each (N, 12), of the closed chain moving as theta(t) (N, 3):
        the DGM gives p, the forearm directions give the universal angles, and their rates
        come from differentiating d_i = (P_i - A_i) / L_B."""
        geo = self.geo
        P, PD, PDD = kin.platform_acceleration(geo, theta, theta_d, theta_dd)
        return self._tree_from_platform(
            theta.reshape(-1, 3),
            theta_d.reshape(-1, 3),
            theta_dd.reshape(-1, 3),
            P.reshape(-1, 3),
            PD.reshape(-1, 3),
            PDD.reshape(-1, 3),
        )

    def _tree_from_platform(
        self,
        T: FloatArray,
        TD: FloatArray,
        TDD: FloatArray,
        P: FloatArray,
        PD: FloatArray,
        PDD: FloatArray,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        geo = self.geo
        N = T.shape[0]
        LB = geo.forearm_length
        A = kin.elbows(geo, T)
        dA = kin._elbow_tangents(geo, T)
        d2A = kin._elbow_curvatures(geo, T)
        tdot = TD[..., None]
        Ad = dA * tdot
        Add = dA * TDD[..., None] + d2A * tdot**2
        off = geo.platform_radius * geo.e
        d = (P[:, None, :] + off - A) / LB
        dd = (PD[:, None, :] - Ad) / LB
        ddd = (PDD[:, None, :] - Add) / LB

        def comps(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
            return (
                np.einsum("nij,ij->ni", x, geo.e),
                np.einsum("nij,ij->ni", x, geo.t),
                x[..., 2],
            )

        de, dt, dz = comps(d)
        dde, ddt, ddz = comps(dd)
        ddde, dddt, dddz = comps(ddd)
        gamma = np.arcsin(np.clip(dt, -1.0, 1.0))
        cg = np.cos(gamma)
        gd = ddt / cg
        gdd = (dddt + np.sin(gamma) * gd**2) / cg
        x, y = -dz, -de
        xd, yd, xdd, ydd = -ddz, -dde, -dddz, -ddde
        r2 = x * x + y * y
        beta = np.arctan2(y, x)
        cross = x * yd - y * xd
        bd = cross / r2
        bdd = (x * ydd - y * xdd) / r2 - 2.0 * (x * xd + y * yd) * cross / r2**2
        phi = beta - T
        phi = (phi + np.pi) % (2 * np.pi) - np.pi
        q, v, a = np.empty((N, 12)), np.empty((N, 12)), np.empty((N, 12))
        for arr, arm, u1, u2, plat in (
            (q, T, phi, gamma, P),
            (v, TD, bd - TD, gd, PD),
            (a, TDD, bdd - TDD, gdd, PDD),
        ):
            arr[:, ACTUATED] = arm
            arr[:, UNIVERSAL[:, 0]] = u1
            arr[:, UNIVERSAL[:, 1]] = u2
            arr[:, PLATFORM] = plat
        return q, v, a

    def loop_residual(self, q: FloatArray) -> FloatArray:
        """|P_i(forearm) - P_i(platform)| of tree configurations q (N, 12), shape (N, 3) [m],
        computed in NumPy from the tree's coordinates (independent of Pinocchio)."""
        geo = self.geo
        q = np.atleast_2d(q)
        T = q[:, ACTUATED]
        A = kin.elbows(geo, T)
        beta = T + q[:, UNIVERSAL[:, 0]]
        gamma = q[:, UNIVERSAL[:, 1]]
        d_e = -np.sin(beta) * np.cos(gamma)
        d_t = np.sin(gamma)
        d_z = -np.cos(beta) * np.cos(gamma)
        z = np.array([0.0, 0.0, 1.0])
        end = A + geo.forearm_length * (
            d_e[..., None] * geo.e + d_t[..., None] * geo.t + d_z[..., None] * z
        )
        plat = q[:, PLATFORM][:, None, :] + geo.platform_radius * geo.e
        return np.linalg.norm(end - plat, axis=2)

    def energy(self, q: FloatArray, v: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Kinetic energy v^T M(q) v / 2 (rotors included) and potential energy of tree
        states (N, 12) each, (N,) [J] (Pinocchio's CRBA and potential energy)."""
        q, v = np.atleast_2d(q), np.atleast_2d(v)
        kinetic, potential = np.empty(q.shape[0]), np.empty(q.shape[0])
        for k in range(q.shape[0]):
            M = pin.crba(self.model, self.data, q[k])
            kinetic[k] = 0.5 * v[k] @ M @ v[k]
            potential[k] = pin.computePotentialEnergy(self.model, self.data, q[k])
        return kinetic, potential

    # -- algorithms -------------------------------------------------------------------------

    def constraint_jacobian(self, q: FloatArray) -> FloatArray:
        """J_c (9, 12): world-frame velocity of each forearm end minus that of its platform
        point (Pinocchio's frame Jacobians, LOCAL_WORLD_ALIGNED)."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        Jc = np.empty((9, 12))
        for i in range(3):
            Jc[3 * i : 3 * i + 3] = (
                pin.getFrameJacobian(model, data, self.end_frames[i], _LWA)[:3]
                - pin.getFrameJacobian(model, data, self.platform_frames[i], _LWA)[:3]
            )
        return Jc

    def actuator_torques(self, q: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
        """tau (N, 3) [N m] at the motors for consistent tree motions (N, 12) each, friction
        excluded: tau_tree = RNEA(q, v, a) = S^T tau + J_c^T lambda."""
        out = np.empty((q.shape[0], 3))
        model, data = self.model, self.data
        for k in range(q.shape[0]):
            tau_tree = pin.rnea(model, data, q[k], v[k], a[k])
            Jc = self.constraint_jacobian(q[k])
            lam = np.linalg.solve(Jc[:, PASSIVE].T, tau_tree[PASSIVE])
            out[k] = tau_tree[ACTUATED] - Jc[:, ACTUATED].T @ lam
        return out

    @property
    def tree_is_regular(self) -> bool:
        """True when the tree's mass matrix is positive definite (forearms with mass, and a
        platform or payload with mass: the platform's translation joint carries only those),
        which Pinocchio's ``constraintDynamics`` needs; otherwise the KKT solve is used."""
        return self.masses.forearm_mass > 0.0 and self.masses.platform_mass + self._payload > 0.0

    def accelerations(
        self, q: FloatArray, v: FloatArray, tau: FloatArray, *, method: str = "auto"
    ) -> FloatArray:
        """Tree accelerations (12,) of the constrained dynamics under actuator torques tau (3,).

        Args:
            method: "constraint" (Pinocchio's ``constraintDynamics`` with the loops' Baumgarte
                correction), "kkt" (the KKT system [[M, J_c^T], [J_c, 0]] assembled from
                Pinocchio's CRBA, RNEA and frame accelerations, solved by NumPy: it only needs
                M positive definite on the loops' motions, so it also takes massless
                forearms), or "auto" (the first when the tree is regular).
        """
        tau_tree = np.zeros(12)
        tau_tree[ACTUATED] = tau
        if method == "constraint" or (method == "auto" and self.tree_is_regular):
            return pin.constraintDynamics(
                self.model, self.data, q, v, tau_tree, self.cmodels, self.cdatas, self.prox
            )
        model, data = self.model, self.data
        M = pin.crba(model, data, q)
        h = pin.rnea(model, data, q, v, np.zeros(12))
        Jc = self.constraint_jacobian(q)
        drift = self._drift(q, v)
        kp, kd = self.baumgarte
        if kp or kd:
            drift = drift + kd * (Jc @ v) + kp * self._loop_error(q)
        kkt = np.zeros((21, 21))
        kkt[:12, :12] = M
        kkt[:12, 12:] = Jc.T
        kkt[12:, :12] = Jc
        sol = np.linalg.solve(kkt, np.concatenate([tau_tree - h, -drift]))
        return sol[:12]

    def _loop_error(self, q: FloatArray) -> FloatArray:
        """Forearm end minus platform point, world frame, (9,) [m] (after forwardKinematics)."""
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        oMf = self.data.oMf
        return np.concatenate(
            [
                oMf[e].translation - oMf[p].translation
                for e, p in zip(self.end_frames, self.platform_frames, strict=True)
            ]
        )

    def _drift(self, q: FloatArray, v: FloatArray) -> FloatArray:
        """The loops' acceleration at zero joint acceleration, (9,) [m/s^2]: J_c a + drift is
        the relative acceleration of each forearm end and its platform point."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, v, np.zeros(12))
        pin.updateFramePlacements(model, data)
        out = np.empty(9)
        for i in range(3):
            out[3 * i : 3 * i + 3] = (
                pin.getFrameClassicalAcceleration(model, data, self.end_frames[i], _LWA).linear
                - pin.getFrameClassicalAcceleration(
                    model, data, self.platform_frames[i], _LWA
                ).linear
            )
        return out

    # -- scenario 2: the platform driven by a virtual Cartesian robot ------------------------

    def assemble(
        self, p: FloatArray, guess: FloatArray, *, tol: float = 1e-13, max_iter: int = 50
    ) -> FloatArray:
        """The tree configuration (12,) with the platform at p (3,) [m] that closes the loops,
        by Newton's method on the loop residual from ``guess`` (12,): what a multibody tool
        does when no inverse geometric model is given.

        Raises:
            PinmodelError: Newton does not converge (p unreachable, or a bad guess).
        """
        q = np.array(guess, dtype=np.float64)
        q[PLATFORM] = p
        rest = np.setdiff1d(np.arange(12), PLATFORM)
        for _ in range(max_iter):
            err = self._loop_error(q)
            if np.max(np.abs(err)) < tol:
                break
            Jc = self.constraint_jacobian(q)
            step = np.linalg.lstsq(Jc[:, rest], -err, rcond=None)[0]
            largest = np.max(np.abs(step))
            q[rest] += step if largest <= 0.3 else step * (0.3 / largest)  # damped far away
        err = self._loop_error(q)
        if np.max(np.abs(err)) < 1e-10:
            q[rest] = (q[rest] + np.pi) % (2 * np.pi) - np.pi
            return q
        raise PinmodelError(
            f"the loops do not close with the platform at p = {np.asarray(p)} m "
            f"(residual {np.max(np.abs(err)):.3g} m after {max_iter} Newton steps)"
        )

    def cartesian_inverse_dynamics(
        self, P: FloatArray, PD: FloatArray, PDD: FloatArray, guess: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Scenario 2: the platform follows (p, pdot, pddot) (N, 3) each, driven by a virtual
        Cartesian robot (three prismatic actuators on the platform, the motors free).

        Per sample: assemble the loops (Newton, warm-started), solve the joint rates and
        accelerations from J_c v = 0 and J_c a = -drift, read the virtual robot's force F from
        RNEA and the loops' multipliers, and map it to the motors by virtual work,
        tau = J^T F, with J = dp/dtheta from J_c.

        Returns:
            (tau (N, 3) [N m], F (N, 3) [N], q (N, 12) the tree configurations).
        """
        N = P.shape[0]
        rest = np.setdiff1d(np.arange(12), PLATFORM)
        free = np.setdiff1d(rest, ACTUATED)
        TAU, F, Q = np.empty((N, 3)), np.empty((N, 3)), np.empty((N, 12))
        q = np.array(guess, dtype=np.float64)
        for k in range(N):
            q = self.assemble(P[k], q)
            Jc = self.constraint_jacobian(q)
            v = np.zeros(12)
            v[PLATFORM] = PD[k]
            v[rest] = np.linalg.solve(Jc[:, rest], -Jc[:, PLATFORM] @ PD[k])
            a = np.zeros(12)
            a[PLATFORM] = PDD[k]
            drift = self._drift(q, v)
            a[rest] = np.linalg.solve(Jc[:, rest], -drift - Jc[:, PLATFORM] @ PDD[k])
            tau_tree = pin.rnea(self.model, self.data, q, v, a)
            lam = np.linalg.solve(Jc[:, rest].T, tau_tree[rest])
            F[k] = tau_tree[PLATFORM] - Jc[:, PLATFORM].T @ lam
            # dp/dtheta: J_c [dtheta; dfree; dp] = 0 for each unit dtheta
            sol = np.linalg.solve(np.column_stack([Jc[:, free], Jc[:, PLATFORM]]), -Jc[:, ACTUATED])
            J = sol[-3:]
            TAU[k] = J.T @ F[k]
            Q[k] = q
        return TAU, F, Q
