"""Parameter sweeps: a grid or a list of parameter sets, run in batches, one row per run.

A :class:`Study` fixes what every run shares (the robot, the motion, the controller law, the
time step); each parameter set changes some of :data:`PARAMETERS` (gains, encoder, DAC,
payloads, ...). :func:`sweep` runs the sets in batches (:func:`pinmodel.batch.simulate_batch`
for a serial robot; a Delta's closed chain run by run with :func:`pinmodel.simulate.simulate`)
and returns a pandas DataFrame: one row per run, its parameters, then the figures a user sizes
with (peak and RMS torque per joint, largest tracking error, time at saturation, whether it
stayed stable). Only the figures are kept: memory stays flat whatever the number of runs.

Every run is checked before the first one starts (:func:`load_sweep`, then :func:`sweep`): a
value of the wrong kind or out of its range, a list that does not have one value per joint, a
combination that cannot run (a DAC without a full scale, a trapezoidal motion without its
limits), a parameter given twice (in ``[fixed]`` and ``[grid]``, in ``[study]`` and a run) or
one that changes nothing in any run is one :class:`~pinmodel.errors.InputError` that names the
run (its index and its parameters), the parameter and the value expected. A run that fails for
a physical reason (it diverges, leaves its limits; a cycle the timing law cannot meet) is a
row whose ``status`` says so. A sweep has at most :data:`MAX_RUNS` runs.

A sizing study (``kind="sizing"``, a Delta) maps the notes' cycle planning and motor sizing
(:func:`pinmodel.delta.sizing.size`) over :data:`SIZING_PARAMETERS` (cycle rate, accelerations,
payload); a cycle the timing law cannot meet is a row that says why, not an error.

Beyond one machine: ``sweep(..., workers=N)`` starts a Dask ``LocalCluster`` of N worker
processes, ``scheduler="tcp://host:8786"`` uses a running cluster; each task is a batch, a
failed task is retried (``retries``), and a task that still fails is reported in its rows'
``status``, never dropped. The result equals the local one run by run.
"""

from __future__ import annotations

import ipaddress
import itertools
import math
import numbers
import re
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields, replace
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinmodel._inputs import flag
from pinmodel.errors import InputError, PinmodelError, did_you_mean

FloatArray = NDArray[np.float64]

__all__ = [
    "CONTROLLERS",
    "MAX_RUNS",
    "PARAMETERS",
    "SIZING_PARAMETERS",
    "Study",
    "grid",
    "load_sweep",
    "plot_sweep",
    "run_sets",
    "sweep",
]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


MAX_RUNS = 1_000_000
"""The most runs one sweep takes. A grid's run count (the product of its axis lengths) is
checked against it before the grid is expanded: each run holds its parameter set and its row."""
CONTROLLERS = ("pid", "pd-gravity", "computed-torque", "none")
FEEDFORWARDS = ("none", "gravity", "inverse-dynamics")
TRAJECTORIES = ("quintic", "cubic", "hold", "trapezoidal")
PARAMETERS: dict[str, str] = {
    "bandwidth": "closed-loop pole of the default gains [rad/s] (control.default_gains)",
    "kp": "proportional gains, a number or one per joint (instead of the default gains)",
    "ki": "integral gains (PID), a number or one per joint",
    "kd": "derivative gains, a number or one per joint",
    "tau_max": "torque saturation of the controller and the actuator [N m], number or list",
    "anti_windup": "PID anti-windup: clamp, back_calculation or none",
    "counts_per_rev": "encoder counts per revolution (0: exact positions)",
    "encoder_gear": "gear ratio between the encoder and the joint (Delta default: its k_r)",
    "noise_std": "encoder noise std [rad]",
    "seed": "seed of the encoder noise (an integer >= 0)",
    "velocity_cutoff": "low-pass cutoff of the velocity estimate [Hz] (0: none)",
    "dac_bits": "torque DAC resolution [bits] (0: no DAC; needs tau_max or full_scale)",
    "full_scale": "DAC full scale [N m] (default tau_max), number or list",
    "payload": "payload of the simulated plant [kg]",
    "model_payload": "payload in the controller's model [kg]",
    "move_time": "duration of the motion q0 -> q1 [s] (default: the study's; trapezoidal: "
    "its shortest)",
    "v_max": "velocity limit of the trapezoidal trajectory [rad/s], number or list",
    "a_max": "acceleration limit of the trapezoidal trajectory [rad/s^2], number or list",
}
"""The parameters of a tracking study's runs and what each means."""
SIZING_PARAMETERS: dict[str, str] = {
    "cycle_hz": "pick-and-place cycles per second [Hz]",
    "loaded_g": "peak acceleration of the loaded stroke [g]",
    "unloaded_g": "peak acceleration of the unloaded stroke [g]",
    "payload": "payload carried on the loaded stroke [kg]",
    "travel": "horizontal travel of the stroke [m]",
    "lift": "lift of the stroke [m]",
    "timing": "timing law of the strokes (see pinmodel.delta.sizing)",
}
"""The parameters of a Delta sizing study's runs."""
# How each parameter's values are checked: (kind, unit). "positive", "non_negative": a finite
# number; "count": a whole number >= 0; "bits": a whole number from 0 to 53; "joints",
# "joints_positive": a finite number >= 0 (> 0), or a list of them, one per joint; "choice": a
# name from _choices.
_CHECKS: dict[str, tuple[str, str]] = {
    "bandwidth": ("positive", "rad/s"),
    "kp": ("joints", "N m/rad"),
    "ki": ("joints", "N m/(rad s)"),
    "kd": ("joints", "N m s/rad"),
    "tau_max": ("joints_positive", "N m"),
    "anti_windup": ("choice", ""),
    "counts_per_rev": ("count", ""),
    "encoder_gear": ("positive", ""),
    "noise_std": ("non_negative", "rad"),
    "seed": ("count", ""),
    "velocity_cutoff": ("non_negative", "Hz"),
    "dac_bits": ("bits", "bits"),
    "full_scale": ("joints_positive", "N m"),
    "payload": ("non_negative", "kg"),
    "model_payload": ("non_negative", "kg"),
    "move_time": ("positive", "s"),
    "v_max": ("joints_positive", "rad/s"),
    "a_max": ("joints_positive", "rad/s^2"),
}
_SIZING_CHECKS: dict[str, tuple[str, str]] = {
    "cycle_hz": ("positive", "Hz"),
    "loaded_g": ("positive", "g"),
    "unloaded_g": ("positive", "g"),
    "payload": ("non_negative", "kg"),
    "travel": ("positive", "m"),
    "lift": ("positive", "m"),
    "timing": ("choice", ""),
}
_CT_UNITS = {"kp": "1/s^2", "kd": "1/s"}  # computed torque's gains act on accelerations
# what a run can change without a controller: its plant and its reference
_WITHOUT_CONTROLLER = frozenset({"payload", "move_time", "v_max", "a_max"})


