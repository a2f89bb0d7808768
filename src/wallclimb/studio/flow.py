"""Frames to a tab that cannot keep up are shed, not queued: each tab is at most a few frames behind.

viser sends every message of the scene to each tab as fast as its connection takes them. A tab
whose page is busy (loading, a slow machine, a throttled background tab) does not slow that
connection down: the browser keeps receiving and queues the messages for the page, which then
works through seconds of old frames. viser's own message buffer already keeps only the newest
value of each property of each scene node (its *redundancy keys*) among the messages it has not
sent yet, so a tab gets the newest state as soon as the studio simply *holds back* what it sends
to that tab.

:class:`FrameGate` does that, per tab:

- after each scene frame the render thread queues a frame marker (:meth:`FrameGate.mark`): a small
  script with the frame's number, one message whatever the backlog (a newer marker replaces an
  unsent older one);
- the tab's script (:data:`ACK_JS`) answers each marker as the page applies it (after everything
  before it, just before drawing) with the hotkey of a per-tab viser command (``wallclimb frame
  ack``), which the page sends at once on its own; the panel's messages would not do: the page
  sends them through one sender that keeps only the latest of each 50 ms, so an answer could
  replace a keystroke or a click;
- the stream of each tab is paused while more than :data:`MAX_FRAMES_IN_FLIGHT` frames are sent and
  not answered, and at most :data:`ACK_TIMEOUT_S` (a tab that never answers still gets a frame a
  second). Meanwhile the newest state of every node piles up in viser's buffer in place of the old,
  and the next window sends it: the tab shows the present, never the past.
"""

from __future__ import annotations

import asyncio
import threading
import time
from collections.abc import AsyncGenerator, Sequence
from typing import Any

import viser
from viser import _messages
from viser.infra import Message

MAX_FRAMES_IN_FLIGHT = 3
"""Frames sent to a tab and not yet drawn by it before its stream waits: at 32 frames a second a
healthy tab answers within about two (an animation frame, then viser's 50 ms throttle of inputs)."""
ACK_TIMEOUT_S = 1.0
"""Longest wait for a tab's answer: a tab that never answers (its script not yet run, a hidden tab
that draws no animation frames) still gets the newest state once a second."""
ACK_LABEL = "wallclimb frame ack"
"""The per-tab command the page triggers (its hotkey Insert, dispatched by the page's script) to answer a
frame; a user's Insert only answers one frame early."""
_POLL_S = 0.004

ACK_JS = r"""
(() => {
  const wc = window.__wallclimb;
  if (!wc || wc.frame) return;  // CLIENT_JS (studio/fields.py) runs first; this runs once
  // The answer is the per-tab command's hotkey: the page sends a command at once, on its own (the
  // panel's messages share one sender that keeps only the latest of each 50 ms, and would lose some).
  // Insert, with no modifier: a modifier would end a drag under way (viser splits drags by modifier).
  const keys = { key: "Insert", code: "Insert", bubbles: true };
  wc.frame = () => {  // run as the page applies the frame's messages, just before it draws them
    for (const kind of ["keydown", "keyup"]) document.documentElement.dispatchEvent(new KeyboardEvent(kind, keys));
  };
})();
"""


class _FrameMarker(_messages.RunJavascriptMessage):
    """A frame's marker: a RunJavascriptMessage on the wire, of which the buffer keeps only the newest."""

    def redundancy_key(self) -> str:
        return "wallclimb-frame-marker"

    def as_serializable_dict(self, binary_buffers: list[memoryview] | None = None) -> dict[str, Any]:
        out = super().as_serializable_dict(binary_buffers)
        out["type"] = "RunJavascriptMessage"  # the tab knows that message; this class is the server's own
        return out


class FrameGate:
    """Holds back each tab's stream while it has not drawn the frames sent to it (see the module docstring)."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self._lock = threading.Lock()
        self._frame = 0
        self._in_flight: dict[int, int] = {}
        """Per tab: frame markers sent to it and not yet answered."""
        self._sent_at: dict[int, float] = {}
        """Per tab: when the last frame marker went to it."""
        self.held_s: dict[int, float] = {}
        """Per tab: wall time its stream has waited for it so far (a measure of shed frames)."""
        self._acks: dict[int, Any] = {}
        server.scene._websock_interface.queue_message(_messages.RunJavascriptMessage(source=ACK_JS))
        buffer = server._websock_server._broadcast_buffer
        original = buffer.window_generator

        def gated(client_id: int, backlog_done_message: Message | None = None) -> AsyncGenerator[Sequence[Message]]:
            return self._windows(client_id, original(client_id, backlog_done_message=backlog_done_message))

        buffer.window_generator = gated  # type: ignore[method-assign]
        server.on_client_connect(self._connected)
        server.on_client_disconnect(self._disconnected)

    # ------------------------------------------------------------------ render thread
    def mark(self) -> None:
        """Queue the marker of a new frame (after the frame's messages)."""
        with self._lock:
            self._frame += 1
            n = self._frame
        self.server.scene._websock_interface.queue_message(
            _FrameMarker(source=f"window.__wallclimb && window.__wallclimb.frame && window.__wallclimb.frame({n});")
        )

    # ------------------------------------------------------------------ tabs
    def _connected(self, client: viser.ClientHandle) -> None:
        cid = client.client_id
        with self._lock:
            self._in_flight[cid] = 0
            self.held_s.setdefault(cid, 0.0)
        ack = client.gui.add_command(
            ACK_LABEL,
            description="sent by the page itself as it draws a frame",
            hotkey="J",
            modifier="cmd/ctrl+alt+shift",
        )

        @ack.on_trigger
        def _(_: Any) -> None:
            with self._lock:
                self._in_flight[cid] = max(0, self._in_flight.get(cid, 0) - 1)

        self._acks[cid] = ack

    def _disconnected(self, client: viser.ClientHandle) -> None:
        cid = client.client_id
        with self._lock:
            self._in_flight.pop(cid, None)
            self._sent_at.pop(cid, None)
        self._acks.pop(cid, None)

    def frames_behind(self, client_id: int) -> int:
        """Frames sent to the tab that it has not drawn yet."""
        with self._lock:
            return self._in_flight.get(client_id, 0)

    async def _windows(
        self, client_id: int, inner: AsyncGenerator[Sequence[Message]]
    ) -> AsyncGenerator[Sequence[Message]]:
        try:
            while True:
                waited = 0.0
                while True:
                    with self._lock:
                        behind = self._in_flight.get(client_id, 0)
                        late = time.perf_counter() - self._sent_at.get(client_id, 0.0) >= ACK_TIMEOUT_S
                        if late:  # no answer in time: one more window (and forget an answer lost at connect)
                            self._in_flight[client_id] = min(behind, MAX_FRAMES_IN_FLIGHT)
                    if behind <= MAX_FRAMES_IN_FLIGHT or late:
                        break
                    await asyncio.sleep(_POLL_S)
                    waited += _POLL_S
                if waited:
                    with self._lock:
                        self.held_s[client_id] = self.held_s.get(client_id, 0.0) + waited
                try:
                    window = await inner.__anext__()
                except StopAsyncIteration:
                    return
                if any(isinstance(m, _FrameMarker) for m in window):
                    with self._lock:
                        self._in_flight[client_id] = self._in_flight.get(client_id, 0) + 1
                        self._sent_at[client_id] = time.perf_counter()
                yield window
        finally:
            await inner.aclose()
