# PYTHON_ARGCOMPLETE_OK (argcomplete's marker: shell completion of the pinmodel command)
"""The ``pinmodel`` command: ``dh2urdf``, ``urdf2dh``, ``info``, ``check``, ``simulate``,
``sweep``, ``view``, ``completion``.

Shell completion (commands, options, choices, library robot names, files): ``eval
"$(pinmodel completion bash)"`` in ``~/.bashrc`` (``zsh``, ``fish`` likewise), through
argcomplete.

``main(argv)`` returns the exit code, so tests call it in-process. A :class:`PinmodelError`
becomes one line on stderr; a traceback means a bug. Exit codes (:data:`EXIT_CODES`):

* 0: done;
* 1: ``check`` found a quantity out of tolerance;
* 2: an error (bad input, unreadable model, unwritable output): one line on stderr;
* 3: ``simulate`` stopped on a non-finite state (the partial result is written);
* 4: ``simulate --limits stop`` stopped at a joint limit (the partial result is written);
* 5: ``sweep``: no run succeeded (the table, with each run's error, is written);
* 130: interrupted (Ctrl-C); no file is left half-written.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from pinmodel import __version__
from pinmodel.control import DEFAULT_GAIN_RULE
from pinmodel.errors import PinmodelError, PinmodelWarning, did_you_mean

__all__ = ["EXIT_CODES", "main"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


EXIT_OK, EXIT_CHECK_FAILED, EXIT_ERROR, EXIT_DIVERGED, EXIT_LIMITS = (0, 1, 2, 3, 4)
EXIT_RUNS_FAILED, EXIT_INTERRUPTED = (5, 130)
EXIT_CODES = {
    EXIT_OK: "done",
    EXIT_CHECK_FAILED: "check: a quantity out of tolerance",
    EXIT_ERROR: "an error (one line on stderr)",
    EXIT_DIVERGED: "simulate: stopped on a non-finite state (partial result written)",
    EXIT_LIMITS: "simulate --limits stop: stopped at a joint limit (partial result written)",
    EXIT_RUNS_FAILED: "sweep: no run succeeded (the table of their errors is written)",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C)",
}


def _epilog(codes: Sequence[int]) -> str:
    return "exit codes:\n" + "\n".join(f"  {c:<4d} {EXIT_CODES[c]}" for c in codes)


def _non_negative_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {value}")
    return value


def _positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


def _cmd_info(args: argparse.Namespace) -> int:
    from pinmodel._describe import describe_delta, describe_model, describe_table
    from pinmodel.library import resolve_robot
    from pinmodel.robot import Robot

    spec = resolve_robot(args.robot, allow_nonphysical=args.allow_nonphysical)
    if spec.kind == "delta":
        print(describe_delta(spec.delta))
        return 0
    robot = Robot.from_spec(spec)  # validated and loaded, as every command does
    if spec.kind == "dh":
        print(describe_table(spec.table))
        print("")
        print("the model built from it:")
    print(describe_model(robot))
    return 0


def _cmd_dh2urdf(args: argparse.Namespace) -> int:
    from pinmodel.dh import load_dh
    from pinmodel.urdf import dh_to_urdf, urdf_to_string, write_urdf
    from pinmodel.urdf.verify import dh_urdf_kinematics_error

    out = _output(args, (".urdf", ".xml"), "dh2urdf writes URDF as")
    table = load_dh(args.table, allow_nonphysical=args.allow_nonphysical)
    text = urdf_to_string(dh_to_urdf(table))
    error = None if args.no_verify else dh_urdf_kinematics_error(table, text)
    if out is None:
        sys.stdout.write(text)
    else:
        write_urdf(text, out, force=args.force)
        check = "" if error is None else f"; kinematics match the DH table to {error:.1e}"
        print(
            f"wrote {out} ({table.n} joints, {table.convention.value} DH{check})", file=sys.stderr
        )
    return 0


def _cmd_symbolic(args: argparse.Namespace) -> int:
    from pinmodel import symbolic  # a missing SymPy is one PinmodelError line
    from pinmodel._files import atomic_output
    from pinmodel.dh import load_dh

    fmt = _symbolic_format(args)
    out = _output(args, _SYMBOLIC_SUFFIXES[fmt], f"symbolic writes {fmt} as")
    table = load_dh(args.table, allow_nonphysical=args.allow_nonphysical)
    what = [w.strip() for w in args.what.split(",") if w.strip()]
    choices = _SYMBOLIC_WHAT
    for w in what:
        if w not in choices:
            raise PinmodelError(
                f"--what: unknown quantity {w!r}{did_you_mean(w, choices)}; choose from "
                f"{', '.join(choices)}"
            )
    if not what:
        raise PinmodelError(f"--what: give one or more of {', '.join(choices)}")
    if "base" in what and fmt in ("python", "c"):
        raise PinmodelError("--what base: the base parameters print as text or --latex, not code")
    model = symbolic.derive(table, _parse_symbols(args.symbols), simplify=args.simplify)
    text = _symbolic_text(model, what, fmt)
    if out is None:
        sys.stdout.write(text)
    else:
        with atomic_output(out, force=args.force) as tmp:
            tmp.write_text(text, encoding="utf-8")
        print(f"wrote {out} ({', '.join(what)} of {table.name}, {fmt})", file=sys.stderr)
    return 0


_SYMBOLIC_SUFFIXES = {
    "text": (".txt",),
    "latex": (".tex",),
    "python": (".py",),
    "c": (".c", ".h"),
}


def _symbolic_format(args: argparse.Namespace) -> str:
    """text, latex, python or c: from --latex/--python/--c, else from -o's suffix (arm.c is
    C); a flag and a suffix that disagree are refused by the output check."""
    if args.latex or args.python or args.c:
        return "latex" if args.latex else "python" if args.python else "c"
    if args.output not in (None, "-"):
        suffix = Path(args.output).suffix.lower()
        for fmt, suffixes in _SYMBOLIC_SUFFIXES.items():
            if suffix in suffixes:
                return fmt
    return "text"


def _output(args: argparse.Namespace, suffixes: tuple[str, ...], what: str) -> Path | None:
    """The -o file of a command that writes one kind of file, checked before any work (None:
    standard output): a regular file with one of ``suffixes``, or a FIFO or a device."""
    if args.output in (None, "-"):
        return None
    return _file_output(args, suffixes, what)


def _file_output(args: argparse.Namespace, suffixes: tuple[str, ...], what: str) -> Path:
    """The -o file of a command that writes a file only (not standard output), checked."""
    from pinmodel._files import check_output, check_suffix

    if args.output == "-":
        raise PinmodelError(f"-o -: {what} {' or '.join(suffixes)} file, not standard output")
    if not Path(args.output).is_dir():  # a directory: check_output says so
        check_suffix(args.output, suffixes, what)
    return check_output(args.output, args.force)


def _parse_symbols(text: str | None) -> Any:
    """``--symbols``: ``dynamic``, ``a1,a2,m1`` or ``a1=l1,cx1=-l1/2`` (names or NAME=EXPR)."""
    if text is None:
        return None
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise PinmodelError("--symbols: give parameter names, e.g. --symbols a1,a2,m1")
    if len(items) == 1 and items[0] in ("dynamic", "kinematic", "all"):
        return items[0]
    out: dict[str, str] = {}
    for item in items:
        name, eq, expr = item.partition("=")
        out[name.strip()] = expr.strip() if eq else name.strip()
        if eq and not expr.strip():
            raise PinmodelError(f"--symbols {item!r}: expected NAME or NAME=EXPRESSION")
    return out


def _symbolic_text(model: Any, what: list[str], fmt: str) -> str:
    if fmt == "python":
        return str(model.to_python(what))
    if fmt == "c":
        return str(model.to_c(what))
    if fmt == "latex":
        parts = [model.to_latex(w) for w in what if w != "base"]
        if "base" in what:
            from pinmodel.symbolic._display import latex

            base = model.base_parameters()
            parts.append(r"\beta = " + latex(base.beta))
        return "\n\n".join(parts) + "\n"
    lines = [f"# {model.table.name}: {model!r}"]
    for w in what:
        if w == "base":
            base = model.base_parameters()
            lines.append(f"# base parameters ({len(base.names)} of {len(model.pi_names)}):")
            for name, beta, value in zip(base.names, base.beta, base.values, strict=True):
                lines.append(f"beta[{name}] = {beta} = {value}")
            lines.append(f"# not identifiable on their own: {', '.join(base.dropped)}")
            continue
        M = model.quantity(w)
        for r in range(M.rows):
            for c in range(M.cols):
                index = f"{r + 1}" if M.cols == 1 else f"{r + 1}, {c + 1}"
                lines.append(f"{w}[{index}] = {M[r, c]}")
        if w == "Y":
            for name, value in zip(model.pi_names, model.pi, strict=True):
                lines.append(f"pi[{name}] = {value}")
    return "\n".join(lines) + "\n"


def _parse_locks(items: list[str] | None) -> dict[str, float]:
    """``--lock JOINT[=VALUE]`` options as {joint: value} (value an expression, default 0)."""
    from pinmodel.dh.expr import ExpressionError, parse_expression

    out = {}
    for item in items or ():
        name, _, value = item.partition("=")
        if not name:
            raise PinmodelError(f"--lock {item!r}: expected JOINT or JOINT=VALUE")
        try:
            out[name] = parse_expression(value, angle=True) if value else 0.0
        except ExpressionError as exc:
            raise PinmodelError(f"--lock {item!r}: {exc}") from None
    return out


def _bullets(items: Sequence[str], width: int = 94) -> list[str]:
    import textwrap

    out = []
    for item in items:
        out += textwrap.wrap(item, width, initial_indent="  - ", subsequent_indent="    ")
    return out


def _cmd_urdf2dh(args: argparse.Namespace) -> int:
    from pinmodel.dh.urdf2dh import STATED_CHOICES, convert
    from pinmodel.dh.writer import dumps_dh, write_dh
    from pinmodel.robot import Robot

    out = _output(args, (".toml",), "urdf2dh writes a DH table as")
    result = convert(
        args.robot,
        args.convention,
        ee=args.ee,
        locked=_parse_locks(args.lock),
        allow_nonphysical=args.allow_nonphysical,
    )
    table = result.table
    comments = [
        f"{table.name}: {table.convention.value} DH table written by pinmodel urdf2dh from",
        f"  {table.source.removeprefix('converted from ').removesuffix(' by pinmodel urdf2dh')}",
        "Meshes and visuals are not part of a DH table: pinmodel dh2urdf of this file draws",
        "generated geometry. Angles in rad, lengths in m; each inertia about its link's centre",
        "of mass, in the link's DH frame.",
        "",
        "Choices where the geometry leaves one free:",
        *_bullets(STATED_CHOICES[table.convention.value]),
    ]
    if result.notes:
        comments += ["", "Met in this robot:", *_bullets(result.notes)]
    error = None
    if not args.no_verify:  # the table's robot against the URDF's, at random configurations
        import numpy as np

        urdf_robot = result.robot
        dh_robot = Robot.from_dh(table, allow_nonphysical=args.allow_nonphysical)
        Q = urdf_robot.random_q(20, np.random.default_rng(0))
        error = max(
            float(np.abs(urdf_robot.fk(Q) - dh_robot.fk(Q)).max()),
            float(np.abs(urdf_robot.J(Q) - dh_robot.J(Q)).max()),
        )
    if out is None:
        sys.stdout.write(dumps_dh(table, comments))
    else:
        write_dh(table, out, comments=comments, force=args.force)
        check = "" if error is None else f"; T_b^e and J match the URDF to {error:.1e}"
        print(
            f"wrote {out} ({table.n} joints, {table.convention.value} DH{check})", file=sys.stderr
        )
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from pinmodel.check import cross_validate, load_pair
    from pinmodel.library import resolve_robot

    spec = resolve_robot(args.robot, allow_nonphysical=args.allow_nonphysical)
    if spec.kind == "delta":
        from pinmodel.delta.check import check_delta

        delta_report = check_delta(spec.delta, samples=args.samples, seed=args.seed)
        print(delta_report.table())
        return 0 if delta_report.ok else 1
    facade, reference = load_pair(spec)
    if facade.locked:
        held = ", ".join(f"{name} = {value:g}" for name, value in facade.locked.items())
        print(
            f"checked the chain to the end effector {facade.ee} ({facade.n} joints); held and "
            f"left out: {held}"
        )
    report = cross_validate(facade, reference, samples=args.samples, seed=args.seed)
    print(report.table())
    return 0 if report.ok else 1


def _vector(text: str | None, n: int, what: str, named: Any = None) -> np.ndarray | None:
    """A comma-separated list of n numbers or angle expressions ("pi/2", "30 deg"), or the name
    of one of the robot's ``named`` configurations ("qn")."""
    from pinmodel.dh.expr import ExpressionError, parse_expression

    if text is None:
        return None
    if named and text.strip() in named:
        return np.array(named[text.strip()], dtype=np.float64)
    if named and text.strip().isidentifier() and text.strip() != "pi":
        raise PinmodelError(
            f"{what}: {text.strip()!r} is not one of the robot's configurations"
            f"{did_you_mean(text.strip(), named)}: {', '.join(named)}"
        )
    parts = [p.strip() for p in text.split(",")]
    if len(parts) == 1 and n > 1:
        parts = parts * n
    if len(parts) != n:
        raise PinmodelError(f"{what}: expected {n} comma-separated values, got {len(parts)}")
    try:
        return np.array([parse_expression(p, angle=True) for p in parts])
    except ExpressionError as exc:
        raise PinmodelError(f"{what}: {exc}") from None


