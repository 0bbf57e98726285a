"""The documentation's Python examples run, and its relative links resolve."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted([ROOT / "README.md", ROOT / "benchmarks" / "README.md", *ROOT.glob("docs/*.md")])
# Pages whose every ```python block runs as it stands (datasets.md needs a folder of meshes
# and Ray), with the optional modules its examples import.
RUNNABLE = {
    "README.md": (),
    "docs/api.md": (),
    "docs/hands.md": (),
    "docs/collisions.md": ("trimesh", "scipy"),
    "docs/planning.md": ("trimesh", "scipy"),
}
LINK = re.compile(r"\]\(([^)\s]+)\)")


def python_blocks(page: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.S)


@pytest.mark.parametrize("name", sorted(RUNNABLE))
def test_python_examples_run(name: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for module in RUNNABLE[name]:
        pytest.importorskip(module)
    blocks = python_blocks(ROOT / name)
    assert blocks, f"{name} has no python example"
    monkeypatch.chdir(tmp_path)
    for i, block in enumerate(blocks):
        namespace: dict[str, object] = {}
        exec(compile(block, f"{name}, block {i}", "exec"), namespace)  # noqa: S102


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page: Path) -> None:
    broken = []
    for target in LINK.findall(page.read_text()):
        if re.match(r"[a-z]+:", target):
            continue  # an absolute URL
        path, _, anchor = target.partition("#")
        resolved = (page.parent / path) if path else page
        if not resolved.exists():
            broken.append(target)
        elif anchor and resolved.suffix == ".md" and anchor not in anchors(resolved):
            broken.append(target)
    assert not broken, f"{page.name}: broken links {broken}"


def anchors(page: Path) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces to hyphens."""
    headings = re.findall(r"^#+ (.+)$", page.read_text(), flags=re.M)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in headings}
