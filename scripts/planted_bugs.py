"""Plant known bugs one at a time in a temporary copy of the project and report which the tests catch.

Each bug is a small textual change of one source file (the table of issue 14, and a few more). For
each, the script copies the working tree (``git ls-files``: tracked and untracked-not-ignored files)
into a temporary folder, applies the change, compiles the C hot path there, and runs the tests that
should catch it with that copy first on ``PYTHONPATH``; a bug is *caught* when pytest fails. An
unmutated copy is run first: it must pass, or "caught" would mean nothing.

Usage::

    .venv/bin/python scripts/planted_bugs.py            # the relevant tests of each bug
    .venv/bin/python scripts/planted_bugs.py --all      # the whole suite for each bug (slow)
    .venv/bin/python scripts/planted_bugs.py --only frog-delay

Prints a Markdown table; exit status 1 if any bug is not caught.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HOTPATH_C = "src/wallclimb/control/_hotpath.c"


@dataclass(frozen=True)
class Bug:
    key: str
    what: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]
    issue: bool = True
    """From issue 14's table (else: one more, e.g. a figure this work pinned)."""


M = "src/wallclimb/simulation/metrics.py"
SIM = "src/wallclimb/simulation/simulator.py"
SUMMARY = ("tests/test_summary_figures.py", "tests/test_metrics.py")

BUGS: tuple[Bug, ...] = (
    Bug(
        "penetration",
        "wall penetration never updated (stays 0)",
        M,
        "self.max_wall_penetration_m = pen",
        "pass",
        SUMMARY,
    ),
    Bug("yaw", "torso yaw never updated", M, "self.max_torso_yaw_deg = yaw", "pass", SUMMARY),
    Bug(
        "saturation",
        "torque saturation samples never counted",
        M,
        "self.saturated_samples += np.abs(data.actuator_force) >= self._saturation_nm",
        "pass",
        SUMMARY,
    ),
    Bug(
        "max-reach",
        "`max_reach_time_s` always 0",
        SIM,
        '"max_reach_time_s": max_reach,',
        '"max_reach_time_s": 0.0,',
        SUMMARY,
    ),
    Bug("top-stop", "the top-of-wall stop disabled", SIM, "if self._check_top():", "if False:", SUMMARY),
    Bug(
        "lateral-clamp",
        "touch-wall lateral clamp removed",
        "src/wallclimb/control/touch_wall.py",
        "target[1] = min(max(target[1], self._y_range[0]), self._y_range[1])",
        "pass",
        ("tests/test_touch_wall.py",),
    ),
    Bug(
        "frog-delay",
        "frog's second rule delay 0.3 changed to 0.9",
        "src/wallclimb/climbing/strategies/frog.toml",
        'when = ["right_hand:holding", "left_hand:holding"]\ndelay = 0.3',
        'when = ["right_hand:holding", "left_hand:holding"]\ndelay = 0.9',
        ("tests/test_builtin_strategies.py",),
    ),
    Bug(
        "quat-wrap",
        "the C hot path's quaternion wrap beyond pi removed",
        HOTPATH_C,
        "if (angle > M_PI) angle -= 2.0 * M_PI;",
        "",
        ("tests/test_hotpath.py",),
    ),
    # More: figures and conditions pinned by this work, and a few the issue found caught already.
    Bug("roll", "torso roll never updated", M, "self.max_torso_roll_deg = roll", "pass", SUMMARY, False),
    Bug(
        "peak",
        "peak torques never updated",
        M,
        "np.maximum(self.peak_torque, self._abs_force, out=self.peak_torque)",
        "pass",
        SUMMARY,
        False,
    ),
    Bug("fall", "a fall never detected", M, "self.fell = True", "pass", SUMMARY, False),
    Bug("max-height", "max height never raised", M, "self.max_com_z = z\n", "pass\n", SUMMARY, False),
    Bug("topped-flag", "`topped_out` never set", SIM, "self.topped_out = True", "pass", SUMMARY, False),
    Bug(
        "swings",
        "swings counted twice",
        "src/wallclimb/climbing/fsm.py",
        "self.swings += 1",
        "self.swings += 2",
        SUMMARY,
        False,
    ),
    Bug(
        "give-ups",
        "give-ups never counted",
        "src/wallclimb/climbing/fsm.py",
        "self.give_ups += 1",
        "pass",
        SUMMARY,
        False,
    ),
    Bug(
        "top-clamp",
        "touch-wall top/bottom clamp removed",
        "src/wallclimb/control/touch_wall.py",
        "target[2] = min(max(target[2], self._z_range[0]), self._z_range[1])",
        "pass",
        ("tests/test_touch_wall.py",),
        False,
    ),
    Bug(
        "c-single-grip",
        "the C hot path ignores the grip centroid's offset (singular layouts differ)",
        HOTPATH_C,
        "double m0 = b[3] - (dy * b[2] - dz * b[1]);",
        "double m0 = b[3];",
        ("tests/test_hotpath.py",),
        False,
    ),
    Bug(
        "c-gravity",
        "gravity sign flipped in C",
        HOTPATH_C,
        "h->feedforward[i] = h->dof_mass[i] * h->gravity *",
        "h->feedforward[i] = -h->dof_mass[i] * h->gravity *",
        ("tests/test_hotpath.py",),
        False,
    ),
    Bug(
        "async-frog",
        "async-frog's right-limb wait 0.05 changed to 0.1",
        "src/wallclimb/climbing/strategies/async-frog.toml",
        'when = ["start"]\ndelay = 0.05',
        'when = ["start"]\ndelay = 0.1',
        ("tests/test_builtin_strategies.py",),
        False,
    ),
)


