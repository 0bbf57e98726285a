"""The README's first Python example runs and finds the grasp it shows."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_example_solves() -> None:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has no python example"
    namespace: dict[str, object] = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)  # noqa: S102
    sol = namespace["sol"]
    assert sol.feasible, sol.reason  # type: ignore[attr-defined]
    assert set(sol.slides) == {"thumb", "index"}  # type: ignore[attr-defined]
