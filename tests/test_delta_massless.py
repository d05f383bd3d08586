"""A Delta without masses, or without rotor data: kinematic answers, clear refusals, and no
LinAlgError, RuntimeWarning, nan or inf anywhere on the way (every test here turns NumPy's
warnings into errors)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.cli import main
from pinmodel.delta import Delta, loads_delta, sizing
from pinmodel.delta.check import DELTA_TOLERANCES, check_delta
from pinmodel.errors import ModelError
from pinmodel.simulate import simulate

pytestmark = pytest.mark.filterwarnings("error")

GEOMETRY = """
[delta]
name = "bare"
base_radius = 0.2
platform_radius = 0.05
arm_length = 0.25
forearm_length = 0.6
"""
KINEMATIC = {
    "DGM(IGM(p)) = p",
    "IGM(DGM(theta)) = theta",
    "J = dp/dtheta (finite differences)",
    "loops closed (Pinocchio kinematics)",
    "J_c v = 0 (Pinocchio constraint Jacobian)",
}
NOT_A_NUMBER = re.compile(r"\b(nan|inf)\b", re.IGNORECASE)
CYCLE = dict(
    center=(0.0, 0.0, -0.55), travel=0.1, lift=0.02, loaded_g=3.0, unloaded_g=5.0,
    cycle_hz=1.0, sample_hz=100.0,
)  # fmt: skip


@pytest.fixture(scope="module")
def bare() -> Delta:
    return Delta.from_spec(loads_delta(GEOMETRY, "bare.toml"))


def test_the_check_of_a_massless_delta_is_kinematic(bare: Delta) -> None:
    assert bare.kinematic_only
    report = check_delta(bare, samples=8)
    assert set(report.quantities) == KINEMATIC
    assert report.ok
    skipped = dict(report.skipped)
    assert set(skipped) == set(DELTA_TOLERANCES) - KINEMATIC
    assert set(skipped.values()) == {"the model has no mass"}
    table = report.table()
    assert "not checked: " in table
    assert "(the model has no mass)" in table
    assert not NOT_A_NUMBER.search(table), table


def test_cli_check_of_a_massless_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bare.toml"
    path.write_text(GEOMETRY)
    assert main(["check", str(path), "--samples", "5"]) == 0
    out = capsys.readouterr()
    assert "(the model has no mass)" in out.out
    assert "all quantities within tolerance" in out.out
    assert not NOT_A_NUMBER.search(out.out)
    assert out.err == ""


@pytest.mark.parametrize("mass", ["platform_mass = 0.2", "forearm_mass = 0.1", "elbow_mass = 0.1"])
def test_the_check_of_a_delta_with_one_mass_passes(mass: str) -> None:
    """A single mass leaves the tree's mass matrix singular (a forearm mass alone leaves the
    platform's translation without inertia): the KKT solve must take over, not give inf."""
    d = Delta.from_spec(loads_delta(GEOMETRY + f"[delta.mass]\n{mass}\n"))
    report = check_delta(d, samples=6)
    table = report.table()
    assert report.ok, table
    assert set(report.quantities) > KINEMATIC
    assert not NOT_A_NUMBER.search(table), table


def test_forward_dynamics_without_mass_is_refused_and_a_payload_falls_freely(bare: Delta) -> None:
    theta = bare.igm([0.02, -0.03, -0.55])
    zero = np.zeros(3)
    with pytest.raises(ModelError, match="bare: the model has no mass"):
        bare.forward_dynamics(theta, zero, zero)
    with pytest.raises(ModelError, match="nothing to simulate"):
        simulate(bare, duration=0.01)
    # a payload alone under no torque falls at g: J theta_dd = g (at rest, J_dot theta_d = 0),
    # with J from central differences of the DGM
    h = 1e-6
    J = np.stack(
        [(bare.dgm(theta + h * e) - bare.dgm(theta - h * e)) / (2 * h) for e in np.eye(3)], -1
    )
    acc = bare.forward_dynamics(theta, zero, zero, payload=0.5)
    assert_close(J @ acc, [0.0, 0.0, -9.81], 1e-7, what="free fall")


def test_a_massless_delta_is_not_sized(bare: Delta) -> None:
    with pytest.raises(ModelError, match=r"'bare' has no mass .*plan_cycle"):
        sizing.size(bare, **CYCLE)  # type: ignore[arg-type]
    with pytest.raises(ModelError, match=r"'bare' has no mass"):
        sizing.gear_choice(bare, [10.0], rotor_inertia=1e-5, **CYCLE)  # type: ignore[arg-type]
    # its kinematics is still there
    cycle = sizing.plan_cycle(bare, **CYCLE)  # type: ignore[arg-type]
    assert np.isfinite(cycle.theta_d).all()


def test_a_delta_without_rotor_data_prints_no_inf(capsys: pytest.CaptureFixture[str]) -> None:
    clavel = Delta.load("clavel_delta")  # the library Delta the source gives no motor for
    assert clavel.masses.rotor_inertia == 0.0
    assert main(["info", "clavel_delta"]) == 0
    info = capsys.readouterr().out
    assert "no rotor data" in info
    assert "none given" in info  # no ratings either
    assert not NOT_A_NUMBER.search(info), info
    s = sizing.size(clavel, payload=0.1, **CYCLE)  # type: ignore[arg-type]
    assert s.inertia_ratio is None
    assert s.reflected_inertia == 0.0
    table = s.table()
    assert "n/a (no rotor data" in table
    assert not NOT_A_NUMBER.search(table), table
    # with a rotor, the ratio is the load inertia over k_r^2 I_m
    geared = Delta._of(
        clavel.geometry,
        type(clavel.masses)(**{**vars(clavel.masses), "rotor_inertia": 2e-5, "gear_ratio": 5.0}),
        clavel.name, clavel.source, clavel.ratings,
    )  # fmt: skip
    g = sizing.size(geared, payload=0.1, **CYCLE)  # type: ignore[arg-type]
    assert g.inertia_ratio is not None
    assert_close(g.inertia_ratio, g.load_inertia / (25 * 2e-5), 1e-12, what="load / rotor")
    assert "n/a" not in g.table()
