"""The Delta viewer: the drawn geometry against the Delta's own formulas, playback, the HTML
animation (and nothing left on failure), bad input, ``pinmodel view <delta>``, and (with
Chromium) the page drawn in a browser.

The geometry is checked against positions computed here from the conventions of
:mod:`pinmodel.delta.params` (B_i = R e_i, A_i = B_i + L_A (cos theta_i e_i - sin theta_i z),
P_i = p + r e_i with p the DGM), not against the viewer's own helpers. The server is the
viewer's real one, on 127.0.0.1.
"""

from __future__ import annotations

import base64
import math
import re
import time
from pathlib import Path
from typing import Any

import numpy as np
import psutil
import pytest
import umsgpack

import test_viewer_browser
from helpers import assert_close
from pinmodel.cli import main
from pinmodel.delta import AssemblyError, Delta
from pinmodel.errors import FileExistsPinmodelError, InputError, NotFoundError, PinmodelError
from pinmodel.simulate import SimulationResult
from pinmodel.viewer import DeltaViewer, ViewerServerError
from pinmodel.viewer._delta import delta_transforms
from test_viewer_browser import CHROMEDRIVER, CHROMIUM, _check_drawn

browser = test_viewer_browser.browser  # the fixture: a fresh headless Chromium per test

Z = np.array([0.0, 0.0, 1.0])


# -- helpers --------------------------------------------------------------------------------
def _scene_commands(html: str) -> list[dict]:
    """The meshcat commands embedded in an exported page, decoded (msgpack)."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def _expected(d: Delta, theta: np.ndarray) -> dict[str, Any]:
    """B_i, A_i, p, P_i and the rods' end points from the conventions, per arm."""
    g = d.geometry
    e = np.array([[math.cos(a), math.sin(a), 0.0] for a in g.azimuths])
    t = np.cross(Z, e)
    B = g.base_radius * e
    A = np.array(
        [
            B[i] + g.arm_length * (math.cos(theta[i]) * e[i] - math.sin(theta[i]) * Z)
            for i in range(3)
        ]
    )
    p = np.asarray(d.dgm(theta))
    P = p + g.platform_radius * e
    s = g.forearm_spacing
    rods = {}
    for i in range(3):
        if s > 0:
            rods[f"forearm{i + 1}/rod1"] = (A[i] - s / 2 * t[i], P[i] - s / 2 * t[i])
            rods[f"forearm{i + 1}/rod2"] = (A[i] + s / 2 * t[i], P[i] + s / 2 * t[i])
        else:
            rods[f"forearm{i + 1}/rod"] = (A[i], P[i])
    return {"e": e, "t": t, "B": B, "A": A, "p": p, "P": P, "rods": rods}


def _apply(T: np.ndarray, x: Any) -> np.ndarray:
    return (T @ np.append(np.asarray(x, dtype=float), 1.0))[:3]


def _spring_delta() -> Delta:
    """A Delta of our own with no parallelogram (one rod per forearm)."""
    return Delta(0.2, 0.05, 0.3, 0.7, forearm_spacing=0.0, name="single_rod")


def _thetas(d: Delta, n: int, seed: int) -> np.ndarray:
    """n assemblable arm-angle triples: the IGM of random points of the workspace cylinder."""
    rng = np.random.default_rng(seed)
    cyl = d.largest_cylinder(levels=60, rays=12)
    r = cyl.radius * np.sqrt(rng.uniform(0, 1, n))
    a = rng.uniform(0, 2 * np.pi, n)
    z = cyl.centre[2] + rng.uniform(-0.5, 0.5, n) * cyl.height
    return np.asarray(d.igm(np.stack([r * np.cos(a), r * np.sin(a), z], axis=1)))


@pytest.fixture(scope="module")
def rl5() -> Delta:
    return Delta.load("rl5_delta")


@pytest.fixture(scope="module")
def viewer(rl5: Delta):
    with DeltaViewer(rl5) as v:
        yield v


