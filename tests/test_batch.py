"""Batched simulation (pinmodel.batch): every run of a batch against the sequential simulator.

The reference is always an independent computation: :func:`pinmodel.simulate.simulate` of the
same parameters, run by run, each run with its own freshly built parts (a new Encoder with the
same seed, a new VelocityEstimator, a new controller), and :func:`run_figures` of that
sequential result for the figures. A shared trajectory gives bitwise-equal runs (compared to
1e-12); per-run trajectories are sampled by their vectorised ``sample`` (~1e-14 from the scalar
call), compared to 1e-9.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from pinmodel import control
from pinmodel.batch import BatchResult, simulate_batch
from pinmodel.control import (
    PID,
    Actuator,
    ComputedTorque,
    Encoder,
    PDGravity,
    TabulatedFeedforward,
    VelocityEstimator,
)
from pinmodel.errors import InputError
from pinmodel.robot import Robot
from pinmodel.simulate import SimulationResult, run_figures, simulate
from pinmodel.trajectory import Quintic

SERIES = ("q", "qd", "qdd", "tau", "tau_cmd", "q_ref", "qd_ref", "qdd_ref")
META = (
    "robot", "n", "dt", "control_dt", "integrator", "duration", "controller", "encoder",
    "actuator", "limits", "limit_events", "stopped", "stop_reason", "joint_names",
)  # fmt: skip
DT = 1e-3
DURATION = 0.3  # 301 samples: more than one block (256) of encoder noise and references
Q0 = np.array([0.0, 0.4, -0.3, 0.0, 0.3, 0.0])
Q1 = Q0 + np.array([0.4, 0.3, -0.3, 0.2, 0.2, 0.3])


# -- fixtures and helpers --------------------------------------------------------------------
@pytest.fixture(scope="module")
def puma() -> Robot:
    return Robot.load("puma560")


@pytest.fixture(scope="module")
def ref() -> Quintic:
    return Quintic(Q0, Q1, DURATION)


@pytest.fixture(scope="module")
def gains(puma: Robot) -> control.Gains:
    return control.default_gains(puma, Q0, "pid", DT)


def _assert_same_run(run: SimulationResult, seq: SimulationResult, atol: float = 1e-12) -> None:
    """Run i of a batch equals its sequential run: every series and the meta."""
    assert run.t.shape == seq.t.shape, (run.t.shape, seq.t.shape)
    assert_array_equal(run.t, seq.t)
    for name in SERIES:
        assert_allclose(getattr(run, name), getattr(seq, name), rtol=0, atol=atol, err_msg=name)
    for key in META:
        assert run.meta[key] == seq.meta[key], (key, run.meta[key], seq.meta[key])


def _assert_same_figures(
    result: BatchResult, i: int, seq: SimulationResult, tau_max: Any = None
) -> None:
    """The figures of run i equal run_figures of the sequential run (to 1e-12 relative: the
    batch sums its squares in time order, NumPy's sum pairwise)."""
    expected = run_figures(seq, tau_max)
    for key, value in expected.items():
        assert_allclose(
            result.figures[key][i], value, rtol=1e-12, atol=1e-300, err_msg=f"run {i}: {key}"
        )


def _compare(
    result: BatchResult,
    sequential: list[SimulationResult],
    tau_max: list[Any] | None = None,
    atol: float = 1e-12,
) -> None:
    assert len(result) == len(sequential)
    for i, seq in enumerate(sequential):
        _assert_same_run(result[i], seq, atol)
        _assert_same_figures(result, i, seq, None if tau_max is None else tau_max[i])
        assert int(result.length[i]) == seq.t.shape[0]


def _sequential(
    plant: Any, parts: Callable[[int], dict[str, Any]], R: int, **common: Any
) -> list[SimulationResult]:
    """simulate() of each run with freshly built parts (parts(i) is called anew)."""
    runs = []
    for i in range(R):
        p = plant[i] if isinstance(plant, list) else plant
        runs.append(simulate(p, **common, **parts(i)))
    return runs


def _batch(
    plant: Any, parts: Callable[[int], dict[str, Any]], R: int, **common: Any
) -> BatchResult:
    """simulate_batch() with every part given per run (a list of R freshly built objects)."""
    built = [parts(i) for i in range(R)]
    keys = {k for b in built for k in b}
    per_run = {k: [b.get(k) for b in built] for k in keys}
    for state in ("q0", "qd0"):
        if state in per_run:
            per_run[state] = np.array(per_run[state], dtype=float)
    return simulate_batch(plant, **common, **per_run)


# -- 1. PUMA 560: every part per run -----------------------------------------------------------
def test_puma_every_part_per_run_equals_sequential(puma, ref, gains):
    """R = 6 runs, per-run PID gains, noisy encoders (seeds and counts), estimators (filtered,
    unfiltered, none: backward difference) and actuators (saturation + 12/14-bit DAC, one
    ideal): each run is the sequential run, and its figures run_figures of it."""
    R = 6
    scale = [0.5, 0.8, 1.0, 1.2, 1.5, 2.0]
    counts = [32_000, 320_000, 32_000, 100_000, 320_000, 64_000]
    cutoffs = [100.0, None, 50.0, "none", 200.0, None]
    tau_max = [
        np.array([200.0, 200.0, 60.0, 10.0, 10.0, 10.0]),
        np.array([120.0, 120.0, 20.0, 4.0, 4.0, 4.0]),  # saturates
        None,
        np.array([250.0, 250.0, 80.0, 12.0, 12.0, 12.0]),
        np.array([100.0, 100.0, 15.0, 3.0, 3.0, 3.0]),  # saturates
        np.array([300.0, 300.0, 90.0, 15.0, 15.0, 15.0]),
    ]
    bits = [12, 14, None, 12, 14, 12]

    def parts(i: int) -> dict[str, Any]:
        est = cutoffs[i]
        return {
            "controller": PID(gains.Kp * scale[i], gains.Ki * scale[i], gains.Kd * scale[i]),
            "encoder": Encoder(counts[i], noise_std=2e-5 * (i + 1), seed=100 + i),
            "velocity_estimator": None if est == "none" else VelocityEstimator(cutoff_hz=est),
            "actuator": None if tau_max[i] is None else Actuator(tau_max[i], dac_bits=bits[i]),
        }

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    result = _batch(puma, parts, R, **common)
    sequential = _sequential(puma, parts, R, **common)
    _compare(result, sequential, tau_max)
    for i, seq in enumerate(sequential):  # in fact bitwise
        assert_array_equal(result[i].q, seq.q)
        assert_array_equal(result[i].tau, seq.tau)
    sat = result.figures["saturation_time"]
    assert sat[1] > 0.0, sat
    assert sat[4] > 0.0, sat
    assert sat[2] == 0.0, sat
    assert result.stable.all()
    assert_array_equal(result.length, np.full(R, 301))
    assert [m["batch"] for m in result.meta] == [{"run": i, "runs": R} for i in range(R)]


# -- 2. mixed sensors and anti-windup modes ---------------------------------------------------
def test_mixed_sensors_and_anti_windup_equal_sequential(puma, ref, gains):
    """Exact velocity (no encoder), backward difference (encoder, no estimator), estimator;
    anti-windup clamp / back_calculation / none with a small tau_max: the PID saturates, and
    the saturation time is the sequential run's."""
    R = 7
    modes = ["clamp", "back_calculation", "none", "clamp", "back_calculation", "none", "clamp"]
    small = np.array([40.0, 40.0, 8.0, 2.0, 2.0, 2.0])
    pid_tau = [small, small, small, small, small * 1.5, small, None]

    def parts(i: int) -> dict[str, Any]:
        encoder = None if i in (0, 1) else Encoder(32_000 * (i + 1), noise_std=1e-5, seed=i)
        estimator = VelocityEstimator(cutoff_hz=80.0 + 10 * i) if i >= 4 else None
        return {
            "controller": PID(
                gains.Kp, gains.Ki, gains.Kd, tau_max=pid_tau[i], anti_windup=modes[i]
            ),
            "encoder": encoder,
            "velocity_estimator": estimator,
        }

    # moving at t = 0: the first sample's velocity is zero for a backward difference or an
    # estimator (no previous sample), the true qd0 for exact sensing
    common = {"duration": DURATION, "dt": DT, "trajectory": ref, "qd0": np.full(6, 0.2)}
    result = _batch(puma, parts, R, **common)
    sequential = _sequential(puma, parts, R, **common)
    _compare(result, sequential, pid_tau)
    sat = result.figures["saturation_time"]  # (_compare: equal to the sequential figure)
    assert (sat[:6] > 0.0).all(), sat
    assert sat[6] == 0.0, sat
    # the mode matters here: runs 0 and 1 differ only by it (clamp, back-calculation)
    assert np.abs(result[0].tau_cmd - result[1].tau_cmd).max() > 1e-3


# -- 3. model-based laws and feed-forwards ----------------------------------------------------
def test_pd_gravity_per_run_models_equals_sequential(puma, ref):
    R = 4
    masses = [0.0, 0.5, 1.0, 2.0]
    models = [control.with_payload(puma, m) for m in masses]

    def parts(i: int) -> dict[str, Any]:
        Kp = np.array([3000.0, 3000.0, 800.0, 200.0, 200.0, 200.0]) * (1 + 0.2 * i)
        Kd = np.array([150.0, 150.0, 40.0, 10.0, 10.0, 10.0])
        return {"controller": PDGravity(models[i], Kp, Kd)}

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    _compare(_batch(puma, parts, R, **common), _sequential(puma, parts, R, **common))


def test_computed_torque_per_run_models_equals_sequential(puma, ref):
    """ComputedTorque on a model carrying m kg per run (model != plant), with encoders."""
    R = 4
    models = [control.with_payload(puma, m) for m in (0.0, 0.5, 1.0, 0.5)]

    def parts(i: int) -> dict[str, Any]:
        return {
            "controller": ComputedTorque(models[i], 400.0 * (i + 1), 40.0 * math.sqrt(i + 1)),
            "encoder": Encoder(320_000, seed=7 + i),
            "velocity_estimator": VelocityEstimator(cutoff_hz=150.0),
        }

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    _compare(_batch(puma, parts, R, **common), _sequential(puma, parts, R, **common))


@pytest.mark.parametrize(
    "kind",
    ["gravity_desired", "gravity_measured", "inverse_dynamics", "tabulated", "tabulated_grids"],
)
def test_pid_feedforwards_equal_sequential(puma, ref, gains, kind):
    """PID + g(q_d), g(q), inverse dynamics along the reference, or a table per run (one time
    grid; or one grid per run, called run by run), each on its own model: equal to
    sequential."""
    R = 3
    models = [control.with_payload(puma, m) for m in (0.0, 1.0, 2.0)]

    def feedforward(i: int) -> Any:
        if kind == "gravity_desired":
            return control.gravity_feedforward(models[i], desired=True)
        if kind == "gravity_measured":
            return control.gravity_feedforward(models[i])
        if kind == "inverse_dynamics":
            return control.inverse_dynamics_feedforward(models[i])
        grid = np.linspace(0.0, DURATION, 31 + (3 * i if kind == "tabulated_grids" else 0))
        return TabulatedFeedforward(grid, models[i].inverse_dynamics(*ref.sample(grid)))

    def parts(i: int) -> dict[str, Any]:
        s = 0.5 + 0.5 * i
        return {
            "controller": PID(gains.Kp * s, gains.Ki * s, gains.Kd * s, feedforward=feedforward(i))
        }

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    _compare(_batch(puma, parts, R, **common), _sequential(puma, parts, R, **common))


# -- 4. per-run plants --------------------------------------------------------------------------
def test_per_run_payload_plants_equal_sequential(puma, ref, gains):
    """Plants with 0, 0.5, 1 kg, the same 0.5 kg object again, doubled rotor inertias, the
    Moon's gravity: equal to sequential, the two runs on the same plant are equal, and the
    payload, the rotors and the gravity change the motion."""
    half = control.with_payload(puma, 0.5)
    rotors = pin.Model(puma.model)  # and one with twice the rotor inertias (armature)
    rotors.armature *= 2.0
    plants = [
        control.with_payload(puma, 0.0),
        half,
        control.with_payload(puma, 1.0),
        half,
        Robot(rotors, ee=puma.ee, coulomb=(puma.F_s_pos, puma.F_s_neg)),
        Robot(
            puma.model,
            ee=puma.ee,
            gravity=[0.0, 0.0, -1.62],  # on the Moon
            coulomb=(puma.F_s_pos, puma.F_s_neg),
        ),
    ]

    def parts(i: int) -> dict[str, Any]:
        return {"controller": PID(gains.Kp, gains.Ki, gains.Kd)}

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    result = _batch(plants, parts, 6, **common)
    _compare(result, _sequential(plants, parts, 6, **common))
    assert_array_equal(result[1].q, result[3].q)
    assert np.abs(result[0].q - result[2].q).max() > 1e-6
    assert np.abs(result[0].q - result[4].q).max() > 1e-6
    assert np.abs(result[0].q - result[5].q).max() > 1e-6
    assert [m["robot"] for m in result.meta] == [p.name for p in plants]


def _puma_friction_variants(puma: Robot) -> list[Robot]:
    """The library's PUMA (viscous + asymmetric Coulomb: F_s+ != F_s-), symmetric Coulomb,
    viscous only, frictionless: one rigid-body model."""
    symmetric = Robot(puma.model, ee=puma.ee, coulomb=(puma.F_s, puma.F_s))
    viscous = pin.Model(puma.model)
    viscous.friction[:] = 0.0
    frictionless = pin.Model(viscous)
    frictionless.damping[:] = 0.0
    return [puma, symmetric, Robot(viscous, ee=puma.ee), Robot(frictionless, ee=puma.ee)]


def test_per_run_friction_plants_equal_sequential(puma, ref, gains):
    """One rigid-body model (one parallel ABA call), friction per run: asymmetric Coulomb,
    symmetric, viscous only, none. The reference starts and ends at rest (qd through 0), and
    the ComputedTorque model of each run is another run's plant (model != plant)."""
    plants = _puma_friction_variants(puma)
    assert plants[0]._asymmetric
    assert not plants[1]._asymmetric
    assert plants[1].F_s.any()
    assert not plants[2].F_s.any()
    assert plants[2].F_v.any()
    assert not plants[3].F_v.any()
    assert not plants[3].F_s.any()

    def parts(i: int) -> dict[str, Any]:
        return {"controller": ComputedTorque(plants[(i + 1) % 4], 400.0, 40.0)}

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    result = _batch(plants, parts, 4, **common)
    _compare(result, _sequential(plants, parts, 4, **common))


def test_asymmetric_friction_dh_table_equals_sequential():
    """two_link_planar with F_s+ = 2, F_s- = 0.5 on joint 1 (test_friction's table), and the
    plain table, regulated from rest with overshoot (qd changes sign)."""
    from dataclasses import replace

    from pinmodel.dh import load_dh
    from pinmodel.dh.table import Friction

    table = load_dh("two_link_planar")
    rows = list(table.rows)
    rows[0] = replace(rows[0], friction=Friction(0.3, coulomb_positive=2.0, coulomb_negative=0.5))
    rows[1] = replace(rows[1], friction=Friction(0.1, 0.7))
    asym = Robot.from_dh(replace(table, rows=tuple(rows)))
    plain = Robot.from_dh("two_link_planar")
    assert asym._asymmetric
    plants = [asym, plain, asym]
    q0 = np.array([[0.3, -0.4], [0.3, -0.4], [-0.5, 0.8]])
    target = np.array([0.6, 0.2])

    def parts(i: int) -> dict[str, Any]:
        return {
            "controller": PID([120.0, 60.0], [200.0, 100.0], [4.0 + i, 2.0]),
            "q0": q0[i],
            "trajectory": Quintic(q0[i], target, 0.1),
        }

    common = {"duration": 0.4, "dt": DT}
    result = _batch(plants, parts, 3, **common)
    sequential = _sequential(plants, parts, 3, **common)
    _compare(result, sequential, atol=1e-9)  # per-run trajectories
    assert (np.diff(np.sign(sequential[0].qd[:, 0])) != 0).any(), "qd_1 changes sign"


# -- 5. continuous joints -----------------------------------------------------------------------
@pytest.mark.parametrize("law", ["pid", "computed-torque"])
def test_continuous_joints_equal_sequential(law):
    """kinova's joints 0, 3, 5 are continuous ((cos, sin) in Pinocchio): runs past +-pi, with
    limits="stop" (a continuous joint has none), equal to sequential."""
    robot = Robot.load("example:kinova")
    assert robot.continuous_joints == (0, 3, 5)
    q0 = np.array([3.0, 3.0, 1.5, 3.0, 1.0, -3.0])
    ref = Quintic(q0, q0 + np.array([0.5, 0.2, 0.2, 0.5, 0.2, -0.5]), DURATION)
    pid = control.default_gains(robot, q0, "pid", DT)

    def parts(i: int) -> dict[str, Any]:
        s = 1.0 + 0.5 * i
        if law == "pid":
            ff = control.gravity_feedforward(robot)
            ctrl: Any = PID(pid.Kp * s, pid.Ki * s, pid.Kd * s, feedforward=ff)
        else:
            ctrl = ComputedTorque(robot, 400.0 * s, 40.0 * s)
        return {"controller": ctrl, "encoder": Encoder(320_000, 1e-6, seed=i)}

    common = {"duration": DURATION, "dt": DT, "trajectory": ref, "limits": "stop"}
    result = _batch(robot, parts, 3, **common)
    _compare(result, _sequential(robot, parts, 3, **common))
    assert all(m["stop_reason"] is None for m in result.meta)
    assert result[0].q[:, 0].max() > math.pi
    assert result[0].q[:, 5].min() < -math.pi


# -- 6. per-run trajectories ----------------------------------------------------------------------
def test_per_run_trajectories_equal_sequential(puma, gains):
    """Different Quintics per run (sampled in blocks by ``sample``), and a plain callable
    trajectory (called run by run): equal to sequential to 1e-9; 0.4 s is 401 samples, more
    than one block."""

    class Sine:
        duration = 0.4

        def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            w = 2.0 * math.pi * 2.0
            a = np.full(6, 0.05)
            return (Q0 + a * math.sin(w * t), a * w * math.cos(w * t), -a * w * w * math.sin(w * t))

    def trajectory(i: int) -> Any:
        if i == 3:
            return Sine()
        start = Q0 + 0.05 * i
        return Quintic(start, start + np.array([0.3, -0.2, 0.2, 0.4, -0.3, 0.2]) * (i + 1), 0.3)

    def parts(i: int) -> dict[str, Any]:
        return {"controller": PID(gains.Kp, gains.Ki, gains.Kd), "trajectory": trajectory(i)}

    common = {"duration": 0.4, "dt": DT}
    result = _batch(puma, parts, 4, **common)
    sequential = _sequential(puma, parts, 4, **common)
    _compare(result, sequential, atol=1e-9)
    for i in range(4):  # q0 defaults to each trajectory's start
        assert_array_equal(result[i].q[0], sequential[i].q[0])
    assert_array_equal(result[3].q_ref, sequential[3].q_ref)  # the callable: its own call


# -- 7. stops per run ----------------------------------------------------------------------------
def test_diverging_runs_stop_alone(puma, ref, gains):
    """Runs 1 and 3 have a huge K_P: the sampled loop diverges and each stops as "non-finite"
    at the time and length of its sequential run (run 3 at its first step, with no limit
    event: the non-finite step reports none); runs 0 and 2 complete and equal theirs."""
    kp = [1.0, 1e12, 1.5, 1e60]

    def parts(i: int) -> dict[str, Any]:
        return {"controller": PID(gains.Kp * kp[i], gains.Ki, gains.Kd)}

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    with np.errstate(all="ignore"):
        result = _batch(puma, parts, 4, **common)
        sequential = _sequential(puma, parts, 4, **common)
    assert [s.meta["stop_reason"] for s in sequential] == [None, "non-finite", None, "non-finite"]
    _compare(result, sequential)
    assert_array_equal(result.stable, [True, False, True, False])
    assert_array_equal(result.length, [301, sequential[1].t.shape[0], 301, 2])
    assert result.length[1] < 301
    assert result.meta[1]["limit_events"]
    assert result.meta[3]["limit_events"] == []
    for i in (1, 3):
        assert result.meta[i]["stopped"].startswith("the state became non-finite at t = ")
        assert result.meta[i]["duration"] == sequential[i].t[-1]
    assert result.t.shape == (301,)


def _push(puma: Robot) -> dict[str, np.ndarray]:
    """Run 1 starts 0.05 rad below joint 3's upper limit, moving up at 10 rad/s."""
    q0 = np.array([Q0, Q0, Q0])
    q0[1, 2] = puma.upper[2] - 0.05
    qd0 = np.zeros((3, 6))
    qd0[1, 2] = 10.0
    return {"q0": q0, "qd0": qd0}


def test_limits_stop_one_run(puma, gains):
    """limits="stop": run 1 leaves joint 3's range and stops there as its sequential run does
    (its saturated samples end there too); the others (holding their q0) complete."""
    start = _push(puma)

    def parts(i: int) -> dict[str, Any]:
        return {
            "controller": PID(gains.Kp, gains.Ki, gains.Kd, tau_max=100.0),
            "q0": start["q0"][i],
            "qd0": start["qd0"][i],
        }

    common = {"duration": DURATION, "dt": DT, "limits": "stop"}
    result = _batch(puma, parts, 3, **common)
    sequential = _sequential(puma, parts, 3, **common)
    assert sequential[1].meta["stop_reason"] == "limits"
    _compare(result, sequential, [100.0] * 3)
    assert result.figures["saturation_time"][1] > 0.0
    assert [m["stop_reason"] for m in result.meta] == [None, "limits", None]
    assert result.meta[1]["stopped"].startswith("joint joint3 left its limits at t = ")
    assert result.meta[1]["limit_events"][0]["joint"] == "joint3"
    assert result.stable.all()  # stopped at a limit, not unstable
    assert result.length[1] < 301
    assert result.length[0] == result.length[2] == 301


def test_limits_clamp_one_run(puma, gains):
    """limits="clamp": run 1 is held at joint 3's upper limit with its velocity zeroed, equal
    to its sequential run."""
    start = _push(puma)

    def parts(i: int) -> dict[str, Any]:
        return {
            "controller": PID(gains.Kp, gains.Ki, gains.Kd),
            "q0": start["q0"][i],
            "qd0": start["qd0"][i],
        }

    common = {"duration": DURATION, "dt": DT, "limits": "clamp"}
    result = _batch(puma, parts, 3, **common)
    sequential = _sequential(puma, parts, 3, **common)
    _compare(result, sequential)
    run = result[1]
    upper = puma.upper[2]
    assert run.q[:, 2].max() <= upper
    at_limit = run.q[:, 2] == upper
    assert at_limit.any()
    assert (run.qd[at_limit, 2] == 0.0).all()
    assert result.meta[1]["limit_events"]
    assert result.meta[1]["stop_reason"] is None
    assert result.meta[0]["limit_events"] == [] == result.meta[2]["limit_events"]
    assert_array_equal(result.length, [301, 301, 301])


# -- 8. record=False --------------------------------------------------------------------------
def test_record_false_keeps_the_figures(puma, ref, gains):
    """No series, the same figures, lengths and meta as the recorded batch (one run stops)."""

    def parts(i: int) -> dict[str, Any]:
        k, tau_max = [(1.0, 60.0), (1e12, None), (0.7, 60.0)][i]  # run 1 diverges
        return {
            "controller": PID(gains.Kp * k, gains.Ki, gains.Kd, tau_max=tau_max),
            "encoder": Encoder(32_000, 1e-5, seed=i),
        }

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    with np.errstate(all="ignore"):
        full = _batch(puma, parts, 3, **common)
        bare = _batch(puma, parts, 3, **common, record=False)
    assert full.recorded
    assert not bare.recorded
    assert bare.series == {}
    for key, value in full.figures.items():
        assert_array_equal(bare.figures[key], value, err_msg=key)
    assert_array_equal(bare.length, full.length)
    assert_array_equal(bare.t, full.t)
    assert bare.meta == full.meta
    assert full.meta[1]["stop_reason"] == "non-finite"
    with pytest.raises(InputError, match=r"record=False.*record=True for run 0"):
        bare[0]
    with pytest.raises(InputError, match="record=False"):
        bare.split()
    assert len(bare.table()) == 3


# -- 9. Euler, control period ----------------------------------------------------------------
@pytest.mark.parametrize(
    "options", [{"integrator": "euler"}, {"control_dt": 4 * DT}], ids=["euler", "control_dt"]
)
def test_euler_and_control_period_equal_sequential(puma, ref, gains, options):
    def parts(i: int) -> dict[str, Any]:
        return {
            "controller": PID(gains.Kp * 0.5, gains.Ki * 0.2, gains.Kd * (0.5 + 0.1 * i)),
            "encoder": None if i == 0 else Encoder(32_000, 1e-5, seed=i),
            "velocity_estimator": VelocityEstimator(cutoff_hz=60.0) if i == 2 else None,
            "actuator": Actuator(150.0, dac_bits=12),
        }

    common = {"duration": DURATION, "dt": DT, "trajectory": ref, **options}
    result = _batch(puma, parts, 3, **common)
    sequential = _sequential(puma, parts, 3, **common)
    _compare(result, sequential, [150.0] * 3)
    assert all(m[k] == v for m in result.meta for k, v in options.items())
    if "control_dt" in options:  # the torque is held over 4 steps
        tau = result[1].tau
        assert_array_equal(tau[1:4], np.repeat(tau[:1], 3, axis=0))


# -- 10. the result object ------------------------------------------------------------------
def test_result_indexing_split_and_table(puma, ref, gains):
    def parts(i: int) -> dict[str, Any]:
        return {"controller": PID(gains.Kp * (1 + i), gains.Ki, gains.Kd, tau_max=80.0)}

    common = {"duration": 0.2, "dt": DT, "trajectory": ref}
    result = _batch(puma, parts, 3, **common)
    assert len(result) == 3
    runs = result.split()
    assert len(runs) == 3
    assert all(isinstance(r, SimulationResult) for r in runs)
    for i in range(3):
        _assert_same_run(runs[i], result[i], 0.0)
    _assert_same_run(result[-1], result[2], 0.0)
    _assert_same_run(result[np.int64(1)], result[1], 0.0)
    _assert_same_run(result[-3], result[0], 0.0)
    run = result[0]
    run.q[:] = 0.0  # fresh arrays: the batch is unchanged
    assert np.abs(result[0].q).max() > 0.0
    for bad in (1.0, "0", True, None, slice(0, 2), [0]):
        with pytest.raises(InputError, match="integer index"):
            result[bad]
    for bad in (3, -4, 100):
        with pytest.raises(InputError, match="out of range: the batch has 3 runs"):
            result[bad]

    table = result.table()
    import pandas as pd

    assert isinstance(table, pd.DataFrame)
    assert len(table) == 3
    assert list(table["run"]) == [0, 1, 2]
    assert list(table["stop_reason"]) == [None, None, None]
    assert list(table["stable"]) == [True, True, True]
    assert_array_equal(table["saturation_time"], result.figures["saturation_time"])
    assert_array_equal(table["max_error"], result.figures["max_error"].max(axis=1))
    assert_allclose(table["duration"], 0.2)
    for key in ("peak_tau", "rms_tau", "max_error", "rms_error"):
        for j, name in enumerate(puma.joint_names):
            assert_array_equal(table[f"{key}.{name}"], result.figures[key][:, j])
    sequential = _sequential(puma, parts, 3, **common)
    for i, seq in enumerate(sequential):
        assert table["peak_tau.joint2"][i] == pytest.approx(np.abs(seq.tau[:, 1]).max(), rel=1e-12)


# -- 11. errors ------------------------------------------------------------------------------
def test_errors(puma, ref):
    from pinmodel.delta import Delta

    def batch(plant: Any = puma, **kw: Any) -> BatchResult:
        return simulate_batch(plant, duration=kw.pop("duration", 0.05), **kw)

    with pytest.raises(InputError, match=r"rk4, euler for a batch.*use simulate\(\) run by run"):
        batch(runs=2, integrator="adaptive")
    with pytest.raises(
        InputError,
        match=r"disagree on the number of runs: plant \(2\), controller \(3\)",
    ):
        batch([puma, puma], controller=[PDGravity(puma, 100.0, 10.0)] * 3)
    with pytest.raises(InputError, match=r"trajectory \(2\).*encoder \(3\)"):
        batch(trajectory=[ref, ref], encoder=[Encoder(1000)] * 3)
    with pytest.raises(InputError, match=r"q0 \(2\), qd0 \(3\)"):
        batch(q0=np.zeros((2, 6)), qd0=np.zeros((3, 6)))
    with pytest.raises(InputError, match=r"runs \(4\), plant \(2\)"):
        batch([puma, puma], runs=4)
    with pytest.raises(InputError, match=r"give the number of runs \(runs=R\)"):
        simulate_batch(puma, duration=1)
    with pytest.raises(InputError, match="runs must be a positive integer"):
        batch(runs=0)
    with pytest.raises(InputError, match="the batch has no run"):
        batch([])
    with pytest.raises(InputError, match=r"q0 must have shape \(6,\) or \(2, 6\); got \(5,\)"):
        batch(runs=2, q0=np.zeros(5))
    with pytest.raises(InputError, match=r"q0 must have shape \(6,\) or \(2, 6\); got \(2, 5\)"):
        batch(runs=2, q0=np.zeros((2, 5)))
    bad = np.zeros((2, 6))
    bad[1, 3] = np.nan
    with pytest.raises(InputError, match="q0 must be finite; run 1, joint 3 is nan"):
        batch(q0=bad)
    with pytest.raises(InputError, match="qd0 must be finite; run 0, joint 0 is inf"):
        batch(runs=1, qd0=[np.inf, 0, 0, 0, 0, 0])
    delta = Delta.load("rl5_delta")
    with pytest.raises(InputError, match=r"plant of run 0 is a closed chain.*simulate\(\)"):
        batch(delta, runs=2)
    with pytest.raises(InputError, match="plant of run 1 is a closed chain"):
        batch([puma, delta])
    with pytest.raises(InputError, match="must be a pinmodel Robot; got str"):
        batch(["puma560"])
    with pytest.raises(InputError, match="threads must be a positive integer; got 0"):
        batch(runs=2, threads=0)
    with pytest.raises(InputError, match="record must be True or False; got 'yes'"):
        batch(runs=2, record="yes")
    ur5 = Robot.load("example:ur5")
    with pytest.raises(
        InputError,
        match=r"plant of run 1 \(ur5\) has joints .*run 0 \(puma560\) has .*one robot's joints",
    ):
        batch([puma, ur5])
    with pytest.raises(InputError, match=r"would take .*record=False keeps the figures only"):
        batch(runs=100, duration=1.0, max_bytes=10**6)
    batch(runs=100, duration=1.0, max_bytes=10**6, record=False, q0=Q0)  # figures only: fine
    with pytest.raises(InputError, match="limits must be one of"):
        batch(runs=2, limits="ignore")
    with pytest.raises(InputError, match="multiple of dt"):
        batch(runs=2, control_dt=1.5e-3)
    with pytest.raises(InputError, match="duration must be a finite number"):
        batch(runs=2, duration=-1.0)
    with pytest.raises(InputError, match="trajectory: give one per run, or None"):
        batch(trajectory=[ref, None])
    with pytest.raises(
        InputError, match="controller of run 0 is for 2 joints, but the plant has 6"
    ):
        batch(runs=2, controller=PID(1.0, 0.0, 0.1, n=2))


# -- 12. other controllers, shared objects ----------------------------------------------------
class _PI:
    """A user's controller (not pinmodel's): PID with its own integral and a constant offset."""

    def __init__(self, kp: float, ki: float, kd: float) -> None:
        self.kp, self.ki, self.kd = kp, ki, kd
        self.dt: float | None = None
        self.acc = np.zeros(6)

    def reset(self, dt: float) -> None:
        self.dt = dt
        self.acc = np.zeros(6)

    def __call__(self, t, q, qd, q_d, qd_d, qdd_d):
        e = q_d - q
        self.acc = self.acc + e * self.dt
        return (
            self.kp * e
            + self.ki * self.acc
            + self.kd * (qd_d - qd)
            + np.array([0.0, 30.0, 0.0, 0.0, 0.0, 0.0])
        )

    def __repr__(self) -> str:
        return f"_PI({self.kp}, {self.ki}, {self.kd})"


def test_custom_controller_is_called_run_by_run(puma, ref):
    """A list of user controllers, and one shared user controller (each run its own copy):
    equal to sequential runs of fresh objects."""

    def parts(i: int) -> dict[str, Any]:
        return {
            "controller": _PI(2000.0 * (i + 1), 500.0, 100.0),
            "encoder": Encoder(32_000, 1e-5, seed=i),
        }

    common = {"duration": DURATION, "dt": DT, "trajectory": ref}
    _compare(_batch(puma, parts, 3, **common), _sequential(puma, parts, 3, **common))

    shared = _PI(3000.0, 800.0, 120.0)
    q0 = np.array([Q0, Q0 + 0.1, Q0 - 0.1])
    result = simulate_batch(puma, controller=shared, q0=q0, **common)
    for i in range(3):
        seq = simulate(puma, controller=_PI(3000.0, 800.0, 120.0), q0=q0[i], **common)
        _assert_same_run(result[i], seq)


def test_one_shared_pid_keeps_one_integral_per_run(puma, gains):
    """ONE PID object for every run: each run equals a sequential run with its own PID of the
    same gains (its own integral), the runs differing by their start (per-run q0 and qd0)."""
    pid = PID(gains.Kp, gains.Ki, gains.Kd, tau_max=150.0, anti_windup="back_calculation")
    q0 = np.array([Q0, Q0 + np.array([0.0, 0.3, -0.2, 0.0, 0.1, 0.0]), Q0 - 0.1])
    qd0 = np.array([np.zeros(6), np.full(6, 0.5), np.full(6, -0.5)])
    common = {"duration": DURATION, "dt": DT}
    result = simulate_batch(puma, controller=pid, q0=q0, qd0=qd0, **common)
    sequential = []
    for i in range(3):
        own = PID(gains.Kp, gains.Ki, gains.Kd, tau_max=150.0, anti_windup="back_calculation")
        sequential.append(simulate(puma, controller=own, q0=q0[i], qd0=qd0[i], **common))
    _compare(result, sequential, [150.0] * 3)
    # the runs differ: a shared integral would have mixed them
    assert np.abs(result[1].tau - result[2].tau).max() > 1.0


# -- defects found while writing these tests, fixed -----------------------------------------
def _arm_urdf(axis: str) -> str:
    link = (
        '<inertial><origin xyz="0.2 0 0"/><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    limit = '<limit lower="-3" upper="3" effort="10" velocity="5"/>'
    return f"""<robot name="arm"><link name="base"/>
<link name="l1">{link}</link><link name="l2">{link}</link>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
<axis xyz="{axis}"/>{limit}</joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
<origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>{limit}</joint></robot>"""


def test_plants_differing_only_by_an_unaligned_axis():
    plants = [Robot.from_urdf_string(_arm_urdf(a)) for a in ("0 0.6 0.8", "0.6 0 0.8")]
    assert {p.model.joints[1].shortname() for p in plants} == {"JointModelRevoluteUnaligned"}
    q0 = np.array([0.3, 0.5])
    result = simulate_batch(plants, duration=0.2, q0=q0)
    for i, plant in enumerate(plants):
        _assert_same_run(result[i], simulate(plant, duration=0.2, q0=q0))


def test_pid_saturation_time_does_not_depend_on_the_other_runs(puma, ref, gains):
    def pid() -> PID:
        return PID(gains.Kp, gains.Ki, gains.Kd, tau_max=5.0)

    common = {"duration": 0.1, "dt": DT, "trajectory": ref}
    seq = simulate(puma, controller=pid(), **common)
    expected = run_figures(seq, 5.0)["saturation_time"]
    assert expected > 0.0
    result = simulate_batch(puma, controller=[pid(), None], **common)
    _assert_same_run(result[0], seq)  # the series are right; the figure is not
    assert result.figures["saturation_time"][0] == pytest.approx(expected)


def test_a_huge_finite_state_is_not_called_non_finite(puma):
    """|q| = 2e154 overflows a sum of squares but is finite: both simulators go on alike."""
    q0 = [2e154, 0, 0, 0, 0, 0]
    seq = simulate(puma, duration=0.01, q0=q0, check_step=False)
    result = simulate_batch(puma, duration=0.01, q0=q0, runs=1, check_step=False)
    assert seq.meta["stop_reason"] == result.meta[0]["stop_reason"]
    assert len(seq.t) == int(result.length[0])


@pytest.mark.skipif(
    os.environ.get("PINMODEL_THREADS") == "1",
    reason="an OpenMP pool does not survive a fork (PINMODEL_THREADS=1: mutation testing)",
)
def test_two_threads_give_the_same_runs(puma, ref, gains):
    pids = [PID(gains.Kp * s, gains.Ki, gains.Kd) for s in (0.5, 1.0, 1.5, 2.0)]
    common = {"duration": 0.1, "dt": DT, "trajectory": ref}
    one = simulate_batch(puma, controller=pids, **common)
    two = simulate_batch(puma, controller=pids, threads=2, **common)
    for name in ("q", "qd", "qdd", "tau"):
        assert_array_equal(one.series[name], two.series[name])
