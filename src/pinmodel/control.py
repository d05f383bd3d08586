"""Joint-space motion control with its sensors and actuators (book chapter 8).

Controllers map the measured state and the reference to a joint torque, once per control period:

* :class:`PID`: independent-joint PID with saturation and anti-windup (book sec. 8.3.1);
* :class:`PDGravity`: PD control with gravity compensation (book sec. 8.5.1);
* :class:`ComputedTorque`: inverse dynamics control (book sec. 8.5.2), on the controller's own
  model of the robot, which may differ from the plant (:func:`with_payload` builds such a
  model).

The sensor and actuator models of a sampled digital controller (course notes: encoders of 32,000
and 320,000 counts per revolution, a 12- or 14-bit torque DAC):

* :class:`Encoder`: position quantisation (and noise) of an incremental encoder;
* :class:`VelocityEstimator`: backward difference of the measured positions at the control
  period, optionally low-pass filtered;
* :class:`Actuator`: torque saturation and DAC quantisation.

Conventions:

* Every controller has the call ``controller(t, q, qd, q_d, qd_d, qdd_d) -> tau``: measured
  q, qd, reference q_d, qd_d, qdd_d, each a float64 array of shape (n,) [rad or m, /s, /s^2];
  tau (n,) [N m or N] is a fresh array the caller may keep. The errors are
  e = q_d - q (the book's q~) and ė = qd_d - qd.
* The control period ``dt`` [s] reaches a controller through its constructor or through
  ``reset(dt)``, which the simulator calls before each run (``reset()`` keeps the current dt).
  With ``dt = None`` the integral of :class:`PID` uses the elapsed time ``t - t_prev`` between
  successive calls instead; :class:`PDGravity` and :class:`ComputedTorque` do not need it.
* Gains are diagonal: a scalar (every joint) or one value per joint, shape (n,).
* Constructors validate their parameters (an :class:`~pinmodel.errors.InputError` names the
  parameter); the per-call paths do not validate anything: they expect float64 arrays of
  shape (n,), as a simulator passes them.
"""

from __future__ import annotations

import bisect
import math
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinmodel._inputs import flag
from pinmodel._inputs import rng as _rng
from pinmodel.errors import InputError
from pinmodel.robot import Robot

