"""What every command does with its output target.

* A regular file is replaced atomically (``--force``), through a symbolic link the link stays;
  a FIFO or a character device is written into, never replaced; a socket is refused.
* A full disk or a closed pipe, on ``-o`` or on standard output: one line, exit 2, no
  traceback, no partial file, the old file intact.
* The file name's suffix must be the command's format (``urdf2dh -o x.urdf`` is refused);
  ``symbolic -o arm.c`` writes C.
"""

from __future__ import annotations

import errno
import os
import socket
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from pinmodel.cli import main

SWEEP = """\
[study]
duration = 0.02
[grid]
bandwidth = [10.0, 20.0]
"""

# (command line with OUT for the target, suffix of a regular target)
WRITERS = [
    (["dh2urdf", "two_link_planar", "--no-verify", "-o", "OUT"], ".urdf"),
    (["urdf2dh", "example:ur5", "--no-verify", "-o", "OUT"], ".toml"),
    (["symbolic", "two_link_planar", "--what", "g", "-o", "OUT"], ".txt"),
    (["simulate", "two_link_planar", "--duration", "0.01", "-o", "OUT"], ".npz"),
    (["view", "two_link_planar", "--html", "OUT"], ".html"),
]
IDS = [w[0][0] for w in WRITERS]


def _argv(argv: list[str], out: Path) -> list[str]:
    return [str(out) if a == "OUT" else a for a in argv]


def _one_line(capsys, command: str) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"pinmodel {command}: error: "), err[0]
    return err[0]


def _read_fifo(path: Path, into: list[bytes]) -> threading.Thread:
    def reader() -> None:
        with open(path, "rb") as handle:
            into.append(handle.read())

    thread = threading.Thread(target=reader, daemon=True)
    thread.start()
    return thread


@pytest.mark.parametrize(("argv", "suffix"), WRITERS, ids=IDS)
def test_a_fifo_is_written_into_and_stays_a_fifo(argv, suffix, tmp_path, capsys):
    fifo = tmp_path / f"out{suffix}"
    os.mkfifo(fifo)
    got: list[bytes] = []
    thread = _read_fifo(fifo, got)
    assert main(_argv(argv, fifo)) == 0, capsys.readouterr().err
    thread.join(timeout=60)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert got
    assert len(got[0]) > 100
    assert sorted(p.name for p in tmp_path.iterdir()) == [fifo.name]  # no temporary left


@pytest.mark.parametrize(("argv", "suffix"), WRITERS[:3], ids=IDS[:3])
def test_a_character_device_is_written_into_not_replaced(argv, suffix, capsys):
    before = os.stat("/dev/null")
    assert main(_argv(argv, Path("/dev/null"))) == 0, capsys.readouterr().err
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode)
    assert after.st_rdev == before.st_rdev


@pytest.mark.parametrize(("argv", "suffix"), WRITERS, ids=IDS)
def test_a_socket_is_refused_and_left(argv, suffix, tmp_path, capsys):
    path = tmp_path / f"s{suffix}"
    server = socket.socket(socket.AF_UNIX)
    server.bind(str(path))
    try:
        assert main([*_argv(argv, path), "--force"]) == 2
        line = _one_line(capsys, argv[0])
        assert line.endswith(
            f"{path}: is a socket; pinmodel replaces regular files only (and writes into FIFOs "
            "and character devices)"
        )
        assert stat.S_ISSOCK(os.lstat(path).st_mode)
    finally:
        server.close()


@pytest.mark.parametrize(("argv", "suffix"), WRITERS[:3], ids=IDS[:3])
def test_a_full_device_is_one_line_and_stays_a_device(argv, suffix, capsys):
    before = os.stat("/dev/full")
    assert main([*_argv(argv, Path("/dev/full")), "--force"]) == 2
    line = _one_line(capsys, argv[0])
    assert line.endswith("/dev/full: cannot write: No space left on device"), line
    assert os.stat("/dev/full").st_rdev == before.st_rdev


@pytest.mark.parametrize(("argv", "suffix"), WRITERS, ids=IDS)
def test_a_full_disk_leaves_the_old_file_and_no_partial_one(
    argv, suffix, tmp_path, capsys, monkeypatch
):
    out = tmp_path / f"old{suffix}"
    out.write_text("the old file\n")
    real_replace = os.replace

    def full(src, dst, *args, **kwargs):  # the disk fills as the file is finished
        if Path(dst) == out:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_replace(src, dst, *args, **kwargs)

    monkeypatch.setattr(os, "replace", full)
    assert main([*_argv(argv, out), "--force"]) == 2
    line = _one_line(capsys, argv[0])
    assert line.endswith(f"{out}: cannot write: No space left on device"), line
    assert out.read_text() == "the old file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]


