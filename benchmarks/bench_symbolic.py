"""Symbolic closed forms and their generated code (issue 14), with the anchors in the same run.

Tables: the two- and three-link planar arms, the anthropomorphic arm and the anthropomorphic
arm with spherical wrist (6 joints), each given a generic body on every link (``with_bodies``:
mass, centre of mass, full inertia tensor with products of inertia, motor and friction, fixed
seed; the three-link arm in a vertical plane, as the two-link one, so that g is not zero), and
the library's PUMA 560 with its own dynamics.

1. Derivation time of ``pinmodel.symbolic``: a fresh ``derive`` (default ``simplify="trig"``),
   then T, J, B, C, g in turn (each timed; the later ones reuse what the earlier derived), and
   Y (the regressor) and tau each from a fresh ``derive``. Targets: the two- and three-link
   arms under 10 s each; the arm with spherical wrist and the PUMA 560 under 5 minutes each.
2. The anchor, roboticstoolbox-python's symbolic mode on the same tables (a DHRobot built from
   the same DH numbers and link dynamics, ``symbolic=True``, joint variables
   ``spatialmath.base.symbolic.symbol``): fkine (T), jacob0 (J), B from n calls of ``rne``
   (q symbolic, qd = 0, qdd = e_j, no gravity), C from the Christoffel symbols read off
   n (n + 1) / 2 calls of ``rne`` (qd = e_j and e_j + e_k, no friction), g = ``rne``(q, 0, 0)
   and the full ``rne``(q, qd, qdd); and whether rtb's own ``inertia``, ``coriolis`` and
   ``gravload`` take a symbolic q (limit 60 s each). rtb's expressions are not simplified (it
   does not simplify). Each operation runs in a forked process with a time limit ("> limit" when it
   does not finish). Where it finishes, its expression is evaluated at one random
   configuration and compared with the pinmodel facade (Pinocchio): the largest difference.
   The sizes of the expressions (nodes of the expression tree, what printing writes out) of
   both libraries are printed next to each other.
3. Generated code against the facade, per configuration: the NumPy functions of B, C, g
   (``numpy_function``) for one configuration and for a (N, n) batch in one call, and the C
   functions of ``to_c`` (``cc -O2 -shared -fPIC``, ctypes; one call through ctypes with the
   pointers prepared once, and a batch through a C driver loop added to the generated file),
   against ``Robot.B(q)``, ``Robot.C(q, qd)``, ``Robot.g(q)`` per call and per batch call.
   Ratios facade / generated (> 1: the generated code is faster), and the largest difference
   of each generated function from the facade over the batch.

4. Agreement on the large tables: T, J, J_A, B, C, g, tau and Y pi of the generated code
   against the facade at 20 random states (largest error relative to the largest entry, the
   issue's bar is 1e-12), on the PUMA 560 and the UR5 of the library (their own dynamics), the
   arm with spherical wrist with bodies, and the Panda (7 joints, modified DH); with the time
   of T..g and of the regressor's exact (polynomial) form. ``--accuracy`` runs this section
   alone.

Usage: ``python benchmarks/bench_symbolic.py [--quick] [--accuracy] [--limit S] [--json PATH]``
(``--quick``: rtb limit 30 s, batches of 1,000, shorter timing loops; ``--limit``: the rtb
limit in seconds, default 300).
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import json
import math
import multiprocessing as mp
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import pinmodel
from _timing import best
from pinmodel.dh import Convention, DHTable, Friction, Motor
from pinmodel.inertia import MassProperties
from pinmodel.robot import Robot

SIMPLE = ("T", "J", "B", "C", "g")
TARGETS = {2: 10.0, 3: 10.0, 6: 300.0}  # [s] for T, J, B, C, g with the default simplification
RTB_OPS = ("T", "J", "B", "C", "g", "tau")
RTB_NATIVE = ("inertia", "coriolis", "gravload")
NATIVE_LIMIT = 60.0  # [s] rtb's inertia, coriolis, gravload: whether they take a symbolic q


# -- tables ------------------------------------------------------------------------------------
def _rotation(gen: np.random.Generator) -> np.ndarray:
    """A random rotation (QR of a Gaussian matrix, det +1)."""
    Q, R = np.linalg.qr(gen.standard_normal((3, 3)))
    Q = Q @ np.diag(np.sign(np.diag(R)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def with_bodies(table: DHTable, seed: int) -> DHTable:
    """``table`` with a generic body on every link: mass, centre of mass off every axis, a full
    inertia tensor about the centre of mass (principal moments within the triangle inequality,
    rotated by a random rotation: every product of inertia non-zero), a motor and symmetric
    friction."""
    gen = np.random.default_rng(seed)
    rows = []
    for row in table.rows:
        moments = gen.uniform(0.02, 0.3, 3)
        lo, hi = abs(moments[0] - moments[1]), moments[0] + moments[1]
        moments[2] = gen.uniform(lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo))
        R = _rotation(gen)
        body = MassProperties(
            gen.uniform(0.5, 5.0), gen.uniform(-0.25, 0.25, 3), R @ np.diag(moments) @ R.T
        )
        motor = Motor(gen.uniform(5e-5, 5e-4), gen.uniform(10.0, 100.0))
        friction = Friction(gen.uniform(0.1, 2.0), gen.uniform(0.1, 2.0))
        rows.append(dataclasses.replace(row, inertial=body, motor=motor, friction=friction))
    return dataclasses.replace(table, rows=tuple(rows))


def tables() -> list[tuple[str, DHTable]]:
    out = []
    for k, name in enumerate(
        ("two_link_planar", "three_link_planar", "anthropomorphic_arm", "anthropomorphic_wrist")
    ):
        table = with_bodies(pinmodel.load_dh(name), seed=100 + k)
        if name == "three_link_planar":  # in a vertical plane, as two_link_planar (else g = 0)
            table = dataclasses.replace(table, gravity=np.array([0.0, -9.81, 0.0]))
        out.append((name + "+", table))
    out.append(("puma560", pinmodel.load_dh("puma560")))
    return out


# -- timing and expressions --------------------------------------------------------------------
def per_call(fn: Callable[[], Any], budget: float, repeat: int = 3) -> float:
    """The time of one call [s]: loops of K calls (K so that a loop lasts about ``budget``
    seconds), the best of ``repeat`` loops, divided by K."""
    t0 = time.perf_counter()
    fn()
    once = max(time.perf_counter() - t0, 1e-7)
    K = max(1, min(100_000, int(budget / once)))

    def loop() -> None:
        for _ in range(K):
            fn()

    return best(loop, repeat) / K


def _post_order(exprs: list[Any]) -> list[Any]:
    """The distinct subexpressions of ``exprs``, children before parents (no recursion: the
    expressions of rtb are deep)."""
    seen: set[Any] = set()
    order: list[Any] = []
    for root in exprs:
        if root in seen:
            continue
        stack = [(root, False)]
        while stack:
            e, ready = stack.pop()
            if ready:
                if e not in seen:
                    seen.add(e)
                    order.append(e)
                continue
            if e in seen:
                continue
            stack.append((e, True))
            stack.extend((a, False) for a in e.args if a not in seen)
    return order


def tree_size(exprs: list[Any]) -> int:
    """Nodes of the expression trees (shared subexpressions counted each time they occur, as
    printing writes them out)."""
    import sympy

    exprs = [sympy.sympify(e) for e in exprs]
    size: dict[Any, int] = {}
    for e in _post_order(exprs):
        size[e] = 1 + sum(size[a] for a in e.args)
    return sum(size[e] for e in exprs)


def evaluate(exprs: list[Any], values: dict[str, float]) -> np.ndarray:
    """Floats of sympy expressions, each distinct subexpression evaluated once (``values``:
    symbol name -> number)."""
    import sympy

    exprs = [sympy.sympify(e) for e in exprs]
    funcs = {sympy.sin: math.sin, sympy.cos: math.cos, sympy.tan: math.tan,
             sympy.Abs: abs, sympy.sign: lambda x: float(np.sign(x))}  # fmt: skip
    val: dict[Any, float] = {}
    for e in _post_order(exprs):
        if e.is_Symbol:
            val[e] = values[e.name]
        elif e.is_Number or e.is_NumberSymbol:
            val[e] = float(e)
        elif e.is_Add:
            val[e] = math.fsum(val[a] for a in e.args)
        elif e.is_Mul:
            val[e] = math.prod(val[a] for a in e.args)
        elif e.is_Pow:
            val[e] = val[e.args[0]] ** val[e.args[1]]
        elif e.func in funcs:
            val[e] = funcs[e.func](val[e.args[0]])
        else:
            val[e] = float(e.func(*(sympy.Float(val[a]) for a in e.args)))
    return np.array([val[e] for e in exprs])


# -- 1. pinmodel.symbolic ----------------------------------------------------------------------
def derive_times(table: DHTable) -> dict[str, Any]:
    from pinmodel.symbolic import derive

    out: dict[str, Any] = {}
    t0 = time.perf_counter()
    model = derive(table, progress=False)
    for what in SIMPLE:
        t = time.perf_counter()
        getattr(model, what)
        out[what] = time.perf_counter() - t
    out["T..g"] = time.perf_counter() - t0
    for what in ("Y", "tau"):
        t = time.perf_counter()
        getattr(derive(table, progress=False), what)
        out[what] = time.perf_counter() - t
    out["size"] = {what: tree_size(list(getattr(model, what))) for what in (*SIMPLE, "tau")}
    out["model"] = model
    return out


# -- 2. roboticstoolbox-python -----------------------------------------------------------------
def rtb_robot(table: DHTable) -> Any:
    """The table as an rtb DHRobot: the same a, alpha, d (theta), offset, base, tool and gravity;
    per link m, r (the centre of mass in DH frame i), I (about the centre of mass, frame i's
    axes), Jm = I_m and G = k_r (rne adds G^2 Jm qdd, pinmodel k_r^2 I_m on B's diagonal), and
    friction referred to the motor as rtb holds it: B = F_v / G^2 and Tc = [F_s+, -F_s-] / |G|
    (rtb's friction is G^2 B qd + |G| Tc)."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    kinds = {
        (Convention.STANDARD, True): rtb.RevoluteDH,
        (Convention.STANDARD, False): rtb.PrismaticDH,
        (Convention.MODIFIED, True): rtb.RevoluteMDH,
        (Convention.MODIFIED, False): rtb.PrismaticMDH,
    }
    links = []
    for row in table.rows:
        kw: dict[str, Any] = {"a": row.a, "alpha": row.alpha, "offset": row.offset}
        kw["qlim"] = [row.joint_limits.lower, row.joint_limits.upper]
        if row.is_revolute:
            kw["d"] = row.d
        else:
            kw["theta"] = row.theta
        body = row.inertial
        if body is not None:
            kw.update(m=body.mass, r=list(body.com), I=np.array(body.inertia))
        G = row.motor.gear_ratio if row.motor is not None else 1.0
        if row.motor is not None:
            kw.update(Jm=row.motor.rotor_inertia, G=G)
        fr = row.friction
        if fr is not None:
            kw.update(B=fr.viscous / G**2,
                      Tc=[fr.coulomb_positive / abs(G), -fr.coulomb_negative / abs(G)])  # fmt: skip
        links.append(kinds[table.convention, row.is_revolute](**kw))
    return rtb.DHRobot(
        links,
        name=table.name,
        base=SE3(np.array(table.T_base), check=False),
        tool=SE3(np.array(table.T_tool), check=False),
        gravity=list(table.gravity),
        symbolic=True,
    )


def _rtb_compute(robot: Any, op: str) -> list[Any]:
    """One symbolic quantity of rtb, its entries row-major."""
    import spatialmath.base.symbolic as sym

    n = robot.n
    q = sym.symbol(f"q1:{n + 1}")
    qd = sym.symbol(f"qd1:{n + 1}")
    qdd = sym.symbol(f"qdd1:{n + 1}")
    z = np.zeros(n)
    e = np.eye(n)
    if op == "T":
        return list(np.asarray(robot.fkine(q).A).ravel())
    if op == "J":
        return list(np.asarray(robot.jacob0(q)).ravel())
    if op == "B":
        cols = [robot.rne(q, z, e[j], gravity=[0, 0, 0]) for j in range(n)]
        return [cols[c][r] for r in range(n) for c in range(n)]
    if op == "C":
        # tau_i(qd) = sum_jk c_ijk qd_j qd_k, c_ijk = c_ikj: c_ijj = tau_i(e_j) and
        # c_ijk = (tau_i(e_j + e_k) - tau_i(e_j) - tau_i(e_k)) / 2; C_ij = sum_k c_ijk qd_k
        bare = robot.nofriction(True, True)
        h = [bare.rne(q, e[j], z, gravity=[0, 0, 0]) for j in range(n)]
        c = {}
        for j in range(n):
            c[j, j] = h[j]
            for k in range(j + 1, n):
                pair = bare.rne(q, e[j] + e[k], z, gravity=[0, 0, 0])
                c[j, k] = c[k, j] = (pair - h[j] - h[k]) / 2
        return [sum(c[j, k][i] * qd[k] for k in range(n)) for i in range(n) for j in range(n)]
    if op == "g":
        return list(robot.rne(q, z, z))
    if op == "tau":
        return list(robot.rne(q, qd, qdd))
    if op == "inertia":
        return list(np.asarray(robot.inertia(q)).ravel())
    if op == "coriolis":
        return list(np.asarray(robot.coriolis(q, qd)).ravel())
    if op == "gravload":
        return list(np.asarray(robot.gravload(q)).ravel())
    raise ValueError(op)


def _rtb_worker(conn: Any, table: DHTable, op: str, point: dict[str, float],
                expected: dict[str, np.ndarray]) -> None:  # fmt: skip
    try:
        robot = rtb_robot(table)
        t0 = time.perf_counter()
        entries = _rtb_compute(robot, op)
        conn.send(("done", time.perf_counter() - t0))
        got = evaluate(entries, point)
        check = {}
        for key, want in expected.items():
            diff = float(np.abs(got - want.ravel()).max())
            check[key] = (diff, float(np.abs(want).max()))
        conn.send(("check", check, tree_size(entries)))
    except Exception as exc:  # reported, not raised: rtb's own errors are results here
        conn.send(("error", f"{type(exc).__name__}: {exc}"[:120]))


def run_rtb(table: DHTable, op: str, point: dict[str, float], expected: dict[str, np.ndarray],
            limit: float) -> dict[str, Any]:  # fmt: skip
    """One rtb operation in a forked process: its time, or ``None`` past ``limit``; its
    agreement with ``expected`` and its size, when it finishes (within another ``limit``)."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_rtb_worker, args=(child, table, op, point, expected))
    proc.start()
    child.close()
    out: dict[str, Any] = {"time": None, "error": None, "check": None, "size": None}
    try:
        if not parent.poll(limit):
            return out
        msg = parent.recv()
        if msg[0] == "error":
            out["error"] = msg[1]
            return out
        out["time"] = msg[1]
        if parent.poll(max(limit, 60.0)):
            msg = parent.recv()
            if msg[0] == "check":
                out["check"], out["size"] = msg[1], msg[2]
            else:
                out["error"] = "check: " + msg[1]
        return out
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        parent.close()


def facade_point(table: DHTable, robot: Robot, seed: int) -> tuple[dict[str, float], dict]:
    """One random state and the facade's quantities there (rtb's names)."""
    gen = np.random.default_rng(seed)
    n = table.n
    q = robot.random_q(seed=gen)
    qd, qdd = gen.standard_normal(n), gen.standard_normal(n)
    point = {f"q{i + 1}": q[i] for i in range(n)}
    point.update({f"qd{i + 1}": qd[i] for i in range(n)})
    point.update({f"qdd{i + 1}": qdd[i] for i in range(n)})
    B, C, g = robot.B(q), robot.C(q, qd), robot.g(q)
    Fv = np.array([row.friction.viscous if row.friction else 0.0 for row in table.rows])
    expected = {
        "T": {"T": robot.fk(q)},
        "J": {"J": robot.J(q)},
        "B": {"B": B},
        "C": {"C": C},
        "g": {"g": g},
        # rtb's symbolic rne drops Coulomb friction: against both
        "tau": {
            "tau": B @ qdd + C @ qd + g + Fv * qd,
            "tau_full": robot.inverse_dynamics(q, qd, qdd),
        },
        "inertia": {"B": B},
        "coriolis": {"C": C},
        "gravload": {"g": g},
    }
    return point, expected


# -- 3. generated code -------------------------------------------------------------------------
_DRIVER = """
void bench_B(long N, const double *q, double *out)
{{ for (long k = 0; k < N; ++k) {p}_B(q + k * {n}, out + k * {nn}); }}
void bench_C(long N, const double *q, const double *qd, double *out)
{{ for (long k = 0; k < N; ++k) {p}_C(q + k * {n}, qd + k * {n}, out + k * {nn}); }}
void bench_g(long N, const double *q, double *out)
{{ for (long k = 0; k < N; ++k) {p}_g(q + k * {n}, out + k * {n}); }}
"""


def bench_codegen(table: DHTable, model: Any, robot: Robot, N: int, budget: float,
                  tmp: Path) -> dict[str, Any]:  # fmt: skip
    n = table.n
    gen = np.random.default_rng(7)
    Q = robot.random_q(N, seed=gen)
    QD = gen.standard_normal((N, n))
    q, qd = Q[0].copy(), QD[0].copy()
    out: dict[str, Any] = {}
    t0 = time.perf_counter()
    fn = {w: model.numpy_function(w) for w in ("B", "C", "g")}
    out["numpy_gen"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    prefix = f"pinmodel_{table.name}"
    source = model.to_c(["B", "C", "g"]) + _DRIVER.format(p=prefix, n=n, nn=n * n)
    out["c_gen"] = time.perf_counter() - t0
    c_file, so = tmp / f"{table.name}.c", tmp / f"lib{table.name}.so"
    c_file.write_text(source)
    t0 = time.perf_counter()
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", str(so), str(c_file), "-lm"],
                   check=True)  # fmt: skip
    out["cc"] = time.perf_counter() - t0
    out["c_lines"] = source.count("\n")
    lib = ctypes.CDLL(str(so))
    vp, lg = ctypes.c_void_p, ctypes.c_long
    shapes = {"B": (n, n), "C": (n, n), "g": (n,)}
    args = {"B": (q,), "C": (q, qd), "g": (q,)}
    batch = {"B": (Q,), "C": (Q, QD), "g": (Q,)}
    facade = {"B": robot.B, "C": robot.C, "g": robot.g}
    for what in ("B", "C", "g"):
        one_c = getattr(lib, f"{prefix}_{what}")
        one_c.argtypes = [vp] * (len(args[what]) + 1)
        one_c.restype = None
        many_c = getattr(lib, f"bench_{what}")
        many_c.argtypes = [lg] + [vp] * (len(args[what]) + 1)
        many_c.restype = None
        res = np.empty(shapes[what])
        res_N = np.empty((N, *shapes[what]))
        ptrs = [a.ctypes.data for a in args[what]] + [res.ctypes.data]
        ptrs_N = [a.ctypes.data for a in batch[what]] + [res_N.ctypes.data]
        f_np, f_pm, a1, aN = fn[what], facade[what], args[what], batch[what]
        row = {
            "facade_call": per_call(lambda f=f_pm, a=a1: f(*a), budget),
            "numpy_call": per_call(lambda f=f_np, a=a1: f(*a), budget),
            "c_call": per_call(lambda f=one_c, p=ptrs: f(*p), budget),
            "facade_batch": best(lambda f=f_pm, a=aN: f(*a), 5) / N,
            "numpy_batch": best(lambda f=f_np, a=aN: f(*a), 5) / N,
            "c_batch": best(lambda f=many_c, p=ptrs_N: f(N, *p), 5) / N,
        }
        want = f_pm(*aN)
        scale = max(1.0, float(np.abs(want).max()))
        many_c(N, *ptrs_N)
        row["numpy_diff"] = float(np.abs(f_np(*aN) - want).max()) / scale
        row["c_diff"] = float(np.abs(res_N - want).max()) / scale
        out[what] = row
    return out


# -- printing ----------------------------------------------------------------------------------
def _s(x: float | None, limit: float | None = None) -> str:
    if x is None:
        return f"> {limit:g}" if limit is not None else "-"
    return f"{x:.3g}" if x < 1000 else f"{x:.0f}"


def _cell(r: dict[str, Any], limit: float) -> str:
    """An rtb operation's time, "error" or "> limit"."""
    if r["time"] is not None:
        return _s(r["time"])
    return "error" if r["error"] else f"> {limit:g}"


