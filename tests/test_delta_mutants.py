"""Gaps of the Delta tests that mutation testing found (``mutmut run``, see [tool.mutmut] in
pyproject.toml): every check is against an independent computation (the loop geometry by
hand, finite differences, Pinocchio's multibody model, closed forms)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.delta import Delta, simplified
from pinmodel.delta import kinematics as kin
from pinmodel.errors import ModelError, PinmodelError, SingularityError

LAB = dict(
    arm_mass=0.3, arm_com=0.1, arm_inertia=1e-3, elbow_mass=0.05, forearm_mass=0.1,
    platform_mass=0.2, rotor_inertia=1e-5, gear_ratio=10.0,
)  # fmt: skip
TILTED = (1.5, -2.0, -9.81)  # gravity with a horizontal part: no term may drop its e or t part
Z = np.array([0.0, 0.0, 1.0])


def lab(**kw: object) -> Delta:
    params = {**LAB, **kw}
    return Delta(0.2, 0.05, 0.25, 0.6, theta_limits=(-0.7, 1.6), **params)  # type: ignore[arg-type]


def points(n: int, seed: int = 3) -> np.ndarray:
    """Platform positions well inside the lab Delta's workspace."""
    rng = np.random.default_rng(seed)
    return np.column_stack(
        [rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n), rng.uniform(-0.6, -0.45, n)]
    )


def by_hand(geo, T: np.ndarray) -> tuple[np.ndarray, ...]:
    """Unit vectors e_i from the azimuths, the elbows A_i = R e_i + L_A (cos th e_i - sin th z)
    and their first and second derivatives in theta_i, each (N, 3, 3)."""
    e = np.array([[math.cos(a), math.sin(a), 0.0] for a in geo.azimuths])
    c, s = np.cos(T)[..., None], np.sin(T)[..., None]
    LA = geo.arm_length
    A = geo.base_radius * e + LA * (c * e - s * Z)
    dA = LA * (-s * e - c * Z)
    d2A = LA * (-c * e + s * Z)
    return e, A, dA, d2A


def loop_identities(geo, P, PD, PDD, T, TD, TDD, tol: float) -> None:
    """|P_i - A_i| = L_B and its first two time derivatives, per arm."""
    e, A, dA, d2A = by_hand(geo, T)
    d = P[:, None, :] + geo.platform_radius * e - A
    dd = PD[:, None, :] - dA * TD[..., None]
    ddd = PDD[:, None, :] - dA * TDD[..., None] - d2A * TD[..., None] ** 2
    assert_close(np.linalg.norm(d, axis=2), geo.forearm_length, tol, what="|d_i| = L_B")
    assert_close(np.einsum("nij,nij->ni", d, dd), 0.0, tol, what="d . d'")
    assert_close(
        np.einsum("nij,nij->ni", d, ddd) + np.einsum("nij,nij->ni", dd, dd), 0.0, tol, what="d''"
    )


# -- the simplified model -----------------------------------------------------------------
@pytest.mark.parametrize("ratio", [2.0 / 3.0, 0.4])
def test_simplified_model_is_the_lumped_multibody_model(ratio: float) -> None:
    """Codourey's lumping, built by hand as a multibody Delta with massless forearms (where
    Pinocchio's model is exact): ratio m_f at each elbow, 3 (1 - ratio) m_f on the platform;
    tilted gravity and friction so that every term shows."""
    mf, fr = 0.5, (0.3, 0.2)
    heavy = lab(forearm_mass=mf, forearm_ratio=ratio, gravity=TILTED, friction=fr)
    lumped = lab(
        forearm_mass=0.0,
        elbow_mass=LAB["elbow_mass"] + ratio * mf,
        platform_mass=LAB["platform_mass"] + 3 * (1 - ratio) * mf,
        gravity=TILTED,
        friction=fr,
    )
    rng = np.random.default_rng(7)
    T = heavy.igm(points(6))
    TD, TDD = rng.normal(size=(2, 6, 3))
    for payload in (0.0, 0.7):
        tau = lumped.inverse_dynamics(T, TD, TDD, payload)
        assert_close(heavy.inverse_dynamics(T, TD, TDD, payload, model="simplified"), tau, 1e-10)
        assert_close(heavy.forward_dynamics(T, TD, tau, payload, model="simplified"), TDD, 1e-9)
    # the module's own default payload is no payload
    g, m = heavy.geometry, heavy.masses
    tau0 = lumped.inverse_dynamics(T, TD, TDD)
    assert_close(simplified.inverse_dynamics(g, m, T, TD, TDD), tau0, 1e-10, what="default")
    assert_close(simplified.forward_dynamics(g, m, T, TD, tau0), TDD, 1e-9, what="default")
    # and the lumped constants by hand
    I_b, first, m_n = simplified.lumped(m, g, 0.7)
    m_e = LAB["elbow_mass"] + ratio * mf
    assert I_b == pytest.approx(1e-3 + 0.3 * 0.1**2 + 100 * 1e-5 + m_e * 0.25**2, rel=1e-14)
    assert first == pytest.approx(0.3 * 0.1 + m_e * 0.25, rel=1e-14)
    assert m_n == pytest.approx(0.2 + 0.7 + 3 * (1 - ratio) * mf, rel=1e-14)


