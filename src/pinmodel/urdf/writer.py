"""Writing the URDF intermediate representation as XML (``xml.etree.ElementTree``)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pinmodel._files import atomic_output
from pinmodel.errors import PinmodelError
from pinmodel.urdf.ir import Box, Cylinder, Geometry, Mesh, Robot, Sphere, Visual

__all__ = ["matrix_to_urdf_rpy", "urdf_to_string", "write_urdf"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


# Values this small are rounding noise of cos(pi/2) and friends: written as 0 for readability.
_SNAP = 1e-15


def _num(x: float) -> str:
    x = float(x)
    if abs(x) < _SNAP:
        return "0"
    return repr(x)


def _nums(values: object) -> str:
    return " ".join(_num(v) for v in np.asarray(values, dtype=np.float64).reshape(-1))


def matrix_to_urdf_rpy(R: NDArray[np.float64]) -> tuple[float, float, float]:
    """URDF (roll, pitch, yaw) of R, with R = Rz(yaw) Ry(pitch) Rx(roll).

    At pitch = +-pi/2 the split between roll and yaw is free; roll = 0 is chosen.
    """
    cos_pitch = math.hypot(R[0, 0], R[1, 0])
    pitch = math.atan2(-R[2, 0], cos_pitch)
    if cos_pitch > 1e-12:
        yaw = math.atan2(R[1, 0], R[0, 0])
        roll = math.atan2(R[2, 1], R[2, 2])
    else:  # gimbal lock: R = Rz(yaw) Ry(+-pi/2) with roll folded into yaw
        roll = 0.0
        yaw = math.atan2(-R[0, 1], R[1, 1])
    return roll, pitch, yaw


def _origin(parent: ET.Element, T: NDArray[np.float64]) -> None:
    if np.array_equal(T, np.eye(4)):
        return
    ET.SubElement(
        parent,
        "origin",
        xyz=_nums(T[:3, 3]),
        rpy=_nums(matrix_to_urdf_rpy(T[:3, :3])),
    )


def _geometry(parent: ET.Element, geometry: Geometry) -> None:
    element = ET.SubElement(parent, "geometry")
    if isinstance(geometry, Cylinder):
        ET.SubElement(
            element, "cylinder", radius=_num(geometry.radius), length=_num(geometry.length)
        )
    elif isinstance(geometry, Box):
        ET.SubElement(element, "box", size=_nums(geometry.size))
    elif isinstance(geometry, Sphere):
        ET.SubElement(element, "sphere", radius=_num(geometry.radius))
    elif isinstance(geometry, Mesh):
        ET.SubElement(element, "mesh", filename=geometry.filename, scale=_nums(geometry.scale))
    else:  # pragma: no cover - the union is closed
        raise PinmodelError(f"unknown geometry {geometry!r}")


def _visual(parent: ET.Element, visual: Visual) -> None:
    attrs = {"name": visual.name} if visual.name else {}
    element = ET.SubElement(parent, "visual", attrs)
    _origin(element, visual.origin)
    _geometry(element, visual.geometry)
    if visual.material:
        ET.SubElement(element, "material", name=visual.material)


def to_element(robot: Robot) -> ET.Element:
    """The ``<robot>`` element of a robot."""
    root = ET.Element("robot", name=robot.name)
    for material in robot.materials:
        element = ET.SubElement(root, "material", name=material.name)
        ET.SubElement(element, "color", rgba=_nums(material.rgba))
    for link in robot.links:
        element = ET.SubElement(root, "link", name=link.name)
        if link.inertial is not None:
            inertial = ET.SubElement(element, "inertial")
            _origin(inertial, link.inertial.origin)
            ET.SubElement(inertial, "mass", value=_num(link.inertial.mass))
            I = link.inertial.inertia
            ET.SubElement(
                inertial,
                "inertia",
                ixx=_num(I[0, 0]),
                ixy=_num(I[0, 1]),
                ixz=_num(I[0, 2]),
                iyy=_num(I[1, 1]),
                iyz=_num(I[1, 2]),
                izz=_num(I[2, 2]),
            )
        for visual in link.visuals:
            _visual(element, visual)
    for joint in robot.joints:
        element = ET.SubElement(root, "joint", name=joint.name, type=joint.type)
        _origin(element, joint.origin)
        ET.SubElement(element, "parent", link=joint.parent)
        ET.SubElement(element, "child", link=joint.child)
        if joint.type != "fixed":
            ET.SubElement(element, "axis", xyz=_nums(joint.axis))
        if joint.limit is not None:
            ET.SubElement(
                element,
                "limit",
                lower=_num(joint.limit.lower),
                upper=_num(joint.limit.upper),
                velocity=_num(joint.limit.velocity),
                effort=_num(joint.limit.effort),
            )
        if joint.dynamics is not None:
            ET.SubElement(
                element,
                "dynamics",
                damping=_num(joint.dynamics.damping),
                friction=_num(joint.dynamics.friction),
            )
    ext = robot.extension
    if ext is not None:
        element = ET.SubElement(root, "pinmodel", version="1")
        ET.SubElement(element, "gravity", xyz=_nums(ext.gravity))
        if ext.ee:
            ET.SubElement(element, "end_effector", frame=ext.ee)
        if ext.dh_convention:
            ET.SubElement(element, "dh", convention=ext.dh_convention)
        if ext.source:
            ET.SubElement(element, "source").text = ext.source
        for motor in ext.motors:
            ET.SubElement(
                element,
                "motor",
                joint=motor.joint,
                rotor_inertia=_num(motor.rotor_inertia),
                gear_ratio=_num(motor.gear_ratio),
                armature=_num(motor.armature),
            )
        for coulomb in ext.coulomb:
            ET.SubElement(
                element,
                "friction",
                joint=coulomb.joint,
                coulomb_positive=_num(coulomb.positive),
                coulomb_negative=_num(coulomb.negative),
            )
    return root


_HEADER = (
    "<!-- Written by pinmodel. The <pinmodel> element holds what URDF cannot: gravity, the\n"
    "     end-effector frame, motor data (armature = gear_ratio^2 * rotor_inertia [kg m^2]) and\n"
    "     asymmetric Coulomb friction (<friction coulomb_positive> for qd > 0,\n"
    "     <friction coulomb_negative> the magnitude for qd < 0; <dynamics friction> holds their\n"
    "     mean). Other URDF tools ignore it. -->\n"
)


def urdf_to_string(robot: Robot) -> str:
    """The URDF text of a robot, indented, with an XML declaration."""
    root = to_element(robot)
    ET.indent(root, space="  ")
    body = ET.tostring(root, encoding="unicode")
    return '<?xml version="1.0" encoding="utf-8"?>\n' + _HEADER + body + "\n"


def write_urdf(robot: Robot | str, path: str | Path, *, force: bool = False) -> Path:
    """Write a URDF atomically: a temporary file in the same directory, then a rename.

    Args:
        robot: The robot, or URDF text.
        path: Output file.
        force: Overwrite an existing file.

    Raises:
        FileExistsPinmodelError: the file exists and ``force`` is false.
    """
    text = robot if isinstance(robot, str) else urdf_to_string(robot)
    with atomic_output(path, force=force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
