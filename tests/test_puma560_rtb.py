"""The library's PUMA 560 is roboticstoolbox-python's Puma560, motors and friction included.

The expected values are computed here, independently of pinmodel: a recursive Newton-Euler in
the link-frame form Corke uses for standard DH (Luh, Walker, Paul 1980; P. Corke, "Robotics,
Vision and Control", sec. 9.1), from RTB's published parameters written below as numbers:

    petercorke/robotics-toolbox-python, roboticstoolbox/models/DH/Puma560.py
    (commit fe8aa9ebdbcb86158a9fabd152de837b3e683fec): d, a, alpha, m, r, I, Jm, G, B, Tc;
    d1 = base = 26.45 inch.

The motor model is RTB's Link.friction and rne (roboticstoolbox/robot/Link.py): the joint
torque gains G^2 Jm qdd and -tau_friction, with tau_friction = -|G| (B |G| qd + Tc), where
Tc = Tc[0] when qd > 0, Tc[1] (negative) when qd < 0 and 0 at rest. Gravity is RTB's default
[0, 0, -9.81] m/s^2 in the base frame.

Link 1 and 3 of these published tensors break the triangle inequality; the library's file uses
a dynamically equivalent pair (see robots/puma560.toml). The comparison below is made against the
published tensors, so it also verifies that the fix changes no dynamics.

Tolerance 1e-12 (absolute, plus 1e-12 relative for torques of tens of N m): two float64
evaluations of the same mechanics differ by rounding only.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from helpers import assert_close
from pinmodel.dh import loads_dh
from pinmodel.errors import DHFileError
from pinmodel.robot import Robot

# -- RTB's published parameters (Puma560.py, commit above) -----------------------------------
INCH = 0.0254
D = [26.45 * INCH, 0.0, 0.15005, 0.4318, 0.0, 0.0]
A = [0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0]
ALPHA = [math.pi / 2, 0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, 0.0]
MASS = [0.0, 17.4, 4.8, 0.82, 0.34, 0.09]
R_COM = [
    [0.0, 0.0, 0.0],
    [-0.3638, 0.006, 0.2275],
    [-0.0203, -0.0141, 0.070],
    [0.0, 0.019, 0.0],
    [0.0, 0.0, 0.0],
    [0.0, 0.0, 0.032],
]
I_DIAG = [  # [Ixx, Iyy, Izz] about the COM, products zero
    [0.0, 0.35, 0.0],
    [0.13, 0.524, 0.539],
    [0.066, 0.086, 0.0125],
    [1.8e-3, 1.3e-3, 1.8e-3],
    [0.3e-3, 0.4e-3, 0.3e-3],
    [0.15e-3, 0.15e-3, 0.04e-3],
]
JM = [200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6]
G = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686]
B_MOTOR = [1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6]
TC = [
    [0.395, -0.435],
    [0.126, -0.071],
    [0.132, -0.105],
    [11.2e-3, -16.9e-3],
    [9.26e-3, -14.5e-3],
    [3.96e-3, -10.5e-3],
]
GRAVITY = np.array([0.0, 0.0, -9.81])
N = 6
TOL = 1e-12


# -- an independent model: DH products and Newton-Euler in link frames -----------------------
def _A(i: int, q_i: float) -> np.ndarray:
    """A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha), written out."""
    ct, st = math.cos(q_i), math.sin(q_i)
    ca, sa = math.cos(ALPHA[i]), math.sin(ALPHA[i])
    return np.array(
        [
            [ct, -st * ca, st * sa, A[i] * ct],
            [st, ct * ca, -ct * sa, A[i] * st],
            [0.0, sa, ca, D[i]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def _frames(q: np.ndarray) -> list[np.ndarray]:
    T = [np.eye(4)]
    for i in range(N):
        T.append(T[-1] @ _A(i, q[i]))
    return T


def _jacobian(q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian in the base frame: [z_{i-1} x (p_e - p_{i-1}); z_{i-1}]."""
    T = _frames(q)
    p_e = T[-1][:3, 3]
    J = np.zeros((6, N))
    for i in range(N):
        z, p = T[i][:3, 2], T[i][:3, 3]
        J[:3, i] = np.cross(z, p_e - p)
        J[3:, i] = z
    return J


