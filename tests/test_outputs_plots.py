"""``climb.png`` and ``compare.png``: valid PNGs of the documented size whose state strips show the
recorded states' colours; the timeline events they are drawn from."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.outputs.climb_png import COM_RGB, nice_ticks
from wallclimb.outputs.palette import rgb255, state_rgb
from wallclimb.outputs.plots import CLIMB_SIZE_PX, COMPARE_SIZE_PX, _decimate, plot_climb, plot_compare
from wallclimb.outputs.timeline import grips, state_runs
from wallclimb.outputs.trajectory import Trajectory, load_trajectory
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _simulate(out: Path, strategy: str, duration_s: float) -> Trajectory:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy(strategy), duration_s=duration_s))
    sim.run(out_dir=out)
    return load_trajectory(out / "trajectory.npz")


@pytest.fixture(scope="module")
def traj(tmp_path_factory: pytest.TempPathFactory) -> Trajectory:
    return _simulate(tmp_path_factory.mktemp("plots"), "crosswise", 2.5)


def _pixels_of(img: np.ndarray, rgb: tuple[int, int, int]) -> int:
    return int((img[..., :3] == np.array(rgb, dtype=np.uint8)).all(axis=-1).sum())


def test_climb_png_has_the_documented_size_and_state_colours(traj: Trajectory, tmp_path: Path) -> None:
    path = plot_climb(traj, tmp_path / "climb.png")
    assert path.read_bytes()[:8] == PNG_MAGIC
    with Image.open(path) as im:
        assert im.size == CLIMB_SIZE_PX
        img = np.asarray(im.convert("RGB"))
    present = {int(s) for s in np.unique(traj.state)}
    assert {EndEffectorState.FIXED, EndEffectorState.SWINGING} <= present
    for state in EndEffectorState:
        n = _pixels_of(img, rgb255(state_rgb(state)))
        if state in present:
            assert n > 200, f"{state.name} is in the run but hardly in the timeline"
        # Absent states still have their legend swatch (a few hundred pixels at most).
        assert n > 0


def test_state_strip_area_follows_state_durations(traj: Trajectory, tmp_path: Path) -> None:
    img = np.asarray(Image.open(plot_climb(traj, tmp_path / "climb.png")).convert("RGB"))
    swing_time = sum(r.end_s - r.start_s for e in range(4) for r in state_runs(traj, e) if r.state == 2)
    fixed_time = sum(r.end_s - r.start_s for e in range(4) for r in state_runs(traj, e) if r.state == 0)
    swing_px = _pixels_of(img, rgb255(state_rgb(EndEffectorState.SWINGING)))
    fixed_px = _pixels_of(img, rgb255(state_rgb(EndEffectorState.FIXED)))
    assert swing_px / fixed_px == pytest.approx(swing_time / fixed_time, rel=0.15)


def test_state_runs_cover_the_run_and_change_state(traj: Trajectory) -> None:
    for e in range(4):
        runs = state_runs(traj, e)
        assert runs[0].start_s == traj.start_s and runs[-1].end_s == traj.end_s
        assert all(a.end_s == b.start_s and a.state != b.state for a, b in itertools.pairwise(runs))


def test_grips_are_the_rising_edges_of_holding(traj: Trajectory) -> None:
    h = np.asarray(traj.holding)
    expected = int(h[0].sum() + (h[1:] & ~h[:-1]).sum())
    taken = grips(traj)
    assert len(taken) == expected > 4  # the four start grips and at least one new one
    t = np.asarray(traj.time_s)
    for g in taken:
        row = int(np.searchsorted(t, g.time_s))
        assert traj.holding[row, g.effector]
        np.testing.assert_allclose(g.point_m, traj.grip_point_m[row, g.effector])


def test_compare_png_size_and_one_line_per_run(traj: Trajectory, tmp_path: Path) -> None:
    other = _simulate(tmp_path, "frog", 1.0)
    path = plot_compare({"crosswise": traj, "frog": other}, tmp_path / "compare.png", failed={"x": "boom"})
    with Image.open(path) as im:
        assert im.size == COMPARE_SIZE_PX
        img = np.asarray(im.convert("RGB"))
    c0, c1, c2 = (31, 119, 180), (255, 127, 14), (44, 160, 44)  # matplotlib's C0, C1, C2
    assert _pixels_of(img, c0) > 100 and _pixels_of(img, c1) > 100
    assert _pixels_of(img, c2) == 0, "a third line was drawn for two runs"


def test_decimation_keeps_extremes_and_ends() -> None:
    t = np.linspace(0.0, 100.0, 1_000_001)
    y = np.sin(t)
    y[123_457] = 5.0
    y[765_433] = -7.0
    tt, yy = _decimate(t, y)
    assert len(tt) <= 20_002
    assert yy.max() == 5.0 and yy.min() == -7.0
    assert tt[-1] == t[-1] and np.all(np.diff(tt) >= 0)


def test_climb_png_com_line_spans_the_data_with_five_percent_margins(traj: Trajectory, tmp_path: Path) -> None:
    """The dark-blue COM curve fills 1/1.1 of the COM axes' height (matplotlib's 5 % margins)."""
    img = np.asarray(Image.open(plot_climb(traj, tmp_path / "climb.png")).convert("RGB")).astype(int)
    black = (img.sum(axis=-1) < 450).mean(axis=1) > 0.8  # rows that are mostly dark: the axes frames
    frame_rows = np.flatnonzero(black)
    groups = np.split(frame_rows, np.flatnonzero(np.diff(frame_rows) > 1) + 1)
    top, bottom = groups[0][-1], groups[1][0]  # the COM axes' top and bottom spines
    blue = np.abs(img - np.array(COM_RGB)).sum(axis=-1) < 40
    blue[: top + 80, :300] = False  # the legend's sample of the line, top left
    blue = blue[top + 1 : bottom]
    rows = np.flatnonzero(blue.any(axis=1))
    z = np.asarray(traj.com_height_m)
    start = traj.summary["start_com_height_m"]
    span = max(z.max(), start) - min(z.min(), start)
    assert span > 0.1
    assert (rows[-1] - rows[0]) / (bottom - top) == pytest.approx(1 / 1.1, abs=0.02)


def test_nice_ticks_are_evenly_spaced_round_numbers_inside_the_range() -> None:
    rng = np.random.default_rng(3)
    for _ in range(200):
        lo = float(rng.uniform(-50, 50))
        hi = lo + float(10 ** rng.uniform(-3, 2))
        ticks, decimals = nice_ticks(lo, hi, 9)
        assert 2 <= len(ticks) <= 10 and ticks[0] >= lo - 1e-9 and ticks[-1] <= hi + 1e-9
        step = float(np.diff(ticks).mean())
        mantissa = step / 10 ** np.floor(np.log10(step))
        assert min(abs(mantissa - m) for m in (1, 2, 2.5, 5, 10)) < 1e-6
        labels = [f"{v:.{decimals}f}" for v in ticks]
        assert len(set(labels)) == len(labels)  # enough decimals to tell the ticks apart