def _plot_target(plot: str | None, force: bool) -> Path | None:
    """The --plot file, checked before any work: writable, and a format matplotlib writes."""
    if plot is None:
        return None
    from pinmodel._files import check_output

    path = check_output(plot, force)
    suffix = path.suffix.lower().lstrip(".")
    if not suffix:
        raise PinmodelError(f"--plot {plot}: give a file suffix for the format, e.g. .png")
    from matplotlib.figure import Figure

    formats = Figure().canvas.get_supported_filetypes()
    if suffix not in formats:
        raise PinmodelError(
            f"--plot {plot}: format {suffix!r} is not supported; use one of "
            + ", ".join(sorted(formats))
        )
    return path


def _gains(args: argparse.Namespace, robot: Any, q0: np.ndarray, n: int) -> tuple[Any, str]:
    """(Kp, Ki, Kd) of --controller from --kp/--ki/--kd, each missing one from
    control.default_gains; and the line that says which gains were used."""
    from pinmodel import control

    law = _LAW[args.controller]
    given = {k: _vector(getattr(args, k), n, f"--{k}") for k in ("kp", "ki", "kd")}
    gains = None
    if any(given[k] is None for k in ("kp", "kd") + (("ki",) if law == "pid" else ())):
        control_dt = args.control_dt if args.control_dt is not None else args.dt
        gains = control.default_gains(robot, q0, law, control_dt, bandwidth=args.bandwidth)
    Kp = given["kp"] if given["kp"] is not None else gains.Kp  # type: ignore[union-attr]
    Kd = given["kd"] if given["kd"] is not None else gains.Kd  # type: ignore[union-attr]
    Ki = given["ki"] if given["ki"] is not None else (gains.Ki if gains is not None else 0.0)
    fmt = lambda x: np.array2string(np.broadcast_to(x, (n,)), precision=4, separator=", ")  # noqa: E731
    if gains is None:
        source = "given"
    else:
        rule = gains.describe().split(": Kp")[0].replace(f"{law} gains, ", "")
        named = [f"--{k}" for k in ("kp", "ki", "kd") if given[k] is not None]
        source = ("; ".join(named) + " given, the others: " if named else "from the robot: ") + rule
    line = f"  {args.controller} gains ({source}): Kp {fmt(Kp)}, Kd {fmt(Kd)}"
    if law == "pid":
        line += f", Ki {fmt(Ki)}"
    return (Kp, Ki, Kd), line