def _rtb_friction(qd: np.ndarray) -> np.ndarray:
    """-tau_friction of RTB's Link.friction: |G| (B |G| qd + Tc(sign of qd))."""
    out = np.zeros(N)
    for i in range(N):
        tc = TC[i][0] if qd[i] > 0 else (TC[i][1] if qd[i] < 0 else 0.0)
        out[i] = abs(G[i]) * (B_MOTOR[i] * abs(G[i]) * qd[i] + tc)
    return out


def _rne(
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    gravity: np.ndarray = GRAVITY,
    motors: bool = True,
) -> np.ndarray:
    """Corke's standard-DH RNE: vectors of link i in frame i, base acceleration -g."""
    z0 = np.array([0.0, 0.0, 1.0])
    Rs, ps = [], []
    for i in range(N):
        Ai = _A(i, q[i])
        Rs.append(Ai[:3, :3])
        # origin of frame i from origin of frame i-1, in frame i
        ps.append(np.array([A[i], D[i] * math.sin(ALPHA[i]), D[i] * math.cos(ALPHA[i])]))
    w, wd, vd = np.zeros(3), np.zeros(3), -np.asarray(gravity, dtype=float)
    Fs, Ns = [], []
    for i in range(N):
        Rt = Rs[i].T
        wd = Rt @ (wd + z0 * qdd[i] + np.cross(w, z0 * qd[i]))
        w = Rt @ (w + z0 * qd[i])
        vd = np.cross(wd, ps[i]) + np.cross(w, np.cross(w, ps[i])) + Rt @ vd
        r = np.array(R_COM[i])
        vdc = np.cross(wd, r) + np.cross(w, np.cross(w, r)) + vd
        inertia = np.diag(I_DIAG[i])
        Fs.append(MASS[i] * vdc)
        Ns.append(inertia @ wd + np.cross(w, inertia @ w))
    tau = np.zeros(N)
    f, n = np.zeros(3), np.zeros(3)
    for i in range(N - 1, -1, -1):
        R_next = Rs[i + 1] if i + 1 < N else np.eye(3)
        f_next, n_next = R_next @ f, R_next @ n  # link i+1's action, in frame i
        r = np.array(R_COM[i])
        n = n_next + np.cross(ps[i], f_next) + np.cross(ps[i] + r, Fs[i]) + Ns[i]
        f = f_next + Fs[i]
        tau[i] = n @ (Rs[i].T @ z0)  # joint i's axis z_{i-1}, in frame i
    if motors:
        tau += np.array(G) ** 2 * np.array(JM) * qdd + _rtb_friction(qd)
    return tau


def _inertia_matrix(q: np.ndarray) -> np.ndarray:
    zero = np.zeros(N)
    return np.column_stack([_rne(q, zero, np.eye(N)[j], np.zeros(3)) for j in range(N)])


