"""The ``pinmodel`` command, called in-process through ``main(argv)``."""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin
import pytest

from pinmodel.cli import main

BAD = Path(__file__).parent / "data" / "bad_dh"


def test_dh2urdf_writes_a_loadable_file(tmp_path: Path, capsys):
    out = tmp_path / "puma.urdf"
    assert main(["dh2urdf", "puma560", "-o", str(out)]) == 0
    assert "kinematics match the DH table" in capsys.readouterr().err
    model = pin.buildModelFromUrdf(str(out))
    assert model.nq == 6


def test_dh2urdf_refuses_to_overwrite(tmp_path: Path, capsys):
    out = tmp_path / "arm.urdf"
    out.write_text("precious")
    assert main(["dh2urdf", "two_link_planar", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "exists" in err[0]
    assert "--force" in err[0]
    assert out.read_text() == "precious"
    assert main(["dh2urdf", "two_link_planar", "-o", str(out), "--force"]) == 0
    assert out.read_text().startswith("<?xml")


def test_dh2urdf_to_stdout(capsys):
    assert main(["dh2urdf", "three_link_planar"]) == 0
    assert "<robot" in capsys.readouterr().out


@pytest.mark.parametrize("path", sorted(BAD.glob("*.toml")), ids=lambda p: p.stem)
def test_bad_table_one_line_and_no_output(path: Path, tmp_path: Path, capsys):
    out = tmp_path / "out.urdf"
    assert main(["dh2urdf", str(path), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("pinmodel dh2urdf: error: ")
    assert str(path) in err[0]
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_missing_table(tmp_path: Path, capsys):
    assert main(["dh2urdf", str(tmp_path / "nope.toml"), "-o", str(tmp_path / "x.urdf")]) == 2
    assert "no DH table file" in capsys.readouterr().err


def test_info_dh_table(capsys):
    assert main(["info", "puma560"]) == 0
    out = capsys.readouterr().out
    for expected in ("puma560", "standard DH", "joint1", "joint6", "mass", "17.4", "-160"):
        assert expected in out, expected


def test_info_urdf(tmp_path: Path, capsys):
    out = tmp_path / "ur5.urdf"
    assert main(["dh2urdf", "ur5", "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "shoulder_pan_joint" in text or "joint1" in text
    assert "total" in text


def test_info_bad_urdf(tmp_path: Path, capsys):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot><link></robot>")
    assert main(["info", str(bad)]) == 2
    assert "not well-formed XML" in capsys.readouterr().err


def test_simulate_writes_result_and_plot(tmp_path: Path, capsys):
    from pinmodel.simulate import load_result

    out, png = tmp_path / "run.npz", tmp_path / "run.png"
    argv = ["simulate", "two_link_planar", "--q1", "0.5, 30 deg", "--duration", "0.5"]
    assert main([*argv, "-o", str(out), "--plot", str(png)]) == 0
    assert "wrote" in capsys.readouterr().out
    result = load_result(out)
    assert result.q.shape == (501, 2)
    assert png.stat().st_size > 1000
    assert main([*argv, "-o", str(out)]) == 2, "refuses to overwrite"
    assert "exists" in capsys.readouterr().err
    assert main([*argv, "-o", str(out), "--force", "--controller", "pid", "--kp", "500"]) == 0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--q1", "1,2,3"], "expected 2 comma-separated values"),
        (["--q1", "1, bogus"], "--q1"),
        (["--trajectory", "trapezoidal"], "needs --v-max and --a-max"),
        (["--control-dt", "0.0015"], "multiple of dt"),
        (["--encoder-cpr", "0"], "--encoder-cpr: expected an integer >= 1"),
    ],
)
def test_simulate_bad_options_leave_no_file(extra, message, tmp_path: Path, capsys):
    out = tmp_path / "run.npz"
    argv = ["simulate", "two_link_planar", "--duration", "0.1", "-o", str(out), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert message in err[0]
    assert list(tmp_path.iterdir()) == []
