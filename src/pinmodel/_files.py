"""Writing output files atomically: a temporary file beside the target, then a rename.

Every file pinmodel writes (URDF, simulation results, plots, HTML pages) goes through
:func:`atomic_output`, so a failure or an interruption never leaves a half-written file, and an
existing file is only replaced when asked (``force``; without it, ``link()`` refuses an
existing target even in a race). :func:`check_output` makes the same checks up front, so the
command line refuses a bad target before any work is done.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pinmodel._inputs import flag
from pinmodel.errors import FileExistsPinmodelError, OutputError

__all__ = ["atomic_output", "check_output"]


def _default_mode() -> int:
    """0o666 less the process umask: the mode a plain ``open(path, "w")`` would give."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def check_output(path: str | Path, force: bool = False) -> Path:
    """Check that ``path`` can be written as a new file (or replaced, with ``force``).

    Returns:
        ``path`` as a Path.

    Raises:
        OutputError: its directory does not exist or is not writable, or ``path`` is a
            directory.
        FileExistsPinmodelError: ``path`` exists and ``force`` is false.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise OutputError(f"{path}: is a directory (expected a file name)")
    if not directory.is_dir():
        raise OutputError(f"{path}: no such directory {str(directory)!r}")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: directory {str(directory)!r} is not writable")
    if path.exists() and not flag(force, "force"):
        raise FileExistsPinmodelError(f"{path} exists (use --force / force=True to overwrite)")
    return path


@contextmanager
def atomic_output(path: str | Path, *, force: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it becomes ``path``.

    The temporary name keeps the target's suffix (writers such as numpy and matplotlib choose
    the format from it). On an exception the temporary file is removed and the target is left
    as it was; an ``OSError`` (a full disk, a file too large) becomes an :class:`OutputError`
    that names ``path``.

    Raises:
        OutputError: see :func:`check_output`, or the writing failed.
        FileExistsPinmodelError: ``path`` exists and ``force`` is false.
    """
    path = check_output(path, force)
    directory = path.parent if str(path.parent) else Path(".")
    try:
        fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=directory)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    os.close(fd)
    tmp = Path(name)
    try:
        try:
            yield tmp
            os.chmod(tmp, _default_mode())
            if force:
                os.replace(tmp, path)
            else:
                try:
                    os.link(tmp, path)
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
