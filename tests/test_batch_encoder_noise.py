"""A batch's encoder noise is each run's own: run r of simulate_batch, over several noise
blocks, equals simulate() of the same run with the same encoder seed, bit for bit, with
noise well above the encoder's resolution (so that every draw shows in the counts)."""

from __future__ import annotations

import numpy as np

from pinmodel import control, trajectory
from pinmodel.batch import simulate_batch
from pinmodel.robot import Robot
from pinmodel.simulate import simulate


def test_noisy_encoders_of_a_batch_equal_their_single_runs():
    robot = Robot.from_dh("two_link_planar")
    ref = trajectory.Quintic(np.zeros(2), np.array([0.4, -0.3]), 0.5)
    gains = control.default_gains(robot, np.zeros(2), "pid", 1e-3)

    def parts(i):
        pid = control.PID(gains.Kp, gains.Ki, gains.Kd,
                          feedforward=control.gravity_feedforward(robot, desired=True))  # fmt: skip
        # 2 pi / 10^6 = 6.3e-6 rad per count: noise of 1e-4 rad moves the counts at every draw
        return pid, control.Encoder(1_000_000, noise_std=1e-4 * (i + 1), seed=40 + i)

    runs = [parts(i) for i in range(3)]
    # 0.6 s at 1 ms: 601 samples, three blocks of noise (256 a block)
    batch = simulate_batch(robot, duration=0.6, dt=1e-3, trajectory=ref,
                           controller=[c for c, _ in runs], encoder=[e for _, e in runs],
                           progress=False)  # fmt: skip
    for i in range(3):
        pid, encoder = parts(i)
        single = simulate(robot, duration=0.6, dt=1e-3, trajectory=ref, controller=pid,
                          encoder=encoder, progress=False)  # fmt: skip
        np.testing.assert_array_equal(batch[i].tau, single.tau)
        np.testing.assert_array_equal(batch[i].q, single.q)
    # the noise is there: the runs with more of it have more torque ripple
    ripple = [np.abs(np.diff(batch[i].tau, axis=0)).mean() for i in range(3)]
    assert ripple[0] < ripple[1] < ripple[2]


def test_one_encoder_shared_by_the_runs_draws_noise_of_its_own_size():
    """One Encoder object for every run: one generator draws each sample's noise for all of
    them; its size is still noise_std (the torque ripple of a PID holding a pose is as large
    as with an encoder per run)."""
    robot = Robot.from_dh("two_link_planar")
    q0 = np.array([0.3, 0.2])
    gains = control.default_gains(robot, q0, "pid", 1e-3)

    def pid():
        ff = control.gravity_feedforward(robot, desired=True)
        return control.PID(gains.Kp, gains.Ki, gains.Kd, feedforward=ff)

    def ripple(encoder):
        batch = simulate_batch(robot, duration=0.6, dt=1e-3, q0=q0, runs=4,
                               controller=[pid() for _ in range(4)], encoder=encoder,
                               progress=False)  # fmt: skip
        return np.mean([np.abs(np.diff(batch[i].tau, axis=0)).mean() for i in range(4)])

    shared = ripple(control.Encoder(1_000_000, noise_std=1e-4, seed=3))
    own = ripple([control.Encoder(1_000_000, noise_std=1e-4, seed=10 + i) for i in range(4)])
    assert 0.8 < shared / own < 1.25, (shared, own)