# -- the drawn geometry ---------------------------------------------------------------------
@pytest.mark.parametrize("name", ["rl5_delta", "clavel_delta", "single_rod"])
def test_transforms_put_arms_and_rods_on_the_delta(name: str) -> None:
    d = _spring_delta() if name == "single_rod" else Delta.load(name)
    g = d.geometry
    for theta in _thetas(d, 8, seed=3):
        ref = _expected(d, theta)
        T = delta_transforms(d, theta)
        assert set(T) == {f"robot/arm{i}" for i in (1, 2, 3)} | {"robot/platform"} | {
            f"robot/{k}" for k in ref["rods"]
        }
        for M in T.values():  # rigid: an animation's position and quaternion carry it all
            assert_close(M[:3, :3].T @ M[:3, :3], np.eye(3), atol=1e-12, what="orthonormal")
            assert abs(np.linalg.det(M[:3, :3]) - 1.0) < 1e-12
            assert_close(M[3], [0, 0, 0, 1], atol=0.0, what="last row")
        for i in range(3):
            arm = T[f"robot/arm{i + 1}"]
            assert_close(_apply(arm, [0, 0, 0]), ref["B"][i], atol=1e-12, what="arm root B_i")
            assert_close(
                _apply(arm, [g.arm_length, 0, 0]), ref["A"][i], atol=1e-12, what="elbow A_i"
            )
            # the arm turns about the motor axis t_i: its local y stays t_i
            assert_close(arm[:3, 1], ref["t"][i], atol=1e-12, what="motor axis")
        for rod, (a, b) in ref["rods"].items():
            M = T[f"robot/{rod}"]
            half = g.forearm_length / 2
            assert_close(_apply(M, [0, -half, 0]), a, atol=1e-12, what=f"{rod} elbow end")
            assert_close(_apply(M, [0, half, 0]), b, atol=1e-12, what=f"{rod} platform end")
        assert_close(T["robot/platform"][:3, 3], ref["p"], atol=1e-12, what="platform")
        # the loop closes: each forearm has its length (the DGM's and the drawing's premise)
        assert_close(
            np.linalg.norm(ref["P"] - ref["A"], axis=1),
            np.full(3, g.forearm_length),
            atol=1e-12,
            what="|P_i - A_i| = L_B",
        )


def test_display_sends_these_transforms(viewer: DeltaViewer, rl5: Delta, tmp_path: Path) -> None:
    """What reaches the server (read back from the exported scene) is the independent
    geometry: each arm's end at its elbow, each rod's ends at A_i +/- s/2 t_i, P_i +/- s/2 t_i."""
    theta = np.array([0.4, -0.2, 0.7])
    viewer.display(theta)
    assert_close(viewer.theta, theta, atol=0.0, what="theta drawn")
    commands = _scene_commands(viewer.export_html(tmp_path / "scene.html").read_text())
    sent = {
        c["path"].removeprefix("/meshcat/"): np.array(c["matrix"], dtype=float).reshape(4, 4).T
        for c in commands
        if c["type"] == "set_transform"
    }
    ref = _expected(rl5, theta)
    g = rl5.geometry
    for i in range(3):
        assert_close(
            _apply(sent[f"robot/arm{i + 1}"], [g.arm_length, 0, 0]),
            ref["A"][i],
            atol=1e-12,
            what="elbow as sent",
        )
    for rod, (a, b) in ref["rods"].items():
        M = sent[f"robot/{rod}"]
        half = g.forearm_length / 2
        assert_close(_apply(M, [0, -half, 0]), a, atol=1e-12, what=f"{rod} as sent")
        assert_close(_apply(M, [0, half, 0]), b, atol=1e-12, what=f"{rod} as sent")
    assert_close(sent["robot/platform"][:3, 3], ref["p"], atol=1e-12, what="platform as sent")
    objects = {
        c["path"].removeprefix("/meshcat/"): c for c in commands if c["type"] == "set_object"
    }
    # one cylinder of length L_B per rod, centred on its node; the arm's box spans B_i..A_i
    for rod in ref["rods"]:
        geometry = objects[f"robot/{rod}"]["object"]["geometries"][0]
        assert geometry["type"] == "CylinderGeometry"
        assert geometry["height"] == pytest.approx(g.forearm_length, abs=1e-12)
    box = objects["robot/arm1/link"]["object"]["geometries"][0]
    assert box["type"] == "BoxGeometry"
    assert box["width"] == pytest.approx(g.arm_length, abs=1e-12)
    offset = np.array(sent["robot/arm1/link"]).reshape(4, 4)
    assert_close(offset[:3, 3], [g.arm_length / 2, 0, 0], atol=1e-12, what="box centre")
    plate = objects["robot/platform/plate"]["object"]["geometries"][0]
    assert plate["type"] == "CylinderGeometry"
    assert plate["radiusTop"] == pytest.approx(g.platform_radius)
    base = objects["robot/base/plate"]["object"]["geometries"][0]
    assert base["radiusTop"] == pytest.approx(g.base_radius)


