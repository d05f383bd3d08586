"""The ``[delta]`` TOML format: a Delta robot's geometry, masses, motors and friction.

Same rules as the DH format (``robots/README.md``): every key known, numbers finite, angles as
safe expressions (``"30 deg"``, ``"pi/6"``), and errors that name the file, the table and the
field (:class:`~pinmodel.errors.DHFileError`)::

    [delta]
    name = "lab_delta"
    source = "where the numbers come from"
    base_radius = 0.2           # R [m]
    platform_radius = 0.05      # r [m]
    arm_length = 0.25           # L_A [m]
    forearm_length = 0.6        # L_B [m]
    azimuths = ["-90 deg", "30 deg", "150 deg"]
    forearm_spacing = 0.06      # [m], optional
    theta_limits = ["-40 deg", "100 deg"]
    gravity = [0, 0, -9.81]

    [delta.mass]                # [kg], [m], [kg m^2]
    arm_mass = 0.3
    arm_com = 0.1
    arm_inertia = 1e-3
    elbow_mass = 0.05
    forearm_mass = 0.1
    platform_mass = 0.2
    forearm_ratio = "2/3"       # Codourey's lumping ratio of the simplified model

    [delta.motor]
    rotor_inertia = 1e-5        # I_m [kg m^2]
    gear_ratio = 10             # k_r
    peak_torque = 1.0           # at the motor shaft [N m], optional (sizing)
    rated_torque = 0.3          # continuous, at the motor shaft [N m], optional (sizing)
    max_speed = "6000 rpm"      # at the motor shaft, optional (sizing)

    [delta.friction]            # on each arm axis, arm side
    viscous = 0.0               # F_v [N m s/rad]
    coulomb = 0.0               # F_s [N m]
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pinmodel.delta.params import DeltaGeometry, DeltaMasses, Friction
from pinmodel.dh.expr import ExpressionError, parse_expression
from pinmodel.dh.io import _Ctx as _DHCtx
from pinmodel.errors import DHFileError, ModelError

__all__ = ["DeltaSpec", "MotorRatings", "is_delta_text", "loads_delta"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


_DELTA_KEYS = {
    "name", "source", "description", "base_radius", "platform_radius", "arm_length",
    "forearm_length", "azimuths", "forearm_spacing", "theta_limits", "gravity", "mass", "motor",
    "friction",
}  # fmt: skip
_REQUIRED = {"name", "base_radius", "platform_radius", "arm_length", "forearm_length"}
_MASS_KEYS = {
    "arm_mass", "arm_com", "arm_inertia", "elbow_mass", "forearm_mass", "platform_mass",
    "forearm_ratio",
}  # fmt: skip
_MOTOR_KEYS = {"rotor_inertia", "gear_ratio", "peak_torque", "rated_torque", "max_speed"}
_FRICTION_KEYS = {"viscous", "coulomb"}


@dataclass(frozen=True)
class MotorRatings:
    """A motor's catalogue figures for sizing, at the motor shaft (None: not given).

    Attributes:
        peak_torque: Peak torque [N m].
        rated_torque: Continuous (rated) torque, compared with the RMS torque [N m].
        max_speed: Maximum speed [rad/s].
    """

    peak_torque: float | None = None
    rated_torque: float | None = None
    max_speed: float | None = None


@dataclass(frozen=True)
class DeltaSpec:
    """A parsed ``[delta]`` file."""

    name: str
    geometry: DeltaGeometry
    masses: DeltaMasses
    ratings: MotorRatings
    source: str = ""
    description: str = ""
    path: str | None = None


def is_delta_text(text: str) -> bool:
    """True when a TOML document has a top-level ``[delta]`` table (not a DH table)."""
    try:
        data = tomllib.loads(text.lstrip("\ufeff"))
    except tomllib.TOMLDecodeError:
        return False
    return "delta" in data


class _Ctx(_DHCtx):
    """The DH loader's error context (file, table, field), with speeds in rpm, bounds and
    vectors of any length."""

    def number(self, value: Any, where: str, *, angle: bool = False, speed: bool = False) -> float:
        if isinstance(value, bool):
            raise self.error(where, f"expected a number, got boolean {value!r}")
        if isinstance(value, (int, float)):
            result = float(value)
        elif isinstance(value, str):
            text = value.strip()
            scale = 1.0
            if speed and text.endswith("rpm"):
                text, scale = text[:-3], 2.0 * math.pi / 60.0
            try:
                result = parse_expression(text, angle=angle) * scale
            except ExpressionError as exc:
                raise self.error(where, str(exc)) from None
        else:
            raise self.error(where, f"expected a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(result):
            raise self.error(where, f"must be finite, got {value!r}")
        return result

    def nonneg(self, value: Any, where: str, *, strict: bool = False, **kw: bool) -> float:
        x = self.number(value, where, **kw)
        if x < 0 or (strict and x == 0):
            raise self.error(where, f"must be {'> 0' if strict else '>= 0'}, got {value!r}")
        return x

    def vector_n(self, value: Any, n: int, where: str, *, angle: bool = False) -> list[float]:
        if not isinstance(value, list) or len(value) != n:
            raise self.error(where, f"expected a list of {n} numbers, got {value!r}")
        return [self.number(v, f"{where}[{k}]", angle=angle) for k, v in enumerate(value)]


def _from_dict(data: dict[str, Any], path: str | None) -> DeltaSpec:
    ctx = _Ctx(path)
    ctx.keys(data, {"delta"}, {"delta"}, "top level")
    d = ctx.table(data["delta"], "[delta]")
    ctx.keys(d, _DELTA_KEYS, _REQUIRED, "[delta]")
    geo_kw: dict[str, Any] = {}
    for key in ("base_radius", "platform_radius"):
        geo_kw[key] = ctx.nonneg(d[key], f"[delta].{key}")
    for key in ("arm_length", "forearm_length"):
        geo_kw[key] = ctx.nonneg(d[key], f"[delta].{key}", strict=True)
    if "azimuths" in d:
        geo_kw["azimuths"] = tuple(ctx.vector_n(d["azimuths"], 3, "[delta].azimuths", angle=True))
    if "forearm_spacing" in d:
        geo_kw["forearm_spacing"] = ctx.nonneg(d["forearm_spacing"], "[delta].forearm_spacing")
    if "theta_limits" in d:
        lo, hi = ctx.vector_n(d["theta_limits"], 2, "[delta].theta_limits", angle=True)
        if not lo < hi:
            raise ctx.error(
                "[delta].theta_limits", f"lower must be < upper, got {d['theta_limits']}"
            )
        geo_kw["theta_limits"] = (lo, hi)
    mass_kw: dict[str, Any] = {}
    if "gravity" in d:
        mass_kw["gravity"] = tuple(ctx.vector_n(d["gravity"], 3, "[delta].gravity"))
    if "mass" in d:
        mt = ctx.table(d["mass"], "[delta.mass]")
        ctx.keys(mt, _MASS_KEYS, set(), "[delta.mass]")
        for key, value in mt.items():
            mass_kw[key] = ctx.nonneg(value, f"[delta.mass].{key}")
        if mass_kw.get("forearm_ratio", 0.0) > 1.0:
            raise ctx.error(
                "[delta.mass].forearm_ratio", f"must be in [0, 1], got {mt['forearm_ratio']!r}"
            )
    ratings: dict[str, float] = {}
    if "motor" in d:
        mo = ctx.table(d["motor"], "[delta.motor]")
        ctx.keys(mo, _MOTOR_KEYS, set(), "[delta.motor]")
        if "rotor_inertia" in mo:
            mass_kw["rotor_inertia"] = ctx.nonneg(
                mo["rotor_inertia"], "[delta.motor].rotor_inertia"
            )
        if "gear_ratio" in mo:
            mass_kw["gear_ratio"] = ctx.nonneg(
                mo["gear_ratio"], "[delta.motor].gear_ratio", strict=True
            )
        for key in ("peak_torque", "rated_torque", "max_speed"):
            if key in mo:
                ratings[key] = ctx.nonneg(
                    mo[key], f"[delta.motor].{key}", strict=True, speed=key == "max_speed"
                )
    if "friction" in d:
        fr = ctx.table(d["friction"], "[delta.friction]")
        ctx.keys(fr, _FRICTION_KEYS, set(), "[delta.friction]")
        mass_kw["friction"] = Friction(
            **{k: ctx.nonneg(v, f"[delta.friction].{k}") for k, v in fr.items()}
        )
    try:
        geo = DeltaGeometry(**geo_kw)
        masses = DeltaMasses(**mass_kw)
    except ModelError as exc:
        raise DHFileError(str(exc), path=path, where="[delta]") from None
    return DeltaSpec(
        name=ctx.string(d["name"], "[delta].name"),
        geometry=geo,
        masses=masses,
        ratings=MotorRatings(**ratings),
        source=ctx.string(d.get("source", ""), "[delta].source"),
        description=ctx.string(d.get("description", ""), "[delta].description"),
        path=path,
    )


def loads_delta(text: str, path: str | None = None) -> DeltaSpec:
    """Parse ``[delta]`` TOML text (a leading byte-order mark is accepted).

    Raises:
        DHFileError: not TOML, or not a valid Delta description (file, table, field named).
    """
    from pinmodel._text import check_text

    text = check_text(text, path or "<Delta text>", DHFileError, "Delta")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DHFileError(f"not valid TOML: {exc}", path=path) from None
    return _from_dict(data, path)


def load_delta_file(path: str | Path) -> DeltaSpec:
    """Read a ``[delta]`` file.

    Raises:
        DHFileError: unreadable, not UTF-8, or not a valid Delta description.
    """
    from pinmodel._text import read_text_file

    return loads_delta(read_text_file(path, DHFileError, "Delta"), str(path))
