"""The one reader of input files as text (pinmodel._text): what it refuses, and the message
that says where (the first NUL, the OS's reason), with the error class of the caller."""

from __future__ import annotations

from pathlib import Path

import pytest

from pinmodel._text import check_text, read_text_file
from pinmodel.errors import DHFileError, URDFError


def test_binary_text_names_the_first_nul():
    with pytest.raises(URDFError) as info:
        check_text("abc\0def\0", "<urdf text>", URDFError, "URDF")
    assert str(info.value) == (
        "<urdf text>: binary data (a NUL character at offset 3), not URDF text"
    )


def test_a_binary_file_names_the_first_nul_byte(tmp_path: Path):
    path = tmp_path / "x.urdf"
    path.write_bytes(b"<robot>\0 and \0")
    with pytest.raises(URDFError) as info:
        read_text_file(path, URDFError, "URDF")
    assert str(info.value) == f"{path}: binary data (a NUL byte at offset 7), not URDF text"


def test_a_file_that_cannot_be_read_gives_the_os_reason_in_the_callers_class():
    with pytest.raises(URDFError) as info:  # the kernel refuses to read a process's memory at 0
        read_text_file("/proc/self/mem", URDFError, "URDF")
    assert str(info.value) == "/proc/self/mem: cannot read: Input/output error"
    with pytest.raises(DHFileError) as dh:
        read_text_file("/proc/self/mem", DHFileError, "DH table")
    assert dh.value.path == "/proc/self/mem"
    assert str(dh.value) == "/proc/self/mem: cannot read: Input/output error"


def test_the_default_kind_of_file_is_text(tmp_path: Path):
    with pytest.raises(URDFError) as info:
        read_text_file(tmp_path, URDFError)
    assert str(info.value) == f"{tmp_path}: is a directory, not a text file"
