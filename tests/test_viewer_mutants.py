"""Mutation-driven tests of the viewer's mesh sandbox and of its server, all in this process.

The sandbox part spells out every refusal message whole (form checks, package roots, COLLADA
textures, OBJ material libraries, XML parsing, DOCTYPE refusal) and the paths a URDF is pinned
to. The server part imports :mod:`pinmodel.viewer._server` and drives it here: a
:class:`GuardedBridge` serving from a thread on 127.0.0.1 (raw HTTP and websocket requests,
ZeroMQ commands), its parent watch (a pipe, a pty, a wrong parent id) and :func:`main` itself
with a stand-in standard input and output. Nothing leaves this machine's loopback interface.

Every expected value is an independent fact: a message written out, a status code, a path
built by hand, a port the test chose.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import os
import signal
import socket
import struct
import sys
import textwrap
import threading
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import psutil
import pytest
import tornado.ioloop
import tornado.netutil
import tornado.websocket
import zmq

from pinmodel.errors import URDFError
from pinmodel.viewer import MeshSandboxError, _server, sandbox_meshes

_SCHEME_WHY = (
    "the {scheme}:// scheme is not accepted (only package:// and paths relative to the URDF)"
)
_DOCTYPE_WHY = "a DOCTYPE (and with it entity declarations) is not accepted"


# -- the mesh sandbox: fixtures -------------------------------------------------------------
def _stl() -> bytes:
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0)
    return b"\0" * 80 + struct.pack("<I", 1) + tri


def _urdf(filename: str | None, link: str | None = "arm") -> str:
    mesh = "<mesh/>" if filename is None else f'<mesh filename="{filename}"/>'
    name = "" if link is None else f' name="{link}"'
    return textwrap.dedent(
        f"""\
        <robot name="crafted">
          <link name="base"/>
          <link{name}>
            <visual><geometry>{mesh}</geometry></visual>
          </link>
        </robot>
        """
    )


@pytest.fixture
def pkg(tmp_path: Path) -> Path:
    """tmp/ws/mypkg/{urdf,meshes} with a mesh and a texture, and secrets outside it."""
    pkg = tmp_path.resolve() / "ws" / "mypkg"
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "meshes" / "ok.stl").write_bytes(_stl())
    (pkg / "meshes" / "tex.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (pkg / "meshes" / "ok.mtl").write_text("newmtl steel\n")
    (tmp_path / "secret.stl").write_bytes(b"SECRET" + _stl())
    (pkg.parent / "otherpkg").mkdir()
    (pkg.parent / "otherpkg" / "x.stl").write_bytes(_stl())
    return pkg


def _urdf_path(pkg: Path) -> Path:
    return pkg / "urdf" / "robot.urdf"


def _check(pkg: Path, filename: str | None, link: str | None = "arm", **kwargs: Any):
    path = _urdf_path(pkg)
    path.write_text(_urdf(filename, link))
    return sandbox_meshes(path.read_text(), urdf_path=path, **kwargs)


def _refused(pkg: Path, filename: str, **kwargs: Any) -> MeshSandboxError:
    with pytest.raises(MeshSandboxError) as info:
        _check(pkg, filename, **kwargs)
    return info.value


# -- reference forms ------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("ref", "why"),
    [
        ("", "empty file name"),
        ("   ", "empty file name"),
        ("http://evil.example.com/x.stl", _SCHEME_WHY.format(scheme="http")),
        ("package:mypkg/meshes/ok.stl", "expected package://PACKAGE/PATH"),
        ("package://mypkg", "no file in the reference"),
        ("package://mypkg/", "no file in the reference"),
        (".", "no file in the reference"),
        ("package://./meshes/ok.stl", "bad package name '.'"),
        ("package://my\\pkg/ok.stl", "bad package name 'my\\\\pkg'"),
        ("\\etc\\passwd", "absolute paths are not accepted"),
        ("~/secret.stl", "absolute paths are not accepted"),
        ("/etc/passwd", "absolute paths are not accepted"),
        ("C:\\secret.stl", "absolute paths are not accepted"),
        ("meshes/../ok.stl", "'..' segments are not accepted"),
    ],
)
def test_reference_forms_are_refused_with_their_reason(pkg: Path, ref: str, why: str) -> None:
    error = _refused(pkg, ref)
    where = _urdf_path(pkg)
    assert str(error) == f"{where}: link 'arm': mesh file {ref!r} refused: {why}"
    assert (error.file, error.link) == (ref, "arm")


def test_a_nameless_link_is_named_by_a_question_mark(pkg: Path) -> None:
    with pytest.raises(MeshSandboxError) as info:
        _check(pkg, "/etc/passwd", link=None)
    assert str(info.value) == (
        f"{_urdf_path(pkg)}: link '?': mesh file '/etc/passwd' refused: "
        "absolute paths are not accepted"
    )
    assert info.value.link == "?"


def test_a_mesh_without_a_filename_is_refused(pkg: Path) -> None:
    error = _refused(pkg, None)  # type: ignore[arg-type]
    assert str(error) == f"{_urdf_path(pkg)}: link 'arm': <mesh> without a filename"
    assert (error.file, error.link) == ("", "arm")


def test_a_relative_mesh_needs_a_urdf_file() -> None:
    with pytest.raises(MeshSandboxError) as info:
        sandbox_meshes(_urdf("meshes/a.stl"))
    assert str(info.value) == (
        "<urdf text>: link 'arm': mesh file 'meshes/a.stl' is relative, but the URDF has no "
        "file to be relative to (load the URDF from a file, or use package://)"
    )
    assert (info.value.file, info.value.link) == ("meshes/a.stl", "arm")
    with pytest.raises(MeshSandboxError) as info:
        sandbox_meshes(_urdf("meshes/a.stl"), name="arm.urdf")
    assert str(info.value).startswith("arm.urdf: link 'arm': mesh file 'meshes/a.stl' is ")


# -- package roots and lookups --------------------------------------------------------------
def test_not_found_names_every_place_looked_at(pkg: Path, tmp_path: Path) -> None:
    error = _refused(pkg, "nothere.stl")
    assert str(error) == (
        f"{_urdf_path(pkg)}: link 'arm': mesh file 'nothere.stl' not found: "
        f"looked for {pkg / 'urdf' / 'nothere.stl'}"
    )
    assert (error.file, error.link) == ("nothere.stl", "arm")
    dirs = tmp_path.resolve() / "dirs"
    error = _refused(pkg, "package://mypkg/meshes/nothere.stl", package_dirs=[dirs])
    assert str(error) == (
        f"{_urdf_path(pkg)}: link 'arm': mesh file 'package://mypkg/meshes/nothere.stl' not "
        f"found: looked for {pkg / 'meshes' / 'nothere.stl'}, "
        f"{dirs / 'mypkg' / 'meshes' / 'nothere.stl'}"
    )


def test_a_package_without_a_root_is_named(pkg: Path) -> None:
    error = _refused(pkg, "package://otherpkg/x.stl")
    assert str(error) == (
        f"{_urdf_path(pkg)}: link 'arm': mesh file 'package://otherpkg/x.stl' not found: "
        "package 'otherpkg' is neither an ancestor directory of the URDF nor under one of the "
        "package directories (none given)"
    )
    with pytest.raises(MeshSandboxError) as info:
        sandbox_meshes(_urdf("package://otherpkg/x.stl"))
    assert str(info.value) == (
        "<urdf text>: link 'arm': mesh file 'package://otherpkg/x.stl' not found: "
        "package 'otherpkg' is neither an ancestor directory of the URDF nor under one of the "
        "package directories (none given)"
    )


def test_every_package_directory_is_tried_in_turn(pkg: Path, tmp_path: Path) -> None:
    empty = tmp_path.resolve() / "empty"
    empty.mkdir()
    result = _check(pkg, "package://otherpkg/x.stl", package_dirs=[empty, pkg.parent])
    assert result.meshes == (pkg.parent / "otherpkg" / "x.stl",)


def test_a_directory_is_not_a_mesh(pkg: Path) -> None:
    error = _refused(pkg, "package://mypkg/meshes")
    assert str(error) == (
        f"{_urdf_path(pkg)}: link 'arm': mesh file 'package://mypkg/meshes' is not a regular "
        f"file ({pkg / 'meshes'})"
    )
    assert (error.file, error.link) == ("package://mypkg/meshes", "arm")


def test_a_symlink_out_of_the_package_is_named(pkg: Path, tmp_path: Path) -> None:
    (pkg / "meshes" / "link.stl").symlink_to(tmp_path / "secret.stl")
    error = _refused(pkg, "package://mypkg/meshes/link.stl")
    assert str(error) == (
        f"{_urdf_path(pkg)}: link 'arm': mesh file 'package://mypkg/meshes/link.stl' resolves "
        f"to {tmp_path.resolve() / 'secret.stl'}, outside its package root {pkg} (a symbolic "
        "link escapes it)"
    )
    assert (error.file, error.link) == ("package://mypkg/meshes/link.stl", "arm")


def test_the_pinned_urdf_is_text(pkg: Path) -> None:
    (pkg / "meshes" / "bras_é.stl").write_bytes(_stl())
    result = _check(pkg, "package://mypkg/meshes/bras_é.stl", link="bras_é")
    assert isinstance(result.text, str)
    assert '<link name="bras_é">' in result.text
    mesh = ET.fromstring(result.text).find(".//visual/geometry/mesh")
    assert mesh is not None
    assert mesh.get("filename") == str(pkg / "meshes" / "bras_é.stl")


# -- XML ------------------------------------------------------------------------------------
def test_unparsable_urdf_is_named() -> None:
    with pytest.raises(URDFError) as info:
        sandbox_meshes("<robot>")
    assert str(info.value) == "<urdf text>: cannot parse: no element found: line 1, column 7"
    with pytest.raises(URDFError) as info:
        sandbox_meshes("<robot>", name="arm.urdf")
    assert str(info.value) == "arm.urdf: cannot parse: no element found: line 1, column 7"


@pytest.mark.parametrize(
    "doctype",
    ['<!DOCTYPE robot [<!ENTITY x "meshes/ok.stl">]>', '<!DOCTYPE robot SYSTEM "robot.dtd">'],
)
def test_a_doctype_is_refused(pkg: Path, doctype: str) -> None:
    text = f'<?xml version="1.0"?>\n{doctype}\n<robot name="r"><link name="a"/></robot>\n'
    with pytest.raises(URDFError) as info:
        sandbox_meshes(text, urdf_path=_urdf_path(pkg))
    assert str(info.value) == f"{_urdf_path(pkg)}: cannot parse: {_DOCTYPE_WHY}"
    assert not isinstance(info.value, MeshSandboxError)


# -- COLLADA textures -----------------------------------------------------------------------
_NS = "http://www.collada.org/2005/11/COLLADASchema"


def _dae(pkg: Path, body: str, xmlns: str | None = _NS) -> Path:
    ns = "" if xmlns is None else f' xmlns="{xmlns}"'
    path = pkg / "meshes" / "m.dae"
    path.write_text(f'<?xml version="1.0"?>\n<COLLADA{ns} version="1.4.1">{body}</COLLADA>\n')
    return path


def _images(texture: str) -> str:
    image = f'<image id="t"><init_from>{texture}</init_from></image>'
    return f"<library_images>{image}</library_images>"


def _texture_refused(pkg: Path, dae: Path, texture: str, why: str, **kwargs: Any) -> None:
    with pytest.raises(MeshSandboxError) as info:
        _check(pkg, "package://mypkg/meshes/m.dae", **kwargs)
    where = kwargs.get("name", _urdf_path(pkg))
    assert str(info.value) == (
        f"{where}: mesh {dae}: link 'arm': mesh file {texture!r} refused: {why}"
    )
    assert (info.value.file, info.value.link) == (texture, "arm")


@pytest.mark.parametrize("xmlns", [None, _NS], ids=["no namespace", "collada"])
def test_textures_are_checked_whatever_the_namespace(pkg: Path, xmlns: str | None) -> None:
    dae = _dae(pkg, _images("../../../secret.png"), xmlns)
    _texture_refused(pkg, dae, "../../../secret.png", "'..' segments are not accepted")


def test_collada_1_5_refs_are_checked(pkg: Path) -> None:
    body = (
        '<library_images><image id="t"><init_from><ref>/etc/passwd</ref></init_from></image>'
        "</library_images>"
    )
    dae = _dae(pkg, body, "http://www.collada.org/2008/03/COLLADASchema")
    _texture_refused(pkg, dae, "/etc/passwd", "absolute paths are not accepted", name="r.urdf")


def test_a_texture_of_another_package_is_refused(pkg: Path) -> None:
    dae = _dae(pkg, _images("package://mypkg/meshes/tex.png"))
    with pytest.raises(MeshSandboxError) as info:
        _check(pkg, "package://mypkg/meshes/m.dae")
    assert str(info.value).startswith(
        f"{_urdf_path(pkg)}: mesh {dae}: link 'arm': mesh file 'package://mypkg/meshes/tex.png' "
        "refused: the package:// scheme is not accepted"
    )


def test_inline_textures_and_other_text_are_not_files(pkg: Path) -> None:
    body = (
        "<asset><contributor><source_data>file:///home/me/arm.blend</source_data>"
        "<authoring_tool>/usr/bin/blender</authoring_tool></contributor></asset>"
        '<library_images><image id="a"><init_from>data:image/png;base64,iVBORw0KGgo=</init_from>'
        '</image><image id="b"><init_from>DATA:image/png;base64,iVBO/w0K+Ggo=</init_from>'
        '</image><image id="c"><init_from>#image-a</init_from></image>'
        '<image id="d"><init_from>tex.png</init_from></image></library_images>'
    )
    dae = _dae(pkg, body)
    assert _check(pkg, "package://mypkg/meshes/m.dae").meshes == (dae,)


def test_an_unparsable_collada_file_is_named(pkg: Path) -> None:
    dae = pkg / "meshes" / "m.dae"
    dae.write_text("<COLLADA>")
    with pytest.raises(URDFError) as info:
        _check(pkg, "package://mypkg/meshes/m.dae")
    assert str(info.value) == (
        f"{_urdf_path(pkg)}: link 'arm': {dae}: cannot parse: no element found: line 1, column 9"
    )
    dae.write_text(f'<!DOCTYPE COLLADA [<!ENTITY t "tex.png">]>\n<COLLADA xmlns="{_NS}"/>')
    with pytest.raises(URDFError) as info:
        _check(pkg, "package://mypkg/meshes/m.dae")
    assert str(info.value) == f"{_urdf_path(pkg)}: link 'arm': {dae}: cannot parse: {_DOCTYPE_WHY}"


def _unreadable(monkeypatch: pytest.MonkeyPatch, method: str, target: Path) -> None:
    """Reading ``target`` fails as for a file this user may not read (we may be root)."""
    original = getattr(Path, method)

    def read(self: Path, *args: Any, **kwargs: Any) -> Any:
        if self == target:
            raise PermissionError(13, "Permission denied", str(self))
        return original(self, *args, **kwargs)

    monkeypatch.setattr(Path, method, read)


@pytest.mark.parametrize(("suffix", "method"), [(".dae", "read_bytes"), (".obj", "read_text")])
def test_an_unreadable_mesh_is_named(
    pkg: Path, monkeypatch: pytest.MonkeyPatch, suffix: str, method: str
) -> None:
    mesh = pkg / "meshes" / f"m{suffix}"
    mesh.write_text("")
    _urdf_path(pkg).write_text(_urdf(f"package://mypkg/meshes/m{suffix}"))
    text = _urdf_path(pkg).read_text()
    _unreadable(monkeypatch, method, mesh)
    with pytest.raises(URDFError) as info:
        sandbox_meshes(text, urdf_path=_urdf_path(pkg))
    assert str(info.value) == (
        f"{_urdf_path(pkg)}: link 'arm': cannot read {mesh}: [Errno 13] Permission denied: '{mesh}'"
    )


# -- OBJ material libraries -----------------------------------------------------------------
def test_an_obj_with_its_library_inside_is_accepted(pkg: Path) -> None:
    obj = pkg / "meshes" / "m.obj"
    obj.write_bytes(
        b"# Blender OBJ File: 'arm.blend'\n"
        b"\n"
        b"mtllib ok.mtl\n"
        b"o arm\n"
        b"# acier tr\xe9s dur (a Latin-1 byte)\n"
        b"v 0 0 0\n"
        b"usemtl steel\n"
    )
    assert _check(pkg, "package://mypkg/meshes/m.obj").meshes == (obj,)


def test_an_obj_library_name_with_a_space_is_one_name(pkg: Path) -> None:
    obj = pkg / "meshes" / "m.obj"
    obj.write_text("mtllib ../../../my secret.mtl\nv 0 0 0\n")
    with pytest.raises(MeshSandboxError) as info:
        _check(pkg, "package://mypkg/meshes/m.obj")
    assert str(info.value) == (
        f"{_urdf_path(pkg)}: mesh {obj}: link 'arm': mesh file '../../../my secret.mtl' "
        "refused: '..' segments are not accepted"
    )
    assert (info.value.file, info.value.link) == ("../../../my secret.mtl", "arm")


def test_a_nul_character_is_refused(pkg: Path) -> None:
    obj = pkg / "meshes" / "m.obj"
    obj.write_bytes(b"mtllib a\x00b.mtl\n")
    with pytest.raises(MeshSandboxError) as info:
        _check(pkg, "package://mypkg/meshes/m.obj")
    assert str(info.value) == (
        f"{_urdf_path(pkg)}: mesh {obj}: link 'arm': mesh file 'a\\x00b.mtl' refused: NUL character"
    )


# -- the server: helpers --------------------------------------------------------------------
_WS_UPGRADE = (
    "Upgrade: websocket\r\nConnection: Upgrade\r\n"
    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
)


def _request(
    port: int, host: str | None, path: str = "/static/", headers: str = "", version: str = "1.1"
) -> bytes:
    """A raw HTTP GET on 127.0.0.1:port; returns the head and the body."""
    lines = [f"GET {path} HTTP/{version}"]
    if host is not None:
        lines.append(f"Host: {host}")
    request = "\r\n".join(lines) + "\r\n" + headers + "Connection: close\r\n\r\n"
    data = b""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
        sock.sendall(request.encode())
        while chunk := sock.recv(65536):
            data += chunk
    return data


def _upgrade(port: int, host: str) -> int:
    """The status of a websocket upgrade request at /, read from the response's head."""
    request = f"GET / HTTP/1.1\r\nHost: {host}\r\n{_WS_UPGRADE}\r\n"
    data = b""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as sock:
        sock.sendall(request.encode())
        while b"\r\n" not in data and (chunk := sock.recv(65536)):
            data += chunk
    return _status(data)


