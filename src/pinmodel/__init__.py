"""pinmodel: robot modelling in the notation of Siciliano et al. (2009), on Pinocchio.

Modules: :mod:`pinmodel.spatial` (rotations, Euler angles, quaternions, transforms),
:mod:`pinmodel.dh` (DH tables and their file format), :mod:`pinmodel.urdf` (DH -> URDF),
:mod:`pinmodel.robot` (the book's quantities on Pinocchio: :class:`Robot`),
:mod:`pinmodel.reference` (the independent NumPy reference), :mod:`pinmodel.check`
(cross-validation), :mod:`pinmodel.library` (the robot library), :mod:`pinmodel.simulate`
(a simulation run), :mod:`pinmodel.batch` (many runs in lockstep), :mod:`pinmodel.sweep`
(parameter sweeps, on Dask too), :mod:`pinmodel.cli`.

``import pinmodel`` does not import Pinocchio: ``pinmodel.Robot`` and the modules (``pinmodel.ik``,
``pinmodel.control``, ...) are loaded on first use, so the NumPy reference stays independent of
it; ``dir(pinmodel)`` and tab completion list the public names and modules only.
"""

from typing import TYPE_CHECKING, Any

from pinmodel.dh import Convention, DHRow, DHTable, JointType, load_dh, loads_dh
from pinmodel.errors import (
    DHFileError,
    InputError,
    ModelError,
    NotFoundError,
    PinmodelError,
    URDFError,
)

if TYPE_CHECKING:
    from pinmodel.robot import Robot

__version__ = "0.1.0"


# The public modules, each loaded on first use as ``pinmodel.NAME``.
_SUBMODULES = (
    "analytical",
    "batch",
    "check",
    "cli",
    "control",
    "delta",
    "dh",
    "diffkin",
    "errors",
    "ik",
    "inertia",
    "library",
    "plot",
    "reference",
    "robot",
    "simulate",
    "spatial",
    "sweep",
    "symbolic",
    "trajectory",
    "urdf",
    "viewer",
)


def __getattr__(name: str) -> Any:
    if name == "Robot":
        from pinmodel.robot import Robot

        return Robot
    if name in _SUBMODULES:
        import importlib

        return importlib.import_module(f"pinmodel.{name}")
    raise AttributeError(f"module 'pinmodel' has no attribute {name!r}")


def __dir__() -> list[str]:  # the public API (tab completion, dir()): names and modules
    return sorted({*__all__, *_SUBMODULES})


__all__ = [
    "Convention",
    "DHFileError",
    "DHRow",
    "DHTable",
    "InputError",
    "JointType",
    "ModelError",
    "NotFoundError",
    "PinmodelError",
    "Robot",
    "URDFError",
    "__version__",
    "load_dh",
    "loads_dh",
]
