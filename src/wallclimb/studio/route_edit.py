"""Setting a route in the browser: holds added, selected, moved and deleted on the wall, start holds, saving.

:class:`RouteDraft` is the route as the user edits it: a list of holds on the wall face and the
start hold of each limb. :class:`RouteEditPanel` is its panel (the ``Route`` folder) and its
pointer handling:

- with ``Edit holds`` on, a click on the wall adds a hold of the kind chosen in ``Hold kind`` where
  the click's ray meets the wall's face (the face of the tilted wall, :class:`~wallclimb.routes.geometry.WallFrame`);
  a click within :data:`SELECT_RADIUS_M` of a hold selects it instead (a gold ring); a selected
  hold is dragged with the left button to move it on the face, and ``Delete hold`` removes it;
- ``Start hold for`` gives the selected hold a limb's start (the limb's start moves from its old
  hold): the start holds are marked with a white ring and the limb's short name (RH, LH, RF, LF).
  Editing begins with the start holds of the climb under way marked; while a limb has no start
  hold (its hold was deleted) the start is chosen automatically, as for a route file without ``start``;
- after each edit the route is checked as ``wallclimb run --route`` checks a route file, and the
  next ``Reset`` climbs it (:meth:`~wallclimb.simulation.live.LiveSession.set_route`); a route
  that cannot be climbed yet is said in ``Message`` and the last good one stays the next;
- ``Route file name`` and ``Save route`` write the route file into ``--routes-dir``
  (:meth:`~wallclimb.simulation.live.LiveSession.save_route`).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import viser

from wallclimb.errors import WallclimbError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.routes.loader import ROUTE_WALL_WIDTH_M
from wallclimb.routes.route import HOLD_KINDS, Hold, Route
from wallclimb.simulation.live import LiveSession
from wallclimb.studio.panel import _set
from wallclimb.studio.scene import StudioScene

SELECT_RADIUS_M = 0.06
"""A click this close (on the face) to a hold selects it instead of adding one."""
NO_START = "none"
EDITED_ROUTE_NAME = "studio"


class RouteDraft:
    """The route being edited: holds, each limb's start hold, the selected hold."""

    def __init__(self, route: Route | None, start: tuple[str, ...] | None) -> None:
        self.holds: list[Hold] = list(route.holds) if route is not None else []
        self.start: dict[str, str] = dict(zip(EFFECTORS, start, strict=True)) if start else {}
        self.selected: str | None = None
        self.name = route.name if route is not None else EDITED_ROUTE_NAME
        self.description = route.description if route is not None else ""
        self.kinds = route.kinds if route is not None else None

    def find(self, hold_id: str) -> int:
        return next(i for i, h in enumerate(self.holds) if h.id == hold_id)

    def nearest(self, y_m: float, z_m: float, radius_m: float = SELECT_RADIUS_M) -> str | None:
        """The id of the hold nearest ``(y, z)`` on the face, if it lies within ``radius_m``."""
        if not self.holds:
            return None
        yz = np.array([[h.y_m, h.z_m] for h in self.holds])
        k = int(np.argmin(np.hypot(yz[:, 0] - y_m, yz[:, 1] - z_m)))
        return self.holds[k].id if np.hypot(yz[k, 0] - y_m, yz[k, 1] - z_m) <= radius_m else None

    def add(self, y_m: float, z_m: float, kind: str) -> Hold:
        taken = {h.id for h in self.holds}
        n = len(self.holds) + 1
        while f"h{n}" in taken:
            n += 1
        hold = Hold(id=f"h{n}", y_m=round(y_m, 4), z_m=round(z_m, 4), kind=kind)
        self.holds.append(hold)
        self.selected = hold.id
        return hold

    def move(self, hold_id: str, y_m: float, z_m: float) -> Hold:
        i = self.find(hold_id)
        self.holds[i] = replace(self.holds[i], y_m=round(y_m, 4), z_m=round(z_m, 4))
        return self.holds[i]

    def delete(self, hold_id: str) -> None:
        del self.holds[self.find(hold_id)]
        self.start = {e: h for e, h in self.start.items() if h != hold_id}
        if self.selected == hold_id:
            self.selected = None

    def set_start(self, hold_id: str, effector: str | None) -> None:
        """Make ``hold_id`` the start hold of ``effector`` (``None``: of no limb)."""
        self.start = {e: h for e, h in self.start.items() if h != hold_id and e != effector}
        if effector is not None:
            self.start[effector] = hold_id

    def start_of(self, hold_id: str) -> str | None:
        return next((e for e, h in self.start.items() if h == hold_id), None)

    def route(self, wall_height_m: float, angle_deg: float) -> Route:
        """The draft as a :class:`Route` on the session's wall (raises :class:`WallclimbError`)."""
        if not self.holds:
            raise WallclimbError("the route has no holds; click on the wall to add one")
        s = self.start
        start = (s["right_hand"], s["left_hand"], s["right_foot"], s["left_foot"]) if len(s) == len(EFFECTORS) else None
        route = Route(
            name=self.name,
            holds=tuple(self.holds),
            description=self.description,
            wall_height_m=wall_height_m,
            angle_deg=angle_deg,
            start=start,
        )
        return route if self.kinds is None else replace(route, kinds=self.kinds)