_LAW = {"pid": "pid", "pd-gravity": "pd", "computed-torque": "computed-torque"}


def _cmd_simulate(args: argparse.Namespace) -> int:
    import time

    from pinmodel import control, trajectory
    from pinmodel._files import atomic_output
    from pinmodel.simulate import simulate

    out = _file_output(args, (".npz",), "simulate writes its result as NumPy's")
    plot = _plot_target(args.plot, args.force)
    from pinmodel.library import resolve_robot
    from pinmodel.robot import Robot

    spec = resolve_robot(args.robot, allow_nonphysical=args.allow_nonphysical)
    robot: Any = spec.delta if spec.kind == "delta" else Robot.from_spec(spec)
    closed = spec.kind == "delta"
    n = robot.n
    named = getattr(robot, "configurations", None)
    q0 = _vector(args.q0, n, "--q0", named)
    if q0 is None:
        q0 = robot.home() if closed else np.zeros(n)
    q1 = _vector(args.q1, n, "--q1", named)
    q1 = q0 if q1 is None else q1
    if closed:  # before the gains, which need B(q0): a q0 or q1 that cannot be assembled
        robot.check_assembly(q0, "--q0")
        robot.check_assembly(q1, "--q1")
    move = args.move_time if args.move_time is not None else args.duration
    ref: trajectory.JointTrajectory
    if args.trajectory == "hold":
        ref = trajectory.Cubic(q0, q0, move)
    elif args.trajectory == "cubic":
        ref = trajectory.Cubic(q0, q1, move)
    elif args.trajectory == "quintic":
        ref = trajectory.Quintic(q0, q1, move)
    else:
        v_max = _vector(args.v_max, n, "--v-max")
        a_max = _vector(args.a_max, n, "--a-max")
        if v_max is None or a_max is None:
            raise PinmodelError("--trajectory trapezoidal needs --v-max and --a-max")
        ref = trajectory.Trapezoidal(q0, q1, v_max, a_max)
    tau_max = _vector(args.tau_max, n, "--tau-max")
    ctrl: Any = None
    gains_line = ""
    if args.controller != "none":
        if robot.kinematic_only:
            raise PinmodelError(f"{robot.name}: the model has no mass; nothing to simulate")
        (kp, ki, kd), gains_line = _gains(args, robot, q0, n)
    if args.controller == "pid":
        ff_model = (
            robot if not args.model_payload else control.with_payload(robot, args.model_payload)
        )
        ff: Any = None
        if args.feedforward == "gravity":
            ff = control.gravity_feedforward(ff_model, desired=True)
            gains_line += ", plus gravity feed-forward g(q_d)"
        elif args.feedforward == "inverse-dynamics":
            ff = control.inverse_dynamics_feedforward(ff_model)
            gains_line += ", plus inverse-dynamics feed-forward B(q_d) qdd_d + n(q_d, qd_d)"
        ctrl = control.PID(kp, ki, kd, tau_max=tau_max, feedforward=ff, n=n)
    elif args.controller == "pd-gravity":
        ctrl = control.PDGravity(robot, kp, kd)
    elif args.controller == "computed-torque":
        model = robot if not args.model_payload else control.with_payload(robot, args.model_payload)
        ctrl = control.ComputedTorque(model, kp, kd)
    if closed:
        plant = robot.plant(payload=args.payload)
    else:
        plant = robot if not args.payload else control.with_payload(robot, args.payload)
    encoder = (
        control.Encoder(args.encoder_cpr, noise_std=args.encoder_noise, seed=args.seed)
        if args.encoder_cpr is not None
        else None
    )
    estimator = (
        control.VelocityEstimator(cutoff_hz=args.velocity_cutoff)
        if args.encoder_cpr is not None
        else None
    )
    # Saturation and DAC quantisation of the commanded torque (the PID also saturates its own
    # output, for its anti-windup).
    actuator = (
        control.Actuator(tau_max=tau_max, dac_bits=args.dac_bits)
        if args.dac_bits is not None or tau_max is not None
        else None
    )
    t0 = time.perf_counter()
    result = simulate(
        plant,
        duration=args.duration,
        dt=args.dt,
        q0=q0,
        trajectory=ref,
        controller=ctrl,
        control_dt=args.control_dt,
        integrator=args.integrator,
        encoder=encoder,
        velocity_estimator=estimator,
        actuator=actuator,
        limits=args.limits,
    )
    wall = time.perf_counter() - t0
    result.meta["title"] = f"{robot.name}: {args.trajectory} under {args.controller}"
    # Both files are written under temporary names and renamed at the end: a failure leaves
    # nothing behind.
    with atomic_output(out, force=args.force) as tmp_npz:
        result.save(tmp_npz, force=True)
        if plot is not None:
            with atomic_output(plot, force=args.force) as tmp_plot:
                result.plot(tmp_plot)
    err = np.abs(result.error).max(axis=0)
    peak = np.abs(result.tau).max(axis=0)
    print(
        f"simulated {result.t[-1]:.3f} s of {robot.name} in {wall:.2f} s "
        f"({args.integrator}, dt = {args.dt:g} s)"
    )
    if gains_line:
        print(gains_line)
    if closed:
        print(f"  largest loop-closure error {result.meta['loop_residual_max']:.3g} m")
    print("  joint   max |e| [rad]   peak |tau|")
    for j in range(n):
        print(f"  {robot.joint_names[j]:<8s} {err[j]:12.3e} {peak[j]:12.4g}")
    if result.meta["stopped"]:
        print(f"  stopped: {result.meta['stopped']}")
    for event in result.meta["limit_events"]:
        print(f"  limit: {event['joint']} at t = {event['t']:.4g} s")
    written = f"wrote {out}" + (f" and {plot}" if plot else "")
    reason = result.meta.get("stop_reason")
    if reason is None:
        print(written)
        return EXIT_OK
    print(f"{written} (partial: stopped at t = {result.t[-1]:.6g} s)")
    print(f"pinmodel simulate: stopped early: {result.meta['stopped']}", file=sys.stderr)
    return EXIT_DIVERGED if reason == "non-finite" else EXIT_LIMITS


