"""``wallclimb compare``: one row per strategy in compare.md / compare.csv with each run's own
numbers, one line each in compare.png, per-run files, failures as rows, bad input as one line."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from _outputs_helpers import ok, summary
from wallclimb.cli.compare import PAPER_STRATEGIES, run_all
from wallclimb.cli.main import build_parser, main
from wallclimb.outputs.comparison import CSV_COLUMNS, StrategyResult, compare_markdown
from wallclimb.outputs.plots import COMPARE_SIZE_PX
from wallclimb.simulation.executor import ProcessExecutor, RunSpec

STRATEGIES = ("crosswise", "all-at-once")
DURATION_S = 1.5


@pytest.fixture(scope="module")
def compare_dir(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("compare") / "cmp"
    done = ok("compare", "--strategies", ",".join(STRATEGIES), "--duration", DURATION_S, "--out", out, "--plots")
    return out, done.stdout


def _csv_rows(out: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO((out / "compare.csv").read_text(encoding="utf-8"))))


def test_csv_has_one_row_per_strategy_with_its_runs_numbers(compare_dir: tuple[Path, str]) -> None:
    out, _ = compare_dir
    rows = _csv_rows(out)
    assert [r["strategy"] for r in rows] == list(STRATEGIES)
    assert tuple(rows[0].keys()) == CSV_COLUMNS
    for r in rows:
        s = summary(out / r["strategy"])
        assert float(r["height_gain_m"]) == s["height_gain_m"]
        assert float(r["climb_rate_mps"]) == s["climb_rate_mps"]
        assert int(r["swings"]) == sum(s["swings"].values())
        assert int(r["give_ups"]) == sum(s["give_ups"].values())
        assert r["fell"] == ("true" if s["fell"] else "false")
        assert float(r["peak_torque_nm"]) == max(s["peak_torque_nm"].values())
        assert float(r["real_time_factor"]) == s["real_time_factor"]
        assert r["error"] == ""
    # all-at-once lets go of everything at once: it falls, and the table says so.
    assert rows[1]["fell"] == "true" and rows[1]["status"] == "fell"


def test_markdown_table_has_one_row_per_strategy(compare_dir: tuple[Path, str]) -> None:
    out, stdout = compare_dir
    md = (out / "compare.md").read_text(encoding="utf-8")
    table = [ln for ln in md.splitlines() if ln.startswith("| ") and not ln.startswith("| strategy")]
    assert [ln.split("|")[1].strip() for ln in table] == list(STRATEGIES)
    header = next(ln for ln in md.splitlines() if ln.startswith("| strategy"))
    for col in ("height gained", "climb rate", "swings", "give-ups", "fell", "peak torque", "real-time factor"):
        assert col in header
    s = summary(out / "crosswise")
    assert f"| {s['height_gain_m']:+.2f} |" in table[0]
    assert md in stdout  # printed too


def test_plot_and_per_strategy_files(compare_dir: tuple[Path, str]) -> None:
    out, _ = compare_dir
    with Image.open(out / "compare.png") as im:
        assert im.format == "PNG" and im.size == COMPARE_SIZE_PX
    for name in STRATEGIES:
        files = {p.name for p in (out / name).iterdir() if not p.name.startswith(".")}
        assert files == {"summary.json", "trajectory.npz", "climb.png"}
        assert summary(out / name)["duration_s"] <= DURATION_S + 1e-9


def test_a_failing_strategy_is_a_row_not_a_crash(tmp_path: Path) -> None:
    common = {"duration_s": 0.3, "timestep_s": 2e-3, "height_m": 1.75, "mass_kg": 70.0, "wall_height_m": 10.0}
    (tmp_path / "good").mkdir()
    jobs = [
        RunSpec(name="good", source="frog", out=str(tmp_path / "good"), **common),
        RunSpec(name="bad", source="no-such-strategy", out=str(tmp_path / "bad"), **common),
    ]
    with ProcessExecutor(2) as executor:
        results, signum = run_all(jobs, executor, log=io.StringIO())
    assert signum is None
    assert "summary" in results["good"] and results["good"]["summary"]["strategy"] == "frog"
    assert "unknown strategy" in results["bad"]["error"]
    rows = [StrategyResult(j.name, results[j.name].get("summary"), results[j.name].get("error")) for j in jobs]
    md = compare_markdown(rows, {"duration": "0.3 s"}, [])
    assert "| bad | failed: unknown strategy" in md
    assert rows[0].row()["status"] == "ok" and rows[1].row()["status"] == "failed"


def test_default_strategies_are_the_papers_five() -> None:
    args = build_parser().parse_args(["compare", "--out", "x"])
    assert args.strategies.split(",") == list(PAPER_STRATEGIES)
    assert "all-at-once" not in PAPER_STRATEGIES and len(PAPER_STRATEGIES) == 5


@pytest.mark.parametrize(
    ("strategies", "message"),
    [("crosswise,nope", "unknown strategy 'nope'"), ("frog,frog", "both named"), (",", "at least one")],
)
def test_bad_strategy_lists_are_one_line_errors_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], strategies: str, message: str
) -> None:
    out = tmp_path / "cmp"
    assert main(["compare", "--strategies", strategies, "--duration", "0.1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not out.exists()


def test_each_strategy_runs_exactly_as_wallclimb_run_would(compare_dir: tuple[Path, str], tmp_path: Path) -> None:
    out, _ = compare_dir
    ok("run", "--strategy", "crosswise", "--duration", DURATION_S, "--out", tmp_path / "run", "--no-video")
    with np.load(out / "crosswise" / "trajectory.npz") as a, np.load(tmp_path / "run" / "trajectory.npz") as b:
        np.testing.assert_array_equal(a["qpos"], b["qpos"])
    assert summary(out / "crosswise")["height_gain_m"] == summary(tmp_path / "run")["height_gain_m"]
