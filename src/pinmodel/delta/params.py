"""The Delta robot's parameters: geometry and mass model (conventions of the course notes).

Base frame: origin at the centre of the base, z up, the platform below the base (z < 0). Arm i
(i = 1, 2, 3) sits at azimuth phi_i; e_i = (cos phi_i, sin phi_i, 0) is its outward radial
direction, the motor axis is t_i = z x e_i through B_i = R e_i. theta_i = 0: arm horizontal,
pointing outwards; theta_i > 0: arm rotated downwards (a positive rotation about t_i). The elbow
is A_i = B_i + L_A (cos theta_i e_i - sin theta_i z); forearm i joins A_i to
P_i = p + r e_i with |A_i - P_i| = L_B; the platform only translates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from pinmodel.errors import ModelError

__all__ = ["DEFAULT_AZIMUTHS_DEG", "DeltaGeometry", "DeltaMasses", "Friction"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
DEFAULT_AZIMUTHS_DEG = (-90.0, 30.0, 150.0)


def _positive(name: str, value: float, *, strict: bool = True) -> float:
    value = float(value)
    if not math.isfinite(value) or value < 0 or (strict and value == 0):
        bound = "> 0" if strict else ">= 0"
        raise ModelError(f"{name} must be a finite number {bound}, got {value!r}")
    return value


@dataclass(frozen=True)
class DeltaGeometry:
    """Dimensions of a rotary Delta robot.

    Attributes:
        base_radius: R, base centre to each motor axis [m].
        platform_radius: r, platform centre to each forearm-platform joint [m].
        arm_length: L_A, motor axis to elbow [m].
        forearm_length: L_B, elbow to platform joint (the parallelogram's length) [m].
        azimuths: phi_1, phi_2, phi_3 [rad], default (-90, 30, 150) deg.
        forearm_spacing: Parallelogram width [m] (drawing and the parallelogram model); 0: none.
        theta_limits: Lower and upper arm angle [rad] (workspace and simulation bookkeeping).
    """

    base_radius: float
    platform_radius: float
    arm_length: float
    forearm_length: float
    azimuths: tuple[float, float, float] = tuple(math.radians(a) for a in DEFAULT_AZIMUTHS_DEG)  # type: ignore[assignment]
    forearm_spacing: float = 0.0
    theta_limits: tuple[float, float] = (-math.pi / 2, math.pi / 2)
    e: FloatArray = field(init=False, repr=False, compare=False)
    t: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        _positive("base_radius", self.base_radius, strict=False)
        _positive("platform_radius", self.platform_radius, strict=False)
        _positive("arm_length", self.arm_length)
        _positive("forearm_length", self.forearm_length)
        _positive("forearm_spacing", self.forearm_spacing, strict=False)
        az = tuple(float(a) for a in self.azimuths)
        if len(az) != 3 or not all(math.isfinite(a) for a in az):
            raise ModelError(f"azimuths must be 3 finite angles, got {plain(self.azimuths)!r}")
        e = np.array([[math.cos(a), math.sin(a), 0.0] for a in az])
        if abs(np.linalg.det(e[:, :2].T @ e[:, :2])) < 1e-6 or _min_gap(az) < math.radians(1):
            raise ModelError(f"azimuths must be three distinct directions, got {az!r}")
        lo, hi = (float(v) for v in self.theta_limits)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ModelError(f"theta_limits must be finite with lower < upper, got {(lo, hi)}")
        R, r, LA, LB = self.base_radius, self.platform_radius, self.arm_length, self.forearm_length
        _check_assembles(R, r, LA, LB, az)
        object.__setattr__(self, "azimuths", az)
        object.__setattr__(self, "theta_limits", (lo, hi))
        object.__setattr__(self, "e", e)
        object.__setattr__(self, "t", np.cross([0.0, 0.0, 1.0], e))
        self.e.flags.writeable = False
        self.t.flags.writeable = False


def plain(value: object) -> object:
    """A value as a message shows it: NumPy scalars, alone or in a tuple or list, as the
    Python numbers they hold (``(0.0, 3)``, never ``(np.float64(0.0), np.int64(3))``)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, list)):
        return type(value)(plain(v) for v in value)
    return value


def _reach_needed(offset: float, az: tuple[float, ...]) -> float:
    """Radius of the smallest circle holding the three points offset * e_i [m].

    The points lie on a circle of radius ``offset``: it is the smallest one unless the three
    fit in an arc shorter than a half-turn (an obtuse triangle); then half the longest chord,
    offset * sin(span / 2), where span = 2 pi - the largest angular gap.
    """
    ordered = sorted(a % (2 * math.pi) for a in az)
    gaps = [ordered[1] - ordered[0], ordered[2] - ordered[1], 2 * math.pi - ordered[2] + ordered[0]]
    widest = max(gaps)
    if widest <= math.pi:
        return offset
    return offset * math.sin((2 * math.pi - widest) / 2)


