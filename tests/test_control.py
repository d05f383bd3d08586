"""Controllers, sensors and actuators (book chapter 8) against independent computations.

The closed-loop tests integrate their own plants (a double integrator, the PUMA 560 through
ABA) with semi-implicit Euler, so they do not depend on pinmodel's simulator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel import load_dh
from pinmodel.control import (
    PID,
    Actuator,
    ComputedTorque,
    Controller,
    Encoder,
    PDGravity,
    VelocityEstimator,
    gravity_feedforward,
    inverse_dynamics_feedforward,
    with_payload,
)
from pinmodel.errors import InputError, NotFoundError
from pinmodel.reference import ReferenceChain
from pinmodel.robot import Robot


@pytest.fixture(scope="module")
def puma() -> Robot:
    return Robot.from_dh("puma560")


@pytest.fixture(scope="module")
def puma_ref() -> ReferenceChain:
    return ReferenceChain.from_dh(load_dh("puma560"))


def _state(robot: Robot, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    n = robot.n
    q = robot.random_q(seed=rng)
    q_d = robot.random_q(seed=rng)
    return q, rng.normal(size=n), q_d, rng.normal(size=n), rng.normal(size=n)


# -- computed torque -----------------------------------------------------------------------------
def test_computed_torque_perfect_model_linearises(puma: Robot, rng: np.random.Generator) -> None:
    Kp, Kd = rng.uniform(50, 200, 6), rng.uniform(10, 30, 6)
    ct = ComputedTorque(puma, Kp, Kd)
    for _ in range(20):
        q, qd, q_d, qd_d, qdd_d = _state(puma, rng)
        tau = ct(0.0, q, qd, q_d, qd_d, qdd_d)
        y = qdd_d + Kd * (qd_d - qd) + Kp * (q_d - q)
        # qdd = B^{-1}(tau - n) by ABA, a different algorithm from the RNEA inside the law;
        # |y| ~ 1e3 and the round trip is exact to ~1e-13 relative.
        assert_close(puma.forward_dynamics(q, qd, tau), y, atol=1e-9, what="B^-1(tau - n)")


def test_computed_torque_is_B_y_plus_n_of_the_reference(
    puma: Robot, puma_ref: ReferenceChain, rng: np.random.Generator
) -> None:
    # The NumPy reference (no Pinocchio): B from the link Jacobians, n from RNEA and friction.
    ct = ComputedTorque(puma, 100.0, 20.0)
    q, qd, q_d, qd_d, qdd_d = _state(puma, rng)
    y = qdd_d + 20.0 * (qd_d - qd) + 100.0 * (q_d - q)
    expected = puma_ref.B(q) @ y + puma_ref.nonlinear_effects(q, qd)  # friction included
    assert_close(ct(0.0, q, qd, q_d, qd_d, qdd_d), expected, atol=1e-8, what="B y + n")


def test_computed_torque_with_model_error(puma: Robot, rng: np.random.Generator) -> None:
    # Plant carries 5 kg the controller does not know: qdd - y = B_p^{-1}((B_m - B_p) y + n_m - n_p)
    plant = with_payload(puma, 5.0)
    ct = ComputedTorque(puma, 100.0, 20.0)
    q, qd, q_d, qd_d, qdd_d = _state(puma, rng)
    y = qdd_d + 20.0 * (qd_d - qd) + 100.0 * (q_d - q)
    qdd = plant.forward_dynamics(q, qd, ct(0.0, q, qd, q_d, qd_d, qdd_d))
    mismatch = (puma.B(q) - plant.B(q)) @ y + puma.n_(q, qd) - plant.n_(q, qd)
    assert_close(qdd - y, np.linalg.solve(plant.B(q), mismatch), atol=1e-9, what="qdd - y")
    assert np.abs(qdd - y).max() > 1e-2  # the payload matters


def test_computed_torque_closed_loop_is_the_linear_error_system(puma: Robot) -> None:
    # With a perfect model, semi-implicit Euler of the PUMA under computed torque is
    # semi-implicit Euler of e'' + Kd e' + Kp e = 0 for each joint. That plant holds its
    # friction at the start of the step, as the instantaneous law (no period) does; the
    # sampled law (a period set) holds the friction's mean over the step instead, for a plant
    # whose velocity moves within it (tests/test_computed_torque_convergence.py).
    Kp, Kd, dt = np.full(6, 400.0), np.full(6, 40.0), 1e-3
    ct = ComputedTorque(puma, Kp, Kd)
    q_d = np.array([0.3, -0.5, 0.4, 0.2, -0.3, 0.1])
    zero = np.zeros(6)
    q, qd = np.array([0.0, -0.3, 0.2, 0.0, 0.0, 0.0]), zero.copy()
    e, ed = q_d - q, zero.copy()
    for k in range(300):
        tau = ct(k * dt, q, qd, q_d, zero, zero)
        qd = qd + dt * puma.forward_dynamics(q, qd, tau)
        q = q + dt * qd
        ed = ed + dt * (-Kd * ed - Kp * e)
        e = e + dt * ed
    assert_close(q_d - q, e, atol=1e-9, what="closed-loop error vs the linear recursion")


def test_computed_torque_closed_loop_payload_error_degrades_tracking(puma: Robot) -> None:
    dt, zero = 1e-3, np.zeros(6)
    q_d = np.array([0.3, -0.5, 0.4, 0.2, -0.3, 0.1])

    def run(plant: Robot) -> float:
        ct = ComputedTorque(puma, 400.0, 40.0)
        ct.reset(dt)
        q, qd = q_d.copy(), zero.copy()
        for k in range(500):
            tau = ct(k * dt, q, qd, q_d, zero, zero)
            qd = qd + dt * plant.forward_dynamics(q, qd, tau)
            q = q + dt * qd
        return float(np.abs(q_d - q).max())

    assert run(puma) < 1e-12  # starts at equilibrium and stays there
    assert run(with_payload(puma, 5.0)) > 1e-3  # the unmodelled load sags: e = Kp^-1 B^-1 dg


# -- PD with gravity compensation -------------------------------------------------------------
def test_pd_gravity(puma: Robot, puma_ref: ReferenceChain, rng: np.random.Generator) -> None:
    Kp, Kd = rng.uniform(10, 100, 6), rng.uniform(1, 10, 6)
    ctrl = PDGravity(puma, Kp, Kd)
    for _ in range(10):
        q, qd, q_d, qd_d, qdd_d = _state(puma, rng)
        expected = Kp * (q_d - q) + Kd * (qd_d - qd) + puma_ref.g(q)
        assert_close(ctrl(0.0, q, qd, q_d, qd_d, qdd_d), expected, atol=1e-9, what="PD + g")


def test_pd_gravity_regulation_converges(puma: Robot) -> None:
    # Book sec. 8.5.1: u = g(q) + Kp q~ - Kd qd is globally asymptotically stable.
    dt, zero = 1e-3, np.zeros(6)
    ctrl = PDGravity(puma, 200.0, 30.0)
    ctrl.reset(dt)
    q_d = np.array([0.3, -0.5, 0.4, 0.2, -0.3, 0.1])
    q, qd = zero.copy(), zero.copy()
    for k in range(4000):
        qd = qd + dt * puma.forward_dynamics(q, qd, ctrl(k * dt, q, qd, q_d, zero, zero))
        q = q + dt * qd
    # Coulomb friction (up to 27 N m) can stop a joint short: |e| <= max(F_s+, F_s-) / Kp.
    assert np.all(np.abs(q_d - q) <= np.maximum(puma.F_s_pos, puma.F_s_neg) / 200.0 + 1e-6)


# -- PID ---------------------------------------------------------------------------------------
def _double_integrator(
    ctrl: Controller,
    *,
    m: float = 1.0,
    d: float = 0.0,
    q_ref: float = 1.0,
    T: float = 4.0,
    dt: float = 1e-3,
    reset_dt: float | None = 1e-3,
) -> np.ndarray:
    """m qdd = tau + d under ``ctrl`` at a step of q_d; returns q(t_k), semi-implicit Euler."""
    ctrl.reset(reset_dt)
    q, qd, zero, ref = np.zeros(1), np.zeros(1), np.zeros(1), np.full(1, q_ref)
    out = np.empty(round(T / dt) + 1)
    for k in range(out.size):
        tau = ctrl(k * dt, q, qd, ref, zero, zero)
        qd = qd + dt * (tau + d) / m
        q = q + dt * qd
        out[k] = q[0]
    return out


W = 10.0
"""The PID gains put the three closed-loop poles of the double integrator at s = -W."""


def test_pid_outputs_the_law() -> None:
    ctrl = PID([1.0, 2.0], [0.5, 0.0], [3.0, 4.0], dt=0.01)
    q, qd = np.array([0.1, 0.2]), np.array([0.3, -0.1])
    q_d, qd_d = np.array([1.0, -1.0]), np.array([0.0, 0.5])
    zero = np.zeros(2)
    e, ed = q_d - q, qd_d - qd
    for k in range(4):  # forward Euler: the integral at call k holds k dt Ki e
        tau = ctrl(k * 0.01, q, qd, q_d, qd_d, zero)
        expected = [1.0, 2.0] * e + [3.0, 4.0] * ed + k * 0.01 * np.array([0.5, 0.0]) * e
        assert_close(tau, expected, atol=1e-15, what=f"PID call {k}")
    ctrl.reset()
    assert_close(ctrl(0.0, q, qd, q_d, qd_d, zero), [1.0, 2.0] * e + [3.0, 4.0] * ed, 1e-15)


def test_pid_integral_removes_the_steady_state_error() -> None:
    Kp, Ki, Kd = 3 * W**2, W**3, 3 * W
    q = _double_integrator(PID(Kp, Ki, Kd, n=1), d=5.0)
    assert abs(q[-1] - 1.0) < 1e-9  # triple pole at -10: e ~ (10 t)^2 e^{-10 t} at t = 4 s
    q_pd = _double_integrator(PID(Kp, 0.0, Kd, n=1), d=5.0)
    assert_close(q_pd[-1] - 1.0, 5.0 / Kp, atol=1e-9, what="PD steady state d / Kp")


def test_pid_dt_from_the_call_times_equals_the_fixed_period() -> None:
    fixed = _double_integrator(PID(3 * W**2, W**3, 3 * W, tau_max=50.0, n=1))
    timed = _double_integrator(PID(3 * W**2, W**3, 3 * W, tau_max=50.0, n=1), reset_dt=None)
    assert_close(timed, fixed, atol=1e-9, what="dt from t - t_prev")


def _overshoot_and_settling(q: np.ndarray, dt: float = 1e-3) -> tuple[float, float]:
    outside = np.flatnonzero(np.abs(q - 1.0) > 0.02)
    settling = (outside[-1] + 1) * dt if outside.size else 0.0
    return float(q.max() - 1.0), settling


@pytest.mark.parametrize("anti_windup", ["clamp", "back_calculation"])
def test_pid_anti_windup_limits_the_overshoot(anti_windup: str) -> None:
    gains = (3 * W**2, W**3, 3 * W)
    windup = _double_integrator(PID(*gains, tau_max=50.0, anti_windup="none", n=1))
    limited = _double_integrator(PID(*gains, tau_max=50.0, anti_windup=anti_windup, n=1))
    os_windup, ts_windup = _overshoot_and_settling(windup)
    os_limited, ts_limited = _overshoot_and_settling(limited)
    assert os_limited < 0.5 * os_windup, (os_limited, os_windup)
    assert ts_limited < ts_windup, (ts_limited, ts_windup)
    assert abs(limited[-1] - 1.0) < 1e-6


def test_pid_anti_windup_rates() -> None:
    zero, e = np.zeros(2), np.ones(2)
    # u = 100 e saturates at 1: clamp stops the integral while e pushes u further out ...
    clamp = PID(100.0, 10.0, 0.0, tau_max=1.0, anti_windup="clamp", n=2, dt=0.1)
    for k in range(3):
        clamp(0.1 * k, zero, zero, e, zero, zero)
    assert clamp.integral.tolist() == [0.0, 0.0]
    # ... and integrates again once the output leaves saturation (u = 0.5).
    clamp(0.3, zero, zero, 0.005 * e, zero, zero)
    clamp(0.4, zero, zero, 0.005 * e, zero, zero)
    assert_close(clamp.integral, 0.1 * 10.0 * 0.005 * e, atol=1e-15, what="clamp resumes")
    # Back-calculation: rate = Ki e + Kb (sat(u) - u) = 10 + 2 (1 - 100); Ki = 0: no integral.
    back = PID(100.0, [10.0, 0.0], 0.0, tau_max=1.0, anti_windup="back_calculation", Kb=2.0)
    back.reset(0.1)
    back(0.0, zero, zero, e, zero, zero)
    back(0.1, zero, zero, e, zero, zero)
    assert_close(back.integral, [0.1 * (10.0 + 2.0 * (1.0 - 100.0)), 0.0], 1e-13, what="u_I")
    none = PID(100.0, 10.0, 0.0, tau_max=1.0, anti_windup="none", n=2, dt=0.1)
    for k in range(3):
        none(0.1 * k, zero, zero, e, zero, zero)
    assert_close(none.integral, 2 * 0.1 * 10.0 * e, atol=1e-15, what="wind-up")


def test_pid_saturates_per_joint() -> None:
    ctrl = PID(100.0, 0.0, 0.0, tau_max=[1.0, 2.0, 3.0])
    zero = np.zeros(3)
    tau = ctrl(0.0, zero, zero, np.array([1.0, -1.0, 0.01]), zero, zero)
    assert tau.tolist() == [1.0, -2.0, 1.0]


def test_pid_feedforward_gravity(puma: Robot, rng: np.random.Generator) -> None:
    q, qd, q_d, qd_d, qdd_d = _state(puma, rng)
    pid = PID(50.0, 0.0, 5.0, feedforward=gravity_feedforward(puma), n=6)
    expected = 50.0 * (q_d - q) + 5.0 * (qd_d - qd) + puma.g(q)
    assert_close(pid(0.0, q, qd, q_d, qd_d, qdd_d), expected, atol=1e-12, what="PID + g(q)")
    desired = PID(0.0, 0.0, 0.0, feedforward=gravity_feedforward(puma, desired=True), n=6)
    assert_close(desired(0.0, q, qd, q_d, qd_d, qdd_d), puma.g(q_d), atol=1e-12)
    ff = PID(0.0, 0.0, 0.0, feedforward=inverse_dynamics_feedforward(puma), n=6)
    tau = ff(0.0, q, qd, q_d, qd_d, qdd_d)
    assert_close(puma.forward_dynamics(q_d, qd_d, tau), qdd_d, atol=1e-9, what="ID feed-forward")


# -- encoder and velocity estimation -------------------------------------------------------------
def test_encoder_error_bounded_and_exact_on_grid(rng: np.random.Generator) -> None:
    enc = Encoder(32_000)
    res = enc.resolution
    assert res == 2 * math.pi / 32_000
    q = rng.uniform(-math.pi, math.pi, 100_000)
    assert np.abs(enc.measure(q) - q).max() <= res / 2 * (1 + 1e-9)
    grid = rng.integers(-16_000, 16_000, 1000) * res
    assert np.array_equal(enc.measure(grid), grid)
    assert np.array_equal(enc.counts(grid[:5]), np.rint(grid[:5] / res).astype(np.int64))


def test_encoder_ten_times_more_counts_ten_times_smaller_error(rng: np.random.Generator) -> None:
    q = rng.uniform(-math.pi, math.pi, 100_000)
    coarse = np.abs(Encoder(32_000).measure(q) - q).max()
    fine = np.abs(Encoder(320_000).measure(q) - q).max()
    # With 1e5 samples the maximum is within 0.1 % of Δq/2 for both.
    assert 9.9 < coarse / fine < 10.1


def test_encoder_on_the_motor_side() -> None:
    enc = Encoder(32_000, gear_ratio=100.0)
    assert enc.resolution == pytest.approx(2 * math.pi / 3.2e6, rel=1e-15)
    per_joint = Encoder([32_000, 320_000], gear_ratio=[1.0, 10.0])
    assert_close(per_joint.resolution, 2 * math.pi / np.array([32_000, 3_200_000]), 1e-18)


def test_encoder_noise_statistics(rng: np.random.Generator) -> None:
    std, N = 1e-3, 100_000
    enc = Encoder(320_000, noise_std=std, seed=7)
    q = rng.uniform(-1, 1, N)
    first = enc.measure(q)
    err = first - q
    # quantisation adds Δq^2 / 12 = (2e-5)^2/12 to the variance: 3e-5 % of std^2
    assert abs(err.mean()) < 5 * std / math.sqrt(N)
    assert abs(err.std() / std - 1.0) < 0.05
    again = Encoder(320_000, noise_std=std, seed=7).measure(q)
    assert np.array_equal(again, first)  # same seed, same draws
    assert not np.array_equal(again, Encoder(320_000, noise_std=std, seed=8).measure(q))
    res = enc.resolution
    assert np.array_equal(np.rint(again / res) * res, again)  # whole counts


def test_velocity_estimator_on_a_ramp() -> None:
    dt, v = 1e-3, 0.7
    enc = Encoder(32_000)
    res = enc.resolution
    est = VelocityEstimator()
    est.reset(dt)
    t = np.arange(2000) * dt
    q_m = np.array([enc.measure(np.array([0.2 + v * tk])) for tk in t])
    qd = np.array([est(x) for x in q_m])[:, 0]
    assert qd[0] == 0.0
    assert np.abs(qd[1:] - v).max() <= res / dt * (1 + 1e-9)
    # The estimates integrate to the measured displacement exactly (telescoping sum).
    assert_close(qd.sum() * dt, q_m[-1, 0] - q_m[0, 0], atol=1e-12, what="sum qd dt")
    # Without quantisation the difference of a ramp is exact.
    est.reset()
    exact = [est(np.array([0.2 + v * tk]))[0] for tk in t[:50]]
    assert_close(exact[1:], v, atol=1e-11, what="ramp speed")


def test_velocity_estimator_filter_is_the_first_order_response() -> None:
    dt, v, fc = 1e-3, 2.0, 20.0
    est = VelocityEstimator(dt, cutoff_hz=fc)
    k = np.arange(200)
    qd = np.array([est(np.array([v * kk * dt]))[0] for kk in k])
    # A velocity step at t = 0 through 1 / (1 + s / (2 pi fc)): v (1 - exp(-2 pi fc t)).
    assert_close(qd, v * (1 - np.exp(-2 * math.pi * fc * k * dt)), atol=1e-12, what="step")
    # On a quantised ramp the filter keeps the bound, once its transient is over.
    enc, est = Encoder(32_000), VelocityEstimator(dt, cutoff_hz=fc)
    qd = np.array([est(enc.measure(np.array([v * kk * dt]))) for kk in range(1000)])[:, 0]
    a = math.exp(-2 * math.pi * fc * dt)
    bound = enc.resolution / dt + v * a ** np.arange(1000)
    assert np.all(np.abs(qd[1:] - v) <= bound[1:] * (1 + 1e-9))


def test_velocity_estimator_needs_a_period() -> None:
    with pytest.raises(InputError, match="dt"):
        VelocityEstimator()(np.zeros(2))


# -- actuator ------------------------------------------------------------------------------------
def test_actuator_saturation_exact(rng: np.random.Generator) -> None:
    act = Actuator(tau_max=[10.0, 5.0])
    tau = rng.uniform(-20, 20, (1000, 2))
    out = np.array([act.apply(x) for x in tau])
    assert np.array_equal(out, np.clip(tau, [-10.0, -5.0], [10.0, 5.0]))
    x = np.array([3.0, -4.0])
    assert act.apply(x) is not x


@pytest.mark.parametrize("bits", [1, 4, 12])
def test_actuator_dac_levels_and_error(bits: int) -> None:
    fs = 7.5
    act = Actuator(tau_max=fs, dac_bits=bits)
    lsb = 2 * fs / 2**bits
    assert act.lsb == lsb
    sweep = np.linspace(-1.2 * fs, 1.2 * fs, 40 * 2**bits + 1)
    out = act.apply(sweep)
    assert np.unique(out).size == 2**bits
    assert_close(np.unique(out), act.levels, atol=0.0, what="levels")
    inside = (sweep >= -fs) & (sweep <= fs - lsb / 2)
    assert np.abs(out[inside] - sweep[inside]).max() <= lsb / 2 * (1 + 1e-12)
    assert np.abs(out[np.abs(sweep) <= fs] - sweep[np.abs(sweep) <= fs]).max() <= lsb * (1 + 1e-12)
    assert act.apply(np.zeros(3)).tolist() == [0.0, 0.0, 0.0]


def test_actuator_full_scale_and_pass_through() -> None:
    act = Actuator(tau_max=[10.0, 20.0], dac_bits=12, full_scale=40.0)
    assert_close(act.lsb, [80.0 / 4096, 80.0 / 4096], atol=0.0)
    assert act.apply(np.array([100.0, -100.0])).tolist() == [
        round(10.0 / (80 / 4096)) * 80 / 4096,
        -round(20.0 / (80 / 4096)) * 80 / 4096,
    ]
    dac_only = Actuator(dac_bits=14, full_scale=2.0)
    assert dac_only.apply(np.array([5.0]))[0] == 2.0 - 4.0 / 2**14
    x = np.array([1.0, -2.0])
    assert np.array_equal(Actuator().apply(x), x)


# -- payload -------------------------------------------------------------------------------------
def test_with_payload_zero_mass_is_the_original(puma: Robot, rng: np.random.Generator) -> None:
    same = with_payload(puma, 0.0)
    for _ in range(5):
        q, qd, _, _, qdd = _state(puma, rng)
        # the inertia sum recomputes the centre of mass: equal to rounding
        assert_close(same.B(q), puma.B(q), atol=1e-13, what="B")
        assert_close(same.g(q), puma.g(q), atol=1e-12, what="g")
        assert_close(same.inverse_dynamics(q, qd, qdd), puma.inverse_dynamics(q, qd, qdd), 1e-11)
    assert same.ee == puma.ee
    assert np.array_equal(same.F_s, puma.F_s)
    assert np.array_equal(same.armature, puma.armature)


@pytest.mark.parametrize("com", [None, [0.05, -0.02, 0.1]])
def test_with_payload_adds_a_point_mass(puma: Robot, rng: np.random.Generator, com: list) -> None:
    m = 3.0
    loaded = with_payload(puma, m, com)
    c = np.zeros(3) if com is None else np.array(com)
    for _ in range(5):
        q = puma.random_q(seed=rng)
        J = puma.J(q)
        R_e = puma.fk(q)[:3, :3]
        # J_P of the point p_e + R_e c: J_P - S(R_e c) J_O (book eq. 3.56 for a point)
        r = R_e @ c
        S = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        J_P = J[:3] - S @ J[3:]
        assert_close(loaded.g(q) - puma.g(q), J_P.T @ (-m * puma.gravity), atol=1e-10, what="dg")
        assert_close(loaded.B(q) - puma.B(q), m * J_P.T @ J_P, atol=1e-10, what="dB")


# -- parameter checks ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("build", "name"),
    [
        (lambda r: PID(-1.0, 0.0, 0.0, n=2), "Kp"),
        (lambda r: PID(1.0, -0.1, 0.0, n=2), "Ki"),
        (lambda r: PID(1.0, 0.0, [1.0, -1.0]), "Kd"),
        (lambda r: PID(1.0, 0.0, 0.0), "n"),
        (lambda r: PID([1.0, 2.0], 0.0, [1.0, 2.0, 3.0]), "same length"),
        (lambda r: PID([1.0, 2.0], 0.0, 0.0, n=3), "n = 3"),
        (lambda r: PID(1.0, 1.0, 0.0, tau_max=0.0, n=1), "tau_max"),
        (lambda r: PID(1.0, 1.0, 0.0, anti_windup="freeze", n=1), "anti_windup"),
        (lambda r: PID(1.0, 1.0, 0.0, Kb=math.nan, n=1), "Kb"),
        (lambda r: PID(1.0, 1.0, 0.0, feedforward=3.0, n=1), "feedforward"),  # type: ignore[arg-type]
        (lambda r: PID(1.0, 1.0, 0.0, n=1, dt=0.0), "dt"),
        (lambda r: PDGravity(r, [1.0] * 5, 1.0), "Kp"),
        (lambda r: PDGravity(r, 1.0, -2.0), "Kd"),
        (lambda r: PDGravity("puma560", 1.0, 1.0), "robot"),  # type: ignore[arg-type]
        (lambda r: ComputedTorque(r, "fast", 1.0), "Kp"),
        (lambda r: ComputedTorque(r, 1.0, [[1.0]]), "Kd"),
        (lambda r: Encoder(0), "counts_per_rev"),
        (lambda r: Encoder(1000.5), "counts_per_rev"),
        (lambda r: Encoder(1000, noise_std=-1e-3), "noise_std"),
        (lambda r: Encoder(1000, gear_ratio=0.0), "gear_ratio"),
        (lambda r: Encoder([1000, 2000], gear_ratio=[1.0, 2.0, 3.0]), "same length"),
        (lambda r: VelocityEstimator(-1e-3), "dt"),
        (lambda r: VelocityEstimator(1e-3, cutoff_hz=0.0), "cutoff_hz"),
        (lambda r: Actuator(tau_max=-1.0), "tau_max"),
        (lambda r: Actuator(tau_max=1.0, dac_bits=0), "dac_bits"),
        (lambda r: Actuator(tau_max=1.0, dac_bits=12.0), "dac_bits"),  # type: ignore[arg-type]
        (lambda r: Actuator(dac_bits=12), "full_scale"),
        (lambda r: Actuator(tau_max=1.0, full_scale=2.0), "full_scale"),
        (lambda r: Actuator(tau_max=1.0, dac_bits=8, full_scale=0.0), "full_scale"),
        (lambda r: with_payload(r, -1.0), "mass"),
        (lambda r: with_payload(r, 1.0, [0.0, 0.0]), "com"),
    ],
)
def test_bad_parameters_raise_input_error(puma: Robot, build, name: str) -> None:
    with pytest.raises(InputError, match=name):
        build(puma)


def test_reset_rejects_a_bad_period(puma: Robot) -> None:
    with pytest.raises(InputError, match="dt"):
        ComputedTorque(puma, 1.0, 1.0).reset(-1.0)


def test_with_payload_unknown_frame(puma: Robot) -> None:
    with pytest.raises(NotFoundError, match="frame"):
        with_payload(puma, 1.0, frame="nowhere")
