"""CLIK: convergence, every orientation error and method, limits, restarts, redundancy, tracking."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.errors import InputError, NotFoundError
from pinmodel.ik.clik import METHODS, ORIENTATIONS, solve, track
from pinmodel.ik.objectives import JointLimitDistance, Manipulability, ObstacleDistance
from pinmodel.robot import Robot


@pytest.fixture(scope="module")
def ur5() -> Robot:
    return Robot.from_example("ur5")


@pytest.fixture(scope="module")
def panda() -> Robot:
    return Robot.from_dh("panda")


def _pose_error(robot: Robot, q: np.ndarray, T: np.ndarray) -> float:
    T_q = robot.fk(q)
    return float(np.abs(T_q - T).max())


@pytest.mark.parametrize("name", ["ur5", "panda", "puma560", "kinova"])
def test_random_reachable_targets(name, rng):
    robot = Robot.from_example(name) if name in ("ur5", "kinova") else Robot.from_dh(name)
    for k in range(25):
        T = robot.fk(robot.random_q(seed=rng))
        res = solve(robot, T, q0=robot.random_q(seed=rng), restarts=20, seed=k)
        assert res.success, res.reason
        assert res.residual < 1e-10
        assert _pose_error(robot, res.q, T) < 1e-9
        assert np.all(res.q >= robot.lower - 1e-12)
        assert np.all(res.q <= robot.upper + 1e-12)


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize("method", METHODS)
def test_every_method_and_orientation_error(ur5, method, orientation, rng):
    """From a nearby start, at a well-conditioned target (sigma_min(J) > 0.1: the plain
    pseudo-inverse is not meant to cope with singularities), every combination converges; the
    Jacobian transpose converges linearly, so it gets a looser tolerance and more steps."""
    while True:
        q_true = ur5.random_q(seed=rng)
        if np.linalg.svd(ur5.J(q_true), compute_uv=False)[-1] > 0.1:
            break
    T = ur5.fk(q_true)
    q0 = q_true + rng.normal(scale=0.1, size=ur5.n)  # a nearby start: no restarts needed
    tol, max_iter = (1e-6, 20000) if method == "transpose" else (1e-9, 200)
    res = solve(ur5, T, q0=q0, method=method, orientation=orientation, max_iter=max_iter, tol=tol)
    assert res.success, f"{method}/{orientation}: {res.reason}"
    assert _pose_error(ur5, res.q, T) < 10 * tol


def test_unreachable_target_is_a_clear_result(ur5):
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.0]  # UR5 reach is under 1 m
    res = solve(ur5, T, restarts=2, seed=0, max_iter=50)
    assert not res.success
    assert "no convergence" in res.reason
    assert np.isfinite(res.q).all()
    assert math.isfinite(res.residual)
    assert res.attempts == 3


def test_joint_limits_are_respected(rng):
    robot = Robot.from_dh("puma560")  # limits narrower than a turn
    for k in range(10):
        T = robot.fk(robot.random_q(seed=rng))
        res = solve(robot, T, restarts=30, seed=k)
        assert res.success
        assert np.all(res.q >= robot.lower)
        assert np.all(res.q <= robot.upper)


def test_bad_inputs(ur5):
    with pytest.raises(InputError, match="method"):
        solve(ur5, np.eye(4), method="newton")
    with pytest.raises(InputError, match="orientation"):
        solve(ur5, np.eye(4), orientation="xyz")
    with pytest.raises(InputError, match="not a rotation"):
        solve(ur5, np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(InputError, match="4x4"):
        solve(ur5, np.eye(3))
    with pytest.raises(InputError, match="finite"):
        solve(ur5, np.full((4, 4), np.nan))
    with pytest.raises(InputError, match="q0"):
        solve(ur5, np.eye(4), q0=np.zeros(5))
    with pytest.raises(NotFoundError):
        solve(ur5, np.eye(4), frame="nope")


def test_null_space_keeps_the_pose_and_raises_the_objective(panda, rng):
    """Redundant Panda: with the null-space term towards the middle of the joint ranges the
    solution reaches the same pose with a better joint-limit objective."""
    q_true = panda.random_q(seed=rng)
    T = panda.fk(q_true)
    objective = JointLimitDistance.of(panda)
    plain = solve(panda, T, q0=q_true + 0.3, method="pinv", max_iter=300)
    with_null = solve(
        panda, T, q0=q_true + 0.3, method="pinv", null_space=objective, k0=50.0, max_iter=300
    )
    assert plain.success
    assert with_null.success
    assert objective.value(with_null.q) > objective.value(plain.q)


def test_objective_gradients_by_finite_differences(panda, rng):
    q = panda.random_q(seed=rng)
    for objective in (
        Manipulability(panda),
        JointLimitDistance.of(panda),
        ObstacleDistance(panda, [0.3, 0.2, 0.5]),
    ):
        h = 1e-5
        fd = np.array(
            [
                (objective.value(q + h * e) - objective.value(q - h * e)) / (2 * h)
                for e in np.eye(panda.n)
            ]
        )
        assert_close(objective.gradient(q), fd, 1e-7, 1e-6, what=type(objective).__name__)


def _line(robot: Robot, q0: np.ndarray, d: np.ndarray, duration: float = 2.0, N: int = 2001):
    """A straight line of the end effector with a cubic timing law, orientation fixed."""
    T0 = robot.fk(q0)
    t = np.linspace(0.0, duration, N)
    s = t / duration
    P = T0[:3, 3] + (3 * s**2 - 2 * s**3)[:, None] * d
    V = np.zeros((N, 6))
    V[:, :3] = ((6 * s - 6 * s**2) / duration)[:, None] * d
    A = np.zeros((N, 6))
    A[:, :3] = ((6 - 12 * s) / duration**2)[:, None] * d
    R = np.repeat(T0[None, :3, :3], N, axis=0)
    return t, P, R, V, A


PANDA_START = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])


def test_tracking_first_and_second_order(panda):
    t, P, R, V, A = _line(panda, PANDA_START, np.array([0.0, 0.3, -0.1]))
    first = track(panda, t, P, R, V, q0=PANDA_START, K_P=50.0)
    assert np.abs(first.e).max() < 1e-5, "first-order CLIK error (dt = 1 ms, K = 50)"
    second = track(panda, t, P, R, V, q0=PANDA_START, K_P=400.0, second_order=True, a_d=A, K_D=40)
    assert np.abs(second.e).max() < 1e-4, "second-order CLIK error"
    assert first.q.shape == (t.size, panda.n)
    assert first.e.shape == (t.size, 6)


def test_null_space_raises_manipulability_along_a_tracked_path(panda):
    """The issue's measure: on the redundant Panda, the manipulability null-space term raises
    w(q) = sqrt(det(J J^T)) along the path compared with the plain pseudo-inverse, with the
    same end-effector motion."""
    t, P, R, V, _ = _line(panda, PANDA_START, np.array([0.0, 0.3, -0.1]))
    w = Manipulability(panda)
    plain = track(panda, t, P, R, V, q0=PANDA_START, K_P=50.0)
    null = track(panda, t, P, R, V, q0=PANDA_START, K_P=50.0, null_space=w, k0=200.0)
    w_plain = np.array([w.value(q) for q in plain.q[::50]])
    w_null = np.array([w.value(q) for q in null.q[::50]])
    assert np.abs(null.e).max() < 1e-5, "the end effector still follows the path"
    assert w_null.mean() > 1.02 * w_plain.mean(), (w_null.mean(), w_plain.mean())
    assert w_null[-1] > w_plain[-1]


def test_tracking_bad_inputs(panda):
    t, P, R, V, _ = _line(panda, PANDA_START, np.array([0.0, 0.1, 0.0]), N=11)
    with pytest.raises(InputError, match="increasing"):
        track(panda, t[::-1], P, R, V, q0=PANDA_START)
    with pytest.raises(InputError, match="p_d"):
        track(panda, t, P[:5], R, V, q0=PANDA_START)
    with pytest.raises(InputError, match="a_d"):
        track(panda, t, P, R, V, q0=PANDA_START, second_order=True)


# -- one vocabulary for solve and track ------------------------------------------------------
def _wrapped(dq: np.ndarray) -> np.ndarray:
    """Angle differences in (-pi, pi], computed through the complex exponential."""
    return np.angle(np.exp(1j * np.asarray(dq)))


@pytest.mark.parametrize(
    ("name", "closed"), [("anthropomorphic_wrist", "anthropomorphic_wrist"), ("puma560", "puma560")]
)
def test_solve_and_track_reach_the_closed_form_solution(name, closed, rng):
    """The same target through the Newton iteration (solve) and through the closed loop in time
    (track, constant reference, v_d = 0) ends at the same q as the book's closed form, which is
    pure NumPy on the DH table (independent of Pinocchio and of CLIK). Started 0.05 rad from one
    closed-form branch, both stay on it; 1e-9 rad is the closed form's own rounding (its
    residual is ~1e-15) amplified by the condition number of J (< 1e3 here)."""
    from pinmodel import ik, load_dh

    table = load_dh(name)
    robot = Robot.from_dh(name)
    for _ in range(3):
        while True:
            q_true = robot.random_q(seed=rng)
            if np.linalg.svd(robot.J(q_true), compute_uv=False)[-1] > 0.05:
                break
        T = robot.fk(q_true)
        branches = [s for s in getattr(ik.closed_form, closed)(table, T) if s.within_limits]
        assert branches, "q_true itself is one of the closed-form solutions"
        q_cf = np.array(branches[int(rng.integers(len(branches)))].q)
        q0 = q_cf + rng.normal(scale=0.05, size=robot.n)

        solved = solve(robot, T, q0=q0, step_size=1.0)
        assert solved.success, solved.reason
        assert_close(_wrapped(solved.q - q_cf), 0.0, 1e-9, what=f"{name}: solve vs closed form")

        N = 401  # 0.4 s at 1 ms: K_P dt = 0.1, the error falls by 0.9^400 ~ 5e-19
        t = np.linspace(0.0, 0.4, N)
        P = np.repeat(T[None, :3, 3], N, axis=0)
        R = np.repeat(T[None, :3, :3], N, axis=0)
        run = track(robot, t, P, R, np.zeros((N, 6)), q0=q0, K_P=100.0)
        assert np.abs(run.e[-1]).max() < 1e-12
        assert_close(_wrapped(run.q[-1] - q_cf), 0.0, 1e-9, what=f"{name}: track vs closed form")


def test_track_gain_is_an_inverse_time_constant(ur5, rng):
    """K_P [1/s]: from a small initial error (linear regime) the first-order position error
    falls by (1 - K_P dt) per Euler step, the discrete form of de/dt = -K_P e; the default
    orientation error is the logarithm, as in solve (e_O = theta r exactly)."""
    q = ur5.random_q(seed=rng)
    T = ur5.fk(q)
    N, dt, K_P = 21, 1e-3, 50.0
    t = dt * np.arange(N)
    P = np.repeat(T[None, :3, 3], N, axis=0)
    R = np.repeat(T[None, :3, :3], N, axis=0)
    q0 = q + rng.normal(scale=1e-5, size=ur5.n)
    run = track(ur5, t, P, R, np.zeros((N, 6)), q0=q0, K_P=K_P)
    ratio = np.linalg.norm(run.e[1:], axis=1) / np.linalg.norm(run.e[:-1], axis=1)
    assert_close(ratio, 1.0 - K_P * dt, 1e-4, what="per-step error ratio")
    R0 = ur5.fk(q0)[:3, :3]
    theta, axis = _angle_axis(T[:3, :3] @ R0.T)
    assert_close(run.e[0, 3:], theta * axis, 1e-15, what="e_O = theta r (log) by default")


def _angle_axis(R: np.ndarray) -> tuple[float, np.ndarray]:
    """theta, r of a rotation by the book's eq. 2.22 (0 < theta < pi)."""
    theta = math.acos((np.trace(R) - 1.0) / 2.0)
    r = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return theta, r / (2.0 * math.sin(theta))