def test_frames_path_and_ellipsoid(viewer: DeltaViewer, rl5: Delta) -> None:
    assert viewer.show_frames() == ["base", "motor1", "motor2", "motor3", "platform"]
    assert viewer.show_frames(["platform"], scale=0.05) == ["platform"]
    with pytest.raises(NotFoundError, match="frames: base, motor1"):
        viewer.show_frames(["tool"])
    THETA = _thetas(rl5, 20, seed=5)
    assert_close(viewer.show_path(THETA), rl5.dgm(THETA), atol=0.0, what="platform path")
    theta = THETA[0]
    T = viewer.show_ellipsoid(theta, "velocity", scale=0.5)
    J = rl5.J(theta)
    assert_close(T[:3, :3] @ T[:3, :3].T, 0.25 * J @ J.T, atol=1e-12, what="velocity ellipsoid")
    assert_close(T[:3, 3], rl5.dgm(theta), atol=1e-12, what="ellipsoid centre")
    viewer.clear()


def test_play_runs_in_real_time(viewer: DeltaViewer, rl5: Delta) -> None:
    t = np.linspace(0.0, 0.6, 31)
    THETA = np.linspace(rl5.home(), rl5.home() + np.array([0.3, -0.2, 0.1]), 31)
    start = time.perf_counter()
    drawn = viewer.play(t, THETA, speed=2.0)
    assert 0.29 <= time.perf_counter() - start < 1.5
    assert 2 <= drawn <= 31
    assert_close(viewer.theta, THETA[-1], atol=0.0, what="last frame drawn")
    with pytest.raises(InputError, match="increase strictly"):
        viewer.play(t[::-1], THETA)


# -- HTML export ----------------------------------------------------------------------------
def test_html_export_holds_the_animation(viewer: DeltaViewer, rl5: Delta, tmp_path: Path) -> None:
    t = np.linspace(0.0, 1.0, 11)
    THETA = np.linspace(rl5.home(), rl5.home() + np.array([0.4, 0.0, -0.3]), 11)
    out = viewer.export_html(tmp_path / "delta.html", t, THETA, fps=10)
    html = out.read_text()
    assert "MeshCat.Viewer" in html
    assert not re.search(r"<script[^>]*\ssrc=", html)  # self-contained
    (anim,) = [c for c in _scene_commands(html) if c["type"] == "set_animation"]
    clips = {a["path"].removeprefix("/meshcat/"): a["clip"] for a in anim["animations"]}
    moving = set(delta_transforms(rl5, THETA[0]))
    assert moving <= set(clips)
    assert len(moving) == 3 + 6 + 1  # three arms, two rods each, the platform
    g = rl5.geometry
    last = _expected(rl5, THETA[-1])
    for i in range(3):
        clip = clips[f"robot/arm{i + 1}"]
        assert clip["fps"] == 10
        tracks = {tr["name"]: tr["keys"] for tr in clip["tracks"]}
        assert [k["time"] for k in tracks[".quaternion"]] == list(range(11))
        x, y, z, w = tracks[".quaternion"][-1]["value"]  # three.js order
        R = _quaternion_matrix(w, x, y, z)
        position = np.array(tracks[".position"][-1]["value"])
        assert_close(
            position + R @ [g.arm_length, 0, 0], last["A"][i], atol=1e-12, what="last elbow"
        )
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left
    with pytest.raises(FileExistsPinmodelError, match="exists"):
        viewer.export_html(out, t, THETA)


