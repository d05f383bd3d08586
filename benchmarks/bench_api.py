"""The Robot facade against raw Pinocchio, measured side by side in the same run.

Run: PYTHONPATH=src python benchmarks/bench_api.py [--quick] [--json out.json] [--N 10000]

For UR5 and Panda (example-robot-data) and pinmodel's DH PUMA 560:

1. per-call time of the raw Pinocchio call (on its own ``pin.Model`` copy and ``Data``) and of
   the facade call, their ratio and the target (fk, J, B, g <= 1.3x; RNEA, ABA, C <= 1.5x;
   J_A <= 2.5x the raw Jacobian);
2. the cost of the facade's input checks on this machine;
3. batches of N random configurations: facade batch call against a bare Python loop over the
   raw calls writing into a preallocated array (throughput ratio);
4. optionally roboticstoolbox-python's DH Puma560 against pinmodel's PUMA 560.

Timing: every number is the minimum over R repeats of ``timeit`` with K calls per repeat
(K calibrated so that one repeat lasts a few milliseconds), divided by K. The minimum is the
estimate least disturbed by other processes on the machine; raw and facade repeats are
interleaved so that slow phases of the machine hit both. Every quantity is checked once
(facade == raw to 1e-12) before it is timed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
import timeit
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from pinmodel._inputs import as_array
from pinmodel.analytical import angles_and_T_inverse
from pinmodel.robot import Robot

TOL = 1e-12
F64 = np.dtype(np.float64)

# quantity -> target ratio facade/raw (J_A against the raw Jacobian, as the issue defines)
TARGETS = {
    "fk": 1.3,
    "J": 1.3,
    "J_A zyz": 2.5,
    "B": 1.3,
    "g": 1.3,
    "C": 1.5,
    "RNEA": 1.5,
    "ABA": 1.5,
}
BATCH_TARGETS = {"B": 1.0, "g": 1.0, "RNEA": 1.0, "ABA": 1.0}  # facade/bare throughput >= this


# -- timing ----------------------------------------------------------------------------------
class Settings:
    def __init__(self, quick: bool, N: int) -> None:
        self.quick = quick
        self.repeat = 5 if quick else 25
        self.repeat_tiny = 5 if quick else 15
        self.repeat_batch = 3 if quick else 15
        self.seconds = 0.004 if quick else 0.02  # wall time of one repeat
        self.N = N


def _timer(stmt: str | Callable[[], Any], ns: dict[str, Any]) -> timeit.Timer:
    return timeit.Timer(stmt, globals=ns)


def _calibrate(timer: timeit.Timer, seconds: float) -> int:
    number = 1
    while True:
        t = timer.timeit(number)
        if t >= seconds / 8 or number >= 10**7:
            return max(1, int(number * seconds / max(t, 1e-9)))
        number *= 4


def time_pair(
    stmts: list[str | Callable[[], Any]], ns: dict[str, Any], st: Settings, repeat: int
) -> list[float]:
    """Per-call seconds of each statement: min over interleaved repeats of timeit(K)."""
    timers = [_timer(s, ns) for s in stmts]
    numbers = [_calibrate(t, st.seconds) for t in timers]
    best = [math.inf] * len(timers)
    for _ in range(repeat):
        for i, (t, k) in enumerate(zip(timers, numbers, strict=True)):
            best[i] = min(best[i], t.timeit(k) / k)
    return best


def warm_up(seconds: float) -> None:
    """Busy Pinocchio work before the first measurement: the first ~0.5 s of a process time
    up to 1.6x slower here (clock ramp-up, caches), which would bias the first row."""
    robot = Robot.from_example("ur5")
    m, d, q = robot.model, robot.data, np.zeros(robot.n)
    t_end = time.perf_counter() + seconds
    while time.perf_counter() < t_end:
        for _ in range(1000):
            pin.forwardKinematics(m, d, q)
            robot.fk(q)


def time_batch(fns: list[Callable[[], Any]], st: Settings) -> list[float]:
    """Seconds of one call of each batch function: min over interleaved repeats."""
    for fn in fns:  # warm-up (thread pools, caches)
        fn()
    best = [math.inf] * len(fns)
    for _ in range(st.repeat_batch):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


# -- correctness -----------------------------------------------------------------------------
class CheckError(AssertionError):
    pass


def check(label: str, got: Any, ref: Any, tol: float = TOL) -> float:
    got = np.asarray(got, dtype=float)
    ref = np.asarray(ref, dtype=float)
    if got.shape != ref.shape:
        raise CheckError(f"{label}: shape {got.shape} != reference {ref.shape}")
    err = float(np.max(np.abs(got - ref))) if got.size else 0.0
    if not err <= tol * max(1.0, float(np.max(np.abs(ref)))):
        raise CheckError(f"{label}: facade differs from raw Pinocchio by {err:.3e} (> {tol:g})")
    return err


def zyz_T_inverse_reference(R: np.ndarray) -> np.ndarray:
    """T(phi)^-1 by a linear solve (independent of pinmodel.analytical), book eq. 3.64."""
    s_theta = math.hypot(R[0, 2], R[1, 2])
    phi = math.atan2(R[1, 2], R[0, 2])
    c_theta = R[2, 2]
    c, s = math.cos(phi), math.sin(phi)
    T = np.array([[0.0, -s, c * s_theta], [0.0, c, s * s_theta], [1.0, 0.0, c_theta]])
    return np.linalg.solve(T, np.eye(3))


# -- 1. per-call -----------------------------------------------------------------------------
def sample_state(robot: Robot, seed: int) -> dict[str, np.ndarray]:
    """A random state away from the ZYZ singularity of the end-effector orientation."""
    rng = np.random.default_rng(seed)
    n = robot.n
    for _ in range(100):
        q = robot.random_q(seed=rng)
        R = robot.fk(q)[:3, :3]
        if math.hypot(R[0, 2], R[1, 2]) > 0.2:
            break
    qd = rng.standard_normal(n)
    qdd = rng.standard_normal(n)
    tau = robot.g(q) + rng.standard_normal(n)
    return {"q": q, "qd": qd, "qdd": qdd, "tau": tau}


def friction_terms(robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """F_v, the mean F_s, dF_s = (F_s+ - F_s-)/2 and whether the Coulomb term is asymmetric
    (a pinmodel without asymmetric friction has F_s+ = F_s- = F_s)."""
    Fs = np.array(robot.F_s)
    pos = np.array(getattr(robot, "F_s_pos", Fs))
    neg = np.array(getattr(robot, "F_s_neg", Fs))
    dFs = 0.5 * (pos - neg)
    return np.array(robot.F_v), Fs, dFs, bool(np.any(dFs))


def friction_law(robot: Robot, qd: np.ndarray) -> np.ndarray:
    """tau_f = F_v qd + F_s+ (qd > 0), F_v qd - F_s- (qd < 0), 0 at rest, written out."""
    Fs = np.array(robot.F_s)
    pos = np.array(getattr(robot, "F_s_pos", Fs))
    neg = np.array(getattr(robot, "F_s_neg", Fs))
    return np.array(robot.F_v) * qd + np.where(qd > 0, pos, np.where(qd < 0, -neg, 0.0))


def per_call(robot: Robot, st: Settings) -> list[dict[str, Any]]:
    m = pin.Model(robot.model)
    d = m.createData()
    fid = m.getFrameId(robot.ee)
    x = sample_state(robot, seed=1)
    q, qd, qdd, tau = x["q"], x["qd"], x["qdd"], x["tau"]
    fric = robot._has_friction
    Fv, Fs, dFs, asym = friction_terms(robot)
    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    ns: dict[str, Any] = {
        "r": robot,
        "m": m,
        "d": d,
        "fid": fid,
        "LWA": LWA,
        "Fv": Fv,
        "Fs": Fs,
        "dFs": dFs,
        "sign": np.sign,
        "fk": pin.forwardKinematics,
        "uf": pin.updateFramePlacement,
        "jac": pin.computeFrameJacobian,
        "crba": pin.crba,
        "grav": pin.computeGeneralizedGravity,
        "cor": pin.computeCoriolisMatrix,
        "rnea": pin.rnea,
        "aba": pin.aba,
        **x,
    }

    # correctness, once per quantity, before any timing
    pin.forwardKinematics(m, d, q)
    T_raw = pin.updateFramePlacement(m, d, fid).homogeneous.copy()
    J_raw = pin.computeFrameJacobian(m, d, q, fid, LWA).copy()
    J_A_ref = J_raw.copy()
    J_A_ref[3:] = zyz_T_inverse_reference(d.oMf[fid].rotation) @ J_raw[3:]
    fric_qd = friction_law(robot, qd)
    refs = {
        "fk": (robot.fk(q), T_raw),
        "J": (robot.J(q), J_raw),
        "J_A zyz": (robot.J_A(q, "zyz"), J_A_ref),
        "B": (robot.B(q), pin.crba(m, d, q)),
        "g": (robot.g(q), pin.computeGeneralizedGravity(m, d, q)),
        "C": (robot.C(q, qd), pin.computeCoriolisMatrix(m, d, q, qd)),
        "RNEA": (robot.inverse_dynamics(q, qd, qdd), pin.rnea(m, d, q, qd, qdd) + fric_qd),
        "ABA": (robot.forward_dynamics(q, qd, tau), pin.aba(m, d, q, qd, tau - fric_qd)),
    }
    for label, (got, ref) in refs.items():
        check(f"{robot.name} {label}", got, ref)

    if asym:  # the cheapest raw form of the asymmetric law (F_s+ if qd > 0, -F_s- if qd < 0)
        raw_rnea_fric = (
            "t = rnea(m, d, q, qd, qdd); s = sign(qd); f = dFs * s; f += Fs; f *= s; "
            "f += Fv * qd; t += f"
        )
        raw_aba_fric = (
            "s = sign(qd); f = dFs * s; f += Fs; f *= s; f += Fv * qd; aba(m, d, q, qd, tau - f)"
        )
    else:
        raw_rnea_fric = "t = rnea(m, d, q, qd, qdd); t += Fv * qd; t += Fs * sign(qd)"
        raw_aba_fric = "aba(m, d, q, qd, tau - (Fv * qd + Fs * sign(qd)))"
    cases: list[tuple[str, str, str, str]] = [
        # label, raw stmt, facade stmt, raw description
        ("fk", "fk(m, d, q); uf(m, d, fid).homogeneous", "r.fk(q)", "fk+updateFramePlacement"),
        ("J", "jac(m, d, q, fid, LWA)", "r.J(q)", "computeFrameJacobian"),
        ("J_A zyz", "jac(m, d, q, fid, LWA)", "r.J_A(q, 'zyz')", "computeFrameJacobian"),
        ("B", "crba(m, d, q)", "r.B(q)", "crba"),
        ("g", "grav(m, d, q)", "r.g(q)", "computeGeneralizedGravity"),
        ("C", "cor(m, d, q, qd)", "r.C(q, qd)", "computeCoriolisMatrix"),
        ("RNEA", "rnea(m, d, q, qd, qdd)", "r.inverse_dynamics(q, qd, qdd)", "rnea"),
        ("ABA", "aba(m, d, q, qd, tau)", "r.forward_dynamics(q, qd, tau)", "aba"),
    ]
    rows = []
    for label, raw, facade, desc in cases:
        stmts: list[str | Callable[[], Any]] = [raw, facade]
        if fric and label in ("RNEA", "ABA"):
            stmts.append(raw_rnea_fric if label == "RNEA" else raw_aba_fric)
        times = time_pair(stmts, ns, st, st.repeat)
        t_raw, t_fac = times[0], times[1]
        row = {
            "quantity": label,
            "raw_call": desc,
            "raw_us": t_raw * 1e6,
            "facade_us": t_fac * 1e6,
            "ratio": t_fac / t_raw,
            "target": TARGETS[label],
            "ok": t_fac / t_raw <= TARGETS[label],
        }
        if len(times) == 3:
            row["raw_friction_us"] = times[2] * 1e6
            row["ratio_vs_raw_friction"] = t_fac / times[2]
        rows.append(row)
    return rows


def print_per_call(robot: Robot, rows: list[dict[str, Any]]) -> None:
    fric = robot._has_friction
    print(
        f"\n{'quantity':<9} {'raw call':<26} {'raw µs':>8} {'facade µs':>10} {'ratio':>7}"
        f" {'target':>8}  {'':4}" + ("  raw+friction µs  ratio vs it" if fric else "")
    )
    for r in rows:
        line = (
            f"{r['quantity']:<9} {r['raw_call']:<26} {r['raw_us']:>8.2f} {r['facade_us']:>10.2f}"
            f" {r['ratio']:>6.2f}x {'<=' + format(r['target'], '.1f') + 'x':>8}"
            f"  {'ok' if r['ok'] else 'MISS':4}"
        )
        if "raw_friction_us" in r:
            line += f"  {r['raw_friction_us']:>16.2f}  {r['ratio_vs_raw_friction']:>10.2f}x"
        print(line)


# -- 2. validation cost -----------------------------------------------------------------------
class _NoOp:
    __slots__ = ("_model",)

    def __init__(self) -> None:
        self._model = None

    def noop(self, q: Any) -> Any:
        return q

    def noop3(self, q: Any, qd: Any, qdd: Any) -> Any:
        return q


def validation_costs(robot: Robot, st: Settings) -> list[dict[str, Any]]:
    """Net cost in ns (empty timeit loop subtracted) of the facade's fast-path pieces."""
    out = []
    rng = np.random.default_rng(0)
    R = robot.fk(sample_state(robot, 1)["q"])[:3, :3].copy()
    for n in (6, 9):
        q, qd, qdd = (rng.standard_normal(n) for _ in range(3))
        ns: dict[str, Any] = {
            "o": _NoOp(),
            "q": q,
            "qd": qd,
            "qdd": qdd,
            "F64": F64,
            "isfinite": math.isfinite,
            "np": np,
            "sign": np.sign,
            "Fv": np.full(n, 0.1),
            "Fs": np.full(n, 0.2),
            "t": np.zeros(n),
            "as_array": as_array,
            "n": n,
            "R": R,
            "angles_and_T_inverse": angles_and_T_inverse,
        }
        stmts = {
            "empty timeit loop (subtracted)": "pass",
            "method call o.noop(q)": "o.noop(q)",
            "method call o.noop3(q, qd, qdd)": "o.noop3(q, qd, qdd)",
            "q.dtype is F64": "q.dtype is F64",
            "q.tolist()": "q.tolist()",
            "isfinite(sum(q.tolist()))": "isfinite(sum(q.tolist()))",
            "one array: dtype + isfinite": "q.dtype is F64 and isfinite(sum(q.tolist()))",
            "three arrays: 3x dtype": "q.dtype is F64 and qd.dtype is F64 and qdd.dtype is F64",
            "three arrays: isfinite(sum+sum+sum)": (
                "isfinite(sum(q.tolist()) + sum(qd.tolist()) + sum(qdd.tolist()))"
            ),
            "three arrays: dtype + isfinite": (
                "q.dtype is F64 and qd.dtype is F64 and qdd.dtype is F64 and "
                "isfinite(sum(q.tolist()) + sum(qd.tolist()) + sum(qdd.tolist()))"
            ),
            "(alt) isfinite(q @ q)": "isfinite(q @ q)",
            "(alt) np.isfinite(q).all()": "np.isfinite(q).all()",
            "(slow path) as_array(q, n, 'q')": "as_array(q, n, 'q')",
            "(friction) t += Fv*qd; t += Fs*sign(qd)": "u = t; u += Fv * qd; u += Fs * sign(qd)",
            "(friction) Fv*qd + Fs*sign(qd)": "Fv * qd + Fs * sign(qd)",
            "(J_A) angles_and_T_inverse(R)": "angles_and_T_inverse(R, 'zyz')",
        }
        labels = list(stmts)
        times = time_pair(list(stmts.values()), ns, st, st.repeat_tiny)
        base = times[0]
        for label, t in zip(labels, times, strict=True):
            net = t if label.startswith("empty") else t - base
            out.append({"n": n, "item": label, "ns": net * 1e9})
    return out


