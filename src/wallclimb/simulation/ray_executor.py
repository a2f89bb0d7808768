"""The Ray engine of :mod:`wallclimb.simulation.executor`: runs as Ray tasks (PyPI ``ray``, ``wallclimb[ray]``)."""

from __future__ import annotations

import contextlib
import os
import socket
from collections.abc import Iterator, Sequence
from typing import Any

from wallclimb.errors import WallclimbError
from wallclimb.simulation.executor import Executor, RunSpec, cpu_count, require, run_spec

LOCAL_RAY_OBJECT_STORE_BYTES = 128 * 1024**2
"""Object store of a local Ray instance (results are small dicts; Ray's default takes 30 % of RAM)."""
CONNECT_TIMEOUT_S = 5.0
"""How long ``--address HOST:PORT`` may take to accept a connection (Ray itself retries for minutes)."""


def probe_address(address: str) -> None:
    """Fail fast, in one line, if the head at ``address`` (or ``$RAY_ADDRESS`` for ``auto``) is not there."""
    target = os.environ.get("RAY_ADDRESS", "") if address == "auto" else address
    target = target.removeprefix("ray://")
    host, sep, port = target.rpartition(":")
    if not sep or not port.isdigit():
        if address != "auto":
            raise WallclimbError(f"--address {address}: not HOST:PORT; allowed: 'auto' or HOST:PORT of a Ray head")
        return  # Ray finds the cluster this machine belongs to (or says there is none) by itself
    try:
        socket.create_connection((host or "127.0.0.1", int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise WallclimbError(
            f"--address {address}: no Ray head answers at {host}:{port} ({exc.strerror or exc}); "
            "start one with 'ray start --head' or give its address"
        ) from None


class RayExecutor(Executor):
    """Ray tasks: on the cluster at ``address`` (``"auto"`` or ``"HOST:PORT"``) or on a local instance.

    A local instance (``address=None``) gets ``num_cpus`` CPUs and a small object store; it is shut
    down by :meth:`close`. Connecting to a cluster leaves the cluster running. Tasks are spread over
    the nodes (``SPREAD`` scheduling), one CPU each.
    """

    engine = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None) -> None:
        ray = require("ray", "ray")
        self._ray = ray
        self.address = address
        self._owns = not ray.is_initialized()
        if self._owns:
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": "ERROR"}
            if address is None:  # "local": a new instance, even where a cluster was started on this machine
                kwargs.update(
                    address="local", num_cpus=num_cpus or cpu_count(), object_store_memory=LOCAL_RAY_OBJECT_STORE_BYTES
                )
            else:
                probe_address(address)
                kwargs["address"] = address
            try:
                ray.init(**kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                where = f"--address {address}" if address else "a local Ray instance"
                raise WallclimbError(f"cannot start or reach Ray ({where}): {str(exc).splitlines()[0]}") from None
        self._remote = ray.remote(num_cpus=1, max_retries=0, scheduling_strategy="SPREAD")(run_spec)
        self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self._pending: dict[Any, int] = {}

    def imap_unordered(self, specs: Sequence[RunSpec]) -> Iterator[tuple[int, dict[str, Any]]]:
        ray = self._ray
        self._pending = {self._remote.remote(s): i for i, s in enumerate(specs)}
        while self._pending:
            # a short timeout: the loop returns to Python often, so Ctrl-C / SIGTERM act at once
            done, _ = ray.wait(list(self._pending), num_returns=1, timeout=0.5)
            for ref in done:
                i = self._pending.pop(ref)
                try:
                    res = ray.get(ref)
                except ray.exceptions.RayError as exc:
                    res = {"error": f"Ray task failed: {str(exc).splitlines()[0]}"}
                yield i, res

    def terminate(self) -> None:
        for ref in list(self._pending):
            with contextlib.suppress(Exception):  # already finished or gone
                self._ray.cancel(ref, force=True)
        self._pending = {}

    def close(self) -> None:
        if self._owns and self._ray.is_initialized():
            self._ray.shutdown()

    def nodes(self) -> list[str]:
        """Ids of the cluster's live nodes."""
        return [n["NodeID"] for n in self._ray.nodes() if n.get("Alive")]

    def describe(self) -> str:
        where = f"at {self.address}" if self.address else "local instance"
        return f"Ray {where} ({self.workers} CPUs)"
