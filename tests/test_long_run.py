"""Long runs keep working: grips do not drift, and recording memory does not grow with the duration.

The 10-minute measurement (peak RSS of 60 s vs 600 s, grip drift over the whole climb) is in
``docs/reliability.md``; these are its quick versions.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.mjcf import WallSpec
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.recorder import _CHUNK_ROWS, TrajectoryRecorder
from wallclimb.simulation.simulator import ClimbSimulation

GRIP_TOLERANCE_M = 0.010
"""While an effector holds, its site stays this close to its grip point (measured: < 7 mm)."""


def hold_episodes(holding: np.ndarray) -> list[tuple[int, int]]:
    """``[start, stop)`` sample ranges where ``holding`` is true."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], holding.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


@pytest.mark.slow
def test_grips_do_not_drift_over_a_long_climb(tmp_path: Path) -> None:
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=25.0, wall=WallSpec(height_m=100.0))
    summary = ClimbSimulation(config).run(out_dir=tmp_path)
    assert not summary["fell"] and not summary["diverged"]
    assert summary["height_gain_m"] > 1.0  # it really climbed: many grips, releases and re-grips
    with np.load(tmp_path / "trajectory.npz") as z:
        holding, grip, site, t = z["holding"], z["grip_point_m"], z["effector_pos_m"], z["time_s"]
    assert t[-1] == pytest.approx(25.0)
    for i in range(holding.shape[1]):
        episodes = hold_episodes(holding[:, i])
        assert len(episodes) >= 3, f"effector {i} held only {len(episodes)} times"
        gaps = []
        for start, stop in episodes:
            # One grip point per hold: it never moves while the effector holds.
            assert np.array_equal(grip[start:stop, i], np.broadcast_to(grip[start, i], grip[start:stop, i].shape))
            d = np.linalg.norm(site[start:stop, i] - grip[start:stop, i], axis=1)
            assert d.max() < GRIP_TOLERANCE_M, f"effector {i} slid {d.max() * 1000:.1f} mm at t={t[start]:.2f}"
            gaps.append(d.mean())
        assert np.isnan(grip[~holding[:, i], i]).all()  # no grip point while not holding
        # No drift over the run: late holds are no looser than early ones.
        third = max(1, len(gaps) // 3)
        assert np.mean(gaps[-third:]) < np.mean(gaps[:third]) * 2 + 0.001


def _rss_kb() -> int:
    """Current resident set size, kB (anonymous + file-backed, as the kernel counts it)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/status")
def test_recorder_memory_does_not_grow_with_rows(tmp_path: Path) -> None:
    """60 000 rows of ~1 KB (a 600 s run at 100 Hz, 60 MB on disk) cost a few MB of memory at most."""
    fields = {"a": ((64,), np.float64), "b": ((60,), np.float64), "s": ((4,), np.int8)}
    rows = 60_000
    rec = TrajectoryRecorder(fields, max_rows=rows + 2, workdir=tmp_path)
    a, b, s = np.ones(64), np.ones(60), np.ones(4, np.int8)
    try:
        for k in range(_CHUNK_ROWS + 10):  # the in-memory block gets allocated and touched
            rec.append(a=a * k, b=b, s=s)
        base = _rss_kb()
        for k in range(_CHUNK_ROWS + 10, rows):
            rec.append(a=a * k, b=b, s=s)
        grown_kb = _rss_kb() - base
        rec.save(tmp_path / "t.npz", {"x": 1})
        after_save_kb = _rss_kb() - base
    finally:
        rec.close()
    written_mb = rows * (64 + 60) * 8 / 1e6
    assert written_mb > 55
    assert grown_kb < 4_000, f"recording grew RSS by {grown_kb} kB for {written_mb:.0f} MB of samples"
    assert after_save_kb < 8_000, f"saving grew RSS by {after_save_kb} kB"
    with np.load(tmp_path / "t.npz", mmap_mode="r") as z:
        assert z["a"].shape == (rows, 64)
        assert z["a"][rows - 1, 0] == rows - 1 and z["a"][_CHUNK_ROWS, 5] == _CHUNK_ROWS


def test_recorder_round_trip_across_blocks(tmp_path: Path) -> None:
    fields = {"t": ((), np.float64), "v": ((2, 3), np.float32), "h": ((4,), np.bool_)}
    n = 2 * _CHUNK_ROWS + 7
    rec = TrajectoryRecorder(fields, max_rows=n, workdir=tmp_path)
    rng = np.random.default_rng(0)
    v = rng.standard_normal((n, 2, 3)).astype(np.float32)
    h = rng.random((n, 4)) > 0.5
    try:
        assert rec.last("t") is None
        for k in range(n + 5):  # the 5 extra rows are beyond capacity: ignored
            rec.append(t=float(k), v=v[min(k, n - 1)], h=h[min(k, n - 1)])
        assert rec.rows == n
        assert rec.last("t") == n - 1
        assert np.array_equal(rec.column("v"), v)
        rec.save(tmp_path / "r.npz", {"m": "x"}, {"names": np.array(["a", "b"])})
    finally:
        rec.close()
    assert [p.name for p in tmp_path.iterdir()] == ["r.npz"]  # temporary block files removed
    with np.load(tmp_path / "r.npz") as z:
        assert np.array_equal(z["t"], np.arange(n, dtype=np.float64))
        assert np.array_equal(z["v"], v) and z["v"].dtype == np.float32
        assert np.array_equal(z["h"], h)
        assert z["names"].tolist() == ["a", "b"]
        assert str(z["metadata"]) == '{"m": "x"}'
