"""Exit codes and one-line errors of the command line (issue 10, B2 and B3).

Each bad invocation must exit 2 with exactly one stderr line ``pinmodel CMD: error: ...`` and
leave no file (and no temporary file) behind; simulations that stop early exit 3 or 4 and
still write their partial result; Ctrl-C exits 130.
"""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pinmodel.check import CHUNK, cross_validate
from pinmodel.cli import main
from pinmodel.control import VelocityEstimator
from pinmodel.errors import InputError, OutputError, PinmodelError
from pinmodel.simulate import load_result

GAINS = Path(__file__).parent / "data" / "gains"
SCARA = str(GAINS / "small_scara.toml")


def _one_error_line(capsys, command: str) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"pinmodel {command}: error: "), err[0]
    assert "Traceback" not in err[0]
    return err[0]


SIM = ["simulate", "two_link_planar", "--duration", "0.05"]
ROWS = [
    (
        ["simulate", "two_link_planar", "--duration", "0.05", "-o", "nodir/x.npz"],
        "no such directory",
    ),
    (["dh2urdf", "two_link_planar", "-o", "/nonexistent/x.urdf"], "no such directory"),
    (["dh2urdf", "two_link_planar", "-o", ".", "--force"], "is a directory"),
    (["view", "two_link_planar", "--html", "/nonexistent/v.html"], "no such directory"),
    ([*SIM, "-o", "x.npz", "--plot", "z.bmp"], "format 'bmp' is not supported"),
    ([*SIM, "-o", "x.npz", "--plot", "z"], "give a file suffix"),
    (["check", "two_link_planar", "--seed", "-1"], "--seed: expected an integer >= 0"),
    (["check", "two_link_planar", "--samples", "-5"], "--samples: expected an integer >= 1"),
    ([*SIM, "-o", "x.npz", "--seed", "-1", "--encoder-cpr", "1000"], "--seed"),
    (["simulate", "two_link_planar", "--duration", "1e9", "-o", "x.npz"], "TiB"),
    (["simulate", "two_link_planar", "--duration", "1", "--dt", "1e-9", "-o", "x.npz"], "GiB"),
    ([*SIM, "-o", "x.npz", "--encoder-cpr", "100", "--velocity-cutoff", "-1"], "[Hz]"),
]


@pytest.mark.parametrize(
    ("argv", "message"), ROWS, ids=[" ".join(r[0][:1] + r[0][-2:]) for r in ROWS]
)
def test_bad_invocations_give_one_line_and_leave_nothing(
    argv, message, tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    t0 = time.perf_counter()
    assert main(argv) == 2
    line = _one_error_line(capsys, argv[0])
    assert message in line
    assert "seconds" not in line  # the cutoff is a frequency
    assert list(tmp_path.iterdir()) == []
    assert time.perf_counter() - t0 < 10.0  # refused before the work, not after


def test_a_full_disk_is_one_line_naming_the_file(tmp_path, monkeypatch, capsys):
    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(np, "savez", full)
    out = tmp_path / "x.npz"
    assert main([*SIM, "-o", str(out)]) == 2
    line = _one_error_line(capsys, "simulate")
    assert f"{out}: cannot write: No space left on device" in line
    assert list(tmp_path.iterdir()) == []


def test_output_error_is_a_pinmodel_error_and_an_oserror():
    assert issubclass(OutputError, PinmodelError)
    assert issubclass(OutputError, OSError)


def test_a_diverging_run_exits_3_and_keeps_its_partial_result(tmp_path, capsys):
    out = tmp_path / "s.npz"
    argv = ["simulate", SCARA, "--controller", "pid", "--kp", "1000", "--kd", "50"]
    assert main([*argv, "--q1", "0.05", "--duration", "1", "-o", str(out)]) == 3
    captured = capsys.readouterr()
    assert f"wrote {out} (partial: stopped at t = " in captured.out
    assert "non-finite" in captured.err
    result = load_result(out)
    assert result.meta["stop_reason"] == "non-finite"
    assert result.t[-1] < 0.1


def test_limits_stop_exits_4(tmp_path, capsys):
    out = tmp_path / "p.npz"
    # PUMA joint 5 is limited to +-100 deg: a move to 120 deg crosses it
    argv = ["simulate", "puma560", "--q1", "0,0,0,0,120 deg,0", "--duration", "1"]
    assert main([*argv, "--limits", "stop", "-o", str(out)]) == 4
    assert "(partial: stopped at t = " in capsys.readouterr().out
    assert load_result(out).meta["stop_reason"] == "limits"
    assert main([*argv, "--limits", "report", "-o", str(out), "--force"]) == 0


def test_cross_robot_playback_is_refused(tmp_path, capsys):
    out = tmp_path / "tl.npz"
    assert main([*SIM, "-o", str(out)]) == 0
    html = tmp_path / "v.html"
    view = ["view", "two_link_lagrange", "--trajectory", str(out), "--html", str(html)]
    assert main(view) == 2
    assert "recorded on robot 'two_link_planar', not 'two_link_lagrange'" in _one_error_line(
        capsys, "view"
    )
    assert not html.exists()
    assert main([*view, "--any-robot"]) == 0
    assert html.exists()


def test_view_of_a_non_result_does_not_leak_numpy_text(tmp_path, capsys):
    urdf = tmp_path / "good.urdf"
    urdf.write_text("<robot name='x'/>")
    assert main(["view", "two_link_planar", "--trajectory", str(urdf), "--html", "v.html"]) == 2
    line = _one_error_line(capsys, "view")
    assert "not a pinmodel simulation result" in line
    assert "pickle" not in line


def test_cutoff_message_speaks_of_hertz():
    with pytest.raises(InputError, match=r"cutoff_hz must be a positive frequency \[Hz\]"):
        VelocityEstimator(cutoff_hz=-1)


def test_check_streams_in_chunks(monkeypatch):
    """No batch call sees more than CHUNK rows, whatever the sample count."""
    from pinmodel import check as check_module
    from pinmodel.check import load_pair

    monkeypatch.setattr(check_module, "CHUNK", 16)
    facade, reference = load_pair("two_link_lagrange")
    rows: list[int] = []
    original = type(facade).B

    def spy(self, q):
        rows.append(np.shape(q)[0] if np.ndim(q) == 2 else 1)
        return original(self, q)

    monkeypatch.setattr(type(facade), "B", spy)
    report = cross_validate(facade, reference, samples=40, seed=3)
    assert report.ok
    assert report.quantities["B"].samples == 40
    assert max(rows) <= 16
    assert sum(r for r in rows if r > 1) == 40
    assert CHUNK == 1024  # the module's own value is untouched outside the patch


def test_massless_check_lists_what_it_skipped(capsys):
    assert main(["check", "three_link_planar", "--samples", "3"]) == 0
    out = capsys.readouterr().out
    assert "not checked: B, g, C, RNEA, ABA, energy" in out
    assert "the model has no mass: kinematics only" in out


def test_ctrl_c_exits_130_without_traceback_or_temp_files(tmp_path):
    out = tmp_path / "long.npz"
    argv = [sys.executable, "-m", "pinmodel.cli", "simulate", "two_link_planar"]
    argv += ["--duration", "200", "-o", str(out)]
    proc = subprocess.Popen(
        argv,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a background child inherits SIGINT ignored: restore the default handler
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.default_int_handler),
    )
    time.sleep(3.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "pinmodel simulate: interrupted" in err
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
