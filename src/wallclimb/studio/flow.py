"""A tab that cannot keep up gets the newest pose of the scene, not a queue of old frames.

viser sends every message to each tab as fast as its connection takes them. A tab whose page is
busy (loading, a slow machine) does not slow that connection down: the browser keeps receiving and
queues the messages for the page, which then works through seconds of old frames before it shows
the present. :class:`SceneGate` sheds those frames, per tab, and only those:

- after each scene frame the render thread queues a frame marker (:meth:`SceneGate.mark`), a
  small script with the frame's number and the wall time it was drawn at;
- the tab's script (:data:`ACK_JS`) answers each marker as the page applies it (after the frame's
  messages, just before it draws them) with the hotkey of a viser command (:data:`ACK_KEYS`), which
  the page sends at once, on its own;
- while more than :data:`MAX_FRAMES_IN_FLIGHT` frames sent to a tab are unanswered, the tab's scene
  *updates* (node poses, instance poses and colours, visibility, the frame markers) are held back
  for it, each replaced by the next update of the same property of the same node (viser's own
  redundancy key): only the newest of each is kept. When the tab answers, or after at most
  :data:`HOLD_MAX_S`, what is held goes out in one window, in the order of its newest updates.
  A tab whose page is blocked then applies at most :data:`MAX_FRAMES_IN_FLIGHT` old frames and
  four for each second it was blocked, not every frame drawn meanwhile (32 a second).

Everything else goes to the tab unchanged and at once, in its order: the panel (widget values,
``Message``, the plots, notifications), scripts, and the scene's nodes being added or removed (a
node added or removed drops the updates held for it, as viser's buffer does, so nothing held can
land on a node that is gone or replaced).

The gate wraps the window generator of viser's broadcast buffer (the messages for every tab; a
tab's own messages, its camera for one, have their own buffer and are never held).
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import json
import time
from collections import deque
from collections.abc import AsyncGenerator, Sequence
from dataclasses import dataclass, field
from typing import Any

import viser
from viser import _messages
from viser.infra import Message

MAX_FRAMES_IN_FLIGHT = 8
"""Frames sent to a tab and not yet drawn by it before its scene updates are held: a quarter of a
second at 32 frames a second, so that a page drawing 4 times a second or more is never held (it
applies everything it has received before each drawing, so a page that draws at all shows the
newest frame it got)."""
HOLD_MAX_S = 0.25
"""Longest a tab's scene updates are held: a tab that does not answer (its thread blocked, its
script not yet run) still gets the newest pose 4 times a second, so that a page that draws less
often than that shows a climber at most about this much older than with every frame sent."""
ACK_KEYS: tuple[tuple[_messages.HotkeyKey, str], ...] = (
    ("insert", "Insert"),
    ("home", "Home"),
    ("end", "End"),
    ("pageup", "PageUp"),
    ("pagedown", "PageDown"),
)
"""The answer to frame ``n`` is the hotkey ``ACK_KEYS[n % 5]`` (viser's name, the browser's key) of a
command of its own: the answer says which of the frames in flight the page drew, so that an answer
lost (a page whose hotkeys are not registered yet) is made up for by the next one. Keys with no
modifier, which a user rarely presses with nothing focused (a press only answers a frame early); a
modifier would change the modifier of a mouse drag under way."""
_POLL_S = 0.01
"""How often a tab whose updates are held is checked for its answer's timeout."""

ACK_JS = (
    r"""
(() => {
  const wc = (window.__wallclimb = window.__wallclimb || {});
  if (wc.frame) return;
  // The answer is a command's hotkey: the page sends a command trigger at once, on its own, where
  // the panel's values share a sender that keeps only the latest of each 50 ms. Dispatched on the
  // document's root, never on the focused field, with no modifier; an untrusted key event has no
  // default action (it scrolls nothing).
  const keys = KEYS;
  wc.frame = (n, drawnMs) => {  // run as the page applies a frame's messages, just before it draws them
    if (wc.onFrame) wc.onFrame(n, drawnMs);
    const key = keys[n % keys.length];
    for (const kind of ["keydown", "keyup"]) {
      document.documentElement.dispatchEvent(new KeyboardEvent(kind, { key, code: key, bubbles: true }));
    }
  };
})();
"""
).replace("KEYS", json.dumps([browser for _, browser in ACK_KEYS]))
"""The tab's script that answers each frame marker as the page applies it."""