# -- kinematics ---------------------------------------------------------------------------
@pytest.mark.parametrize("branch", ["out", "in"])
def test_joint_accelerations_close_the_loops_on_both_branches(branch: str) -> None:
    d = lab()
    geo = d.geometry
    rng = np.random.default_rng(11)
    P = points(8)
    PD, PDD = rng.normal(size=(2, 8, 3))
    T, TD, TDD = kin.joint_accelerations(geo, P, PD, PDD, branch)
    loop_identities(geo, P, PD, PDD, T, TD, TDD, 1e-12)
    # the two branches are different solutions: the elbow-out one has the elbow further out
    e, A, _, _ = by_hand(geo, T)
    radial = np.einsum("nij,ij->ni", A - P[:, None, :] - geo.platform_radius * e, e)
    other = kin.joint_accelerations(geo, P, PD, PDD, "in" if branch == "out" else "out")[0]
    assert np.all(np.abs(other - T) > 1e-3)
    e2, A2, _, _ = by_hand(geo, other)
    radial2 = np.einsum("nij,ij->ni", A2 - P[:, None, :] - geo.platform_radius * e2, e2)
    assert np.all((radial > radial2) == (branch == "out"))


def test_single_inputs_give_single_outputs_and_the_default_branch() -> None:
    d = lab()
    geo = d.geometry
    p, pd, pdd = np.array([0.03, -0.02, -0.5]), np.array([0.2, -0.1, 0.3]), np.array([1.0, 2, -3])
    T, TD, TDD = kin.joint_accelerations(geo, p, pd, pdd)  # the default branch: elbow out
    assert T.shape == TD.shape == TDD.shape == (3,)
    loop_identities(geo, p[None], pd[None], pdd[None], T[None], TD[None], TDD[None], 1e-12)
    out = kin.joint_accelerations(geo, p[None], pd[None], pdd[None], "out")
    assert_close(np.stack([T, TD, TDD]), np.concatenate(out), 0, what="default = out")
    # J_dot of one configuration: (3, 3), the derivative of J along theta_d
    h = 1e-6
    Jd = kin.jacobian_dot(geo, T, TD)
    assert Jd.shape == (3, 3)
    fd = (kin.jacobian(geo, T + h * TD) - kin.jacobian(geo, T - h * TD)) / (2 * h)
    assert_close(Jd, fd, 1e-7, what="J_dot")


def serial_singular_delta() -> tuple[Delta, np.ndarray]:
    """Arm 1 at azimuth 0 stretched in line with its forearm, in exact binary numbers:
    c_1 = p + (r - R) e_1 = (-0.375, 0, -0.5), |c_1| = 0.625 = L_A + L_B, so K / rho = 1."""
    d = Delta(0.25, 0.125, 0.125, 0.5, azimuths=(0.0, 2 * math.pi / 3, 4 * math.pi / 3))
    return d, np.array([-0.25, 0.0, -0.5])


