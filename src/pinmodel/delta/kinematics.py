"""Closed-form kinematics of the rotary Delta (NumPy only, vectorised over batches).

Per arm i (notation of :mod:`pinmodel.delta.params`), with c_i = P_i - B_i = p + (r - R) e_i
and its components u = c.e_i, w = c.z, the loop |A_i - P_i| = L_B reads

    u cos(theta) - w sin(theta) = K,   K = (L_A^2 + |c|^2 - L_B^2) / (2 L_A),

so theta = -delta -/+ acos(K / rho), rho = sqrt(u^2 + w^2), delta = atan2(w, u). The elbow-out
branch (the elbow outside the line B_i P_i) is the minus sign. The direct model intersects the
three spheres of radius L_B centred at A_i - r e_i.

Velocities: with d_i = P_i - A_i, the derivative of |d_i|^2 = L_B^2 gives
J_x pdot = J_q thetadot, J_x = [d_1 d_2 d_3]^T, J_q = diag(d_i . dA_i/dtheta_i), so
J = J_x^{-1} J_q. A serial singularity is det J_q = 0 (an arm and its forearm in line), a
parallel singularity det J_x = 0.

These functions never import Pinocchio: they are the independent side of the multibody model's
tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pinmodel.delta.params import DeltaGeometry
from pinmodel.errors import InputError, PinmodelError

__all__ = [
    "AssemblyError",
    "IGMResult",
    "Singularity",
    "UnreachableError",
    "check_assembly",
    "dgm",
    "elbows",
    "igm",
    "jacobian",
    "jacobian_dot",
    "joint_accelerations",
    "platform_acceleration",
    "singularity",
    "solve_igm",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
_Z = np.array([0.0, 0.0, 1.0])
BRANCHES = ("out", "in")


class UnreachableError(PinmodelError, ValueError):
    """A platform position is outside the workspace (the message names the point and arm)."""


class AssemblyError(PinmodelError, ValueError):
    """Arm angles for which the three forearms cannot meet (no direct-model solution)."""


def _batch(x: object, name: str, unit: str) -> tuple[FloatArray, bool]:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be numeric, shape (3,) or (N, 3) {unit}: {exc}") from None
    if arr.ndim not in (1, 2) or arr.shape[-1] != 3 or arr.size == 0:
        raise InputError(f"{name} must have shape (3,) or (N, 3) {unit}; got shape {arr.shape}")
    if not np.isfinite(arr).all():
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        index = ", ".join(str(i) for i in bad)
        raise InputError(f"{name} must be finite; {name}[{index}] = {float(arr[bad])}")
    single = arr.ndim == 1
    return np.ascontiguousarray(arr.reshape(-1, 3)), single


def _out(x: FloatArray, single: bool) -> FloatArray:
    return x[0] if single else x


def elbows(geo: DeltaGeometry, theta: FloatArray) -> FloatArray:
    """Elbow positions A_i = B_i + L_A (cos theta_i e_i - sin theta_i z), shape (N, 3, 3) [m]
    (theta of shape (N, 3) [rad]; axis 1 is the arm)."""
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    return geo.base_radius * geo.e + geo.arm_length * (c * geo.e - s * _Z)


def _elbow_tangents(geo: DeltaGeometry, theta: FloatArray) -> FloatArray:
    """dA_i/dtheta_i = L_A (-sin theta_i e_i - cos theta_i z), (N, 3, 3)."""
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    return geo.arm_length * (-s * geo.e - c * _Z)


def _elbow_curvatures(geo: DeltaGeometry, theta: FloatArray) -> FloatArray:
    """d2A_i/dtheta_i^2 = L_A (-cos theta_i e_i + sin theta_i z), (N, 3, 3)."""
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    return geo.arm_length * (-c * geo.e + s * _Z)


@dataclass(frozen=True)
class IGMResult:
    """Inverse geometric model of a batch, unreachable points marked rather than NaN.

    Attributes:
        theta: Arm angles, shape (N, 3) [rad], a masked array: the rows of unreachable points
            are masked (``theta.filled(x)`` gives plain numbers).
        reachable: True where all three arms reach, shape (N,).
        margin: Per arm, 1 - |K / rho|: > 0 inside the arm's reach, 0 on its boundary, < 0
            outside, shape (N, 3).
        within_limits: Reachable and every theta_i inside the geometry's ``theta_limits``, (N,).
    """

    theta: np.ma.MaskedArray
    reachable: NDArray[np.bool_]
    margin: FloatArray
    within_limits: NDArray[np.bool_]


def solve_igm(geo: DeltaGeometry, p: object, branch: str = "out") -> IGMResult:
    """Inverse geometric model of a batch, every point reported (see :class:`IGMResult`).

    Args:
        geo: The geometry.
        p: Platform centre, shape (3,) or (N, 3) [m], base frame.
        branch: "out" (elbow out, the working branch) or "in".
    """
    if branch not in BRANCHES:
        raise InputError(f"branch must be one of {', '.join(BRANCHES)}; got {branch!r}")
    P, _ = _batch(p, "p", "[m]")
    c = P[:, None, :] + (geo.platform_radius - geo.base_radius) * geo.e  # (N, 3, 3)
    u = np.einsum("nij,ij->ni", c, geo.e)
    w = c[..., 2]
    LA, LB = geo.arm_length, geo.forearm_length
    K = (LA * LA + np.einsum("nij,nij->ni", c, c) - LB * LB) / (2.0 * LA)
    rho = np.hypot(u, w)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(rho > 0, K / np.where(rho > 0, rho, 1.0), np.inf)
    margin = 1.0 - np.abs(ratio)
    ok_arm = margin >= 0.0
    reachable = np.asarray(ok_arm.all(axis=1), dtype=bool)
    alpha = np.arccos(np.clip(ratio, -1.0, 1.0))
    delta = np.arctan2(w, u)
    sign = -1.0 if branch == "out" else 1.0
    theta = -delta + sign * alpha
    theta = (theta + np.pi) % (2.0 * np.pi) - np.pi
    theta = np.where(reachable[:, None], theta, 0.0)
    lo, hi = geo.theta_limits
    within = np.asarray(reachable & ((theta >= lo) & (theta <= hi)).all(axis=1), dtype=bool)
    masked = np.ma.MaskedArray(theta, mask=np.repeat(~reachable[:, None], 3, axis=1))
    return IGMResult(masked, reachable, np.where(np.isfinite(margin), margin, -np.inf), within)


def igm(geo: DeltaGeometry, p: object, branch: str = "out") -> FloatArray:
    """Arm angles theta for platform positions p (closed form per arm).

    Args:
        geo: The geometry.
        p: Platform centre, shape (3,) or (N, 3) [m], base frame.
        branch: "out" (elbow out, default) or "in".

    Returns:
        theta, shape (3,) or (N, 3) [rad], in (-pi, pi].

    Raises:
        UnreachableError: a point is outside the workspace (names the first one and its arm).
            :func:`solve_igm` reports every point instead.
    """
    _, single = _batch(p, "p", "[m]")
    res = solve_igm(geo, p, branch)
    if not res.reachable.all():
        k = int(np.flatnonzero(~res.reachable)[0])
        arm = int(np.argmin(res.margin[k]))
        P = np.asarray(p, dtype=np.float64).reshape(-1, 3)[k]
        where = "" if single else f"p[{k}] = "
        raise UnreachableError(
            f"{where}({P[0]:.6g}, {P[1]:.6g}, {P[2]:.6g}) m is outside the workspace: arm "
            f"{arm + 1} cannot reach it (|K/rho| = {1.0 - res.margin[k, arm]:.6g} > 1)"
        )
    return _out(np.asarray(res.theta.data), single)


_NEXT, _PREV = [1, 2, 0], [2, 0, 1]


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise a x b of (N, 3) arrays (np.cross costs 3x more on small batches)."""
    return np.asarray(a[:, _NEXT] * b[:, _PREV] - a[:, _PREV] * b[:, _NEXT], dtype=np.float64)


