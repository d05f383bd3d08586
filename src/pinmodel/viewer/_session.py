"""What :class:`~pinmodel.viewer.Viewer` and :class:`~pinmodel.viewer.DeltaViewer` share: the
meshcat session on a server of their own (:class:`~pinmodel.viewer._process.ServerProcess`:
127.0.0.1 by default, Host-header check, shut down at :meth:`_Session.close`, at exit and when
this process dies), the camera, real-time playback and the HTML export.

A viewer subclasses :class:`_Session` and draws its robot: :meth:`_Session.display` (one
configuration), :meth:`_Session._extent` (the robot's size, for the camera) and
:meth:`_Session._draw_frame` (one configuration in an animation frame).
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import sys
import time
import webbrowser
from collections.abc import Callable, Sequence
from pathlib import Path
from types import ModuleType, TracebackType
from typing import Any, ClassVar, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinmodel._files import atomic_output, check_output
from pinmodel._inputs import as_array
from pinmodel.errors import InputError
from pinmodel.viewer._process import ServerProcess, ViewerServerError

__all__: list[str] = []

FloatArray = NDArray[np.float64]
_ROBOT_NODE = "robot"
_OVERLAY = "pinmodel"
_TIMEOUT_MS = 20_000
"""How long a command to the server may take before the viewer gives up [ms]."""

_S = TypeVar("_S", bound="_Session")


def _has_display() -> bool:
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _label(text: str, size: float) -> Any:
    """A square with ``text`` drawn on it (meshcat's ``_text`` canvas texture)."""
    import meshcat.geometry as mg

    class TextTexture(mg.Texture):
        def lower(self, object_data: Any) -> dict[str, Any]:
            return {
                "uuid": self.uuid,
                "type": "_text",
                "text": text,
                "font_size": 64,
                "font_face": "sans-serif",
            }

    class Plane(mg.Geometry):
        def lower(self, object_data: Any) -> dict[str, Any]:
            return {
                "uuid": self.uuid,
                "type": "PlaneGeometry",
                "width": size,
                "height": size,
                "widthSegments": 1,
                "heightSegments": 1,
            }

    material = mg.MeshBasicMaterial(map=TextTexture(), transparent=True)
    return mg.Mesh(Plane(), material)


class _Session:
    """A meshcat scene on a server of its own; the base of the viewers.

    A subclass checks its input, sets :attr:`_dof`, then calls :meth:`_serve`; it provides
    :meth:`display`, :meth:`_extent`, :meth:`_draw_frame` and the name and unit of its
    trajectories' configurations in messages (``_Q_NAME``, ``_Q_UNIT``).
    """

    _Q_NAME: ClassVar[str]
    """The name of a trajectory's configurations in messages (``Q``, ``THETA``)."""
    _Q_UNIT: ClassVar[str]
    """Their unit in messages (`` [rad]``)."""

    _dof: int
    """The size of a configuration."""
    _closed: bool
    _server: ServerProcess
    _vis: Any
    url: str

    def _serve(
        self,
        meshcat: ModuleType,
        draw: Callable[[], None],
        first: FloatArray,
        host: str,
        port: int | None,
        allowed_hosts: Sequence[str],
        open_browser: bool,
    ) -> None:
        """Start the server, connect to it, ``draw()`` the robot, :meth:`display` ``first``
        and place the camera; on any failure the server is stopped again."""
        import zmq

        self._server = ServerProcess(host, port, allowed_hosts=allowed_hosts)
        self._closed = False
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
                self._vis = meshcat.Visualizer(zmq_url=self._server.zmq_url)
            socket = self._vis.window.zmq_socket
            socket.setsockopt(zmq.RCVTIMEO, _TIMEOUT_MS)
            socket.setsockopt(zmq.SNDTIMEO, _TIMEOUT_MS)
            socket.setsockopt(zmq.LINGER, 0)
            draw()
            self.display(first)
            self.set_camera()
        except BaseException:
            self.close()
            raise
        self.url = self._server.url
        """The page's address (``http://127.0.0.1:PORT/static/``)."""
        if open_browser and _has_display():
            webbrowser.open(self.url, new=2)

    # -- server ---------------------------------------------------------------------------
    @property
    def port(self) -> int:
        """The TCP port the server listens on."""
        return self._server.port

    @property
    def host(self) -> str:
        """The address the server listens on."""
        return self._server.host

    @property
    def server_pid(self) -> int:
        """Process id of the server (a child of this process)."""
        return self._server.pid

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Stop the server (idempotent)."""
        if self._closed:
            return
        self._closed = True
        vis = getattr(self, "_vis", None)
        if vis is not None:
            vis.window.zmq_socket.close(linger=0)
        self._server.close()

    def __enter__(self: _S) -> _S:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _node(self, path: str) -> Any:
        if self._closed:
            raise ViewerServerError("the viewer is closed")
        return self._vis[path]

    def _send(self, fn: Any, *args: Any, **kwargs: Any) -> Any:
        import zmq

        try:
            return fn(*args, **kwargs)
        except zmq.ZMQError as exc:
            raise ViewerServerError(f"the viewer server does not answer: {exc}") from None

    # -- what a viewer draws ----------------------------------------------------------------
    def display(self, q: ArrayLike, /) -> None:
        """Draw the robot at the configuration q."""
        raise NotImplementedError

    def _extent(self) -> float:
        """The robot's size at the configuration drawn last [m] (for the default camera)."""
        raise NotImplementedError

    def _draw_frame(self, frame: Any, q: FloatArray) -> None:
        """Draw the configuration q in the animation frame ``frame``."""
        raise NotImplementedError

    # -- camera ---------------------------------------------------------------------------
    def set_camera(self, position: ArrayLike | None = None) -> FloatArray:
        """Place the camera, which looks at the base origin; default along (1, 0.8, 0.6) at
        2.2 times the robot's size (:meth:`_extent`, at least 0.3 m). Returns the position."""
        if position is None:
            size = max(self._extent(), 0.3)
            direction = np.array([1.0, 0.8, 0.6])
            p = 2.2 * size * direction / np.linalg.norm(direction)
        else:
            p = as_array(position, 3, "position", unit=" [m]")
            if p.ndim != 1:
                raise InputError(f"position must have shape (3,), got {p.shape}")
        # meshcat's camera node is y-up (three.js): base (x, y, z) is (x, z, -y) there
        node = self._node("/Cameras/default/rotated/<object>")
        self._send(node.set_property, "position", [float(p[0]), float(p[2]), float(-p[1])])
        return p

    # -- overlays -------------------------------------------------------------------------
    def _frames_root(self) -> Any:
        """The node of the frames' triads, emptied."""
        root = self._node(f"{_OVERLAY}/frames")
        self._send(root.delete)
        return root

    def _draw_triad(self, node: Any, name: str, length: float, labels: bool) -> None:
        """A triad of axes of ``length`` [m] at ``node``, and (``labels``) ``name`` written on
        a small square at it."""
        import meshcat.geometry as mg

        self._send(node["triad"].set_object, mg.triad(length))
        if labels:
            label = node["label"]
            self._send(label.set_object, _label(name, 0.6 * length))
            offset = np.eye(4)
            offset[:3, 3] = (0.35 * length, 0.35 * length, 0.0)
            self._send(label.set_transform, offset)

    def _draw_path(self, points: FloatArray, color: int) -> None:
        """The line through ``points`` (N, 3) [m], colour 0xRRGGBB."""
        import meshcat.geometry as mg

        line = mg.Line(
            mg.PointsGeometry(points.T.astype(np.float32)),
            mg.LineBasicMaterial(color=int(color), linewidth=2),
        )
        self._send(self._node(f"{_OVERLAY}/path").set_object, line)

    @staticmethod
    def _check_ellipsoid(kind: str, scale: float) -> None:
        if kind not in ("velocity", "force"):
            raise InputError(f"kind must be 'velocity' or 'force', got {kind!r}")
        if not (math.isfinite(scale) and scale > 0):
            raise InputError(f"scale must be positive, got {scale!r}")

    def _draw_ellipsoid(
        self,
        axes: ArrayLike,
        lengths: FloatArray,
        centre: ArrayLike,
        kind: str,
        scale: float,
        color: int | None,
    ) -> FloatArray:
        """The ellipsoid of semi-axes ``scale * lengths`` along ``axes`` (columns) at
        ``centre``, translucent; returns its transform [U diag(scale l); centre]."""
        import meshcat.geometry as mg

        semi = np.maximum(scale * lengths, 1e-6)  # a flat direction stays drawable
        T = np.eye(4)
        T[:3, :3] = np.asarray(axes) @ np.diag(semi)
        T[:3, 3] = centre
        colour = color if color is not None else (0x3C78D8 if kind == "velocity" else 0xF08C1E)
        node = self._node(f"{_OVERLAY}/ellipsoid")
        material = mg.MeshLambertMaterial(color=int(colour), opacity=0.4, transparent=True)
        self._send(node.set_object, mg.Sphere(1.0), material)
        self._send(node.set_transform, T)
        return T

    # -- motion ---------------------------------------------------------------------------
    def _trajectory(self, t: ArrayLike, Q: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """(t, Q) checked: N finite increasing times [s], configurations of shape (N, dof)."""
        n, name = self._dof, self._Q_NAME
        t_arr = np.asarray(t, dtype=np.float64)
        Q_arr = as_array(Q, n, name, unit=self._Q_UNIT)
        if t_arr.ndim != 1 or t_arr.size < 1 or not np.isfinite(t_arr).all():
            raise InputError(f"t must be a finite 1-D array of times [s], got shape {t_arr.shape}")
        if Q_arr.ndim != 2 or Q_arr.shape[0] != t_arr.size:
            raise InputError(
                f"{name} must have shape ({t_arr.size}, {n}) to match t, got {Q_arr.shape}"
            )
        if np.any(np.diff(t_arr) <= 0):
            k = int(np.argmax(np.diff(t_arr) <= 0))
            raise InputError(
                f"t must increase strictly; t[{k}] = {t_arr[k]} >= t[{k + 1}] = {t_arr[k + 1]}"
            )
        return t_arr, Q_arr

    def _play(
        self,
        t: ArrayLike,
        Q: ArrayLike,
        *,
        speed: float,
        loop: bool,
        max_duration: float | None,
        rate: float,
    ) -> int:
        """The viewers' ``play``: the sample at the current time at each tick, late ones
        skipped; returns the number of frames drawn."""
        t_arr, Q_arr = self._trajectory(t, Q)
        if not (math.isfinite(speed) and speed > 0):
            raise InputError(f"speed must be positive, got {speed!r}")
        if not (math.isfinite(rate) and rate > 0):
            raise InputError(f"rate must be positive [Hz], got {rate!r}")
        span = (t_arr[-1] - t_arr[0]) / speed
        start = time.perf_counter()
        drawn, last = 0, -1
        while True:
            elapsed = time.perf_counter() - start
            if max_duration is not None and elapsed >= max_duration:
                return drawn
            if elapsed > span and not loop:
                if last != t_arr.size - 1:
                    self.display(Q_arr[-1])
                    drawn += 1
                return drawn
            phase = elapsed % span if (loop and span > 0) else min(elapsed, span)
            k = int(np.searchsorted(t_arr, t_arr[0] + phase * speed, side="right")) - 1
            k = min(max(k, 0), t_arr.size - 1)
            if k != last:
                self.display(Q_arr[k])
                drawn += 1
                last = k
            time.sleep(1.0 / rate)

    def _animation(self, t: FloatArray, Q: FloatArray, fps: float) -> Any:
        """The meshcat animation of (t, Q) resampled at ``fps`` (linear interpolation of each
        coordinate), both ends included."""
        import meshcat.animation as ma

        times = np.arange(t[0], t[-1], 1.0 / fps) if t[-1] > t[0] else t[:1]
        times = np.append(times, t[-1]) if times[-1] < t[-1] else times
        resampled = np.stack([np.interp(times, t, Q[:, j]) for j in range(self._dof)], axis=1)
        animation = ma.Animation(default_framerate=fps)
        for i, q in enumerate(resampled):
            with animation.at_frame(self._vis, i) as frame:
                self._draw_frame(frame, q)
        return animation

    def _export_html(
        self,
        path: str | Path,
        t: ArrayLike | None,
        Q: ArrayLike | None,
        *,
        fps: float,
        loop: bool,
        force: bool,
    ) -> Path:
        """The viewers' ``export_html``: the animation is built (so every frame can be drawn)
        before anything is sent, and the page written through a temporary file."""
        out = check_output(path, force)  # before the animation is built
        if (t is None) != (Q is None):
            raise InputError(f"export_html needs both t and {self._Q_NAME}, or neither")
        if not (math.isfinite(fps) and fps > 0):
            raise InputError(f"fps must be positive [Hz], got {fps!r}")
        if t is not None and Q is not None:
            t_arr, Q_arr = self._trajectory(t, Q)
            animation = self._animation(t_arr, Q_arr, fps)
            self.display(Q_arr[0])
            repetitions = 1_000_000 if loop else 1
            self._send(self._vis.set_animation, animation, play=True, repetitions=repetitions)
        html = self._send(self._vis.static_html)
        with atomic_output(out, force=force) as tmp:  # checked again: no clobbering race
            tmp.write_text(html, encoding="utf-8")
        return out

    # -- notebooks ------------------------------------------------------------------------
    def jupyter_cell(self, height: int = 400) -> Any:
        """meshcat's notebook cell: an ``IPython.display.HTML`` iframe on ``url``."""
        if self._closed:
            raise ViewerServerError("the viewer is closed")
        return self._vis.jupyter_cell(height=height)
