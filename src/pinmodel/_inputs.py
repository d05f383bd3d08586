"""Input conversion and checks shared by the facade: the slow path behind its fast checks.

The facade's fast path accepts a native float64 ndarray whose entries sum to a finite number
(``math.isfinite(sum(x.tolist()))``: NaN and inf make the sum non-finite) and lets Pinocchio
check the length. Everything else comes here: lists and other real dtypes are converted to
contiguous native float64 (big-endian arrays included), batches are recognised, and every error
says what was expected and what came. Complex, boolean, string and object inputs are refused
rather than truncated or cast.

The other helpers validate the scalar inputs that enter the library once, where they enter:
:func:`flag` (a keyword that must be a bool), :func:`real_scalar` (a finite real number) and
:func:`rng` (a seed or a Generator).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinmodel.errors import InputError

__all__ = ["as_array", "flag", "real_scalar", "rng"]

FloatArray = NDArray[np.float64]
_REAL_KINDS = frozenset("fiu")  # float, signed and unsigned integers
_KIND_NAMES = {"c": "complex", "b": "boolean", "O": "object", "U": "string", "S": "bytes"}


def as_array(x: Any, n: int, name: str, *, unit: str = "") -> FloatArray:
    """``x`` as native float64 of shape (n,) or (N, n), C-contiguous, all finite.

    Raises:
        InputError: not real numbers (complex, boolean, string or object data), wrong shape,
            or not finite (the message gives the first bad index).
    """
    if x is None:
        raise InputError(f"{name} is required: expected shape ({n},) or (N, {n}){unit}")
    try:
        raw = np.asarray(x)
        if raw.dtype.kind not in _REAL_KINDS:
            kind = _KIND_NAMES.get(raw.dtype.kind, str(raw.dtype))
            raise InputError(
                f"{name} must be numeric (real numbers) with shape ({n},) or (N, {n}){unit}; got "
                f"{kind} data ({type(x).__name__} of dtype {raw.dtype})"
            )
        arr = np.ascontiguousarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(
            f"{name} must be numeric with shape ({n},) or (N, {n}){unit}; got "
            f"{type(x).__name__}: {exc}"
        ) from None
    if arr.ndim not in (1, 2) or arr.shape[-1] != n or (arr.ndim == 2 and arr.shape[0] == 0):
        raise InputError(
            f"{name} must have shape ({n},) or (N, {n}) with N >= 1{unit}; got shape {arr.shape}"
        )
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        index = int(bad[0]) if arr.ndim == 1 else tuple(int(b) for b in bad)
        raise InputError(f"{name} must be finite; {name}[{index}] = {arr[tuple(bad)]}")
    return arr


def flag(value: Any, name: str) -> bool:
    """A keyword that must be ``True`` or ``False`` (NumPy's bool too), not any truthy value.

    Raises:
        InputError: ``value`` is not a bool (``local="yes"``, ``local=0``).
    """
    if value is True or value is False or isinstance(value, np.bool_):
        return bool(value)
    raise InputError(f"{name} must be True or False; got {value!r}")


def real_scalar(value: Any, name: str, *, unit: str = "") -> float:
    """A finite real number (int, float or a NumPy real scalar; not a bool or a complex).

    Raises:
        InputError: not a real number, or NaN or infinite.
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise InputError(f"{name} must be a real number{unit}; got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise InputError(f"{name} must be finite{unit}; got {out}")
    return out


def rng(seed: Any, name: str = "seed") -> np.random.Generator:
    """A random generator from ``seed``: None (fresh entropy), an integer >= 0, or a Generator
    (returned as is, so a caller's stream continues).

    Raises:
        InputError: a negative, non-integer or otherwise unusable seed.
    """
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None:
        return np.random.default_rng()
    if isinstance(seed, bool | np.bool_) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InputError(f"{name} must be an integer >= 0 or a numpy Generator; got {seed!r}")
    return np.random.default_rng(int(seed))
