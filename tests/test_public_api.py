"""The package root's public API: the names it exports, ``simulate`` against the long form, the README example.

``simulate`` is checked against the run it stands for, built by hand from the subpackages
(``ClimbSimulation(SimulationConfig(...)).run()``): every figure of the summary bit-equal. The
README's Python example is the one users copy, so it is extracted from README.md and executed
(with a short duration) rather than restated here.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import wallclimb
from wallclimb.climbing.loader import load_strategy
from wallclimb.errors import WallclimbError
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

ROOT = Path(__file__).resolve().parents[1]
TIMING_KEYS = {"wall_time_s", "real_time_factor"}
"""The only summary figures that depend on the machine's speed rather than on the run."""


def _figures(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if k not in TIMING_KEYS}


def test_all_lists_each_public_name_once_and_each_resolves_with_a_docstring() -> None:
    names = wallclimb.__all__
    assert len(names) == len(set(names)) and 12 <= len(names) <= 16
    assert {"simulate", "load_strategy", "load_route", "SimulationConfig", "Strategy", "Route"} <= set(names)
    doc = wallclimb.__doc__ or ""
    for name in names:
        value = getattr(wallclimb, name)
        if name == "__version__":
            assert re.fullmatch(r"\d+\.\d+\.\d+", value)
            continue
        assert (value.__doc__ or "").strip(), f"{name} has no docstring"
        assert value.__module__.startswith("wallclimb"), name
        assert f"`{name}`" in doc, f"the package docstring does not list {name}"
    assert set(dir(wallclimb)) >= set(names)
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        _ = wallclimb.nonexistent  # type: ignore[attr-defined]


def test_public_names_are_the_subpackages_objects() -> None:
    from wallclimb.climbing import strategy, writer
    from wallclimb.outputs import export
    from wallclimb.routes import loader, route

    assert wallclimb.load_strategy is load_strategy
    assert wallclimb.SimulationConfig is SimulationConfig
    assert wallclimb.ClimbSimulation is ClimbSimulation
    assert wallclimb.BodyDimensions is BodyDimensions
    assert wallclimb.Strategy is strategy.Strategy and wallclimb.Rule is strategy.Rule
    assert wallclimb.LimbTiming is strategy.LimbTiming
    assert wallclimb.dump_strategy is writer.dump_strategy
    assert wallclimb.load_route is loader.load_route and wallclimb.Route is route.Route
    assert wallclimb.export_trajectory is export.export_trajectory
    assert wallclimb.ExportOptions is export.ExportOptions
    assert wallclimb.WallclimbError is WallclimbError


def test_import_wallclimb_does_not_load_mujoco_or_numpy() -> None:
    code = "import sys, wallclimb; print(sorted(m for m in ('mujoco', 'numpy') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_simulate_equals_the_long_form_run_bit_for_bit() -> None:
    short = wallclimb.simulate(strategy="crosswise", duration_s=1.0)
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0, body=BodyDimensions())
    long = ClimbSimulation(config, strategy_source="crosswise").run(out_dir=None)
    assert _figures(short) == _figures(long)
    assert short["duration_s"] == pytest.approx(1.0) and short["strategy"] == "crosswise"
    # The same config passed whole gives the same run again.
    assert _figures(wallclimb.simulate(config)) == _figures(long)


def test_simulate_rejects_unknown_and_mixed_arguments_with_one_line() -> None:
    with pytest.raises(WallclimbError, match=r"unknown argument duration; allowed: .*duration_s") as err:
        wallclimb.simulate(strategy="crosswise", duration=1.0)
    assert "\n" not in str(err.value)
    config = SimulationConfig(strategy=load_strategy("frog"), duration_s=0.1)
    with pytest.raises(WallclimbError, match="either a SimulationConfig or keyword arguments"):
        wallclimb.simulate(config, duration_s=0.2)
    with pytest.raises(WallclimbError, match="must be a SimulationConfig"):
        wallclimb.simulate("frog")  # type: ignore[arg-type]
    with pytest.raises(WallclimbError, match="height_m"):
        wallclimb.simulate(height_m=9.0, duration_s=0.1)
    with pytest.raises(WallclimbError):
        wallclimb.simulate(strategy="no-such-strategy", duration_s=0.1)


def _readme_python_example() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)
    assert blocks, "README.md has no Python example"
    assert "import wallclimb" in blocks[0]
    return blocks[0]


def test_readme_python_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    code = _readme_python_example()
    assert re.search(r"duration_s=\d+", code)
    short = re.sub(r"duration_s=\d+(\.\d+)?", "duration_s=0.3", code)
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, Any] = {}
    exec(compile(short, "README.md", "exec"), namespace)
    summary = namespace["summary"]
    assert summary["duration_s"] == pytest.approx(0.3)
    # Every path the example writes exists and holds what it says.
    for written in re.findall(r'"(runs/[^"]+\.(?:npz|bvh|toml))"', code):
        assert (tmp_path / written).stat().st_size > 0, written
    with np.load(tmp_path / "runs/py/trajectory.npz") as npz:
        assert npz["time_s"][-1] == pytest.approx(0.3, abs=0.011)