def _check_assembles(R: float, r: float, LA: float, LB: float, az: tuple[float, ...]) -> None:
    """Refuse dimensions for which no configuration closes the three loops.

    Seen from its platform joint shifted back to the platform centre (P_i - r e_i = p), the
    elbow of arm i runs on a circle of radius L_A about c_i = (R - r) e_i: the platform centre
    p must lie within L_B of each of the three circles, hence within L_A + L_B of every c_i,
    so the c_i must fit in a circle of radius L_A + L_B. With the azimuths around the axis (no
    half-plane holds all three) the smallest such circle is |R - r| about the axis, and the
    condition is also sufficient: equal arm angles theta with |R - r + L_A cos theta| <= L_B
    put the platform on the axis. Clustered azimuths need a smaller circle; only this
    necessary condition is checked then, so no robot that assembles is refused.

    Raises:
        ModelError: |R - r| (or the clustered azimuths' circle) > L_A + L_B.
    """
    offset = abs(R - r)
    need = _reach_needed(offset, az)
    if need <= LA + LB:
        return
    distance = (
        f"|base_radius - platform_radius| = |{R:.6g} - {r:.6g}| = {offset:.6g} m"
        if need == offset
        else f"{need:.6g} m (|base_radius - platform_radius| = {offset:.6g} m, clustered azimuths)"
    )
    raise ModelError(
        "the arms can never meet the platform: wherever the platform is, some arm's motor is "
        f"at least {distance} from its platform joint, more than arm_length + forearm_length = "
        f"{LA:.6g} + {LB:.6g} = {LA + LB:.6g} m, the farthest an arm and its forearm reach; "
        "expected |R - r| <= L_A + L_B (a longer arm or forearm)"
    )


def _min_gap(az: tuple[float, ...]) -> float:
    gaps = []
    for i in range(3):
        for j in range(i + 1, 3):
            d = (az[i] - az[j]) % (2 * math.pi)
            gaps.append(min(d, 2 * math.pi - d))
    return min(gaps)


@dataclass(frozen=True)
class Friction:
    """Joint friction of each motor axis: tau_f = F_v theta_d + F_s sgn(theta_d).

    Attributes:
        viscous: F_v [N m s/rad], on the arm side.
        coulomb: F_s [N m], on the arm side.
    """

    viscous: float = 0.0
    coulomb: float = 0.0

    def __post_init__(self) -> None:
        _positive("friction.viscous", self.viscous, strict=False)
        _positive("friction.coulomb", self.coulomb, strict=False)


@dataclass(frozen=True)
class DeltaMasses:
    """Mass model of the Delta (each arm identical).

    Attributes:
        arm_mass: Mass of one arm [kg].
        arm_com: Distance of the arm's centre of mass from the motor axis, along the arm [m].
        arm_inertia: Arm inertia about its centre of mass, about the motor-axis direction
            [kg m^2].
        elbow_mass: Point mass at each elbow (joints, bearings) [kg].
        forearm_mass: Mass of one forearm (both rods of a parallelogram), uniform slender
            rods [kg].
        platform_mass: Point mass at the platform centre p (platform and tool) [kg].
        rotor_inertia: I_m, motor rotor (and gearbox input) inertia [kg m^2].
        gear_ratio: k_r (motor turns per arm turn); the arm sees the armature k_r^2 I_m.
        gravity: Gravity acceleration vector in the base frame [m/s^2].
        friction: Friction on each motor axis, arm side.
        forearm_ratio: Codourey's lumping ratio of the simplified model: this fraction of each
            forearm's mass at the elbow, the rest on the platform (default 2/3).
    """

    arm_mass: float = 0.0
    arm_com: float = 0.0
    arm_inertia: float = 0.0
    elbow_mass: float = 0.0
    forearm_mass: float = 0.0
    platform_mass: float = 0.0
    rotor_inertia: float = 0.0
    gear_ratio: float = 1.0
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    friction: Friction = Friction()
    forearm_ratio: float = 2.0 / 3.0

    def __post_init__(self) -> None:
        for name in (
            "arm_mass",
            "arm_com",
            "arm_inertia",
            "elbow_mass",
            "forearm_mass",
            "platform_mass",
            "rotor_inertia",
        ):
            _positive(name, getattr(self, name), strict=False)
        _positive("gear_ratio", self.gear_ratio)
        g = tuple(float(v) for v in self.gravity)
        if len(g) != 3 or not all(math.isfinite(v) for v in g):
            raise ModelError(f"gravity must be 3 finite numbers [m/s^2], got {self.gravity!r}")
        object.__setattr__(self, "gravity", g)
        ratio = float(self.forearm_ratio)
        if not (math.isfinite(ratio) and 0.0 <= ratio <= 1.0):
            raise ModelError(f"forearm_ratio must be in [0, 1], got {self.forearm_ratio!r}")
        if not isinstance(self.friction, Friction):
            raise ModelError(f"friction must be a Friction, got {self.friction!r}")

    @property
    def armature(self) -> float:
        """Reflected rotor inertia on each arm axis, k_r^2 I_m [kg m^2]."""
        return self.gear_ratio**2 * self.rotor_inertia

    @property
    def arm_inertia_axis(self) -> float:
        """Arm and elbow inertia about the motor axis (Steiner), rotor excluded [kg m^2]."""
        return self.arm_inertia + self.arm_mass * self.arm_com**2
