"""``wallclimb run``'s plot helper: a forked process draws exactly the climb.png the parent would.

Truth: the same ``plot_climb`` called here, in this process, compared pixel by pixel with PIL.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from wallclimb.climbing.loader import load_strategy
from wallclimb.outputs.plot_prefetch import PlotPrefetch
from wallclimb.outputs.plots import plot_climb
from wallclimb.outputs.trajectory import load_trajectory
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def test_the_helper_draws_the_same_plot(tmp_path: Path) -> None:
    ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=1.0)).run(out_dir=tmp_path)
    traj = tmp_path / "trajectory.npz"
    helper = PlotPrefetch.start()
    assert helper is not None
    try:
        assert helper.plot(traj, tmp_path / "helper.png")
    finally:
        helper.close()
    plot_climb(load_trajectory(traj), tmp_path / "here.png")
    with Image.open(tmp_path / "helper.png") as a, Image.open(tmp_path / "here.png") as b:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def test_a_failing_helper_says_so_and_is_reaped(tmp_path: Path) -> None:
    helper = PlotPrefetch.start()
    assert helper is not None
    try:
        assert not helper.plot(tmp_path / "missing.npz", tmp_path / "x.png")
    finally:
        helper.close()
    assert not (tmp_path / "x.png").exists()
    import os

    try:
        os.kill(helper.pid, 0)
        alive = Path(f"/proc/{helper.pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except ProcessLookupError:
        alive = False
    assert not alive