def test_step_size_scales_the_newton_step(ur5, rng):
    """step_size lambda: dq = lambda dq_Newton, so near a regular solution the residual
    contracts by |1 - lambda| per iteration: lambda = 0.5 needs many more iterations than
    Newton's lambda = 1 (quadratic). The transpose's optimal alpha is scaled too: its iterates
    change (a shorter step damps the zigzag of steepest descent, so it may even converge in
    fewer iterations)."""
    while True:
        q_true = ur5.random_q(seed=rng)
        if np.linalg.svd(ur5.J(q_true), compute_uv=False)[-1] > 0.1:
            break
    T = ur5.fk(q_true)
    q0 = q_true + rng.normal(scale=0.05, size=ur5.n)
    full = solve(ur5, T, q0=q0, method="pinv", max_iter=200)
    half = solve(ur5, T, q0=q0, method="pinv", step_size=0.5, max_iter=200)
    assert full.success
    assert half.success
    assert half.iterations > 3 * full.iterations, (half.iterations, full.iterations)
    tr_full = solve(ur5, T, q0=q0, method="transpose", tol=1e-6, max_iter=20000)
    tr_half = solve(ur5, T, q0=q0, method="transpose", tol=1e-6, max_iter=20000, step_size=0.5)
    assert tr_full.success
    assert tr_half.success
    assert tr_half.iterations != tr_full.iterations
    assert np.abs(tr_half.q - tr_full.q).max() > 1e-9


