"""Simulation of the direct dynamics under a sampled controller (book chapters 7 and 8).

The mechanical model is integrated with a fixed step ``dt`` (semi-implicit Euler or RK4) or
adaptively (SciPy's ``solve_ivp``) between control samples. The controller runs at its own
period ``control_dt`` (a multiple of ``dt``): at each control sample the sensors measure the
state (encoder quantisation and noise, a velocity estimate), the controller computes a torque,
the actuator saturates and quantises it, and the torque is held constant (zero-order hold)
until the next sample.

Contracts of the parts (see :mod:`pinmodel.trajectory` and :mod:`pinmodel.control`):

* trajectory: ``traj(t) -> (q_d, qd_d, qdd_d)``, each (n,), and ``traj.duration``;
* controller: ``controller.reset(dt)``, then ``controller(t, q, qd, q_d, qd_d, qdd_d) -> tau``;
* encoder: ``encoder.measure(q) -> q_m``; velocity estimator: ``estimator.reset(dt)``,
  ``estimator(q_m) -> qd_m``;
* actuator: ``actuator.apply(tau) -> tau_applied``.

Joint limits: ``limits="report"`` records the first violation of each joint, ``"clamp"`` holds
a joint at its limit (position clamped, velocity zeroed) and records it, ``"stop"`` ends the run
at the first violation (the result is truncated there and says so). A run that stops early
says why in ``meta["stopped"]`` (a sentence) and ``meta["stop_reason"]`` ("non-finite" or
"limits"; None for a complete run).
"""

from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import bottleneck
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pinmodel._files import atomic_output
from pinmodel._inputs import as_array, flag
from pinmodel.errors import InputError, ModelError, PinmodelError