def _copy_tree(dest: Path) -> None:
    out = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, check=True, capture_output=True
    ).stdout
    for name in filter(None, out.decode().split("\0")):
        src = ROOT / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def _compile_hotpath(tree: Path) -> None:
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    out = tree / "src/wallclimb/control" / f"_hotpath{suffix}"
    cc = os.environ.get("CC", "cc")
    subprocess.run([cc, "-O2", "-shared", "-fPIC", str(tree / HOTPATH_C), "-o", str(out), "-lm"], check=True)


def _run_tests(tree: Path, tests: tuple[str, ...], all_tests: bool) -> tuple[int, float]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree / "src"), str(tree / "tests")])
    env.setdefault("MUJOCO_GL", "egl")
    args = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider"]
    args += ["-n", "2", "tests"] if all_tests else list(tests)
    start = time.perf_counter()
    rc = subprocess.run(args, cwd=tree, env=env, capture_output=True).returncode
    return rc, time.perf_counter() - start


def _check_import(tree: Path) -> None:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    where = subprocess.run(
        [sys.executable, "-c", "import wallclimb; print(wallclimb.__file__)"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    if not where.startswith(str(tree)):
        raise SystemExit(f"planted_bugs: wallclimb imports from {where}, not from the copy {tree}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--all", action="store_true", help="run the whole suite for each bug (slow)")
    parser.add_argument("--only", action="append", default=[], help="only this bug (repeatable)")
    args = parser.parse_args()
    bugs = [b for b in BUGS if not args.only or b.key in args.only]
    with tempfile.TemporaryDirectory(prefix="wallclimb-planted-") as tmp:
        base = Path(tmp) / "base"
        base.mkdir()
        _copy_tree(base)
        _compile_hotpath(base)
        _check_import(base)
        all_tests = sorted({t for b in bugs for t in b.tests})
        rc, seconds = _run_tests(base, tuple(all_tests), args.all)
        if rc != 0:
            print(f"planted_bugs: the unmutated copy fails its tests (pytest status {rc})", file=sys.stderr)
            return 2
        print(f"unmutated copy: tests pass ({seconds:.1f} s)\n")
        print("| planted bug | in issue 14's table | tests run | caught? |")
        print("|---|---|---|---|")
        missed = 0
        for bug in bugs:
            tree = Path(tmp) / bug.key
            shutil.copytree(base, tree)
            target = tree / bug.path
            text = target.read_text()
            if text.count(bug.old) != 1:
                raise SystemExit(
                    f"planted_bugs: {bug.key}: the text to change occurs {text.count(bug.old)} times in {bug.path}"
                )
            target.write_text(text.replace(bug.old, bug.new))
            if bug.path == HOTPATH_C:
                _compile_hotpath(tree)
            rc, seconds = _run_tests(tree, bug.tests, args.all)
            caught = rc == 1
            missed += not caught
            verdict = "**yes**" if caught else ("no" if rc == 0 else f"error (pytest status {rc})")
            ran = "all of tests/" if args.all else ", ".join(Path(t).name for t in bug.tests)
            print(f"| {bug.what} | {'yes' if bug.issue else 'no'} | {ran} ({seconds:.0f} s) | {verdict} |", flush=True)
            shutil.rmtree(tree)
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
