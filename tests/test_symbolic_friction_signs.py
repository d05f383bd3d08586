"""Coulomb friction's sign at its edges in the generated code: at rest it is 0 (sgn(0) = 0),
moving it is F_s+ forward and -F_s- backward, per joint, in the NumPy and the C functions of
tau, against the facade (Pinocchio's RNEA plus the robot's friction law)."""

from __future__ import annotations

import ctypes
import dataclasses
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("sympy")

import pinmodel
from pinmodel.dh import Friction
from pinmodel.robot import Robot
from pinmodel.symbolic import derive

# joint 1 asymmetric (F_s+ = 3, F_s- = 1), joint 2 symmetric, both viscous
FRICTION = (Friction(0.4, coulomb_positive=3.0, coulomb_negative=1.0), Friction(0.2, 2.0))
SPEEDS = [(0.0, 0.0), (0.5, 0.0), (-0.5, 0.0), (0.0, 0.7), (0.0, -0.7), (1e-300, -1e-300)]


@pytest.fixture(scope="module")
def arm():
    table = pinmodel.load_dh("two_link_planar")
    rows = tuple(
        dataclasses.replace(r, friction=f) for r, f in zip(table.rows, FRICTION, strict=True)
    )
    table = dataclasses.replace(table, rows=rows)
    return table, derive(table, progress=False), Robot.from_dh(table)


def _expected(robot, q, qd, qdd):
    tau = robot.inverse_dynamics(q, qd, qdd)
    # the law by hand: F_v qd + F_s+ (qd > 0) - F_s- (qd < 0), and nothing at rest
    by_hand = np.array([f.viscous * v + (f.coulomb_positive if v > 0 else 0.0)
                        - (f.coulomb_negative if v < 0 else 0.0)
                        for f, v in zip(FRICTION, qd, strict=True)])  # fmt: skip
    rigid = robot.inverse_dynamics(q, qd, qdd) - robot.friction(qd)
    np.testing.assert_allclose(tau, rigid + by_hand, atol=1e-12)
    return tau


@pytest.mark.parametrize("speed", SPEEDS)
def test_python_tau_has_the_coulomb_sign_of_each_joint(arm, speed):
    _table, model, robot = arm
    tau = model.numpy_function("tau")
    q, qd, qdd = np.array([0.3, -0.8]), np.array(speed), np.array([0.5, -1.0])
    np.testing.assert_allclose(tau(q, qd, qdd), _expected(robot, q, qd, qdd), atol=1e-10)


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_c_tau_has_the_coulomb_sign_of_each_joint(arm):
    table, model, robot = arm
    with tempfile.TemporaryDirectory() as tmp:
        src, lib = Path(tmp) / "tau.c", Path(tmp) / "tau.so"
        src.write_text(model.to_c(["tau"]), encoding="utf-8")
        subprocess.run(["cc", "-std=c99", "-O1", "-shared", "-fPIC", "-o", str(lib), str(src),
                        "-lm"], check=True)  # fmt: skip
        so = ctypes.CDLL(str(lib))
    ptr = ctypes.POINTER(ctypes.c_double)
    f = getattr(so, f"pinmodel_{table.name}_tau")
    for speed in SPEEDS:
        q, qd, qdd = np.array([0.3, -0.8]), np.array(speed), np.array([0.5, -1.0])
        out = np.zeros(2)
        f(*(a.ctypes.data_as(ptr) for a in (q, qd, qdd, out)))
        np.testing.assert_allclose(out, _expected(robot, q, qd, qdd), atol=1e-10, err_msg=speed)
