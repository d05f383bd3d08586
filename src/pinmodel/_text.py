"""Reading input files as text: the one reader of URDF files, DH tables and Delta files.

A path is always a path and a document always a document (they never share an argument), and
every file is read once, with the same rules and messages:

* a directory, a missing or unreadable file: ``X: is a directory`` / ``no such file`` /
  ``cannot read: <reason>``;
* binary data (a NUL byte) and text that is not UTF-8: ``binary data`` / ``not UTF-8 text``;
* a UTF-8 byte-order mark is accepted and dropped;
* an empty or whitespace-only file: ``empty file``.
"""

from __future__ import annotations

import os
from pathlib import Path

from pinmodel.errors import PinmodelError

__all__ = ["check_text", "read_text_file"]


def _raise(error: type[PinmodelError], display: str, message: str) -> PinmodelError:
    from pinmodel.errors import DHFileError

    if issubclass(error, DHFileError):
        return error(message, path=display)
    return error(f"{display}: {message}")


def check_text(text: str, display: str, error: type[PinmodelError], what: str = "text") -> str:
    """``text`` without a leading byte-order mark, refused when empty or binary.

    Args:
        text: The document.
        display: Its name in messages (a file name, or ``<urdf text>``).
        error: The error class to raise (URDFError, DHFileError, ...).
        what: What the document should be, for messages ("URDF", "DH table").
    """
    if not isinstance(text, str):
        raise _raise(error, display, f"a {what} document must be str, got {type(text).__name__}")
    text = text.removeprefix("\ufeff")
    nul = text.find("\0")
    if nul >= 0:
        raise _raise(
            error, display, f"binary data (a NUL character at offset {nul}), not {what} text"
        )
    if not text.strip():
        raise _raise(error, display, "empty file" if text == "" else "empty (whitespace only)")
    return text


def read_text_file(
    path: str | os.PathLike[str], error: type[PinmodelError], what: str = "text"
) -> str:
    """The text of the file at ``path`` (UTF-8, a byte-order mark accepted), checked.

    Raises:
        ``error``: the file is missing, a directory, unreadable, binary, not UTF-8 or empty;
        the message starts with the path as given.
    """
    display = os.fspath(path)
    p = Path(display)
    if p.is_dir():
        raise _raise(error, display, f"is a directory, not a {what} file")
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise _raise(error, display, "no such file") from None
    except OSError as exc:
        raise _raise(error, display, f"cannot read: {exc.strerror or exc}") from None
    nul = data.find(b"\0")
    if nul >= 0:
        raise _raise(error, display, f"binary data (a NUL byte at offset {nul}), not {what} text")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise _raise(error, display, f"not UTF-8 text: {exc}") from None
    return check_text(text, display, error, what)
