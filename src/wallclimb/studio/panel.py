"""The studio's control panel (viser GUI): every control turns into one call on the live session.

Labels are stable so that a person and a test find them: ``Strategy``, ``Pause``, ``Resume``,
``Step``, ``Reset``, ``Slow motion``, ``Push``, ``Push direction``, ``Push force (N)``, ``File name``,
``Save strategy``, ``Record``; per effector every timing key (``give_up``, ``move_after``,
``move_limit``, ``reach_tolerance``, ``move_ramp``, ``swing_ramp``, ``release_ramp``,
``moving_arm_spring``, ``hang_arm_spring``, ``hang_trunk_spring``, ``hang_m``, ``hang_effort_weight``:
:data:`~wallclimb.climbing.strategy.TIMING_KEYS`); per rule ``rule N delay`` and ``rule N``; per pose
DOF a slider named after the DOF in the folders ``hands.swing``, ``hands.hold``, ``feet.swing``, ``feet.hold``.

A refused value (out of range, a bad file name) never reaches the climb: the field goes back to the
value in force and the reason shows in the ``Message`` line and as a notification.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

import numpy as np
import viser

from wallclimb.climbing.poses import POSE_KINDS, chain_keys
from wallclimb.climbing.strategy import TIMING_KEYS
from wallclimb.errors import WallclimbError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.outputs.palette import EFFECTOR_SHORT, rgb255, state_label, state_rgb
from wallclimb.simulation.live import SPEEDS, LiveSession
from wallclimb.simulation.live_edits import dof_range_deg
from wallclimb.simulation.live_snapshot import LiveSnapshot
from wallclimb.simulation.push import PUSH_DIRECTIONS

POSE_FOLDERS: tuple[tuple[str, str], ...] = tuple((g, k) for g in ("hands", "feet") for k in POSE_KINDS)
"""The pose tables the panel edits: ``hands`` / ``feet`` x ``swing`` / ``hold``."""
DEFAULT_PUSH_N = 300.0


def speed_label(factor: float) -> str:
    """``x1``, ``x0.5``, ... as on the slow-motion buttons."""
    return f"x{factor:g}"


class StudioPanel:
    """Builds the GUI on a viser server and forwards its events to a :class:`LiveSession`."""

    def __init__(self, server: viser.ViserServer, session: LiveSession) -> None:
        self.server = server
        self.session = session
        self._lock = threading.RLock()
        gui = server.gui
        gui.configure_theme(control_width="large")
        with gui.add_folder("Climb"):
            self.strategy = gui.add_dropdown(
                "Strategy", tuple(session.catalogue.names()), initial_value=session.strategy.name
            )
            if session.strategy.name not in session.catalogue.names():
                self.strategy.options = (*session.catalogue.names(), session.strategy.name)
                _set(self.strategy, session.strategy.name)
            self.pause = gui.add_button("Pause")
            self.resume = gui.add_button("Resume")
            self.step = gui.add_button("Step", hint="one control tick, while paused")
            self.reset = gui.add_button("Reset", hint="climb again from the start pose with the strategy as edited")
            self.speed = gui.add_button_group("Slow motion", [speed_label(s) for s in SPEEDS])
            self.push_direction = gui.add_dropdown("Push direction", tuple(PUSH_DIRECTIONS), initial_value="back")
            self.push_force = gui.add_number("Push force (N)", DEFAULT_PUSH_N, step=10.0)
            self.push = gui.add_button("Push", hint="push the torso for 0.2 s (an external perturbation)")
            self.file_name = gui.add_text("File name", session.strategy.name)
            self.save = gui.add_button("Save strategy")
            self.record = gui.add_button("Record", hint=f"write the run since the last reset under {session.out_dir}")
            self.message = gui.add_text("Message", "", disabled=True)
        with gui.add_folder("Readouts"):
            self.time = gui.add_text("Simulated time", "", disabled=True)
            self.rtf = gui.add_text("Real-time factor", "", disabled=True)
            self.height = gui.add_text("Height gained", "", disabled=True)
            self.rate = gui.add_text("Climb rate", "", disabled=True)
            self.status = gui.add_text("Status", "", disabled=True)
            self.limbs = gui.add_html("")
            self.plot = gui.add_uplot(
                data=(np.zeros(2), np.zeros(2)),
                series=({"label": "t (s)"}, {"label": "COM height (m)", "stroke": "#2e7d32", "width": 2}),
                title="COM height, last 30 s",
                aspect=1.6,
            )
        self._edits: list[Any] = []
        self._build_edits()
        self._wire()

    # ------------------------------------------------------------------ feedback
    def say(self, text: str, error: bool = False, client: viser.ClientHandle | None = None) -> None:
        """Show ``text`` in the ``Message`` line (and as a notification for errors)."""
        _set(self.message, text)
        if error:
            target = client if client is not None else self.server
            target.add_notification("Refused", text, auto_close_seconds=6.0, color="red")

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

    # ------------------------------------------------------------------ wiring
    def _wire(self) -> None:
        s = self.session

        for button, call, done in (
            (self.pause, s.pause, "paused"),
            (self.resume, s.resume, "running"),
            (self.step, s.step, ""),
            (self.reset, s.reset, "climbing again from the start"),
        ):
            self._button(button, call, done)

        @self.speed.on_click
        def _(e: viser.GuiEvent) -> None:
            factor = {speed_label(f): f for f in SPEEDS}[str(e.target.value)]
            if self._guard(e.client, lambda: s.set_speed(factor)):
                self.say(f"slow motion {speed_label(factor)}")

        @self.push.on_click
        def _(e: viser.GuiEvent) -> None:
            direction, force = str(self.push_direction.value), float(self.push_force.value)
            if self._guard(e.client, lambda: s.push(direction, force)):
                self.say(f"pushed {direction} with {force:g} N for 0.2 s")

        @self.strategy.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            name = str(self.strategy.value)
            if self._guard(e.client, lambda: s.select_strategy(name)):
                self._build_edits()
                _set(self.file_name, s.strategy.name)
                self.say(f"climbing with {name}")

        @self.save.on_click
        def _(e: viser.GuiEvent) -> None:
            holder: list[Any] = []
            if self._guard(e.client, lambda: holder.append(s.save_strategy(str(self.file_name.value)))):
                path = holder[0]
                with self._lock:
                    self.strategy.options = tuple(s.catalogue.names())
                self.say(f"saved {path}")

        @self.record.on_click
        def _(e: viser.GuiEvent) -> None:
            holder: list[Any] = []
            if self._guard(e.client, lambda: holder.append(s.record().result(timeout=120.0))):
                self.say(f"recorded {holder[0]}")

    def _button(self, button: Any, call: Callable[[], object], done: str) -> None:
        @button.on_click
        def _(e: viser.GuiEvent) -> None:
            if self._guard(e.client, call) and done:
                self.say(done)

    def _build_edits(self) -> None:
        """(Re)build the strategy's fields: timings, rule delays, poses."""
        with self._lock:
            for handle in self._edits:
                handle.remove()
            self._edits = []
            gui = self.server.gui
            strategy = self.session.strategy
            timings = gui.add_folder("Timings", expand_by_default=False)
            self._edits.append(timings)
            with timings:
                for effector in EFFECTORS:
                    with gui.add_folder(effector, expand_by_default=effector == "right_hand"):
                        timing = strategy.timing(effector)
                        for key in TIMING_KEYS:
                            self._timing_field(effector, key, getattr(timing, key))
            rules = gui.add_folder("Rules")
            self._edits.append(rules)
            with rules:
                for i, rule in enumerate(strategy.rules):
                    self._delay_field(i, float(rule.delay))
                    gui.add_text(
                        f"rule {i + 1}", f"when {', '.join(rule.when)} -> {', '.join(rule.then)}", disabled=True
                    )
            poses = gui.add_folder("Poses", expand_by_default=False)
            self._edits.append(poses)
            with poses:
                for group, kind in POSE_FOLDERS:
                    with gui.add_folder(f"{group}.{kind}", expand_by_default=False):
                        degrees = self.session.editor.pose_degrees(group, kind)
                        for dof in chain_keys("right_hand" if group == "hands" else "right_foot"):
                            self._pose_slider(group, kind, dof, degrees[dof])

    def _timing_field(self, effector: str, key: str, value: float | None) -> None:
        gui = self.server.gui
        s = self.session
        if key == "move_after":
            handle: Any = gui.add_text(
                key, "none" if value is None else f"{value:g}", hint="s after holding began; 'none': only a rule"
            )
        else:
            unit = "rad" if key == "reach_tolerance" else "s"
            handle = gui.add_number(key, float(value or 0.0), step=0.01, hint=f"{unit}; see docs/strategies.md")
        state = {"value": handle.value}

        @handle.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            raw = handle.value
            try:
                parsed: float | None = _parse_seconds(raw) if key == "move_after" else float(raw)
            except ValueError:
                self.say(f"limb.{effector}.{key}: {raw!r} is not a number of seconds or 'none'", True, e.client)
                _set(handle, state["value"])
                return
            if self._guard(e.client, lambda: s.set_timing(effector, key, parsed)):
                state["value"] = raw
                self.say(f"{effector} {key} = {raw} (from its next state change)")
            else:
                _set(handle, state["value"])

    def _delay_field(self, index: int, value: float) -> None:
        s = self.session
        handle = self.server.gui.add_number(f"rule {index + 1} delay", value, step=0.05, hint="s after the last event")
        state = {"value": value}

        @handle.on_update
        def _(e: viser.GuiEvent) -> None:
            if e.client is None:
                return
            new = float(handle.value)
            if self._guard(e.client, lambda: s.set_rule_delay(index, new)):
                state["value"] = new
                self.say(f"rule {index + 1} delay = {new:g} s (from its next firing)")
            else:
                _set(handle, state["value"])

    def _pose_slider(self, group: str, kind: str, dof: str, degrees: float) -> None:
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

    # ------------------------------------------------------------------ readouts
    def show(self, snap: LiveSnapshot) -> None:
        """Refresh the readouts from ``snap``."""
        _set(self.time, f"{snap.time_s:.2f} s")
        _set(self.rtf, f"{snap.real_time_factor:.2f} (target {snap.speed:g}, physics busy {snap.busy_fraction:.0%})")
        _set(self.height, f"{snap.height_gain_m:.2f} m")
        _set(self.rate, f"{100 * snap.climb_rate_mps:.1f} cm/s")
        status = snap.status + (", pushing" if snap.pushing else "")
        if self.session.error:
            status += f": {self.session.error}"
        _set(self.status, status)
        cells = []
        for effector, code in zip(EFFECTORS, snap.states, strict=True):
            r, g, b = rgb255(state_rgb(code))
            cells.append(
                f'<span style="display:inline-block;margin:2px 6px 2px 0;padding:1px 6px;border-radius:4px;'
                f'background:rgb({r},{g},{b});color:#111">{EFFECTOR_SHORT[effector]} {state_label(code)}</span>'
            )
        self.limbs.content = "".join(cells)

    def show_history(self) -> None:
        """Refresh the COM-height plot (the last 30 s)."""
        t, z = self.session.history()
        if len(t) >= 2:
            step = max(1, len(t) // 600)
            self.plot.data = (t[::step], z[::step])


def _set(handle: Any, value: object) -> None:
    """Assign a GUI value (viser's generic ``value`` property is read-only to type checkers)."""
    handle.value = value


def _parse_seconds(text: object) -> float | None:
    raw = str(text).strip().lower()
    if raw in ("", "none"):
        return None
    value = float(raw)
    if not math.isfinite(value):
        raise ValueError(raw)
    return value
