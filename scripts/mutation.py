"""Mutation testing (``make mutation``): mutmut over climbing/, control/ and simulation/metrics.py.

mutmut runs, for each mutant, the tests that executed the mutated function. A climbing simulation
executes nearly every function of control/ and climbing/, so one run over everything with every
fast test costs hours on a small machine. The modules are therefore mutated in groups, each with
the fast tests that pin it (:data:`GROUPS`): for each group the script copies the working tree
into ``out/mutation/<group>/`` (``git ls-files``, plus the compiled hot path), writes that group's
``[tool.mutmut]`` into the copy's ``pyproject.toml`` and runs ``mutmut run`` there (the shared
test runs of ``tests/conftest.py`` are made anew for each mutant, and for each test during mutmut's
``stats`` pass, so that mutmut sees which test runs which code). It then prints the score of each group and lists
every surviving mutant (``mutmut show`` gives its diff). A copy is kept, so a rerun after a change
is incremental (mutmut re-tests only what changed); ``--fresh`` starts over.

Usage::

    .venv/bin/python scripts/mutation.py                     # every group
    .venv/bin/python scripts/mutation.py --group metrics     # one group (repeatable)
    .venv/bin/python scripts/mutation.py --list              # the groups
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "out" / "mutation"
MUTMUT = Path(sys.executable).parent / "mutmut"

GROUPS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    # group: (files to mutate, tests to run)
    "metrics": (
        ("src/wallclimb/simulation/metrics.py",),
        ("tests/test_metrics.py", "tests/test_summary_figures.py"),
    ),
    "state-machines": (
        ("src/wallclimb/climbing/fsm.py", "src/wallclimb/climbing/manager.py"),
        (
            "tests/test_fsm.py",
            "tests/test_manager.py",
            "tests/test_builtin_strategies.py",
            "tests/test_summary_figures.py",
        ),
    ),
    "strategy-files": (
        ("src/wallclimb/climbing/strategy.py", "src/wallclimb/climbing/loader.py", "src/wallclimb/climbing/poses.py"),
        (
            "tests/test_strategy_errors.py",
            "tests/test_loader_properties.py",
            "tests/test_builtin_strategies.py",
            "tests/test_strategies_integration.py",
        ),
    ),
    "limb-control": (
        (
            "src/wallclimb/control/touch_wall.py",
            "src/wallclimb/control/gravity.py",
            "src/wallclimb/control/grips.py",
            "src/wallclimb/control/pd.py",
            "src/wallclimb/control/pose_metric.py",
        ),
        (
            "tests/test_touch_wall.py",
            "tests/test_gravity.py",
            "tests/test_grips.py",
            "tests/test_pd.py",
            "tests/test_pose_metric.py",
            # PD targets, pose metrics and gravity reach the climb through the C hot path:
            "tests/test_hotpath.py",
            "tests/test_support.py",
        ),
    ),
    "support-and-hot-path": (
        ("src/wallclimb/control/support.py", "src/wallclimb/control/hotpath.py"),
        ("tests/test_support.py", "tests/test_hotpath.py", "tests/test_jacobian.py"),
    ),
}

_STATUS = re.compile(r"^\s*(\S+): (.+)$")


def _copy_tree(dest: Path) -> None:
    out = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True, capture_output=True
    ).stdout
    for name in filter(None, out.decode().split("\0")):
        src, target = ROOT / name, dest / name
        if src.is_file() and (not target.exists() or src.read_bytes() != target.read_bytes()):
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, target)
    for so in (ROOT / "src/wallclimb/control").glob("_hotpath*.so"):
        shutil.copy2(so, dest / "src/wallclimb/control" / so.name)
    if not (dest / ".git").exists():  # mutmut asks git what changed since its last run
        subprocess.run(["git", "init", "-q"], cwd=dest, check=True)


def _configure(tree: Path, mutate: tuple[str, ...], tests: tuple[str, ...]) -> None:
    path = tree / "pyproject.toml"
    text = path.read_text()
    head, sep, rest = text.partition("[tool.mutmut]")
    if not sep:
        raise SystemExit("mutation: pyproject.toml has no [tool.mutmut] table")
    tail = rest[rest.index("\n[", 1) :] if "\n[" in rest[1:] else ""
    quoted = ", ".join(f'"{m}"' for m in mutate)
    selection = ", ".join(f'"{t}"' for t in tests)
    table = (
        f'\nsource_paths = ["src"]\nonly_mutate = [{quoted}]\n'
        f'pytest_add_cli_args = ["-p", "no:xdist"]\npytest_add_cli_args_test_selection = [{selection}]\n'
        'also_copy = ["examples"]\n'  # tests/test_strategies_integration.py runs an example strategy
    )
    path.write_text(head + sep + table + tail)


def _results(tree: Path) -> dict[str, str]:
    out = subprocess.run([str(MUTMUT), "results", "--all", "true"], cwd=tree, capture_output=True, text=True)
    if out.returncode != 0:  # older mutmut: no --all
        out = subprocess.run([str(MUTMUT), "results"], cwd=tree, capture_output=True, text=True)
    status = {}
    for line in out.stdout.splitlines():
        m = _STATUS.match(line)
        if m:
            status[m.group(1)] = m.group(2).strip()
    return status


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--group", action="append", default=[], choices=list(GROUPS), help="only this group")
    parser.add_argument("--list", action="store_true", help="print the groups and exit")
    parser.add_argument("--fresh", action="store_true", help="delete earlier results first")
    parser.add_argument("--max-children", type=int, default=2, help="mutmut workers (default 2)")
    args = parser.parse_args()
    if args.list:
        for name, (mutate, tests) in GROUPS.items():
            print(f"{name}: {' '.join(mutate)}\n    tests: {' '.join(tests)}")
        return 0
    if not MUTMUT.exists():
        raise SystemExit(f"mutation: {MUTMUT} not found; install the extra: pip install -e '.[test,mutation]'")
    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", "egl")
    rows = []
    survivors: list[tuple[str, str, str]] = []
    for name in args.group or list(GROUPS):
        mutate, tests = GROUPS[name]
        tree = OUT / name
        if args.fresh and tree.exists():
            shutil.rmtree(tree)
        tree.mkdir(parents=True, exist_ok=True)
        _copy_tree(tree)
        _configure(tree, mutate, tests)
        start = time.perf_counter()
        run = subprocess.run(
            [str(MUTMUT), "run", "--max-children", str(args.max_children)], cwd=tree, env=env, capture_output=True
        )
        minutes = (time.perf_counter() - start) / 60
        (tree / "mutmut-run.log").write_bytes(run.stdout + run.stderr)
        status = _results(tree)
        counts: dict[str, int] = {}
        for mutant, s in status.items():
            counts[s] = counts.get(s, 0) + 1
            if s in ("survived", "no tests"):
                diff = subprocess.run([str(MUTMUT), "show", mutant], cwd=tree, capture_output=True, text=True).stdout
                survivors.append((mutant, s, diff))
        # A timeout or a crash is the mutant detected too (its tests did not pass).
        killed = counts.get("killed", 0) + counts.get("timeout", 0) + counts.get("segfault", 0)
        tested = sum(v for k, v in counts.items() if k not in ("not checked", "skipped"))
        score = killed / tested if tested else float("nan")
        detail = ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
        rows.append(f"| {name} | {len(mutate)} | {tested} | {killed} | {score:.1%} | {detail} | {minutes:.0f} min |")
        print(f"mutation: {name}: {score:.1%} of {tested} mutants killed ({detail}) in {minutes:.0f} min", flush=True)
    print("\n| group | files | mutants tested | detected (killed, timeout, crash) | score | statuses | time |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    print("\nSurviving mutants:\n")
    for mutant, s, diff in survivors:
        print(f"### {mutant} ({s})\n\n```diff\n{diff.strip()}\n```\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
