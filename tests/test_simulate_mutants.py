"""Simulation paths no other test runs, each against a hand computation (issue 10).

The plant is a horizontal planar RR arm (gravity along -z, joint axes z: no gravity torque) of
0.6 m + 0.4 m, so a held torque accelerates it and nothing else does.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.control import Encoder
from pinmodel.errors import InputError, PinmodelError
from pinmodel.robot import Robot
from pinmodel.simulate import load_result, simulate

_INERTIAL = (
    '<inertial><origin xyz="{x} 0 0"/><mass value="{m}"/>'
    '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
)


def _rr(
    joint1: str = "revolute", limits2: tuple[float, float] = (-0.2, 0.2), damping2: float = 0.0
) -> Robot:
    lim1 = '<limit lower="-3" upper="3" effort="10" velocity="5"/>' if joint1 == "revolute" else ""
    text = f"""<robot name="rr">
  <link name="base"/>
  <link name="l1">{_INERTIAL.format(x=0.3, m=2.0)}</link>
  <link name="l2">{_INERTIAL.format(x=0.2, m=1.0)}</link>
  <link name="tool"/>
  <joint name="j1" type="{joint1}"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/>{lim1}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.6 0 0"/><axis xyz="0 0 1"/><dynamics damping="{damping2}"/>
    <limit lower="{limits2[0]}" upper="{limits2[1]}" effort="10" velocity="5"/></joint>
  <joint name="j3" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.4 0 0"/></joint>
