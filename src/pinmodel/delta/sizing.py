"""The course notes' sizing study on the Delta: the elliptic pick-and-place cycle (a loaded
stroke at one peak acceleration, the unloaded return at another), its motor torques by the
multibody and the simplified models, and the figures a motor and a gearbox are chosen with.

The cycle: pick at c - a x, place at c + a x along the upper half of the ellipse
p(s) = c + a cos(phi) x + b sin(phi) z (travel 2a, lift b); the loaded stroke (payload on)
takes T_l, a dwell at the place point (releasing), the unloaded return T_u, a dwell at the pick
point (gripping) until the period 1 / rate. A rest-to-rest timing law of duration T along a
fixed path has its peak acceleration A* / T^2 (A* from the law's shape and the path), so each
peak fixes its stroke time; the two strokes fit a cycle when T_l + T_u <= 1 / rate.

:func:`size` gives the motor figures of the robot's own gear; :func:`gear_choice` compares
ratios for a motor (its rotor inertia and ratings) and gives the RMS-optimal one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinmodel.delta.io import MotorRatings
from pinmodel.delta.params import plain
from pinmodel.errors import InputError, ModelError
from pinmodel.trajectory._common import G_N, TIMING_KINDS
from pinmodel.trajectory.cartesian import EllipsePath, TimingLaw
from pinmodel.trajectory.sizing import _stroke_peak, torque_stats

__all__ = [
    "DeltaCycle",
    "DeltaSizing",
    "GearChoice",
    "GearOption",
    "LawFeasibility",
    "feasibility",
    "gear_choice",
    "plan_cycle",
    "size",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]


def _law(kind: str, length: float, duration: float) -> TimingLaw:
    if kind == "trapezoidal":  # t_c = T / 3
        return TimingLaw(
            length, duration, "trapezoidal", v_max=1.5 * length / duration,
            a_max=4.5 * length / duration**2,
        )  # fmt: skip
    return TimingLaw(length, duration, kind)


@dataclass(frozen=True)
class LawFeasibility:
    """Whether one timing law meets the accelerations at the rate.

    Attributes:
        timing: The law. loaded_time, unloaded_time: Stroke times at the two peaks [s].
        max_rate_hz: The highest cycle rate with no dwell, 1 / (T_l + T_u) [Hz].
        fits: T_l + T_u <= the period.
    """

    timing: str
    loaded_time: float
    unloaded_time: float
    max_rate_hz: float
    fits: bool


def _path(center: FloatArray, travel: float, lift: float) -> EllipsePath:
    return EllipsePath(
        center, travel / 2.0, lift, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0), theta0=math.pi, theta1=0.0
    )


def feasibility(
    travel: float = 0.3,
    lift: float = 0.025,
    *,
    loaded_g: float = 15.0,
    unloaded_g: float = 30.0,
    cycle_hz: float = 3.5,
) -> list[LawFeasibility]:
    """For each timing law, the stroke times at the two peak accelerations and the highest
    rate they allow (the geometry alone decides: the robot does not enter)."""
    for name, value in (
        ("travel", travel), ("lift", lift), ("loaded_g", loaded_g), ("unloaded_g", unloaded_g),
        ("cycle_hz", cycle_hz),
    ):  # fmt: skip
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a finite number > 0, got {plain(value)!r}")
    path = _path(np.zeros(3), travel, lift)
    out = []
    for kind in TIMING_KINDS:
        shape = _stroke_peak(path, _law(kind, path.length, 1.0))  # A* [m]
        t_l = math.sqrt(shape / (loaded_g * G_N))
        t_u = math.sqrt(shape / (unloaded_g * G_N))
        out.append(LawFeasibility(kind, t_l, t_u, 1.0 / (t_l + t_u), t_l + t_u <= 1 / cycle_hz))
    return out


@dataclass(frozen=True)
class DeltaCycle:
    """One pick-and-place cycle sampled at a fixed rate.

    Attributes:
        t: Times, (N,), from 0 to the period [s]. p, p_d, p_dd: Platform motion, (N, 3).
        theta, theta_d, theta_dd: Arm motion (the IGM and its derivatives), (N, 3).
        loaded: True where the payload is carried (the loaded stroke and the dwell at the
            place point), (N,).
        loaded_time, unloaded_time, dwell, period: [s]. timing: The law.
        peak_g: Achieved peak ||pddot|| of the loaded and the unloaded strokes [g].
    """

    t: FloatArray
    p: FloatArray
    p_d: FloatArray
    p_dd: FloatArray
    theta: FloatArray
    theta_d: FloatArray
    theta_dd: FloatArray
    loaded: NDArray[np.bool_]
    loaded_time: float
    unloaded_time: float
    dwell: float
    period: float
    timing: str
    peak_g: tuple[float, float]


def plan_cycle(
    delta: object,
    *,
    center: object = None,
    travel: float = 0.3,
    lift: float = 0.025,
    loaded_g: float = 15.0,
    unloaded_g: float = 30.0,
    cycle_hz: float = 3.5,
    timing: str = "quintic",
    sample_hz: float = 1000.0,
) -> DeltaCycle:
    """The notes' cycle for a Delta (default: 300 x 25 mm, 15 g loaded, 30 g unloaded,
    3.5 Hz, quintic), centred at ``center`` (default: the largest workspace cylinder's centre).

    Raises:
        InputError: the law cannot meet the accelerations at this rate (the message says which
            laws can, and the highest rate of the requested one); UnreachableError: the path
            leaves the workspace.
    """
    from pinmodel.delta.model import Delta

    if not isinstance(delta, Delta):
        raise InputError(f"delta must be a pinmodel Delta, got {type(delta).__name__}")
    if timing not in TIMING_KINDS:
        raise InputError(f"timing must be one of {', '.join(TIMING_KINDS)}; got {timing!r}")
    table = feasibility(travel, lift, loaded_g=loaded_g, unloaded_g=unloaded_g, cycle_hz=cycle_hz)
    laws = {f.timing: f for f in table}
    chosen = laws[timing]
    if not chosen.fits:
        ok = [f.timing for f in laws.values() if f.fits]
        best = max(laws.values(), key=lambda f: f.max_rate_hz)
        alternative = (
            f"the {', '.join(ok)} law{'s' if len(ok) > 1 else ''} can"
            if ok
            else f"no law can (the fastest, {best.timing}, allows {best.max_rate_hz:.3g} Hz)"
        )
        raise InputError(
            f"a {timing} stroke pair takes {chosen.loaded_time:.4g} s at {loaded_g:g} g and "
            f"{chosen.unloaded_time:.4g} s at {unloaded_g:g} g, more than the period "
            f"{1 / cycle_hz:.4g} s of {cycle_hz:g} Hz: the {timing} law allows at most "
            f"{chosen.max_rate_hz:.4g} Hz; {alternative}"
        )
    if not (isinstance(sample_hz, (int, float)) and math.isfinite(sample_hz) and sample_hz > 0):
        raise InputError(f"sample_hz must be a finite number > 0, got {plain(sample_hz)!r}")
    c = (
        delta.largest_cylinder(levels=160, rays=36).centre
        if center is None
        else np.asarray(center, dtype=np.float64)
    )
    if c.shape != (3,) or not np.isfinite(c).all():
        raise InputError(f"center must be 3 finite numbers [m], got {center!r}")
    path = _path(c, travel, lift)
    period = 1.0 / cycle_hz
    t_l, t_u = chosen.loaded_time, chosen.unloaded_time
    dwell = 0.5 * (period - t_l - t_u)
    n = max(round(period * sample_hz), 10)
    t = np.linspace(0.0, period, n + 1)
    s, sd, sdd = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
    loaded_law, unloaded_law = _law(timing, path.length, t_l), _law(timing, path.length, t_u)
    first = t <= t_l
    s[first], sd[first], sdd[first] = loaded_law.sample(t[first])
    s[(t > t_l) & (t < t_l + dwell)] = path.length
    back = t >= t_l + dwell
    s2, sd2, sdd2 = unloaded_law.sample(t[back] - (t_l + dwell))
    s[back], sd[back], sdd[back] = path.length - s2, -sd2, -sdd2
    p, dp, ddp = path(s)
    p_d = dp * sd[:, None]
    p_dd = ddp * (sd * sd)[:, None] + dp * sdd[:, None]
    theta, theta_d, theta_dd = delta.joint_motion(p, p_d, p_dd)
    acc = np.linalg.norm(p_dd, axis=1) / G_N
    loaded = t < t_l + dwell
    return DeltaCycle(
        t, p, p_d, p_dd, theta, theta_d, theta_dd, loaded, t_l, t_u, dwell, period, timing,
        (float(acc[loaded].max()), float(acc[~loaded].max())),
    )  # fmt: skip


@dataclass(frozen=True)
class DeltaSizing:
    """Motor and gearbox figures of a cycle (arm side unless "motor" in the name).

    Attributes:
        cycle: The :class:`DeltaCycle`.
        tau: Motor torques of the multibody model at the arm, (N, 3) [N m].
        tau_simplified: The same by the simplified model, (N, 3) [N m].
        difference_pct: max |tau_simplified - tau| / max |tau| per motor [%].
        tau_peak, tau_rms: Of ``tau``, per motor, (3,) [N m].
        speed_peak: max |theta_d| per arm, (3,) [rad/s].
        motor_torque_peak, motor_torque_rms: tau / k_r at the motor shaft (ideal gear) [N m].
        motor_speed_peak: k_r max |theta_d| [rad/s].
        reflected_inertia: k_r^2 I_m at the arm [kg m^2].
        load_inertia: max over the cycle of B_ii(theta) without the rotor [kg m^2].
        inertia_ratio: load_inertia / reflected_inertia; None without rotor data (I_m = 0).
        verdicts: One line per motor rating given (peak, RMS against rated, speed).
        fits: True when every rating given is met, False when one is exceeded, None when the
            file gives no rating (nothing to judge).
    """

    cycle: DeltaCycle
    tau: FloatArray
    tau_simplified: FloatArray
    difference_pct: FloatArray
    tau_peak: FloatArray
    tau_rms: FloatArray
    speed_peak: FloatArray
    motor_torque_peak: FloatArray
    motor_torque_rms: FloatArray
    motor_speed_peak: FloatArray
    reflected_inertia: float
    load_inertia: FloatArray
    inertia_ratio: FloatArray | None
    verdicts: list[str] = field(default_factory=list)
    fits: bool | None = None

    def table(self) -> str:
        """The sizing table, one row per motor."""
        c = self.cycle
        lines = [
            f"cycle: {c.timing}, loaded stroke {c.loaded_time * 1e3:.1f} ms at "
            f"{c.peak_g[0]:.3g} g, unloaded {c.unloaded_time * 1e3:.1f} ms at {c.peak_g[1]:.3g}"
            f" g, dwell {c.dwell * 1e3:.1f} ms x 2, period {c.period * 1e3:.1f} ms",
            "motor  peak tau  RMS tau  simplified  peak speed  motor peak  motor RMS  "
            "motor speed  load/rotor",
            "        [N m]    [N m]    diff [%]    [rad/s]     [N m]      [N m]      [rpm]"
            "       inertia",
        ]
        for i in range(3):
            ratio = "n/a" if self.inertia_ratio is None else f"{self.inertia_ratio[i]:.3g}"
            lines.append(
                f"  {i + 1}   {self.tau_peak[i]:8.4g} {self.tau_rms[i]:8.4g}  "
                f"{self.difference_pct[i]:8.3g}"
                f"   {self.speed_peak[i]:9.4g}   {self.motor_torque_peak[i]:9.4g}  "
                f"{self.motor_torque_rms[i]:9.4g}  {self.motor_speed_peak[i] * 30 / math.pi:10.5g}"
                f"   {ratio:>9s}"
            )
        if self.inertia_ratio is None:
            lines.append(f"load/rotor inertia: {NO_ROTOR}")
        lines.extend(self.verdicts)
        return "\n".join(lines)


NO_ROTOR = "n/a (no rotor data: [delta.motor].rotor_inertia not given)"


def _refuse_massless(delta: Any, massless: bool) -> None:
    """A Delta without mass has nothing to size: zero torques, 0 / 0 ratios."""
    if massless:
        raise ModelError(
            f"Delta {delta.name!r} has no mass (no [delta.mass] values): a sizing needs the "
            "masses of the arms, elbows, forearms and platform; plan_cycle gives the cycle's "
            "kinematics (speeds) alone"
        )


def _cycle_torques(
    delta: Any, cycle: DeltaCycle, payload: float, model: str = "multibody"
) -> FloatArray:
    """Arm-side torques (N, 3) [N m] along the cycle, the payload on where it is carried."""
    L = cycle.loaded
    args = (cycle.theta, cycle.theta_d, cycle.theta_dd)
    tau = np.empty_like(cycle.theta)
    for mask, m in ((L, payload), (~L, 0.0)):
        if mask.any():
            sub = tuple(a[mask] for a in args)
            tau[mask] = delta.inverse_dynamics(sub[0], sub[1], sub[2], m, model=model)
    return tau


def size(delta: object, payload: float = 1.0, **cycle_options: object) -> DeltaSizing:
    """Plan the notes' cycle (:func:`plan_cycle` options) and size the motors for it.

    Raises:
        ModelError: the Delta has no mass (nothing to size; :func:`plan_cycle` gives the
            cycle's kinematics). InputError: bad cycle options (:func:`plan_cycle`).
    """
    from pinmodel.delta.model import Delta

    if not isinstance(delta, Delta):
        raise InputError(f"delta must be a pinmodel Delta, got {type(delta).__name__}")
    _refuse_massless(delta, delta.kinematic_only)
    cycle = plan_cycle(delta, **cycle_options)  # type: ignore[arg-type]
    tau = _cycle_torques(delta, cycle, payload)
    tau_s = _cycle_torques(delta, cycle, payload, "simplified")
    stats = torque_stats(tau, cycle.t)
    worst = np.max(np.abs(tau), axis=0)
    gap = np.max(np.abs(tau_s - tau), axis=0)
    diff = 100.0 * gap / np.where(worst > 0, worst, 1.0)  # a motor with no torque: 0 %
    masses = delta.masses
    k = masses.gear_ratio
    speed = np.max(np.abs(cycle.theta_d), axis=0)
    B = delta.B(cycle.theta[:: max(1, len(cycle.t) // 100)])
    load = np.max(np.diagonal(B, axis1=1, axis2=2), axis=0) - masses.armature
    reflected = masses.armature
    ratio = load / reflected if reflected > 0 else None
    verdicts = []
    met: list[bool] = []
    r = delta.ratings
    for label, need, have in (
        ("peak torque", stats.peak / k, r.peak_torque),
        ("RMS torque against rated", stats.rms / k, r.rated_torque),
        ("speed", speed * k, r.max_speed),
    ):
        if have is None:
            continue
        needed = float(np.max(need))
        met.append(needed <= have)
        verdict = "ok" if met[-1] else "EXCEEDED"
        verdicts.append(
            f"{label}: needs {needed:.4g}, motor gives {have:.4g} (motor side, SI units): {verdict}"
        )
    return DeltaSizing(
        cycle, tau, tau_s, diff, stats.peak, stats.rms, speed, stats.peak / k, stats.rms / k,
        speed * k, reflected, load, ratio, verdicts, all(met) if met else None,
    )  # fmt: skip


@dataclass(frozen=True)
class GearOption:
    """One gear ratio for a motor, on the cycle (motor side, ideal gear; per motor (3,)).

    Attributes:
        gear_ratio: k_r. motor_torque_peak, motor_torque_rms: [N m].
        motor_speed_peak: [rad/s]. inertia_ratio: load inertia / k_r^2 I_m [-].
        fits: Within every rating given (None: the motor has no ratings).
        verdict: Which ratings it exceeds, or "ok".
    """

    gear_ratio: float
    motor_torque_peak: FloatArray
    motor_torque_rms: FloatArray
    motor_speed_peak: FloatArray
    inertia_ratio: FloatArray
    fits: bool | None
    verdict: str


@dataclass(frozen=True)
class GearChoice:
    """Gear ratios compared for one motor on one cycle (:func:`gear_choice`).

    Attributes:
        rotor_inertia: I_m [kg m^2]. ratings: The motor's ratings.
        options: One :class:`GearOption` per ratio, in the order given.
        best: The option with the lowest RMS motor torque among those that fit the ratings
            (all of them when the motor has no ratings); None when none fits.
        rms_optimal_ratio: Per motor, the ratio that minimises the RMS motor torque,
            k* = (int tau_L^2 dt / int theta_dd^2 dt)^(1/4) / sqrt(I_m), with tau_L the arm
            torque without the rotor: tau_m = tau_L / k + k I_m theta_dd [N m].
    """

    rotor_inertia: float
    ratings: MotorRatings
    options: tuple[GearOption, ...]
    best: GearOption | None
    rms_optimal_ratio: FloatArray

    def table(self) -> str:
        """One row per ratio (the worst motor of each figure)."""
        k_opt = ", ".join(f"{k:.4g}" for k in self.rms_optimal_ratio)
        lines = [
            f"rotor inertia {self.rotor_inertia:.4g} kg m^2; RMS-optimal ratio per motor: {k_opt}",
            "  ratio  motor peak  motor RMS  motor speed  load/rotor  verdict",
            "           [N m]       [N m]      [rpm]       inertia",
        ]
        for o in self.options:
            mark = " <- best" if o is self.best else ""
            lines.append(
                f"  {o.gear_ratio:5.4g}  {o.motor_torque_peak.max():10.4g}  "
                f"{o.motor_torque_rms.max():9.4g}  {o.motor_speed_peak.max() * 30 / math.pi:11.5g}"
                f"  {o.inertia_ratio.min():10.3g}  {o.verdict}{mark}"
            )
        if self.best is None:  # every option exceeds some rating given
            lines.append("  no ratio fits this motor's ratings: choose a larger motor")
        return "\n".join(lines)


def gear_choice(
    delta: object,
    ratios: Sequence[float],
    *,
    rotor_inertia: float | None = None,
    ratings: MotorRatings | None = None,
    payload: float = 1.0,
    cycle: DeltaCycle | None = None,
    **cycle_options: object,
) -> GearChoice:
    """Compare gear ratios for a motor on the notes' cycle.

    The arm torque without the rotor, tau_L (multibody model), is computed once; a rotor of
    inertia I_m behind a gear k adds k^2 I_m theta_dd at the arm, so at the motor
    tau_m = tau_L / k + k I_m theta_dd and omega_m = k theta_d (an ideal gear).

    Args:
        delta: The robot (its rotor inertia and ratings are the defaults).
        ratios: Gear ratios k_r > 0 to compare.
        rotor_inertia: The motor's I_m [kg m^2]; default the robot file's.
        ratings: The motor's ratings; default the robot file's.
        payload: The carried mass on the loaded stroke [kg].
        cycle: The cycle; default :func:`plan_cycle` with ``cycle_options``.
    """
    from pinmodel.delta.model import Delta

    if not isinstance(delta, Delta):
        raise InputError(f"delta must be a pinmodel Delta, got {type(delta).__name__}")
    try:
        ks = [float(k) for k in ratios]
    except (TypeError, ValueError):
        raise InputError(f"ratios must be numbers, got {ratios!r}") from None
    if not ks or not all(math.isfinite(k) and k > 0 for k in ks):
        raise InputError(f"ratios must be one or more finite numbers > 0, got {ratios!r}")
    I_m = delta.masses.rotor_inertia if rotor_inertia is None else rotor_inertia
    if not (isinstance(I_m, (int, float)) and math.isfinite(I_m) and I_m > 0):
        raise InputError(f"rotor_inertia must be a finite number > 0 [kg m^2], got {plain(I_m)!r}")
    ratings = delta.ratings if ratings is None else ratings
    if not isinstance(ratings, MotorRatings):
        raise InputError(f"ratings must be a MotorRatings, got {type(ratings).__name__}")
    bare = delta._of(
        delta.geometry, replace(delta.masses, rotor_inertia=0.0), delta.name, delta.source,
        delta.ratings,
    )  # fmt: skip
    _refuse_massless(delta, bare.kinematic_only)
    if cycle is None:
        cycle = plan_cycle(delta, **cycle_options)  # type: ignore[arg-type]
    tau_L = _cycle_torques(bare, cycle, payload)
    acc = cycle.theta_dd
    B = bare.B(cycle.theta[:: max(1, len(cycle.t) // 100)])
    load = np.max(np.diagonal(B, axis1=1, axis2=2), axis=0)
    w = np.zeros(len(cycle.t))  # trapezoidal weights, as torque_stats integrates
    dt = np.diff(cycle.t)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    k_opt = (np.sum(w[:, None] * tau_L**2, axis=0) / np.sum(w[:, None] * acc**2, axis=0)) ** 0.25
    k_opt /= math.sqrt(I_m)
    options = []
    for k in ks:
        tau_m = tau_L / k + k * I_m * acc
        stats = torque_stats(tau_m, cycle.t)
        speed = k * np.max(np.abs(cycle.theta_d), axis=0)
        exceeded = [
            label
            for label, need, have in (
                ("peak torque", stats.peak, ratings.peak_torque),
                ("rated torque", stats.rms, ratings.rated_torque),
                ("speed", speed, ratings.max_speed),
            )
            if have is not None and float(np.max(need)) > have
        ]
        rated = any(
            x is not None for x in (ratings.peak_torque, ratings.rated_torque, ratings.max_speed)
        )
        fits = (not exceeded) if rated else None
        verdict = "exceeds " + ", ".join(exceeded) if exceeded else ("ok" if rated else "-")
        options.append(
            GearOption(k, stats.peak, stats.rms, speed, load / (k * k * I_m), fits, verdict)
        )
    candidates = [o for o in options if o.fits is not False]
    best = min(candidates, key=lambda o: float(o.motor_torque_rms.max())) if candidates else None
    return GearChoice(float(I_m), ratings, tuple(options), best, k_opt)