def _status(response: bytes) -> int:
    return int(response.split(b" ", 2)[1])


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _refuses_connections(port: int) -> bool:
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=2):
            return False
    except ConnectionRefusedError:
        return True


def _listening(port: int) -> list[tuple[str, int]]:
    """The addresses this process listens on with ``port``."""
    return sorted(
        (c.laddr.ip, c.laddr.port)
        for c in psutil.Process().net_connections(kind="inet")
        if c.status == psutil.CONN_LISTEN and c.laddr.port == port
    )


def _ask(url: str, *frames: bytes, timeout: float = 5.0) -> bytes:
    """One ZeroMQ request to the bridge at ``url``; its reply (b"<no reply>" on time-out)."""
    sock = zmq.Context.instance().socket(zmq.REQ)
    sock.linger = 0
    sock.rcvtimeo = int(timeout * 1000)
    try:
        sock.connect(url)
        sock.send_multipart(list(frames))
        return sock.recv()
    except zmq.Again:
        return b"<no reply>"
    finally:
        sock.close()


class _Fd:
    """A stand-in for ``sys.stdin``: only its file descriptor is used."""

    def __init__(self, fd: int) -> None:
        self._fd = fd

    def fileno(self) -> int:
        return self._fd


class _Served:
    """A GuardedBridge running its IO loop in a thread of this process."""

    def __init__(
        self,
        zmq_url: str,
        host: str = "127.0.0.1",
        port: int = 0,
        allowed: Sequence[str] = (),
        setup: Callable[[_server.GuardedBridge], None] | None = None,
    ) -> None:
        self.zmq_url = zmq_url
        self.bridge: _server.GuardedBridge | None = None
        self._port = 0
        self._error: BaseException | None = None
        self._ready = threading.Event()
        self.thread = threading.Thread(
            target=self._run, args=(host, port, allowed, setup), daemon=True
        )
        self.thread.start()
        assert self._ready.wait(10), "the bridge did not start"
        if self._error is not None:
            raise self._error

    def _run(self, host: str, port: int, allowed: Sequence[str], setup: Any) -> None:
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            bridge = _server.GuardedBridge(self.zmq_url, host, port, list(allowed))
            if setup is not None:
                setup(bridge)
        except BaseException as exc:
            self._error = exc
            self._ready.set()
            return
        self.bridge = bridge
        self._port = bridge.port
        self._ready.set()
        bridge.run()

    @property
    def port(self) -> int:
        return self._port

    def ended(self, timeout: float) -> bool:
        """Whether the loop ends within ``timeout`` [s] (else it is stopped, and False)."""
        self.thread.join(timeout)
        if self.thread.is_alive():
            self.close()
            return False
        return True

    def close(self) -> None:
        bridge, self.bridge = self.bridge, None
        if bridge is None:
            return
        if self.thread.is_alive():
            bridge.ioloop.add_callback(bridge.shutdown)
            self.thread.join(5)
        if self.thread.is_alive():
            bridge.ioloop.add_callback(bridge.ioloop.stop)
            self.thread.join(5)
        for sock in bridge.sockets:
            sock.close()
        bridge.zmq_socket.close(linger=0)
        if not self.thread.is_alive():
            bridge.ioloop.close()


