"""A sweep refuses a run that cannot run before the first run starts (issue 21).

Each refusal is one InputError whose whole text is pinned: it names the file and section (or
the argument), the run (its index and its own parameters), the parameter, what was expected
and what came. A sweep of many good runs and one bad one runs nothing (the simulators are
replaced by a trap). A grid too large is refused from its axis lengths, before it is built; a
malformed scheduler address before any connection, an unreachable one in one line.
"""

from __future__ import annotations

import time

import pytest

import pinmodel.batch
import pinmodel.simulate
from pinmodel import sweep as sw
from pinmodel.errors import InputError, PinmodelError
from pinmodel.sweep import MAX_RUNS, Study, grid, load_sweep, run_sets, sweep

ARM = "two_link_planar"
STUDY = Study(ARM, duration=0.05, q1=(0.3, 0.2))
PARAMS = (
    "a_max, anti_windup, bandwidth, counts_per_rev, dac_bits, encoder_gear, full_scale, kd, "
    "ki, kp, model_payload, move_time, noise_std, payload, seed, tau_max, v_max, "
    "velocity_cutoff"
)


@pytest.fixture
def no_run(monkeypatch):
    """Any simulation fails the test: the refusals come before the first run."""

    def trap(*args, **kwargs):
        raise AssertionError("a run started")

    monkeypatch.setattr(pinmodel.batch, "simulate_batch", trap)
    monkeypatch.setattr(pinmodel.simulate, "simulate", trap)


def _refused(call, message: str, kind: type[Exception] = InputError) -> None:
    with pytest.raises(kind) as info:
        call()
    assert str(info.value) == message