def print_validation(rows: list[dict[str, Any]]) -> None:
    items = list(dict.fromkeys(r["item"] for r in rows))
    by = {(r["n"], r["item"]): r["ns"] for r in rows}
    print(f"\n{'item (net ns per call)':<42} {'n=6':>8} {'n=9':>8}")
    for it in items:
        print(f"{it:<42} {by[(6, it)]:>8.0f} {by[(9, it)]:>8.0f}")


# -- 3. batches --------------------------------------------------------------------------------
def batches(robot: Robot, st: Settings) -> list[dict[str, Any]]:
    m = pin.Model(robot.model)
    d = m.createData()
    N, n = st.N, robot.n
    rng = np.random.default_rng(12345)
    Q = robot.random_q(N, seed=rng)
    QD = rng.standard_normal((N, n))
    QDD = rng.standard_normal((N, n))
    TAU = rng.standard_normal((N, n)) * 5.0
    fric = robot._has_friction
    outB = np.empty((N, n, n))
    outv = np.empty((N, n))
    crba, grav, rnea, aba = pin.crba, pin.computeGeneralizedGravity, pin.rnea, pin.aba

    def bare_B() -> np.ndarray:
        for k in range(N):
            outB[k] = crba(m, d, Q[k])
        return outB

    def bare_g() -> np.ndarray:
        for k in range(N):
            outv[k] = grav(m, d, Q[k])
        return outv

    def bare_rnea() -> np.ndarray:
        for k in range(N):
            outv[k] = rnea(m, d, Q[k], QD[k], QDD[k])
        if fric:  # the same work as the facade: friction, vectorised
            outv[...] += friction_law(robot, QD)
        return outv

    def bare_aba() -> np.ndarray:
        T = TAU - friction_law(robot, QD) if fric else TAU
        for k in range(N):
            outv[k] = aba(m, d, Q[k], QD[k], T[k])
        return outv

    threads = max(1, min(len(os.sched_getaffinity(0)), 8))
    pool = pin.ModelPool(m, threads)

    def par_rnea() -> np.ndarray:
        tau = pin.rneaInParallel(threads, pool, Q.T, QD.T, QDD.T).T
        return tau + friction_law(robot, QD) if fric else tau

    def par_aba() -> np.ndarray:
        T = TAU - friction_law(robot, QD) if fric else TAU
        return pin.abaInParallel(threads, pool, Q.T, QD.T, T.T).T

    cases: list[tuple[str, Callable[[], Any], Callable[[], Any], Callable[[], Any] | None]] = [
        ("B", lambda: robot.B(Q), bare_B, None),
        ("g", lambda: robot.g(Q), bare_g, None),
        ("RNEA", lambda: robot.inverse_dynamics(Q, QD, QDD), bare_rnea, par_rnea),
        ("ABA", lambda: robot.forward_dynamics(Q, QD, TAU), bare_aba, par_aba),
    ]

    rows = []
    for label, facade, bare, par in cases:
        check(f"{robot.name} batch {label}", facade(), bare().copy())
        fns = [bare, facade] if par is None else [bare, facade, par]
        if par is not None:
            check(f"{robot.name} batch {label} (raw parallel)", par(), bare().copy())
        times = time_batch(fns, st)
        row = {
            "quantity": label,
            "N": N,
            "bare_loop_ms": times[0] * 1e3,
            "facade_ms": times[1] * 1e3,
            "throughput_ratio": times[0] / times[1],
            "target": BATCH_TARGETS[label],
            "ok": times[0] / times[1] >= BATCH_TARGETS[label],
        }
        if par is not None:
            row["raw_parallel_ms"] = times[2] * 1e3
            row["threads"] = threads
        rows.append(row)
    return rows


