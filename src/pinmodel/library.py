"""Where robots come from: the DH tables of ``robots/`` and the URDFs of example-robot-data.

example-robot-data 6.x installs only its robot files, under the cmeel prefix
(``<site-packages>/cmeel.prefix/share/example-robot-data/robots``); its Python loaders are a
separate package that pins an old version, so pinmodel finds the files itself.
"""

from __future__ import annotations

import math
import site
import sys
import sysconfig
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from pinmodel.errors import NotFoundError, did_you_mean

__all__ = [
    "EXAMPLE_ROBOTS",
    "ROBOT_NAMES_HELP",
    "ExampleRobot",
    "RobotSpec",
    "dh_names",
    "example_robot",
    "example_robot_data_dir",
    "resolve_dh",
    "resolve_robot",
    "robots_dir",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


def robots_dir() -> Path:
    """The directory of pinmodel's DH tables (in the wheel, or ``robots/`` of a checkout)."""
    packaged = Path(__file__).resolve().parent / "_robots"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[2] / "robots"


def _is_delta_file(path: Path) -> bool:
    try:
        head = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    from pinmodel.delta.io import is_delta_text

    return is_delta_text(head)


@cache
def _library() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(DH table names, Delta names) of the library's ``.toml`` files."""
    dh: list[str] = []
    delta: list[str] = []
    for p in sorted(robots_dir().glob("*.toml")):
        (delta if _is_delta_file(p) else dh).append(p.stem)
    return tuple(dh), tuple(delta)


def dh_names() -> list[str]:
    """Names of the DH tables in the library, sorted."""
    return list(_library()[0])


def delta_names() -> list[str]:
    """Names of the Delta robots (``[delta]`` files) in the library, sorted."""
    return list(_library()[1])


def resolve_delta(name_or_path: str | Path) -> Path:
    """A ``[delta]`` file from a path, or from a library name such as ``"rl5_delta"``.

    Raises:
        NotFoundError: neither an existing file nor a library Delta (the message lists them).
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    text = str(name_or_path)
    if "/" not in text and path.suffix == "" and text in delta_names():
        return robots_dir() / f"{text}.toml"
    if path.exists():
        raise NotFoundError(f"{path}: not a file")
    raise NotFoundError(
        f"no Delta file or library Delta {text!r}; library Deltas: {', '.join(delta_names())}"
    )


def resolve_dh(name_or_path: str | Path) -> Path:
    """A DH table file from a path, or from a library name such as ``"puma560"``.

    Raises:
        NotFoundError: neither an existing file nor a library name; the message lists the names.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    if isinstance(name_or_path, str) and "/" not in name_or_path and path.suffix == "":
        candidate = robots_dir() / f"{name_or_path}.toml"
        if candidate.is_file() and name_or_path in dh_names():
            return candidate
        if name_or_path in delta_names():
            raise NotFoundError(
                f"{name_or_path!r} is a Delta robot, not a DH table: use "
                f"pinmodel.delta.Delta.load({name_or_path!r})"
            )
    if path.exists():
        raise NotFoundError(f"{path}: not a file")
    raise NotFoundError(
        f"no DH table file or library robot {str(name_or_path)!r}"
        f"{did_you_mean(str(name_or_path), dh_names())}; library robots: {', '.join(dh_names())}"
    )


@cache
def example_robot_data_dir() -> Path | None:
    """example-robot-data's ``robots`` directory, or None when it is not installed."""
    roots = [*sys.path, sysconfig.get_paths()["purelib"], *site.getsitepackages()]
    for root in roots:
        candidate = Path(root) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if candidate.is_dir():
            return candidate
    return None


@dataclass(frozen=True)
class ExampleRobot:
    """An example-robot-data arm pinmodel knows how to load.

    Attributes:
        urdf: URDF path relative to example-robot-data's ``robots`` directory.
        ee: Default end-effector frame name.
    """

    urdf: str
    ee: str
    locked: tuple[str, ...] = ()
    """Joints that are not part of the arm (a gripper's fingers): held at 0 by
    ``pinmodel check`` and the serial-chain tools."""
    configurations: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    """Named configurations of the arm's q (its ``locked`` joints held), with their source."""


_PI = math.pi
# Universal Robots' ROS 2 driver, ur_moveit_config/srdf/ur_macro.srdf.xacro (commit 09318d16):
# 'home' (upper arm vertical) and 'up' (the whole arm vertical), -1.5707 there for -pi/2.
_UR = {"home": (0.0, -_PI / 2, 0.0, 0.0, 0.0, 0.0), "up": (0.0, -_PI / 2, 0.0, -_PI / 2, 0.0, 0.0)}
# Franka's start pose (franka_ros, franka_gazebo/launch/robot.launch, commit 3a632b00; the
# 'default' state of example-robot-data's panda.srdf rounds the same numbers).
_PANDA = {"ready": (0.0, -_PI / 4, 0.0, -3 * _PI / 4, 0.0, _PI / 2, _PI / 4)}


EXAMPLE_ROBOTS: dict[str, ExampleRobot] = {
    "ur3": ExampleRobot("ur_description/urdf/ur3_robot.urdf", "tool0", configurations=_UR),
    "ur5": ExampleRobot("ur_description/urdf/ur5_robot.urdf", "tool0", configurations=_UR),
    "ur10": ExampleRobot("ur_description/urdf/ur10_robot.urdf", "tool0", configurations=_UR),
    "panda": ExampleRobot(
        "panda_description/urdf/panda.urdf",
        "panda_hand",
        ("panda_finger_joint1", "panda_finger_joint2"),
        configurations=_PANDA,
    ),
    "kinova": ExampleRobot("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
    "xarm7": ExampleRobot("xarm_description/urdf/xarm7.urdf", "link_eef"),
    "z1": ExampleRobot("z1_description/urdf/z1.urdf", "link06", ("jointGripper",)),
    # its jaw joint is named "gripper" like the link the arm ends with: the link is the ee
    "so100": ExampleRobot("so_arm_description/urdf/so100.urdf", "gripper", ("gripper",)),
    "double_pendulum": ExampleRobot(
        "double_pendulum_description/urdf/double_pendulum_simple.urdf", "link3"
    ),
}
"""Fixed-base arms of example-robot-data, by short name."""


def example_robot(name: str) -> tuple[Path, Path, str]:
    """URDF path, package directory (for ``package://`` meshes) and end-effector of an example.

    Raises:
        NotFoundError: unknown name (the message lists the known ones), or example-robot-data
            missing.
    """
    if name not in EXAMPLE_ROBOTS:
        raise NotFoundError(
            f"unknown example robot {name!r}{did_you_mean(name, EXAMPLE_ROBOTS)}; known: "
            f"{', '.join(sorted(EXAMPLE_ROBOTS))}"
        )
    root = example_robot_data_dir()
    if root is None:
        raise NotFoundError(
            "example-robot-data is not installed: pip install 'example-robot-data>=4.1'"
        )
    spec = EXAMPLE_ROBOTS[name]
    path = root / spec.urdf
    if not path.is_file():
        raise NotFoundError(f"example-robot-data has no {spec.urdf} (looked in {root})")
    return path, root, spec.ee


@dataclass(frozen=True)
class RobotSpec:
    """What a robot name of the command line designates (see :func:`resolve_robot`).

    Attributes:
        kind: "urdf" (a URDF file), "example" (an example-robot-data arm), "dh" (a DH table)
            or "delta" (a ``[delta]`` file: a parallel Delta robot).
        urdf: The URDF file, for "urdf" and "example".
        table: The DH table, for "dh".
        delta: The :class:`~pinmodel.delta.Delta`, for "delta".
        ee: The default end-effector frame, when the source names one.
        locked: Joints held at a value (an example arm's gripper).
        configurations: Named configurations of an example arm (see :class:`ExampleRobot`).
        package_root: Where ``package://`` meshes of an example arm live.
        allow_nonphysical: Load non-physical inertias with a warning (see
            :meth:`pinmodel.robot.Robot.from_urdf`).
    """

    kind: str
    urdf: Path | None = None
    table: Any = None
    ee: str | None = None
    locked: dict[str, float] = field(default_factory=dict)
    configurations: Mapping[str, tuple[float, ...]] = field(default_factory=dict)
    package_root: Path | None = None
    delta: Any = None
    allow_nonphysical: bool = False


def resolve_robot(name: str | Path, *, allow_nonphysical: bool = False) -> RobotSpec:
    """A robot name as every ``pinmodel`` command reads it: a ``.urdf`` file; ``example:NAME``
    (or a plain example-robot-data name that no library DH table has: ``ur5`` is the DH table,
    ``example:ur5`` the URDF); a Delta (library name, or a ``.toml`` file with a ``[delta]``
    table); else a DH table (library name or ``.toml`` file). ``allow_nonphysical``: load
    non-physical inertias with a warning naming each (a DH table now, a URDF when the spec is
    loaded); refused by default.

    Raises:
        NotFoundError: no such file, example or table (the message lists the names).
        DHFileError: the DH table file is not valid.
    """
    from pinmodel.dh import load_dh

    text = str(name)
    path = Path(text)
    if path.suffix.lower() == ".urdf":
        if not path.is_file():
            raise NotFoundError(f"{path}: no such URDF file")
        return RobotSpec("urdf", urdf=path, allow_nonphysical=allow_nonphysical)
    example = text.removeprefix("example:")
    if text.startswith("example:") or (
        example in EXAMPLE_ROBOTS and not path.exists() and example not in dh_names()
    ):
        urdf, root, ee = example_robot(example)
        locked = dict.fromkeys(EXAMPLE_ROBOTS[example].locked, 0.0)
        return RobotSpec(
            "example",
            urdf=urdf,
            ee=ee,
            locked=locked,
            configurations=EXAMPLE_ROBOTS[example].configurations,
            package_root=root,
            allow_nonphysical=allow_nonphysical,
        )
    if (path.is_file() and _is_delta_file(path)) or (
        not path.exists() and "/" not in text and text in delta_names()
    ):
        from pinmodel.delta import Delta

        return RobotSpec("delta", delta=Delta.load(text))
    if path.exists() or text in dh_names():
        return RobotSpec(
            "dh",
            table=load_dh(text, allow_nonphysical=allow_nonphysical),
            allow_nonphysical=allow_nonphysical,
        )
    known = [*dh_names(), *delta_names(), *(f"example:{e}" for e in EXAMPLE_ROBOTS)]
    raise NotFoundError(
        f"no robot named {text!r}{did_you_mean(text, known)}: not a file, and not a library "
        f"robot. {ROBOT_NAMES_HELP} "
        f"DH tables: {', '.join(dh_names())}; Deltas: {', '.join(delta_names())}; "
        f"example-robot-data arms (example:NAME): {', '.join(sorted(EXAMPLE_ROBOTS))}"
    )


ROBOT_NAMES_HELP = (
    "A robot is a DH table or Delta file (.toml), a URDF file (.urdf), a library name "
    "(robots/: a DH table or a Delta), or example:NAME for an example-robot-data arm (a plain "
    "NAME also works when no library table has it: ur5 is the DH table, example:ur5 the URDF)."
)
"""How every command reads a robot name (shown in the commands' help)."""
