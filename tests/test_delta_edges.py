"""Edges of the Delta left untested elsewhere: two exact error messages, the tracking study's
name, the first ray of the workspace's radius profile, and Workspace.boundary."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pinmodel.delta import Delta, loads_delta
from pinmodel.delta import workspace as ws
from pinmodel.delta.params import DeltaGeometry
from pinmodel.delta.tracking import tracking_study
from pinmodel.errors import PinmodelError

LAB = Delta(0.2, 0.05, 0.25, 0.6, platform_mass=0.2, name="edgy")
# arms at 0, 120, 240 deg: the section is 3-fold symmetric and mirror-symmetric about +x
GEO = DeltaGeometry(0.2, 0.05, 0.25, 0.6, azimuths=(0.0, 2 * math.pi / 3, 4 * math.pi / 3))
LEVELS = np.array([-0.45, -0.55, -0.65])  # heights where the axis is usable [m]


# -- messages ---------------------------------------------------------------------------------
def test_negative_forearm_spacing_names_the_field() -> None:
    text = (
        '[delta]\nname = "edge"\nbase_radius = 0.2\nplatform_radius = 0.05\n'
        "arm_length = 0.25\nforearm_length = 0.6\nforearm_spacing = -0.01\n"
    )
    with pytest.raises(PinmodelError) as info:
        loads_delta(text, "edge.toml")
    assert str(info.value) == "edge.toml: [delta].forearm_spacing: must be >= 0, got -0.01"


def test_bad_p_d_of_cartesian_inverse_dynamics_gives_its_unit() -> None:
    with pytest.raises(PinmodelError) as info:
        LAB.cartesian_inverse_dynamics([0.0, 0.0, -0.5], [0.0, 0.0], [0.0, 0.0, 0.0])
    assert str(info.value) == "p_d must have shape (3,) or (N, 3) [m/s]; got shape (2,)"
    with pytest.raises(PinmodelError, match=r"^p_d must be finite; p_d\[1\] = nan$"):
        LAB.cartesian_inverse_dynamics([0.0, 0.0, -0.5], [0.0, np.nan, 0.0], [0.0, 0.0, 0.0])


# -- tracking study ---------------------------------------------------------------------------
def test_tracking_study_carries_the_deltas_name() -> None:
    st = tracking_study(LAB, cycles=1, payloads=(0.0,), sensors=((32_000, 12),), dt=5e-3)
    assert st.name == LAB.name == "edgy"
    assert st.table().startswith("Delta edgy: 1 cycle(s)")


# -- radius profile ---------------------------------------------------------------------------
def _ray(phi: float, z: float) -> float:
    """The first unusable radius along azimuth phi at height z, by a fine scan from the axis
    and bisection on the membership test [m]."""
    u = np.array([math.cos(phi), math.sin(phi), 0.0])
    o = np.array([0.0, 0.0, z])
    rs = np.linspace(0.0, 1.2, 2401)
    ok = ws.usable(GEO, o + rs[:, None] * u)
    assert ok[0]
    assert not ok.all()
    k = int(np.argmin(ok))
    lo, hi = float(rs[k - 1]), float(rs[k])
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if ws.usable(GEO, (o + mid * u)[None])[0]:
            lo = mid
        else:
            hi = mid
    return lo


def _profile(rays: int) -> np.ndarray:
    return ws._radius_profile(GEO, LEVELS, limits=True, min_singularity=0.0, rays=rays)


def test_radius_profile_first_ray_is_along_plus_x() -> None:
    along_x = np.array([_ray(0.0, z) for z in LEVELS])
    one_rad = np.array([_ray(1.0, z) for z in LEVELS])
    assert np.all(np.abs(along_x - one_rad) > 0.03)  # the section is far from a circle
    np.testing.assert_allclose(_profile(1), along_x, rtol=0, atol=1e-6)
    # 3-fold symmetry: the rays at 0, 120 and 240 deg meet the boundary at the same radius
    np.testing.assert_allclose([_ray(2 * math.pi / 3, z) for z in LEVELS], along_x, atol=1e-9)
    np.testing.assert_allclose(_profile(3), along_x, rtol=0, atol=1e-6)


# -- Workspace.boundary -----------------------------------------------------------------------
def test_boundary_is_the_usable_points_with_an_unusable_neighbour() -> None:
    w = ws.workspace(GEO, 0.05)
    b = w.boundary()
    inside = w.inside
    n = inside.shape
    expected = set()
    for i, j, k in np.argwhere(inside):
        for axis in range(3):
            for step in (-1, 1):
                q = [int(i), int(j), int(k)]
                q[axis] += step
                if not (0 <= q[axis] < n[axis]) or not inside[tuple(q)]:
                    expected.add((int(i), int(j), int(k)))
    assert 0 < len(expected) < int(inside.sum())  # there are interior points too
    assert b.shape == (len(expected), 3)
    got = {
        (
            int(np.argmin(np.abs(w.x - p[0]))),
            int(np.argmin(np.abs(w.y - p[1]))),
            int(np.argmin(np.abs(w.z - p[2]))),
        )
        for p in b
    }
    assert got == expected
    # every boundary point is usable, and a point with all six neighbours usable is not in it
    assert ws.usable(GEO, b).all()
    interior = {tuple(int(v) for v in q) for q in np.argwhere(inside)} - expected
    assert interior
    assert not (got & interior)
