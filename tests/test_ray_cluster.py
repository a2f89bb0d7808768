"""A real two-node Ray cluster on this machine (``ray start --head`` + a second ``ray start`` node).

A sweep sent there with ``--address`` runs on both nodes and gives exactly the local run's numbers;
an optimisation there follows exactly the local one for the same seed. ``two_node_cluster`` starts
the cluster and always stops it (see ``_ray_cluster.py``); every step is bounded in time
(subprocess timeouts).
"""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

from _outputs_helpers import ok
from _ray_cluster import RayCluster, two_node_cluster


def _rows(path: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))


def _node_ids(cluster: RayCluster) -> dict[str, bool]:
    """Node id -> whether it carries the ``node2`` resource, asked of the cluster itself."""
    code = (
        f"import json, ray; ray.init(address={cluster.address!r}, log_to_driver=False, logging_level='ERROR');"
        "print(json.dumps({n['NodeID']: 'node2' in n['Resources'] for n in ray.nodes() if n['Alive']}))"
    )
    out = subprocess.run([sys.executable, "-c", code], env=cluster.env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return dict(json.loads(out.stdout.strip().splitlines()[-1]))


def test_on_a_two_node_cluster(tmp_path: Path) -> None:
    """One test, one cluster: pytest-xdist would start a module fixture's cluster once per worker."""
    with two_node_cluster() as cluster:
        _sweep_runs_on_both_nodes_with_the_local_results(cluster, tmp_path / "sweep")
        _optimisation_matches_the_local_one(cluster, tmp_path / "opt")


def _sweep_runs_on_both_nodes_with_the_local_results(cluster: RayCluster, tmp_path: Path) -> None:
    grid = ["--strategies", "crosswise,frog", "--heights", "1.6,1.8", "--duration", "1.0"]
    ok("sweep", *grid, "--address", cluster.address, "--out", tmp_path / "ray", env=cluster.env, timeout=240)
    ok("sweep", *grid, "--out", tmp_path / "local")
    remote, local = _rows(tmp_path / "ray" / "sweep.csv"), _rows(tmp_path / "local" / "sweep.csv")
    nodes = _node_ids(cluster)
    assert len(nodes) == 2 and sum(nodes.values()) == 1
    assert {r["node"] for r in remote} == set(nodes)  # both nodes ran tasks
    for a, b in zip(remote, local, strict=True):
        for col in ("strategy", "height_m", "height_gain_m", "climb_rate_mps", "fell", "objective"):
            assert a[col] == b[col], col


def _optimisation_matches_the_local_one(cluster: RayCluster, tmp_path: Path) -> None:
    args = ["optimize", "--budget", "7", "--popsize", "3", "--duration", "1.0", "--seed", "5", "--params", "delays"]
    ok(*args, "--address", cluster.address, "--out", tmp_path / "ray", env=cluster.env, timeout=240)
    ok(*args, "--out", tmp_path / "local")
    remote, local = _rows(tmp_path / "ray" / "history.csv"), _rows(tmp_path / "local" / "history.csv")
    assert remote == local
    assert (tmp_path / "ray" / "best.toml").read_text() == (tmp_path / "local" / "best.toml").read_text()