def _coriolis(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C with C_ij = sum_k c_ijk qd_k from the velocity-quadratic RNE terms, by polarisation:
    c_ijj = rne(e_j), 2 c_ijk = rne(e_j + e_k) - rne(e_j) - rne(e_k) (friction and gravity
    off). The symmetric coefficients of the quadratic form are the Christoffel symbols."""
    zero = np.zeros(N)

    def quad(v: np.ndarray) -> np.ndarray:
        return _rne(q, v, zero, np.zeros(3), motors=False)

    E = np.eye(N)
    single = [quad(E[j]) for j in range(N)]
    c = np.zeros((N, N, N))
    for j in range(N):
        c[:, j, j] = single[j]
        for k in range(j + 1, N):
            c[:, j, k] = c[:, k, j] = 0.5 * (quad(E[j] + E[k]) - single[j] - single[k])
    return np.einsum("ijk,k->ij", c, qd)


# -- the comparison ---------------------------------------------------------------------------
def _states(robot: Robot, count: int = 12) -> list[tuple[np.ndarray, ...]]:
    rng = np.random.default_rng(560)
    out = []
    for k in range(count):
        q = robot.random_q(seed=rng)
        qd = rng.normal(size=N) * 1.5
        if k % 2:
            qd = -qd  # both signs of every joint's velocity over the run
        if k % 3 == 0:
            qd[k % N] = 0.0  # a joint at rest: no Coulomb torque
        out.append((q, qd, rng.normal(size=N)))
    return out


def _report(diffs: dict[str, float], key: str, actual: np.ndarray, expected: np.ndarray) -> None:
    diffs[key] = max(diffs.get(key, 0.0), float(np.max(np.abs(actual - expected))))
    assert_close(actual, expected, TOL, TOL, what=key)


def test_puma560_equals_rtb_puma560() -> None:
    robot = Robot.from_dh("puma560")
    diffs: dict[str, float] = {}
    for q, qd, qdd in _states(robot):
        _report(diffs, "fk", robot.fk(q), _frames(q)[-1])
        _report(diffs, "J", robot.J(q), _jacobian(q))
        B = _inertia_matrix(q)
        _report(diffs, "B", robot.B(q), B)
        _report(diffs, "C", robot.C(q, qd), _coriolis(q, qd))
        _report(diffs, "g", robot.g(q), _rne(q, np.zeros(N), np.zeros(N), motors=False))
        tau = _rne(q, qd, qdd)
        _report(diffs, "RNEA", robot.inverse_dynamics(q, qd, qdd), tau)
        _report(diffs, "friction", robot.friction(qd), _rtb_friction(qd))
        # forward dynamics: B qdd = tau - (rne at qdd = 0), all from the independent model
        expected_qdd = np.linalg.solve(B, tau - _rne(q, qd, np.zeros(N)))
        _report(diffs, "ABA", robot.forward_dynamics(q, qd, tau), expected_qdd)
    print("max |pinmodel - independent RTB model|:", {k: f"{v:.1e}" for k, v in diffs.items()})


def test_the_fix_is_needed_and_minimal() -> None:
    """c = 0.00375 is the smallest shift making link 3 physical: a smaller one is refused."""
    from pinmodel.library import resolve_dh

    original = resolve_dh("puma560").read_text(encoding="utf-8")
    shifted = original.replace(
        "inertia = { xx = 0.06975, yy = 0.086, zz = 0.01625 }",
        "inertia = { xx = 0.0697, yy = 0.086, zz = 0.0162 }",  # c = 0.0037
    )
    assert shifted != original
    with pytest.raises(DHFileError, match=r"link 3\.inertial\.inertia: .*triangle inequality"):
        loads_dh(shifted, path="puma.toml")


def test_published_tensors_load_with_the_opt_in_and_give_the_same_dynamics() -> None:
    from pinmodel.errors import NonPhysicalInertiaWarning
    from pinmodel.library import resolve_dh

    original = resolve_dh("puma560").read_text(encoding="utf-8")
    published = original.replace(
        "inertia = { xx = 0.06975, yy = 0.086, zz = 0.01625 }",
        "inertia = { xx = 0.066, yy = 0.086, zz = 0.0125 }",
    ).replace(
        "inertia = { xx = 0.173125, yy = 0.34625, zz = 0.173125 }",
        "inertia = { xx = 0.0, yy = 0.35, zz = 0.0 }",
    )
    with pytest.raises(DHFileError, match="triangle inequality"):
        loads_dh(published, path="published.toml")
    with pytest.warns(NonPhysicalInertiaWarning) as record:
        table = loads_dh(published, path="published.toml", allow_nonphysical=True)
    messages = [str(w.message) for w in record]
    assert any("link 1.inertial.inertia" in m for m in messages), messages
    assert any("link 3.inertial.inertia" in m for m in messages), messages
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NonPhysicalInertiaWarning)
        raw = Robot.from_dh(table, allow_nonphysical=True)
    fixed = Robot.from_dh("puma560")
    for q, qd, qdd in _states(fixed, 6):
        assert_close(raw.B(q), fixed.B(q), TOL, TOL, what="B")
        assert_close(raw.inverse_dynamics(q, qd, qdd), fixed.inverse_dynamics(q, qd, qdd),
                     TOL, TOL, what="RNEA")  # fmt: skip


NONPHYSICAL_URDF = """<robot name="published">
  <link name="base"/>
  <link name="arm"><inertial><mass value="2"/><origin xyz="0.3 0 0"/>
    <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.0125"/></inertial></link>
  <link name="hand"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>
    <inertia ixx="-0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="wrist" type="revolute"><parent link="arm"/><child link="hand"/>
    <origin xyz="0.6 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


def test_urdf_opt_in_names_each_link_and_condition(tmp_path: Path) -> None:
    from pinmodel.errors import NonPhysicalInertiaWarning, URDFError

    path = tmp_path / "published.urdf"
    path.write_text(NONPHYSICAL_URDF, encoding="utf-8")
    with pytest.raises(URDFError, match=r"link 'arm' <inertial> <inertia>: .*triangle.*"
                       r"allow_nonphysical=True"):  # fmt: skip
        Robot.from_urdf(path)
    with pytest.warns(NonPhysicalInertiaWarning) as record:
        robot = Robot.from_urdf(path, allow_nonphysical=True)
    messages = [str(w.message) for w in record]
    assert len(messages) == 2, messages
    assert f"{path}: link 'arm' <inertial> <inertia>" in messages[0]
    assert (
        "triangle inequality: principal moment 0.086 > sum of the other two 0.0785" in (messages[0])
    )
    assert "link 'hand'" in messages[1]
    assert "not positive semi-definite" in messages[1]
    assert "triangle inequality" in messages[1]  # -0.01, 0.02, 0.02: both conditions named
    assert robot.n == 2


def test_cli_opt_in(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from pinmodel.cli import main
    from pinmodel.library import resolve_dh

    published = (
        resolve_dh("puma560")
        .read_text(encoding="utf-8")
        .replace(
            "inertia = { xx = 0.06975, yy = 0.086, zz = 0.01625 }",
            "inertia = { xx = 0.066, yy = 0.086, zz = 0.0125 }",
        )
    )
    path = tmp_path / "published.toml"
    path.write_text(published, encoding="utf-8")
    assert main(["check", str(path), "--samples", "3"]) == 2
    err = capsys.readouterr().err
    assert "link 3.inertial.inertia" in err
    assert "--allow-nonphysical" in err
    assert main(["check", str(path), "--samples", "3", "--allow-nonphysical"]) == 0
    err = capsys.readouterr().err
    assert err.count("pinmodel: warning:") == 1, err
    assert f"{path}: link 3.inertial.inertia: non-physical inertia loaded as asked" in err
    for command in (["info"], ["dh2urdf", "-o", str(tmp_path / "p.urdf")]):
        assert main([*command, str(path), "--allow-nonphysical"]) == 0
        assert "link 3.inertial.inertia" in capsys.readouterr().err


@pytest.mark.parametrize("c", [0.00375, 0.01, 0.1])
def test_any_shift_c_from_link1_to_link3_keeps_the_dynamics(c: float) -> None:
    """The issue's claim: I3 + c diag(1, 0, 1) and I1 - c diag(0, 1, 0) (c >= 0.00375, link 1's
    Ixx = Izz = Iyy/2) give the published dynamics, checked against the independent RNE."""
    from pinmodel.library import resolve_dh

    text = (
        resolve_dh("puma560")
        .read_text(encoding="utf-8")
        .replace(
            "inertia = { xx = 0.06975, yy = 0.086, zz = 0.01625 }",
            f"inertia = {{ xx = {0.066 + c!r}, yy = 0.086, zz = {0.0125 + c!r} }}",
        )
        .replace(
            "inertia = { xx = 0.173125, yy = 0.34625, zz = 0.173125 }",
            f"inertia = {{ xx = {(0.35 - c) / 2!r}, yy = {0.35 - c!r}, zz = {(0.35 - c) / 2!r} }}",
        )
    )
    robot = Robot.from_dh(loads_dh(text))  # physical: no opt-in needed
    for q, qd, qdd in _states(robot, 4):
        assert_close(robot.B(q), _inertia_matrix(q), TOL, TOL, what=f"B, c = {c}")
        assert_close(robot.inverse_dynamics(q, qd, qdd), _rne(q, qd, qdd), TOL, TOL,
                     what=f"RNEA, c = {c}")  # fmt: skip
