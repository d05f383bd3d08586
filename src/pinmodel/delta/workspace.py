"""The Delta's workspace: reachable volume on a grid, cross-sections, boundary, and the largest
vertical cylinder a sizing study can use (NumPy only)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pinmodel.delta import kinematics as kin
from pinmodel.delta.params import DeltaGeometry, plain
from pinmodel.errors import InputError

__all__ = ["Cylinder", "Workspace", "largest_cylinder", "usable", "workspace"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]


def usable(
    geo: DeltaGeometry, P: FloatArray, *, limits: bool = True, min_singularity: float = 0.0
) -> NDArray[np.bool_]:
    """Points (N, 3) [m] the platform can reach on the elbow-out branch: every arm reaches,
    (with ``limits``) inside theta_limits, and both singularity measures >= min_singularity."""
    res = kin.solve_igm(geo, P)
    ok = res.within_limits if limits else res.reachable.copy()
    if min_singularity > 0 and ok.any():
        T = np.asarray(res.theta.data)[ok]
        s = kin.singularity(geo, T, P[ok])
        ok[np.flatnonzero(ok)] = np.asarray(s.measure) >= min_singularity
    return ok


@dataclass(frozen=True)
class Workspace:
    """The workspace sampled on a regular grid.

    Attributes:
        x, y, z: Grid coordinates, shape (nx,), (ny,), (nz,) [m].
        inside: Usable points, shape (nx, ny, nz).
        spacing: Grid step [m].
        volume: Number of usable cells times spacing^3 [m^3] (a Riemann sum: its error
            shrinks with the step).
    """

    x: FloatArray
    y: FloatArray
    z: FloatArray
    inside: NDArray[np.bool_]
    spacing: float
    volume: float

    def section(self, z: float) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        """The horizontal cross-section nearest to height z [m]: (X, Y, mask), (nx, ny) each."""
        k = int(np.argmin(np.abs(self.z - z)))
        X, Y = np.meshgrid(self.x, self.y, indexing="ij")
        return X, Y, self.inside[:, :, k]

    def boundary(self) -> FloatArray:
        """Usable grid points with an unusable neighbour (6-neighbourhood), (M, 3) [m]."""
        a = np.pad(self.inside, 1, constant_values=False)
        core = a[1:-1, 1:-1, 1:-1]
        interior = core.copy()
        for axis in range(3):
            for shift in (-1, 1):
                interior &= np.roll(a, shift, axis=axis)[1:-1, 1:-1, 1:-1]
        idx = np.argwhere(core & ~interior)
        return np.column_stack([self.x[idx[:, 0]], self.y[idx[:, 1]], self.z[idx[:, 2]]])


def _extent(geo: DeltaGeometry) -> tuple[float, float, float]:
    reach = geo.base_radius + geo.arm_length + geo.forearm_length - geo.platform_radius
    return reach, -(geo.arm_length + geo.forearm_length), geo.arm_length


def workspace(
    geo: DeltaGeometry,
    spacing: float = 0.01,
    *,
    limits: bool = True,
    min_singularity: float = 0.0,
    max_points: int = 20_000_000,
) -> Workspace:
    """Sample the workspace on a grid of step ``spacing`` [m] (see :func:`usable`)."""
    if not (isinstance(spacing, (int, float)) and math.isfinite(spacing) and spacing > 0):
        raise InputError(f"spacing must be a finite number > 0 [m], got {plain(spacing)!r}")
    reach, z_lo, z_hi = _extent(geo)
    x = np.arange(-reach, reach + spacing / 2, spacing)
    z = np.arange(z_lo, z_hi + spacing / 2, spacing)
    if x.size * x.size * z.size > max_points:
        raise InputError(
            f"spacing {spacing} m gives {x.size * x.size * z.size} points (more than "
            f"{max_points}): use a coarser spacing"
        )
    inside = np.zeros((x.size, x.size, z.size), dtype=bool)
    X, Y = np.meshgrid(x, x, indexing="ij")
    for k, zk in enumerate(z):  # one slice at a time bounds the memory
        P = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, zk)])
        inside[:, :, k] = usable(geo, P, limits=limits, min_singularity=min_singularity).reshape(
            X.shape
        )
    return Workspace(x, x.copy(), z, inside, float(spacing), float(inside.sum()) * spacing**3)


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder about the base's axis inside the workspace.

    Attributes:
        radius: [m]. z_top, z_bottom: Its end planes [m]. volume: pi r^2 h [m^3].
        centre: (0, 0, (z_top + z_bottom) / 2) [m].
    """

    radius: float
    z_top: float
    z_bottom: float

    @property
    def height(self) -> float:
        return self.z_top - self.z_bottom

    @property
    def volume(self) -> float:
        return math.pi * self.radius**2 * self.height

    @property
    def centre(self) -> FloatArray:
        return np.array([0.0, 0.0, 0.5 * (self.z_top + self.z_bottom)])


