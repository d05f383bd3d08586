"""Speed of the Delta's models (issue 9 targets), on the RL5 of the library.

Targets: batch IGM and DGM of 10^5 points under 50 ms; multibody inverse dynamics under 50 us
per sample; the notes' cycle (torques at 1 kHz over one cycle) under 20 ms; 10 s of PID
simulation of the closed chain at 1 kHz control under 2 s. Raw Pinocchio is measured in the
same run: one RNEA of the 12-coordinate tree, one constraintDynamics call.

Run: python benchmarks/bench_delta.py
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from _timing import best
from pinmodel import control, trajectory
from pinmodel.delta import Delta, sizing
from pinmodel.delta.tracking import tracking_study
from pinmodel.simulate import simulate


def main() -> None:
    d = Delta.load("rl5_delta")
    cyl = d.largest_cylinder()
    rng = np.random.default_rng(0)
    n = 100_000
    r = cyl.radius * np.sqrt(rng.uniform(0, 1, n))
    phi = rng.uniform(0, 2 * np.pi, n)
    P = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.uniform(cyl.z_bottom, cyl.z_top, n)])
    T = d.igm(P)
    print(
        f"IGM of 1e5 points      {best(lambda: d.igm(P), repeat=5) * 1e3:8.2f} ms   (target 50 ms)"
    )
    print(
        f"DGM of 1e5 points      {best(lambda: d.dgm(T), repeat=5) * 1e3:8.2f} ms   (target 50 ms)"
    )
    m = 2000
    TD, TDD = rng.normal(size=(m, 3)), rng.normal(size=(m, 3))
    t_id = best(lambda: d.inverse_dynamics(T[:m], TD, TDD), repeat=5) / m
    mb = d.multibody
    q, v, a = mb.tree_state(T[:m], TD, TDD)
    t_rnea = best(lambda: [pin.rnea(mb.model, mb.data, q[k], v[k], a[k]) for k in range(m)]) / m
    tau = mb.actuator_torques(q, v, a)
    tau12 = np.zeros((m, 12))
    tau12[:, [0, 3, 6]] = tau
    t_cd = (
        best(
            lambda: [
                pin.constraintDynamics(
                    mb.model, mb.data, q[k], v[k], tau12[k], mb.cmodels, mb.cdatas, mb.prox
                )
                for k in range(m)
            ]
        )
        / m
    )
    print(
        f"multibody ID           {t_id * 1e6:8.2f} us/sample (target 50 us); raw pin.rnea of "
        f"the tree {t_rnea * 1e6:.2f} us, ratio {t_id / t_rnea:.1f}x"
    )
    print(f"raw constraintDynamics {t_cd * 1e6:8.2f} us/call")
    cycle = sizing.plan_cycle(d)
    args = (cycle.theta, cycle.theta_d, cycle.theta_dd)
    t_cycle = best(lambda: d.inverse_dynamics(*args, payload=1.0))
    print(
        f"notes' cycle torques   {t_cycle * 1e3:8.2f} ms for {cycle.t.size} samples at 1 kHz "
        f"(target 20 ms)"
    )
    th0 = d.home()
    B = np.diag(d.B(th0))
    w = 2 * np.pi * 10
    ref = trajectory.Quintic(th0, th0 + 0.2, 0.5)

    def run() -> None:
        ctrl = control.PID(B * w * w, 0.0, 2 * 0.9 * B * w, n=3)
        simulate(d.plant(payload=1.0), duration=10.0, dt=1e-3, trajectory=ref, controller=ctrl)

    print(f"10 s PID simulation    {best(run, 3):8.3f} s   (RK4, dt = 1 ms; target 2 s)")
    z = np.zeros(3)
    t_one = best(lambda: d.inverse_dynamics(th0, z, z))
    print(
        f"one-sample ID          {t_one * 1e6:8.1f} us/call (NumPy overhead of a batch of 1: "
        f"tabulate an a-priori torque, control.TabulatedFeedforward, rather than call it per step)"
    )
    t_study = best(lambda: tracking_study(d, cycle, cycles=2), 1)
    print(
        f"notes' control study   {t_study:8.2f} s   (PID, 1 and 0 kg x exact + 3 sensor cases, "
        f"2 cycles each)"
    )


if __name__ == "__main__":
    main()
