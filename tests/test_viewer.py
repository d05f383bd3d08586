"""The viewer: server safety (loopback only, Host check, no stray process), mesh sandbox, HTML
export, overlays, CLI, and the error without meshcat. Browser rendering: test_viewer_browser.py.

Every network access here is to this machine: 127.0.0.1, or this machine's own non-loopback
addresses (to show the server is not reachable there).
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import psutil
import pytest
import umsgpack

from helpers import assert_close
from pinmodel.cli import main
from pinmodel.errors import FileExistsPinmodelError, NotFoundError, SingularityError
from pinmodel.robot import Robot
from pinmodel.simulate import SimulationResult
from pinmodel.viewer import (
    EXTRA_MESSAGE,
    MeshSandboxError,
    Viewer,
    ViewerServerError,
    ViewerUnavailableError,
    sandbox_meshes,
)
from pinmodel.viewer._process import ServerProcess, is_loopback

SRC = str(Path(__file__).resolve().parents[1] / "src")


# -- helpers --------------------------------------------------------------------------------
def _request(
    port: int, host: str | None, path: str = "/static/", headers: str = "", version: str = "1.1"
) -> bytes:
    """A raw HTTP GET on 127.0.0.1:port; returns the headers and the body (Content-Length)."""
    lines = [f"GET {path} HTTP/{version}"]
    if host is not None:
        lines.append(f"Host: {host}")
    closing = "" if "Upgrade" in headers else "Connection: close\r\n"
    request = "\r\n".join(lines) + "\r\n" + headers + closing + "\r\n"
    data = b""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
        sock.sendall(request.encode())
        while b"\r\n\r\n" not in data and (chunk := sock.recv(65536)):
            data += chunk
        head = data.split(b"\r\n\r\n", 1)[0]
        length = re.search(rb"(?im)^content-length:\s*(\d+)", head)
        total = len(head) + 4 + (int(length.group(1)) if length else 0)
        while len(data) < total and (chunk := sock.recv(65536)):
            data += chunk
    return data


def _status(response: bytes) -> int:
    return int(response.split(b" ", 2)[1])


_WS_UPGRADE = (
    "Upgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
)


def _port_closed(port: int, timeout: float = 5.0) -> bool:
    """True once 127.0.0.1:port refuses connections (within ``timeout`` [s])."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                pass
        except ConnectionRefusedError:
            return True
        except OSError:
            pass
        time.sleep(0.05)
    return False


