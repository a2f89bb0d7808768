"""The executor: local processes and a real local Ray instance give the runs' own, identical results.

The truth is a run simulated here, in this process, with the same inputs: each engine must return
exactly its summary (bar the wall-clock fields), from another process.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

import pytest

from wallclimb.cli.main import main
from wallclimb.climbing.loader import load_strategy
from wallclimb.errors import WallclimbError
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.executor import ProcessExecutor, RunSpec, make_executor
from wallclimb.simulation.ray_executor import RayExecutor
from wallclimb.simulation.simulator import ClimbSimulation

WALL_CLOCK = ("wall_time_s", "real_time_factor")
SPECS = [
    RunSpec(name="a", source="crosswise", duration_s=1.0),
    RunSpec(name="b", source="frog", duration_s=1.0, height_m=1.6, mass_kg=55.0),
    RunSpec(name="route", source="crosswise", duration_s=0.5, route="random:2", wall_angle_deg=-5.0),
    RunSpec(name="bad", source="no-such-strategy", duration_s=1.0),
]


def _physics(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK}


def _here(spec: RunSpec) -> dict[str, Any]:
    config = SimulationConfig(
        strategy=load_strategy(spec.source),
        duration_s=spec.duration_s,
        body=BodyDimensions(spec.height_m, spec.mass_kg),
        route=load_route(spec.route) if spec.route else None,
        wall_angle_deg=spec.wall_angle_deg,
    )
    return _physics(ClimbSimulation(config).run())


def _check(results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    for spec, res in zip(SPECS[:3], results[:3], strict=True):
        assert _physics(res["summary"]) == _here(spec)
        assert res["worker"]["pid"] != os.getpid()
    assert results[2]["summary"]["route"] == "random:2" and results[2]["summary"]["wall_angle_deg"] == -5.0
    assert "unknown strategy" in results[3]["error"] and "summary" not in results[3]
    return results


def test_local_processes_return_each_runs_own_summary() -> None:
    import gc

    with ProcessExecutor(2) as ex:
        _check(ex.map(SPECS))
        assert ex.describe() == "2 processes"
        # Truth: Python's own count of frozen objects, in the parent and in a forked worker.
        assert gc.get_freeze_count() == 0  # the parent collects everything again
        assert ex._pool.submit(gc.get_freeze_count).result() > 10000  # the worker never walks what it inherited


def test_a_local_ray_instance_returns_the_same_results() -> None:
    with RayExecutor(num_cpus=2) as ex:
        results = _check(ex.map(SPECS))
        nodes = ex.nodes()
        assert len(nodes) == 1 and results[0]["worker"]["node"] == nodes[0]
        assert ex.describe() == "Ray local instance (2 CPUs)"
    import ray

    assert not ray.is_initialized()  # the executor started it, so it shut it down
    with ProcessExecutor(1) as ex:  # a process that ran Ray cannot fork workers: they are spawned
        assert _physics(ex.map(SPECS[:1])[0]["summary"]) == _here(SPECS[0])


def test_missing_ray_is_one_clear_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # as if not installed
    with pytest.raises(
        WallclimbError, match=r"^ray is not installed; install it with: pip install 'wallclimb\[ray\]'$"
    ):
        make_executor(ray=True)
    assert main(["compare", "--strategies", "frog", "--duration", "0.1", "--ray", "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ray is not installed" in err


def test_an_empty_address_is_refused() -> None:
    with pytest.raises(WallclimbError, match="--address"):
        make_executor(address=" ")


def test_a_local_worker_never_imports_ray() -> None:
    """Importing Ray costs a worker about 0.4 s of CPU: only a Ray worker may have it loaded."""
    import subprocess

    code = (
        "import sys; from wallclimb.simulation.executor import RunSpec, run_spec;"
        "r = run_spec(RunSpec(name='a', source='frog', duration_s=0.05)); assert 'summary' in r, r;"
        "print('ray' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert done.stdout.strip() == "False"


@pytest.mark.parametrize("command", ["sweep", "optimize", "compare"])
def test_an_address_where_no_head_answers_is_one_line_before_any_work(command: str, tmp_path: Path) -> None:
    import socket
    import subprocess

    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "wallclimb.cli.main", command, "--duration", "0.1", "--address", f"127.0.0.1:{port}"]
    done = subprocess.run([*cmd, "--out", str(out)], capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert f"no Ray head answers at 127.0.0.1:{port}" in done.stderr
    assert not out.exists()
