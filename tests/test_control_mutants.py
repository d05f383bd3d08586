"""Control paths no other test runs, each against the documented law written out by hand
(issue 10, mutation testing)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.control import PID, Encoder, TabulatedFeedforward, VelocityEstimator, with_payload
from pinmodel.errors import InputError
from pinmodel.robot import Robot

Z = np.zeros(1)


def _run(pid: PID, q: float, calls: int, ff: float = 0.0) -> tuple[list[float], list[float]]:
    """Taus and integrals of ``calls`` calls at a fixed error e = 0 - q."""
    taus, integrals = [], []
    for k in range(calls):
        tau = pid(0.1 * k, np.array([q]), Z, Z, Z, Z)
        taus.append(float(tau[0]))
        integrals.append(float(pid.integral[0]))
    return taus, integrals


# -- the negative side of the saturation -------------------------------------------------------
def test_negative_saturation_clamp_stops_the_integral():
    """u < -tau_max with e < 0 (pushing further): tau = -tau_max and the integral holds."""
    pid = PID(10.0, 5.0, 0.0, tau_max=2.0, anti_windup="clamp", n=1, dt=0.1)
    taus, integrals = _run(pid, q=1.0, calls=6)  # e = -1, u = -10 + u_I
    assert taus == [-2.0] * 6
    assert integrals == [0.0] * 6


def test_negative_saturation_clamp_integrates_when_the_error_pulls_back():
    """u < -tau_max from the feed-forward, e > 0: the error drives u out, so it integrates."""
    pid = PID(
        10.0,
        5.0,
        0.0,
        tau_max=2.0,
        anti_windup="clamp",
        feedforward=lambda *a: np.array([-10.0]),
        n=1,
        dt=0.1,
    )
    taus, integrals = _run(pid, q=-0.1, calls=5)  # e = 0.1, u = 1 - 10 + u_I
    assert taus == [-2.0] * 5
    # u_I,k = k h K_I e = 0.05 k (the rate of call k - 1 is added at call k)
    assert_close(integrals, 0.05 * np.arange(5), 1e-15, what="u_I")


def test_negative_saturation_without_anti_windup_winds_up():
    pid = PID(10.0, 5.0, 0.0, tau_max=2.0, anti_windup="none", n=1, dt=0.1)
    taus, integrals = _run(pid, q=1.0, calls=4)
    assert taus == [-2.0] * 4
    assert_close(integrals, -0.5 * np.arange(4), 1e-15, what="u_I winds up at K_I e h")


def test_negative_saturation_back_calculation():
    """r = K_I e + K_b (sat(u) - u), u_I,k = u_I,k-1 + h r_k-1, with sat(u) = -tau_max."""
    Kp, Ki, Kb, tau_max, h, e = 10.0, 5.0, 2.0, 2.0, 0.1, -1.0
    pid = PID(Kp, Ki, 0.0, tau_max=tau_max, anti_windup="back_calculation", Kb=Kb, n=1, dt=h)
    taus, integrals = _run(pid, q=-e, calls=6)
    u_I, rate, expected_tau, expected_int = 0.0, 0.0, [], []
    for _ in range(6):
        u_I += h * rate
        u = Kp * e + u_I
        sat = max(min(u, tau_max), -tau_max)
        expected_tau.append(sat)
        expected_int.append(u_I)
        rate = Ki * e + (Kb * (sat - u) if sat != u else 0.0)
    # by hand: u_I = 0, 1.1, 1.98, ... (rate 11, 8.8, ... = -5 + 2 (8 - u_I))
    assert_close(expected_int[:3], [0.0, 1.1, 1.98], 1e-12, what="hand recurrence")
    assert_close(taus, expected_tau, 1e-12, what="tau")
    assert_close(integrals, expected_int, 1e-12, what="u_I")
    assert taus == [-2.0] * 6


def test_back_calculation_default_Kb_is_sqrt_Ki_over_Kd():
    """Default K_b = 1/T_t, T_t = sqrt(K_D / K_I); K_I / K_P without derivative action."""
    pid = PID([10.0, 10.0, 10.0], [4.0, 4.0, 0.0], [1.0, 0.0, 1.0], tau_max=1.0)
    assert_close(pid.Kb, [2.0, 0.4, 0.0], 1e-15, what="Kb")


# -- the velocity estimator returns fresh arrays -----------------------------------------------
@pytest.mark.parametrize("cutoff_hz", [None, 5.0])
def test_velocity_estimator_outputs_are_fresh(cutoff_hz):
    dt = 0.01
    est = VelocityEstimator(dt, cutoff_hz)
    a = 0.0 if cutoff_hz is None else math.exp(-2 * math.pi * cutoff_hz * dt)
    samples = [np.array([0.0, 1.0]), np.array([0.02, 0.97]), np.array([0.05, 0.95])]
    outputs = []
    qd_expected = np.zeros(2)
    for k, q_m in enumerate(samples):
        given = q_m.copy()
        out = est(q_m)
        assert out is not q_m
        assert all(out is not o for o in outputs)
        if k > 0:
            v = (samples[k] - samples[k - 1]) / dt
            qd_expected = a * qd_expected + (1 - a) * v
        assert_close(out, qd_expected, 1e-12, what=f"qd_{k}")
        outputs.append(out)
        out += 100.0  # the caller scribbles on the estimate ...
        q_m += 100.0  # ... and on its measurement buffer
        samples[k] = given  # (keep the true sample for the expected value)
    assert_close(outputs[2] - 100.0, qd_expected, 1e-12, what="last estimate")


# -- tabulated feed-forward: linear interpolation, held outside --------------------------------
def test_tabulated_feedforward_interpolates_and_holds():
    ff = TabulatedFeedforward([0.0, 1.0, 3.0], [[0.0, 10.0], [2.0, 20.0], [6.0, 0.0]])
    assert ff.n == 2
    cases = {
        -1.0: [0.0, 10.0],  # held at the first sample
        0.0: [0.0, 10.0],
        0.25: [0.5, 12.5],  # 0.25 of the way to (2, 20)
        1.0: [2.0, 20.0],
        2.5: [5.0, 5.0],  # 0.75 of the way from (2, 20) to (6, 0)
        3.0: [6.0, 0.0],
        9.0: [6.0, 0.0],  # held at the last
    }
    for t, expected in cases.items():
        out = ff(t, Z, Z, Z, Z, Z)
        assert_close(out, expected, 1e-12, what=f"tau_ff({t})")
        out += 100.0  # a caller writing into the result does not change the table
    assert_close(ff(0.0, Z, Z, Z, Z, Z), [0.0, 10.0], 0.0, what="table unchanged (first)")
    assert_close(ff(5.0, Z, Z, Z, Z, Z), [6.0, 0.0], 0.0, what="table unchanged (last)")
    assert repr(ff) == "TabulatedFeedforward(3 samples, n=2)"


@pytest.mark.parametrize(
    ("t", "tau", "match"),
    [
        ([0.0], [[1.0]], r"t must be 2 or more finite times \[s\]; got shape \(1,\)"),
        ([[0.0, 1.0]], [[1.0], [2.0]], r"got shape \(1, 2\)"),
        ([0.0, np.nan], [[1.0], [2.0]], "finite times"),
        ([0.0, 0.0], [[1.0], [2.0]], "t must be increasing"),
        ([0.0, 1.0], [1.0, 2.0], r"tau must be finite, shape \(2, n\) to match t; got \(2,\)"),
        ([0.0, 1.0], [[1.0]], r"got \(1, 1\)"),
        ([0.0, 1.0], [[1.0], [np.inf]], "tau must be finite"),
    ],
)
def test_tabulated_feedforward_refusals(t, tau, match):
    with pytest.raises(InputError, match=match):
        TabulatedFeedforward(t, tau)


# -- a payload: B grows by m J_P^T J_P of the point (book eq. 7.32 for a point mass) ----------
def _rr_horizontal() -> Robot:
    inertial = (
        '<inertial><origin xyz="{x} 0 0"/><mass value="{m}"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    )
    text = f"""<robot name="rr">
  <link name="base"/>
  <link name="l1">{inertial.format(x=0.3, m=2.0)}</link>
  <link name="l2">{inertial.format(x=0.2, m=1.0)}</link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.6 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j3" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.4 0 0"/></joint>
