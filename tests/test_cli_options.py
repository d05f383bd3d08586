"""The command line's options do what their help says, in process (so that the tests that
cover each option's code are the ones a mutation of it meets): the trajectory kinds and
controllers of simulate, the sweep's output formats and --force, view's --ellipsoid, every
option's help text, the completers wired to their arguments, and other libraries' warnings
shown as Python shows them."""

from __future__ import annotations

import io

import numpy as np
import pytest

from pinmodel.cli import (
    _arguments,
    _complete_npz,
    _complete_robot,
    _complete_table,
    _complete_what,
    _show_warning,
    build_parser,
    main,
)
from pinmodel.simulate import load_result


def test_a_cubic_runs_from_q0_to_q1(tmp_path, capsys):
    out = tmp_path / "c.npz"
    argv = ["simulate", "two_link_planar", "--trajectory", "cubic", "--q0", "0.2, -0.1",
            "--q1", "0.5, 0.3", "--duration", "0.2", "-o", str(out)]  # fmt: skip
    assert main(argv) == 0
    run = load_result(out)
    np.testing.assert_allclose(run.q_ref[0], [0.2, -0.1], atol=1e-15)
    np.testing.assert_allclose(run.q_ref[-1], [0.5, 0.3], atol=1e-12)
    # a cubic (book eq. 4.4): zero speed at both ends, the midpoint halfway
    mid = len(run.t) // 2
    np.testing.assert_allclose(run.q_ref[mid], [0.35, 0.1], atol=1e-12)
    np.testing.assert_allclose(run.qd_ref[[0, -1]], 0.0, atol=1e-12)


def test_pd_gravity_holds_the_arm_against_gravity(tmp_path, capsys):
    out = tmp_path / "h.npz"
    argv = ["simulate", "two_link_planar", "--trajectory", "hold", "--q0", "0.5, 0.3",
            "--controller", "pd-gravity", "--duration", "0.5", "-o", str(out)]  # fmt: skip
    assert main(argv) == 0
    assert "pd-gravity gains" in capsys.readouterr().out
    run = load_result(out)
    # PD plus g(q) holds a pose exactly (book sec. 8.5.1); without it the arm would fall
    assert np.abs(run.q[-1] - [0.5, 0.3]).max() < 1e-9


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_the_sweep_writes_the_format_of_its_suffix_and_force_replaces(suffix, tmp_path, capsys):
    import pandas as pd

    config = tmp_path / "s.toml"
    config.write_text("[study]\nduration = 0.02\n[grid]\nbandwidth = [10.0, 20.0]\n")
    out = tmp_path / f"t{suffix}"
    out.write_text("old")
    argv = ["sweep", "two_link_planar", "--config", str(config), "-o", str(out)]
    assert main(argv) == 2  # exists
    assert main([*argv, "--force"]) == 0
    table = pd.read_parquet(out) if suffix == ".parquet" else pd.read_csv(out)
    assert table["bandwidth"].tolist() == [10.0, 20.0]
    if suffix == ".parquet":
        assert out.read_bytes()[:4] == b"PAR1"


@pytest.mark.parametrize("kind", ["velocity", "force"])
def test_view_draws_either_ellipsoid(kind, tmp_path, capsys):
    out = tmp_path / f"{kind}.html"
    assert main(["view", "puma560", "--ellipsoid", kind, "--html", str(out)]) == 0
    assert out.stat().st_size > 1000


def test_every_option_has_its_help():
    missing = [
        f"{command} {'/'.join(a.option_strings) or a.dest}"
        for command, a in _arguments(build_parser())
        if not a.help and a.dest != "help"
    ]
    assert missing == []


def test_the_completers_are_wired_to_their_arguments():
    wired = {
        (command, a.dest): getattr(a, "completer", None)
        for command, a in _arguments(build_parser())
    }
    for command in ("info", "check", "simulate", "sweep", "view", "urdf2dh"):
        assert wired[command, "robot"] is _complete_robot, command
    assert wired["dh2urdf", "table"] is _complete_table
    assert wired["symbolic", "table"] is _complete_table
    assert wired["symbolic", "what"] is _complete_what
    assert wired["view", "trajectory"] is _complete_npz
    assert wired["simulate", "trajectory"] is None  # its choices complete it


def test_robot_files_complete_in_a_subfolder(tmp_path, monkeypatch):
    (tmp_path / "arms").mkdir()
    (tmp_path / "arms" / "arm.toml").write_text("")
    (tmp_path / "arms" / "arm.npz").write_text("")
    monkeypatch.chdir(tmp_path)
    assert _complete_robot("arms/ar") == ["arms/arm.toml"]
    assert _complete_npz("arms/") == ["arms/arm.npz"]


def test_another_librarys_warning_is_shown_as_python_shows_it(monkeypatch):
    from pinmodel import cli

    seen = []
    monkeypatch.setattr(cli, "_PYTHON_SHOWWARNING", lambda *args: seen.append(args))
    stream = io.StringIO()
    _show_warning(DeprecationWarning("old call"), DeprecationWarning, "lib.py", 12, stream)
    assert seen == [(seen[0][0], DeprecationWarning, "lib.py", 12, stream, None)]
    assert str(seen[0][0]) == "old call"
    assert stream.getvalue() == ""  # not pinmodel's one-line form


def test_pinmodels_warnings_are_one_line(capsys):
    from pinmodel.errors import NonPhysicalInertiaWarning

    _show_warning(NonPhysicalInertiaWarning("link 2: not PSD"), NonPhysicalInertiaWarning,
                  "x.py", 1)  # fmt: skip
    assert capsys.readouterr().err == "pinmodel: warning: link 2: not PSD\n"


def test_without_pyarrow_a_csv_sweep_runs_and_parquet_is_refused(tmp_path):
    import subprocess
    import sys

    config = tmp_path / "s.toml"
    config.write_text("[study]\nduration = 0.02\n[grid]\nbandwidth = [10.0, 20.0]\n")
    # a process of its own in which pyarrow cannot be imported (pandas then works without it)
    code = (
        "import sys; sys.modules['pyarrow'] = None\n"
        "from pinmodel.cli import main\n"
        "sys.exit(main(['sweep', 'two_link_planar', '--config', sys.argv[1], '-o', sys.argv[2]]))"
    )
    for name, code_expected in (("t.csv", 0), ("t.parquet", 2)):
        run = subprocess.run([sys.executable, "-c", code, str(config), str(tmp_path / name)],
                             capture_output=True, text=True, timeout=300)  # fmt: skip
        assert run.returncode == code_expected, run.stderr
    assert run.stderr == (
        "pinmodel sweep: error: writing .parquet needs pyarrow: pip install 'pinmodel[sweep]', "
        "or write .csv\n"
    )
    assert (tmp_path / "t.csv").exists()
    assert not (tmp_path / "t.parquet").exists()


def test_the_sweep_help_s_example_is_a_working_sweep_file(tmp_path):
    from pinmodel.cli import _sweep_epilog
    from pinmodel.sweep import load_sweep

    example = _sweep_epilog().split("example:\n", 1)[1]
    path = tmp_path / "example.toml"
    path.write_text("\n".join(line.removeprefix("  ") for line in example.splitlines()))
    study, sets = load_sweep(path, "puma560")
    assert study.duration == 2.0
    assert len(sets) == 8  # 2 x 2 x 2
    assert study.fixed == {"tau_max": 150.0}
    assert {s["dac_bits"] for s in sets} == {12, 14}
