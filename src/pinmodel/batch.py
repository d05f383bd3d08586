"""Many simulation runs in lockstep: R plants stepped together, one Python pass per step.

:func:`simulate_batch` has the contracts of :func:`pinmodel.simulate.simulate` (same
integrators, sampled controller, sensors, actuator, joint limits, stop rules and result
format), for R runs at once. The states are (R, n) arrays; the direct dynamics of all runs
go through Pinocchio's ``abaInParallel`` (one call per RK4 stage, ``threads`` as an option),
and the integrator, the controllers, the sensors and the actuator are vectorised over the
runs. Every part that may differ per run is given per run:

* ``plant``: one :class:`~pinmodel.robot.Robot`, or a sequence of R (payloads, masses,
  friction: e.g. :func:`pinmodel.control.with_payload`); runs whose plants share the same
  rigid-body model are stepped by one ``abaInParallel`` call (friction is applied per run);
* ``controller``, ``encoder``, ``velocity_estimator``, ``actuator``, ``trajectory``: one
  object (each run gets its own copy of its state: integrators, filters, previous samples)
  or a sequence of R (``None`` entries allowed for the sensors and the actuator). A noisy
  encoder given once draws every run's noise from its one generator, so the runs get
  different noise; give one encoder per run, each with its seed, for runs that each equal
  a sequential run;
* ``q0``, ``qd0``: shape (n,) for every run, or (R, n).

The built-in parts are vectorised: :class:`~pinmodel.control.PID` (any anti-windup, with no
feed-forward, a :class:`~pinmodel.control.TabulatedFeedforward`, or the gravity and inverse
dynamics feed-forwards), :class:`~pinmodel.control.PDGravity`,
:class:`~pinmodel.control.ComputedTorque` (their models batched through ``rneaInParallel``),
:class:`~pinmodel.control.Encoder` (each run's noise drawn from its own generator, in blocks),
:class:`~pinmodel.control.VelocityEstimator` and :class:`~pinmodel.control.Actuator`. Any
other controller, feed-forward or trajectory is called run by run: slower, never wrong.

Equality with the sequential simulator: each run of a batch equals
:func:`~pinmodel.simulate.simulate` of the same parameters (both use Pinocchio's WORLD-convention
ABA, and the same arithmetic in the same order); a trajectory given per run is sampled in blocks by
its vectorised ``sample``, which agrees with its scalar call to about 1e-14.

A run that becomes non-finite, or leaves its limits with ``limits="stop"``, stops on its own: its
samples end there and its ``meta`` says why, as :func:`~pinmodel.simulate.simulate` does; the other
runs go on. The figures a user sizes with (peak and RMS torque per joint, largest tracking error,
time at saturation) are accumulated while the runs go, so ``record=False`` keeps them without
storing any time series.
"""

from __future__ import annotations

import copy
import hashlib
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinmodel import control as _control
from pinmodel._inputs import flag
from pinmodel.errors import InputError, ModelError
from pinmodel.robot import _rows  # a parallel call's (n, R) as (R, n), also for n = 1
from pinmodel.simulate import (
    MAX_RESULT_BYTES,
    SimulationResult,
    _bytes,
    _nanmax,
    _progress,
    _schedule,
    _ss,
    check_actuator,
    check_controller,
    check_trajectory,
)

