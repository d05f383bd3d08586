"""What each per-run setting of a sweep does to its own run (issue 21).

For every parameter of :data:`pinmodel.sweep.PARAMETERS` and :data:`SIZING_PARAMETERS`: two runs
of one sweep that differ only in it, and the documented direction of the change (or an exact
consequence of the documented formula: the encoder's resolution 2 pi / (k_r cpr), the DAC's
step 2 FS / 2^b, the trapezoidal profile's duration). Then runs that set every parameter at
once against their sequential twins: the same run built by hand from the documented meaning
of each parameter and simulated alone with :func:`pinmodel.simulate.simulate`.

The robot is the library's two-link planar arm (B(0) = [[250, 47.5], [47.5, 122.5]] kg m^2,
no friction): two joints keep each run a few milliseconds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel import control
from pinmodel.delta import Delta
from pinmodel.robot import Robot
from pinmodel.simulate import run_figures, simulate
from pinmodel.sweep import Study, sweep
from pinmodel.trajectory import Quintic, Trapezoidal

ARM = "two_link_planar"
Q1 = (0.6, -0.4)
MOVE = {"duration": 0.3, "q1": Q1, "move_time": 0.2}
HOLD = {"duration": 0.4, "trajectory": "hold", "q0": (0.5, 0.3)}  # under gravity
KP, KD, KI = [3e5, 1.5e5], [1.5e4, 7e3], [2e6, 1e6]  # the robot's default PID gains, rounded


def _pair(study: Study, a: dict, b: dict, keep: bool = False):
    """The rows (and with ``keep`` the runs) of a and b, swept together."""
    out = sweep(study, sets=[a, b], progress=False, keep_runs=keep)
    table, runs = out if keep else (out, None)
    assert table["status"].tolist() == ["ok", "ok"]
    rows = (table.iloc[0], table.iloc[1])
    return (rows, runs) if keep else rows


def _arrival(run, q1: tuple[float, ...]) -> float:
    """The first time the reference is at q1 (to 1e-12) and stays there [s]."""
    away = np.abs(run.q_ref - np.array(q1)).max(axis=1) > 1e-12
    return float(run.t[np.flatnonzero(away)[-1] + 1])


# -- the controller ---------------------------------------------------------------------------
def test_a_higher_bandwidth_tracks_closer():
    a, b = _pair(Study(ARM, **MOVE), {"bandwidth": 5.0}, {"bandwidth": 20.0})
    assert b["max_error"] < 0.5 * a["max_error"]


def test_a_higher_kp_tracks_closer():
    study = Study(ARM, **MOVE, fixed={"ki": 0.0, "kd": KD})
    a, b = _pair(study, {"kp": [k / 10 for k in KP]}, {"kp": KP})
    assert b["max_error"] < 0.7 * a["max_error"]


def test_an_integral_gain_removes_the_gravity_sag():
    # hold a pose under gravity without feed-forward: a PD sags; the integral brings it back
    study = Study(ARM, **{**HOLD, "duration": 0.6}, fixed={"kp": KP, "kd": KD})
    (a, b), runs = _pair(study, {"ki": 0.0}, {"ki": KI}, keep=True)
    assert b["rms_error.joint1"] < 0.5 * a["rms_error.joint1"]
    sag_pd, sag_pid = (np.abs(r.error[-1]).max() for r in runs)
    assert sag_pid < 0.01 * sag_pd  # at 0.6 s the PD's error stays; the PID's has decayed


def test_a_higher_kd_damps_the_tracking():
    study = Study(ARM, **MOVE, feedforward="gravity", fixed={"kp": KP, "ki": 0.0})
    a, b = _pair(study, {"kd": [k / 10 for k in KD]}, {"kd": KD})
    assert b["max_error"] < 0.5 * a["max_error"]


def test_tau_max_saturates_the_command_and_the_applied_torque():
    a, b = _pair(Study(ARM, **MOVE), {"tau_max": 1e5}, {"tau_max": 5000.0})
    assert a["peak_tau"] > 5000.0
    assert a["saturation_time"] == 0.0
    assert b["peak_tau"] == 5000.0
    assert b["saturation_time"] > 0.1


def test_without_anti_windup_the_integral_winds_up():
    study = Study(ARM, duration=0.6, q1=Q1, move_time=0.2, fixed={"tau_max": 3000.0})
    a, b = _pair(study, {"anti_windup": "clamp"}, {"anti_windup": "none"})
    assert b["max_error"] > 1.1 * a["max_error"]  # the wound-up integral overshoots
    assert b["saturation_time"] > a["saturation_time"]


# -- the sensors ------------------------------------------------------------------------------
def test_a_coarser_encoder_gives_more_torque_ripple():
    a, b = _pair(Study(ARM, **MOVE), {"counts_per_rev": 1000}, {"counts_per_rev": 100_000})
    assert a["rms_tau.joint1"] > 2.0 * b["rms_tau.joint1"]


def test_the_encoder_gear_multiplies_the_counts():
    # the joint resolution is 2 pi / (k_r cpr): 1000 counts behind a 100:1 gear are 100,000 on
    # the joint, the same run to the last bit; without a gear, 1000 counts differ
    sets = [{"counts_per_rev": 1000, "encoder_gear": 100.0}, {"counts_per_rev": 100_000},
            {"counts_per_rev": 1000, "encoder_gear": 1.0}]  # fmt: skip
    table = sweep(Study(ARM, **MOVE), sets=sets, progress=False)
    figures = [c for c in table.columns if "." in c]
    assert table.loc[0, figures].tolist() == table.loc[1, figures].tolist()
    assert table["rms_tau.joint1"][2] > 2.0 * table["rms_tau.joint1"][0]


def test_encoder_noise_adds_torque_ripple():
    study = Study(ARM, **MOVE, fixed={"counts_per_rev": 100_000})
    a, b = _pair(study, {"noise_std": 0.0}, {"noise_std": 1e-3})
    assert b["rms_tau.joint1"] > 1.5 * a["rms_tau.joint1"]


def test_the_seed_draws_the_noise():
    study = Study(ARM, **MOVE, fixed={"counts_per_rev": 100_000, "noise_std": 1e-4})
    table = sweep(study, {"seed": [1, 2, 1]}, progress=False)
    figures = [c for c in table.columns if "." in c]
    assert table.loc[0, figures].tolist() == table.loc[2, figures].tolist()  # same seed
    assert table["rms_tau.joint1"][0] != table["rms_tau.joint1"][1]


def test_a_velocity_filter_smooths_the_torque():
    study = Study(ARM, **MOVE, fixed={"counts_per_rev": 4000})
    a, b = _pair(study, {"velocity_cutoff": 0.0}, {"velocity_cutoff": 30.0})
    assert b["peak_tau"] < 0.8 * a["peak_tau"]


# -- the actuator -----------------------------------------------------------------------------
def _dac_error(run, tau_max: float) -> float:
    """max |tau - sat(tau_cmd)|: what the DAC changed [N m]."""
    return float(np.abs(run.tau - np.clip(run.tau_cmd, -tau_max, tau_max)).max())


def test_fewer_dac_bits_quantise_coarser():
    # the DAC's step is LSB = 2 FS / 2^b (FS = tau_max here); its error is <= LSB
    study = Study(ARM, **MOVE, fixed={"tau_max": 3e4})
    _, (coarse, fine) = _pair(study, {"dac_bits": 6}, {"dac_bits": 14}, keep=True)
    lsb6, lsb14 = 2 * 3e4 / 2**6, 2 * 3e4 / 2**14
    assert _dac_error(fine, 3e4) <= lsb14
    assert lsb14 < _dac_error(coarse, 3e4) <= lsb6


def test_a_larger_full_scale_quantises_coarser():
    study = Study(ARM, **MOVE, fixed={"tau_max": 3e4, "dac_bits": 8})
    _, (small, large) = _pair(study, {"full_scale": 3e4}, {"full_scale": 3e5}, keep=True)
    lsb_small, lsb_large = 2 * 3e4 / 2**8, 2 * 3e5 / 2**8
    assert _dac_error(small, 3e4) <= lsb_small
    assert lsb_small < _dac_error(large, 3e4) <= lsb_large
    assert np.abs(large.tau).max() <= 3e4  # tau_max still saturates


# -- the plant and the model ------------------------------------------------------------------
def test_a_payload_weighs_on_the_torque():
    a, b = _pair(Study(ARM, **MOVE), {"payload": 0.0}, {"payload": 20.0})
    assert b["peak_tau"] > a["peak_tau"] + 100.0  # 20 kg at ~1 m: ~200 N m of gravity


@pytest.mark.parametrize(
    "settings",
    [
        {"controller": "pd-gravity", **HOLD},
        {"controller": "pid", "feedforward": "gravity", **HOLD},
        {"controller": "pid", "feedforward": "inverse-dynamics", **MOVE},
        {"controller": "computed-torque", **MOVE},
    ],
    ids=["pd-gravity", "pid+gravity", "pid+inverse-dynamics", "computed-torque"],
)
def test_a_model_that_knows_the_payload_tracks_closer(settings):
    study = Study(ARM, **settings, fixed={"payload": 20.0})
    a, b = _pair(study, {"model_payload": 0.0}, {"model_payload": 20.0})
    assert b["max_error"] < 0.5 * a["max_error"]


# -- the motion -------------------------------------------------------------------------------
def test_move_time_is_when_the_reference_arrives():
    (a, b), runs = _pair(Study(ARM, duration=0.3, q1=Q1), {"move_time": 0.1},
                         {"move_time": 0.25}, keep=True)  # fmt: skip
    assert _arrival(runs[0], Q1) == pytest.approx(0.1, abs=1.5e-3)  # one sample dt = 1 ms
    assert _arrival(runs[1], Q1) == pytest.approx(0.25, abs=1.5e-3)
    assert a["peak_tau"] > 2.0 * b["peak_tau"]  # 2.5x faster: ~6x the acceleration


def _trapezoid_time(D: float, v: float, a: float) -> float:
    """The shortest trapezoidal move (book sec. 4.2.1): |D|/v + v/a, or 2 sqrt(|D|/a) when
    v_max is not reached."""
    return D / v + v / a if v * v / a <= D else 2.0 * math.sqrt(D / a)


@pytest.mark.parametrize(
    ("fixed", "name", "values"),
    [({"a_max": 20.0}, "v_max", (1.0, 3.0)), ({"v_max": 3.0}, "a_max", (10.0, 40.0))],
)
def test_the_trapezoidal_limits_set_the_motion(fixed, name, values):
    study = Study(ARM, duration=0.8, q1=Q1, trajectory="trapezoidal", fixed=fixed)
    (slow, fast), runs = _pair(study, {name: values[0]}, {name: values[1]}, keep=True)
    for value, run in zip(values, runs, strict=True):
        limits = {**fixed, name: value}
        # joint 1 moves furthest (0.6 rad) and sets the time of both
        T = _trapezoid_time(0.6, limits["v_max"], limits["a_max"])
        assert _arrival(run, Q1) == pytest.approx(T, abs=1.5e-3)
        assert np.abs(run.qd_ref).max() <= limits["v_max"] + 1e-12
        assert np.abs(run.qdd_ref).max() <= limits["a_max"] + 1e-12
    assert fast["peak_tau"] > slow["peak_tau"]


def test_move_time_stretches_a_trapezoidal_motion():
    study = Study(ARM, duration=0.8, q1=Q1, trajectory="trapezoidal",
                  fixed={"v_max": 3.0, "a_max": 40.0})  # fmt: skip
    _, runs = _pair(study, {}, {"move_time": 0.6}, keep=True)
    assert _arrival(runs[0], Q1) == pytest.approx(0.275, abs=1.5e-3)  # its shortest
    assert _arrival(runs[1], Q1) == pytest.approx(0.6, abs=1.5e-3)


# -- a Delta's sizing -------------------------------------------------------------------------
SIZING_SETS = [
    {}, {"cycle_hz": 2.0}, {"loaded_g": 10.0}, {"unloaded_g": 20.0}, {"payload": 3.0},
    {"travel": 0.2}, {"lift": 0.05}, {"timing": "cubic"},
]  # fmt: skip


@pytest.fixture(scope="module")
def sizing_table():
    """The notes' cycle (3.5 Hz, 15 g / 30 g, 300 x 25 mm, quintic, 1 kg), then one change
    per row."""
    table = sweep(Study("rl5_delta", kind="sizing"), sets=SIZING_SETS, progress=False)
    assert (table["status"] == "ok").all()
    return table.set_index(table["run"])


def test_sizing_cycle_rate(sizing_table):
    base, slow = sizing_table.loc[0], sizing_table.loc[1]
    assert base["period"] == pytest.approx(1 / 3.5)
    assert slow["period"] == pytest.approx(0.5)
    assert slow["motor_torque_rms"] < base["motor_torque_rms"]  # a longer rest at each end


def test_sizing_accelerations(sizing_table):
    base, loaded, unloaded = (sizing_table.loc[i] for i in (0, 2, 3))
    assert loaded["peak_g_loaded"] == pytest.approx(10.0, rel=1e-2)
    assert unloaded["peak_g_unloaded"] == pytest.approx(20.0, rel=1e-2)
    assert base["peak_g_loaded"] == pytest.approx(15.0, rel=1e-2)
    assert base["peak_g_unloaded"] == pytest.approx(30.0, rel=1e-2)
    # the unloaded stroke is the faster one: it sets the peak motor torque
    assert unloaded["motor_torque_peak"] < 0.8 * base["motor_torque_peak"]


def test_sizing_payload(sizing_table):
    assert sizing_table.loc[4, "motor_torque_rms"] > sizing_table.loc[0, "motor_torque_rms"]


def test_sizing_stroke_geometry(sizing_table):
    # at the same peak accelerations a shorter path is run slower (v_peak ~ sqrt(a L))
    base, short, high = (sizing_table.loc[i, "motor_speed_peak"] for i in (0, 5, 6))
    assert short < 0.9 * base
    assert high > 1.05 * base


def test_sizing_timing_law(sizing_table):
    # a cubic's acceleration peaks at 6 D/T^2 (a quintic's at 5.77 D/T^2): at the same peak
    # it takes longer, and its peak speed, 1.5 D/T (a quintic's 1.875 D/T), is lower
    assert sizing_table.loc[7, "motor_speed_peak"] < 0.9 * sizing_table.loc[0, "motor_speed_peak"]


# -- runs against their sequential twins ------------------------------------------------------
EVERYTHING = {
    "kp": [2e5, 1e5], "ki": [1e6, 5e5], "kd": [1.2e4, 6e3], "tau_max": [2e4, 8e3],
    "anti_windup": "back_calculation", "counts_per_rev": 4000, "encoder_gear": 2.0,
    "noise_std": 1e-4, "seed": 7, "velocity_cutoff": 50.0, "dac_bits": 12,
    "full_scale": [2.5e4, 1e4], "payload": 2.0, "model_payload": 1.0, "move_time": 0.2,
}  # fmt: skip


def _twin(robot: Robot, p: dict, q0: np.ndarray, q1: np.ndarray, duration: float):
    """The run of parameters p (PID with the inverse-dynamics feed-forward), built from what
    each parameter is documented to mean, and simulated alone."""
    model = control.with_payload(robot, p["model_payload"]) if p["model_payload"] else robot
    pid = control.PID(p["kp"], p["ki"], p["kd"], tau_max=p["tau_max"],
                      anti_windup=p["anti_windup"],
                      feedforward=control.InverseDynamicsFeedforward(model))  # fmt: skip
    encoder = control.Encoder(p["counts_per_rev"], noise_std=p["noise_std"], seed=p["seed"],
                              gear_ratio=p["encoder_gear"])  # fmt: skip
    actuator = control.Actuator(p["tau_max"], p["dac_bits"], p["full_scale"])
    return simulate(
        control.with_payload(robot, p["payload"]) if p["payload"] else robot,
        duration=duration, q0=q0,
        trajectory=Quintic(q0, q1, p["move_time"]), controller=pid, encoder=encoder,
        velocity_estimator=control.VelocityEstimator(cutoff_hz=p["velocity_cutoff"]),
        actuator=actuator, progress=False,
    )  # fmt: skip


def test_a_run_that_sets_everything_equals_its_sequential_twin():
    # the start as angle expressions: 10 deg and -pi/12, parsed by the project's parser
    study = Study(ARM, duration=0.3, q0=["10 deg", "-pi/12"], q1=Q1,
                  feedforward="inverse-dynamics")  # fmt: skip
    sets = [EVERYTHING, {**EVERYTHING, "move_time": 0.25, "seed": 8, "payload": 0.0}]
    table, runs = sweep(study, sets=sets, progress=False, keep_runs=True)
    robot = Robot.load(ARM)
    q0 = np.array([math.radians(10.0), -math.pi / 12])
    for i, p in enumerate(sets):
        seq = _twin(robot, p, q0, np.array(Q1), 0.3)
        # per-run trajectories are sampled by their vectorised sample(): ~1e-14 from the
        # scalar call, so the runs agree to 1e-9 (a quantisation count could flip otherwise)
        for name in ("q", "qd", "tau", "tau_cmd", "q_ref"):
            assert_close(getattr(runs[i], name), getattr(seq, name), atol=1e-9, what=name)
        fig = run_figures(seq, p["tau_max"])
        for key in ("peak_tau", "rms_tau", "max_error", "rms_error"):
            got = [table[f"{key}.{j}"][i] for j in robot.joint_names]
            assert_close(got, fig[key], atol=1e-9, rtol=1e-9, what=key)
        assert table["saturation_time"][i] == pytest.approx(fig["saturation_time"], abs=1e-12)


@pytest.mark.parametrize("controller", ["pd-gravity", "computed-torque"])
def test_model_based_runs_with_a_trapezoid_equal_their_sequential_twins(controller):
    study = Study(ARM, duration=0.5, q1=Q1, controller=controller, trajectory="trapezoidal",
                  fixed={"a_max": 20.0})  # fmt: skip
    sets = [{"bandwidth": 10.0, "v_max": 1.5, "payload": 5.0, "model_payload": 2.0},
            {"bandwidth": 15.0, "v_max": [2.0, 1.0], "payload": 0.0}]  # fmt: skip
    table, runs = sweep(study, sets=sets, progress=False, keep_runs=True)
    robot = Robot.load(ARM)
    q0 = np.zeros(2)
    law = "pd" if controller == "pd-gravity" else "computed-torque"
    cls = control.PDGravity if controller == "pd-gravity" else control.ComputedTorque
    for i, p in enumerate(sets):
        gains = control.default_gains(robot, q0, law, 1e-3, bandwidth=p["bandwidth"])
        model = control.with_payload(robot, p["model_payload"]) if "model_payload" in p else robot
        plant = control.with_payload(robot, p["payload"]) if p["payload"] else robot
        seq = simulate(
            plant, duration=0.5, trajectory=Trapezoidal(q0, Q1, p["v_max"], 20.0),
            controller=cls(model, gains.Kp, gains.Kd), progress=False,
        )  # fmt: skip
        for name in ("q", "tau", "q_ref"):
            assert_close(getattr(runs[i], name), getattr(seq, name), atol=1e-9, what=name)
        assert table["max_error"][i] == pytest.approx(np.abs(seq.error).max(), rel=1e-9)


def test_a_delta_run_with_expressions_equals_its_sequential_twin():
    # a Delta runs one by one through simulate(); q1 one value for every arm
    study = Study("rl5_delta", duration=0.05, q1="20 deg", move_time=0.05,
                  fixed={"bandwidth": 20.0, "tau_max": 400.0})  # fmt: skip
    table, runs = sweep(study, sets=[{"payload": 1.0}], progress=False, keep_runs=True)
    delta = Delta.load("rl5_delta")
    q0 = delta.home()
    g = control.default_gains(delta, q0, "pid", 1e-3, bandwidth=20.0)
    seq = simulate(
        delta.plant(payload=1.0), duration=0.05, q0=q0,
        trajectory=Quintic(q0, np.full(3, math.radians(20.0)), 0.05),
        controller=control.PID(g.Kp, g.Ki, g.Kd, tau_max=400.0),
        actuator=control.Actuator(400.0), progress=False,
    )  # fmt: skip
    assert_close(runs[0].q, seq.q, atol=0.0, what="q")  # the same calls: bitwise
    assert table["peak_tau"][0] == np.abs(seq.tau).max()
