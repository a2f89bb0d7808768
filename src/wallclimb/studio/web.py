"""``wallclimb studio``: a live climbing session in the browser, served by viser.

The physics runs in the :class:`~wallclimb.simulation.live.LiveSession`'s own thread; this module
only draws. Its render thread reads the session's latest snapshot :data:`SCENE_HZ` times a second
and poses the scene, refreshes the readouts at :data:`READOUT_HZ` and the plot at :data:`PLOT_HZ`.
viser sends the changes to each open tab; a tab that cannot keep up gets the newest pose of the
scene instead of a queue of old frames, while its panel gets every update as before
(:mod:`~wallclimb.studio.flow`), and a tab that closes or stalls never delays the physics thread,
which does not wait for any front-end.
"""

from __future__ import annotations

import contextlib
import errno
import io
import socket
import threading
import time
from dataclasses import dataclass

import numpy as np
import viser

from wallclimb.errors import InvalidParameterError
from wallclimb.simulation.live import LiveSession
from wallclimb.studio.fields import install_client_js
from wallclimb.studio.flow import SceneGate
from wallclimb.studio.panel import StudioPanel
from wallclimb.studio.route_edit import RouteEditPanel
from wallclimb.studio.scene import StudioScene

SCENE_HZ = 32.0
"""Scene frames per second asked of the render thread: a little over 30 so that jitter keeps it >= 30."""
READOUT_HZ = 5.0
PLOT_HZ = 2.0
CAMERA_VIEWS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "reset": ((-2.6, -1.3, 0.7), (0.0, 0.0, 0.25)),
    "front": ((-3.2, 0.0, 0.4), (0.0, 0.0, 0.2)),
    "side": ((-1.0, -3.3, 0.4), (0.0, 0.0, 0.2)),
}
"""Camera position and look-at of each preset, relative to the pelvis (m): the start view (behind the
climber and to its right, as in the video), ``front`` (the climber seen from behind, facing the
wall) and ``side`` (from its right)."""


def check_port_free(host: str, port: int) -> None:
    """Raise :class:`InvalidParameterError` (one line) if ``host:port`` cannot be bound now.

    viser would silently move to the next free port; a user who asked for a port must get that
    port or be told it is busy.
    """
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise InvalidParameterError(f"--host {host!r}: not an address of this machine ({exc.strerror})") from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as probe:
        # As the server will: a port in TIME_WAIT after an earlier studio is free; one listened on is not.
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(address)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise InvalidParameterError(
                    f"--port {port}: already in use on {host}; stop the other server or choose another port"
                ) from None
            raise InvalidParameterError(f"--host {host} --port {port}: cannot listen there ({exc.strerror})") from None


@dataclass
class StudioTimings:
    """What the render thread measured: per-frame cost of drawing, and frames drawn."""

    frames: int = 0
    draw_s: float = 0.0
    max_draw_s: float = 0.0

    @property
    def mean_draw_ms(self) -> float:
        return 1000.0 * self.draw_s / self.frames if self.frames else 0.0