def print_derivations(results: list[dict[str, Any]], limit: float) -> None:
    print("\n1-2. Derivation time [s]: pinmodel.symbolic (fresh derive, simplify='trig'; T, J, B,"
          " C, g in turn, Y and tau\n     each from a fresh derive) and rtb's symbolic mode "
          f"(forked process each, limit {limit:g} s)")  # fmt: skip
    head = ("table", "n", "", *SIMPLE, "T..g", "target", "Y", "tau")
    widths = (22, 2, 8, 7, 7, 7, 7, 7, 7, 7, 7, 7)
    print(" ".join(f"{h:>{w}}" if i else f"{h:<{w}}" for i, (h, w) in
                   enumerate(zip(head, widths, strict=True))))  # fmt: skip
    for res in results:
        pm, rt = res["pinmodel"], res["rtb"]
        target = TARGETS.get(res["n"])
        met = "" if target is None else ("<" if pm["T..g"] < target else "MISSED ") + f"{target:g}"
        cells = [f"{res['label']:<22}", f"{res['n']:>2}", f"{'pinmodel':>8}"]
        cells += [f"{_s(pm[w]):>7}" for w in SIMPLE]
        cells += [f"{_s(pm['T..g']):>7}", f"{met:>7}", f"{_s(pm['Y']):>7}", f"{_s(pm['tau']):>7}"]
        print(" ".join(cells))
        rtb_times = [rt[w]["time"] for w in SIMPLE]
        total = None if any(t is None for t in rtb_times) else sum(rtb_times)
        cells = [" " * 22, "  ", f"{'rtb':>8}"]
        cells += [f"{_cell(rt[w], limit):>7}" for w in SIMPLE]
        if total is None and not any(rt[w]["error"] for w in SIMPLE):
            at_least = f"> {sum(t or limit for t in rtb_times):.0f}"
        else:
            at_least = _s(total) if total is not None else "-"
        cells += [f"{at_least:>7}", f"{'':>7}", f"{'n/a':>7}"]
        cells += [f"{_cell(rt['tau'], limit):>7}"]
        print(" ".join(cells))
        ratio = []
        for w in (*SIMPLE, "T..g", "", "", "tau"):
            t_rtb = total if w == "T..g" else rt[w]["time"] if w else None
            if t_rtb is not None:
                ratio.append(f"{t_rtb / pm[w]:.3g}x")
            elif w and not rt.get(w, {}).get("error"):
                bound = sum(rt[v]["time"] or limit for v in SIMPLE) if w == "T..g" else limit
                ratio.append(f">{bound / pm[w]:.3g}x")
            else:
                ratio.append("")
        print(" ".join([" " * 22, "  ", f"{'rtb/pm':>8}", *(f"{r:>7}" for r in ratio)]))
    cap = min(limit, NATIVE_LIMIT)
    print(f"\nrtb's own dynamics functions with a symbolic q (limit {cap:g} s):")
    for res in results:
        rt = res["rtb"]
        parts = []
        for w in RTB_NATIVE:
            r = rt[w]
            if r["time"] is not None:
                parts.append(f"{w}(): ok in {_s(r['time'])} s")
            else:
                parts.append(f"{w}(): " + (r["error"] or f"> {min(limit, NATIVE_LIMIT):g} s"))
        print(f"  {res['label']:<22} " + "; ".join(parts))
    print("\nrtb's symbolic results against the facade at one random state: largest |difference|"
          " (scale = largest |entry|)")  # fmt: skip
    for res in results:
        rt = res["rtb"]
        parts = []
        for w in RTB_OPS:
            r = rt[w]
            if r["check"] is None:
                parts.append(f"{w}: " + ("error" if r["error"] else "-"))
                continue
            for key, (diff, scale) in r["check"].items():
                label = "tau (facade with Coulomb)" if key == "tau_full" else key
                parts.append(f"{label}: {diff:.2g} ({scale:.2g})")
        print(f"  {res['label']:<22} " + ", ".join(parts))
    print("\nExpression size, nodes of the expression trees (pinmodel / rtb):")
    for res in results:
        pm, rt = res["pinmodel"]["size"], res["rtb"]
        parts = []
        for w in (*SIMPLE, "tau"):
            other = rt[w]["size"]
            parts.append(f"{w} {pm[w]:,} / " + (f"{other:,}" if other else "-"))
        print(f"  {res['label']:<22} " + ", ".join(parts))


