"""The course notes' control study on the Delta: a per-motor PID with an a-priori torque (the
model's inverse dynamics along the reference), or computed torque, on the constrained multibody
plant, with the notes' encoders (32,000 and 320,000 counts/rev) and torque DACs (12 and 14
bits), over repeated pick-and-place cycles.

Every run goes through :func:`pinmodel.simulate.simulate` with the closed-chain plant of
:meth:`~pinmodel.delta.Delta.plant` and the sensor and actuator models of
:mod:`pinmodel.control`; this module only chooses and documents the settings, and measures
the runs:

* reference: the cycle of :func:`~pinmodel.delta.sizing.plan_cycle` repeated ``cycles``
  times, sampled at the control rate; the run starts on it, at rest at the pick point;
* plant: the multibody model carrying the run's payload for the whole run (as the notes'
  "Load = 1 kg" and "Load = 0 kg" figures do);
* controller model: the Delta with the same payload (the a-priori knowledge of the load);
* encoder: on the motor shaft by default (joint resolution 2 pi / (k_r cpr)), velocities by
  backward difference of the counts at the control period;
* DAC: bipolar, b bits over [-FS, FS) of the arm torque, with saturation at FS.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinmodel import control, trajectory
from pinmodel.delta.params import plain
from pinmodel.delta.sizing import DeltaCycle, plan_cycle
from pinmodel.errors import InputError
from pinmodel.simulate import SimulationResult, simulate

__all__ = ["CONTROLLERS", "SENSORS", "TrackingRun", "TrackingStudy", "tracking_study"]


def __dir__() -> list[str]:  # the public names only (tab completion, dir())
    return sorted(__all__)


FloatArray = NDArray[np.float64]
SENSORS: tuple[tuple[int, int], ...] = ((32_000, 12), (320_000, 12), (320_000, 14))
"""The notes' three cases: (encoder counts per revolution, DAC bits)."""
CONTROLLERS = ("pid", "computed-torque")
ENCODER_SIDES = ("motor", "arm")


@dataclass(frozen=True)
class TrackingRun:
    """One simulated run and its figures (per motor unless stated).

    Attributes:
        controller: "pid" or "computed-torque". counts_per_rev: Encoder counts per revolution
            of its shaft, None for exact measurements. dac_bits: DAC resolution, None for
            an exact torque (saturation only). payload: Carried mass [kg].
        result: The :class:`~pinmodel.simulate.SimulationResult`.
        error_peak, error_rms: max |e| and RMS of e = theta_d - theta over the run, (3,) [rad].
        platform_error_peak: max ||p(theta) - p(theta_d)|| over the run (by the DGM) [m].
        tau_peak: max |tau| applied, (3,) [N m].
        tau_noise: RMS of tau - tau_exact, (3,) [N m], against the run with exact sensors and
            DAC (same controller and payload): the torque noise of the notes' plots, which
            the encoder and the DAC alone cause (0 for the exact run).
        error_noise: max |e - e_exact|, (3,) [rad]: the part of the error they cause.
        saturated_time: Time during which a motor's command was at or beyond the DAC's full
            scale [s]. stopped: Why the run stopped early (None: it did not).
    """

    controller: str
    counts_per_rev: int | None
    dac_bits: int | None
    payload: float
    result: SimulationResult
    error_peak: FloatArray
    error_rms: FloatArray
    platform_error_peak: float
    tau_peak: FloatArray
    tau_noise: FloatArray
    error_noise: FloatArray
    saturated_time: float
    stopped: str | None

    @property
    def label(self) -> str:
        """e.g. "pid, 32,000 counts/rev, 12-bit DAC, 1 kg"."""
        return f"{self.controller}, {self.sensors}, {self.payload:g} kg"

    @property
    def sensors(self) -> str:
        """e.g. "32,000 counts/rev, 12-bit DAC", or "exact sensors"."""
        if self.counts_per_rev is None:
            return "exact sensors"
        return f"{self.counts_per_rev:,} counts/rev, {self.dac_bits}-bit DAC"