def test_deprecated_gain_names_still_work_with_a_warning(ur5, rng):
    q = ur5.random_q(seed=rng)
    T = ur5.fk(q)
    q0 = q + 0.05
    new = solve(ur5, T, q0=q0, step_size=0.7)
    with pytest.warns(DeprecationWarning, match=r"gain= is deprecated.*step_size="):
        old = solve(ur5, T, q0=q0, gain=0.7)
    assert old.iterations == new.iterations
    assert_close(old.q, new.q, 0.0, what="gain= is step_size=")
    with pytest.raises(InputError, match="not both"):
        solve(ur5, T, q0=q0, gain=0.7, step_size=0.7)

    N = 11
    t = np.linspace(0.0, 0.01, N)
    P = np.repeat(T[None, :3, 3], N, axis=0)
    R = np.repeat(T[None, :3, :3], N, axis=0)
    V = np.zeros((N, 6))
    new_run = track(ur5, t, P, R, V, q0=q0, K_P=30.0)
    with pytest.warns(DeprecationWarning, match=r"K= is deprecated.*K_P="):
        old_run = track(ur5, t, P, R, V, q0=q0, K=30.0)
    assert_close(old_run.q, new_run.q, 0.0, what="K= is K_P=")
    default = track(ur5, t, P, R, V, q0=q0)
    assert not np.allclose(default.q, new_run.q), "K_P is used (default 100, not 30)"
    with pytest.raises(InputError, match="not both"):
        track(ur5, t, P, R, V, q0=q0, K=30.0, K_P=30.0)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, "1", [1.0]])
