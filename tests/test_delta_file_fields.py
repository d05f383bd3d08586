"""Every field of a ``[delta]`` file changes what the documentation says it changes, checked
against computations made here from the field's meaning (the loop geometry, the potential
energy of point masses and rods, the kinetic energy of a rotating arm, the friction law), not
against the package's own formulas."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from pinmodel.delta import Delta, loads_delta
from pinmodel.delta.parallelogram import ParallelogramModel
from pinmodel.simulate import simulate

# every field present, each with a value of its own, so that a field read into the wrong
# place shows
FIELDS: dict[str, dict[str, str]] = {
    "delta": {
        "name": '"fields"',
        "source": '"the test of the file fields"',
        "description": '"every field given"',
        "base_radius": "0.2",
        "platform_radius": "0.05",
        "arm_length": "0.25",
        "forearm_length": "0.6",
        "azimuths": '["-90 deg", "30 deg", "150 deg"]',
        "forearm_spacing": "0.06",
        "theta_limits": '["-40 deg", "100 deg"]',
        "gravity": "[0, 0, -9.81]",
    },
    "delta.mass": {
        "arm_mass": "0.3",
        "arm_com": "0.1",
        "arm_inertia": "1e-3",
        "elbow_mass": "0.05",
        "forearm_mass": "0.1",
        "platform_mass": "0.2",
        "forearm_ratio": '"2/3"',
    },
    "delta.motor": {
        "rotor_inertia": "1e-5",
        "gear_ratio": "10",
        "peak_torque": "1.0",
        "rated_torque": "0.3",
        "max_speed": '"6000 rpm"',
    },
    "delta.friction": {"viscous": "0.0", "coulomb": "0.0"},
}
Z = np.array([0.0, 0.0, 1.0])
# arm angles well inside the workspace of every variant below, batch of 4 [rad]
THETA = np.array([[0.5, 0.5, 0.5], [0.3, 0.6, 0.45], [0.7, 0.2, 0.55], [0.4, 0.8, 0.1]])


def text(**changes: str) -> str:
    """The file with ``table__field="toml value"`` changes (``mass__arm_mass="0.5"``)."""
    tables = {name: dict(fields) for name, fields in FIELDS.items()}
    for key, value in changes.items():
        table, _, field = key.rpartition("__")
        tables["delta." + table if table else "delta"][field] = value
    lines = []
    for name, fields in tables.items():
        lines.append(f"[{name}]")
        lines += [f"{k} = {v}" for k, v in fields.items()]
    return "\n".join(lines) + "\n"


def load(**changes: str) -> Delta:
    return Delta.from_spec(loads_delta(text(**changes), "fields.toml"))


def unit_vectors(azimuths_deg: tuple[float, float, float]) -> np.ndarray:
    return np.array(
        [[math.cos(math.radians(a)), math.sin(math.radians(a)), 0.0] for a in azimuths_deg]
    )


def on_axis(R: float, r: float, LA: float, LB: float, th: float) -> np.ndarray:
    """The platform for three equal arm angles, by symmetry on the axis: each elbow is at
    radius R + L_A cos th and height -L_A sin th, each platform joint at radius r, so
    (R - r + L_A cos th)^2 + (z + L_A sin th)^2 = L_B^2 with the platform below the elbows."""
    rho = R - r + LA * math.cos(th)
    return np.array([0.0, 0.0, -LA * math.sin(th) - math.sqrt(LB * LB - rho * rho)])


def loop_lengths(p: np.ndarray, T: np.ndarray, R: float, r: float, LA: float, e: np.ndarray):  # type: ignore[no-untyped-def]
    """|p + r e_i - A_i| with A_i = R e_i + L_A (cos th_i e_i - sin th_i z), (N, 3)."""
    c, s = np.cos(T)[..., None], np.sin(T)[..., None]
    A = R * e + LA * (c * e - s * Z)
    return np.linalg.norm(p[:, None, :] + r * e - A, axis=2)


# -- geometry ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("field", "value", "dims"),
    [
        ("base_radius", "0.26", (0.26, 0.05, 0.25, 0.6)),
        ("platform_radius", "0.09", (0.2, 0.09, 0.25, 0.6)),
        ("arm_length", "0.32", (0.2, 0.05, 0.32, 0.6)),
        ("forearm_length", "0.7", (0.2, 0.05, 0.25, 0.7)),
    ],
)
def test_a_length_moves_the_platform_as_the_loops_predict(
    field: str, value: str, dims: tuple[float, float, float, float]
) -> None:
    base, changed = load(), load(**{field: value})
    R, r, LA, LB = dims
    th = 0.5
    p = changed.dgm([th, th, th])
    assert_close(p, on_axis(R, r, LA, LB, th), 1e-12, what=f"{field}: DGM on the axis")
    moved = np.abs(p - base.dgm([th, th, th])).max()
    assert moved > 1e-3, f"{field} = {value} did not move the platform"
    # off the axis: the IGM's angles close the three loops of the changed dimensions
    P = changed.dgm(THETA)
    T = changed.igm(P)
    e = unit_vectors((-90.0, 30.0, 150.0))
    assert_close(loop_lengths(P, T, R, r, LA, e), LB, 1e-12, what=f"{field}: |A_i - P_i|")


def test_the_azimuths_turn_the_robot_about_its_axis() -> None:
    base = load()
    turned = load(azimuths='["-70 deg", "50 deg", "170 deg"]')  # every arm 20 deg further
    a = math.radians(20.0)
    Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    assert_close(turned.dgm(THETA), base.dgm(THETA) @ Rz.T, 1e-12, what="p turns with the arms")
    # an uneven set: the loops close with the unit vectors of these azimuths
    uneven = load(azimuths='["-90 deg", "30 deg", "160 deg"]')
    P = uneven.dgm(THETA)
    e = unit_vectors((-90.0, 30.0, 160.0))
    assert_close(loop_lengths(P, THETA, 0.2, 0.05, 0.25, e), 0.6, 1e-12, what="uneven azimuths")
    assert np.abs(P - base.dgm(THETA)).max() > 1e-3


def test_the_forearm_spacing_is_the_parallelograms_width_and_leaves_the_dynamics() -> None:
    narrow, wide = load(), load(forearm_spacing="0.1")
    theta = THETA[1]
    for d, s in ((narrow, 0.06), (wide, 0.1)):
        full = ParallelogramModel(d.geometry, d.masses)
        q = full.tree_state(theta, np.zeros(3), np.zeros(3))[0]
        pin.forwardKinematics(full.model, full.data, q)
        e = unit_vectors((-90.0, 30.0, 150.0))
        t = np.cross(Z, e)
        for i, (a, b) in enumerate(full.rod_joints):
            A = 0.2 * e[i] + 0.25 * (math.cos(theta[i]) * e[i] - math.sin(theta[i]) * Z)
            assert_close(full.data.oMi[a].translation, A - s / 2 * t[i], 1e-12, what="rod a")
            assert_close(full.data.oMi[b].translation, A + s / 2 * t[i], 1e-12, what="rod b")
    # the one-rod model (what the package computes with) does not see the width
    rng = np.random.default_rng(5)
    TD, TDD = rng.normal(size=(2, 4, 3))
    np.testing.assert_array_equal(
        wide.inverse_dynamics(THETA, TD, TDD), narrow.inverse_dynamics(THETA, TD, TDD)
    )


def test_the_theta_limits_bound_the_usable_workspace_and_the_run() -> None:
    wide, tight = load(), load(theta_limits='["-40 deg", "25 deg"]')
    assert_close(tight.lower, np.full(3, math.radians(-40)), 1e-15)
    assert_close(tight.upper, np.full(3, math.radians(25)), 1e-15)
    # a point whose arms are all at 0.5 rad (28.6 deg): within 100 deg, beyond 25 deg
    p = on_axis(0.2, 0.05, 0.25, 0.6, 0.5)
    assert wide.solve_igm(p).within_limits.all()
    res = tight.solve_igm(p)
    assert res.reachable.all()  # the limits do not change the geometry...
    assert not res.within_limits.any()  # ...only what counts as usable
    # and the simulation's bookkeeping: the arms fall from 0.40 rad, past an upper limit of
    # 0.42 rad (23.9 deg), which the wide limits do not reach
    th0 = np.full(3, 0.40)
    low = load(theta_limits='["-40 deg", 0.42]')
    events = simulate(low, duration=0.15, dt=1e-3, q0=th0).meta["limit_events"]
    assert {e["joint"] for e in events} == {"motor1", "motor2", "motor3"}
    assert all(e["q"] > 0.42 for e in events)
    assert simulate(wide, duration=0.15, dt=1e-3, q0=th0).meta["limit_events"] == []


# -- masses and gravity -----------------------------------------------------------------------
def holding_torques(
    d: Delta,
    T: np.ndarray,
    *,
    arm: tuple[float, float] = (0.3, 0.1),
    elbow: float = 0.05,
    forearm: float = 0.1,
    platform: float = 0.2,
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81),
) -> np.ndarray:
    """g(theta) = dU/dtheta by central differences of the potential energy of point masses
    and uniform rods, U = -sum_k m_k g . x_k: per arm its mass at L_c along the arm, the elbow
    mass at A_i, each forearm at the middle of A_i P_i, the platform mass at p (p from the
    robot's DGM, itself checked against the loops above)."""
    g = np.asarray(gravity)
    geo = d.geometry
    e, LA, R, r = geo.e, geo.arm_length, geo.base_radius, geo.platform_radius
    m_arm, com = arm

    def U(T: np.ndarray) -> np.ndarray:
        c, s = np.cos(T)[..., None], np.sin(T)[..., None]
        radial = c * e - s * Z
        arm_com = R * e + com * radial
        A = R * e + LA * radial
        p = d.dgm(T)
        mid = 0.5 * (A + p[:, None, :] + r * e)
        heights = (
            m_arm * arm_com.sum(axis=1)
            + elbow * A.sum(axis=1)
            + forearm * mid.sum(axis=1)
            + platform * p
        )
        return np.asarray(-heights @ g)

    h = 1e-6
    return np.stack([(U(T + h * k) - U(T - h * k)) / (2 * h) for k in np.eye(3)], axis=-1)


def still(T: np.ndarray) -> np.ndarray:
    return np.zeros_like(T)


@pytest.mark.parametrize(
    ("change", "masses"),
    [
        ({"mass__arm_mass": "0.9"}, {"arm": (0.9, 0.1)}),
        ({"mass__arm_com": "0.2"}, {"arm": (0.3, 0.2)}),
        ({"mass__elbow_mass": "0.4"}, {"elbow": 0.4}),
        ({"mass__forearm_mass": "0.5"}, {"forearm": 0.5}),
        ({"mass__platform_mass": "1.7"}, {"platform": 1.7}),
        ({"gravity": "[1.5, -2, -9.81]"}, {"gravity": (1.5, -2.0, -9.81)}),
    ],
)
def test_a_mass_or_gravity_changes_the_holding_torques_as_the_potential_predicts(
    change: dict[str, str], masses: dict[str, object]
) -> None:
    base, changed = load(), load(**change)
    tau = changed.g(THETA)
    # central differences of U: truncation ~1e-12, rounding ~1e-10 N m
    assert_close(tau, holding_torques(changed, THETA, **masses), 1e-8, what=str(change))  # type: ignore[arg-type]
    assert np.abs(tau - base.g(THETA)).max() > 1e-2, f"{change} left g(theta) unchanged"


def test_a_heavier_platform_adds_m_g_through_the_jacobian() -> None:
    """The extra holding torque of 1.5 kg more on the platform is J^T (-m g), with J from
    central differences of the platform position (virtual work)."""
    base, heavy = load(), load(mass__platform_mass="1.7")
    h = 1e-6
    J = np.stack(
        [(base.dgm(THETA + h * k) - base.dgm(THETA - h * k)) / (2 * h) for k in np.eye(3)], -1
    )
    extra = np.einsum("nji,j->ni", J, -1.5 * np.array([0.0, 0.0, -9.81]))
    assert_close(heavy.g(THETA) - base.g(THETA), extra, 1e-8, what="J^T m g")


def test_the_arm_inertia_adds_to_each_motors_own_inertia_only() -> None:
    """An arm turning about its motor axis at theta_d_i has the kinetic energy
    (I + m L_c^2) theta_d_i^2 / 2: 1e-3 kg m^2 more about the CoM is 1e-3 more on B_ii, nothing
    elsewhere, and no holding torque."""
    base, changed = load(), load(mass__arm_inertia="2e-3")
    assert_close(
        changed.B(THETA) - base.B(THETA), np.broadcast_to(1e-3 * np.eye(3), (4, 3, 3)), 1e-12
    )
    assert_close(changed.g(THETA), base.g(THETA), 1e-12, what="no weight in an inertia")


@pytest.mark.parametrize(
    ("change", "armature"),
    [
        ({"motor__rotor_inertia": "4e-5"}, 10.0**2 * 4e-5),
        ({"motor__gear_ratio": "25"}, 25.0**2 * 1e-5),
        ({"motor__rotor_inertia": "0", "motor__gear_ratio": "3"}, 0.0),
    ],
)
def test_the_rotor_and_gear_add_k_r_squared_I_m_to_the_reduced_inertia(
    change: dict[str, str], armature: float
) -> None:
    base, changed = load(), load(**change)
    expected = (armature - 10.0**2 * 1e-5) * np.eye(3)
    assert_close(changed.B(THETA) - base.B(THETA), np.broadcast_to(expected, (4, 3, 3)), 1e-12)


def test_the_forearm_ratio_moves_the_simplified_models_forearm_mass() -> None:
    """Codourey's lumping: ratio m_f at each elbow, (1 - ratio) m_f of each forearm on the
    platform; the multibody model ignores the ratio."""
    for ratio, text_ in ((2.0 / 3.0, '"2/3"'), (0.25, "0.25")):
        d = load(mass__forearm_ratio=text_)
        simplified = d.inverse_dynamics(THETA, still(THETA), still(THETA), model="simplified")
        lumped = holding_torques(
            d, THETA, elbow=0.05 + ratio * 0.1, forearm=0.0, platform=0.2 + 3 * (1 - ratio) * 0.1
        )
        assert_close(simplified, lumped, 1e-8, what=f"simplified g, ratio {ratio}")
    assert_close(load(mass__forearm_ratio="0.25").g(THETA), load().g(THETA), 0, what="multibody")


@pytest.mark.parametrize("model", ["multibody", "simplified"])
def test_the_friction_fields_add_F_v_theta_d_plus_F_s_sgn_theta_d(model: str) -> None:
    base = load()
    rubbing = load(friction__viscous="0.3", friction__coulomb="0.2")
    TD = np.array([[1.5, -0.5, 0.0], [-2.0, 0.25, 1.0], [0.0, 0.0, -0.1], [3.0, -3.0, 0.5]])
    TDD = np.random.default_rng(2).normal(size=(4, 3))
    extra = rubbing.inverse_dynamics(THETA, TD, TDD, model=model) - base.inverse_dynamics(
        THETA, TD, TDD, model=model
    )
    assert_close(extra, 0.3 * TD + 0.2 * np.sign(TD), 1e-12, what="tau_f")
    assert extra[0, 2] == 0.0  # no Coulomb torque at rest


def test_the_plant_feels_the_friction_of_the_file() -> None:
    """The simulated closed chain under tau with friction is the frictionless one under
    tau - F_v theta_d - F_s sgn(theta_d)."""
    base, rubbing = load().plant(), load(friction__viscous="0.3", friction__coulomb="0.2").plant()
    theta, theta_d = THETA[1], np.array([1.0, -2.0, 0.0])
    x, xd = base.initial_state(theta, theta_d)
    tau = np.array([0.5, -0.2, 0.1])
    friction = 0.3 * theta_d + 0.2 * np.sign(theta_d)
    assert_close(rubbing(x, xd, tau), base(x, xd, tau - friction), 1e-10, what="plant")


# -- identity and ratings ---------------------------------------------------------------------
def test_the_names_reach_the_robot_and_its_description() -> None:
    spec = loads_delta(text(name='"other"', source='"a catalogue"', description='"a note"'))
    d = Delta.from_spec(spec)
    assert (d.name, d.source, spec.description) == ("other", "a catalogue", "a note")
    info = str(d)
    assert "robot       other" in info
    assert "source      a catalogue" in info


def test_the_ratings_are_read_in_si_units_at_the_motor_shaft() -> None:
    d = load(motor__peak_torque="2.5", motor__rated_torque="0.8", motor__max_speed='"3000 rpm"')
    assert d.ratings.peak_torque == 2.5
    assert d.ratings.rated_torque == 0.8
    assert d.ratings.max_speed == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-15)
    assert load(motor__max_speed="314.0").ratings.max_speed == 314.0  # a number: rad/s
    assert "peak 2.5 N m, rated 0.8 N m, max speed 3000 rpm" in str(d)
