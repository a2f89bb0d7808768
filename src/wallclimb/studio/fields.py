"""Fields whose value applies when it is committed (Enter, or leaving the field), never while typing.

viser sends a text field's content to the server at every keystroke. A :class:`CommitField` ignores
those updates: it is a text field inside its own form, and only the form's submit (Enter, or the
field losing focus after an edit, both sent by :data:`CLIENT_JS`) parses and applies the value. A
value that does not parse or is refused stays in the field, marked red, while ``Message`` says why
and which value is in force; the climb keeps that value.

:data:`CLIENT_JS` runs in every tab (viser's ``RunJavascriptMessage``). It

- turns Enter in a committed field into a submit 120 ms later, and does the same when an edited
  field loses focus: viser's client throttles its messages to one per 50 ms and keeps only the
  latest, so a submit sent at once could overtake (and drop) the last keystroke;
- marks a refused field (``data-wallclimb-invalid``) until it is edited again;
- keeps keys typed into a field or on a slider from reaching the camera (viser's keyboard camera
  moves on the arrow keys and WASD/QE) and the studio's shortcuts;
- takes the focus off a button after a mouse click, so that Space (pause / resume) is not also a
  click on the last button pressed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any

import viser
from viser import _messages

CLIENT_JS = r"""
(() => {
  if (window.__wallclimb) return;
  const wc = (window.__wallclimb = { last: null });
  const style = document.createElement("style");
  style.textContent = "input[data-wallclimb-invalid]{outline:2px solid #d32f2f !important;" +
    "background:#fdecea !important;color:#b71c1c !important}";
  document.head.appendChild(style);
  const committed = (t) => t && t.tagName === "INPUT" && t.form && t.type !== "checkbox";
  const commitLater = (t) => {
    t.dataset.wallclimbDirty = "0";
    wc.last = t;
    setTimeout(() => { if (t.form) t.form.requestSubmit(); }, 120);
  };
  document.addEventListener("keydown", (e) => {
    const t = e.target;
    if (committed(t) && e.key === "Enter") { e.preventDefault(); e.stopPropagation(); commitLater(t); }
  }, true);
  document.addEventListener("input", (e) => {
    const t = e.target;
    if (committed(t)) { t.dataset.wallclimbDirty = "1"; t.removeAttribute("data-wallclimb-invalid"); }
  }, true);
  document.addEventListener("focusout", (e) => {
    const t = e.target;
    if (committed(t) && t.dataset.wallclimbDirty === "1") commitLater(t);
  }, true);
  const typing = (t) => t && (t.tagName === "INPUT" || t.tagName === "TEXTAREA" || t.tagName === "SELECT" ||
    t.isContentEditable || (t.getAttribute && t.getAttribute("role") === "slider") ||
    (t.closest && t.closest("[role=slider]")));
  for (const kind of ["keydown", "keyup"]) {
    document.body.addEventListener(kind, (e) => { if (typing(e.target)) e.stopPropagation(); });
  }
  document.addEventListener("click", (e) => {
    const b = e.target && e.target.closest ? e.target.closest("button") : null;
    if (b && e.detail > 0) b.blur();
  }, true);
  wc.mark = (invalid) => {
    const t = wc.last;
    if (!t) return;
    if (invalid) t.setAttribute("data-wallclimb-invalid", ""); else t.removeAttribute("data-wallclimb-invalid");
  };
})();
"""


def install_client_js(server: viser.ViserServer) -> None:
    """Run :data:`CLIENT_JS` in every tab, now and in those that connect later."""
    server.scene._websock_interface.queue_message(_messages.RunJavascriptMessage(source=CLIENT_JS))


def _mark(client: viser.ClientHandle | None, invalid: bool) -> None:
    if client is None:
        return
    client._websock_connection.queue_message(
        _messages.RunJavascriptMessage(source=f"window.__wallclimb && window.__wallclimb.mark({json.dumps(invalid)});")
    )


def number_text(value: float | None) -> str:
    """A float as the shortest text that reads back as the same double (``none`` for ``None``)."""
    if value is None:
        return "none"
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def parse_number(raw: str, allow_none: bool = False) -> float | None:
    """A finite number from a field's text (``none`` where ``allow_none``); ``ValueError`` saying why."""
    text = raw.strip()
    if not text:
        raise ValueError("the field is empty")
    if allow_none and text.lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{text!r} is not a number" + (" or 'none'" if allow_none else "")) from None
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not a finite number")
    return value


class CommitField:
    """A text field that applies its value on Enter or on leaving it (see the module docstring)."""

    def __init__(
        self,
        gui: viser.GuiApi,
        label: str,
        value: float | None,
        apply: Callable[[float | None, viser.ClientHandle | None], str | None],
        say: Callable[[str, bool, viser.ClientHandle | None], None],
        hint: str | None = None,
        allow_none: bool = False,
    ) -> None:
        """``apply(value, client)`` applies a parsed value and returns the message to show, or raises
        (a refusal; its message is shown); ``say(text, error, client)`` shows a message."""
        self.label = label
        self.in_force = number_text(value)
        """The text of the value in force."""
        self._apply = apply
        self._say = say
        self._allow_none = allow_none
        self.form = gui.add_form(None)
        with self.form:
            self.handle: Any = gui.add_text(label, self.in_force, hint=hint)
        self.form.on_submit(self._submitted)

    @property
    def value(self) -> float | None:
        """The value in force."""
        return None if self.in_force == "none" else float(self.in_force)

    def show(self, value: float | None) -> None:
        """Show ``value`` as the value in force (a change that did not come from this field)."""
        self.in_force = number_text(value)
        self.handle.value = self.in_force

    def remove(self) -> None:
        self.form.remove()

    def _submitted(self, event: viser.GuiEvent) -> None:
        client = event.client
        raw = str(self.handle.value)
        try:
            value = parse_number(raw, self._allow_none)
        except ValueError as exc:
            self._refuse(f"{self.label}: {exc}", client)
            return
        if number_text(value) == self.in_force:
            _mark(client, False)
            return
        try:
            message = self._apply(value, client)
        except Exception as exc:  # a refusal: the value in force stays
            self._refuse(str(exc), client)
            return
        self.in_force = number_text(value)
        _mark(client, False)
        if message:
            self._say(message, False, client)

    def _refuse(self, reason: str, client: viser.ClientHandle | None) -> None:
        _mark(client, True)
        self._say(f"{reason}; in force: {self.in_force}", True, client)