@dataclass(frozen=True)
class TrackingStudy:
    """The runs of :func:`tracking_study` and the settings they share.

    Attributes:
        name: The Delta's name. cycle: The planned cycle. cycles: How many were run.
        gains: The gains of each controller (:class:`~pinmodel.control.Gains`).
        full_scale: The DAC's full scale at the arm, (3,) [N m].
        encoder_gear: The encoder's gear ratio (k_r on the motor, 1 on the arm).
        dt: Integration and control period [s]. runs: Every run, in the order simulated.
    """

    name: str
    cycle: DeltaCycle
    cycles: int
    gains: dict[str, control.Gains]
    full_scale: FloatArray
    encoder_gear: float
    dt: float
    runs: tuple[TrackingRun, ...]

    def resolution(self, counts_per_rev: int) -> float:
        """The encoder's joint resolution 2 pi / (gear cpr) [rad]."""
        return 2.0 * math.pi / (self.encoder_gear * counts_per_rev)

    def lsb(self, dac_bits: int) -> FloatArray:
        """The DAC step 2 FS / 2^b at the arm, (3,) [N m]."""
        return np.asarray(2.0 * self.full_scale / 2.0**dac_bits, dtype=np.float64)

    def run(
        self,
        *,
        counts_per_rev: int | None,
        dac_bits: int | None,
        payload: float,
        controller: str = "pid",
    ) -> TrackingRun:
        """The run with these settings (None, None: the exact-sensor run).

        Raises:
            InputError: no such run (the message lists the runs there are).
        """
        for r in self.runs:
            if (r.counts_per_rev, r.dac_bits, r.controller) == (
                counts_per_rev, dac_bits, controller
            ) and math.isclose(r.payload, payload):  # fmt: skip
                return r
        have = "; ".join(r.label for r in self.runs)
        raise InputError(
            f"no run with {controller}, {counts_per_rev} counts/rev, {dac_bits} bits, "
            f"{payload:g} kg; the runs are: {have}"
        )

    def table(self) -> str:
        """The settings, then one row per run (the worst motor of each figure)."""
        c = self.cycle
        where = (
            f"on the motor (gear {self.encoder_gear:g})" if self.encoder_gear != 1 else "on the arm"
        )
        lines = [
            f"Delta {self.name}: {self.cycles} cycle(s) of {c.period * 1e3:.1f} ms ({c.timing}, "
            f"{c.peak_g[0]:.3g} g loaded / {c.peak_g[1]:.3g} g unloaded), control and "
            f"integration at {1 / self.dt:g} Hz",
            *(f"  {g.describe()}" for g in self.gains.values()),
            f"  DAC full scale {_fmt(self.full_scale)} N m at the arm; encoder {where}",
            "  tau noise, e noise: the difference from the run with exact positions and torque",
        ]
        for cpr in sorted({r.counts_per_rev for r in self.runs if r.counts_per_rev}):
            lines.append(f"  {cpr:>9,} counts/rev: {self.resolution(cpr):.3g} rad at the arm")
        for bits in sorted({r.dac_bits for r in self.runs if r.dac_bits}):
            lines.append(f"  {bits:>9}-bit DAC: LSB {_fmt(self.lsb(bits))} N m at the arm")
        lines += [
            "controller       payload  sensors                          peak e   RMS e  "
            "platform  peak tau  tau noise  e noise  saturated",
            "                 [kg]                                      [mrad]   [mrad]  "
            "[mm]      [N m]     [N m] RMS  [mrad]   [ms]",
        ]
        for r in self.runs:
            lines.append(
                f"{r.controller:<16} {r.payload:6.3g}   {r.sensors:<31}"
                f"  {r.error_peak.max() * 1e3:7.4g}  {r.error_rms.max() * 1e3:7.4g}"
                f"  {r.platform_error_peak * 1e3:7.3g}  {r.tau_peak.max():8.4g}"
                f"  {r.tau_noise.max():9.3g}  {r.error_noise.max() * 1e3:7.3g}"
                f"  {r.saturated_time * 1e3:8.3g}"
                + (f"  stopped: {r.stopped}" if r.stopped else "")
            )
        return "\n".join(lines)


def _fmt(values: FloatArray) -> str:
    if np.allclose(values, values[0]):
        return f"{values[0]:.4g}"
    return "(" + ", ".join(f"{v:.4g}" for v in values) + ")"


def _nice_ceiling(x: float) -> float:
    """x rounded up to two significant digits (e.g. 742.3 -> 750)."""
    step = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.ceil(x / step - 1e-9) * step


def _repeated(cycle: DeltaCycle, cycles: int) -> trajectory.SampledTrajectory:
    """The cycle repeated ``cycles`` times (it starts and ends at rest at the pick point)."""
    k = len(cycle.t) - 1  # the last sample is the next cycle's first
    t = np.concatenate([cycle.t[:k] + i * cycle.period for i in range(cycles)])
    t = np.append(t, cycles * cycle.period)

    def tile(x: FloatArray) -> FloatArray:
        return np.vstack([np.tile(x[:k], (cycles, 1)), x[-1:]])

    return trajectory.SampledTrajectory(
        t, tile(cycle.theta), tile(cycle.theta_d), tile(cycle.theta_dd)
    )