@dataclass(frozen=True)
class Study:
    """What every run of a sweep shares.

    Attributes:
        robot: A robot name or file, as the command line reads it (``puma560``,
            ``example:ur5``, ``rl5_delta``, a ``.urdf`` or ``.toml`` path): a string, so that
            a Dask worker loads it too.
        kind: "tracking" (simulations) or "sizing" (a Delta's cycle and motors).
        duration, dt: Simulated time and integration step [s]. control_dt: Control period [s]
            (default dt). integrator: "rk4" or "euler" ("adaptive" runs one by one).
        controller: "pid", "pd-gravity", "computed-torque" or "none".
        feedforward: For the PID: "none", "gravity" (g(q_d),
            :func:`pinmodel.control.gravity_feedforward` with ``desired=True``) or
            "inverse-dynamics" (:func:`pinmodel.control.inverse_dynamics_feedforward`), on the
            controller's model (with the run's ``model_payload``).
        trajectory: "quintic", "cubic" or "hold" from q0 to q1 in ``move_time``, or
            "trapezoidal" (:class:`~pinmodel.trajectory.Trapezoidal`, as ``pinmodel simulate
            --trajectory trapezoidal``): within each run's ``v_max`` and ``a_max``, in its
            shortest time or in ``move_time``.
        q0, q1: Start and goal [rad or m], as ``pinmodel simulate --q0`` reads them: a list of
            n numbers or angle expressions (``[0, "pi/4", "30 deg"]``), one value for every
            joint (``"10 deg"``, ``0.2``), the same as comma-separated text, or the name of
            one of the robot's configurations (``"qn"``); default zeros (a Delta: its home)
            and q0. Expressions go through :func:`pinmodel.dh.expr.parse_expression`.
        move_time: Duration of the motion [s]; default ``duration`` (trapezoidal: its
            shortest time).
        limits: "report", "clamp" or "stop".
        reference: A joint trajectory every run tracks, ``reference(t) -> (q_d, qd_d,
            qdd_d)`` (e.g. a :class:`~pinmodel.trajectory.SampledTrajectory` of a cycle), in
            place of ``trajectory``, ``q0``, ``q1`` and ``move_time``: the runs start at its
            q_d(0). It must pickle to run on Dask (pinmodel's trajectories do).
        fixed: Parameter values every run takes unless its set gives another (a grid axis
            may not repeat one).
        allow_nonphysical: Load non-physical inertias with a warning.
    """

    robot: str
    kind: str = "tracking"
    duration: float = 1.0
    dt: float = 1e-3
    control_dt: float | None = None
    integrator: str = "rk4"
    controller: str = "pid"
    feedforward: str = "none"
    trajectory: str = "quintic"
    q0: tuple[float, ...] | float | str | None = None
    q1: tuple[float, ...] | float | str | None = None
    move_time: float | None = None
    limits: str = "report"
    fixed: Mapping[str, Any] = field(default_factory=dict)
    allow_nonphysical: bool = False
    reference: Any = None

    def __post_init__(self) -> None:
        if not isinstance(self.robot, str) or not self.robot:
            raise InputError(
                f"study robot must be a robot name or file (a string); got {self.robot!r}"
            )
        choices = {
            "kind": ("tracking", "sizing"),
            "controller": CONTROLLERS,
            "feedforward": FEEDFORWARDS,
            "trajectory": TRAJECTORIES,
            "integrator": ("rk4", "euler", "adaptive"),
            "limits": ("report", "clamp", "stop"),
        }
        for name, allowed in choices.items():
            value = getattr(self, name)
            if value not in allowed:
                raise InputError(
                    f"study {name} must be one of {', '.join(allowed)}; got {value!r}"
                    + did_you_mean(value, allowed)
                )
        for name in ("duration", "dt"):
            _positive(getattr(self, name), f"study {name}", "s")
        for name in ("control_dt", "move_time"):
            if getattr(self, name) is not None:
                _positive(getattr(self, name), f"study {name}", "s")
        for name in ("q0", "q1"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, _configuration(value, f"study {name}"))
        if self.reference is not None:
            if not callable(self.reference):
                raise InputError(
                    "study reference must be a trajectory, reference(t) -> (q_d, qd_d, qdd_d); "
                    f"got {type(self.reference).__name__}"
                )
            given = [k for k in ("q0", "q1", "move_time") if getattr(self, k) is not None]
            if given:
                raise InputError(f"study {given[0]} is set by the reference: give one or the other")
        if not isinstance(self.fixed, Mapping):
            raise InputError(f"study fixed must be a mapping of parameters; got {self.fixed!r}")
        object.__setattr__(self, "fixed", _plain(self.fixed))
        _Checker(self, None, _API).fixed()


def _positive(value: Any, name: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(f"{name} must be a number [{unit}]; got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{name} must be finite and > 0 [{unit}]; got {value!r}")
    return float(value)


def _real(x: Any) -> bool:
    """A finite real number (not a bool)."""
    return (
        isinstance(x, numbers.Real)
        and not isinstance(x, bool | np.bool_)
        and math.isfinite(float(x))
    )


def _plain_value(value: Any) -> Any:
    return value.tolist() if isinstance(value, np.ndarray) else value


def _plain(params: Mapping[str, Any]) -> dict[str, Any]:
    """A parameter set as a dict of plain values (an array becomes a list)."""
    return {k: _plain_value(v) for k, v in params.items()}


def _configuration(value: Any, name: str) -> tuple[float, ...] | float | str:
    """A start or goal as the study keeps it: n values, one value for every joint, or the
    name of a configuration (resolved with the robot, :meth:`_Builder.configuration`)."""
    from pinmodel.dh.expr import ExpressionError, parse_expression

    expected = (
        "a list of numbers or angles (0.5, 'pi/4', '30 deg'), one value for every joint, or "
        "the name of one of the robot's configurations"
    )
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, str):
        text = value.strip()
        if text.isidentifier() and text != "pi":
            return text
        parts: list[Any] = [p.strip() for p in text.split(",")]
    elif isinstance(value, list | tuple):
        parts = list(value)
        if not parts:
            raise InputError(f"{name} must be {expected}; got an empty list")
    else:
        parts = [value]
    out = []
    for j, part in enumerate(parts):
        where = name if len(parts) == 1 else f"{name}[{j}]"
        if isinstance(part, str):
            try:
                out.append(parse_expression(part, angle=True))
            except ExpressionError as exc:
                raise InputError(f"{where}: {exc}; expected {expected}") from None
        elif _real(part):
            out.append(float(part))
        else:
            raise InputError(f"{name} must be {expected}; {where} is {part!r}")
    return out[0] if len(out) == 1 and not isinstance(value, list | tuple) else tuple(out)


def _choices(name: str) -> tuple[str, ...]:
    if name == "anti_windup":
        from pinmodel.control import ANTI_WINDUP

        return ANTI_WINDUP
    from pinmodel.trajectory._common import TIMING_KINDS

    return TIMING_KINDS


def _problem(name: str, value: Any, kind: str, unit: str, n: int | None, robot: str) -> str:
    """What is wrong with one value of parameter ``name`` (the end of a message), or ""."""
    u = f" [{unit}]" if unit else ""
    if kind == "choice":
        choices = _choices(name)
        if isinstance(value, str) and value in choices:
            return ""
        return f"must be one of {', '.join(choices)}; got {value!r}" + did_you_mean(value, choices)
    if kind in ("joints", "joints_positive"):
        bound = "> 0" if kind == "joints_positive" else ">= 0"
        each = f"a list of {n}, one per joint" if n is not None else "a list, one per joint"
        expected = f"a finite number {bound} or {each}{u}"
        listed = isinstance(value, list | tuple)
        values = value if listed else [value]
        if listed and n is not None and len(value) != n:
            return f"has {len(value)} values, but {robot} has {n} joints: expected {expected}"
        positive = kind == "joints_positive"
        if not values or not all(_real(x) and (x > 0 if positive else x >= 0) for x in values):
            return f"must be {expected}; got {value!r}"
        return ""
    if not _real(value):
        return f"must be a finite number{u}; got {value!r}"
    if kind == "positive":
        return "" if value > 0 else f"must be > 0{u}; got {value!r}"
    if kind == "non_negative":
        return "" if value >= 0 else f"must be >= 0{u}; got {value!r}"
    whole = value == int(value)
    if kind == "bits":
        if whole and 0 <= value <= 53:
            return ""
        return f"must be a whole number from 0 to 53 (0: no DAC){u}; got {value!r}"
    note = " (0: exact positions)" if name == "counts_per_rev" else ""
    return "" if whole and value >= 0 else f"must be a whole number >= 0{note}; got {value!r}"