def _radius_profile(
    geo: DeltaGeometry,
    z: FloatArray,
    *,
    limits: bool,
    min_singularity: float,
    rays: int,
    radii: int = 150,
) -> FloatArray:
    """Per height, the largest r such that the disc of radius r about the axis is usable:
    each of ``rays`` azimuths is scanned outwards from the axis on ``radii`` radii (so a
    section that is not star-shaped, an annulus high up, is seen), and its first failure
    refined by bisection; 0 where the axis itself is not usable."""
    reach = _extent(geo)[0]
    phi = np.linspace(0.0, 2 * math.pi, rays, endpoint=False)
    rs = np.linspace(0.0, reach, radii)
    Z, PHI, RS = np.meshgrid(z, phi, rs, indexing="ij")
    P = np.column_stack([(RS * np.cos(PHI)).ravel(), (RS * np.sin(PHI)).ravel(), Z.ravel()])
    ok = usable(geo, P, limits=limits, min_singularity=min_singularity).reshape(Z.shape)
    bad = ~ok
    first = np.where(bad.any(axis=2), np.argmax(bad, axis=2), radii)  # (levels, rays)
    inside = first > 0
    lo = np.where(inside, rs[np.clip(first - 1, 0, radii - 1)], 0.0)
    hi = np.where(first < radii, rs[np.clip(first, 0, radii - 1)], reach)
    Zr, PHIr = Z[:, :, 0], PHI[:, :, 0]
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        Pm = np.column_stack(
            [(mid * np.cos(PHIr)).ravel(), (mid * np.sin(PHIr)).ravel(), Zr.ravel()]
        )
        good = usable(geo, Pm, limits=limits, min_singularity=min_singularity).reshape(Zr.shape)
        lo = np.where(good & inside, mid, lo)
        hi = np.where(good & inside, hi, mid)
    return np.where(inside.all(axis=1), lo.min(axis=1), 0.0)


def largest_cylinder(
    geo: DeltaGeometry,
    height: float | None = None,
    *,
    limits: bool = True,
    min_singularity: float = 0.0,
    levels: int = 200,
    rays: int = 48,
) -> Cylinder:
    """The largest vertical cylinder about the z axis inside the workspace.

    With ``height`` [m]: the widest cylinder of that height; without: the one of largest
    volume. The radius profile r(z) is found on ``levels`` heights along ``rays`` azimuths
    (scanned outwards from the axis, then refined by bisection): between two rays the boundary
    may dip inside the circle by a fraction of the ray spacing.

    Raises:
        InputError: no cylinder of that height fits.
    """
    _, z_lo, z_hi = _extent(geo)
    z = np.linspace(z_lo, z_hi, levels)
    r = _radius_profile(geo, z, limits=limits, min_singularity=min_singularity, rays=rays)
    dz = z[1] - z[0]
    best = Cylinder(0.0, float(z[0]), float(z[0]))
    if height is not None:
        if not (math.isfinite(height) and height > 0):
            raise InputError(f"height must be a finite number > 0 [m], got {plain(height)!r}")
        span = max(math.ceil(height / dz), 1)
        if span >= z.size:
            raise InputError(f"no cylinder of height {height} m fits the workspace")
        windows = np.lib.stride_tricks.sliding_window_view(r, span + 1).min(axis=1)
        k = int(np.argmax(windows))
        if windows[k] <= 0:
            raise InputError(f"no cylinder of height {height} m fits the workspace")
        best = Cylinder(float(windows[k]), float(z[k] + height), float(z[k]))
    else:
        for i in range(z.size):
            if r[i] <= 0:
                continue
            run = np.minimum.accumulate(r[i:])
            vol = math.pi * run**2 * (np.arange(run.size) * dz)
            j = int(np.argmax(vol))
            if vol[j] > best.volume:
                best = Cylinder(float(run[j]), float(z[i + j]), float(z[i]))
    return best
