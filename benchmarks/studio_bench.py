"""The live studio with one browser connected: per-frame cost of the server and the real-time factor.

For each physics step (the default 2 ms and the paper's 0.1 ms) this starts a live session and the
studio on a free port, opens the page in headless chromium (software WebGL, on the same machine, so
the browser competes for the same cores), lets it settle, then measures for ``--seconds``:

- ``draw_ms``: the studio's server-side cost of one scene frame (posing every mesh, colours, grips),
  mean and max, and the frames drawn per second;
- ``rtf``: simulated seconds per wall second over the whole window, and the lowest 1 s window;
- ``busy``: the share of wall time the physics thread spent computing (its headroom is 1 - busy).

Usage: ``.venv/bin/python benchmarks/studio_bench.py [--seconds 20] [--json]`` (docs/performance.md).
"""

from __future__ import annotations

import argparse
import json
import socket
import sys
import time

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S, PAPER_TIMESTEP_S, SimulationConfig
from wallclimb.simulation.live import LiveSession
from wallclimb.studio.web import Studio

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def measure(timestep_s: float, seconds: float, settle_s: float = 5.0) -> dict[str, float]:
    """One measurement at ``timestep_s`` with one browser tab connected."""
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
                browser.close()
        finally:
            studio.stop()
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
    args = parser.parse_args(argv)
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
