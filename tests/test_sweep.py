"""Parameter sweeps (issue 12): the table's rows against runs built and simulated by hand,
the Dask result against the local one, sizing rows against the sizing itself, and the error
quality of the sweep file and of ``pinmodel sweep``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pinmodel import control
from pinmodel.cli import main
from pinmodel.delta import Delta
from pinmodel.delta import sizing as delta_sizing
from pinmodel.errors import InputError
from pinmodel.robot import Robot
from pinmodel.simulate import run_figures, simulate
from pinmodel.sweep import Study, _run_dask, grid, load_sweep, plot_sweep, run_sets, sweep
from pinmodel.trajectory import Quintic

Q1 = (0.5, -0.3, 0.4, 0.2, -0.2, 0.3)
STUDY = Study("puma560", duration=0.3, q1=Q1, move_time=0.25, fixed={"tau_max": 150.0})
GRID = {"counts_per_rev": [0, 32000], "dac_bits": [0, 12], "bandwidth": [10.0, 20.0]}


def _by_hand(params: dict) -> tuple:
    """One run of STUDY built from the documented meaning of each parameter, and its figures."""
    robot = Robot.load("puma560")
    q0 = np.zeros(6)
    gains = control.default_gains(robot, q0, "pid", 1e-3, bandwidth=params["bandwidth"])
    pid = control.PID(gains.Kp, gains.Ki, gains.Kd, tau_max=150.0, n=6)
    enc = est = None
    if params["counts_per_rev"]:
        enc = control.Encoder(params["counts_per_rev"], seed=0)
        est = control.VelocityEstimator()
    act = control.Actuator(tau_max=150.0, dac_bits=params["dac_bits"] or None)
    res = simulate(
        robot, duration=0.3, trajectory=Quintic(q0, np.array(Q1), 0.25), controller=pid,
        encoder=enc, velocity_estimator=est, actuator=act, progress=False,
    )  # fmt: skip
    return res, run_figures(res, 150.0)


def test_grid_is_every_combination_last_fastest():
    sets = grid(a=[1, 2], b=["x", "y", "z"])
    assert sets[:4] == [
        {"a": 1, "b": "x"},
        {"a": 1, "b": "y"},
        {"a": 1, "b": "z"},
        {"a": 2, "b": "x"},
    ]
    assert len(sets) == 6
    with pytest.raises(InputError, match="grid axis b is empty"):
        grid(a=[1], b=[])
    with pytest.raises(InputError, match="must be a list of values"):
        grid(a=3)


def test_rows_equal_runs_built_by_hand():
    table = sweep(STUDY, GRID, batch_size=3, progress=False)  # 3 batches: 3 + 3 + 2 runs
    assert list(table["run"]) == list(range(8))
    names = Robot.load("puma560").joint_names
    for i, params in enumerate(grid(**GRID)):
        res, fig = _by_hand(params)
        row = table.iloc[i]
        assert row["counts_per_rev"] == params["counts_per_rev"]
        assert row["status"] == "ok"
        assert bool(row["stable"])
        for key in ("peak_tau", "rms_tau", "max_error", "rms_error"):
            got = [row[f"{key}.{n}"] for n in names]
            np.testing.assert_allclose(got, fig[key], rtol=1e-12, atol=1e-15)
        assert row["max_error"] == pytest.approx(np.abs(res.error).max(), rel=1e-12)
        assert row["saturation_time"] == pytest.approx(fig["saturation_time"], abs=1e-12)
    # the grid's effects are real: coarser sensors, larger torque ripple
    exact = table[(table.counts_per_rev == 0) & (table.dac_bits == 0)]
    coarse = table[(table.counts_per_rev == 32000) & (table.dac_bits == 12)]
    assert (coarse["rms_tau.joint1"].to_numpy() > exact["rms_tau.joint1"].to_numpy()).all()


def test_batch_size_does_not_change_the_rows():
    a = sweep(STUDY, GRID, batch_size=8, progress=False)
    b = sweep(STUDY, GRID, batch_size=1, progress=False)
    pd.testing.assert_frame_equal(a, b)


def test_a_diverging_run_is_a_row_not_an_error():
    sets = [{"kp": 1e9, "kd": 0.0, "ki": 0.0}, {"bandwidth": 10.0}]
    study = Study("puma560", duration=0.3, q1=Q1)
    table = sweep(study, sets=sets, progress=False)
    assert table["status"].tolist() == ["diverged", "ok"]
    assert table["stable"].tolist() == [False, True]
    assert 0 < table["stopped_at"][0] < 0.3
    assert math.isnan(table["stopped_at"][1])
    assert math.isnan(table["bandwidth"][0])
    assert table["kp"][0] == 1e9


def test_a_set_that_cannot_be_built_is_refused_before_any_run():
    with pytest.raises(InputError) as info:
        run_sets(STUDY, [{"bandwidth": 10.0}, {"kp": [1.0, 2.0]}])
    assert str(info.value) == (
        "run 1 (kp=[1.0, 2.0]): kp has 2 values, but puma560 has 6 joints: expected a finite "
        "number >= 0 or a list of 6, one per joint [N m/rad]"
    )


def test_payload_and_model_payload_change_the_runs():
    study = Study("puma560", duration=0.2, q1=Q1, controller="computed-torque")
    table = sweep(study, {"payload": [0.0, 2.0], "model_payload": [0.0, 2.0]}, progress=False)
    err = table.set_index(["payload", "model_payload"])["max_error"]
    # a model that knows the payload tracks better than one that does not
    assert err[(2.0, 2.0)] < err[(2.0, 0.0)]
    assert err[(0.0, 0.0)] < err[(0.0, 2.0)]


def test_dask_local_cluster_equals_the_local_run():
    local = sweep(STUDY, GRID, batch_size=3, progress=False)
    on_dask = sweep(STUDY, GRID, batch_size=3, workers=2, progress=False)
    pd.testing.assert_frame_equal(local, on_dask)


def test_a_failed_dask_task_is_reported_in_its_rows(tmp_path):
    missing = Study(str(tmp_path / "gone.toml"), duration=0.1)
    rows = _run_dask(missing, [[{}], [{}, {}]], 1, 2, None, 1, False)
    assert len(rows) == 3
    for row in rows:
        assert row["status"].startswith("error: task failed after 1 retries: NotFoundError")
        assert "gone.toml" in row["status"]


def test_sizing_rows_equal_the_sizing():
    study = Study("rl5_delta", kind="sizing")
    sets = grid(cycle_hz=[1.0, 3.5, 40.0], loaded_g=[5.0, 15.0])
    table = sweep(study, sets=sets, progress=False)
    delta = Delta.load("rl5_delta")
    for i, params in enumerate(sets):
        row = table.iloc[i]
        if params["cycle_hz"] == 40.0:  # no law makes a 25 ms cycle at these accelerations
            assert row["status"].startswith("infeasible: a quintic stroke pair takes")
            continue
        ref = delta_sizing.size(delta, payload=1.0, **params)
        assert row["status"] == "ok"
        assert row["motor_torque_peak"] == pytest.approx(ref.motor_torque_peak.max(), rel=1e-12)
        assert row["rms_tau"] == pytest.approx(ref.tau_rms.max(), rel=1e-12)
        assert row["period"] == pytest.approx(1.0 / params["cycle_hz"])


def test_delta_tracking_runs_one_by_one_and_equal_simulate():
    study = Study("rl5_delta", duration=0.05, controller="pid", fixed={"bandwidth": 20.0})
    table = sweep(study, sets=[{"payload": 0.0}, {"payload": 1.0}], progress=False)
    delta = Delta.load("rl5_delta")
    q0 = delta.home()
    for i, m in enumerate((0.0, 1.0)):
        g = control.default_gains(delta, q0, "pid", 1e-3, bandwidth=20.0)
        res = simulate(
            delta.plant(payload=m), duration=0.05, trajectory=Quintic(q0, q0, 0.05),
            controller=control.PID(g.Kp, g.Ki, g.Kd), progress=False,
        )  # fmt: skip
        fig = run_figures(res)
        for j, name in enumerate(delta.joint_names):
            assert table[f"peak_tau.{name}"][i] == pytest.approx(fig["peak_tau"][j], rel=1e-12)
    assert table["peak_tau"][1] > table["peak_tau"][0]  # the payload weighs


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"robot": 3}, "study robot must be a robot name or file"),
        ({"controller": "lqr"}, "study controller must be one of pid, pd-gravity"),
        ({"duration": -1.0}, r"study duration must be finite and > 0 \[s\]"),
        ({"q1": {"a": 1}}, "study q1 must be a list of numbers or angles"),
        ({"q1": "0;1"}, "study q1: unexpected character ';'"),
        ({"fixed": {"gain": 3}}, "study fixed: unknown parameter 'gain'; the parameters are"),
        ({"fixed": {"dac_bits": 12.5}}, "dac_bits must be a whole number"),
        ({"fixed": {"payload": -1}}, "payload must be >= 0"),
        ({"fixed": {"tau_max": [1, "x"]}}, "tau_max must be a finite number > 0 or a list"),
    ],
)
def test_study_errors(kwargs, message):
    args = {"robot": "puma560", **kwargs}
    with pytest.raises(InputError, match=message):
        Study(**args)


def test_sweep_argument_errors():
    with pytest.raises(InputError, match="either a grid"):
        sweep(STUDY)
    with pytest.raises(InputError, match="give a list of parameter sets as sets="):
        sweep(STUDY, [{"payload": 1.0}])
    with pytest.raises(InputError, match=r"run 1 \(cpr=3\): unknown parameter 'cpr'"):
        sweep(STUDY, sets=[{}, {"cpr": 3}])
    with pytest.raises(InputError, match="batch_size must be a positive integer"):
        sweep(STUDY, sets=[{}], batch_size=0)
    with pytest.raises(InputError, match="either workers"):
        sweep(STUDY, sets=[{}], workers=2, scheduler="tcp://x:1")
    with pytest.raises(InputError, match="the list of parameter sets is empty"):
        sweep(STUDY, sets=[])
    with pytest.raises(InputError, match="puma560 is a serial robot"):
        sweep(Study("puma560", kind="sizing"), sets=[{"cycle_hz": 2.0}])


SWEEP_FILE = """
[study]
duration = 0.2
q1 = [0.5, -0.3, 0.4, 0.2, -0.2, 0.3]
[fixed]
tau_max = 150.0
[grid]
counts_per_rev = [32000, 320000]
dac_bits = [12, 14]
"""


def test_sweep_file_reads_study_fixed_and_grid(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SWEEP_FILE)
    study, sets = load_sweep(path, "puma560")
    assert study.duration == 0.2
    assert study.q1 == Q1
    assert study.fixed == {"tau_max": 150.0}
    assert sets == grid(counts_per_rev=[32000, 320000], dac_bits=[12, 14])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[study]\nduration = 1\n[grid]\nx = [1]\n", "unknown parameter 'x'"),
        ("[stdy]\n", "unknown section 'stdy'"),
        ("[study]\nduraton = 1\n[grid]\npayload = [1]\n", "unknown setting 'duraton'"),
        ("[study]\nduration = 'long'\n[grid]\npayload = [1]\n", "study duration must be a number"),
        ("[grid]\npayload = 1\n", r"\[grid\] payload must be a non-empty list of values"),
        ("[grid]\npayload = [1]\n[[sets]]\npayload = 1\n", "either a \\[grid\\]"),
        ("[study]\n", "either a \\[grid\\]"),
        ("[grid\n", "not valid TOML"),
        ("[[sets]]\npayload = 'x'\n", r"\[\[sets\]\] run 0 \(payload='x'\): payload must be a"),
    ],
)
def test_sweep_file_errors(tmp_path, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=message):
        load_sweep(path, "puma560")


def test_cli_sweep_writes_parquet_csv_and_plot(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP_FILE)
    out = tmp_path / "r.parquet"
    plot = tmp_path / "r.png"
    assert (
        main(["sweep", "puma560", "--config", str(cfg), "-o", str(out), "--plot", str(plot)]) == 0
    )
    printed = capsys.readouterr().out
    assert "swept 4 runs of puma560 (tracking)" in printed
    assert "ok 4, not ok 0" in printed
    table = pd.read_parquet(out)
    assert len(table) == 4
    assert plot.stat().st_size > 0
    assert '"duration": 0.2' in table.attrs["pinmodel_study"]
    csv = tmp_path / "r.csv"
    assert main(["sweep", "puma560", "--config", str(cfg), "-o", str(csv)]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(csv), table, check_dtype=False)
    fig = plot_sweep(table)
    assert fig.axes[0].get_xlabel() == "counts_per_rev"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["-o", "r.txt"], "as .parquet or .csv"),
        (["-o", "nodir/r.csv"], "no such directory"),
        (["-o", "r.csv", "--plot", "p.bmp"], "format 'bmp' is not supported"),
        (["-o", "r.csv", "--batch-size", "0"], "--batch-size"),
    ],
)
def test_cli_sweep_errors_are_one_line(tmp_path, monkeypatch, capsys, extra, message):
    monkeypatch.chdir(tmp_path)
    cfg = Path("s.toml")
    cfg.write_text(SWEEP_FILE)
    code = main(["sweep", "puma560", "--config", str(cfg), *extra])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert message in err[-1]
    assert "Traceback" not in "".join(err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_keep_runs_returns_each_runs_series():
    sets = [{"counts_per_rev": 32000}, {"kp": [1.0] * 6}]
    table, runs = sweep(STUDY, sets=sets, keep_runs=True, progress=False)
    assert len(runs) == 2
    assert runs[1].q.shape == (301, 6)
    res, _ = _by_hand({"counts_per_rev": 32000, "dac_bits": 0, "bandwidth": 20.0})
    np.testing.assert_array_equal(runs[0].q, res.q)
    np.testing.assert_array_equal(runs[0].tau, res.tau)
    assert table["max_error"][0] == np.abs(res.error).max()
    with pytest.raises(InputError, match="keep_runs must be True or False"):
        sweep(STUDY, sets=sets, keep_runs="yes")
