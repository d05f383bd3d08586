"""CLIK and the secondary objectives against the book's formulas, one iteration at a time.

Every expected value here is computed independently of :mod:`pinmodel.ik.clik`: the step laws
of sec. 3.7 (pseudo-inverse, damped least squares, Jacobian transpose, analytical Jacobian with
the ZYZ / RPY T(phi) of eq. 3.64), the orientation errors of eqs. 3.85, 3.87 and 3.91 from the
rotation matrices, the null-space projection (I - J^+ J) qd_0, the objectives of eqs. 3.56-3.58
(and the closed-form det J_P of the anthropomorphic arm, eq. 3.42), and the documented defaults,
messages and iteration counts. A probe objective in the null-space slot records the iterates:
its gradient is zero, so qd_0 = 0 and the step is the task step itself.
"""

from __future__ import annotations

import math
import sys
import warnings
from fractions import Fraction

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.dh import load_dh
from pinmodel.errors import InputError, NotFoundError
from pinmodel.ik import clik
from pinmodel.ik.clik import solve, track
from pinmodel.ik.objectives import JointLimitDistance, Manipulability, ObstacleDistance
from pinmodel.robot import Robot

# -- robots and configurations ---------------------------------------------------------------


@pytest.fixture(scope="module")
def puma() -> Robot:
    return Robot.from_dh("puma560")


@pytest.fixture(scope="module")
def ur5() -> Robot:
    return Robot.from_dh("ur5")


@pytest.fixture(scope="module")
def panda() -> Robot:
    return Robot.from_dh("panda")


@pytest.fixture(scope="module")
def planar2() -> Robot:
    return Robot.from_dh("two_link_planar")


@pytest.fixture(scope="module")
def planar3() -> Robot:
    return Robot.from_dh("three_link_planar")


@pytest.fixture(scope="module")
def arm() -> Robot:
    return Robot.from_dh("anthropomorphic_arm")


# a regular PUMA configuration (sigma_min(J) = 0.10 > eps = 0.05, ZYZ theta = 0.61 rad, RPY
# theta = -0.55 rad: far from every singularity) and a start 0.06 rad away from it
PUMA_Q = np.array([0.3, 0.8, -0.9, 0.4, 0.7, 0.5])
PUMA_DQ = np.array([0.04, -0.03, 0.05, -0.06, 0.03, 0.05])
PANDA_Q = np.array([0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.7])
UR5_Q = np.array([0.4, -1.1, 1.3, -0.9, 1.2, 0.3])
FAR = np.array([3.0, 0.0, 0.0])  # beyond the reach of every arm used here [m]


class Probe:
    """A secondary objective for the null-space slot with a constant gradient ``g`` (zero by
    default: then qd_0 = 0, (I - J^+ J) qd_0 = 0 and the step is exactly the task step). It
    records the iterate q of every step and fails the test beyond ``limit`` steps (a loop that
    would never end); the gradient is NaN at the calls listed in ``nan_at``."""

    def __init__(self, n: int, g=None, limit: int = 1000, nan_at: tuple[int, ...] = ()):
        self.g = np.zeros(n) if g is None else np.asarray(g, dtype=np.float64)
        self.limit = limit
        self.nan_at = nan_at
        self.qs: list[np.ndarray] = []

    def value(self, q: np.ndarray) -> float:
        return 0.0

    def gradient(self, q: np.ndarray) -> np.ndarray:
        self.qs.append(np.array(q, dtype=np.float64))
        if len(self.qs) > self.limit:
            raise AssertionError(f"more than {self.limit} CLIK steps")
        if len(self.qs) - 1 in self.nan_at:
            return np.full(self.g.shape, np.nan)
        return self.g.copy()


def first_step(robot: Robot, target, q0: np.ndarray, g=None, **kw) -> np.ndarray:
    """dq of the first CLIK iteration from q0 (recorded by the probe at the second step)."""
    probe = Probe(robot.n, g)
    solve(robot, target, q0=q0, max_iter=2, null_space=probe, **kw)
    assert len(probe.qs) >= 2, "the solver stopped after one step"
    assert_close(probe.qs[0], q0, 0.0, what="first iterate = q0")
    return probe.qs[1] - probe.qs[0]


# -- the book's formulas ---------------------------------------------------------------------


