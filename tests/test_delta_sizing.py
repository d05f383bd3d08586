"""The gear choice of the Delta's sizing study: the superposition tau_m = tau_L / k + k I_m
theta_dd against the multibody model rebuilt with each ratio, the RMS-optimal ratio against the
minimum it claims, and the verdicts against the ratings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.delta import Delta, MotorRatings, sizing
from pinmodel.errors import InputError


@pytest.fixture(scope="module")
def rl5():  # type: ignore[no-untyped-def]
    d = Delta.load("rl5_delta")
    return d, sizing.plan_cycle(d)


def test_each_ratio_equals_the_robot_rebuilt_with_it(rl5) -> None:  # type: ignore[no-untyped-def]
    d, cycle = rl5
    choice = sizing.gear_choice(d, [30.0, 55.0], cycle=cycle)
    for option in choice.options:
        k = option.gear_ratio
        # the rotor inside Pinocchio's model (armature k^2 I_m), the whole cycle recomputed
        geared = Delta._of(
            d.geometry, dataclasses.replace(d.masses, gear_ratio=k), d.name, d.source, d.ratings
        )
        full = sizing.size(geared, payload=1.0)
        assert_close(option.motor_torque_peak, full.motor_torque_peak, 1e-9, what=f"peak, k={k}")
        assert_close(option.motor_torque_rms, full.motor_torque_rms, 1e-9, what=f"RMS, k={k}")
        assert_close(option.motor_speed_peak, full.motor_speed_peak, 1e-9, what=f"speed, k={k}")
        assert_close(option.inertia_ratio, full.inertia_ratio, 0.02 * full.inertia_ratio.max())
    assert choice.options[0].fits is None  # the RL5 file rates no motor
    assert choice.best is choice.options[1]  # the lower RMS of the two


def test_the_rms_optimal_ratio_is_a_minimum(rl5) -> None:  # type: ignore[no-untyped-def]
    d, cycle = rl5
    k_opt = sizing.gear_choice(d, [55.0], cycle=cycle).rms_optimal_ratio
    for i in range(3):
        around = [k_opt[i] * 0.97, k_opt[i], k_opt[i] * 1.03]
        rms = [o.motor_torque_rms[i] for o in sizing.gear_choice(d, around, cycle=cycle).options]
        assert rms[1] < rms[0], (i, around, rms)
        assert rms[1] < rms[2], (i, around, rms)


def test_verdicts_follow_the_ratings(rl5) -> None:  # type: ignore[no-untyped-def]
    d, cycle = rl5
    motor = MotorRatings(peak_torque=25.0, rated_torque=9.0, max_speed=6000 * np.pi / 30)
    choice = sizing.gear_choice(d, [20, 40, 55, 70], cycle=cycle, ratings=motor)
    for o in choice.options:
        ok = (
            o.motor_torque_peak.max() <= 25.0
            and o.motor_torque_rms.max() <= 9.0
            and o.motor_speed_peak.max() <= 6000 * np.pi / 30
        )
        assert o.fits is bool(ok), o
    fitting = [o for o in choice.options if o.fits]
    assert choice.best is min(fitting, key=lambda o: o.motor_torque_rms.max())
    assert "<- best" in choice.table()
    tiny = MotorRatings(peak_torque=1.0)
    none = sizing.gear_choice(d, [20, 55], cycle=cycle, ratings=tiny)
    assert none.best is None
    assert "no ratio fits" in none.table()


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"ratios": []}, "one or more"),
        ({"ratios": [10, -1]}, "finite numbers > 0"),
        ({"ratios": ["x"]}, "must be numbers"),
        ({"ratios": [10], "rotor_inertia": 0.0}, "rotor_inertia"),
        ({"ratios": [10], "ratings": (1, 2)}, "MotorRatings"),
    ],
)
def test_gear_choice_refuses_bad_input(rl5, kw: dict, message: str) -> None:  # type: ignore[no-untyped-def]
    d, cycle = rl5
    with pytest.raises(InputError, match=message):
        sizing.gear_choice(d, cycle=cycle, **kw)


# -- the verdicts of size(): every rating met, each one exceeded, none given ---------------------
LAB = dict(
    arm_mass=0.3, arm_com=0.1, arm_inertia=1e-3, elbow_mass=0.05, forearm_mass=0.1,
    platform_mass=0.2, rotor_inertia=1e-5, gear_ratio=10.0,
)  # fmt: skip
CYCLE = dict(
    center=(0.0, 0.0, -0.55), travel=0.1, lift=0.02, loaded_g=3.0, unloaded_g=5.0,
    cycle_hz=1.0, sample_hz=100.0,
)  # fmt: skip


def rated(ratings: MotorRatings) -> Delta:
    return Delta(0.2, 0.05, 0.25, 0.6, ratings=ratings, **LAB)  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def needs() -> tuple[float, float, float]:
    """What the cycle asks of the motor, from the arm motion and torques themselves: max |tau|
    / k_r, the RMS of tau / k_r (trapezoidal rule, as the figures are defined), k_r max
    |theta_d| (motor side, ideal gear)."""
    d = rated(MotorRatings())
    cycle = sizing.plan_cycle(d, **CYCLE)  # type: ignore[arg-type]
    tau = np.empty_like(cycle.theta)
    for mask, m in ((cycle.loaded, 0.5), (~cycle.loaded, 0.0)):
        tau[mask] = d.inverse_dynamics(
            cycle.theta[mask], cycle.theta_d[mask], cycle.theta_dd[mask], payload=m
        )
    rms = np.sqrt(np.trapezoid(tau**2, cycle.t, axis=0) / cycle.period)
    return (
        float(np.abs(tau).max() / 10.0),
        float(rms.max() / 10.0),
        float(10.0 * np.abs(cycle.theta_d).max()),
    )


def test_without_ratings_a_sizing_judges_nothing(needs) -> None:  # type: ignore[no-untyped-def]
    s = sizing.size(rated(MotorRatings()), payload=0.5, **CYCLE)  # type: ignore[arg-type]
    assert s.fits is None
    assert s.verdicts == []
    peak, rms, speed = needs
    assert_close(s.motor_torque_peak.max(), peak, 1e-12 * peak, what="peak / k_r")
    assert_close(s.motor_torque_rms.max(), rms, 1e-9 * rms, what="RMS / k_r")
    assert_close(s.motor_speed_peak.max(), speed, 1e-12 * speed, what="k_r max |theta_d|")


def test_a_sizing_fits_only_when_every_rating_is_met(needs) -> None:  # type: ignore[no-untyped-def]
    peak, rms, speed = needs
    ample = dict(peak_torque=1.01 * peak, rated_torque=1.01 * rms, max_speed=1.01 * speed)
    s = sizing.size(rated(MotorRatings(**ample)), payload=0.5, **CYCLE)  # type: ignore[arg-type]
    assert s.fits is True
    assert len(s.verdicts) == 3
    assert all(v.endswith(": ok") for v in s.verdicts)
    # each rating alone just below its need; the peak between the RMS and the peak torque, so
    # that comparing the RMS torque with the peak rating would pass it
    for name, short in (
        ("peak_torque", 0.5 * (peak + rms)),
        ("rated_torque", 0.99 * rms),
        ("max_speed", 0.99 * speed),
    ):
        s = sizing.size(rated(MotorRatings(**{**ample, name: short})), payload=0.5, **CYCLE)  # type: ignore[arg-type]
        assert s.fits is False, name
        assert sum(v.endswith("EXCEEDED") for v in s.verdicts) == 1, s.verdicts
    # one rating given and met is a fit; the others are not judged
    s = sizing.size(rated(MotorRatings(max_speed=1.01 * speed)), payload=0.5, **CYCLE)  # type: ignore[arg-type]
    assert s.fits is True
    assert len(s.verdicts) == 1


@pytest.mark.parametrize("name", ["peak_torque", "rated_torque", "max_speed"])
def test_a_gear_option_fails_on_each_single_rating(rl5, name: str) -> None:  # type: ignore[no-untyped-def]
    d, cycle = rl5
    base = sizing.gear_choice(d, [55.0], cycle=cycle).options[0]
    need = {
        "peak_torque": base.motor_torque_peak.max(),
        "rated_torque": base.motor_torque_rms.max(),
        "max_speed": base.motor_speed_peak.max(),
    }
    ample = {k: 1.01 * v for k, v in need.items()}
    ok = sizing.gear_choice(d, [55.0], cycle=cycle, ratings=MotorRatings(**ample)).options[0]
    assert ok.fits is True
    assert ok.verdict == "ok"
    tight = MotorRatings(**{**ample, name: 0.99 * need[name]})
    option = sizing.gear_choice(d, [55.0], cycle=cycle, ratings=tight).options[0]
    assert option.fits is False
    label = {"peak_torque": "peak torque", "rated_torque": "rated torque", "max_speed": "speed"}
    assert option.verdict == f"exceeds {label[name]}"


@pytest.mark.parametrize("cycle_hz", [0, 0.0, -1.0, float("nan")])
def test_a_zero_or_bad_cycle_rate_is_refused(cycle_hz: float) -> None:
    with pytest.raises(InputError, match=r"cycle_hz must be a finite number > 0, got"):
        sizing.size(rated(MotorRatings()), **{**CYCLE, "cycle_hz": cycle_hz})  # type: ignore[arg-type]