def print_codegen(results: list[dict[str, Any]], N: int) -> None:
    print(f"\n3. Generated code against the facade, us per configuration (batch: N = {N:,} "
          "in one call); ratio = facade / generated")  # fmt: skip
    head = ("table", "", "facade", "numpy", "C", "ratio np", "ratio C", "facade", "numpy", "C",
            "ratio np", "ratio C", "diff np", "diff C")  # fmt: skip
    widths = (22, 2, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8)
    print(" " * 25 + f"{'--- one call ---':^44}  {'--- batch ---':^44}")
    print(" ".join(f"{h:>{w}}" if i else f"{h:<{w}}" for i, (h, w) in
                   enumerate(zip(head, widths, strict=True))))  # fmt: skip
    for res in results:
        cg = res["codegen"]
        for what in ("B", "C", "g"):
            r = cg[what]
            us = {k: r[k] * 1e6 for k in r if not k.endswith("diff")}
            cells = [f"{res['label'] if what == 'B' else '':<22}", f"{what:>2}"]
            cells += [f"{us['facade_call']:8.2f}", f"{us['numpy_call']:8.2f}",
                      f"{us['c_call']:8.3f}", f"{r['facade_call'] / r['numpy_call']:8.2f}",
                      f"{r['facade_call'] / r['c_call']:8.2f}", f"{us['facade_batch']:8.3f}",
                      f"{us['numpy_batch']:8.3f}", f"{us['c_batch']:8.3f}",
                      f"{r['facade_batch'] / r['numpy_batch']:8.2f}",
                      f"{r['facade_batch'] / r['c_batch']:8.2f}", f"{r['numpy_diff']:8.1e}",
                      f"{r['c_diff']:8.1e}"]  # fmt: skip
            print(" ".join(cells))
    print("\nCode generation [s]: numpy_function (B, C, g), to_c (B, C, g), cc -O2 (lines of C)")
    for res in results:
        cg = res["codegen"]
        print(f"  {res['label']:<22} {cg['numpy_gen']:7.2f} {cg['c_gen']:7.2f} {cg['cc']:7.2f} "
              f"({cg['c_lines']:,} lines)")  # fmt: skip


