"""Writing output files atomically: a temporary file beside the target, then a rename.

Every file pinmodel writes (URDF, simulation results, plots, HTML pages) goes through
:func:`atomic_output`, so a failure or an interruption never leaves a half-written file, and an
existing file is only replaced when asked (``force``; without it, ``link()`` refuses an
existing target even in a race). :func:`check_output` makes the same checks up front, so the
command line refuses a bad target before any work is done.

Only a regular file is ever replaced. A FIFO or a character device (``/dev/null``, a named
pipe read by another program) is written into, as a shell's ``>`` would, without ``force``
(nothing is replaced); a socket, a block device or a directory is refused. A symbolic link to
a regular file replaces the file it points to and stays a link.
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pinmodel._inputs import flag
from pinmodel.errors import FileExistsPinmodelError, OutputError

__all__ = ["atomic_output", "check_output", "check_suffix", "is_stream"]


def _default_mode() -> int:
    """0o666 less the process umask: the mode a plain ``open(path, "w")`` would give."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _mode(path: Path) -> int | None:
    """``st_mode`` of what ``path`` names (through symbolic links), None when nothing is there."""
    try:
        return os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        return None
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None


def is_stream(path: str | Path) -> bool:
    """Whether ``path`` is a FIFO or a character device: written into, never replaced."""
    mode = _mode(Path(path))
    return mode is not None and (stat.S_ISFIFO(mode) or stat.S_ISCHR(mode))


def check_suffix(path: str | Path, suffixes: tuple[str, ...], what: str) -> None:
    """Refuse an output name whose suffix is not one of ``suffixes`` (``.toml``), unless it is
    a FIFO or a character device.

    Raises:
        OutputError: ``x.urdf: urdf2dh writes a DH table .toml; give a .toml file name``.
    """
    if is_stream(path) or Path(path).suffix.lower() in suffixes:
        return
    choices = " or ".join(suffixes)
    raise OutputError(f"{path}: {what} {choices}; give a {choices} file name")


def check_output(path: str | Path, force: bool = False) -> Path:
    """Check that ``path`` can be written as a new file (or replaced, with ``force``), or
    written into (a FIFO or a character device).

    Returns:
        ``path`` as a Path.

    Raises:
        OutputError: its directory does not exist or is not writable, or ``path`` is a
            directory, a socket, a block device or another special file, or a stream that is
            not writable.
        FileExistsPinmodelError: ``path`` is an existing regular file and ``force`` is false.
    """
    path = Path(path)
    mode = _mode(path)
    if mode is not None and stat.S_ISDIR(mode):
        raise OutputError(f"{path}: is a directory (expected a file name)")
    if mode is not None and (stat.S_ISFIFO(mode) or stat.S_ISCHR(mode)):
        if not os.access(path, os.W_OK):
            raise OutputError(f"{path}: is not writable")
        return path
    if mode is not None and not stat.S_ISREG(mode):
        kind = "a socket" if stat.S_ISSOCK(mode) else (
            "a block device" if stat.S_ISBLK(mode) else "a special file"
        )  # fmt: skip
        raise OutputError(
            f"{path}: is {kind}; pinmodel replaces regular files only (and writes into FIFOs "
            "and character devices)"
        )
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise OutputError(f"{path}: no such directory {str(directory)!r}")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: directory {str(directory)!r} is not writable")
    if mode is not None and not flag(force, "force"):
        raise FileExistsPinmodelError(f"{path} exists (use --force / force=True to overwrite)")
    return path


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_output(path: str | Path, *, force: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it becomes ``path``.

    The temporary name keeps the target's suffix (writers such as numpy and matplotlib choose
    the format from it). On an exception the temporary file is removed and the target is left
    as it was; an ``OSError`` (a full disk, a file too large) becomes an :class:`OutputError`
    that names ``path``. For a FIFO or a character device the temporary file is in the
    system's temporary directory, and its bytes are copied into the stream once it is whole
    (writers such as zip and Parquet seek in their file).

    Raises:
        OutputError: see :func:`check_output`, or the writing failed.
        FileExistsPinmodelError: ``path`` exists and ``force`` is false.
    """
    path = check_output(path, force)
    stream = is_stream(path)
    target = Path(os.path.realpath(path)) if path.is_symlink() else path  # the link stays
    directory = target.parent if str(target.parent) else Path(".")
    if stream:  # written whole in a temporary file first (writers may seek), then copied
        directory = Path(tempfile.gettempdir())
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=directory)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    os.close(fd)
    tmp = Path(name)
    try:
        try:
            yield tmp
            if stream:  # the whole file, written: now its bytes go into the stream
                with open(tmp, "rb") as src, open(path, "wb") as dst:
                    shutil.copyfileobj(src, dst, 1 << 20)
                return
            _fsync(tmp)  # on disk before it takes the target's name
            os.chmod(tmp, _default_mode())
            if force:
                os.replace(tmp, target)
            else:
                try:
                    os.link(tmp, target)
                except FileExistsError:
                    raise FileExistsPinmodelError(
                        f"{path} exists (use --force / force=True to overwrite)"
                    ) from None
        except OutputError as exc:  # from a nested atomic_output: name the real target
            raise OutputError(str(exc).replace(str(tmp), str(path))) from None
        except FileExistsPinmodelError:
            raise
        except OSError as exc:
            where = "" if exc.filename in (None, str(tmp)) else f" ({exc.filename})"
            raise OutputError(f"{path}: cannot write{where}: {exc.strerror or exc}") from None
    finally:
        tmp.unlink(missing_ok=True)