@dataclass(frozen=True)
class _Origin:
    """Where a sweep's parameters come from, as its messages name it: a file's sections
    (``s.toml: [grid] run 3 (...)``) or the arguments of :func:`sweep`."""

    prefix: str = ""  # "s.toml: "
    study: str = "the study's settings"
    fixed: str = "study fixed: "
    axes: str = "grid: "
    runs: str = ""  # before "run i (...)": "[grid] ", "[[sets]] "
    section: str = "the runs"  # the runs' section, in "in both [study] and [grid]"


_API = _Origin()


def _file_origin(path: Path, has_grid: bool) -> _Origin:
    section = "[grid]" if has_grid else "[[sets]]"
    return _Origin(f"{path}: ", "[study]", "[fixed] ", "[grid] ", f"{section} ", section)


class _Runs(list[dict[str, Any]]):
    """The parameter sets :func:`load_sweep` read, with the file and section they come from
    (so that :func:`sweep`'s checks name them)."""

    origin: _Origin = _API


def _run_label(origin: _Origin, i: int, params: Mapping[str, Any]) -> str:
    shown = {k: v.item() if isinstance(v, np.generic) else v for k, v in params.items()}
    values = ", ".join(f"{k}={v!r}" for k, v in shown.items()) or "the fixed parameters only"
    return f"{origin.prefix}{origin.runs}run {i} ({values}): "


class _Checker:
    """The checks of a study's runs, before any runs (see the module docstring).

    Args:
        study: The study. builder: Its runs' builder (the robot: joint counts, gains,
            trajectories and plants), or None for the checks that need no robot.
        origin: Where the parameters come from, for the messages.
    """

    def __init__(self, study: Study, builder: _Builder | None, origin: _Origin) -> None:
        self.study, self.builder, self.origin = study, builder, origin
        self.sizing = study.kind == "sizing"
        self.checks = _SIZING_CHECKS if self.sizing else _CHECKS
        self.n = builder.n if builder is not None else None
        self.robot = builder.robot.name if builder is not None else study.robot
        self._memo: dict[tuple[str, int], tuple[Any, str]] = {}
        self.static = {} if self.sizing else self._static_unused()
        self._plants: set[float] = set()

    def _static_unused(self) -> dict[str, str]:
        """The parameters no run of this study uses, and why."""
        s = self.study
        out: dict[str, str] = {}
        if s.controller == "none":
            for name in set(_CHECKS) - _WITHOUT_CONTROLLER:
                out[name] = (
                    "the study has no controller (controller = 'none'): its runs have no "
                    "gains, sensors or actuator"
                )
        elif s.controller != "pid":
            for name in ("ki", "anti_windup"):
                out[name] = f"it is a PID parameter, and the study's controller is {s.controller!r}"
        elif s.feedforward == "none":
            out["model_payload"] = (
                "the PID uses no model (feedforward = 'none'): give the study feedforward = "
                "'gravity' or 'inverse-dynamics', or a model-based controller"
            )
        if s.reference is not None:
            for name in ("v_max", "a_max"):
                out[name] = "the study tracks its reference"
        elif s.trajectory != "trapezoidal":
            for name in ("v_max", "a_max"):
                out[name] = (
                    f"it limits a trapezoidal trajectory, and the study's trajectory is "
                    f"{s.trajectory!r}"
                )
            if s.trajectory == "hold":
                out["move_time"] = "the study's trajectory is 'hold': nothing moves"
        return out

    def _name(self, name: str) -> str:
        """What is wrong with a parameter's name (unknown, or no run of this study uses it),
        the end of a message, or ""."""
        if name not in self.checks:
            return (
                f"unknown parameter {name!r}{did_you_mean(name, self.checks)}; the "
                + ("sizing " if self.sizing else "")
                + "parameters are "
                + ", ".join(sorted(self.checks))
            )
        if name == "move_time" and self.study.reference is not None:
            return "move_time is set by the study's reference: give one or the other"
        if name in self.static:
            return f"{name} has no effect: {self.static[name]}"
        return ""

    def _value(self, name: str, value: Any) -> str:
        """What is wrong with a parameter and its value (the end of a message), or ""."""
        key = (name, id(value))
        seen = self._memo.get(key)
        if seen is None or seen[0] is not value:  # each object once (a grid shares them)
            problem = self._name(name)
            if not problem:
                kind, unit = self.checks[name]
                if self.study.controller == "computed-torque":
                    unit = _CT_UNITS.get(name, unit)
                problem = _problem(name, value, kind, unit, self.n, self.robot)
                problem = f"{name} {problem}" if problem else ""
            seen = (value, problem)
            self._memo[key] = seen
        return str(seen[1])

    def fixed(self, params: Mapping[str, Any] | None = None) -> None:
        """The study's fixed parameters, or ``params`` to be its fixed ones (each value, and
        against the study's settings)."""
        o = self.origin
        params = self.study.fixed if params is None else params
        if "move_time" in params and self.study.move_time is not None:
            raise InputError(
                f"{o.prefix}move_time is in both {o.study} and {o.fixed.rstrip(': ')}: give it "
                "in one of them"
            )
        for name, value in params.items():
            problem = self._value(name, value)
            if problem:
                raise InputError(f"{o.prefix}{o.fixed}{problem}")

    def axes(self, names: Iterable[str]) -> None:
        """A grid's axis names: known, and not also fixed or a study setting."""
        o = self.origin
        for name in names:
            problem = self._name(name)
            if problem:
                raise InputError(f"{o.prefix}{o.axes}{problem}")
            if name in self.study.fixed:
                raise InputError(
                    f"{o.prefix}{name} is in both {o.fixed.rstrip(': ')} and "
                    f"{o.axes.rstrip(': ')}: give it in one of them (each run would take the "
                    "grid's value)"
                )
            if name == "move_time" and self.study.move_time is not None:
                raise InputError(
                    f"{o.prefix}move_time is in both {o.study} and {o.axes.rstrip(': ')}: give "
                    "it in one of them"
                )

    def runs(self, sets: Sequence[Mapping[str, Any]], *, whole: bool = True) -> None:
        """Every run: its values, their combinations, and (with a builder) what they build.
        ``whole``: ``sets`` are all the study's runs (refuse a parameter no run uses)."""
        self.fixed()
        fixed = self.study.fixed
        o = self.origin
        ambiguous = self.study.move_time is not None
        for i, own in enumerate(sets):
            if not isinstance(own, Mapping):
                raise InputError(
                    f"{o.prefix}{o.runs}run {i} must be a mapping of parameters; got {own!r}"
                )
            for name, value in own.items():
                if ambiguous and name == "move_time":
                    raise InputError(
                        f"{o.prefix}move_time is in both {o.study} and {o.section} (run {i}): "
                        "give it in one of them"
                    )
                problem = self._value(name, value)
                if problem:
                    raise InputError(_run_label(o, i, own) + problem)
            if not self.sizing:
                problem = self._run({**fixed, **own})
                if problem:
                    raise InputError(_run_label(o, i, own) + problem)
        if whole and not self.sizing:
            self._unused(sets)

    def _run(self, p: dict[str, Any]) -> str:
        """What is wrong with one run's combination of parameters, or with the parts it shares
        with other runs (each built once), or ""."""
        s, b = self.study, self.builder
        bits = p.get("dac_bits", 0)
        if bits and "tau_max" not in p and "full_scale" not in p:
            return f"dac_bits = {bits!r} needs a full scale: give full_scale or tau_max [N m]"
        trapezoid = s.trajectory == "trapezoidal" and s.reference is None
        if trapezoid and ("v_max" not in p or "a_max" not in p):
            missing = " and ".join(k for k in ("v_max", "a_max") if k not in p)
            return (
                "the study's trajectory is 'trapezoidal': give v_max and a_max (fixed or in "
                f"each run); this run has no {missing}"
            )
        if b is None:
            return ""
        try:
            if b.law is not None and any(k not in p for k in _needed_gains(s.controller)):
                b.gains(float(p.get("bandwidth", b.default_bandwidth)))
            b.trajectory(p)
            payload = float(p.get("payload", 0.0))
            if payload not in self._plants:
                self._plants.add(payload)
                b.check_step(payload)
            b.model(float(p.get("model_payload", 0.0)))
        except InputError as exc:
            return str(exc)
        return ""

    def _unused(self, sets: Sequence[Mapping[str, Any]]) -> None:
        """Refuse a parameter that changes nothing in any run (a fixed noise_std with no
        encoder anywhere); one that some runs use is fine (a grid mixes them)."""
        need = _needed_gains(self.study.controller)
        uses = {
            "bandwidth": (
                lambda p: any(k not in p for k in need),
                "every run gives its own gains (" + ", ".join(need) + "), so none uses the "
                "default gains",
            ),
            "anti_windup": (lambda p: "tau_max" in p, "no run saturates (give tau_max)"),
            "noise_std": (_has_encoder, "no run has an encoder (counts_per_rev > 0)"),
            "encoder_gear": (_has_encoder, "no run has an encoder (counts_per_rev > 0)"),
            "velocity_cutoff": (_has_encoder, "no run has an encoder (counts_per_rev > 0)"),
            "seed": (
                lambda p: _has_encoder(p) and p.get("noise_std", 0) > 0,
                "no run has encoder noise (counts_per_rev > 0 and noise_std > 0)",
            ),
            "full_scale": (lambda p: p.get("dac_bits", 0) > 0, "no run has a DAC (dac_bits > 0)"),
        }
        fixed = self.study.fixed
        pending = {k for k in uses if k in fixed}
        first: dict[str, int] = {}
        for i, own in enumerate(sets):
            for k in own:
                if k in uses and k not in first:
                    first[k] = i
                    pending.add(k)
        for own in sets:
            if not pending:
                return
            p = {**fixed, **own}
            for k in [k for k in pending if k in p and uses[k][0](p)]:
                pending.discard(k)
        o = self.origin
        for k in sorted(pending, key=lambda k: first.get(k, -1)):
            if k in fixed:
                where = o.prefix + o.fixed
            elif o.section in ("[grid]", "the grid"):
                where = o.prefix + o.axes
            else:
                where = _run_label(o, first[k], sets[first[k]])
            raise InputError(f"{where}{k} has no effect: {uses[k][1]}")


