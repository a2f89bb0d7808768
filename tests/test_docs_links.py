"""The user documentation's links resolve, and README.md stays a front door.

Every relative markdown link (``[text](path)``, ``![alt](path)``, with or without ``#anchor``) in
README.md and docs/**/*.md must name a file or folder that exists, relative to the page that holds
it; every repository path written in the text (``docs/...``, ``benchmarks/...``, ``scripts/...``,
``examples/...``, ``tests/test_...py``) must exist from the repository root. A ``#anchor`` must
name a heading of the page it points to (GitHub's slug rule).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").rglob("*.md"))]
HISTORY = ROOT / "docs" / "history"
README_MAX_LINES = 150

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
REPO_PATH = re.compile(
    r"(?<![\w./-])((?:docs|benchmarks|scripts|examples|requirements|src/wallclimb)/(?:[\w.-]+/)*(?:[\w-]+\.[a-z]{1,4}\b|(?=[\s`)]))"
    r"|tests/test_\w+\.py)"
)
"""A repository path in running text: a file (``docs/results.md``) or a folder (``docs/history/``)."""
MODULE_PATH = re.compile(
    r"`((?:model|control|climbing|routes|simulation|outputs|optimize|gym|studio|cli)/[\w/]+\.(?:py|c|toml))"
)
CODE_FENCE = re.compile(r"^```.*?^```", re.S | re.M)
GENERATED = ("out/", "runs/", "model/", "/tmp/")
"""Outputs a command writes (``runs/a/trajectory.npz``): examples, not files of the repository."""


def _rel(page: Path) -> str:
    return str(page.relative_to(ROOT))


def _slug(heading: str) -> str:
    text = re.sub(r"[`*]", "", heading.strip().lower())  # GitHub keeps underscores, drops other punctuation
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    text = CODE_FENCE.sub("", page.read_text(encoding="utf-8"))
    return {_slug(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.+)$", text, re.M)}


def test_readme_is_a_front_door() -> None:
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines (at most {README_MAX_LINES})"
    text = "\n".join(lines)
    for needed in ("make demo", "make test", "make lock", "docs/installing.md", "![", "```python"):
        assert needed in text, needed
    history = re.findall(r"\b(?:round \d+|issue \d+|before [a-z]+ \d+ passed)\b", text, re.I)
    assert history == [], f"README.md carries history (it belongs in docs/history/): {history}"


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_relative_links_resolve(page: Path) -> None:
    text = page.read_text(encoding="utf-8")
    broken = []
    for target in LINK.findall(text):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):
            continue  # http:, https:, mailto:
        path, _, anchor = target.partition("#")
        resolved = (page.parent / path).resolve() if path else page
        if not resolved.exists():
            broken.append(target)
        elif anchor and resolved.suffix == ".md" and anchor not in _anchors(resolved):
            broken.append(f"{target} (no such heading)")
    assert broken == [], f"{_rel(page)}: broken links {broken}"


@pytest.mark.parametrize("page", PAGES, ids=_rel)
def test_repository_paths_in_the_text_exist(page: Path) -> None:
    """On the user pages every path; in docs/history/, which names files of their day (some since
    removed or renamed), the ``docs/`` paths, so that the record's pointers into the docs hold."""
    text = page.read_text(encoding="utf-8")
    history = HISTORY in page.parents
    missing = []
    for path in sorted(set(REPO_PATH.findall(text))):
        if any(path.startswith(g) for g in GENERATED) or (history and not path.startswith("docs/")):
            continue
        if not (ROOT / path.rstrip("/")).exists():
            missing.append(path)
    for path in [] if history else sorted(set(MODULE_PATH.findall(text))):
        if not (ROOT / "src" / "wallclimb" / path).exists():
            missing.append(path)
    assert missing == [], f"{_rel(page)}: paths that do not exist {missing}"


def test_the_checks_find_what_they_look_for() -> None:
    """The patterns see links, anchors and paths (so that an empty match cannot pass vacuously)."""
    sample = "see [a](docs/x.md#some-heading), ![i](images/p.png), `docs/results.md` and `control/pd.py`"
    assert LINK.findall(sample) == ["docs/x.md#some-heading", "images/p.png"]
    assert REPO_PATH.findall(sample) == ["docs/x.md", "docs/results.md"]
    assert MODULE_PATH.findall(sample) == ["control/pd.py"]
    assert _slug("Route mode and `--grip-limits`") == "route-mode-and---grip-limits"
    assert REPO_PATH.findall("the record: docs/history/ and `benchmarks/route_matrix.py`.") == [
        "docs/history/",
        "benchmarks/route_matrix.py",
    ]
    assert REPO_PATH.findall("`benchmarks/strategy_matrix.run_one`") == []
    assert len(PAGES) > 10 and HISTORY.is_dir()
