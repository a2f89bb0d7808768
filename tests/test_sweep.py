"""``wallclimb sweep``: one row per (strategy, body) with that run's own numbers, and the heatmap.

The truth is each run simulated here, in this process, with the same inputs.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest
from PIL import Image

from _outputs_helpers import ok, summary, wallclimb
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


def test_sweep_over_routes_and_wall_angles(tmp_path: Path) -> None:
    """The grid is strategy x body x route x angle; each cell is the run `wallclimb run --route` gives."""
    from wallclimb.routes import load_route

    out = tmp_path / "s"
    done = ok("sweep", "--strategies", "crosswise", "--routes", "ladder,random:3", "--wall-angles", "-10,15",
              "--duration", "0.5", "--out", out)  # fmt: skip
    rows = list(csv.DictReader(io.StringIO((out / "sweep.csv").read_text(encoding="utf-8"))))
    grid = [(r["strategy"], r["route"], float(r["wall_angle_deg"])) for r in rows]
    assert grid == [("crosswise", route, a) for route in ("ladder", "random:3") for a in (-10.0, 15.0)]
    ok("run", "--route", "random:3", "--wall-angle-deg", "15", "--duration", "0.5", "--no-video",
       "--out", tmp_path / "one")  # fmt: skip
    one = summary(tmp_path / "one")
    cell = rows[3]
    assert float(cell["height_gain_m"]) == one["height_gain_m"] and float(cell["duration_s"]) == one["duration_s"]
    assert cell["fell"] == str(one["fell"]).lower() and int(cell["grip_breaks"]) == sum(one["grip_breaks"].values())
    for r in rows[:3]:  # the other cells, simulated here
        config = SimulationConfig(
            strategy=load_strategy("crosswise"),
            duration_s=0.5,
            route=load_route(r["route"]),
            wall_angle_deg=float(r["wall_angle_deg"]),
        )
        s = ClimbSimulation(config).run()
        assert float(r["height_gain_m"]) == s["height_gain_m"] and s["wall_angle_deg"] == float(r["wall_angle_deg"])
    md = (out / "sweep.md").read_text(encoding="utf-8")
    assert "| strategy | route | wall angle (deg) | 1.75 m / 70 kg |" in md and "| crosswise | random:3 | -10 |" in md
    with Image.open(out / "sweep.png") as im:
        assert im.format == "PNG"
    assert "sweeping 4 runs" in done.stderr


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--wall-angles", "15"], "a tilted wall needs --routes"),
        (["--routes", "ladder", "--wall-angles", "-10,40"], "--wall-angles: 40 is out of range"),
        (["--routes", "ladder,nowhere"], "unknown route 'nowhere'"),
    ],
)
def test_bad_route_or_angle_is_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    done = wallclimb("sweep", "--duration", "0.1", "--out", tmp_path / "s", *args)
    assert done.returncode == 2 and message in done.stderr and done.stderr.count("\n") == 1
    assert not (tmp_path / "s").exists()