def test_serial_singularity_raises_and_names_the_point() -> None:
    d, p = serial_singular_delta()
    c1 = p + (0.125 - 0.25) * np.array([1.0, 0.0, 0.0])
    assert np.linalg.norm(c1) == 0.625  # stretched, exactly
    P = np.array([[0.0, 0.05, -0.45], p])
    assert d.solve_igm(P).reachable.all()
    with pytest.raises(SingularityError, match=re.escape(f"p = {P[1]} m is a serial")):
        kin.joint_accelerations(d.geometry, P, np.zeros(3), np.zeros(3))
    with pytest.raises(SingularityError, match="serial singularity"):
        kin.joint_accelerations(d.geometry, p, np.zeros(3), np.zeros(3))
    s = d.singularity(d.igm(p))
    assert float(s.serial) < 1e-12


def test_singularity_measures_by_hand() -> None:
    d = lab()
    geo = d.geometry
    P = np.array([[0.0, 0.0, -0.5], [0.12, -0.05, -0.55], [-0.08, 0.1, -0.42]])
    T = d.igm(P)
    e, A, dA, _ = by_hand(geo, T)
    for p in (None, P):
        s = kin.singularity(geo, T, p)
        dvec = P[:, None, :] + geo.platform_radius * e - A
        jq = np.einsum("nij,nij->ni", dvec, dA)
        assert_close(s.serial, np.min(np.abs(jq), axis=1) / (0.25 * 0.6), 1e-14, what="serial")
        sv = np.linalg.svd(dvec / 0.6, compute_uv=False)
        assert_close(s.parallel, sv[:, 2] / sv[:, 0], 1e-12, what="1 / cond")
        assert_close(s.det_Jq, np.prod(jq, axis=1), 1e-15, what="det J_q")
        assert_close(s.det_Jx, np.linalg.det(dvec), 1e-15, what="det J_x")
    # on the axis, by symmetry d_i / L_B = a e_i + b z: singular values sqrt(3/2) |a| (twice)
    # and sqrt(3) |b|
    unit = (P[0] + geo.platform_radius * e[0] - A[0, 0]) / 0.6  # arm 1
    a, b = unit @ e[0], unit[2]
    sv = sorted([math.sqrt(1.5) * abs(a), math.sqrt(3) * abs(b)])
    assert float(d.singularity(T[0]).parallel) == pytest.approx(sv[0] / sv[1], rel=1e-12)
    # the upper assembly: measures of the point given, not of the lower root
    up = kin.dgm(geo, T[1], root="upper")
    s_up = kin.singularity(geo, T[1], up)
    dvec = up + geo.platform_radius * e - A[1]
    jq = np.einsum("ij,ij->i", dvec, dA[1])
    assert float(s_up.serial) == pytest.approx(np.min(np.abs(jq)) / 0.15, rel=1e-12)
    assert float(s_up.det_Jx) == pytest.approx(np.linalg.det(dvec), rel=1e-12)


# -- the multibody model ------------------------------------------------------------------
def skewed(**kw: object) -> Delta:
    """Uneven azimuths (sum t_i != 0) and tilted gravity: offsets along the motor axes and
    horizontal gravity terms cannot cancel between the arms."""
    params = {**LAB, "forearm_mass": 0.4, "gravity": TILTED, **kw}
    az = np.radians([-90.0, 20.0, 160.0])
    return Delta(0.2, 0.05, 0.25, 0.6, azimuths=az, **params)  # type: ignore[arg-type]