def _needed_gains(controller: str) -> tuple[str, ...]:
    """The gains a run of this controller gives, or takes from the default gains."""
    return ("kp", "kd", "ki") if controller == "pid" else ("kp", "kd")


def _has_encoder(p: Mapping[str, Any]) -> bool:
    return bool(p.get("counts_per_rev", 0) > 0)


def _grid_size(axes: Mapping[str, Any]) -> int:
    """The run count of a grid, checked against :data:`MAX_RUNS` before any expansion."""
    count = math.prod(len(v) for v in axes.values())
    if count > MAX_RUNS:
        sizes = " x ".join(f"{k} {len(v)}" for k, v in axes.items())
        raise InputError(
            f"the grid has {count:,} runs ({sizes}), more than the {MAX_RUNS:,} a sweep takes "
            "(pinmodel.sweep.MAX_RUNS): split it into several sweeps, or give fewer values"
        )
    return count


def grid(**axes: Iterable[Any]) -> list[dict[str, Any]]:
    """Every combination of the axes, the last varying fastest:
    ``grid(counts_per_rev=[32000, 320000], dac_bits=[12, 14])`` gives 4 sets.

    Raises:
        InputError: an axis is not a list of values, or is empty, or the grid has more than
            :data:`MAX_RUNS` runs (counted before it is expanded).
    """
    names = list(axes)
    values = {}
    for name in names:
        axis = axes[name]
        if isinstance(axis, str | bytes) or not isinstance(axis, Iterable):
            raise InputError(f"grid axis {name} must be a list of values; got {axis!r}")
        values[name] = axis if isinstance(axis, list | tuple) else list(axis)
        if not len(values[name]):
            raise InputError(f"grid axis {name} is empty")
    _grid_size(values)
    columns = [[_plain_value(x) for x in v] for v in values.values()]
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*columns)]


# -- one batch of runs ------------------------------------------------------------------------
@lru_cache(maxsize=8)
def _load(robot: str, allow_nonphysical: bool) -> Any:
    """The study's robot (a Robot or a Delta), once per process (and per Dask worker)."""
    from pinmodel.library import resolve_robot
    from pinmodel.robot import Robot

    spec = resolve_robot(robot, allow_nonphysical=allow_nonphysical)
    return spec.delta if spec.kind == "delta" else Robot.from_spec(spec)


def _vector(value: Any) -> Any:
    """A checked per-joint parameter as the controllers take it: a number or an array."""
    return np.array(value, dtype=np.float64) if isinstance(value, list | tuple) else value


def _key(value: Any) -> Any:
    """A cache key of a number or a list of numbers."""
    return tuple(value) if isinstance(value, list | tuple) else value


_LAWS = {"pid": "pid", "pd-gravity": "pd", "computed-torque": "computed-torque"}