class RouteEditPanel:
    """The ``Route`` folder of the panel and the clicks and drags that edit holds (see the module docstring)."""

    def __init__(
        self,
        server: viser.ViserServer,
        session: LiveSession,
        scene: StudioScene,
        say: Callable[..., None],
        wall_height_m: float,
    ) -> None:
        self.server = server
        self.session = session
        self.scene = scene
        self._say = say
        self._lock = threading.RLock()
        self.wall_height_m = wall_height_m
        self.draft = RouteDraft(session.route, session.start_hold_ids)
        gui = server.gui
        with gui.add_folder("Route"):
            self.edit = gui.add_checkbox(
                "Edit holds", False, hint="click on the wall: add a hold (or select one); drag a hold to move it"
            )
            self.kind = gui.add_dropdown("Hold kind", HOLD_KINDS, initial_value=HOLD_KINDS[0])
            self.selected = gui.add_text("Selected hold", "", disabled=True)
            self.start_for = gui.add_dropdown(
                "Start hold for",
                (NO_START, *EFFECTORS),
                initial_value=NO_START,
                hint="the limb that starts on the selected hold (its start moves here)",
            )
            self.delete = gui.add_button("Delete hold", disabled=True)
            self.file_name = gui.add_text("Route file name", self.draft.name)
            self.save = gui.add_button("Save route", hint=f"write the route file into {session.routes_dir}")
        self._wire()
        self._redraw()

    # ------------------------------------------------------------------ state -> screen
    def _redraw(self) -> None:
        d = self.draft
        self.scene.show_holds(d.holds, d.start, d.selected if self.edit.value else None)
        if d.selected is None:
            _set(self.selected, "")
            self.delete.disabled = True
            _set(self.start_for, NO_START)
            return
        h = d.holds[d.find(d.selected)]
        _set(self.selected, f"{h.id}: {h.kind} at y = {h.y_m:.2f} m, z = {h.z_m:.2f} m")
        self.delete.disabled = False
        _set(self.start_for, d.start_of(h.id) or NO_START)

    def _commit(self, what: str) -> None:
        """Check the edited route; if it can be climbed, the next Reset climbs it."""
        try:
            route = self.draft.route(self.wall_height_m, self.session.wall_angle_deg)
            self.session.set_route(route)
        except WallclimbError as exc:
            self._say(f"{what}; the route cannot be climbed yet: {exc}", True)
            return
        auto = "" if route.start is not None else " (start holds chosen automatically)"
        self._say(f"{what}; Reset climbs the edited route{auto}")

    # ------------------------------------------------------------------ pointer
    def wall_point(self, origin: np.ndarray, direction: np.ndarray) -> tuple[float, float] | None:
        """Face coordinates ``(y, z)`` where the ray meets the wall's face, if it does within the wall."""
        f = self.scene.frame
        n = f.normal
        denom = float(np.dot(direction, n))
        if abs(denom) < 1e-9:
            return None
        t = -float(np.dot(origin, n)) / denom
        if t <= 0:
            return None
        y, z, _ = f.face(origin + t * direction)
        if abs(y) > 0.5 * ROUTE_WALL_WIDTH_M or not 0.0 <= z <= self.wall_height_m:
            return None
        return y, z

    def clicked(self, origin: np.ndarray, direction: np.ndarray) -> None:
        """A click with ``Edit holds`` on: select the hold under it, or add one (world ray)."""
        with self._lock:
            point = self.wall_point(origin, direction)
            if point is None:
                self._say("the click missed the wall's face: click on the wall to add a hold", True)
                return
            y, z = point
            d = self.draft
            near = d.nearest(y, z)
            if near is not None:
                d.selected = near
                self._redraw()
                self._say(f"selected hold {near}: drag it to move it, or Delete hold")
                return
            hold = d.add(y, z, str(self.kind.value))
            self._redraw()
            self._commit(f"added {hold.kind} {hold.id} at y = {hold.y_m:.2f} m, z = {hold.z_m:.2f} m")

    def dragged(self, phase: str, hold_id: str, origin: np.ndarray, direction: np.ndarray) -> None:
        """A hold dragged with ``Edit holds`` on: it follows the pointer on the face; the route is checked
        on release."""
        if not self.edit.value:
            return
        with self._lock:
            d = self.draft
            if phase == "start":
                d.selected = hold_id
            point = self.wall_point(origin, direction)
            if point is not None and any(h.id == hold_id for h in d.holds):
                hold = d.move(hold_id, *point)
                self._redraw()
                if phase == "end":
                    self._commit(f"moved {hold.id} to y = {hold.y_m:.2f} m, z = {hold.z_m:.2f} m")

    # ------------------------------------------------------------------ wiring
    def _wire(self) -> None:
        def on_click(event: viser.SceneClickEvent) -> None:
            origin = np.asarray(event.ray_origin, dtype=float) - self.scene.offset
            self.clicked(origin, np.asarray(event.ray_direction, dtype=float))

        @self.edit.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            with self._lock:
                if self.edit.value:
                    self.server.scene.on_click()(on_click)
                    self._say("Edit holds: click on the wall to add a hold, on a hold to select it; drag to move")
                else:
                    self.server.scene.remove_click_callback("all")
                    self.draft.selected = None
                    self._say("Edit holds off")
                self._redraw()

        @self.delete.on_click
        def _(e: viser.GuiEvent) -> None:
            with self._lock:
                hold_id = self.draft.selected
                if hold_id is None:
                    return
                self.draft.delete(hold_id)
                self._redraw()
                self._commit(f"deleted hold {hold_id}")

        @self.start_for.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            with self._lock:
                hold_id = self.draft.selected
                value = str(self.start_for.value)
                effector = None if value == NO_START else value
                if hold_id is None or self.draft.start_of(hold_id) == effector:
                    return
                self.draft.set_start(hold_id, effector)
                self._redraw()
                marked = len(self.draft.start)
                what = f"{hold_id} is the start hold of {effector}" if effector else f"{hold_id} is no start hold"
                if marked < len(EFFECTORS):
                    what += f" ({marked} of {len(EFFECTORS)} limbs have a start hold)"
                self._commit(what)

        @self.save.on_click
        def _(e: viser.GuiEvent) -> None:
            with self._lock:
                try:
                    route = self.draft.route(self.wall_height_m, self.session.wall_angle_deg)
                    path = self.session.save_route(str(self.file_name.value), route)
                except WallclimbError as exc:
                    self._say(f"Save route: {exc}", True, e.client)
                    return
                except Exception as exc:  # an unexpected failure is one line too, never a traceback
                    self._say(f"Save route: {type(exc).__name__}: {exc}", True, e.client)
                    return
                self.draft.name = path.stem
                self._say(f"saved the route as {path} (wallclimb run --route {path})")