@pytest.fixture
def serve(tmp_path: Path) -> Iterator[Callable[..., _Served]]:
    started: list[_Served] = []

    def start(**kwargs: Any) -> _Served:
        served = _Served(f"ipc://{tmp_path}/z{len(started)}", **kwargs)
        started.append(served)
        return served

    yield start
    for served in started:
        served.close()


@contextlib.contextmanager
def _idle_bridge(zmq_url: str, host: str = "127.0.0.1") -> Iterator[_server.GuardedBridge]:
    """A GuardedBridge of this thread whose loop does not run: its methods called directly."""
    asyncio.set_event_loop(asyncio.new_event_loop())
    bridge = _server.GuardedBridge(zmq_url, host, 0, [])
    try:
        yield bridge
    finally:
        for sock in bridge.sockets:
            sock.close()
        bridge.zmq_socket.close(linger=0)
        bridge.ioloop.close()
        asyncio.set_event_loop(None)


# -- the server: HTTP and websocket ---------------------------------------------------------
def test_the_bridge_listens_where_it_is_told(serve: Callable[..., _Served]) -> None:
    port = _free_port()
    served = serve(port=port, allowed=[" Robot.LAN "])
    bridge = served.bridge
    assert bridge is not None
    assert (bridge.host, bridge.port) == ("127.0.0.1", port)
    assert bridge.web_url == f"http://127.0.0.1:{port}/static/"
    assert _listening(port) == [("127.0.0.1", port)]
    page = _request(port, f"127.0.0.1:{port}")
    assert _status(page) == 200
    assert b"MeshCat" in page
    assert _status(_request(port, f"ROBOT.lan:{port}")) == 200
    assert _status(_request(port, f"evil.example.com:{port}")) == 403
    assert _status(_request(port, None, version="1.0")) == 403  # no Host header at all
    # unknown paths: the Host check first, then 404
    assert _status(_request(port, f"localhost:{port}", "/nothing")) == 404
    assert _status(_request(port, f"evil.example.com:{port}", "/nothing")) == 403
    # the websocket at /
    assert _upgrade(port, f"localhost:{port}") == 101
    assert _upgrade(port, f"evil.example.com:{port}") == 403


