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