# -- through the API --------------------------------------------------------------------------
API_CASES = [
    pytest.param(
        STUDY,
        None,
        [{}, {}, {"kp": [1.0, 2.0, 3.0]}],
        "run 2 (kp=[1.0, 2.0, 3.0]): kp has 3 values, but two_link_planar has 2 joints: "
        "expected a finite number >= 0 or a list of 2, one per joint [N m/rad]",
        id="per-joint length",
    ),
    pytest.param(
        STUDY,
        {"tau_max": [10.0, 0.0]},
        None,
        "grid run 1 (tau_max=0.0): tau_max must be a finite number > 0 or a list of 2, one per "
        "joint [N m]; got 0.0",
        id="range",
    ),
    pytest.param(
        STUDY,
        {"bandwidth": [10.0, "fast"]},
        None,
        "grid run 1 (bandwidth='fast'): bandwidth must be a finite number [rad/s]; got 'fast'",
        id="type",
    ),
    pytest.param(
        STUDY,
        None,
        [{"counts_per_rev": 1000.5}],
        "run 0 (counts_per_rev=1000.5): counts_per_rev must be a whole number >= 0 (0: exact "
        "positions); got 1000.5",
        id="whole number",
    ),
    pytest.param(
        STUDY,
        {"anti_windup": ["clamp", "nonee"]},
        None,
        "grid run 1 (anti_windup='nonee'): anti_windup must be one of clamp, back_calculation, "
        "none; got 'nonee' (did you mean 'none'?)",
        id="enumeration",
    ),
    pytest.param(
        STUDY,
        {"countsperrev": [1]},
        None,
        "grid: unknown parameter 'countsperrev' (did you mean 'counts_per_rev'?); the "
        f"parameters are {PARAMS}",
        id="unknown axis",
    ),
    pytest.param(
        STUDY,
        None,
        [{"payload": 1.0, "dacbits": 12}],
        "run 0 (payload=1.0, dacbits=12): unknown parameter 'dacbits' (did you mean "
        f"'dac_bits'?); the parameters are {PARAMS}",
        id="unknown in a set",
    ),
    pytest.param(
        STUDY,
        {"dac_bits": [0, 12]},
        None,
        "grid run 1 (dac_bits=12): dac_bits = 12 needs a full scale: give full_scale or "
        "tau_max [N m]",
        id="DAC without full scale",
    ),
    pytest.param(
        Study(ARM, q1=(0.3, 0.2), trajectory="trapezoidal"),
        {"a_max": [1.0]},
        None,
        "grid run 0 (a_max=1.0): the study's trajectory is 'trapezoidal': give v_max and a_max "
        "(fixed or in each run); this run has no v_max",
        id="trapezoid without v_max",
    ),
    pytest.param(
        Study(ARM, q1=(0.3, 0.2), trajectory="trapezoidal", fixed={"a_max": 1.0}),
        None,
        [{"v_max": 1.0}, {"v_max": 1.0, "move_time": 0.1}],
        "run 1 (v_max=1.0, move_time=0.1): the trapezoidal trajectory q0 -> q1: duration 0.1 s "
        "is too short: joint 0 needs at least 1.09545 s to move 0.3 with v_max = 1 and a_max = "
        "1 (a trapezoidal profile exists only for a_max >= 4 |q_f - q_i| / t_f^2 = 120, book "
        "sec. 4.2.1, and a cruise velocity <= v_max)",
        id="trapezoid too short",
    ),
    pytest.param(
        Study(ARM, fixed={"payload": 1.0}),
        {"payload": [0.0, 1.0]},
        None,
        "payload is in both study fixed and grid: give it in one of them (each run would take "
        "the grid's value)",
        id="fixed and grid",
    ),
    pytest.param(
        Study(ARM, move_time=0.5),
        None,
        [{}, {"move_time": 0.2}],
        "move_time is in both the study's settings and the runs (run 1): give it in one of them",
        id="study and run",
    ),
    pytest.param(
        Study(ARM, fixed={"noise_std": 1e-4}),
        {"counts_per_rev": [0]},
        None,
        "study fixed: noise_std has no effect: no run has an encoder (counts_per_rev > 0)",
        id="noise without encoder",
    ),
    pytest.param(
        Study(ARM, fixed={"counts_per_rev": 1000}),
        {"seed": [1, 2]},
        None,
        "grid: seed has no effect: no run has encoder noise (counts_per_rev > 0 and noise_std > 0)",
        id="seed without noise",
    ),
    pytest.param(
        Study(ARM, fixed={"tau_max": 10.0}),
        None,
        [{"full_scale": 20.0}],
        "run 0 (full_scale=20.0): full_scale has no effect: no run has a DAC (dac_bits > 0)",
        id="full scale without DAC",
    ),
    pytest.param(
        Study(ARM, fixed={"kp": 1.0, "kd": 1.0, "ki": 1.0}),
        {"bandwidth": [1.0, 2.0]},
        None,
        "grid: bandwidth has no effect: every run gives its own gains (kp, kd, ki), so none "
        "uses the default gains",
        id="bandwidth without default gains",
    ),
    pytest.param(
        Study(ARM, controller="pd-gravity"),
        {"ki": [1.0]},
        None,
        "grid: ki has no effect: it is a PID parameter, and the study's controller is 'pd-gravity'",
        id="ki without PID",
    ),
    pytest.param(
        STUDY,
        None,
        [{"model_payload": 1.0}],
        "run 0 (model_payload=1.0): model_payload has no effect: the PID uses no model "
        "(feedforward = 'none'): give the study feedforward = 'gravity' or 'inverse-dynamics', "
        "or a model-based controller",
        id="model payload without model",
    ),
    pytest.param(
        Study(ARM, controller="none"),
        {"tau_max": [1.0]},
        None,
        "grid: tau_max has no effect: the study has no controller (controller = 'none'): its "
        "runs have no gains, sensors or actuator",
        id="no controller",
    ),
    pytest.param(
        STUDY,
        {"v_max": [1.0]},
        None,
        "grid: v_max has no effect: it limits a trapezoidal trajectory, and the study's "
        "trajectory is 'quintic'",
        id="v_max without trapezoid",
    ),
    pytest.param(
        Study(ARM, q0=[1, 2, 3]),
        None,
        [{}],
        "study q0 has 3 values, but two_link_planar has 2 joints: give 2, or one value for every "
        "joint",
        id="q0 length",
    ),
    pytest.param(
        Study("puma560", q0="qk"),
        None,
        [{}],
        "study q0 'qk' is not one of puma560's configurations; its configurations are qz, qr, "
        "qs, qn",
        id="q0 name",
    ),
    pytest.param(
        Study("rl5_delta", kind="sizing"),
        {"cycle_hz": [3.5, 0.0]},
        None,
        "grid run 1 (cycle_hz=0.0): cycle_hz must be > 0 [Hz]; got 0.0",
        id="zero cycle rate",
    ),
    pytest.param(
        Study("rl5_delta", kind="sizing"),
        None,
        [{"timing": "quintc"}],
        "run 0 (timing='quintc'): timing must be one of cubic, quintic, trapezoidal; got "
        "'quintc' (did you mean 'quintic'?)",
        id="sizing enumeration",
    ),
]


