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
- the tab's script (:data:`ACK_JS`) answers a marker as the page applies it (after everything
  before it, just before drawing), by writing the number into a hidden per-tab field (``wallclimb
  frame ack``), which viser sends back; the page sends the panel's messages through one sender that
  keeps only the latest of each 50 ms, so an answer waits 150 ms after any input of the user's (a
  keystroke, a click), which it could otherwise replace;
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
_POLL_S = 0.004

ACK_JS = r"""
(() => {
  const wc = window.__wallclimb;
  if (!wc || wc.frame) return;  // CLIENT_JS (studio/fields.py) runs first; this runs once
  const setter = Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, "value").set;
  const one = (path, node) =>
    document.evaluate(path, node, null, XPathResult.FIRST_ORDERED_NODE_TYPE, null).singleNodeValue;
  const find = () => {
    const label = one('//*[text()="LABEL"]', document);
    const input = label && one("following::input[1]", label);
    if (!input) return null;
    let row = label;  // the field's row (label and input) is hidden: it is plumbing, not a control
    while (row.parentElement && !row.contains(input)) row = row.parentElement;
    row.style.display = "none";
    return input;
  };
  // The panel's messages share one sender that keeps only the latest message of each 50 ms: an
  // answer must never follow a user's input within that time, or the input could be lost. So after
  // any input on the page (outside the 3-D view) answers wait QUIET_MS, and then only the newest goes.
  wc.quietUntil = 0;
  const quiet = (e) => {
    const t = e.target;
    if (t === wc.ack || (t && t.tagName === "CANVAS")) return;
    if (e.type === "pointermove" && !e.buttons) return;
    wc.quietUntil = performance.now() + QUIET_MS;
  };
  for (const kind of ["keydown", "keyup", "input", "change", "submit", "click", "pointerdown", "pointerup",
    "pointermove", "focusout"]) document.addEventListener(kind, quiet, true);
  const answer = () => {
    wc.timer = null;
    const wait = wc.quietUntil - performance.now();
    if (wait > 0) { wc.timer = setTimeout(answer, wait); return; }
    if (!wc.ack || !wc.ack.isConnected) wc.ack = find();
    if (!wc.ack) return;
    setter.call(wc.ack, String(wc.latest));
    wc.ack.dispatchEvent(new Event("input", { bubbles: true }));
  };
  wc.frame = (n) => {  // run as the page applies the frame's messages, just before it draws them
    wc.latest = n;
    if (!wc.timer) answer();
  };
})();
""".replace("LABEL", ACK_LABEL).replace("QUIET_MS", "150")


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
        self._sent: dict[int, tuple[int, float]] = {}
        """Per tab: the newest frame sent to it, and when."""
        self._drawn: dict[int, int] = {}
        """Per tab: the newest frame it has drawn (answered)."""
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
            self._drawn.setdefault(cid, 0)
            self.held_s.setdefault(cid, 0.0)
        ack = client.gui.add_text(ACK_LABEL, "0", order=1e9)

        @ack.on_update
        def _(_: viser.GuiEvent) -> None:
            try:
                n = int(str(ack.value))
            except ValueError:
                return
            with self._lock:
                self._drawn[cid] = max(self._drawn.get(cid, 0), n)

        self._acks[cid] = ack

    def _disconnected(self, client: viser.ClientHandle) -> None:
        cid = client.client_id
        with self._lock:
            self._sent.pop(cid, None)
            self._drawn.pop(cid, None)
        self._acks.pop(cid, None)

    def frames_behind(self, client_id: int) -> int:
        """Frames sent to the tab that it has not drawn yet."""
        with self._lock:
            sent = self._sent.get(client_id, (0, 0.0))[0]
            return max(0, sent - self._drawn.get(client_id, 0))

    async def _windows(
        self, client_id: int, inner: AsyncGenerator[Sequence[Message]]
    ) -> AsyncGenerator[Sequence[Message]]:
        try:
            while True:
                waited = 0.0
                while True:
                    with self._lock:
                        sent, at = self._sent.get(client_id, (0, 0.0))
                        behind = sent - self._drawn.get(client_id, 0)
                    if behind <= MAX_FRAMES_IN_FLIGHT or time.perf_counter() - at >= ACK_TIMEOUT_S:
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
                newest = _newest_marker(window)
                if newest is not None:
                    with self._lock:
                        self._sent[client_id] = (newest, time.perf_counter())
                yield window
        finally:
            await inner.aclose()


def _newest_marker(window: Sequence[Message]) -> int | None:
    for message in reversed(window):
        if isinstance(message, _FrameMarker):
            return int(message.source.rsplit("(", 1)[1].split(")")[0])
    return None