</robot>"""
    return Robot.from_urdf_string(text, ee="tool")


class _Recorder:
    """A controller that records what it is given and returns a held torque."""

    def __init__(self, tau):
        self.tau = np.asarray(tau, dtype=np.float64)
        self.calls: list[tuple[float, np.ndarray, np.ndarray]] = []

    def reset(self, dt=None):
        self.calls.clear()

    def __call__(self, t, q, qd, q_d, qd_d, qdd_d):
        self.calls.append((t, np.array(q), np.array(qd)))
        return self.tau


def test_encoder_velocity_is_the_backward_difference_over_the_control_period():
    """With an encoder and no estimator, qd_m = (q_m,k - q_m,k-1) / control_dt, control_dt > dt."""
    robot = _rr(limits2=(-3.0, 3.0))
    dt, control_dt, cpr = 1e-3, 4e-3, 4096
    ctrl = _Recorder([0.8, -0.5])
    res = simulate(
        robot,
        duration=0.2,
        dt=dt,
        controller=ctrl,
        encoder=Encoder(cpr),
        control_dt=control_dt,
        check_step=False,
    )
    times = np.array([c[0] for c in ctrl.calls])
    assert_close(times, np.arange(len(times)) * control_dt, 1e-12, what="control instants")
    assert len(times) == 51  # t = 0, 4 ms, ..., 200 ms
    resolution = 2 * np.pi / cpr
    Q_sampled = res.q[::4]  # the state at the control instants
    q_m_expected = np.round(Q_sampled / resolution) * resolution
    q_m = np.array([c[1] for c in ctrl.calls])
    assert_close(q_m, q_m_expected, 1e-12, what="q_m")
    qd_m = np.array([c[2] for c in ctrl.calls])
    assert_close(qd_m[0], np.zeros(2), 0.0, what="first estimate (no previous sample)")
    expected = np.diff(q_m_expected, axis=0) / control_dt
    assert_close(qd_m[1:], expected, 1e-9, what="backward difference")
    # and the estimate follows the true velocity to a count per period (plus the lag)
    assert np.abs(qd_m[-1] - res.qd[-1]).max() < resolution / control_dt + 0.05
    assert np.abs(res.qd[-1]).min() > 0.5  # it did move


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_clamp_holds_the_joint_and_zeroes_its_velocity(sign):
    robot = _rr()
    tau = np.array([0.0, 0.3 * sign])
    res = simulate(
        robot,
        duration=0.5,
        dt=1e-3,
        torque=lambda t, q, qd: tau,
        limits="clamp",
        check_step=False,
    )
    limit = 0.2 * sign
    hit = np.flatnonzero(np.abs(res.q[:, 1]) >= 0.2)
    assert hit.size > 100, "the joint reaches its limit well before the end"
    first = hit[0]
    assert np.all(res.q[first:, 1] == limit), "held exactly at the limit"
    assert np.all(res.qd[first:, 1] == 0.0), "its velocity is reset at each clamp"
    assert np.all(np.abs(res.q[:first, 1]) < 0.2)
    assert [e["joint"] for e in res.meta["limit_events"]] == ["j2"]
    # before the limit the arm starts from rest under a held torque: as a check of the plant,
    # joint 2 covers 0.2 rad in about sqrt(2 * 0.2 / |qdd_2(0)|)
    qdd0 = robot.forward_dynamics(np.zeros(2), np.zeros(2), tau)
    t_hit = np.sqrt(2 * 0.2 / abs(qdd0[1]))
    assert abs(res.t[first] - t_hit) < 0.2 * t_hit
    # the reported run crosses the limit instead (the clamp is what holds it)
    free = simulate(robot, duration=0.5, dt=1e-3, torque=lambda t, q, qd: tau, check_step=False)
    assert np.abs(free.q[-1, 1]) > 0.3


def test_clamp_leaves_a_continuous_joint_free():
    """A continuous joint has no limit: past +-pi, clamp runs exactly as report does."""
    robot = _rr("continuous", limits2=(-3.0, 3.0))
    tau = np.array([5.0, 0.0])
    runs = [
        simulate(
            robot,
            duration=1.2,
            dt=1e-3,
            torque=lambda t, q, qd: tau,
            limits=mode,
            check_step=False,
        )
        for mode in ("clamp", "report")
    ]
    assert runs[0].q[-1, 0] > np.pi  # past the [-pi, pi] range of the sampler
    assert_close(runs[0].q, runs[1].q, 0.0, what="q, clamp vs report")
    assert_close(runs[0].qd, runs[1].qd, 0.0, what="qd, clamp vs report")
    assert runs[0].meta["limit_events"] == []


def test_equal_limits_hold_the_joint_under_clamp():
    """lower == upper: clamp holds the joint at that value with zero velocity."""
    robot = _rr(limits2=(0.3, 0.3))
    tau = np.array([0.5, 0.0])
    res = simulate(
        robot,
        duration=0.1,
        dt=1e-3,
        q0=[0.0, 0.3],
        torque=lambda t, q, qd: tau,
        limits="clamp",
        check_step=False,
    )
    assert np.all(res.q[:, 1] == 0.3)
    assert np.all(res.qd[:, 1] == 0.0)
    assert res.meta["limit_events"][0]["joint"] == "j2"
    stopped = simulate(
        robot,
        duration=0.1,
        dt=1e-3,
        q0=[0.0, 0.3],
        torque=lambda t, q, qd: tau,
        limits="stop",
        check_step=False,
    )
    assert stopped.meta["stop_reason"] == "limits"
    assert len(stopped.t) == 1


# -- the result file -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def run():
    robot = _rr(limits2=(-3.0, 3.0))
    return robot, simulate(
        robot, duration=0.01, dt=1e-3, torque=lambda t, q, qd: np.array([0.1, 0.0])
    )


def test_result_round_trip_and_refusals(run, tmp_path):
    robot, res = run
    with pytest.raises(InputError, match=r"x\.txt: a simulation result is saved as \.npz"):
        res.save(tmp_path / "x.txt")
    path = res.save(tmp_path / "r.npz")
    back = load_result(path, expect_robot=robot)
    for name in ("t", "q", "qd", "qdd", "tau", "tau_cmd", "q_ref", "qd_ref", "qdd_ref"):
        assert_close(getattr(back, name), getattr(res, name), 0.0, what=name)
    assert back.meta["robot"] == "rr"
    assert back.x is None
    with pytest.raises(PinmodelError, match="no such file"):
        load_result(tmp_path / "none.npz")
    arrays = {k: getattr(res, k) for k in ("t", "q", "qd", "qdd", "tau", "tau_cmd", "q_ref")}
    arrays |= {"qd_ref": res.qd_ref, "qdd_ref": res.qdd_ref}
    meta = np.array(json.dumps(res.meta))
    np.savez(tmp_path / "v2.npz", format_version=np.array(2), meta=meta, **arrays)
    with pytest.raises(PinmodelError, match="format_version 2, expected 1"):
        load_result(tmp_path / "v2.npz")
    short = {k: v for k, v in arrays.items() if k != "tau"}
    np.savez(tmp_path / "short.npz", format_version=np.array(1), meta=meta, **short)
    with pytest.raises(PinmodelError, match="no array 'tau'"):
        load_result(tmp_path / "short.npz")
    np.savez(tmp_path / "list.npz", format_version=np.array(1), meta=np.array("[1]"), **arrays)
    with pytest.raises(PinmodelError, match="meta is not a mapping"):
        load_result(tmp_path / "list.npz")
    bad = arrays | {"qd": res.qd[:-1]}
    np.savez(tmp_path / "bad.npz", format_version=np.array(1), meta=meta, **bad)
    with pytest.raises(PinmodelError, match=r"array 'qd' has shape \(10, 2\)"):
        load_result(tmp_path / "bad.npz")
    np.save(tmp_path / "one.npy", res.q)
    with pytest.raises(PinmodelError, match=r"not an \.npz written by pinmodel"):
        load_result(tmp_path / "one.npy")


def test_recorded_robot_is_checked(run, tmp_path):
    _, res = run
    path = res.save(tmp_path / "r.npz")
    other = Robot.from_dh("two_link_planar")  # n = 2 too, another name
    with pytest.raises(PinmodelError, match="recorded on robot 'rr', not 'two_link_planar'"):
        load_result(path, expect_robot=other)
    assert load_result(path, expect_robot=other, any_robot=True).n == 2
    three = Robot.from_dh("puma560")
    with pytest.raises(PinmodelError, match="q has 2 columns, but puma560 has 6 joints"):
        load_result(path, expect_robot=three, any_robot=True)

    class Renamed:
        name, n, joint_names = "rr", 2, ("a", "b")

    with pytest.raises(PinmodelError, match=r"recorded with joints \['j1', 'j2'\]"):
        load_result(path, expect_robot=Renamed())


def test_memory_estimate_in_the_refusal():
    """(duration/dt + 1) samples of 9 n + 1 float64, n = 2: 1001 * 19 * 8 B = 148.6 KiB, and
    (1e7 + 1) * 152 B = 1.416 GiB; the limits 2000 B = 1.95 KiB and 1000 B."""
    robot = _rr()
    with pytest.raises(InputError, match=r"take 149 KiB \(more than 1\.95 KiB\)"):
        simulate(robot, duration=1.0, dt=1e-3, max_bytes=2000, check_step=False)
    with pytest.raises(InputError, match=r"take 1\.42 GiB \(more than 1e\+03 B\)"):
        simulate(robot, duration=1e4, dt=1e-3, max_bytes=1000, check_step=False)


def test_byte_units():
    """Binary units, three significant digits; PiB is the last unit."""
    from pinmodel.simulate import _bytes

    cases = {
        1023.0: "1.02e+03 B",
        1024.0: "1 KiB",
        1024.0**2 * 3.5: "3.5 MiB",
        1024.0**3: "1 GiB",
        1024.0**4 * 7.28: "7.28 TiB",
        1024.0**5 * 2: "2 PiB",
        1024.0**6 * 3: "3.07e+03 PiB",
    }
    for size, text in cases.items():
        assert _bytes(size) == text, (size, _bytes(size))


def test_recorded_robot_messages_give_the_hint(run, tmp_path):
    _, res = run
    path = res.save(tmp_path / "r.npz")
    hint = " (use --any-robot / any_robot=True to play it anyway)"
    with pytest.raises(PinmodelError) as info:
        load_result(path, expect_robot=Robot.from_dh("two_link_planar"))
    assert str(info.value).endswith("not 'two_link_planar'" + hint)

    class Unnamed:  # no joint_names: only the robot's name is checked
        name, n = "rr", 2

    assert load_result(path, expect_robot=Unnamed()).n == 2


def test_plot_shows_each_joint(tmp_path):
    """One row per joint: the applied (and commanded) torque, and the error q_ref - q."""
    import matplotlib

    matplotlib.use("Agg")
    from pinmodel.control import Actuator

    robot = _rr(limits2=(-3.0, 3.0))
    res = simulate(
        robot,
        duration=0.02,
        dt=1e-3,
        torque=lambda t, q, qd: np.array([0.5, -0.2]),
        actuator=Actuator(tau_max=0.3),
        check_step=False,
    )
    fig = res.plot(tmp_path / "run.png", title="my run")
    assert (tmp_path / "run.png").stat().st_size > 1000
    axes = np.array(fig.axes).reshape(2, 2)
    assert fig._suptitle.get_text() == "my run"
    assert axes[0, 0].get_title() == "joint torques"
    assert axes[0, 1].get_title() == "tracking errors q_ref - q"
    assert axes[1, 0].get_xlabel() == "t [s]"
    assert axes[1, 1].get_xlabel() == "t [s]"
    for j in range(2):
        assert axes[j, 0].get_ylabel() == f"tau{j + 1} [N m]"
        assert axes[j, 1].get_ylabel() == f"e{j + 1} [rad]"
        applied, *commanded = axes[j, 0].get_lines()
        assert_close(applied.get_xdata(), res.t, 0.0, what="t")
        assert axes[j, 0].get_shared_x_axes().joined(axes[j, 0], axes[0, 1])
        assert_close(applied.get_ydata(), np.clip(res.tau_cmd[:, j], -0.3, 0.3), 0.0)
        if j == 0:  # saturated: the command is drawn too
            assert_close(commanded[0].get_ydata(), [0.5] * len(res.t), 0.0, what="commanded")
            assert_close(commanded[0].get_xdata(), res.t, 0.0, what="t of the command")
        else:
            assert commanded == []
        (error,) = axes[j, 1].get_lines()
        assert_close(error.get_ydata(), res.q_ref[:, j] - res.q[:, j], 0.0, what="error")
        assert_close(error.get_xdata(), res.t, 0.0, what="t of the error")
    labels = [t.get_text() for t in axes[0, 0].get_legend().get_texts()]
    assert labels == ["applied", "commanded"]
    plain = simulate(robot, duration=0.01, dt=1e-3, check_step=False)
    assert plain.plot()._suptitle.get_text() == "rr"
    plain.meta["title"] = "from meta"
    assert plain.plot()._suptitle.get_text() == "from meta"
    del plain.meta["title"], plain.meta["robot"]
    assert plain.plot()._suptitle.get_text() == "simulation"
    one = Robot.from_urdf_string(robot.urdf, ee="tool", locked={"j1": 0.0})
    fig_one = simulate(one, duration=0.01, dt=1e-3, check_step=False).plot()
    assert len(fig_one.axes) == 2
    assert fig_one.axes[0].get_xlabel() == "t [s]"
    plain = simulate(robot, duration=0.01, dt=1e-3, check_step=False).plot()
    assert np.array(plain.axes).reshape(2, 2)[0, 0].get_legend() is None
    import matplotlib.pyplot as plt

    plt.close("all")


def test_load_result_checks_q_and_converts_to_float(run, tmp_path):
    robot, res = run
    arrays = {k: getattr(res, k) for k in ("t", "q", "qd", "qdd", "tau", "tau_cmd", "q_ref")}
    arrays |= {"qd_ref": res.qd_ref, "qdd_ref": res.qdd_ref}
    meta = np.array(json.dumps(res.meta))
    np.savez(
        tmp_path / "badq.npz", format_version=np.array(1), meta=meta, **arrays | {"q": res.q[0]}
    )
    with pytest.raises(PinmodelError, match=r"array 'q' has shape \(2,\)"):
        load_result(tmp_path / "badq.npz")
    ints = arrays | {"q": np.zeros((len(res.t), 2), dtype=np.int32)}
    np.savez(tmp_path / "ints.npz", format_version=np.array(1), meta=meta, **ints)
    back = load_result(tmp_path / "ints.npz")
    assert back.q.dtype == np.float64
    path = res.save(tmp_path / "r.npz")
    with pytest.raises(PinmodelError) as info:
        load_result(path, expect_robot=Robot.from_dh("two_link_planar"))
    assert str(info.value).startswith(f"{path}: recorded on robot 'rr'")
    with pytest.raises(InputError, match="any_robot"):
        load_result(path, expect_robot=robot, any_robot="yes")


def test_interactive_backend_detection(monkeypatch):
    import sys

    from pinmodel.simulate import _interactive

    monkeypatch.delenv("MPLBACKEND", raising=False)
    monkeypatch.delitem(sys.modules, "ipykernel", raising=False)
    assert _interactive() is False
    monkeypatch.setenv("MPLBACKEND", "Agg")
    assert _interactive() is True
    monkeypatch.delenv("MPLBACKEND")
    monkeypatch.setitem(sys.modules, "ipykernel", object())
    assert _interactive() is True


def test_closed_chain_arrays_and_meta_round_trip(run, tmp_path):
    """x, xd (a closed chain's tree coordinates) are saved and checked; meta values that JSON
    does not know are written as text."""
    from pathlib import Path

    from pinmodel.simulate import SimulationResult

    _, res = run
    N = len(res.t)
    arrays = {k: getattr(res, k) for k in ("t", "q", "qd", "qdd", "tau", "tau_cmd", "q_ref")}
    arrays |= {"qd_ref": res.qd_ref, "qdd_ref": res.qdd_ref}
    x, xd = np.arange(N * 4.0).reshape(N, 4), -np.arange(N * 4.0).reshape(N, 4)
    meta = dict(res.meta, where=Path("some/dir"))
    closed = SimulationResult(**arrays, meta=meta, x=x, xd=xd)
    back = load_result(closed.save(tmp_path / "c.npz"))
    assert_close(back.x, x, 0.0, what="x")
    assert_close(back.xd, xd, 0.0, what="xd")
    assert back.meta["where"] == "some/dir"
    half = SimulationResult(**arrays, meta=res.meta, x=x, xd=None)
    assert load_result(half.save(tmp_path / "h.npz")).x is None  # both or neither
    with np.load(tmp_path / "c.npz") as data:
        kept = {k: data[k] for k in data.files}
    for name in ("x", "xd"):
        np.savez(tmp_path / "bad.npz", **kept | {name: x[0]})
        with pytest.raises(PinmodelError, match=rf"array '{name}' has shape \(4,\)"):
            load_result(tmp_path / "bad.npz")
    with pytest.raises(InputError, match=r"^any_robot must be True or False; got 'yes'$"):
        load_result(tmp_path / "c.npz", expect_robot=_rr(), any_robot="yes")


def test_adaptive_integrator_meets_its_tolerance():
    """One joint (j1 locked), inertia I = I_zz + m2 l2^2 = 0.05 kg m^2, viscous c = 0.5 N m s:
    I qdd + c qd = tau from rest gives q(t) = (tau/c) t - (tau I/c^2) (1 - exp(-c t / I))."""
    text_robot = _rr(limits2=(-30.0, 30.0), damping2=0.5)
    robot = Robot.from_urdf_string(text_robot.urdf, ee="tool", locked={"j1": 0.0})
    tau, inertia, c = 0.2, 0.05, 0.5
    res = simulate(
        robot,
        duration=0.5,
        dt=0.05,
        torque=lambda t, q, qd: np.array([tau]),
        integrator="adaptive",
        rtol=1e-10,
        atol=1e-12,
        check_step=False,
    )
    t = res.t
    q = tau / c * t - tau * inertia / c**2 * (1.0 - np.exp(-c * t / inertia))
    qd = tau / c * (1.0 - np.exp(-c * t / inertia))
    assert_close(res.q[:, 0], q, 1e-9, what="q, adaptive")
    assert_close(res.qd[:, 0], qd, 1e-9, what="qd, adaptive")