def test_a_refused_host_is_logged(
    serve: Callable[..., _Served], caplog: pytest.LogCaptureFixture
) -> None:
    served = serve()
    caplog.set_level(logging.WARNING, logger="tornado.general")
    assert _status(_request(served.port, f"Evil.Example.com:{served.port}")) == 403
    messages = [r.getMessage() for r in caplog.records if r.name == "tornado.general"]
    assert messages == [
        f"403 GET /static/ (127.0.0.1): Host 'evil.example.com:{served.port}' not allowed"
    ]


@pytest.mark.parametrize(
    ("host", "url_host"),
    [("", "127.0.0.1"), ("0.0.0.0", "127.0.0.1"), ("::", "127.0.0.1"), ("::1", "[::1]")],
)
def test_the_url_names_a_reachable_address(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, host: str, url_host: str
) -> None:
    asked: list[object] = []
    bind = tornado.netutil.bind_sockets

    def bind_loopback(port: int, address: str | None = None, **kwargs: Any) -> Any:
        asked.append(address)  # a wildcard address: bind loopback only, in a test
        return bind(port, address="::1" if ":" in (address or "") else "127.0.0.1", **kwargs)

    monkeypatch.setattr(tornado.netutil, "bind_sockets", bind_loopback)
    with _idle_bridge(f"ipc://{tmp_path}/z", host) as bridge:
        port = bridge.sockets[0].getsockname()[1]
        assert asked == [host]
        assert bridge.web_url == f"http://{url_host}:{port}/static/"


