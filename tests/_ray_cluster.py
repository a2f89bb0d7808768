"""A real two-node Ray cluster on this machine for the tests, started with ``ray start`` and torn down.

Both nodes are ``ray start`` processes of this venv (a head on a free port, and a second node that
joins it with its own custom resource ``node2``), each with one CPU and a small object store. Both
use a temporary directory of their own (``--temp-dir``), so teardown stops exactly the processes this
fixture started: every process whose command line names that directory (no ``ray stop``, which
would stop other people's Ray too). Ray 2.6x clusters require token authentication: the fixture
writes a token of its own into that directory and points ``RAY_AUTH_TOKEN_PATH`` at it.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

RAY = str(Path(sys.executable).with_name("ray"))
OBJECT_STORE_BYTES = 80 * 1024**2
START_TIMEOUT_S = 120


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@dataclass(frozen=True)
class RayCluster:
    address: str
    temp_dir: Path
    env: dict[str, str]
    """Environment for a client of this cluster (its token: Ray 2.6x clusters require token auth)."""


def _ours(marker: str) -> list[int]:
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        if marker.encode() in cmd:
            pids.append(int(entry.name))
    return pids


def _parents() -> dict[int, int]:
    out = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            out[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def _tree(marker: str) -> set[int]:
    """The processes naming ``marker`` and all their descendants (Ray's agents rename themselves)."""
    pids = set(_ours(marker))
    parents = _parents()
    grew = True
    while grew:
        children = {p for p, pp in parents.items() if pp in pids} - pids
        grew = bool(children)
        pids |= children
    return pids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def stop_cluster(temp_dir: Path) -> None:
    """SIGTERM, then SIGKILL, every process this cluster started (named by ``temp_dir``, and their children)."""
    pids = _tree(str(temp_dir))
    for sig in (signal.SIGTERM, signal.SIGKILL):
        pids |= _tree(str(temp_dir))
        for pid in pids:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, sig)
        deadline = time.monotonic() + 5.0
        while any(_alive(p) for p in pids) and time.monotonic() < deadline:
            time.sleep(0.2)
        if not any(_alive(p) for p in pids):
            break
    shutil.rmtree(temp_dir, ignore_errors=True)


def client_env(temp_dir: Path) -> dict[str, str]:
    """``RAY_AUTH_MODE=token`` with this cluster's own token file (never the user's ~/.ray)."""
    token = temp_dir / "auth_token"
    if not token.exists():
        token.write_text(secrets.token_hex(32))
        token.chmod(0o600)
    return {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN_PATH": str(token)}


def _ray_start(args: list[str], temp_dir: Path) -> None:
    env = client_env(temp_dir)
    cmd = [RAY, "start", "--num-cpus=1", f"--object-store-memory={OBJECT_STORE_BYTES}",
           f"--temp-dir={temp_dir}", "--disable-usage-stats", *args]  # fmt: skip
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=START_TIMEOUT_S, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{done.stdout}\n{done.stderr}")


def _node_ports() -> list[str]:
    return [
        "--node-ip-address=127.0.0.1",
        f"--dashboard-agent-listen-port={free_port()}",
        f"--dashboard-agent-grpc-port={free_port()}",
        f"--metrics-export-port={free_port()}",
        f"--runtime-env-agent-port={free_port()}",
    ]


def _wait_for_both_nodes(cluster: RayCluster) -> None:
    """Block until the cluster itself lists both nodes alive and their 2 CPUs (at most START_TIMEOUT_S).

    ``ray start`` of the second node can return before the head has registered it; on a loaded
    machine a client that connects then sees one CPU, and its executor sizes itself to one worker.
    """
    code = (
        f"import ray, sys, time; ray.init(address={cluster.address!r}, log_to_driver=False, logging_level='ERROR')\n"
        f"deadline = time.monotonic() + {START_TIMEOUT_S}\n"
        "while time.monotonic() < deadline:\n"
        "    if sum(n['Alive'] for n in ray.nodes()) >= 2 and ray.cluster_resources().get('CPU', 0) >= 2:\n"
        "        sys.exit(0)\n"
        "    time.sleep(0.5)\n"
        "sys.exit(1)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], env=cluster.env, capture_output=True, text=True,
                          timeout=2 * START_TIMEOUT_S, check=False)  # fmt: skip
    if done.returncode != 0:
        raise RuntimeError(f"the second Ray node did not join within {START_TIMEOUT_S} s:\n{done.stderr}")


@contextlib.contextmanager
def two_node_cluster() -> Iterator[RayCluster]:
    """Start the head and a second node (resource ``node2``); always stop both."""
    temp_dir = Path(tempfile.mkdtemp(prefix="wcray", dir="/tmp"))
    port = free_port()
    address = f"127.0.0.1:{port}"
    try:
        # Every port free, so that other people's Ray on this machine (default ports) cannot clash.
        head = ["--head", f"--port={port}", "--include-dashboard=false", f"--dashboard-port={free_port()}"]
        _ray_start([*head, *_node_ports()], temp_dir)
        _ray_start([f"--address={address}", '--resources={"node2": 1}', *_node_ports()], temp_dir)
        cluster = RayCluster(address, temp_dir, client_env(temp_dir))
        _wait_for_both_nodes(cluster)
        yield cluster
    finally:
        stop_cluster(temp_dir)