class _FrameMarker(_messages.RunJavascriptMessage):
    """A frame's marker: a RunJavascriptMessage on the wire, of which viser's buffer keeps only the newest."""

    frame: int = 0
    """The frame's number, set after construction (not a dataclass field: not on the wire)."""

    def redundancy_key(self) -> str:
        return "wallclimb-frame-marker"

    def as_serializable_dict(self, binary_buffers: list[memoryview] | None = None) -> dict[str, Any]:
        out = super().as_serializable_dict(binary_buffers)
        out["type"] = "RunJavascriptMessage"  # the tab knows that message; this class is the server's own
        return out


def is_scene_update(message: Message) -> bool:
    """An update of a scene node's properties (or a frame marker): the messages the gate may shed."""
    return isinstance(message, _FrameMarker) or (
        message.entity_type == "scene" and message.lifecycle_phase in ("update_simple", "update_dict")
    )


@dataclass
class TabFlow:
    """What the gate knows of one tab."""

    in_flight: deque[int] = field(default_factory=deque)
    """The numbers of the frames sent to the tab that it has not answered, oldest first."""
    sent_at_s: float = 0.0
    """``time.perf_counter()`` when the last frame went to it."""
    held: dict[str, Message] = field(default_factory=dict)
    """The scene updates held back for it: the newest of each redundancy key, oldest first."""
    frames_sent: int = 0
    answers: int = 0
    shed: int = 0
    """Updates held back and then replaced by a newer one of the same property (never sent)."""
    wake: asyncio.Event = field(default_factory=asyncio.Event)


