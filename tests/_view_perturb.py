"""Run by tests/test_view_desktop.py in its own process on an Xvfb display: MuJoCo's viewer's mouse
perturbation (select a body, Ctrl + drag, here set through the viewer's own ``perturb`` struct as its
mouse handler would) reaches the climber as a force on that body while it lasts, and only then.

Prints one JSON line: the largest force on the selected body, its direction, the largest force on any
other body during the drag, the force once released, and how long after the release it was gone.
"""

from __future__ import annotations

import json
import sys
import threading
import time

import mujoco
import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live import LiveSession
from wallclimb.studio.desktop import DesktopView


def main(folder: str) -> None:
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3600.0)
    session = LiveSession(config, strategies_dir=f"{folder}/strategies", out_dir=f"{folder}/runs")
    view = DesktopView(session)
    stop = threading.Event()
    thread = threading.Thread(target=view.run, kwargs={"stop": stop.is_set})
    thread.start()
    try:
        deadline = time.monotonic() + 60.0
        while view.handle is None:
            assert time.monotonic() < deadline and thread.is_alive(), "the viewer did not open"
            time.sleep(0.05)
        time.sleep(0.5)
        handle, data = view.handle, session.data
        body = session.model.body("torso").id
        pull = np.array([-0.4, 0.0, 0.0])  # drag the torso 40 cm away from the wall
        scene = mujoco.MjvScene(session.model, maxgeom=1000)
        with handle.lock(), session.lock:  # the double-click that selects the body, and the drag's start
            handle.perturb.select = body
            handle.perturb.localpos[:] = 0.0
            camera = mujoco.MjvCamera()
            mujoco.mjv_defaultFreeCamera(session.model, camera)
            mujoco.mjv_updateScene(
                session.model, data, mujoco.MjvOption(), None, camera, mujoco.mjtCatBit.mjCAT_ALL, scene
            )
            mujoco.mjv_initPerturb(session.model, data, scene, handle.perturb)
        on_body, other, direction = 0.0, 0.0, np.zeros(3)
        for _ in range(40):  # the Ctrl + drag: the mouse keeps moving the reference point
            with handle.lock():
                handle.perturb.active = mujoco.mjtPertBit.mjPERT_TRANSLATE
                handle.perturb.refselpos[:] = data.xpos[body] + pull
            time.sleep(0.025)
            with session.lock:
                f = data.xfrc_applied[body, :3].copy()
                rest = np.delete(data.xfrc_applied, body, axis=0)
            if np.linalg.norm(f) > on_body:
                on_body, direction = float(np.linalg.norm(f)), f / np.linalg.norm(f)
            other = max(other, float(np.abs(rest).max()))
        # The mouse button comes up: the viewer may still apply the force of a sync already under way,
        # so poll (the button staying up) until a tick carries no force, within a generous deadline.
        after, released_s, start = float("inf"), float("inf"), time.monotonic()
        while time.monotonic() - start < 10.0:
            with handle.lock():
                handle.perturb.active = 0
                handle.perturb.select = 0
            time.sleep(0.05)
            with session.lock:
                after = float(np.abs(data.xfrc_applied).max())
            if after == 0.0:
                released_s = time.monotonic() - start
                break
        print(
            json.dumps(
                {
                    "on_body_n": on_body,
                    "direction": direction.tolist(),
                    "other_n": other,
                    "after_n": after,
                    "released_s": released_s,
                }
            )
        )
    finally:
        stop.set()
        thread.join(timeout=30)
        session.close()


if __name__ == "__main__":
    main(sys.argv[1])
