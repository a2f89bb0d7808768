"""``--grip-distribution`` / ``SimulationConfig.grip_distribution``: the choice reaches the controller."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from test_cli_errors import assert_one_error_line, run_cli
from wallclimb.cli.options import add_grip_distribution_option
from wallclimb.climbing.loader import load_strategy
from wallclimb.control.support import DISTRIBUTIONS
from wallclimb.errors import InvalidParameterError
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def _sim(**kw: object) -> ClimbSimulation:
    return ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0, **kw))  # type: ignore[arg-type]


def test_the_options_choices_are_the_supports_distributions() -> None:
    p = argparse.ArgumentParser()
    add_grip_distribution_option(p)
    (action,) = [a for a in p._actions if a.dest == "grip_distribution"]
    assert tuple(action.choices or ()) == DISTRIBUTIONS


@pytest.mark.parametrize(
    ("kw", "expected"),
    [
        ({}, "effort"),
        ({"grip_distribution": "least-norm"}, "least-norm"),
        ({"grip_limits": True, "grip_distribution": "least-norm"}, "least-norm"),
        ({"route": load_route("ladder")}, "least-norm"),
        ({"route": load_route("ladder"), "grip_distribution": "effort"}, "effort"),
    ],
)
def test_each_mode_has_its_default_and_the_choice_overrides_it(kw: dict[str, object], expected: str) -> None:
    sim = _sim(**kw)
    assert sim.controller.support.gains.distribution == expected
    # the effort solve comes with compliant Holding and the swing ramps; the least-norm split without
    assert sim.controller.effort_shaping is (expected == "effort")


def test_least_norm_changes_the_climb_and_the_summary_says_which(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run_cli(
        ["run", "--duration", "1", "--no-video", "--grip-distribution", "least-norm", "--out", str(tmp_path / "ln")],
        capsys,
    )
    assert code == 0, err
    ln = json.loads((tmp_path / "ln" / "summary.json").read_text())
    assert ln["grip_distribution"] == "least-norm"
    effort, least = _sim(), _sim(grip_distribution="least-norm")
    effort.run()
    least.run()
    # the same start, different grip forces: the bodies part within the second
    assert not np.allclose(effort.data.qpos, least.data.qpos, atol=1e-6)


def test_a_bad_distribution_is_refused_with_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, _, err = run_cli(["run", "--grip-distribution", "even", "--out", str(tmp_path / "x")], capsys)
    assert code == 2
    assert_one_error_line(err, "--grip-distribution", "'even'", "effort", "least-norm")
    assert not (tmp_path / "x").exists()
    with pytest.raises(InvalidParameterError, match="grip_distribution='even'; allowed: effort, least-norm"):
        _sim(grip_distribution="even")
