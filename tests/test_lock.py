"""The development environment is the lock: uv.lock matches pyproject.toml, and what is installed
is what uv.lock says (checked against the installed distributions' own metadata)."""

from __future__ import annotations

import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
UV = ROOT / ".venv-tools" / "bin" / "uv"


def _uv() -> str:
    if UV.exists():
        return str(UV)
    found = shutil.which("uv")
    if found is None:
        pytest.skip("uv is not installed (`make test` installs it into .venv-tools from requirements/uv.txt)")
    return found


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _copy_project(tmp_path: Path) -> Path:
    for name in ("pyproject.toml", "uv.lock", "setup.py", "Makefile", "README.md"):
        shutil.copy2(ROOT / name, tmp_path / name)
    return tmp_path


def _make_lock_check(project: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ["make", "--no-print-directory", "-C", str(project), "lock-check", f"UV={_uv()}"],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_lock_matches_pyproject(tmp_path: Path) -> None:
    done = _make_lock_check(_copy_project(tmp_path))
    assert done.returncode == 0, done.stderr


def test_changed_range_without_make_lock_fails_with_one_line(tmp_path: Path) -> None:
    project = _copy_project(tmp_path)
    pyproject = project / "pyproject.toml"
    text = pyproject.read_text()
    assert '"numpy>=1.26,<3"' in text
    pyproject.write_text(text.replace('"numpy>=1.26,<3"', '"numpy>=1.27,<3"'))
    done = _make_lock_check(project)
    assert done.returncode != 0
    ours = [line for line in done.stderr.splitlines() if not line.startswith("make")]
    assert ours == ["uv.lock does not match pyproject.toml: run `make lock` and commit uv.lock"]


def test_installed_versions_equal_the_lock() -> None:
    # uv's own comparison of the environment with the lock (the project itself is an editable build).
    done = subprocess.run(
        [_uv(), "sync", "--locked", "--extra", "test", "--check", "--offline", "--no-install-project", "--inexact"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "UV_PROJECT_ENVIRONMENT": sys.prefix, "UV_PYTHON_DOWNLOADS": "never"},
    )
    assert done.returncode == 0, done.stderr
    # And independently, from the installed distributions' metadata: every one is a locked version.
    lock = tomllib.loads((ROOT / "uv.lock").read_text())
    locked: dict[str, set[str]] = {}
    for p in lock["package"]:
        locked.setdefault(_canonical(p["name"]), set()).add(p["version"])
    installed = {_canonical(d.metadata["Name"]): d.version for d in importlib.metadata.distributions()}
    assert set(installed) - set(locked) == set()
    assert {n: v for n, v in installed.items() if v not in locked[n]} == {}
    # The figures in README and docs were measured on this MuJoCo; a different one is a different climb.
    assert installed["mujoco"] in locked["mujoco"] and len(locked["mujoco"]) == 1