def _gone(pid: int, timeout: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if psutil.Process(pid).status() == psutil.STATUS_ZOMBIE:
                return True
        except psutil.NoSuchProcess:
            return True
        time.sleep(0.05)
    return False


def _listening(pid: int) -> list[tuple[str, int]]:
    return [
        (c.laddr.ip, c.laddr.port)
        for c in psutil.Process(pid).net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN
    ]


def _scene_commands(html: str) -> list[dict]:
    """The meshcat commands embedded in an exported page, decoded (msgpack)."""
    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


@pytest.fixture(scope="module")
def puma() -> Robot:
    return Robot.from_dh("puma560")


@pytest.fixture(scope="module")
def viewer(puma: Robot):
    with Viewer(puma) as v:
        yield v


# -- the server -----------------------------------------------------------------------------
def test_server_listens_on_loopback_only(viewer: Viewer) -> None:
    listening = _listening(viewer.server_pid)
    assert listening == [("127.0.0.1", viewer.port)], listening
    assert viewer.url == f"http://127.0.0.1:{viewer.port}/static/"
    assert psutil.Process(viewer.server_pid).ppid() == os.getpid()


@contextlib.contextmanager
def _test_host():
    """A test host of our own: a network namespace joined to this one by a veth pair, with
    this machine at 198.18.0.1 and the test host at 198.18.0.2 (RFC 2544 benchmarking
    range). No traffic leaves the sandbox: it goes between the two namespaces only."""
    tag = f"{os.getpid() % 100000}"
    ns, here, there = f"pinmodel-{tag}", f"pmv{tag}a", f"pmv{tag}b"

    def ip(*args: str, netns: bool = False) -> None:
        prefix = ["ip", "netns", "exec", ns] if netns else []
        subprocess.run([*prefix, "ip", *args], check=True, capture_output=True, timeout=10)

    ip("netns", "add", ns)
    try:
        ip("link", "add", here, "type", "veth", "peer", "name", there)
        ip("link", "set", there, "netns", ns)
        ip("addr", "add", "198.18.0.1/30", "dev", here)
        ip("link", "set", here, "up")
        ip("addr", "add", "198.18.0.2/30", "dev", there, netns=True)
        ip("link", "set", there, "up", netns=True)
        ip("link", "set", "lo", "up", netns=True)
        yield ns
    finally:
        subprocess.run(["ip", "link", "del", here], capture_output=True, timeout=10)
        subprocess.run(["ip", "netns", "del", ns], capture_output=True, timeout=10)


def _connect_from(ns: str, port: int) -> str:
    """Try a TCP connection from the test host to this machine's 198.18.0.1:port."""
    code = (
        "import socket\n"
        "try:\n"
        f"    socket.create_connection(('198.18.0.1', {port}), timeout=3).close()\n"
        "    print('connected')\n"
        "except ConnectionRefusedError:\n"
        "    print('refused')\n"
        "except OSError as exc:\n"
        "    print('error', exc)\n"
    )
    done = subprocess.run(
        ["ip", "netns", "exec", ns, sys.executable, "-c", code],
        capture_output=True,
        text=True,
        timeout=20,
    )
    return done.stdout.strip()


@pytest.mark.skipif(
    os.geteuid() != 0 or shutil.which("ip") is None,
    reason="network namespaces need root and iproute2 (CI runs as root)",
)
def test_server_is_not_reachable_from_another_host(viewer: Viewer) -> None:
    """From a test host on a network of this machine, the viewer's port is closed, while a
    server bound to all interfaces on another port is reachable (so the check can fail)."""
    probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    probe.bind(("0.0.0.0", 0))
    probe.listen(1)
    try:
        with _test_host() as ns:
            assert _connect_from(ns, probe.getsockname()[1]) == "connected"
            assert _connect_from(ns, viewer.port) == "refused"
    finally:
        probe.close()


@pytest.mark.parametrize(
    ("host", "status"),
    [
        ("evil.example.com", 403),
        ("evil.example.com:{port}", 403),
        ("127.0.0.1:{port}", 200),
        ("localhost:{port}", 200),
        ("LOCALHOST:{port}", 200),
        ("[::1]:{port}", 200),
        ("127.0.0.1:1", 403),  # a loopback name with another port
        ("127.0.0.1", 403),
        ("127.0.0.1.evil.example.com:{port}", 403),
        (None, 403),  # no Host header at all (HTTP/1.0; tornado answers 400 for HTTP/1.1)
    ],
)
def test_host_header_is_checked(viewer: Viewer, host: str | None, status: int) -> None:
    header = None if host is None else host.format(port=viewer.port)
    response = _request(viewer.port, header, version="1.0" if host is None else "1.1")
    assert _status(response) == status, response[:200]
    if status == 200:
        assert b"MeshCat" in response


def test_host_check_covers_websocket_and_unknown_paths(viewer: Viewer) -> None:
    good = f"127.0.0.1:{viewer.port}"
    assert _status(_request(viewer.port, "evil.example.com", "/", _WS_UPGRADE)) == 403
    origin = f"Origin: http://{good}\r\n"
    assert _status(_request(viewer.port, good, "/", _WS_UPGRADE + origin)) == 101
    # a page elsewhere: tornado's origin check, tied to the checked Host
    evil_origin = "Origin: http://evil.example.com\r\n"
    assert _status(_request(viewer.port, good, "/", _WS_UPGRADE + evil_origin)) == 403
    assert _status(_request(viewer.port, "evil.example.com", "/nothing")) == 403
    assert _status(_request(viewer.port, good, "/nothing")) == 404
    # static files stay inside meshcat's viewer directory
    assert _status(_request(viewer.port, good, "/static/../../../../etc/passwd")) in (403, 404)


def test_allowed_hosts_extend_the_check() -> None:
    robot = Robot.from_dh("two_link_planar")
    with Viewer(robot, allowed_hosts=["robot.lan"]) as v:
        assert _status(_request(v.port, f"robot.lan:{v.port}")) == 200
        assert _status(_request(v.port, f"other.lan:{v.port}")) == 403


def test_non_loopback_host_warns(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_spawn(*args: object, **kwargs: object) -> None:
        raise OSError("not started in this test")

    monkeypatch.setattr("pinmodel.viewer._process.subprocess.Popen", no_spawn)
    with (
        pytest.warns(UserWarning, match="other machines may reach it"),
        pytest.raises(OSError, match="not started"),
    ):
        ServerProcess("0.0.0.0")
    assert is_loopback("127.0.0.1")
    assert is_loopback("localhost")
    assert is_loopback("::1")
    assert not is_loopback("0.0.0.0")
    assert not is_loopback("192.168.1.2")


def test_close_ends_the_server(puma: Robot) -> None:
    v = Viewer(puma)
    pid, port = v.server_pid, v.port
    assert not _port_closed(port, timeout=0.2)
    v.close()
    assert _port_closed(port)
    assert _gone(pid)
    v.close()  # idempotent
    with pytest.raises(ViewerServerError, match="closed"):
        v.display(np.zeros(6))
    with Viewer(puma) as w:
        pid, port = w.server_pid, w.port
    assert _port_closed(port)
    assert _gone(pid)


def test_a_failure_while_drawing_ends_the_server(
    puma: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The server started for the scene stops when drawing it fails (Ctrl-C included), while
    the half-built viewer is still referenced (not by garbage collection)."""
    half_built: list[Viewer] = []

    def interrupted(self: Viewer, position: object = None) -> None:
        half_built.append(self)
        raise KeyboardInterrupt

    monkeypatch.setattr(Viewer, "set_camera", interrupted)
    with pytest.raises(KeyboardInterrupt):
        Viewer(puma)
    (v,) = half_built
    assert v.closed
    assert _port_closed(v.port)
    assert _gone(v.server_pid)


def test_repr_camera_and_closed_viewer(puma: Robot) -> None:
    with Viewer(puma) as v:
        assert repr(v) == f"Viewer('puma560', {v.url})"
        assert_close(v.set_camera([1.0, 2.0, 3.0]), [1.0, 2.0, 3.0], atol=0.0, what="camera")
        with pytest.raises(ValueError, match=r"position must have shape \(3,\)"):
            v.set_camera([[1.0, 2.0, 3.0]])
    assert v.closed
    assert repr(v) == "Viewer('puma560', closed)"
    for call in (v.set_camera, v.clear, v.jupyter_cell, v.show_frames):
        with pytest.raises(ViewerServerError, match="the viewer is closed"):
            call()


_PARENT = textwrap.dedent(
    """
    import json, sys, time
    sys.path.insert(0, {src!r})
    from pinmodel.robot import Robot
    from pinmodel.viewer import Viewer
    viewer = Viewer(Robot.from_dh("two_link_planar"))
    print(json.dumps({{"port": viewer.port, "pid": viewer.server_pid}}), flush=True)
    {tail}
    """
)


def _start_parent(tail: str) -> tuple[subprocess.Popen[str], int, int]:
    script = _PARENT.format(src=SRC, tail=tail)
    proc = subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=SRC
    )
    assert proc.stdout is not None
    line = proc.stdout.readline()
    info = json.loads(line)
    return proc, int(info["port"]), int(info["pid"])


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_server_ends_when_the_parent_is_killed(sig: signal.Signals) -> None:
    proc, port, pid = _start_parent("time.sleep(120)")
    try:
        assert not _port_closed(port, timeout=0.2)
        proc.send_signal(sig)
        proc.wait(timeout=10)
        assert _port_closed(port, timeout=5.0), f"port {port} still open after {sig.name}"
        assert _gone(pid, timeout=5.0)
    finally:
        proc.kill()
        proc.wait()
        if psutil.pid_exists(pid):
            psutil.Process(pid).kill()


def test_server_ends_when_the_parent_exits_without_close() -> None:
    proc, port, pid = _start_parent("")
    try:
        assert proc.wait(timeout=20) == 0
        assert _port_closed(port)
        assert _gone(pid)
    finally:
        proc.kill()
        proc.wait()


# -- the mesh sandbox -----------------------------------------------------------------------
def _stl(triangles: int = 1) -> bytes:
    """A binary STL of ``triangles`` copies of one triangle."""
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)
    return b"\0" * 80 + struct.pack("<I", triangles) + tri * triangles


def _urdf(filename: str, link: str = "arm") -> str:
    return textwrap.dedent(
        f"""\
        <robot name="crafted">
          <link name="base"/>
          <link name="{link}">
            <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01"
              ixy="0" ixz="0" iyz="0"/></inertial>
            <visual><geometry><mesh filename="{filename}"/></geometry></visual>
          </link>
          <joint name="j1" type="revolute"><parent link="base"/><child link="{link}"/>
            <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
        </robot>
        """
    )


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    """tmp/ws/mypkg/{urdf,meshes}, and secrets outside the package."""
    pkg = tmp_path / "ws" / "mypkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "meshes" / "ok.stl").write_bytes(_stl())
    (pkg / "meshes" / "tex.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (tmp_path / "secret.stl").write_bytes(b"SECRET" + _stl())
    (tmp_path / "ws" / "otherpkg").mkdir()
    (tmp_path / "ws" / "otherpkg" / "x.stl").write_bytes(_stl())
    return pkg


def _check(pkg: Path, filename: str, **kwargs: object):
    path = pkg / "urdf" / "robot.urdf"
    path.write_text(_urdf(filename))
    return sandbox_meshes(path.read_text(), urdf_path=path, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("filename", "why"),
    [
        ("../../secret.stl", "'..' segments"),
        ("meshes/../../../secret.stl", "'..' segments"),
        ("package://mypkg/../../secret.stl", "'..' segments"),
        ("package://mypkg/meshes\\..\\..\\..\\secret.stl", "'..' segments"),
        ("/etc/passwd", "absolute"),
        ("{secret}", "absolute"),
        ("file://{secret}", "file:// scheme"),
        ("FILE:///etc/passwd", "file:// scheme"),
        ("http://evil.example.com/x.stl", "http:// scheme"),
        ("package://../secret.stl", "bad package name"),
        ("package:///etc/passwd", "bad package name"),
        ("package://otherpkg/x.stl", "not found"),  # not the URDF's own, not in package_dirs
        ("", "empty file name"),
    ],
)
def test_sandbox_refuses_escaping_meshes(workspace: Path, filename: str, why: str) -> None:
    secret = workspace.parents[1] / "secret.stl"
    ref = filename.format(secret=secret)
    with pytest.raises(MeshSandboxError, match=re.escape(why)) as info:
        _check(workspace, ref)
    assert info.value.link == "arm"
    assert info.value.file == ref
    assert "link 'arm'" in str(info.value)
    assert "robot.urdf" in str(info.value)


def test_sandbox_refuses_a_symlink_out_of_the_package(workspace: Path) -> None:
    (workspace / "meshes" / "link.stl").symlink_to(workspace.parents[1] / "secret.stl")
    with pytest.raises(MeshSandboxError, match="outside its package root"):
        _check(workspace, "package://mypkg/meshes/link.stl")
    (workspace / "urdf" / "dir").symlink_to(workspace.parents[1], target_is_directory=True)
    with pytest.raises(MeshSandboxError, match="outside its package root"):
        _check(workspace, "dir/secret.stl")


_DAE = """<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <library_images><image id="t"><init_from>{texture}</init_from></image></library_images>
</COLLADA>
"""


@pytest.mark.parametrize(
    "texture", ["../../../secret.png", "/etc/passwd", "file:///etc/passwd", "../../otherpkg/x.stl"]
)
def test_sandbox_refuses_collada_textures_out_of_the_package(workspace: Path, texture: str) -> None:
    (workspace / "meshes" / "m.dae").write_text(_DAE.format(texture=texture))
    with pytest.raises(MeshSandboxError, match=r"refused|outside") as info:
        _check(workspace, "package://mypkg/meshes/m.dae")
    assert info.value.file == texture
    assert info.value.link == "arm"


def test_sandbox_refuses_a_symlinked_texture_out_of_the_package(workspace: Path) -> None:
    """A texture named inside the package (no '..', relative) but symlinked to a file outside
    it: the check resolves the link, so it is refused; a symlink inside the package is fine."""
    (workspace.parents[1] / "secret.png").write_bytes(b"\x89PNG\r\n\x1a\nSECRET")
    (workspace / "meshes" / "escape.png").symlink_to(workspace.parents[1] / "secret.png")
    (workspace / "meshes" / "m.dae").write_text(_DAE.format(texture="escape.png"))
    with pytest.raises(MeshSandboxError, match="outside the mesh's package root") as info:
        _check(workspace, "package://mypkg/meshes/m.dae")
    assert info.value.file == "escape.png"
    assert info.value.link == "arm"
    (workspace / "meshes" / "inside.png").symlink_to(workspace / "meshes" / "tex.png")
    (workspace / "meshes" / "m.dae").write_text(_DAE.format(texture="inside.png"))
    result = _check(workspace, "package://mypkg/meshes/m.dae")
    assert result.meshes == ((workspace / "meshes" / "m.dae").resolve(),)


def test_sandbox_refuses_obj_material_libraries_out_of_the_package(workspace: Path) -> None:
    (workspace / "meshes" / "m.obj").write_text("mtllib ../../../secret.mtl\nv 0 0 0\n")
    with pytest.raises(MeshSandboxError, match=re.escape("'..' segments")):
        _check(workspace, "package://mypkg/meshes/m.obj")


def test_sandbox_accepts_and_pins_meshes_inside(workspace: Path) -> None:
    (workspace / "meshes" / "m.dae").write_text(_DAE.format(texture="tex.png"))
    for ref, expected in [
        ("package://mypkg/meshes/ok.stl", workspace / "meshes" / "ok.stl"),
        ("../meshes/ok.stl".replace("../", ""), None),  # relative to urdf/: not there
        ("package://mypkg/meshes/m.dae", workspace / "meshes" / "m.dae"),
    ]:
        if expected is None:
            with pytest.raises(MeshSandboxError, match="not found"):
                _check(workspace, ref)
            continue
        result = _check(workspace, ref)
        assert result.meshes == (expected.resolve(),)
        mesh = ET.fromstring(result.text).find(".//visual/geometry/mesh")
        assert mesh is not None
        assert mesh.get("filename") == str(expected.resolve())
    # a package of a trusted package directory
    result = _check(workspace, "package://otherpkg/x.stl", package_dirs=[workspace.parent])
    assert result.meshes == ((workspace.parent / "otherpkg" / "x.stl").resolve(),)
    # relative to the URDF file
    (workspace / "urdf" / "near.stl").write_bytes(_stl())
    assert _check(workspace, "near.stl").meshes == ((workspace / "urdf" / "near.stl").resolve(),)


def test_sandbox_needs_a_file_for_relative_meshes() -> None:
    with pytest.raises(MeshSandboxError, match="no file to be relative to"):
        sandbox_meshes(_urdf("meshes/a.stl"))


def test_viewer_refuses_before_starting_a_server(workspace: Path) -> None:
    path = workspace / "urdf" / "robot.urdf"
    path.write_text(_urdf("../../secret.stl"))
    robot = Robot.from_urdf(path)
    children = {p.pid for p in psutil.Process().children()}
    with pytest.raises(MeshSandboxError, match=re.escape("secret.stl")):
        Viewer(robot)
    assert {p.pid for p in psutil.Process().children()} <= children


def test_viewer_sends_the_sandboxed_mesh(workspace: Path, tmp_path: Path) -> None:
    path = workspace / "urdf" / "robot.urdf"
    path.write_text(_urdf("package://mypkg/meshes/ok.stl"))
    robot = Robot.from_urdf(path)
    with Viewer(robot) as v:
        out = v.export_html(tmp_path / "crafted.html")
    meshes = [
        c
        for c in _scene_commands(out.read_text())
        if c["type"] == "set_object" and "_meshfile" in str(c["object"])
    ]
    assert len(meshes) == 1
    data = meshes[0]["object"]["geometries"][0]["data"]
    assert data.data == _stl()  # the file's bytes, as an msgpack extension


# -- scene, overlays and export -------------------------------------------------------------
def test_html_export_holds_the_geometry_and_the_animation(
    viewer: Viewer, puma: Robot, tmp_path: Path
) -> None:
    t = np.linspace(0.0, 1.0, 11)
    Q = np.linspace(np.zeros(6), np.full(6, 0.5), 11)
    out = viewer.export_html(tmp_path / "puma.html", t, Q, fps=10)
    html = out.read_text()
    assert "MeshCat.Viewer" in html
    assert not re.search(r"<script[^>]*\ssrc=", html)
    commands = _scene_commands(html)
    # one object per <visual> of the DH table's URDF, independently counted
    n_visuals = len(ET.fromstring(puma_urdf()).findall(".//link/visual"))
    objects = [
        c for c in commands if c["type"] == "set_object" and c["path"].startswith("/meshcat/robot")
    ]
    assert len(objects) == n_visuals > 0
    kinds = {c["object"]["geometries"][0]["type"] for c in objects}
    assert kinds <= {"CylinderGeometry", "SphereGeometry"}
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    clips = anim["animations"]
    assert len(clips) == n_visuals
    assert clips[0]["clip"]["fps"] == 10
    keys = clips[0]["clip"]["tracks"][0]["keys"]
    assert [k["time"] for k in keys] == list(range(11))  # 1 s at 10 fps, both ends
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left
    with pytest.raises(FileExistsPinmodelError):
        viewer.export_html(out, t, Q)


def puma_urdf() -> str:
    from pinmodel.dh import load_dh

    return load_dh("puma560").to_urdf()


def test_ellipsoids_are_the_book_quadrics(viewer: Viewer, puma: Robot) -> None:
    q = np.array([0.3, -0.5, 0.4, 0.2, 0.6, -0.1])
    J_P = puma.J(q)[:3]
    scale = 0.2
    T = viewer.show_ellipsoid(q, "velocity", scale=scale)
    # U diag(s sigma) (U diag(s sigma))^T = s^2 J_P J_P^T (book eq. 3.127)
    assert_close(T[:3, :3] @ T[:3, :3].T, scale**2 * J_P @ J_P.T, atol=1e-12, what="velocity")
    assert_close(T[:3, 3], puma.fk(q)[:3, 3], atol=1e-12, what="centre")
    T = viewer.show_ellipsoid(q, "force", scale=scale)
    M = np.linalg.inv(J_P @ J_P.T)
    assert_close(T[:3, :3] @ T[:3, :3].T, scale**2 * M, atol=1e-9, rtol=1e-9, what="force")
    planar = Robot.from_dh("two_link_planar")  # J_P has rank 2 < 3
    with Viewer(planar) as v, pytest.raises(SingularityError, match="unbounded"):
        v.show_ellipsoid([0.3, 0.5], "force")
    with pytest.raises(ValueError, match="kind"):
        viewer.show_ellipsoid(q, "stiffness")  # type: ignore[arg-type]


def test_frames_and_path(viewer: Viewer, puma: Robot) -> None:
    drawn = viewer.show_frames(scale=0.05)
    assert drawn == [f"frame{i}" for i in range(7)] + ["tool"]
    assert viewer.show_frames(["frame2"]) == ["frame2"]
    with pytest.raises(NotFoundError, match="frame9"):
        viewer.show_frames(["frame9"])
    Q = puma.random_q(30, seed=1)
    points = viewer.show_path(Q)
    T = np.stack([puma.fk(q) for q in Q])
    assert_close(points, T[:, :3, 3], atol=1e-12, what="path points")
    with pytest.raises(ValueError, match="N >= 2"):
        viewer.show_path(Q[:1])
    viewer.clear()


def test_play_runs_in_real_time(viewer: Viewer, puma: Robot) -> None:
    t = np.linspace(0.0, 0.6, 61)
    Q = np.linspace(np.zeros(6), np.ones(6), 61)
    start = time.perf_counter()
    drawn = viewer.play(t, Q, speed=2.0)
    elapsed = time.perf_counter() - start
    # 0.6 s at speed 2 is 0.3 s of wall time; the upper bound leaves room for a busy machine
    assert 0.29 <= elapsed < 1.5, elapsed
    assert 2 <= drawn <= 61
    assert_close(viewer.q, Q[-1], atol=0.0, what="last frame drawn")
    start = time.perf_counter()
    viewer.play(t, Q, loop=True, max_duration=0.3)
    assert 0.29 <= time.perf_counter() - start < 1.5
    with pytest.raises(ValueError, match="increase strictly"):
        viewer.play(t[::-1], Q)
    with pytest.raises(ValueError, match="speed"):
        viewer.play(t, Q, speed=0.0)


def test_jupyter_cell_embeds_the_page(viewer: Viewer) -> None:
    cell = viewer.jupyter_cell(height=300)
    assert f'src="{viewer.url}"' in cell.data
    assert "300px" in cell.data


def test_example_robot_meshes_are_sent(tmp_path: Path) -> None:
    from pinmodel.library import example_robot

    robot = Robot.from_example("ur5")
    urdf_path, _, _ = example_robot("ur5")
    with Viewer(robot) as v:
        out = v.export_html(tmp_path / "ur5.html")
    commands = _scene_commands(out.read_text())
    meshes = [c for c in commands if c["type"] == "set_object" and "_meshfile" in str(c)]
    visual = ET.parse(urdf_path).getroot().findall(".//link/visual/geometry/mesh")
    assert len(meshes) == len(visual) > 0
    # the COLLADA text of the base mesh, as the file has it
    ref = visual[0].get("filename", "")
    base = urdf_path.parents[3] / ref.removeprefix("package://example-robot-data/")
    assert base.suffix == ".dae"
    assert any(
        c["object"]["object"].get("data") == base.read_text() for c in meshes if "object" in c
    )


# -- the command line -----------------------------------------------------------------------
def test_cli_view_serves_then_ends(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    n = 6
    t = np.linspace(0.0, 0.3, 31)
    q = np.linspace(np.zeros(n), np.full(n, 0.4), 31)
    z = np.zeros_like(q)
    run = tmp_path / "run.npz"
    SimulationResult(t, q, z, z, z, z, q, z, z, {}).save(run)
    argv = [
        "view", "puma560", "--frames", "--ellipsoid", "velocity", "--path", "--trajectory",
        str(run), "--speed", "3", "--no-browser", "--duration-s", "0.3",
    ]  # fmt: skip
    before = {p.pid for p in psutil.Process().children()}
    start = time.perf_counter()
    assert main(argv) == 0
    assert time.perf_counter() - start < 10
    out = capsys.readouterr().out
    port = int(re.search(r"http://127\.0\.0\.1:(\d+)/static/", out).group(1))  # type: ignore[union-attr]
    assert _port_closed(port)
    assert all(_gone(pid) for pid in {p.pid for p in psutil.Process().children()} - before)


def test_cli_view_ctrl_c_ends_the_server() -> None:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen(
        [sys.executable, "-m", "pinmodel.cli", "view", "two_link_planar", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,  # its own process group, as a shell's foreground job
    )
    try:
        assert proc.stdout is not None
        port = int(re.search(r":(\d+)/static/", proc.stdout.readline()).group(1))  # type: ignore[union-attr]
        os.killpg(proc.pid, signal.SIGINT)  # a terminal's Ctrl-C reaches the whole group
        assert proc.wait(timeout=10) == 0
        assert _port_closed(port)
        assert proc.stderr is not None
        assert "stopped" in proc.stderr.read()
    finally:
        proc.kill()
        proc.wait()


def test_cli_view_html(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    out = tmp_path / "arm.html"
    assert main(["view", "two_link_planar", "--q", "30 deg, -pi/4", "--html", str(out)]) == 0
    assert out.is_file()
    assert "wrote" in capsys.readouterr().out
    assert main(["view", "two_link_planar", "--html", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["view", "two_link_planar", "--html", str(out), "--force", "--frames"]) == 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["view", "nosuch"], "no robot named 'nosuch'"),
        (["view", "example:nosuch"], "unknown example robot 'nosuch'"),
        (["view", "puma560", "--path", "--no-browser"], "--path draws"),
        (["view", "puma560", "--q", "1,2"], "--q: expected 6"),
    ],
)
def test_cli_view_errors(capsys: pytest.CaptureFixture[str], argv: list[str], message: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert message in err, err


def test_cli_view_sandbox_error(capsys: pytest.CaptureFixture[str], workspace: Path) -> None:
    path = workspace / "urdf" / "robot.urdf"
    path.write_text(_urdf("file:///etc/passwd"))
    assert main(["view", str(path), "--no-browser", "--duration-s", "0"]) == 2
    err = capsys.readouterr().err
    assert "link 'arm'" in err
    assert "file:///etc/passwd" in err
    assert err.count("\n") == 1


# -- without meshcat ------------------------------------------------------------------------
def test_clear_error_without_meshcat(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "meshcat", None)
    robot = Robot.from_dh("two_link_planar")
    with pytest.raises(ViewerUnavailableError) as info:
        Viewer(robot)
    assert str(info.value) == EXTRA_MESSAGE
    assert isinstance(info.value, ImportError)
    assert main(["view", "two_link_planar", "--no-browser", "--duration-s", "0"]) == 2
    assert EXTRA_MESSAGE in capsys.readouterr().err


def test_viewer_draws_the_robots_own_table_not_a_library_namesake() -> None:
    """A custom table named like a library robot: the viewer uses the robot's own URDF."""
    from pinmodel.dh import DHTable

    table = DHTable.from_rows([{"a": 0.3, "alpha": 0.0, "d": 0.0}], name="puma560")
    robot = Robot.from_dh(table)
    assert robot.urdf is not None
    assert robot.urdf_path is None
    from pinmodel.viewer._source import urdf_of

    assert urdf_of(robot).text == robot.urdf
    assert "link2" not in robot.urdf  # one row, unlike the library's PUMA