def _ws_frame(sock: socket.socket, data: bytes) -> tuple[int, bytes]:
    """The first websocket frame from the server: (first byte, payload)."""
    while len(data) < 2:
        data += sock.recv(65536)
    length = data[1] & 0x7F
    head = 2
    if length == 126:
        while len(data) < 4:
            data += sock.recv(65536)
        length = struct.unpack(">H", data[2:4])[0]
        head = 4
    while len(data) < head + length:
        data += sock.recv(65536)
    return data[0], data[head : head + length]


def test_a_browser_receives_the_commands_as_binary(serve: Callable[..., _Served]) -> None:
    served = serve()
    request = f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{served.port}\r\n{_WS_UPGRADE}\r\n"
    with socket.create_connection(("127.0.0.1", served.port), timeout=5) as sock:
        sock.sendall(request.encode())
        data = b""
        while b"\r\n\r\n" not in data:
            data += sock.recv(65536)
        head, rest = data.split(b"\r\n\r\n", 1)
        assert head.startswith(b"HTTP/1.1 101 ")
        deadline = time.monotonic() + 5
        while not served.bridge.websocket_pool and time.monotonic() < deadline:  # type: ignore[union-attr]
            time.sleep(0.01)
        assert _ask(served.zmq_url, b"set_object", b"/meshcat/a", b"\x81\xa1k\x01") == b"ok"
        first, payload = _ws_frame(sock, rest)
    assert first == 0x82  # FIN, binary
    assert payload == b"\x81\xa1k\x01"


