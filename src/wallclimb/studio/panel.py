"""The studio's control panel (viser GUI): every control turns into one call on the live session.

Labels are stable so that a person and a test find them: ``Strategy``, ``Pause``, ``Resume``,
``Step size``, ``Step``, ``Reset``, ``Loop``, ``Slow motion``, ``Time``, ``Push direction``,
``Push force (N)``, ``Push``, ``File name``, ``Save strategy``, ``Record``, ``Message``, ``Controller``;
in ``View``: ``Camera``, ``Reset view``, ``Forces``; per effector every timing key (``give_up``,
``move_after``, ``move_limit``, ``reach_tolerance``, ``move_ramp``, ``swing_ramp``:
:data:`~wallclimb.climbing.strategy.TIMING_KEYS`); per rule ``rule N delay`` and ``rule N``; per pose
DOF a slider named after the DOF in the folders ``hands.swing``, ``hands.hold``, ``feet.swing``, ``feet.hold``.

Numbers are typed into :class:`~wallclimb.studio.fields.CommitField` s: they apply on Enter or on
leaving the field, never while typing; a refused value stays marked in its field and ``Message``
says why and which value is in force. Keyboard shortcuts (viser commands, also in its command
palette, Ctrl+K): Space pause / resume, R reset, 1 / 2 / 3 a step of one tick / 10 ms / 100 ms.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

import numpy as np
import viser

from wallclimb.climbing.poses import POSE_KINDS, chain_keys
from wallclimb.climbing.strategy import TIMING_KEYS
from wallclimb.control.config import PRESETS
from wallclimb.errors import WallclimbError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.outputs.palette import EFFECTOR_SHORT, rgb255, state_label, state_rgb
from wallclimb.simulation.live import SPEEDS, STEP_SIZES_S, LiveSession
from wallclimb.simulation.live_edits import dof_range_deg
from wallclimb.simulation.live_physics import CHECKPOINT_S
from wallclimb.simulation.live_snapshot import LiveSnapshot
from wallclimb.simulation.push import MAX_PUSH_N, PUSH_DIRECTIONS
from wallclimb.studio.fields import CommitField

POSE_FOLDERS: tuple[tuple[str, str], ...] = tuple((g, k) for g in ("hands", "feet") for k in POSE_KINDS)
"""The pose tables the panel edits: ``hands`` / ``feet`` x ``swing`` / ``hold``."""
DEFAULT_PUSH_N = 300.0
ACTIVE = "● "
"""Prefix of the active option of a button group (the speed, the step size, the camera)."""
CAMERA_MODES = ("follow", "free", "front", "side")
STEP_LABELS = ("1 tick", "10 ms", "100 ms")
_PLOT_POINTS = 300
_EFFECTOR_STROKES = ("#1565c0", "#c62828", "#2e7d32", "#ef6c00")


def speed_label(factor: float) -> str:
    """``x1``, ``x0.5``, ... as on the slow-motion buttons."""
    return f"x{factor:g}"


def marked(options: tuple[str, ...], active: str) -> tuple[str, ...]:
    """``options`` with the active one marked by :data:`ACTIVE`."""
    return tuple(ACTIVE + o if o == active else o for o in options)


def unmarked(option: str) -> str:
    return option[len(ACTIVE) :] if option.startswith(ACTIVE) else option


class StudioPanel:
    """Builds the GUI on a viser server and forwards its events to a :class:`LiveSession`."""

    def __init__(
        self,
        server: viser.ViserServer,
        session: LiveSession,
        camera: Callable[[str], None] | None = None,
        forces: Callable[[bool], None] | None = None,
    ) -> None:
        self.server = server
        self.session = session
        self._lock = threading.RLock()
        self._camera = camera
        self._step_s = STEP_SIZES_S[0]
        self._ended_seen: str | None = None
        self._slider_time_s = -1.0
        gui = server.gui
        gui.configure_theme(control_width="large")
        speeds = tuple(speed_label(s) for s in SPEEDS)
        with gui.add_folder("Climb"):
            self.strategy = gui.add_dropdown(
                "Strategy", tuple(session.catalogue.names()), initial_value=session.strategy.name
            )
            if session.strategy.name not in session.catalogue.names():
                self.strategy.options = (*session.catalogue.names(), session.strategy.name)
                _set(self.strategy, session.strategy.name)
            self.controller = gui.add_dropdown(
                "Controller",
                tuple(dict.fromkeys((*PRESETS, session.controller_name))),
                initial_value=session.controller_name,
                hint="the controller's laws: default (effort-shaped) or paper (the paper's laws); restarts the climb",
            )
            self.pause = gui.add_button("Pause", hint="stop the clock (Space)")
            self.resume = gui.add_button("Resume", hint="start the clock again (Space)")
            self.step_size = gui.add_button_group("Step size", marked(STEP_LABELS, STEP_LABELS[0]))
            self.step = gui.add_button("Step", hint="one step of the chosen size (keys 1, 2, 3); pauses first")
            self.reset = gui.add_button("Reset", hint="climb again from the start pose with the strategy as edited (R)")
            self.loop = gui.add_checkbox("Loop", False, hint="after topping out or a fall, climb again by itself")
            self.speed = gui.add_button_group("Slow motion", marked(speeds, speed_label(session.speed)))
            self.time_slider = gui.add_slider(
                "Time",
                min=0.0,
                max=CHECKPOINT_S,
                step=CHECKPOINT_S,
                initial_value=0.0,
                hint="the climb since the last reset; moving it pauses and goes back to that moment",
            )
            self.push_direction = gui.add_dropdown("Push direction", tuple(PUSH_DIRECTIONS), initial_value="back")
            self.push_force = CommitField(
                gui, "Push force (N)", DEFAULT_PUSH_N, self._check_push_force, self.say, hint=f"0 to {MAX_PUSH_N:g} N"
            )
            self.push = gui.add_button("Push", hint="push the torso for 0.2 s (an external perturbation)")
            self.file_name = gui.add_text("File name", session.strategy.name)
            self.save = gui.add_button("Save strategy")
            self.record = gui.add_button("Record", hint=f"write the run since the last reset under {session.out_dir}")
            self.message = gui.add_text("Message", "", disabled=True)
        with gui.add_folder("View"):
            self.camera = gui.add_button_group("Camera", marked(CAMERA_MODES, "follow"))
            self.reset_view = gui.add_button("Reset view", hint="the start view, following the climber")
            self.forces = gui.add_checkbox(
                "Forces", False, hint="grip (black) and contact (purple) forces on the climber, 0.5 m per body weight"
            )
        self._camera_mode = "follow"
        self._forces_cb = forces
        with gui.add_folder("Readouts"):
            self.time = gui.add_text("Simulated time", "", disabled=True)
            self.rtf = gui.add_text("Real-time factor", "", disabled=True)
            self.height = gui.add_text("Height gained", "", disabled=True)
            self.rate = gui.add_text("Climb rate", "", disabled=True)
            self.status = gui.add_text("Status", "", disabled=True)
            self.limbs = gui.add_html("")
        with gui.add_folder("Plots", expand_by_default=False):
            x: Any = {"label": "t (s)"}
            scales: Any = {"x": {"time": False}}
            self.plot = gui.add_uplot(
                data=(np.zeros(2), np.zeros(2)),
                series=_series(x, {"label": "COM height (m)", "stroke": "#2e7d32", "width": 2}),
                scales=scales,
                title="COM height (m), last 30 s",
                aspect=2.0,
            )
            self.rate_plot = gui.add_uplot(
                data=(np.zeros(2), np.zeros(2)),
                series=_series(x, {"label": "climb rate (cm/s)", "stroke": "#6a1b9a", "width": 2}),
                scales=scales,
                title="Climb rate over 1 s (cm/s)",
                aspect=2.0,
            )
            self.grip_plot = gui.add_uplot(
                data=(np.zeros(2), *([np.zeros(2)] * len(EFFECTORS))),
                series=_series(
                    x,
                    *(
                        {"label": EFFECTOR_SHORT[e], "stroke": c, "width": 1.5}
                        for e, c in zip(EFFECTORS, _EFFECTOR_STROKES, strict=True)
                    ),
                ),
                scales=scales,
                title="Grip force (body weights)",
                aspect=2.0,
            )
            self.rtf_plot = gui.add_uplot(
                data=(np.zeros(2), np.zeros(2)),
                series=_series(x, {"label": "real-time factor", "stroke": "#37474f", "width": 1.5}),
                scales=scales,
                title="Real-time factor",
                aspect=2.0,
            )
        self._timing_fields: dict[tuple[str, str], CommitField] = {}
        self._delay_fields: list[CommitField] = []
        self._rule_items: list[Any] = []
        self._pose_sliders: dict[tuple[str, str, str], Any] = {}
        self._build_edits()
        self._wire()
        self._commands()

    # ------------------------------------------------------------------ feedback
    def say(self, text: str, error: bool = False, client: viser.ClientHandle | None = None) -> None:
        """Show ``text`` in the ``Message`` line (and as a notification for errors)."""
        _set(self.message, text)
        if error:
            self.notify("Refused", text, "red", client)

    def notify(self, title: str, text: str, color: str, client: viser.ClientHandle | None = None) -> None:
        """A notification in ``client``'s tab, or in every tab."""
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            c.add_notification(title, text, auto_close_seconds=6.0, color=color)  # type: ignore[call-overload]

    def _guard(self, client: viser.ClientHandle | None, action: Callable[[], object]) -> bool:
        """Run a session call; report a refused value instead of raising (the GUI never crashes)."""
        try:
            result = action()
            if isinstance(result, Future):
                result.result(timeout=30.0)
        except WallclimbError as exc:
            self.say(str(exc), error=True, client=client)
            return False
        except Exception as exc:
            self.say(f"{type(exc).__name__}: {exc}", error=True, client=client)
            return False
        return True

    # ------------------------------------------------------------------ actions (buttons and keys)
    def toggle_pause(self, client: viser.ClientHandle | None = None) -> None:
        s = self.session
        if s.paused:
            if self._guard(client, s.resume):
                self.say("running")
        elif self._guard(client, s.pause):
            self.say("paused")

    def do_step(self, seconds: float, client: viser.ClientHandle | None = None) -> None:
        """Pause if needed, then one step of ``seconds`` of simulated time (0: one control tick)."""
        s = self.session
        ticks = 1 if seconds <= 0 else s.ticks_for(seconds)
        if not s.paused and not self._guard(client, s.pause):
            return
        if self._guard(client, lambda: s.step(ticks)):
            size = "one tick" if seconds <= 0 else f"{1000 * seconds:g} ms"
            self.say(f"stepped {size} to {s.snapshot.time_s:.3f} s")

    def do_reset(self, client: viser.ClientHandle | None = None) -> None:
        if self._guard(client, self.session.reset):
            self.say("climbing again from the start")

    # ------------------------------------------------------------------ wiring
    def _wire(self) -> None:
        s = self.session

        @self.pause.on_click
        def _(e: viser.GuiEvent) -> None:
            if self._guard(e.client, s.pause):
                self.say("paused")

        @self.resume.on_click
        def _(e: viser.GuiEvent) -> None:
            if self._guard(e.client, s.resume):
                self.say("running")

        @self.step.on_click
        def _(e: viser.GuiEvent) -> None:
            self.do_step(self._step_s, e.client)

        @self.reset.on_click
        def _(e: viser.GuiEvent) -> None:
            self.do_reset(e.client)

        @self.step_size.on_click
        def _(e: viser.GuiEvent) -> None:
            label = unmarked(str(e.target.value))
            self._step_s = STEP_SIZES_S[STEP_LABELS.index(label)]
            self.step_size.options = marked(STEP_LABELS, label)
            self.say(f"Step makes {label}")

        @self.loop.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            on = bool(self.loop.value)
            if self._guard(e.client, lambda: s.set_loop(on)):
                self.say("Loop on: a climb that ends starts again" if on else "Loop off")

        @self.speed.on_click
        def _(e: viser.GuiEvent) -> None:
            label = unmarked(str(e.target.value))
            factor = {speed_label(f): f for f in SPEEDS}[label]
            if self._guard(e.client, lambda: s.set_speed(factor)):
                self.speed.options = marked(tuple(speed_label(f) for f in SPEEDS), label)
                self.say(f"slow motion {label}")

        @self.time_slider.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            wanted = float(self.time_slider.value)
            holder: list[float] = []
            if self._guard(e.client, lambda: holder.append(s.rewind(wanted).result(timeout=30.0))):
                self._slider_time_s = holder[0]  # the slider stays where the user put it
                self.say(f"back at {holder[0]:.2f} s: Resume or Step climbs on from here as a new branch")

        @self.push.on_click
        def _(e: viser.GuiEvent) -> None:
            direction, force = str(self.push_direction.value), float(self.push_force.value or 0.0)
            if self._guard(e.client, lambda: s.push(direction, force)):
                self.say(f"pushed {direction} with {force:g} N for 0.2 s")

        @self.strategy.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            name = str(self.strategy.value)
            if self._guard(e.client, lambda: s.select_strategy(name)):
                self._show_strategy()
                _set(self.file_name, s.strategy.name)
                self.say(f"climbing with {name}")

        @self.controller.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            name = str(self.controller.value)
            if self._guard(e.client, lambda: s.select_controller(name)):
                self.say(f"climbing with the {name} controller")

        @self.save.on_click
        def _(e: viser.GuiEvent) -> None:
            holder: list[Any] = []
            if self._guard(e.client, lambda: holder.append(s.save_strategy(str(self.file_name.value)))):
                path = holder[0]
                with self._lock:
                    self.strategy.options = tuple(s.catalogue.names())
                    _set(self.strategy, s.strategy.name)
                self.say(f"saved {path}")

        @self.record.on_click
        def _(e: viser.GuiEvent) -> None:
            holder: list[Any] = []
            if self._guard(e.client, lambda: holder.append(s.record().result(timeout=120.0))):
                self.say(f"recorded {holder[0]}")

        @self.camera.on_click
        def _(e: viser.GuiEvent) -> None:
            mode = unmarked(str(e.target.value))
            self._set_camera(mode)

        @self.reset_view.on_click
        def _(e: viser.GuiEvent) -> None:
            self._set_camera("reset")

        @self.forces.on_update
        def _(e: viser.GuiEvent) -> None:
            if self._forces_cb is not None:
                self._forces_cb(bool(self.forces.value))

    def _set_camera(self, mode: str) -> None:
        if self._camera is not None:
            self._camera(mode)
        if mode in ("follow", "free"):
            self._camera_mode = mode
        elif mode == "reset":
            self._camera_mode = "follow"
        self.camera.options = marked(CAMERA_MODES, self._camera_mode)
        self.say("view: " + ("the start view" if mode == "reset" else mode))

    def _check_push_force(self, value: float | None, client: viser.ClientHandle | None) -> str:
        if value is None or not 0 < value <= MAX_PUSH_N:
            raise WallclimbError(f"Push force (N) {value!r} must be > 0 and <= {MAX_PUSH_N:g} N")
        return f"Push force = {value:g} N"

    def _commands(self) -> None:
        """Keyboard shortcuts, as viser commands (listed in its command palette, Ctrl+K)."""
        gui = self.server.gui
        keys: tuple[tuple[str, Any, str, Callable[[viser.ClientHandle | None], None]], ...] = (
            ("Pause / resume", "space", "Space", self.toggle_pause),
            ("Reset the climb", "R", "R", self.do_reset),
            ("Step one tick", "1", "1", lambda c: self.do_step(STEP_SIZES_S[0], c)),
            ("Step 10 ms", "2", "2", lambda c: self.do_step(STEP_SIZES_S[1], c)),
            ("Step 100 ms", "3", "3", lambda c: self.do_step(STEP_SIZES_S[2], c)),
        )
        self._keys = []
        for label, key, shown, action in keys:
            handle = gui.add_command(label, description=f"key {shown}", hotkey=key)

            def run(event: Any, action: Callable[[viser.ClientHandle | None], None] = action) -> None:
                action(event.client)

            handle.on_trigger(run)
            self._keys.append(handle)

    # ------------------------------------------------------------------ strategy fields
    def _build_edits(self) -> None:
        """Build the strategy's fields once: timings, rule delays, poses (their values follow the strategy)."""
        with self._lock:
            gui = self.server.gui
            strategy = self.session.strategy
            with gui.add_folder("Timings", expand_by_default=False):
                for effector in EFFECTORS:
                    with gui.add_folder(effector, expand_by_default=effector == "right_hand"):
                        timing = strategy.timing(effector)
                        for key in TIMING_KEYS:
                            self._timing_fields[(effector, key)] = self._timing_field(
                                effector, key, getattr(timing, key)
                            )
            self._rules = gui.add_folder("Rules")
            self._build_rules()
            with gui.add_folder("Poses", expand_by_default=False):
                for group, kind in POSE_FOLDERS:
                    with gui.add_folder(f"{group}.{kind}", expand_by_default=False):
                        degrees = self.session.editor.pose_degrees(group, kind)
                        for dof in chain_keys("right_hand" if group == "hands" else "right_foot"):
                            self._pose_sliders[(group, kind, dof)] = self._pose_slider(group, kind, dof, degrees[dof])

    def _build_rules(self) -> None:
        gui = self.server.gui
        for item in self._rule_items:
            item.remove()
        self._rule_items = []
        self._delay_fields = []
        with self._rules:
            for i, rule in enumerate(self.session.strategy.rules):
                delay = self._delay_field(i, float(rule.delay))
                self._delay_fields.append(delay)
                self._rule_items.append(delay)
                self._rule_items.append(
                    gui.add_text(
                        f"rule {i + 1}", f"when {', '.join(rule.when)} -> {', '.join(rule.then)}", disabled=True
                    )
                )

    def _show_strategy(self) -> None:
        """Show the values of the session's (new) strategy in the fields, keeping the folders as they are."""
        with self._lock:
            strategy = self.session.strategy
            for effector in EFFECTORS:
                timing = strategy.timing(effector)
                for key in TIMING_KEYS:
                    self._timing_fields[(effector, key)].show(getattr(timing, key))
            if len(strategy.rules) == len(self._delay_fields):
                for i, rule in enumerate(strategy.rules):
                    self._delay_fields[i].show(float(rule.delay))
                    _set(self._rule_items[2 * i + 1], f"when {', '.join(rule.when)} -> {', '.join(rule.then)}")
            else:
                self._build_rules()
            for group, kind in POSE_FOLDERS:
                degrees = self.session.editor.pose_degrees(group, kind)
                for (g, k, dof), slider in self._pose_sliders.items():
                    if (g, k) == (group, kind):
                        lo, hi = dof_range_deg(group, dof)
                        _set(slider, min(max(degrees[dof], lo), hi))

    def _timing_field(self, effector: str, key: str, value: float | None) -> CommitField:
        s = self.session

        def apply(parsed: float | None, client: viser.ClientHandle | None) -> str:
            s.set_timing(effector, key, parsed).result(timeout=30.0)
            return f"{effector} {key} = {'none' if parsed is None else f'{parsed:g}'} (from its next state change)"

        unit = "rad" if key == "reach_tolerance" else "s"
        hint = (
            "s after holding began; 'none': only a rule" if key == "move_after" else f"{unit}; see docs/strategies.md"
        )
        return CommitField(self.server.gui, key, value, apply, self.say, hint=hint, allow_none=key == "move_after")

    def _delay_field(self, index: int, value: float) -> CommitField:
        s = self.session

        def apply(parsed: float | None, client: viser.ClientHandle | None) -> str:
            if parsed is None:
                raise WallclimbError(f"rule {index + 1} delay: a number of seconds is required")
            s.set_rule_delay(index, parsed).result(timeout=30.0)
            return f"rule {index + 1} delay = {parsed:g} s (from its next firing)"

        return CommitField(
            self.server.gui, f"rule {index + 1} delay", value, apply, self.say, hint="s after the last event"
        )

    def _pose_slider(self, group: str, kind: str, dof: str, degrees: float) -> Any:
        s = self.session
        lo, hi = dof_range_deg(group, dof)
        handle = self.server.gui.add_slider(dof, min=lo, max=hi, step=1.0, initial_value=min(max(degrees, lo), hi))

        @handle.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            value = float(handle.value)
            if self._guard(e.client, lambda: s.set_pose_angle(group, kind, dof, value)):
                self.say(f"{group}.{kind}.{dof} = {value:g} deg (from the next {kind})")

        return handle

    # ------------------------------------------------------------------ readouts
    def show(self, snap: LiveSnapshot) -> None:
        """Refresh the readouts from ``snap``."""
        _set(self.time, f"{snap.time_s:.2f} s")
        _set(self.rtf, f"{snap.real_time_factor:.2f} (target {snap.speed:g}, physics busy {snap.busy_fraction:.0%})")
        _set(self.height, f"{snap.height_gain_m:.2f} m")
        _set(self.rate, f"{100 * snap.climb_rate_mps:.1f} cm/s")
        ended = self.session.ended
        status = snap.status + (", pushing" if snap.pushing else "") + (", dragging" if snap.drag else "")
        if self.session.error:
            status += f": {self.session.error}"
        if ended is not None:
            status += f" at {snap.time_s:.1f} s: " + ("climbing again (Loop)" if snap.loop else "press Reset")
        _set(self.status, status)
        if ended != self._ended_seen:
            self._ended_seen = ended
            for button in (self.push, self.step, self.resume):
                button.disabled = ended is not None
            if ended is not None:
                self.notify(
                    f"The climb {ended}",
                    f"at {snap.time_s:.1f} s, {snap.height_gain_m:.2f} m gained. "
                    + ("Loop starts it again." if snap.loop else "Reset climbs again (or turn on Loop)."),
                    "green" if ended == "topped out" else "orange",
                )
        lo, hi = snap.rewind_range_s
        top = max(hi, lo + CHECKPOINT_S)
        if abs(float(self.time_slider.min) - lo) > 1e-9:
            self.time_slider.min = lo
        if abs(float(self.time_slider.max) - top) > 1e-9:
            self.time_slider.max = top
        if snap.time_s != self._slider_time_s:  # the climb moved on (running, a step, a reset)
            self._slider_time_s = snap.time_s
            _set(self.time_slider, min(round(snap.time_s / CHECKPOINT_S) * CHECKPOINT_S, top))
        cells = []
        for effector, code in zip(EFFECTORS, snap.states, strict=True):
            r, g, b = rgb255(state_rgb(code))
            cells.append(
                f'<span style="display:inline-block;margin:2px 6px 2px 0;padding:1px 6px;border-radius:4px;'
                f'background:rgb({r},{g},{b});color:#111">{EFFECTOR_SHORT[effector]} {state_label(code)}</span>'
            )
        self.limbs.content = "".join(cells)

    def show_history(self) -> None:
        """Refresh the plots (the last 30 s): COM height, climb rate, grip forces, real-time factor."""
        table = self.session.history_table()
        if len(table) < 3:
            return
        t, z = table[:, 0], table[:, 1]
        step = max(1, len(t) // _PLOT_POINTS)
        pick = slice(None, None, step)
        self.plot.data = (t[pick], z[pick])
        lag = max(1, int(np.searchsorted(t, t[0] + 1.0)))  # rows in one second
        rate = np.full(len(t), np.nan)
        if len(t) > lag:
            rate[lag:] = 100.0 * (z[lag:] - z[:-lag]) / np.maximum(t[lag:] - t[:-lag], 1e-9)
        self.rate_plot.data = (t[pick], np.nan_to_num(rate[pick]))
        grips = table[:, 2 : 2 + len(EFFECTORS)]
        self.grip_plot.data = (t[pick], *(grips[pick, k] for k in range(grips.shape[1])))
        self.rtf_plot.data = (t[pick], np.nan_to_num(table[pick, -1]))


def _series(*series: Any) -> Any:
    """uPlot series (viser types them as ``Series`` TypedDicts)."""
    return tuple(series)


def _set(handle: Any, value: object) -> None:
    """Assign a GUI value (viser's generic ``value`` property is read-only to type checkers)."""
    handle.value = value