def _cmd_sweep(args: argparse.Namespace) -> int:
    import json
    import time

    from pinmodel import sweep as sw
    from pinmodel._files import atomic_output

    out = _file_output(args, (".parquet", ".csv"), "sweep writes its table as")
    suffix = ".parquet" if out.suffix.lower() == ".parquet" else ".csv"  # a FIFO: CSV
    plot = _plot_target(args.plot, args.force)
    if suffix == ".parquet":
        try:
            import pyarrow  # type: ignore[import-untyped, unused-ignore]  # noqa: F401
        except ImportError:
            raise PinmodelError(
                "writing .parquet needs pyarrow: pip install 'pinmodel[sweep]', or write .csv"
            ) from None
    study, sets = sw.load_sweep(args.config, args.robot)
    if args.allow_nonphysical:
        import dataclasses

        study = dataclasses.replace(study, allow_nonphysical=True)
    t0 = time.perf_counter()
    table = sw.sweep(
        study,
        sets=sets,
        batch_size=args.batch_size,
        workers=args.workers,
        scheduler=args.scheduler,
        threads=args.threads,
    )
    wall = time.perf_counter() - t0
    table.attrs["pinmodel_study"] = json.dumps(sw.study_settings(study))
    with atomic_output(out, force=args.force) as tmp:  # the table first: a plot never loses it
        if suffix == ".parquet":
            table.to_parquet(tmp, index=False)
        else:
            table.to_csv(tmp, index=False)
    where = (
        f"{args.workers} Dask workers" if args.workers
        else (f"Dask at {args.scheduler}" if args.scheduler else "this process")
    )  # fmt: skip
    status = table["status"].astype(str)
    ok = int((status == "ok").sum())
    print(f"swept {len(table)} runs of {study.robot} ({study.kind}) in {wall:.2f} s on {where}")
    print(f"  ok {ok}, not ok {len(table) - ok}")
    for text, count in status[status != "ok"].value_counts().head(5).items():
        print(f"  {count} x {text}")
    print(f"wrote {out}")
    if plot is not None:
        try:
            with atomic_output(plot, force=args.force) as tmp_plot:
                sw.plot_sweep(table, tmp_plot)
        except PinmodelError as exc:
            raise PinmodelError(f"--plot {plot}: {exc} (the table is written: {out})") from None
        print(f"wrote {plot}")
    if ok == 0:
        print(f"pinmodel sweep: no run succeeded ({len(table)} runs)", file=sys.stderr)
        return EXIT_RUNS_FAILED
    return EXIT_OK