def test_bad_step_size(ur5, bad):
    with pytest.raises(InputError, match="step_size"):
        solve(ur5, np.eye(4), step_size=bad)


@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "x", [1.0, 2.0, 3.0], 1j])
def test_bad_tracking_gains(panda, bad):
    t, P, R, V, _ = _line(panda, PANDA_START, np.array([0.0, 0.1, 0.0]), N=11)
    with pytest.raises(InputError, match="K_P"):
        track(panda, t, P, R, V, q0=PANDA_START, K_P=bad)
    with pytest.raises(InputError, match="K_D"):
        track(panda, t, P, R, V, q0=PANDA_START, K_D=bad)


def test_solve_and_track_leave_their_inputs_unmodified(panda, rng):
    """q0 (here beyond a joint limit, so the first iterate is clipped), the target (matrix or
    (p, R)) and the tracked path come back as they went in; the result is a new array."""
    q_true = panda.random_q(seed=rng)
    T = panda.fk(q_true)
    q0 = q_true + 0.05
    q0[3] = panda.upper[3] + 0.5
    saved_q0, saved_T = q0.copy(), T.copy()
    for target in (T, (T[:3, 3], T[:3, :3])):
        res = solve(
            panda, target, q0=q0, restarts=3, seed=1, tol=1e-6, null_space=Manipulability(panda)
        )
        assert res.success, res.reason
        assert_close(q0, saved_q0, 0.0, what="q0 after solve")
        assert_close(T, saved_T, 0.0, what="target after solve")
        res.q[:] = 0.0
        assert_close(q0, saved_q0, 0.0, what="q0 after writing into the result")
    t = np.array([0.0, 0.01, 0.02])
    p_d = np.stack([T[:3, 3]] * 3)
    R_d = np.stack([T[:3, :3]] * 3)
    v_d = np.zeros((3, 6))
    q_start = q_true.copy()
    inputs = [t, p_d, R_d, v_d, q_start]
    saved = [x.copy() for x in inputs]
    out = track(panda, t, p_d, R_d, v_d, q0=q_start, second_order=True, a_d=v_d)
    for x, x_saved in zip(inputs, saved, strict=True):
        assert_close(x, x_saved, 0.0, what="track input")
    assert not np.shares_memory(out.q, q_start)