def _quaternion_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_html_export_leaves_nothing_on_failure(
    viewer: DeltaViewer, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    t = np.array([0.0, 1.0])
    out = tmp_path / "delta.html"
    clavel = Delta.load("clavel_delta")
    # a sample where the forearms cannot meet: refused before anything is written
    bad = np.array([[0.1, 0.1, 0.1], [math.pi, 0.0, 0.0]])
    with DeltaViewer(clavel) as v, pytest.raises(AssemblyError, match="too short to meet"):
        v.export_html(out, t, bad)
    assert list(tmp_path.iterdir()) == []
    # a failure while writing: the temporary file is removed, an existing file is kept
    out.write_text("before")

    def full_disk(self: Path, text: str, **kwargs: Any) -> int:
        with open(self, "w") as f:
            f.write(text[:100])  # half a page, then the disk is full
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full_disk)
    with pytest.raises(OSError, match="No space left"):
        viewer.export_html(out, force=True)
    monkeypatch.undo()
    assert list(tmp_path.iterdir()) == [out]
    assert out.read_text() == "before"


# -- bad input ------------------------------------------------------------------------------
def test_bad_theta_is_refused(viewer: DeltaViewer, tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"theta must have shape \(3,\)"):
        viewer.display([0.1, 0.2])
    with pytest.raises(InputError, match=r"theta must have shape \(3,\)"):
        viewer.display(np.zeros((2, 3)))
    with pytest.raises(InputError, match="finite"):
        viewer.display([0.1, float("nan"), 0.0])
    t = np.linspace(0, 1, 3)
    with pytest.raises(InputError, match=r"THETA must have shape \(3, 3\)"):
        viewer.play(t, np.zeros((4, 3)))
    existing = tmp_path / "there.html"
    existing.write_text("x")
    with pytest.raises(FileExistsPinmodelError, match="exists"):
        viewer.export_html(existing)
    assert (tmp_path / "there.html").read_text() == "x"


def test_unassemblable_theta_is_refused_before_any_server() -> None:
    clavel = Delta.load("clavel_delta")
    before = {p.pid for p in psutil.Process().children()}
    with pytest.raises(AssemblyError, match=r"3\.14159.*too short to meet") as info:
        DeltaViewer(clavel, theta=[math.pi, 0.0, 0.0])
    assert isinstance(info.value, PinmodelError)
    assert {p.pid for p in psutil.Process().children()} == before
    with DeltaViewer(clavel) as v:
        drawn = v.theta
        with pytest.raises(AssemblyError, match="too short to meet"):
            v.display([math.pi, 0.0, 0.0])
        assert_close(v.theta, drawn, atol=0.0, what="theta kept after a refused display")
    with pytest.raises(ViewerServerError, match="closed"):
        v.display(drawn)


