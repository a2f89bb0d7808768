"""``wallclimb sweep``: one row per (strategy, body) with that run's own numbers, and the heatmap.

The truth is each run simulated here, in this process, with the same inputs.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from PIL import Image

from _outputs_helpers import ok
from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def test_sweep_grid_rows_heatmap(tmp_path: Path) -> None:
    out = tmp_path / "s"
    done = ok("sweep", "--strategies", "crosswise,all-at-once", "--heights", "1.6,1.9", "--masses", "60",
              "--duration", "1.0", "--out", out)  # fmt: skip
    rows = list(csv.DictReader(io.StringIO((out / "sweep.csv").read_text(encoding="utf-8"))))
    assert [(r["strategy"], float(r["height_m"])) for r in rows] == [
        ("crosswise", 1.6), ("crosswise", 1.9), ("all-at-once", 1.6), ("all-at-once", 1.9)]  # fmt: skip
    for r in rows:
        config = SimulationConfig(
            strategy=load_strategy(r["strategy"]), duration_s=1.0, body=BodyDimensions(float(r["height_m"]), 60.0)
        )
        s = ClimbSimulation(config).run()
        assert float(r["height_gain_m"]) == s["height_gain_m"]
        assert r["fell"] == str(s["fell"]).lower()
    assert {r["status"] for r in rows[2:]} == {"fell"}  # all-at-once lets go of everything
    md = (out / "sweep.md").read_text(encoding="utf-8")
    assert "| strategy | 1.6 m / 60 kg | 1.9 m / 60 kg |" in md and md in done.stdout
    with Image.open(out / "sweep.png") as im:
        assert im.format == "PNG" and im.size[0] > im.size[1]