def _cmd_view(args: argparse.Namespace) -> int:
    from pinmodel.viewer._cli import run_view

    return run_view(args, _vector)


def _add_allow_nonphysical(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--allow-nonphysical",
        action="store_true",
        help="load link inertias that are not positive semi-definite or break the triangle "
        "inequality (published data as published), with a warning naming each; refused "
        "by default",
    )


_PYTHON_SHOWWARNING = warnings.showwarning


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: Any = None,
    line: str | None = None,
) -> None:
    """pinmodel's own warnings as one line on stderr, the others as Python shows them."""
    if issubclass(category, PinmodelWarning):
        print(f"pinmodel: warning: {message}", file=sys.stderr)
    else:  # pragma: no cover - another library's warning
        _PYTHON_SHOWWARNING(message, category, filename, lineno, file, line)


class _Parser(argparse.ArgumentParser):
    """argparse with the command's one-line errors: ``pinmodel CMD: error: ...`` and exit 2
    (``--help`` for the usage)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_ERROR, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The ``pinmodel`` command's parser, with its subcommands (the CLI reference is generated
    from it)."""
    from pinmodel.library import ROBOT_NAMES_HELP

    parser = _Parser(
        prog="pinmodel",
        description="Robot modelling in the notation of Siciliano et al. (2009), on Pinocchio.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=_epilog(sorted(EXIT_CODES)),
    )
    parser.add_argument("--version", action="version", version=f"pinmodel {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("dh2urdf", help="convert a DH table to URDF")
    p.add_argument("table", help="DH table file (.toml) or library robot name, e.g. puma560")
    p.add_argument("-o", "--output", help="output URDF file (default: standard output)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument(
        "--no-verify",
        action="store_true",
        help="skip loading the URDF in Pinocchio to compare its kinematics with the table",
    )
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_dh2urdf)

    p = sub.add_parser("urdf2dh", help="convert the serial chain of a URDF to a DH table")
    p.add_argument("robot", help=f"a URDF file or example:NAME. {ROBOT_NAMES_HELP}")
    p.add_argument(
        "--convention", choices=("standard", "modified"), default="standard",
        help="DH convention (default: standard)",
    )  # fmt: skip
    p.add_argument("--ee", help="end-effector frame (default: the robot's)")
    p.add_argument(
        "--lock", action="append", metavar="JOINT[=VALUE]",
        help="hold a joint off the chain at a value (rad or m, default 0), repeatable",
    )  # fmt: skip
    p.add_argument("-o", "--output", help="output table (.toml; default: standard output)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument(
        "--no-verify", action="store_true",
        help="skip comparing the table's T_b^e and J with the URDF's",
    )  # fmt: skip
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_urdf2dh)

    p = sub.add_parser(
        "check",
        help="cross-validate the Pinocchio facade against the NumPy reference and the book's "
        "identities",
    )
    p.add_argument(
        "robot",
        nargs="?",
        default="puma560",
        help=f"{ROBOT_NAMES_HELP} Default: puma560.",
    )
    p.add_argument(
        "--samples",
        type=_positive_int,
        default=100,
        help="random configurations, streamed in chunks (memory stays flat; default 100)",
    )
    p.add_argument("--seed", type=_non_negative_int, default=0, help="random seed >= 0 (default 0)")
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser(
        "simulate",
        help="simulate the robot under a controller along a joint trajectory",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=_gain_epilog() + "\n\n" + _epilog((0, 2, 3, 4, 130)),
    )
    p.add_argument("robot", help=ROBOT_NAMES_HELP)
    p.add_argument(
        "--trajectory",
        choices=("hold", "cubic", "quintic", "trapezoidal"),
        default="quintic",
        help="reference from --q0 to --q1: hold (stay at q0), cubic or quintic polynomial in "
        "--move-time (book sec. 4.2.1), trapezoidal velocity profile within --v-max and --a-max "
        "(default quintic)",
    )
    p.add_argument(
        "--q0",
        help="start configuration, comma-separated (angles: 0.5, pi/4, 30 deg), or the name of "
        "one of the robot's configurations (qn, home; pinmodel info lists them); default: "
        "zeros (a Delta: the centre of its workspace)",
    )
    p.add_argument("--q1", help="goal configuration, as --q0 (default: q0)")
    p.add_argument(
        "--move-time", type=float, help="duration of the motion [s] (default: --duration)"
    )
    p.add_argument("--v-max", help="trapezoidal: velocity limits [rad/s]")
    p.add_argument("--a-max", help="trapezoidal: acceleration limits [rad/s^2]")
    p.add_argument(
        "--controller",
        choices=("pid", "pd-gravity", "computed-torque", "none"),
        default="computed-torque",
        help="control law: pid (independent-joint PID, book sec. 8.3), pd-gravity (PD plus "
        "g(q), sec. 8.5.1), computed-torque (inverse dynamics on the model, sec. 8.5.2), none "
        "(zero torque: the robot falls) (default computed-torque)",
    )
    p.add_argument(
        "--kp",
        help="proportional gain(s): [N m/rad] for pid and pd-gravity, [1/s^2] for "
        "computed-torque (default: from the robot, below)",
    )
    p.add_argument(
        "--kd",
        help="derivative gain(s): [N m s/rad], or [1/s] for computed-torque (default: below)",
    )
    p.add_argument("--ki", help="integral gain(s) of pid [N m/(rad s)] (default: below)")
    p.add_argument(
        "--bandwidth",
        type=float,
        default=DEFAULT_GAIN_RULE.bandwidth,
        help="closed-loop pole omega of the default gains [rad/s] "
        f"(default {DEFAULT_GAIN_RULE.bandwidth:g} rad/s)",
    )
    p.add_argument(
        "--feedforward",
        choices=("gravity", "inverse-dynamics", "none"),
        default="gravity",
        help="pid: add the gravity torque g(q_d) of the reference (book sec. 8.3; default "
        "gravity); inverse-dynamics: the whole torque of the reference on the model, "
        "B(q_d) qdd_d + n(q_d, qd_d) (sec. 8.4, with --model-payload); none: PID alone, "
        "which sags under gravity until the integral catches up",
    )
    p.add_argument("--tau-max", help="torque saturation [N m] (default: none)")
    p.add_argument(
        "--dac-bits", type=_positive_int, help="torque command quantisation [bits] (default: none)"
    )
    p.add_argument(
        "--encoder-cpr",
        type=_positive_int,
        help="encoder counts per revolution (default: exact positions)",
    )
    p.add_argument(
        "--encoder-noise", type=float, default=0.0, help="encoder noise std [rad] (default 0)"
    )
    p.add_argument(
        "--velocity-cutoff", type=float, help="velocity estimate low-pass [Hz] (default: none)"
    )
    p.add_argument(
        "--payload", type=float, default=0.0, help="payload of the plant [kg] (default 0)"
    )
    p.add_argument(
        "--model-payload",
        type=float,
        default=0.0,
        help="payload in the controller's model (computed-torque, and the PID's "
        "inverse-dynamics feed-forward) [kg] (default 0)",
    )
    p.add_argument("--duration", type=float, required=True, help="simulated time [s]")
    p.add_argument("--dt", type=float, default=1e-3, help="integration step [s] (default 1e-3)")
    p.add_argument("--control-dt", type=float, help="control period [s] (default: dt)")
    p.add_argument(
        "--integrator",
        choices=("rk4", "euler", "adaptive"),
        default="rk4",
        help="rk4, semi-implicit euler, or adaptive RK45 (default rk4)",
    )
    p.add_argument(
        "--limits",
        choices=("report", "clamp", "stop"),
        default="report",
        help="at a joint limit: report it, clamp the joint, or stop (exit 4) (default report)",
    )
    p.add_argument(
        "--seed",
        type=_non_negative_int,
        default=0,
        help="seed >= 0 of the encoder noise (default 0)",
    )
    p.add_argument("-o", "--output", required=True, help="result file (.npz)")
    p.add_argument("--plot", help="torque and error plot (.png, .pdf, .svg)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser(
        "sweep",
        help="run a grid of simulations (or Delta sizings) and tabulate their figures",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=_sweep_epilog() + "\n\n" + _epilog((0, 2, 5, 130)),
    )
    p.add_argument("robot", help=ROBOT_NAMES_HELP)
    p.add_argument("--config", required=True, help="sweep file (.toml): [study], [fixed], [grid]")
    p.add_argument("-o", "--output", required=True, help="result table (.parquet or .csv)")
    p.add_argument("--plot", help="plot of the study (.png, .pdf, .svg)")
    p.add_argument(
        "--batch-size", type=_positive_int, default=64,
        help="runs stepped together, and runs per Dask task (default 64)",
    )  # fmt: skip
    p.add_argument(
        "--workers", type=_positive_int,
        help="run on a local Dask cluster of this many worker processes (default: in process)",
    )  # fmt: skip
    p.add_argument("--scheduler", help="run on a running Dask cluster, e.g. tcp://host:8786")
    p.add_argument(
        "--threads", type=_positive_int, default=1,
        help="threads of Pinocchio's parallel dynamics per batch (default 1)",
    )  # fmt: skip
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser(
        "view", help="show the robot in the browser (meshcat, served on 127.0.0.1 only)"
    )
    p.add_argument("robot", help=ROBOT_NAMES_HELP)
    p.add_argument(
        "--q",
        help="configuration, comma-separated (angles: 0.5, pi/4, 30 deg), or the name of one of "
        "the robot's configurations (qn, home; pinmodel info lists them); default: zeros",
    )
    p.add_argument("--frames", action="store_true", help="draw the DH (or joint) frames")
    p.add_argument("--path", action="store_true", help="draw the end-effector path of --trajectory")
    p.add_argument(
        "--ellipsoid", choices=("velocity", "force"), help="draw a manipulability ellipsoid at q"
    )
    p.add_argument("--trajectory", help="play the joint trajectory of a `simulate` result (.npz)")
    p.add_argument(
        "--any-robot",
        action="store_true",
        help="play a --trajectory recorded on another robot with as many joints",
    )
    p.add_argument("--speed", type=float, default=1.0, help="playback speed (default 1)")
    p.add_argument("--loop", action="store_true", help="repeat the trajectory")
    p.add_argument("--html", help="write a self-contained HTML animation and exit (no server)")
    p.add_argument("--force", action="store_true", help="overwrite an existing --html file")
    p.add_argument(
        "--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1; others warn)"
    )
    p.add_argument("--port", type=int, help="TCP port (default: a free one)")
    p.add_argument(
        "--allow-host",
        action="append",
        metavar="NAME",
        help="accept this Host-header name too (with a non-loopback --host)",
    )
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument(
        "--duration-s",
        type=float,
        help="serve this many seconds, then exit (default: until Ctrl-C)",
    )
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_view)

    p = sub.add_parser(
        "symbolic",
        help="closed forms of a DH table: T, J, B, C, g, the regressor (text, LaTeX, NumPy, C)",
        description="Derive the closed forms of a DH table exactly (SymPy; the 'symbolic' "
        "extra),\nin the book's notation (c_12 = cos(q1 + q2)); entries indexed from 1.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n"
        "  pinmodel symbolic two_link_planar --what B,C,g\n"
        "  pinmodel symbolic two_link_lagrange --symbols a1=l1,a2=l2,m1,m2,cx1=-l1/2 --latex\n"
        "  pinmodel symbolic puma560 --what B,C,g --c -o puma560_dynamics.c\n"
        "parameter names: a1, alpha1, d1 (revolute) or theta1 (prismatic), offset1; m1, cx1,\n"
        "cy1, cz1 (centre of mass in DH frame 1), Ixx1 ... Izz1 (about it), Im1, kr1, Fv1, Fs1;\n"
        "g0 (gravity's magnitude along its direction)",
    )
    p.add_argument("table", help="DH table file (.toml) or library robot name, e.g. puma560")
    p.add_argument(
        "--what", default="B,C,g",
        help="comma-separated: T, J, J_A, B, C, g, tau, Y (with pi), base (base parameters); "
        "default B,C,g",
    )  # fmt: skip
    p.add_argument(
        "--symbols",
        help="parameters kept as symbols: dynamic, kinematic, all, or names and NAME=EXPR "
        "(a1,m2,cx1=-l1/2); default: every parameter a number",
    )
    form = p.add_mutually_exclusive_group()
    form.add_argument("--latex", action="store_true", help="LaTeX, as the book prints it")
    form.add_argument("--python", action="store_true", help="a NumPy module, vectorised")
    form.add_argument("--c", action="store_true", help="C99 functions")
    p.add_argument(
        "--simplify", choices=("trig", "full", "none"), default="trig",
        help="trig: exact canonical forms (default); full: then SymPy's simplify (slow); none",
    )  # fmt: skip
    p.add_argument("-o", "--output", help="output file (default: standard output)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_symbolic)

    p = sub.add_parser("info", help="print joints, DH rows, masses and limits of a robot")
    p.add_argument("robot", help=ROBOT_NAMES_HELP)
    _add_allow_nonphysical(p)
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser(
        "completion",
        help="print the shell code of tab completion for pinmodel",
        description="Tab completion of commands, options, choices and robot names: add\n"
        '  eval "$(pinmodel completion bash)"\n'
        "to ~/.bashrc (zsh: ~/.zshrc; fish: pinmodel completion fish | source).",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("shell", choices=("bash", "zsh", "fish"), help="the shell")
    p.set_defaults(func=_cmd_completion)
    completers = {"robot": _complete_robot, "table": _complete_table, "config": _complete_config,
                  "what": _complete_what}  # fmt: skip
    for command, action in _arguments(parser):
        completer = completers.get(action.dest)
        if action.dest == "trajectory" and command == "view":
            completer = _complete_npz  # a simulate result, not a trajectory kind
        if completer is not None:
            action.completer = completer  # type: ignore[attr-defined]
    return parser


def _arguments(parser: argparse.ArgumentParser) -> list[tuple[str, argparse.Action]]:
    """(command, argument) of every subcommand's arguments."""
    found = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for command, sub in action.choices.items():
                found += [(command, a) for a in sub._actions]
    return found


def _complete_files(prefix: str, suffixes: tuple[str, ...]) -> list[str]:
    """The files with one of ``suffixes`` and the directories that start with ``prefix``."""
    names = []
    folder, _slash, stem = prefix.rpartition("/")
    base = Path(folder or ".")
    if base.is_dir():
        for entry in sorted(base.iterdir()):
            if entry.name.startswith(stem) and (entry.is_dir() or entry.suffix.lower() in suffixes):
                text = f"{folder}/{entry.name}" if folder else entry.name
                names.append(text + "/" if entry.is_dir() else text)
    return names


def _complete_robot(prefix: str, **kwargs: Any) -> list[str]:
    """Robot names for shell completion: library tables and Deltas, example:NAME, and the
    .toml and .urdf files and directories that start with ``prefix``."""
    from pinmodel.library import EXAMPLE_ROBOTS, delta_names, dh_names

    names = [*dh_names(), *delta_names(), *(f"example:{e}" for e in EXAMPLE_ROBOTS)]
    names += _complete_files(prefix, (".toml", ".urdf"))
    return [name for name in names if name.startswith(prefix)]


def _complete_table(prefix: str, **kwargs: Any) -> list[str]:
    """DH tables for shell completion (dh2urdf, symbolic): library tables and .toml files."""
    from pinmodel.library import dh_names

    names = [*dh_names(), *_complete_files(prefix, (".toml",))]
    return [name for name in names if name.startswith(prefix)]


def _complete_config(prefix: str, **kwargs: Any) -> list[str]:
    """Sweep files: .toml files and directories."""
    return _complete_files(prefix, (".toml",))


def _complete_npz(prefix: str, **kwargs: Any) -> list[str]:
    """Simulation results: .npz files and directories."""
    return _complete_files(prefix, (".npz",))


def _complete_what(prefix: str, **kwargs: Any) -> list[str]:
    """``--what`` of symbolic: the quantities, the last of a comma-separated list completed
    (``B,C,`` offers ``B,C,g``, ``B,C,tau``, ...), none twice."""
    head, _comma, last = prefix.rpartition(",")
    given = set(head.split(",")) if head else set()
    start = f"{head}," if head else ""
    return [start + q for q in _SYMBOLIC_WHAT if q.startswith(last) and q not in given]


_SYMBOLIC_WHAT = ("T", "J", "J_A", "B", "C", "g", "tau", "Y", "base")
"""symbolic's --what choices (pinmodel.symbolic.QUANTITIES and base; SymPy is not imported to
complete them)."""


def _cmd_completion(args: argparse.Namespace) -> int:
    import argcomplete

    print(argcomplete.shellcode(["pinmodel"], shell=args.shell), end="")
    return 0


def _gain_epilog() -> str:
    """The default gains of ``simulate``, from the table the code uses (DEFAULT_GAIN_RULE)."""
    rule = DEFAULT_GAIN_RULE
    w = rule.bandwidth
    return (
        "default gains (for each of --kp, --ki, --kd not given): every closed-loop pole of\n"
        f"each joint at -omega, omega = --bandwidth (default {w:g} rad/s = {w / (2 * math.pi):.3g}"
        " Hz), placed\n"
        "on b_i = B_ii(q0) (rotors included) and lowered so that k omega kappa dt_c <= "
        f"{rule.margin:g}\n"
        "(kappa = lambda_max(B^-1 diag b) at q0, dt_c = --control-dt; the gains used are\n"
        "printed):\n"
        "  pid              Kp = 3 b omega^2 [N m/rad], Ki = b omega^3 [N m/(rad s)],\n"
        "                   Kd = 3 b omega [N m s/rad] (k = 3), plus g(q_d) (--feedforward)\n"
        "  pd-gravity       Kp = b omega^2 [N m/rad], Kd = 2 b omega [N m s/rad] (k = 2),\n"
        "                   plus g(q)\n"
        f"  computed-torque  Kp = omega^2 = {w * w:g} [1/s^2], Kd = 2 omega = {2 * w:g} [1/s]"
        " (kappa = 1)\n"
        "a fixed step is refused when the plant's fastest friction mode lambda_max(B^-1 F_v)\n"
        f"times --dt exceeds {rule.plant_margin_rk4:g} (rk4) or {rule.plant_margin_euler:g}"
        " (euler): lower --dt or use --integrator adaptive"
    )


def _sweep_epilog() -> str:
    """The sweep file's sections and parameters, from the tables the code uses."""
    from pinmodel import sweep as sw

    study = ", ".join(sorted(sw._STUDY_KEYS))
    lines = [
        "sweep file (TOML):",
        f"  [study]   shared settings: {study}",
        "  [fixed]   parameters every run takes",
        "  [grid]    axes, name = [values]: every combination is a run",
        "  [[sets]]  or one table of parameters per run",
        "parameters of a tracking study:",
        *(f"  {k:<16} {v}" for k, v in sw.PARAMETERS.items()),
        'parameters of a sizing study (kind = "sizing", a Delta):',
        *(f"  {k:<16} {v}" for k, v in sw.SIZING_PARAMETERS.items()),
        "example:",
        "  [study]",
        "  duration = 2.0",
        "  q1 = [0.5, -0.3, 0.4, 0.2, -0.2, 0.3]",
        "  [fixed]",
        "  tau_max = 150.0",
        "  [grid]",
        "  counts_per_rev = [32000, 320000]",
        "  dac_bits = [12, 14]",
        "  bandwidth = [10.0, 20.0]",
    ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``pinmodel`` command; returns the exit code (see :data:`EXIT_CODES`)."""
    parser = build_parser()
    if "_ARGCOMPLETE" in os.environ:  # a shell asks for completions: answer and exit
        import argcomplete

        argcomplete.autocomplete(parser)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a bad option: already printed
        return exc.code if isinstance(exc.code, int) else EXIT_ERROR
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            code = int(args.func(args))
            sys.stdout.flush()  # a full disk or a closed pipe shows here, not at exit
            return code
    except PinmodelError as exc:
        print(f"pinmodel {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print(f"pinmodel {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # standard output: a closed pipe, a full disk (files: OutputError)
        _detach_stdout()
        reason = "closed pipe" if isinstance(exc, BrokenPipeError) else exc.strerror or exc
        print(
            f"pinmodel {args.command}: error: cannot write to standard output: {reason}",
            file=sys.stderr,
        )
        return EXIT_ERROR


def _detach_stdout() -> None:
    """Point the standard output's descriptor at /dev/null, so that the interpreter's flush at
    exit does not fail a second time (with a traceback) on what could not be written."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # replaced by a test's capture: nothing to do
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