# -- the server: ZeroMQ ---------------------------------------------------------------------
_BAD_UTF8 = "'utf-8' codec can't decode byte 0xff in position 0: invalid start byte"


def test_every_command_is_answered(
    serve: Callable[..., _Served], capsys: pytest.CaptureFixture[str]
) -> None:
    served = serve()
    url = f"http://127.0.0.1:{served.port}/static/".encode()
    assert _ask(served.zmq_url, b"url") == url
    assert _ask(served.zmq_url, b"set_object", b"/meshcat/a", b"data") == b"ok"
    capsys.readouterr()
    assert _ask(served.zmq_url, b"\xff") == f"error: {_BAD_UTF8}".encode()
    assert capsys.readouterr().err == f"pinmodel viewer server: UnicodeDecodeError: {_BAD_UTF8}\n"
    assert _ask(served.zmq_url, b"url") == url  # still serving


def test_an_error_after_the_reply_is_only_reported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with _idle_bridge(f"ipc://{tmp_path}/z") as bridge:
        capsys.readouterr()
        assert bridge.handle_zmq([b"\xff"]) is None  # no request pending: no reply possible
        assert capsys.readouterr().err == (
            f"pinmodel viewer server: UnicodeDecodeError: {_BAD_UTF8}\n"
        )


class _FakeSocket:
    """A websocket of the bridge's pool: records what it is sent, or is closed."""

    def __init__(self, closed: bool = False) -> None:
        self.closed = closed
        self.sent: list[tuple[bytes, bool]] = []
        self.closes = 0

    def write_message(self, message: bytes, binary: bool = False) -> None:
        if self.closed:
            raise tornado.websocket.WebSocketClosedError()
        self.sent.append((message, binary))

    def close(self) -> None:
        self.closes += 1


def test_closed_websockets_leave_the_pool(tmp_path: Path) -> None:
    with _idle_bridge(f"ipc://{tmp_path}/z") as bridge:
        open_, closed = _FakeSocket(), _FakeSocket(closed=True)
        bridge.websocket_pool.update({open_, closed})
        bridge.forward_to_websockets([b"set_object", b"/meshcat/a", b"payload"])
        assert open_.sent == [(b"payload", True)]
        assert bridge.websocket_pool == {open_}