def theta_r(R: np.ndarray) -> np.ndarray:
    """theta r of a rotation (inverse of eq. 2.25, 0 <= theta < pi)."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    theta = math.acos(c)
    if theta < 1e-12:
        return np.zeros(3)
    r = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return theta * r / (2.0 * math.sin(theta))


def angle_axis_error(R_d: np.ndarray, R_e: np.ndarray) -> np.ndarray:
    """Eq. 3.87: e_O = r sin(theta) = 1/2 (n_e x n_d + s_e x s_d + a_e x a_d)."""
    return 0.5 * sum(np.cross(R_e[:, i], R_d[:, i]) for i in range(3))


def quaternion(R: np.ndarray) -> tuple[float, np.ndarray]:
    """Eqs. 2.33-2.34 (eta >= 0)."""
    r = R
    eta = 0.5 * math.sqrt(max(r[0, 0] + r[1, 1] + r[2, 2] + 1.0, 0.0))
    eps = 0.5 * np.array(
        [
            math.copysign(
                math.sqrt(max(r[0, 0] - r[1, 1] - r[2, 2] + 1.0, 0.0)), r[2, 1] - r[1, 2]
            ),
            math.copysign(
                math.sqrt(max(r[1, 1] - r[2, 2] - r[0, 0] + 1.0, 0.0)), r[0, 2] - r[2, 0]
            ),
            math.copysign(
                math.sqrt(max(r[2, 2] - r[0, 0] - r[1, 1] + 1.0, 0.0)), r[1, 0] - r[0, 1]
            ),
        ]
    )
    return eta, eps


def quaternion_error(R_d: np.ndarray, R_e: np.ndarray) -> np.ndarray:
    """Eq. 3.91: e_O = eta_e eps_d - eta_d eps_e - S(eps_d) eps_e."""
    eta_d, eps_d = quaternion(R_d)
    eta_e, eps_e = quaternion(R_e)
    S = np.array(
        [[0.0, -eps_d[2], eps_d[1]], [eps_d[2], 0.0, -eps_d[0]], [-eps_d[1], eps_d[0], 0.0]]
    )
    return eta_e * eps_d - eta_d * eps_e - S @ eps_e


def zyz(R: np.ndarray) -> np.ndarray:
    """Eq. 2.19, theta in (0, pi)."""
    return np.array(
        [
            math.atan2(R[1, 2], R[0, 2]),
            math.atan2(math.hypot(R[0, 2], R[1, 2]), R[2, 2]),
            math.atan2(R[2, 1], -R[2, 0]),
        ]
    )


def rpy(R: np.ndarray) -> np.ndarray:
    """Eq. 2.22, theta in (-pi/2, pi/2)."""
    return np.array(
        [
            math.atan2(R[1, 0], R[0, 0]),
            math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])),
            math.atan2(R[2, 1], R[2, 2]),
        ]
    )


def T_of(phi: np.ndarray, rep: str) -> np.ndarray:
    """T(phi) with omega = T(phi) phi_dot (eq. 3.64 for ZYZ, and its RPY counterpart)."""
    cf, sf, ct, st = math.cos(phi[0]), math.sin(phi[0]), math.cos(phi[1]), math.sin(phi[1])
    if rep == "zyz":
        return np.array([[0.0, -sf, cf * st], [0.0, cf, sf * st], [1.0, 0.0, ct]])
    return np.array([[0.0, -sf, cf * ct], [0.0, cf, sf * ct], [1.0, 0.0, -st]])


def wrap(x: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * np.asarray(x)))


def pose_error(robot: Robot, q: np.ndarray, T_d: np.ndarray, frame=None) -> np.ndarray:
    """[p_d - p_e; theta r] at q (the book's e with the exact orientation error)."""
    T = robot.fk(q, frame)
    return np.concatenate([T_d[:3, 3] - T[:3, 3], theta_r(T_d[:3, :3] @ T[:3, :3].T)])


def target_at(robot: Robot, q: np.ndarray, shift=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = robot.fk(q).copy()
    T[:3, 3] += shift
    return T


def dls(J: np.ndarray, e: np.ndarray, k2: float) -> np.ndarray:
    """Eq. 3.59: J^T (J J^T + k^2 I)^-1 e."""
    return J.T @ np.linalg.solve(J @ J.T + k2 * np.eye(J.shape[0]), e)


# -- one iteration of solve against the step laws -------------------------------------------


@pytest.mark.parametrize("orientation", ["log", "angle_axis", "quaternion"])
def test_newton_step_with_each_geometric_orientation_error(puma, orientation):
    """pinv at a regular configuration: dq = J^-1 [p_d - p_e; e_O], e_O of the chosen kind."""
    T_d = target_at(puma, PUMA_Q)
    q0 = PUMA_Q + PUMA_DQ
    T_e = puma.fk(q0)
    R_d, R_e = T_d[:3, :3], T_e[:3, :3]
    e_o = {
        "log": theta_r(R_d @ R_e.T),
        "angle_axis": angle_axis_error(R_d, R_e),
        "quaternion": quaternion_error(R_d, R_e),
    }[orientation]
    e = np.concatenate([T_d[:3, 3] - T_e[:3, 3], e_o])
    expected = np.linalg.solve(puma.J(q0), e)
    dq = first_step(puma, T_d, q0, method="pinv", orientation=orientation)
    assert_close(dq, expected, 1e-12, 1e-9, what=f"{orientation} Newton step")


@pytest.mark.parametrize("rep", ["zyz", "rpy"])
def test_newton_step_with_the_analytical_jacobian(puma, rep):
    """Euler-angle error (eq. 3.85): dq = J_A^-1 [p_d - p_e; phi_d - phi_e], with
    J_A = [J_P; T^-1(phi_e) J_O]."""
    angles = zyz if rep == "zyz" else rpy
    T_d = target_at(puma, PUMA_Q)
    q0 = PUMA_Q + PUMA_DQ
    T_e = puma.fk(q0)
    phi_e = angles(T_e[:3, :3])
    J = puma.J(q0)
    J_A = np.vstack([J[:3], np.linalg.solve(T_of(phi_e, rep), J[3:])])
    e = np.concatenate([T_d[:3, 3] - T_e[:3, 3], wrap(angles(T_d[:3, :3]) - phi_e)])
    dq = first_step(puma, T_d, q0, method="pinv", orientation=rep)
    assert_close(dq, np.linalg.solve(J_A, e), 1e-12, 1e-9, what=f"{rep} Newton step")


def test_transpose_step_uses_the_optimal_alpha(puma):
    """Eq. 3.72: dq = alpha J^T e, alpha = e^T J J^T e / ||J J^T e||^2."""
    T_d = target_at(puma, PUMA_Q)
    q0 = PUMA_Q + PUMA_DQ
    J = puma.J(q0)
    e = pose_error(puma, q0, T_d)
    JJte = J @ J.T @ e
    alpha = (e @ JJte) / (JJte @ JJte)
    dq = first_step(puma, T_d, q0, method="transpose")
    assert_close(dq, alpha * J.T @ e, 1e-13, 1e-9, what="transpose step")


def test_default_dls_is_newton_away_from_singularities(puma):
    """Defaults damping = eps = 0.05: sigma_min(J) = 0.10 > eps, so no damping at all."""
    T_d = target_at(puma, PUMA_Q)
    q0 = PUMA_Q + PUMA_DQ
    J = puma.J(q0)
    assert np.linalg.svd(J, compute_uv=False)[-1] > 0.08
    expected = np.linalg.solve(J, pose_error(puma, q0, T_d))
    assert_close(first_step(puma, T_d, q0), expected, 1e-12, 1e-9, what="default dls step")


# near the wrist singularity (theta_5 = 0.1): sigma_min(J) = 0.035, in (0, eps)
PUMA_NEAR_SINGULAR = np.array([0.3, 0.8, -0.9, 0.4, 0.1, 0.5])


@pytest.mark.parametrize(
    ("damping", "eps", "shift"),
    [(None, None, 0.05), (0.2, 0.1, 0.15), (0.01, 0.2, 0.15), (None, None, 0.002)],
)
def test_dls_damping_grows_below_eps(puma, damping, eps, shift):
    """Eq. 3.59 with k^2 = k_max^2 (1 - (sigma_min / eps)^2) below eps (defaults
    k_max = eps = 0.05), bounded by ||e||^2 (the last case: a small error)."""
    kw = {} if damping is None else {"damping": damping, "eps": eps}
    k_max, eps_ = (0.05, 0.05) if damping is None else (damping, eps)
    q0 = PUMA_NEAR_SINGULAR.copy()
    T_d = target_at(puma, q0 - shift * np.array([1.0, -1.0, 1.0, 1.0, 0.0, -1.0]))
    J = puma.J(q0)
    sigma = np.linalg.svd(J, compute_uv=False)[-1]
    assert 0.03 < sigma < 0.04 < eps_
    e = pose_error(puma, q0, T_d)
    k2 = min(k_max**2 * (1.0 - sigma**2 / eps_**2), float(e @ e))
    expected = dls(J, e, k2)
    assert np.abs(expected).max() < 1.0  # below the step cap
    assert np.abs(expected - np.linalg.solve(J, e)).max() > 1e-3 * np.abs(expected).max()
    dq = first_step(puma, T_d, q0, method="dls", **kw)
    assert_close(dq, expected, 1e-12, 1e-8, what="damped step")


def test_pinv_on_a_planar_arm_is_the_least_squares_step(planar2):
    """A planar arm's J J^T (6 x 6, rank 2) is singular everywhere: dq = J^+ e, the minimum-norm
    least-squares solution (J^+ from the SVD)."""
    q0 = np.array([0.3, 0.5])
    T_d = target_at(planar2, np.array([0.36, 0.42]))
    J = planar2.J(q0)
    expected = np.linalg.pinv(J) @ pose_error(planar2, q0, T_d)
    dq = first_step(planar2, T_d, q0, method="pinv")
    assert_close(dq, expected, 1e-14, 1e-10, what="least-squares step")


@pytest.mark.parametrize(("k0", "step_size"), [(None, None), (3.5, 0.5)])
def test_null_space_term_is_projected(panda, k0, step_size):
    """Redundant Panda: dq = lambda J^+ e + (I - J^+ J) k0 g, g = (dw/dq)^T (default k0 = 1,
    lambda = 1); the null-space part does not move the end effector to first order."""
    kw = {}
    if k0 is not None:
        kw = {"k0": k0, "step_size": step_size}
    k0_, lam = (1.0, 1.0) if k0 is None else (k0, step_size)
    T_d = target_at(panda, PANDA_Q)
    q0 = PANDA_Q + 0.03
    J = panda.J(q0)
    # a gradient with a large component along the null space of J
    g = np.array([0.05, -0.1, 0.08, 0.02, -0.04, 0.07, -0.03]) + 0.2 * np.linalg.svd(J)[2][-1]
    Jp = np.linalg.pinv(J)
    null = (np.eye(7) - Jp @ J) @ (k0_ * g)
    expected = lam * Jp @ pose_error(panda, q0, T_d) + null
    assert np.abs(null).max() > 0.05
    dq = first_step(panda, T_d, q0, g=g, method="pinv", **kw)
    assert_close(dq, expected, 1e-12, 1e-9, what="step with null-space term")
    assert_close(J @ (dq - lam * Jp @ pose_error(panda, q0, T_d)), 0.0, 1e-12)


def test_default_start_is_the_middle_of_the_joint_ranges(puma):
    probe = Probe(puma.n)
    solve(puma, target_at(puma, PUMA_Q), max_iter=1, null_space=probe)
    middle = (np.asarray(puma.lower) + np.asarray(puma.upper)) / 2.0
    assert np.abs(middle).max() > 1.0  # PUMA's ranges are not centred on 0
    assert_close(probe.qs[0], middle, 1e-15, what="default q0")


# -- stopping: iterations, tolerance, refinement, restarts -----------------------------------


def residual(robot: Robot, q: np.ndarray, T_d: np.ndarray) -> float:
    return float(np.linalg.norm(pose_error(robot, q, T_d)))


def test_converged_at_the_start_takes_no_iteration(ur5):
    T_d = target_at(ur5, UR5_Q)
    for max_iter in (1, 30):
        res = solve(ur5, T_d, q0=UR5_Q, max_iter=max_iter)
        assert res.success is True
        assert res.iterations == 0
        assert res.attempts == 1
        assert res.residual < 1e-12
        assert res.reason == f"converged: residual {res.residual:.2e} < tol 1e-10"
        assert_close(res.q, UR5_Q, 0.0)


def test_unreachable_target_uses_the_default_30_iterations_and_no_restart(ur5):
    T_d = target_at(ur5, UR5_Q, FAR)
    probe = Probe(ur5.n, limit=200)
    res = solve(ur5, T_d, q0=UR5_Q, null_space=probe)
    assert res.success is False
    assert res.iterations == 30
    assert len(probe.qs) == 30
    assert res.attempts == 1
    assert res.q.shape == (6,)
    assert res.residual > 1.0
    assert res.reason == f"no convergence in 30 iterations (best residual {res.residual:.2e})"
    # q is the best iterate and residual its residual
    assert_close(res.residual, residual(ur5, res.q, T_d), 1e-12)
    assert res.residual <= min(residual(ur5, q, T_d) for q in probe.qs) + 1e-12


@pytest.mark.parametrize("max_iter", [1, 2, 7])
def test_iterations_add_up_over_restarts(ur5, max_iter):
    T_d = target_at(ur5, UR5_Q, FAR)
    probe = Probe(ur5.n, limit=100)
    res = solve(ur5, T_d, q0=UR5_Q, max_iter=max_iter, restarts=2, seed=4, null_space=probe)
    assert res.success is False
    assert res.attempts == 3
    assert res.iterations == 3 * max_iter
    assert len(probe.qs) == 3 * max_iter
    assert res.q.shape == (6,)
    assert_close(res.residual, residual(ur5, res.q, T_d), 1e-12)
    assert res.reason.startswith(f"no convergence in {max_iter} iterations (best residual ")


def test_restarts_start_from_the_seeded_random_draws(puma):
    """Attempt k > 0 starts at the k-th uniform draw within the limits of default_rng(seed)."""
    T_d = target_at(puma, PUMA_Q, FAR)
    runs = []
    for _ in range(2):
        probe = Probe(puma.n, limit=100)
        res = solve(puma, T_d, q0=PUMA_Q, max_iter=3, restarts=2, seed=11, null_space=probe)
        runs.append((res, probe.qs))
    (res, qs), (res2, qs2) = runs
    starts = [qs[0], qs[3], qs[6]]
    gen = np.random.default_rng(11)
    assert_close(starts[0], PUMA_Q, 0.0, what="first attempt from q0")
    for start in starts[1:]:
        assert_close(start, gen.uniform(puma.lower, puma.upper), 0.0, what="restart start")
    assert_close(res2.q, res.q, 0.0, what="same seed, same result")
    assert_close(np.array(qs2), np.array(qs), 0.0, what="same seed, same iterates")


def test_a_restart_that_converges_counts_its_attempt(ur5):
    """The first attempt stops on a non-finite step at iteration 0; the restart converges."""
    T_d = target_at(ur5, UR5_Q)
    probe = Probe(ur5.n, nan_at=(0,))
    res = solve(ur5, T_d, q0=UR5_Q + 0.1, restarts=3, seed=2, max_iter=100, null_space=probe)
    assert res.success is True
    assert res.attempts == 2
    assert res.iterations == len(probe.qs) - 1  # steps of the second attempt
    assert res.iterations > 0
    assert res.reason == f"converged: residual {res.residual:.2e} < tol 1e-10"
    assert_close(res.residual, residual(ur5, res.q, T_d), 1e-12)


def test_non_finite_step_stops_the_attempt(ur5):
    T_d = target_at(ur5, UR5_Q)
    q0 = UR5_Q + 0.1
    res = solve(ur5, T_d, q0=q0, null_space=Probe(ur5.n, nan_at=(0,)))
    assert res.success is False
    assert res.iterations == 0
    assert res.attempts == 1
    assert res.reason == "non-finite step at iteration 0"
    assert_close(res.q, q0, 0.0)
    assert_close(res.residual, residual(ur5, q0, T_d), 1e-12)


def test_representation_singularity_stops_the_attempt(planar2):
    """A planar arm's z axis never leaves the base z: ZYZ theta = 0 at every q, T(phi) is not
    invertible and the first step stops with the SingularityError's message."""
    q0 = np.array([0.3, 0.5])
    T_d = target_at(planar2, np.array([0.4, 0.4]))
    res = solve(planar2, T_d, q0=q0, orientation="zyz")
    assert res.success is False
    assert res.iterations == 0
    assert res.reason == (
        "stopped at iteration 0: ZYZ representation singularity: sin(theta) = 0.00e+00 "
        "(< 1e-06); T(phi) is not invertible there: use rep='rpy' or the geometric Jacobian"
    )
    assert_close(res.q, q0, 0.0)


def test_tolerance_must_be_beaten_strictly(planar2):
    """A target 0.5 m off the arm's plane: the residual is exactly 0.5 at every q (J has no z
    row, so every step is zero); residual < tol is required, = tol is not enough."""
    q0 = np.zeros(2)
    T_d = target_at(planar2, q0, (0.0, 0.0, 0.5))
    res = solve(planar2, T_d, q0=q0, tol=0.5, max_iter=3)
    assert res.success is False
    assert res.residual == 0.5
    assert res.iterations == 3
    assert res.reason == "no convergence in 3 iterations (best residual 5.00e-01)"
    just_above = math.nextafter(0.5, 1.0)
    res = solve(planar2, T_d, q0=q0, tol=just_above, max_iter=3)
    assert res.success is True
    assert res.iterations == 0
    assert res.reason == f"converged: residual 5.00e-01 < tol {just_above:.0e}"


def test_transpose_with_a_zero_step(planar2):
    """Stretched planar arm, target further along its line: J^T e = 0, so alpha's denominator
    ||J J^T e||^2 is 0; the step is zero (no division by zero) until max_iter."""
    q0 = np.zeros(2)
    T_d = target_at(planar2, q0, (1.0, 0.0, 0.0))
    probe = Probe(2)
    res = solve(planar2, T_d, q0=q0, method="transpose", max_iter=4, null_space=probe)
    assert res.success is False
    assert res.iterations == 4
    assert res.residual == 1.0
    assert_close(np.array(probe.qs), 0.0, 0.0, what="iterates never move")
    assert_close(res.q, q0, 0.0)


def test_refinement_continues_an_attempt_that_is_nearly_there(ur5):
    """Residual < 1e-4 at the cap: the attempt continues up to 5 max_iter iterations."""
    rng = np.random.default_rng(3)
    T_d = target_at(ur5, UR5_Q)
    q0 = UR5_Q + rng.normal(scale=2e-6, size=6)
    assert 1e-6 < residual(ur5, q0, T_d) < 3e-5
    # lambda = 0.5: the residual halves per iteration, ~17 iterations to 1e-10
    res = solve(ur5, T_d, q0=q0, method="pinv", step_size=0.5, max_iter=5)
    assert res.success is True
    assert 5 < res.iterations <= 25
    assert res.attempts == 1
    # lambda = 0.01: still above tol after 5 x 4 iterations
    probe = Probe(6, limit=100)
    res = solve(ur5, T_d, q0=q0, method="pinv", step_size=0.01, max_iter=4, null_space=probe)
    assert res.success is False
    assert res.iterations == 20
    assert len(probe.qs) == 20
    assert res.reason == f"no convergence in 20 iterations (best residual {res.residual:.2e})"


def test_ties_between_attempts_keep_the_first(planar3):
    """A target 0.5 m off the plane of a three-link planar arm: every attempt reaches the
    in-plane pose exactly, so every residual is exactly 0.5; the attempt from q0 (converging
    to q_true) is returned, not a later one (other elbow or turn)."""
    q_true = np.array([0.4, 0.6, -0.5])
    T_d = target_at(planar3, q_true, (0.0, 0.0, 0.5))
    res = solve(planar3, T_d, q0=q_true + 0.05, method="pinv", restarts=3, seed=1, max_iter=40)
    assert res.success is False
    assert res.residual == 0.5
    assert_close(res.q, q_true, 1e-9, what="the first attempt's solution")


# -- solve's inputs --------------------------------------------------------------------------


def test_deprecation_warning_points_at_the_caller(ur5):
    T_d = target_at(ur5, UR5_Q)
    N = 3
    t = np.array([0.0, 0.001, 0.002])
    args = (t, np.repeat(T_d[None, :3, 3], N, 0), np.repeat(T_d[None, :3, :3], N, 0))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        solve(ur5, T_d, q0=UR5_Q, gain=0.7)
        track(ur5, *args, np.zeros((N, 6)), q0=UR5_Q, K=30.0)
    assert [w.category for w in caught] == [DeprecationWarning, DeprecationWarning]
    assert [str(w.message) for w in caught] == [
        "gain= is deprecated and will be removed in the next release: use step_size=",
        "K= is deprecated and will be removed in the next release: use K_P=",
    ]
    # stacklevel: the warning names the caller's line, not a line of clik.py (under mutmut,
    # whose trampoline adds frames between the caller and solve, the frame above the caller)
    assert all(w.filename != clik.__file__ for w in caught)
    if "mutmut" not in sys.modules:
        assert [w.filename for w in caught] == [__file__, __file__]


def test_target_checks_and_messages(ur5):
    R = np.eye(3)
    cases = [
        (np.eye(2), "target must be a 4x4 transform or (p, R), got shape (2, 2)"),
        (np.eye(3), "target must be a 4x4 transform or (p, R), got shape (3, 3)"),
        (
            (np.zeros(2), R),
            "target p must have shape (3,) and R (3, 3), got (2,), (3, 3)",
        ),
        (
            (np.zeros(3), np.eye(2)),
            "target p must have shape (3,) and R (3, 3), got (3,), (2, 2)",
        ),
        ((np.array([0.1, np.nan, 0.2]), R), "target must be finite"),
        ((np.zeros(3), np.diag([1.0, np.inf, 1.0])), "target must be finite"),
    ]
    bad_rotation = "target rotation is not a rotation matrix (R^T R != I or det != 1)"
    cases += [
        ((np.zeros(3), (1.0 + 1e-6) * R), bad_rotation),  # R^T R - I = 2e-6 > 1e-9
        ((np.zeros(3), np.diag([1.0, 1.0, -1.0])), bad_rotation),  # a reflection
    ]
    for target, message in cases:
        with pytest.raises(InputError) as info:
            solve(ur5, target)
        assert str(info.value) == message
    # R^T R - I = 4e-10 <= 1e-9: a rotation
    res = solve(ur5, (np.zeros(3), (1.0 + 2e-10) * R), max_iter=1)
    assert res.iterations == 1


def test_targets_of_any_real_number_type(ur5):
    """Entries that are not floats (exact fractions) are converted: same target, same answer."""
    T_d = target_at(ur5, UR5_Q)
    fractions = [[Fraction(x) for x in row] for row in T_d]
    p = [Fraction(x) for x in T_d[:3, 3]]
    R = [[Fraction(x) for x in row] for row in T_d[:3, :3]]
    for target in (fractions, (p, R)):
        res = solve(ur5, target, q0=UR5_Q + 0.02)
        assert res.success, res.reason
        assert_close(res.q, UR5_Q, 1e-9)


def test_solve_messages(ur5):
    T_d = np.eye(4)
    cases = [
        ({"method": "newton"}, "method must be one of pinv, dls, transpose; got 'newton'"),
        (
            {"orientation": "xyz"},
            "orientation must be one of log, angle_axis, quaternion, zyz, rpy; got 'xyz'",
        ),
        ({"tol": 0.0}, "tol must be a finite number > 0, got 0.0"),
        ({"step_size": -1.0}, "step_size must be a finite number > 0, got -1.0"),
        ({"damping": math.inf}, "damping must be a finite number > 0, got inf"),
        ({"eps": "1"}, "eps must be a finite number > 0, got '1'"),
        ({"max_iter": 0}, "max_iter must be >= 1 and restarts >= 0, got 0, 0"),
        ({"restarts": -1}, "max_iter must be >= 1 and restarts >= 0, got 30, -1"),
        ({"max_iter": -2, "restarts": 4}, "max_iter must be >= 1 and restarts >= 0, got -2, 4"),
        ({"q0": np.zeros(5)}, "q0 must have shape (6,) or (N, 6) with N >= 1; got shape (5,)"),
        ({"q0": np.zeros((2, 6))}, "q0 must have shape (6,), got (2, 6)"),
    ]
    for kw, message in cases:
        with pytest.raises(InputError) as info:
            solve(ur5, T_d, **kw)
        assert str(info.value) == message, kw


# -- track: one integration step at a time ---------------------------------------------------


def hold(T: np.ndarray, N: int) -> tuple[np.ndarray, np.ndarray]:
    return np.repeat(T[None, :3, 3], N, axis=0), np.repeat(T[None, :3, :3], N, axis=0)


class Quadratic:
    """w(q) = g^T q - 0.05 ||q||^2, gradient g - 0.1 q (for the null-space terms of track)."""

    def __init__(self, g):
        self.g = np.asarray(g, dtype=np.float64)

    def value(self, q):
        return float(self.g @ q - 0.05 * q @ q)

    def gradient(self, q):
        return self.g - 0.1 * np.asarray(q)


PANDA_G = np.array([0.3, -0.2, 0.4, 0.1, -0.5, 0.2, 0.3])
PANDA_V = np.array([0.02, -0.01, 0.03, 0.1, -0.05, 0.08])


@pytest.mark.parametrize("orientation", ["log", "angle_axis", "quaternion"])
def test_track_records_the_pose_error_of_the_chosen_kind(puma, orientation):
    T_d = target_at(puma, PUMA_Q)
    q0 = PUMA_Q + PUMA_DQ
    N = 2
    P, R = hold(T_d, N)
    run = track(
        puma, np.array([0.0, 0.001]), P, R, np.zeros((N, 6)), q0=q0, orientation=orientation
    )
    T_e = puma.fk(q0)
    R_d, R_e = T_d[:3, :3], T_e[:3, :3]
    e_o = {
        "log": theta_r(R_d @ R_e.T),
        "angle_axis": angle_axis_error(R_d, R_e),
        "quaternion": quaternion_error(R_d, R_e),
    }[orientation]
    assert np.abs(e_o).min() > 5e-4  # every component matters
    assert_close(run.e[0], np.concatenate([T_d[:3, 3] - T_e[:3, 3], e_o]), 1e-14)


def first_order_step(robot, q, k, P, R, V, dt, K_P, frame=None, damping=0.0, g=None, k0=1.0):
    J = robot.J(q, frame)
    T = robot.fk(q, frame)
    e = np.concatenate([P[k] - T[:3, 3], theta_r(R[k] @ T[:3, :3].T)])
    Jp = (
        np.linalg.pinv(J)
        if damping == 0.0
        else J.T @ np.linalg.inv(J @ J.T + damping**2 * np.eye(6))
    )
    qd = Jp @ (V[k] + K_P * e)
    if g is not None:
        qd = qd + (np.eye(robot.n) - Jp @ J) @ (k0 * (g - 0.1 * q))
    return qd, e


@pytest.mark.parametrize(
    "kw",
    [
        {},  # K_P = 100, k0 = 1, the end effector, no damping
        {"frame": "frame5", "null_space": True},
        {"damping": 0.5, "null_space": True, "k0": 2.5},
        {"damping": 0.3, "K_P": [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]},
        {"K_P": 0.0},
        {"K_P": 0.5},
    ],
)
def test_track_first_order_steps(panda, kw):
    """qd_k = J^+ (v_d + K_P e) + (I - J^+ J) k0 dw/dq (J^+ = J^T (J J^T + k^2 I)^-1 when damped),
    q_{k+1} = q_k + dt qd_k; the last sample repeats the last velocity."""
    kw = dict(kw)
    g = PANDA_G if kw.pop("null_space", False) else None
    K_P = np.asarray(kw.get("K_P", 100.0))
    T_d = target_at(panda, PANDA_Q)
    q0 = PANDA_Q + 0.02
    N, dt = 4, 0.002
    t = dt * np.arange(N)
    P, R = hold(T_d, N)
    V = np.tile(PANDA_V, (N, 1))
    run = track(panda, t, P, R, V, q0=q0, null_space=None if g is None else Quadratic(g), **kw)
    assert_close(run.t, t, 0.0)
    assert run.q.shape == run.qd.shape == (N, 7)
    assert_close(run.q[0], q0, 0.0)
    for k in range(N - 1):
        qd, e = first_order_step(
            panda,
            run.q[k],
            k,
            P,
            R,
            V,
            dt,
            K_P,
            frame=kw.get("frame"),
            damping=kw.get("damping", 0.0),
            g=g,
            k0=kw.get("k0", 1.0),
        )
        assert_close(run.e[k], e, 1e-14, what=f"e[{k}]")
        assert_close(run.qd[k], qd, 1e-12, 1e-9, what=f"qd[{k}]")
        assert_close(run.q[k + 1], run.q[k] + dt * qd, 1e-12, 1e-9, what=f"q[{k + 1}]")
    assert_close(run.qd[-1], run.qd[-2], 0.0, what="last velocity")


def test_track_second_order_steps(panda):
    """Eq. 3.102 with the defaults K_P = 100, K_D = 20, k0 = 1, semi-implicit:
    qdd = J^+ (a_d + K_D (v_d - J qd) + K_P e - J_dot qd) + (I - J^+ J)(k0 dw/dq - K_D qd),
    qd_{k+1} = qd_k + dt qdd, q_{k+1} = q_k + dt qd_{k+1}; for a frame that is not the tool."""
    frame = "frame6"
    T_d = panda.fk(PANDA_Q, frame)
    q0 = PANDA_Q + 0.02
    N, dt = 4, 0.002
    t = dt * np.arange(N)
    P, R = hold(T_d, N)
    V = np.tile(PANDA_V, (N, 1))
    A = np.tile(np.array([0.1, 0.2, -0.1, 0.3, -0.2, 0.1]), (N, 1))
    run = track(
        panda,
        t,
        P,
        R,
        V,
        q0=q0,
        second_order=True,
        a_d=A,
        frame=frame,
        null_space=Quadratic(PANDA_G),
    )
    assert_close(run.qd[0], 0.0, 0.0, what="starts at rest")
    for k in range(N - 1):
        q, qd = run.q[k], run.qd[k]
        J = panda.J(q, frame)
        T = panda.fk(q, frame)
        e = np.concatenate([P[k] - T[:3, 3], theta_r(R[k] @ T[:3, :3].T)])
        Jp = np.linalg.pinv(J)
        Jdot = panda.J_dot(q, qd, frame)
        qdd = Jp @ (A[k] + 20.0 * (V[k] - J @ qd) + 100.0 * e - Jdot @ qd)
        qdd = qdd + (np.eye(7) - Jp @ J) @ (PANDA_G - 0.1 * q - 20.0 * qd)
        assert_close(run.e[k], e, 1e-14, what=f"e[{k}]")
        assert_close(run.qd[k + 1], qd + dt * qdd, 1e-12, 1e-9, what=f"qd[{k + 1}]")
        assert_close(run.q[k + 1], q + dt * (qd + dt * qdd), 1e-12, 1e-9, what=f"q[{k + 1}]")
    assert np.abs(run.qd[1:]).min() > 0.0


def test_track_undamped_on_a_planar_arm(planar2):
    """Default damping 0: the pseudo-inverse, defined although J J^T (6 x 6, rank 2) is not
    invertible."""
    q0 = np.array([0.3, 0.5])
    T_d = target_at(planar2, np.array([0.32, 0.47]))
    N, dt = 3, 0.001
    P, R = hold(T_d, N)
    run = track(planar2, dt * np.arange(N), P, R, np.zeros((N, 6)), q0=q0)
    qd, _ = first_order_step(planar2, q0, 0, P, R, np.zeros((N, 6)), dt, 100.0)
    assert_close(run.q[1], q0 + dt * qd, 1e-14, 1e-10)


def test_track_accepts_two_samples_and_any_real_numbers(puma):
    T_d = target_at(puma, PUMA_Q)
    q0 = PUMA_Q + PUMA_DQ
    t = [Fraction(0), Fraction(1, 1000)]
    P = [[Fraction(x) for x in T_d[:3, 3]]] * 2
    R = [[[Fraction(x) for x in row] for row in T_d[:3, :3]]] * 2
    V = [[Fraction(1, 100)] * 6] * 2
    A = [[Fraction(-1, 10)] * 6] * 2
    for second_order in (False, True):
        run = track(puma, t, P, R, V, q0=q0, second_order=second_order, a_d=A)
        assert run.t.dtype == np.float64
        assert_close(run.t, [0.0, 0.001], 0.0)
        assert run.q.dtype == run.qd.dtype == run.e.dtype == np.float64
        assert_close(run.e[0], pose_error(puma, q0, T_d), 1e-14)
        assert np.isfinite(run.q).all()
        assert np.isfinite(run.qd).all()


def test_track_messages(panda):
    N = 3
    t = np.array([0.0, 0.01, 0.02])
    P, R = hold(panda.fk(PANDA_Q), N)
    V = np.zeros((N, 6))
    increasing = "t must be increasing, shape (N,) with N >= 2"
    cases = [
        ({"orientation": "zyz"}, "orientation must be angle_axis, log or quaternion; got 'zyz'"),
        ({"t": t[:, None]}, increasing),
        ({"t": np.array([0.0, 0.01, 0.01])}, increasing),
        ({"t": np.array([0.0])}, increasing),
        ({"t": np.float64(0.0)}, increasing),
        ({"p_d": P[:2]}, "p_d must be finite with shape (3, 3), got (2, 3)"),
        ({"R_d": R[:, :2]}, "R_d must be finite with shape (3, 3, 3), got (3, 2, 3)"),
        ({"v_d": V[:, :5]}, "v_d must be finite with shape (3, 6), got (3, 5)"),
        ({"second_order": True}, "second_order=True needs a_d, shape (N, 6)"),
        (
            {"second_order": True, "a_d": V[:, :5]},
            "a_d must be finite with shape (3, 6), got (3, 5)",
        ),
        (
            {"second_order": True, "a_d": np.full((N, 6), np.nan)},
            "a_d must be finite with shape (3, 6), got (3, 6)",
        ),
        (
            {"q0": np.zeros(5)},
            "q0 must have shape (7,) or (N, 7) with N >= 1; got shape (5,)",
        ),
        ({"K_P": -1.0}, "K_P must be a finite number >= 0 or 6 of them, got -1.0"),
        ({"K_D": [1.0, 2.0]}, "K_D must be a finite number >= 0 or 6 of them, got [1.0, 2.0]"),
    ]
    for kw, message in cases:
        args = {"t": t, "p_d": P, "R_d": R, "v_d": V, "q0": PANDA_Q, **kw}
        with pytest.raises(InputError) as info:
            track(panda, **args)
        assert str(info.value) == message, kw
    # the frame is checked before the gains
    with pytest.raises(NotFoundError):
        track(panda, t, P, R, V, q0=PANDA_Q, frame="nope", K_P=-1.0)


# -- objectives ------------------------------------------------------------------------------


def central_difference(f, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    return np.array([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(q.size)])


def test_manipulability_position_task_is_the_book_determinant(arm):
    """Anthropomorphic arm: det J_P = a2 a3 s3 (a2 c2 + a3 c23) (eq. 3.42), so
    w = sqrt(det(J_P J_P^T)) = |det J_P|; its gradient against central differences of it."""
    table = load_dh("anthropomorphic_arm")
    a2, a3 = table.rows[1].a, table.rows[2].a

    def book(q):
        return abs(a2 * a3 * math.sin(q[2]) * (a2 * math.cos(q[1]) + a3 * math.cos(q[1] + q[2])))

    w = Manipulability(arm, task="position")
    for q in (np.array([0.3, 0.4, 0.9]), np.array([-1.2, 1.1, -0.7])):
        assert_close(w.value(q), book(q), 1e-14)
        assert_close(w.gradient(q), central_difference(book, q), 1e-8)


def test_manipulability_full_task_is_the_default(puma):
    """6 x 6 J: w = sqrt(det(J J^T)) = |det J| (full task by default)."""
    w = Manipulability(puma)
    assert w.task == "full"
    assert w.step == 1e-6
    for q in (PUMA_Q, PUMA_NEAR_SINGULAR):
        J = puma.J(q)
        assert_close(w.value(q), abs(np.linalg.det(J)), 1e-14, 1e-10)
        J_P = J[:3]
        assert abs(w.value(q) - math.sqrt(np.linalg.det(J_P @ J_P.T))) > 1e-3


def test_manipulability_task_message(puma):
    with pytest.raises(InputError) as info:
        Manipulability(puma, task="orientation")
    assert str(info.value) == "task must be 'position' or 'full', got 'orientation'"


def test_joint_limit_distance_is_eq_3_57():
    lower = np.array([-1.0, 0.0, -3.0])
    upper = np.array([2.0, 0.5, -1.0])  # a range narrower than 1 is fine
    w = JointLimitDistance(lower, upper)
    mid, span = (lower + upper) / 2.0, upper - lower

    def book(q):
        return -sum(((q - mid) / span) ** 2) / (2 * q.size)

    assert w.value(mid) == 0.0
    assert_close(w.gradient(mid), 0.0, 0.0)
    assert_close(w.value(upper), -1.0 / 8.0, 1e-15)
    q = np.array([0.3, 0.4, -2.7])
    assert_close(w.value(q), book(q), 1e-15)
    assert_close(w.gradient(q), central_difference(book, q), 1e-9)
    assert_close(w.gradient(q), -(q - mid) / (3 * span**2), 1e-15)


def test_joint_limit_distance_inputs():
    w = JointLimitDistance([Fraction(-1), Fraction(0)], [Fraction(1), Fraction(1, 2)])
    assert w.lower.dtype == w.upper.dtype == np.float64
    assert_close(w.lower, [-1.0, 0.0], 0.0)
    assert_close(w.gradient(np.array([0.5, 0.0])), [-0.5 / 8.0, 0.25 / 0.5], 1e-15)
    assert w.gradient(np.array([0.5, 0.0])).dtype == np.float64
    message = "joint limits must have the same shape and upper > lower"
    for lower, upper in (
        ([0.0], [1.0, 2.0, 3.0]),  # broadcastable, but not the same shape
        ([0.0, 1.0], [1.0, 1.0]),  # an empty range
        ([0.0, 1.0], [1.0, 0.5]),
    ):
        with pytest.raises(InputError) as info:
            JointLimitDistance(np.array(lower), np.array(upper))
        assert str(info.value) == message


def test_obstacle_distance_of_another_frame(puma):
    """w = ||p(q) - o|| for the origin of a frame, gradient J_P^T (p - o) / ||p - o|| against
    central differences of the distance computed from the frame's forward kinematics."""
    o = np.array([0.3, -0.2, 0.4])
    w = ObstacleDistance(puma, [Fraction(3, 10), Fraction(-1, 5), Fraction(2, 5)], frame="frame3")
    assert w.obstacle.dtype == np.float64

    def book(q):
        return float(np.linalg.norm(puma.fk(q, "frame3")[:3, 3] - o))

    assert abs(book(PUMA_Q) - float(np.linalg.norm(puma.fk(PUMA_Q)[:3, 3] - o))) > 0.1
    assert_close(w.value(PUMA_Q), book(PUMA_Q), 1e-15)
    assert_close(w.gradient(PUMA_Q), central_difference(book, PUMA_Q), 1e-8)


def test_obstacle_distance_at_the_obstacle_and_messages(puma):
    """At the obstacle itself (||p - o|| = 0) the gradient is defined as 0."""
    w = ObstacleDistance(puma, puma.fk(PUMA_Q)[:3, 3])
    assert w.value(PUMA_Q) == 0.0
    grad = w.gradient(PUMA_Q)
    assert grad.shape == (6,)
    assert_close(grad, 0.0, 0.0)
    # at distance exactly 1 m the analytic gradient applies: the stretched planar arm's tip is
    # at [2, 0, 0], the obstacle at [1, 0, 0], so the gradient is J_P^T [1, 0, 0]
    planar2 = Robot.from_dh("two_link_planar")
    w1 = ObstacleDistance(planar2, [1.0, 0.0, 0.0])
    assert w1.value(np.zeros(2)) == 1.0
    assert_close(w1.gradient(np.zeros(2)), planar2.J(np.zeros(2))[0], 0.0)
    for obstacle, shown in (([0.1, 0.2], "[0.1, 0.2]"), ([0.0, np.nan, 0.0], "[0.0, nan, 0.0]")):
        with pytest.raises(InputError) as info:
            ObstacleDistance(puma, obstacle)
        assert str(info.value) == f"obstacle must be 3 finite numbers [m], got {shown}"


def test_limit_shapes_that_do_not_broadcast_are_an_input_error():
    from pinmodel.errors import InputError
    from pinmodel.ik.objectives import JointLimitDistance

    with pytest.raises(InputError, match="joint limits must have the same shape and upper > lower"):
        JointLimitDistance(np.zeros(2), np.ones(3))


def test_a_list_target_is_a_pair_and_a_ragged_one_an_input_error():
    from pinmodel.errors import InputError
    from pinmodel.ik import clik

    p, R = clik._target([[0.1, 0.2, 0.3], np.eye(3)])
    np.testing.assert_array_equal(p, [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(R, np.eye(3))
    with pytest.raises(InputError, match=r"target must be a 4x4 transform or \(p, R\) of numbers"):
        clik._target([[0.1, 0.2], [[1, 0], [0]]])
