"""Symbolic closed forms of a DH table (SymPy; ``pip install 'pinmodel[symbolic]'``).

``derive(table)`` gives T_b^e, J, J_A, B(q), C(q, qd), g(q), tau and the regressor Y with its
parameter vector pi, exact, in the book's notation (Siciliano et al. 2009); numbers or
symbols for chosen parameters; LaTeX, NumPy and C code.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from pinmodel.errors import PinmodelError

try:
    import sympy  # noqa: F401
except ImportError as exc:  # pragma: no cover - the extra is missing
    raise PinmodelError("pinmodel.symbolic needs SymPy: pip install 'pinmodel[symbolic]'") from exc

from pinmodel.symbolic._base import BaseParameters
from pinmodel.symbolic._chain import GLOBAL_PARAMETERS, LINK_PARAMETERS, ROW_PARAMETERS
from pinmodel.symbolic._model import QUANTITIES, SymbolicModel

__all__ = [
    "GLOBAL_PARAMETERS",
    "LINK_PARAMETERS",
    "QUANTITIES",
    "ROW_PARAMETERS",
    "BaseParameters",
    "SymbolicModel",
    "derive",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


def derive(
    table: Any,
    symbols: str | Sequence[str] | Mapping[str, Any] | None = None,
    *,
    simplify: str = "trig",
    progress: bool | None = None,
) -> SymbolicModel:
    """The symbolic model of a DH table.

    Args:
        table: A :class:`~pinmodel.dh.DHTable`, a ``.toml`` path, a library name
            (``"two_link_planar"``) or a :class:`~pinmodel.Robot` built from a table.
        symbols: Parameters kept as symbols: None (all numbers), ``"dynamic"``,
            ``"kinematic"``, ``"all"``, names (``["a1", "a2", "m1"]`` or ``"a1,a2,m1"``), or
            names mapped to expressions in new symbols (``{"cx1": "-l1/2"}``: numbers, names,
            ``+ - * / ^``, sqrt, sin, cos, tan and pi, read by pinmodel's own parser, never
            evaluated as Python; names that collide with the derivation or the generated code
            are refused with the reason). Parameter names: see
            ``ROW_PARAMETERS``, ``LINK_PARAMETERS``, ``GLOBAL_PARAMETERS`` (a1, alpha1, d1 or
            theta1, offset1; m1, cx1, cy1, cz1, Ixx1 ... Izz1, Im1, kr1, Fv1, Fs1; g0).
        simplify: ``"trig"`` (default: exact canonical forms, sums of angles gathered),
            ``"full"`` (then SymPy's ``simplify``, slow on six joints) or ``"none"``.
        progress: A progress line on stderr; default when stderr is a terminal.

    Raises:
        InputError: an unknown parameter name or a bad expression.
        NotFoundError: no such table file or library name.
    """
    from pinmodel.dh import DHTable, load_dh
    from pinmodel.errors import InputError

    if isinstance(table, DHTable):
        dh = table
    elif isinstance(table, str | Path):
        dh = load_dh(table)
    elif getattr(table, "dh", None) is not None:
        dh = table.dh
    else:
        raise InputError(
            "derive takes a DH table (DHTable, a .toml path or a library name) or a Robot built "
            f"from one; got {type(table).__name__}"
        )
    return SymbolicModel(dh, symbols, simplify=simplify, progress=progress)