class SceneGate:
    """Holds back each slow tab's scene updates, keeping only the newest (see the module docstring)."""

    def __init__(
        self,
        server: viser.ViserServer,
        max_frames_in_flight: int | None = MAX_FRAMES_IN_FLIGHT,
        hold_max_s: float = HOLD_MAX_S,
    ) -> None:
        """``max_frames_in_flight=None`` sends every frame to every tab (the markers still go, so that
        a page's frames can be measured either way)."""
        self.server = server
        self.max_frames_in_flight = max_frames_in_flight
        self.hold_max_s = hold_max_s
        self.tabs: dict[int, TabFlow] = {}
        """Per tab (viser's client id): its flow; read from any thread, written on viser's event loop."""
        self._frame = 0
        server.scene._websock_interface.queue_message(_messages.RunJavascriptMessage(source=ACK_JS))
        for residue, (hotkey, _) in enumerate(ACK_KEYS):
            ack = server.gui.add_command(
                f"frame drawn ({residue})", description="sent by each tab as it draws a frame", hotkey=hotkey
            )
            ack.on_trigger(functools.partial(self._answered, residue))
        buffer = server._websock_server._broadcast_buffer
        original = buffer.window_generator

        def gated(client_id: int, backlog_done_message: Message | None = None) -> AsyncGenerator[Sequence[Message]]:
            return self._windows(client_id, original(client_id, backlog_done_message=backlog_done_message))

        buffer.window_generator = gated  # type: ignore[method-assign]

    # ------------------------------------------------------------------ render thread
    def mark(self) -> None:
        """Queue the marker of the frame just drawn (after the frame's messages)."""
        self._frame += 1
        drawn_ms = 1000.0 * time.time()
        call = f"window.__wallclimb.frame({self._frame}, {drawn_ms:.1f})"
        marker = _FrameMarker(source=f"window.__wallclimb && window.__wallclimb.frame && {call};")
        marker.frame = self._frame
        self.server.scene._websock_interface.queue_message(marker)

    # ------------------------------------------------------------------ event loop
    async def _answered(self, residue: int, event: viser.CommandEvent) -> None:
        """The tab drew a frame whose number is ``residue`` modulo ``len(ACK_KEYS)``: the oldest such
        frame in flight, and every one before it, are drawn (or their answers were lost)."""
        tab = None if event.client_id is None else self.tabs.get(event.client_id)
        if tab is None:
            return
        tab.answers += 1
        if any(n % len(ACK_KEYS) == residue for n in tab.in_flight):
            while tab.in_flight.popleft() % len(ACK_KEYS) != residue:
                pass
        tab.wake.set()

    def _holding(self, tab: TabFlow) -> bool:
        limit = self.max_frames_in_flight
        if limit is None or len(tab.in_flight) <= limit:
            return False
        if time.perf_counter() - tab.sent_at_s >= self.hold_max_s:  # no answer in time: one frame more
            while len(tab.in_flight) > limit:
                tab.in_flight.popleft()
            return False
        return True

    def _sort(self, tab: TabFlow, window: Sequence[Message]) -> list[Message]:
        """The messages of ``window`` to send now; the scene updates to hold go into ``tab.held``."""
        holding = self._holding(tab)
        out: list[Message] = []
        if not holding and tab.held:  # the gate opens: what is held goes first, then the new
            out.extend(tab.held.values())
            tab.held.clear()
        for message in window:
            if holding and is_scene_update(message):
                key = message.redundancy_key()
                if tab.held.pop(key, None) is not None:
                    tab.shed += 1
                tab.held[key] = message
                continue
            if tab.held and message.entity_type == "scene" and message.lifecycle_phase in ("create", "remove"):
                # A node added (or replaced) or removed: what is held for its old self is void.
                entity = ("scene", getattr(message, str(message.entity_id_field)))
                for key in [k for k, m in tab.held.items() if m.entity_state_key() == entity]:
                    del tab.held[key]
            out.append(message)
        return out

    def _sent(self, tab: TabFlow, window: Sequence[Message]) -> None:
        for message in window:
            if isinstance(message, _FrameMarker):
                tab.in_flight.append(message.frame)
                tab.frames_sent += 1
                tab.sent_at_s = time.perf_counter()

    async def _windows(
        self, client_id: int, inner: AsyncGenerator[Sequence[Message]]
    ) -> AsyncGenerator[Sequence[Message]]:
        tab = self.tabs[client_id] = TabFlow()
        next_window: asyncio.Future[Sequence[Message]] | None = None
        try:
            while True:
                if next_window is None:
                    next_window = asyncio.ensure_future(inner.__anext__())
                if tab.held:
                    tab.wake.clear()
                    wake: asyncio.Future[Any] = asyncio.ensure_future(tab.wake.wait())
                    waits: set[asyncio.Future[Any]] = {next_window, wake}
                    try:
                        await asyncio.wait(waits, timeout=_POLL_S, return_when=asyncio.FIRST_COMPLETED)
                    finally:
                        wake.cancel()
                    if not self._holding(tab):  # answered, or too long without: the newest of each update
                        release = list(tab.held.values())
                        tab.held.clear()
                        self._sent(tab, release)
                        yield release
                else:
                    await asyncio.wait({next_window})
                if not next_window.done():
                    continue
                try:
                    window = next_window.result()
                except StopAsyncIteration:
                    return
                next_window = None
                out = self._sort(tab, window)
                if out:
                    self._sent(tab, out)
                    yield out
        finally:
            if next_window is not None and not next_window.done():
                next_window.cancel()
                with contextlib.suppress(asyncio.CancelledError, StopAsyncIteration):
                    await next_window
            self.tabs.pop(client_id, None)
            await inner.aclose()