def _sphere_intersection(
    centres: FloatArray, radius: float, root: str
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Points at distance ``radius`` from the three centres (N, 3, 3): (p, h2, area2)."""
    c1, c2, c3 = centres[:, 0], centres[:, 1], centres[:, 2]
    a, b = c2 - c1, c3 - c1
    n = _cross(a, b)
    n2 = np.einsum("ni,ni->n", n, n)
    safe = np.where(n2 > 0, n2, 1.0)
    aa = np.einsum("ni,ni->n", a, a)[:, None]
    bb = np.einsum("ni,ni->n", b, b)[:, None]
    o = c1 + (aa * _cross(b, n) + bb * _cross(n, a)) / (2.0 * safe[:, None])
    h2 = radius * radius - np.einsum("ni,ni->n", o - c1, o - c1)
    nhat = n / np.sqrt(safe)[:, None]
    nhat = np.where(nhat[:, 2:3] > 0, nhat, -nhat)  # pointing up
    h = np.sqrt(np.clip(h2, 0.0, None))[:, None]
    p = o - h * nhat if root == "lower" else o + h * nhat
    return p, h2, n2


def dgm(geo: DeltaGeometry, theta: object, root: str = "lower") -> FloatArray:
    """Platform position p for arm angles theta: the intersection of three spheres.

    Args:
        geo: The geometry.
        theta: Arm angles, shape (3,) or (N, 3) [rad].
        root: "lower" (the platform below the elbows' plane, default) or "upper".

    Returns:
        p, shape (3,) or (N, 3) [m], base frame.

    Raises:
        AssemblyError: the forearms cannot meet (names the first such theta).
    """
    if root not in ("lower", "upper"):
        raise InputError(f"root must be 'lower' or 'upper'; got {root!r}")
    T, single = _batch(theta, "theta", "[rad]")
    return _out(_dgm(geo, T, root, single), single)


def _dgm(geo: DeltaGeometry, T: FloatArray, root: str, single: bool) -> FloatArray:
    """:func:`dgm` of validated angles (N, 3); ``single`` only words the error."""
    p, failure = _assemble(geo, T, root)
    if failure is not None:
        k, why = failure
        where = "" if single else f"theta[{k}] = "
        raise AssemblyError(f"{where}{np.array2string(T[k], precision=6)} rad: {why}")
    return p


def _assemble(
    geo: DeltaGeometry, T: FloatArray, root: str = "lower"
) -> tuple[FloatArray, tuple[int, str] | None]:
    """The DGM's points (N, 3) and the first row of T (N, 3) that does not assemble, with
    why, or None when every row does."""
    centres = elbows(geo, T) - geo.platform_radius * geo.e
    p, h2, n2 = _sphere_intersection(centres, geo.forearm_length, root)
    scale = max(geo.arm_length, geo.forearm_length, geo.base_radius) ** 2
    bad = (h2 < -1e-12 * scale) | (n2 <= 1e-24 * scale * scale)
    if not bad.any():
        return p, None
    k = int(np.flatnonzero(bad)[0])
    why = (
        "the three spheres' centres are in line"
        if n2[k] <= 1e-24 * scale * scale
        else "the forearms are too short to meet"
    )
    return p, (k, why)


def check_assembly(geo: DeltaGeometry, theta: object, what: str = "theta") -> None:
    """Refuse arm angles at which the forearms cannot meet (no closed loop).

    Args:
        geo: The geometry.
        theta: Arm angles, shape (3,) or (N, 3) [rad].
        what: What theta is, for the message (``"q0"``, ``"--q1"``).

    Raises:
        AssemblyError: ``what`` (and the row of a batch) named, with its angles and why.
        InputError: theta is not (3,) or (N, 3) finite numbers.
    """
    T, single = _batch(theta, what, "[rad]")
    failure = _assemble(geo, T)[1]
    if failure is None:
        return
    k, why = failure
    values = ", ".join(f"{x:.6g}" for x in T[k])
    where = what if single else f"{what}[{k}]"
    raise AssemblyError(f"{where} = [{values}] rad cannot be assembled: {why}")


def _jacobians(geo: DeltaGeometry, T: FloatArray, P: FloatArray) -> tuple[FloatArray, FloatArray]:
    """J_x (N, 3, 3), whose rows are d_i = P_i - A_i, and the diagonal of J_q (N, 3)."""
    d = P[:, None, :] + geo.platform_radius * geo.e - elbows(geo, T)
    jq = np.einsum("nij,nij->ni", d, _elbow_tangents(geo, T))
    return d, jq


def jacobian(geo: DeltaGeometry, theta: object, p: object | None = None) -> FloatArray:
    """J(theta) with pdot = J thetadot, J = J_x^{-1} J_q, shape (3, 3) or (N, 3, 3) [m/rad].

    Args:
        theta: Arm angles (3,) or (N, 3) [rad].
        p: The platform position for theta, if known (else the lower DGM root).

    Raises:
        SingularityError: at a parallel singularity (det J_x = 0).
    """

    T, single = _batch(theta, "theta", "[rad]")
    P = _dgm(geo, T, "lower", single) if p is None else _batch(p, "p", "[m]")[0]
    Jx, jq = _jacobians(geo, T, P)
    _regular(geo, T, Jx)
    J = np.asarray(np.linalg.solve(Jx, jq[:, :, None] * np.eye(3)), dtype=np.float64)
    return _out(J, single)


def _regular(geo: DeltaGeometry, T: FloatArray, Jx: FloatArray) -> None:
    """Raise SingularityError at the first parallel singularity (det J_x = 0) of the batch."""
    from pinmodel.errors import SingularityError

    det = np.linalg.det(Jx)
    bad = np.abs(det) < 1e-12 * geo.forearm_length**3
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise SingularityError(f"theta = {T[k]} rad is a parallel singularity (det J_x = 0)")


def platform_acceleration(
    geo: DeltaGeometry, theta: object, theta_d: object, theta_dd: object
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Platform position, velocity and acceleration (p, pdot, pddot) from the arm motion.

    From the second derivative of |d_i|^2 = L_B^2:
    d_i . pddot = d_i . (dA_i theta_dd_i + d2A_i theta_d_i^2) - |ddot_i|^2.
    Each shape (3,) or (N, 3) [m, m/s, m/s^2].
    """
    T, single = _batch(theta, "theta", "[rad]")
    TD = _batch(theta_d, "theta_d", "[rad/s]")[0]
    TDD = _batch(theta_dd, "theta_dd", "[rad/s^2]")[0]
    T, TD, TDD = np.broadcast_arrays(T, TD, TDD)
    P = _dgm(geo, T, "lower", single)
    d, jq = _jacobians(geo, T, P)  # J_x pdot = J_q thetadot
    _regular(geo, T, d)
    tang = _elbow_tangents(geo, T)
    curv = _elbow_curvatures(geo, T)
    PD = np.asarray(np.linalg.solve(d, (jq * TD)[..., None])[..., 0], dtype=np.float64)
    dd = PD[:, None, :] - tang * TD[..., None]
    rhs = jq * TDD
    rhs += np.einsum("nij,nij->ni", d, curv) * TD**2 - np.einsum("nij,nij->ni", dd, dd)
    PDD = np.asarray(np.linalg.solve(d, rhs[..., None])[..., 0], dtype=np.float64)
    return _out(P, single), _out(PD, single), _out(PDD, single)


def joint_accelerations(
    geo: DeltaGeometry, p: object, p_d: object, p_dd: object, branch: str = "out"
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Arm motion (theta, theta_d, theta_dd) for a platform motion (p, pdot, pddot): the IGM,
    then thetadot = J_q^{-1} J_x pdot and theta_dd_i from the loop's second derivative.

    Each shape (3,) or (N, 3) [rad, rad/s, rad/s^2].

    Raises:
        UnreachableError: a point is outside the workspace.
        SingularityError: a point is a serial singularity (d_i . dA_i = 0).
    """
    from pinmodel.errors import SingularityError

    P, single = _batch(p, "p", "[m]")
    PD = _batch(p_d, "p_d", "[m/s]")[0]
    PDD = _batch(p_dd, "p_dd", "[m/s^2]")[0]
    P, PD, PDD = np.broadcast_arrays(P, PD, PDD)
    T = igm(geo, P, branch).reshape(-1, 3)
    d = P[:, None, :] + geo.platform_radius * geo.e - elbows(geo, T)
    tang = _elbow_tangents(geo, T)
    jq = np.einsum("nij,nij->ni", d, tang)
    if (np.abs(jq) < 1e-12 * geo.arm_length * geo.forearm_length).any():
        k = int(np.flatnonzero((np.abs(jq) < 1e-12).any(axis=1))[0])
        raise SingularityError(f"p = {P[k]} m is a serial singularity (det J_q = 0)")
    TD = np.einsum("nij,nj->ni", d, PD) / jq
    dd = PD[:, None, :] - tang * TD[..., None]
    curv = _elbow_curvatures(geo, T)
    num = np.einsum("nij,nj->ni", d, PDD) - np.einsum("nij,nij->ni", d, curv) * TD**2
    num += np.einsum("nij,nij->ni", dd, dd)
    TDD = num / jq
    return _out(T, single), _out(TD, single), _out(TDD, single)


def jacobian_dot(geo: DeltaGeometry, theta: object, theta_d: object) -> FloatArray:
    """dJ/dt along (theta, theta_d): pddot = J theta_dd + Jdot theta_d, (3, 3) or (N, 3, 3)."""
    T, single = _batch(theta, "theta", "[rad]")
    TD = _batch(theta_d, "theta_d", "[rad/s]")[0]
    T, TD = np.broadcast_arrays(T, TD)
    J = jacobian(geo, T).reshape(-1, 3, 3)
    P = dgm(geo, T)
    d = P[:, None, :] + geo.platform_radius * geo.e - elbows(geo, T)
    tang = _elbow_tangents(geo, T)
    curv = _elbow_curvatures(geo, T)
    PD = np.einsum("nij,nj->ni", J, TD)
    dd = PD[:, None, :] - tang * TD[..., None]
    # d/dt (J_x) pdot + J_x Jdot thetadot ... solve J_x Jdot = dJ_q - dJ_x J
    dJx = dd  # rows d(d_i)/dt
    dJq = np.einsum("nij,nij->ni", dd, tang) + np.einsum("nij,nij->ni", d, curv) * TD
    rhs = dJq[:, :, None] * np.eye(3) - np.einsum("nij,njk->nik", dJx, J)
    Jdot = np.linalg.solve(d, rhs)
    return _out(np.asarray(Jdot, dtype=np.float64), single)


@dataclass(frozen=True)
class Singularity:
    """Distance to singularity of a batch of configurations.

    Attributes:
        serial: min_i |d_i . dA_i| / (L_A L_B): 0 when an arm and its forearm are in line
            (det J_q = 0, a workspace boundary), 1 when they are perpendicular; shape (N,).
        parallel: 1 / cond(J_x) with unit rows d_i / L_B: 0 at a parallel singularity
            (det J_x = 0, the platform gains a freedom), 1 when the forearms are orthogonal.
        det_Jq, det_Jx: The two determinants [m^6 and m^3 units as written].
    """

    serial: FloatArray
    parallel: FloatArray
    det_Jq: FloatArray
    det_Jx: FloatArray

    @property
    def measure(self) -> FloatArray:
        """min(serial, parallel): one distance to the nearest singularity, in [0, 1]."""
        return np.minimum(self.serial, self.parallel)


def singularity(geo: DeltaGeometry, theta: object, p: object | None = None) -> Singularity:
    """Serial and parallel singularity measures at theta (see :class:`Singularity`)."""
    T, single = _batch(theta, "theta", "[rad]")
    P = _batch(dgm(geo, T) if p is None else p, "p", "[m]")[0]
    d = P[:, None, :] + geo.platform_radius * geo.e - elbows(geo, T)
    jq = np.einsum("nij,nij->ni", d, _elbow_tangents(geo, T))
    serial = np.min(np.abs(jq), axis=1) / (geo.arm_length * geo.forearm_length)
    unit = d / np.linalg.norm(d, axis=2, keepdims=True)
    sv = np.linalg.svd(unit, compute_uv=False)
    parallel = sv[:, -1] / sv[:, 0]
    res = Singularity(serial, parallel, np.prod(jq, axis=1), np.linalg.det(d))
    if single:
        return Singularity(*(np.asarray(getattr(res, f)[0]) for f in res.__dataclass_fields__))
    return res