def accuracy(states: int = 20) -> list[dict[str, Any]]:
    """Section 4: the generated code of every quantity against the facade on the large tables."""
    from pinmodel.symbolic import derive

    big = [
        ("puma560", pinmodel.load_dh("puma560")),
        ("ur5", pinmodel.load_dh("ur5")),
        ("anthropomorphic_wrist+", with_bodies(pinmodel.load_dh("anthropomorphic_wrist"), 5)),
        ("panda (modified DH, 7)", pinmodel.load_dh("panda")),
    ]
    out = []
    for label, table in big:
        t0 = time.perf_counter()
        model = derive(table, progress=False)
        for what in ("T", "J", "B", "C", "g"):
            getattr(model, what)
        t1 = time.perf_counter()
        pi = np.array(model.pi, dtype=float).ravel()
        t2 = time.perf_counter()
        f = {w: model.numpy_function(w) for w in ("T", "J", "J_A", "B", "C", "g", "tau", "Y")}
        robot, gen = Robot.from_dh(table), np.random.default_rng(0)
        worst: dict[str, float] = {}
        for _ in range(states):
            q = robot.random_q(seed=gen)
            qd, qdd = gen.standard_normal(robot.n), gen.standard_normal(robot.n)
            tau = robot.inverse_dynamics(q, qd, qdd)
            pairs = {
                "T": (f["T"](q), robot.fk(q)), "J": (f["J"](q), robot.J(q)),
                "J_A": (f["J_A"](q), robot.J_A(q)), "B": (f["B"](q), robot.B(q)),
                "C": (f["C"](q, qd), robot.C(q, qd)), "g": (f["g"](q), robot.g(q)),
                "tau": (f["tau"](q, qd, qdd), tau), "Y pi": (f["Y"](q, qd, qdd) @ pi, tau),
            }  # fmt: skip
            for key, (a, b) in pairs.items():
                err = float(np.abs(a - b).max()) / max(1.0, float(np.abs(b).max()))
                worst[key] = max(worst.get(key, 0.0), err)
        out.append({"label": label, "n": table.n, "T..g": t1 - t0, "Y": t2 - t1, "worst": worst})
    print(f"\n4. Generated code against the facade, {states} random states: largest error "
          "relative to the largest entry (bar: 1e-12)")  # fmt: skip
    for r in out:
        errors = ", ".join(f"{k} {v:.1e}" for k, v in r["worst"].items())
        print(f"  {r['label']:<24} n={r['n']}  T..g {r['T..g']:.1f} s, exact Y {r['Y']:.1f} s;  "
              f"{errors}")  # fmt: skip
    return out


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items() if k != "model"}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.floating | np.integer):
        return x.item()
    return x


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--limit", type=float, help="rtb's time limit per operation [s]")
    parser.add_argument("--json", type=Path, help="write the figures to this file")
    parser.add_argument("--accuracy", action="store_true", help="section 4 only")
    args = parser.parse_args()
    if args.accuracy:
        figures = accuracy()
        if args.json:
            args.json.write_text(json.dumps(_jsonable({"accuracy": figures}), indent=1))
        return
    limit = args.limit or (30.0 if args.quick else 300.0)
    N = 1_000 if args.quick else 10_000
    budget = 0.05 if args.quick else 0.2
    if shutil.which("cc") is None:
        raise SystemExit("bench_symbolic: needs a C compiler (cc)")
    import roboticstoolbox  # noqa: F401  (imported once here, before the forks)

    from pinmodel.symbolic import derive

    _ = derive("two_link_planar", progress=False).B  # warm-up: imports and SymPy's caches
    t_start = time.perf_counter()
    results = []
    for label, table in tables():
        print(f"{label}: pinmodel ...", flush=True, end="")
        robot = Robot.from_dh(table)
        res: dict[str, Any] = {"label": label, "n": table.n, "rtb": {}}
        res["pinmodel"] = derive_times(table)
        print(f" {res['pinmodel']['T..g']:.2f} s; rtb:", flush=True, end="")
        point, expected = facade_point(table, robot, seed=5)
        # rtb first, before any batch call of the facade starts an OpenMP pool (not fork-safe)
        for op in (*RTB_OPS, *RTB_NATIVE):
            cap = limit if op in RTB_OPS else min(limit, NATIVE_LIMIT)
            res["rtb"][op] = run_rtb(table, op, point, expected[op], cap)
            print(f" {op} {_cell(res['rtb'][op], limit)}", flush=True, end="")
        results.append(res)
        print(flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for res, (_, table) in zip(results, tables(), strict=True):
            print(f"{res['label']}: generated code ...", flush=True)
            res["codegen"] = bench_codegen(table, res["pinmodel"]["model"], Robot.from_dh(table),
                                           N, budget, Path(tmp))  # fmt: skip
    print_derivations(results, limit)
    print_codegen(results, N)
    agreement = accuracy()
    print(f"\ntotal run time {time.perf_counter() - t_start:.0f} s")
    if args.json:
        args.json.write_text(json.dumps(_jsonable({"limit": limit, "N": N, "results": results,
                                                    "accuracy": agreement}),
                                        indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