def test_energy_by_hand() -> None:
    """Kinetic and potential energy of the bodies summed by hand: arms about fixed axes, point
    masses at the elbows and the platform, each forearm a uniform rod from A_i to P_i (kinetic
    energy m (|v_A|^2 + v_A . v_P + |v_P|^2) / 6)."""
    d = skewed()
    geo, m = d.geometry, d.masses
    rng = np.random.default_rng(5)
    T = d.igm(points(5))
    TD = rng.normal(size=(5, 3))
    P, PD, _ = kin.platform_acceleration(geo, T, TD, np.zeros_like(T))
    e, A, dA, _ = by_hand(geo, T)
    B = geo.base_radius * e
    arm_dir = (A - B) / geo.arm_length
    Ad = dA * TD[..., None]
    Pi, vP = P[:, None, :] + geo.platform_radius * e, PD[:, None, :]
    for payload in (1.0, 0.0):  # a fresh model's first payload is 1 kg
        mp = m.platform_mass + payload
        I_axis = m.arm_inertia + m.arm_mass * m.arm_com**2 + m.gear_ratio**2 * m.rotor_inertia
        K = 0.5 * I_axis * np.sum(TD**2, axis=1) + 0.5 * mp * np.sum(PD**2, axis=1)
        K += np.sum(0.5 * m.elbow_mass * np.sum(Ad**2, axis=2), axis=1)
        rod = np.sum(Ad**2, axis=2) + np.sum(Ad * vP, axis=2) + np.sum(vP**2, axis=2)
        K += np.sum(m.forearm_mass / 6 * rod, axis=1)
        moment = m.arm_mass * (B + m.arm_com * arm_dir) + m.elbow_mass * A
        moment = moment + m.forearm_mass * (A + Pi) / 2
        U = -(np.sum(moment, axis=1) + mp * P) @ np.array(TILTED)
        kinetic, potential = d.energy(T, TD, payload)
        assert_close(kinetic, K, 1e-12, 1e-12, what=f"kinetic, payload {payload}")
        assert_close(potential, U, 1e-12, 1e-12, what=f"potential, payload {payload}")
    # and a fresh model asked for 1 kg first carries it: statics g(1 kg) - g(0) = J^T (-1 kg g)
    fresh, rest = skewed(), skewed()
    J = kin.jacobian(geo, T)
    expected = np.einsum("nji,j->ni", J, -1.0 * np.array(TILTED))
    assert_close(fresh.g(T, payload=1.0) - rest.g(T), expected, 1e-10, what="payload statics")


def test_names_of_the_tree() -> None:
    mb = lab().multibody
    model = mb.model
    assert model.name == "delta"
    assert list(model.names) == [
        "universe", "motor1", "elbow1", "motor2", "elbow2", "motor3", "elbow3", "platform",
    ]  # fmt: skip
    assert mb.arm_joints == [model.getJointId(f"motor{i}") for i in (1, 2, 3)]
    assert mb.forearm_joints == [model.getJointId(f"elbow{i}") for i in (1, 2, 3)]
    assert mb.platform_joint == model.getJointId("platform")
    for i in (1, 2, 3):
        for name in (f"arm{i}", f"forearm{i}", f"forearm{i}_end", f"platform{i}"):
            assert model.getFrameId(name) < model.nframes, name
    assert [cm.name for cm in mb.cmodels] == ["loop1", "loop2", "loop3"]


def test_baumgarte_gains_are_validated() -> None:
    mb = lab().multibody
    for kp, kd in ((-1.0, 0.0), (0.0, -2.0), (math.inf, 0.0), (0.0, math.nan)):
        with pytest.raises(ModelError, match=r"Baumgarte K[pd] must be a finite number >= 0"):
            mb.set_baumgarte(kp, kd)


def loop_error_by_hand(geo, q: np.ndarray) -> np.ndarray:
    """Forearm end minus platform point (9,) from the tree coordinates: the forearm direction
    R_t(theta + phi) R_e(gamma) (-z) in the arm's axes (e_i, t_i, z)."""
    e = np.array([[math.cos(a), math.sin(a), 0.0] for a in geo.azimuths])
    t = np.cross(Z, e)
    th, phi, gam, p = q[[0, 3, 6]], q[[1, 4, 7]], q[[2, 5, 8]], q[9:]
    A = by_hand(geo, th[None])[1][0]
    b = th + phi
    dirs = (
        (-np.sin(b) * np.cos(gam))[:, None] * e
        + np.sin(gam)[:, None] * t
        + (-np.cos(b) * np.cos(gam))[:, None] * Z
    )
    return (A + geo.forearm_length * dirs - p - geo.platform_radius * e).ravel()