def test_shutdown_happens_once(tmp_path: Path) -> None:
    with _idle_bridge(f"ipc://{tmp_path}/z") as bridge:
        port = bridge.port
        ws = _FakeSocket()
        bridge.websocket_pool.add(ws)
        lingers: list[object] = []
        close = bridge.zmq_stream.close

        def recording_close(linger: int | None = None) -> None:
            lingers.append(linger)
            close(linger=linger)

        bridge.zmq_stream.close = recording_close  # type: ignore[method-assign]
        bridge.shutdown()
        bridge.shutdown()
        assert ws.closes == 1
        assert lingers == [0]  # pending replies dropped: the process can end at once
        assert _refuses_connections(port)


# -- the server: the parent watch -----------------------------------------------------------
@pytest.fixture
def stdin_pipe() -> Iterator[list[int]]:
    """A pipe for the server's standard input: [read fd, write fd]."""
    r, w = os.pipe()
    fds = [r, w]
    yield fds
    for fd in fds:
        with contextlib.suppress(OSError):
            os.close(fd)


def _watching(pid: int) -> Callable[[_server.GuardedBridge], None]:
    return lambda bridge: _server._watch_parent(bridge, pid)


def test_the_server_ends_at_end_of_file_on_stdin(
    serve: Callable[..., _Served], stdin_pipe: list[int], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sys, "stdin", _Fd(stdin_pipe[0]))
    served = serve(setup=_watching(os.getppid()))
    os.write(stdin_pipe[1], b"data is not the end\n")
    served.thread.join(0.7)
    assert served.thread.is_alive()  # past two parent checks, and data read
    assert _status(_request(served.port, f"127.0.0.1:{served.port}")) == 200
    os.close(stdin_pipe[1])
    stdin_pipe.remove(stdin_pipe[1])
    loop = served.bridge.ioloop  # type: ignore[union-attr]
    assert served.ended(3)
    assert _refuses_connections(served.port)
    loop.add_handler(stdin_pipe[0], lambda fd, events: None, loop.READ)  # no longer watched
    loop.remove_handler(stdin_pipe[0])


def test_the_server_ends_when_stdin_fails(
    serve: Callable[..., _Served], monkeypatch: pytest.MonkeyPatch
) -> None:
    master, slave = os.openpty()
    os.close(slave)  # reading the master now fails (EIO), as for a terminal that hung up
    monkeypatch.setattr(sys, "stdin", _Fd(master))
    try:
        served = serve(setup=_watching(os.getppid()))
        assert served.ended(3)
    finally:
        os.close(master)


def test_the_server_ends_when_the_parent_changes(
    serve: Callable[..., _Served], stdin_pipe: list[int], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sys, "stdin", _Fd(stdin_pipe[0]))  # open: only the parent check ends it
    served = serve(setup=_watching(os.getppid() + 1))
    assert served.ended(3)
    assert _refuses_connections(served.port)


