"""The studio's scene gate (``studio/flow.py``) on viser's own messages, without a browser.

A tab's window of messages is sorted as the gate sorts it while the tab is behind: the panel's
messages (viser's ``GuiUpdateMessage``) and the scene's nodes added or removed go out at once and in
their order, the scene's updates are held with only the newest of each property of each node (viser's
redundancy key), and they go out, in the order of their newest update, once the tab answers.
``tests/test_studio_workflow.py`` blocks a real page and counts the frames it applies.
"""

from __future__ import annotations

import contextlib
import io
import time
from collections import deque
from collections.abc import Iterator

import numpy as np
import pytest
import viser
from viser import _messages

from _live_helpers import free_port
from wallclimb.studio.flow import MAX_FRAMES_IN_FLIGHT, SceneGate, TabFlow, is_scene_update


@pytest.fixture(scope="module")
def gate() -> Iterator[SceneGate]:
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(port=free_port(), verbose=False)
    try:
        yield SceneGate(server)
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()


def _behind() -> TabFlow:
    """A tab that has not answered one frame more than the gate lets go, the last sent just now."""
    tab = TabFlow()
    tab.in_flight = deque(range(1, MAX_FRAMES_IN_FLIGHT + 2))
    tab.sent_at_s = time.perf_counter()
    return tab


def _pose(name: str, x: float) -> _messages.SceneNodeUpdateMessage:
    return _messages.SceneNodeUpdateMessage(name, {"batched_positions": np.full((2, 3), x, dtype=np.float32)})


def test_a_tab_behind_gets_the_panel_at_once_and_only_the_newest_pose_of_each_node(gate: SceneGate) -> None:
    tab = _behind()
    readout = _messages.GuiUpdateMessage("uuid-time", {"value": "1.00 s"})
    readout2 = _messages.GuiUpdateMessage("uuid-time", {"value": "1.03 s"})
    position = _messages.SetPositionMessage("/arm", (0.0, 0.0, 1.0))
    window = [_pose("/a", 1.0), readout, _pose("/b", 1.0), position, _pose("/a", 2.0), readout2]
    assert [is_scene_update(m) for m in window] == [True, False, True, True, True, False]
    assert gate._sort(tab, window) == [readout, readout2]  # the panel: every message, in order, now
    # Held: the newest of each, in the order of their newest update; /a's first pose is shed.
    assert list(tab.held.values()) == [window[2], position, window[4]]
    assert tab.shed == 1

    later = _pose("/b", 3.0)
    assert gate._sort(tab, [later]) == []
    assert list(tab.held.values()) == [position, window[4], later]

    tab.in_flight.clear()  # the tab answered: what is held goes first, then the new window
    newest = _pose("/a", 4.0)
    assert gate._sort(tab, [newest, readout]) == [position, window[4], later, newest, readout]
    assert not tab.held


def test_a_node_removed_or_added_again_drops_what_is_held_for_it(gate: SceneGate) -> None:
    tab = _behind()
    held_a, held_b = _pose("/a", 1.0), _pose("/b", 1.0)
    assert gate._sort(tab, [held_a, held_b]) == []
    remove = _messages.RemoveSceneNodeMessage("/a")
    assert gate._sort(tab, [remove]) == [remove]  # at once: the node is gone for the page
    assert list(tab.held.values()) == [held_b]  # and nothing held can land on it
    props = _messages.FrameProps(False, 0.1, 0.01, 0.01, (0, 0, 0), 1.0)
    added = _messages.FrameMessage("/b", props)  # /b replaced by a new node of the same name
    after = _pose("/b", 2.0)
    assert gate._sort(tab, [added, after]) == [added]
    assert list(tab.held.values()) == [after]  # the update after the new node is kept


def test_a_tab_that_answers_is_never_held(gate: SceneGate) -> None:
    tab = TabFlow()
    tab.in_flight = deque(range(1, MAX_FRAMES_IN_FLIGHT + 1))  # at the limit, not beyond
    window = [_pose("/a", 1.0), _messages.GuiUpdateMessage("u", {"value": 1})]
    assert gate._sort(tab, window) == window
    gate.max_frames_in_flight = None  # the gate off: any number of frames in flight
    try:
        assert gate._sort(_behind(), window) == window
    finally:
        gate.max_frames_in_flight = MAX_FRAMES_IN_FLIGHT
