"""Batched simulation and sweeps (issue 12), as ratios against the raw libraries in one run.

1. The UR5 of example-robot-data, RK4, dt = 1 ms, a PID with the robot's default gains and a
   quintic reference, N runs in lockstep: the cost per system-step (one RK4 step of one run)
   of ``pinmodel.batch.simulate_batch`` against
   * Pinocchio's ``abaInParallel`` on the same N states, four calls (the four RK4 stages): the
     floor of the dynamics (target: within 1.5x);
   * N sequential runs of ``pinmodel.simulate.simulate`` (target: at least 3x slower);
   * MuJoCo's ``rollout`` of the same URDF, RK4, same dt, one thread (the anchor; target:
     the batch at least matches it), when mujoco is installed (the ``bench`` extra).
   And the batched runs equal their sequential runs (largest difference).
2. The notes' PID study as a sweep on the PUMA 560: encoder counts x DAC bits x bandwidth x
   payload x noise seeds (2 x 2 x 5 x 2 x 25), 1,000 runs of 10 s at 1 kHz, in this process,
   then on a two-worker Dask
   ``LocalCluster`` (target: under 5 minutes on two cores).

Usage: ``python benchmarks/bench_batch.py [--quick]`` (``--quick``: shorter runs and a
100-run sweep, to check the script).
"""

from __future__ import annotations

import argparse
import re
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from _timing import best
from pinmodel import control
from pinmodel.batch import simulate_batch
from pinmodel.library import example_robot
from pinmodel.robot import Robot
from pinmodel.simulate import simulate
from pinmodel.sweep import Study, sweep
from pinmodel.trajectory import Quintic

DT = 1e-3


def ur5_parts(N: int, duration: float):
    robot = Robot.load("example:ur5")
    q0 = np.zeros(6)
    q1 = np.array([0.6, -0.5, 0.7, -0.4, 0.5, 0.3])
    traj = Quintic(q0, q1, duration)
    gains = control.default_gains(robot, q0, "pid", DT)
    scale = np.linspace(0.8, 1.2, N)
    pids = [control.PID(gains.Kp * s, gains.Ki * s, gains.Kd * s) for s in scale]
    return robot, traj, pids


def bench_dynamics_floor(robot: Robot, N: int, steps: int) -> float:
    """Four abaInParallel calls per RK4 step on N states, one thread [s per system-step]."""
    pool = pin.ModelPool(robot.model, 1)
    rng = np.random.default_rng(0)
    Q, V, T = (rng.uniform(-1, 1, (N, 6)) for _ in range(3))
    A = np.empty((N, 6))

    def run():
        for _ in range(steps):
            for _ in range(4):
                pin.abaInParallel(1, pool, Q.T, V.T, T.T, A.T)

    return best(run) / (steps * N)


