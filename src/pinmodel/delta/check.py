"""``pinmodel check`` for a Delta: the closed-form kinematics, the multibody model on
Pinocchio and the simplified model against each other, finite differences and identities, at
random configurations inside the workspace's largest cylinder."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from pinmodel.check import CheckReport, QuantityCheck
from pinmodel.delta.model import Delta

__all__ = ["DELTA_TOLERANCES", "check_delta"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


DELTA_TOLERANCES: dict[str, float] = {
    # rounding only: closed forms and their inverses, linear solves of well-conditioned systems
    "DGM(IGM(p)) = p": 1e-9,
    "IGM(DGM(theta)) = theta": 1e-9,
    "loops closed (Pinocchio kinematics)": 1e-9,
    "J_c v = 0 (Pinocchio constraint Jacobian)": 1e-9,
    "FD(ID(theta_dd)) = theta_dd (constraints)": 1e-8,
    "KKT solve = constraintDynamics": 1e-8,
    "scenario 1 (IGM) = scenario 2 (Cartesian)": 1e-9,
    "simplified = multibody, massless forearms": 1e-9,
    "parallelogram model = one-rod model": 1e-9,
    # central differences, step 1e-6: truncation ~1e-12 and rounding ~1e-10 times the scale
    "J = dp/dtheta (finite differences)": 1e-6,
    "g = dU/dtheta (finite differences)": 1e-6,
    "tau . theta_d = dE/dt (finite diff.)": 1e-6,
}

KINEMATIC_CHECKS = (
    "DGM(IGM(p)) = p",
    "IGM(DGM(theta)) = theta",
    "J = dp/dtheta (finite differences)",
    "loops closed (Pinocchio kinematics)",
    "J_c v = 0 (Pinocchio constraint Jacobian)",
)
DYNAMIC_CHECKS = tuple(name for name in DELTA_TOLERANCES if name not in KINEMATIC_CHECKS)
NO_MASS = "the model has no mass"


def _fd_energy(
    delta: Delta, T: np.ndarray, TD: np.ndarray, TDD: np.ndarray, h: float
) -> np.ndarray:
    """dE/dt along theta(t) with theta(t +- h) to second order (error O(h^2))."""
    plus = delta.energy(T + h * TD + 0.5 * h * h * TDD, TD + h * TDD)
    minus = delta.energy(T - h * TD + 0.5 * h * h * TDD, TD - h * TDD)
    return (plus[0] + plus[1] - minus[0] - minus[1]) / (2.0 * h)


def check_delta(delta: Delta, samples: int = 100, seed: int = 0) -> CheckReport:
    """Cross-validate a Delta's models (see ``DELTA_TOLERANCES``).

    A Delta without mass (:attr:`~pinmodel.delta.Delta.kinematic_only`) gets the kinematic
    checks only; the report lists the dynamic ones as not checked, with the reason.
    """
    t0 = time.perf_counter()
    report = CheckReport(delta.name, 3, samples)
    checks = report.quantities

    def check(name: str) -> QuantityCheck:
        if name not in checks:
            checks[name] = QuantityCheck(name, DELTA_TOLERANCES[name])
        return checks[name]

    rng = np.random.default_rng(seed)
    cyl = delta.largest_cylinder(levels=120, rays=24)
    r = cyl.radius * np.sqrt(rng.uniform(0, 1, samples))
    phi = rng.uniform(0, 2 * math.pi, samples)
    P = np.column_stack(
        [r * np.cos(phi), r * np.sin(phi), rng.uniform(cyl.z_bottom, cyl.z_top, samples)]
    )

    T = delta.igm(P)
    TD = rng.normal(size=T.shape)
    TDD = rng.normal(size=T.shape)
    check("DGM(IGM(p)) = p").add(delta.dgm(T), P)
    check("IGM(DGM(theta)) = theta").add(delta.igm(delta.dgm(T)), T)
    h = 1e-6
    J = delta.J(T)
    fd = np.stack(
        [(delta.dgm(T + h * e) - delta.dgm(T - h * e)) / (2 * h) for e in np.eye(3)], axis=-1
    )
    check("J = dp/dtheta (finite differences)").add(J, fd)

    import pinocchio as pin

    mb = delta.multibody
    mb.set_payload(0.0)
    q, v, a = mb.tree_state(T, TD, TDD)
    for k in range(samples):
        pin.forwardKinematics(mb.model, mb.data, q[k])
        pin.updateFramePlacements(mb.model, mb.data)
        ends = [mb.data.oMf[f].translation for f in mb.end_frames]
        plats = [mb.data.oMf[f].translation for f in mb.platform_frames]
        check("loops closed (Pinocchio kinematics)").add(ends, plats)
        check("J_c v = 0 (Pinocchio constraint Jacobian)").add(
            mb.constraint_jacobian(q[k]) @ v[k], np.zeros(9)
        )
    if delta.kinematic_only:  # no mass: every dynamic quantity is 0 = 0 or undefined
        report.skipped.extend((name, NO_MASS) for name in DYNAMIC_CHECKS)
        report.seconds = time.perf_counter() - t0
        return report
    tau_nf = mb.actuator_torques(q, v, a)  # friction excluded
    from pinmodel.delta.multibody import ACTUATED

    for k in range(samples):
        kkt = mb.accelerations(q[k], v[k], tau_nf[k], method="kkt")
        if mb.tree_is_regular:
            acc = mb.accelerations(q[k], v[k], tau_nf[k], method="constraint")
            check("FD(ID(theta_dd)) = theta_dd (constraints)").add(acc[ACTUATED], TDD[k])
            check("KKT solve = constraintDynamics").add(kkt, acc)
        else:
            check("FD(ID(theta_dd)) = theta_dd (constraints)").add(kkt[ACTUATED], TDD[k])
            checks[
                "FD(ID(theta_dd)) = theta_dd (constraints)"
            ].note = "massless forearms or platform: the KKT solve"
    tau = delta.inverse_dynamics(T, TD, TDD)
    P1, PD1, PDD1 = delta.platform_motion(T, TD, TDD)
    tau2, _ = delta.cartesian_inverse_dynamics(P1, PD1, PDD1)
    check("scenario 1 (IGM) = scenario 2 (Cartesian)").add(tau2, tau)
    # gravity holding torques against the potential energy's gradient
    zero = np.zeros_like(T)
    g = delta.g(T)
    dU = np.stack(
        [
            (delta.energy(T + h * e, zero)[1] - delta.energy(T - h * e, zero)[1]) / (2 * h)
            for e in np.eye(3)
        ],
        axis=-1,
    )
    check("g = dU/dtheta (finite differences)").add(g, dU)
    power = np.einsum("ni,ni->n", tau_nf, TD)
    check("tau . theta_d = dE/dt (finite diff.)").add(_fd_energy(delta, T, TD, TDD, 1e-5), power)
    # the simplified model is exact with massless forearms
    light = Delta.from_spec(_spec_without_forearms(delta))
    check("simplified = multibody, massless forearms").add(
        light.inverse_dynamics(T, TD, TDD, model="simplified"),
        light.inverse_dynamics(T, TD, TDD, model="multibody"),
    )

    # the full parallelogram (two rods on spherical joints, six loops), from the geometry alone
    from pinmodel.delta.parallelogram import ParallelogramModel

    spacing = delta.geometry.forearm_spacing or 0.1 * delta.geometry.forearm_length
    full, residual = ParallelogramModel(delta.geometry, delta.masses, spacing).actuator_torques(
        T, TD, TDD
    )
    c = check("parallelogram model = one-rod model")
    c.add(full, tau_nf)
    c.note = f"passive equations balanced to {residual:.1e} N m" + (
        "" if delta.geometry.forearm_spacing else f"; width {spacing:g} m assumed (none given)"
    )
    report.seconds = time.perf_counter() - t0
    return report


def _spec_without_forearms(delta: Delta):  # type: ignore[no-untyped-def]
    from pinmodel.delta.io import DeltaSpec

    masses = dataclasses.replace(delta.masses, forearm_mass=0.0)
    return DeltaSpec(delta.name, delta.geometry, masses, delta.ratings, delta.source)