# -- the server: main -----------------------------------------------------------------------
class _Main:
    """main() run in this thread: a pipe for stdin, a file for stdout, a watchdog."""

    def __init__(self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
        self.zmq_url = f"ipc://{tmp_path}/z"
        self.out_path = tmp_path / "stdout"
        self.out = self.out_path.open("w")  # block-buffered, as a pipe to the parent
        self.stdin_r, self.stdin_w = os.pipe()
        self._stdin_open = True
        self._monkeypatch = monkeypatch
        self.sigint = signal.getsignal(signal.SIGINT)
        asyncio.set_event_loop(asyncio.new_event_loop())
        self.io = tornado.ioloop.IOLoop.current()
        self.watchdog_fired = False
        self.io.call_later(10, self._watchdog)

    def _watchdog(self) -> None:
        self.watchdog_fired = True
        self.io.stop()

    def close_stdin(self) -> None:
        if self._stdin_open:
            self._stdin_open = False
            os.close(self.stdin_w)

    def printed(self) -> str:
        return self.out_path.read_text()

    def run(self, *argv: str) -> int:
        # set here, in the test's call: pytest's capture resets sys.stdout after the set-up
        self._monkeypatch.setattr(sys, "stdout", self.out)
        self._monkeypatch.setattr(sys, "stdin", _Fd(self.stdin_r))
        return _server.main(list(argv))

    def close(self) -> None:
        signal.signal(signal.SIGINT, self.sigint)
        self.close_stdin()
        os.close(self.stdin_r)
        self.io.close()
        asyncio.set_event_loop(None)
        self.out.close()


@pytest.fixture
def run_main(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[_Main]:
    harness = _Main(tmp_path, monkeypatch)
    yield harness
    harness.close()


_PROG = "python -m pinmodel.viewer._server"


@pytest.mark.parametrize(
    ("argv", "error"),
    [
        ([], "the following arguments are required: --zmq-url, --parent-pid"),
        (["--parent-pid", "{other}"], "the following arguments are required: --zmq-url"),
        (["--zmq-url", "{url}"], "the following arguments are required: --parent-pid"),
        (
            ["--zmq-url", "{url}", "--parent-pid", "abc"],
            "argument --parent-pid: invalid int value: 'abc'",
        ),
        (
            ["--zmq-url", "{url}", "--parent-pid", "{other}", "--port", "abc"],
            "argument --port: invalid int value: 'abc'",
        ),
    ],
)
def test_main_refuses_bad_arguments(
    run_main: _Main, capsys: pytest.CaptureFixture[str], argv: list[str], error: str
) -> None:
    run_main.close_stdin()  # should a server start after all, it ends at once
    args = [a.format(url=run_main.zmq_url, other=os.getppid() + 1) for a in argv]
    capsys.readouterr()
    with pytest.raises(SystemExit) as info:
        run_main.run(*args)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: {_PROG} [-h]")
    assert err.splitlines()[-1] == f"{_PROG}: error: {error}"


def test_main_ends_at_once_when_its_parent_is_gone(run_main: _Main) -> None:
    run_main.close_stdin()  # should a server start after all, it ends at once
    assert run_main.run("--zmq-url", run_main.zmq_url, "--parent-pid", str(os.getppid() + 1)) == 1
    assert run_main.printed() == ""
    assert not Path(run_main.zmq_url[len("ipc://") :]).exists()  # nothing bound


def _ephemeral(port: int) -> bool:
    with contextlib.suppress(OSError):
        low, high = map(int, Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split())
        return low <= port <= high
    return port > 1024


def test_main_serves_until_stdin_ends(run_main: _Main) -> None:
    seen: dict[str, Any] = {}
    done = threading.Event()
    start = time.monotonic()

    def client() -> None:
        try:
            deadline = time.monotonic() + 5
            while not run_main.printed().endswith("\n"):
                if done.is_set() or time.monotonic() > deadline:
                    return
                time.sleep(0.02)
            port = json.loads(run_main.printed())["port"]
            time.sleep(max(0.0, start + 0.7 - time.monotonic()))  # past two parent checks
            seen["listening"] = _listening(port)
            seen["statuses"] = [
                _status(_request(port, f"{host}:{port}"))
                for host in ("127.0.0.1", "robot.lan", "other.lan", "evil.example.com")
            ]
            seen["url"] = _ask(run_main.zmq_url, b"url")
        except Exception as exc:
            seen["error"] = repr(exc)
        finally:
            run_main.close_stdin()

    thread = threading.Thread(target=client, daemon=True)
    thread.start()
    try:
        code = run_main.run(
            "--zmq-url",
            run_main.zmq_url,
            "--parent-pid",
            str(os.getppid()),
            "--allow-host",
            "robot.lan",
            "--allow-host",
            "Other.LAN",
        )
    finally:
        done.set()
        thread.join(10)
    assert not run_main.watchdog_fired
    assert code == 0
    assert "error" not in seen, seen
    assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    text = run_main.printed()
    port = json.loads(text)["port"]
    assert text == json.dumps({"port": port, "url": f"http://127.0.0.1:{port}/static/"}) + "\n"
    assert _ephemeral(port)
    assert seen["listening"] == [("127.0.0.1", port)]
    assert seen["statuses"] == [200, 200, 200, 403]
    assert seen["url"] == f"http://127.0.0.1:{port}/static/".encode()
    assert _refuses_connections(port)
    # nothing else reaches the parent's pipe: standard output now goes to /dev/null
    print("more output", file=sys.stdout, flush=True)
    assert run_main.printed() == text


def test_main_binds_the_given_host_and_port(run_main: _Main) -> None:
    port = _free_port()
    run_main.close_stdin()  # the server ends as soon as it runs
    code = run_main.run(
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--zmq-url",
        run_main.zmq_url,
        "--parent-pid",
        str(os.getppid()),
    )
    assert code == 0
    assert not run_main.watchdog_fired
    assert json.loads(run_main.printed()) == {
        "port": port,
        "url": f"http://127.0.0.1:{port}/static/",
    }


def test_texture_texts_pinocchio_reads_as_paths_are_checked(pkg: Path) -> None:
    """Pinocchio's viewer reads "#..." and "data:..." texts as paths, and the text of any
    element whose full tag contains "init_from": none of them may leave the package."""
    dae = _dae(pkg, _images("#/../../../../secret.png"))
    _texture_refused(pkg, dae, "#/../../../../secret.png", "'..' segments are not accepted")
    dae = _dae(pkg, _images("data:/../../../../secret.png"))
    with pytest.raises(MeshSandboxError) as info:
        _check(pkg, "package://mypkg/meshes/m.dae")
    outside = (dae.parent / "data:/../../../../secret.png").resolve()
    assert str(info.value) == (
        f"{_urdf_path(pkg)}: link 'arm': mesh {dae}: texture 'data:/../../../../secret.png' "
        f"resolves to {outside}, outside the mesh's package root {pkg}"
    )
    body = '<library_images><x:img xmlns:x="urn:init_from">/etc/passwd</x:img></library_images>'
    dae = _dae(pkg, body)
    _texture_refused(pkg, dae, "/etc/passwd", "absolute paths are not accepted")