def test_a_failure_while_drawing_ends_the_server(
    rl5: Delta, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The server started for the scene stops when drawing it fails, while the half-built
    viewer is still referenced (not by garbage collection)."""
    half_built: list[DeltaViewer] = []

    def broken(self: DeltaViewer) -> None:
        half_built.append(self)
        raise RuntimeError("drawing failed")

    monkeypatch.setattr(DeltaViewer, "_draw_robot", broken)
    with pytest.raises(RuntimeError, match="drawing failed"):
        DeltaViewer(rl5)
    (v,) = half_built
    assert v.closed
    pid = v.server_pid
    deadline = time.monotonic() + 5
    while psutil.pid_exists(pid) and time.monotonic() < deadline:
        if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
            break
        time.sleep(0.05)
    assert not psutil.pid_exists(pid) or psutil.Process(pid).status() == psutil.STATUS_ZOMBIE


def test_repr_cell_and_closed_viewer(rl5: Delta) -> None:
    with DeltaViewer(rl5) as v:
        assert repr(v) == f"DeltaViewer('rl5_delta', {v.url})"
        assert f'src="{v.url}"' in v.jupyter_cell(height=250).data
    assert v.closed
    assert repr(v) == "DeltaViewer('rl5_delta', closed)"
    for call in (v.set_camera, v.clear, v.jupyter_cell, v.show_frames):
        with pytest.raises(ViewerServerError, match="the viewer is closed"):
            call()


# -- the command line -----------------------------------------------------------------------
def _run(path: Path, t: np.ndarray, q: np.ndarray) -> Path:
    z = np.zeros_like(q)
    SimulationResult(t, q, z, z, z, z, q, z, z, {}).save(path)
    return path


def test_cli_view_delta_html(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, rl5: Delta
) -> None:
    out = tmp_path / "rl5.html"
    assert main(["view", "rl5_delta", "--q", "10 deg, 20 deg, 30 deg", "--html", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    sent = {c["path"]: c for c in _scene_commands(out.read_text()) if c["type"] == "set_transform"}
    arm = np.array(sent["/meshcat/robot/arm2"]["matrix"], dtype=float).reshape(4, 4).T
    ref = _expected(rl5, np.radians([10.0, 20.0, 30.0]))
    assert_close(_apply(arm, [rl5.geometry.arm_length, 0, 0]), ref["A"][1], atol=1e-12)
    assert main(["view", "rl5_delta", "--html", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    t = np.linspace(0.0, 0.5, 6)
    run = _run(tmp_path / "run.npz", t, np.linspace(rl5.home(), rl5.home() + 0.2, 6))
    argv = ["view", "rl5_delta", "--trajectory", str(run), "--html", str(out), "--force"]
    assert main([*argv, "--frames", "--path", "--ellipsoid", "force"]) == 0
    commands = _scene_commands(out.read_text())
    assert [c for c in commands if c["type"] == "set_animation"]
    paths = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {"/meshcat/pinmodel/frames/motor1/triad", "/meshcat/pinmodel/path"} <= paths
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rl5.html", "run.npz"]


def test_cli_view_delta_serves_then_ends(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, rl5: Delta
) -> None:
    t = np.linspace(0.0, 0.3, 31)
    run = _run(tmp_path / "run.npz", t, np.linspace(rl5.home(), rl5.home() + 0.3, 31))
    argv = [
        "view", "rl5_delta", "--frames", "--path", "--trajectory", str(run), "--speed", "3",
        "--no-browser", "--duration-s", "0.3",
    ]  # fmt: skip
    before = {p.pid for p in psutil.Process().children()}
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert re.search(r"pinmodel view: rl5_delta at http://127\.0\.0\.1:\d+/static/", out), out
    deadline = time.monotonic() + 5
    while {p.pid for p in psutil.Process().children()} - before and time.monotonic() < deadline:
        time.sleep(0.05)
    left = {p.pid for p in psutil.Process().children() if p.status() != psutil.STATUS_ZOMBIE}
    assert not left - before


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["view", "rl5_delta", "--q", "1,2"], "--q: expected 3 comma-separated values, got 2"),
        (["view", "clavel_delta", "--q", "pi, 0, 0"], "--q: [3.141593 0.       0.      ] rad"),
        (["view", "clavel_delta", "--q", "pi, 0, 0"], "too short to meet"),
    ],
)
def test_cli_view_delta_errors(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    assert main([*argv, "--no-browser", "--duration-s", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert message in err, err


def test_cli_view_delta_trajectory_errors(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    t = np.linspace(0.0, 1.0, 3)
    six = _run(tmp_path / "six.npz", t, np.zeros((3, 6)))
    assert main(["view", "rl5_delta", "--trajectory", str(six), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert "q has 6 columns, but rl5_delta has 3 joints" in err
    assert err.count("\n") == 1
    bad = _run(tmp_path / "bad.npz", t, np.array([[0.1] * 3, [math.pi, 0, 0], [0.1] * 3]))
    assert main(["view", "clavel_delta", "--trajectory", str(bad), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: theta[1] = " in err
    assert "too short to meet" in err
    assert err.count("\n") == 1


# -- in a browser (skipped without chromium and chromedriver) -------------------------------
@pytest.mark.skipif(
    CHROMIUM is None or CHROMEDRIVER is None,
    reason="needs the chromium and chromedriver binaries "
    "(apt-get install chromium chromium-driver)",
)
def test_delta_is_drawn_in_a_browser(browser: Any, tmp_path: Path, rl5: Delta) -> None:
    """The pattern of test_viewer_browser.py: the robot's pixels differ from the page with
    the robot hidden, and another theta gives another image."""
    with DeltaViewer(rl5) as viewer:
        other = rl5.home() + np.array([0.6, -0.4, 0.3])
        _check_drawn(browser, viewer, other, tmp_path, "rl5")