class _Builder:
    """The parts of each run (plant, controller, sensors, actuator, reference), sharing what
    the runs share: one plant per payload, one controller model per model payload, one
    trajectory per motion, one set of default gains per bandwidth."""

    def __init__(self, study: Study) -> None:
        from pinmodel import control

        self.study = study
        self.robot = _load(study.robot, study.allow_nonphysical)
        self.closed = bool(getattr(self.robot, "closed_chain", False))
        r = self.robot
        self.n = r.n
        start: FloatArray | None
        if study.reference is not None:
            start = np.asarray(study.reference(0.0)[0], dtype=np.float64)
            if start.shape != (r.n,):
                raise InputError(
                    f"study reference gives {start.size} joint positions at t = 0, but {r.name} "
                    f"has {r.n} joints"
                )
        else:
            start = self.configuration(study.q0, "q0")
        self.q0: FloatArray = (
            start if start is not None else (r.home() if self.closed else np.zeros(r.n))
        )
        q1 = self.configuration(study.q1, "q1")
        self.q1 = q1 if q1 is not None else self.q0.copy()
        assembles = getattr(r, "check_assembly", None)  # a closed chain: can its loops close?
        if assembles is not None:
            assembles(self.q0, "study q0")
            assembles(self.q1, "study q1")
        self.control_dt = study.control_dt or study.dt
        self.law = _LAWS.get(study.controller)
        self._plants: dict[float, Any] = {}
        self._models: dict[float, Any] = {}
        self._trajectories: dict[Any, Any] = {}
        self._gains: dict[float, Any] = {}
        self.control = control
        self.default_bandwidth = control.DEFAULT_GAIN_RULE.bandwidth
        gear = getattr(getattr(r, "masses", None), "gear_ratio", 1.0) if self.closed else 1.0
        self.default_gear = float(gear)

    def configuration(self, value: Any, name: str) -> FloatArray | None:
        """The study's q0 or q1 for this robot: n values, one for every joint, or a name."""
        r = self.robot
        if value is None:
            return None
        if isinstance(value, str):
            named = getattr(r, "configurations", None) or {}
            if value not in named:
                listed = f"its configurations are {', '.join(named)}" if named else "it has none"
                raise InputError(
                    f"study {name} {value!r} is not one of {r.name}'s configurations"
                    f"{did_you_mean(value, named)}; {listed}"
                )
            return np.array(named[value], dtype=np.float64)
        if isinstance(value, float):
            return np.full(r.n, value)
        if len(value) != r.n:
            raise InputError(
                f"study {name} has {len(value)} values, but {r.name} has {r.n} joints: give "
                f"{r.n}, or one value for every joint"
            )
        return np.array(value, dtype=np.float64)

    def plant(self, payload: float) -> Any:
        if payload not in self._plants:
            r = self.robot
            if self.closed:
                self._plants[payload] = r.plant(payload=payload)
            else:
                self._plants[payload] = self.control.with_payload(r, payload) if payload else r
        return self._plants[payload]

    def check_step(self, payload: float) -> None:
        """Refuse a plant that is stiff for the study's step (as the simulators would)."""
        plant = self.plant(payload)
        self.control.check_plant_step(
            getattr(plant, "robot", plant), self.q0, self.study.dt, self.study.integrator
        )

    def model(self, payload: float) -> Any:
        if payload not in self._models:
            self._models[payload] = (
                self.control.with_payload(self.robot, payload) if payload else self.robot
            )
        return self._models[payload]

    def trajectory(self, p: Mapping[str, Any]) -> Any:
        """The reference of a run of parameters ``p`` (checked)."""
        from pinmodel import trajectory

        s = self.study
        if s.reference is not None:
            return s.reference
        move = p.get("move_time", s.move_time)
        key: Any
        if s.trajectory == "trapezoidal":
            key = (move, _key(p["v_max"]), _key(p["a_max"]))
        else:
            key = move = float(move or s.duration)
        if key not in self._trajectories:
            kind = s.trajectory
            if kind == "trapezoidal":
                try:
                    self._trajectories[key] = trajectory.Trapezoidal(
                        self.q0, self.q1, _vector(p["v_max"]), _vector(p["a_max"]), move
                    )
                except InputError as exc:
                    raise InputError(f"the trapezoidal trajectory q0 -> q1: {exc}") from None
            else:
                goal = self.q0 if kind == "hold" else self.q1
                cls = trajectory.Quintic if kind == "quintic" else trajectory.Cubic
                self._trajectories[key] = cls(self.q0, goal, move)
        return self._trajectories[key]

    def gains(self, bandwidth: float) -> Any:
        if bandwidth not in self._gains:
            self._gains[bandwidth] = self.control.default_gains(
                self.robot, self.q0, str(self.law), self.control_dt, bandwidth=bandwidth
            )
        return self._gains[bandwidth]

    def run(self, p: Mapping[str, Any]) -> dict[str, Any]:
        """The keyword arguments of ``simulate`` for one run's parameters ``p`` (the study's
        fixed ones and its own, checked by :class:`_Checker`)."""
        c, s, n, law = self.control, self.study, self.n, self.law
        tau_max = _vector(p.get("tau_max"))
        ctrl = None
        if law is not None:
            model = self.model(float(p.get("model_payload", 0.0)))
            given = {k: _vector(p.get(k)) for k in ("kp", "ki", "kd")}
            default: Any = None
            if any(given[k] is None for k in _needed_gains(s.controller)):
                default = self.gains(float(p.get("bandwidth", self.default_bandwidth)))
            Kp = given["kp"] if given["kp"] is not None else default.Kp
            Kd = given["kd"] if given["kd"] is not None else default.Kd
            if law == "pid":
                Ki = given["ki"] if given["ki"] is not None else default.Ki
                ff = None
                if s.feedforward == "gravity":
                    ff = c.gravity_feedforward(model, desired=True)
                elif s.feedforward == "inverse-dynamics":
                    ff = c.inverse_dynamics_feedforward(model)
                ctrl = c.PID(
                    Kp, Ki, Kd, tau_max=tau_max, anti_windup=p.get("anti_windup", "clamp"),
                    feedforward=ff, n=n,
                )  # fmt: skip
            elif law == "pd":
                ctrl = c.PDGravity(model, Kp, Kd)
            else:
                ctrl = c.ComputedTorque(model, Kp, Kd)
        cpr = int(p.get("counts_per_rev", 0))
        encoder = estimator = None
        if cpr and ctrl is not None:
            gear = float(p.get("encoder_gear", self.default_gear))
            encoder = c.Encoder(
                cpr, noise_std=float(p.get("noise_std", 0.0)), seed=int(p.get("seed", 0)),
                gear_ratio=gear,
            )  # fmt: skip
            cutoff = float(p.get("velocity_cutoff", 0.0))
            estimator = c.VelocityEstimator(cutoff_hz=cutoff or None)
        bits = int(p.get("dac_bits", 0))
        actuator = None
        if ctrl is not None and (bits or tau_max is not None):
            full_scale = _vector(p.get("full_scale")) if bits else None
            actuator = c.Actuator(tau_max=tau_max, dac_bits=bits or None, full_scale=full_scale)
        return {
            "plant": self.plant(float(p.get("payload", 0.0))),
            "controller": ctrl,
            "encoder": encoder,
            "velocity_estimator": estimator,
            "actuator": actuator,
            "trajectory": self.trajectory(p),
            "tau_max": tau_max,
        }


def _status(meta: Mapping[str, Any]) -> str:
    reason = meta.get("stop_reason")
    return "ok" if reason is None else ("diverged" if reason == "non-finite" else "limits")


def _rows_of(
    figures: Mapping[str, Any], metas: Sequence[Mapping[str, Any]], names: Sequence[str]
) -> list[dict[str, Any]]:
    rows = []
    for i, meta in enumerate(metas):
        row: dict[str, Any] = {
            "status": _status(meta),
            "stable": meta.get("stop_reason") != "non-finite",
            "stopped_at": meta["duration"] if meta.get("stop_reason") else math.nan,
            "saturation_time": float(figures["saturation_time"][i]),
            "max_error": float(np.max(figures["max_error"][i], initial=0.0)),
            "peak_tau": float(np.max(figures["peak_tau"][i], initial=0.0)),
        }
        for key in ("peak_tau", "rms_tau", "max_error", "rms_error"):
            for j, name in enumerate(names):
                row[f"{key}.{name}"] = float(figures[key][i][j])
        rows.append(row)
    return rows


def run_sets(
    study: Study, sets: Sequence[Mapping[str, Any]], *, threads: int = 1, keep: bool = False
) -> list[dict[str, Any]]:
    """Run one batch of parameter sets: the rows of :func:`sweep` (this is a Dask task).

    The sets are checked first, as :func:`sweep` does (but a parameter that only other
    batches use is not refused here). With ``keep``, each row also holds its run's
    :class:`~pinmodel.simulate.SimulationResult` under ``"_result"`` (None for a sizing row).

    Raises:
        InputError: a set that cannot run (the message names it, by its index in ``sets``).
    """
    if study.kind == "sizing":
        _sizing_robot(study, _load(study.robot, study.allow_nonphysical))
        _Checker(study, None, _API).runs(sets, whole=False)
        return [_sizing_row(study, p) for p in sets]
    builder = _Builder(study)
    _Checker(study, builder, _API).runs(sets, whole=False)
    if not sets:
        return []
    parts = [builder.run({**study.fixed, **params}) for params in sets]
    names = list(builder.robot.joint_names)
    if not builder.closed and study.integrator != "adaptive":
        from pinmodel.batch import simulate_batch

        result = simulate_batch(
            [kw["plant"] for kw in parts],
            duration=study.duration,
            dt=study.dt,
            q0=builder.q0,
            trajectory=[kw["trajectory"] for kw in parts],
            controller=[kw["controller"] for kw in parts],
            control_dt=study.control_dt,
            integrator=study.integrator,
            encoder=[kw["encoder"] for kw in parts],
            velocity_estimator=[kw["velocity_estimator"] for kw in parts],
            actuator=[kw["actuator"] for kw in parts],
            limits=study.limits,
            record=keep,
            threads=threads,
            progress=False,
        )
        rows = _rows_of(result.figures, result.meta, names)
        return [{**row, "_result": result[k]} if keep else row for k, row in enumerate(rows)]
    from pinmodel.simulate import run_figures, simulate

    out = []
    for kw in parts:
        tau_max = kw.pop("tau_max")
        res = simulate(
            kw.pop("plant"),
            duration=study.duration, dt=study.dt, q0=builder.q0,
            control_dt=study.control_dt, integrator=study.integrator, limits=study.limits,
            progress=False, **kw,
        )  # fmt: skip
        fig = run_figures(res, tau_max)
        row = _rows_of({k: [v] for k, v in fig.items()}, [res.meta], names)[0]
        out.append({**row, "_result": res} if keep else row)
    return out


