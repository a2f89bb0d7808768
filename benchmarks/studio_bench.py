"""The live studio with one browser connected: per-frame cost of the server and the real-time factor.

For each physics step (the default 2 ms and the paper's 0.1 ms) this starts a live session and the
studio on a free port, opens the page in headless chromium (software WebGL, on the same machine, so
the browser competes for the same cores), lets it settle, then measures for ``--seconds``:

- ``draw_ms``: the studio's server-side cost of one scene frame (posing every mesh, colours, grips),
  mean and max, and the frames drawn per second;
- ``rtf``: simulated seconds per wall second over the whole window, and the lowest 1 s window;
- ``busy``: the share of wall time the physics thread spent computing (its headroom is 1 - busy).

``--stall`` measures instead what a tab does after its page was blocked for ``--stall-s`` seconds
(:func:`stalled_tab`), with the studio's scene gate (``studio/flow.py``) and without it: how many
of the frames drawn while the page was blocked it applies afterwards, and how long after the stall
it applies a frame drawn after it (it shows the present).

Usage: ``.venv/bin/python benchmarks/studio_bench.py [--seconds 20] [--json]`` (docs/performance.md),
``.venv/bin/python benchmarks/studio_bench.py --stall [--stall-s 4] [--repeats 3]`` (docs/studio.md).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import socket
import sys
import time
from collections.abc import Iterator
from typing import Any

import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S, PAPER_TIMESTEP_S, SimulationConfig
from wallclimb.simulation.live import LiveSession
from wallclimb.studio.flow import MAX_FRAMES_IN_FLIGHT
from wallclimb.studio.web import Studio

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def studio_page(timestep_s: float, settle_s: float = 5.0) -> Iterator[tuple[LiveSession, Studio, Any]]:
    """A live session, its studio on a free port and one chromium page on it, settled, climbing afresh."""
    from playwright.sync_api import sync_playwright

    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3600.0, timestep_s=timestep_s)
    with LiveSession(config, out_dir=None) as session:
        studio = Studio(session, port=_free_port())
        studio.start()
        try:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
                page = browser.new_page(viewport={"width": 1280, "height": 800})
                page.goto(studio.url)
                page.wait_for_selector("canvas", timeout=120_000)
                time.sleep(settle_s)
                # A slow page load may outlast a climb (it tops out after about 37 s): measure a fresh one.
                session.reset().result(timeout=30.0)
                time.sleep(1.0)
                yield session, studio, page
                browser.close()
        finally:
            studio.stop()


RECORD_JS = """() => {
  const wc = window.__wallclimb;
  wc.got = [];  // every frame the page applies from now on: [its number, drawn at, applied at] (ms)
  wc.onFrame = (n, drawnMs) => wc.got.push([n, drawnMs, Date.now()]);
}"""
"""Records every frame the page applies (the frame markers of ``studio/flow.py``, which carry the
server's wall time of each frame; page and server share the machine's clock)."""
STALL_JS = """(stallMs) => {
  const t0 = Date.now();
  while (Date.now() - t0 < stallMs) {}  // the page's thread is busy
  return [t0, Date.now()];
}"""


def _median(values: list[float]) -> float:
    return float(np.median(values)) if values else float("nan")


def _shown_ages_s(got: list[list[float]], since_ms: float, until_ms: float) -> list[float]:
    """Per drawing of the page between ``since_ms`` and ``until_ms``: the age of the newest frame it
    applied (frames applied within 15 ms of each other are one drawing: the page applies everything
    it has received, then draws)."""
    ages, batch_end, newest = [], -math.inf, None
    for _, drawn, applied in sorted((g for g in got if since_ms <= g[2] < until_ms), key=lambda g: g[2]):
        if applied - batch_end > 15.0 and newest is not None:
            ages.append(newest)
            newest = None
        age = (applied - drawn) / 1000.0
        newest = age if newest is None else min(newest, age)
        batch_end = applied
    if newest is not None:
        ages.append(newest)
    return ages


def stalled_tab(
    page: Any, studio: Studio, stall_s: float = 4.0, window_s: float = 3.0, timeout_s: float = 60.0
) -> dict[str, float]:
    """Follow the frames the page applies for ``window_s``, block its thread for ``stall_s``, follow on.

    ``age_before_s``: the median, over the page's drawings before the stall, of the age of the
    newest frame it applied (from the server's drawing to the page's applying: how old the climber
    it shows is); ``old_frames``: of the frames the server drew while the page was blocked
    (``drawn_during_stall``), those the page applied (all of them, without the gate);
    ``present_after_s``: from the end of the stall to the page applying the first frame drawn after
    it (waiting at most ``timeout_s``); ``age_after_s``: as ``age_before_s``, for the ``2 window_s``
    from then on.
    """
    page.evaluate(RECORD_JS)
    time.sleep(window_s)
    drawn0 = studio.timings.frames
    start_ms, end_ms = (float(t) for t in page.evaluate(STALL_JS, 1000.0 * stall_s))
    drawn_during = studio.timings.frames - drawn0
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:  # until the page applies a frame drawn after the stall
        if page.evaluate(f"window.__wallclimb.got.some((g) => g[1] >= {end_ms})"):
            break
        time.sleep(0.05)
    time.sleep(2 * window_s)
    got = page.evaluate("window.__wallclimb.got")
    page.evaluate("window.__wallclimb.onFrame = null")
    present = [applied for _, drawn, applied in got if drawn >= end_ms]
    return {
        "stall_s": stall_s,
        "drawn_during_stall": float(drawn_during),
        "age_before_s": _median(_shown_ages_s(got, -math.inf, start_ms)),
        "old_frames": float(sum(1 for _, drawn, _ in got if start_ms <= drawn < end_ms)),
        "present_after_s": (min(present) - end_ms) / 1000.0 if present else float("inf"),
        "age_after_s": _median(_shown_ages_s(got, min(present), math.inf)) if present else float("nan"),
    }


def measure_stalls(stall_s: float, repeats: int) -> list[dict[str, float]]:
    """:func:`stalled_tab` ``repeats`` times with the scene gate and without, alternately, on one page."""
    rows = []
    with studio_page(DEFAULT_TIMESTEP_S) as (session, studio, page):
        for _ in range(repeats):
            for gate in (True, False):
                studio.gate.max_frames_in_flight = MAX_FRAMES_IN_FLIGHT if gate else None
                session.reset().result(timeout=30.0)  # a climb under way (one tops out after about 37 s)
                rows.append({"gate": float(gate), **stalled_tab(page, studio, stall_s)})
    return rows


def measure(timestep_s: float, seconds: float, settle_s: float = 5.0) -> dict[str, float]:
    """One measurement at ``timestep_s`` with one browser tab connected."""
    with studio_page(timestep_s, settle_s) as (session, studio, _):
        t = studio.timings
        frames0, draw0 = t.frames, t.draw_s
        t.max_draw_s = 0.0
        wall0, sim0, busy0 = time.perf_counter(), session.snapshot.time_s, session._busy_s
        worst = float("inf")
        last_wall, last_sim = wall0, sim0
        while time.perf_counter() - wall0 < seconds:
            time.sleep(1.0)
            now, sim = time.perf_counter(), session.snapshot.time_s
            worst = min(worst, (sim - last_sim) / (now - last_wall))
            last_wall, last_sim = now, sim
        wall = time.perf_counter() - wall0
        frames = t.frames - frames0
        result = {
            "timestep_s": timestep_s,
            "seconds": wall,
            "rtf": (session.snapshot.time_s - sim0) / wall,
            "worst_1s_rtf": worst,
            "busy": (session._busy_s - busy0) / wall,
            "frames_per_s": frames / wall,
            "draw_ms_mean": 1000.0 * (t.draw_s - draw0) / max(frames, 1),
            "draw_ms_max": 1000.0 * t.max_draw_s,
        }
    return result


def checkpoint_cost(route: str | None = None, repeats: int = 50) -> dict[str, float]:
    """Mean time (ms) and size (kB) of one rewind checkpoint, 10 s into a climb (no browser)."""
    from wallclimb.routes import load_route
    from wallclimb.simulation import live_rewind

    config = SimulationConfig(
        strategy=load_strategy("crosswise"), duration_s=3600.0, route=None if route is None else load_route(route)
    )
    with LiveSession(config, out_dir=None) as session:
        session.tick(session.ticks_for(10.0))
        start = time.perf_counter()
        for _ in range(repeats):
            checkpoint = live_rewind.capture(session.sim)
        ms = 1000.0 * (time.perf_counter() - start) / repeats
        size = checkpoint.physics.nbytes + sum(
            getattr(s, "nbytes", len(s) if isinstance(s, bytes) else 0) for _, s in checkpoint.objects
        )
    return {"route": route or "free wall", "capture_ms": ms, "kB": size / 1000.0}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0, help="measurement window per step (s)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a markdown table")
    parser.add_argument(
        "--checkpoints", action="store_true", help="only measure a rewind checkpoint's time and size (no browser)"
    )
    parser.add_argument(
        "--stall", action="store_true", help="only measure a tab whose page was blocked (gate on / off)"
    )
    parser.add_argument("--stall-s", type=float, default=4.0, help="how long the page is blocked (s)")
    parser.add_argument("--repeats", type=int, default=3, help="stalls with the gate and without")
    args = parser.parse_args(argv)
    if args.stall:
        rows = measure_stalls(args.stall_s, args.repeats)
        if args.json:
            json.dump(rows, sys.stdout, indent=2)
            print()
            return 0
        print(
            f"| gate | age shown before | frames drawn during the {args.stall_s:g} s stall "
            "| of which the page applied | present shown after | age shown then |"
        )
        print("|---|---|---|---|---|---|")
        for r in rows:
            print(
                f"| {'on' if r['gate'] else 'off'} | {r['age_before_s']:.2f} s | {r['drawn_during_stall']:.0f} "
                f"| {r['old_frames']:.0f} | {r['present_after_s']:.2f} s | {r['age_after_s']:.2f} s |"
            )
        return 0
    if args.checkpoints:
        for r in (checkpoint_cost(), checkpoint_cost("beginner")):
            print(f"{r['route']}: {r['capture_ms']:.2f} ms, {r['kB']:.0f} kB per checkpoint")
        return 0
    rows = [measure(dt, args.seconds) for dt in (DEFAULT_TIMESTEP_S, PAPER_TIMESTEP_S)]
    if args.json:
        json.dump(rows, sys.stdout, indent=2)
        print()
        return 0
    print("| step | real-time factor (whole window / worst 1 s) | physics busy | scene frames/s | draw ms mean / max |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['timestep_s']:g} s | {r['rtf']:.3f} / {r['worst_1s_rtf']:.3f} | {100 * r['busy']:.0f} % "
            f"| {r['frames_per_s']:.1f} | {r['draw_ms_mean']:.1f} / {r['draw_ms_max']:.1f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
