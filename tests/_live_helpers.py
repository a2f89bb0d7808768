"""Helpers for the tests that drive the live front-ends as a user would (a browser, a desktop window)."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"]
README_IMAGES_ENV = "WALLCLIMB_README_IMAGES"
"""Set to 1 to let the browser / viewer tests also write the README's screenshots into docs/images/."""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def need_chromium() -> None:
    """Skip (saying why) unless Debian's chromium and PyPI playwright are both here."""
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} is missing: `make test` installs it with apt when it runs as root")
    pytest.importorskip("playwright.sync_api", reason="PyPI playwright is missing: install the test extra")


def need_xvfb() -> str:
    """Path of Xvfb, or skip saying why."""
    path = shutil.which("Xvfb")
    if path is None:
        pytest.skip("Xvfb is missing: `make test` installs xvfb with apt when it runs as root")
    return path


def wallclimb(*args: str, env: dict[str, str] | None = None) -> subprocess.Popen[str]:
    """``wallclimb ARGS`` in a child process, its output piped."""
    return subprocess.Popen(
        [sys.executable, "-m", "wallclimb.cli.main", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, **(env or {})},
    )


def wait_for_line(proc: subprocess.Popen[str], needle: str, timeout_s: float = 60.0) -> str:
    """The first stdout line containing ``needle`` (fails if the process ends or time runs out)."""
    assert proc.stdout is not None
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if needle in line:
            return line
        if not line and proc.poll() is not None:
            raise AssertionError(f"exited {proc.returncode}: {proc.stderr.read() if proc.stderr else ''}")
    raise AssertionError(f"no line with {needle!r} within {timeout_s} s")


def readme_image(path: Path, name: str) -> None:
    """Copy a screenshot into docs/images/ when :data:`README_IMAGES_ENV` asks for it."""
    if os.environ.get(README_IMAGES_ENV) == "1":
        shutil.copyfile(path, Path(__file__).resolve().parents[1] / "docs" / "images" / name)