class Studio:
    """The browser front-end of one live session."""

    def __init__(self, session: LiveSession, host: str = "127.0.0.1", port: int = 8080) -> None:
        check_port_free(host, port)
        self.session = session
        with contextlib.redirect_stdout(io.StringIO()):  # viser's own banner; the CLI prints the URL itself
            self.server = viser.ViserServer(host=host, port=port, label="wallclimb studio", verbose=False)
        if self.server.get_port() != port:  # lost a race for the port: viser took the next one
            self.server.stop()
            raise InvalidParameterError(f"--port {port}: already in use on {host}; choose another port")
        self.host = host
        self.port = port
        self.server.scene.set_up_direction("+z")
        install_client_js(self.server)
        self.gate = SceneGate(self.server)
        self.scene = StudioScene(
            self.server,
            session.model,
            session.wall_angle_deg,
            session.route,
            on_drag=self._on_drag,
            on_hold_drag=self._on_hold_drag,
        )
        # The scene is shifted so that the pelvis stays at the origin: this camera follows the climber,
        # from behind and a little to its right, as in the video.
        self.server.initial_camera.position = CAMERA_VIEWS["reset"][0]
        self.server.initial_camera.look_at = CAMERA_VIEWS["reset"][1]
        self.server.scene.configure_environment_map(hdri=None, environment_intensity=0.0)
        self.server.scene.add_light_ambient("/lights/ambient", intensity=0.6)
        self.server.scene.add_light_hemisphere("/lights/sky", sky_color=(255, 255, 250), ground_color=(120, 110, 100))
        self.server.scene.add_light_directional("/lights/sun", intensity=1.5, position=(-4.0, -3.0, 5.0))
        self.panel = StudioPanel(self.server, session, camera=self.set_camera, forces=self._show_forces)
        self.routes = RouteEditPanel(self.server, session, self.scene, self.panel.say, session.wall_height_m)
        self.timings = StudioTimings()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._render_loop, name="wallclimb-studio-render", daemon=True)

    # ------------------------------------------------------------------ view
    def set_camera(self, mode: str) -> None:
        """``follow`` / ``free`` (the scene follows the pelvis or stays put), ``front`` / ``side`` (a view of
        the climber from behind / from its right) or ``reset`` (the start view, following) for every tab."""
        pelvis = self.session.snapshot.xpos[self.scene._root]
        if mode in ("follow", "free", "reset"):
            follow = mode != "free"
            was = self.scene.follow
            self.scene.follow = follow
            shift = np.zeros(3) if follow == was else (-pelvis if follow else pelvis)  # keep the view
            for client in self.server.get_clients().values():
                cam = client.camera
                if mode == "reset":
                    cam.up_direction = (0.0, 0.0, 1.0)
                    cam.position, cam.look_at = CAMERA_VIEWS["reset"]
                else:
                    position, look_at = np.array(cam.position), np.array(cam.look_at)
                    cam.look_at = tuple(look_at + shift)
                    cam.position = tuple(position + shift)
            return
        position, look_at = (np.array(v) for v in CAMERA_VIEWS[mode])
        centre = np.zeros(3) if self.scene.follow else pelvis
        for client in self.server.get_clients().values():
            client.camera.up_direction = (0.0, 0.0, 1.0)
            client.camera.look_at = tuple(centre + look_at)
            client.camera.position = tuple(centre + position)

    def _show_forces(self, on: bool) -> None:
        self.scene.show_forces = on
        self.session.publish_forces = on

    def _on_drag(self, phase: str, body: int, point: np.ndarray) -> None:
        s = self.session
        try:
            if phase == "start":
                s.drag_start(body, point).result(timeout=10.0)
                self.panel.say(f"dragging body {s.model.body(body).name}: release to let go")
            elif phase == "update":
                s.drag_to(point)
            else:
                s.drag_end().result(timeout=10.0)
                self.panel.say("let go")
        except Exception as exc:
            self.panel.say(str(exc), error=True)

    def _on_hold_drag(self, phase: str, hold_id: str, origin: np.ndarray, direction: np.ndarray) -> None:
        try:
            self.routes.dragged(phase, hold_id, origin, direction)
        except Exception as exc:
            self.panel.say(f"{type(exc).__name__}: {exc}", error=True)

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}"

    def start(self) -> None:
        """Start drawing (the session's physics thread is started too, if it is not running)."""
        self.session.start()
        self._thread.start()

    def stop(self) -> None:
        """Stop drawing and serving (the session is left to its owner)."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()
            time.sleep(0.1)  # viser's thread says "Server stopped" as it ends

    def _render_loop(self) -> None:
        period = 1.0 / SCENE_HZ
        next_frame = time.perf_counter()
        next_readout = next_plot = next_frame
        last_frame = -1
        while not self._stop.is_set():
            now = time.perf_counter()
            if now < next_frame:
                self._stop.wait(next_frame - now)
                continue
            next_frame += period  # drift-free: a late frame does not push the later ones back
            if now - next_frame > period:  # more than a frame behind (a stall): start counting again
                next_frame = now + period
            snap = self.session.snapshot
            try:
                if snap.frame != last_frame:
                    last_frame = snap.frame
                    start = time.perf_counter()
                    self.scene.update(snap)
                    self.gate.mark()
                    self.server.flush()
                    cost = time.perf_counter() - start
                    t = self.timings
                    t.frames += 1
                    t.draw_s += cost
                    t.max_draw_s = max(t.max_draw_s, cost)
                if now >= next_readout:
                    next_readout = now + 1.0 / READOUT_HZ
                    self.panel.show(snap)
                if now >= next_plot:
                    next_plot = now + 1.0 / PLOT_HZ
                    self.panel.show_history()
            except Exception as exc:
                self.panel.say(f"display error: {type(exc).__name__}: {exc}", error=True)
