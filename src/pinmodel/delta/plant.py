"""The Delta's closed chain as a plant of :func:`pinmodel.simulate.simulate`.

The simulator integrates the tree's 12 coordinates x (arm angles, universal angles, platform
position: all Euclidean, so x + h xd is a valid step) with Pinocchio's constrained dynamics;
the loops are held by Baumgarte stabilisation, and the sensors, controllers and results see
the three arm angles theta = x[ACTUATED].
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pinmodel.delta.multibody import ACTUATED, DeltaMultibody

__all__ = ["ClosedChainPlant"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]


class ClosedChainPlant:
    """A Delta and its constrained multibody model, ready for simulation.

    Attributes:
        robot: The :class:`~pinmodel.delta.Delta`.
        multibody: The :class:`~pinmodel.delta.multibody.DeltaMultibody` (with the payload and
            Baumgarte gains).
        nx: Number of integrated coordinates (12). actuated: Indices of theta in x.
    """

    is_plant = True
    nx = 12
    actuated = ACTUATED

    def __init__(self, robot: Any, multibody: DeltaMultibody) -> None:
        self.robot, self.multibody = robot, multibody
        self.n = robot.n
        self.name = robot.name
        self.joint_names = robot.joint_names
        self.continuous_joints = robot.continuous_joints
        self.lower, self.upper = robot.lower, robot.upper
        self.kinematic_only = robot.kinematic_only
        m = robot.masses
        self._fv, self._fs = m.friction.viscous, m.friction.coulomb
        self._tau = np.zeros(12)
        self._regular = multibody.tree_is_regular
        mb = multibody
        self._args = (mb.model, mb.data)
        self._loops = (mb.cmodels, mb.cdatas, mb.prox)

    @property
    def payload(self) -> float:
        """The point mass on the platform [kg]."""
        return float(self.multibody._payload)

    def check_assembly(self, theta: FloatArray, what: str = "theta") -> None:
        """:meth:`pinmodel.delta.Delta.check_assembly` of the plant's robot."""
        self.robot.check_assembly(theta, what)

    def initial_state(
        self, theta: FloatArray, theta_d: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """The tree state (x, xd), (12,) each, of the closed chain at (theta, theta_d)."""
        q, v, _ = self.multibody.tree_state(theta, theta_d, np.zeros(3))
        return q[0], v[0]

    def __call__(self, x: FloatArray, xd: FloatArray, tau: FloatArray) -> FloatArray:
        """Tree accelerations (12,) under the motor torques tau (3,) [N m], friction included."""
        t = self._tau
        t[ACTUATED] = tau
        if self._fv or self._fs:
            td = xd[ACTUATED]
            t[ACTUATED] -= self._fv * td + self._fs * np.sign(td)
        if self._regular:
            model, data = self._args
            return pin.constraintDynamics(model, data, x, xd, t, *self._loops)
        return self.multibody.accelerations(x, xd, t[ACTUATED], method="kkt")

    def loop_residual(self, X: FloatArray) -> FloatArray:
        """Largest loop-closure error of each state, (N,) [m]."""
        return self.multibody.loop_residual(X).max(axis=1)
