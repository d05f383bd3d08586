"""The notes' control study on the Delta: the gain rule against the closed loop's poles, the
tabulated feed-forward against NumPy's interpolation, a Delta carrying a payload against
statics, and the study's torque noise against the quantisation noise it should have."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel import control
from pinmodel.delta import Delta, sizing
from pinmodel.delta.tracking import tracking_study
from pinmodel.errors import InputError


@pytest.mark.parametrize("law", ["pid", "pd", "computed-torque"])
def test_pole_placement_puts_every_pole_at_minus_omega(law: str) -> None:
    b = np.array([0.02, 1.5, 40.0])
    g = control.pole_placement(b, 12.5, law)
    w = 2 * math.pi * 12.5
    for i in range(3):
        if law == "pid":  # b s^3 + Kd s^2 + Kp s + Ki
            poly = [b[i], g.Kd[i], g.Kp[i], g.Ki[i]]
        elif law == "pd":  # b s^2 + Kd s + Kp
            poly = [b[i], g.Kd[i], g.Kp[i]]
        else:  # s^2 + Kd s + Kp: the loop of qdd = y
            poly = [1.0, g.Kd[i], g.Kp[i]]
        roots = np.roots(poly)
        # a multiple root: its numerical spread is ~ eps^(1/multiplicity)
        assert_close(roots.real, -w, atol=1e-3 * w, what=f"{law} poles, joint {i}")
        assert_close(roots.imag, 0.0, atol=1e-3 * w, what=f"{law} poles, joint {i}")
    assert "12.5 Hz" in g.describe()
    assert control.pole_placement(2.0, 1.0, "pd", n=4).Kp.shape == (4,)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((1.0, 0.0), "bandwidth_hz"),
        ((1.0, -3.0), "bandwidth_hz"),
        ((-1.0, 3.0), "inertia must be positive"),
        ((1.0, 3.0, "lqr"), "law must be one of"),
    ],
)
def test_pole_placement_refuses_bad_input(args: tuple, message: str) -> None:
    with pytest.raises(InputError, match=message):
        control.pole_placement(*args)


def test_tabulated_feedforward_interpolates_and_holds() -> None:
    t = np.array([0.0, 0.1, 0.25, 0.4])
    tau = np.array([[0.0, 1.0], [1.0, -1.0], [4.0, 2.0], [-2.0, 0.5]])
    ff = control.TabulatedFeedforward(t, tau)
    z = np.zeros(2)
    for when in (0.0, 0.03, 0.1, 0.17, 0.33, 0.4):
        expected = [np.interp(when, t, tau[:, j]) for j in range(2)]
        assert_close(ff(when, z, z, z, z, z), expected, 1e-15, what=f"t = {when}")
    assert_close(ff(-1.0, z, z, z, z, z), tau[0], 0.0)
    assert_close(ff(9.0, z, z, z, z, z), tau[-1], 0.0)
    out = ff(0.2, z, z, z, z, z)
    out[:] = 99.0  # a fresh array: the table is untouched
    assert_close(ff(0.25, z, z, z, z, z), tau[2], 0.0)
    with pytest.raises(InputError, match="increasing"):
        control.TabulatedFeedforward([0.0, 0.2, 0.1], np.zeros((3, 2)))
    with pytest.raises(InputError, match="shape"):
        control.TabulatedFeedforward([0.0, 0.2], np.zeros((3, 2)))


def test_a_delta_with_a_payload_holds_it_by_statics() -> None:
    d = Delta.load("clavel_delta")
    loaded = control.with_payload(d, 0.5)
    assert loaded.masses.platform_mass == pytest.approx(d.masses.platform_mass + 0.5)
    assert d.masses.platform_mass == pytest.approx(0.1)  # the original is unchanged
    th = d.igm(np.array([0.02, -0.01, -0.35]))
    # virtual work: 0.5 kg more at the platform needs J^T (0.5 m/s^2 g) more at the motors
    extra = loaded.g(th) - d.g(th)
    assert_close(extra, d.J(th).T @ (-0.5 * d.gravity), 1e-12, what="payload holding torque")
    with pytest.raises(InputError, match="no com/frame"):
        control.with_payload(d, 0.5, com=[0, 0, 0.01])


@pytest.fixture(scope="module")
def study():  # type: ignore[no-untyped-def]
    d = Delta.load("rl5_delta")
    return d, tracking_study(d, cycles=1, payloads=(1.0,))


def test_study_runs_the_notes_cases_and_measures_them(study) -> None:  # type: ignore[no-untyped-def]
    d, st = study
    assert [r.sensors for r in st.runs] == [
        "exact sensors",
        "32,000 counts/rev, 12-bit DAC",
        "320,000 counts/rev, 12-bit DAC",
        "320,000 counts/rev, 14-bit DAC",
    ]
    for r in st.runs:
        assert r.stopped is None
        assert r.result.meta["loop_residual_max"] < 1e-6
        assert r.result.meta["payload"] == 1.0
        # the figures, recomputed from the result by hand
        e = r.result.q_ref - r.result.q
        assert_close(r.error_peak, np.abs(e).max(axis=0), 0.0)
        p = np.array([d.dgm(q) for q in r.result.q[::50]])
        p_ref = np.array([d.dgm(q) for q in r.result.q_ref[::50]])
        assert np.linalg.norm(p - p_ref, axis=1).max() <= r.platform_error_peak + 1e-15
    exact = st.run(counts_per_rev=None, dac_bits=None, payload=1.0)
    assert not exact.tau_noise.any()
    # tracking: the PID with the a-priori torque follows a 15 g / 30 g cycle within a few mm
    assert exact.platform_error_peak < 3e-3
    # the tracking error is the controller's, not the sensors': they add < 1 % of it
    for r in st.runs[1:]:
        assert r.error_noise.max() < 0.01 * exact.error_peak.max()
    assert "32,000 counts/rev" in st.table()
    with pytest.raises(InputError, match="the runs are"):
        st.run(counts_per_rev=1000, dac_bits=12, payload=1.0)


def test_study_torque_noise_is_the_quantisation_noise(study) -> None:  # type: ignore[no-untyped-def]
    d, st = study
    g = st.gains["pid"]
    noise = []
    for cpr, bits in ((32_000, 12), (320_000, 12), (320_000, 14)):
        dq = 2 * math.pi / (d.masses.gear_ratio * cpr)  # the encoder on the motor shaft
        lsb = 2 * st.full_scale / 2**bits
        # uniform quantisation errors of variance step^2 / 12: the position error through
        # K_P, the backward-difference velocity (two independent errors over dt) through K_D,
        # and the DAC's own rounding
        predicted = np.sqrt((g.Kp * dq) ** 2 / 12 + (g.Kd * dq / st.dt) ** 2 / 6 + lsb**2 / 12)
        measured = st.run(counts_per_rev=cpr, dac_bits=bits, payload=1.0).tau_noise
        ratio = measured / predicted
        assert np.all((ratio > 0.9) & (ratio < 1.6)), (cpr, bits, measured, predicted)
        noise.append(measured.max())
    # the notes' comparison: a finer encoder, then a finer DAC, each lowers the torque noise
    assert noise[0] > 2 * noise[1] > 2 * noise[2] / 1.5


def test_computed_torque_on_the_delta_tracks_with_its_model() -> None:
    d = Delta.load("clavel_delta")
    cycle = sizing.plan_cycle(d, travel=0.1, lift=0.02, loaded_g=3, unloaded_g=5, cycle_hz=2)
    st = tracking_study(
        d, cycle, cycles=1, payloads=(0.2,), controllers=("computed-torque",),
        sensors=[(320_000, 14)], bandwidth_hz=10.0,
    )  # fmt: skip
    exact, quantised = st.runs
    assert exact.controller == "computed-torque"
    assert exact.stopped is None
    assert exact.platform_error_peak < 1e-3
    assert quantised.error_noise.max() < 0.05 * exact.error_peak.max()


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"cycles": 0}, "cycles must be an integer >= 1"),
        ({"controllers": ("lqr",)}, "controllers must be among"),
        ({"sensors": [(32000,)]}, r"\(counts_per_rev, dac_bits\)"),
        ({"sensors": []}, "at least one"),
        ({"payloads": (-1.0,)}, "payload must be a finite mass"),
        ({"bandwidth_hz": float("nan")}, "bandwidth_hz"),
        ({"encoder_on": "belt"}, "encoder_on must be one of"),
        ({"full_scale": -5.0}, "full_scale must be positive"),
    ],
)
def test_study_refuses_bad_settings(kw: dict, message: str) -> None:
    d = Delta.load("clavel_delta")
    with pytest.raises(InputError, match=message):
        tracking_study(d, **kw)


def test_cli_computed_torque_with_the_payload_in_its_model(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    from pinmodel.cli import main
    from pinmodel.simulate import load_result

    errors = []
    for known in ("0", "0.5"):
        out = tmp_path / f"known_{known}.npz"
        code = main([
            "simulate", "clavel_delta", "--duration", "1.0", "--controller", "computed-torque",
            "--payload", "0.5", "--model-payload", known, "-o", str(out),
        ])  # fmt: skip
        assert code == 0, capsys.readouterr().err
        res = load_result(out)
        assert res.meta["payload"] == 0.5
        errors.append(np.abs(res.error[-50:]).max())
    # holding still: the unknown 0.5 kg leaves the PD part the steady error
    # e = (K_P B_model)^-1 J^T m g (the model's B, without it); the known one none (the model
    # is then the plant)
    d = Delta.load("clavel_delta")
    th = d.home()
    steady = np.linalg.solve(d.B(th), d.J(th).T @ (-0.5 * d.gravity)) / 400.0
    assert errors[0] == pytest.approx(np.abs(steady).max(), rel=0.05)
    assert errors[1] < 1e-3 * errors[0]
