"""Reading DH table files (TOML, format described in ``robots/README.md``).

The loader is strict: every key must be known, every value of the right type and finite, and
every physical constraint met. Errors are :class:`~pinmodel.errors.DHFileError` naming the file,
the link row (1-based, as in the book) and the field.
"""

from __future__ import annotations

import math
import tomllib
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from pinmodel import spatial
from pinmodel.dh.expr import ExpressionError, parse_expression
from pinmodel.dh.table import (
    DEFAULT_GRAVITY,
    Convention,
    DHRow,
    DHTable,
    Friction,
    JointLimits,
    JointType,
    Motor,
)
from pinmodel.errors import DHFileError, ModelError, NonPhysicalInertiaWarning
from pinmodel.inertia import MassProperties, check_inertia, inertia_about_com

__all__ = ["load_dh", "loads_dh"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


_TOP_KEYS = {"robot", "base", "tool", "link", "configurations"}
_ROBOT_KEYS = {"name", "convention", "source", "description", "gravity", "ee"}
_PLACEMENT_KEYS = {"xyz", "rpy"}
_LINK_KEYS = {
    "name",
    "joint_name",
    "type",
    "a",
    "alpha",
    "d",
    "theta",
    "offset",
    "convention",
    "limits",
    "inertial",
    "motor",
    "friction",
}
_LIMIT_KEYS = {"lower", "upper", "velocity", "effort"}
_INERTIAL_KEYS = {"mass", "com", "inertia", "inertia_about"}
_INERTIA_KEYS = {"xx", "yy", "zz", "xy", "xz", "yz"}
_MOTOR_KEYS = {"rotor_inertia", "gear_ratio"}
_FRICTION_KEYS = {"viscous", "coulomb", "coulomb_positive", "coulomb_negative"}


class _Ctx:
    """Where we are in the file, for error messages."""

    def __init__(self, path: str | None, allow_nonphysical: bool = False):
        self.path = path
        self.allow_nonphysical = allow_nonphysical

    def error(self, where: str, message: str) -> DHFileError:
        return DHFileError(message, path=self.path, where=where)

    def table(self, value: Any, where: str) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.error(where, f"expected a table, got {type(value).__name__} {value!r}")
        return value

    def keys(
        self, table: Mapping[str, Any], allowed: set[str], required: set[str], where: str
    ) -> None:
        unknown = sorted(set(table) - allowed)
        if unknown:
            raise self.error(
                where,
                f"unknown field{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))}"
                f" (allowed: {', '.join(sorted(allowed))})",
            )
        missing = sorted(required - set(table))
        if missing:
            raise self.error(where, f"missing required field {', '.join(map(repr, missing))}")

    def number(self, value: Any, where: str, *, angle: bool = False) -> float:
        """A finite float from a TOML number, or from an expression string."""
        if isinstance(value, bool):
            raise self.error(where, f"expected a number, got boolean {value!r}")
        if isinstance(value, (int, float)):
            result = float(value)
        elif isinstance(value, str):
            try:
                result = parse_expression(value, angle=angle)
            except ExpressionError as exc:
                raise self.error(where, str(exc)) from None
        else:
            raise self.error(where, f"expected a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(result):
            raise self.error(where, f"must be finite, got {value!r}")
        return result

    def vector(self, value: Any, where: str, *, angle: bool = False) -> list[float]:
        if not isinstance(value, list) or len(value) != 3:
            raise self.error(where, f"expected a list of 3 numbers, got {value!r}")
        return [self.number(v, f"{where}[{k}]", angle=angle) for k, v in enumerate(value)]

    def string(self, value: Any, where: str, choices: tuple[str, ...] | None = None) -> str:
        if not isinstance(value, str):
            raise self.error(where, f"expected a string, got {type(value).__name__} {value!r}")
        if choices is not None and value not in choices:
            raise self.error(where, f"expected one of {', '.join(choices)}; got {value!r}")
        return value


def _placement(ctx: _Ctx, raw: Any, where: str) -> np.ndarray:
    table = ctx.table(raw, where)
    ctx.keys(table, _PLACEMENT_KEYS, set(), where)
    xyz = ctx.vector(table.get("xyz", [0, 0, 0]), f"{where}.xyz")
    rpy = ctx.vector(table.get("rpy", [0, 0, 0]), f"{where}.rpy", angle=True)
    R = spatial.rot_z(rpy[0]) @ spatial.rot_y(rpy[1]) @ spatial.rot_x(rpy[2])
    return spatial.transform(R, xyz)


def _limits(ctx: _Ctx, raw: Any, where: str, joint_type: JointType) -> JointLimits:
    table = ctx.table(raw, where)
    ctx.keys(table, _LIMIT_KEYS, set(), where)
    angle = joint_type is JointType.REVOLUTE
    default = JointLimits.default(joint_type)
    values = {
        key: ctx.number(table[key], f"{where}.{key}", angle=angle and key in ("lower", "upper"))
        if key in table
        else getattr(default, key)
        for key in ("lower", "upper", "velocity", "effort")
    }
    if values["lower"] > values["upper"]:
        raise ctx.error(where, f"lower limit {values['lower']!r} > upper limit {values['upper']!r}")
    for key in ("velocity", "effort"):
        if values[key] <= 0.0:
            raise ctx.error(f"{where}.{key}", f"must be > 0, got {values[key]!r}")
    return JointLimits(**values)


def _inertial(ctx: _Ctx, raw: Any, where: str) -> MassProperties:
    table = ctx.table(raw, where)
    ctx.keys(table, _INERTIAL_KEYS, {"mass"}, where)
    mass = ctx.number(table["mass"], f"{where}.mass")
    if mass < 0.0:
        raise ctx.error(f"{where}.mass", f"mass must be >= 0 kg, got {mass!r}")
    com = ctx.vector(table.get("com", [0, 0, 0]), f"{where}.com")
    about = ctx.string(
        table.get("inertia_about", "com"), f"{where}.inertia_about", ("com", "origin")
    )
    inertia = np.zeros((3, 3))
    if "inertia" in table:
        entries = ctx.table(table["inertia"], f"{where}.inertia")
        ctx.keys(entries, _INERTIA_KEYS, {"xx", "yy", "zz"}, f"{where}.inertia")
        index = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}
        for key, (r, c) in index.items():
            if key in entries:
                inertia[r, c] = inertia[c, r] = ctx.number(entries[key], f"{where}.inertia.{key}")
    if about == "origin":
        inertia = inertia_about_com(inertia, mass, com)
    try:
        if ctx.allow_nonphysical:  # warn once, with file, row and field
            at = f"{ctx.path}: {where}.inertia" if ctx.path else f"{where}.inertia"
            check_inertia(mass, inertia, at, allow_nonphysical=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NonPhysicalInertiaWarning)
            return MassProperties(
                mass, np.array(com), inertia, allow_nonphysical=ctx.allow_nonphysical
            )
    except ModelError as exc:
        detail = " (after moving the given tensor from the frame origin to the centre of mass)"
        raise ctx.error(
            f"{where}.inertia", str(exc) + (detail if about == "origin" else "")
        ) from None


def _friction(ctx: _Ctx, raw: Any, where: str) -> Friction:
    """``viscous`` and either ``coulomb`` (symmetric) or both ``coulomb_positive`` (F_s+, for
    qd > 0) and ``coulomb_negative`` (F_s-, the magnitude for qd < 0); all >= 0."""
    sub = ctx.table(raw, where)
    ctx.keys(sub, _FRICTION_KEYS, set(), where)
    sides = [k for k in ("coulomb_positive", "coulomb_negative") if k in sub]
    if "coulomb" in sub and sides:
        raise ctx.error(
            where,
            f"give either 'coulomb' (symmetric) or 'coulomb_positive' and 'coulomb_negative' "
            f"(asymmetric), not both: got 'coulomb' and {', '.join(map(repr, sides))}",
        )
    if len(sides) == 1:
        other = "coulomb_negative" if sides[0] == "coulomb_positive" else "coulomb_positive"
        raise ctx.error(
            where,
            f"missing field {other!r}: asymmetric Coulomb friction needs both "
            "'coulomb_positive' (qd > 0) and 'coulomb_negative' (qd < 0)",
        )
    values = {k: ctx.number(v, f"{where}.{k}") for k, v in sub.items()}
    for key, value in values.items():
        if value < 0.0:
            hint = (
                " (a magnitude: F_s- is the size of the torque for qd < 0)"
                if key == "coulomb_negative"
                else ""
            )
            raise ctx.error(f"{where}.{key}", f"must be >= 0, got {value!r}{hint}")
    return Friction(**values)


def _link(ctx: _Ctx, raw: Any, i: int, convention: Convention) -> DHRow:
    where = f"link {i}"
    table = ctx.table(raw, where)
    ctx.keys(table, _LINK_KEYS, {"type", "a", "alpha"}, where)
    if "convention" in table:
        row_convention = ctx.string(
            table["convention"], f"{where}.convention", ("standard", "modified")
        )
        if row_convention != convention.value:
            raise ctx.error(
                f"{where}.convention",
                f"mixed conventions: the table is {convention.value!r} but this row says "
                f"{row_convention!r}",
            )
    joint_type = JointType(ctx.string(table["type"], f"{where}.type", ("revolute", "prismatic")))
    revolute = joint_type is JointType.REVOLUTE
    if revolute and "theta" in table:
        raise ctx.error(
            f"{where}.theta",
            "theta is the joint variable of a revolute joint: theta_i = q_i + offset; "
            "give the constant part as 'offset'",
        )
    if not revolute and "d" in table:
        raise ctx.error(
            f"{where}.d",
            "d is the joint variable of a prismatic joint: d_i = q_i + offset; "
            "give the constant part as 'offset'",
        )
    if revolute and "d" not in table:
        raise ctx.error(where, "missing required field 'd' (revolute joint)")
    if not revolute and "theta" not in table:
        raise ctx.error(where, "missing required field 'theta' (prismatic joint)")
    kwargs: dict[str, Any] = {
        "joint_type": joint_type,
        "a": ctx.number(table["a"], f"{where}.a"),
        "alpha": ctx.number(table["alpha"], f"{where}.alpha", angle=True),
        "d": ctx.number(table["d"], f"{where}.d") if revolute else 0.0,
        "theta": 0.0 if revolute else ctx.number(table["theta"], f"{where}.theta", angle=True),
        "offset": ctx.number(table.get("offset", 0.0), f"{where}.offset", angle=revolute),
        "name": ctx.string(table.get("name", f"link{i}"), f"{where}.name"),
        "joint_name": ctx.string(table.get("joint_name", f"joint{i}"), f"{where}.joint_name"),
        "limits": _limits(ctx, table.get("limits", {}), f"{where}.limits", joint_type),
    }
    if "inertial" in table:
        kwargs["inertial"] = _inertial(ctx, table["inertial"], f"{where}.inertial")
    if "motor" in table:
        sub = ctx.table(table["motor"], f"{where}.motor")
        ctx.keys(sub, _MOTOR_KEYS, {"rotor_inertia", "gear_ratio"}, f"{where}.motor")
        rotor = ctx.number(sub["rotor_inertia"], f"{where}.motor.rotor_inertia")
        ratio = ctx.number(sub["gear_ratio"], f"{where}.motor.gear_ratio")
        if rotor < 0.0:
            raise ctx.error(f"{where}.motor.rotor_inertia", f"must be >= 0, got {rotor!r}")
        if ratio == 0.0:
            raise ctx.error(f"{where}.motor.gear_ratio", "must be non-zero")
        kwargs["motor"] = Motor(rotor, ratio)
    if "friction" in table:
        kwargs["friction"] = _friction(ctx, table["friction"], f"{where}.friction")
    try:
        return DHRow(**kwargs)
    except ModelError as exc:
        raise ctx.error(where, str(exc)) from None


def _configurations(ctx: _Ctx, raw: Any, rows: tuple[DHRow, ...]) -> dict[str, list[float]]:
    """[configurations]: name = one value per joint (angles as expressions, prismatic in m)."""
    table = ctx.table(raw, "[configurations]")
    out: dict[str, list[float]] = {}
    for name, value in table.items():
        where = f"[configurations].{name}"
        if not isinstance(value, list) or len(value) != len(rows):
            raise ctx.error(where, f"expected a list of {len(rows)} joint values, got {value!r}")
        out[name] = [
            ctx.number(v, f"{where}[{k}]", angle=row.is_revolute)
            for k, (v, row) in enumerate(zip(value, rows, strict=True))
        ]
    return out


def _table_from_dict(
    data: Mapping[str, Any], path: str | None, allow_nonphysical: bool = False
) -> DHTable:
    ctx = _Ctx(path, allow_nonphysical)
    ctx.keys(data, _TOP_KEYS, {"robot", "link"}, "top level")
    robot = ctx.table(data["robot"], "[robot]")
    ctx.keys(robot, _ROBOT_KEYS, {"name", "convention"}, "[robot]")
    convention = Convention(
        ctx.string(robot["convention"], "[robot].convention", ("standard", "modified"))
    )
    links = data["link"]
    if not isinstance(links, list) or not links:
        raise ctx.error("[[link]]", "expected at least one [[link]] row")
    rows = tuple(_link(ctx, raw, i, convention) for i, raw in enumerate(links, start=1))
    kwargs: dict[str, Any] = {
        "rows": rows,
        "convention": convention,
        "name": ctx.string(robot["name"], "[robot].name"),
        "source": ctx.string(robot.get("source", ""), "[robot].source"),
        "description": ctx.string(robot.get("description", ""), "[robot].description"),
        "ee": ctx.string(robot.get("ee", "tool"), "[robot].ee"),
        "gravity": np.array(
            ctx.vector(robot.get("gravity", list(DEFAULT_GRAVITY)), "[robot].gravity")
        ),
    }
    if "base" in data:
        kwargs["T_base"] = _placement(ctx, data["base"], "[base]")
    if "tool" in data:
        kwargs["T_tool"] = _placement(ctx, data["tool"], "[tool]")
    if "configurations" in data:
        kwargs["configurations"] = _configurations(ctx, data["configurations"], rows)
    try:
        return DHTable(**kwargs)
    except ModelError as exc:
        raise DHFileError(str(exc), path=path) from None


def loads_dh(text: str, path: str | None = None, *, allow_nonphysical: bool = False) -> DHTable:
    """Parse DH-table TOML text.

    Args:
        text: The file's contents (a leading byte-order mark is accepted).
        path: File name used in error messages.
        allow_nonphysical: Load inertia tensors that are not positive semi-definite or violate
            the triangle inequalities (published data as published), each with a
            :class:`~pinmodel.errors.NonPhysicalInertiaWarning` naming file, row, field and
            the violated conditions. Refused by default.

    Raises:
        DHFileError: the text is empty, binary, not valid TOML or not a valid DH table.
    """
    from pinmodel._text import check_text

    text = check_text(text, path or "<DH text>", DHFileError, "DH table")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DHFileError(f"not valid TOML: {exc}", path=path) from None
    return _table_from_dict(data, path, allow_nonphysical)


def load_dh(path: str | Path, *, allow_nonphysical: bool = False) -> DHTable:
    """Load a DH table file (``.toml``), or a robot of the library by name (see ``robots/``);
    ``allow_nonphysical`` as in :func:`loads_dh`.

    Raises:
        DHFileError: the file is not a valid DH table.
        NotFoundError: no such file or library robot.
    """
    from pinmodel._text import read_text_file
    from pinmodel.library import resolve_dh

    file = resolve_dh(path)
    return loads_dh(
        read_text_file(file, DHFileError, "DH table"),
        str(file),
        allow_nonphysical=allow_nonphysical,
    )