__all__ = [
    "INTEGRATORS",
    "LIMIT_MODES",
    "SimulationResult",
    "load_result",
    "run_figures",
    "simulate",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
INTEGRATORS = ("rk4", "euler", "adaptive")
LIMIT_MODES = ("report", "clamp", "stop")
FORMAT_VERSION = 1
_isfinite = math.isfinite
_ss = bottleneck.ss
_nanmax = bottleneck.nanmax
_aba = pin.aba
# the WORLD convention of ABA, as Pinocchio's abaInParallel: a run of pinmodel.batch then
# equals its sequential run to the last bit of the dynamics (LOCAL differs by ~1e-14)
_WORLD = pin.Convention.WORLD
_ARRAYS = ("t", "q", "qd", "qdd", "tau", "tau_cmd", "q_ref", "qd_ref", "qdd_ref")
MAX_RESULT_BYTES = 2 * 1024**3
"""Largest result :func:`simulate` stores by default [bytes] (2 GiB): a run beyond it is refused
before anything is allocated (``max_bytes=`` moves the bound)."""


@dataclass
class SimulationResult:
    """A simulation run, sampled every integration step.

    Attributes:
        t: Time, shape (N,) [s].
        q, qd, qdd: Joint positions, velocities, accelerations of the simulated robot, (N, n).
        tau: Torques applied to the robot (after the actuator), (N, n) [N m or N].
        tau_cmd: Torques commanded by the controller (before the actuator), (N, n).
        q_ref, qd_ref, qdd_ref: The reference trajectory, (N, n) (zeros without one).
        meta: Run description: robot, steps, integrator, controller, sensors, limit events.
        x, xd: For a closed-chain plant (the Delta), the integrated coordinates of its tree
            and their rates, (N, nx); None for a serial robot (x = q).
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    tau: FloatArray
    tau_cmd: FloatArray
    q_ref: FloatArray
    qd_ref: FloatArray
    qdd_ref: FloatArray
    meta: dict[str, Any] = field(default_factory=dict)
    x: FloatArray | None = None
    xd: FloatArray | None = None

    @property
    def error(self) -> FloatArray:
        """Tracking error e = q_ref - q, shape (N, n) [rad or m]."""
        return self.q_ref - self.q

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    def save(self, path: str | Path, *, force: bool = False) -> Path:
        """Write the run as NPZ: one array per attribute, ``meta`` as JSON text, atomically
        (temporary file, then rename). Format: ``format_version`` = 1, arrays ``t, q, qd, qdd,
        tau, tau_cmd, q_ref, qd_ref, qdd_ref`` with the shapes above, and ``x, xd`` for a
        closed-chain plant.

        Raises:
            FileExistsPinmodelError: the file exists and ``force`` is false.
        """
        path = Path(path)
        if path.suffix != ".npz":
            raise InputError(f"{path}: a simulation result is saved as .npz")
        with atomic_output(path, force=force) as tmp:
            arrays = {name: getattr(self, name) for name in _ARRAYS}
            if self.x is not None and self.xd is not None:
                arrays["x"], arrays["xd"] = self.x, self.xd
            np.savez(
                tmp,
                format_version=np.array(FORMAT_VERSION),
                meta=np.array(json.dumps(self.meta, default=str)),
                **arrays,
            )
        return path

    def plot(self, path: str | Path | None = None, *, title: str | None = None) -> Any:
        """Joint torques and tracking errors per joint, as in the course notes.

        Returns the matplotlib figure; with ``path``, also saves it (PNG, PDF, SVG ...).
        """
        import matplotlib

        if path is not None and not _interactive():
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        n = self.n
        fig, axes = plt.subplots(n, 2, figsize=(11, 1.8 * n + 1), sharex=True, squeeze=False)
        for j in range(n):
            ax_tau, ax_err = axes[j]
            ax_tau.plot(self.t, self.tau[:, j], lw=1.0, label="applied")
            if not np.array_equal(self.tau_cmd[:, j], self.tau[:, j]):
                ax_tau.plot(self.t, self.tau_cmd[:, j], lw=0.8, ls="--", label="commanded")
            ax_tau.set_ylabel(f"tau{j + 1} [N m]")
            ax_err.plot(self.t, self.error[:, j], lw=1.0, color="C3")
            ax_err.set_ylabel(f"e{j + 1} [rad]")
            ax_tau.grid(alpha=0.3)
            ax_err.grid(alpha=0.3)
        axes[0, 0].set_title("joint torques")
        axes[0, 1].set_title("tracking errors q_ref - q")
        if n and not np.array_equal(self.tau_cmd, self.tau):
            axes[0, 0].legend(fontsize=7)
        axes[-1, 0].set_xlabel("t [s]")
        axes[-1, 1].set_xlabel("t [s]")
        fig.suptitle(title or str(self.meta.get("title", self.meta.get("robot", "simulation"))))
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=110)
        return fig


def run_figures(result: SimulationResult, tau_max: ArrayLike | None = None) -> dict[str, Any]:
    """The figures a user sizes with, from a run's time series (each sample counts once):

    * ``peak_tau``, ``rms_tau``: max |tau| and sqrt(mean tau^2) of the applied torque, (n,);
    * ``max_error``, ``rms_error``: the same of the tracking error q_ref - q, (n,) [rad or m];
    * ``saturation_time``: dt times the samples at which some joint's command reached
      ``tau_max`` (|tau_cmd| >= tau_max; 0 without a bound) [s].

    :func:`pinmodel.batch.simulate_batch` accumulates the same figures while it runs.
    """
    tau, error = result.tau, result.error
    count = max(tau.shape[0], 1)
    saturated = 0
    if tau_max is not None:
        bound = np.broadcast_to(np.asarray(tau_max, dtype=np.float64), (result.n,))
        saturated = int((np.abs(result.tau_cmd) >= bound).any(axis=1).sum())
    dt = float(result.meta.get("dt", result.t[1] - result.t[0] if result.t.shape[0] > 1 else 0))
    return {
        "peak_tau": np.abs(tau).max(axis=0, initial=0.0),
        "rms_tau": np.sqrt((tau * tau).sum(axis=0) / count),
        "max_error": np.abs(error).max(axis=0, initial=0.0),
        "rms_error": np.sqrt((error * error).sum(axis=0) / count),
        "saturation_time": saturated * dt,
    }


def _interactive() -> bool:
    return bool(os.environ.get("MPLBACKEND")) or "ipykernel" in sys.modules


def load_result(
    path: str | Path, *, expect_robot: Any = None, any_robot: bool = False
) -> SimulationResult:
    """Read a result written by :meth:`SimulationResult.save`.

    Args:
        path: The ``.npz`` file.
        expect_robot: The robot the result is for (anything with ``name``, ``n`` and
            ``joint_names``, e.g. a :class:`~pinmodel.robot.Robot` or a Delta); the file's
            ``meta["robot"]`` and ``meta["joint_names"]`` must match it. None: no check.
        any_robot: Accept a result recorded on another robot with the same number of joints.

    Raises:
        PinmodelError: missing file, not an NPZ of this format, inconsistent shapes, or (with
            ``expect_robot``) recorded on another robot.
    """
    path = Path(path)
    if not path.is_file():
        raise PinmodelError(f"{path}: no such file")
    try:
        with np.load(path, allow_pickle=False) as data:
            if not hasattr(data, "files"):
                raise ValueError("a single array")
            missing = [k for k in ("format_version", "meta", *_ARRAYS) if k not in data.files]
            if missing:  # NumPy's KeyError text is a sentence, not the name
                raise KeyError(missing[0])
            version = int(data["format_version"])
            if version != FORMAT_VERSION:
                raise PinmodelError(f"{path}: format_version {version}, expected {FORMAT_VERSION}")
            arrays = {name: np.array(data[name], dtype=np.float64) for name in _ARRAYS}
            for name in ("x", "xd"):
                if name in data:
                    arrays[name] = np.array(data[name], dtype=np.float64)
            meta = json.loads(str(data["meta"]))
    except KeyError as exc:
        raise PinmodelError(
            f"{path}: not a pinmodel simulation result (no array {exc.args[0]!r})"
        ) from None
    except (OSError, ValueError, TypeError):
        # NumPy's own text ("pickled data", "allow_pickle") would only confuse here
        raise PinmodelError(
            f"{path}: not a pinmodel simulation result (not an .npz written by pinmodel)"
        ) from None
    if not isinstance(meta, dict):
        raise PinmodelError(f"{path}: not a pinmodel simulation result (meta is not a mapping)")
    N = arrays["t"].shape[0]
    for name in (*_ARRAYS[1:], *(k for k in ("x", "xd") if k in arrays)):
        if arrays[name].ndim != 2 or arrays[name].shape[0] != N:
            raise PinmodelError(f"{path}: array {name!r} has shape {arrays[name].shape}")
    if expect_robot is not None:
        _check_recorded_robot(path, meta, arrays["q"], expect_robot, flag(any_robot, "any_robot"))
    return SimulationResult(**arrays, meta=meta)


def _check_recorded_robot(
    path: Path, meta: dict[str, Any], q: FloatArray, robot: Any, any_robot: bool
) -> None:
    """Refuse a result recorded on another robot than ``robot`` (unless ``any_robot`` and the
    joint count matches)."""
    n = int(robot.n)
    if q.shape[1] != n:
        raise PinmodelError(f"{path}: q has {q.shape[1]} columns, but {robot.name} has {n} joints")
    if any_robot:
        return
    hint = " (use --any-robot / any_robot=True to play it anyway)"
    recorded = meta.get("robot")
    names = getattr(robot, "joint_names", None)
    if recorded is not None and recorded != robot.name:
        raise PinmodelError(f"{path}: recorded on robot {recorded!r}, not {robot.name!r}{hint}")
    joints = meta.get("joint_names")
    if joints is not None and names is not None and list(joints) != list(names):
        raise PinmodelError(
            f"{path}: recorded with joints {list(joints)}, but {robot.name} has {list(names)}{hint}"
        )


class _Dynamics:
    """qdd = ABA(q, qd, tau - friction) with Pinocchio's raw call (inputs checked upstream);
    the friction law and the (cos, sin) conversion are the robot's own."""

    def __init__(self, robot: Any):
        self.model, self.data = robot.model, robot.data
        self.friction: Callable[[FloatArray], FloatArray] | None = (
            robot._friction if robot._has_friction else None
        )
        self.config: Callable[[FloatArray], FloatArray] | None = (
            robot._config if robot.continuous_joints else None
        )

    def __call__(self, q: FloatArray, qd: FloatArray, tau: FloatArray) -> FloatArray:
        if self.friction is not None:
            tau = tau - self.friction(qd)
        config = q if self.config is None else self.config(q)
        return _aba(self.model, self.data, config, qd, tau, _WORLD)


def _rk4(
    f: _Dynamics, q: FloatArray, qd: FloatArray, tau: FloatArray, h: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One classical Runge-Kutta step of x = (q, qd), xdot = (qd, f(q, qd, tau)), tau held."""
    a1 = f(q, qd, tau)
    half = 0.5 * h
    v2 = qd + half * a1
    a2 = f(q + half * qd, v2, tau)
    v3 = qd + half * a2
    a3 = f(q + half * v2, v3, tau)
    v4 = qd + h * a3
    a4 = f(q + h * v3, v4, tau)
    sixth = h / 6.0
    q_next = q + sixth * (qd + 2.0 * (v2 + v3) + v4)
    qd_next = qd + sixth * (a1 + 2.0 * (a2 + a3) + a4)
    return q_next, qd_next, a1


def _euler(
    f: _Dynamics, q: FloatArray, qd: FloatArray, tau: FloatArray, h: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Semi-implicit (symplectic) Euler: qd' = qd + h f(q, qd), q' = q + h qd'."""
    a = f(q, qd, tau)
    qd_next = qd + h * a
    return q + h * qd_next, qd_next, a


def _bytes(size: float) -> str:
    """A byte count in binary units: 7.28 TiB."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if size < 1024.0 or unit == "PiB":
            return f"{size:.3g} {unit}"
        size /= 1024.0
    return f"{size:.3g} PiB"  # pragma: no cover - the loop returns


def _progress(total: int, enabled: bool | None) -> Any:
    """A tqdm bar on an interactive terminal (or when asked), else None."""
    if enabled is False or (enabled is None and not sys.stderr.isatty()):
        return None
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    return tqdm(total=total, unit="step", leave=False, mininterval=0.5)


def _schedule(
    limits: str, duration: Any, dt: Any, control_dt: Any, *, refuse_bool: bool = False
) -> tuple[float, int, float, int]:
    """The checked timing of a run (the simulators' shared checks): (control_dt, integration
    steps per control sample, duration / dt, steps). ``refuse_bool``: True is not 1 s."""
    if limits not in LIMIT_MODES:
        raise InputError(f"limits must be one of {', '.join(LIMIT_MODES)}; got {limits!r}")
    for name, value in (("duration", duration), ("dt", dt)):
        if not (
            isinstance(value, (int, float))
            and not (refuse_bool and isinstance(value, bool))
            and math.isfinite(value)
            and value > 0
        ):
            raise InputError(f"{name} must be a finite number > 0 [s], got {value!r}")
    control_dt = dt if control_dt is None else control_dt
    ratio = control_dt / dt
    if not (math.isfinite(ratio) and ratio >= 1.0 - 1e-9 and abs(ratio - round(ratio)) < 1e-6):
        raise InputError(
            f"control_dt ({control_dt!r} s) must be a positive multiple of dt ({dt!r} s)"
        )
    steps_f = duration / dt
    if steps_f < 0.5:
        raise InputError(f"duration {duration!r} s is shorter than one step dt = {dt!r} s")
    return control_dt, round(ratio), steps_f, round(steps_f)


def check_trajectory(traj: Any, n: int, name: str, robot: str) -> FloatArray:
    """q_d(0) of a trajectory, once it is checked to give (q_d, qd_d, qdd_d) of shape (n,).

    Raises:
        InputError: not callable, or a result of another form or joint count, named ``name``.
    """
    expected = f"trajectory(t) -> (q_d, qd_d, qdd_d), each of shape ({n},)"
    if not callable(traj):
        raise InputError(f"{name} must be callable as {expected}; got {type(traj).__name__}")
    sample = traj(0.0)
    try:
        parts = [np.asarray(x, dtype=np.float64) for x in sample]
    except (TypeError, ValueError):
        parts = []
    if len(parts) != 3:
        raise InputError(
            f"{name} must return (q_d, qd_d, qdd_d) as {expected}; at t = 0 it did not"
        )
    for label, part in zip(("q_d", "qd_d", "qdd_d"), parts, strict=True):
        if part.shape != (n,):
            raise InputError(
                f"{name} gives {label} of shape {part.shape} at t = 0, but {robot} has {n} "
                f"joints: expected {expected}"
            )
    return parts[0]


def check_controller(controller: Any, n: int, name: str = "controller") -> None:
    """A controller callable with reset(dt), for n joints (its own and its PID feed-forward's
    model, when it says).

    Raises:
        InputError: named ``name``.
    """
    from pinmodel import control

    if not callable(controller) or not callable(getattr(controller, "reset", None)):
        raise InputError(
            f"{name} must be callable as controller(t, q, qd, q_d, qd_d, qdd_d) -> tau, with "
            f"reset(dt) (see pinmodel.control.Controller); got {type(controller).__name__}"
        )
    ff = getattr(controller, "feedforward", None) if isinstance(controller, control.PID) else None
    for part, what in ((controller, name), (ff, f"PID feed-forward of the {name}")):
        model = getattr(part, "robot", None)  # a model-based law knows its robot
        k = getattr(model, "n", getattr(part, "n", n))
        if k != n:
            of = f" (a model of {model.name})" if model is not None else ""
            the = "the " if part is ff else ""
            raise InputError(f"{the}{what} is for {k} joints{of}, but the plant has {n}")


def check_actuator(actuator: Any, n: int, name: str = "actuator") -> None:
    """An actuator's tau_max and full_scale: one value, or n.

    Raises:
        InputError: named ``name``.
    """
    for attr in ("tau_max", "full_scale"):
        value = getattr(actuator, attr, None)
        if value is not None and np.shape(value) not in ((), (n,), (1,)):
            k = np.shape(value)[0]
            raise InputError(f"{name} is for {k} joints ({attr} has {k} values), not {n}")


def simulate(
    robot: Any,
    *,
    duration: float,
    dt: float = 1e-3,
    q0: ArrayLike | None = None,
    qd0: ArrayLike | None = None,
    trajectory: Any = None,
    controller: Any = None,
    torque: Callable[[float, FloatArray, FloatArray], ArrayLike] | None = None,
    control_dt: float | None = None,
    integrator: str = "rk4",
    encoder: Any = None,
    velocity_estimator: Any = None,
    actuator: Any = None,
    limits: str = "report",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    progress: bool | None = None,
    max_bytes: int = MAX_RESULT_BYTES,
    check_step: bool = True,
) -> SimulationResult:
    """Simulate the robot's direct dynamics (ABA, with friction) under a controller.

    Args:
        robot: The simulated plant: a :class:`~pinmodel.robot.Robot`, or a closed chain (a
            :class:`~pinmodel.delta.Delta`, or its ``delta.plant(payload=...)``): its tree's
            coordinates are integrated under the loop constraints, and the sensors, the
            controller and the result see the actuated joints.
        duration: Simulated time [s].
        dt: Integration step [s] (the output sampling of every integrator).
        q0, qd0: Initial state, shape (n,) each; default q0 = the trajectory's start (or zeros),
            qd0 = 0.
        trajectory: Reference, ``trajectory(t) -> (q_d, qd_d, qdd_d)``; None: hold q0.
        controller: Feedback law, ``controller(t, q_m, qd_m, q_d, qd_d, qdd_d) -> tau``; None:
            ``torque`` (open loop) or zero torque.
        torque: Open-loop torque ``torque(t, q, qd) -> tau`` when there is no controller.
        control_dt: Control period [s], a multiple of dt; default dt.
        integrator: "rk4" (classical Runge-Kutta), "euler" (semi-implicit), or "adaptive"
            (SciPy's RK45 with ``rtol``/``atol`` on each control interval, output every dt).
        encoder: ``encoder.measure(q) -> q_m`` (quantisation, noise); None: exact positions.
        velocity_estimator: ``estimator(q_m) -> qd_m`` reset with the control period; None:
            the exact velocity without an encoder, the backward difference of q_m with one.
        actuator: ``actuator.apply(tau) -> tau`` (saturation, DAC quantisation); None: ideal.
        limits: "report", "clamp" or "stop" (see the module docstring).
        rtol, atol: Tolerances of the adaptive integrator.
        progress: Show a progress bar (default: only on an interactive terminal).
        max_bytes: Refuse a run whose result would take more memory than this [bytes]:
            (duration / dt + 1) samples of 9 n + 1 float64 (and 2 nx more for a closed chain).
        check_step: Refuse a fixed step dt too long for the plant's own friction
            (:func:`pinmodel.control.check_plant_step`, at q0); False skips the check.

    Returns:
        A :class:`SimulationResult` sampled every dt.

    Raises:
        InputError: bad options (named), e.g. a control period that is not a multiple of dt,
            or a result larger than ``max_bytes``, or a plant that is stiff for dt.
        AssemblyError: a closed chain's q0 or its trajectory's end cannot be assembled (the
            loops do not close there); raised before the run.
    """
    if integrator not in INTEGRATORS:
        raise InputError(f"integrator must be one of {', '.join(INTEGRATORS)}; got {integrator!r}")
    control_dt, every, steps_f, steps = _schedule(limits, duration, dt, control_dt)
    if controller is not None and torque is not None:
        raise InputError("give either a controller or an open-loop torque, not both")
    n = robot.n
    start = (
        check_trajectory(trajectory, n, "trajectory", robot.name)
        if trajectory is not None
        else None
    )
    if controller is not None:
        check_controller(controller, n)
    if actuator is not None:
        check_actuator(actuator, n)
    if q0 is None:
        q = start.copy() if start is not None else np.zeros(n)
    else:
        q = as_array(q0, n, "q0").copy()
    qd = np.zeros(n) if qd0 is None else as_array(qd0, n, "qd0").copy()
    if q.ndim != 1 or qd.ndim != 1:
        raise InputError(f"q0 and qd0 must have shape ({n},)")
    if robot.kinematic_only:
        raise ModelError(f"{robot.name}: the model has no mass; nothing to simulate")
    if getattr(robot, "closed_chain", False) or getattr(robot, "is_plant", False):
        robot.check_assembly(q, "q0")  # AssemblyError, before anything runs
        if trajectory is not None:  # its end, or where the run stops following it
            end = min(float(duration), float(getattr(trajectory, "duration", duration)))
            robot.check_assembly(trajectory(end)[0], f"the reference q_d({end:g} s)")
    if flag(check_step, "check_step"):
        from pinmodel.control import check_plant_step

        check_plant_step(getattr(robot, "robot", robot), q, dt, integrator)
    if getattr(robot, "closed_chain", False):
        robot = robot.plant()
    closed = getattr(robot, "is_plant", False)
    if closed and limits == "clamp":
        raise InputError(
            "limits='clamp' is not available for a closed chain (clamping one arm would break "
            "its loop): use 'report' or 'stop'"
        )
    nx = int(robot.nx) if closed else 0
    stored = (steps_f + 1.0) * (9 * robot.n + 1 + 2 * nx) * 8.0
    if stored > max_bytes:
        raise InputError(
            f"duration {duration:g} s at dt = {dt:g} s is {steps_f:.3g} steps: the result would "
            f"take {_bytes(stored)} (more than {_bytes(float(max_bytes))}); lower the duration "
            "or raise dt"
        )
    f: Any = robot if closed else _Dynamics(robot)
    idx = robot.actuated if closed else None
    x, xd = robot.initial_state(q, qd) if closed else (q, qd)
    if controller is not None:
        controller.reset(control_dt)
    if velocity_estimator is not None:
        velocity_estimator.reset(control_dt)
    lower, upper = np.asarray(robot.lower), np.asarray(robot.upper)
    bounded = np.ones(n, dtype=bool)
    bounded[list(robot.continuous_joints)] = False

    N = steps + 1
    T: FloatArray = np.arange(N, dtype=np.float64) * dt
    Q = np.empty((N, n))
    QD = np.empty((N, n))
    QDD = np.empty((N, n))
    TAU = np.empty((N, n))
    TAU_CMD = np.empty((N, n))
    X = np.empty((N, robot.nx)) if closed else None
    XD = np.empty((N, robot.nx)) if closed else None
    Q_REF = np.zeros((N, n))
    QD_REF = np.zeros((N, n))
    QDD_REF = np.zeros((N, n))
    events: list[dict[str, Any]] = []
    seen: set[int] = set()
    tau = np.zeros(n)
    tau_cmd = tau
    q_prev_m: FloatArray | None = None
    ref = (q.copy(), np.zeros(n), np.zeros(n))
    bar = _progress(steps, progress)
    stopped = None
    stop_reason = None
    step = _rk4 if integrator == "rk4" else _euler
    mid, half = (upper + lower) / 2.0, (upper - lower) / 2.0
    k = 0
    for k in range(N):
        t = k * dt
        if trajectory is not None:
            ref = trajectory(t)
        if k % every == 0:  # a control sample: measure, decide, hold
            if controller is not None:
                q_m = q if encoder is None else encoder.measure(q)
                if velocity_estimator is not None:
                    qd_m = velocity_estimator(q_m)
                elif encoder is None:
                    qd_m = qd
                else:
                    qd_m = np.zeros(n) if q_prev_m is None else (q_m - q_prev_m) / control_dt
                    q_prev_m = q_m
                tau_cmd = np.asarray(controller(t, q_m, qd_m, ref[0], ref[1], ref[2]))
            elif torque is not None:
                tau_cmd = np.asarray(torque(t, q, qd), dtype=np.float64)
                if tau_cmd.shape != (n,) or not np.isfinite(tau_cmd).all():
                    raise InputError(f"torque(t, q, qd) must return {n} finite numbers")
            tau = tau_cmd if actuator is None else np.asarray(actuator.apply(tau_cmd))
        Q[k], QD[k], TAU[k], TAU_CMD[k] = q, qd, tau, tau_cmd
        Q_REF[k], QD_REF[k], QDD_REF[k] = ref
        if idx is not None:
            X[k], XD[k] = x, xd  # type: ignore[index]
        if k == N - 1:
            a = f(x, xd, tau)
            QDD[k] = a if idx is None else a[idx]
            break
        if integrator == "adaptive":
            x_new, xd_new, a = _adaptive(f, x, xd, tau, dt, rtol, atol)
        else:
            x_new, xd_new, a = step(f, x, xd, tau, dt)
        if idx is None:
            q_new, qd_new = x_new, xd_new
            QDD[k] = a
        else:
            q_new, qd_new = x_new[idx], xd_new[idx]
            QDD[k] = a[idx]
        # one C call each (bottleneck): NaN/inf make the sum of squares non-finite, and the
        # largest |q - mid| - half is > 0 only when some joint is outside its range
        if not _isfinite(_ss(q_new) + _ss(qd_new)) and not (
            np.isfinite(q_new).all() and np.isfinite(qd_new).all()  # not an overflow of ss
        ):
            stopped = f"the state became non-finite at t = {t + dt:.6g} s"
            stop_reason = "non-finite"
            break
        if _nanmax(np.abs(q_new - mid) - half) > 0.0:
            outside = bounded & ((q_new < lower) | (q_new > upper))
            for j in np.flatnonzero(outside):
                if int(j) not in seen:
                    seen.add(int(j))
                    events.append(
                        {"t": t + dt, "joint": robot.joint_names[j], "q": float(q_new[j])}
                    )
            if limits == "stop" and outside.any():
                first = robot.joint_names[int(np.flatnonzero(outside)[0])]
                stopped = f"joint {first} left its limits at t = {t + dt:.6g} s"
                stop_reason = "limits"
                break
            if limits == "clamp" and idx is None:
                q_new = np.clip(
                    q_new, np.where(bounded, lower, -np.inf), np.where(bounded, upper, np.inf)
                )
                qd_new = np.where(outside, 0.0, qd_new)
                x_new, xd_new = q_new, qd_new
        q, qd = q_new, qd_new
        x, xd = x_new, xd_new
        if bar is not None and k % 500 == 0:
            bar.update(500)
    if bar is not None:
        bar.close()
    last = k + 1
    meta = {
        "robot": robot.name,
        "n": n,
        "dt": dt,
        "control_dt": control_dt,
        "integrator": integrator,
        "duration": float(T[last - 1]),
        "controller": repr(controller) if controller is not None else None,
        "encoder": repr(encoder) if encoder is not None else None,
        "actuator": repr(actuator) if actuator is not None else None,
        "limits": limits,
        "limit_events": events,
        "stopped": stopped,
        "stop_reason": stop_reason,
        "joint_names": list(robot.joint_names),
    }
    if closed:
        residual = robot.loop_residual(X[:last])  # type: ignore[index]
        meta["closed_chain"] = True
        meta["payload"] = robot.payload
        meta["baumgarte"] = list(robot.multibody.baumgarte)
        meta["loop_residual_max"] = float(residual.max())

    def cut(A: FloatArray) -> FloatArray:  # a full run keeps its arrays: no second copy
        return A if last == N else A[:last].copy()

    return SimulationResult(
        cut(T),
        cut(Q),
        cut(QD),
        cut(QDD),
        cut(TAU),
        cut(TAU_CMD),
        cut(Q_REF),
        cut(QD_REF),
        cut(QDD_REF),
        meta,
        None if X is None else cut(X),
        None if XD is None else cut(XD),
    )


def _adaptive(
    f: _Dynamics, q: FloatArray, qd: FloatArray, tau: FloatArray, h: float, rtol: float, atol: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """One output step by SciPy's RK45 with error control, torque held."""
    from scipy.integrate import solve_ivp

    n = q.shape[0]

    def rhs(_: float, x: FloatArray) -> FloatArray:
        return np.concatenate([x[n:], f(x[:n], x[n:], tau)])

    sol = solve_ivp(rhs, (0.0, h), np.concatenate([q, qd]), method="RK45", rtol=rtol, atol=atol)
    if not sol.success:
        raise PinmodelError(f"adaptive integration failed: {sol.message}")
    x = sol.y[:, -1]
    return x[:n].copy(), x[n:].copy(), f(q, qd, tau)