</robot>"""
    return Robot.from_urdf_string(text, ee="tool")


@pytest.mark.parametrize(
    ("com", "frame", "lever"), [(None, None, 0.4), ([0.1, 0.0, 0.0], None, 0.5), (None, "l2", 0.0)]
)
def test_payload_adds_the_point_mass_inertia(com, frame, lever):
    robot = _rr_horizontal()
    m = 1.5
    heavy = with_payload(robot, m, com, frame=frame)
    assert heavy.ee == "tool"
    for q in (np.array([0.3, 0.5]), np.array([-1.0, 2.0])):
        s1, c1 = math.sin(q[0]), math.cos(q[0])
        s12, c12 = math.sin(q.sum()), math.cos(q.sum())
        # the point at 0.6 (c1, s1) + lever (c12, s12): its position Jacobian
        J_P = np.array(
            [[-0.6 * s1 - lever * s12, -lever * s12], [0.6 * c1 + lever * c12, lever * c12]]
        )
        assert_close(heavy.B(q) - robot.B(q), m * J_P.T @ J_P, 1e-12, what="B_payload - B")
    assert_close(robot.B(np.zeros(2)), _rr_horizontal().B(np.zeros(2)), 0.0, what="not modified")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mass": "heavy"}, "mass must be a number of kilograms; got 'heavy'"),
        ({"mass": -1.0}, r"mass must be finite and >= 0 \[kg\]; got -1.0"),
        ({"mass": math.nan}, "mass must be finite"),
        ({"mass": 1.0, "com": "x"}, r"com must be 3 (finite )?numbers \[m\]"),
        ({"mass": 1.0, "com": [1.0, 2.0]}, r"com must be 3 finite numbers \[m\]; got \[1.0, 2.0\]"),
        ({"mass": 1.0, "com": [1.0, 2.0, math.inf]}, "com must be 3 finite numbers"),
        ({"mass": 1.0, "frame": "base"}, "frame 'base' is fixed to the base: no payload"),
    ],
)
def test_payload_refusals(kwargs, match):
    with pytest.raises(InputError, match=match):
        with_payload(_rr_horizontal(), **kwargs)
    with pytest.raises(InputError, match="robot must be a pinmodel Robot or Delta; got int"):
        with_payload(3, 1.0)


# -- encoder noise: q_m = round((q + w) / dq) dq with w ~ N(0, std^2) from the seed ----------------
def test_encoder_noise_is_added_before_the_count():
    q = np.array([0.1, -0.25, 1.3])
    std, cpr, seed = 0.01, 4096, 7
    dq = 2 * math.pi / cpr
    w = np.random.default_rng(seed).normal(0.0, std, 3)
    counts = Encoder(cpr, noise_std=std, seed=seed).counts(q)
    assert counts.dtype == np.int64
    assert_close(counts, np.rint((q + w) / dq), 0.0, what="counts")
    measured = Encoder(cpr, noise_std=std, seed=seed).measure(q)
    assert_close(measured, np.rint((q + w) / dq) * dq, 1e-15, what="q_m")
    assert Encoder(1).resolution == 2 * math.pi  # one count per revolution is an encoder too


def test_payload_keeps_ee_gravity_and_names_itself():
    base = _rr_horizontal()
    robot = Robot(base.model, ee="l2", gravity=[0.0, -9.81, 0.0], source="my arm")
    heavy = with_payload(robot, 2.0, frame="tool")
    assert heavy.ee == "l2"
    assert_close(heavy.gravity, [0.0, -9.81, 0.0], 0.0, what="gravity kept")
    assert heavy.source == "my arm with a 2 kg payload at tool"
    assert with_payload(robot, 2.0).source == "my arm with a 2 kg payload at l2"