def bench_mujoco(N: int, steps: int) -> float | None:
    """MuJoCo's rollout of the UR5 URDF (meshes dropped), RK4, dt, one thread."""
    try:
        import mujoco
        from mujoco import rollout
    except ImportError:
        return None
    urdf, _, _ = example_robot("ur5")
    text = Path(urdf).read_text()
    text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    text = re.sub(r"<collision>.*?</collision>", "", text, flags=re.S)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "ur5.urdf"
        path.write_text(text)
        model = mujoco.MjModel.from_xml_path(str(path))
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.timestep = DT
    data = mujoco.MjData(model)
    nstate = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    state = np.zeros((N, nstate))
    for i in range(N):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = 0.01 * i
        mujoco.mj_getState(model, data, state[i], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    control_seq = np.zeros((N, steps, model.nu))
    rollout.rollout(model, data, state, control_seq, nstep=steps)  # warm up
    return best(lambda: rollout.rollout(model, data, state, control_seq, nstep=steps)) / (steps * N)


def part1(quick: bool) -> None:
    duration = 0.2 if quick else 1.0
    steps = round(duration / DT)
    print(f"UR5, RK4, dt = 1 ms, PID + quintic, {duration:g} s ({steps} steps) per run")
    print("us per system-step (one RK4 step of one run), 1 thread")
    head = (
        "N",
        "batch",
        "(record)",
        "4x aba||",
        "ratio",
        "sequential",
        "speed-up",
        "mujoco",
        "ratio",
    )
    widths = (6, 9, 9, 9, 6, 10, 8, 8, 6)
    print(" ".join(f"{h:>{w}}" for h, w in zip(head, widths, strict=True)))
    for N in (64, 1024):
        robot, traj, pids = ur5_parts(N, duration)

        def batch(record: bool, robot=robot, traj=traj, pids=pids) -> None:
            simulate_batch(
                robot, duration=duration, trajectory=traj, controller=pids, record=record,
                progress=False, check_step=False,
            )  # fmt: skip

        t_batch = best(lambda: batch(False)) / ((steps + 1) * N)
        t_record = best(lambda: batch(True), repeat=1 if N > 64 else 3) / ((steps + 1) * N)
        t_floor = bench_dynamics_floor(robot, N, min(steps, 200))
        n_seq = 8

        def sequential(robot=robot, traj=traj, pids=pids, n_seq=n_seq) -> None:
            for i in range(n_seq):
                simulate(
                    robot, duration=duration, trajectory=traj, controller=pids[i],
                    progress=False, check_step=False,
                )  # fmt: skip

        t_seq = best(sequential, repeat=1) / ((steps + 1) * n_seq)
        t_mj = bench_mujoco(N, min(steps, 500))
        mj = f"{t_mj * 1e6:8.2f} {t_batch / t_mj:6.2f}" if t_mj else "  (no mujoco)"
        cells = (f"{N:6d}", f"{t_batch * 1e6:9.2f}", f"{t_record * 1e6:9.2f}",
                 f"{t_floor * 1e6:9.2f}", f"{t_batch / t_floor:6.2f}", f"{t_seq * 1e6:10.2f}",
                 f"{t_seq / t_batch:8.2f}", mj)  # fmt: skip
        print(" ".join(cells))
    # equality with the sequential simulator, run by run
    N = 16
    robot, traj, pids = ur5_parts(N, duration)
    result = simulate_batch(robot, duration=duration, trajectory=traj, controller=pids,
                            progress=False)  # fmt: skip
    worst = 0.0
    for i in range(N):
        seq = simulate(
            robot, duration=duration, trajectory=traj, controller=pids[i], progress=False
        )
        for name in ("q", "qd", "qdd", "tau"):
            worst = max(worst, float(np.abs(getattr(seq, name) - getattr(result[i], name)).max()))
    print(f"batched runs against sequential runs ({N} runs): largest difference {worst:.3g}")


def part2(quick: bool) -> None:
    duration = 1.0 if quick else 10.0
    seeds = 2 if quick else 25
    q1 = (0.8, -0.6, 0.9, 0.5, -0.5, 0.6)
    fixed = {"tau_max": 200.0, "noise_std": 2e-5}
    study = Study("puma560", duration=duration, q1=q1, move_time=0.8 * duration, fixed=fixed)
    axes = {
        "counts_per_rev": [32000, 320000],
        "dac_bits": [12, 14],
        "bandwidth": [5.0, 10.0, 15.0, 20.0, 25.0][: 2 if quick else 5],
        "payload": [0.0, 1.0],
        "seed": list(range(seeds)),
    }
    runs = int(np.prod([len(v) for v in axes.values()]))
    print(f"\nPUMA 560 PID sweep: {runs} runs of {duration:g} s at 1 kHz "
          f"({runs * duration * 1000:,.0f} system-steps)")  # fmt: skip
    t0 = time.perf_counter()
    local = sweep(study, axes, batch_size=64, progress=False)
    t_local = time.perf_counter() - t0
    print(f"  in this process:             {t_local:7.1f} s "
          f"({t_local / (runs * duration * 1000) * 1e6:.2f} us per system-step)")  # fmt: skip
    t0 = time.perf_counter()
    on_dask = sweep(study, axes, batch_size=64, workers=2, progress=False)
    t_dask = time.perf_counter() - t0
    print(f"  two-worker Dask LocalCluster: {t_dask:7.1f} s (cluster start included)")
    same = local.equals(on_dask)
    print(f"  Dask table equals the local one: {same}; runs ok: "
          f"{int((local.status == 'ok').sum())}/{runs}")  # fmt: skip
    worst = local.sort_values("max_error").tail(3)[
        ["counts_per_rev", "dac_bits", "bandwidth", "payload", "max_error", "peak_tau"]
    ]
    print(worst.to_string(index=False))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--part", type=int, choices=(1, 2))
    args = parser.parse_args()
    if args.part in (None, 1):
        part1(args.quick)
    if args.part in (None, 2):
        part2(args.quick)


if __name__ == "__main__":
    main()