def _sizing_row(study: Study, params: Mapping[str, Any]) -> dict[str, Any]:
    """One sizing run (checked): its figures, or the physical reason it has none (a cycle the
    timing law cannot meet, a path out of the workspace). ``fits``: every motor rating the
    Delta gives is met (True) or one is not (False); None when it gives none."""
    from pinmodel.delta import sizing

    p = {**study.fixed, **params}
    delta = _load(study.robot, study.allow_nonphysical)
    payload = float(p.pop("payload", 1.0))
    try:
        result = sizing.size(delta, payload=payload, **p)
    except PinmodelError as exc:
        return {"status": f"infeasible: {exc}", "fits": False}
    ratings = delta.ratings
    checks = [
        (float(result.motor_torque_peak.max()), ratings.peak_torque),
        (float(result.motor_torque_rms.max()), ratings.rated_torque),
        (float(result.motor_speed_peak.max()), ratings.max_speed),
    ]
    given = [need <= have for need, have in checks if have is not None]
    row = {
        "status": "ok",
        "fits": all(given) if given else None,
        "period": result.cycle.period,
        "peak_g_loaded": result.cycle.peak_g[0],
        "peak_g_unloaded": result.cycle.peak_g[1],
        "peak_tau": float(result.tau_peak.max()),
        "rms_tau": float(result.tau_rms.max()),
        "motor_torque_peak": checks[0][0],
        "motor_torque_rms": checks[1][0],
        "motor_speed_peak": checks[2][0],
        "verdicts": "; ".join(result.verdicts),
    }
    for j in range(3):
        row[f"peak_tau.{j + 1}"] = float(result.tau_peak[j])
        row[f"rms_tau.{j + 1}"] = float(result.tau_rms[j])
    return row


# -- the sweep --------------------------------------------------------------------------------
def _pandas() -> Any:
    try:
        import pandas as pd  # type: ignore[import-untyped, unused-ignore]
    except ImportError:  # pragma: no cover - pandas comes with the 'sweep' extra
        raise PinmodelError(
            "the sweep's table needs pandas: pip install 'pinmodel[sweep]'"
        ) from None
    return pd


def _sets(
    study: Study,
    grid_: Mapping[str, Iterable[Any]] | None,
    sets: Iterable[Mapping[str, Any]] | None,
) -> list[dict[str, Any]]:
    if (grid_ is None) == (sets is None):
        raise InputError("give either a grid (axes of values) or a list of parameter sets")
    if grid_ is not None:
        if not isinstance(grid_, Mapping):
            raise InputError(
                "grid must be a mapping of axes (name: [values]); give a list of parameter "
                "sets as sets="
            )
        _Checker(study, None, _API).axes(grid_)
        out = grid(**grid_)
    else:
        if isinstance(sets, Mapping) or not isinstance(sets, Iterable):
            raise InputError(f"sets must be a list of parameter sets (mappings); got {sets!r}")
        out = []
        for i, s in enumerate(sets):
            if not isinstance(s, Mapping):
                raise InputError(
                    f"parameter set {i} must be a mapping of names to values; got {s!r}"
                )
            out.append(_plain(s))
            if len(out) > MAX_RUNS:
                raise InputError(
                    f"the sweep has more than {MAX_RUNS:,} parameter sets, the most a sweep "
                    "takes (pinmodel.sweep.MAX_RUNS): split it into several sweeps"
                )
    if not out:
        raise InputError("the sweep has no run: the list of parameter sets is empty")
    return out


_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")
_HOST_PORT = re.compile(r"(\[[^\]]*\]|[A-Za-z0-9_.-]+)(?::([0-9]+))?")
_CONNECT_TIMEOUT = 10  # [s] for a running scheduler to answer


def _scheduler(address: Any) -> str:
    """A Dask scheduler address, checked before any connection: ``[scheme://]host[:port]``
    (Dask's default port 8786 when none is given)."""
    expected = (
        "expected host:port or scheme://host:port, e.g. tcp://10.0.0.5:8786 (schemes: "
        f"{', '.join(_SCHEMES)}; an IPv6 host in brackets, tcp://[::1]:8786)"
    )
    if not isinstance(address, str):
        raise InputError(f"scheduler must be an address (a string), {expected}; got {address!r}")
    text = address.strip()
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme not in _SCHEMES:
        raise InputError(
            f"scheduler {address!r}: unknown scheme {scheme!r}{did_you_mean(scheme, _SCHEMES)}; "
            + expected
        )
    match = _HOST_PORT.fullmatch(rest)
    problem = "" if match else "no host:port after the scheme" if not rest else "not host:port"
    if match:
        host, port = match.groups()
        if host.startswith("["):
            try:
                ipaddress.IPv6Address(host[1:-1])
            except ValueError:
                problem = f"{host} is not an IPv6 address"
        if port is not None and not 1 <= int(port) <= 65535:
            problem = f"port {port} is not in 1..65535"
    if problem:
        raise InputError(f"scheduler {address!r} is not a Dask address ({problem}); {expected}")
    return text


