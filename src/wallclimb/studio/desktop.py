"""``wallclimb view``: the live session in MuJoCo's own desktop viewer (``mujoco.viewer.launch_passive``).

The viewer shows the session's own ``MjData``; the physics thread keeps running the climb. This
loop takes the session's lock about :data:`VIEW_HZ` times a second to copy the viewer's state in and
out (``Handle.sync``), which is also when MuJoCo's mouse perturbation (double-click a body, then
Ctrl + drag) reaches the climber as ``xfrc_applied``, a user's push like the studio's ``Push``.

Keys (also listed on screen): the ones that mean the same in MuJoCo's viewer keep that meaning.
"""

from __future__ import annotations

import os
import queue
import threading
import time
from collections.abc import Callable

import numpy as np

from wallclimb.errors import WallclimbError
from wallclimb.model.figure import state_geoms
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.outputs.palette import EFFECTOR_SHORT, state_label, state_rgb
from wallclimb.routes.geometry import WallFrame
from wallclimb.simulation.live import SPEEDS, LiveSession
from wallclimb.studio.keys import _BACKSPACE, _EQUAL, _MINUS, _N, _PUSH_KEYS, _RIGHT, _SPACE, KEYS, PUSH_N

VIEW_HZ = 60.0
_VIEWER_JOIN_S = 10.0  # how long to wait for the viewer's thread to tear its window down


class NoDisplayError(WallclimbError):
    """There is no display to open a window on."""


def require_display() -> None:
    """Raise :class:`NoDisplayError` when no X11 / Wayland display is set."""
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise NoDisplayError(
            "no display: `wallclimb view` opens a desktop window (set DISPLAY, e.g. run it under xvfb-run), "
            "or use `wallclimb studio` for the browser"
        )


class DesktopView:
    """Keys -> session calls, session -> MuJoCo's passive viewer."""

    def __init__(self, session: LiveSession) -> None:
        self.session = session
        self._keys: queue.SimpleQueue[int] = queue.SimpleQueue()
        wall = WallFrame(session.wall_angle_deg)
        self._normal, self._on_wall = wall.normal, wall.disc_mat  # route mode's target discs lie on the face
        self.handle = None

    def _on_key(self, key: int) -> None:  # called on the viewer's thread: just queue it
        self._keys.put(key)

    def _actions(self) -> dict[int, Callable[[], object]]:
        s = self.session

        def toggle() -> object:
            return s.resume() if s.paused else s.pause()

        def speed(direction: int) -> Callable[[], object]:
            def apply() -> object:
                k = min(range(len(SPEEDS)), key=lambda i: abs(SPEEDS[i] - s.speed))
                return s.set_speed(SPEEDS[min(max(k + direction, 0), len(SPEEDS) - 1)])

            return apply

        def next_strategy() -> object:
            names = s.catalogue.names()
            current = s.strategy.name
            index = names.index(current) if current in names else -1
            return s.select_strategy(names[(index + 1) % len(names)])

        actions: dict[int, Callable[[], object]] = {
            _SPACE: toggle,
            _RIGHT: s.step,
            _BACKSPACE: s.reset,
            _MINUS: speed(+1),
            _EQUAL: speed(-1),
            _N: next_strategy,
        }
        for key, direction in _PUSH_KEYS.items():
            actions[key] = lambda d=direction: s.push(d, PUSH_N)  # type: ignore[misc]
        return actions

    def run(self, stop: Callable[[], bool] = lambda: False) -> None:
        """Open the window and show the climb until the window closes or ``stop()`` is true."""
        require_display()
        import mujoco
        import mujoco.viewer

        s = self.session
        before = set(threading.enumerate())
        try:
            handle = mujoco.viewer.launch_passive(
                s.model, s.data, key_callback=self._on_key, show_left_ui=False, show_right_ui=False
            )
        except Exception as exc:
            raise NoDisplayError(f"cannot open a window on display {os.environ.get('DISPLAY', '')!r}: {exc}") from None
        self.handle = handle
        # The viewer renders on its own daemon thread; ``Handle.close`` only asks it to stop. Joining it
        # before returning keeps its GLFW teardown from racing the session's close and interpreter exit.
        viewer_threads = [t for t in threading.enumerate() if t not in before]
        actions = self._actions()
        geoms = [state_geoms(s.model, e.name) for e in s.sim.climber.effectors]
        for g in geoms:
            s.model.geom_matid[g] = -1  # visual only: let geom_rgba show each effector's state, as in the video
        s.start()
        period = 1.0 / VIEW_HZ
        try:
            with handle:
                handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
                handle.cam.trackbodyid = s.sim.climber.root_body
                handle.cam.distance = 3.0  # from behind and a little to the right, as in the video
                handle.cam.azimuth = 20.0
                handle.cam.elevation = -12.0
                while handle.is_running() and not stop():
                    start = time.perf_counter()
                    with s.lock:
                        s.data.xfrc_applied[:] = 0.0  # the mouse's force lasts while it drags; pushes re-apply
                        for geom, code in zip(geoms, s.snapshot.states, strict=True):
                            s.model.geom_rgba[geom, :3] = state_rgb(code)
                        self._draw_targets(handle.user_scn)
                        handle.sync()
                    while not self._keys.empty():  # after sync: MuJoCo's own reset has already happened
                        action = actions.get(self._keys.get())
                        if action is not None:
                            action()
                    handle.set_texts(self._texts())
                    time.sleep(max(0.0, period - (time.perf_counter() - start)))
        finally:  # ``with handle`` has asked the viewer to close
            for thread in viewer_threads:
                thread.join(timeout=_VIEWER_JOIN_S)
            self.handle = None

    def _draw_targets(self, scn: object) -> None:
        """Route mode: a disc in the limb's colour on the face around each limb's target hold, as in the video."""
        import mujoco

        snap = self.session.snapshot
        assert isinstance(scn, mujoco.MjvScene)
        scn.ngeom = 0
        normal, on_wall = self._normal, self._on_wall
        for point, code in zip(snap.target_points, snap.states, strict=False):
            if point is None or scn.ngeom >= scn.maxgeom:
                continue
            p = np.asarray(point)
            pos = p - float(p @ normal) * normal + 0.003 * normal  # on the face, just in front of it
            rgba = np.array([*state_rgb(code), 0.55], dtype=np.float32)
            mujoco.mjv_initGeom(
                scn.geoms[scn.ngeom], mujoco.mjtGeom.mjGEOM_CYLINDER, np.array([0.09, 0.0015, 0.0]), pos, on_wall, rgba
            )
            scn.ngeom += 1

    def _texts(self) -> list[tuple[int | None, int | None, str | None, str | None]]:
        import mujoco

        snap = self.session.snapshot
        limbs = "  ".join(f"{EFFECTOR_SHORT[e]} {state_label(c)}" for e, c in zip(EFFECTORS, snap.states, strict=True))
        status = (
            f"{snap.strategy}  t={snap.time_s:.1f} s  x{snap.speed:g}  {snap.status}\n"
            f"height gained {snap.height_gain_m:.2f} m  real-time factor {snap.real_time_factor:.2f}\n{limbs}"
        )
        keys = "\n".join(k for k, _ in KEYS), "\n".join(v for _, v in KEYS)
        return [
            (mujoco.mjtFontScale.mjFONTSCALE_150, mujoco.mjtGridPos.mjGRID_TOPLEFT, status, None),
            (mujoco.mjtFontScale.mjFONTSCALE_100, mujoco.mjtGridPos.mjGRID_BOTTOMRIGHT, keys[0], keys[1]),
        ]