@pytest.mark.parametrize("method", ["kkt", "constraint"])
@pytest.mark.parametrize("gains", [(0.0, 0.0), (400.0, 0.0), (0.0, 40.0), (400.0, 40.0)])
def test_baumgarte_stabilisation_drives_the_loop_error(method: str, gains: tuple) -> None:
    """With a loop error e and a velocity that violates the loops, the accelerations satisfy
    e'' = -Kp e - Kd e' (finite differences of the loop error computed by hand)."""
    d = lab()
    mb = d.multibody
    T = d.igm([0.02, -0.01, -0.5])
    q, v, _ = mb.tree_state(T[None], np.array([[0.5, -0.3, 0.2]]), np.zeros((1, 3)))
    rng = np.random.default_rng(0)
    q, v = q[0] + 1e-3 * rng.normal(size=12), v[0] + 0.05 * rng.normal(size=12)
    kp, kd = gains
    mb.set_baumgarte(kp, kd)
    a = mb.accelerations(q, v, np.array([0.3, -0.2, 0.1]), method=method)
    h = 1e-4
    geo = d.geometry
    ep = loop_error_by_hand(geo, q + h * v + h * h / 2 * a)
    em = loop_error_by_hand(geo, q - h * v + h * h / 2 * a)
    e0 = loop_error_by_hand(geo, q)
    assert np.abs(e0).max() > 1e-4  # the loops really are open
    ed, edd = (ep - em) / (2 * h), (ep - 2 * e0 + em) / h**2
    assert_close(edd, -kp * e0 - kd * ed, 1e-5, what=f"e'' with Kp, Kd = {gains}")


def test_assembly_by_newton_matches_the_igm_and_fails_cleanly() -> None:
    d = lab()
    mb = d.multibody
    P = points(3)
    T = d.igm(P)
    q_ref = mb.tree_state(T, np.zeros_like(T), np.zeros_like(T))[0]
    guess = np.zeros(12)
    guess[[0, 3, 6]], guess[[1, 4, 7]] = math.radians(30), -math.radians(30)
    for k in range(3):
        assert_close(mb.assemble(P[k], guess), q_ref[k], 1e-9, what="Newton = IGM")
    far = np.array([0.0, 0.0, -5.0])
    with pytest.raises(PinmodelError, match=re.escape(f"platform at p = {far} m (residual")):
        mb.assemble(far, guess)


def test_jacobian_of_the_upper_assembly_and_the_default_igm_branch() -> None:
    d = lab()
    geo = d.geometry
    theta, h = np.array([0.3, 0.5, 0.4]), 1e-6
    up = kin.dgm(geo, theta, root="upper")
    fd = np.stack(
        [(kin.dgm(geo, theta + h * e, "upper") - kin.dgm(geo, theta - h * e, "upper")) / (2 * h)
         for e in np.eye(3)],
        -1,
    )  # fmt: skip
    assert_close(kin.jacobian(geo, theta, up), fd, 1e-8, what="J at the upper root")
    # kin.igm's default branch is elbow out: the elbows further out than on the other branch
    P = points(5)
    T, T_in = kin.igm(geo, P), kin.igm(geo, P, "in")
    e, A, _, _ = by_hand(geo, T)
    _, A_in, _, _ = by_hand(geo, T_in)
    assert_close(np.linalg.norm(P[:, None, :] + 0.05 * e - A, axis=2), 0.6, 1e-12)
    assert np.all(np.einsum("nij,ij->ni", A - A_in, e) > 0)


def test_parallel_singularity_raises_and_names_the_configuration() -> None:
    """Equal arm angles with cos theta = (L_B - R + r) / L_A put the platform at the elbows'
    height: the three forearms are horizontal, J_x = [d_i] is singular."""
    d = Delta(0.2, 0.05, 0.25, 0.3)
    th = math.acos((0.3 - 0.2 + 0.05) / 0.25)
    p = np.array([[0.01, -0.02, -0.4], [0.0, 0.0, -0.25 * math.sin(th)]])
    T = np.array([d.igm(p[0]), [th, th, th]])
    e, A, _, _ = by_hand(d.geometry, T)
    assert_close(np.linalg.norm(p[:, None, :] + 0.05 * e - A, axis=2), 0.3, 1e-15)
    with pytest.raises(SingularityError, match=re.escape(f"theta = {T[1]} rad is a parallel")):
        kin.jacobian(d.geometry, T, p)


def test_coulomb_friction_vanishes_at_rest() -> None:
    # F_v theta_d + F_s sgn(theta_d): zero torque at theta_d = 0 (sgn(0) = 0), signed otherwise
    from pinmodel.delta import simplified
    from pinmodel.delta.params import DeltaMasses, Friction

    masses = DeltaMasses(friction=Friction(0.3, 0.7))
    out = simplified.friction(masses, np.array([[0.0, 2.0, -1.0]]))
    np.testing.assert_array_equal(out, [[0.0, 0.3 * 2.0 + 0.7, -0.3 - 0.7]])