def sweep(
    study: Study,
    grid: Mapping[str, Iterable[Any]] | None = None,
    *,
    sets: Iterable[Mapping[str, Any]] | None = None,
    batch_size: int = 64,
    workers: int | None = None,
    scheduler: str | None = None,
    retries: int = 2,
    threads: int = 1,
    progress: bool | None = None,
    keep_runs: bool = False,
) -> Any:
    """Run every parameter set of ``grid`` (or ``sets``) and tabulate the figures.

    Every run is checked before the first one starts (see the module docstring).

    Args:
        study: What the runs share (:class:`Study`).
        grid: Axes of values, ``{"counts_per_rev": [32000, 320000], "dac_bits": [12, 14]}``:
            every combination is a run (see :func:`grid`); an axis may not repeat a fixed
            parameter of the study.
        sets: Or an explicit list of parameter sets (mappings of :data:`PARAMETERS`; a set's
            value replaces the study's fixed one).
        batch_size: Runs stepped together (a batch, and a Dask task).
        workers: Run on a Dask ``LocalCluster`` of this many worker processes.
        scheduler: Or on a running Dask cluster at this address (``tcp://host:8786``,
            ``host:8786``; checked before connecting).
        retries: How many times Dask retries a failed task before its rows report the error.
        threads: Threads of Pinocchio's parallel dynamics within a batch.
        progress: A progress bar over the batches (default: on a terminal).
        keep_runs: Also return every run's time series (memory grows with the runs; by
            default only the figures are kept, a few numbers per run).

    Returns:
        A pandas DataFrame, one row per run in the order of the sets: ``run``, the parameters
        (a column per name used by any set; NaN where a set does not give it), ``status``
        ("ok", "diverged", "limits", "error: ..." for a Dask task that failed, or, for
        sizing, "infeasible: ..."), and the figures
        (:func:`pinmodel.batch.BatchResult.table`; sizing: ``fits``, True when the Delta's
        motor ratings are all met, None when it gives none). With ``keep_runs``: the table
        and the list of the runs' :class:`~pinmodel.simulate.SimulationResult` (None for a
        sizing study).

    Raises:
        InputError: a run that cannot run (named: its index, its parameters, the parameter,
            the value expected), a grid of more than :data:`MAX_RUNS` runs, a bad option or
            scheduler address. PinmodelError: the scheduler does not answer.
    """
    if not isinstance(study, Study):
        raise InputError(f"study must be a pinmodel.sweep.Study; got {type(study).__name__}")
    all_sets = _sets(study, grid, sets)
    origin: _Origin = getattr(sets, "origin", None) or (
        replace(_API, runs="grid ", section="the grid") if grid is not None else _API
    )
    if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
        raise InputError(f"batch_size must be a positive integer; got {batch_size!r}")
    if workers is not None and scheduler is not None:
        raise InputError("give either workers (a local Dask cluster) or a scheduler address")
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise InputError(f"workers must be a positive integer; got {workers!r}")
    if scheduler is not None:
        scheduler = _scheduler(scheduler)
    keep_runs = flag(keep_runs, "keep_runs")
    robot = _load(study.robot, study.allow_nonphysical)  # a bad robot fails here, clearly
    if study.kind == "sizing":
        _sizing_robot(study, robot)
        _Checker(study, None, origin).runs(all_sets)
    else:
        try:
            builder = _Builder(study)
        except InputError as exc:
            raise InputError(f"{origin.prefix}{exc}") from None
        _Checker(study, builder, origin).runs(all_sets)
    chunks = [all_sets[i : i + batch_size] for i in range(0, len(all_sets), batch_size)]
    if workers is None and scheduler is None:
        rows = _run_local(study, chunks, threads, progress, keep_runs)
    else:
        rows = _run_dask(study, chunks, threads, workers, scheduler, retries, progress, keep_runs)
    results = [row.pop("_result", None) for row in rows]
    table = _table(all_sets, rows)
    return (table, results) if keep_runs else table


def _sizing_robot(study: Study, robot: Any) -> None:
    if not getattr(robot, "closed_chain", False):
        raise InputError(
            f"a sizing study sizes a Delta's motors for the notes' cycle; {study.robot} is a "
            "serial robot (sweep its simulations with kind='tracking')"
        )
    if robot.kinematic_only:
        raise InputError(
            f"a sizing study needs the Delta's masses; {study.robot} has none (no [delta.mass] "
            "values)"
        )


def _bar(total: int, progress: bool | None) -> Any:
    if progress is False or (progress is None and not sys.stderr.isatty()):
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="run", leave=False)


def _run_local(
    study: Study,
    chunks: list[list[dict[str, Any]]],
    threads: int,
    progress: bool | None,
    keep: bool = False,
) -> list[dict[str, Any]]:
    bar = _bar(sum(map(len, chunks)), progress)
    rows: list[dict[str, Any]] = []
    try:
        for chunk in chunks:
            rows += run_sets(study, chunk, threads=threads, keep=keep)
            if bar is not None:
                bar.update(len(chunk))
    finally:
        if bar is not None:
            bar.close()
    return rows


def _run_dask(
    study: Study,
    chunks: list[list[dict]],
    threads: int,
    workers: int | None,
    scheduler: str | None,
    retries: int,
    progress: bool | None,
    keep: bool = False,
) -> list[dict[str, Any]]:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise PinmodelError(
            "a sweep on Dask needs dask.distributed: pip install 'pinmodel[sweep]'"
        ) from None
    cluster = None
    try:
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=f"{_CONNECT_TIMEOUT}s")
            except (OSError, TimeoutError, ValueError):
                raise PinmodelError(
                    f"cannot reach the Dask scheduler at {scheduler}: no answer within "
                    f"{_CONNECT_TIMEOUT} s (is a scheduler running there, `dask scheduler`, "
                    "and is its port open?)"
                ) from None
        else:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True,
                dashboard_address=None, silence_logs=40,
            )  # fmt: skip
            client = Client(cluster)
        with client:
            futures = [
                client.submit(
                    run_sets,
                    study,
                    chunk,
                    threads=threads,
                    keep=keep,
                    retries=retries,
                    pure=False,
                    key=f"pinmodel-sweep-{i}",
                )
                for i, chunk in enumerate(chunks)
            ]
            index = {f.key: i for i, f in enumerate(futures)}
            results: list[list[dict[str, Any]] | None] = [None] * len(chunks)
            bar = _bar(sum(map(len, chunks)), progress)
            for future in as_completed(futures):
                i = index[future.key]
                if future.status == "error":
                    failure = future.exception()
                    text = f"{type(failure).__name__}: {failure}"
                    results[i] = [
                        {"status": f"error: task failed after {retries} retries: {text}",
                         "stable": False}
                        for _ in chunks[i]
                    ]  # fmt: skip
                else:
                    results[i] = future.result()
                if bar is not None:
                    bar.update(len(chunks[i]))
            if bar is not None:
                bar.close()
    finally:
        if cluster is not None:
            cluster.close()
    return [row for part in results for row in (part or [])]


def _table(sets: list[dict[str, Any]], rows: list[dict[str, Any]]) -> Any:
    pd = _pandas()
    names: list[str] = []
    for s in sets:
        names += [k for k in s if k not in names]
    records = []
    for i, (params, row) in enumerate(zip(sets, rows, strict=True)):
        record: dict[str, Any] = {"run": i}
        for k in names:
            v = params.get(k, math.nan)
            record[k] = str(list(v)) if isinstance(v, list | tuple) else v
        record.update(row)
        records.append(record)
    return pd.DataFrame.from_records(records)


# -- configuration files ----------------------------------------------------------------------
_STUDY_KEYS = {f.name for f in fields(Study)} - {"robot", "fixed", "reference"}