@pytest.mark.parametrize(("study", "axes", "sets", "message"), API_CASES)
def test_a_bad_run_is_refused_before_any_run(no_run, study, axes, sets, message):
    if axes is not None:
        _refused(lambda: sweep(study, axes, progress=False), message)
    else:
        _refused(lambda: sweep(study, sets=sets, progress=False), message)


def test_run_sets_checks_its_batch_too(no_run):
    _refused(
        lambda: run_sets(STUDY, [{}, {"tau_max": -1.0}]),
        "run 1 (tau_max=-1.0): tau_max must be a finite number > 0 or a list of 2, one per "
        "joint [N m]; got -1.0",
    )


def test_a_parameter_some_runs_use_is_not_refused():
    # a grid mixes runs with and without an encoder: the noise is used by some of them
    study = Study(ARM, duration=0.02, fixed={"noise_std": 1e-4, "tau_max": 50.0})
    table = sweep(study, {"counts_per_rev": [0, 4000], "dac_bits": [0, 12]}, progress=False)
    assert table["status"].tolist() == ["ok"] * 4


# -- through a sweep file ---------------------------------------------------------------------
FILE_CASES = [
    pytest.param(
        "[fixed]\ntau_max = 10.0\n[grid]\ntau_max = [1.0, 2.0]\n",
        "tau_max is in both [fixed] and [grid]: give it in one of them (each run would take "
        "the grid's value)",
        id="fixed and grid",
    ),
    pytest.param(
        "[fixed]\ntau_max = 10.0\n[grid]\ndac_bits = [0, 12.5]\n",
        "[grid] run 1 (dac_bits=12.5): dac_bits must be a whole number from 0 to 53 (0: no "
        "DAC) [bits]; got 12.5",
        id="grid value",
    ),
    pytest.param(
        "[[sets]]\npayload = 1\n[[sets]]\npayload = -1\n",
        "[[sets]] run 1 (payload=-1): payload must be >= 0 [kg]; got -1",
        id="set value",
    ),
    pytest.param(
        "[fixed]\npayloda = 1\n[grid]\nbandwidth = [1.0]\n",
        f"[fixed] unknown parameter 'payloda' (did you mean 'payload'?); the parameters are "
        f"{PARAMS}",
        id="fixed unknown",
    ),
    pytest.param(
        "[study]\nmove_time = 0.5\n[[sets]]\nmove_time = 0.2\n",
        "move_time is in both [study] and [[sets]] (run 0): give it in one of them",
        id="study and set",
    ),
    pytest.param(
        "[study]\nmove_time = 0.5\n[grid]\nmove_time = [0.2]\n",
        "move_time is in both [study] and [grid]: give it in one of them",
        id="study and grid",
    ),
    pytest.param(
        "[fixed]\nnoise_std = 1e-4\n[grid]\ncounts_per_rev = [0]\n",
        "[fixed] noise_std has no effect: no run has an encoder (counts_per_rev > 0)",
        id="unused",
    ),
    pytest.param(
        "[grid]\nbandwidth = []\n",
        "[grid] bandwidth must be a non-empty list of values; got []",
        id="empty axis",
    ),
    pytest.param(
        "[study]\nq0 = ['10 deg', 'pi/']\n[grid]\nbandwidth = [1.0]\n",
        "study q0[1]: expression 'pi/' ends too early; expected a list of numbers or angles "
        "(0.5, 'pi/4', '30 deg'), one value for every joint, or the name of one of the "
        "robot's configurations",
        id="q0 expression",
    ),
]


@pytest.mark.parametrize(("text", "message"), FILE_CASES)
def test_a_bad_sweep_file_names_file_section_and_run(tmp_path, no_run, text, message):
    path = tmp_path / "s.toml"
    path.write_text(text)
    _refused(lambda: load_sweep(path, ARM), f"{path}: {message}")


def test_the_robots_checks_name_the_file_too(tmp_path, no_run):
    # load_sweep needs no robot: the joint count is checked by sweep, with the file's names
    path = tmp_path / "s.toml"
    path.write_text("[fixed]\ntau_max = 20.0\n[[sets]]\npayload = 1.0\n[[sets]]\nkp = [1, 2, 3]\n")
    study, sets = load_sweep(path, ARM)
    _refused(
        lambda: sweep(study, sets=sets, progress=False),
        f"{path}: [[sets]] run 1 (kp=[1, 2, 3]): kp has 3 values, but two_link_planar has 2 "
        "joints: expected a finite number >= 0 or a list of 2, one per joint [N m/rad]",
    )