__all__ = [
    "ANTI_WINDUP",
    "DEFAULT_GAIN_RULE",
    "PID",
    "Actuator",
    "ComputedTorque",
    "Controller",
    "Encoder",
    "Feedforward",
    "GainRule",
    "Gains",
    "GravityFeedforward",
    "InverseDynamicsFeedforward",
    "PDGravity",
    "TabulatedFeedforward",
    "VelocityEstimator",
    "check_plant_step",
    "default_gains",
    "gravity_feedforward",
    "inverse_dynamics_feedforward",
    "pole_placement",
    "with_payload",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
Feedforward = Callable[
    [float, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray], FloatArray
]
"""A feed-forward torque with the controller's signature: ``ff(t, q, qd, q_d, qd_d, qdd_d)``."""
ANTI_WINDUP = ("clamp", "back_calculation", "none")
LAWS = ("pid", "pd", "computed-torque")
_TWO_PI = 2.0 * math.pi


# -- parameter checks (construction time only) -------------------------------------------------
def _per_joint(
    value: ArrayLike,
    name: str,
    n: int | None,
    *,
    positive: bool = False,
    unit: str = "",
) -> FloatArray:
    """``value`` as a read-only float64 array of shape (n,) (or (1,) when n is None and value
    is a scalar), finite and >= 0 (> 0 if ``positive``)."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(
            f"{name} must be a number or one number per joint{unit}; got {value!r}"
        ) from None
    if arr.ndim > 1 or (arr.ndim == 1 and n is not None and arr.shape[0] != n):
        expected = "a scalar" + (f" or shape ({n},)" if n is not None else " or shape (n,)")
        raise InputError(f"{name} must be {expected}{unit}; got shape {arr.shape}")
    if arr.ndim == 1 and arr.shape[0] == 0:
        raise InputError(f"{name} must not be empty")
    if not np.isfinite(arr).all():
        raise InputError(f"{name} must be finite{unit}; got {arr}")
    bad = arr <= 0 if positive else arr < 0
    if bad.any():
        which = "positive" if positive else "non-negative"
        raise InputError(f"{name} must be {which}{unit}; got {arr}")
    if arr.ndim == 0:
        arr = np.full(n if n is not None else 1, float(arr))
    arr.setflags(write=False)
    return arr


def _length(name_values: dict[str, Any]) -> int | None:
    """The common length of the per-joint parameters given as sequences, None if all scalar."""
    lengths = {}
    for name, value in name_values.items():
        if value is None:
            continue
        shape = np.shape(value)
        if len(shape) == 1:
            lengths[name] = shape[0]
    if len(set(lengths.values())) > 1:
        listed = ", ".join(f"{k} ({v})" for k, v in lengths.items())
        raise InputError(f"per-joint parameters must have the same length; got {listed}")
    return next(iter(lengths.values())) if lengths else None


def _period(dt: Any, name: str = "dt") -> float:
    """A control period [s]: a finite positive number."""
    try:
        value = float(dt)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a positive number of seconds; got {dt!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{name} must be a positive number of seconds; got {dt!r}")
    return value


def _frequency(f: Any, name: str, kind: str = "frequency [Hz]") -> float:
    """A frequency (``kind`` names it and its unit in messages): a finite positive number."""
    try:
        value = float(f)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a positive {kind}; got {f!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{name} must be a positive {kind}; got {f!r}")
    return value


def _robot(robot: Any) -> Any:
    if not isinstance(robot, Robot) and not getattr(robot, "closed_chain", False):
        raise InputError(f"robot must be a pinmodel Robot or Delta; got {type(robot).__name__}")
    if robot.kinematic_only:
        raise InputError(f"robot {robot.name!r} has no mass: it cannot be used for dynamics")
    return robot


# -- controllers --------------------------------------------------------------------------------
class Controller(ABC):
    """Base class: a joint-space controller called once per control period.

    Attributes:
        n: Number of joints.
        dt: Control period [s], or None (set by the constructor or by :meth:`~Controller.reset`).
    """

    n: int
    dt: float | None

    def __init__(self, n: int, dt: float | None = None) -> None:
        self.n = n
        self.dt = None if dt is None else _period(dt)

    def reset(self, dt: float | None = None) -> None:
        """Clear integrators and memories before a run; set the control period if given.

        Args:
            dt: Control period [s]; None keeps the current one.
        """
        if dt is not None:
            self.dt = _period(dt)
        self._clear()

    def _clear(self) -> None:  # noqa: B027 - a hook: stateless controllers have nothing to clear
        """Clear the controller's memories (subclasses with a state override this)."""

    @abstractmethod
    def __call__(
        self,
        t: float,
        q: FloatArray,
        qd: FloatArray,
        q_d: FloatArray,
        qd_d: FloatArray,
        qdd_d: FloatArray,
    ) -> FloatArray:
        """Commanded torque tau (n,) [N m or N] from the measured q, qd and the reference
        q_d, qd_d, qdd_d, each (n,), at time t [s]."""


class PID(Controller):
    """Independent-joint PID control (book sec. 8.3.1), per joint i:

        u_i = K_P,i e_i + K_I,i ∫ e_i dt + K_D,i ė_i + tau_ff,i,    e = q_d - q,  ė = qd_d - qd,
        tau_i = sat(u_i) = min(max(u_i, -tau_max,i), tau_max,i).

    The derivative acts on the measured velocity error ė = qd_d - qd (no derivative kick on a
    step of q_d, no differentiation of quantised positions inside the controller: give it a
    velocity from a :class:`VelocityEstimator` when only positions are measured).

    Sampled integral (forward Euler): the controller keeps the integral term
    u_I = K_I ∫ e dt [N m]; at the call k it adds h_k r_{k-1}, where r_{k-1} is the rate
    computed at the previous call and h_k the period (``dt``, or ``t_k - t_{k-1}`` when dt is
    None), so the torque at t_k integrates the errors up to t_{k-1}. The rate is
    r = K_I e without saturation, and with it (``anti_windup``):

    * ``"clamp"`` (conditional integration): r_i = 0 while joint i is saturated and e_i would
      drive it further into saturation (u_i e_i > 0), else K_I,i e_i;
    * ``"back_calculation"`` (Åström and Hägglund): r = K_I e + K_b (sat(u) - u), which bleeds
      the integral at the rate K_b [1/s] while the output is saturated;
    * ``"none"``: r = K_I e always (the integral winds up; for comparison).

    Args:
        Kp: Proportional gains, scalar or (n,) [N m/rad].
        Ki: Integral gains, scalar or (n,) [N m/(rad s)].
        Kd: Derivative gains, scalar or (n,) [N m s/rad].
        tau_max: Output saturation, scalar or (n,) [N m], > 0; None: no saturation (and no
            anti-windup needed).
        anti_windup: ``"clamp"``, ``"back_calculation"`` or ``"none"``.
        Kb: Back-calculation gain, scalar or (n,) [1/s]; default 1/T_t with the tracking time
            T_t = sqrt(T_i T_d) = sqrt(K_D/K_I) (T_i = K_P/K_I, T_d = K_D/K_P), or K_I/K_P for a
            joint without derivative action; 0 on joints with K_I = 0, and on a pure integral
            joint (K_P = K_D = 0: no tracking time; give Kb, or use ``"clamp"``).
        feedforward: Torque added to u before the saturation, a callable with the controller's
            signature ``ff(t, q, qd, q_d, qd_d, qdd_d) -> (n,)``, e.g.
            :func:`gravity_feedforward`; None: no feed-forward.
        n: Number of joints; required when every per-joint parameter is a scalar.
        dt: Control period [s]; None: set by :meth:`~Controller.reset`, or the elapsed time
            between calls.
    """

    def __init__(
        self,
        Kp: ArrayLike,
        Ki: ArrayLike,
        Kd: ArrayLike,
        tau_max: ArrayLike | None = None,
        anti_windup: str = "clamp",
        Kb: ArrayLike | None = None,
        *,
        feedforward: Feedforward | None = None,
        n: int | None = None,
        dt: float | None = None,
    ) -> None:
        given = _length({"Kp": Kp, "Ki": Ki, "Kd": Kd, "tau_max": tau_max, "Kb": Kb})
        if n is not None:
            if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
                raise InputError(f"n must be a positive integer; got {n!r}")
            if given is not None and given != n:
                raise InputError(f"per-joint gains have length {given}, but n = {n}")
        elif given is None:
            raise InputError("n is required when every gain is a scalar (e.g. PID(..., n=6))")
        size = int(n) if n is not None else int(given or 0)
        super().__init__(size, dt)
        self.Kp = _per_joint(Kp, "Kp", size, unit=" [N m/rad]")
        self.Ki = _per_joint(Ki, "Ki", size, unit=" [N m/(rad s)]")
        self.Kd = _per_joint(Kd, "Kd", size, unit=" [N m s/rad]")
        self.tau_max = (
            None if tau_max is None else _per_joint(tau_max, "tau_max", size, positive=True)
        )
        if anti_windup not in ANTI_WINDUP:
            raise InputError(
                f"anti_windup must be one of {', '.join(ANTI_WINDUP)}; got {anti_windup!r}"
            )
        self.anti_windup = anti_windup
        if Kb is None:
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                default = np.where(
                    self.Kd > 0,
                    np.sqrt(self.Ki / np.where(self.Kd > 0, self.Kd, 1.0)),
                    np.where(self.Kp > 0, self.Ki / np.where(self.Kp > 0, self.Kp, 1.0), 0.0),
                )
            if not np.isfinite(default).all():
                raise InputError(
                    "the default back-calculation gain Kb = sqrt(Ki/Kd) (or Ki/Kp) overflows "
                    f"for these gains ({default.tolist()}); give Kb"
                )
            self.Kb = _per_joint(default, "Kb", size, unit=" [1/s]")
        else:
            Kb_arr = _per_joint(Kb, "Kb", size, unit=" [1/s]")
            self.Kb = np.where(self.Ki > 0, Kb_arr, 0.0)  # no integral, nothing to bleed
            self.Kb.setflags(write=False)
        if feedforward is not None and not callable(feedforward):
            raise InputError(
                "feedforward must be callable as ff(t, q, qd, q_d, qd_d, qdd_d); got "
                f"{type(feedforward).__name__}"
            )
        self.feedforward = feedforward
        self._integral = bool(self.Ki.any())
        self._neg_tau_max = np.zeros(size) if self.tau_max is None else -self.tau_max
        self._u_I = np.zeros(size)
        self._rate = np.zeros(size)
        self._t_prev: float | None = None

    @property
    def integral(self) -> FloatArray:
        """The integral term u_I = K_I ∫ e dt [N m], shape (n,) (a copy)."""
        return self._u_I.copy()

    def _clear(self) -> None:
        self._u_I[:] = 0.0
        self._rate[:] = 0.0
        self._t_prev = None

    def __call__(
        self,
        t: float,
        q: FloatArray,
        qd: FloatArray,
        q_d: FloatArray,
        qd_d: FloatArray,
        qdd_d: FloatArray,
    ) -> FloatArray:
        e = q_d - q
        u = self.Kp * e
        u += self.Kd * (qd_d - qd)
        if self._integral:
            h = self.dt
            if h is None:
                h = 0.0 if self._t_prev is None else t - self._t_prev
                self._t_prev = t
            u_I = self._u_I
            u_I += h * self._rate
            u += u_I
        if self.feedforward is not None:
            u += self.feedforward(t, q, qd, q_d, qd_d, qdd_d)
        tau_max = self.tau_max
        if tau_max is None:
            if self._integral:
                np.multiply(self.Ki, e, out=self._rate)
            return u
        tau = np.minimum(u, tau_max)
        np.maximum(tau, self._neg_tau_max, out=tau)
        if self._integral:
            rate = self._rate
            np.multiply(self.Ki, e, out=rate)
            saturated = tau != u
            if self.anti_windup == "none" or not saturated.any():
                return tau
            if self.anti_windup == "clamp":
                saturated &= u * e > 0.0  # pushing further into saturation
                np.copyto(rate, 0.0, where=saturated)
            else:  # back_calculation
                u -= tau  # u - sat(u), reused as scratch
                u *= self.Kb
                rate -= u
        return tau

    def __repr__(self) -> str:
        return f"PID(n={self.n}, anti_windup={self.anti_windup!r}, dt={self.dt!r})"


class _ModelBasedPD(Controller):
    """A PD law on e = q_d - q, ė = qd_d - qd that also uses a model of the robot; subclasses
    give the units of their gains in ``_units``."""

    _units: tuple[str, str] = ("", "")

    def __init__(
        self, robot: Any, Kp: ArrayLike, Kd: ArrayLike, *, dt: float | None = None
    ) -> None:
        robot = _robot(robot)
        super().__init__(robot.n, dt)
        self.robot = robot
        self.Kp = _per_joint(Kp, "Kp", robot.n, unit=self._units[0])
        self.Kd = _per_joint(Kd, "Kd", robot.n, unit=self._units[1])


class PDGravity(_ModelBasedPD):
    """PD control with gravity compensation (book sec. 8.5.1):

        tau = K_P e + K_D ė + g(q),    e = q_d - q,  ė = qd_d - qd.

    For regulation (constant q_d, qd_d = 0) this is the book's u = g(q) + K_P q~ - K_D qd,
    globally asymptotically stable for any positive definite K_P, K_D (Lyapunov, with the
    model's g exact). For tracking the derivative acts on the velocity error ė = qd_d - qd; the
    law then has no acceleration feed-forward, so a tracking error remains (use
    :class:`ComputedTorque` to cancel the dynamics). g(q) is evaluated at the measured q, on the
    controller's model ``robot``.

    Args:
        robot: The controller's model (its g(q)).
        Kp: Proportional gains, scalar or (n,) [N m/rad].
        Kd: Derivative gains, scalar or (n,) [N m s/rad].
        dt: Control period [s] (not used by the law; kept for the simulator's contract).
    """

    _units = (" [N m/rad]", " [N m s/rad]")

    def __init__(
        self, robot: Any, Kp: ArrayLike, Kd: ArrayLike, *, dt: float | None = None
    ) -> None:
        super().__init__(robot, Kp, Kd, dt=dt)
        self._g = self.robot.g

    def __call__(
        self,
        t: float,
        q: FloatArray,
        qd: FloatArray,
        q_d: FloatArray,
        qd_d: FloatArray,
        qdd_d: FloatArray,
    ) -> FloatArray:
        tau = self._g(q)
        tau += self.Kp * (q_d - q)
        tau += self.Kd * (qd_d - qd)
        return tau

    def __repr__(self) -> str:
        return f"PDGravity({self.robot.name!r}, n={self.n})"


def _friction_law(robot: Any) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    """(F_v, F_s, dF_s) of the model's friction tau_f = F_v qd + F_s sgn(qd) + dF_s |sgn(qd)|,
    shape (n,) each (F_s = (F_s+ + F_s-)/2, dF_s = (F_s+ - F_s-)/2), or None without
    friction."""
    n = robot.n
    if getattr(robot, "closed_chain", False):  # a Delta: the same friction on every arm
        law = robot.masses.friction
        F_v, F_s, dF_s = np.full(n, float(law.viscous)), np.full(n, float(law.coulomb)), np.zeros(n)
    else:
        pos, neg = np.asarray(robot.F_s_pos), np.asarray(robot.F_s_neg)
        F_v, F_s, dF_s = np.array(robot.F_v, dtype=np.float64), 0.5 * (pos + neg), 0.5 * (pos - neg)
    if not (F_v.any() or F_s.any() or dF_s.any()):
        return None
    return F_v, F_s, dF_s


def _friction_hold_correction(
    law: tuple[FloatArray, FloatArray, FloatArray], qd: FloatArray, y: FloatArray, h: float
) -> FloatArray:
    """The mean over one hold period h of the friction torque along the commanded velocity
    ramp v(s) = qd + y s, s in [0, h], minus its value at qd. Shapes (n,) or (R, n).

    Viscous: F_v h y / 2. Coulomb: with v1 = qd + h y, the mean of sgn(v) over the ramp is
    (|v1| - |qd|) / (v1 - qd), the time-weighted share of each sign (exactly sgn(qd) when the
    ramp keeps its sign, so the Coulomb part is then 0; sgn(y) from rest), and the share of
    the period in motion is 1 (|sgn(qd)| when h y = 0)."""
    F_v, F_s, dF_s = law
    out = F_v * y
    out *= 0.5 * h
    v1 = qd + h * y
    if (qd * v1).min() > 0.0:  # every joint keeps its sign over the period: no Coulomb change
        return out
    d = v1 - qd
    s0 = np.sign(qd)
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = np.clip((np.abs(v1) - np.abs(qd)) / d, -1.0, 1.0)
    moving = d != 0.0
    mean = np.where(moving, mean, s0)
    out += F_s * (mean - s0)
    out += dF_s * (np.where(moving, 1.0, np.abs(s0)) - np.abs(s0))
    return out


class ComputedTorque(_ModelBasedPD):
    """Inverse dynamics (computed torque) control (book sec. 8.5.2):

        tau = B(q) y + n(q, qd),    y = qdd_d + K_D ė + K_P e,    e = q_d - q,  ė = qd_d - qd,

    with n(q, qd) = C(q, qd) qd + tau_f(qd) + g(q) of the controller's model (tau_f = F_v qd +
    F_s+ for qd > 0, F_v qd - F_s- for qd < 0: F_s sgn(qd) when the two are equal). With a
    perfect model the closed loop is linear and decoupled: qdd = y, i.e.
    ë + K_D ė + K_P e = 0 for every joint. One RNEA call computes the law:
    tau = ``robot.inverse_dynamics(q, qd, y)`` = B(q) y + n(q, qd) exactly (friction and rotor
    inertias included when the model has them).

    Sampled (a control period h, from the constructor or :meth:`~Controller.reset`, as the
    simulator sets it), the torque is held over [t, t + h] while the plant's velocity follows
    the ramp qd + y s. The smooth terms of n change by O(h) over it, but the Coulomb term
    jumps by F_s+ + F_s- when a joint's velocity changes sign: held at sgn(qd(t)), it pushes
    the wrong way for the rest of the period, and a joint of small inertia is caught at
    qd ~ 0 for good (B_jj y can no longer beat the 2 F_s it meets at each attempt to cross).
    So the law holds the friction's mean over the period along that ramp: F_v (qd + h y / 2)
    for the viscous term (the difference matters when F_v h / B_jj is not small: 1.4 for
    xarm7's wrist at h = 1e-4 s), and for the Coulomb term the mean of sgn(v) from v0 = qd
    to v1 = qd + h y, (|v1| - |v0|) / (v1 - v0): sgn(qd) whenever the ramp keeps its sign
    (the Coulomb torque is then the one above), the break-away F_s sgn(y) from rest. Without
    a period (dt None: a call outside a sampled loop) the law is the instantaneous one above.

    Args:
        robot: The controller's model of the robot; it may differ from the simulated plant
            (a payload or parameter error, see :func:`with_payload`).
        Kp: Proportional gains, scalar or (n,) [1/s^2] (K_P = omega_n^2 per joint).
        Kd: Derivative gains, scalar or (n,) [1/s] (K_D = 2 zeta omega_n).
        dt: Control period h [s]; None: set by :meth:`~Controller.reset` (the simulator
            does), or the instantaneous law.
    """

    _units = (" [1/s^2]", " [1/s]")

    def __init__(
        self, robot: Any, Kp: ArrayLike, Kd: ArrayLike, *, dt: float | None = None
    ) -> None:
        super().__init__(robot, Kp, Kd, dt=dt)
        self._rnea = self.robot.inverse_dynamics
        self._friction = _friction_law(self.robot)

    def __call__(
        self,
        t: float,
        q: FloatArray,
        qd: FloatArray,
        q_d: FloatArray,
        qd_d: FloatArray,
        qdd_d: FloatArray,
    ) -> FloatArray:
        y = self.Kp * (q_d - q)
        y += self.Kd * (qd_d - qd)
        y += qdd_d
        tau = self._rnea(q, qd, y)
        if self._friction is not None and self.dt is not None:
            tau += _friction_hold_correction(self._friction, qd, y, self.dt)
        return tau

    def __repr__(self) -> str:
        return f"ComputedTorque({self.robot.name!r}, n={self.n})"


class GravityFeedforward:
    """Gravity compensation as a :class:`PID` feed-forward: g(q), or g(q_d) with ``desired``
    (computable off line along the reference), on the model ``robot``.

    Attributes:
        robot: The controller's model (its g). desired: Evaluate at q_d instead of q.
    """

    def __init__(self, robot: Any, *, desired: bool = False) -> None:
        self.robot = _robot(robot)
        self.desired = flag(desired, "desired")
        self._g = self.robot.g

    def __call__(
        self,
        t: float,
        q: FloatArray,
        qd: FloatArray,
        q_d: FloatArray,
        qd_d: FloatArray,
        qdd_d: FloatArray,
    ) -> FloatArray:
        return self._g(q_d if self.desired else q)

    def __repr__(self) -> str:
        return f"GravityFeedforward({self.robot.name!r}, desired={self.desired})"


class InverseDynamicsFeedforward:
    """Computed torque feed-forward along the reference (book sec. 8.4), for :class:`PID`:
    tau_ff = B(q_d) qdd_d + n(q_d, qd_d), by RNEA on the controller's model ``robot``."""

    def __init__(self, robot: Any) -> None:
        self.robot = _robot(robot)
        self._rnea = self.robot.inverse_dynamics

    def __call__(
        self,
        t: float,
        q: FloatArray,
        qd: FloatArray,
        q_d: FloatArray,
        qd_d: FloatArray,
        qdd_d: FloatArray,
    ) -> FloatArray:
        return self._rnea(q_d, qd_d, qdd_d)

    def __repr__(self) -> str:
        return f"InverseDynamicsFeedforward({self.robot.name!r})"


def gravity_feedforward(robot: Any, *, desired: bool = False) -> GravityFeedforward:
    """Gravity compensation as a :class:`PID` feed-forward: g(q), or g(q_d) with ``desired``
    (computable off line along the reference)."""
    return GravityFeedforward(robot, desired=desired)


def inverse_dynamics_feedforward(robot: Any) -> InverseDynamicsFeedforward:
    """Computed torque feed-forward along the reference (book sec. 8.4), for :class:`PID`:
    tau_ff = B(q_d) qdd_d + n(q_d, qd_d), by RNEA on the controller's model."""
    return InverseDynamicsFeedforward(robot)


# -- gains --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Gains:
    """Diagonal gains of one control law, (n,) each, and the rule that gave them.

    Attributes:
        Kp, Ki, Kd: Proportional, integral and derivative gains (units of the law: [N m/rad],
            [N m/(rad s)], [N m s/rad] for "pid" and "pd"; [1/s^2], 0, [1/s] for
            "computed-torque").
        law: "pid", "pd" or "computed-torque". bandwidth_hz: The closed-loop pole [Hz].
        inertia: The joint inertias b_i the gains were placed with [kg m^2 or kg].
    """

    Kp: FloatArray
    Ki: FloatArray
    Kd: FloatArray
    law: str
    bandwidth_hz: float
    inertia: FloatArray
    note: str = ""

    def describe(self) -> str:
        """One line: the rule and the gains (and the note, e.g. why omega was lowered)."""
        w = _TWO_PI * self.bandwidth_hz

        def fmt(x: FloatArray) -> str:
            return np.array2string(x, precision=4, separator=", ")

        note = f" ({self.note})" if self.note else ""
        return (
            f"{self.law} gains, every closed-loop pole at -2 pi {self.bandwidth_hz:.4g} Hz "
            f"(-{w:.4g} rad/s){note}: Kp {fmt(self.Kp)}, Ki {fmt(self.Ki)}, Kd {fmt(self.Kd)}"
        )


def pole_placement(
    inertia: ArrayLike, bandwidth_hz: float, law: str = "pid", *, n: int | None = None
) -> Gains:
    """Gains that put every pole of each joint's loop at s = -omega, omega = 2 pi f.

    Each joint is taken as a decoupled inertia b_i (the diagonal of B(q) at a configuration,
    rotors included; book sec. 8.3: the independent-joint model with the coupling as a
    disturbance), so the closed loop of a PID on b s^2 is

        b s^3 + K_D s^2 + K_P s + K_I = b (s + omega)^3:  K_D = 3 b omega, K_P = 3 b omega^2,
                                                          K_I = b omega^3;

    a PD (with gravity compensation) gives b (s + omega)^2: K_D = 2 b omega, K_P = b omega^2
    (critically damped); computed torque makes the loop qdd = y exactly, so
    K_P = omega^2, K_D = 2 omega [1/s^2, 1/s], whatever b.

    Args:
        inertia: b_i > 0, scalar or (n,) [kg m^2 for a revolute joint, kg for a prismatic one].
        bandwidth_hz: f > 0 [Hz]; keep it well below the control rate (f <= rate / 20 is a
            common rule for a sampled loop).
        law: "pid", "pd" or "computed-torque".
        n: Number of joints, for a scalar inertia (default: the length of ``inertia``).
    """
    if law not in LAWS:
        raise InputError(f"law must be one of {', '.join(LAWS)}; got {law!r}")
    f = _frequency(bandwidth_hz, "bandwidth_hz")
    b = _per_joint(inertia, "inertia", n, positive=True, unit=" [kg m^2 or kg]")
    w = _TWO_PI * f
    zero = np.zeros_like(b)
    if law == "pid":
        Kp, Ki, Kd = 3.0 * b * w * w, b * w**3, 3.0 * b * w
    elif law == "pd":
        Kp, Ki, Kd = b * w * w, zero, 2.0 * b * w
    else:
        Kp, Ki, Kd = np.full_like(b, w * w), zero, np.full_like(b, 2.0 * w)
    for arr in (Kp, Ki, Kd):
        arr.setflags(write=False)
    return Gains(Kp, Ki, Kd, law, f, b)


@dataclass(frozen=True)
class GainRule:
    """The constants of :func:`default_gains` and :func:`check_plant_step`: the one table the
    command line shows too (every loop critically damped, zeta = 1).

    Attributes:
        bandwidth: Closed-loop pole omega [rad/s] before the sampled-loop cap (20 rad/s =
            3.18 Hz: computed torque Kp = 400 1/s^2, Kd = 40 1/s).
        margin: rho, the bound on k omega kappa dt_c, the fastest mode of the sampled PD
            loop times the control period: well inside the stability regions of RK4 (2.78),
            semi-implicit Euler (2) and of the zero-order hold.
        plant_margin_rk4, plant_margin_euler: Bounds on lambda_max(B^-1 F_v) dt, the
            plant's fastest friction mode times the integration step: 2 for RK4 (its
            amplification R(-2) = 1/3 still decays without oscillating; real-axis limit
            2.785) and 1 for semi-implicit Euler (1 - lambda dt >= 0: no sign alternation;
            limit 2).
    """

    bandwidth: float = 20.0
    margin: float = 0.5
    plant_margin_rk4: float = 2.0
    plant_margin_euler: float = 1.0


DEFAULT_GAIN_RULE = GainRule()
_DERIVATIVE_FACTOR = {"pid": 3.0, "pd": 2.0, "computed-torque": 2.0}  # K_D = k b omega


def _inertia_matrix(robot: Any, q0: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """B(q0) (n, n) and the viscous friction F_v (n,) of a Robot or a Delta, checked to be
    finite and positive definite."""
    robot = _robot(robot)
    B = np.asarray(robot.B(q0), dtype=np.float64)
    if getattr(robot, "closed_chain", False):
        F_v = np.full(robot.n, float(robot.masses.friction.viscous))
    else:
        F_v = np.asarray(robot.F_v, dtype=np.float64)
    if B.shape != (robot.n, robot.n) or not np.isfinite(B).all():
        raise InputError(f"{robot.name}: B(q0) is not a finite ({robot.n}, {robot.n}) matrix")
    return B, F_v


def _fastest_mode(B: FloatArray, D: FloatArray) -> tuple[float, int]:
    """The largest lambda of D v = lambda B v (D diagonal (n,), B symmetric positive
    definite), and the joint with the largest share of its mode shape v."""
    try:
        L = np.linalg.cholesky(B)
    except np.linalg.LinAlgError:
        raise InputError("B(q0) is not positive definite") from None
    Linv = np.linalg.inv(L)
    M = Linv @ (D[:, None] * Linv.T)  # L^-1 D L^-T, similar to B^-1 D
    lam, W = np.linalg.eigh(0.5 * (M + M.T))
    v = Linv.T @ W[:, -1]  # back to joint coordinates
    return float(lam[-1]), int(np.argmax(np.abs(v)))


def check_plant_step(
    robot: Any,
    q0: ArrayLike,
    dt: float,
    integrator: str = "rk4",
    *,
    rule: GainRule = DEFAULT_GAIN_RULE,
) -> None:
    """Refuse a fixed integration step that is too long for the plant's own friction.

    The viscous friction alone gives the modes qdd = -B^-1 F_v qd; the fastest decays at
    lambda_max(B^-1 F_v) [1/s] (generalised eigenvalue of F_v v = lambda B v, at q0). An
    explicit step follows it only while lambda_max dt stays below the integrator's margin
    (:class:`GainRule`: 2 for RK4, 1 for semi-implicit Euler); no controller gain can fix
    a step beyond it. The adaptive integrator chooses its own steps: nothing to check.

    Args:
        robot: A :class:`~pinmodel.robot.Robot` or a Delta, with mass.
        q0: Configuration where B is evaluated, shape (n,) [rad or m].
        dt: Fixed integration step [s].
        integrator: "rk4", "euler" or "adaptive".
        rule: The margins.

    Raises:
        InputError: the plant is stiff for dt; the message names the joint and the dt that
            would do.
    """
    dt = _period(dt)
    if integrator == "adaptive":
        return
    margin = rule.plant_margin_rk4 if integrator == "rk4" else rule.plant_margin_euler
    B, F_v = _inertia_matrix(robot, q0)
    if not F_v.any():
        return
    rate, j = _fastest_mode(B, F_v)
    if rate * dt <= margin:
        return
    name = robot.joint_names[j]
    raise InputError(
        f"{robot.name}: the plant is stiff for dt = {dt:g} s: its fastest friction mode decays "
        f"at {rate:.3g} 1/s (joint {name!r}: F_v = {F_v[j]:.3g} N m s/rad on B_jj = "
        f"{B[j, j]:.3g} kg m^2), so an {integrator} step needs dt <= {margin / rate:.2g} s: "
        "lower dt (--dt) or use the adaptive integrator (--integrator adaptive)"
    )


def default_gains(
    robot: Any,
    q0: ArrayLike,
    law: str,
    control_dt: float,
    *,
    bandwidth: float = DEFAULT_GAIN_RULE.bandwidth,
    rule: GainRule = DEFAULT_GAIN_RULE,
) -> Gains:
    """Gains chosen from the robot: :func:`pole_placement` on b_i = B_ii(q0), capped for the
    sampled loop.

    Every pole of each decoupled joint loop goes to s = -omega (``pole_placement``, zeta = 1):
    PID K_P = 3 b omega^2, K_I = b omega^3, K_D = 3 b omega; PD K_P = b omega^2,
    K_D = 2 b omega; computed torque K_P = omega^2, K_D = 2 omega. The coupling makes the
    fastest mode of the PD part lambda_max(B^-1 K_D) = k omega kappa, with K_D = k b omega
    and kappa = lambda_max(B^-1 diag(b)) >= 1 (kappa = 1 for computed torque, whose model
    cancels B); the sampled loop needs k omega kappa control_dt <= rho, so

        omega = min(bandwidth, rho / (k kappa control_dt)).

    Args:
        robot: The controller's model, a :class:`~pinmodel.robot.Robot` or a Delta.
        q0: Configuration where B is evaluated (the start of the motion), shape (n,).
        law: "pid", "pd" (PD with gravity compensation) or "computed-torque".
        control_dt: Control period [s].
        bandwidth: The requested omega [rad/s], > 0.
        rule: The constants (the margin rho; the damping is zeta = 1, by ``pole_placement``).

    Returns:
        The :class:`Gains`, with ``bandwidth_hz`` = omega / (2 pi) after the cap and a
        ``note`` saying when and why omega was lowered.

    Raises:
        InputError: a bad law, period or bandwidth, or a B(q0) that is not positive definite.
    """
    if law not in LAWS:
        raise InputError(f"law must be one of {', '.join(LAWS)}; got {law!r}")
    control_dt = _period(control_dt, "control_dt")
    omega = _frequency(bandwidth, "bandwidth", "angular frequency [rad/s]")
    B, _ = _inertia_matrix(robot, q0)
    b = np.diag(B).copy()
    kappa = 1.0 if law == "computed-torque" else _fastest_mode(B, b)[0]
    cap = rule.margin / (_DERIVATIVE_FACTOR[law] * max(kappa, 1.0) * control_dt)
    note = ""
    if cap < omega:
        note = (
            f"lowered from {omega:.4g} rad/s so that k omega kappa dt_c <= {rule.margin:g}, "
            f"with k = {_DERIVATIVE_FACTOR[law]:g}, kappa = {kappa:.3g}, dt_c = {control_dt:g} s"
        )
        omega = cap
    gains = pole_placement(b, omega / _TWO_PI, law)
    return Gains(gains.Kp, gains.Ki, gains.Kd, law, gains.bandwidth_hz, gains.inertia, note)


class TabulatedFeedforward:
    """A feed-forward torque given by samples along the reference (the "a priori" torque of
    the course notes: the model's inverse dynamics computed off line, in one batch), linearly
    interpolated in time, held at the first or last sample outside the table.

    Args:
        t: Sample times, (N,), increasing [s].
        tau: Torques at those times, (N, n) [N m or N].
    """

    def __init__(self, t: ArrayLike, tau: ArrayLike) -> None:
        ts = np.array(t, dtype=np.float64)
        table = np.array(tau, dtype=np.float64)
        if ts.ndim != 1 or ts.shape[0] < 2 or not np.isfinite(ts).all():
            raise InputError(f"t must be 2 or more finite times [s]; got shape {ts.shape}")
        if not (np.diff(ts) > 0).all():
            raise InputError("t must be increasing")
        if table.ndim != 2 or table.shape[0] != ts.shape[0] or not np.isfinite(table).all():
            raise InputError(
                f"tau must be finite, shape ({ts.shape[0]}, n) to match t; got {table.shape}"
            )
        self.t, self.tau, self.n = ts, table, table.shape[1]
        self._t_list = ts.tolist()

    def __call__(
        self,
        t: float,
        q: FloatArray,
        qd: FloatArray,
        q_d: FloatArray,
        qd_d: FloatArray,
        qdd_d: FloatArray,
    ) -> FloatArray:
        times = self._t_list
        if t <= times[0]:
            return self.tau[0].copy()
        if t >= times[-1]:
            return self.tau[-1].copy()
        k = bisect.bisect_right(times, t) - 1
        w = (t - times[k]) / (times[k + 1] - times[k])
        x0 = self.tau[k]
        return np.asarray(x0 + w * (self.tau[k + 1] - x0), dtype=np.float64)

    def __repr__(self) -> str:
        return f"TabulatedFeedforward({self.t.shape[0]} samples, n={self.n})"


# -- model != plant -----------------------------------------------------------------------------
def with_payload(
    robot: Any, mass: float, com: ArrayLike | None = None, *, frame: str | None = None
) -> Any:
    """A copy of ``robot`` carrying an extra point mass (a payload), e.g. for a plant that
    differs from the controller's model.

    The point mass is added to the inertia of the body that holds ``frame``: its mass m, its
    first moment m c, and its rotational inertia about the joint frame m S(c)^T S(c) (a point:
    none about its own centre), through Pinocchio's ``Inertia`` sum (parallel-axis theorem).
    The rest of the model (kinematics, friction, rotors, gravity, end effector) is unchanged.

    Args:
        robot: The robot to copy (not modified).
        mass: Payload mass [kg], >= 0 (0 gives a model equal to the original).
        com: Position of the point mass in ``frame``'s axes, from its origin, shape (3,) [m];
            default the origin of the frame.
        frame: Frame that holds the payload; default the end effector.

    Returns:
        A new :class:`~pinmodel.robot.Robot`.
    """
    try:
        m = float(mass)
    except (TypeError, ValueError):
        raise InputError(f"mass must be a number of kilograms; got {mass!r}") from None
    if not (math.isfinite(m) and m >= 0):
        raise InputError(f"mass must be finite and >= 0 [kg]; got {mass!r}")
    if com is None:
        c = np.zeros(3)
    else:
        try:
            c = np.array(com, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"com must be 3 numbers [m]; got {com!r}") from None
        if c.shape != (3,) or not np.isfinite(c).all():
            raise InputError(f"com must be 3 finite numbers [m]; got {com!r}")
    if getattr(robot, "closed_chain", False):  # a Delta: the payload sits at the platform
        if com is not None or frame is not None:
            raise InputError(
                "a Delta's payload is a point mass at the platform centre: no com/frame"
            )
        return robot.with_payload(m)
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a pinmodel Robot or Delta; got {type(robot).__name__}")
    fid = robot.frame_id(frame)  # NotFoundError lists the frames
    model = pin.Model(robot.model)
    placement = model.frames[fid].placement  # frame in its parent joint's frame
    joint = model.frames[fid].parentJoint
    if joint == 0:
        raise InputError(f"frame {model.frames[fid].name!r} is fixed to the base: no payload")
    lever = placement.act(c)  # the point mass in the joint frame
    model.inertias[joint] = model.inertias[joint] + pin.Inertia(m, lever, np.zeros((3, 3)))
    where = robot.ee if frame is None else frame
    source = f"{robot.source or robot.name} with a {m:g} kg payload at {where}"
    return Robot(
        model,
        ee=robot.ee,
        gravity=robot.gravity,
        source=source,
        coulomb=(robot.F_s_pos, robot.F_s_neg),
    )


# -- sensors ------------------------------------------------------------------------------------
class Encoder:
    """Incremental encoder: quantised joint position, optionally with Gaussian noise.

    With ``counts_per_rev`` counts per revolution of its shaft (after quadrature decoding) and
    the encoder on the motor side of a gear of ratio k_r (motor angle = k_r q; k_r = 1: on the
    joint), the joint resolution is Δq = 2 pi / (k_r cpr) and

        q_m = round((q + w) / Δq) Δq,    w ~ N(0, noise_std^2),

    rounding to the nearest count (|q_m - q| <= Δq/2 without noise). The noise acts before the
    count, so a measurement is always a whole number of counts, as a real encoder reports; its
    statistics on q_m - q are those of w plus the quantisation (variance Δq^2/12 for
    noise_std >> Δq). Zero counts is q = 0 (an incremental encoder referenced at the zero).

    Args:
        counts_per_rev: Counts per revolution of the encoder shaft, an integer >= 1, scalar or
            one per joint (course notes: 32,000 and 320,000).
        noise_std: Standard deviation of the joint-position noise, scalar or (n,) [rad], >= 0.
        seed: Seed (or Generator) of the noise; same seed, same measurements.
        gear_ratio: k_r >= 1 for an encoder on the motor shaft (1: on the joint), scalar or
            (n,) [-]; any positive value is accepted.
    """

    def __init__(
        self,
        counts_per_rev: ArrayLike,
        noise_std: ArrayLike = 0.0,
        seed: int | np.random.Generator | None = None,
        gear_ratio: ArrayLike = 1.0,
    ) -> None:
        n = _length(
            {"counts_per_rev": counts_per_rev, "noise_std": noise_std, "gear_ratio": gear_ratio}
        )
        cpr = _per_joint(counts_per_rev, "counts_per_rev", n, positive=True)
        if (cpr < 1).any() or (cpr != np.round(cpr)).any():
            raise InputError(f"counts_per_rev must be whole numbers >= 1; got {counts_per_rev!r}")
        self.counts_per_rev = cpr
        self.noise_std = _per_joint(noise_std, "noise_std", n, unit=" [rad]")
        self.gear_ratio = _per_joint(gear_ratio, "gear_ratio", n, positive=True)
        scalar = n is None
        resolution = _TWO_PI / (cpr * self.gear_ratio)
        # Scalars stay Python floats on the per-call path (cheaper than (1,) arrays).
        self._resolution: Any = float(resolution[0]) if scalar else resolution
        self._counts_per_rad: Any = 1.0 / self._resolution
        self._std: Any = float(self.noise_std[0]) if scalar else self.noise_std
        self._noisy = bool(self.noise_std.any())
        self._rng = _rng(seed)

    @property
    def resolution(self) -> float | FloatArray:
        """Joint resolution Δq = 2 pi / (k_r cpr) [rad] (a float, or (n,) per joint)."""
        return self._resolution

    def counts(self, q: FloatArray) -> NDArray[np.int64]:
        """The encoder count round((q + w) / Δq) of joint positions q, shape (n,) [-]."""
        if self._noisy:
            q = q + self._rng.normal(0.0, self._std, np.shape(q))
        return np.rint(q * self._counts_per_rad).astype(np.int64)

    def measure(self, q: FloatArray) -> FloatArray:
        """Measured joint positions q_m = round((q + w) / Δq) Δq, shape of q [rad]."""
        if self._noisy:
            q = q + self._rng.normal(0.0, self._std, np.shape(q))
        out = np.rint(q * self._counts_per_rad)
        out *= self._resolution
        return out

    def __repr__(self) -> str:
        return (
            f"Encoder(counts_per_rev={self.counts_per_rev.tolist()}, "
            f"gear_ratio={self.gear_ratio.tolist()}, noise_std={self.noise_std.tolist()})"
        )


class VelocityEstimator:
    """Joint velocity from sampled positions: backward difference, optionally low-pass filtered.

        v_k = (q_m,k - q_m,k-1) / dt,
        qd_k = a qd_k-1 + (1 - a) v_k,    a = exp(-2 pi f_c dt)   (with a cutoff f_c),

    the exact discretisation of the first-order filter 1 / (1 + s / (2 pi f_c)) for an input held
    over the period; without a cutoff qd_k = v_k. The first call after :meth:`reset` has no
    previous sample and returns zeros (the robot starts at rest), as does the filter's state.
    With an encoder of resolution Δq, |v_k - v| <= Δq / dt on a ramp of speed v, and the sum
    of the estimates times dt is the measured displacement exactly.

    Args:
        dt: Sampling (control) period [s]; None: set by :meth:`reset`, as the simulator does.
        cutoff_hz: Cutoff frequency f_c of the filter [Hz], > 0; None: no filter.
    """

    def __init__(self, dt: float | None = None, cutoff_hz: float | None = None) -> None:
        self.cutoff_hz = None if cutoff_hz is None else _frequency(cutoff_hz, "cutoff_hz")
        self.dt: float | None = None
        self._inv_dt = 0.0
        self._a = 0.0
        self._q_prev: FloatArray | None = None
        self._qd: FloatArray = np.zeros(0)
        self.reset(dt)

    def reset(self, dt: float | None = None) -> None:
        """Forget the previous sample and the filter state; set the period if given [s]."""
        if dt is not None:
            self.dt = _period(dt)
            self._inv_dt = 1.0 / self.dt
            self._a = (
                0.0 if self.cutoff_hz is None else math.exp(-_TWO_PI * self.cutoff_hz * self.dt)
            )
        self._q_prev = None

    def __call__(self, q_m: FloatArray) -> FloatArray:
        """The velocity estimate qd_k (a fresh array, shape of q_m) from the measurement q_m,k."""
        q_prev = self._q_prev
        self._q_prev = q_m.copy()
        if q_prev is None:
            if self.dt is None:
                raise InputError("VelocityEstimator: set the period dt (constructor or reset)")
            self._qd = np.zeros_like(self._q_prev)
            return self._qd.copy()
        v = q_m - q_prev
        v *= self._inv_dt
        if self.cutoff_hz is None:
            return v
        qd = self._qd
        qd *= self._a
        v *= 1.0 - self._a
        qd += v
        return qd.copy()

    def __repr__(self) -> str:
        return f"VelocityEstimator(dt={self.dt!r}, cutoff_hz={self.cutoff_hz!r})"


# -- actuators ----------------------------------------------------------------------------------
class Actuator:
    """Torque saturation and DAC quantisation of the commanded torque.

        tau_s = min(max(tau, -tau_max), tau_max),
        tau_out = clip(round(tau_s / LSB), -2^(b-1), 2^(b-1) - 1) LSB,    LSB = 2 FS / 2^b,

    a b-bit bipolar (two's complement) DAC over [-FS, FS): 2^b levels k LSB, zero among them (a
    zero command gives zero torque), the highest FS - LSB. The error is <= LSB/2 on
    [-FS, FS - LSB/2] and <= LSB above. Either stage is optional.

    Args:
        tau_max: Saturation torque, scalar or (n,) [N m], > 0; None: no saturation.
        dac_bits: DAC resolution b, an integer in [1, 53]; None: no quantisation.
        full_scale: DAC full scale FS, scalar or (n,) [N m], > 0; default tau_max (required
            with dac_bits when tau_max is None).
    """

    def __init__(
        self,
        tau_max: ArrayLike | None = None,
        dac_bits: int | None = None,
        full_scale: ArrayLike | None = None,
    ) -> None:
        n = _length({"tau_max": tau_max, "full_scale": full_scale})
        self.tau_max = None if tau_max is None else _per_joint(tau_max, "tau_max", n, positive=True)
        self.dac_bits = dac_bits
        self.full_scale: FloatArray | None = None
        self._lsb: Any = None
        if dac_bits is None:
            if full_scale is not None:
                raise InputError("full_scale is given without dac_bits: set dac_bits too")
        else:
            if (
                isinstance(dac_bits, bool)
                or not isinstance(dac_bits, int | np.integer)
                or not 1 <= dac_bits <= 53
            ):
                raise InputError(f"dac_bits must be an integer in [1, 53]; got {dac_bits!r}")
            if full_scale is None:
                if self.tau_max is None:
                    raise InputError("full_scale is required with dac_bits when tau_max is None")
                self.full_scale = self.tau_max
            else:
                self.full_scale = _per_joint(full_scale, "full_scale", n, positive=True)
            lsb = 2.0 * self.full_scale / 2.0**dac_bits
            self._lsb = float(lsb[0]) if n is None else lsb
            self._code_min = -(2.0 ** (dac_bits - 1))
            self._code_max = 2.0 ** (dac_bits - 1) - 1.0
        if self.tau_max is not None:
            self._hi: Any = float(self.tau_max[0]) if n is None else self.tau_max
            self._lo: Any = -self._hi

    @property
    def lsb(self) -> float | FloatArray | None:
        """The DAC step 2 FS / 2^b [N m]: a float, or (n,) per joint; None without DAC."""
        if self._lsb is None or np.ndim(self._lsb):
            return self._lsb
        return float(self._lsb)

    @property
    def levels(self) -> FloatArray | None:
        """The 2^b output levels of the DAC [N m], shape (2^b,) or (2^b, n); None without DAC."""
        if self._lsb is None:
            return None
        codes = np.arange(self._code_min, self._code_max + 1.0)
        return np.multiply.outer(codes, self._lsb) if np.ndim(self._lsb) else codes * self._lsb

    def apply(self, tau: FloatArray) -> FloatArray:
        """The torque the actuator delivers for the command tau, a fresh array [N m]."""
        if self.tau_max is not None:
            out = np.minimum(tau, self._hi)
            np.maximum(out, self._lo, out=out)
        elif self._lsb is None:
            return np.array(tau, dtype=np.float64)
        else:
            out = np.array(tau, dtype=np.float64)
        if self._lsb is not None:
            out /= self._lsb
            np.rint(out, out=out)
            np.minimum(out, self._code_max, out=out)  # np.clip costs 4x more on (n,)
            np.maximum(out, self._code_min, out=out)
            out *= self._lsb
        return out

    def __repr__(self) -> str:
        tm = None if self.tau_max is None else self.tau_max.tolist()
        fs = None if self.full_scale is None else self.full_scale.tolist()
        return f"Actuator(tau_max={tm}, dac_bits={self.dac_bits}, full_scale={fs})"