def test_a_symbolic_link_keeps_pointing_at_the_replaced_file(tmp_path, capsys):
    real = tmp_path / "real.urdf"
    real.write_text("old")
    link = tmp_path / "link.urdf"
    link.symlink_to(real)
    assert main(["dh2urdf", "two_link_planar", "-o", str(link), "--force"]) == 0
    assert link.is_symlink()
    assert link.resolve() == real
    assert real.read_text().startswith("<?xml")


@pytest.mark.parametrize(
    "argv",
    [
        ["info", "rl5_delta"],
        ["info", "puma560"],
        ["symbolic", "two_link_planar", "--what", "g"],
        ["urdf2dh", "example:ur5", "--no-verify"],
        ["dh2urdf", "two_link_planar", "--no-verify"],
        ["check", "two_link_planar", "--samples", "2"],
    ],
    ids=lambda a: " ".join(a[:2]),
)
def test_a_full_or_closed_standard_output_is_one_line(argv):
    pinmodel = [sys.executable, "-m", "pinmodel.cli", *argv]
    with open("/dev/full", "wb") as full:
        run = subprocess.run(pinmodel, stdout=full, stderr=subprocess.PIPE, text=True, timeout=120)
    assert run.returncode == 2
    assert run.stderr.splitlines() == [
        f"pinmodel {argv[0]}: error: cannot write to standard output: No space left on device"
    ]
    read, write = os.pipe()
    os.close(read)  # the reader went away (`pinmodel info x | true`)
    try:
        run = subprocess.run(pinmodel, stdout=write, stderr=subprocess.PIPE, text=True,
                             timeout=120)  # fmt: skip
    finally:
        os.close(write)
    assert run.returncode == 2
    assert run.stderr.splitlines() == [
        f"pinmodel {argv[0]}: error: cannot write to standard output: closed pipe"
    ]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["urdf2dh", "example:ur5", "-o", "x.urdf"],
         "x.urdf: urdf2dh writes a DH table as .toml; give a .toml file name"),
        (["dh2urdf", "puma560", "-o", "x.toml"],
         "x.toml: dh2urdf writes URDF as .urdf or .xml; give a .urdf or .xml file name"),
        (["symbolic", "puma560", "--c", "-o", "x.py"],
         "x.py: symbolic writes c as .c or .h; give a .c or .h file name"),
        (["symbolic", "puma560", "--python", "-o", "x.c"],
         "x.py: symbolic writes python as .py; give a .py file name".replace("x.py", "x.c", 1)),
        (["symbolic", "puma560", "-o", "x.toml"],
         "x.toml: symbolic writes text as .txt; give a .txt file name"),
        (["simulate", "puma560", "--duration", "1", "-o", "x.csv"],
         "x.csv: simulate writes its result as NumPy's .npz; give a .npz file name"),
        (["simulate", "puma560", "--duration", "1", "-o", "-"],
         "-o -: simulate writes its result as NumPy's .npz file, not standard output"),
        (["sweep", "puma560", "--config", "s.toml", "-o", "x.npz"],
         "x.npz: sweep writes its table as .parquet or .csv; give a .parquet or .csv file name"),
    ],
    ids=lambda a: " ".join(a[:1] + a[-2:]) if isinstance(a, list) else "",
)  # fmt: skip
def test_an_output_name_of_another_format_is_refused(argv, message, tmp_path, capsys,
                                                     monkeypatch):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert _one_line(capsys, argv[0]) == f"pinmodel {argv[0]}: error: {message}"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("suffix", "check"),
    [
        (".c", lambda text: text.startswith("#include <math.h>")),
        (".py", lambda text: "def g(q):" in text and "import numpy" in text),
        (".tex", lambda text: text.startswith("g(q) = ")),
        (".txt", lambda text: text.startswith("# two_link_planar: ")),
    ],
)
def test_symbolic_writes_the_format_of_the_suffix(suffix, check, tmp_path):
    out = tmp_path / f"arm{suffix}"
    assert main(["symbolic", "two_link_planar", "--what", "g", "-o", str(out)]) == 0
    assert check(out.read_text()), out.read_text()[:200]


def test_a_sweep_writes_csv_into_a_fifo(tmp_path, capsys):
    config = tmp_path / "s.toml"
    config.write_text(SWEEP)
    fifo = tmp_path / "table"
    os.mkfifo(fifo)
    got: list[bytes] = []
    thread = _read_fifo(fifo, got)
    assert main(["sweep", "two_link_planar", "--config", str(config), "-o", str(fifo)]) == 0
    thread.join(timeout=60)
    header = got[0].decode().splitlines()[0]
    assert header.startswith("run,") or "status" in header, header
    assert len(got[0].decode().splitlines()) == 3  # the header and two runs