def print_batches(rows: list[dict[str, Any]]) -> None:
    print(
        f"\n{'batch':<6} {'N':>6} {'bare loop ms':>13} {'facade ms':>10} {'facade/bare thr.':>17}"
        f" {'target':>8}  {'':4}  {'raw *InParallel ms':>18}"
    )
    for r in rows:
        par = f"{r['raw_parallel_ms']:>12.2f} ({r['threads']} thr)" if "threads" in r else ""
        tgt = ">" if r["quantity"] in ("RNEA", "ABA") else ">="
        print(
            f"{r['quantity']:<6} {r['N']:>6} {r['bare_loop_ms']:>13.2f} {r['facade_ms']:>10.2f}"
            f" {r['throughput_ratio']:>16.2f}x {tgt + format(r['target'], '.1f') + 'x':>8}"
            f"  {'ok' if r['ok'] else 'MISS':4}  {par:>18}"
        )


# -- 4. roboticstoolbox-python -----------------------------------------------------------------
def rtb_comparison(st: Settings) -> dict[str, Any]:
    try:
        import roboticstoolbox as rtb
    except Exception as exc:  # not installed, or broken with this numpy
        return {"skipped": f"roboticstoolbox not importable: {type(exc).__name__}: {exc}"}
    try:
        p = rtb.models.DH.Puma560()
        robot = Robot.from_dh("puma560")
        x = sample_state(robot, seed=1)
        if hasattr(p, "jacob0_analytical"):
            ja_stmt, ja_name = "p.jacob0_analytical(q, 'eul')", "jacob0_analytical(q, 'eul')"
        else:
            ja_stmt, ja_name = "p.jacob0(q, analytical='eul')", "jacob0(q, analytical='eul')"
        ns = {"p": p, "r": robot, **x}
        cases = [
            ("fk", "p.fkine(q).A", "r.fk(q)", "fkine(q).A"),
            ("J", "p.jacob0(q)", "r.J(q)", "jacob0(q)"),
            ("J_A zyz", ja_stmt, "r.J_A(q, 'zyz')", ja_name),
            ("B", "p.inertia(q)", "r.B(q)", "inertia(q)"),
            ("C", "p.coriolis(q, qd)", "r.C(q, qd)", "coriolis(q, qd)"),
            ("g", "p.gravload(q)", "r.g(q)", "gravload(q)"),
            ("RNEA", "p.rne(q, qd, qdd)", "r.inverse_dynamics(q, qd, qdd)", "rne(q, qd, qdd)"),
        ]
        rows = []
        for label, rs, ps, name in cases:
            a = np.asarray(eval(rs, ns))  # the two models' numbers differ slightly: info only
            b = np.asarray(eval(ps, ns))
            diff = float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))
            t_rtb, t_pm = time_pair([rs, ps], ns, st, max(3, st.repeat // 3))
            rows.append(
                {
                    "quantity": label,
                    "rtb_call": name,
                    "rtb_us": t_rtb * 1e6,
                    "pinmodel_us": t_pm * 1e6,
                    "ratio": t_rtb / t_pm,
                    "target": 10.0,
                    "ok": t_rtb / t_pm >= 10.0,
                    "max_rel_diff": diff,
                }
            )
        return {"version": rtb.__version__, "rows": rows}
    except Exception as exc:
        return {"skipped": f"roboticstoolbox comparison failed: {type(exc).__name__}: {exc}"}


def print_rtb(res: dict[str, Any]) -> None:
    if "skipped" in res:
        print(f"\nskipped: {res['skipped']}")
        return
    print(
        f"\n{'quantity':<9} {'rtb call':<28} {'rtb µs':>8} {'pinmodel µs':>12} {'rtb/pm':>8}"
        f" {'target':>8}  {'':4}  {'max rel diff (models differ)':>28}"
    )
    for r in res["rows"]:
        print(
            f"{r['quantity']:<9} {r['rtb_call']:<28} {r['rtb_us']:>8.2f} {r['pinmodel_us']:>12.2f}"
            f" {r['ratio']:>7.1f}x {'>=10x':>8}  {'ok' if r['ok'] else 'MISS':4}"
            f"  {r['max_rel_diff']:>28.1e}"
        )


# -- main ----------------------------------------------------------------------------------------
def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer, shorter repeats")
    parser.add_argument("--json", metavar="PATH", help="save the results as JSON")
    parser.add_argument("--N", type=int, default=10_000, help="batch size (default 10000)")
    parser.add_argument("--no-rtb", action="store_true", help="skip roboticstoolbox-python")
    args = parser.parse_args()
    st = Settings(args.quick, args.N)

    env = {
        "python": platform.python_version(),
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "cpus_available": len(os.sched_getaffinity(0)),
        "machine": platform.machine(),
        "mode": "quick" if st.quick else "full",
        "repeats_per_call": st.repeat,
        "repeats_validation": st.repeat_tiny,
        "repeats_batch": st.repeat_batch,
        "seconds_per_repeat": st.seconds,
    }
    print(
        f"pinmodel facade vs raw Pinocchio — Python {env['python']}, pinocchio {env['pinocchio']},"
        f" numpy {env['numpy']}, {env['cpus_available']} CPUs available ({env['mode']} run)"
    )
    print(
        f"Per call: min over {st.repeat} interleaved repeats of timeit(K), K calibrated to"
        f" ~{st.seconds * 1e3:g} ms per repeat. Batches: min over {st.repeat_batch} repeats."
    )
    print("Raw calls use a separate pin.Model(robot.model) copy and its own Data. Every quantity")
    print(f"is checked (facade == raw to {TOL:g}) before it is timed.")

    warm_up(0.3 if st.quick else 1.5)
    results: dict[str, Any] = {"env": env, "robots": {}}
    robots = [
        ("UR5", lambda: Robot.from_example("ur5")),
        ("Panda", lambda: Robot.from_example("panda")),
        ("PUMA 560 (DH, friction)", lambda: Robot.from_dh("puma560")),
    ]
    for title, make in robots:
        robot = make()
        fric = (
            "friction: yes (F_v "
            + ("!= 0" if np.any(robot.F_v) else "= 0")
            + ", F_s "
            + ("!= 0" if np.any(robot.F_s) else "= 0")
            + ")"
            if robot._has_friction
            else "friction: no"
        )
        print(f"\n=== {title}: n={robot.n}, ee={robot.ee!r}, {fric} ===")
        rows = per_call(robot, st)
        print_per_call(robot, rows)
        brows = batches(robot, st)
        print_batches(brows)
        results["robots"][robot.name] = {
            "title": title,
            "n": robot.n,
            "has_friction": robot._has_friction,
            "per_call": rows,
            "batch": brows,
        }

    print("\n=== Cost of the facade's input checks on this machine (net of the timeit loop) ===")
    vrows = validation_costs(Robot.from_example("ur5"), st)
    print_validation(vrows)
    results["validation_ns"] = vrows

    print("\n=== roboticstoolbox-python DH Puma560 vs pinmodel Robot.from_dh('puma560') ===")
    res = {"skipped": "--no-rtb"} if args.no_rtb else rtb_comparison(st)
    if "version" in res:
        print(
            f"roboticstoolbox-python {res['version']}; the two PUMA models' parameters differ"
            " slightly, so values agree only roughly (last column, information only)"
        )
    print_rtb(res)
    results["rtb"] = res

    misses = [
        f"{rob}: {r['quantity']} {r['ratio']:.2f}x (target <= {r['target']}x)"
        for rob, v in results["robots"].items()
        for r in v["per_call"]
        if not r["ok"]
    ] + [
        f"{rob}: batch {r['quantity']} {r['throughput_ratio']:.2f}x (target {r['target']}x)"
        for rob, v in results["robots"].items()
        for r in v["batch"]
        if r["quantity"] != "probe" and not r["ok"]
    ]
    print("\nTargets missed: " + ("none" if not misses else ""))
    for line in misses:
        print("  " + line)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(results, fh, indent=2)
        print(f"\nresults saved to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