# -- a grid too large -------------------------------------------------------------------------
def test_a_grid_too_large_is_refused_from_its_axis_lengths(tmp_path):
    axes = {"seed": list(range(1001)), "payload": [float(m) for m in range(1000)]}
    message = (
        "the grid has 1,001,000 runs (seed 1001 x payload 1000), more than the 1,000,000 a "
        "sweep takes (pinmodel.sweep.MAX_RUNS): split it into several sweeps, or give fewer "
        "values"
    )
    assert MAX_RUNS == 1_000_000
    t0 = time.perf_counter()
    _refused(lambda: grid(**axes), message)
    _refused(lambda: sweep(STUDY, axes, progress=False), message)
    path = tmp_path / "s.toml"
    path.write_text(f"[grid]\nseed = {axes['seed']}\npayload = {axes['payload']}\n")
    _refused(lambda: load_sweep(path, ARM), f"{path}: [grid]: {message}")
    assert time.perf_counter() - t0 < 2.0  # nothing was expanded (10^6 sets take ~2 s)


def test_a_grid_at_the_limit_is_taken(monkeypatch):
    monkeypatch.setattr(sw, "MAX_RUNS", 6)
    assert len(grid(a=[1, 2], b=[1, 2, 3])) == 6
    with pytest.raises(InputError, match="the grid has 8 runs"):
        grid(a=[1, 2], b=[1, 2, 3, 4])


# -- the Dask scheduler -----------------------------------------------------------------------
EXPECTED = (
    "expected host:port or scheme://host:port, e.g. tcp://10.0.0.5:8786 (schemes: tcp, tls, "
    "ws, wss, ucx; an IPv6 host in brackets, tcp://[::1]:8786)"
)


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("localhost:::8786", f"scheduler 'localhost:::8786' is not a Dask address (not "
                             f"host:port); {EXPECTED}"),
        ("tcp://", f"scheduler 'tcp://' is not a Dask address (no host:port after the scheme); "
                   f"{EXPECTED}"),
        ("http://x", f"scheduler 'http://x': unknown scheme 'http'; {EXPECTED}"),
        ("tcp://h:99999", f"scheduler 'tcp://h:99999' is not a Dask address (port 99999 is not "
                          f"in 1..65535); {EXPECTED}"),
        ("tcp://[::g]:1", f"scheduler 'tcp://[::g]:1' is not a Dask address ([::g] is not an "
                          f"IPv6 address); {EXPECTED}"),
    ],
)  # fmt: skip
def test_a_malformed_scheduler_is_refused_before_connecting(no_run, address, message):
    t0 = time.perf_counter()
    _refused(lambda: sweep(STUDY, sets=[{}], scheduler=address, progress=False), message)
    assert time.perf_counter() - t0 < 1.0  # no connection was tried (Dask waits 10 s)


@pytest.mark.parametrize("address", ["localhost:8786", "tcp://[::1]:8786", "tls://a.b-c:1"])
def test_well_formed_scheduler_addresses(address):
    assert sw._scheduler(f" {address} ") == address


def test_an_unreachable_scheduler_is_one_line_with_its_address(monkeypatch):
    monkeypatch.setattr(sw, "_CONNECT_TIMEOUT", 1)
    _refused(
        lambda: sweep(STUDY, sets=[{}], scheduler="tcp://127.0.0.1:9", progress=False),
        "cannot reach the Dask scheduler at tcp://127.0.0.1:9: no answer within 1 s (is a "
        "scheduler running there, `dask scheduler`, and is its port open?)",
        PinmodelError,
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"move_time": 0.5, "fixed": {"move_time": 0.2}},
         "move_time is in both the study's settings and study fixed: give it in one of them"),
        ({"controller": "none", "fixed": {"kp": 1.0}},
         "study fixed: kp has no effect: the study has no controller (controller = 'none'): its "
         "runs have no gains, sensors or actuator"),
        ({"fixed": {"tau_max": [1.0, -2.0]}},
         "study fixed: tau_max must be a finite number > 0 or a list, one per joint [N m]; got "
         "[1.0, -2.0]"),
    ],
)  # fmt: skip
def test_a_study_refuses_its_own_contradictions(kwargs, message):
    _refused(lambda: Study(ARM, **kwargs), message)
