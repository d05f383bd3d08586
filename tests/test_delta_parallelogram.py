"""The full parallelogram model (two rods per arm on spherical joints, six loops, a redundant
system) against the one-rod model the package uses: the same motor torques, whatever the
parallelogram's width, from a tree state built from the geometry alone."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from pinmodel.delta import Delta
from pinmodel.delta.parallelogram import ParallelogramModel
from pinmodel.errors import InputError


def motions(d: Delta, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    cyl = d.largest_cylinder(levels=60, rays=16)
    r = cyl.radius * np.sqrt(rng.uniform(0, 1, n))
    phi = rng.uniform(0, 2 * np.pi, n)
    P = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(cyl.z_bottom, cyl.z_top, n)])
    return d.igm(P), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))


@pytest.mark.parametrize("name", ["rl5_delta", "clavel_delta"])
def test_the_parallelogram_gives_the_one_rod_torques(name: str) -> None:
    d = Delta.load(name)
    T, TD, TDD = motions(d, 25, 3)
    full = ParallelogramModel(d.geometry, d.masses)
    # the state from the geometry closes all six loops, in position and in velocity
    for k in range(0, 25, 6):
        q, v, _ = full.tree_state(T[k], TD[k], TDD[k])
        assert full.loop_residual(q) < 1e-12
        assert_close(full.constraint_jacobian(q) @ v, np.zeros(18), 1e-12, what="J_c v")
    tau, residual = full.actuator_torques(T, TD, TDD, payload=0.8)
    mb = d.multibody
    mb.set_payload(0.8)
    one_rod = mb.actuator_torques(*mb.tree_state(T, TD, TDD))
    scale = np.abs(one_rod).max()
    assert residual < 1e-10 * scale  # the redundant multipliers balance the passive joints
    assert_close(tau, one_rod, 1e-11 * scale, what="parallelogram vs one rod")
    wide = ParallelogramModel(d.geometry, d.masses, spacing=0.4 * d.geometry.forearm_length)
    assert_close(wide.actuator_torques(T, TD, TDD, 0.8)[0], tau, 1e-11 * scale, what="width")


def test_the_parallelogram_holds_a_payload_by_virtual_work() -> None:
    d = Delta.load("rl5_delta")
    full = ParallelogramModel(d.geometry, d.masses)
    th = d.home() + np.array([0.1, -0.05, 0.2])
    zero = np.zeros(3)
    extra = full.actuator_torques(th, zero, zero, 2.0)[0] - full.actuator_torques(th, zero, zero)[0]
    assert_close(extra[0], d.J(th).T @ (-2.0 * d.gravity), 1e-9, what="J^T m g")


def test_the_parallelogram_rods_really_move() -> None:
    # the rods' rotation enters the torques: massive rods change them, as in the one-rod model
    d = Delta.load("rl5_delta")
    T, TD, TDD = motions(d, 5, 4)
    q, v, _ = ParallelogramModel(d.geometry, d.masses).tree_state(T[0], TD[0], TDD[0])
    rod = ParallelogramModel(d.geometry, d.masses).rod_joints[0][0]
    model = ParallelogramModel(d.geometry, d.masses).model
    j = model.joints[rod]
    assert np.linalg.norm(v[j.idx_v : j.idx_v + 3]) > 1e-3
    assert abs(np.linalg.norm(q[j.idx_q : j.idx_q + 4]) - 1.0) < 1e-12
    assert pin.isNormalized(model, q)


def test_the_parallelogram_needs_a_width() -> None:
    d = Delta.load("rl5_delta")
    with pytest.raises(InputError, match="width > 0"):
        ParallelogramModel(d.geometry, d.masses, spacing=0.0)