__all__ = ["BATCH_INTEGRATORS", "BatchResult", "simulate_batch"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
BATCH_INTEGRATORS = ("rk4", "euler")
_WORLD = pin.Convention.WORLD
_BLOCK = 256  # control samples of encoder noise, and steps of per-run references, per block


# -- the result ------------------------------------------------------------------------------
@dataclass
class BatchResult:
    """R runs of :func:`simulate_batch`.

    Attributes:
        t: Sample times of the longest run, (T,) [s].
        series: With ``record=True``: the arrays of :class:`~pinmodel.simulate.SimulationResult`
            (``q, qd, qdd, tau, tau_cmd, q_ref, qd_ref, qdd_ref``), each (T, R, n), valid for
            run i up to ``length[i]``; empty with ``record=False``.
        length: Samples of each run, (R,) (T for a complete run, fewer for a stopped one).
        meta: One ``meta`` dictionary per run, as :func:`~pinmodel.simulate.simulate` writes.
        figures: Per-run figures (:func:`~pinmodel.simulate.run_figures`): ``peak_tau``,
            ``rms_tau``, ``max_error``, ``rms_error`` (R, n) [N m, rad]; ``saturation_time``
            (R,) [s].
    """

    t: FloatArray
    series: dict[str, FloatArray]
    length: NDArray[np.int64]
    meta: list[dict[str, Any]]
    figures: dict[str, FloatArray]

    def __len__(self) -> int:
        return len(self.meta)

    @property
    def recorded(self) -> bool:
        """True when the time series were kept (``record=True``)."""
        return bool(self.series)

    @property
    def stable(self) -> NDArray[np.bool_]:
        """(R,) True for the runs that did not become non-finite."""
        return np.array([m["stop_reason"] != "non-finite" for m in self.meta])

    def __getitem__(self, i: int) -> SimulationResult:
        """Run i as a :class:`~pinmodel.simulate.SimulationResult` (fresh arrays)."""
        if isinstance(i, bool) or not isinstance(i, int | np.integer):
            raise InputError(f"a run is selected by an integer index; got {i!r}")
        R = len(self)
        if not -R <= i < R:
            raise InputError(f"run {i} is out of range: the batch has {R} runs")
        i = int(i) % R
        if not self.series:
            raise InputError(
                "this batch kept no time series (record=False): only its figures; "
                "simulate again with record=True for run " + str(i)
            )
        last = int(self.length[i])
        arrays = {name: self.series[name][:last, i].copy() for name in _SERIES}
        return SimulationResult(self.t[:last].copy(), meta=copy.deepcopy(self.meta[i]), **arrays)

    def split(self) -> list[SimulationResult]:
        """Every run as its own :class:`~pinmodel.simulate.SimulationResult`."""
        return [self[i] for i in range(len(self))]

    def table(self) -> Any:
        """The figures as a pandas DataFrame, one row per run: ``run``, ``stop_reason``,
        ``duration`` [s], ``stable``, ``saturation_time`` [s], ``max_error`` (largest over
        the joints) [rad], then ``peak_tau.J``, ``rms_tau.J``, ``max_error.J``,
        ``rms_error.J`` for each joint J."""
        from pinmodel.sweep import _pandas

        pd = _pandas()
        names = self.meta[0]["joint_names"] if self.meta else []
        rows: dict[str, Any] = {
            "run": np.arange(len(self)),
            "stop_reason": [m["stop_reason"] for m in self.meta],
            "duration": [m["duration"] for m in self.meta],
            "stable": self.stable,
            "saturation_time": self.figures["saturation_time"],
            "max_error": self.figures["max_error"].max(axis=1, initial=0.0),
        }
        for key in ("peak_tau", "rms_tau", "max_error", "rms_error"):
            for j, name in enumerate(names):
                rows[f"{key}.{name}"] = self.figures[key][:, j]
        return pd.DataFrame(rows)


_SERIES = ("q", "qd", "qdd", "tau", "tau_cmd", "q_ref", "qd_ref", "qdd_ref")


# -- per-run inputs --------------------------------------------------------------------------
def _per_run(value: Any, R: int | None, name: str) -> list[Any] | None:
    """A list of R entries from one object (repeated) or a sequence; None: not per run."""
    if isinstance(value, list | tuple):
        if R is not None and len(value) != R:
            raise InputError(f"{name} has {len(value)} entries, but the batch has {R} runs")
        return list(value)
    return None


def _runs(R: int | None, given: dict[str, Any]) -> int:
    """The number of runs from ``runs`` and the per-run sequences and arrays."""
    counts: dict[str, int] = {}
    for name, value in given.items():
        if isinstance(value, list | tuple):
            counts[name] = len(value)
        elif isinstance(value, np.ndarray) and value.ndim == 2:
            counts[name] = value.shape[0]
    if R is not None:
        if isinstance(R, bool) or not isinstance(R, int | np.integer) or R < 1:
            raise InputError(f"runs must be a positive integer; got {R!r}")
        counts = {"runs": int(R), **counts}
    if len(set(counts.values())) > 1:
        listed = ", ".join(f"{k} ({v})" for k, v in counts.items())
        raise InputError(f"the per-run inputs disagree on the number of runs: {listed}")
    if not counts:
        raise InputError(
            "give the number of runs (runs=R) or per-run inputs (sequences of R objects, or "
            "(R, n) initial states)"
        )
    value = next(iter(counts.values()))
    if value < 1:
        raise InputError("the batch has no run: the per-run sequences are empty")
    return value


def _batched_state(value: Any) -> Any:
    """An (R, n) initial state as an array (it gives R), anything else as None."""
    if value is None or isinstance(value, str):
        return None
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return None
    return arr if arr.ndim == 2 else None


def _states(value: ArrayLike | None, R: int, n: int, name: str, default: FloatArray) -> FloatArray:
    """An (R, n) float64 initial state from (n,), (R, n) or None (``default`` (R, n))."""
    if value is None:
        return default.copy()
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numbers, shape ({n},) or ({R}, {n})") from None
    if arr.shape == (n,):
        arr = np.broadcast_to(arr, (R, n)).copy()
    if arr.shape != (R, n):
        raise InputError(f"{name} must have shape ({n},) or ({R}, {n}); got {arr.shape}")
    if not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(
            f"{name} must be finite; run {bad[0]}, joint {bad[1]} is {arr[tuple(bad)]}"
        )
    return arr


# -- rigid-body models of many runs ----------------------------------------------------------
def _model_key(robot: Any) -> str:
    """A fingerprint of a robot's rigid-body model: runs with equal keys share one
    ``abaInParallel`` call. Friction is not in it (it is applied per run, outside ABA).

    The structure (joint types, parents, placements, inertias, rotors, gravity) and, for what
    a joint type keeps to itself (an unaligned axis, a prismatic direction), B(q) and RNEA at a
    fixed generic state of the tree."""
    m = robot.model
    d = m.createData()
    v = np.sin(np.arange(1.0, m.nv + 1.0))  # a generic state, the same for every model
    q = pin.integrate(m, pin.neutral(m), 0.7 * v)
    h = hashlib.sha1()
    h.update(np.ascontiguousarray(pin.crba(m, d, q)).tobytes())
    h.update(np.ascontiguousarray(pin.rnea(m, d, q, v, np.cos(v))).tobytes())
    h.update(f"{m.nq} {m.nv} {m.njoints}".encode())
    for j in range(1, m.njoints):
        h.update(m.joints[j].shortname().encode())
        h.update(np.int64(m.parents[j]).tobytes())
        h.update(np.ascontiguousarray(m.jointPlacements[j].homogeneous).tobytes())
        h.update(np.ascontiguousarray(m.inertias[j].toDynamicParameters()).tobytes())
    h.update(np.ascontiguousarray(m.armature).tobytes())
    h.update(np.ascontiguousarray(m.gravity.linear).tobytes())
    return h.hexdigest()


class _Models:
    """R robots (one per run) seen as groups of runs with the same rigid-body model: ABA and
    RNEA of an (R, n) batch, one parallel call per group, and the friction of each run."""

    def __init__(self, robots: list[Any], threads: int) -> None:
        self.robots = robots
        self.threads = threads
        R = len(robots)
        first = robots[0]
        self.n, self.nq = first.n, first.model.nq
        keys: dict[str, list[int]] = {}
        by_object: dict[int, str] = {}
        for i, robot in enumerate(robots):
            key = by_object.get(id(robot))
            if key is None:
                key = by_object[id(robot)] = _model_key(robot)
            keys.setdefault(key, []).append(i)
        self.groups: list[tuple[Any, NDArray[np.intp] | None]] = []
        for idx in keys.values():
            pool = pin.ModelPool(robots[idx[0]].model, threads)
            self.groups.append((pool, None if len(idx) == R else np.array(idx, dtype=np.intp)))
        self.continuous = first._continuous
        # friction per run: tau_f = ((dF_s sgn qd) + F_s) sgn qd + F_v qd, the robot's own law
        # (it reduces to F_v qd + F_s sgn qd, and to F_v qd, in the same floating-point steps)
        F_v = np.array([r.F_v for r in robots])
        F_s = np.array([r.F_s for r in robots])
        dF_s = np.array([r._dF_s for r in robots])
        self.coulomb = bool(F_s.any() or dF_s.any())
        self.viscous = bool(F_v.any())
        self.F_v, self.F_s, self.dF_s = F_v, F_s, dF_s
        self._zeros = np.zeros((R, self.n))

    def config(self, Q: FloatArray) -> FloatArray:
        """Pinocchio's (R, nq) configurations: (cos, sin) for each continuous joint."""
        if not self.continuous:
            return Q
        out = np.empty((Q.shape[0], self.nq))
        iv_prev = iq_prev = 0
        for iq, iv in self.continuous:
            out[:, iq_prev : iq_prev + (iv - iv_prev)] = Q[:, iv_prev:iv]
            out[:, iq] = np.cos(Q[:, iv])
            out[:, iq + 1] = np.sin(Q[:, iv])
            iq_prev, iv_prev = iq + 2, iv + 1
        out[:, iq_prev:] = Q[:, iv_prev:]
        return out

    def friction(self, QD: FloatArray) -> FloatArray | None:
        """tau_f (R, n), or None when no run has friction."""
        if self.coulomb:
            s = np.sign(QD)
            tau_f = self.dF_s * s
            tau_f += self.F_s
            tau_f *= s
            tau_f += self.F_v * QD
            return tau_f
        if self.viscous:
            return self.F_v * QD
        return None

    def _each(self, fn: Any, X: FloatArray, V: FloatArray, U: FloatArray, out: FloatArray) -> None:
        """out = fn over the groups (one parallel call each)."""
        for pool, idx in self.groups:
            if idx is None:
                fn(self.threads, pool, X.T, V.T, U.T, out.T)
            else:
                part = np.empty((idx.shape[0], self.n))
                fn(self.threads, pool, X[idx].T, V[idx].T, U[idx].T, part.T)
                out[idx] = part

    def aba(self, Q: FloatArray, QD: FloatArray, TAU: FloatArray) -> FloatArray:
        """qdd (R, n) = ABA(q, qd, tau - tau_f(qd)) (WORLD convention, as the simulator)."""
        tau_f = self.friction(QD)
        if tau_f is not None:
            TAU = TAU - tau_f
        out = np.empty((Q.shape[0], self.n))
        self._each(pin.abaInParallel, self.config(Q), QD, TAU, out)
        return out

    def rnea(self, Q: FloatArray, QD: FloatArray, QDD: FloatArray) -> FloatArray:
        """tau (R, n) = RNEA(q, qd, qdd) + tau_f(qd) (the robots' ``inverse_dynamics``)."""
        out = self._rnea(Q, QD, QDD)
        tau_f = self.friction(QD)
        if tau_f is not None:
            out += tau_f
        return out

    def _rnea(self, Q: FloatArray, QD: FloatArray, QDD: FloatArray) -> FloatArray:
        out = np.empty((Q.shape[0], self.n))
        for pool, idx in self.groups:
            if idx is None:
                tau = pin.rneaInParallel(self.threads, pool, self.config(Q).T, QD.T, QDD.T)
                out[:] = _rows(tau, Q.shape[0], self.n)
            else:
                tau = pin.rneaInParallel(
                    self.threads, pool, self.config(Q[idx]).T, QD[idx].T, QDD[idx].T
                )
                out[idx] = _rows(tau, idx.shape[0], self.n)
        return out

    def g(self, Q: FloatArray) -> FloatArray:
        """Gravity torques g(q) (R, n) [N m or N]."""
        return self._rnea(Q, self._zeros, self._zeros)


# -- vectorised controllers ------------------------------------------------------------------
class _PerRun:
    """Any controller (or feed-forward) called run by run on its own copy."""

    def __init__(self, parts: list[Any], n: int, what: str = "controller") -> None:
        self.what = what
        seen: set[int] = set()
        self.parts = []
        for part in parts:
            if part is not None and id(part) in seen:
                part = copy.deepcopy(part)  # a shared object: each run keeps its own state
            seen.add(id(part))
            self.parts.append(part)
        self.zero = np.zeros(n)

    def __call__(self, t: float, *columns: FloatArray) -> FloatArray:
        out = np.empty_like(columns[0])
        for i, part in enumerate(self.parts):
            value = self.zero if part is None else part(t, *(c[i] for c in columns))
            try:
                out[i] = value
            except (TypeError, ValueError):
                raise InputError(
                    f"the {self.what} of run {i} returned shape {np.shape(value)} at t = {t:g} "
                    f"s; expected {self.zero.shape[0]} torques, shape {self.zero.shape}"
                ) from None
        return out


def _stack(parts: list[Any], attr: str, n: int, fill: float) -> FloatArray:
    """(R, n) of each part's per-joint attribute (``fill`` where it is None)."""
    rows = []
    for part in parts:
        value = getattr(part, attr)
        rows.append(np.full(n, fill) if value is None else np.broadcast_to(value, (n,)))
    return np.array(rows, dtype=np.float64)


def _feedforward(ffs: list[Any], R: int, n: int, threads: int, shared_ref: bool) -> Any:
    """A vectorised feed-forward ff(t, Q, QD, Q_d, QD_d, QDD_d) -> (R, n), or None."""
    if all(ff is None for ff in ffs):
        return None
    if all(isinstance(ff, _control.TabulatedFeedforward) for ff in ffs):
        first = ffs[0]
        if all(ff is first for ff in ffs):
            return lambda t, *cols: first(t, *(c[0] for c in cols))
        if all(np.array_equal(ff.t, first.t) for ff in ffs):
            return _TabulatedBatch(first.t, np.stack([ff.tau for ff in ffs], axis=1))
    kinds = {type(ff) for ff in ffs}
    if (
        kinds <= {_control.GravityFeedforward, _control.InverseDynamicsFeedforward}
        and len(kinds) == 1
    ):
        models = _Models([ff.robot for ff in ffs], threads)
        if kinds == {_control.GravityFeedforward}:
            desired = {ff.desired for ff in ffs}
            if len(desired) == 1:
                use_desired = desired.pop()
                return lambda t, Q, QD, Q_d, QD_d, QDD_d: models.g(Q_d if use_desired else Q)
        else:
            return lambda t, Q, QD, Q_d, QD_d, QDD_d: models.rnea(Q_d, QD_d, QDD_d)
    return _PerRun(ffs, n, "feed-forward")


class _TabulatedBatch:
    """R tabulated feed-forwards on one time grid: tau (T, R, n), interpolated at once."""

    def __init__(self, t: FloatArray, tau: FloatArray) -> None:
        self.t, self.tau, self._t_list = t, tau, t.tolist()

    def __call__(self, t: float, *_: FloatArray) -> FloatArray:
        import bisect

        times = self._t_list
        if t <= times[0]:
            return self.tau[0].copy()
        if t >= times[-1]:
            return self.tau[-1].copy()
        k = bisect.bisect_right(times, t) - 1
        w = (t - times[k]) / (times[k + 1] - times[k])
        x0 = self.tau[k]
        return np.asarray(x0 + w * (self.tau[k + 1] - x0), dtype=np.float64)


class _PIDBatch:
    """R :class:`~pinmodel.control.PID` laws at once (the same arithmetic, row by row)."""

    def __init__(self, pids: list[Any], n: int, control_dt: float, threads: int, shared_ref: bool):
        R = len(pids)
        self.Kp = _stack(pids, "Kp", n, 0.0)
        self.Ki = _stack(pids, "Ki", n, 0.0)
        self.Kd = _stack(pids, "Kd", n, 0.0)
        self.Kb = _stack(pids, "Kb", n, 0.0)
        self.tau_max = _stack(pids, "tau_max", n, math.inf)
        self.neg_tau_max = -self.tau_max
        self.saturates = bool(np.isfinite(self.tau_max).any())
        self.integral = bool(self.Ki.any())
        modes = [p.anti_windup for p in pids]
        self.clamp = np.array([m == "clamp" for m in modes])[:, None]
        self.back = np.array([m == "back_calculation" for m in modes], dtype=np.float64)[:, None]
        self.any_clamp, self.any_back = bool(self.clamp.any()), bool(self.back.any())
        self.h = control_dt
        self.u_I = np.zeros((R, n))
        self.rate = np.zeros((R, n))
        self.feedforward = _feedforward([p.feedforward for p in pids], R, n, threads, shared_ref)

    def __call__(
        self, t: float, Q: FloatArray, QD: FloatArray, Q_d: FloatArray, QD_d: FloatArray,
        QDD_d: FloatArray,
    ) -> FloatArray:  # fmt: skip
        e = Q_d - Q
        u = self.Kp * e
        u += self.Kd * (QD_d - QD)
        if self.integral:
            self.u_I += self.h * self.rate
            u += self.u_I
        if self.feedforward is not None:
            u += self.feedforward(t, Q, QD, Q_d, QD_d, QDD_d)
        if not self.saturates:
            if self.integral:
                np.multiply(self.Ki, e, out=self.rate)
            return u
        tau = np.minimum(u, self.tau_max)
        np.maximum(tau, self.neg_tau_max, out=tau)
        if self.integral:
            rate = self.rate
            np.multiply(self.Ki, e, out=rate)
            saturated = tau != u
            if saturated.any():
                if self.any_clamp:
                    np.copyto(rate, 0.0, where=saturated & (u * e > 0.0) & self.clamp)
                if self.any_back:
                    rate -= ((u - tau) * self.Kb) * self.back
        return tau


class _PDGravityBatch:
    """R :class:`~pinmodel.control.PDGravity` laws: g(q) + K_P e + K_D ė."""

    def __init__(self, ctrls: list[Any], n: int, threads: int) -> None:
        self.Kp = _stack(ctrls, "Kp", n, 0.0)
        self.Kd = _stack(ctrls, "Kd", n, 0.0)
        self.models = _Models([c.robot for c in ctrls], threads)

    def __call__(self, t: float, Q: FloatArray, QD: FloatArray, Q_d: FloatArray,
                 QD_d: FloatArray, QDD_d: FloatArray) -> FloatArray:  # fmt: skip
        tau = self.models.g(Q)
        tau += self.Kp * (Q_d - Q)
        tau += self.Kd * (QD_d - QD)
        return tau


class _ComputedTorqueBatch:
    """R :class:`~pinmodel.control.ComputedTorque` laws: RNEA(q, qd, qdd_d + K_D ė + K_P e)."""

    def __init__(self, ctrls: list[Any], n: int, threads: int) -> None:
        self.Kp = _stack(ctrls, "Kp", n, 0.0)
        self.Kd = _stack(ctrls, "Kd", n, 0.0)
        self.models = _Models([c.robot for c in ctrls], threads)
        m = self.models  # the sampled law's friction mean over the period, as ComputedTorque
        self.law = (m.F_v, m.F_s, m.dF_s) if m.viscous or m.coulomb else None
        self.dt = ctrls[0].dt

    def __call__(self, t: float, Q: FloatArray, QD: FloatArray, Q_d: FloatArray,
                 QD_d: FloatArray, QDD_d: FloatArray) -> FloatArray:  # fmt: skip
        y = self.Kp * (Q_d - Q)
        y += self.Kd * (QD_d - QD)
        y += QDD_d
        tau = self.models.rnea(Q, QD, y)
        if self.law is not None and self.dt is not None:
            tau += _control._friction_hold_correction(self.law, QD, y, self.dt)
        return tau


def _controllers(
    ctrls: list[Any], n: int, control_dt: float, threads: int, shared_ref: bool
) -> Any:
    """The vectorised form of R controllers (reset with the control period), or None."""
    if all(c is None for c in ctrls):
        return None
    seen: set[int] = set()
    for i, c in enumerate(ctrls):
        if c is None or id(c) in seen:
            continue
        seen.add(id(c))
        check_controller(c, n, f"controller of run {i}")
        c.reset(control_dt)
    kinds = {type(c) for c in ctrls}
    if kinds == {_control.PID}:
        return _PIDBatch(ctrls, n, control_dt, threads, shared_ref)
    if kinds == {_control.PDGravity}:
        return _PDGravityBatch(ctrls, n, threads)
    if kinds == {_control.ComputedTorque}:
        return _ComputedTorqueBatch(ctrls, n, threads)
    runner = _PerRun(ctrls, n)
    for part in runner.parts:
        if part is not None:
            part.reset(control_dt)
    return runner


# -- vectorised sensors and actuator ---------------------------------------------------------
class _Encoders:
    """R encoders (None: exact positions): q_m = round((q + w) / Δq) Δq per run."""

    def __init__(self, encoders: list[Any], n: int) -> None:
        R = len(encoders)
        self.has = np.array([e is not None for e in encoders])
        self.all = bool(self.has.all())
        self.counts_per_rad = np.ones((R, n))
        self.resolution = np.ones((R, n))
        std = np.zeros((R, n))
        for i, enc in enumerate(encoders):
            if enc is not None:
                if np.ndim(enc._resolution) and np.shape(enc._resolution) != (n,):
                    raise InputError(
                        f"encoder of run {i} is for {np.shape(enc._resolution)[0]} joints, not {n}"
                    )
                self.resolution[i] = enc._resolution
                self.counts_per_rad[i] = enc._counts_per_rad
                std[i] = enc._std
        # the noise of run i comes from its encoder's own generator, drawn in blocks of
        # control samples: the same numbers, in the same order, as its sequential calls
        self.noisy = [(i, enc) for i, enc in enumerate(encoders) if enc is not None and enc._noisy]
        shared: dict[int, list[int]] = {}
        for i, enc in self.noisy:
            shared.setdefault(id(enc), []).append(i)
        self.shared_rng = any(len(v) > 1 for v in shared.values())
        self.noise = np.zeros((_BLOCK, R, n))
        self.k = _BLOCK
        self.n = n

    def _refill(self) -> None:
        self.noise[:] = 0.0
        if self.shared_rng:  # one generator for several runs: draw for them all per sample
            groups: dict[int, tuple[Any, list[int]]] = {}
            for i, enc in self.noisy:
                groups.setdefault(id(enc), (enc, []))[1].append(i)
            for enc, idx in groups.values():
                draws = enc._rng.normal(0.0, 1.0, (_BLOCK, len(idx), self.n))
                self.noise[:, idx] = draws * np.broadcast_to(enc._std, (self.n,))
        else:
            for i, enc in self.noisy:
                self.noise[:, i] = enc._rng.normal(0.0, enc._std, (_BLOCK, self.n))
        self.k = 0

    def measure(self, Q: FloatArray) -> FloatArray:
        Q_w = Q
        if self.noisy:
            if self.k == _BLOCK:
                self._refill()
            Q_w = Q + self.noise[self.k]
            self.k += 1
        out = np.rint(Q_w * self.counts_per_rad)
        out *= self.resolution
        return out if self.all else np.where(self.has[:, None], out, Q)


class _Velocity:
    """The velocity each run's controller sees: its estimator's (backward difference at the
    control period, low-pass filtered), the backward difference of the measured positions (an
    encoder without estimator), or the exact velocity (neither)."""

    EXACT, DIFFERENCE, ESTIMATOR = 0, 1, 2

    def __init__(self, estimators: list[Any], has_encoder: NDArray[np.bool_], control_dt: float,
                 n: int) -> None:  # fmt: skip
        R = len(estimators)
        mode = np.where(has_encoder, self.DIFFERENCE, self.EXACT)
        a = np.zeros((R, 1))
        for i, est in enumerate(estimators):
            if est is not None:
                est.reset(control_dt)
                mode[i] = self.ESTIMATOR
                a[i] = est._a
        self.mode = mode
        self.uniform = int(mode[0]) if (mode == mode[0]).all() else None
        self.a, self.one_minus_a = a, 1.0 - a
        self.filtered = bool(a.any())
        self.inv_dt = 1.0 / control_dt
        self.dt = control_dt
        self.q_prev: FloatArray | None = None
        self.qd_f = np.zeros((R, n))
        self.est_rows = (mode == self.ESTIMATOR)[:, None]
        self.diff_rows = (mode == self.DIFFERENCE)[:, None]

    def __call__(self, Q_m: FloatArray, QD: FloatArray) -> FloatArray:
        if self.uniform == self.EXACT:
            return QD
        q_prev, self.q_prev = self.q_prev, Q_m.copy()
        if q_prev is None:
            zeros = np.zeros_like(Q_m)
            return (
                zeros
                if self.uniform is not None
                else np.where(self.est_rows | self.diff_rows, zeros, QD)
            )
        diff = Q_m - q_prev
        v_est = None
        if self.uniform != self.DIFFERENCE:
            v_est = diff * self.inv_dt
            if self.filtered:
                qd = self.qd_f
                qd *= self.a
                v_est *= self.one_minus_a
                qd += v_est
                v_est = qd.copy()
        if self.uniform == self.ESTIMATOR:
            return v_est  # type: ignore[return-value]
        v_diff = diff / self.dt
        if self.uniform == self.DIFFERENCE:
            return v_diff
        out = np.where(self.diff_rows, v_diff, QD)
        if v_est is not None:
            np.copyto(out, v_est, where=self.est_rows)
        return out


class _Actuators:
    """R actuators (None: ideal): saturation, then the b-bit DAC, per run."""

    def __init__(self, actuators: list[Any], n: int) -> None:
        R = len(actuators)
        for i, act in enumerate(actuators):
            check_actuator(act, n, f"actuator of run {i}")
        self.hi = np.full((R, n), math.inf)
        self.lsb = np.ones((R, n))
        self.code_min = np.full((R, n), -math.inf)
        self.code_max = np.full((R, n), math.inf)
        dac = np.zeros(R, dtype=bool)
        for i, act in enumerate(actuators):
            if act is None:
                continue
            if act.tau_max is not None:
                self.hi[i] = act._hi
            if act._lsb is not None:
                dac[i] = True
                self.lsb[i] = act._lsb
                self.code_min[i], self.code_max[i] = act._code_min, act._code_max
        self.lo = -self.hi
        self.dac, self.any_dac, self.all_dac = dac[:, None], bool(dac.any()), bool(dac.all())
        self.saturates = bool(np.isfinite(self.hi).any())

    def apply(self, tau: FloatArray) -> FloatArray:
        if self.saturates:
            out = np.minimum(tau, self.hi)
            np.maximum(out, self.lo, out=out)
        else:
            out = np.array(tau, dtype=np.float64)
        if self.any_dac:
            coded = out / self.lsb
            np.rint(coded, out=coded)
            np.minimum(coded, self.code_max, out=coded)
            np.maximum(coded, self.code_min, out=coded)
            coded *= self.lsb
            out = coded if self.all_dac else np.where(self.dac, coded, out)
        return out


class _References:
    """The references of R runs at step k: one shared trajectory (its scalar call, once per
    step), per-run trajectories (their vectorised ``sample`` over blocks of steps), or none
    (hold each run's q0)."""

    def __init__(self, trajectories: list[Any] | None, shared: Any, Q0: FloatArray, dt: float,
                 steps: int) -> None:  # fmt: skip
        R, n = Q0.shape
        self.shared, self.trajectories, self.dt, self.steps = shared, trajectories, dt, steps
        self.hold = (Q0.copy(), np.zeros((R, n)), np.zeros((R, n)))
        self.R, self.n = R, n
        if trajectories is not None:
            self.block = np.empty((3, _BLOCK, R, n))
            self.start = -_BLOCK

    def __call__(self, k: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        if self.shared is not None:
            q, qd, qdd = self.shared(k * self.dt)
            return (np.broadcast_to(q, (self.R, self.n)), np.broadcast_to(qd, (self.R, self.n)),
                    np.broadcast_to(qdd, (self.R, self.n)))  # fmt: skip
        if self.trajectories is None:
            return self.hold
        if k >= self.start + _BLOCK:
            self.start = k
            ks = np.arange(k, min(k + _BLOCK, self.steps + 1))
            t = ks * self.dt
            for i, traj in enumerate(self.trajectories):
                sample = getattr(traj, "sample", None)
                if sample is not None:
                    rows = sample(t)
                else:
                    got = [traj(float(tk)) for tk in t]
                    rows = tuple(np.array([g[j] for g in got]) for j in range(3))
                for j in range(3):
                    self.block[j, : ks.shape[0], i] = rows[j]
        j = k - self.start
        return self.block[0, j], self.block[1, j], self.block[2, j]


# -- the simulator ---------------------------------------------------------------------------
def _threads(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InputError(f"threads must be a positive integer; got {value!r}")
    return int(value)


def simulate_batch(
    plant: Any,
    *,
    duration: float,
    dt: float = 1e-3,
    runs: int | None = None,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    trajectory: Any = None,
    controller: Any = None,
    control_dt: float | None = None,
    integrator: str = "rk4",
    encoder: Any = None,
    velocity_estimator: Any = None,
    actuator: Any = None,
    limits: str = "report",
    record: bool = True,
    threads: int = 1,
    progress: bool | None = None,
    max_bytes: int = MAX_RESULT_BYTES,
    check_step: bool = True,
) -> BatchResult:
    """Simulate R runs of a serial robot in lockstep (see the module docstring).

    Args:
        plant: The simulated robot, one :class:`~pinmodel.robot.Robot` for every run or a
            sequence of R (same joints; e.g. different payloads).
        duration, dt, control_dt, limits, progress, check_step: As for
            :func:`~pinmodel.simulate.simulate`, common to every run.
        runs: The number of runs R, when no per-run input gives it.
        q0, qd0: Initial states, (n,) or (R, n); default the trajectory's start (or zeros), 0.
        trajectory, controller, encoder, velocity_estimator, actuator: One object for every run
            (each run with its own state), or a sequence of R.
        integrator: "rk4" or "euler" (the adaptive integrator's own steps differ per run:
            use :func:`~pinmodel.simulate.simulate` for it).
        record: Keep every run's time series (False: the figures only, in constant memory).
        threads: Threads of Pinocchio's parallel ABA and RNEA.
        max_bytes: Refuse a batch whose recorded series would exceed this [bytes].

    Returns:
        A :class:`BatchResult`: ``result[i]`` is run i as a ``SimulationResult``.

    Raises:
        InputError: bad options (named), per-run inputs of different lengths, a closed chain.
    """
    from pinmodel.robot import Robot

    if integrator not in BATCH_INTEGRATORS:
        raise InputError(
            f"integrator must be one of {', '.join(BATCH_INTEGRATORS)} for a batch; got "
            f"{integrator!r}" + (" (its step sizes differ per run: use simulate() run by run)"
                                 if integrator == "adaptive" else "")
        )  # fmt: skip
    control_dt, every, _, steps = _schedule(limits, duration, dt, control_dt, refuse_bool=True)
    record = flag(record, "record")
    threads = _threads(threads)
    given = {
        "plant": plant, "trajectory": trajectory, "controller": controller, "encoder": encoder,
        "velocity_estimator": velocity_estimator, "actuator": actuator,
        "q0": _batched_state(q0), "qd0": _batched_state(qd0),
    }  # fmt: skip
    R = _runs(runs, given)
    plants = _per_run(plant, R, "plant") or [plant] * R
    for i, p in enumerate(plants):
        if getattr(p, "closed_chain", False) or getattr(p, "is_plant", False):
            raise InputError(
                f"plant of run {i} is a closed chain: a batch steps serial robots only "
                "(Pinocchio's parallel ABA has no loop constraints); simulate a Delta run by "
                "run with simulate(), or through pinmodel.sweep, which does so"
            )
        if not isinstance(p, Robot):
            raise InputError(f"plant of run {i} must be a pinmodel Robot; got {type(p).__name__}")
        if p.kinematic_only:
            raise ModelError(f"{p.name}: the model has no mass; nothing to simulate")
    first = plants[0]
    n = first.n
    for i, p in enumerate(plants):
        if p.joint_names != first.joint_names:
            raise InputError(
                f"plant of run {i} ({p.name}) has joints {list(p.joint_names)}, run 0 "
                f"({first.name}) has {list(first.joint_names)}: a batch steps one robot's joints"
            )
    trajectories = _per_run(trajectory, R, "trajectory")
    shared_traj = None if trajectories is not None else trajectory
    if trajectories is not None and all(tr is trajectories[0] for tr in trajectories):
        shared_traj, trajectories = trajectories[0], None
    if trajectories is not None and any(tr is None for tr in trajectories):
        raise InputError("trajectory: give one per run, or None for every run (hold q0)")
    if trajectories is not None:
        start = np.array(
            [
                check_trajectory(tr, n, f"trajectory of run {i}", first.name)
                for i, tr in enumerate(trajectories)
            ]
        )
    elif shared_traj is not None:
        start = np.broadcast_to(check_trajectory(shared_traj, n, "trajectory", first.name), (R, n))
    else:
        start = np.zeros((R, n))
    Q = _states(q0, R, n, "q0", start)
    QD = _states(qd0, R, n, "qd0", np.zeros((R, n)))
    if flag(check_step, "check_step"):
        checked: set[int] = set()
        for i, p in enumerate(plants):
            if id(p) not in checked:
                checked.add(id(p))
                _control.check_plant_step(p, Q[i], dt, integrator)
    N = steps + 1
    if record:
        stored = float(N) * R * (8 * n) * 8.0
        if stored > max_bytes:
            raise InputError(
                f"{R} runs of {N} samples would take {_bytes(stored)} (more than "
                f"{_bytes(float(max_bytes))}): record=False keeps the figures only, or lower "
                "the runs, the duration or raise dt"
            )

    ctrl_list = _per_run(controller, R, "controller") or [controller] * R
    enc_list = _per_run(encoder, R, "encoder") or [encoder] * R
    est_list = _per_run(velocity_estimator, R, "velocity_estimator") or [velocity_estimator] * R
    act_list = _per_run(actuator, R, "actuator") or [actuator] * R
    ctrl = _controllers(ctrl_list, n, control_dt, threads, shared_traj is not None)
    encoders = _Encoders(enc_list, n)
    any_encoder = bool(encoders.has.any())
    velocity = _Velocity(est_list, encoders.has, control_dt, n)
    actuators = _Actuators(act_list, n)
    refs = _References(trajectories, shared_traj, Q, dt, steps)
    models = _Models(plants, threads)
    # the torque bound each run saturates at (for its saturation time): the actuator's, else
    # the PID's own output limit
    tau_limit = actuators.hi.copy()
    for i, c in enumerate(ctrl_list):
        if isinstance(c, _control.PID) and c.tau_max is not None:
            tau_limit[i] = np.minimum(tau_limit[i], c.tau_max)
    limited = bool(np.isfinite(tau_limit).any())

    lower = np.array([p.lower for p in plants])
    upper = np.array([p.upper for p in plants])
    bounded = np.ones((R, n), dtype=bool)
    bounded[:, list(first.continuous_joints)] = False
    with np.errstate(invalid="ignore"):
        mid, half = (upper + lower) / 2.0, (upper - lower) / 2.0

    series: dict[str, FloatArray] = (
        {name: np.empty((N, R, n)) for name in _SERIES} if record else {}
    )
    peak_tau = np.zeros((R, n))
    sum_tau2 = np.zeros((R, n))
    max_err = np.zeros((R, n))
    sum_err2 = np.zeros((R, n))
    saturated_samples = np.zeros(R, dtype=np.int64)
    length = np.full(R, N, dtype=np.int64)
    live = np.ones(R, dtype=bool)
    all_live = True
    frozen_q = frozen_qd = None
    events: list[list[dict[str, Any]]] = [[] for _ in range(R)]
    seen = np.zeros((R, n), dtype=bool)
    stopped: list[str | None] = [None] * R
    reasons: list[str | None] = [None] * R
    TAU = np.zeros((R, n))
    TAU_CMD = TAU
    bar = _progress(steps, progress)
    f = models.aba
    rk4 = integrator == "rk4"
    clamp = limits == "clamp"
    lo_clip = np.where(bounded, lower, -np.inf)
    hi_clip = np.where(bounded, upper, np.inf)
    err = np.errstate(invalid="ignore", over="ignore")
    err.__enter__()
    try:
        for k in range(N):
            t = k * dt
            ref = refs(k)
            if k % every == 0:
                if ctrl is not None:
                    Q_m = encoders.measure(Q) if any_encoder else Q
                    QD_m = velocity(Q_m, QD)
                    TAU_CMD = np.asarray(ctrl(t, Q_m, QD_m, ref[0], ref[1], ref[2]))
                TAU = actuators.apply(TAU_CMD)
            if record:
                series["q"][k], series["qd"][k] = Q, QD
                series["tau"][k], series["tau_cmd"][k] = TAU, TAU_CMD
                series["q_ref"][k], series["qd_ref"][k], series["qdd_ref"][k] = ref
            # the figures of the sample (runs that stopped keep theirs)
            E = ref[0] - Q
            absT = np.abs(TAU)
            absE = np.abs(E)
            sq_T = TAU * TAU
            sq_E = E * E
            sat = (np.abs(TAU_CMD) >= tau_limit).any(axis=1) if limited else None
            if not all_live:
                absT[~live] = 0.0
                absE[~live] = 0.0
                sq_T[~live] = 0.0
                sq_E[~live] = 0.0
                if sat is not None:
                    sat &= live
            np.maximum(peak_tau, absT, out=peak_tau)
            np.maximum(max_err, absE, out=max_err)
            sum_tau2 += sq_T
            sum_err2 += sq_E
            if sat is not None:
                saturated_samples += sat
            if k == N - 1:
                if record:
                    series["qdd"][k] = f(Q, QD, TAU)
                break
            if rk4:
                a1 = f(Q, QD, TAU)
                half_h = 0.5 * dt
                v2 = QD + half_h * a1
                a2 = f(Q + half_h * QD, v2, TAU)
                v3 = QD + half_h * a2
                a3 = f(Q + half_h * v2, v3, TAU)
                v4 = QD + dt * a3
                a4 = f(Q + dt * v3, v4, TAU)
                sixth = dt / 6.0
                Q_new = Q + sixth * (QD + 2.0 * (v2 + v3) + v4)
                QD_new = QD + sixth * (a1 + 2.0 * (a2 + a3) + a4)
            else:
                a1 = f(Q, QD, TAU)
                QD_new = QD + dt * a1
                Q_new = Q + dt * QD_new
            if record:
                series["qdd"][k] = a1
            t_next = t + dt
            # runs that stopped are held at their last state (their samples are over)
            if not all_live:
                np.copyto(Q_new, frozen_q, where=~live[:, None])  # type: ignore[arg-type]
                np.copyto(QD_new, frozen_qd, where=~live[:, None])  # type: ignore[arg-type]
            newly: list[int] = []
            if not math.isfinite(_ss(Q_new) + _ss(QD_new)):
                bad = ~(np.isfinite(Q_new).all(axis=1) & np.isfinite(QD_new).all(axis=1)) & live
                for i in map(int, np.flatnonzero(bad)):
                    stopped[i] = f"the state became non-finite at t = {t_next:.6g} s"
                    reasons[i] = "non-finite"
                    newly.append(int(i))
            if _nanmax(np.abs(Q_new - mid) - half) > 0.0:
                outside = bounded & ((Q_new < lower) | (Q_new > upper)) & live[:, None]
                for i, j in np.argwhere(outside & ~seen):
                    if reasons[i] is None:
                        events[i].append(
                            {"t": t_next, "joint": first.joint_names[j], "q": float(Q_new[i, j])}
                        )
                seen |= outside
                if limits == "stop":
                    for i in map(int, np.flatnonzero(outside.any(axis=1))):
                        if reasons[i] is None:
                            j = int(np.flatnonzero(outside[i])[0])
                            stopped[i] = (
                                f"joint {first.joint_names[j]} left its limits at "
                                f"t = {t_next:.6g} s"
                            )
                            reasons[i] = "limits"
                            newly.append(int(i))
                elif clamp:
                    Q_clip = np.clip(Q_new, lo_clip, hi_clip)
                    QD_new = np.where(outside, 0.0, QD_new)
                    Q_new = np.where(live[:, None], Q_clip, Q_new)
            if newly:
                idx = np.array(newly)
                length[idx] = k + 1
                live[idx] = False
                all_live = False
                if frozen_q is None:
                    frozen_q, frozen_qd = Q.copy(), QD.copy()
                frozen_q[idx], frozen_qd[idx] = Q[idx], QD[idx]  # type: ignore[index]
                np.copyto(Q_new, frozen_q, where=~live[:, None])
                np.copyto(QD_new, frozen_qd, where=~live[:, None])  # type: ignore[arg-type]
                if not live.any():
                    break
            Q, QD = Q_new, QD_new
            if bar is not None and k % 500 == 0:
                bar.update(500)
    finally:
        err.__exit__(None, None, None)
        if bar is not None:
            bar.close()
    T = np.arange(N, dtype=np.float64) * dt
    count = length.astype(np.float64)[:, None]
    figures = {
        "peak_tau": peak_tau,
        "rms_tau": np.sqrt(sum_tau2 / count),
        "max_error": max_err,
        "rms_error": np.sqrt(sum_err2 / count),
        "saturation_time": saturated_samples * dt,
    }

    def described(part: Any) -> str | None:
        return None if part is None else repr(part)

    metas = []
    for i in range(R):
        metas.append({
            "robot": plants[i].name, "n": n, "dt": dt, "control_dt": control_dt,
            "integrator": integrator, "duration": float(T[length[i] - 1]),
            "controller": described(ctrl_list[i]), "encoder": described(enc_list[i]),
            "actuator": described(act_list[i]), "limits": limits, "limit_events": events[i],
            "stopped": stopped[i], "stop_reason": reasons[i],
            "joint_names": list(first.joint_names), "batch": {"run": i, "runs": R},
        })  # fmt: skip
    last = int(length.max())
    if record and last < N:
        series = {k: v[:last] for k, v in series.items()}
    return BatchResult(T[:last], series, length, metas, figures)