def load_sweep(path: str | Path, robot: str) -> tuple[Study, list[dict[str, Any]]]:
    """Read a sweep file (TOML) for ``robot``: its ``[study]`` settings, ``[fixed]``
    parameters and either a ``[grid]`` of axes or ``[[sets]]`` of parameter sets.

    Every value that needs no robot is checked here; :func:`sweep` checks the rest (one value
    per joint, the gains, motions and plants) before its first run, and its messages name the
    file and section too.

    Raises:
        InputError: the file is missing, not TOML, or has an unknown section, setting or
            parameter, a value of the wrong kind or range, a parameter in both ``[fixed]``
            and ``[grid]`` (or ``move_time`` in ``[study]`` and a run), or a grid of more than
            :data:`MAX_RUNS` runs (the message names the file, the section, the run and the
            parameter).
    """
    import tomllib

    from pinmodel._text import read_text_file

    path = Path(path)
    text = read_text_file(path, InputError, "sweep file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    sections = ("study", "fixed", "grid", "sets")
    unknown = sorted(set(data) - set(sections))
    if unknown:
        raise InputError(
            f"{path}: unknown section {unknown[0]!r}{did_you_mean(unknown[0], sections)}; the "
            "sections are study, fixed, grid, sets"
        )
    settings = data.get("study", {})
    if not isinstance(settings, dict):
        raise InputError(f"{path}: [study] must be a table of settings")
    bad = sorted(set(settings) - _STUDY_KEYS)
    if bad:
        raise InputError(
            f"{path}: [study] has an unknown setting {bad[0]!r}{did_you_mean(bad[0], _STUDY_KEYS)}"
            "; the settings are " + ", ".join(sorted(_STUDY_KEYS))
        )
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise InputError(f"{path}: [fixed] must be a table of parameters (name = value)")
    has_grid, has_sets = "grid" in data, "sets" in data
    origin = _file_origin(path, has_grid)
    try:
        study = Study(robot=robot, **settings)
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    except TypeError as exc:
        raise InputError(f"{path}: [study]: {exc}") from None
    _Checker(study, None, origin).fixed(fixed)  # named as [fixed] (Study would say "study fixed")
    study = replace(study, fixed=fixed)
    checker = _Checker(study, None, origin)
    if has_grid == has_sets:
        raise InputError(f"{path}: give either a [grid] of axes or [[sets]] of parameters")
    if has_grid:
        axes = data["grid"]
        if not isinstance(axes, dict) or not axes:
            raise InputError(f"{path}: [grid] must be a table of axes (name = [values])")
        for name, values in axes.items():
            if not isinstance(values, list) or not values:
                raise InputError(
                    f"{path}: [grid] {name} must be a non-empty list of values; got {values!r}"
                )
        checker.axes(axes)
        try:
            sets = grid(**axes)
        except InputError as exc:
            raise InputError(f"{path}: [grid]: {exc}") from None
    else:
        sets = data["sets"]
        if not isinstance(sets, list) or not all(isinstance(s, dict) for s in sets):
            raise InputError(f"{path}: [[sets]] must be an array of tables")
        if not sets:
            raise InputError(f"{path}: [[sets]] has no set: the sweep has no run")
        if len(sets) > MAX_RUNS:
            raise InputError(
                f"{path}: [[sets]] has {len(sets):,} sets, more than the {MAX_RUNS:,} a sweep "
                "takes (pinmodel.sweep.MAX_RUNS): split it into several sweeps"
            )
    checker.runs(sets)
    runs = _Runs(sets)
    runs.origin = origin
    return study, runs


def study_settings(study: Study) -> dict[str, Any]:
    """The study as plain data (for the result file's metadata)."""
    out = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(study).items()}
    if study.reference is not None:
        out["reference"] = repr(study.reference)
    return out


# -- the plot of a study ----------------------------------------------------------------------
_FIGURE_COLUMNS = {
    "run", "status", "stable", "stopped_at", "saturation_time", "fits", "verdicts", "max_error",
    "peak_tau", "rms_tau", "period", "peak_g_loaded", "peak_g_unloaded", "motor_torque_peak",
    "motor_torque_rms", "motor_speed_peak",
}  # fmt: skip


def _numeric(column: Any) -> bool:
    """A column of numbers (not booleans, strings or the text of lists)."""
    pd = _pandas()
    return bool(
        pd.api.types.is_numeric_dtype(column.dtype) and not pd.api.types.is_bool_dtype(column.dtype)
    )


def plot_sweep(table: Any, path: str | Path | None = None, *, x: str | None = None) -> Any:
    """The study at a glance: the largest tracking error and the peak torque (a sizing
    study: the peak and RMS motor torque) against one numeric parameter ``x`` (default: the
    numeric parameter with the most values), one line per combination of the other varied
    parameters. A parameter that is not a number (a name such as ``anti_windup``, a list of
    per-joint values) is never the default ``x``: it is a category, one line per value,
    named in the legend (an explicit ``x`` may be one: its values are then categories along
    the axis). Runs that differ only by their ``seed`` are one line, their mean, with the band
    of their spread. Runs that are not ok are crosses at the top. Returns the figure; with
    ``path``, also saves it (PNG, PDF, SVG).

    Raises:
        PinmodelError: no run of the table is ok (nothing to plot; the message counts the
            statuses). InputError: ``x`` is not a column, or no numeric parameter varies.
    """
    status = table["status"].astype(str)
    ok_mask = status == "ok"
    if not ok_mask.any():
        kinds = status.str.split(":").str[0].value_counts()
        counted = ", ".join(f"{count} {kind}" for kind, count in kinds.items())
        raise PinmodelError(
            f"no run of the sweep is ok ({len(table)} runs: {counted}): nothing to plot; the "
            "table's status column says why each run failed"
        )
    params = [
        c for c in table.columns
        if c not in _FIGURE_COLUMNS and "." not in c and table[c].nunique(dropna=False) > 1
    ]  # fmt: skip
    if x is None:
        numeric = [c for c in params if c != "seed" and _numeric(table[c])]
        if not numeric:
            others = [c for c in params if c != "seed"]
            also = f" (only {', '.join(others)}: not numbers)" if others else ""
            raise InputError(
                f"the sweep varies no numeric parameter{also}: nothing to plot against; give x"
            )
        x = max(numeric, key=lambda c: table[c].nunique())
    elif x not in table.columns:
        raise InputError(
            f"no parameter {x!r} in the table{did_you_mean(x, table.columns)}; its columns "
            f"are {list(table.columns)}"
        )
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    others = [p for p in params if p not in (x, "seed")]
    if "motor_torque_peak" in table.columns:
        ys = [("motor_torque_peak", "peak motor torque [N m]"),
              ("motor_torque_rms", "RMS motor torque [N m]")]  # fmt: skip
    else:
        ys = [("max_error", "largest tracking error [rad]"), ("peak_tau", "peak torque [N m]")]
    fig, axes = plt.subplots(1, len(ys), figsize=(12, 4.2), squeeze=False)
    ok = table[ok_mask]
    groups = ok.groupby(others, dropna=False) if others else [((), ok)]
    for key, part in groups:
        key = key if isinstance(key, tuple) else (key,)
        label = ", ".join(f"{o}={v}" for o, v in zip(others, key, strict=True)) or None
        for ax, (col, _) in zip(axes[0], ys, strict=True):
            stats = part.groupby(x)[col].agg(["mean", "min", "max"]).sort_index()
            (line,) = ax.plot(stats.index, stats["mean"], marker="o", ms=3, label=label)
            if (stats["max"] > stats["min"]).any():
                ax.fill_between(stats.index, stats["min"], stats["max"], alpha=0.2,
                                color=line.get_color())  # fmt: skip
    bad = table[~ok_mask]
    for ax, (col, name) in zip(axes[0], ys, strict=True):
        ax.set_xlabel(x)
        ax.set_ylabel(name)
        values = ok[col].to_numpy(dtype=float)
        if values.size and np.nanmin(values) > 0:
            ax.set_yscale("log")
        xs = _as_floats(table[x]) if _numeric(table[x]) else None
        if xs is not None and np.nanmin(xs) > 0 and np.nanmax(xs) >= 10 * np.nanmin(xs):
            ax.set_xscale("log")
        if len(bad):
            top = float(np.nanmax(values)) if values.size else 1.0
            ax.plot(bad[x], [top] * len(bad), "rx", label=f"not ok ({len(bad)})")
        ax.grid(alpha=0.3)
    _, labels = axes[0, -1].get_legend_handles_labels()
    if labels:
        title = f"one line per {', '.join(others)}" if others else None
        axes[0, -1].legend(
            fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), title=title,
            title_fontsize=7,
        )  # fmt: skip
    seeds = f", {table['seed'].nunique()} seeds each" if "seed" in params else ""
    fig.suptitle(f"sweep of {len(table)} runs{seeds}")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def _as_floats(column: Any) -> FloatArray | None:
    """A column's values as floats, or None when they are not numbers."""
    try:
        return np.asarray(column, dtype=np.float64)
    except (TypeError, ValueError):
        return None
