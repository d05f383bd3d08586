"""Text descriptions of robots, as ``print(robot)``, ``print(table)`` and ``pinmodel info``
show them: one implementation for the three.

* :func:`describe_table`: a DH table (convention, a, alpha, d, theta, offsets, limits in degrees,
  base and tool, masses, motors, friction, named configurations);
* :func:`describe_model`: what a loaded model says (joints in the order of q, limits, bodies,
  frames), for any robot;
* :func:`describe_delta`: a Delta's geometry, masses and workspace.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["describe_delta", "describe_model", "describe_table"]


def _fmt(x: float, width: int = 9) -> str:
    return f"{x:{width}.4g}"


def describe_table(table: Any) -> str:
    out = [
        f"robot       {table.name}",
        f"convention  {table.convention.value} DH"
        + (
            "  (A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha))"
            if table.convention.value == "standard"
            else "  (A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta) Tz(d))"
        ),
        f"joints      {table.n}",
        f"gravity     {np.asarray(table.gravity).tolist()} m/s^2 (base frame)",
        f"end-eff.    {table.ee}",
    ]
    if table.source:
        out.append(f"source      {table.source}")
    for label, T in (("base T_b^0", table.T_base), ("tool T_n^e", table.T_tool)):
        if not np.array_equal(T, np.eye(4)):
            out.append(f"{label:<11s} {_placement(T)}")
    out.append("")
    out.append(
        "  i  joint          type       a [m]   alpha[deg]     d [m]  theta[deg]  "
        "offset    lower     upper   vel      effort"
    )
    for i, row in enumerate(table.rows, start=1):
        lim = row.joint_limits
        rev = row.is_revolute
        unit = math.degrees if rev else (lambda x: x)
        d = _fmt(row.d) if rev else "     q+off"
        theta = "    q+off" if rev else _fmt(math.degrees(row.theta))
        out.append(
            f"{i:3d}  {row.joint_name:<14.14s} {row.joint_type.value:<9s}"
            f"{_fmt(row.a)} {_fmt(math.degrees(row.alpha), 11)} {d} {theta:>11s} "
            f"{_fmt(unit(row.offset), 7)} {_fmt(unit(lim.lower))} {_fmt(unit(lim.upper))}"
            f" {_fmt(lim.velocity, 6)} {_fmt(lim.effort)}"
        )
    out.append("  (angles in degrees; limits in deg for revolute, m for prismatic joints)")
    if table.has_dynamics or any(r.motor or r.friction for r in table.rows):
        out.append("")
        out.append(
            "  i  link           mass[kg]  com in frame i [m]            "
            "I_C diag [kg m^2]              I_m[kg m^2] k_r      F_v      F_s+     F_s-"
        )
        for i, row in enumerate(table.rows, start=1):
            inert = row.inertial
            mass = _fmt(inert.mass) if inert else "        -"
            com = " ".join(_fmt(c, 8) for c in inert.com) if inert else " " * 26 + "-"
            diag = " ".join(_fmt(c, 9) for c in np.diag(inert.inertia)) if inert else " " * 28 + "-"
            motor = (
                f"{_fmt(row.motor.rotor_inertia)} {_fmt(row.motor.gear_ratio, 8)}"
                if row.motor
                else "        -        -"
            )
            fr = (
                f"{_fmt(row.friction.viscous, 8)} {_fmt(row.friction.coulomb_positive, 8)} "
                f"{_fmt(row.friction.coulomb_negative, 8)}"
                if row.friction
                else "       -        -        -"
            )
            out.append(f"{i:3d}  {row.name:<14.14s}{mass}  {com}  {diag}  {motor} {fr}")
        out.append(
            "  (friction on the joint side: tau_f = F_v qd + F_s+ for qd > 0, F_v qd - F_s- for "
            "qd < 0)"
        )
    revolute = [row.is_revolute for row in table.rows]
    return "\n".join(out + _configurations(table.configurations, revolute))


def _placement(T: Any) -> str:
    """xyz [m] and RPY angles [deg] (R = Rz Ry Rx, the DH file's order) of a transform."""
    from pinmodel import spatial

    rpy = np.degrees(spatial.rot_to_rpy(T[:3, :3]))
    xyz = ", ".join(f"{x + 0.0:.4g}" for x in T[:3, 3])
    return f"xyz [{xyz}] m, rpy [{', '.join(f'{a + 0.0:.4g}' for a in rpy)}] deg"


def _configurations(configurations: Any, revolute: list[bool]) -> list[str]:
    """The named configurations, in degrees for revolute joints and metres for prismatic."""
    if not configurations:
        return []
    lines = ["", "  configurations (deg for revolute, m for prismatic joints)"]
    for name, q in configurations.items():
        values = ", ".join(
            f"{math.degrees(x) if rev else x:.4g}" for x, rev in zip(q, revolute, strict=True)
        )
        lines.append(f"  {name:<10s} [{values}]")
    return lines


_JOINT_KINDS = (
    ("JointModelRUB", "continuous"),
    ("JointModelR", "revolute"),
    ("JointModelP", "prismatic"),
)


def joint_kinds(robot: Any) -> list[str]:
    """ "revolute", "continuous" or "prismatic" for each joint of q (Pinocchio's joint models)."""
    model = robot.model
    kinds = []
    for name in robot.joint_names:
        short = model.joints[model.getJointId(name)].shortname()
        kinds.append(next((k for prefix, k in _JOINT_KINDS if short.startswith(prefix)), short))
    return kinds


def describe_model(robot: Any) -> str:
    """What the loaded, validated model says: joints in q order, bodies, frames."""
    import pinocchio as pin

    model = robot.model
    ee_joint = model.names[model.frames[robot.frame_id()].parentJoint]
    lines = [
        f"robot       {robot.name}",
        f"source      {robot.source or '-'}",
        f"joints      {robot.n} (in the order of q)",
        f"gravity     {np.asarray(robot.gravity).tolist()} m/s^2 (base frame)",
        f"end-eff.    {robot.ee} (moved by {ee_joint})",
    ]
    if robot.locked:
        held = ", ".join(f"{name} = {value:g}" for name, value in robot.locked.items())
        lines.append(f"locked      {held} (removed from q)")
    if robot.kinematic_only:
        lines.append("dynamics    none: no mass (a kinematics-only model)")
    lines += ["", "  i  joint                      type        lower      upper     vel    effort"]
    kinds = joint_kinds(robot)
    for i, (name, kind) in enumerate(zip(robot.joint_names, kinds, strict=True)):
        rev = kind != "prismatic"
        unit = math.degrees if rev else (lambda x: x)
        limits = (
            "         -          -"
            if kind == "continuous"
            else f"{_fmt(unit(robot.lower[i]), 10)} {_fmt(unit(robot.upper[i]), 10)}"
        )
        lines.append(
            f"{i + 1:3d}  {name:<26.26s} {kind:<10s}{limits} {_fmt(robot.velocity_limit[i], 7)}"
            f" {_fmt(robot.effort_limit[i])}"
        )
    lines.append("  (limits in deg for revolute, m for prismatic joints; velocity rad/s or m/s)")
    lines += [
        "",
        "  body (moved by joint)      mass [kg]  com in the joint frame [m]       armature",
    ]
    total = 0.0
    for jid in range(1, model.njoints):
        inertia = model.inertias[jid]
        total += inertia.mass
        iv = model.joints[jid].idx_v
        com = " ".join(_fmt(c, 8) for c in inertia.lever)
        lines.append(
            f"  {model.names[jid]:<26.26s} {_fmt(inertia.mass)}  {com}  {_fmt(model.armature[iv])}"
        )
    base = model.inertias[0].mass
    if base:
        lines.append(f"  {'(base, fixed)':<26s} {_fmt(base)}")
        total += base
    lines.append(f"  {'total':<26s} {_fmt(total)}")
    body_frames = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    lines.append("")
    lines.append(f"  links (fixed ones folded into their parent body): {', '.join(body_frames)}")
    revolute = [kind != "prismatic" for kind in kinds]
    return "\n".join(lines + _configurations(robot.configurations, revolute))


def _ratings(r: Any) -> str:
    """A Delta's motor ratings at the motor shaft, or why there are none."""
    given = [
        f"{label} {value:.4g} {unit}"
        for label, value, unit in (
            ("peak", r.peak_torque, "N m"),
            ("rated", r.rated_torque, "N m"),
            ("max speed", None if r.max_speed is None else r.max_speed * 30 / math.pi, "rpm"),
        )
        if value is not None
    ]
    return ", ".join(given) + " (motor side)" if given else "none given (no sizing verdict)"


def describe_delta(delta: Any) -> str:
    g, m = delta.geometry, delta.masses
    cyl = delta.largest_cylinder(levels=160, rays=36)
    out = [
        f"robot       {delta.name}  (rotary Delta, 3 arms, translating platform)",
        f"source      {delta.source or '-'}",
        f"gravity     {list(m.gravity)} m/s^2 (base frame)",
        "",
        f"  base radius R      {_fmt(g.base_radius)} m      "
        f"platform radius r {_fmt(g.platform_radius)} m",
        f"  arm length L_A     {_fmt(g.arm_length)} m      "
        f"forearm L_B       {_fmt(g.forearm_length)} m",
        f"  azimuths           {', '.join(f'{math.degrees(a):g}' for a in g.azimuths)} deg"
        f"      forearm spacing {g.forearm_spacing:g} m",
        f"  theta limits       {math.degrees(g.theta_limits[0]):g} .. "
        f"{math.degrees(g.theta_limits[1]):g} deg",
        "",
        f"  arm mass           {_fmt(m.arm_mass)} kg     arm CoM           {_fmt(m.arm_com)} m",
        f"  arm inertia (CoM)  {_fmt(m.arm_inertia)} kg m^2 "
        f"elbow mass       {_fmt(m.elbow_mass)} kg",
        f"  forearm mass       {_fmt(m.forearm_mass)} kg     "
        f"platform mass     {_fmt(m.platform_mass)} kg",
        f"  rotor inertia I_m  {_fmt(m.rotor_inertia)} kg m^2 gear ratio k_r   {_fmt(m.gear_ratio)}"
        + (
            f"   (armature k_r^2 I_m = {m.armature:.4g} kg m^2)"
            if m.rotor_inertia
            else "   (no rotor data: no armature)"
        ),
        f"  motor ratings      {_ratings(delta.ratings)}",
        f"  friction F_v, F_s  {m.friction.viscous:g} N m s/rad, {m.friction.coulomb:g} N m"
        f"      simplified-model ratio {m.forearm_ratio:.4g}",
        "",
        f"  largest workspace cylinder: radius {cyl.radius:.4g} m, z {cyl.z_bottom:.4g} .. "
        f"{cyl.z_top:.4g} m ({cyl.volume * 1e3:.4g} L)",
    ]
    return "\n".join(out)
