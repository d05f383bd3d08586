"""Whether a Delta assembles: dimensions that can never close the loops are refused where
they enter (the file, the constructor), and arm angles that do not close them are refused
before a simulation runs, named as the caller knows them."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from helpers import assert_close
from pinmodel import trajectory
from pinmodel.cli import main
from pinmodel.delta import AssemblyError, Delta, loads_delta
from pinmodel.errors import DHFileError, ModelError
from pinmodel.simulate import simulate

FILE = """
[delta]
name = "t"
base_radius = {R}
platform_radius = {r}
arm_length = {LA}
forearm_length = {LB}
[delta.mass]
platform_mass = 0.2
"""
# arm angles at which the RL5's forearms cannot meet (two arms up and back, one down) [rad]
APART = [0.86, -1.45, -2.88]


def spec(R: float, r: float, LA: float, LB: float):  # type: ignore[no-untyped-def]
    return loads_delta(FILE.format(R=R, r=r, LA=LA, LB=LB), "short.toml")


@pytest.mark.parametrize(
    ("dims", "numbers"),
    [
        ((0.2, 0.05, 0.05, 0.05), "|0.2 - 0.05| = 0.15 m .* 0.05 \\+ 0.05 = 0.1 m"),
        ((0.05, 0.3, 0.1, 0.1), "|0.05 - 0.3| = 0.25 m .* 0.1 \\+ 0.1 = 0.2 m"),  # r > R
    ],
)
def test_arms_that_never_reach_the_platform_are_refused_at_load(
    dims: tuple[float, float, float, float], numbers: str
) -> None:
    with pytest.raises(DHFileError) as info:
        spec(*dims)
    message = str(info.value)
    assert message.startswith("short.toml: [delta]: the arms can never meet the platform")
    for field in ("base_radius", "platform_radius", "arm_length", "forearm_length"):
        assert field in message
    assert re.search(numbers, message), message
    assert "expected |R - r| <= L_A + L_B" in message
    with pytest.raises(ModelError, match="can never meet the platform"):
        Delta(*dims)


def test_the_bound_is_sharp() -> None:
    """|R - r| = L_A + L_B (exact binary numbers): the one configuration left has every arm
    pointing at the axis, the forearm in line, the platform at the base's centre."""
    d = Delta.from_spec(spec(0.5, 0.125, 0.125, 0.25))
    # a double root: a rounding of 1e-17 m^2 in h^2 (cos(pi) is not exact) shows as sqrt of it
    assert_close(d.dgm([math.pi] * 3), np.zeros(3), 1e-8, what="the single assembly")
    with pytest.raises(DHFileError, match="can never meet"):
        spec(0.5, 0.125, 0.125, 0.2499)


def test_a_long_forearm_always_assembles() -> None:
    """Lengthening the forearm never prevents assembly: the platform hangs lower (the RL5's
    forearm is longer than R - r + L_A too). On the axis, by symmetry, equal arm angles give
    z = -L_A sin th - sqrt(L_B^2 - (R - r + L_A cos th)^2)."""
    d = Delta.from_spec(spec(0.2, 0.05, 0.25, 60.0))
    th = 0.3
    rho = 0.15 + 0.25 * math.cos(th)
    z = -0.25 * math.sin(th) - math.sqrt(60.0**2 - rho**2)
    assert_close(d.dgm([th] * 3), [0.0, 0.0, z], 1e-9, what="hanging platform")


def test_clustered_azimuths_are_judged_by_the_circle_they_need() -> None:
    """Three arms within 35 deg of each other: the points (R - r) e_i fit in a circle much
    smaller than |R - r| = 0.5 m > L_A + L_B, and this robot does assemble."""
    d = Delta(0.5, 0.0, 0.1, 0.35, azimuths=(0.0, 0.3, 0.6))
    theta = np.array([0.67, 1.44, 0.27])
    p = d.dgm(theta)
    e = np.array([[math.cos(a), math.sin(a), 0.0] for a in (0.0, 0.3, 0.6)])
    A = 0.5 * e + 0.1 * (np.cos(theta)[:, None] * e - np.sin(theta)[:, None] * [0.0, 0.0, 1.0])
    assert_close(np.linalg.norm(p - A, axis=1), 0.35, 1e-12, what="the loops close")
    # and too short even for that circle: 0.5 sin(0.3) = 0.148 m
    with pytest.raises(ModelError, match=r"at least 0\.14776\d* m .*clustered azimuths"):
        Delta(0.5, 0.0, 0.07, 0.07, azimuths=(0.0, 0.3, 0.6))


# -- arm angles -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def rl5() -> Delta:
    return Delta.load("rl5_delta")


def test_check_assembly_names_what_and_where(rl5: Delta) -> None:
    home = rl5.home()
    rl5.check_assembly(home, "q0")  # assembles: nothing raised
    with pytest.raises(
        AssemblyError,
        match=re.escape("q0 = [0.86, -1.45, -2.88] rad cannot be assembled: the forearms are "),
    ):
        rl5.check_assembly(APART, "q0")
    with pytest.raises(AssemblyError, match=re.escape("path[1] = [0.86, -1.45, -2.88] rad")):
        rl5.check_assembly([home, APART, APART], "path")


@pytest.mark.parametrize("on", ["delta", "plant"])
def test_simulate_refuses_a_start_or_an_end_that_does_not_assemble(rl5: Delta, on: str) -> None:
    robot = rl5 if on == "delta" else rl5.plant(payload=0.5)
    home, apart = rl5.home(), np.array(APART)
    with pytest.raises(AssemblyError, match=re.escape("q0 = [0.86, -1.45, -2.88] rad")):
        simulate(robot, duration=0.1, q0=apart)
    with pytest.raises(AssemblyError, match=re.escape("q0 = [0.86, -1.45, -2.88] rad")):
        simulate(robot, duration=0.1, trajectory=trajectory.Cubic(apart, home, 0.05))  # q0 = start
    with pytest.raises(
        AssemblyError, match=re.escape("the reference q_d(0.05 s) = [0.86, -1.45, -2.88] rad")
    ):
        simulate(robot, duration=0.1, q0=home, trajectory=trajectory.Cubic(home, apart, 0.05))
    # the run ends before the trajectory does: its last reference is what must assemble
    run = simulate(
        robot, duration=0.01, q0=home, trajectory=trajectory.Cubic(home, home + 0.05, 1.0)
    )
    assert run.meta["stopped"] is None


def test_cli_simulate_refuses_an_unassemblable_start_in_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run.npz"
    code = main([
        "simulate", "rl5_delta", "--controller", "none", "--q0", ",".join(map(str, APART)),
        "--duration", "0.05", "-o", str(out),
    ])  # fmt: skip
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "q0 = [0.86, -1.45, -2.88] rad cannot be assembled" in err
    assert not out.exists()
