"""The Delta's kinematic branches at their edges: which side of the line B_i P_i the elbow
takes on each IGM branch, the two branches meeting on the workspace boundary (the arm and
its forearm in line, stretched or folded), and the DGM's two roots meeting where the
platform reaches the elbows' plane. Exact binary dimensions put the boundary points exactly
on the boundary; the expected angles are worked out by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.delta import Delta, UnreachableError

Z = np.array([0.0, 0.0, 1.0])
# azimuth 0 for arm 1 (e_1 = x), binary lengths: R = 1/4, r = 1/8, L_A = 1/8, L_B = 1/2
BINARY = dict(azimuths=(0.0, 2 * math.pi / 3, 4 * math.pi / 3))


def binary() -> Delta:
    return Delta(0.25, 0.125, 0.125, 0.5, **BINARY)  # type: ignore[arg-type]


def outward_side(d: Delta, P: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Per point and arm, (A_i - B_i) . n: n is the unit normal to B_i P_i in the arm's plane
    that points away from the axis (positive e_i part). > 0: the elbow is out."""
    g = d.geometry
    e = np.array([[math.cos(a), math.sin(a), 0.0] for a in g.azimuths])
    c = P[:, None, :] + g.platform_radius * e - g.base_radius * e  # B_i -> P_i
    cu, cw = np.einsum("nij,ij->ni", c, e), c[..., 2]
    nu, nw = -cw, cu  # c rotated by a quarter turn in the (e_i, z) plane
    flip = np.where(nu < 0, -1.0, 1.0)
    nu, nw = flip * nu, flip * nw
    au, aw = g.arm_length * np.cos(T), -g.arm_length * np.sin(T)  # A_i - B_i
    return np.asarray((au * nu + aw * nw) / np.hypot(cu, cw))


@pytest.mark.parametrize("branch", ["out", "in"])
def test_each_branch_puts_the_elbow_on_its_side(branch: str) -> None:
    d = Delta(0.2, 0.05, 0.25, 0.6)
    rng = np.random.default_rng(4)
    P = np.column_stack(
        [rng.uniform(-0.15, 0.15, 40), rng.uniform(-0.15, 0.15, 40), rng.uniform(-0.7, -0.35, 40)]
    )
    T = d.igm(P, branch)
    side = outward_side(d, P, T)
    assert (side > 0).all() if branch == "out" else (side < 0).all(), side


def test_the_branches_meet_where_the_arm_is_stretched() -> None:
    """p = (-1/4, 0, -1/2): c_1 = p + (r - R) e_1 = (-3/8, 0, -1/2), |c_1| = 5/8 = L_A + L_B.
    Arm 1 points along c_1: (cos th, -sin th) = (-3/5, -4/5), th = atan2(4/5, -3/5)."""
    d = binary()
    p = np.array([-0.25, 0.0, -0.5])
    stretched = math.atan2(0.8, -0.6)
    res = d.solve_igm(p)
    assert res.reachable.all()
    assert res.margin[0, 0] == 0.0  # on the boundary, exactly
    for branch in ("out", "in"):
        assert_close(d.igm(p, branch)[0], stretched, 1e-15, what=f"{branch}: arm 1 stretched")
    # just inside, the branches part by ~sqrt(distance), out below, in above the stretched arm
    inside = p + np.array([1e-8, 0.0, 0.0])
    out, in_ = d.igm(inside, "out")[0], d.igm(inside, "in")[0]
    assert out < stretched < in_
    assert 1e-5 < in_ - out < 1e-3
    # just outside: refused, arm 1 named
    with pytest.raises(UnreachableError, match="arm 1 cannot reach it"):
        d.igm(p - np.array([1e-8, 0.0, 0.0]))
    assert d.solve_igm(p - np.array([1e-8, 0.0, 0.0])).margin[0, 0] < 0


def test_the_branches_meet_where_the_forearm_folds_back() -> None:
    """p = (1/8, 0, -3/8): c_1 = (0, 0, -3/8), |c_1| = 3/8 = L_B - L_A. Arm 1 points up
    (th = -90 deg), its forearm down through the motor axis to the platform joint."""
    d = binary()
    p = np.array([0.125, 0.0, -0.375])
    res = d.solve_igm(p)
    assert res.reachable.all()
    assert res.margin[0, 0] == 0.0
    for branch in ("out", "in"):
        assert_close(d.igm(p, branch)[0], -math.pi / 2, 1e-15, what=f"{branch}: arm 1 folded")
    A = 0.25 * np.array([1.0, 0, 0]) + 0.125 * Z
    assert_close(np.linalg.norm(p + 0.125 * np.array([1.0, 0, 0]) - A), 0.5, 1e-15)
    # closer to the motor than the folded reach: refused, arm 1 named
    with pytest.raises(UnreachableError, match="arm 1 cannot reach it"):
        d.igm(p + np.array([0.0, 0.0, 1e-8]))


def test_the_dgm_roots_meet_at_the_elbows_plane() -> None:
    """Equal angles with R - r + L_A cos th = L_B put the platform at the elbows' height: the
    two roots coincide there (h = 0). A little further down the arms, the roots split evenly
    about the elbows' plane, each at distance L_B from every elbow."""
    d = Delta(0.2, 0.05, 0.25, 0.3)
    th = math.acos((0.3 - 0.2 + 0.05) / 0.25)
    low, up = d.dgm([th] * 3), d.dgm([th] * 3, root="upper")
    # a double root: rounding eps in h^2 shows as sqrt(eps)
    assert_close(low, [0.0, 0.0, -0.25 * math.sin(th)], 1e-7, what="lower root at the plane")
    assert_close(up, low, 2e-7, what="the roots coincide")
    t2 = th + 0.05
    low, up = d.dgm([t2] * 3), d.dgm([t2] * 3, root="upper")
    plane = -0.25 * math.sin(t2)
    half = math.sqrt(0.3**2 - (0.15 + 0.25 * math.cos(t2)) ** 2)
    assert_close(low, [0.0, 0.0, plane - half], 1e-12, what="lower: below the elbows")
    assert_close(up, [0.0, 0.0, plane + half], 1e-12, what="upper: above the elbows")
