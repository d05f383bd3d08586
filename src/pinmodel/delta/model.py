"""The :class:`Delta` facade: kinematics, workspace, dynamics (multibody and simplified)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinmodel.delta import kinematics as kin
from pinmodel.delta import simplified
from pinmodel.delta import workspace as ws
from pinmodel.delta.io import DeltaSpec, MotorRatings, load_delta_file
from pinmodel.delta.params import (
    DEFAULT_AZIMUTHS_DEG,
    DeltaGeometry,
    DeltaMasses,
    Friction,
    plain,
)
from pinmodel.errors import InputError, ModelError

__all__ = ["MODELS", "Delta"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
MODELS = ("multibody", "simplified")
_DEFAULT_AZIMUTHS = tuple(math.radians(x) for x in DEFAULT_AZIMUTHS_DEG)


def _payload(payload: Any) -> float:
    try:
        m = float(payload)
    except (TypeError, ValueError):
        raise InputError(f"payload must be a mass in kg, got {plain(payload)!r}") from None
    if not (math.isfinite(m) and m >= 0):
        raise InputError(f"payload must be a finite mass >= 0 [kg], got {plain(payload)!r}")
    return m


def _model(model: str) -> str:
    if model not in MODELS:
        raise InputError(f"model must be one of {', '.join(MODELS)}; got {model!r}")
    return model


class Delta:
    """A rotary Delta robot (three arms, parallelogram forearms, a translating platform).

    Conventions (see :mod:`pinmodel.delta.params`): base frame at the base centre, z up, the
    platform below; arm i at azimuth phi_i, theta_i = 0 horizontal outwards, > 0 downwards.

    Args:
        base_radius: R [m]. platform_radius: r [m]. arm_length: L_A [m].
        forearm_length: L_B [m].
        azimuths: phi_i [rad], default (-90, 30, 150) deg.
        forearm_spacing: Parallelogram width [m] (drawing).
        theta_limits: (lower, upper) arm angle [rad].
        name, source: Identification.
        ratings: The motors' catalogue figures (:class:`~pinmodel.delta.io.MotorRatings`).
        **masses: Fields of :class:`~pinmodel.delta.params.DeltaMasses` (``arm_mass``,
            ``arm_com``, ``arm_inertia``, ``elbow_mass``, ``forearm_mass``, ``platform_mass``,
            ``rotor_inertia``, ``gear_ratio``, ``gravity``, ``forearm_ratio``; ``friction`` as
            a :class:`~pinmodel.delta.params.Friction` or a (viscous, coulomb) pair).

    Every method taking theta or p takes one configuration (3,) or a batch (N, 3).
    """

    n = 3
    closed_chain = True
    continuous_joints: tuple[int, ...] = ()
    joint_names = ("motor1", "motor2", "motor3")

    def __init__(
        self,
        base_radius: float,
        platform_radius: float,
        arm_length: float,
        forearm_length: float,
        *,
        azimuths: ArrayLike = _DEFAULT_AZIMUTHS,
        forearm_spacing: float = 0.0,
        theta_limits: tuple[float, float] = (-math.pi / 2, math.pi / 2),
        name: str = "delta",
        source: str = "",
        ratings: MotorRatings | None = None,
        **masses: Any,
    ) -> None:
        friction = masses.get("friction")
        if friction is not None and not isinstance(friction, Friction):
            try:
                masses["friction"] = Friction(*friction)
            except TypeError:
                raise ModelError(
                    f"friction must be (viscous, coulomb), got {plain(friction)!r}"
                ) from None
        unknown = sorted(set(masses) - set(DeltaMasses.__dataclass_fields__))
        if unknown:
            raise ModelError(
                f"unknown mass parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} "
                f"(known: {', '.join(DeltaMasses.__dataclass_fields__)})"
            )
        self.geometry = DeltaGeometry(
            base_radius,
            platform_radius,
            arm_length,
            forearm_length,
            tuple(np.asarray(azimuths, dtype=float).tolist()),
            forearm_spacing,
            theta_limits,
        )
        self.masses = DeltaMasses(**masses)
        self.name, self.source = name, source
        self.ratings = ratings or MotorRatings()
        self._multibody: Any = None

    @classmethod
    def from_spec(cls, spec: DeltaSpec) -> Delta:
        """The Delta of a parsed file."""
        return cls._of(spec.geometry, spec.masses, spec.name, spec.source, spec.ratings)

    @classmethod
    def _of(
        cls, g: DeltaGeometry, m: DeltaMasses, name: str, source: str, ratings: MotorRatings
    ) -> Delta:
        kw = {f: getattr(m, f) for f in DeltaMasses.__dataclass_fields__}
        return cls(
            g.base_radius, g.platform_radius, g.arm_length, g.forearm_length,
            azimuths=g.azimuths, forearm_spacing=g.forearm_spacing, theta_limits=g.theta_limits,
            name=name, source=source, ratings=ratings, **kw,
        )  # fmt: skip

    @classmethod
    def load(cls, name_or_path: str | Path) -> Delta:
        """A Delta from a ``[delta]`` file or a library name (``lab_delta``, ``rl5_delta``).

        Raises:
            NotFoundError: no such file or library robot. DHFileError: an invalid file.
        """
        from pinmodel.library import resolve_delta

        return cls.from_spec(load_delta_file(resolve_delta(name_or_path)))

    # -- identity -------------------------------------------------------------------------
    @property
    def lower(self) -> FloatArray:
        """Lower arm-angle limits, (3,) [rad]."""
        return np.full(3, self.geometry.theta_limits[0])

    @property
    def upper(self) -> FloatArray:
        """Upper arm-angle limits, (3,) [rad]."""
        return np.full(3, self.geometry.theta_limits[1])

    @property
    def gravity(self) -> FloatArray:
        """Gravity in the base frame, (3,) [m/s^2]."""
        return np.array(self.masses.gravity)

    @property
    def kinematic_only(self) -> bool:
        """True when the robot has no mass or inertia at all (nothing to simulate)."""
        m = self.masses
        return not any(
            (m.arm_mass, m.arm_inertia, m.elbow_mass, m.forearm_mass, m.platform_mass,
             m.rotor_inertia)
        )  # fmt: skip

    def home(self) -> FloatArray:
        """A central configuration: the platform on the axis, halfway down the largest
        cylinder (3,) [rad]."""
        cyl = self.largest_cylinder(levels=120, rays=24)
        return np.asarray(self.igm(cyl.centre))

    def __str__(self) -> str:
        """Geometry, masses, motors and workspace, as ``pinmodel info`` prints them."""
        from pinmodel._describe import describe_delta

        return describe_delta(self)

    def __repr__(self) -> str:
        g = self.geometry
        return (
            f"Delta({self.name!r}, R={g.base_radius:g} m, r={g.platform_radius:g} m, "
            f"L_A={g.arm_length:g} m, L_B={g.forearm_length:g} m)"
        )

    # -- kinematics -----------------------------------------------------------------------
    def igm(self, p: ArrayLike, branch: str = "out") -> FloatArray:
        """Inverse geometric model theta(p) [rad]; UnreachableError outside the workspace
        (:meth:`solve_igm` reports every point instead)."""
        return kin.igm(self.geometry, p, branch)

    def solve_igm(self, p: ArrayLike, branch: str = "out") -> kin.IGMResult:
        """Inverse geometric model of a batch with reachability and margins."""
        return kin.solve_igm(self.geometry, p, branch)

    def dgm(self, theta: ArrayLike, root: str = "lower") -> FloatArray:
        """Direct geometric model p(theta) [m] (three spheres, the lower root by default)."""
        return kin.dgm(self.geometry, theta, root)

    def check_assembly(self, theta: ArrayLike, what: str = "theta") -> None:
        """Refuse arm angles (3,) or (N, 3) [rad] at which the forearms cannot meet, naming
        them as ``what`` (``"q0"``, ``"--q1"``): AssemblyError
        (``pinmodel.delta.kinematics.check_assembly``)."""
        kin.check_assembly(self.geometry, theta, what)

    def J(self, theta: ArrayLike) -> FloatArray:
        """pdot = J(theta) thetadot, J = J_x^{-1} J_q, (3, 3) or (N, 3, 3) [m/rad]."""
        return kin.jacobian(self.geometry, theta)

    def J_dot(self, theta: ArrayLike, theta_d: ArrayLike) -> FloatArray:
        """dJ/dt, so that pddot = J theta_dd + J_dot theta_d [m/rad/s]."""
        return kin.jacobian_dot(self.geometry, theta, theta_d)

    def singularity(self, theta: ArrayLike) -> kin.Singularity:
        """Serial and parallel distances to singularity (:class:`Singularity`)."""
        return kin.singularity(self.geometry, theta)

    def platform_motion(
        self, theta: ArrayLike, theta_d: ArrayLike, theta_dd: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(p, pdot, pddot) of the platform for an arm motion [m, m/s, m/s^2]."""
        return kin.platform_acceleration(self.geometry, theta, theta_d, theta_dd)

    def joint_motion(
        self, p: ArrayLike, p_d: ArrayLike, p_dd: ArrayLike, branch: str = "out"
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(theta, theta_d, theta_dd) of the arms for a platform motion (the IGM and its
        derivatives) [rad, rad/s, rad/s^2]."""
        return kin.joint_accelerations(self.geometry, p, p_d, p_dd, branch)

    def workspace(
        self, spacing: float = 0.01, *, limits: bool = True, min_singularity: float = 0.0
    ) -> ws.Workspace:
        """The workspace on a grid of step ``spacing`` [m] (volume, sections, boundary)."""
        return ws.workspace(self.geometry, spacing, limits=limits, min_singularity=min_singularity)

    def largest_cylinder(self, height: float | None = None, **kw: Any) -> ws.Cylinder:
        """The largest vertical cylinder about the z axis inside the workspace."""
        return ws.largest_cylinder(self.geometry, height, **kw)

    # -- dynamics -------------------------------------------------------------------------
    @property
    def multibody(self) -> Any:
        """The Pinocchio closed-chain model (:class:`~pinmodel.delta.multibody.DeltaMultibody`),
        built on first use and shared by this facade's dynamics calls: it carries the payload
        of the last call (``set_payload`` it before using it directly, or use a
        :meth:`plant`'s own model)."""
        if self._multibody is None:
            from pinmodel.delta.multibody import DeltaMultibody

            self._multibody = DeltaMultibody(self.geometry, self.masses)
        return self._multibody

    def _motion(
        self, theta: ArrayLike, theta_d: ArrayLike, theta_dd: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray, bool]:
        T, single = kin._batch(theta, "theta", "[rad]")
        TD = kin._batch(theta_d, "theta_d", "[rad/s]")[0]
        TDD = kin._batch(theta_dd, "theta_dd", "[rad/s^2]")[0]
        T, TD, TDD = (np.ascontiguousarray(x) for x in np.broadcast_arrays(T, TD, TDD))
        return T, TD, TDD, single

    def friction(self, theta_d: ArrayLike) -> FloatArray:
        """F_v theta_d + F_s sgn(theta_d) on each arm axis [N m]."""
        TD, single = kin._batch(theta_d, "theta_d", "[rad/s]")
        out = simplified.friction(self.masses, TD)
        return out[0] if single else out

    def inverse_dynamics(
        self,
        theta: ArrayLike,
        theta_d: ArrayLike,
        theta_dd: ArrayLike,
        payload: float = 0.0,
        model: str = "multibody",
    ) -> FloatArray:
        """Motor torques [N m] (arm side) for an arm motion, friction included.

        Args:
            theta, theta_d, theta_dd: (3,) or (N, 3) [rad, rad/s, rad/s^2].
            payload: Point mass at the platform centre [kg].
            model: "multibody" (the closed chain on Pinocchio: RNEA of the tree and the loops'
                multipliers) or "simplified" (Codourey's lumped model).
        """
        T, TD, TDD, single = self._motion(theta, theta_d, theta_dd)
        m = _payload(payload)
        if _model(model) == "simplified":
            tau = simplified.inverse_dynamics(self.geometry, self.masses, T, TD, TDD, m)
        else:
            mb = self.multibody
            mb.set_payload(m)
            q, v, a = mb.tree_state(T, TD, TDD)
            tau = mb.actuator_torques(q, v, a) + simplified.friction(
                self.masses, np.asarray(TD, dtype=np.float64)
            )
        return tau[0] if single else tau

    def B(self, theta: ArrayLike, payload: float = 0.0) -> FloatArray:
        """The inertia matrix seen by the motors, B(theta) (3, 3) or (N, 3, 3) [kg m^2]: with
        tau = B(theta) theta_dd + n(theta, theta_d), column j is ID(theta, 0, e_j) - g(theta)
        (the closed chain's reduced mass matrix, rotors included)."""
        T, single = kin._batch(theta, "theta", "[rad]")
        zero = np.zeros_like(T)
        g = self.inverse_dynamics(T, zero, zero, payload)
        cols = [
            self.inverse_dynamics(T, zero, np.broadcast_to(e, T.shape), payload) - g
            for e in np.eye(3)
        ]
        out = np.stack(cols, axis=-1)
        return out[0] if single else out

    def g(self, theta: ArrayLike, payload: float = 0.0) -> FloatArray:
        """Gravity holding torques g(theta) [N m] (the multibody model at rest)."""
        T, single = kin._batch(theta, "theta", "[rad]")
        zero = np.zeros_like(T)
        tau = self.inverse_dynamics(T, zero, zero, payload)
        return tau[0] if single else tau

    def joint_torques(self, theta: ArrayLike, force: ArrayLike) -> FloatArray:
        """Statics: tau = J^T f_e, the motor torques that balance a force f_e [N] exerted by
        the platform on the environment (book eq. 3.111 with the Delta's J)."""
        T, single = kin._batch(theta, "theta", "[rad]")
        F = kin._batch(force, "force", "[N]")[0]
        J = kin.jacobian(self.geometry, T).reshape(-1, 3, 3)
        tau = np.einsum("nji,nj->ni", J, np.broadcast_to(F, T.shape))
        return tau[0] if single else tau

    def forward_dynamics(
        self,
        theta: ArrayLike,
        theta_d: ArrayLike,
        tau: ArrayLike,
        payload: float = 0.0,
        model: str = "multibody",
    ) -> FloatArray:
        """Arm accelerations theta_dd [rad/s^2] under motor torques tau [N m], friction
        included: Pinocchio's ``constraintDynamics`` on the closed chain (a KKT solve when the
        forearms or the platform are massless), or the simplified model.

        Raises:
            ModelError: the robot has no mass and carries no payload.
        """
        T, TD, TAU, single = self._motion(theta, theta_d, tau)
        m = _payload(payload)
        if self.kinematic_only and m == 0.0:
            raise ModelError(
                f"{self.name}: the model has no mass (and no payload): its forward dynamics is "
                "undefined (any acceleration takes zero torque)"
            )
        if _model(model) == "simplified":
            out = simplified.forward_dynamics(self.geometry, self.masses, T, TD, TAU, m)
        else:
            from pinmodel.delta.multibody import ACTUATED

            mb = self.multibody
            mb.set_payload(m)
            q, v, _ = mb.tree_state(T, TD, np.zeros_like(T))
            TAU = TAU - simplified.friction(self.masses, TD)
            out = np.empty_like(T)
            for k in range(T.shape[0]):
                out[k] = mb.accelerations(q[k], v[k], TAU[k])[ACTUATED]
        return out[0] if single else out

    def cartesian_inverse_dynamics(
        self, p: ArrayLike, p_d: ArrayLike, p_dd: ArrayLike, payload: float = 0.0
    ) -> tuple[FloatArray, FloatArray]:
        """Scenario 2 of the notes (no IGM): the platform follows (p, pdot, pddot), (N, 3)
        each, driven by a virtual Cartesian robot; the loops are assembled numerically by
        Newton on Pinocchio's kinematics, the virtual robot's force F is read from the
        constrained dynamics and mapped to the motors by virtual work, tau = J^T F.

        Returns:
            (tau (N, 3) [N m], F (N, 3) [N]), friction included in tau.
        """
        from pinmodel.delta.multibody import ACTUATED, UNIVERSAL

        P, single = kin._batch(p, "p", "[m]")
        PD = kin._batch(p_d, "p_d", "[m/s]")[0]
        PDD = kin._batch(p_dd, "p_dd", "[m/s^2]")[0]
        P, PD, PDD = (np.ascontiguousarray(x) for x in np.broadcast_arrays(P, PD, PDD))
        mb = self.multibody
        mb.set_payload(_payload(payload))
        guess = np.zeros(12)
        guess[ACTUATED] = math.radians(30.0)  # arms down-and-out, forearms hanging
        guess[UNIVERSAL[:, 0]] = -math.radians(30.0)
        tau, F, Q = mb.cartesian_inverse_dynamics(P, PD, PDD, guess)
        # the arm rates for the friction term, from the tree's velocities (J_c v = 0)
        J = self.J(Q[:, ACTUATED]).reshape(-1, 3, 3)
        TD = np.asarray(np.linalg.solve(J, PD[..., None])[..., 0], dtype=np.float64)
        tau = tau + simplified.friction(self.masses, TD)
        return (tau[0], F[0]) if single else (tau, F)

    def energy(
        self, theta: ArrayLike, theta_d: ArrayLike, payload: float = 0.0
    ) -> tuple[FloatArray, FloatArray]:
        """Kinetic and potential energy of the multibody model [J], (N,) each (rotors
        included as k_r^2 I_m theta_d^2 / 2)."""
        T, TD, _, single = self._motion(theta, theta_d, np.zeros(3))
        mb = self.multibody
        mb.set_payload(_payload(payload))
        q, v, _ = mb.tree_state(T, TD, np.zeros_like(T))
        kinetic, potential = mb.energy(q, v)
        return (kinetic[0], potential[0]) if single else (kinetic, potential)

    def with_payload(self, payload: float) -> Delta:
        """A copy of this Delta whose platform carries ``payload`` [kg] more (a point mass at
        its centre): a controller's model of the loaded robot."""
        m = _payload(payload)
        masses = dataclasses.replace(self.masses, platform_mass=self.masses.platform_mass + m)
        source = f"{self.source or self.name} with a {m:g} kg payload"
        return self._of(self.geometry, masses, self.name, source, self.ratings)

    def plant(self, payload: float = 0.0, *, baumgarte: tuple[float, float] = (400.0, 40.0)) -> Any:
        """The closed-chain plant :func:`pinmodel.simulate.simulate` integrates: the tree's
        12 coordinates under the loop constraints (Baumgarte gains Kp [1/s^2], Kd [1/s])."""
        from pinmodel.delta.multibody import DeltaMultibody
        from pinmodel.delta.plant import ClosedChainPlant

        mb = DeltaMultibody(self.geometry, self.masses, baumgarte=baumgarte)
        mb.set_payload(_payload(payload))
        return ClosedChainPlant(self, mb)