def _positive(value: object, name: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{name} must be a number {unit}, got {plain(value)!r}")
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{name} must be a finite number > 0 {unit}, got {plain(value)!r}")
    return float(value)


def _sensors(sensors: Sequence[tuple[int, int]]) -> list[tuple[int, int]]:
    out = []
    try:
        pairs = [tuple(s) for s in sensors]
    except TypeError:
        raise InputError(
            f"sensors must be (counts_per_rev, dac_bits) pairs, e.g. {SENSORS}; got {sensors!r}"
        ) from None
    if not pairs:
        raise InputError("sensors must name at least one (counts_per_rev, dac_bits) pair")
    for pair in pairs:
        if len(pair) != 2 or not all(
            isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in pair
        ):
            raise InputError(
                "each sensor must be (counts_per_rev, dac_bits) integers; got "
                f"{plain(tuple(pair))!r}"
            )
        out.append((int(pair[0]), int(pair[1])))
    return out


def tracking_study(
    delta: object,
    cycle: DeltaCycle | None = None,
    *,
    cycles: int = 2,
    sensors: Sequence[tuple[int, int]] = SENSORS,
    payloads: Sequence[float] = (1.0, 0.0),
    controllers: Sequence[str] = ("pid",),
    bandwidth_hz: float = 20.0,
    full_scale: ArrayLike | None = None,
    encoder_on: str = "motor",
    velocity_cutoff_hz: float | None = None,
    dt: float = 1e-3,
    baumgarte: tuple[float, float] = (400.0, 40.0),
) -> TrackingStudy:
    """Run the notes' control study: every controller x payload x (encoder, DAC) pair.

    Args:
        delta: A :class:`~pinmodel.delta.Delta` with masses.
        cycle: The reference cycle; default :func:`~pinmodel.delta.sizing.plan_cycle` (the
            notes' 300 x 25 mm ellipse, 15 g / 30 g, 3.5 Hz, quintic) sampled at 1 / dt.
        cycles: How many cycles to run, >= 1.
        sensors: (encoder counts per revolution, DAC bits) pairs; default the notes' three:
            32,000 / 12, 320,000 / 12, 320,000 / 14.
        payloads: Masses carried by the platform [kg], one set of runs each (notes: 1 and 0).
        controllers: "pid" (per-motor PID plus the model's inverse dynamics along the
            reference) and/or "computed-torque".
        bandwidth_hz: The closed-loop pole of every joint (:func:`pinmodel.control.pole_placement`,
            with the motors' inertia B_ii averaged over the cycle at the
            largest payload) [Hz].
        full_scale: DAC full scale at the arm [N m], scalar or (3,); default the motor's
            peak torque times the gear ratio when the robot file rates it, else 1.5 times the
            largest inverse-dynamics torque of the cycle, rounded up to two digits.
        encoder_on: "motor" (the encoder turns k_r times faster than the arm) or "arm".
        velocity_cutoff_hz: Low-pass cutoff of the velocity estimate [Hz]; None: the raw
            backward difference (as the notes' controller).
        dt: Integration and control period [s] (the cycle's sampling when it is planned here).
        baumgarte: The plant's loop-closure gains (Kp [1/s^2], Kd [1/s]).

    Raises:
        InputError: a bad setting (named), or the cycle cannot be planned (the message of
            :func:`~pinmodel.delta.sizing.plan_cycle`).
    """
    from pinmodel.delta.model import Delta, _payload

    if not isinstance(delta, Delta):
        raise InputError(f"delta must be a pinmodel Delta, got {type(delta).__name__}")
    if delta.kinematic_only:
        raise InputError(f"Delta {delta.name!r} has no mass: there is nothing to control")
    dt = _positive(dt, "dt", "[s]")
    bandwidth_hz = _positive(bandwidth_hz, "bandwidth_hz", "[Hz]")
    if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise InputError(f"cycles must be an integer >= 1, got {plain(cycles)!r}")
    if encoder_on not in ENCODER_SIDES:
        raise InputError(
            f"encoder_on must be one of {', '.join(ENCODER_SIDES)}; got {encoder_on!r}"
        )
    pairs = _sensors(sensors)
    laws = list(controllers) if not isinstance(controllers, str) else [controllers]
    bad = [c for c in laws if c not in CONTROLLERS]
    if bad or not laws:
        raise InputError(
            f"controllers must be among {', '.join(CONTROLLERS)}; got {list(controllers)!r}"
        )
    masses = [_payload(m) for m in payloads]
    if not masses:
        raise InputError("payloads must list at least one mass [kg]")
    if full_scale is not None:
        fs = np.array(control._per_joint(full_scale, "full_scale", 3, positive=True, unit=" [N m]"))
    if cycle is None:
        cycle = plan_cycle(delta, sample_hz=1.0 / dt)
    elif not isinstance(cycle, DeltaCycle):
        raise InputError(f"cycle must be a DeltaCycle (plan_cycle), got {type(cycle).__name__}")
    heaviest = max(masses)
    samples = cycle.theta[:: max(1, len(cycle.t) // 24)]
    inertia = np.mean(np.diagonal(delta.B(samples, heaviest), axis1=1, axis2=2), axis=0)
    gains = {law: control.pole_placement(inertia, bandwidth_hz, law) for law in laws}
    k_r = delta.masses.gear_ratio
    if full_scale is None:
        peak = delta.ratings.peak_torque
        if peak is not None:
            fs = np.full(3, peak * k_r)
        else:
            tau = delta.inverse_dynamics(cycle.theta, cycle.theta_d, cycle.theta_dd, heaviest)
            fs = np.full(3, _nice_ceiling(1.5 * float(np.abs(tau).max())))
    gear = k_r if encoder_on == "motor" else 1.0
    reference = _repeated(cycle, int(cycles))
    runs = []
    for law in laws:
        g = gains[law]
        for m in masses:
            model = delta.with_payload(m)
            plant = delta.plant(m, baumgarte=baumgarte)
            a_priori = control.TabulatedFeedforward(
                reference.t, model.inverse_dynamics(reference.Q, reference.QD, reference.QDD)
            )
            exact = None
            for cpr, bits in [(None, None), *pairs]:
                if law == "pid":
                    ctrl: control.Controller = control.PID(g.Kp, g.Ki, g.Kd, feedforward=a_priori)
                else:
                    ctrl = control.ComputedTorque(model, g.Kp, g.Kd)
                # the exact run keeps the velocity estimator: the differences are the
                # quantisation of the positions and of the torque, nothing else
                kwargs: dict[str, Any] = {
                    "velocity_estimator": control.VelocityEstimator(cutoff_hz=velocity_cutoff_hz),
                    "actuator": control.Actuator(tau_max=fs, dac_bits=bits),
                }
                if cpr is not None:
                    kwargs["encoder"] = control.Encoder(cpr, gear_ratio=gear)
                result = simulate(
                    plant, duration=reference.duration, dt=dt, q0=cycle.theta[0],
                    trajectory=reference, controller=ctrl, progress=False,
                    **kwargs,
                )  # fmt: skip
                run = _measure(delta, law, cpr, bits, m, result, fs, exact)
                exact = exact or run
                runs.append(run)
    return TrackingStudy(delta.name, cycle, int(cycles), gains, fs, float(gear), dt, tuple(runs))


def _measure(
    delta: Any, law: str, cpr: int | None, bits: int | None, m: float,
    result: SimulationResult, fs: FloatArray, exact: TrackingRun | None,
) -> TrackingRun:  # fmt: skip
    e = result.error
    p, p_ref = delta.dgm(result.q), delta.dgm(result.q_ref)
    saturated = np.any(np.abs(result.tau_cmd) >= fs, axis=1)
    step = float(result.t[1] - result.t[0]) if len(result.t) > 1 else 0.0
    if exact is None or len(exact.result.t) != len(result.t):  # the exact run (or it stopped)
        tau_noise, e_noise = np.zeros(3), np.zeros(3)
    else:
        diff = result.tau - exact.result.tau
        tau_noise = np.sqrt(np.mean(diff * diff, axis=0))
        e_noise = np.max(np.abs(e - exact.result.error), axis=0)
    return TrackingRun(
        law, cpr, bits, m, result,
        np.max(np.abs(e), axis=0), np.sqrt(np.mean(e * e, axis=0)),
        float(np.max(np.linalg.norm(p - p_ref, axis=1))),
        np.max(np.abs(result.tau), axis=0), tau_noise, e_noise,
        float(np.count_nonzero(saturated)) * step,
        result.meta.get("stopped"),
    )  # fmt: skip
